//! Stored (elastic) energies for the energy budget of a run.
//!
//! The budget (docs/physics.md is silent on it; these are the standard forms) sums, per
//! particle of mass m: kinetic ½ m |v|², potential −m g·Δx, and the stored energy below.
//! Whatever the total has lost is what the scheme dissipated (artificial viscosity,
//! plastic flow, the repulsive walls).

use crate::{SymTensor, Tait};

/// Specific internal energy of a barotropic fluid, e(ρ) = ∫_{ρ₀}^{ρ} p(ρ')/ρ'² dρ' \[J/kg\]
/// (first law for reversible compression, de = (p/ρ²) dρ; Monaghan 2005, Rep. Prog. Phys.
/// 68, Eq. 2.28), evaluated for the Tait EOS of Bui et al. (2007), Eq. 24,
/// p = B((ρ/ρ₀)^γ − 1):
///
/// e(ρ) = B [ (ρ^{γ−1} − ρ₀^{γ−1}) / ((γ−1) ρ₀^γ) + 1/ρ − 1/ρ₀ ] ≥ 0, zero at ρ = ρ₀.
///
/// With a cavitation pressure p_c (p = p_c below ρ_c = ρ(p_c), docs/physics.md, Fix
/// (cavitation)) the same integral gives e(ρ) = e(ρ_c) + p_c (1/ρ_c − 1/ρ) for ρ < ρ_c.
pub fn tait_internal_energy(tait: &Tait, rho: f64) -> f64 {
    let rho_c = tait.cavitation_density();
    if rho < rho_c {
        return tait_energy_unclipped(tait, rho_c) + tait.p_min * (1.0 / rho_c - 1.0 / rho);
    }
    tait_energy_unclipped(tait, rho)
}

fn tait_energy_unclipped(tait: &Tait, rho: f64) -> f64 {
    let (b, g, r0) = (tait.b, tait.gamma, tait.rho0);
    if (g - 1.0).abs() < 1e-12 {
        // γ = 1: ∫ B (ρ'/ρ₀ − 1)/ρ'² dρ' = B [ln(ρ/ρ₀)/ρ₀ + 1/ρ − 1/ρ₀].
        return b * ((rho / r0).ln() / r0 + 1.0 / rho - 1.0 / r0);
    }
    // Written with x = ρ/ρ₀ to keep the large powers in range:
    // e = (B/ρ₀) [ (x^{γ−1} − 1)/(γ−1) + 1/x − 1 ].
    let x = rho / r0;
    b / r0 * ((x.powf(g - 1.0) - 1.0) / (g - 1.0) + 1.0 / x - 1.0)
}

/// Elastic strain energy per unit volume of an isotropic linear solid from its stress,
/// w = p²/(2K) + s:s/(4G) \[J/m³\] (Hooke's law split into volumetric and deviatoric parts,
/// the elastic law of Bui et al. 2007, Eq. 27; e.g. Timoshenko & Goodier, Theory of
/// Elasticity, §§ 8 and 82), with p = −tr σ/3 \[Pa\], s the deviator \[Pa\], K and G \[Pa\].
pub fn elastic_energy_density(p: f64, s: &SymTensor, bulk: f64, shear: f64) -> f64 {
    p * p / (2.0 * bulk) + s.ddot(s) / (4.0 * shear)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defining integral ∫_{ρ₀}^{ρ} p/ρ'² dρ' by the midpoint rule on `n` intervals.
    fn midpoint_energy(tait: &Tait, rho: f64, n: usize) -> f64 {
        let h = (rho - tait.rho0) / n as f64;
        (0..n).map(|k| tait.rho0 + (k as f64 + 0.5) * h).map(|r| tait.pressure(r) / (r * r) * h).sum()
    }

    #[test]
    fn tait_energy_is_the_integral_of_p_over_rho_squared() {
        let tait = Tait::from_sound_speed(1000.0, 20.0, 7.0);
        assert_eq!(tait_internal_energy(&tait, 1000.0), 0.0);
        for rho in [960.0, 990.0, 1010.0, 1050.0] {
            let num = midpoint_energy(&tait, rho, 20_000);
            let e = tait_internal_energy(&tait, rho);
            assert!(e > 0.0);
            assert!((e - num).abs() < 1e-6 * num.abs(), "rho {rho}: {e} vs {num}");
        }
        // small compression: e ≈ c₀² (Δρ/ρ₀)² / 2
        let e = tait_internal_energy(&tait, 1001.0);
        assert!((e / (0.5 * 400.0 * 1e-6) - 1.0).abs() < 1e-2, "{e}");
    }

    #[test]
    fn with_a_cavitation_pressure_the_energy_is_still_the_integral_of_p_over_rho_squared() {
        // B = 57 143 Pa; p_c = −10 kPa is reached at ρ_c ≈ 973 kg/m³
        let free = Tait::from_sound_speed(1000.0, 20.0, 7.0);
        let tait = free.with_cavitation(-1.0e4);
        let rho_c = tait.cavitation_density();
        assert!((free.pressure(rho_c) + 1.0e4).abs() < 1e-6 && (960.0..990.0).contains(&rho_c), "{rho_c}");
        assert_eq!(tait.pressure(900.0), -1.0e4);
        assert_eq!(tait.pressure(1010.0), free.pressure(1010.0));
        for rho in [850.0, 960.0, 980.0, 1020.0] {
            let num = midpoint_energy(&tait, rho, 40_000);
            let e = tait_internal_energy(&tait, rho);
            assert!((e - num).abs() < 1e-6 * num.abs(), "rho {rho}: {e} vs {num}");
        }
        // below ρ_c the clipped water stores less than the free Tait water would
        assert!(tait_internal_energy(&tait, 900.0) < tait_internal_energy(&free, 900.0));
        assert_eq!(free.cavitation_density(), 0.0);
    }

    #[test]
    fn elastic_energy_of_uniaxial_strain() {
        // Uniaxial strain ε in x: σxx = (K + 4G/3) ε, σyy = σzz = (K − 2G/3) ε, and the
        // energy is ½ σ:ε = ½ (K + 4G/3) ε².
        let (k, g, eps) = (1.0e7, 4.0e6, 1e-3);
        let sigma = SymTensor {
            xx: (k + 4.0 * g / 3.0) * eps,
            yy: (k - 2.0 * g / 3.0) * eps,
            zz: (k - 2.0 * g / 3.0) * eps,
            xy: 0.0,
            yz: 0.0,
            xz: 0.0,
        };
        let w = elastic_energy_density(sigma.pressure(), &sigma.deviator(), k, g);
        let expect = 0.5 * (k + 4.0 * g / 3.0) * eps * eps;
        assert!((w / expect - 1.0).abs() < 1e-12, "{w} vs {expect}");
    }
}
