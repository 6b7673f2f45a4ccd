//! Scenes beyond two uniform states: the sound wave converges at second order as
//! shipped, three regions run stably with no exact solution, two regions have Sod's,
//! a smoothed start runs, restarts and sweeps, and bad keys of each form are refused
//! naming the key.

use crate::common::{sph1d, stderr};

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The `order` of `quantity` in a sweep's `convergence.csv` (one series).
fn order(convergence: &std::path::Path, quantity: &str) -> f64 {
    let text = std::fs::read_to_string(convergence).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (q, o) = (column("quantity"), column("order"));
    lines
        .map(|line| line.split(',').collect::<Vec<_>>())
        .find(|cells| cells[q] == quantity)
        .map(|cells| cells[o].parse().unwrap())
        .unwrap()
}

#[test]
fn the_sound_wave_converges_at_second_order_as_shipped() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wave");
    let output = sph1d(&[
        "sweep",
        "sound-wave",
        "--particles",
        "200,400,800,1600,3200",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let p = order(&out.join("convergence.csv"), "v");
    assert!(p >= 1.8, "order of L1(v): {p}");
    // Each doubling of N divides L1(v) by about 4.
    let sweep = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let header: Vec<&str> = sweep.lines().next().unwrap().split(',').collect();
    let v = header.iter().position(|h| *h == "l1_v").unwrap();
    let l1: Vec<f64> = sweep
        .lines()
        .skip(1)
        .map(|line| line.split(',').nth(v).unwrap().parse().unwrap())
        .collect();
    assert_eq!(l1.len(), 5);
    for pair in l1.windows(2) {
        assert!(pair[1] < pair[0] / 3.0, "{l1:?}");
    }
}

#[test]
fn three_regions_run_stably_to_their_end_and_say_they_have_no_exact_solution() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("blast");
    let output = sph1d(&["run", "blast-waves", "--out", out.to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["time"].as_f64(), Some(0.038));
    let change = summary["energy_relative_change"].as_f64().unwrap();
    assert!(change.abs() <= 1e-4, "energy change {change}");
    assert!(summary.get("l1").is_none_or(|l1| l1.is_null()), "{summary}");
    let note = summary["l1_note"].as_str().unwrap();
    assert!(note.contains("no exact solution (3 regions)"), "{note}");
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(printed.contains("no exact solution"), "{printed}");
}

#[test]
fn two_regions_have_the_exact_solution_of_two_states() {
    // N = 900 puts 800 cells on the left: the same lattice for both forms.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("two.toml");
    std::fs::write(
        &scene,
        "name = \"two\"\nlength = 1.0\nparticles = 900\nt_end = 0.05\nsnapshot_every = 0.05\n\
         [[region]]\nfrom = 0.0\nto = 0.5\ndensity = 1.0\nvelocity = 0.0\npressure = 1.0\n\
         [[region]]\nfrom = 0.5\nto = 1.0\ndensity = 0.125\nvelocity = 0.0\npressure = 0.1\n\
         [sph]\nneighbors = 16\n",
    )
    .unwrap();
    let (a, b) = (dir.path().join("regions"), dir.path().join("states"));
    let output = sph1d(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
        "-q",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let output = sph1d(&[
        "run",
        "sod",
        "--particles",
        "900",
        "--neighbors",
        "16",
        "--t-end",
        "0.05",
        "--snapshot-every",
        "0.05",
        "--out",
        b.to_str().unwrap(),
        "-q",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let (regions, states) = (json(&a.join("summary.json")), json(&b.join("summary.json")));
    assert_eq!(regions["steps"], states["steps"]);
    for q in ["rho", "v", "p", "u"] {
        let (x, y) = (
            regions["l1"][q].as_f64().unwrap(),
            states["l1"][q].as_f64().unwrap(),
        );
        assert!((x - y).abs() <= 1e-6 * y, "{q}: {x} {y}");
    }
}

#[test]
fn bad_keys_of_each_form_are_exit_2_naming_key_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for (scene, set, words) in [
        (
            "sound-wave",
            "wave.amplitude=2",
            ["wave.amplitude", "2", "(0, 1)"],
        ),
        (
            "sound-wave",
            "wave.wavelengths=0",
            ["wave.wavelengths", "0", "[1, particles / 8"],
        ),
        (
            "sound-wave",
            "interface_phase=0.5",
            ["interface_phase", "0.5", "not a wave"],
        ),
        (
            "blast-waves",
            "sph.neighbors=2",
            ["particles", "5", "region.1"],
        ),
        (
            "sod",
            "wave.amplitude=0.1",
            ["wave.amplitude", "sound-wave scene", "two-state scene"],
        ),
    ] {
        // blast-waves with 5 particles: the fewest k = 2 allows, too few for its regions.
        let few = ["--set", "particles=5"];
        let extra = if scene == "blast-waves" {
            &few[..]
        } else {
            &[][..]
        };
        let output = sph1d(&[&["run", scene, "--set", set, "--out", out][..], extra].concat());
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{set}: {err}");
        for word in words {
            assert!(err.contains(word), "{set}: `{word}` not in {err}");
        }
        assert!(!std::path::Path::new(out).exists(), "{set}: wrote {out}");
    }
    let file = dir.path().join("gap.toml");
    let text = toml_of("blast-waves").replacen("from = 0.9", "from = 0.8", 1);
    std::fs::write(&file, text).unwrap();
    let output = sph1d(&["run", file.to_str().unwrap(), "--out", out]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(
        err.contains("region.3.from") && err.contains("region.2.to = 0.9"),
        "{err}"
    );
}

/// A built-in scene's TOML as `sph1d` writes it into snapshots.
fn toml_of(name: &str) -> String {
    sph1d::scene::Scene::load(name).unwrap().to_toml()
}

#[test]
fn a_sweep_of_a_scene_without_exact_solution_reports_cost_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let output = sph1d(&[
        "sweep",
        "blast-waves",
        "--particles",
        "400,800",
        "--neighbors",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    assert!(err.contains("the sweep reports cost only"), "{err}");
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(printed.contains("no Pareto front"), "{printed}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for row in rows {
        // A finished run has no error: the sweep said once why it has no L1 norms.
        assert!(row.contains(",,,,false,") && row.ends_with(','), "{row}");
    }
}

/// An NPY file of one record with `<f8` arrays `columns`, as `np.save` writes it.
fn npy(path: &std::path::Path, columns: &[(&str, &[f64])]) {
    use sph1d::npy::{Dtype, Field};
    let columns: Vec<(Field, Vec<u8>)> = columns
        .iter()
        .map(|(name, values)| {
            let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
            (Field::array(name, Dtype::Float64, values.len()), bytes)
        })
        .collect();
    std::fs::write(path, sph1d::npy::record_file(1, &columns, false).unwrap()).unwrap();
}

#[test]
fn a_snapshot_fed_back_as_initial_runs_as_the_restart_from_it() {
    use sph1d::exact::solution::ExactSolution;
    use sph1d::scene::Scene;
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let run = |args: &[&str]| {
        let output = sph1d(args);
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
    };
    let (a, b) = (path("a"), path("b"));
    let common = ["--particles", "800", "--neighbors", "16", "-q"];
    run(&[
        &[
            "run",
            "sod",
            "--t-end",
            "0.05",
            "--snapshot-every",
            "0.025",
            "--out",
            &a,
        ][..],
        &common,
    ]
    .concat());
    run(&[
        "run",
        "--restart",
        &format!("{a}/snapshot_0001.npy"),
        "--out",
        &b,
        "-q",
    ]);
    // The snapshot's own settings, from its time on: relative to the scene's folder.
    std::fs::write(
        dir.path().join("again.toml"),
        "name = \"again\"\nlength = 1.0\ninitial = \"a/snapshot_0001.npy\"\nt_end = 0.025\n\
         snapshot_every = 0.025\n[sph]\nneighbors = 16\n",
    )
    .unwrap();
    let c = path("c");
    run(&["run", &path("again.toml"), "--out", &c, "-q"]);
    let summary = |folder: &str| json(&std::path::Path::new(folder).join("summary.json"));
    let (restarted, again) = (summary(&b), summary(&c));
    let steps =
        |s: &serde_json::Value| s["steps"].as_u64().unwrap() - s["start_step"].as_u64().unwrap();
    assert_eq!(steps(&restarted), steps(&again));
    assert_eq!(again["particles"], 800);
    assert!(again["l1_note"]
        .as_str()
        .unwrap()
        .contains("no exact solution"));
    // The same state at the end, to round-off: Sod's L1 norms of both to 6 digits.
    let read = |file: String| sph1d::snapshot::read(std::path::Path::new(&file)).unwrap();
    let (end_b, end_c) = (
        read(format!("{b}/snapshot_0002.npy")),
        read(format!("{c}/snapshot_0001.npy")),
    );
    let sod = Scene::seed();
    let exact = ExactSolution::of(&sod).unwrap();
    let l1_b = exact.compare(&end_b.particles, 0.05, None).unwrap().l1;
    let l1_c = exact.compare(&end_c.particles, 0.05, None).unwrap().l1;
    for (x, y) in [
        (l1_b.rho, l1_c.rho),
        (l1_b.v, l1_c.v),
        (l1_b.p, l1_c.p),
        (l1_b.u, l1_c.u),
    ] {
        assert!((x - y).abs() <= 5e-7 * x, "{x} {y}");
    }
    // Not bitwise: the run's last force pass took the viscosity's velocities predicted
    // to the end of the step, the new run's first one the final velocities, so the first
    // step's viscous forces differ at O(dt). The positions stay within 4e-10 (measured).
    assert_eq!(end_b.particles.id, end_c.particles.id);
    let (xb, xc) = (&end_b.particles.position, &end_c.particles.position);
    for (x, y) in xb.iter().zip(xc) {
        assert!((x - y).abs() < 1e-8, "{x} {y}");
    }
}

#[test]
fn an_initial_state_from_numpy_runs_and_bad_files_are_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let n = 400;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    let u: Vec<f64> = x.iter().map(|&x| if x < 0.5 { 2.5 } else { 2.0 }).collect();
    let (v, m) = (vec![0.0; n], vec![1.0 / n as f64; n]);
    let scene = "name = \"numpy\"\nlength = 1.0\ninitial = \"state.npy\"\nt_end = 0.02\n\
                 snapshot_every = 0.02\n[sph]\nneighbors = 16\n";
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    let scene_path = dir.path().join("scene.toml");
    let out = dir.path().join("out");
    let run = || {
        sph1d(&[
            "run",
            scene_path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ])
    };
    npy(
        &dir.path().join("state.npy"),
        &[("x", &x), ("v", &v), ("m", &m), ("u", &u)],
    );
    let output = run();
    assert!(output.status.success(), "{}", stderr(&output));
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["particles"], n);
    assert_eq!(summary["time"].as_f64(), Some(0.02));
    let mut nan = u.clone();
    nan[7] = f64::NAN;
    let mut early = x.clone();
    early.swap(10, 11);
    let short = &m[..n - 1];
    for (columns, words) in [
        (
            vec![("x", &x[..]), ("v", &v[..]), ("m", &m[..])],
            vec!["`u`"],
        ),
        (
            vec![("x", &x[..]), ("v", &v[..]), ("m", &m[..]), ("u", &nan[..])],
            vec!["u", "7", "NaN"],
        ),
        (
            vec![
                ("x", &early[..]),
                ("v", &v[..]),
                ("m", &m[..]),
                ("u", &u[..]),
            ],
            vec!["x", "11"],
        ),
        (
            vec![("x", &x[..]), ("v", &v[..]), ("m", short), ("u", &u[..])],
            vec!["m"],
        ),
    ] {
        std::fs::remove_dir_all(&out).ok();
        npy(&dir.path().join("state.npy"), &columns);
        let output = run();
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{words:?}: {err}");
        assert!(err.contains("state.npy"), "{err}");
        for word in words {
            assert!(err.contains(word), "`{word}` not in {err}");
        }
        assert!(!out.exists(), "{err}");
    }
    std::fs::remove_file(dir.path().join("state.npy")).unwrap();
    let output = run();
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    // A count that is not the file's is refused.
    npy(
        &dir.path().join("state.npy"),
        &[("x", &x), ("v", &v), ("m", &m), ("u", &u)],
    );
    std::fs::write(&scene_path, format!("particles = 500\n{scene}")).unwrap();
    let output = run();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(err.contains("particles") && err.contains("400"), "{err}");
    // Studies that place particles of their own refuse a file's.
    std::fs::write(&scene_path, scene).unwrap();
    let scene_arg = scene_path.to_str().unwrap();
    let sweep = dir.path().join("sweep");
    for args in [
        &[
            "sweep",
            scene_arg,
            "--particles",
            "200,400",
            "--out",
            sweep.to_str().unwrap(),
        ][..],
        &[
            "scaling",
            scene_arg,
            "--particles",
            "200",
            "--out",
            sweep.to_str().unwrap(),
        ][..],
    ] {
        let output = sph1d(args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("file"), "{err}");
        assert!(!sweep.exists(), "{args:?}");
    }
}

#[test]
fn a_smoothed_start_runs_restarts_sweeps_and_refuses_a_bad_width() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let args = ["run", "sod-matched", "--t-end", "0.02", "--out"];
        let output = sph1d(&[&args[..], &[out.to_str().unwrap()], extra].concat());
        assert!(output.status.success(), "{name}: {}", stderr(&output));
        (out, String::from_utf8_lossy(&output.stdout).into_owned())
    };
    let (sharp, _) = run("sharp", &[]);
    let (smooth, printed) = run("smooth", &["--set", "interface_width=1"]);
    let (sharp, smooth_summary) = (
        json(&sharp.join("summary.json")),
        smooth.join("summary.json"),
    );
    let summary = json(&smooth_summary);
    // Against the sharp problem's solution, and saying so.
    assert_ne!(summary["l1"], sharp["l1"], "{summary}");
    assert!(sharp.get("l1_note").is_none_or(|n| n.is_null()), "{sharp}");
    let note = summary["l1_note"].as_str().unwrap();
    assert!(
        note.contains("sharp start") && note.contains("interface_width = 1"),
        "{note}"
    );
    assert!(printed.contains("sharp start"), "{printed}");
    // The snapshots carry the key, so a restart continues the smoothed run exactly.
    let output = sph1d(&[
        "run",
        "--restart",
        smooth.join("snapshot_0000.npy").to_str().unwrap(),
        "--out",
        dir.path().join("restart").to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let restarted = json(&dir.path().join("restart/summary.json"));
    assert_eq!(restarted["l1"], summary["l1"]);
    assert_eq!(restarted["steps"], summary["steps"]);
    // A sweep over the width.
    let sweep = dir.path().join("sweep");
    let output = sph1d(&[
        "sweep",
        "sod-matched",
        "--t-end",
        "0.01",
        "--vary",
        "interface_width=0,1,1.5",
        "--out",
        sweep.to_str().unwrap(),
        "-q",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let csv = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let widths: Vec<&str> = rows.iter().map(|r| r[column("interface_width")]).collect();
    assert_eq!(widths, ["0", "1", "1.5"]);
    let l1: Vec<&str> = rows.iter().map(|r| r[column("l1_rho")]).collect();
    assert!(l1[0] != l1[1] && l1[1] != l1[2], "{l1:?}");
    assert!(rows.iter().all(|r| r[column("error")].is_empty()), "{csv}");
    // Bad widths: exit 2 naming the key, the value and the range, nothing written.
    let out = dir.path().join("bad");
    for (value, words) in [
        ("-1", ["interface_width", "-1", "[1e-6, 3200]"]),
        ("3201", ["interface_width", "3201", "[1e-6, 3200]"]),
        ("nan", ["interface_width", "NaN", "[1e-6, 3200]"]),
    ] {
        let set = format!("interface_width={value}");
        let output = sph1d(&[
            "run",
            "sod-matched",
            "--set",
            &set,
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{set}: {err}");
        for word in words {
            assert!(err.contains(word), "{set}: `{word}` not in {err}");
        }
        assert!(!out.exists(), "{set}: wrote {}", out.display());
    }
    let output = sph1d(&[
        "run",
        "sound-wave",
        "--set",
        "interface_width=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(
        err.contains("interface_width") && err.contains("two-state"),
        "{err}"
    );
}
