//! The laws against the paper's controllers written out by hand for its Example
//! (eq. 60-61, 65-66 and the integral surface of eq. 43-47), against the properties
//! every plant must show (the perfect model tracks the reference exactly, `B` is
//! `∂u/∂λ`), the controller types, and the `sgn` limit.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use proptest::prelude::*;

use super::super::tests::{Paper, Sphere, TwoConstraints, assert_close};
use super::super::{Reference, second_directional_derivative};
use super::{e1, e2};
use crate::{
    Ctc, CtcController, CtcGains, ForceFilter, NsVsc, NsVscController, NsVscGains, PaperTrajectory,
    Plant, RawModel, RawTangent, Real, ReferenceSample, Surface, TVsc, TVscController, TVscGains,
    Trajectory, TransformedPlant,
};

/// The largest absolute entry, at least 1.
fn scale<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    a.amax().max(1.0)
}

/// The saturation function as the paper defines it below eq. (28), by cases.
#[expect(clippy::manual_clamp, reason = "the paper's definition, kept literal")]
fn paper_sat(z: f64) -> f64 {
    if z > 1.0 {
        1.0
    } else if z < -1.0 {
        -1.0
    } else {
        z
    }
}

/// The paper's Example at nominal parameters, `α = β = γ = 1`.
const NOMINAL: Paper = Paper {
    alpha: 1.0,
    beta: 1.0,
    gamma: 1.0,
};

/// The paper's plant on its manifold: `q = (x2², x2)`, `q' = (2 x2 x2', x2')`.
fn on_manifold(x2: f64, x2_dot: f64) -> (SVector<f64, 2>, SVector<f64, 2>) {
    (
        SVector::from([x2 * x2, x2]),
        SVector::from([2.0 * x2 * x2_dot, x2_dot]),
    )
}

fn sample<const K: usize, const M: usize>(
    position: [f64; K],
    velocity: [f64; K],
    acceleration: [f64; K],
    force: [f64; M],
) -> ReferenceSample<f64, K, M> {
    ReferenceSample {
        position: SVector::from(position),
        velocity: SVector::from(velocity),
        acceleration: SVector::from(acceleration),
        force: SVector::from(force),
    }
}

fn t_vsc_gains(
    c: f64,
    epsilon1: f64,
    epsilon2: f64,
    w_hat: f64,
    g_f: f64,
    surface: Surface,
) -> TVscGains<f64, 1, 1> {
    TVscGains {
        c: SVector::from([c]),
        epsilon1,
        epsilon2,
        w_hat: SVector::from([w_hat]),
        g_f: SMatrix::from([[g_f]]),
        surface,
    }
}

fn ctc_gains(g_v: f64, g_d: f64, g_f: f64) -> CtcGains<f64, 1, 1> {
    CtcGains {
        g_v: SVector::from([g_v]),
        g_d: SVector::from([g_d]),
        g_f: SMatrix::from([[g_f]]),
    }
}

// -----------------------------------------------------------------------------
// 1. The paper's controllers written out (eq. 60-61, 65-66, 43-47).
// -----------------------------------------------------------------------------

/// The common form of eq. (60)-(61) and (65)-(66) at nominal parameters on the
/// manifold, for the bracket `v` (the computed-torque acceleration or `u_N`):
/// `u1 = 2x2 v + [G_f(λ − λ_d) − λ_d] + [10x2³ + 2x2'²]`,
/// `u2 = v − 2x2 [G_f(λ − λ_d) − λ_d] − 80x2² x2'`.
///
/// Returns `u` and the magnitude of its terms (the comparison floor).
fn paper_input(
    x2: f64,
    x2_dot: f64,
    v: f64,
    lambda: f64,
    lambda_d: f64,
    g_f: f64,
) -> (SVector<f64, 2>, f64) {
    let force = g_f * (lambda - lambda_d) - lambda_d;
    let bias1 = 10.0 * x2.powi(3) + 2.0 * x2_dot * x2_dot;
    let bias2 = 80.0 * x2 * x2 * x2_dot;
    let u1 = 2.0 * x2 * v + force + bias1;
    let u2 = v - 2.0 * x2 * force - bias2;
    let floor = 1.0
        + (2.0 * x2 * v).abs()
        + force.abs()
        + bias1.abs()
        + v.abs()
        + (2.0 * x2 * force).abs()
        + bias2.abs()
        // The transformed model sums (4x2² + 1) v and 20x2⁴ + 4x2 x2'² before D
        // cancels them.
        + 4.0 * x2 * x2 * (v.abs() + 5.0 * x2 * x2 + x2_dot * x2_dot);
    (SVector::from([u1, u2]), floor)
}

/// Eq. (60)-(61): `v = x2d'' + G_v (x2d' − x2') + G_d (x2d − x2)`.
fn check_ctc_eq_60_61(
    x2: f64,
    x2_dot: f64,
    reference: &ReferenceSample<f64, 1, 1>,
    lambda: f64,
    g_v: f64,
    g_d: f64,
    g_f: f64,
) {
    let (x2d, x2d_dot, x2d_ddot) = (
        reference.position[0],
        reference.velocity[0],
        reference.acceleration[0],
    );
    let v = x2d_ddot + g_v * (x2d_dot - x2_dot) + g_d * (x2d - x2);
    let (expected, floor) = paper_input(x2, x2_dot, v, lambda, reference.force[0], g_f);
    let (q, qd) = on_manifold(x2, x2_dot);
    let u = Reference(&NOMINAL).ctc(
        &q,
        &qd,
        &SVector::from([lambda]),
        reference,
        &ctc_gains(g_v, g_d, g_f),
    );
    assert_close(&u, &expected, floor, "CTC u against eq. (60)-(61)");
}

