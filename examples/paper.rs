//! The paper's Example (Section IV, eq. 52-68), reproduced.
//!
//! ```text
//! cargo run --release --example paper
//! ```
//!
//! 1. The plant of eq. (52)-(54), declared below with `vsc::plant!`: every derived
//!    quantity at a state on the constraint, from the generated code beside the
//!    numeric reference.
//! 2. The closed loops of the computed torque controller (eq. 59-61) and the variable
//!    structure controller on the transformed model (eq. 64-66), both with the nominal
//!    model α = β = γ = 1, on three true plants: nominal (1, 1, 1), the paper's
//!    (2, 2, 2) and low (0.1, 0.1, 0.1), in continuous mode (the paper's closed loop,
//!    eq. 62-63 and 67-68). A table of the largest errors and inputs; one CSV per run
//!    and the paper's Figs. 1-5 (the (2, 2, 2) case), with Figs. 6-7 of the q₂ and λ
//!    errors on a log scale, as PNG and SVG in `target/vsc-paper/`.
//! 3. In the same table, both controllers on the paper's case as digital controllers
//!    at 1 kHz and 250 Hz (input held for one period, the force reading through the
//!    deadbeat filter of docs/MATH.md, "The digital force loop"), with the paper's
//!    gains; the 1 kHz runs also go to `<ctc|vsc>-paper-1000hz.csv`, t at each sample.
//!    Then the error that refuses the raw reading (a = 1) at G_f = 100.

#[path = "common/output.rs"]
mod output;
#[path = "common/paper_example.rs"]
mod paper_example;
#[path = "common/table.rs"]
mod table;

use std::error::Error;
use std::path::Path;
use std::time::{Duration, Instant};

use vsc::nalgebra::{SMatrix, Vector2};
use vsc::reference::Reference;
use vsc::sim::plot::{Color, Curve, Figure};
use vsc::sim::{Mode, Run, Sample};
use vsc::{
    ForceFilter, ModelErrorBounds, PaperTrajectory, Plant, TVscController, TVscGains,
    TransformedPlant,
};

use paper_example::{Controller, Metrics, reference};
use table::{Table, sci};

vsc::plant! {
    /// The second order system of the paper's Example, eq. (52)-(54).
    pub struct PaperPlant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2],
    }
}

/// A set of true parameters (α, β, γ), named as in the file names.
#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    value: f64,
}

impl Case {
    /// Nominal (1, 1, 1), the paper's (2, 2, 2), low (0.1, 0.1, 0.1).
    const ALL: [Self; 3] = [
        Self::new("nominal", 1.0),
        Self::new("paper", 2.0),
        Self::new("low", 0.1),
    ];

    const fn new(name: &'static str, value: f64) -> Self {
        Self { name, value }
    }

    /// The true plant: α = β = γ = `value`.
    fn truth(self) -> PaperPlant {
        PaperPlant {
            alpha: self.value,
            beta: self.value,
            gamma: self.value,
        }
    }
}

/// One closed-loop run and how long its `simulate` call took.
struct Outcome {
    case: Case,
    controller: Controller,
    mode: Mode,
    run: Run<2, 1>,
    elapsed: Duration,
}

/// The digital controller rates the Example also runs at, in Hz.
const RATES: [f64; 2] = [1000.0, 250.0];

