//! The generated Rust against CasADi's C as in `benches/casadi_c.rs`, timed for a
//! noisy machine: the two sides alternate in short rounds (2 000 calls each, 300
//! rounds), so that a burst of load hits both alike, and the table gives the fastest
//! round and the 10th percentile of each side, and their ratios. Pinned to one core:
//!
//! ```text
//! cd benches/casadi-c && nice -n -19 taskset -c 1 cargo bench --bench interleaved [FILTER]
//! ```
//!
//! `FILTER` keeps the rows whose `Plant/kernel` contains it. Each plant's row
//! `sin, cos of q` times `Real::sin` and `Real::cos` of every coordinate alone (the
//! generated code's only calls with libm, which fuses each pair into one `sincos`):
//! that part of a kernel's time is the same library code on both sides.

use std::hint::black_box;
use std::time::Instant;

use vsc::nalgebra::SVector;
use vsc::{Parameters, Real};
use vsc_bench_casadi_c::Call;

#[allow(dead_code, reason = "the plants are shared with the tests")]
#[path = "../../../tests/common/plants.rs"]
mod plants;

#[allow(dead_code, reason = "shared with benches/laws.rs, which times more")]
#[macro_use]
#[path = "../../cases/mod.rs"]
mod cases;

mod side_by_side;

use cases::{Case, Kernel, Laws};
use side_by_side::checked_call;

/// Calls per round and side.
const CALLS: usize = 2_000;
/// Rounds per kernel.
const ROUNDS: usize = 300;

/// ns per call of `CALLS` calls of `kernel`, inlined into the loop as in
/// `cases::bench` (`cases::on_kernel`).
#[inline(never)]
fn time_generated<P, const N: usize, const M: usize, const K: usize>(
    kernel: Kernel,
    plant: &P,
    x: &Case<f64, N, M, K>,
) -> f64
where
    P: Laws<f64, N, M, K>,
{
    macro_rules! time {
        ($call:expr) => {{
            let start = Instant::now();
            for _ in 0..CALLS {
                black_box($call);
            }
            start.elapsed().as_secs_f64() * 1e9 / CALLS as f64
        }};
    }
    on_kernel!(kernel, plant, x, time)
}

/// ns per call of `CALLS` calls of the C function.
#[inline(never)]
fn time_c(call: &mut Call) -> f64 {
    let start = Instant::now();
    for _ in 0..CALLS {
        black_box(black_box(&mut *call).call());
    }
    start.elapsed().as_secs_f64() * 1e9 / CALLS as f64
}

/// ns per evaluation of sin and cos of every entry of `q`.
#[inline(never)]
fn time_sin_cos<const N: usize>(q: &SVector<f64, N>) -> f64 {
    let start = Instant::now();
    for _ in 0..CALLS {
        let q = black_box(q);
        black_box(q.map(|angle| (Real::sin(angle), Real::cos(angle))));
    }
    start.elapsed().as_secs_f64() * 1e9 / CALLS as f64
}

/// The fastest of a side's rounds and their 10th percentile, ns per call.
struct Summary {
    min: f64,
    p10: f64,
}

impl Summary {
    fn of(mut rounds: Vec<f64>) -> Self {
        rounds.sort_by(f64::total_cmp);
        Summary {
            min: rounds[0],
            p10: rounds[rounds.len() / 10],
        }
    }
}

/// Every kernel of one plant whose `Plant/kernel` contains `filter`, one table row
/// each, then the row of its coordinates' sine and cosine; whether any kernel was timed.
fn plant<P, const N: usize, const M: usize, const K: usize>(
    name: &str,
    (plant, case): (P, Case<f64, N, M, K>),
    parameters: &[f64],
    filter: &str,
) -> bool
where
    P: Laws<f64, N, M, K>,
{
    let mut timed = false;
    for kernel in Kernel::ALL {
        let what = format!("{name}/{kernel}");
        if !what.contains(filter) {
            continue;
        }
        let mut call = checked_call(name, kernel, &plant, &case, parameters);
        let (mut generated, mut c) = (Vec::new(), Vec::new());
        for _ in 0..ROUNDS {
            generated.push(time_generated(kernel, &plant, &case));
            c.push(time_c(&mut call));
        }
        timed = true;
        let (generated, c) = (Summary::of(generated), Summary::of(c));
        println!(
            "| {name} | `{kernel}` | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} | {:.2} |",
            generated.min,
            c.min,
            generated.min / c.min,
            generated.p10,
            c.p10,
            generated.p10 / c.p10,
        );
    }
    if timed {
        let sin_cos = Summary::of((0..ROUNDS).map(|_| time_sin_cos(&case.q)).collect());
        println!(
            "| {name} | sin, cos of q ({N} angles) | {:.1} | | | {:.1} | | |",
            sin_cos.min, sin_cos.p10
        );
    }
    timed
}

fn main() {
    let filter = std::env::args()
        .skip(1)
        .find(|arg| !arg.starts_with('-'))
        .unwrap_or_default();
    println!(
        "| plant | function | generated, min | C, min | ratio | generated, p10 | C, p10 | ratio |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    let paper = cases::paper_plant();
    let p = paper.0.parameters();
    let mut timed = plant("PaperPlant", paper, &p, &filter);
    let wall = cases::wall_arm();
    let p = wall.0.parameters();
    timed |= plant("WallArm", wall, &p, &filter);
    let arm = cases::planar_arm3();
    let p = arm.0.parameters();
    timed |= plant("PlanarArm3", arm, &p, &filter);
    if !timed {
        eprintln!(
            "no kernel matches {filter:?}: a filter keeps the rows whose `Plant/kernel` \
             contains it, e.g. `WallArm` or `PlanarArm3/ctc`"
        );
        std::process::exit(2);
    }
}
