//! Parameter sweeps: the speed/accuracy trade of a scene, `sph1d sweep`.
//!
//! A sweep runs every combination of the lists it is given — particle counts $N$,
//! neighbour counts $k$, kernels, finders, and any scene key with `--vary KEY=V1,V2,...`
//! (or, in density mode, $\eta$ through `--vary sph.eta=...`)
//! — `--jobs` runs at a time, each on its share of the worker threads (one run on all
//! of them, or, by default for small runs, one thread per run), so that each run's
//! step-loop wall time $t_{\rm wall}$ is its own. Every run writes only its first and last
//! snapshot (`snapshot_every = t_end`) into `DIR/runs/`; its cost is the step loop's
//! wall time and its accuracy the L1 norms of [`crate::exact::diagnostics`] at the end time,
//! over the scene's `l1_window` or the sweep's `--window`.
//!
//! A run is on the Pareto front when no other run is both at least as fast and at least
//! as accurate in $L_1(\rho)$, and strictly better in one of them
//! ([`crate::study::pareto`]); [`crate::plot::plot_sweep`] draws the front it is given. The command refuses, with exit 2 and before any run, a plan with a
//! combination the scene rejects or one without L1 norms at its end time (no exact
//! solution, or past its validity) ([`SweepPlan::check`]). `DIR/sweep.csv` holds one
//! row per run (a run that failed — an instability, or a combination the scene
//! rejects — is a row with its error), and `DIR/sweep.png` draws
//! $L_1(\rho)$ against wall time, log-log, one series per combination of kernel, finder
//! and varied keys, the front marked. Both are written atomically ([`crate::atomic`]).
//!
//! When the sweep varies the particle count, the convergence orders $p$ of
//! $L_1 \propto N^{-p}$ of each series are printed and written to `convergence.csv` and
//! `convergence.png` ([`crate::study::convergence`]). With `--shard I/N` a sweep runs only every N-th
//! combination and writes `shard.json`; `sph1d sweep merge DIR... --out DIR` combines
//! the shards into the outputs of the whole sweep ([`crate::study::shard`]).
//!
//! When the sweep varies `interface_phase`, the mean, minimum and maximum of each L1
//! over the phases of every series that differs only in it are printed and written to
//! `phase_spread.csv` and `phase_spread.png` ([`crate::study::phase_spread`]).
//!
//! A finished run is not run again by the same build: a sweep given again continues
//! where it stopped. SIGINT or SIGTERM stop the running runs at their next step, each
//! with its state written, and the sweep exits $128 + n$ with the command that
//! continues them from those states ([`crate::study::execute`]). `--rerun` runs every combination again, and a run made by another
//! build (version, commit or lane form) is always run again
//! ([`crate::study::execute::finished_before`]).
//!
//! The plan, the executor, the front, the convergence orders, the phase spread, the
//! shards and the tables are [`crate::study`]'s; this module holds the command's
//! options, the `--vary` parsing, the folder, the progress lines and the outputs.

mod folder;
mod outputs;

use std::path::PathBuf;

use anyhow::{bail, Context};
use clap::{Args, Subcommand};

use crate::atomic;
use crate::cli::values::{self, whole};
use crate::cli::{BadInput, WriteFailure};
use crate::provenance::Provenance;
use crate::run;
use crate::scene::{FinderKind, KernelKind, Scene, SmoothingScale};
use crate::study::execute::{default_jobs, execute, job_pools, Execution};
use crate::study::plan::{SweepOutcome, SweepPlan, SweepRow};
use crate::study::shard::{self, Shard};
use folder::{prepare_folder, prepare_merge_folder, SweepMark};
pub use folder::{SweepFolderError, MARK_FILE};
use outputs::{write_outputs, Described};

/// `sph1d sweep`: a sweep, or `sph1d sweep merge`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepCommand {
    /// `merge`, or none for a sweep.
    #[command(subcommand)]
    pub command: Option<SweepSubcommand>,
    /// The sweep's options.
    #[command(flatten)]
    pub sweep: SweepArgs,
}

