//! Line figures: time series of several runs beside their reference, drawn to PNG in
//! the embedded font (see `output.rs`).

use std::error::Error;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use vsc::sim::{Run, Sample};

/// The pixel size of a figure.
const SIZE: (u32, u32) = (1100, 600);

/// The width kept right of the plot for the legend, in pixels.
const LEGEND_WIDTH: u32 = 300;

/// A curve may stretch the y axis to at most this many times the span of the curves
/// that may not be clipped; beyond, it is clipped and its legend entry says so.
const CLIP_FACTOR: f64 = 6.0;

/// How a curve is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line (a simulated run).
    Solid,
    /// A thinner dashed line (the desired value), drawn last so that a run tracking
    /// it shows on both sides and between the dashes.
    Dashed,
}

impl Stroke {
    fn width(self) -> u32 {
        match self {
            Self::Solid => 3,
            Self::Dashed => 2,
        }
    }
}

/// One labelled curve of a figure.
pub struct Curve {
    /// The legend entry.
    pub label: String,
    /// The line colour.
    pub color: RGBColor,
    /// Solid or dashed.
    pub stroke: Stroke,
    /// `(t, value)` points in time order.
    pub points: Vec<(f64, f64)>,
    /// Whether the curve may leave the axis range (a run that loses tracking) rather
    /// than squash the others.
    pub may_clip: bool,
}

/// One signal of a sample of a plant with `N` coordinates and `M` constraints (by
/// default the paper's two and one), plotted over time.
pub type Signal<const N: usize = 2, const M: usize = 1> = fn(&Sample<N, M>) -> f64;

/// The computed torque controller's colour.
pub const CTC_COLOR: RGBColor = RGBColor(214, 39, 40);

/// The variable structure controller's colour.
pub const VSC_COLOR: RGBColor = RGBColor(31, 119, 180);

impl Curve {
    /// `signal` over one run, solid; the legend names where the run diverged if it
    /// did. A curve that `may_clip` leaves the axis rather than squash the others.
    pub fn of_run<const N: usize, const M: usize>(
        name: &str,
        run: &Run<N, M>,
        signal: Signal<N, M>,
        color: RGBColor,
        may_clip: bool,
    ) -> Self {
        let label = match &run.divergence {
            Some(d) => format!("{name} (diverged at t = {:.3})", d.t),
            None => name.to_owned(),
        };
        Self {
            label,
            color,
            stroke: Stroke::Solid,
            points: run.samples.iter().map(|s| (s.t, signal(s))).collect(),
            may_clip,
        }
    }

    /// A desired value, black and dashed.
    pub fn desired(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.to_owned(),
            color: BLACK,
            stroke: Stroke::Dashed,
            points,
            may_clip: false,
        }
    }
}

/// A figure: curves over a common time axis.
pub struct Figure {
    /// The caption.
    pub title: String,
    /// The time axis.
    pub t_range: Range<f64>,
    /// The quantity on the y axis, with its unit.
    pub y_label: String,
    /// The curves, drawn in this order.
    pub curves: Vec<Curve>,
}

impl Figure {
    /// Draws the figure to the PNG file `path`.
    pub fn save(&self, path: &Path) -> Result<(), Box<dyn Error>> {
        let (y_range, clipped) = self.y_range();
        let root = BitMapBackend::new(path, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 26))
            .margin(18)
            .margin_right(LEGEND_WIDTH)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(self.t_range.clone(), y_range.clone())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 20))
            .x_label_formatter(&|t| tick_label(*t, &self.t_range))
            .y_label_formatter(&|y| tick_label(*y, &y_range))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()?;
        let mut legend = Vec::new();
        for curve in &self.curves {
            let style = curve.color.stroke_width(curve.stroke.width());
            for part in clip(&curve.points, &y_range) {
                match curve.stroke {
                    Stroke::Solid => chart.draw_series(LineSeries::new(part, style))?,
                    Stroke::Dashed => {
                        chart.draw_series(DashedLineSeries::new(part, 10, 6, style))?
                    }
                };
            }
            let clipped = clipped && curve.may_clip && leaves(&curve.points, &y_range);
            let label = if clipped {
                format!(
                    "{} (clipped, peak {})",
                    curve.label,
                    Sig(peak(&curve.points))
                )
            } else {
                curve.label.clone()
            };
            legend.push((label, style, curve.stroke));
        }
        draw_legend(&root, &legend)?;
        root.present()?;
        Ok(())
    }

    /// The y axis: every curve's range, unless a `may_clip` curve would stretch it
    /// beyond [`CLIP_FACTOR`] times the others' span; then the others' range, padded
    /// so that the clipped curve is seen leaving it. `true` if something is clipped.
    fn y_range(&self) -> (Range<f64>, bool) {
        let kept = bounds(self.curves.iter().filter(|c| !c.may_clip));
        let all = bounds(self.curves.iter());
        let span = |(lo, hi): (f64, f64)| (hi - lo).max(1e-3 * lo.abs().max(hi.abs()).max(1.0));
        if span(all) <= CLIP_FACTOR * span(kept) {
            let pad = 0.08 * span(all);
            (all.0 - pad..all.1 + pad, false)
        } else {
            let pad = 0.5 * span(kept);
            (kept.0 - pad..kept.1 + pad, true)
        }
    }
}

