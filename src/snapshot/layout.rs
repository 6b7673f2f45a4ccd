//! The record of a snapshot: its fields and their dtypes ([`fields`]), the header text
//! numpy reads ([`header`], through [`crate::npy`]), the sizes it implies, and which
//! layout a header read back describes ([`Layout::of`]): with or without `alpha`, and
//! with or without the closing `crc32` field (the CRC-32 of each other field's bytes, in
//! field order; snapshots written before it have none).

use crate::npy::{self, Dtype, Field};
use crate::particles::Particles;

/// Bytes before the header text (NPY version 1.0).
pub(super) const PREAMBLE: usize = npy::PREAMBLE_V1;
const SCALARS: [(&str, Dtype); 4] = [
    ("time", Dtype::Float64),
    ("step", Dtype::Unsigned64),
    ("gamma", Dtype::Float64),
    ("length", Dtype::Float64),
];
const U32_FIELD_NAMES: [&str; 2] = ["id", "neighbors"];

/// Name of the optional column of the viscosity switch's $\alpha_i$.
pub const ALPHA_FIELD_NAME: &str = "alpha";

/// The fields of a record.
pub(super) fn fields(
    n: usize,
    scene_bytes: usize,
    with_alpha: bool,
    with_checksums: bool,
) -> Vec<Field> {
    let mut fields: Vec<Field> = SCALARS
        .iter()
        .map(|&(name, dtype)| Field::scalar(name, dtype))
        .collect();
    for name in Particles::FLOAT_FIELD_NAMES {
        fields.push(Field::array(name, Dtype::Float64, n));
    }
    if with_alpha {
        fields.push(Field::array(ALPHA_FIELD_NAME, Dtype::Float64, n));
    }
    for name in U32_FIELD_NAMES {
        fields.push(Field::array(name, Dtype::Unsigned32, n));
    }
    fields.push(Field::scalar("scene", Dtype::Bytes(scene_bytes)));
    if with_checksums {
        let count = fields.len();
        fields.push(Field::array(npy::CHECKSUM_FIELD, Dtype::Unsigned32, count));
    }
    fields
}

/// The names of the fields a `crc32` field covers, in its order.
pub(super) fn checksummed_field_names(with_alpha: bool) -> Vec<String> {
    fields(0, 8, with_alpha, false)
        .into_iter()
        .map(|field| field.name)
        .collect()
}

/// The NPY header text of the layout written today (with checksums), padded so that the
/// data starts on a 64-byte boundary.
pub(super) fn header(n: usize, scene_bytes: usize, with_alpha: bool) -> String {
    header_of(n, scene_bytes, with_alpha, true)
}

/// The NPY header text of any layout, after the 10-byte preamble of version 1.0.
pub(super) fn header_of(
    n: usize,
    scene_bytes: usize,
    with_alpha: bool,
    with_checksums: bool,
) -> String {
    let dictionary =
        npy::record_dictionary(&fields(n, scene_bytes, with_alpha, with_checksums), false);
    // A snapshot's header is a few hundred bytes: it always fits version 1.0.
    let bytes = npy::header(1, &dictionary).unwrap_or_default();
    String::from_utf8_lossy(bytes.get(PREAMBLE..).unwrap_or_default()).into_owned()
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

impl Layout {
    /// The snapshot layout `found` is, if any: the particle count is the length of the
    /// `x` column and the scene's size that of the `scene` field, and then the fields
    /// must be those of one of the layouts, in order.
    pub(super) fn of(found: &[Field]) -> Option<Layout> {
        let field = |name: &str| found.iter().find(|field| field.name == name);
        let n = field("x")?.count?;
        let Dtype::Bytes(scene_bytes) = field("scene")?.dtype else {
            return None;
        };
        [(false, true), (true, true), (false, false), (true, false)]
            .into_iter()
            .find(|&(with_alpha, with_checksums)| {
                found == fields(n, scene_bytes, with_alpha, with_checksums)
            })
            .map(|(with_alpha, with_checksums)| Layout {
                n,
                scene_bytes,
                with_alpha,
                with_checksums,
            })
    }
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
    fn every_layout_is_told_apart() {
        for with_alpha in [false, true] {
            for with_checksums in [false, true] {
                let found = fields(3600, 376, with_alpha, with_checksums);
                assert_eq!(
                    Layout::of(&found),
                    Some(Layout {
                        n: 3600,
                        scene_bytes: 376,
                        with_alpha,
                        with_checksums
                    })
                );
            }
        }
        let mut renamed = fields(3600, 376, false, true);
        renamed[8].name = "rhx".to_string();
        assert_eq!(Layout::of(&renamed), None);
        let text = header(300, 376, false);
        assert!(
            text.contains("('scene', '|S376'), ('crc32', '<u4', (18,))]"),
            "{text}"
        );
        assert_eq!(checksummed_field_names(true).len(), 19);
    }
}
