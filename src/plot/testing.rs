//! Helpers shared by the figure tests.

use std::path::Path;

/// Width and height of the PNG at `path`, checking its signature.
pub(super) fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).expect("read png");
    assert!(bytes.len() > 24, "png too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG magic");
    assert_eq!(&bytes[12..16], b"IHDR", "IHDR chunk first");
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    (w, h)
}

/// Names of the files in `folder`, sorted.
pub(super) fn files_in(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .expect("read folder")
        .map(|entry| {
            entry
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

/// The first pixel within `band` pixels of the PNG's edge that is not the white
/// background, if any: text or a marker there has been cut off by the image's edge (a
/// clipped title, legend entry or axis label) or touches the frame.
pub(super) fn ink_at_edge(path: &Path, band: u32) -> Option<(u32, u32)> {
    let image = image::open(path).expect("decode png").to_rgb8();
    let (w, h) = image.dimensions();
    let on_edge = |x: u32, y: u32| x < band || y < band || x >= w - band || y >= h - band;
    image
        .enumerate_pixels()
        .find(|(x, y, pixel)| on_edge(*x, *y) && pixel.0 != [255, 255, 255])
        .map(|(x, y, _)| (x, y))
}

/// Asserts that every point lies inside `(x_range, y_range)`: drawn, it is inside the
/// axes rather than cut off by them.
pub(super) fn assert_inside(
    what: &str,
    points: impl IntoIterator<Item = (f64, f64)>,
    (x_range, y_range): super::axes::Ranges,
) {
    for (x, y) in points {
        assert!(
            x_range.0 <= x && x <= x_range.1 && y_range.0 <= y && y <= y_range.1,
            "{what}: ({x}, {y}) outside the axes {x_range:?} × {y_range:?}"
        );
    }
}
