//! The solid map of the PSM overlay: every lattice cell a disc covers, with its solid fraction ε.
//!
//! Each disc's cells are generated on its own bounding box, in rows (j outer, i inner), and
//! kept per disc: an update recomputes only the discs whose centre or radius changed (a fixed
//! or resting disc costs nothing), in parallel over discs. The cost is O(covered cells), never
//! O(domain). The discs' lists are then concatenated in disc order; when two bounding boxes may
//! share a cell the whole map is stably ordered by node (a counting sort on rows, then each
//! row sorted by x in parallel), so the cells of one node form one run. Both orders are
//! exactly those of a stable sort of the disc-major list, whatever the number of threads.

use super::psm::SolidDisc;
use super::solid_fraction::{cell_fraction, CellEdges};
use crate::fluid::Layout;
use rayon::prelude::*;

/// One (cell, disc) pair of the solid map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoveredCell {
    /// Plane index of the node in the population buffers.
    pub node: usize,
    /// Interior node coordinates.
    pub x: usize,
    pub y: usize,
    /// Index of the disc.
    pub disc: usize,
    /// Solid fraction ε of this disc in the cell.
    pub fraction: f64,
    /// Node centre minus disc centre (lattice units), unwrapped across periodic sides.
    pub offset: [f64; 2],
}

/// What the cells of one map depend on besides the discs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Grid {
    nx: usize,
    ny: usize,
    sx: usize,
    periodic: [bool; 2],
}

impl Grid {
    fn of(layout: &Layout, periodic: [bool; 2]) -> Self {
        Grid { nx: layout.nx(), ny: layout.ny(), sx: layout.sx(), periodic }
    }
}

/// The cells of one disc, with the centre and radius (bit patterns) they were computed for.
#[derive(Clone, Debug, Default)]
struct DiscCells {
    key: Option<[u64; 3]>,
    /// Bounding box [x_lo, x_hi, y_lo, y_hi] (inclusive cell ranges); `None` without a radius.
    bounds: Option<[i64; 4]>,
    cells: Vec<CoveredCell>,
    /// The upper rows' cells when the box was split between two threads (then `cells` holds
    /// the lower rows'): the disc's list is `cells` then `upper`.
    upper: Vec<CoveredCell>,
}

impl DiscCells {
    /// The disc's cells in order.
    fn all(&self) -> impl Iterator<Item = &CoveredCell> {
        self.cells.iter().chain(&self.upper)
    }
}

/// Discs per rayon task of the update (below it the update stays on the calling thread).
const DISCS_PER_TASK: usize = 8;

/// Cells of a bounding box from which a disc updated alone splits its rows between two rayon
/// tasks: with one or two discs (a settling disc of 20 cells has a 441-cell box) the map update
/// is the only serial phase of a coupled step left before the kernel's fork–join.
const SPLIT_BOX_CELLS: i64 = 256;

/// The solid map: every cell with ε > 0, grouped by node (sorted by node index, then disc).
#[derive(Clone, Debug, Default)]
pub struct SolidMap {
    cells: Vec<CoveredCell>,
    /// Start of each run of cells of one node in `cells`, then `cells.len()`.
    groups: Vec<usize>,
    /// In disc order (no two discs share a cell): where each disc's cells start in `cells`,
    /// then `cells.len()`; empty when the map is ordered by node.
    disc_starts: Vec<usize>,
    /// The discs' own lists, valid for `grid`.
    per_disc: Vec<DiscCells>,
    grid: Option<Grid>,
    /// Runs of consecutive groups `[g0, g1)` lying in one row, ordered by row (stably), and
    /// where the runs of each row start, then `row_runs.len()` (one entry per row up to the
    /// highest covered row, plus one).
    row_runs: Vec<[usize; 2]>,
    row_starts: Vec<usize>,
    /// Scratch: bounding boxes, the row counts of the counting sort, and the runs by row
    /// before they are ordered (row, g0, g1).
    boxes: Vec<[i64; 4]>,
    rows: Vec<usize>,
    runs: Vec<[usize; 3]>,
}

