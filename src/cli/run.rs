//! `sph1d run`: its options ([`RunArgs`]) and the command that runs a scene, or
//! continues a run from a snapshot, and reports the summary.
//!
//! The options override the scene's values; the result is validated as a whole before
//! anything is written. `run --restart SNAPSHOT` continues a run from one of its
//! snapshots instead: the scene comes from the snapshot, changed only in its limits and
//! cadence ([`restart::Changes`]), and `--out` defaults to the snapshot's folder.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use super::values::{self, whole, MAX_STEPS};
use crate::run::{self, restart, RunSummary};
use crate::scene::{FinderKind, KernelKind, Scene, SceneError};
use crate::study::scaling::sort_step_seconds;

/// Options of `sph1d run` (also taken by `sph1d` without a subcommand).
#[derive(Debug, Default, Args)]
pub struct RunArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(value_name = "SCENE", default_value = "sod", value_parser = values::SceneName)]
    pub scene: String,
    /// Output folder [default: output/SCENE-NAME].
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Total particle count N.
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>(1, u64::MAX))]
    pub particles: Option<usize>,
    /// Neighbour count k.
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>(2, u64::MAX))]
    pub neighbors: Option<usize>,
    /// Smoothing kernel [default: the scene's].
    #[arg(long, value_parser = values::choice::<KernelKind>())]
    pub kernel: Option<KernelKind>,
    /// Neighbour finder.
    #[arg(long, value_parser = values::choice::<FinderKind>())]
    pub finder: Option<FinderKind>,
    /// End time.
    #[arg(long, allow_negative_numbers = true, value_parser = values::positive)]
    pub t_end: Option<f64>,
    /// Interval between snapshots.
    #[arg(long, allow_negative_numbers = true, value_parser = values::positive)]
    pub snapshot_every: Option<f64>,
    /// Stop after this many steps if t_end is not reached (exit 1) [default: the scene's,
    /// 10^7].
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u64>(1, MAX_STEPS))]
    pub max_steps: Option<u64>,
    /// Stop as unstable when the time step falls below this fraction of the end time
    /// [default: the scene's, 1e-9].
    #[arg(long, allow_negative_numbers = true, value_parser = values::fraction)]
    pub time_step_floor: Option<f64>,
    /// Worker threads [default: all cores].
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u16>(1, u16::MAX as u64))]
    pub threads: Option<u16>,
    /// Override any scene key (`sph1d keys` lists them), e.g. `--set
    /// sph.kernel=wendland-c4` (repeatable; applied after the other options). With --restart only t_end, snapshot_every, max_steps,
    /// time_step_floor and l1_window, which do not change the physics.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
    /// Continue the run that wrote SNAPSHOT: scene and settings come from the snapshot;
    /// --t-end, --max-steps, --time-step-floor, --snapshot-every (which renumbers the
    /// later snapshots) and --set of those keys or l1_window may change them, nothing
    /// else; --out defaults to the snapshot's folder.
    #[arg(
        long,
        value_name = "SNAPSHOT",
        conflicts_with_all = ["scene", "particles", "neighbors", "kernel", "finder"]
    )]
    pub restart: Option<PathBuf>,
    /// Replace sph1d's files in an output folder that holds another scene's output.
    #[arg(long)]
    pub overwrite: bool,
    /// Write a row of conservation.csv every N steps, and one for the last step.
    #[arg(long, value_name = "N", default_value_t = 1, allow_negative_numbers = true, value_parser = whole::<u64>(1, u64::MAX))]
    pub log_every: u64,
}

impl RunArgs {
    /// The scene with the command-line overrides applied and validated.
    pub fn scene(&self) -> Result<Scene, SceneError> {
        let mut scene = Scene::load(&self.scene)?;
        if let Some(n) = self.particles {
            scene.particles = n;
        }
        if let Some(k) = self.neighbors {
            scene.sph.neighbors = k;
        }
        if let Some(kernel) = self.kernel {
            scene.sph.kernel = kernel;
        }
        if let Some(finder) = self.finder {
            scene.sph.finder = finder;
        }
        if let Some(t) = self.t_end {
            scene.t_end = t;
        }
        if let Some(dt) = self.snapshot_every {
            scene.snapshot_every = dt;
        }
        if let Some(steps) = self.max_steps {
            scene.max_steps = steps;
        }
        if let Some(floor) = self.time_step_floor {
            scene.time_step_floor = floor;
        }
        let scene = scene.with_overrides(&self.set)?;
        if let Some(k) = self.neighbors {
            scene.refuse_neighbors_in_density_mode(k)?;
        }
        Ok(scene)
    }
}

/// Above this estimated time per step, a run with the sort finder says so first.
pub const SLOW_STEP_SECONDS: f64 = 60.0;

