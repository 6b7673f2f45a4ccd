//! The README's promises: every command of its fenced `sh` blocks that starts with
//! `sph1d` or `cargo run --release` runs, in order, in a fresh folder, with the built
//! binary, and succeeds. The examples are cheap as written (the seed scene runs in
//! about a second), so none is shortened; an example whose syntax stops being accepted
//! fails this test.

use crate::common::{binary, stderr};

/// The commands of the README's `sh` blocks, as argument lists for the binary.
fn readme_commands() -> Vec<Vec<String>> {
    let readme = include_str!("../README.md");
    let mut commands = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        let trimmed = line.trim();
        if let Some(fence) = trimmed.strip_prefix("```") {
            in_sh = !in_sh && (fence == "sh" || fence == "bash" || fence == "shell");
            continue;
        }
        if !in_sh {
            continue;
        }
        let command = trimmed.split(" #").next().unwrap_or("").trim();
        let rest = if let Some(rest) = command.strip_prefix("sph1d") {
            rest
        } else if let Some(rest) = command.strip_prefix("cargo run --release") {
            rest.trim_start().strip_prefix("--").unwrap_or(rest)
        } else {
            continue;
        };
        assert!(
            !rest.contains(['\'', '"', '\\', '$', '|', '>', '<']),
            "README example needs a shell: {command}"
        );
        commands.push(rest.split_whitespace().map(String::from).collect());
    }
    commands
}

#[test]
fn every_readme_command_runs() {
    let commands = readme_commands();
    // Quick start, run, plot, compare, exact, sweep, restart, run with --set, implicit
    // run.
    assert!(commands.len() >= 9, "found only {commands:?}");
    assert!(
        commands[0].is_empty(),
        "the first example is `cargo run --release`"
    );
    let dir = tempfile::tempdir().unwrap();
    for args in &commands {
        let output = binary()
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "sph1d {}: exit {:?}\n{}",
            args.join(" "),
            output.status.code(),
            stderr(&output)
        );
    }
    for written in [
        "output/sod/snapshot_0010.npy",
        "output/sod/snapshot_0010.png",
        "output/sod/snapshot_0010.l1.json",
        "output/sod/exact_t0.1.npy",
        "output/sweep-sod/sweep.csv",
        "output/sod-restart/snapshot_0010.npy",
        "output/toro1/summary.json",
    ] {
        assert!(dir.path().join(written).exists(), "{written} not written");
    }
    // The restart's snapshots are the uninterrupted run's, as the README says.
    assert!(
        std::fs::read(dir.path().join("output/sod/snapshot_0010.npy")).unwrap()
            == std::fs::read(dir.path().join("output/sod-restart/snapshot_0010.npy")).unwrap()
    );
}
