//! Certified bounds `M̂`, `N̂`, `Ĥ` of eq. (21) for the nonsingular-model law (Theorem
//! 1), over states on the constraint manifold, by the branch and bound of
//! [`super::certify_transformed`].

use std::vec::Vec;

use nalgebra::{SMatrix, SVector};

use super::branch_bound::{self, Enclosure, Region, Stopping};
use super::certified::{
    Certification, Certified, contradiction, evaluate_box, moving_manifold_point, tighten,
};
use super::dual::Dual;
use super::enclosure::{manifold_enclosure, product};
use super::interval::Interval;
use super::{
    BoundsError, JointSample, ManifoldBox, check_box, check_parameters, lift, nonsingular_point,
    search, stack, tracker,
};
use crate::{NsVscGains, OverScalar, Parameters, Plant, Real, TransformedPlant};

/// Certified bounds on `|ΔM_ij|`, `|Ṁ_ij|` and `|ΔH_i|` of eq. (21) over a box.
#[derive(Clone, Debug, PartialEq)]
pub struct CertifiedNonsingular<const N: usize, const K: usize> {
    /// `|ΔM_ij| = |M_ij − M⁰_ij|`, row `i`, column `j`.
    pub inertia: [[Certified<JointSample<N, K>>; N]; N],
    /// `|Ṁ_ij|` of the true plant. Its lower bounds come from the central differences of
    /// [`nonsingular_bounds`](super::nonsingular_bounds); its upper bounds from dual
    /// intervals, exactly.
    pub inertia_rate: [[Certified<JointSample<N, K>>; N]; N],
    /// `|ΔH_i| = |H_i − H⁰_i|`, `H` the reduced bias of eq. (6).
    pub reduced_bias: [Certified<JointSample<N, K>>; N],
    /// The number of boxes whose enclosures were computed.
    pub boxes: usize,
    /// Whether [`Certification::budget`] ran out before every gap was reached.
    pub budget_exhausted: bool,
    /// A smallest box on which some output could not be bounded, in the search's
    /// coordinates (the parameters, then `x2`, then `x2'`).
    pub unbounded: Option<Vec<Interval>>,
}

impl<const N: usize, const K: usize> CertifiedNonsingular<N, K> {
    /// `margin · upper` of each output, or the error for a margin below 1 or an
    /// unbounded output.
    fn scaled<const R: usize, const C: usize>(
        &self,
        margin: f64,
        upper: impl Fn(usize, usize) -> f64,
        first: usize,
    ) -> Result<SMatrix<f64, R, C>, BoundsError> {
        if !(margin >= 1.0 && margin.is_finite()) {
            return Err(BoundsError::Margin(margin));
        }
        let values = SMatrix::<f64, R, C>::from_fn(|i, j| margin * upper(i, j));
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(BoundsError::Unbounded {
                index: first + index,
            }),
            None => Ok(values),
        }
    }

    /// `M̂ = margin · upper` of `|ΔM|`, `margin ≥ 1`.
    ///
    /// # Errors
    ///
    /// If `margin` is below 1 or not finite, or a bound is not finite.
    pub fn m_hat(&self, margin: f64) -> Result<SMatrix<f64, N, N>, BoundsError> {
        self.scaled(margin, |i, j| self.inertia[i][j].upper, 0)
    }

    /// `N̂ = margin · upper` of `|Ṁ|`, `margin ≥ 1`.
    ///
    /// # Errors
    ///
    /// As [`Self::m_hat`].
    pub fn n_hat(&self, margin: f64) -> Result<SMatrix<f64, N, N>, BoundsError> {
        self.scaled(margin, |i, j| self.inertia_rate[i][j].upper, N * N)
    }

    /// `Ĥ = margin · upper` of `|ΔH|`, `margin ≥ 1`.
    ///
    /// # Errors
    ///
    /// As [`Self::m_hat`].
    pub fn h_hat(&self, margin: f64) -> Result<SVector<f64, N>, BoundsError> {
        self.scaled(margin, |i, _| self.reduced_bias[i].upper, 2 * N * N)
    }
}

