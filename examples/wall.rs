//! A two-link arm that presses on a vertical wall and slides along it, with joint
//! friction the controllers do not model (Corollary 3, eq. 48): variable structure
//! control of the transformed model with the integral surface (eq. 43-47) against
//! the computed torque controller (eq. 59).
//!
//! ```text
//! cargo run --release --example wall
//! ```
//!
//! The end effector's height follows y_d(t) = 0.5 + 0.3 sin t while it pushes on the
//! wall x = d with a constant force. Prints a table of the largest errors and inputs;
//! writes one CSV per run and the figures to `target/vsc-wall/`.

#[path = "common/output.rs"]
mod output;
#[path = "common/table.rs"]
mod table;

use std::error::Error;
use std::path::Path;

use vsc::bounds::{
    Certification, Certified, Interval, SlidingBox, TransformedSample, certify_sliding,
};
use vsc::nalgebra::{Matrix1, Vector1, Vector2};
use vsc::setup::ParameterBox;
use vsc::sim::plot::{Color, Curve, Figure};
use vsc::sim::{CtcLaw, InvalidRun, Options, Run, Sample, TVscLaw, friction, simulate};
use vsc::{
    CtcGains, ForceFilter, ModelErrorBounds, ReferenceSample, Surface, TVscGains, Trajectory,
    TransformedPlant,
};

use table::{Table, sci};

// Inertia and bias as in tests/common/plants.rs (derived there with SymPy from the
// arm's Lagrangian by tests/common/derive_arms.py).
vsc::plant! {
    /// Planar two-link arm under gravity whose end-effector slides on the vertical wall
    /// x = d (one constraint); the free coordinate is the end-effector height.
    ///
    /// Relative joint angles q1, q2; point masses m1, m2 at the ends of links l1, l2;
    /// gravity g along -y; base at the origin.
    pub struct WallArm {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81, d: 1.2 },
        inertia: [
            [
                m1 * l1.powi(2) + m2 * l1.powi(2) + 2.0 * l1 * l2 * m2 * q2.cos() + m2 * l2.powi(2),
                l2 * m2 * (l1 * q2.cos() + l2)
            ],
            [
                l2 * m2 * (l1 * q2.cos() + l2),
                m2 * l2.powi(2)
            ]
        ],
        bias: [
            -2.0 * dq1 * dq2 * l1 * l2 * m2 * q2.sin() - l1 * l2 * m2 * dq2.powi(2) * q2.sin() + g * l1 * m1 * q1.cos() + g * l1 * m2 * q1.cos() + g * l2 * m2 * (q1 + q2).cos(),
            l2 * m2 * (l1 * dq1.powi(2) * q2.sin() + g * (q1 + q2).cos())
        ],
        constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - d],
        tangent: [l1 * q1.sin() + l2 * (q1 + q2).sin()],
    }
}

/// The end effector slides along the wall, y_d(t) = CENTER + AMPLITUDE sin t, pressing
/// with λ_d = FORCE.
///
/// The wall acts on the arm as Jᵀ λ, i.e. with the force λ along +x at the end
/// effector (J = ∂φ/∂q, φ = x − d); pressing on the wall, which lies at +x, means the
/// wall pushes back along −x: λ < 0.
#[derive(Clone, Copy)]
struct Slide;

impl Slide {
    const CENTER: f64 = 0.5;
    const AMPLITUDE: f64 = 0.3;
    const FORCE: f64 = -5.0;
}

impl Trajectory<f64, 1, 1> for Slide {
    fn sample(&self, t: f64) -> ReferenceSample<f64, 1, 1> {
        let (sin, cos) = t.sin_cos();
        ReferenceSample {
            position: Vector1::new(Self::CENTER + Self::AMPLITUDE * sin),
            velocity: Vector1::new(Self::AMPLITUDE * cos),
            acceleration: Vector1::new(-Self::AMPLITUDE * sin),
            force: Vector1::new(Self::FORCE),
        }
    }
}

