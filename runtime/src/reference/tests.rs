//! Tests of the reference against closed forms worked out by hand (each one derived in
//! the comment above it) and against identities that hold for any plant.

use nalgebra::{Const, DMatrix, DVector, SMatrix, SVector};
use num_dual::{Dual2, Dual2Vec, Dual64, DualSVec64, HyperDual64};
use proptest::prelude::*;

use super::svd::JacobiSvd;
use super::{PINV_RELATIVE_TOLERANCE, Reference};
use crate::{
    DynamicsReader, ModelScalar, Plant, RawMatrices, RawModel, RawTangent, TransformedPlant,
};

/// The relative tolerance of every comparison.
const REL: f64 = 1e-12;

/// `|actual_ij − expected_ij| ≤ REL · max(|expected_ij|, floor)` for every entry.
///
/// `floor` is the magnitude of the quantity being compared (so that an expected zero
/// is compared with an absolute tolerance on that scale).
#[track_caller]
pub(super) fn assert_close<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    floor: f64,
    what: &str,
) {
    for i in 0..R {
        for j in 0..C {
            let (a, e) = (actual[(i, j)], expected[(i, j)]);
            let tolerance = REL * e.abs().max(floor);
            assert!(
                (a - e).abs() <= tolerance,
                "{what}[({i}, {j})]: got {a:e}, expected {e:e} (difference {:e} > {tolerance:e})\n\
                 actual: {actual}expected: {expected}",
                (a - e).abs(),
            );
        }
    }
}

/// [`assert_close`] for scalars.
#[track_caller]
fn assert_close_scalar(actual: f64, expected: f64, floor: f64, what: &str) {
    assert_close(
        &SMatrix::<f64, 1, 1>::new(actual),
        &SMatrix::<f64, 1, 1>::new(expected),
        floor,
        what,
    );
}

/// The largest absolute entry, at least 1 (the scale of an expected zero).
fn scale<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    a.amax().max(1.0)
}

fn dynamic<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, a.as_slice())
}

fn fixed<const R: usize, const C: usize>(a: &DMatrix<f64>) -> SMatrix<f64, R, C> {
    assert_eq!(a.shape(), (R, C));
    SMatrix::from_column_slice(a.as_slice())
}

fn inverse(a: DMatrix<f64>) -> DMatrix<f64> {
    a.try_inverse().expect("test matrix is invertible")
}

// ---------------------------------------------------------------------------------
// The plants.
// ---------------------------------------------------------------------------------

/// The paper's example, eq. (52)-(54): `M = diag(α, β)`,
/// `F = [10 q1 q2, −80 γ q2² q2']`, `φ = q1 − q2²`, `X2 = q2`.
#[derive(Debug)]
pub(super) struct Paper {
    pub(super) alpha: f64,
    pub(super) beta: f64,
    pub(super) gamma: f64,
}

impl RawMatrices<2> for Paper {
    fn raw_inertia<S: ModelScalar>(&self, _q: [S; 2]) -> [[S; 2]; 2] {
        let zero = S::from_f64(0.0);
        [
            [S::from_f64(self.alpha), zero],
            [zero, S::from_f64(self.beta)],
        ]
    }
    fn raw_bias<S: ModelScalar>(&self, q: [S; 2], qd: [S; 2]) -> [S; 2] {
        [
            S::from_f64(10.0) * q[0] * q[1],
            -S::from_f64(80.0 * self.gamma) * q[1].powi(2) * qd[1],
        ]
    }
}

impl RawModel<2, 1> for Paper {
    fn raw_constraint<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        [q[0] - q[1].powi(2)]
    }
    fn read_dynamics<D: DynamicsReader<2>>(&self, reader: D) -> D::Output {
        reader.matrices(self)
    }
}

impl RawTangent<2, 1, 1> for Paper {
    fn raw_tangent<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        [q[1]]
    }
}

/// A point on the unit sphere, `φ = |q|² − 1`, `X2 = (q1, q2)`, with a coupled,
/// configuration-dependent inertia (symmetric and diagonally dominant for `|q3| ≤ 1`)
/// and a bias that uses every operation of [`ModelScalar`].
pub(super) struct Sphere;

impl RawMatrices<3> for Sphere {
    fn raw_inertia<S: ModelScalar>(&self, q: [S; 3]) -> [[S; 3]; 3] {
        let c = |x: f64| S::from_f64(x);
        let m12 = c(0.3) * q[1].cos();
        let m23 = c(0.1) * q[2];
        [
            [c(2.0) + q[0].sin().powi(2), m12, c(0.0)],
            [m12, c(2.0), m23],
            [c(0.0), m23, c(1.5)],
        ]
    }
    fn raw_bias<S: ModelScalar>(&self, q: [S; 3], qd: [S; 3]) -> [S; 3] {
        let c = |x: f64| S::from_f64(x);
        [
            qd[1] * qd[2] * q[0].sin(),
            (c(0.1) * q[0]).exp() * qd[0].powi(2) + q[0].abs(),
            (c(2.0) + q[2].powi(2)).ln()
                + (c(1.0) + q[1].powi(2)).sqrt()
                + (c(0.1) * q[2]).tan()
                + (c(1.5) + q[0]).powf(c(1.5))
                + q[1].powf(c(2.0))
                - c(9.81),
        ]
    }
}

