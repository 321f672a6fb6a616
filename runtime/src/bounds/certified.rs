//! Certified switching bounds: upper bounds on `|W_i|` of Theorem 2 / Corollary 3 that
//! hold everywhere in the box, by interval arithmetic and branch and bound
//! (`docs/MATH.md`, "Certified switching bounds").

use std::vec::Vec;

use nalgebra::{SMatrix, SVector};

use super::branch_bound::{self, Enclosure, Evaluation, Region, Stopping};
use super::dual::Dual;
use super::enclosure::{Enclosing, magnitudes, manifold_enclosure, product};
use super::interval::Interval;
use super::manifold::residual;
use super::{
    BoundsError, Sampling, TransformedBox, TransformedSample, check_box, check_parameters,
    check_unmodelled, lift, search, stack, tracker, transformed_values,
};
use crate::{OverScalar, Parameters, Real, Surface, TVscGains, Trajectory, TransformedPlant};

/// The settings of the certified bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certification {
    /// Subdivision stops once the relative gap `(upper − lower) / lower` of every output
    /// it pursues is at most this, in `(0, ∞)`: every output for
    /// [`certify_transformed`] and [`certify_nonsingular_on_manifold`](super::certify_nonsingular_on_manifold), `W_eff`'s for
    /// [`certify_sliding`] and [`certify_tube`].
    pub gap: f64,
    /// An output whose upper bound is at most this (in its own units) counts as
    /// settled, whatever its gap: a quantity that is zero on the box has no relative
    /// gap to reach. In `(0, ∞)`.
    pub absolute: f64,
    /// The most boxes whose enclosures are computed; if it runs out first, the result
    /// says so ([`CertifiedTransformed::budget_exhausted`]) and its upper bounds still
    /// hold, with a wider gap.
    pub budget: usize,
    /// A box narrower than this fraction of the whole box in every dimension is not
    /// split further, in `(0, 1)`.
    pub smallest: f64,
    /// The sampling search that finds the first lower bounds.
    pub sampling: Sampling,
}

impl Default for Certification {
    /// A gap of 1 %, an absolute floor of 10⁻⁹, at most 10⁶ boxes, no box narrower
    /// than 10⁻⁹ of the whole, and 1024 Halton points to start from.
    fn default() -> Self {
        Self {
            gap: 0.01,
            absolute: 1e-9,
            budget: 1_000_000,
            smallest: 1e-9,
            sampling: Sampling {
                points: 1024,
                ..Sampling::default()
            },
        }
    }
}

impl Certification {
    /// The settings checked, as the branch and bound takes them.
    pub(super) fn stopping(&self) -> Result<Stopping, BoundsError> {
        self.sampling.check()?;
        if !(self.gap > 0.0 && self.gap.is_finite()) {
            return Err(BoundsError::Certification(
                "gap must be positive and finite",
            ));
        }
        if !(self.absolute > 0.0 && self.absolute.is_finite()) {
            return Err(BoundsError::Certification(
                "absolute must be positive and finite",
            ));
        }
        if !(self.smallest > 0.0 && self.smallest < 1.0) {
            return Err(BoundsError::Certification("smallest must be in (0, 1)"));
        }
        if self.budget < 3 {
            return Err(BoundsError::Certification(
                "budget must be at least 3 boxes",
            ));
        }
        Ok(Stopping {
            gap: self.gap,
            absolute: self.absolute,
            budget: self.budget,
            smallest: self.smallest,
        })
    }
}

/// A certified bound on one output's magnitude over a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certified<S> {
    /// The largest magnitude found, attained at `at`: a lower bound on the supremum.
    pub lower: f64,
    /// Where `lower` is attained.
    pub at: S,
    /// The certified upper bound: the magnitude is at most this everywhere in the box
    /// (`∞` if some part of the box could not be bounded, see
    /// [`CertifiedTransformed::unbounded`]).
    pub upper: f64,
    /// Whether the requested gap was reached.
    pub settled: bool,
}

impl<S> Certified<S> {
    /// The relative gap `(upper − lower) / lower`.
    pub fn gap(&self) -> f64 {
        (self.upper - self.lower) / self.lower
    }
}

/// Certified bounds on `|W_i|` over a box: eq. (39) and the `W` of the sliding
/// condition, eq. (41)-(42).
#[derive(Clone, Debug, PartialEq)]
pub struct CertifiedTransformed<const N: usize, const P: usize, const K: usize> {
    /// `|W_i|` of the paper's eq. (39), the least-squares solution of eq. (38).
    pub least_squares: [Certified<TransformedSample<N, P, K>>; P],
    /// `|W_eff,i|`, `W_eff = (E2 M̄⁰ E2ᵀ)⁻¹ E2 [ΔM̄ E2ᵀ x2'' + ΔF̄ − F̄_eq]`: the one
    /// `Ŵ` must dominate for the sliding condition (eq. 46).
    pub effective: [Certified<TransformedSample<N, P, K>>; P],
    /// The number of boxes whose enclosures were computed, the whole box included.
    pub boxes: usize,
    /// Whether [`Certification::budget`] ran out before every gap pursued was reached
    /// (every one for [`certify_transformed`], those of `W_eff` for [`certify_sliding`]
    /// and [`certify_tube`]).
    pub budget_exhausted: bool,
    /// A smallest box on which some `W` could not be bounded (the manifold point could
    /// not be enclosed, or `T`, `M̄`, `E2 M̄⁰ E2ᵀ` is singular there), in the search's
    /// coordinates: the parameters, then the motion's boxes in their fields' order.
    pub unbounded: Option<Vec<Interval>>,
}

impl<const N: usize, const P: usize, const K: usize> CertifiedTransformed<N, P, K> {
    /// `Ŵ = margin · upper` of the effective `W`, with `margin ≥ 1`: `|W_eff,i| < Ŵ_i`
    /// everywhere in the box (strictly where `margin > 1`).
    ///
    /// # Errors
    ///
    /// If `margin` is below 1 or not finite, or an upper bound is not finite.
    pub fn w_hat(&self, margin: f64) -> Result<SVector<f64, P>, BoundsError> {
        if !(margin >= 1.0 && margin.is_finite()) {
            return Err(BoundsError::Margin(margin));
        }
        match self.effective.iter().position(|c| !c.upper.is_finite()) {
            Some(index) => Err(BoundsError::Unbounded { index }),
            None => Ok(SVector::from_fn(|i, _| margin * self.effective[i].upper)),
        }
    }
}

