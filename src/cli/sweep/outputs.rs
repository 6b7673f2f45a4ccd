//! What a sweep writes and prints once its rows are in: `sweep.csv` and `sweep.png`
//! with the Pareto front, the phase spread when it varies `interface_phase`, and the
//! convergence orders when it varies the particle count.

use std::path::Path;

use crate::atomic;
use crate::cli::WriteFailure;
use crate::plot;
use crate::study::convergence::{self, convergence};
use crate::study::pareto::{figure_series, pareto_rows};
use crate::study::phase_spread::{self, phase_spread, phase_spread_csv};
use crate::study::plan::SweepRow;
use crate::study::table::{convergence_csv, to_csv};

/// What the outputs' titles say of a sweep.
pub(super) struct Described {
    pub(super) scene: String,
    pub(super) t_end: f64,
    pub(super) window: Option<[f64; 2]>,
    pub(super) threads: String,
}

/// Writes `sweep.csv` and `sweep.png`, prints the Pareto front and the phase spread
/// (writing `phase_spread.csv` and `.png` when the sweep varies `interface_phase`),
/// and, when the rows have two particle counts or more, prints the convergence orders
/// and writes `convergence.csv` and `convergence.png`.
pub(super) fn write_outputs(
    out: &Path,
    described: &Described,
    rows: &[SweepRow],
) -> anyhow::Result<()> {
    let csv = out.join("sweep.csv");
    atomic::write_atomically(&csv, to_csv(rows).as_bytes())
        .map_err(|e| WriteFailure::new(&csv, e))?;
    let window = described
        .window
        .map(|[a, b]| format!(", {a} < x < {b}"))
        .unwrap_or_default();
    let title = format!(
        "{}: L₁(ρ) at t = {}{window} against step-loop wall time, {}",
        described.scene, described.t_end, described.threads
    );
    let png = out.join("sweep.png");
    let (series, front) = figure_series(rows);
    match plot::plot_sweep(&png, &title, &series, &front) {
        Ok(()) => crate::note!("wrote {} and {}", csv.display(), png.display()),
        // A figure that cannot be written is a failed output (exit 1); one that
        // cannot be drawn (nothing to draw) is said and skipped.
        Err(error @ plot::PlotError::Io { .. }) => {
            return Err(anyhow::Error::new(error)
                .context(format!("wrote {}, but not the figure", csv.display())))
        }
        Err(error) => crate::note!("wrote {}; no figure: {error}", csv.display()),
    }
    let mut front = pareto_rows(rows);
    match front.is_empty() {
        true => crate::say!("no Pareto front: no run has L1 norms"),
        false => crate::say!("Pareto front (fastest first):"),
    }
    front.sort_by(|&a, &b| {
        let (ta, tb) = (rows[a].cost_and_error(), rows[b].cost_and_error());
        ta.map(|t| t.0)
            .partial_cmp(&tb.map(|t| t.0))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for i in front {
        let row = &rows[i];
        if let Some((wall, l1)) = row.cost_and_error() {
            crate::say!(
                "  {wall:.3} s  L1(rho) {l1:.4e}  N = {}, {}, {}",
                row.particles,
                row.smoothing,
                row.series()
            );
        }
    }
    let title = format!(
        "{}: L₁ at t = {}{window} against where the interfaces fall in the lattice",
        described.scene, described.t_end
    );
    write_phase_spread(out, &title, rows)?;
    let mut counts: Vec<usize> = rows.iter().map(|r| r.particles).collect();
    counts.sort_unstable();
    counts.dedup();
    if counts.len() < 2 {
        return Ok(());
    }
    let series = convergence(rows);
    if series.is_empty() {
        crate::say!("no convergence orders: no series has L1 norms at two particle counts");
        return Ok(());
    }
    crate::say!("convergence orders p of L1 ∝ N^-p (least squares of log L1 against log N):");
    for line in convergence::summary_lines(&series) {
        crate::say!("{line}");
    }
    let csv = out.join("convergence.csv");
    atomic::write_atomically(&csv, convergence_csv(&series).as_bytes())
        .map_err(|e| WriteFailure::new(&csv, e))?;
    let title = format!(
        "{}: L₁ at t = {}{window} against N, with the fitted orders p of L₁ ∝ N^-p",
        described.scene, described.t_end
    );
    let png = out.join("convergence.png");
    match plot::plot_power_laws(&png, &title, &convergence::panels(&series)) {
        Ok(()) => crate::note!("wrote {} and {}", csv.display(), png.display()),
        // A figure that cannot be written is a failed output (exit 1); one that
        // cannot be drawn (nothing to draw) is said and skipped.
        Err(error @ plot::PlotError::Io { .. }) => {
            return Err(anyhow::Error::new(error)
                .context(format!("wrote {}, but not the figure", csv.display())))
        }
        Err(error) => crate::note!("wrote {}; no figure: {error}", csv.display()),
    }
    Ok(())
}

/// When `rows` vary `interface_phase`, prints the spread of each series and writes
/// [`phase_spread::FILE_NAME`] and [`phase_spread::FIGURE_NAME`] (under `title`) into `out`.
fn write_phase_spread(out: &Path, title: &str, rows: &[SweepRow]) -> anyhow::Result<()> {
    let series = phase_spread(rows);
    if series.is_empty() {
        return Ok(());
    }
    crate::say!(
        "spread over {} (series that differ only in it):",
        phase_spread::PHASE_KEY
    );
    for line in phase_spread::summary_lines(&series) {
        crate::say!("{line}");
    }
    let csv = out.join(phase_spread::FILE_NAME);
    atomic::write_atomically(&csv, phase_spread_csv(&series).as_bytes())
        .map_err(|e| WriteFailure::new(&csv, e))?;
    let png = out.join(phase_spread::FIGURE_NAME);
    match plot::plot_power_laws(&png, title, &phase_spread::panels(&series)) {
        Ok(()) => crate::note!("wrote {} and {}", csv.display(), png.display()),
        // A figure that cannot be written is a failed output (exit 1); one that
        // cannot be drawn (nothing to draw) is said and skipped.
        Err(error @ plot::PlotError::Io { .. }) => {
            return Err(anyhow::Error::new(error)
                .context(format!("wrote {}, but not the figure", csv.display())))
        }
        Err(error) => crate::note!("wrote {}; no figure: {error}", csv.display()),
    }
    Ok(())
}
