//! Reference trajectories: desired position, velocity, acceleration and contact force.

use nalgebra::SVector;

use crate::Real;

/// The reference at one instant: desired position, velocity and acceleration of `L`
/// coordinates (the joints q for [`NsVsc`](super::NsVsc), the free coordinates x2 for
/// [`TVsc`](super::TVsc) and [`Ctc`](super::Ctc)) and the desired contact force λ_d
/// of the `M` constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample<R: Real, const L: usize, const M: usize> {
    /// Desired position (q_d or x2d).
    pub position: SVector<R, L>,
    /// Desired velocity.
    pub velocity: SVector<R, L>,
    /// Desired acceleration.
    pub acceleration: SVector<R, L>,
    /// Desired contact force λ_d.
    pub force: SVector<R, M>,
}

/// A reference trajectory: the sample at time `t`.
///
/// `L` is the length of the reference (`P` for the free coordinates of T-VSC and CTC,
/// `N` for NS-VSC's joint reference), `M` that of the desired contact force. Ready-made:
/// [`PaperTrajectory`], [`crate::ConstantTrajectory`], [`crate::LinearTrajectory`],
/// [`crate::MinimumJerkTrajectory`].
///
/// # Example
///
/// ```
/// use vsc_runtime::nalgebra::Vector1;
/// use vsc_runtime::{ReferenceSample, Trajectory};
///
/// /// x2d = sin t, pressing with 5 N.
/// struct Wave;
///
/// impl Trajectory<f64, 1, 1> for Wave {
///     fn sample(&self, t: f64) -> ReferenceSample<f64, 1, 1> {
///         ReferenceSample {
///             position: Vector1::new(t.sin()),
///             velocity: Vector1::new(t.cos()),
///             acceleration: Vector1::new(-t.sin()),
///             force: Vector1::new(5.0),
///         }
///     }
/// }
///
/// assert_eq!(Wave.sample(0.0).velocity[0], 1.0);
/// ```
pub trait Trajectory<R: Real, const L: usize, const M: usize> {
    /// The reference at time `t`.
    fn sample(&self, t: R) -> ReferenceSample<R, L, M>;
}

/// The paper's Example trajectory: q2d = t/2 − 1, q1d = q2d², λ_d = 3.
///
/// It is both a joint trajectory (`L = 2`: q_d = (q2d², q2d)) and a trajectory of the
/// free coordinate x2 = q2 (`L = 1`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PaperTrajectory;

impl PaperTrajectory {
    /// The desired contact force of the Example.
    pub const FORCE: f64 = 3.0;
}

impl<R: Real> Trajectory<R, 1, 1> for PaperTrajectory {
    /// x2d = q2d = t/2 − 1, x2d' = 1/2, x2d'' = 0; λ_d = 3.
    fn sample(&self, t: R) -> ReferenceSample<R, 1, 1> {
        let half = R::from_f64(0.5);
        ReferenceSample {
            position: SVector::from([half * t - R::from_f64(1.0)]),
            velocity: SVector::from([half]),
            acceleration: SVector::from([R::from_f64(0.0)]),
            force: SVector::from([R::from_f64(Self::FORCE)]),
        }
    }
}

impl<R: Real> Trajectory<R, 2, 1> for PaperTrajectory {
    /// q_d = (q2d², q2d), q_d' = (2 q2d q2d', q2d'), q_d'' = (2 q2d'², 0); λ_d = 3.
    fn sample(&self, t: R) -> ReferenceSample<R, 2, 1> {
        let x = <Self as Trajectory<R, 1, 1>>::sample(self, t);
        let (q2, dq2) = (x.position[0], x.velocity[0]);
        let two = R::from_f64(2.0);
        ReferenceSample {
            position: SVector::from([q2 * q2, q2]),
            velocity: SVector::from([two * q2 * dq2, dq2]),
            acceleration: SVector::from([two * dq2 * dq2, R::from_f64(0.0)]),
            force: x.force,
        }
    }
}
