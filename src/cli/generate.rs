//! Shell completions and man pages generated from the clap definitions of [`super::Cli`]
//! ([`super::command`], with the examples of [`super::help`]):
//! `sph1d completions bash|zsh|fish|elvish|powershell` prints a completion script
//! (`clap_complete`; every shell's completes the built-in scene names where a scene is
//! asked for), and `sph1d man` prints the roff page `sph1d(1)`, or with `--out DIR`
//! writes it and one page per subcommand, nested ones included (`sph1d-sweep-merge.1`),
//! atomically.
//!
//! A page has the sections NAME, SYNOPSIS (every option with its value), DESCRIPTION,
//! OPTIONS and SUBCOMMANDS (`clap_mangen`), then EXAMPLES, FILES and EXIT STATUS from
//! [`super::help`], and SEE ALSO naming the other pages that `man --out` writes.

use std::path::PathBuf;

use clap::Args;
use clap_complete::Shell;
use roff::{bold, italic, roman, Roff};

use super::{help, WriteFailure};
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
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The completion script for `shell`, completing the built-in scene names wherever a
/// scene is asked for: bash and zsh complete them and files, fish, elvish and
/// PowerShell add them to the candidates.
pub fn completions_text(shell: Shell) -> Vec<u8> {
    let mut command = super::command();
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut command, "sph1d", &mut script);
    let script = String::from_utf8_lossy(&script).into_owned();
    let mut command = super::command();
    command.build();
    with_scene_names(shell, &script, &scene_commands(&command, &[])).into_bytes()
}

/// The commands with a `SCENE` argument, as their words after `sph1d` (`[]`, `["run"]`,
/// `["sweep"]`).
fn scene_commands(command: &clap::Command, path: &[String]) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    if command.get_positionals().any(|arg| arg.get_id() == "scene") {
        found.push(path.to_vec());
    }
    for sub in command.get_subcommands() {
        let inner = [path, &[sub.get_name().to_string()]].concat();
        found.extend(scene_commands(sub, &inner));
    }
    found
}

/// `script` (clap_complete's for `shell`) completing the built-in scene names at the
/// scene argument of each of `commands` as well as files. bash's script offers the
/// names already (the argument's possible values), and files by its `-o default`; zsh's
/// offered only the names, so the names and files become one function; fish's, elvish's
/// and PowerShell's offer no positional values, so the names are added to the
/// candidates of those commands.
fn with_scene_names(shell: Shell, script: &str, commands: &[Vec<String>]) -> String {
    let names: Vec<&str> = crate::scene::BUILT_IN
        .iter()
        .map(|(name, _)| *name)
        .collect();
    let list = names.join(" ");
    match shell {
        Shell::Zsh => {
            let function = format!(
                "(( $+functions[_sph1d_scenes] )) ||\n_sph1d_scenes() {{\n    _alternative \
                 'scenes:built-in scene:({list})' 'files:scene file:_files'\n}}\n\n"
            );
            let script = script.replace(&format!(":({list})'"), ":_sph1d_scenes'");
            match script.find("_sph1d() {") {
                Some(at) => format!("{}{function}{}", &script[..at], &script[at..]),
                None => script,
            }
        }
        Shell::Fish => {
            let mut script = script.to_string();
            for path in commands {
                let condition = match path.as_slice() {
                    [] => "__fish_sph1d_needs_command".to_string(),
                    [word] => {
                        // A subcommand's own subcommands (`sweep merge`) take no scene.
                        let mut condition = format!("__fish_sph1d_using_subcommand {word}");
                        let subcommands = fish_subcommands(word);
                        if !subcommands.is_empty() {
                            condition.push_str(&format!(
                                "; and not __fish_seen_subcommand_from {}",
                                subcommands.join(" ")
                            ));
                        }
                        condition
                    }
                    _ => continue,
                };
                script.push_str(&format!(
                    "complete -c sph1d -n \"{condition}\" -a \"{list}\" -d 'built-in scene'\n"
                ));
            }
            script
        }
        Shell::Elvish | Shell::PowerShell => {
            let mut script = script.to_string();
            for path in commands {
                let key = ["sph1d".to_string()]
                    .iter()
                    .chain(path)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(";");
                let (opening, candidate): (String, fn(&str) -> String) = match shell {
                    Shell::Elvish => (format!("&'{key}'= {{\n"), |name| {
                        format!("            cand {name} 'built-in scene'\n")
                    }),
                    _ => (format!("'{key}' {{\n"), |name| {
                        format!(
                            "            [CompletionResult]::new('{name}', '{name}', \
                             [CompletionResultType]::ParameterValue, 'built-in scene')\n"
                        )
                    }),
                };
                if let Some(at) = script.find(&opening) {
                    let at = at + opening.len();
                    let added: String = names.iter().map(|name| candidate(name)).collect();
                    script.insert_str(at, &added);
                }
            }
            script
        }
        _ => script.to_string(),
    }
}

