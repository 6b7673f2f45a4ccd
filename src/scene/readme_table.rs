//! The README's scene-key table checked against the schema: every key the serde structs
//! accept has a row, the keys it calls required are required, and each listed default is
//! the one the code uses. Keys whose default cell says `form` belong to one form of
//! initial state ([`super::Profile`]): the seed's form is added to the required keys.

use super::{Region, Scene, SoundWave, SphSettings};
use crate::gas::FluidState;

/// The field names a `Deserialize` struct asks its deserializer for: the derive
/// passes them to `deserialize_struct`, which this deserializer captures and stops.
fn struct_fields<T: serde::de::DeserializeOwned>() -> &'static [&'static str] {
    #[derive(Debug)]
    struct Stop(Option<&'static [&'static str]>);
    impl std::fmt::Display for Stop {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "field names captured")
        }
    }
    impl std::error::Error for Stop {}
    impl serde::de::Error for Stop {
        fn custom<M: std::fmt::Display>(_: M) -> Self {
            Stop(None)
        }
    }
    struct FieldNames;
    impl<'de> serde::Deserializer<'de> for FieldNames {
        type Error = Stop;
        fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop(None))
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Stop> {
            Err(Stop(Some(fields)))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map
            enum identifier ignored_any
        }
    }
    match T::deserialize(FieldNames) {
        Err(Stop(Some(fields))) => fields,
        _ => panic!("not a struct"),
    }
}

/// Every key the schema accepts, dotted (`sph.eta`), from the serde structs.
fn schema_keys() -> std::collections::BTreeSet<String> {
    let tables = [
        ("left", struct_fields::<FluidState>()),
        ("right", struct_fields::<FluidState>()),
        ("region", struct_fields::<Region>()),
        ("wave", struct_fields::<SoundWave>()),
        ("sph", struct_fields::<SphSettings>()),
    ];
    // Every table of a built-in scene is named above.
    for (name, _) in super::BUILT_IN {
        let scene = toml::Table::try_from(Scene::load(name).unwrap()).unwrap();
        for (key, value) in &scene {
            let nested = value.is_table() || value.as_array().is_some_and(|a| a[0].is_table());
            assert!(
                !nested || tables.iter().any(|(table, _)| table == key),
                "the scene's tables changed ({name} has `{key}`): update this test"
            );
        }
    }
    let mut keys = std::collections::BTreeSet::new();
    for field in struct_fields::<Scene>() {
        match tables.iter().find(|(table, _)| table == field) {
            Some((table, sub)) => keys.extend(sub.iter().map(|key| format!("{table}.{key}"))),
            None => {
                keys.insert(field.to_string());
            }
        }
    }
    keys
}

/// The rows `(key, default)` of the README's scene-key table: the table under the
/// heading `## Scene keys`, rows starting with a backquoted key.
fn readme_key_rows() -> Vec<(String, String)> {
    let readme = include_str!("../../README.md");
    let section = readme
        .split("\n## ")
        .find(|section| section.starts_with("Scene keys"))
        .expect("README.md has a `## Scene keys` section");
    section
        .lines()
        .filter(|line| line.starts_with("| `"))
        .map(|line| {
            // `\|` is a literal bar inside a cell.
            let cells: Vec<String> = line
                .replace("\\|", "\u{0}")
                .split('|')
                .map(|cell| cell.trim().replace('\u{0}', "|"))
                .collect();
            assert!(cells.len() == 7, "README key row needs 5 cells: {line}");
            let unquote = |cell: &str| cell.trim_matches('`').to_string();
            (unquote(&cells[1]), unquote(&cells[3]))
        })
        .collect()
}

