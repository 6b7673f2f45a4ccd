//! Sweeps over the particle count and across machines: the convergence orders of a
//! small Sod sweep, and shards 0/3, 1/3, 2/3 merged into the unsharded sweep's results;
//! merges of shards that do not make one sweep are refused.

use std::collections::HashMap;
use std::path::Path;

use crate::common::{csv_table, sph1d, stderr};

/// The seed scene with h = eta m / rho and the density-mode settings of
/// docs/accuracy.md ("Recommended settings": eta = 1, alpha = 0.25, beta = 2, cfl 0.8),
/// at N = 400, 800, 1600, two viscosities: six runs.
const SWEEP: [&str; 16] = [
    "sweep",
    "sod",
    "--particles",
    "400,800,1600",
    "--set",
    "sph.smoothing=density",
    "--set",
    "sph.eta=1.0",
    "--set",
    "sph.beta=2",
    "--set",
    "sph.cfl=0.8",
    "--vary",
    "sph.alpha=0.25,0.5",
    "--threads",
    "2",
];

fn sweep(extra: &[&str]) -> std::process::Output {
    let mut args = SWEEP.to_vec();
    args.extend_from_slice(extra);
    sph1d(&args)
}

/// `sweep.csv` without the columns that depend on the wall time.
fn without_wall_times(path: &Path) -> Vec<HashMap<String, String>> {
    let (header, rows) = csv_table(path);
    rows.into_iter()
        .map(|row| {
            header
                .iter()
                .cloned()
                .zip(row)
                .filter(|(column, _)| {
                    !matches!(
                        column.as_str(),
                        "wall_seconds"
                            | "total_wall_seconds"
                            | "particle_updates_per_second"
                            | "pareto"
                    )
                })
                .collect()
        })
        .collect()
}