/// Eq. (64)-(66) (proportional surface) or eq. (43)-(47) (integral surface) with
/// the written-out `v = u_N`; returns `S/ε` so that callers can check where the
/// state lies relative to the boundary layer.
fn check_vsc_written_out(
    x2: f64,
    x2_dot: f64,
    reference: &ReferenceSample<f64, 1, 1>,
    lambda: f64,
    integral: f64,
    gains: &TVscGains<f64, 1, 1>,
    sat: fn(f64) -> f64,
) -> f64 {
    let (x2d, x2d_dot, x2d_ddot) = (
        reference.position[0],
        reference.velocity[0],
        reference.acceleration[0],
    );
    let (c, w_hat) = (gains.c[0], gains.w_hat[0]);
    let epsilon = f64::max(gains.epsilon1, gains.epsilon2 * (x2 - x2d).abs());
    let (s, v) = match gains.surface {
        Surface::Proportional => {
            let s = (x2_dot - x2d_dot) + c * (x2 - x2d);
            (
                s,
                x2d_ddot - c * (x2_dot - x2d_dot) - w_hat * sat(s / epsilon),
            )
        }
        Surface::Integral => {
            let s = (x2_dot - x2d_dot) + 2.0 * c * (x2 - x2d) + c * c * integral;
            let v = x2d_ddot
                - 2.0 * c * (x2_dot - x2d_dot)
                - c * c * (x2 - x2d)
                - w_hat * sat(s / epsilon);
            (s, v)
        }
    };
    let (expected, floor) = paper_input(x2, x2_dot, v, lambda, reference.force[0], gains.g_f[0]);
    let (q, qd) = on_manifold(x2, x2_dot);
    let u = Reference(&NOMINAL).t_vsc(
        &q,
        &qd,
        &SVector::from([lambda]),
        reference,
        &SVector::from([integral]),
        gains,
    );
    assert_close(&u, &expected, floor, "VSC u against the written-out law");
    s / epsilon
}

/// States on the boundaries exactly, in dyadic numbers so that `S` and `S/ε` are
/// computed without rounding: `S = 0` (with and without tracking error),
/// `S = ±ε` in both regimes of eq. (29) (`ε = ε2 |e|` and `ε = ε1`), and points
/// inside and outside the layer.
#[test]
fn vsc_is_eq_65_66_on_and_around_the_boundary_layer() {
    let (c, epsilon1) = (5.0, 0.015625);
    let gains = t_vsc_gains(c, epsilon1, 1.0, 16.0, 100.0, Surface::Proportional);
    let (x2d, x2d_dot) = (0.25, 0.5);
    // (e, S/ε) with ε = max(ε1, |e|).
    let cases = [
        (0.25, 0.0),
        (0.25, 1.0),
        (0.25, -1.0),
        (0.25, 0.5),
        (0.25, 4.0),
        (0.25, -8.0),
        (0.0009765625, 0.0),
        (0.0009765625, 1.0),
        (0.0009765625, -1.0),
        (-0.0009765625, 0.25),
        (-0.0009765625, -3.0),
        (0.0, 0.0),
        (0.0, 1.0),
        (0.0, -2.0),
        (-0.5, 1.0),
        (-0.5, -1.0),
    ];
    for (e, ratio) in cases {
        let epsilon = f64::max(epsilon1, e.abs());
        let x2 = x2d + e;
        let x2_dot = x2d_dot + (ratio * epsilon - c * e);
        let reference = sample([x2d], [x2d_dot], [-0.75], [3.0]);
        for lambda in [3.0, 2.5, -1.0] {
            let computed =
                check_vsc_written_out(x2, x2_dot, &reference, lambda, 0.0, &gains, paper_sat);
            assert_eq!(
                computed, ratio,
                "the case (e, S/ε) = ({e}, {ratio}) is exact"
            );
        }
    }
}

/// The integral surface on its boundaries: `S = e' + 2Ce + C² ∫e` at 0 and ±ε.
#[test]
fn integral_vsc_is_eq_43_47_on_the_boundary_layer() {
    let (c, epsilon1) = (4.0, 0.03125);
    let gains = t_vsc_gains(c, epsilon1, 1.0, 16.0, 50.0, Surface::Integral);
    let (x2d, x2d_dot) = (-0.5, 0.25);
    for (e, integral, ratio) in [
        (0.125, 0.0625, 0.0),
        (0.125, -0.25, 1.0),
        (0.125, 0.5, -1.0),
        (0.0, 0.125, 0.0),
        (0.0, -0.125, 1.0),
        (-0.25, 0.0, 2.0),
    ] {
        let epsilon = f64::max(epsilon1, e.abs());
        let x2 = x2d + e;
        let x2_dot = x2d_dot + (ratio * epsilon - 2.0 * c * e - c * c * integral);
        let reference = sample([x2d], [x2d_dot], [1.5], [3.0]);
        let computed =
            check_vsc_written_out(x2, x2_dot, &reference, 1.0, integral, &gains, paper_sat);
        assert_eq!(computed, ratio, "the case (e, ∫e, S/ε) is exact");
    }
}

/// The paper's Example gains and trajectory at a few instants and states.
#[test]
fn the_paper_example_is_eq_60_61_and_65_66() {
    let vsc = TVscGains::<f64, 1, 1>::paper_example();
    let ctc = CtcGains::<f64, 1, 1>::paper_example();
    for t in [0.0, 0.7, 2.0, 3.9] {
        let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(t);
        for (x2, x2_dot, lambda) in [(-1.0, 0.5, 3.0), (0.3, -0.9, 2.8), (0.9, 1.0, 4.5)] {
            check_ctc_eq_60_61(
                x2, x2_dot, &reference, lambda, ctc.g_v[0], ctc.g_d[0], ctc.g_f[0],
            );
            check_vsc_written_out(x2, x2_dot, &reference, lambda, 0.0, &vsc, paper_sat);
        }
    }
}

/// `S/ε` relative to the boundary layer: on it (0, ±1, ±1/2) or anywhere in ±4.
fn layer_position() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(-1.0),
        Just(0.5),
        Just(-0.5),
        -4.0..4.0_f64
    ]
}

