//! The paper's Example (Section IV) in continuous mode: with the true parameters
//! α = β = γ = 2 the computed torque controller loses tracking while the variable
//! structure controller tracks with a force error within 0.2; at the nominal
//! parameters both track.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use vsc::nalgebra::Vector2;
use vsc::sim::{CtcLaw, Law, Options, Run, TVscLaw, simulate};
use vsc::{CtcGains, ForceFilter, ModelErrorBounds, PaperTrajectory, TVscGains, Trajectory};

/// q2(0) = −1, q2'(0) = 0.5, q1(0) on the constraint (q1 = q2², q1' = 2 q2 q2').
fn initial_state() -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(1.0, -1.0), Vector2::new(-1.0, 0.5))
}

/// max |q1 − q1d|, max |q2 − q2d|, max |λ − λd| over the run.
fn errors(run: &Run<2, 1>) -> (f64, f64, f64) {
    run.samples
        .iter()
        .fold((0.0_f64, 0.0_f64, 0.0_f64), |(e1, e2, ef), s| {
            let r: vsc::ReferenceSample<f64, 2, 1> = PaperTrajectory.sample(s.t);
            (
                e1.max((s.q[0] - r.position[0]).abs()),
                e2.max((s.q[1] - r.position[1]).abs()),
                ef.max((s.lambda[0] - r.force[0]).abs()),
            )
        })
}

fn run(truth: PaperPlant, law: &impl Law<2, 1>) -> Run<2, 1> {
    let (q0, qd0) = initial_state();
    simulate(&truth, law, &q0, &qd0, &Options::default()).expect("a valid run")
}

fn ctc() -> CtcLaw<PaperPlant, PaperTrajectory, 1, 1> {
    CtcLaw {
        plant: PaperPlant::default(),
        gains: CtcGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
    }
}

fn vsc() -> TVscLaw<PaperPlant, PaperTrajectory, 1, 1> {
    TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    }
}

#[test]
fn at_alpha_beta_gamma_2_ctc_loses_tracking_and_vsc_tracks() {
    let truth = PaperPlant {
        alpha: 2.0,
        beta: 2.0,
        gamma: 2.0,
    };
    let ctc = run(truth, &ctc());
    let vsc = run(truth, &vsc());
    let (_, ctc_q2, _) = errors(&ctc);
    let (vsc_q1, vsc_q2, vsc_force) = errors(&vsc);
    println!("ctc: {:?} diverged {:?}", errors(&ctc), ctc.divergence);
    println!("vsc: {:?} diverged {:?}", errors(&vsc), vsc.divergence);
    assert!(
        ctc.divergence.is_some() || ctc_q2 > 0.5,
        "CTC keeps tracking: {ctc_q2}"
    );
    assert!(ctc_q2 > 0.5, "CTC's max |q2 - q2d| = {ctc_q2}");
    assert!(vsc.divergence.is_none(), "{:?}", vsc.divergence);
    assert!(vsc_q2 < 5e-3, "VSC's max |q2 - q2d| = {vsc_q2}");
    assert!(vsc_force <= 0.2, "VSC's max |λ - λd| = {vsc_force}");
    assert!(vsc_q1 < 1e-2, "VSC's max |q1 - q1d| = {vsc_q1}");
}

#[test]
fn at_the_nominal_parameters_both_track() {
    let truth = PaperPlant::default();
    for (name, run) in [("ctc", run(truth, &ctc())), ("vsc", run(truth, &vsc()))] {
        let (e1, e2, ef) = errors(&run);
        println!("{name}: {e1:e} {e2:e} {ef:e}");
        assert!(run.divergence.is_none(), "{name}: {:?}", run.divergence);
        assert!(
            e1 < 1e-6 && e2 < 1e-6,
            "{name}: tracking errors {e1:e}, {e2:e}"
        );
        assert!(
            run.samples
                .iter()
                .all(|s| s.drift_position < 1e-8 && s.drift_velocity < 1e-8)
        );
    }
}
