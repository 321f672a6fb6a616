//! The study's figures per chain length: cold codegen time, operations and emitted
//! bytes per law, ns per call; as a markdown table and as a PNG plot on log-log axes
//! with n³ guide lines.

use std::error::Error;
use std::path::Path;
use std::time::Instant;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// The laws whose sizes the study reports.
pub const LAWS: [&str; 3] = ["ns_vsc", "t_vsc", "ctc"];

/// The laws criterion times.
pub const TIMED: [&str; 2] = ["t_vsc", "ns_vsc"];

/// The size of one generated function.
#[derive(Clone, Debug)]
pub struct Size {
    /// The function's name.
    pub name: &'static str,
    /// Operations of its straight-line program (as `vsc-expand --stats` counts them).
    pub operations: usize,
    /// Bytes of its pretty-printed Rust.
    pub bytes: usize,
}

/// What the study measures for one chain.
#[derive(Clone, Debug)]
pub struct Row {
    /// Number of links.
    pub n: usize,
    /// Cold codegen time (CasADi runs, no cache) in seconds, the median of the runs.
    pub codegen_seconds: f64,
    /// Every generated function's size, in the macro's order.
    pub functions: Vec<Size>,
    /// Bytes of the whole expansion, pretty-printed.
    pub expansion_bytes: usize,
    /// ns per call, by law ([`TIMED`] order), if criterion has measured it:
    /// criterion's estimate.
    pub ns_per_call: [Option<f64>; 2],
    /// The same from criterion's fastest sample (each sample times many calls), which
    /// other load on the machine disturbs least.
    pub fastest_ns: [Option<f64>; 2],
}

impl Row {
    /// The size of function `name`.
    pub fn size(&self, name: &str) -> &Size {
        self.functions
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("no generated function `{name}`"))
    }
}

/// Runs the macro's pipeline (`vsc_codegen::generate`, Python and CasADi included, no
/// cache) on the `n`-link chain `runs` times; the row without timings.
///
/// # Panics
///
/// If the chain does not generate (e.g. CasADi cannot be provisioned).
pub fn codegen(n: usize, runs: usize) -> Row {
    let spec = vsc_codegen::chain::planar_chain(n);
    let mut settings = crate::settings();
    settings.use_cache = false;
    let mut times: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            vsc_codegen::generate(&spec, &settings)
                .unwrap_or_else(|error| panic!("the {n}-link chain does not generate: {error}"));
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    settings.use_cache = true;
    let programs = vsc_codegen::derive(&spec, &settings).expect("it generated a moment ago");
    let functions = programs
        .iter()
        .map(|(item, program)| Size {
            name: item.name,
            operations: program.statements.len(),
            bytes: vsc_codegen::method_source_len(&spec, item, program),
        })
        .collect();
    let expansion = vsc_codegen::emit(&spec, &programs);
    let expansion_bytes = syn::parse2::<syn::File>(expansion)
        .map(|file| prettyplease::unparse(&file).len())
        .expect("the expansion parses");
    Row {
        n,
        codegen_seconds: times[times.len() / 2],
        functions,
        expansion_bytes,
        ns_per_call: [None, None],
        fastest_ns: [None, None],
    }
}

/// Criterion's estimate of ns per iteration for `group/function/n` under `dir`: the
/// slope of its linear sampling when there is one (what criterion prints), else the
/// mean.
pub fn criterion_ns(dir: &Path, group: &str, function: &str, n: usize) -> Option<f64> {
    let path = dir
        .join(group)
        .join(function)
        .join(n.to_string())
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    ["slope", "mean"]
        .iter()
        .find_map(|key| json.get(key)?.get("point_estimate")?.as_f64())
}

