//! One source for 2D and 3D: every numerical routine is generic over [`Vector`],
//! implemented for [`glam::DVec2`] (plane strain) and [`glam::DVec3`].

use glam::{DVec2, DVec3};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A position or velocity vector in `DIM` dimensions (f64, SI units).
///
/// Tensor quantities (stress, strain rate) are always 3×3 ([`crate::SymTensor`]);
/// a 2D vector lifts into them with a zero z component ([`Vector::to3`]).
pub trait Vector:
    Copy
    + Send
    + Sync
    + 'static
    + Debug
    + Default
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// Number of spatial dimensions (2 or 3).
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// Dot product.
    fn dot(self, other: Self) -> f64;
    /// Squared Euclidean length.
    fn length_squared(self) -> f64;
    /// Euclidean length.
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// Component `i` (0 = x, 1 = y, 2 = z).
    fn get(self, i: usize) -> f64;
    /// Set component `i`.
    fn set(&mut self, i: usize, value: f64);
    /// The vector with every component equal to `v`.
    fn splat(v: f64) -> Self;
    /// Lift into 3D (z = 0 for a 2D vector).
    fn to3(self) -> DVec3;
    /// Project a 3D vector onto this space (drops z in 2D).
    fn from3(v: DVec3) -> Self;
    /// Component-wise minimum.
    fn min_elem(self, other: Self) -> Self;
    /// Component-wise maximum.
    fn max_elem(self, other: Self) -> Self;
    /// True when every component is finite.
    fn is_finite_vec(self) -> bool;
    /// Unit vector along axis `i`.
    fn axis(i: usize) -> Self {
        let mut v = Self::ZERO;
        v.set(i, 1.0);
        v
    }
}

impl Vector for DVec2 {
    const DIM: usize = 2;
    const ZERO: Self = DVec2::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        DVec2::dot(self, other)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        DVec2::length_squared(self)
    }
    #[inline(always)]
    fn get(self, i: usize) -> f64 {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, value: f64) {
        self[i] = value;
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        DVec2::splat(v)
    }
    #[inline(always)]
    fn to3(self) -> DVec3 {
        self.extend(0.0)
    }
    #[inline(always)]
    fn from3(v: DVec3) -> Self {
        v.truncate()
    }
    #[inline(always)]
    fn min_elem(self, other: Self) -> Self {
        self.min(other)
    }
    #[inline(always)]
    fn max_elem(self, other: Self) -> Self {
        self.max(other)
    }
    #[inline(always)]
    fn is_finite_vec(self) -> bool {
        self.is_finite()
    }
}

impl Vector for DVec3 {
    const DIM: usize = 3;
    const ZERO: Self = DVec3::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        DVec3::length_squared(self)
    }
    #[inline(always)]
    fn get(self, i: usize) -> f64 {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, value: f64) {
        self[i] = value;
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        DVec3::splat(v)
    }
    #[inline(always)]
    fn to3(self) -> DVec3 {
        self
    }
    #[inline(always)]
    fn from3(v: DVec3) -> Self {
        v
    }
    #[inline(always)]
    fn min_elem(self, other: Self) -> Self {
        self.min(other)
    }
    #[inline(always)]
    fn max_elem(self, other: Self) -> Self {
        self.max(other)
    }
    #[inline(always)]
    fn is_finite_vec(self) -> bool {
        self.is_finite()
    }
}
