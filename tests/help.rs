//! `--help` and `sph1d keys`: every command has examples that parse, the built-in
//! scenes are named, the help reads as plain text, every command that writes takes
//! `-o/--out`, and the keys `--set` takes are listed with type, default and range.

use crate::common::{sph1d, stderr};

use clap::Parser as _;

/// Every command's words after `sph1d`, `sph1d` itself first, without `help`.
fn commands() -> Vec<Vec<String>> {
    fn walk(command: &clap::Command, path: Vec<String>, all: &mut Vec<Vec<String>>) {
        all.push(path.clone());
        for sub in command.get_subcommands().filter(|s| s.get_name() != "help") {
            let mut inner = path.clone();
            inner.push(sub.get_name().to_string());
            walk(sub, inner, all);
        }
    }
    let mut all = Vec::new();
    let mut command = sph1d::cli::command();
    command.build();
    walk(&command, Vec::new(), &mut all);
    all
}

/// `sph1d PATH --help`.
fn help(path: &[String]) -> String {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    let output = sph1d(&args);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{args:?}: {}",
        stderr(&output)
    );
    String::from_utf8(output.stdout).unwrap()
}

/// Each command's `--help` ends with examples, and each example's command line parses
/// (up to a shell redirection or pipe).
#[test]
fn every_command_has_examples_that_parse() {
    for path in commands() {
        let text = help(&path);
        let examples = text
            .split("\nExamples:\n")
            .nth(1)
            .unwrap_or_else(|| panic!("sph1d {path:?} --help has no examples:\n{text}"));
        let lines: Vec<&str> = examples
            .lines()
            .filter_map(|line| line.strip_prefix("  sph1d"))
            .filter(|line| line.is_empty() || line.starts_with(' '))
            .collect();
        assert!(!lines.is_empty(), "{path:?}: {examples}");
        for line in lines {
            let words: Vec<&str> = std::iter::once("sph1d")
                .chain(
                    line.split_whitespace()
                        .take_while(|word| !matches!(*word, ">" | "|")),
                )
                .collect();
            if let Err(error) = sph1d::cli::Cli::try_parse_from(&words) {
                panic!("example {words:?} does not parse: {error}");
            }
            // An example of a subcommand is a command line of that subcommand.
            let prefix: Vec<&str> = path.iter().map(String::as_str).collect();
            if !prefix.is_empty() {
                assert_eq!(&words[1..=prefix.len()], prefix.as_slice(), "{words:?}");
            }
        }
    }
}

/// The help is plain text: no TeX (`$2h$`), no rustdoc links, no page it does not have
/// (`sph1d-help`); the scene arguments name the built-in scenes.
#[test]
fn help_is_plain_text_and_names_the_built_in_scenes() {
    for path in commands() {
        let text = help(&path);
        for raw in ["$", "\\", "](", "[`"] {
            assert!(
                !text.contains(raw),
                "sph1d {path:?} --help has {raw:?}:\n{text}"
            );
        }
        if text.contains("[SCENE]") || text.contains("<SCENE>") {
            for (name, _) in sph1d::scene::BUILT_IN {
                assert!(text.contains(name), "sph1d {path:?} --help: no {name}");
            }
        }
    }
    let kernels = help(&["sweep".to_string()]);
    assert!(kernels.contains("rescaled to support 2h"), "{kernels}");
    // Where `--set` takes a key, the help says where the keys are listed.
    for path in [&["run"][..], &["sweep"], &["scaling"]] {
        let path: Vec<String> = path.iter().map(|s| s.to_string()).collect();
        let text = help(&path);
        let set = text.split("--set <KEY=VALUE>").nth(1).unwrap();
        let set = &set[..set.find("\n\n").unwrap()];
        assert!(set.contains("sph1d keys"), "{path:?}: {set}");
    }
}

/// Every option named `out` is `-o/--out`, and every command that writes files has one.
#[test]
fn every_command_that_writes_spells_out_the_same() {
    fn check(command: &clap::Command, path: &str) {
        if let Some(out) = command
            .get_arguments()
            .find(|a| a.get_long() == Some("out"))
        {
            assert_eq!(out.get_short(), Some('o'), "{path}: --out without -o");
        }
        for sub in command.get_subcommands() {
            check(sub, &format!("{path} {}", sub.get_name()));
        }
    }
    let command = sph1d::cli::command();
    check(&command, "sph1d");
    for writer in [
        &["run"][..],
        &["exact"],
        &["compare"],
        &["plot"],
        &["sweep"],
        &["sweep", "merge"],
        &["scaling"],
        &["man"],
    ] {
        let sub = writer
            .iter()
            .fold(&command, |c, name| c.find_subcommand(name).unwrap());
        assert!(
            sub.get_arguments().any(|a| a.get_long() == Some("out")),
            "{writer:?} has no --out"
        );
    }
    for quiet in ["run", "sweep", "scaling"] {
        let sub = command.find_subcommand(quiet).unwrap();
        assert!(
            sub.get_arguments().any(|a| a.get_long() == Some("quiet")),
            "{quiet} has no --quiet"
        );
    }
}

/// `sph1d keys` lists every scene key with its type, default and range; names select
/// keys or tables; an unknown name is exit 2; `--markdown` is README.md's table.
#[test]
fn keys_lists_every_scene_key() {
    let output = sph1d(&["keys"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = String::from_utf8(output.stdout).unwrap();
    for key in sph1d::scene::keys::KEYS {
        assert!(
            text.lines()
                .any(|line| line.starts_with(&format!("{} (", key.key))),
            "no {}",
            key.key
        );
    }
    assert!(
        text.contains("sph.cfl (float, default 0.3)\n    Courant number")
            && text.contains("    valid: (0, 1]"),
        "{text}"
    );
    let output = sph1d(&["keys", "left", "sph.eta"]);
    let text = String::from_utf8(output.stdout).unwrap();
    let listed: Vec<&str> = text
        .lines()
        .filter(|line| !line.starts_with(' '))
        .map(|line| line.split(' ').next().unwrap())
        .collect();
    assert_eq!(
        listed,
        ["left.density", "left.velocity", "left.pressure", "sph.eta"]
    );
    let output = sph1d(&["keys", "sph.nope"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("`sph.nope` is not a scene key"));
    let output = sph1d(&["keys", "--markdown"]);
    let table = String::from_utf8(output.stdout).unwrap();
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    assert!(
        readme.contains(&table),
        "README.md's key table is not {table}"
    );
}
