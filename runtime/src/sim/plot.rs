//! Figures of simulated runs (feature `plot`): time series beside their reference,
//! tracking and force errors on a log scale, inputs with their actuator limits.
//!
//! A [`Figure`] holds [`Curve`]s over a common time axis and is drawn by
//! [`Figure::save`], in the format the file extension names: `.svg` through plotters'
//! SVG backend (vector, so anti-aliased by the viewer; text as `<text>` elements) or
//! `.png` through its bitmap backend. The bitmap backend strokes lines without
//! anti-aliasing, so a PNG is rendered at [`SUPERSAMPLING`] times its size and
//! averaged down. Text is drawn in DejaVu Sans, embedded: no system font is assumed;
//! in a PNG it is laid out by this module (plotters' bitmap text drops each glyph's
//! side bearing, which opens gaps inside words).
//!
//! The runs are drawn first, in the order given, and the reference last, thin, dark and
//! dashed: where a run tracks it exactly, the reference's dashes run along the middle
//! of the run's wider line, so both show (drawn first, a reference was hidden under a
//! run that tracks it; drawn last and as wide, it hid the run).
//!
//! ```
//! # extern crate vsc_runtime as vsc;
//! use vsc::nalgebra::SVector;
//! use vsc::sim::plot::{Color, Curve, Figure};
//! use vsc::sim::{Run, Sample};
//!
//! // A hand-built run of a plant with one coordinate and one constraint: q = sin t.
//! let sample = |t: f64| Sample::<1, 1> {
//!     t,
//!     q: SVector::from([t.sin()]),
//!     qd: SVector::from([t.cos()]),
//!     lambda: SVector::from([1.0]),
//!     lambda_measured: SVector::from([1.0]),
//!     u: SVector::from([t.cos()]),
//!     u_commanded: SVector::from([t.cos()]),
//!     drift_position: 0.0,
//!     drift_velocity: 0.0,
//! };
//! let run = Run {
//!     samples: (0..=100).map(|k| sample(0.02 * k as f64)).collect(),
//!     divergence: None,
//!     saturated: SVector::zeros(),
//! };
//! let figure = Figure::new("q", 0.0..2.0, "q (m)")
//!     .with(Curve::reference("desired sin t", &run, |t| t.sin()))
//!     .with(Curve::of_run("run", &run, |s| s.q[0], Color::VSC));
//! let dir = std::env::temp_dir();
//! figure.save(&dir.join("vsc-doc-q.svg"))?;
//! figure.save(&dir.join("vsc-doc-q.png"))?;
//! # Ok::<(), vsc::sim::plot::PlotError>(())
//! ```

use std::error::Error;
use std::fmt;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use nalgebra::SVector;
use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color as _, FontStyle, register_font};

use super::{Run, Sample};

mod glyphs;

/// The size of a figure, in pixels of a PNG (user units of an SVG).
pub const SIZE: (u32, u32) = (1100, 600);

/// How many times larger than [`SIZE`] a PNG is rendered before it is averaged down.
pub const SUPERSAMPLING: u32 = 3;

/// The width kept right of the plot for the legend, at scale 1.
const LEGEND_WIDTH: u32 = 300;

/// The space left above and below the values on a linear axis, as a fraction of their
/// span.
const LINEAR_PAD: f64 = 0.08;

/// A curve may stretch the y axis to at most this many times the span of the curves
/// that may not be clipped; beyond, it is clipped and its legend entry says so.
const CLIP_FACTOR: f64 = 6.0;

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl Error for PlotError {}

/// A line colour, red, green and blue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// The computed torque controller's colour (red).
    pub const CTC: Self = Self(214, 39, 40);
    /// The variable structure controller's colour (blue).
    pub const VSC: Self = Self(31, 119, 180);
    /// A reference's colour (near black: its thin dashes show on top of a run's line).
    pub const REFERENCE: Self = Self(30, 30, 30);
    /// An actuator limit's colour (orange).
    pub const LIMIT: Self = Self(230, 140, 20);
    /// Black.
    pub const BLACK: Self = Self(0, 0, 0);

    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// How a curve is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line (a simulated run).
    Solid,
    /// A thin dashed line (a reference or a limit), drawn on top of the solid ones.
    Dashed,
}

