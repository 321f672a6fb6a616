//! Switching bounds from boxes: `Ŵ` of Theorem 2 / Corollary 3 (eq. 38-39, 50-51) and
//! `M̂`, `N̂`, `Ĥ` of Theorem 1 (eq. 21), by dense sampling plus local refinement; and
//! certified upper bounds on `W` by interval arithmetic and branch and bound
//! ([`certify_transformed`], [`certify_sliding`], [`certify_tube`]; `docs/MATH.md`, "Certified switching
//! bounds").
//!
//! The variable structure laws need bounds on what the nominal model gets wrong, over
//! the range of parameters and motions the plant will see. Given the nominal plant
//! (the controller's model), a box of parameter values (the true plant is
//! [`Parameters::with_parameters`] of a point in it) and a box of states, these
//! functions search for the largest magnitude of each uncertain quantity:
//!
//! - [`transformed_bounds`]: `W` of eq. (38)-(39) for [`TVsc`](crate::TVsc), over
//!   parameters and boxes of `x2`, `x2'`, `x2''`, optionally with a bound
//!   `|F_eq,i| ≤ f_i` on the unmodelled dynamics of eq. (48) (Corollary 3). It reports
//!   two `W`s, see [below](#which-w).
//! - [`nonsingular_bounds`] and [`nonsingular_bounds_on_manifold`]: `|ΔM_ij|`,
//!   `|Ṁ_ij|` and `|ΔH_i|` of eq. (21) for [`NsVsc`](crate::NsVsc), over parameters
//!   and a box of joint states `(q, q')`, or of free coordinates `(x2, x2')` mapped onto
//!   the constraint manifold.
//! - [`manifold_point`]: the point `q` on the constraint manifold with given `x2`, the
//!   Newton solve the other two use.
//!
//! # What the result guarantees, and what not
//!
//! Every reported value is the quantity's magnitude *evaluated at the returned point*,
//! and that point lies in the box: it is a **lower bound on the supremum over the box,
//! attained at the returned point**. It is **not a certified upper bound**: between the
//! samples, and away from where the local ascent went, the quantity can be larger
//! (a narrow peak, or a maximum in the interior of a high-dimensional box that no
//! ascent path reaches). Dense sampling of a smooth quantity on a small box usually
//! leaves a small gap, and quantities whose maximum is at a corner of the box (those
//! affine in each coordinate separately, such as the paper's `W` in `α`, `β`, `γ` and
//! `x2''`) are found exactly, because every corner is sampled; but nothing here proves
//! either. The worst case over the unmodelled force `F_eq` is exact (`W` is affine in
//! it, so the maximum over its box has a closed form; no sampling is involved).
//!
//! So before using a value as a switching gain, multiply it by a `margin > 1`
//! ([`TransformedBounds::w_hat`], [`NonsingularBounds::m_hat`], …): the conditions are
//! strict (`|W_i| < Ŵ_i`, `|ΔM_ij| < M̂_ij`), and the margin also covers what the
//! search may have missed. How much margin is enough depends on the plant; comparing
//! runs with more [`Sampling::points`] shows how much the estimate still moves.
//!
//! # Which W
//!
//! Eq. (38) asks for `W` with `ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq = (M̄⁰ E2ᵀ) W`, and eq. (39)
//! takes the least-squares solution
//!
//! ```text
//! W_ls = [(M̄⁰E2ᵀ)ᵀ(M̄⁰E2ᵀ)]⁻¹ (M̄⁰E2ᵀ)ᵀ [ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq].
//! ```
//!
//! But the left side has `n` rows and `W` only `n − m` entries: when `m ≥ 1` eq. (38)
//! has in general no solution, and `W_ls` does not satisfy it. The sliding dynamics do
//! not see `W_ls`. Eq. (37)/(51) is exact:
//! `E2 M̄⁰ E2ᵀ (x2'' − u_N) + E2 [ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq] = 0`, so
//!
//! ```text
//! x2'' − u_N + W_eff = 0,   W_eff = (E2 M̄⁰ E2ᵀ)⁻¹ E2 [ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq],
//! ```
//!
//! which is eq. (42) with the `W` that actually enters `S·S' = [−W_i − Ŵ_i sgn(s_i)] s_i`
//! of eq. (46). **`Ŵ` must dominate `|W_eff,i|`** for the sliding condition; the two
//! coincide only when the residual `r = ΔM̄E2ᵀx2'' + ΔF̄ − F̄_eq` lies in the range of
//! `M̄⁰E2ᵀ`. (The rest of `r`, `E1 r − E1 M̄⁰E2ᵀ W_eff`, goes into the force equation
//! (40): it is `(I + G_f)(λ − λ_d)`, the force error.) Both are reported:
//! [`TransformedBounds::least_squares`] (the paper's eq. 39) and
//! [`TransformedBounds::effective`]; [`TransformedBounds::w_hat`] uses the effective
//! one. For the paper's Example, with `|x2|, |x2'|, |x2''| ≤ 1` and
//! `0.1 ≤ α, β, γ ≤ 2`, `max |W_ls| = 15.62` (the paper's `Ŵ = 16` is of that size)
//! while `max |W_eff| = 17.8`, both at `x2 = −1`, `x2' = 1`, `x2'' = −1`,
//! `α = β = γ = 2`; with `x2'' = 0` (the paper bounds only `q2` and `q2'`) they are
//! 14.62 and 16.8. The example `switching_bounds` of the `vsc` crate prints them.
//!
//! The derivation of eq. (36)-(37) assumes that the transformation is known exactly,
//! that is, that no uncertain parameter enters `φ` or `X2`. The functions still accept
//! such parameters and then evaluate as described under [How states are
//! sampled](#how-states-are-sampled), but the resulting `W` is no longer the whole
//! story.
//!
//! # How states are sampled
//!
//! The search space is the product of the parameter box and the state boxes (an
//! interval with `lo = hi` fixes that coordinate and adds no dimension). For each
//! point, the true plant is `Pl::with_parameters(θ)`, and the nominal plant is the one
//! given:
//!
//! - [`transformed_bounds`] and [`nonsingular_bounds_on_manifold`] find `q` on the
//!   **true** plant's manifold, `φ(q) = 0`, `X2(q) = x2` (where the real system is), by
//!   Newton's method with continuation from the previous sample's `q`, else from the
//!   seed, else a homotopy from the seed ([`manifold_point`]); they accept only points on
//!   the seed's branch, where `det T` has the sign it has for the nominal plant at the
//!   seed (elbow up stays elbow up). Then `q' = T [0; x2']` with the true `T`. The true
//!   and the nominal model are both evaluated at this `(q, q')`, as the controller
//!   evaluates its model at the measured state.
//! - [`nonsingular_bounds`] takes `q` and `q'` from their boxes as they are, on the
//!   manifold or not (`H` is defined off it too). For a constrained plant most of such a
//!   box is states the plant never reaches, so the bounds are conservative; use
//!   [`nonsingular_bounds_on_manifold`] when the plant has free coordinates.
//!
//! `Ṁ = dM(q(t))/dt = Σ_k ∂M/∂q_k q'_k` is the directional derivative along `q'`, by
//! central differences of [`Plant::inertia`]:
//! `Ṁ ≈ [M(q + h q') − M(q − h q')] / 2h` with `h = DERIVATIVE_STEP · max(1, ‖q‖∞) /
//! ‖q'‖∞`, so that the largest joint moves by [`DERIVATIVE_STEP`]` · max(1, ‖q‖∞)`
//! (`Ṁ = 0` when `q' = 0`). The relative error is about
//! `10⁻¹¹ · ‖∂³M‖ / ‖∂M‖` from truncation plus `10⁻¹¹ · ‖M‖ / ‖Ṁ‖` from rounding.
//!
//! # The search
//!
//! First the `2^d` corners of the box (`d` its non-degenerate dimensions, at most
//! [`MAX_CORNER_DIMENSIONS`]), its centre, and [`Sampling::points`] terms of a Halton
//! sequence (deterministic: the same call gives the same result). Then, for each output
//! (each `W_i`, each `ΔM_ij`, …) separately, compass search from its
//! [`Sampling::refine_from`] best samples: try a step of `s` times the box's width
//! up and down each axis in turn (clamped to the box), move to the first point that
//! increases the output, halve `s` after a sweep without a move, from
//! [`Sampling::initial_step`] down to [`Sampling::final_step`], at most
//! [`Sampling::refine_evaluations`] evaluations per start. Every evaluation counts
//! towards every output's maximum. The number of plant evaluations is
//! `2^d + 1 + points` plus at most `outputs · refine_from · refine_evaluations`.
//!
//! # Example
//!
//! From a parameter box to a controller whose `Ŵ` holds everywhere in it, for the
//! paper's Example (the plant `PaperPlant` of eq. 52-54, declared with `vsc::plant!`;
//! the `vsc` crate's example `switching_bounds` prints more):
//!
//! ```
//! # extern crate vsc_runtime as vsc;
//! # vsc_derive::plant! {
//! #     /// The second order system of the paper's Example, eq. (52)-(54).
//! #     pub struct PaperPlant {
//! #         coordinates: [q1, q2],
//! #         velocities: [dq1, dq2],
//! #         parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
//! #         inertia: [[alpha, 0.0], [0.0, beta]],
//! #         bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
//! #         constraint: [q1 - q2.powi(2)],
//! #         tangent: [q2],
//! #     }
//! # }
//! use vsc::bounds::{certify_sliding, Certification, Interval, SlidingBox};
//! use vsc::nalgebra::Vector2;
//! use vsc::setup::ParameterBox;
//! use vsc::{Surface, TVscController, TVscGains};
//!
//! let nominal = PaperPlant::default(); // α = β = γ = 1
//! // The true α, β and γ anywhere in [0.1, 2].
//! let mut parameters = ParameterBox::nominal(&nominal);
//! for name in ["alpha", "beta", "gamma"] {
//!     parameters = parameters.with(name, Interval::new(0.1, 2.0))?;
//! }
//! // The paper's reference (x2d in [−1, 1], x2d' = 0.5, x2d'' = 0), errors |e| ≤ 0.2 and
//! // |e'| ≤ 1, and the sliding surface of eq. (64) with C = 5.
//! let motion = SlidingBox {
//!     reference: [Interval::symmetric(1.0)],
//!     reference_velocity: [Interval::point(0.5)],
//!     reference_acceleration: [Interval::point(0.0)],
//!     error: [Interval::symmetric(0.2)],
//!     velocity_error: [Interval::symmetric(1.0)],
//!     c: [5.0],
//!     surface: Surface::Proportional,
//!     seed: Vector2::zeros(),
//!     unmodelled: None,
//! };
//! let certified = certify_sliding(&nominal, &parameters.intervals(), &motion, &Certification::default())?;
//! let w = certified.effective[0];
//! assert!(w.lower <= w.upper && w.gap() <= 0.01);
//! // Ŵ = 1.1 · upper: the sliding condition of eq. (46) holds everywhere in the box.
//! let gains = TVscGains::paper_example().with_certified(&certified, 1.1)?;
//! assert!(gains.w_hat[0] > w.upper);
//! let controller = TVscController::new(nominal, gains, 1e-3)?;
//! # let _ = controller;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod branch_bound;
mod certified;
mod certified_nonsingular;
mod dual;
mod enclosure;
mod interval;
mod manifold;
mod search;
#[cfg(all(test, feature = "reference"))]
mod tests;

