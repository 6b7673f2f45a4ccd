//! The conservation log: `conservation.csv`, so that drift can be plotted without
//! loading every snapshot.
//!
//! One row per logged step with columns `step, time, dt, kinetic, internal, total,
//! momentum`:
//! $$E_{\rm kin} = \sum_i \tfrac12 m_i v_i^2, \quad E_{\rm int} = \sum_i m_i u_i, \quad
//! E = E_{\rm kin} + E_{\rm int}, \quad p = \sum_i m_i v_i,$$
//! summed sequentially in slot order ([`Particles::totals`]), so the log is bitwise the
//! same on any number of threads. `dt` is the step that led to the row's state (0 on the
//! first row of a run: the state it starts from). Rows are written every `every` steps
//! (steps that are multiples of `every`, and the run's last step), each number in
//! shortest round-trip notation (`{:e}`), formatted into a reused buffer of whole rows
//! (no allocation once it has grown). The buffer goes to the file when it passes
//! 64 KiB (`BUFFER`) and at every [`ConservationLog::flush`]; if a write fails (a full
//! disk), the file is cut back to the last whole row that reached it, so the log on disk
//! never ends in a partial line.
//!
//! A run restarted in a folder that already holds a log keeps the complete rows up to
//! its starting step (a killed run may leave a partial last line) and continues from
//! there, so a killed-and-resumed run leaves the same log as an uninterrupted one.

use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write as _};
use std::path::{Path, PathBuf};

use crate::particles::{Particles, Totals};

/// The log's file name inside the output folder.
pub const FILE_NAME: &str = "conservation.csv";

/// The first line of the log.
pub const HEADER: &str = "step,time,dt,kinetic,internal,total,momentum";

/// A failure to write the log.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {action}: {source}")]
pub struct LogError {
    /// The log file.
    pub path: PathBuf,
    /// What was being done.
    pub action: &'static str,
    /// The I/O error.
    pub source: std::io::Error,
}

/// Bytes of rows held before they go to the file.
const BUFFER: usize = 1 << 16;

/// An open conservation log.
pub struct ConservationLog {
    file: File,
    /// Whole rows not yet written, reused.
    rows: String,
    /// Length of the file's whole rows: where a failed write cuts it back to.
    written: u64,
    path: PathBuf,
    every: u64,
}

impl ConservationLog {
    /// Starts the log of a run in `dir` whose first state is `particles` at `time` after
    /// `step` steps, logging every `every` steps (at least 1). With `resume`, the complete
    /// rows of an existing log up to `step` are kept and the starting row is not
    /// repeated; otherwise any old log is replaced.
    pub fn start(
        dir: &Path,
        every: u64,
        resume: bool,
        step: u64,
        time: f64,
        particles: &Particles,
    ) -> Result<ConservationLog, LogError> {
        let path = dir.join(FILE_NAME);
        let error = |action: &'static str| {
            let path = dir.join(FILE_NAME);
            move |source| LogError {
                path,
                action,
                source,
            }
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(error("open"))?;
        let kept = if resume {
            let mut text = Vec::new();
            file.read_to_end(&mut text).map_err(error("read"))?;
            kept_prefix(&text, step)
        } else {
            0
        };
        file.set_len(kept as u64).map_err(error("truncate"))?;
        file.seek(SeekFrom::End(0)).map_err(error("seek"))?;
        let mut log = ConservationLog {
            file,
            rows: String::with_capacity(BUFFER + 256),
            written: kept as u64,
            path,
            every: every.max(1),
        };
        if kept == 0 {
            log.rows.push_str(HEADER);
            log.rows.push('\n');
            log.record(step, time, 0.0, &particles.totals())?;
        }
        Ok(log)
    }

    /// Whether the state after step `step` gets a row.
    pub fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Appends one row.
    pub fn record(
        &mut self,
        step: u64,
        time: f64,
        dt: f64,
        totals: &Totals,
    ) -> Result<(), LogError> {
        let numbers = [
            time,
            dt,
            totals.kinetic_energy,
            totals.internal_energy,
            totals.energy(),
            totals.momentum,
        ];
        // Writing to a String cannot fail.
        let _ = write!(self.rows, "{step}");
        for number in numbers {
            let _ = write!(self.rows, ",{number:e}");
        }
        self.rows.push('\n');
        if self.rows.len() >= BUFFER {
            self.flush()?;
        }
        Ok(())
    }

    /// Hands the buffered rows to the operating system (done before every snapshot, so
    /// a snapshot on disk always has its rows on disk too). On a failed write (a full
    /// disk) the file is cut back to the last whole row that reached it before the
    /// error is returned.
    pub fn flush(&mut self) -> Result<(), LogError> {
        let bytes = self.rows.as_bytes();
        let mut sent = 0;
        while sent < bytes.len() {
            match self.file.write(&bytes[sent..]) {
                Ok(0) => {
                    let source = std::io::Error::from(std::io::ErrorKind::WriteZero);
                    return Err(self.cut_back(sent, source));
                }
                Ok(n) => sent += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(source) => return Err(self.cut_back(sent, source)),
            }
        }
        self.written += bytes.len() as u64;
        self.rows.clear();
        Ok(())
    }

