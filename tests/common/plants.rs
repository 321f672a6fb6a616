//! Robot models shared by the integration tests: the paper's Example and two planar
//! arms with constraints (a two-link arm on a wall, a three-link arm on a line with
//! fixed orientation). The arms' inertia and bias come from
//! `tests/common/derive_arms.py` (SymPy); rerun it with `--write` to regenerate this
//! file.

// Taken verbatim from the paper's Example, eq. (52)-(54) (as in DESIGN.md, "The
// user's side"); not derived.
vsc::plant! {
    /// The second order system of the paper's Example, eq. (52)-(53).
    pub struct PaperPlant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2],
    }
}

// Inertia and bias derived with SymPy by tests/common/derive_arms.py from the
// Lagrangian of the planar 2-link arm with point masses at the link ends
// (M = d2T/dq'dq', F = C(q, q') q' + G(q) with C from the Christoffel symbols of M
// and G = dV/dq), simplified with trigsimp; constraint and tangent written out from
// the forward kinematics. Regenerate with `tests/common/derive_arms.py --write`.
vsc::plant! {
    /// Planar two-link arm under gravity whose end-effector slides on the vertical wall
    /// x = d (one constraint); the free coordinate is the end-effector height.
    ///
    /// Relative joint angles q1, q2; point masses m1, m2 at the ends of links l1, l2;
    /// gravity g along -y; base at the origin.
    pub struct WallArm {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81, d: 1.2 },
        inertia: [
            [
                m1 * l1.powi(2) + m2 * l1.powi(2) + 2.0 * l1 * l2 * m2 * q2.cos() + m2 * l2.powi(2),
                l2 * m2 * (l1 * q2.cos() + l2)
            ],
            [
                l2 * m2 * (l1 * q2.cos() + l2),
                m2 * l2.powi(2)
            ]
        ],
        bias: [
            -2.0 * dq1 * dq2 * l1 * l2 * m2 * q2.sin() - l1 * l2 * m2 * dq2.powi(2) * q2.sin() + g * l1 * m1 * q1.cos() + g * l1 * m2 * q1.cos() + g * l2 * m2 * (q1 + q2).cos(),
            l2 * m2 * (l1 * dq1.powi(2) * q2.sin() + g * (q1 + q2).cos())
        ],
        constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - d],
        tangent: [l1 * q1.sin() + l2 * (q1 + q2).sin()],
    }
}

// Inertia and bias derived with SymPy by tests/common/derive_arms.py from the
// Lagrangian of the planar 3-link arm with point masses at the link ends
// (M = d2T/dq'dq', F = C(q, q') q' + G(q) with C from the Christoffel symbols of M
// and G = dV/dq), simplified with trigsimp; constraint and tangent written out from
// the forward kinematics. Regenerate with `tests/common/derive_arms.py --write`.
vsc::plant! {
    /// Planar three-link arm under gravity whose end-effector stays on the horizontal
    /// line y = h with fixed orientation theta (two constraints); the free coordinate
    /// is the end-effector x.
    ///
    /// Relative joint angles q1, q2, q3; point masses m1, m2, m3 at the ends of links
    /// l1, l2, l3; gravity g along -y; base at the origin.
    pub struct PlanarArm3 {
        coordinates: [q1, q2, q3],
        velocities: [dq1, dq2, dq3],
        parameters: {
            m1: 1.0,
            m2: 1.0,
            m3: 0.5,
            l1: 1.0,
            l2: 0.8,
            l3: 0.3,
            g: 9.81,
            h: 0.9,
            theta: 0.0
        },
        inertia: [
            [
                m1 * l1.powi(2) + m2 * l1.powi(2) + m3 * l1.powi(2) + 2.0 * l1 * l2 * m2 * q2.cos() + 2.0 * l1 * l2 * m3 * q2.cos() + 2.0 * l1 * l3 * m3 * (q2 + q3).cos() + m2 * l2.powi(2) + m3 * l2.powi(2) + 2.0 * l2 * l3 * m3 * q3.cos() + m3 * l3.powi(2),
                l1 * l2 * m2 * q2.cos() + l1 * l2 * m3 * q2.cos() + l1 * l3 * m3 * (q2 + q3).cos() + m2 * l2.powi(2) + m3 * l2.powi(2) + 2.0 * l2 * l3 * m3 * q3.cos() + m3 * l3.powi(2),
                l3 * m3 * (l1 * (q2 + q3).cos() + l2 * q3.cos() + l3)
            ],
            [
                l1 * l2 * m2 * q2.cos() + l1 * l2 * m3 * q2.cos() + l1 * l3 * m3 * (q2 + q3).cos() + m2 * l2.powi(2) + m3 * l2.powi(2) + 2.0 * l2 * l3 * m3 * q3.cos() + m3 * l3.powi(2),
                m2 * l2.powi(2) + m3 * l2.powi(2) + 2.0 * l2 * l3 * m3 * q3.cos() + m3 * l3.powi(2),
                l3 * m3 * (l2 * q3.cos() + l3)
            ],
            [
                l3 * m3 * (l1 * (q2 + q3).cos() + l2 * q3.cos() + l3),
                l3 * m3 * (l2 * q3.cos() + l3),
                m3 * l3.powi(2)
            ]
        ],
        bias: [
            -2.0 * dq1 * dq2 * l1 * l2 * m2 * q2.sin() - 2.0 * dq1 * dq2 * l1 * l2 * m3 * q2.sin() - 2.0 * dq1 * dq2 * l1 * l3 * m3 * (q2 + q3).sin() - 2.0 * dq1 * dq3 * l1 * l3 * m3 * (q2 + q3).sin() - 2.0 * dq1 * dq3 * l2 * l3 * m3 * q3.sin() - l1 * l2 * m2 * dq2.powi(2) * q2.sin() - l1 * l2 * m3 * dq2.powi(2) * q2.sin() - l1 * l3 * m3 * dq2.powi(2) * (q2 + q3).sin() - 2.0 * dq2 * dq3 * l1 * l3 * m3 * (q2 + q3).sin() - 2.0 * dq2 * dq3 * l2 * l3 * m3 * q3.sin() - l1 * l3 * m3 * dq3.powi(2) * (q2 + q3).sin() - l2 * l3 * m3 * dq3.powi(2) * q3.sin() + g * l1 * m1 * q1.cos() + g * l1 * m2 * q1.cos() + g * l1 * m3 * q1.cos() + g * l2 * m2 * (q1 + q2).cos() + g * l2 * m3 * (q1 + q2).cos() + g * l3 * m3 * (q1 + q2 + q3).cos(),
            l1 * l2 * m2 * dq1.powi(2) * q2.sin() + l1 * l2 * m3 * dq1.powi(2) * q2.sin() + l1 * l3 * m3 * dq1.powi(2) * (q2 + q3).sin() - 2.0 * dq1 * dq3 * l2 * l3 * m3 * q3.sin() - 2.0 * dq2 * dq3 * l2 * l3 * m3 * q3.sin() - l2 * l3 * m3 * dq3.powi(2) * q3.sin() + g * l2 * m2 * (q1 + q2).cos() + g * l2 * m3 * (q1 + q2).cos() + g * l3 * m3 * (q1 + q2 + q3).cos(),
            l3 * m3 * (l1 * dq1.powi(2) * (q2 + q3).sin() + l2 * dq1.powi(2) * q3.sin() + 2.0 * dq1 * dq2 * l2 * q3.sin() + l2 * dq2.powi(2) * q3.sin() + g * (q1 + q2 + q3).cos())
        ],
        constraint: [
            l1 * q1.sin() + l2 * (q1 + q2).sin() + l3 * (q1 + q2 + q3).sin() - h,
            q1 + q2 + q3 - theta
        ],
        tangent: [l1 * q1.cos() + l2 * (q1 + q2).cos() + l3 * (q1 + q2 + q3).cos()],
    }
}

