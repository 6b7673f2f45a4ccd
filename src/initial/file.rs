//! A starting particle state read from any NPY file that holds one structured record:
//! one that numpy wrote (`np.save(path, rec)` of a record with fields `x v m u`, each
//! an `<f8` array of length $N$) or an sph1d snapshot.
//!
//! The file is NPY format 1.0, 2.0 or 3.0 ([`crate::npy`]): fields packed in descr
//! order, shape `()` or `(1,)`, its length checked against the header before any
//! column is read. Columns are then read in file order
//! into the bytes of their `Vec`s (never a cast of the file's bytes, which need not be
//! aligned), CRC-32 by CRC-32 when the record ends in a `crc32` field; other fields are
//! skipped, so a snapshot reads as well. The values are checked last, column by column:
//! what [`read`] promises.

mod error;

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use crate::npy::{self, Dtype, Field, NpyError};
use error::CHECKSUM_FIX;
pub use error::{InitialError, Requirement};

/// The particle columns of a starting state, in file order (slot $i$ is entry $i$).
#[derive(Clone, Debug, PartialEq)]
pub struct InitialColumns {
    /// Positions $x_i \in [0, L)$, in cyclic ascending order.
    pub position: Vec<f64>,
    /// Velocities $v_i$.
    pub velocity: Vec<f64>,
    /// Masses $m_i > 0$.
    pub mass: Vec<f64>,
    /// Specific internal energies $u_i \ge 0$.
    pub specific_energy: Vec<f64>,
    /// Smoothing lengths $h_i > 0$, when the file has an `h` column.
    pub smoothing_length: Option<Vec<f64>>,
    /// Viscosity coefficients $\alpha_i \ge 0$, when the file has an `alpha` column.
    pub viscosity_alpha: Option<Vec<f64>>,
    /// Identities, a permutation of $0, \dots, N-1$, when the file has an `id` column;
    /// without one the ids are $0, \dots, N-1$ in file order.
    pub id: Option<Vec<u32>>,
    /// Whether the file carried a `crc32` field and every field matched it.
    pub checked: bool,
}

/// The `<f8` columns read, by name; the first four are required.
const FLOAT_COLUMNS: [&str; 6] = ["x", "v", "m", "u", "h", "alpha"];
const REQUIRED: usize = 4;
const ID: &str = "id";
const CHECKSUM: &str = npy::CHECKSUM_FIELD;

/// What is done with a field's bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    /// Read into the float column `FLOAT_COLUMNS[k]`.
    Float(usize),
    /// Read as the ids.
    Id,
    /// Read as the stored checksums.
    Checksum,
    /// Not read (but checksummed).
    Skip,
}

/// Reads the starting state held in the NPY file `path` for a tube of length `length`
/// $L$, in file order (slot $i$ is entry $i$ of every column).
///
/// The file holds one structured record (shape `()` or `(1,)`, NPY format 1.0 to 3.0)
/// of packed fields of dtypes `<f8`, `<u4`, `<u8`, `<i8`, `|u1` or `|S<n>` (scalars or
/// one-dimensional arrays); any other dtype is refused. Columns `x v m u` are required,
/// `h` and `alpha` optional, all `<f8` arrays of one length $N \ge 1$; `id` is
/// optional (`<u4`, `<u8` or `<i8`, $N$ values); other fields are ignored. A `crc32`
/// field, as sph1d writes last, must be the `<u4` array of the CRC-32 of each earlier
/// field: each is verified ([`InitialColumns::checked`]), and a mismatch is refused
/// with how to mend an edited snapshot. The values must be a state sph1d can start
/// from: all finite; $0 \le x_i < L$; the slots in cyclic position order, $x_{i+1} >
/// x_i$ for every $i$ but at most one (slot 0 follows slot $N-1$: the order sph1d keeps
/// its slots in), which also makes the positions distinct; $m_i > 0$, $u_i \ge 0$,
/// $h_i > 0$, $\alpha_i \ge 0$; the ids a permutation of $0, \dots, N-1$. Each refusal
/// ([`InitialError`]) names the column, the slot and the value.
pub fn read(path: &Path, length: f64) -> Result<InitialColumns, InitialError> {
    if !(length > 0.0 && length.is_finite()) {
        return Err(InitialError::TubeLength { length });
    }
    let (reader, fields) = open(path)?;
    let (roles, particles) = roles(path, &fields)?;
    let columns = read_columns(path, reader, &fields, &roles, particles)?;
    check_values(path, &columns, length)?;
    Ok(columns)
}

/// An I/O error of `path` while doing `action`.
fn io<'a>(
    path: &'a Path,
    action: &'static str,
) -> impl FnOnce(std::io::Error) -> InitialError + 'a {
    move |source| InitialError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Opens `path` ([`npy::open`]): a reader at the start of the record, and its fields.
