//! The paper's Example (Section IV) over a grid of true parameters: both controllers,
//! each with the nominal model α = β = γ = 1, on every (α, β, γ) of an n x n x n grid
//! of [0.1, 2]³, the paper's range of parameter variation (n = 10 unless given).
//!
//! ```text
//! cargo run --release --example sweep [-- [n] [--rate <Hz>]]
//! ```
//!
//! With `--rate`, both controllers run as digital controllers at that rate (input held
//! for one period, the force reading through the deadbeat filter of docs/MATH.md, "The
//! digital force loop", VSC's boundary layer sized for the box's model error, "The
//! sampled boundary layer"); otherwise in continuous time. Prints, per controller, the fraction of runs that keep max |q2 − q2d| < 0.01 (a run
//! that diverges fails), and the runs per second; writes heat maps of the largest
//! tracking and force errors over (α, γ) at the β nearest the nominal and at β = 2 to
//! `target/vsc-sweep/`.

#[path = "common/output.rs"]
mod output;
#[path = "common/paper_example.rs"]
mod paper_example;
#[path = "common/paper_plant.rs"]
mod paper_plant;

use std::error::Error;
use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use vsc::ModelErrorBounds;
use vsc::sim::Mode;

use paper_example::{Controller, Metrics};
use paper_plant::PaperPlant;

/// A run tracks if it keeps max |q2 − q2d| below this to t = 4.
const TRACKING_TOLERANCE: f64 = 0.01;

/// The paper's range of each parameter, Section IV.
const RANGE: (f64, f64) = (0.1, 2.0);

/// The model's error on the box (docs/MATH.md, "The sampled boundary layer"): the
/// true free-coordinate mass `4 α q2² + β` is at least 1/10 of the nominal
/// `4 q2² + 1`, and the nominal bias feeds back the velocity with a gain of at most
/// `|8 q2 q2' − 80 q2²| / (4 q2² + 1) ≤ 88/5` for |q2|, |q2'| ≤ 1. Sampled, VSC's
/// boundary layer is sized for them.
const MODEL_ERROR: ModelErrorBounds<f64> = ModelErrorBounds {
    mass_ratio: 1.0 / RANGE.0,
    bias_velocity_gain: 88.0 / 5.0,
};

/// Grid points per parameter unless the command line gives another number.
const DEFAULT_POINTS: usize = 10;

/// Every run of the sweep: `metrics[c][i][j][k]` for controller `c` at
/// (α, β, γ) = (values[i], values[j], values[k]), flattened.
struct Sweep {
    values: Vec<f64>,
    metrics: Vec<Metrics>,
}

/// The controller and grid indices (i, j, k) of the `index`-th run on an n³ grid,
/// controllers outermost, γ innermost.
fn grid_point(index: usize, n: usize) -> (usize, (usize, usize, usize)) {
    let n3 = n * n * n;
    (
        index / n3,
        (index % n3 / (n * n), index % (n * n) / n, index % n),
    )
}

impl Sweep {
    /// The metrics of controller `controller` at (values[i], values[j], values[k]).
    fn get(&self, controller: usize, (i, j, k): (usize, usize, usize)) -> &Metrics {
        let n = self.values.len();
        &self.metrics[((controller * n + i) * n + j) * n + k]
    }

    /// The metrics of `controller` over the whole grid.
    fn of(&self, controller: usize) -> &[Metrics] {
        let n3 = self.values.len().pow(3);
        &self.metrics[controller * n3..(controller + 1) * n3]
    }
}

/// The command line: grid points per parameter and the mode.
fn arguments() -> Result<(usize, Mode), Box<dyn Error>> {
    let (mut points, mut mode) = (DEFAULT_POINTS, Mode::Continuous);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--rate" {
            let rate: f64 = args
                .next()
                .ok_or("--rate needs a control rate in Hz, as in --rate 1000")?
                .parse()
                .map_err(|e| format!("--rate needs a control rate in Hz: {e}"))?;
            mode = Mode::Sampled { rate };
        } else {
            points = arg.parse().map_err(|e| {
                format!(
                    "`{arg}` is not a number of grid points ({e}); usage: sweep [n] [--rate <Hz>]"
                )
            })?;
        }
    }
    Ok((points, mode))
}

