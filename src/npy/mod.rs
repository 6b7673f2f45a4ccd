//! NPY files holding one structured record (numpy's `.npy` format, versions 1.0, 2.0
//! and 3.0): the one reader and writer of the format, under the snapshots
//! ([`crate::snapshot`]) and the states read from numpy ([`crate::initial`]).
//!
//! **Format.** The 6-byte magic `\x93NUMPY`, the version (major, minor), the header
//! length ($u16$ for 1.0, $u32$ for 2.0 and 3.0, little-endian), then the header: the
//! Python literal `{'descr': [...], 'fortran_order': False, 'shape': (), }` (latin-1
//! for 1.0 and 2.0, UTF-8 for 3.0), padded with spaces and ending in a newline so that
//! the data starts on a 64-byte boundary; then the data. A record's fields are packed
//! in descr order: field $k$ starts $\sum_{j<k} s_j c_j$ bytes into the record ($s_j$ the
//! item size, $c_j$ the element count, 1 for a scalar), so the file is exactly the
//! header and $\sum_k s_k c_k$ bytes.
//!
//! **Reading.** [`open`] checks magic, version and header length against the file's
//! size, parses the header (`literal`), checks that it describes one record (shape
//! `()` or `(1,)`, C order, a list descr of scalars and one-dimensional arrays of the
//! [`Dtype`]s read, no name twice), and that the file's length is that of the header
//! and one record, before any data is read. Every refusal is an [`NpyError`].
//!
//! **Writing.** [`record_dictionary`] is the header literal of a list of fields, as
//! numpy writes it, and [`header`] its preamble and padding; [`file()`] is a whole small
//! file.
//!
//! ```
//! use sph1d::npy::{self, Dtype, Field};
//! let fields = [Field::array("x", Dtype::Float64, 2)];
//! let dictionary = npy::record_dictionary(&fields, false);
//! let bytes = npy::file(1, &dictionary, &[0u8; 16]).unwrap();
//! assert_eq!(bytes.len(), 128 + 16); // the header padded to a 64-byte boundary
//! ```

mod literal;

use std::fmt;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use literal::Literal;

/// The first six bytes of every NPY file.
pub const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// Bytes before the header text in version 1.0 (magic, version, `u16` length).
pub const PREAMBLE_V1: usize = 10;

/// The name of the field that may close a record with the `<u4` CRC-32 of each earlier
/// field's bytes, in field order: sph1d's snapshots end in one, and its readers check
/// it wherever they find it.
pub const CHECKSUM_FIELD: &str = "crc32";

/// The dtypes a field may have: little-endian numbers and byte strings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// `<f8`: a 64-bit float.
    Float64,
    /// `<u4`: a 32-bit unsigned integer.
    Unsigned32,
    /// `<u8`: a 64-bit unsigned integer.
    Unsigned64,
    /// `<i8`: a 64-bit signed integer.
    Signed64,
    /// `|u1`: a byte.
    Byte,
    /// `|S<n>`: a byte string of $n$ bytes.
    Bytes(usize),
}

impl Dtype {
    /// The dtype spelled as numpy writes it in a descr, if it is one read here.
    fn from_descr(text: &str) -> Option<Dtype> {
        match text {
            "<f8" => Some(Dtype::Float64),
            "<u4" => Some(Dtype::Unsigned32),
            "<u8" => Some(Dtype::Unsigned64),
            "<i8" => Some(Dtype::Signed64),
            "|u1" => Some(Dtype::Byte),
            _ => text
                .strip_prefix("|S")
                .and_then(|size| size.parse().ok())
                .map(Dtype::Bytes),
        }
    }

    /// Bytes of one element.
    pub fn size(self) -> usize {
        match self {
            Dtype::Float64 | Dtype::Unsigned64 | Dtype::Signed64 => 8,
            Dtype::Unsigned32 => 4,
            Dtype::Byte => 1,
            Dtype::Bytes(size) => size,
        }
    }
}

impl fmt::Display for Dtype {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Dtype::Float64 => write!(f, "<f8"),
            Dtype::Unsigned32 => write!(f, "<u4"),
            Dtype::Unsigned64 => write!(f, "<u8"),
            Dtype::Signed64 => write!(f, "<i8"),
            Dtype::Byte => write!(f, "|u1"),
            Dtype::Bytes(size) => write!(f, "|S{size}"),
        }
    }
}

/// One field of a record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    /// Its name.
    pub name: String,
    /// Its element type.
    pub dtype: Dtype,
    /// Its element count: `None` for a scalar, `Some(n)` for an array of `n`.
    pub count: Option<usize>,
}

