//! Running a partitioned pass ([`super::pass`]) over the simulation's state: the one
//! dispatch from the scene's kernel to the loops ([`with_kernel`], so that each is
//! compiled for one kernel), the broadcast, the reordering of the slots when the drift broke their cyclic order,
//! and the threads' reports combined into the pass's outcome.

use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;
use std::time::Instant;

use super::kick::{combine_outcomes, KickOutcome};
use super::partition::{on_every_thread, Claims, Column};
use super::pass::{Columns, Ended, Pass, PhaseTimes, Plan, Report};
use super::stability::{Instability, InstabilityReason};
use super::Simulation;
use crate::scene::SmoothingKind;
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::smoothing::Summary;

/// Runs `$body` with `$kernel` bound to the kernel `$kind` names, so that each loop is
/// compiled for one kernel.
macro_rules! with_kernel {
    ($kind:expr, $kernel:ident => $body:expr) => {
        match $kind {
            $crate::scene::KernelKind::CubicSpline => {
                let $kernel = &$crate::sph::kernel::CubicSpline;
                $body
            }
            $crate::scene::KernelKind::QuinticSpline => {
                let $kernel = &$crate::sph::kernel::QuinticSpline;
                $body
            }
            $crate::scene::KernelKind::WendlandC2 => {
                let $kernel = &$crate::sph::kernel::WendlandC2;
                $body
            }
            $crate::scene::KernelKind::WendlandC4 => {
                let $kernel = &$crate::sph::kernel::WendlandC4;
                $body
            }
        }
    };
}

/// What a pass found: thread 0's phase times and the closing kick's outcome.
pub(super) struct Outcome {
    /// When the pass's phases ended.
    pub times: PhaseTimes,
    /// When the slots were put back in cyclic order, if the drift broke it.
    pub reordered: Option<Instant>,
    /// The closing kick's first failing slot and next Courant step (with a kick).
    pub kick: Option<KickOutcome>,
}

impl Simulation {
    /// Runs the phases `plan` asks for on every thread of the current pool, each on the
    /// chunks of slots it claims; reorders the slots in between when the drift broke their
    /// cyclic order. Stores the solve's summary (density smoothing).
    pub(super) fn run_pass(&mut self, plan: Plan) -> Result<Outcome, Instability> {
        let threads = rayon::current_num_threads();
        {
            let ws = &mut self.workspace;
            if ws.reports.len() != threads {
                ws.reports = (0..threads)
                    .map(|_| Mutex::new(Report::default()))
                    .collect();
            }
        }
        let mut ended = with_kernel!(self.scene.sph.kernel, kernel => self.broadcast(kernel, plan));
        let mut reordered = None;
        if ended == Ended::Reorder {
            self.reorder();
            reordered = Some(Instant::now());
            let plan = Plan {
                drift: None,
                ..plan
            };
            ended = with_kernel!(self.scene.sph.kernel, kernel => self.broadcast(kernel, plan));
        }
        let reports: Vec<Report> = self
            .workspace
            .reports
            .iter_mut()
            .map(|r| std::mem::take(r.get_mut().unwrap_or_else(|e| e.into_inner())))
            .collect();
        let times = reports.first().map(|r| r.times).unwrap_or_default();
        if self.scene.sph.smoothing == SmoothingKind::Density {
            self.smoothing = Summary::default();
            for r in &reports {
                match &r.smoothing {
                    Some(Err(failure)) => {
                        let first = reports
                            .iter()
                            .filter_map(|r| r.smoothing.as_ref()?.as_ref().err())
                            .min_by_key(|f| f.slot)
                            .unwrap_or(failure);
                        return Err(self.instability(first.slot, first.error.into()));
                    }
                    Some(Ok(s)) => {
                        let total = &mut self.smoothing;
                        total.slots_per_side = total.slots_per_side.max(s.slots_per_side);
                        total.max_smoothing_length =
                            total.max_smoothing_length.max(s.max_smoothing_length);
                        total.iterations += s.iterations;
                        total.bisections += s.bisections;
                    }
                    None => {}
                }
            }
        } else {
            let largest = reports
                .iter()
                .map(|r| r.largest_smoothing_length)
                .fold(0.0, f64::max);
            self.check_support(largest)?;
        }
        let state = reports.iter().filter_map(|r| r.state).min_by_key(|s| s.0);
        self.first_failure(state)?;
        debug_assert_eq!(ended, Ended::Done);
        let kick = reports
            .iter()
            .filter_map(|r| r.kick)
            .reduce(combine_outcomes);
        Ok(Outcome {
            times,
            reordered,
            kick,
        })
    }

