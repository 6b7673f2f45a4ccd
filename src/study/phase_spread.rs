//! The phase spread of a sweep that varies `interface_phase` $\varphi$: for each series
//! of runs that differ only in $\varphi$ (same $N$, smoothing scale, kernel, finder and
//! other varied values), and each quantity $q \in \{\rho, v, P, u\}$, the mean
//! $\bar L_1(q) = \frac1n \sum_\varphi L_1(q; \varphi)$, the minimum and the maximum over
//! its $n$ finished runs with L1 norms, and the phases of the smallest and largest
//! $L_1(\rho)$. It measures how much of an error is the luck of where the interfaces
//! fall in the particle lattice ([`crate::initial`]). A series needs two such runs.
//! `phase_spread.png` draws each series' $L_1(q)$ against $\varphi$, a panel per $q$.

use super::plan::SweepRow;
use super::table::{csv_text, SmoothingColumns};
use crate::exact::diagnostics::L1Norms;
use crate::plot::{PowerLawLine, PowerLawPanel};
use crate::scene::{FinderKind, KernelKind, SmoothingScale};

/// The scene key whose values a phase spread runs over.
pub const PHASE_KEY: &str = "interface_phase";

/// The file a sweep writes the spread into.
pub const FILE_NAME: &str = "phase_spread.csv";

/// The figure of the spread.
pub const FIGURE_NAME: &str = "phase_spread.png";

/// The quantities, as the figure's axes name them.
const QUANTITIES: [&str; 4] = ["ρ", "v", "P", "u"];

/// One series' runs over $\varphi$.
#[derive(Clone, Debug)]
pub struct PhaseSeries {
    /// Particle count $N$.
    pub particles: usize,
    /// Smoothing scale.
    pub smoothing: SmoothingScale,
    /// Kernel.
    pub kernel: KernelKind,
    /// Finder.
    pub finder: FinderKind,
    /// The other varied keys and their values.
    pub others: Vec<(String, String)>,
    /// $(\varphi$ as given, its L1 norms$)$, in the order of the rows.
    pub runs: Vec<(String, L1Norms)>,
}

fn norm(l1: &L1Norms, q: usize) -> f64 {
    [l1.rho, l1.v, l1.p, l1.u][q]
}

impl PhaseSeries {
    /// Mean, minimum and maximum of quantity `q` (0 ρ, 1 v, 2 P, 3 u).
    pub fn spread(&self, q: usize) -> (f64, f64, f64) {
        let values: Vec<f64> = self.runs.iter().map(|(_, l1)| norm(l1, q)).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, min, max)
    }

    /// The series' settings: `N = 7200`, `k = 3`, `cubic-spline`, `grid`, then each
    /// other varied `key=value`.
    fn settings(&self) -> Vec<String> {
        let mut settings = vec![
            format!("N = {}", self.particles),
            self.smoothing.to_string(),
            self.kernel.name().to_string(),
            self.finder.name().to_string(),
        ];
        settings.extend(
            self.others
                .iter()
                .map(|(key, value)| format!("{key}={value}")),
        );
        settings
    }

    /// The series' settings as one text: `N = 7200, k = 3, cubic-spline, grid`.
    pub fn name(&self) -> String {
        self.settings().join(", ")
    }

    /// The phases of the smallest and of the largest $L_1(\rho)$.
    pub fn best_and_worst(&self) -> (&str, &str) {
        let by_rho = |a: &&(String, L1Norms), b: &&(String, L1Norms)| a.1.rho.total_cmp(&b.1.rho);
        let best = self.runs.iter().min_by(by_rho);
        let worst = self.runs.iter().max_by(by_rho);
        match (best, worst) {
            (Some(best), Some(worst)) => (&best.0, &worst.0),
            _ => ("", ""),
        }
    }
}

