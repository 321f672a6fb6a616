//! The checks a controller's gains pass when it is built: finite, with the signs and
//! the boundary layer condition the paper's theorems assume.

use nalgebra::SMatrix;

use super::force_loop::SamplingError;
use crate::Real;

/// Positive: the sliding surface slopes and the computed-torque gains.
pub(super) const POSITIVE_SLOPE: &str =
    "positive: the sliding surface S = e' + C e needs every slope c_i > 0 (eq. 14)";
/// ε1 ≥ 0.
pub(super) const LAYER_FLOOR: &str =
    "non-negative: ε1 ≥ 0 (eq. 29; ε1 = ε2 = 0 is the pure sgn law)";
/// ε2 ≥ 0.
pub(super) const LAYER_GROWTH: &str = "non-negative: ε2 ≥ 0 (eq. 29)";
/// The switching bounds.
pub(super) const SWITCHING_BOUND: &str =
    "non-negative: a switching bound Ŵ_i > |W_i| (eq. 38-39) cannot be negative";
/// The bounds on the model's error of Theorem 1.
pub(super) const ERROR_BOUND: &str =
    "non-negative: a bound on the nominal model's error (eq. 21) cannot be negative";
/// The computed-torque gains.
pub(super) const POSITIVE_GAIN: &str = "positive: the error dynamics e'' + G_v e' + G_d e = 0 of eq. (59) are stable iff \
     every G_v and G_d is";
/// Any gain.
pub(super) const FINITE: &str = "a finite number";

/// Every entry of the gain `gain` finite and meeting `holds` (else `rule`).
pub(super) fn entries<R: Real, const ROWS: usize, const COLS: usize>(
    gain: &'static str,
    values: &SMatrix<R, ROWS, COLS>,
    holds: fn(f64) -> bool,
    rule: &'static str,
) -> Result<(), SamplingError> {
    for j in 0..COLS {
        for i in 0..ROWS {
            let row = (ROWS > 1 || COLS > 1).then_some(i);
            let column = (COLS > 1).then_some(j);
            check(gain, (row, column), values[(i, j)].to_f64(), holds, rule)?;
        }
    }
    Ok(())
}

/// The scalar gain `gain` finite and meeting `holds` (else `rule`).
pub(super) fn scalar<R: Real>(
    gain: &'static str,
    value: R,
    holds: fn(f64) -> bool,
    rule: &'static str,
) -> Result<(), SamplingError> {
    check(gain, (None, None), value.to_f64(), holds, rule)
}

fn check(
    gain: &'static str,
    (row, column): (Option<usize>, Option<usize>),
    value: f64,
    holds: fn(f64) -> bool,
    rule: &'static str,
) -> Result<(), SamplingError> {
    let rule = if value.is_finite() {
        if holds(value) {
            return Ok(());
        }
        rule
    } else {
        FINITE
    };
    Err(SamplingError::Gain {
        gain,
        row,
        column,
        value,
        rule,
    })
}

/// `0 ≤ ε2 < c_i` for every slope (the paper's condition under eq. 29), with ε2 and the
/// slopes already checked finite and non-negative.
pub(super) fn layer_below_slopes<R: Real, const L: usize>(
    epsilon2: R,
    c: &SMatrix<R, L, 1>,
) -> Result<(), SamplingError> {
    let epsilon2 = epsilon2.to_f64();
    for (index, slope) in c.iter().enumerate() {
        let slope = slope.to_f64();
        if epsilon2 >= slope {
            return Err(SamplingError::LayerGrowth {
                epsilon2,
                index,
                slope,
            });
        }
    }
    Ok(())
}

/// `x > 0`.
pub(super) fn positive(x: f64) -> bool {
    x > 0.0
}