impl<const M: usize, const P: usize> TVscGains<f64, M, P> {
    /// These gains with the switching bound `Ŵ = margin · upper` of a certified
    /// effective `W` ([`CertifiedTransformed::w_hat`]): the sliding condition of eq. (46)
    /// then holds everywhere in the certified box.
    ///
    /// # Errors
    ///
    /// Those of [`CertifiedTransformed::w_hat`].
    pub fn with_certified<const N: usize, const K: usize>(
        self,
        bounds: &CertifiedTransformed<N, P, K>,
        margin: f64,
    ) -> Result<Self, BoundsError> {
        Ok(Self {
            w_hat: bounds.w_hat(margin)?,
            ..self
        })
    }
}

/// The box of motions for [`certify_sliding`]: the reference and the tracking errors,
/// with `x2'' = v` the equivalent control of the sliding surface.
///
/// `x2 = x2d + e`, `x2' = x2d' + e'`, and `v = x2d'' − C e'` for the proportional
/// surface of eq. (64), `v = x2d'' − 2C e' − C² e` for the integral one of eq. (43):
/// the acceleration at which `S' = 0`. For one free coordinate that is exactly what
/// the sliding condition needs: `S S' < 0` wherever `S ≠ 0` if and only if
/// `Ŵ > |W_eff(v)|` (`docs/MATH.md`, "Which x2'' the sliding condition needs").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingBox<const N: usize, const P: usize> {
    /// The reference `x2d`.
    pub reference: [Interval; P],
    /// Its rate `x2d'`.
    pub reference_velocity: [Interval; P],
    /// Its acceleration `x2d''`.
    pub reference_acceleration: [Interval; P],
    /// The position error `e = x2 − x2d`.
    pub error: [Interval; P],
    /// The velocity error `e' = x2' − x2d'`.
    pub velocity_error: [Interval; P],
    /// The surface slopes `C = diag(c_i)`, as in [`TVscGains::c`].
    pub c: [f64; P],
    /// The sliding surface, as in [`TVscGains::surface`].
    pub surface: Surface,
    /// A joint position near the branch of the manifold meant, where Newton's method
    /// starts.
    pub seed: SVector<f64, N>,
    /// Corollary 3: bounds `f_i ≥ 0` with `|F_eq,i| ≤ f_i`, or `None`.
    pub unmodelled: Option<[f64; N]>,
}

/// A box of motions as search coordinates.
trait Motion<const N: usize, const P: usize> {
    /// The coordinates' intervals, in order.
    fn boxes(&self) -> Vec<Interval>;
    /// The coordinates `x2` depends on, which fix the manifold point.
    fn positions(&self) -> Vec<usize>;
    fn seed(&self) -> &SVector<f64, N>;
    fn unmodelled(&self) -> Option<[f64; N]>;
    fn check(&self) -> Result<(), BoundsError>;
}

/// The state `(x2, x2', x2'')` at a point of a [`Motion`]'s coordinates, over points
/// (`f64`), intervals or dual intervals.
trait MotionAt<R, const N: usize, const P: usize>: Motion<N, P> {
    fn state(&self, coordinates: &[R]) -> [SVector<R, P>; 3];
}

/// A motion that can be evaluated over everything the certification evaluates it on.
trait Certifiable<const N: usize, const P: usize>:
    MotionAt<f64, N, P> + MotionAt<Interval, N, P> + MotionAt<Dual<Interval>, N, P>
{
}

impl<Mo, const N: usize, const P: usize> Certifiable<N, P> for Mo where
    Mo: MotionAt<f64, N, P> + MotionAt<Interval, N, P> + MotionAt<Dual<Interval>, N, P>
{
}

/// `(x2, x2', v)` from the reference `(x2d, x2d', x2d'')` and the errors `e`, `e'`:
/// `x2 = x2d + e`, `x2' = x2d' + e'`, `v = x2d'' − k_v ∘ e' − k_p ∘ e` (the equivalent
/// control of the sliding surface whose feedback gains are `(k_v, k_p)`).
fn about_reference<R: Real, const P: usize>(
    [reference, reference_velocity, reference_acceleration]: [SVector<R, P>; 3],
    error: &SVector<R, P>,
    velocity_error: &SVector<R, P>,
    (k_v, k_p): ([f64; P], [f64; P]),
) -> [SVector<R, P>; 3] {
    [
        SVector::from_fn(|i, _| reference[i] + error[i]),
        SVector::from_fn(|i, _| reference_velocity[i] + velocity_error[i]),
        SVector::from_fn(|i, _| {
            reference_acceleration[i]
                - R::from_f64(k_v[i]) * velocity_error[i]
                - R::from_f64(k_p[i]) * error[i]
        }),
    ]
}

/// The gains of `v = x2d'' − k_v ∘ e' − k_p ∘ e`: `(C, 0)` for the proportional surface,
/// `(2C, C²)` for the integral one.
fn feedback<const P: usize>(surface: Surface, c: [f64; P]) -> ([f64; P], [f64; P]) {
    match surface {
        Surface::Proportional => (c, [0.0; P]),
        Surface::Integral => (c.map(|c| 2.0 * c), c.map(|c| c * c)),
    }
}

/// An error unless every slope `c_i` is positive and finite.
fn check_slopes(c: &[f64]) -> Result<(), BoundsError> {
    match c.iter().position(|c| !(c.is_finite() && *c > 0.0)) {
        Some(index) => Err(BoundsError::Interval {
            what: "c",
            index,
            interval: Interval::point(c[index]),
        }),
        None => Ok(()),
    }
}

/// `coordinates[offset..offset + P]`.
fn part<R: Real, const P: usize>(coordinates: &[R], offset: usize) -> SVector<R, P> {
    SVector::from_fn(|i, _| coordinates[offset + i])
}

impl<R: Real, const N: usize, const P: usize> MotionAt<R, N, P> for TransformedBox<N, P> {
    fn state(&self, coordinates: &[R]) -> [SVector<R, P>; 3] {
        [0, P, 2 * P].map(|offset| part(coordinates, offset))
    }
}

impl<const N: usize, const P: usize> Motion<N, P> for TransformedBox<N, P> {
    fn boxes(&self) -> Vec<Interval> {
        [self.x2, self.x2_dot, self.x2_ddot].concat()
    }

    fn positions(&self) -> Vec<usize> {
        (0..P).collect()
    }

    fn seed(&self) -> &SVector<f64, N> {
        &self.seed
    }

