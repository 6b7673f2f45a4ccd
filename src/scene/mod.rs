//! Scenes: the TOML description of a 1D problem on a periodic tube.
//!
//! A scene's initial state takes one of four forms ([`Profile`], checked in `profile`):
//! a `left` state on $[0, x_0)$ and a `right` state on $[x_0, L)$ of the periodic domain
//! $[0, L)$ (a Riemann problem at $x_0$ and another at $0 \equiv L$); uniform
//! `[[region]]`s covering the tube in order; a right-moving sound wave on a uniform
//! background (`[wave]`, [`crate::exact::wave`]); or the particles of an NPY file
//! (`initial`). All are ideal gases with one $\gamma$. Unknown keys are rejected, every
//! value is checked before a run starts, and the built-in scenes in `data/scenes/` are
//! compiled into the binary and chosen by name.
//!
//! The optional `placement` key says how the particle count $N$ is split. For two
//! states, with $M_L = \rho_L x_0$ and $M_R = \rho_R (L - x_0)$:
//! - `"equal-mass"` (default): in proportion to mass, $N_L = \mathrm{round}(N M_L /
//!   (M_L + M_R))$, every particle of mass $m = (M_L + M_R)/N$; the spacing is $m/\rho$
//!   on each side. The seed (`sod`) gives $m = 1.5625\times10^{-4}$, $N_L = 3200$,
//!   $N_R = 400$.
//! - `"equal-spacing"`: in proportion to length, $N_L = \mathrm{round}(N x_0 / L)$, so
//!   both spacings $\Delta x_L = x_0/N_L$ and $\Delta x_R = (L - x_0)/N_R$ are $L/N$
//!   (exactly when $N x_0/L$ is an integer), with masses $m_L = \rho_L \Delta x_L$ and
//!   $m_R = \rho_R \Delta x_R$: the mass ratio is the density ratio. This is what a
//!   density ratio of $10^5$ needs, where equal masses would leave the thin side
//!   $10^{-5}$ of the particles.
//!
//! Regions and waves are placed the same two ways ([`crate::initial`]).
//!
//! The optional `interface_phase` $\varphi \in [0, 1)$ shifts the lattice of either
//! placement so that the first interface lies a fraction $\varphi$ into a particle's
//! cell; that particle takes the mass-weighted mix of the states ([`crate::initial`]).
//!
//! The optional `interface_width` $w$ of a two-state scene smooths both jumps over
//! $\pm w$ left spacings with the cumulative cubic spline ([`crate::initial`]).
//!
//! The value types are in `settings`, the forms of the initial state in `profile`, the
//! built-in scenes in `builtin`, reading, writing and overrides in `load`, the check of the
//! raw keys and values in `schema`, the checks in `validate`, and [`SceneError`] in `error`.

mod builtin;
mod error;
pub mod keys;
mod load;
mod profile;
mod schema;
mod settings;
mod validate;

use crate::gas::FluidState;
use serde::{Deserialize, Serialize};

pub use builtin::BUILT_IN;
pub use error::SceneError;
pub use profile::{Profile, Region, SoundWave, INTERFACE_WIDTH_MIN, PARTICLES_PER_WAVELENGTH};
pub use settings::{
    FinderKind, KernelKind, Placement, ReconstructionKind, SmoothingKind, SmoothingScale,
    SphSettings, ViscosityKind, ETA_MAX, ETA_MIN,
};
pub use validate::MAX_NAME_BYTES;

fn is_zero_count(value: &usize) -> bool {
    *value == 0
}

fn default_gamma() -> f64 {
    1.4
}

/// Default [`Scene::max_steps`]: far beyond any scene here (the seed takes 330 steps,
/// Toro's tests at full resolution 800 to 6000), small enough to end a run that crawls.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

fn default_max_steps() -> u64 {
    DEFAULT_MAX_STEPS
}

/// Default [`Scene::time_step_floor`]. The Courant step of the built-in scenes is
/// between about $10^{-5}$ and $10^{-2}$ of $t_{\rm end}$; a step below $10^{-9}
/// t_{\rm end}$ would need $10^9$ steps, so it means the step has collapsed.
pub const DEFAULT_TIME_STEP_FLOOR: f64 = 1e-9;

fn default_time_step_floor() -> f64 {
    DEFAULT_TIME_STEP_FLOOR
}

/// Most snapshots a run may write: `t_end / snapshot_every` must not exceed it.
pub const MAX_SNAPSHOTS: f64 = 100_000.0;

