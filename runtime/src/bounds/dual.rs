//! Forward-mode dual numbers over any [`Real`]: the scalar that carries a directional
//! derivative through the generated code.
//!
//! `Dual<R>` pairs a value with its derivative along one direction. Seeding each
//! coordinate as `Dual { value: q_k, derivative: q'_k }` and evaluating the generated
//! plant code on it gives `M(q)` together with `Ṁ = Σ_k ∂M/∂q_k q'_k`, the quantity
//! the bound `N̂` of eq. (21) (used in Theorem 1) bounds. With `R = Interval` both
//! parts are enclosures over a box: every rule below is written with [`Real`]
//! operations on `R` alone (no comparison or branch on values), so its natural
//! interval extension encloses the derivative at every point of the box.
//!
//! Where a function is not differentiable (`abs`, `min`, `max`, `copysign` at their
//! kinks) the rule gives, at a point, one element of the generalised gradient, and for
//! an interval straddling the kink an enclosure of all of them, because `sign` of such
//! an interval is `[−1, 1]`. Across a jump (`sign`, `copysign` in its second argument,
//! `atan2` across its cut) there is no derivative: at a point the rule gives 0, and for
//! an interval that may cross the jump the derivative is unbounded, so no mean-value
//! bound is built across it.
//!
//! Written here rather than taken from `num-dual`: its dual numbers require the inner
//! type to implement its `DualNum` trait over a float (`DualNum<F: Float>`), which an
//! interval is not.

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::Real;

/// A value and its derivative along one direction.
///
/// As a [`Real`], it is forward-mode automatic differentiation, with the derivative
/// of a jump (`sign`, `copysign`, atan2's cut) unbounded over an interval that crosses
/// it (`docs/MATH.md`, "Certified switching bounds"). Equality compares both parts; the
/// order compares values only.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual<R> {
    /// The value.
    pub value: R,
    /// The derivative of the value along the seeded direction.
    pub derivative: R,
}

impl<R: Real> Dual<R> {
    /// `value` with derivative 0: a quantity that does not move along the direction.
    pub fn constant(value: R) -> Self {
        Self {
            value,
            derivative: R::from_f64(0.0),
        }
    }
}

impl<R: Real> Add for Dual<R> {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        Self {
            value: self.value + other.value,
            derivative: self.derivative + other.derivative,
        }
    }
}

impl<R: Real> Sub for Dual<R> {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        Self {
            value: self.value - other.value,
            derivative: self.derivative - other.derivative,
        }
    }
}

impl<R: Real> Neg for Dual<R> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            value: -self.value,
            derivative: -self.derivative,
        }
    }
}

impl<R: Real> Mul for Dual<R> {
    type Output = Self;
    /// `(a b)' = a' b + a b'`.
    fn mul(self, other: Self) -> Self {
        Self {
            value: self.value * other.value,
            derivative: self.derivative * other.value + self.value * other.derivative,
        }
    }
}

impl<R: Real> Div for Dual<R> {
    type Output = Self;
    /// `(a / b)' = (a' − q b') / b` with `q = a / b`: one division fewer than
    /// `(a' b − a b') / b²`, and for intervals no second occurrence of `b` squared.
    fn div(self, other: Self) -> Self {
        let quotient = self.value / other.value;
        Self {
            value: quotient,
            derivative: (self.derivative - quotient * other.derivative) / other.value,
        }
    }
}

impl<R: Real> PartialOrd for Dual<R> {
    /// The order of the values; the derivatives are ignored, so two duals with equal
    /// values and different derivatives compare `Equal` though they are not `==`.
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        self.value.partial_cmp(&other.value)
    }
}

/// 0 where `sign(v)` is constant (a point: `sign(v) − sign(v) = 0`), unbounded where
/// it may jump (an interval straddling 0: `[−2, 2] · MAX` overflows to `[−∞, ∞]`).
fn jump<R: Real>(v: R) -> R {
    (v.sign() - v.sign()) * R::from_f64(f64::MAX) * R::from_f64(f64::MAX)
}