/// Subcommands of `sph1d sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepSubcommand {
    /// Combine the shards of one sweep (run with --shard) into sweep.csv, sweep.png,
    /// the Pareto front and the convergence orders.
    Merge(MergeArgs),
}

/// Options of `sph1d sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' output folders (each holding shard.json).
    #[arg(required = true, value_name = "DIR")]
    pub shards: Vec<PathBuf>,
    /// Output folder: sweep.csv, sweep.png, convergence.csv and .png.
    #[arg(short, long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the files and runs of another sweep in the output folder.
    #[arg(long)]
    pub overwrite: bool,
}

/// Options of `sph1d sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(value_name = "SCENE", required = true, value_parser = values::SceneName)]
    pub scene: Option<String>,
    /// Particle counts, comma-separated [default: the scene's].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<usize>(1, u64::MAX))]
    pub particles: Vec<usize>,
    /// Neighbour counts, comma-separated [default: the scene's]; refused in density
    /// mode, where `--vary sph.eta=...` sweeps the smoothing scale.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<usize>(2, u64::MAX))]
    pub neighbors: Vec<usize>,
    /// Kernels, comma-separated [default: the scene's].
    #[arg(long, value_delimiter = ',', value_parser = values::choice::<KernelKind>())]
    pub kernel: Vec<KernelKind>,
    /// Neighbour finders, comma-separated [default: the scene's].
    #[arg(long, value_delimiter = ',', value_parser = values::choice::<FinderKind>())]
    pub finder: Vec<FinderKind>,
    /// A scene key to sweep over (`sph1d keys` lists them), `KEY=V1,V2,...`
    /// (repeatable), e.g.
    /// `--vary sph.viscosity=constant,morris-monaghan,cullen-dehnen`.
    #[arg(long = "vary", value_name = "KEY=V1,V2")]
    pub vary: Vec<String>,
    /// Override a scene key in every run, `KEY=VALUE` (repeatable; `sph1d keys` lists
    /// them).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// End time [default: the scene's].
    #[arg(long, allow_negative_numbers = true, value_parser = values::positive)]
    pub t_end: Option<f64>,
    /// L1 norms over the particles with A < x < B only [default: the scene's
    /// `l1_window`, or all particles].
    #[arg(long, num_args = 2, value_names = ["A", "B"], allow_negative_numbers = true)]
    pub window: Option<Vec<f64>>,
    /// Worker threads of the sweep [default: all cores], shared by the runs at a time.
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u16>(1, u16::MAX as u64))]
    pub threads: Option<u16>,
    /// Runs at a time, each with threads / jobs worker threads [default: one per thread
    /// when every run has at most 20 000 particles, else 1]. Results are the same for
    /// any value, bit for bit.
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u16>(1, u16::MAX as u64))]
    pub jobs: Option<u16>,
    /// Run only the combinations whose index i has i mod N = I, and write shard.json
    /// for `sph1d sweep merge` (instead of sweep.csv and sweep.png).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Output folder: sweep.csv, sweep.png, sweep.json and runs/ (shard.json with
    /// --shard) [default: output/SCENE-NAME-sweep].
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress: no line per finished run on stderr (a run that failed is still
    /// reported; the results stay).
    #[arg(short, long)]
    pub quiet: bool,
    /// Replace the sweep files and runs in an output folder that holds another scene's
    /// sweep, or runs the sweep did not make.
    #[arg(long)]
    pub overwrite: bool,
    /// Run every combination again, also those whose run folder holds a finished run
    /// of this build (a run of another build is always run again).
    #[arg(long)]
    pub rerun: bool,
}

/// The scene keys with an axis of their own, and its option: `--vary` refuses them
/// (two columns of one name, and the rows' own value would be the axis's).
const OWN_AXES: [(&str, &str); 4] = [
    ("particles", "--particles"),
    ("sph.neighbors", "--neighbors"),
    ("sph.kernel", "--kernel"),
    ("sph.finder", "--finder"),
];

