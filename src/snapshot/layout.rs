//! The NPY header format of a snapshot: the record's fields and their dtypes, the header
//! text padded so that the data starts on a 64-byte boundary, the sizes it implies, and
//! the check of a header read back against every layout: with or without `alpha`, and
//! with or without the closing `crc32` field (the CRC-32 of each other field's bytes,
//! in field order; snapshots written before it have none).

use crate::particles::Particles;

pub(super) const MAGIC: &[u8; 6] = b"\x93NUMPY";
pub(super) const PREAMBLE: usize = 10;
const SCALARS: [(&str, &str); 4] = [
    ("time", "<f8"),
    ("step", "<u8"),
    ("gamma", "<f8"),
    ("length", "<f8"),
];
const U32_FIELD_NAMES: [&str; 2] = ["id", "neighbors"];

/// Name of the optional column of the viscosity switch's $\alpha_i$.
pub const ALPHA_FIELD_NAME: &str = "alpha";

/// Name of the last field: the CRC-32 of each other field, in field order.
pub const CHECKSUM_FIELD_NAME: &str = "crc32";

/// The fields of a record: name, NPY dtype, element count (0 for a scalar).
fn fields(
    n: usize,
    scene_bytes: usize,
    with_alpha: bool,
    with_checksums: bool,
) -> Vec<(String, String, usize)> {
    let mut fields: Vec<(String, String, usize)> = SCALARS
        .iter()
        .map(|(name, dtype)| (name.to_string(), dtype.to_string(), 0))
        .collect();
    for name in Particles::FLOAT_FIELD_NAMES {
        fields.push((name.to_string(), "<f8".to_string(), n));
    }
    if with_alpha {
        fields.push((ALPHA_FIELD_NAME.to_string(), "<f8".to_string(), n));
    }
    for name in U32_FIELD_NAMES {
        fields.push((name.to_string(), "<u4".to_string(), n));
    }
    fields.push(("scene".to_string(), format!("|S{scene_bytes}"), 0));
    if with_checksums {
        let count = fields.len();
        fields.push((CHECKSUM_FIELD_NAME.to_string(), "<u4".to_string(), count));
    }
    fields
}

/// The names of the fields a `crc32` field covers, in its order.
pub(super) fn checksummed_field_names(with_alpha: bool) -> Vec<String> {
    fields(0, 8, with_alpha, false)
        .into_iter()
        .map(|(name, _, _)| name)
        .collect()
}

/// The NPY header text of the layout written today (with checksums), padded so that the
/// data starts on a 64-byte boundary.
pub(super) fn header(n: usize, scene_bytes: usize, with_alpha: bool) -> String {
    header_of(n, scene_bytes, with_alpha, true)
}

/// The NPY header text of any layout.
pub(super) fn header_of(
    n: usize,
    scene_bytes: usize,
    with_alpha: bool,
    with_checksums: bool,
) -> String {
    let descr: Vec<String> = fields(n, scene_bytes, with_alpha, with_checksums)
        .iter()
        .map(|(name, dtype, count)| match count {
            0 => format!("('{name}', '{dtype}')"),
            _ => format!("('{name}', '{dtype}', ({count},))"),
        })
        .collect();
    let mut text = format!(
        "{{'descr': [{}], 'fortran_order': False, 'shape': (), }}",
        descr.join(", ")
    );
    let unpadded = PREAMBLE + text.len() + 1;
    text.extend(std::iter::repeat_n(
        ' ',
        unpadded.next_multiple_of(64) - unpadded,
    ));
    text.push('\n');
    text
}

/// Bytes of one particle across all columns.
const fn particle_bytes(with_alpha: bool) -> usize {
    8 * (Particles::FLOAT_FIELD_NAMES.len() + with_alpha as usize) + 4 * U32_FIELD_NAMES.len()
}

/// Bytes of the `crc32` field.
fn checksum_bytes(with_alpha: bool, with_checksums: bool) -> usize {
    match with_checksums {
        true => 4 * checksummed_field_names(with_alpha).len(),
        false => 0,
    }
}

