//! A scene key given twice on one command line is refused (exit 2), naming the key and
//! the two options: `--set KEY=A --set KEY=B`, `--vary KEY=... --vary KEY=...` or a key
//! both set and varied. The later one would win without a word, so every run would
//! use one value while the table or the command line says another.

use super::BadInput;

/// The key of a `KEY=VALUE` or `KEY=V1,V2` item, trimmed; none without `=` (the
/// option's own parser says what is wrong with it).
fn key_of(item: &str) -> Option<&str> {
    item.split_once('=').map(|(key, _)| key.trim())
}

/// Refuses a key that two of `given` name: each is an option (`--set`, `--vary`) with
/// its items, in the order given.
pub fn refuse_repeated_keys(given: &[(&str, &[String])]) -> Result<(), BadInput> {
    let mut seen: Vec<(&str, &str, &str)> = Vec::new();
    for &(option, items) in given {
        for item in items {
            let Some(key) = key_of(item) else {
                continue;
            };
            if let Some((_, first_option, first_item)) = seen.iter().find(|(k, ..)| *k == key) {
                let how = match *first_option == option {
                    true => format!("given twice to {option}"),
                    false => format!("given to both {first_option} and {option}"),
                };
                return Err(BadInput(format!(
                    "`{key}` is {how} ({first_option} {first_item}, {option} {item}): \
                     give each key once"
                )));
            }
            seen.push((key, option, item));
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
        let error = refuse_repeated_keys(&[("--set", &both), ("--vary", &vary)]).unwrap_err();
        assert!(error.to_string().contains("given to both --set and --vary"));
    }
}