impl RawModel<3, 1> for Sphere {
    fn raw_constraint<S: ModelScalar>(&self, q: [S; 3]) -> [S; 1] {
        [q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - S::from_f64(1.0)]
    }
    fn read_dynamics<D: DynamicsReader<3>>(&self, reader: D) -> D::Output {
        reader.matrices(self)
    }
}

impl RawTangent<3, 1, 2> for Sphere {
    fn raw_tangent<S: ModelScalar>(&self, q: [S; 3]) -> [S; 2] {
        [q[0], q[1]]
    }
}

/// Two constraints on three coordinates: `φ = [q1 + q2 + q3 − 1, q1 q2 − q3²]`,
/// `X2 = q3`, constant non-diagonal inertia.
pub(super) struct TwoConstraints;

impl RawMatrices<3> for TwoConstraints {
    fn raw_inertia<S: ModelScalar>(&self, _q: [S; 3]) -> [[S; 3]; 3] {
        let c = |x: f64| S::from_f64(x);
        [
            [c(2.0), c(0.5), c(0.0)],
            [c(0.5), c(1.0), c(0.2)],
            [c(0.0), c(0.2), c(3.0)],
        ]
    }
    fn raw_bias<S: ModelScalar>(&self, q: [S; 3], qd: [S; 3]) -> [S; 3] {
        let c = |x: f64| S::from_f64(x);
        [q[1] * qd[2], c(-2.0) * qd[0] * qd[1], c(9.81) + q[0]]
    }
}

impl RawModel<3, 2> for TwoConstraints {
    fn raw_constraint<S: ModelScalar>(&self, q: [S; 3]) -> [S; 2] {
        [
            q[0] + q[1] + q[2] - S::from_f64(1.0),
            q[0] * q[1] - q[2].powi(2),
        ]
    }
    fn read_dynamics<D: DynamicsReader<3>>(&self, reader: D) -> D::Output {
        reader.matrices(self)
    }
}

impl RawTangent<3, 2, 1> for TwoConstraints {
    fn raw_tangent<S: ModelScalar>(&self, q: [S; 3]) -> [S; 1] {
        [q[2]]
    }
}

// ---------------------------------------------------------------------------------
// Identities that hold for every plant.
// ---------------------------------------------------------------------------------

/// `K Jᵀ = 0`, `K² = K`, the four Penrose conditions of `K⁺`, `K⁺` equal to the
/// closed form of DESIGN.md, and the KKT system of eq. (1) and (4):
/// `[M, −Jᵀ; J, 0] [q''; λ] = [u − F; −γ]` gives `λ` = `contact_force` and
/// `M q'' + H = K u` (eq. 7).
///
/// Returns `(q'', λ)` from the KKT solve.
fn check_nonsingular_model<P: RawModel<N, M>, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u: &SVector<f64, N>,
) -> (SVector<f64, N>, SVector<f64, M>) {
    let reference = Reference(plant);
    let mass = reference.inertia(q);
    let bias = reference.bias(q, qd);
    let j = reference.jacobian(q);
    let gamma = reference.jacobian_dot_qdot(q, qd);
    let k = reference.projector(q);
    let k_pinv = reference.projector_pinv(q);
    let h = reference.reduced_bias(q, qd);
    let lambda = reference.contact_force(q, qd, u);

    let k_scale = scale(&k);
    assert_close(
        &(k * j.transpose()),
        &SMatrix::zeros(),
        k_scale * scale(&j),
        "K Jᵀ",
    );
    assert_close(&(k * k), &k, k_scale * k_scale, "K²");
    let kk = k * k_pinv;
    let kpk = k_pinv * k;
    let p_scale = k_scale * scale(&k_pinv);
    assert_close(&(kk * k), &k, p_scale * k_scale, "K K⁺ K");
    assert_close(
        &(kpk * k_pinv),
        &k_pinv,
        p_scale * scale(&k_pinv),
        "K⁺ K K⁺",
    );
    assert_close(&kk.transpose(), &kk, p_scale, "(K K⁺)ᵀ");
    assert_close(&kpk.transpose(), &kpk, p_scale, "(K⁺ K)ᵀ");

    // The closed form of DESIGN.md: K⁺ = (I − Jᵀ(JJᵀ)⁻¹J)(I − WJᵀ(JW²Jᵀ)⁻¹JW), W = M⁻¹.
    let (jd, w) = (dynamic(&j), inverse(dynamic(&mass)));
    let identity = DMatrix::<f64>::identity(N, N);
    let null_j = &identity - jd.transpose() * inverse(&jd * jd.transpose()) * &jd;
    let jw = &jd * &w;
    let range_k = &identity - &w * jd.transpose() * inverse(&jw * jw.transpose()) * &jw;
    let closed: SMatrix<f64, N, N> = fixed(&(null_j * range_k));
    assert_close(
        &k_pinv,
        &closed,
        scale(&closed),
        "K⁺ against the closed form",
    );

    // The KKT system, assembled and solved independently of the reference's route.
    let mut kkt = DMatrix::<f64>::zeros(N + M, N + M);
    let mut rhs = DVector::<f64>::zeros(N + M);
    kkt.view_mut((0, 0), (N, N)).copy_from(&mass);
    kkt.view_mut((0, N), (N, M)).copy_from(&(-j.transpose()));
    kkt.view_mut((N, 0), (M, N)).copy_from(&j);
    rhs.rows_mut(0, N).copy_from(&(u - bias));
    rhs.rows_mut(N, M).copy_from(&(-gamma));
    let solution = kkt.lu().solve(&rhs).expect("the KKT matrix is invertible");
    let qdd = SVector::<f64, N>::from_fn(|i, _| solution[i]);
    let lambda_kkt = SVector::<f64, M>::from_fn(|i, _| solution[N + i]);

    assert_close(
        &lambda,
        &lambda_kkt,
        scale(&lambda_kkt),
        "λ against the KKT solve",
    );
    let ku = k * u;
    assert_close(
        &(mass * qdd + h),
        &ku,
        scale(&ku).max(scale(&(mass * qdd))).max(scale(&h)),
        "M q'' + H = K u",
    );
    (qdd, lambda_kkt)
}

