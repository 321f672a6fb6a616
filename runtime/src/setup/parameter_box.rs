//! Boxes of parameter values by name, the other parameters fixed at their nominal
//! values.

use core::fmt;
use std::string::String;

use crate::Parameters;
use crate::bounds::Interval;

/// A box of a plant's `K` parameters (the `[Interval; K]` the functions of
/// [`crate::bounds`] take), built by naming the uncertain ones: every parameter starts
/// as the point interval at its value in the nominal plant, and [`ParameterBox::with`]
/// widens one by its declared name.
///
/// # Example
///
/// ```
/// # use vsc_runtime::Parameters;
/// # /// An arm with a payload `m2`.
/// # #[derive(Default)]
/// # struct Arm { m1: f64, m2: f64, l1: f64 }
/// # impl Parameters<f64, 3> for Arm {
/// #     const NAMES: [&'static str; 3] = ["m1", "m2", "l1"];
/// #     fn parameters(&self) -> [f64; 3] { [self.m1, self.m2, self.l1] }
/// #     fn with_parameters([m1, m2, l1]: [f64; 3]) -> Self { Self { m1, m2, l1 } }
/// # }
/// use vsc_runtime::bounds::Interval;
/// use vsc_runtime::setup::ParameterBox;
///
/// let nominal = Arm { m1: 1.0, m2: 1.0, l1: 0.5 };
/// let parameters = ParameterBox::nominal(&nominal)
///     .with("m2", Interval::new(1.0, 1.5))?
///     .intervals();
/// assert_eq!(
///     parameters,
///     [Interval::point(1.0), Interval::new(1.0, 1.5), Interval::point(0.5)]
/// );
/// # Ok::<(), vsc_runtime::setup::ParameterError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterBox<const K: usize> {
    names: [&'static str; K],
    intervals: [Interval; K],
}

impl<const K: usize> ParameterBox<K> {
    /// Every parameter fixed at its value in `plant`: `[p_k, p_k]`.
    ///
    /// # Example
    ///
    /// ```
    /// # use vsc_runtime::Parameters;
    /// # struct Arm { m1: f64, m2: f64 }
    /// # impl Parameters<f64, 2> for Arm {
    /// #     const NAMES: [&'static str; 2] = ["m1", "m2"];
    /// #     fn parameters(&self) -> [f64; 2] { [self.m1, self.m2] }
    /// #     fn with_parameters([m1, m2]: [f64; 2]) -> Self { Self { m1, m2 } }
    /// # }
    /// use vsc_runtime::bounds::Interval;
    /// use vsc_runtime::setup::ParameterBox;
    ///
    /// let fixed = ParameterBox::nominal(&Arm { m1: 1.0, m2: 2.0 });
    /// assert_eq!(fixed.intervals(), [Interval::point(1.0), Interval::point(2.0)]);
    /// ```
    pub fn nominal<Pl: Parameters<f64, K>>(plant: &Pl) -> Self {
        Self {
            names: Pl::NAMES,
            intervals: plant.parameters().map(Interval::point),
        }
    }