#[test]
fn readme_scene_key_table_matches_the_schema() {
    let rows = readme_key_rows();
    let listed: std::collections::BTreeSet<String> =
        rows.iter().map(|(key, _)| key.clone()).collect();
    assert_eq!(
        listed.len(),
        rows.len(),
        "a key is listed twice in README.md"
    );
    let schema = schema_keys();
    let missing: Vec<_> = schema.difference(&listed).collect();
    let extra: Vec<_> = listed.difference(&schema).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "README.md scene keys: without a row {missing:?}, not in the schema {extra:?}"
    );

    // The scene made of the required keys alone (values from the seed): it must
    // parse, so every other key really has a default, and each required key must be
    // refused when left out.
    let seed = toml::Table::try_from(Scene::seed()).unwrap();
    let required: Vec<&str> = rows
        .iter()
        .filter(|(_, default)| default == "required")
        .map(|(key, _)| key.as_str())
        .collect();
    // The seed's form of initial state: its keys are `form` rows.
    let form = [
        "particles",
        "interface",
        "left.density",
        "left.velocity",
        "left.pressure",
        "right.density",
        "right.velocity",
        "right.pressure",
    ];
    for key in form {
        assert!(
            rows.iter()
                .any(|(row, default)| row == key && default == "form"),
            "README.md: `{key}` belongs to a form of initial state (default `form`)"
        );
    }
    let mut minimal = toml::Table::new();
    for key in required.iter().chain(&form) {
        let value = key
            .split('.')
            .try_fold(&seed, |table, part| match table.get(part) {
                Some(toml::Value::Table(inner)) => Ok(inner),
                Some(value) => Err(value),
                None => panic!("required key `{key}` is not in the seed scene"),
            });
        let Err(value) = value else {
            panic!("`{key}` is a table");
        };
        let (path, last) = key.rsplit_once('.').map_or(("", *key), |(p, l)| (p, l));
        let target = if path.is_empty() {
            &mut minimal
        } else {
            minimal
                .entry(path)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .unwrap()
        };
        target.insert(last.to_string(), value.clone());
    }
    let text = toml::to_string(&minimal).unwrap();
    let defaults = Scene::from_toml(&text, "required keys only")
        .unwrap_or_else(|e| panic!("a key the README calls optional is required: {e}"));
    for key in &required {
        let (path, last) = key.rsplit_once('.').map_or(("", *key), |(p, l)| (p, l));
        let mut without = minimal.clone();
        let target = if path.is_empty() {
            &mut without
        } else {
            without[path].as_table_mut().unwrap()
        };
        target.remove(last);
        let text = toml::to_string(&without).unwrap();
        let err = Scene::from_toml(&text, "t").expect_err(&format!(
            "README.md calls `{key}` required, but the schema has a default for it"
        ));
        assert!(err.to_string().contains(last), "{key}: {err}");
    }

    // Each listed default, set explicitly, gives the scene the code builds without it;
    // `none` means the key is absent from that scene.
    let written = toml::Table::try_from(&defaults).unwrap();
    for (key, default) in &rows {
        if key.starts_with("wave.") && default != "form" {
            // A wave's optional keys, on the built-in wave.
            let wave = Scene::load("sound-wave").unwrap();
            let mut without = toml::Table::try_from(&wave).unwrap();
            let (_, last) = key.split_once('.').unwrap();
            without["wave"].as_table_mut().unwrap().remove(last);
            let without = Scene::from_toml(&toml::to_string(&without).unwrap(), "t").unwrap();
            let set = without
                .with_overrides(&[format!("{key}={default}")])
                .unwrap_or_else(|e| panic!("README.md default of `{key}`: {e}"));
            assert_eq!(set, without, "README.md says `{key}` defaults to {default}");
            continue;
        }
        match default.as_str() {
            "required" | "form" => {}
            "none" => {
                let (path, last) = key.rsplit_once('.').map_or(("", key.as_str()), |p| p);
                let table = if path.is_empty() {
                    Some(&written)
                } else {
                    written.get(path).and_then(|t| t.as_table())
                };
                assert!(
                    table.is_none_or(|t| !t.contains_key(last)),
                    "README.md says `{key}` has no default, but the scene sets it"
                );
            }
            value => {
                let set = defaults
                    .with_overrides(&[format!("{key}={value}")])
                    .unwrap_or_else(|e| panic!("README.md default of `{key}`: {e}"));
                assert_eq!(
                    set, defaults,
                    "README.md says `{key}` defaults to {value}, the code differs"
                );
            }
        }
    }
}