/// `J T = E1`, `T` the inverse of `D = ∂X/∂q`, the chart against the declared `X2`, and
/// the transformed equation of motion `M̄ x'' + F̄ = Tᵀ u + E1ᵀ λ` (eq. 8-9) with `q''`
/// and `λ` from the KKT solve and `x'' = D q'' + q'ᵀ ∇²X q'` (the Hessians by
/// `num_dual::hessian`, not the reference's directional derivative). The first `M`
/// entries of that `x''` are `φ'' = J q'' + γ = 0`.
fn check_transformed_model<P, const N: usize, const M: usize, const P_: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u: &SVector<f64, N>,
) where
    P: RawTangent<N, M, P_>,
{
    let (qdd, lambda) = check_nonsingular_model(plant, q, qd, u);
    let reference = Reference(plant);
    let j = reference.jacobian(q);
    let t = reference.transform(q);
    let mass_bar = reference.transformed_inertia(q);
    let bias_bar = reference.transformed_bias(q, qd);
    let (x2, x2d) = reference.chart(q, qd);

    let e1 = SMatrix::<f64, M, N>::from_fn(|i, k| if i == k { 1.0 } else { 0.0 });
    assert_close(&(j * t), &e1, scale(&j) * scale(&t), "J T = E1");
    let declared_x2 = SVector::from(plant.raw_tangent(super::array(q)));
    assert_close(&x2, &declared_x2, scale(&declared_x2), "x2 = X2(q)");
    // x2' as the first derivative of X2 along q' on Dual2, a route the chart does not use.
    let along = num_dual::second_derivative(
        |s: Dual2<f64>| plant.raw_tangent(core::array::from_fn(|i| Dual2::from(q[i]) + s * qd[i])),
        0.0,
    );
    let x2d_expected = SVector::from(along.map(|(_, d1, _)| d1));
    assert_close(&x2d, &x2d_expected, scale(&x2d_expected), "x2'");

    // x'' = D q'' + (q'ᵀ ∇²X_i q')_i.
    let coordinates = |x: [Dual2Vec<f64, Const<N>>; N]| -> [Dual2Vec<f64, Const<N>>; N] {
        let phi = plant.raw_constraint(x);
        let x2 = plant.raw_tangent(x);
        core::array::from_fn(|i| if i < M { phi[i] } else { x2[i - M] })
    };
    let hessians = num_dual::hessian(|x: SVector<_, N>| coordinates(x.into()), q);
    let curvature = SVector::<f64, N>::from_fn(|i, _| (qd.transpose() * hessians[i].2 * qd)[0]);
    let d: SMatrix<f64, N, N> = fixed(&inverse(dynamic(&t)));
    let xdd = d * qdd + curvature;
    assert_close(
        &SVector::<f64, M>::from_fn(|i, _| xdd[i]),
        &SVector::zeros(),
        scale(&(d * qdd)).max(scale(&curvature)),
        "φ'' along the KKT motion",
    );
    let lhs = mass_bar * xdd + bias_bar;
    let rhs = t.transpose() * u + e1.transpose() * lambda;
    assert_close(
        &lhs,
        &rhs,
        scale(&rhs)
            .max(scale(&(mass_bar * xdd)))
            .max(scale(&bias_bar)),
        "M̄ x'' + F̄ = Tᵀ u + E1ᵀ λ",
    );
}