/// `--vary KEY=V1,V2,...` as a key and its values.
fn parse_vary(item: &str) -> anyhow::Result<(String, Vec<String>)> {
    let Some((key, values)) = item.split_once('=') else {
        bail!("--vary {item:?}: must be KEY=V1,V2,..., e.g. sph.alpha=0.5,1");
    };
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
    if key.trim().is_empty() || values.iter().any(String::is_empty) {
        bail!("--vary {item:?}: needs a key and non-empty values");
    }
    if let Some((_, option)) = OWN_AXES.iter().find(|(k, _)| *k == key.trim()) {
        return Err(BadInput(format!(
            "--vary {item:?}: `{}` is a sweep axis of its own: use {option} {}",
            key.trim(),
            values.join(",")
        ))
        .into());
    }
    Ok((key.trim().to_string(), values))
}

/// `sph1d sweep` or `sph1d sweep merge`.
pub fn command(command: &SweepCommand) -> anyhow::Result<()> {
    match &command.command {
        Some(SweepSubcommand::Merge(args)) => merge(args),
        None => sweep(&command.sweep),
    }
}

/// The base scene and plan of a sweep's options.
pub fn sweep_plan(args: &SweepArgs) -> anyhow::Result<(Scene, SweepPlan)> {
    let Some(scene) = &args.scene else {
        bail!("sph1d sweep needs a scene");
    };
    super::repeated::refuse_repeated_keys(&[("--set", &args.set), ("--vary", &args.vary)])?;
    let mut base = crate::cli::load_scene(scene)?.with_overrides(&args.set)?;
    if let Some(t) = args.t_end {
        base.t_end = t;
    }
    if let Some(window) = &args.window {
        base.l1_window = Some([window[0], window[1]]);
    }
    base.validate()?;
    let or_scene = |given: &[usize], scene: usize| match given.is_empty() {
        true => vec![scene],
        false => given.to_vec(),
    };
    if let Some(k) = args.neighbors.first() {
        base.refuse_neighbors_in_density_mode(k)
            .context("--neighbors")?;
    }
    let smoothing = match base.sph.smoothing_scale() {
        SmoothingScale::Neighbors(k) => or_scene(&args.neighbors, k)
            .into_iter()
            .map(SmoothingScale::Neighbors)
            .collect(),
        eta => vec![eta],
    };
    let plan = SweepPlan {
        particles: or_scene(&args.particles, base.particles),
        smoothing,
        kernels: match args.kernel.is_empty() {
            true => vec![base.sph.kernel],
            false => args.kernel.clone(),
        },
        finders: match args.finder.is_empty() {
            true => vec![base.sph.finder],
            false => args.finder.clone(),
        },
        varied: args
            .vary
            .iter()
            .map(|item| parse_vary(item))
            .collect::<anyhow::Result<_>>()?,
    };
    plan.check(&base)?;
    Ok((base, plan))
}

/// The folder of a sweep of scene `name` without `--out`: `output/NAME-sweep`, beside
/// a run's `output/NAME`.
pub fn default_out(name: &str) -> PathBuf {
    PathBuf::from("output").join(format!("{name}-sweep"))
}

/// The scene names of the runs `rows` of a sweep of a scene named `name`: `name`, and
/// the values of a `--vary name=...`.
fn run_scenes(name: &str, rows: &[SweepRow]) -> Vec<String> {
    let mut names = vec![name.to_string()];
    for row in rows {
        let varied = row.varied.iter().filter(|(key, _)| key == "name");
        names.extend(varied.map(|(_, value)| value.clone()));
    }
    names.sort();
    names.dedup();
    names
}

/// "1 thread", "2 threads"; with several jobs, "2 runs at a time, 1 thread each".
fn threads_text(threads: usize, jobs: usize) -> String {
    match jobs {
        1 => crate::counted(threads, "thread"),
        jobs => format!(
            "{jobs} runs at a time, {} each",
            crate::counted(threads / jobs, "thread")
        ),
    }
}

