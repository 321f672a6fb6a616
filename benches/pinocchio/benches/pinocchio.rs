//! The Rust `vsc::plant!` generates (`f64`) beside what a Pinocchio 4.1.0 user computes
//! for the same outputs (C++, header-only templates, `-O3 -DNDEBUG`, called through
//! FFI), side by side in one run, one criterion group per plant and quantity:
//!
//! - `<plant>/M`: `generated` `inertia` against `pinocchio_crba` (`crba`);
//! - `<plant>/F`: `generated` `bias` against `pinocchio_nle` (`nonLinearEffects`);
//! - `<plant>/lambda`: `generated` `contact_force` against three ways to λ:
//!   `pinocchio_llt` (crba, nonLinearEffects, forwardKinematics at q'' = 0, the frame
//!   Jacobian and drift, Schur complement with Eigen's LLT), `pinocchio_fd` (the
//!   kinematics and Jacobians, then `forwardDynamics(q, v, u, J, γ)`) and
//!   `pinocchio_sparse` (crba, nonLinearEffects, the kinematics, then
//!   `forwardDynamics(u, J, γ)` on Pinocchio's tree-sparse factorization of M);
//! - `<plant>/dynamics`: the generated laws `ns_vsc`, `t_vsc`, `ctc` beside Pinocchio's
//!   `aba` (unconstrained forward dynamics), what a controller costs against one
//!   forward dynamics step.
//!
//! ```text
//! cargo bench --manifest-path benches/pinocchio/Cargo.toml -- --measurement-time 3
//! python3 benches/pinocchio/table.py
//! ```
//!
//! The plants: `PlanarArm3` of tests/common/plants.rs (point masses, hand-written M
//! and F; Pinocchio's model is built in C++ from its parameters) and the URDF arms
//! `planar3`, `spatial3`, `arm6` (full link inertias; Pinocchio's model is the one its
//! URDF parser makes, `model.py`). Before timing, at the state timed, each plant's M,
//! F, J, J'q' and λ of Pinocchio (every route) must agree with the generated ones to
//! 1e-9 relative, and ABA's q'' must solve M q'' = u − F; a mismatch panics.

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use vsc::nalgebra::{SMatrix, SVector};
use vsc::{Plant, TransformedPlant};
use vsc_bench_pinocchio::{Output, Pinocchio, Robot, Row};

#[allow(dead_code, reason = "the plants are shared with the tests")]
#[path = "../../../tests/common/plants.rs"]
mod plants;

#[allow(dead_code, reason = "shared with benches/laws.rs, which times more")]
#[path = "../../cases/mod.rs"]
mod cases;

use cases::{Case, Kernel, Laws};

vsc::plant! {
    /// The planar 3-link arm of tests/urdf/planar3.urdf, its tool held at a height with
    /// a fixed orientation (the constraint of tests/urdf.rs), free along x.
    pub struct Planar3 {
        urdf: "../../tests/urdf/planar3.urdf",
        constraint: [tool.z + 0.5, tool.r02],
        tangent: [tool.x],
    }
}

vsc::plant! {
    /// The spatial 3-joint tree of tests/urdf/spatial3.urdf, its tool on the plane
    /// x = 0.3 (tests/urdf.rs), free in y and z.
    pub struct Spatial3 {
        urdf: "../../tests/urdf/spatial3.urdf",
        constraint: [tool.x - 0.3],
        tangent: [tool.y, tool.z],
    }
}

vsc::plant! {
    /// The 6-joint arm of tests/urdf/arm6.urdf, its tool on the table z = 0.3 pointing
    /// straight down, free in x, y and heading (examples/urdf_arm.rs).
    pub struct Arm6 {
        urdf: "../../tests/urdf/arm6.urdf",
        constraint: [tool.z - 0.3, tool.r02, tool.r12],
        tangent: [tool.x, tool.y, tool.r10],
    }
}

/// The agreement asked of Pinocchio and the generated code before timing.
const REL: f64 = 1e-9;

/// `q` moved onto φ(q) = 0 by Newton's method with the minimum-norm step.
fn on_manifold<P, const N: usize, const M: usize>(plant: &P, start: [f64; N]) -> [f64; N]
where
    P: Plant<f64, N, M>,
{
    let mut q = SVector::<f64, N>::from(start);
    for _ in 0..50 {
        let (phi, j) = (plant.constraint(&q), plant.jacobian(&q));
        let jjt: SMatrix<f64, M, M> = j * j.transpose();
        let step = j.transpose() * jjt.try_inverse().expect("J has full row rank") * phi;
        q -= step;
        if step.amax() < 1e-15 {
            break;
        }
    }
    assert!(
        plant.constraint(&q).amax() < 1e-12,
        "Newton's method did not reach the manifold"
    );
    q.into()
}