/// The subcommands (but `help`) of the subcommand `word` of sph1d.
fn fish_subcommands(word: &str) -> Vec<String> {
    super::command()
        .find_subcommand(word)
        .map(|sub| {
            sub.get_subcommands()
                .map(|inner| inner.get_name().to_string())
                .filter(|name| name != "help")
                .collect()
        })
        .unwrap_or_default()
}

/// The command tree the pages are made of: no `help` subcommand, whose page `--help`
/// replaces.
fn page_command() -> clap::Command {
    let mut command = super::command().disable_help_subcommand(true);
    command.build();
    command
}

/// The SYNOPSIS line of `command`: its words, then each option with its value
/// (`[-o|--out DIR]`, `--time TIME`; optional ones in brackets, `...` after a
/// repeatable one), the positionals and the subcommand.
fn synopsis(roff: &mut Roff, command: &clap::Command) {
    let name = command.get_bin_name().unwrap_or(command.get_name());
    let mut line = vec![bold(name)];
    let value = |arg: &clap::Arg| -> String {
        match arg.get_value_names() {
            Some(names) => names
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(" "),
            None => arg.get_id().as_str().to_uppercase(),
        }
    };
    let repeated = |arg: &clap::Arg| {
        matches!(arg.get_action(), clap::ArgAction::Append)
            || arg.get_num_args().is_some_and(|n| n.max_values() > 1)
                && arg.get_value_names().is_none_or(|names| names.len() < 2)
    };
    let options = command
        .get_arguments()
        .filter(|arg| !arg.is_positional() && !arg.is_hide_set());
    for arg in options {
        let flag = match (arg.get_short(), arg.get_long()) {
            (Some(short), Some(long)) => format!("-{short}|--{long}"),
            (None, Some(long)) => format!("--{long}"),
            (Some(short), None) => format!("-{short}"),
            (None, None) => continue,
        };
        let takes_value = arg.get_num_args().is_some_and(|n| n.takes_values());
        line.push(roman(if arg.is_required_set() { " " } else { " [" }));
        line.push(bold(flag));
        if takes_value {
            line.push(roman(" "));
            line.push(italic(value(arg)));
        }
        if takes_value && repeated(arg) {
            line.push(roman("..."));
        }
        if !arg.is_required_set() {
            line.push(roman("]"));
        }
    }
    for arg in command.get_positionals().filter(|arg| !arg.is_hide_set()) {
        let many = arg.get_num_args().is_some_and(|n| n.max_values() > 1);
        let (open, close) = match arg.is_required_set() {
            true => (" ", ""),
            false => (" [", "]"),
        };
        line.push(roman(open));
        line.push(italic(value(arg)));
        line.push(roman(format!("{}{close}", if many { "..." } else { "" })));
    }
    roff.control("SH", ["SYNOPSIS"]);
    roff.text(line);
    if command.has_subcommands() {
        roff.control("br", []);
        roff.text([bold(name), roman(" "), italic("COMMAND"), roman(" ...")]);
    }
}

/// A section of `(term, text)` items.
fn items(roff: &mut Roff, heading: &str, items: &[(&str, &str)], term: fn(&str) -> roff::Inline) {
    roff.control("SH", [heading]);
    for (name, text) in items {
        roff.control("TP", []);
        roff.text([term(name)]);
        roff.text([roman(*text)]);
    }
}

