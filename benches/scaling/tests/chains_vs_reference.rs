//! The generated code of each planar chain (n = 2..=8) against vsc's numeric reference
//! (num-dual derivatives of the declared M, F, φ, X2, nalgebra LU and SVD): the model
//! quantities and the three laws agree to 1e-8 relative at several states.
//!
//! ```text
//! cargo test --release --manifest-path benches/scaling/Cargo.toml
//! ```

use vsc::nalgebra::{SMatrix, SVector};
use vsc::reference::Reference;
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, Plant, ReferenceSample, Surface, TVsc, TVscGains,
    TransformedPlant,
};
use vsc_bench_scaling::*;

const REL: f64 = 1e-8;

#[track_caller]
fn assert_close<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    what: &str,
) {
    let scale = actual.amax().max(expected.amax()).max(1.0);
    let error = (actual - expected).amax();
    assert!(
        actual.iter().all(|x| x.is_finite()) && error <= REL * scale,
        "{what}: error {error:e} > {REL:e} x {scale:e}\nactual: {actual}\nexpected: {expected}"
    );
}

/// One test per chain, in a module named for it (one function of all seven overflows
/// rustc's stack in a debug build).
macro_rules! check {
    ($plant:ident, $n:literal, $p:literal) => {
        #[allow(non_snake_case, reason = "named for the chain's struct")]
        mod $plant {
            use super::*;

            #[test]
            fn agrees_with_the_reference() {
                let plant = vsc_bench_scaling::$plant::<f64>::default();
                let reference = Reference(&plant);
                let (q0, qd0) = state::<$n>();
                for k in 0..4 {
                    let shift = 0.15 * f64::from(k);
                    let q = q0.map(|v| v * (1.0 - shift) + 0.5 * shift);
                    let qd = qd0.map(|v| v * (1.0 + 2.0 * shift) - shift);
                    let u = SVector::<f64, $n>::from_fn(|i, _| (i as f64 * 0.7 + shift).cos());
                    let lambda = SVector::<f64, 1>::from([2.0 - shift]);
                    let at = |what: &str| format!("n = {}, state {k}: {what}", $n);
                    assert_close(&plant.inertia(&q), &reference.inertia(&q), &at("inertia"));
                    assert_close(&plant.bias(&q, &qd), &reference.bias(&q, &qd), &at("bias"));
                    assert_close(
                        &plant.jacobian(&q),
                        &reference.jacobian(&q),
                        &at("jacobian"),
                    );
                    assert_close(
                        &plant.jacobian_dot_qdot(&q, &qd),
                        &reference.jacobian_dot_qdot(&q, &qd),
                        &at("jacobian_dot_qdot"),
                    );
                    assert_close(
                        &plant.contact_force(&q, &qd, &u),
                        &reference.contact_force(&q, &qd, &u),
                        &at("contact_force"),
                    );
                    assert_close(
                        &plant.projector_pinv(&q),
                        &reference.projector_pinv(&q),
                        &at("projector_pinv"),
                    );
                    assert_close(
                        &plant.reduced_bias(&q, &qd),
                        &reference.reduced_bias(&q, &qd),
                        &at("reduced_bias"),
                    );
                    assert_close(
                        &plant.transform(&q),
                        &reference.transform(&q),
                        &at("transform"),
                    );
                    assert_close(
                        &plant.transformed_inertia(&q),
                        &reference.transformed_inertia(&q),
                        &at("transformed_inertia"),
                    );
                    assert_close(
                        &plant.transformed_bias(&q, &qd),
                        &reference.transformed_bias(&q, &qd),
                        &at("transformed_bias"),
                    );

                    let free: ReferenceSample<f64, $p, 1> = ReferenceSample {
                        position: SVector::from_fn(|i, _| q[i + 1] + 0.01 * (i as f64 - 1.0)),
                        velocity: SVector::from_fn(|i, _| qd[i + 1] - 0.02),
                        acceleration: SVector::repeat(0.1),
                        force: SVector::from([3.0]),
                    };
                    let joint: ReferenceSample<f64, $n, 1> = ReferenceSample {
                        position: q.map(|v| v + 0.01),
                        velocity: qd.map(|v| v - 0.3 * shift),
                        acceleration: SVector::repeat(0.1),
                        force: SVector::from([3.0]),
                    };
                    let integral = SVector::<f64, $p>::repeat(0.001);
                    let ns_gains = NsVscGains {
                        c: SVector::repeat(5.0),
                        epsilon1: 0.01,
                        epsilon2: 1.0,
                        m_hat: SMatrix::from_element(0.1),
                        n_hat: SMatrix::from_element(0.1),
                        h_hat: SVector::repeat(1.0),
                    };
                    assert_close(
                        &plant.ns_vsc(&q, &qd, &joint, &ns_gains),
                        &reference.ns_vsc(&q, &qd, &joint, &ns_gains),
                        &at("ns_vsc"),
                    );
                    for surface in [Surface::Proportional, Surface::Integral] {
                        let gains = TVscGains {
                            c: SVector::repeat(5.0),
                            epsilon1: 0.01,
                            epsilon2: 1.0,
                            w_hat: SVector::repeat(16.0),
                            g_f: SMatrix::from_element(100.0),
                            surface,
                        };
                        assert_close(
                            &plant.t_vsc(&q, &qd, &lambda, &free, &integral, &gains),
                            &reference.t_vsc(&q, &qd, &lambda, &free, &integral, &gains),
                            &at("t_vsc"),
                        );
                    }
                    let gains = CtcGains {
                        g_v: SVector::repeat(8.0),
                        g_d: SVector::repeat(32.0),
                        g_f: SMatrix::from_element(100.0),
                    };
                    assert_close(
                        &plant.ctc(&q, &qd, &lambda, &free, &gains),
                        &reference.ctc(&q, &qd, &lambda, &free, &gains),
                        &at("ctc"),
                    );
                }
            }
        }
    };
}

for_each_chain!(check);
