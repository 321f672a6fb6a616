//! Interval linear algebra for the certified bounds: enclosures of the solutions of
//! linear systems with interval matrices, and of the point on the constraint manifold
//! over a box of free coordinates (`docs/MATH.md`, "Certified switching bounds").

use nalgebra::{DMatrix, SMatrix, SVector};

use super::dual::Dual;
use super::interval::Interval;
use super::manifold::residual;
use crate::{Real, TransformedPlant};

/// An interval matrix.
pub(super) type Boxed<const R: usize, const C: usize> = SMatrix<Interval, R, C>;

/// The point matrix as intervals.
pub(super) fn points<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> Boxed<R, C> {
    a.map(Interval::point)
}

/// The magnitude `max |x|` of each entry.
pub(super) fn magnitudes<const R: usize, const C: usize>(a: &Boxed<R, C>) -> SMatrix<f64, R, C> {
    a.map(|x| x.magnitude())
}

/// Whether every entry is bounded.
pub(super) fn bounded<const R: usize, const C: usize>(a: &Boxed<R, C>) -> bool {
    a.iter().all(Interval::is_bounded)
}

/// `A · B` over any [`Real`] (nalgebra's product needs a numeric field, which an
/// interval is not).
pub(super) fn product<T: Real, const R: usize, const S: usize, const C: usize>(
    a: &SMatrix<T, R, S>,
    b: &SMatrix<T, S, C>,
) -> SMatrix<T, R, C> {
    SMatrix::from_fn(|i, j| (0..S).fold(T::from_f64(0.0), |sum, k| sum + a[(i, k)] * b[(k, j)]))
}

/// Enclosures of the solutions of linear systems over a box, for the scalars the
/// certified bounds evaluate on.
pub(super) trait Enclosing: Real {
    /// An enclosure of `A⁻¹ B` (with its derivative, for a dual number), or `None`.
    fn solve<const R: usize, const C: usize>(
        a: &SMatrix<Self, R, R>,
        b: &SMatrix<Self, R, C>,
    ) -> Option<SMatrix<Self, R, C>>;

    /// An enclosure of the least-squares solution operator `A⁺ = (AᵀA)⁻¹Aᵀ` of an
    /// `R × C` matrix of full column rank (with its derivative), or `None`: the last `C`
    /// rows of the solution of the augmented system `[I A; Aᵀ 0] Z = [I; 0]`, whose
    /// condition is that of `A`, where the normal equations' `AᵀA` has its square.
    fn least_squares<const R: usize, const C: usize>(
        a: &SMatrix<Self, R, C>,
    ) -> Option<SMatrix<Self, C, R>>;
}

impl Enclosing for Interval {
    fn solve<const R: usize, const C: usize>(
        a: &Boxed<R, R>,
        b: &Boxed<R, C>,
    ) -> Option<Boxed<R, C>> {
        solve_enclosure(a, b)
    }

    fn least_squares<const R: usize, const C: usize>(a: &Boxed<R, C>) -> Option<Boxed<C, R>> {
        let z = eliminate(augmented(a), augmented_rhs::<R, C>())?;
        Some(SMatrix::from_fn(|i, j| z[(R + i, j)]))
    }
}

impl Enclosing for Dual<Interval> {
    /// `X = A⁻¹ B` and its derivative `X' = A⁻¹ (B' − A' X)`, both enclosed by
    /// [`solve_enclosure`] with the value's matrix.
    fn solve<const R: usize, const C: usize>(
        a: &SMatrix<Self, R, R>,
        b: &SMatrix<Self, R, C>,
    ) -> Option<SMatrix<Self, R, C>> {
        let a_value = a.map(|x| x.value);
        let x = solve_enclosure(&a_value, &b.map(|x| x.value))?;
        let a_rate = a.map(|x| x.derivative);
        let moved = product(&a_rate, &x);
        let rhs = SMatrix::<Interval, R, C>::from_fn(|i, j| b[(i, j)].derivative - moved[(i, j)]);
        let rate = solve_enclosure(&a_value, &rhs)?;
        Some(SMatrix::from_fn(|i, j| Dual {
            value: x[(i, j)],
            derivative: rate[(i, j)],
        }))
    }

