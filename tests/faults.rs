//! Faults in the generated laws, the controllers and the simulator: non-finite in,
//! non-finite out (NaN and ±∞ injected into each input of each law in turn), a refused
//! step that leaves the controller as it was, and the simulator's named failures.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use proptest::prelude::*;
use vsc::nalgebra::{Matrix1, SMatrix, SVector, Vector1, Vector2};
use vsc::sim::{Compliance, Contact, Mode, NsVscLaw, OpenLoop, Options, TVscLaw, simulate};
use vsc::{
    Ctc, CtcGains, ForceFilter, ModelErrorBounds, NsVsc, NsVscGains, PaperTrajectory,
    ReferenceSample, StepError, Surface, TVsc, TVscController, TVscGains, Trajectory,
};

/// A law of the paper's plant as a function of its inputs, flattened; the result's
/// entries, flattened.
type Law = fn(&PaperPlant, &[f64]) -> Vec<f64>;

fn vector<const L: usize>(x: &[f64]) -> SVector<f64, L> {
    SVector::from_column_slice(&x[..L])
}

/// q, q', λ, the free reference (x2d, x2d', x2d'', λ_d), then the rest.
fn transformed_inputs(
    x: &[f64],
) -> (
    Vector2<f64>,
    Vector2<f64>,
    Vector1<f64>,
    ReferenceSample<f64, 1, 1>,
) {
    (
        vector(&x[0..]),
        vector(&x[2..]),
        vector(&x[4..]),
        ReferenceSample {
            position: vector(&x[5..]),
            velocity: vector(&x[6..]),
            acceleration: vector(&x[7..]),
            force: vector(&x[8..]),
        },
    )
}

/// ... then ∫e, C, ε1, ε2, Ŵ, G_f (15 inputs).
fn t_vsc_gains(x: &[f64], surface: Surface) -> (Vector1<f64>, TVscGains<f64, 1, 1>) {
    (
        vector(&x[9..]),
        TVscGains {
            c: vector(&x[10..]),
            epsilon1: x[11],
            epsilon2: x[12],
            w_hat: vector(&x[13..]),
            g_f: Matrix1::new(x[14]),
            surface,
        },
    )
}

/// T-VSC and its force sensitivity with the `surface`.
fn t_vsc(plant: &PaperPlant, x: &[f64], surface: Surface) -> Vec<f64> {
    let (q, qd, lambda, reference) = transformed_inputs(x);
    let (integral, gains) = t_vsc_gains(x, surface);
    let mut out = plant
        .t_vsc(&q, &qd, &lambda, &reference, &integral, &gains)
        .as_slice()
        .to_vec();
    out.extend(
        plant
            .t_vsc_force_sensitivity(&q, &qd, &lambda, &reference, &integral, &gains)
            .iter(),
    );
    out
}

fn t_vsc_proportional(plant: &PaperPlant, x: &[f64]) -> Vec<f64> {
    t_vsc(plant, x, Surface::Proportional)
}

fn t_vsc_integral(plant: &PaperPlant, x: &[f64]) -> Vec<f64> {
    t_vsc(plant, x, Surface::Integral)
}

/// ... then G_v, G_d, G_f (12 inputs).
fn ctc(plant: &PaperPlant, x: &[f64]) -> Vec<f64> {
    let (q, qd, lambda, reference) = transformed_inputs(x);
    let gains = CtcGains {
        g_v: vector(&x[9..]),
        g_d: vector(&x[10..]),
        g_f: Matrix1::new(x[11]),
    };
    let mut out = plant
        .ctc(&q, &qd, &lambda, &reference, &gains)
        .as_slice()
        .to_vec();
    out.extend(
        plant
            .ctc_force_sensitivity(&q, &qd, &lambda, &reference, &gains)
            .iter(),
    );
    out
}

