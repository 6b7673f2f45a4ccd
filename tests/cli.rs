//! The binary's exit codes and messages: 0 success, 1 a run that became unstable, 2 bad
//! input, refused before anything is written and named by key or flag, value and range.

use crate::common::{binary, scene_file, sph1d, stderr};

const SMALL: [&str; 6] = [
    "--particles",
    "400",
    "--neighbors",
    "16",
    "--quiet",
    "--t-end",
];

#[test]
fn success_is_0_and_instability_is_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ok");
    let out_arg = out.to_str().unwrap();
    let mut args = vec!["run", "sod", "--out", out_arg];
    args.extend(SMALL);
    args.push("0.01");
    let output = sph1d(&args);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(out.join("summary.json").exists());

    let out = dir.path().join("unstable");
    let out_arg = out.to_str().unwrap();
    let mut args = vec!["run", "sod", "--out", out_arg, "--max-steps", "3"];
    args.extend(SMALL);
    args.push("0.01");
    let output = sph1d(&args);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert!(
        message.starts_with("error: reached the step limit max_steps = 3 at t = "),
        "{message}"
    );
    assert!(message.contains("last_good_step_000003.npy"), "{message}");
    assert!(out.join("snapshot_0000.npy").exists());
    assert!(out.join("last_good_step_000003.npy").exists());
    assert!(!out.join("summary.json").exists());
}

#[test]
fn bad_input_is_2_names_key_value_and_range_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_arg = out.to_str().unwrap().to_string();
    let a_file = dir.path().join("a_file");
    std::fs::write(&a_file, "x").unwrap();
    let a_folder = dir.path().to_str().unwrap().to_string();
    // (scene edit or "" for `sod`, extra flags, what the message must contain)
    #[rustfmt::skip]
    let cases: &[(&str, &[&str], &[&str])] = &[
        ("", &["--particles", "100"], &["`particles` = 100", "must be >= 2 * sph.neighbors + 1 = 129"]),
        ("", &["--neighbors", "1"], &["'1' for '--neighbors", "whole number >= 2"]),
        ("", &["--neighbors", "2000"], &["`particles` = 3600", "4001"]),
        ("", &["--t-end=-1"], &["'-1' for '--t-end", "must be finite and > 0"]),
        ("", &["--t-end", "-1"], &["'-1' for '--t-end", "must be finite and > 0"]),
        ("", &["--t-end", "nan"], &["'nan' for '--t-end", "finite"]),
        ("", &["--snapshot-every", "0"], &["'0' for '--snapshot-every", "> 0"]),
        ("", &["--snapshot-every", "1e-9"], &["`snapshot_every` = 1e-9", "at most 100000 snapshots"]),
        ("", &["--max-steps", "0"], &["'0' for '--max-steps", "[1, 9223372036854775807]"]),
        ("", &["--max-steps", "18446744073709551615"], &["'18446744073709551615' for '--max-steps", "[1, 9223372036854775807]"]),
        ("", &["--time-step-floor", "1.5"], &["'1.5' for '--time-step-floor", "[0, 1)"]),
        ("", &["--threads", "0"], &["'0' for '--threads", "[1, 65535]"]),
        ("", &["--threads", "-2"], &["'-2' for '--threads", "[1, 65535]"]),
        ("", &["--log-every", "-7"], &["'-7' for '--log-every", ">= 1"]),
        ("", &["--finder", "octree"], &["--finder", "octree", "grid, sort"]),
        ("", &["--particles=-5"], &["'-5' for '--particles", ">= 1"]),
        ("", &["--particles", "-5"], &["'-5' for '--particles", ">= 1"]),
        ("", &["--particles", "4000000000"], &["`particles` = 4000000000", "GiB", "use at most"]),
        ("", &["--particles", "5000000000"], &["`particles` = 5000000000", "< 2^32"]),
        ("", &["--out", a_file.to_str().unwrap()], &["a_file", "not a folder"]),
        ("gamma = 1.4 => gamma = 1.0", &[], &["`gamma` = 1", "> 1"]),
        ("gamma = 1.4 => gamma = inf", &[], &["`gamma` = inf", "finite"]),
        ("length = 1.0 => length = 0.0", &[], &["`length` = 0", "> 0"]),
        ("interface = 0.5 => interface = 1.0", &[], &["`interface` = 1", "(0, length = 1)"]),
        ("interface = 0.5 => interface = 0.0", &[], &["`interface` = 0", "(0, length = 1)"]),
        ("interface = 0.5 => interface = -0.5", &[], &["`interface` = -0.5", "(0, length = 1)"]),
        ("density = 0.125 => density = -0.125", &[], &["`right.density` = -0.125", "> 0"]),
        ("pressure = 1.0 => pressure = 0.0", &[], &["`left.pressure` = 0", "> 0"]),
        ("velocity = 0.0 => velocity = nan", &[], &["`left.velocity` = NaN", "finite"]),
        ("particles = 3600 => particles = \"many\"", &[], &["`particles` = \"many\"", "must be a whole number"]),
        ("finder = \"grid\" => finder = \"octree\"", &[], &["octree", "grid", "sort"]),
        ("kernel = \"cubic-spline\" => kernel = \"gauss\"", &[], &["gauss", "cubic-spline"]),
        ("colour = 3", &[], &["colour"]),
        ("placement = \"equal-mass\" => placement = \"equal-volume\"", &[], &["`placement` = \"equal-volume\"", "equal-mass", "equal-spacing"]),
        ("placement = \"equal-mass\" => placement = 3", &[], &["`placement` = 3", "must be one of"]),
        ("", &["--set", "sph.energy_cfl=-1"], &["`sph.energy_cfl` = -1", "[0, 1]"]),
        ("", &["--set", "sph.force_cfl=nan"], &["`sph.force_cfl` = NaN", "[0, 1]"]),
        ("", &["--set", "placement=equal-volume"], &["equal-volume", "equal-mass", "equal-spacing"]),
        ("", &["--set", "sph.eta=0.5"], &["`sph.eta` = 0.5", "[0.9, 16]"]),
        ("", &["--set", "sph.eta=nan"], &["`sph.eta` = NaN", "[0.9, 16]"]),
        ("", &["--set", "sph.smoothing=adaptive"], &["adaptive", "neighbors", "density"]),
        ("t_end = 0.1 => t_end = ", &[], &["invalid scene", "line"]),
    ];
    for (edit, flags, expected) in cases {
        let scene = if edit.is_empty() {
            "sod".to_string()
        } else {
            scene_file(dir.path(), edit)
        };
        let mut args = vec!["run", scene.as_str(), "--quiet"];
        if !flags.contains(&"--out") {
            args.extend(["--out", out_arg.as_str()]);
        }
        args.extend(*flags);
        let output = sph1d(&args);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
        for part in *expected {
            assert!(
                message.contains(part),
                "{args:?}: `{part}` not in {message}"
            );
        }
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }

    for scene in ["no/such/scene.toml", a_folder.as_str()] {
        for args in [
            vec!["run", scene, "--out", &out_arg],
            vec![scene, "--out", &out_arg],
        ] {
            let output = sph1d(&args);
            let message = stderr(&output);
            assert_eq!(output.status.code(), Some(2), "{message}");
            assert!(message.contains(scene), "{message}");
            assert!(!out.exists());
        }
    }
}

