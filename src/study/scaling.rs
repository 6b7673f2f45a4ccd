//! The scaling measurement of `sph1d scaling`: how the time per step grows with the
//! particle count $N$, for each neighbour finder, measured on the scene's initial state.
//!
//! For a point (finder, $N$, thread count) [`measure`] builds the scene's initial state,
//! takes one warm-up step, then times `steps` steps and as many calls of the finder
//! alone (the smoothing lengths from the $k$ nearest neighbours, on the state the steps
//! left) and gives the medians: `seconds_per_step`, `search_seconds_per_step`, and $N$ /
//! `seconds_per_step` as `particle_updates_per_second`. For each finder, part (step,
//! search) and thread count the exponent $p$ of $t \propto N^p$ is the least-squares
//! slope of [`super::fit::power_law`] ([`fits`]).
//!
//! Two rules keep the defaults (1-2-5 steps from $10^3$ to $10^7$ for both finders)
//! finite ([`refusal`]). The budget: an $N$ whose estimated step exceeds it is not
//! started, nor any larger one of that finder — the sort finder's estimate is
//! [`sort_step_seconds`], the grid finder has none — and once a measured step exceeds
//! it, no larger $N$ of that finder is run (the command's loop). The memory: an $N$ the
//! memory check of [`crate::run::memory`] refuses is not started, nor any larger one.

use std::time::Instant;

use super::fit::{power_law, PowerLaw};
use super::table::csv_text;
use crate::plot::{PowerLawLine, PowerLawPanel};
use crate::provenance;
use crate::run::memory;
use crate::scene::{FinderKind, Scene, SceneError};
use crate::sph::neighbors;
use crate::step::stability::Instability;
use crate::step::Simulation;

/// The largest particle count of the default lists.
pub const DEFAULT_MAX_PARTICLES: usize = 10_000_000;

/// The sort finder's estimated seconds per $N^2 \log_2 N$ and thread of one step. The
/// estimate only decides whether to warn before a run and where a scaling study stops,
/// so it need be right within a factor of a few on the machines sph1d runs on.
pub const SORT_SECONDS_PER_PAIR_LOG: f64 = 6e-9;

/// The estimated wall time of one step of the $O(N^2 \log N)$ sort finder,
/// [`SORT_SECONDS_PER_PAIR_LOG`] $\times N^2 \log_2 N$ / threads.
pub fn sort_step_seconds(particles: usize, threads: usize) -> f64 {
    let n = particles as f64;
    SORT_SECONDS_PER_PAIR_LOG * n * n * n.max(2.0).log2() / threads.max(1) as f64
}

/// One measured point.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingRow {
    /// Finder.
    pub finder: FinderKind,
    /// Particle count $N$.
    pub particles: usize,
    /// Neighbour count $k$.
    pub neighbors: usize,
    /// Worker threads.
    pub threads: usize,
    /// Median wall time of a full step.
    pub seconds_per_step: f64,
    /// Median wall time of the finder alone.
    pub search_seconds_per_step: f64,
}

impl ScalingRow {
    /// $N$ / `seconds_per_step`.
    pub fn particle_updates_per_second(&self) -> f64 {
        self.particles as f64 / self.seconds_per_step
    }
}

/// The fit of one finder, part and thread count.
#[derive(Clone, Debug)]
pub struct ScalingFit {
    /// Finder.
    pub finder: FinderKind,
    /// `"step"` or `"search"`.
    pub part: &'static str,
    /// Worker threads.
    pub threads: usize,
    /// The points $(N, t)$.
    pub points: Vec<(f64, f64)>,
    /// $t = c N^p$, with two $N$ or more.
    pub fit: Option<PowerLaw>,
}

/// The 1-2-5 sequence from $10^3$ to `max`.
pub fn default_particles(max: usize) -> Vec<usize> {
    let mut list = Vec::new();
    let mut decade = 1000usize;
    while decade <= max {
        for m in [1, 2, 5] {
            let n = m * decade;
            if n <= max {
                list.push(n);
            }
        }
        decade = decade.saturating_mul(10);
    }
    list
}

