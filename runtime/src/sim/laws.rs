//! Control laws as the simulator sees them: in continuous time `u = u0 + B λ` at
//! (t, q, q') with the law's own states; sampled, a digital controller that reads
//! (q, q', λ) once per period and returns the input to hold.

use nalgebra::{SMatrix, SVector};

use super::kkt;
use super::run::InvalidRun;
use crate::{
    Ctc, CtcController, CtcGains, ForceFilter, ModelErrorBounds, NsVsc, NsVscController,
    NsVscGains, StepError, TVsc, TVscController, TVscGains, Trajectory,
};

/// What a digital controller reads at a control instant: the measured coordinates,
/// velocities and contact force, with the simulation's sensor noise and delay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading<const N: usize, const M: usize> {
    /// Measured q.
    pub q: SVector<f64, N>,
    /// Measured q'.
    pub qd: SVector<f64, N>,
    /// Measured contact force λ.
    pub lambda: SVector<f64, M>,
}

/// A digital controller: once per control period it reads the sensors and returns the
/// input to hold until the next period. It sees the measured λ, so it may saturate,
/// filter or log it.
pub trait SampledLaw<const N: usize, const M: usize> {
    /// The input to hold from `t` for one period, given `reading`.
    fn step(&mut self, t: f64, reading: &Reading<N, M>) -> SVector<f64, N>;

    /// [`SampledLaw::step`], or why the law refused the reading (the controllers'
    /// `try_step`), which the simulator then reports with its time. By default `step`,
    /// never refused.
    ///
    /// # Errors
    ///
    /// The law's [`StepError`]: a non-finite reading, or a non-finite input at finite
    /// readings.
    fn try_step(&mut self, t: f64, reading: &Reading<N, M>) -> Result<SVector<f64, N>, StepError> {
        Ok(self.step(t, reading))
    }
}

impl<F, const N: usize, const M: usize> SampledLaw<N, M> for F
where
    F: FnMut(f64, &Reading<N, M>) -> SVector<f64, N>,
{
    fn step(&mut self, t: f64, reading: &Reading<N, M>) -> SVector<f64, N> {
        self(t, reading)
    }
}

/// A control law closed around the plant. In continuous time it is affine in the
/// measured contact force, `u = u0 + B λ`, with `K` internal states (the integral of
/// x2 − x2d for the integral surface) whose rates it gives; sampled, it is the digital
/// controller [`Law::sampled`] builds.
pub trait Law<const N: usize, const M: usize> {
    /// The law as a digital controller.
    type Sampled: SampledLaw<N, M>;

    /// The number of internal states in continuous time.
    fn internal_len(&self) -> usize {
        0
    }

    /// `(u0, B)` with `u = u0 + B λ` at time `t`.
    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>);

    /// The rates of the internal states into `rates` (of length [`Law::internal_len`]).
    fn internal_rates(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _rates: &mut [f64],
    ) {
    }

    /// A digital controller of this law running every `period` seconds, its states
    /// at rest.
    ///
    /// # Errors
    ///
    /// [`InvalidRun`] if the law cannot run at this period (a force loop that would be
    /// unstable, [`SamplingError`](crate::SamplingError)).
    fn sampled(&self, period: f64) -> Result<Self::Sampled, InvalidRun>;

    /// Checks the law before a run in either mode (its gains, for the paper's laws).
    ///
    /// # Errors
    ///
    /// [`InvalidRun`] naming what is wrong.
    fn validate(&self) -> Result<(), InvalidRun> {
        Ok(())
    }

    /// Why the law's input is not finite at a finite state `q`: what in its nominal
    /// model is singular there, if it can tell.
    fn diagnose(&self, q: &SVector<f64, N>) -> String {
        format!("the law's input is not finite at q = {:?}", q.as_slice())
    }
}