fn main() -> Result<(), Box<dyn Error>> {
    let (points, mode) = arguments()?;
    if points < 2 {
        return Err("the grid needs at least 2 points per parameter".into());
    }
    output::register_figure_font()?;
    let dir = output::output_dir("vsc-sweep")?;
    let values: Vec<f64> = (0..points)
        .map(|i| RANGE.0 + (RANGE.1 - RANGE.0) * i as f64 / (points - 1) as f64)
        .collect();
    let runs = 2 * points.pow(3);
    let loop_kind = match mode {
        Mode::Continuous => "continuous".to_owned(),
        Mode::Sampled { rate } => format!("sampled at {rate} Hz"),
    };
    println!(
        "The paper's Example on {points}³ true (α, β, γ) in [{}, {}]³, CTC and VSC, \
         {loop_kind}: {runs} runs on {} threads",
        RANGE.0,
        RANGE.1,
        rayon::current_num_threads()
    );
    let start = Instant::now();
    let sweep = run_sweep(values, mode)?;
    let elapsed = start.elapsed().as_secs_f64();
    for c in 0..Controller::BOTH.len() {
        print_summary(&sweep, c);
    }
    println!(
        "{runs} runs in {elapsed:.1} s: {:.0} runs per second",
        runs as f64 / elapsed
    );
    for j in slices(&sweep.values) {
        draw_heat_maps(&dir, &sweep, j)?;
    }
    println!("Heat maps in {}", dir.display());
    Ok(())
}

/// Every controller on every grid point, in parallel, with a progress bar.
fn run_sweep(values: Vec<f64>, mode: Mode) -> Result<Sweep, Box<dyn Error>> {
    let n = values.len();
    let runs = Controller::BOTH.len() * n * n * n;
    let bar = ProgressBar::new(runs as u64).with_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} runs, {per_sec}, {eta} left",
    )?);
    let metrics = (0..runs)
        .into_par_iter()
        .map(|index| {
            let (c, (i, j, k)) = grid_point(index, n);
            let truth = PaperPlant {
                alpha: values[i],
                beta: values[j],
                gamma: values[k],
            };
            let run = paper_example::run(&truth, Controller::BOTH[c], mode, MODEL_ERROR);
            bar.inc(1);
            run.map(|run| Metrics::of(&run))
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    Ok(Sweep { values, metrics })
}

/// Whether a run kept max |q2 − q2d| below [`TRACKING_TOLERANCE`] to the end.
fn tracks(m: &Metrics) -> bool {
    m.divergence.is_none() && m.q2 < TRACKING_TOLERANCE
}

/// Controller `c`'s success rate, divergences, and worst tracking error.
fn print_summary(sweep: &Sweep, c: usize) {
    let runs = sweep.of(c);
    let good = runs.iter().filter(|m| tracks(m)).count();
    let diverged = runs.iter().filter(|m| m.divergence.is_some()).count();
    let worst = (0..runs.len())
        .max_by(|&a, &b| runs[a].q2.total_cmp(&runs[b].q2))
        .map(|w| grid_point(w, sweep.values.len()).1)
        .unwrap_or_default();
    let v = |i: usize| sweep.values[i];
    println!(
        "{}: {good}/{} runs ({:.1} %) keep max|q2 − q2d| < {TRACKING_TOLERANCE}; {diverged} \
         diverged; worst max|q2 − q2d| = {:.3e} at (α, β, γ) = ({:.3}, {:.3}, {:.3})",
        Controller::BOTH[c].name().to_uppercase(),
        runs.len(),
        100.0 * good as f64 / runs.len() as f64,
        sweep.get(c, worst).q2,
        v(worst.0),
        v(worst.1),
        v(worst.2),
    );
}

/// The β indices of the slices to map: the one nearest the nominal β = 1, and the
/// largest (β = 2).
fn slices(values: &[f64]) -> Vec<usize> {
    let nominal = (0..values.len())
        .min_by(|&a, &b| (values[a] - 1.0).abs().total_cmp(&(values[b] - 1.0).abs()))
        .unwrap_or(0);
    let mut slices = vec![nominal, values.len() - 1];
    slices.dedup();
    slices
}

/// What a heat map shows.
#[derive(Clone, Copy)]
enum Quantity {
    /// max |q2 − q2d|.
    Tracking,
    /// max |λ − λ_d|.
    Force,
}

impl Quantity {
    /// The quantity of one run.
    fn value(self, m: &Metrics) -> f64 {
        match self {
            Self::Tracking => m.q2,
            Self::Force => m.force,
        }
    }

    /// The file-name stem.
    fn file(self) -> &'static str {
        match self {
            Self::Tracking => "tracking",
            Self::Force => "force",
        }
    }

    /// The caption's name of the quantity.
    fn title(self) -> &'static str {
        match self {
            Self::Tracking => "max |q₂ − q₂d|",
            Self::Force => "max |λ − λd|",
        }
    }
}

