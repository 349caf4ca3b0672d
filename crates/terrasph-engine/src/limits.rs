//! Resource limits checked before anything is allocated: a scene that would not fit in
//! memory is refused with a clear message instead of dying in the allocator.

use crate::ground::error::BuildError;

/// Memory per particle \[bytes\]: the 1018 B/particle measured for the whole step at 1M
/// particles (README, benchmarks), rounded up, plus the frame being written.
pub const BYTES_PER_PARTICLE: f64 = 1400.0;

/// Memory the operating system reports as available \[bytes\] (`MemAvailable` in
/// `/proc/meminfo`); `None` where it cannot tell.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses `particles` if their estimated memory exceeds `available` bytes.
pub fn check_memory(particles: f64, available: Option<f64>) -> Result<(), BuildError> {
    let need = particles * BYTES_PER_PARTICLE;
    match available {
        Some(available) if need > available => Err(BuildError::Memory { particles, need, available }),
        _ => Ok(()),
    }
}

/// Estimated particles of a scenario (bodies by area, walls by length × layers): the
/// scenario crate's [`terrasph_scenario::estimated_particles`], the one validation uses.
pub fn estimated_particles(s: &terrasph_scenario::Scenario) -> f64 {
    terrasph_scenario::estimated_particles(s)
}
