//! The controllers' steps under non-finite inputs: NaN and ±∞ injected into each
//! reading, each reference entry and the integral state in turn are refused with
//! [`StepError`] naming the input, the state stays as it was, `step` returns NaN, and
//! the next good step is the step of a controller that never saw the bad one.

use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

use super::super::Reference;
use super::super::tests::Paper;
use crate::{
    CtcController, CtcGains, NsVscController, NsVscGains, PaperTrajectory, ReferenceSample, Signal,
    StepError, Surface, TVscController, TVscGains, Trajectory,
};

const PLANT: Paper = Paper {
    alpha: 1.2,
    beta: 0.9,
    gamma: 1.1,
};

/// One step's inputs: q, q', λ and the free and joint references.
#[derive(Clone, Copy, Debug)]
struct Inputs {
    q: SVector<f64, 2>,
    qd: SVector<f64, 2>,
    lambda: SVector<f64, 1>,
    free: ReferenceSample<f64, 1, 1>,
    joint: ReferenceSample<f64, 2, 1>,
}

fn inputs(x2: f64, x2_dot: f64, lambda: f64, t: f64) -> Inputs {
    Inputs {
        q: SVector::from([x2 * x2, x2]),
        qd: SVector::from([2.0 * x2 * x2_dot, x2_dot]),
        lambda: SVector::from([lambda]),
        free: PaperTrajectory.sample(t),
        joint: PaperTrajectory.sample(t),
    }
}

/// Every entry of the inputs a step reads, as (signal, index, which reference).
const ENTRIES: [(Signal, usize); 12] = [
    (Signal::Q, 0),
    (Signal::Q, 1),
    (Signal::Qd, 0),
    (Signal::Qd, 1),
    (Signal::Lambda, 0),
    (Signal::ReferencePosition, 0),
    (Signal::ReferenceVelocity, 0),
    (Signal::ReferenceAcceleration, 0),
    (Signal::ReferenceForce, 0),
    // The joint reference's second entries (NS-VSC only).
    (Signal::ReferencePosition, 1),
    (Signal::ReferenceVelocity, 1),
    (Signal::ReferenceAcceleration, 1),
];

/// `inputs` with `value` at the entry `(signal, index)`; `joint` picks which
/// reference the reference entries are injected into.
fn inject(mut inputs: Inputs, (signal, index): (Signal, usize), value: f64, joint: bool) -> Inputs {
    let joint_entry = |index: usize| joint || index > 0;
    let reference = |sample: &mut ReferenceSample<f64, 1, 1>,
                     joint: &mut ReferenceSample<f64, 2, 1>| {
        match signal {
            Signal::ReferencePosition if joint_entry(index) => joint.position[index] = value,
            Signal::ReferenceVelocity if joint_entry(index) => joint.velocity[index] = value,
            Signal::ReferenceAcceleration if joint_entry(index) => {
                joint.acceleration[index] = value
            }
            Signal::ReferencePosition => sample.position[index] = value,
            Signal::ReferenceVelocity => sample.velocity[index] = value,
            Signal::ReferenceAcceleration => sample.acceleration[index] = value,
            Signal::ReferenceForce => {
                sample.force[index] = value;
                joint.force[index] = value;
            }
            _ => {}
        }
    };
    match signal {
        Signal::Q => inputs.q[index] = value,
        Signal::Qd => inputs.qd[index] = value,
        Signal::Lambda => inputs.lambda[index] = value,
        _ => reference(&mut inputs.free, &mut inputs.joint),
    }
    inputs
}

/// The input a step refused, with its value's bits (NaN compares equal to itself).
fn refused(error: StepError) -> (Signal, usize, u64) {
    match error {
        StepError::NonFinite {
            signal,
            index,
            value,
        } => (signal, index, value.to_bits()),
        StepError::Singular { .. } => panic!("refused as singular: {error}"),
    }
}

fn all_nan<const N: usize>(u: &SVector<f64, N>) -> bool {
    u.iter().all(|x| x.is_nan())
}

fn t_vsc(surface: Surface) -> TVscController<Reference<'static, Paper>, f64, 1, 1> {
    let gains = TVscGains {
        surface,
        ..TVscGains::paper_example()
    };
    TVscController::new(Reference(&PLANT), gains, 1e-3).unwrap()
}

fn ctc() -> CtcController<Reference<'static, Paper>, f64, 1, 1> {
    CtcController::new(Reference(&PLANT), CtcGains::paper_example(), 1e-3).unwrap()
}

