//! The discrete-time force loop of a sampled controller (`docs/MATH.md`, "The digital
//! force loop").
//!
//! A rigid contact answers an input at once, so a digital controller that holds u for
//! one period and feeds back the last force reading λm closes
//! `λ(k+1) − λd = −G_f (λm(k) − λd) + δ` around the contact: a loop gain of −G_f at any
//! rate, which diverges for the paper's G_f = 100. The reading therefore enters through
//! a first-order filter, `λf ← λf + a (λm − λf)`, and the law sees λf. The loop becomes
//! `λf(k+1) − λd = (1 − a (1 + G_f)) (λf(k) − λd) + a δ`, stable iff
//! `0 < a (1 + g) < 2` for every eigenvalue g of G_f, with the continuous loop's
//! steady-state force error `δ / (1 + G_f)`.

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::Real;

/// How a sampled controller chooses the coefficient `a` of its force filter
/// `λf ← λf + a (λm − λf)`, from the force gain G_f and the sampling period h.
///
/// Write `ḡ` for the largest Gershgorin bound of G_f's eigenvalues,
/// `maxᵢ (G_ii + Σ_(j≠i) |G_ij|)` (G_f's largest eigenvalue when it is diagonal, as in
/// the paper).
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # use vsc_derive::plant;
/// # plant! {
/// #     pub struct Bead {
/// #         coordinates: [x, y],
/// #         velocities: [dx, dy],
/// #         parameters: { m: 1.0 },
/// #         inertia: [[m, 0.0], [0.0, m]],
/// #         bias: [0.0, 9.81 * m],
/// #         constraint: [y - x.powi(2)],
/// #         tangent: [x],
/// #     }
/// # }
/// use vsc::{ForceFilter, SamplingError, TVscController, TVscGains};
///
/// // The paper's G_f = 100 at 1 kHz.
/// let build = |filter| TVscController::with_force_filter(Bead::<f64>::default(), TVscGains::paper_example(), 1e-3, filter);
/// let a = |filter| build(filter).map(|c| c.force_loop().coefficient());
/// assert_eq!(a(ForceFilter::Deadbeat)?, 1.0 / 101.0);
/// // A 100 rad/s force bandwidth averages the reading over about 10 periods.
/// assert!((a(ForceFilter::Bandwidth(100.0))? - (1.0 - (-0.1f64).exp()) / 101.0).abs() < 1e-15);
/// assert!(a(ForceFilter::OneSampleDelay)? < 1.0 / (4.0 * 100.0));
/// // The raw reading, a = 1: a (1 + g) = 101 breaks 0 < a (1 + g) < 2.
/// assert!(matches!(a(ForceFilter::Coefficient(1.0)), Err(SamplingError::UnstableForceLoop { .. })));
/// # Ok::<(), SamplingError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ForceFilter<R> {
    /// `a = 1 / (1 + ḡ)`: the fastest choice. For a scalar (or `g I`) G_f the force
    /// error is the continuous loop's `δ / (1 + G_f)` one period later, and the sampled
    /// loop converges to the continuous one as the period shrinks. It tolerates a gain
    /// error of the contact geometry up to a factor `2 + 1/G_f`, and stays stable, but
    /// poorly damped, with one period of measurement delay.
    #[default]
    Deadbeat,
    /// `a = (1 − exp(−ω h)) / (1 + ḡ)` for a force bandwidth ω in rad/s: the force
    /// error decays as `exp(−ω t)` instead of in one period (ω → ∞ is
    /// [`ForceFilter::Deadbeat`]). A lower ω averages sensor noise over more samples
    /// and damps the loop under measurement delay (`docs/MATH.md`).
    Bandwidth(R),
    /// `a = 1 / (1 + 2ḡ + 2 √(ḡ (ḡ + 1)))`, about `1 / (4ḡ + 2)`: for a force reading
    /// one period late. The loop `z² − (1 − a) z + a G_f = 0` is then stable (it needs
    /// `a g < 1`) and best damped, with a double pole at `z = (1 − a)/2 ≈ 1/2`, where
    /// [`ForceFilter::Deadbeat`] rings with poles of modulus `√(G_f / (1 + G_f))`.
    OneSampleDelay,
    /// `a` given directly; the controller is only built if `0 < a (1 + g) < 2` for
    /// every eigenvalue g of G_f. `Coefficient(1)` feeds the raw reading back and is
    /// stable only for G_f < 1.
    Coefficient(R),
}

