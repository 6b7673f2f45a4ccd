//! The header of an NPY file holding one structured record, parsed as the Python literal
//! numpy writes: `{'descr': [('name', 'dtype'), ('name', 'dtype', (count,)), ...],
//! 'fortran_order': False, 'shape': (), }`.
//!
//! The literal is read by a small recursive-descent parser (strings, whole numbers,
//! `True`, `False`, `None`, tuples, lists and dictionaries, nested at most
//! [`MAX_DEPTH`] deep), then checked: `descr` must be a list of fields, each a scalar
//! or a one-dimensional array of a dtype in [`Dtype`]; `fortran_order` must be `False`;
//! `shape` must be `()` or `(1,)`. Fields are packed, as numpy lays out a list descr:
//! field $k$ starts at $\sum_{j<k} s_j c_j$ bytes into the record, with $s_j$ the
//! item size and $c_j$ the element count (1 for a scalar).

use std::fmt;

/// Deepest nesting of brackets the parser follows (a descr needs 4).
pub(super) const MAX_DEPTH: usize = 16;

/// A Python literal.
#[derive(Clone, Debug, PartialEq)]
enum Literal {
    Text(String),
    Whole(i128),
    Bool(bool),
    None,
    Tuple(Vec<Literal>),
    List(Vec<Literal>),
    Dict(Vec<(Literal, Literal)>),
}

impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let join = |items: &[Literal]| {
            items
                .iter()
                .map(Literal::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Literal::Text(text) => write!(f, "'{text}'"),
            Literal::Whole(value) => write!(f, "{value}"),
            Literal::Bool(true) => write!(f, "True"),
            Literal::Bool(false) => write!(f, "False"),
            Literal::None => write!(f, "None"),
            Literal::Tuple(items) if items.len() == 1 => write!(f, "({},)", items[0]),
            Literal::Tuple(items) => write!(f, "({})", join(items)),
            Literal::List(items) => write!(f, "[{}]", join(items)),
            Literal::Dict(pairs) => {
                let pairs: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}: {v}")).collect();
                write!(f, "{{{}}}", pairs.join(", "))
            }
        }
    }
}

/// A cursor over the header text.
struct Parser<'a> {
    text: &'a str,
    at: usize,
}

impl Parser<'_> {
    fn rest(&self) -> &str {
        &self.text[self.at..]
    }

    fn skip_space(&mut self) {
        let rest = self.rest();
        self.at += rest.len() - rest.trim_start().len();
    }

    /// Consumes `token` (after white space) if it comes next.
    fn eat(&mut self, token: char) -> bool {
        self.skip_space();
        match self.rest().starts_with(token) {
            true => {
                self.at += token.len_utf8();
                true
            }
            false => false,
        }
    }

    fn error(&self, what: &str) -> String {
        let near: String = self.rest().chars().take(24).collect();
        format!(
            "header is not a Python literal: {what} at byte {} (near `{near}`)",
            self.at
        )
    }

    fn value(&mut self, depth: usize) -> Result<Literal, String> {
        if depth > MAX_DEPTH {
            return Err(self.error(&format!("brackets nested deeper than {MAX_DEPTH}")));
        }
        self.skip_space();
        let rest = self.rest();
        let Some(first) = rest.chars().next() else {
            return Err(self.error("the text ends where a value should be"));
        };
        match first {
            '\'' | '"' => self.text_literal(first),
            '(' | '[' | '{' => {
                self.at += 1;
                self.sequence(first, depth)
            }
            '-' | '0'..='9' => {
                let digits = 1 + rest[1..]
                    .find(|c: char| !c.is_ascii_digit())
                    .unwrap_or(rest.len() - 1);
                let value = rest[..digits]
                    .parse::<i128>()
                    .map_err(|_| self.error("a malformed whole number"))?;
                self.at += digits;
                // Python 2's numpy wrote long integers as `3L`.
                self.at += usize::from(self.rest().starts_with('L'));
                Ok(Literal::Whole(value))
            }
            _ => {
                for (word, literal) in [
                    ("True", Literal::Bool(true)),
                    ("False", Literal::Bool(false)),
                    ("None", Literal::None),
                ] {
                    if rest.starts_with(word) {
                        self.at += word.len();
                        return Ok(literal);
                    }
                }
                Err(self.error("an unexpected character"))
            }
        }
    }

    /// A quoted string, with the escapes Python's `repr` writes for a field name.
    fn text_literal(&mut self, quote: char) -> Result<Literal, String> {
        let mut text = String::new();
        let mut chars = self.rest().char_indices().skip(1);
        while let Some((offset, c)) = chars.next() {
            match c {
                c if c == quote => {
                    self.at += offset + 1;
                    return Ok(Literal::Text(text));
                }
                '\\' => match chars.next().map(|(_, c)| c) {
                    Some(c @ ('\\' | '\'' | '"')) => text.push(c),
                    Some('n') => text.push('\n'),
                    Some('t') => text.push('\t'),
                    _ => return Err(self.error("an escape sequence sph1d does not read")),
                },
                c => text.push(c),
            }
        }
        Err(self.error("a string that is never closed"))
    }

    /// The items of a tuple, list or dictionary, after its opening bracket.
    fn sequence(&mut self, open: char, depth: usize) -> Result<Literal, String> {
        let close = match open {
            '(' => ')',
            '[' => ']',
            _ => '}',
        };
        let mut items = Vec::new();
        let mut pairs = Vec::new();
        let mut trailing_comma = false;
        while !self.eat(close) {
            let item = self.value(depth + 1)?;
            if open == '{' {
                if !self.eat(':') {
                    return Err(self.error("a dictionary key without `:`"));
                }
                pairs.push((item, self.value(depth + 1)?));
            } else {
                items.push(item);
            }
            trailing_comma = self.eat(',');
            if !trailing_comma && !self.eat(close) {
                return Err(self.error(&format!("neither `,` nor `{close}`")));
            }
            if !trailing_comma {
                break;
            }
        }
        Ok(match open {
            // `(x)` is x itself; `(x,)` a tuple of one.
            '(' if items.len() == 1 && !trailing_comma => items.remove(0),
            '(' => Literal::Tuple(items),
            '[' => Literal::List(items),
            _ => Literal::Dict(pairs),
        })
    }
}