    fn unmodelled(&self) -> Option<[f64; N]> {
        self.unmodelled
    }

    fn check(&self) -> Result<(), BoundsError> {
        check_box("x2", &self.x2)?;
        check_box("x2_dot", &self.x2_dot)?;
        check_box("x2_ddot", &self.x2_ddot)
    }
}

impl<R: Real, const N: usize, const P: usize> MotionAt<R, N, P> for SlidingBox<N, P> {
    fn state(&self, coordinates: &[R]) -> [SVector<R, P>; 3] {
        let [
            reference,
            error,
            reference_velocity,
            velocity_error,
            reference_acceleration,
        ] = [0, P, 2 * P, 3 * P, 4 * P].map(|offset| part::<R, P>(coordinates, offset));
        about_reference(
            [reference, reference_velocity, reference_acceleration],
            &error,
            &velocity_error,
            feedback(self.surface, self.c),
        )
    }
}

impl<const N: usize, const P: usize> Motion<N, P> for SlidingBox<N, P> {
    fn boxes(&self) -> Vec<Interval> {
        [
            self.reference,
            self.error,
            self.reference_velocity,
            self.velocity_error,
            self.reference_acceleration,
        ]
        .concat()
    }

    fn positions(&self) -> Vec<usize> {
        (0..2 * P).collect()
    }

    fn seed(&self) -> &SVector<f64, N> {
        &self.seed
    }

    fn unmodelled(&self) -> Option<[f64; N]> {
        self.unmodelled
    }

    fn check(&self) -> Result<(), BoundsError> {
        check_box("reference", &self.reference)?;
        check_box("reference_velocity", &self.reference_velocity)?;
        check_box("reference_acceleration", &self.reference_acceleration)?;
        check_box("error", &self.error)?;
        check_box("velocity_error", &self.velocity_error)?;
        check_slopes(&self.c)
    }
}

/// The box of motions for [`certify_tube`]: a tube about a reference trajectory, the
/// states `x2 = x2d(t) + e`, `x2' = x2d'(t) + e'` for `t` in a time span and the errors
/// in boxes, with `x2'' = v = x2d''(t) − C e'` (eq. 64) or `x2d''(t) − 2C e' − C² e`
/// (eq. 43), the equivalent control, as in [`SlidingBox`].
///
/// Where [`SlidingBox`] takes the reference, its rate and its acceleration from three
/// independent boxes, this takes all three from the trajectory at the same instant, so
/// the box holds only states the reference really passes near. For a curved path the
/// difference is large: a box about a circle holds every combination of a point of the
/// circle's bounding box with every direction of travel. The trajectory is evaluated
/// over intervals and dual intervals of time ([`Trajectory`] for [`Interval`] and
/// [`Dual`]`<Interval>`), so it must be written for any [`Real`], and without branches
/// on `t`: a comparison (`if t < 1.0`) or `to_f64` takes one branch for a whole
/// interval of time that holds both sides, and the tube then misses states (`min`,
/// `max`, `abs` and `sign` are sound). A result contradicted by a value found is refused
/// ([`BoundsError::Unsound`]), but a branch can also go unnoticed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryTube<Tr, const N: usize, const P: usize, const F: usize> {
    /// The reference, `x2d(t)` and its rate and acceleration.
    pub trajectory: Tr,
    /// The span of time, in the trajectory's own time.
    pub time: Interval,
    /// The position error `e = x2 − x2d(t)`.
    pub error: [Interval; P],
    /// The velocity error `e' = x2' − x2d'(t)`.
    pub velocity_error: [Interval; P],
    /// The surface slopes `C = diag(c_i)`, as in [`TVscGains::c`].
    pub c: [f64; P],
    /// The sliding surface, as in [`TVscGains::surface`].
    pub surface: Surface,
    /// A joint position near the branch of the manifold meant, where Newton's method
    /// starts.
    pub seed: SVector<f64, N>,
    /// Corollary 3: bounds `f_i ≥ 0` with `|F_eq,i| ≤ f_i`, or `None`.
    pub unmodelled: Option<[f64; N]>,
}

impl<R, Tr, const N: usize, const P: usize, const F: usize> MotionAt<R, N, P>
    for TrajectoryTube<Tr, N, P, F>
where
    R: Real,
    Tr: Trajectory<R, P, F>,
{
    fn state(&self, coordinates: &[R]) -> [SVector<R, P>; 3] {
        let reference = self.trajectory.sample(coordinates[0]);
        about_reference(
            [
                reference.position,
                reference.velocity,
                reference.acceleration,
            ],
            &part(coordinates, 1),
            &part(coordinates, 1 + P),
            feedback(self.surface, self.c),
        )
    }
}

impl<Tr, const N: usize, const P: usize, const F: usize> Motion<N, P>
    for TrajectoryTube<Tr, N, P, F>
{
    fn boxes(&self) -> Vec<Interval> {
        [&[self.time][..], &self.error, &self.velocity_error].concat()
    }

    fn positions(&self) -> Vec<usize> {
        (0..=P).collect()
    }

    fn seed(&self) -> &SVector<f64, N> {
        &self.seed
    }

    fn unmodelled(&self) -> Option<[f64; N]> {
        self.unmodelled
    }

    fn check(&self) -> Result<(), BoundsError> {
        check_box("time", &[self.time])?;
        check_box("error", &self.error)?;
        check_box("velocity_error", &self.velocity_error)?;
        check_slopes(&self.c)
    }
}

/// What `W` is made of at a box of states: `W = L r` with `r = r₀ − Tᵀ F_eq`, for
/// the least-squares `L` of eq. (39) and the effective one of eq. (41)-(42).
struct Parts<R, const N: usize, const P: usize> {
    /// `L_ls = [(M̄⁰E2ᵀ)ᵀ(M̄⁰E2ᵀ)]⁻¹ (M̄⁰E2ᵀ)ᵀ` and `L_eff = (E2 M̄⁰ E2ᵀ)⁻¹ E2`, each
    /// `None` where its matrix could not be inverted on the box.
    solutions: [Option<SMatrix<R, P, N>>; 2],
    /// `r₀ = ΔM̄ E2ᵀ x2'' + ΔF̄`.
    residual: SVector<R, N>,
    /// `T`.
    transform: SMatrix<R, N, N>,
}

