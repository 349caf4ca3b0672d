//! Drucker–Prager matched to Mohr–Coulomb in plane strain (Bui et al. 2008, "Lagrangian
//! meshfree particles method (SPH) for large deformation and failure flows of geomaterial
//! using elastic–plastic soil constitutive model", IJNAMG 32:1537–1570; the form given in
//! docs/physics.md, Soil). Valid in 2D plane strain and in 3D.
//!
//! - f = α_φ I₁ + √J2 − k_c (Pa), I₁ = tr σ (tension positive), J2 = ½ s:s;
//! - α_φ = tan φ / √(9 + 12 tan² φ) (dimensionless), k_c = 3c / √(9 + 12 tan² φ) (Pa).
//!
//! The return follows Bui et al. 2008's two-step treatment (their "tension cracking" and
//! "stress-scaling back" procedures; equation numbers of that paper are not quoted here
//! because its text is not in `seed/`):
//! 1. tension cut-off: when α_φ I₁ − k_c > 0 the state is beyond the apex of the cone and is
//!    put at the apex, s = 0, I₁ = k_c/α_φ (i.e. p = −c cot φ, the same apex as Mohr–Coulomb);
//! 2. radial scaling: when f > 0, s ← r s with r = (k_c − α_φ I₁)/√J2 ∈ [0, 1), I₁ kept.
//!
//! For φ = 0, α_φ = 0 and k_c = c: a von Mises cylinder that yields at √J2 = c (in simple
//! shear at τ = c, like Tresca), with no apex and no cut-off when c > 0.
//!
//! The match: in plane strain, with associated flow, plastic ε̇_zz = 0 requires
//! ∂f/∂σzz = α_φ + s_zz/(2√J2) = 0; on that family of states f = 0 is exactly
//! τ* = c cos φ + p* sin φ (see the tests of [`super::SoilModel`]).

use crate::SymTensor;
use serde::{Deserialize, Serialize};

/// Drucker–Prager yield cone, see the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DruckerPrager {
    /// Friction coefficient α_φ, dimensionless (≥ 0).
    pub alpha_phi: f64,
    /// Cohesion coefficient k_c, Pa (≥ 0).
    pub k_c: f64,
    /// Dilatancy coefficient α_ψ = tan ψ / √(9 + 12 tan² ψ), dimensionless, 0 ≤ α_ψ ≤ α_φ:
    /// the plastic potential is g = α_ψ I₁ + √J2 (Bui et al. 2008). 0: no dilatancy.
    #[serde(default)]
    pub alpha_psi: f64,
}

impl DruckerPrager {
    /// The cone matched to Mohr–Coulomb (cohesion c in Pa, friction angle φ in rad) in plane
    /// strain: α_φ = tan φ / √(9 + 12 tan² φ), k_c = 3c / √(9 + 12 tan² φ)
    /// (Bui et al. 2008, IJNAMG 32:1537, plane-strain matching; docs/physics.md, Soil).
    pub fn from_mohr_coulomb(cohesion: f64, friction_angle: f64) -> Self {
        let t = friction_angle.tan();
        let d = (9.0 + 12.0 * t * t).sqrt();
        DruckerPrager { alpha_phi: t / d, k_c: 3.0 * cohesion / d, alpha_psi: 0.0 }
    }

    /// The same cone with the dilatancy angle ψ (rad) in the plastic potential
    /// g = α_ψ I₁ + √J2, α_ψ = tan ψ / √(9 + 12 tan² ψ) (Bui et al. 2008; ψ = φ is associated).
    pub fn with_dilatancy(mut self, dilatancy_angle: f64) -> Self {
        let t = dilatancy_angle.tan();
        self.alpha_psi = t / (9.0 + 12.0 * t * t).sqrt();
        self
    }

    /// Yield function f = α_φ I₁ + √J2 − k_c, Pa; f ≤ 0 inside (Bui et al. 2008).
    pub fn yield_value(&self, stress: &SymTensor) -> f64 {
        self.alpha_phi * stress.trace() + stress.j2().sqrt() - self.k_c
    }

