//! Messages a user can act on: the step limit said as the step limit, numbers in
//! shortest form, "did you mean" for scene names, keys and values, no Rust internals or
//! lines of the internal merged TOML, the indexed keys of regions, and references that
//! are of the run's scene and physical.

use crate::common::{code_and_stderr, path_str, sph1d, stderr};

/// A run that takes `max_steps` steps before `t_end` is stopped at the step limit, said
/// as such (exit 1), with the command that continues it; that command finishes the run.
#[test]
fn the_step_limit_is_reported_as_the_step_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let small = ["--particles", "400", "--neighbors", "16", "--t-end", "0.01"];
    let mut args = vec!["run", "sod", "--out", path_str(&out), "--max-steps", "5"];
    args.extend(small);
    let (code, err) = code_and_stderr(&args);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.starts_with("error: reached the step limit max_steps = 5 at t = ")
            && err.contains("before t_end = 0.01"),
        "{err}"
    );
    assert!(!err.contains("unstable"), "{err}");
    let snapshot = out.join("last_good_step_000005.npy");
    assert!(snapshot.exists(), "{err}");
    assert!(
        err.contains(&format!(
            "continue with: sph1d run --restart {} --max-steps N (N > 5)",
            snapshot.display()
        )),
        "{err}"
    );
    let (code, err) = code_and_stderr(&[
        "run",
        "--restart",
        path_str(&snapshot),
        "--max-steps",
        "100000",
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.join("summary.json").exists());
}

