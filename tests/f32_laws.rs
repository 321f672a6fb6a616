//! The f32 laws agree with the f64 laws to 1e-4 relative on the paper's Example:
//! states along the trajectory q2d = t/2 − 1, q1d = q2d² for t in [0, 4] (on it and
//! off it, inside and outside the boundary layer), the Example's gains
//! (`TVscGains::paper_example()`, `CtcGains::paper_example()`) and Theorem 1 gains with
//! bounds for 0.1 ≤ α, β, γ ≤ 2.
//!
//! Both scalars get the same inputs: each input is rounded to f32 first and the f64 law
//! runs on those values exactly, so the comparison measures the rounding inside the
//! generated code, not the rounding of the inputs.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use common::tolerance::assert_close_f32;
use vsc::nalgebra::{Matrix2, SMatrix, SVector, Vector1, Vector2};
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, PaperTrajectory, ReferenceSample, Surface, TVsc, TVscGains,
    Trajectory,
};

/// Relative agreement the issue asks for.
const REL: f64 = 1e-4;

/// Norm-wise floor: outputs are compared relative to max(|u|, 1).
const FLOOR: f64 = 1.0;

/// Rounds a vector or matrix to f32.
fn narrow<const R: usize, const C: usize>(x: &SMatrix<f64, R, C>) -> SMatrix<f32, R, C> {
    x.map(|v| v as f32)
}

/// The f32 values, exactly, as f64.
fn widen<const R: usize, const C: usize>(x: &SMatrix<f32, R, C>) -> SMatrix<f64, R, C> {
    x.map(f64::from)
}

fn narrow_reference<const K: usize>(r: &ReferenceSample<f64, K, 1>) -> ReferenceSample<f32, K, 1> {
    ReferenceSample {
        position: narrow(&r.position),
        velocity: narrow(&r.velocity),
        acceleration: narrow(&r.acceleration),
        force: narrow(&r.force),
    }
}

fn widen_reference<const K: usize>(r: &ReferenceSample<f32, K, 1>) -> ReferenceSample<f64, K, 1> {
    ReferenceSample {
        position: widen(&r.position),
        velocity: widen(&r.velocity),
        acceleration: widen(&r.acceleration),
        force: widen(&r.force),
    }
}

/// Theorem 1 gains for the Example: C = 5, the Example's boundary layer, and bounds of
/// eq. (21) for 0.1 ≤ α, β ≤ 2 around the nominal 1 (|ΔM_ii| ≤ 1, M constant so N̂ = 0)
/// and a bias bound Ĥ of the size of the Example's H along the trajectory.
fn ns_gains<R: vsc::Real>() -> NsVscGains<R, 2> {
    let r = R::from_f64;
    NsVscGains {
        c: Vector2::new(r(5.0), r(5.0)),
        epsilon1: r(0.01),
        epsilon2: r(1.0),
        m_hat: Matrix2::new(r(1.0), r(0.0), r(0.0), r(1.0)),
        n_hat: Matrix2::new(r(0.0), r(0.0), r(0.0), r(0.0)),
        h_hat: Vector2::new(r(20.0), r(20.0)),
    }
}

/// One Example state: the time, x2 = q2 and its rate (q1 = x2² on the manifold), and λ.
struct State {
    t: f64,
    x2: f64,
    dx2: f64,
    lambda: f64,
}

/// t = 0, 0.02, ..., 4; on the trajectory (offset 0), and off it by offsets that put the
/// sliding variable inside the boundary layer and far outside it, with λ around the
/// Example's λ_d = 3.
fn states() -> Vec<State> {
    let mut states = Vec::new();
    for k in 0..=200 {
        let t = 0.02 * f64::from(k);
        let x2d = t / 2.0 - 1.0;
        for (amplitude, frequency) in [(0.0, 0.0), (0.004, 7.0), (0.05, 3.0), (0.4, 1.3)] {
            states.push(State {
                t,
                x2: x2d + amplitude * (frequency * t).sin(),
                dx2: 0.5 + amplitude * frequency * (frequency * t).cos(),
                lambda: 3.0 + 2.0 * amplitude * (2.0 * t).cos(),
            });
        }
    }
    states
}

