//! The plain copies of a link plan grouped by the interior row that pulls their targets, so
//! that each task of the kernel fills the halo entries its own rows read, just before it
//! computes them, inside the step's one fork–join instead of a serial pass before it.
//!
//! Why it is race-free: a pull step reads entry f_i at plane index p only at node p + e_i, so
//! each link target has exactly one reader, and a task that fills the targets its rows read
//! writes entries no other task reads or writes. The sources are interior entries of the
//! previous step that no link writes (checked when the rows are planned), read by anyone.

use super::layout::Layout;
use crate::lattice::{E, Q};
use std::ops::Range;

/// f[to + k·to_stride] = f[from + k·from_stride] for k < len.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Run {
    pub to: usize,
    pub from: usize,
    pub len: usize,
    pub to_stride: usize,
    pub from_stride: isize,
}

impl Run {
    fn at(&self, k: usize) -> (usize, usize) {
        (self.to + k * self.to_stride, (self.from as isize + k as isize * self.from_stride) as usize)
    }

    fn part(&self, k: Range<usize>) -> Run {
        let (to, from) = self.at(k.start);
        Run { to, from, len: k.end - k.start, ..*self }
    }
}

/// A run whose k-th target is pulled by row `row0 + k·step` (a wall or periodic column).
#[derive(Clone, Copy, Debug)]
struct Column {
    run: Run,
    row0: usize,
    step: usize,
}

/// A plan's copies by reader row: runs read by one row each, in row order with an index, and
/// column runs cut at a band's rows when it is filled.
#[derive(Clone, Debug)]
pub(crate) struct RowCopies {
    rows: Vec<Run>,
    /// `rows[starts[y]..starts[y + 1]]` are read by row y.
    starts: Vec<usize>,
    columns: Vec<Column>,
    /// Every index filled or read is below this.
    bound: usize,
    /// The layout the reader rows were found for.
    layout: Layout,
}

impl RowCopies {
    /// The copies `runs` by reader row, or `None` when they cannot be filled band by band:
    /// a target read by no interior node, two copies to one target, or a copy reading
    /// another's target (then the order of the copies matters).
    pub(super) fn new(runs: &[Run], layout: &Layout) -> Option<Self> {
        let mut targets: Vec<usize> = Vec::new();
        let mut sources: Vec<usize> = Vec::new();
        let mut bound = 0;
        for r in runs {
            for k in 0..r.len {
                // Checked: a run's last index must exist before `at` may compute it.
                let t = r.to.checked_add(k.checked_mul(r.to_stride)?)?;
                let s = (r.from as isize).checked_add((k as isize).checked_mul(r.from_stride)?)?;
                let s = usize::try_from(s).ok()?;
                if t >= layout.len() || s >= layout.len() {
                    return None;
                }
                targets.push(t);
                sources.push(s);
                bound = bound.max(t + 1).max(s + 1);
            }
        }
        targets.sort_unstable();
        if targets.windows(2).any(|w| w[0] == w[1]) || sources.iter().any(|s| targets.binary_search(s).is_ok()) {
            return None;
        }
        let reader = |t: usize| reader_row(layout, t);
        let (mut singles, mut columns) = (Vec::new(), Vec::new());
        for r in runs {
            let rows: Option<Vec<usize>> = (0..r.len).map(|k| reader(r.at(k).0)).collect();
            let rows = rows?;
            let step = if r.len > 1 { rows[1].wrapping_sub(rows[0]) } else { 0 };
            if r.len > 1 && step >= 1 && step < layout.ny() && rows.windows(2).all(|w| w[1] == w[0] + step) {
                columns.push(Column { run: *r, row0: rows[0], step });
                continue;
            }
            // Otherwise the maximal parts read by one row.
            let mut k = 0;
            while k < r.len {
                let first = k;
                while k < r.len && rows[k] == rows[first] {
                    k += 1;
                }
                singles.push((rows[first], r.part(first..k)));
            }
        }
        singles.sort_by_key(|&(y, run)| (y, run.to));
        let mut starts = vec![0; layout.ny() + 1];
        for &(y, _) in &singles {
            starts[y + 1] += 1;
        }
        for y in 0..layout.ny() {
            starts[y + 1] += starts[y];
        }
        let rows = singles.into_iter().map(|(_, r)| r).collect();
        Some(Self { rows, starts, columns, bound, layout: *layout })
    }