    /// `Z` of the augmented system `K Z = [I; 0]` and its derivative
    /// `Z' = −K⁻¹ K' Z`, both enclosed by elimination with the value's `K`.
    fn least_squares<const R: usize, const C: usize>(
        a: &SMatrix<Self, R, C>,
    ) -> Option<SMatrix<Self, C, R>> {
        let k = augmented(&a.map(|x| x.value));
        let z = eliminate(k.clone(), augmented_rhs::<R, C>())?;
        let k_rate = augmented(&a.map(|x| x.derivative)).map(|x| -x);
        let zero = Interval::point(0.0);
        let rhs = DMatrix::from_fn(R + C, R, |i, j| {
            (0..R + C)
                .filter(|&l| (i < R) != (l < R))
                .fold(zero, |sum, l| sum + k_rate[(i, l)] * z[(l, j)])
        });
        let rate = eliminate(k, rhs)?;
        Some(SMatrix::from_fn(|i, j| Dual {
            value: z[(R + i, j)],
            derivative: rate[(R + i, j)],
        }))
    }
}

/// `[I A; Aᵀ 0]` of an `R × C` matrix `A` (its identity block dropped where only the
/// off-diagonal blocks are used: [`Enclosing::least_squares`] of a dual keeps those).
fn augmented<const R: usize, const C: usize>(a: &Boxed<R, C>) -> DMatrix<Interval> {
    DMatrix::from_fn(R + C, R + C, |i, j| match (i < R, j < R) {
        (true, true) => Interval::point(if i == j { 1.0 } else { 0.0 }),
        (true, false) => a[(i, j - R)],
        (false, true) => a[(j, i - R)],
        (false, false) => Interval::point(0.0),
    })
}

/// `[I; 0]`, the right-hand side of the augmented system of an `R × C` matrix.
fn augmented_rhs<const R: usize, const C: usize>() -> DMatrix<Interval> {
    DMatrix::from_fn(R + C, R, |i, j| {
        Interval::point(if i == j { 1.0 } else { 0.0 })
    })
}

/// An enclosure of every `X = A⁻¹ B` for `A` and `B` in the given interval matrices,
/// by Gauss elimination on the system preconditioned with the inverse of the midpoint
/// of `A` (Hansen and Smith): `Y A` is close to `I` on a small box, so elimination
/// without pivoting stays tight. `None` where that fails: the midpoint is singular, or
/// a pivot's interval contains 0 (the box is too wide, or `A` singular on it).
pub(super) fn solve_enclosure<const R: usize, const C: usize>(
    a: &Boxed<R, R>,
    b: &Boxed<R, C>,
) -> Option<Boxed<R, C>> {
    let dynamic = |m: &[Interval], columns: usize| DMatrix::from_column_slice(R, columns, m);
    let x = eliminate(dynamic(a.as_slice(), R), dynamic(b.as_slice(), C))?;
    Some(SMatrix::from_column_slice(x.as_slice()))
}