/// Runs at a time: `--jobs`, at most the thread count; by default one per thread when
/// every run has at most [`crate::study::execute::SMALL_RUN`] particles, else 1 ([`default_jobs`]).
fn jobs_of(jobs: Option<u16>, threads: usize, plan: &SweepPlan) -> anyhow::Result<usize> {
    match jobs {
        Some(jobs) if jobs as usize > threads => Err(BadInput(format!(
            "--jobs {jobs}: more runs at a time than the sweep's {} (each run needs one; \
             give --threads)",
            threads_text(threads, 1)
        ))
        .into()),
        Some(jobs) => Ok(jobs as usize),
        None => Ok(default_jobs(threads, plan)),
    }
}

/// `sph1d sweep`: runs the sweep (or its shard), prints a line per run, and writes
/// `sweep.csv`, `sweep.png` and the convergence files (or `shard.json`).
pub fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let (base, plan) = sweep_plan(args)?;
    let out = &args.out.clone().unwrap_or_else(|| default_out(&base.name));
    let pool = super::thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    let jobs = jobs_of(args.jobs, threads, &plan)?;
    let pools =
        job_pools(pool, jobs, threads).context("cannot start the worker threads of a sweep job")?;
    let _lock = run::folder::lock_folder(out)?;
    let shard = args.shard;
    let mark = SweepMark::new(
        &base.name,
        &shard::digest(&shard::plan_text(&base, &plan)),
        &run_scenes(&base.name, &plan.combinations()),
    );
    prepare_folder(out, &mark, plan.combinations().len(), args.overwrite)?;
    let interrupt = run::Interrupt::on_termination_signals()
        .context("cannot install the SIGINT and SIGTERM handlers")?;
    let execution = Execution {
        shard,
        interrupt: Some(interrupt.clone()),
        pools: &pools,
        rerun: args.rerun,
    };
    let mut progress = |done: usize, total: usize, index: usize, row: &SweepRow| {
        if !args.quiet || row.outcome.record().is_none() {
            let which = shard.map(|_| format!(" #{index}")).unwrap_or_default();
            crate::note!("[{done}/{total}]{which} {}", progress_line(row));
        }
    };
    let indexed = execute(&base, &plan, out, &execution, &mut progress);
    let done = indexed
        .iter()
        .filter(|(_, row)| !row.outcome.is_unfinished())
        .count();
    let stopped = indexed
        .iter()
        .filter(|(_, row)| matches!(row.outcome, SweepOutcome::Interrupted { .. }))
        .count();
    // A signal stops the sweep, its running runs at their next step; one that came
    // when the last runs were in their last steps still says that the sweep was
    // stopped, with everything written.
    if let Some(signal) = interrupt.signal() {
        if done == indexed.len() {
            write_whole(out, shard, &base, &plan, &indexed, threads, jobs)?;
            return Err(super::Stopped {
                signal,
                message: format!(
                    "sweep interrupted by {} after its last run had finished: every run \
                     is done and written",
                    run::interrupt::signal_name(signal)
                ),
            }
            .into());
        }
        let rows: Vec<SweepRow> = indexed.into_iter().map(|(_, row)| row).collect();
        let what = match shard {
            // A shard's file is written only whole: `sweep merge` takes it as complete.
            Some(_) => "no shard.json written".to_string(),
            None => {
                let described = Described {
                    scene: base.name.clone(),
                    t_end: base.t_end,
                    window: base.l1_window,
                    threads: format!("{}, partial", threads_text(threads, jobs)),
                };
                write_outputs(out, &described, &rows)?;
                "sweep.csv is partial: the runs not done have the error `not run` or \
                 `interrupted`"
                    .to_string()
            }
        };
        let running = match stopped {
            0 => String::new(),
            n => format!(
                " ({} stopped at a step, {} state written)",
                crate::counted(n, "run"),
                if n == 1 { "its" } else { "each its" }
            ),
        };
        return Err(super::Stopped {
            signal,
            message: format!(
                "sweep interrupted by {} after {done} of {}{running}; {what}\n\
                 continue with (the finished runs are not run again, the stopped ones go \
                 on from their state): {}",
                run::interrupt::signal_name(signal),
                crate::counted(rows.len(), "run"),
                super::shell_command()
            ),
        }
        .into());
    }
    write_whole(out, shard, &base, &plan, &indexed, threads, jobs)
}

