//! Time-step criteria (Bui et al. 2007, Eqs. 48–50), recomputed every step.

use serde::Serialize;

/// Which criterion limited a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Hash, PartialOrd, Ord)]
pub enum StepLimit {
    /// CFL on the sound speed, Δt ≤ C h/(c + 0.6(α c + β max φ)) (Eq. 48, Monaghan's form).
    Cfl,
    /// Body force, Δt ≤ C √(h/|f|) (Eq. 49).
    Force,
    /// Viscous diffusion, Δt ≤ 0.125 h²/ν (Eq. 50).
    Viscous,
    /// Seepage drag, Δt ≤ 0.5/rate (docs/physics.md, soil–water interaction).
    Drag,
    /// The scene's `time.dt_max`.
    Max,
    /// The scene's `time.dt_fixed` (no criterion applied).
    Fixed,
    /// Shortened to land on the end time.
    EndTime,
}

/// Running minimum over particles of the step criteria.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBound {
    /// Smallest allowed Δt so far \[s\].
    pub dt: f64,
    /// Which criterion set it.
    pub limit: StepLimit,
}

impl StepLimit {
    /// A phrase for messages.
    pub fn describe(&self) -> &'static str {
        match self {
            StepLimit::Cfl => "the sound-speed CFL condition (Eq. 48)",
            StepLimit::Force => "the force condition (Eq. 49)",
            StepLimit::Viscous => "the viscous condition (Eq. 50)",
            StepLimit::Drag => "the seepage drag",
            StepLimit::Max => "time.dt_max",
            StepLimit::Fixed => "time.dt_fixed (a forced step)",
            StepLimit::EndTime => "the end time",
        }
    }
}

impl StepBound {
    /// No bound yet.
    pub const NONE: StepBound = StepBound { dt: f64::INFINITY, limit: StepLimit::Cfl };
    /// Keep the smaller of two bounds (ties keep `self`, so reductions are deterministic).
    #[inline]
    pub fn min(self, other: StepBound) -> StepBound {
        if other.dt < self.dt { other } else { self }
    }
    /// Tighten with a candidate.
    #[inline]
    pub fn with(self, dt: f64, limit: StepLimit) -> StepBound {
        self.min(StepBound { dt, limit })
    }
}

/// Δt bound of one particle: CFL (Eq. 48) with Monaghan's artificial-viscosity correction,
/// force (Eq. 49) and viscous (Eq. 50) criteria. Units: h \[m\], c \[m/s\], |a| \[m/s²\], ν \[m²/s\].
#[inline]
pub fn particle_bound(
    cfl: f64,
    h: f64,
    c: f64,
    alpha: f64,
    beta: f64,
    max_phi: f64,
    accel: f64,
    nu: f64,
) -> StepBound {
    let mut b = StepBound::NONE.with(cfl * h / (c + 0.6 * (alpha * c + beta * max_phi)), StepLimit::Cfl);
    if accel > 0.0 {
        b = b.with(cfl * (h / accel).sqrt(), StepLimit::Force);
    }
    if nu > 0.0 {
        b = b.with(0.125 * h * h / nu, StepLimit::Viscous);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_tightest_criterion() {
        let b = particle_bound(0.25, 0.01, 30.0, 0.0, 0.0, 0.0, 9.81, 1e-6);
        assert_eq!(b.limit, StepLimit::Cfl);
        assert!((b.dt - 0.25 * 0.01 / 30.0).abs() < 1e-15);
        let b = particle_bound(0.25, 0.01, 1.0, 0.0, 0.0, 0.0, 1e4, 0.0);
        assert_eq!(b.limit, StepLimit::Force);
        let b = particle_bound(0.25, 1e-5, 1e-3, 0.0, 0.0, 0.0, 0.0, 1e-6);
        assert_eq!(b.limit, StepLimit::Viscous);
    }
}
