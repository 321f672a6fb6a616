//! Tests of the bounds against closed forms worked out by hand for the paper's plant
//! and a two-link arm, each brute-forced on a fine grid.

use nalgebra::{SMatrix, SVector, Vector2};

use super::*;
use crate::reference::Reference;
use crate::{DynamicsReader, ModelScalar, RawMatrices, RawModel, RawTangent};

// ---------------------------------------------------------------------------------
// The plants: raw models behind the numeric reference, with parameters.
// ---------------------------------------------------------------------------------

/// A plant made of its declared expressions: [`Plant`] and [`TransformedPlant`] are
/// those of the numeric reference, [`Parameters`] is written per plant.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Declared<Raw>(Raw);

impl<Raw: RawModel<N, M>, const N: usize, const M: usize> Plant<f64, N, M> for Declared<Raw> {
    fn inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Reference(&self.0).inertia(q)
    }
    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        Reference(&self.0).bias(q, qd)
    }
    fn constraint(&self, q: &SVector<f64, N>) -> SVector<f64, M> {
        Reference(&self.0).constraint(q)
    }
    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        Reference(&self.0).jacobian(q)
    }
    fn jacobian_dot_qdot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, M> {
        Reference(&self.0).jacobian_dot_qdot(q, qd)
    }
    fn contact_force(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        Reference(&self.0).contact_force(q, qd, u)
    }
    fn projector(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Reference(&self.0).projector(q)
    }
    fn projector_pinv(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Reference(&self.0).projector_pinv(q)
    }
    fn reduced_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        Reference(&self.0).reduced_bias(q, qd)
    }
}

impl<Raw: RawTangent<N, M, P>, const N: usize, const M: usize, const P: usize>
    TransformedPlant<f64, N, M, P> for Declared<Raw>
{
    fn chart(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SVector<f64, P>, SVector<f64, P>) {
        Reference(&self.0).chart(q, qd)
    }
    fn transform(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Reference(&self.0).transform(q)
    }
    fn transformed_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Reference(&self.0).transformed_inertia(q)
    }
    fn transformed_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        Reference(&self.0).transformed_bias(q, qd)
    }
}

/// The paper's Example, eq. (52)-(54): `M = diag(α, β)`,
/// `F = [10 q1 q2, −80 γ q2² q2']`, `φ = q1 − q2²`, `X2 = q2`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PaperRaw {
    alpha: f64,
    beta: f64,
    gamma: f64,
}

type Paper = Declared<PaperRaw>;

/// The nominal plant of the Example, `α = β = γ = 1`.
const NOMINAL: Paper = Declared(PaperRaw {
    alpha: 1.0,
    beta: 1.0,
    gamma: 1.0,
});

impl RawMatrices<2> for PaperRaw {
    fn raw_inertia<S: ModelScalar>(&self, _q: [S; 2]) -> [[S; 2]; 2] {
        let zero = S::from_f64(0.0);
        [
            [S::from_f64(self.alpha), zero],
            [zero, S::from_f64(self.beta)],
        ]
    }
    fn raw_bias<S: ModelScalar>(&self, q: [S; 2], qd: [S; 2]) -> [S; 2] {
        [
            S::from_f64(10.0) * q[0] * q[1],
            -S::from_f64(80.0 * self.gamma) * q[1].powi(2) * qd[1],
        ]
    }
}

impl RawModel<2, 1> for PaperRaw {
    fn raw_constraint<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        [q[0] - q[1].powi(2)]
    }
    fn read_dynamics<D: DynamicsReader<2>>(&self, reader: D) -> D::Output {
        reader.matrices(self)
    }
}

impl RawTangent<2, 1, 1> for PaperRaw {
    fn raw_tangent<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        [q[1]]
    }
}

impl Parameters<f64, 3> for Paper {
    const NAMES: [&'static str; 3] = ["alpha", "beta", "gamma"];
    fn parameters(&self) -> [f64; 3] {
        [self.0.alpha, self.0.beta, self.0.gamma]
    }
    fn with_parameters([alpha, beta, gamma]: [f64; 3]) -> Self {
        Declared(PaperRaw { alpha, beta, gamma })
    }
}

/// The planar two-link arm of `tests/common/plants.rs` (`WallArm`): point masses `m1`,
/// `m2` at the ends of links `l1`, `l2`, gravity `g`, the end effector on the wall
/// `x = d`, free coordinate its height.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WallArmRaw {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
    d: f64,
}