use core::fmt;
use std::vec::Vec;

use nalgebra::{SMatrix, SVector};

use crate::dense::solve;
use crate::{NsVscGains, Parameters, Plant, Real, TransformedPlant};
pub use certified::{
    Certification, Certified, CertifiedTransformed, SlidingBox, TrajectoryTube, certify_sliding,
    certify_transformed, certify_tube,
};
pub use certified_nonsingular::{CertifiedNonsingular, certify_nonsingular_on_manifold};
pub use dual::Dual;
pub use interval::{Interval, LIBM_ULPS};
pub use manifold::manifold_point;

/// The most non-degenerate dimensions a search box may have: all `2^d` corners are
/// evaluated, and `2^20` is about a million.
pub const MAX_CORNER_DIMENSIONS: usize = 20;

/// The relative step of the central differences for `Ṁ`, about `ε^(1/3)`: the largest
/// joint moves by `DERIVATIVE_STEP · max(1, ‖q‖∞)` either way.
pub const DERIVATIVE_STEP: f64 = 6e-6;

/// The settings of the search (see the [module documentation](self#the-search)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// The number of Halton points, on top of the `2^d` corners and the centre.
    pub points: usize,
    /// From how many of its best samples each output's compass search starts.
    pub refine_from: usize,
    /// The most evaluations of one compass search.
    pub refine_evaluations: usize,
    /// The first step of the compass search, as a fraction of each dimension's width,
    /// in `(0, 1]`.
    pub initial_step: f64,
    /// The compass search stops once its step, as a fraction of the widths, is below
    /// this, in `(0, initial_step]`.
    pub final_step: f64,
}

