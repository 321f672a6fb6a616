//! A run as CSV (`Run::write_csv`, `Run::write_tracking_csv`): columns named by the
//! declaration, times that are `k · output_step` without binary rounding, and every
//! value read back to the same `f64`.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use vsc::nalgebra::Vector2;
use vsc::sim::{Options, Run, TVscLaw, simulate};
use vsc::{
    ForceFilter, ModelErrorBounds, Named, PaperTrajectory, TVscGains, Trajectory, TransformedPlant,
};

vsc::plant! {
    /// A URDF plant: its coordinates are its joints.
    pub struct Planar3 {
        urdf: "tests/urdf/planar3.urdf",
        constraint: [tool.z + 0.5, tool.r02],
    }
}

vsc::plant! {
    /// The paper's plant with coordinates named like the tracking columns.
    pub struct Clashing {
        coordinates: [x1, x2],
        velocities: [dx1, dx2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * x1 * x2, -80.0 * gamma * x2.powi(2) * dx2],
        constraint: [x1 - x2.powi(2)],
        tangent: [x2],
    }
}

/// The paper's closed loop (T-VSC, true α = β = γ = 2) for 0.3 s, sampled every 5 ms.
fn paper_run() -> Run<2, 1> {
    let law = TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    };
    let truth = PaperPlant {
        alpha: 2.0,
        beta: 2.0,
        gamma: 2.0,
    };
    let options = Options {
        t_end: 0.3,
        output_step: 0.005,
        ..Options::default()
    };
    let (q0, qd0) = (Vector2::new(1.0, -1.0), Vector2::new(-1.0, 0.5));
    simulate(&truth, &law, &q0, &qd0, &options).expect("a valid run")
}

fn read(csv: &[u8]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_reader(csv);
    let header = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_run_reads_back_exactly_under_its_declared_names() {
    let run = paper_run();
    let mut out = Vec::new();
    run.write_csv(&PaperPlant::default(), &mut out).unwrap();
    let (header, rows) = read(&out);
    assert_eq!(
        header,
        ["t", "q1", "q2", "dq1", "dq2", "lambda", "u1", "u2"]
    );
    assert_eq!(rows.len(), 61);
    assert_eq!(rows.len(), run.samples.len());
    for (k, (row, sample)) in rows.iter().zip(&run.samples).enumerate() {
        // 0.005 k to nine decimals: "0.015", never "0.015000000000000001".
        let t: f64 = row[0].parse().unwrap();
        assert_eq!(
            t,
            (k as f64 * 0.005 * 1e9).round() / 1e9,
            "row {k}: {}",
            row[0]
        );
        assert!(
            row[0].len() <= 5,
            "row {k}'s time {} is not the grid's",
            row[0]
        );
        let values: Vec<f64> = row[1..].iter().map(|v| v.parse().unwrap()).collect();
        let expected: Vec<f64> = sample
            .q
            .iter()
            .chain(&sample.qd)
            .chain(&sample.lambda)
            .chain(&sample.u)
            .copied()
            .collect();
        assert_eq!(values, expected, "row {k}");
    }
}

#[test]
fn tracking_columns_are_the_chart_and_the_reference_at_each_time() {
    let run = paper_run();
    let plant = PaperPlant::default();
    let mut out = Vec::new();
    run.write_tracking_csv(&plant, &PaperTrajectory, &mut out)
        .unwrap();
    let (header, rows) = read(&out);
    assert_eq!(
        header[8..],
        ["x2", "dx2", "x2d", "dx2d", "ddx2d", "lambda_d"]
    );
    for (row, sample) in rows.iter().zip(&run.samples) {
        let values: Vec<f64> = row[8..].iter().map(|v| v.parse().unwrap()).collect();
        let (x2, x2_dot) = plant.chart(&sample.q, &sample.qd);
        let reference: vsc::ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(sample.t);
        assert_eq!(
            values,
            [
                x2[0],
                x2_dot[0],
                reference.position[0],
                reference.velocity[0],
                reference.acceleration[0],
                reference.force[0]
            ]
        );
    }
}

#[test]
fn a_urdf_plant_names_its_coordinates_by_its_joints() {
    assert_eq!(Planar3::<f64>::COORDINATES, ["shoulder", "elbow", "wrist"]);
    assert_eq!(Planar3::<f64>::VELOCITIES.len(), 3);
    assert!(
        Planar3::<f64>::VELOCITIES
            .iter()
            .zip(Planar3::<f64>::COORDINATES)
            .all(|(v, q)| v.contains(q)),
        "{:?}",
        Planar3::<f64>::VELOCITIES
    );
}

#[test]
fn a_coordinate_named_like_a_tracking_column_is_refused_not_written_twice() {
    let run = paper_run();
    let mut out = Vec::new();
    run.write_csv(&Clashing::default(), &mut out).unwrap();
    let error = run
        .write_tracking_csv(&Clashing::default(), &PaperTrajectory, Vec::new())
        .unwrap_err();
    assert!(
        error
            .to_string()
            .contains("two columns named `x2` (columns 3 and 9)"),
        "{error}"
    );
}
