//! The command line: `sph1d [run] [SCENE] [options]` and the other subcommands.
//!
//! Without a subcommand the arguments are those of `run` (clap's
//! `args_conflicts_with_subcommands`: a first argument that names no subcommand is the
//! scene), so `sph1d`, `sph1d toro1` and `sph1d --out X` all run. [`mod@run`] is `sph1d
//! run`, [`postprocess`] holds `exact`, `compare` and `plot`, [`sweep`] drives a sweep
//! of many runs scored against each other (and merges the shards of one spread over
//! machines), [`scenes`] lists the built-in scenes, [`scaling`] drives the measurement
//! of the finders and the step against $N$ (both studies are [`crate::study`]'s),
//! [`generate`] writes shell completions and man pages, [`values`] parses option values with their ranges, [`output`] says
//! where an output file may go, and [`repeated`] refuses a scene key given twice.
//! Exit codes ([`exit_code`]): 0 success, 1 a run that became unstable or reached its
//! step limit, or output that could not be written, 2 bad input.

pub mod generate;
pub mod help;
pub mod keys;
pub mod output;
pub mod postprocess;
pub mod reference;
pub mod repeated;
pub mod run;
pub mod scaling;
pub mod scenes;
pub mod sweep;
pub mod values;

use clap::{FromArgMatches as _, Parser, Subcommand};

use crate::run::RunError;
use crate::step::stability::Instability;
use postprocess::{CompareArgs, ExactArgs, PlotArgs};
pub use run::RunArgs;

/// What `sph1d --version` prints: the version, the commit the binary was built from,
/// the CPU it was built for, and the form of the lanes its pair loops run on here (the
/// widest this processor has, or `SPH1D_LANES`'s: [`crate::provenance::lane_form`]).
pub static VERSION: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    let features: Vec<&str> = [
        ("avx512f", cfg!(target_feature = "avx512f")),
        ("avx2", cfg!(target_feature = "avx2")),
        ("fma", cfg!(target_feature = "fma")),
        ("sse4.2", cfg!(target_feature = "sse4.2")),
        ("neon", cfg!(target_feature = "neon")),
    ]
    .into_iter()
    .filter_map(|(name, on)| on.then_some(name))
    .collect();
    let features = if features.is_empty() {
        "baseline".to_string()
    } else {
        features.join(", ")
    };
    let lanes = format!("{} lanes", crate::provenance::lane_form());
    format!(
        "{} (commit {}; built for {} with {features}; {lanes})",
        crate::provenance::VERSION,
        crate::provenance::COMMIT,
        std::env::consts::ARCH,
    )
});

/// Fast, parallel 1D SPH for shock tubes and Riemann problems.
#[derive(Debug, Parser)]
#[command(
    name = "sph1d",
    version = VERSION.as_str(),
    about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    /// What to do [default: run].
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The options of `run`, when no subcommand is given.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene to its end time, writing snapshots and summary.json.
    Run(RunArgs),
    /// Write a scene's exact solution at a time as NPY (snapshot layout) or CSV.
    Exact(ExactArgs),
    /// L1 norms against the exact solution or a reference run, printed and written as JSON.
    Compare(CompareArgs),
    /// Draw a snapshot (or a run folder's last snapshot) as a 2x2 PNG.
    Plot(PlotArgs),
    /// Solve the scene's Euler problem on a fine grid (finite volumes): a reference.
    Reference(reference::ReferenceArgs),
    /// Run every combination of settings; write sweep.csv and sweep.png (L1 vs time).
    Sweep(crate::cli::sweep::SweepCommand),
    /// Time the neighbour finders and the step against N; write scaling.csv and .png.
    Scaling(scaling::ScalingArgs),
    /// List the scene keys (for scene files and --set) with type, default and range.
    Keys(keys::KeysArgs),
    /// List the built-in scenes, or print one's TOML with --show NAME.
    Scenes(scenes::ScenesArgs),
    /// Print a shell completion script.
    Completions(generate::CompletionsArgs),
    /// Print the man page (or write every page with --out).
    Man(generate::ManArgs),
}

/// The clap command of [`Cli`] with the examples of [`help`]: what `--help`, the man
/// pages and the completion scripts are made from.
pub fn command() -> clap::Command {
    help::command()
}

