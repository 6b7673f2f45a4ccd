//! The post-processing subcommands: `exact`, `compare` and `plot`.
//!
//! - `exact SCENE --time T` samples the scene's exact solution (the superposition of
//!   the periodic tube's two Riemann problems, [`crate::exact::riemann::PeriodicTube`]) on the
//!   uniform grid $x_j = (j + \tfrac12) L / M$ and writes it as a snapshot-format NPY file
//!   ([`ExactSolution::profile`] says which columns hold what) or as CSV.
//! - `compare SNAPSHOT` computes the L1 norms of a snapshot against the exact solution at
//!   its time ([`crate::exact::diagnostics`]), over the scene's `l1_window` unless
//!   `--window A B` or `--all` says otherwise, prints them with the window and writes
//!   them as JSON; a snapshot whose compared columns hold NaN or infinity is refused
//!   ([`restart::check_finite`]). `--reference REF` compares with another snapshot
//!   instead, a run of the same scene at higher resolution, interpolated in position
//!   ([`crate::exact::reference`]): it must have the snapshot's time, tube length and
//!   $\gamma$, and no exact solution is needed.
//! - `plot SNAPSHOT|DIR` draws the 2×2 profile figure ([`crate::plot`]) of a snapshot,
//!   of the last snapshot of a run folder, or of every snapshot (`--all`), with the exact
//!   solution as a line wherever it is valid.
//!
//! Each output goes where [`super::output`] allows: never over an input or a run's
//! file, `-` for standard output. The report against a reference is
//! `snapshot_NNNN.reference.l1.json` ([`report_extension`]), beside the one against the
//! exact solution; an exact solution's file is drawn as one ([`figure_text`]).
//!
//! The scene of a snapshot is the TOML text stored in it, so a snapshot is compared and
//! plotted against exactly the problem that produced it. This is the command-line edge:
//! errors are `anyhow` chains carrying the library's typed errors.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::output::{Format, Output, Request};
use super::values::{self, whole};
use super::{BadInput, WriteFailure};
use crate::atomic;
use crate::exact::diagnostics::{Comparison, DiagnosticsError, Window};
use crate::exact::reference::compare_with_reference;
use crate::exact::riemann::RiemannError;
use crate::exact::solution::{ExactForm, ExactSolution};
use crate::particles::Particles;
use crate::plot::{self, Profile, Units};
use crate::run::restart;
use crate::scene::Scene;
use crate::snapshot::{self, Snapshot, SnapshotMeta};
use crate::study::table::csv_text;

/// Grid points of the exact line drawn in a figure.
pub const EXACT_PLOT_POINTS: usize = 4000;

/// Options of `sph1d exact`.
#[derive(Debug, Args)]
pub struct ExactArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(value_name = "SCENE", value_parser = values::SceneName)]
    pub scene: String,
    /// Time at which to sample the exact solution.
    #[arg(long, allow_negative_numbers = true, value_parser = values::non_negative)]
    pub time: f64,
    /// Output file (`-`: standard output) [default: output/SCENE-NAME/exact_tT.npy, or
    /// .csv with --csv].
    #[arg(short, long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write a name a run folder owns, or into a folder a running sph1d has locked.
    #[arg(long)]
    pub overwrite: bool,
    /// Write CSV (header `x,rho,v,p,u`) instead of NPY.
    #[arg(long)]
    pub csv: bool,
    /// Number M of uniformly spaced sample points x_j = (j + 1/2) L / M.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true, value_parser = whole::<u32>(1, u32::MAX as u64))]
    pub points: u32,
}

/// Options of `sph1d compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A snapshot file (`snapshot_NNNN.npy`).
    pub snapshot: PathBuf,
    /// Average only over the particles with A < x < B [default: the scene's
    /// `l1_window`, as recorded in the snapshot, or all particles].
    #[arg(long, num_args = 2, value_names = ["A", "B"], allow_negative_numbers = true)]
    pub window: Option<Vec<f64>>,
    /// Average over all particles, even when the scene has an `l1_window`.
    #[arg(long, conflicts_with = "window")]
    pub all: bool,
    /// Compare with this snapshot (a run of the same scene at higher resolution, at the
    /// same time), interpolated linearly in x, instead of the exact solution.
    #[arg(long, value_name = "REF")]
    pub reference: Option<PathBuf>,
    /// JSON output file (`-`: standard output) [default: the snapshot's name with
    /// `.l1.json` for `.npy`, or `.reference.l1.json` with --reference].
    #[arg(short, long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write a name a run folder owns, or into a folder a running sph1d has locked.
    #[arg(long)]
    pub overwrite: bool,
}