impl Default for Sampling {
    /// 4096 Halton points; compass search from the 4 best samples of each output, at
    /// most 2000 evaluations each, steps from 1/4 to 10⁻⁹ of the widths.
    fn default() -> Self {
        Self {
            points: 4096,
            refine_from: 4,
            refine_evaluations: 2000,
            initial_step: 0.25,
            final_step: 1e-9,
        }
    }
}

impl Sampling {
    fn check(&self) -> Result<(), BoundsError> {
        if !(self.initial_step > 0.0 && self.initial_step <= 1.0) {
            return Err(BoundsError::Sampling("initial_step must be in (0, 1]"));
        }
        if !(self.final_step > 0.0 && self.final_step <= self.initial_step) {
            return Err(BoundsError::Sampling(
                "final_step must be in (0, initial_step]",
            ));
        }
        Ok(())
    }
}

/// Why a bound could not be computed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum BoundsError {
    /// An interval is not finite or has `lo > hi`.
    Interval {
        /// Which box (`"parameters"`, `"x2"`, `"q"`, …).
        what: &'static str,
        /// Its index in that box.
        index: usize,
        /// The interval.
        interval: Interval,
    },
    /// A nominal parameter value is outside its interval.
    NominalOutside {
        /// The parameter's name.
        parameter: &'static str,
        /// The nominal value.
        nominal: f64,
        /// The interval.
        interval: Interval,
    },
    /// A bound `f_i` on the unmodelled dynamics is negative or not finite.
    Unmodelled {
        /// The joint.
        index: usize,
        /// The bound.
        bound: f64,
    },
    /// The seed is not finite, or `T` is singular or not finite there.
    Seed,
    /// The sampling settings are invalid.
    Sampling(&'static str),
    /// The certification settings are invalid.
    Certification(&'static str),
    /// A margin on a certified bound is below 1 or not finite.
    Margin(f64),
    /// A certified bound to be used as a gain is not finite: part of the box could
    /// not be bounded ([`CertifiedTransformed::unbounded`]).
    Unbounded {
        /// The output (free coordinate) whose bound is not finite.
        index: usize,
    },
    /// A value found at a point of the box exceeds the certified upper bound of the
    /// same output: the interval evaluation is not sound for this plant or trajectory,
    /// and no bound of the result may be trusted. The likely cause is code that branches
    /// on a value (a comparison such as `if t < 1.0`, or `to_f64`): over an interval
    /// that holds both sides, it takes one branch for the whole interval.
    Unsound {
        /// The output (in the order of the result's fields).
        index: usize,
        /// The value found.
        found: f64,
        /// The certified upper bound it exceeds.
        upper: f64,
    },
    /// The box has more than [`MAX_CORNER_DIMENSIONS`] non-degenerate dimensions.
    TooManyDimensions {
        /// Its number of non-degenerate dimensions.
        dimensions: usize,
    },
    /// No point with these free coordinates was found on the plant's constraint
    /// manifold, on the seed's branch.
    NotOnManifold {
        /// The true plant's parameters.
        parameters: Vec<f64>,
        /// The free coordinates.
        x2: Vec<f64>,
    },
    /// A matrix that must be inverted is numerically singular, or a quantity of the
    /// plant is not finite, at a sample.
    Degenerate {
        /// The matrix or quantity.
        what: &'static str,
        /// The true plant's parameters.
        parameters: Vec<f64>,
        /// The joint position.
        q: Vec<f64>,
        /// The joint velocity.
        q_dot: Vec<f64>,
    },
}

impl fmt::Display for BoundsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Interval {
                what,
                index,
                interval,
            } => write!(
                f,
                "interval {index} of `{what}`, [{}, {}], is not a finite interval with lo <= hi",
                interval.lo, interval.hi
            ),
            Self::NominalOutside {
                parameter,
                nominal,
                interval,
            } => write!(
                f,
                "nominal `{parameter}` = {nominal} is outside its interval [{}, {}]",
                interval.lo, interval.hi
            ),
            Self::Unmodelled { index, bound } => write!(
                f,
                "bound {index} on the unmodelled dynamics, {bound}, is not a finite non-negative number"
            ),
            Self::Seed => write!(f, "the seed is not finite, or T is singular there"),
            Self::Sampling(why) => write!(f, "invalid sampling: {why}"),
            Self::Certification(why) => write!(f, "invalid certification settings: {why}"),
            Self::Margin(margin) => write!(
                f,
                "the margin on a certified bound must be a finite number >= 1, not {margin}"
            ),
            Self::Unbounded { index } => write!(
                f,
                "the certified bound {index} is not finite: part of the box could not be \
                 bounded (see `unbounded`); shrink the box or keep it off singular states"
            ),
            Self::Unsound {
                index,
                found,
                upper,
            } => write!(
                f,
                "output {index} is {found} at a point of the box, above its certified upper \
                 bound {upper}: the plant or the trajectory is not evaluated soundly over \
                 intervals; write it without comparisons or `to_f64` on values that vary \
                 over the box (`min`, `max`, `abs` and `sign` are sound)"
            ),
            Self::TooManyDimensions { dimensions } => write!(
                f,
                "the box has {dimensions} non-degenerate dimensions, more than {MAX_CORNER_DIMENSIONS}"
            ),
            Self::NotOnManifold { parameters, x2 } => write!(
                f,
                "no point with x2 = {x2:?} on the manifold of the plant with parameters \
                 {parameters:?}, on the seed's branch"
            ),
            Self::Degenerate {
                what,
                parameters,
                q,
                q_dot,
            } => write!(
                f,
                "{what} is singular or not finite at q = {q:?}, q' = {q_dot:?} for \
                 parameters {parameters:?}"
            ),
        }
    }
}

