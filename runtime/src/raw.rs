//! The user's model expressions exactly as declared, generic over the scalar.
//!
//! `vsc::plant!` emits these untouched by CasADi, so that the numeric reference can
//! evaluate them on dual numbers and differentiate them independently.

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::Real;

/// A scalar the declared expressions can be evaluated on: `f32`, `f64`, and (feature
/// `reference`) the dual numbers of `num-dual`.
///
/// It has exactly the operations a `plant!` expression may use.
pub trait ModelScalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant.
    fn from_f64(x: f64) -> Self;
    /// `x.powi(n)`.
    fn powi(self, n: i32) -> Self;
    /// `x.powf(e)`.
    fn powf(self, e: Self) -> Self;
    /// `x.sqrt()`.
    fn sqrt(self) -> Self;
    /// `x.sin()`.
    fn sin(self) -> Self;
    /// `x.cos()`.
    fn cos(self) -> Self;
    /// `x.tan()`.
    fn tan(self) -> Self;
    /// `x.exp()`.
    fn exp(self) -> Self;
    /// `x.ln()`.
    fn ln(self) -> Self;
    /// `x.abs()`.
    fn abs(self) -> Self;
    /// `x.asin()`.
    fn asin(self) -> Self;
    /// `x.acos()`.
    fn acos(self) -> Self;
    /// `x.atan()`.
    fn atan(self) -> Self;
    /// `y.atan2(x)`, the angle of (x, y).
    fn atan2(self, x: Self) -> Self;
    /// `x.sinh()`.
    fn sinh(self) -> Self;
    /// `x.cosh()`.
    fn cosh(self) -> Self;
    /// `x.tanh()`.
    fn tanh(self) -> Self;
}

macro_rules! impl_model_scalar_for_real {
    ($($t:ty),*) => {$(
        impl ModelScalar for $t {
            #[inline(always)]
            fn from_f64(x: f64) -> Self { <$t as Real>::from_f64(x) }
            #[inline(always)]
            fn powi(self, n: i32) -> Self { Real::powi(self, n) }
            #[inline(always)]
            fn powf(self, e: Self) -> Self { Real::powf(self, e) }
            #[inline(always)]
            fn sqrt(self) -> Self { Real::sqrt(self) }
            #[inline(always)]
            fn sin(self) -> Self { Real::sin(self) }
            #[inline(always)]
            fn cos(self) -> Self { Real::cos(self) }
            #[inline(always)]
            fn tan(self) -> Self { Real::tan(self) }
            #[inline(always)]
            fn exp(self) -> Self { Real::exp(self) }
            #[inline(always)]
            fn ln(self) -> Self { Real::ln(self) }
            #[inline(always)]
            fn abs(self) -> Self { Real::abs(self) }
            #[inline(always)]
            fn asin(self) -> Self { Real::asin(self) }
            #[inline(always)]
            fn acos(self) -> Self { Real::acos(self) }
            #[inline(always)]
            fn atan(self) -> Self { Real::atan(self) }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self { Real::atan2(self, x) }
            #[inline(always)]
            fn sinh(self) -> Self { Real::sinh(self) }
            #[inline(always)]
            fn cosh(self) -> Self { Real::cosh(self) }
            #[inline(always)]
            fn tanh(self) -> Self { Real::tanh(self) }
        }
    )*};
}

impl_model_scalar_for_real!(f32, f64);

/// The declared model `M(q)`, `F(q, q')`, `φ(q)` (eq. 1-2) as the user wrote it,
/// with the parameters taken from `self`.
pub trait RawModel<const N: usize, const M: usize> {
    /// The declared inertia, row by row.
    fn raw_inertia<S: ModelScalar>(&self, q: [S; N]) -> [[S; N]; N];
    /// The declared bias.
    fn raw_bias<S: ModelScalar>(&self, q: [S; N], qd: [S; N]) -> [S; N];
    /// The declared constraint.
    fn raw_constraint<S: ModelScalar>(&self, q: [S; N]) -> [S; M];
}

/// The declared free coordinates `X2(q)` of the transformed model (eq. 8-12).
pub trait RawTangent<const N: usize, const M: usize, const P: usize>: RawModel<N, M> {
    /// The declared `tangent` expressions.
    fn raw_tangent<S: ModelScalar>(&self, q: [S; N]) -> [S; P];
}
