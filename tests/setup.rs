//! The setup helpers on generated plants: `vsc::setup::project_state` puts perturbed
//! guesses on the constraint manifold (`φ(q) = 0`, `J q' = 0`) near the guess and on
//! its branch, and the simulator accepts the result; unreachable constraints are
//! reported; `ParameterBox` names the generated plants' parameters.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::{PlanarArm3, WallArm};
use proptest::prelude::*;
use vsc::bounds::{Interval, manifold_point};
use vsc::nalgebra::{SVector, Vector1, Vector2, Vector3};
use vsc::setup::{ParameterBox, ParameterError, ProjectionError, project_state};
use vsc::sim::{OpenLoop, Options, simulate};
use vsc::{Parameters, Plant};

/// `φ` and `J q'` of a projected state must vanish to this (the simulator asks 1e-9).
const ON_MANIFOLD: f64 = 1e-11;

proptest! {
    /// From a point of the wall arm's manifold (elbow as the seed), every joint moved by
    /// up to 0.2 rad and any velocity: back on the manifold, on the same elbow branch,
    /// no farther from the guess than the point the guess was made from (up to the
    /// curvature of the manifold), with the velocity's normal part removed.
    #[test]
    fn wall_arm_guesses_return_to_the_wall(
        height in 0.2..1.0_f64,
        dq in prop::array::uniform2(-0.2..0.2_f64),
        qd in prop::array::uniform2(-2.0..2.0_f64),
    ) {
        let arm = WallArm::default();
        let on = manifold_point(&arm, &Vector1::new(height), &Vector2::new(-0.3, 1.6)).unwrap();
        let guess = on + Vector2::from(dq);
        let qd = Vector2::from(qd);
        let state = project_state(&arm, &guess, &qd).unwrap();
        prop_assert!(arm.constraint(&state.q).amax() <= ON_MANIFOLD);
        prop_assert!((arm.jacobian(&state.q) * state.q_dot).amax() <= ON_MANIFOLD);
        prop_assert!(state.q[1] > 0.0, "left the elbow's branch: {}", state.q);
        prop_assert!((state.q - guess).norm() <= 1.2 * (on - guess).norm() + 1e-12);
        // The velocity moved only along the normal Jᵀ: the change is parallel to it.
        let normal = arm.jacobian(&state.q).transpose();
        let change = qd - state.q_dot;
        prop_assert!((change.x * normal.y - change.y * normal.x).abs() <= 1e-9 * (1.0 + change.norm()));
    }

    /// The same for the three-link arm with two constraints (height and orientation).
    #[test]
    fn planar_arm_guesses_return_to_the_line(
        x in 0.8..1.2_f64,
        dq in prop::array::uniform3(-0.15..0.15_f64),
        qd in prop::array::uniform3(-2.0..2.0_f64),
    ) {
        let arm = PlanarArm3::default();
        let on = manifold_point(&arm, &Vector1::new(x), &Vector3::new(0.5, 1.2, -1.7)).unwrap();
        let guess = on + Vector3::from(dq);
        let state = project_state(&arm, &guess, &Vector3::from(qd)).unwrap();
        prop_assert!(arm.constraint(&state.q).amax() <= ON_MANIFOLD);
        prop_assert!((arm.jacobian(&state.q) * state.q_dot).amax() <= ON_MANIFOLD);
        prop_assert!((state.q - guess).norm() <= 1.2 * (on - guess).norm() + 1e-12);
    }
}

#[test]
fn the_simulator_accepts_a_projected_state_and_refuses_the_guess() {
    let arm = WallArm::default();
    let (guess, qd) = (Vector2::new(-0.2, 1.5), Vector2::new(0.3, -0.1));
    let options = Options {
        t_end: 0.1,
        ..Options::default()
    };
    let hold = OpenLoop(|_| SVector::<f64, 2>::zeros());
    let refused = simulate(&arm, &hold, &guess, &qd, &options).unwrap_err();
    assert!(refused.0.contains("not on the constraint"), "{}", refused.0);
    let state = project_state(&arm, &guess, &qd).unwrap();
    let run = simulate(&arm, &hold, &state.q, &state.q_dot, &options).unwrap();
    assert!(run.divergence.is_none(), "{:?}", run.divergence);
}

#[test]
fn a_wall_out_of_reach_is_reported_with_its_residual() {
    // The links reach 2; the wall is at 3. |φ| ≥ 1 everywhere.
    let parameters = ParameterBox::nominal(&WallArm::default())
        .with("d", Interval::point(3.0))
        .unwrap()
        .intervals()
        .map(|d| d.lo);
    let far = WallArm::with_parameters(parameters);
    let error = project_state(&far, &Vector2::new(0.3, 0.5), &Vector2::zeros()).unwrap_err();
    let ProjectionError::NotConverged { residual, .. } = &error else {
        panic!("{error}");
    };
    assert!(*residual >= 1.0 && *residual < 1.1, "{error}");
    let message = error.to_string();
    assert!(message.contains("no solution near the guess"), "{message}");
    // Stretched straight at the base, J = 0: no step at all.
    let error = project_state(&far, &Vector2::zeros(), &Vector2::zeros()).unwrap_err();
    assert!(
        matches!(error, ProjectionError::Singular { iteration: 0, .. }),
        "{error}"
    );
}

#[test]
fn parameter_boxes_name_the_generated_parameters() {
    let arm = WallArm::default();
    let named = ParameterBox::nominal(&arm)
        .with("m2", Interval::new(1.0, 1.5))
        .unwrap()
        .intervals();
    let mut positional = arm.parameters().map(Interval::point);
    positional[1] = Interval::new(1.0, 1.5);
    assert_eq!(named, positional);
    let error = ParameterBox::nominal(&arm)
        .with("payload", Interval::new(1.0, 1.5))
        .unwrap_err();
    assert!(matches!(error, ParameterError::Unknown { .. }));
    assert_eq!(
        error.to_string(),
        "the plant has no parameter `payload`; it declares `m1`, `m2`, `l1`, `l2`, `g`, `d`"
    );
}