// ---------------------------------------------------------------------------------
// The paper's plant against its closed forms.
// ---------------------------------------------------------------------------------

/// Checks every quantity of the paper's plant at `(q, q', u)` against closed forms.
fn check_paper(plant: &Paper, q: [f64; 2], qd: [f64; 2], u: [f64; 2]) {
    let Paper { alpha, beta, gamma } = *plant;
    let ([q1, q2], [_, dq2], [u1, u2]) = (q, qd, u);
    let (q, qd, u) = (SVector::from(q), SVector::from(qd), SVector::from(u));
    let reference = Reference(plant);

    let mass = SMatrix::<f64, 2, 2>::new(alpha, 0.0, 0.0, beta);
    assert_close(&reference.inertia(&q), &mass, scale(&mass), "M");
    let (f1, f2) = (10.0 * q1 * q2, -80.0 * gamma * q2 * q2 * dq2);
    let bias = SVector::from([f1, f2]);
    assert_close(&reference.bias(&q, &qd), &bias, scale(&bias), "F");
    let phi = SVector::from([q1 - q2 * q2]);
    assert_close(&reference.constraint(&q), &phi, scale(&phi), "φ");

    // J = [1, −2 q2]; γ = d²/dt² (q1 + t q1' − (q2 + t q2')²) = −2 q2'².
    let j = SMatrix::<f64, 1, 2>::new(1.0, -2.0 * q2);
    assert_close(&reference.jacobian(&q), &j, scale(&j), "J");
    let gamma_term = -2.0 * dq2 * dq2;
    assert_close_scalar(
        reference.jacobian_dot_qdot(&q, &qd)[0],
        gamma_term,
        1.0,
        "γ",
    );

    // With W = M⁻¹ = diag(1/α, 1/β): J W = [1/α, −2 q2/β], A = 1/α + 4 q2²/β,
    // λ = (J W (F − u) − γ) / A, K = I − Jᵀ (J W) / A, H = K F + Jᵀ γ / A.
    let a = 1.0 / alpha + 4.0 * q2 * q2 / beta;
    let lambda = ((f1 - u1) / alpha - 2.0 * q2 * (f2 - u2) / beta - gamma_term) / a;
    assert_close_scalar(reference.contact_force(&q, &qd, &u)[0], lambda, 1.0, "λ");
    let k = SMatrix::<f64, 2, 2>::new(
        1.0 - 1.0 / (alpha * a),
        2.0 * q2 / (beta * a),
        2.0 * q2 / (alpha * a),
        1.0 - 4.0 * q2 * q2 / (beta * a),
    );
    assert_close(&reference.projector(&q), &k, scale(&k), "K");
    let h = k * bias + j.transpose() * (gamma_term / a);
    assert_close(&reference.reduced_bias(&q, &qd), &h, scale(&h), "H");

    // X = [q1 − q2², q2], D = [[1, −2 q2], [0, 1]], T = D⁻¹ = [[1, 2 q2], [0, 1]] (eq. 55).
    let t = SMatrix::<f64, 2, 2>::new(1.0, 2.0 * q2, 0.0, 1.0);
    assert_close(&reference.transform(&q), &t, scale(&t), "T");
    let (x2, x2d) = reference.chart(&q, &qd);
    assert_close_scalar(x2[0], q2, 1.0, "x2");
    assert_close_scalar(x2d[0], dq2, 1.0, "x2'");
    let mass_bar = SMatrix::<f64, 2, 2>::new(
        alpha,
        2.0 * alpha * q2,
        2.0 * alpha * q2,
        4.0 * alpha * q2 * q2 + beta,
    );
    assert_close(
        &reference.transformed_inertia(&q),
        &mass_bar,
        scale(&mass_bar),
        "M̄",
    );
    // d²/dt² X(q + t q') = [−2 q2'², 0], so T'x' = −T [−2 q2'², 0] = [2 q2'², 0] and
    // F̄ = Tᵀ (F + M T'x') = [10 q1 q2 + 2α q2'², 2 q2 (10 q1 q2 + 2α q2'²) − 80γ q2² q2'].
    let fbar1 = 10.0 * q1 * q2 + 2.0 * alpha * dq2 * dq2;
    let bias_bar = SVector::from([fbar1, 2.0 * q2 * fbar1 - 80.0 * gamma * q2 * q2 * dq2]);
    assert_close(
        &reference.transformed_bias(&q, &qd),
        &bias_bar,
        scale(&bias_bar),
        "F̄",
    );

    check_transformed_model(plant, &q, &qd, &u);
}