/// A warning for a run with the sort finder that would take more than
/// [`SLOW_STEP_SECONDS`] per step, or nothing.
pub fn slow_finder_note(scene: &Scene, threads: usize) -> Option<String> {
    if scene.sph.finder != FinderKind::Sort {
        return None;
    }
    let seconds = sort_step_seconds(scene.particles, threads);
    (seconds > SLOW_STEP_SECONDS).then(|| {
        format!(
            "note: the sort finder is the O(N^2 log N) reference: at N = {} on {} a step \
             will take about {} (the grid finder finds the same neighbours in O(N))",
            scene.particles,
            crate::counted(threads, "thread"),
            duration(seconds)
        )
    })
}

/// Seconds as minutes, hours or days.
fn duration(seconds: f64) -> String {
    match seconds {
        s if s < 3600.0 => crate::counted(format!("{:.0}", s / 60.0), "minute"),
        s if s < 86400.0 => format!("{:.1} hours", s / 3600.0),
        s => format!("{:.1} days", s / 86400.0),
    }
}

/// Runs `sph1d run`: the scene (or the restart), then the summary on stdout.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    super::repeated::refuse_repeated_keys(&[("--set", &args.set)])?;
    let interrupt = run::Interrupt::on_termination_signals()
        .context("cannot install the SIGINT and SIGTERM handlers")?;
    let options = run::RunOptions {
        progress: !args.quiet,
        log_every: args.log_every.max(1),
        overwrite: args.overwrite,
        interrupt: Some(interrupt),
        scene_file: super::scene_file(&args.scene).map(PathBuf::from),
    };
    let pool = super::thread_pool(args.threads)?;
    let (summary, out) = match &args.restart {
        Some(snapshot) => {
            super::regular_input(snapshot)?;
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| run::snapshot_folder(snapshot));
            let changes = restart::Changes {
                t_end: args.t_end,
                snapshot_every: args.snapshot_every,
                max_steps: args.max_steps,
                time_step_floor: args.time_step_floor,
                set: args.set.clone(),
            };
            let summary = pool.install(|| run::resume(snapshot, &changes, &out, &options))?;
            (summary, out)
        }
        None => {
            super::scene_input(&args.scene)?;
            let scene = args.scene()?;
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("output").join(&scene.name));
            if let Some(note) = slow_finder_note(&scene, pool.current_num_threads()) {
                crate::note!("{note}");
            }
            (pool.install(|| run::run(&scene, &out, &options))?, out)
        }
    };
    report(&summary, &out);
    Ok(())
}

/// Prints the summary of a finished run.
fn report(summary: &RunSummary, out: &std::path::Path) {
    crate::say!(
        "{}: N = {}, {}, finder {}, {}: t = {} in {}",
        summary.scene,
        summary.particles,
        summary.smoothing,
        summary.finder,
        crate::counted(summary.provenance.threads, "thread"),
        summary.time,
        crate::counted(summary.steps, "step")
    );
    crate::say!(
        "  step loop {:.3} s ({:.3e} particle-updates/s), total {:.3} s",
        summary.wall_seconds,
        summary.particle_updates_per_second,
        summary.total_wall_seconds
    );
    let parts = summary.step_seconds;
    let share = |seconds: f64| {
        if summary.wall_seconds > 0.0 {
            100.0 * seconds / summary.wall_seconds
        } else {
            0.0
        }
    };
    crate::say!(
        "  of which: drift {:.0} %, smoothing lengths {:.0} %, density {:.0} %, forces {:.0} %, closing kick {:.0} %",
        share(parts.drift),
        share(parts.smoothing),
        share(parts.density),
        share(parts.forces),
        share(parts.kick)
    );
    crate::say!(
        "  energy change {:.3e} (relative), momentum change {:.3e} (relative to sum m|v|)",
        summary.energy_relative_change,
        summary.momentum_relative_change
    );
    if let Some(l1) = &summary.l1 {
        crate::say!(
            "  L1 against the exact solution{}: rho {:.4e}, v {:.4e}, p {:.4e}, u {:.4e}",
            summary
                .l1_window
                .map(|w| {
                    format!(
                        " over {} < x < {}",
                        crate::Shortest(w.lower),
                        crate::Shortest(w.upper)
                    )
                })
                .unwrap_or_default(),
            l1.rho,
            l1.v,
            l1.p,
            l1.u
        );
    }
    if let Some(note) = &summary.l1_note {
        crate::say!("  {note}");
    }
    crate::say!(
        "  {} ({:.3} GB/s), conservation.csv and summary.json in {}",
        crate::counted(summary.snapshots, "snapshot"),
        summary.snapshot_gigabytes_per_second,
        out.display()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_sort_finder_run_is_announced() {
        let mut scene = Scene::seed();
        assert_eq!(slow_finder_note(&scene, 2), None);
        scene.sph.finder = FinderKind::Sort;
        assert_eq!(slow_finder_note(&scene, 2), None);
        scene.particles = 1_000_000;
        let note = slow_finder_note(&scene, 2).unwrap();
        assert!(
            note.contains("N = 1000000 on 2 threads") && note.contains("16.6 hours"),
            "{note}"
        );
        assert_eq!(duration(90.0), "2 minutes");
        assert_eq!(duration(7200.0), "2.0 hours");
    }
}