/// The series of `rows` with finished runs at two phases or more, in the order of their
/// first row; empty when the sweep does not vary `interface_phase`.
pub fn phase_spread(rows: &[SweepRow]) -> Vec<PhaseSeries> {
    let mut series: Vec<PhaseSeries> = Vec::new();
    for row in rows {
        let Some(phase) = row
            .varied
            .iter()
            .find(|(key, _)| key == PHASE_KEY)
            .map(|(_, value)| value.clone())
        else {
            return Vec::new();
        };
        let Some(l1) = row.outcome.record().and_then(|r| r.l1) else {
            continue;
        };
        let others: Vec<(String, String)> = row
            .varied
            .iter()
            .filter(|(key, _)| key != PHASE_KEY)
            .cloned()
            .collect();
        let same = |s: &PhaseSeries| {
            s.particles == row.particles
                && s.smoothing == row.smoothing
                && s.kernel == row.kernel
                && s.finder == row.finder
                && s.others == others
        };
        match series.iter_mut().find(|s| same(s)) {
            Some(s) => s.runs.push((phase, l1)),
            None => series.push(PhaseSeries {
                particles: row.particles,
                smoothing: row.smoothing,
                kernel: row.kernel,
                finder: row.finder,
                others,
                runs: vec![(phase, l1)],
            }),
        }
    }
    series.retain(|s| s.runs.len() >= 2);
    series
}

/// One line per series: the spread of $L_1(\rho)$.
pub fn summary_lines(series: &[PhaseSeries]) -> Vec<String> {
    series
        .iter()
        .map(|s| {
            let (mean, min, max) = s.spread(0);
            let (best, worst) = s.best_and_worst();
            let name = s.name();
            format!(
                "  {name}: L1(rho) mean {mean:.4e}, min {min:.4e} ({PHASE_KEY}={best}), \
                 max {max:.4e} ({PHASE_KEY}={worst}) over {}",
                crate::counted(s.runs.len(), "phase")
            )
        })
        .collect()
}

/// The spread as CSV: one row per series, its settings, `runs`, the `phases` (separated
/// by spaces), `l1_Q_mean`, `l1_Q_min`, `l1_Q_max` for Q = rho, v, p, u, and the
/// `best_phase` and `worst_phase` of L1(ρ).
pub fn phase_spread_csv(series: &[PhaseSeries]) -> String {
    let scales: Vec<SmoothingScale> = series.iter().map(|s| s.smoothing).collect();
    let columns = SmoothingColumns::of(&scales);
    let mut header = vec!["particles".to_string()];
    columns.header(&mut header);
    header.extend(["kernel".into(), "finder".into()]);
    if let Some(first) = series.first() {
        header.extend(first.others.iter().map(|(key, _)| key.clone()));
    }
    header.extend(["runs".into(), "phases".into()]);
    for q in ["rho", "v", "p", "u"] {
        for stat in ["mean", "min", "max"] {
            header.push(format!("l1_{q}_{stat}"));
        }
    }
    header.extend(["best_phase".into(), "worst_phase".into()]);
    let mut records = vec![header];
    for s in series {
        let mut record = vec![s.particles.to_string()];
        columns.fields(s.smoothing, &mut record);
        record.extend([s.kernel.name().into(), s.finder.name().into()]);
        record.extend(s.others.iter().map(|(_, value)| value.clone()));
        let phases: Vec<&str> = s.runs.iter().map(|(phase, _)| phase.as_str()).collect();
        record.extend([s.runs.len().to_string(), phases.join(" ")]);
        for q in 0..4 {
            let (mean, min, max) = s.spread(q);
            record.extend([mean, min, max].map(|value| format!("{value:.6e}")));
        }
        let (best, worst) = s.best_and_worst();
        record.extend([best.to_string(), worst.to_string()]);
        records.push(record);
    }
    csv_text(&records)
}