impl<R: Real> Real for Dual<R> {
    /// A constant: `(x, 0)`.
    fn from_f64(x: f64) -> Self {
        Self {
            value: R::from_f64(x),
            derivative: R::from_f64(0.0),
        }
    }

    /// The value's `to_f64`; the derivative is dropped.
    fn to_f64(self) -> f64 {
        self.value.to_f64()
    }

    /// `(√x)' = x' / (2 √x)`.
    fn sqrt(self) -> Self {
        let root = self.value.sqrt();
        Self {
            value: root,
            derivative: self.derivative / (root + root),
        }
    }

    /// `(sin x)' = x' cos x`.
    fn sin(self) -> Self {
        Self {
            value: self.value.sin(),
            derivative: self.derivative * self.value.cos(),
        }
    }

    /// `(cos x)' = −x' sin x`.
    fn cos(self) -> Self {
        Self {
            value: self.value.cos(),
            derivative: -(self.derivative * self.value.sin()),
        }
    }

    /// `(tan x)' = x' (1 + tan² x)`.
    fn tan(self) -> Self {
        let tangent = self.value.tan();
        Self {
            value: tangent,
            derivative: self.derivative * (R::from_f64(1.0) + tangent.square()),
        }
    }

    /// `(eˣ)' = x' eˣ`.
    fn exp(self) -> Self {
        let e = self.value.exp();
        Self {
            value: e,
            derivative: self.derivative * e,
        }
    }

    /// `(ln x)' = x' / x`.
    fn ln(self) -> Self {
        Self {
            value: self.value.ln(),
            derivative: self.derivative / self.value,
        }
    }

    /// `(asin x)' = x' / √(1 − x²)`.
    fn asin(self) -> Self {
        Self {
            value: self.value.asin(),
            derivative: self.derivative / (R::from_f64(1.0) - self.value.square()).sqrt(),
        }
    }

    /// `(acos x)' = −x' / √(1 − x²)`.
    fn acos(self) -> Self {
        Self {
            value: self.value.acos(),
            derivative: -(self.derivative / (R::from_f64(1.0) - self.value.square()).sqrt()),
        }
    }

    /// `(atan x)' = x' / (1 + x²)`.
    fn atan(self) -> Self {
        Self {
            value: self.value.atan(),
            derivative: self.derivative / (R::from_f64(1.0) + self.value.square()),
        }
    }

    /// `atan2(y, x)' = (x y' − y x') / (x² + y²)`, with `self = y`; across the cut
    /// along the negative x axis the angle jumps by 2π, and the derivative is then
    /// unbounded as for [`Real::sign`]: the added term is 0 at a point and where
    /// `x > 0`, and unbounded for a box where `y` may change sign with `x ≤ 0`.
    fn atan2(self, x: Self) -> Self {
        let y = self;
        let across_cut = (y.derivative.abs() + x.derivative.abs())
            * jump(y.value)
            * (R::from_f64(1.0) - x.value.sign());
        Self {
            value: y.value.atan2(x.value),
            derivative: (x.value * y.derivative - y.value * x.derivative)
                / (x.value.square() + y.value.square())
                + across_cut,
        }
    }

    /// `(sinh x)' = x' cosh x`.
    fn sinh(self) -> Self {
        Self {
            value: self.value.sinh(),
            derivative: self.derivative * self.value.cosh(),
        }
    }

    /// `(cosh x)' = x' sinh x`.
    fn cosh(self) -> Self {
        Self {
            value: self.value.cosh(),
            derivative: self.derivative * self.value.sinh(),
        }
    }

    /// `(tanh x)' = x' (1 − tanh² x)`.
    fn tanh(self) -> Self {
        let t = self.value.tanh();
        Self {
            value: t,
            derivative: self.derivative * (R::from_f64(1.0) - t.square()),
        }
    }

    /// `(x²)' = 2 x x'`, with the value's own tight square.
    fn square(self) -> Self {
        Self {
            value: self.value.square(),
            derivative: (self.value + self.value) * self.derivative,
        }
    }