impl SolidMap {
    /// The map of `discs` on `layout`. `periodic` = [x, y] says which directions wrap;
    /// elsewhere cells outside the interior are dropped. Nodes with `excluded[y·nx + x]` (fixed
    /// obstacle nodes) are left out.
    pub fn build(discs: &[SolidDisc], layout: &Layout, periodic: [bool; 2], excluded: Option<&[bool]>) -> Self {
        let mut map = Self::default();
        map.rebuild(discs, layout, periodic, excluded);
        map
    }

    /// Rebuilds the map in place from scratch (keeps the allocation).
    pub fn rebuild(&mut self, discs: &[SolidDisc], layout: &Layout, periodic: [bool; 2], excluded: Option<&[bool]>) {
        self.grid = None;
        self.update(discs, layout, periodic, excluded);
    }

    /// Updates the map for the discs' new positions, recomputing only the discs whose centre
    /// or radius changed since the last update. `excluded` must be the mask of the previous
    /// update (the overlay's, fixed for its life); use [`rebuild`](Self::rebuild) otherwise.
    pub(crate) fn update(
        &mut self,
        discs: &[SolidDisc],
        layout: &Layout,
        periodic: [bool; 2],
        excluded: Option<&[bool]>,
    ) {
        let grid = Grid::of(layout, periodic);
        if self.grid != Some(grid) || self.per_disc.len() != discs.len() {
            self.per_disc.clear();
            self.per_disc.resize_with(discs.len(), DiscCells::default);
            self.grid = Some(grid);
        }
        let many = discs.len() >= 2 * DISCS_PER_TASK;
        let refresh = |(k, entry): (usize, &mut DiscCells)| {
            let d = &discs[k];
            let key = [d.center[0].to_bits(), d.center[1].to_bits(), d.radius.to_bits()];
            let moved = entry.key != Some(key);
            if moved {
                entry.key = Some(key);
                entry.bounds = disc_cells(k, d, layout, grid, excluded, !many, entry);
            }
            moved
        };
        let moved = if many {
            self.per_disc.par_iter_mut().with_min_len(DISCS_PER_TASK).enumerate().map(refresh).filter(|&m| m).count()
        } else {
            self.per_disc.iter_mut().enumerate().map(refresh).filter(|&m| m).count()
        };
        // Resting discs (a settled bed): the map stands as it is.
        if moved == 0 && !self.groups.is_empty() {
            return;
        }

        self.boxes.clear();
        self.boxes.extend(self.per_disc.iter().filter_map(|e| e.bounds));
        let n = [grid.nx as i64, grid.ny as i64];
        // A box wider than a periodic side covers some nodes twice: ordered by node as well,
        // so that distinct runs always have distinct nodes.
        let wraps_onto_itself =
            self.boxes.iter().any(|b| (0..2).any(|a| periodic[a] && b[2 * a + 1] - b[2 * a] + 1 > n[a]));
        let shared = wraps_onto_itself || boxes_may_share_cells(&mut self.boxes, n, periodic);
        let total: usize = self.per_disc.iter().map(|e| e.cells.len() + e.upper.len()).sum();
        self.cells.clear();
        self.disc_starts.clear();
        if !shared {
            for e in &self.per_disc {
                self.disc_starts.push(self.cells.len());
                self.cells.extend_from_slice(&e.cells);
                self.cells.extend_from_slice(&e.upper);
            }
            self.disc_starts.push(self.cells.len());
        } else {
            self.sort_by_node(total, grid.ny);
        }
        self.group();
    }

