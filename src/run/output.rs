//! Snapshot output off the step loop's critical path: one write in flight on a thread.
//!
//! The run loop hands each snapshot to [`SnapshotWriter::submit`], which copies the
//! particle state into a buffer of its own and starts a thread that writes it
//! ([`snapshot::write`]: memory map, copy, unmap, fsync, rename). The loop goes on
//! stepping while the file is written, so the fsync's wait for the disk overlaps the
//! next steps; copying the state costs a memory copy (3.6 million particles × 96 bytes
//! take well under a second, far less than the write). At most one write is in flight:
//! the next `submit`, or [`SnapshotWriter::finish`], first waits for it and reports its
//! error. The buffer comes back from the thread, so after the first snapshot nothing is
//! allocated. Atomicity is the writer's own (temporary name, then rename), so a killed
//! run still leaves only complete snapshots.
//!
//! Above [`BACKGROUND_LIMIT`] particles the snapshot is written in the foreground with
//! no copy: there the write is disk-bound and long against the copy it would overlap,
//! and the copy's 96 bytes per particle would take the run past its memory budget of
//! 300 bytes per particle (docs/performance.md).

use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::Instant;

use crate::particles::Particles;
use crate::provenance::Provenance;
use crate::snapshot::{self, SnapshotError, SnapshotMeta};

/// Largest particle count whose snapshots are written from a copy in the background.
pub const BACKGROUND_LIMIT: usize = 1 << 20;

/// What a finished write hands back.
struct Written {
    particles: Particles,
    result: Result<usize, SnapshotError>,
    seconds: f64,
}

/// Writes snapshots on a background thread, one at a time.
#[derive(Default)]
pub struct SnapshotWriter {
    pending: Option<JoinHandle<Written>>,
    spare: Particles,
    /// Wall time of the writes themselves (on the writer thread), in seconds.
    pub write_seconds: f64,
    /// Bytes written by the writes that have finished.
    pub bytes: usize,
    /// Wall time the caller spent in `submit` and `finish`: copying the state and
    /// waiting for the previous write.
    pub wait_seconds: f64,
}

impl SnapshotWriter {
    /// Starts writing `particles` with `meta` to `path` in the background, after the
    /// previous write has finished. The snapshot records the provenance of the caller's
    /// pool, the run's, not the writer thread's.
    pub fn submit(
        &mut self,
        path: PathBuf,
        meta: SnapshotMeta,
        particles: &Particles,
    ) -> Result<(), SnapshotError> {
        let clock = Instant::now();
        self.wait()?;
        let provenance = Provenance::current();
        if particles.len() > BACKGROUND_LIMIT {
            let result = snapshot::write_with_provenance(&path, &meta, &provenance, particles);
            let seconds = clock.elapsed().as_secs_f64();
            self.write_seconds += seconds;
            self.wait_seconds += seconds;
            self.bytes += result?;
            return Ok(());
        }
        let mut copy = std::mem::take(&mut self.spare);
        copy_state(particles, &mut copy);
        self.pending = Some(std::thread::spawn(move || {
            let clock = Instant::now();
            let result = snapshot::write_with_provenance(&path, &meta, &provenance, &copy);
            Written {
                particles: copy,
                result,
                seconds: clock.elapsed().as_secs_f64(),
            }
        }));
        self.wait_seconds += clock.elapsed().as_secs_f64();
        Ok(())
    }

    /// Waits for the write in flight, if any, and reports its result.
    pub fn finish(&mut self) -> Result<(), SnapshotError> {
        let clock = Instant::now();
        let result = self.wait();
        self.wait_seconds += clock.elapsed().as_secs_f64();
        result
    }

    fn wait(&mut self) -> Result<(), SnapshotError> {
        let Some(handle) = self.pending.take() else {
            return Ok(());
        };
        // `snapshot::write` reports every failure as an error; a panic there is a bug
        // and is passed on as one.
        let written = handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        self.spare = written.particles;
        self.write_seconds += written.seconds;
        self.bytes += written.result?;
        Ok(())
    }
}

impl Drop for SnapshotWriter {
    /// A run that stops early (an error) still completes the write it started.
    fn drop(&mut self) {
        if let Some(handle) = self.pending.take() {
            let _ = handle.join();
        }
    }
}

/// Copies every field of `from` into `to`, reusing `to`'s allocations.
fn copy_state(from: &Particles, to: &mut Particles) {
    for (source, target) in from.float_fields().into_iter().zip(to.float_fields_mut()) {
        target.clear();
        target.extend_from_slice(source);
    }
    for (source, target) in [
        (&from.id, &mut to.id),
        (&from.interacting_pairs, &mut to.interacting_pairs),
    ] {
        target.clear();
        target.extend_from_slice(source);
    }
    to.viscosity_alpha.clear();
    to.viscosity_alpha.extend_from_slice(&from.viscosity_alpha);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn background_writes_are_the_direct_ones() {
        let dir = tempfile::tempdir().unwrap();
        let scene = crate::scene::Scene::seed();
        let mut particles = Particles::from_scene(&scene);
        let meta = SnapshotMeta {
            time: 0.5,
            step: 7,
            gamma: scene.gamma,
            length: scene.length,
            scene: scene.to_toml(),
        };
        let mut writer = SnapshotWriter::default();
        writer
            .submit(dir.path().join("a.npy"), meta.clone(), &particles)
            .unwrap();
        // The state may change as soon as submit returns: the copy is written.
        let original = particles.clone();
        particles.velocity.iter_mut().for_each(|v| *v += 1.0);
        writer
            .submit(dir.path().join("b.npy"), meta.clone(), &particles)
            .unwrap();
        writer.finish().unwrap();
        let a = snapshot::read(&dir.path().join("a.npy")).unwrap();
        let b = snapshot::read(&dir.path().join("b.npy")).unwrap();
        assert_eq!(a.particles, original);
        assert_eq!(b.particles, particles);
        assert_eq!(
            writer.bytes,
            2 * snapshot::file_bytes(3600, meta.scene.len(), false)
        );
    }

    #[test]
    fn large_states_are_written_in_the_foreground_without_a_copy() {
        let dir = tempfile::tempdir().unwrap();
        let mut scene = crate::scene::Scene::seed();
        scene.particles = BACKGROUND_LIMIT + 1;
        let particles = Particles::from_scene(&scene);
        let meta = SnapshotMeta {
            time: 0.0,
            step: 0,
            gamma: scene.gamma,
            length: scene.length,
            scene: String::new(),
        };
        let mut writer = SnapshotWriter::default();
        let path = dir.path().join("big.npy");
        writer.submit(path.clone(), meta, &particles).unwrap();
        // Written before submit returns, and no spare copy was made.
        assert!(path.exists());
        assert!(writer.pending.is_none() && writer.spare.is_empty());
        writer.finish().unwrap();
        assert_eq!(snapshot::read(&path).unwrap().particles, particles);
    }

    #[test]
    fn a_failed_write_is_reported() {
        let dir = tempfile::tempdir().unwrap();
        let particles = Particles::from_scene(&crate::scene::Scene::seed());
        let meta = SnapshotMeta {
            time: 0.0,
            step: 0,
            gamma: 1.4,
            length: 1.0,
            scene: String::new(),
        };
        let mut writer = SnapshotWriter::default();
        let path = dir.path().join("no-such-folder").join("a.npy");
        writer.submit(path, meta, &particles).unwrap();
        let err = writer.finish().unwrap_err().to_string();
        assert!(err.contains("no-such-folder"), "{err}");
    }
}