/// The smallest and largest value of the curves (`(0, 1)` if there are none).
fn bounds<'a>(curves: impl Iterator<Item = &'a Curve>) -> (f64, f64) {
    let (lo, hi) = curves
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 1.0) }
}

/// The legend, right of the plot: a short line stroked like each curve, and its
/// label.
fn draw_legend(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    entries: &[(String, ShapeStyle, Stroke)],
) -> Result<(), Box<dyn Error>> {
    let x = (SIZE.0 - LEGEND_WIDTH) as i32 + 12;
    for (k, (label, style, stroke)) in entries.iter().enumerate() {
        let y = 90 + 32 * k as i32;
        let line = vec![(x, y), (x + 36, y)];
        match stroke {
            Stroke::Solid => root.draw(&PathElement::new(line, *style))?,
            Stroke::Dashed => root.draw(&DashedPathElement::new(line, 7, 4, *style))?,
        }
        let font = ("sans-serif", 18).into_font().color(&BLACK);
        let text_style = font.pos(Pos::new(HPos::Left, VPos::Center));
        root.draw(&Text::new(label.as_str(), (x + 46, y), text_style))?;
    }
    Ok(())
}

/// A tick value with as many decimals as the axis span needs and no trailing zeros.
fn tick_label(y: f64, range: &Range<f64>) -> String {
    let decimals = (3.0 - (range.end - range.start).log10().floor()).max(0.0) as usize;
    let text = format!("{y:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

/// A number in three significant digits, without an exponent for moderate magnitudes.
struct Sig(f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let magnitude = self.0.abs();
        if magnitude != 0.0 && !(1e-3..1e5).contains(&magnitude) {
            return write!(f, "{:.2e}", self.0);
        }
        let decimals = (2.0 - magnitude.max(1e-3).log10().floor()).max(0.0) as usize;
        write!(f, "{:.decimals$}", self.0)
    }
}

/// The value of largest magnitude.
fn peak(points: &[(f64, f64)]) -> f64 {
    points
        .iter()
        .map(|p| p.1)
        .fold(0.0, |peak, y| if y.abs() > peak.abs() { y } else { peak })
}

/// Whether some point lies outside `range`.
fn leaves(points: &[(f64, f64)], range: &Range<f64>) -> bool {
    points.iter().any(|p| !range.contains(&p.1))
}

/// The parts of the polyline `points` inside the y `range`, cut where it crosses a
/// bound.
fn clip(points: &[(f64, f64)], range: &Range<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut parts = Vec::new();
    let mut part: Vec<(f64, f64)> = Vec::new();
    let at = |a: (f64, f64), b: (f64, f64), s: f64| (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (enter, exit) = if a.1 == b.1 {
            if range.contains(&a.1) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let s_lo = (range.start - a.1) / (b.1 - a.1);
            let s_hi = (range.end - a.1) / (b.1 - a.1);
            (s_lo.min(s_hi).max(0.0), s_lo.max(s_hi).min(1.0))
        };
        if enter > exit {
            parts.push(std::mem::take(&mut part));
            continue;
        }
        let (p, q) = (at(a, b, enter), at(a, b, exit));
        if part.last() != Some(&p) {
            parts.push(std::mem::take(&mut part));
            part.push(p);
        }
        part.push(q);
        if exit < 1.0 {
            parts.push(std::mem::take(&mut part));
        }
    }
    parts.push(part);
    parts.retain(|p| p.len() >= 2);
    parts
}