    /// The runs of cells of one node (`groups`), and the runs of groups by row.
    fn group(&mut self) {
        self.groups.clear();
        self.runs.clear();
        for (i, c) in self.cells.iter().enumerate() {
            if i == 0 || self.cells[i - 1].node != c.node {
                let g = self.groups.len();
                self.groups.push(i);
                match self.runs.last_mut() {
                    Some(r) if r[0] == c.y => r[2] = g + 1,
                    _ => self.runs.push([c.y, g, g + 1]),
                }
            }
        }
        self.groups.push(self.cells.len());
        // A counting sort of the runs on their row (stable).
        let rows = self.runs.iter().map(|r| r[0] + 1).max().unwrap_or(0);
        self.row_starts.clear();
        self.row_starts.resize(rows + 1, 0);
        for r in &self.runs {
            self.row_starts[r[0] + 1] += 1;
        }
        for y in 0..rows {
            self.row_starts[y + 1] += self.row_starts[y];
        }
        self.rows.clear();
        self.rows.extend_from_slice(&self.row_starts);
        self.row_runs.clear();
        self.row_runs.resize(self.runs.len(), [0; 2]);
        for r in &self.runs {
            let slot = &mut self.rows[r[0]];
            self.row_runs[*slot] = [r[1], r[2]];
            *slot += 1;
        }
    }

    /// The runs of groups `[g0, g1)` (see [`groups`](Self::groups)) whose nodes lie in rows
    /// `rows`, each run within one row, ordered by row.
    pub fn runs_in_rows(&self, rows: std::ops::Range<usize>) -> &[[usize; 2]] {
        let last = self.row_starts.len().saturating_sub(1);
        let (a, b) = (rows.start.min(last), rows.end.min(last));
        if a >= b {
            return &[];
        }
        &self.row_runs[self.row_starts[a]..self.row_starts[b]]
    }

    /// The disc-major list stably ordered by node: a counting sort on rows, then each row
    /// stably sorted by x (node = (y + 1)·sx + x + 1 grows with (y, x)).
    fn sort_by_node(&mut self, total: usize, ny: usize) {
        self.rows.clear();
        self.rows.resize(ny + 1, 0);
        for c in self.per_disc.iter().flat_map(DiscCells::all) {
            self.rows[c.y + 1] += 1;
        }
        for y in 0..ny {
            self.rows[y + 1] += self.rows[y];
        }
        let filler = CoveredCell { node: 0, x: 0, y: 0, disc: 0, fraction: 0.0, offset: [0.0; 2] };
        self.cells.resize(total, filler);
        for c in self.per_disc.iter().flat_map(DiscCells::all) {
            let slot = &mut self.rows[c.y];
            self.cells[*slot] = *c;
            *slot += 1;
        }
        if total >= 4096 {
            self.cells.par_chunk_by_mut(|a, b| a.y == b.y).for_each(|row| row.sort_by_key(|c| c.x));
        } else {
            self.cells.chunk_by_mut(|a, b| a.y == b.y).for_each(|row| row.sort_by_key(|c| c.x));
        }
    }

    /// A map from explicit cells (tests, or maps built elsewhere); they are sorted by node.
    pub fn from_cells(mut cells: Vec<CoveredCell>) -> Self {
        cells.sort_by_key(|c| c.node);
        let mut map = Self { cells, ..Self::default() };
        map.group();
        map
    }

    /// Where each disc's cells start in [`cells`](Self::cells), then its length, when they
    /// lie disc by disc (no two discs share a cell); `None` when the map is ordered by node.
    pub fn disc_starts(&self) -> Option<&[usize]> {
        (!self.disc_starts.is_empty()).then_some(&self.disc_starts[..])
    }

    /// The covered cells.
    pub fn cells(&self) -> &[CoveredCell] {
        &self.cells
    }

    /// The runs of cells of one node: `cells()[g[k]..g[k + 1]]` for consecutive entries of
    /// the returned list (empty for an empty map). Distinct runs have distinct nodes.
    pub fn groups(&self) -> &[usize] {
        if self.cells.is_empty() {
            &[]
        } else {
            &self.groups
        }
    }

