//! The repulsive ghost-particle line of a solid wall (Bui et al. 2007, Eq. 43;
//! Monaghan 1994).

/// Lennard-Jones-like repulsion per unit mass \[m/s²\]:
/// F = D \[(r₀/r)^{n1} − (r₀/r)^{n2}\] x/r² for r ≤ r₀, else 0, n1 = 12, n2 = 6 (Eq. 43;
/// the extracted text shows the condition reversed, which would attract).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepulsiveWall {
    /// Strength D \[m²/s²\]; docs/physics.md Fix: D ≥ max(V², 5 g H), never ~V² that vanishes at rest.
    pub strength: f64,
    /// Cut-off r₀ \[m\], about the initial spacing.
    pub r0: f64,
}

impl RepulsiveWall {
    /// The scalar factor f with F = f x (x = x_particle − x_ghost) \[1/s²\].
    #[inline(always)]
    pub fn factor(&self, r2: f64) -> f64 {
        if r2 >= self.r0 * self.r0 || r2 <= 0.0 {
            return 0.0;
        }
        let q2 = self.r0 * self.r0 / r2; // (r₀/r)²
        let q6 = q2 * q2 * q2;
        self.strength * (q6 * q6 - q6) / r2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repels_inside_r0_and_vanishes_outside() {
        let w = RepulsiveWall { strength: 50.0, r0: 0.01 };
        assert_eq!(w.factor(0.011f64.powi(2)), 0.0);
        assert_eq!(w.factor(0.01f64.powi(2)), 0.0);
        assert!(w.factor(0.009f64.powi(2)) > 0.0);
        // grows steeply as the particle approaches the wall
        assert!(w.factor(0.005f64.powi(2)) > 100.0 * w.factor(0.009f64.powi(2)));
    }
}
