//! The search behind every bound: the box's corners, its centre and a Halton sequence,
//! then compass search (a pattern search along the coordinate axes) from the best
//! samples of each output.

use super::Sampling;

/// One output's best evaluation so far: its value and the evaluator's description of
/// the point.
#[derive(Clone, Debug)]
pub(super) struct Best<D> {
    pub(super) value: f64,
    pub(super) detail: D,
}

/// The best value of every output and the number of evaluations it took.
pub(super) struct Outcome<D> {
    pub(super) best: Vec<Best<D>>,
    pub(super) evaluations: usize,
}

/// The first `count` primes, the bases of the Halton sequence.
fn primes(count: usize) -> Vec<u64> {
    let mut primes: Vec<u64> = Vec::with_capacity(count);
    let mut candidate = 2;
    while primes.len() < count {
        if primes
            .iter()
            .take_while(|&&p| p * p <= candidate)
            .all(|&p| candidate % p != 0)
        {
            primes.push(candidate);
        }
        candidate += 1;
    }
    primes
}

/// The radical inverse of `index` in `base`: its digits mirrored about the radix point,
/// the `index`-th term of the van der Corput sequence in `(0, 1)`.
fn radical_inverse(mut index: u64, base: u64) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0);
    let inverse = 1.0 / base as f64;
    while index > 0 {
        scale *= inverse;
        value += (index % base) as f64 * scale;
        index /= base;
    }
    value
}

/// The points of the sampling phase, in order: the `2^d` corners of the box (`d` its
/// non-degenerate dimensions, counting in binary, lower bounds first), its centre, then
/// terms `1..=points` of the Halton sequence with the first `d` primes as bases, mapped
/// affinely onto the box. Degenerate dimensions stay at their single value.
fn samples<'a>(
    lower: &'a [f64],
    upper: &'a [f64],
    free: &'a [usize],
    points: usize,
) -> impl Iterator<Item = Vec<f64>> + 'a {
    let corners = (0..1u64 << free.len()).map(move |mask| {
        let mut point = lower.to_vec();
        for (bit, &k) in free.iter().enumerate() {
            if mask >> bit & 1 == 1 {
                point[k] = upper[k];
            }
        }
        point
    });
    let centre = core::iter::once_with(move || {
        lower
            .iter()
            .zip(upper)
            .map(|(lo, hi)| 0.5 * (lo + hi))
            .collect()
    });
    let bases = primes(free.len());
    let halton = (1..=points as u64).map(move |index| {
        let mut point = lower.to_vec();
        for (&k, &base) in free.iter().zip(&bases) {
            point[k] = lower[k] + radical_inverse(index, base) * (upper[k] - lower[k]);
        }
        point
    });
    corners.chain(centre).chain(halton)
}

/// The running state of a search: every output's best so far, and the starting points
/// of the refinement (the `refine_from` best samples of each output).
struct Tracker<D> {
    best: Vec<Option<Best<D>>>,
    starts: Vec<Vec<(f64, Vec<f64>)>>,
    keep: usize,
    evaluations: usize,
}

impl<D: Clone> Tracker<D> {
    /// Takes in the evaluation `values` at `point` and returns the outputs' values.
    fn observe(&mut self, point: &[f64], values: Vec<(f64, D)>, sampling: bool) -> Vec<f64> {
        self.evaluations += 1;
        let mut plain = Vec::with_capacity(values.len());
        for (c, (value, detail)) in values.into_iter().enumerate() {
            plain.push(value);
            if sampling {
                let starts = &mut self.starts[c];
                let full = starts.len() >= self.keep;
                let better = starts.last().is_none_or(|(v, _)| value > *v);
                if (!full || better) && starts.iter().all(|(_, p)| p != point) {
                    let at = starts.partition_point(|(v, _)| *v >= value);
                    starts.insert(at, (value, point.to_vec()));
                    starts.truncate(self.keep);
                }
            }
            let best = &mut self.best[c];
            if best.as_ref().is_none_or(|b| value > b.value) {
                *best = Some(Best { value, detail });
            }
        }
        plain
    }
}

