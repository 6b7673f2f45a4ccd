//! The initial state of a scene, in one of four forms: two uniform states (`interface`,
//! `[left]`, `[right]`), a list of uniform `[[region]]`s, a sound wave (`[wave]`), or
//! the particles of an NPY file (`initial`). [`Scene::profile`] says which, once the
//! scene is valid; the checks of each form are here too.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::{invalid, SceneError};
use super::validate::positive;
use super::Scene;
use crate::gas::FluidState;

/// One uniform state on $[a, b)$: a `[[region]]` table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Start $a$ of the region.
    pub from: f64,
    /// End $b$ of the region.
    pub to: f64,
    /// Density $\rho$.
    pub density: f64,
    /// Velocity $v$.
    pub velocity: f64,
    /// Pressure $P$.
    pub pressure: f64,
}

impl Region {
    /// The region's state.
    pub fn state(&self) -> FluidState {
        FluidState::new(self.density, self.velocity, self.pressure)
    }
}

fn default_wavelengths() -> u32 {
    1
}

/// A right-moving sound wave on a uniform background: the `[wave]` table
/// ([`crate::exact::wave`] gives its profile and exact solution).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoundWave {
    /// Background density $\rho_0$.
    pub density: f64,
    /// Background pressure $P_0$.
    pub pressure: f64,
    /// Background velocity $v_0$.
    #[serde(default)]
    pub velocity: f64,
    /// Relative density amplitude $A$: $\rho = \rho_0 (1 + A \sin kx)$.
    pub amplitude: f64,
    /// Whole wavelengths $n$ in the tube: $\lambda = L/n$.
    #[serde(default = "default_wavelengths")]
    pub wavelengths: u32,
}

impl SoundWave {
    /// The background state.
    pub fn background(&self) -> FluidState {
        FluidState::new(self.density, self.velocity, self.pressure)
    }
}

