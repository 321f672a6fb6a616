//! A consistent initial state from a guess: `q` with `φ(q) = 0` by Gauss-Newton with
//! minimum-norm steps, and `q'` with `J q' = 0` by the orthogonal projection onto the
//! null space of `J`.

use core::fmt;
use std::vec::Vec;

use nalgebra::{SMatrix, SVector};

use crate::Plant;
use crate::dense::Lu;

/// The most Gauss-Newton steps [`project_state`] takes.
pub const PROJECTION_ITERATIONS: usize = 50;

/// [`project_state`] has converged when `‖φ(q)‖∞ ≤ PROJECTION_TOLERANCE · (1 + ‖q‖∞)`.
pub const PROJECTION_TOLERANCE: f64 = 1e-12;

/// The most halvings of a step that does not decrease `‖φ‖∞`.
const BACKTRACKS: usize = 30;

/// A state on the constraint manifold, from [`project_state`].
///
/// # Example
///
/// ```
/// # use vsc_runtime::nalgebra::{SMatrix, SVector, Vector2};
/// # use vsc_runtime::Plant;
/// # /// A unit point mass on the circle |q| = 2.
/// # struct Circle;
/// # impl Plant<f64, 2, 1> for Circle {
/// #     fn inertia(&self, _: &Vector2<f64>) -> SMatrix<f64, 2, 2> { SMatrix::identity() }
/// #     fn bias(&self, _: &Vector2<f64>, _: &Vector2<f64>) -> Vector2<f64> { Vector2::zeros() }
/// #     fn constraint(&self, q: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([q.norm_squared() - 4.0]) }
/// #     fn jacobian(&self, q: &Vector2<f64>) -> SMatrix<f64, 1, 2> { 2.0 * q.transpose() }
/// #     fn jacobian_dot_qdot(&self, _: &Vector2<f64>, qd: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([2.0 * qd.norm_squared()]) }
/// #     fn contact_force(&self, q: &Vector2<f64>, qd: &Vector2<f64>, u: &Vector2<f64>) -> SVector<f64, 1> {
/// #         let j = self.jacobian(q);
/// #         SVector::from([((j * -u)[0] - self.jacobian_dot_qdot(q, qd)[0]) / (j * j.transpose())[0]])
/// #     }
/// #     fn projector(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { let n = q.normalize(); SMatrix::identity() - n * n.transpose() }
/// #     fn projector_pinv(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { self.projector(q) }
/// #     fn reduced_bias(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
/// #         let j = self.jacobian(q);
/// #         j.transpose() * (self.jacobian_dot_qdot(q, qd)[0] / (j * j.transpose())[0])
/// #     }
/// # }
/// use vsc_runtime::setup::project_state;
///
/// let state = project_state(&Circle, &Vector2::new(1.5, 1.0), &Vector2::new(1.0, 0.0))?;
/// assert!((state.q.norm() - 2.0).abs() < 1e-12);
/// assert!(state.q.dot(&state.q_dot).abs() < 1e-12);
/// assert!(state.iterations <= 6);
/// # Ok::<(), vsc_runtime::setup::ProjectionError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectedState<const N: usize> {
    /// The joint position, `φ(q) = 0` to [`PROJECTION_TOLERANCE`]` · (1 + ‖q‖∞)`.
    pub q: SVector<f64, N>,
    /// The joint velocity, `J(q) q' = 0` to rounding.
    pub q_dot: SVector<f64, N>,
    /// The Gauss-Newton steps taken (0 if the guessed `q` was on the manifold).
    pub iterations: usize,
}

