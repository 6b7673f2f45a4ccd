//! The studies' tables, written with the `csv` crate (a field holding a comma, a quote
//! or a line break is quoted) by one function, [`csv_text`]: `sweep.csv`, one row per
//! run with its settings, cost, L1 norms, whether it is on the Pareto front, the
//! provenance of the run and the error of a run that failed (empty for every run that
//! finished, with or without L1 norms); `convergence.csv`, one
//! row per series and quantity with the fitted order; and the tables of
//! [`super::phase_spread`], [`super::scaling`] and `sph1d exact --csv`.

use super::convergence::{ConvergenceSeries, QUANTITIES};
use super::pareto::pareto_rows;
use super::plan::SweepRow;
use crate::scene::SmoothingScale;

/// `records` as CSV text: the one writer of every table (rows may differ in length).
pub fn csv_text(records: &[Vec<String>]) -> String {
    let mut writer = csv::WriterBuilder::new()
        .flexible(true)
        .from_writer(Vec::new());
    for record in records {
        // Writing into memory cannot fail.
        let _ = writer.write_record(record);
    }
    writer
        .into_inner()
        .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
        .unwrap_or_default()
}

/// Which smoothing columns a set of rows needs: `neighbors` ($k$) for neighbour-mode
/// rows, `eta` for density-mode rows, both when both occur (`neighbors` when there are
/// no rows at all).
pub struct SmoothingColumns {
    k: bool,
    eta: bool,
}

impl SmoothingColumns {
    /// The columns `scales` need.
    pub fn of(scales: &[SmoothingScale]) -> SmoothingColumns {
        let is_eta = |s: &SmoothingScale| matches!(s, SmoothingScale::Eta(_));
        SmoothingColumns {
            k: scales.is_empty() || !scales.iter().all(is_eta),
            eta: scales.iter().any(is_eta),
        }
    }

    /// Appends the columns' names to a header `record`.
    pub fn header(&self, record: &mut Vec<String>) {
        if self.k {
            record.push("neighbors".into());
        }
        if self.eta {
            record.push("eta".into());
        }
    }

    /// Appends a row's cells for `scale` to `record`.
    pub fn fields(&self, scale: SmoothingScale, record: &mut Vec<String>) {
        let (k, eta) = match scale {
            SmoothingScale::Neighbors(k) => (k.to_string(), String::new()),
            SmoothingScale::Eta(eta) => (String::new(), eta.to_string()),
        };
        if self.k {
            record.push(k);
        }
        if self.eta {
            record.push(eta);
        }
    }
}

/// The sweep as CSV: one row per run, the varied keys as extra columns after `finder`,
/// and the version, commit, lane form and thread count of each finished run.
/// The smoothing scale is a `neighbors` column ($k$) for neighbour-mode runs and an `eta`
/// column for density-mode runs (both, each row filling its own, when the sweep varies
/// `sph.smoothing`).
pub fn to_csv(rows: &[SweepRow]) -> String {
    let front = pareto_rows(rows);
    let scales: Vec<SmoothingScale> = rows.iter().map(|r| r.smoothing).collect();
    let columns = SmoothingColumns::of(&scales);
    let mut header = vec!["particles".to_string()];
    columns.header(&mut header);
    header.extend(["kernel".into(), "finder".into()]);
    if let Some(first) = rows.first() {
        header.extend(first.varied.iter().map(|(key, _)| key.clone()));
    }
    header.extend(
        [
            "steps",
            "wall_seconds",
            "total_wall_seconds",
            "particle_updates_per_second",
            "l1_rho",
            "l1_v",
            "l1_p",
            "l1_u",
            "pareto",
            "version",
            "commit",
            "lanes",
            "threads",
            "error",
        ]
        .map(String::from),
    );
    let mut records = vec![header];
    for (i, row) in rows.iter().enumerate() {
        let mut record = vec![row.particles.to_string()];
        columns.fields(row.smoothing, &mut record);
        record.extend([row.kernel.name().into(), row.finder.name().into()]);
        record.extend(row.varied.iter().map(|(_, value)| value.clone()));
        match row.outcome.record() {
            Some(r) => {
                record.extend([
                    r.steps.to_string(),
                    format!("{:.6}", r.wall_seconds),
                    format!("{:.6}", r.total_wall_seconds),
                    format!("{:.6e}", r.particle_updates_per_second),
                ]);
                match r.l1 {
                    Some(l1) => {
                        record.extend([l1.rho, l1.v, l1.p, l1.u].map(|norm| format!("{norm:.6e}")))
                    }
                    None => record.extend(std::iter::repeat_n(String::new(), 4)),
                }
                record.push(front.binary_search(&i).is_ok().to_string());
                let made = &r.provenance;
                record.extend([
                    made.version.clone(),
                    made.commit.clone(),
                    made.lanes.clone(),
                    made.threads.to_string(),
                ]);
                // A finished run has no error, also one without L1 norms (a cost-only
                // sweep says why once, before its runs).
                record.push(String::new());
            }
            None => {
                record.extend(std::iter::repeat_n(String::new(), 8));
                record.push("false".into());
                record.extend(std::iter::repeat_n(String::new(), 4));
                record.push(row.outcome.to_string());
            }
        }
        records.push(record);
    }
    csv_text(&records)
}

/// The convergence orders as CSV: per series (smoothing scale, kernel, finder, varied
/// values) and quantity, the runs fitted, their range of $N$ and the order $p$ of
/// $L_1 \propto N^{-p}$.
pub fn convergence_csv(series: &[ConvergenceSeries]) -> String {
    let scales: Vec<SmoothingScale> = series.iter().map(|s| s.smoothing).collect();
    let columns = SmoothingColumns::of(&scales);
    let mut header = Vec::new();
    columns.header(&mut header);
    header.extend(["kernel".into(), "finder".into()]);
    if let Some(first) = series.first() {
        header.extend(first.varied.iter().map(|(key, _)| key.clone()));
    }
    header.extend(
        [
            "quantity",
            "runs",
            "particles_min",
            "particles_max",
            "order",
        ]
        .map(String::from),
    );
    let mut records = vec![header];
    for s in series {
        for (q, (name, _)) in QUANTITIES.iter().enumerate() {
            let points = &s.points[q];
            let mut record = Vec::new();
            columns.fields(s.smoothing, &mut record);
            record.extend([s.kernel.name().into(), s.finder.name().into()]);
            record.extend(s.varied.iter().map(|(_, value)| value.clone()));
            let n_min = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let n_max = points.iter().map(|p| p.0).fold(0.0, f64::max);
            record.extend([
                name.to_string(),
                points.len().to_string(),
                n_min.to_string(),
                n_max.to_string(),
                s.order(q).map_or(String::new(), |p| format!("{p:.4}")),
            ]);
            records.push(record);
        }
    }
    csv_text(&records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_that_need_it_are_quoted() {
        let text = csv_text(&[
            vec!["a".into(), "b,c".into()],
            vec!["say \"hi\"".into(), "two\nlines".into()],
        ]);
        assert_eq!(text, "a,\"b,c\"\n\"say \"\"hi\"\"\",\"two\nlines\"\n");
    }
}
