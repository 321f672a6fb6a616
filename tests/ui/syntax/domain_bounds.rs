// Each interval of `domain` is `[lo, hi]`, two finite numbers with lo < hi.
vsc::plant! {
    pub struct DomainBounds {
        coordinates: [q1, q2, q3],
        velocities: [dq1, dq2, dq3],
        parameters: { alpha: 1.0 },
        inertia: [[alpha, 0.0, 0.0], [0.0, alpha, 0.0], [0.0, 0.0, alpha]],
        bias: [0.0, 0.0, 0.0],
        constraint: [q1 - q2],
        domain: { q1: [2.0, 0.1], q2: [0.0, alpha], q3: [0.0, 1.0, 2.0] },
    }
}

fn main() {}
