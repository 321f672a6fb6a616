//! Points on the constraint manifold from free coordinates: Newton's method on
//! `X(q) = [φ(q); X2(q)] = [0; x2]` with the plant's own `T = (∂X/∂q)⁻¹`.

use nalgebra::SVector;

use crate::dense::Lu;
use crate::{Real, TransformedPlant};

/// The most Newton iterations of one solve.
const NEWTON_ITERATIONS: usize = 50;

/// The most halvings of a Newton step that does not decrease the residual.
const BACKTRACKS: usize = 30;

/// The numbers of equal steps of the homotopy in `x2`, tried in turn.
const HOMOTOPY_STEPS: [usize; 3] = [4, 16, 64];

/// A solve has converged when `‖X(q) − [0; x2]‖∞ ≤ TOLERANCE · (1 + ‖q‖∞)`.
const TOLERANCE: f64 = 1e-12;

/// `X(q) − [0; x2] = [φ(q); X2(q) − x2]`, zero exactly on the manifold at `x2`, over
/// any scalar (points for Newton's method, intervals for the certified bounds).
pub(super) fn residual<R: Real, Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<R, N>,
    x2: &SVector<R, P>,
) -> SVector<R, N>
where
    Pl: TransformedPlant<R, N, M, P> + ?Sized,
{
    let phi = plant.constraint(q);
    let (chart, _) = plant.chart(q, &SVector::from_element(R::from_f64(0.0)));
    SVector::from_fn(|i, _| {
        if i < M {
            phi[i]
        } else {
            chart[i - M] - x2[i - M]
        }
    })
}

/// Newton's method from `start`, each step `q ← q − s T(q) (X(q) − [0; x2])` with the
/// largest `s ∈ {1, 1/2, 1/4, …}` that decreases `‖X(q) − [0; x2]‖∞`; once within
/// [`TOLERANCE`], one more full step if it does not increase the residual.
fn newton<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    x2: &SVector<f64, P>,
    start: &SVector<f64, N>,
) -> Option<SVector<f64, N>>
where
    Pl: TransformedPlant<f64, N, M, P> + ?Sized,
{
    let mut q = *start;
    let mut r = residual(plant, &q, x2);
    for _ in 0..NEWTON_ITERATIONS {
        let norm = r.amax();
        if !norm.is_finite() {
            return None;
        }
        let converged = norm <= TOLERANCE * (1.0 + q.amax());
        let step = plant.transform(&q) * r;
        if !step.iter().all(|s| s.is_finite()) {
            return None;
        }
        if converged {
            let polished = q - step;
            let rest = residual(plant, &polished, x2).amax();
            return Some(if rest <= norm { polished } else { q });
        }
        let mut scale = 1.0;
        let mut accepted = None;
        for _ in 0..BACKTRACKS {
            let trial = q - step * scale;
            let trial_residual = residual(plant, &trial, x2);
            if trial_residual.amax() < norm {
                accepted = Some((trial, trial_residual));
                break;
            }
            scale *= 0.5;
        }
        (q, r) = accepted?;
    }
    None
}

