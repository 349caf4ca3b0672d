//! Equations of state for the weakly compressible water (Bui et al. 2007, Eqs. 24–25).

/// Tait equation of state p = B \[(ρ/ρ₀)^γ − 1\] (Bui et al. 2007, Eq. 24).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait {
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Stiffness B \[Pa\].
    pub b: f64,
    /// Exponent γ_T \[-\] (7 for water).
    pub gamma: f64,
    /// Cavitation pressure p_c \[Pa\] (≤ 0; −∞ for none): the pressure is max(Eq. 24, p_c)
    /// (docs/physics.md, Fix (cavitation), beyond the paper).
    pub p_min: f64,
}

impl Tait {
    /// From the reference sound speed: B = ρ₀ c₀² / γ (Eq. 25 with c₀ = 10 V).
    pub fn from_sound_speed(rho0: f64, c0: f64, gamma: f64) -> Self {
        Tait { rho0, b: rho0 * c0 * c0 / gamma, gamma, p_min: f64::NEG_INFINITY }
    }
    /// The same equation with the cavitation pressure `p_min` \[Pa\] (≤ 0).
    pub fn with_cavitation(self, p_min: f64) -> Self {
        Tait { p_min, ..self }
    }
    /// Pressure p(ρ) = max(B \[(ρ/ρ₀)^γ − 1\], p_c) \[Pa\] (Eq. 24; p_c of [`Tait::p_min`]).
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        (self.b * (pow(rho / self.rho0, self.gamma) - 1.0)).max(self.p_min)
    }
    /// Density below which the water has cavitated, ρ_c = ρ(p_c) \[kg/m³\] (0 without a limit).
    pub fn cavitation_density(&self) -> f64 {
        if self.cavitates() { self.density(self.p_min) } else { 0.0 }
    }
    /// Whether the water has a cavitation pressure (p_c > −∞, [`Tait::with_cavitation`]).
    #[inline]
    pub fn cavitates(&self) -> bool {
        self.p_min > f64::NEG_INFINITY
    }
    /// Density for a given pressure, the inverse of Eq. 24 \[kg/m³\]; used to start water
    /// from the hydrostatic density ρ(z) for p = ρ₀ g z (docs/physics.md, Water).
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        self.rho0 * (1.0 + p / self.b).max(1e-12).powf(1.0 / self.gamma)
    }
    /// Reference sound speed c₀ = √(γ B / ρ₀) \[m/s\].
    pub fn c0(&self) -> f64 {
        (self.gamma * self.b / self.rho0).sqrt()
    }
    /// Local sound speed c = c₀ (ρ/ρ₀)^((γ−1)/2) \[m/s\].
    #[inline(always)]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        self.c0() * pow(rho / self.rho0, 0.5 * (self.gamma - 1.0))
    }
}

/// x^e, with `powi` for whole exponents (γ_T = 7 gives x⁷ and x³: 3.5 % of a step with `powf`).
#[inline(always)]
fn pow(x: f64, e: f64) -> f64 {
    if e.fract() == 0.0 && e.abs() <= 64.0 { x.powi(e as i32) } else { x.powf(e) }
}

/// Inputs of the sound-speed rule of docs/physics.md (Fix on Eq. 25).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoundSpeedRule {
    /// Typical speed V_typ \[m/s\], if the scene states one.
    pub typical_speed: Option<f64>,
    /// Deepest water H \[m\].
    pub depth: f64,
    /// |g| \[m/s²\].
    pub gravity: f64,
    /// Body force per unit mass F other than gravity \[m/s²\] (Morris et al. 1997).
    pub body_force: f64,
    /// Kinematic viscosity ν = μ/ρ \[m²/s\].
    pub kinematic_viscosity: f64,
    /// Length scale L \[m\] of the flow (the water body's smallest extent).
    pub length: f64,
}

/// Which term of the rule set c₀.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SoundSpeedLimit {
    /// 10 V_typ (Eq. 25).
    TypicalSpeed,
    /// 10 √(2 g H): V_typ never taken as zero at rest (docs/physics.md Fix).
    FreeFall,
    /// Morris et al. (1997): c₀² ≥ ν V / (0.01 L).
    Viscous,
    /// Morris et al. (1997): c₀² ≥ F L / 0.01.
    BodyForce,
}

