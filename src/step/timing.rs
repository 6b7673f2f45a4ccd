//! Where a step's time goes: the wall time of each part of the steps taken so far,
//! summed over the steps (`summary.json`'s `step_seconds`, the run's report of shares).

/// Wall time of the steps taken so far, by part, in seconds: where a step's time goes
/// (the step loop's timing report, `summary.json`'s `step_seconds`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepTimes {
    /// The opening kick and drift, and the counting sort when the order broke.
    pub drift: f64,
    /// The smoothing lengths: the neighbour finder, or the solve of $h = \eta m/\rho$
    /// (with the density it sums).
    pub smoothing: f64,
    /// Density, equation of state and state checks (neighbour smoothing; the equation
    /// of state and checks alone with density smoothing).
    pub density: f64,
    /// The force loop, and with them the viscosity switch and conductivity; and the
    /// closing kick where the force tiles run it (scenes without conductivity).
    pub forces: f64,
    /// The closing kick, its checks and the next Courant step, where it runs as a pass
    /// of its own (with conductivity); else the swap of its results into the particles.
    pub kick: f64,
}

impl StepTimes {
    /// The parts added up.
    pub fn total(&self) -> f64 {
        self.drift + self.smoothing + self.density + self.forces + self.kick
    }
}