    /// Apex (tension cut-off) pressure p_apex = −k_c/(3α_φ) = −c cot φ, Pa; 0 when k_c = 0,
    /// −∞ (no apex) when α_φ = 0 and k_c > 0.
    pub fn apex_pressure(&self) -> f64 {
        if self.k_c == 0.0 {
            0.0
        } else if self.alpha_phi == 0.0 {
            f64::NEG_INFINITY
        } else {
            -self.k_c / (3.0 * self.alpha_phi)
        }
    }

    /// The apex state σ = −p_apex δ = (k_c/(3α_φ)) δ (Pa), I₁ = k_c/α_φ; zero when k_c = 0.
    pub fn apex_stress(&self) -> SymTensor {
        let p_apex = self.apex_pressure();
        if p_apex.is_finite() { SymTensor::isotropic(-p_apex + 0.0) } else { SymTensor::ZERO }
    }

    /// True when f ≤ 0 and σ is not beyond the apex (p ≥ p_apex): exactly the states
    /// [`DruckerPrager::return_to_surface`] leaves untouched.
    pub fn is_admissible(&self, stress: &SymTensor) -> bool {
        let limit = self.k_c - self.alpha_phi * stress.trace();
        limit >= 0.0 && stress.j2().sqrt() <= limit && stress.pressure() >= self.apex_pressure()
    }

    /// Return to the cone (Bui et al. 2008, tension cracking then stress scaling):
    /// 1. if α_φ I₁ − k_c > 0 (or p < p_apex, which also covers c = 0 = φ), the apex state;
    /// 2. else if f > 0, s ← r s with r = (k_c − α_φ I₁)/√J2 ∈ [0, 1), I₁ kept;
    /// 3. else σ unchanged (bit-identical).
    ///
    /// Afterwards f = 0 to round-off for any state that was changed.
    pub fn return_to_surface(&self, stress: SymTensor) -> SymTensor {
        let i1 = stress.trace();
        let limit = self.k_c - self.alpha_phi * i1; // radius of the cone at this I₁, Pa
        if limit < 0.0 || stress.pressure() < self.apex_pressure() {
            return self.apex_stress();
        }
        let sqrt_j2 = stress.j2().sqrt();
        if sqrt_j2 <= limit {
            return stress;
        }
        let r = limit / sqrt_j2; // 0 ≤ r < 1
        SymTensor::isotropic(i1 / 3.0) + stress.deviator() * r
    }