/// The pixel size of a heat-map figure: two panels and a colour bar.
const HEAT_SIZE: (u32, u32) = (1300, 620);

/// The smallest error the colour scale resolves.
const FLOOR: f64 = 1e-12;

/// Both quantities' heat maps over (α, γ) at β = values[j].
fn draw_heat_maps(dir: &Path, sweep: &Sweep, j: usize) -> Result<(), Box<dyn Error>> {
    let beta = sweep.values[j];
    for quantity in [Quantity::Tracking, Quantity::Force] {
        let path = dir.join(format!("{}-beta-{beta:.2}.png", quantity.file()));
        let root = BitMapBackend::new(&path, HEAT_SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let title = format!(
            "{} over (α, γ) at β = {beta:.2}; gray: diverged",
            quantity.title()
        );
        let root = root.titled(&title, ("sans-serif", 26))?;
        let (panels, bar) = root.split_horizontally(HEAT_SIZE.0 - 170);
        let scale = log_scale(sweep, j, quantity);
        let halves = panels.split_evenly((1, 2));
        for (c, area) in halves.iter().enumerate() {
            draw_panel(area, sweep, c, j, quantity, scale)?;
        }
        draw_color_bar(&bar, scale)?;
        root.present()?;
    }
    Ok(())
}

/// The range of log10 of the quantity over both panels of the slice, floored at
/// [`FLOOR`].
fn log_scale(sweep: &Sweep, j: usize, quantity: Quantity) -> (f64, f64) {
    let n = sweep.values.len();
    let logs = (0..Controller::BOTH.len()).flat_map(|c| {
        (0..n).flat_map(move |i| {
            (0..n).filter_map(move |k| {
                let m = sweep.get(c, (i, j, k));
                m.divergence
                    .is_none()
                    .then(|| quantity.value(m).max(FLOOR).log10())
            })
        })
    });
    let (lo, hi) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    if lo < hi {
        (lo.floor(), hi.ceil())
    } else {
        (lo.floor() - 1.0, lo.floor() + 1.0)
    }
}

/// Controller `c`'s heat map at β = values[j]: a cell per (α, γ), coloured by log10
/// of the quantity.
fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    sweep: &Sweep,
    c: usize,
    j: usize,
    quantity: Quantity,
    scale: (f64, f64),
) -> Result<(), Box<dyn Error>> {
    let values = &sweep.values;
    let n = values.len() as i32;
    let mut chart = ChartBuilder::on(area)
        .caption(
            Controller::BOTH[c].name().to_uppercase(),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(56)
        .y_label_area_size(64)
        .build_cartesian_2d((0..n - 1).into_segmented(), (0..n - 1).into_segmented())?;
    let grid_value = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) => values
            .get(*i as usize)
            .map_or_else(String::new, |x| format!("{x:.2}")),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("α")
        .y_desc("γ")
        .x_labels(values.len())
        .y_labels(values.len())
        .x_label_formatter(&grid_value)
        .y_label_formatter(&grid_value)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 22))
        .draw()?;
    let cells = (0..n).flat_map(|i| (0..n).map(move |k| (i, k)));
    chart.draw_series(cells.map(|(i, k)| {
        let m = sweep.get(c, (i as usize, j, k as usize));
        let color = match m.divergence {
            Some(_) => RGBColor(170, 170, 170),
            None => viridis((quantity.value(m).max(FLOOR).log10() - scale.0) / (scale.1 - scale.0)),
        };
        let corner = |i, k| (SegmentValue::Exact(i), SegmentValue::Exact(k));
        Rectangle::new([corner(i, k), corner(i + 1, k + 1)], color.filled())
    }))?;
    Ok(())
}

/// The colour bar: log10 of the quantity from `scale.0` (bottom) to `scale.1` (top).
fn draw_color_bar(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    scale: (f64, f64),
) -> Result<(), Box<dyn Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption("log₁₀", ("sans-serif", 20))
        .margin_top(12)
        .margin_bottom(68)
        .margin_left(30)
        .right_y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, scale.0..scale.1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(((scale.1 - scale.0) as usize + 1).min(14))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()?;
    let steps = 200;
    let dy = (scale.1 - scale.0) / steps as f64;
    chart.draw_series((0..steps).map(|s| {
        let y = scale.0 + s as f64 * dy;
        let color = viridis((s as f64 + 0.5) / steps as f64);
        Rectangle::new([(0.0, y), (1.0, y + dy)], color.filled())
    }))?;
    Ok(())
}

/// The viridis colour map at `x` in [0, 1] (clamped), interpolated between five of
/// its colours.
fn viridis(x: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = x.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
