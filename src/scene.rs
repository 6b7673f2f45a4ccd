//! Scenes: the TOML description of a 1D Riemann problem on a periodic tube.
//!
//! A scene puts a `left` state on $[0, x_0)$ and a `right` state on $[x_0, L)$ of the
//! periodic domain $[0, L)$, both ideal gases with the same $\gamma$. Unknown keys are
//! rejected, every value is checked before a run starts, and the built-in scenes in
//! `data/scenes/` are compiled into the binary and chosen by name.
//!
//! The optional `placement` key says how the particle count $N$ is split. With
//! $M_L = \rho_L x_0$ and $M_R = \rho_R (L - x_0)$:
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

use std::path::Path;

use serde::{Deserialize, Serialize};

/// Built-in scenes, by name, with their TOML text.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("sod", include_str!("../data/scenes/sod.toml")),
    (
        "sod-matched",
        include_str!("../data/scenes/sod-matched.toml"),
    ),
    ("toro1", include_str!("../data/scenes/toro1.toml")),
    ("toro2", include_str!("../data/scenes/toro2.toml")),
    ("toro3", include_str!("../data/scenes/toro3.toml")),
    ("toro4", include_str!("../data/scenes/toro4.toml")),
    ("toro5", include_str!("../data/scenes/toro5.toml")),
    ("ratio-1e5", include_str!("../data/scenes/ratio-1e5.toml")),
];

/// Why a scene could not be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Read {
        /// The file that was asked for.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid TOML or does not match the scene schema.
    #[error("invalid scene {origin}: {message}")]
    Parse {
        /// Where the text came from (a path or a built-in name).
        origin: String,
        /// The parser's message, which names the key and line.
        message: String,
    },
    /// A value is outside its valid range.
    #[error("invalid scene value: `{key}` = {value} ({expected})")]
    Invalid {
        /// The key, with its table, e.g. `left.density`.
        key: String,
        /// The value that was given.
        value: String,
        /// The valid range.
        expected: String,
    },
    /// Neither a built-in scene name nor an existing file.
    #[error("unknown scene `{0}`: not a built-in scene ({built_in}) and no such file", built_in = built_in_names())]
    Unknown(String),
}

fn built_in_names() -> String {
    BUILT_IN
        .iter()
        .map(|(name, _)| *name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// One uniform ideal-gas state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidState {
    /// Mass density $\rho$.
    pub density: f64,
    /// Velocity $v$.
    pub velocity: f64,
    /// Pressure $P$.
    pub pressure: f64,
}

impl FluidState {
    /// A state from density, velocity and pressure.
    pub const fn new(density: f64, velocity: f64, pressure: f64) -> Self {
        FluidState {
            density,
            velocity,
            pressure,
        }
    }

    /// Specific internal energy $u = P / ((\gamma - 1)\rho)$.
    pub fn specific_energy(&self, gamma: f64) -> f64 {
        crate::sph::eos::IdealGas { gamma }.specific_energy(self.density, self.pressure)
    }
}

/// The SPH smoothing kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// The M4 cubic spline.
    CubicSpline,
    /// The M6 quintic spline, rescaled to support $2h$.
    QuinticSpline,
    /// The Wendland C2 kernel (1D form).
    WendlandC2,
    /// The Wendland C4 kernel (1D form).
    WendlandC4,
}

impl KernelKind {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => "cubic-spline",
            KernelKind::QuinticSpline => "quintic-spline",
            KernelKind::WendlandC2 => "wendland-c2",
            KernelKind::WendlandC4 => "wendland-c4",
        }
    }
}

/// Which neighbour finder computes the smoothing lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum FinderKind {
    /// The counting-sort cell grid (fast, default).
    Grid,
    /// The reference sort finder: all N distances per particle, sorted.
    Sort,
}

impl FinderKind {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FinderKind::Grid => "grid",
            FinderKind::Sort => "sort",
        }
    }
}

/// How the artificial viscosity coefficient is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityKind {
    /// The constant `alpha` and `beta` (default).
    Constant,
    /// The Morris & Monaghan (1997) switch: per-particle alpha in
    /// [`alpha_min`, `alpha_max`].
    MorrisMonaghan,
    /// The Cullen & Dehnen (2010) switch, driven by the rate of change of the velocity
    /// divergence: per-particle alpha in [`alpha_min`, `alpha_max`].
    CullenDehnen,
}

