//! The command line: `sph1d [run] [SCENE] [options]`.
//!
//! With no subcommand, or no scene, it runs the built-in seed scene `sod`. Options
//! override the scene's values; the result is validated as a whole before anything is
//! written. `run --restart SNAPSHOT` continues a run from one of its snapshots instead:
//! the scene comes from the snapshot, only `--t-end` may change it (other scene options
//! are refused), and `--out` defaults to the snapshot's folder. Exit codes: 0 success, 1 a run that became unstable (or failed to write its
//! output), 2 bad input.
//!
//! The subcommands beside `run`: [`postprocess`] (`exact`, `compare`, `plot`) and
//! [`sweep`] (many runs scored against each other).

pub mod postprocess;
pub mod sweep;

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};

use crate::run::{self, RunError};
use crate::scene::{FinderKind, Scene, SceneError};
use crate::step::integrate::Instability;
use postprocess::{CompareArgs, ExactArgs, PlotArgs};

/// Fast, parallel 1D SPH for shock tubes and Riemann problems.
#[derive(Debug, Parser)]
#[command(name = "sph1d", version, about)]
pub struct Cli {
    /// What to do (default: `run sod`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene to its end time, writing snapshots and summary.json.
    Run(RunArgs),
    /// Write a scene's exact solution at a time as NPY (snapshot layout) or CSV.
    Exact(ExactArgs),
    /// L1 norms of a snapshot against the exact solution, printed and written as JSON.
    Compare(CompareArgs),
    /// Draw a snapshot (or a run folder's last snapshot) as a 2x2 PNG.
    Plot(PlotArgs),
    /// Run every combination of settings; write sweep.csv and sweep.png (L1 vs time).
    Sweep(crate::cli::sweep::SweepArgs),
}

/// Options of `sph1d run`.
#[derive(Debug, Default, Args)]
pub struct RunArgs {
    /// A built-in scene name (`sod`) or a path to a scene TOML file.
    #[arg(default_value = "sod")]
    pub scene: String,
    /// Output folder [default: output/SCENE-NAME].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Total particle count N.
    #[arg(long)]
    pub particles: Option<usize>,
    /// Neighbour count k.
    #[arg(long)]
    pub neighbors: Option<usize>,
    /// Neighbour finder.
    #[arg(long, value_enum)]
    pub finder: Option<FinderKind>,
    /// End time.
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Interval between snapshots.
    #[arg(long)]
    pub snapshot_every: Option<f64>,
    /// Stop as unstable after this many steps [default: the scene's, 10^7].
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Stop as unstable when the time step falls below this fraction of the end time
    /// [default: the scene's, 1e-9].
    #[arg(long)]
    pub time_step_floor: Option<f64>,
    /// Worker threads [default: all cores].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Override any scene key, e.g. `--set sph.kernel=wendland-c4` (repeatable; applied
    /// after the other options).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Do not draw a progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Continue the run that wrote SNAPSHOT: scene and settings come from the snapshot,
    /// only --t-end may change; --out defaults to the snapshot's folder.
    #[arg(
        long,
        value_name = "SNAPSHOT",
        conflicts_with_all = ["scene", "particles", "neighbors", "finder", "snapshot_every", "max_steps", "time_step_floor"]
    )]
    pub restart: Option<PathBuf>,
    /// Replace sph1d's files in an output folder that holds another scene's output.
    #[arg(long)]
    pub overwrite: bool,
    /// Write a row of conservation.csv every N steps.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub log_every: u64,
}

