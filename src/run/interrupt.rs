//! Stopping a run cleanly on SIGINT or SIGTERM.
//!
//! [`Interrupt::on_termination_signals`] replaces the default action of both signals
//! (end the process, writing nothing) by setting a flag to the signal's number; the
//! run loop reads it with one relaxed atomic load before each step and, once it is
//! set, stops there, writes the state as `interrupted_step_NNNNNN.npy` (atomically, like
//! every snapshot) and reports it with the command that continues the run
//! ([`crate::run::RunError::Interrupted`]). A second signal ends the process at once
//! with the conventional status $128 + n$ (130 for SIGINT, 143 for SIGTERM): a write
//! it cuts short leaves only a temporary file, never a partial snapshot.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM};

/// A flag that a termination signal sets; cheap to poll.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<AtomicUsize>);

/// The file name of the state written when a run is interrupted after step `step`.
pub fn interrupted_name(step: u64) -> String {
    format!("interrupted_step_{step:06}.npy")
}

/// A signal's name, e.g. `SIGINT`.
pub fn signal_name(signal: i32) -> String {
    match signal {
        SIGINT => "SIGINT".to_string(),
        SIGTERM => "SIGTERM".to_string(),
        other => format!("signal {other}"),
    }
}

impl Interrupt {
    /// A flag that nothing sets but [`Interrupt::raise`].
    pub fn new() -> Interrupt {
        Interrupt::default()
    }

    /// A flag set by SIGINT and SIGTERM, for the rest of the process; a second signal
    /// ends the process at once with status $128 + n$.
    pub fn on_termination_signals() -> std::io::Result<Interrupt> {
        let interrupt = Interrupt::new();
        let armed = Arc::new(AtomicBool::new(false));
        for signal in [SIGINT, SIGTERM] {
            // Order matters: the shutdown must look at `armed` before the first signal
            // sets it.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                Arc::clone(&armed),
            )?;
            signal_hook::flag::register(signal, Arc::clone(&armed))?;
            signal_hook::flag::register_usize(signal, Arc::clone(&interrupt.0), signal as usize)?;
        }
        Ok(interrupt)
    }

    /// The signal that arrived, if any (a relaxed load).
    #[inline]
    pub fn signal(&self) -> Option<i32> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            signal => Some(signal as i32),
        }
    }

    /// Sets the flag as `signal` would.
    pub fn raise(&self, signal: i32) {
        self.0.store(signal as usize, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_holds_the_signal() {
        let interrupt = Interrupt::new();
        assert_eq!(interrupt.signal(), None);
        interrupt.clone().raise(SIGTERM);
        assert_eq!(interrupt.signal(), Some(15));
        assert_eq!(signal_name(2), "SIGINT");
        assert_eq!(signal_name(15), "SIGTERM");
        assert_eq!(interrupted_name(42), "interrupted_step_000042.npy");
    }
}
