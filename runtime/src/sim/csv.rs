//! A run as CSV, through the `csv` crate: one row per recorded sample, its columns
//! named by the plant's declaration.

use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use super::run::{Run, Sample};
use crate::{Named, Plant, Trajectory, TransformedPlant};

impl<const N: usize, const M: usize> Run<N, M> {
    /// Writes the run of `plant` (its type names the columns) as CSV to `out`: the
    /// columns `t`, the coordinates and the velocities by their declared names
    /// ([`Named`]), then `lambda` (`lambda1`, … for
    /// more than one constraint) and `u1` … `uN`.
    ///
    /// `t` is the sample's `k · output_step` with at most nine decimals (`0.3`, not
    /// `0.30000000000000004`); every other number is written in the shortest form that
    /// reads back to the same `f64`.
    ///
    /// # Example
    ///
    /// ```
    /// # extern crate vsc_runtime as vsc;
    /// use vsc_derive::plant;
    ///
    /// plant! {
    ///     pub struct Bead {
    ///         coordinates: [x, y],
    ///         velocities: [dx, dy],
    ///         parameters: { m: 1.0 },
    ///         inertia: [[m, 0.0], [0.0, m]],
    ///         bias: [0.0, 9.81 * m],
    ///         constraint: [y - x.powi(2)],
    ///     }
    /// }
    /// use vsc::nalgebra::Vector2;
    /// use vsc::sim::{OpenLoop, Options, simulate};
    ///
    /// let bead = Bead::default();
    /// let hold = OpenLoop(|_t: f64| Vector2::new(0.0, 9.81));
    /// let options = Options { t_end: 0.1, output_step: 0.05, ..Options::default() };
    /// let (q0, qd0) = (Vector2::new(0.5, 0.25), Vector2::zeros());
    /// let run = simulate(&bead, &hold, &q0, &qd0, &options)?;
    ///
    /// let mut csv = Vec::new();
    /// run.write_csv(&bead, &mut csv)?;
    /// let csv = String::from_utf8(csv)?;
    /// assert!(csv.starts_with("t,x,y,dx,dy,lambda,u1,u2\n0,0.5,0.25,"));
    /// assert_eq!(csv.lines().count(), 1 + 3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    ///
    /// Those of writing to `out`, and two columns of one name (a coordinate named `t`,
    /// `lambda` or `u1`, say), which a reader by column name would confuse.
    pub fn write_csv<Pl, W>(&self, plant: &Pl, out: W) -> csv::Result<()>
    where
        Pl: Named<N> + Plant<f64, N, M>,
        W: Write,
    {
        let _ = plant;
        let header = self.header::<Pl>();
        self.write_rows(out, header, |_| Vec::new())
    }

    /// [`Run::write_csv`] with the tracking of a transformed law: after `u`, the free
    /// coordinates `x2` and their rates `dx2` (`x2_1`, `dx2_1`, … for more than one),
    /// and the reference's `x2d`, `dx2d`, `ddx2d` and `lambda_d`, from `plant`'s chart
    /// and `trajectory` at each sample's time.
    ///
    /// # Errors
    ///
    /// Those of [`Run::write_csv`], also for a coordinate or velocity named like a
    /// tracking column (`x2`, say).
    pub fn write_tracking_csv<Pl, Tr, W, const P: usize>(
        &self,
        plant: &Pl,
        trajectory: &Tr,
        out: W,
    ) -> csv::Result<()>
    where
        Pl: Named<N> + TransformedPlant<f64, N, M, P>,
        Tr: Trajectory<f64, P, M>,
        W: Write,
    {
        let mut header = self.header::<Pl>();
        for name in ["x2", "dx2", "x2d", "dx2d", "ddx2d"] {
            header.extend(numbered(name, "_", P));
        }
        header.extend(numbered("lambda_d", "_", M));
        self.write_rows(out, header, |sample| {
            let (x2, x2_dot) = plant.chart(&sample.q, &sample.qd);
            let reference = trajectory.sample(sample.t);
            [
                x2,
                x2_dot,
                reference.position,
                reference.velocity,
                reference.acceleration,
            ]
            .iter()
            .flat_map(|v| v.iter().copied().collect::<Vec<_>>())
            .chain(reference.force.iter().copied())
            .collect()
        })
    }

