//! Mohr–Coulomb in its plane-strain invariant form (Bui et al. 2007, Eq. 34, with the
//! docs/physics.md **Fix**), for the x–y plane of a 2D plane-strain run.
//!
//! Eq. 34, τ_f = c + σ_n tan φ, is the strength on the failure plane. The paper compares it with
//! √J2 and the mean pressure, which makes the soil 1/cos φ too strong. The consistent invariant
//! form is the Mohr circle of the in-plane stress: centre p* and radius τ*,
//!
//! - p* = −(σxx + σyy)/2 (Pa, compression positive),
//! - τ* = √(((σxx − σyy)/2)² + σxy²) (Pa),
//! - f = τ* − (c cos φ + p* sin φ) ≤ 0 (Pa): the circle stays below the line τ = c + σ_n tan φ;
//!   it touches it on the plane with σ_n = p* − τ* sin φ, τ = τ* cos φ.
//!
//! # Decisions
//! - **Tension cut-off** (docs/physics.md, Soil: "where p < −c cot φ set p = −c cot φ and s = 0"):
//!   the apex pressure p_apex = −c cot φ (Pa) is tested against *both* the 3D mean pressure p and
//!   the in-plane mean p*. p* < p_apex means the Mohr circle lies beyond the apex of the
//!   envelope (c cos φ + p* sin φ < 0): no τ* ≥ 0 satisfies f ≤ 0 and a radial return would need
//!   a negative factor. p < p_apex (possible with p* ≥ p_apex when σzz is tensile) is beyond
//!   the apex of the 3D Mohr–Coulomb cone, which lies entirely at p ≥ p_apex; testing p is
//!   what makes a cohesionless soil carry no tensile mean stress. Either way the stress goes to
//!   the apex, σ = −p_apex δ (p = p* = p_apex, s = 0), where f = 0.
//!   For φ = 0 (Tresca, undrained clay) there is no apex and no cut-off when c > 0; for
//!   c = 0 = φ (no strength at all) p_apex = 0, the limit of −c cot φ at c = 0, so that
//!   c = 0 never carries a tensile mean stress (p or p*) whatever φ.
//! - **Shear return**: when f > 0 the in-plane deviator ((σxx − σyy)/2, σxy) is scaled by
//!   r = (c cos φ + p* sin φ)/τ* ∈ [0, 1) with p* fixed, so the state lands on the surface.
//!   **σzz is left unchanged** (and so is p = (2p* − σzz)/3). This is the return of a plastic
//!   flow with potential τ* (no dilatancy, ψ = 0): its plastic strain increment has only
//!   in-plane deviatoric components, so plastic ε_zz = 0, consistent with plane strain
//!   (ε_zz = 0 in total and elastically). Scaling σzz's deviation as well would put a plastic
//!   ε_zz into a plane-strain model. σxz and σyz (zero in plane strain) are left unchanged too;
//!   this criterion is for plane strain only, use [`super::DruckerPrager`] in 3D.

use crate::SymTensor;
use serde::{Deserialize, Serialize};

/// The in-plane Mohr circle of a stress (Pa): centre p* = −(σxx + σyy)/2 and radius
/// τ* = √(((σxx − σyy)/2)² + σxy²) (docs/physics.md, Soil, **Fix** to Bui et al. 2007, Eq. 34).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MohrCircle {
    /// In-plane mean pressure p*, Pa (compression positive).
    pub p_star: f64,
    /// Radius τ*, the largest in-plane shear stress, Pa.
    pub tau_star: f64,
}

impl MohrCircle {
    /// The in-plane Mohr circle of σ (x–y plane).
    #[inline]
    pub fn of(stress: &SymTensor) -> Self {
        let half_diff = 0.5 * (stress.xx - stress.yy);
        MohrCircle { p_star: -0.5 * (stress.xx + stress.yy), tau_star: half_diff.hypot(stress.xy) }
    }
}

/// Mohr–Coulomb soil strength in plane strain (Bui et al. 2007, Eq. 34), see the module docs.
///
/// Expected ranges: `cohesion ≥ 0`, `0 ≤ friction_angle < π/2`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulomb {
    /// Cohesion c, Pa.
    pub cohesion: f64,
    /// Internal friction angle φ, rad.
    pub friction_angle: f64,
}