/// Why a transformed law (T-VSC, CTC) is not finite at `q`: its chart, or its model.
fn diagnose_transformed<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
) -> String
where
    Pl: crate::TransformedPlant<f64, N, M, P>,
{
    if plant.transform(q).iter().all(|x| x.is_finite()) {
        diagnose_nominal(plant, q)
    } else {
        format!(
            "the law's chart D = ∂X/∂q is singular at q = {:?} (its transform T = D⁻¹ is \
             not finite): the coordinates X = [φ; X2] do not chart the motion there",
            q.as_slice()
        )
    }
}

/// Why a law's nominal model is not finite at `q`.
fn diagnose_nominal<Pl, const N: usize, const M: usize>(plant: &Pl, q: &SVector<f64, N>) -> String
where
    Pl: crate::Plant<f64, N, M>,
{
    let at = format!("at q = {:?}", q.as_slice());
    let why = kkt::diagnose(
        plant,
        q,
        &SMatrix::zeros(),
        &SVector::zeros(),
        kkt::Solve::Projection,
        &at,
    );
    format!("the law's nominal model: {why}")
}

/// [`InvalidRun`] from a gains' error.
fn invalid_gains(e: crate::SamplingError) -> InvalidRun {
    InvalidRun(format!("the law's gains are invalid: {e}"))
}

/// A prescribed input `u(t)`, independent of the state and the force.
#[derive(Clone)]
pub struct OpenLoop<F>(pub F);

impl<F, const N: usize, const M: usize> SampledLaw<N, M> for OpenLoop<F>
where
    F: Fn(f64) -> SVector<f64, N>,
{
    fn step(&mut self, t: f64, _reading: &Reading<N, M>) -> SVector<f64, N> {
        (self.0)(t)
    }
}

impl<F, const N: usize, const M: usize> Law<N, M> for OpenLoop<F>
where
    F: Fn(f64) -> SVector<f64, N> + Clone,
{
    type Sampled = Self;

    fn affine(
        &self,
        t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        ((self.0)(t), SMatrix::zeros())
    }

    fn sampled(&self, _period: f64) -> Result<Self, InvalidRun> {
        Ok(self.clone())
    }
}

/// A digital controller tracking a trajectory: the controller type of a law (which
/// holds the nominal model, gains and states) and the reference it samples.
pub struct Tracking<C, T> {
    /// The controller.
    pub controller: C,
    /// The reference x2d(t), λ_d(t) (or q_d(t)).
    pub trajectory: T,
}

