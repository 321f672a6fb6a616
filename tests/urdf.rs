//! URDF plants against Pinocchio, the rigid-body library robotics engineers trust:
//! M, F, φ, J, J'q' and λ of the generated code (CasADi's derivation) and of the
//! numeric reference (vsc::robot's kinematic tree differentiated by num-dual) agree
//! with Pinocchio 4.1.0 (CRBA, nonLinearEffects, frame Jacobians and accelerations,
//! constrained dynamics) to 1e-12 on 256 random states of each of three robots.
//!
//! Pinocchio runs in its own pinned environment (tests/common/pinocchio.rs); the test
//! fails, with the reason, when it cannot be provisioned.

#[allow(dead_code, reason = "each test crate uses part of the shared helpers")]
mod common;

use common::pinocchio::{State, Witness, witness};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestRunner};
use vsc::nalgebra::{DMatrix, SMatrix, SVector};
use vsc::reference::Reference;
use vsc::{Plant, RawModel};

/// The agreement asked of vsc and Pinocchio.
const REL: f64 = 1e-12;
/// Below this magnitude a quantity is compared absolutely.
const FLOOR: f64 = 1e-9;
/// Random states per robot.
const STATES: usize = 256;
/// The largest condition number of `A = J M⁻¹ Jᵀ` a drawn state may have. λ solves
/// with `A` (eq. 5), so two correct computations of λ agree only to about `κ(A) ε`;
/// near a singular configuration of the constraint (the arm's wrist aligned), 1e-12
/// would ask more than either can give. States beyond it are drawn again.
const MAX_CONDITION: f64 = 1e3;

vsc::plant! {
    /// The planar 3-link arm of tests/urdf/planar3.urdf, its tool held at a height
    /// with a fixed orientation.
    pub struct Planar3 {
        urdf: "tests/urdf/planar3.urdf",
        constraint: [tool.z + 0.5, tool.r02],
    }
}

vsc::plant! {
    /// [`Planar3`] declared by its energies, written out by hand from the URDF: rods
    /// of length l along x at angles a1 = shoulder, a2 = a1 + elbow, a3 = a2 + wrist
    /// about y (a positive angle turns +x towards −z), with centres of mass at mid-link
    /// and moments iyy about the axis; gravity −z.
    pub struct Planar3Energies {
        coordinates: [shoulder, elbow, wrist],
        velocities: [dshoulder, delbow, dwrist],
        parameters: {
            upper_arm_mass: 1.0,
            forearm_mass: 1.0,
            hand_mass: 0.5,
            g: 9.81
        },
        definitions: {
            a1: shoulder,
            a2: shoulder + elbow,
            a3: shoulder + elbow + wrist,
            om1: dshoulder,
            om2: dshoulder + delbow,
            om3: dshoulder + delbow + dwrist,
            // Centre-of-mass velocities (x, z) and heights.
            vx1: -0.5 * a1.sin() * om1,
            vz1: -0.5 * a1.cos() * om1,
            vx2: -1.0 * a1.sin() * om1 - 0.4 * a2.sin() * om2,
            vz2: -1.0 * a1.cos() * om1 - 0.4 * a2.cos() * om2,
            vx3: -1.0 * a1.sin() * om1 - 0.8 * a2.sin() * om2 - 0.15 * a3.sin() * om3,
            vz3: -1.0 * a1.cos() * om1 - 0.8 * a2.cos() * om2 - 0.15 * a3.cos() * om3,
            z1: -0.5 * a1.sin(),
            z2: -1.0 * a1.sin() - 0.4 * a2.sin(),
            z3: -1.0 * a1.sin() - 0.8 * a2.sin() - 0.15 * a3.sin(),
        },
        kinetic: 0.5 * upper_arm_mass * (vx1.powi(2) + vz1.powi(2))
            + 0.5 * forearm_mass * (vx2.powi(2) + vz2.powi(2))
            + 0.5 * hand_mass * (vx3.powi(2) + vz3.powi(2))
            + 0.5 * (0.08333333333333333 * om1.powi(2) + 0.05333333333333334 * om2.powi(2) + 0.00375 * om3.powi(2)),
        potential: g * (upper_arm_mass * z1 + forearm_mass * z2 + hand_mass * z3),
        constraint: [
            -(a1.sin() + 0.8 * a2.sin() + 0.3 * a3.sin()) + 0.5,
            a3.sin()
        ],
    }
}

