// A plant declared without `tangent` has no transformed model, so no T-VSC or CTC
// law: the message says to add `tangent`, where rustc alone would only say that a
// trait bound is not satisfied.
use vsc::nalgebra::{Vector1, Vector2};
use vsc::{
    CtcController, CtcGains, PaperTrajectory, ReferenceSample, TVscController, TVscGains,
    Trajectory,
};

vsc::plant! {
    pub struct Slider {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { m: 1.0 },
        inertia: [[m, 0.0], [0.0, m]],
        bias: [0.0, 0.0],
        constraint: [q1 - q2],
    }
}

fn main() {
    let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(0.0);
    let (q, qd, lambda) = (Vector2::zeros(), Vector2::zeros(), Vector1::zeros());
    let mut t_vsc =
        TVscController::new(Slider::default(), TVscGains::paper_example(), 0.001).unwrap();
    let _ = t_vsc.step(&q, &qd, &lambda, &reference);
    let mut ctc = CtcController::new(Slider::default(), CtcGains::paper_example(), 0.001).unwrap();
    let _ = ctc.step(&q, &qd, &lambda, &reference);
}