// The two arms above declared by their energies instead: point masses at the link
// ends, T = Σ ½ mᵢ |ṗᵢ|², V = g Σ mᵢ yᵢ. vsc derives M and F (Lagrange's equations);
// tests/energies.rs holds them to the hand-written (SymPy) M and F.
vsc::plant! {
    /// [`WallArm`] declared by its kinetic and potential energy.
    pub struct WallArmEnergies {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81, d: 1.2 },
        definitions: {
            vx1: -l1 * q1.sin() * dq1,
            vy1: l1 * q1.cos() * dq1,
            vx2: vx1 - l2 * (q1 + q2).sin() * (dq1 + dq2),
            vy2: vy1 + l2 * (q1 + q2).cos() * (dq1 + dq2),
            y1: l1 * q1.sin(),
            y2: y1 + l2 * (q1 + q2).sin(),
        },
        kinetic: 0.5 * m1 * (vx1.powi(2) + vy1.powi(2)) + 0.5 * m2 * (vx2.powi(2) + vy2.powi(2)),
        potential: g * (m1 * y1 + m2 * y2),
        constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - d],
        tangent: [y2],
    }
}

vsc::plant! {
    /// [`PlanarArm3`] declared by its kinetic and potential energy.
    pub struct PlanarArm3Energies {
        coordinates: [q1, q2, q3],
        velocities: [dq1, dq2, dq3],
        parameters: {
            m1: 1.0,
            m2: 1.0,
            m3: 0.5,
            l1: 1.0,
            l2: 0.8,
            l3: 0.3,
            g: 9.81,
            h: 0.9,
            theta: 0.0
        },
        definitions: {
            vx1: -l1 * q1.sin() * dq1,
            vy1: l1 * q1.cos() * dq1,
            vx2: vx1 - l2 * (q1 + q2).sin() * (dq1 + dq2),
            vy2: vy1 + l2 * (q1 + q2).cos() * (dq1 + dq2),
            vx3: vx2 - l3 * (q1 + q2 + q3).sin() * (dq1 + dq2 + dq3),
            vy3: vy2 + l3 * (q1 + q2 + q3).cos() * (dq1 + dq2 + dq3),
            x3: l1 * q1.cos() + l2 * (q1 + q2).cos() + l3 * (q1 + q2 + q3).cos(),
            y1: l1 * q1.sin(),
            y2: y1 + l2 * (q1 + q2).sin(),
            y3: y2 + l3 * (q1 + q2 + q3).sin(),
        },
        kinetic: 0.5 * m1 * (vx1.powi(2) + vy1.powi(2))
            + 0.5 * m2 * (vx2.powi(2) + vy2.powi(2))
            + 0.5 * m3 * (vx3.powi(2) + vy3.powi(2)),
        potential: g * (m1 * y1 + m2 * y2 + m3 * y3),
        constraint: [y3 - h, q1 + q2 + q3 - theta],
        tangent: [x3],
    }
}