impl Stroke {
    /// The line width at scale 1.
    fn width(self) -> u32 {
        match self {
            Self::Solid => 3,
            Self::Dashed => 1,
        }
    }
}

/// The y axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// log10, whole decades; a value below `floor` (a zero error) is drawn at `floor`.
    Log {
        /// The smallest value shown, > 0.
        floor: f64,
    },
}

/// One labelled curve of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The legend entry.
    pub label: String,
    /// The line colour.
    pub color: Color,
    /// Solid or dashed.
    pub stroke: Stroke,
    /// `(t, value)` points in time order.
    pub points: Vec<(f64, f64)>,
    /// Whether the curve may leave the axis range (a run that loses tracking) rather
    /// than squash the others.
    pub may_clip: bool,
}

impl Curve {
    /// `signal` over one run, solid, never clipped; the legend names where the run
    /// diverged if it did.
    pub fn of_run<const N: usize, const M: usize>(
        name: &str,
        run: &Run<N, M>,
        signal: impl Fn(&Sample<N, M>) -> f64,
        color: Color,
    ) -> Self {
        Self {
            label: run_label(name, run),
            color,
            stroke: Stroke::Solid,
            points: run.samples.iter().map(|s| (s.t, signal(s))).collect(),
            may_clip: false,
        }
    }

    /// `|signal − reference(t)|` over one run, solid: its tracking error, for a
    /// [`Scale::Log`] figure.
    ///
    /// # Example
    ///
    /// ```
    /// # extern crate vsc_runtime as vsc;
    /// # use vsc::nalgebra::SVector;
    /// # use vsc::sim::{Run, Sample};
    /// # let sample = |t: f64| Sample::<1, 1> {
    /// #     t,
    /// #     q: SVector::from([t.sin()]),
    /// #     qd: SVector::from([t.cos()]),
    /// #     lambda: SVector::from([1.0]),
    /// #     lambda_measured: SVector::from([1.0]),
    /// #     u: SVector::from([t.cos()]),
    /// #     u_commanded: SVector::from([t.cos()]),
    /// #     drift_position: 0.0,
    /// #     drift_velocity: 0.0,
    /// # };
    /// # let run: Run<1, 1> = Run {
    /// #     samples: (0..=100).map(|k| sample(0.02 * k as f64)).collect(),
    /// #     divergence: None,
    /// #     saturated: SVector::zeros(),
    /// # };
    /// // `run`: 100 samples of q = sin t over t in [0, 2].
    /// use vsc::sim::plot::{Color, Curve};
    ///
    /// // Tracking sin t + 0.001: an error of 0.001 at every sample.
    /// let error = Curve::error_of_run("VSC", &run, |s| s.q[0], |t| t.sin() + 1e-3, Color::VSC);
    /// assert_eq!(error.points.len(), 101);
    /// assert!(error.points.iter().all(|&(_, e)| (e - 1e-3).abs() < 1e-15));
    /// ```
    pub fn error_of_run<const N: usize, const M: usize>(
        name: &str,
        run: &Run<N, M>,
        signal: impl Fn(&Sample<N, M>) -> f64,
        reference: impl Fn(f64) -> f64,
        color: Color,
    ) -> Self {
        Self {
            label: run_label(name, run),
            color,
            stroke: Stroke::Solid,
            points: run
                .samples
                .iter()
                .map(|s| (s.t, (signal(s) - reference(s.t)).abs()))
                .collect(),
            may_clip: false,
        }
    }

    /// A reference `value(t)` at the sample times of `run`: dark, thin and dashed, drawn
    /// on top of the runs.
    pub fn reference<const N: usize, const M: usize>(
        label: &str,
        run: &Run<N, M>,
        value: impl Fn(f64) -> f64,
    ) -> Self {
        Self {
            label: label.to_owned(),
            color: Color::REFERENCE,
            stroke: Stroke::Dashed,
            points: run.samples.iter().map(|s| (s.t, value(s.t))).collect(),
            may_clip: false,
        }
    }

