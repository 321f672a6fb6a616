//! Generic access to what a plant's declaration names: its parameters, for tools that
//! vary them (switching bounds over parameter ranges, parameter sweeps), and its
//! coordinates and velocities, for tools that label them (a run's CSV columns).

use crate::Real;

/// The `K` declared parameters of a plant, in declaration order. `vsc::plant!`
/// implements it.
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # use vsc_derive::plant;
/// # plant! {
/// #     pub struct Bead {
/// #         coordinates: [x, y],
/// #         velocities: [dx, dy],
/// #         parameters: { m: 1.0 },
/// #         inertia: [[m, 0.0], [0.0, m]],
/// #         bias: [0.0, 9.81 * m],
/// #         constraint: [y - x.powi(2)],
/// #     }
/// # }
/// use vsc::Parameters;
///
/// assert_eq!(Bead::<f64>::NAMES, ["m"]);
/// let heavy = Bead::<f64>::with_parameters([2.5]);
/// assert_eq!((heavy.m, heavy.parameters()), (2.5, [2.5]));
/// ```
pub trait Parameters<R: Real, const K: usize>: Sized {
    /// The parameters' names, in declaration order.
    const NAMES: [&'static str; K];
    /// The parameters' values.
    fn parameters(&self) -> [R; K];
    /// The plant with these parameter values.
    fn with_parameters(values: [R; K]) -> Self;
}

/// The `N` coordinates and velocities of a plant by their declared names (for a URDF
/// plant, its joints'), in order. `vsc::plant!` implements it.
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// use vsc_derive::plant;
///
/// plant! {
///     pub struct Bead {
///         coordinates: [x, y],
///         velocities: [dx, dy],
///         parameters: { m: 1.0 },
///         inertia: [[m, 0.0], [0.0, m]],
///         bias: [0.0, 9.81 * m],
///         constraint: [y - x.powi(2)],
///     }
/// }
/// use vsc::Named;
/// assert_eq!(Bead::<f64>::COORDINATES, ["x", "y"]);
/// assert_eq!(Bead::<f64>::VELOCITIES, ["dx", "dy"]);
/// ```
pub trait Named<const N: usize> {
    /// The coordinates' names.
    const COORDINATES: [&'static str; N];
    /// The velocities' names.
    const VELOCITIES: [&'static str; N];
}

/// The same plant over another scalar: `Pl::Over<S>` is `Pl` with `S` in place of its
/// scalar. `vsc::plant!` implements it (`PaperPlant<f64>` gives
/// `PaperPlant<Interval>`), so that tools given a plant over `f64` can evaluate it on
/// intervals ([`crate::bounds::certify_transformed`]) or other scalars.
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # use vsc_derive::plant;
/// # plant! {
/// #     pub struct Bead {
/// #         coordinates: [x, y],
/// #         velocities: [dx, dy],
/// #         parameters: { m: 1.0 },
/// #         inertia: [[m, 0.0], [0.0, m]],
/// #         bias: [0.0, 9.81 * m],
/// #         constraint: [y - x.powi(2)],
/// #     }
/// # }
/// use vsc::OverScalar;
///
/// // The same plant in single precision, for a controller on an f32 target.
/// fn in_f32<Pl: OverScalar>(_: &Pl) -> core::marker::PhantomData<Pl::Over<f32>> {
///     core::marker::PhantomData
/// }
/// let _: core::marker::PhantomData<Bead<f32>> = in_f32(&Bead::<f64>::default());
/// ```
pub trait OverScalar {
    /// The plant over `S`.
    type Over<S: Real>;
}
