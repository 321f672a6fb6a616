// `w1` is a name of the generated code's temporaries.
vsc::plant! {
    pub struct ReservedName {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { w1: 1.0, beta: 1.0 },
        inertia: [[w1, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
