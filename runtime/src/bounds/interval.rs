//! Closed intervals of `f64`, and interval arithmetic with outward rounding: the
//! scalar the certified bounds evaluate the generated code on.
//!
//! `Interval` implements [`Real`], so every function `vsc::plant!` generates runs on it
//! unchanged: `PaperPlant::<Interval>::with_parameters(θ_box).inertia(&q_box)` is an
//! enclosure of `{M(q; θ) : q ∈ q_box, θ ∈ θ_box}`. That is the natural interval
//! extension of the generated straight-line code, which is a correct (if not the
//! tightest) enclosure of each function's range (`docs/MATH.md`, "Certified switching
//! bounds").
//!
//! # Soundness
//!
//! Every operation returns an interval that contains the exact result of the operation
//! on every pair of reals in its operands:
//!
//! - `+`, `−`, `×`, `÷` and `sqrt` are correctly rounded in IEEE 754, so the exact
//!   result lies within half an ulp of the rounded one: each lower end is moved down
//!   and each upper end up by one ulp ([`f64::next_down`], [`f64::next_up`]), unless
//!   the operation was exact (a sum TwoSum finds exact, a product or quotient of 0).
//! - The transcendental functions come from [`libm`] (musl's, whatever the `std`
//!   feature). Their errors are within about 2 ulp (a second reading against mpmath
//!   found at most 1.2 ulp for sinh and atan2, 1.8 ulp for tanh); each end is moved
//!   outward by [`LIBM_ULPS`] ulps. Extrema inside the interval (sin and cos at their peaks, cosh
//!   at 0) are added where the interval may contain them, with a margin for the
//!   rounding of the argument reduction.
//! - Where the exact set is unbounded or a function is not defined on the whole
//!   interval (a division by an interval containing 0, `ln` or `sqrt` of one reaching
//!   below 0, `tan` across a pole), the result is [`Interval::ENTIRE`]: the certified
//!   bounds report such a box as unbounded and never clip it.
//!
//! Written here rather than taken from `inari`: inari needs an x86-64 Haswell target
//! CPU set for the whole build (without it, inari 2.0 does not compile: 49 errors) and
//! GMP and MPFR for its transcendental functions, which a `no_std` controller crate
//! cannot carry. What the bounds need is small: the operations of the expression table
//! with outward rounding.

use core::cmp::Ordering;
use core::f64::consts::{FRAC_PI_2, PI, TAU};
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::Real;

/// How many ulps each end of a libm result is moved outward: musl's functions are
/// within about 2 ulp of the exact result (1.8 ulp for tanh, the largest measured).
pub const LIBM_ULPS: u32 = 3;

/// A closed interval `[lo, hi]`; `lo = hi` fixes a coordinate.
///
/// As a [`Real`], it is interval arithmetic with outward rounding, where anything
/// unbounded or undefined on part of the interval gives the whole line
/// (`docs/MATH.md`, "Certified switching bounds").
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// use vsc::bounds::Interval;
/// use vsc::Real;
///
/// let x = Interval::new(-1.0, 2.0);
/// // x · x encloses x² on [−1, 2], which is [0, 4], and more: each factor varies alone.
/// let square = x * x;
/// assert!(square.contains(0.0) && square.contains(4.0) && square.contains(-2.0));
/// assert!(x.square().contains(4.0) && !x.square().contains(-0.5)); // x² itself: [0, 4]
/// // Division by an interval around 0 is unbounded.
/// assert!(!(Interval::point(1.0) / Interval::symmetric(1.0)).is_bounded());
/// assert_eq!(Interval::symmetric(3.0).magnitude(), 3.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interval {
    /// The lower end.
    pub lo: f64,
    /// The upper end.
    pub hi: f64,
}

/// `x` moved down by one ulp.
#[inline]
fn down(x: f64) -> f64 {
    x.next_down()
}

/// `x` moved up by one ulp.
#[inline]
fn up(x: f64) -> f64 {
    x.next_up()
}

/// `x` moved down by `n` ulps.
fn down_by(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = x.next_down();
    }
    x
}

/// `x` moved up by `n` ulps.
fn up_by(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = x.next_up();
    }
    x
}

/// `[lo, hi]`, or [`Interval::ENTIRE`] if an end is NaN (`∞ − ∞`, `∞ / ∞`).
fn checked(lo: f64, hi: f64) -> Interval {
    if lo.is_nan() || hi.is_nan() {
        Interval::ENTIRE
    } else {
        Interval::new(lo, hi)
    }
}

