//! Certified switching bounds (`vsc::bounds::certify_transformed`, `certify_sliding`,
//! `certify_tube`)
//! held against what they must dominate: the paper's closed-form suprema, dense grids
//! evaluated here independently, and the sampling search's lower bounds on random
//! boxes.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::{PaperPlant, PlanarArm3, WallArm};
use proptest::prelude::*;
use vsc::bounds::{
    BoundsError, Certification, CertifiedTransformed, Interval, ManifoldBox, SlidingBox,
    TrajectoryTube, TransformedBox, certify_nonsingular_on_manifold, certify_sliding,
    certify_transformed, certify_tube, manifold_point, nonsingular_bounds_on_manifold,
    transformed_bounds,
};
use vsc::nalgebra::{SVector, Vector1, Vector2, Vector3};
use vsc::setup::ParameterBox;
use vsc::{
    NsVscGains, Parameters, Real, ReferenceSample, Surface, TVscGains, Trajectory, TransformedPlant,
};

/// The paper's box: |x2|, |x2'|, |x2''| ≤ 1.
fn paper_box() -> TransformedBox<2, 1> {
    let unit = Interval::symmetric(1.0);
    TransformedBox {
        x2: [unit],
        x2_dot: [unit],
        x2_ddot: [unit],
        seed: Vector2::new(0.0, 0.0),
        unmodelled: None,
    }
}

const PAPER_PARAMETERS: [Interval; 3] = [Interval::new(0.1, 2.0); 3];

fn certify_paper(gap: f64) -> CertifiedTransformed<2, 1, 3> {
    certify_transformed(
        &PaperPlant::default(),
        &PAPER_PARAMETERS,
        &paper_box(),
        &Certification {
            gap,
            ..Certification::default()
        },
    )
    .expect("the paper's box is valid")
}

/// W_eff of the paper's plant in closed form (x = q2, w = q2', a = q2''), derived by
/// hand from M̄ = [α, 2αx; 2αx, 4αx² + β] and F̄2 = 20x⁴ + 4αxw² − 80γx²w.
fn paper_w_effective([alpha, beta, gamma]: [f64; 3], x: f64, w: f64, a: f64) -> f64 {
    ((4.0 * (alpha - 1.0) * x * x + beta - 1.0) * a + 4.0 * (alpha - 1.0) * x * w * w
        - 80.0 * (gamma - 1.0) * x * x * w)
        / (4.0 * x * x + 1.0)
}

/// `k`-th of `count` points spread evenly over `i`, both ends included.
fn grid(i: Interval, k: usize, count: usize) -> f64 {
    i.lo + (i.hi - i.lo) * k as f64 / (count - 1) as f64
}

#[test]
fn paper_bounds_hold_the_exact_suprema_within_one_percent() {
    let bounds = certify_paper(0.01);
    let (ls, eff) = (&bounds.least_squares[0], &bounds.effective[0]);
    // The suprema in closed form: 453/29 of eq. (39) and 89/5 of the sliding condition.
    for (certified, exact) in [(ls, 453.0 / 29.0), (eff, 89.0 / 5.0)] {
        assert!(certified.upper >= exact, "{} < {exact}", certified.upper);
        assert!(
            certified.lower <= exact * (1.0 + 1e-12),
            "{} > {exact}",
            certified.lower
        );
        assert!(
            (certified.lower - exact).abs() < 1e-9,
            "the lower bound {} misses {exact}",
            certified.lower
        );
        assert!(
            certified.settled && certified.gap() <= 0.01,
            "gap {}",
            certified.gap()
        );
    }
    assert!(!bounds.budget_exhausted);
    assert!(bounds.unbounded.is_none());
}

