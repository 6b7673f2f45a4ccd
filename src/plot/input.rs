//! The data the figures draw: a shock-tube [`Profile`] with its [`Units`], and the
//! [`SweepSeries`] of [`SweepPoint`]s of a parameter sweep.

/// How physical quantities are labelled and scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Plot code values as they are, labelled "code units".
    #[default]
    Code,
    /// SI units with the original code's factor 1e5 on pressure: x in m, ρ in kg/m³
    /// (unscaled), v ×√1e5 in m/s, P ×1e5 in Pa, u ×1e5 in J/kg; times ÷√1e5 in s.
    Si,
}

/// One snapshot of the flow along the tube: all slices must have the length of `x`.
#[derive(Debug, Clone, Copy)]
pub struct Profile<'a> {
    /// Position of each sample (particle or grid point).
    pub x: &'a [f64],
    /// Mass density ρ.
    pub density: &'a [f64],
    /// Velocity v.
    pub velocity: &'a [f64],
    /// Pressure p.
    pub pressure: &'a [f64],
    /// Specific internal energy u.
    pub specific_energy: &'a [f64],
}

/// One run of a parameter sweep: its cost and its density error.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Wall-clock time of the run in seconds.
    pub wall_seconds: f64,
    /// L1 error of the density against the exact solution.
    pub l1_density: f64,
    /// Short description of the run, e.g. `"N=3600 k=8"`; shown next to Pareto-front points.
    pub label: String,
}

/// A family of sweep runs sharing one configuration, drawn with one colour and marker.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    /// Legend entry, e.g. `"cubic-spline / grid"`.
    pub name: String,
    /// The runs of this family.
    pub points: Vec<SweepPoint>,
}