/// q, q', the joint reference (q_d, q_d', q_d''; λ_d is not an input of Theorem 1),
/// C, ε1, ε2, M̂, N̂, Ĥ (24 inputs).
fn ns_vsc(plant: &PaperPlant, x: &[f64]) -> Vec<f64> {
    let reference = ReferenceSample {
        position: vector(&x[4..]),
        velocity: vector(&x[6..]),
        acceleration: vector(&x[8..]),
        force: Vector1::new(3.0),
    };
    let gains = NsVscGains {
        c: vector(&x[10..]),
        epsilon1: x[12],
        epsilon2: x[13],
        m_hat: SMatrix::from_column_slice(&x[14..18]),
        n_hat: SMatrix::from_column_slice(&x[18..22]),
        h_hat: vector(&x[22..]),
    };
    plant
        .ns_vsc(&vector(&x[0..]), &vector(&x[2..]), &reference, &gains)
        .as_slice()
        .to_vec()
}

/// A state on the paper's manifold, a force, the reference at `t` and the Example's
/// gains, as the inputs of each law.
fn inputs(x2: f64, x2_dot: f64, lambda: f64, t: f64, integral: f64) -> [Vec<f64>; 3] {
    let (q, qd) = ([x2 * x2, x2], [2.0 * x2 * x2_dot, x2_dot]);
    let free: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(t);
    let joint: ReferenceSample<f64, 2, 1> = PaperTrajectory.sample(t);
    let state = [q[0], q[1], qd[0], qd[1], lambda];
    let reference = [
        free.position[0],
        free.velocity[0],
        free.acceleration[0],
        free.force[0],
    ];
    let t_vsc = [
        &state[..],
        &reference,
        &[integral, 5.0, 0.01, 1.0, 16.0, 100.0],
    ]
    .concat();
    let ctc = [&state[..], &reference, &[8.0, 32.0, 100.0]].concat();
    let ns_vsc = [
        &[q[0], q[1], qd[0], qd[1]][..],
        joint.position.as_slice(),
        joint.velocity.as_slice(),
        joint.acceleration.as_slice(),
        &[5.0, 5.0, 0.01, 1.0],
        &[0.5; 8],
        &[2.0, 2.0],
    ]
    .concat();
    [t_vsc, ctc, ns_vsc]
}