    /// The same curve, allowed to leave the axis range (with its peak in the legend)
    /// rather than squash the others.
    ///
    /// # Example
    ///
    /// ```
    /// # extern crate vsc_runtime as vsc;
    /// # use vsc::nalgebra::SVector;
    /// # use vsc::sim::{Run, Sample};
    /// # let sample = |t: f64| Sample::<1, 1> {
    /// #     t,
    /// #     q: SVector::from([t.sin()]),
    /// #     qd: SVector::from([t.cos()]),
    /// #     lambda: SVector::from([1.0]),
    /// #     lambda_measured: SVector::from([1.0]),
    /// #     u: SVector::from([t.cos()]),
    /// #     u_commanded: SVector::from([t.cos()]),
    /// #     drift_position: 0.0,
    /// #     drift_velocity: 0.0,
    /// # };
    /// # let run: Run<1, 1> = Run {
    /// #     samples: (0..=100).map(|k| sample(0.02 * k as f64)).collect(),
    /// #     divergence: None,
    /// #     saturated: SVector::zeros(),
    /// # };
    /// // `run`: 100 samples of q = sin t over t in [0, 2].
    /// use vsc::sim::plot::{Color, Curve, Figure};
    ///
    /// // A run that loses tracking (here q · 10⁶) would squash the others to a flat line.
    /// let lost = Curve::of_run("CTC", &run, |s| 1e6 * s.q[0], Color::CTC).clipped();
    /// assert!(lost.may_clip);
    /// let figure = Figure::new("q", 0.0..2.0, "q (m)")
    ///     .with(Curve::of_run("VSC", &run, |s| s.q[0], Color::VSC))
    ///     .with(lost);
    /// figure.save(&std::env::temp_dir().join("vsc-doc-clipped.png"))?;
    /// # Ok::<(), vsc::sim::plot::PlotError>(())
    /// ```
    pub fn clipped(mut self) -> Self {
        self.may_clip = true;
        self
    }
}

/// The legend name of a run: `name`, and where it diverged if it did.
fn run_label<const N: usize, const M: usize>(name: &str, run: &Run<N, M>) -> String {
    match &run.divergence {
        Some(d) => format!("{name} (diverged at t = {:.3})", d.t),
        None => name.to_owned(),
    }
}

/// A horizontal line across the plot: an actuator limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// The legend entry.
    pub label: String,
    /// Where it is drawn.
    pub value: f64,
}

/// A figure: curves over a common time axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The caption.
    pub title: String,
    /// The time axis.
    pub t_range: Range<f64>,
    /// The quantity on the y axis, with its unit.
    pub y_label: String,
    /// Linear or logarithmic.
    pub scale: Scale,
    /// The curves: the solid ones are drawn first, then the dashed ones, each group in
    /// this order; the legend keeps this order.
    pub curves: Vec<Curve>,
    /// Horizontal lines, drawn beneath the curves.
    pub limits: Vec<Limit>,
}

impl Figure {
    /// An empty figure on a linear axis.
    pub fn new(title: &str, t_range: Range<f64>, y_label: &str) -> Self {
        Self {
            title: title.to_owned(),
            t_range,
            y_label: y_label.to_owned(),
            scale: Scale::Linear,
            curves: Vec::new(),
            limits: Vec::new(),
        }
    }

    /// The same figure with `curve` added.
    pub fn with(mut self, curve: Curve) -> Self {
        self.curves.push(curve);
        self
    }