#[test]
fn f32_laws_agree_with_f64_along_the_example() {
    let plant64 = PaperPlant::<f64>::default();
    let plant32 = PaperPlant::<f32>::default();
    let (t64, t32) = (
        TVscGains::<f64, 1, 1>::paper_example(),
        TVscGains::<f32, 1, 1>::paper_example(),
    );
    let mut t64_integral = t64;
    t64_integral.surface = Surface::Integral;
    let mut t32_integral = t32;
    t32_integral.surface = Surface::Integral;
    let (c64, c32) = (
        CtcGains::<f64, 1, 1>::paper_example(),
        CtcGains::<f32, 1, 1>::paper_example(),
    );
    let (ns64, ns32) = (ns_gains::<f64>(), ns_gains::<f32>());
    let mut worst = [0.0_f64; 3];
    for state in states() {
        let q = narrow(&Vector2::new(state.x2 * state.x2, state.x2));
        let qd = narrow(&Vector2::new(2.0 * state.x2 * state.dx2, state.dx2));
        let lambda = narrow(&Vector1::new(state.lambda));
        let free = narrow_reference(&Trajectory::<f64, 1, 1>::sample(&PaperTrajectory, state.t));
        let joint = narrow_reference(&Trajectory::<f64, 2, 1>::sample(&PaperTrajectory, state.t));
        let integral = narrow(&Vector1::new(0.1 * (state.x2 - (state.t / 2.0 - 1.0))));
        let (q64, qd64, lambda64) = (widen(&q), widen(&qd), widen(&lambda));
        let (free64, joint64, integral64) = (
            widen_reference(&free),
            widen_reference(&joint),
            widen(&integral),
        );
        let at = format!(
            "t = {:.2}, x2 = {:.4}, x2' = {:.4}",
            state.t, state.x2, state.dx2
        );

        let mut compare =
            |k: usize, actual: &SVector<f32, 2>, expected: &SVector<f64, 2>, what: &str| {
                let scale = expected.amax().max(FLOOR);
                worst[k] = worst[k].max((widen(actual) - expected).amax() / scale);
                assert_close_f32(actual, expected, REL, FLOOR, &format!("{what} at {at}"));
            };
        compare(
            0,
            &plant32.ns_vsc(&q, &qd, &joint, &ns32),
            &plant64.ns_vsc(&q64, &qd64, &joint64, &ns64),
            "ns_vsc",
        );
        for (g32, g64, surface) in [
            (&t32, &t64, "proportional"),
            (&t32_integral, &t64_integral, "integral"),
        ] {
            compare(
                1,
                &plant32.t_vsc(&q, &qd, &lambda, &free, &integral, g32),
                &plant64.t_vsc(&q64, &qd64, &lambda64, &free64, &integral64, g64),
                &format!("t_vsc ({surface} surface)"),
            );
            assert_close_f32(
                &plant32.t_vsc_force_sensitivity(&q, &qd, &lambda, &free, &integral, g32),
                &plant64.t_vsc_force_sensitivity(&q64, &qd64, &lambda64, &free64, &integral64, g64),
                REL,
                FLOOR,
                &format!("t_vsc_force_sensitivity at {at}"),
            );
        }
        compare(
            2,
            &plant32.ctc(&q, &qd, &lambda, &free, &c32),
            &plant64.ctc(&q64, &qd64, &lambda64, &free64, &c64),
            "ctc",
        );
        assert_close_f32(
            &plant32.ctc_force_sensitivity(&q, &qd, &lambda, &free, &c32),
            &plant64.ctc_force_sensitivity(&q64, &qd64, &lambda64, &free64, &c64),
            REL,
            FLOOR,
            &format!("ctc_force_sensitivity at {at}"),
        );
    }
    println!(
        "largest relative difference f32 vs f64: ns_vsc {:.1e}, t_vsc {:.1e}, ctc {:.1e}",
        worst[0], worst[1], worst[2]
    );
}
