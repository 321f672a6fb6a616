// The inertia M(q) may not depend on a velocity.
vsc::plant! {
    pub struct VelocityInInertia {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha + dq1.powi(2), 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
