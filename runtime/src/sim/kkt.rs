//! The constrained dynamics: a rigid contact in KKT form with Baumgarte drift control,
//! or a compliant contact.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::Plant;

/// Baumgarte's drift control: the constraint is kept by `φ'' + 2ζω φ' + ω² φ = 0`
/// instead of `φ'' = 0`, so that rounding and integration errors in φ and J q' decay
/// instead of growing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Baumgarte {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Natural frequency ω (rad/s).
    pub omega: f64,
}

impl Default for Baumgarte {
    /// ζ = 1, ω = 20 rad/s: critically damped, well below the controllers' bandwidth
    /// of interest and well above the drift the integrator produces.
    fn default() -> Self {
        Self {
            zeta: 1.0,
            omega: 20.0,
        }
    }
}

/// The accelerations and the contact force at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acceleration<const N: usize, const M: usize> {
    /// q''.
    pub qdd: SVector<f64, N>,
    /// λ.
    pub lambda: SVector<f64, M>,
}

/// What a failed solve needed of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Solve {
    /// The rigid contact's KKT matrix `[M, −(Jᵀ + B); J, 0]` invertible.
    Rigid,
    /// The compliant contact's M invertible.
    Compliant,
    /// A law's projection of eq. (5)-(6): M and `A = J M⁻¹ Jᵀ` invertible.
    Projection,
}

/// Why the dynamics at `q` could not be solved for `solve`: which matrix is singular or
/// which quantity is not finite, `at` saying where (`"at q = ..."`).
pub(super) fn diagnose<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
    b: &SMatrix<f64, N, M>,
    f_eq: &SVector<f64, N>,
    solve: Solve,
    at: &str,
) -> String
where
    Pl: Plant<f64, N, M>,
{
    let finite = |x: &f64| x.is_finite();
    let invertible = |a: DMatrix<f64>| a.try_inverse().is_some_and(|a| a.iter().all(finite));
    let mass = plant.inertia(q);
    if !mass.iter().all(finite) {
        return format!("the plant's inertia M(q) is not finite {at}");
    }
    let jacobian = plant.jacobian(q);
    if !jacobian.iter().all(finite) {
        return format!("the constraint Jacobian J(q) is not finite {at}");
    }
    let inverse = mass.try_inverse().filter(|m| m.iter().all(finite));
    let rank_lost = |inverse: &SMatrix<f64, N, N>| {
        !invertible(dynamic(&(jacobian * inverse * jacobian.transpose())))
    };
    match (solve, inverse) {
        (Solve::Compliant | Solve::Projection, None) => {
            return format!("the plant's inertia M(q) is singular {at}");
        }
        (Solve::Projection, Some(inverse)) if rank_lost(&inverse) => {
            return format!(
                "A = J M⁻¹ Jᵀ is singular {at}: the constraint Jacobian J(q) has lost rank"
            );
        }
        (Solve::Rigid, _) if !invertible(kkt_matrix(&mass, &jacobian, b)) => {
            return match inverse {
                None => format!(
                    "the plant's inertia M(q) is singular {at}, and the constraint does not \
                     make up for it (M must be positive definite on the tangent space J q' = 0)"
                ),
                Some(inverse) if rank_lost(&inverse) => format!(
                    "A = J M⁻¹ Jᵀ is singular {at}: the constraint Jacobian J(q) has lost rank"
                ),
                Some(_) => format!(
                    "J M⁻¹ (Jᵀ + B) is singular {at}: the law's force feedback B = ∂u/∂λ \
                     cancels the contact"
                ),
            };
        }
        _ => {}
    }
    if !f_eq.iter().all(finite) {
        return format!("the disturbance F_eq is not finite {at}");
    }
    format!(
        "the plant's bias F, constraint φ or velocity term J'q' is not finite {at}, or the \
         accelerations overflow"
    )
}

/// A static matrix as a dynamic one.
fn dynamic<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, a.as_slice())
}

/// `[M, −(Jᵀ + B); J, 0]`.
fn kkt_matrix<const N: usize, const M: usize>(
    mass: &SMatrix<f64, N, N>,
    jacobian: &SMatrix<f64, M, N>,
    b: &SMatrix<f64, N, M>,
) -> DMatrix<f64> {
    let coupling = -(jacobian.transpose() + b);
    let mut system = DMatrix::zeros(N + M, N + M);
    for i in 0..N {
        for j in 0..N {
            system[(i, j)] = mass[(i, j)];
        }
        for j in 0..M {
            system[(i, N + j)] = coupling[(i, j)];
            system[(N + j, i)] = jacobian[(j, i)];
        }
    }
    system
}