/// The simulated horizon, s: a little more than one and a half periods of y_d.
const T_END: f64 = 10.0;

/// Viscous friction per joint, N m s/rad, which the controllers do not know.
const VISCOUS: [f64; 2] = [0.5, 0.5];
/// Coulomb friction per joint, N m, which the controllers do not know.
const COULOMB: [f64; 2] = [1.0, 1.0];
/// The joint speed over which the Coulomb friction changes sign, rad/s.
const SMOOTHING: f64 = 0.01;

/// The sliding surface slope C of eq. (43), 1/s, shared by both controllers' position
/// loops (CTC: G_v = 2C, G_d = C², the same double pole at −C).
const SLOPE: f64 = 5.0;
/// The force feedback gain G_f of eq. (35) and (59), both controllers.
const FORCE_GAIN: f64 = 100.0;
/// The margin on the certified bound of `|W_eff|` that gives T-VSC's Ŵ.
const MARGIN: f64 = 1.05;
/// The boxes Ŵ is certified over. The tracking errors of the integral surface:
/// |y − y_d| ≤ 0.02 m, |y' − y_d'| ≤ 0.1 m/s.
const ERROR: f64 = 0.02;
const ERROR_RATE: f64 = 0.1;
/// The joint speeds the friction bound assumes, rad/s: |F_eq,i| ≤ b_i · SPEED + f_i.
const SPEED: f64 = 1.0;
/// The boxes examined for Ŵ: enough for a bound within about 4 % of the supremum in a
/// few seconds; a larger budget tightens it (the bound holds whatever the budget).
const BUDGET: usize = 20_000;

/// T-VSC's switching bound Ŵ = MARGIN · a certified bound on |W_eff| of the sliding
/// condition (eq. 46, `vsc::bounds::certify_sliding`), over the payload 1 ≤ m2 ≤ 1.5, the
/// reference's range, the error boxes and the friction bound (Corollary 3); with the
/// bound itself, for the printout.
fn certified_w_hat()
-> Result<(TVscGains<f64, 1, 1>, Certified<TransformedSample<2, 1, 6>>), Box<dyn Error>> {
    let nominal = WallArm::default();
    let parameters = ParameterBox::nominal(&nominal)
        .with("m2", Interval::new(1.0, Case::ALL[1].m2))?
        .intervals();
    let span = Slide::AMPLITUDE;
    let motion = SlidingBox {
        reference: [Interval::new(Slide::CENTER - span, Slide::CENTER + span)],
        reference_velocity: [Interval::symmetric(span)],
        reference_acceleration: [Interval::symmetric(span)],
        error: [Interval::symmetric(ERROR)],
        velocity_error: [Interval::symmetric(ERROR_RATE)],
        c: [SLOPE],
        surface: Surface::Integral,
        seed: inverse_kinematics(&nominal, Slide::CENTER),
        unmodelled: Some(core::array::from_fn(|i| VISCOUS[i] * SPEED + COULOMB[i])),
    };
    let certification = Certification {
        budget: BUDGET,
        ..Certification::default()
    };
    let bounds = certify_sliding(&nominal, &parameters, &motion, &certification)?;
    let gains = TVscGains {
        c: Vector1::new(SLOPE),
        epsilon1: 0.01,
        epsilon2: 1.0,
        w_hat: Vector1::zeros(),
        g_f: Matrix1::new(FORCE_GAIN),
        surface: Surface::Integral,
    }
    .with_certified(&bounds, MARGIN)?;
    Ok((gains, bounds.effective[0]))
}

/// The two controllers compared.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Controller {
    /// Computed torque, eq. (59), G_v = 2C, G_d = C².
    Ctc,
    /// Theorem 2 / Corollary 3 with the integral surface.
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

/// A true arm, always with the joint friction: the nominal masses, or a payload that
/// makes the second link half again as heavy.
#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    m2: f64,
}

impl Case {
    const ALL: [Self; 2] = [
        Self {
            name: "friction",
            m2: 1.0,
        },
        Self {
            name: "payload",
            m2: 1.5,
        },
    ];