    /// The box with the parameter declared as `name` ranging over `interval`.
    ///
    /// # Errors
    ///
    /// [`ParameterError::Unknown`] if the plant declares no parameter `name` (the
    /// message lists those it declares); [`ParameterError::Interval`] if `interval` is
    /// not finite or has `lo > hi`.
    ///
    /// # Example
    ///
    /// ```
    /// # use vsc_runtime::Parameters;
    /// # struct Arm { m1: f64, m2: f64 }
    /// # impl Parameters<f64, 2> for Arm {
    /// #     const NAMES: [&'static str; 2] = ["m1", "m2"];
    /// #     fn parameters(&self) -> [f64; 2] { [self.m1, self.m2] }
    /// #     fn with_parameters([m1, m2]: [f64; 2]) -> Self { Self { m1, m2 } }
    /// # }
    /// use vsc_runtime::bounds::Interval;
    /// use vsc_runtime::setup::ParameterBox;
    ///
    /// let nominal = ParameterBox::nominal(&Arm { m1: 1.0, m2: 2.0 });
    /// let error = nominal.with("mass2", Interval::new(1.5, 2.5)).unwrap_err();
    /// assert_eq!(
    ///     error.to_string(),
    ///     "the plant has no parameter `mass2`; it declares `m1`, `m2`"
    /// );
    /// let error = nominal.with("m2", Interval::new(2.5, 1.5)).unwrap_err();
    /// assert!(error.to_string().starts_with("the interval of `m2`, [2.5, 1.5]"));
    /// ```
    pub fn with(mut self, name: &str, interval: Interval) -> Result<Self, ParameterError> {
        let index = self
            .names
            .iter()
            .position(|declared| *declared == name)
            .ok_or_else(|| ParameterError::Unknown {
                name: name.into(),
                declared: self.names.to_vec(),
            })?;
        if !(interval.lo.is_finite() && interval.hi.is_finite() && interval.lo <= interval.hi) {
            return Err(ParameterError::Interval {
                name: self.names[index],
                interval,
            });
        }
        self.intervals[index] = interval;
        Ok(self)
    }

    /// The interval of the parameter declared as `name`, or `None` if there is none.
    ///
    /// # Example
    ///
    /// ```
    /// # use vsc_runtime::Parameters;
    /// # struct Arm { m1: f64, m2: f64 }
    /// # impl Parameters<f64, 2> for Arm {
    /// #     const NAMES: [&'static str; 2] = ["m1", "m2"];
    /// #     fn parameters(&self) -> [f64; 2] { [self.m1, self.m2] }
    /// #     fn with_parameters([m1, m2]: [f64; 2]) -> Self { Self { m1, m2 } }
    /// # }
    /// use vsc_runtime::bounds::Interval;
    /// use vsc_runtime::setup::ParameterBox;
    ///
    /// let parameters = ParameterBox::nominal(&Arm { m1: 1.0, m2: 2.0 });
    /// assert_eq!(parameters.get("m2"), Some(Interval::point(2.0)));
    /// assert_eq!(parameters.get("m3"), None);
    /// ```
    pub fn get(&self, name: &str) -> Option<Interval> {
        let index = self.names.iter().position(|declared| *declared == name)?;
        Some(self.intervals[index])
    }

    /// The box in declaration order, as the functions of [`crate::bounds`] take it.
    ///
    /// # Example
    ///
    /// ```
    /// # use vsc_runtime::Parameters;
    /// # struct Arm { m1: f64, m2: f64 }
    /// # impl Parameters<f64, 2> for Arm {
    /// #     const NAMES: [&'static str; 2] = ["m1", "m2"];
    /// #     fn parameters(&self) -> [f64; 2] { [self.m1, self.m2] }
    /// #     fn with_parameters([m1, m2]: [f64; 2]) -> Self { Self { m1, m2 } }
    /// # }
    /// use vsc_runtime::bounds::Interval;
    /// use vsc_runtime::setup::ParameterBox;
    ///
    /// let parameters: [Interval; 2] = ParameterBox::nominal(&Arm { m1: 1.0, m2: 2.0 })
    ///     .with("m1", Interval::new(0.5, 1.5))?
    ///     .intervals();
    /// assert_eq!(parameters[0], Interval::new(0.5, 1.5));
    /// # Ok::<(), vsc_runtime::setup::ParameterError>(())
    /// ```
    pub fn intervals(&self) -> [Interval; K] {
        self.intervals
    }
}