/// Why [`project_state`] found no state on the manifold.
///
/// # Example
///
/// A circle of radius 2 about the origin: from its centre, `J = 0` and no step helps.
///
/// ```
/// # use vsc_runtime::nalgebra::{SMatrix, SVector, Vector2};
/// # use vsc_runtime::Plant;
/// # /// A unit point mass on the circle |q| = 2.
/// # struct Circle;
/// # impl Plant<f64, 2, 1> for Circle {
/// #     fn inertia(&self, _: &Vector2<f64>) -> SMatrix<f64, 2, 2> { SMatrix::identity() }
/// #     fn bias(&self, _: &Vector2<f64>, _: &Vector2<f64>) -> Vector2<f64> { Vector2::zeros() }
/// #     fn constraint(&self, q: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([q.norm_squared() - 4.0]) }
/// #     fn jacobian(&self, q: &Vector2<f64>) -> SMatrix<f64, 1, 2> { 2.0 * q.transpose() }
/// #     fn jacobian_dot_qdot(&self, _: &Vector2<f64>, qd: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([2.0 * qd.norm_squared()]) }
/// #     fn contact_force(&self, q: &Vector2<f64>, qd: &Vector2<f64>, u: &Vector2<f64>) -> SVector<f64, 1> {
/// #         let j = self.jacobian(q);
/// #         SVector::from([((j * -u)[0] - self.jacobian_dot_qdot(q, qd)[0]) / (j * j.transpose())[0]])
/// #     }
/// #     fn projector(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { let n = q.normalize(); SMatrix::identity() - n * n.transpose() }
/// #     fn projector_pinv(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { self.projector(q) }
/// #     fn reduced_bias(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
/// #         let j = self.jacobian(q);
/// #         j.transpose() * (self.jacobian_dot_qdot(q, qd)[0] / (j * j.transpose())[0])
/// #     }
/// # }
/// use vsc_runtime::setup::{ProjectionError, project_state};
///
/// let error = project_state(&Circle, &Vector2::zeros(), &Vector2::zeros()).unwrap_err();
/// assert!(matches!(error, ProjectionError::Singular { iteration: 0, .. }));
/// assert!(error.to_string().starts_with("the constraint Jacobian J is rank-deficient"));
///
/// let error = project_state(&Circle, &Vector2::new(f64::NAN, 0.0), &Vector2::zeros()).unwrap_err();
/// assert_eq!(error.to_string(), "entry 0 of the guessed `q` is NaN: give a finite guess");
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ProjectionError {
    /// An entry of the guess is NaN or infinite.
    NonFinite {
        /// `"q"` or `"q_dot"`.
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The plant's `φ(q)` or `J(q)` is not finite at a point the projection reached.
    PlantNotFinite {
        /// `"φ(q)"` or `"J(q)"`.
        what: &'static str,
        /// The joint position.
        q: Vec<f64>,
    },
    /// `J(q)` is rank-deficient (`J Jᵀ` numerically singular): no minimum-norm step.
    Singular {
        /// The joint position.
        q: Vec<f64>,
        /// The Gauss-Newton step at which it was met ([`PROJECTION_ITERATIONS`] for the
        /// velocity projection at the converged `q`).
        iteration: usize,
    },
    /// `‖φ(q)‖∞` did not reach the tolerance: after [`PROJECTION_ITERATIONS`] steps, or
    /// earlier where no fraction of the step decreased it (a local minimum of `‖φ‖`,
    /// such as a target out of reach).
    NotConverged {
        /// The steps taken.
        iterations: usize,
        /// `‖φ(q)‖∞` at the last point.
        residual: f64,
        /// The last point.
        q: Vec<f64>,
    },
}

impl fmt::Display for ProjectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { what, index, value } => write!(
                f,
                "entry {index} of the guessed `{what}` is {value}: give a finite guess"
            ),
            Self::PlantNotFinite { what, q } => write!(
                f,
                "the plant's {what} is not finite at q = {q:?}: check the plant's parameters, \
                 or start from a guess where the model is defined"
            ),
            Self::Singular { q, iteration } => write!(
                f,
                "the constraint Jacobian J is rank-deficient at q = {q:?} (step {iteration}): \
                 the constraints are dependent or the plant is at a singular configuration \
                 there; start from a guess away from it"
            ),
            Self::NotConverged {
                iterations,
                residual,
                q,
            } => write!(
                f,
                "the projection onto the constraint manifold did not converge after \
                 {iterations} steps: |φ(q)| = {residual:.3e} at q = {q:?}; the constraint may \
                 have no solution near the guess (a target out of reach?): check the guess \
                 and the plant's parameters"
            ),
        }
    }
}

