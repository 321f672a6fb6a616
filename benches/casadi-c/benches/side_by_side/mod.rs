//! What the two benchmarks of this crate share: CasADi's C function of a kernel, with
//! its inputs, checked against the generated Rust before either is timed.

use vsc_bench_casadi_c::Call;

use crate::cases::{self, Case, Kernel, Laws};

/// CasADi's C function of `kernel` of plant `name`, ready to call on `case`, after
/// checking that it gives the generated method's result (to 1e-12 relative).
///
/// # Panics
///
/// If the C function fails or disagrees.
pub fn checked_call<P, const N: usize, const M: usize, const K: usize>(
    name: &str,
    kernel: Kernel,
    plant: &P,
    case: &Case<f64, N, M, K>,
    parameters: &[f64],
) -> Call
where
    P: Laws<f64, N, M, K>,
{
    let what = format!("{name}/{kernel}");
    let mut call = Call::new(
        vsc_bench_casadi_c::function(name, kernel.name()),
        c_inputs(kernel, case, parameters),
    );
    assert_eq!(call.call(), 0, "{what}: CasADi's C failed");
    cases::assert_close(
        &call.output(0),
        &cases::evaluate(kernel, plant, case),
        1e-12,
        &format!("{what}: CasADi's C vs generated Rust"),
    );
    call
}

/// The C function's inputs for `kernel`: the groups of docs/BRIDGE.md in the order of
/// its function table, matrices column-major, `p` the plant's parameters.
fn c_inputs<const N: usize, const M: usize, const K: usize>(
    kernel: Kernel,
    x: &Case<f64, N, M, K>,
    p: &[f64],
) -> Vec<Vec<f64>> {
    let (q, qd) = (x.q.as_slice().to_vec(), x.qd.as_slice().to_vec());
    let v = |s: &[f64]| s.to_vec();
    let (ns, t, ctc, joint, free) = (&x.ns_vsc, &x.t_vsc, &x.ctc, &x.joint, &x.free);
    // What `t_vsc` and `ctc` both read first: the state, λ and the reference sample.
    let tracking = || {
        vec![
            q.clone(),
            qd.clone(),
            v(x.lambda.as_slice()),
            v(free.position.as_slice()),
            v(free.velocity.as_slice()),
            v(free.acceleration.as_slice()),
            v(free.force.as_slice()),
        ]
    };
    match kernel {
        Kernel::ContactForce => vec![q, qd, v(x.u.as_slice()), v(p)],
        Kernel::ProjectorPinv => vec![q, v(p)],
        Kernel::TransformedBias => vec![q, qd, v(p)],
        Kernel::NsVsc => vec![
            q,
            qd,
            v(joint.position.as_slice()),
            v(joint.velocity.as_slice()),
            v(joint.acceleration.as_slice()),
            v(ns.c.as_slice()),
            vec![ns.epsilon1],
            vec![ns.epsilon2],
            v(ns.m_hat.as_slice()),
            v(ns.n_hat.as_slice()),
            v(ns.h_hat.as_slice()),
            v(p),
        ],
        Kernel::TVsc => [
            tracking(),
            vec![
                v(x.integral.as_slice()),
                v(t.c.as_slice()),
                vec![t.epsilon1],
                vec![t.epsilon2],
                v(t.w_hat.as_slice()),
                v(t.g_f.as_slice()),
                vec![t.surface.weight::<f64>()],
                v(p),
            ],
        ]
        .concat(),
        Kernel::Ctc => [
            tracking(),
            vec![
                v(ctc.g_v.as_slice()),
                v(ctc.g_d.as_slice()),
                v(ctc.g_f.as_slice()),
                v(p),
            ],
        ]
        .concat(),
    }
}