/// The median of `values` (not empty).
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    match values.len() % 2 {
        1 => values[m],
        _ => 0.5 * (values[m - 1] + values[m]),
    }
}

/// Why an $N$ is not started.
pub fn refusal(finder: FinderKind, n: usize, threads: usize, budget: f64) -> Option<String> {
    if finder == FinderKind::Sort {
        let estimate = sort_step_seconds(n, threads);
        if estimate > budget {
            return Some(format!(
                "the sort finder's estimated step at N = {n} on {} is {estimate:.3e} s, \
                 over the budget of {budget} s (--budget)",
                crate::counted(threads, "thread")
            ));
        }
    }
    memory::check(n, memory::available_bytes())
        .err()
        .map(|error| error.to_string())
}

/// Times one point: a warm-up step, then `steps` steps and `steps` finder calls.
/// Returns the row and the warm-up step's seconds.
pub fn measure(scene: &Scene, steps: usize) -> Result<(ScalingRow, f64), Instability> {
    let mut simulation = Simulation::new(scene)?;
    let step = |simulation: &mut Simulation| -> Result<f64, Instability> {
        let dt = simulation.next_time_step()?;
        let clock = Instant::now();
        simulation.step(dt)?;
        Ok(clock.elapsed().as_secs_f64())
    };
    let warm_up = step(&mut simulation)?;
    let mut step_seconds = Vec::with_capacity(steps);
    for _ in 0..steps {
        step_seconds.push(step(&mut simulation)?);
    }
    let p = &simulation.particles;
    let mut smoothing_length = vec![0.0; p.len()];
    let mut search_seconds = Vec::with_capacity(steps);
    let (x, id, length, k) = (&p.position, &p.id, scene.length, scene.sph.neighbors);
    use neighbors::NeighborFinder as _;
    for _ in 0..steps {
        let clock = Instant::now();
        let h = &mut smoothing_length;
        match scene.sph.finder {
            FinderKind::Grid => neighbors::GridFinder.smoothing_lengths_into(x, id, length, k, h),
            FinderKind::Sort => neighbors::SortFinder.smoothing_lengths_into(x, id, length, k, h),
        };
        search_seconds.push(clock.elapsed().as_secs_f64());
    }
    let row = ScalingRow {
        finder: scene.sph.finder,
        particles: scene.particles,
        neighbors: scene.sph.neighbors,
        threads: rayon::current_num_threads(),
        seconds_per_step: median(&mut step_seconds),
        search_seconds_per_step: median(&mut search_seconds),
    };
    Ok((row, warm_up))
}

/// The scene of one point.
pub fn point_scene(base: &Scene, finder: FinderKind, n: usize) -> Result<Scene, SceneError> {
    let mut scene = base.clone();
    scene.particles = n;
    scene.sph.finder = finder;
    scene.validate()?;
    Ok(scene)
}

/// The rows as `scaling.csv`, each with the provenance of the build that measured it.
pub fn to_csv(rows: &[ScalingRow]) -> String {
    let mut records = vec![[
        "finder",
        "particles",
        "neighbors",
        "threads",
        "seconds_per_step",
        "search_seconds_per_step",
        "particle_updates_per_second",
        "version",
        "commit",
        "lanes",
    ]
    .map(String::from)
    .to_vec()];
    for row in rows {
        records.push(vec![
            row.finder.name().to_string(),
            row.particles.to_string(),
            row.neighbors.to_string(),
            row.threads.to_string(),
            format!("{:.6e}", row.seconds_per_step),
            format!("{:.6e}", row.search_seconds_per_step),
            format!("{:.6e}", row.particle_updates_per_second()),
            provenance::VERSION.to_string(),
            provenance::COMMIT.to_string(),
            provenance::lane_form().to_string(),
        ]);
    }
    csv_text(&records)
}

