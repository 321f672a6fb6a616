//! How cost grows with the robot, n = 2..=8 links (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo bench --manifest-path benches/scaling/Cargo.toml
//! ```
//!
//! 1. times the macro's pipeline cold (Python and CasADi run, no cache; median of 3)
//!    for each chain and counts each law's operations and emitted bytes;
//! 2. times `t_vsc` and `ns_vsc` per call with criterion (group `chain`);
//! 3. prints the markdown table of docs/PERFORMANCE.md and writes the plot to
//!    docs/perf-scaling.png.
//!
//! A criterion filter (`-- t_vsc`) times only what it matches; the table then shows the
//! figures criterion measured before, or `–`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{BenchmarkId, Criterion};
use vsc::nalgebra::{SMatrix, SVector};
use vsc::{NsVsc, NsVscGains, ReferenceSample, Surface, TVsc, TVscGains};
use vsc_bench_scaling::report::{self, Row, TIMED};
use vsc_bench_scaling::*;

/// Criterion's group of the laws.
const GROUP: &str = "chain";

fn bench_laws(c: &mut Criterion) {
    let mut group = c.benchmark_group(GROUP);
    macro_rules! bench {
        ($plant:ident, $n:literal, $p:literal) => {{
            let plant = $plant::<f64>::default();
            let (q, qd) = state::<$n>();
            let lambda = SVector::<f64, 1>::from([2.0]);
            let free: ReferenceSample<f64, $p, 1> = ReferenceSample {
                position: SVector::from_fn(|i, _| q[i + 1] + 0.01),
                velocity: SVector::from_fn(|i, _| qd[i + 1] - 0.02),
                acceleration: SVector::repeat(0.1),
                force: SVector::from([3.0]),
            };
            let joint: ReferenceSample<f64, $n, 1> = ReferenceSample {
                position: q.add_scalar(0.01),
                velocity: qd.add_scalar(-0.02),
                acceleration: SVector::repeat(0.1),
                force: SVector::from([3.0]),
            };
            let integral = SVector::<f64, $p>::repeat(0.001);
            let t_gains = TVscGains {
                c: SVector::repeat(5.0),
                epsilon1: 0.01,
                epsilon2: 1.0,
                w_hat: SVector::repeat(16.0),
                g_f: SMatrix::from_element(100.0),
                surface: Surface::Proportional,
            };
            let ns_gains = NsVscGains {
                c: SVector::repeat(5.0),
                epsilon1: 0.01,
                epsilon2: 1.0,
                m_hat: SMatrix::from_element(0.1),
                n_hat: SMatrix::from_element(0.1),
                h_hat: SVector::repeat(1.0),
            };
            group.bench_function(BenchmarkId::new("t_vsc", $n), |b| {
                b.iter(|| {
                    plant.t_vsc(
                        black_box(&q),
                        black_box(&qd),
                        black_box(&lambda),
                        black_box(&free),
                        black_box(&integral),
                        black_box(&t_gains),
                    )
                })
            });
            group.bench_function(BenchmarkId::new("ns_vsc", $n), |b| {
                b.iter(|| {
                    plant.ns_vsc(
                        black_box(&q),
                        black_box(&qd),
                        black_box(&joint),
                        black_box(&ns_gains),
                    )
                })
            });
        }};
    }
    for_each_chain!(bench);
    group.finish();
}

fn main() {
    // CARGO_TARGET_TMPDIR is <target>/tmp: criterion's results go beside it, where
    // the report reads them back.
    let criterion_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).parent().map_or_else(
        || PathBuf::from("target/criterion"),
        |t| t.join("criterion"),
    );
    let mut criterion = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .output_directory(&criterion_dir)
        .configure_from_args();
    let testing = std::env::args().any(|a| a == "--test");

    eprintln!("codegen: the planar chains, cold (CasADi runs), n = 2..=8 ...");
    let mut rows: Vec<Row> = SIZES
        .iter()
        .map(|&n| report::codegen(n, if testing { 1 } else { 3 }))
        .collect();

    bench_laws(&mut criterion);
    criterion.final_summary();
    if testing {
        return;
    }

    for row in &mut rows {
        for (k, law) in TIMED.iter().enumerate() {
            row.ns_per_call[k] = report::criterion_ns(&criterion_dir, GROUP, law, row.n);
            row.fastest_ns[k] = report::criterion_fastest_ns(&criterion_dir, GROUP, law, row.n);
        }
    }
    println!("\n{}", report::markdown(&rows));
    let png = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/perf-scaling.png");
    match report::plot(&rows, &png) {
        Ok(()) => println!("plot: {}", png.display()),
        Err(error) => {
            eprintln!("cannot draw {}: {error}", png.display());
            std::process::exit(1);
        }
    }
}