    /// Return mapping with the non-associated potential g = α_ψ I₁ + √J2 (Bui et al. 2008),
    /// for bulk modulus `k` and shear modulus `g` (Pa). From a trial state with f > 0 the
    /// plastic multiplier is Δλ = f / (G + 9 K α_φ α_ψ); the plastic strain
    /// Δλ (α_ψ δ + s/(2√J2)) takes √J2 ← √J2 − G Δλ and I₁ ← I₁ − 9 K α_ψ Δλ, so that f = 0
    /// afterwards (the soil dilates and its mean stress rises by 3 K α_ψ Δλ). A return that
    /// would pass the apex, and a trial state beyond it, go to the apex. With α_ψ = 0 this is
    /// [`DruckerPrager::return_to_surface`].
    pub fn return_dilatant(&self, stress: SymTensor, k: f64, g: f64) -> SymTensor {
        if self.alpha_psi == 0.0 {
            return self.return_to_surface(stress);
        }
        let i1 = stress.trace();
        if self.k_c - self.alpha_phi * i1 < 0.0 || stress.pressure() < self.apex_pressure() {
            return self.apex_stress();
        }
        let sqrt_j2 = stress.j2().sqrt();
        let f = self.alpha_phi * i1 + sqrt_j2 - self.k_c;
        if f <= 0.0 {
            return stress;
        }
        let dlambda = f / (g + 9.0 * k * self.alpha_phi * self.alpha_psi);
        let new_sqrt_j2 = sqrt_j2 - g * dlambda;
        let new_i1 = i1 - 9.0 * k * self.alpha_psi * dlambda;
        if new_sqrt_j2 <= 0.0 {
            return self.apex_stress();
        }
        SymTensor::isotropic(new_i1 / 3.0) + stress.deviator() * (new_sqrt_j2 / sqrt_j2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constitutive::test_support::{bits, stress_scale};
    use proptest::prelude::*;

    #[test]
    fn coefficients() {
        let dp = DruckerPrager::from_mohr_coulomb(10e3, 30f64.to_radians());
        let t = 30f64.to_radians().tan();
        let d = (9.0 + 12.0 * t * t).sqrt(); // √13 at 30°
        assert!((d - 13f64.sqrt()).abs() < 1e-12);
        assert!((dp.alpha_phi - t / d).abs() < 1e-15);
        assert!((dp.k_c - 30e3 / d).abs() < 1e-9);
        // The apex is the Mohr–Coulomb one, p = −c cot φ.
        assert!((dp.apex_pressure() + 10e3 / t).abs() < 1e-8);
        let dp0 = DruckerPrager::from_mohr_coulomb(20e3, 0.0);
        assert_eq!((dp0.alpha_phi, dp0.k_c), (0.0, 20e3));
        assert_eq!(dp0.apex_pressure(), f64::NEG_INFINITY);
    }

    /// Test 6 (Drucker–Prager): φ = 0 yields at √J2 = c (simple shear τ = c) at any pressure,
    /// tensile included, with no cut-off.
    #[test]
    fn von_mises_limit_for_zero_friction() {
        let c = 20e3;
        let dp = DruckerPrager::from_mohr_coulomb(c, 0.0);
        for p in [-5e5, 0.0, 1e5, 1e8] {
            let shear = |tau: f64| SymTensor { xy: tau, ..SymTensor::isotropic(-p) };
            assert!((dp.yield_value(&shear(c))).abs() <= 1e-9 * c);
            let inside = shear(0.9 * c);
            assert_eq!(bits(&dp.return_to_surface(inside)), bits(&inside));
            let ret = dp.return_to_surface(shear(3.0 * c));
            assert!((ret.xy - c).abs() <= 1e-9 * c.max(p.abs()), "τ = {}", ret.xy);
            assert!((ret.pressure() - p).abs() <= 1e-9 * c.max(p.abs()));
        }
    }

    /// The dilatant return lands on the cone, moves I₁ by exactly −9Kα_ψΔλ against the
    /// √J2 drop of GΔλ (the flow direction of g = α_ψ I₁ + √J2), and with ψ = 0 is the
    /// radial return bit for bit.
    #[test]
    fn dilatant_return_lands_on_the_cone_along_the_potential() {
        let (k, g) = (8e6, 3e6);
        let phi = 30f64.to_radians();
        let dp = DruckerPrager::from_mohr_coulomb(5e3, phi).with_dilatancy(phi / 2.0);
        let t = (phi / 2.0).tan();
        assert!((dp.alpha_psi - t / (9.0 + 12.0 * t * t).sqrt()).abs() < 1e-15);
        let trial = SymTensor { xx: -2e4, yy: -8e4, zz: -3e4, xy: 4e4, ..SymTensor::ZERO };
        let f = dp.yield_value(&trial);
        assert!(f > 0.0);
        let ret = dp.return_dilatant(trial, k, g);
        assert!(dp.yield_value(&ret).abs() <= 1e-9 * 1e5, "f = {}", dp.yield_value(&ret));
        let dl = f / (g + 9.0 * k * dp.alpha_phi * dp.alpha_psi);
        assert!((ret.trace() - (trial.trace() - 9.0 * k * dp.alpha_psi * dl)).abs() < 1e-6);
        assert!((ret.j2().sqrt() - (trial.j2().sqrt() - g * dl)).abs() < 1e-6);
        // the mean stress became more compressive: dilatancy
        assert!(ret.pressure() > trial.pressure());
        let radial = DruckerPrager::from_mohr_coulomb(5e3, phi);
        assert_eq!(bits(&radial.return_dilatant(trial, k, g)), bits(&radial.return_to_surface(trial)));
        let inside = SymTensor { xy: 1e3, ..SymTensor::isotropic(-1e5) };
        assert_eq!(bits(&dp.return_dilatant(inside, k, g)), bits(&inside));
    }

    #[test]
    fn tension_cut_off_goes_to_the_apex() {
        let dp = DruckerPrager::from_mohr_coulomb(10e3, 30f64.to_radians());
        let apex = dp.apex_stress();
        assert!((apex.trace() - dp.k_c / dp.alpha_phi).abs() < 1e-8);
        assert!(dp.yield_value(&apex).abs() < 1e-9 * dp.k_c);
        let beyond = SymTensor { xy: 1e3, ..SymTensor::isotropic(1e5) };
        assert_eq!(dp.return_to_surface(beyond), apex);
    }

    fn criterion() -> impl Strategy<Value = DruckerPrager> {
        (prop_oneof![Just(0.0), 0.0..5e4f64], prop_oneof![Just(0.0), Just(19.8), 0.0..45.0f64])
            .prop_map(|(c, phi_deg)| DruckerPrager::from_mohr_coulomb(c, phi_deg.to_radians()))
    }

    fn state() -> impl Strategy<Value = SymTensor> {
        ((-1e6..1e6f64, -1e6..1e6f64, -1e6..1e6f64), (-5e5..5e5f64, -5e5..5e5f64, -5e5..5e5f64))
            .prop_map(|((xx, yy, zz), (xy, yz, xz))| SymTensor { xx, yy, zz, xy, yz, xz })
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 2000,
            failure_persistence: None, // no regression files outside this module
            ..ProptestConfig::default()
        })]

