//! A 6-joint arm declared by its URDF holds its tool flat on a table, pressing with
//! 10 N, while the tool traces a circle on the table: variable structure control of
//! the transformed model (Theorem 2 with the integral surface, eq. 43-47) with masses
//! 30 % off, run as a 1 kHz digital controller with the sampled force loop, against
//! the computed torque controller (eq. 59) on the same loop. T-VSC's switching gain Ŵ
//! is certified first (`vsc::bounds::certify_tube`): an upper bound on |W_eff| of the
//! sliding condition (eq. 46) over every mass from the URDF's to 30 % more, along the
//! whole circle, in a tube of tracking errors about it; the run is checked to stay in
//! the tube. (With three free coordinates, Ŵ_i > |W_eff,i| is what vsc certifies; the
//! sliding condition also needs the coupling through `N⁻¹N⁰` to be weak enough, which
//! it does not certify: `docs/MATH.md`, "Which x2'' the sliding condition needs".)
//!
//! ```text
//! cargo run --release --example urdf_arm
//! ```
//!
//! The arm is `tests/urdf/arm6.urdf` (the robot the tests hold to Pinocchio). Its
//! tool's origin stays on the plane z = 0.3 m with the tool pointing straight down
//! (three constraints: `tool.z − 0.3`, `tool.r02`, `tool.r12`); the free coordinates
//! are the tool's position on the table and its heading, x2 = (`tool.x`, `tool.y`,
//! `tool.r10`). Prints the tracking and force errors; writes one CSV per controller and
//! the figures to `target/vsc-urdf-arm/`.

#[path = "common/output.rs"]
mod output;
#[path = "common/table.rs"]
mod table;

use std::error::Error;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use vsc::bounds::{
    BoundsError, Certification, CertifiedTransformed, Interval, TrajectoryTube, certify_tube,
    manifold_point,
};
use vsc::nalgebra::{Matrix3, SVector, Vector3, Vector6};
use vsc::sim::plot::{Color, Curve, Figure};
use vsc::sim::{CtcLaw, InvalidRun, Mode, Options, Run, Sample, TVscLaw, simulate};
use vsc::{
    CtcGains, ForceFilter, ModelErrorBounds, Parameters, Real, ReferenceSample, Surface, TVscGains,
    Trajectory, TransformedPlant,
};

use table::{Table, sci};

vsc::plant! {
    /// The 6-joint arm of `tests/urdf/arm6.urdf`, its tool flat on the table z = 0.3 m.
    pub struct Arm6 {
        urdf: "tests/urdf/arm6.urdf",
        constraint: [tool.z - 0.3, tool.r02, tool.r12],
        tangent: [tool.x, tool.y, tool.r10],
    }
}

/// The tool's path: a circle of radius RADIUS about CENTER on the table, once in
/// PERIOD seconds, heading fixed (`r10 = 0`: the tool's x axis in the world's x-z
/// plane), pressing on the table with FORCE.
#[derive(Clone, Copy)]
struct Circle;

impl Circle {
    const CENTER: [f64; 2] = [0.5, 0.0];
    const RADIUS: f64 = 0.1;
    const PERIOD: f64 = 4.0;
    /// λ₁, the force along +z of the table on the tool (φ₁ = z − 0.3, so Jᵀλ₁ pushes
    /// the tool up): pressing down with 10 N means the table pushes back with +10 N.
    /// No moment is asked of the orientation constraints.
    const FORCE: [f64; 3] = [10.0, 0.0, 0.0];
}

