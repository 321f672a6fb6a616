//! The paper's Example plant (eq. 52-54): every derived quantity at a state on the
//! constraint manifold, from the generated code beside the numeric reference.
//!
//! ```text
//! cargo run --release --example paper
//! ```

use vsc::nalgebra::{SMatrix, Vector2};
use vsc::reference::Reference;
use vsc::{Plant, TransformedPlant};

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

/// `[a, b; c, d]`, rows separated by `;`.
fn show<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let rows: Vec<String> = (0..R)
        .map(|i| {
            (0..C)
                .map(|j| format!("{:.6}", m[(i, j)]))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

/// One line of the table: the generated value, the reference's, and their largest
/// difference relative to the larger entry.
fn row<const R: usize, const C: usize>(
    name: &str,
    generated: SMatrix<f64, R, C>,
    reference: SMatrix<f64, R, C>,
) {
    let scale = generated
        .amax()
        .max(reference.amax())
        .max(f64::MIN_POSITIVE);
    let difference = (generated - reference).amax() / scale;
    println!(
        "{name:<22} {:<44} {:<44} {difference:.1e}",
        show(&generated),
        show(&reference)
    );
}

fn main() {
    let plant = PaperPlant::default();
    let reference = Reference(&plant);
    // On the manifold q1 = q2², q1' = 2 q2 q2'.
    let (x2, dx2) = (-0.5, 0.5);
    let q = Vector2::new(x2 * x2, x2);
    let qd = Vector2::new(2.0 * x2 * dx2, dx2);
    let u = Vector2::new(1.0, 2.0);
    println!(
        "PaperPlant at alpha = beta = gamma = 1, q = {}, q' = {}, u = {}\n",
        show(&q),
        show(&qd),
        show(&u)
    );
    println!(
        "{:<22} {:<44} {:<44} relative difference",
        "quantity", "generated (CasADi)", "reference (num-dual + nalgebra)"
    );
    let (g, r) = (&plant, &reference);
    row("M, eq. (1)", g.inertia(&q), r.inertia(&q));
    row("F, eq. (1)", g.bias(&q, &qd), r.bias(&q, &qd));
    row("phi, eq. (2)", g.constraint(&q), r.constraint(&q));
    row("J", g.jacobian(&q), r.jacobian(&q));
    row(
        "J'q', eq. (4)",
        g.jacobian_dot_qdot(&q, &qd),
        r.jacobian_dot_qdot(&q, &qd),
    );
    row(
        "lambda, eq. (5)",
        g.contact_force(&q, &qd, &u),
        r.contact_force(&q, &qd, &u),
    );
    row("K, eq. (6)", g.projector(&q), r.projector(&q));
    row("K+, eq. (32)", g.projector_pinv(&q), r.projector_pinv(&q));
    row(
        "H, eq. (6)",
        g.reduced_bias(&q, &qd),
        r.reduced_bias(&q, &qd),
    );
    let ((gx, gdx), (rx, rdx)) = (g.chart(&q, &qd), r.chart(&q, &qd));
    row("x2, eq. (54)", gx, rx);
    row("x2'", gdx, rdx);
    row("T, eq. (55)", g.transform(&q), r.transform(&q));
    row(
        "M-bar, eq. (56)-(57)",
        g.transformed_inertia(&q),
        r.transformed_inertia(&q),
    );
    row(
        "F-bar, eq. (56)-(57)",
        g.transformed_bias(&q, &qd),
        r.transformed_bias(&q, &qd),
    );
}