/// [`solve_enclosure`] on matrices of any size (the augmented systems' size is a sum
/// of two generic ones).
fn eliminate(mut a: DMatrix<Interval>, b: DMatrix<Interval>) -> Option<DMatrix<Interval>> {
    let (r, c) = b.shape();
    if !(a.iter().chain(b.iter()).all(Interval::is_bounded)) {
        return None;
    }
    let preconditioner = a.map(|x| x.midpoint()).try_inverse()?.map(Interval::point);
    let precondition = |m: &DMatrix<Interval>| {
        DMatrix::from_fn(r, m.ncols(), |i, j| {
            (0..r).fold(Interval::point(0.0), |sum, k| {
                sum + preconditioner[(i, k)] * m[(k, j)]
            })
        })
    };
    a = precondition(&a);
    let mut b = precondition(&b);
    for k in 0..r {
        let pivot = a[(k, k)];
        if pivot.contains(0.0) {
            return None;
        }
        for i in k + 1..r {
            let factor = a[(i, k)] / pivot;
            for j in k..r {
                a[(i, j)] = a[(i, j)] - factor * a[(k, j)];
            }
            for j in 0..c {
                b[(i, j)] = b[(i, j)] - factor * b[(k, j)];
            }
        }
    }
    let mut x = DMatrix::from_element(r, c, Interval::point(0.0));
    for i in (0..r).rev() {
        for j in 0..c {
            let known = (i + 1..r).fold(b[(i, j)], |rest, k| rest - a[(i, k)] * x[(k, j)]);
            x[(i, j)] = known / a[(i, i)];
        }
    }
    x.iter().all(Interval::is_bounded).then_some(x)
}

/// `D = ∂X/∂q = [J; ∂X2/∂q]` over a box of `q`: column `k` of `∂X2/∂q` is the rate of
/// `X2` along the unit vector `e_k`, [`TransformedPlant::chart`]'s second output.
fn jacobian<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    q: &SVector<Interval, N>,
) -> Boxed<N, N>
where
    Pl: TransformedPlant<Interval, N, M, P>,
{
    let j = plant.jacobian(q);
    let mut d = Boxed::<N, N>::from_element(Interval::point(0.0));
    for k in 0..N {
        let unit = SVector::from_fn(|i, _| Interval::point(if i == k { 1.0 } else { 0.0 }));
        let (_, rate) = plant.chart(q, &unit);
        for i in 0..N {
            d[(i, k)] = if i < M { j[(i, k)] } else { rate[i - M] };
        }
    }
    d
}

/// How many times the Krawczyk box is inflated before giving up.
const INFLATIONS: usize = 12;

/// The manifold point over a box of free coordinates (and parameters).
pub(super) struct ManifoldEnclosure<const N: usize> {
    /// An enclosure of the point, for every `x2` of the box.
    pub(super) point: SVector<Interval, N>,
    /// The box in which it is the only point of the manifold with its `x2`.
    pub(super) unique_in: SVector<Interval, N>,
}