/// The largest value of each of `outputs` functions over the box `[lower, upper]`,
/// where `evaluate` gives all of them (with a description of the point) at once.
///
/// First every point of [`samples`]; then, for each output, compass search from its
/// `refine_from` best samples: from `x`, try `x ± s · width_k e_k` (clamped to the box)
/// along each non-degenerate axis `k` in turn, moving to the first point that
/// increases the output; after a sweep without a move halve `s`; start at
/// `s = initial_step`, stop when `s < final_step` or after `refine_evaluations`
/// evaluations. Every evaluation, from either phase, updates the best of every output.
///
/// The caller has checked the box (`lower ≤ upper`, at most
/// [`MAX_CORNER_DIMENSIONS`](super::MAX_CORNER_DIMENSIONS) free dimensions) and the
/// sampling settings.
pub(super) fn maximize<D: Clone, E>(
    lower: &[f64],
    upper: &[f64],
    outputs: usize,
    sampling: &Sampling,
    mut evaluate: impl FnMut(&[f64]) -> Result<Vec<(f64, D)>, E>,
) -> Result<Outcome<D>, E> {
    let free: Vec<usize> = (0..lower.len()).filter(|&k| upper[k] > lower[k]).collect();
    let mut tracker = Tracker {
        best: vec![None; outputs],
        starts: vec![Vec::new(); outputs],
        keep: sampling.refine_from,
        evaluations: 0,
    };
    for point in samples(lower, upper, &free, sampling.points) {
        let values = evaluate(&point)?;
        debug_assert_eq!(values.len(), outputs, "the evaluator gives every output");
        tracker.observe(&point, values, true);
    }
    let starts = core::mem::take(&mut tracker.starts);
    for (c, starts) in starts.into_iter().enumerate() {
        for (value, start) in starts {
            let (mut x, mut fx) = (start, value);
            let mut step = sampling.initial_step;
            let mut used = 0;
            'search: while step >= sampling.final_step {
                let mut moved = false;
                for &k in &free {
                    for direction in [1.0, -1.0] {
                        if used >= sampling.refine_evaluations {
                            break 'search;
                        }
                        let width = upper[k] - lower[k];
                        let trial = (x[k] + direction * step * width).clamp(lower[k], upper[k]);
                        if trial == x[k] {
                            continue;
                        }
                        let mut y = x.clone();
                        y[k] = trial;
                        let values = evaluate(&y)?;
                        used += 1;
                        let fy = tracker.observe(&y, values, false)[c];
                        if fy > fx {
                            (x, fx) = (y, fy);
                            moved = true;
                            break;
                        }
                    }
                }
                if !moved {
                    step *= 0.5;
                }
            }
        }
    }
    Ok(Outcome {
        best: tracker
            .best
            .into_iter()
            .map(|b| b.expect("the centre of the box is always evaluated"))
            .collect(),
        evaluations: tracker.evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverse_mirrors_the_digits() {
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(6, 2), 0.375); // 110₂ → 0.011₂
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15); // 12₃ → 0.21₃
        assert_eq!(primes(6), [2, 3, 5, 7, 11, 13]);
    }

    #[test]
    fn samples_start_with_every_corner_and_the_centre() {
        let (lower, upper) = ([0.0, 5.0, -1.0], [1.0, 5.0, 1.0]);
        let free = [0, 2];
        let points: Vec<Vec<f64>> = samples(&lower, &upper, &free, 3).collect();
        assert_eq!(points.len(), 4 + 1 + 3);
        assert_eq!(points[0], [0.0, 5.0, -1.0]);
        assert_eq!(points[1], [1.0, 5.0, -1.0]);
        assert_eq!(points[2], [0.0, 5.0, 1.0]);
        assert_eq!(points[3], [1.0, 5.0, 1.0]);
        assert_eq!(points[4], [0.5, 5.0, 0.0]);
        assert_eq!(points[5], [0.5, 5.0, -1.0 + 2.0 / 3.0]);
    }

    #[test]
    fn refinement_climbs_to_an_interior_peak_the_samples_miss() {
        // A narrow peak at (0.3141, 0.2718): the 1 + 4 + 16 samples only see its foot.
        let peak = [0.3141, 0.2718];
        let f = |x: &[f64]| -> f64 {
            let d2 = (x[0] - peak[0]).powi(2) + (x[1] - peak[1]).powi(2);
            (-d2 / 0.02).exp()
        };
        let sampling = Sampling {
            points: 16,
            refine_from: 2,
            ..Sampling::default()
        };
        let outcome = maximize(&[0.0, 0.0], &[1.0, 1.0], 1, &sampling, |x| {
            Ok::<_, ()>(vec![(f(x), x.to_vec())])
        })
        .unwrap();
        let best = &outcome.best[0];
        assert!(best.value > 1.0 - 1e-12, "{}", best.value);
        assert!((best.detail[0] - peak[0]).abs() < 1e-5 && (best.detail[1] - peak[1]).abs() < 1e-5);
        assert_eq!(
            best.value,
            f(&best.detail),
            "the value is attained at the point"
        );
    }
}
