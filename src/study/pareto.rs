//! The Pareto front of step-loop wall time against $L_1(\rho)$, over the figure's series
//! ([`pareto_front`]) or over the rows ([`pareto_rows`]), and the series the sweep figure
//! draws ([`figure_series`]).

use super::plan::SweepRow;
use crate::plot::{SweepPoint, SweepSeries};

/// Indices `(series, point)` of the Pareto front over all series, sorted by
/// wall time (ties by error, then by index).
///
/// A point is on the front if no other point is at least as fast *and* at
/// least as accurate while being strictly better in one of the two. Points
/// with a non-finite time or error are ignored. Exact duplicates do not
/// dominate each other, so both are kept.
pub fn pareto_front(series: &[SweepSeries]) -> Vec<(usize, usize)> {
    let pts: Vec<(usize, usize, f64, f64)> = series
        .iter()
        .enumerate()
        .flat_map(|(si, s)| {
            s.points
                .iter()
                .enumerate()
                .map(move |(pi, p)| (si, pi, p.wall_seconds, p.l1_density))
        })
        .filter(|&(_, _, t, e)| t.is_finite() && e.is_finite())
        .collect();
    let mut front: Vec<(usize, usize, f64, f64)> = pts
        .iter()
        .copied()
        .filter(|&(_, _, t, e)| {
            !pts.iter()
                .any(|&(_, _, t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect();
    front.sort_by(|a, b| {
        a.2.total_cmp(&b.2)
            .then(a.3.total_cmp(&b.3))
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    front.into_iter().map(|(s, p, _, _)| (s, p)).collect()
}

/// Indices of the rows on the Pareto front of wall time against $L_1(\rho)$.
pub fn pareto_rows(rows: &[SweepRow]) -> Vec<usize> {
    let (indices, points): (Vec<usize>, Vec<SweepPoint>) = rows
        .iter()
        .enumerate()
        .filter_map(|(i, row)| {
            let (wall_seconds, l1_density) = row.cost_and_error()?;
            Some((
                i,
                SweepPoint {
                    wall_seconds,
                    l1_density,
                    label: String::new(),
                },
            ))
        })
        .unzip();
    let series = [SweepSeries {
        name: String::new(),
        points,
    }];
    let mut front: Vec<usize> = pareto_front(&series)
        .into_iter()
        .map(|(_, p)| indices[p])
        .collect();
    front.sort_unstable();
    front
}

/// What the sweep figure draws: $L_1(\rho)$ against wall time, one series per kernel,
/// finder and varied values, points labelled with $N$ and $k$ (or $\eta$ in density mode), and the Pareto front over
/// all of them as `(series, point)` indices (runs without L1 norms are left out).
pub fn figure_series(rows: &[SweepRow]) -> (Vec<SweepSeries>, Vec<(usize, usize)>) {
    let mut series: Vec<SweepSeries> = Vec::new();
    // The legend names only what differs between the series, the keys without `sph.`.
    let kernels_vary = rows.iter().any(|r| r.kernel != rows[0].kernel);
    let finders_vary = rows.iter().any(|r| r.finder != rows[0].finder);
    for row in rows {
        let Some((wall_seconds, l1_density)) = row.cost_and_error() else {
            continue;
        };
        let mut parts: Vec<String> = Vec::new();
        if kernels_vary || row.varied.is_empty() {
            parts.push(row.kernel.name().to_string());
        }
        if finders_vary {
            parts.push(row.finder.name().to_string());
        }
        for (key, value) in &row.varied {
            let key = key.strip_prefix("sph.").unwrap_or(key);
            parts.push(format!("{key}={value}"));
        }
        let name = parts.join(", ");
        let point = SweepPoint {
            wall_seconds,
            l1_density,
            label: format!("N={} {}", row.particles, row.smoothing.label()),
        };
        match series.iter_mut().find(|s| s.name == name) {
            Some(s) => s.points.push(point),
            None => series.push(SweepSeries {
                name,
                points: vec![point],
            }),
        }
    }
    let front = pareto_front(&series);
    (series, front)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(t: f64, e: f64) -> SweepPoint {
        SweepPoint {
            wall_seconds: t,
            l1_density: e,
            label: format!("t={t} e={e}"),
        }
    }

    #[test]
    fn pareto_front_hand_made() {
        let series = vec![
            SweepSeries {
                name: "a".into(),
                points: vec![pt(1.0, 0.10), pt(2.0, 0.05), pt(4.0, 0.06), pt(8.0, 0.01)],
            },
            SweepSeries {
                name: "b".into(),
                points: vec![
                    pt(0.5, 0.20),
                    pt(2.0, 0.05), // duplicate of (0,1): kept
                    pt(3.0, 0.05), // same error, slower: dominated
                    pt(8.0, 0.02), // same time, worse: dominated
                    pt(f64::NAN, 0.0001),
                    pt(16.0, 0.005),
                ],
            },
            SweepSeries {
                name: "empty".into(),
                points: vec![],
            },
        ];
        assert_eq!(
            pareto_front(&series),
            vec![(1, 0), (0, 0), (0, 1), (1, 1), (0, 3), (1, 5)]
        );
        assert!(pareto_front(&[]).is_empty());
    }
}