impl std::error::Error for BoundsError {}

/// An output's largest magnitude found and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak<S> {
    /// The magnitude, evaluated at `at`.
    pub value: f64,
    /// The point (parameters and state) where it was found.
    pub at: S,
}

/// The box of motions for [`transformed_bounds`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransformedBox<const N: usize, const P: usize> {
    /// Free coordinates `x2`.
    pub x2: [Interval; P],
    /// Their rates `x2'`.
    pub x2_dot: [Interval; P],
    /// Their accelerations `x2''`.
    pub x2_ddot: [Interval; P],
    /// A joint position near the branch of the manifold meant (it need not be on it),
    /// where Newton's method starts.
    pub seed: SVector<f64, N>,
    /// Corollary 3: bounds `f_i ≥ 0` with `|F_eq,i| ≤ f_i` on the unmodelled joint
    /// forces of eq. (48), or `None` for none. The worst case is taken exactly.
    pub unmodelled: Option<[f64; N]>,
}

/// A point of [`transformed_bounds`]' search and what it gives there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransformedSample<const N: usize, const P: usize, const K: usize> {
    /// The true plant's parameters, in [`Parameters::NAMES`] order.
    pub parameters: [f64; K],
    /// Free coordinates.
    pub x2: SVector<f64, P>,
    /// Their rates.
    pub x2_dot: SVector<f64, P>,
    /// Their accelerations.
    pub x2_ddot: SVector<f64, P>,
    /// The joint position on the true plant's manifold.
    pub q: SVector<f64, N>,
    /// The joint velocity `T [0; x2']`.
    pub q_dot: SVector<f64, N>,
    /// The unmodelled joint force: the worst case for the coordinate this sample
    /// bounds (zero without [`TransformedBox::unmodelled`]).
    pub f_eq: SVector<f64, N>,
    /// `W` of eq. (39) here.
    pub w_least_squares: SVector<f64, P>,
    /// `W` of eq. (41)-(42) here.
    pub w_effective: SVector<f64, P>,
}

/// The result of [`transformed_bounds`]: per free coordinate, the largest `|W_i|`
/// found and where.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformedBounds<const N: usize, const P: usize, const K: usize> {
    /// `|W_i|` of the paper's eq. (39), the least-squares solution of eq. (38).
    pub least_squares: [Peak<TransformedSample<N, P, K>>; P],
    /// `|W_i|` with `W = (E2 M̄⁰ E2ᵀ)⁻¹ E2 [ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq]`, what the
    /// sliding dynamics of eq. (42) and (46) see: the one `Ŵ` must dominate.
    pub effective: [Peak<TransformedSample<N, P, K>>; P],
    /// The number of points evaluated.
    pub evaluations: usize,
}

impl<const N: usize, const P: usize, const K: usize> TransformedBounds<N, P, K> {
    /// `Ŵ = margin · max |W_eff|`, for [`TVscGains::w_hat`](crate::TVscGains::w_hat).
    pub fn w_hat(&self, margin: f64) -> SVector<f64, P> {
        SVector::from_fn(|i, _| margin * self.effective[i].value)
    }

    /// `margin · max |W_ls|`, the paper's eq. (39) (not enough for eq. 46 in general,
    /// see the [module documentation](self#which-w)).
    pub fn w_hat_least_squares(&self, margin: f64) -> SVector<f64, P> {
        SVector::from_fn(|i, _| margin * self.least_squares[i].value)
    }
}

/// A box of joint states for [`nonsingular_bounds`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBox<const N: usize> {
    /// Joint positions.
    pub q: [Interval; N],
    /// Joint velocities.
    pub q_dot: [Interval; N],
}

/// A box of states on the constraint manifold for [`nonsingular_bounds_on_manifold`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManifoldBox<const N: usize, const P: usize> {
    /// Free coordinates `x2`.
    pub x2: [Interval; P],
    /// Their rates `x2'`.
    pub x2_dot: [Interval; P],
    /// A joint position near the branch of the manifold meant, where Newton's method
    /// starts.
    pub seed: SVector<f64, N>,
}

/// A point of the nonsingular bounds' search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample<const N: usize, const K: usize> {
    /// The true plant's parameters, in [`Parameters::NAMES`] order.
    pub parameters: [f64; K],
    /// The joint position.
    pub q: SVector<f64, N>,
    /// The joint velocity.
    pub q_dot: SVector<f64, N>,
}

/// The result of [`nonsingular_bounds`] and [`nonsingular_bounds_on_manifold`]: the
/// largest magnitudes of eq. (21) found and where.
#[derive(Clone, Debug, PartialEq)]
pub struct NonsingularBounds<const N: usize, const K: usize> {
    /// `|ΔM_ij| = |M_ij − M⁰_ij|`, row `i`, column `j`.
    pub inertia: [[Peak<JointSample<N, K>>; N]; N],
    /// `|Ṁ_ij|` of the true plant.
    pub inertia_rate: [[Peak<JointSample<N, K>>; N]; N],
    /// `|ΔH_i| = |H_i − H⁰_i|`, `H` the reduced bias of eq. (6).
    pub reduced_bias: [Peak<JointSample<N, K>>; N],
    /// The number of points evaluated.
    pub evaluations: usize,
}

impl<const N: usize, const K: usize> NonsingularBounds<N, K> {
    /// `M̂ = margin · max |ΔM|`, entry by entry.
    pub fn m_hat(&self, margin: f64) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| margin * self.inertia[i][j].value)
    }

    /// `N̂ = margin · max |Ṁ|`, entry by entry.
    pub fn n_hat(&self, margin: f64) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| margin * self.inertia_rate[i][j].value)
    }

    /// `Ĥ = margin · max |ΔH|`.
    pub fn h_hat(&self, margin: f64) -> SVector<f64, N> {
        SVector::from_fn(|i, _| margin * self.reduced_bias[i].value)
    }

    /// `gains` with `m_hat`, `n_hat` and `h_hat` replaced by these bounds times
    /// `margin`.
    pub fn apply(&self, gains: NsVscGains<f64, N>, margin: f64) -> NsVscGains<f64, N> {
        NsVscGains {
            m_hat: self.m_hat(margin),
            n_hat: self.n_hat(margin),
            h_hat: self.h_hat(margin),
            ..gains
        }
    }
}

