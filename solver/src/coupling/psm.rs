//! The Noble–Torczynski partially saturated method (PSM) for discs.
//!
//! Per covered cell with solid fraction ε and solid velocity u_s = U + ω × (x − X):
//!
//!   f_i⁺ = f_i + (1 − B) Ω_i^f + B Ω_i^s,
//!
//! where Ω^f = c − f is the selected fluid operator's own collision (c = `collide_node(f)`, the
//! value the bulk kernel has already written at the node, so BGK gives −(f − f^eq(ρ, u))/τ and
//! TRT/MRT their moment relaxation) and B is
//! - [`Weighting::TauDependent`]: B = ε(τ − ½)/((1 − ε) + (τ − ½)), the paper's Eq. 8;
//! - [`Weighting::Fraction`]: B = ε.
//!
//! The solid collision Ω^s is
//! - [`SolidCollision::Sc1`] (the paper's Eq. 9): [f_ī − f_ī^eq(ρ, u)] − [f_i − f_i^eq(ρ, u_s)];
//! - [`SolidCollision::Sc2`] (superposition): f_i^eq(ρ, u_s) − f_i + (c_i − f_i^eq(ρ, u)), which
//!   is f_i^eq(ρ, u_s) − f_i + (1 − 1/τ)(f_i − f_i^eq(ρ, u)) for BGK;
//! - [`SolidCollision::Sc3`]: [f_ī − f_ī^eq(ρ, u_s)] − [f_i − f_i^eq(ρ, u_s)].
//!
//! The fluid gains B Σ_i Ω_i^s e_i in each cell; the particle receives the opposite,
//! F = −Σ_cells B Σ_i Ω_i^s e_i, and the torque T = Σ_cells (x − X) × F_cell with x the node
//! centre. Everything here is in lattice units (per unit depth).
//!
//! Several discs may share a cell (near contact): their fractions are summed (and scaled down
//! if the sum exceeds 1), B is computed from the total and shared in proportion to each ε_k.
//!
//! Only the cells of each disc's bounding box are visited (see [`SolidMap`]). In a coupled step
//! ([`PartiallySaturatedCells::step_fluid`]) each task of the bulk kernel re-collides the
//! covered nodes of the rows it has just written; [`PartiallySaturatedCells::collide`] does the
//! same after the kernel, in bands of rows. Each cell's share of the load is kept and summed
//! per disc in the map's fixed order, so the result does not depend on the number of threads.

pub use super::options::{SolidCollision, Weighting};
use super::psm_nodes::{NodeCollision, Runs};
pub use super::solid_map::{CoveredCell, SolidMap};
use crate::fluid::band_rows::Pulled;
use crate::fluid::{BandRows, CollisionOperator, Divergence, Fluid, Layout};
use crate::real::Real;
use rayon::prelude::*;

/// The options of the method.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PsmParams {
    pub weighting: Weighting,
    pub solid_collision: SolidCollision,
}

/// The weighting B(ε, τ).
#[inline]
pub fn weighting(w: Weighting, eps: f64, tau: f64) -> f64 {
    match w {
        Weighting::TauDependent => {
            let t = tau - 0.5;
            eps * t / ((1.0 - eps) + t)
        }
        Weighting::Fraction => eps,
    }
}

/// The relaxation time τ that sets the viscosity of an operator (its shear rate's inverse).
pub fn relaxation_time<T: Real>(op: &CollisionOperator<T>) -> f64 {
    match op {
        CollisionOperator::Bgk(c) => 1.0 / c.omega.to_f64(),
        CollisionOperator::Trt(c) => 1.0 / c.omega_plus.to_f64(),
        CollisionOperator::Mrt(c) => 1.0 / c.s_nu.to_f64(),
        CollisionOperator::Kbc(c) => 1.0 / c.omega.to_f64(),
    }
}

/// A disc as the fluid sees it (lattice units): centre, radius, velocity and angular velocity
/// (counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidDisc {
    pub center: [f64; 2],
    pub radius: f64,
    pub velocity: [f64; 2],
    pub angular_velocity: f64,
}