impl Field {
    /// A scalar field.
    pub fn scalar(name: &str, dtype: Dtype) -> Field {
        Field {
            name: name.to_string(),
            dtype,
            count: None,
        }
    }

    /// A one-dimensional array of `count` elements.
    pub fn array(name: &str, dtype: Dtype, count: usize) -> Field {
        Field {
            name: name.to_string(),
            dtype,
            count: Some(count),
        }
    }

    /// Bytes of the field in the record, or `None` past `usize`.
    pub fn bytes(&self) -> Option<usize> {
        self.dtype.size().checked_mul(self.count.unwrap_or(1))
    }
}

impl fmt::Display for Field {
    /// The field as numpy writes it in a descr: `('x', '<f8', (3,))`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.count {
            None => write!(f, "('{}', '{}')", self.name, self.dtype),
            Some(count) => write!(f, "('{}', '{}', ({count},))", self.name, self.dtype),
        }
    }
}

/// Why a header does not describe one record.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HeaderProblem {
    /// The text is not a Python literal.
    #[error("header is not a Python literal: {what} at byte {at} (near `{near}`)")]
    Literal {
        /// What was found.
        what: String,
        /// Its byte offset in the header text.
        at: usize,
        /// The text there.
        near: String,
    },
    /// The literal is not a dictionary.
    #[error("the header is not a dictionary")]
    NotDictionary,
    /// The dictionary's keys are not numpy's three.
    #[error("the header's keys are {0}, not 'descr', 'fortran_order' and 'shape'")]
    Keys(String),
    /// The array is in Fortran order.
    #[error("'fortran_order' is {0}: a Fortran-ordered array is not read")]
    FortranOrder(String),
    /// The shape is not that of one record.
    #[error("'shape' is {0}: the file must hold one record, shape () or (1,)")]
    Shape(String),
    /// The descr is not a list of fields.
    #[error("'descr' is {0}, not a list of named fields [('x', '<f8', (N,)), ...]")]
    Descr(String),
    /// A descr entry is not a field.
    #[error("the descr entry {0} is not a tuple ('name', 'dtype'[, (count,)])")]
    Entry(String),
    /// A descr entry has no name and dtype.
    #[error("the descr entry {0} does not start with a field name and a dtype")]
    Unnamed(String),
    /// Two fields have one name.
    #[error("two fields are named `{0}`")]
    Duplicate(String),
}

/// Why an NPY file was refused. The caller names the file.
#[derive(Debug, thiserror::Error)]
pub enum NpyError {
    /// A file system operation failed.
    #[error("cannot {action}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is shorter than any NPY preamble.
    #[error("{} is too short for an NPY file", crate::counted(bytes, "byte"))]
    TooShort {
        /// Its length.
        bytes: u64,
    },
    /// The file does not start with the NPY magic.
    #[error("no NPY magic (not a .npy file)")]
    Magic,
    /// A version other than 1.0, 2.0 or 3.0.
    #[error("NPY version {major}.{minor}; 1.0, 2.0 and 3.0 are read")]
    Version {
        /// Major version.
        major: u8,
        /// Minor version.
        minor: u8,
    },
    /// The header length reaches past the end of the file.
    #[error("a header of {header} bytes runs past the end of the {bytes}-byte file")]
    HeaderPastEnd {
        /// The header length the preamble gives.
        header: u64,
        /// The file's length.
        bytes: u64,
    },
    /// A version 3.0 header that is not UTF-8.
    #[error("the header is not UTF-8")]
    Encoding,
    /// The header does not describe one record.
    #[error(transparent)]
    Header(#[from] HeaderProblem),
    /// A field has a dtype (or shape) that is not read.
    #[error(
        "field `{field}` has dtype `{dtype}`, which sph1d does not read (it reads <f8, <u4, \
         <u8, <i8, |u1 and |S<n>, as scalars or one-dimensional arrays, little-endian, \
         packed)"
    )]
    Dtype {
        /// The field.
        field: String,
        /// Its dtype (with its shape, when that is what is refused), as written.
        dtype: String,
    },
    /// The file's length is not that of its header and one record.
    #[error(
        "the file is {}, but its header describes {expected} (truncated or damaged)",
        crate::counted(bytes, "byte")
    )]
    Length {
        /// Its length.
        bytes: u64,
        /// The length its header describes.
        expected: u64,
    },
    /// The header describes a record larger than any file.
    #[error("the header describes more bytes than any file holds")]
    Oversized,
    /// A header to write does not fit the version's length field.
    #[error("a header of {0} bytes does not fit NPY version 1.0 (at most 65535)")]
    HeaderTooLong(usize),
}