    /// Heap bytes of the cells, the runs and the per-disc lists.
    pub fn heap_bytes(&self) -> usize {
        use crate::memory::vec_bytes;
        vec_bytes(&self.cells)
            + vec_bytes(&self.groups)
            + vec_bytes(&self.per_disc)
            + self.per_disc.iter().map(|e| vec_bytes(&e.cells) + vec_bytes(&e.upper)).sum::<usize>()
            + vec_bytes(&self.boxes)
            + vec_bytes(&self.rows)
            + vec_bytes(&self.disc_starts)
            + vec_bytes(&self.row_runs)
            + vec_bytes(&self.row_starts)
            + vec_bytes(&self.runs)
    }

    /// Σ ε over the cells of disc `k` (its area on the lattice).
    pub fn area(&self, k: usize) -> f64 {
        self.cells.iter().filter(|c| c.disc == k).map(|c| c.fraction).sum()
    }

    /// Total solid fraction of node (x, y) (0 when uncovered).
    pub fn fraction_at(&self, x: usize, y: usize) -> f64 {
        self.cells.iter().filter(|c| c.x == x && c.y == y).map(|c| c.fraction).sum::<f64>().min(1.0)
    }
}

/// The cells of disc `k` into `entry` (cleared), rows of its bounding box from the bottom,
/// each from the left; returns the bounding box (`None` for a radius that is not positive).
/// With `split`, a large box's upper rows go to a second rayon task, into `entry.upper` (the
/// same cells in the same order, in two lists of together the same length).
fn disc_cells(
    k: usize,
    d: &SolidDisc,
    layout: &Layout,
    grid: Grid,
    excluded: Option<&[bool]>,
    split: bool,
    entry: &mut DiscCells,
) -> Option<[i64; 4]> {
    entry.cells.clear();
    entry.upper.clear();
    let r = d.radius;
    if r.is_nan() || r <= 0.0 {
        return None;
    }
    let (x_lo, x_hi) = ((d.center[0] - r).floor() as i64, (d.center[0] + r).floor() as i64);
    let (y_lo, y_hi) = ((d.center[1] - r).floor() as i64, (d.center[1] + r).floor() as i64);
    let edges = CellEdges::new(d.center, r, [x_lo, x_hi], [y_lo, y_hi]);
    let rows = |js: std::ops::Range<i64>, out: &mut Vec<CoveredCell>| {
        disc_rows(k, d, layout, grid, excluded, edges.as_ref(), [x_lo, x_hi], js, out)
    };
    let box_cells = (x_hi - x_lo + 1).saturating_mul(y_hi - y_lo + 1);
    if split && box_cells >= SPLIT_BOX_CELLS && rayon::current_num_threads() > 1 {
        let mid = y_lo + (y_hi - y_lo + 1) / 2;
        let (cells, upper) = (&mut entry.cells, &mut entry.upper);
        rayon::join(|| rows(y_lo..mid, cells), || rows(mid..y_hi + 1, upper));
    } else {
        rows(y_lo..y_hi + 1, &mut entry.cells);
    }
    Some([x_lo, x_hi, y_lo, y_hi])
}

/// Appends the cells of disc `k` in box rows `js` (columns `xs[0] ..= xs[1]`) to `out`, their
/// fractions from the box's shared `edges` where it has them.
#[allow(clippy::too_many_arguments)]
fn disc_rows(
    k: usize,
    d: &SolidDisc,
    layout: &Layout,
    grid: Grid,
    excluded: Option<&[bool]>,
    edges: Option<&CellEdges>,
    xs: [i64; 2],
    js: std::ops::Range<i64>,
    out: &mut Vec<CoveredCell>,
) {
    let (nx, ny) = (grid.nx as i64, grid.ny as i64);
    for j in js {
        let y = if grid.periodic[1] { j.rem_euclid(ny) } else { j };
        if y < 0 || y >= ny {
            continue;
        }
        for i in xs[0]..=xs[1] {
            let x = if grid.periodic[0] { i.rem_euclid(nx) } else { i };
            if x < 0 || x >= nx {
                continue;
            }
            let (xu, yu) = (x as usize, y as usize);
            if excluded.map(|m| m[yu * grid.nx + xu]).unwrap_or(false) {
                continue;
            }
            let eps = match edges {
                Some(e) => e.fraction(i, j),
                None => cell_fraction(d.center, d.radius, i as f64, j as f64),
            };
            if eps > 0.0 {
                out.push(CoveredCell {
                    node: layout.node(x as isize, y as isize),
                    x: xu,
                    y: yu,
                    disc: k,
                    fraction: eps,
                    offset: [i as f64 + 0.5 - d.center[0], j as f64 + 0.5 - d.center[1]],
                });
            }
        }
    }
}

