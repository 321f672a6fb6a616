// `kinetic_term` depends on a velocity, so `inertia` may not use it.
vsc::plant! {
    pub struct VelocityInInertia {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m: 1.0 },
        definitions: {
            speed: dq1 * dq1,
            kinetic_term: m * speed,
        },
        inertia: [[m + kinetic_term, 0.0], [0.0, m]],
        bias: [kinetic_term, 0.0],
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
