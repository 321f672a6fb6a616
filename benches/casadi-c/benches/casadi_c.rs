//! The Rust `vsc::plant!` generates (`f64`) against CasADi's own C code generation of
//! the very same CasADi Functions, compiled at `-O3` and called through FFI: one
//! criterion group per plant and function, side by side in one run:
//!
//! - `generated_f64`: the generated method, inlined into the loop as into a user's
//!   controller;
//! - `generated_f64_outlined`: the same behind a call that is never inlined, as the C
//!   function is called (so the two differ by the code alone);
//! - `casadi_c`: CasADi's C function.
//!
//! ```text
//! cargo bench --manifest-path benches/casadi-c/Cargo.toml
//! ```
//!
//! Before timing, each pair is checked to give the same numbers (to 1e-12 relative).
//! The C function's inputs, outputs and work vectors are allocated once, outside the
//! timed loop (`vsc_bench_casadi_c::Call`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vsc::Parameters;

#[allow(dead_code, reason = "the plants are shared with the tests")]
#[path = "../../../tests/common/plants.rs"]
mod plants;

#[allow(dead_code, reason = "shared with benches/laws.rs, which times more")]
#[path = "../../cases/mod.rs"]
mod cases;

mod side_by_side;

use cases::{Calling, Case, Kernel, Laws};
use side_by_side::checked_call;

/// Every kernel of one plant: generated Rust and CasADi's C in one group each.
fn plant<P, const N: usize, const M: usize, const K: usize>(
    c: &mut Criterion,
    name: &str,
    (plant, case): (P, Case<f64, N, M, K>),
    parameters: &[f64],
) where
    P: Laws<f64, N, M, K>,
{
    for kernel in Kernel::ALL {
        let what = format!("{name}/{kernel}");
        let mut call = checked_call(name, kernel, &plant, &case, parameters);
        let mut group = c.benchmark_group(&what);
        cases::bench(&mut group, "generated_f64", kernel, &plant, &case);
        cases::bench_calling(
            &mut group,
            "generated_f64_outlined",
            kernel,
            &plant,
            &case,
            Calling::Outlined,
        );
        group.bench_function("casadi_c", |b| b.iter(|| black_box(&mut call).call()));
        group.finish();
    }
}

fn laws(c: &mut Criterion) {
    let paper = cases::paper_plant();
    let p = paper.0.parameters();
    plant(c, "PaperPlant", paper, &p);
    let wall = cases::wall_arm();
    let p = wall.0.parameters();
    plant(c, "WallArm", wall, &p);
    let arm = cases::planar_arm3();
    let p = arm.0.parameters();
    plant(c, "PlanarArm3", arm, &p);
}

criterion_group! {
    name = benches;
    config = cases::config();
    targets = laws
}
criterion_main!(benches);
