//! Explicit tolerance checks for vectors and matrices.

use vsc::nalgebra::SMatrix;

/// `‖actual − expected‖ ≤ rel · max(‖actual‖, ‖expected‖, floor)` in the max norm,
/// with every entry finite. Norm-wise, so an entry that is zero up to rounding in a
/// large matrix does not demand an impossible entry-wise relative accuracy.
#[track_caller]
pub fn assert_close<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    rel: f64,
    floor: f64,
    what: &str,
) {
    assert!(
        actual.iter().chain(expected.iter()).all(|x| x.is_finite()),
        "{what}: non-finite entries\nactual: {actual}\nexpected: {expected}"
    );
    let scale = actual.amax().max(expected.amax()).max(floor);
    let error = (actual - expected).amax();
    assert!(
        error <= rel * scale,
        "{what}: error {error:e} > {rel:e} x {scale:e}\nactual: {actual}\nexpected: {expected}"
    );
}

/// The same for an `f32` result against an `f64` one.
#[track_caller]
pub fn assert_close_f32<const R: usize, const C: usize>(
    actual: &SMatrix<f32, R, C>,
    expected: &SMatrix<f64, R, C>,
    rel: f64,
    floor: f64,
    what: &str,
) {
    assert_close(&actual.map(f64::from), expected, rel, floor, what);
}