impl ViscosityKind {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ViscosityKind::Constant => "constant",
            ViscosityKind::MorrisMonaghan => "morris-monaghan",
            ViscosityKind::CullenDehnen => "cullen-dehnen",
        }
    }
}

/// How the particles are placed on the two sides of the interface (the `placement` key).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// Every particle has the same mass; the spacing is $m/\rho$ on each side (default).
    #[default]
    EqualMass,
    /// Both sides have the same spacing $L/N$; the masses are $\rho\,\Delta x$ per side.
    EqualSpacing,
}

impl Placement {
    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Placement::EqualMass => "equal-mass",
            Placement::EqualSpacing => "equal-spacing",
        }
    }

    fn is_default(&self) -> bool {
        *self == Placement::default()
    }
}
/// How the smoothing lengths are set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SmoothingKind {
    /// $2h_i$ is the distance to the `neighbors`-th nearest particle (default).
    Neighbors,
    /// $h_i = \eta\, m_i / \rho_i$, solved per particle, with the grad-h force terms
    /// ([`crate::sph::smoothing`]); `neighbors` is not used (see [`SphSettings::neighbors`]).
    Density,
}

/// The one number that sets the smoothing lengths: $k$ in neighbour mode, $\eta$ in
/// density mode. Run summaries, sweep rows and plot titles name this, never a $k$ that
/// has no effect. Serialised as `"neighbors": k` or `"eta": eta`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SmoothingScale {
    /// `smoothing = "neighbors"`: the neighbour count $k$.
    Neighbors(usize),
    /// `smoothing = "density"`: $\eta$ of $h = \eta m/\rho$.
    Eta(f64),
}

impl SmoothingScale {
    /// Short form for plot labels: `k=64`, `eta=1.2`.
    pub fn label(self) -> String {
        match self {
            SmoothingScale::Neighbors(k) => format!("k={k}"),
            SmoothingScale::Eta(eta) => format!("eta={eta}"),
        }
    }
}

impl std::fmt::Display for SmoothingScale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SmoothingScale::Neighbors(k) => write!(f, "k = {k}"),
            SmoothingScale::Eta(eta) => write!(f, "eta = {eta}"),
        }
    }
}

/// Smallest `eta`: above the largest $h W(0, h)$ of the kernels (0.825, the quintic's),
/// so that the self term alone never meets $\rho h = \eta m$ and the root is bracketed.
pub const ETA_MIN: f64 = 0.9;

/// Largest `eta`: the support then holds $4\eta = 64$ neighbours, the default `neighbors`.
pub const ETA_MAX: f64 = 16.0;

/// Numerical settings: the scene's optional `[sph]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphSettings {
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Neighbour count $k$: $2h_i$ is the distance to the $k$-th nearest particle
    /// (`smoothing = "neighbors"`). In density mode it has no effect and is not
    /// validated; a scene file's value is ignored, because every snapshot records the
    /// key (it is always serialised, and earlier density-mode snapshots must stay
    /// restartable), but setting it on the command line (`--neighbors`, `--set
    /// sph.neighbors=K`, a sweep's `--neighbors`) in density mode is refused
    /// ([`Scene::refuse_neighbors_in_density_mode`]): set `eta` instead.
    pub neighbors: usize,
    /// Neighbour finder.
    pub finder: FinderKind,
    /// Monaghan viscosity, linear coefficient $\alpha$.
    pub alpha: f64,
    /// Monaghan viscosity, quadratic coefficient $\beta$.
    pub beta: f64,
    /// Monaghan viscosity softening $\epsilon$ in $\mu_{ij}$.
    pub epsilon: f64,
    /// Courant number of the signal-velocity time step.
    pub cfl: f64,
    /// Constant viscosity, or the Morris & Monaghan or Cullen & Dehnen switch (which use
    /// `alpha_min`, `alpha_max` and `alpha_decay` in place of `alpha`, and scale `beta`
    /// with it).
    #[serde(skip_serializing_if = "is_default::viscosity")]
    pub viscosity: ViscosityKind,
    /// Floor $\alpha_{\min}$ of the viscosity switch.
    #[serde(skip_serializing_if = "is_default::alpha_min")]
    pub alpha_min: f64,
    /// Ceiling $\alpha_{\max}$ of the viscosity switch.
    #[serde(skip_serializing_if = "is_default::alpha_max")]
    pub alpha_max: f64,
    /// $\ell$ in the switch's decay time $\tau = h / (\ell c)$.
    #[serde(skip_serializing_if = "is_default::alpha_decay")]
    pub alpha_decay: f64,
    /// Price (2008) artificial conductivity on or off.
    #[serde(skip_serializing_if = "is_default::conductivity")]
    pub conductivity: bool,
    /// Conductivity coefficient $\alpha_u$.
    #[serde(skip_serializing_if = "is_default::alpha_u")]
    pub alpha_u: f64,
    /// Energy limit on the time step, $\Delta t \le C_u\, u_i / |\dot u_i|$
    /// ([`crate::step::integrate`]); 0 (default) turns it off.
    #[serde(skip_serializing_if = "is_default::energy_cfl")]
    pub energy_cfl: f64,
    /// Force limit on the time step, $\Delta t \le C_a \sqrt{h_i / |a_i|}$; 0 (default)
    /// turns it off.
    #[serde(skip_serializing_if = "is_default::force_cfl")]
    pub force_cfl: f64,
    /// Smoothing lengths from the neighbour count, or from the density.
    #[serde(skip_serializing_if = "is_default::smoothing")]
    pub smoothing: SmoothingKind,
    /// $\eta$ of $h = \eta m/\rho$ (`smoothing = "density"`): the support reaches $2\eta$
    /// particle spacings each way.
    #[serde(skip_serializing_if = "is_default::eta")]
    pub eta: f64,
}