impl SolidDisc {
    /// A disc at rest.
    pub fn at_rest(center: [f64; 2], radius: f64) -> Self {
        Self { center, radius, velocity: [0.0, 0.0], angular_velocity: 0.0 }
    }

    /// Velocity of the solid at the point with offset `r` = x − X from the centre.
    #[inline]
    pub fn velocity_at_offset(&self, r: [f64; 2]) -> [f64; 2] {
        [self.velocity[0] - self.angular_velocity * r[1], self.velocity[1] + self.angular_velocity * r[0]]
    }
}

/// Force and torque (lattice units, per unit depth) the fluid exerts on one disc in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HydrodynamicLoad {
    pub force: [f64; 2],
    /// Counter-clockwise about the disc centre.
    pub torque: f64,
}

/// The PSM overlay: its options, the periodicity of the domain, the current solid map and the
/// loads of the last step.
#[derive(Clone, Debug)]
pub struct PartiallySaturatedCells {
    pub params: PsmParams,
    periodic: [bool; 2],
    excluded: Option<Vec<bool>>,
    map: SolidMap,
    loads: Vec<HydrodynamicLoad>,
    shares: Vec<f64>,
    /// The last overlay's (B, F_x, F_y, T) of each covered cell, in the map's order.
    parts: Vec<[f64; 4]>,
}

/// Estimated heap bytes of the map and the overlay buffers for `cells` covered cells: the
/// map's cells and the overlay's load parts (sized once), and each disc's own cell list and the
/// node runs (grown by doubling: 1.5× on average); where each disc's cells start (`discs` + 1);
/// with several discs, the row counts (`rows` + 1) that order the map by node; the runs of
/// nodes by row (about one per disc and row it covers, 2√(cells/(π·discs)) rows each, grown by
/// doubling) and where each row's runs start (`rows` + 2 at most).
pub fn map_bytes_estimate(cells: f64, discs: usize, rows: usize) -> f64 {
    use std::mem::size_of;
    let sized = size_of::<CoveredCell>() + size_of::<[f64; 4]>();
    let grown = size_of::<CoveredCell>() + size_of::<usize>();
    let counts = if discs > 1 { (rows + 1) * size_of::<usize>() } else { 0 };
    let starts = (discs + 1) * size_of::<usize>();
    let runs =
        if discs > 0 { discs as f64 * 2.0 * (cells / (std::f64::consts::PI * discs as f64)).sqrt() } else { 0.0 };
    let per_run = size_of::<[usize; 2]>() + size_of::<[usize; 3]>();
    let row_starts = (rows + 2) * size_of::<usize>();
    cells * (sized as f64 + 1.5 * grown as f64) + (counts + starts + row_starts) as f64 + 1.5 * runs * per_run as f64
}

/// Covered nodes per rayon task of [`PartiallySaturatedCells::collide`] (below two of them it
/// stays on the calling thread).
const NODES_PER_TASK: usize = 1024;

/// Discs per rayon task of the load sums.
const DISCS_PER_TASK: usize = 8;

/// The load and Σ B of one disc's cell parts (B, F_x, F_y, T), added in order.
fn sum_parts(parts: &[[f64; 4]]) -> (HydrodynamicLoad, f64) {
    let (mut load, mut share) = (HydrodynamicLoad::default(), 0.0);
    for &[b, fx, fy, torque] in parts {
        if b == 0.0 {
            continue;
        }
        share += b;
        load.force[0] += fx;
        load.force[1] += fy;
        load.torque += torque;
    }
    (load, share)
}

impl PartiallySaturatedCells {
    /// An overlay with `params` on a domain periodic along `periodic` = [x, y].
    pub fn new(params: PsmParams, periodic: [bool; 2]) -> Self {
        Self {
            params,
            periodic,
            excluded: None,
            map: SolidMap::default(),
            loads: Vec::new(),
            shares: Vec::new(),
            parts: Vec::new(),
        }
    }