/// The figure's names of `series`: the settings in which they differ (those all share
/// are left out, so that the legend stays short), or `N` and the smoothing scale when
/// there is one series.
fn labels(series: &[PhaseSeries]) -> Vec<String> {
    let settings: Vec<Vec<String>> = series.iter().map(PhaseSeries::settings).collect();
    let shared = |i: usize, value: &String| settings.iter().all(|s| s.get(i) == Some(value));
    settings
        .iter()
        .map(|own| match series.len() {
            1 => own[..2].join(", "),
            _ => own
                .iter()
                .enumerate()
                .filter(|(i, value)| !shared(*i, value))
                .map(|(_, value)| value.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
        .collect()
}

/// The figure's panels: one per quantity, a line per series, $L_1$ against $\varphi$.
pub fn panels(series: &[PhaseSeries]) -> Vec<PowerLawPanel> {
    let labels = labels(series);
    QUANTITIES
        .iter()
        .enumerate()
        .map(|(q, label)| PowerLawPanel {
            x_desc: format!("{PHASE_KEY} φ"),
            x_log: false,
            y_desc: format!("L₁ error of {label}"),
            lines: series
                .iter()
                .zip(&labels)
                .map(|(s, label)| PowerLawLine {
                    name: label.clone(),
                    points: s
                        .runs
                        .iter()
                        .filter_map(|(phase, l1)| Some((phase.parse().ok()?, norm(l1, q))))
                        .collect(),
                    fit: None,
                })
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::provenance::Provenance;
    use crate::study::plan::{RunRecord, SweepOutcome};

    fn row(particles: usize, cfl: &str, phase: &str, rho: f64) -> SweepRow {
        let record = RunRecord {
            steps: 10,
            wall_seconds: 1.0,
            total_wall_seconds: 1.0,
            particle_updates_per_second: 1.0,
            l1: Some(L1Norms {
                rho,
                v: 2.0 * rho,
                p: 3.0 * rho,
                u: 4.0 * rho,
            }),
            l1_note: None,
            provenance: Provenance::of_this_build(1),
        };
        SweepRow {
            particles,
            smoothing: SmoothingScale::Eta(1.0),
            kernel: KernelKind::CubicSpline,
            finder: FinderKind::Grid,
            varied: vec![
                ("sph.cfl".into(), cfl.into()),
                (PHASE_KEY.into(), phase.into()),
            ],
            outcome: SweepOutcome::Recorded(Box::new(record)),
        }
    }

    #[test]
    fn series_that_differ_only_in_the_phase_are_summarised() {
        let mut rows = vec![
            row(100, "0.8", "0", 4.0),
            row(100, "0.8", "0.5", 2.0),
            row(100, "0.6", "0", 1.0),
            row(100, "0.6", "0.5", 3.0),
            row(200, "0.8", "0", 5.0),
        ];
        // A failed run is left out of its series.
        rows.push(SweepRow {
            outcome: SweepOutcome::RecordedFailure("unstable".into()),
            ..row(100, "0.8", "0.75", 0.0)
        });
        let series = phase_spread(&rows);
        // N = 200 has one run only.
        assert_eq!(series.len(), 2);
        assert_eq!(series[0].spread(0), (3.0, 2.0, 4.0));
        assert_eq!(series[0].spread(3), (12.0, 8.0, 16.0));
        assert_eq!(series[0].best_and_worst(), ("0.5", "0"));
        assert_eq!(series[1].best_and_worst(), ("0", "0.5"));
        let csv = phase_spread_csv(&series);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "particles,eta,kernel,finder,sph.cfl,runs,phases,l1_rho_mean,l1_rho_min,\
             l1_rho_max,l1_v_mean,l1_v_min,l1_v_max,l1_p_mean,l1_p_min,l1_p_max,l1_u_mean,\
             l1_u_min,l1_u_max,best_phase,worst_phase"
        );
        assert!(
            lines[1].starts_with(
                "100,1,cubic-spline,grid,0.8,2,0 0.5,3.000000e0,2.000000e0,4.000000e0,"
            ),
            "{}",
            lines[1]
        );
        assert!(lines[2].ends_with(",0,0.5"), "{}", lines[2]);
        assert!(summary_lines(&series)[0].contains("min 2.0000e0 (interface_phase=0.5)"));
        let panels = panels(&series);
        assert_eq!(panels.len(), 4);
        assert!(!panels[0].x_log);
        assert_eq!(panels[3].lines[1].points, [(0.0, 4.0), (0.5, 12.0)]);
        // The two series differ only in the Courant number.
        assert_eq!(panels[0].lines[0].name, "sph.cfl=0.8");
        assert_eq!(labels(&series[..1]), ["N = 100, eta = 1"]);
    }

    #[test]
    fn a_sweep_that_does_not_vary_the_phase_has_no_spread() {
        let mut rows = vec![row(100, "0.8", "0", 1.0), row(100, "0.8", "0.5", 2.0)];
        for r in &mut rows {
            r.varied.retain(|(key, _)| key != PHASE_KEY);
        }
        assert!(phase_spread(&rows).is_empty());
    }
}
