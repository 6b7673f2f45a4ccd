//! The run loop: steps to the end time, snapshots on schedule, the conservation log and
//! the run summary.
//!
//! Snapshots are taken at $t = 0$, at every multiple of `snapshot_every` and at
//! `t_end`; a step that would pass one of these times is shortened to land on it.
//! Snapshot $i$ is the one at $i \cdot$ `snapshot_every` (the last one at `t_end`), so a
//! run resumed from a snapshot numbers the later ones from its time, unless that would
//! reuse the number of a snapshot kept in its folder ([`folder::claim`]): then on from
//! that one. The
//! summary reports the step loop's own wall time (start-up and output excluded) and the
//! throughput $N \times \text{steps} / t_{\rm wall}$ in particle-updates per second,
//! with the relative change of total energy and of total momentum; the latter is judged
//! against $\sum_i m_i |v_i|$, since the total momentum of a shock tube is often zero.
//!
//! The conservation log gets a row every `log_every` steps and always one for the last
//! step. Before each step the loop polls an [`Interrupt`] (one relaxed atomic load): on
//! SIGINT or SIGTERM it stops there, at the end of the step that was running, and
//! writes the state as [`interrupted_name`], from which `--restart` continues bitwise
//! as if nothing had happened; a signal during the last step lets the run finish.
//!
//! The machinery around the loop: [`folder`] locks the output folder and clears an
//! earlier run's files from it, [`output`] writes snapshots off the loop's critical
//! path, [`conservation`] logs the totals, [`restart`] continues a run from a snapshot,
//! [`interrupt`] catches the termination signals, and [`memory`] refuses a run that
//! would not fit in memory.