const BAD: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every law, every input in turn, NaN, +∞ and −∞: every entry of the result is
    /// non-finite (through the arithmetic, or through the taint where the arithmetic
    /// could lose it); with every input finite, every entry is finite.
    #[test]
    fn each_non_finite_input_of_each_law_gives_a_non_finite_result(
        x2 in -1.0..1.0_f64,
        x2_dot in -1.0..1.0_f64,
        lambda in 0.0..6.0_f64,
        t in 0.0..4.0_f64,
        integral in -1.0..1.0_f64,
    ) {
        let plant = PaperPlant::default();
        let [t_vsc_inputs, ctc_inputs, ns_vsc_inputs] = inputs(x2, x2_dot, lambda, t, integral);
        let laws: [(&str, Law, &Vec<f64>); 4] = [
            ("t_vsc, proportional", t_vsc_proportional, &t_vsc_inputs),
            ("t_vsc, integral", t_vsc_integral, &t_vsc_inputs),
            ("ctc", ctc, &ctc_inputs),
            ("ns_vsc", ns_vsc, &ns_vsc_inputs),
        ];
        for (name, law, good) in laws {
            let u = law(&plant, good);
            prop_assert!(u.iter().all(|x| x.is_finite()), "{name}: {u:?} at finite inputs");
            for index in 0..good.len() {
                for bad in BAD {
                    let mut x = good.clone();
                    x[index] = bad;
                    let u = law(&plant, &x);
                    prop_assert!(
                        u.iter().all(|x| !x.is_finite()),
                        "{name}: input {index} = {bad} gave the finite {u:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_nan_boundary_layer_is_not_the_sgn_law() {
    let plant = PaperPlant::default();
    let [t_vsc_inputs, _, ns_vsc_inputs] = inputs(-0.9, 0.5, 3.0, 0.1, 0.0);
    let mut x = t_vsc_inputs;
    (x[11], x[12]) = (f64::NAN, f64::NAN);
    assert!(
        t_vsc_proportional(&plant, &x)[..2]
            .iter()
            .all(|u| u.is_nan())
    );
    let mut x = ns_vsc_inputs;
    (x[12], x[13]) = (f64::NAN, f64::NAN);
    assert!(ns_vsc(&plant, &x).iter().all(|u| u.is_nan()));
}

/// The case: one NaN measurement no longer leaves the integral NaN and u
/// finite, wrong and saturated at −Ŵ for ever after; the next steps are those of a
/// controller that never saw it.
#[test]
fn one_nan_measurement_does_not_spoil_the_steps_after_it() {
    let gains = TVscGains {
        surface: Surface::Integral,
        ..TVscGains::paper_example()
    };
    let mut seen = TVscController::new(PaperPlant::default(), gains, 1e-3).unwrap();
    let mut clean = seen;
    let lambda = Vector1::new(3.0);
    for k in 0..20 {
        let t = f64::from(k) * 1e-3;
        let x2 = -1.0 + 0.4 * t;
        let (q, qd) = (Vector2::new(x2 * x2, x2), Vector2::new(2.0 * x2 * 0.4, 0.4));
        let reference = PaperTrajectory.sample(t);
        if k == 5 {
            let bad = Vector2::new(f64::NAN, x2);
            let error = seen.try_step(&bad, &qd, &lambda, &reference).unwrap_err();
            assert!(
                matches!(error, StepError::NonFinite { index: 0, .. }),
                "{error}"
            );
            assert!(
                seen.step(&bad, &qd, &lambda, &reference)
                    .iter()
                    .all(|u| u.is_nan())
            );
            assert_eq!(seen.integral, clean.integral);
        }
        let u = seen.try_step(&q, &qd, &lambda, &reference).unwrap();
        assert_eq!(u, clean.step(&q, &qd, &lambda, &reference), "step {k}");
        assert!(u.iter().all(|u| u.is_finite()));
    }
}

#[test]
fn a_law_that_overflows_at_finite_readings_is_refused_as_singular() {
    let mut controller =
        TVscController::new(PaperPlant::default(), TVscGains::paper_example(), 1e-3).unwrap();
    let (q, qd) = (Vector2::new(1e200, 1e100), Vector2::new(0.0, 1e100));
    let error = controller
        .try_step(&q, &qd, &Vector1::new(3.0), &PaperTrajectory.sample(0.0))
        .unwrap_err();
    assert!(matches!(error, StepError::Singular { .. }), "{error}");
    assert_eq!(controller.integral, Vector1::zeros());
    assert!(controller.force_loop().filtered().is_none());
}

// -----------------------------------------------------------------------------
// The simulator.
// -----------------------------------------------------------------------------

fn paper_start() -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(1.0, -1.0), Vector2::new(-1.0, 0.5))
}

fn vsc_law() -> TVscLaw<PaperPlant, PaperTrajectory, 1, 1> {
    TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    }
}

fn short() -> Options<2> {
    Options {
        t_end: 1.0,
        ..Options::default()
    }
}

#[test]
fn a_singular_true_inertia_is_named_not_a_step_size_underflow() {
    let (q0, qd0) = paper_start();
    let law = OpenLoop(|_t: f64| Vector2::zeros());
    // Massless: the KKT matrix [M, −Jᵀ; J, 0] is singular.
    let massless = PaperPlant {
        alpha: 0.0,
        beta: 0.0,
        ..PaperPlant::default()
    };
    let run = simulate(&massless, &law, &q0, &qd0, &short()).unwrap();
    let divergence = run
        .divergence
        .expect("the KKT matrix is singular everywhere");
    assert_eq!(divergence.t, 0.0);
    assert!(
        divergence.reason.starts_with(
            "the plant's inertia M(q) is singular at q = [1.0, -1.0], q' = [-1.0, 0.5], and the \
             constraint does not make up for it"
        ),
        "{divergence}"
    );
    let sampled = Options {
        mode: Mode::Sampled { rate: 1000.0 },
        ..short()
    };
    let error = simulate(&massless, &law, &q0, &qd0, &sampled).unwrap_err();
    assert!(
        error
            .0
            .starts_with("at the initial state, the plant's inertia M(q) is singular"),
        "{error}"
    );
    // q1 massless: the rigid contact carries it (M is positive on the tangent space),
    // a compliant one cannot.
    let light = PaperPlant {
        alpha: 0.0,
        ..PaperPlant::default()
    };
    let compliant = Options {
        contact: Contact::Compliant(Compliance {
            stiffness: 1e4,
            damping: 100.0,
        }),
        ..short()
    };
    let run = simulate(&light, &law, &q0, &qd0, &compliant).unwrap();
    let divergence = run.divergence.expect("a compliant contact needs M⁻¹");
    assert!(
        divergence
            .reason
            .starts_with("the plant's inertia M(q) is singular at q = [1.0, -1.0]"),
        "{divergence}"
    );
}

#[test]
fn a_singular_nominal_model_of_the_law_is_named() {
    let (q0, qd0) = paper_start();
    let gains = NsVscGains {
        c: Vector2::repeat(5.0),
        epsilon1: 0.01,
        epsilon2: 1.0,
        m_hat: SMatrix::repeat(0.5),
        n_hat: SMatrix::repeat(0.5),
        h_hat: Vector2::repeat(2.0),
    };
    let law = NsVscLaw {
        plant: PaperPlant {
            alpha: 0.0,
            ..PaperPlant::default()
        },
        gains,
        trajectory: PaperTrajectory,
    };
    let run = simulate(&PaperPlant::default(), &law, &q0, &qd0, &short()).unwrap();
    let divergence = run.divergence.expect("the law's model is singular");
    assert!(
        divergence
            .reason
            .starts_with("the law's nominal model: the plant's inertia M(q) is singular"),
        "{divergence}"
    );
}

#[test]
fn a_failure_later_in_the_run_is_named_with_its_time() {
    let (q0, qd0) = paper_start();
    let options = Options {
        disturbance: Some(Box::new(|t, _q, _qd| {
            Vector2::repeat(if t < 0.5 { 0.0 } else { f64::NAN })
        })),
        ..short()
    };
    let run = simulate(&PaperPlant::default(), &vsc_law(), &q0, &qd0, &options).unwrap();
    let divergence = run.divergence.expect("the disturbance is NaN from t = 0.5");
    assert!(
        divergence
            .reason
            .starts_with("the disturbance F_eq is not finite"),
        "{divergence}"
    );
    assert!((0.49..0.51).contains(&divergence.t), "{divergence}");
}

#[test]
fn invalid_options_are_invalid_runs_before_integration() {
    let (q0, qd0) = paper_start();
    let cases: Vec<(&str, Options<2>)> = vec![
        (
            "Options::rtol must be a positive, finite number, not NaN",
            Options {
                rtol: f64::NAN,
                ..short()
            },
        ),
        (
            "Options::atol must be a positive, finite number, not NaN",
            Options {
                atol: f64::NAN,
                ..short()
            },
        ),
        (
            "Options::rtol must be a positive, finite number, not 0",
            Options {
                rtol: 0.0,
                ..short()
            },
        ),
        (
            "Options::t_end must be a positive, finite number, not inf",
            Options {
                t_end: f64::INFINITY,
                ..short()
            },
        ),
        (
            "Options::output_step must be a positive, finite number, not -0.001",
            Options {
                output_step: -1e-3,
                ..short()
            },
        ),
        (
            "Options::bound must be a positive, finite number, not NaN",
            Options {
                bound: f64::NAN,
                ..short()
            },
        ),
        (
            "Options::output_step = 2 is longer than the run",
            Options {
                output_step: 2.0,
                ..short()
            },
        ),
        (
            "Options::max_steps must be at least 1",
            Options {
                max_steps: 0,
                ..short()
            },
        ),
        (
            "Options::drift needs a non-negative, finite damping ratio",
            Options {
                drift: vsc::sim::Baumgarte {
                    zeta: f64::NAN,
                    omega: 20.0,
                },
                ..short()
            },
        ),
        (
            "every actuator limit must be a non-negative number",
            Options {
                actuator_limits: Some(Vector2::new(f64::NAN, 1.0)),
                mode: Mode::Sampled { rate: 1000.0 },
                ..short()
            },
        ),
    ];
    for (expected, options) in cases {
        let error = simulate(&PaperPlant::default(), &vsc_law(), &q0, &qd0, &options).unwrap_err();
        assert!(error.0.starts_with(expected), "{expected}: {error}");
    }
}

#[test]
fn invalid_gains_are_invalid_runs_in_either_mode() {
    let (q0, qd0) = paper_start();
    let law = TVscLaw {
        gains: TVscGains {
            epsilon2: 6.0,
            ..TVscGains::paper_example()
        },
        ..vsc_law()
    };
    for mode in [Mode::Continuous, Mode::Sampled { rate: 1000.0 }] {
        let options = Options { mode, ..short() };
        let error = simulate(&PaperPlant::default(), &law, &q0, &qd0, &options).unwrap_err();
        assert!(
            error
                .0
                .starts_with("the law's gains are invalid: the boundary layer growth ε2 = 6"),
            "{error}"
        );
    }
}

vsc::plant! {
    /// The paper's plant with a chart that folds at q2 = ±1: X2 = q2 − q2³/3 has
    /// ∂X2/∂q2 = 1 − q2² = 0 there, so D = [1, −2 q2; 0, 1 − q2²] is singular.
    pub struct FoldedChart {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2 - q2.powi(3) / 3.0],
    }
}