fn main() -> Result<(), Box<dyn Error>> {
    print_derived_quantities();
    output::register_figure_font()?;
    let dir = output::output_dir("vsc-paper")?;

    let mut outcomes = Vec::new();
    for case in Case::ALL {
        outcomes.extend(run_both(case, Mode::Continuous)?);
    }
    let paper_case = Case::ALL[1];
    for rate in RATES {
        outcomes.extend(run_both(paper_case, Mode::Sampled { rate })?);
    }
    println!(
        "\nClosed loop, the paper's gains. Continuous: the measured force is the instantaneous \
         λ (eq. 62-63, 67-68).\nSampled: a digital controller, u held for one period and the \
         force reading through the deadbeat filter\nλf ← λf + (λm − λf) / (1 + G_f) \
         (docs/MATH.md, \"The digital force loop\"):\n"
    );
    print!("{}", table(&outcomes));
    for o in &outcomes {
        let name = match o.mode {
            Mode::Continuous => format!("{}-{}.csv", o.controller.name(), o.case.name),
            Mode::Sampled { rate } => {
                format!("{}-{}-{rate}hz.csv", o.controller.name(), o.case.name)
            }
        };
        o.run
            .save_tracking_csv(&PaperPlant::default(), &PaperTrajectory, &dir.join(name))?;
    }
    let on_paper_case = |c: Controller| {
        outcomes
            .iter()
            .find(|o| o.case.name == "paper" && o.controller == c && o.mode == Mode::Continuous)
            .ok_or("no run of the paper's case")
    };
    let (ctc, vsc) = (
        on_paper_case(Controller::Ctc)?,
        on_paper_case(Controller::Vsc)?,
    );
    draw_figures(&dir, ctc, vsc)?;
    for o in [ctc, vsc] {
        println!(
            "one simulate call, {} on the paper's case: {:.1} ms",
            o.controller.name().to_uppercase(),
            o.elapsed.as_secs_f64() * 1e3
        );
    }
    let raw = TVscController::with_force_filter(
        PaperPlant::<f64>::default(),
        TVscGains::paper_example(),
        1e-3,
        ForceFilter::Coefficient(1.0),
    );
    if let Err(refused) = raw {
        println!(
            "\nThe reading fed back raw (a = 1) closes λ(k+1) − λd = −G_f (λ(k) − λd) around \
             the rigid contact, and is refused:\n  {refused}"
        );
    }
    println!(
        "\nCSVs (t,q1,q2,dq1,dq2,lambda,u1,u2 and the tracking x2,dx2,x2d,dx2d,ddx2d,lambda_d \
         every 1 ms; every 4 ms at 250 Hz) and Figs. 1-7 (PNG and SVG) in {}",
        dir.display()
    );
    Ok(())
}

/// Both controllers on `case` in `mode`.
fn run_both(case: Case, mode: Mode) -> Result<Vec<Outcome>, Box<dyn Error>> {
    let mut outcomes = Vec::new();
    for controller in Controller::BOTH {
        let start = Instant::now();
        let run = paper_example::run(&case.truth(), controller, mode, ModelErrorBounds::default())?;
        outcomes.push(Outcome {
            case,
            controller,
            mode,
            run,
            elapsed: start.elapsed(),
        });
    }
    Ok(outcomes)
}

/// The largest errors and inputs of each run, and whether it diverged.
fn table(outcomes: &[Outcome]) -> Table {
    let mut table = Table::new(&[
        "controller",
        "case",
        "(α, β, γ)",
        "mode",
        "max|q1−q1d|",
        "max|q2−q2d|",
        "max|λ−λd|",
        "max|u1|",
        "max|u2|",
        "diverged",
    ]);
    for o in outcomes {
        let m = Metrics::of(&o.run);
        let v = o.case.value;
        table.push(vec![
            o.controller.name().to_uppercase(),
            o.case.name.to_owned(),
            format!("({v}, {v}, {v})"),
            match o.mode {
                Mode::Continuous => "continuous".to_owned(),
                Mode::Sampled { rate } => format!("{rate} Hz"),
            },
            sci(m.q1),
            sci(m.q2),
            sci(m.force),
            sci(m.u1),
            sci(m.u2),
            m.divergence
                .map_or_else(|| "no".to_owned(), |d| d.to_string()),
        ]);
    }
    table
}