impl std::error::Error for ProjectionError {}

/// The state on `plant`'s constraint manifold nearest the guess `(q, q')`: `q` with
/// `φ(q) = 0` (eq. 2) and `q'` with `J(q) q' = 0` (the velocity constraint), for any
/// [`Plant`], with no free coordinates needed.
///
/// Position: Gauss-Newton with the minimum-norm step `q ← q − s J⁺ φ(q)`,
/// `J⁺ = Jᵀ (J Jᵀ)⁻¹`, with the largest `s ∈ {1, 1/2, 1/4, …}` that decreases
/// `‖φ‖∞`, until `‖φ(q)‖∞ ≤` [`PROJECTION_TOLERANCE`]` · (1 + ‖q‖∞)`, at most
/// [`PROJECTION_ITERATIONS`] steps. Each step moves `q` only across the manifold
/// (orthogonally to its tangent space), so the point found is near the guess, on the
/// guess's branch where the constraint has several (an arm's elbow up and down): guess
/// near the configuration you mean. Velocity: `q' = (I − J⁺ J) q'_guess`, the
/// guessed velocity with its component normal to the manifold removed (the smallest
/// correction).
///
/// With free coordinates, and a target `x2` to reach rather than a guess to correct,
/// [`crate::bounds::manifold_point`] solves `φ(q) = 0, X2(q) = x2` instead.
///
/// # Errors
///
/// [`ProjectionError`]: a guess that is not finite, a plant that is not finite where
/// the projection went, a rank-deficient `J`, or no convergence (with the residual).
///
/// # Panics
///
/// Whatever the plant panics on (generated code does not; it returns non-finite
/// values, which are reported).
///
/// # Example
///
/// ```
/// # use vsc_runtime::nalgebra::{SMatrix, SVector, Vector2};
/// # use vsc_runtime::Plant;
/// # /// A unit point mass on the circle |q| = 2.
/// # struct Circle;
/// # impl Plant<f64, 2, 1> for Circle {
/// #     fn inertia(&self, _: &Vector2<f64>) -> SMatrix<f64, 2, 2> { SMatrix::identity() }
/// #     fn bias(&self, _: &Vector2<f64>, _: &Vector2<f64>) -> Vector2<f64> { Vector2::zeros() }
/// #     fn constraint(&self, q: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([q.norm_squared() - 4.0]) }
/// #     fn jacobian(&self, q: &Vector2<f64>) -> SMatrix<f64, 1, 2> { 2.0 * q.transpose() }
/// #     fn jacobian_dot_qdot(&self, _: &Vector2<f64>, qd: &Vector2<f64>) -> SVector<f64, 1> { SVector::from([2.0 * qd.norm_squared()]) }
/// #     fn contact_force(&self, q: &Vector2<f64>, qd: &Vector2<f64>, u: &Vector2<f64>) -> SVector<f64, 1> {
/// #         let j = self.jacobian(q);
/// #         SVector::from([((j * -u)[0] - self.jacobian_dot_qdot(q, qd)[0]) / (j * j.transpose())[0]])
/// #     }
/// #     fn projector(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { let n = q.normalize(); SMatrix::identity() - n * n.transpose() }
/// #     fn projector_pinv(&self, q: &Vector2<f64>) -> SMatrix<f64, 2, 2> { self.projector(q) }
/// #     fn reduced_bias(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
/// #         let j = self.jacobian(q);
/// #         j.transpose() * (self.jacobian_dot_qdot(q, qd)[0] / (j * j.transpose())[0])
/// #     }
/// # }
/// use vsc_runtime::setup::project_state;
///
/// // A point mass on the circle |q| = 2, guessed at radius 1.8 and moving partly outwards.
/// let guess = Vector2::new(1.8, 0.0);
/// let state = project_state(&Circle, &guess, &Vector2::new(0.5, 1.0))?;
/// assert!((state.q - Vector2::new(2.0, 0.0)).amax() < 1e-12);
/// assert!((state.q_dot - Vector2::new(0.0, 1.0)).amax() < 1e-12);
/// // The simulator's check: φ(q0) = 0 and J q0' = 0.
/// assert!(Circle.constraint(&state.q)[0].abs() < 1e-12);
/// assert!((Circle.jacobian(&state.q) * state.q_dot)[0].abs() < 1e-12);
/// # Ok::<(), vsc_runtime::setup::ProjectionError>(())
/// ```
pub fn project_state<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
    q_dot: &SVector<f64, N>,
) -> Result<ProjectedState<N>, ProjectionError>
where
    Pl: Plant<f64, N, M> + ?Sized,
{
    check_guess("q", q)?;
    check_guess("q_dot", q_dot)?;
    let mut q = *q;
    let mut phi = plant.constraint(&q);
    if !finite(&phi) {
        return Err(ProjectionError::PlantNotFinite {
            what: "φ(q)",
            q: q.as_slice().to_vec(),
        });
    }
    let mut iterations = 0;
    while phi.amax() > PROJECTION_TOLERANCE * (1.0 + q.amax()) {
        let not_converged =
            |q: &SVector<f64, N>, phi: &SVector<f64, M>| ProjectionError::NotConverged {
                iterations,
                residual: phi.amax(),
                q: q.as_slice().to_vec(),
            };
        if iterations == PROJECTION_ITERATIONS {
            return Err(not_converged(&q, &phi));
        }
        let step = minimum_norm(plant, &q, &phi, iterations)?;
        let norm = phi.amax();
        let mut scale = 1.0;
        let mut accepted = None;
        for _ in 0..BACKTRACKS {
            let trial = q - step * scale;
            let trial_phi = plant.constraint(&trial);
            if finite(&trial_phi) && trial_phi.amax() < norm {
                accepted = Some((trial, trial_phi));
                break;
            }
            scale *= 0.5;
        }
        (q, phi) = accepted.ok_or_else(|| not_converged(&q, &phi))?;
        iterations += 1;
    }
    let j = jacobian(plant, &q)?;
    let normal = minimum_norm(plant, &q, &(j * q_dot), PROJECTION_ITERATIONS)?;
    Ok(ProjectedState {
        q,
        q_dot: q_dot - normal,
        iterations,
    })
}

