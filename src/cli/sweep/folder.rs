//! A sweep's output folder: refused when it holds another scene's sweep, or a run the
//! sweep did not make (unless `--overwrite`), cleared of an earlier sweep's files, and
//! its run folders `runs/NNN` past the plan removed; the runs of the plan stay, so that
//! a finished one is not run again. `sweep merge` writes into a folder only when it is
//! empty of sweeps or holds this very sweep (a shard of it, or an earlier merge).
//!
//! The folder's sweep is named by [`MARK_FILE`] ([`SweepMark`]: the scene, the plan's
//! digest and the scene names of its runs), written before any run; a folder without
//! one (of an older build) by its `shard.json`, else by the scenes of its runs. A run
//! folder is the sweep's own when its run is of one of the sweep's scene names, and
//! has a sweep run's schedule: snapshots only at the start and the end
//! (`snapshot_every = t_end`, [`crate::study::plan`]); any other run there (a `sph1d
//! run --out DIR/runs/NNN`) is the user's.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::atomic;
use crate::cli::WriteFailure;
use crate::run;
use crate::study::phase_spread;
use crate::study::shard;

/// The file naming a folder's sweep.
pub const MARK_FILE: &str = "sweep.json";

/// What `format` holds in a [`MARK_FILE`] of this version.
const MARK_FORMAT: &str = "sph1d sweep 1";

/// `DIR/sweep.json`: whose sweep the folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepMark {
    /// [`MARK_FORMAT`].
    pub format: String,
    /// The base scene's name.
    pub scene: String,
    /// The plan's digest ([`shard::digest`] of [`shard::plan_text`]), the same for the
    /// whole sweep, its shards and their merge.
    pub digest: String,
    /// The scene names of its runs: the scene's, and those a `--vary name=...` gives.
    pub run_scenes: Vec<String>,
}

impl SweepMark {
    /// The mark of a sweep of `scene` with plan digest `digest`, whose runs have the
    /// scene names `run_scenes`.
    pub fn new(scene: &str, digest: &str, run_scenes: &[String]) -> SweepMark {
        SweepMark {
            format: MARK_FORMAT.to_string(),
            scene: scene.to_string(),
            digest: digest.to_string(),
            run_scenes: run_scenes.to_vec(),
        }
    }
}

/// Why a sweep's output folder is refused.
#[derive(Debug, thiserror::Error)]
pub enum SweepFolderError {
    /// The folder holds the sweep of another scene.
    #[error(
        "output folder {} holds a sweep of scene `{found}`, not `{wanted}`: use another \
         --out, or --overwrite to replace the sweep's files there",
        path.display()
    )]
    OtherScene {
        /// The folder.
        path: PathBuf,
        /// The scene of the earlier sweep.
        found: String,
        /// The scene of this sweep.
        wanted: String,
    },
    /// A run folder of the sweep holds a run the sweep did not make.
    #[error(
        "{} holds a run of scene `{found}` that is not one of the sweep's: move it out of \
         the sweep's folder, or give --overwrite to replace it",
        path.display()
    )]
    ForeignRun {
        /// The run folder.
        path: PathBuf,
        /// The scene of its run.
        found: String,
    },
    /// The folder of a merge holds another sweep than the merged one.
    #[error(
        "output folder {} holds another sweep ({found}) than the merged one (scene \
         `{wanted}`, plan digest {digest}): use another --out, or --overwrite to replace \
         the sweep's files and runs there",
        path.display()
    )]
    OtherSweep {
        /// The folder.
        path: PathBuf,
        /// What the folder's sweep is.
        found: String,
        /// The merged sweep's scene.
        wanted: String,
        /// The merged sweep's digest.
        digest: String,
    },
}

/// The files a sweep writes in its folder besides `runs/` and [`MARK_FILE`].
const SWEEP_FILES: [&str; 7] = [
    "sweep.csv",
    "sweep.png",
    "convergence.csv",
    "convergence.png",
    phase_spread::FILE_NAME,
    phase_spread::FIGURE_NAME,
    shard::FILE_NAME,
];

/// The run folders `runs/NNN` in `out`, with their numbers.
fn run_folders(out: &Path) -> Vec<(usize, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(out.join("runs")) else {
        return Vec::new();
    };
    let mut folders: Vec<(usize, PathBuf)> = entries
        .filter_map(|entry| {
            let entry = entry.ok()?;
            let name = entry.file_name().into_string().ok()?;
            let number = (name.len() >= 3 && name.bytes().all(|b| b.is_ascii_digit()))
                .then(|| name.parse().ok())
                .flatten()?;
            entry
                .file_type()
                .ok()?
                .is_dir()
                .then(|| (number, entry.path()))
        })
        .collect();
    folders.sort();
    folders
}

/// The sweep whose files are in `out`: its [`MARK_FILE`], else its `shard.json`'s
/// scene and digest (with no run scenes known).
fn mark_of(out: &Path) -> Option<SweepMark> {
    let read = |name: &str| {
        crate::input::read(&out.join(name))
            .ok()
            .and_then(|bytes| serde_json::from_slice::<serde_json::Value>(&bytes).ok())
    };
    if let Some(mark) = read(MARK_FILE).and_then(|v| serde_json::from_value(v).ok()) {
        return Some(mark);
    }
    let file = read(shard::FILE_NAME)?;
    Some(SweepMark::new(
        file.get("scene")?.as_str()?,
        file.get("digest")?.as_str()?,
        &[],
    ))
}

/// The scene of the sweep whose files are in `out`: its mark's, else the scene of its
/// lowest-numbered run that tells.
fn earlier_sweep_scene(out: &Path, runs: &[(usize, PathBuf)]) -> Option<String> {
    mark_of(out)
        .map(|mark| mark.scene)
        .or_else(|| runs.iter().find_map(|(_, dir)| run::folder::scene_of(dir)))
}