#[test]
fn paper_upper_bound_dominates_a_dense_grid() {
    let bounds = certify_paper(0.01);
    let unit = Interval::symmetric(1.0);
    let count: usize = 9;
    let mut largest: f64 = 0.0;
    for indices in 0..count.pow(6) {
        let k = |d: u32| (indices / count.pow(d)) % count;
        let theta = [0, 1, 2].map(|d| grid(PAPER_PARAMETERS[d as usize], k(d), count));
        let w = paper_w_effective(
            theta,
            grid(unit, k(3), count),
            grid(unit, k(4), count),
            grid(unit, k(5), count),
        );
        largest = largest.max(w.abs());
    }
    assert!(
        (largest - 89.0 / 5.0).abs() < 1e-12,
        "the grid's maximum is {largest}"
    );
    assert!(bounds.effective[0].upper >= largest);
}

#[test]
fn the_upper_bound_shrinks_toward_the_lower_as_the_gap_tightens() {
    let mut previous = f64::INFINITY;
    for gap in [0.2, 0.05, 0.01, 0.001] {
        let eff = certify_paper(gap).effective[0];
        assert!(
            eff.upper <= previous,
            "gap {gap}: {} after {previous}",
            eff.upper
        );
        assert!(eff.gap() <= gap, "gap {gap}: reached only {}", eff.gap());
        previous = eff.upper;
    }
    assert!(previous - 89.0 / 5.0 < 0.001 * 89.0 / 5.0);
}

#[test]
fn a_budget_that_runs_out_is_reported_and_the_bound_still_holds() {
    let bounds = certify_transformed(
        &PaperPlant::default(),
        &PAPER_PARAMETERS,
        &paper_box(),
        &Certification {
            budget: 50,
            ..Certification::default()
        },
    )
    .expect("the paper's box is valid");
    assert!(bounds.budget_exhausted);
    assert!(bounds.boxes <= 50);
    let eff = &bounds.effective[0];
    assert!(!eff.settled && eff.upper >= 89.0 / 5.0);
}

/// The sliding condition's bound at the equivalent control v = x2d'' − C e': for the
/// paper's reference (x2d' = 0.5, x2d'' = 0) and x2 ∈ [−1, 1], e' ∈ [−1, 0.5], it is
/// 193/10, attained at the state x2 = −1, x2' = 1 where Ŵ = 16 fails (derived by hand:
/// W_eff(v = −2.5) = (−12.5 − 4 − 80)/5).
#[test]
fn the_equivalent_control_bound_reaches_the_violating_state() {
    let motion = SlidingBox {
        reference: [Interval::symmetric(1.0)],
        reference_velocity: [Interval::point(0.5)],
        reference_acceleration: [Interval::point(0.0)],
        error: [Interval::point(0.0)],
        velocity_error: [Interval::new(-1.0, 0.5)],
        c: [5.0],
        surface: Surface::Proportional,
        seed: Vector2::new(0.0, 0.0),
        unmodelled: None,
    };
    let bounds = certify_sliding(
        &PaperPlant::default(),
        &PAPER_PARAMETERS,
        &motion,
        &Certification::default(),
    )
    .expect("the box is valid");
    let eff = &bounds.effective[0];
    assert!(eff.upper >= 19.3 && eff.gap() <= 0.01, "{eff:?}");
    assert!((eff.lower - 19.3).abs() < 1e-9);
    assert_eq!(
        (eff.at.x2[0], eff.at.x2_dot[0], eff.at.x2_ddot[0]),
        (-1.0, 1.0, -2.5)
    );
    let gains = TVscGains::paper_example()
        .with_certified(&bounds, 1.05)
        .expect("the bound is finite");
    assert_eq!(gains.w_hat[0], 1.05 * eff.upper);
    assert!(
        TVscGains::paper_example()
            .with_certified(&bounds, 0.9)
            .is_err()
    );
}