/// Parses a whole header text (a trailing newline and padding are allowed).
fn parse(text: &str) -> Result<Literal, String> {
    let mut parser = Parser { text, at: 0 };
    let value = parser.value(0)?;
    parser.skip_space();
    match parser.rest().is_empty() {
        true => Ok(value),
        false => Err(parser.error("text after the dictionary")),
    }
}

/// The dtypes a field may have: little-endian numbers and byte strings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Dtype {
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
    /// The dtype spelled as numpy writes it in a descr, if sph1d reads it.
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
    pub(super) fn size(self) -> usize {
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

/// One field of the record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Field {
    /// Its name.
    pub name: String,
    /// Its element type.
    pub dtype: Dtype,
    /// Its element count: `None` for a scalar, `Some(n)` for an array of `n`.
    pub count: Option<usize>,
}

impl Field {
    /// Bytes of the field in the record, or `None` past `usize`.
    pub(super) fn bytes(&self) -> Option<usize> {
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

/// Why a header was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum HeaderProblem {
    /// The header is not the dictionary of one record.
    Format(String),
    /// A field's dtype (or shape) is not one sph1d reads.
    Dtype {
        /// The field's name.
        field: String,
        /// Its dtype (with its shape, when that is what is refused), as written.
        dtype: String,
    },
}

/// The fields of the record a header describes, in order.
pub(super) fn record_fields(text: &str) -> Result<Vec<Field>, HeaderProblem> {
    let format = |reason: String| HeaderProblem::Format(reason);
    let Literal::Dict(pairs) = parse(text).map_err(format)? else {
        return Err(format("the header is not a dictionary".to_string()));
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
        return Err(format(format!(
            "the header's keys are {}, not 'descr', 'fortran_order' and 'shape'",
            keys.join(", ")
        )));
    }
    match key("fortran_order") {
        Some(Literal::Bool(false)) => {}
        other => {
            return Err(format(format!(
                "'fortran_order' is {}: a Fortran-ordered array is not read",
                other.map_or("missing".to_string(), Literal::to_string)
            )))
        }
    }
    match key("shape") {
        Some(Literal::Tuple(dims)) if dims.is_empty() || dims == &[Literal::Whole(1)] => {}
        other => {
            return Err(format(format!(
                "'shape' is {}: the file must hold one record, shape () or (1,)",
                other.map_or("missing".to_string(), Literal::to_string)
            )))
        }
    }
    let Some(Literal::List(items)) = key("descr") else {
        let descr = key("descr").map_or(String::new(), Literal::to_string);
        return Err(format(format!(
            "'descr' is {descr}, not a list of named fields [('x', '<f8', (N,)), ...]"
        )));
    };
    let mut fields: Vec<Field> = Vec::with_capacity(items.len());
    for item in items {
        let field = field(item)?;
        if fields.iter().any(|earlier| earlier.name == field.name) {
            return Err(format(format!("two fields are named `{}`", field.name)));
        }
        fields.push(field);
    }
    Ok(fields)
}

/// One descr entry, `('name', 'dtype')` or `('name', 'dtype', (count,))`.
fn field(item: &Literal) -> Result<Field, HeaderProblem> {
    let refuse = |name: &str, dtype: String| HeaderProblem::Dtype {
        field: name.to_string(),
        dtype,
    };
    let Literal::Tuple(parts) = item else {
        return Err(HeaderProblem::Format(format!(
            "the descr entry {item} is not a tuple ('name', 'dtype'[, (count,)])"
        )));
    };
    let (Some(Literal::Text(name)), Some(dtype)) = (parts.first(), parts.get(1)) else {
        return Err(HeaderProblem::Format(format!(
            "the descr entry {item} does not start with a field name and a dtype"
        )));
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
