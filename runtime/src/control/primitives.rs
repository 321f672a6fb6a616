//! Reference trajectory primitives: hold a point ([`ConstantTrajectory`]), move at
//! constant velocity ([`LinearTrajectory`]) or along the minimum-jerk quintic
//! ([`MinimumJerkTrajectory`]) between two points, each with a constant contact force.

use core::fmt;

use nalgebra::SVector;

use super::trajectory::{ReferenceSample, Trajectory};
use crate::Real;

/// Why a trajectory primitive could not be built.
///
/// # Example
///
/// ```
/// use vsc_runtime::nalgebra::SVector;
/// use vsc_runtime::{LinearTrajectory, TrajectoryError};
///
/// let error = LinearTrajectory::new(
///     SVector::from([0.0]),
///     SVector::from([1.0]),
///     0.0,
///     SVector::from([3.0]),
/// )
/// .unwrap_err();
/// assert_eq!(error, TrajectoryError::Duration(0.0));
/// assert_eq!(
///     error.to_string(),
///     "the duration of a trajectory must be a finite number > 0, not 0"
/// );
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// The duration is not a finite number above zero.
    Duration(f64),
    /// An entry of a point or of the force is NaN or infinite.
    NotFinite {
        /// `"position"`, `"from"`, `"to"` or `"force"`.
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Duration(duration) => write!(
                f,
                "the duration of a trajectory must be a finite number > 0, not {duration}"
            ),
            Self::NotFinite { what, index, value } => write!(
                f,
                "entry {index} of the trajectory's `{what}` is {value}: give finite values"
            ),
        }
    }
}

impl core::error::Error for TrajectoryError {}

/// An error unless every entry of `what` is finite.
fn check_finite<R: Real, const L: usize>(
    what: &'static str,
    v: &SVector<R, L>,
) -> Result<(), TrajectoryError> {
    match v.iter().position(|x| !x.to_f64().is_finite()) {
        Some(index) => Err(TrajectoryError::NotFinite {
            what,
            index,
            value: v[index].to_f64(),
        }),
        None => Ok(()),
    }
}

/// An error unless `duration` is finite and above zero.
fn check_duration<R: Real>(duration: R) -> Result<(), TrajectoryError> {
    let d = duration.to_f64();
    if d.is_finite() && d > 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::Duration(d))
    }
}

/// Hold `position` (zero velocity and acceleration) and command `force`, at all times.
///
/// # Example
///
/// ```
/// use vsc_runtime::nalgebra::SVector;
/// use vsc_runtime::{ConstantTrajectory, Trajectory};
///
/// let hold = ConstantTrajectory::new(SVector::from([0.6]), SVector::from([5.0]))?;
/// let sample = hold.sample(2.0);
/// assert_eq!(sample.position[0], 0.6);
/// assert_eq!(sample.velocity[0], 0.0);
/// assert_eq!(sample.force[0], 5.0);
/// # Ok::<(), vsc_runtime::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTrajectory<R: Real, const L: usize, const M: usize> {
    position: SVector<R, L>,
    force: SVector<R, M>,
}

impl<R: Real, const L: usize, const M: usize> ConstantTrajectory<R, L, M> {
    /// Hold `position`, commanding `force`.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::NotFinite`] if an entry is NaN or infinite.
    ///
    /// # Example
    ///
    /// ```
    /// use vsc_runtime::nalgebra::SVector;
    /// use vsc_runtime::ConstantTrajectory;
    ///
    /// let hold = ConstantTrajectory::new(SVector::from([0.6, 1.0]), SVector::from([5.0]));
    /// assert!(hold.is_ok());
    /// let bad = ConstantTrajectory::new(SVector::from([0.6, f64::NAN]), SVector::from([5.0]));
    /// assert!(bad.is_err());
    /// ```
    pub fn new(position: SVector<R, L>, force: SVector<R, M>) -> Result<Self, TrajectoryError> {
        check_finite("position", &position)?;
        check_finite("force", &force)?;
        Ok(Self { position, force })
    }
}

