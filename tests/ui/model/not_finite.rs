// Declared expressions that are not finite at the sample points: a bias infinite
// everywhere (`q1 / (q2 - q2)`), one infinite through a parameter's nominal value
// (`k: 0.0`), and a constraint undefined on part of [-1, 1] (`q2.sqrt()`).
vsc::plant! {
    pub struct NotFinite {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, k: 0.0 },
        inertia: [[alpha, 0.0], [0.0, alpha]],
        bias: [q1 / (q2 - q2), dq2 / k],
        constraint: [q1 - q2.sqrt()],
    }
}

fn main() {}
