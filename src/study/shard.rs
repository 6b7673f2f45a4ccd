//! Sweeps spread over machines: `sph1d sweep ... --shard I/N` runs only the combinations
//! whose index $i$ (in [`SweepPlan::combinations`]' fixed order) has $i \bmod N = I$, and
//! writes what it ran to `DIR/shard.json` ([`ShardFile`]); `sph1d sweep merge DIR...`
//! reads the shards back ([`merge_shards`]) into the rows of the whole sweep.
//!
//! A shard records its plan as text — the base scene's TOML (with `--set`, `--t-end`
//! and `--window` applied) and one line per combination — and the 64-bit FNV-1a digest
//! of that text ([`plan_text`], [`digest`]); shards whose digests differ are of
//! different sweeps and are refused, and so are missing or duplicate indices, and
//! shards that split the sweep differently (`I/N` of another N). Each
//! finished run is kept as a [`RunRecord`] (JSON with round-trip floats), so the merged
//! rows carry the L1 norms and step counts of the runs bit for bit: the merged
//! `sweep.csv` is the unsharded one but for the wall times (and the Pareto column,
//! which depends on them) and the provenance of each run. The thread count is not part
//! of the plan, as the results do not depend on it; the shard records it with the build
//! that ran it ([`ShardFile::provenance`]). Refusals are [`ShardError`]s.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::{RunRecord, SweepOutcome, SweepPlan, SweepRow};
use crate::provenance::Provenance;
use crate::scene::{FinderKind, KernelKind, Scene, SceneError, SmoothingScale};

/// The shard file's name in its folder.
pub const FILE_NAME: &str = "shard.json";

/// What `format` holds in a shard file of this version.
pub const FORMAT: &str = "sph1d sweep shard 2";

/// Why shards could not be merged: each names the shard file or folder.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// The shard file cannot be read.
    #[error("{}: cannot read", path.display())]
    Read {
        /// The shard file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not the JSON of a shard.
    #[error("{}: not a sweep shard: {source}", path.display())]
    NotAShard {
        /// The shard file.
        path: PathBuf,
        /// What the JSON reader says.
        source: serde_json::Error,
    },
    /// The shard is of another format.
    #[error("{}: format {found:?}, not {FORMAT:?}", path.display())]
    Format {
        /// The shard file.
        path: PathBuf,
        /// Its `format`.
        found: String,
    },
    /// The plan text does not match its digest.
    #[error("{}: the plan does not match its digest {digest} (edited?)", path.display())]
    Digest {
        /// The shard file.
        path: PathBuf,
        /// The digest it records.
        digest: String,
    },
    /// A field disagrees with the plan.
    #[error("{}: field `{field}` {problem} (edited?)", path.display())]
    Field {
        /// The shard file.
        path: PathBuf,
        /// The field.
        field: String,
        /// How it disagrees.
        problem: String,
    },
    /// The plan's scene is not a valid scene.
    #[error("{}: the plan's scene: {source}", path.display())]
    PlanScene {
        /// The shard file.
        path: PathBuf,
        /// What the scene says.
        source: SceneError,
    },
    /// Two shards are of different sweeps.
    #[error(
        "{} is a shard of another sweep than {}: plan digest {digest} against {first_digest} \
         (the scene, its settings or the lists differ)",
        folder.display(),
        first.display()
    )]
    OtherSweep {
        /// The shard's folder.
        folder: PathBuf,
        /// The first shard's folder.
        first: PathBuf,
        /// The shard's digest.
        digest: String,
        /// The first shard's digest.
        first_digest: String,
    },
    /// Two shards split the sweep differently (another N of `I/N`).
    #[error(
        "{} is shard {shard}, but {} is shard {first_shard}: the shards of one sweep are \
         I/N with one N (edited?)",
        folder.display(),
        first.display()
    )]
    Split {
        /// The shard's folder.
        folder: PathBuf,
        /// Its `shard`.
        shard: Shard,
        /// The folder of the shard it disagrees with.
        first: PathBuf,
        /// That shard's `shard`.
        first_shard: Shard,
    },
    /// No shard folders were given.
    #[error("no shard folders given")]
    NoShards,
    /// A row's index is past the plan.
    #[error("{}: index {index} is past the plan's {}", folder.display(), crate::counted(total, "combination"))]
    PastPlan {
        /// The shard's folder.
        folder: PathBuf,
        /// The index.
        index: usize,
        /// The plan's combinations.
        total: usize,
    },
    /// Combinations missing from every shard, or in several.
    #[error("cannot merge {}: {}", crate::counted(shards, "shard"), coverage(missing, duplicates, *total))]
    Coverage {
        /// Shards given.
        shards: usize,
        /// The plan's combinations.
        total: usize,
        /// Indices in no shard.
        missing: Vec<usize>,
        /// Indices in several shards, with their folders.
        duplicates: Vec<(usize, Vec<PathBuf>)>,
    },
    /// A row is not a sweep row.
    #[error("{}: combination {index}: {problem}", path.display())]
    Row {
        /// The shard file.
        path: PathBuf,
        /// The row's index.
        index: usize,
        /// What is wrong with it.
        problem: RowProblem,
    },
}