/// The dissipation options are written out only when they differ from their defaults,
/// so a scene that does not use them serialises (and is stored in snapshots) as before.
mod is_default {
    use super::{SmoothingKind, SphSettings, ViscosityKind};

    pub fn viscosity(value: &ViscosityKind) -> bool {
        *value == SphSettings::default().viscosity
    }
    pub fn alpha_min(value: &f64) -> bool {
        *value == SphSettings::default().alpha_min
    }
    pub fn alpha_max(value: &f64) -> bool {
        *value == SphSettings::default().alpha_max
    }
    pub fn alpha_decay(value: &f64) -> bool {
        *value == SphSettings::default().alpha_decay
    }
    pub fn conductivity(value: &bool) -> bool {
        *value == SphSettings::default().conductivity
    }
    pub fn alpha_u(value: &f64) -> bool {
        *value == SphSettings::default().alpha_u
    }
    pub fn energy_cfl(value: &f64) -> bool {
        *value == SphSettings::default().energy_cfl
    }
    pub fn force_cfl(value: &f64) -> bool {
        *value == SphSettings::default().force_cfl
    }
    pub fn smoothing(value: &SmoothingKind) -> bool {
        *value == SphSettings::default().smoothing
    }
    pub fn eta(value: &f64) -> bool {
        *value == SphSettings::default().eta
    }
}

impl SphSettings {
    /// What sets the smoothing lengths in this mode: $k$ or $\eta$.
    pub fn smoothing_scale(&self) -> SmoothingScale {
        match self.smoothing {
            SmoothingKind::Neighbors => SmoothingScale::Neighbors(self.neighbors),
            SmoothingKind::Density => SmoothingScale::Eta(self.eta),
        }
    }
}