impl<R: Real, const L: usize, const M: usize> Trajectory<R, L, M> for ConstantTrajectory<R, L, M> {
    fn sample(&self, _t: R) -> ReferenceSample<R, L, M> {
        ReferenceSample {
            position: self.position,
            velocity: SVector::from_element(R::from_f64(0.0)),
            acceleration: SVector::from_element(R::from_f64(0.0)),
            force: self.force,
        }
    }
}

/// The common part of the moves: from `from` at `t = 0` to `to` at `t = duration`,
/// holding `from` before and `to` after.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Move<R: Real, const L: usize, const M: usize> {
    from: SVector<R, L>,
    to: SVector<R, L>,
    duration: R,
    force: SVector<R, M>,
}

impl<R: Real, const L: usize, const M: usize> Move<R, L, M> {
    fn new(
        from: SVector<R, L>,
        to: SVector<R, L>,
        duration: R,
        force: SVector<R, M>,
    ) -> Result<Self, TrajectoryError> {
        check_finite("from", &from)?;
        check_finite("to", &to)?;
        check_duration(duration)?;
        check_finite("force", &force)?;
        Ok(Self {
            from,
            to,
            duration,
            force,
        })
    }

    /// `τ = t / duration` clamped to `[0, 1]`; NaN for a NaN `t` (which then reaches
    /// every output, where the law or the simulator reports it, rather than silently
    /// holding a point as `Real::max` would: it ignores NaN).
    fn phase(&self, t: R) -> R {
        let (zero, one) = (R::from_f64(0.0), R::from_f64(1.0));
        let tau = t / self.duration;
        if tau < zero {
            zero
        } else if tau > one {
            one
        } else {
            tau
        }
    }

    /// The sample with path parameter `s` and its time derivatives `ds`, `dds` (with
    /// respect to `τ`).
    fn sample(&self, s: R, ds: R, dds: R) -> ReferenceSample<R, L, M> {
        let span = |i: usize| self.to[i] - self.from[i];
        let rate = R::from_f64(1.0) / self.duration;
        ReferenceSample {
            position: SVector::from_fn(|i, _| self.from[i] + span(i) * s),
            velocity: SVector::from_fn(|i, _| span(i) * (ds * rate)),
            acceleration: SVector::from_fn(|i, _| span(i) * (dds * rate * rate)),
            force: self.force,
        }
    }
}

/// From `from` to `to` at constant velocity `(to − from) / duration` over
/// `0 ≤ t < duration`, holding `from` before and `to` after (zero acceleration; the
/// velocity jumps at both ends), commanding `force` throughout. A NaN `t` gives NaN
/// samples.
///
/// # Example
///
/// ```
/// use vsc_runtime::nalgebra::SVector;
/// use vsc_runtime::{LinearTrajectory, Trajectory};
///
/// let ramp = LinearTrajectory::new(
///     SVector::from([0.4_f64]),
///     SVector::from([0.8]),
///     2.0,
///     SVector::from([5.0]),
/// )?;
/// let middle = ramp.sample(1.0);
/// assert!((middle.position[0] - 0.6).abs() < 1e-15);
/// assert!((middle.velocity[0] - 0.2).abs() < 1e-15);
/// let after = ramp.sample(3.0);
/// assert_eq!((after.position[0], after.velocity[0]), (0.8, 0.0));
/// # Ok::<(), vsc_runtime::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearTrajectory<R: Real, const L: usize, const M: usize> {
    path: Move<R, L, M>,
}

