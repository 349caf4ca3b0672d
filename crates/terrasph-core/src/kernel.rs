//! Smoothing kernels, written branch-free (`max(0, ·)` form), which measured 1.5–2× faster
//! than the textbook branches on irregular layouts (measured for the first design; not re-measured since).
//!
//! Both kernels here have support radius 2h, so they compare at equal support radius.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which kernel a scene uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum KernelKind {
    /// Cubic spline of Monaghan & Lattanzio (Bui et al. 2007, Eq. 5).
    #[default]
    CubicSpline,
    /// Wendland C2 (Wendland 1995), support 2h.
    WendlandC2,
}

/// A radial SPH kernel W(r, h) of compact support 2h.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Build the kernel for smoothing length `h` \[m\] in `dim` dimensions.
    fn new(h: f64, dim: usize) -> Self;
    /// Smoothing length h \[m\].
    fn h(&self) -> f64;
    /// Support radius 2h \[m\].
    fn support(&self) -> f64 {
        2.0 * self.h()
    }
    /// W(r) \[1/m^dim\].
    fn w(&self, r: f64) -> f64;
    /// (1/r) ∂W/∂r \[1/m^(dim+2)\], so that ∇_i W_ij = x_ij · grad_factor(r_ij).
    /// Finite at r → 0.
    fn grad_factor(&self, r: f64) -> f64;
}

/// Cubic spline, Bui et al. (2007) Eq. 5, R = r/h:
/// W = α_d \[ (2 − R)₊³ / 6 − 4 (1 − R)₊³ / 6 \], which is 2/3 − R² + R³/2 on [0, 1) and
/// (2 − R)³/6 on [1, 2); α_d = 1/h, 15/(7π h²), 3/(2π h³) in 1D, 2D, 3D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline {
    h: f64,
    inv_h: f64,
    alpha: f64,
}

impl Kernel for CubicSpline {
    fn new(h: f64, dim: usize) -> Self {
        let alpha = match dim {
            1 => 1.0 / h,
            2 => 15.0 / (7.0 * PI * h * h),
            _ => 3.0 / (2.0 * PI * h * h * h),
        };
        CubicSpline { h, inv_h: 1.0 / h, alpha }
    }
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let a = (2.0 - q).max(0.0);
        let b = (1.0 - q).max(0.0);
        self.alpha * (a * a * a - 4.0 * b * b * b) * (1.0 / 6.0)
    }
    #[inline(always)]
    fn grad_factor(&self, r: f64) -> f64 {
        // dW/dR = α [ −(2 − R)₊²/2 + 2 (1 − R)₊² ]; (1/r) dW/dr = dW/dR / (R h²).
        // On [0, 1) this is α (−2 + 1.5 R)/h², finite at R = 0; use R ≥ tiny to stay finite.
        let q = (r * self.inv_h).max(1e-12);
        let a = (2.0 - q).max(0.0);
        let b = (1.0 - q).max(0.0);
        self.alpha * (2.0 * b * b - 0.5 * a * a) / q * self.inv_h * self.inv_h
    }
}

/// Wendland C2, q = r/h, support 2h: W = α_d (1 − q/2)₊⁴ (2q + 1),
/// α_d = 7/(4π h²) (2D), 21/(16π h³) (3D) (Wendland 1995; Dehnen & Aly 2012).
/// ∂W/∂q = −5 α_d q (1 − q/2)₊³, so (1/r) ∂W/∂r = −5 α_d (1 − q/2)₊³ / h².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2 {
    h: f64,
    inv_h: f64,
    alpha: f64,
}

