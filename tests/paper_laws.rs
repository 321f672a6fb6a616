//! The paper's own formulas for its Example, written out by hand, as the third witness
//! for the generated laws: CTC eq. (60)-(61), VSC eq. (65)-(66) with the typo of eq. (65)
//! fixed (`2 x2^2` is `2 x2'^2`), at the nominal parameters on the constraint manifold;
//! and the laws' defining properties on a perfect model.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use common::tolerance::assert_close;
use proptest::prelude::*;
use vsc::nalgebra::{Matrix1, Matrix2, SVector, Vector1, Vector2};
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, Plant, ReferenceSample, Surface, TVsc, TVscGains,
    TransformedPlant,
};

const REL: f64 = 1e-12;

/// sat(z) = min(1, max(−1, z)), eq. (30).
fn sat(z: f64) -> f64 {
    z.clamp(-1.0, 1.0)
}

prop_compose! {
    /// A state on the manifold (q1 = x2², q1' = 2 x2 x2'), a reference, and λ.
    fn example()(
        x2 in -1.0..1.0,
        dx2 in -1.0..1.0,
        x2d in -1.0..1.0,
        dx2d in -1.0..1.0,
        ddx2d in -1.0..1.0,
        lambda in 0.0..6.0,
        lambda_d in 0.0..6.0,
    ) -> (f64, f64, ReferenceSample<f64, 1, 1>, f64) {
        let reference = ReferenceSample {
            position: Vector1::new(x2d),
            velocity: Vector1::new(dx2d),
            acceleration: Vector1::new(ddx2d),
            force: Vector1::new(lambda_d),
        };
        (x2, dx2, reference, lambda)
    }
}

fn state(x2: f64, dx2: f64) -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(x2 * x2, x2), Vector2::new(2.0 * x2 * dx2, dx2))
}