/// Pinocchio's results at the case's state against the generated ones.
fn check<P, const N: usize, const M: usize, const K: usize>(
    name: &str,
    plant: &P,
    x: &Case<f64, N, M, K>,
    pinocchio: &mut Pinocchio,
) where
    P: Plant<f64, N, M>,
{
    let close = |got: Vec<f64>, want: &[f64], what: &str| {
        cases::assert_close(&got, want, REL, &format!("{name}: Pinocchio's {what}"));
    };
    pinocchio.crba();
    let m = plant.inertia(&x.q);
    close(pinocchio.get(Output::Inertia), m.as_slice(), "M (crba)");
    pinocchio.nle();
    let f = plant.bias(&x.q, &x.qd);
    close(
        pinocchio.get(Output::Bias),
        f.as_slice(),
        "F (nonLinearEffects)",
    );
    let lambda = plant.contact_force(&x.q, &x.qd, &x.u);
    for (route, output, what) in [
        (
            Pinocchio::lambda as fn(&mut Pinocchio),
            Output::Lambda,
            "λ (LLT)",
        ),
        (
            Pinocchio::lambda_forward_dynamics,
            Output::LambdaForwardDynamics,
            "λ (forwardDynamics)",
        ),
        (
            Pinocchio::lambda_sparse,
            Output::LambdaSparse,
            "λ (sparse forwardDynamics)",
        ),
    ] {
        route(pinocchio);
        close(
            pinocchio.get(Output::Jacobian),
            plant.jacobian(&x.q).as_slice(),
            &format!("J of {what}"),
        );
        close(
            pinocchio.get(Output::Drift),
            plant.jacobian_dot_qdot(&x.q, &x.qd).as_slice(),
            &format!("J'q' of {what}"),
        );
        close(pinocchio.get(output), lambda.as_slice(), what);
    }
    // ABA's q'' solves M q'' = u − F with the generated M and F.
    pinocchio.aba();
    let qdd = SVector::<f64, N>::from_column_slice(&pinocchio.get(Output::Acceleration));
    cases::assert_close(
        (m * qdd).as_slice(),
        (x.u - f).as_slice(),
        REL,
        &format!("{name}: M q'' of Pinocchio's aba against u − F"),
    );
}

/// Times `f` on the plant and case behind one `black_box` per call.
fn generated<P, T, const N: usize, const M: usize, const K: usize>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    plant: &P,
    x: &Case<f64, N, M, K>,
    f: impl Fn(&P, &Case<f64, N, M, K>) -> T,
) {
    group.bench_function("generated", |b| {
        b.iter(|| {
            let (p, x) = black_box((plant, x));
            f(p, x)
        })
    });
}

/// Every group of one plant: generated Rust and Pinocchio side by side.
fn plant<P, const N: usize, const M: usize, const K: usize>(
    c: &mut Criterion,
    name: &str,
    (plant, case): (P, Case<f64, N, M, K>),
    mut pinocchio: Pinocchio,
) where
    P: Laws<f64, N, M, K> + Plant<f64, N, M>,
{
    pinocchio.set_state(case.q.as_slice(), case.qd.as_slice(), case.u.as_slice());
    check(name, &plant, &case, &mut pinocchio);
    let pin = &mut pinocchio;

    let mut group = c.benchmark_group(format!("{name}/M"));
    generated(&mut group, &plant, &case, |p, x| p.inertia(&x.q));
    group.bench_function("pinocchio_crba", |b| b.iter(|| black_box(&mut *pin).crba()));
    group.finish();

    let mut group = c.benchmark_group(format!("{name}/F"));
    generated(&mut group, &plant, &case, |p, x| p.bias(&x.q, &x.qd));
    group.bench_function("pinocchio_nle", |b| b.iter(|| black_box(&mut *pin).nle()));
    group.finish();

    let mut group = c.benchmark_group(format!("{name}/lambda"));
    generated(&mut group, &plant, &case, |p, x| {
        p.contact_force(&x.q, &x.qd, &x.u)
    });
    group.bench_function("pinocchio_llt", |b| {
        b.iter(|| black_box(&mut *pin).lambda())
    });
    group.bench_function("pinocchio_fd", |b| {
        b.iter(|| black_box(&mut *pin).lambda_forward_dynamics())
    });
    group.bench_function("pinocchio_sparse", |b| {
        b.iter(|| black_box(&mut *pin).lambda_sparse())
    });
    group.finish();

    let mut group = c.benchmark_group(format!("{name}/dynamics"));
    for kernel in [Kernel::NsVsc, Kernel::TVsc, Kernel::Ctc] {
        cases::bench(&mut group, kernel.name(), kernel, &plant, &case);
    }
    group.bench_function("pinocchio_aba", |b| b.iter(|| black_box(&mut *pin).aba()));
    group.finish();
}

