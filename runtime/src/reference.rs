//! The numeric reference: every quantity of the paper's models computed a second,
//! independent way from the declared expressions, as a test oracle for the code CasADi
//! derives.
//!
//! [`Reference`] wraps a plant's raw model ([`RawModel`], [`RawTangent`]) and implements
//! [`Plant`] and [`TransformedPlant`] for `f64`:
//!
//! - `M`, `F`, `φ`, `X2` by evaluating the declared expressions on `f64`;
//! - the Jacobians `J = ∂φ/∂q` and `D = ∂X/∂q` by forward-mode automatic
//!   differentiation ([`num_dual::jacobian`] on [`DualVec`]);
//! - the velocity terms `γ = J'q'` and `(∂(D q')/∂q) q'` as second directional
//!   derivatives `d²/dt² φ(q + t q')` at `t = 0` ([`num_dual::second_derivative`] on
//!   [`Dual2`]), so no `J'` matrix is ever formed;
//! - everything else (`λ`, `K`, `H`, `T`, `M̄`, `F̄`) with nalgebra LU solves, and `K⁺`
//!   with an SVD pseudo-inverse (not the closed form the generated code uses). The
//!   SVD is a one-sided Jacobi SVD of its own (module `svd`): nalgebra 0.35's general
//!   SVD can return factors that do not reproduce the matrix.
//!
//! It is slow (dynamic matrices, an SVD per call) and meant to be obviously right.
//! The LU factorisations run on nalgebra's dynamically sized matrices because its LU and
//! SVD need dimension arithmetic (`DimMin`) that cannot be proven for generic const
//! sizes; the results are copied back into the static types of the traits.
//!
//! # Example
//!
//! ```
//! use vsc_runtime::nalgebra::{SMatrix, SVector};
//! use vsc_runtime::reference::Reference;
//! use vsc_runtime::{DynamicsReader, ModelScalar, Plant, RawMatrices, RawModel};
//!
//! /// A unit point mass on the unit circle.
//! struct Circle;
//!
//! impl RawMatrices<2> for Circle {
//!     fn raw_inertia<S: ModelScalar>(&self, _q: [S; 2]) -> [[S; 2]; 2] {
//!         let (one, zero) = (S::from_f64(1.0), S::from_f64(0.0));
//!         [[one, zero], [zero, one]]
//!     }
//!     fn raw_bias<S: ModelScalar>(&self, _q: [S; 2], _qd: [S; 2]) -> [S; 2] {
//!         [S::from_f64(0.0); 2]
//!     }
//! }
//!
//! impl RawModel<2, 1> for Circle {
//!     fn raw_constraint<S: ModelScalar>(&self, q: [S; 2]) -> [S; 1] {
//!         [q[0] * q[0] + q[1] * q[1] - S::from_f64(1.0)]
//!     }
//!     fn read_dynamics<D: DynamicsReader<2>>(&self, reader: D) -> D::Output {
//!         reader.matrices(self)
//!     }
//! }
//!
//! let plant = Reference(&Circle);
//! let q = SVector::from([0.6, 0.8]);
//! let qd = SVector::from([-0.8, 0.6]);
//! let j: SMatrix<f64, 1, 2> = plant.jacobian(&q);
//! assert!((j[0] - 1.2).abs() < 1e-15 && (j[1] - 1.6).abs() < 1e-15);
//! // γ = J'q' = 2 |q'|²
//! assert!((plant.jacobian_dot_qdot(&q, &qd)[0] - 2.0).abs() < 1e-15);
//! ```

mod dynamics;
mod laws;
mod scalar;
mod svd;
#[cfg(test)]
mod tests;

use core::fmt;

use nalgebra::{Const, DMatrix, SMatrix, SVector};
use num_dual::{Dual2, DualVec};

use crate::{Plant, RawModel, RawTangent, TransformedPlant};
use svd::JacobiSvd;

/// The `num-dual` crate the reference differentiates with, re-exported so that callers
/// can name its dual numbers (every one the reference uses implements
/// [`ModelScalar`](crate::ModelScalar)) without depending on the same version
/// themselves.
pub use num_dual;