/// The page of `command`, named `name` (`sph1d-sweep-merge`); `path` is its words after
/// `sph1d` and `pages` every page's name.
fn page(command: &clap::Command, name: &str, path: &[String], pages: &[String]) -> Vec<u8> {
    let man = clap_mangen::Man::new(command.clone()).title(name);
    let mut roff_bytes = Vec::new();
    // Rendering into memory cannot fail.
    let _ = man.render_title(&mut roff_bytes);
    let _ = man.render_name_section(&mut roff_bytes);
    let mut roff = Roff::new();
    synopsis(&mut roff, command);
    let _ = roff.to_writer(&mut roff_bytes);
    let _ = man.render_description_section(&mut roff_bytes);
    let info = help::page(path);
    if let Some(note) = info.map(|page| page.note).filter(|note| !note.is_empty()) {
        let mut roff = Roff::new();
        roff.control("PP", []);
        roff.text([roman(note.replace('`', ""))]);
        let _ = roff.to_writer(&mut roff_bytes);
    }
    if command.get_arguments().any(|arg| !arg.is_hide_set()) {
        let _ = man.render_options_section(&mut roff_bytes);
    }
    if command.has_subcommands() {
        let _ = man.render_subcommands_section(&mut roff_bytes);
    }
    let mut roff = Roff::new();
    if let Some(info) = info {
        roff.control("SH", ["EXAMPLES"]);
        for example in info.examples {
            roff.control("TP", []);
            roff.text([bold(example.command)]);
            roff.text([roman(example.what)]);
        }
        if !info.files.is_empty() {
            items(&mut roff, "FILES", info.files, |name| italic(name));
        }
    }
    items(&mut roff, "EXIT STATUS", help::EXIT_STATUS, |codes| {
        bold(codes)
    });
    let others: Vec<String> = pages
        .iter()
        .filter(|other| *other != name)
        .filter(|other| {
            name == "sph1d" || other.as_str() == "sph1d" || other.starts_with(&format!("{name}-"))
        })
        .map(|other| format!("{other}(1)"))
        .collect();
    if !others.is_empty() {
        roff.control("SH", ["SEE ALSO"]);
        roff.text([roman(others.join(", "))]);
    }
    let _ = roff.to_writer(&mut roff_bytes);
    if name == "sph1d" {
        let _ = man.render_version_section(&mut roff_bytes);
    }
    one_preamble(roff_bytes)
}

/// The pages, as `(file name, roff)`: `sph1d.1` first, then every subcommand's,
/// depth first.
pub fn man_pages() -> Vec<(String, Vec<u8>)> {
    fn walk(
        command: &clap::Command,
        name: String,
        path: Vec<String>,
        out: &mut Vec<(clap::Command, String, Vec<String>)>,
    ) {
        out.push((command.clone(), name.clone(), path.clone()));
        for sub in command.get_subcommands() {
            let inner = [path.as_slice(), &[sub.get_name().to_string()]].concat();
            walk(sub, format!("{name}-{}", sub.get_name()), inner, out);
        }
    }
    let mut commands = Vec::new();
    walk(
        &page_command(),
        "sph1d".to_string(),
        Vec::new(),
        &mut commands,
    );
    let names: Vec<String> = commands.iter().map(|(_, name, _)| name.clone()).collect();
    commands
        .iter()
        .map(|(command, name, path)| (format!("{name}.1"), page(command, name, path, &names)))
        .collect()
}

/// `roff` with the preamble that each rendered part starts with (`.ie \n(.g .ds Aq
/// \(aq` and its `.el`) kept only at the top.
fn one_preamble(roff: Vec<u8>) -> Vec<u8> {
    let text = String::from_utf8_lossy(&roff);
    let mut seen = std::collections::HashSet::new();
    let mut kept = String::new();
    for line in text.split_inclusive('\n') {
        let preamble = line.starts_with(".ie \\n(.g .ds Aq") || line.starts_with(".el .ds Aq");
        if !preamble || seen.insert(line.to_string()) {
            kept.push_str(line);
        }
    }
    kept.into_bytes()
}

/// `sph1d completions`.
pub fn completions(args: &CompletionsArgs) -> anyhow::Result<()> {
    super::print(&completions_text(args.shell))
}

/// `sph1d man`.
pub fn man(args: &ManArgs) -> anyhow::Result<()> {
    let pages = man_pages();
    match &args.out {
        None => super::print(&pages[0].1)?,
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| WriteFailure::new(dir, e))?;
            for (name, roff) in &pages {
                let path = dir.join(name);
                atomic::write_atomically(&path, roff).map_err(|e| WriteFailure::new(&path, e))?;
            }
            crate::note!("wrote {} pages to {}", pages.len(), dir.display());
        }
    }
    Ok(())
}