impl<const N: usize> NsVscGains<f64, N> {
    /// These gains with `M̂`, `N̂` and `Ĥ` of eq. (21) from certified bounds times
    /// `margin ≥ 1`: eq. (21) then holds everywhere in the certified box.
    ///
    /// # Errors
    ///
    /// Those of [`CertifiedNonsingular::m_hat`].
    pub fn with_certified<const K: usize>(
        self,
        bounds: &CertifiedNonsingular<N, K>,
        margin: f64,
    ) -> Result<Self, BoundsError> {
        Ok(Self {
            m_hat: bounds.m_hat(margin)?,
            n_hat: bounds.n_hat(margin)?,
            h_hat: bounds.h_hat(margin)?,
            ..self
        })
    }
}

/// `ΔM` row by row, then `ΔH`, at `(q, q')` over any scalar.
fn differences<R: Real, Pl: Plant<R, N, M>, const N: usize, const M: usize>(
    plant: &Pl,
    nominal: &Pl,
    q: &SVector<R, N>,
    q_dot: &SVector<R, N>,
) -> Vec<R> {
    let (inertia, inertia0) = (plant.inertia(q), nominal.inertia(q));
    let (bias, bias0) = (plant.reduced_bias(q, q_dot), nominal.reduced_bias(q, q_dot));
    (0..N)
        .flat_map(|i| (0..N).map(move |j| (i, j)))
        .map(|(i, j)| inertia[(i, j)] - inertia0[(i, j)])
        .chain((0..N).map(|i| bias[i] - bias0[i]))
        .collect()
}