/// Parses the process's arguments with [`command`]. Bad arguments print and exit as
/// clap does (exit 2); `--help` and `--version` print on stdout and exit 0, or 1 with a
/// message when stdout cannot take them (a full disk), which clap would not report.
pub fn parse() -> Cli {
    let mut matches = command()
        .try_get_matches()
        .unwrap_or_else(|error| exit_on(error));
    Cli::from_arg_matches_mut(&mut matches).unwrap_or_else(|error| exit_on(error))
}

/// Ends the process for a clap "error": the help or version text through [`print`],
/// anything else as clap prints it.
fn exit_on(error: clap::Error) -> ! {
    use clap::error::ErrorKind;
    use std::io::IsTerminal as _;
    if !matches!(
        error.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
    ) {
        error.exit()
    }
    let text = error.render();
    let text = match std::io::stdout().is_terminal() {
        true => text.ansi().to_string(),
        false => text.to_string(),
    };
    match print(text.as_bytes()) {
        Ok(()) => std::process::exit(0),
        Err(failure) => {
            crate::note!("{}", report(&failure));
            std::process::exit(exit_code(&failure).into())
        }
    }
}

/// The first failure to write a result line to standard output ([`say`]).
static STDOUT_FAILURE: std::sync::Mutex<Option<std::io::Error>> = std::sync::Mutex::new(None);

/// Writes one line of results to standard output (the [`crate::say`] macro). A closed
/// pipe is ignored; any other failure is kept, and [`run()`] returns it once the command
/// is done, so that results lost on a full disk are exit 1, not success.
pub fn say(line: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_fmt(line)
        .and_then(|()| stdout.write_all(b"\n"))
        .and_then(|()| stdout.flush());
    if let Err(error) = written {
        if error.kind() != std::io::ErrorKind::BrokenPipe {
            if let Ok(mut first) = STDOUT_FAILURE.lock() {
                first.get_or_insert(error);
            }
        }
    }
}

/// The failure [`say`] kept, as a [`WriteFailure`] of standard output, or else the one
/// [`crate::note()`] kept, of standard error.
fn stdout_failure() -> anyhow::Result<()> {
    let stdout = STDOUT_FAILURE
        .lock()
        .ok()
        .and_then(|mut first| first.take());
    if let Some(error) = stdout {
        return Err(WriteFailure::new(std::path::Path::new("standard output"), error).into());
    }
    match crate::stderr_failure() {
        Some(error) => Err(WriteFailure::new(std::path::Path::new("standard error"), error).into()),
        None => Ok(()),
    }
}

/// Writes `bytes` to standard output and flushes it: a failure (a full disk behind a
/// redirection) is a [`WriteFailure`], exit 1; a closed pipe (`| head`) is not.
pub fn print(bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|()| stdout.flush()) {
        Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(WriteFailure::new(std::path::Path::new("standard output"), error).into())
        }
        _ => Ok(()),
    }
}

/// What the process prints on stderr for an error that ended a command: `error: ` and
/// its [`message`], or for a run, sweep or scaling study stopped on purpose by SIGINT or
/// SIGTERM only its message (what was written and how to continue), which is no error.
pub fn report(error: &anyhow::Error) -> String {
    match exit_code(error) {
        128.. => message(error),
        _ => format!("error: {}", message(error)),
    }
}