/// `x ≥ 0`.
pub(super) fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// Any finite value.
pub(super) fn any(_: f64) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use nalgebra::{SMatrix, SVector};

    use super::super::{
        CtcController, CtcGains, NsVscController, NsVscGains, SamplingError, TVscController,
        TVscGains,
    };

    fn ns_vsc() -> NsVscGains<f64, 2> {
        NsVscGains {
            c: SVector::from([5.0, 5.0]),
            epsilon1: 0.01,
            epsilon2: 1.0,
            m_hat: SMatrix::repeat(0.5),
            n_hat: SMatrix::repeat(0.5),
            h_hat: SVector::repeat(2.0),
        }
    }

    fn gain(error: SamplingError) -> (&'static str, Option<usize>, Option<usize>, &'static str) {
        match error {
            SamplingError::Gain {
                gain,
                row,
                column,
                rule,
                ..
            } => (gain, row, column, rule),
            other => panic!("not a gain error: {other:?}"),
        }
    }

    #[test]
    fn the_papers_gains_and_the_sgn_law_pass() {
        assert!(TVscController::new((), TVscGains::<f64, 1, 1>::paper_example(), 1e-3).is_ok());
        assert!(CtcController::new((), CtcGains::<f64, 1, 1>::paper_example(), 1e-3).is_ok());
        assert!(NsVscController::new((), ns_vsc()).is_ok());
        let sgn = TVscGains {
            epsilon1: 0.0,
            epsilon2: 0.0,
            ..TVscGains::<f64, 1, 1>::paper_example()
        };
        assert!(sgn.validate().is_ok());
        assert!(TVscGains::<f32, 1, 1>::paper_example().validate().is_ok());
    }

    #[test]
    fn every_non_finite_gain_is_named() {
        let paper = TVscGains::<f64, 1, 1>::paper_example();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let cases = [
                (
                    "C",
                    TVscGains {
                        c: SVector::from([bad]),
                        ..paper
                    },
                ),
                (
                    "ε1",
                    TVscGains {
                        epsilon1: bad,
                        ..paper
                    },
                ),
                (
                    "ε2",
                    TVscGains {
                        epsilon2: bad,
                        ..paper
                    },
                ),
                (
                    "Ŵ",
                    TVscGains {
                        w_hat: SVector::from([bad]),
                        ..paper
                    },
                ),
                (
                    "G_f",
                    TVscGains {
                        g_f: SMatrix::from([[bad]]),
                        ..paper
                    },
                ),
            ];
            for (name, gains) in cases {
                let error = TVscController::new((), gains, 1e-3).unwrap_err();
                assert_eq!(gain(error), (name, None, None, super::FINITE), "{bad}");
                let message = error.to_string();
                assert!(
                    message
                        .starts_with(&format!("the gain {name} = {bad} must be a finite number")),
                    "{message}"
                );
            }
            let ctc = CtcGains::<f64, 1, 1>::paper_example();
            for (name, gains) in [
                (
                    "G_v",
                    CtcGains {
                        g_v: SVector::from([bad]),
                        ..ctc
                    },
                ),
                (
                    "G_d",
                    CtcGains {
                        g_d: SVector::from([bad]),
                        ..ctc
                    },
                ),
                (
                    "G_f",
                    CtcGains {
                        g_f: SMatrix::from([[bad]]),
                        ..ctc
                    },
                ),
            ] {
                let error = CtcController::new((), gains, 1e-3).unwrap_err();
                assert_eq!(gain(error).0, name, "{bad}");
            }
            let mut m_hat = ns_vsc().m_hat;
            m_hat[(1, 0)] = bad;
            let error = NsVscController::new((), NsVscGains { m_hat, ..ns_vsc() }).unwrap_err();
            assert_eq!(gain(error), ("M̂", Some(1), Some(0), super::FINITE));
            assert!(
                error.to_string().starts_with("the gain M̂[(1, 0)] = "),
                "{error}"
            );
        }
    }

    #[test]
    fn signs_and_the_boundary_layer_condition_are_checked() {
        let paper = TVscGains::<f64, 1, 1>::paper_example();
        let negative = |gains: TVscGains<f64, 1, 1>| gain(gains.validate().unwrap_err());
        assert_eq!(
            negative(TVscGains {
                epsilon1: -0.01,
                ..paper
            })
            .3,
            super::LAYER_FLOOR
        );
        assert_eq!(
            negative(TVscGains {
                epsilon2: -1.0,
                ..paper
            })
            .3,
            super::LAYER_GROWTH
        );
        assert_eq!(
            negative(TVscGains {
                c: SVector::from([0.0]),
                ..paper
            })
            .3,
            super::POSITIVE_SLOPE
        );
        assert_eq!(
            negative(TVscGains {
                w_hat: SVector::from([-16.0]),
                ..paper
            })
            .3,
            super::SWITCHING_BOUND
        );
        // 0 ≤ ε2 < c_i: at and above the slope.
        for epsilon2 in [5.0, 6.0] {
            let error = TVscGains { epsilon2, ..paper }.validate().unwrap_err();
            assert_eq!(
                error,
                SamplingError::LayerGrowth {
                    epsilon2,
                    index: 0,
                    slope: 5.0
                }
            );
            let message = error.to_string();
            assert!(
                message.contains("0 ≤ ε2 < c_i, the condition under eq. 29"),
                "{message}"
            );
            assert!(
                message.contains("C[0] = 5: lower ε2 or raise C"),
                "{message}"
            );
        }
        assert!(
            TVscGains {
                epsilon2: 4.99,
                ..paper
            }
            .validate()
            .is_ok()
        );
        // The smallest slope decides, for Theorem 1 too.
        let gains = NsVscGains {
            c: SVector::from([5.0, 0.5]),
            ..ns_vsc()
        };
        assert_eq!(
            gains.validate().unwrap_err(),
            SamplingError::LayerGrowth {
                epsilon2: 1.0,
                index: 1,
                slope: 0.5
            }
        );
        let mut h_hat = ns_vsc().h_hat;
        h_hat[1] = -1.0;
        let error = NsVscGains { h_hat, ..ns_vsc() }.validate().unwrap_err();
        assert_eq!(gain(error), ("Ĥ", Some(1), None, super::ERROR_BOUND));
        let ctc = CtcGains::<f64, 1, 1>::paper_example();
        let error = CtcGains {
            g_d: SVector::from([0.0]),
            ..ctc
        }
        .validate()
        .unwrap_err();
        assert_eq!(gain(error).3, super::POSITIVE_GAIN);
        // A NaN G_f is named as such, not as an eigenvalue below −1.
        let error = CtcController::new(
            (),
            CtcGains {
                g_f: SMatrix::from([[f64::NAN]]),
                ..ctc
            },
            1e-3,
        )
        .unwrap_err();
        assert_eq!(gain(error).0, "G_f");
    }
}
