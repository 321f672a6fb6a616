// An `if` would be a branch in the generated code.
vsc::plant! {
    pub struct IfExpression {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [if q1 > 0.0 { q1 } else { -q1 }, -80.0 * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
