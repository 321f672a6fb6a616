//! The constrained dynamics in KKT form, with Baumgarte drift control.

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

/// Solves `[M, −(Jᵀ + B); J, 0] [q''; λ] = [u0 − F + F_eq; −γ − 2ζω J q' − ω² φ]`: the
/// plant `M q'' + F = u + Jᵀ λ + F_eq` under `u = u0 + B λ` (B = 0 for a held u), with
/// the constraint's second derivative under drift control. `None` if the system is
/// singular or the result not finite.
pub fn solve<P, const N: usize, const M: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u0: &SVector<f64, N>,
    b: &SMatrix<f64, N, M>,
    f_eq: &SVector<f64, N>,
    drift: Baumgarte,
) -> Option<Acceleration<N, M>>
where
    P: Plant<f64, N, M>,
{
    let mass = plant.inertia(q);
    let jacobian = plant.jacobian(q);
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