/// Why [`ParameterBox::with`] refused a parameter.
///
/// # Example
///
/// ```
/// # use vsc_runtime::Parameters;
/// # struct Arm { m1: f64 }
/// # impl Parameters<f64, 1> for Arm {
/// #     const NAMES: [&'static str; 1] = ["m1"];
/// #     fn parameters(&self) -> [f64; 1] { [self.m1] }
/// #     fn with_parameters([m1]: [f64; 1]) -> Self { Self { m1 } }
/// # }
/// use vsc_runtime::bounds::Interval;
/// use vsc_runtime::setup::{ParameterBox, ParameterError};
///
/// let error = ParameterBox::nominal(&Arm { m1: 1.0 })
///     .with("m1", Interval::new(f64::NAN, 2.0))
///     .unwrap_err();
/// assert!(matches!(error, ParameterError::Interval { name: "m1", .. }));
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ParameterError {
    /// The plant declares no parameter of this name.
    Unknown {
        /// The name asked for.
        name: String,
        /// The names the plant declares, in declaration order.
        declared: std::vec::Vec<&'static str>,
    },
    /// The interval is not finite or has `lo > hi`.
    Interval {
        /// The parameter.
        name: &'static str,
        /// The interval.
        interval: Interval,
    },
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown { name, declared } => {
                write!(f, "the plant has no parameter `{name}`; it declares ")?;
                if declared.is_empty() {
                    return write!(f, "none");
                }
                for (k, declared) in declared.iter().enumerate() {
                    let separator = if k == 0 { "" } else { ", " };
                    write!(f, "{separator}`{declared}`")?;
                }
                Ok(())
            }
            Self::Interval { name, interval } => write!(
                f,
                "the interval of `{name}`, [{}, {}], is not a finite interval with lo <= hi: \
                 give Interval::new(lo, hi) with finite lo <= hi",
                interval.lo, interval.hi
            ),
        }
    }
}

impl std::error::Error for ParameterError {}

#[cfg(test)]
mod tests {
    use super::*;

    struct Arm([f64; 3]);

    impl Parameters<f64, 3> for Arm {
        const NAMES: [&'static str; 3] = ["m1", "m2", "l1"];
        fn parameters(&self) -> [f64; 3] {
            self.0
        }
        fn with_parameters(values: [f64; 3]) -> Self {
            Self(values)
        }
    }

    #[test]
    fn names_widen_their_parameter_and_fix_the_others() {
        let arm = Arm([1.0, 2.0, 0.5]);
        let parameters = ParameterBox::nominal(&arm)
            .with("l1", Interval::new(0.4, 0.6))
            .and_then(|b| b.with("m1", Interval::new(0.9, 1.1)))
            .unwrap();
        assert_eq!(
            parameters.intervals(),
            [
                Interval::new(0.9, 1.1),
                Interval::point(2.0),
                Interval::new(0.4, 0.6)
            ]
        );
        // A later interval for the same name replaces the earlier.
        let again = parameters.with("l1", Interval::point(0.5)).unwrap();
        assert_eq!(again.get("l1"), Some(Interval::point(0.5)));
    }

    #[test]
    fn refuses_unknown_names_and_bad_intervals() {
        let arm = ParameterBox::nominal(&Arm([1.0, 2.0, 0.5]));
        let error = arm.with("M2", Interval::point(1.0)).unwrap_err();
        assert_eq!(
            error,
            ParameterError::Unknown {
                name: "M2".into(),
                declared: vec!["m1", "m2", "l1"]
            }
        );
        assert_eq!(
            error.to_string(),
            "the plant has no parameter `M2`; it declares `m1`, `m2`, `l1`"
        );
        for bad in [
            Interval::new(2.0, 1.0),
            Interval::new(f64::NAN, 1.0),
            Interval::new(0.0, f64::NAN),
            Interval::new(f64::NEG_INFINITY, 1.0),
            Interval::new(0.0, f64::INFINITY),
        ] {
            let error = arm.with("m2", bad).unwrap_err();
            assert!(
                matches!(error, ParameterError::Interval { name: "m2", .. }),
                "{error}"
            );
        }
    }
}