/// Output that could not be written: exit code 1. Its message names the path; the
/// cause follows as its source ([`message`] joins them).
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", path.display())]
pub struct WriteFailure {
    /// The file or folder.
    pub path: std::path::PathBuf,
    /// Why.
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

impl WriteFailure {
    /// The failure to write `path`.
    pub fn new(
        path: &std::path::Path,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> WriteFailure {
        let source = source.into();
        // An atomic write's error names the destination again: keep only its cause
        // where that is all it adds ("cannot write X: cannot inspect `X`: …"), also
        // inside a snapshot's error.
        let source = match source.downcast::<crate::snapshot::SnapshotError>() {
            Ok(snapshot) => match *snapshot {
                crate::snapshot::SnapshotError::Write(atomic) => Self::cause_of(atomic),
                other => other.into(),
            },
            Err(source) => match source.downcast::<crate::atomic::AtomicWriteError>() {
                Ok(atomic) => Self::cause_of(*atomic),
                Err(source) => source,
            },
        };
        WriteFailure {
            path: path.to_path_buf(),
            source,
        }
    }

    /// What an atomic write's error adds to the name of its destination.
    fn cause_of(
        atomic: crate::atomic::AtomicWriteError,
    ) -> Box<dyn std::error::Error + Send + Sync> {
        use crate::atomic::{AtomicWriteError, DestinationError};
        match atomic {
            AtomicWriteError::Write { source, .. }
            | AtomicWriteError::Refused(DestinationError::Inspect { source, .. }) => source.into(),
            AtomicWriteError::CreateTemporary { folder, source, .. } => {
                let text = format!(
                    "cannot create a temporary file in `{}`: {source}",
                    folder.display()
                );
                std::io::Error::new(source.kind(), text).into()
            }
            other => other.into(),
        }
    }
}

/// Bad input found after parsing: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// A study (sweep or scaling) stopped by signal `signal` after writing what it had done:
/// exit code $128 + n$.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Stopped {
    /// The signal's number (2 SIGINT, 15 SIGTERM).
    pub signal: i32,
    /// What was done and written, and how to continue.
    pub message: String,
}

/// The command line of this process, quoted for the shell: the command that repeats it.
pub fn shell_command() -> String {
    let mut words = vec!["sph1d".to_string()];
    words.extend(
        std::env::args_os()
            .skip(1)
            .map(|word| crate::run::shell_word(&word)),
    );
    words.join(" ")
}

/// The most worker threads a command starts: this many per available core. More only
/// add the cost of starting and scheduling them (thousands of threads took longer to
/// start than a small run takes).
pub const THREADS_PER_CORE: usize = 4;

/// The available parallelism (1 if unknown).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A pool of `threads` worker threads, or of `RAYON_NUM_THREADS` without (empty or blank
/// counts as unset), or of one per core; more than [`THREADS_PER_CORE`] per core is refused (exit 2) before any starts.
pub fn thread_pool(threads: Option<u16>) -> anyhow::Result<rayon::ThreadPool> {
    let max = THREADS_PER_CORE * cores();
    let refuse = |what: String| -> anyhow::Error {
        BadInput(format!(
            "{what}: more than {THREADS_PER_CORE} threads per core ({} here), at \
             most {max}",
            crate::counted(cores(), "core")
        ))
        .into()
    };
    if let Some(threads) = threads {
        if threads as usize > max {
            return Err(refuse(format!("--threads {threads}")));
        }
    } else if let Some(value) = std::env::var_os("RAYON_NUM_THREADS")
        // Empty or blank counts as unset, as rayon takes it.
        .filter(|v| !v.to_str().is_some_and(|v| v.trim().is_empty()))
    {
        match value.to_str().map(|v| v.trim().parse::<usize>()) {
            Some(Ok(n)) if n > max => return Err(refuse(format!("RAYON_NUM_THREADS = {n}"))),
            Some(Ok(_)) => {}
            _ => {
                return Err(BadInput(format!(
                    "RAYON_NUM_THREADS = {:?}: must be a whole number of threads (0: one per \
                     core)",
                    value
                ))
                .into())
            }
        }
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = threads {
        pool = pool.num_threads(threads as usize);
    }
    pool.build()
        .map_err(|e| anyhow::anyhow!("cannot start the worker threads: {e}"))
}

/// Refuses an input path that exists and is not a regular file (or a link to one): a
/// FIFO would block the read, a device never end it (exit 2).
pub fn regular_input(path: &std::path::Path) -> anyhow::Result<()> {
    match std::fs::metadata(path) {
        Ok(metadata) if metadata.is_dir() => {
            Err(BadInput(format!("{}: is a folder, not a file", path.display())).into())
        }
        Ok(metadata) if !metadata.is_file() => Err(BadInput(format!(
            "{}: is a {}, not a regular file: sph1d reads only regular files",
            path.display(),
            crate::atomic::kind_name(metadata.file_type())
        ))
        .into()),
        _ => Ok(()),
    }
}

/// The scene file that `name_or_path` names, or `None` for a built-in scene's name.
pub fn scene_file(name_or_path: &str) -> Option<&std::path::Path> {
    let built_in = crate::scene::BUILT_IN
        .iter()
        .any(|(name, _)| *name == name_or_path);
    (!built_in).then(|| std::path::Path::new(name_or_path))
}

/// Refuses a scene path (not a built-in name) that is not a regular file.
pub fn scene_input(name_or_path: &str) -> anyhow::Result<()> {
    match scene_file(name_or_path) {
        None => Ok(()),
        Some(path) => regular_input(path),
    }
}

/// [`crate::scene::Scene::load`], refusing a scene path that is not a regular file.
pub fn load_scene(name_or_path: &str) -> anyhow::Result<crate::scene::Scene> {
    scene_input(name_or_path)?;
    let scene = crate::scene::Scene::load(name_or_path)?;
    // An `initial` file gives N, and is checked before anything runs.
    Ok(crate::initial::counted(&scene)?)
}

/// The message of an error and its causes, `: `-separated, each cause once: a cause
/// whose text the message already shows (quoting aside) is not repeated.
pub fn message(error: &anyhow::Error) -> String {
    crate::message_of(error.as_ref())
}

/// Runs the parsed command line; a result line that could not be written to standard
/// output ([`say`]), or a message to standard error ([`crate::note()`]), fails a command
/// that otherwise succeeded (exit 1).
pub fn run(cli: Cli) -> anyhow::Result<()> {
    run_command(cli).and_then(|()| stdout_failure())
}

/// [`run()`] without the check of standard output. A `SPH1D_LANES` that names no lane
/// form, or one this processor lacks, is refused first (exit 2).
fn run_command(cli: Cli) -> anyhow::Result<()> {
    crate::lanes::LaneForm::from_environment().map_err(|e| BadInput(e.to_string()))?;
    match cli.command {
        Some(Command::Run(args)) => run::run(&args),
        Some(Command::Exact(args)) => postprocess::exact(&args),
        Some(Command::Compare(args)) => postprocess::compare(&args),
        Some(Command::Plot(args)) => postprocess::plot(&args),
        Some(Command::Reference(args)) => reference::reference(&args),
        Some(Command::Sweep(args)) => sweep::command(&args),
        Some(Command::Scaling(args)) => scaling::scaling(&args),
        Some(Command::Keys(args)) => keys::keys(&args),
        Some(Command::Scenes(args)) => scenes::scenes(&args),
        Some(Command::Completions(args)) => generate::completions(&args),
        Some(Command::Man(args)) => generate::man(&args),
        None => run::run(&cli.run),
    }
}

/// The process exit code for an error: 1 for an unstable run, a run stopped at its
/// step limit or failed output (a figure among it), 2 for
/// bad input (an output path that may not be replaced, such as a device, among it),
/// $128 + n$ for a run stopped by signal $n$ (130 SIGINT, 143 SIGTERM).
pub fn exit_code(error: &anyhow::Error) -> u8 {
    use crate::atomic::{AtomicWriteError, DestinationError};
    let refusal = |destination: &DestinationError| destination.is_refusal();
    let refused_destination = error.chain().any(|cause| {
        cause
            .downcast_ref::<DestinationError>()
            .is_some_and(refusal)
            || matches!(
                cause.downcast_ref::<AtomicWriteError>(),
                Some(AtomicWriteError::Refused(destination)) if refusal(destination)
            )
            || matches!(
                cause.downcast_ref::<crate::snapshot::SnapshotError>(),
                Some(crate::snapshot::SnapshotError::Refused(destination)) if refusal(destination)
            )
    });
    if refused_destination {
        return 2;
    }
    let unwritten_figure = error.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<crate::plot::PlotError>(),
            Some(crate::plot::PlotError::Io { .. })
        )
    });
    if unwritten_figure {
        return 1;
    }
    if let Some(stopped) = error.downcast_ref::<Stopped>() {
        return (128 + stopped.signal).clamp(1, 255) as u8;
    }
    if error
        .downcast_ref::<crate::study::shard::ShardError>()
        .is_some()
    {
        return 2;
    }
    if let Some(folder) = error.downcast_ref::<crate::run::folder::FolderError>() {
        return if folder.is_refusal() { 2 } else { 1 };
    }
    if error.downcast_ref::<Instability>().is_some()
        || error
            .downcast_ref::<crate::finite_volume::FiniteVolumeError>()
            .is_some()
        || error.downcast_ref::<WriteFailure>().is_some()
    {
        return 1;
    }
    match error.downcast_ref::<RunError>() {
        Some(RunError::Interrupted { signal, .. }) => (128 + signal).clamp(1, 255) as u8,
        Some(RunError::Snapshot(crate::snapshot::SnapshotError::Refused(_))) => 2,
        Some(RunError::Folder(error)) => match error.is_refusal() {
            true => 2,
            false => 1,
        },
        Some(RunError::Unstable { .. })
        | Some(RunError::StepLimit { .. })
        | Some(RunError::Snapshot(_))
        | Some(RunError::Log(_))
        | Some(RunError::Summary(_)) => 1,
        Some(RunError::Output { .. })
        | Some(RunError::Restart(_))
        | Some(RunError::InitialState(_))
        | Some(RunError::InitialFile(_))
        | Some(RunError::Memory(_))
        | None => 2,
    }
}

#[cfg(test)]
mod tests;