        /// Test 3 (Drucker–Prager, full 3D states): a state beyond the cone returns onto it,
        /// |f| ≤ 1e-9·scale, never beyond it nor beyond the apex, radially (I₁ kept, s scaled
        /// by r ≥ 0) unless at the apex; an admissible state is bit-identical; idempotent.
        #[test]
        fn return_lands_on_the_surface(dp in criterion(), s in state()) {
            let ret = dp.return_to_surface(s);
            let scale = stress_scale(&s, dp.k_c).max(stress_scale(&ret, 0.0));
            let f = dp.yield_value(&ret);
            prop_assert!(f <= 1e-9 * scale, "beyond the surface: f = {f}");
            prop_assert!(ret.pressure() >= dp.apex_pressure() - 1e-12 * scale);
            if dp.is_admissible(&s) {
                prop_assert_eq!(bits(&ret), bits(&s));
            } else {
                prop_assert!(f.abs() <= 1e-9 * scale, "not on the surface: f = {}", f);
                if ret != dp.apex_stress() {
                    prop_assert!((ret.trace() - s.trace()).abs() <= 1e-12 * scale, "I₁ kept");
                    prop_assert!(ret.deviator().ddot(&s.deviator()) >= 0.0, "r ≥ 0");
                }
                let again = dp.return_to_surface(ret);
                let diff = (again - ret).to_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
                prop_assert!(diff <= 1e-9 * scale, "not idempotent: {}", diff);
            }
        }

        /// Test 3 (inside): a returned state with its deviator shrunk by u < 1 and extra
        /// compression δ is untouched, bit-identical.
        #[test]
        fn inside_states_are_untouched(
            dp in criterion(), s in state(), u in 0.0..0.99f64, delta in 1.0..1e5f64
        ) {
            // c = 0 = φ has no interior (the admissible set is the hydrostatic axis).
            prop_assume!(dp.k_c > 0.0 || dp.alpha_phi > 0.0);
            let ret = dp.return_to_surface(s);
            let inside = SymTensor::isotropic(ret.trace() / 3.0 - delta) + ret.deviator() * u;
            prop_assert!(dp.is_admissible(&inside));
            prop_assert!(dp.yield_value(&inside) <= 0.0);
            prop_assert_eq!(bits(&dp.return_to_surface(inside)), bits(&inside));
        }

        /// Test 4 (Drucker–Prager): c = 0 carries no tensile mean stress after the return
        /// (to round-off of the component sum).
        #[test]
        fn cohesionless_has_no_tensile_mean_stress(
            phi_deg in prop_oneof![Just(0.0), 0.0..45.0f64], s in state()
        ) {
            let dp = DruckerPrager::from_mohr_coulomb(0.0, phi_deg.to_radians());
            let ret = dp.return_to_surface(s);
            prop_assert!(ret.pressure() >= -1e-12 * stress_scale(&s, 0.0), "p = {}", ret.pressure());
        }
    }
}
