//! The record of a snapshot: its fields and their dtypes ([`Layout::fields`]), the header
//! text numpy reads ([`Layout::header`], through [`crate::npy`]), the sizes they imply,
//! and which layout a header read back describes ([`Layout::of`]). A snapshot written
//! today has the closing `crc32` field (the CRC-32 of each other field's bytes, in field
//! order) and, before it, the `provenance` field; older snapshots may lack both, or the
//! provenance alone, and read as before. The `alpha` column is there with a viscosity
//! switch only.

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

/// Name of the field that records what wrote the snapshot
/// ([`crate::provenance::Provenance`], as JSON).
pub const PROVENANCE_FIELD_NAME: &str = "provenance";

/// Bytes of the `provenance` field: its JSON text, NUL-padded (numpy strips the
/// padding). A fixed size, so that a snapshot's layout does not depend on the build.
pub const PROVENANCE_BYTES: usize = 256;

/// What a record holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Layout {
    /// Particle count $N$.
    pub n: usize,
    /// Bytes of the `scene` field.
    pub scene_bytes: usize,
    /// Whether the `alpha` column is there.
    pub with_alpha: bool,
    /// Whether the `provenance` field is there.
    pub with_provenance: bool,
    /// Whether the `crc32` field is there.
    pub with_checksums: bool,
}

impl Layout {
    /// The layout written today: provenance and checksums.
    pub(super) fn today(n: usize, scene_bytes: usize, with_alpha: bool) -> Layout {
        Layout {
            n,
            scene_bytes,
            with_alpha,
            with_provenance: true,
            with_checksums: true,
        }
    }

    /// The fields, in order.
    pub(super) fn fields(&self) -> Vec<Field> {
        let n = self.n;
        let mut fields: Vec<Field> = SCALARS
            .iter()
            .map(|&(name, dtype)| Field::scalar(name, dtype))
            .collect();
        for name in Particles::FLOAT_FIELD_NAMES {
            fields.push(Field::array(name, Dtype::Float64, n));
        }
        if self.with_alpha {
            fields.push(Field::array(ALPHA_FIELD_NAME, Dtype::Float64, n));
        }
        for name in U32_FIELD_NAMES {
            fields.push(Field::array(name, Dtype::Unsigned32, n));
        }
        fields.push(Field::scalar("scene", Dtype::Bytes(self.scene_bytes)));
        if self.with_provenance {
            let dtype = Dtype::Bytes(PROVENANCE_BYTES);
            fields.push(Field::scalar(PROVENANCE_FIELD_NAME, dtype));
        }
        if self.with_checksums {
            let count = fields.len();
            fields.push(Field::array(npy::CHECKSUM_FIELD, Dtype::Unsigned32, count));
        }
        fields
    }

    /// The names of the fields the `crc32` field covers, in its order.
    pub(super) fn checksummed_field_names(&self) -> Vec<String> {
        let without = Layout {
            with_checksums: false,
            ..*self
        };
        without
            .fields()
            .into_iter()
            .map(|field| field.name)
            .collect()
    }

    /// The NPY header text after the 10-byte preamble of version 1.0, padded so that the
    /// data starts on a 64-byte boundary.
    pub(super) fn header(&self) -> String {
        let dictionary = npy::record_dictionary(&self.fields(), false);
        // A snapshot's header is a few hundred bytes: it always fits version 1.0.
        let bytes = npy::header(1, &dictionary).unwrap_or_default();
        String::from_utf8_lossy(bytes.get(PREAMBLE..).unwrap_or_default()).into_owned()
    }

    /// The size of the file.
    pub(super) fn file_bytes(&self) -> usize {
        let record: usize = self.fields().iter().filter_map(Field::bytes).sum();
        PREAMBLE + self.header().len() + record
    }

    /// The snapshot layout `found` is, if any: the particle count is the length of the
    /// `x` column and the scene's size that of the `scene` field, and then the fields
    /// must be those of one of the layouts, in order.
    pub(super) fn of(found: &[Field]) -> Option<Layout> {
        let field = |name: &str| found.iter().find(|field| field.name == name);
        let n = field("x")?.count?;
        let Dtype::Bytes(scene_bytes) = field("scene")?.dtype else {
            return None;
        };
        let variants = [(true, true), (false, true), (false, false)];
        [false, true]
            .into_iter()
            .flat_map(|with_alpha| variants.map(|variant| (with_alpha, variant)))
            .map(|(with_alpha, (with_provenance, with_checksums))| Layout {
                n,
                scene_bytes,
                with_alpha,
                with_provenance,
                with_checksums,
            })
            .find(|layout| found == layout.fields())
    }
}

/// The size of the snapshot file of `n` particles with a scene text of `scene_len` bytes,
/// `with_alpha` when it holds the `alpha` column of a viscosity switch.
pub fn file_bytes(n: usize, scene_len: usize, with_alpha: bool) -> usize {
    Layout::today(n, scene_field_bytes(scene_len), with_alpha).file_bytes()
}

/// The scene text is stored NUL-padded (numpy strips the padding) to a multiple of 8.
pub(super) fn scene_field_bytes(scene_len: usize) -> usize {
    scene_len.next_multiple_of(8).max(8)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn every_layout(n: usize, scene_bytes: usize) -> Vec<Layout> {
        let mut layouts = Vec::new();
        for with_alpha in [false, true] {
            for (with_provenance, with_checksums) in [(true, true), (false, true), (false, false)] {
                layouts.push(Layout {
                    n,
                    scene_bytes,
                    with_alpha,
                    with_provenance,
                    with_checksums,
                });
            }
        }
        layouts
    }

    #[test]
    fn header_is_aligned() {
        for n in [1, 7, 3600] {
            for layout in every_layout(n, 16) {
                let h = layout.header();
                assert_eq!((PREAMBLE + h.len()) % 64, 0);
                assert!(h.ends_with('\n'));
            }
        }
    }

    #[test]
    fn every_layout_is_told_apart() {
        for layout in every_layout(3600, 376) {
            assert_eq!(Layout::of(&layout.fields()), Some(layout));
        }
        let mut renamed = Layout::today(3600, 376, false).fields();
        renamed[8].name = "rhx".to_string();
        assert_eq!(Layout::of(&renamed), None);
        let text = Layout::today(300, 376, false).header();
        assert!(
            text.contains("('scene', '|S376'), ('provenance', '|S256'), ('crc32', '<u4', (19,))]"),
            "{text}"
        );
        let today = Layout::today(0, 8, true);
        assert_eq!(today.checksummed_field_names().len(), 20);
    }
}
