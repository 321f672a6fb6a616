//! The inputs of CasADi's C functions, shared by the two benchmarks of this crate.

use crate::cases::{Case, Kernel};

/// The C function's inputs for `kernel`: the groups of docs/BRIDGE.md in the order of
/// its function table, matrices column-major, `p` the plant's parameters.
pub fn c_inputs<const N: usize, const M: usize, const K: usize>(
    kernel: Kernel,
    x: &Case<f64, N, M, K>,
    p: &[f64],
) -> Vec<Vec<f64>> {
    let (q, qd) = (x.q.as_slice().to_vec(), x.qd.as_slice().to_vec());
    let v = |s: &[f64]| s.to_vec();
    let (ns, t, ctc, joint, free) = (&x.ns_vsc, &x.t_vsc, &x.ctc, &x.joint, &x.free);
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
        Kernel::TVsc => vec![
            q,
            qd,
            v(x.lambda.as_slice()),
            v(free.position.as_slice()),
            v(free.velocity.as_slice()),
            v(free.acceleration.as_slice()),
            v(free.force.as_slice()),
            v(x.integral.as_slice()),
            v(t.c.as_slice()),
            vec![t.epsilon1],
            vec![t.epsilon2],
            v(t.w_hat.as_slice()),
            v(t.g_f.as_slice()),
            vec![t.surface.weight::<f64>()],
            v(p),
        ],
        Kernel::Ctc => vec![
            q,
            qd,
            v(x.lambda.as_slice()),
            v(free.position.as_slice()),
            v(free.velocity.as_slice()),
            v(free.acceleration.as_slice()),
            v(free.force.as_slice()),
            v(ctc.g_v.as_slice()),
            v(ctc.g_d.as_slice()),
            v(ctc.g_f.as_slice()),
            v(p),
        ],
    }
}