    /// Fills the targets that interior rows `rows` pull.
    ///
    /// # Safety
    /// `f` points to at least `bound` elements (the fluid's buffer, `layout.len()`), `rows`
    /// lies within the rows this was planned for, and during the call no other thread reads
    /// or writes the targets these rows pull, nor writes any source (the kernel's tasks, which
    /// hold disjoint rows, satisfy both).
    pub(super) unsafe fn fill<T: Copy>(&self, f: *mut T, rows: Range<usize>) {
        let copy = |r: &Run, k: Range<usize>| {
            for k in k {
                let (t, s) = r.at(k);
                // SAFETY: below `bound` (checked when planned), and the caller's contract.
                unsafe { *f.add(t) = *f.add(s) };
            }
        };
        let (a, b) = (rows.start.min(self.starts.len() - 1), rows.end.min(self.starts.len() - 1));
        for r in &self.rows[self.starts[a]..self.starts[b]] {
            if r.to_stride == 1 && r.from_stride == 1 {
                // SAFETY: as above; a source is never a target, so the ranges do not overlap.
                unsafe { std::ptr::copy_nonoverlapping(f.add(r.from), f.add(r.to), r.len) };
            } else {
                copy(r, 0..r.len);
            }
        }
        for c in &self.columns {
            // The k whose reader row row0 + k·step lies in rows.
            let first = |y: usize| y.saturating_sub(c.row0).div_ceil(c.step).min(c.run.len);
            copy(&c.run, first(rows.start)..first(rows.end));
        }
    }

    /// The layout the copies were planned for.
    pub(crate) fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Every index filled or read is below this.
    pub(crate) fn bound(&self) -> usize {
        self.bound
    }

    /// Heap bytes of the runs and the row index.
    pub(crate) fn heap_bytes(&self) -> usize {
        use crate::memory::vec_bytes;
        vec_bytes(&self.rows) + vec_bytes(&self.starts) + vec_bytes(&self.columns)
    }
}

