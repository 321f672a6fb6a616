//! The second order system of the paper's Example, eq. (52)-(54), for the examples that
//! run it (`paper.rs` declares it in full, as the README shows it). The tests declare
//! their own in `tests/common/plants.rs`, and the golden file its own, on purpose:
//! each checks the declaration it reads.

vsc::plant! {
    /// The second order system of the paper's Example, eq. (52)-(54).
    pub struct PaperPlant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2],
    }
}
