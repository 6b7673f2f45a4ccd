//! A scene key given twice to one option is refused (exit 2), naming the key and both
//! items: `--set KEY=A --set KEY=B`, `--vary KEY=... --vary KEY=...`. The later one
//! would win without a word, so every run would use one value while the table or the
//! command line says another. A key both set and varied is not refused: `--set` gives
//! the base scene (whose checks may need it), `--vary` each run's value.

use super::BadInput;

/// The key of a `KEY=VALUE` or `KEY=V1,V2` item, trimmed; none without `=` (the
/// option's own parser says what is wrong with it).
fn key_of(item: &str) -> Option<&str> {
    item.split_once('=').map(|(key, _)| key.trim())
}

/// Refuses a key that two items of one option of `given` name: each is an option
/// (`--set`, `--vary`) with its items, in the order given.
pub fn refuse_repeated_keys(given: &[(&str, &[String])]) -> Result<(), BadInput> {
    for &(option, items) in given {
        let mut seen: Vec<(&str, &str)> = Vec::new();
        for item in items {
            let Some(key) = key_of(item) else {
                continue;
            };
            if let Some((_, first)) = seen.iter().find(|(k, _)| *k == key) {
                return Err(BadInput(format!(
                    "`{key}` is given twice to {option} ({option} {first}, {option} {item}): \
                     give each key once"
                )));
            }
            seen.push((key, item));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_is_given_once() {
        let set = ["gamma=1.4".to_string(), "sph.cfl=0.2".to_string()];
        let vary = ["sph.alpha=0.5,1".to_string()];
        assert!(refuse_repeated_keys(&[("--set", &set), ("--vary", &vary)]).is_ok());
        let twice = ["gamma=1.4".to_string(), " gamma =1.6".to_string()];
        let error = refuse_repeated_keys(&[("--vary", &twice)]).unwrap_err();
        assert_eq!(
            error.to_string(),
            "`gamma` is given twice to --vary (--vary gamma=1.4, --vary  gamma =1.6): \
             give each key once"
        );
        let both = ["sph.alpha=0.2".to_string()];
        assert!(refuse_repeated_keys(&[("--set", &both), ("--vary", &vary)]).is_ok());
    }
}