/// Solves `[M, −(Jᵀ + B); J, 0] [q''; λ] = [u0 − F + F_eq; −γ − 2ζω J q' − ω² φ]`: the
/// plant `M q'' + F = u + Jᵀ λ + F_eq` under `u = u0 + B λ` (B = 0 for a held u), with
/// the constraint's second derivative under drift control. `None` if the system is
/// singular or the result not finite.
pub fn solve<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u0: &SVector<f64, N>,
    b: &SMatrix<f64, N, M>,
    f_eq: &SVector<f64, N>,
    drift: Baumgarte,
) -> Option<Acceleration<N, M>>
where
    Pl: Plant<f64, N, M>,
{
    let mass = plant.inertia(q);
    let jacobian = plant.jacobian(q);
    let system = kkt_matrix(&mass, &jacobian, b);
    let dynamics = u0 - plant.bias(q, qd) + f_eq;
    let velocity = jacobian * qd;
    let constraint = -plant.jacobian_dot_qdot(q, qd)
        - velocity * (2.0 * drift.zeta * drift.omega)
        - plant.constraint(q) * (drift.omega * drift.omega);
    let rhs = DVector::from_iterator(N + M, dynamics.iter().chain(constraint.iter()).copied());
    let solution = system.lu().solve(&rhs)?;
    solution
        .iter()
        .all(|x| x.is_finite())
        .then(|| Acceleration {
            qdd: SVector::from_fn(|i, _| solution[i]),
            lambda: SVector::from_fn(|i, _| solution[N + i]),
        })
}

/// A compliant contact: a stiff spring-damper along the constraint normal,
/// `λ = −k φ(q) − c J q'` (bilateral, like the paper's rigid constraint), instead of
/// `φ = 0`. With `A = J M⁻¹ Jᵀ` the constraint coordinate then obeys
/// `φ'' + c A φ' + k A φ = −A λ_rigid`, where `λ_rigid` is the rigid contact's force at
/// the same state and input: φ settles at `−λ_rigid / k`, so as k grows (with the damping
/// ratio `ζ = c √A / (2 √k)` held) φ = O(1/k) and λ → λ_rigid (`docs/MATH.md`, "Compliant contact").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compliance {
    /// Stiffness k, per unit of φ.
    pub stiffness: f64,
    /// Damping c, per unit of φ'.
    pub damping: f64,
}

impl Compliance {
    /// Stiffness `k` with damping for the damping ratio `zeta` at the effective
    /// constraint mass `1/A = 1 / (J M⁻¹ Jᵀ)` given as `mass`: `c = 2 ζ √(k · mass)`.
    pub fn with_damping_ratio(stiffness: f64, zeta: f64, mass: f64) -> Self {
        Self {
            stiffness,
            damping: 2.0 * zeta * (stiffness * mass).sqrt(),
        }
    }
}

/// Solves `M q'' + F = u0 + B λ + Jᵀ λ + F_eq` with the contact force of the compliant
/// contact, `λ = −k φ − c J q'`: a function of the state, so there is no algebraic
/// loop. `None` if M is singular or the result not finite.
pub fn solve_compliant<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u0: &SVector<f64, N>,
    b: &SMatrix<f64, N, M>,
    f_eq: &SVector<f64, N>,
    contact: Compliance,
) -> Option<Acceleration<N, M>>
where
    Pl: Plant<f64, N, M>,
{
    let jacobian = plant.jacobian(q);
    let lambda = -(plant.constraint(q) * contact.stiffness + jacobian * qd * contact.damping);
    let force = u0 + (b + jacobian.transpose()) * lambda - plant.bias(q, qd) + f_eq;
    let mass = plant.inertia(q);
    let mass = DMatrix::from_fn(N, N, |i, j| mass[(i, j)]);
    let solution = mass
        .lu()
        .solve(&DVector::from_column_slice(force.as_slice()))?;
    let qdd: SVector<f64, N> = SVector::from_fn(|i, _| solution[i]);
    qdd.iter()
        .chain(lambda.iter())
        .all(|x| x.is_finite())
        .then_some(Acceleration { qdd, lambda })
}