/// A point `q` with `φ(q) = 0` and `X2(q) = x2` (eq. 8-10), by Newton's method from
/// `start` using the plant's `T = (∂X/∂q)⁻¹` ([`TransformedPlant::transform`]), or
/// `None` if none was found.
///
/// Newton's method is tried from `start` first. If it fails, a homotopy: Newton from
/// `start` to the manifold point with `x2⁰ = X2(start)`, then along the straight line
/// from `x2⁰` to `x2` in 4, 16 or 64 equal steps, each solved by Newton from the last.
/// A solve has converged when `‖[φ(q); X2(q) − x2]‖∞ ≤ 10⁻¹² (1 + ‖q‖∞)`; each Newton
/// step is halved until it decreases that residual.
///
/// Where `X2` has several preimages on the manifold (an arm's elbow up and down), the
/// point found is the one Newton's method reaches from `start`: start near the branch
/// you mean. The bounds track the branch by the sign of `det T` (see the
/// [module documentation](super)).
///
/// `start` need not be on the manifold.
///
/// # Panics
///
/// Whatever the plant's [`TransformedPlant::transform`] panics on (the numeric
/// reference panics where `∂X/∂q` is singular; generated code returns non-finite
/// values, which end that attempt instead).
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
/// use vsc::bounds::manifold_point;
/// use vsc::nalgebra::{Vector1, Vector2};
/// use vsc::Plant;
///
/// let plant = PaperPlant::default();
/// // x2 = q2 = 0.5 on φ = q1 − q2² = 0: q = (0.25, 0.5), from a guess off the manifold.
/// let q = manifold_point(&plant, &Vector1::new(0.5), &Vector2::new(1.0, 1.0)).expect("a point");
/// assert!((q - Vector2::new(0.25, 0.5)).amax() < 1e-12);
/// assert!(plant.constraint(&q)[0].abs() < 1e-12);
/// ```
pub fn manifold_point<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    x2: &SVector<f64, P>,
    start: &SVector<f64, N>,
) -> Option<SVector<f64, N>>
where
    Pl: TransformedPlant<f64, N, M, P> + ?Sized,
{
    newton(plant, x2, start).or_else(|| homotopy(plant, x2, start))
}

/// The homotopy of [`manifold_point`]: Newton from `start` to the point with
/// `x2⁰ = X2(start)`, then along the straight line from `x2⁰` to `x2`.
fn homotopy<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    x2: &SVector<f64, P>,
    start: &SVector<f64, N>,
) -> Option<SVector<f64, N>>
where
    Pl: TransformedPlant<f64, N, M, P> + ?Sized,
{
    let (origin, _) = plant.chart(start, &SVector::zeros());
    let base = newton(plant, &origin, start)?;
    HOMOTOPY_STEPS.into_iter().find_map(|steps| {
        (1..=steps).try_fold(base, |q, step| {
            let along = step as f64 / steps as f64;
            newton(plant, &(origin + (x2 - origin) * along), &q)
        })
    })
}

/// The sign of `det T(q)` (that is, of `det ∂X/∂q`), or `None` where `T` is not finite
/// or numerically singular.
pub(super) fn orientation<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
) -> Option<f64>
where
    Pl: TransformedPlant<f64, N, M, P> + ?Sized,
{
    Lu::new(&plant.transform(q)).map(|lu| lu.determinant_sign())
}

/// Manifold points for a stream of samples: continuation from the previous sample's
/// point, else from the seed, and only on the seed's branch (the sign of `det T`).
pub(super) struct Tracker<const N: usize> {
    seed: SVector<f64, N>,
    sign: f64,
    last: Option<SVector<f64, N>>,
}

impl<const N: usize> Tracker<N> {
    /// A tracker from `seed`, on the branch where `det T` has its sign at `seed` for
    /// `plant`; `None` if `T` is singular or not finite there.
    pub(super) fn new<Pl, const M: usize, const P: usize>(
        plant: &Pl,
        seed: &SVector<f64, N>,
    ) -> Option<Self>
    where
        Pl: TransformedPlant<f64, N, M, P> + ?Sized,
    {
        let sign = orientation(plant, seed)?;
        Some(Self {
            seed: *seed,
            sign,
            last: None,
        })
    }

    /// The point on `plant`'s manifold with free coordinates `x2`, on the seed's
    /// branch: Newton's method from the previous point, else from the seed, else the
    /// homotopy of [`manifold_point`] from the seed.
    pub(super) fn solve<Pl, const M: usize, const P: usize>(
        &mut self,
        plant: &Pl,
        x2: &SVector<f64, P>,
    ) -> Option<SVector<f64, N>>
    where
        Pl: TransformedPlant<f64, N, M, P> + ?Sized,
    {
        let on_branch = |q: &SVector<f64, N>| orientation(plant, q) == Some(self.sign);
        let continued = self
            .last
            .and_then(|last| newton(plant, x2, &last))
            .filter(on_branch);
        let q = continued
            .or_else(|| newton(plant, x2, &self.seed).filter(on_branch))
            .or_else(|| homotopy(plant, x2, &self.seed).filter(on_branch))?;
        self.last = Some(q);
        Some(q)
    }
}