/// Checks every interval of a box.
fn check_box(what: &'static str, intervals: &[Interval]) -> Result<(), BoundsError> {
    match intervals.iter().position(|i| !i.is_valid()) {
        Some(index) => Err(BoundsError::Interval {
            what,
            index,
            interval: intervals[index],
        }),
        None => Ok(()),
    }
}

/// Checks the bounds `f_i` on the unmodelled forces.
fn check_unmodelled<const N: usize>(unmodelled: Option<[f64; N]>) -> Result<(), BoundsError> {
    match unmodelled.and_then(|f| {
        f.iter()
            .position(|b| !(b.is_finite() && *b >= 0.0))
            .map(|i| (i, f[i]))
    }) {
        Some((index, bound)) => Err(BoundsError::Unmodelled { index, bound }),
        None => Ok(()),
    }
}

/// Checks the parameter box and that the nominal parameters lie in it.
fn check_parameters<Pl: Parameters<f64, K>, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
) -> Result<(), BoundsError> {
    check_box("parameters", parameters)?;
    let values = nominal.parameters();
    match (0..K).find(|&k| !parameters[k].contains(values[k])) {
        Some(k) => Err(BoundsError::NominalOutside {
            parameter: Pl::NAMES[k],
            nominal: values[k],
            interval: parameters[k],
        }),
        None => Ok(()),
    }
}

/// The search box: the boxes side by side, as lower and upper ends; checks its
/// number of dimensions.
fn stack(boxes: &[&[Interval]]) -> Result<(Vec<f64>, Vec<f64>), BoundsError> {
    let all: Vec<Interval> = boxes.iter().flat_map(|b| b.iter().copied()).collect();
    let dimensions = all.iter().filter(|i| i.hi > i.lo).count();
    if dimensions > MAX_CORNER_DIMENSIONS {
        return Err(BoundsError::TooManyDimensions { dimensions });
    }
    Ok((
        all.iter().map(|i| i.lo).collect(),
        all.iter().map(|i| i.hi).collect(),
    ))
}

/// `point[offset..offset + L]` as a vector.
fn slice<const L: usize>(point: &[f64], offset: usize) -> SVector<f64, L> {
    SVector::from_fn(|i, _| point[offset + i])
}

/// `E2ᵀ v = [0; v]`, over any scalar.
fn lift<R: Real, const N: usize, const M: usize, const P: usize>(
    v: &SVector<R, P>,
) -> SVector<R, N> {
    SVector::from_fn(|i, _| if i < M { R::from_f64(0.0) } else { v[i - M] })
}

fn finite<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// The error for a singular or non-finite `what` at a sample.
fn degenerate<const N: usize, const K: usize>(
    what: &'static str,
    parameters: &[f64; K],
    q: &SVector<f64, N>,
    q_dot: &SVector<f64, N>,
) -> BoundsError {
    BoundsError::Degenerate {
        what,
        parameters: parameters.to_vec(),
        q: q.iter().copied().collect(),
        q_dot: q_dot.iter().copied().collect(),
    }
}

/// The manifold tracker from `seed`, on the branch of `nominal` there.
fn tracker<Pl, const N: usize, const M: usize, const P: usize>(
    nominal: &Pl,
    seed: &SVector<f64, N>,
) -> Result<manifold::Tracker<N>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P>,
{
    if !finite(seed) {
        return Err(BoundsError::Seed);
    }
    manifold::Tracker::new(nominal, seed).ok_or(BoundsError::Seed)
}

/// The point on `plant`'s manifold with free coordinates `x2`, or the error naming it.
fn on_manifold<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    tracker: &mut manifold::Tracker<N>,
    plant: &Pl,
    parameters: &[f64; K],
    x2: &SVector<f64, P>,
) -> Result<SVector<f64, N>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P>,
{
    tracker
        .solve(plant, x2)
        .ok_or_else(|| BoundsError::NotOnManifold {
            parameters: parameters.to_vec(),
            x2: x2.iter().copied().collect(),
        })
}

/// `|W_ls,i|` and then `|W_eff,i|` of eq. (39) and (41)-(42) at one point `(θ, x2,
/// x2', x2'')`, each at its worst unmodelled force, with the point (see
/// [`transformed_bounds`]).
fn transformed_values<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    tracker: &mut manifold::Tracker<N>,
    unmodelled: &SVector<f64, N>,
    theta: [f64; K],
    (x2, x2_dot, x2_ddot): (SVector<f64, P>, SVector<f64, P>, SVector<f64, P>),
) -> Result<Vec<(f64, TransformedSample<N, P, K>)>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K>,
{
    let plant = Pl::with_parameters(theta);
    let q = on_manifold(tracker, &plant, &theta, &x2)?;
    let t = plant.transform(&q);
    let q_dot = t * lift::<f64, N, M, P>(&x2_dot);
    let fail = |what| degenerate(what, &theta, &q, &q_dot);
    let (inertia, bias) = (
        plant.transformed_inertia(&q),
        plant.transformed_bias(&q, &q_dot),
    );
    let (inertia0, bias0) = (
        nominal.transformed_inertia(&q),
        nominal.transformed_bias(&q, &q_dot),
    );
    if !(finite(&t) && finite(&inertia) && finite(&bias) && finite(&inertia0) && finite(&bias0)) {
        return Err(fail("the transformed model (T, M̄, F̄)"));
    }
    let r0 = (inertia - inertia0) * lift::<f64, N, M, P>(&x2_ddot) + (bias - bias0);
    // A = M̄⁰ E2ᵀ: the last n − m columns of M̄⁰.
    let a = SMatrix::<f64, N, P>::from_fn(|i, j| inertia0[(i, M + j)]);
    let least_squares =
        solve(&(a.transpose() * a), &a.transpose()).ok_or_else(|| fail("(M̄⁰E2ᵀ)ᵀ(M̄⁰E2ᵀ)"))?;
    let e2a = SMatrix::<f64, P, P>::from_fn(|i, j| a[(M + i, j)]);
    let e2 = SMatrix::<f64, P, N>::from_fn(|i, j| if j == M + i { 1.0 } else { 0.0 });
    let effective = solve(&e2a, &e2).ok_or_else(|| fail("E2 M̄⁰ E2ᵀ"))?;
    let sample = |f_eq: SVector<f64, N>| {
        let r = r0 - t.transpose() * f_eq;
        TransformedSample {
            parameters: theta,
            x2,
            x2_dot,
            x2_ddot,
            q,
            q_dot,
            f_eq,
            w_least_squares: least_squares * r,
            w_effective: effective * r,
        }
    };
    let mut values = Vec::with_capacity(2 * P);
    for (kind, l) in [least_squares, effective].into_iter().enumerate() {
        let w0 = l * r0;
        let g = l * t.transpose();
        for i in 0..P {
            let s = if w0[i] >= 0.0 { 1.0 } else { -1.0 };
            let f_eq = SVector::from_fn(|j, _| {
                if g[(i, j)] == 0.0 {
                    0.0
                } else {
                    -s * g[(i, j)].signum() * unmodelled[j]
                }
            });
            let at = sample(f_eq);
            let w = if kind == 0 {
                at.w_least_squares
            } else {
                at.w_effective
            };
            values.push((w[i].abs(), at));
        }
    }
    Ok(values)
}

