//! Switching bounds for the paper's Example (eq. 52-54) over the paper's ranges: `Ŵ`
//! of eq. (39) and the effective one the sliding dynamics see (eq. 41-42), certified
//! by interval arithmetic and branch and bound, beside the paper's `Ŵ = 16`; what the
//! bound means in a closed loop started where `Ŵ = 16` fails; and the sampled maxima
//! of `W` and of `M̂`, `N̂`, `Ĥ` of eq. (21) with where they peak.
//!
//! ```text
//! cargo run --release --example switching_bounds
//! ```
//!
//! The certified figures are an upper bound valid everywhere in the box and a lower
//! bound attained at a point; the sampled ones only the latter (see `vsc::bounds`).

#[path = "common/paper_plant.rs"]
mod paper_plant;

use std::time::Instant;

use vsc::bounds::{
    Certification, Certified, CertifiedTransformed, Interval, JointSample, ManifoldBox,
    NonsingularBounds, Sampling, SlidingBox, TransformedBox, TransformedSample,
    certify_nonsingular_on_manifold, certify_sliding, certify_transformed,
    nonsingular_bounds_on_manifold, transformed_bounds,
};
use vsc::nalgebra::{SMatrix, Vector1, Vector2};
use vsc::sim::{Options, TVscLaw, simulate};
use vsc::{
    ForceFilter, ModelErrorBounds, PaperTrajectory, Parameters, Plant, ReferenceSample, Surface,
    TVscGains, Trajectory,
};

use paper_plant::PaperPlant;

/// The paper's switching bound, Section IV.
const PAPER_W_HAT: f64 = 16.0;

/// The margin the suggested gains carry.
const MARGIN: f64 = 1.2;