/// `a + b` rounded down (`toward_up = false`) or up: the rounded sum, moved one ulp
/// only when it is inexact, which the error-free transformation TwoSum tells
/// (Knuth: `a + b = s + e` exactly).
fn sum(a: f64, b: f64, toward_up: bool) -> f64 {
    let s = a + b;
    if !s.is_finite() {
        // Overflow (an end beyond ±MAX) or an infinite operand: moving the result
        // outward keeps it a bound (`down(∞) = MAX`, `up(−∞) = −MAX` are never asked).
        return if toward_up { up(s) } else { down(s) };
    }
    let b_virtual = s - a;
    let e = (a - (s - b_virtual)) + (b - b_virtual);
    match (toward_up, e) {
        (false, e) if e < 0.0 => down(s),
        (true, e) if e > 0.0 => up(s),
        _ => s,
    }
}

/// `x · y` rounded outward, exact when a factor is 0 (so that `0 · ∞` is 0: the
/// product set of `[0, a]` and `[b, ∞)` reaches 0, at `0 · b`).
fn product(x: f64, y: f64, toward_up: bool) -> f64 {
    if x == 0.0 || y == 0.0 {
        return 0.0;
    }
    let p = x * y;
    if toward_up { up(p) } else { down(p) }
}

/// `x / y` (`y ≠ 0`) rounded outward, exact when `x` is 0.
fn quotient(x: f64, y: f64, toward_up: bool) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let q = x / y;
    if toward_up { up(q) } else { down(q) }
}

/// `[f(lo), f(hi)]` of a nondecreasing libm function, widened by [`LIBM_ULPS`].
fn increasing(x: Interval, f: fn(f64) -> f64) -> Interval {
    if !x.is_bounded() {
        return Interval::ENTIRE;
    }
    let (lo, hi) = (f(x.lo), f(x.hi));
    // An inverted result means the function was not increasing over the interval
    // (a pole the test above missed): no enclosure but the whole line.
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Interval::ENTIRE;
    }
    Interval::new(down_by(lo, LIBM_ULPS), up_by(hi, LIBM_ULPS))
}

/// Whether `[lo, hi]` may contain a point `phase + 2πk`: the test errs towards yes, by
/// a margin (in periods) far above its own rounding, which grows with the argument
/// (`lo − phase`, the quotient and `TAU` itself round: about `4·10⁻¹⁷ |x|` periods).
fn may_contain_phase(lo: f64, hi: f64, phase: f64) -> bool {
    let margin = 1e-9 + 1e-15 * lo.abs().max(hi.abs());
    let first = ((lo - phase) / TAU - margin).ceil();
    let last = ((hi - phase) / TAU + margin).floor();
    first <= last
}

/// The largest argument the periodic functions reduce; beyond it they return their
/// whole range.
const LARGEST_REDUCED: f64 = 1_099_511_627_776.0; // 2⁴⁰

/// sin or cos of an interval: the ends' values, the peak `+1` where the interval may
/// contain `peak + 2πk`, and the trough `−1` where it may contain `peak + π + 2πk`.
fn periodic(x: Interval, f: fn(f64) -> f64, peak: f64) -> Interval {
    let whole = Interval::new(-1.0, 1.0);
    if !x.is_bounded() || x.hi - x.lo >= TAU || x.lo.abs().max(x.hi.abs()) > LARGEST_REDUCED {
        return whole;
    }
    let (a, b) = (f(x.lo), f(x.hi));
    let mut lo = down_by(a.min(b), LIBM_ULPS).max(-1.0);
    let mut hi = up_by(a.max(b), LIBM_ULPS).min(1.0);
    if may_contain_phase(x.lo, x.hi, peak) {
        hi = 1.0;
    }
    if may_contain_phase(x.lo, x.hi, peak + PI) {
        lo = -1.0;
    }
    Interval::new(lo, hi)
}

/// `x^n` for `x ≥ 0` by `n` multiplications, each rounded towards `−∞` (`toward_up =
/// false`) or `+∞`: a bound below or above the exact power.
fn power_of_nonnegative(x: f64, n: u32, toward_up: bool) -> f64 {
    let mut result = 1.0;
    for _ in 0..n {
        result = if toward_up {
            up(result * x)
        } else {
            down(result * x).max(0.0)
        };
    }
    result
}

impl Interval {
    /// Every real number: the result where a quantity is unbounded or undefined.
    pub const ENTIRE: Self = Self::new(f64::NEG_INFINITY, f64::INFINITY);