impl<R: Real, const L: usize, const M: usize> LinearTrajectory<R, L, M> {
    /// From `from` at `t = 0` to `to` at `t = duration`, commanding `force`.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::Duration`] unless `duration` is finite and above zero;
    /// [`TrajectoryError::NotFinite`] if an entry of a point or of the force is not
    /// finite.
    ///
    /// # Example
    ///
    /// ```
    /// use vsc_runtime::nalgebra::SVector;
    /// use vsc_runtime::LinearTrajectory;
    ///
    /// let ramp = LinearTrajectory::new(
    ///     SVector::from([0.0_f32, 1.0]),
    ///     SVector::from([1.0, 1.0]),
    ///     0.5,
    ///     SVector::<f32, 0>::zeros(),
    /// );
    /// assert!(ramp.is_ok());
    /// ```
    pub fn new(
        from: SVector<R, L>,
        to: SVector<R, L>,
        duration: R,
        force: SVector<R, M>,
    ) -> Result<Self, TrajectoryError> {
        Ok(Self {
            path: Move::new(from, to, duration, force)?,
        })
    }
}

impl<R: Real, const L: usize, const M: usize> Trajectory<R, L, M> for LinearTrajectory<R, L, M> {
    fn sample(&self, t: R) -> ReferenceSample<R, L, M> {
        let s = self.path.phase(t);
        let resting = t < R::from_f64(0.0) || t >= self.path.duration;
        let ds = R::from_f64(match (t.to_f64().is_nan(), resting) {
            (true, _) => f64::NAN,
            (false, true) => 0.0,
            (false, false) => 1.0,
        });
        self.path.sample(s, ds, R::from_f64(0.0))
    }
}

/// From `from` to `to` along the minimum-jerk quintic over `0 ≤ t ≤ duration`:
/// `from + (to − from) s(τ)`, `τ = t / duration`, `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, with
/// zero velocity and acceleration at both ends (so the reference is twice continuously
/// differentiable, holding `from` before and `to` after), commanding `force`
/// throughout. The peak speed is `1.875 |to − from| / duration`, at `τ = 1/2`. A NaN
/// `t` gives NaN samples.
///
/// # Example
///
/// ```
/// use vsc_runtime::nalgebra::SVector;
/// use vsc_runtime::{MinimumJerkTrajectory, Trajectory};
///
/// let reach = MinimumJerkTrajectory::new(
///     SVector::from([0.4_f64]),
///     SVector::from([0.8]),
///     2.0,
///     SVector::from([5.0]),
/// )?;
/// let (start, middle, end) = (reach.sample(0.0), reach.sample(1.0), reach.sample(2.0));
/// assert_eq!((start.velocity[0], start.acceleration[0]), (0.0, 0.0));
/// assert!((middle.position[0] - 0.6).abs() < 1e-15);
/// assert!((middle.velocity[0] - 1.875 * 0.4 / 2.0).abs() < 1e-15);
/// assert_eq!((end.position[0], end.velocity[0], end.acceleration[0]), (0.8, 0.0, 0.0));
/// # Ok::<(), vsc_runtime::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinimumJerkTrajectory<R: Real, const L: usize, const M: usize> {
    path: Move<R, L, M>,
}

impl<R: Real, const L: usize, const M: usize> MinimumJerkTrajectory<R, L, M> {
    /// From `from` at `t = 0` to `to` at `t = duration`, commanding `force`.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::Duration`] unless `duration` is finite and above zero;
    /// [`TrajectoryError::NotFinite`] if an entry of a point or of the force is not
    /// finite.
    ///
    /// # Example
    ///
    /// ```
    /// use vsc_runtime::nalgebra::SVector;
    /// use vsc_runtime::{MinimumJerkTrajectory, TrajectoryError};
    ///
    /// let error = MinimumJerkTrajectory::new(
    ///     SVector::from([0.0]),
    ///     SVector::from([f64::INFINITY]),
    ///     1.0,
    ///     SVector::from([1.0]),
    /// )
    /// .unwrap_err();
    /// assert!(matches!(error, TrajectoryError::NotFinite { what: "to", index: 0, .. }));
    /// ```
    pub fn new(
        from: SVector<R, L>,
        to: SVector<R, L>,
        duration: R,
        force: SVector<R, M>,
    ) -> Result<Self, TrajectoryError> {
        Ok(Self {
            path: Move::new(from, to, duration, force)?,
        })
    }
}