/// What the header of an NPY file of one record describes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Header {
    /// The major version: 1, 2 or 3.
    pub version: u8,
    /// The record's fields, in order.
    pub fields: Vec<Field>,
    /// The offset of the record in the file.
    pub data_offset: u64,
}

impl Header {
    /// The offset of field `name` from the start of the record, if it is one.
    pub fn offset_of(&self, name: &str) -> Option<usize> {
        let at = self.fields.iter().position(|field| field.name == name)?;
        self.fields[..at].iter().map(|field| field.bytes()).sum()
    }

    /// The field named `name`.
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|field| field.name == name)
    }
}

fn io(action: &'static str) -> impl FnOnce(std::io::Error) -> NpyError {
    move |source| NpyError::Io { action, source }
}

/// Opens `path`, reads its preamble and header, and checks the file's length against
/// them: returns a reader at the start of the record, and the header.
pub fn open(path: &Path) -> Result<(BufReader<File>, Header), NpyError> {
    let file = crate::input::open(path).map_err(io("open"))?;
    let bytes = file.metadata().map_err(io("stat"))?.len();
    let mut reader = BufReader::new(file);
    let mut preamble = [0u8; 12];
    if bytes < PREAMBLE_V1 as u64 {
        return Err(NpyError::TooShort { bytes });
    }
    reader
        .read_exact(&mut preamble[..PREAMBLE_V1])
        .map_err(io("read"))?;
    if &preamble[..6] != MAGIC {
        return Err(NpyError::Magic);
    }
    let (major, minor) = (preamble[6], preamble[7]);
    let (prefix, header_len) = match (major, minor) {
        (1, 0) => (
            PREAMBLE_V1 as u64,
            u64::from(u16::from_le_bytes([preamble[8], preamble[9]])),
        ),
        (2 | 3, 0) if bytes >= 12 => {
            reader
                .read_exact(&mut preamble[PREAMBLE_V1..])
                .map_err(io("read"))?;
            let word = [8, 9, 10, 11].map(|k| preamble[k]);
            (12, u64::from(u32::from_le_bytes(word)))
        }
        (2 | 3, 0) => return Err(NpyError::TooShort { bytes }),
        _ => return Err(NpyError::Version { major, minor }),
    };
    if prefix + header_len > bytes {
        return Err(NpyError::HeaderPastEnd {
            header: header_len,
            bytes,
        });
    }
    let mut raw = vec![0u8; header_len as usize];
    reader.read_exact(&mut raw).map_err(io("read"))?;
    let text = match major {
        3 => String::from_utf8(raw).map_err(|_| NpyError::Encoding)?,
        _ => raw.iter().map(|&b| char::from(b)).collect(),
    };
    let fields = record_fields(&text)?;
    let expected = fields
        .iter()
        .try_fold(prefix + header_len, |sum, field| {
            sum.checked_add(u64::try_from(field.bytes()?).ok()?)
        })
        .ok_or(NpyError::Oversized)?;
    if bytes != expected {
        return Err(NpyError::Length { bytes, expected });
    }
    let header = Header {
        version: major,
        fields,
        data_offset: prefix + header_len,
    };
    Ok((reader, header))
}

/// The fields of the record a header text describes, in order.
fn record_fields(text: &str) -> Result<Vec<Field>, NpyError> {
    let Literal::Dict(pairs) = literal::parse(text)? else {
        return Err(HeaderProblem::NotDictionary.into());
    };
    let key = |name: &str| {
        pairs
            .iter()
            .find(|(k, _)| *k == Literal::Text(name.to_string()))
            .map(|(_, value)| value)
    };
    let mut keys: Vec<String> = pairs.iter().map(|(k, _)| k.to_string()).collect();
    keys.sort();
    if keys != ["'descr'", "'fortran_order'", "'shape'"] {
        return Err(HeaderProblem::Keys(keys.join(", ")).into());
    }
    let shown = |value: Option<&Literal>| value.map_or("missing".to_string(), Literal::to_string);
    if key("fortran_order") != Some(&Literal::Bool(false)) {
        return Err(HeaderProblem::FortranOrder(shown(key("fortran_order"))).into());
    }
    match key("shape") {
        Some(Literal::Tuple(dims)) if dims.is_empty() || dims == &[Literal::Whole(1)] => {}
        other => return Err(HeaderProblem::Shape(shown(other)).into()),
    }
    let Some(Literal::List(items)) = key("descr") else {
        let descr = key("descr").map_or(String::new(), Literal::to_string);
        return Err(HeaderProblem::Descr(descr).into());
    };
    let mut fields: Vec<Field> = Vec::with_capacity(items.len());
    for item in items {
        let field = field(item)?;
        if fields.iter().any(|earlier| earlier.name == field.name) {
            return Err(HeaderProblem::Duplicate(field.name).into());
        }
        fields.push(field);
    }
    Ok(fields)
}