/// Figs. 1-5 of the paper: q1, q2, λ, u1, u2 of both controllers on one true plant,
/// each beside its desired value; Figs. 6-7: the q2 and λ errors on a log scale. Each
/// as PNG and SVG.
fn draw_figures(dir: &Path, ctc: &Outcome, vsc: &Outcome) -> Result<(), Box<dyn Error>> {
    let truth = ctc.case.truth();
    let v = ctc.case.value;
    let figures: [(&str, &str, &str, Signal, Desired); 5] = [
        (
            "fig1-q1",
            "Fig. 1. Displacement q₁",
            "q₁",
            |s| s.q[0],
            Desired::Q1,
        ),
        (
            "fig2-q2",
            "Fig. 2. Displacement q₂",
            "q₂",
            |s| s.q[1],
            Desired::Q2,
        ),
        (
            "fig3-lambda",
            "Fig. 3. Contact force λ",
            "λ",
            |s| s.lambda[0],
            Desired::Force,
        ),
        ("fig4-u1", "Fig. 4. Input u₁", "u₁", |s| s.u[0], Desired::U1),
        ("fig5-u2", "Fig. 5. Input u₂", "u₂", |s| s.u[1], Desired::U2),
    ];
    for (file, title, y_label, signal, desired) in figures {
        let figure = Figure::new(&format!("{title}, α = β = γ = {v}"), 0.0..4.0, y_label)
            .with(Curve::of_run("CTC", &ctc.run, signal, Color::CTC).clipped())
            .with(Curve::of_run("VSC", &vsc.run, signal, Color::VSC))
            .with(Curve::reference(desired.label(), &vsc.run, |t| {
                desired.value(&truth, t)
            }));
        save(&figure, dir, file)?;
    }
    let errors: [(&str, &str, &str, Signal, Desired); 2] = [
        (
            "fig6-error-q2",
            "Fig. 6. Tracking error |q₂ − q₂d|",
            "|q₂ − q₂d|",
            |s| s.q[1],
            Desired::Q2,
        ),
        (
            "fig7-error-lambda",
            "Fig. 7. Force error |λ − λd|",
            "|λ − λd|",
            |s| s.lambda[0],
            Desired::Force,
        ),
    ];
    for (file, title, y_label, signal, desired) in errors {
        let reference = |t| desired.value(&truth, t);
        let figure = Figure::new(&format!("{title}, α = β = γ = {v}"), 0.0..4.0, y_label)
            .log(1e-12)
            .with(Curve::error_of_run(
                "CTC",
                &ctc.run,
                signal,
                reference,
                Color::CTC,
            ))
            .with(Curve::error_of_run(
                "VSC",
                &vsc.run,
                signal,
                reference,
                Color::VSC,
            ));
        save(&figure, dir, file)?;
    }
    Ok(())
}

/// One signal of a sample of the paper's plant, plotted over time.
type Signal = fn(&Sample<2, 1>) -> f64;

/// `figure` to `<dir>/<file>.png` and `<dir>/<file>.svg`.
fn save(figure: &Figure, dir: &Path, file: &str) -> Result<(), Box<dyn Error>> {
    for extension in ["png", "svg"] {
        figure.save(&dir.join(format!("{file}.{extension}")))?;
    }
    Ok(())
}

/// The desired value each figure shows.
#[derive(Clone, Copy)]
enum Desired {
    /// q1d = q2d².
    Q1,
    /// q2d = t/2 − 1.
    Q2,
    /// λ_d = 3.
    Force,
    /// u1 of [`exact_input`].
    U1,
    /// u2 of [`exact_input`].
    U2,
}

impl Desired {
    /// The legend entry.
    fn label(self) -> &'static str {
        match self {
            Self::Q1 => "desired q₁d = q₂d²",
            Self::Q2 => "desired q₂d = t/2 − 1",
            Self::Force => "desired λd = 3",
            Self::U1 | Self::U2 => "exact-tracking input",
        }
    }

    /// The value at `t` for the true plant `truth`.
    fn value(self, truth: &PaperPlant, t: f64) -> f64 {
        let r = reference(t);
        match self {
            Self::Q1 => r.position[0],
            Self::Q2 => r.position[1],
            Self::Force => r.force[0],
            Self::U1 => exact_input(truth, t)[0],
            Self::U2 => exact_input(truth, t)[1],
        }
    }
}

