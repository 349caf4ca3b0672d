//! Isotropic linear elasticity of the soil skeleton (docs/physics.md, "Soil", **Fix** on K and G).
//!
//! The paper (Bui et al. 2007, below Eq. 27) takes the bulk modulus K as ten times the largest
//! initial pressure and, independently, a Young's modulus E for the shear modulus. That pair is
//! not a consistent isotropic material (see [`ElasticParams::from_bulk_young`]). The default here
//! derives both K and G from E and Poisson's ratio ν_P ([`ElasticParams::from_young_poisson`]).

use serde::{Deserialize, Serialize};
use std::fmt;

/// Isotropic elastic moduli of the soil skeleton.
///
/// Invariant expected by the constitutive update: `bulk > 0`, `shear > 0`, both finite
/// (check with [`ElasticParams::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElasticParams {
    /// Bulk modulus K, Pa.
    pub bulk: f64,
    /// Shear modulus G, Pa.
    pub shear: f64,
}

/// Why a set of elastic constants was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ElasticError {
    /// K and E given together imply a Poisson's ratio outside the accepted range [0, 0.5).
    ImpliedPoissonOutOfRange {
        /// Bulk modulus K given, Pa.
        bulk: f64,
        /// Young's modulus E given, Pa.
        young: f64,
        /// The implied ν_P = (3K − E) / (6K), dimensionless.
        implied_poisson: f64,
    },
    /// A modulus is not a positive finite number.
    NotPositive {
        /// Which modulus ("bulk modulus K", "shear modulus G", "Young's modulus E").
        name: &'static str,
        /// The value given, Pa.
        value: f64,
    },
}

impl fmt::Display for ElasticError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ElasticError::ImpliedPoissonOutOfRange { bulk, young, implied_poisson } => write!(
                f,
                "bulk modulus K = {bulk} Pa with Young's modulus E = {young} Pa implies \
                 Poisson's ratio ν = (3K − E)/(6K) = {implied_poisson}, outside [0, 0.5); \
                 give E and ν instead (K = E/(3(1 − 2ν)), G = E/(2(1 + ν)))"
            ),
            ElasticError::NotPositive { name, value } => {
                write!(f, "{name} must be a positive finite number, got {value} Pa")
            }
        }
    }
}

impl std::error::Error for ElasticError {}

impl ElasticParams {
    /// Moduli from Young's modulus E (Pa) and Poisson's ratio ν (dimensionless):
    /// K = E / (3(1 − 2ν)), G = E / (2(1 + ν)) (docs/physics.md, Soil, **Fix** to Bui et al. 2007,
    /// Eq. 27). This is the default. Meaningful for E > 0 and −1 < ν < 0.5; the result is not
    /// checked here (use [`ElasticParams::validate`]).
    pub fn from_young_poisson(young: f64, poisson: f64) -> Self {
        ElasticParams { bulk: young / (3.0 * (1.0 - 2.0 * poisson)), shear: young / (2.0 * (1.0 + poisson)) }
    }

    /// The paper's variant: bulk modulus K (Pa) given directly (Bui et al. 2007, below Eq. 27:
    /// K = 10 × the largest initial pressure) together with Young's modulus E (Pa).
    ///
    /// The pair implies ν = (3K − E) / (6K) and G = 3KE / (9K − E). Returns an error naming the
    /// implied ν unless 0 ≤ ν < 0.5 (a negative ν is mathematically admissible down to −1 but is
    /// not a soil, and below −1 G is negative). With the paper's numbers K ≈ 53 kPa and
    /// E = 150 MPa the implied ν is ≈ −471 (G < 0): rejected. (docs/physics.md's "ν_P ≈ −1" is the
    /// different pair K ≈ 53 kPa with G = E/(2(1 + 0.3)) ≈ 58 MPa, see
    /// [`ElasticParams::implied_poisson`].)
    pub fn from_bulk_young(bulk: f64, young: f64) -> Result<Self, ElasticError> {
        if !(bulk.is_finite() && bulk > 0.0) {
            return Err(ElasticError::NotPositive { name: "bulk modulus K", value: bulk });
        }
        if !(young.is_finite() && young > 0.0) {
            return Err(ElasticError::NotPositive { name: "Young's modulus E", value: young });
        }
        let implied_poisson = (3.0 * bulk - young) / (6.0 * bulk);
        if !(0.0..0.5).contains(&implied_poisson) {
            return Err(ElasticError::ImpliedPoissonOutOfRange { bulk, young, implied_poisson });
        }
        // G = 3KE / (9K − E), from E = 9KG / (3K + G); ν ≥ 0 means E ≤ 3K, so 9K − E ≥ 6K > 0.
        Ok(ElasticParams { bulk, shear: 3.0 * bulk * young / (9.0 * bulk - young) })
    }

    /// Poisson's ratio implied by K and G, ν = (3K − 2G) / (2(3K + G)), dimensionless.
    pub fn implied_poisson(&self) -> f64 {
        (3.0 * self.bulk - 2.0 * self.shear) / (2.0 * (3.0 * self.bulk + self.shear))
    }

    /// Young's modulus implied by K and G, E = 9KG / (3K + G), Pa.
    pub fn implied_young(&self) -> f64 {
        9.0 * self.bulk * self.shear / (3.0 * self.bulk + self.shear)
    }

    /// Lamé's first parameter λ = K − 2G/3, Pa (Hooke's law σ = λ tr(ε) δ + 2G ε).
    pub fn lame_lambda(&self) -> f64 {
        self.bulk - 2.0 * self.shear / 3.0
    }

    /// P-wave (constrained) modulus M = K + 4G/3, Pa.
    pub fn p_wave_modulus(&self) -> f64 {
        self.bulk + 4.0 * self.shear / 3.0
    }

