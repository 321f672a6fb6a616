// Energies mixed with a written-out inertia, a potential that depends on a velocity,
// and forces of the wrong length.
vsc::plant! {
    pub struct Mixed {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        inertia: [[1.0, 0.0], [0.0, 1.0]],
        bias: [0.0, 0.0],
        kinetic: 0.5 * (dq1.powi(2) + dq2.powi(2)),
        constraint: [q1 - q2],
    }
}

vsc::plant! {
    pub struct NoPotential {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        kinetic: 0.5 * (dq1.powi(2) + dq2.powi(2)),
        constraint: [q1 - q2],
    }
}

vsc::plant! {
    pub struct Wrong {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        kinetic: 0.5 * (dq1.powi(2) + dq2.powi(2)),
        potential: q1 * dq1,
        forces: [-0.1 * dq1],
        constraint: [q1 - q2],
    }
}

fn main() {}
