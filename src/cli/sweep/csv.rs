//! `sweep.csv`: one row per run, its settings, cost, L1 norms, whether it is on the
//! Pareto front, and the error of a run that failed.

use std::fmt::Write as _;

use super::pareto::pareto_rows;
use super::plan::SweepRow;
use crate::scene::SmoothingScale;

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The sweep as CSV: one row per run, the varied keys as extra columns after `finder`.
/// The smoothing scale is a `neighbors` column ($k$) for neighbour-mode runs and an `eta`
/// column for density-mode runs (both, each row filling its own, when the sweep varies
/// `sph.smoothing`).
pub fn to_csv(rows: &[SweepRow]) -> String {
    let front = pareto_rows(rows);
    let is_eta = |row: &SweepRow| matches!(row.smoothing, SmoothingScale::Eta(_));
    let eta_column = rows.iter().any(is_eta);
    let k_column = rows.is_empty() || !rows.iter().all(is_eta);
    let mut text = String::from("particles");
    if k_column {
        text.push_str(",neighbors");
    }
    if eta_column {
        text.push_str(",eta");
    }
    text.push_str(",kernel,finder");
    if let Some(first) = rows.first() {
        for (key, _) in &first.varied {
            text.push(',');
            text.push_str(&csv_field(key));
        }
    }
    text.push_str(
        ",steps,wall_seconds,total_wall_seconds,particle_updates_per_second,\
         l1_rho,l1_v,l1_p,l1_u,pareto,error\n",
    );
    for (i, row) in rows.iter().enumerate() {
        let _ = write!(text, "{}", row.particles);
        let (k, eta) = match row.smoothing {
            SmoothingScale::Neighbors(k) => (k.to_string(), String::new()),
            SmoothingScale::Eta(eta) => (String::new(), eta.to_string()),
        };
        if k_column {
            let _ = write!(text, ",{k}");
        }
        if eta_column {
            let _ = write!(text, ",{eta}");
        }
        let _ = write!(text, ",{},{}", row.kernel.name(), row.finder.name());
        for (_, value) in &row.varied {
            text.push(',');
            text.push_str(&csv_field(value));
        }
        match row.outcome.summary() {
            Some(s) => {
                let _ = write!(
                    text,
                    ",{},{:.6},{:.6},{:.6e}",
                    s.steps, s.wall_seconds, s.total_wall_seconds, s.particle_updates_per_second
                );
                match s.l1 {
                    Some(l1) => {
                        let _ = write!(
                            text,
                            ",{:.6e},{:.6e},{:.6e},{:.6e}",
                            l1.rho, l1.v, l1.p, l1.u
                        );
                    }
                    None => text.push_str(",,,,"),
                }
                let note = s.l1_note.as_deref().unwrap_or("");
                let _ = writeln!(
                    text,
                    ",{},{}",
                    front.binary_search(&i).is_ok(),
                    csv_field(note)
                );
            }
            None => {
                let error = row.outcome.to_string();
                let _ = writeln!(text, ",,,,,,,,,false,{}", csv_field(&error));
            }
        }
    }
    text
}