/// The initial state of a valid scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile<'a> {
    /// `left` on $[0, x_0)$, `right` on $[x_0, L)$.
    TwoStates {
        /// $x_0$.
        interface: f64,
        /// The state on $[0, x_0)$.
        left: FluidState,
        /// The state on $[x_0, L)$.
        right: FluidState,
    },
    /// Uniform regions covering $[0, L)$ in order.
    Regions(&'a [Region]),
    /// A sound wave.
    Wave(SoundWave),
    /// The particles of an NPY file.
    File(&'a Path),
}

/// The narrowest smoothed start, in left spacings: a narrower one is the sharp start
/// to within $10^{-6}$ of a cell, with a support radius closing on the round-off of
/// the positions.
pub const INTERFACE_WIDTH_MIN: f64 = 1e-6;

/// Most wavelengths a tube may hold: each needs particles to resolve it.
pub const PARTICLES_PER_WAVELENGTH: usize = 8;

impl Scene {
    /// The initial state the scene gives. Valid scenes have exactly one form;
    /// [`Scene::validate`] checks this first, so other code may rely on it.
    pub fn profile(&self) -> Profile<'_> {
        if let Some(path) = &self.initial {
            Profile::File(Path::new(path))
        } else if let Some(wave) = self.wave {
            Profile::Wave(wave)
        } else if !self.region.is_empty() {
            Profile::Regions(&self.region)
        } else {
            Profile::TwoStates {
                interface: self.interface.unwrap_or(f64::NAN),
                left: self
                    .left
                    .unwrap_or(FluidState::new(f64::NAN, 0.0, f64::NAN)),
                right: self
                    .right
                    .unwrap_or(FluidState::new(f64::NAN, 0.0, f64::NAN)),
            }
        }
    }

    /// The two states of a two-state scene, `(x0, left, right)`; `None` for the other
    /// forms.
    pub fn two_states(&self) -> Option<(f64, FluidState, FluidState)> {
        match self.profile() {
            Profile::TwoStates {
                interface,
                left,
                right,
            } => Some((interface, left, right)),
            _ => None,
        }
    }

    /// The uniform regions of a two-state or region scene, in order ($[0, x_0)$ and
    /// $[x_0, L)$ for two states); empty for a wave or a file.
    pub fn regions(&self) -> Vec<Region> {
        let region = |from: f64, to: f64, s: FluidState| Region {
            from,
            to,
            density: s.density,
            velocity: s.velocity,
            pressure: s.pressure,
        };
        match self.profile() {
            Profile::TwoStates {
                interface,
                left,
                right,
            } => vec![
                region(0.0, interface, left),
                region(interface, self.length, right),
            ],
            Profile::Regions(regions) => regions.to_vec(),
            Profile::Wave(_) | Profile::File(_) => Vec::new(),
        }
    }

    /// Exactly one form of initial state, and its values.
    pub(super) fn validate_profile(&self) -> Result<(), SceneError> {
        let two = self.interface.is_some() || self.left.is_some() || self.right.is_some();
        let forms: Vec<&str> = [
            (two, "interface/[left]/[right]"),
            (!self.region.is_empty(), "[[region]]"),
            (self.wave.is_some(), "[wave]"),
            (self.initial.is_some(), "initial"),
        ]
        .iter()
        .filter(|(given, _)| *given)
        .map(|(_, name)| *name)
        .collect();
        let expected = "exactly one initial state: interface with [left] and [right], \
                        [[region]] tables, a [wave] table, or initial = \"FILE.npy\"";
        match forms[..] {
            [_] => {}
            [] => return Err(invalid("scene", "no initial state", expected)),
            _ => return Err(invalid("scene", forms.join(" and "), expected)),
        }
        if self.interface_phase != 0.0 && (self.wave.is_some() || self.initial.is_some()) {
            return Err(invalid(
                "interface_phase",
                self.interface_phase,
                "applies to scenes with interfaces (two states or regions), not a wave or a file",
            ));
        }
        if self.interface_width != 0.0 && !two {
            return Err(invalid(
                "interface_width",
                self.interface_width,
                "applies to two-state scenes (interface with [left] and [right]), \
                 not [[region]] tables, a [wave] or a file",
            ));
        }
        if self.initial.is_none() && self.particles == 0 {
            return Err(invalid(
                "particles",
                0,
                "required (>= 1), except with initial",
            ));
        }
        if two {
            self.validate_two_states()
        } else if let Some(wave) = &self.wave {
            self.validate_wave(wave)
        } else if let Some(path) = &self.initial {
            if path.trim().is_empty() {
                return Err(invalid("initial", "\"\"", "a path to an NPY file"));
            }
            Ok(())
        } else {
            self.validate_regions()
        }
    }

    fn validate_two_states(&self) -> Result<(), SceneError> {
        let missing = |key: &str| {
            invalid(
                key,
                "missing",
                "required with interface, [left] and [right]",
            )
        };
        let interface = self.interface.ok_or_else(|| missing("interface"))?;
        let left = self.left.ok_or_else(|| missing("left"))?;
        let right = self.right.ok_or_else(|| missing("right"))?;
        if !(interface > 0.0 && interface < self.length) {
            return Err(invalid(
                "interface",
                interface,
                &format!("must lie strictly inside (0, length = {})", self.length),
            ));
        }
        check_state("left", &left)?;
        check_state("right", &right)?;
        let (left, right) = self.part_counts();
        if left == 0 || right == 0 {
            return Err(invalid(
                "particles",
                self.particles,
                &format!("too few to put a particle on both sides (split {left} | {right})"),
            ));
        }
        self.validate_interface_width()
    }

    /// The support radius $R = w\,\Delta x_L$ of each smoothed jump of a two-state
    /// scene (`interface_width` $w$ in left spacings; 0 for a sharp start).
    pub fn interface_radius(&self) -> f64 {
        self.interface_width * self.part_spacings().0
    }

    /// `interface_width`: 0, or wide enough to resolve and narrow enough that the jump
    /// at $x_0$ and the one at $0 \equiv L$, each $\pm R$, neither overlap nor reach
    /// the other interface: $2R \le \min(x_0, L - x_0)$.
    fn validate_interface_width(&self) -> Result<(), SceneError> {
        let width = self.interface_width;
        if width == 0.0 {
            return Ok(());
        }
        let interface = self.interface.unwrap_or(f64::NAN);
        let spacing = self.part_spacings().0;
        let widest = interface.min(self.length - interface) / (2.0 * spacing);
        if !(width >= INTERFACE_WIDTH_MIN && width <= widest) {
            return Err(invalid(
                "interface_width",
                width,
                &format!(
                    "must be 0 (a sharp start) or in [{INTERFACE_WIDTH_MIN:e}, {widest}]: in left \
                     spacings of {spacing:e}, the jumps at interface and at 0 = length span \
                     ± interface_width spacings each and must not overlap"
                ),
            ));
        }
        Ok(())
    }

    fn validate_regions(&self) -> Result<(), SceneError> {
        let regions = &self.region;
        let mut end = 0.0;
        // Regions are numbered from 1 in messages, as `--set region.N.KEY` takes them.
        for (j, region) in regions.iter().enumerate() {
            let key = |field: &str| format!("region.{}.{field}", j + 1);
            if region.from != end {
                let want = if j == 0 {
                    "must be 0: the regions cover [0, length) in order".to_string()
                } else {
                    format!("must equal region.{j}.to = {end}: the regions touch")
                };
                return Err(invalid(&key("from"), region.from, &want));
            }
            if !(region.to > region.from && region.to <= self.length) {
                return Err(invalid(
                    &key("to"),
                    region.to,
                    &format!(
                        "must lie in (from = {}, length = {}]",
                        region.from, self.length
                    ),
                ));
            }
            check_state(&format!("region.{}", j + 1), &region.state())?;
            end = region.to;
        }
        if end != self.length {
            let last = regions.len();
            return Err(invalid(
                &format!("region.{last}.to"),
                end,
                &format!(
                    "must equal length = {}: the regions cover the tube",
                    self.length
                ),
            ));
        }
        // Each region holds at least one particle's share of the placement coordinate.
        let share = |r: &Region| match self.placement {
            super::Placement::EqualMass => r.density * (r.to - r.from),
            super::Placement::EqualSpacing => r.to - r.from,
        };
        let total: f64 = regions.iter().map(share).sum();
        if let Some(j) = regions
            .iter()
            .position(|r| share(r) * (self.particles as f64) < total)
        {
            return Err(invalid(
                "particles",
                self.particles,
                &format!("too few to put a particle in region.{}", j + 1),
            ));
        }
        Ok(())
    }

    fn validate_wave(&self, wave: &SoundWave) -> Result<(), SceneError> {
        check_state("wave", &wave.background())?;
        if !(wave.amplitude > 0.0 && wave.amplitude < 1.0) {
            return Err(invalid(
                "wave.amplitude",
                wave.amplitude,
                "must be in (0, 1) (relative to wave.density)",
            ));
        }
        let most = (self.particles / PARTICLES_PER_WAVELENGTH).max(1);
        if wave.wavelengths == 0 || wave.wavelengths as usize > most {
            return Err(invalid(
                "wave.wavelengths",
                wave.wavelengths,
                &format!(
                    "must be in [1, particles / {PARTICLES_PER_WAVELENGTH} = {most}] \
                     (whole wavelengths in the tube)"
                ),
            ));
        }
        Ok(())
    }
}