/// ns per iteration of criterion's fastest sample of `group/function/n` under `dir`
/// (the smallest time / iterations of `sample.json`).
pub fn criterion_fastest_ns(dir: &Path, group: &str, function: &str, n: usize) -> Option<f64> {
    let path = dir
        .join(group)
        .join(function)
        .join(n.to_string())
        .join("new/sample.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let iters = json.get("iters")?.as_array()?;
    let times = json.get("times")?.as_array()?;
    iters
        .iter()
        .zip(times)
        .filter_map(|(i, t)| Some(t.as_f64()? / i.as_f64()?))
        .min_by(f64::total_cmp)
}

/// log(y(last) / y(first)) / log(n(last) / n(first)): the growth exponent between the
/// first and last chain.
pub fn exponent(rows: &[Row], value: impl Fn(&Row) -> Option<f64>) -> Option<f64> {
    let (first, last) = (rows.first()?, rows.last()?);
    let (a, b) = (value(first)?, value(last)?);
    Some((b / a).ln() / (last.n as f64 / first.n as f64).ln())
}

/// The markdown table of docs/PERFORMANCE.md.
pub fn markdown(rows: &[Row]) -> String {
    let mut table = String::from(
        "| n | codegen (s) | ns_vsc ops | t_vsc ops | ctc ops | ns_vsc KiB | t_vsc KiB | ctc KiB | expansion KiB | t_vsc ns/call | ns_vsc ns/call |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let ns = |v: Option<f64>| v.map_or_else(|| "–".to_string(), |v| format!("{v:.0}"));
    for row in rows {
        let mut cells = vec![row.n.to_string(), format!("{:.2}", row.codegen_seconds)];
        cells.extend(LAWS.iter().map(|l| row.size(l).operations.to_string()));
        cells.extend(
            LAWS.iter()
                .map(|l| format!("{:.1}", row.size(l).bytes as f64 / 1024.0)),
        );
        cells.push(format!("{:.0}", row.expansion_bytes as f64 / 1024.0));
        cells.extend(
            row.fastest_ns
                .iter()
                .zip(&row.ns_per_call)
                .map(|(fastest, estimate)| format!("{} ({})", ns(*fastest), ns(*estimate))),
        );
        table.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    let mut growth =
        String::from("\nGrowth exponent from n = 2 to n = 8 (log-log slope; 3 is n³):");
    for law in LAWS {
        if let Some(k) = exponent(rows, |r| Some(r.size(law).operations as f64)) {
            growth.push_str(&format!(" {law} operations {k:.2},"));
        }
    }
    for (k, law) in TIMED.iter().enumerate() {
        if let Some(e) = exponent(rows, |r| r.fastest_ns[k]) {
            growth.push_str(&format!(" {law} ns/call (fastest sample) {e:.2},"));
        }
    }
    if let Some(e) = exponent(rows, |r| Some(r.codegen_seconds)) {
        growth.push_str(&format!(" codegen time {e:.2}."));
    }
    table
        + "\nns/call: criterion's fastest sample (its estimate in parentheses).\n"
        + &growth
        + "\n"
}

/// One series of a panel: label, colour, points.
struct Series {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
}

/// Plots the study on four log-log panels (operations per law, emitted KiB per law,
/// ns per call, codegen seconds), each with an n³ guide through the first point of its
/// largest series, into the PNG at `path`.
///
/// # Errors
///
/// If the font cannot be registered or the PNG cannot be drawn or written.
pub fn plot(rows: &[Row], path: &Path) -> Result<(), Box<dyn Error>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the DejaVu Sans font does not load")?;
    let colors = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
    ];
    let per_law = |value: &dyn Fn(&Size) -> f64| -> Vec<Series> {
        LAWS.iter()
            .zip(colors)
            .map(|(law, color)| Series {
                label: (*law).to_string(),
                color,
                points: rows
                    .iter()
                    .map(|r| (r.n as f64, value(r.size(law))))
                    .collect(),
            })
            .collect()
    };
    let timed: Vec<Series> = TIMED
        .iter()
        .enumerate()
        .flat_map(|(k, law)| {
            let color = colors[if *law == "t_vsc" { 1 } else { 0 }];
            [
                Series {
                    label: format!("{law}, fastest sample"),
                    color,
                    points: rows
                        .iter()
                        .filter_map(|r| Some((r.n as f64, r.fastest_ns[k]?)))
                        .collect(),
                },
                Series {
                    label: format!("{law}, criterion estimate"),
                    color: lighter(color),
                    points: rows
                        .iter()
                        .filter_map(|r| Some((r.n as f64, r.ns_per_call[k]?)))
                        .collect(),
                },
            ]
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let codegen = vec![Series {
        label: "cold codegen (CasADi runs)".to_string(),
        color: RGBColor(0, 0, 0),
        points: rows
            .iter()
            .map(|r| (r.n as f64, r.codegen_seconds))
            .collect(),
    }];
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(50);
    title.titled(
        "vsc: planar n-link chain on a line (m = 1), n = 2..8; dashed: n\u{b3} through the first point",
        ("sans-serif", 24),
    )?;
    let panels = body.split_evenly((2, 2));
    let specs: [(&str, &str, Vec<Series>); 4] = [
        (
            "operations per law",
            "operations",
            per_law(&|s| s.operations as f64),
        ),
        ("ns per call", "ns", timed),
        (
            "emitted Rust per law",
            "KiB",
            per_law(&|s| s.bytes as f64 / 1024.0),
        ),
        ("codegen time", "s", codegen),
    ];
    for (panel, (caption, unit, series)) in panels.iter().zip(specs) {
        draw_panel(panel, caption, unit, &series)?;
    }
    root.present()?;
    Ok(())
}

/// `color` blended halfway to white.
fn lighter(color: RGBColor) -> RGBColor {
    let blend = |c: u8| c + (255 - c) / 2;
    RGBColor(blend(color.0), blend(color.1), blend(color.2))
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    unit: &str,
    series: &[Series],
) -> Result<(), Box<dyn Error>> {
    let all = || series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    if series.is_empty() {
        area.titled(&format!("{caption}: not measured"), ("sans-serif", 20))?;
        return Ok(());
    }
    let largest = series
        .iter()
        .max_by(|a, b| {
            let last = |s: &Series| s.points.last().map_or(0.0, |p| p.1);
            last(a).total_cmp(&last(b))
        })
        .expect("not empty");
    let (n0, y0) = largest.points[0];
    let guide: Vec<(f64, f64)> = (0..=60)
        .map(|k| {
            let n = 2.0 + 6.0 * f64::from(k) / 60.0;
            (n, y0 * (n / n0).powi(3))
        })
        .collect();
    let low = all().fold(f64::INFINITY, f64::min) / 1.5;
    let high = all().chain(guide.iter().map(|p| p.1)).fold(0.0, f64::max) * 1.5;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(
            (1.9f64..8.4f64)
                .log_scale()
                .with_key_points(vec![2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]),
            (low..high).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("n (links)")
        .y_desc(unit)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| {
            if *y >= 100.0 {
                format!("{y:.0}")
            } else if *y >= 1.0 {
                format!("{y:.1}")
            } else {
                format!("{y:.2}")
            }
        })
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    chart
        .draw_series(DashedLineSeries::new(
            guide,
            6,
            4,
            RGBColor(150, 150, 150).stroke_width(2),
        ))?
        .label("n\u{b3}")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RGBColor(150, 150, 150)));
    for s in series {
        let color = s.color;
        chart
            .draw_series(LineSeries::new(s.points.clone(), color.stroke_width(2)))?
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
            });
        chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