/// A 1D problem on a periodic tube, with its run and SPH settings. Of the four forms
/// of initial state ([`Profile`]), a valid scene gives exactly one: `interface`,
/// `left` and `right`; `region`; `wave`; or `initial`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name, used for the default output folder.
    pub name: String,
    /// Length $L$ of the periodic domain $[0, L)$.
    pub length: f64,
    /// Position $x_0$ of the left|right interface (two-state scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface: Option<f64>,
    /// Total particle count $N$; with `initial`, the file's (0 until it is read).
    #[serde(default, skip_serializing_if = "is_zero_count")]
    pub particles: usize,
    /// How the particles are split between the sides and what they weigh.
    #[serde(default)]
    pub placement: Placement,
    /// Where both interfaces ($x_0$ and $0 \equiv L$) fall in the particle lattice: a
    /// fraction $\varphi \in [0, 1)$ into a particle's cell ([`crate::initial`]). 0
    /// (default) puts them between two cells.
    #[serde(default)]
    pub interface_phase: f64,
    /// A smoothed start: the width $w$ of both jumps, in left spacings $\Delta x_L$ (each
    /// spans $x_c \pm w \Delta x_L$, [`crate::initial`]). 0 (default) is the sharp
    /// start.
    #[serde(default)]
    pub interface_width: f64,
    /// Adiabatic index $\gamma$.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// End time of the run.
    pub t_end: f64,
    /// Interval between snapshots.
    pub snapshot_every: f64,
    /// Optional window $[A, B]$: the run's L1 norms are taken over the particles with
    /// $A < x < B$ only (all particles when absent).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "validate::two_numbers"
    )]
    pub l1_window: Option<[f64; 2]>,
    /// The run stops at this many steps, reporting the step limit (not an instability),
    /// when it has not reached `t_end`.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// The run stops as unstable when the Courant step falls below
    /// `time_step_floor` $\times\, t_{\rm end}$ (0 turns the check off).
    #[serde(default = "default_time_step_floor")]
    pub time_step_floor: f64,
    /// The NPY file of the initial particles (`x`, `v`, `m`, `u`, optional `h`,
    /// `alpha`, `id`), relative to the scene file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    /// State on $[0, x_0)$ (two-state scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<FluidState>,
    /// State on $[x_0, L)$ (two-state scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<FluidState>,
    /// Uniform regions covering $[0, L)$ in order (`[[region]]` tables).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub region: Vec<Region>,
    /// A sound wave on a uniform background.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wave: Option<SoundWave>,
    /// Numerical settings.
    #[serde(default)]
    pub sph: SphSettings,
}

impl Scene {
    /// The two states of a two-state scene; NaN for the other forms, whose callers
    /// never ask ([`Scene::two_states`] says which).
    fn sides(&self) -> (f64, FluidState, FluidState) {
        let nan = FluidState::new(f64::NAN, f64::NAN, f64::NAN);
        self.two_states().unwrap_or((f64::NAN, nan, nan))
    }

    /// What a run's L1 norms are measured against when it is not the scene's own
    /// initial state: a smoothed start (`interface_width`) is scored against the exact
    /// solution of the sharp one. `None` otherwise.
    pub fn l1_note(&self) -> Option<String> {
        (self.interface_width > 0.0).then(|| {
            format!(
                "L1 against the exact solution of the sharp start: interface_width = {} \
                 smooths its jumps, so the run solves a different problem",
                self.interface_width
            )
        })
    }

    /// Mass on the left and right of the interface, $(\rho_L x_0, \rho_R (L - x_0))$,
    /// of a two-state scene.
    pub fn part_masses(&self) -> (f64, f64) {
        let (interface, left, right) = self.sides();
        (
            left.density * interface,
            right.density * (self.length - interface),
        )
    }

    /// Particle counts $(N_L, N_R)$ of a two-state scene: split in proportion to mass
    /// (equal-mass placement) or to length (equal-spacing placement).
    pub fn part_counts(&self) -> (usize, usize) {
        let fraction = match self.placement {
            Placement::EqualMass => {
                let (mass_left, mass_right) = self.part_masses();
                mass_left / (mass_left + mass_right)
            }
            Placement::EqualSpacing => self.sides().0 / self.length,
        };
        let left = (self.particles as f64 * fraction).round() as usize;
        (left, self.particles - left.min(self.particles))
    }