/// `W_eff` of `plant` (true) against `nominal` at `(x2, x2', x2'')`, one free
/// coordinate, computed here from the plant's generated functions with nalgebra: an
/// evaluation independent of the bounds module's.
fn w_effective<Pl, const N: usize, const M: usize>(
    nominal: &Pl,
    plant: &Pl,
    seed: &SVector<f64, N>,
    x2: &Vector1<f64>,
    x2_dot: &Vector1<f64>,
    x2_ddot: &Vector1<f64>,
) -> f64
where
    Pl: TransformedPlant<f64, N, M, 1>,
{
    const P: usize = 1;
    let q = manifold_point(plant, x2, seed).expect("on the manifold");
    let t = plant.transform(&q);
    let lift =
        |v: &SVector<f64, P>| SVector::<f64, N>::from_fn(|i, _| if i < M { 0.0 } else { v[i - M] });
    let q_dot = t * lift(x2_dot);
    let r = (plant.transformed_inertia(&q) - nominal.transformed_inertia(&q)) * lift(x2_ddot)
        + plant.transformed_bias(&q, &q_dot)
        - nominal.transformed_bias(&q, &q_dot);
    r[M] / nominal.transformed_inertia(&q)[(M, M)]
}

/// The two-link arm on the wall, masses ±30 %, around the tool height 0.6.
fn wall_arm_box() -> ([Interval; 6], TransformedBox<2, 1>) {
    let parameters = ParameterBox::nominal(&WallArm::default())
        .with("m1", Interval::new(0.7, 1.3))
        .and_then(|masses| masses.with("m2", Interval::new(0.7, 1.3)))
        .expect("WallArm declares m1 and m2")
        .intervals();
    let motion = TransformedBox {
        x2: [Interval::new(0.4, 0.8)],
        x2_dot: [Interval::symmetric(0.5)],
        x2_ddot: [Interval::symmetric(1.0)],
        seed: Vector2::new(-0.3, 1.6),
        unmodelled: None,
    };
    (parameters, motion)
}

/// The three-link arm on its line, masses ±20 %, around the tool position 1.0.
fn planar_arm3_box() -> ([Interval; 9], TransformedBox<3, 1>) {
    let arm = PlanarArm3::default();
    let masses = |m: f64| Interval::new(0.8 * m, 1.2 * m);
    let parameters = ParameterBox::nominal(&arm)
        .with("m1", masses(arm.m1))
        .and_then(|b| b.with("m2", masses(arm.m2)))
        .and_then(|b| b.with("m3", masses(arm.m3)))
        .expect("PlanarArm3 declares m1, m2 and m3")
        .intervals();
    let motion = TransformedBox {
        x2: [Interval::new(0.9, 1.1)],
        x2_dot: [Interval::symmetric(0.5)],
        x2_ddot: [Interval::symmetric(1.0)],
        seed: Vector3::new(0.5, 1.2, -1.7),
        unmodelled: None,
    };
    (parameters, motion)
}

/// The largest `|W_eff|` over a 5-point grid of each dimension of the box.
fn grid_maximum<Pl, const N: usize, const M: usize, const K: usize>(
    parameters: &[Interval; K],
    motion: &TransformedBox<N, 1>,
) -> f64
where
    Pl: TransformedPlant<f64, N, M, 1> + Parameters<f64, K> + Default,
{
    let nominal = Pl::default();
    let all: Vec<Interval> =
        [&parameters[..], &motion.x2, &motion.x2_dot, &motion.x2_ddot].concat();
    let free: Vec<usize> = (0..all.len()).filter(|&d| all[d].hi > all[d].lo).collect();
    let count = 5usize;
    let mut largest: f64 = 0.0;
    for index in 0..count.pow(free.len() as u32) {
        let mut point: Vec<f64> = all.iter().map(|i| i.lo).collect();
        for (position, &d) in free.iter().enumerate() {
            point[d] = grid(all[d], (index / count.pow(position as u32)) % count, count);
        }
        let plant = Pl::with_parameters(core::array::from_fn(|k| point[k]));
        let w = w_effective(
            &nominal,
            &plant,
            &motion.seed,
            &Vector1::new(point[K]),
            &Vector1::new(point[K + 1]),
            &Vector1::new(point[K + 2]),
        );
        largest = largest.max(w.abs());
    }
    largest
}