/// Size of the record, or `None` if a (damaged) header describes more than `usize` holds.
pub(super) fn record_bytes(
    n: usize,
    scene_bytes: usize,
    with_alpha: bool,
    with_checksums: bool,
) -> Option<usize> {
    n.checked_mul(particle_bytes(with_alpha))?
        .checked_add(8 * SCALARS.len())?
        .checked_add(scene_bytes)?
        .checked_add(checksum_bytes(with_alpha, with_checksums))
}

/// The size of the snapshot file of `n` particles with a scene text of `scene_len` bytes,
/// `with_alpha` when it holds the `alpha` column of a viscosity switch.
pub fn file_bytes(n: usize, scene_len: usize, with_alpha: bool) -> usize {
    let scene_bytes = scene_field_bytes(scene_len);
    PREAMBLE
        + header(n, scene_bytes, with_alpha).len()
        + n * particle_bytes(with_alpha)
        + 8 * SCALARS.len()
        + scene_bytes
        + checksum_bytes(with_alpha, true)
}

/// The scene text is stored NUL-padded (numpy strips the padding) to a multiple of 8.
pub(super) fn scene_field_bytes(scene_len: usize) -> usize {
    scene_len.next_multiple_of(8).max(8)
}

/// What a header read back describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Layout {
    /// Particle count $N$.
    pub n: usize,
    /// Bytes of the `scene` field.
    pub scene_bytes: usize,
    /// Whether the `alpha` column is there.
    pub with_alpha: bool,
    /// Whether the `crc32` field is there.
    pub with_checksums: bool,
}

/// Checks a header against the snapshot schema (any layout).
pub(super) fn parse_header(text: &str) -> Result<Layout, String> {
    let text = text.trim_end();
    let descr_start = text
        .find("'descr':")
        .ok_or("header has no 'descr' (not an sph1d snapshot)")?;
    // The particle count is the length of the `x` column; the scene size is in its dtype.
    let n = text[descr_start..]
        .split("('x', '<f8', (")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|count| count.trim().parse::<usize>().ok())
        .ok_or("header has no `x` column of <f8 (not an sph1d snapshot)")?;
    let scene_bytes = text
        .split("('scene', '|S")
        .nth(1)
        .and_then(|rest| rest.split('\'').next())
        .and_then(|size| size.parse::<usize>().ok())
        .ok_or("header has no `scene` field (not an sph1d snapshot)")?;
    let found = normalise(text);
    let layouts = [(false, true), (true, true), (false, false), (true, false)];
    match layouts.into_iter().find(|&(with_alpha, with_checksums)| {
        found == normalise(&header_of(n, scene_bytes, with_alpha, with_checksums))
    }) {
        Some((with_alpha, with_checksums)) => Ok(Layout {
            n,
            scene_bytes,
            with_alpha,
            with_checksums,
        }),
        None => Err(format!(
            "header does not describe the sph1d record layout for N = {n}: found {}",
            text.chars().take(300).collect::<String>()
        )),
    }
}

/// A header with all white space removed, for comparison.
fn normalise(text: &str) -> String {
    text.chars().filter(|c| !c.is_whitespace()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned() {
        for n in [1, 7, 3600] {
            for (with_alpha, with_checksums) in [(false, false), (true, true)] {
                let h = header_of(n, 16, with_alpha, with_checksums);
                assert_eq!((PREAMBLE + h.len()) % 64, 0);
                assert!(h.ends_with('\n'));
            }
        }
    }

    #[test]
    fn every_layout_parses_back() {
        for with_alpha in [false, true] {
            for with_checksums in [false, true] {
                let text = header_of(3600, 376, with_alpha, with_checksums);
                let layout = parse_header(&text).unwrap();
                assert_eq!(
                    layout,
                    Layout {
                        n: 3600,
                        scene_bytes: 376,
                        with_alpha,
                        with_checksums
                    }
                );
            }
        }
        let text = header(300, 376, false);
        assert!(
            text.contains("('scene', '|S376'), ('crc32', '<u4', (18,))]"),
            "{text}"
        );
        assert_eq!(checksummed_field_names(true).len(), 19);
    }
}