/// The largest `|W_i|` of eq. (38)-(39) and of eq. (41)-(42) over a box of parameters
/// and motions, for the switching bounds `Ŵ` of [`TVsc`](crate::TVsc) (Theorem 2,
/// Corollary 3), by dense sampling plus local refinement.
///
/// At each point `(θ, x2, x2', x2'')` of the box `parameters × motion`: the true plant
/// `Pl::with_parameters(θ)`; `q` on its manifold with `X2(q) = x2` and
/// `q' = T [0; x2']` (see [How states are sampled](self#how-states-are-sampled));
/// `ΔM̄ = M̄ − M̄⁰` and `ΔF̄ = F̄ − F̄⁰` at `(q, q')`, `M̄⁰`, `F̄⁰` those of `nominal`;
/// `r = ΔM̄ E2ᵀ x2'' + ΔF̄ − Tᵀ F_eq`; and
///
/// ```text
/// W_ls  = [(M̄⁰E2ᵀ)ᵀ(M̄⁰E2ᵀ)]⁻¹ (M̄⁰E2ᵀ)ᵀ r     (eq. 39)
/// W_eff = (E2 M̄⁰ E2ᵀ)⁻¹ E2 r                    (eq. 41-42)
/// ```
///
/// With [`TransformedBox::unmodelled`] `= Some(f)`, `F_eq` is the worst case in
/// `|F_eq,j| ≤ f_j` for each `W_i` separately: `W = W₀ − G F_eq` is affine in it, so
/// `max |W_i| = |W₀,i| + Σ_j |G_ij| f_j`, exactly, at `F_eq,j = −sgn(W₀,i) sgn(G_ij) f_j`.
///
/// `Ŵ` must dominate the effective `W` ([`TransformedBounds::w_hat`]); see [Which
/// W](self#which-w) for why the two differ, and [What the result
/// guarantees](self#what-the-result-guarantees-and-what-not): each value is attained
/// at its returned point, a lower bound on the supremum over the box, not a certified
/// upper bound; apply a margin.
///
/// # Errors
///
/// If an interval is empty or not finite, a nominal parameter is outside its interval,
/// a bound `f_i` is negative, the sampling settings are invalid, the box has more than
/// [`MAX_CORNER_DIMENSIONS`] non-degenerate dimensions, `T` is singular at the seed, no
/// manifold point on the seed's branch is found for some `x2` of the box, or
/// `(M̄⁰E2ᵀ)ᵀ(M̄⁰E2ᵀ)`, `E2 M̄⁰ E2ᵀ` or a plant quantity is singular or not finite at
/// a sample.
///
/// # Panics
///
/// Whatever the plant panics on (the numeric reference panics where `M` or `∂X/∂q` is
/// singular).
///
/// # Example
///
/// The paper's box, `0.1 ≤ α, β, γ ≤ 2` and `|x2|, |x2'|, |x2''| ≤ 1`:
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # vsc_derive::plant! {
/// #     /// The second order system of the paper's Example, eq. (52)-(54).
/// #     pub struct PaperPlant {
/// #         coordinates: [q1, q2],
/// #         velocities: [dq1, dq2],
/// #         parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
/// #         inertia: [[alpha, 0.0], [0.0, beta]],
/// #         bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
/// #         constraint: [q1 - q2.powi(2)],
/// #         tangent: [q2],
/// #     }
/// # }
/// use vsc::bounds::{transformed_bounds, Interval, Sampling, TransformedBox};
/// use vsc::nalgebra::Vector2;
///
/// let unit = Interval::symmetric(1.0);
/// let motion = TransformedBox {
///     x2: [unit],
///     x2_dot: [unit],
///     x2_ddot: [unit],
///     seed: Vector2::zeros(),
///     unmodelled: None,
/// };
/// let sampling = Sampling { points: 256, ..Sampling::default() };
/// let bounds = transformed_bounds(&PaperPlant::default(), &[Interval::new(0.1, 2.0); 3], &motion, &sampling)?;
/// // W_eff is affine in each coordinate, so its maximum is at a corner, which is sampled:
/// // 89/5 at α = β = γ = 2, x2 = −1, x2' = 1, x2'' = −1.
/// let peak = bounds.effective[0];
/// assert!((peak.value - 89.0 / 5.0).abs() < 1e-9);
/// assert_eq!(peak.at.parameters, [2.0; 3]);
/// // The paper's eq. (39) is smaller (at most 453/29 = 15.62), and not enough for eq. (46).
/// assert!(bounds.least_squares[0].value <= 453.0 / 29.0 + 1e-9);
/// assert_eq!(bounds.w_hat(1.2)[0], 1.2 * peak.value);
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn transformed_bounds<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    motion: &TransformedBox<N, P>,
    sampling: &Sampling,
) -> Result<TransformedBounds<N, P, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K>,
{
    let () = <Pl as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
    check_parameters(nominal, parameters)?;
    check_box("x2", &motion.x2)?;
    check_box("x2_dot", &motion.x2_dot)?;
    check_box("x2_ddot", &motion.x2_ddot)?;
    check_unmodelled(motion.unmodelled)?;
    sampling.check()?;
    let (lower, upper) = stack(&[parameters, &motion.x2, &motion.x2_dot, &motion.x2_ddot])?;
    let unmodelled = SVector::from(motion.unmodelled.unwrap_or([0.0; N]));
    let mut tracker = tracker(nominal, &motion.seed)?;
    let outcome = search::maximize(&lower, &upper, 2 * P, sampling, |point| {
        let theta: [f64; K] = core::array::from_fn(|k| point[k]);
        let motion = (
            slice::<P>(point, K),
            slice::<P>(point, K + P),
            slice::<P>(point, K + 2 * P),
        );
        transformed_values(nominal, &mut tracker, &unmodelled, theta, motion)
    })?;
    let peak = |c: usize| Peak {
        value: outcome.best[c].value,
        at: outcome.best[c].detail,
    };
    Ok(TransformedBounds {
        least_squares: core::array::from_fn(peak),
        effective: core::array::from_fn(|i| peak(P + i)),
        evaluations: outcome.evaluations,
    })
}