/// Written for any [`Real`], so that the certification can evaluate it over intervals
/// of time.
impl<R: Real> Trajectory<R, 3, 3> for Circle {
    fn sample(&self, t: R) -> ReferenceSample<R, 3, 3> {
        let omega = 2.0 * PI / Self::PERIOD;
        let angle = R::from_f64(omega) * t;
        let (sin, cos) = (angle.sin(), angle.cos());
        let [r, v, a] = [1, 2, 3].map(|power| R::from_f64(Self::RADIUS * omega.powi(power - 1)));
        let zero = R::from_f64(0.0);
        ReferenceSample {
            position: Vector3::new(
                R::from_f64(Self::CENTER[0]) + r * cos,
                R::from_f64(Self::CENTER[1]) + r * sin,
                zero,
            ),
            velocity: Vector3::new(-(v * sin), v * cos, zero),
            acceleration: Vector3::new(-(a * cos), -(a * sin), zero),
            force: Vector3::from(Self::FORCE.map(R::from_f64)),
        }
    }
}

/// The simulated horizon: once round the circle.
const T_END: f64 = Circle::PERIOD;
/// The step between the samples a run records, s.
const OUTPUT_STEP: f64 = 0.005;
/// The digital controller's rate, Hz.
const RATE: f64 = 1000.0;
/// How much heavier every link of the true arm is than the model says.
const MASS_ERROR: f64 = 1.3;

/// The sliding surface slope C of eq. (43), 1/s, and CTC's double pole at −C.
const SLOPE: f64 = 10.0;
/// The force feedback gain G_f of eq. (35) and (59), both controllers.
const FORCE_GAIN: f64 = 100.0;
/// The margin on the certified bound of |W_eff| that gives T-VSC's Ŵ.
const MARGIN: f64 = 1.1;
/// The tube about the circle Ŵ is certified over: tracking errors of the tool's
/// position (m) and heading (rad) up to TUBE, of their rates (m/s, rad/s) up to
/// TUBE_RATE. The run is checked to stay inside; T-VSC's stays within 40 % of it.
const TUBE: f64 = 2e-4;
const TUBE_RATE: f64 = 4e-3;
/// The certification stops once each upper bound is within GAP (relative) of the
/// largest |W_eff,i| found, or at most ABSOLUTE (m/s², rad/s²: the heading's W_eff is
/// all but zero), or after BUDGET boxes. The bound holds whatever the three; they set
/// how tight it is and how long it takes.
const GAP: f64 = 0.1;
const ABSOLUTE: f64 = 0.5;
const BUDGET: usize = 3000;

/// The joint configuration the arm starts from, near the circle's start with the tool
/// pointing down (from tests/urdf/arm6.urdf's geometry); the start on the manifold is
/// found from it.
const GUESS: [f64; 6] = [0.0, 0.7076, 0.3178, 0.0, 0.5454, 0.0];

/// The two controllers compared.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Controller {
    Ctc,
    TVsc,
}

impl Controller {
    const BOTH: [Self; 2] = [Self::Ctc, Self::TVsc];

    fn name(self) -> &'static str {
        match self {
            Self::Ctc => "CTC",
            Self::TVsc => "T-VSC",
        }
    }

    fn file(self) -> &'static str {
        match self {
            Self::Ctc => "ctc",
            Self::TVsc => "tvsc",
        }
    }
}

/// The true arm: every link 30 % heavier than the URDF says.
fn truth() -> Arm6 {
    let nominal = Arm6::<f64>::default();
    Arm6 {
        base_mass: MASS_ERROR * nominal.base_mass,
        turntable_mass: MASS_ERROR * nominal.turntable_mass,
        upper_arm_mass: MASS_ERROR * nominal.upper_arm_mass,
        forearm_mass: MASS_ERROR * nominal.forearm_mass,
        wrist_a_mass: MASS_ERROR * nominal.wrist_a_mass,
        wrist_b_mass: MASS_ERROR * nominal.wrist_b_mass,
        flange_mass: MASS_ERROR * nominal.flange_mass,
    }
}

