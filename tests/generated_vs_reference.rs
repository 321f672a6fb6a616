//! The generated code (CasADi's derivation) against the numeric reference (automatic
//! differentiation and dense factorizations of the declared expressions), on random
//! parameters and states of the three plants: 1e-9 relative in f64, 1e-4 in f32
//! (relative to the size of the terms λ is the sum of, in f32: `contact_force_terms`).

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::states::{self, Sample, Single, to_f32};
use common::tolerance::{assert_close, assert_close_f32};
use proptest::prelude::*;
use vsc::nalgebra::{SMatrix, SVector};
use vsc::reference::Reference;
use vsc::{Plant, RawModel, RawTangent, TransformedPlant};

const F64: f64 = 1e-9;
const F32: f64 = 1e-4;
/// Below this magnitude an f64 quantity is compared absolutely.
const FLOOR: f64 = 1e-9;
/// Below this magnitude an f32 quantity is compared absolutely: near the constraint
/// manifold φ = q1 − q2² cancels to nearly zero, and f32 can only give it to an absolute
/// accuracy of its epsilon times the size of the terms, which are of order one here.
const FLOOR_F32: f64 = 1.0;

/// The size of the terms whose sum is λ of eq. 5, `λ = A⁻¹ [J M⁻¹ (F − u) − γ]` with
/// `A = J M⁻¹ Jᵀ`, entry by entry: the largest entry of
/// `|A⁻¹| (|J| |M⁻¹ (F − u)| + |γ|)`. Rounding errs by a small multiple of the epsilon
/// times this, not times λ: in one draw of the wall arm the bracket was
/// −20.7 + 14.1 + 6.68 = 0.11, with κ(M) ≈ 95; λ was 0.86, the terms 332, and f32's
/// error 2.2e-4.
fn contact_force_terms<const N: usize, const M: usize>(
    inertia: SMatrix<f64, N, N>,
    bias: &SVector<f64, N>,
    jacobian: &SMatrix<f64, M, N>,
    gamma: &SVector<f64, M>,
    u: &SVector<f64, N>,
) -> f64 {
    let inertia = inertia.cholesky().expect("M is positive definite");
    let acceleration = inertia.solve(&(bias - u));
    let a = jacobian * inertia.solve(&jacobian.transpose());
    let a_inverse = a.cholesky().expect("J has full rank").inverse();
    (a_inverse.abs() * (jacobian.abs() * acceleration.abs() + gamma.abs())).amax()
}

/// Every [`Plant`] item of the generated plant against the reference.
fn plant_agrees<P, const N: usize, const M: usize>(s: &Sample<P, N>)
where
    P: Plant<f64, N, M> + RawModel<N, M>,
{
    let (g, r) = (&s.plant, Reference(&s.plant));
    let (q, qd, u) = (&s.q, &s.qd, &s.u);
    assert_close(&g.inertia(q), &r.inertia(q), F64, FLOOR, "M");
    assert_close(&g.bias(q, qd), &r.bias(q, qd), F64, FLOOR, "F");
    assert_close(&g.constraint(q), &r.constraint(q), F64, FLOOR, "φ");
    assert_close(&g.jacobian(q), &r.jacobian(q), F64, FLOOR, "J");
    assert_close(
        &g.jacobian_dot_qdot(q, qd),
        &r.jacobian_dot_qdot(q, qd),
        F64,
        FLOOR,
        "γ",
    );
    assert_close(
        &g.contact_force(q, qd, u),
        &r.contact_force(q, qd, u),
        F64,
        FLOOR,
        "λ",
    );
    assert_close(&g.projector(q), &r.projector(q), F64, FLOOR, "K");
    assert_close(&g.projector_pinv(q), &r.projector_pinv(q), F64, FLOOR, "K⁺");
    assert_close(
        &g.reduced_bias(q, qd),
        &r.reduced_bias(q, qd),
        F64,
        FLOOR,
        "H",
    );
}

