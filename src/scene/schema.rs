//! The raw TOML of a scene, checked against [`KEYS`] before it is read into a
//! [`super::Scene`], so that no message names a Rust type: a key that is not a scene
//! key is refused with the keys it was probably meant to be ([`crate::did_you_mean`]);
//! a value of the wrong type is refused in plain words (a whole number, a number, true
//! or false, one of the choices, with a "did you mean"), naming the key and the value;
//! and a whole number written as a float or in scientific notation (`particles = 1e4`,
//! [`crate::whole_number`]) is taken as that integer.

use super::error::{invalid, SceneError};
use super::keys::{plain, Key, KEYS};

/// The tables of keys a scene has; `region` is an array of them (`[[region]]`).
const TABLES: [&str; 5] = ["left", "right", "region", "wave", "sph"];

/// Checks every key and value of a scene's `table` (from `origin`, for messages), and
/// writes the whole numbers given as floats as integers.
pub(super) fn check_table(table: &mut toml::Table, origin: &str) -> Result<(), SceneError> {
    required("", table, origin)?;
    for (name, value) in table.iter_mut() {
        match (name.as_str(), value) {
            ("region", toml::Value::Array(regions)) => {
                for region in regions {
                    match region {
                        toml::Value::Table(keys) => check_keys("region", keys, origin)?,
                        other => {
                            return Err(invalid("region", &*other, "must be a [[region]] table"))
                        }
                    }
                }
            }
            (table_name, toml::Value::Table(keys)) if TABLES.contains(&table_name) => {
                check_keys(table_name, keys, origin)?
            }
            (table_name, other) if TABLES.contains(&table_name) => {
                let form = match table_name {
                    "region" => "[[region]] tables".to_string(),
                    _ => format!("a table [{table_name}]"),
                };
                return Err(invalid(table_name, &*other, &format!("must be {form}")));
            }
            (key, value) => check_value(known(key, origin)?, value)?,
        }
    }
    Ok(())
}

/// Checks the keys of the table `prefix` (`sph`, `left`, ..., or one region).
fn check_keys(prefix: &str, table: &mut toml::Table, origin: &str) -> Result<(), SceneError> {
    required(prefix, table, origin)?;
    for (name, value) in table.iter_mut() {
        check_value(known(&format!("{prefix}.{name}"), origin)?, value)?;
    }
    Ok(())
}

/// Refuses a `table` (the scene's, `prefix` empty, or a table of keys) without one of
/// its required keys: the scene's `required` ones, and in a table of a form of initial
/// state (`[left]`, `[wave]`, a `[[region]]`) those of that form without a default.
fn required(prefix: &str, table: &toml::Table, origin: &str) -> Result<(), SceneError> {
    let missing = KEYS.iter().find(|key| {
        let (table_name, name) = key.key.rsplit_once('.').unwrap_or(("", key.key));
        let needed = match prefix {
            "" => key.default == "required",
            _ => key.default == "form",
        };
        table_name == prefix && needed && !table.contains_key(name)
    });
    match missing {
        Some(key) => Err(SceneError::Parse {
            origin: origin.to_string(),
            message: match prefix {
                "" => format!("the key `{}` is required", key.key),
                "region" => format!("each [[region]] needs `{}`", key.key),
                table_name => format!("[{table_name}] needs `{}`", key.key),
            },
        }),
        None => Ok(()),
    }
}

/// The scene key `key` (dotted, `sph.kernel`), or its refusal with the keys it was
/// probably meant to be.
pub(super) fn known(key: &str, origin: &str) -> Result<&'static Key, SceneError> {
    KEYS.iter()
        .find(|known| known.key == key)
        .ok_or_else(|| SceneError::UnknownKey {
            key: key.to_string(),
            origin: origin.to_string(),
        })
}

/// "; did you mean `sph.kernel`?" for `sph.kernal`: the close keys, or, when none is,
/// those whose last part is close to its last part (`density` of `left.density`),
/// preferring its own table.
pub(super) fn hint(key: &str) -> String {
    let names: Vec<&str> = KEYS.iter().map(|known| known.key).collect();
    let close = crate::did_you_mean_text(key, &names);
    if !close.is_empty() {
        return close;
    }
    let (table, last) = key.rsplit_once('.').unwrap_or(("", key));
    let lasts: Vec<&str> = names
        .iter()
        .map(|n| n.rsplit('.').next().unwrap_or(n))
        .collect();
    let close_lasts = crate::did_you_mean(last, &lasts);
    let candidates: Vec<&str> = names
        .iter()
        .zip(&lasts)
        .filter(|(_, l)| close_lasts.contains(l))
        .map(|(n, _)| *n)
        .collect();
    let own: Vec<&str> = candidates
        .iter()
        .copied()
        .filter(|n| n.rsplit_once('.').is_some_and(|(t, _)| t == table))
        .collect();
    let chosen = if own.is_empty() { candidates } else { own };
    let quoted: Vec<String> = chosen.iter().map(|n| format!("`{n}`")).collect();
    match quoted.len() {
        0 => String::new(),
        1 => format!("; did you mean {}?", quoted[0]),
        n => format!(
            "; did you mean {} or {}?",
            quoted[..n - 1].join(", "),
            quoted[n - 1]
        ),
    }
}

