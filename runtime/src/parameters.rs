//! Generic access to a plant's parameters, for tools that vary them (switching
//! bounds over parameter ranges, parameter sweeps).

use crate::Real;

/// The `K` declared parameters of a plant, in declaration order. `vsc::plant!`
/// implements it.
pub trait Parameters<R: Real, const K: usize>: Sized {
    /// The parameters' names, in declaration order.
    const NAMES: [&'static str; K];
    /// The parameters' values.
    fn parameters(&self) -> [R; K];
    /// The plant with these parameter values.
    fn with_parameters(values: [R; K]) -> Self;
}