/// `name = value` for each parameter.
fn parameters(values: &[f64; 3]) -> String {
    PaperPlant::<f64>::NAMES
        .iter()
        .zip(values)
        .map(|(name, value)| format!("{name} = {value:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Where a `W` peaked.
fn at_w(at: &TransformedSample<2, 1, 3>) -> String {
    format!(
        "{}, x2 = {:.4}, x2' = {:.4}, x2'' = {:.4}",
        parameters(&at.parameters),
        at.x2[0],
        at.x2_dot[0],
        at.x2_ddot[0]
    )
}

/// `[a, b; c, d]`.
fn show<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let rows: Vec<String> = (0..R)
        .map(|i| {
            (0..C)
                .map(|j| format!("{:.4}", m[(i, j)]))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

/// The paper's slope C of eq. (64).
const SLOPE: f64 = 5.0;

/// The state where `Ŵ = 16` violates eq. (13) with the paper's reference: x2 = −1,
/// x2' = 1 on the manifold, q = (x2², x2), q' = (2 x2 x2', x2').
const VIOLATING: ([f64; 2], [f64; 2]) = ([1.0, -1.0], [-2.0, 1.0]);

/// How a closed loop from [`VIOLATING`] with switching bound `w_hat` meets the sliding
/// condition `S S' < 0` of eq. (13) outside the boundary layer `|S| > ε`, on the true
/// plant α = β = γ = 2 with the paper's other gains.
fn sliding_condition(w_hat: f64) -> String {
    let truth = PaperPlant::with_parameters([2.0; 3]);
    let gains = TVscGains {
        w_hat: Vector1::new(w_hat),
        ..TVscGains::paper_example()
    };
    let law = TVscLaw {
        plant: PaperPlant::default(),
        gains,
        trajectory: PaperTrajectory,
        force_filter: ForceFilter::Deadbeat,
        model_error: ModelErrorBounds::default(),
    };
    let (q0, qd0) = (Vector2::from(VIOLATING.0), Vector2::from(VIOLATING.1));
    let options = Options {
        t_end: 1.0,
        ..Options::default()
    };
    let run = match simulate(&truth, &law, &q0, &qd0, &options) {
        Ok(run) => run,
        Err(why) => return format!("the run is invalid: {why}"),
    };
    let step = options.output_step;
    let (mut violated, mut outside, mut first) = (0.0, 0.0, None);
    let (mut largest_error, mut largest_rate) = (0.0f64, 0.0f64);
    for sample in &run.samples {
        let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(sample.t);
        // q'' of the true plant under the applied u and the contact force (eq. 1); x2 = q2.
        let force = truth.jacobian(&sample.q).transpose() * sample.lambda;
        let Some(q_ddot) = truth
            .inertia(&sample.q)
            .lu()
            .solve(&(sample.u + force - truth.bias(&sample.q, &sample.qd)))
        else {
            return format!("M is singular at t = {}", sample.t);
        };
        let error = sample.q[1] - reference.position[0];
        let error_rate = sample.qd[1] - reference.velocity[0];
        largest_error = largest_error.max(error.abs());
        largest_rate = largest_rate.max(error_rate.abs());
        let s = error_rate + SLOPE * error;
        let s_rate = q_ddot[1] - reference.acceleration[0] + SLOPE * error_rate;
        let layer = gains.epsilon1.max(gains.epsilon2 * error.abs());
        if s.abs() > layer {
            outside += step;
            if s * s_rate > 0.0 {
                violated += step;
                first.get_or_insert(sample.t);
            }
        }
    }
    let condition = match first {
        Some(t) => format!(
            "S S' > 0 outside the layer for {violated:.3} s, first at t = {t:.3}; \
             {outside:.3} s outside the layer"
        ),
        None => format!("S S' < 0 wherever |S| > eps; {outside:.3} s outside the layer"),
    };
    format!("{condition}; max |e| = {largest_error:.3}, max |e'| = {largest_rate:.3}")
}

/// `lower <x> upper <y>`, and the gap and boxes.
fn certified(label: &str, bound: &Certified<TransformedSample<2, 1, 3>>) -> String {
    format!(
        "certified {label}: lower {:.4} upper {:.4}",
        bound.lower, bound.upper
    )
}

/// The certified bounds of the paper's box, and what they mean in a closed loop.
fn certify(nominal: &PaperPlant, box_of_parameters: &[Interval; 3]) {
    let unit = Interval::symmetric(1.0);
    let motion = TransformedBox {
        x2: [unit],
        x2_dot: [unit],
        x2_ddot: [unit],
        seed: Vector2::new(0.0, 0.0),
        unmodelled: None,
    };
    let settings = Certification {
        gap: 0.005,
        ..Certification::default()
    };
    let start = Instant::now();
    let bounds: CertifiedTransformed<2, 1, 3> =
        certify_transformed(nominal, box_of_parameters, &motion, &settings)
            .expect("the paper's box is valid");
    let elapsed = start.elapsed();
    println!("{}", certified("W (eq. 39)", &bounds.least_squares[0]));
    println!(
        "{}",
        certified("W_eff (sliding condition)", &bounds.effective[0])
    );
    println!(
        "  (|x2|, |x2'|, |x2''| <= 1; gaps {:.2} % and {:.2} %, {} boxes, {:.1} ms; \
         exact suprema 453/29 = {:.4} and 89/5 = {:.4})",
        100.0 * bounds.least_squares[0].gap(),
        100.0 * bounds.effective[0].gap(),
        bounds.boxes,
        elapsed.as_secs_f64() * 1e3,
        453.0 / 29.0,
        89.0 / 5.0
    );
    // The sliding condition needs W_eff at the equivalent control x2'' = x2d'' − C e'
    // (docs/MATH.md): over the paper's reference (x2d in [−1, 1], x2d' = 0.5,
    // x2d'' = 0) and errors |e| <= 0.2, |e'| <= 1, which the run from the violating
    // state stays in.
    let sliding = SlidingBox {
        reference: [unit],
        reference_velocity: [Interval::point(0.5)],
        reference_acceleration: [Interval::point(0.0)],
        error: [Interval::symmetric(0.2)],
        velocity_error: [unit],
        c: [SLOPE],
        surface: Surface::Proportional,
        seed: Vector2::new(0.0, 0.0),
        unmodelled: None,
    };
    let start = Instant::now();
    let on_sliding = certify_sliding(nominal, box_of_parameters, &sliding, &settings)
        .expect("the sliding box is valid");
    println!(
        "certified W_eff at the equivalent control (|e| <= 0.2, |e'| <= 1): lower {:.4} upper {:.4} \
         ({} boxes, {:.1} ms)\n",
        on_sliding.effective[0].lower,
        on_sliding.effective[0].upper,
        on_sliding.boxes,
        start.elapsed().as_secs_f64() * 1e3
    );
    println!(
        "From x2 = -1, x2' = 1 (the paper's reference, true alpha = beta = gamma = 2, t in [0, 1]):"
    );
    for (label, w_hat) in [
        ("the paper's", PAPER_W_HAT),
        ("certified W_eff, |x2''| <= 1", bounds.effective[0].upper),
        (
            "certified at the equivalent control",
            on_sliding.effective[0].upper,
        ),
    ] {
        println!(
            "  W-hat = {w_hat:.4} ({label}): {}",
            sliding_condition(w_hat)
        );
    }
    println!();
}

fn main() {
    let nominal = PaperPlant::default();
    let box_of_parameters = [Interval::new(0.1, 2.0); 3];
    certify(&nominal, &box_of_parameters);
    let unit = Interval::symmetric(1.0);
    let sampling = Sampling::default();
    println!(
        "PaperPlant, nominal alpha = beta = gamma = 1, true 0.1 <= alpha, beta, gamma <= 2, \
         |x2| <= 1, |x2'| <= 1;\n{} Halton points + corners + centre, compass search from \
         the {} best samples of each output.\n",
        sampling.points, sampling.refine_from
    );

    println!(
        "{:<16} {:>10} {:>10} {:>8}  where",
        "W, eq. (38)", "found", "paper", "evals"
    );
    for (label, x2_ddot) in [
        ("|x2''| <= 1", Interval::symmetric(1.0)),
        ("x2'' = 0", Interval::point(0.0)),
    ] {
        let motion = TransformedBox {
            x2: [unit],
            x2_dot: [unit],
            x2_ddot: [x2_ddot],
            seed: Vector2::new(0.0, 0.0),
            unmodelled: None,
        };
        let start = Instant::now();
        let bounds = transformed_bounds(&nominal, &box_of_parameters, &motion, &sampling)
            .expect("the paper's box is valid");
        let elapsed = start.elapsed();
        let (ls, eff) = (&bounds.least_squares[0], &bounds.effective[0]);
        println!("{label} ({:.1} ms):", elapsed.as_secs_f64() * 1e3);
        println!(
            "  {:<14} {:>10.4} {:>10.1} {:>8}  {}",
            "eq. (39)",
            ls.value,
            PAPER_W_HAT,
            bounds.evaluations,
            at_w(&ls.at)
        );
        println!(
            "  {:<14} {:>10.4} {:>10.1} {:>8}  {}",
            "effective",
            eff.value,
            PAPER_W_HAT,
            "",
            at_w(&eff.at)
        );
        println!(
            "  suggested W-hat = {MARGIN} x effective = {:.4}\n",
            bounds.w_hat(MARGIN)[0]
        );
    }

    let states = ManifoldBox {
        x2: [unit],
        x2_dot: [unit],
        seed: Vector2::new(0.0, 0.0),
    };
    let start = Instant::now();
    let certified_ns = certify_nonsingular_on_manifold(
        &nominal,
        &box_of_parameters,
        &states,
        &Certification::default(),
    )
    .expect("the paper's box is valid");
    println!(
        "Eq. (21) certified on the manifold ({} boxes, {:.1} ms, budget exhausted: {}):",
        certified_ns.boxes,
        start.elapsed().as_secs_f64() * 1e3,
        certified_ns.budget_exhausted
    );
    let pairs = |name: &str, bounds: &[&Certified<JointSample<2, 3>>]| {
        let cells: Vec<String> = bounds
            .iter()
            .map(|b| format!("{:.4}..{:.4}", b.lower, b.upper))
            .collect();
        println!("  {name:<10} lower..upper = [{}]", cells.join(", "));
    };
    let m = &certified_ns.inertia;
    pairs("|dM|", &[&m[0][0], &m[0][1], &m[1][0], &m[1][1]]);
    let n = &certified_ns.inertia_rate;
    pairs("|M-dot|", &[&n[0][0], &n[0][1], &n[1][0], &n[1][1]]);
    pairs(
        "|dH|",
        &[&certified_ns.reduced_bias[0], &certified_ns.reduced_bias[1]],
    );
    println!();
    let start = Instant::now();
    let bounds: NonsingularBounds<2, 3> =
        nonsingular_bounds_on_manifold(&nominal, &box_of_parameters, &states, &sampling)
            .expect("the paper's box is valid");
    let elapsed = start.elapsed();
    println!(
        "Eq. (21) on the manifold, q = (x2^2, x2), q' = (2 x2 x2', x2') ({:.1} ms, {} evaluations; \
         the paper gives none):",
        elapsed.as_secs_f64() * 1e3,
        bounds.evaluations
    );
    println!("  max |dM|     = {}", show(&bounds.m_hat(1.0)));
    println!("  max |M-dot|  = {}", show(&bounds.n_hat(1.0)));
    println!("  max |dH|     = {}", show(&bounds.h_hat(1.0)));
    for (i, peak) in bounds.reduced_bias.iter().enumerate() {
        println!(
            "  |dH_{}| peaks at {}, q = {}, q' = {}",
            i + 1,
            parameters(&peak.at.parameters),
            show(&peak.at.q.transpose()),
            show(&peak.at.q_dot.transpose())
        );
    }
    println!(
        "  suggested M-hat = {}, N-hat = {}, H-hat = {} ({MARGIN} x found)",
        show(&bounds.m_hat(MARGIN)),
        show(&bounds.n_hat(MARGIN)),
        show(&bounds.h_hat(MARGIN))
    );
}
