//! Shell completions and man pages generated from the clap definitions of [`super::Cli`]:
//! `sph1d completions bash|zsh|fish|elvish|powershell` prints a completion script
//! (`clap_complete`), and `sph1d man` prints the roff page `sph1d(1)` (`clap_mangen`),
//! or with `--out DIR` writes it and one page per subcommand, nested ones included
//! (`sph1d-sweep-merge.1`), atomically.

use std::path::PathBuf;

use clap::{Args, CommandFactory};
use clap_complete::Shell;

use super::{Cli, WriteFailure};
use crate::atomic;

/// Options of `sph1d completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// Options of `sph1d man`.
#[derive(Debug, Args)]
pub struct ManArgs {
    /// Write sph1d.1 and a page per subcommand (sph1d-run.1, sph1d-sweep-merge.1, ...)
    /// into this folder instead of printing sph1d.1.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The completion script for `shell`.
pub fn completions_text(shell: Shell) -> Vec<u8> {
    let mut command = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut command, "sph1d", &mut script);
    script
}

/// The pages, as `(file name, roff)`: `sph1d.1` first, then every subcommand's,
/// depth first.
pub fn man_pages() -> Vec<(String, Vec<u8>)> {
    fn add(command: clap::Command, name: String, pages: &mut Vec<(String, Vec<u8>)>) {
        let mut roff = Vec::new();
        // Rendering into memory cannot fail.
        let _ = clap_mangen::Man::new(command.clone())
            .title(name.as_str())
            .render(&mut roff);
        pages.push((format!("{name}.1"), roff));
        for sub in command.get_subcommands() {
            if sub.get_name() == "help" {
                continue;
            }
            add(sub.clone(), format!("{name}-{}", sub.get_name()), pages);
        }
    }
    let mut command = Cli::command();
    command.build();
    let mut pages = Vec::new();
    add(command, "sph1d".to_string(), &mut pages);
    pages
}

/// `sph1d completions`.
pub fn completions(args: &CompletionsArgs) -> anyhow::Result<()> {
    to_stdout(&completions_text(args.shell))
}

/// Writes `bytes` to standard output and flushes it: a failure (a full disk behind a
/// redirection) is a [`WriteFailure`], exit 1; a closed pipe (`| head`) is not.
fn to_stdout(bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|()| stdout.flush()) {
        Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(WriteFailure::new(std::path::Path::new("standard output"), error).into())
        }
        _ => Ok(()),
    }
}

/// `sph1d man`.
pub fn man(args: &ManArgs) -> anyhow::Result<()> {
    let pages = man_pages();
    match &args.out {
        None => to_stdout(&pages[0].1)?,
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| WriteFailure::new(dir, e))?;
            for (name, roff) in &pages {
                let path = dir.join(name);
                atomic::write_atomically(&path, roff).map_err(|e| WriteFailure::new(&path, e))?;
            }
            crate::say!("wrote {} pages to {}", pages.len(), dir.display());
        }
    }
    Ok(())
}