/// `sph1d [run] [SCENE]`: without a subcommand the arguments are `run`'s, whether the
/// first is a scene or an option.
/// `--version` names the version, the commit the binary was built from (12 hex digits,
/// or `unknown` outside a git checkout) and the CPU target.
#[test]
fn version_names_the_commit_and_the_cpu_target() {
    let output = sph1d(&["--version"]);
    assert_eq!(output.status.code(), Some(0));
    let text = String::from_utf8(output.stdout).unwrap();
    let rest = text
        .strip_prefix(&format!("sph1d {} (commit ", env!("CARGO_PKG_VERSION")))
        .unwrap_or_else(|| panic!("{text}"));
    let commit = rest
        .split(';')
        .next()
        .unwrap()
        .trim_end_matches("-modified");
    assert!(
        commit == "unknown"
            || (commit.len() == 12 && commit.bytes().all(|b| b.is_ascii_hexdigit())),
        "{text}"
    );
    assert!(
        text.contains(&format!("built for {}", std::env::consts::ARCH)),
        "{text}"
    );
    assert!(text.contains("lanes)"), "{text}");
    // The lanes named are the form the run takes: SPH1D_LANES's, else the widest.
    let forced = binary()
        .env("SPH1D_LANES", "portable")
        .arg("--version")
        .output()
        .unwrap();
    let text = String::from_utf8(forced.stdout).unwrap();
    assert!(text.contains("; portable lanes)"), "{text}");
}

/// A `SPH1D_LANES` that names no lane form is refused by name before anything runs,
/// exit 2; an empty one counts as unset.
#[test]
fn an_unknown_lane_form_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let out = out.to_str().unwrap();
    let args = [
        "run",
        "sod",
        "--particles",
        "200",
        "--neighbors",
        "8",
        "--t-end",
        "1e-3",
    ];
    let args: Vec<&str> = args.into_iter().chain(["--quiet", "--out", out]).collect();
    let with_lanes = |form: &str| binary().env("SPH1D_LANES", form).args(&args).output();
    let refused = with_lanes("sse9").unwrap();
    assert_eq!(refused.status.code(), Some(2));
    let text = stderr(&refused);
    assert!(
        text.contains("SPH1D_LANES=\"sse9\" names no lane form"),
        "{text}"
    );
    assert!(!std::path::Path::new(out).exists());
    let empty = with_lanes("").unwrap();
    assert_eq!(empty.status.code(), Some(0), "{empty:?}");
}

