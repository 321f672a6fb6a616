//! Running a closed loop: options, the integrator, the recorded samples, divergence.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::fmt;

use nalgebra::{SMatrix, SVector};
use ode_solvers::{Dopri5, OutputType, System};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use super::kkt::{self, Acceleration, Baumgarte, Compliance};
use super::laws::{Law, Reading, SampledLaw};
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
    /// The law runs at `rate` Hz as the digital controller of [`Law::sampled`]: at each
    /// control instant it reads q, q' and λ (with [`Options::noise`] and
    /// [`Options::delay`]) and its input, clipped to [`Options::actuator_limits`], is
    /// held for one period. Before the first instant the input is the continuous law's
    /// at t = 0 (the loop at rest), so the first force reading is the paper's closed
    /// loop's.
    Sampled {
        /// Control rate in Hz.
        rate: f64,
    },
}

/// The contact between the plant and its constraint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Contact {
    /// φ(q) = 0 exactly: λ from the KKT system with [`Options::drift`] control.
    #[default]
    Rigid,
    /// A stiff spring-damper along the constraint normal (see [`Compliance`]). The
    /// digital force loop's rule assumes a rigid contact: sampled, a compliant contact
    /// can destabilise it (`docs/MATH.md`, "What sampling does not fix").
    Compliant(Compliance),
}

/// What the force sensor reports at a control instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForceSensor {
    /// The contact force at that instant, before the new input acts.
    Instantaneous,
    /// The mean contact force over the control period that just ended: an
    /// integrate-and-dump sensor, the limit of an anti-aliasing filter matched to the
    /// rate. Under a held input the force ramps within each period; the loop then
    /// regulates the ramp's mean, not its end.
    #[default]
    PeriodMean,
}

/// Gaussian sensor noise: standard deviations of the q, q' and λ readings (one for
/// every component), and the seed that makes a run reproducible.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation of each q reading.
    pub q: f64,
    /// Standard deviation of each q' reading.
    pub qd: f64,
    /// Standard deviation of each λ reading.
    pub lambda: f64,
    /// The seed of the noise (ChaCha8, so the same seed gives the same run on every
    /// platform).
    pub seed: u64,
}

/// What to simulate and how.
///
/// # Example
///
/// A digital controller at 100 Hz whose actuators cannot give what it asks:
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
/// #     }
/// # }
/// use vsc::nalgebra::Vector2;
/// use vsc::sim::{Mode, OpenLoop, Options, simulate};
///
/// let push = OpenLoop(|_t: f64| Vector2::new(2.0, 20.0)); // asks for 20 N on y
/// let options = Options {
///     t_end: 0.5,
///     output_step: 0.01,
///     mode: Mode::Sampled { rate: 100.0 },
///     actuator_limits: Some(Vector2::new(5.0, 15.0)),
///     ..Options::default()
/// };
/// let run = simulate(&Bead::default(), &push, &Vector2::zeros(), &Vector2::zeros(), &options)?;
/// let last = run.last_good().unwrap();
/// assert_eq!((last.u_commanded[1], last.u[1]), (20.0, 15.0)); // clipped to the limit
/// assert!((run.saturated[1] - 0.5).abs() < 1e-9 && run.saturated[0] == 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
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
    /// Rigid or compliant contact.
    pub contact: Contact,
    /// Per-coordinate actuator limits, `|u_i| ≤ limit_i` (sampled mode).
    pub actuator_limits: Option<SVector<f64, N>>,
    /// Sensor noise on the readings (sampled mode).
    pub noise: SensorNoise,
    /// What the force sensor reports (sampled mode).
    pub force_sensor: ForceSensor,
    /// The readings reach the controller this many control periods late (sampled
    /// mode); before that many periods have passed, it sees the first reading.
    pub delay: usize,
}

impl<const N: usize> Default for Options<N> {
    /// The paper's Example horizon: t ∈ [0, 4], samples every 1 ms, tolerances 1e-10,
    /// continuous mode, bound 1e3, rigid contact, no actuator limits, noise or delay,
    /// a force sensor that reports the mean over each control period.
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
            contact: Contact::Rigid,
            actuator_limits: None,
            noise: SensorNoise::default(),
            force_sensor: ForceSensor::PeriodMean,
            delay: 0,
        }
    }
}

