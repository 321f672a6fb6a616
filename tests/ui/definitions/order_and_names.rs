// Definitions bind in order: `a` uses the later `b`, `c` uses itself, `d` an unknown
// name; `k` shadows a parameter.
vsc::plant! {
    pub struct Definitions {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { k: 1.0 },
        definitions: {
            a: 2.0 * b,
            b: q1 + q2,
            c: c + 1.0,
            d: q3 * 2.0,
            k: q1,
        },
        inertia: [[1.0, 0.0], [0.0, 1.0]],
        bias: [a, b],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
