//! Closed-loop simulation of the true constrained plant (eq. 1-2, 48) under a control
//! law that uses its own nominal model (feature `sim`).
//!
//! The plant is a generated plant instance with the "true" parameter values; the law
//! ([`Law`]) holds its own nominal instance and never sees the true parameters. The
//! constrained dynamics are solved in KKT form with drift control ([`Baumgarte`]), or
//! with a compliant contact ([`Compliance`]), and integrated with the Dormand-Prince
//! 5(4) method of the [`ode_solvers`] crate (adaptive step, embedded error estimate,
//! dense output on a fixed time grid): a well-kept, dependency-light implementation of
//! the standard non-stiff integrator, which is what a boundary-layer controller with a
//! smooth saturation needs.
//!
//! Two ways to close the loop ([`Mode`]):
//!
//! - **continuous**: the measured force is the instantaneous λ, and the algebraic loop
//!   `u = u0 + B λ` is solved together with the plant (the paper's closed loop, eq.
//!   62-63 and 67-68);
//! - **sampled-data**: the law runs as a digital controller ([`Law::sampled`], the same
//!   controller types a robot runs): at each control instant it reads q, q' and λ,
//!   with seeded sensor noise and a measurement delay of whole periods if asked, and
//!   its input, clipped to the actuator limits, is held for one period.
//!
//! The contact is rigid (KKT) or compliant (a stiff spring-damper along the constraint
//! normal, [`Compliance`]), in either mode.
//!
//! The initial state must satisfy the constraint, `φ(q0) = 0` and `J q0' = 0` to 1e-9
//! ([`simulate`] refuses it otherwise). [`project_state`](crate::setup::project_state)
//! puts a guess there (joint angles near the intended configuration and any velocity),
//! and [`manifold_point`](crate::bounds::manifold_point) finds `q0` for given free
//! coordinates `x2`, with `q0' = T [0; x2']`.
//! [`ConstantTrajectory`](crate::ConstantTrajectory),
//! [`LinearTrajectory`](crate::LinearTrajectory) and
//! [`MinimumJerkTrajectory`](crate::MinimumJerkTrajectory) are references for the law.

mod csv;
mod kkt;
mod laws;
#[cfg(feature = "plot")]
#[cfg_attr(docsrs, doc(cfg(feature = "plot")))]
pub mod plot;
mod run;

pub use kkt::{Acceleration, Baumgarte, Compliance};
pub use laws::{CtcLaw, Law, NsVscLaw, OpenLoop, Reading, SampledLaw, TVscLaw, Tracking};
pub use run::{
    Contact, Disturbance, Divergence, ForceSensor, InvalidRun, Mode, Options, Run, Sample,
    SensorNoise, friction, simulate,
};
