//! `sph1d keys`: prints the scene keys ([`crate::scene::keys`]) as text, or as
//! README.md's Markdown table.

use clap::Args;

use super::BadInput;
use crate::scene::keys::{markdown, select, text};

/// Options of `sph1d keys`.
#[derive(Debug, Args)]
pub struct KeysArgs {
    /// Only these keys, or every key of a table (`sph`, `left`, `right`) [default: all].
    #[arg(value_name = "KEY")]
    pub keys: Vec<String>,
    /// Print README.md's Markdown table instead of text.
    #[arg(long)]
    pub markdown: bool,
}

/// `sph1d keys`: an unknown key is bad input (exit 2).
pub fn keys(args: &KeysArgs) -> anyhow::Result<()> {
    let keys = select(&args.keys).map_err(|unknown| BadInput(unknown.to_string()))?;
    let text = match args.markdown {
        true => markdown(&keys),
        false => text(&keys),
    };
    super::print(text.as_bytes())
}