impl Default for SphSettings {
    fn default() -> Self {
        SphSettings {
            kernel: KernelKind::CubicSpline,
            neighbors: 64,
            finder: FinderKind::Grid,
            alpha: 1.0,
            beta: 2.0,
            epsilon: 0.01,
            cfl: 0.3,
            viscosity: ViscosityKind::Constant,
            alpha_min: 0.1,
            alpha_max: 1.0,
            alpha_decay: 0.1,
            conductivity: false,
            alpha_u: 1.0,
            energy_cfl: 0.0,
            force_cfl: 0.0,
            smoothing: SmoothingKind::Neighbors,
            // ndspmhd's default hfact: 2.4 spacings each way, the usual choice for the
            // cubic spline (Price 2012), where density noise stays small at low cost.
            eta: 1.2,
        }
    }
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

/// A 1D Riemann problem on a periodic tube, with its run and SPH settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name, used for the default output folder.
    pub name: String,
    /// Length $L$ of the periodic domain $[0, L)$.
    pub length: f64,
    /// Position $x_0$ of the left|right interface.
    pub interface: f64,
    /// Total particle count $N$.
    pub particles: usize,
    /// How the particles are split between the sides and what they weigh. Written out
    /// only when not the default, so an equal-mass scene serialises as before.
    #[serde(default, skip_serializing_if = "Placement::is_default")]
    pub placement: Placement,
    /// Adiabatic index $\gamma$.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// End time of the run.
    pub t_end: f64,
    /// Interval between snapshots.
    pub snapshot_every: f64,
    /// Optional window $[A, B]$: the run's L1 norms are taken over the particles with
    /// $A < x < B$ only (all particles when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_window: Option<[f64; 2]>,
    /// The run stops as unstable when it would need more steps than this.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// The run stops as unstable when the Courant step falls below
    /// `time_step_floor` $\times\, t_{\rm end}$ (0 turns the check off).
    #[serde(default = "default_time_step_floor")]
    pub time_step_floor: f64,
    /// State on $[0, x_0)$.
    pub left: FluidState,
    /// State on $[x_0, L)$.
    pub right: FluidState,
    /// Numerical settings.
    #[serde(default)]
    pub sph: SphSettings,
}

