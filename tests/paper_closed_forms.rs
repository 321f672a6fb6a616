//! The paper's own closed forms for its Example as a third witness, independent of
//! both CasADi and the numeric reference: T of eq. (55), M̄ and F̄ of eq. (56)-(57), and
//! λ and K of eq. (5)-(6) written out by hand for M = diag(α, β), φ = q1 − q2².

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use common::tolerance::assert_close;
use proptest::prelude::*;
use vsc::nalgebra::{Matrix2, Vector1, Vector2};
use vsc::{Plant, TransformedPlant};

const REL: f64 = 1e-12;

prop_compose! {
    /// A state on the constraint manifold: q1 = x2², q1' = 2 x2 x2' (eq. 53-54).
    fn on_manifold()(
        alpha in 0.1..2.0,
        beta in 0.1..2.0,
        gamma in 0.1..2.0,
        x2 in -1.0..1.0,
        dx2 in -1.0..1.0,
    ) -> (PaperPlant, f64, f64) {
        (PaperPlant { alpha, beta, gamma }, x2, dx2)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn transformed_model_is_eq_55_to_57((plant, x2, dx2) in on_manifold()) {
        let PaperPlant { alpha, beta, gamma } = plant;
        let q = Vector2::new(x2 * x2, x2);
        let qd = Vector2::new(2.0 * x2 * dx2, dx2);
        // eq. (55)
        let t = Matrix2::new(1.0, 2.0 * x2, 0.0, 1.0);
        assert_close(&plant.transform(&q), &t, REL, 1.0, "T, eq. (55)");
        // eq. (56)-(57): rows E1 and E2 of M̄ E2ᵀ x2'' + F̄.
        let m_bar = Matrix2::new(
            alpha, 2.0 * alpha * x2,
            2.0 * alpha * x2, 4.0 * alpha * x2 * x2 + beta,
        );
        assert_close(&plant.transformed_inertia(&q), &m_bar, REL, 1.0, "M̄, eq. (56)-(57)");
        let f_bar = Vector2::new(
            10.0 * x2.powi(3) + 2.0 * alpha * dx2 * dx2,
            20.0 * x2.powi(4) - 80.0 * gamma * x2 * x2 * dx2 + 4.0 * alpha * x2 * dx2 * dx2,
        );
        assert_close(&plant.transformed_bias(&q, &qd), &f_bar, REL, 1.0, "F̄, eq. (56)-(57)");
        let (chart_x2, chart_dx2) = plant.chart(&q, &qd);
        assert_close(&chart_x2, &Vector1::new(x2), REL, 1.0, "x2, eq. (54)");
        assert_close(&chart_dx2, &Vector1::new(dx2), REL, 1.0, "x2'");
    }

    #[test]
    fn contact_force_and_projector_are_eq_5_and_6(
        (plant, q1, q2) in (on_manifold(), -1.5..1.5, -1.5..1.5).prop_map(|((p, _, _), a, b)| (p, a, b)),
        dq2 in -2.0..2.0,
        u1 in -20.0..20.0,
        u2 in -20.0..20.0,
    ) {
        let PaperPlant { alpha, beta, gamma } = plant;
        let (q, qd, u) = (Vector2::new(q1, q2), Vector2::new(0.3, dq2), Vector2::new(u1, u2));
        // J = [1, −2 q2], J M⁻¹ Jᵀ = 1/α + 4 q2²/β, J'q' = −2 q2'².
        let a = 1.0 / alpha + 4.0 * q2 * q2 / beta;
        let (f1, f2) = (10.0 * q1 * q2, -80.0 * gamma * q2 * q2 * dq2);
        let lambda = ((f1 - u1) / alpha - 2.0 * q2 * (f2 - u2) / beta + 2.0 * dq2 * dq2) / a;
        assert_close(&plant.contact_force(&q, &qd, &u), &Vector1::new(lambda), REL, 1.0, "λ, eq. (5)");
        // K = I − Jᵀ J M⁻¹ / A.
        let k = Matrix2::new(
            1.0 - 1.0 / (alpha * a), 2.0 * q2 / (beta * a),
            2.0 * q2 / (alpha * a), 1.0 - 4.0 * q2 * q2 / (beta * a),
        );
        assert_close(&plant.projector(&q), &k, REL, 1.0, "K, eq. (6)");
        assert_close(&plant.jacobian_dot_qdot(&q, &qd), &Vector1::new(-2.0 * dq2 * dq2), REL, 1.0, "J'q'");
    }
}