#[test]
fn arm_upper_bounds_dominate_dense_grids() {
    // The arms settle slowly (the wall arm reaches a 10 % gap after 184,415 boxes, 26 s
    // in release); a budget that runs out must still give a bound above the grid.
    let settings = Certification {
        budget: 3_000,
        ..Certification::default()
    };
    let (parameters, motion) = wall_arm_box();
    let wall = certify_transformed(&WallArm::default(), &parameters, &motion, &settings)
        .expect("the wall arm's box is valid");
    let grid = grid_maximum::<WallArm, 2, 1, 6>(&parameters, &motion);
    assert!(
        wall.effective[0].upper >= grid,
        "{:?} below the grid's {grid}",
        wall.effective[0]
    );
    assert!(wall.effective[0].upper.is_finite() && wall.boxes <= 3_000);

    let (parameters, motion) = planar_arm3_box();
    let arm = certify_transformed(&PlanarArm3::default(), &parameters, &motion, &settings)
        .expect("the three-link arm's box is valid");
    let grid = grid_maximum::<PlanarArm3, 3, 2, 9>(&parameters, &motion);
    assert!(
        arm.effective[0].upper >= grid,
        "{:?} below the grid's {grid}",
        arm.effective[0]
    );
    assert!(arm.effective[0].upper.is_finite() && arm.boxes <= 3_000);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// On random sub-boxes of the paper's parameters and motions, and random bounds on
    /// the unmodelled forces, the certified upper bound is at least the sampling
    /// search's lower bound (which is attained at a point of the box).
    #[test]
    fn certified_upper_bounds_dominate_sampled_lower_bounds(
        lows in proptest::array::uniform3(0.1..1.0f64),
        widths in proptest::array::uniform3(0.0..1.0f64),
        x2 in -1.0..0.8f64,
        x2_dot in -1.0..0.8f64,
        x2_ddot in -1.0..0.8f64,
        width in 0.05..1.0f64,
        unmodelled in proptest::array::uniform2(0.0..2.0f64),
    ) {
        let parameters: [Interval; 3] = core::array::from_fn(|k| {
            // The nominal 1 must lie in the box.
            Interval::new(lows[k].min(1.0), (lows[k] + widths[k]).max(1.0))
        });
        let motion = TransformedBox {
            x2: [Interval::new(x2, x2 + width)],
            x2_dot: [Interval::new(x2_dot, x2_dot + width)],
            x2_ddot: [Interval::new(x2_ddot, x2_ddot + width)],
            seed: Vector2::new(0.0, 0.0),
            unmodelled: Some(unmodelled),
        };
        let nominal = PaperPlant::default();
        let certified = certify_transformed(&nominal, &parameters, &motion, &Certification::default()).unwrap();
        let sampled = transformed_bounds(&nominal, &parameters, &motion, &Default::default()).unwrap();
        for (c, s) in certified.least_squares.iter().chain(&certified.effective)
            .zip(sampled.least_squares.iter().chain(&sampled.effective))
        {
            prop_assert!(c.upper >= s.value, "certified {} below sampled {}", c.upper, s.value);
            prop_assert!(c.lower >= s.value * (1.0 - 1e-12));
        }
    }
}

