//! Shared by the integration tests: the three plants, random states on them, and
//! tolerance checks.

pub mod pinocchio;
pub mod plants;
pub mod states;
pub mod tolerance;
