// `f64::sin(q1)` names a supported function through a path; `std::f64::cbrt` is no
// function of the language at all.
vsc::plant! {
    pub struct FunctionPath {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [f64::sin(q1), std::f64::cbrt(q2)],
        constraint: [q1 - f32::atan2(q2, q1)],
    }
}

fn main() {}
