// `bias` is required.
vsc::plant! {
    pub struct MissingField {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
