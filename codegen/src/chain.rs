//! A programmatic plant for measuring how cost grows with the robot: the planar
//! n-link chain whose end-effector stays on a horizontal line.
//!
//! [`planar_chain`] builds the same [`PlantSpec`] the `plant!` macro makes, with
//! [`Field::synthetic`] fields, so a build script can run [`crate::generate`] on it.
//!
//! # The model
//!
//! Relative joint angles q1 … qn, point masses m1 … mn at the ends of links of lengths
//! l1 … ln, gravity g along −y, base at the origin. The absolute angle of link a is
//! θ_a = q1 + … + qa, and mass k is at
//! `(x_k, y_k) = Σ_{a ≤ k} l_a (cos θ_a, sin θ_a)`.
//!
//! The Lagrangian is written in the absolute angles θ = S q (S the lower triangular
//! matrix of ones). With μ_c = m_c + … + m_n (the mass carried by link c),
//!
//! ```text
//! T = ½ θ'ᵀ Mθ θ',   Mθ_ab = μ_max(a,b) l_a l_b cos(θ_a − θ_b),
//! V = g Σ_a μ_a l_a sin θ_a,
//! ```
//!
//! and the Euler-Lagrange equations in θ are `Mθ θ'' + Fθ = τ` with
//!
//! ```text
//! Fθ_a = Σ_b μ_max(a,b) l_a l_b sin(θ_a − θ_b) θ'_b² + g μ_a l_a cos θ_a
//! ```
//!
//! (the Christoffel terms of Mθ: since Mθ_ab depends on θ_a − θ_b only, the
//! velocity products θ'_a θ'_b cancel and only the centrifugal θ'_b² remain). S is
//! constant, so the equations in q are Sᵀ times those in θ:
//!
//! ```text
//! M = Sᵀ Mθ S,  M_ij = Σ_{a ≥ i} Σ_{b ≥ j} Mθ_ab
//!                    = Σ_k m_k Σ_{i ≤ a ≤ k, j ≤ b ≤ k} l_a l_b cos(θ_a − θ_b),
//! F = Sᵀ Fθ,    F_i  = Σ_{a ≥ i} Fθ_a,
//! ```
//!
//! which is `F = C(q, q') q' + G(q)` with C from the Christoffel symbols of M and
//! G = ∂V/∂q, written without differentiating anything. The tests check M and F
//! against the Lagrangian of the forward kinematics by finite differences.
//!
//! The sums are nested (`μ_c = m_c + μ_{c+1}`, `M_ij = R_ij + M_{i+1,j}` with the row
//! sums `R_ab = Mθ_ab + R_{a,b+1}`, `F_i = Fθ_i + F_{i+1}`, θ_a − θ_b as the running
//! sum q_{b+1} + … + q_a), so that CasADi's common subexpression elimination finds
//! O(n²) distinct nodes in M and F although the written trees have O(n⁴) leaves.
//!
//! # Constraint and free coordinates
//!
//! One constraint: the end-effector height is h, `φ = Σ_a l_a sin θ_a − h` (m = 1).
//! The free coordinates are the other joints, `x2 = (q2, …, qn)`, so
//! `D = ∂X/∂q = [J; 0 I]` with `det D = ∂φ/∂q1 = x_n`: the transformed model exists
//! wherever the end-effector is not straight above or below the base.

use proc_macro2::{Ident, Span};

use crate::functions::{self, Function};
use crate::spec::{BinaryOp, Dynamics, Entry, Expr, Field, Parameter, PlantSpec};