/// What is wrong with a shard's row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RowProblem {
    /// Neither or both of `neighbors` and `eta`.
    #[error("needs one of `neighbors` and `eta`")]
    Smoothing,
    /// Neither or both of `finished` and `error`.
    #[error("needs one of `finished` and `error`")]
    Outcome,
}

/// The text of [`ShardError::Coverage`].
fn coverage(missing: &[usize], duplicates: &[(usize, Vec<PathBuf>)], total: usize) -> String {
    let mut problems = Vec::new();
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().map(usize::to_string).collect();
        problems.push(format!(
            "missing combinations {} of {total} (shard I/N holds the indices i with i mod N \
             = I)",
            list.join(", ")
        ));
    }
    if !duplicates.is_empty() {
        let list: Vec<String> = duplicates
            .iter()
            .map(|(i, folders)| {
                let folders: Vec<String> =
                    folders.iter().map(|f| f.display().to_string()).collect();
                format!("{i} (in {})", folders.join(", "))
            })
            .collect();
        problems.push(format!(
            "combinations in more than one shard: {}",
            list.join("; ")
        ));
    }
    problems.join("; ")
}

/// `--shard I/N`: the combinations with index $i \bmod N = I$.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// $I$, in $[0, N)$.
    pub index: usize,
    /// $N \ge 1$.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let range = "must be I/N with whole numbers 0 <= I < N, e.g. 0/3";
        let (i, n) = text.split_once('/').ok_or(range)?;
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            return Err(range.to_string());
        };
        match index < count {
            true => Ok(Shard { index, count }),
            false => Err(range.to_string()),
        }
    }

    /// Whether combination `i` is this shard's.
    pub fn holds(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The plan as text: the base scene's TOML, then one line per combination.
pub fn plan_text(base: &Scene, plan: &SweepPlan) -> String {
    let mut text = base.to_toml();
    text.push_str("\n# combinations\n");
    for (i, row) in plan.combinations().iter().enumerate() {
        text.push_str(&combination_line(i, row));
        text.push('\n');
    }
    text
}

/// The plan's line of combination `i`.
fn combination_line(i: usize, row: &SweepRow) -> String {
    format!(
        "{i}: N = {}, {:?}, {}, {}, {:?}",
        row.particles,
        row.smoothing,
        row.kernel.name(),
        row.finder.name(),
        row.varied
    )
}

/// Checks every field of a shard file that the digest does not cover against its plan
/// (whose digest has been checked): the count of combinations, the scene's name, end
/// time and window, the shard's indices, each row's settings, and that each finished
/// run's costs and norms are finite and not negative. The error names the field.
fn check_fields(path: &Path, file: &ShardFile) -> Result<(), ShardError> {
    let refuse = |field: &str, problem: String| {
        Err(ShardError::Field {
            path: path.to_path_buf(),
            field: field.to_string(),
            problem,
        })
    };
    let (scene_text, lines) = match file.plan.split_once("\n# combinations\n") {
        Some(parts) => parts,
        None => return refuse("plan", "has no combinations".to_string()),
    };
    let lines: Vec<&str> = lines.lines().collect();
    if file.combinations != lines.len() {
        return refuse(
            "combinations",
            format!("= {}, but the plan has {}", file.combinations, lines.len()),
        );
    }
    let scene = Scene::from_toml(scene_text, &path.display().to_string()).map_err(|source| {
        ShardError::PlanScene {
            path: path.to_path_buf(),
            source,
        }
    })?;
    if file.scene != scene.name {
        return refuse(
            "scene",
            format!("= {:?}, but the plan's is {:?}", file.scene, scene.name),
        );
    }
    if file.t_end.to_bits() != scene.t_end.to_bits() {
        return refuse(
            "t_end",
            format!("= {}, but the plan's is {}", file.t_end, scene.t_end),
        );
    }
    if file.window != scene.l1_window {
        return refuse(
            "window",
            format!(
                "= {:?}, but the plan's is {:?}",
                file.window, scene.l1_window
            ),
        );
    }
    let shard = match Shard::parse(&file.shard) {
        Ok(shard) => shard,
        Err(problem) => return refuse("shard", format!("= {:?}: {problem}", file.shard)),
    };
    if file.provenance.threads == 0 {
        return refuse("provenance.threads", "= 0".to_string());
    }
    for row in &file.rows {
        let at = format!("rows[index {}]", row.index);
        if !shard.holds(row.index) || row.index >= lines.len() {
            return refuse(&at, format!("is not a combination of shard {shard}"));
        }
        let recorded = match row.row() {
            Ok(recorded) => recorded,
            Err(problem) => return refuse(&at, problem.to_string()),
        };
        // The smoothing scale of a row is the run's effective one, not the plan's: a
        // density-mode row's eta (a `--vary sph.eta` sets it), and the mode a
        // `--vary sph.smoothing` gives the row. Compared only where neither applies.
        let line = combination_line(row.index, &recorded);
        let parts =
            |line: &str| -> Vec<String> { line.splitn(5, ", ").map(String::from).collect() };
        let (mut have, mut want) = (parts(&line), parts(lines[row.index]));
        let mode = |scale: &str| match scale {
            s if s.starts_with("Eta(") => "density",
            s if s.starts_with("Neighbors(") => "neighbors",
            _ => "",
        };
        let varied_mode = recorded
            .varied
            .iter()
            .find(|(key, _)| key == "sph.smoothing")
            .map(|(_, value)| value.as_str());
        if let (Some(h), Some(w)) = (have.get(1), want.get(1)) {
            let both_density = mode(h) == "density" && mode(w) == "density";
            let switched = mode(h) != mode(w) && varied_mode == Some(mode(h));
            if both_density || switched {
                have.remove(1);
                want.remove(1);
            }
        }
        if have != want {
            return refuse(
                &at,
                format!(
                    "has settings {line:?}, but the plan's are {:?}",
                    lines[row.index]
                ),
            );
        }
        if let Some(record) = &row.finished {
            let mut numbers = vec![
                ("wall_seconds", record.wall_seconds),
                ("total_wall_seconds", record.total_wall_seconds),
                (
                    "particle_updates_per_second",
                    record.particle_updates_per_second,
                ),
            ];
            if let Some(l1) = record.l1 {
                numbers.extend([
                    ("l1.rho", l1.rho),
                    ("l1.v", l1.v),
                    ("l1.p", l1.p),
                    ("l1.u", l1.u),
                ]);
            }
            if let Some((name, value)) = numbers.iter().find(|(_, x)| !(x.is_finite() && *x >= 0.0))
            {
                return refuse(
                    &format!("{at}.{name}"),
                    format!("= {value} is not finite and >= 0"),
                );
            }
        }
    }
    Ok(())
}

/// The 64-bit FNV-1a digest of `text` ([`crate::fnv`]), as 16 hex digits.
pub fn digest(text: &str) -> String {
    format!("{:016x}", crate::fnv::fnv1a(text.as_bytes()))
}

/// One run of a shard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardRow {
    /// Its index in the plan.
    pub index: usize,
    /// $N$.
    pub particles: usize,
    /// $k$ (neighbour-count smoothing).
    pub neighbors: Option<usize>,
    /// $\eta$ (density smoothing).
    pub eta: Option<f64>,
    /// Kernel.
    pub kernel: KernelKind,
    /// Finder.
    pub finder: FinderKind,
    /// The varied keys and values.
    pub varied: Vec<(String, String)>,
    /// A finished run's record.
    pub finished: Option<RunRecord>,
    /// A failed run's error.
    pub error: Option<String>,
}

