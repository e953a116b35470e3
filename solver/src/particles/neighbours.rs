//! Contact search between discs: sort-and-sweep along one axis (x, or y where the centres
//! spread further along y; periodic domains sweep along x).
//!
//! The discs are kept sorted by their lower edge x − r (or y − r): the first call sorts in
//! O(N log N), later calls insertion-sort the previous order, O(N) while the discs move little
//! between steps. The sweep finds every overlapping pair *and* the exact
//! minimum surface gap between any two discs: for a pair with left_i ≤ left_j the gap is at
//! least left_j − right_i, so the inner loop stops once that bound exceeds the best gap found.
//! A single disc (or none) skips the search entirely.

use super::{Disc, Periodicity, Vector};

/// Surface gap (m) |x_B − x_A| − r_A − r_B between two discs (negative when they overlap).
pub fn surface_gap(a: &Disc, b: &Disc) -> f64 {
    (b.position - a.position).norm() - (a.radius() + b.radius())
}

/// What one search found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Neighbours {
    /// Overlapping pairs (i, j), i < j, in increasing lexicographic order; pairs of two fixed
    /// discs, and pairs with a removed disc, are left out.
    pub pairs: Vec<(usize, usize)>,
    /// Minimum surface gap (m) over all pairs that are not both fixed and have no removed disc;
    /// +∞ with fewer than two discs.
    pub min_gap: f64,
    /// Pairs (i, j), i < j, not overlapping but closer than the search's margin (the
    /// lubrication range; none with the default margin 0), with their gap (m).
    pub near: Vec<(usize, usize, f64)>,
}

/// Sort-and-sweep contact search, remembering the sort order between calls. Without
/// periodicity it sweeps along the axis over which the centres spread further: in a tall
/// column of discs (the settling and drafting channels) the intervals along x all overlap and
/// a sweep along x would test nearly every pair.
#[derive(Debug, Clone, Default)]
pub struct SweepAndPrune {
    order: Vec<usize>,
    /// The axis of the last sweep (0: x, 1: y).
    axis: usize,
    left: Vec<f64>,
    /// Periodic search: (disc, wrapped x of this copy, its left edge), sorted by left edge.
    images: Vec<(usize, f64, f64)>,
    /// Gap (m) below which non-overlapping pairs are listed in [`Neighbours::near`]; 0 by default.
    margin: f64,
}

impl SweepAndPrune {
    /// Heap bytes of the sort order and the edge lists.
    pub fn heap_bytes(&self) -> usize {
        use crate::memory::vec_bytes;
        vec_bytes(&self.order) + vec_bytes(&self.left) + vec_bytes(&self.images)
    }

    /// An empty search structure.
    pub fn new() -> Self {
        SweepAndPrune::default()
    }

    /// Lists pairs closer than `margin` (m, ≥ 0) in [`Neighbours::near`] from the next search on.
    pub fn set_margin(&mut self, margin: f64) {
        self.margin = margin.max(0.0);
    }

    /// Overlapping pairs and the minimum gap for `discs`.
    pub fn search(&mut self, discs: &[Disc]) -> Neighbours {
        let mut found = Neighbours { pairs: Vec::new(), min_gap: f64::INFINITY, near: Vec::new() };
        self.search_into(discs, &mut found);
        found
    }

    /// As [`search`](Self::search), reusing `found`'s allocation.
    pub fn search_into(&mut self, discs: &[Disc], found: &mut Neighbours) {
        found.pairs.clear();
        found.near.clear();
        found.min_gap = f64::INFINITY;
        let n = discs.len();
        if n <= 1 {
            return;
        }
        let spread = |k: usize| {
            let (lo, hi) = discs
                .iter()
                .filter(|d| !d.is_removed())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d.position[k]), hi.max(d.position[k])));
            hi - lo
        };
        // The other axis only once it is clearly wider, so near-square layouts do not re-sort
        // from scratch on every call.
        let other = 1 - self.axis;
        let axis = if spread(other) > 1.25 * spread(self.axis) { other } else { self.axis };
        let fresh = self.order.len() != n || axis != self.axis;
        self.axis = axis;
        if fresh {
            self.order = (0..n).collect();
        }
        self.left.clear();
        self.left.extend(discs.iter().map(|d| d.position[axis] - d.radius()));
        let left = &self.left;
        let order = &mut self.order;
        if fresh {
            // From scratch: O(N log N).
            order.sort_unstable_by(|&a, &b| left[a].total_cmp(&left[b]));
        } else {
            // Insertion sort on the (nearly sorted) previous order: O(N) when little moved.
            for k in 1..n {
                let item = order[k];
                let key = left[item];
                let mut m = k;
                while m > 0 && left[order[m - 1]] > key {
                    order[m] = order[m - 1];
                    m -= 1;
                }
                order[m] = item;
            }
        }

        let mut best = f64::INFINITY;
        let margin = self.margin;
        for a in 0..n {
            let i = order[a];
            let di = &discs[i];
            if di.is_removed() {
                continue;
            }
            let right_i = di.position[axis] + di.radius();
            for &j in &order[a + 1..] {
                let dj = &discs[j];
                let bound = left[j] - right_i;
                // Tiny slack so rounding in `bound` never prunes a pair whose gap is ≤ 0.
                let slack = 1e-12 * (right_i.abs() + left[j].abs());
                if bound > best.max(margin) + slack {
                    break;
                }
                if (di.is_fixed() && dj.is_fixed()) || dj.is_removed() {
                    continue;
                }
                let gap = surface_gap(di, dj);
                best = best.min(gap);
                if gap < 0.0 {
                    found.pairs.push((i.min(j), i.max(j)));
                } else if gap < margin {
                    found.near.push((i.min(j), i.max(j), gap));
                }
            }
        }
        found.pairs.sort_unstable();
        found.near.sort_unstable_by_key(|a| (a.0, a.1));
        found.min_gap = best;
    }
}