impl MohrCoulomb {
    /// A Mohr–Coulomb criterion with cohesion c (Pa) and friction angle φ (rad).
    pub fn new(cohesion: f64, friction_angle: f64) -> Self {
        MohrCoulomb { cohesion, friction_angle }
    }

    /// Shear strength on a plane with normal stress σ_n (Pa, compression positive),
    /// τ_f = c + σ_n tan φ in Pa (Bui et al. 2007, Eq. 34).
    pub fn shear_strength(&self, sigma_n: f64) -> f64 {
        self.cohesion + sigma_n * self.friction_angle.tan()
    }

    /// Largest admissible Mohr-circle radius for an in-plane mean pressure p* (Pa):
    /// c cos φ + p* sin φ in Pa (Eq. 34 in the invariant form of docs/physics.md).
    #[inline]
    pub fn radius_limit(&self, p_star: f64) -> f64 {
        let (sin, cos) = self.friction_angle.sin_cos();
        self.cohesion * cos + p_star * sin
    }

    /// Yield function f = τ* − (c cos φ + p* sin φ), Pa; f ≤ 0 inside (docs/physics.md **Fix** of
    /// Bui et al. 2007, Eq. 34). Uses only σxx, σyy, σxy.
    pub fn yield_value(&self, stress: &SymTensor) -> f64 {
        let circle = MohrCircle::of(stress);
        circle.tau_star - self.radius_limit(circle.p_star)
    }

    /// Apex (tension cut-off) pressure p_apex = −c cot φ, Pa (docs/physics.md, Soil, tension):
    /// 0 when c = 0, −∞ (no cut-off) when φ = 0 and c > 0.
    pub fn apex_pressure(&self) -> f64 {
        if self.cohesion == 0.0 {
            0.0
        } else if self.friction_angle == 0.0 {
            f64::NEG_INFINITY
        } else {
            -self.cohesion / self.friction_angle.tan()
        }
    }

    /// True when σ is inside or on the surface and not beyond the tension cut-off:
    /// f ≤ 0, p* ≥ p_apex and p ≥ p_apex. Exactly the states [`MohrCoulomb::return_to_surface`] leaves
    /// untouched.
    pub fn is_admissible(&self, stress: &SymTensor) -> bool {
        let circle = MohrCircle::of(stress);
        let limit = self.radius_limit(circle.p_star);
        let p_apex = self.apex_pressure();
        limit >= 0.0 && circle.tau_star <= limit && circle.p_star >= p_apex && stress.pressure() >= p_apex
    }

    /// Returns σ to the admissible set (see the module docs for the decisions):
    /// 1. tension cut-off: if p < p_apex or p* < p_apex (for φ > 0 the same as
    ///    c cos φ + p* sin φ < 0, which is also tested so that r is never negative), the apex
    ///    σ = −p_apex δ (docs/physics.md, Soil, tension);
    /// 2. otherwise, if τ* > c cos φ + p* sin φ, the in-plane deviator is scaled by
    ///    r = (c cos φ + p* sin φ)/τ* ∈ [0, 1) with p* and σzz kept (Bui et al. 2007, Eq. 34
    ///    and the text after Eq. 33: "scaled back to the maximum shear stress");
    /// 3. otherwise σ unchanged (bit-identical).
    ///
    /// Afterwards f = 0 to round-off for any state that was changed.
    pub fn return_to_surface(&self, stress: SymTensor) -> SymTensor {
        let half_sum = 0.5 * (stress.xx + stress.yy); // = −p*
        let half_diff = 0.5 * (stress.xx - stress.yy);
        let tau_star = half_diff.hypot(stress.xy);
        let limit = self.radius_limit(-half_sum);
        let p_apex = self.apex_pressure();
        if limit < 0.0 || -half_sum < p_apex || stress.pressure() < p_apex {
            return self.apex_stress();
        }
        if tau_star <= limit {
            return stress;
        }
        let r = limit / tau_star; // 0 ≤ r < 1: never a negative factor
        SymTensor { xx: half_sum + r * half_diff, yy: half_sum - r * half_diff, xy: r * stress.xy, ..stress }
    }