/// u1, u2 of eq. (60)-(61) and (65)-(66) for the bracket `v` they share.
fn example_law(x2: f64, dx2: f64, v: f64, g_f: f64, lambda: f64, lambda_d: f64) -> Vector2<f64> {
    let force = g_f * (lambda - lambda_d) - lambda_d;
    Vector2::new(
        2.0 * x2 * v + force + (10.0 * x2.powi(3) + 2.0 * dx2 * dx2),
        v - 2.0 * x2 * force - 80.0 * x2 * x2 * dx2,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn ctc_is_eq_60_61((x2, dx2, r, lambda) in example(), g_v in 0.0..20.0, g_d in 0.0..50.0, g_f in 0.0..200.0) {
        let plant = PaperPlant::default();
        let gains = CtcGains { g_v: Vector1::new(g_v), g_d: Vector1::new(g_d), g_f: Matrix1::new(g_f) };
        let (q, qd) = state(x2, dx2);
        let (x2d, dx2d, ddx2d) = (r.position[0], r.velocity[0], r.acceleration[0]);
        let v = ddx2d + g_v * (dx2d - dx2) + g_d * (x2d - x2);
        let expected = example_law(x2, dx2, v, g_f, lambda, r.force[0]);
        let u = plant.ctc(&q, &qd, &Vector1::new(lambda), &r, &gains);
        assert_close(&u, &expected, REL, 1.0, "CTC, eq. (60)-(61)");
        let b = plant.ctc_force_sensitivity(&q, &qd, &Vector1::new(lambda), &r, &gains);
        assert_close(&b, &Vector2::new(g_f, -2.0 * x2 * g_f), REL, 1.0, "∂u/∂λ of eq. (60)-(61)");
    }

    #[test]
    fn vsc_is_eq_65_66(
        (x2, dx2, r, lambda) in example(),
        c in 0.5..10.0,
        epsilon1 in 0.001..0.1f64,
        epsilon2 in 0.0..2.0f64,
        w_hat in 0.0..30.0,
        g_f in 0.0..200.0,
        edge in prop_oneof![Just(None), Just(Some(0.0)), Just(Some(1.0)), Just(Some(-1.0)), Just(Some(30.0))],
    ) {
        let plant = PaperPlant::default();
        let (q, qd) = state(x2, dx2);
        let (x2d, ddx2d) = (r.position[0], r.acceleration[0]);
        let epsilon = epsilon1.max(epsilon2 * (x2 - x2d).abs());
        // Put S = (x2' − x2d') + c (x2 − x2d) at `edge` × ε when asked.
        let dx2d = match edge {
            None => r.velocity[0],
            Some(k) => dx2 + c * (x2 - x2d) - k * epsilon,
        };
        let r = ReferenceSample { velocity: Vector1::new(dx2d), ..r };
        let s = (dx2 - dx2d) + c * (x2 - x2d);
        let v = ddx2d - c * (dx2 - dx2d) - w_hat * sat(s / epsilon);
        let expected = example_law(x2, dx2, v, g_f, lambda, r.force[0]);
        let gains = TVscGains {
            c: Vector1::new(c),
            epsilon1,
            epsilon2,
            w_hat: Vector1::new(w_hat),
            g_f: Matrix1::new(g_f),
            surface: Surface::Proportional,
        };
        let u = plant.t_vsc(&q, &qd, &Vector1::new(lambda), &r, &Vector1::new(0.7), &gains);
        assert_close(&u, &expected, REL, 1.0, "VSC, eq. (65)-(66)");
    }

    #[test]
    fn perfect_tracking_gives_the_nominal_feed_forward(
        (x2, dx2, r, _) in example(),
        integral in -1.0..1.0,
        integral_surface in any::<bool>(),
        alpha in 0.1..2.0,
        beta in 0.1..2.0,
        gamma in 0.1..2.0,
    ) {
        // Zero tracking error: the reference is where the plant is.
        let plant = PaperPlant { alpha, beta, gamma };
        let (q, qd) = state(x2, dx2);
        let r = ReferenceSample { position: Vector1::new(x2), velocity: Vector1::new(dx2), ..r };
        let lambda = r.force;
        let (t, m_bar, f_bar) = (plant.transform(&q), plant.transformed_inertia(&q), plant.transformed_bias(&q, &qd));
        // Tᵀ u = F̄ + M̄ E2ᵀ x2d'' − E1ᵀ λ_d.
        let expected = f_bar + m_bar * Vector2::new(0.0, r.acceleration[0]) - Vector2::new(r.force[0], 0.0);
        let surface = if integral_surface { Surface::Integral } else { Surface::Proportional };
        let mut vsc = TVscGains::paper_example();
        vsc.surface = surface;
        // With the integral surface S = 2C·0 + C²∫e is not zero unless ∫e is.
        let integral = Vector1::new(if integral_surface { 0.0 } else { integral });
        let u = plant.t_vsc(&q, &qd, &lambda, &r, &integral, &vsc);
        assert_close(&(t.transpose() * u), &expected, 1e-11, 1.0, "Tᵀ u of t_vsc");
        let u = plant.ctc(&q, &qd, &lambda, &r, &CtcGains::paper_example());
        assert_close(&(t.transpose() * u), &expected, 1e-11, 1.0, "Tᵀ u of ctc");
    }

    #[test]
    fn ns_vsc_on_a_consistent_trajectory_with_zero_error_realises_m_qdd_plus_h(
        s in -1.0..1.0,
        ds in -1.0..1.0,
        dds in -1.0..1.0,
        alpha in 0.1..2.0,
        beta in 0.1..2.0,
        gamma in 0.1..2.0,
        bounds in prop::array::uniform4(0.0..5.0),
    ) {
        // q_d = (s², s) satisfies φ = 0 to second order: q_d'' = (2 s'² + 2 s s'', s'').
        let plant = PaperPlant { alpha, beta, gamma };
        let q = Vector2::new(s * s, s);
        let qd = Vector2::new(2.0 * s * ds, ds);
        let qdd = Vector2::new(2.0 * ds * ds + 2.0 * s * dds, dds);
        let reference = ReferenceSample { position: q, velocity: qd, acceleration: qdd, force: Vector1::new(3.0) };
        let gains = NsVscGains {
            c: Vector2::new(5.0, 5.0),
            epsilon1: 0.01,
            epsilon2: 1.0,
            m_hat: Matrix2::from_element(bounds[0]),
            n_hat: Matrix2::from_element(bounds[1]),
            h_hat: Vector2::new(bounds[2], bounds[3]),
        };
        let u = plant.ns_vsc(&q, &qd, &reference, &gains);
        let expected = plant.inertia(&q) * qdd + plant.reduced_bias(&q, &qd);
        assert_close(&(plant.projector(&q) * u), &expected, 1e-11, 1.0, "K u = M q_d'' + H");
    }
}

#[test]
fn epsilon_zero_is_the_pure_sign_law_with_sign_zero_at_zero() {
    let plant = PaperPlant::default();
    let (q, qd) = state(0.4, 0.2);
    let mut gains = TVscGains::paper_example();
    gains.epsilon1 = 0.0;
    gains.epsilon2 = 0.0;
    let lambda = Vector1::new(3.0);
    // x2 = x2d and x2' = x2d': S = 0 exactly, so sgn(S) = 0 and u_N = x2d''.
    let on = ReferenceSample {
        position: Vector1::new(0.4),
        velocity: Vector1::new(0.2),
        acceleration: Vector1::new(0.0),
        force: lambda,
    };
    let integral = SVector::<f64, 1>::zeros();
    let u = plant.t_vsc(&q, &qd, &lambda, &on, &integral, &gains);
    let expected = example_law(0.4, 0.2, 0.0, 100.0, 3.0, 3.0);
    assert_close(&u, &expected, REL, 1.0, "sgn(0) = 0");
    // A tiny positive S switches the full bound: sgn(S) = 1.
    let off = ReferenceSample {
        velocity: Vector1::new(0.2 - 1e-9),
        ..on
    };
    let u = plant.t_vsc(&q, &qd, &lambda, &off, &integral, &gains);
    let expected = example_law(0.4, 0.2, -5.0 * 1e-9 - 16.0, 100.0, 3.0, 3.0);
    assert_close(&u, &expected, 1e-9, 1.0, "sgn(S > 0) = 1");
}