    /// `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// `[−radius, radius]`.
    pub const fn symmetric(radius: f64) -> Self {
        Self::new(-radius, radius)
    }

    /// `[x, x]`.
    pub const fn point(x: f64) -> Self {
        Self::new(x, x)
    }

    /// Whether `lo ≤ x ≤ hi`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether both ends are finite and `lo ≤ hi`.
    pub(super) fn is_valid(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite() && self.lo <= self.hi
    }

    /// Whether both ends are finite (an interval from the arithmetic always has
    /// `lo ≤ hi`).
    pub fn is_bounded(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    /// `hi − lo`, rounded up.
    pub fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }

    /// The midpoint, a point of the interval (for bounded intervals).
    pub fn midpoint(&self) -> f64 {
        if self.lo == self.hi {
            return self.lo;
        }
        (0.5 * self.lo + 0.5 * self.hi).clamp(self.lo, self.hi)
    }

    /// The magnitude `max |x|` over the interval: `max(|lo|, |hi|)`.
    pub fn magnitude(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// The smallest interval containing both.
    pub fn hull(&self, other: &Self) -> Self {
        Self::new(self.lo.min(other.lo), self.hi.max(other.hi))
    }

    /// The intersection, where the two are known to share a point (both enclose the
    /// same value); if rounding left them disjoint, the hull, which is still sound.
    pub(super) fn intersect(&self, other: &Self) -> Self {
        let (lo, hi) = (self.lo.max(other.lo), self.hi.min(other.hi));
        if lo <= hi {
            Self::new(lo, hi)
        } else {
            self.hull(other)
        }
    }

    /// Whether `self` lies in `other`.
    pub(super) fn is_subset_of(&self, other: &Self) -> bool {
        other.lo <= self.lo && self.hi <= other.hi
    }

    /// Whether `self` lies in the interior of `other`.
    pub(super) fn is_interior_to(&self, other: &Self) -> bool {
        other.lo < self.lo && self.hi < other.hi
    }

    /// The two halves at the midpoint.
    pub(super) fn bisect(&self) -> (Self, Self) {
        let middle = self.midpoint();
        (Self::new(self.lo, middle), Self::new(middle, self.hi))
    }
}

impl Add for Interval {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        checked(sum(self.lo, other.lo, false), sum(self.hi, other.hi, true))
    }
}

impl Sub for Interval {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        checked(
            sum(self.lo, -other.hi, false),
            sum(self.hi, -other.lo, true),
        )
    }
}

impl Neg for Interval {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }
}

/// `[min, max]` of `bound(x, y, toward_up)` over the four pairs of ends, each rounded
/// the way it bounds; the whole line if an end is NaN.
fn over_ends(a: Interval, b: Interval, bound: fn(f64, f64, bool) -> f64) -> Interval {
    if [a.lo, a.hi, b.lo, b.hi].iter().any(|x| x.is_nan()) {
        return Interval::ENTIRE;
    }
    let ends = [(a.lo, b.lo), (a.lo, b.hi), (a.hi, b.lo), (a.hi, b.hi)];
    let lo = ends
        .iter()
        .map(|&(x, y)| bound(x, y, false))
        .fold(f64::INFINITY, f64::min);
    let hi = ends
        .iter()
        .map(|&(x, y)| bound(x, y, true))
        .fold(f64::NEG_INFINITY, f64::max);
    checked(lo, hi)
}

impl Mul for Interval {
    type Output = Self;
    fn mul(self, other: Self) -> Self {
        over_ends(self, other, product)
    }
}

impl Div for Interval {
    type Output = Self;
    fn div(self, other: Self) -> Self {
        if !(other.lo > 0.0 || other.hi < 0.0) {
            return Self::ENTIRE;
        }
        over_ends(self, other, quotient)
    }
}

impl PartialOrd for Interval {
    /// `Less` if every point of `self` is below every point of `other`, `Greater` if
    /// above, `Equal` for equal points; otherwise the two are not ordered.
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        if self.hi < other.lo {
            Some(Ordering::Less)
        } else if self.lo > other.hi {
            Some(Ordering::Greater)
        } else if self.lo == self.hi && self == other {
            Some(Ordering::Equal)
        } else {
            None
        }
    }
}

impl Real for Interval {
    fn from_f64(x: f64) -> Self {
        Self::point(x)
    }

    /// The midpoint: a representative point, not an enclosure.
    fn to_f64(self) -> f64 {
        self.midpoint()
    }