    /// Leaves the nodes of `mask[y·nx + x]` (fixed obstacle nodes) out of every map.
    pub fn with_excluded(mut self, mask: Option<Vec<bool>>) -> Self {
        self.excluded = mask;
        self
    }

    /// Updates the solid map for the discs' current positions (only the discs that moved are
    /// recomputed).
    pub fn update_map(&mut self, discs: &[SolidDisc], layout: &Layout) {
        let periodic = self.periodic;
        self.map.update(discs, layout, periodic, self.excluded.as_deref());
    }

    /// Replaces the solid map (e.g. by one from [`SolidMap::from_cells`]) for
    /// [`collide`](Self::collide); [`step_fluid`](Self::step_fluid) rebuilds it from its discs.
    pub fn set_map(&mut self, map: SolidMap) {
        self.map = map;
    }

    /// Heap bytes of the excluded-node mask and of the solid map, loads and shares.
    pub fn heap_bytes(&self) -> [usize; 2] {
        use crate::memory::vec_bytes;
        [
            self.excluded.as_ref().map(vec_bytes).unwrap_or(0),
            self.map.heap_bytes() + vec_bytes(&self.loads) + vec_bytes(&self.shares) + vec_bytes(&self.parts),
        ]
    }

    /// The current solid map.
    pub fn map(&self) -> &SolidMap {
        &self.map
    }

    /// The loads of the last [`collide`](Self::collide), one per disc.
    pub fn loads(&self) -> &[HydrodynamicLoad] {
        &self.loads
    }

    /// Σ B over the cells of each disc in the last [`collide`](Self::collide) (lattice units:
    /// cells): the disc's area as the overlay weights it, i.e. the share of its cells whose
    /// fluid collision (and body forcing) the solid collision replaces. Equal to Σ ε for
    /// [`Weighting::Fraction`], a little less for [`Weighting::TauDependent`].
    pub fn solid_shares(&self) -> &[f64] {
        &self.shares
    }

    /// Re-collides the covered cells: pulls their populations from `src` (as the bulk kernel
    /// did), takes the fluid collision the kernel wrote at their nodes in `dst`, collides them
    /// with the PSM rule and overwrites `dst`; `dst` must hold the bulk kernel's step from
    /// `src` with the same `op` and `force` at every covered node (call it first among the
    /// overlays that write them). Accumulates the loads on
    /// `discs` (which must be the discs the map was built for). `force` is the fluid's body
    /// force (lattice units), if any. Call it as the overlay of `Fluid::step_with`;
    /// [`step_fluid`](Self::step_fluid) does the same inside the kernel's tasks.
    pub fn collide<T: Real>(
        &mut self,
        discs: &[SolidDisc],
        src: &[T],
        dst: &mut [T],
        layout: &Layout,
        op: &CollisionOperator<T>,
        force: Option<(T, T)>,
    ) {
        self.begin();
        let whole = BandRows::whole(dst, layout);
        let pulled = Pulled::whole(src, layout);
        let (map, parts) = (&self.map, PartsPtr::new(&mut self.parts));
        let node = || NodeCollision::new(op, self.params);
        if map.groups().len() > 2 * NODES_PER_TASK {
            // Bands of whole rows holding about NODES_PER_TASK covered nodes each.
            let (mut bands, mut rest, mut count) = (Vec::new(), whole, 0);
            for y in 0..layout.ny().saturating_sub(1) {
                count += map.runs_in_rows(y..y + 1).iter().map(|r| r[1] - r[0]).sum::<usize>();
                if count >= NODES_PER_TASK {
                    let (band, upper) = rest.split_at(y + 1);
                    bands.push(band);
                    (rest, count) = (upper, 0);
                }
            }
            bands.push(rest);
            bands
                .into_par_iter()
                .for_each(|rows| collide_rows(map, node(), discs, pulled.within(rows.rows()), &rows, force, &parts));
        } else {
            collide_rows(map, node(), discs, pulled, &whole, force, &parts);
        }
        self.finish(discs.len());
    }

