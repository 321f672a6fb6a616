//! Dense solves on static sizes through nalgebra's LU with partial pivoting, for the
//! reference and the bounds (std only).
//!
//! nalgebra's LU on static matrices needs dimension arithmetic (`DimMin`) that generic
//! const sizes cannot prove, so the matrices are copied into dynamic ones and back.

use nalgebra::{DMatrix, SMatrix};

/// `P A = L U` of a square static matrix.
pub(crate) struct Lu<const R: usize> {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl<const R: usize> Lu<R> {
    /// The factorisation of `a`, or `None` if `a` has a non-finite entry or a pivot at
    /// most `R · ε · max |a_ij|` (numerically singular).
    pub(crate) fn new(a: &SMatrix<f64, R, R>) -> Option<Self> {
        if !a.iter().all(|x| x.is_finite()) {
            return None;
        }
        let lu = DMatrix::from_column_slice(R, R, a.as_slice()).lu();
        let threshold = (R as f64) * f64::EPSILON * a.amax();
        let u = lu.u();
        (0..R)
            .all(|i| u[(i, i)].abs() > threshold)
            .then_some(Self { lu })
    }

    /// The solution `X` of `A X = B`, or `None` if it is not finite.
    pub(crate) fn solve<const C: usize>(
        &self,
        b: &SMatrix<f64, R, C>,
    ) -> Option<SMatrix<f64, R, C>> {
        let x = self
            .lu
            .solve(&DMatrix::from_column_slice(R, C, b.as_slice()))?;
        x.iter()
            .all(|v| v.is_finite())
            .then(|| SMatrix::from_column_slice(x.as_slice()))
    }

    /// The sign of `det A`: `1.0` or `-1.0`.
    pub(crate) fn determinant_sign(&self) -> f64 {
        self.lu.determinant().signum()
    }
}

/// `X` with `A X = B`, or `None` if `A` is numerically singular or `X` not finite.
pub(crate) fn solve<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, R>,
    b: &SMatrix<f64, R, C>,
) -> Option<SMatrix<f64, R, C>> {
    Lu::new(a)?.solve(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system_and_signs_its_determinant() {
        // The first pivot must come from row 2; det a = −5.
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0);
        let x = SMatrix::<f64, 3, 2>::new(1.0, -1.0, 2.0, 0.5, -3.0, 4.0);
        let lu = Lu::new(&a).expect("nonsingular");
        let solved = lu.solve(&(a * x)).expect("finite");
        assert!((solved - x).amax() < 1e-14, "{solved} vs {x}");
        assert_eq!(lu.determinant_sign(), -1.0);
    }

    #[test]
    fn refuses_a_singular_matrix() {
        assert!(Lu::new(&SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0)).is_none());
        assert!(Lu::new(&SMatrix::<f64, 2, 2>::new(f64::NAN, 0.0, 0.0, 1.0)).is_none());
    }
}