    /// [`Run::write_csv`] to a new file at `path` (replaced if it exists).
    ///
    /// # Errors
    ///
    /// Those of creating and writing the file.
    pub fn save_csv<Pl>(&self, plant: &Pl, path: &Path) -> csv::Result<()>
    where
        Pl: Named<N> + Plant<f64, N, M>,
    {
        self.write_csv(plant, File::create(path)?)
    }

    /// [`Run::write_tracking_csv`] to a new file at `path` (replaced if it exists).
    ///
    /// # Errors
    ///
    /// Those of creating and writing the file.
    pub fn save_tracking_csv<Pl, Tr, const P: usize>(
        &self,
        plant: &Pl,
        trajectory: &Tr,
        path: &Path,
    ) -> csv::Result<()>
    where
        Pl: Named<N> + TransformedPlant<f64, N, M, P>,
        Tr: Trajectory<f64, P, M>,
    {
        self.write_tracking_csv(plant, trajectory, File::create(path)?)
    }

    /// `t`, the coordinates, the velocities, `lambda` and `u`.
    fn header<Pl: Named<N>>(&self) -> Vec<String> {
        let mut header = vec!["t".to_string()];
        header.extend(Pl::COORDINATES.iter().map(ToString::to_string));
        header.extend(Pl::VELOCITIES.iter().map(ToString::to_string));
        header.extend(numbered("lambda", "", M));
        header.extend((1..=N).map(|k| format!("u{k}")));
        header
    }

    /// The header, then one row per sample: its own columns and `extra`'s.
    fn write_rows<W: Write>(
        &self,
        out: W,
        header: Vec<String>,
        extra: impl Fn(&Sample<N, M>) -> Vec<f64>,
    ) -> csv::Result<()> {
        if let Some((k, name)) = header
            .iter()
            .enumerate()
            .find(|(k, name)| header[..*k].contains(name))
        {
            return Err(csv::Error::from(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "the CSV would have two columns named `{name}` (columns {} and {}): \
                     rename the plant's coordinate or velocity of that name in its \
                     declaration",
                    1 + header.iter().position(|n| n == name).unwrap_or(k),
                    k + 1
                ),
            )));
        }
        let mut writer = csv::Writer::from_writer(out);
        writer.write_record(&header)?;
        for sample in &self.samples {
            let values = sample
                .q
                .iter()
                .chain(sample.qd.iter())
                .chain(sample.lambda.iter())
                .chain(sample.u.iter())
                .copied()
                .chain(extra(sample));
            let row = core::iter::once(time(sample.t)).chain(values.map(|v| v.to_string()));
            writer.write_record(row.collect::<Vec<_>>())?;
        }
        writer.flush()?;
        Ok(())
    }
}

/// `name` alone for one column, else `name<separator>1` … `name<separator>count`.
fn numbered(name: &str, separator: &str, count: usize) -> Vec<String> {
    if count == 1 {
        vec![name.to_string()]
    } else {
        (1..=count)
            .map(|k| format!("{name}{separator}{k}"))
            .collect()
    }
}

/// `t` with nine decimals, trailing zeros dropped: a sample's time is `k · output_step`,
/// whose binary rounding (`0.30000000000000004`) is not a time anyone set.
fn time(t: f64) -> String {
    let fixed = format!("{t:.9}");
    let trimmed = fixed.trim_end_matches('0').trim_end_matches('.');
    if trimmed.is_empty() || trimmed == "-" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::time;

    #[test]
    fn times_have_no_binary_rounding() {
        assert_eq!(time(3.0 * 0.1), "0.3");
        assert_eq!(time(600.0 * 0.005), "3");
        assert_eq!(time(0.0), "0");
        assert_eq!(time(1.25e-4), "0.000125");
    }
}
