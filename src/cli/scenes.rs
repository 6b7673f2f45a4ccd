//! `sph1d scenes`: lists the built-in scenes ([`crate::scene::BUILT_IN`]) with the first
//! line of their description, or prints one's TOML with `--show NAME`: the text to copy
//! into a scene file of one's own, since an installed binary has no `data/scenes/`.

use clap::Args;

use super::BadInput;
use crate::scene::BUILT_IN;

/// Options of `sph1d scenes`.
#[derive(Debug, Args)]
pub struct ScenesArgs {
    /// Print this built-in scene's TOML (the file it is compiled from).
    #[arg(long, value_name = "NAME", value_parser = super::values::SceneName)]
    pub show: Option<String>,
}

/// `sph1d scenes`: a name that is not a built-in scene is bad input (exit 2).
pub fn scenes(args: &ScenesArgs) -> anyhow::Result<()> {
    let text = match &args.show {
        Some(name) => match BUILT_IN.iter().find(|(built_in, _)| built_in == name) {
            Some((_, toml)) => toml.to_string(),
            None => {
                let names: Vec<&str> = BUILT_IN.iter().map(|(name, _)| *name).collect();
                return Err(BadInput(format!(
                    "--show {name}: not a built-in scene{} (the built-in scenes: {})",
                    crate::did_you_mean_text(name, &names),
                    names.join(", ")
                ))
                .into());
            }
        },
        None => listing(),
    };
    super::print(text.as_bytes())
}

/// At most this many characters of a scene's description in the listing.
const ABOUT_CHARS: usize = 88;

/// One line per built-in scene: its name and the first sentence of its leading comment,
/// cut at a word to [`ABOUT_CHARS`].
fn listing() -> String {
    let width = BUILT_IN
        .iter()
        .map(|(name, _)| name.len())
        .max()
        .unwrap_or(0);
    let mut text = String::new();
    for (name, toml) in BUILT_IN {
        let comment: Vec<&str> = toml
            .lines()
            .map_while(|line| line.strip_prefix('#'))
            .map(str::trim)
            .collect();
        let comment = comment.join(" ");
        let sentence = comment.split(". ").next().unwrap_or("");
        text.push_str(&format!("{name:width$}  {}\n", cut(sentence)));
    }
    text
}

/// `sentence` cut at a word to at most [`ABOUT_CHARS`] characters, with `…` if cut.
fn cut(sentence: &str) -> String {
    if sentence.chars().count() <= ABOUT_CHARS {
        return sentence.to_string();
    }
    let mut kept = String::new();
    for word in sentence.split(' ') {
        if kept.chars().count() + word.chars().count() + 1 > ABOUT_CHARS - 1 {
            break;
        }
        if !kept.is_empty() {
            kept.push(' ');
        }
        kept.push_str(word);
    }
    kept + "…"
}
