//! What the benchmarks time, shared by `benches/laws.rs` and `benches/casadi-c`: a
//! state on the constraint manifold of each plant of `tests/common/plants.rs` (at the
//! nominal parameters), the law inputs around it, and the six kernels as calls of the
//! generated methods.
//!
//! The including crate declares `mod plants` (the plants of `tests/common/plants.rs`)
//! at its root.

use std::fmt;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion};
use vsc::nalgebra::{SMatrix, SVector};
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, Real, ReferenceSample, Surface, TVsc, TVscGains,
    TransformedPlant,
};

use crate::plants::{PaperPlant, PlanarArm3, WallArm};

/// The functions timed: the three laws and the heaviest model kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Theorem 1, `u = K⁺ R`.
    NsVsc,
    /// Theorem 2 / Corollary 3.
    TVsc,
    /// Computed torque, eq. (59).
    Ctc,
    /// λ of eq. (5).
    ContactForce,
    /// K⁺ of eq. (32).
    ProjectorPinv,
    /// F̄ of eq. (12).
    TransformedBias,
}

impl Kernel {
    /// Every kernel, in the order of the tables.
    pub const ALL: [Kernel; 6] = [
        Kernel::NsVsc,
        Kernel::TVsc,
        Kernel::Ctc,
        Kernel::ContactForce,
        Kernel::ProjectorPinv,
        Kernel::TransformedBias,
    ];

    /// The method's (and the CasADi function's) name.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::NsVsc => "ns_vsc",
            Kernel::TVsc => "t_vsc",
            Kernel::Ctc => "ctc",
            Kernel::ContactForce => "contact_force",
            Kernel::ProjectorPinv => "projector_pinv",
            Kernel::TransformedBias => "transformed_bias",
        }
    }
}

impl fmt::Display for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything the kernels take besides the plant, for `N` coordinates, `M`
/// constraints and `K = N − M` free coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Case<R: Real, const N: usize, const M: usize, const K: usize> {
    /// Coordinates, on the manifold φ(q) = 0.
    pub q: SVector<R, N>,
    /// Velocities, tangent to it (J q' = 0).
    pub qd: SVector<R, N>,
    /// A control input (for `contact_force`).
    pub u: SVector<R, N>,
    /// A measured contact force.
    pub lambda: SVector<R, M>,
    /// Joint reference of `ns_vsc`, a little off the state.
    pub joint: ReferenceSample<R, N, M>,
    /// Free-coordinate reference of `t_vsc` and `ctc`, a little off the state.
    pub free: ReferenceSample<R, K, M>,
    /// ∫(x2 − x2d) dt.
    pub integral: SVector<R, K>,
    /// Theorem 1 gains.
    pub ns_vsc: NsVscGains<R, N>,
    /// Theorem 2 gains (the paper's Example where it applies).
    pub t_vsc: TVscGains<R, M, K>,
    /// Computed torque gains (the paper's Example where it applies).
    pub ctc: CtcGains<R, M, K>,
}

impl<const N: usize, const M: usize, const K: usize> Case<f64, N, M, K> {
    /// A case at `q` (which must satisfy φ(q) = 0) moving with free-coordinate velocity
    /// `x2'` = `speed`: q' = T E2ᵀ x2', so J q' = 0 (J T = E1).
    pub fn new<P>(plant: &P, q: [f64; N], speed: [f64; K]) -> Self
    where
        P: TransformedPlant<f64, N, M, K>,
    {
        let q = SVector::from(q);
        let t = plant.transform(&q);
        let qd = SVector::<f64, N>::from_fn(|i, _| (0..K).map(|j| t[(i, M + j)] * speed[j]).sum());
        let (x2, dx2) = plant.chart(&q, &qd);
        let diagonal =
            |value: f64| SMatrix::<f64, M, M>::from_fn(|i, j| if i == j { value } else { 0.0 });
        Self {
            q,
            qd,
            u: SVector::from_fn(|i, _| 1.0 + 0.5 * i as f64),
            lambda: SVector::from_element(2.5),
            joint: ReferenceSample {
                position: q.map(|x| x - 0.02),
                velocity: qd.map(|x| x + 0.05),
                acceleration: SVector::from_element(0.3),
                force: SVector::from_element(3.0),
            },
            free: ReferenceSample {
                position: x2.map(|x| x - 0.02),
                velocity: dx2.map(|x| x + 0.05),
                acceleration: SVector::from_element(0.3),
                force: SVector::from_element(3.0),
            },
            integral: SVector::from_element(0.01),
            ns_vsc: NsVscGains {
                c: SVector::from_element(5.0),
                epsilon1: 0.01,
                epsilon2: 1.0,
                m_hat: SMatrix::from_element(0.5),
                n_hat: SMatrix::from_element(1.0),
                h_hat: SVector::from_element(2.0),
            },
            t_vsc: TVscGains {
                c: SVector::from_element(5.0),
                epsilon1: 0.01,
                epsilon2: 1.0,
                w_hat: SVector::from_element(16.0),
                g_f: diagonal(100.0),
                surface: Surface::Proportional,
            },
            ctc: CtcGains {
                g_v: SVector::from_element(8.0),
                g_d: SVector::from_element(32.0),
                g_f: diagonal(100.0),
            },
        }
    }

