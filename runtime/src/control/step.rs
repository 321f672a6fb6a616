//! What a controller's step refuses: a reading, a reference or a state that is not
//! finite, and a law that is not finite at finite inputs. A refused step leaves the
//! controller as it was.

use core::fmt;

use nalgebra::SMatrix;

use super::trajectory::ReferenceSample;
use crate::Real;

/// The input of a controller step at fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// The measured coordinates q.
    Q,
    /// The measured velocities q'.
    Qd,
    /// The force reading λ.
    Lambda,
    /// The reference's desired position.
    ReferencePosition,
    /// The reference's desired velocity.
    ReferenceVelocity,
    /// The reference's desired acceleration.
    ReferenceAcceleration,
    /// The reference's desired contact force λ_d.
    ReferenceForce,
    /// The controller's integral state ∫(x2 − x2d) dt (a public field a step never
    /// makes non-finite).
    Integral,
}

impl Signal {
    /// The signal as the paper writes it.
    fn name(self) -> &'static str {
        match self {
            Self::Q => "the reading q",
            Self::Qd => "the reading q'",
            Self::Lambda => "the force reading λ",
            Self::ReferencePosition => "the reference position",
            Self::ReferenceVelocity => "the reference velocity",
            Self::ReferenceAcceleration => "the reference acceleration",
            Self::ReferenceForce => "the reference force λ_d",
            Self::Integral => "the integral state ∫(x2 − x2d) dt",
        }
    }

    /// How to fix it.
    fn fix(self) -> &'static str {
        match self {
            Self::Q | Self::Qd | Self::Lambda => {
                "check the sensor, and hold the last input or stop the robot"
            }
            Self::ReferencePosition
            | Self::ReferenceVelocity
            | Self::ReferenceAcceleration
            | Self::ReferenceForce => "check the trajectory at this instant",
            Self::Integral => "reset the controller's `integral` to a finite value",
        }
    }
}

/// Why a controller refused a step. The controller's state (force filter, integral) is
/// as it was before the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// An input is NaN or infinite.
    NonFinite {
        /// Which input.
        signal: Signal,
        /// Its entry (from 0).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Every input is finite, but the law's input `u[index]` is not: the nominal model
    /// or the chart is singular at this q (M, `J M⁻¹ Jᵀ` or `∂X/∂q` not invertible), or
    /// the numbers overflow.
    Singular {
        /// The entry of u (from 0).
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite {
                signal,
                index,
                value,
            } => write!(
                f,
                "{}[{index}] = {value} is not finite, so the step was refused and the \
                 controller's state left as it was: {}",
                signal.name(),
                signal.fix()
            ),
            Self::Singular { index, value } => write!(
                f,
                "the law's input u[{index}] = {value} is not finite at finite readings, so \
                 the step was refused and the controller's state left as it was: the nominal \
                 model or its chart is singular at this q (M, J M⁻¹ Jᵀ or ∂X/∂q not \
                 invertible); keep q inside the region where the model is valid"
            ),
        }
    }
}

impl core::error::Error for StepError {}

/// Every entry of `values` finite, else the first that is not.
pub(super) fn finite<R: Real, const L: usize, const C: usize>(
    signal: Signal,
    values: &SMatrix<R, L, C>,
) -> Result<(), StepError> {
    match values.iter().position(|x| !x.to_f64().is_finite()) {
        None => Ok(()),
        Some(index) => Err(StepError::NonFinite {
            signal,
            index,
            value: values[index].to_f64(),
        }),
    }
}

/// The readings `q`, `q'` and `λ` finite, and the reference.
pub(super) fn readings<R: Real, const N: usize, const M: usize, const L: usize>(
    q: &SMatrix<R, N, 1>,
    qd: &SMatrix<R, N, 1>,
    lambda: Option<&SMatrix<R, M, 1>>,
    reference: &ReferenceSample<R, L, M>,
) -> Result<(), StepError> {
    finite(Signal::Q, q)?;
    finite(Signal::Qd, qd)?;
    if let Some(lambda) = lambda {
        finite(Signal::Lambda, lambda)?;
    }
    finite(Signal::ReferencePosition, &reference.position)?;
    finite(Signal::ReferenceVelocity, &reference.velocity)?;
    finite(Signal::ReferenceAcceleration, &reference.acceleration)?;
    finite(Signal::ReferenceForce, &reference.force)
}

/// `u` if every entry is finite, else [`StepError::Singular`].
pub(super) fn finite_input<R: Real, const N: usize>(
    u: SMatrix<R, N, 1>,
) -> Result<SMatrix<R, N, 1>, StepError> {
    match u.iter().position(|x| !x.to_f64().is_finite()) {
        None => Ok(u),
        Some(index) => Err(StepError::Singular {
            index,
            value: u[index].to_f64(),
        }),
    }
}

/// The input a refused [`step`](super::TVscController::step) returns: NaN everywhere,
/// so that it cannot pass for a command.
pub(super) fn refused<R: Real, const N: usize>() -> SMatrix<R, N, 1> {
    SMatrix::from_element(R::from_f64(f64::NAN))
}
