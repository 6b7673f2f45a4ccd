//! A sweep's output folder: refused when it holds another scene's sweep (unless
//! `--overwrite`), cleared of an earlier sweep's files, and its run folders `runs/NNN`
//! past the plan removed; the runs of the plan stay, so that a finished one is not run
//! again.

use std::path::{Path, PathBuf};

use crate::cli::WriteFailure;
use crate::run;
use crate::study::phase_spread;
use crate::study::shard;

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
}

/// The files a sweep writes in its folder besides `runs/`.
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

/// The scene of the sweep whose files are in `out`: `shard.json`'s `scene`, else the
/// scene of its lowest-numbered run that tells.
fn earlier_sweep_scene(out: &Path, runs: &[(usize, PathBuf)]) -> Option<String> {
    let from_shard = crate::input::read(&out.join(shard::FILE_NAME))
        .ok()
        .and_then(|bytes| serde_json::from_slice::<serde_json::Value>(&bytes).ok())
        .and_then(|file| file.get("scene")?.as_str().map(str::to_string));
    from_shard.or_else(|| runs.iter().find_map(|(_, dir)| run::folder::scene_of(dir)))
}

/// Readies a locked sweep folder: refuses one holding another scene's sweep unless
/// `overwrite`, removes the sweep files of an earlier sweep, and the run folders past
/// the plan's combinations (all of them, for another scene's sweep). The runs of the
/// plan stay, so that a finished one is not run again
/// ([`crate::study::execute::finished_before`]).
pub(super) fn prepare_folder(
    out: &Path,
    scene: &str,
    combinations: usize,
    overwrite: bool,
) -> anyhow::Result<()> {
    let runs = run_folders(out);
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
    for name in SWEEP_FILES {
        let path = out.join(name);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
            std::fs::remove_file(&path).map_err(|e| WriteFailure::new(&path, e))?;
        }
    }
    // The runs of other shards stay: they are runs of this plan.
    for (index, dir) in runs {
        if foreign.is_some() || index >= combinations {
            run::folder::remove_run(&dir, scene)?;
        }
    }
    Ok(())
}
