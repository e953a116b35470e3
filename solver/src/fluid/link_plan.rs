//! The boundary links in execution form: runs of plain copies (periodic images and
//! bounce-back, both f[to] = f[from]) merged into strided block copies, every other rule
//! applied link by link in its original order.
//!
//! Why: on a small periodic domain the halo copies are a few thousand single links, applied
//! serially before the parallel kernel. One by one they cost about 4 % of a 256² step on one
//! thread and twice that share on two (measured with `benches/examples/overhead_lab.rs`); as
//! row copies (north and south halos are contiguous in each plane) and strided column copies
//! they cost a fraction of that. The bounce-back links of a channel's side walls are the same
//! kind of copy: row copies along a south or north wall, one strided run per direction along
//! a west or east wall.

use super::boundary::{apply_rules, outflow_shift, Link, LinkRule, OutflowNodes};
use super::layout::Layout;
use super::link_rows::{RowCopies, Run};
use crate::real::Real;

/// One step of a plan.
#[derive(Clone, Debug)]
enum Step {
    /// f[to + k·to_stride] = f[from + k·from_stride] for k < len.
    Copy { to: usize, from: usize, len: usize, to_stride: usize, from_stride: isize },
    /// `links[start..end]`, one by one, in order.
    Rules { start: usize, end: usize },
}

/// The links of a domain and the order they are applied in.
#[derive(Clone, Debug)]
pub struct LinkPlan<T> {
    links: Vec<Link<T>>,
    steps: Vec<Step>,
    /// Every index the plan touches is below this.
    bound: usize,
    /// The first interior nodes of outflow sides, whose mean density the outflow links use.
    outflow: OutflowNodes<T>,
}

impl<T: Real> LinkPlan<T> {
    /// Plans `links` (in the order [`apply_links`] would apply them). A maximal block of
    /// consecutive `Copy` and `BounceBack` links is reordered (sorted by target) and merged
    /// into strided runs only when no link of the block reads what another one writes, so the
    /// result is the same as applying the links in order.
    pub fn new(mut links: Vec<Link<T>>) -> Self {
        links.shrink_to_fit();
        let mut steps = Vec::new();
        let mut bound = 0;
        for l in &links {
            bound = bound.max(l.to + 1);
            let reads: &[usize] = match &l.rule {
                LinkRule::Copy { from } | LinkRule::BounceBack { from } => std::slice::from_ref(from),
                LinkRule::MovingWall { from, .. } | LinkRule::Inflow { from, .. } => std::slice::from_ref(from),
                LinkRule::Interpolated { from, .. } => from,
                LinkRule::Pressure { .. } | LinkRule::Outflow { .. } => &[],
            };
            for &r in reads {
                bound = bound.max(r + 1);
            }
        }
        let is_copy = |l: &Link<T>| matches!(l.rule, LinkRule::Copy { .. } | LinkRule::BounceBack { .. });
        let bounce = |l: &Link<T>| matches!(l.rule, LinkRule::BounceBack { .. });
        for block in same_kind(&links, 0..links.len(), is_copy) {
            if !is_copy(&links[block.start]) {
                steps.push(Step::Rules { start: block.start, end: block.end });
            } else if let Some(runs) = copy_runs(&links[block.clone()]) {
                steps.extend(runs);
            } else {
                // A periodic image that reads a solid node's bounce-back target (a solid on a
                // periodic edge) forbids reordering the block as a whole: merge its runs of one
                // kind (solid links first, then the ring) each on its own, in order.
                for part in same_kind(&links, block, bounce) {
                    match copy_runs(&links[part.clone()]) {
                        Some(runs) => steps.extend(runs),
                        None => steps.push(Step::Rules { start: part.start, end: part.end }),
                    }
                }
            }
        }
        steps.shrink_to_fit();
        let outflow = OutflowNodes::new(&links);
        Self { links, steps, bound, outflow }
    }