    /// `(xⁿ)' = n xⁿ⁻¹ x'`; exactly 0 for `n = 0` (also at `x = 0`, where `x⁻¹` is not
    /// finite).
    fn powi(self, n: i32) -> Self {
        let derivative = if n == 0 {
            R::from_f64(0.0)
        } else {
            R::from_f64(f64::from(n)) * self.value.powi(n - 1) * self.derivative
        };
        Self {
            value: self.value.powi(n),
            derivative,
        }
    }

    /// `(xᵉ)' = xᵉ (e' ln x + e x' / x)`, for `x > 0` (where `powf` of an interval is
    /// defined).
    fn powf(self, e: Self) -> Self {
        let power = self.value.powf(e.value);
        Self {
            value: power,
            derivative: power
                * (e.derivative * self.value.ln() + e.value * self.derivative / self.value),
        }
    }

    /// `|x|' = x' sign(x)`: 0 at `x = 0` (a subgradient), `x' · [−1, 1]` for an interval
    /// containing 0, which encloses every subgradient.
    fn abs(self) -> Self {
        Self {
            value: self.value.abs(),
            derivative: self.derivative * self.value.sign(),
        }
    }

    /// Derivative 0 where `sign` is constant; across its jump there is no derivative,
    /// and the result says so: `jump(v)` is 0 at a point, but for an interval
    /// straddling 0 it is unbounded, so a mean-value enclosure built on it is
    /// unbounded and never wrong.
    fn sign(self) -> Self {
        Self {
            value: self.value.sign(),
            derivative: self.derivative * jump(self.value),
        }
    }

    /// The value's sign, with derivative zero: the formulas it enters do not depend on
    /// which sign is taken ([`Real::reflection_sign`]), so they are smooth across `x = 0`.
    fn reflection_sign(self) -> Self {
        Self::constant(self.value.reflection_sign())
    }

    /// `|x| σ(s)` with `σ(s)` the sign of `s`: derivative `x' sign(result) sign(x)`,
    /// which is `x' σ(s) sign(x)` for `x ≠ 0`. At `x = 0` the result is `±0` and the
    /// derivative 0 (a subgradient, as for `abs`). Where `s` may change sign the
    /// result jumps, and the derivative is unbounded as for [`Real::sign`].
    fn copysign(self, sign: Self) -> Self {
        let value = self.value.copysign(sign.value);
        Self {
            value,
            derivative: self.derivative * (value.sign() * self.value.sign())
                + sign.derivative * jump(sign.value),
        }
    }

    /// `R::min` of the values; the derivative is that of `(a + b − |a − b|) / 2` by the
    /// rule for `abs`: `a'` where `a < b`, `b'` where `a > b`, their mean at `a = b`, and
    /// for intervals where the order is undecided an enclosure of both. The value is not
    /// taken from the formula, which rounds (`f64`) and widens (intervals).
    fn min(self, other: Self) -> Self {
        Self {
            value: self.value.min(other.value),
            derivative: R::from_f64(0.5)
                * (self.derivative + other.derivative - (self - other).abs().derivative),
        }
    }