/// A box `Q` containing, for every `x2` in its box (and every parameter of `plant`'s
/// box), exactly one point `q` of the manifold `φ(q) = 0`, `X2(q) = x2`, and an
/// enclosure `K(Q)` of it; the point is the one near `approximation`, a solution for
/// some `x2` of the box.
///
/// Krawczyk's operator with the preconditioner `Y = T(q̃) = D(q̃)⁻¹`:
/// `K(Q) = q̃ − Y G(q̃) + (I − Y D(Q)) (Q − q̃)`. If `K(Q)` lies in the interior of `Q`,
/// `G` has exactly one zero in `Q` for each `x2` and parameter of the boxes, and it
/// lies in `K(Q)` (Krawczyk 1969, Moore 1977). The box starts at twice the Newton step
/// and is inflated (ε-inflation, Rump) until the test holds, or `None`.
pub(super) fn manifold_enclosure<Pl, const N: usize, const M: usize, const P: usize>(
    plant: &Pl,
    x2: &[Interval; P],
    approximation: &SVector<f64, N>,
    preconditioner: &SMatrix<f64, N, N>,
) -> Option<ManifoldEnclosure<N>>
where
    Pl: TransformedPlant<Interval, N, M, P>,
{
    let center = points(approximation);
    let y = points(preconditioner);
    let step = product(&y, &residual(plant, &center, &SVector::from(*x2)));
    if !bounded(&step) {
        return None;
    }
    let scale = |i: usize| 1e-12 * (1.0 + approximation[i].abs());
    let mut q = SVector::from_fn(|i, _| {
        let radius = 2.0 * step[i].magnitude() + scale(i);
        Interval::new(approximation[i] - radius, approximation[i] + radius)
    });
    for _ in 0..INFLATIONS {
        let yd = product(&y, &jacobian(plant, &q));
        let contraction = Boxed::<N, N>::from_fn(|i, j| {
            Interval::point(if i == j { 1.0 } else { 0.0 }) - yd[(i, j)]
        });
        let offset = SVector::from_fn(|i, _| q[i] - center[i]);
        let moved = product(&contraction, &offset);
        let k = SVector::from_fn(|i, _| center[i] - step[i] + moved[i]);
        if !bounded(&k) {
            return None;
        }
        if (0..N).all(|i| k[i].is_interior_to(&q[i])) {
            return Some(ManifoldEnclosure {
                point: k,
                unique_in: q,
            });
        }
        q = SVector::from_fn(|i, _| {
            let hull = k[i].hull(&Interval::point(approximation[i]));
            let grow = 0.5 * hull.width() + scale(i);
            Interval::new(hull.lo - grow, hull.hi + grow)
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(AᵀA)⁻¹Aᵀ` in f64.
    fn pseudo_inverse(a: &SMatrix<f64, 6, 3>) -> SMatrix<f64, 3, 6> {
        (a.transpose() * a).try_inverse().expect("full rank") * a.transpose()
    }

    /// A 6 × 3 matrix whose third column is a thousand times smaller than the others,
    /// like the 6-joint arm's `M̄⁰E2ᵀ` (its heading column), moved by `t` along a fixed
    /// direction.
    fn skewed(t: f64) -> SMatrix<f64, 6, 3> {
        SMatrix::from_fn(|i, j| {
            let entry =
                (1.7 * i as f64 + 0.9 * j as f64 + 0.3).sin() + if i == j { 2.0 } else { 0.0 };
            let scale = if j == 2 { 1e-3 } else { 1.0 };
            scale * (entry + t * (0.4 * i as f64 - 0.7 * j as f64).cos())
        })
    }

    /// The augmented system's enclosure holds `A⁺` at points of a thin box and stays
    /// thin; the dual one holds `A⁺` and its derivative along the direction (checked by
    /// central differences).
    #[test]
    fn least_squares_encloses_the_pseudo_inverse_and_its_derivative() {
        let radius = 1e-7;
        let centre = skewed(0.0);
        let boxed = centre.map(|x| Interval::new(x - radius * x.abs(), x + radius * x.abs()));
        let enclosed = Interval::least_squares(&boxed).expect("well conditioned on the box");
        for corner in 0..4u32 {
            let point = SMatrix::<f64, 6, 3>::from_fn(|i, j| {
                let x = centre[(i, j)];
                let up = (corner >> ((i + j) % 2)) & 1 == 1;
                x + if up { radius } else { -radius } * x.abs()
            });
            let exact = pseudo_inverse(&point);
            for (e, x) in enclosed.iter().zip(exact.iter()) {
                assert!(e.contains(*x), "{e:?} misses {x}");
            }
        }
        for e in enclosed.iter() {
            assert!(e.width() <= 1e-3 * (1.0 + e.magnitude()), "{e:?} is wide");
        }
        let h = 1e-6;
        let rate = (pseudo_inverse(&skewed(h)) - pseudo_inverse(&skewed(-h))) / (2.0 * h);
        let direction = skewed(1.0) - skewed(0.0);
        let dual = SMatrix::<Dual<Interval>, 6, 3>::from_fn(|i, j| Dual {
            value: Interval::point(centre[(i, j)]),
            derivative: Interval::point(direction[(i, j)]),
        });
        let moved = Dual::least_squares(&dual).expect("well conditioned at the point");
        for (d, (x, r)) in moved
            .iter()
            .zip(pseudo_inverse(&centre).iter().zip(rate.iter()))
        {
            assert!(d.value.contains(*x), "{d:?} misses {x}");
            let near = d.derivative.midpoint();
            assert!(
                (near - r).abs() <= 1e-5 * (1.0 + r.abs()),
                "{d:?} against {r}"
            );
        }
    }
}