    /// Particle spacings $(\Delta x_L, \Delta x_R) = (x_0/N_L, (L - x_0)/N_R)$ at $t = 0$
    /// of a two-state scene.
    pub fn part_spacings(&self) -> (f64, f64) {
        let (left, right) = self.part_counts();
        let interface = self.sides().0;
        (
            interface / left as f64,
            (self.length - interface) / right as f64,
        )
    }

    /// Mass of one particle on the left and on the right of a two-state scene: both
    /// $(M_L + M_R)/N$ for equal-mass placement, $(\rho_L \Delta x_L, \rho_R \Delta x_R)$
    /// for equal spacing.
    pub fn particle_masses(&self) -> (f64, f64) {
        match self.placement {
            Placement::EqualMass => {
                let (mass_left, mass_right) = self.part_masses();
                let mass = (mass_left + mass_right) / self.particles as f64;
                (mass, mass)
            }
            Placement::EqualSpacing => {
                let (spacing_left, spacing_right) = self.part_spacings();
                let (_, left, right) = self.sides();
                (left.density * spacing_left, right.density * spacing_right)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_scene_matches_the_brief() {
        let scene = Scene::seed();
        assert_eq!(scene.part_counts(), (3200, 400));
        let (ml, mr) = scene.part_masses();
        assert!(((ml + mr) / scene.particles as f64 - 0.00015625).abs() < 1e-18);
        assert_eq!(scene.sph, SphSettings::default());
        assert!((scene.left.unwrap().specific_energy(scene.gamma) - 2.5).abs() < 1e-15);
    }

    #[test]
    fn round_trips_through_toml() {
        let scene = Scene::seed();
        let again = Scene::from_toml(&scene.to_toml(), "round trip").unwrap();
        assert_eq!(scene, again);
    }

    #[test]
    fn rejects_unknown_keys_and_bad_values() {
        let base = Scene::seed().to_toml();
        let unknown = format!("colour = 3\n{base}");
        let err = Scene::from_toml(&unknown, "t").unwrap_err().to_string();
        assert!(err.contains("colour"), "{err}");

        let bad = base.replace("gamma = 1.4", "gamma = 1.0");
        let err = Scene::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(err.contains("gamma") && err.contains("> 1"), "{err}");

        let bad = base.replace("particles = 3600", "particles = 100");
        let err = Scene::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(err.contains("particles") && err.contains("129"), "{err}");

        let bad = base.replace("interface = 0.5", "interface = 1.5");
        let err = Scene::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(err.contains("interface"), "{err}");

        let bad = base.replace("density = 0.125", "density = nan");
        let err = Scene::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(err.contains("right.density"), "{err}");
    }

    #[test]
    fn overrides_set_nested_keys_and_are_checked() {
        let scene = Scene::seed()
            .with_overrides(&[
                "sph.neighbors=8",
                "sph.finder=sort",
                "left.density = 2.0",
                "t_end=0.05",
            ])
            .unwrap();
        assert_eq!(scene.sph.neighbors, 8);
        assert_eq!(scene.sph.finder, FinderKind::Sort);
        assert_eq!(scene.left.unwrap().density, 2.0);
        assert_eq!(scene.t_end, 0.05);
        let err = Scene::seed()
            .with_overrides(&["sph.colour=1"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("colour"), "{err}");
        let err = Scene::seed()
            .with_overrides(&["gamma=0.5"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("gamma"), "{err}");
        let err = Scene::seed()
            .with_overrides(&["sph.neighbors=many"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("neighbors"), "{err}");
        assert!(Scene::seed().with_overrides(&["no-equals-sign"]).is_err());
        assert!(Scene::seed().with_overrides(&["gamma.x=1"]).is_err());
    }

    #[test]
    fn matched_scene_has_the_seed_spacing_and_a_window() {
        let scene = Scene::load("sod-matched").unwrap();
        assert_eq!(scene.part_counts(), (6400, 800));
        let (ml, mr) = scene.part_masses();
        assert!(((ml + mr) / scene.particles as f64 - 1.0 / 6400.0).abs() < 1e-18);
        assert_eq!(scene.l1_window, Some([0.7, 1.4]));
        assert_eq!(scene.t_end, 0.2);
    }

    #[test]
    fn kernels_and_the_window_are_scene_keys() {
        for kernel in [
            KernelKind::CubicSpline,
            KernelKind::QuinticSpline,
            KernelKind::WendlandC2,
            KernelKind::WendlandC4,
        ] {
            let set = format!("sph.kernel={}", kernel.name());
            let scene = Scene::seed().with_overrides(&[set]).unwrap();
            assert_eq!(scene.sph.kernel, kernel);
        }
        let scene = Scene::seed()
            .with_overrides(&["l1_window=[0.2, 0.9]"])
            .unwrap();
        assert_eq!(scene.l1_window, Some([0.2, 0.9]));
        assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        for bad in [
            "l1_window=[0.9, 0.2]",
            "l1_window=[1.5, 2]",
            "l1_window=[nan, 1]",
        ] {
            let err = Scene::seed()
                .with_overrides(&[bad])
                .unwrap_err()
                .to_string();
            assert!(err.contains("l1_window"), "{bad}: {err}");
        }
    }

    #[test]
    fn neighbors_is_refused_when_set_in_density_mode_and_ignored_in_a_scene_file() {
        let density = Scene::seed()
            .with_overrides(&["sph.smoothing=density"])
            .unwrap();
        assert_eq!(density.sph.smoothing_scale(), SmoothingScale::Eta(1.2));
        assert_eq!(density.sph.smoothing_scale().to_string(), "eta = 1.2");
        assert_eq!(
            Scene::seed().sph.smoothing_scale(),
            SmoothingScale::Neighbors(64)
        );
        assert_eq!(SmoothingScale::Neighbors(64).label(), "k=64");
        for overrides in [
            &["sph.smoothing=density", "sph.neighbors=8"][..],
            &["sph.neighbors = 8", "sph.smoothing=density"][..],
        ] {
            match Scene::seed().with_overrides(overrides) {
                Err(SceneError::Invalid {
                    key,
                    value,
                    expected,
                }) => {
                    assert_eq!((key.as_str(), value.as_str()), ("sph.neighbors", "8"));
                    assert!(expected.contains("density") && expected.contains("sph.eta"));
                }
                other => panic!("{overrides:?}: {other:?}"),
            }
        }
        assert!(Scene::seed().with_overrides(&["sph.neighbors=8"]).is_ok());
        // A scene file's value (every snapshot records one) is not used, nor validated.
        let text = include_str!("../../data/scenes/sod-matched.toml").replace(
            "smoothing = \"neighbors\"",
            "smoothing = \"density\"\neta = 1.0",
        );
        let matched = Scene::from_toml(&text, "sod-matched in density mode").unwrap();
        assert_eq!(matched.sph.smoothing_scale(), SmoothingScale::Eta(1.0));
        assert_eq!(matched.sph.neighbors, 3);
        let mut few = density;
        few.particles = 20;
        few.sph.neighbors = 1000;
        assert!(few.validate().is_ok());
        few.sph.smoothing = SmoothingKind::Neighbors;
        assert!(few.validate().is_err());
    }

    #[test]
    fn equal_spacing_places_by_length_and_weighs_by_density() {
        let scene = Scene::seed()
            .with_overrides(&["placement=equal-spacing"])
            .unwrap();
        assert_eq!(scene.placement, Placement::EqualSpacing);
        assert_eq!(scene.part_counts(), (1800, 1800));
        let (spacing_left, spacing_right) = scene.part_spacings();
        assert_eq!((spacing_left, spacing_right), (0.5 / 1800.0, 0.5 / 1800.0));
        let (m_left, m_right) = scene.particle_masses();
        assert_eq!(
            (m_left, m_right),
            (1.0 * spacing_left, 0.125 * spacing_right)
        );
        let (total_left, total_right) = scene.part_masses();
        assert!((m_left * 1800.0 - total_left).abs() < 1e-15);
        assert!((m_right * 1800.0 - total_right).abs() < 1e-15);
        // Written out, the default too, and read back.
        assert!(scene.to_toml().contains("placement = \"equal-spacing\""));
        assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        assert!(Scene::seed()
            .to_toml()
            .contains("placement = \"equal-mass\""));
        let err = Scene::seed()
            .with_overrides(&["placement=equal-volume"])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("equal-volume") && err.contains("equal-spacing"),
            "{err}"
        );
    }

    #[test]
    fn density_smoothing_is_a_scene_key_written_with_its_default() {
        let seed = Scene::seed();
        let text = seed.to_toml();
        assert!(text.contains("smoothing = \"neighbors\"") && text.contains("\neta = 1.2"));
        let scene = seed
            .with_overrides(&["sph.smoothing=density", "sph.eta=1.5"])
            .unwrap();
        assert_eq!(scene.sph.smoothing, SmoothingKind::Density);
        assert_eq!(scene.sph.eta, 1.5);
        let text = scene.to_toml();
        assert!(text.contains("smoothing = \"density\"") && text.contains("\neta = 1.5"));
        assert_eq!(Scene::from_toml(&text, "t").unwrap(), scene);
        for bad in ["sph.eta=0.8", "sph.eta=17", "sph.eta=inf"] {
            let err = Scene::seed()
                .with_overrides(&[bad])
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("sph.eta") && err.contains("[0.9, 16]"),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn interface_phase_is_a_checked_key_written_with_its_default() {
        assert!(Scene::seed().to_toml().contains("interface_phase = 0.0"));
        let scene = Scene::seed()
            .with_overrides(&["interface_phase=0.25"])
            .unwrap();
        assert_eq!(scene.interface_phase, 0.25);
        assert!(scene.to_toml().contains("interface_phase = 0.25"));
        assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        for bad in ["1", "1.5", "-0.1", "nan", "inf"] {
            match Scene::seed().with_overrides(&[format!("interface_phase={bad}")]) {
                Err(SceneError::Invalid {
                    key,
                    value,
                    expected,
                }) => {
                    assert_eq!(key, "interface_phase");
                    assert_eq!(value.to_lowercase(), bad);
                    assert!(expected.contains("[0, 1)"), "{expected}");
                }
                other => panic!("interface_phase={bad}: {other:?}"),
            }
        }
        let err = Scene::seed()
            .with_overrides(&["interface_phase=half"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("interface_phase"), "{err}");
    }

    #[test]
    fn interface_width_is_checked_against_the_room_between_the_interfaces() {
        let matched = Scene::load("sod-matched").unwrap();
        assert!(matched.to_toml().contains("interface_width = 0.0"));
        // x0 = 1 and L - x0 = 1 hold two jumps of 2 R = 2 w / 6400 each up to w = 3200.
        for good in ["1", "1.5", "1e-6", "3200"] {
            let scene = matched
                .with_overrides(&[format!("interface_width={good}")])
                .unwrap();
            assert_eq!(scene.interface_width, good.parse::<f64>().unwrap());
            assert!(scene.to_toml().contains("interface_width = "));
            assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        }
        for bad in ["-1", "nan", "inf", "5e-7", "3200.001", "1e9"] {
            match matched.with_overrides(&[format!("interface_width={bad}")]) {
                Err(SceneError::Invalid {
                    key,
                    value,
                    expected,
                }) => {
                    assert_eq!(key, "interface_width");
                    let (got, want) = (value.parse::<f64>().unwrap(), bad.parse::<f64>().unwrap());
                    assert!(got == want || got.is_nan() && want.is_nan(), "{value}");
                    assert!(expected.contains("[1e-6, 3200]"), "{bad}: {expected}");
                }
                other => panic!("interface_width={bad}: {other:?}"),
            }
        }
        // The seed's x0 = 0.5 in a tube of 1, at the same left spacing: half the room.
        let err = Scene::seed()
            .with_overrides(&["interface_width=1600.5"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("[1e-6, 1600]"), "{err}");
        // Only two states have the interfaces it smooths.
        let file = "name = \"f\"\nlength = 1.0\ninitial = \"state.npy\"\nt_end = 0.1\n\
                    snapshot_every = 0.1\ninterface_width = 1.0\n";
        let wave = Scene::load("sound-wave").unwrap().to_toml();
        let regions = Scene::load("blast-waves").unwrap().to_toml();
        for text in [
            file.to_string(),
            wave.replace("interface_width = 0.0\n", "interface_width = 1.0\n"),
            regions.replace("interface_width = 0.0\n", "interface_width = 1.0\n"),
            wave.replace("interface_width = 0.0\n", "interface_width = nan\n"),
        ] {
            match Scene::from_toml(&text, "t") {
                Err(SceneError::Invalid { key, expected, .. }) => {
                    assert_eq!(key, "interface_width", "{text}");
                    assert!(expected.contains("two-state"), "{expected}");
                }
                other => panic!("{other:?}\n{text}"),
            }
        }
    }

    #[test]
    fn unknown_scene_name_lists_built_ins() {
        let err = Scene::load("no-such-scene").unwrap_err().to_string();
        assert!(err.contains("sod"), "{err}");
    }
}

#[cfg(test)]
mod readme_table;