    /// Soil sound speed for the time step and the artificial viscosity, the P-wave speed
    /// c_s = √((K + 4G/3) / ρ0) in m/s, with ρ0 the reference density in kg/m³
    /// (docs/physics.md, Soil; used in Bui et al. 2007, Eqs. 38–40 and 48).
    pub fn p_wave_speed(&self, rho0: f64) -> f64 {
        (self.p_wave_modulus() / rho0).sqrt()
    }

    /// K and G both multiplied by `factor` (dimensionless), so ν is kept: docs/physics.md's
    /// **Fix** option of a softer E for a larger time step (c_s scales with √factor).
    pub fn scaled(&self, factor: f64) -> Self {
        ElasticParams { bulk: self.bulk * factor, shear: self.shear * factor }
    }

    /// Checks that K and G are positive and finite.
    pub fn validate(&self) -> Result<(), ElasticError> {
        if !(self.bulk.is_finite() && self.bulk > 0.0) {
            return Err(ElasticError::NotPositive { name: "bulk modulus K", value: self.bulk });
        }
        if !(self.shear.is_finite() && self.shear > 0.0) {
            return Err(ElasticError::NotPositive { name: "shear modulus G", value: self.shear });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn young_poisson_round_trip() {
        // The paper's soil: E = 150 MPa, ν = 0.3 (Bui et al. 2007, §3).
        let e = ElasticParams::from_young_poisson(150e6, 0.3);
        assert!(rel(e.bulk, 125e6) < 1e-14, "K = {}", e.bulk);
        assert!(rel(e.shear, 150e6 / 2.6) < 1e-14, "G = {}", e.shear);
        assert!(rel(e.implied_poisson(), 0.3) < 1e-14);
        assert!(rel(e.implied_young(), 150e6) < 1e-14);
        assert!(rel(e.lame_lambda(), 150e6 * 0.3 / (1.3 * 0.4)) < 1e-14);
        e.validate().unwrap();
    }

    #[test]
    fn p_wave_speed_of_the_paper_soil() {
        // docs/physics.md, time integration: c_s ≈ 270 m/s for E = 150 MPa, ν = 0.3, ρ = 2700.
        let e = ElasticParams::from_young_poisson(150e6, 0.3);
        let m = 125e6 + 4.0 / 3.0 * 150e6 / 2.6;
        assert!(rel(e.p_wave_modulus(), m) < 1e-14);
        let c = e.p_wave_speed(2700.0);
        assert!(rel(c, (m / 2700.0).sqrt()) < 1e-14);
        assert!((270.0..277.0).contains(&c), "c_s = {c}");
    }

    #[test]
    fn scaled_keeps_poisson() {
        let e = ElasticParams::from_young_poisson(150e6, 0.3);
        let s = e.scaled(0.01);
        assert!(rel(s.bulk, 1.25e6) < 1e-14);
        assert!(rel(s.implied_poisson(), 0.3) < 1e-13);
        assert!(rel(s.p_wave_speed(2700.0), 0.1 * e.p_wave_speed(2700.0)) < 1e-13);
    }

    #[test]
    fn bulk_young_accepts_a_consistent_pair() {
        let k = 125e6;
        let e = ElasticParams::from_bulk_young(k, 150e6).unwrap();
        assert!(rel(e.implied_poisson(), 0.3) < 1e-13);
        assert!(rel(e.shear, 150e6 / 2.6) < 1e-13);
    }

    /// Test 8: the paper's K = 10 p_max ≈ 53 kPa with E = 150 MPa is rejected and the message
    /// names the implied ν ≈ −471. docs/physics.md's "ν_P ≈ −1" is the (K, G) pair with G taken
    /// from E and ν = 0.3: checked via `implied_poisson`.
    #[test]
    fn bulk_young_rejects_the_papers_pair() {
        let k = 53e3;
        let young = 150e6;
        let err = ElasticParams::from_bulk_young(k, young).unwrap_err();
        let nu = (3.0 * k - young) / (6.0 * k);
        assert!((nu + 471.198).abs() < 1e-3, "ν = {nu}");
        match err {
            ElasticError::ImpliedPoissonOutOfRange { implied_poisson, .. } => {
                assert_eq!(implied_poisson, nu)
            }
            other => panic!("unexpected error {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.contains(&nu.to_string()), "message {msg:?} lacks ν = {nu}");
        assert!(msg.contains("-471.198"), "{msg}");

        // The docs/physics.md reading: K ≈ 53 kPa against G = E/(2(1 + 0.3)) ≈ 58 MPa.
        let paper = ElasticParams { bulk: k, shear: young / 2.6 };
        let nu_kg = paper.implied_poisson();
        assert!((nu_kg + 0.9959).abs() < 1e-3, "ν(K, G) = {nu_kg}");
        assert!(nu_kg > -1.0);
    }

    #[test]
    fn bulk_young_rejects_small_negative_and_incompressible() {
        // E slightly above 3K: ν slightly negative.
        let err = ElasticParams::from_bulk_young(1e6, 3.6e6).unwrap_err();
        let nu: f64 = (3e6 - 3.6e6) / 6e6;
        assert!((nu + 0.1).abs() < 1e-12);
        assert!(err.to_string().contains(&nu.to_string()), "{err}");
        // ν → 0.5 needs E → 0, which is rejected as a non-positive modulus.
        assert!(matches!(ElasticParams::from_bulk_young(1e6, 0.0), Err(ElasticError::NotPositive { .. })));
        assert!(matches!(ElasticParams::from_bulk_young(-1.0, 1e6), Err(ElasticError::NotPositive { .. })));
        assert!(ElasticParams { bulk: 1.0, shear: f64::NAN }.validate().is_err());
    }
}