    /// The same figure on a log10 axis, values below `floor` drawn at `floor`.
    ///
    /// # Example
    ///
    /// ```
    /// # extern crate vsc_runtime as vsc;
    /// # use vsc::nalgebra::SVector;
    /// # use vsc::sim::{Run, Sample};
    /// # let sample = |t: f64| Sample::<1, 1> {
    /// #     t,
    /// #     q: SVector::from([t.sin()]),
    /// #     qd: SVector::from([t.cos()]),
    /// #     lambda: SVector::from([1.0]),
    /// #     lambda_measured: SVector::from([1.0]),
    /// #     u: SVector::from([t.cos()]),
    /// #     u_commanded: SVector::from([t.cos()]),
    /// #     drift_position: 0.0,
    /// #     drift_velocity: 0.0,
    /// # };
    /// # let run: Run<1, 1> = Run {
    /// #     samples: (0..=100).map(|k| sample(0.02 * k as f64)).collect(),
    /// #     divergence: None,
    /// #     saturated: SVector::zeros(),
    /// # };
    /// // `run`: 100 samples of q = sin t over t in [0, 2].
    /// use vsc::sim::plot::{Color, Curve, Figure};
    ///
    /// // |q − sin t| is 0 here: drawn at the floor, 10⁻¹², the bottom of the axis.
    /// let figure = Figure::new("tracking error", 0.0..2.0, "|q − q_d| (m)")
    ///     .with(Curve::error_of_run("run", &run, |s| s.q[0], f64::sin, Color::VSC))
    ///     .log(1e-12);
    /// let path = std::env::temp_dir().join("vsc-doc-error.svg");
    /// figure.save(&path)?;
    /// assert!(std::fs::read_to_string(&path)?.contains("tracking error"));
    /// // A floor that is not positive is refused, saying what to give.
    /// let error = figure.clone().log(0.0).save(&path).unwrap_err();
    /// assert!(error.to_string().contains("give a positive finite floor"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn log(mut self, floor: f64) -> Self {
        self.scale = Scale::Log { floor };
        self
    }

    /// The same figure with the limits `±limits[joint]` of
    /// [`Options::actuator_limits`](super::Options::actuator_limits), if set.
    ///
    /// # Example
    ///
    /// ```
    /// # extern crate vsc_runtime as vsc;
    /// use vsc::nalgebra::Vector2;
    /// use vsc::sim::plot::Figure;
    ///
    /// let limits = Some(Vector2::new(40.0, 25.0));
    /// let u2 = Figure::new("u2", 0.0..3.0, "u2 (N)").with_actuator_limits(limits.as_ref(), 1);
    /// assert_eq!(u2.limits.iter().map(|l| l.value).collect::<Vec<_>>(), [25.0, -25.0]);
    /// assert_eq!(u2.limits[0].label, "actuator limit ±25.0");
    /// // Without limits (Options::actuator_limits = None), nothing is drawn.
    /// assert!(Figure::new("u2", 0.0..3.0, "u2 (N)").with_actuator_limits::<2>(None, 1).limits.is_empty());
    /// ```
    pub fn with_actuator_limits<const N: usize>(
        mut self,
        limits: Option<&SVector<f64, N>>,
        joint: usize,
    ) -> Self {
        if let Some(&limit) = limits.and_then(|l| l.get(joint)) {
            for value in [limit, -limit] {
                self.limits.push(Limit {
                    label: format!("actuator limit ±{}", Sig(limit)),
                    value,
                });
            }
        }
        self
    }

    /// Draws the figure to `path`: SVG if it ends in `.svg`, PNG if in `.png`.
    pub fn save(&self, path: &Path) -> Result<(), PlotError> {
        let fail = |e: &dyn fmt::Display| {
            PlotError(format!(
                "cannot draw the figure to `{}`: {e}",
                path.display()
            ))
        };
        if let Scale::Log { floor } = self.scale
            && !(floor > 0.0 && floor.is_finite())
        {
            return Err(fail(&format!(
                "the log axis floor is {floor}; give a positive finite floor, e.g. 1e-12"
            )));
        }
        register_figure_font().map_err(|e| fail(&e))?;
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                let root = SVGBackend::new(path, SIZE).into_drawing_area();
                self.draw(&root, 1).map_err(|e| fail(&e))?;
                root.present().map_err(|e| fail(&e))
            }
            Some("png") => self.save_png(path).map_err(|e| fail(&e)),
            _ => Err(fail(
                &"the file name must end in `.svg` or `.png`, which names the format",
            )),
        }
    }

    /// Renders at [`SUPERSAMPLING`] times [`SIZE`], averages each block of pixels into
    /// one and writes the PNG.
    fn save_png(&self, path: &Path) -> Result<(), Box<dyn Error>> {
        let s = SUPERSAMPLING;
        let (w, h) = (SIZE.0 as usize, SIZE.1 as usize);
        let big_w = w * s as usize;
        let mut big = vec![0u8; big_w * h * s as usize * 3];
        {
            let font = ab_glyph::FontRef::try_from_slice(dejavu::sans::regular())?;
            let inner = BitMapBackend::with_buffer(&mut big, (SIZE.0 * s, SIZE.1 * s));
            let root = glyphs::Glyphs { inner, font }.into_drawing_area();
            self.draw(&root, s)?;
            root.present()?;
        }
        let s = s as usize;
        let mut small = vec![0u8; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let mut sum = 0u32;
                    for dy in 0..s {
                        for dx in 0..s {
                            sum += u32::from(big[((y * s + dy) * big_w + x * s + dx) * 3 + c]);
                        }
                    }
                    small[(y * w + x) * 3 + c] = (sum / (s * s) as u32) as u8;
                }
            }
        }
        let mut backend = BitMapBackend::new(path, SIZE);
        backend.blit_bitmap((0, 0), SIZE, &small)?;
        backend.present()?;
        Ok(())
    }

    /// Draws the figure on `root`, every length multiplied by `s`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: u32,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let px = |v: u32| v * s;
        let log_floor = match self.scale {
            Scale::Linear => None,
            Scale::Log { floor } => Some(floor),
        };
        let map = |y: f64| match log_floor {
            None => y,
            Some(floor) => y.max(floor).log10(),
        };
        let curves: Vec<Curve> = self
            .curves
            .iter()
            .map(|c| Curve {
                points: c.points.iter().map(|&(t, y)| (t, map(y))).collect(),
                ..c.clone()
            })
            .collect();
        let limits: Vec<f64> = self.limits.iter().map(|l| map(l.value)).collect();
        let (y_range, clipped) = match log_floor {
            None => y_range(&curves, &limits, LINEAR_PAD),
            // Whole decades around the values, unpadded (a pad of a linear axis's
            // kind adds a decade at each end), never below the floor's decade:
            // nothing is drawn beneath the floor.
            Some(floor) => {
                let (range, clipped) = y_range(&curves, &limits, 0.0);
                let start = range.start.floor().max(floor.log10().floor());
                (start..range.end.ceil().max(start + 1.0), clipped)
            }
        };
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", px(26)))
            .margin(px(18))
            .margin_right(px(LEGEND_WIDTH))
            .x_label_area_size(px(60))
            .y_label_area_size(px(90))
            .build_cartesian_2d(self.t_range.clone(), y_range.clone())?;
        let decades = (y_range.end - y_range.start).round() as usize;
        let x_label = |t: &f64| tick_label(*t, &self.t_range);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc("t (s)")
            .y_desc(&self.y_label)
            .label_style(("sans-serif", px(18)))
            .axis_desc_style(("sans-serif", px(20)))
            .x_label_formatter(&x_label)
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(s))
            .light_line_style(RGBColor(240, 240, 240).stroke_width(s));
        let linear_label = |y: &f64| tick_label(*y, &y_range);
        if log_floor.is_some() {
            mesh.y_labels(decades + 1).y_label_formatter(&decade_label);
        } else {
            mesh.y_label_formatter(&linear_label);
        }
        mesh.draw()?;

        let t = &self.t_range;
        let limit_style = Color::LIMIT.rgb().stroke_width(px(2));
        for &y in &limits {
            let line = vec![(t.start, y), (t.end, y)];
            chart.draw_series(DashedLineSeries::new(line, px(4), px(4), limit_style))?;
        }
        let mut legend: Vec<(String, ShapeStyle, Stroke)> = Vec::new();
        if let Some(limit) = self.limits.first() {
            legend.push((limit.label.clone(), limit_style, Stroke::Dashed));
        }
        let dashed_last = curves
            .iter()
            .filter(|c| c.stroke == Stroke::Solid)
            .chain(curves.iter().filter(|c| c.stroke == Stroke::Dashed));
        for curve in dashed_last {
            let style = curve.color.rgb().stroke_width(px(curve.stroke.width()));
            for part in clip(&curve.points, &y_range) {
                match curve.stroke {
                    Stroke::Solid => chart.draw_series(LineSeries::new(part, style))?,
                    Stroke::Dashed => {
                        chart.draw_series(DashedLineSeries::new(part, px(10), px(6), style))?
                    }
                };
            }
        }
        for (curve, shown) in self.curves.iter().zip(&curves) {
            let style = curve.color.rgb().stroke_width(px(curve.stroke.width()));
            let label = if clipped && curve.may_clip && leaves(&shown.points, &y_range) {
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
        draw_legend(root, &legend, s)?;
        Ok(())
    }
}

