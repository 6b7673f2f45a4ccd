//! Tests of the key list: README.md's table is its Markdown, and each key and default
//! is the scene schema's.

use super::*;
use crate::scene::Scene;

/// README.md's "Scene keys" table is `sph1d keys --markdown`, line for line.
#[test]
fn the_readme_table_is_the_markdown_output() {
    let readme = include_str!("../../../README.md");
    let section = readme
        .split("\n## ")
        .find(|section| section.starts_with("Scene keys"))
        .expect("README.md has a `## Scene keys` section");
    let table: Vec<&str> = section
        .lines()
        .skip_while(|line| !line.starts_with('|'))
        .take_while(|line| line.starts_with('|'))
        .collect();
    let generated = markdown(KEYS);
    let generated: Vec<&str> = generated.lines().collect();
    assert_eq!(
        table, generated,
        "README.md's key table: paste `sph1d keys --markdown`"
    );
}

/// The keys are the scene's: each is accepted by `--set`, the seed scene's keys are
/// all listed, and a listed default is what a scene without the key gets.
#[test]
fn every_key_and_default_is_the_schema_s() {
    let seed = toml::Table::try_from(Scene::seed()).unwrap();
    let mut seed_keys = Vec::new();
    for (name, value) in &seed {
        match value.as_table() {
            Some(table) => seed_keys.extend(table.keys().map(|key| format!("{name}.{key}"))),
            None => seed_keys.push(name.clone()),
        }
    }
    for key in &seed_keys {
        assert!(KEYS.iter().any(|k| k.key == key), "`{key}` is not listed");
    }
    let wave = toml::Table::try_from(Scene::load("sound-wave").unwrap()).unwrap();
    for key in KEYS {
        let (table, last) = key
            .key
            .split_once('.')
            .map_or((None, key.key), |(t, l)| (Some(t), l));
        // A wave's optional keys on the built-in wave; the seed for the others.
        let mut without = match table {
            Some("wave") => wave.clone(),
            _ => seed.clone(),
        };
        let holder = match table {
            Some(table) => match without.get_mut(table).and_then(|t| t.as_table_mut()) {
                Some(holder) => holder,
                // Another form's table (regions): the scene tests check those.
                None => continue,
            },
            None => &mut without,
        };
        let removed = holder.remove(last);
        let text = toml::to_string(&without).unwrap();
        match key.default {
            "form" => {
                if removed.is_some() {
                    assert!(
                        Scene::from_toml(&text, "test").is_err(),
                        "{} is part of a form",
                        key.key
                    );
                }
            }
            "required" => {
                assert!(removed.is_some(), "{}", key.key);
                assert!(
                    Scene::from_toml(&text, "test").is_err(),
                    "{} is required",
                    key.key
                );
            }
            "none" => assert!(Scene::from_toml(&text, "test").is_ok(), "{}", key.key),
            default => {
                let default = default.trim_matches('`');
                let defaulted = Scene::from_toml(&text, "test").unwrap();
                let set = defaulted
                    .with_overrides(&[format!("{}={default}", key.key)])
                    .unwrap_or_else(|e| panic!("{}: {e}", key.key));
                assert_eq!(set, defaulted, "{}: the default is not {default}", key.key);
            }
        }
    }
    assert!(Scene::seed()
        .with_overrides(&["sph.no_such_key=1"])
        .is_err());
}

#[test]
fn a_table_selects_its_keys_and_an_unknown_name_is_refused() {
    let sph = select(&["sph".to_string()]).unwrap();
    assert!(sph.iter().all(|key| key.key.starts_with("sph.")), "{sph:?}");
    assert_eq!(
        sph.len(),
        KEYS.iter().filter(|k| k.key.starts_with("sph.")).count()
    );
    let one = select(&["sph.eta".to_string()]).unwrap();
    assert_eq!(one.len(), 1);
    assert!(select(&["sp".to_string()]).is_err());
    assert!(select(&["sph.nope".to_string()]).is_err());
}

#[test]
fn plain_text_has_no_markdown() {
    assert_eq!(
        plain("fraction ([docs/method.md](docs/method.md)) of `x`: √(\\|ΔP\\|)"),
        "fraction (docs/method.md) of x: √(|ΔP|)"
    );
    let text = text(KEYS);
    assert!(!text.contains('`') && !text.contains("]("), "{text}");
    assert!(
        text.contains("sph.kernel (string, default \"cubic-spline\")"),
        "{text}"
    );
}
