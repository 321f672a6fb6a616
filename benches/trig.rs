//! Does a law's time depend on its input? `PlanarArm3`'s `t_vsc` and `ctc` timed at
//! states whose joint angles are scaled from 10⁻³ to 10³ rad (the same kernel, other
//! arguments for sin and cos), with the platform's libm or, with the feature, vsc's
//! branch-free sine and cosine:
//!
//! ```text
//! cargo bench --bench trig
//! cargo bench --bench trig --features branch-free-trig
//! ```
//!
//! The spread between the fastest and the slowest state is the input dependence.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vsc::{Ctc, TVsc};

#[allow(dead_code, reason = "the plants are shared with the tests")]
#[path = "../tests/common/plants.rs"]
mod plants;

#[allow(dead_code, reason = "shared with the other benches")]
mod cases;

/// The scales of the joint angles.
const SCALES: [f64; 4] = [1e-3, 1.0, 1e1, 1e3];

fn laws(c: &mut Criterion) {
    let (plant, case) = cases::planar_arm3();
    let trig = if cfg!(feature = "branch-free-trig") {
        "branch-free"
    } else {
        "libm"
    };
    let mut group = c.benchmark_group(format!("PlanarArm3/{trig}"));
    for scale in SCALES {
        let q = case.q * scale;
        group.bench_function(format!("t_vsc/angles-{scale:e}"), |b| {
            b.iter(|| {
                black_box(&plant).t_vsc(
                    black_box(&q),
                    black_box(&case.qd),
                    black_box(&case.lambda),
                    black_box(&case.free),
                    black_box(&case.integral),
                    black_box(&case.t_vsc),
                )
            })
        });
        group.bench_function(format!("ctc/angles-{scale:e}"), |b| {
            b.iter(|| {
                black_box(&plant).ctc(
                    black_box(&q),
                    black_box(&case.qd),
                    black_box(&case.lambda),
                    black_box(&case.free),
                    black_box(&case.ctc),
                )
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = cases::config();
    targets = laws
}
criterion_main!(benches);
