//! Running a closed loop: options, the integrator, the recorded samples, divergence.

use std::fmt;

use nalgebra::{SMatrix, SVector};
use ode_solvers::{Dopri5, OutputType, System};

use super::kkt::{self, Acceleration, Baumgarte};
use super::laws::Law;
use crate::Plant;

/// Unmodelled dynamics `F_eq(t, q, q')` of Corollary 3 (eq. 48), added to the true
/// plant only: the law never sees it.
pub type Disturbance<const N: usize> =
    Box<dyn Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N> + Send + Sync>;

/// Joint friction, viscous plus smoothed Coulomb:
/// `F_eq,i = −(b_i q'_i + f_i tanh(q'_i / v))` with `v` the smoothing velocity.
pub fn friction<const N: usize>(
    viscous: [f64; N],
    coulomb: [f64; N],
    smoothing: f64,
) -> Disturbance<N> {
    Box::new(move |_t, _q, qd| {
        SVector::from_fn(|i, _| -(viscous[i] * qd[i] + coulomb[i] * (qd[i] / smoothing).tanh()))
    })
}

/// How the loop is closed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// The law reads the instantaneous contact force; `u = u0 + B λ` is solved with the
    /// plant.
    Continuous,
    /// The law runs at `rate` Hz: u is computed from the force reading at each control
    /// instant and held for one period; internal states advance by explicit Euler.
    Sampled {
        /// Control rate in Hz.
        rate: f64,
    },
}

/// What to simulate and how.
pub struct Options<const N: usize> {
    /// End time (the run starts at 0).
    pub t_end: f64,
    /// Spacing of the recorded samples.
    pub output_step: f64,
    /// Relative tolerance of the integrator's error control.
    pub rtol: f64,
    /// Absolute tolerance of the integrator's error control.
    pub atol: f64,
    /// Drift control of the constraint.
    pub drift: Baumgarte,
    /// Continuous or sampled-data control.
    pub mode: Mode,
    /// A run whose |q_i| or |q'_i| exceeds this has diverged.
    pub bound: f64,
    /// Unmodelled dynamics acting on the true plant.
    pub disturbance: Option<Disturbance<N>>,
    /// The most integration steps one run (or one control period) may take.
    pub max_steps: u32,
}

impl<const N: usize> Default for Options<N> {
    /// The paper's Example horizon: t ∈ [0, 4], samples every 1 ms, tolerances 1e-10,
    /// continuous mode, bound 1e3.
    fn default() -> Self {
        Self {
            t_end: 4.0,
            output_step: 1e-3,
            rtol: 1e-10,
            atol: 1e-10,
            drift: Baumgarte::default(),
            mode: Mode::Continuous,
            bound: 1e3,
            disturbance: None,
            max_steps: 10_000_000,
        }
    }
}

/// The state and signals at one recorded instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const M: usize> {
    /// Time.
    pub t: f64,
    /// Coordinates.
    pub q: SVector<f64, N>,
    /// Velocities.
    pub qd: SVector<f64, N>,
    /// The contact force the plant exerts.
    pub lambda: SVector<f64, M>,
    /// The applied control input.
    pub u: SVector<f64, N>,
    /// Constraint drift |φ(q)| (max norm).
    pub drift_position: f64,
    /// Velocity drift |J q'| (max norm).
    pub drift_velocity: f64,
}

/// Why and when a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// When.
    pub t: f64,
    /// Why.
    pub reason: String,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "diverged at t = {:.6} ({})", self.t, self.reason)
    }
}

/// A simulated run: every sample up to the last good one, and the divergence if the
/// run stopped early. Samples are finite and within the bound by construction.
#[derive(Clone, Debug)]
pub struct Run<const N: usize, const M: usize> {
    /// The recorded samples, every `output_step`, all valid.
    pub samples: Vec<Sample<N, M>>,
    /// `Some` if the run stopped before `t_end`.
    pub divergence: Option<Divergence>,
}

impl<const N: usize, const M: usize> Run<N, M> {
    /// The last valid sample.
    pub fn last_good(&self) -> Option<&Sample<N, M>> {
        self.samples.last()
    }
}