#[test]
fn paper_plant_matches_its_closed_forms_off_the_manifold() {
    let plant = Paper {
        alpha: 2.0,
        beta: 0.5,
        gamma: 1.3,
    };
    check_paper(&plant, [0.3, -0.7], [1.1, 0.4], [3.0, -2.0]);
    check_paper(&plant, [-1.0, 0.0], [0.0, -0.9], [0.0, 0.0]);
}

/// On the manifold `q1 = q2²`, `q1' = 2 q2 q2'` the transformed bias is the paper's
/// eq. (56)-(57): `F̄ = [10 x2³ + 2α x2'², 20 x2⁴ − 80γ x2² x2' + 4α x2 x2'²]`.
#[test]
fn paper_plant_transformed_bias_on_the_manifold_is_eq_56_57() {
    for &(alpha, beta, gamma) in &[(2.0, 2.0, 2.0), (0.1, 1.7, 0.4)] {
        let plant = Paper { alpha, beta, gamma };
        for &(x2, x2d) in &[(-1.0, 0.5), (0.25, -1.0), (0.8, 0.3)] {
            let q = SVector::from([x2 * x2, x2]);
            let qd = SVector::from([2.0 * x2 * x2d, x2d]);
            let expected = SVector::from([
                10.0 * x2.powi(3) + 2.0 * alpha * x2d * x2d,
                20.0 * x2.powi(4) - 80.0 * gamma * x2 * x2 * x2d + 4.0 * alpha * x2 * x2d * x2d,
            ]);
            assert_close(
                &Reference(&plant).transformed_bias(&q, &qd),
                &expected,
                scale(&expected),
                "F̄ (eq. 56-57)",
            );
            check_paper(&plant, [x2 * x2, x2], [2.0 * x2 * x2d, x2d], [1.0, -4.0]);
        }
    }
}

proptest! {
    /// Over the paper's ranges, `0.1 ≤ α, β, γ ≤ 2`, `|q2|, |q2'| ≤ 1`, with the
    /// constraint not necessarily satisfied.
    #[test]
    fn paper_plant_matches_its_closed_forms(
        alpha in 0.1..2.0_f64,
        beta in 0.1..2.0_f64,
        gamma in 0.1..2.0_f64,
        q in prop::array::uniform2(-1.0..1.0_f64),
        qd in prop::array::uniform2(-1.0..1.0_f64),
        u in prop::array::uniform2(-20.0..20.0_f64),
    ) {
        check_paper(&Paper { alpha, beta, gamma }, q, qd, u);
    }

    /// The sphere, on it (`q = (sin θ cos ψ, sin θ sin ψ, cos θ)` with `q3 ≥ 0.2`, where
    /// `X2 = (q1, q2)` is a chart) and with arbitrary velocities.
    #[test]
    fn sphere_satisfies_the_identities(
        theta in 0.0..1.3_f64,
        psi in -3.2..3.2_f64,
        qd in prop::array::uniform3(-1.5..1.5_f64),
        u in prop::array::uniform3(-10.0..10.0_f64),
    ) {
        let q = SVector::from([theta.sin() * psi.cos(), theta.sin() * psi.sin(), theta.cos()]);
        check_sphere(&q, &SVector::from(qd), &SVector::from(u));
    }

    /// The two-constraint plant anywhere with `q1 − q2` away from 0 (where `D` is
    /// singular).
    #[test]
    fn two_constraints_satisfy_the_identities(
        q in prop::array::uniform3(-1.0..1.0_f64),
        gap in prop_oneof![0.2..1.0_f64, -1.0..-0.2_f64],
        qd in prop::array::uniform3(-1.5..1.5_f64),
        u in prop::array::uniform3(-10.0..10.0_f64),
    ) {
        let q = SVector::from([q[1] + gap, q[1], q[2]]);
        check_two_constraints(&q, &SVector::from(qd), &SVector::from(u));
    }
}

// ---------------------------------------------------------------------------------
// The other plants against their closed forms.
// ---------------------------------------------------------------------------------

/// `J = 2 qᵀ`; `γ = d²/dt² |q + t q'|² = 2 |q'|²`; `D = [2qᵀ; e1ᵀ; e2ᵀ]`, whose inverse
/// (solve `x = D δ` for `δ`) is `T = [[0, 1, 0], [0, 0, 1], [1/(2q3), −q1/q3, −q2/q3]]`;
/// `x2 = (q1, q2)`, `x2' = (q1', q2')`.
fn check_sphere(q: &SVector<f64, 3>, qd: &SVector<f64, 3>, u: &SVector<f64, 3>) {
    let reference = Reference(&Sphere);
    let j = 2.0 * q.transpose();
    assert_close(&reference.jacobian(q), &j, scale(&j), "J");
    let gamma = 2.0 * qd.norm_squared();
    assert_close_scalar(reference.jacobian_dot_qdot(q, qd)[0], gamma, 1.0, "γ");
    #[rustfmt::skip]
    let t = SMatrix::<f64, 3, 3>::new(
        0.0, 1.0, 0.0,
        0.0, 0.0, 1.0,
        0.5 / q[2], -q[0] / q[2], -q[1] / q[2],
    );
    assert_close(&reference.transform(q), &t, scale(&t), "T");
    let (x2, x2d) = reference.chart(q, qd);
    assert_close(&x2, &q.fixed_rows::<2>(0).into_owned(), 1.0, "x2");
    assert_close(&x2d, &qd.fixed_rows::<2>(0).into_owned(), 1.0, "x2'");
    check_transformed_model(&Sphere, q, qd, u);
}