    fn sqrt(self) -> Self {
        if self.lo.is_nan() || self.lo < 0.0 || self.hi.is_nan() {
            return Self::ENTIRE;
        }
        Self::new(down(self.lo.sqrt()).max(0.0), up(self.hi.sqrt()))
    }

    fn sin(self) -> Self {
        periodic(self, libm::sin, FRAC_PI_2)
    }

    fn cos(self) -> Self {
        periodic(self, libm::cos, 0.0)
    }

    fn tan(self) -> Self {
        if !self.is_bounded()
            || self.hi - self.lo >= PI
            || self.lo.abs().max(self.hi.abs()) > LARGEST_REDUCED
            || may_contain_phase(self.lo, self.hi, FRAC_PI_2)
            || may_contain_phase(self.lo, self.hi, -FRAC_PI_2)
        {
            return Self::ENTIRE;
        }
        increasing(self, libm::tan)
    }

    fn exp(self) -> Self {
        let e = increasing(self, libm::exp);
        Self::new(e.lo.max(0.0), e.hi)
    }

    fn ln(self) -> Self {
        if self.lo.is_nan() || self.lo <= 0.0 {
            return Self::ENTIRE;
        }
        increasing(self, libm::log)
    }

    fn asin(self) -> Self {
        if !(self.lo >= -1.0 && self.hi <= 1.0) {
            return Self::ENTIRE;
        }
        increasing(self, libm::asin)
    }

    fn acos(self) -> Self {
        if !(self.lo >= -1.0 && self.hi <= 1.0) {
            return Self::ENTIRE;
        }
        // Decreasing: acos(hi) ≤ acos(x) ≤ acos(lo).
        Self::new(
            down_by(libm::acos(self.hi), LIBM_ULPS),
            up_by(libm::acos(self.lo), LIBM_ULPS),
        )
    }

    fn atan(self) -> Self {
        increasing(self, libm::atan)
    }

    /// The angle of the points of the box `x × self`: the whole `[−π, π]` where the box
    /// reaches the origin or the cut along the negative x axis, else the hull of the
    /// corners' angles (the angle is continuous there, and its extremes over a convex
    /// set that does not contain the origin are at vertices).
    fn atan2(self, x: Self) -> Self {
        let whole = Self::new(down_by(-PI, LIBM_ULPS), up_by(PI, LIBM_ULPS));
        if !self.is_bounded() || !x.is_bounded() || (x.lo <= 0.0 && self.contains(0.0)) {
            return whole;
        }
        let corners = [
            libm::atan2(self.lo, x.lo),
            libm::atan2(self.lo, x.hi),
            libm::atan2(self.hi, x.lo),
            libm::atan2(self.hi, x.hi),
        ];
        let lo = corners.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self::new(down_by(lo, LIBM_ULPS), up_by(hi, LIBM_ULPS))
    }

    fn sinh(self) -> Self {
        increasing(self, libm::sinh)
    }

    fn cosh(self) -> Self {
        // Even, increasing in |x|.
        let magnitude = self.abs();
        let c = increasing(magnitude, libm::cosh);
        Self::new(c.lo.max(1.0), c.hi)
    }

    fn tanh(self) -> Self {
        let t = increasing(self, libm::tanh);
        Self::new(t.lo.max(-1.0), t.hi.min(1.0))
    }

    /// `x²` over the interval: `[0, max(lo², hi²)]` across zero, as [`Real::powi`].
    fn square(self) -> Self {
        self.powi(2)
    }

    /// By repeated multiplication with directed rounding (`f64::powi` is not
    /// correctly rounded); even powers through `|x|`, so `[−1, 1]²` is `[0, 1]`.
    fn powi(self, n: i32) -> Self {
        if self.lo.is_nan() || self.hi.is_nan() {
            return Self::ENTIRE;
        }
        let k = n.unsigned_abs();
        let positive = if k == 0 {
            Self::point(1.0)
        } else if k.is_multiple_of(2) {
            let m = self.abs();
            Self::new(
                power_of_nonnegative(m.lo, k, false),
                power_of_nonnegative(m.hi, k, true),
            )
        } else {
            // Odd powers are increasing: a bound of lo^k below and of hi^k above.
            let signed = |x: f64, toward_up: bool| {
                if x >= 0.0 {
                    power_of_nonnegative(x, k, toward_up)
                } else {
                    -power_of_nonnegative(-x, k, !toward_up)
                }
            };
            Self::new(signed(self.lo, false), signed(self.hi, true))
        };
        if n < 0 {
            Self::point(1.0) / positive
        } else {
            positive
        }
    }