type WallArm = Declared<WallArmRaw>;

const WALL_ARM: WallArm = Declared(WallArmRaw {
    m1: 1.0,
    m2: 1.0,
    l1: 1.0,
    l2: 1.0,
    g: 9.81,
    d: 1.2,
});

impl RawMatrices<2> for WallArmRaw {
    fn raw_inertia<S: ModelScalar>(&self, q: [S; 2]) -> [[S; 2]; 2] {
        let c = |x: f64| S::from_f64(x);
        let (m1, m2, l1, l2) = (self.m1, self.m2, self.l1, self.l2);
        let m12 = c(l2 * m2) * (c(l1) * q[1].cos() + c(l2));
        [
            [
                c((m1 + m2) * l1 * l1 + m2 * l2 * l2) + c(2.0 * l1 * l2 * m2) * q[1].cos(),
                m12,
            ],
            [m12, c(m2 * l2 * l2)],
        ]
    }
    fn raw_bias<S: ModelScalar>(&self, q: [S; 2], qd: [S; 2]) -> [S; 2] {
        let c = |x: f64| S::from_f64(x);
        let (m1, m2, l1, l2, g) = (self.m1, self.m2, self.l1, self.l2, self.g);
        [
            c(-2.0 * l1 * l2 * m2) * qd[0] * qd[1] * q[1].sin()
                - c(l1 * l2 * m2) * qd[1].powi(2) * q[1].sin()
                + c(g * l1 * (m1 + m2)) * q[0].cos()
                + c(g * l2 * m2) * (q[0] + q[1]).cos(),
            c(l2 * m2) * (c(l1) * qd[0].powi(2) * q[1].sin() + c(g) * (q[0] + q[1]).cos()),
        ]
    }
}

impl RawModel<2, 1> for WallArmRaw {
    fn raw_constraint<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        let c = |x: f64| S::from_f64(x);
        [c(self.l1) * q[0].cos() + c(self.l2) * (q[0] + q[1]).cos() - c(self.d)]
    }
    fn read_dynamics<D: DynamicsReader<2>>(&self, reader: D) -> D::Output {
        reader.matrices(self)
    }
}

impl RawTangent<2, 1, 1> for WallArmRaw {
    fn raw_tangent<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
        let c = |x: f64| S::from_f64(x);
        [c(self.l1) * q[0].sin() + c(self.l2) * (q[0] + q[1]).sin()]
    }
}

