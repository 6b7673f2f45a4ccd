//! The refusals of [`super::read`]: each names the file, and the column, slot
//! and value where there is one; [`Requirement`] says what a value must be.

use std::fmt;
use std::path::PathBuf;

/// What a value of a column must be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Requirement {
    /// Finite: not NaN nor infinite.
    Finite,
    /// In the tube $[0, L)$.
    InTube {
        /// The tube's length $L$.
        length: f64,
    },
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
}

impl Requirement {
    /// Whether `value` meets the requirement (NaN meets none).
    pub fn admits(self, value: f64) -> bool {
        match self {
            Requirement::Finite => value.is_finite(),
            Requirement::InTube { length } => (0.0..length).contains(&value),
            Requirement::Positive => value > 0.0,
            Requirement::NonNegative => value >= 0.0,
        }
    }
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Requirement::Finite => write!(f, "every value must be finite"),
            Requirement::InTube { length } => write!(f, "must lie in the tube [0, {length})"),
            Requirement::Positive => write!(f, "must be > 0"),
            Requirement::NonNegative => write!(f, "must be >= 0"),
        }
    }
}

/// How to make an edited snapshot readable again, said with a checksum mismatch.
pub(super) const CHECKSUM_FIX: &str = "an edited snapshot must drop the `crc32` field, e.g. \
    `numpy.lib.recfunctions.drop_fields(s.reshape(1), \"crc32\", usemask=False)` before \
    `np.save`, or recompute it (`zlib.crc32` of each earlier field's bytes, in order)";

/// Why a starting state could not be read from a file.
#[derive(Debug, thiserror::Error)]
pub enum InitialError {
    /// The tube length given is not a length.
    #[error("tube length {length}: must be finite and > 0")]
    TubeLength {
        /// The length given.
        length: f64,
    },
    /// A file system operation failed.
    #[error("{}: cannot {action}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not an NPY file of one structured record of the dtypes read, or its
    /// length is not the one its header describes.
    #[error("{}: not an NPY file of one record: {source}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: crate::npy::NpyError,
    },
    /// A required column is missing.
    #[error(
        "{}: no `{column}` column: a state needs `x`, `v`, `m` and `u` (the fields found \
         are {})",
        path.display(),
        found.join(", ")
    )]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The missing column.
        column: &'static str,
        /// The fields the file has.
        found: Vec<String>,
    },
    /// A column has the wrong dtype or shape.
    #[error("{}: column {found} must be {expected}", path.display())]
    Column {
        /// The file.
        path: PathBuf,
        /// The column's descr entry, e.g. `('x', '<f4', (3,))`.
        found: String,
        /// What it must be.
        expected: String,
    },
    /// The `crc32` field is not the one sph1d writes.
    #[error("{}: the `crc32` field {found} {reason}", path.display())]
    ChecksumField {
        /// The file.
        path: PathBuf,
        /// Its descr entry.
        found: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A field's bytes do not match its CRC-32.
    #[error(
        "{}: the `{field}` field does not match its CRC-32 in the `crc32` field (the file \
         was edited or damaged): {CHECKSUM_FIX}",
        path.display()
    )]
    Checksum {
        /// The file.
        path: PathBuf,
        /// The first field that does not match.
        field: String,
    },
    /// A value is not one a state may hold.
    #[error("{}: `{column}` is {value} in slot {slot}: {requirement}", path.display())]
    Value {
        /// The file.
        path: PathBuf,
        /// The column.
        column: &'static str,
        /// The slot.
        slot: usize,
        /// The value.
        value: f64,
        /// What it must be.
        requirement: Requirement,
    },
    /// The positions are not in cyclic ascending order.
    #[error(
        "{}: `x` is {value} in slot {slot}, below {previous} in slot {previous_slot}, and \
         the order steps down at slot {first_descent} too: the slots must hold the \
         particles in ascending x, cyclically (stepping down at most once, e.g. from \
         slot N-1 to slot 0); sort them by x",
        path.display()
    )]
    Order {
        /// The file.
        path: PathBuf,
        /// The slot where the order steps down a second time.
        slot: usize,
        /// Its position.
        value: f64,
        /// The slot before it, cyclically.
        previous_slot: usize,
        /// That slot's position.
        previous: f64,
        /// The slot of the first step down.
        first_descent: usize,
    },
    /// Two particles at one position.
    #[error(
        "{}: `x` is {position} in slots {first} and {second}: no two particles may share \
         a position",
        path.display()
    )]
    Duplicate {
        /// The file.
        path: PathBuf,
        /// The first slot.
        first: usize,
        /// The next slot, cyclically.
        second: usize,
        /// Their position.
        position: f64,
    },
    /// An id outside $0, \dots, N-1$.
    #[error(
        "{}: `id` is {value} in slot {slot}: the ids must be a permutation of 0..{particles}",
        path.display()
    )]
    IdRange {
        /// The file.
        path: PathBuf,
        /// The slot.
        slot: usize,
        /// The id.
        value: i128,
        /// $N$.
        particles: usize,
    },
    /// An id held twice.
    #[error(
        "{}: `id` is {value} in slots {first} and {slot}: the ids must be a permutation \
         of 0..{particles}",
        path.display()
    )]
    IdRepeated {
        /// The file.
        path: PathBuf,
        /// The later slot.
        slot: usize,
        /// The earlier slot with the same id.
        first: usize,
        /// The id.
        value: u32,
        /// $N$.
        particles: usize,
    },
}
