//! The paper's plant: derived quantities at a sample state.

#[path = "../tests/common/plants.rs"]
mod plants;

use vsc::nalgebra::Vector2;
use vsc::{Plant, TransformedPlant};

fn main() {
    let plant = plants::PaperPlant::<f64>::default();
    let q = Vector2::new(0.25, -0.5);
    let qd = Vector2::new(-0.5, 0.5);
    let u = Vector2::new(1.0, 2.0);
    println!("M = {}", plant.inertia(&q));
    println!("lambda = {}", plant.contact_force(&q, &qd, &u));
    println!("K+ = {}", plant.projector_pinv(&q));
    println!("T = {}", plant.transform(&q));
    println!("Fbar = {}", plant.transformed_bias(&q, &qd));
}
