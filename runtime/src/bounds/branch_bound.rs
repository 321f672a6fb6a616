//! Branch and bound over a box: certified upper bounds on the largest magnitude of
//! several outputs, from an enclosure of each on any sub-box, and lower bounds from
//! point values at the sub-boxes' midpoints.

use std::collections::BinaryHeap;
use std::vec::Vec;

use super::enclosure::ManifoldEnclosure;
use super::interval::Interval;
use super::search::Best;

/// When the subdivision stops (see [`super::Certification`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Stopping {
    /// The relative gap `(upper − lower) / lower` at which an output is settled.
    pub(super) gap: f64,
    /// An output whose upper bound is at most this is settled too (it is zero, or as
    /// good as zero, where a relative gap cannot be reached).
    pub(super) absolute: f64,
    /// The most boxes whose enclosures are computed.
    pub(super) budget: usize,
    /// Boxes narrower than this fraction of the root box in every dimension are not
    /// split further; what they enclose is final.
    pub(super) smallest: f64,
}

/// What the search found for each output.
#[derive(Clone, Debug)]
pub(super) struct Outcome<D> {
    /// The lower bounds with the points attaining them.
    pub(super) best: Vec<Best<D>>,
    /// The certified upper bounds (`∞` where a box could not be bounded).
    pub(super) upper: Vec<f64>,
    /// Whether each output's gap was reached.
    pub(super) settled: Vec<bool>,
    /// The number of boxes whose enclosures were computed, the root included.
    pub(super) boxes: usize,
    /// Whether the budget ran out before every output was settled.
    pub(super) budget_exhausted: bool,
    /// A smallest box on which some output could not be bounded, if any.
    pub(super) unbounded: Option<Vec<Interval>>,
}

impl<D> Outcome<D> {
    /// The first output whose largest value found exceeds its certified upper bound by
    /// more than rounding (`10⁻⁹` relative, `10⁻⁹` absolute): then the enclosures are
    /// not sound for this function, and none of the bounds may be trusted.
    pub(super) fn contradicted(&self) -> Option<usize> {
        self.best
            .iter()
            .zip(&self.upper)
            .position(|(best, &upper)| best.value > upper + 1e-9 * best.value.max(1.0))
    }
}

/// A box in the queue, with its enclosures' magnitudes.
struct Pending {
    /// How far its worst output is from being settled: the queue's order.
    excess: f64,
    intervals: Vec<Interval>,
    upper: Vec<f64>,
    split: Option<usize>,
    region: Option<Region>,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.excess.total_cmp(&other.excess).is_eq()
    }
}

impl Eq for Pending {}

impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Pending {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.excess.total_cmp(&other.excess)
    }
}

/// The outputs enclosed over a box.
pub(super) struct Enclosure {
    /// For each output, an upper bound on its magnitude over the box (`∞` where it
    /// cannot be bounded there).
    pub(super) upper: Vec<f64>,
    /// The dimension whose splitting should tighten the enclosures most (the largest
    /// smear, `|∂f/∂z_k| · width_k`), where the enclosure knows it.
    pub(super) split: Option<usize>,
    /// Where the outputs were evaluated, if that can differ between boxes (for the
    /// certified bounds, which manifold point).
    pub(super) region: Option<Region>,
}

/// Where a box's outputs were evaluated: for the certified bounds, an enclosure of the
/// manifold point `q` over the box, and the box Krawczyk's test proved it unique in. A
/// half whose enclosure lies in its parent's uniqueness box was evaluated at the same
/// points as its parent.
#[derive(Clone, Debug)]
pub(super) struct Region {
    enclosed: Vec<Interval>,
    unique_in: Vec<Interval>,
}

impl Region {
    pub(super) fn of<const N: usize>(manifold: &ManifoldEnclosure<N>) -> Self {
        Self {
            enclosed: manifold.point.iter().copied().collect(),
            unique_in: manifold.unique_in.iter().copied().collect(),
        }
    }

    /// Whether `self`, a half's, describes the same points as `parent`.
    fn same_points_as(&self, parent: &Self) -> bool {
        self.enclosed
            .iter()
            .zip(&parent.unique_in)
            .all(|(own, theirs)| own.is_subset_of(theirs))
    }
}

impl Enclosure {
    /// Every output unbounded.
    pub(super) fn unbounded(outputs: usize, split: Option<usize>) -> Self {
        Self {
            upper: vec![f64::INFINITY; outputs],
            split,
            region: None,
        }
    }
}

/// What [`maximize`]'s `evaluate` gives for a box.
pub(super) struct Evaluation<D> {
    /// The outputs enclosed over the box.
    pub(super) enclosure: Enclosure,
    /// Each output's magnitude at the box's midpoint, with what to report about it, or
    /// `None` where the midpoint cannot be evaluated.
    pub(super) found: Option<Vec<(f64, D)>>,
}

