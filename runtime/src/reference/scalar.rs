//! [`ModelScalar`] for the dual numbers of `num-dual`, so that the declared expressions
//! ([`RawModel`](crate::RawModel), [`RawTangent`](crate::RawTangent)) can be evaluated
//! on them and differentiated exactly.
//!
//! Implemented for [`Dual`], [`Dual2`], [`HyperDual`], [`DualVec`] and [`Dual2Vec`]
//! (the last two with static sizes `Const<K>`, which are the only `Copy` ones), each
//! generic over its inner number, so nested duals such as `Dual2<DualSVec64<3>>` work
//! too. The innermost real type is `f64`: the reference computes in double precision.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Scalar};
use num_dual::{
    Derivative, Dual, Dual2, Dual2Vec, DualNum, DualStruct, DualVec, HyperDual, HyperDualVec,
};

use crate::ModelScalar;

/// Every part of a (possibly nested) dual number, the real part and every derivative,
/// is exactly zero.
///
/// `num-dual`'s own `Zero::is_zero` looks at the real part only; the reference needs
/// the full test to tell a constant exponent from a varying one in
/// [`ModelScalar::powf`].
pub trait AllZero {
    /// Whether all parts are `0.0` (or `-0.0`).
    fn all_zero(&self) -> bool;
}

impl AllZero for f64 {
    #[inline]
    fn all_zero(&self) -> bool {
        *self == 0.0
    }
}

impl<T: AllZero + Scalar, R: Dim, C: Dim> AllZero for Derivative<T, R, C>
where
    DefaultAllocator: Allocator<R, C>,
{
    #[inline]
    fn all_zero(&self) -> bool {
        // `None` is num-dual's representation of a derivative known to be zero.
        self.0
            .as_ref()
            .is_none_or(|m| m.iter().all(AllZero::all_zero))
    }
}

impl<T: AllZero> AllZero for Dual<T> {
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero() && self.eps.all_zero()
    }
}

impl<T: AllZero> AllZero for Dual2<T> {
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero() && self.v1.all_zero() && self.v2.all_zero()
    }
}

impl<T: AllZero> AllZero for HyperDual<T> {
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero()
            && self.eps1.all_zero()
            && self.eps2.all_zero()
            && self.eps1eps2.all_zero()
    }
}

impl<T: AllZero + Scalar, const K: usize> AllZero for DualVec<T, Const<K>> {
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero() && self.eps.all_zero()
    }
}

impl<T: AllZero + Scalar, const K: usize> AllZero for Dual2Vec<T, Const<K>> {
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero() && self.v1.all_zero() && self.v2.all_zero()
    }
}

impl<T: AllZero + Scalar, const K: usize, const L: usize> AllZero
    for HyperDualVec<T, Const<K>, Const<L>>
{
    #[inline]
    fn all_zero(&self) -> bool {
        self.re.all_zero()
            && self.eps1.all_zero()
            && self.eps2.all_zero()
            && self.eps1eps2.all_zero()
    }
}

/// The body shared by every dual type: each operation is num-dual's, except
/// `powf` (which must accept a dual exponent) and `abs` (written out so that the
/// branch is visibly on the real part).
macro_rules! model_scalar_via_dual_num {
    () => {
        #[inline]
        fn from_f64(x: f64) -> Self {
            <Self as From<f64>>::from(x)
        }
        #[inline]
        fn powi(self, n: i32) -> Self {
            DualNum::powi(&self, n)
        }
        /// `self^e`. With a constant exponent (every derivative part of `e` exactly
        /// zero, the usual case of a declared parameter or literal) this is num-dual's
        /// `powf`, which like `f64::powf` is defined for a negative base and an integer
        /// exponent; otherwise `exp(e ln self)`, defined for a positive base only.
        #[inline]
        fn powf(self, e: Self) -> Self {
            let e_re = DualStruct::re(&e);
            if (e - <Self as From<f64>>::from(e_re)).all_zero() {
                DualNum::powf(&self, e_re)
            } else {
                DualNum::powd(&self, e)
            }
        }
        #[inline]
        fn sqrt(self) -> Self {
            DualNum::sqrt(&self)
        }
        #[inline]
        fn sin(self) -> Self {
            DualNum::sin(&self)
        }
        #[inline]
        fn cos(self) -> Self {
            DualNum::cos(&self)
        }
        #[inline]
        fn tan(self) -> Self {
            DualNum::tan(&self)
        }
        #[inline]
        fn exp(self) -> Self {
            DualNum::exp(&self)
        }
        #[inline]
        fn ln(self) -> Self {
            DualNum::ln(&self)
        }
        #[inline]
        fn asin(self) -> Self {
            DualNum::asin(&self)
        }
        #[inline]
        fn acos(self) -> Self {
            DualNum::acos(&self)
        }
        #[inline]
        fn atan(self) -> Self {
            DualNum::atan(&self)
        }
        /// `atan(self / x)` plus the multiple of π that puts the real part where
        /// `f64::atan2` does: the same derivatives (those of the angle of (x, y)), and the
        /// value of `atan2`. Undefined on the axis x = 0, where `atan2` itself is smooth
        /// but this form divides by zero; the reference is never evaluated there in
        /// vsc's tests.
        #[inline]
        fn atan2(self, x: Self) -> Self {
            let (y_re, x_re) = (DualStruct::re(&self), DualStruct::re(&x));
            let branch = y_re.atan2(x_re) - (y_re / x_re).atan();
            DualNum::atan(&(self / x)) + <Self as From<f64>>::from(branch)
        }
        #[inline]
        fn sinh(self) -> Self {
            DualNum::sinh(&self)
        }
        #[inline]
        fn cosh(self) -> Self {
            DualNum::cosh(&self)
        }
        #[inline]
        fn tanh(self) -> Self {
            DualNum::tanh(&self)
        }
        /// `|self|`: `-self` when the real part is negative, `self` otherwise (so the
        /// derivative at 0 is taken as +1, one of the subgradients).
        #[inline]
        fn abs(self) -> Self {
            if DualStruct::re(&self) < 0.0 {
                -self
            } else {
                self
            }
        }
    };
}

impl<T> ModelScalar for Dual<T>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}

impl<T> ModelScalar for Dual2<T>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}

impl<T> ModelScalar for HyperDual<T>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}

impl<T, const K: usize> ModelScalar for DualVec<T, Const<K>>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}

impl<T, const K: usize> ModelScalar for Dual2Vec<T, Const<K>>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}

impl<T, const K: usize, const L: usize> ModelScalar for HyperDualVec<T, Const<K>, Const<L>>
where
    T: DualNum<Primitive = f64> + Copy + AllZero,
{
    model_scalar_via_dual_num!();
}