    /// The same case rounded to `f32`.
    pub fn to_f32(self) -> Case<f32, N, M, K> {
        fn v<const L: usize>(x: &SVector<f64, L>) -> SVector<f32, L> {
            x.map(|x| x as f32)
        }
        fn reference<const L: usize, const M: usize>(
            r: &ReferenceSample<f64, L, M>,
        ) -> ReferenceSample<f32, L, M> {
            ReferenceSample {
                position: v(&r.position),
                velocity: v(&r.velocity),
                acceleration: v(&r.acceleration),
                force: v(&r.force),
            }
        }
        let (ns, t, ctc) = (&self.ns_vsc, &self.t_vsc, &self.ctc);
        Case {
            q: v(&self.q),
            qd: v(&self.qd),
            u: v(&self.u),
            lambda: v(&self.lambda),
            joint: reference(&self.joint),
            free: reference(&self.free),
            integral: v(&self.integral),
            ns_vsc: NsVscGains {
                c: v(&ns.c),
                epsilon1: ns.epsilon1 as f32,
                epsilon2: ns.epsilon2 as f32,
                m_hat: ns.m_hat.map(|x| x as f32),
                n_hat: ns.n_hat.map(|x| x as f32),
                h_hat: v(&ns.h_hat),
            },
            t_vsc: TVscGains {
                c: v(&t.c),
                epsilon1: t.epsilon1 as f32,
                epsilon2: t.epsilon2 as f32,
                w_hat: v(&t.w_hat),
                g_f: t.g_f.map(|x| x as f32),
                surface: t.surface,
            },
            ctc: CtcGains {
                g_v: v(&ctc.g_v),
                g_d: v(&ctc.g_d),
                g_f: ctc.g_f.map(|x| x as f32),
            },
        }
    }
}

/// The paper's plant at q2 = −0.5 (q1 = q2²), x2' = q2' = 0.5.
pub fn paper_plant() -> (PaperPlant, Case<f64, 2, 1, 1>) {
    let plant = PaperPlant::<f64>::default();
    let q2: f64 = -0.5;
    (plant, Case::new(&plant, [q2 * q2, q2], [0.5]))
}