    /// One step of `fluid` with the map updated for `discs` (as [`update_map`](Self::update_map)
    /// does, before the kernel) and the overlay of
    /// [`collide`](Self::collide) run by each task of the kernel on the rows it has just
    /// written: the same populations and loads, without a second pass over the covered nodes
    /// or a second fork–join.
    pub fn step_fluid<T: Real>(&mut self, discs: &[SolidDisc], fluid: &mut Fluid<T>) -> Result<(), Divergence> {
        self.step_fluid_then(discs, fluid, |_| {})
    }

    /// [`step_fluid`](Self::step_fluid), then `then` on the new populations (a filter that must
    /// see the overlay's result).
    pub fn step_fluid_then<T: Real>(
        &mut self,
        discs: &[SolidDisc],
        fluid: &mut Fluid<T>,
        then: impl FnOnce(&mut [T]),
    ) -> Result<(), Divergence> {
        let force = fluid.force().map(|f| (T::from_f64(f[0]), T::from_f64(f[1])));
        let layout = *fluid.layout();
        let (periodic, excluded, params) = (self.periodic, self.excluded.as_deref(), self.params);
        let mut shared = Shared { map: &mut self.map, parts: &mut self.parts, ptr: PartsPtr::default() };
        let stepped = fluid.step_banded(
            &mut shared,
            |s| {
                s.map.update(discs, &layout, periodic, excluded);
                s.parts.resize(s.map.cells().len(), [0.0; 4]);
                s.ptr = PartsPtr::new(s.parts);
            },
            &|s, src, rows, _, op| {
                collide_rows(s.map, NodeCollision::new(op, params), discs, src, &rows, force, &s.ptr)
            },
            then,
        );
        self.finish(discs.len());
        stepped
    }

    /// Sizes the cells' load parts for the map.
    fn begin(&mut self) {
        self.parts.resize(self.map.cells().len(), [0.0; 4]);
    }

    /// Each disc's load and share: its cells' parts summed in the map's order, the same sums
    /// whatever the number of threads.
    fn finish(&mut self, discs: usize) {
        self.loads.clear();
        self.loads.resize(discs, HydrodynamicLoad::default());
        self.shares.clear();
        self.shares.resize(discs, 0.0);
        match self.map.disc_starts() {
            Some(starts) => {
                let parts = &self.parts;
                let sum = |(k, (load, share)): (usize, (&mut HydrodynamicLoad, &mut f64))| {
                    (*load, *share) = sum_parts(&parts[starts[k]..starts[k + 1]]);
                };
                if discs >= 2 * DISCS_PER_TASK {
                    let per_disc = self.loads.par_iter_mut().zip(self.shares.par_iter_mut()).enumerate();
                    per_disc.with_min_len(DISCS_PER_TASK).for_each(sum);
                } else {
                    self.loads.iter_mut().zip(self.shares.iter_mut()).enumerate().for_each(sum);
                }
            }
            None => {
                for (g, part) in self.map.cells().iter().zip(&self.parts) {
                    let [b, fx, fy, torque] = *part;
                    if b == 0.0 {
                        continue;
                    }
                    self.shares[g.disc] += b;
                    let load = &mut self.loads[g.disc];
                    load.force[0] += fx;
                    load.force[1] += fy;
                    load.torque += torque;
                }
            }
        }
    }
}

/// What the tasks of one banded step share: the map (updated beside the boundary links) and
/// the cells' load parts they write.
struct Shared<'a> {
    map: &'a mut SolidMap,
    parts: &'a mut Vec<[f64; 4]>,
    /// The parts, once sized for the updated map.
    ptr: PartsPtr,
}

/// The cells' load parts, written by the tasks of one overlay, each at the cells of its own
/// rows.
struct PartsPtr {
    ptr: *mut [f64; 4],
    len: usize,
}

impl Default for PartsPtr {
    fn default() -> Self {
        Self { ptr: std::ptr::null_mut(), len: 0 }
    }
}