impl<R: Real, const L: usize, const M: usize> Trajectory<R, L, M>
    for MinimumJerkTrajectory<R, L, M>
{
    /// `s = 10τ³ − 15τ⁴ + 6τ⁵`, `ds/dτ = 30τ²(1 − τ)²`, `d²s/dτ² = 60τ(1 − τ)(1 − 2τ)`,
    /// with `τ` clamped to `[0, 1]` (no branch: the derivatives vanish at the ends).
    fn sample(&self, t: R) -> ReferenceSample<R, L, M> {
        let tau = self.path.phase(t);
        let c = |x: f64| R::from_f64(x);
        let rest = c(1.0) - tau;
        let s = tau * tau * tau * (c(10.0) + tau * (c(-15.0) + c(6.0) * tau));
        let ds = c(30.0) * tau * tau * rest * rest;
        let dds = c(60.0) * tau * rest * (c(1.0) - c(2.0) * tau);
        self.path.sample(s, ds, dds)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector2, Vector3};

    use super::*;

    fn from() -> Vector3<f64> {
        Vector3::new(0.4, -1.0, 2.0)
    }

    fn to() -> Vector3<f64> {
        Vector3::new(0.8, 1.5, 2.0)
    }

    fn force() -> Vector2<f64> {
        Vector2::new(5.0, -1.0)
    }

    const DURATION: f64 = 2.5;

    /// Central-difference check of velocity and acceleration at `times`, the
    /// acceleration to `tolerance` (`O(h²)` where the jerk is continuous, `O(h)` where it
    /// jumps).
    fn differences_agree(trajectory: &impl Trajectory<f64, 3, 2>, times: &[f64], tolerance: f64) {
        let h = 1e-5;
        for &t in times {
            let (before, at, after) = (
                trajectory.sample(t - h),
                trajectory.sample(t),
                trajectory.sample(t + h),
            );
            let velocity = (after.position - before.position) / (2.0 * h);
            let acceleration = (after.velocity - before.velocity) / (2.0 * h);
            assert!(
                (velocity - at.velocity).amax() < 1e-8,
                "t = {t}: {velocity} vs {}",
                at.velocity
            );
            assert!(
                (acceleration - at.acceleration).amax() < tolerance,
                "t = {t}: {acceleration} vs {}",
                at.acceleration
            );
            assert_eq!(at.force, force());
        }
    }

    #[test]
    fn constant_holds_its_point_and_force() {
        let hold = ConstantTrajectory::new(from(), force()).unwrap();
        for t in [-1.0, 0.0, 3.0, 1e6] {
            let sample = hold.sample(t);
            assert_eq!(sample.position, from());
            assert_eq!(sample.velocity, Vector3::zeros());
            assert_eq!(sample.acceleration, Vector3::zeros());
            assert_eq!(sample.force, force());
        }
    }

    #[test]
    fn linear_moves_at_constant_velocity_then_holds() {
        let ramp = LinearTrajectory::new(from(), to(), DURATION, force()).unwrap();
        assert_eq!(ramp.sample(0.0).position, from());
        assert!((ramp.sample(DURATION).position - to()).amax() < 1e-15);
        let velocity = (to() - from()) / DURATION;
        for t in [0.0, 0.3, 1.2, 2.4] {
            let sample = ramp.sample(t);
            assert!((sample.velocity - velocity).amax() < 1e-15);
            assert!((sample.position - (from() + velocity * t)).amax() < 1e-15);
            assert_eq!(sample.acceleration, Vector3::zeros());
        }
        differences_agree(&ramp, &[0.3, 1.2, 2.4], 1e-6);
        for t in [DURATION, 3.0, 100.0] {
            let sample = ramp.sample(t);
            assert!((sample.position - to()).amax() < 1e-15);
            assert_eq!(sample.velocity, Vector3::zeros());
        }
        let before = ramp.sample(-1.0);
        assert_eq!(
            (before.position, before.velocity),
            (from(), Vector3::zeros())
        );
    }

    #[test]
    fn minimum_jerk_starts_and_stops_at_rest() {
        let reach = MinimumJerkTrajectory::new(from(), to(), DURATION, force()).unwrap();
        for (t, point) in [(0.0, from()), (DURATION, to())] {
            let sample = reach.sample(t);
            assert!((sample.position - point).amax() < 1e-15, "t = {t}");
            assert_eq!(sample.velocity, Vector3::zeros(), "t = {t}");
            assert_eq!(sample.acceleration, Vector3::zeros(), "t = {t}");
        }
        let middle = reach.sample(DURATION / 2.0);
        assert!((middle.position - (from() + to()) / 2.0).amax() < 1e-15);
        assert!((middle.velocity - (to() - from()) * (1.875 / DURATION)).amax() < 1e-14);
        assert!(middle.acceleration.amax() < 1e-14);
        differences_agree(&reach, &[1e-3, 0.3, 1.0, 1.25, 2.0, DURATION - 1e-3], 1e-6);
        // Velocity and acceleration are continuous through both ends (only the jerk
        // jumps, by 60 |to − from| / duration³): the differences hold across them too.
        differences_agree(&reach, &[0.0, DURATION], 1e-4);
        for t in [-5.0, DURATION + 1e-9, 10.0] {
            let sample = reach.sample(t);
            let point = if t < 0.0 { from() } else { to() };
            assert!((sample.position - point).amax() < 1e-15, "t = {t}");
            assert_eq!(sample.velocity, Vector3::zeros(), "t = {t}");
            assert_eq!(sample.acceleration, Vector3::zeros(), "t = {t}");
        }
    }

    #[test]
    fn a_nan_time_gives_nan_samples_not_a_held_point() {
        let ramp = LinearTrajectory::new(from(), to(), DURATION, force()).unwrap();
        let reach = MinimumJerkTrajectory::new(from(), to(), DURATION, force()).unwrap();
        for sample in [ramp.sample(f64::NAN), reach.sample(f64::NAN)] {
            assert!(
                sample.position.iter().all(|x| x.is_nan()),
                "{}",
                sample.position
            );
            assert!(
                sample.velocity.iter().any(|x| x.is_nan()),
                "{}",
                sample.velocity
            );
        }
        // Infinite times are the ends, held.
        assert!((reach.sample(f64::INFINITY).position - to()).amax() < 1e-15);
        assert_eq!(reach.sample(f64::NEG_INFINITY).position, from());
        assert_eq!(ramp.sample(f64::INFINITY).velocity, Vector3::zeros());
    }

    #[test]
    fn moves_refuse_bad_durations_and_values() {
        for duration in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let error = MinimumJerkTrajectory::new(from(), to(), duration, force()).unwrap_err();
            assert!(
                matches!(error, TrajectoryError::Duration(d) if d.to_bits() == duration.to_bits())
            );
            assert!(LinearTrajectory::new(from(), to(), duration, force()).is_err());
        }
        for index in 0..3 {
            for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut bad = from();
                bad[index] = value;
                let error = LinearTrajectory::new(bad, to(), DURATION, force()).unwrap_err();
                assert!(matches!(
                    error,
                    TrajectoryError::NotFinite { what: "from", index: i, .. } if i == index
                ));
                let error = MinimumJerkTrajectory::new(from(), bad, DURATION, force()).unwrap_err();
                assert!(matches!(
                    error,
                    TrajectoryError::NotFinite { what: "to", .. }
                ));
                let error = ConstantTrajectory::new(bad, force()).unwrap_err();
                assert!(matches!(
                    error,
                    TrajectoryError::NotFinite {
                        what: "position",
                        ..
                    }
                ));
            }
        }
        let mut bad_force = force();
        bad_force[1] = f64::NAN;
        let error = MinimumJerkTrajectory::new(from(), to(), DURATION, bad_force).unwrap_err();
        assert!(matches!(
            error,
            TrajectoryError::NotFinite {
                what: "force",
                index: 1,
                ..
            }
        ));
    }
}