/// Why a run could not start.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidRun(pub String);

impl fmt::Display for InvalidRun {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InvalidRun {}

/// Simulates the true `plant` under `law` from `(q0, qd0)`, which must satisfy the
/// constraint (`φ(q0) = 0`, `J q0' = 0`, to 1e-9).
///
/// # Errors
///
/// [`InvalidRun`] for an inconsistent initial state or options; a divergence is not an
/// error but part of the [`Run`].
pub fn simulate<P, L, const N: usize, const M: usize>(
    plant: &P,
    law: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    options: &Options<N>,
) -> Result<Run<N, M>, InvalidRun>
where
    P: Plant<f64, N, M>,
    L: Law<N, M>,
{
    let position = plant.constraint(q0).amax();
    let velocity = (plant.jacobian(q0) * qd0).amax();
    if !(position <= 1e-9 && velocity <= 1e-9) {
        return Err(InvalidRun(format!(
            "the initial state is not on the constraint: |φ(q0)| = {position:e}, |J q0'| = {velocity:e}"
        )));
    }
    if !(options.t_end > 0.0 && options.output_step > 0.0) {
        return Err(InvalidRun("t_end and output_step must be positive".into()));
    }
    let closed = Closed {
        plant,
        law,
        options,
        stopped: None,
    };
    match options.mode {
        Mode::Continuous => Ok(closed.continuous(q0, qd0)),
        Mode::Sampled { rate } => {
            let period = 1.0 / rate;
            let per_output = (options.output_step / period).round();
            if !(rate > 0.0
                && per_output >= 1.0
                && (per_output * period - options.output_step).abs() < 1e-12)
            {
                return Err(InvalidRun(format!(
                    "the output step {} s must be a whole number of control periods (1/{rate} s)",
                    options.output_step
                )));
            }
            Ok(closed.sampled(q0, qd0, period, per_output as usize))
        }
    }
}

/// The plant and the law, and the reason the integrator was stopped, if it was.
struct Closed<'a, P, L, const N: usize, const M: usize> {
    plant: &'a P,
    law: &'a L,
    options: &'a Options<N>,
    stopped: Option<Divergence>,
}

/// Integrates `system` from `t0` to `t1`, recording the state every `dx`: the outcome
/// and the recorded times and states.
fn integrate<S: System<f64, State>, const N: usize>(
    options: &Options<N>,
    system: S,
    (t0, t1, dx): (f64, f64, f64),
    y0: State,
) -> (Result<(), String>, Vec<f64>, Vec<State>) {
    let mut integrator = Dopri5::from_param(
        system,
        t0,
        t1,
        dx,
        y0,
        options.rtol,
        options.atol,
        0.9,
        0.04,
        0.2,
        10.0,
        t1 - t0,
        0.0,
        options.max_steps,
        // The stiffness test would stop a boundary-layer controller's run early; the
        // error control keeps the step stable anyway.
        u32::MAX,
        OutputType::Dense,
    );
    let outcome = integrator
        .integrate()
        .map(|_| ())
        .map_err(|e| e.to_string());
    (
        outcome,
        integrator.x_out().clone(),
        integrator.y_out().clone(),
    )
}

/// `[q; q'; internal]` as the integrator's state.
type State = ode_solvers::DVector<f64>;

fn split<const N: usize>(y: &State) -> (SVector<f64, N>, SVector<f64, N>, &[f64]) {
    let q = SVector::from_fn(|i, _| y[i]);
    let qd = SVector::from_fn(|i, _| y[N + i]);
    (q, qd, &y.as_slice()[2 * N..])
}