/// Eq. (21) for the paper's plant on its manifold: `ΔM = diag(α − 1, β − 1)` peaks at 1,
/// `M` is constant so `Ṁ = 0` exactly, and `ΔH` must dominate the sampling search.
#[test]
fn nonsingular_bounds_hold_the_exact_and_the_sampled_values() {
    let unit = Interval::symmetric(1.0);
    let states = ManifoldBox {
        x2: [unit],
        x2_dot: [unit],
        seed: Vector2::new(0.0, 0.0),
    };
    let nominal = PaperPlant::default();
    let certified = certify_nonsingular_on_manifold(
        &nominal,
        &PAPER_PARAMETERS,
        &states,
        &Certification::default(),
    )
    .expect("the paper's box is valid");
    let sampled =
        nonsingular_bounds_on_manifold(&nominal, &PAPER_PARAMETERS, &states, &Default::default())
            .expect("the paper's box is valid");
    for i in 0..2 {
        for j in 0..2 {
            let exact = if i == j { 1.0 } else { 0.0 };
            let m = &certified.inertia[i][j];
            assert!(
                m.upper >= exact && m.upper <= exact + 0.01,
                "ΔM[{i}][{j}]: {m:?}"
            );
            assert_eq!(certified.inertia_rate[i][j].upper, 0.0);
        }
        let h = &certified.reduced_bias[i];
        assert!(h.upper >= sampled.reduced_bias[i].value, "ΔH[{i}]: {h:?}");
        assert!(h.settled && h.gap() <= 0.01, "ΔH[{i}]: {h:?}");
    }
    let base = NsVscGains {
        c: Vector2::new(5.0, 5.0),
        epsilon1: 0.01,
        epsilon2: 1.0,
        m_hat: Default::default(),
        n_hat: Default::default(),
        h_hat: Default::default(),
    };
    let gains = base
        .with_certified(&certified, 1.1)
        .expect("the bounds are finite");
    assert_eq!(gains.h_hat[1], 1.1 * certified.reduced_bias[1].upper);
}

/// Corollary 3 on the paper's box with `|F_eq,2| ≤ 1`: `W_eff = W₀ − G F_eq` with
/// `G = N⁰⁻¹ E2 Tᵀ = [2q2, 1] / (4q2² + 1)`, so `sup |W_eff| = sup [1 + (80t² + 4t + 1) /
/// (4t² + 1)]` over `t = |q2| ≤ 1`, which increases in `t`: 1 + 85/5 = 18 (derived by
/// hand, as 89/5 is without `F_eq`).
#[test]
fn an_unmodelled_force_bound_adds_its_exact_worst_case() {
    let motion = TransformedBox {
        unmodelled: Some([0.0, 1.0]),
        ..paper_box()
    };
    let bounds = certify_transformed(
        &PaperPlant::default(),
        &PAPER_PARAMETERS,
        &motion,
        &Certification::default(),
    )
    .expect("the paper's box is valid");
    let eff = &bounds.effective[0];
    assert!(eff.upper >= 18.0 && eff.settled, "{eff:?}");
    assert!((eff.lower - 18.0).abs() < 1e-9, "{eff:?}");
    assert_eq!(eff.at.f_eq[1].abs(), 1.0);
}

vsc::plant! {
    /// A plant whose `D = [J; ∂X2/∂q]` has a zero first pivot that CasADi cannot see:
    /// `∂φ/∂q1 = 2 sin q1 cos q1 − 2 cos q1 sin q1`, zero only after rounding. So
    /// the first Householder reflection of `T = D⁻¹` takes the sign of a value that
    /// is zero in exact arithmetic.
    pub struct HiddenZeroPivot {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { mass: 1.0 },
        inertia: [[mass, 0.0], [0.0, mass]],
        bias: [0.0, 0.0],
        constraint: [q2 + q1.sin().powi(2) + q1.cos().powi(2) - 1.0],
        tangent: [q1 + 0.5 * q2],
    }
}

/// Over a thin box, the interval `T` encloses the `f64` one and stays thin. An interval
/// `copysign(1, x)` over an `x` that holds zero is `[−1, 1]`, which made this `T`
/// unbounded or wide; the reflection's sign is a free choice (`Real::reflection_sign`).
#[test]
fn a_hidden_zero_pivot_leaves_the_interval_transform_thin() {
    let plant = HiddenZeroPivot::default();
    let over = <HiddenZeroPivot as vsc::OverScalar>::Over::<Interval>::with_parameters(
        plant.parameters().map(Interval::point),
    );
    for q in [Vector2::new(0.3, -0.2), Vector2::new(-1.1, 0.7)] {
        let exact = plant.transform(&q);
        let thin = over.transform(&q.map(|x| Interval::new(x - 1e-9, x + 1e-9)));
        for (e, t) in exact.iter().zip(thin.iter()) {
            assert!(t.contains(*e), "{t:?} does not hold T's entry {e}");
            assert!(t.hi - t.lo < 1e-6, "T's entry {e} enclosed only by {t:?}");
        }
    }
}

