//! The Python literal of an NPY header, parsed as numpy writes it: `{'descr': [('name',
//! 'dtype'), ('name', 'dtype', (count,)), ...], 'fortran_order': False, 'shape': (), }`.
//!
//! A small recursive-descent parser: strings (with the escapes Python's `repr` writes
//! for a field name), whole numbers (Python 2's `3L` too), `True`, `False`, `None`,
//! tuples, lists and dictionaries, nested at most [`MAX_DEPTH`] deep. `(x)` is `x`
//! itself and `(x,)` a tuple of one, as in Python.

use std::fmt;

use super::HeaderProblem;

/// Deepest nesting of brackets the parser follows (a descr needs 4).
pub(super) const MAX_DEPTH: usize = 16;

/// A Python literal.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Literal {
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

    fn error(&self, what: &str) -> HeaderProblem {
        HeaderProblem::Literal {
            what: what.to_string(),
            at: self.at,
            near: self.rest().chars().take(24).collect(),
        }
    }

    fn value(&mut self, depth: usize) -> Result<Literal, HeaderProblem> {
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
    fn text_literal(&mut self, quote: char) -> Result<Literal, HeaderProblem> {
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
    fn sequence(&mut self, open: char, depth: usize) -> Result<Literal, HeaderProblem> {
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
pub(super) fn parse(text: &str) -> Result<Literal, HeaderProblem> {
    let mut parser = Parser { text, at: 0 };
    let value = parser.value(0)?;
    parser.skip_space();
    match parser.rest().is_empty() {
        true => Ok(value),
        false => Err(parser.error("text after the dictionary")),
    }
}