/// The relative threshold below which a singular value of `K` counts as zero in the
/// SVD pseudo-inverse `K⁺` ([`Plant::projector_pinv`] for [`Reference`]): a singular
/// value `σ` is inverted iff `σ > PINV_RELATIVE_TOLERANCE · σ_max`.
///
/// `K` is an oblique projector of rank `n − m` (eq. 6, `K² = K`, `K Jᵀ = 0`). Its `m`
/// zero singular values come out of the SVD at a few `ε · σ_max ≈ 1e-16 · σ_max`; its
/// `n − m` nonzero ones are at least `1` (in an orthonormal basis adapted to its range
/// a projector is `[[I, X], [0, 0]]`, with singular values `√(1 + σ_i(X)²)`). So a
/// threshold of `1e-10 · σ_max` separates the two whenever `‖K‖ = σ_max < 1e10`, far
/// beyond any plant the controllers can handle, while staying six orders of magnitude
/// above rounding.
pub const PINV_RELATIVE_TOLERANCE: f64 = 1e-10;

/// The numeric reference for a plant whose declared expressions `self.0` implements
/// [`RawModel`] (and [`RawTangent`]): [`Plant`] and [`TransformedPlant`] on `f64`,
/// computed by automatic differentiation and dense factorisations, independently of
/// CasADi.
///
/// It borrows the plant (the parameters live in the plant's own struct, and the same
/// value usually also implements the generated [`Plant`]), so that
/// `Reference(&plant).projector(&q)` and `plant.projector(&q)` can be compared side by
/// side.
///
/// Every method recomputes everything it needs from `q` and `q'`; nothing is cached.
///
/// # Panics
///
/// A method panics, with a message naming the quantity, when a matrix it must
/// factorise is singular: `M` (any quantity needing `M⁻¹`), `A = J M⁻¹ Jᵀ` (`λ`, `K`,
/// `K⁺`, `H`), `D = ∂X/∂q` (`T`, `M̄`, `F̄`); and [`Plant::projector_pinv`] panics when
/// the numerical rank of `K` is not `n − m` (see [`PINV_RELATIVE_TOLERANCE`]).
pub struct Reference<'a, Pl: ?Sized>(pub &'a Pl);

impl<Pl: ?Sized> Clone for Reference<'_, Pl> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<Pl: ?Sized> Copy for Reference<'_, Pl> {}

impl<Pl: ?Sized + fmt::Debug> fmt::Debug for Reference<'_, Pl> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Reference").field(&self.0).finish()
    }
}

/// `q` as the array the raw expressions take.
fn array<const N: usize>(v: &SVector<f64, N>) -> [f64; N] {
    core::array::from_fn(|i| v[i])
}

/// The value and Jacobian `∂f/∂q` of `f` at `q`, by forward-mode automatic
/// differentiation (one [`DualVec`] pass with `N` seed directions).
fn value_and_jacobian<const N: usize, const K: usize>(
    f: impl FnOnce([DualVec<f64, Const<N>>; N]) -> [DualVec<f64, Const<N>>; K],
    q: &SVector<f64, N>,
) -> (SVector<f64, K>, SMatrix<f64, K, N>) {
    num_dual::jacobian(
        |x: SVector<DualVec<f64, Const<N>>, N>| SVector::from(f(x.into())),
        q,
    )
}

/// The second directional derivative `d²/dt² f(q + t v)` at `t = 0`, that is
/// `(∂((∂f/∂q) v)/∂q) v`, by one [`Dual2`] pass.
fn second_directional_derivative<const N: usize, const K: usize>(
    f: impl Fn([Dual2<f64>; N]) -> [Dual2<f64>; K],
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> SVector<f64, K> {
    let along = num_dual::second_derivative(
        |t: Dual2<f64>| f(core::array::from_fn(|i| Dual2::from(q[i]) + t * v[i])),
        0.0,
    );
    SVector::from(along.map(|(_, _, d2)| d2))
}

/// A static matrix as a dynamic one (column-major copy).
fn dynamic<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, a.as_slice())
}

/// The solution `X` of `A X = B` by LU with partial pivoting.
///
/// # Panics
///
/// If `A` is singular, naming it as `what`.
fn solve<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, R>,
    b: &SMatrix<f64, R, C>,
    what: &str,
) -> SMatrix<f64, R, C> {
    crate::dense::solve(a, b).unwrap_or_else(|| panic!("vsc reference: {what} is singular: {a}"))
}