/// Upper bounds on the outputs (`ΔM`, `Ṁ`, `ΔH`) over a box, each `∞` where the box
/// cannot be bounded, and the dimension of largest smear.
///
/// `q` on the true manifold by Krawczyk, `q' = T [0; x2']`. `ΔM` and `ΔH`: the natural
/// extension intersected with the mean-value form (as for `W`); `Ṁ`: the derivative
/// part of `M` on the dual intervals `q + ε q'`, the natural extension only.
fn enclose_nonsingular<Pl, const N: usize, const M: usize, const P: usize, const K: usize>(
    nominal: &Pl,
    coordinates: &[Interval],
    approximation: &SVector<f64, N>,
    preconditioner: &SMatrix<f64, N, N>,
) -> Enclosure
where
    Pl: Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
{
    let outputs = 2 * N * N + N;
    let nominal_values = nominal.parameters();
    let x2_of = |z: &[Interval]| -> SVector<Interval, P> { SVector::from_fn(|i, _| z[K + i]) };
    let x2_dot_of =
        |z: &[Interval]| -> SVector<Interval, P> { SVector::from_fn(|i, _| z[K + P + i]) };
    let at = |z: &[Interval], within: Option<&SVector<Interval, N>>| {
        let plant = <Pl::Over<Interval>>::with_parameters(core::array::from_fn(|k| z[k]));
        let manifold = manifold_enclosure(&plant, &x2_of(z).into(), approximation, preconditioner)?;
        let q = manifold.point;
        // A sub-box's point must be the one the box's enclosure holds (unique there).
        if within.is_some_and(|box_q| (0..N).any(|i| !q[i].is_subset_of(&box_q[i]))) {
            return None;
        }
        let t = plant.transform(&q);
        let q_dot = product(&t, &lift::<Interval, N, M, P>(&x2_dot_of(z)));
        let nominal = <Pl::Over<Interval>>::with_parameters(nominal_values.map(Interval::point));
        Some((
            manifold,
            q_dot,
            t,
            differences(&plant, &nominal, &q, &q_dot),
        ))
    };
    let Some((manifold, q_dot, t, natural)) = at(coordinates, None) else {
        return Enclosure::unbounded(outputs, None);
    };
    let q = manifold.point;
    let theta: [Dual<Interval>; K] = core::array::from_fn(|k| Dual::constant(coordinates[k]));
    let dual_plant = <Pl::Over<Dual<Interval>>>::with_parameters(theta);
    let moving = SVector::<Dual<Interval>, N>::from_fn(|i, _| Dual {
        value: q[i],
        derivative: q_dot[i],
    });
    let inertia_rate = dual_plant.inertia(&moving).map(|x| x.derivative);
    let mut values = natural;
    let mut smear: Option<(usize, f64)> = None;
    let midpoint: Vec<Interval> = coordinates
        .iter()
        .map(|z| Interval::point(z.midpoint()))
        .collect();
    if let Some((_, _, _, centre)) = at(&midpoint, Some(&q)) {
        let mut slopes: Vec<(usize, Vec<Interval>)> = Vec::new();
        let dual_nominal = <Pl::Over<Dual<Interval>>>::with_parameters(
            nominal_values.map(|v| Dual::constant(Interval::point(v))),
        );
        for (k, _) in coordinates.iter().enumerate().filter(|(_, z)| z.hi > z.lo) {
            let seeded = |d: usize| Dual {
                value: coordinates[d],
                derivative: Interval::point(if d == k { 1.0 } else { 0.0 }),
            };
            let plant = <Pl::Over<Dual<Interval>>>::with_parameters(core::array::from_fn(seeded));
            let x2 = SVector::<Dual<Interval>, P>::from_fn(|i, _| seeded(K + i));
            let q_dual = moving_manifold_point(&plant, &q, &x2, &t);
            let x2_dot = SVector::<Dual<Interval>, P>::from_fn(|i, _| seeded(K + P + i));
            let q_dot_dual = product(
                &plant.transform(&q_dual),
                &lift::<Dual<Interval>, N, M, P>(&x2_dot),
            );
            let rates = differences(&plant, &dual_nominal, &q_dual, &q_dot_dual);
            slopes.push((k, rates.iter().map(|r| r.derivative).collect()));
        }
        for (c, value) in values.iter_mut().enumerate() {
            let (enclosure, output_smear) = tighten(
                *value,
                centre[c],
                slopes.iter().map(|(k, d)| (*k, d[c])),
                coordinates,
                |face| at(face, Some(&q)).map(|(_, _, _, outputs)| outputs[c]),
            );
            *value = enclosure;
            if let Some((k, s)) = output_smear
                && smear.is_none_or(|(_, best)| s > best)
            {
                smear = Some((k, s));
            }
        }
    }
    let magnitude = |x: &Interval| {
        if x.is_bounded() {
            x.magnitude()
        } else {
            f64::INFINITY
        }
    };
    let upper: Vec<f64> = values[..N * N]
        .iter()
        .chain(inertia_rate.transpose().iter())
        .chain(&values[N * N..])
        .map(magnitude)
        .collect();
    // Where an output is unbounded, its smear says nothing: the branch and bound
    // splits the free coordinates first.
    let split = smear
        .filter(|_| upper.iter().all(|u| u.is_finite()))
        .map(|(k, _)| k);
    Enclosure {
        upper,
        split,
        region: Some(Region::of(&manifold)),
    }
}

