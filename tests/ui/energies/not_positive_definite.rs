// Only the sum of the velocities carries energy: M = ∂²T/∂q'² is singular.
vsc::plant! {
    pub struct Plant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m: 1.0 },
        kinetic: 0.5 * m * (dq1 + dq2).powi(2),
        potential: 0.0,
        constraint: [q1 - q2.powi(2)],
    }
}

fn main() {}