/// The tracking error: zero, inside `ε1`, or large.
fn tracking_error() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -0.005..0.005_f64, -1.0..1.0_f64]
}

proptest! {
    #[test]
    fn ctc_is_eq_60_61(
        x2 in -1.5..1.5_f64,
        x2_dot in -2.0..2.0_f64,
        reference in (-1.5..1.5_f64, -2.0..2.0_f64, -5.0..5.0_f64, -10.0..10.0_f64),
        lambda in -10.0..10.0_f64,
        g_v in 0.0..20.0_f64,
        g_d in 0.0..50.0_f64,
        g_f in 0.0..200.0_f64,
    ) {
        let reference = sample([reference.0], [reference.1], [reference.2], [reference.3]);
        check_ctc_eq_60_61(x2, x2_dot, &reference, lambda, g_v, g_d, g_f);
    }

    /// `x2` at `x2d + e` and `x2'` placed so that `S = ratio · ε` (up to rounding).
    #[test]
    fn vsc_is_eq_65_66_and_43_47(
        x2d in -1.5..1.5_f64,
        e in tracking_error(),
        ratio in layer_position(),
        x2d_dot in -2.0..2.0_f64,
        x2d_ddot in -5.0..5.0_f64,
        lambda in -10.0..10.0_f64,
        lambda_d in -10.0..10.0_f64,
        integral in prop_oneof![Just(0.0), -1.0..1.0_f64],
        c in 0.5..10.0_f64,
        epsilon1 in 0.001..0.1_f64,
        epsilon2 in prop_oneof![Just(0.0), 0.0..2.0_f64],
        w_hat in 0.0..30.0_f64,
        g_f in 0.0..200.0_f64,
        integral_surface in any::<bool>(),
    ) {
        let surface = if integral_surface { Surface::Integral } else { Surface::Proportional };
        let gains = t_vsc_gains(c, epsilon1, epsilon2, w_hat, g_f, surface);
        let epsilon = f64::max(epsilon1, epsilon2 * e.abs());
        let surface_rest = match surface {
            Surface::Proportional => c * e,
            Surface::Integral => 2.0 * c * e + c * c * integral,
        };
        let x2_dot = x2d_dot + ratio * epsilon - surface_rest;
        let reference = sample([x2d], [x2d_dot], [x2d_ddot], [lambda_d]);
        check_vsc_written_out(
            x2d + e, x2_dot, &reference, lambda, integral, &gains, paper_sat,
        );
    }
}

// -----------------------------------------------------------------------------
// 2. With a perfect model and zero tracking error the laws realise the reference.
// -----------------------------------------------------------------------------

/// `D = ∂X/∂q`, `T = D⁻¹` and the velocity term `d²/dt² X(q + t q')` at `q`.
fn curvature<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SVector<f64, N>
where
    P: RawTangent<N, M, K>,
{
    let reference = Reference(plant);
    second_directional_derivative(|x| reference.coordinates::<_, N, M, K>(x), q, qd)
}

/// The velocity on the constraint with free rates `x2'`: `q' = T E2ᵀ x2'`
/// (`D q' = [0; x2']`).
fn consistent_velocity<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    x2_dot: &SVector<f64, K>,
) -> SVector<f64, N>
where
    P: RawTangent<N, M, K>,
{
    Reference(plant).transform(q) * e2::<N, M, K>().transpose() * x2_dot
}

/// The acceleration on the constraint with free accelerations `x2''`:
/// `q'' = T ([0; x2''] − d²/dt² X(q + t q'))` (`x'' = D q'' + d²X/dt²`).
fn consistent_acceleration<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    x2_ddot: &SVector<f64, K>,
) -> SVector<f64, N>
where
    P: RawTangent<N, M, K>,
{
    Reference(plant).transform(q)
        * (e2::<N, M, K>().transpose() * x2_ddot - curvature::<P, N, M, K>(plant, q, qd))
}

/// Solves the plant with the affine law `u = u0 + B λ` (the algebraic loop of
/// DESIGN.md without drift control):
/// `[M, −(Jᵀ + B); J, 0] [q''; λ] = [u0 − F; −γ]`. Returns `(x'', λ)` with
/// `x'' = D q'' + d²/dt² X(q + t q')`.
fn closed_loop<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u0: &SVector<f64, N>,
    b: &SMatrix<f64, N, M>,
) -> (SVector<f64, N>, SVector<f64, M>)
where
    P: RawTangent<N, M, K>,
{
    let reference = Reference(plant);
    let j = reference.jacobian(q);
    let mut kkt = DMatrix::<f64>::zeros(N + M, N + M);
    let mut rhs = DVector::<f64>::zeros(N + M);
    kkt.view_mut((0, 0), (N, N))
        .copy_from(&reference.inertia(q));
    kkt.view_mut((0, N), (N, M))
        .copy_from(&(-(j.transpose() + b)));
    kkt.view_mut((N, 0), (M, N)).copy_from(&j);
    rhs.rows_mut(0, N).copy_from(&(u0 - reference.bias(q, qd)));
    rhs.rows_mut(N, M)
        .copy_from(&(-reference.jacobian_dot_qdot(q, qd)));
    let solution = kkt.lu().solve(&rhs).expect("the closed loop is solvable");
    let qdd = SVector::<f64, N>::from_fn(|i, _| solution[i]);
    let lambda = SVector::<f64, M>::from_fn(|i, _| solution[N + i]);
    let d = reference.chart_jacobian::<N, M, K>(q);
    (d * qdd + curvature::<P, N, M, K>(plant, q, qd), lambda)
}