vsc::plant! {
    /// The spatial 3-joint tree of tests/urdf/spatial3.urdf (continuous, revolute and
    /// prismatic joints, offsets, full inertia tensors, a camera branch), its tool on
    /// a plane x = 0.3.
    pub struct Spatial3 {
        urdf: "tests/urdf/spatial3.urdf",
        constraint: [tool.x - 0.3],
    }
}

vsc::plant! {
    /// The 6-joint arm of tests/urdf/arm6.urdf, its tool on the plane z = 0.3 and
    /// pointing straight down (tool z axis vertical).
    pub struct Arm6 {
        urdf: "tests/urdf/arm6.urdf",
        constraint: [tool.z - 0.3, tool.r02, tool.r12],
    }
}

/// The condition number of `A = J M⁻¹ Jᵀ` at `q`.
fn condition<P: Plant<f64, N, M>, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
) -> f64 {
    let dynamic = |a: &[f64], rows, cols| DMatrix::from_column_slice(rows, cols, a);
    let j = dynamic(plant.jacobian(q).as_slice(), M, N);
    let m = dynamic(plant.inertia(q).as_slice(), N, N);
    let y = m.lu().solve(&j.transpose()).expect("M is invertible");
    let eigenvalues = (&j * y).symmetric_eigenvalues();
    eigenvalues.max() / eigenvalues.min()
}

/// `STATES` seeded random states with |q|, |q'| ≤ 1 and |u| ≤ 10 where
/// `κ(A) ≤ MAX_CONDITION`, and how many draws that rule sent back.
fn states<P: Plant<f64, N, M>, const N: usize, const M: usize>(
    plant: &P,
    seed: u8,
) -> (Vec<[[f64; N]; 3]>, usize) {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        proptest::test_runner::TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::ChaCha,
            &[seed; 32],
        ),
    );
    let strategy = (
        prop::array::uniform::<_, N>(-1.0..1.0),
        prop::array::uniform::<_, N>(-1.0..1.0),
        prop::array::uniform::<_, N>(-10.0..10.0),
    );
    let (mut states, mut rejected) = (Vec::new(), 0);
    while states.len() < STATES {
        let (q, qd, u) = strategy
            .new_tree(&mut runner)
            .expect("the strategy draws")
            .current();
        if condition(plant, &SVector::from(q)) <= MAX_CONDITION {
            states.push([q, qd, u]);
        } else {
            rejected += 1;
        }
    }
    (states, rejected)
}

fn matrix<const R: usize, const C: usize>(rows: &[Vec<f64>]) -> SMatrix<f64, R, C> {
    assert_eq!(rows.len(), R, "Pinocchio's row count");
    SMatrix::from_fn(|i, j| rows[i][j])
}

fn vector<const R: usize>(v: &[f64]) -> SVector<f64, R> {
    assert_eq!(v.len(), R, "Pinocchio's vector length");
    SVector::from_column_slice(v)
}

/// `actual` against Pinocchio's `expected` to [`REL`] (norm-wise, with [`FLOOR`]),
/// keeping the largest relative error seen for `what` in `worst`.
fn check<const R: usize, const C: usize>(
    worst: &mut std::collections::BTreeMap<String, f64>,
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    what: &str,
) {
    let scale = actual.amax().max(expected.amax()).max(FLOOR);
    let error = (actual - expected).amax() / scale;
    assert!(
        error <= REL,
        "{what}: relative error {error:e} > {REL:e}\nactual: {actual}\nPinocchio: {expected}"
    );
    let entry = worst.entry(what.to_string()).or_insert(0.0);
    *entry = entry.max(error);
}

