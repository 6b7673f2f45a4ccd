//! Validation: [`Scene::validate`](super::Scene::validate) checks every value of a
//! scene before a run starts; the error names the key, the value and the valid range
//! (a name longer than [`MAX_NAME_BYTES`] is shown by its start and length).

use super::error::{invalid, SceneError};
use super::settings::{
    SmoothingKind, ETA_MAX, ETA_MIN, SMOOTHING_TOLERANCE_MAX, SMOOTHING_TOLERANCE_MIN,
};
use super::{Scene, MAX_SNAPSHOTS};

pub(super) fn positive(key: &str, value: f64) -> Result<(), SceneError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(key, value, "must be finite and > 0"))
    }
}

fn non_negative(key: &str, value: f64) -> Result<(), SceneError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(key, value, "must be finite and >= 0"))
    }
}

/// The longest scene name, in bytes: it names a folder (at most 255 bytes on Linux file
/// systems) and is written into every snapshot and message.
pub const MAX_NAME_BYTES: usize = 255;

/// `l1_window`: an array of exactly two numbers (serde would take the first two of a
/// longer one).
pub(super) fn two_numbers<'de, D>(deserializer: D) -> Result<Option<[f64; 2]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::Deserialize;
    let numbers = Vec::<f64>::deserialize(deserializer)?;
    match numbers[..] {
        [lower, upper] => Ok(Some([lower, upper])),
        _ => Err(serde::de::Error::custom(format!(
            "l1_window = {numbers:?}: must be two numbers [A, B], not {}",
            numbers.len()
        ))),
    }
}

/// A long name as its first characters and its length, for an error message.
fn shortened(name: &str) -> String {
    let head: String = name.chars().take(32).collect();
    format!("{head:?}... ({} bytes)", name.len())
}

