//! Value parsers of the command-line options: each checks its range while parsing, so
//! that a bad value is reported as clap reports any other, naming the flag, the value
//! and the valid range (`invalid value '-1' for '--t-end <T_END>': must be finite
//! and > 0`). Negative numbers reach these parsers (the options allow them) instead of
//! being taken for unknown flags, and an integer too large for its type gets the same
//! message as one below the range.

/// The largest step count a scene can hold: TOML integers are signed 64-bit.
pub const MAX_STEPS: u64 = i64::MAX as u64;

/// A whole number in `[min, max]`, as `T`, in plain or scientific notation (`10000`,
/// `1e4`: [`crate::whole_number`]); `max = u64::MAX` means no upper bound.
pub fn whole<T>(
    min: u64,
    max: u64,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: TryFrom<u64> + Clone + Send + Sync + 'static,
{
    move |text: &str| {
        let range = match max {
            u64::MAX => format!("must be a whole number >= {min}"),
            _ => format!("must be a whole number in [{min}, {max}]"),
        };
        match crate::whole_number(text) {
            Some(n) if n >= i128::from(min) && n <= i128::from(max) => {
                T::try_from(n as u64).map_err(|_| range)
            }
            _ => Err(range),
        }
    }
}

/// A float, checked by `admits`; `range` says what it admits.
fn float(text: &str, admits: impl Fn(f64) -> bool, range: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if admits(x) => Ok(x),
        Ok(_) => Err(range.to_string()),
        Err(_) => Err(format!("not a number; {range}")),
    }
}

/// A finite float > 0 (times and intervals).
pub fn positive(text: &str) -> Result<f64, String> {
    float(text, |x| x > 0.0 && x.is_finite(), "must be finite and > 0")
}

/// A finite float >= 0 (a time to sample at).
pub fn non_negative(text: &str) -> Result<f64, String> {
    float(
        text,
        |x| x >= 0.0 && x.is_finite(),
        "must be finite and >= 0",
    )
}

/// A fraction in [0, 1) (`--time-step-floor`).
pub fn fraction(text: &str) -> Result<f64, String> {
    float(
        text,
        |x| (0.0..1.0).contains(&x),
        "must be in [0, 1) (a fraction of t_end)",
    )
}

/// Any finite float (window bounds).
pub fn finite(text: &str) -> Result<f64, String> {
    float(text, f64::is_finite, "must be a finite number")
}

/// A scene argument: any text (a built-in name or a path to a TOML file), offering the
/// built-in names ([`crate::scene::BUILT_IN`]) as its possible values, so that `--help`
/// lists them and the completion scripts complete them. Unlike clap's possible values
/// these are not the only ones accepted.
#[derive(Clone, Copy, Debug, Default)]
pub struct SceneName;

impl clap::builder::TypedValueParser for SceneName {
    type Value = String;

    fn parse_ref(
        &self,
        command: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<String, clap::Error> {
        clap::builder::StringValueParser::new().parse_ref(command, arg, value)
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(
            crate::scene::BUILT_IN
                .iter()
                .map(|(name, _)| clap::builder::PossibleValue::new(*name)),
        ))
    }
}

/// A choice among the variants of `T`, as `#[arg(value_enum)]` parses it, with the
/// help of each variant in plain text: the variants' doc comments are written for
/// rustdoc, and `$2h$` or a `[link]` would reach `--help` as they are ([`plain`]).
#[derive(Clone, Debug)]
pub struct Choice<T: clap::ValueEnum + Clone + Send + Sync + 'static>(
    clap::builder::EnumValueParser<T>,
);

/// [`Choice`] of `T`.
pub fn choice<T: clap::ValueEnum + Clone + Send + Sync + 'static>() -> Choice<T> {
    Choice(clap::builder::EnumValueParser::new())
}

impl<T: clap::ValueEnum + Clone + Send + Sync + 'static> clap::builder::TypedValueParser
    for Choice<T>
{
    type Value = T;

    fn parse_ref(
        &self,
        command: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        self.0.parse_ref(command, arg, value)
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(
            T::value_variants()
                .iter()
                .filter_map(clap::ValueEnum::to_possible_value)
                .map(
                    |value| match value.get_help().map(|help| plain(&help.to_string())) {
                        Some(help) => value.help(help),
                        None => value,
                    },
                ),
        ))
    }
}

/// Rustdoc text as plain text for `--help`: math without its `$` delimiters (`$2h$`
/// is `2h`, `$\Pi_{ij}$` is `Π_ij`), links and code without brackets and backquotes.
pub fn plain(doc: &str) -> String {
    let mut text = String::new();
    let mut rest = doc;
    // `[`name`](target)` or `[`name`]` -> name.
    while let Some(open) = rest.find('[') {
        text.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        match after.find(']') {
            Some(close) if after[..close].starts_with('`') => {
                text.push_str(&after[..close]);
                rest = &after[close + 1..];
                if rest.starts_with('(') {
                    rest = rest.find(')').map_or("", |end| &rest[end + 1..]);
                }
            }
            _ => {
                text.push('[');
                rest = after;
            }
        }
    }
    text.push_str(rest);
    let symbols = [
        ("\\Pi", "Π"),
        ("\\eta", "η"),
        ("\\rho", "ρ"),
        ("\\alpha", "α"),
        ("\\beta", "β"),
        ("\\Delta ", "Δ"),
        ("\\Delta", "Δ"),
        ("\\varphi", "φ"),
        ("\\,", " "),
        ("_{", "_"),
        ("^{", "^"),
        ("}", ""),
        ("{", ""),
        ("$", ""),
        ("`", ""),
    ];
    for (tex, shown) in symbols {
        text = text.replace(tex, shown);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_checked_and_named() {
        let threads = whole::<u16>(1, u16::MAX as u64);
        assert_eq!(threads("4"), Ok(4));
        assert_eq!(threads("1e3"), Ok(1000));
        assert_eq!(threads("2.5e1"), Ok(25));
        for bad in ["0", "-2", "65536", "1.5", "many", "1e-3", "1e400", "7e4"] {
            assert_eq!(
                threads(bad),
                Err("must be a whole number in [1, 65535]".to_string()),
                "{bad}"
            );
        }
        let steps = whole::<u64>(1, MAX_STEPS);
        assert_eq!(steps("9223372036854775807"), Ok(MAX_STEPS));
        assert!(steps("18446744073709551615")
            .unwrap_err()
            .contains("[1, 9223372036854775807]"));
        let particles = whole::<usize>(1, u64::MAX);
        assert_eq!(
            particles("-5"),
            Err("must be a whole number >= 1".to_string())
        );
        assert_eq!(positive("0.1"), Ok(0.1));
        for bad in ["-1", "0", "nan", "inf"] {
            assert_eq!(positive(bad), Err("must be finite and > 0".to_string()));
        }
        assert!(positive("soon").unwrap_err().starts_with("not a number"));
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(non_negative("-0.5").is_err());
        assert_eq!(fraction("0"), Ok(0.0));
        assert!(fraction("1").is_err());
        assert_eq!(finite("-1"), Ok(-1.0));
        assert!(finite("nan").is_err());
    }
}