/// `J = [[1, 1, 1], [q2, q1, −2 q3]]`; `γ = [0, 2 q1' q2' − 2 q3'²]`;
/// `D = [J; e3ᵀ]`, whose inverse (solve `x = D δ`) is
/// `T = [[q1, −1, −q1 − 2q3], [−q2, 1, q2 + 2q3], [0, 0, q1 − q2]] / (q1 − q2)`.
fn check_two_constraints(q: &SVector<f64, 3>, qd: &SVector<f64, 3>, u: &SVector<f64, 3>) {
    let reference = Reference(&TwoConstraints);
    let (q1, q2, q3) = (q[0], q[1], q[2]);
    #[rustfmt::skip]
    let j = SMatrix::<f64, 2, 3>::new(
        1.0, 1.0, 1.0,
        q2, q1, -2.0 * q3,
    );
    assert_close(&reference.jacobian(q), &j, scale(&j), "J");
    let gamma = SVector::from([0.0, 2.0 * qd[0] * qd[1] - 2.0 * qd[2] * qd[2]]);
    assert_close(
        &reference.jacobian_dot_qdot(q, qd),
        &gamma,
        scale(&gamma),
        "γ",
    );
    let det = q1 - q2;
    #[rustfmt::skip]
    let t = SMatrix::<f64, 3, 3>::new(
        q1, -1.0, -q1 - 2.0 * q3,
        -q2, 1.0, q2 + 2.0 * q3,
        0.0, 0.0, det,
    ) / det;
    assert_close(&reference.transform(q), &t, scale(&t), "T");
    check_transformed_model(&TwoConstraints, q, qd, u);
}

#[test]
fn sphere_matches_its_closed_forms() {
    let q = SVector::from([0.36, -0.48, 0.8]);
    check_sphere(
        &q,
        &SVector::from([0.2, 1.0, -0.3]),
        &SVector::from([1.0, 2.0, -3.0]),
    );
}

#[test]
fn two_constraints_match_their_closed_forms() {
    let q = SVector::from([0.9, -0.2, 0.3]);
    check_two_constraints(
        &q,
        &SVector::from([0.5, -1.0, 0.7]),
        &SVector::from([0.0, 4.0, -1.0]),
    );
}

// ---------------------------------------------------------------------------------
// Failures and thresholds.
// ---------------------------------------------------------------------------------

#[test]
#[should_panic(expected = "D = ∂X/∂q is singular")]
fn a_transform_off_the_chart_panics_naming_d() {
    // At q3 = 0 the third column of D = [2qᵀ; e1ᵀ; e2ᵀ] vanishes.
    let _ = Reference(&Sphere).transform(&SVector::from([0.6, 0.8, 0.0]));
}

#[test]
#[should_panic(expected = "M(q) is singular")]
fn a_singular_inertia_panics_naming_m() {
    let plant = Paper {
        alpha: 0.0,
        beta: 1.0,
        gamma: 1.0,
    };
    let q = SVector::from([0.0, 0.5]);
    let _ = Reference(&plant).contact_force(&q, &q, &q);
}

#[test]
#[should_panic(expected = "A = J M⁻¹ Jᵀ is singular")]
fn a_rank_deficient_jacobian_panics_naming_a() {
    // φ = q1 − q2² has J = [1, −2 q2]; the sphere's J = 2qᵀ vanishes at q = 0.
    let _ = Reference(&Sphere).projector(&SVector::zeros());
}

#[test]
fn the_pseudo_inverse_threshold_separates_the_singular_values_of_k() {
    // K of the paper's plant has singular values {σ_max, ~0}; the threshold sits
    // strictly between.
    let plant = Paper {
        alpha: 0.1,
        beta: 2.0,
        gamma: 1.0,
    };
    let k = Reference(&plant).projector(&SVector::from([0.2, 1.0]));
    let svd = JacobiSvd::new(&dynamic(&k));
    let sigma = svd.singular_values();
    let big = svd.largest();
    let small = sigma.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        big >= 1.0,
        "a nonzero projector has norm at least 1: {sigma:?}"
    );
    assert!(
        small < 1e-3 * PINV_RELATIVE_TOLERANCE * big,
        "the zero singular value {small:e} is far below the threshold"
    );
}