/// The input under which the true plant follows q_d with λ = λ_d exactly, from eq. (1):
/// `u = M(q_d) q_d'' + F(q_d, q_d') − Jᵀ(q_d) λ_d`.
fn exact_input(truth: &PaperPlant, t: f64) -> Vector2<f64> {
    let r = reference(t);
    let (q, qd) = (r.position, r.velocity);
    truth.inertia(&q) * r.acceleration + truth.bias(&q, &qd)
        - truth.jacobian(&q).transpose() * r.force
}

/// Section 1: every derived quantity at one state on the constraint manifold, from the
/// generated code beside the numeric reference.
fn print_derived_quantities() {
    let plant = PaperPlant::default();
    let reference = Reference(&plant);
    // On the manifold q1 = q2², q1' = 2 q2 q2'.
    let (x2, dx2) = (-0.5, 0.5);
    let q = Vector2::new(x2 * x2, x2);
    let qd = Vector2::new(2.0 * x2 * dx2, dx2);
    let u = Vector2::new(1.0, 2.0);
    println!(
        "PaperPlant at alpha = beta = gamma = 1, q = {}, q' = {}, u = {}\n",
        show(&q),
        show(&qd),
        show(&u)
    );
    println!(
        "{:<22} {:<44} {:<44} relative difference",
        "quantity", "generated (CasADi)", "reference (num-dual + nalgebra)"
    );
    let (g, r) = (&plant, &reference);
    row("M, eq. (1)", g.inertia(&q), r.inertia(&q));
    row("F, eq. (1)", g.bias(&q, &qd), r.bias(&q, &qd));
    row("phi, eq. (2)", g.constraint(&q), r.constraint(&q));
    row("J", g.jacobian(&q), r.jacobian(&q));
    row(
        "J'q', eq. (4)",
        g.jacobian_dot_qdot(&q, &qd),
        r.jacobian_dot_qdot(&q, &qd),
    );
    row(
        "lambda, eq. (5)",
        g.contact_force(&q, &qd, &u),
        r.contact_force(&q, &qd, &u),
    );
    row("K, eq. (6)", g.projector(&q), r.projector(&q));
    row("K+, eq. (32)", g.projector_pinv(&q), r.projector_pinv(&q));
    row(
        "H, eq. (6)",
        g.reduced_bias(&q, &qd),
        r.reduced_bias(&q, &qd),
    );
    let ((gx, gdx), (rx, rdx)) = (g.chart(&q, &qd), r.chart(&q, &qd));
    row("x2, eq. (54)", gx, rx);
    row("x2'", gdx, rdx);
    row("T, eq. (55)", g.transform(&q), r.transform(&q));
    row(
        "M-bar, eq. (56)-(57)",
        g.transformed_inertia(&q),
        r.transformed_inertia(&q),
    );
    row(
        "F-bar, eq. (56)-(57)",
        g.transformed_bias(&q, &qd),
        r.transformed_bias(&q, &qd),
    );
}

/// `[a, b; c, d]`, rows separated by `;`.
fn show<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let rows: Vec<String> = (0..R)
        .map(|i| {
            (0..C)
                .map(|j| format!("{:.6}", m[(i, j)]))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

/// One line of the derived quantities: the generated value, the reference's, and
/// their largest difference relative to the larger entry.
fn row<const R: usize, const C: usize>(
    name: &str,
    generated: SMatrix<f64, R, C>,
    reference: SMatrix<f64, R, C>,
) {
    let scale = generated
        .amax()
        .max(reference.amax())
        .max(f64::MIN_POSITIVE);
    let difference = (generated - reference).amax() / scale;
    println!(
        "{name:<22} {:<44} {:<44} {difference:.1e}",
        show(&generated),
        show(&reference)
    );
}