/// The state and signals at one recorded instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const M: usize> {
    /// Time: `k · output_step`, exactly as the recorded instant's index gives it.
    pub t: f64,
    /// Coordinates.
    pub q: SVector<f64, N>,
    /// Velocities.
    pub qd: SVector<f64, N>,
    /// The contact force the plant exerts (sampled: under the input applied from `t`).
    pub lambda: SVector<f64, M>,
    /// The force reading the law was given (sampled: with noise and delay; continuous:
    /// λ itself).
    pub lambda_measured: SVector<f64, M>,
    /// The applied control input.
    pub u: SVector<f64, N>,
    /// The input the law asked for, before the actuator limits.
    pub u_commanded: SVector<f64, N>,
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
    /// For each coordinate, how long (s) its actuator was saturated: the control
    /// periods in which the law asked for more than [`Options::actuator_limits`].
    pub saturated: SVector<f64, N>,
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
/// constraint (`φ(q0) = 0`, `J q0' = 0`, to 1e-9; [`crate::setup::project_state`] puts
/// a guess there).
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// use vsc_derive::plant;
///
/// plant! {
///     pub struct Bead {
///         coordinates: [x, y],
///         velocities: [dx, dy],
///         parameters: { m: 1.0 },
///         inertia: [[m, 0.0], [0.0, m]],
///         bias: [0.0, 9.81 * m],
///         constraint: [y - x.powi(2)],
///         tangent: [x],
///     }
/// }
/// use vsc::nalgebra::Vector2;
/// use vsc::sim::{Mode, Options, TVscLaw, simulate};
/// use vsc::{ForceFilter, ModelErrorBounds, PaperTrajectory, TVscGains};
///
/// // The model says m = 1; the true bead is twice as heavy.
/// let law = TVscLaw {
///     plant: Bead::default(),
///     gains: TVscGains::paper_example(),
///     trajectory: PaperTrajectory, // x2d = t/2 − 1, λ_d = 3
///     force_filter: ForceFilter::Deadbeat,
///     model_error: ModelErrorBounds::default(),
/// };
/// let options = Options { t_end: 1.0, mode: Mode::Sampled { rate: 1000.0 }, ..Options::default() };
/// let (q0, qd0) = (Vector2::new(-1.0, 1.0), Vector2::new(0.5, -1.0)); // on y = x²
/// let run = simulate(&Bead { m: 2.0 }, &law, &q0, &qd0, &options)?;
/// assert!(run.divergence.is_none());
/// let last = run.last_good().unwrap();
/// assert!((last.q[0] - (-0.5)).abs() < 0.01); // x tracks x2d(1) = −0.5
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`InvalidRun`] for an inconsistent initial state or options, or a law that cannot
/// run at the sampling period; a divergence is not an error but part of the [`Run`].
pub fn simulate<Pl, L, const N: usize, const M: usize>(
    plant: &Pl,
    law: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    options: &Options<N>,
) -> Result<Run<N, M>, InvalidRun>
where
    Pl: Plant<f64, N, M>,
    L: Law<N, M>,
{
    let position = plant.constraint(q0).amax();
    let velocity = (plant.jacobian(q0) * qd0).amax();
    if !(position <= 1e-9 && velocity <= 1e-9) {
        return Err(InvalidRun(format!(
            "the initial state is not on the constraint: |φ(q0)| = {position:e}, |J q0'| = {velocity:e}"
        )));
    }
    check_run_options(options)?;
    check_robot_options(options)?;
    law.validate()?;
    let closed = Closed {
        plant,
        options,
        stopped: None,
        failure: RefCell::new(None),
    };
    match options.mode {
        Mode::Continuous => {
            if options.actuator_limits.is_some()
                || options.noise != SensorNoise::default()
                || options.delay > 0
            {
                return Err(InvalidRun(
                    "actuator limits, sensor noise and measurement delay model a digital \
                     controller: use Mode::Sampled (continuous mode solves the algebraic \
                     loop with the exact force)"
                        .into(),
                ));
            }
            Ok(closed.continuous(law, q0, qd0))
        }
        Mode::Sampled { rate } => {
            let period = 1.0 / rate;
            let per_output = (options.output_step / period).round();
            if !(rate > 0.0
                && rate.is_finite()
                && per_output >= 1.0
                && (per_output * period - options.output_step).abs() < 1e-12)
            {
                return Err(InvalidRun(format!(
                    "the output step {} s must be a whole number of control periods (1/{rate} s)",
                    options.output_step
                )));
            }
            let periods = (options.t_end / period).round();
            if options.delay as f64 > periods {
                return Err(InvalidRun(format!(
                    "a measurement delay of {} periods is longer than the run ({periods} periods of 1/{rate} s)",
                    options.delay
                )));
            }
            let mut controller = law.sampled(period)?;
            let internal = vec![0.0; law.internal_len()];
            let before = match closed.closed_loop(law, 0.0, q0, qd0, &internal) {
                Ok((_, before)) => before,
                Err(why) => return Err(InvalidRun(format!("at the initial state, {why}"))),
            };
            Ok(closed.sampled(
                &mut controller,
                before,
                q0,
                qd0,
                period,
                per_output as usize,
            ))
        }
    }
}

