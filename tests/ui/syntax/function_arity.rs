// `atan2` takes the x coordinate besides its receiver; `sin` takes no second argument.
vsc::plant! {
    pub struct FunctionArity {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [q1.atan2(), sin(q1, q2)],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
