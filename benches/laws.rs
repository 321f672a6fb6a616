//! Per-call cost of the generated laws and heavier kernels against the numeric
//! reference: for each plant of `tests/common/plants.rs` and each kernel of
//! `cases::Kernel`, one criterion group with the generated code in `f64` and `f32` and
//! `vsc::reference::Reference` (`f64`) side by side.
//!
//! ```text
//! cargo bench --bench laws
//! ```
//!
//! CasADi's own C code of the same functions is timed by `benches/casadi-c`; the
//! results are in docs/PERFORMANCE.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vsc::reference::Reference;
use vsc::{Ctc, CtcController, RawTangent, TVsc, TVscController};

#[allow(dead_code, reason = "the plants are shared with the tests")]
#[path = "../tests/common/plants.rs"]
mod plants;

#[allow(
    dead_code,
    reason = "shared with benches/casadi-c, which calls it differently"
)]
mod cases;

use cases::{Case, Kernel, Laws};

/// The generated `f64` and `f32` code and the reference on one plant, checking first
/// that the state is on the manifold and that all three agree there.
fn plant<P, Q, const N: usize, const M: usize, const K: usize>(
    c: &mut Criterion,
    name: &str,
    (plant, case): (P, Case<f64, N, M, K>),
    single: Q,
) where
    P: Laws<f64, N, M, K> + RawTangent<N, M, K>,
    Q: Laws<f32, N, M, K>,
{
    let reference = Reference(&plant);
    let single_case = case.to_f32();
    let phi = plant.constraint(&case.q);
    let velocity = plant.jacobian(&case.q) * case.qd;
    assert!(
        phi.amax() < 1e-12 && velocity.amax() < 1e-12,
        "{name}: the state is not on the manifold: φ = {phi}, J q' = {velocity}"
    );
    for kernel in Kernel::ALL {
        let generated = cases::evaluate(kernel, &plant, &case);
        let what = format!("{name}/{kernel}");
        cases::assert_close(
            &generated,
            &cases::evaluate(kernel, &reference, &case),
            1e-9,
            &format!("{what}: generated f64 vs reference"),
        );
        cases::assert_close(
            &cases::evaluate(kernel, &single, &single_case),
            &generated,
            1e-3,
            &format!("{what}: generated f32 vs f64"),
        );
        let mut group = c.benchmark_group(&what);
        cases::bench(&mut group, "generated_f64", kernel, &plant, &case);
        cases::bench(&mut group, "generated_f32", kernel, &single, &single_case);
        cases::bench(&mut group, "reference_f64", kernel, &reference, &case);
        group.finish();
    }
}

/// One sampling period of the controller types beside the bare laws they call: what
/// the digital force loop's filter, the sampled boundary layer and the integral update
/// add to `t_vsc` and `ctc` (f64, 1 kHz).
fn steps<P, const N: usize, const M: usize, const K: usize>(
    c: &mut Criterion,
    name: &str,
    (plant, case): (P, cases::Case<f64, N, M, K>),
) where
    P: TVsc<f64, N, M, K> + Ctc<f64, N, M, K> + Copy,
{
    let mut t_vsc = TVscController::new(plant, case.t_vsc, 1e-3).expect("the gains are valid");
    let mut ctc = CtcController::new(plant, case.ctc, 1e-3).expect("the gains are valid");
    let mut group = c.benchmark_group(format!("{name}/step"));
    group.bench_function("t_vsc", |b| {
        b.iter(|| {
            black_box(&plant).t_vsc(
                black_box(&case.q),
                &case.qd,
                &case.lambda,
                &case.free,
                &case.integral,
                &case.t_vsc,
            )
        })
    });
    group.bench_function("TVscController::step", |b| {
        b.iter(|| t_vsc.step(black_box(&case.q), &case.qd, &case.lambda, &case.free))
    });
    group.bench_function("ctc", |b| {
        b.iter(|| {
            black_box(&plant).ctc(
                black_box(&case.q),
                &case.qd,
                &case.lambda,
                &case.free,
                &case.ctc,
            )
        })
    });
    group.bench_function("CtcController::step", |b| {
        b.iter(|| ctc.step(black_box(&case.q), &case.qd, &case.lambda, &case.free))
    });
    group.finish();
}

/// The three plants at their nominal parameters, in `f64` and `f32`; the controller
/// types' `step`; and the cost of the libm call the arms' code spends most of its time
/// in.
fn laws(c: &mut Criterion) {
    let mut group = c.benchmark_group("libm");
    group.bench_function("sin_cos_f64", |b| b.iter(|| black_box(1.77_f64).sin_cos()));
    group.bench_function("sin_cos_f32", |b| b.iter(|| black_box(1.77_f32).sin_cos()));
    group.finish();
    use plants::{PaperPlant, PlanarArm3, WallArm};
    plant(
        c,
        "PaperPlant",
        cases::paper_plant(),
        PaperPlant::<f32>::default(),
    );
    plant(c, "WallArm", cases::wall_arm(), WallArm::<f32>::default());
    plant(
        c,
        "PlanarArm3",
        cases::planar_arm3(),
        PlanarArm3::<f32>::default(),
    );
    steps(c, "PaperPlant", cases::paper_plant());
    steps(c, "WallArm", cases::wall_arm());
    steps(c, "PlanarArm3", cases::planar_arm3());
}

criterion_group! {
    name = benches;
    config = cases::config();
    targets = laws
}
criterion_main!(benches);
