// Each definition uses the previous one twice: inlined, `d20` would copy `q1` a million times.
vsc::plant! {
    pub struct Exponential {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m: 1.0 },
        definitions: {
            d1: q1 * q1, d2: d1 * d1, d3: d2 * d2, d4: d3 * d3, d5: d4 * d4,
            d6: d5 * d5, d7: d6 * d6, d8: d7 * d7, d9: d8 * d8, d10: d9 * d9,
            d11: d10 * d10, d12: d11 * d11, d13: d12 * d12, d14: d13 * d13, d15: d14 * d14,
            d16: d15 * d15, d17: d16 * d16, d18: d17 * d17, d19: d18 * d18, d20: d19 * d19,
        },
        inertia: [[m, 0.0], [0.0, m]],
        bias: [d20, 0.0],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