/// Writes the outputs of a sweep whose every row is done: `shard.json` for a shard,
/// else `sweep.csv`, the figures and the front.
fn write_whole(
    out: &std::path::Path,
    shard: Option<Shard>,
    base: &Scene,
    plan: &SweepPlan,
    indexed: &[(usize, SweepRow)],
    threads: usize,
    jobs: usize,
) -> anyhow::Result<()> {
    if let Some(shard) = shard {
        let text = shard::plan_text(base, plan);
        let file = shard::ShardFile {
            format: shard::FORMAT.to_string(),
            digest: shard::digest(&text),
            plan: text,
            shard: shard.to_string(),
            combinations: plan.combinations().len(),
            scene: base.name.clone(),
            t_end: base.t_end,
            window: base.l1_window,
            provenance: Provenance::of_this_build(threads / jobs),
            rows: indexed
                .iter()
                .map(|(index, row)| shard::ShardRow::of(*index, row))
                .collect(),
        };
        let path = out.join(shard::FILE_NAME);
        let json = serde_json::to_string_pretty(&file).context("cannot encode the shard")?;
        atomic::write_atomically(&path, (json + "\n").as_bytes())
            .map_err(|e| WriteFailure::new(&path, e))?;
        crate::note!(
            "wrote {} (shard {shard}: {} of {}, plan digest {}); combine the shards \
             with sph1d sweep merge DIR... --out DIR",
            path.display(),
            file.rows.len(),
            crate::counted(file.combinations, "combination"),
            file.digest
        );
        return Ok(());
    }
    let rows: Vec<SweepRow> = indexed.iter().map(|(_, row)| row.clone()).collect();
    let described = Described {
        scene: base.name.clone(),
        t_end: base.t_end,
        window: base.l1_window,
        threads: threads_text(threads, jobs),
    };
    write_outputs(out, &described, &rows)
}

/// The progress line of a finished row: its settings, then its cost and accuracy, or
/// why it failed.
fn progress_line(row: &SweepRow) -> String {
    let what = match (&row.outcome, row.outcome.record()) {
        (outcome, Some(s)) => format!(
            "{:.3} s, {}, {:.3e} updates/s, L1(rho) {}{}",
            s.wall_seconds,
            crate::counted(s.steps, "step"),
            s.particle_updates_per_second,
            s.l1.map_or("-".to_string(), |l1| format!("{:.4e}", l1.rho)),
            match outcome {
                SweepOutcome::Recorded(_) => " (finished before by this build: not run again)",
                _ => "",
            }
        ),
        (outcome @ SweepOutcome::Interrupted { .. }, None) => outcome.to_string(),
        (outcome, None) => format!("failed: {outcome}"),
    };
    format!(
        "N = {}, {}, {}: {what}",
        row.particles,
        row.smoothing,
        row.series()
    )
}

/// `sph1d sweep merge`: the shards' rows, then the files of an unsharded sweep.
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    let merged = shard::merge_shards(&args.shards)?;
    let _lock = run::folder::lock_folder(&args.out)?;
    let names = run_scenes(&merged.scene, &merged.rows);
    let mark = SweepMark::new(&merged.scene, &merged.digest, &names);
    prepare_merge_folder(&args.out, &mark, args.overwrite)?;
    let threads = match merged.threads {
        (lo, hi) if lo == hi => threads_text(lo, 1),
        (lo, hi) => format!("{lo}-{hi} threads"),
    };
    crate::note!(
        "merged {}: {}",
        crate::counted(args.shards.len(), "shard"),
        crate::counted(merged.rows.len(), "combination")
    );
    let described = Described {
        scene: merged.scene,
        t_end: merged.t_end,
        window: merged.window,
        threads,
    };
    write_outputs(&args.out, &described, &merged.rows)
}

#[cfg(test)]
mod tests;