    /// `R::max` of the values; the derivative is that of `(a + b + |a − b|) / 2`, as for
    /// [`Real::min`].
    fn max(self, other: Self) -> Self {
        Self {
            value: self.value.max(other.value),
            derivative: R::from_f64(0.5)
                * (self.derivative + other.derivative + (self - other).abs().derivative),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::Interval;

    type D = Dual<f64>;

    /// Across atan2's cut the angle jumps by 2π: a box of y straddling 0 at x = −1 must
    /// get an unbounded derivative, or a mean-value form would claim a narrow range
    /// (the second reading's counterexample: atan2(y, −1) on y ∈ [−0.1, 0.3]). Away
    /// from the cut (x > 0) the derivative stays bounded.
    #[test]
    fn atan2_across_its_cut_has_no_bounded_derivative() {
        let y = Dual {
            value: Interval::new(-0.1, 0.3),
            derivative: Interval::point(1.0),
        };
        let at = |x: f64| {
            y.atan2(Dual {
                value: Interval::point(x),
                derivative: Interval::point(0.0),
            })
            .derivative
        };
        assert!(!at(-1.0).is_bounded());
        assert!(at(1.0).is_bounded());
    }

    fn constant(x: f64) -> D {
        D::from_f64(x)
    }

    /// The step of the central differences.
    const STEP: f64 = 1e-5;

    /// Checks the derivative of `g` at `t = 0` against the central difference of its
    /// values, to a relative error of 1e-6 (absolute where the derivative is below 1).
    fn assert_derivative(name: &str, g: impl Fn(D) -> D) {
        let exact = g(Dual {
            value: 0.0,
            derivative: 1.0,
        })
        .derivative;
        let difference = (g(constant(STEP)).value - g(constant(-STEP)).value) / (2.0 * STEP);
        let error = (exact - difference).abs() / exact.abs().max(1.0);
        assert!(
            error < 1e-6,
            "{name}: derivative {exact}, central difference {difference}"
        );
    }

    /// Checks a unary function at each point, along the direction `x' = 1.3`.
    fn assert_unary(name: &str, f: fn(D) -> D, points: &[f64]) {
        for &p in points {
            assert_derivative(&format!("{name}({p})"), |t| {
                f(constant(p) + constant(1.3) * t)
            });
        }
    }

    /// Checks a binary function at each pair of points, along `(a', b') = (0.7, −1.1)`.
    fn assert_binary(name: &str, f: fn(D, D) -> D, points: &[(f64, f64)]) {
        for &(a, b) in points {
            assert_derivative(&format!("{name}({a}, {b})"), |t| {
                f(
                    constant(a) + constant(0.7) * t,
                    constant(b) - constant(1.1) * t,
                )
            });
        }
    }

    const ANYWHERE: [f64; 5] = [-2.3, -0.7, 0.05, 0.4, 1.9];
    const POSITIVE: [f64; 4] = [0.2, 1.0, 3.7, 12.5];
    const INSIDE_UNIT: [f64; 4] = [-0.8, -0.1, 0.3, 0.9];

    #[test]
    fn each_unary_derivative_matches_a_central_difference() {
        type Unary = (&'static str, fn(D) -> D, &'static [f64]);
        let unary: [Unary; 19] = [
            ("sqrt", Real::sqrt, &POSITIVE),
            ("sin", Real::sin, &ANYWHERE),
            ("cos", Real::cos, &ANYWHERE),
            ("tan", Real::tan, &[-1.2, -0.3, 0.6, 1.4]),
            ("exp", Real::exp, &ANYWHERE),
            ("ln", Real::ln, &POSITIVE),
            ("asin", Real::asin, &INSIDE_UNIT),
            ("acos", Real::acos, &INSIDE_UNIT),
            ("atan", Real::atan, &ANYWHERE),
            ("sinh", Real::sinh, &ANYWHERE),
            ("cosh", Real::cosh, &ANYWHERE),
            ("tanh", Real::tanh, &ANYWHERE),
            ("abs", Real::abs, &ANYWHERE),
            ("sign", Real::sign, &ANYWHERE),
            ("neg", |x| -x, &ANYWHERE),
            ("powi", |x| x.powi(7), &ANYWHERE),
            ("powi", |x| x.powi(-3), &ANYWHERE),
            ("powi", |x| x.powi(1), &ANYWHERE),
            ("powi", |x| x.powi(0), &ANYWHERE),
        ];
        for (name, f, points) in unary {
            assert_unary(name, f, points);
        }
    }

    #[test]
    fn each_binary_derivative_matches_a_central_difference() {
        type Binary = (&'static str, fn(D, D) -> D, &'static [(f64, f64)]);
        let anywhere: &[(f64, f64)] = &[(-2.3, 0.4), (0.7, -1.9), (1.5, 2.5), (-0.2, -3.0)];
        let positive_base: &[(f64, f64)] = &[(0.3, 2.5), (1.7, -0.6), (4.0, 0.5)];
        let binary: [Binary; 9] = [
            ("+", |a, b| a + b, anywhere),
            ("-", |a, b| a - b, anywhere),
            ("*", |a, b| a * b, anywhere),
            ("/", |a, b| a / b, anywhere),
            ("atan2", Real::atan2, anywhere),
            ("powf", Real::powf, positive_base),
            ("copysign", Real::copysign, anywhere),
            ("min", Real::min, anywhere),
            ("max", Real::max, anywhere),
        ];
        for (name, f, points) in binary {
            assert_binary(name, f, points);
        }
    }

    #[test]
    fn the_chain_rule_holds_for_a_composite() {
        // f(x) = sin(x²) eˣ / (1 + x²).
        let f = |x: D| (x * x).sin() * x.exp() / (constant(1.0) + x * x);
        let derivative = |x: f64| {
            let (s, c, e, w) = ((x * x).sin(), (x * x).cos(), x.exp(), 1.0 + x * x);
            (2.0 * x * c * e + s * e) / w - s * e * 2.0 * x / (w * w)
        };
        for p in ANYWHERE {
            let exact = f(Dual {
                value: p,
                derivative: 1.0,
            });
            assert!((exact.derivative - derivative(p)).abs() <= 1e-12 * derivative(p).abs());
            assert_derivative("composite", |t| f(constant(p) + t));
        }
    }

    #[test]
    fn a_square_and_a_reflection_sign_have_their_derivatives() {
        let at = |value: f64, derivative: f64| Dual { value, derivative };
        assert_eq!(at(-3.0, 2.0).square(), at(9.0, -12.0));
        assert_eq!(at(-3.0, 2.0).reflection_sign(), at(-1.0, 0.0));
        let across = Dual {
            value: Interval::new(-1.0, 2.0),
            derivative: Interval::point(1.0),
        }
        .square();
        assert_eq!(across.value.lo, 0.0);
    }

    #[test]
    fn kinks_give_subgradients() {
        let at = |value: f64, derivative: f64| Dual { value, derivative };
        assert_eq!(at(0.0, 2.0).abs(), at(0.0, 0.0));
        assert_eq!(at(0.0, 2.0).copysign(constant(-1.0)).derivative, 0.0);
        assert_eq!(at(-3.0, 2.0).copysign(constant(1.0)), at(3.0, -2.0));
        // At a = b, min and max take the mean of the two derivatives.
        assert_eq!(at(1.0, 2.0).min(at(1.0, 4.0)), at(1.0, 3.0));
        assert_eq!(at(1.0, 2.0).max(at(1.0, 4.0)), at(1.0, 3.0));
        // Away from it, the derivative of the argument selected, and its exact value.
        assert_eq!(at(1e-20, 2.0).min(at(1.0, 4.0)), at(1e-20, 2.0));
        assert_eq!(at(1e-20, 2.0).max(at(1.0, 4.0)), at(1.0, 4.0));
        assert_eq!(at(0.0, 5.0).powi(0), at(1.0, 0.0));
    }

    #[test]
    fn constants_conversion_and_order_use_the_value() {
        assert_eq!(
            constant(2.5),
            Dual {
                value: 2.5,
                derivative: 0.0
            }
        );
        let x = Dual {
            value: 2.5,
            derivative: -1.0,
        };
        assert_eq!(x.to_f64(), 2.5);
        assert_eq!(x.partial_cmp(&constant(2.5)), Some(Ordering::Equal));
        assert!(x < constant(3.0) && x > constant(-1.0));
    }

    #[test]
    fn nested_duals_give_second_derivatives() {
        // sin'' = −sin, through Dual<Dual<f64>>: the rules are generic over any Real.
        let x = Dual {
            value: Dual {
                value: 0.8,
                derivative: 1.0,
            },
            derivative: Dual {
                value: 1.0,
                derivative: 0.0,
            },
        };
        let second = x.sin().derivative.derivative;
        assert!((second + 0.8_f64.sin()).abs() < 1e-15);
    }
}
