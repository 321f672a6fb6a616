//! The paper's control laws on the numeric reference: [`NsVsc`] (Theorem 1), [`TVsc`]
//! (Theorem 2, Corollary 3) and [`Ctc`] (McClamroch and Wang) for [`Reference`].
//!
//! Each law is written out plainly with nalgebra from the reference's own plant
//! quantities, independently of CasADi: `M⁰`, `H⁰` and `K⁺` (an SVD pseudo-inverse)
//! of [`Plant`], `T`, `M̄⁰`, `F̄⁰` and `x2` of [`TransformedPlant`], `D = ∂X/∂q` by
//! automatic differentiation of the declared `X = [φ; X2]`, and the selection matrices
//! `E1 = [I_m 0]`, `E2 = [0 I_(n−m)]` as explicit matrices.

use nalgebra::{SMatrix, SVector};

use super::{Reference, value_and_jacobian};
use crate::{
    Ctc, CtcGains, NsVsc, NsVscGains, Plant, RawModel, RawTangent, ReferenceSample, TVsc,
    TVscGains, TransformedPlant,
};

use crate::control::BOUNDARY_LAYER_FLOOR as EPSILON_FLOOR;

/// The saturation function of eq. (30), `sat(z) = min(1, max(−1, z))`.
#[expect(
    clippy::manual_clamp,
    reason = "the law's literal form; `clamp` would propagate NaN where fmin/fmax do not"
)]
fn sat(z: f64) -> f64 {
    f64::min(1.0, f64::max(-1.0, z))
}

/// The boundary layer width of eq. (29) for the tracking error `e`,
/// `ε = max(max(ε1, ε2 |e|), EPSILON_FLOOR)`.
fn layer(epsilon1: f64, epsilon2: f64, e: f64) -> f64 {
    f64::max(f64::max(epsilon1, epsilon2 * e.abs()), EPSILON_FLOOR)
}

/// `E1 = [I_m 0]` (m x n), which selects the constraint coordinates `x1 = φ` of `x`.
fn e1<const N: usize, const M: usize>() -> SMatrix<f64, M, N> {
    SMatrix::from_fn(|i, j| if i == j { 1.0 } else { 0.0 })
}

/// `E2 = [0 I_(n−m)]` ((n − m) x n), which selects the free coordinates `x2` of `x`.
fn e2<const N: usize, const M: usize, const P: usize>() -> SMatrix<f64, P, N> {
    SMatrix::from_fn(|i, j| if j == M + i { 1.0 } else { 0.0 })
}

impl<Pl: ?Sized> Reference<'_, Pl> {
    /// `D = ∂X/∂q` with `X = [φ; X2]` (eq. 8-11), by forward-mode automatic
    /// differentiation of the declared expressions: the matrix whose LU inverse is
    /// [`TransformedPlant::transform`], `T = D⁻¹`.
    fn chart_jacobian<const N: usize, const M: usize, const P: usize>(
        &self,
        q: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N>
    where
        Pl: RawTangent<N, M, P>,
    {
        value_and_jacobian(|x| self.coordinates::<_, N, M, P>(x), q).1
    }

    /// `u = Dᵀ (Tᵀ u)` for the common form of eq. (35) and eq. (59),
    /// `Tᵀ u = E1ᵀ G_f (λ − λ_d) − E1ᵀ λ_d + F̄⁰ + M̄⁰ E2ᵀ a`, where `a` is `u_N` of
    /// eq. (47)/(66) for the variable structure controller and the computed-torque
    /// acceleration for eq. (59). It uses `Tᵀ Jᵀ = E1ᵀ` (`J T = E1` since `φ = x1`).
    ///
    /// # Panics
    ///
    /// If `D = ∂X/∂q` is singular.
    fn transformed_law<const N: usize, const M: usize, const P: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        lambda: &SVector<f64, M>,
        lambda_d: &SVector<f64, M>,
        g_f: &SMatrix<f64, M, M>,
        a: &SVector<f64, P>,
    ) -> SVector<f64, N>
    where
        Pl: RawTangent<N, M, P>,
    {
        let (e1, e2) = (e1::<N, M>(), e2::<N, M, P>());
        let t_u = e1.transpose() * g_f * (lambda - lambda_d) - e1.transpose() * lambda_d
            + self.transformed_bias(q, qd)
            + self.transformed_inertia(q) * e2.transpose() * a;
        self.chart_jacobian::<N, M, P>(q).transpose() * t_u
    }

    /// `B = ∂u/∂λ = Dᵀ E1ᵀ G_f` of eq. (35) and eq. (59).
    fn transformed_force_sensitivity<const N: usize, const M: usize, const P: usize>(
        &self,
        q: &SVector<f64, N>,
        g_f: &SMatrix<f64, M, M>,
    ) -> SMatrix<f64, N, M>
    where
        Pl: RawTangent<N, M, P>,
    {
        self.chart_jacobian::<N, M, P>(q).transpose() * e1::<N, M>().transpose() * g_f
    }
}