/// Why a controller could not be built: its gains, or the rate it is sampled at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SamplingError {
    /// A gain is not finite, or breaks the sign its law needs.
    Gain {
        /// The gain as the paper writes it (`C`, `ε1`, `Ŵ`, `G_f`, ...).
        gain: &'static str,
        /// The row at fault (from 0) of a vector or matrix gain.
        row: Option<usize>,
        /// The column at fault (from 0) of a matrix gain.
        column: Option<usize>,
        /// Its value.
        value: f64,
        /// What it must be, and why.
        rule: &'static str,
    },
    /// The boundary layer grows faster than a sliding surface converges: the paper's
    /// condition under eq. (29), `0 ≤ ε2 < c_i` for every slope, fails.
    LayerGrowth {
        /// ε2.
        epsilon2: f64,
        /// The slope it reaches (from 0).
        index: usize,
        /// That slope c_i.
        slope: f64,
    },
    /// The sampling period is not a positive finite number of seconds.
    Period(f64),
    /// G_f is not symmetric: entries (i, j) and (j, i) differ.
    AsymmetricForceGain {
        /// Row.
        i: usize,
        /// Column.
        j: usize,
    },
    /// `I + G_f` is not positive definite: an eigenvalue of G_f is at or below −1, so
    /// no coefficient makes the loop stable.
    ForceGainBelowMinusOne,
    /// The filter coefficient breaks `0 < a (1 + g) < 2` for an eigenvalue g of G_f.
    UnstableForceLoop {
        /// The coefficient a.
        coefficient: f64,
        /// The largest eigenvalue of G_f (its Gershgorin bound if G_f is not diagonal).
        largest_gain: f64,
    },
    /// The bandwidth of [`ForceFilter::Bandwidth`] is not a positive finite number.
    Bandwidth(f64),
    /// The model error bounds of a sampled boundary layer are not finite and
    /// non-negative (κ positive), or so large that `κ h (k C + b) ≥ 1.8` and no layer
    /// keeps the sampled surface stable.
    ModelError {
        /// κ.
        mass_ratio: f64,
        /// b.
        bias_velocity_gain: f64,
    },
}

