//! Branch-free sine and cosine (feature `branch-free-trig`), so that a law's time does
//! not depend on its input: no call, no conditional jump, the same instructions for
//! every argument.
//!
//! Accuracy: at most 2 ulp from the correctly rounded result for |x| ≤ 10⁴ (tested
//! against the platform's libm at random points and at the doubles nearest to
//! multiples of π/2, where the reduction is hardest). Beyond, the error grows with
//! |x| (the Cody-Waite reduction carries 118 bits of π/2, about 1 ulp per 10⁴ of |x|);
//! past |x| = 2⁵⁰ the quadrant is wrong. Joint angles of a controller are far inside.
//! NaN and ±∞ give NaN.
//!
//! The method is fdlibm's (Sun, 1993, freely redistributable): the argument is reduced
//! to `r = x − k π/2` with `|r| ≤ π/4` (a three-part Cody-Waite reduction in
//! double-double arithmetic), then fdlibm's minimax kernels (`__kernel_sin`,
//! `__kernel_cos` of FreeBSD's msun, with the tail of r) give sin r and cos r, and the
//! quadrant `k mod 4` picks and signs one of them by arithmetic rather than branches.
//! (So `sin(−0)` is `+0`.)
//! Hand-written: libm's and std's are branchy by design (they select the reduction by
//! the argument's size), and no crate offers a branch-free, `no_std` one.

#![allow(
    clippy::excessive_precision,
    reason = "fdlibm's constants as published, to 21 significant digits; each is the double nearest to its digits"
)]

/// `1.5 · 2⁵²`: adding it rounds a double of magnitude below 2⁵¹ to an integer, which
/// then sits in the low bits of the sum's mantissa.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// π/2 in three parts of 33 bits each (so that `k · PIO2_<i>` is exact for `|k| < 2²⁰`)
/// and the tail of the third: fdlibm's `pio2_1`, `pio2_2`, `pio2_3`, `pio2_3t`.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

/// fdlibm's `__kernel_sin` coefficients.
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

/// fdlibm's `__kernel_cos` coefficients.
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `a + b` as an unevaluated sum `(s, e)` with `s = fl(a + b)` exactly (Knuth's
/// TwoSum, branch-free).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(sin x, cos x)`, branch-free; see the [module documentation](self).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // k = round(x · 2/π); its low two bits are the quadrant.
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUND;
    let quadrant = shifted.to_bits() & 3;
    let k = shifted - ROUND;
    // r = x − k π/2 as a double-double (head, tail): the first two products are exact
    // and the first difference is exact (Sterbenz), the rest are TwoSums.
    let t = x - k * PIO2_1;
    let (head, tail) = two_sum(t, -k * PIO2_2);
    let (head, carry) = two_sum(head, -k * PIO2_3);
    let (head, tail) = two_sum(head, tail + carry - k * PIO2_3T);
    let (sin, cos) = (kernel_sin(head, tail), kernel_cos(head, tail));
    // Quadrant 0: (sin r, cos r); 1: (cos r, −sin r); 2: (−sin r, −cos r);
    // 3: (−cos r, sin r). Picked and signed by multiplying with 0, 1 and ±1 (exact, as
    // both kernels are finite): LLVM turns a select or a bit-mask blend into a branch
    // when only one of the two results is used, but may not drop a multiplication by
    // zero without fast-math.
    let odd = (quadrant & 1) as f64;
    let even = 1.0 - odd;
    let sin_sign = 1.0 - (quadrant & 2) as f64;
    let cos_sign = 1.0 - ((quadrant + 1) & 2) as f64;
    (
        (sin * even + cos * odd) * sin_sign,
        (cos * even + sin * odd) * cos_sign,
    )
}

/// sin(x + y) for |x| ≤ π/4 and |y| ≤ ulp(x)/2: fdlibm's `__kernel_sin(x, y, 1)`.
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| ≤ π/4 and |y| ≤ ulp(x)/2: FreeBSD msun's `__kernel_cos(x, y)`.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + (z * r - x * y))
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::sin_cos;

    /// The distance from `a` to `b` in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    /// A reproducible sequence in [−limit, limit] (a 64-bit LCG; no dependency).
    fn points(count: usize, limit: f64, seed: u64) -> impl Iterator<Item = f64> {
        let mut state = seed;
        (0..count).map(move |_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * limit
        })
    }

    fn worst(xs: impl Iterator<Item = f64>) -> (f64, f64) {
        xs.fold((0.0_f64, 0.0), |(worst, at), x| {
            let (s, c) = sin_cos(x);
            let e = ulps(s, x.sin()).max(ulps(c, x.cos()));
            if e > worst { (e, x) } else { (worst, at) }
        })
    }

    #[test]
    fn within_two_ulp_on_the_stated_range() {
        for limit in [1.0, 10.0, 1e3, 1e4] {
            let (error, at) = worst(points(200_000, limit, 7));
            eprintln!("|x| ≤ {limit:e}: {error:.3} ulp at most (x = {at:e})");
            assert!(error <= 2.0, "{error} ulp at x = {at:e} (|x| ≤ {limit})");
        }
    }

    #[test]
    fn within_two_ulp_next_to_multiples_of_half_pi() {
        // The doubles nearest to k π/2 and their neighbours, where r = x − k π/2 is
        // tiny and every bit of the reduction counts.
        let near = (-6366_i64..=6366).flat_map(|k| {
            let x = k as f64 * core::f64::consts::FRAC_PI_2;
            let up = f64::from_bits(x.to_bits() + 1);
            let down = f64::from_bits(x.to_bits().wrapping_sub(1));
            [x, up, down]
        });
        let (error, at) = worst(near.filter(|x| x.abs() <= 1e4));
        eprintln!("next to k π/2: {error:.3} ulp at most (x = {at:e})");
        assert!(error <= 2.0, "{error} ulp at x = {at:e}");
    }

    #[test]
    fn exact_where_it_must_be_and_nan_outside() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(-0.0).0 == 0.0);
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}: {s}, {c}");
        }
    }
}