/// Registers DejaVu Sans as the figures' `sans-serif`, once.
fn register_figure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "the embedded DejaVu Sans could not be loaded".to_owned())
        })
        .clone()
}

/// The y axis over the (mapped) curves and limits: everything, with `pad` times its
/// span above and below, unless a `may_clip` curve would stretch it beyond
/// [`CLIP_FACTOR`] times the others' span; then the others' range, padded on the side
/// the clipped curve leaves by so that it is seen leaving. `true` if
/// something is clipped.
fn y_range(curves: &[Curve], limits: &[f64], pad: f64) -> (Range<f64>, bool) {
    let kept = bounds(
        curves
            .iter()
            .filter(|c| !c.may_clip)
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(limits.iter().copied()),
    );
    let all = bounds(
        curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(limits.iter().copied()),
    );
    let span = |(lo, hi): (f64, f64)| (hi - lo).max(1e-3 * lo.abs().max(hi.abs()).max(1.0));
    if span(all) <= CLIP_FACTOR * span(kept) {
        let pad = pad * span(all);
        (all.0 - pad..all.1 + pad, false)
    } else {
        // The wide pad only on the side the clipped curve leaves by, so that a
        // quantity that is never negative (a distance) gets no negative half.
        let (wide, narrow) = (0.5 * span(kept), pad * span(kept));
        let below = if all.0 < kept.0 { wide } else { narrow };
        let above = if all.1 > kept.1 { wide } else { narrow };
        (kept.0 - below..kept.1 + above, true)
    }
}