impl Kernel for WendlandC2 {
    fn new(h: f64, dim: usize) -> Self {
        let alpha = match dim {
            // The same polynomial normalised on a line (the 1D-optimal Wendland is another one).
            1 => 3.0 / (4.0 * h),
            2 => 7.0 / (4.0 * PI * h * h),
            _ => 21.0 / (16.0 * PI * h * h * h),
        };
        WendlandC2 { h, inv_h: 1.0 / h, alpha }
    }
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let a = (1.0 - 0.5 * q).max(0.0);
        let a2 = a * a;
        self.alpha * a2 * a2 * (2.0 * q + 1.0)
    }
    #[inline(always)]
    fn grad_factor(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let a = (1.0 - 0.5 * q).max(0.0);
        -5.0 * self.alpha * a * a * a * self.inv_h * self.inv_h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ W dV by a fine midpoint rule in `dim` dimensions (radial shells).
    fn integral<K: Kernel>(k: &K, dim: usize) -> f64 {
        let n = 200_000;
        let rmax = k.support() * 1.1;
        let dr = rmax / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = match dim {
                    1 => 2.0,
                    2 => 2.0 * PI * r,
                    _ => 4.0 * PI * r * r,
                };
                k.w(r) * shell * dr
            })
            .sum()
    }

    #[test]
    fn cubic_spline_is_normalised_in_1d_2d_3d() {
        for dim in 1..=3 {
            let k = CubicSpline::new(0.013, dim);
            let s = integral(&k, dim);
            assert!((s - 1.0).abs() < 1e-6, "dim {dim}: integral {s}");
        }
    }

    #[test]
    fn wendland_is_normalised_in_2d_3d() {
        for dim in 1..=3 {
            let k = WendlandC2::new(0.02, dim);
            let s = integral(&k, dim);
            assert!((s - 1.0).abs() < 1e-6, "dim {dim}: integral {s}");
        }
    }

    #[test]
    fn cubic_spline_matches_the_textbook_branches() {
        let h = 0.7;
        let k = CubicSpline::new(h, 2);
        let a = 15.0 / (7.0 * PI * h * h);
        for i in 0..=300 {
            let r = i as f64 * 0.01 * h;
            let q = r / h;
            let w = if q < 1.0 {
                2.0 / 3.0 - q * q + 0.5 * q * q * q
            } else if q < 2.0 {
                (2.0 - q).powi(3) / 6.0
            } else {
                0.0
            };
            assert!((k.w(r) - a * w).abs() < 1e-12 * a, "r = {r}");
            // derivative against a central difference
            if r > 1e-3 {
                let e = 1e-6 * h;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!((k.grad_factor(r) * r - fd).abs() < 1e-5 * a / h, "dW/dr at r = {r}");
            }
        }
    }

    #[test]
    fn wendland_gradient_matches_finite_difference() {
        let h = 0.3;
        let k = WendlandC2::new(h, 2);
        for i in 1..250 {
            let r = i as f64 * 0.01 * h;
            let e = 1e-6 * h;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            assert!((k.grad_factor(r) * r - fd).abs() < 1e-6 * k.w(0.0) / h, "r = {r}");
        }
    }

    #[test]
    fn compact_support_at_two_h() {
        let k = CubicSpline::new(0.5, 2);
        let w = WendlandC2::new(0.5, 2);
        for r in [1.0, 1.0 + 1e-12, 1.5, 10.0] {
            assert_eq!(k.w(r), 0.0);
            assert_eq!(k.grad_factor(r), 0.0);
            assert_eq!(w.w(r), 0.0);
            assert_eq!(w.grad_factor(r), 0.0);
        }
        assert!(k.w(0.999) > 0.0 && w.w(0.999) > 0.0);
    }

    #[test]
    fn gradient_is_antisymmetric() {
        // ∇_i W_ij = x_ij F(r) and ∇_j W_ji = x_ji F(r) = −∇_i W_ij exactly.
        let k = CubicSpline::new(0.01, 2);
        let xi = glam::DVec2::new(0.1234, 0.5678);
        let xj = glam::DVec2::new(0.1301, 0.5611);
        let gij = (xi - xj) * k.grad_factor((xi - xj).length());
        let gji = (xj - xi) * k.grad_factor((xj - xi).length());
        assert_eq!(gij, -gji);
        // and it points from j to i with a negative radial derivative: W decreases outwards
        assert!(gij.dot(xi - xj) < 0.0);
    }

    /// On a square lattice of spacing dx, Σ_j V_j W_ij ≈ 1 and Σ_j V_j x_ij ⊗ ∇W_ij ≈ −I.
    fn lattice_sums<K: Kernel>(h_over_dx: f64) -> (f64, f64, f64) {
        let dx = 0.01;
        let k = K::new(h_over_dx * dx, 2);
        let n = 8;
        let (mut s, mut gxx, mut gxy) = (0.0, 0.0, 0.0);
        for i in -n..=n {
            for j in -n..=n {
                let x = glam::DVec2::new(i as f64 * dx, j as f64 * dx);
                let r = x.length();
                let v = dx * dx;
                s += v * k.w(r);
                if r > 0.0 {
                    // x_ij = x_i − x_j = −x for particle i at the origin
                    let g = -x * k.grad_factor(r);
                    gxx += v * (-x.x) * g.x;
                    gxy += v * (-x.x) * g.y;
                }
            }
        }
        (s, gxx, gxy)
    }

    #[test]
    fn discrete_sums_on_a_lattice() {
        // (h/dx, tolerance on ΣVW − 1, tolerance on ΣV x∂W + 1). The lattice sums are not
        // exact: measured for the cubic spline 1.3 % (h = dx), 1.1 % (1.3 dx), 0.1 % (2 dx)
        // off in the gradient; Wendland C2 needs h ≥ 1.5 dx to get below 0.5 %.
        for (hdx, ts, tg) in [(1.0, 0.002, 0.015), (1.3, 0.002, 0.015), (2.0, 0.001, 0.002)] {
            let (s, gxx, gxy) = lattice_sums::<CubicSpline>(hdx);
            assert!((s - 1.0).abs() < ts, "cubic h/dx={hdx}: ΣVW = {s}");
            assert!((gxx + 1.0).abs() < tg, "cubic h/dx={hdx}: ΣV x∂W = {gxx}");
            assert!(gxy.abs() < 1e-12);
        }
        for (hdx, ts, tg) in [(1.0, 0.04, 0.03), (1.5, 0.006, 0.003), (2.0, 0.002, 0.001)] {
            let (s, gxx, _) = lattice_sums::<WendlandC2>(hdx);
            assert!((s - 1.0).abs() < ts, "wendland h/dx={hdx}: ΣVW = {s}");
            assert!((gxx + 1.0).abs() < tg, "wendland h/dx={hdx}: ΣV x∂W = {gxx}");
        }
    }
}