// ---------------------------------------------------------------------------------
// ModelScalar on the dual numbers.
// ---------------------------------------------------------------------------------

/// `f(x, y) = sin x · cos y + tan(x y) + exp(x − y) + ln(x + 2) + sqrt(x² + y²)
/// + |y| + x⁴ + x^y`, with (worked out by hand)
/// `∂f/∂x = cos x cos y + y sec²(xy) + e^(x−y) + 1/(x + 2) + x/r + 4x³ + y x^(y−1)`,
/// `∂f/∂y = −sin x sin y + x sec²(xy) − e^(x−y) + y/r + sgn y + x^y ln x`.
fn model_function<S: ModelScalar>(x: S, y: S) -> S {
    x.sin() * y.cos()
        + (x * y).tan()
        + (x - y).exp()
        + (x + S::from_f64(2.0)).ln()
        + (x * x + y * y).sqrt()
        + y.abs()
        + x.powi(4)
        + x.powf(y)
}

#[test]
fn dual_vec_gradients_of_every_operation() {
    let (x, y) = (0.7_f64, -1.3_f64);
    let r = (x * x + y * y).sqrt();
    let sec2 = 1.0 / (x * y).cos().powi(2);
    let dx = x.cos() * y.cos()
        + y * sec2
        + (x - y).exp()
        + 1.0 / (x + 2.0)
        + x / r
        + 4.0 * x.powi(3)
        + y * x.powf(y - 1.0);
    let dy = -x.sin() * y.sin() + x * sec2 - (x - y).exp() + y / r - 1.0 + x.powf(y) * x.ln();
    let (value, gradient) = num_dual::gradient(
        |v: SVector<DualSVec64<2>, 2>| model_function(v[0], v[1]),
        &SVector::from([x, y]),
    );
    assert_close_scalar(value, model_function(x, y), 1.0, "f");
    assert_close_scalar(gradient[0], dx, 1.0, "∂f/∂x");
    assert_close_scalar(gradient[1], dy, 1.0, "∂f/∂y");
}

#[test]
fn powf_with_a_constant_exponent_accepts_a_negative_base() {
    // (x^3)' = 3x² and (x^3)'' = 6x at x = −2, as f64::powf(−2, 3) = −8.
    let (value, first, second) = num_dual::second_derivative(
        |x: Dual2<f64>| ModelScalar::powf(x, ModelScalar::from_f64(3.0)),
        -2.0,
    );
    assert_close_scalar(value, -8.0, 1.0, "(−2)³");
    assert_close_scalar(first, 12.0, 1.0, "3 (−2)²");
    assert_close_scalar(second, -12.0, 1.0, "6 (−2)");
    // The same through DualVec, where the exponent is a constant of the dual type too.
    let (value, gradient) = num_dual::gradient(
        |v: SVector<DualSVec64<1>, 1>| ModelScalar::powf(v[0], ModelScalar::from_f64(2.0)),
        &SVector::from([-3.0]),
    );
    assert_close_scalar(value, 9.0, 1.0, "(−3)²");
    assert_close_scalar(gradient[0], -6.0, 1.0, "2 (−3)");
}

#[test]
fn powf_with_a_varying_exponent_differentiates_the_exponent() {
    // d/dx x^x = x^x (ln x + 1), d²/dx² x^x = x^x ((ln x + 1)² + 1/x).
    let x = 1.7_f64;
    let (value, first, second) =
        num_dual::second_derivative(|x: Dual2<f64>| ModelScalar::powf(x, x), x);
    let xx = x.powf(x);
    assert_close_scalar(value, xx, 1.0, "x^x");
    assert_close_scalar(first, xx * (x.ln() + 1.0), 1.0, "(x^x)'");
    assert_close_scalar(
        second,
        xx * ((x.ln() + 1.0).powi(2) + 1.0 / x),
        1.0,
        "(x^x)''",
    );
}

#[test]
fn second_order_duals_of_the_other_kinds() {
    let x = 0.4_f64;
    // Dual64: (sin x)' = cos x.
    let (_, d) = num_dual::first_derivative(|x: Dual64| ModelScalar::sin(x), x);
    assert_close_scalar(d, x.cos(), 1.0, "Dual sin'");
    // HyperDual64: ∂²(x² y³)/∂x∂y = 6 x y².
    let y = -0.9_f64;
    let (_, _, _, dxy) = num_dual::second_partial_derivative(
        |(x, y): (HyperDual64, HyperDual64)| ModelScalar::powi(x, 2) * ModelScalar::powi(y, 3),
        (x, y),
    );
    assert_close_scalar(dxy, 6.0 * x * y * y, 1.0, "∂²(x²y³)/∂x∂y");
    // Dual2<Dual64>: d/dx of (e^(2x))'' = 8 e^(2x), a third derivative through nesting.
    let (_, _, second) = num_dual::second_derivative(
        |t: Dual2<Dual64>| ModelScalar::exp(t * 2.0),
        Dual64::from_re(x).derivative(),
    );
    assert_close_scalar(second.re, 4.0 * (2.0 * x).exp(), 1.0, "(e^2x)''");
    assert_close_scalar(second.eps, 8.0 * (2.0 * x).exp(), 1.0, "(e^2x)'''");
    // A constant exponent nested two levels deep is still recognised as constant.
    let (_, _, second) = num_dual::second_derivative(
        |t: Dual2<Dual64>| ModelScalar::powf(t, ModelScalar::from_f64(3.0)),
        Dual64::from_re(-x).derivative(),
    );
    assert_close_scalar(second.re, -6.0 * x, 1.0, "(x³)'' at −x");
    assert_close_scalar(second.eps, 6.0, 1.0, "(x³)''' at −x");
}