    /// Heap bytes of the links, the plan's steps and the outflow node lists.
    pub fn heap_bytes(&self) -> usize {
        use crate::memory::vec_bytes;
        vec_bytes(&self.links) + vec_bytes(&self.steps) + self.outflow.heap_bytes()
    }

    pub fn links(&self) -> &[Link<T>] {
        &self.links
    }

    /// The plan grouped by the interior row that reads each target, for filling it band by
    /// band inside the kernel's tasks; `None` unless every link is a plain copy that can be
    /// applied in any order (no outflow, inflow, moving or curved wall rule).
    pub(crate) fn by_rows(&self, layout: &Layout) -> Option<RowCopies> {
        let runs: Option<Vec<Run>> = self
            .steps
            .iter()
            .map(|s| match *s {
                Step::Copy { to, from, len, to_stride, from_stride } => {
                    Some(Run { to, from, len, to_stride, from_stride })
                }
                Step::Rules { .. } => None,
            })
            .collect();
        RowCopies::new(&runs?, layout)
    }

    /// Fills the links into `f` (see [`apply_links`] for `inflow_scale` and `force`).
    pub fn apply(&self, f: &mut [T], layout: &Layout, inflow_scale: T, force: (T, T)) {
        assert!(f.len() >= self.bound, "population buffer shorter than the links it was planned for");
        // Over every outflow link of the plan, whichever blocks they fall in.
        let shift = outflow_shift(f, layout, &self.outflow);
        for s in &self.steps {
            match *s {
                Step::Copy { to, from, len, to_stride: 1, from_stride: 1 } => f.copy_within(from..from + len, to),
                Step::Copy { to, from, len, to_stride, from_stride } => {
                    for k in 0..len {
                        let (t, s) = (to + k * to_stride, (from as isize + k as isize * from_stride) as usize);
                        // SAFETY: `new` checked every target and source of the run against
                        // `bound`, and `f` is at least that long (asserted above).
                        unsafe { *f.get_unchecked_mut(t) = *f.get_unchecked(s) };
                    }
                }
                Step::Rules { start, end } => {
                    apply_rules(f, layout, &self.links[start..end], inflow_scale, force, shift)
                }
            }
        }
    }
}

/// The maximal runs of `range` whose links have the same `kind`, in order.
fn same_kind<T>(
    links: &[Link<T>],
    range: std::ops::Range<usize>,
    kind: impl Fn(&Link<T>) -> bool,
) -> Vec<std::ops::Range<usize>> {
    let mut blocks = Vec::new();
    let mut k = range.start;
    while k < range.end {
        let first = k;
        while k < range.end && kind(&links[k]) == kind(&links[first]) {
            k += 1;
        }
        blocks.push(first..k);
    }
    blocks
}

