// Entry [0][1] and entry [1][0] of the inertia differ.
vsc::plant! {
    pub struct NonsymmetricInertia {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha, 0.5], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