/// Checks the horizon, the tolerances, the bound, the step budget and the drift control
/// of `options`: all must be finite and positive (ζ, ω non-negative), else the
/// integrator would fail at t = 0 with a misleading reason.
fn check_run_options<const N: usize>(options: &Options<N>) -> Result<(), InvalidRun> {
    let positive = [
        ("t_end", options.t_end),
        ("output_step", options.output_step),
        ("rtol", options.rtol),
        ("atol", options.atol),
        ("bound", options.bound),
    ];
    for (name, value) in positive {
        if !(value > 0.0 && value.is_finite()) {
            return Err(InvalidRun(format!(
                "Options::{name} must be a positive, finite number, not {value}"
            )));
        }
    }
    if options.output_step > options.t_end {
        return Err(InvalidRun(format!(
            "Options::output_step = {} is longer than the run (t_end = {}): no sample would be \
             recorded after t = 0",
            options.output_step, options.t_end
        )));
    }
    if options.max_steps == 0 {
        return Err(InvalidRun(
            "Options::max_steps must be at least 1: the integrator could take no step".into(),
        ));
    }
    let drift = options.drift;
    if !(drift.zeta >= 0.0
        && drift.zeta.is_finite()
        && drift.omega >= 0.0
        && drift.omega.is_finite())
    {
        return Err(InvalidRun(format!(
            "Options::drift needs a non-negative, finite damping ratio ζ and frequency ω, not {drift:?}"
        )));
    }
    Ok(())
}

/// Checks the actuator limits, the noise and the contact of `options`.
fn check_robot_options<const N: usize>(options: &Options<N>) -> Result<(), InvalidRun> {
    if let Some(limits) = &options.actuator_limits
        && !limits.iter().all(|&l| l >= 0.0 && !l.is_nan())
    {
        return Err(InvalidRun(format!(
            "every actuator limit must be a non-negative number, not {:?}",
            limits.as_slice()
        )));
    }
    let noise = options.noise;
    if ![noise.q, noise.qd, noise.lambda]
        .iter()
        .all(|&sigma| sigma >= 0.0 && sigma.is_finite())
    {
        return Err(InvalidRun(format!(
            "sensor noise standard deviations must be non-negative and finite, not {noise:?}"
        )));
    }
    if let Contact::Compliant(c) = options.contact
        && !(c.stiffness > 0.0
            && c.stiffness.is_finite()
            && c.damping >= 0.0
            && c.damping.is_finite())
    {
        return Err(InvalidRun(format!(
            "a compliant contact needs a positive finite stiffness and a non-negative \
                 finite damping, not {c:?}"
        )));
    }
    Ok(())
}