/// The values a string key takes, from its valid range (`"grid"`, `"sort"`); `None` for
/// a key of free text (`name`, `initial`).
pub fn choices(key: &Key) -> Option<Vec<&'static str>> {
    if key.kind != "string" || key.range.is_empty() {
        return None;
    }
    key.range
        .split(", ")
        .map(|item| item.strip_prefix("`\"")?.strip_suffix("\"`"))
        .collect()
}

/// Checks `value` against the type of `key`, and writes a whole number given as a
/// float (`1e4`) as an integer.
pub(super) fn check_value(key: &Key, value: &mut toml::Value) -> Result<(), SceneError> {
    use toml::Value;
    let refuse = |value: &Value, expected: String| Err(invalid(key.key, value, &expected));
    let range = plain(key.range);
    match (key.kind, &*value) {
        ("float", Value::Float(_) | Value::Integer(_)) => Ok(()),
        ("float", other) => refuse(other, "must be a number".to_string()),
        ("integer", Value::Integer(n)) if *n >= 0 => Ok(()),
        ("integer", Value::Float(x)) if x.fract() == 0.0 && (0.0..9.2e18).contains(x) => {
            *value = Value::Integer(*x as i64);
            Ok(())
        }
        ("integer", other) => {
            let range = match range.starts_with('[') {
                true => format!("in {range}"),
                false => range,
            };
            refuse(other, format!("must be a whole number {range}"))
        }
        ("boolean", Value::Boolean(_)) => Ok(()),
        ("boolean", other) => refuse(other, "must be true or false".to_string()),
        ("[float, float]", Value::Array(items))
            if items
                .iter()
                .all(|item| matches!(item, Value::Float(_) | Value::Integer(_))) =>
        {
            Ok(())
        }
        ("[float, float]", other) => refuse(other, "must be two numbers [A, B]".to_string()),
        (_, Value::String(text)) => match choices(key) {
            Some(values) if !values.contains(&text.as_str()) => refuse(
                &*value,
                format!(
                    "must be one of {}{}",
                    values.join(", "),
                    crate::did_you_mean_text(text, &values)
                ),
            ),
            _ => Ok(()),
        },
        (_, other) => match choices(key) {
            Some(values) => refuse(other, format!("must be one of {}", values.join(", "))),
            None => refuse(other, "must be text in quotes".to_string()),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(name: &str) -> &'static Key {
        known(name, "test").unwrap()
    }

    #[test]
    fn unknown_keys_name_the_close_ones() {
        let error = known("sph.kernal", "t").unwrap_err().to_string();
        assert!(error.contains("did you mean `sph.kernel`?"), "{error}");
        let error = known("kernel", "t").unwrap_err().to_string();
        assert!(error.contains("did you mean `sph.kernel`?"), "{error}");
        let error = known("left.densty", "t").unwrap_err().to_string();
        assert!(error.contains("did you mean `left.density`?"), "{error}");
        let error = known("colour", "t").unwrap_err().to_string();
        assert!(!error.contains("did you mean"), "{error}");
    }

    #[test]
    fn missing_keys_are_named() {
        let mut wave: toml::Table = "name = \"w\"\nlength = 1.0\nt_end = 1.0\n\
            snapshot_every = 1.0\n[wave]\ndensity = 1.0\npressure = 1.0\n"
            .parse()
            .unwrap();
        let error = check_table(&mut wave, "t").unwrap_err().to_string();
        assert!(error.contains("[wave] needs `wave.amplitude`"), "{error}");
        let mut bare: toml::Table = "name = \"w\"\nlength = 1.0\n".parse().unwrap();
        let error = check_table(&mut bare, "t").unwrap_err().to_string();
        assert!(error.contains("the key `t_end` is required"), "{error}");
    }

    #[test]
    fn values_are_checked_in_plain_words() {
        let mut whole = toml::Value::Float(1e4);
        check_value(key("particles"), &mut whole).unwrap();
        assert_eq!(whole, toml::Value::Integer(10_000));
        for bad in [toml::Value::Float(1.5), toml::Value::String("1e400".into())] {
            let error = check_value(key("particles"), &mut bad.clone())
                .unwrap_err()
                .to_string();
            assert!(error.contains("must be a whole number"), "{error}");
        }
        let mut text = toml::Value::String("abc".into());
        let error = check_value(key("gamma"), &mut text)
            .unwrap_err()
            .to_string();
        assert!(error.contains("must be a number"), "{error}");
        let mut kernel = toml::Value::String("wendland".into());
        let error = check_value(key("sph.kernel"), &mut kernel)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("did you mean `wendland-c2` or `wendland-c4`?"),
            "{error}"
        );
        assert_eq!(choices(key("sph.finder")), Some(vec!["grid", "sort"]));
        assert_eq!(choices(key("name")), None);
    }
}