/// The scene name of the run in `dir` and whether it has a sweep run's schedule
/// (`snapshot_every = t_end` in the scene of its lowest-numbered readable snapshot;
/// true when no snapshot tells), if any file of sph1d's there tells its scene.
fn run_in(dir: &Path) -> Option<(String, bool)> {
    let name = run::folder::scene_of(dir)?;
    let mut snapshots: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let file = path.file_name()?.to_str()?;
            let state = file.ends_with(".npy")
                && ["snapshot_", "interrupted_step_", "last_good_step_"]
                    .iter()
                    .any(|prefix| file.starts_with(prefix));
            state.then_some(path)
        })
        .collect();
    snapshots.sort();
    let schedule = snapshots.iter().find_map(|path| {
        let text = crate::snapshot::read_scene(path).ok()?;
        let table: toml::Table = text.parse().ok()?;
        let every = table.get("snapshot_every")?.as_float()?;
        let t_end = table.get("t_end")?.as_float()?;
        Some(every.to_bits() == t_end.to_bits())
    });
    Some((name, schedule.unwrap_or(true)))
}

/// Readies a locked sweep folder for the sweep `mark`, with `combinations` runs:
/// refuses one holding another scene's sweep, or a run folder holding a run the sweep
/// did not make, unless `overwrite`; removes the sweep files of an earlier sweep, and
/// the run folders past the plan's combinations (all of them, for another scene's
/// sweep); writes the mark. The runs of the plan stay, so that a finished one is not
/// run again ([`crate::study::execute::finished_before`]).
pub(super) fn prepare_folder(
    out: &Path,
    mark: &SweepMark,
    combinations: usize,
    overwrite: bool,
) -> anyhow::Result<()> {
    let scene = mark.scene.as_str();
    let runs = run_folders(out);
    let earlier = mark_of(out);
    let foreign = earlier_sweep_scene(out, &runs).filter(|found| found != scene);
    if let Some(found) = &foreign {
        if !overwrite {
            return Err(SweepFolderError::OtherScene {
                path: out.to_path_buf(),
                found: found.clone(),
                wanted: scene.to_string(),
            }
            .into());
        }
    }
    if !overwrite {
        let known = |name: &str| {
            name == scene
                || mark.run_scenes.iter().any(|n| n == name)
                || earlier
                    .as_ref()
                    .is_some_and(|m| m.scene == name || m.run_scenes.iter().any(|n| n == name))
        };
        for (_, dir) in &runs {
            if let Some((found, schedule)) = run_in(dir) {
                if !known(&found) || !schedule {
                    return Err(SweepFolderError::ForeignRun {
                        path: dir.clone(),
                        found,
                    }
                    .into());
                }
            }
        }
    }
    remove_sweep_files(out, &SWEEP_FILES)?;
    // The runs of other shards stay: they are runs of this plan.
    for (index, dir) in runs {
        if foreign.is_some() || index >= combinations {
            run::folder::remove_run(&dir, scene)?;
        }
    }
    write_mark(out, mark)
}

/// Removes those of `names` in `out` that are regular files.
fn remove_sweep_files(out: &Path, names: &[&str]) -> anyhow::Result<()> {
    for name in names {
        let path = out.join(name);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
            std::fs::remove_file(&path).map_err(|e| WriteFailure::new(&path, e))?;
        }
    }
    Ok(())
}

/// Writes `mark` as `out`'s [`MARK_FILE`].
fn write_mark(out: &Path, mark: &SweepMark) -> anyhow::Result<()> {
    let path = out.join(MARK_FILE);
    let json = serde_json::to_string_pretty(mark).unwrap_or_default();
    atomic::write_atomically(&path, (json + "\n").as_bytes())
        .map_err(|e| WriteFailure::new(&path, e))?;
    Ok(())
}

/// Readies the locked folder of `sweep merge` for the merged sweep `mark`: a folder
/// holding no sweep, or this very sweep (its mark or `shard.json` has the plan's
/// digest), is used as it is; one holding another sweep is refused unless `overwrite`,
/// which removes that sweep's files and runs, so that the folder holds only what
/// matches its `sweep.csv`. Writes the mark.
pub(super) fn prepare_merge_folder(
    out: &Path,
    mark: &SweepMark,
    overwrite: bool,
) -> anyhow::Result<()> {
    let runs = run_folders(out);
    let earlier = mark_of(out);
    let same = earlier.as_ref().is_some_and(|m| m.digest == mark.digest);
    let holds_a_sweep = earlier.is_some()
        || !runs.is_empty()
        || SWEEP_FILES
            .iter()
            .any(|name| std::fs::symlink_metadata(out.join(name)).is_ok());
    if holds_a_sweep && !same {
        if !overwrite {
            let found = match &earlier {
                Some(m) => format!("scene `{}`, plan digest {}", m.scene, m.digest),
                None => match earlier_sweep_scene(out, &runs) {
                    Some(scene) => format!("scene `{scene}`"),
                    None => "its sweep.csv and figures".to_string(),
                },
            };
            return Err(SweepFolderError::OtherSweep {
                path: out.to_path_buf(),
                found,
                wanted: mark.scene.clone(),
                digest: mark.digest.clone(),
            }
            .into());
        }
        remove_sweep_files(out, &SWEEP_FILES)?;
        for (_, dir) in runs {
            let scene = run::folder::scene_of(&dir).unwrap_or_default();
            run::folder::remove_run(&dir, &scene)?;
        }
    }
    write_mark(out, mark)
}