/// An error unless every entry of the guessed `what` is finite.
fn check_guess<const N: usize>(
    what: &'static str,
    guess: &SVector<f64, N>,
) -> Result<(), ProjectionError> {
    match guess.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ProjectionError::NonFinite {
            what,
            index,
            value: guess[index],
        }),
        None => Ok(()),
    }
}

fn finite<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// `J(q)`, or an error if it is not finite.
fn jacobian<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
) -> Result<SMatrix<f64, M, N>, ProjectionError>
where
    Pl: Plant<f64, N, M> + ?Sized,
{
    let j = plant.jacobian(q);
    if finite(&j) {
        Ok(j)
    } else {
        Err(ProjectionError::PlantNotFinite {
            what: "J(q)",
            q: q.as_slice().to_vec(),
        })
    }
}

/// The minimum-norm solution `J⁺ r = Jᵀ (J Jᵀ)⁻¹ r` of `J(q) x = r`.
fn minimum_norm<Pl, const N: usize, const M: usize>(
    plant: &Pl,
    q: &SVector<f64, N>,
    r: &SVector<f64, M>,
    iteration: usize,
) -> Result<SVector<f64, N>, ProjectionError>
where
    Pl: Plant<f64, N, M> + ?Sized,
{
    let j = jacobian(plant, q)?;
    let singular = || ProjectionError::Singular {
        q: q.as_slice().to_vec(),
        iteration,
    };
    let y = Lu::new(&(j * j.transpose()))
        .and_then(|lu| lu.solve(r))
        .ok_or_else(singular)?;
    Ok(j.transpose() * y)
}