/// The generated plant and the reference against Pinocchio at every state.
fn agrees<P, const N: usize, const M: usize>(
    plant: &P,
    urdf: &str,
    joints: [&str; N],
    rows: &[(&str, &str)],
    offsets: [f64; M],
    seed: u8,
) where
    P: Plant<f64, N, M> + RawModel<N, M>,
{
    let (draws, rejected) = states(plant, seed);
    eprintln!("{urdf}: {STATES} states, {rejected} more drawn with κ(A) > {MAX_CONDITION:e}");
    let asked: Vec<State<'_>> = draws.iter().map(|[q, qd, u]| State { q, qd, u }).collect();
    let (coordinates, witnesses) = witness(urdf, [0.0, 0.0, -9.81], rows, &asked);
    assert_eq!(
        coordinates, joints,
        "Pinocchio's coordinates are the plant's, in order"
    );
    let mut worst = std::collections::BTreeMap::new();
    for ([q, qd, u], w) in draws.iter().zip(&witnesses) {
        let (q, qd, u) = (SVector::from(*q), SVector::from(*qd), SVector::from(*u));
        let Witness {
            inertia,
            bias,
            constraint,
            jacobian,
            jacobian_dot_qdot,
            contact_force,
        } = w;
        let expected_phi = vector::<M>(constraint) + SVector::from(offsets);
        let reference = Reference(plant);
        for (what, m) in [
            ("generated", plant.inertia(&q)),
            ("reference", reference.inertia(&q)),
        ] {
            check(&mut worst, &m, &matrix(inertia), &format!("{what} M"));
        }
        for (what, f) in [
            ("generated", plant.bias(&q, &qd)),
            ("reference", reference.bias(&q, &qd)),
        ] {
            check(&mut worst, &f, &vector(bias), &format!("{what} F"));
        }
        check(&mut worst, &plant.constraint(&q), &expected_phi, "φ");
        check(
            &mut worst,
            &reference.constraint(&q),
            &expected_phi,
            "reference φ",
        );
        for (what, j) in [
            ("generated", plant.jacobian(&q)),
            ("reference", reference.jacobian(&q)),
        ] {
            check(&mut worst, &j, &matrix(jacobian), &format!("{what} J"));
        }
        for (what, g) in [
            ("generated", plant.jacobian_dot_qdot(&q, &qd)),
            ("reference", reference.jacobian_dot_qdot(&q, &qd)),
        ] {
            check(
                &mut worst,
                &g,
                &vector(jacobian_dot_qdot),
                &format!("{what} J'q'"),
            );
        }
        for (what, l) in [
            ("generated", plant.contact_force(&q, &qd, &u)),
            ("reference", reference.contact_force(&q, &qd, &u)),
        ] {
            check(&mut worst, &l, &vector(contact_force), &format!("{what} λ"));
        }
    }
    let worst: Vec<String> = worst
        .iter()
        .map(|(what, e)| format!("{what} {e:.1e}"))
        .collect();
    eprintln!(
        "{urdf}: largest relative error against Pinocchio: {}",
        worst.join(", ")
    );
}

/// The planar arm's joints.
const PLANAR3: [&str; 3] = ["shoulder", "elbow", "wrist"];

#[test]
fn planar3_agrees_with_pinocchio() {
    let rows = [("tool", "z"), ("tool", "r02")];
    agrees(
        &Planar3::default(),
        "tests/urdf/planar3.urdf",
        PLANAR3,
        &rows,
        [0.5, 0.0],
        1,
    );
}

#[test]
fn planar3_energies_agree_with_pinocchio() {
    let rows = [("tool", "z"), ("tool", "r02")];
    agrees(
        &Planar3Energies::default(),
        "tests/urdf/planar3.urdf",
        PLANAR3,
        &rows,
        [0.5, 0.0],
        4,
    );
}

#[test]
fn spatial3_agrees_with_pinocchio() {
    agrees(
        &Spatial3::default(),
        "tests/urdf/spatial3.urdf",
        ["turret", "pitch", "slide"],
        &[("tool", "x")],
        [-0.3],
        2,
    );
}

#[test]
fn arm6_agrees_with_pinocchio() {
    let rows = [("tool", "z"), ("tool", "r02"), ("tool", "r12")];
    agrees(
        &Arm6::default(),
        "tests/urdf/arm6.urdf",
        [
            "shoulder_pan",
            "shoulder_lift",
            "elbow",
            "wrist_roll",
            "wrist_pitch",
            "flange_roll",
        ],
        &rows,
        [-0.3, 0.0, 0.0],
        3,
    );
}