/// `|ΔM_ij|`, `|Ṁ_ij|`, `|ΔH_i|` at one state, flattened: `ΔM` row by row, then `Ṁ`,
/// then `ΔH`.
fn nonsingular_values<Pl, const N: usize, const M: usize, const K: usize>(
    nominal: &Pl,
    plant: &Pl,
    at: JointSample<N, K>,
) -> Result<Vec<(f64, JointSample<N, K>)>, BoundsError>
where
    Pl: Plant<f64, N, M>,
{
    let JointSample {
        parameters,
        q,
        q_dot,
    } = at;
    let fail = |what| degenerate(what, &parameters, &q, &q_dot);
    let delta_m = plant.inertia(&q) - nominal.inertia(&q);
    let speed = q_dot.amax();
    let m_dot = if speed > 0.0 {
        let h = DERIVATIVE_STEP * q.amax().max(1.0) / speed;
        (plant.inertia(&(q + q_dot * h)) - plant.inertia(&(q - q_dot * h))) / (2.0 * h)
    } else {
        SMatrix::zeros()
    };
    let delta_h = plant.reduced_bias(&q, &q_dot) - nominal.reduced_bias(&q, &q_dot);
    if !(finite(&delta_m) && finite(&m_dot)) {
        return Err(fail("M"));
    }
    if !finite(&delta_h) {
        return Err(fail("the reduced bias H"));
    }
    let rows = |a: SMatrix<f64, N, N>| (0..N).flat_map(move |i| (0..N).map(move |j| a[(i, j)]));
    Ok(rows(delta_m)
        .chain(rows(m_dot))
        .chain(delta_h.iter().copied())
        .map(|v| (v.abs(), at))
        .collect())
}

/// [`nonsingular_values`] at a point `(θ, x2, x2')` of a [`ManifoldBox`] search: `q` on
/// the true plant's manifold, `q' = T [0; x2']`.
fn nonsingular_point<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    tracker: &mut manifold::Tracker<N>,
    point: &[f64],
) -> Result<Vec<(f64, JointSample<N, K>)>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K>,
{
    let parameters: [f64; K] = core::array::from_fn(|k| point[k]);
    let plant = Pl::with_parameters(parameters);
    let x2 = slice::<P>(point, K);
    let q = on_manifold(tracker, &plant, &parameters, &x2)?;
    let q_dot = plant.transform(&q) * lift::<f64, N, M, P>(&slice::<P>(point, K + P));
    let at = JointSample {
        parameters,
        q,
        q_dot,
    };
    nonsingular_values::<Pl, N, M, K>(nominal, &plant, at)
}

/// The result from the search's outputs in [`nonsingular_values`]' order.
fn nonsingular_result<const N: usize, const K: usize>(
    outcome: search::Outcome<JointSample<N, K>>,
) -> NonsingularBounds<N, K> {
    let peak = |c: usize| Peak {
        value: outcome.best[c].value,
        at: outcome.best[c].detail,
    };
    NonsingularBounds {
        inertia: core::array::from_fn(|i| core::array::from_fn(|j| peak(i * N + j))),
        inertia_rate: core::array::from_fn(|i| core::array::from_fn(|j| peak(N * N + i * N + j))),
        reduced_bias: core::array::from_fn(|i| peak(2 * N * N + i)),
        evaluations: outcome.evaluations,
    }
}