pub mod conservation;
pub mod folder;
pub mod interrupt;
pub mod memory;
pub mod output;
pub mod restart;
mod summary;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::atomic;
use crate::initial::{self, InitialStateError};
use crate::progress;
use crate::run::conservation::{ConservationLog, LogError};
use crate::run::output::SnapshotWriter;
use crate::scene::Scene;
use crate::snapshot::{self, SnapshotError, SnapshotMeta};
use crate::step::stability::{Instability, InstabilityReason};
use crate::step::Simulation;
pub use interrupt::{interrupted_name, Interrupt};
use memory::MemoryError;
use restart::RestartError;
pub use summary::RunSummary;
use summary::{summarise, OutputCost, Record};

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation became unphysical; the state before the failed step was written
    /// to `last_good`.
    #[error("{instability}\nthe last good state (step {step}, t = {time:.6e}) is in {}", last_good.display())]
    Unstable {
        /// What went wrong.
        instability: Instability,
        /// The snapshot of the last good state.
        last_good: PathBuf,
        /// Its step.
        step: u64,
        /// Its time.
        time: f64,
    },
    /// The run took `max_steps` steps before its end time (not an instability: the
    /// state is good); that state was written to `snapshot`, from which a restart with a
    /// larger `--max-steps` continues.
    #[error(
        "reached the step limit max_steps = {max_steps} at t = {time:.6e}, before t_end = \
         {}; the time step is dt = {dt:.6e}, so about {} more steps reach t_end\n\
         the state is in {}\n\
         continue with: sph1d run --restart {} --max-steps N (N > {max_steps})",
        crate::Shortest(*t_end),
        steps_left(*time, *t_end, *dt),
        snapshot.display(),
        shell_word(snapshot.as_os_str())
    )]
    StepLimit {
        /// The scene's `max_steps`, the steps taken.
        max_steps: u64,
        /// The time reached.
        time: f64,
        /// The scene's end time.
        t_end: f64,
        /// The Courant step the next step would take.
        dt: f64,
        /// The snapshot of the state at the limit.
        snapshot: PathBuf,
    },
    /// A termination signal stopped the run after a step; that state was written to
    /// `snapshot`.
    #[error(
        "interrupted by {} at step {step}, t = {time:.6e}; the state is in {}\n\
         continue with: sph1d run --restart {}{}",
        interrupt::signal_name(*signal),
        snapshot.display(),
        shell_word(snapshot.as_os_str()),
        match log_every {
            1 => String::new(),
            n => format!(" --log-every {n}"),
        }
    )]
    Interrupted {
        /// The signal's number (2 SIGINT, 15 SIGTERM).
        signal: i32,
        /// The snapshot of the state at the stop.
        snapshot: PathBuf,
        /// Its step.
        step: u64,
        /// Its time.
        time: f64,
        /// The run's `--log-every`, which the command that continues it repeats.
        log_every: u64,
    },
    /// The initial state fails the checks: bad input, found before anything is written.
    #[error("the initial state is not valid: {0}")]
    InitialState(Instability),
    /// The particles of an `initial` file cannot be read or do not fit the scene.
    #[error(transparent)]
    InitialFile(Box<InitialStateError>),
    /// Not enough memory for the particle count.
    #[error(transparent)]
    Memory(#[from] MemoryError),
    /// A snapshot could not be written.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
    /// The conservation log could not be written.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The snapshot to restart from cannot be used.
    #[error(transparent)]
    Restart(#[from] RestartError),
    /// The output folder is in use, holds another scene's output, or cannot be cleared.
    #[error(transparent)]
    Folder(#[from] folder::FolderError),
    /// `summary.json` could not be written (the error names it).
    #[error(transparent)]
    Summary(crate::atomic::AtomicWriteError),
    /// The output folder could not be used.
    #[error("output folder {path}: {problem}")]
    Output {
        /// The folder.
        path: PathBuf,
        /// What went wrong.
        #[source]
        problem: OutputProblem,
    },
}

/// What went wrong with the output folder.
#[derive(Debug, thiserror::Error)]
pub enum OutputProblem {
    /// The path exists and is not a folder.
    #[error("exists and is not a folder")]
    NotAFolder,
    /// The folder could not be created.
    #[error("cannot create: {0}")]
    Create(std::io::Error),
}

/// The file name of snapshot number `index`.
pub fn snapshot_name(index: usize) -> String {
    format!("snapshot_{index:04}.npy")
}

/// The number of the file stem `snapshot_NNNN` (at least four digits, as
/// [`snapshot_name`] writes them), or `None`: the one reading of a snapshot's name.
pub fn snapshot_number(stem: &str) -> Option<usize> {
    let digits = stem.strip_prefix("snapshot_")?;
    (digits.len() >= 4 && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// The number of the first snapshot after `time`: the smallest $i \ge 1$ with
/// $i \cdot$ `snapshot_every` $>$ `time`. Snapshot times are stored exactly as computed,
/// $i \cdot$ `snapshot_every`, so a restart from snapshot $i$ goes on with $i + 1$.
pub fn next_snapshot_index(time: f64, snapshot_every: f64) -> usize {
    let mut index = ((time / snapshot_every).floor() as usize).max(1);
    while index > 1 && (index - 1) as f64 * snapshot_every > time {
        index -= 1;
    }
    while index as f64 * snapshot_every <= time {
        index += 1;
    }
    index
}

/// The file name of the last good state before a failed step.
pub fn last_good_name(step: u64) -> String {
    format!("last_good_step_{step:06}.npy")
}

impl From<InitialStateError> for RunError {
    fn from(error: InitialStateError) -> Self {
        RunError::InitialFile(Box::new(error))
    }
}

/// Settings of a run that are not part of the scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Draw a progress bar on stderr when it is a terminal.
    pub progress: bool,
    /// Write a row of `conservation.csv` every this many steps (at least 1), and one
    /// for the last step.
    pub log_every: u64,
    /// Replace sph1d's files in an output folder holding another scene's output
    /// ([`folder::claim`]).
    pub overwrite: bool,
    /// Stop cleanly after the step in which this flag is set (see [`interrupt`]).
    pub interrupt: Option<Interrupt>,
    /// The scene file the run was read from, if any: never removed or replaced
    /// ([`folder::Input`]).
    pub scene_file: Option<PathBuf>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            progress: false,
            log_every: 1,
            overwrite: false,
            interrupt: None,
            scene_file: None,
        }
    }
}

/// Runs `scene` to its end time, writing snapshots, `conservation.csv` and
/// `summary.json` into `out`.
///
/// Refused before anything is written: an output path that is a file, a particle count
/// that will not fit in memory, an initial state that fails the instability checks, an
/// output folder in use by another run or holding another scene's output
/// ([`folder::claim`], which also removes the earlier run's files).
/// When a step fails, the state before it is written as [`last_good_name`].
pub fn run(scene: &Scene, out: &Path, options: &RunOptions) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    check_output(out)?;
    // A placed scene is checked before its particles are made, a file's once read.
    let from_file = scene.initial.is_some();
    if !from_file {
        memory::check(scene.particles, memory::available_bytes())?;
    }
    let (scene, particles) = initial::load(scene)?;
    if from_file {
        memory::check(scene.particles, memory::available_bytes())?;
    }
    let simulation =
        Simulation::from_state(&scene, particles, 0.0, 0).map_err(RunError::InitialState)?;
    let keep = folder::Keep::Nothing;
    let initial = scene.initial.as_deref().map(Path::new);
    let inputs: Vec<folder::Input> = [
        (options.scene_file.as_deref(), "scene file"),
        (initial, "initial file"),
    ]
    .into_iter()
    .filter_map(|(path, role)| Some(folder::Input { path: path?, role }))
    .collect();
    let _folder = folder::claim(out, &scene.name, keep, options.overwrite, &inputs)?;
    drive(simulation, None, 0, out, options, started)
}