/// The wall arm with its end-effector at height 0.4 on the wall x = d, elbow bent
/// (q2 ≈ 1.77), moving up at 0.3.
pub fn wall_arm() -> (WallArm, Case<f64, 2, 1, 1>) {
    let plant = WallArm::<f64>::default();
    let (l1, l2, d, y) = (plant.l1, plant.l2, plant.d, 0.4_f64);
    let q2 = ((d * d + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).acos();
    let q1 = y.atan2(d) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    (plant, Case::new(&plant, [q1, q2], [0.3]))
}

/// The three-link arm with its end-effector at x = 1.1 on the line y = h, orientation
/// θ, elbow bent (q2 ≈ 1.7), moving along the line at 0.3.
pub fn planar_arm3() -> (PlanarArm3, Case<f64, 3, 2, 1>) {
    let plant = PlanarArm3::<f64>::default();
    let (l1, l2, l3, h, theta) = (plant.l1, plant.l2, plant.l3, plant.h, plant.theta);
    let (wx, wy) = (1.1 - l3 * theta.cos(), h - l3 * theta.sin());
    let q2 = ((wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).acos();
    let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    (plant, Case::new(&plant, [q1, q2, theta - q1 - q2], [0.3]))
}

/// The three laws and the model: what every kernel needs of a plant.
pub trait Laws<R: Real, const N: usize, const M: usize, const K: usize>:
    NsVsc<R, N, M> + TVsc<R, N, M, K> + Ctc<R, N, M, K>
{
}

impl<T, R: Real, const N: usize, const M: usize, const K: usize> Laws<R, N, M, K> for T where
    T: NsVsc<R, N, M> + TVsc<R, N, M, K> + Ctc<R, N, M, K>
{
}

/// The kernel's result, dense and column-major, as `f64`.
pub fn evaluate<R, P, const N: usize, const M: usize, const K: usize>(
    kernel: Kernel,
    plant: &P,
    x: &Case<R, N, M, K>,
) -> Vec<f64>
where
    R: Real,
    P: Laws<R, N, M, K>,
{
    let flat = |s: &[R]| s.iter().map(|r| r.to_f64()).collect();
    match kernel {
        Kernel::NsVsc => flat(plant.ns_vsc(&x.q, &x.qd, &x.joint, &x.ns_vsc).as_slice()),
        Kernel::TVsc => flat(
            plant
                .t_vsc(&x.q, &x.qd, &x.lambda, &x.free, &x.integral, &x.t_vsc)
                .as_slice(),
        ),
        Kernel::Ctc => flat(
            plant
                .ctc(&x.q, &x.qd, &x.lambda, &x.free, &x.ctc)
                .as_slice(),
        ),
        Kernel::ContactForce => flat(plant.contact_force(&x.q, &x.qd, &x.u).as_slice()),
        Kernel::ProjectorPinv => flat(plant.projector_pinv(&x.q).as_slice()),
        Kernel::TransformedBias => flat(plant.transformed_bias(&x.q, &x.qd).as_slice()),
    }
}

/// `$time!(call)`, with `call` the expression that calls `$kernel` on `$plant` with the
/// inputs of case `$x`, for a macro `$time` of the caller that times an expression.
/// Outside this module, include it with `#[macro_use]`.
///
/// One `black_box` per call on the plant and the inputs together: the compiler must
/// then reload every input from memory it knows nothing about, so nothing is hoisted
/// out of a timed loop, at the cost of one store and load (a `black_box` per argument
/// would add a store-to-load round trip each, several ns on the smallest kernels).
macro_rules! on_kernel {
    ($kernel:expr, $plant:expr, $x:expr, $time:ident) => {{
        use ::std::hint::black_box;
        match $kernel {
            $crate::cases::Kernel::NsVsc => $time!({
                let (p, x) = black_box(($plant, $x));
                p.ns_vsc(&x.q, &x.qd, &x.joint, &x.ns_vsc)
            }),
            $crate::cases::Kernel::TVsc => $time!({
                let (p, x) = black_box(($plant, $x));
                p.t_vsc(&x.q, &x.qd, &x.lambda, &x.free, &x.integral, &x.t_vsc)
            }),
            $crate::cases::Kernel::Ctc => $time!({
                let (p, x) = black_box(($plant, $x));
                p.ctc(&x.q, &x.qd, &x.lambda, &x.free, &x.ctc)
            }),
            $crate::cases::Kernel::ContactForce => $time!({
                let (p, x) = black_box(($plant, $x));
                p.contact_force(&x.q, &x.qd, &x.u)
            }),
            $crate::cases::Kernel::ProjectorPinv => $time!({
                let (p, x) = black_box(($plant, $x));
                p.projector_pinv(&x.q)
            }),
            $crate::cases::Kernel::TransformedBias => $time!({
                let (p, x) = black_box(($plant, $x));
                p.transformed_bias(&x.q, &x.qd)
            }),
        }
    }};
}
/// How the timed loop calls the generated method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Calling {
    /// Directly, so that it is inlined into the loop as into a user's controller.
    Inlined,
    /// Through a function that is never inlined, as a C function is called.
    Outlined,
}

/// `f()` behind a call the optimizer may not inline.
#[inline(never)]
fn outlined<T>(f: impl FnOnce() -> T) -> T {
    f()
}

/// Times one call of `kernel` on `plant` as benchmark `id` of `group`. The plant and
/// the inputs pass through `black_box` on every call, so nothing is computed once and
/// hoisted out of the loop; criterion black-boxes the result.
pub fn bench<R, P, const N: usize, const M: usize, const K: usize>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    kernel: Kernel,
    plant: &P,
    x: &Case<R, N, M, K>,
) where
    R: Real,
    P: Laws<R, N, M, K>,
{
    bench_calling(group, id, kernel, plant, x, Calling::Inlined);
}

/// [`bench`], calling the method as `calling` says.
pub fn bench_calling<R, P, const N: usize, const M: usize, const K: usize>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    kernel: Kernel,
    plant: &P,
    x: &Case<R, N, M, K>,
    calling: Calling,
) where
    R: Real,
    P: Laws<R, N, M, K>,
{
    macro_rules! time {
        ($call:expr) => {
            match calling {
                Calling::Inlined => group.bench_function(id, |b| b.iter(|| $call)),
                Calling::Outlined => group.bench_function(id, |b| b.iter(|| outlined(|| $call))),
            }
        };
    }
    on_kernel!(kernel, plant, x, time);
}

/// Panics unless `got` and `want` agree to `rel` relative to the larger magnitude
/// (and 1).
pub fn assert_close(got: &[f64], want: &[f64], rel: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    let scale = want.iter().chain(got).fold(1.0_f64, |s, x| s.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rel * scale,
            "{what}: entry {i} is {g}, expected {w} (relative tolerance {rel})"
        );
    }
}

/// Criterion's settings for every benchmark of vsc: modest times, as the machine has
/// two cores and is often busy compiling.
pub fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2))
        .configure_from_args()
}