/// The state on the table at the circle's start: q from Newton's method on
/// `φ(q) = 0, X2(q) = x2_d(0)` from [`GUESS`]; `q' = T [0; x2_d'(0)]` (eq. 11).
fn initial_state(arm: &Arm6) -> Result<(Vector6<f64>, Vector6<f64>), Box<dyn Error>> {
    let start = Circle.sample(0.0);
    let q = manifold_point(arm, &start.position, &Vector6::from(GUESS))
        .ok_or("no configuration puts the tool at the circle's start")?;
    let mut xd = SVector::<f64, 6>::zeros();
    xd.fixed_rows_mut::<3>(3).copy_from(&start.velocity);
    Ok((q, arm.transform(&q) * xd))
}

/// T-VSC's gains without Ŵ: the integral surface of eq. (43) with slope SLOPE.
fn tvsc_gains() -> TVscGains<f64, 3, 3> {
    TVscGains {
        c: Vector3::repeat(SLOPE),
        epsilon1: 0.002,
        epsilon2: 1.0,
        w_hat: Vector3::zeros(),
        g_f: Matrix3::from_diagonal_element(FORCE_GAIN),
        surface: Surface::Integral,
    }
}

/// The certified bound on |W_eff| of the sliding condition (eq. 46,
/// `vsc::bounds::certify_tube`): over every link between its URDF mass and MASS_ERROR
/// times it, the whole circle, and the tube about it, starting Newton's method on the
/// manifold from `q0`.
fn certify(q0: &Vector6<f64>) -> Result<CertifiedTransformed<6, 3, 7>, BoundsError> {
    let nominal = Arm6::default();
    let parameters = nominal
        .parameters()
        .map(|mass| Interval::new(mass, MASS_ERROR * mass));
    let tube = TrajectoryTube {
        trajectory: Circle,
        time: Interval::new(0.0, Circle::PERIOD),
        error: [Interval::symmetric(TUBE); 3],
        velocity_error: [Interval::symmetric(TUBE_RATE); 3],
        c: [SLOPE; 3],
        surface: Surface::Integral,
        seed: *q0,
        unmodelled: None,
    };
    let settings = Certification {
        gap: GAP,
        absolute: ABSOLUTE,
        budget: BUDGET,
        ..Certification::default()
    };
    certify_tube(&nominal, &parameters, &tube, &settings)
}

/// The largest tracking errors |e_i| and |e'_i| of a run, for the tube check.
fn largest_errors(run: &Run<6, 3>) -> (f64, f64) {
    let arm = Arm6::default();
    run.samples.iter().fold((0.0, 0.0), |(e, e_dot), s| {
        let (x2, x2_dot) = arm.chart(&s.q, &s.qd);
        let reference = Circle.sample(s.t);
        (
            e.max((x2 - reference.position).amax()),
            e_dot.max((x2_dot - reference.velocity).amax()),
        )
    })
}

/// One controller, with the nominal arm as its model, on the heavier true arm, at 1 kHz;
/// T-VSC with the switching bound `w_hat`.
fn run(
    controller: Controller,
    w_hat: &Vector3<f64>,
    q0: &Vector6<f64>,
    qd0: &Vector6<f64>,
) -> Result<Run<6, 3>, InvalidRun> {
    let options = Options {
        t_end: T_END,
        mode: Mode::Sampled { rate: RATE },
        output_step: OUTPUT_STEP,
        ..Options::default()
    };
    let g_f = Matrix3::from_diagonal_element(FORCE_GAIN);
    match controller {
        Controller::Ctc => {
            let law = CtcLaw {
                plant: Arm6::default(),
                gains: CtcGains {
                    g_v: Vector3::repeat(2.0 * SLOPE),
                    g_d: Vector3::repeat(SLOPE * SLOPE),
                    g_f,
                },
                trajectory: Circle,
                force_filter: ForceFilter::Deadbeat,
            };
            simulate(&truth(), &law, q0, qd0, &options)
        }
        Controller::TVsc => {
            let law = TVscLaw {
                plant: Arm6::default(),
                gains: TVscGains {
                    w_hat: *w_hat,
                    ..tvsc_gains()
                },
                trajectory: Circle,
                force_filter: ForceFilter::Deadbeat,
                model_error: ModelErrorBounds::default(),
            };
            simulate(&truth(), &law, q0, qd0, &options)
        }
    }
}