/// `x2d = 0.8 sin t`, pressing with 3 N: a reference whose position, rate and
/// acceleration are never at their extremes together.
struct Wave;

impl<R: Real> Trajectory<R, 1, 1> for Wave {
    fn sample(&self, t: R) -> ReferenceSample<R, 1, 1> {
        let amplitude = R::from_f64(0.8);
        ReferenceSample {
            position: Vector1::new(amplitude * t.sin()),
            velocity: Vector1::new(amplitude * t.cos()),
            acceleration: Vector1::new(-(amplitude * t.sin())),
            force: Vector1::new(R::from_f64(3.0)),
        }
    }
}

/// The tube about [`Wave`] over one period dominates a dense grid of its own states
/// (the closed form of `W_eff` at `x2 = x2d(t) + e`, `x2' = x2d'(t) + e'`,
/// `v = x2d''(t) − C e'`), within 1 %, and lies below what the box of the same reference
/// extremes already reaches: the box pairs every position with every rate and
/// acceleration, the tube only those of one instant.
#[test]
fn a_tube_holds_only_the_states_its_trajectory_passes_near() {
    let (error, velocity_error, c) = (Interval::symmetric(0.05), Interval::symmetric(0.1), 5.0);
    let tube = TrajectoryTube {
        trajectory: Wave,
        time: Interval::new(0.0, 2.0 * std::f64::consts::PI),
        error: [error],
        velocity_error: [velocity_error],
        c: [c],
        surface: Surface::Proportional,
        seed: Vector2::zeros(),
        unmodelled: None,
    };
    let amplitude = Interval::symmetric(0.8);
    let sliding = SlidingBox {
        reference: [amplitude],
        reference_velocity: [amplitude],
        reference_acceleration: [amplitude],
        error: [error],
        velocity_error: [velocity_error],
        c: [c],
        surface: Surface::Proportional,
        seed: Vector2::zeros(),
        unmodelled: None,
    };
    let settings = Certification::default();
    let plant = PaperPlant::default();
    let in_tube = certify_tube(&plant, &PAPER_PARAMETERS, &tube, &settings).expect("valid");
    let in_box = certify_sliding(&plant, &PAPER_PARAMETERS, &sliding, &settings).expect("valid");
    let (tube_w, box_w) = (in_tube.effective[0], in_box.effective[0]);
    assert!(tube_w.settled && tube_w.gap() <= 0.01, "{tube_w:?}");
    let mut largest: f64 = 0.0;
    for k in 0..2001 {
        let reference = Wave.sample(grid(tube.time, k, 2001));
        for i in 0..9 {
            let e = grid(error, i, 9);
            for j in 0..9 {
                let e_dot = grid(velocity_error, j, 9);
                let x = reference.position[0] + e;
                let w = reference.velocity[0] + e_dot;
                let v = reference.acceleration[0] - c * e_dot;
                for corner in 0..8 {
                    let theta = [0, 1, 2].map(|b| {
                        let p = PAPER_PARAMETERS[b];
                        if corner & (1 << b) == 0 { p.lo } else { p.hi }
                    });
                    largest = largest.max(paper_w_effective(theta, x, w, v).abs());
                }
            }
        }
    }
    assert!(largest <= tube_w.upper, "grid {largest} above {tube_w:?}");
    let at = &tube_w.at;
    let exact = paper_w_effective(at.parameters, at.x2[0], at.x2_dot[0], at.x2_ddot[0]);
    assert!(
        (exact.abs() - tube_w.lower).abs() < 1e-12,
        "{exact} at {tube_w:?}"
    );
    assert!(tube_w.upper < box_w.lower, "tube {tube_w:?}, box {box_w:?}");
}