/// The smallest and largest finite value (`(0, 1)` if there is none).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 1.0) }
}

/// The legend, right of the plot: a short line stroked like each entry, and its label.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(String, ShapeStyle, Stroke)],
    s: u32,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let s = s as i32;
    let x = (SIZE.0 - LEGEND_WIDTH) as i32 * s + 12 * s;
    for (k, (label, style, stroke)) in entries.iter().enumerate() {
        let y = (90 + 32 * k as i32) * s;
        let line = vec![(x, y), (x + 36 * s, y)];
        match stroke {
            Stroke::Solid => root.draw(&PathElement::new(line, *style))?,
            Stroke::Dashed => root.draw(&DashedPathElement::new(
                line,
                7 * s as u32,
                4 * s as u32,
                *style,
            ))?,
        }
        let font = ("sans-serif", 18 * s).into_font().color(&BLACK);
        let text_style = font.pos(Pos::new(HPos::Left, VPos::Center));
        root.draw(&Text::new(label.as_str(), (x + 46 * s, y), text_style))?;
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

/// A tick of a log axis at exponent `k`: `10⁻³`; none between whole decades.
fn decade_label(k: &f64) -> String {
    if (k - k.round()).abs() > 1e-9 {
        return String::new();
    }
    let digits: String = format!("{}", k.round() as i64)
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    format!("10{digits}")
}

/// A number in three significant digits, without an exponent for moderate magnitudes.
struct Sig(f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
    parts.iter().flat_map(|p| split_at_turns(p)).collect()
}

/// `points` cut at every local extremum, the extremum ending one part and starting the
/// next: plotters joins the segments of a thick polyline with miters, and the miter
/// of a sharp turn (an error's dip to zero on a log axis) shoots far out of the plot.
fn split_at_turns(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut parts = Vec::new();
    let mut start = 0;
    for k in 1..points.len().saturating_sub(1) {
        let (before, after) = (points[k].1 - points[k - 1].1, points[k + 1].1 - points[k].1);
        if before * after < 0.0 {
            parts.push(points[start..=k].to_vec());
            start = k;
        }
    }
    parts.push(points[start..].to_vec());
    parts
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    /// A run of one coordinate with `q = e^{−t}` and λ = 0 (an exact zero error).
    fn run() -> Run<1, 1> {
        let sample = |t: f64| Sample::<1, 1> {
            t,
            q: SVector::from([(-t).exp()]),
            qd: SVector::from([-(-t).exp()]),
            lambda: SVector::from([0.0]),
            lambda_measured: SVector::from([0.0]),
            u: SVector::from([2.0 * (3.0 * t).sin()]),
            u_commanded: SVector::from([2.0 * (3.0 * t).sin()]),
            drift_position: 0.0,
            drift_velocity: 0.0,
        };
        Run {
            samples: (0..=200).map(|k| sample(0.05 * k as f64)).collect(),
            divergence: None,
            saturated: SVector::zeros(),
        }
    }

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("vsc-plot-test-{}-{name}", std::process::id()))
    }

    #[test]
    fn an_error_figure_is_an_svg_with_the_labels_and_a_log_axis() {
        let run = run();
        let figure = Figure::new("error", 0.0..10.0, "|e|")
            .log(1e-12)
            .with(Curve::error_of_run(
                "q error",
                &run,
                |s| s.q[0],
                |_| 0.0,
                Color::VSC,
            ))
            .with(Curve::error_of_run(
                "force error",
                &run,
                |s| s.lambda[0],
                |_| 0.0,
                Color::CTC,
            ));
        let path = temp("error.svg");
        figure.save(&path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
        assert!(svg.contains("q error") && svg.contains("force error"));
        // e^{−10} ≈ 4.5e-5 down to the zero error's floor 1e-12: decades 10⁰ … 10⁻¹².
        assert!(svg.contains("10⁻¹²"), "no floor decade in the axis");
        assert!(svg.contains("10⁰"), "no top decade in the axis");
        // Nothing is drawn below the floor, so no decade is shown below it, and none
        // above the largest value's.
        assert!(!svg.contains("10⁻¹³"), "a decade below the floor");
        assert!(!svg.contains("10¹"), "a decade above the values");
        assert!(svg.contains("<polyline"), "no curve drawn");
    }

    #[test]
    fn a_png_has_the_requested_size() {
        let run = run();
        let figure = Figure::new("Displacement input u", 0.0..10.0, "u (N)")
            .with(Curve::of_run("u", &run, |s| s.u[0], Color::VSC))
            .with_actuator_limits(Some(&SVector::from([1.5])), 0);
        assert_eq!(figure.limits.len(), 2);
        let path = temp("u.png");
        figure.save(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // The IHDR chunk: width and height, big-endian, at bytes 16..24.
        let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((width, height), SIZE);
    }

    #[test]
    fn an_unknown_extension_or_floor_is_refused() {
        let figure = Figure::new("x", 0.0..1.0, "x");
        let e = figure.save(&temp("x.jpg")).unwrap_err();
        assert!(e.0.contains("must end in `.svg` or `.png`"), "{e}");
        let e = figure.log(0.0).save(&temp("x.svg")).unwrap_err();
        assert!(e.0.contains("positive finite floor"), "{e}");
    }

    #[test]
    fn a_polyline_is_cut_at_its_turns_only() {
        let v = [(0.0, 1.0), (1.0, 0.0), (2.0, 1.0), (3.0, 2.0)];
        assert_eq!(split_at_turns(&v), vec![v[..2].to_vec(), v[1..].to_vec()]);
        let line = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)];
        assert_eq!(split_at_turns(&line), vec![line.to_vec()]);
    }

    #[test]
    fn a_clipped_curve_pads_only_the_side_it_leaves_by() {
        let curve = |points: Vec<(f64, f64)>, may_clip| Curve {
            label: String::new(),
            color: Color::VSC,
            stroke: Stroke::Solid,
            points,
            may_clip,
        };
        // A distance in [0, 1] and one that runs away upwards, to 100.
        let kept = curve(vec![(0.0, 0.0), (1.0, 1.0)], false);
        let lost = curve(vec![(0.0, 0.0), (1.0, 100.0)], true);
        let (range, clipped) = y_range(&[kept, lost], &[], LINEAR_PAD);
        assert!(clipped);
        assert_eq!(range, -LINEAR_PAD..1.5);
    }

    #[test]
    fn decades_are_superscript_powers_of_ten() {
        assert_eq!(decade_label(&-12.0), "10⁻¹²");
        assert_eq!(decade_label(&0.0), "10⁰");
        assert_eq!(decade_label(&0.5), "");
    }
}