    /// The apex state σ = −p_apex δ = c cot φ δ (Pa); zero when c = 0. Only meaningful when the
    /// apex exists (φ > 0 or c = 0).
    pub fn apex_stress(&self) -> SymTensor {
        let p_apex = self.apex_pressure();
        if p_apex.is_finite() { SymTensor::isotropic(-p_apex + 0.0) } else { SymTensor::ZERO }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constitutive::test_support::{bits, stress_scale};
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    /// Normal stress (compression positive) and shear stress magnitude on the plane with unit
    /// normal (cos θ, sin θ, 0), from the traction t = σ n.
    fn traction(stress: &SymTensor, theta: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let n = glam::DVec3::new(c, s, 0.0);
        let t = stress.mul_vec3(n);
        let tn = t.dot(n);
        (-tn, (t - n * tn).length())
    }

    /// A plane-strain state from its Mohr circle: centre p*, radius τ*, the larger in-plane
    /// principal stress at angle ψ, and σzz.
    fn from_circle(p_star: f64, tau_star: f64, psi: f64, zz: f64) -> SymTensor {
        let (s2, c2) = (2.0 * psi).sin_cos();
        SymTensor {
            xx: -p_star + tau_star * c2,
            yy: -p_star - tau_star * c2,
            zz,
            xy: tau_star * s2,
            ..SymTensor::ZERO
        }
    }

    #[test]
    fn yield_value_of_known_states() {
        let mc = MohrCoulomb::new(10e3, 30f64.to_radians());
        // p* = 100 kPa, τ* = 30 kPa: f = 30 − (10 cos 30° + 100 sin 30°) kPa.
        let s = from_circle(100e3, 30e3, 0.3, -80e3);
        let expected = 30e3 - (10e3 * 30f64.to_radians().cos() + 50e3);
        assert!((mc.yield_value(&s) - expected).abs() < 1e-8);
        assert!(mc.is_admissible(&s));
        assert_eq!(bits(&mc.return_to_surface(s)), bits(&s));
        assert!((mc.apex_pressure() + 10e3 * 3f64.sqrt()).abs() < 1e-8);
    }

    /// Test 5: after the return, the most critical plane of the Mohr circle carries exactly the
    /// direct-shear strength c + σ_n tan φ (Eq. 34). The critical plane's normal is at
    /// 45° + φ/2 from the major (most compressive) principal direction, where
    /// σ_n = p* − τ* sin φ and τ = τ* cos φ; a scan of all plane orientations confirms that
    /// no plane exceeds the strength.
    #[test]
    fn direct_shear_strength_on_the_critical_plane() {
        for phi_deg in [0.0, 19.8, 30.0] {
            let phi: f64 = f64::to_radians(phi_deg);
            for c in [0.0, 10e3] {
                let mc = MohrCoulomb::new(c, phi);
                for (k, p_star) in [20e3, 100e3, 1e6].into_iter().enumerate() {
                    let psi = 0.37 + 0.9 * k as f64; // arbitrary in-plane orientation
                    let tau_trial = 3.0 * mc.radius_limit(p_star) + 10e3;
                    let trial = from_circle(p_star, tau_trial, psi, -0.8 * p_star);
                    let ret = mc.return_to_surface(trial);
                    let circle = MohrCircle::of(&ret);
                    let scale = p_star.max(c);
                    assert!((circle.p_star - p_star).abs() <= 1e-12 * scale, "p* kept");
                    assert_eq!(ret.zz, trial.zz, "σzz kept");

                    // Critical plane from the principal directions of the returned state.
                    let psi_tension = 0.5 * (2.0 * ret.xy).atan2(ret.xx - ret.yy);
                    let theta_c = psi_tension + FRAC_PI_2 + FRAC_PI_4 + 0.5 * phi;
                    let (sn, tau) = traction(&ret, theta_c);
                    let sn_expected = circle.p_star - circle.tau_star * phi.sin();
                    let tau_expected = circle.tau_star * phi.cos();
                    assert!((sn - sn_expected).abs() <= 1e-9 * scale, "σ_n {sn} vs {sn_expected}");
                    assert!((tau - tau_expected).abs() <= 1e-9 * scale, "τ {tau} vs {tau_expected}");
                    let strength = mc.shear_strength(sn);
                    assert!(
                        (tau - strength).abs() <= 1e-9 * scale,
                        "φ {phi_deg}°, c {c}, p* {p_star}: τ {tau} vs c + σ_n tan φ {strength}"
                    );

                    // No plane of the returned state is beyond Eq. 34; the trial had one.
                    let excess = |s: &SymTensor| {
                        (0..7200)
                            .map(|i| {
                                let (sn, tau) = traction(s, PI * i as f64 / 7200.0);
                                tau - mc.shear_strength(sn)
                            })
                            .fold(f64::NEG_INFINITY, f64::max)
                    };
                    assert!(excess(&ret) <= 1e-9 * scale, "returned state beyond Eq. 34");
                    assert!(excess(&trial) > 1e3, "trial should be beyond Eq. 34");
                }
            }
        }
    }

    /// Test 6: φ = 0 (Tresca-like, undrained clay) yields at τ* = c whatever p or p*, including
    /// tensile ones, and has no tension cut-off.
    #[test]
    fn tresca_yields_at_cohesion_independent_of_pressure() {
        let c = 20e3;
        let mc = MohrCoulomb::new(c, 0.0);
        assert_eq!(mc.apex_pressure(), f64::NEG_INFINITY);
        for p_star in [-5e5, -1e4, 0.0, 1e4, 1e6, 1e8] {
            for frac in [0.0, 0.5, 1.0, 2.0] {
                let s = from_circle(p_star, frac * c, 0.4, -p_star);
                assert!((mc.yield_value(&s) - (frac - 1.0) * c).abs() <= 1e-9 * p_star.abs().max(c));
            }
            let inside = from_circle(p_star, 0.9 * c, 1.1, -p_star + 3e5);
            assert_eq!(bits(&mc.return_to_surface(inside)), bits(&inside), "no cut-off");
            let ret = mc.return_to_surface(from_circle(p_star, 3.0 * c, 1.1, -p_star));
            let circle = MohrCircle::of(&ret);
            let scale = p_star.abs().max(c);
            assert!((circle.tau_star - c).abs() <= 1e-9 * scale, "τ* = {}", circle.tau_star);
            assert!((circle.p_star - p_star).abs() <= 1e-9 * scale);
        }
    }

    #[test]
    fn tension_cut_off_goes_to_the_apex() {
        let mc = MohrCoulomb::new(10e3, 30f64.to_radians());
        let c_cot = 10e3 / 30f64.to_radians().tan();
        // p* beyond the apex.
        let ret = mc.return_to_surface(from_circle(-2.0 * c_cot, 1e3, 0.2, 0.0));
        assert!((ret.xx - c_cot).abs() < 1e-9 && (ret.zz - c_cot).abs() < 1e-9);
        assert_eq!((ret.xy, ret.yz, ret.xz), (0.0, 0.0, 0.0));
        assert!(mc.yield_value(&ret).abs() < 1e-9 * c_cot);
        // In-plane admissible but p < p_apex through a tensile σzz.
        let s = from_circle(0.0, 1e3, 0.2, 4.0 * c_cot);
        assert!(mc.yield_value(&s) < 0.0 && s.pressure() < mc.apex_pressure());
        assert_eq!(mc.return_to_surface(s), mc.apex_stress());
        // Cohesionless: the apex is the zero stress.
        let sand = MohrCoulomb::new(0.0, 35f64.to_radians());
        assert_eq!(sand.return_to_surface(from_circle(-1e3, 10.0, 0.0, 0.0)), SymTensor::ZERO);
    }

    fn criterion() -> impl Strategy<Value = MohrCoulomb> {
        (prop_oneof![Just(0.0), 0.0..5e4f64], prop_oneof![Just(0.0), Just(19.8), 0.0..45.0f64])
            .prop_map(|(c, phi_deg)| MohrCoulomb::new(c, phi_deg.to_radians()))
    }

    fn plane_strain_state() -> impl Strategy<Value = SymTensor> {
        (-1e6..1e6f64, -1e6..1e6f64, -1e6..1e6f64, -5e5..5e5f64).prop_map(|(xx, yy, zz, xy)| SymTensor {
            xx,
            yy,
            zz,
            xy,
            ..SymTensor::ZERO
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 2000,
            failure_persistence: None, // no regression files outside this module
            ..ProptestConfig::default()
        })]

        /// Test 3 (Mohr–Coulomb): a state beyond the surface returns onto it, |f| ≤ 1e-9·scale,
        /// never beyond it nor beyond the cut-off, and never by a negative factor; an
        /// admissible state is returned bit-identical; the return is idempotent.
        #[test]
        fn return_lands_on_the_surface(mc in criterion(), s in plane_strain_state()) {
            let ret = mc.return_to_surface(s);
            let scale = stress_scale(&s, mc.cohesion).max(stress_scale(&ret, 0.0));
            let f = mc.yield_value(&ret);
            prop_assert!(f <= 1e-9 * scale, "beyond the surface: f = {f}");
            let p_apex = mc.apex_pressure();
            prop_assert!(ret.pressure() >= p_apex - 1e-12 * scale, "beyond the cut-off");
            if mc.is_admissible(&s) {
                prop_assert_eq!(bits(&ret), bits(&s));
            } else {
                prop_assert!(f.abs() <= 1e-9 * scale, "not on the surface: f = {}", f);
                if ret != mc.apex_stress() {
                    // Radial: same direction of the in-plane deviator, p* and σzz kept.
                    let dot = (ret.xx - ret.yy) * (s.xx - s.yy) + 4.0 * ret.xy * s.xy;
                    prop_assert!(dot >= 0.0);
                    prop_assert_eq!(ret.zz, s.zz);
                    prop_assert!((MohrCircle::of(&ret).p_star - MohrCircle::of(&s).p_star).abs()
                        <= 1e-12 * scale);
                }
                let again = mc.return_to_surface(ret);
                let diff = (again - ret).to_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
                prop_assert!(diff <= 1e-9 * scale, "not idempotent: {}", diff);
            }
        }

        /// Test 3 (inside): a state strictly inside — a returned state with its in-plane
        /// deviator shrunk by u < 1 and extra compression δ — is untouched, bit-identical.
        #[test]
        fn inside_states_are_untouched(
            mc in criterion(), s in plane_strain_state(), u in 0.0..0.99f64, delta in 1.0..1e5f64
        ) {
            let ret = mc.return_to_surface(s);
            let half_sum = 0.5 * (ret.xx + ret.yy) - delta;
            let half_diff = 0.5 * (ret.xx - ret.yy) * u;
            let inside = SymTensor {
                xx: half_sum + half_diff,
                yy: half_sum - half_diff,
                zz: ret.zz - delta,
                xy: ret.xy * u,
                ..ret
            };
            prop_assert!(mc.is_admissible(&inside));
            prop_assert!(mc.yield_value(&inside) <= 0.0);
            prop_assert_eq!(bits(&mc.return_to_surface(inside)), bits(&inside));
        }

        /// Test 4 (Mohr–Coulomb): a cohesionless soil carries no tensile mean stress after the
        /// return, neither p nor p* (to round-off of the component sums).
        #[test]
        fn cohesionless_has_no_tensile_mean_stress(
            phi_deg in prop_oneof![Just(0.0), 0.0..45.0f64], s in plane_strain_state()
        ) {
            let mc = MohrCoulomb::new(0.0, phi_deg.to_radians());
            let ret = mc.return_to_surface(s);
            let scale = stress_scale(&s, 0.0);
            prop_assert!(ret.pressure() >= -1e-12 * scale, "p = {}", ret.pressure());
            prop_assert!(MohrCircle::of(&ret).p_star >= -1e-12 * scale);
        }
    }
}
