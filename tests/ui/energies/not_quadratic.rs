// A kinetic energy quartic in a velocity: M = ∂²T/∂q'² would depend on q'.
vsc::plant! {
    pub struct Plant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m: 1.0 },
        kinetic: 0.5 * m * dq1.powi(4) + 0.5 * m * dq2.powi(2),
        potential: 9.81 * m * q2,
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