impl fmt::Display for SamplingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const RULE: &str = "the sampled force loop λf ← λf + a (λm − λf) is stable iff \
                            0 < a (1 + g) < 2 for every eigenvalue g of G_f";
        match *self {
            Self::Gain {
                gain,
                row,
                column,
                value,
                rule,
            } => {
                write!(f, "the gain {gain}")?;
                match (row, column) {
                    (Some(i), Some(j)) => write!(f, "[({i}, {j})]")?,
                    (Some(i), None) => write!(f, "[{i}]")?,
                    _ => {}
                }
                write!(f, " = {value} must be {rule}")
            }
            Self::LayerGrowth {
                epsilon2,
                index,
                slope,
            } => write!(
                f,
                "the boundary layer growth ε2 = {epsilon2} must be below every sliding surface \
                 slope (0 ≤ ε2 < c_i, the condition under eq. 29), but C[{index}] = {slope}: \
                 lower ε2 or raise C"
            ),
            Self::Period(h) => write!(
                f,
                "the sampling period must be a positive, finite number of seconds, not {h}"
            ),
            Self::AsymmetricForceGain { i, j } => write!(
                f,
                "the force gain G_f must be symmetric, but entries ({i}, {j}) and ({j}, {i}) differ"
            ),
            Self::ForceGainBelowMinusOne => write!(
                f,
                "{RULE}, so G_f needs every eigenvalue above −1 (I + G_f positive definite); \
                 this G_f has one at or below −1"
            ),
            Self::UnstableForceLoop {
                coefficient,
                largest_gain,
            } => write!(
                f,
                "{RULE}; here a = {coefficient} and g = {largest_gain} give \
                 a (1 + g) = {}: use ForceFilter::Deadbeat (a = 1/(1 + G_f) = {}), or a \
                 coefficient below 2/(1 + g) = {}",
                coefficient * (1.0 + largest_gain),
                1.0 / (1.0 + largest_gain),
                2.0 / (1.0 + largest_gain),
            ),
            Self::Bandwidth(omega) => write!(
                f,
                "the force bandwidth must be a positive, finite number of rad/s, not {omega}"
            ),
            Self::ModelError {
                mass_ratio,
                bias_velocity_gain,
            } => write!(
                f,
                "a sampled boundary layer is stable iff h κ (Ŵ/ε + k C + b) < 2 (k = 1 for \
                 the proportional surface, 2 for the integral one), so it needs κ > 0, \
                 b ≥ 0, both finite, and κ h (k C + b) < 1.8; κ = {mass_ratio}, \
                 b = {bias_velocity_gain} break it: raise the rate or lower C"
            ),
        }
    }
}

impl core::error::Error for SamplingError {}

/// The sampling period, checked positive and finite.
pub(super) fn checked_period<R: Real>(period: R) -> Result<R, SamplingError> {
    let h = period.to_f64();
    if h > 0.0 && h.is_finite() {
        Ok(period)
    } else {
        Err(SamplingError::Period(h))
    }
}

/// The filtered force reading of a sampled controller: the coefficient `a` and the
/// state λf of `λf ← λf + a (λm − λf)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceLoop<R: Real, const M: usize> {
    coefficient: R,
    filtered: Option<SVector<R, M>>,
}

impl<R: Real, const M: usize> ForceLoop<R, M> {
    /// The filter of `design` for the force gain `g_f` at the sampling period `period`.
    ///
    /// # Errors
    ///
    /// [`SamplingError`] if G_f is not symmetric, has an eigenvalue at or below −1, or
    /// the coefficient breaks `0 < a (1 + g) < 2`; or if `period` or the bandwidth is
    /// not positive and finite.
    pub fn new(
        design: ForceFilter<R>,
        g_f: &SMatrix<R, M, M>,
        period: R,
    ) -> Result<Self, SamplingError> {
        let h = checked_period(period)?.to_f64();
        let g = g_f.map(Real::to_f64);
        for i in 0..M {
            for j in 0..i {
                if g[(i, j)] != g[(j, i)] {
                    return Err(SamplingError::AsymmetricForceGain { i, j });
                }
            }
        }
        // 1 + g > 0 for every eigenvalue g: I + G_f positive definite.
        if !is_positive_definite(&(SMatrix::identity() + g)) {
            return Err(SamplingError::ForceGainBelowMinusOne);
        }
        let bound = gershgorin_upper(&g);
        let coefficient = match design {
            ForceFilter::Deadbeat => 1.0 / (1.0 + bound),
            ForceFilter::Bandwidth(omega) => {
                let omega = omega.to_f64();
                if !(omega > 0.0 && omega.is_finite()) {
                    return Err(SamplingError::Bandwidth(omega));
                }
                -libm::expm1(-omega * h) / (1.0 + bound)
            }
            ForceFilter::OneSampleDelay => {
                1.0 / (1.0 + 2.0 * bound + 2.0 * libm::sqrt(bound * (bound + 1.0)))
            }
            ForceFilter::Coefficient(a) => a.to_f64(),
        };
        // a (1 + g) < 2 for every g: (2/a − 1) I − G_f positive definite.
        let stable = coefficient > 0.0
            && is_positive_definite(&(SMatrix::identity() * (2.0 / coefficient - 1.0) - g));
        if !stable {
            return Err(SamplingError::UnstableForceLoop {
                coefficient,
                largest_gain: bound,
            });
        }
        Ok(Self {
            coefficient: R::from_f64(coefficient),
            filtered: None,
        })
    }

