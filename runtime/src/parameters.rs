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

/// The same plant over another scalar: `Pl::Over<S>` is `Pl` with `S` in place of its
/// scalar. `vsc::plant!` implements it (`PaperPlant<f64>` gives
/// `PaperPlant<Interval>`), so that tools given a plant over `f64` can evaluate it on
/// intervals ([`crate::bounds::certify_transformed`]) or other scalars.
pub trait OverScalar {
    /// The plant over `S`.
    type Over<S: Real>;
}