impl SweepAndPrune {
    /// As [`search_into`](Self::search_into) with distances to the nearest periodic image.
    ///
    /// Along a periodic x each disc in the left half of the period gets a copy shifted by +L:
    /// every pair whose nearest images are across the seam then meets as (disc, copy) in one
    /// sweep, so pairs and the minimum gap stay exact (given r_A + r_B < L/2). A periodic y
    /// only changes the distance (nearest image in y). Sorted from scratch: O(N log N).
    pub fn search_periodic_into(&mut self, discs: &[Disc], period: &Periodicity, found: &mut Neighbours) {
        if !period.is_periodic() {
            return self.search_into(discs, found);
        }
        found.pairs.clear();
        found.near.clear();
        found.min_gap = f64::INFINITY;
        if discs.len() <= 1 {
            return;
        }
        self.images.clear();
        for (i, d) in discs.iter().enumerate().filter(|(_, d)| !d.is_removed()) {
            let x = period.wrap(d.position).x;
            self.images.push((i, x, x - d.radius()));
            if let (Some(lo), Some(l)) = (period.start(0), period.length(0)) {
                if x - lo < 0.5 * l {
                    self.images.push((i, x + l, x + l - d.radius()));
                }
            }
        }
        self.images.sort_unstable_by(|a, b| a.2.total_cmp(&b.2));
        let mut best = f64::INFINITY;
        let images = &self.images;
        let margin = self.margin;
        for (a, &(i, xi, _)) in images.iter().enumerate() {
            let di = &discs[i];
            let right_i = xi + di.radius();
            for &(j, xj, left_j) in &images[a + 1..] {
                let slack = 1e-12 * (right_i.abs() + left_j.abs());
                if left_j - right_i > best.max(margin) + slack {
                    break;
                }
                let dj = &discs[j];
                if i == j || (di.is_fixed() && dj.is_fixed()) {
                    continue;
                }
                let dy = period.min_image(Vector::new(0.0, dj.position.y - di.position.y)).y;
                let gap = (xj - xi).hypot(dy) - (di.radius() + dj.radius());
                best = best.min(gap);
                if gap < 0.0 {
                    found.pairs.push((i.min(j), i.max(j)));
                } else if gap < margin {
                    found.near.push((i.min(j), i.max(j), gap));
                }
            }
        }
        found.pairs.sort_unstable();
        found.pairs.dedup();
        found.near.sort_unstable_by_key(|a| (a.0, a.1));
        found.near.dedup_by(|a, b| (a.0, a.1) == (b.0, b.1));
        found.min_gap = best;
    }
}

/// Overlapping pairs and minimum gap with nearest-image distances by testing every pair,
/// O(N²): the reference the periodic sweep is checked against.
pub fn brute_force_periodic(discs: &[Disc], period: &Periodicity) -> Neighbours {
    let mut found = Neighbours { pairs: Vec::new(), min_gap: f64::INFINITY, near: Vec::new() };
    for i in 0..discs.len() {
        for j in i + 1..discs.len() {
            if (discs[i].is_fixed() && discs[j].is_fixed()) || discs[i].is_removed() || discs[j].is_removed() {
                continue;
            }
            let d = period.min_image(discs[j].position - discs[i].position);
            let gap = d.norm() - (discs[i].radius() + discs[j].radius());
            found.min_gap = found.min_gap.min(gap);
            if gap < 0.0 {
                found.pairs.push((i, j));
            }
        }
    }
    found
}

/// Overlapping pairs and minimum gap by testing every pair, O(N²): the reference the sweep is
/// checked against.
pub fn brute_force(discs: &[Disc]) -> Neighbours {
    let mut found = Neighbours { pairs: Vec::new(), min_gap: f64::INFINITY, near: Vec::new() };
    for i in 0..discs.len() {
        for j in i + 1..discs.len() {
            if (discs[i].is_fixed() && discs[j].is_fixed()) || discs[i].is_removed() || discs[j].is_removed() {
                continue;
            }
            let gap = surface_gap(&discs[i], &discs[j]);
            found.min_gap = found.min_gap.min(gap);
            if gap < 0.0 {
                found.pairs.push((i, j));
            }
        }
    }
    found
}

/// Unit normal from disc A's centre to disc B's; +x when the centres coincide.
pub(crate) fn centre_normal(a: Vector, b: Vector) -> (Vector, f64) {
    let d = b - a;
    let distance = d.norm();
    if distance > 0.0 {
        (d / distance, distance)
    } else {
        (Vector::new(1.0, 0.0), 0.0)
    }
}
