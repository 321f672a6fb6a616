// A parameter named like a coordinate.
vsc::plant! {
    pub struct DuplicateName {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { q2: 1.0, beta: 1.0 },
        inertia: [[1.0, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
