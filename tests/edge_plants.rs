//! Declarations at the edges of the language: no parameters, no tangent, every
//! function of the expression language, constants only in places.

use vsc::nalgebra::Vector2;
use vsc::reference::Reference;
use vsc::{Plant, RawMatrices};

vsc::plant! {
    /// A unit bead on the parabola y = x² under unit gravity: no parameters, no tangent.
    pub struct Bead {
        coordinates: [x, y],
        velocities: [dx, dy],
        inertia: [[1.0, 0.0], [0.0, 1.0]],
        bias: [0.0, 1.0],
        constraint: [y - x.powi(2)],
    }
}

vsc::plant! {
    /// Every function and operator a declaration may use, in method and free form.
    pub struct Everything {
        coordinates: [a, b],
        velocities: [da, db],
        parameters: { k: 2.0, c: -0.5 },
        inertia: [[k + a.cos().powi(2), 0.1 * a.sin()], [0.1 * sin(a), exp(b / 4.0)]],
        bias: [
            c * da.abs() + (a * a + 1.0).sqrt() - tan(b / 3.0),
            (b + 2.0).ln() * db.powf(2.0) + (k / (1.0 + a.powi(-2))).powf(0.5) - -c,
        ],
        constraint: [a.exp() - ln(b + 3.0) + abs(a).powi(3) / 7.0],
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn a_plant_without_parameters_matches_the_reference() {
    let bead = Bead::default();
    let reference = Reference(&bead);
    for (x, dx) in [(0.0, 0.0), (0.5, -1.0), (-1.2, 2.0)] {
        let q = Vector2::new(x, x * x);
        let qd = Vector2::new(dx, 2.0 * x * dx);
        let u = Vector2::new(0.3, -0.7);
        let (g, r) = (
            bead.contact_force(&q, &qd, &u),
            reference.contact_force(&q, &qd, &u),
        );
        assert!(close(g[0], r[0]), "λ at x = {x}: {g} vs {r}");
        // On the parabola, by hand: λ = (J M⁻¹ (F − u) − γ) / |J|², J = [−2x, 1], γ = −2 dx².
        let by_hand = (2.0 * x * 0.3 + (1.0 + 0.7) + 2.0 * dx * dx) / (1.0 + 4.0 * x * x);
        assert!(close(g[0], by_hand), "λ at x = {x}: {g} vs {by_hand}");
    }
}

#[test]
fn every_function_of_the_language_matches_the_reference() {
    let plant = Everything::default();
    let reference = Reference(&plant);
    let raw: [[f64; 2]; 2] = plant.raw_inertia([0.3, 0.7]);
    assert!(
        close(raw[0][1], raw[1][0]),
        "the declared inertia is symmetric"
    );
    for (q, qd) in [([0.3, 0.7], [0.5, -0.2]), ([-0.8, 1.5], [-1.0, 0.9])] {
        let (q, qd) = (Vector2::from(q), Vector2::from(qd));
        let u = Vector2::new(1.0, -2.0);
        let pairs = [
            (
                plant.bias(&q, &qd).as_slice().to_vec(),
                reference.bias(&q, &qd).as_slice().to_vec(),
            ),
            (
                plant.jacobian(&q).as_slice().to_vec(),
                reference.jacobian(&q).as_slice().to_vec(),
            ),
            (
                plant.jacobian_dot_qdot(&q, &qd).as_slice().to_vec(),
                reference.jacobian_dot_qdot(&q, &qd).as_slice().to_vec(),
            ),
            (
                plant.contact_force(&q, &qd, &u).as_slice().to_vec(),
                reference.contact_force(&q, &qd, &u).as_slice().to_vec(),
            ),
            (
                plant.projector_pinv(&q).as_slice().to_vec(),
                reference.projector_pinv(&q).as_slice().to_vec(),
            ),
        ];
        for (g, r) in pairs {
            for (a, b) in g.iter().zip(&r) {
                assert!(close(*a, *b), "{g:?} vs {r:?}");
            }
        }
    }
}

/// Declares a plant whose inertia is `$scale * 2.0`: inside `macro_rules!`, `$scale`
/// is one operand however it is written (`1.0 + 1.0` is 2, not 1 + 2 · 1).
macro_rules! scaled_bead {
    ($name:ident, $scale:expr) => {
        vsc::plant! {
            pub struct $name {
                coordinates: [x, y],
                velocities: [dx, dy],
                inertia: [[$scale * 2.0, 0.0], [0.0, 1.0]],
                bias: [0.0, 1.0],
                constraint: [y - x.powi(2)],
            }
        }
    };
}

scaled_bead!(ScaledBead, 1.0 + 1.0);

#[test]
fn a_macro_rules_fragment_keeps_its_grouping() {
    let m = ScaledBead::<f64>::default().inertia(&Vector2::new(0.3, 0.09));
    assert_eq!(m[(0, 0)], 4.0);
}
