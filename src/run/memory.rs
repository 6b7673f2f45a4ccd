//! Memory check before a run allocates its particles.
//!
//! A run holds per particle: the state, 11 `f64` and 2 `u32` columns (96 bytes); the
//! integrator's workspace and force workspace (44 bytes); the copy of the state at the
//! start of each step (the 64 bytes a step cannot recompute); the cell grid's counting
//! sort (16 bytes); and, while a snapshot is written, the column being copied into its
//! file-backed memory map (each large column leaves the resident set once written;
//! below $2^{20}$ particles also the background writer's copy of the state, 96 bytes).
//! The peak resident size measured for one step of the seed scene (k = 16) was 215
//! bytes per particle at $N = 4 \times 10^6$, and 214 at $N = 3.6 \times 10^6$ with
//! k = 64 over three snapshots (docs/limits.md, "Large N and memory"); the estimate
//! $N \times$ [`BYTES_PER_PARTICLE`] is compared with `MemAvailable` in `/proc/meminfo`
//! (where there is one).

/// Bytes a run needs per particle: the measured peak resident size, rounded up.
pub const BYTES_PER_PARTICLE: u64 = 232;

/// Not enough memory for the requested particle count.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "`particles` = {particles} needs about {needed_gib:.2} GiB ({BYTES_PER_PARTICLE} bytes per \
     particle), but only {available_gib:.2} GiB are available (MemAvailable in /proc/meminfo); \
     use at most {max_particles} particles",
    needed_gib = *needed as f64 / GIB,
    available_gib = *available as f64 / GIB
)]
pub struct MemoryError {
    /// The particle count asked for.
    pub particles: usize,
    /// Estimated bytes needed.
    pub needed: u64,
    /// Bytes available.
    pub available: u64,
    /// The largest particle count that fits.
    pub max_particles: u64,
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Estimated bytes for a run of `particles` particles.
pub fn bytes_needed(particles: usize) -> u64 {
    (particles as u64).saturating_mul(BYTES_PER_PARTICLE)
}

/// `MemAvailable` from `/proc/meminfo`, in bytes, if the system reports it.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_mem_available(&text)
}

fn parse_mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Refuses `particles` if the estimate exceeds `available` bytes (`None`: unknown, so
/// nothing is refused).
pub fn check(particles: usize, available: Option<u64>) -> Result<(), MemoryError> {
    let needed = bytes_needed(particles);
    match available {
        Some(available) if needed > available => Err(MemoryError {
            particles,
            needed,
            available,
            max_particles: available / BYTES_PER_PARTICLE,
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_meminfo() {
        let text = "MemTotal:       24683612 kB\nMemFree:  1 kB\nMemAvailable:   23965276 kB\n";
        assert_eq!(parse_mem_available(text), Some(23965276 * 1024));
        assert_eq!(parse_mem_available("MemTotal: 5 kB\n"), None);
    }

    #[test]
    fn refuses_what_does_not_fit() {
        let gib = 1u64 << 30;
        assert!(check(10_000_000, Some(4 * gib)).is_ok());
        let err = check(10_000_000, Some(gib)).unwrap_err();
        assert_eq!(err.max_particles, gib / BYTES_PER_PARTICLE);
        let message = err.to_string();
        assert!(message.contains("`particles` = 10000000"), "{message}");
        assert!(
            message.contains("2.16 GiB") && message.contains("1.00 GiB"),
            "{message}"
        );
        assert!(check(usize::MAX, None).is_ok());
    }
}
