//! Switching bounds for the paper's Example (eq. 52-54) over the paper's ranges: `Ŵ`
//! of eq. (39) and the effective one the sliding dynamics see (eq. 41-42), with where
//! they peak, beside the paper's `Ŵ = 16`; and `M̂`, `N̂`, `Ĥ` of eq. (21) over the same
//! motions on the constraint manifold.
//!
//! ```text
//! cargo run --release --example switching_bounds
//! ```
//!
//! Every figure is a maximum found by sampling and local refinement: attained at the
//! printed point, a lower bound on the supremum over the box, not a certified upper
//! bound (see `vsc::bounds`). Multiply by a margin before using it as a gain.

#[path = "common/paper_plant.rs"]
mod paper_plant;

use std::time::Instant;

use vsc::Parameters;
use vsc::bounds::{
    Interval, ManifoldBox, NonsingularBounds, Sampling, TransformedBox, TransformedSample,
    nonsingular_bounds_on_manifold, transformed_bounds,
};
use vsc::nalgebra::{SMatrix, Vector2};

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

fn main() {
    let nominal = PaperPlant::default();
    let box_of_parameters = [Interval::new(0.1, 2.0); 3];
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