    /// After `sent` bytes of the buffer reached the file and a write failed with
    /// `source`: the file cut back to its last whole row, the buffer emptied.
    fn cut_back(&mut self, sent: usize, source: std::io::Error) -> LogError {
        let whole = self.rows.as_bytes()[..sent]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |last| last + 1);
        self.written += whole as u64;
        // Best effort: the write's error is the one to report.
        let _ = self.file.set_len(self.written);
        let _ = self.file.seek(SeekFrom::Start(self.written));
        self.rows.clear();
        self.error("write", source)
    }

    fn error(&self, action: &'static str, source: std::io::Error) -> LogError {
        LogError {
            path: self.path.clone(),
            action,
            source,
        }
    }
}

/// Length of the leading part of an old log to keep when resuming at `step`: the header
/// and the complete, well-formed rows with a step up to `step`; 0 if the header differs.
fn kept_prefix(text: &[u8], step: u64) -> usize {
    let header = format!("{HEADER}\n");
    if !text.starts_with(header.as_bytes()) {
        return 0;
    }
    let mut kept = header.len();
    for line in text[kept..].split_inclusive(|&b| b == b'\n') {
        let complete = line.ends_with(b"\n");
        let row_step = std::str::from_utf8(line)
            .ok()
            .and_then(|row| row.split(',').next())
            .and_then(|s| s.parse::<u64>().ok());
        match row_step {
            Some(s) if complete && s <= step && line.split(|&b| b == b',').count() == 7 => {
                kept += line.len();
            }
            _ => break,
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resuming_keeps_complete_rows_up_to_the_step() {
        let text = format!("{HEADER}\n0,0e0,0e0,1e0,2e0,3e0,0e0\n1,1e-3,1e-3,1e0,2e0,3e0,0e0\n2,2e-3,1e-3,1e0,2e0,3e0,0e0\n3,3e-3,1e");
        let bytes = text.as_bytes();
        let upto = |line: usize| {
            text.split_inclusive('\n')
                .take(line)
                .map(str::len)
                .sum::<usize>()
        };
        assert_eq!(kept_prefix(bytes, 1), upto(3));
        assert_eq!(kept_prefix(bytes, 2), upto(4));
        // The partial last row (a killed run) is dropped even when its step is wanted.
        assert_eq!(kept_prefix(bytes, 3), upto(4));
        assert_eq!(kept_prefix(b"time,energy\n0,1\n", 5), 0);
        assert_eq!(kept_prefix(b"", 5), 0);
    }

    /// Rows as the csv crate's reader parses them: seven fields each, the header first.
    #[test]
    fn rows_are_seven_plain_fields() {
        let dir = tempfile::tempdir().unwrap();
        let particles = Particles::from_scene(&crate::scene::Scene::seed());
        let mut log = ConservationLog::start(dir.path(), 1, false, 0, 0.0, &particles).unwrap();
        log.record(1, 1e-3, 1e-3, &particles.totals()).unwrap();
        log.flush().unwrap();
        let text = std::fs::read_to_string(dir.path().join(FILE_NAME)).unwrap();
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        assert_eq!(reader.headers().unwrap().len(), 7);
        let rows: Vec<_> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[1][0], "1");
        assert_eq!(rows[1][1].parse::<f64>().unwrap(), 1e-3);
        assert!(rows.iter().all(|row| row.len() == 7));
    }

    #[test]
    fn log_is_resumed_where_the_snapshot_was_taken() {
        let dir = tempfile::tempdir().unwrap();
        let particles = Particles::from_scene(&crate::scene::Scene::seed());
        let totals = particles.totals();
        let mut log = ConservationLog::start(dir.path(), 1, false, 0, 0.0, &particles).unwrap();
        for step in 1..=4 {
            log.record(step, step as f64, 1.0, &totals).unwrap();
        }
        log.flush().unwrap();
        drop(log);
        let full = std::fs::read_to_string(dir.path().join(FILE_NAME)).unwrap();
        let mut log = ConservationLog::start(dir.path(), 1, true, 2, 2.0, &particles).unwrap();
        for step in 3..=4 {
            log.record(step, step as f64, 1.0, &totals).unwrap();
        }
        log.flush().unwrap();
        let resumed = std::fs::read_to_string(dir.path().join(FILE_NAME)).unwrap();
        assert_eq!(resumed, full);
        assert_eq!(full.lines().count(), 6);
        assert_eq!(full.lines().next(), Some(HEADER));
    }
}