/// An enclosure of `T = D⁻¹` (eq. 8), `D = [J; ∂X2/∂q]`, over a box of `q`, or `None`
/// where `D` is singular or too wide there: `J` is the generated Jacobian, `∂X2/∂q` the
/// tangent's velocity map (`chart` at each unit velocity), and the inverse preconditioned
/// Gauss elimination ([`Enclosing::solve`]). Not the generated `transform`: its
/// Householder reflections chain `n − 1` interval divisions, whose overestimation grows
/// with each (for the 6-joint arm, `T` is 10⁴ times wider than `q`, and unbounded for
/// `|q| ≥ 10⁻³`; `docs/MATH.md`).
fn transform_enclosure<R, Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<R, N>,
) -> Option<SMatrix<R, N, N>>
where
    R: Enclosing,
    Pl: TransformedPlant<R, N, M, P>,
{
    let unit = |c: usize| SVector::<R, N>::from_fn(|i, _| R::from_f64(f64::from(u8::from(i == c))));
    let jacobian = plant.jacobian(q);
    let tangent: [SVector<R, P>; N] = core::array::from_fn(|c| plant.chart(q, &unit(c)).1);
    let d = SMatrix::<R, N, N>::from_fn(|i, c| {
        if i < M {
            jacobian[(i, c)]
        } else {
            tangent[c][i - M]
        }
    });
    R::solve(&d, &SMatrix::from_fn(|i, c| unit(c)[i]))
}

/// `M̄ = Tᵀ M T` and `F̄ = Tᵀ (F − M T Ḋq')` (eq. 10-12, `T' x' = −T Ḋ q'`) of `plant` at
/// `q`, `q'`, from its `T`; `Ḋq' = [J'q'; (∂X2/∂q)' q']`, the tangent's part the
/// derivative of `(∂X2/∂q) q'` along `q'` (`lifted`: the same plant over dual numbers).
fn transformed<R, Pl, Lifted, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    lifted: &Lifted,
    t: &SMatrix<R, N, N>,
    q: &SVector<R, N>,
    q_dot: &SVector<R, N>,
) -> (SMatrix<R, N, N>, SVector<R, N>)
where
    R: Real,
    Pl: TransformedPlant<R, N, M, P>,
    Lifted: TransformedPlant<Dual<R>, N, M, P>,
{
    let constraint_drift = plant.jacobian_dot_qdot(q, q_dot);
    let moving = SVector::<Dual<R>, N>::from_fn(|i, _| Dual {
        value: q[i],
        derivative: q_dot[i],
    });
    let tangent_drift = lifted.chart(&moving, &q_dot.map(Dual::constant)).1;
    let drift = SVector::<R, N>::from_fn(|i, _| {
        if i < M {
            constraint_drift[i]
        } else {
            tangent_drift[i - M].derivative
        }
    });
    let inertia = plant.inertia(q);
    let t_t = t.transpose();
    let moved = product(&inertia, &product(t, &drift));
    let bias = plant.bias(q, q_dot);
    (
        product(&t_t, &product(&inertia, t)),
        product(&t_t, &SVector::<R, N>::from_fn(|i, _| bias[i] - moved[i])),
    )
}

/// [`Parts`] at `q` with `q' = T [0; x2']`, over intervals or dual intervals: `plant`
/// and `nominal` with their twins over dual numbers, for the tangent's drift. `None`
/// where `T` cannot be enclosed.
fn parts<R, Pl, Lifted, const N: usize, const M: usize, const P: usize>(
    [plant, nominal]: [&Pl; 2],
    [lifted, lifted_nominal]: [&Lifted; 2],
    q: &SVector<R, N>,
    x2_dot: &SVector<R, P>,
    x2_ddot: &SVector<R, P>,
) -> Option<Parts<R, N, P>>
where
    R: Enclosing,
    Pl: TransformedPlant<R, N, M, P>,
    Lifted: TransformedPlant<Dual<R>, N, M, P>,
{
    let t = transform_enclosure::<R, _, N, M, P>(plant, q)?;
    let q_dot = product(&t, &lift::<R, N, M, P>(x2_dot));
    let (inertia, bias) = transformed::<R, _, _, N, M, P>(plant, lifted, &t, q, &q_dot);
    let t0 = transform_enclosure::<R, _, N, M, P>(nominal, q)?;
    let (inertia0, bias0) =
        transformed::<R, _, _, N, M, P>(nominal, lifted_nominal, &t0, q, &q_dot);
    let acceleration = lift::<R, N, M, P>(x2_ddot);
    let residual = SVector::<R, N>::from_fn(|i, _| {
        (0..N).fold(bias[i] - bias0[i], |sum, j| {
            sum + (inertia[(i, j)] - inertia0[(i, j)]) * acceleration[j]
        })
    });
    // A = M̄⁰ E2ᵀ: the last n − m columns of M̄⁰.
    let a = SMatrix::<R, N, P>::from_fn(|i, j| inertia0[(i, M + j)]);
    let e2 = SMatrix::<R, P, N>::from_fn(|i, j| R::from_f64(if j == M + i { 1.0 } else { 0.0 }));
    Some(Parts {
        solutions: [
            R::least_squares(&a),
            R::solve(&SMatrix::<R, P, P>::from_fn(|i, j| a[(M + i, j)]), &e2),
        ],
        residual,
        transform: t,
    })
}

/// `W₀ = L r₀` of each kind, where `L` is known.
fn w0<R: Real, const N: usize, const P: usize>(
    parts: &Parts<R, N, P>,
) -> [Option<SVector<R, P>>; 2] {
    parts
        .solutions
        .each_ref()
        .map(|l| l.as_ref().map(|l| product(l, &parts.residual)))
}

/// The manifold point over a box as a dual interval: its value `q` (the box's
/// enclosure) and its derivative along the direction the duals `plant` (parameters) and
/// `x2` are seeded with, `dq = T ([0; dx2] − ∂G/∂θ dθ)` by the implicit function theorem
/// on `G(q) = [φ(q); X2(q) − x2] = 0` (`∂G/∂θ dθ` is `G`'s dual part at the constant
/// `q`), with `T` enclosed over the box.
pub(super) fn moving_manifold_point<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<Interval, N>,
    x2: &SVector<Dual<Interval>, P>,
    t: &SMatrix<Interval, N, N>,
) -> SVector<Dual<Interval>, N>
where
    Pl: TransformedPlant<Dual<Interval>, N, M, P>,
{
    let drift = residual(
        plant,
        &q.map(Dual::constant),
        &x2.map(|v| Dual::constant(v.value)),
    );
    let forcing = SVector::<Interval, N>::from_fn(|i, _| {
        let moved = if i < M {
            Interval::point(0.0)
        } else {
            x2[i - M].derivative
        };
        moved - drift[i].derivative
    });
    let dq = product(t, &forcing);
    SVector::from_fn(|i, _| Dual {
        value: q[i],
        derivative: dq[i],
    })
}

