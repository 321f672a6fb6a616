//! The paper's T-VSC as a digital controller: the force error against the force
//! filter's coefficient, the control rate, a period of measurement delay and the force
//! sensor (docs/MATH.md, "The digital force loop"; the tables are in docs/DIGITAL.md).
//!
//! ```text
//! cargo run --release --example digital
//! ```
//!
//! Every run is the paper's Example (the nominal model α = β = γ = 1 on the true plant
//! α = β = γ = 2, t ∈ [0, 4], the paper's gains) sampled at the given rate.

#[expect(
    dead_code,
    reason = "this example needs the initial state and output step only"
)]
#[path = "common/paper_example.rs"]
mod paper_example;
#[path = "common/paper_plant.rs"]
mod paper_plant;
#[path = "common/table.rs"]
mod table;

use std::error::Error;

use vsc::sim::{ForceSensor, Mode, Options, Run, TVscLaw, simulate};
use vsc::{ForceFilter, ModelErrorBounds, PaperTrajectory, TVscGains, Trajectory};

use paper_plant::PaperPlant;
use table::{Table, sci};

/// The paper's G_f.
const FORCE_GAIN: f64 = 100.0;

/// The rates of the tables, in Hz.
const RATES: [f64; 3] = [250.0, 1000.0, 4000.0];

/// The filters of the first table: `a (1 + G_f)` from slow to the edge of the rule,
/// and the one tuned for a period of delay.
fn filters() -> Vec<(String, ForceFilter<f64>)> {
    let mut filters: Vec<(String, ForceFilter<f64>)> = [0.25, 0.5, 1.0, 1.5, 1.9]
        .into_iter()
        .map(|rho: f64| {
            let name = if rho == 1.0 {
                "1 (deadbeat)".to_owned()
            } else {
                format!("{rho}")
            };
            (name, ForceFilter::Coefficient(rho / (1.0 + FORCE_GAIN)))
        })
        .collect();
    let delay_coefficient = 1.0
        / (1.0 + 2.0 * FORCE_GAIN + 2.0 * (FORCE_GAIN * (FORCE_GAIN + 1.0)).sqrt())
        * (1.0 + FORCE_GAIN);
    filters.push((
        format!("{delay_coefficient:.3} (one-sample delay)"),
        ForceFilter::OneSampleDelay,
    ));
    filters
}

/// max |λ − λd| over t ≥ 0.1 s and over the whole run, and max |q2 − q2d|.
fn errors(run: &Run<2, 1>) -> (f64, f64, f64) {
    run.samples
        .iter()
        .fold((0.0, 0.0, 0.0), |(late, all, q2), s| {
            let r = <PaperTrajectory as Trajectory<f64, 1, 1>>::sample(&PaperTrajectory, s.t);
            let force = (s.lambda[0] - r.force[0]).abs();
            (
                if s.t >= 0.1 {
                    f64::max(late, force)
                } else {
                    late
                },
                f64::max(all, force),
                f64::max(q2, (s.q[1] - r.position[0]).abs()),
            )
        })
}

/// The paper's VSC at `rate` with `filter`, `delay` periods of delay and `sensor`.
fn run(
    rate: f64,
    filter: ForceFilter<f64>,
    delay: usize,
    sensor: ForceSensor,
) -> Result<Run<2, 1>, Box<dyn Error>> {
    let truth = PaperPlant {
        alpha: 2.0,
        beta: 2.0,
        gamma: 2.0,
    };
    let law = TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter: filter,
        model_error: ModelErrorBounds::default(),
    };
    let options = Options {
        mode: Mode::Sampled { rate },
        output_step: paper_example::output_step(Mode::Sampled { rate }),
        delay,
        force_sensor: sensor,
        ..Options::default()
    };
    let (q0, qd0) = paper_example::initial_state();
    Ok(simulate(&truth, &law, &q0, &qd0, &options)?)
}

/// A table cell: `late / all` force errors, or the divergence time.
fn cell(run: &Run<2, 1>) -> String {
    match &run.divergence {
        Some(d) => format!("diverges at {:.3} s", d.t),
        None => {
            let (late, all, _) = errors(run);
            format!("{} / {}", sci(late), sci(all))
        }
    }
}

/// An empty table with the column `first` and one column per rate.
fn by_rate(first: &str) -> Table {
    let header: Vec<String> = std::iter::once(first.to_owned())
        .chain(RATES.iter().map(|r| format!("{r} Hz")))
        .collect();
    Table::new(&header.iter().map(String::as_str).collect::<Vec<_>>())
}

fn main() -> Result<(), Box<dyn Error>> {
    let continuous = {
        let truth = PaperPlant {
            alpha: 2.0,
            beta: 2.0,
            gamma: 2.0,
        };
        let law = TVscLaw {
            plant: PaperPlant::default(),
            gains: TVscGains::paper_example(),
            trajectory: PaperTrajectory,
            force_filter: ForceFilter::Deadbeat,
            model_error: ModelErrorBounds::default(),
        };
        let (q0, qd0) = paper_example::initial_state();
        simulate(&truth, &law, &q0, &qd0, &Options::default())?
    };
    println!(
        "T-VSC on (2, 2, 2), the paper's gains: max|λ − λd| over t ≥ 0.1 s / over the whole run.\n\
         Continuous loop: {}\n",
        cell(&continuous)
    );
    for delay in [0, 1] {
        println!(
            "Force filter λf ← λf + a (λm − λf), a (1 + G_f) as listed; a period-mean force \
             sensor; {delay} period(s) of measurement delay:\n"
        );
        let mut table = by_rate("a (1 + G_f)");
        for (name, filter) in filters() {
            let mut row = vec![name];
            for rate in RATES {
                row.push(cell(&run(rate, filter, delay, ForceSensor::PeriodMean)?));
            }
            table.push(row);
        }
        println!("{table}");
    }
    println!("The force sensor, deadbeat filter, no delay:\n");
    let mut table = by_rate("sensor");
    for (name, sensor) in [
        ("period mean", ForceSensor::PeriodMean),
        ("instantaneous", ForceSensor::Instantaneous),
    ] {
        let mut row = vec![name.to_owned()];
        for rate in RATES {
            row.push(cell(&run(rate, ForceFilter::Deadbeat, 0, sensor)?));
        }
        table.push(row);
    }
    println!("{table}");
    Ok(())
}