fn ns_vsc() -> NsVscController<Reference<'static, Paper>, f64, 2> {
    let gains = NsVscGains {
        c: SVector::from([5.0, 5.0]),
        epsilon1: 0.01,
        epsilon2: 1.0,
        m_hat: SMatrix::repeat(0.5),
        n_hat: SMatrix::repeat(0.5),
        h_hat: SVector::repeat(2.0),
    };
    NsVscController::new(Reference(&PLANT), gains).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// T-VSC (both surfaces) and CTC: each reading and reference entry in turn.
    #[test]
    fn transformed_steps_refuse_each_non_finite_input_and_keep_their_state(
        x2 in -1.0..1.0_f64,
        x2_dot in -1.0..1.0_f64,
        lambda in 0.0..6.0_f64,
        t in 0.0..4.0_f64,
        bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ) {
        let good = inputs(x2, x2_dot, lambda, t);
        let later = inputs(0.9 * x2, x2_dot, lambda + 0.1, t + 1e-3);
        for entry in ENTRIES.into_iter().filter(|&(s, i)| i == 0 || s == Signal::Q || s == Signal::Qd) {
            let bad_inputs = inject(good, entry, bad, false);
            for surface in [Surface::Proportional, Surface::Integral] {
                let mut controller = t_vsc(surface);
                controller.try_step(&good.q, &good.qd, &good.lambda, &good.free).unwrap();
                let before = controller;
                let state = |c: &TVscController<_, f64, 1, 1>| (*c.force_loop(), c.integral);
                let error = controller
                    .try_step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.lambda, &bad_inputs.free)
                    .unwrap_err();
                prop_assert_eq!(refused(error).0, entry.0, "{}", error);
                prop_assert_eq!(refused(error).1, entry.1, "{}", error);
                prop_assert!(state(&controller) == state(&before), "{entry:?}: the state changed");
                let u = controller.step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.lambda, &bad_inputs.free);
                prop_assert!(all_nan(&u), "{entry:?}: step gave {u}");
                prop_assert!(state(&controller) == state(&before), "{entry:?}: step changed the state");
                // The next good step is the step of the controller that never saw it.
                let mut clean = before;
                prop_assert_eq!(
                    controller.step(&later.q, &later.qd, &later.lambda, &later.free),
                    clean.step(&later.q, &later.qd, &later.lambda, &later.free)
                );
            }
            let mut controller = ctc();
            controller.try_step(&good.q, &good.qd, &good.lambda, &good.free).unwrap();
            let before = controller;
            let error = controller
                .try_step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.lambda, &bad_inputs.free)
                .unwrap_err();
            prop_assert_eq!(refused(error).0, entry.0, "{}", error);
            prop_assert!(controller.force_loop() == before.force_loop(), "{entry:?}: the state changed");
            prop_assert!(all_nan(&controller.step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.lambda, &bad_inputs.free)));
        }
    }

    /// NS-VSC: each reading and joint reference entry in turn.
    #[test]
    fn ns_vsc_steps_refuse_each_non_finite_input(
        x2 in -1.0..1.0_f64,
        x2_dot in -1.0..1.0_f64,
        t in 0.0..4.0_f64,
        bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ) {
        let good = inputs(x2, x2_dot, 3.0, t);
        for entry in ENTRIES.into_iter().filter(|&(s, _)| s != Signal::Lambda) {
            let bad_inputs = inject(good, entry, bad, true);
            let mut controller = ns_vsc();
            let error = controller.try_step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.joint).unwrap_err();
            prop_assert_eq!(refused(error), (entry.0, entry.1, bad.to_bits()), "{}", error);
            prop_assert!(all_nan(&controller.step(&bad_inputs.q, &bad_inputs.qd, &bad_inputs.joint)));
            prop_assert!(controller.try_step(&good.q, &good.qd, &good.joint).is_ok());
        }
    }
}

#[test]
fn a_non_finite_integral_is_refused_and_the_step_after_a_reset_is_good() {
    let good = inputs(-0.9, 0.5, 3.0, 0.1);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut controller = t_vsc(Surface::Integral);
        controller.integral[0] = bad;
        let before = controller;
        let error = controller
            .try_step(&good.q, &good.qd, &good.lambda, &good.free)
            .unwrap_err();
        assert_eq!(refused(error), (Signal::Integral, 0, bad.to_bits()));
        assert!(
            error
                .to_string()
                .contains("reset the controller's `integral` to a finite value"),
            "{error}"
        );
        assert!(all_nan(&controller.step(
            &good.q,
            &good.qd,
            &good.lambda,
            &good.free
        )));
        assert!(
            controller.force_loop() == before.force_loop()
                && controller.integral[0].to_bits() == bad.to_bits()
        );
        controller.integral[0] = 0.0;
        assert!(
            controller
                .try_step(&good.q, &good.qd, &good.lambda, &good.free)
                .is_ok()
        );
    }
}

#[test]
fn a_refused_reading_says_what_and_how_to_fix_it() {
    let mut controller = t_vsc(Surface::Proportional);
    let good = inputs(-0.9, 0.5, 3.0, 0.1);
    let bad = inject(good, (Signal::Qd, 1), f64::NAN, false);
    let message = controller
        .try_step(&bad.q, &bad.qd, &bad.lambda, &bad.free)
        .unwrap_err()
        .to_string();
    assert_eq!(
        message,
        "the reading q'[1] = NaN is not finite, so the step was refused and the controller's \
         state left as it was: check the sensor, and hold the last input or stop the robot"
    );
}
