//! The scalar the generated code is generic over.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar the generated straight-line code runs on: `f32` or `f64`.
///
/// Every operation is branch-free where the hardware allows: [`Real::sign`],
/// [`Real::abs`], [`Real::min`] and [`Real::max`] are selects, not jumps. With the
/// `std` feature the transcendental functions call the platform's math library,
/// otherwise [`libm`]; with `branch-free-trig`, `sin` and `cos` are the branch-free
/// polynomials of [`crate::trig`].
///
/// # Example
///
/// Code generic over `Real` runs in `f32` and `f64` alike, as the generated plants do:
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// use vsc::Real;
///
/// fn pendulum_torque<R: Real>(m: R, l: R, q: R) -> R {
///     m * R::from_f64(9.81) * l * q.sin()
/// }
/// let (single, double) = (pendulum_torque(1.0f32, 0.5, 0.3), pendulum_torque(1.0f64, 0.5, 0.3));
/// assert!((single.to_f64() - double).abs() < 1e-6);
/// // The sign of eq. (17) is 0 at 0, unlike f64::signum.
/// assert_eq!((0.0f64.sign(), (-2.0f64).sign()), (0.0, -1.0));
/// ```
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Default
    + PartialOrd
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The scalar nearest to `x` (exact for `f64`, rounded to nearest for `f32`).
    fn from_f64(x: f64) -> Self;
    /// The value as an `f64` (exact for both `f32` and `f64`).
    fn to_f64(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Tangent.
    fn tan(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Arcsine, in [−π/2, π/2].
    fn asin(self) -> Self;
    /// Arccosine, in [0, π].
    fn acos(self) -> Self;
    /// Arctangent, in (−π/2, π/2).
    fn atan(self) -> Self;
    /// The angle of the point (`x`, `self`), in (−π, π]: `y.atan2(x)`.
    fn atan2(self, x: Self) -> Self;
    /// Hyperbolic sine.
    fn sinh(self) -> Self;
    /// Hyperbolic cosine.
    fn cosh(self) -> Self;
    /// Hyperbolic tangent.
    fn tanh(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// The square `x·x`, the generated code's `OP_SQ`. One multiplication; an interval
    /// type overrides it, because the product of an interval with itself treats the two
    /// factors as independent (`[−1, 1]·[−1, 1] = [−1, 1]`, not `[0, 1]`), and a sum of
    /// such squares could then reach below zero under a square root.
    #[inline(always)]
    fn square(self) -> Self {
        self * self
    }
    /// Real power.
    fn powf(self, e: Self) -> Self;
    /// Absolute value (clears the sign bit).
    fn abs(self) -> Self;
    /// The sign function of the paper's eq. (17): 1, -1, or 0 at 0 (not `f64::signum`,
    /// which gives 1 at +0). NaN maps to 0.
    fn sign(self) -> Self;
    /// `self` with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// The sign `s = copysign(1, x)` of a Householder reflection
    /// `v = x + s ‖x‖ e₁` of the bridge's `D = Q R` (for `T = D⁻¹`) and projectors.
    /// The reflection is correct with either sign, `s` only keeps `v` away from
    /// cancellation, so an interval type may take one sign where `x`'s interval holds
    /// zero (docs/MATH.md, "Certified switching bounds").
    #[inline(always)]
    fn reflection_sign(self) -> Self {
        Self::from_f64(1.0).copysign(self)
    }
    /// The smaller of two values: `self` if `self < other`, else `other`; one `minsd` on
    /// x86-64, never a jump (C's `fmin` needs a NaN fix-up that the compiler may emit as
    /// a conditional jump). With a NaN, `other`; so the boundary layer's
    /// `sat(z) = min(1, max(−1, z))` passes a NaN `z` through.
    fn min(self, other: Self) -> Self;
    /// The larger of two values: `self` if `self > other`, else `other` (`maxsd`); with
    /// a NaN, `other`.
    fn max(self, other: Self) -> Self;
}

/// One function of `std` (feature `std`) or of `libm` (otherwise), unary or binary.
macro_rules! std_or_libm {
    ($t:ident, $method:ident, $libm:ident) => {
        #[inline(always)]
        fn $method(self) -> Self {
            #[cfg(feature = "std")]
            return $t::$method(self);
            #[cfg(not(feature = "std"))]
            return libm::$libm(self);
        }
    };
    ($t:ident, $method:ident, $libm:ident, $other:ident) => {
        #[inline(always)]
        fn $method(self, $other: Self) -> Self {
            #[cfg(feature = "std")]
            return $t::$method(self, $other);
            #[cfg(not(feature = "std"))]
            return libm::$libm(self, $other);
        }
    };
}

macro_rules! impl_real {
    (
        $t:ident, $sqrt:ident, $sin:ident, $cos:ident, $tan:ident, $exp:ident, $ln:ident,
        $pow:ident, $asin:ident, $acos:ident, $atan:ident, $atan2:ident, $sinh:ident,
        $cosh:ident, $tanh:ident
    ) => {
        impl Real for $t {
            std_or_libm!($t, asin, $asin);
            std_or_libm!($t, acos, $acos);
            std_or_libm!($t, atan, $atan);
            std_or_libm!($t, atan2, $atan2, x);
            std_or_libm!($t, sinh, $sinh);
            std_or_libm!($t, cosh, $cosh);
            std_or_libm!($t, tanh, $tanh);
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                #[cfg(feature = "std")]
                return $t::sqrt(self);
                #[cfg(not(feature = "std"))]
                return libm::$sqrt(self);
            }
            #[inline(always)]
            fn sin(self) -> Self {
                #[cfg(feature = "branch-free-trig")]
                return crate::trig::sin_cos(self as f64).0 as $t;
                #[cfg(all(feature = "std", not(feature = "branch-free-trig")))]
                return $t::sin(self);
                #[cfg(not(any(feature = "std", feature = "branch-free-trig")))]
                return libm::$sin(self);
            }
            #[inline(always)]
            fn cos(self) -> Self {
                #[cfg(feature = "branch-free-trig")]
                return crate::trig::sin_cos(self as f64).1 as $t;
                #[cfg(all(feature = "std", not(feature = "branch-free-trig")))]
                return $t::cos(self);
                #[cfg(not(any(feature = "std", feature = "branch-free-trig")))]
                return libm::$cos(self);
            }
            #[inline(always)]
            fn tan(self) -> Self {
                #[cfg(feature = "std")]
                return $t::tan(self);
                #[cfg(not(feature = "std"))]
                return libm::$tan(self);
            }
            #[inline(always)]
            fn exp(self) -> Self {
                #[cfg(feature = "std")]
                return $t::exp(self);
                #[cfg(not(feature = "std"))]
                return libm::$exp(self);
            }
            #[inline(always)]
            fn ln(self) -> Self {
                #[cfg(feature = "std")]
                return $t::ln(self);
                #[cfg(not(feature = "std"))]
                return libm::$ln(self);
            }
            #[inline(always)]
            fn powi(self, n: i32) -> Self {
                #[cfg(feature = "std")]
                return $t::powi(self, n);
                #[cfg(not(feature = "std"))]
                return powi_by_squaring(self, n);
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                #[cfg(feature = "std")]
                return $t::powf(self, e);
                #[cfg(not(feature = "std"))]
                return libm::$pow(self, e);
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $t::abs(self)
            }
            #[inline(always)]
            fn sign(self) -> Self {
                ((self > 0.0) as u8 as $t) - ((self < 0.0) as u8 as $t)
            }
            #[inline(always)]
            fn copysign(self, sign: Self) -> Self {
                $t::copysign(self, sign)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                select::$t(self, other, select::Order::Min)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                select::$t(self, other, select::Order::Max)
            }
        }
    };
}

impl_real!(
    f64, sqrt, sin, cos, tan, exp, log, pow, asin, acos, atan, atan2, sinh, cosh, tanh
);
impl_real!(
    f32, sqrtf, sinf, cosf, tanf, expf, logf, powf, asinf, acosf, atanf, atan2f, sinhf, coshf,
    tanhf
);

/// `a < b ? a : b` and `a > b ? a : b` as one instruction. On x86-64 the `minsd`/`maxsd`
/// (`minss`/`maxss`) intrinsics: written as a compare and select, LLVM may vectorise the
/// compare and then pick the lane with a conditional jump (it did in the three-link
/// arm's `ns_vsc`), and `f64::min`'s NaN fix-up may become a `jp`.
mod select {
    /// Which of the two.
    #[derive(Clone, Copy, PartialEq, Eq)]
    pub(super) enum Order {
        Min,
        Max,
    }

    #[inline(always)]
    pub(super) fn f64(a: f64, b: f64, order: Order) -> f64 {
        #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
        // SAFETY: the intrinsics need SSE2, which this cfg requires (and x86-64 always
        // has); they only compute on registers.
        unsafe {
            use core::arch::x86_64::{_mm_cvtsd_f64, _mm_max_sd, _mm_min_sd, _mm_set_sd};
            let (a, b) = (_mm_set_sd(a), _mm_set_sd(b));
            _mm_cvtsd_f64(match order {
                Order::Min => _mm_min_sd(a, b),
                Order::Max => _mm_max_sd(a, b),
            })
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
        match order {
            Order::Min => {
                if a < b {
                    a
                } else {
                    b
                }
            }
            Order::Max => {
                if a > b {
                    a
                } else {
                    b
                }
            }
        }
    }

    #[inline(always)]
    pub(super) fn f32(a: f32, b: f32, order: Order) -> f32 {
        #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
        // SAFETY: the intrinsics need SSE2, which this cfg requires (and x86-64 always
        // has); they only compute on registers.
        unsafe {
            use core::arch::x86_64::{_mm_cvtss_f32, _mm_max_ss, _mm_min_ss, _mm_set_ss};
            let (a, b) = (_mm_set_ss(a), _mm_set_ss(b));
            _mm_cvtss_f32(match order {
                Order::Min => _mm_min_ss(a, b),
                Order::Max => _mm_max_ss(a, b),
            })
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
        match order {
            Order::Min => {
                if a < b {
                    a
                } else {
                    b
                }
            }
            Order::Max => {
                if a > b {
                    a
                } else {
                    b
                }
            }
        }
    }
}

/// `x^n` by repeated squaring; with a constant `n` (as in generated code) the loop
/// unrolls to multiplications.
#[cfg(not(feature = "std"))]
#[inline(always)]
fn powi_by_squaring<T: Copy + Mul<Output = T> + Div<Output = T> + From<u8>>(x: T, n: i32) -> T {
    let mut result = T::from(1u8);
    let mut base = x;
    let mut e = n.unsigned_abs();
    while e > 0 {
        if e & 1 == 1 {
            result = result * base;
        }
        base = base * base;
        e >>= 1;
    }
    if n < 0 { T::from(1u8) / result } else { result }
}

#[cfg(test)]
mod tests {
    use super::Real;

    #[test]
    fn sign_is_zero_at_zero_and_follows_the_sign_elsewhere() {
        assert_eq!(Real::sign(0.0_f64), 0.0);
        assert_eq!(Real::sign(-0.0_f64), 0.0);
        assert_eq!(Real::sign(2.5_f64), 1.0);
        assert_eq!(Real::sign(-1e-300_f64), -1.0);
        assert_eq!(Real::sign(f64::NAN), 0.0);
        assert_eq!(Real::sign(-3.0_f32), -1.0);
    }

    #[test]
    fn min_and_max_select_and_pass_a_nan_second_operand_through() {
        assert_eq!(Real::min(-1.0_f32, 1.0), -1.0);
        assert_eq!(Real::max(-1.0_f64, 1.0), 1.0);
        assert_eq!(Real::min(f64::NAN, 1.0), 1.0);
        assert!(Real::min(1.0, f64::NAN).is_nan());
        assert!(Real::max(-1.0, f64::NAN).is_nan());
        // The saturation sat(z) = min(1, max(−1, z)) as the generated laws write it.
        let sat = |z: f64| Real::min(1.0, Real::max(-1.0, z));
        assert_eq!((sat(3.0), sat(-3.0), sat(0.5)), (1.0, -1.0, 0.5));
        assert!(sat(f64::NAN).is_nan());
    }
}