/// `(k, ∂W₀/∂z_k)` over a box for each non-degenerate dimension `k`.
type Slopes<const P: usize> = Vec<(usize, SVector<Interval, P>)>;

/// `W₀` over a box from its slopes in the parameters alone: `Σ_k ∂W₀/∂θ_k(Z) (Θ_k − θ⁰_k)`.
///
/// `W₀` vanishes at the nominal parameters `θ⁰` whatever the state, since the true plant
/// is then the nominal one; so by the mean-value theorem along the segment from `θ⁰` to
/// `θ` at each state of the box, this holds `W₀` wherever `θ⁰` lies in the box's
/// parameters (the segment is then in the box, where the slopes are enclosed). Unlike
/// the natural extension, it cancels `M̄ − M̄⁰` and `F̄ − F̄⁰`: it is exactly 0 with no
/// parameter error, and its overestimation scales with the parameter error times the
/// state box's width. `None` where `θ⁰` is outside the box's parameters, or a parameter
/// other than `θ⁰` has no slope.
fn about_nominal<const P: usize, const K: usize>(
    slopes: &Slopes<P>,
    coordinates: &[Interval],
    nominal: &[f64; K],
) -> Option<SVector<Interval, P>> {
    let mut sum = SVector::<Interval, P>::repeat(Interval::point(0.0));
    for (k, (theta, theta0)) in coordinates.iter().zip(nominal).enumerate() {
        if theta.lo == *theta0 && theta.hi == *theta0 {
            continue;
        }
        if !theta.contains(*theta0) {
            return None;
        }
        let (_, slope) = slopes.iter().find(|(d, _)| *d == k)?;
        let offset = *theta - Interval::point(*theta0);
        for i in 0..P {
            sum[i] = sum[i] + slope[i] * offset;
        }
    }
    Some(sum)
}

/// A tighter enclosure of one output over a box from its natural enclosure `natural`,
/// its value `centre` at the box's midpoint `m` and its derivatives' enclosures
/// `slopes` `(k, ∂f/∂z_k(Z))`; and the dimension of largest smear among those where `f`
/// is not monotone, with the smear.
///
/// The mean-value form `f(m) + Σ_k ∂f/∂z_k(Z) (Z_k − m_k)`, and the monotonicity test:
/// where `∂f/∂z_k` has one sign on the whole box, `sup f` is on the face where `z_k` is at
/// the end that sign points to, and `inf f` on the opposite one, so `f` is evaluated
/// there (`at_face`, at a point of the other dimensions' midpoints) and those
/// dimensions drop out of the mean-value sum. Every enclosure is sound; they are
/// intersected.
pub(super) fn tighten(
    natural: Interval,
    centre: Interval,
    slopes: impl Iterator<Item = (usize, Interval)> + Clone,
    coordinates: &[Interval],
    mut at_face: impl FnMut(&[Interval]) -> Option<Interval>,
) -> (Interval, Option<(usize, f64)>) {
    let offset = |k: usize| coordinates[k] - Interval::point(coordinates[k].midpoint());
    let spread = |free: &dyn Fn(&Interval) -> bool| {
        slopes
            .clone()
            .filter(|(_, d)| free(d))
            .fold(Interval::point(0.0), |sum, (k, d)| sum + d * offset(k))
    };
    let monotone = |d: &Interval| d.lo >= 0.0 || d.hi <= 0.0;
    let mut enclosure = natural.intersect(&(centre + spread(&|_| true)));
    if slopes.clone().any(|(_, d)| monotone(&d)) {
        let rest = spread(&|d| !monotone(d));
        for toward_up in [true, false] {
            let mut face: Vec<Interval> = coordinates
                .iter()
                .map(|z| Interval::point(z.midpoint()))
                .collect();
            for (k, d) in slopes.clone().filter(|(_, d)| monotone(d)) {
                let up = (d.lo >= 0.0) == toward_up;
                face[k] = Interval::point(if up {
                    coordinates[k].hi
                } else {
                    coordinates[k].lo
                });
            }
            let Some(value) = at_face(&face) else {
                continue;
            };
            let bound = value + rest;
            let narrowed = if toward_up {
                Interval::new(enclosure.lo, enclosure.hi.min(bound.hi))
            } else {
                Interval::new(enclosure.lo.max(bound.lo), enclosure.hi)
            };
            if narrowed.lo <= narrowed.hi {
                enclosure = narrowed;
            }
        }
    }
    let smear = slopes
        .filter(|(_, d)| !monotone(d))
        .map(|(k, d)| (k, d.magnitude() * coordinates[k].width()))
        .filter(|(_, s)| s.is_finite())
        .fold(None, |best: Option<(usize, f64)>, (k, s)| match best {
            Some((_, b)) if b >= s => best,
            _ => Some((k, s)),
        });
    (enclosure, smear)
}