/// One descr entry, `('name', 'dtype')` or `('name', 'dtype', (count,))`.
fn field(item: &Literal) -> Result<Field, NpyError> {
    let refuse = |name: &str, dtype: String| NpyError::Dtype {
        field: name.to_string(),
        dtype,
    };
    let Literal::Tuple(parts) = item else {
        return Err(HeaderProblem::Entry(item.to_string()).into());
    };
    let (Some(Literal::Text(name)), Some(dtype)) = (parts.first(), parts.get(1)) else {
        return Err(HeaderProblem::Unnamed(item.to_string()).into());
    };
    let Literal::Text(dtype_text) = dtype else {
        return Err(refuse(name, dtype.to_string()));
    };
    let Some(dtype) = Dtype::from_descr(dtype_text) else {
        return Err(refuse(name, dtype_text.clone()));
    };
    let count = match parts.get(2..) {
        Some([]) => None,
        Some([Literal::Tuple(dims)]) => match dims.as_slice() {
            [Literal::Whole(count)] if *count >= 0 => usize::try_from(*count).ok(),
            _ => None,
        }
        .map(Some)
        .ok_or_else(|| refuse(name, format!("{dtype_text}, shape {}", parts[2])))?,
        _ => return Err(refuse(name, item.to_string())),
    };
    Ok(Field {
        name: name.clone(),
        dtype,
        count,
    })
}

/// The header literal numpy writes for a record of `fields`: shape `()`, or `(1,)`
/// when `one_element` (an array of one record).
pub fn record_dictionary(fields: &[Field], one_element: bool) -> String {
    let descr: Vec<String> = fields.iter().map(Field::to_string).collect();
    let shape = if one_element { "(1,)" } else { "()" };
    format!(
        "{{'descr': [{}], 'fortran_order': False, 'shape': {shape}, }}",
        descr.join(", ")
    )
}

/// The preamble and header of an NPY file of `version` (1, 2 or 3) holding
/// `dictionary`: magic, version, length, and the text padded with spaces and a newline
/// so that the data starts on a 64-byte boundary, as numpy writes it.
pub fn header(version: u8, dictionary: &str) -> Result<Vec<u8>, NpyError> {
    let prefix = if version == 1 { PREAMBLE_V1 } else { 12 };
    let unpadded = prefix + dictionary.len() + 1;
    let padding = unpadded.next_multiple_of(64) - unpadded;
    let length = dictionary.len() + padding + 1;
    let mut bytes = MAGIC.to_vec();
    bytes.extend([version, 0]);
    match version {
        1 => {
            let length = u16::try_from(length).map_err(|_| NpyError::HeaderTooLong(length))?;
            bytes.extend(length.to_le_bytes());
        }
        _ => bytes.extend((length as u32).to_le_bytes()),
    }
    bytes.extend(dictionary.as_bytes());
    bytes.extend(std::iter::repeat_n(b' ', padding));
    bytes.push(b'\n');
    Ok(bytes)
}

/// A whole NPY file: [`header`], then `data`.
pub fn file(version: u8, dictionary: &str, data: &[u8]) -> Result<Vec<u8>, NpyError> {
    let mut bytes = header(version, dictionary)?;
    bytes.extend_from_slice(data);
    Ok(bytes)
}

/// A whole NPY file of `version` holding one record of `columns`, each field with its
/// bytes in order, as `np.save` writes a structured scalar (or, `one_element`, an
/// array of one record).
pub fn record_file(
    version: u8,
    columns: &[(Field, Vec<u8>)],
    one_element: bool,
) -> Result<Vec<u8>, NpyError> {
    let fields: Vec<Field> = columns.iter().map(|(field, _)| field.clone()).collect();
    let data: Vec<u8> = columns
        .iter()
        .flat_map(|(_, bytes)| bytes.clone())
        .collect();
    file(version, &record_dictionary(&fields, one_element), &data)
}

#[cfg(test)]
mod tests;
