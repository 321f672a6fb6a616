//! The kinematic tree of a robot declared by a URDF (`urdf:` in `vsc::plant!`), and its
//! frames and energies on any [`ModelScalar`], for the raw model.
//!
//! `vsc::plant!` emits the tree as a table of [`Body`]s; the raw model evaluates
//! [`frames`], [`kinetic_energy`] and [`potential_energy`] on it, and the numeric
//! reference differentiates them with dual numbers (Lagrange's equations, as for a
//! plant declared by its energies). CasADi derives the generated code from its own
//! symbolic copy of the same tree; Pinocchio checks both (tests/urdf.rs).
//!
//! Hand-written rather than nalgebra's rotations: it must run in `no_std` on every
//! [`ModelScalar`], dual numbers included, and `ModelScalar` is not `RealField`.

use crate::ModelScalar;

/// One link of the tree, with the joint that attaches it to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// The parent's index in the table (always smaller), `None` for the root.
    pub parent: Option<usize>,
    /// How the link moves relative to its parent.
    pub joint: Joint,
    /// The joint's origin in the parent's frame: rotation (row-major) ...
    pub origin_rotation: [[f64; 3]; 3],
    /// ... and translation.
    pub origin_translation: [f64; 3],
    /// The joint's unit axis, in the joint frame.
    pub axis: [f64; 3],
    /// The centre of mass in the link's frame.
    pub com: [f64; 3],
    /// The rotational inertia about the centre of mass, in the link's axes.
    pub inertia: [[f64; 3]; 3],
}

/// How a [`Body`] moves relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    /// Rigidly attached.
    Fixed,
    /// Rotates about the axis by the coordinate `q[k]`.
    Revolute(usize),
    /// Slides along the axis by the coordinate `q[k]`.
    Prismatic(usize),
}

/// A link's frame in the world (root) frame: `p_world = rotation · p_link + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame<S> {
    /// The rotation from the link's axes to the world's, row-major.
    pub rotation: [[S; 3]; 3],
    /// The link frame's origin in the world.
    pub translation: [S; 3],
}

/// The world frame of every body at `q`, in table order.
pub fn frames<S: ModelScalar, const N: usize, const B: usize>(
    bodies: &[Body; B],
    q: &[S; N],
) -> [Frame<S>; B] {
    let mut out = [identity(); B];
    for (index, body) in bodies.iter().enumerate() {
        let parent = body.parent.map_or(identity(), |p| out[p]);
        let (rotation, translation) = joint_frame(&parent, body);
        out[index] = match body.joint {
            Joint::Fixed => Frame {
                rotation,
                translation,
            },
            Joint::Revolute(k) => Frame {
                rotation: multiply(&rotation, &about_axis(body.axis, q[k])),
                translation,
            },
            Joint::Prismatic(k) => {
                let along = times(&rotation, &constant(body.axis));
                Frame {
                    rotation,
                    translation: add(&translation, &scale(&along, q[k])),
                }
            }
        };
    }
    out
}

/// The kinetic energy `T = Σ ½ m |v_c|² + ½ ωᵀ I_c ω` of the bodies with masses
/// `masses` (zero for a massless link) at `(q, q')`, from the angular velocities `ω`
/// and the centre-of-mass velocities `v_c` propagated from the root.
pub fn kinetic_energy<S: ModelScalar, const N: usize, const B: usize>(
    bodies: &[Body; B],
    masses: &[S; B],
    q: &[S; N],
    qd: &[S; N],
) -> S {
    let zero = S::from_f64(0.0);
    let world = frames(bodies, q);
    // Angular velocity and the velocity of the frame origin, both in world axes.
    let mut omega = [[zero; 3]; B];
    let mut velocity = [[zero; 3]; B];
    let mut energy = zero;
    for (index, body) in bodies.iter().enumerate() {
        let frame = &world[index];
        if let Some(p) = body.parent {
            let lever = sub(&frame.translation, &world[p].translation);
            omega[index] = omega[p];
            velocity[index] = add(&velocity[p], &cross(&omega[p], &lever));
            // The joint axis in world axes (a rotation about it leaves it fixed).
            let axis = times(&frame.rotation, &constant(body.axis));
            match body.joint {
                Joint::Fixed => {}
                Joint::Revolute(k) => omega[index] = add(&omega[index], &scale(&axis, qd[k])),
                Joint::Prismatic(k) => {
                    velocity[index] = add(&velocity[index], &scale(&axis, qd[k]));
                }
            }
        }
        let offset = times(&frame.rotation, &constant(body.com));
        let com_velocity = add(&velocity[index], &cross(&omega[index], &offset));
        let local_omega = transpose_times(&frame.rotation, &omega[index]);
        let spin = times(&constant_matrix(&body.inertia), &local_omega);
        let half = S::from_f64(0.5);
        energy = energy
            + half * masses[index] * dot(&com_velocity, &com_velocity)
            + half * dot(&local_omega, &spin);
    }
    energy
}

