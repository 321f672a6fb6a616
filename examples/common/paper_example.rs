//! The paper's Example (Section IV) as closed loops: the two controllers with the
//! paper's gains, its initial state, and the largest errors of a run.

use vsc::nalgebra::Vector2;
use vsc::sim::{CtcLaw, Divergence, InvalidRun, Mode, Options, Run, TVscLaw, simulate};
use vsc::{
    Ctc, CtcGains, ForceFilter, ModelErrorBounds, PaperTrajectory, ReferenceSample, TVsc,
    TVscGains, Trajectory,
};

/// The two controllers the Example compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Controller {
    /// McClamroch and Wang's computed torque controller, eq. (59)-(61), with
    /// G_v = 8, G_d = 32, G_f = 100.
    Ctc,
    /// Variable structure control of the transformed model, eq. (64)-(66), with the
    /// proportional surface, C = 5, ε1 = 0.01, ε2 = 1, Ŵ = 16, G_f = 100.
    Vsc,
}

impl Controller {
    /// Both, in the order the tables list them.
    pub const BOTH: [Self; 2] = [Self::Ctc, Self::Vsc];

    /// The file-name form: `ctc` or `vsc`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ctc => "ctc",
            Self::Vsc => "vsc",
        }
    }
}

/// q2(0) = −1, q2'(0) = 0.5, and q1 on the constraint q1 = q2² (eq. 53):
/// q1(0) = 1, q1'(0) = 2 q2 q2' = −1.
pub fn initial_state() -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(1.0, -1.0), Vector2::new(-1.0, 0.5))
}

/// The spacing of the recorded samples: 1 ms, or one control period if that is longer.
pub fn output_step(mode: Mode) -> f64 {
    match mode {
        Mode::Sampled { rate } if rate < 1000.0 => 1.0 / rate,
        _ => 1e-3,
    }
}

/// Runs `controller` with the paper's gains on the true `plant` over t ∈ [0, 4],
/// samples every [`output_step`], in `mode`; sampled, the force reading passes through the
/// deadbeat filter `λf ← λf + (λm − λf) / (1 + G_f)` (docs/MATH.md, "The digital force
/// loop"), and VSC's boundary layer is sized for the model errors `model_error`
/// ("The sampled boundary layer"; the default is the exact model). The
/// controller's model is `P::default()`, the nominal α = β = γ = 1; it tracks
/// [`PaperTrajectory`] (q2d = t/2 − 1, λ_d = 3).
pub fn run<P>(
    plant: &P,
    controller: Controller,
    mode: Mode,
    model_error: ModelErrorBounds<f64>,
) -> Result<Run<2, 1>, InvalidRun>
where
    P: Ctc<f64, 2, 1, 1> + TVsc<f64, 2, 1, 1> + Default + Clone,
{
    let (q0, qd0) = initial_state();
    let options = Options {
        mode,
        output_step: output_step(mode),
        ..Options::default()
    };
    match controller {
        Controller::Ctc => {
            let law = CtcLaw {
                plant: P::default(),
                gains: CtcGains::paper_example(),
                trajectory: PaperTrajectory,
                force_filter: ForceFilter::Deadbeat,
            };
            simulate(plant, &law, &q0, &qd0, &options)
        }
        Controller::Vsc => {
            let law = TVscLaw {
                plant: P::default(),
                gains: TVscGains::paper_example(),
                trajectory: PaperTrajectory,
                force_filter: ForceFilter::Deadbeat,
                model_error,
            };
            simulate(plant, &law, &q0, &qd0, &options)
        }
    }
}

/// The joint reference of the Example at `t`: q_d = (q2d², q2d), λ_d = 3.
pub fn reference(t: f64) -> ReferenceSample<f64, 2, 1> {
    PaperTrajectory.sample(t)
}

/// The largest errors and inputs of one run, up to its last good sample.
#[derive(Clone, Debug)]
pub struct Metrics {
    /// max |q1 − q1d|.
    pub q1: f64,
    /// max |q2 − q2d|.
    pub q2: f64,
    /// max |λ − λ_d|.
    pub force: f64,
    /// max |u1|.
    pub u1: f64,
    /// max |u2|.
    pub u2: f64,
    /// Where the run stopped early, if it did.
    pub divergence: Option<Divergence>,
}

impl Metrics {
    /// The metrics of `run`.
    pub fn of(run: &Run<2, 1>) -> Self {
        let start = Self {
            q1: 0.0,
            q2: 0.0,
            force: 0.0,
            u1: 0.0,
            u2: 0.0,
            divergence: run.divergence.clone(),
        };
        run.samples.iter().fold(start, |m, s| {
            let r = reference(s.t);
            Self {
                q1: m.q1.max((s.q[0] - r.position[0]).abs()),
                q2: m.q2.max((s.q[1] - r.position[1]).abs()),
                force: m.force.max((s.lambda[0] - r.force[0]).abs()),
                u1: m.u1.max(s.u[0].abs()),
                u2: m.u2.max(s.u[1].abs()),
                ..m
            }
        })
    }
}
