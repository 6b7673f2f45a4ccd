//! Scenes beyond two uniform states: the sound wave converges at second order as
//! shipped, three regions run stably with no exact solution, two regions have Sod's,
//! and bad keys of each form are refused naming the key.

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
            ["particles", "5", "region[0]"],
        ),
        ("sod", "wave.amplitude=0.1", ["wave", "density", "missing"]),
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
        err.contains("region[2].from") && err.contains("region[1].to = 0.9"),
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
        assert!(
            row.contains(",,,,false,") && row.contains("no exact solution"),
            "{row}"
        );
    }
}