/// Continues the run that wrote `snapshot` to its end time, with the scene's limits and
/// cadence changed by `changes`, writing the snapshots after it into `out` (see
/// [`crate::run::restart`]). In `out`, later snapshots, `summary.json` and
/// `last_good_*` files are removed first ([`folder::claim`]) and the conservation log
/// is kept up to the snapshot's step, so a run killed and resumed in its own folder
/// leaves the same snapshots and log as an uninterrupted one.
pub fn resume(
    snapshot: &Path,
    changes: &restart::Changes,
    out: &Path,
    options: &RunOptions,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let simulation = restart::load(snapshot, changes)?;
    let scene = &simulation.scene;
    let first_new = next_snapshot_index(simulation.time, scene.snapshot_every);
    let keep = folder::Keep::Restart {
        first_new,
        time: simulation.time,
        source: snapshot,
        scene,
    };
    let folder = folder::claim(out, &scene.name, keep, options.overwrite, &[])?;
    let shift = folder.first_number - first_new;
    drive(simulation, Some(snapshot), shift, out, options, started)
}

/// The folder a restart writes into by default: the snapshot's own.
pub fn snapshot_folder(snapshot: &Path) -> PathBuf {
    match snapshot.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Runs `simulation` to its end time; snapshot `i` of the schedule is written as
/// number `i + shift`.
fn drive(
    mut simulation: Simulation,
    restarted_from: Option<&Path>,
    shift: usize,
    out: &Path,
    options: &RunOptions,
    started: Instant,
) -> Result<RunSummary, RunError> {
    let scene = simulation.scene.clone();
    let scene_text = scene.to_toml();
    let meta = |simulation: &Simulation| SnapshotMeta {
        time: simulation.time,
        step: simulation.step,
        gamma: scene.gamma,
        length: scene.length,
        scene: scene_text.clone(),
    };
    let mut record = Record {
        restarted_from,
        start_time: simulation.time,
        start_step: simulation.step,
        initial: simulation.particles.totals(),
        step_seconds: 0.0,
        cost: OutputCost::default(),
        snapshots: 0,
        started,
    };
    let cost = &mut record.cost;
    let clock = Instant::now();
    let mut log = ConservationLog::start(
        out,
        options.log_every,
        restarted_from.is_some(),
        simulation.step,
        simulation.time,
        &simulation.particles,
    )?;
    cost.log_seconds += clock.elapsed().as_secs_f64();
    let mut writer = SnapshotWriter::default();
    let mut write_snapshot = |simulation: &mut Simulation, index: usize| {
        simulation.prepare_output();
        let path = out.join(snapshot_name(index + shift));
        writer.submit(path, meta(simulation), &simulation.particles)
    };
    if restarted_from.is_none() {
        write_snapshot(&mut simulation, 0)?;
        record.snapshots += 1;
    }
    let bar = progress::bar(options.progress, 1000, progress::Counting::Percent);
    let mut index = next_snapshot_index(simulation.time, scene.snapshot_every);
    let mut failure = None;
    let mut interrupted = None;
    let interrupt = options.interrupt.as_ref();
    while simulation.time < scene.t_end {
        // Here, before the next step, so that a signal during the last step lets the
        // run finish.
        if let Some(signal) = interrupt.and_then(Interrupt::signal) {
            interrupted = Some(signal);
            break;
        }
        let mut target = index as f64 * scene.snapshot_every;
        if target > scene.t_end || scene.t_end - target < 1e-9 * scene.t_end {
            target = scene.t_end;
        }
        let mut dt = match simulation.next_time_step() {
            Ok(dt) => dt,
            Err(instability) => {
                failure = Some(instability);
                break;
            }
        };
        let lands = simulation.time + dt >= target;
        if lands {
            dt = target - simulation.time;
        }
        let clock = Instant::now();
        if let Err(instability) = simulation.step(dt) {
            simulation.restore_last_good();
            failure = Some(instability);
            break;
        }
        record.step_seconds += clock.elapsed().as_secs_f64();
        if lands {
            simulation.time = target;
        }
        let clock = Instant::now();
        if log.wants(simulation.step) || simulation.time >= scene.t_end {
            let totals = simulation.particles.totals();
            log.record(simulation.step, simulation.time, dt, &totals)?;
        }
        if lands {
            // Rows first: a snapshot on disk always has its log rows on disk.
            log.flush()?;
        }
        cost.log_seconds += clock.elapsed().as_secs_f64();
        if lands {
            write_snapshot(&mut simulation, index)?;
            record.snapshots += 1;
            index += 1;
        }
        if let Some(bar) = &bar {
            bar.set_position((1000.0 * simulation.time / scene.t_end) as u64);
            bar.set_message(format!(
                "t = {:.4e}, step {}",
                simulation.time, simulation.step
            ));
        }
    }
    log.flush()?;
    writer.finish()?;
    if let Some(instability) = failure {
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        return Err(stop(
            &mut simulation,
            instability,
            out,
            restarted_from,
            &meta,
        ));
    }
    if let Some(signal) = interrupted {
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        simulation.prepare_output();
        let snapshot = out.join(interrupted_name(simulation.step));
        // Stopped before its first step, a restart from this very file keeps it as it is.
        if !restarted_from.is_some_and(|source| folder::same_file(source, &snapshot)) {
            snapshot::write(&snapshot, &meta(&simulation), &simulation.particles)?;
        }
        return Err(RunError::Interrupted {
            signal,
            snapshot,
            step: simulation.step,
            time: simulation.time,
            log_every: options.log_every.max(1),
        });
    }
    (cost.snapshot_seconds, cost.snapshot_bytes) = (writer.write_seconds, writer.bytes);
    cost.snapshot_wait_seconds = writer.wait_seconds;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let summary = summarise(&simulation, record);
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    atomic::write_atomically(&out.join("summary.json"), (json + "\n").as_bytes())
        .map_err(RunError::Summary)?;
    Ok(summary)
}

/// `word` quoted for the shell when it holds anything but safe characters: in single
/// quotes, or, when it is not UTF-8, as `$'...'` with its other bytes as `\xNN` (bash,
/// zsh, ksh), so that the command runs on the very path.
pub fn shell_word(word: &std::ffi::OsStr) -> String {
    use std::os::unix::ffi::OsStrExt;
    let bytes = word.as_bytes();
    let safe = |b: u8| b.is_ascii_alphanumeric() || b"-_./:=+@%,".contains(&b);
    match std::str::from_utf8(bytes) {
        Ok(text) if !text.is_empty() && bytes.iter().all(|&b| safe(b)) => text.to_string(),
        Ok(text) => format!("'{}'", text.replace('\'', "'\\''")),
        Err(_) => {
            let mut quoted = String::from("$'");
            for &b in bytes {
                match b {
                    b'\'' | b'\\' => quoted.extend(['\\', b as char]),
                    0x20..=0x7e => quoted.push(b as char),
                    _ => quoted.push_str(&format!("\\x{b:02x}")),
                }
            }
            quoted.push('\'');
            quoted
        }
    }
}

/// Steps of length `dt` from `time` to `t_end`, rounded up (for the step limit's
/// message).
fn steps_left(time: f64, t_end: f64, dt: f64) -> String {
    let steps = ((t_end - time) / dt).ceil();
    match steps.is_finite() && steps >= 0.0 {
        true => format!("{steps:.0}"),
        false => "an unknown number of".to_string(),
    }
}

/// Writes the current (last good) state of `simulation` as [`last_good_name`] and
/// returns the error to report: [`RunError::StepLimit`] at the step limit, else
/// [`RunError::Unstable`]. A restart from that very file (failing at its first step)
/// keeps it as it is.
fn stop(
    simulation: &mut Simulation,
    instability: Instability,
    out: &Path,
    restarted_from: Option<&Path>,
    meta: &dyn Fn(&Simulation) -> SnapshotMeta,
) -> RunError {
    simulation.prepare_output();
    let last_good = out.join(last_good_name(simulation.step));
    let written = match restarted_from.is_some_and(|source| folder::same_file(source, &last_good)) {
        true => Ok(0),
        false => snapshot::write(&last_good, &meta(simulation), &simulation.particles),
    };
    match written {
        Ok(_bytes) => match instability.reason {
            InstabilityReason::StepLimit {
                max_steps,
                t_end,
                dt,
                ..
            } => RunError::StepLimit {
                max_steps,
                time: simulation.time,
                t_end,
                dt,
                snapshot: last_good,
            },
            _ => RunError::Unstable {
                instability,
                last_good,
                step: simulation.step,
                time: simulation.time,
            },
        },
        Err(error) => error.into(),
    }
}

/// Refuses an output path that exists and is not a folder.
pub fn check_output(out: &Path) -> Result<(), RunError> {
    if out.exists() && !out.is_dir() {
        return Err(RunError::Output {
            path: out.to_path_buf(),
            problem: OutputProblem::NotAFolder,
        });
    }
    Ok(())
}

/// Creates the output folder; refuses a path that is a file.
pub fn prepare_output(out: &Path) -> Result<(), RunError> {
    check_output(out)?;
    std::fs::create_dir_all(out).map_err(|e| RunError::Output {
        path: out.to_path_buf(),
        problem: OutputProblem::Create(e),
    })
}

#[cfg(test)]
mod tests;