/// At a consistent `(q, q')` with the reference at the chart's own `(x2, x2')`
/// (zero tracking error, zero integral) and the plant as its own model:
/// - with `λ = λ_d` both laws give `Tᵀ u = F̄ + M̄ E2ᵀ x2d'' − E1ᵀ λ_d`;
/// - in closed loop with the plant they realise `x'' = [0; x2d'']` and `λ = λ_d`.
fn check_transformed_laws_track<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    x2d_ddot: &SVector<f64, K>,
    lambda_d: &SVector<f64, M>,
    vsc: &TVscGains<f64, M, K>,
    ctc: &CtcGains<f64, M, K>,
) where
    P: RawTangent<N, M, K>,
{
    let reference_plant = Reference(plant);
    let (x2, x2_dot) = reference_plant.chart(q, qd);
    let reference = ReferenceSample {
        position: x2,
        velocity: x2_dot,
        acceleration: *x2d_ddot,
        force: *lambda_d,
    };
    let t = reference_plant.transform(q);
    let (e1, e2) = (e1::<N, M>(), e2::<N, M, K>());
    let mass_bar_a = reference_plant.transformed_inertia(q) * e2.transpose() * x2d_ddot;
    let bias_bar = reference_plant.transformed_bias(q, qd);
    let expected = bias_bar + mass_bar_a - e1.transpose() * lambda_d;
    let floor = scale(&bias_bar)
        .max(scale(&mass_bar_a))
        .max(scale(lambda_d));
    let zero = SVector::<f64, K>::zeros();

    let mut x_ddot_expected = SVector::<f64, N>::zeros();
    x_ddot_expected.rows_mut(M, K).copy_from(x2d_ddot);
    let check_loop = |u0: SVector<f64, N>, b: SMatrix<f64, N, M>, what: &str| {
        let (x_ddot, lambda) = closed_loop::<P, N, M, K>(plant, q, qd, &u0, &b);
        let loop_floor = floor;
        assert_close(
            &x_ddot,
            &x_ddot_expected,
            loop_floor,
            &format!("{what}: x''"),
        );
        assert_close(&lambda, lambda_d, loop_floor, &format!("{what}: λ"));
    };

    for surface in [Surface::Proportional, Surface::Integral] {
        let gains = TVscGains { surface, ..*vsc };
        let u = reference_plant.t_vsc(q, qd, lambda_d, &reference, &zero, &gains);
        assert_close(&(t.transpose() * u), &expected, floor, "t_vsc: Tᵀ u");
        let u0 = reference_plant.t_vsc(q, qd, &SVector::zeros(), &reference, &zero, &gains);
        let b = reference_plant.t_vsc_force_sensitivity(q, qd, lambda_d, &reference, &zero, &gains);
        check_loop(u0, b, "t_vsc in closed loop");
    }
    let u = reference_plant.ctc(q, qd, lambda_d, &reference, ctc);
    assert_close(&(t.transpose() * u), &expected, floor, "ctc: Tᵀ u");
    let u0 = reference_plant.ctc(q, qd, &SVector::zeros(), &reference, ctc);
    let b = reference_plant.ctc_force_sensitivity(q, qd, lambda_d, &reference, ctc);
    check_loop(u0, b, "ctc in closed loop");
}

/// At `q = q_d`, `q' = q_d'` with `q_d''` consistent with the constraint
/// (`J q_d'' + γ = 0`) the perfect model gives `K u = M q_d'' + H`.
///
/// This holds exactly (not only up to the range of `K`): there `S = 0` and
/// `b = −q_d''`, so `R = M q_d'' + H`, and `J M⁻¹ R = J q_d'' + J M⁻¹ H =
/// J q_d'' + γ = 0` (from `J M⁻¹ K = 0` and `J M⁻¹ Jᵀ A⁻¹ γ = γ`), so `R` lies in
/// `null(J M⁻¹) = range(K)` and `K K⁺ R = R`.
fn check_ns_vsc_tracks<P: RawModel<N, M>, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
    gains: &NsVscGains<f64, N>,
) {
    let reference_plant = Reference(plant);
    let reference = ReferenceSample {
        position: *q,
        velocity: *qd,
        acceleration: *qdd,
        force: SVector::<f64, M>::repeat(3.0),
    };
    let u = reference_plant.ns_vsc(q, qd, &reference, gains);
    let m_qdd = reference_plant.inertia(q) * qdd;
    let h = reference_plant.reduced_bias(q, qd);
    let k = reference_plant.projector(q);
    let floor =
        scale(&m_qdd).max(scale(&h)) * scale(&k) * scale(&reference_plant.projector_pinv(q));
    assert_close(&(k * u), &(m_qdd + h), floor, "K u = M q_d'' + H");
}

/// The sphere at `x2 = (x1, x2)`, `q3 = √(1 − x1² − x2²) ≥ 0.3`.
fn sphere_position(x: [f64; 2]) -> SVector<f64, 3> {
    let r2 = x[0] * x[0] + x[1] * x[1];
    assert!(r2 <= 0.91);
    SVector::from([x[0], x[1], (1.0 - r2).sqrt()])
}

/// The two-constraint plant at `x2 = q3 = s`: `q1 + q2 = 1 − s`, `q1 q2 = s²`.
fn two_constraints_position(s: f64) -> SVector<f64, 3> {
    let root = ((1.0 - s).powi(2) - 4.0 * s * s).sqrt();
    SVector::from([(1.0 - s + root) / 2.0, (1.0 - s - root) / 2.0, s])
}

fn ns_vsc_gains<const N: usize>(c: f64, epsilon1: f64, epsilon2: f64) -> NsVscGains<f64, N> {
    NsVscGains {
        c: SVector::from_fn(|i, _| c + i as f64),
        epsilon1,
        epsilon2,
        m_hat: SMatrix::from_fn(|i, j| 1.0 + (i + 2 * j) as f64 / 4.0),
        n_hat: SMatrix::from_fn(|i, j| 0.5 + (2 * i + j) as f64 / 8.0),
        h_hat: SVector::from_fn(|i, _| 2.0 + i as f64),
    }
}

