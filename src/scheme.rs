//! The scheme's choices that the scene names and the engine implements, kept at the
//! bottom so that neither imports the other: the conductivity's signal velocity
//! ([`ConductivitySignal`], `sph.conductivity_signal`) and the density constraint of
//! $h_i = \eta\, m_i / \rho_i$ ([`Constraint`], `sph.eta` and
//! `sph.smoothing_tolerance`), whose solve is [`crate::sph::smoothing`].
//!
//! ```
//! let constraint = sph1d::scheme::Constraint::new(1.2);
//! assert_eq!(constraint.tolerance, sph1d::scheme::TOLERANCE);
//! ```

/// The signal velocity $v^u_{ij}$ of the conductivity ([`crate::sph::dissipation`]), the
/// scene's `sph.conductivity_signal`.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum ConductivitySignal {
    /// Price (2008): $\sqrt{|P_i - P_j|/\bar\rho_{ij}}$ (default).
    #[default]
    Pressure,
    /// Approaching pairs only: $\max(0, -v_{ij}x_{ij}/r_{ij})$.
    Velocity,
}

/// The density constraint $\rho_i h_i = \eta m_i$ and the relative residual at which
/// its solve stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constraint {
    /// $\eta$.
    pub eta: f64,
    /// Stop once $|f| \le$ `tolerance` $\eta m_i / h$.
    pub tolerance: f64,
}

impl Constraint {
    /// $\eta$ with the default [`TOLERANCE`].
    pub fn new(eta: f64) -> Constraint {
        Constraint {
            eta,
            tolerance: TOLERANCE,
        }
    }
}

/// Default relative tolerance on the density constraint, $|f| \le$ `tolerance`
/// $\eta m_i / h$ (the scene key `sph.smoothing_tolerance`).
pub const TOLERANCE: f64 = 1e-10;
