//! sph1d: fast, data-oriented, parallel 1D Smoothed Particle Hydrodynamics.
//!
//! Dependencies point one way. The layers, bottom first: a module imports only from
//! modules of its own layer or the layers before it, and no modules import each other
//! in a cycle (`tests/layers.rs` reads `src/` and fails on any import that points up):
//!
//! 1. [`lanes`], [`gas`], [`scheme`], [`npy`], [`atomic`], [`input`], [`fnv`],
//!    [`provenance`] and [`progress`]: the SIMD lane type the loops are generic over, the
//!    ideal gas and its uniform states, the scheme's choices the scene names and the
//!    engine implements, the NPY format, the atomic write of every output file, the
//!    opening of every input file, the digest, what made an output, and progress bars;
//! 2. [`particles`]: the structure of arrays;
//! 3. [`scene`]: the TOML description of a problem, its keys and checks;
//! 4. [`sph`]: the physics engine: [`sph::neighbors`] and smoothing lengths (or
//!    [`sph::smoothing`]: $h = \eta m/\rho$) → density ([`sph::hydro`]) and the equation
//!    of state ([`gas`]) → forces ([`sph::hydro`], [`sph::dissipation`]);
//! 5. [`exact`]: the exact Riemann solution ([`exact::riemann`]), the sound wave, a
//!    scene's exact solution ([`exact::solution`]) and the error norms against it or a
//!    reference run ([`exact::diagnostics`]);
//! 6. [`initial`]: a scene's particles (or cells) at $t = 0$: two states, regions, a
//!    wave, a smoothed start, or a numpy file;
//! 7. [`finite_volume`]: a second-order finite-volume solution of a scene's Euler
//!    problem, the reference for scenes without an exact solution;
//! 8. [`step`]: the kick-drift-kick integrator ([`step::Simulation`]) and its stability
//!    checks ([`step::stability`]);
//! 9. [`snapshot`]: the snapshot files;
//! 10. [`run`]: the run loop, writing snapshots ([`run::output`]), the conservation log
//!     ([`run::conservation`]) and summaries; [`run::restart`] continues a run from a
//!     snapshot;
//! 11. [`plot`]: PNG figures of profiles, sweeps and power laws;
//! 12. [`study`]: sweeps and their analyses, shards, and the scaling measurement;
//! 13. [`cli`]: the command line, with the `exact`, `compare`, `reference` and `plot`
//!     subcommands ([`cli::postprocess`]), `sweep` ([`cli::sweep`]) and `scaling`;
//! 14. [`testing`]: what only tests and benches use.
//!
//! The crate root holds what every layer may use: [`counted`], [`Shortest`],
//! [`whole_number`], [`did_you_mean`], [`message_of`], [`PAR_MIN_LEN`] and the
//! [`note!`] macro ([`note()`]); [`say!`] prints through [`cli`], so only the
//! command line uses it.
//!
//! Every item has one public path, the one its folder shows (`sph1d::sph::kernel`,
//! `sph1d::step::Simulation`).
#![deny(missing_docs)]

pub mod atomic;
pub mod cli;
pub mod exact;
pub mod finite_volume;
pub mod fnv;
pub mod gas;
pub mod initial;
pub mod input;
pub mod lanes;
pub mod npy;
pub mod particles;
pub mod plot;
pub mod progress;
pub mod provenance;
pub mod run;
pub mod scene;
pub mod scheme;
pub mod snapshot;
pub mod sph;
pub mod step;
pub mod study;
pub mod testing;

/// Smallest number of particles a rayon task handles in the per-particle loops: enough
/// work to amortise the task's cost, small enough to balance two cores at N = 3600.
pub const PAR_MIN_LEN: usize = 512;

/// `count` and `noun`, plural unless the count is 1, for messages: "1 thread",
/// "2 threads", "0 runs", "1 byte".
pub fn counted(count: impl std::fmt::Display, noun: &str) -> String {
    let count = count.to_string();
    match count.as_str() {
        "1" => format!("1 {noun}"),
        _ => format!("{count} {noun}s"),
    }
}

/// A number in shortest form, for messages and names: the shorter of Rust's plain and
/// scientific round-trip notations, the plain one on a tie (`0.1`, `1500`, `1e-15`,
/// `1e300`, `5e-324`), so that no number is printed as hundreds of digits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shortest(pub f64);

impl std::fmt::Display for Shortest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let plain = self.0.to_string();
        let scientific = format!("{:e}", self.0);
        match scientific.len() < plain.len() {
            true => f.write_str(&scientific),
            false => f.write_str(&plain),
        }
    }
}

/// The exact whole number that `text` writes, in plain or scientific notation (`10000`,
/// `1e4`, `1.5e3`, `-2`); `None` for anything else (`1.5`, `1e-3`, `1e400`, `ten`).
/// Decimal digits are taken as written, never through a float, so `1e18` is exact.
pub fn whole_number(text: &str) -> Option<i128> {
    let text = text.trim();
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()?),
        None => (text, 0),
    };
    let (negative, digits) = match mantissa.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, mantissa.strip_prefix('+').unwrap_or(mantissa)),
    };
    let (whole, fraction) = digits.split_once('.').unwrap_or((digits, ""));
    let all = format!("{whole}{fraction}");
    if all.is_empty() || !all.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    // The value is all * 10^shift.
    let shift = i64::from(exponent) - fraction.len() as i64;
    let significant = all.trim_end_matches('0');
    let zeros = (all.len() - significant.len()) as i64;
    if shift + zeros < 0 {
        return None;
    }
    let mut value: i128 = match significant {
        "" => 0,
        digits => digits.parse().ok()?,
    };
    // Past 10^40 a nonzero value has overflowed i128 already.
    for _ in 0..(shift + zeros).min(40) {
        value = value.checked_mul(10)?;
    }
    Some(if negative { -value } else { value })
}