    /// The largest $h$ of the neighbour count checked against $L/4$: the support
    /// reaching half the ring stops the run, naming the first slot with that $h$ (or a
    /// NaN one).
    fn check_support(&self, largest: f64) -> Result<(), Instability> {
        let length = self.scene.length;
        let reach = SUPPORT * largest;
        if !(reach.is_nan() || reach >= 0.5 * length) {
            return Ok(());
        }
        let slot = self
            .particles
            .smoothing_length
            .iter()
            .position(|&h| h == largest || h.is_nan())
            .unwrap_or(0);
        let reason = if largest.is_finite() {
            InstabilityReason::SupportTooWide {
                smoothing_length: largest,
                half_length: 0.5 * length,
            }
        } else {
            InstabilityReason::SmoothingLengthNotFinite {
                smoothing_length: largest,
            }
        };
        Err(self.instability(slot, reason))
    }

    /// The slots put back in cyclic position order (counting sort), with the step's
    /// half-step values carried along.
    fn reorder(&mut self) {
        let length = self.scene.length;
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        self.last_good.keep_order(p);
        let order = self.grid.position_order(&p.position, &p.id, length);
        p.permute(order, &mut ws.scratch, &mut ws.scratch_u32);
        for field in [&mut ws.velocity_half, &mut ws.energy_half] {
            ws.scratch
                .par_iter_mut()
                .zip(order.par_iter())
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|(o, &from)| *o = field[from as usize]);
            std::mem::swap(field, &mut ws.scratch);
        }
        self.reorders += 1;
    }

    /// One broadcast of the pass `plan` with `kernel`: how thread 0's part ended (every
    /// thread decides alike once each phase is done).
    fn broadcast<K: Kernel>(&mut self, kernel: &K, plan: Plan) -> Ended {
        let sph = &self.scene.sph;
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        let n = p.len();
        let threads = rayon::current_num_threads();
        // The threads add their chunks to their reports: each pass starts from empty ones.
        for report in &mut ws.reports {
            *report.get_mut().unwrap_or_else(PoisonError::into_inner) = Report::default();
        }
        ws.ensure(n, sph.smoothing, self.reconstruction.is_some(), self.switch);
        let columns = Columns {
            position: Column::new(&mut p.position),
            velocity: Column::new(&mut p.velocity),
            specific_energy: Column::new(&mut p.specific_energy),
            velocity_half: Column::new(&mut ws.velocity_half),
            energy_half: Column::new(&mut ws.energy_half),
            smoothing_length: Column::new(&mut p.smoothing_length),
            before: Column::new(&mut ws.counts.before),
            after: Column::new(&mut ws.counts.after),
            density: Column::new(&mut p.density),
            pressure: Column::new(&mut p.pressure),
            sound_speed: Column::new(&mut p.sound_speed),
            omega: Column::new(&mut ws.omega),
            pressure_term: Column::new(&mut ws.pressure_term),
            inverse_smoothing_length: Column::new(&mut ws.inverse_smoothing_length),
            forward_extent: Column::new(&mut ws.forward_extent),
            velocity_gradient: Column::new(&mut ws.velocity_gradient),
            gradient: Column::new(&mut ws.gradient),
            gradient_norm: Column::new(&mut ws.gradient_norm),
            acceleration_gradient: Column::new(&mut ws.acceleration_gradient),
            acceleration: Column::new(&mut p.acceleration),
            energy_rate: Column::new(&mut p.energy_rate),
            signal_velocity: Column::new(&mut p.signal_velocity),
            velocity_next: Column::new(&mut ws.velocity_next),
            energy_next: Column::new(&mut ws.energy_next),
            viscosity_alpha: Column::new(&mut p.viscosity_alpha),
        };
        let pass = Pass {
            kernel,
            sph,
            length: self.scene.length,
            gas: self.gas,
            viscosity: self.viscosity,
            switch: self.switch,
            reconstruction: self.reconstruction,
            finder: self.scene.sph.finder,
            form: self.lanes,
            plan,
            id: &p.id,
            mass: &p.mass,
            previous: self.last_good.previous(),
            columns,
            claims: Claims::new(n, threads),
            reports: &ws.reports,
        };
        let ended = on_every_thread(|t, pool_threads| {
            debug_assert_eq!(pool_threads, threads);
            pass.run_thread(t)
        });
        ended[0]
    }
}