// SAFETY: tasks take disjoint ranges (`slice`); the parts outlive the overlay's tasks.
unsafe impl Send for PartsPtr {}
unsafe impl Sync for PartsPtr {}

impl PartsPtr {
    fn new(parts: &mut [[f64; 4]]) -> Self {
        Self { ptr: parts.as_mut_ptr(), len: parts.len() }
    }

    /// Parts `a..b` (checked against the length `new` saw).
    ///
    /// # Safety
    /// No other live slice overlaps `a..b`, and the parts `new` took are still borrowed and
    /// untouched otherwise.
    #[allow(clippy::mut_from_ref)] // a raw pointer, handed out in disjoint ranges
    unsafe fn slice(&self, a: usize, b: usize) -> &mut [[f64; 4]] {
        assert!(a <= b && b <= self.len, "parts {a}..{b} of {}", self.len);
        std::slice::from_raw_parts_mut(self.ptr.add(a), b - a)
    }
}

/// Collides the covered nodes of the rows `rows` holds, writing their cells' load parts.
#[allow(clippy::too_many_arguments)]
fn collide_rows<T: Real>(
    map: &SolidMap,
    node: NodeCollision,
    discs: &[SolidDisc],
    src: Pulled<'_, T>,
    rows: &BandRows<'_, T>,
    force: Option<(T, T)>,
    parts: &PartsPtr,
) {
    let (cells, groups) = (map.cells(), map.groups());
    let job = Runs { node, groups, cells, discs, src: &src, dst: rows, force };
    for &[g0, g1] in map.runs_in_rows(rows.rows()) {
        // SAFETY: a run's cells belong to its nodes, which lie in one row; each row is held by
        // one `BandRows`, so no two tasks take overlapping parts.
        let p = unsafe { parts.slice(groups[g0], groups[g1]) };
        job.run(g0..g1, p);
    }
}

/// Fixed discs treated by PSM: obstacles that never move (u_s = 0), whose solid map is built
/// once, and whose hydrodynamic loads are reported after every step.
///
/// ```
/// use solver::coupling::{FixedDiscs, PsmParams};
/// use solver::fluid::{Bgk, CollisionOperator, Fluid, SideCondition, Sides};
/// let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
/// let mut fluid = Fluid::<f64>::new(64, 32, CollisionOperator::Bgk(Bgk::new(0.8)), &sides, None, Some([1e-6, 0.0]));
/// let mut cylinder = FixedDiscs::new(&[([20.0, 16.0], 5.0)], PsmParams::default(), fluid.layout(), [true, false]);
/// let force = fluid.force().map(|f| (f[0], f[1]));
/// for _ in 0..10 {
///     fluid.step_with(|src, dst, layout, op| cylinder.collide(src, dst, layout, op, force)).unwrap();
/// }
/// assert!(cylinder.loads()[0].force[0] > 0.0); // dragged along the body force
/// ```
#[derive(Clone, Debug)]
pub struct FixedDiscs {
    discs: Vec<SolidDisc>,
    psm: PartiallySaturatedCells,
}

impl FixedDiscs {
    /// Discs given as (centre, radius) in lattice units, on `layout`, periodic along
    /// `periodic` = [x, y].
    pub fn new(discs: &[([f64; 2], f64)], params: PsmParams, layout: &Layout, periodic: [bool; 2]) -> Self {
        let discs: Vec<SolidDisc> = discs.iter().map(|&(c, r)| SolidDisc::at_rest(c, r)).collect();
        let mut psm = PartiallySaturatedCells::new(params, periodic);
        psm.update_map(&discs, layout);
        Self { discs, psm }
    }

    /// The PSM overlay for `Fluid::step_with`; `force` is the fluid's body force (lattice).
    pub fn collide<T: Real>(
        &mut self,
        src: &[T],
        dst: &mut [T],
        layout: &Layout,
        op: &CollisionOperator<T>,
        force: Option<(T, T)>,
    ) {
        self.psm.collide(&self.discs, src, dst, layout, op, force);
    }

