//! A simulated run as CSV.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use vsc::sim::Run;

/// The CSV header of a run with `n` coordinates and `m` constraints: time,
/// coordinates, velocities, contact force, inputs; for the paper's plant
/// `t,q1,q2,dq1,dq2,lambda,u1,u2`.
pub fn header(n: usize, m: usize) -> String {
    fn numbered(name: &'static str, count: usize) -> impl Iterator<Item = String> {
        (1..=count).map(move |k| format!("{name}{k}"))
    }
    let lambda: Vec<String> = if m == 1 {
        vec!["lambda".to_owned()]
    } else {
        numbered("lambda", m).collect()
    };
    std::iter::once("t".to_owned())
        .chain(numbered("q", n))
        .chain(numbered("dq", n))
        .chain(lambda)
        .chain(numbered("u", n))
        .collect::<Vec<_>>()
        .join(",")
}

/// Writes every sample of `run` to `path` under [`header`]: t to the microsecond (the
/// integrator's output grid carries rounding, 0.30000000000000004), every other number
/// in the shortest form that reads back exactly.
pub fn write_run<const N: usize, const M: usize>(path: &Path, run: &Run<N, M>) -> io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "{}", header(N, M))?;
    for s in &run.samples {
        write!(out, "{:.6}", s.t)?;
        for value in s.q.iter().chain(&s.qd).chain(&s.lambda).chain(&s.u) {
            write!(out, ",{value}")?;
        }
        writeln!(out)?;
    }
    out.flush()
}