/// Units of a figure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    /// Code units, as simulated.
    #[default]
    Code,
    /// SI: v in m/s (code values times √1e5), P in Pa and u in J/kg (times 1e5), t in
    /// s (divided by √1e5).
    Si,
}

/// Options of `sph1d plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A snapshot file, or a run folder (its last snapshot is drawn).
    pub input: PathBuf,
    /// Output PNG (`-`: standard output) [default: the snapshot's name with `.png` for
    /// `.npy`].
    #[arg(short, long, value_name = "FILE", conflicts_with = "all")]
    pub out: Option<PathBuf>,
    /// Write a name a run folder owns, or into a folder a running sph1d has locked.
    #[arg(long)]
    pub overwrite: bool,
    /// Units of pressure and energy.
    #[arg(long, value_enum, default_value_t = UnitsArg::Code)]
    pub units: UnitsArg,
    /// With a run folder: one PNG per snapshot, each next to its snapshot.
    #[arg(long)]
    pub all: bool,
}

/// A time for titles and messages: four decimals, or three significant digits when small.
fn format_time(t: f64) -> String {
    if t == 0.0 || (1e-3..1e4).contains(&t.abs()) {
        format!("{t:.4}")
    } else {
        format!("{t:.3e}")
    }
}

/// `path` with its extension replaced by `extension` (e.g. `l1.json`).
fn sibling(path: &Path, extension: &str) -> PathBuf {
    path.with_extension(extension)
}

/// Runs `sph1d exact`.
pub fn exact(args: &ExactArgs) -> anyhow::Result<()> {
    let scene = super::load_scene(&args.scene)?;
    // The profile holds a particle's columns per point, and is written as a snapshot:
    // the memory check of a run of as many particles.
    crate::run::memory::check(args.points as usize, crate::run::memory::available_bytes())
        .with_context(|| format!("--points {}", args.points))?;
    let time = args.time;
    let shown = crate::Shortest(time);
    if !(time >= 0.0 && time.is_finite()) {
        bail!("--time {shown}: must be finite and >= 0");
    }
    let solution = ExactSolution::of(&scene)?;
    let profile = solution
        .profile(time, args.points as usize)
        .with_context(|| {
            format!(
                "cannot give the exact solution of scene `{}` at t = {shown}",
                scene.name
            )
        })?;
    let extension = if args.csv { "csv" } else { "npy" };
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("output")
            .join(&scene.name)
            .join(format!("exact_t{shown}.{extension}"))
    });
    let inputs: Vec<&Path> = super::scene_file(&args.scene).into_iter().collect();
    let output = Output::check(Request {
        path: &out,
        format: if args.csv { Format::Csv } else { Format::Npy },
        inputs: &inputs,
        product: None,
        overwrite: args.overwrite,
    })?;
    if let Output::File(out) = &output {
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| WriteFailure::new(dir, e))?;
        }
    }
    output.write(|out| {
        if args.csv {
            atomic::write_atomically(out, exact_csv(&profile).as_bytes())
                .map_err(|e| WriteFailure::new(out, e))?;
        } else {
            let meta = SnapshotMeta {
                time,
                step: 0,
                gamma: scene.gamma,
                length: scene.length,
                scene: scene.to_toml(),
            };
            snapshot::write(out, &meta, &profile).map_err(|e| WriteFailure::new(out, e))?;
        }
        Ok(())
    })?;
    crate::say!(
        "{}: exact solution at t = {shown} on {}, valid until t = {:.6}",
        scene.name,
        crate::counted(profile.len(), "point"),
        solution.validity_time()
    );
    if let ExactForm::Tube(tube) = &solution.form {
        let interface = tube.interface();
        crate::say!(
            "  at the interface: p* = {:.6}, u* = {:.6}, rho*L = {:.6}, rho*R = {:.6}",
            interface.star_pressure(),
            interface.star_velocity(),
            interface.star_density_left(),
            interface.star_density_right()
        );
    }
    crate::note!("wrote {}", output.shown().display());
    Ok(())
}

/// The columns `x,rho,v,p,u` of an exact profile as CSV ([`csv_text`]), shortest
/// round-trip decimals.
fn exact_csv(profile: &Particles) -> String {
    let mut records = vec![["x", "rho", "v", "p", "u"].map(String::from).to_vec()];
    for i in 0..profile.len() {
        let values = [
            profile.position[i],
            profile.density[i],
            profile.velocity[i],
            profile.pressure[i],
            profile.specific_energy[i],
        ];
        records.push(values.map(|value| value.to_string()).to_vec());
    }
    csv_text(&records)
}