#[test]
fn sod_converges_at_first_order_and_shards_merge_into_the_same_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let arg = |name: &str| path(name).to_str().unwrap().to_string();
    let output = sweep(&["--out", &arg("all")]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("convergence orders p of L1"), "{stdout}");

    // First order for the discontinuities of Sod's problem, in each series.
    let (header, rows) = csv_table(&path("all/convergence.csv"));
    assert_eq!(
        header,
        [
            "eta",
            "kernel",
            "finder",
            "sph.alpha",
            "quantity",
            "runs",
            "particles_min",
            "particles_max",
            "order"
        ]
    );
    assert_eq!(rows.len(), 8, "two series, four quantities");
    let rho: Vec<f64> = rows
        .iter()
        .filter(|r| r[4] == "rho")
        .map(|r| {
            assert_eq!(
                (r[5].as_str(), r[6].as_str(), r[7].as_str()),
                ("3", "400", "1600")
            );
            r[8].parse().unwrap()
        })
        .collect();
    assert_eq!(rho.len(), 2);
    for p in rho {
        assert!(0.8 < p && p < 1.2, "order of L1(rho): {p}");
    }
    assert!(path("all/convergence.png").exists());

    for i in 0..3 {
        let shard = format!("{i}/3");
        let output = sweep(&["--shard", &shard, "--out", &arg(&format!("s{i}"))]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        assert!(path(&format!("s{i}/shard.json")).exists());
        assert!(!path(&format!("s{i}/sweep.csv")).exists());
    }
    // Shard 1/3 ran combinations 1 and 4, into the unsharded sweep's folders.
    let mut runs: Vec<String> = std::fs::read_dir(path("s1/runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    runs.sort();
    assert_eq!(runs, ["001", "004"]);
    // Each run is the unsharded one's bit for bit, and so is what its shard keeps.
    let json = |path: std::path::PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let shard_files: Vec<serde_json::Value> = (0..3)
        .map(|i| json(path(&format!("s{i}/shard.json"))))
        .collect();
    for index in 0..6 {
        let run = format!("runs/{index:03}/summary.json");
        let whole = json(path(&format!("all/{run}")));
        let sharded = json(path(&format!("s{}/{run}", index % 3)));
        assert!(
            whole["l1"]["rho"].is_f64() && whole["steps"].is_u64(),
            "{whole}"
        );
        for key in ["steps", "l1", "energy_final", "momentum_final"] {
            assert_eq!(whole[key], sharded[key], "run {index}: {key}");
        }
        let kept = shard_files[index % 3]["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|row| row["index"] == index)
            .unwrap();
        assert_eq!(kept["finished"]["l1"], whole["l1"], "run {index}");
        assert_eq!(kept["finished"]["steps"], whole["steps"], "run {index}");
    }
    let output = sph1d(&[
        "sweep",
        "merge",
        &arg("s2"),
        &arg("s0"),
        &arg("s1"),
        "--out",
        &arg("merged"),
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let merged = without_wall_times(&path("merged/sweep.csv"));
    assert_eq!(merged.len(), 6);
    assert_eq!(merged, without_wall_times(&path("all/sweep.csv")));
    assert_eq!(
        csv_table(&path("merged/sweep.csv")).0,
        csv_table(&path("all/sweep.csv")).0
    );
    assert_eq!(
        std::fs::read(path("merged/convergence.csv")).unwrap(),
        std::fs::read(path("all/convergence.csv")).unwrap()
    );
    assert!(path("merged/sweep.png").exists() && path("merged/convergence.png").exists());

    // Not one sweep: refused with exit 2, naming the problem.
    let other = sph1d(&[
        "sweep",
        "sod",
        "--particles",
        "400",
        "--t-end",
        "0.01",
        "--shard",
        "0/1",
        "--out",
        &arg("other"),
    ]);
    assert_eq!(other.status.code(), Some(0), "{}", stderr(&other));
    for (shards, named) in [
        (vec!["s0", "s1"], "missing combinations 2, 5 of 6"),
        (vec!["s0", "s1", "s1", "s2"], "more than one shard: 1 (in"),
        (vec!["s0", "other"], "is a shard of another sweep"),
        (vec!["s0", "nothing"], "shard.json: cannot read"),
    ] {
        let mut args = vec!["sweep".to_string(), "merge".to_string()];
        args.extend(shards.iter().map(|s| arg(s)));
        args.extend(["--out".to_string(), arg("refused")]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = sph1d(&args);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{shards:?}: {message}");
        assert!(message.contains(named), "{shards:?}: {message}");
    }
    assert!(!path("refused").exists());
    for bad in ["3/3", "1", "a/2"] {
        let output = sweep(&["--shard", bad, "--out", &arg("bad")]);
        assert_eq!(output.status.code(), Some(2), "{bad}");
        assert!(stderr(&output).contains("--shard"), "{bad}");
    }
}

/// Every field of `shard.json` the digest does not cover is checked against the plan:
/// an edited count of combinations, row, wall time, scene, end time or window is
/// refused with exit 2 naming the shard and the field, never merged (nor allocated).
#[test]
fn edited_shard_fields_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("shard");
    let output = sph1d(&[
        "sweep",
        "sod",
        "--particles",
        "400,500",
        "--neighbors",
        "16",
        "--t-end",
        "0.02",
        "--shard",
        "0/1",
        "--out",
        shard.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let original: serde_json::Value =
        serde_json::from_slice(&std::fs::read(shard.join("shard.json")).unwrap()).unwrap();
    let merged = dir.path().join("merged");
    let merge = |file: &serde_json::Value| {
        std::fs::write(shard.join("shard.json"), file.to_string()).unwrap();
        sph1d(&[
            "sweep",
            "merge",
            shard.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ])
    };
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit, &str); 8] = [
        (
            "10^12 combinations",
            |f| f["combinations"] = 1_000_000_000_000u64.into(),
            "`combinations`",
        ),
        (
            "2^64 - 1 combinations",
            |f| f["combinations"] = u64::MAX.into(),
            "`combinations`",
        ),
        (
            "a row's N",
            |f| f["rows"][0]["particles"] = 123456.into(),
            "`rows[index 0]`",
        ),
        (
            "a negative wall time",
            |f| f["rows"][1]["finished"]["wall_seconds"] = (-1.0).into(),
            "`rows[index 1].wall_seconds`",
        ),
        ("the scene", |f| f["scene"] = "toro1".into(), "`scene`"),
        ("t_end", |f| f["t_end"] = 0.5.into(), "`t_end`"),
        (
            "the window",
            |f| f["window"] = serde_json::json!([0.1, 0.2]),
            "`window`",
        ),
        (
            "the shard",
            |f| f["shard"] = "1/2".into(),
            "`rows[index 0]`",
        ),
    ];
    for (what, edit, field) in edits {
        let mut file = original.clone();
        edit(&mut file);
        let output = merge(&file);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{what}: {text}");
        assert!(
            text.contains("shard.json") && text.contains(field),
            "{what}: {text}"
        );
        assert!(!merged.join("sweep.csv").exists(), "{what}: merged");
    }
    let output = merge(&original);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
}

/// A shard whose rows switch the smoothing mode (`--vary sph.smoothing=...`) merges: each
/// row records the smoothing scale of its own run (k in neighbour mode, eta in density
/// mode), not the base scene's, and the merge takes it.
#[test]
fn shards_that_vary_the_smoothing_mode_merge() {
    let dir = tempfile::tempdir().unwrap();
    let arg = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for (base_mode, shard) in [("neighbors", "n"), ("density", "d")] {
        let output = sph1d(&[
            "sweep",
            "sod",
            "--particles",
            "400",
            "--set",
            &format!("sph.smoothing={base_mode}"),
            "--set",
            "sph.eta=1.0",
            "--set",
            "t_end=0.02",
            "--vary",
            "sph.smoothing=neighbors,density",
            "--shard",
            "0/1",
            "--out",
            &arg(shard),
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        let output = sph1d(&[
            "sweep",
            "merge",
            &arg(shard),
            "--out",
            &arg(&format!("{shard}-all")),
        ]);
        assert!(output.status.success(), "{base_mode}: {}", stderr(&output));
        let (header, rows) = csv_table(&dir.path().join(format!("{shard}-all/sweep.csv")));
        let column = |name: &str| header.iter().position(|h| h == name).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0][column("neighbors")], "64", "{rows:?}");
        assert_eq!(rows[1][column("eta")], "1", "{rows:?}");
    }
}