/// Theorem 1 on the reference: eq. (27) for `R` and eq. (32) for `u = K⁺ R`, with
/// `M⁰ = M(q)` and `H⁰ = H(q, q')` of the wrapped (nominal) model and `K⁺` the
/// reference's SVD pseudo-inverse.
impl<Pl, const N: usize, const M: usize> NsVsc<f64, N, M> for Reference<'_, Pl>
where
    Pl: RawModel<N, M> + ?Sized,
{
    /// `u = K⁺ R` (eq. 32), `R` of eq. (27) with `S = C e + e'`, `e = q − q_d`,
    /// `b = C e' − q_d''`, `ε_i = max(max(ε1, ε2 |e_i|), 1e-30)` (eq. 29) and
    /// `sat(z) = min(1, max(−1, z))` (eq. 30).
    ///
    /// # Panics
    ///
    /// If `M` or `A = J M⁻¹ Jᵀ` is singular, or `K` does not have numerical rank
    /// `n − m` (see [`Reference`]).
    fn ns_vsc(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        reference: &ReferenceSample<f64, N, M>,
        gains: &NsVscGains<f64, N>,
    ) -> SVector<f64, N> {
        let e = q - reference.position;
        let e_dot = qd - reference.velocity;
        let s = gains.c.component_mul(&e) + e_dot;
        let b = gains.c.component_mul(&e_dot) - reference.acceleration;
        let m0_b = self.inertia(q) * b;
        let h0 = self.reduced_bias(q, qd);
        let r = SVector::<f64, N>::from_fn(|i, _| {
            let epsilon = layer(gains.epsilon1, gains.epsilon2, e[i]);
            let n_hat: f64 = gains.n_hat.row(i).sum();
            let switching: f64 = (0..N)
                .map(|j| gains.m_hat[(i, j)] * b[j].abs())
                .sum::<f64>()
                + gains.h_hat[i];
            -m0_b[i] + h0[i] - s[i] * n_hat / 2.0 - sat(s[i] / epsilon) * switching
        });
        self.projector_pinv(q) * r
    }
}

