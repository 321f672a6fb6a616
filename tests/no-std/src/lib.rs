//! vsc without `std` and without `alloc`: a plant declared with `vsc::plant!` and its
//! three control laws (Theorem 1, Theorem 2, computed torque), in f64 and f32, on the
//! host target. The transcendental functions come from `libm` (vsc's `std` feature is
//! off). Built by `.ci/run`: `cargo build --manifest-path tests/no-std/Cargo.toml`.
#![no_std]

use vsc::nalgebra::{SMatrix, SVector};
use vsc::{Ctc, CtcGains, NsVsc, NsVscGains, Real, ReferenceSample, Surface, TVsc, TVscGains};

vsc::plant! {
    /// A planar two-link arm under gravity whose end-effector slides on the vertical
    /// wall x = d; the free coordinate is the end-effector height (as `WallArm` of
    /// tests/common/plants.rs, which has the derivation).
    pub struct Arm {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81, d: 1.2 },
        inertia: [
            [
                m1 * l1.powi(2) + m2 * l1.powi(2) + 2.0 * l1 * l2 * m2 * q2.cos() + m2 * l2.powi(2),
                l2 * m2 * (l1 * q2.cos() + l2)
            ],
            [
                l2 * m2 * (l1 * q2.cos() + l2),
                m2 * l2.powi(2)
            ]
        ],
        bias: [
            -2.0 * dq1 * dq2 * l1 * l2 * m2 * q2.sin() - l1 * l2 * m2 * dq2.powi(2) * q2.sin() + g * l1 * m1 * q1.cos() + g * l1 * m2 * q1.cos() + g * l2 * m2 * (q1 + q2).cos(),
            l2 * m2 * (l1 * dq1.powi(2) * q2.sin() + g * (q1 + q2).cos())
        ],
        constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - d],
        tangent: [l1 * q1.sin() + l2 * (q1 + q2).sin()],
    }
}

/// The three laws at one state, summed entry by entry (so that none is optimised away).
fn laws<R: Real>() -> [R; 2] {
    let r = R::from_f64;
    let arm = Arm::<R>::default();
    let q = SVector::from([r(-0.3), r(1.4)]);
    let qd = SVector::from([r(0.2), r(-0.1)]);
    let lambda = SVector::from([r(2.0)]);
    let joint = ReferenceSample {
        position: SVector::from([r(-0.25), r(1.5)]),
        velocity: SVector::from([r(0.0), r(0.1)]),
        acceleration: SVector::from([r(0.0); 2]),
        force: SVector::from([r(3.0)]),
    };
    let free = ReferenceSample {
        position: SVector::from([r(0.5)]),
        velocity: SVector::from([r(0.1)]),
        acceleration: SVector::from([r(0.0)]),
        force: SVector::from([r(3.0)]),
    };
    let ns = NsVscGains {
        c: SVector::from([r(5.0); 2]),
        epsilon1: r(0.01),
        epsilon2: r(1.0),
        m_hat: SMatrix::from([[r(0.5); 2]; 2]),
        n_hat: SMatrix::from([[r(0.5); 2]; 2]),
        h_hat: SVector::from([r(1.0); 2]),
    };
    let t = TVscGains {
        c: SVector::from([r(5.0)]),
        epsilon1: r(0.01),
        epsilon2: r(1.0),
        w_hat: SVector::from([r(16.0)]),
        g_f: SMatrix::from([[r(100.0)]]),
        surface: Surface::Integral,
    };
    let ctc = CtcGains::<R, 1, 1> {
        g_v: SVector::from([r(8.0)]),
        g_d: SVector::from([r(32.0)]),
        g_f: SMatrix::from([[r(100.0)]]),
    };
    let u1 = arm.ns_vsc(&q, &qd, &joint, &ns);
    let u2 = arm.t_vsc(&q, &qd, &lambda, &free, &SVector::from([r(0.0)]), &t);
    let u3 = arm.ctc(&q, &qd, &lambda, &free, &ctc);
    [u1[0] + u2[0] + u3[0], u1[1] + u2[1] + u3[1]]
}

/// The laws in f64, for a caller in C (or nobody: the symbol keeps them compiled).
#[unsafe(no_mangle)]
pub extern "C" fn vsc_no_std_laws_f64(out: &mut [f64; 2]) {
    *out = laws::<f64>();
}

/// The laws in f32.
#[unsafe(no_mangle)]
pub extern "C" fn vsc_no_std_laws_f32(out: &mut [f32; 2]) {
    *out = laws::<f32>();
}

/// Without `std` the crate brings its own panic handler; generated code never panics,
/// but nalgebra's indexing paths exist in the dependency graph.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}