/// One signal of a sample of the arm, plotted over time.
type Signal = fn(&Sample<6, 3>) -> f64;

/// The free coordinates x2 = (tool x, tool y, heading r10) of a sample.
fn x2(s: &Sample<6, 3>) -> Vector3<f64> {
    Arm6::default().chart(&s.q, &s.qd).0
}

/// The tool's distance from its place on the circle, m.
fn path_error(s: &Sample<6, 3>) -> f64 {
    let e = x2(s) - Circle.sample(s.t).position;
    e.fixed_rows::<2>(0).norm()
}

/// The heading error r10 − 0.
fn heading_error(s: &Sample<6, 3>) -> f64 {
    x2(s)[2]
}

/// The pressing force error λ₁ − 10 N.
fn force_error(s: &Sample<6, 3>) -> f64 {
    s.lambda[0] - Circle::FORCE[0]
}

/// The largest joint torque.
fn largest_torque(s: &Sample<6, 3>) -> f64 {
    s.u.amax()
}

/// The table row of one run: the largest errors after the first 0.2 s (the initial
/// transient of the integral surface) and over the whole run.
fn row(controller: Controller, run: &Run<6, 3>) -> Vec<String> {
    let max_after = |f: Signal, after: f64| {
        run.samples
            .iter()
            .filter(|s| s.t >= after)
            .map(|s| f(s).abs())
            .fold(0.0, f64::max)
    };
    let rms = (run
        .samples
        .iter()
        .map(|s| path_error(s).powi(2))
        .sum::<f64>()
        / run.samples.len().max(1) as f64)
        .sqrt();
    vec![
        controller.name().to_owned(),
        sci(max_after(path_error, 0.0)),
        sci(max_after(path_error, 0.2)),
        sci(rms),
        sci(max_after(heading_error, 0.0)),
        sci(max_after(force_error, 0.0)),
        sci(max_after(force_error, 0.2)),
        sci(max_after(|s| s.lambda[1].abs().max(s.lambda[2].abs()), 0.0)),
        sci(max_after(largest_torque, 0.0)),
        run.divergence
            .as_ref()
            .map_or_else(|| "no".to_owned(), ToString::to_string),
    ]
}