/// The branch and bound's state.
struct Search<'a, D> {
    stopping: &'a Stopping,
    root: Vec<Interval>,
    /// The dimensions to split first where a box cannot be bounded.
    critical: &'a [usize],
    /// The outputs whose gaps the search pursues; the others are bounded on the same
    /// boxes, as tightly as those boxes give.
    pursued: &'a [bool],
    best: Vec<Best<D>>,
    /// The largest upper bound of each output over the boxes no longer in the queue.
    retired: Vec<f64>,
    boxes: usize,
    unbounded: Option<Vec<Interval>>,
}

impl<D> Search<'_, D> {
    /// What a box must be at most for output `c` to be settled on it.
    fn target(&self, c: usize) -> f64 {
        (self.best[c].value * (1.0 + self.stopping.gap)).max(self.stopping.absolute)
    }

    /// The largest relative excess of a box's upper bounds over their targets, among
    /// the pursued outputs; `≤ 0` when the box settles every one of them.
    fn excess(&self, upper: &[f64]) -> f64 {
        upper
            .iter()
            .enumerate()
            .filter(|(c, _)| self.pursued[*c])
            .map(|(c, &u)| {
                let target = self.target(c);
                (u - target) / target
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn offer(&mut self, found: Vec<(f64, D)>) {
        for (c, (value, detail)) in found.into_iter().enumerate() {
            if value.is_finite() && value > self.best[c].value {
                self.best[c] = Best { value, detail };
            }
        }
    }

    fn retire(&mut self, upper: &[f64]) {
        for (r, &u) in self.retired.iter_mut().zip(upper) {
            *r = r.max(u);
        }
    }

    /// The width of dimension `d` of a box relative to the root's (0 if the root's is 0).
    fn relative_width(&self, intervals: &[Interval], d: usize) -> f64 {
        let root = self.root[d].hi - self.root[d].lo;
        if root > 0.0 {
            (intervals[d].hi - intervals[d].lo) / root
        } else {
            0.0
        }
    }

    /// The dimension to split: the widest relative to the root box (among `critical`
    /// ones first where the box is not bounded, if any of them can be split), or
    /// `None` if every dimension is narrower than [`Stopping::smallest`] of the root's.
    fn split_dimension(&self, intervals: &[Interval], bounded: bool) -> Option<usize> {
        let relative = |d: usize| self.relative_width(intervals, d);
        let widest = |dimensions: &mut dyn Iterator<Item = usize>| {
            dimensions
                .map(|d| (d, relative(d)))
                .filter(|&(_, r)| r > self.stopping.smallest)
                .fold(None, |a: Option<(usize, f64)>, b| match a {
                    Some(a) if a.1 >= b.1 => Some(a),
                    _ => Some(b),
                })
                .map(|(d, _)| d)
        };
        let critical = if bounded {
            None
        } else {
            widest(&mut self.critical.iter().copied())
        };
        critical.or_else(|| widest(&mut (0..intervals.len())))
    }
}

/// The certified maxima of the outputs' magnitudes over `root`.
///
/// `evaluate(box)` encloses each output over a box and samples it at the midpoint
/// ([`Evaluation`]). `seed` holds a lower bound for each output, found beforehand (by
/// the sampling search), with the point attaining it. Where a box cannot be bounded,
/// its `critical` dimensions are split first (those an enclosure's success depends on,
/// such as the free coordinates that fix the manifold point).
///
/// Best first: the box whose `pursued` outputs' upper bounds exceed the current lower
/// bounds the most (relatively) is split at the midpoint of its relatively widest dimension, each half
/// enclosed and sampled at its midpoint. A box that settles every pursued output (its
/// upper bounds within the gap of the lower bounds) leaves the queue, its bounds kept. The
/// upper bound of an output is the largest over the queue and the boxes that left it:
/// together they cover the root box.
pub(super) fn maximize<D: Clone>(
    root: Vec<Interval>,
    seed: Vec<Best<D>>,
    stopping: &Stopping,
    critical: &[usize],
    pursued: &[bool],
    mut evaluate: impl FnMut(&[Interval]) -> Evaluation<D>,
) -> Outcome<D> {
    let outputs = seed.len();
    let mut search = Search {
        stopping,
        root: root.clone(),
        critical,
        pursued,
        best: seed,
        retired: vec![f64::NEG_INFINITY; outputs],
        boxes: 0,
        unbounded: None,
    };
    let mut queue = BinaryHeap::new();
    // A half lies in its parent, so the parent's upper bounds hold on it too. Where the
    // half was evaluated at the same points (its enclosure of q lies where the parent's
    // point is unique), it keeps the smaller of the two bounds; where not, or where the
    // half's enclosure fails (as Krawczyk's test can on a sub-box), its own bounds may
    // be of other points, and it takes the parent's bounds and region.
    let mut enqueue = |search: &mut Search<'_, D>,
                       queue: &mut BinaryHeap<Pending>,
                       intervals: Vec<Interval>,
                       parent: Option<&Pending>| {
        let Evaluation { enclosure, found } = evaluate(&intervals);
        let Enclosure {
            mut upper,
            split,
            mut region,
        } = enclosure;
        search.boxes += 1;
        if let Some(found) = found {
            search.offer(found);
        }
        if let Some(parent) = parent
            && let Some(parent_region) = &parent.region
        {
            let same = region
                .as_ref()
                .is_some_and(|own| own.same_points_as(parent_region));
            for (own, theirs) in upper.iter_mut().zip(&parent.upper) {
                *own = if same { own.min(*theirs) } else { *theirs };
            }
            if !same {
                region = Some(parent_region.clone());
            }
        }
        queue.push(Pending {
            excess: search.excess(&upper),
            intervals,
            upper,
            split,
            region,
        });
    };
    enqueue(&mut search, &mut queue, root, None);
    let mut budget_exhausted = false;
    while let Some(mut pending) = queue.pop() {
        // Keys go stale as the lower bounds rise; re-key before deciding.
        let excess = search.excess(&pending.upper);
        if excess <= 0.0 {
            search.retire(&pending.upper);
            continue;
        }
        if queue.peek().is_some_and(|next| next.excess > excess) {
            pending.excess = excess;
            queue.push(pending);
            continue;
        }
        if search.boxes + 2 > stopping.budget {
            budget_exhausted = true;
            queue.push(pending);
            break;
        }
        let bounded = pending
            .upper
            .iter()
            .zip(search.pursued)
            .all(|(u, pursued)| u.is_finite() || !pursued);
        let hinted = pending
            .split
            .filter(|&d| search.relative_width(&pending.intervals, d) > stopping.smallest);
        let Some(dimension) =
            hinted.or_else(|| search.split_dimension(&pending.intervals, bounded))
        else {
            if !bounded && search.unbounded.is_none() {
                search.unbounded = Some(pending.intervals.clone());
            }
            search.retire(&pending.upper);
            continue;
        };
        let (left, right) = pending.intervals[dimension].bisect();
        for half in [left, right] {
            let mut intervals = pending.intervals.clone();
            intervals[dimension] = half;
            enqueue(&mut search, &mut queue, intervals, Some(&pending));
        }
    }
    for pending in &queue {
        search.retire(&pending.upper);
    }
    let upper = search.retired.clone();
    let settled = (0..outputs).map(|c| upper[c] <= search.target(c)).collect();
    Outcome {
        best: search.best,
        upper,
        settled,
        boxes: search.boxes,
        budget_exhausted,
        unbounded: search.unbounded,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One output over `[0, 1]`: the root encloses it by 1 with its point unique in
    /// `[0, 1]`; each half claims 0.5, at points enclosed by `halves`.
    fn search_with_halves(halves: Interval) -> Outcome<()> {
        let root = vec![Interval::new(0.0, 1.0)];
        let stopping = Stopping {
            gap: 0.01,
            absolute: 1e-9,
            budget: 3,
            smallest: 1e-9,
        };
        let seed = vec![Best {
            value: 0.1,
            detail: (),
        }];
        maximize(root, seed, &stopping, &[], &[true], |intervals| {
            let whole = intervals[0].lo == 0.0 && intervals[0].hi == 1.0;
            let (upper, enclosed) = if whole {
                (1.0, Interval::new(0.0, 1.0))
            } else {
                (0.5, halves)
            };
            Evaluation {
                enclosure: Enclosure {
                    upper: vec![upper],
                    split: Some(0),
                    region: Some(Region {
                        enclosed: vec![enclosed],
                        unique_in: vec![enclosed],
                    }),
                },
                found: None,
            }
        })
    }

    /// A half evaluated at points inside the box its parent's point is unique in keeps
    /// its own, smaller bound; one evaluated elsewhere (another branch of the manifold,
    /// say) takes its parent's.
    #[test]
    fn a_half_keeps_its_own_bound_only_at_its_parents_points() {
        assert_eq!(search_with_halves(Interval::new(0.2, 0.3)).upper, vec![0.5]);
        assert_eq!(search_with_halves(Interval::new(2.0, 3.0)).upper, vec![1.0]);
    }
}