/// Upper bounds on `|W_ls,i|` and then `|W_eff,i|` over a box of the search, each `∞`
/// where the box cannot be bounded; the split follows the `pursued` outputs (in the
/// same order).
///
/// `q` is enclosed on the true plant's manifold (Krawczyk, from the midpoint's
/// solution `approximation` with the preconditioner `T` there), `q' = T [0; x2']`;
/// `T`, `M̄` and `F̄` are the generated closed forms evaluated on intervals, and the two
/// solves with `M̄⁰` preconditioned interval Gauss elimination. `W₀ = L r₀` is enclosed
/// twice, and the two intersected: by the natural interval extension, and by the
/// mean-value form `W₀(m) + Σ_k ∂W₀/∂z_k(Z) (Z_k − m_k)` about the box's midpoint `m`,
/// with each derivative's enclosure from dual intervals (its overestimation shrinks
/// with the square of the box's width, the natural extension's only linearly). `F_eq`
/// enters as `|W_i| ≤ |W₀,i| + Σ_j |G_ij| f_j` with `G = L Tᵀ`, the exact worst case
/// for each `G` in its enclosure.
fn enclose_w<Pl, Mo, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    motion: &Mo,
    coordinates: &[Interval],
    unmodelled: &SVector<f64, N>,
    approximation: &SVector<f64, N>,
    preconditioner: &SMatrix<f64, N, N>,
    pursued: &[bool],
) -> Enclosure
where
    Pl: Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
    Pl::Over<Dual<Dual<Interval>>>:
        TransformedPlant<Dual<Dual<Interval>>, N, M, P> + Parameters<Dual<Dual<Interval>>, K>,
    Mo: Certifiable<N, P>,
{
    let nominal_values = nominal.parameters();
    let at = |z: &[Interval], within: Option<&SVector<Interval, N>>| {
        let plant = <Pl::Over<Interval>>::with_parameters(core::array::from_fn(|k| z[k]));
        let [x2, x2_dot, x2_ddot] = MotionAt::<Interval, N, P>::state(motion, &z[K..]);
        let manifold = manifold_enclosure(&plant, &x2.into(), approximation, preconditioner)?;
        let q = manifold.point;
        // A sub-box's point must be the one the box's enclosure holds (unique there).
        if within.is_some_and(|box_q| (0..N).any(|i| !q[i].is_subset_of(&box_q[i]))) {
            return None;
        }
        let nominal = <Pl::Over<Interval>>::with_parameters(nominal_values.map(Interval::point));
        let lifted = [
            <Pl::Over<Dual<Interval>>>::with_parameters(core::array::from_fn(|k| {
                Dual::constant(z[k])
            })),
            <Pl::Over<Dual<Interval>>>::with_parameters(
                nominal_values.map(|v| Dual::constant(Interval::point(v))),
            ),
        ];
        let parts = parts::<Interval, _, _, N, M, P>(
            [&plant, &nominal],
            [&lifted[0], &lifted[1]],
            &q,
            &x2_dot,
            &x2_ddot,
        )?;
        Some((manifold, parts))
    };
    let Some((manifold, natural)) = at(coordinates, None) else {
        return Enclosure::unbounded(2 * P, widest_position::<Mo, N, P, K>(motion, coordinates));
    };
    let q = manifold.point;
    // The largest smear |∂W₀,i/∂z_k| · width_k over the outputs, and its dimension.
    let mut smear: Option<(usize, f64)> = None;
    let midpoint: Vec<Interval> = coordinates
        .iter()
        .map(|z| Interval::point(z.midpoint()))
        .collect();
    let mut w = w0(&natural);
    if let Some((_, centre)) = at(&midpoint, Some(&q)) {
        let centre = w0(&centre);
        let t = natural.transform;
        let dual_nominal = <Pl::Over<Dual<Interval>>>::with_parameters(
            nominal_values.map(|v| Dual::constant(Interval::point(v))),
        );
        let lifted_nominal = <Pl::Over<Dual<Dual<Interval>>>>::with_parameters(
            nominal_values.map(|v| Dual::constant(Dual::constant(Interval::point(v)))),
        );
        // ∂W₀/∂z_k over the box, per kind, for each non-degenerate dimension k.
        let mut derivatives: [Option<Slopes<P>>; 2] = [Some(Vec::new()), Some(Vec::new())];
        for (k, _) in coordinates.iter().enumerate().filter(|(_, z)| z.hi > z.lo) {
            let seeded = |d: usize| Dual {
                value: coordinates[d],
                derivative: Interval::point(if d == k { 1.0 } else { 0.0 }),
            };
            let z_dual: Vec<Dual<Interval>> = (0..coordinates.len()).map(seeded).collect();
            let plant =
                <Pl::Over<Dual<Interval>>>::with_parameters(core::array::from_fn(|j| z_dual[j]));
            let [x2, x2_dot, x2_ddot] =
                MotionAt::<Dual<Interval>, N, P>::state(motion, &z_dual[K..]);
            let q_dual = moving_manifold_point(&plant, &q, &x2, &t);
            let lifted =
                <Pl::Over<Dual<Dual<Interval>>>>::with_parameters(core::array::from_fn(|j| {
                    Dual::constant(z_dual[j])
                }));
            let rates = parts::<Dual<Interval>, _, _, N, M, P>(
                [&plant, &dual_nominal],
                [&lifted, &lifted_nominal],
                &q_dual,
                &x2_dot,
                &x2_ddot,
            )
            .map_or([None, None], |parts| w0(&parts));
            for (found, rate) in derivatives.iter_mut().zip(rates) {
                *found = match (found.take(), rate) {
                    (Some(mut found), Some(rate)) => {
                        found.push((k, rate.map(|r| r.derivative)));
                        Some(found)
                    }
                    _ => None,
                };
            }
        }
        for kind in 0..2 {
            let (Some(w), Some(slopes), Some(centre)) =
                (w[kind].as_mut(), &derivatives[kind], &centre[kind])
            else {
                continue;
            };
            let about_nominal = about_nominal(slopes, coordinates, &nominal_values);
            for i in 0..P {
                let natural = about_nominal.map_or(w[i], |centred| w[i].intersect(&centred[i]));
                let (enclosure, output_smear) = tighten(
                    natural,
                    centre[i],
                    slopes.iter().map(|(k, d)| (*k, d[i])),
                    coordinates,
                    |face| at(face, Some(&q)).and_then(|(_, parts)| w0(&parts)[kind].map(|v| v[i])),
                );
                w[i] = enclosure;
                if let Some((k, s)) = output_smear.filter(|_| pursued[kind * P + i])
                    && smear.is_none_or(|(_, best)| s > best)
                {
                    smear = Some((k, s));
                }
            }
        }
    }
    let t_t = natural.transform.transpose();
    let mut upper = vec![f64::INFINITY; 2 * P];
    for (kind, (w, l)) in w.iter().zip(&natural.solutions).enumerate() {
        let (Some(w), Some(l)) = (w, l) else { continue };
        let g = magnitudes(&product(l, &t_t));
        for i in 0..P {
            let bound = (0..N).fold(Interval::point(w[i].magnitude()), |sum, j| {
                sum + Interval::point(g[(i, j)]) * Interval::point(unmodelled[j])
            });
            if bound.is_bounded() {
                upper[kind * P + i] = bound.hi;
            }
        }
    }
    // Where a bound pursued is infinite, its smear says nothing: split where x2 is
    // widest.
    let bounded = upper
        .iter()
        .zip(pursued)
        .all(|(u, pursued)| u.is_finite() || !pursued);
    let split = if bounded {
        smear.map(|(k, _)| k)
    } else {
        widest_position::<Mo, N, P, K>(motion, coordinates)
    };
    Enclosure {
        upper,
        split,
        region: Some(Region::of(&manifold)),
    }
}

