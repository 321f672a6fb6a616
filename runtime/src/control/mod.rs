//! The paper's controllers as laws the generated plant implements ([`NsVsc`], [`TVsc`],
//! [`Ctc`]), their gains, reference trajectories, and controller types that hold gains
//! and state and compute `u` once per step.

mod ctc;
mod ns_vsc;
mod t_vsc;
mod trajectory;

pub use ctc::{Ctc, CtcController, CtcGains};
pub use ns_vsc::{NsVsc, NsVscController, NsVscGains};
pub use t_vsc::{Surface, TVsc, TVscController, TVscGains};
pub use trajectory::{PaperTrajectory, ReferenceSample, Trajectory};
