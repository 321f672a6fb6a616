//! A one-sided (Hestenes) Jacobi SVD, for the reference's pseudo-inverse `K⁺`.
//!
//! nalgebra 0.35's general SVD (used for dynamically sized matrices and for static
//! ones larger than 3 x 3) can return factors that do not reproduce the matrix: for
//! `[[1, 2, 2], [2, -1, -1], [2, 1, -1]]` its `recompose()` is off by 0.19 (relative
//! 0.05), and `pseudo_inverse` inherits the error. One-sided Jacobi is slow but simple
//! and accurate to rounding, which is what a test oracle needs.

use nalgebra::DMatrix;

/// Sweeps after which the iteration stops even if not converged (it converges
/// quadratically; small matrices need fewer than ten).
const MAX_SWEEPS: usize = 60;

/// `A = W Vᵀ` with `V` orthogonal and the columns of `W` mutually orthogonal, their
/// norms the singular values.
pub struct JacobiSvd {
    w: DMatrix<f64>,
    v: DMatrix<f64>,
    sigma: Vec<f64>,
}

impl JacobiSvd {
    /// Orthogonalizes the columns of `a` by plane rotations until every pair is
    /// orthogonal to rounding.
    pub fn new(a: &DMatrix<f64>) -> JacobiSvd {
        let n = a.ncols();
        let mut w = a.clone();
        let mut v = DMatrix::identity(n, n);
        for _ in 0..MAX_SWEEPS {
            let mut rotated = false;
            for p in 0..n {
                for q in p + 1..n {
                    let alpha = w.column(p).norm_squared();
                    let beta = w.column(q).norm_squared();
                    let gamma = w.column(p).dot(&w.column(q));
                    if gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() || gamma == 0.0 {
                        continue;
                    }
                    rotated = true;
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    rotate(&mut w, p, q, c, s);
                    rotate(&mut v, p, q, c, s);
                }
            }
            if !rotated {
                break;
            }
        }
        let sigma = (0..n).map(|i| w.column(i).norm()).collect();
        JacobiSvd { w, v, sigma }
    }

    /// The singular values, in no particular order.
    #[cfg(test)]
    pub fn singular_values(&self) -> &[f64] {
        &self.sigma
    }

    /// The largest singular value.
    pub fn largest(&self) -> f64 {
        self.sigma.iter().copied().fold(0.0, f64::max)
    }

    /// The number of singular values above `threshold`.
    pub fn rank(&self, threshold: f64) -> usize {
        self.sigma.iter().filter(|&&s| s > threshold).count()
    }

    /// `W Vᵀ`, which reproduces the factored matrix.
    #[cfg(test)]
    pub fn recompose(&self) -> DMatrix<f64> {
        &self.w * self.v.transpose()
    }

    /// The Moore-Penrose pseudo-inverse `V Σ⁻² Wᵀ` over the singular values above
    /// `threshold`.
    pub fn pseudo_inverse(&self, threshold: f64) -> DMatrix<f64> {
        let n = self.sigma.len();
        let mut pinv = DMatrix::zeros(n, self.w.nrows());
        for (i, &s) in self.sigma.iter().enumerate() {
            if s > threshold {
                pinv += self.v.column(i) * self.w.column(i).transpose() / (s * s);
            }
        }
        pinv
    }
}

/// Replaces columns `p` and `q` of `m` by `c m_p − s m_q` and `s m_p + c m_q`.
fn rotate(m: &mut DMatrix<f64>, p: usize, q: usize, c: f64, s: f64) {
    for r in 0..m.nrows() {
        let (a, b) = (m[(r, p)], m[(r, q)]);
        m[(r, p)] = c * a - s * b;
        m[(r, q)] = s * a + c * b;
    }
}
