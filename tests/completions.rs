//! `sph1d completions` and `sph1d man`: generated from the clap definitions, they name
//! every subcommand, nested ones included; the scripts complete the built-in scenes, and
//! the pages have EXAMPLES, FILES, EXIT STATUS and a synopsis with the options' values.

use clap::CommandFactory;

use crate::common::{sph1d, stderr};

/// Every subcommand's name, depth first (`merge` under `sweep`), without `help`.
fn subcommands() -> Vec<(String, String)> {
    fn walk(command: &clap::Command, path: &str, names: &mut Vec<(String, String)>) {
        for sub in command.get_subcommands() {
            let name = sub.get_name().to_string();
            let page = format!("{path}-{name}");
            names.push((name, page.clone()));
            walk(sub, &page, names);
        }
    }
    let mut names = Vec::new();
    walk(&sph1d::cli::Cli::command(), "sph1d", &mut names);
    names
}

#[test]
fn completions_name_every_subcommand() {
    let names = subcommands();
    for expected in ["run", "sweep", "merge", "scaling", "completions", "man"] {
        assert!(names.iter().any(|(n, _)| n == expected), "{names:?}");
    }
    for shell in ["bash", "zsh", "fish"] {
        let output = sph1d(&["completions", shell]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        let script = String::from_utf8_lossy(&output.stdout);
        for (name, _) in &names {
            assert!(script.contains(name.as_str()), "{shell}: no {name}");
        }
    }
    let output = sph1d(&["completions", "tcsh"]);
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn the_man_pages_name_every_subcommand() {
    let output = sph1d(&["man"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let page = String::from_utf8_lossy(&output.stdout);
    assert!(page.starts_with(".ie") || page.contains(".TH"), "{page}");
    let names = subcommands();
    for (name, _) in names
        .iter()
        .filter(|(_, page)| page.matches('-').count() == 1)
    {
        assert!(page.contains(name.as_str()), "sph1d.1 does not name {name}");
    }
    let dir = tempfile::tempdir().unwrap();
    let output = sph1d(&["man", "--out", dir.path().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    for (_, page) in &names {
        let text = std::fs::read_to_string(dir.path().join(format!("{page}.1"))).unwrap();
        assert!(text.contains(".TH"), "{page}.1");
    }
    assert!(dir.path().join("sph1d.1").exists());
}

/// Every shell's script offers the built-in scene names; bash's completes them where a
/// scene is asked for (and falls back to files), zsh's offers names and files.
#[test]
fn completions_offer_the_built_in_scenes() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let output = sph1d(&["completions", shell]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        let script = String::from_utf8_lossy(&output.stdout);
        for (name, _) in sph1d::scene::BUILT_IN {
            assert!(script.contains(name), "{shell}: no {name}");
        }
        if shell == "zsh" {
            assert!(script.contains("_sph1d_scenes() {"), "{script}");
            assert!(script.contains("'files:scene file:_files'"), "{script}");
        }
    }
    // bash itself, completing `sph1d run to` and `sph1d sweep sod-`.
    let script = sph1d(&["completions", "bash"]).stdout;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sph1d.bash");
    std::fs::write(&path, script).unwrap();
    let complete = |words: &str| {
        let line = format!(
            "source {}; COMP_WORDS=({words}); COMP_CWORD=$((${{#COMP_WORDS[@]}} - 1)); \
             _sph1d sph1d \"${{COMP_WORDS[COMP_CWORD]}}\" \"${{COMP_WORDS[COMP_CWORD-1]}}\"; \
             echo \"${{COMPREPLY[@]}}\"",
            path.display()
        );
        let output = std::process::Command::new("bash")
            .args(["-c", &line])
            .output()
            .unwrap();
        String::from_utf8_lossy(&output.stdout).trim().to_string()
    };
    assert_eq!(complete("sph1d run to"), "toro1 toro2 toro3 toro4 toro5");
    assert_eq!(complete("sph1d sweep sod-"), "sod-matched");
    assert_eq!(complete("sph1d exact ratio"), "ratio-1e5");
}

/// The text of section `name` of a roff page, up to the next section.
fn section<'a>(page: &'a str, name: &str) -> &'a str {
    let start = page
        .find(&format!(".SH {name}\n"))
        .or_else(|| page.find(&format!(".SH \"{name}\"\n")))
        .unwrap_or_else(|| panic!("no section {name}"));
    let rest = &page[start + 4..];
    &rest[..rest.find("\n.SH ").unwrap_or(rest.len())]
}

/// Every page has EXAMPLES and EXIT STATUS, sph1d.1 FILES too; a synopsis shows each
/// option's value; the pages name only pages that `man --out` writes.
#[test]
fn man_pages_have_examples_files_exit_status_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let output = sph1d(&["man", "-o", dir.path().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let written: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().into_string().unwrap())
        .collect();
    for name in &written {
        let page = std::fs::read_to_string(dir.path().join(name)).unwrap();
        assert!(section(&page, "EXAMPLES").contains("sph1d"), "{name}");
        let status = section(&page, "EXIT STATUS");
        for code in ["0", "1", "2", "130, 143"] {
            assert!(
                status.contains(&format!("\\fB{code}\\fR")),
                "{name}: {status}"
            );
        }
        assert!(!page.contains("sph1d\\-help"), "{name} names sph1d-help");
        // Every `sph1d-x(1)` it names is a page written.
        for (at, _) in page.match_indices("(1)") {
            let start = page[..at]
                .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '\\'))
                .map_or(0, |i| i + 1);
            let named = page[start..at].replace("\\-", "-");
            if named.starts_with("sph1d") {
                assert!(
                    written.contains(&format!("{named}.1")),
                    "{name} names {named}(1)"
                );
            }
        }
    }
    let page = std::fs::read_to_string(dir.path().join("sph1d.1")).unwrap();
    let files = section(&page, "FILES");
    for file in [
        "snapshot_NNNN.npy",
        "summary.json",
        "sweep.csv",
        "scaling.csv",
    ] {
        assert!(files.contains(file), "{files}");
    }
    let page = std::fs::read_to_string(dir.path().join("sph1d-run.1")).unwrap();
    let synopsis = section(&page, "SYNOPSIS");
    for option in [
        "\\fB\\-o|\\-\\-out\\fR \\fIDIR\\fR",
        "\\fB\\-\\-set\\fR \\fIKEY=VALUE\\fR...",
        "\\fB\\-\\-restart\\fR \\fISNAPSHOT\\fR",
    ] {
        assert!(synopsis.contains(option), "no {option} in {synopsis}");
    }
    let page = std::fs::read_to_string(dir.path().join("sph1d-exact.1")).unwrap();
    let synopsis = section(&page, "SYNOPSIS");
    assert!(
        synopsis.contains(" \\fB\\-\\-time\\fR \\fITIME\\fR"),
        "{synopsis}"
    );
}