proptest! {
    /// The paper's plant as its own model at any parameters, on its manifold.
    #[test]
    fn paper_laws_track_with_a_perfect_model(
        alpha in 0.1..2.0_f64,
        beta in 0.1..2.0_f64,
        gamma in 0.1..2.0_f64,
        s in -1.5..1.5_f64,
        s_dot in -2.0..2.0_f64,
        s_ddot in -5.0..5.0_f64,
        lambda_d in -10.0..10.0_f64,
        c in 0.5..10.0_f64,
        g_f in 0.0..200.0_f64,
    ) {
        let plant = Paper { alpha, beta, gamma };
        let (q, qd) = on_manifold(s, s_dot);
        check_transformed_laws_track(
            &plant,
            &q,
            &qd,
            &SVector::from([s_ddot]),
            &SVector::from([lambda_d]),
            &t_vsc_gains(c, 0.01, 1.0, 16.0, g_f, Surface::Proportional),
            &ctc_gains(8.0, 32.0, g_f),
        );
        // q_d = (s², s), q_d' = (2 s s', s'), q_d'' = (2 s'² + 2 s s'', s'').
        let qdd = SVector::from([2.0 * s_dot * s_dot + 2.0 * s * s_ddot, s_ddot]);
        check_ns_vsc_tracks(&plant, &q, &qd, &qdd, &ns_vsc_gains(c, 0.01, 1.0));
    }

    #[test]
    fn sphere_laws_track_with_a_perfect_model(
        x in prop::array::uniform2(-0.67..0.67_f64),
        x_dot in prop::array::uniform2(-1.5..1.5_f64),
        x_ddot in prop::array::uniform2(-3.0..3.0_f64),
        lambda_d in -10.0..10.0_f64,
        g_f in 0.0..200.0_f64,
    ) {
        let q = sphere_position(x);
        let qd = consistent_velocity(&Sphere, &q, &SVector::from(x_dot));
        let x_ddot = SVector::from(x_ddot);
        let vsc = TVscGains {
            c: SVector::from([5.0, 2.0]),
            epsilon1: 0.01,
            epsilon2: 1.0,
            w_hat: SVector::from([16.0, 7.0]),
            g_f: SMatrix::from([[g_f]]),
            surface: Surface::Proportional,
        };
        let ctc = CtcGains {
            g_v: SVector::from([8.0, 3.0]),
            g_d: SVector::from([32.0, 9.0]),
            g_f: SMatrix::from([[g_f]]),
        };
        check_transformed_laws_track(
            &Sphere, &q, &qd, &x_ddot, &SVector::from([lambda_d]), &vsc, &ctc,
        );
        let qdd = consistent_acceleration(&Sphere, &q, &qd, &x_ddot);
        check_ns_vsc_tracks(&Sphere, &q, &qd, &qdd, &ns_vsc_gains(3.0, 0.01, 1.0));
    }

    #[test]
    fn two_constraint_laws_track_with_a_perfect_model(
        s in -0.8..0.25_f64,
        s_dot in -1.5..1.5_f64,
        s_ddot in -3.0..3.0_f64,
        lambda_d in prop::array::uniform2(-10.0..10.0_f64),
        g_f in prop::array::uniform4(-7.0..7.0_f64),
    ) {
        let q = two_constraints_position(s);
        let qd = consistent_velocity(&TwoConstraints, &q, &SVector::from([s_dot]));
        let x_ddot = SVector::from([s_ddot]);
        // Symmetric and non-negative definite, as eq. (35) requires: then `I + G_f`
        // is invertible and the closed loop determines λ.
        let root = SMatrix::<f64, 2, 2>::from_column_slice(&g_f);
        let g_f = root * root.transpose();
        let vsc = TVscGains {
            c: SVector::from([5.0]),
            epsilon1: 0.01,
            epsilon2: 1.0,
            w_hat: SVector::from([16.0]),
            g_f,
            surface: Surface::Proportional,
        };
        let ctc = CtcGains { g_v: SVector::from([8.0]), g_d: SVector::from([32.0]), g_f };
        check_transformed_laws_track(
            &TwoConstraints, &q, &qd, &x_ddot, &SVector::from(lambda_d), &vsc, &ctc,
        );
        let qdd = consistent_acceleration(&TwoConstraints, &q, &qd, &x_ddot);
        check_ns_vsc_tracks(&TwoConstraints, &q, &qd, &qdd, &ns_vsc_gains(3.0, 0.01, 1.0));
    }
}

// -----------------------------------------------------------------------------
// NsVsc against eq. (27) and (32) written out.
// -----------------------------------------------------------------------------

/// `R` of eq. (27) entry by entry, with `M⁰`, `H⁰` of the reference (tested against
/// closed forms in `reference::tests`) and the given `sat` (or `sgn`).
fn eq_27<P: RawModel<N, M>, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    reference: &ReferenceSample<f64, N, M>,
    gains: &NsVscGains<f64, N>,
    switch: impl Fn(f64, f64) -> f64,
) -> (SVector<f64, N>, f64) {
    let m0 = Reference(plant).inertia(q);
    let h0 = Reference(plant).reduced_bias(q, qd);
    let mut r = SVector::<f64, N>::zeros();
    let mut floor = 1.0_f64;
    for i in 0..N {
        let e = q[i] - reference.position[i];
        let s = gains.c[i] * e + (qd[i] - reference.velocity[i]);
        let epsilon = f64::max(gains.epsilon1, gains.epsilon2 * e.abs());
        let (mut m0_b, mut n_sum, mut m_b) = (0.0, 0.0, 0.0);
        for j in 0..N {
            let b = gains.c[j] * (qd[j] - reference.velocity[j]) - reference.acceleration[j];
            m0_b += m0[(i, j)] * b;
            n_sum += gains.n_hat[(i, j)] / 2.0;
            m_b += gains.m_hat[(i, j)] * b.abs();
            floor = floor.max((m0[(i, j)] * b).abs()).max(m_b);
        }
        let switching = switch(s, epsilon) * (m_b + gains.h_hat[i]);
        r[i] = -m0_b + h0[i] - s * n_sum - switching;
        floor = floor
            .max(h0[i].abs())
            .max((s * n_sum).abs())
            .max(switching.abs());
    }
    (r, floor)
}