/// Numbers are echoed in shortest form: a tiny time is `1e-320`, not 300 zeros, and a
/// key's refused value is `1e-15`, not `0.000000000000001`.
#[test]
fn numbers_are_printed_in_shortest_form() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.npy");
    let output = sph1d(&["exact", "sod", "--time", "1e-320", "--out", path_str(&out)]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(said.contains("at t = 1e-320 on 1000 points"), "{said}");
    let (code, err) = code_and_stderr(&["exact", "sod", "--time", "1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("time 1 is beyond the validity time 0.14"),
        "{err}"
    );
    let (code, err) = code_and_stderr(&["run", "sod", "--set", "sph.smoothing_tolerance=1e-15"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("`sph.smoothing_tolerance` = 1e-15 (must be in [1e-14, 1e-4])"),
        "{err}"
    );
    for message in [said.as_ref(), err.as_str()] {
        assert!(!message.contains("0000000000"), "{message}");
    }
}

/// A scene name, a key and a value that are close to one are refused with it ("did you
/// mean"), and an unknown key lists only the close ones, not every key of its table.
#[test]
fn close_names_keys_and_values_are_suggested() {
    let cases: [(&[&str], &str); 6] = [
        (&["run", "sod-mached"], "did you mean `sod-matched`?"),
        (
            &["run", "sod", "--set", "sph.kernal=x"],
            "did you mean `sph.kernel`?",
        ),
        (
            &["run", "sod", "--set", "kernel=x"],
            "did you mean `sph.kernel`?",
        ),
        (
            &["run", "sod", "--set", "sph.kernel=wendland"],
            "did you mean `wendland-c2` or `wendland-c4`?",
        ),
        (&["keys", "sph.kernal"], "did you mean `sph.kernel`?"),
        (&["scenes", "--show", "toro6"], "did you mean `toro1`"),
    ];
    for (args, hint) in cases {
        let (code, err) = code_and_stderr(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(hint), "{args:?}: {err}");
        assert!(!err.contains("expected one of"), "{args:?}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = crate::common::scene_file(dir.path(), "[sph] => [sph]\nkernal = \"cubic-spline\"");
    let (code, err) = code_and_stderr(&["run", &scene]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("unknown scene key `sph.kernal`"), "{err}");
    assert!(err.contains("did you mean `sph.kernel`?"), "{err}");
    assert!(!err.contains("neighbors"), "{err}");
}

/// No message names a Rust type or a line of the TOML that `--set` is merged into: a
/// value of the wrong type is said in plain words with the key and the value.
#[test]
fn messages_name_no_rust_types_and_no_merged_lines() {
    let cases: [(&str, &str); 6] = [
        ("particles=1.5", "`particles` = 1.5 (must be a whole number"),
        (
            "particles=\"1e400\"",
            "`particles` = \"1e400\" (must be a whole number",
        ),
        ("particles=1e400", "(must be a whole number"),
        ("gamma=abc", "`gamma` = \"abc\" (must be a number)"),
        (
            "sph.conductivity=maybe",
            "`sph.conductivity` = \"maybe\" (must be true or false)",
        ),
        (
            "max_steps=-3",
            "`max_steps` = -3 (must be a whole number ≥ 1)",
        ),
    ];
    for (set, said) in cases {
        let (code, err) = code_and_stderr(&["run", "sod", "--set", set]);
        assert_eq!(code, Some(2), "{set}: {err}");
        assert!(err.contains(said), "{set}: {err}");
        for internal in [
            "expected usize",
            "expected f64",
            "invalid type",
            "line ",
            "expected u64",
        ] {
            assert!(!err.contains(internal), "{set}: {err}");
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = crate::common::scene_file(dir.path(), "particles = 3600 => particles = \"many\"");
    let (code, err) = code_and_stderr(&["run", &scene]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("`particles` = \"many\" (must be a whole number"),
        "{err}"
    );
    assert!(!err.contains("invalid type"), "{err}");
}

/// A whole number may be written in scientific notation wherever one is asked for:
/// `--particles 1e4`, `--set particles=1e4` and `particles = 1e4` in a scene file; a
/// fraction or a number beyond the type is refused.
#[test]
fn whole_numbers_may_be_written_in_scientific_notation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let small = [
        "--neighbors",
        "16",
        "--t-end",
        "0.001",
        "--quiet",
        "--overwrite",
    ];
    for given in [&["--particles", "4e2"][..], &["--set", "particles=4e2"]] {
        let mut args = vec!["run", "sod", "--out", path_str(&out)];
        args.extend(given);
        args.extend(small);
        let (code, err) = code_and_stderr(&args);
        assert_eq!(code, Some(0), "{given:?}: {err}");
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(summary.contains("\"particles\": 400"), "{summary}");
    }
    let scene = crate::common::scene_file(dir.path(), "particles = 3600 => particles = 4e2");
    let (code, err) = code_and_stderr(&[
        "run",
        &scene,
        "--out",
        path_str(&out),
        "--neighbors",
        "16",
        "--t-end",
        "0.001",
        "--quiet",
        "--overwrite",
    ]);
    assert_eq!(code, Some(0), "{err}");
    for bad in ["1.5e0", "1e-3", "1e400"] {
        let (code, err) = code_and_stderr(&["run", "sod", "--particles", bad]);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(err.contains("must be a whole number >= 1"), "{bad}: {err}");
    }
}

/// `run` takes `--kernel` as `sweep` does, and `sph1d scenes --show NAME` prints a
/// built-in scene's TOML, which runs as a scene file.
#[test]
fn run_takes_a_kernel_and_scenes_shows_the_built_in_toml() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, err) = code_and_stderr(&[
        "run",
        "sod",
        "--kernel",
        "wendland-c4",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "--t-end",
        "0.001",
        "--quiet",
        "--out",
        path_str(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let first = std::fs::read(out.join("snapshot_0000.npy")).unwrap();
    assert!(
        String::from_utf8_lossy(&first).contains("kernel = \"wendland-c4\""),
        "the snapshot's scene has another kernel"
    );
    let listed = sph1d(&["scenes"]);
    assert_eq!(listed.status.code(), Some(0), "{}", stderr(&listed));
    let listed = String::from_utf8_lossy(&listed.stdout).into_owned();
    for (name, _) in sph1d::scene::BUILT_IN {
        assert!(
            listed.lines().any(|line| line.starts_with(name)),
            "{listed}"
        );
    }
    let shown = sph1d(&["scenes", "--show", "toro1"]);
    assert_eq!(shown.status.code(), Some(0), "{}", stderr(&shown));
    let text = String::from_utf8(shown.stdout).unwrap();
    let toro1 = sph1d::scene::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "toro1")
        .unwrap()
        .1;
    assert_eq!(text, toro1);
    let file = dir.path().join("mine.toml");
    std::fs::write(&file, &text).unwrap();
    let scene = sph1d::scene::Scene::load(path_str(&file)).unwrap();
    assert_eq!(scene, sph1d::scene::Scene::load("toro1").unwrap());
}

/// A region is set by its number, `region.2.density` (from 1), in `--set` and
/// `--vary`; `region.density` asks for the number, and a key of another form of initial
/// state than the scene's says so.
#[test]
fn regions_are_set_by_number_and_other_forms_are_named() {
    let blast = sph1d::scene::Scene::load("blast-waves").unwrap();
    assert_eq!(blast.region.len(), 3);
    let set = blast.with_overrides(&["region.2.density=2"]).unwrap();
    assert_eq!(set.region[1].density, 2.0);
    assert_eq!(set.region[0], blast.region[0]);
    let cases: [(&str, &str, &str); 5] = [
        ("blast-waves", "region.density=2", "region.N.density (N from 1; this scene has 3 regions)"),
        ("blast-waves", "region.4.density=2", "the scene has 3 regions, numbered from 1 to 3"),
        ("sod", "region.1.density=2", "`region.density` is a key of a scene of `[[region]]` tables, but `sod` is a two-state scene"),
        ("sod", "wave.amplitude=0.1", "`wave.amplitude` is a key of a sound-wave scene (`[wave]`), but `sod` is a two-state scene"),
        ("sound-wave", "left.density=2", "but `sound-wave` is a sound-wave scene"),
    ];
    for (scene, set, said) in cases {
        let (code, err) = code_and_stderr(&["run", scene, "--set", set]);
        assert_eq!(code, Some(2), "{set}: {err}");
        assert!(err.contains(said), "{set}: {err}");
        assert!(
            !err.contains("is not a table") && !err.contains("missing field"),
            "{err}"
        );
    }
    // Sod's tube as two regions, swept over the density of the second.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("regions.toml");
    std::fs::write(
        &scene,
        "name = \"regions\"\nlength = 1.0\nparticles = 400\nt_end = 0.01\n\
         snapshot_every = 0.01\n[sph]\nneighbors = 16\n\
         [[region]]\nfrom = 0.0\nto = 0.5\ndensity = 1.0\nvelocity = 0.0\npressure = 1.0\n\
         [[region]]\nfrom = 0.5\nto = 1.0\ndensity = 0.125\nvelocity = 0.0\npressure = 0.1\n",
    )
    .unwrap();
    let out = dir.path().join("sweep");
    let (code, err) = code_and_stderr(&[
        "sweep",
        path_str(&scene),
        "--vary",
        "region.2.density=0.125,0.25",
        "--jobs",
        "1",
        "--out",
        path_str(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (header, rows) = crate::common::csv_table(&out.join("sweep.csv"));
    assert!(header.iter().any(|h| h == "region.2.density"), "{header:?}");
    assert_eq!(rows.len(), 2, "{rows:?}");
}

/// `compare --reference` takes only a reference of the snapshot's problem that is a
/// physical state with distinct positions, and warns when it is not finer than the run.
#[test]
fn a_reference_must_be_of_the_scene_and_physical() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "run",
            "sod",
            "--neighbors",
            "16",
            "--t-end",
            "0.01",
            "--snapshot-every",
            "0.01",
            "--quiet",
            "--out",
            path_str(&out),
        ];
        args.extend(extra);
        let (code, err) = code_and_stderr(&args);
        assert_eq!(code, Some(0), "{err}");
        out.join("snapshot_0001.npy")
    };
    let coarse = run("coarse", &["--particles", "400"]);
    let fine = run("fine", &["--particles", "800"]);
    let denser = run("denser", &["--particles", "800", "--set", "left.density=2"]);
    let compare = |snapshot: &std::path::Path, reference: &std::path::Path| {
        let json = dir.path().join("l1.json");
        code_and_stderr(&[
            "compare",
            path_str(snapshot),
            "--reference",
            path_str(reference),
            "-o",
            path_str(&json),
        ])
    };
    let (code, err) = compare(&coarse, &fine);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let (code, err) = compare(&fine, &coarse);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: the reference")
            && err.contains("has 400 particles, not more than the 800"),
        "{err}"
    );
    let (code, err) = compare(&coarse, &denser);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("has other initial states"), "{err}");
    // Another scene's exact solution.
    let other = crate::common::scene_file(dir.path(), "name = \"sod\" => name = \"other\"");
    let exact = dir.path().join("exact.npy");
    let (code, err) = code_and_stderr(&[
        "exact",
        &other,
        "--time",
        "0.01",
        "--points",
        "4000",
        "--out",
        path_str(&exact),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, err) = compare(&coarse, &exact);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("it is of scene `other`, not `sod`"), "{err}");
    // Unphysical references: a negative density, a shared position, all at one x.
    let good = sph1d::snapshot::read(&fine).unwrap();
    type Tamper = fn(&mut sph1d::particles::Particles);
    let tampered: [(Tamper, &str); 3] = [
        (
            |p| p.density[7] = -1.0,
            "`rho` is -1 in slot 7: must be > 0",
        ),
        (
            |p| p.position[5] = p.position[4],
            "slots 4 and 5 are both at x = ",
        ),
        (
            |p| p.position.iter_mut().for_each(|x| *x = 0.5),
            "are both at x = 0.5",
        ),
    ];
    for (tamper, said) in tampered {
        let mut particles = good.particles.clone();
        tamper(&mut particles);
        let path = dir.path().join("tampered.npy");
        sph1d::snapshot::write(&path, &good.meta, &particles).unwrap();
        let (code, err) = compare(&coarse, &path);
        assert_eq!(code, Some(2), "{said}: {err}");
        assert!(err.contains(said), "{said}: {err}");
    }
}