impl Parameters<f64, 6> for WallArm {
    const NAMES: [&'static str; 6] = ["m1", "m2", "l1", "l2", "g", "d"];
    fn parameters(&self) -> [f64; 6] {
        let p = self.0;
        [p.m1, p.m2, p.l1, p.l2, p.g, p.d]
    }
    fn with_parameters([m1, m2, l1, l2, g, d]: [f64; 6]) -> Self {
        Declared(WallArmRaw {
            m1,
            m2,
            l1,
            l2,
            g,
            d,
        })
    }
}

// ---------------------------------------------------------------------------------
// Closed forms for the paper's plant.
// ---------------------------------------------------------------------------------

/// `W` of eq. (39) and of eq. (41)-(42) for the paper's plant, by hand, with the
/// unmodelled force `f = F_eq`.
///
/// With `T = [1, 2x2; 0, 1]` (eq. 55), the transformed model (eq. 56-57) gives
/// `M̄⁰E2ᵀ = [2x2, 4x2² + 1]ᵀ`, `ΔM̄ E2ᵀ x2'' = [2Δα x2 x2'', (4Δα x2² + Δβ) x2'']ᵀ`,
/// `ΔF̄ = [2Δα x2'², −80Δγ x2² x2' + 4Δα x2 x2'²]ᵀ` with `Δ = true − 1`, and
/// `Tᵀ F_eq = [f1, 2x2 f1 + f2]ᵀ`. With `r` their sum minus `Tᵀ F_eq`:
/// `W_ls = (2x2 r1 + (4x2² + 1) r2) / (4x2² + (4x2² + 1)²)`, `W_eff = r2 / (4x2² + 1)`.
fn paper_w(theta: [f64; 3], x2: f64, v: f64, a: f64, f: [f64; 2]) -> (f64, f64) {
    let [da, db, dg] = theta.map(|p| p - 1.0);
    let r1 = 2.0 * da * x2 * a + 2.0 * da * v * v - f[0];
    let r2 = (4.0 * da * x2 * x2 + db) * a - 80.0 * dg * x2 * x2 * v + 4.0 * da * x2 * v * v
        - (2.0 * x2 * f[0] + f[1]);
    let (c1, c2) = (2.0 * x2, 4.0 * x2 * x2 + 1.0);
    ((c1 * r1 + c2 * r2) / (c1 * c1 + c2 * c2), r2 / c2)
}

/// The worst cases `max |W_ls|`, `max |W_eff|` over `|F_eq,j| ≤ f_j` for the paper's
/// plant: `W` is affine in `F_eq` with the coefficients of [`paper_w`].
fn paper_w_worst(theta: [f64; 3], x2: f64, v: f64, a: f64, f: [f64; 2]) -> (f64, f64) {
    let (ls, eff) = paper_w(theta, x2, v, a, [0.0, 0.0]);
    let (c1, c2) = (2.0 * x2, 4.0 * x2 * x2 + 1.0);
    let den = c1 * c1 + c2 * c2;
    // ∂W/∂f1, ∂W/∂f2.
    let g_ls = [(c1 + c2 * 2.0 * x2) / den, c2 / den];
    let g_eff = [2.0 * x2 / c2, 1.0 / c2];
    (
        ls.abs() + g_ls[0].abs() * f[0] + g_ls[1].abs() * f[1],
        eff.abs() + g_eff[0].abs() * f[0] + g_eff[1].abs() * f[1],
    )
}

/// `H` of eq. (6) for the paper's plant on the manifold (`q = (x2², x2)`,
/// `q' = (2 x2 x2', x2')`), by hand: `J = [1, −2q2]`, `J'q' = −2 q2'²`,
/// `A = J M⁻¹ Jᵀ = 1/α + 4q2²/β`, and
/// `H = F − Jᵀ A⁻¹ (J M⁻¹ F − J'q') = F − Jᵀ (F1/α − 2q2 F2/β + 2q2'²) / A`.
fn paper_h([alpha, beta, gamma]: [f64; 3], x2: f64, v: f64) -> [f64; 2] {
    let (f1, f2) = (10.0 * x2.powi(3), -80.0 * gamma * x2 * x2 * v);
    let a = 1.0 / alpha + 4.0 * x2 * x2 / beta;
    let s = (f1 / alpha - 2.0 * x2 * f2 / beta + 2.0 * v * v) / a;
    [f1 - s, f2 + 2.0 * x2 * s]
}

/// `n` equally spaced points from `lo` to `hi`.
fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> + Clone {
    (0..n).map(move |i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
}

/// The paper's ranges: `0.1 ≤ α, β, γ ≤ 2`.
const PARAMETERS: [Interval; 3] = [Interval::new(0.1, 2.0); 3];

/// `|x2|, |x2'|, |x2''| ≤ 1` on the paper's plant.
fn paper_motion(unmodelled: Option<[f64; 2]>) -> TransformedBox<2, 1> {
    let unit = Interval::symmetric(1.0);
    TransformedBox {
        x2: [unit],
        x2_dot: [unit],
        x2_ddot: [unit],
        seed: Vector2::new(0.3, -0.2),
        unmodelled,
    }
}

/// Few Halton points: the reference is slow in a debug build.
const QUICK: Sampling = Sampling {
    points: 512,
    refine_from: 3,
    refine_evaluations: 1500,
    initial_step: 0.25,
    final_step: 1e-9,
};

/// The brute-force maxima of `max |W_ls|`, `max |W_eff|` for the paper's plant over
/// the paper's box with the worst `F_eq` in `|F_eq,j| ≤ f_j`: a 401 × 401 grid in
/// `(x2, x2')` times the 16 vertices in `(α, β, γ, x2'')` (`W` is affine in each of
/// these four separately, so its extremes over them are at vertices), and a plain
/// 9⁶ grid of all six as a check on that argument.
fn paper_grid_maxima(f: [f64; 2]) -> (f64, f64) {
    let max = |(a, b): (f64, f64), (c, d): (f64, f64)| (a.max(c), b.max(d));
    let mut vertices = (0.0, 0.0);
    for alpha in [0.1, 2.0] {
        for beta in [0.1, 2.0] {
            for gamma in [0.1, 2.0] {
                for a in [-1.0, 1.0] {
                    for x2 in grid(-1.0, 1.0, 401) {
                        for v in grid(-1.0, 1.0, 401) {
                            let w = paper_w_worst([alpha, beta, gamma], x2, v, a, f);
                            vertices = max(vertices, w);
                        }
                    }
                }
            }
        }
    }
    let mut plain = (0.0, 0.0);
    let coarse = grid(-1.0, 1.0, 9);
    let parameter = grid(0.1, 2.0, 9);
    for alpha in parameter.clone() {
        for beta in parameter.clone() {
            for gamma in parameter.clone() {
                for x2 in coarse.clone() {
                    for v in coarse.clone() {
                        for a in coarse.clone() {
                            let w = paper_w_worst([alpha, beta, gamma], x2, v, a, f);
                            plain = max(plain, w);
                        }
                    }
                }
            }
        }
    }
    assert!(
        plain.0 <= vertices.0 && plain.1 <= vertices.1,
        "the 6-D grid {plain:?} beat the vertices {vertices:?}"
    );
    vertices
}

/// The returned argmax is consistent: on the manifold, inside the box, and the value
/// is the closed form there.
#[track_caller]
fn check_paper_peak(peak: &Peak<TransformedSample<2, 1, 3>>, f: [f64; 2], effective: bool) {
    let at = &peak.at;
    let (x2, v, a) = (at.x2[0], at.x2_dot[0], at.x2_ddot[0]);
    assert!(
        at.parameters.iter().all(|p| (0.1..=2.0).contains(p)),
        "{at:?}"
    );
    assert!([x2, v, a].iter().all(|x| x.abs() <= 1.0), "{at:?}");
    assert!(
        (at.q - Vector2::new(x2 * x2, x2)).amax() < 1e-12,
        "q off the manifold: {at:?}"
    );
    assert!(
        (at.q_dot - Vector2::new(2.0 * x2 * v, v)).amax() < 1e-12,
        "q': {at:?}"
    );
    assert!(
        at.f_eq.iter().zip(f).all(|(x, b)| x.abs() <= b),
        "F_eq outside: {at:?}"
    );
    // W at the returned F_eq equals the closed form there, and attains the peak.
    let (ls, eff) = paper_w(at.parameters, x2, v, a, [at.f_eq[0], at.f_eq[1]]);
    assert!(
        (at.w_least_squares[0] - ls).abs() < 1e-10 * (1.0 + ls.abs()),
        "{ls} vs {at:?}"
    );
    assert!(
        (at.w_effective[0] - eff).abs() < 1e-10 * (1.0 + eff.abs()),
        "{eff} vs {at:?}"
    );
    let w = if effective { eff } else { ls };
    assert!(
        (peak.value - w.abs()).abs() < 1e-10 * peak.value,
        "{} vs {w}",
        peak.value
    );
    let worst = paper_w_worst(at.parameters, x2, v, a, f);
    let worst = if effective { worst.1 } else { worst.0 };
    assert!(
        (peak.value - worst).abs() < 1e-10 * peak.value,
        "not the worst F_eq: {worst}"
    );
}

// ---------------------------------------------------------------------------------
// The tests.
// ---------------------------------------------------------------------------------

/// The search reaches the brute-force maximum of the closed form of eq. (39) and of
/// eq. (41)-(42) for the paper's plant and box, and reports where.
#[test]
fn w_bound_of_the_paper_reaches_the_grid_maximum_of_its_closed_form() {
    let bounds = transformed_bounds(&NOMINAL, &PARAMETERS, &paper_motion(None), &QUICK)
        .expect("the paper's box is fine");
    let (grid_ls, grid_eff) = paper_grid_maxima([0.0, 0.0]);
    // Hand values: at x2 = −1, x2' = 1, x2'' = −1, α = β = γ = 2, r = [−4, −89]:
    // W_ls = (8 − 445)/29, W_eff = −89/5.
    assert!((grid_ls - 453.0 / 29.0).abs() < 1e-12, "{grid_ls}");
    assert!((grid_eff - 17.8).abs() < 1e-12, "{grid_eff}");
    let (ls, eff) = (&bounds.least_squares[0], &bounds.effective[0]);
    assert!(ls.value >= grid_ls - 1e-9, "{} < {grid_ls}", ls.value);
    assert!(eff.value >= grid_eff - 1e-9, "{} < {grid_eff}", eff.value);
    // And not above the supremum (the grid contains the maximizing vertex).
    assert!(ls.value <= grid_ls + 1e-9 && eff.value <= grid_eff + 1e-9);
    check_paper_peak(ls, [0.0, 0.0], false);
    check_paper_peak(eff, [0.0, 0.0], true);
    assert_eq!(bounds.w_hat(1.5)[0], 1.5 * eff.value);
    assert_eq!(bounds.w_hat_least_squares(1.0)[0], ls.value);
}

/// Corollary 3: with `|F_eq,j| ≤ f_j` the bound grows by the exact worst case, and
/// still reaches the grid maximum.
#[test]
fn w_bound_with_unmodelled_dynamics_takes_the_worst_case_exactly() {
    let f = [0.5, 2.0];
    let bounds = transformed_bounds(&NOMINAL, &PARAMETERS, &paper_motion(Some(f)), &QUICK)
        .expect("the paper's box is fine");
    let (grid_ls, grid_eff) = paper_grid_maxima(f);
    let (ls, eff) = (&bounds.least_squares[0], &bounds.effective[0]);
    assert!(ls.value >= grid_ls - 1e-9, "{} < {grid_ls}", ls.value);
    assert!(eff.value >= grid_eff - 1e-9, "{} < {grid_eff}", eff.value);
    check_paper_peak(ls, f, false);
    check_paper_peak(eff, f, true);
    // At x2 = ±1 the force adds (2 f1 + f2) / 5 = 0.6 to the effective W.
    assert!((grid_eff - 18.4).abs() < 1e-12, "{grid_eff}");
}

/// Newton's method puts `q` on the manifold with the asked free coordinates: the
/// paper's plant, and the wall arm, whose constraint and chart are both nonlinear,
/// from a seed far from most targets.
#[test]
fn newton_recovers_points_on_the_manifold() {
    for x2 in grid(-1.5, 1.5, 31) {
        let target = SVector::from([x2]);
        let q = manifold_point(&NOMINAL, &target, &Vector2::new(3.0, -2.0)).expect("solvable");
        assert!(NOMINAL.constraint(&q)[0].abs() <= 1e-12, "φ({q}) ≠ 0");
        assert!((NOMINAL.chart(&q, &Vector2::zeros()).0[0] - x2).abs() <= 1e-12);
    }
    // Elbow down (q2 > 0) at the seed; heights up to 1.4 of the reach 1.6 (the arm is
    // stretched, ∂X/∂q singular, at 1.6).
    let seed = Vector2::new(-0.5, 1.5);
    for x2 in grid(-1.4, 1.4, 29) {
        let target = SVector::from([x2]);
        let q = manifold_point(&WALL_ARM, &target, &seed).expect("reachable");
        let phi = WALL_ARM.constraint(&q)[0];
        let height = WALL_ARM.chart(&q, &Vector2::zeros()).0[0];
        assert!(phi.abs() <= 1e-12, "φ({q}) = {phi:e} for x2 = {x2}");
        assert!(
            (height - x2).abs() <= 1e-12,
            "X2({q}) = {height} for x2 = {x2}"
        );
    }
    // The bounds' tracker stays on the seed's branch whatever the order of the samples.
    let mut tracker = manifold::Tracker::new(&WALL_ARM, &seed).expect("T regular at the seed");
    for k in 0..29 {
        let x2 = -1.4 + 2.8 * ((k * 17) % 29) as f64 / 28.0;
        let q = tracker
            .solve(&WALL_ARM, &SVector::from([x2]))
            .expect("reachable");
        assert!(WALL_ARM.constraint(&q)[0].abs() <= 1e-12);
        assert!((WALL_ARM.chart(&q, &Vector2::zeros()).0[0] - x2).abs() <= 1e-12);
        assert!(
            q[1] > 0.0,
            "left the elbow-down branch at x2 = {x2}: q = {q}"
        );
    }
    // Beyond the reach there is no point.
    assert!(manifold_point(&WALL_ARM, &SVector::from([1.7]), &seed).is_none());
}

/// `M̂`, `N̂`, `Ĥ` of eq. (21) for the paper's plant on the manifold: `ΔM = diag(Δα,
/// Δβ)` (largest `|Δ| = 1`), `Ṁ = 0`, and `ΔH` against the brute-force maximum of its
/// closed form.
#[test]
fn nonsingular_bounds_of_the_paper_match_their_closed_forms() {
    let unit = Interval::symmetric(1.0);
    let states = ManifoldBox {
        x2: [unit],
        x2_dot: [unit],
        seed: Vector2::zeros(),
    };
    let bounds = nonsingular_bounds_on_manifold(&NOMINAL, &PARAMETERS, &states, &QUICK)
        .expect("the paper's box is fine");
    assert_eq!(
        bounds.m_hat(1.0),
        SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1.0)
    );
    assert_eq!(bounds.n_hat(1.0), SMatrix::<f64, 2, 2>::zeros());
    let mut grid_h = [0.0f64; 2];
    let parameter = grid(0.1, 2.0, 21);
    for alpha in parameter.clone() {
        for beta in parameter.clone() {
            for gamma in parameter.clone() {
                for x2 in grid(-1.0, 1.0, 41) {
                    for v in grid(-1.0, 1.0, 41) {
                        let h = paper_h([alpha, beta, gamma], x2, v);
                        let h0 = paper_h([1.0; 3], x2, v);
                        for i in 0..2 {
                            grid_h[i] = grid_h[i].max((h[i] - h0[i]).abs());
                        }
                    }
                }
            }
        }
    }
    for i in 0..2 {
        let peak = &bounds.reduced_bias[i];
        assert!(
            peak.value >= grid_h[i] - 1e-9,
            "ΔH_{i}: {} < {}",
            peak.value,
            grid_h[i]
        );
        let at = &peak.at;
        let (x2, v) = (at.q[1], at.q_dot[1]);
        assert!((at.q - Vector2::new(x2 * x2, x2)).amax() < 1e-12, "{at:?}");
        assert!(
            (at.q_dot - Vector2::new(2.0 * x2 * v, v)).amax() < 1e-12,
            "{at:?}"
        );
        let (h, h0) = (paper_h(at.parameters, x2, v), paper_h([1.0; 3], x2, v));
        let expected = (h[i] - h0[i]).abs();
        assert!(
            (peak.value - expected).abs() <= 1e-9 * expected.max(1.0),
            "{expected}"
        );
    }
    let gains = bounds.apply(
        NsVscGains {
            c: Vector2::new(5.0, 5.0),
            epsilon1: 0.01,
            epsilon2: 1.0,
            m_hat: SMatrix::zeros(),
            n_hat: SMatrix::zeros(),
            h_hat: Vector2::zeros(),
        },
        1.25,
    );
    assert_eq!(gains.m_hat[(1, 1)], 1.25);
    assert_eq!(gains.h_hat[0], 1.25 * bounds.reduced_bias[0].value);
}

/// `|ΔM|` and `|Ṁ|` over a joint box of the wall arm with an uncertain `m2`, against
/// closed forms: `ΔM = Δm2 [l1² + 2 l1 l2 cos q2 + l2², l2 (l1 cos q2 + l2); ·, l2²]`
/// and `Ṁ = −m2 l1 l2 sin q2 q2' [2, 1; 1, 0]` (`l1 = l2 = 1`).
#[test]
fn nonsingular_bounds_over_a_joint_box_match_the_arm_inertia() {
    let nominal = WALL_ARM.parameters();
    let mut parameters = nominal.map(Interval::point);
    parameters[1] = Interval::new(0.5, 2.0);
    let states = JointBox {
        q: [Interval::symmetric(1.0), Interval::new(0.2, 1.2)],
        q_dot: [Interval::symmetric(1.0), Interval::symmetric(2.0)],
    };
    let sampling = Sampling {
        points: 256,
        ..QUICK
    };
    let bounds =
        nonsingular_bounds(&WALL_ARM, &parameters, &states, &sampling).expect("the box is fine");
    let c = 0.2f64.cos();
    let delta_m = SMatrix::<f64, 2, 2>::new(2.0 + 2.0 * c, 1.0 + c, 1.0 + c, 1.0);
    let rate = 2.0 * 1.2f64.sin() * 2.0; // m2 max |sin q2| max |q2'|
    let m_dot = SMatrix::<f64, 2, 2>::new(2.0 * rate, rate, rate, 0.0);
    assert!(
        (bounds.m_hat(1.0) - delta_m).amax() < 1e-12,
        "{}",
        bounds.m_hat(1.0)
    );
    assert!(
        (bounds.n_hat(1.0) - m_dot).amax() < 1e-8,
        "{}",
        bounds.n_hat(1.0)
    );
    let at = &bounds.inertia_rate[0][0].at;
    assert_eq!(
        (at.parameters[1], at.q[1], at.q_dot[1].abs()),
        (2.0, 1.2, 2.0)
    );
}

/// The arguments are checked before any evaluation.
#[test]
fn invalid_boxes_are_errors() {
    let outside = [Interval::new(1.5, 2.0), PARAMETERS[1], PARAMETERS[2]];
    let error = transformed_bounds(&NOMINAL, &outside, &paper_motion(None), &QUICK).unwrap_err();
    assert_eq!(
        error,
        BoundsError::NominalOutside {
            parameter: "alpha",
            nominal: 1.0,
            interval: outside[0]
        }
    );
    let mut motion = paper_motion(Some([-1.0, 0.0]));
    assert!(matches!(
        transformed_bounds(&NOMINAL, &PARAMETERS, &motion, &QUICK),
        Err(BoundsError::Unmodelled { index: 0, .. })
    ));
    motion.unmodelled = None;
    motion.x2_dot = [Interval::new(1.0, -1.0)];
    assert!(matches!(
        transformed_bounds(&NOMINAL, &PARAMETERS, &motion, &QUICK),
        Err(BoundsError::Interval { what: "x2_dot", .. })
    ));
    assert_eq!(
        stack(&[&[Interval::symmetric(1.0); 21], &[Interval::point(0.0); 3]]).unwrap_err(),
        BoundsError::TooManyDimensions { dimensions: 21 }
    );
    let wide = [Interval::symmetric(1.0); 2];
    let joints = JointBox {
        q: wide,
        q_dot: wide,
    };
    let parameters = WALL_ARM.parameters().map(Interval::point);
    let sampling = Sampling {
        final_step: 0.0,
        ..QUICK
    };
    assert_eq!(
        nonsingular_bounds(&WALL_ARM, &parameters, &joints, &sampling).unwrap_err(),
        BoundsError::Sampling("final_step must be in (0, initial_step]")
    );
}

/// With only `α` uncertain and `x2'' = 0`, `W_eff = 4Δα x2 x2'² / (4x2² + 1)` peaks in
/// the interior, at `x2 = ±1/2` (`x2 / (4x2² + 1)` is largest there), with value
/// `4 · 1 · (1/2) / 2 = 1` at `α = 2`, `x2' = ±1`: no sample hits it (the Halton
/// coordinate of `x2` is triadic, `x2 = 1/2` is not), the refinement must climb to it.
#[test]
fn refinement_reaches_an_interior_maximum_of_w() {
    let parameters = [
        Interval::new(0.1, 2.0),
        Interval::point(1.0),
        Interval::point(1.0),
    ];
    let motion = TransformedBox {
        x2_ddot: [Interval::point(0.0)],
        ..paper_motion(None)
    };
    let sampling = Sampling {
        points: 64,
        ..QUICK
    };
    let bounds = transformed_bounds(&NOMINAL, &parameters, &motion, &sampling).expect("fine");
    let eff = &bounds.effective[0];
    assert!((eff.value - 1.0).abs() < 1e-9, "{}", eff.value);
    assert!((eff.at.x2[0].abs() - 0.5).abs() < 1e-4, "{:?}", eff.at);
    check_paper_peak(eff, [0.0, 0.0], true);
    // The least-squares W, against a fine 1-D grid in x2 at α = 2, x2' = 1.
    let grid_ls = grid(-1.0, 1.0, 200_001)
        .map(|x2| paper_w([2.0, 1.0, 1.0], x2, 1.0, 0.0, [0.0, 0.0]).0.abs())
        .fold(0.0, f64::max);
    let ls = &bounds.least_squares[0];
    assert!(ls.value >= grid_ls - 1e-9, "{} < {grid_ls}", ls.value);
    assert!(ls.at.x2[0].abs() < 1.0, "interior: {:?}", ls.at);
    check_paper_peak(ls, [0.0, 0.0], false);
}