/// Every [`TransformedPlant`] item against the reference.
fn transformed_agrees<P, const N: usize, const M: usize, const K: usize>(s: &Sample<P, N>)
where
    P: TransformedPlant<f64, N, M, K> + RawTangent<N, M, K>,
{
    let (g, r) = (&s.plant, Reference(&s.plant));
    let (q, qd) = (&s.q, &s.qd);
    let ((x2, dx2), (rx2, rdx2)) = (g.chart(q, qd), r.chart(q, qd));
    assert_close(&x2, &rx2, F64, FLOOR, "x2");
    assert_close(&dx2, &rdx2, F64, FLOOR, "x2'");
    assert_close(&g.transform(q), &r.transform(q), F64, FLOOR, "T");
    assert_close(
        &g.transformed_inertia(q),
        &r.transformed_inertia(q),
        F64,
        FLOOR,
        "M̄",
    );
    assert_close(
        &g.transformed_bias(q, qd),
        &r.transformed_bias(q, qd),
        F64,
        FLOOR,
        "F̄",
    );
}

/// Every item of the generated `f32` plant against the `f64` reference at the same
/// (rounded) parameters and state.
fn f32_agrees<P, const N: usize, const M: usize, const K: usize>(s: &Sample<P, N>)
where
    P: Single + RawTangent<N, M, K>,
    P::F32: TransformedPlant<f32, N, M, K>,
{
    let (g, exact) = (s.plant.to_f32(), s.plant.rounded());
    let r = Reference(&exact);
    let (q, qd, u) = (to_f32(&s.q), to_f32(&s.qd), to_f32(&s.u));
    let (q64, qd64, u64) = (q.map(f64::from), qd.map(f64::from), u.map(f64::from));
    let (q, qd, u) = (&q, &qd, &u);
    let (q64, qd64, u64) = (&q64, &qd64, &u64);
    assert_close_f32(&g.inertia(q), &r.inertia(q64), F32, FLOOR_F32, "M");
    assert_close_f32(&g.bias(q, qd), &r.bias(q64, qd64), F32, FLOOR_F32, "F");
    assert_close_f32(&g.constraint(q), &r.constraint(q64), F32, FLOOR_F32, "φ");
    assert_close_f32(&g.jacobian(q), &r.jacobian(q64), F32, FLOOR_F32, "J");
    let gamma = r.jacobian_dot_qdot(q64, qd64);
    assert_close_f32(&g.jacobian_dot_qdot(q, qd), &gamma, F32, FLOOR_F32, "γ");
    let lambda = r.contact_force(q64, qd64, u64);
    let terms = contact_force_terms(
        r.inertia(q64),
        &r.bias(q64, qd64),
        &r.jacobian(q64),
        &gamma,
        u64,
    );
    let floor = FLOOR_F32.max(terms);
    assert_close_f32(&g.contact_force(q, qd, u), &lambda, F32, floor, "λ");
    assert_close_f32(&g.projector(q), &r.projector(q64), F32, FLOOR_F32, "K");
    assert_close_f32(
        &g.projector_pinv(q),
        &r.projector_pinv(q64),
        F32,
        FLOOR_F32,
        "K⁺",
    );
    assert_close_f32(
        &g.reduced_bias(q, qd),
        &r.reduced_bias(q64, qd64),
        F32,
        FLOOR_F32,
        "H",
    );
    let ((x2, dx2), (rx2, rdx2)) = (g.chart(q, qd), r.chart(q64, qd64));
    assert_close_f32(&x2, &rx2, F32, FLOOR_F32, "x2");
    assert_close_f32(&dx2, &rdx2, F32, FLOOR_F32, "x2'");
    assert_close_f32(&g.transform(q), &r.transform(q64), F32, FLOOR_F32, "T");
    let m_bar = r.transformed_inertia(q64);
    assert_close_f32(&g.transformed_inertia(q), &m_bar, F32, FLOOR_F32, "M̄");
    let f_bar = r.transformed_bias(q64, qd64);
    assert_close_f32(&g.transformed_bias(q, qd), &f_bar, F32, FLOOR_F32, "F̄");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn paper_plant_f64(s in states::paper()) {
        plant_agrees(&s);
        transformed_agrees(&s);
    }

    #[test]
    fn paper_plant_f32(s in states::paper()) {
        f32_agrees(&s);
    }

    #[test]
    fn wall_arm_f64(s in states::wall_arm()) {
        plant_agrees(&s);
        transformed_agrees(&s);
    }

    #[test]
    fn wall_arm_f32(s in states::wall_arm()) {
        f32_agrees(&s);
    }

    #[test]
    fn planar_arm3_f64(s in states::planar_arm3()) {
        plant_agrees(&s);
        transformed_agrees(&s);
    }

    #[test]
    fn planar_arm3_f32(s in states::planar_arm3()) {
        f32_agrees(&s);
    }
}