/// The coordinate of a box that spreads `x2` the most, among those `x2` depends on
/// ([`Motion::positions`]): the one whose interval, with the others at their midpoints,
/// gives the widest box of `x2` (the sum of its widths). Where a box cannot be bounded
/// (the manifold point or a solve fails), that is the one to split: for a tube about a
/// trajectory, time, which moves `x2` along the whole path, rather than a tracking
/// error of a few millimetres.
fn widest_position<Mo, const N: usize, const P: usize, const K: usize>(
    motion: &Mo,
    coordinates: &[Interval],
) -> Option<usize>
where
    Mo: MotionAt<Interval, N, P>,
{
    let motion_coordinates = &coordinates[K..];
    let midpoints: Vec<Interval> = motion_coordinates
        .iter()
        .map(|z| Interval::point(z.midpoint()))
        .collect();
    motion
        .positions()
        .into_iter()
        .map(|d| {
            let mut varied = midpoints.clone();
            varied[d] = motion_coordinates[d];
            let [x2, _, _] = motion.state(&varied);
            (K + d, x2.iter().map(Interval::width).sum::<f64>())
        })
        .filter(|(_, spread)| *spread > 0.0)
        .fold(None, |best: Option<(usize, f64)>, (d, spread)| match best {
            Some((_, b)) if b >= spread => best,
            _ => Some((d, spread)),
        })
        .map(|(d, _)| d)
}

/// [`BoundsError::Unsound`] where a value found exceeds its certified upper bound.
pub(super) fn contradiction<D>(outcome: &branch_bound::Outcome<D>) -> Result<(), BoundsError> {
    match outcome.contradicted() {
        Some(index) => Err(BoundsError::Unsound {
            index,
            found: outcome.best[index].value,
            upper: outcome.upper[index],
        }),
        None => Ok(()),
    }
}

/// One box of a branch and bound on the manifold: the outputs sampled at its midpoint
/// (`sample`, whose details give the manifold point by `q_of`), and enclosed over it by
/// `enclose` from that point and the true plant's `T` there (the Krawczyk start);
/// unbounded where the midpoint cannot be evaluated.
pub(super) fn evaluate_box<Pl, D, const N: usize, const M: usize, const P: usize, const K: usize>(
    intervals: &[Interval],
    outputs: usize,
    sample: &mut impl FnMut(&[f64]) -> Result<Vec<(f64, D)>, BoundsError>,
    q_of: impl Fn(&D) -> SVector<f64, N>,
    enclose: impl FnOnce(&SVector<f64, N>, &SMatrix<f64, N, N>) -> Enclosure,
) -> Evaluation<D>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K>,
{
    let midpoint: Vec<f64> = intervals.iter().map(Interval::midpoint).collect();
    let found = sample(&midpoint).ok();
    let enclosure = match found.as_ref().and_then(|values| values.first()) {
        Some((_, at)) => {
            let q = q_of(at);
            let theta: [f64; K] = core::array::from_fn(|k| midpoint[k]);
            enclose(&q, &Pl::with_parameters(theta).transform(&q))
        }
        None => Enclosure::unbounded(outputs, None),
    };
    Evaluation { enclosure, found }
}

/// The certified bounds of `W` over `parameters × motion`; the gap of `W_ls` is pursued
/// only with `pursue_least_squares` (its bounds hold either way).
fn certify<Pl, Mo, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    motion: &Mo,
    certification: &Certification,
    pursue_least_squares: bool,
) -> Result<CertifiedTransformed<N, P, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
    Pl::Over<Dual<Dual<Interval>>>:
        TransformedPlant<Dual<Dual<Interval>>, N, M, P> + Parameters<Dual<Dual<Interval>>, K>,
    Mo: Certifiable<N, P>,
{
    let () = <Pl as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
    check_parameters(nominal, parameters)?;
    motion.check()?;
    check_unmodelled(motion.unmodelled())?;
    let stopping = certification.stopping()?;
    let root: Vec<Interval> = [&parameters[..], &motion.boxes()].concat();
    let (lower, upper) = stack(&[&root[..]])?;
    let unmodelled = SVector::from(motion.unmodelled().unwrap_or([0.0; N]));
    let mut tracker = tracker(nominal, motion.seed())?;
    let mut values = |point: &[f64]| {
        let theta: [f64; K] = core::array::from_fn(|k| point[k]);
        let [x2, x2_dot, x2_ddot] = MotionAt::<f64, N, P>::state(motion, &point[K..]);
        transformed_values(
            nominal,
            &mut tracker,
            &unmodelled,
            theta,
            (x2, x2_dot, x2_ddot),
        )
    };
    let sampled = search::maximize(&lower, &upper, 2 * P, &certification.sampling, &mut values)?;
    let critical: Vec<usize> = motion.positions().into_iter().map(|d| K + d).collect();
    // W_ls first, then W_eff.
    let pursued: Vec<bool> = (0..2 * P).map(|c| c >= P || pursue_least_squares).collect();
    let outcome = branch_bound::maximize(
        root,
        sampled.best,
        &stopping,
        &critical,
        &pursued,
        |intervals| {
            evaluate_box::<Pl, _, N, M, P, K>(
                intervals,
                2 * P,
                &mut values,
                |at| at.q,
                |q, t| {
                    enclose_w::<Pl, _, N, M, P, K>(
                        nominal,
                        motion,
                        intervals,
                        &unmodelled,
                        q,
                        t,
                        &pursued,
                    )
                },
            )
        },
    );
    contradiction(&outcome)?;
    let certified = |c: usize| Certified {
        lower: outcome.best[c].value,
        at: outcome.best[c].detail,
        upper: outcome.upper[c],
        settled: outcome.settled[c],
    };
    Ok(CertifiedTransformed {
        least_squares: core::array::from_fn(certified),
        effective: core::array::from_fn(|i| certified(P + i)),
        boxes: outcome.boxes,
        budget_exhausted: outcome.budget_exhausted,
        unbounded: outcome.unbounded,
    })
}