fn main() -> Result<(), Box<dyn Error>> {
    output::register_figure_font()?;
    let dir = output::output_dir("vsc-urdf-arm")?;
    let (q0, qd0) = initial_state(&Arm6::default())?;
    let mut table = Table::new(&[
        "controller",
        "max|path err| (m)",
        "t ≥ 0.2 s",
        "rms",
        "max|heading|",
        "max|λ₁−10| (N)",
        "t ≥ 0.2 s",
        "max|λ₂|,|λ₃|",
        "max|u| (N m)",
        "diverged",
    ]);
    let started = Instant::now();
    let certified = certify(&q0)?;
    let gains = tvsc_gains().with_certified(&certified, MARGIN)?;
    let seconds = started.elapsed().as_secs_f64();
    let [ctc, vsc] = Controller::BOTH.map(|c| run(c, &gains.w_hat, &q0, &qd0));
    let (ctc, vsc) = (ctc?, vsc?);
    for (controller, run) in Controller::BOTH.into_iter().zip([&ctc, &vsc]) {
        table.push(row(controller, run));
        let path = dir.join(format!("{}.csv", controller.file()));
        run.save_tracking_csv(&Arm6::default(), &Circle, &path)?;
    }
    draw_figures(&dir, &ctc, &vsc)?;
    println!(
        "6-joint arm (tests/urdf/arm6.urdf), tool flat on the table z = 0.3 m pressing \
         with λ₁ = {} N, tracing a circle of radius {} m about ({}, {}) in {} s; every \
         link {}% heavier than the model; {RATE} Hz sampled loop, deadbeat force filter; \
         C = {SLOPE}, G_f = {FORCE_GAIN}\n",
        Circle::FORCE[0],
        Circle::RADIUS,
        Circle::CENTER[0],
        Circle::CENTER[1],
        Circle::PERIOD,
        ((MASS_ERROR - 1.0) * 100.0).round(),
    );
    println!(
        "Ŵ = {MARGIN} × the certified bound on |W_eff| (eq. 46) over the masses, the whole \
         circle and the tube |e| ≤ {TUBE}, |e'| ≤ {TUBE_RATE} about it ({} boxes, \
         {seconds:.1} s{}):",
        certified.boxes,
        if certified.budget_exhausted {
            ", budget reached"
        } else {
            ""
        },
    );
    for (name, (w, w_hat)) in ["tool x", "tool y", "heading"]
        .iter()
        .zip(certified.effective.iter().zip(&gains.w_hat))
    {
        let gap = if w.upper <= ABSOLUTE {
            format!("at most {ABSOLUTE}")
        } else {
            format!("gap {:.0} %", 100.0 * w.gap())
        };
        println!(
            "  {name:8} lower {} upper {:.4} ({gap})  Ŵ = {w_hat:.4}",
            sci(w.lower),
            w.upper,
        );
    }
    let (e, e_dot) = largest_errors(&vsc);
    println!(
        "T-VSC's run, at its {OUTPUT_STEP} s output samples: max |e| = {}, max |e'| = {}: \
         inside the tube\n",
        sci(e),
        sci(e_dot),
    );
    print!("{table}");
    println!("\nCSVs and figures in {}", dir.display());
    if e > TUBE || e_dot > TUBE_RATE {
        return Err(format!(
            "T-VSC's run left the tube Ŵ was certified over (max |e| = {e:e}, max |e'| = \
             {e_dot:e}): the guarantee does not cover it; widen TUBE and TUBE_RATE"
        )
        .into());
    }
    Ok(())
}

/// The tool's x and y, the path error, the pressing force and the largest torque of
/// the two controllers.
fn draw_figures(dir: &Path, ctc: &Run<6, 3>, vsc: &Run<6, 3>) -> Result<(), Box<dyn Error>> {
    let desired = |label, f: fn(f64) -> f64| Some(Curve::reference(label, vsc, f));
    let figures: [(&str, &str, &str, Signal, Option<Curve>); 5] = [
        (
            "tool-x",
            "Tool x on the table",
            "x (m)",
            |s| x2(s)[0],
            desired("desired x_d", |t| Circle.sample(t).position[0]),
        ),
        (
            "tool-y",
            "Tool y on the table",
            "y (m)",
            |s| x2(s)[1],
            desired("desired y_d", |t| Circle.sample(t).position[1]),
        ),
        (
            "path-error",
            "Distance from the desired point on the circle",
            "|(x, y) − (x_d, y_d)| (m)",
            path_error,
            None,
        ),
        (
            "force",
            "Pressing force λ₁",
            "λ₁ (N)",
            |s| s.lambda[0],
            desired("desired λ₁ = 10 N", |_| Circle::FORCE[0]),
        ),
        (
            "torque",
            "Largest joint torque",
            "max |u_i| (N m)",
            largest_torque,
            None,
        ),
    ];
    for (file, title, y_label, signal, reference) in figures {
        let mut figure = Figure::new(title, 0.0..T_END, y_label)
            .with(Curve::of_run(Controller::Ctc.name(), ctc, signal, Color::CTC).clipped())
            .with(Curve::of_run(
                Controller::TVsc.name(),
                vsc,
                signal,
                Color::VSC,
            ));
        figure.curves.extend(reference);
        figure.save(&dir.join(format!("{file}.png")))?;
    }
    Ok(())
}
