// Two parameters with the same name: one error, not also a struct with the field twice.
vsc::plant! {
    pub struct DuplicateParameter {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, alpha: 2.0 },
        inertia: [[alpha, 0.0], [0.0, 1.0]],
        bias: [10.0 * q1 * q2, -80.0 * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