    fn truth(self) -> WallArm {
        WallArm {
            m2: self.m2,
            ..WallArm::default()
        }
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    output::register_figure_font()?;
    let dir = output::output_dir("vsc-wall")?;
    let mut table = Table::new(&[
        "controller",
        "case",
        "max|y−yd|",
        "rms(y−yd)",
        "max|λ−λd|",
        "max|u1|",
        "max|u2|",
        "diverged",
    ]);
    let (gains, bound) = certified_w_hat()?;
    let mut speed: f64 = 0.0;
    for case in Case::ALL {
        let [ctc, vsc] = Controller::BOTH.map(|c| run(case.truth(), c, &gains));
        let (ctc, vsc) = (ctc?, vsc?);
        for (controller, run) in Controller::BOTH.into_iter().zip([&ctc, &vsc]) {
            speed = run.samples.iter().fold(speed, |s, x| s.max(x.qd.amax()));
            table.push(row(controller, case, run));
            let name = format!("{}-{}.csv", controller.file(), case.name);
            run.save_tracking_csv(&WallArm::default(), &Slide, &dir.join(name))?;
        }
        draw_figures(&dir, case, &ctc, &vsc)?;
    }
    let nominal = WallArm::<f64>::default();
    println!(
        "Two-link arm on the wall x = {}, y_d = {} + {} sin t, λ_d = {}, t ∈ [0, {T_END}]; \
         unmodelled joint friction\nb = {VISCOUS:?}, f = {COULOMB:?}; nominal m1 = {}, \
         m2 = {} (payload: true m2 = {}); C = {SLOPE}, G_f = {FORCE_GAIN}, Ŵ = {:.3}\n\
         (Ŵ = {MARGIN} x the certified bound {:.3} on |W_eff| at the equivalent control, \
         {} boxes; largest value found {:.3}; over 1 <= m2 <= {}, |e| <= {ERROR}, \
         |e'| <= {ERROR_RATE}, |q'| <= {SPEED}: the runs reach max |q'| = {:.3})\n",
        nominal.d,
        Slide::CENTER,
        Slide::AMPLITUDE,
        Slide::FORCE,
        nominal.m1,
        nominal.m2,
        Case::ALL[1].m2,
        gains.w_hat[0],
        bound.upper,
        BUDGET,
        bound.lower,
        Case::ALL[1].m2,
        speed,
    );
    print!("{table}");
    println!("\nCSVs and figures in {}", dir.display());
    Ok(())
}

/// The joint angles that put the end effector at (d, y) on the wall, elbow up
/// (q2 < 0).
fn inverse_kinematics(arm: &WallArm, y: f64) -> Vector2<f64> {
    let (x, l1, l2) = (arm.d, arm.l1, arm.l2);
    let cos_q2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = -cos_q2.acos();
    let q1 = y.atan2(x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    Vector2::new(q1, q2)
}

/// The state on the wall at the start of the trajectory: q from the inverse
/// kinematics of (d, y_d(0)); q' = T x' with x' = (φ', y') = (0, y_d'(0)) (eq. 11).
fn initial_state(arm: &WallArm) -> (Vector2<f64>, Vector2<f64>) {
    let start = Slide.sample(0.0);
    let q = inverse_kinematics(arm, start.position[0]);
    let qd = arm.transform(&q) * Vector2::new(0.0, start.velocity[0]);
    (q, qd)
}

/// One controller, with the nominal arm as its model, on the true arm with friction.
fn run(
    truth: WallArm,
    controller: Controller,
    gains: &TVscGains<f64, 1, 1>,
) -> Result<Run<2, 1>, InvalidRun> {
    let (q0, qd0) = initial_state(&truth);
    let options = Options {
        t_end: T_END,
        disturbance: Some(friction(VISCOUS, COULOMB, SMOOTHING)),
        ..Options::default()
    };
    let g_f = Matrix1::new(FORCE_GAIN);
    match controller {
        Controller::Ctc => {
            let law = CtcLaw {
                plant: WallArm::default(),
                gains: CtcGains {
                    g_v: Vector1::new(2.0 * SLOPE),
                    g_d: Vector1::new(SLOPE * SLOPE),
                    g_f,
                },
                trajectory: Slide,
                force_filter: ForceFilter::Deadbeat,
            };
            simulate(&truth, &law, &q0, &qd0, &options)
        }
        Controller::TVsc => {
            let law = TVscLaw {
                plant: WallArm::default(),
                gains: *gains,
                trajectory: Slide,
                force_filter: ForceFilter::Deadbeat,
                model_error: ModelErrorBounds::default(),
            };
            simulate(&truth, &law, &q0, &qd0, &options)
        }
    }
}

/// One signal of a sample of the arm, plotted over time.
type Signal = fn(&Sample<2, 1>) -> f64;

/// The end effector's height y = X2(q) of a sample (the cases differ in mass only,
/// so the nominal arm's kinematics are the true ones).
fn height(s: &Sample<2, 1>) -> f64 {
    WallArm::default().chart(&s.q, &s.qd).0[0]
}

/// The height error y − y_d of a sample.
fn height_error(s: &Sample<2, 1>) -> f64 {
    height(s) - Slide.sample(s.t).position[0]
}

/// The table row of one run.
fn row(controller: Controller, case: Case, run: &Run<2, 1>) -> Vec<String> {
    let max =
        |f: fn(&Sample<2, 1>) -> f64| run.samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
    let mean_square = run
        .samples
        .iter()
        .map(|s| height_error(s).powi(2))
        .sum::<f64>()
        / run.samples.len().max(1) as f64;
    vec![
        controller.name().to_owned(),
        case.name.to_owned(),
        sci(max(height_error)),
        sci(mean_square.sqrt()),
        sci(max(|s| s.lambda[0] - Slide::FORCE)),
        sci(max(|s| s.u[0])),
        sci(max(|s| s.u[1])),
        run.divergence
            .as_ref()
            .map_or_else(|| "no".to_owned(), ToString::to_string),
    ]
}

/// The height, its error, the contact force and both inputs of the two controllers.
fn draw_figures(
    dir: &Path,
    case: Case,
    ctc: &Run<2, 1>,
    vsc: &Run<2, 1>,
) -> Result<(), Box<dyn Error>> {
    let desired = |label, f: fn(f64) -> f64| Some(Curve::reference(label, vsc, f));
    let figures: [(&str, &str, &str, Signal, Option<Curve>); 5] = [
        (
            "fig1-height",
            "End-effector height y",
            "y (m)",
            height,
            desired("desired y_d = 0.5 + 0.3 sin t", |t| {
                Slide.sample(t).position[0]
            }),
        ),
        (
            "fig2-height-error",
            "Height error y − y_d",
            "y − y_d (m)",
            height_error,
            desired("zero", |_| 0.0),
        ),
        (
            "fig3-lambda",
            "Contact force λ",
            "λ (N)",
            |s| s.lambda[0],
            desired("desired λ_d = −5", |_| Slide::FORCE),
        ),
        (
            "fig4-u1",
            "Shoulder torque u₁",
            "u₁ (N m)",
            |s| s.u[0],
            None,
        ),
        ("fig5-u2", "Elbow torque u₂", "u₂ (N m)", |s| s.u[1], None),
    ];
    for (file, title, y_label, signal, reference) in figures {
        let mut figure = Figure::new(&format!("{title}, {}", case.name), 0.0..T_END, y_label)
            .with(Curve::of_run(
                Controller::Ctc.name(),
                ctc,
                signal,
                Color::CTC,
            ))
            .with(Curve::of_run(
                Controller::TVsc.name(),
                vsc,
                signal,
                Color::VSC,
            ));
        figure.curves.extend(reference);
        figure.save(&dir.join(format!("{file}-{}.png", case.name)))?;
    }
    Ok(())
}
