//! The NPY header format of a snapshot: the record's fields and their dtypes, the header
//! text padded so that the data starts on a 64-byte boundary, the sizes it implies, and
//! the check of a header read back against either layout (with or without `alpha`).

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

/// The fields of a record: name, NPY dtype, element count (0 for a scalar).
fn fields(n: usize, scene_bytes: usize, with_alpha: bool) -> Vec<(String, String, usize)> {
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
    fields
}

/// The NPY header text, padded so that the data starts on a 64-byte boundary.
pub(super) fn header(n: usize, scene_bytes: usize, with_alpha: bool) -> String {
    let descr: Vec<String> = fields(n, scene_bytes, with_alpha)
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

/// Size of the record, or `None` if a (damaged) header describes more than `usize` holds.
pub(super) fn record_bytes(n: usize, scene_bytes: usize, with_alpha: bool) -> Option<usize> {
    n.checked_mul(particle_bytes(with_alpha))?
        .checked_add(8 * SCALARS.len())?
        .checked_add(scene_bytes)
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
}

/// The scene text is stored NUL-padded (numpy strips the padding) to a multiple of 8.
pub(super) fn scene_field_bytes(scene_len: usize) -> usize {
    scene_len.next_multiple_of(8).max(8)
}

/// Checks a header against the snapshot schema (either layout); returns $N$, the scene's
/// byte size and whether the `alpha` column is there.
pub(super) fn parse_header(text: &str) -> Result<(usize, usize, bool), String> {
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
    match [false, true]
        .into_iter()
        .find(|&with_alpha| found == normalise(&header(n, scene_bytes, with_alpha)))
    {
        Some(with_alpha) => Ok((n, scene_bytes, with_alpha)),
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
            let h = header(n, 16, false);
            assert_eq!((PREAMBLE + h.len()) % 64, 0);
            assert!(h.ends_with('\n'));
        }
    }
}
