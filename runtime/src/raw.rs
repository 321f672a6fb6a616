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

/// The declared model, `φ(q)` (eq. 2) and the dynamics of eq. (1) in the form the user
/// declared them, with the parameters taken from `self`.
pub trait RawModel<const N: usize, const M: usize> {
    /// The declared constraint.
    fn raw_constraint<S: ModelScalar>(&self, q: [S; N]) -> [S; M];

    /// Hands the declared dynamics to `reader`: [`DynamicsReader::matrices`] for a
    /// plant declared with `inertia` and `bias`, [`DynamicsReader::energies`] for one
    /// declared by its energies (`kinetic`, `potential`, `forces`) or a URDF.
    fn read_dynamics<D: DynamicsReader<N>>(&self, reader: D) -> D::Output;
}

/// Dynamics declared as `M(q)` and `F(q, q')` (eq. 1): `inertia` and `bias`.
pub trait RawMatrices<const N: usize> {
    /// The declared inertia, row by row.
    fn raw_inertia<S: ModelScalar>(&self, q: [S; N]) -> [[S; N]; N];
    /// The declared bias.
    fn raw_bias<S: ModelScalar>(&self, q: [S; N], qd: [S; N]) -> [S; N];
}

/// Dynamics declared by their energies, from which Lagrange's equations give eq. (1):
/// `M = ∂²T/∂q'²` and `F = (∂²T/∂q'∂q) q' − ∂T/∂q + ∂V/∂q − Q`.
pub trait RawEnergies<const N: usize> {
    /// The kinetic energy `T(q, q')`, quadratic in `q'`.
    fn raw_kinetic<S: ModelScalar>(&self, q: [S; N], qd: [S; N]) -> S;
    /// The potential energy `V(q)`.
    fn raw_potential<S: ModelScalar>(&self, q: [S; N]) -> S;
    /// The non-conservative generalized forces `Q(q, q')` (zero when none are
    /// declared).
    fn raw_forces<S: ModelScalar>(&self, q: [S; N], qd: [S; N]) -> [S; N];
}

/// Something computed from a plant's declared dynamics, whichever form they were
/// declared in (the visitor of [`RawModel::read_dynamics`]).
pub trait DynamicsReader<const N: usize> {
    /// What the reader computes.
    type Output;
    /// From `M` and `F` as declared.
    fn matrices<D: RawMatrices<N> + ?Sized>(self, dynamics: &D) -> Self::Output;
    /// From `T`, `V` and `Q` as declared.
    fn energies<D: RawEnergies<N> + ?Sized>(self, dynamics: &D) -> Self::Output;
}

/// The declared free coordinates `X2(q)` of the transformed model (eq. 8-12).
pub trait RawTangent<const N: usize, const M: usize, const P: usize>: RawModel<N, M> {
    /// The declared `tangent` expressions.
    fn raw_tangent<S: ModelScalar>(&self, q: [S; N]) -> [S; P];
}
