// The laws and the transformed model called directly on a plant declared without
// `tangent`: each call says that the declaration has no `tangent` and how to add it,
// where rustc alone would only say "no method named `t_vsc`". A method of the same
// name from the user's own trait (`transform` below) is still found: the stand-ins'
// bound is unmet, so method lookup passes over them, and that call is no error.
use vsc::nalgebra::{Vector1, Vector2};
use vsc::{CtcGains, PaperTrajectory, ReferenceSample, TVscGains, Trajectory};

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

trait Reparametrize {
    fn transform(&self) -> f64;
}

impl Reparametrize for Slider {
    fn transform(&self) -> f64 {
        2.0 * self.m
    }
}

fn main() {
    let plant = Slider::<f64>::default();
    let reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(0.0);
    let (q, qd, lambda) = (Vector2::zeros(), Vector2::zeros(), Vector1::zeros());
    let _ = plant.t_vsc(&q, &qd, &lambda, &reference, &Vector1::zeros(), &TVscGains::paper_example());
    let _ = plant.ctc(&q, &qd, &lambda, &reference, &CtcGains::paper_example());
    let _ = plant.transformed_bias(&q, &qd);
    let _: f64 = plant.transform();
}