#[test]
fn abs_differentiates_as_the_sign_of_the_real_part() {
    let (_, d) = num_dual::first_derivative(|x: Dual64| ModelScalar::abs(x), -0.5);
    assert_close_scalar(d, -1.0, 1.0, "|x|' at −0.5");
    let (_, d) = num_dual::first_derivative(|x: Dual64| ModelScalar::abs(x), 0.5);
    assert_close_scalar(d, 1.0, 1.0, "|x|' at 0.5");
}

// ---------------------------------------------------------------------------------
// The Jacobi SVD.
// ---------------------------------------------------------------------------------

/// `W Vᵀ = A` and the four Penrose conditions of the pseudo-inverse at the
/// reference's threshold.
fn check_svd<const N: usize>(a: &SMatrix<f64, N, N>, expected_rank: usize) {
    let svd = JacobiSvd::new(&dynamic(a));
    let a_scale = scale(a);
    let recomposed: SMatrix<f64, N, N> = fixed(&svd.recompose());
    assert_close(&recomposed, a, a_scale, "W Vᵀ");
    let threshold = PINV_RELATIVE_TOLERANCE * svd.largest();
    assert_eq!(svd.rank(threshold), expected_rank, "rank of {a}");
    let pinv: SMatrix<f64, N, N> = fixed(&svd.pseudo_inverse(threshold));
    let p_scale = a_scale * scale(&pinv);
    assert_close(&(a * pinv * a), a, p_scale * a_scale, "A A⁺ A");
    assert_close(&(pinv * a * pinv), &pinv, p_scale * scale(&pinv), "A⁺ A A⁺");
    assert_close(&(a * pinv).transpose(), &(a * pinv), p_scale, "(A A⁺)ᵀ");
    assert_close(&(pinv * a).transpose(), &(pinv * a), p_scale, "(A⁺ A)ᵀ");
}

#[test]
fn svd_of_a_nearly_diagonal_projector() {
    let plant = Paper {
        alpha: 0.11156240201394305,
        beta: 1.755123501554169,
        gamma: 0.1,
    };
    let k = Reference(&plant).projector(&SVector::from([0.0, -0.0060620966732859854]));
    check_svd(&k, 1);
}

#[test]
fn svd_of_small_matrices() {
    check_svd(&SMatrix::<f64, 1, 1>::new(-3.0), 1);
    check_svd(&SMatrix::<f64, 3, 3>::from_element(1.0), 1);
    // nalgebra 0.35's general SVD recomposes this one with an error of 0.19.
    check_svd(
        &SMatrix::<f64, 3, 3>::new(1.0, 2.0, 2.0, 2.0, -1.0, -1.0, 2.0, 1.0, -1.0),
        3,
    );
    // Exactly rank 2: the third row is the sum of the first two.
    check_svd(
        &SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, -4.0, 0.5, 6.0, -3.0, 2.5, 9.0),
        2,
    );
}

proptest! {
    /// Random 4 x 4 matrices of rank 4 and, as a product of 4 x 2 and 2 x 4 factors,
    /// of rank 2.
    #[test]
    fn jacobi_svd_of_random_matrices(
        full in prop::array::uniform16(-1.0..1.0_f64),
        left in prop::array::uniform8(-1.0..1.0_f64),
        right in prop::array::uniform8(-1.0..1.0_f64),
    ) {
        let a = SMatrix::<f64, 4, 4>::from_column_slice(&full);
        let low = SMatrix::<f64, 4, 2>::from_column_slice(&left)
            * SMatrix::<f64, 2, 4>::from_column_slice(&right);
        // Skip the nearly singular draws, whose rank is ambiguous at any threshold.
        let spread = |m: &SMatrix<f64, 4, 4>, k: usize| {
            let mut s = JacobiSvd::new(&dynamic(m)).singular_values().to_vec();
            s.sort_by(f64::total_cmp);
            s[4 - k] / s[3]
        };
        prop_assume!(spread(&a, 4) > 1e-6 && spread(&low, 2) > 1e-6);
        check_svd(&a, 4);
        check_svd(&low, 2);
    }
}
