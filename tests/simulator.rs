//! The simulator against physics and against the generated model: its λ is the
//! generated contact force of eq. (5), the constraint does not drift, a frictionless
//! arm on its wall conserves energy. The digital controller is in `tests/digital.rs`.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::{PaperPlant, WallArm};
use vsc::nalgebra::Vector2;
use vsc::sim::{CtcLaw, OpenLoop, Options, Run, TVscLaw, simulate};
use vsc::{CtcGains, ForceFilter, ModelErrorBounds, PaperTrajectory, Plant, TVscGains};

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

/// The wall arm at height 0.5 on the wall x = 1.2, elbow up, sliding at 0.3
/// (from tests/common/derive_arms.py).
fn wall_start() -> (Vector2<f64>, Vector2<f64>) {
    (
        Vector2::new(-0.468_420_770_369_779_5, 1.726_423_780_139_082),
        Vector2::new(0.288_935_254_743_878_66, -0.151_835_006_529_177_45),
    )
}

#[test]
fn the_simulated_force_is_the_generated_contact_force_of_eq_5() {
    // The paper's plant is open-loop unstable (its bias is a negative damping), so
    // the open-loop check runs on the arm.
    let plant = WallArm {
        m1: 1.5,
        g: 3.0,
        ..WallArm::default()
    };
    let input = |t: f64| Vector2::new(2.0 * t.sin(), 1.0 - t.cos());
    let (q0, qd0) = wall_start();
    let options = Options {
        t_end: 1.0,
        ..Options::default()
    };
    let run: Run<2, 1> = simulate(&plant, &OpenLoop(input), &q0, &qd0, &options).unwrap();
    assert!(run.divergence.is_none(), "{:?}", run.divergence);
    assert_eq!(run.samples.len(), 1001);
    for s in &run.samples {
        let expected = plant.contact_force(&s.q, &s.qd, &input(s.t))[0];
        assert!(
            (s.lambda[0] - expected).abs() <= 1e-7 * expected.abs().max(1.0),
            "t = {}: {} vs {expected}",
            s.t,
            s.lambda[0]
        );
        assert_eq!(s.u, input(s.t));
    }
}

#[test]
fn the_constraint_does_not_drift_over_the_example() {
    let truth = PaperPlant {
        alpha: 2.0,
        beta: 2.0,
        gamma: 2.0,
    };
    let (q0, qd0) = paper_start();
    let ctc = CtcLaw {
        plant: PaperPlant::default(),
        gains: CtcGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
    };
    for run in [
        simulate(&truth, &vsc_law(), &q0, &qd0, &Options::default()).unwrap(),
        simulate(&truth, &ctc, &q0, &qd0, &Options::default()).unwrap(),
    ] {
        let worst = run
            .samples
            .iter()
            .map(|s| s.drift_position.max(s.drift_velocity))
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "drift {worst:e}");
    }
}

/// ½ q'ᵀ M q' + V(q), with V the potential of the point masses at the link ends.
fn energy(arm: &WallArm, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
    let kinetic = 0.5 * (qd.transpose() * arm.inertia(q) * qd)[0];
    let y1 = arm.l1 * q[0].sin();
    let y2 = y1 + arm.l2 * (q[0] + q[1]).sin();
    kinetic + arm.g * (arm.m1 * y1 + arm.m2 * y2)
}

#[test]
fn a_frictionless_arm_on_its_wall_conserves_energy_under_gravity() {
    let arm = WallArm::default();
    let (q0, qd0) = wall_start();
    let options = Options {
        t_end: 10.0,
        rtol: 1e-12,
        atol: 1e-12,
        ..Options::default()
    };
    let run: Run<2, 1> =
        simulate(&arm, &OpenLoop(|_| Vector2::zeros()), &q0, &qd0, &options).unwrap();
    assert!(run.divergence.is_none(), "{:?}", run.divergence);
    let e0 = energy(&arm, &q0, &qd0);
    let worst = run
        .samples
        .iter()
        .map(|s| (energy(&arm, &s.q, &s.qd) - e0).abs())
        .fold(0.0, f64::max);
    // The arm really moves: it falls along the wall.
    let lowest = run
        .samples
        .iter()
        .map(|s| arm.l1 * s.q[0].sin() + arm.l2 * (s.q[0] + s.q[1]).sin())
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < -1.0, "the end-effector only fell to {lowest}");
    assert!(
        worst <= 1e-7 * e0.abs(),
        "energy changed by {worst:e} of {e0}"
    );
}
