//! Setting up a simulation or a bounds computation: a consistent initial state on the
//! constraint manifold from a guess ([`project_state`]), and boxes of parameter values
//! given by name ([`ParameterBox`]) (feature `std`).
//!
//! The reference trajectories that usually go with them (hold, linear, minimum-jerk)
//! are [`ConstantTrajectory`](crate::ConstantTrajectory),
//! [`LinearTrajectory`](crate::LinearTrajectory) and
//! [`MinimumJerkTrajectory`](crate::MinimumJerkTrajectory).

mod parameter_box;
mod projection;

pub use parameter_box::{ParameterBox, ParameterError};
pub use projection::{
    PROJECTION_ITERATIONS, PROJECTION_TOLERANCE, ProjectedState, ProjectionError, project_state,
};