impl<P, L, const N: usize, const M: usize> Closed<'_, P, L, N, M>
where
    P: Plant<f64, N, M>,
    L: Law<N, M>,
{
    fn disturbance(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.options
            .disturbance
            .as_ref()
            .map_or_else(SVector::zeros, |f| f(t, q, qd))
    }

    /// q'', λ and u at `t` with the algebraic loop `u = u0 + B λ` solved.
    fn closed_loop(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> Option<(Acceleration<N, M>, SVector<f64, N>)> {
        let (u0, b) = self.law.affine(t, q, qd, internal);
        let f_eq = self.disturbance(t, q, qd);
        let acceleration = kkt::solve(self.plant, q, qd, &u0, &b, &f_eq, self.options.drift)?;
        Some((acceleration, u0 + b * acceleration.lambda))
    }

    /// q'' and λ at `t` under a held `u`.
    fn held(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u: &SVector<f64, N>,
    ) -> Option<Acceleration<N, M>> {
        let f_eq = self.disturbance(t, q, qd);
        kkt::solve(
            self.plant,
            q,
            qd,
            u,
            &SMatrix::zeros(),
            &f_eq,
            self.options.drift,
        )
    }

    fn sample(
        &self,
        t: f64,
        q: SVector<f64, N>,
        qd: SVector<f64, N>,
        lambda: SVector<f64, M>,
        u: SVector<f64, N>,
    ) -> Option<Sample<N, M>> {
        let bound = self.options.bound;
        let valid = q
            .iter()
            .chain(qd.iter())
            .all(|x| x.is_finite() && x.abs() <= bound)
            && lambda.iter().chain(u.iter()).all(|x| x.is_finite());
        valid.then(|| Sample {
            t,
            q,
            qd,
            lambda,
            u,
            drift_position: self.plant.constraint(&q).amax(),
            drift_velocity: (self.plant.jacobian(&q) * qd).amax(),
        })
    }

    fn initial_state(&self, q0: &SVector<f64, N>, qd0: &SVector<f64, N>) -> State {
        let internal = self.law.internal_len();
        State::from_iterator(
            2 * N + internal,
            q0.iter()
                .chain(qd0.iter())
                .copied()
                .chain(std::iter::repeat_n(0.0, internal)),
        )
    }

    fn continuous(mut self, q0: &SVector<f64, N>, qd0: &SVector<f64, N>) -> Run<N, M> {
        let y0 = self.initial_state(q0, qd0);
        let options = self.options;
        let span = (0.0, options.t_end, options.output_step);
        let (outcome, times, states) = integrate(options, ContinuousSystem(&mut self), span, y0);
        let mut run = Run {
            samples: Vec::with_capacity(times.len()),
            divergence: None,
        };
        for (&t, y) in times.iter().zip(&states) {
            let (q, qd, internal) = split::<N>(y);
            let sample = self
                .closed_loop(t, &q, &qd, internal)
                .and_then(|(a, u)| self.sample(t, q, qd, a.lambda, u));
            match sample {
                Some(sample) => run.samples.push(sample),
                None => {
                    run.divergence = Some(Divergence {
                        t,
                        reason: "the state left the bound or became non-finite".into(),
                    });
                    return run;
                }
            }
        }
        run.divergence = match (outcome, self.stopped.take()) {
            (_, Some(stopped)) => Some(stopped),
            (Err(reason), None) => Some(Divergence {
                t: run.last_good().map_or(0.0, |s| s.t),
                reason,
            }),
            (Ok(_), None) => None,
        };
        run
    }

    fn sampled(
        mut self,
        q0: &SVector<f64, N>,
        qd0: &SVector<f64, N>,
        period: f64,
        per_output: usize,
    ) -> Run<N, M> {
        let mut y = self.initial_state(q0, qd0);
        let periods = (self.options.t_end / period).round() as usize;
        let mut run = Run {
            samples: Vec::new(),
            divergence: None,
        };
        let (q, qd, internal) = split::<N>(&y);
        // The first force reading: the loop closed at t = 0.
        let Some((start, u)) = self.closed_loop(0.0, &q, &qd, internal) else {
            run.divergence = Some(Divergence {
                t: 0.0,
                reason: "the KKT system is singular".into(),
            });
            return run;
        };
        if let Some(sample) = self.sample(0.0, q, qd, start.lambda, u) {
            run.samples.push(sample);
        }
        let mut reading = start.lambda;
        for k in 0..periods {
            let t = k as f64 * period;
            let (q, qd, internal) = split::<N>(&y);
            let (u0, b) = self.law.affine(t, &q, &qd, internal);
            let u = u0 + b * reading;
            let mut rates = vec![0.0; self.law.internal_len()];
            self.law.internal_rates(t, &q, &qd, &mut rates);
            let options = self.options;
            let held = HeldSystem {
                closed: &mut self,
                u,
            };
            let (outcome, _, states) = integrate(options, held, (t, t + period, period), y.clone());
            let end = states.last().cloned();
            let t_next = (k + 1) as f64 * period;
            let next = match (outcome, end, self.stopped.take()) {
                (Ok(_), Some(end), None) => end,
                (outcome, _, stopped) => {
                    run.divergence = Some(stopped.unwrap_or_else(|| Divergence {
                        t,
                        reason: outcome.err().unwrap_or_else(|| "no output".into()),
                    }));
                    return run;
                }
            };
            y = next;
            for (i, rate) in rates.iter().enumerate() {
                y[2 * N + i] += rate * period;
            }
            let (q, qd, _) = split::<N>(&y);
            let Some(held) = self.held(t_next, &q, &qd, &u) else {
                run.divergence = Some(Divergence {
                    t: t_next,
                    reason: "the KKT system is singular".into(),
                });
                return run;
            };
            reading = held.lambda;
            if (k + 1) % per_output == 0 {
                match self.sample(t_next, q, qd, held.lambda, u) {
                    Some(sample) => run.samples.push(sample),
                    None => {
                        run.divergence = Some(Divergence {
                            t: t_next,
                            reason: "the state left the bound or became non-finite".into(),
                        });
                        return run;
                    }
                }
            }
        }
        run
    }

    /// Stops the integrator when the state is no longer finite or within the bound.
    fn check(&mut self, t: f64, y: &State) -> bool {
        let bound = self.options.bound;
        let bad = y
            .iter()
            .take(2 * N)
            .any(|x| !x.is_finite() || x.abs() > bound);
        if bad && self.stopped.is_none() {
            self.stopped = Some(Divergence {
                t,
                reason: format!("|q| or |q'| exceeded {bound:e} or became non-finite"),
            });
        }
        bad
    }
}

/// The continuous closed loop as an ODE.
struct ContinuousSystem<'s, 'a, P, L, const N: usize, const M: usize>(
    &'s mut Closed<'a, P, L, N, M>,
);

impl<P, L, const N: usize, const M: usize> System<f64, State>
    for ContinuousSystem<'_, '_, P, L, N, M>
where
    P: Plant<f64, N, M>,
    L: Law<N, M>,
{
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        let (q, qd, internal) = split::<N>(y);
        let Some((acceleration, _)) = self.0.closed_loop(t, &q, &qd, internal) else {
            dy.fill(f64::NAN);
            return;
        };
        for i in 0..N {
            dy[i] = qd[i];
            dy[N + i] = acceleration.qdd[i];
        }
        self.0
            .law
            .internal_rates(t, &q, &qd, &mut dy.as_mut_slice()[2 * N..]);
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        self.0.check(t, y)
    }
}

/// The plant under a held input for one control period; internal states are frozen.
struct HeldSystem<'s, 'a, P, L, const N: usize, const M: usize> {
    closed: &'s mut Closed<'a, P, L, N, M>,
    u: SVector<f64, N>,
}

impl<P, L, const N: usize, const M: usize> System<f64, State> for HeldSystem<'_, '_, P, L, N, M>
where
    P: Plant<f64, N, M>,
    L: Law<N, M>,
{
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        let (q, qd, _) = split::<N>(y);
        let Some(acceleration) = self.closed.held(t, &q, &qd, &self.u) else {
            dy.fill(f64::NAN);
            return;
        };
        dy.fill(0.0);
        for i in 0..N {
            dy[i] = qd[i];
            dy[N + i] = acceleration.qdd[i];
        }
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        self.closed.check(t, y)
    }
}