#[cfg(test)]
mod tests {
    use nalgebra::{SMatrix, SVector, Vector2, Vector3};

    use super::*;

    /// `φ(q) = [|q|² − 4, q3 − c]` in R³: a circle of radius 2 in the plane `q3 = c`
    /// (two constraints); `c` NaN makes the plant non-finite. Only `constraint` and
    /// `jacobian` matter for the projection.
    struct Ring {
        c: f64,
        /// Both rows equal (dependent constraints) when set.
        dependent: bool,
    }

    impl Plant<f64, 3, 2> for Ring {
        fn inertia(&self, _: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
            SMatrix::identity()
        }
        fn bias(&self, _: &Vector3<f64>, _: &Vector3<f64>) -> Vector3<f64> {
            Vector3::zeros()
        }
        fn constraint(&self, q: &Vector3<f64>) -> SVector<f64, 2> {
            let circle = q.x * q.x + q.y * q.y - 4.0;
            Vector2::new(circle, if self.dependent { circle } else { q.z - self.c })
        }
        fn jacobian(&self, q: &Vector3<f64>) -> SMatrix<f64, 2, 3> {
            let circle = [2.0 * q.x, 2.0 * q.y, 0.0];
            let plane = if self.dependent {
                circle
            } else {
                [0.0, 0.0, 1.0]
            };
            SMatrix::from_row_slice(&[circle, plane].concat())
        }
        fn jacobian_dot_qdot(&self, _: &Vector3<f64>, _: &Vector3<f64>) -> SVector<f64, 2> {
            Vector2::zeros()
        }
        fn contact_force(
            &self,
            _: &Vector3<f64>,
            _: &Vector3<f64>,
            _: &Vector3<f64>,
        ) -> SVector<f64, 2> {
            Vector2::zeros()
        }
        fn projector(&self, _: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
            SMatrix::identity()
        }
        fn projector_pinv(&self, _: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
            SMatrix::identity()
        }
        fn reduced_bias(&self, _: &Vector3<f64>, _: &Vector3<f64>) -> Vector3<f64> {
            Vector3::zeros()
        }
    }

    const RING: Ring = Ring {
        c: 0.5,
        dependent: false,
    };

    #[test]
    fn projects_onto_the_nearest_point_and_the_tangent() {
        let guess = Vector3::new(1.0, 1.0, 0.0);
        let state = project_state(&RING, &guess, &Vector3::new(1.0, 2.0, 3.0)).unwrap();
        // The nearest point of the ring: radius 2 along (1, 1), height 0.5.
        let nearest = Vector3::new(2f64.sqrt(), 2f64.sqrt(), 0.5);
        assert!((state.q - nearest).amax() < 1e-12, "{}", state.q);
        // (1, 2, 3) minus its components along (1, 1, 0)/√2 and (0, 0, 1).
        assert!((state.q_dot - Vector3::new(-0.5, 0.5, 0.0)).amax() < 1e-12);
        assert!(RING.constraint(&state.q).amax() < 1e-12);
        assert!((RING.jacobian(&state.q) * state.q_dot).amax() < 1e-12);
        assert!(state.iterations >= 3);
        // On the manifold already: nothing to do.
        let again = project_state(&RING, &state.q, &state.q_dot).unwrap();
        assert_eq!((again.q, again.iterations), (state.q, 0));
        assert!((again.q_dot - state.q_dot).amax() < 1e-15);
    }