/// The true plant, the options, the reason the integrator was stopped, if it was, and
/// the last state at which the dynamics could not be evaluated (the integrator only
/// sees NaN rates there, and fails later as "step size underflow").
struct Closed<'a, Pl, const N: usize, const M: usize> {
    plant: &'a Pl,
    options: &'a Options<N>,
    stopped: Option<Divergence>,
    failure: RefCell<Option<Divergence>>,
}

/// Integrates `system` from `t0` to `t1`, recording the state every `dx` (`Some`,
/// interpolated) or at the end of every step (`None`, exact): the outcome and the
/// recorded states.
fn integrate<S: System<f64, State>, const N: usize>(
    options: &Options<N>,
    system: S,
    (t0, t1, dx): (f64, f64, Option<f64>),
    y0: State,
) -> (Result<(), String>, Vec<State>) {
    let mut integrator = Dopri5::from_param(
        system,
        t0,
        t1,
        dx.unwrap_or(t1 - t0),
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
        if dx.is_some() {
            OutputType::Dense
        } else {
            OutputType::Sparse
        },
    );
    let outcome = integrator
        .integrate()
        .map(|_| ())
        .map_err(|e| e.to_string());
    (outcome, integrator.y_out().clone())
}

/// `[q; q'; internal]` as the integrator's state.
type State = ode_solvers::DVector<f64>;

fn split<const N: usize>(y: &State) -> (SVector<f64, N>, SVector<f64, N>, &[f64]) {
    let q = SVector::from_fn(|i, _| y[i]);
    let qd = SVector::from_fn(|i, _| y[N + i]);
    (q, qd, &y.as_slice()[2 * N..])
}

/// `[q; q'; 0…]` with `internal` zeros.
fn initial_state<const N: usize>(
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    internal: usize,
) -> State {
    State::from_iterator(
        2 * N + internal,
        q0.iter()
            .chain(qd0.iter())
            .copied()
            .chain(std::iter::repeat_n(0.0, internal)),
    )
}

/// The readings of a sampled run: seeded Gaussian noise, then a delay line.
struct Sensors<const N: usize, const M: usize> {
    noise: SensorNoise,
    rng: ChaCha8Rng,
    delayed: VecDeque<Reading<N, M>>,
    delay: usize,
}

impl<const N: usize, const M: usize> Sensors<N, M> {
    fn new(noise: SensorNoise, delay: usize) -> Self {
        Self {
            noise,
            rng: ChaCha8Rng::seed_from_u64(noise.seed),
            delayed: VecDeque::with_capacity(delay + 1),
            delay,
        }
    }

    /// Reads the true `(q, q', λ)` now and returns what the controller sees: the
    /// reading `delay` periods ago (the first one until then).
    fn read(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        lambda: &SVector<f64, M>,
    ) -> Reading<N, M> {
        let noise = self.noise;
        let reading = Reading {
            q: q.map(|x| x + noise.q * self.gaussian()),
            qd: qd.map(|x| x + noise.qd * self.gaussian()),
            lambda: lambda.map(|x| x + noise.lambda * self.gaussian()),
        };
        self.delayed.push_back(reading);
        if self.delayed.len() > self.delay + 1 {
            self.delayed.pop_front();
        }
        self.delayed[0]
    }

    fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

/// `u` clipped to `±limits`, and which coordinates were clipped. NaN passes through.
fn saturate<const N: usize>(
    u: &SVector<f64, N>,
    limits: Option<&SVector<f64, N>>,
) -> (SVector<f64, N>, SVector<bool, N>) {
    match limits {
        None => (*u, SVector::from([false; N])),
        Some(limits) => (
            u.zip_map(limits, |x, l| if x.abs() > l { l.copysign(x) } else { x }),
            u.zip_map(limits, |x, l| x.abs() > l),
        ),
    }
}

impl<Pl, const N: usize, const M: usize> Closed<'_, Pl, N, M>
where
    Pl: Plant<f64, N, M>,
{
    fn disturbance(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.options
            .disturbance
            .as_ref()
            .map_or_else(SVector::zeros, |f| f(t, q, qd))
    }

    /// q'' and λ at `t` under `u = u0 + B λ`, for the rigid or the compliant contact;
    /// else what is singular or not finite.
    fn dynamics(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u0: &SVector<f64, N>,
        b: &SMatrix<f64, N, M>,
    ) -> Result<Acceleration<N, M>, String> {
        let f_eq = self.disturbance(t, q, qd);
        let (solved, solve) = match self.options.contact {
            Contact::Rigid => (
                kkt::solve(self.plant, q, qd, u0, b, &f_eq, self.options.drift),
                kkt::Solve::Rigid,
            ),
            Contact::Compliant(c) => (
                kkt::solve_compliant(self.plant, q, qd, u0, b, &f_eq, c),
                kkt::Solve::Compliant,
            ),
        };
        solved.ok_or_else(|| {
            if u0.iter().chain(b.iter()).all(|x| x.is_finite()) {
                let at = format!("at q = {:?}, q' = {:?}", q.as_slice(), qd.as_slice());
                kkt::diagnose(self.plant, q, b, &f_eq, solve, &at)
            } else {
                "the input u is not finite".into()
            }
        })
    }

    /// Keeps `why` as the reason the dynamics failed at `(t, y)`, for the integrator's
    /// error, if `y` is finite: a non-finite trial state only follows from an earlier
    /// failure, which explains it.
    fn failed(&self, t: f64, y: &State, why: String) {
        if y.iter().all(|x| x.is_finite()) {
            *self.failure.borrow_mut() = Some(Divergence { t, reason: why });
        }
    }

    /// q'', λ and u at `t` with the algebraic loop `u = u0 + B λ` solved.
    fn closed_loop<L: Law<N, M>>(
        &self,
        law: &L,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> Result<(Acceleration<N, M>, SVector<f64, N>), String> {
        let (u0, b) = law.affine(t, q, qd, internal);
        let state_finite = q
            .iter()
            .chain(qd.iter())
            .chain(internal)
            .all(|x| x.is_finite());
        if state_finite && !u0.iter().chain(b.iter()).all(|x| x.is_finite()) {
            return Err(law.diagnose(q));
        }
        let acceleration = self.dynamics(t, q, qd, &u0, &b)?;
        Ok((acceleration, u0 + b * acceleration.lambda))
    }

    /// q'' and λ at `t` under a held `u`.
    fn held(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u: &SVector<f64, N>,
    ) -> Result<Acceleration<N, M>, String> {
        self.dynamics(t, q, qd, u, &SMatrix::zeros())
    }

    /// The sample at `t`, if every number is finite and q, q' within the bound.
    fn sample(
        &self,
        t: f64,
        state: (SVector<f64, N>, SVector<f64, N>),
        signals: Signals<N, M>,
    ) -> Option<Sample<N, M>> {
        let (q, qd) = state;
        let bound = self.options.bound;
        let valid = q
            .iter()
            .chain(qd.iter())
            .all(|x| x.is_finite() && x.abs() <= bound)
            && signals
                .lambda
                .iter()
                .chain(signals.lambda_measured.iter())
                .chain(signals.u.iter())
                .chain(signals.u_commanded.iter())
                .all(|x| x.is_finite());
        valid.then(|| Sample {
            t,
            q,
            qd,
            lambda: signals.lambda,
            lambda_measured: signals.lambda_measured,
            u: signals.u,
            u_commanded: signals.u_commanded,
            drift_position: self.plant.constraint(&q).amax(),
            drift_velocity: (self.plant.jacobian(&q) * qd).amax(),
        })
    }

    fn continuous<L: Law<N, M>>(
        mut self,
        law: &L,
        q0: &SVector<f64, N>,
        qd0: &SVector<f64, N>,
    ) -> Run<N, M> {
        let y0 = initial_state(q0, qd0, law.internal_len());
        let options = self.options;
        // One output step past the end: ode_solvers interpolates its last dense output
        // point from the wrong step (a compliant contact's φ there was off by 60 %), so
        // the end is taken as an interior point.
        let outputs = (options.t_end / options.output_step).round() as usize + 1;
        let span = (
            0.0,
            options.t_end + options.output_step,
            Some(options.output_step),
        );
        let (outcome, states) = integrate(
            options,
            ContinuousSystem {
                closed: &mut self,
                law,
            },
            span,
            y0,
        );
        let mut run = Run {
            samples: Vec::with_capacity(outputs),
            divergence: None,
            saturated: SVector::zeros(),
        };
        for (k, y) in states.iter().enumerate().take(outputs) {
            // The integrator's grid accumulates rounding; the k-th output is at k·dx.
            let t = (k as f64 * options.output_step).min(options.t_end);
            let (q, qd, internal) = split::<N>(y);
            let sample = self
                .closed_loop(law, t, &q, &qd, internal)
                .and_then(|(a, u)| {
                    let signals = Signals {
                        lambda: a.lambda,
                        lambda_measured: a.lambda,
                        u,
                        u_commanded: u,
                    };
                    self.sample(t, (q, qd), signals)
                        .ok_or_else(|| "the state left the bound or became non-finite".into())
                });
            match sample {
                Ok(sample) => run.samples.push(sample),
                Err(reason) => {
                    run.divergence = Some(Divergence { t, reason });
                    return run;
                }
            }
        }
        run.divergence = match (outcome, self.stopped.take()) {
            // Whatever happened past the end does not count.
            _ if run.samples.len() == outputs => None,
            (_, Some(stopped)) => Some(stopped),
            (Err(reason), None) => Some(self.failure.take().unwrap_or_else(|| Divergence {
                t: run.last_good().map_or(0.0, |s| s.t),
                reason,
            })),
            (Ok(_), None) => None,
        };
        run
    }

    /// The digital loop: at every `t = k · period` read the sensors, step the
    /// controller, clip and hold its input for one period; record every
    /// `per_output`-th instant. `before` is the input held before t = 0.
    fn sampled<S: SampledLaw<N, M>>(
        mut self,
        controller: &mut S,
        before: SVector<f64, N>,
        q0: &SVector<f64, N>,
        qd0: &SVector<f64, N>,
        period: f64,
        per_output: usize,
    ) -> Run<N, M> {
        let options = self.options;
        let periods = (options.t_end / period).round() as usize;
        let mut run = Run {
            samples: Vec::with_capacity(periods / per_output + 1),
            divergence: None,
            saturated: SVector::zeros(),
        };
        let mut sensors = Sensors::new(options.noise, options.delay);
        let mut y = initial_state(q0, qd0, 0);
        let mut applied = before;
        let mut mean_force = None;
        for k in 0..=periods {
            let t = k as f64 * period;
            let (q, qd, _) = split::<N>(&y);
            let stop = |reason: &str| Divergence {
                t,
                reason: reason.into(),
            };
            // The force now, under the input held over the last period.
            let before = match self.held(t, &q, &qd, &applied) {
                Ok(before) => before,
                Err(why) => {
                    run.divergence = Some(stop(&why));
                    return run;
                }
            };
            let sensed = match (options.force_sensor, mean_force) {
                (ForceSensor::PeriodMean, Some(mean)) => mean,
                _ => before.lambda,
            };
            let reading = sensors.read(&q, &qd, &sensed);
            let commanded = match controller.try_step(t, &reading) {
                Ok(commanded) => commanded,
                Err(refused) => {
                    run.divergence = Some(stop(&format!("the law refused the step: {refused}")));
                    return run;
                }
            };
            let (clipped, saturated) = saturate(&commanded, options.actuator_limits.as_ref());
            applied = clipped;
            if k < periods {
                run.saturated += saturated.map(|s| if s { period } else { 0.0 });
            }
            if !applied.iter().all(|x| x.is_finite()) {
                run.divergence = Some(stop("the law returned a non-finite input"));
                return run;
            }
            if k % per_output == 0 {
                let after = match self.held(t, &q, &qd, &applied) {
                    Ok(after) => after,
                    Err(why) => {
                        run.divergence = Some(stop(&why));
                        return run;
                    }
                };
                let signals = Signals {
                    lambda: after.lambda,
                    lambda_measured: reading.lambda,
                    u: applied,
                    u_commanded: commanded,
                };
                match self.sample(t, (q, qd), signals) {
                    Some(sample) => run.samples.push(sample),
                    None => {
                        run.divergence =
                            Some(stop("the state left the bound or became non-finite"));
                        return run;
                    }
                }
            }
            if k == periods {
                break;
            }
            let hold = HeldSystem {
                closed: &mut self,
                u: applied,
            };
            // [q; q'; ∫λ dt over the period].
            let start = State::from_iterator(
                2 * N + M,
                y.iter()
                    .take(2 * N)
                    .copied()
                    .chain(std::iter::repeat_n(0.0, M)),
            );
            let (outcome, states) = integrate(options, hold, (t, t + period, None), start);
            match (outcome, states.last(), self.stopped.take()) {
                (Ok(()), Some(end), None) => {
                    mean_force = Some(SVector::from_fn(|i, _| end[2 * N + i] / period));
                    y = end.clone();
                }
                (outcome, _, stopped) => {
                    let failure = self.failure.take();
                    run.divergence = Some(stopped.or(failure).unwrap_or_else(|| Divergence {
                        t,
                        reason: outcome.err().unwrap_or_else(|| "no output".into()),
                    }));
                    return run;
                }
            }
        }
        run
    }

    /// Stops the integrator when the state is no longer finite or within the bound. A
    /// step was accepted, so a failure of the dynamics at a rejected trial state before
    /// it no longer explains anything.
    fn check(&mut self, t: f64, y: &State) -> bool {
        self.failure.get_mut().take();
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

/// The signals recorded beside the state.
struct Signals<const N: usize, const M: usize> {
    lambda: SVector<f64, M>,
    lambda_measured: SVector<f64, M>,
    u: SVector<f64, N>,
    u_commanded: SVector<f64, N>,
}

/// The continuous closed loop as an ODE.
struct ContinuousSystem<'s, 'a, Pl, L, const N: usize, const M: usize> {
    closed: &'s mut Closed<'a, Pl, N, M>,
    law: &'s L,
}

impl<Pl, L, const N: usize, const M: usize> System<f64, State>
    for ContinuousSystem<'_, '_, Pl, L, N, M>
where
    Pl: Plant<f64, N, M>,
    L: Law<N, M>,
{
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        let (q, qd, internal) = split::<N>(y);
        let acceleration = match self.closed.closed_loop(self.law, t, &q, &qd, internal) {
            Ok((acceleration, _)) => acceleration,
            Err(why) => {
                self.closed.failed(t, y, why);
                dy.fill(f64::NAN);
                return;
            }
        };
        for i in 0..N {
            dy[i] = qd[i];
            dy[N + i] = acceleration.qdd[i];
        }
        self.law
            .internal_rates(t, &q, &qd, &mut dy.as_mut_slice()[2 * N..]);
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        self.closed.check(t, y)
    }
}

/// The plant under a held input for one control period; its state is `[q; q'; ∫λ dt]`.
struct HeldSystem<'s, 'a, Pl, const N: usize, const M: usize> {
    closed: &'s mut Closed<'a, Pl, N, M>,
    u: SVector<f64, N>,
}

impl<Pl, const N: usize, const M: usize> System<f64, State> for HeldSystem<'_, '_, Pl, N, M>
where
    Pl: Plant<f64, N, M>,
{
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        let (q, qd, _) = split::<N>(y);
        let acceleration = match self.closed.held(t, &q, &qd, &self.u) {
            Ok(acceleration) => acceleration,
            Err(why) => {
                self.closed.failed(t, y, why);
                dy.fill(f64::NAN);
                return;
            }
        };
        for i in 0..N {
            dy[i] = qd[i];
            dy[N + i] = acceleration.qdd[i];
        }
        for i in 0..M {
            dy[2 * N + i] = acceleration.lambda[i];
        }
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        self.closed.check(t, y)
    }
}
