//! A simulated run of a two-coordinate, one-constraint plant as CSV.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use vsc::sim::Run;

/// The CSV header: time, coordinates, velocities, contact force, inputs.
pub const HEADER: &str = "t,q1,q2,dq1,dq2,lambda,u1,u2";

/// Writes every sample of `run` to `path` under [`HEADER`]: t to the microsecond (the
/// integrator's output grid carries rounding, 0.30000000000000004), every other number
/// in the shortest form that reads back exactly.
pub fn write_run(path: &Path, run: &Run<2, 1>) -> io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "{HEADER}")?;
    for s in &run.samples {
        writeln!(
            out,
            "{:.6},{},{},{},{},{},{},{}",
            s.t, s.q[0], s.q[1], s.qd[0], s.qd[1], s.lambda[0], s.u[0], s.u[1]
        )?;
    }
    out.flush()
}