/// The potential energy `V = −Σ m g · p_c` of the bodies in the gravity field
/// `gravity` (world axes).
pub fn potential_energy<S: ModelScalar, const N: usize, const B: usize>(
    bodies: &[Body; B],
    masses: &[S; B],
    gravity: [f64; 3],
    q: &[S; N],
) -> S {
    let world = frames(bodies, q);
    let mut energy = S::from_f64(0.0);
    for (index, body) in bodies.iter().enumerate() {
        let frame = &world[index];
        let com = add(
            &frame.translation,
            &times(&frame.rotation, &constant(body.com)),
        );
        energy = energy - masses[index] * dot(&constant(gravity), &com);
    }
    energy
}

/// The frame of the joint: the parent's frame composed with the joint's origin.
fn joint_frame<S: ModelScalar>(parent: &Frame<S>, body: &Body) -> ([[S; 3]; 3], [S; 3]) {
    let rotation = multiply(&parent.rotation, &constant_matrix(&body.origin_rotation));
    let translation = add(
        &parent.translation,
        &times(&parent.rotation, &constant(body.origin_translation)),
    );
    (rotation, translation)
}

/// The rotation by `angle` about the unit `axis` (Rodrigues: `I + sin θ K + (1 − cos θ) K²`
/// with `K = [axis]×`).
fn about_axis<S: ModelScalar>(axis: [f64; 3], angle: S) -> [[S; 3]; 3] {
    let [x, y, z] = axis;
    let k = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]];
    let (s, c) = (angle.sin(), angle.cos());
    let one = S::from_f64(1.0);
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
            let identity = S::from_f64(if i == j { 1.0 } else { 0.0 });
            identity + s * S::from_f64(k[i][j]) + (one - c) * S::from_f64(k2)
        })
    })
}

fn identity<S: ModelScalar>() -> Frame<S> {
    Frame {
        rotation: constant_matrix(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        translation: constant([0.0; 3]),
    }
}

fn constant<S: ModelScalar>(v: [f64; 3]) -> [S; 3] {
    v.map(S::from_f64)
}

fn constant_matrix<S: ModelScalar>(m: &[[f64; 3]; 3]) -> [[S; 3]; 3] {
    m.map(constant)
}

fn multiply<S: ModelScalar>(a: &[[S; 3]; 3], b: &[[S; 3]; 3]) -> [[S; 3]; 3] {
    core::array::from_fn(|i| {
        core::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

fn times<S: ModelScalar>(a: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    core::array::from_fn(|i| dot(&a[i], v))
}

fn transpose_times<S: ModelScalar>(a: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    core::array::from_fn(|j| a[0][j] * v[0] + a[1][j] * v[1] + a[2][j] * v[2])
}

fn dot<S: ModelScalar>(a: &[S; 3], b: &[S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross<S: ModelScalar>(a: &[S; 3], b: &[S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn add<S: ModelScalar>(a: &[S; 3], b: &[S; 3]) -> [S; 3] {
    core::array::from_fn(|i| a[i] + b[i])
}

fn sub<S: ModelScalar>(a: &[S; 3], b: &[S; 3]) -> [S; 3] {
    core::array::from_fn(|i| a[i] - b[i])
}

fn scale<S: ModelScalar>(a: &[S; 3], s: S) -> [S; 3] {
    a.map(|x| x * s)
}