/// The planar `n`-link chain with point masses under gravity whose end-effector stays
/// on the line y = h (one constraint), free coordinates q2 … qn: the struct
/// `PlanarChain<n>` with coordinates `q1 … qn`, velocities `dq1 … dqn` and parameters
/// `m1 … mn` (nominal 1/n), `l1 … ln` (nominal 1/n), `g` (9.81) and `h` (0.5). See
/// the [module documentation](self) for the model.
///
/// # Example
///
/// ```
/// let spec = vsc_codegen::chain::planar_chain(3);
/// assert_eq!((spec.n(), spec.m(), spec.p()), (3, 1, 2));
/// assert_eq!(spec.name, "PlanarChain3");
/// ```
///
/// # Panics
///
/// If `n < 2` (one link on a line leaves no free coordinate).
pub fn planar_chain(n: usize) -> PlantSpec {
    assert!(
        n >= 2,
        "a planar chain on a line needs at least 2 links, got {n}"
    );
    let q = |a: usize| Expr::name(&format!("q{a}"));
    let dq = |a: usize| Expr::name(&format!("dq{a}"));
    let m = |a: usize| Expr::name(&format!("m{a}"));
    let l = |a: usize| Expr::name(&format!("l{a}"));

    // μ_c = m_c + μ_{c+1}, 1-based; mu[0] unused.
    let mut mu = vec![Expr::Literal(0.0); n + 2];
    mu[n] = m(n);
    for c in (1..n).rev() {
        mu[c] = add(m(c), mu[c + 1].clone());
    }
    // θ_a − θ_b = q_{b+1} + … + q_a for a > b (b = 0 gives θ_a).
    let angle =
        |a: usize, b: usize| -> Expr { (b + 2..=a).fold(q(b + 1), |sum, k| add(sum, q(k))) };
    // θ'_b = dq1 + … + dqb.
    let rate = |b: usize| -> Expr { (2..=b).fold(dq(1), |sum, k| add(sum, dq(k))) };

    // Mθ_ab = μ_max(a,b) l_a l_b cos(θ_a − θ_b).
    let m_theta = |a: usize, b: usize| -> Expr {
        let (low, high) = (a.min(b), a.max(b));
        if a == b {
            mul(mu[a].clone(), Expr::Powi(Box::new(l(a)), 2))
        } else {
            mul(
                mul(mul(mu[high].clone(), l(low)), l(high)),
                call(&functions::COS, angle(high, low)),
            )
        }
    };
    // R_ab = Σ_{b' ≥ b} Mθ_ab' = Mθ_ab + R_{a,b+1}.
    let row_sums: Vec<Vec<Expr>> = (0..=n)
        .map(|a| {
            let mut row = vec![Expr::Literal(0.0); n + 2];
            if a >= 1 {
                row[n] = m_theta(a, n);
                for b in (1..n).rev() {
                    row[b] = add(m_theta(a, b), row[b + 1].clone());
                }
            }
            row
        })
        .collect();
    // M_ij = R_ij + M_{i+1,j}, for i ≤ j; the lower triangle mirrors the upper one.
    let mut upper = vec![vec![Expr::Literal(0.0); n + 2]; n + 2];
    for j in 1..=n {
        upper[n][j] = row_sums[n][j].clone();
        for i in (1..n).rev() {
            upper[i][j] = add(row_sums[i][j].clone(), upper[i + 1][j].clone());
        }
    }
    let inertia: Vec<Vec<Entry>> = (1..=n)
        .map(|i| {
            (1..=n)
                .map(|j| {
                    let (i, j) = lo_hi(i, j);
                    Entry::synthetic(upper[i][j].clone())
                })
                .collect()
        })
        .collect();

    // Fθ_a = Σ_{b ≠ a} μ_max(a,b) l_a l_b sin(θ_a − θ_b) θ'_b² + g μ_a l_a cos θ_a.
    let f_theta = |a: usize| -> Expr {
        let mut sum = mul(
            mul(mul(Expr::name("g"), mu[a].clone()), l(a)),
            call(&functions::COS, angle(a, 0)),
        );
        for b in 1..=n {
            if b == a {
                continue;
            }
            let (low, high) = (a.min(b), a.max(b));
            let term = mul(
                mul(
                    mul(mul(mu[high].clone(), l(low)), l(high)),
                    call(&functions::SIN, angle(high, low)),
                ),
                Expr::Powi(Box::new(rate(b)), 2),
            );
            // sin(θ_a − θ_b) = −sin(θ_b − θ_a) for a < b.
            sum = if a > b {
                add(sum, term)
            } else {
                sub(sum, term)
            };
        }
        sum
    };
    let mut bias = vec![Expr::Literal(0.0); n + 2];
    bias[n] = f_theta(n);
    for i in (1..n).rev() {
        bias[i] = add(f_theta(i), bias[i + 1].clone());
    }

    let height = (2..=n).fold(mul(l(1), call(&functions::SIN, angle(1, 0))), |sum, a| {
        add(sum, mul(l(a), call(&functions::SIN, angle(a, 0))))
    });
    let constraint = sub(height, Expr::name("h"));

    let ident = |name: String| Ident::new(&name, Span::call_site());
    let nominal = 1.0 / n as f64;
    let parameters = (1..=n)
        .map(|a| (format!("m{a}"), nominal))
        .chain((1..=n).map(|a| (format!("l{a}"), nominal)))
        .chain([("g".to_string(), 9.81), ("h".to_string(), 0.5)])
        .map(|(name, nominal)| Parameter {
            name: ident(name),
            nominal,
        })
        .collect();
    PlantSpec {
        docs: vec![
            format!(
                " Planar {n}-link chain under gravity whose end-effector stays on the line y = h (one constraint); the free coordinates are q2 … q{n}."
            ),
            String::new(),
            format!(
                " Relative joint angles q1 … q{n}; point masses m1 … m{n} at the ends of links l1 … l{n}; gravity g along -y; base at the origin. Built by `vsc_codegen::chain::planar_chain({n})`."
            ),
        ],
        vis: syn::Visibility::Public(syn::token::Pub(Span::call_site())),
        name: ident(format!("PlanarChain{n}")),
        coordinates: Field::synthetic((1..=n).map(|a| ident(format!("q{a}"))).collect()),
        velocities: Field::synthetic((1..=n).map(|a| ident(format!("dq{a}"))).collect()),
        parameters: Field::synthetic(parameters),
        definitions: Field::synthetic(Vec::new()),
        dynamics: Dynamics::Matrices {
            inertia: Field::synthetic(inertia),
            bias: Field::synthetic(bias[1..=n].iter().cloned().map(Entry::synthetic).collect()),
        },
        constraint: Field::synthetic(vec![Entry::synthetic(constraint)]),
        tangent: Some(Field::synthetic(
            (2..=n).map(|a| Entry::synthetic(q(a))).collect(),
        )),
        domain: Field::synthetic(Vec::new()),
    }
}

fn lo_hi(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

fn add(a: Expr, b: Expr) -> Expr {
    Expr::Binary(BinaryOp::Add, Box::new(a), Box::new(b))
}

fn sub(a: Expr, b: Expr) -> Expr {
    Expr::Binary(BinaryOp::Sub, Box::new(a), Box::new(b))
}

fn mul(a: Expr, b: Expr) -> Expr {
    Expr::Binary(BinaryOp::Mul, Box::new(a), Box::new(b))
}

fn call(function: &'static Function, a: Expr) -> Expr {
    Expr::Call(function, vec![a])
}