    /// `exp(e · ln x)`, defined for `x > 0`.
    fn powf(self, e: Self) -> Self {
        if self.lo.is_nan() || self.lo <= 0.0 {
            return Self::ENTIRE;
        }
        (e * self.ln()).exp()
    }

    fn abs(self) -> Self {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            -self
        } else {
            Self::new(0.0, (-self.lo).max(self.hi))
        }
    }

    /// `[sign(lo), sign(hi)]`: the sign function of eq. (17) is nondecreasing.
    fn sign(self) -> Self {
        Self::new(self.lo.sign(), self.hi.sign())
    }

    fn copysign(self, sign: Self) -> Self {
        let magnitude = self.abs();
        if sign.lo > 0.0 {
            magnitude
        } else if sign.hi < 0.0 {
            -magnitude
        } else {
            magnitude.hull(&-magnitude)
        }
    }

    /// One sign for the whole interval: its own where it excludes zero, else that of
    /// its midpoint. Sound because each formula the sign enters is correct for either
    /// sign ([`Real::reflection_sign`]); where the chosen sign cancels, a later
    /// division by an interval holding zero makes the result unbounded.
    fn reflection_sign(self) -> Self {
        if self.lo.is_nan() || self.hi.is_nan() {
            return Self::ENTIRE;
        }
        let positive = self.lo > 0.0 || (self.hi >= 0.0 && self.midpoint() >= 0.0);
        Self::point(if positive { 1.0 } else { -1.0 })
    }

    fn min(self, other: Self) -> Self {
        Self::new(self.lo.min(other.lo), self.hi.min(other.hi))
    }

    fn max(self, other: Self) -> Self {
        Self::new(self.lo.max(other.lo), self.hi.max(other.hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points spread over an interval, its ends included.
    fn points(x: Interval) -> impl Iterator<Item = f64> {
        (0..=200).map(move |i| x.lo + (x.hi - x.lo) * f64::from(i) / 200.0)
    }

    fn encloses(enclosure: Interval, value: f64) -> bool {
        enclosure.lo <= value && value <= enclosure.hi
    }

    const BOXES: [Interval; 7] = [
        Interval::new(-1.0, 1.0),
        Interval::new(0.1, 2.0),
        Interval::new(-3.5, -0.25),
        Interval::new(1.0, 1.0),
        Interval::new(-7.0, 9.0),
        Interval::new(1.5, 1.6),
        Interval::new(-0.3, 0.0),
    ];

    #[test]
    fn each_function_encloses_its_values_on_a_grid() {
        type Unary = (&'static str, fn(Interval) -> Interval, fn(f64) -> f64);
        let unary: [Unary; 16] = [
            ("sqrt", <Interval as Real>::sqrt, f64::sqrt),
            ("sin", <Interval as Real>::sin, f64::sin),
            ("cos", <Interval as Real>::cos, f64::cos),
            ("tan", <Interval as Real>::tan, f64::tan),
            ("exp", <Interval as Real>::exp, f64::exp),
            ("ln", <Interval as Real>::ln, f64::ln),
            ("asin", <Interval as Real>::asin, f64::asin),
            ("acos", <Interval as Real>::acos, f64::acos),
            ("atan", <Interval as Real>::atan, f64::atan),
            ("sinh", <Interval as Real>::sinh, f64::sinh),
            ("cosh", <Interval as Real>::cosh, f64::cosh),
            ("tanh", <Interval as Real>::tanh, f64::tanh),
            ("abs", <Interval as Real>::abs, f64::abs),
            ("sign", <Interval as Real>::sign, <f64 as Real>::sign),
            ("powi 2", |x| x.powi(2), |x| x.powi(2)),
            ("powi -3", |x| x.powi(-3), |x| x.powi(-3)),
        ];
        for x in BOXES {
            for (name, enclose, f) in unary {
                let e = enclose(x);
                for p in points(x) {
                    let v = f(p);
                    assert!(
                        v.is_nan() || encloses(e, v),
                        "{name}({p}) = {v} is outside {e:?}, the enclosure over {x:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn arithmetic_encloses_its_values_on_a_grid() {
        type Binary = (
            &'static str,
            fn(Interval, Interval) -> Interval,
            fn(f64, f64) -> f64,
        );
        let binary: [Binary; 8] = [
            ("+", |a, b| a + b, |a, b| a + b),
            ("-", |a, b| a - b, |a, b| a - b),
            ("*", |a, b| a * b, |a, b| a * b),
            ("/", |a, b| a / b, |a, b| a / b),
            ("atan2", <Interval as Real>::atan2, f64::atan2),
            ("powf", <Interval as Real>::powf, f64::powf),
            ("min", <Interval as Real>::min, f64::min),
            ("copysign", <Interval as Real>::copysign, f64::copysign),
        ];
        for a in BOXES {
            for b in BOXES {
                for (name, enclose, f) in binary {
                    let e = enclose(a, b);
                    for x in points(a).step_by(10) {
                        for y in points(b).step_by(10) {
                            let v = f(x, y);
                            assert!(
                                v.is_nan() || encloses(e, v),
                                "{name}({x}, {y}) = {v} is outside {e:?} over {a:?}, {b:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_square_across_zero_starts_at_zero() {
        let x = Interval::new(-1.0, 2.0);
        assert!(
            (x * x).lo <= -2.0,
            "a product treats its factors as independent"
        );
        let square = x.square();
        assert!(square.lo == 0.0 && square.contains(4.0) && square.hi < 4.0 + 1e-12);
        let negative = Interval::new(-3.0, -2.0).square();
        assert!(negative.contains(4.0) && negative.contains(9.0) && negative.lo > 4.0 - 1e-12);
    }

    #[test]
    fn a_reflection_sign_is_one_sign_for_the_whole_interval() {
        let sign = |lo, hi| Interval::new(lo, hi).reflection_sign();
        assert_eq!(sign(0.5, 2.0), Interval::point(1.0));
        assert_eq!(sign(-2.0, -0.5), Interval::point(-1.0));
        assert_eq!(sign(-1e-9, 2.0), Interval::point(1.0));
        assert_eq!(sign(-2.0, 1e-9), Interval::point(-1.0));
        assert_eq!(sign(0.0, 0.0), Interval::point(1.0));
        assert_eq!(
            Interval::new(f64::NAN, 1.0).reflection_sign(),
            Interval::ENTIRE
        );
    }

    #[test]
    fn rounding_is_outward_even_where_the_result_is_inexact() {
        let third = Interval::point(1.0) / Interval::point(3.0);
        assert!(
            third.lo < third.hi,
            "1/3 is not a float: {third:?} must straddle it"
        );
        let tenth = Interval::point(0.1) * Interval::point(3.0);
        assert!(tenth.contains(0.1 * 3.0));
        let sum = Interval::point(1e16) + Interval::point(1.0);
        assert!(sum.lo <= 1e16 && sum.hi >= 1e16 + 2.0);
    }

    #[test]
    fn extrema_inside_are_found_and_poles_give_the_entire_line() {
        let around_peak = Interval::new(1.0, 2.0).sin();
        assert_eq!(around_peak.hi, 1.0);
        let around_trough = Interval::new(3.0, 3.3).cos();
        assert_eq!(around_trough.lo, -1.0);
        assert_eq!(Interval::new(1.5, 1.7).tan(), Interval::ENTIRE);
        assert_eq!(Interval::new(-1.0, 1.0).ln(), Interval::ENTIRE);
        assert_eq!(
            Interval::point(1.0) / Interval::new(-1.0, 1.0),
            Interval::ENTIRE
        );
        assert_eq!(Interval::new(-1.0, 4.0).sqrt(), Interval::ENTIRE);
        assert_eq!(Interval::new(-1.0, 1.0).powi(2).lo, 0.0);
    }

    /// Near 5·10⁹ the interval holds a peak of sin (π/2 + 2πk, checked with mpmath by
    /// the second reading that found it), and near 1.3·10¹⁰ a trough of cos: a fixed
    /// margin of the reduction missed both.
    #[test]
    fn extrema_at_large_arguments_are_found() {
        let peak = Interval::new(5171030413.895511, 5171030413.895512);
        assert_eq!(peak.sin().hi, 1.0);
        assert_eq!(peak.tan(), Interval::ENTIRE);
        let trough = Interval::new(12721792909.259039, 12721792909.25904);
        assert_eq!(trough.cos().lo, -1.0);
    }

    #[test]
    fn an_end_zero_times_an_infinite_end_is_zero_not_nan() {
        let p = Interval::new(0.0, 1.0) * Interval::new(1.0, f64::INFINITY);
        assert_eq!(p.lo, 0.0);
        assert_eq!(p.hi, f64::INFINITY);
    }
}