/// The pieces of eq. (5)-(6) at one `q`: `J`, `J M⁻¹`, and `A = J M⁻¹ Jᵀ`.
struct Projection<const N: usize, const M: usize> {
    jacobian: SMatrix<f64, M, N>,
    /// `J M⁻¹`, from `Mᵀ Z = Jᵀ` (the declared `M` need not be symmetric).
    jacobian_minv: SMatrix<f64, M, N>,
    /// `A = J M⁻¹ Jᵀ`.
    gram: SMatrix<f64, M, M>,
}

impl<const N: usize, const M: usize> Projection<N, M> {
    fn new<Pl: RawModel<N, M> + ?Sized>(plant: Reference<'_, Pl>, q: &SVector<f64, N>) -> Self {
        let inertia = plant.inertia(q);
        let jacobian = plant.jacobian(q);
        let jacobian_minv = solve(&inertia.transpose(), &jacobian.transpose(), "M(q)").transpose();
        let gram = jacobian_minv * jacobian.transpose();
        Self {
            jacobian,
            jacobian_minv,
            gram,
        }
    }

    /// `A⁻¹ B`.
    fn gram_solve<const C: usize>(&self, b: &SMatrix<f64, M, C>) -> SMatrix<f64, M, C> {
        solve(&self.gram, b, "A = J M⁻¹ Jᵀ")
    }

    /// `K = I − Jᵀ A⁻¹ J M⁻¹`, eq. (6).
    fn projector(&self) -> SMatrix<f64, N, N> {
        SMatrix::identity() - self.jacobian.transpose() * self.gram_solve(&self.jacobian_minv)
    }
}

impl<Pl, const N: usize, const M: usize> Plant<f64, N, M> for Reference<'_, Pl>
where
    Pl: RawModel<N, M> + ?Sized,
{
    /// `M(q)`, eq. (1): the declared one evaluated on `f64`, or `∂²T/∂q'²` of the
    /// declared energies by automatic differentiation.
    fn inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.0.read_dynamics(dynamics::InertiaAt(q))
    }

    /// `F(q, q')`, eq. (1): the declared one evaluated on `f64`, or Lagrange's
    /// `(∂²T/∂q'∂q) q' − ∂T/∂q + ∂V/∂q − Q` of the declared energies by automatic
    /// differentiation.
    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.0.read_dynamics(dynamics::BiasAt(q, qd))
    }

    /// The declared `φ(q)`, eq. (2), evaluated on `f64`.
    fn constraint(&self, q: &SVector<f64, N>) -> SVector<f64, M> {
        SVector::from(self.0.raw_constraint(array(q)))
    }

    /// `J = ∂φ/∂q` by forward-mode automatic differentiation of the declared `φ`.
    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        value_and_jacobian(|x| self.0.raw_constraint(x), q).1
    }

    /// `γ = J'q' = d²/dt² φ(q + t q')` at `t = 0` (eq. 4), a second directional
    /// derivative of the declared `φ` on [`Dual2`].
    fn jacobian_dot_qdot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, M> {
        second_directional_derivative(|x| self.0.raw_constraint(x), q, qd)
    }

    /// `λ = A⁻¹ (J M⁻¹ (F − u) − γ)` with `A = J M⁻¹ Jᵀ`, eq. (5), by LU solves.
    ///
    /// # Panics
    ///
    /// If `M` or `A` is singular.
    fn contact_force(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u: &SVector<f64, N>,
    ) -> SVector<f64, M> {
        let pieces = Projection::new(*self, q);
        let rhs = pieces.jacobian_minv * (self.bias(q, qd) - u) - self.jacobian_dot_qdot(q, qd);
        pieces.gram_solve(&rhs)
    }

    /// `K = I − Jᵀ A⁻¹ J M⁻¹`, eq. (6), by LU solves.
    ///
    /// # Panics
    ///
    /// If `M` or `A` is singular.
    fn projector(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        Projection::new(*self, q).projector()
    }

    /// `K⁺` for eq. (32), the Moore-Penrose pseudo-inverse of `K` by a one-sided
    /// Jacobi SVD (deliberately not the closed form of the generated code), inverting
    /// only the singular values above [`PINV_RELATIVE_TOLERANCE`]` · σ_max`.
    ///
    /// # Panics
    ///
    /// If `M` or `A` is singular, or if the numerical rank of `K` at that threshold is
    /// not `n − m`.
    fn projector_pinv(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let k = self.projector(q);
        let svd = JacobiSvd::new(&dynamic(&k));
        let threshold = PINV_RELATIVE_TOLERANCE * svd.largest();
        let rank = svd.rank(threshold);
        assert!(
            rank + M == N,
            "vsc reference: K has numerical rank {rank}, expected n - m = {}: {k}",
            N.saturating_sub(M)
        );
        SMatrix::from_column_slice(svd.pseudo_inverse(threshold).as_slice())
    }

    /// `H = K F + Jᵀ A⁻¹ γ`, eq. (6), so that `M q'' + H = K u` (eq. 7).
    ///
    /// # Panics
    ///
    /// If `M` or `A` is singular.
    fn reduced_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let pieces = Projection::new(*self, q);
        let gamma = self.jacobian_dot_qdot(q, qd);
        pieces.projector() * self.bias(q, qd)
            + pieces.jacobian.transpose() * pieces.gram_solve(&gamma)
    }
}