/// Certified upper bounds on `|ΔM_ij|`, `|Ṁ_ij|` and `|ΔH_i|` of eq. (21) over a box of
/// parameters and states on the constraint manifold, for the switching bounds of
/// [`NsVsc`](crate::NsVsc) (Theorem 1).
///
/// The points, the lower bounds and the quantities are those of
/// [`nonsingular_bounds_on_manifold`](super::nonsingular_bounds_on_manifold), which
/// this starts from; then branch and bound as in
/// [`certify_transformed`](super::certify_transformed). `Ṁ` is enclosed by dual
/// intervals without the mean-value form, so its gap closes only linearly with the
/// boxes' width.
///
/// # Errors
///
/// Those of [`nonsingular_bounds_on_manifold`](super::nonsingular_bounds_on_manifold),
/// and [`BoundsError::Certification`] for invalid settings.
///
/// # Panics
///
/// Whatever the plant panics on.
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
/// use vsc::bounds::{certify_nonsingular_on_manifold, Certification, Interval, ManifoldBox};
/// use vsc::nalgebra::{Matrix2, Vector2};
/// use vsc::NsVscGains;
///
/// let states = ManifoldBox { x2: [Interval::symmetric(0.5)], x2_dot: [Interval::symmetric(0.5)], seed: Vector2::zeros() };
/// let parameters = [Interval::new(0.5, 1.5); 3];
/// let certified = certify_nonsingular_on_manifold(&PaperPlant::default(), &parameters, &states, &Certification::default())?;
/// // M = diag(α, β): |ΔM_11| ≤ 0.5 everywhere in the box, and 0.5 is attained.
/// let m11 = certified.inertia[0][0];
/// assert!(m11.lower == 0.5 && m11.upper >= 0.5 && m11.upper <= 0.5 * 1.01);
/// let gains = NsVscGains {
///     c: Vector2::repeat(5.0),
///     epsilon1: 0.01,
///     epsilon2: 1.0,
///     m_hat: Matrix2::zeros(),
///     n_hat: Matrix2::zeros(),
///     h_hat: Vector2::zeros(),
/// }
/// .with_certified(&certified, 1.1)?;
/// assert!(gains.m_hat[(0, 0)] > 0.5 && gains.validate().is_ok());
/// # Ok::<(), vsc::bounds::BoundsError>(())
/// ```
pub fn certify_nonsingular_on_manifold<
    Pl,
    const N: usize,
    const M: usize,
    const P: usize,
    const K: usize,
>(
    nominal: &Pl,
    parameters: &[Interval; K],
    states: &ManifoldBox<N, P>,
    certification: &Certification,
) -> Result<CertifiedNonsingular<N, K>, BoundsError>
where
    Pl: TransformedPlant<f64, N, M, P> + Parameters<f64, K> + OverScalar,
    Pl::Over<Interval>: TransformedPlant<Interval, N, M, P> + Parameters<Interval, K>,
    Pl::Over<Dual<Interval>>:
        TransformedPlant<Dual<Interval>, N, M, P> + Parameters<Dual<Interval>, K>,
{
    let () = <Pl as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
    check_parameters(nominal, parameters)?;
    check_box("x2", &states.x2)?;
    check_box("x2_dot", &states.x2_dot)?;
    let stopping: Stopping = certification.stopping()?;
    let root: Vec<Interval> = [&parameters[..], &states.x2, &states.x2_dot].concat();
    let (lower, upper) = stack(&[&root[..]])?;
    let mut tracker = tracker(nominal, &states.seed)?;
    let mut values =
        |point: &[f64]| nonsingular_point::<Pl, N, M, P, K>(nominal, &mut tracker, point);
    let sampled = search::maximize(
        &lower,
        &upper,
        2 * N * N + N,
        &certification.sampling,
        &mut values,
    )?;
    let critical: Vec<usize> = (K..K + P).collect();
    let pursued = vec![true; 2 * N * N + N];
    let outcome = branch_bound::maximize(
        root,
        sampled.best,
        &stopping,
        &critical,
        &pursued,
        |intervals| {
            evaluate_box::<Pl, _, N, M, P, K>(
                intervals,
                2 * N * N + N,
                &mut values,
                |at| at.q,
                |q, t| enclose_nonsingular::<Pl, N, M, P, K>(nominal, intervals, q, t),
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
    Ok(CertifiedNonsingular {
        inertia: core::array::from_fn(|i| core::array::from_fn(|j| certified(i * N + j))),
        inertia_rate: core::array::from_fn(|i| {
            core::array::from_fn(|j| certified(N * N + i * N + j))
        }),
        reduced_bias: core::array::from_fn(|i| certified(2 * N * N + i)),
        boxes: outcome.boxes,
        budget_exhausted: outcome.budget_exhausted,
        unbounded: outcome.unbounded,
    })
}