/// `u = K⁺ R`, and `K u` is the orthogonal projection of `R` onto `range(K)`:
/// `Kᵀ (K u − R) = 0`.
fn check_ns_vsc_is_eq_27_32<P: RawModel<N, M>, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    reference: &ReferenceSample<f64, N, M>,
    gains: &NsVscGains<f64, N>,
    switch: impl Fn(f64, f64) -> f64,
) {
    let (r, floor) = eq_27(plant, q, qd, reference, gains, switch);
    let reference_plant = Reference(plant);
    let k_pinv = reference_plant.projector_pinv(q);
    let k = reference_plant.projector(q);
    let u = reference_plant.ns_vsc(q, qd, reference, gains);
    assert_close(&u, &(k_pinv * r), floor * scale(&k_pinv), "u = K⁺ R");
    assert_close(
        &(k.transpose() * (k * u - r)),
        &SVector::zeros(),
        floor * scale(&k) * scale(&k) * scale(&k_pinv),
        "Kᵀ (K u − R)",
    );
}

proptest! {
    #[test]
    fn ns_vsc_is_eq_27_and_32(
        x2 in -1.5..1.5_f64,
        x2_dot in -2.0..2.0_f64,
        error in prop::array::uniform2(tracking_error()),
        ratio in prop::array::uniform2(layer_position()),
        qd_ddot in prop::array::uniform2(-5.0..5.0_f64),
        c in 0.5..10.0_f64,
        epsilon1 in 0.001..0.1_f64,
        epsilon2 in 0.0..2.0_f64,
    ) {
        // q_d anywhere near the manifold, q on it, q' placed so that s_i = ratio_i ε_i.
        let (q, _) = on_manifold(x2, x2_dot);
        let gains = ns_vsc_gains::<2>(c, epsilon1, epsilon2);
        let position = q - SVector::from(error);
        let e = q - position;
        let mut velocity = SVector::<f64, 2>::zeros();
        let qd = SVector::from([2.0 * x2 * x2_dot, x2_dot]);
        for i in 0..2 {
            let epsilon = f64::max(epsilon1, epsilon2 * e[i].abs());
            velocity[i] = qd[i] + gains.c[i] * e[i] - ratio[i] * epsilon;
        }
        let reference = ReferenceSample {
            position,
            velocity,
            acceleration: SVector::from(qd_ddot),
            force: SVector::from([3.0]),
        };
        let plant = Paper { alpha: 1.3, beta: 0.7, gamma: 1.1 };
        check_ns_vsc_is_eq_27_32(&plant, &q, &qd, &reference, &gains, |s, epsilon| {
            paper_sat(s / epsilon)
        });
    }

    #[test]
    fn sphere_ns_vsc_is_eq_27_and_32(
        theta in 0.0..1.3_f64,
        psi in -3.2..3.2_f64,
        qd in prop::array::uniform3(-1.5..1.5_f64),
        position in prop::array::uniform3(-1.0..1.0_f64),
        velocity in prop::array::uniform3(-1.0..1.0_f64),
        acceleration in prop::array::uniform3(-3.0..3.0_f64),
    ) {
        let q = SVector::from([theta.sin() * psi.cos(), theta.sin() * psi.sin(), theta.cos()]);
        let reference = ReferenceSample {
            position: SVector::from(position),
            velocity: SVector::from(velocity),
            acceleration: SVector::from(acceleration),
            force: SVector::from([3.0]),
        };
        check_ns_vsc_is_eq_27_32(
            &Sphere,
            &q,
            &SVector::from(qd),
            &reference,
            &ns_vsc_gains(2.0, 0.05, 0.5),
            |s, epsilon| paper_sat(s / epsilon),
        );
    }
}

// -----------------------------------------------------------------------------
// 3. B = ∂u/∂λ.
// -----------------------------------------------------------------------------

/// `B` against the central difference `(u(λ + h e_j) − u(λ − h e_j)) / 2h`. The laws
/// are affine in `λ`, so the difference has no truncation error and a large `h`
/// keeps rounding small.
#[expect(
    clippy::too_many_arguments,
    reason = "the plant, the inputs of both laws, and their gains"
)]
fn check_force_sensitivity<P, const N: usize, const M: usize, const K: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    lambda: &SVector<f64, M>,
    reference: &ReferenceSample<f64, K, M>,
    integral: &SVector<f64, K>,
    vsc: &TVscGains<f64, M, K>,
    ctc: &CtcGains<f64, M, K>,
) where
    P: RawTangent<N, M, K>,
{
    let reference_plant = Reference(plant);
    let h = 0.5;
    let central = |u: &dyn Fn(&SVector<f64, M>) -> SVector<f64, N>| {
        let mut b = SMatrix::<f64, N, M>::zeros();
        let mut floor = 1.0_f64;
        for j in 0..M {
            let mut step = SVector::<f64, M>::zeros();
            step[j] = h;
            let (plus, minus) = (u(&(lambda + step)), u(&(lambda - step)));
            floor = floor.max(plus.amax()).max(minus.amax());
            b.set_column(j, &((plus - minus) / (2.0 * h)));
        }
        (b, floor / h)
    };
    for surface in [Surface::Proportional, Surface::Integral] {
        let gains = TVscGains { surface, ..*vsc };
        let (expected, floor) =
            central(&|lambda| reference_plant.t_vsc(q, qd, lambda, reference, integral, &gains));
        let b = reference_plant.t_vsc_force_sensitivity(q, qd, lambda, reference, integral, &gains);
        assert_close(&b, &expected, floor, "t_vsc: B against ∂u/∂λ");
    }
    let (expected, floor) = central(&|lambda| reference_plant.ctc(q, qd, lambda, reference, ctc));
    let b = reference_plant.ctc_force_sensitivity(q, qd, lambda, reference, ctc);
    assert_close(&b, &expected, floor, "ctc: B against ∂u/∂λ");
}

