//! Convergence orders of a sweep over the particle count: for each series (the runs
//! that share smoothing scale, kernel, finder and varied values) and each quantity
//! $q \in \{\rho, v, P, u\}$, the order $p$ of $L_1(q) \propto N^{-p}$, minus the
//! least-squares slope of $\ln L_1$ against $\ln N$ ([`crate::study::fit::power_law`]).
//!
//! A series needs finished runs with L1 norms at two particle counts or more. At fixed
//! $k$ (or $\eta$) the smoothing length shrinks as $1/N$, so for a shock tube, whose
//! error is dominated by the smeared discontinuities, $p \approx 1$ is what to expect.

use super::fit::{power_law, PowerLaw};
use super::plan::SweepRow;
use crate::exact::diagnostics::L1Norms;
use crate::plot::{PowerLawLine, PowerLawPanel};
use crate::scene::{FinderKind, KernelKind, SmoothingScale};

/// The quantities, as `convergence.csv` names them and as the figure labels them.
pub const QUANTITIES: [(&str, &str); 4] = [("rho", "ρ"), ("v", "v"), ("p", "P"), ("u", "u")];

fn norm(l1: &L1Norms, q: usize) -> f64 {
    [l1.rho, l1.v, l1.p, l1.u][q]
}

/// One series' L1 norms against $N$ and their fits.
#[derive(Clone, Debug)]
pub struct ConvergenceSeries {
    /// Its smoothing scale.
    pub smoothing: SmoothingScale,
    /// Its kernel.
    pub kernel: KernelKind,
    /// Its finder.
    pub finder: FinderKind,
    /// Its varied values.
    pub varied: Vec<(String, String)>,
    /// Per quantity (ρ, v, P, u), the points $(N, L_1)$.
    pub points: [Vec<(f64, f64)>; 4],
    /// Per quantity, $L_1 = c N^{e}$ (the order is $-e$).
    pub fits: [Option<PowerLaw>; 4],
}

impl ConvergenceSeries {
    /// The order $p$ of quantity `q`.
    pub fn order(&self, q: usize) -> Option<f64> {
        self.fits[q].map(|fit| -fit.exponent)
    }

    /// Its name in the printout and the legend: what differs from the other series.
    fn name(&self) -> String {
        let mut parts = vec![
            self.smoothing.label(),
            self.kernel.name().to_string(),
            self.finder.name().to_string(),
        ];
        for (key, value) in &self.varied {
            // A varied eta is the smoothing scale already named first.
            if key == "sph.eta" && matches!(self.smoothing, SmoothingScale::Eta(_)) {
                continue;
            }
            let key = key.strip_prefix("sph.").unwrap_or(key);
            parts.push(format!("{key}={value}"));
        }
        parts.join(", ")
    }
}

/// The series of `rows` with L1 norms at two or more particle counts, in the order of
/// their first row.
pub fn convergence(rows: &[SweepRow]) -> Vec<ConvergenceSeries> {
    let mut series: Vec<ConvergenceSeries> = Vec::new();
    for row in rows {
        let Some(l1) = row.outcome.record().and_then(|r| r.l1) else {
            continue;
        };
        let same = |s: &ConvergenceSeries| {
            s.smoothing == row.smoothing
                && s.kernel == row.kernel
                && s.finder == row.finder
                && s.varied == row.varied
        };
        let index = match series.iter().position(same) {
            Some(index) => index,
            None => {
                series.push(ConvergenceSeries {
                    smoothing: row.smoothing,
                    kernel: row.kernel,
                    finder: row.finder,
                    varied: row.varied.clone(),
                    points: Default::default(),
                    fits: [None; 4],
                });
                series.len() - 1
            }
        };
        for q in 0..4 {
            series[index].points[q].push((row.particles as f64, norm(&l1, q)));
        }
    }
    for s in &mut series {
        for q in 0..4 {
            s.points[q].sort_by(|a, b| a.0.total_cmp(&b.0));
            s.fits[q] = power_law(&s.points[q]);
        }
    }
    series.retain(|s| s.fits.iter().any(Option::is_some));
    series
}

/// One line per series: its orders.
pub fn summary_lines(series: &[ConvergenceSeries]) -> Vec<String> {
    series
        .iter()
        .map(|s| {
            let orders: Vec<String> = QUANTITIES
                .iter()
                .enumerate()
                .map(|(q, (_, label))| {
                    let p = s.order(q).map_or("-".to_string(), |p| format!("{p:.3}"));
                    format!("{label} {p}")
                })
                .collect();
            let n = &s.points[0];
            format!(
                "  {}: {} (N = {} … {}, {})",
                s.name(),
                orders.join(", "),
                n[0].0,
                n[n.len() - 1].0,
                crate::counted(n.len(), "run")
            )
        })
        .collect()
}

/// The figure's panels: one per quantity, a line per series with its fit.
pub fn panels(series: &[ConvergenceSeries]) -> Vec<PowerLawPanel> {
    QUANTITIES
        .iter()
        .enumerate()
        .map(|(q, (_, label))| PowerLawPanel {
            x_desc: "particles N".to_string(),
            x_log: true,
            y_desc: format!("L₁ error of {label}"),
            lines: series
                .iter()
                .map(|s| PowerLawLine {
                    name: format!(
                        "{}: p = {}",
                        s.name(),
                        s.order(q).map_or("-".to_string(), |p| format!("{p:.2}"))
                    ),
                    points: s.points[q].clone(),
                    fit: s.fits[q].map(|f| (f.exponent, f.prefactor)),
                })
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A series that varies eta names it once, as its smoothing scale; other varied
    /// keys follow the kernel and finder.
    #[test]
    fn a_varied_eta_is_named_once() {
        let series = |varied: &[(&str, &str)]| ConvergenceSeries {
            smoothing: SmoothingScale::Eta(1.6),
            kernel: KernelKind::WendlandC4,
            finder: FinderKind::Grid,
            varied: varied
                .iter()
                .map(|&(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            points: Default::default(),
            fits: [None; 4],
        };
        assert_eq!(
            series(&[("sph.eta", "1.6")]).name(),
            "eta=1.6, wendland-c4, grid"
        );
        assert_eq!(
            series(&[("sph.eta", "1.6"), ("sph.smoothing_tolerance", "1e-13")]).name(),
            "eta=1.6, wendland-c4, grid, smoothing_tolerance=1e-13"
        );
    }
}