/// A snapshot and the scene it was run from.
fn read_with_scene(path: &Path) -> anyhow::Result<(Snapshot, Scene)> {
    super::regular_input(path)?;
    let snapshot = snapshot::read(path)?;
    let scene = Scene::from_toml(&snapshot.meta.scene, &path.display().to_string())
        .with_context(|| format!("{}: the stored scene is not valid", path.display()))?;
    Ok((snapshot, scene))
}

/// What `sph1d compare` writes as JSON.
#[derive(Debug, Serialize)]
struct CompareReport<'a> {
    snapshot: String,
    scene: &'a str,
    /// The reference snapshot, when compared with one instead of the exact solution.
    #[serde(skip_serializing_if = "Option::is_none")]
    reference: Option<String>,
    /// The exact solution's validity time; none with a reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    validity_time: Option<f64>,
    /// What the exact solution is of, when not the run's own problem
    /// ([`Scene::l1_note`]); none with a reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    l1_note: Option<String>,
    #[serde(flatten)]
    comparison: Comparison,
}

/// Runs `sph1d compare`.
pub fn compare(args: &CompareArgs) -> anyhow::Result<()> {
    let given = match args.window.as_deref() {
        Some(&[lower, upper]) => Some(Window::new(lower, upper)?),
        Some(other) => bail!("--window takes two numbers A B, got {other:?}"),
        None => None,
    };
    let path = &args.snapshot;
    let (snapshot, scene) = read_with_scene(path)?;
    // The columns the norms read must be numbers, as a restart demands of every column.
    restart::check_finite(&snapshot.particles, &["x", "rho", "v", "p", "u"])
        .with_context(|| format!("{}: cannot compare", path.display()))?;
    let (window, source) = match (given, scene.l1_window, args.all) {
        (Some(window), _, _) => (Some(window), " (--window)"),
        (None, Some([lower, upper]), false) => {
            (Some(Window::new(lower, upper)?), " (the scene's l1_window)")
        }
        (None, _, _) => (None, ""),
    };
    let time = snapshot.meta.time;
    let (comparison, validity_time, against, l1_note) = match &args.reference {
        Some(reference_path) => {
            let reference = read_reference(reference_path, path, &snapshot.meta, &scene)?;
            if reference.particles.len() <= snapshot.particles.len() {
                crate::note!(
                    "warning: the reference {} has {}, not more than the {} of {}: a \
                     reference should be a finer run of the scene, or its own error \
                     dominates the norms",
                    reference_path.display(),
                    crate::counted(reference.particles.len(), "particle"),
                    crate::counted(snapshot.particles.len(), "particle"),
                    path.display()
                );
            }
            let comparison = compare_with_reference(
                &snapshot.particles,
                &reference.particles,
                snapshot.meta.length,
                time,
                window,
            )
            .with_context(|| {
                format!(
                    "cannot compare {} with the reference {}",
                    path.display(),
                    reference_path.display()
                )
            })?;
            let against = format!(
                ", against the reference {} ({})",
                reference_path.display(),
                crate::counted(reference.particles.len(), "particle")
            );
            (comparison, None, against, None)
        }
        None => {
            let solution = ExactSolution::of(&scene)?;
            let comparison = solution
                .compare(&snapshot.particles, time, window)
                .with_context(|| {
                    format!("cannot compare {} with the exact solution", path.display())
                })?;
            (
                comparison,
                Some(solution.validity_time()),
                String::new(),
                scene.l1_note(),
            )
        }
    };
    let report = CompareReport {
        snapshot: path.display().to_string(),
        scene: &scene.name,
        reference: args.reference.as_ref().map(|r| r.display().to_string()),
        validity_time,
        l1_note: l1_note.clone(),
        comparison,
    };
    let product = sibling(path, report_extension(args.reference.is_some()));
    let out = args.out.clone().unwrap_or_else(|| product.clone());
    let mut inputs = vec![path.as_path()];
    inputs.extend(args.reference.as_deref());
    let output = Output::check(Request {
        path: &out,
        format: Format::Json,
        inputs: &inputs,
        product: Some(&product),
        overwrite: args.overwrite,
    })?;
    let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
    output.write(|out| {
        atomic::write_atomically(out, (json + "\n").as_bytes())
            .map_err(|e| WriteFailure::new(out, e).into())
    })?;
    let within = match window {
        Some(w) => format!(
            " with {} < x < {}{source}",
            crate::Shortest(w.lower),
            crate::Shortest(w.upper)
        ),
        None => " (all particles)".to_string(),
    };
    crate::say!(
        "{}: {} at t = {}, {} of {} particles{within}{against}",
        path.display(),
        scene.name,
        format_time(time),
        comparison.particles,
        snapshot.particles.len()
    );
    let l1 = comparison.l1;
    crate::say!(
        "  L1  rho {:.4e}  v {:.4e}  p {:.4e}  u {:.4e}",
        l1.rho,
        l1.v,
        l1.p,
        l1.u
    );
    if let Some(note) = l1_note {
        crate::say!("  {note}");
    }
    crate::note!("wrote {}", output.shown().display());
    Ok(())
}