impl<Pl: ?Sized> Reference<'_, Pl> {
    /// `X(q) = [φ(q); X2(q)]` of eq. (8)-(10), on any scalar.
    fn coordinates<S, const N: usize, const M: usize, const P: usize>(&self, q: [S; N]) -> [S; N]
    where
        S: crate::ModelScalar,
        Pl: RawTangent<N, M, P>,
    {
        let () = <Self as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
        let phi = self.0.raw_constraint(q);
        let x2 = self.0.raw_tangent(q);
        core::array::from_fn(|i| if i < M { phi[i] } else { x2[i - M] })
    }

    /// `T'x' = −T · d²/dt² X(q + t q')` at `t = 0` (from `T D = I`), the velocity term
    /// of eq. (12).
    fn transform_dot_xdot<const N: usize, const M: usize, const P: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N>
    where
        Pl: RawTangent<N, M, P>,
    {
        let curvature = second_directional_derivative(|x| self.coordinates::<_, N, M, P>(x), q, qd);
        -(<Self as TransformedPlant<f64, N, M, P>>::transform(self, q) * curvature)
    }
}

impl<Pl, const N: usize, const M: usize, const P: usize> TransformedPlant<f64, N, M, P>
    for Reference<'_, Pl>
where
    Pl: RawTangent<N, M, P> + ?Sized,
{
    /// `x2 = X2(q)` and `x2' = (∂X2/∂q) q'` (eq. 8-10), the Jacobian of the declared
    /// `X2` by forward-mode automatic differentiation.
    fn chart(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SVector<f64, P>, SVector<f64, P>) {
        let () = <Self as TransformedPlant<f64, N, M, P>>::SIZES_AGREE;
        let (x2, d2) = value_and_jacobian(|x| self.0.raw_tangent(x), q);
        (x2, d2 * qd)
    }

    /// `T = D⁻¹` with `D = ∂X/∂q` (eq. 11) by automatic differentiation and an LU
    /// solve.
    ///
    /// # Panics
    ///
    /// If `D` is singular (the declared `X2` is not a chart at `q`).
    fn transform(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let d = value_and_jacobian(|x| self.coordinates::<_, N, M, P>(x), q).1;
        solve(&d, &SMatrix::identity(), "D = ∂X/∂q")
    }

    /// `M̄ = Tᵀ M T`, eq. (11).
    ///
    /// # Panics
    ///
    /// If `D = ∂X/∂q` is singular.
    fn transformed_inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let t = self.transform(q);
        t.transpose() * self.inertia(q) * t
    }

    /// `F̄ = Tᵀ (F + M T'x')`, eq. (12), with `T'x' = −T · d²/dt² X(q + t q')` at
    /// `t = 0`.
    ///
    /// # Panics
    ///
    /// If `D = ∂X/∂q` is singular.
    fn transformed_bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let t = self.transform(q);
        let tdot_xdot = self.transform_dot_xdot::<N, M, P>(q, qd);
        t.transpose() * (self.bias(q, qd) + self.inertia(q) * tdot_xdot)
    }
}