proptest! {
    #[test]
    fn force_sensitivity_is_the_derivative_in_lambda(
        paper_q in prop::array::uniform2(-1.0..1.0_f64),
        sphere_angles in (0.0..1.3_f64, -3.2..3.2_f64),
        two_q in prop::array::uniform3(-1.0..1.0_f64),
        gap in prop_oneof![0.2..1.0_f64, -1.0..-0.2_f64],
        qd in prop::array::uniform3(-1.5..1.5_f64),
        lambda in prop::array::uniform2(-10.0..10.0_f64),
        reference in prop::array::uniform4(-2.0..2.0_f64),
        integral in prop::array::uniform2(-1.0..1.0_f64),
        g_f in prop::array::uniform4(0.0..200.0_f64),
    ) {
        let [r0, r1, r2, r3] = reference;
        let vsc1 = t_vsc_gains(5.0, 0.01, 1.0, 16.0, g_f[0], Surface::Proportional);
        let ctc1 = ctc_gains(8.0, 32.0, g_f[0]);
        // The paper's plant, off the manifold.
        check_force_sensitivity(
            &Paper { alpha: 2.0, beta: 2.0, gamma: 2.0 },
            &SVector::from(paper_q),
            &SVector::from([qd[0], qd[1]]),
            &SVector::from([lambda[0]]),
            &sample([r0], [r1], [r2], [r3]),
            &SVector::from([integral[0]]),
            &vsc1,
            &ctc1,
        );
        // The sphere: two free coordinates.
        let (theta, psi) = sphere_angles;
        let q = SVector::from([theta.sin() * psi.cos(), theta.sin() * psi.sin(), theta.cos()]);
        check_force_sensitivity(
            &Sphere,
            &q,
            &SVector::from(qd),
            &SVector::from([lambda[0]]),
            &sample([r0, r1], [r2, r3], [r1, r0], [r3]),
            &SVector::from(integral),
            &TVscGains {
                c: SVector::from([5.0, 2.0]),
                epsilon1: 0.01,
                epsilon2: 1.0,
                w_hat: SVector::from([16.0, 4.0]),
                g_f: SMatrix::from([[g_f[1]]]),
                surface: Surface::Proportional,
            },
            &CtcGains {
                g_v: SVector::from([8.0, 1.0]),
                g_d: SVector::from([32.0, 2.0]),
                g_f: SMatrix::from([[g_f[1]]]),
            },
        );
        // Two constraints: a 3 x 2 B, with a non-symmetric G_f.
        let q = SVector::from([two_q[1] + gap, two_q[1], two_q[2]]);
        let g_f = SMatrix::<f64, 2, 2>::from_column_slice(&g_f);
        check_force_sensitivity(
            &TwoConstraints,
            &q,
            &SVector::from(qd),
            &SVector::from(lambda),
            &sample([r0], [r1], [r2], [r3, r2]),
            &SVector::from([integral[1]]),
            &TVscGains {
                c: SVector::from([5.0]),
                epsilon1: 0.01,
                epsilon2: 1.0,
                w_hat: SVector::from([16.0]),
                g_f,
                surface: Surface::Proportional,
            },
            &CtcGains { g_v: SVector::from([8.0]), g_d: SVector::from([32.0]), g_f },
        );
    }
}

// -----------------------------------------------------------------------------
// 4. The controllers.
// -----------------------------------------------------------------------------

/// A state of the paper's plant near the Example's trajectory at `t`.
fn paper_state(t: f64) -> (SVector<f64, 2>, SVector<f64, 2>) {
    on_manifold(
        -0.95 + 0.45 * t + 0.1 * (3.0 * t).sin(),
        0.5 + 0.2 * t.cos(),
    )
}

#[test]
fn t_vsc_controller_integrates_the_error_and_the_integral_surface_uses_it() {
    let plant = Paper {
        alpha: 1.2,
        beta: 0.9,
        gamma: 1.1,
    };
    let reference_plant = Reference(&plant);
    for surface in [Surface::Proportional, Surface::Integral] {
        // A boundary layer wide enough that `S` stays inside it: outside, `u` does
        // not depend on `S` (hence on ∫e) at all.
        let gains = TVscGains {
            surface,
            epsilon1: 100.0,
            ..TVscGains::paper_example()
        };
        let dt = 0.01;
        let mut controller = TVscController::new(reference_plant, gains, dt).unwrap();
        assert_eq!(controller.integral, SVector::<f64, 1>::zeros());
        let lambda = SVector::from([2.9]);
        let mut integral = SVector::<f64, 1>::zeros();
        // The deadbeat force filter from the first reading: λf ← λf + (λ − λf) / (1 + G_f).
        let mut filtered = lambda;
        for step in 0..50 {
            let t = f64::from(step) * dt;
            let (q, qd) = paper_state(t);
            let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(t);
            let before = controller.integral;
            assert_eq!(before, integral);
            let u = controller.step(&q, &qd, &lambda, &reference);
            filtered[0] += (lambda[0] - filtered[0]) / 101.0; // stays at λ
            assert!((controller.force_loop().filtered().unwrap() - filtered).amax() < 1e-15);
            let filtered = controller.force_loop().filtered().unwrap();
            // u uses the integral up to the start of the step and the filtered force.
            let expected = reference_plant.t_vsc(&q, &qd, &filtered, &reference, &before, &gains);
            assert_eq!(
                u, expected,
                "step {step}: u is t_vsc at the integral so far"
            );
            let without =
                reference_plant.t_vsc(&q, &qd, &filtered, &reference, &SVector::zeros(), &gains);
            match surface {
                Surface::Proportional => assert_eq!(u, without, "the integral is ignored"),
                Surface::Integral if step > 0 => {
                    assert_ne!(u, without, "step {step}: the integral surface uses ∫e")
                }
                Surface::Integral => {}
            }
            // ∫e advances by (x2 − x2d) dt, x2 = q2 for the paper's plant.
            integral[0] += (q[1] - reference.position[0]) * dt;
            assert_eq!(controller.integral, integral, "step {step}: ∫(x2 − x2d) dt");
        }
        assert!(
            integral[0].abs() > 1e-3,
            "the test accumulates a visible integral"
        );
    }
}