impl SoundSpeedRule {
    /// c₀ = max(10 max(V_typ, √(2 g H)), √(ν V/(0.01 L)), √(F L/0.01)) \[m/s\], and which term won.
    /// V in Morris's viscous term is V_typ if given, else the free-fall speed √(2gH) if g > 0,
    /// else F L²/(8ν) (the peak speed of a Poiseuille flow driven by F across L).
    pub fn c0(&self) -> (f64, SoundSpeedLimit) {
        let free_fall = (2.0 * self.gravity * self.depth).sqrt();
        let mut v = self.typical_speed.unwrap_or(0.0).max(free_fall);
        if v == 0.0 && self.kinematic_viscosity > 0.0 {
            v = self.body_force * self.length * self.length / (8.0 * self.kinematic_viscosity);
        }
        let mut best = (
            10.0 * v,
            if self.typical_speed.is_some_and(|t| t >= free_fall) {
                SoundSpeedLimit::TypicalSpeed
            } else {
                SoundSpeedLimit::FreeFall
            },
        );
        if self.length > 0.0 {
            let visc = (self.kinematic_viscosity * v / (0.01 * self.length)).sqrt();
            if visc > best.0 {
                best = (visc, SoundSpeedLimit::Viscous);
            }
            let body = (self.body_force * self.length / 0.01).sqrt();
            if body > best.0 {
                best = (body, SoundSpeedLimit::BodyForce);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tait_inverse_and_reference_state() {
        let t = Tait::from_sound_speed(1000.0, 20.0, 7.0);
        assert_eq!(t.pressure(1000.0), 0.0);
        assert!((t.c0() - 20.0).abs() < 1e-12);
        for p in [0.0, 100.0, 9810.0, 5e4] {
            assert!((t.pressure(t.density(p)) - p).abs() < 1e-9 * (1.0 + p));
        }
        // Eq. 25: B = 100 ρ₀ V² / γ for c₀ = 10 V
        let v = 2.0;
        let t = Tait::from_sound_speed(1000.0, 10.0 * v, 7.0);
        assert!((t.b - 100.0 * 1000.0 * v * v / 7.0).abs() < 1e-9);
    }

    #[test]
    fn integer_and_fractional_exponents_agree_with_powf() {
        for gamma in [7.0, 1.0, 7.5] {
            let t = Tait { rho0: 1000.0, b: 1e5, gamma, p_min: f64::NEG_INFINITY };
            for rho in [990.0, 1000.0, 1013.7] {
                let exact = 1e5 * ((rho / 1000.0f64).powf(gamma) - 1.0);
                assert!((t.pressure(rho) - exact).abs() <= 1e-12 * 1e5);
            }
        }
    }

    #[test]
    fn sound_speed_is_never_zero_at_rest() {
        let rule = SoundSpeedRule {
            typical_speed: None,
            depth: 1.0,
            gravity: 9.81,
            body_force: 0.0,
            kinematic_viscosity: 1e-6,
            length: 1.0,
        };
        let (c, why) = rule.c0();
        assert!((c - 10.0 * (2.0f64 * 9.81).sqrt()).abs() < 1e-12);
        assert_eq!(why, SoundSpeedLimit::FreeFall);
    }

    #[test]
    fn morris_rule_for_poiseuille() {
        // Morris et al. 1997: L = 1 mm, ν = 1e-6, F = 2e-4, V = F L²/(8ν) = 2.5e-5 m/s: the
        // body-force term c² = F L/0.01 = 2e-5 (c = 4.5e-3 m/s) beats νV/(0.01 L) = 2.5e-6
        // and (10 V)² = 6.25e-8.
        let rule = SoundSpeedRule {
            typical_speed: None,
            depth: 0.0,
            gravity: 0.0,
            body_force: 2e-4,
            kinematic_viscosity: 1e-6,
            length: 1e-3,
        };
        let (c, why) = rule.c0();
        assert_eq!(why, SoundSpeedLimit::BodyForce);
        assert!((c - (2e-4f64 * 1e-3 / 0.01).sqrt()).abs() < 1e-15);
    }
}