impl ShardRow {
    /// The shard row of a sweep row.
    pub fn of(index: usize, row: &SweepRow) -> ShardRow {
        let (neighbors, eta) = match row.smoothing {
            SmoothingScale::Neighbors(k) => (Some(k), None),
            SmoothingScale::Eta(eta) => (None, Some(eta)),
        };
        let finished = row.outcome.record();
        ShardRow {
            index,
            particles: row.particles,
            neighbors,
            eta,
            kernel: row.kernel,
            finder: row.finder,
            varied: row.varied.clone(),
            error: finished.is_none().then(|| row.outcome.to_string()),
            finished,
        }
    }

    /// The sweep row it records.
    fn row(&self) -> Result<SweepRow, RowProblem> {
        let smoothing = match (self.neighbors, self.eta) {
            (Some(k), None) => SmoothingScale::Neighbors(k),
            (None, Some(eta)) => SmoothingScale::Eta(eta),
            _ => return Err(RowProblem::Smoothing),
        };
        let outcome = match (&self.finished, &self.error) {
            (Some(record), None) => SweepOutcome::Recorded(Box::new(record.clone())),
            (None, Some(error)) => SweepOutcome::RecordedFailure(error.clone()),
            _ => return Err(RowProblem::Outcome),
        };
        Ok(SweepRow {
            particles: self.particles,
            smoothing,
            kernel: self.kernel,
            finder: self.finder,
            varied: self.varied.clone(),
            outcome,
        })
    }
}