/// Whether two bounding boxes [x_lo, x_hi, y_lo, y_hi] (inclusive cell ranges) may cover a
/// common cell; boxes that wrap across a periodic side are assumed to. Sort and sweep on x_lo.
fn boxes_may_share_cells(boxes: &mut [[i64; 4]], n: [i64; 2], periodic: [bool; 2]) -> bool {
    if boxes.len() < 2 {
        return false;
    }
    for a in 0..2 {
        if periodic[a] && boxes.iter().any(|b| b[2 * a] < 0 || b[2 * a + 1] >= n[a]) {
            return true;
        }
    }
    boxes.sort_unstable_by_key(|b| b[0]);
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if boxes[j][0] > boxes[i][1] {
                break;
            }
            if boxes[j][2] <= boxes[i][3] && boxes[i][2] <= boxes[j][3] {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(x: f64, y: f64, r: f64) -> SolidDisc {
        SolidDisc::at_rest([x, y], r)
    }

    /// An update with no disc moved keeps the map; one that moves a disc gives the map built
    /// from scratch; apart, the discs' cells lie disc by disc at `disc_starts`.
    #[test]
    fn updates_match_maps_built_from_scratch() {
        let layout = Layout::new(48, 40);
        let mut discs = vec![disc(10.3, 12.6, 5.2), disc(30.1, 20.4, 6.1), disc(20.7, 33.2, 3.3)];
        let mut map = SolidMap::build(&discs, &layout, [false, false], None);
        let before = map.cells().to_vec();
        map.update(&discs, &layout, [false, false], None);
        assert_eq!(map.cells(), &before[..], "resting discs changed the map");
        discs[1].center = [30.6, 19.9];
        map.update(&discs, &layout, [false, false], None);
        let fresh = SolidMap::build(&discs, &layout, [false, false], None);
        assert_eq!(map.cells(), fresh.cells());
        assert_eq!(map.groups(), fresh.groups());
        let starts = map.disc_starts().expect("apart, the map lies disc by disc");
        assert_eq!(starts.len(), discs.len() + 1);
        for k in 0..discs.len() {
            let cells = &map.cells()[starts[k]..starts[k + 1]];
            assert!(!cells.is_empty() && cells.iter().all(|c| c.disc == k), "disc {k}'s range");
        }
        // Overlapping boxes: ordered by node, no disc ranges.
        discs[2].center = [27.0, 26.0];
        map.update(&discs, &layout, [false, false], None);
        assert!(map.disc_starts().is_none());
        assert_eq!(map.cells(), SolidMap::build(&discs, &layout, [false, false], None).cells());
    }

    #[test]
    fn a_box_split_between_threads_gives_the_same_cells() {
        // A 25 × 25 box, above the split size, clipped by the south side.
        let layout = Layout::new(40, 60);
        let discs = [disc(17.3, 9.6, 12.2)];
        let build = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            pool.install(|| SolidMap::build(&discs, &layout, [false, false], None))
        };
        let (one, two) = (build(1), build(2));
        assert!(one.cells().len() > 400);
        assert_eq!(one.cells(), two.cells());
        assert_eq!(one.groups(), two.groups());
    }
}