/// McClamroch and Wang's computed torque controller with a nominal `plant` tracking
/// `trajectory`.
///
/// # Example
///
/// The paper's comparison on a bead twice as heavy as its model: computed torque
/// ([`CtcLaw`]) loses the track, T-VSC ([`TVscLaw`]) keeps it.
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
/// use vsc::nalgebra::Vector2;
/// use vsc::sim::{CtcLaw, Options, Run, TVscLaw, simulate};
/// use vsc::{CtcGains, ForceFilter, ModelErrorBounds, PaperTrajectory, ReferenceSample, TVscGains, Trajectory};
///
/// let ctc = CtcLaw {
///     plant: Bead::default(),
///     gains: CtcGains::paper_example(),
///     trajectory: PaperTrajectory, // x2d = t/2 − 1, λ_d = 3
///     force_filter: ForceFilter::Deadbeat,
/// };
/// let vsc = TVscLaw {
///     plant: Bead::default(),
///     gains: TVscGains::paper_example(),
///     trajectory: PaperTrajectory,
///     force_filter: ForceFilter::Deadbeat,
///     model_error: ModelErrorBounds::default(),
/// };
/// let (truth, options) = (Bead { m: 2.0 }, Options { t_end: 2.0, ..Options::default() });
/// let (q0, qd0) = (Vector2::new(-1.0, 1.0), Vector2::new(0.5, -1.0)); // on y = x², on the reference
/// let worst = |run: &Run<2, 1>| {
///     let error = |s: &vsc::sim::Sample<2, 1>| {
///         let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(s.t);
///         (s.q[0] - reference.position[0]).abs()
///     };
///     run.samples.iter().map(error).fold(0.0, f64::max)
/// };
/// let (ctc_error, vsc_error) = (
///     worst(&simulate(&truth, &ctc, &q0, &qd0, &options)?),
///     worst(&simulate(&truth, &vsc, &q0, &qd0, &options)?),
/// );
/// assert!(vsc_error < 0.01 && ctc_error > 10.0 * vsc_error, "{ctc_error} {vsc_error}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct CtcLaw<Pl, T, const M: usize, const P: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// The gains.
    pub gains: CtcGains<f64, M, P>,
    /// The reference x2d(t), λ_d(t).
    pub trajectory: T,
    /// The filter of the force reading when sampled (continuous time needs none).
    pub force_filter: ForceFilter<f64>,
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> Law<N, M> for CtcLaw<Pl, T, M, P>
where
    Pl: Ctc<f64, N, M, P> + Clone,
    T: Trajectory<f64, P, M> + Clone,
{
    type Sampled = Tracking<CtcController<Pl, f64, M, P>, T>;

    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        let zero = SVector::zeros();
        (
            self.plant.ctc(q, qd, &zero, &reference, &self.gains),
            self.plant
                .ctc_force_sensitivity(q, qd, &zero, &reference, &self.gains),
        )
    }

    fn sampled(&self, period: f64) -> Result<Self::Sampled, InvalidRun> {
        let controller = CtcController::with_force_filter(
            self.plant.clone(),
            self.gains,
            period,
            self.force_filter,
        )
        .map_err(|e| InvalidRun(e.to_string()))?;
        Ok(Tracking {
            controller,
            trajectory: self.trajectory.clone(),
        })
    }

    fn validate(&self) -> Result<(), InvalidRun> {
        self.gains.validate().map_err(invalid_gains)
    }

    fn diagnose(&self, q: &SVector<f64, N>) -> String {
        diagnose_transformed::<_, N, M, P>(&self.plant, q)
    }
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> SampledLaw<N, M>
    for Tracking<CtcController<Pl, f64, M, P>, T>
where
    Pl: Ctc<f64, N, M, P>,
    T: Trajectory<f64, P, M>,
{
    fn step(&mut self, t: f64, reading: &Reading<N, M>) -> SVector<f64, N> {
        let reference = self.trajectory.sample(t);
        self.controller
            .step(&reading.q, &reading.qd, &reading.lambda, &reference)
    }

    fn try_step(&mut self, t: f64, reading: &Reading<N, M>) -> Result<SVector<f64, N>, StepError> {
        let reference = self.trajectory.sample(t);
        self.controller
            .try_step(&reading.q, &reading.qd, &reading.lambda, &reference)
    }
}

/// Theorem 2 / Corollary 3 with a nominal `plant` tracking `trajectory`; in continuous
/// time its internal states are ∫(x2 − x2d) dt.
pub struct TVscLaw<Pl, T, const M: usize, const P: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// Gains and switching bounds.
    pub gains: TVscGains<f64, M, P>,
    /// The reference x2d(t), λ_d(t).
    pub trajectory: T,
    /// The filter of the force reading when sampled (continuous time needs none).
    pub force_filter: ForceFilter<f64>,
    /// When sampled, the bounds on the model's error that size the boundary layer
    /// ([`TVscController::with_model_error`]); the default is the exact model.
    pub model_error: ModelErrorBounds<f64>,
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> Law<N, M> for TVscLaw<Pl, T, M, P>
where
    Pl: TVsc<f64, N, M, P> + Clone,
    T: Trajectory<f64, P, M> + Clone,
{
    type Sampled = Tracking<TVscController<Pl, f64, M, P>, T>;

    fn internal_len(&self) -> usize {
        P
    }

    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        let integral = SVector::from_fn(|i, _| internal.get(i).copied().unwrap_or(0.0));
        let zero = SVector::zeros();
        let u0 = self
            .plant
            .t_vsc(q, qd, &zero, &reference, &integral, &self.gains);
        let b =
            self.plant
                .t_vsc_force_sensitivity(q, qd, &zero, &reference, &integral, &self.gains);
        (u0, b)
    }

    fn internal_rates(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>, rates: &mut [f64]) {
        let reference = self.trajectory.sample(t);
        let (x2, _) = self.plant.chart(q, qd);
        for (i, rate) in rates.iter_mut().enumerate().take(P) {
            *rate = x2[i] - reference.position[i];
        }
    }

    fn sampled(&self, period: f64) -> Result<Self::Sampled, InvalidRun> {
        let controller = TVscController::with_force_filter(
            self.plant.clone(),
            self.gains,
            period,
            self.force_filter,
        )
        .and_then(|c| c.with_model_error(self.model_error))
        .map_err(|e| InvalidRun(e.to_string()))?;
        Ok(Tracking {
            controller,
            trajectory: self.trajectory.clone(),
        })
    }

    fn validate(&self) -> Result<(), InvalidRun> {
        self.gains.validate().map_err(invalid_gains)
    }

    fn diagnose(&self, q: &SVector<f64, N>) -> String {
        diagnose_transformed::<_, N, M, P>(&self.plant, q)
    }
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> SampledLaw<N, M>
    for Tracking<TVscController<Pl, f64, M, P>, T>