/// A URDF plant at the point of the manifold nearest `start` (by Newton's method),
/// moving with free-coordinate velocity `speed`.
fn urdf_case<P, const N: usize, const M: usize, const K: usize>(
    start: [f64; N],
    speed: [f64; K],
) -> (P, Case<f64, N, M, K>)
where
    P: TransformedPlant<f64, N, M, K> + Default,
{
    let plant = P::default();
    let q = on_manifold(&plant, start);
    let case = Case::new(&plant, q, speed);
    (plant, case)
}

fn benches(c: &mut Criterion) {
    let arm = cases::planar_arm3();
    let p = &arm.0;
    let robot = Robot::PlanarChain {
        masses: vec![p.m1, p.m2, p.m3],
        lengths: vec![p.l1, p.l2, p.l3],
        gravity: p.g,
    };
    // φ = (y of the end, q1 + q2 + q3 − θ): the tool's height and its angle about z.
    let rows = [Row::Position(1), Row::Angle(2)];
    plant(c, "PlanarArm3", arm, Pinocchio::new(robot, &rows));

    let rows = [Row::Position(2), Row::Rotation(0, 2)];
    plant(
        c,
        "Planar3",
        urdf_case::<Planar3, 3, 2, 1>([0.3, 0.8, -1.1], [0.3]),
        Pinocchio::new(Robot::Planar3, &rows),
    );

    let rows = [Row::Position(0)];
    plant(
        c,
        "Spatial3",
        urdf_case::<Spatial3, 3, 1, 2>([0.2, 0.3, 0.1], [0.3, -0.2]),
        Pinocchio::new(Robot::Spatial3, &rows),
    );

    let rows = [Row::Position(2), Row::Rotation(0, 2), Row::Rotation(1, 2)];
    plant(
        c,
        "Arm6",
        urdf_case::<Arm6, 6, 3, 3>([0.0, 0.7076, 0.3178, 0.0, 0.5454, 0.0], [0.3, -0.2, 0.1]),
        Pinocchio::new(Robot::Arm6, &rows),
    );
}

/// λ of the planar n-link chain (`vsc_codegen::chain::planar_chain(n)`, point masses,
/// its end on the line y = h), generated and by each Pinocchio route: where the O(n)
/// algorithms catch up with the expanded code.
/// `p` are the chain's parameters (m1 … mn, l1 … ln, g, h).
fn chain<P, const N: usize, const K: usize>(c: &mut Criterion, plant: P, p: &[f64])
where
    P: TransformedPlant<f64, N, 1, K>,
{
    // The state of benches/scaling (a gentle arc, well in front of the base), moved
    // onto the line.
    let start = std::array::from_fn(|i| {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        0.3 * sign / (1.0 + i as f64) + 0.1
    });
    let q = on_manifold(&plant, start);
    let case = Case::<f64, N, 1, K>::new(&plant, q, [0.2; K]);
    let robot = Robot::PlanarChain {
        masses: p[..N].to_vec(),
        lengths: p[N..2 * N].to_vec(),
        gravity: p[2 * N],
    };
    let mut pinocchio = Pinocchio::new(robot, &[Row::Position(1)]);
    pinocchio.set_state(case.q.as_slice(), case.qd.as_slice(), case.u.as_slice());
    let name = format!("PlanarChain{N}");
    check(&name, &plant, &case, &mut pinocchio);
    let pin = &mut pinocchio;
    let mut group = c.benchmark_group(format!("{name}/lambda"));
    generated(&mut group, &plant, &case, |p, x| {
        p.contact_force(&x.q, &x.qd, &x.u)
    });
    group.bench_function("pinocchio_llt", |b| {
        b.iter(|| black_box(&mut *pin).lambda())
    });
    group.bench_function("pinocchio_fd", |b| {
        b.iter(|| black_box(&mut *pin).lambda_forward_dynamics())
    });
    group.bench_function("pinocchio_sparse", |b| {
        b.iter(|| black_box(&mut *pin).lambda_sparse())
    });
    group.finish();
}

fn chains(c: &mut Criterion) {
    macro_rules! time {
        ($chain:ident, $n:literal, $k:literal) => {
            let plant = vsc_bench_pinocchio::chains::$chain::<f64>::default();
            let p = vsc::Parameters::parameters(&plant);
            chain::<_, $n, $k>(c, plant, &p);
        };
    }
    vsc_bench_pinocchio::for_each_chain!(time);
}

criterion_group! {
    name = pinocchio;
    config = cases::config();
    targets = benches, chains
}
criterion_main!(pinocchio);