fn open(path: &Path) -> Result<(BufReader<File>, Vec<Field>), InitialError> {
    let (reader, header) = npy::open(path).map_err(|error| match error {
        NpyError::Io { action, source } => InitialError::Io {
            path: path.to_path_buf(),
            action,
            source,
        },
        source => InitialError::Format {
            path: path.to_path_buf(),
            source,
        },
    })?;
    Ok((reader, header.fields))
}

/// What each field is read as, and the particle count $N$ (the length of `x`).
fn roles(path: &Path, fields: &[Field]) -> Result<(Vec<Role>, usize), InitialError> {
    let column = |field: &Field, expected: String| InitialError::Column {
        path: path.to_path_buf(),
        found: field.to_string(),
        expected,
    };
    let find = |name: &str| fields.iter().position(|field| field.name == name);
    let mut roles = vec![Role::Skip; fields.len()];
    let mut particles = 0;
    for (k, name) in FLOAT_COLUMNS.iter().enumerate() {
        let Some(at) = find(name) else {
            if k < REQUIRED {
                return Err(InitialError::MissingColumn {
                    path: path.to_path_buf(),
                    column: name,
                    found: fields.iter().map(|field| field.name.clone()).collect(),
                });
            }
            continue;
        };
        let field = &fields[at];
        let count = match (field.dtype, field.count) {
            (Dtype::Float64, Some(count)) => count,
            _ => {
                return Err(column(
                    field,
                    format!("an <f8 array: ('{name}', '<f8', (N,))"),
                ))
            }
        };
        if k == 0 {
            particles = count;
            if particles == 0 || particles as u64 > 1 << 32 {
                let expected = "an array of 1 to 2^32 positions (ids are 32-bit)";
                return Err(column(field, expected.to_string()));
            }
        } else if count != particles {
            return Err(column(
                field,
                format!("as long as `x`: ('{name}', '<f8', ({particles},))"),
            ));
        }
        roles[at] = Role::Float(k);
    }
    if let Some(at) = find(ID) {
        let field = &fields[at];
        let integer = matches!(
            field.dtype,
            Dtype::Unsigned32 | Dtype::Unsigned64 | Dtype::Signed64
        );
        if !integer || field.count != Some(particles) {
            return Err(column(
                field,
                format!("an integer array of N = {particles}: ('id', '<u4', ({particles},))"),
            ));
        }
        roles[at] = Role::Id;
    }
    if let Some(at) = find(CHECKSUM) {
        let field = &fields[at];
        let refuse = |reason: String| InitialError::ChecksumField {
            path: path.to_path_buf(),
            found: field.to_string(),
            reason,
        };
        if field.dtype != Dtype::Unsigned32 || field.count != Some(at) {
            return Err(refuse(format!(
                "must be a <u4 array of one CRC-32 per earlier field: ('{CHECKSUM}', '<u4', ({at},))"
            )));
        }
        if let Some(next) = fields.get(at + 1) {
            return Err(refuse(format!(
                "is followed by `{}`: it must be the last field, or dropped ({CHECKSUM_FIX})",
                next.name
            )));
        }
        roles[at] = Role::Checksum;
    }
    Ok((roles, particles))
}

/// Reads the fields after the header in order, by their roles, and verifies them
/// against the `crc32` field when there is one.
fn read_columns(
    path: &Path,
    mut reader: BufReader<File>,
    fields: &[Field],
    roles: &[Role],
    particles: usize,
) -> Result<InitialColumns, InitialError> {
    let checksummed = roles.contains(&Role::Checksum);
    let mut floats: [Option<Vec<f64>>; 6] = Default::default();
    let mut id = None;
    let mut stored = Vec::new();
    let mut computed = Vec::new();
    let mut scratch = vec![0u8; 1 << 16];
    for (field, &role) in fields.iter().zip(roles) {
        let mut hasher = crc32fast::Hasher::new();
        let mut take = |bytes: &mut [u8]| -> Result<(), InitialError> {
            reader.read_exact(bytes).map_err(io(path, "read"))?;
            hasher.update(bytes);
            Ok(())
        };
        match role {
            Role::Float(k) => {
                let mut column = vec![0.0f64; particles];
                take(bytemuck::cast_slice_mut(&mut column))?;
                floats[k] = Some(column);
            }
            Role::Id => id = Some(read_ids(path, field.dtype, particles, &mut take)?),
            Role::Checksum => {
                stored = vec![0u32; computed.len()];
                take(bytemuck::cast_slice_mut(&mut stored))?;
            }
            Role::Skip if checksummed => {
                // `field.bytes()` fitted when the file's length was computed.
                let mut left = field.bytes().unwrap_or(0);
                while left > 0 {
                    let piece = left.min(scratch.len());
                    take(&mut scratch[..piece])?;
                    left -= piece;
                }
            }
            Role::Skip => {
                let skip = field.bytes().unwrap_or(0) as i64;
                reader.seek_relative(skip).map_err(io(path, "seek"))?;
            }
        }
        if checksummed && role != Role::Checksum {
            computed.push(hasher.finalize());
        }
    }
    if let Some(k) = (0..stored.len()).find(|&k| stored[k] != computed[k]) {
        return Err(InitialError::Checksum {
            path: path.to_path_buf(),
            field: fields[k].name.clone(),
        });
    }
    let [position, velocity, mass, specific_energy, smoothing_length, viscosity_alpha] = floats;
    let required = |column: Option<Vec<f64>>| column.unwrap_or_default();
    Ok(InitialColumns {
        position: required(position),
        velocity: required(velocity),
        mass: required(mass),
        specific_energy: required(specific_energy),
        smoothing_length,
        viscosity_alpha,
        id,
        checked: checksummed,
    })
}