    /// One step of `fluid` with the overlay in the kernel's tasks
    /// ([`PartiallySaturatedCells::step_fluid_then`]), then `then` on the new populations.
    pub fn step_fluid<T: Real>(&mut self, fluid: &mut Fluid<T>, then: impl FnOnce(&mut [T])) -> Result<(), Divergence> {
        self.psm.step_fluid_then(&self.discs, fluid, then)
    }

    /// Force and torque on each disc in the last step (lattice units, per unit depth).
    pub fn loads(&self) -> &[HydrodynamicLoad] {
        self.psm.loads()
    }

    /// The solid map (built once).
    pub fn map(&self) -> &SolidMap {
        self.psm.map()
    }

    pub fn discs(&self) -> &[SolidDisc] {
        &self.discs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With no disc on the lattice the overlay leaves the kernel's step as it is.
    #[test]
    fn a_map_that_covers_nothing_changes_nothing() {
        use crate::fluid::{Bgk, Fluid, Sides};
        let op = CollisionOperator::Bgk(Bgk::<f64>::new(0.6));
        let mut plain = Fluid::<f64>::new(12, 12, op, &Sides::periodic(), None, None);
        let mut overlaid = Fluid::<f64>::new(12, 12, op, &Sides::periodic(), None, None);
        let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [true, true]);
        psm.update_map(&[], overlaid.layout());
        plain.step().unwrap();
        overlaid.step_with(|s, d, l, o| psm.collide(&[], s, d, l, o, None)).unwrap();
        assert!(plain.populations() == overlaid.populations());
        assert!(psm.loads().is_empty());
    }

    /// The overlay inside the kernel's tasks gives the bits of the overlay after the kernel:
    /// discs across the boundaries of the kernel's bands of rows, apart and sharing nodes, on
    /// one and three threads, with a body force.
    #[test]
    fn the_banded_overlay_is_bitwise_the_overlay_after_the_kernel() {
        use crate::fluid::{Bgk, Fluid, SideCondition, Sides};
        let op = CollisionOperator::Bgk(Bgk::<f64>::new(0.56));
        let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
        let force = Some([2e-6, -1e-6]);
        let discs = [
            SolidDisc { center: [12.3, 63.6], radius: 7.2, velocity: [0.01, -0.02], angular_velocity: 1e-3 },
            SolidDisc { center: [25.1, 70.9], radius: 6.1, velocity: [-0.003, 0.004], angular_velocity: -2e-3 },
            SolidDisc { center: [20.4, 129.2], radius: 9.5, velocity: [0.0, 0.01], angular_velocity: 0.0 },
        ];
        let mut apart = discs;
        apart[1].center[0] = 31.5;
        for (threads, discs) in [(1, discs), (3, discs), (3, apart)] {
            let sharing = discs[1].center[0] < 30.0;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                // The reference fills its links serially; the banded step, in the kernel's tasks.
                let mut after = Fluid::<f64>::new(40, 200, op, &sides, None, force);
                after.fill_links_serially();
                let mut banded = Fluid::<f64>::new(40, 200, op, &sides, None, force);
                let mut a = PartiallySaturatedCells::new(PsmParams::default(), [true, false]);
                let mut b = a.clone();
                let f = force.map(|f| (f[0], f[1]));
                let mut moving = discs;
                for _ in 0..4 {
                    a.update_map(&moving, after.layout());
                    after.step_with(|s, d, l, o| a.collide(&moving, s, d, l, o, f)).unwrap();
                    b.step_fluid(&moving, &mut banded).unwrap();
                    assert!(after.populations() == banded.populations(), "{threads} threads: populations");
                    assert_eq!(a.loads(), b.loads(), "{threads} threads: loads");
                    assert_eq!(a.solid_shares(), b.solid_shares());
                    for d in &mut moving {
                        d.center[0] += 0.3;
                        d.center[1] -= 0.7;
                    }
                }
                assert_eq!(a.map().disc_starts().is_none(), sharing, "the map's order");
            });
        }
    }
}