/// The fits: one per finder, part and thread count, in the rows' order.
pub fn fits(rows: &[ScalingRow]) -> Vec<ScalingFit> {
    let mut fits: Vec<ScalingFit> = Vec::new();
    for row in rows {
        for (part, seconds) in [
            ("step", row.seconds_per_step),
            ("search", row.search_seconds_per_step),
        ] {
            let point = (row.particles as f64, seconds);
            match fits
                .iter_mut()
                .find(|f| (f.finder, f.part, f.threads) == (row.finder, part, row.threads))
            {
                Some(fit) => fit.points.push(point),
                None => fits.push(ScalingFit {
                    finder: row.finder,
                    part,
                    threads: row.threads,
                    points: vec![point],
                    fit: None,
                }),
            }
        }
    }
    for fit in &mut fits {
        fit.fit = power_law(&fit.points);
    }
    fits
}

/// A fit's name in the table and the legend.
pub fn fit_name(fit: &ScalingFit, threads_vary: bool) -> String {
    let threads = match threads_vary {
        true => format!(", {}", crate::counted(fit.threads, "thread")),
        false => String::new(),
    };
    let p = fit
        .fit
        .map_or("p = -".to_string(), |f| format!("p = {:.2}", f.exponent));
    format!("{} {}{threads}: {p}", fit.finder.name(), fit.part)
}

/// The figure's one panel: time per step and per search against $N$, a line per fit
/// with its exponent in the legend (the thread count too when it varies).
pub fn panel(fits: &[ScalingFit], threads_vary: bool) -> PowerLawPanel {
    PowerLawPanel {
        x_desc: "particles N".to_string(),
        x_log: true,
        y_desc: "wall time per step or search [s]".to_string(),
        lines: fits
            .iter()
            .map(|fit| PowerLawLine {
                name: fit_name(fit, threads_vary),
                points: fit.points.clone(),
                fit: fit.fit.map(|f| (f.exponent, f.prefactor)),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_lists_and_the_budget() {
        assert_eq!(
            default_particles(100_000),
            [1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000]
        );
        assert_eq!(default_particles(DEFAULT_MAX_PARTICLES).len(), 13);
        // The default budget of 10 s stops the sort finder after N = 10^4 on 2 threads.
        assert!(refusal(FinderKind::Sort, 10_000, 2, 10.0).is_none());
        let why = refusal(FinderKind::Sort, 20_000, 2, 10.0).unwrap();
        assert!(why.contains("budget of 10 s"), "{why}");
        assert!(refusal(FinderKind::Grid, 20_000, 2, 1e-9).is_none());
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        // The estimate: N^2 log2 N pair-log units per thread.
        let one = sort_step_seconds(1024, 1);
        assert!((one - SORT_SECONDS_PER_PAIR_LOG * 1024.0 * 1024.0 * 10.0).abs() < 1e-15);
        assert_eq!(sort_step_seconds(1024, 2), 0.5 * one);
    }

    #[test]
    fn rows_fit_per_finder_part_and_threads() {
        let row = |finder, particles: usize, threads, scale: f64| ScalingRow {
            finder,
            particles,
            neighbors: 8,
            threads,
            seconds_per_step: scale * particles as f64,
            search_seconds_per_step: 0.5 * scale * (particles as f64).powi(2),
        };
        let rows = [
            row(FinderKind::Grid, 1000, 1, 1e-7),
            row(FinderKind::Grid, 4000, 1, 1e-7),
            row(FinderKind::Grid, 1000, 2, 5e-8),
        ];
        let fits = fits(&rows);
        assert_eq!(fits.len(), 4);
        assert!((fits[0].fit.unwrap().exponent - 1.0).abs() < 1e-12);
        assert!((fits[1].fit.unwrap().exponent - 2.0).abs() < 1e-12);
        assert!(fits[2].fit.is_none() && fits[2].threads == 2);
        let csv = to_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "finder,particles,neighbors,threads,seconds_per_step,search_seconds_per_step,\
             particle_updates_per_second,version,commit,lanes"
        );
        assert!(
            lines[1].starts_with("grid,1000,8,1,1.000000e-4,5.000000e-2,1.000000e7,"),
            "{}",
            lines[1]
        );
        assert_eq!(lines.len(), 4);
    }
}
