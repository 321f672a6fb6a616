//! Control laws as the simulator sees them: `u = u0 + B λ` at (t, q, q'), with the
//! controller's own states.

use nalgebra::{SMatrix, SVector};

use crate::{Ctc, CtcGains, NsVsc, NsVscGains, TVsc, TVscGains, Trajectory};

/// A control law closed around the plant: affine in the measured contact force,
/// `u = u0 + B λ`, with `K` internal states (the integral of x2 − x2d for the integral
/// surface) whose rates it gives.
pub trait Law<const N: usize, const M: usize> {
    /// The number of internal states.
    fn internal_len(&self) -> usize {
        0
    }

    /// `(u0, B)` with `u = u0 + B λ` at time `t`.
    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>);

    /// The rates of the internal states into `rates` (of length [`Law::internal_len`]).
    fn internal_rates(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _rates: &mut [f64],
    ) {
    }
}

/// A prescribed input `u(t)`, independent of the state and the force.
pub struct OpenLoop<F>(pub F);

impl<F, const N: usize, const M: usize> Law<N, M> for OpenLoop<F>
where
    F: Fn(f64) -> SVector<f64, N>,
{
    fn affine(
        &self,
        t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        ((self.0)(t), SMatrix::zeros())
    }
}

/// McClamroch and Wang's computed torque controller with a nominal `plant` tracking
/// `trajectory`.
pub struct CtcLaw<Pl, T, const M: usize, const P: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// The gains.
    pub gains: CtcGains<f64, M, P>,
    /// The reference x2d(t), λ_d(t).
    pub trajectory: T,
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> Law<N, M> for CtcLaw<Pl, T, M, P>
where
    Pl: Ctc<f64, N, M, P>,
    T: Trajectory<f64, P, M>,
{
    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        let zero = SVector::zeros();
        (
            self.plant.ctc(q, qd, &zero, &reference, &self.gains),
            self.plant
                .ctc_force_sensitivity(q, qd, &zero, &reference, &self.gains),
        )
    }
}

/// Theorem 2 / Corollary 3 with a nominal `plant` tracking `trajectory`; its internal
/// states are ∫(x2 − x2d) dt.
pub struct TVscLaw<Pl, T, const M: usize, const P: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// Gains and switching bounds.
    pub gains: TVscGains<f64, M, P>,
    /// The reference x2d(t), λ_d(t).
    pub trajectory: T,
}

impl<Pl, T, const N: usize, const M: usize, const P: usize> Law<N, M> for TVscLaw<Pl, T, M, P>
where
    Pl: TVsc<f64, N, M, P>,
    T: Trajectory<f64, P, M>,
{
    fn internal_len(&self) -> usize {
        P
    }

    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        let integral = SVector::from_fn(|i, _| internal.get(i).copied().unwrap_or(0.0));
        let zero = SVector::zeros();
        let u0 = self
            .plant
            .t_vsc(q, qd, &zero, &reference, &integral, &self.gains);
        let b =
            self.plant
                .t_vsc_force_sensitivity(q, qd, &zero, &reference, &integral, &self.gains);
        (u0, b)
    }

    fn internal_rates(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>, rates: &mut [f64]) {
        let reference = self.trajectory.sample(t);
        let (x2, _) = self.plant.chart(q, qd);
        for (i, rate) in rates.iter_mut().enumerate().take(P) {
            *rate = x2[i] - reference.position[i];
        }
    }
}

/// Theorem 1 with a nominal `plant` tracking the joint trajectory `trajectory`; it does
/// not feed back the force (B = 0).
pub struct NsVscLaw<Pl, T, const N: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// Gains and switching bounds.
    pub gains: NsVscGains<f64, N>,
    /// The reference q_d(t).
    pub trajectory: T,
}

impl<Pl, T, const N: usize, const M: usize> Law<N, M> for NsVscLaw<Pl, T, N>
where
    Pl: NsVsc<f64, N, M>,
    T: Trajectory<f64, N, M>,
{
    fn affine(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        _internal: &[f64],
    ) -> (SVector<f64, N>, SMatrix<f64, N, M>) {
        let reference = self.trajectory.sample(t);
        (
            self.plant.ns_vsc(q, qd, &reference, &self.gains),
            SMatrix::zeros(),
        )
    }
}