/// The largest `|ΔM_ij|`, `|Ṁ_ij|` and `|ΔH_i|` of eq. (21) over a box of parameters
/// and joint states, for the switching bounds `M̂`, `N̂`, `Ĥ` of
/// [`NsVsc`](crate::NsVsc) (Theorem 1), by dense sampling plus local refinement.
///
/// At each point `(θ, q, q')` of the box `parameters × states`, with the true plant
/// `Pl::with_parameters(θ)` and `M⁰`, `H⁰` those of `nominal`: `ΔM = M(q) − M⁰(q)`,
/// `Ṁ = d/dt M(q)` along `q'` of the true plant (central differences, see [How states
/// are sampled](self#how-states-are-sampled)), `ΔH = H(q, q') − H⁰(q, q')` with `H`
/// the [`Plant::reduced_bias`] of eq. (6). `q` and `q'` are taken as they are, on the
/// constraint manifold or not; [`nonsingular_bounds_on_manifold`] samples only states
/// the plant can reach.
///
/// Each value is attained at its returned point: a lower bound on the supremum over
/// the box, not a certified upper bound; apply a margin
/// ([`NonsingularBounds::apply`], [module documentation](self#what-the-result-guarantees-and-what-not)).
///
/// # Errors
///
/// If an interval is empty or not finite, a nominal parameter is outside its interval,
/// the sampling settings are invalid, the box has more than [`MAX_CORNER_DIMENSIONS`]
/// non-degenerate dimensions, or `M` or `H` is not finite at a sample.
///
/// # Panics
///
/// Whatever the plant panics on (the numeric reference panics where `M` or
/// `J M⁻¹ Jᵀ` is singular).
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # vsc_derive::plant! {
/// #     /// The second order system of the paper's Example, eq. (52)-(54).
/// #     pub struct PaperPlant {
/// #         coordinates: [q1, q2],
/// #         velocities: [dq1, dq2],
/// #         parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
/// #         inertia: [[alpha, 0.0], [0.0, beta]],
/// #         bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
/// #         constraint: [q1 - q2.powi(2)],
/// #         tangent: [q2],
/// #     }
/// # }
/// use vsc::bounds::{nonsingular_bounds, Interval, JointBox, Sampling};
/// use vsc::nalgebra::{Matrix2, Vector2};
/// use vsc::NsVscGains;
///
/// let unit = Interval::symmetric(1.0);
/// let states = JointBox { q: [unit; 2], q_dot: [unit; 2] };
/// let sampling = Sampling { points: 256, ..Sampling::default() };
/// let bounds = nonsingular_bounds(&PaperPlant::default(), &[Interval::new(0.1, 2.0); 3], &states, &sampling)?;
/// // M = diag(α, β) with nominal 1: |ΔM_11| is largest at α = 2; M does not move, Ṁ = 0.
/// assert_eq!(bounds.inertia[0][0].value, 1.0);
/// assert_eq!(bounds.inertia[0][1].value, 0.0);
/// assert_eq!(bounds.inertia_rate[1][1].value, 0.0);
/// let gains = bounds.apply(
///     NsVscGains {
///         c: Vector2::repeat(5.0),
///         epsilon1: 0.01,
///         epsilon2: 1.0,
///         m_hat: Matrix2::zeros(),
///         n_hat: Matrix2::zeros(),
///         h_hat: Vector2::zeros(),
///     },
///     1.2,
/// );
/// assert_eq!(gains.m_hat[(0, 0)], 1.2);
/// assert!(gains.h_hat.iter().all(|&h| h > 0.0));
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn nonsingular_bounds<Pl, const N: usize, const M: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    states: &JointBox<N>,
    sampling: &Sampling,
) -> Result<NonsingularBounds<N, K>, BoundsError>
where
    Pl: Plant<f64, N, M> + Parameters<f64, K>,
{
    check_parameters(nominal, parameters)?;
    check_box("q", &states.q)?;
    check_box("q_dot", &states.q_dot)?;
    sampling.check()?;
    let (lower, upper) = stack(&[parameters, &states.q, &states.q_dot])?;
    let outcome = search::maximize(&lower, &upper, 2 * N * N + N, sampling, |point| {
        let parameters: [f64; K] = core::array::from_fn(|k| point[k]);
        let plant = Pl::with_parameters(parameters);
        let at = JointSample {
            parameters,
            q: slice::<N>(point, K),
            q_dot: slice::<N>(point, K + N),
        };
        nonsingular_values::<Pl, N, M, K>(nominal, &plant, at)
    })?;
    Ok(nonsingular_result(outcome))
}

/// [`nonsingular_bounds`] over states on the constraint manifold: a box of free
/// coordinates `x2` and rates `x2'`, mapped to `q` on the true plant's manifold
/// (`φ(q) = 0`, `X2(q) = x2`) and `q' = T [0; x2']`.
///
/// See [How states are sampled](self#how-states-are-sampled) for the Newton solve and
/// the branch it stays on.
///
/// # Errors
///
/// Those of [`nonsingular_bounds`]; and if `T` is singular at the seed, or no manifold
/// point on the seed's branch is found for some `x2` of the box.
///
/// # Panics
///
/// Whatever the plant panics on (the numeric reference panics where `M`,
/// `J M⁻¹ Jᵀ` or `∂X/∂q` is singular).
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # vsc_derive::plant! {
/// #     /// The second order system of the paper's Example, eq. (52)-(54).
/// #     pub struct PaperPlant {
/// #         coordinates: [q1, q2],
/// #         velocities: [dq1, dq2],
/// #         parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
/// #         inertia: [[alpha, 0.0], [0.0, beta]],
/// #         bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
/// #         constraint: [q1 - q2.powi(2)],
/// #         tangent: [q2],
/// #     }
/// # }
/// use vsc::bounds::{nonsingular_bounds_on_manifold, Interval, ManifoldBox, Sampling};
/// use vsc::nalgebra::Vector2;
///
/// let unit = Interval::symmetric(1.0);
/// let states = ManifoldBox { x2: [unit], x2_dot: [unit], seed: Vector2::zeros() };
/// let sampling = Sampling { points: 256, ..Sampling::default() };
/// let bounds = nonsingular_bounds_on_manifold(&PaperPlant::default(), &[Interval::new(0.1, 2.0); 3], &states, &sampling)?;
/// // Every sample is on the manifold q1 = q2² with x2 = q2 in [−1, 1].
/// let at = bounds.reduced_bias[1].at;
/// assert!((at.q[0] - at.q[1].powi(2)).abs() < 1e-12 && at.q[1].abs() <= 1.0);
/// assert_eq!(bounds.inertia[1][1].value, 1.0); // |β − 1| at β = 2
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn nonsingular_bounds_on_manifold<
    Pl,
    const N: usize,
    const M: usize,
    const P: usize,
    const K: usize,
>(
    nominal: &Pl,
    parameters: &[Interval; K],
    states: &ManifoldBox<N, P>,
    sampling: &Sampling,
) -> Result<NonsingularBounds<N, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K>,
{
    let () = <Pl as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
    check_parameters(nominal, parameters)?;
    check_box("x2", &states.x2)?;
    check_box("x2_dot", &states.x2_dot)?;
    sampling.check()?;
    let (lower, upper) = stack(&[parameters, &states.x2, &states.x2_dot])?;
    let mut tracker = tracker(nominal, &states.seed)?;
    let outcome = search::maximize(&lower, &upper, 2 * N * N + N, sampling, |point| {
        nonsingular_point::<Pl, N, M, P, K>(nominal, &mut tracker, point)
    })?;
    Ok(nonsingular_result(outcome))
}