    #[test]
    fn refuses_non_finite_guesses_entry_by_entry() {
        for index in 0..3 {
            for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut bad = Vector3::new(1.0, 1.0, 0.0);
                bad[index] = value;
                let error = project_state(&RING, &bad, &Vector3::zeros()).unwrap_err();
                assert!(matches!(
                    error,
                    ProjectionError::NonFinite { what: "q", index: i, value: v }
                        if i == index && v.to_bits() == value.to_bits()
                ));
                let error = project_state(&RING, &Vector3::x(), &bad).unwrap_err();
                assert!(matches!(
                    error,
                    ProjectionError::NonFinite { what: "q_dot", index: i, .. } if i == index
                ));
            }
        }
    }

    #[test]
    fn reports_a_non_finite_plant() {
        let plant = Ring {
            c: f64::NAN,
            dependent: false,
        };
        let error = project_state(&plant, &Vector3::x(), &Vector3::zeros()).unwrap_err();
        assert!(matches!(
            error,
            ProjectionError::PlantNotFinite { what: "φ(q)", .. }
        ));
        assert!(
            error
                .to_string()
                .starts_with("the plant's φ(q) is not finite at q = [1.0, 0.0, 0.0]")
        );
    }

    #[test]
    fn reports_a_rank_deficient_jacobian() {
        let plant = Ring {
            c: 0.0,
            dependent: true,
        };
        let error = project_state(&plant, &Vector3::x(), &Vector3::zeros()).unwrap_err();
        assert_eq!(
            error,
            ProjectionError::Singular {
                q: vec![1.0, 0.0, 0.0],
                iteration: 0
            }
        );
        // At the centre of the ring J = 0 in the first row.
        let error = project_state(&RING, &Vector3::zeros(), &Vector3::zeros()).unwrap_err();
        assert!(matches!(error, ProjectionError::Singular { .. }), "{error}");
    }

    #[test]
    fn reports_no_convergence_with_the_residual() {
        /// `φ(q) = q1² + 1`: no real solution; `|φ|` has its minimum 1 at `q1 = 0`.
        struct Unreachable;
        impl Plant<f64, 1, 1> for Unreachable {
            fn inertia(&self, _: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
                SMatrix::identity()
            }
            fn bias(&self, _: &SVector<f64, 1>, _: &SVector<f64, 1>) -> SVector<f64, 1> {
                SVector::zeros()
            }
            fn constraint(&self, q: &SVector<f64, 1>) -> SVector<f64, 1> {
                SVector::from([q[0] * q[0] + 1.0])
            }
            fn jacobian(&self, q: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
                SMatrix::from([[2.0 * q[0]]])
            }
            fn jacobian_dot_qdot(
                &self,
                _: &SVector<f64, 1>,
                _: &SVector<f64, 1>,
            ) -> SVector<f64, 1> {
                SVector::zeros()
            }
            fn contact_force(
                &self,
                _: &SVector<f64, 1>,
                _: &SVector<f64, 1>,
                _: &SVector<f64, 1>,
            ) -> SVector<f64, 1> {
                SVector::zeros()
            }
            fn projector(&self, _: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
                SMatrix::zeros()
            }
            fn projector_pinv(&self, _: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
                SMatrix::zeros()
            }
            fn reduced_bias(&self, _: &SVector<f64, 1>, _: &SVector<f64, 1>) -> SVector<f64, 1> {
                SVector::zeros()
            }
        }
        let error =
            project_state(&Unreachable, &SVector::from([0.7]), &SVector::zeros()).unwrap_err();
        let ProjectionError::NotConverged { residual, .. } = &error else {
            panic!("{error}");
        };
        assert!(*residual >= 1.0 && *residual < 1.49, "{error}");
        assert!(
            error
                .to_string()
                .starts_with("the projection onto the constraint manifold did not converge after"),
            "{error}"
        );
    }
}