    /// The coefficient `a`.
    pub fn coefficient(&self) -> R {
        self.coefficient
    }

    /// The filtered force λf after the last [`ForceLoop::update`], `None` before it.
    pub fn filtered(&self) -> Option<SVector<R, M>> {
        self.filtered
    }

    /// Takes the reading `measured` and returns the new λf. The first update starts
    /// the filter at the reading itself (`λf = λm`), the state of a loop at rest, so
    /// that a controller taking over a loop at rest does so without a bump: in steady
    /// state λf = λm = λd + δ/(1 + G_f). (Starting from λf = λd instead would feed the
    /// whole disturbance δ, not δ/(1 + G_f), into the first period's force.)
    pub fn update(&mut self, measured: &SVector<R, M>) -> SVector<R, M> {
        let previous = self.filtered.unwrap_or(*measured);
        let a = self.coefficient;
        let next = previous.zip_map(measured, |f, m| f + a * (m - f));
        self.filtered = Some(next);
        next
    }
}

/// `maxᵢ (G_ii + Σ_(j≠i) |G_ij|)`, an upper bound of every eigenvalue of `g`
/// (Gershgorin's circle theorem); exact for a diagonal `g`.
fn gershgorin_upper<const M: usize>(g: &SMatrix<f64, M, M>) -> f64 {
    (0..M)
        .map(|i| {
            g[(i, i)]
                + (0..M)
                    .filter(|&j| j != i)
                    .map(|j| libm::fabs(g[(i, j)]))
                    .sum::<f64>()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Whether the symmetric `a` is positive definite: a Cholesky factorisation with every
/// pivot positive. Hand-written because `Real` is not nalgebra's `RealField` and this
/// runs in `no_std`; m is the number of constraints, a few at most.
fn is_positive_definite<const M: usize>(a: &SMatrix<f64, M, M>) -> bool {
    let mut l = SMatrix::<f64, M, M>::zeros();
    for j in 0..M {
        let pivot = a[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if !(pivot > 0.0 && pivot.is_finite()) {
            return false;
        }
        l[(j, j)] = libm::sqrt(pivot);
        for i in j + 1..M {
            l[(i, j)] =
                (a[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) / l[(j, j)];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(g: f64) -> SMatrix<f64, 1, 1> {
        SMatrix::from([[g]])
    }

    #[test]
    fn deadbeat_is_one_over_one_plus_the_gain() {
        let filter = ForceLoop::new(ForceFilter::Deadbeat, &scalar(100.0), 1e-3).unwrap();
        assert_eq!(filter.coefficient(), 1.0 / 101.0);
    }

    #[test]
    fn the_one_sample_delay_filter_has_a_double_pole_near_one_half() {
        let g = 100.0;
        let a = ForceLoop::new(ForceFilter::OneSampleDelay, &scalar(g), 1e-3)
            .unwrap()
            .coefficient();
        // z² − (1 − a) z + a g has the double root (1 − a)/2: discriminant zero.
        let discriminant = (1.0 - a) * (1.0 - a) - 4.0 * a * g;
        assert!(discriminant.abs() < 1e-12, "{discriminant:e}");
        assert!(((1.0 - a) / 2.0 - 0.5).abs() < 2e-3);
        assert!(a * g < 1.0);
    }

    #[test]
    fn bandwidth_follows_the_rate() {
        let at = |h: f64| {
            ForceLoop::new(ForceFilter::Bandwidth(200.0), &scalar(100.0), h)
                .unwrap()
                .coefficient()
        };
        // a (1 + G_f) = 1 − exp(−ω h): 0.181 at 1 kHz, 0.551 at 250 Hz.
        assert!((at(1e-3) * 101.0 - (1.0 - (-0.2f64).exp())).abs() < 1e-15);
        assert!((at(4e-3) * 101.0 - (1.0 - (-0.8f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn the_raw_reading_at_the_papers_gain_is_rejected_with_the_rule() {
        let error =
            ForceLoop::new(ForceFilter::Coefficient(1.0), &scalar(100.0), 1e-3).unwrap_err();
        assert_eq!(
            error,
            SamplingError::UnstableForceLoop {
                coefficient: 1.0,
                largest_gain: 100.0
            }
        );
        let message = error.to_string();
        assert!(
            message.contains("stable iff 0 < a (1 + g) < 2"),
            "{message}"
        );
        assert!(message.contains("a (1 + g) = 101"), "{message}");
        // Just inside and just outside the rule.
        assert!(
            ForceLoop::new(ForceFilter::Coefficient(1.99 / 101.0), &scalar(100.0), 1e-3).is_ok()
        );
        assert!(
            ForceLoop::new(ForceFilter::Coefficient(2.01 / 101.0), &scalar(100.0), 1e-3).is_err()
        );
        assert!(ForceLoop::new(ForceFilter::Coefficient(0.0), &scalar(100.0), 1e-3).is_err());
    }

    #[test]
    fn the_rule_holds_for_every_eigenvalue_of_a_coupled_gain() {
        // Eigenvalues 1 and 9; Gershgorin bounds 9 and 9 (not diagonal, so ḡ = 9 is
        // exact here by symmetry).
        let g = SMatrix::<f64, 2, 2>::from([[5.0, 4.0], [4.0, 5.0]]);
        assert!(ForceLoop::new(ForceFilter::Coefficient(0.199), &g, 1e-3).is_ok());
        assert!(ForceLoop::new(ForceFilter::Coefficient(0.201), &g, 1e-3).is_err());
        // Positive definite but with a Gershgorin disc reaching −1: accepted.
        let g = SMatrix::<f64, 2, 2>::from([[1.0, 2.0], [2.0, 5.0]]);
        assert!(ForceLoop::new(ForceFilter::Deadbeat, &g, 1e-3).is_ok());
        let g = SMatrix::<f64, 2, 2>::from([[1.0, 2.0], [2.5, 5.0]]);
        assert_eq!(
            ForceLoop::new(ForceFilter::Deadbeat, &g, 1e-3).unwrap_err(),
            SamplingError::AsymmetricForceGain { i: 1, j: 0 }
        );
        assert_eq!(
            ForceLoop::new(ForceFilter::Deadbeat, &scalar(-1.0), 1e-3).unwrap_err(),
            SamplingError::ForceGainBelowMinusOne
        );
    }

    #[test]
    fn bad_periods_and_bandwidths_are_rejected() {
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                ForceLoop::new(ForceFilter::Deadbeat, &scalar(1.0), h),
                Err(SamplingError::Period(_))
            ));
        }
        assert!(matches!(
            ForceLoop::new(ForceFilter::Bandwidth(f64::NAN), &scalar(1.0), 1e-3),
            Err(SamplingError::Bandwidth(_))
        ));
    }

    #[test]
    fn the_deadbeat_loop_settles_in_one_step_on_a_rigid_contact() {
        // The geometry-exact loop λm(k+1) − λd = −G_f (λf(k) − λd) + δ.
        let (g, desired, delta) = (100.0, 3.0, 0.5);
        let mut filter = ForceLoop::new(ForceFilter::Deadbeat, &scalar(g), 1e-3).unwrap();
        let mut measured = 10.0;
        for _ in 0..3 {
            let f = filter.update(&SVector::from([measured]))[0];
            measured = desired - g * (f - desired) + delta;
        }
        // The continuous loop's error δ / (1 + G_f).
        assert!(
            (measured - desired - delta / (1.0 + g)).abs() < 1e-12,
            "{measured}"
        );
    }
}