/// Theorem 2 and Corollary 3 on the reference: eq. (35) with `u_N` of eq. (47)
/// (integral surface, eq. 43) or eq. (66) (proportional surface, eq. 64).
impl<Pl, const N: usize, const M: usize, const P: usize> TVsc<f64, N, M, P> for Reference<'_, Pl>
where
    Pl: RawTangent<N, M, P> + ?Sized,
{
    /// `u = Dᵀ (Tᵀ u)`, `Tᵀ u = E1ᵀ G_f (λ − λ_d) − E1ᵀ λ_d + F̄⁰ + M̄⁰ E2ᵀ u_N`
    /// (eq. 35), `u_N = x2d'' − k C e' − ι C² e − Ŵ ∘ sat(S/ε)` with `e = x2 − x2d`,
    /// `ι` the surface weight ([`Surface::weight`](crate::Surface::weight)), `k = 1 + ι`,
    /// `S = e' + k C e + ι C² ∫e` and `ε_i = max(max(ε1, ε2 |e_i|), 1e-30)`.
    ///
    /// # Panics
    ///
    /// If `D = ∂X/∂q` is singular.
    fn t_vsc(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        lambda: &SVector<f64, M>,
        reference: &ReferenceSample<f64, P, M>,
        integral: &SVector<f64, P>,
        gains: &TVscGains<f64, M, P>,
    ) -> SVector<f64, N> {
        let iota: f64 = gains.surface.weight();
        let k = 1.0 + iota;
        let (x2, x2_dot) = self.chart(q, qd);
        let e = x2 - reference.position;
        let e_dot = x2_dot - reference.velocity;
        let c = &gains.c;
        let c2 = c.component_mul(c);
        let s = e_dot + k * c.component_mul(&e) + iota * c2.component_mul(integral);
        let switching = SVector::<f64, P>::from_fn(|i, _| {
            gains.w_hat[i] * sat(s[i] / layer(gains.epsilon1, gains.epsilon2, e[i]))
        });
        let u_n = reference.acceleration
            - k * c.component_mul(&e_dot)
            - iota * c2.component_mul(&e)
            - switching;
        self.transformed_law(q, qd, lambda, &reference.force, &gains.g_f, &u_n)
    }

    /// `B = Dᵀ E1ᵀ G_f`: only the term `E1ᵀ G_f λ` of eq. (35) depends on `λ`.
    fn t_vsc_force_sensitivity(
        &self,
        q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _lambda: &SVector<f64, M>,
        _reference: &ReferenceSample<f64, P, M>,
        _integral: &SVector<f64, P>,
        gains: &TVscGains<f64, M, P>,
    ) -> SMatrix<f64, N, M> {
        self.transformed_force_sensitivity::<N, M, P>(q, &gains.g_f)
    }
}

/// McClamroch and Wang's computed torque controller on the reference, eq. (59).
impl<Pl, const N: usize, const M: usize, const P: usize> Ctc<f64, N, M, P> for Reference<'_, Pl>
where
    Pl: RawTangent<N, M, P> + ?Sized,
{
    /// `u = Dᵀ (Tᵀ u)` with eq. (59):
    ///
    /// ```text
    /// Tᵀ u = M̄⁰ E2ᵀ [x2d'' + G_v ∘ (x2d' − x2') + G_d ∘ (x2d − x2)] − E1ᵀ λ_d + F̄⁰
    ///        + E1ᵀ G_f (λ − λ_d)
    /// ```
    ///
    /// # Panics
    ///
    /// If `D = ∂X/∂q` is singular.
    fn ctc(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        lambda: &SVector<f64, M>,
        reference: &ReferenceSample<f64, P, M>,
        gains: &CtcGains<f64, M, P>,
    ) -> SVector<f64, N> {
        let (x2, x2_dot) = self.chart(q, qd);
        let v = reference.acceleration
            + gains.g_v.component_mul(&(reference.velocity - x2_dot))
            + gains.g_d.component_mul(&(reference.position - x2));
        self.transformed_law(q, qd, lambda, &reference.force, &gains.g_f, &v)
    }

    /// `B = Dᵀ E1ᵀ G_f`: only the term `E1ᵀ G_f λ` of eq. (59) depends on `λ`.
    fn ctc_force_sensitivity(
        &self,
        q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _lambda: &SVector<f64, M>,
        _reference: &ReferenceSample<f64, P, M>,
        gains: &CtcGains<f64, M, P>,
    ) -> SMatrix<f64, N, M> {
        self.transformed_force_sensitivity::<N, M, P>(q, &gains.g_f)
    }
}

#[cfg(test)]
mod faults;
#[cfg(test)]
mod tests;