/// The extension `compare` gives its report beside the snapshot: `l1.json` against the
/// exact solution, `reference.l1.json` against a reference, so neither replaces the
/// other.
pub fn report_extension(with_reference: bool) -> &'static str {
    match with_reference {
        true => "reference.l1.json",
        false => "l1.json",
    }
}

/// The reference snapshot of `sph1d compare --reference`: its columns must be numbers,
/// its scene the problem of the snapshot's `scene` ([`same_problem`]), and its time,
/// tube length and $\gamma$ those of `snapshot` (`meta`); else bad input.
fn read_reference(
    path: &Path,
    snapshot: &Path,
    meta: &SnapshotMeta,
    scene: &Scene,
) -> anyhow::Result<Snapshot> {
    super::regular_input(path)?;
    let reference = snapshot::read(path)?;
    let theirs = Scene::from_toml(&reference.meta.scene, &path.display().to_string())
        .with_context(|| format!("{}: the stored scene is not valid", path.display()))?;
    if let Some(difference) = same_problem(scene, &theirs) {
        return Err(BadInput(format!(
            "the reference {} is not of the problem of {}: {difference}; a reference must \
             be a run of the same scene at higher resolution",
            path.display(),
            snapshot.display()
        ))
        .into());
    }
    restart::check_finite(&reference.particles, &["x", "rho", "v", "p", "u"])
        .with_context(|| format!("{}: cannot compare with it", path.display()))?;
    let theirs = &reference.meta;
    let differ = |what: &str, ours: f64, theirs: f64| -> anyhow::Error {
        BadInput(format!(
            "{} has {what} {ours}, but the reference {} has {what} {theirs}: a reference \
             must be the same tube at the same time",
            snapshot.display(),
            path.display()
        ))
        .into()
    };
    // NaN is never close.
    let same_time = (meta.time - theirs.time).abs() <= 1e-9 * meta.time.abs().max(1.0);
    if !same_time {
        return Err(differ("t =", meta.time, theirs.time));
    }
    if meta.length != theirs.length {
        return Err(differ("length", meta.length, theirs.length));
    }
    if meta.gamma != theirs.gamma {
        return Err(differ("gamma", meta.gamma, theirs.gamma));
    }
    Ok(reference)
}

/// How the problem of scene `theirs` differs from that of `ours`, or `None` if it is
/// the same: the name, the initial state (any form, `interface_width` among it) and
/// $\gamma$ must agree; the resolution, the SPH settings, the placement and lattice
/// phase, the times and limits may differ, and so may the file of an `initial` scene.
fn same_problem(ours: &Scene, theirs: &Scene) -> Option<String> {
    if ours.name != theirs.name {
        return Some(format!(
            "it is of scene `{}`, not `{}`",
            theirs.name, ours.name
        ));
    }
    let problem = |scene: &Scene| {
        let mut problem = scene.clone();
        problem.particles = 0;
        problem.sph = Default::default();
        problem.placement = Default::default();
        problem.interface_phase = 0.0;
        problem.t_end = 1.0;
        problem.snapshot_every = 1.0;
        problem.max_steps = 1;
        problem.time_step_floor = 0.0;
        problem.l1_window = None;
        problem.initial = problem.initial.map(|_| String::new());
        problem
    };
    (problem(ours) != problem(theirs)).then(|| {
        format!(
            "its scene `{}` has other initial states or another gamma",
            theirs.name
        )
    })
}