/// The `id` column of `dtype` as `u32`, through `take`; an id that is negative or past
/// `u32` is refused here, the rest by [`check_ids`].
fn read_ids(
    path: &Path,
    dtype: Dtype,
    particles: usize,
    take: &mut impl FnMut(&mut [u8]) -> Result<(), InitialError>,
) -> Result<Vec<u32>, InitialError> {
    let wide: Vec<i128> = match dtype {
        Dtype::Unsigned32 => {
            let mut ids = vec![0u32; particles];
            take(bytemuck::cast_slice_mut(&mut ids))?;
            return Ok(ids);
        }
        Dtype::Unsigned64 => {
            let mut ids = vec![0u64; particles];
            take(bytemuck::cast_slice_mut(&mut ids))?;
            ids.into_iter().map(i128::from).collect()
        }
        _ => {
            let mut ids = vec![0i64; particles];
            take(bytemuck::cast_slice_mut(&mut ids))?;
            ids.into_iter().map(i128::from).collect()
        }
    };
    wide.iter()
        .enumerate()
        .map(|(slot, &value)| {
            u32::try_from(value).map_err(|_| InitialError::IdRange {
                path: path.to_path_buf(),
                slot,
                value,
                particles,
            })
        })
        .collect()
}

/// Checks every value (module documentation), column by column.
fn check_values(path: &Path, columns: &InitialColumns, length: f64) -> Result<(), InitialError> {
    let named: [(&'static str, Option<&Vec<f64>>); 6] = [
        ("x", Some(&columns.position)),
        ("v", Some(&columns.velocity)),
        ("m", Some(&columns.mass)),
        ("u", Some(&columns.specific_energy)),
        ("h", columns.smoothing_length.as_ref()),
        ("alpha", columns.viscosity_alpha.as_ref()),
    ];
    let require = |column: &'static str, values: &[f64], requirement: Requirement| match values
        .iter()
        .position(|&value| !requirement.admits(value))
    {
        None => Ok(()),
        Some(slot) => Err(InitialError::Value {
            path: path.to_path_buf(),
            column,
            slot,
            value: values[slot],
            requirement,
        }),
    };
    for (name, values) in named {
        if let Some(values) = values {
            require(name, values, Requirement::Finite)?;
        }
    }
    require("x", &columns.position, Requirement::InTube { length })?;
    check_order(path, &columns.position)?;
    for (name, values) in &named[2..] {
        let requirement = match *name {
            "m" | "h" => Requirement::Positive,
            _ => Requirement::NonNegative,
        };
        if let Some(values) = values {
            require(name, values, requirement)?;
        }
    }
    match &columns.id {
        Some(ids) => check_ids(path, ids),
        None => Ok(()),
    }
}

/// Checks that `position` is in cyclic ascending order, each slot's successor (slot 0
/// after slot $N-1$) above it but at one slot at most, with no two positions equal.
fn check_order(path: &Path, position: &[f64]) -> Result<(), InitialError> {
    let n = position.len();
    if n < 2 {
        return Ok(());
    }
    let mut first_descent = None;
    for slot in 0..n {
        let next = (slot + 1) % n;
        let (here, there) = (position[slot], position[next]);
        if there == here {
            return Err(InitialError::Duplicate {
                path: path.to_path_buf(),
                first: slot,
                second: next,
                position: here,
            });
        }
        if there < here {
            if let Some(first_descent) = first_descent {
                return Err(InitialError::Order {
                    path: path.to_path_buf(),
                    slot: next,
                    value: there,
                    previous_slot: slot,
                    previous: here,
                    first_descent,
                });
            }
            first_descent = Some(next);
        }
    }
    Ok(())
}

/// Checks that `ids` is a permutation of $0, \dots, N-1$.
fn check_ids(path: &Path, ids: &[u32]) -> Result<(), InitialError> {
    let particles = ids.len();
    let mut holder = vec![usize::MAX; particles];
    for (slot, &value) in ids.iter().enumerate() {
        let Some(first) = holder.get_mut(value as usize) else {
            return Err(InitialError::IdRange {
                path: path.to_path_buf(),
                slot,
                value: i128::from(value),
                particles,
            });
        };
        if *first != usize::MAX {
            return Err(InitialError::IdRepeated {
                path: path.to_path_buf(),
                slot,
                first: *first,
                value,
                particles,
            });
        }
        *first = slot;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
