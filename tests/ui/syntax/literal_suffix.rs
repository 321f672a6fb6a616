// Literals are f64: `1.0f32`, `2u8` and a suffixed nominal value name the suffix.
vsc::plant! {
    pub struct LiteralSuffix {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0f32, beta: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [1.0f32 * q1, 2u8 * q2 + 3.0f64],
        constraint: [q1 - q2],
    }
}

fn main() {}