/// The interior row that pulls buffer entry `t`, if an interior node pulls it.
fn reader_row(layout: &Layout, t: usize) -> Option<usize> {
    let (i, p) = (t / layout.plane(), t % layout.plane());
    if i >= Q {
        return None;
    }
    let sx = layout.sx() as isize;
    let n = p as isize + E[i][0] as isize + E[i][1] as isize * sx;
    let (x, y) = (n.rem_euclid(sx) - 1, n.div_euclid(sx) - 1);
    (n >= 0 && layout.contains(x, y)).then_some(y as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::band_rows::Source;
    use crate::fluid::boundary::{build_links, SideCondition, Sides};
    use crate::fluid::link_plan::LinkPlan;
    use crate::fluid::stream_collide::{KernelConfig, KernelPrecision};
    use crate::fluid::{Bgk, CollisionOperator};

    #[test]
    fn a_step_filling_its_links_band_by_band_is_bitwise_the_step_after_a_serial_fill() {
        // 17 × 150 in tasks of 1, 4 and 150 rows; the corners' diagonal links cross the bands.
        let layout = Layout::new(17, 150);
        let mut solid = vec![false; 17 * 150];
        for k in [40 * 17 + 6, 40 * 17 + 7, 41 * 17 + 6, 3 * 17] {
            solid[k] = true;
        }
        // A comb of solid nodes every other row: bounce-back columns read by every second row.
        for y in (60..120).step_by(2) {
            solid[y * 17 + 11] = true;
        }
        let upright = Sides { west: SideCondition::Wall, east: SideCondition::Wall, ..Sides::periodic() };
        let walls = Sides {
            west: SideCondition::Wall,
            east: SideCondition::Wall,
            ..Sides::channel(SideCondition::Wall, SideCondition::Wall)
        };
        let op: CollisionOperator<f64> = Bgk::new(0.7).into();
        let cases = [(Sides::periodic(), None), (upright, Some(&solid[..])), (walls, Some(&solid[..]))];
        for ((sides, mask), rows_per_task) in cases.iter().flat_map(|c| [1, 4, 150].map(|r| (c.clone(), r))) {
            let config = KernelConfig { rows_per_task, ..KernelConfig::auto::<f64>(&layout) };
            let plan = LinkPlan::new(build_links::<f64>(&layout, &sides, mask));
            let rows = plan.by_rows(&layout).expect("plain copies in any order");
            assert_eq!(rows.columns.iter().any(|c| c.step == 2), mask.is_some(), "the comb's columns");
            let start: Vec<f64> = (0..layout.len()).map(|k| (1.0 + 0.05 * (k as f64 * 0.618).sin()) / 9.0).collect();
            let mut serial = (start.clone(), vec![0.0; layout.len()]);
            plan.apply(&mut serial.0, &layout, 1.0, (0.0, 0.0));
            f64::stream_collide_op(Source::ready(&serial.0), &mut serial.1, &layout, &op, None, false, config, None);
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
                let (mut src, mut dst) = (start.clone(), vec![0.0; layout.len()]);
                pool.install(|| {
                    let source = Source::filled_by_rows(&mut src, &rows);
                    f64::stream_collide_op(source, &mut dst, &layout, &op, None, false, config, None)
                });
                assert!(src == serial.0, "the halo differs ({threads} threads)");
                assert!(dst == serial.1, "the step differs ({threads} threads)");
            }
        }
    }

    #[test]
    fn every_target_is_filled_by_the_band_of_its_reader_and_only_there() {
        let layout = Layout::new(5, 7);
        let (sx, plane) = (layout.sx(), layout.plane());
        // West halo of plane 1 (a column, one reader row per k) and the south halo of plane 2
        // (one row), as a wall's bounce-back copies.
        let west = Run {
            to: plane + layout.node(-1, 0),
            from: 3 * plane + layout.node(0, 0),
            len: 7,
            to_stride: sx,
            from_stride: sx as isize,
        };
        let south = Run {
            to: 2 * plane + layout.node(0, -1),
            from: 4 * plane + layout.node(0, 0),
            len: 5,
            to_stride: 1,
            from_stride: 1,
        };
        let plan = RowCopies::new(&[west, south], &layout).expect("plain copies");
        let base: Vec<f64> = (0..layout.len()).map(|k| k as f64).collect();
        for bands in [&[0..3, 3..7][..], &[0..1, 1..4, 4..7], &[0..2, 2..3, 3..7]] {
            let mut f = base.clone();
            for rows in bands {
                let before = f.clone();
                unsafe { plan.fill(f.as_mut_ptr(), rows.clone()) };
                for (k, (&a, &b)) in f.iter().zip(&before).enumerate() {
                    if a != b {
                        assert!(rows.contains(&reader_row(&layout, k).unwrap()), "entry {k} filled by band {rows:?}");
                    }
                }
            }
            for k in 0..7 {
                assert_eq!(f[west.at(k).0], base[west.at(k).1]);
            }
            for k in 0..5 {
                assert_eq!(f[south.at(k).0], base[south.at(k).1]);
            }
        }
        // A copy that reads another's target cannot be filled out of order.
        let chained = Run {
            to: 3 * plane + layout.node(0, 0),
            from: 6 * plane + layout.node(1, 1),
            len: 1,
            to_stride: 1,
            from_stride: 1,
        };
        assert!(RowCopies::new(&[west, chained], &layout).is_none());
    }
}
