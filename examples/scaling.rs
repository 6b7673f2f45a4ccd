//! Prints the scaling table of the `step`, `passes` and `finders` benchmarks from
//! criterion's results, with the exponent $p$ of a least-squares fit
//! $t \propto N^p$ per variant ([`sph1d::study::fit::power_law`]). A developer's tool for
//! the benchmarks; users measure the same with `sph1d scaling` (README, "Scaling").
//!
//! ```text
//! cargo bench --bench step && cargo bench --bench finders
//! cargo run --release --example scaling [CRITERION_DIR]
//! ```
//! `CRITERION_DIR` defaults to `$CARGO_TARGET_DIR/criterion` or `target/criterion`.
//! For each benchmark it reads the median of `<group>/<variant>/<N>/new/estimates.json`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use sph1d::study::fit::power_law;

/// Median time in nanoseconds of one benchmark.
fn median_ns(dir: &Path) -> Result<f64> {
    let path = dir.join("new").join("estimates.json");
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    let json: serde_json::Value = serde_json::from_str(&text)?;
    json["median"]["point_estimate"]
        .as_f64()
        .with_context(|| format!("no median in {}", path.display()))
}

/// Subdirectories of `dir`, sorted by name.
fn subdirs(dir: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n != "report"))
        .collect();
    dirs.sort();
    dirs
}

fn main() -> Result<()> {
    let root = match std::env::args().nth(1) {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or("target".into()))
            .join("criterion"),
    };
    for group in ["step", "passes", "finders"] {
        let group_dir = root.join(group);
        if !group_dir.is_dir() {
            continue;
        }
        println!("## {group}\n");
        println!("| variant | N | median time | ns per particle | particles/s |");
        println!("|---|---:|---:|---:|---:|");
        let mut fits = Vec::new();
        for variant in subdirs(&group_dir) {
            let name = variant
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut points: Vec<(f64, f64)> = Vec::new();
            for size in subdirs(&variant) {
                let Some(n) = size
                    .file_name()
                    .and_then(|n| n.to_str())
                    .and_then(|n| n.parse::<f64>().ok())
                else {
                    continue;
                };
                points.push((n, median_ns(&size)?));
            }
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(n, t) in &points {
                println!(
                    "| {name} | {n:.0} | {:.3} ms | {:.1} | {:.3e} |",
                    t * 1e-6,
                    t / n,
                    n / (t * 1e-9)
                );
            }
            if points.len() >= 2 {
                let (first, last) = (points[0], points[points.len() - 1]);
                let growth = (last.1 / last.0) / (first.1 / first.0) - 1.0;
                let p = power_law(&points).map_or(f64::NAN, |fit| fit.exponent);
                fits.push((name, p, growth, first.0, last.0));
            }
        }
        println!("\n| variant | fitted p in t ∝ N^p | per-particle cost growth | over N |");
        println!("|---|---:|---:|---|");
        for (name, p, growth, n0, n1) in fits {
            println!(
                "| {name} | {p:.3} | {:+.1}% | {n0:.0} → {n1:.0} |",
                100.0 * growth
            );
        }
        println!();
    }
    Ok(())
}