/// The Damerau-Levenshtein distance between `a` and `b` (adjacent transpositions count
/// one edit), in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (rows[i - 1][j] + 1)
                .min(rows[i][j - 1] + 1)
                .min(rows[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = best;
        }
    }
    rows[a.len()][b.len()]
}

/// The candidates `word` was probably meant to be, for a "did you mean": those it
/// begins (`wendland` of `wendland-c2`), or those that end in `.WORD` (`kernel` of
/// `sph.kernel`), else the nearest within about a third of its length in edits
/// (`sod-mached` of `sod-matched`). Empty when none is close.
pub fn did_you_mean<'a>(word: &str, candidates: &[&'a str]) -> Vec<&'a str> {
    let word = word.to_lowercase();
    let extending: Vec<&str> = candidates
        .iter()
        .copied()
        .filter(|c| word.len() >= 3 && c.starts_with(&word) || c.ends_with(&format!(".{word}")))
        .collect();
    if !extending.is_empty() {
        return extending;
    }
    let limit = (word.chars().count() / 3).max(1);
    let distances: Vec<usize> = candidates.iter().map(|c| edit_distance(&word, c)).collect();
    let best = distances.iter().copied().min().unwrap_or(usize::MAX);
    candidates
        .iter()
        .zip(&distances)
        .filter(|&(_, &d)| d == best && d <= limit)
        .map(|(c, _)| *c)
        .collect()
}

/// "; did you mean `A`?" (or "`A` or `B`") for the [`did_you_mean`] candidates of
/// `word`, or nothing.
pub fn did_you_mean_text(word: &str, candidates: &[&str]) -> String {
    let close: Vec<String> = did_you_mean(word, candidates)
        .iter()
        .map(|c| format!("`{c}`"))
        .collect();
    match close.len() {
        0 => String::new(),
        n => format!(
            "; did you mean {}?",
            match n {
                1 => close[0].clone(),
                _ => format!("{} or {}", close[..n - 1].join(", "), close[n - 1]),
            }
        ),
    }
}

/// The message of an error and its causes, `: `-separated, each cause once: a cause
/// whose text the message already shows (quoting aside) is not repeated, nor the name
/// of a file the message already names that a cause starts with (`FILE: ...`). What the
/// command line prints for an error, and a sweep's `error` column.
pub fn message_of(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = String::new();
    let mut next = Some(error);
    while let Some(cause) = next {
        next = cause.source();
        let part = cause.to_string();
        let shown = text.replace('`', "");
        if shown.contains(&part.replace('`', "")) {
            continue;
        }
        // A cause that starts by naming a file the message already names: its rest.
        let part = match part.split_once(": ") {
            Some((name, rest))
                if !name.contains(' ')
                    && name.contains(['/', '.'])
                    && shown.contains(name.trim_matches('`')) =>
            {
                rest.to_string()
            }
            _ => part,
        };
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// Prints a line of results on stdout ([`cli::say`]): a closed pipe (`sph1d ... |
/// head`) is ignored instead of panicking as `println!` does, and any other failure (a
/// full disk) makes the command end with exit 1 once it is done.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::say(format_args!($($arg)*))
    };
}

/// Prints a line of status, progress or warning on stderr (`wrote FILE`, `[3/8] N =
/// ...`, an error message) through [`note()`]: `eprintln!` panics on a stderr that is a
/// full disk (`2>/dev/full`), which would replace the exit code the command earned by
/// 101.
#[macro_export]
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::note(format_args!($($arg)*))
    };
}

/// The first failure to write a line to standard error ([`note()`]).
static STDERR_FAILURE: std::sync::Mutex<Option<std::io::Error>> = std::sync::Mutex::new(None);

/// Writes one line to standard error (the [`note!`] macro) without ever panicking. A
/// closed pipe is ignored; any other failure (a full disk) is kept, and
/// [`stderr_failure`] hands it to the command line, which ends a command that
/// otherwise succeeded with exit 1: its messages were lost.
pub fn note(line: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut stderr = std::io::stderr().lock();
    let written = stderr
        .write_fmt(line)
        .and_then(|()| stderr.write_all(b"\n"))
        .and_then(|()| stderr.flush());
    if let Err(error) = written {
        if error.kind() != std::io::ErrorKind::BrokenPipe {
            if let Ok(mut first) = STDERR_FAILURE.lock() {
                first.get_or_insert(error);
            }
        }
    }
}

/// The first failure of [`note()`] to write standard error, if any (taken once).
pub fn stderr_failure() -> Option<std::io::Error> {
    STDERR_FAILURE
        .lock()
        .ok()
        .and_then(|mut first| first.take())
}