#[test]
fn ctc_and_ns_vsc_controllers_step_their_laws() {
    let plant = Paper {
        alpha: 1.2,
        beta: 0.9,
        gamma: 1.1,
    };
    let reference_plant = Reference(&plant);
    let ctc_gains = CtcGains::paper_example();
    let ns_gains = ns_vsc_gains::<2>(5.0, 0.01, 1.0);
    // The raw reading (a = 1) is stable for G_f < 1, and then u is the law at λ.
    let ctc_gains = CtcGains {
        g_f: SMatrix::from([[0.5]]),
        ..ctc_gains
    };
    let mut ctc = CtcController::with_force_filter(
        reference_plant,
        ctc_gains,
        1e-3,
        ForceFilter::Coefficient(1.0),
    )
    .unwrap();
    let mut ns_vsc = NsVscController::new(reference_plant, ns_gains).unwrap();
    for t in [0.0, 0.5, 1.7, 3.2] {
        let (q, qd) = paper_state(t);
        let lambda = SVector::from([3.0 + 0.1 * t]);
        let x_reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(t);
        let q_reference: ReferenceSample<f64, 2, 1> = PaperTrajectory.sample(t);
        assert_eq!(
            ctc.step(&q, &qd, &lambda, &x_reference),
            reference_plant.ctc(&q, &qd, &lambda, &x_reference, &ctc_gains),
        );
        assert_eq!(
            ns_vsc.step(&q, &qd, &q_reference),
            reference_plant.ns_vsc(&q, &qd, &q_reference, &ns_gains),
        );
    }
}

// -----------------------------------------------------------------------------
// 5. The sgn limit, ε1 = ε2 = 0.
// -----------------------------------------------------------------------------

/// `sgn` of eq. (17): 0 exactly at 0.
fn sgn(s: f64) -> f64 {
    Real::sign(s)
}

#[test]
fn zero_boundary_layer_switches_with_the_sign_of_s() {
    let (x2d, x2d_dot) = (0.25, 0.5);
    for surface in [Surface::Proportional, Surface::Integral] {
        let gains = t_vsc_gains(5.0, 0.0, 0.0, 16.0, 100.0, surface);
        let k = 1.0 + surface.weight::<f64>();
        let integral = 0.0625 * surface.weight::<f64>();
        // (e, S) with S exactly 0 (with and without tracking error), tiny, and large.
        for (e, s) in [
            (0.0, 0.0),
            (0.25, 0.0),
            (-0.5, 0.0),
            (0.0, 1e-12),
            (0.0, -1e-12),
            (0.25, 0.5),
            (0.25, -0.5),
            (-0.5, 3.0),
        ] {
            let x2_dot = x2d_dot + (s - k * 5.0 * e - 25.0 * integral);
            let reference = sample([x2d], [x2d_dot], [0.5], [3.0]);
            let lambda = 3.25;
            check_vsc_written_out(x2d + e, x2_dot, &reference, lambda, integral, &gains, sgn);
            // The switching term alone: the difference from Ŵ = 0 is −Ŵ sgn(S) M̄ E2ᵀ
            // mapped by Dᵀ, whose second entry for the paper's plant is −Ŵ sgn(S).
            let (q, qd) = on_manifold(x2d + e, x2_dot);
            let law = |w_hat: f64| {
                Reference(&NOMINAL).t_vsc(
                    &q,
                    &qd,
                    &SVector::from([lambda]),
                    &reference,
                    &SVector::from([integral]),
                    &TVscGains {
                        w_hat: SVector::from([w_hat]),
                        ..gains
                    },
                )
            };
            let switched = law(16.0) - law(0.0);
            let computed_s = (x2_dot - x2d_dot) + k * 5.0 * e + 25.0 * integral;
            assert_close(
                &SVector::from([switched[1]]),
                &SVector::from([-16.0 * sgn(computed_s)]),
                100.0,
                "−Ŵ sgn(S)",
            );
            if s == 0.0 {
                assert_eq!(computed_s, 0.0, "the case S = 0 is exact");
                assert_eq!(
                    switched,
                    SVector::<f64, 2>::zeros(),
                    "no switching at S = 0"
                );
            }
        }
    }
}

#[test]
fn zero_boundary_layer_in_ns_vsc_switches_with_the_sign_of_s() {
    let gains = ns_vsc_gains::<2>(4.0, 0.0, 0.0);
    let (q, qd) = on_manifold(0.5, -0.25);
    // s = C e + e' per coordinate: exactly 0, positive, and negative.
    for (e, s) in [
        ([0.0, 0.0], [0.0, 0.0]),
        ([0.125, -0.25], [0.0, 0.0]),
        ([0.125, 0.0], [0.5, -0.0]),
        ([0.0, -0.25], [-1e-9, 2.0]),
    ] {
        let (e, s) = (SVector::from(e), SVector::from(s));
        let reference = ReferenceSample {
            position: q - e,
            velocity: qd - (s - gains.c.component_mul(&e)),
            acceleration: SVector::from([0.5, -1.0]),
            force: SVector::from([3.0]),
        };
        check_ns_vsc_is_eq_27_32(&NOMINAL, &q, &qd, &reference, &gains, |s, _| sgn(s));
    }
}