impl Scene {
    /// Checks every value; the error names the key, the value and the valid range.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.name.len() > MAX_NAME_BYTES {
            return Err(invalid(
                "name",
                shortened(&self.name),
                &format!("at most {MAX_NAME_BYTES} bytes"),
            ));
        }
        if self.name.trim().is_empty()
            || self.name.bytes().all(|b| b == b'.')
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(invalid(
                "name",
                format!("{:?}", self.name),
                "non-empty, letters, digits, `-`, `_` or `.`, not only dots (it names a folder)",
            ));
        }
        positive("length", self.length)?;
        if !(self.interface_phase >= 0.0 && self.interface_phase < 1.0) {
            return Err(invalid(
                "interface_phase",
                self.interface_phase,
                "must be in [0, 1) (a fraction of a particle's cell)",
            ));
        }
        if !(self.gamma > 1.0 && self.gamma.is_finite()) {
            return Err(invalid("gamma", self.gamma, "must be finite and > 1"));
        }
        positive("t_end", self.t_end)?;
        positive("snapshot_every", self.snapshot_every)?;
        if let Some([lower, upper]) = self.l1_window {
            if !(lower.is_finite()
                && upper.is_finite()
                && lower < upper
                && lower < self.length
                && upper > 0.0)
            {
                return Err(invalid(
                    "l1_window",
                    format!("[{lower}, {upper}]"),
                    &format!(
                        "must be finite [A, B] with A < B overlapping (0, length = {})",
                        self.length
                    ),
                ));
            }
        }
        // Both are finite and positive here, so the ratio is a number (perhaps inf).
        // With the tolerance of the run loop, which merges a snapshot within 1e-9 t_end
        // of t_end into the last one: t_end / 1e5 itself gives 1e5 snapshots.
        if self.t_end / self.snapshot_every > MAX_SNAPSHOTS * (1.0 + 1e-9) {
            return Err(invalid(
                "snapshot_every",
                self.snapshot_every,
                &format!(
                    "must be >= t_end / {MAX_SNAPSHOTS} = {:e} (at most {MAX_SNAPSHOTS} snapshots)",
                    self.t_end / MAX_SNAPSHOTS
                ),
            ));
        }
        // TOML integers are signed 64-bit: a larger limit could not be recorded.
        if self.max_steps == 0 || self.max_steps > i64::MAX as u64 {
            return Err(invalid(
                "max_steps",
                self.max_steps,
                &format!("must be in [1, {}]", i64::MAX),
            ));
        }
        if !(self.time_step_floor >= 0.0 && self.time_step_floor < 1.0) {
            return Err(invalid(
                "time_step_floor",
                self.time_step_floor,
                "must be in [0, 1) (a fraction of t_end)",
            ));
        }
        let sph = &self.sph;
        if sph.smoothing == SmoothingKind::Neighbors {
            if sph.neighbors < 2 {
                return Err(invalid("sph.neighbors", sph.neighbors, "must be >= 2"));
            }
            // Each particle looks at most k places to either side in position order; the
            // two sides must not overlap on the periodic ring.
            let min_particles = 2 * sph.neighbors + 1;
            // With `initial`, N is known once the file is read (`Scene::load`).
            if self.particles < min_particles && !(self.initial.is_some() && self.particles == 0) {
                return Err(invalid(
                    "particles",
                    self.particles,
                    &format!(
                        "must be >= 2 * sph.neighbors + 1 = {min_particles} on a periodic tube"
                    ),
                ));
            }
        }
        self.validate_profile()?;
        if u32::try_from(self.particles).is_err() {
            return Err(invalid("particles", self.particles, "must be < 2^32"));
        }
        non_negative("sph.alpha", sph.alpha)?;
        non_negative("sph.beta", sph.beta)?;
        positive("sph.epsilon", sph.epsilon)?;
        non_negative("sph.alpha_min", sph.alpha_min)?;
        positive("sph.alpha_max", sph.alpha_max)?;
        if sph.alpha_min > sph.alpha_max {
            return Err(invalid(
                "sph.alpha_min",
                sph.alpha_min,
                &format!("must be <= sph.alpha_max = {}", sph.alpha_max),
            ));
        }
        positive("sph.alpha_decay", sph.alpha_decay)?;
        non_negative("sph.alpha_u", sph.alpha_u)?;
        if !(sph.eta >= ETA_MIN && sph.eta <= ETA_MAX) {
            return Err(invalid(
                "sph.eta",
                sph.eta,
                &format!("must be in [{ETA_MIN}, {ETA_MAX}]"),
            ));
        }
        let (lowest, highest) = (SMOOTHING_TOLERANCE_MIN, SMOOTHING_TOLERANCE_MAX);
        if !(sph.smoothing_tolerance >= lowest && sph.smoothing_tolerance <= highest) {
            return Err(invalid(
                "sph.smoothing_tolerance",
                sph.smoothing_tolerance,
                &format!("must be in [{lowest:e}, {highest:e}]"),
            ));
        }
        non_negative("sph.reconstruction_eta_crit", sph.reconstruction_eta_crit)?;
        positive("sph.reconstruction_eta_fold", sph.reconstruction_eta_fold)?;
        if !(sph.cfl > 0.0 && sph.cfl <= 1.0) {
            return Err(invalid("sph.cfl", sph.cfl, "must be in (0, 1]"));
        }
        for (key, value) in [
            ("sph.energy_cfl", sph.energy_cfl),
            ("sph.force_cfl", sph.force_cfl),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(invalid(key, value, "must be in [0, 1] (0 turns it off)"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smoothing_tolerance_is_checked_and_written_with_its_default() {
        let seed = Scene::seed().to_toml();
        assert!(
            seed.lines()
                .any(|l| l.starts_with("smoothing_tolerance = ")),
            "{seed}"
        );
        let tight = Scene::seed()
            .with_overrides(&["sph.smoothing_tolerance=1e-13"])
            .unwrap();
        assert_eq!(tight.sph.smoothing_tolerance, 1e-13);
        assert_eq!(Scene::from_toml(&tight.to_toml(), "t").unwrap(), tight);
        for bad in ["1e-15", "1e-3", "0", "-1e-10", "nan"] {
            match Scene::seed().with_overrides(&[format!("sph.smoothing_tolerance={bad}")]) {
                Err(SceneError::Invalid { key, expected, .. }) => {
                    assert_eq!(key, "sph.smoothing_tolerance");
                    assert!(expected.contains("[1e-14, 1e-4]"), "{expected}");
                }
                other => panic!("{bad}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_long_name_is_refused_with_a_short_message() {
        let mut scene = Scene::seed();
        scene.name = "a".repeat(MAX_NAME_BYTES);
        assert!(scene.validate().is_ok());
        scene.name = "b".repeat(100 * 1024 * 1024);
        let message = scene.validate().unwrap_err().to_string();
        assert!(
            message.contains("`name` = \"bbbb")
                && message.contains("... (104857600 bytes)")
                && message.contains("at most 255 bytes"),
            "{message}"
        );
        assert!(message.len() < 200, "{message}");
    }

    #[test]
    fn bad_reconstruction_settings_are_refused_naming_the_key() {
        for (key, value, expected) in [
            ("sph.reconstruction", "\"van-ler\"", "reconstruction"),
            (
                "sph.reconstruction_eta_crit",
                "-0.5",
                "sph.reconstruction_eta_crit",
            ),
            (
                "sph.reconstruction_eta_crit",
                "nan",
                "sph.reconstruction_eta_crit",
            ),
            (
                "sph.reconstruction_eta_fold",
                "0",
                "sph.reconstruction_eta_fold",
            ),
            (
                "sph.conductivity_signal",
                "\"speed\"",
                "conductivity_signal",
            ),
        ] {
            let message = Scene::seed()
                .with_overrides(&[format!("{key}={value}")])
                .and_then(|scene| scene.validate())
                .unwrap_err()
                .to_string();
            assert!(message.contains(expected), "{key} = {value}: {message}");
        }
        let scene = Scene::seed()
            .with_overrides(&["sph.reconstruction=minmod", "sph.reconstruction_eta_crit=1"])
            .unwrap();
        assert!(scene.validate().is_ok());
        assert_eq!(
            scene.sph.reconstruction,
            crate::scene::ReconstructionKind::Minmod
        );
    }
}