#[test]
fn a_singular_chart_of_the_law_is_named() {
    // q2 = −1: on the constraint and at the fold of the law's chart.
    let (q0, qd0) = (Vector2::new(1.0, -1.0), Vector2::new(0.0, 0.0));
    let law = TVscLaw {
        plant: FoldedChart::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    };
    let run = simulate(&PaperPlant::default(), &law, &q0, &qd0, &short()).unwrap();
    let divergence = run
        .divergence
        .expect("the law's chart is singular at the start");
    assert!(
        divergence
            .reason
            .starts_with("the law's chart D = ∂X/∂q is singular at q = [1.0, -1.0]"),
        "{divergence}"
    );
}

/// The paper's reference until 0.5 s, then a NaN position: a trajectory that breaks.
#[derive(Clone, Copy)]
struct BrokenAfterHalfASecond;

impl Trajectory<f64, 1, 1> for BrokenAfterHalfASecond {
    fn sample(&self, t: f64) -> ReferenceSample<f64, 1, 1> {
        let mut sample: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(t);
        if t >= 0.5 {
            sample.position[0] = f64::NAN;
        }
        sample
    }
}

#[test]
fn a_sampled_law_that_refuses_its_step_is_named_with_the_reason() {
    let (q0, qd0) = paper_start();
    let law = TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: BrokenAfterHalfASecond,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    };
    let sampled = Options {
        mode: Mode::Sampled { rate: 1000.0 },
        ..short()
    };
    let run = simulate(&PaperPlant::default(), &law, &q0, &qd0, &sampled).unwrap();
    let divergence = run.divergence.expect("the law refuses the step at 0.5 s");
    assert!((divergence.t - 0.5).abs() < 1e-9, "{divergence}");
    assert!(
        divergence
            .reason
            .starts_with("the law refused the step: the reference position[0] = NaN"),
        "{divergence}"
    );
}
