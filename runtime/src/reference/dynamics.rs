//! `M(q)` and `F(q, q')` of eq. (1) from the dynamics as declared: evaluated when the
//! user wrote them out, and from Lagrange's equations by automatic differentiation
//! when the user declared energies (`num-dual`, independently of CasADi's symbolic
//! derivatives).

use nalgebra::{Const, SMatrix, SVector};
use num_dual::{Dual2Vec, DualVec, HyperDualVec};

use super::array;
use crate::{DynamicsReader, RawEnergies, RawMatrices};

/// A vector of hyper-dual numbers that carry derivatives in `q` and in `q'`.
type Mixed<const N: usize> = SVector<HyperDualVec<f64, Const<N>, Const<N>>, N>;

/// Reads `M(q)`.
pub(super) struct InertiaAt<'a, const N: usize>(pub &'a SVector<f64, N>);

impl<const N: usize> DynamicsReader<N> for InertiaAt<'_, N> {
    type Output = SMatrix<f64, N, N>;

    /// The declared `M(q)` on `f64`.
    fn matrices<D: RawMatrices<N> + ?Sized>(self, dynamics: &D) -> Self::Output {
        let rows = dynamics.raw_inertia(array(self.0));
        SMatrix::from_fn(|i, j| rows[i][j])
    }

    /// `M = ∂²T/∂q'²`, the Hessian of the declared `T` in `q'` (at `q' = 0`: for a `T`
    /// quadratic in `q'` it is the same everywhere), by one [`Dual2Vec`] pass.
    fn energies<D: RawEnergies<N> + ?Sized>(self, dynamics: &D) -> Self::Output {
        let q = self.0;
        num_dual::hessian(
            |qd: SVector<Dual2Vec<f64, Const<N>>, N>| {
                dynamics.raw_kinetic(array(q).map(Dual2Vec::from_re), qd.into())
            },
            &SVector::zeros(),
        )
        .2
    }
}

/// Reads `F(q, q')`.
pub(super) struct BiasAt<'a, const N: usize>(pub &'a SVector<f64, N>, pub &'a SVector<f64, N>);

impl<const N: usize> DynamicsReader<N> for BiasAt<'_, N> {
    type Output = SVector<f64, N>;

    /// The declared `F(q, q')` on `f64`.
    fn matrices<D: RawMatrices<N> + ?Sized>(self, dynamics: &D) -> Self::Output {
        SVector::from(dynamics.raw_bias(array(self.0), array(self.1)))
    }

    /// Lagrange's `F = (∂²T/∂q'∂q) q' − ∂T/∂q + ∂V/∂q − Q`: the mixed derivatives of
    /// `T` by one [`HyperDualVec`] pass over `(q, q')`, `∂V/∂q` by one gradient pass.
    fn energies<D: RawEnergies<N> + ?Sized>(self, dynamics: &D) -> Self::Output {
        let (q, qd) = (self.0, self.1);
        let (_, dt_dq, _, d2t_dq_dqd) = num_dual::partial_hessian(
            |(q, qd): (Mixed<N>, Mixed<N>)| dynamics.raw_kinetic(q.into(), qd.into()),
            (q, qd),
        );
        let (_, dv_dq) = num_dual::gradient(
            |q: SVector<DualVec<f64, Const<N>>, N>| dynamics.raw_potential(q.into()),
            q,
        );
        let forces = SVector::from(dynamics.raw_forces(array(q), array(qd)));
        // (∂²T/∂q'∂q) q' has entries Σ_j ∂²T/∂q'_i∂q_j q'_j; the matrix holds ∂²T/∂q_j∂q'_i.
        d2t_dq_dqd.transpose() * qd - dt_dq + dv_dq - forces
    }
}