#[test]
fn run_is_the_default_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    for (name, first) in [("scene", &["toro1"][..]), ("option", &[][..])] {
        let out = dir.path().join(name);
        let mut args = first.to_vec();
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend(SMALL);
        args.push("0.002");
        let output = sph1d(&args);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{args:?}: {}",
            stderr(&output)
        );
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        let scene = if first.is_empty() { "sod" } else { "toro1" };
        assert!(
            summary.contains(&format!("\"scene\": \"{scene}\"")),
            "{summary}"
        );
    }
    // A subcommand still takes its own arguments, and run's options are not its.
    let output = sph1d(&["exact", "--particles", "400"]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // `sph1d run | head -1`: the reader goes away before the summary is printed.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut child = binary()
        .args(["run", "--out", out.to_str().unwrap()])
        .args(SMALL)
        .arg("0.002")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(!stderr(&output).contains("panicked"), "{}", stderr(&output));
}

/// `compare`, `plot` and `run --restart` given files that are not sph1d snapshots: a
/// text file, a foreign NPY array and a truncated snapshot are each refused with exit
/// 2, a message naming the file, and no output written next to it.
#[test]
fn postprocessing_refuses_files_that_are_not_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.npy");
    std::fs::write(&text, "not a snapshot\n").unwrap();
    // A valid NPY file of another program: a float64 vector of 4.
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }";
    let foreign = sph1d::npy::file(1, header, &[0u8; 32]).unwrap();
    let foreign_path = dir.path().join("foreign.npy");
    std::fs::write(&foreign_path, &foreign).unwrap();
    // A real snapshot cut short.
    let run_dir = dir.path().join("run");
    let output = sph1d(&[
        "run",
        "--quiet",
        "--out",
        run_dir.to_str().unwrap(),
        "--t-end",
        "0.001",
        "--snapshot-every",
        "0.001",
        "--particles",
        "400",
        "--neighbors",
        "8",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let whole = std::fs::read(run_dir.join("snapshot_0001.npy")).unwrap();
    let truncated = dir.path().join("truncated.npy");
    std::fs::write(&truncated, &whole[..whole.len() / 2]).unwrap();
    for file in [&text, &foreign_path, &truncated] {
        let name = file.to_str().unwrap();
        let restart_out = dir.path().join("restarted");
        for args in [
            vec!["compare", name],
            vec!["plot", name],
            vec![
                "run",
                "--restart",
                name,
                "--out",
                restart_out.to_str().unwrap(),
            ],
        ] {
            let output = sph1d(&args);
            let message = stderr(&output);
            assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
            assert!(message.contains(name), "{args:?}: {message}");
            assert!(!message.contains("panicked"), "{args:?}: {message}");
        }
        assert!(!restart_out.exists());
        let stem = file.file_stem().unwrap().to_str().unwrap();
        for written in [format!("{stem}.l1.json"), format!("{stem}.png")] {
            assert!(!dir.path().join(&written).exists(), "{written} was written");
        }
    }
}

/// `sweep` checks every combination before any run: a key the scene rejects, a
/// combination it rejects, or an end time past the exact solution's validity (no L1
/// norms, an empty Pareto front) is exit 2 with nothing written.
#[test]
fn sweep_refuses_bad_combinations_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let out_arg = out.to_str().unwrap();
    let small = ["--particles", "400", "--neighbors", "8"];
    #[rustfmt::skip]
    let cases: &[(&[&str], &[&str])] = &[
        (&["--vary", "sph.bogus=1,2"], &["sph.bogus"]),
        (&["--vary", "sph.cfl=0.3,2"], &["sph.cfl=2", "`sph.cfl` = 2", "(0, 1]"]),
        (&["--neighbors", "8,300"], &["k = 300", "`particles` = 400"]),
        (&["--threads", "-2"], &["'-2' for '--threads", "[1, 65535]"]),
        (&["--t-end", "0.5"], &["no L1 norms at t_end = 0.5", "validity time 0.142681"]),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["sweep", "sod", "--out", out_arg];
        args.extend(small);
        if !extra.contains(&"--t-end") {
            args.extend(["--t-end", "0.002"]);
        }
        args.extend(*extra);
        let output = sph1d(&args);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
        for part in *expected {
            assert!(
                message.contains(part),
                "{args:?}: `{part}` not in {message}"
            );
        }
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// A scene name is bounded, and the error quotes only its start; a sort-finder run that
/// would take minutes per step says so before it starts.
#[test]
fn long_names_are_refused_and_slow_sort_runs_announced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scene = scene_file(
        dir.path(),
        &format!("name = \"sod\" => name = \"{}\"", "n".repeat(1 << 20)),
    );
    let output = sph1d(&["run", &scene, "--out", out.to_str().unwrap()]);
    let message = stderr(&output);
    assert_eq!(
        output.status.code(),
        Some(2),
        "{}",
        &message[..200.min(message.len())]
    );
    assert!(
        message.contains("`name` = \"nnnn") && message.contains("at most 255 bytes"),
        "{}",
        &message[..200.min(message.len())]
    );
    assert!(message.len() < 300, "the message holds the whole name");
    assert!(!out.exists());

    use std::io::BufRead;
    let mut child = binary()
        .args([
            "--finder",
            "sort",
            "--particles",
            "1000000",
            "--threads",
            "2",
        ])
        .args(["--quiet", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        line.starts_with("note: the sort finder is the O(N^2 log N) reference: at N = 1000000")
            && line.contains("hours"),
        "{line}"
    );
}
