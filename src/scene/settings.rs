//! The value types of a scene: the `[sph]` table
//! ([`SphSettings`]) with its kernel, finder, viscosity and smoothing choices and their
//! defaults, the particle placement, and the smoothing scale ($k$ or $\eta$) that
//! summaries name.

use serde::{Deserialize, Serialize};

use crate::scheme::{ConductivitySignal, Constraint, TOLERANCE};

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

/// Whether the viscosity acts on reconstructed velocities, and with which slope limiter
/// ([`crate::sph::dissipation`], "Reconstructed viscosity").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ReconstructionKind {
    /// $\Pi_{ij}$ on $v_{ij}$ (default).
    #[default]
    None,
    /// $\Pi_{ij}$ on the velocities reconstructed to the pair's midpoint, van Leer's
    /// limiter.
    VanLeer,
    /// The same with the minmod limiter.
    Minmod,
}

impl ReconstructionKind {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ReconstructionKind::None => "none",
            ReconstructionKind::VanLeer => "van-leer",
            ReconstructionKind::Minmod => "minmod",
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

/// Smallest `sph.smoothing_tolerance`: a density sum carries a relative round-off of
/// about $10^{-15}$, which a tighter tolerance could not reach.
pub const SMOOTHING_TOLERANCE_MIN: f64 = 1e-14;

/// Largest `sph.smoothing_tolerance`.
pub const SMOOTHING_TOLERANCE_MAX: f64 = 1e-4;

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
    ///
    /// [`Scene::refuse_neighbors_in_density_mode`]: super::Scene::refuse_neighbors_in_density_mode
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
    pub viscosity: ViscosityKind,
    /// Floor $\alpha_{\min}$ of the viscosity switch.
    pub alpha_min: f64,
    /// Ceiling $\alpha_{\max}$ of the viscosity switch.
    pub alpha_max: f64,
    /// $\ell$ in the switch's decay time $\tau = h / (\ell c)$.
    pub alpha_decay: f64,
    /// Price (2008) artificial conductivity on or off.
    pub conductivity: bool,
    /// Conductivity coefficient $\alpha_u$.
    pub alpha_u: f64,
    /// The conductivity's signal velocity: from the pressure jump (default) or from
    /// approaching pairs.
    pub conductivity_signal: ConductivitySignal,
    /// Energy limit on the time step, $\Delta t \le C_u\, u_i / |\dot u_i|$
    /// ([`crate::step`]); 0 (default) turns it off.
    pub energy_cfl: f64,
    /// Force limit on the time step, $\Delta t \le C_a \sqrt{h_i / |a_i|}$; 0 (default)
    /// turns it off.
    pub force_cfl: f64,
    /// Smoothing lengths from the neighbour count, or from the density.
    pub smoothing: SmoothingKind,
    /// $\eta$ of $h = \eta m/\rho$ (`smoothing = "density"`): the support reaches $2\eta$
    /// particle spacings each way.
    pub eta: f64,
    /// Relative residual at which the solve for $h = \eta m/\rho$ stops
    /// ([`crate::sph::smoothing`]): where a smooth flow's density differences between
    /// neighbours fall towards it, it is the error's floor (docs/accuracy.md).
    pub smoothing_tolerance: f64,
    /// Viscosity on velocities reconstructed to each pair's midpoint with a slope
    /// limiter, or not (default).
    pub reconstruction: ReconstructionKind,
    /// Rosswog's $\eta_c$: pairs closer than $\eta_c \max(h_i, h_j)$ have the
    /// reconstruction faded out; 0 (default) turns it off.
    pub reconstruction_eta_crit: f64,
    /// Rosswog's $\eta_f$, the width of that fade in units of $h$.
    pub reconstruction_eta_fold: f64,
}

impl SphSettings {
    /// The density constraint of `smoothing = "density"`: $\eta$ and the tolerance of
    /// its solve.
    pub fn constraint(&self) -> Constraint {
        Constraint {
            eta: self.eta,
            tolerance: self.smoothing_tolerance,
        }
    }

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
            conductivity_signal: ConductivitySignal::Pressure,
            energy_cfl: 0.0,
            force_cfl: 0.0,
            smoothing: SmoothingKind::Neighbors,
            // ndspmhd's default hfact: 2.4 spacings each way, the usual choice for the
            // cubic spline (Price 2012), where density noise stays small at low cost.
            eta: 1.2,
            smoothing_tolerance: TOLERANCE,
            reconstruction: ReconstructionKind::None,
            reconstruction_eta_crit: 0.0,
            // Rosswog (2020).
            reconstruction_eta_fold: 0.2,
        }
    }
}