/// `DIR/shard.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// [`FORMAT`].
    pub format: String,
    /// [`digest`] of `plan`.
    pub digest: String,
    /// [`plan_text`].
    pub plan: String,
    /// `I/N`.
    pub shard: String,
    /// The plan's number of combinations.
    pub combinations: usize,
    /// The scene's name.
    pub scene: String,
    /// The end time.
    pub t_end: f64,
    /// The L1 window, if any.
    pub window: Option<[f64; 2]>,
    /// The build that ran the shard, and the worker threads of each run.
    pub provenance: Provenance,
    /// The runs, by index.
    pub rows: Vec<ShardRow>,
}

/// The merged sweep: its rows in plan order, and what the shards say of it.
#[derive(Debug)]
pub struct Merged {
    /// The rows.
    pub rows: Vec<SweepRow>,
    /// The scene's name.
    pub scene: String,
    /// The end time.
    pub t_end: f64,
    /// The L1 window.
    pub window: Option<[f64; 2]>,
    /// The thread counts of the shards, smallest and largest.
    pub threads: (usize, usize),
    /// The plan's digest.
    pub digest: String,
}

/// The `I/N` of a shard file whose fields have been checked ([`check_fields`]).
fn split_of(file: &ShardFile) -> Option<Shard> {
    Shard::parse(&file.shard).ok()
}

