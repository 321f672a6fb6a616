// `domain` names coordinates, each once.
vsc::plant! {
    pub struct DomainNames {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0 },
        inertia: [[alpha, 0.0], [0.0, alpha]],
        bias: [0.0, 0.0],
        constraint: [q1 - q2],
        domain: { q1: [0.1, 2.0], q3: [0.0, 1.0], dq2: [-1.0, 1.0], q1: [0.0, 1.0] },
    }
}

fn main() {}
