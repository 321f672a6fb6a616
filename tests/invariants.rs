//! Identities the generated quantities must satisfy on random states, whatever the
//! plant: K is a projector annihilating Jᵀ, K⁺ is a generalized inverse, J T = E1, and
//! the nonsingular model (eq. 7) reproduces the constrained dynamics (eq. 1-4).

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::states::{self, Sample};
use common::tolerance::assert_close;
use proptest::prelude::*;
use vsc::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use vsc::{Plant, TransformedPlant};

const REL: f64 = 1e-9;

/// q'' and λ of the constrained dynamics from the KKT system
/// `[M, −Jᵀ; J, 0] [q''; λ] = [u − F; −γ]` (eq. 1 and 4), by LU.
fn kkt<const N: usize, const M: usize>(
    mass: &SMatrix<f64, N, N>,
    jacobian: &SMatrix<f64, M, N>,
    rhs_dynamics: &SVector<f64, N>,
    gamma: &SVector<f64, M>,
) -> (SVector<f64, N>, SVector<f64, M>) {
    let mut system = DMatrix::zeros(N + M, N + M);
    system.view_mut((0, 0), (N, N)).copy_from(mass);
    system
        .view_mut((0, N), (N, M))
        .copy_from(&-jacobian.transpose());
    system.view_mut((N, 0), (M, N)).copy_from(jacobian);
    let mut rhs = DVector::zeros(N + M);
    rhs.rows_mut(0, N).copy_from(rhs_dynamics);
    rhs.rows_mut(N, M).copy_from(&-gamma);
    let solution = system
        .lu()
        .solve(&rhs)
        .expect("the KKT matrix is invertible");
    (
        SVector::from_fn(|i, _| solution[i]),
        SVector::from_fn(|i, _| solution[N + i]),
    )
}

fn nonsingular_model_holds<P, const N: usize, const M: usize>(s: &Sample<P, N>)
where
    P: Plant<f64, N, M>,
{
    let (p, q, qd, u) = (&s.plant, &s.q, &s.qd, &s.u);
    let (mass, j, k, k_pinv) = (
        p.inertia(q),
        p.jacobian(q),
        p.projector(q),
        p.projector_pinv(q),
    );
    let (gamma, h) = (p.jacobian_dot_qdot(q, qd), p.reduced_bias(q, qd));
    let identity = SMatrix::<f64, N, N>::identity();
    let zero_nm = SMatrix::<f64, N, M>::zeros();
    assert_close(
        &(k * j.transpose()),
        &zero_nm,
        REL,
        j.amax() * k.amax(),
        "K Jᵀ = 0",
    );
    assert_close(&(k * k), &k, REL, 1.0, "K² = K");
    assert_close(&(k * k_pinv * k), &k, REL, 1.0, "K K⁺ K = K");
    assert_close(&(k_pinv * k * k_pinv), &k_pinv, REL, 1.0, "K⁺ K K⁺ = K⁺");
    assert_close(
        &(k * k_pinv).transpose(),
        &(k * k_pinv),
        REL,
        1.0,
        "(K K⁺)ᵀ = K K⁺",
    );
    assert!(
        (k - identity).amax() > 1e-3,
        "K is a proper projector, not I"
    );

    let (qdd, lambda) = kkt(&mass, &j, &(u - p.bias(q, qd)), &gamma);
    let scale = (mass * qdd).amax().max(u.amax()).max(h.amax());
    assert_close(
        &p.contact_force(q, qd, u),
        &lambda,
        REL,
        1.0,
        "λ of eq. (5) = λ of the KKT solve",
    );
    assert_close(
        &(mass * qdd + h),
        &(k * u),
        REL,
        scale,
        "M q'' + H = K u (eq. 7)",
    );
    // The nonsingular model alone gives accelerations that keep the constraint (eq. 4).
    let qdd_model = DMatrix::from_column_slice(N, N, mass.as_slice())
        .lu()
        .solve(&DVector::from_column_slice((k * u - h).as_slice()))
        .expect("M is invertible");
    let qdd_model = SVector::<f64, N>::from_column_slice(qdd_model.as_slice());
    let scale = (j * qdd_model).amax().max(gamma.amax()).max(1.0);
    assert_close(
        &(j * qdd_model + gamma),
        &SVector::zeros(),
        REL,
        scale,
        "J q'' + γ = 0 (eq. 4)",
    );
}

fn transform_holds<P, const N: usize, const M: usize, const K: usize>(s: &Sample<P, N>)
where
    P: TransformedPlant<f64, N, M, K>,
{
    let (p, q) = (&s.plant, &s.q);
    let e1 = SMatrix::<f64, M, N>::from_fn(|i, j| if i == j { 1.0 } else { 0.0 });
    let (j, t) = (p.jacobian(q), p.transform(q));
    assert_close(&(j * t), &e1, REL, j.amax() * t.amax(), "J T = E1");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn paper_plant(s in states::paper()) {
        nonsingular_model_holds(&s);
        transform_holds(&s);
    }

    #[test]
    fn wall_arm(s in states::wall_arm()) {
        nonsingular_model_holds(&s);
        transform_holds(&s);
    }

    #[test]
    fn planar_arm3(s in states::planar_arm3()) {
        nonsingular_model_holds(&s);
        transform_holds(&s);
    }
}