/// With the true parameters at the nominal ones, `W` is zero everywhere: the bounds
/// cancel `M̄ − M̄⁰` and `F̄ − F̄⁰` (from the parameter slopes about the nominal point)
/// and certify 0 on the boxes the manifold can be enclosed on, where the natural
/// interval extension of the difference is never 0.
#[test]
fn no_parameter_error_certifies_a_zero_w() {
    fn zero_on<Pl, const N: usize, const M: usize, const K: usize>(
        plant: &Pl,
        motion: &TransformedBox<N, 1>,
        parameters: &[Interval; K],
    ) where
        Pl: TransformedPlant<f64, N, M, 1> + Parameters<f64, K> + vsc::OverScalar,
        Pl::Over<Interval>: TransformedPlant<Interval, N, M, 1> + Parameters<Interval, K>,
        Pl::Over<vsc::bounds::Dual<Interval>>: TransformedPlant<vsc::bounds::Dual<Interval>, N, M, 1>
            + Parameters<vsc::bounds::Dual<Interval>, K>,
        Pl::Over<vsc::bounds::Dual<vsc::bounds::Dual<Interval>>>: TransformedPlant<vsc::bounds::Dual<vsc::bounds::Dual<Interval>>, N, M, 1>
            + Parameters<vsc::bounds::Dual<vsc::bounds::Dual<Interval>>, K>,
    {
        let settings = Certification {
            budget: 200,
            ..Certification::default()
        };
        let bounds = certify_transformed(plant, parameters, motion, &settings).expect("valid");
        for w in bounds.least_squares.iter().chain(&bounds.effective) {
            assert_eq!((w.lower, w.upper), (0.0, 0.0), "{w:?}");
        }
        assert!(!bounds.budget_exhausted);
    }
    let (_, wall_motion) = wall_arm_box();
    let wall = WallArm::default();
    zero_on(&wall, &wall_motion, &wall.parameters().map(Interval::point));
    let (_, arm3_motion) = planar_arm3_box();
    let arm3 = PlanarArm3::default();
    zero_on(&arm3, &arm3_motion, &arm3.parameters().map(Interval::point));
}

/// `x2d` rises at 0.5 per second for one second and then rests, written with a
/// comparison on `t`. Over an interval of time that holds `t = 1` the comparison is
/// false at both ends (`t >= 1` is neither true nor false for such an interval), so the
/// interval evaluation takes the rising branch for all of it and misses the states at
/// rest.
struct BranchingRamp;

impl<R: Real> Trajectory<R, 1, 1> for BranchingRamp {
    fn sample(&self, t: R) -> ReferenceSample<R, 1, 1> {
        let half = R::from_f64(0.5);
        let (position, velocity) = if t >= R::from_f64(1.0) {
            (half, R::from_f64(0.0))
        } else {
            (half * t, half)
        };
        ReferenceSample {
            position: Vector1::new(position),
            velocity: Vector1::new(velocity),
            acceleration: Vector1::new(R::from_f64(0.0)),
            force: Vector1::new(R::from_f64(3.0)),
        }
    }
}

/// A trajectory that branches on `t` cannot be enclosed soundly; the certification
/// notices that a value it found (at rest, `|W_eff| = 20`) exceeds its upper bound
/// (of the rising branch, about 19) and refuses, instead of returning the bound.
#[test]
fn a_trajectory_that_branches_is_refused_not_trusted() {
    let tube = TrajectoryTube {
        trajectory: BranchingRamp,
        time: Interval::new(0.0, 1.0 + 1e-6),
        error: [Interval::symmetric(1e-3)],
        velocity_error: [Interval::new(-2.0, -1.0)],
        c: [5.0],
        surface: Surface::Proportional,
        seed: Vector2::zeros(),
        unmodelled: None,
    };
    let parameters = [
        Interval::point(1.0),
        Interval::point(1.0),
        Interval::new(1.0, 2.0),
    ];
    let refused = certify_tube(
        &PaperPlant::default(),
        &parameters,
        &tube,
        &Certification::default(),
    );
    match refused {
        Err(BoundsError::Unsound {
            index,
            found,
            upper,
        }) => {
            assert_eq!(index, 1, "W_eff");
            assert!(found > upper, "{found} <= {upper}");
        }
        other => panic!("an unsound trajectory gave {other:?}"),
    }
}