/// A state's density and pressure positive, its velocity finite; keys `{table}.density`.
fn check_state(table: &str, state: &FluidState) -> Result<(), SceneError> {
    positive(&format!("{table}.density"), state.density)?;
    positive(&format!("{table}.pressure"), state.pressure)?;
    if !state.velocity.is_finite() {
        return Err(invalid(
            &format!("{table}.velocity"),
            state.velocity,
            "must be finite",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const REGIONS: &str = r#"name = "three"
length = 1.0
particles = 300
t_end = 0.01
snapshot_every = 0.01
[[region]]
from = 0.0
to = 0.1
density = 1.0
velocity = 0.0
pressure = 1000.0
[[region]]
from = 0.1
to = 0.9
density = 1.0
velocity = 0.0
pressure = 0.01
[[region]]
from = 0.9
to = 1.0
density = 1.0
velocity = 0.0
pressure = 100.0
"#;

    /// The error of `text` (which must be refused) as (key, value, expected).
    fn refusal(text: &str) -> (String, String, String) {
        match Scene::from_toml(text, "test") {
            Err(SceneError::Invalid {
                key,
                value,
                expected,
            }) => (key, value, expected),
            other => panic!("not refused as invalid: {other:?}\n{text}"),
        }
    }

    #[test]
    fn regions_parse_round_trip_and_give_their_profile() {
        let scene = Scene::from_toml(REGIONS, "t").unwrap();
        assert!(matches!(scene.profile(), Profile::Regions(r) if r.len() == 3));
        assert_eq!(scene.regions()[2].pressure, 100.0);
        assert_eq!(scene.two_states(), None);
        assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        let seed = Scene::seed();
        let regions = seed.regions();
        assert_eq!(
            (regions[0].to, regions[1].from, regions[1].to),
            (0.5, 0.5, 1.0)
        );
    }

    #[test]
    fn regions_that_do_not_cover_the_tube_in_order_are_refused() {
        for (from, to, key, words) in [
            (
                "from = 0.0\nto = 0.1",
                "from = 0.05\nto = 0.1",
                "region.1.from",
                "must be 0",
            ),
            (
                "from = 0.1\nto = 0.9",
                "from = 0.2\nto = 0.9",
                "region.2.from",
                "region.1.to",
            ),
            (
                "from = 0.1\nto = 0.9",
                "from = 0.1\nto = 0.1",
                "region.2.to",
                "(from = 0.1",
            ),
            (
                "from = 0.9\nto = 1.0",
                "from = 0.9\nto = 0.95",
                "region.3.to",
                "length = 1",
            ),
            (
                "from = 0.9\nto = 1.0",
                "from = 0.9\nto = 1.5",
                "region.3.to",
                "length = 1",
            ),
        ] {
            let text = REGIONS.replacen(from, to, 1);
            let (k, _, expected) = refusal(&text);
            assert_eq!(k, key, "{to}");
            assert!(expected.contains(words), "{key}: {expected}");
        }
        for (from, to, key) in [
            (
                "density = 1.0\nvelocity = 0.0\npressure = 0.01",
                "density = -1.0\nvelocity = 0.0\npressure = 0.01",
                "region.2.density",
            ),
            ("pressure = 100.0", "pressure = 0.0", "region.3.pressure"),
            ("pressure = 100.0", "pressure = inf", "region.3.pressure"),
            (
                "velocity = 0.0\npressure = 1000.0",
                "velocity = nan\npressure = 1000.0",
                "region.1.velocity",
            ),
        ] {
            let (k, _, _) = refusal(&REGIONS.replacen(from, to, 1));
            assert_eq!(k, key);
        }
        let few = REGIONS.replace("particles = 300", "particles = 5") + "[sph]\nneighbors = 2\n";
        let (key, _, expected) = refusal(&few);
        assert_eq!(key, "particles");
        assert!(expected.contains("region.1"), "{expected}");
    }

    #[test]
    fn a_scene_gives_exactly_one_form() {
        let seed = Scene::seed().to_toml();
        let (key, value, expected) = refusal(&format!(
            "{REGIONS}[left]\ndensity = 1.0\nvelocity = 0.0\npressure = 1.0\n"
        ));
        assert_eq!(key, "scene");
        assert!(
            value.contains("[left]") && value.contains("[[region]]"),
            "{value}"
        );
        assert!(expected.contains("exactly one"), "{expected}");
        let none: String = seed
            .split("\n[")
            .next()
            .unwrap()
            .lines()
            .filter(|line| !line.starts_with("interface"))
            .map(|line| format!("{line}\n"))
            .collect();
        let (key, value, _) = refusal(&none);
        assert_eq!(
            (key.as_str(), value.as_str()),
            ("scene", "no initial state")
        );
        // Half a two-state form names what is missing.
        let (key, _, _) = refusal(&seed.replace("interface = 0.5\n", ""));
        assert_eq!(key, "interface");
        let wave = Scene::load("sound-wave").unwrap().to_toml();
        assert!(wave.contains("interface_phase = 0.0\n"), "{wave}");
        let (key, _, _) =
            refusal(&wave.replace("interface_phase = 0.0\n", "interface_phase = 0.5\n"));
        assert_eq!(key, "interface_phase");
        let (key, _, _) = refusal(&wave.replace("particles = 800\n", ""));
        assert_eq!(key, "particles");
    }

    #[test]
    fn wave_keys_are_checked_naming_the_key_value_and_range() {
        let wave = Scene::load("sound-wave").unwrap();
        assert!(matches!(wave.profile(), Profile::Wave(w) if w.amplitude == 1e-4));
        for (key, value, words) in [
            ("wave.amplitude", "0", "(0, 1)"),
            ("wave.amplitude", "1", "(0, 1)"),
            ("wave.amplitude", "-0.1", "(0, 1)"),
            ("wave.amplitude", "nan", "(0, 1)"),
            ("wave.wavelengths", "0", "[1, particles / 8 = 100]"),
            ("wave.wavelengths", "101", "[1, particles / 8 = 100]"),
            ("wave.density", "0", "> 0"),
            ("wave.pressure", "-1", "> 0"),
            ("wave.velocity", "inf", "finite"),
        ] {
            match wave.with_overrides(&[format!("{key}={value}")]) {
                Err(SceneError::Invalid {
                    key: k,
                    value: v,
                    expected,
                }) => {
                    assert_eq!(k, key);
                    assert_eq!(v.to_lowercase(), value);
                    assert!(expected.contains(words), "{key}: {expected}");
                }
                other => panic!("{key}={value}: {other:?}"),
            }
        }
        let err = wave
            .with_overrides(&["wave.wavelengths=-1"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("wavelengths"), "{err}");
        let two = wave
            .with_overrides(&["wave.wavelengths=2", "wave.velocity=0.5"])
            .unwrap();
        assert_eq!(two.wave.unwrap().wavelengths, 2);
        assert_eq!(Scene::from_toml(&two.to_toml(), "t").unwrap(), two);
    }

    #[test]
    fn an_initial_file_scene_needs_no_particles_or_states() {
        let text = "name = \"f\"\nlength = 1.0\ninitial = \"state.npy\"\nt_end = 0.1\nsnapshot_every = 0.1\n";
        let scene = Scene::from_toml(text, "t").unwrap();
        assert_eq!(scene.particles, 0);
        assert!(matches!(scene.profile(), Profile::File(p) if p == Path::new("state.npy")));
        assert!(scene.regions().is_empty());
        let (key, _, _) = refusal(&text.replace("\"state.npy\"", "\"\""));
        assert_eq!(key, "initial");
        let (key, _, _) = refusal(&format!("interface_phase = 0.5\n{text}"));
        assert_eq!(key, "interface_phase");
    }
}