/// The block of plain copies as strided runs, or `None` when a link reads another's target.
fn copy_runs<T>(block: &[Link<T>]) -> Option<Vec<Step>> {
    let from_of = |l: &Link<T>| match l.rule {
        LinkRule::Copy { from } | LinkRule::BounceBack { from } => from,
        _ => unreachable!("a copy block holds only copies"),
    };
    let mut pairs: Vec<(usize, usize)> = block.iter().map(|l| (l.to, from_of(l))).collect();
    pairs.sort_unstable();
    if pairs.windows(2).any(|w| w[0].0 == w[1].0)
        || pairs.iter().any(|p| pairs.binary_search_by_key(&p.1, |q| q.0).is_ok())
    {
        return None;
    }
    let mut runs = Vec::new();
    let mut k = 0;
    while k < pairs.len() {
        let (to, from) = pairs[k];
        let mut len = 1;
        let (mut ts, mut fs) = (0usize, 0isize);
        if k + 1 < pairs.len() {
            ts = pairs[k + 1].0 - to;
            fs = pairs[k + 1].1 as isize - from as isize;
            while k + len < pairs.len()
                && pairs[k + len].0 == to + len * ts
                && pairs[k + len].1 as isize == from as isize + len as isize * fs
            {
                len += 1;
            }
        }
        if len == 1 {
            (ts, fs) = (1, 1);
        }
        runs.push(Step::Copy { to, from, len, to_stride: ts, from_stride: fs });
        k += len;
    }
    Some(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::boundary::{apply_links, build_links, SideCondition, Sides};

    fn filled(layout: &Layout) -> Vec<f64> {
        (0..layout.len()).map(|k| (k as f64 * 0.618).sin()).collect()
    }

    #[test]
    fn the_plan_fills_exactly_what_the_links_fill_in_order() {
        let layout = Layout::new(13, 7);
        let mut solid = [false; 13 * 7];
        solid[3 * 13 + 5] = true;
        let walls = Sides::channel(SideCondition::Wall, SideCondition::Wall);
        let upright = Sides { west: SideCondition::Wall, east: SideCondition::Wall, ..Sides::periodic() };
        let open = Sides {
            west: SideCondition::Outflow { density: 1.0 },
            east: SideCondition::Outflow { density: 0.99 },
            south: SideCondition::Periodic,
            north: SideCondition::Periodic,
        };
        for (sides, mask) in [
            (Sides::periodic(), None),
            (Sides::periodic(), Some(&solid[..])),
            (walls, Some(&solid[..])),
            (upright.clone(), None),
            (upright, Some(&solid[..])),
            (open, Some(&solid[..])),
        ] {
            let links = build_links::<f64>(&layout, &sides, mask);
            let plan = LinkPlan::new(links.clone());
            let (mut a, mut b) = (filled(&layout), filled(&layout));
            apply_links(&mut a, &layout, &links, 1.0, (0.0, 0.0));
            plan.apply(&mut b, &layout, 1.0, (0.0, 0.0));
            assert!(a == b, "plan and links differ");
        }
    }

    #[test]
    fn periodic_halo_copies_become_a_few_runs() {
        let layout = Layout::new(256, 256);
        let links = build_links::<f64>(&layout, &Sides::periodic(), None);
        let plan = LinkPlan::new(links);
        let runs = plan.steps.iter().filter(|s| matches!(s, Step::Copy { .. })).count();
        // 4 sides × 3 directions × (one run along the side + the wrapped ends) and the corners.
        assert!(runs < 100, "{runs} runs for {} links", plan.links().len());
    }

    #[test]
    fn a_solid_node_on_a_periodic_edge_keeps_the_ring_merged() {
        let layout = Layout::new(40, 30);
        let mut solid = vec![false; 40 * 30];
        solid[10 * 40] = true; // x = 0: its bounce-back targets are read by the x-periodic images
        let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
        let links = build_links::<f64>(&layout, &sides, Some(&solid));
        let plan = LinkPlan::new(links.clone());
        let (mut a, mut b) = (filled(&layout), filled(&layout));
        apply_links(&mut a, &layout, &links, 1.0, (0.0, 0.0));
        plan.apply(&mut b, &layout, 1.0, (0.0, 0.0));
        assert!(a == b, "plan and links differ");
        let rules: usize =
            plan.steps.iter().map(|s| if let Step::Rules { start, end } = s { end - start } else { 0 }).sum();
        assert!(rules < 20, "{rules} of {} links applied one by one", links.len());
        // Some copies read others' targets: their order matters, so no task fills them alone.
        assert!(plan.by_rows(&layout).is_none());
    }

    #[test]
    fn side_wall_bounce_back_becomes_a_few_runs() {
        // An upright channel (walls west and east), as the settling scenes: 652 rows.
        let layout = Layout::new(30, 652);
        let sides = Sides { west: SideCondition::Wall, east: SideCondition::Wall, ..Sides::periodic() };
        let plan = LinkPlan::new(build_links::<f64>(&layout, &sides, None));
        let rules = plan.steps.iter().filter(|s| matches!(s, Step::Rules { .. })).count();
        let runs = plan.steps.iter().filter(|s| matches!(s, Step::Copy { .. })).count();
        assert!(rules == 0 && runs < 100, "{runs} runs and {rules} rule blocks for {} links", plan.links().len());
    }
}