where
    Pl: TVsc<f64, N, M, P>,
    T: Trajectory<f64, P, M>,
{
    fn step(&mut self, t: f64, reading: &Reading<N, M>) -> SVector<f64, N> {
        let reference = self.trajectory.sample(t);
        self.controller
            .step(&reading.q, &reading.qd, &reading.lambda, &reference)
    }

    fn try_step(&mut self, t: f64, reading: &Reading<N, M>) -> Result<SVector<f64, N>, StepError> {
        let reference = self.trajectory.sample(t);
        self.controller
            .try_step(&reading.q, &reading.qd, &reading.lambda, &reference)
    }
}

/// Theorem 1 with a nominal `plant` tracking the joint trajectory `trajectory`; it does
/// not feed back the force (B = 0).
pub struct NsVscLaw<Pl, T, const N: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// Gains and switching bounds.
    pub gains: NsVscGains<f64, N>,
    /// The reference q_d(t).
    pub trajectory: T,
}

impl<Pl, T, const N: usize, const M: usize> Law<N, M> for NsVscLaw<Pl, T, N>
where
    Pl: NsVsc<f64, N, M> + Clone,
    T: Trajectory<f64, N, M> + Clone,
{
    type Sampled = Tracking<NsVscController<Pl, f64, N>, T>;

    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        (
            self.plant.ns_vsc(q, qd, &reference, &self.gains),
            SMatrix::zeros(),
        )
    }

    fn sampled(&self, _period: f64) -> Result<Self::Sampled, InvalidRun> {
        let controller = NsVscController::new(self.plant.clone(), self.gains)
            .map_err(|e| InvalidRun(e.to_string()))?;
        Ok(Tracking {
            controller,
            trajectory: self.trajectory.clone(),
        })
    }

    fn validate(&self) -> Result<(), InvalidRun> {
        self.gains.validate().map_err(invalid_gains)
    }

    fn diagnose(&self, q: &SVector<f64, N>) -> String {
        diagnose_nominal(&self.plant, q)
    }
}

impl<Pl, T, const N: usize, const M: usize> SampledLaw<N, M>
    for Tracking<NsVscController<Pl, f64, N>, T>
where
    Pl: NsVsc<f64, N, M>,
    T: Trajectory<f64, N, M>,
{
    fn step(&mut self, t: f64, reading: &Reading<N, M>) -> SVector<f64, N> {
        let reference = self.trajectory.sample(t);
        self.controller.step(&reading.q, &reading.qd, &reference)
    }

    fn try_step(&mut self, t: f64, reading: &Reading<N, M>) -> Result<SVector<f64, N>, StepError> {
        let reference = self.trajectory.sample(t);
        self.controller
            .try_step(&reading.q, &reading.qd, &reference)
    }
}
