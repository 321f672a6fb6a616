//! The paper's controllers as laws the generated plant implements ([`NsVsc`], [`TVsc`],
//! [`Ctc`]), their gains, reference trajectories (the paper's, and primitives that hold,
//! ramp or move along a minimum-jerk quintic), and controller types that hold gains and
//! state and compute `u` once per sampling period, with the digital force loop's filter
//! ([`ForceFilter`]).

mod ctc;
mod force_loop;
mod gains;
mod ns_vsc;
mod primitives;
mod step;
mod t_vsc;
mod trajectory;

pub use ctc::{Ctc, CtcController, CtcGains};
pub use force_loop::{ForceFilter, ForceLoop, SamplingError};
pub use ns_vsc::{NsVsc, NsVscController, NsVscGains};
pub use primitives::{
    ConstantTrajectory, LinearTrajectory, MinimumJerkTrajectory, TrajectoryError,
};
pub use step::{Signal, StepError};
pub use t_vsc::{ModelErrorBounds, Surface, TVsc, TVscController, TVscGains};
pub use trajectory::{PaperTrajectory, ReferenceSample, Trajectory};

/// The floor of the boundary layer width: the laws use
/// `sat(s_i / max(ε1, ε2 |e_i|, BOUNDARY_LAYER_FLOOR))`. It changes nothing for
/// `ε1 > 0` and makes `ε1 = ε2 = 0` exactly the pure `sgn` law with sgn(0) = 0
/// (`s / 1e-30` saturates to ±1, and `0 / 1e-30 = 0`), without a branch.
pub const BOUNDARY_LAYER_FLOOR: f64 = 1e-30;
