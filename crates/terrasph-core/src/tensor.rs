//! Symmetric 3×3 tensors (stress, strain rate). Plane strain keeps the full 3×3 form:
//! ε̇_zz = 0 but s_zz evolves (docs/physics.md, Soil).

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A symmetric 3×3 tensor, components in Pa for stress or 1/s for rates.
/// Sign convention: tension positive, σ = −p I + s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SymTensor {
    /// xx component.
    pub xx: f64,
    /// yy component.
    pub yy: f64,
    /// zz component.
    pub zz: f64,
    /// xy (= yx) component.
    pub xy: f64,
    /// yz (= zy) component.
    pub yz: f64,
    /// xz (= zx) component.
    pub xz: f64,
}

impl SymTensor {
    /// The zero tensor.
    pub const ZERO: SymTensor = SymTensor { xx: 0.0, yy: 0.0, zz: 0.0, xy: 0.0, yz: 0.0, xz: 0.0 };
    /// The identity δ.
    pub const IDENTITY: SymTensor = SymTensor { xx: 1.0, yy: 1.0, zz: 1.0, xy: 0.0, yz: 0.0, xz: 0.0 };

    /// Isotropic tensor `v δ`.
    #[inline]
    pub fn isotropic(v: f64) -> Self {
        SymTensor { xx: v, yy: v, zz: v, ..Self::ZERO }
    }
    /// Trace σ^γγ.
    #[inline]
    pub fn trace(&self) -> f64 {
        self.xx + self.yy + self.zz
    }
    /// Mean pressure p = −tr σ / 3 (compression positive).
    #[inline]
    pub fn pressure(&self) -> f64 {
        -self.trace() / 3.0
    }
    /// Deviatoric part s = σ − (tr σ / 3) δ.
    #[inline]
    pub fn deviator(&self) -> Self {
        let m = self.trace() / 3.0;
        SymTensor { xx: self.xx - m, yy: self.yy - m, zz: self.zz - m, ..*self }
    }
    /// Double contraction a : b.
    #[inline]
    pub fn ddot(&self, o: &Self) -> f64 {
        self.xx * o.xx
            + self.yy * o.yy
            + self.zz * o.zz
            + 2.0 * (self.xy * o.xy + self.yz * o.yz + self.xz * o.xz)
    }
    /// Second invariant of the deviator, J2 = ½ s:s.
    #[inline]
    pub fn j2(&self) -> f64 {
        let s = self.deviator();
        0.5 * s.ddot(&s)
    }
    /// Matrix–vector product σ·v.
    #[inline]
    pub fn mul_vec3(&self, v: DVec3) -> DVec3 {
        DVec3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }
    /// As a full glam matrix.
    pub fn to_mat3(&self) -> DMat3 {
        DMat3::from_cols(
            DVec3::new(self.xx, self.xy, self.xz),
            DVec3::new(self.xy, self.yy, self.yz),
            DVec3::new(self.xz, self.yz, self.zz),
        )
    }
    /// Symmetric part ½ (m + mᵀ) of a matrix.
    pub fn sym_of(m: &DMat3) -> Self {
        SymTensor {
            xx: m.x_axis.x,
            yy: m.y_axis.y,
            zz: m.z_axis.z,
            xy: 0.5 * (m.y_axis.x + m.x_axis.y),
            yz: 0.5 * (m.z_axis.y + m.y_axis.z),
            xz: 0.5 * (m.z_axis.x + m.x_axis.z),
        }
    }
    /// Components in ParaView's order xx, yy, zz, xy, yz, xz.
    pub fn to_array(&self) -> [f64; 6] {
        [self.xx, self.yy, self.zz, self.xy, self.yz, self.xz]
    }
    /// The tensor of [`SymTensor::to_array`]'s components (the first six of `v`).
    pub fn from_array(v: &[f64]) -> Self {
        SymTensor { xx: v[0], yy: v[1], zz: v[2], xy: v[3], yz: v[4], xz: v[5] }
    }
    /// True when all components are finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

impl Add for SymTensor {
    type Output = SymTensor;
    #[inline]
    fn add(self, o: Self) -> Self {
        SymTensor {
            xx: self.xx + o.xx,
            yy: self.yy + o.yy,
            zz: self.zz + o.zz,
            xy: self.xy + o.xy,
            yz: self.yz + o.yz,
            xz: self.xz + o.xz,
        }
    }
}
impl AddAssign for SymTensor {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl Sub for SymTensor {
    type Output = SymTensor;
    #[inline]
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}
impl Neg for SymTensor {
    type Output = SymTensor;
    #[inline]
    fn neg(self) -> Self {
        self * -1.0
    }
}
impl Mul<f64> for SymTensor {
    type Output = SymTensor;
    #[inline]
    fn mul(self, k: f64) -> Self {
        SymTensor {
            xx: self.xx * k,
            yy: self.yy * k,
            zz: self.zz * k,
            xy: self.xy * k,
            yz: self.yz * k,
            xz: self.xz * k,
        }
    }
}