/// Certified upper bounds on `|W_i|` of eq. (39) and of the sliding condition (eq.
/// 41-42) over a box of parameters and motions with `x2''` in a box: the paper's
/// treatment of eq. (38)-(39).
///
/// The points, the lower bounds and what `W` is are those of
/// [`transformed_bounds`](super::transformed_bounds), which this starts from
/// ([`Certification::sampling`]); then branch and bound over the box, with `W`
/// enclosed on each sub-box by interval arithmetic on the generated code (`nominal`'s
/// plant over [`Interval`], [`OverScalar`]), until every gap is at most
/// [`Certification::gap`] or the budget runs out. Each upper bound holds everywhere in
/// the box, on the manifold branch of the seed.
///
/// The bounded `x2''` box is sufficient for the sliding condition only if it holds
/// every acceleration the closed loop produces, switching included; [`certify_sliding`]
/// takes `x2''` at the equivalent control instead, which is what the condition needs
/// for one free coordinate (`docs/MATH.md`, "Which x2'' the sliding condition needs").
///
/// # Errors
///
/// Those of [`transformed_bounds`](super::transformed_bounds), and
/// [`BoundsError::Certification`] for invalid settings.
///
/// # Panics
///
/// Whatever the plant panics on.
///
/// # Example
///
/// The paper's box, `0.1 ≤ α, β, γ ≤ 2` and `|x2|, |x2'|, |x2''| ≤ 1`, whose exact
/// suprema are `|W_ls| = 453/29` and `|W_eff| = 89/5`:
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
/// use vsc::bounds::{certify_transformed, Certification, Interval, TransformedBox};
/// use vsc::nalgebra::Vector2;
///
/// let unit = Interval::symmetric(1.0);
/// let motion = TransformedBox { x2: [unit], x2_dot: [unit], x2_ddot: [unit], seed: Vector2::zeros(), unmodelled: None };
/// let certified = certify_transformed(&PaperPlant::default(), &[Interval::new(0.1, 2.0); 3], &motion, &Certification::default())?;
/// let (ls, eff) = (certified.least_squares[0], certified.effective[0]);
/// assert!(ls.lower <= 453.0 / 29.0 && 453.0 / 29.0 <= ls.upper);
/// assert!(eff.lower <= 89.0 / 5.0 && 89.0 / 5.0 <= eff.upper && eff.settled);
/// assert!(!certified.budget_exhausted && certified.unbounded.is_none());
/// // Ŵ for TVscGains, strictly above |W_eff| everywhere in the box:
/// assert!(certified.w_hat(1.05)?[0] > 89.0 / 5.0);
/// // A margin below 1 is refused.
/// assert!(certified.w_hat(0.9).is_err());
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn certify_transformed<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    motion: &TransformedBox<N, P>,
    certification: &Certification,
) -> Result<CertifiedTransformed<N, P, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
    Pl::Over<Dual<Dual<Interval>>>:
        TransformedPlant<Dual<Dual<Interval>>, N, M, P> + Parameters<Dual<Dual<Interval>>, K>,
{
    certify(nominal, parameters, motion, certification, true)
}

/// [`certify_transformed`] with `x2''` the equivalent control of the sliding surface
/// over boxes of the reference and the tracking errors ([`SlidingBox`]): the bound the
/// sliding condition of eq. (46) needs, from boxes a designer knows before the run.
///
/// [`TransformedSample::x2_ddot`] of the results is the equivalent control `v` there.
/// The search's coordinates (of [`CertifiedTransformed::unbounded`]) are the
/// parameters, then `x2d`, `e`, `x2d'`, `e'`, `x2d''`.
///
/// Only `W_eff` enters the sliding condition, so the subdivision pursues its gap alone
/// ([`CertifiedTransformed::effective`]); [`CertifiedTransformed::least_squares`] is
/// bounded on the same boxes, soundly, as tightly as they give.
///
/// # Errors
///
/// Those of [`certify_transformed`], and for a slope `c_i` that is not positive.
///
/// # Panics
///
/// Whatever the plant panics on.
pub fn certify_sliding<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    motion: &SlidingBox<N, P>,
    certification: &Certification,
) -> Result<CertifiedTransformed<N, P, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
    Pl::Over<Dual<Dual<Interval>>>:
        TransformedPlant<Dual<Dual<Interval>>, N, M, P> + Parameters<Dual<Dual<Interval>>, K>,
{
    certify(nominal, parameters, motion, certification, false)
}

/// [`certify_sliding`] over a tube about a reference trajectory ([`TrajectoryTube`]):
/// the reference, its rate and its acceleration are those of one instant of the time
/// span, not three independent boxes. The bound the sliding condition of eq. (46)
/// needs along a planned motion.
///
/// The search's coordinates (of [`CertifiedTransformed::unbounded`]) are the
/// parameters, then `t`, `e`, `e'`. [`TransformedSample::x2_ddot`] of the results is the
/// equivalent control `v` there. As in [`certify_sliding`], the subdivision pursues the
/// gap of `W_eff` alone.
///
/// # Errors
///
/// Those of [`certify_sliding`].
///
/// # Panics
///
/// Whatever the plant or the trajectory panics on.
///
/// # Example
///
/// The paper's reference `x2d = t/2 − 1` over `t ∈ [0, 4]` is the box of
/// [`certify_sliding`]'s example, `x2d ∈ [−1, 1]`, `x2d' = 0.5`, `x2d'' = 0`:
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
/// use vsc::bounds::{certify_tube, Certification, Interval, TrajectoryTube};
/// use vsc::nalgebra::Vector2;
/// use vsc::{PaperTrajectory, Surface};
///
/// let tube = TrajectoryTube {
///     trajectory: PaperTrajectory,
///     time: Interval::new(0.0, 4.0),
///     error: [Interval::symmetric(0.2)],
///     velocity_error: [Interval::symmetric(1.0)],
///     c: [5.0],
///     surface: Surface::Proportional,
///     seed: Vector2::zeros(),
///     unmodelled: None,
/// };
/// let certified = certify_tube(&PaperPlant::default(), &[Interval::new(0.1, 2.0); 3], &tube, &Certification::default())?;
/// let w = certified.effective[0];
/// assert!(w.lower <= w.upper && w.gap() <= 0.01 && !certified.budget_exhausted);
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn certify_tube<Pl, Tr, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    parameters: &[Interval; K],
    motion: &TrajectoryTube<Tr, N, P, M>,
    certification: &Certification,
) -> Result<CertifiedTransformed<N, P, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
    Pl::Over<Dual<Dual<Interval>>>:
        TransformedPlant<Dual<Dual<Interval>>, N, M, P> + Parameters<Dual<Dual<Interval>>, K>,
    Tr: Trajectory<f64, P, M> + Trajectory<Interval, P, M> + Trajectory<Dual<Interval>, P, M>,
{
    certify(nominal, parameters, motion, certification, false)
}