fn invalid(key: &str, value: impl std::fmt::Display, expected: &str) -> SceneError {
    SceneError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

fn positive(key: &str, value: f64) -> Result<(), SceneError> {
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

impl Scene {
    /// Parses and validates a scene from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// A built-in scene by name, or a scene file by path.
    pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
        if let Some((name, text)) = BUILT_IN.iter().find(|(name, _)| *name == name_or_path) {
            return Scene::from_toml(text, &format!("built-in `{name}`"));
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(SceneError::Unknown(name_or_path.to_string()));
        }
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    /// An explicit setting `k` of `sph.neighbors` is an error in density mode, where it
    /// would have no effect ([`SphSettings::neighbors`]).
    pub fn refuse_neighbors_in_density_mode(
        &self,
        k: impl std::fmt::Display,
    ) -> Result<(), SceneError> {
        match self.sph.smoothing {
            SmoothingKind::Neighbors => Ok(()),
            SmoothingKind::Density => Err(invalid(
                "sph.neighbors",
                k,
                "has no effect with sph.smoothing = \"density\" (h = eta m / rho): set sph.eta",
            )),
        }
    }

    /// The scene with `KEY=VALUE` overrides applied, such as `sph.neighbors=8` or
    /// `left.density=2`, then validated. A value is read as TOML (number, boolean,
    /// quoted string), or as a bare string (`sph.finder=sort`) when it is not TOML.
    pub fn with_overrides<S: AsRef<str>>(&self, overrides: &[S]) -> Result<Scene, SceneError> {
        let mut table = toml::Table::try_from(self).map_err(|e| SceneError::Parse {
            origin: "scene".to_string(),
            message: e.to_string(),
        })?;
        for item in overrides {
            let item = item.as_ref();
            let Some((key, raw)) = item.split_once('=') else {
                return Err(invalid(
                    "--set",
                    item,
                    "must be KEY=VALUE, e.g. sph.neighbors=8",
                ));
            };
            let (key, raw) = (key.trim(), raw.trim());
            let value = toml::from_str::<toml::Table>(&format!("value = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("value"))
                .unwrap_or_else(|| toml::Value::String(raw.to_string()));
            let mut path: Vec<&str> = key.split('.').collect();
            let Some(last) = path.pop().filter(|k| !k.is_empty()) else {
                return Err(invalid("--set", item, "the key must not be empty"));
            };
            let mut target = &mut table;
            for part in path {
                target = target
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| invalid(key, raw, &format!("`{part}` is not a table")))?;
            }
            target.insert(last.to_string(), value);
        }
        let origin = format!("`{}` with overrides", self.name);
        let text = toml::to_string(&table).map_err(|e| SceneError::Parse {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        let scene = Scene::from_toml(&text, &origin)?;
        for item in overrides {
            if let Some(("sph.neighbors", raw)) = item
                .as_ref()
                .split_once('=')
                .map(|(key, raw)| (key.trim(), raw.trim()))
            {
                scene.refuse_neighbors_in_density_mode(raw)?;
            }
        }
        Ok(scene)
    }

    /// The built-in seed scene (`sod`).
    pub fn seed() -> Scene {
        // The built-in text is part of the binary and covered by a test.
        Scene::load("sod").unwrap_or_else(|e| unreachable!("built-in seed scene is invalid: {e}"))
    }

    /// The scene as TOML text (recorded in every snapshot).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| unreachable!("a scene always serialises: {e}"))
    }

    /// Mass on the left and right of the interface, $(\rho_L x_0, \rho_R (L - x_0))$.
    pub fn part_masses(&self) -> (f64, f64) {
        (
            self.left.density * self.interface,
            self.right.density * (self.length - self.interface),
        )
    }

    /// Particle counts $(N_L, N_R)$: split in proportion to mass (equal-mass
    /// placement) or to length (equal-spacing placement).
    pub fn part_counts(&self) -> (usize, usize) {
        let fraction = match self.placement {
            Placement::EqualMass => {
                let (mass_left, mass_right) = self.part_masses();
                mass_left / (mass_left + mass_right)
            }
            Placement::EqualSpacing => self.interface / self.length,
        };
        let left = (self.particles as f64 * fraction).round() as usize;
        (left, self.particles - left)
    }

    /// Particle spacings $(\Delta x_L, \Delta x_R) = (x_0/N_L, (L - x_0)/N_R)$ at $t = 0$.
    pub fn part_spacings(&self) -> (f64, f64) {
        let (left, right) = self.part_counts();
        (
            self.interface / left as f64,
            (self.length - self.interface) / right as f64,
        )
    }

    /// Mass of one particle on the left and on the right: both $(M_L + M_R)/N$ for
    /// equal-mass placement, $(\rho_L \Delta x_L, \rho_R \Delta x_R)$ for equal spacing.
    pub fn particle_masses(&self) -> (f64, f64) {
        match self.placement {
            Placement::EqualMass => {
                let (mass_left, mass_right) = self.part_masses();
                let mass = (mass_left + mass_right) / self.particles as f64;
                (mass, mass)
            }
            Placement::EqualSpacing => {
                let (spacing_left, spacing_right) = self.part_spacings();
                (
                    self.left.density * spacing_left,
                    self.right.density * spacing_right,
                )
            }
        }
    }

    /// Checks every value; the error names the key, the value and the valid range.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.name.trim().is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(invalid(
                "name",
                format!("{:?}", self.name),
                "non-empty, letters, digits, `-`, `_` or `.`",
            ));
        }
        positive("length", self.length)?;
        if !(self.interface > 0.0 && self.interface < self.length) {
            return Err(invalid(
                "interface",
                self.interface,
                &format!("must lie strictly inside (0, length = {})", self.length),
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
        if self.t_end / self.snapshot_every > MAX_SNAPSHOTS {
            return Err(invalid(
                "snapshot_every",
                self.snapshot_every,
                &format!(
                    "must be >= t_end / {MAX_SNAPSHOTS} = {:e} (at most {MAX_SNAPSHOTS} snapshots)",
                    self.t_end / MAX_SNAPSHOTS
                ),
            ));
        }
        if self.max_steps == 0 {
            return Err(invalid("max_steps", self.max_steps, "must be >= 1"));
        }
        if !(self.time_step_floor >= 0.0 && self.time_step_floor < 1.0) {
            return Err(invalid(
                "time_step_floor",
                self.time_step_floor,
                "must be in [0, 1) (a fraction of t_end)",
            ));
        }
        for (side, state) in [("left", &self.left), ("right", &self.right)] {
            positive(&format!("{side}.density"), state.density)?;
            positive(&format!("{side}.pressure"), state.pressure)?;
            if !state.velocity.is_finite() {
                return Err(invalid(
                    &format!("{side}.velocity"),
                    state.velocity,
                    "must be finite",
                ));
            }
        }
        let sph = &self.sph;
        if sph.smoothing == SmoothingKind::Neighbors {
            if sph.neighbors < 2 {
                return Err(invalid("sph.neighbors", sph.neighbors, "must be >= 2"));
            }
            // Each particle looks at most k places to either side in position order; the
            // two sides must not overlap on the periodic ring.
            let min_particles = 2 * sph.neighbors + 1;
            if self.particles < min_particles {
                return Err(invalid(
                    "particles",
                    self.particles,
                    &format!(
                        "must be >= 2 * sph.neighbors + 1 = {min_particles} on a periodic tube"
                    ),
                ));
            }
        }
        let (left, right) = self.part_counts();
        if left == 0 || right == 0 {
            return Err(invalid(
                "particles",
                self.particles,
                &format!("too few to put a particle on both sides (split {left} | {right})"),
            ));
        }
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
    fn seed_scene_matches_the_brief() {
        let scene = Scene::seed();
        assert_eq!(scene.part_counts(), (3200, 400));
        let (ml, mr) = scene.part_masses();
        assert!(((ml + mr) / scene.particles as f64 - 0.00015625).abs() < 1e-18);
        assert_eq!(scene.sph, SphSettings::default());
        assert!((scene.left.specific_energy(scene.gamma) - 2.5).abs() < 1e-15);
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
        assert_eq!(scene.left.density, 2.0);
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
        let matched = Scene::load("sod-matched").unwrap();
        assert_eq!(matched.sph.smoothing_scale(), SmoothingScale::Eta(1.0));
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
        // Written out when not the default, and read back.
        assert!(scene.to_toml().contains("placement = \"equal-spacing\""));
        assert_eq!(Scene::from_toml(&scene.to_toml(), "t").unwrap(), scene);
        // The default is not written, so equal-mass scenes serialise as before.
        assert!(!Scene::seed().to_toml().contains("placement"));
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
    fn density_smoothing_is_a_scene_key_written_only_when_asked_for() {
        let seed = Scene::seed();
        let text = seed.to_toml();
        assert!(!text.contains("smoothing") && !text.lines().any(|l| l.starts_with("eta")));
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

    /// The field names a `Deserialize` struct asks its deserializer for: the derive
    /// passes them to `deserialize_struct`, which this deserializer captures and stops.
    fn struct_fields<T: serde::de::DeserializeOwned>() -> &'static [&'static str] {
        #[derive(Debug)]
        struct Stop(Option<&'static [&'static str]>);
        impl std::fmt::Display for Stop {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "field names captured")
            }
        }
        impl std::error::Error for Stop {}
        impl serde::de::Error for Stop {
            fn custom<M: std::fmt::Display>(_: M) -> Self {
                Stop(None)
            }
        }
        struct FieldNames;
        impl<'de> serde::Deserializer<'de> for FieldNames {
            type Error = Stop;
            fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
                Err(Stop(None))
            }
            fn deserialize_struct<V: serde::de::Visitor<'de>>(
                self,
                _: &'static str,
                fields: &'static [&'static str],
                _: V,
            ) -> Result<V::Value, Stop> {
                Err(Stop(Some(fields)))
            }
            serde::forward_to_deserialize_any! {
                bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
                byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map
                enum identifier ignored_any
            }
        }
        match T::deserialize(FieldNames) {
            Err(Stop(Some(fields))) => fields,
            _ => panic!("not a struct"),
        }
    }

    /// Every key the schema accepts, dotted (`sph.eta`), from the serde structs.
    fn schema_keys() -> std::collections::BTreeSet<String> {
        let tables = [
            ("left", struct_fields::<FluidState>()),
            ("right", struct_fields::<FluidState>()),
            ("sph", struct_fields::<SphSettings>()),
        ];
        // The tables named above are exactly the scene's tables.
        let seed = toml::Table::try_from(Scene::seed()).unwrap();
        let mut nested: Vec<&str> = seed
            .iter()
            .filter(|(_, value)| value.is_table())
            .map(|(key, _)| key.as_str())
            .collect();
        nested.sort_unstable();
        let mut expected: Vec<&str> = tables.iter().map(|(table, _)| *table).collect();
        expected.sort_unstable();
        assert_eq!(
            nested, expected,
            "the scene's tables changed: update this test"
        );
        let mut keys = std::collections::BTreeSet::new();
        for field in struct_fields::<Scene>() {
            match tables.iter().find(|(table, _)| table == field) {
                Some((table, sub)) => keys.extend(sub.iter().map(|key| format!("{table}.{key}"))),
                None => {
                    keys.insert(field.to_string());
                }
            }
        }
        keys
    }

    /// The rows `(key, default)` of the README's scene-key table: the table under the
    /// heading `## Scene keys`, rows starting with a backquoted key.
    fn readme_key_rows() -> Vec<(String, String)> {
        let readme = include_str!("../README.md");
        let section = readme
            .split("\n## ")
            .find(|section| section.starts_with("Scene keys"))
            .expect("README.md has a `## Scene keys` section");
        section
            .lines()
            .filter(|line| line.starts_with("| `"))
            .map(|line| {
                // `\|` is a literal bar inside a cell.
                let cells: Vec<String> = line
                    .replace("\\|", "\u{0}")
                    .split('|')
                    .map(|cell| cell.trim().replace('\u{0}', "|"))
                    .collect();
                assert!(cells.len() == 7, "README key row needs 5 cells: {line}");
                let unquote = |cell: &str| cell.trim_matches('`').to_string();
                (unquote(&cells[1]), unquote(&cells[3]))
            })
            .collect()
    }

    #[test]
    fn readme_scene_key_table_matches_the_schema() {
        let rows = readme_key_rows();
        let listed: std::collections::BTreeSet<String> =
            rows.iter().map(|(key, _)| key.clone()).collect();
        assert_eq!(
            listed.len(),
            rows.len(),
            "a key is listed twice in README.md"
        );
        let schema = schema_keys();
        let missing: Vec<_> = schema.difference(&listed).collect();
        let extra: Vec<_> = listed.difference(&schema).collect();
        assert!(
            missing.is_empty() && extra.is_empty(),
            "README.md scene keys: without a row {missing:?}, not in the schema {extra:?}"
        );

        // The scene made of the required keys alone (values from the seed): it must
        // parse, so every other key really has a default, and each required key must be
        // refused when left out.
        let seed = toml::Table::try_from(Scene::seed()).unwrap();
        let required: Vec<&str> = rows
            .iter()
            .filter(|(_, default)| default == "required")
            .map(|(key, _)| key.as_str())
            .collect();
        let mut minimal = toml::Table::new();
        for key in &required {
            let value = key
                .split('.')
                .try_fold(&seed, |table, part| match table.get(part) {
                    Some(toml::Value::Table(inner)) => Ok(inner),
                    Some(value) => Err(value),
                    None => panic!("required key `{key}` is not in the seed scene"),
                });
            let Err(value) = value else {
                panic!("`{key}` is a table");
            };
            let (path, last) = key.rsplit_once('.').map_or(("", *key), |(p, l)| (p, l));
            let target = if path.is_empty() {
                &mut minimal
            } else {
                minimal
                    .entry(path)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .unwrap()
            };
            target.insert(last.to_string(), value.clone());
        }
        let text = toml::to_string(&minimal).unwrap();
        let defaults = Scene::from_toml(&text, "required keys only")
            .unwrap_or_else(|e| panic!("a key the README calls optional is required: {e}"));
        for key in &required {
            let (path, last) = key.rsplit_once('.').map_or(("", *key), |(p, l)| (p, l));
            let mut without = minimal.clone();
            let target = if path.is_empty() {
                &mut without
            } else {
                without[path].as_table_mut().unwrap()
            };
            target.remove(last);
            let text = toml::to_string(&without).unwrap();
            let err = Scene::from_toml(&text, "t").expect_err(&format!(
                "README.md calls `{key}` required, but the schema has a default for it"
            ));
            assert!(err.to_string().contains(last), "{key}: {err}");
        }

        // Each listed default, set explicitly, gives the scene the code builds without it;
        // `none` means the key is absent from that scene.
        let written = toml::Table::try_from(&defaults).unwrap();
        for (key, default) in &rows {
            match default.as_str() {
                "required" => {}
                "none" => {
                    let (path, last) = key.rsplit_once('.').map_or(("", key.as_str()), |p| p);
                    let table = if path.is_empty() {
                        Some(&written)
                    } else {
                        written.get(path).and_then(|t| t.as_table())
                    };
                    assert!(
                        table.is_none_or(|t| !t.contains_key(last)),
                        "README.md says `{key}` has no default, but the scene sets it"
                    );
                }
                value => {
                    let set = defaults
                        .with_overrides(&[format!("{key}={value}")])
                        .unwrap_or_else(|e| panic!("README.md default of `{key}`: {e}"));
                    assert_eq!(
                        set, defaults,
                        "README.md says `{key}` defaults to {value}, the code differs"
                    );
                }
            }
        }
    }

    #[test]
    fn unknown_scene_name_lists_built_ins() {
        let err = Scene::load("no-such-scene").unwrap_err().to_string();
        assert!(err.contains("sod"), "{err}");
    }
}