/// The snapshots of a run folder, in order of their number.
pub fn run_snapshots(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    let mut numbered = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("cannot list {}", dir.display()))?
            .path();
        let number = path
            .file_name()
            .and_then(|name| name.to_str())
            .and_then(|name| name.strip_suffix(".npy"))
            .and_then(crate::run::snapshot_number);
        if let Some(number) = number {
            numbered.push((number, path));
        }
    }
    numbered.sort();
    if numbered.is_empty() {
        bail!(
            "{}: no snapshot_NNNN.npy files in this folder",
            dir.display()
        );
    }
    Ok(numbered.into_iter().map(|(_, path)| path).collect())
}

/// The plotted columns of a particle state.
fn view(q: &Particles) -> Profile<'_> {
    Profile {
        x: &q.position,
        density: &q.density,
        velocity: &q.velocity,
        pressure: &q.pressure,
        specific_energy: &q.specific_energy,
    }
}

/// Runs `sph1d plot`.
pub fn plot(args: &PlotArgs) -> anyhow::Result<()> {
    let input = &args.input;
    let snapshots = if input.is_dir() {
        let all = run_snapshots(input)?;
        match args.all {
            true => all,
            false => all.into_iter().last().into_iter().collect(),
        }
    } else if args.all {
        bail!(
            "--all needs a run folder, but {} is not one",
            input.display()
        );
    } else {
        vec![input.clone()]
    };
    let units = match args.units {
        UnitsArg::Code => Units::Code,
        UnitsArg::Si => Units::Si,
    };
    for path in &snapshots {
        let product = sibling(path, "png");
        let out = args.out.clone().unwrap_or_else(|| product.clone());
        let output = Output::check(Request {
            path: &out,
            format: Format::Png,
            inputs: &[path],
            product: Some(&product),
            overwrite: args.overwrite,
        })?;
        let mut note = String::new();
        output.write(|out| {
            note = plot_snapshot(path, out, units)?;
            Ok(())
        })?;
        crate::note!("wrote {}{note}", output.shown().display());
    }
    Ok(())
}

/// What a figure of a snapshot says: its title and the legend's name of its points. A
/// run's snapshot is titled with its scene, time, particle count, finder and
/// smoothing; an exact solution's file (`sph1d exact`) with its scene, time and point
/// count, its points named as what they are.
pub fn figure_text(snapshot: &Snapshot, scene: &Scene, units: Units) -> (String, &'static str) {
    let time = snapshot.meta.time;
    let p = &snapshot.particles;
    let shown_time = match units {
        Units::Code => format_time(time),
        Units::Si => format!("{} s", format_time(time / 1e5f64.sqrt())),
    };
    if ExactSolution::is_profile(p) {
        let title = format!(
            "{} — exact solution at t = {} — {}",
            scene.name,
            shown_time,
            crate::counted(p.len(), "point")
        );
        return (title, "exact solution (sph1d exact)");
    }
    let title = format!(
        "{} — t = {} — N = {}, {} finder, {}",
        scene.name,
        shown_time,
        p.len(),
        scene.sph.finder.name(),
        scene.sph.smoothing_scale()
    );
    (title, plot::PARTICLES_LABEL)
}

/// Draws one snapshot into `out`; returns a note for the user (empty if none).
pub fn plot_snapshot(path: &Path, out: &Path, units: Units) -> anyhow::Result<String> {
    let (snapshot, scene) = read_with_scene(path)?;
    let time = snapshot.meta.time;
    let p = &snapshot.particles;
    let (mut title, label) = figure_text(&snapshot, &scene, units);
    let window = scene.l1_window.map(|[a, b]| (a, b));
    if ExactSolution::is_profile(p) {
        // The file is the exact solution: no second line of it.
        plot::plot_samples_in_window(out, &title, label, &view(p), None, units, window)?;
        return Ok(String::new());
    }
    let profile =
        ExactSolution::of(&scene).and_then(|solution| solution.profile(time, EXACT_PLOT_POINTS));
    let (exact, note) = match profile {
        Ok(exact) => (Some(exact), String::new()),
        Err(DiagnosticsError::Exact(RiemannError::BeyondValidity { validity_time, .. })) => {
            let _ = write!(
                title,
                " (exact valid to t = {})",
                format_time(validity_time)
            );
            let note = format!(
                " (no exact line: t = {} is past the validity time {validity_time:.6})",
                crate::Shortest(time)
            );
            (None, note)
        }
        Err(error) => (None, format!(" (no exact line: {error})")),
    };
    let exact_view = exact.as_ref().map(view);
    plot::plot_samples_in_window(
        out,
        &title,
        label,
        &view(p),
        exact_view.as_ref(),
        units,
        window,
    )?;
    Ok(note)
}