/// Refuses a shard whose `I/N` has another N than a shard read before (the same I
/// twice is a duplicate, said with the indices by [`ShardError::Coverage`]).
fn refuse_split(
    folder: &Path,
    file: &ShardFile,
    before: &[(&Path, ShardFile)],
) -> Result<(), ShardError> {
    let Some(shard) = split_of(file) else {
        return Ok(());
    };
    for (first, other) in before {
        let Some(first_shard) = split_of(other) else {
            continue;
        };
        if first_shard.count != shard.count {
            return Err(ShardError::Split {
                folder: folder.to_path_buf(),
                shard,
                first: first.to_path_buf(),
                first_shard,
            });
        }
    }
    Ok(())
}

/// Reads `DIR/shard.json` of each folder and merges them; refuses a folder without a
/// readable shard, shards of different sweeps, and missing or duplicate indices, naming
/// them.
pub fn merge_shards(folders: &[PathBuf]) -> Result<Merged, ShardError> {
    let mut shards: Vec<(&Path, ShardFile)> = Vec::new();
    for folder in folders {
        let path = folder.join(FILE_NAME);
        let text = crate::input::read_to_string(&path).map_err(|source| ShardError::Read {
            path: path.clone(),
            source,
        })?;
        let file: ShardFile =
            serde_json::from_str(&text).map_err(|source| ShardError::NotAShard {
                path: path.clone(),
                source,
            })?;
        if file.format != FORMAT {
            return Err(ShardError::Format {
                path,
                found: file.format,
            });
        }
        if digest(&file.plan) != file.digest {
            return Err(ShardError::Digest {
                path,
                digest: file.digest,
            });
        }
        check_fields(&path, &file)?;
        if let Some((first, other)) = shards.first() {
            if other.digest != file.digest {
                return Err(ShardError::OtherSweep {
                    folder: folder.clone(),
                    first: first.to_path_buf(),
                    digest: file.digest,
                    first_digest: other.digest.clone(),
                });
            }
        }
        refuse_split(folder, &file, &shards)?;
        shards.push((folder, file));
    }
    let Some((_, first)) = shards.first() else {
        return Err(ShardError::NoShards);
    };
    let total = first.combinations;
    let mut slots: Vec<Vec<(&Path, &ShardRow)>> = vec![Vec::new(); total];
    for (folder, file) in &shards {
        for row in &file.rows {
            match slots.get_mut(row.index) {
                Some(slot) => slot.push((folder, row)),
                None => {
                    return Err(ShardError::PastPlan {
                        folder: folder.to_path_buf(),
                        index: row.index,
                        total,
                    })
                }
            }
        }
    }
    let missing: Vec<usize> = (0..total).filter(|&i| slots[i].is_empty()).collect();
    let duplicates: Vec<(usize, Vec<PathBuf>)> = (0..total)
        .filter(|&i| slots[i].len() > 1)
        .map(|i| (i, slots[i].iter().map(|(f, _)| f.to_path_buf()).collect()))
        .collect();
    if !missing.is_empty() || !duplicates.is_empty() {
        return Err(ShardError::Coverage {
            shards: shards.len(),
            total,
            missing,
            duplicates,
        });
    }
    let rows = slots
        .iter()
        .map(|slot| {
            let (folder, row) = slot[0];
            row.row().map_err(|problem| ShardError::Row {
                path: folder.join(FILE_NAME),
                index: row.index,
                problem,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let threads = shards.iter().map(|(_, f)| f.provenance.threads);
    Ok(Merged {
        rows,
        scene: first.scene.clone(),
        t_end: first.t_end,
        window: first.window,
        threads: (
            threads.clone().min().unwrap_or(0),
            threads.max().unwrap_or(0),
        ),
        digest: first.digest.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition() {
        assert_eq!(Shard::parse("1/3"), Ok(Shard { index: 1, count: 3 }));
        for bad in ["3/3", "-1/3", "1", "a/b", "0/0", "1/3/4"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (0..3).map(|index| Shard { index, count: 3 }).collect();
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.holds(i)).count(), 1);
        }
        assert_eq!(shards[2].to_string(), "2/3");
        assert_eq!(digest(""), "cbf29ce484222325");
        assert_ne!(digest("a"), digest("b"));
    }
}