/// Bad input found after parsing: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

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

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    let args = match cli.command {
        Some(Command::Run(args)) => args,
        Some(Command::Exact(args)) => return postprocess::exact(&args),
        Some(Command::Compare(args)) => return postprocess::compare(&args),
        Some(Command::Plot(args)) => return postprocess::plot(&args),
        Some(Command::Sweep(args)) => return crate::cli::sweep::sweep(&args),
        None => RunArgs {
            scene: "sod".to_string(),
            ..RunArgs::default()
        },
    };
    let options = run::RunOptions {
        progress: !args.quiet,
        log_every: args.log_every.max(1),
        overwrite: args.overwrite,
    };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = args.threads {
        pool = pool.num_threads(threads as usize);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let (summary, out) = match &args.restart {
        Some(snapshot) => {
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| run::snapshot_folder(snapshot));
            let summary = pool.install(|| run::resume(snapshot, args.t_end, &out, &options))?;
            (summary, out)
        }
        None => {
            let scene = args.scene()?;
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("output").join(&scene.name));
            (pool.install(|| run::run(&scene, &out, &options))?, out)
        }
    };
    crate::say!(
        "{}: N = {}, {}, finder {}, {} threads: t = {} in {} steps",
        summary.scene,
        summary.particles,
        summary.smoothing,
        summary.finder,
        summary.threads,
        summary.time,
        summary.steps
    );
    crate::say!(
        "  step loop {:.3} s ({:.3e} particle-updates/s), total {:.3} s",
        summary.wall_seconds,
        summary.particle_updates_per_second,
        summary.total_wall_seconds
    );
    crate::say!(
        "  energy change {:.3e} (relative), momentum change {:.3e} (relative to sum m|v|)",
        summary.energy_relative_change,
        summary.momentum_relative_change
    );
    match (&summary.l1, &summary.l1_note) {
        (Some(l1), _) => crate::say!(
            "  L1 against the exact solution{}: rho {:.4e}, v {:.4e}, p {:.4e}, u {:.4e}",
            summary
                .l1_window
                .map(|w| format!(" over {} < x < {}", w.lower, w.upper))
                .unwrap_or_default(),
            l1.rho,
            l1.v,
            l1.p,
            l1.u
        ),
        (None, Some(note)) => crate::say!("  {note}"),
        (None, None) => {}
    }
    crate::say!(
        "  {} snapshots ({:.3} GB/s), conservation.csv and summary.json in {}",
        summary.snapshots,
        summary.snapshot_gigabytes_per_second,
        out.display()
    );
    Ok(())
}

/// The process exit code for an error: 1 for an unstable run or failed output, 2 for
/// bad input.
pub fn exit_code(error: &anyhow::Error) -> u8 {
    if error.downcast_ref::<Instability>().is_some() {
        return 1;
    }
    match error.downcast_ref::<RunError>() {
        Some(RunError::Snapshot(crate::snapshot::SnapshotError::Refused(_))) => 2,
        Some(RunError::Folder(error)) => match error.is_refusal() {
            true => 2,
            false => 1,
        },
        Some(RunError::Unstable { .. }) | Some(RunError::Snapshot(_)) | Some(RunError::Log(_)) => 1,
        Some(RunError::Output { .. })
        | Some(RunError::Restart(_))
        | Some(RunError::InitialState(_))
        | Some(RunError::Memory(_))
        | None => 2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn overrides_apply_and_are_validated() {
        let cli = Cli::try_parse_from([
            "sph1d",
            "run",
            "sod",
            "--particles",
            "1000",
            "--neighbors",
            "8",
        ])
        .unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        let scene = args.scene().unwrap();
        assert_eq!((scene.particles, scene.sph.neighbors), (1000, 8));

        let cli = Cli::try_parse_from(["sph1d", "run", "sod-matched", "--neighbors", "8"]).unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        let err = args.scene().unwrap_err().to_string();
        assert!(
            err.contains("`sph.neighbors` = 8") && err.contains("sph.eta"),
            "{err}"
        );

        let cli = Cli::try_parse_from(["sph1d", "run", "--neighbors", "2000"]).unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        let err = args.scene().unwrap_err().to_string();
        assert!(err.contains("particles"), "{err}");

        let cli = Cli::try_parse_from([
            "sph1d",
            "run",
            "--set",
            "sph.kernel=wendland-c2",
            "--set",
            "sph.cfl=0.2",
        ])
        .unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        let scene = args.scene().unwrap();
        assert_eq!(scene.sph.kernel, crate::scene::KernelKind::WendlandC2);
        assert_eq!(scene.sph.cfl, 0.2);
        let cli = Cli::try_parse_from(["sph1d", "run", "--set", "sph.cfl=2"]).unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        assert!(args.scene().unwrap_err().to_string().contains("sph.cfl"));

        assert!(Cli::try_parse_from(["sph1d", "run", "--threads", "0"]).is_err());
        assert!(Cli::try_parse_from(["sph1d", "run", "--log-every", "0"]).is_err());
        assert!(Cli::try_parse_from(["sph1d", "run", "--finder", "octree"]).is_err());
    }

    #[test]
    fn restart_takes_only_the_end_time_and_output() {
        let cli = Cli::try_parse_from([
            "sph1d",
            "run",
            "--restart",
            "out/snapshot_0003.npy",
            "--t-end",
            "0.2",
            "--threads",
            "1",
        ])
        .unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run")
        };
        assert_eq!(args.t_end, Some(0.2));
        for conflicting in [
            &["sod"][..],
            &["--particles", "100"],
            &["--neighbors", "8"],
            &["--finder", "sort"],
            &["--snapshot-every", "0.1"],
        ] {
            let mut argv = vec!["sph1d", "run", "--restart", "s.npy"];
            argv.extend_from_slice(conflicting);
            let err = Cli::try_parse_from(&argv).unwrap_err().to_string();
            assert!(
                err.contains("cannot be used with"),
                "{conflicting:?}: {err}"
            );
        }
    }
}
