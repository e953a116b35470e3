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
//! Only the cells of each disc's bounding box are visited (see [`SolidMap`]). The overlay runs
//! in parallel over blocks of nodes; each node's new populations and each cell's share of the
//! load are kept, then written and summed per disc in the map's fixed order, so the result does
//! not depend on the number of threads.

pub use super::options::{SolidCollision, Weighting};
pub use super::solid_map::{CoveredCell, SolidMap};
use crate::fluid::stream_collide::Isa;
use crate::fluid::{CollisionOperator, Layout};
use crate::lattice::{equilibrium, E, OPP, Q};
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
/// map's cells and the overlay's load parts (sized once), and each disc's own cell list and the node runs (grown by doubling: 1.5× on average);
/// with several discs, the row counts (`rows` + 1) that order the map by node.
pub fn map_bytes_estimate(cells: f64, discs: usize, rows: usize) -> f64 {
    use std::mem::size_of;
    let sized = size_of::<CoveredCell>() + size_of::<[f64; 4]>();
    let grown = size_of::<CoveredCell>() + size_of::<usize>();
    let counts = if discs > 1 { (rows + 1) * size_of::<usize>() } else { 0 };
    cells * (sized as f64 + 1.5 * grown as f64) + counts as f64
}

/// Nodes of the map per rayon task of the overlay (below two of them it stays on the calling
/// thread).
const NODES_PER_TASK: usize = 1024;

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

    /// Replaces the solid map (e.g. by one from [`SolidMap::from_cells`]).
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
    /// force (lattice units), if any. Call it as the overlay of `Fluid::step_with`.
    pub fn collide<T: Real>(
        &mut self,
        discs: &[SolidDisc],
        src: &[T],
        dst: &mut [T],
        layout: &Layout,
        op: &CollisionOperator<T>,
        force: Option<(T, T)>,
    ) {
        self.loads.clear();
        self.loads.resize(discs.len(), HydrodynamicLoad::default());
        self.shares.clear();
        self.shares.resize(discs.len(), 0.0);
        let node = NodeCollision {
            tau: relaxation_time(op),
            params: self.params,
            offsets: std::array::from_fn(|i| -(E[i][0] as isize + E[i][1] as isize * layout.sx() as isize)),
        };
        let cells = self.map.cells();
        let groups = self.map.groups();
        let nodes = groups.len().saturating_sub(1);
        self.parts.resize(cells.len(), [0.0; 4]);
        let plane = layout.plane();
        assert!(dst.len() >= Q * plane && groups.iter().take(nodes).all(|&a| cells[a].node < plane));
        let job = Runs { node, groups, cells, discs, src, dst: Planes { ptr: dst.as_mut_ptr(), plane }, layout, force };
        if nodes >= 2 * NODES_PER_TASK {
            // Blocks of runs with their cells' load parts (disjoint slices); each block writes
            // the populations of its own nodes.
            let mut blocks = Vec::with_capacity(nodes.div_ceil(NODES_PER_TASK));
            let mut parts = &mut self.parts[..];
            for g0 in (0..nodes).step_by(NODES_PER_TASK) {
                let g1 = (g0 + NODES_PER_TASK).min(nodes);
                let (p, rest) = std::mem::take(&mut parts).split_at_mut(groups[g1] - groups[g0]);
                parts = rest;
                blocks.push((g0, g1, p));
            }
            blocks.into_par_iter().for_each(|(g0, g1, p)| job.run(g0..g1, p));
        } else {
            job.run(0..nodes, &mut self.parts);
        }
        // In the map's order: the same sums whatever the number of threads.
        for (g, part) in cells.iter().zip(&self.parts) {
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

/// The population buffer the overlay's blocks write into, each only at its own nodes.
struct Planes<T> {
    ptr: *mut T,
    plane: usize,
}

// SAFETY: blocks write disjoint nodes (see `collide`); the buffer outlives the parallel loop.
unsafe impl<T: Send> Send for Planes<T> {}
unsafe impl<T: Send + Sync> Sync for Planes<T> {}

impl<T: Real> Planes<T> {
    /// The Q populations of `node`.
    ///
    /// # Safety
    /// As [`Planes::write`].
    #[inline]
    unsafe fn read(&self, node: usize) -> [T; Q] {
        std::array::from_fn(|i| *self.ptr.add(i * self.plane + node))
    }

    /// Writes the Q populations of `node`.
    ///
    /// # Safety
    /// `node` < the plane length, the buffer holds Q planes, and no other thread accesses
    /// this node meanwhile.
    #[inline]
    unsafe fn write(&self, node: usize, out: &[f64; Q]) {
        for (i, v) in out.iter().enumerate() {
            *self.ptr.add(i * self.plane + node) = T::from_f64(*v);
        }
    }
}

/// One overlay pass: the node collision and what it reads and writes.
struct Runs<'a, T> {
    node: NodeCollision,
    groups: &'a [usize],
    cells: &'a [CoveredCell],
    discs: &'a [SolidDisc],
    src: &'a [T],
    dst: Planes<T>,
    layout: &'a Layout,
    force: Option<(T, T)>,
}

impl<T: Real> Runs<'_, T> {
    /// Collides the nodes of runs `range` (whose cells' load parts are `parts`), through the
    /// AVX2 build of the same code where the CPU has it: the scalar arithmetic is the same
    /// (Rust never fuses a product and a sum), with three-operand instructions.
    fn run(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        #[cfg(target_arch = "x86_64")]
        if Isa::Avx2.available() {
            // SAFETY: the CPU has the features the function is compiled for.
            return unsafe { self.run_avx2(range, parts) };
        }
        self.run_generic(range, parts)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        self.run_generic(range, parts)
    }

    #[inline(always)]
    fn run_generic(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        // A map that covers no node has no group bounds at all.
        if range.is_empty() {
            return;
        }
        let (groups, cells) = (self.groups, self.cells);
        let base = groups[range.start];
        for k in range {
            let (a, b) = (groups[k], groups[k + 1]);
            // SAFETY: `collide` asserted the node inside the Q planes of `dst`; distinct runs of
            // the map have distinct nodes, and each run belongs to one block, so no other
            // thread reads or writes this node meanwhile.
            let fluid = unsafe { self.dst.read(cells[a].node) };
            let p = &mut parts[a - base..b - base];
            let out = self.node.collide(&cells[a..b], self.discs, self.src, fluid, self.layout, self.force, p);
            // SAFETY: as the read above.
            unsafe { self.dst.write(cells[a].node, &out) };
        }
    }
}

/// What the overlay's collision of one node needs besides its cells.
struct NodeCollision {
    tau: f64,
    params: PsmParams,
    /// Plane-index offset of the node each population streams from.
    offsets: [isize; Q],
}

impl NodeCollision {
    /// The new populations of the node of `group` (its cells, one per disc covering it) from
    /// `fluid`, the kernel's collision of the node, and each cell's (B, F_x, F_y, T) on its
    /// disc into `parts`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn collide<T: Real>(
        &self,
        group: &[CoveredCell],
        discs: &[SolidDisc],
        src: &[T],
        fluid: [T; Q],
        layout: &Layout,
        force: Option<(T, T)>,
        parts: &mut [[f64; 4]],
    ) -> [f64; Q] {
        let node = group[0].node;
        let mut f = [T::ZERO; Q];
        for i in 0..Q {
            f[i] = src[layout.at(i, (node as isize + self.offsets[i]) as usize)];
        }
        let (rho, ux, uy) = CollisionOperator::macroscopic_node(&f, force);
        let (rho, ux, uy) = (rho.to_f64(), ux.to_f64(), uy.to_f64());
        let ff: [f64; Q] = std::array::from_fn(|i| f[i].to_f64());
        let cc: [f64; Q] = std::array::from_fn(|i| fluid[i].to_f64());
        let feq = equilibrium::<f64>(rho, ux, uy);
        let sum: f64 = group.iter().map(|g| g.fraction).sum();
        let scale = if sum > 1.0 { 1.0 / sum } else { 1.0 };
        let b_total = weighting(self.params.weighting, (sum * scale).min(1.0), self.tau);
        let mut out = cc;
        for (g, part) in group.iter().zip(parts.iter_mut()) {
            let b = if sum > 0.0 { b_total * g.fraction / sum } else { 0.0 };
            if b == 0.0 {
                *part = [0.0; 4];
                continue;
            }
            let d = &discs[g.disc];
            let us = d.velocity_at_offset(g.offset);
            let feq_s = equilibrium::<f64>(rho, us[0], us[1]);
            let omega_s: [f64; Q] = match self.params.solid_collision {
                SolidCollision::Sc1 => std::array::from_fn(|i| (ff[OPP[i]] - feq[OPP[i]]) - (ff[i] - feq_s[i])),
                SolidCollision::Sc2 => std::array::from_fn(|i| feq_s[i] - ff[i] + (cc[i] - feq[i])),
                SolidCollision::Sc3 => std::array::from_fn(|i| (ff[OPP[i]] - feq_s[OPP[i]]) - (ff[i] - feq_s[i])),
            };
            let (mut mx, mut my) = (0.0, 0.0);
            for i in 0..Q {
                out[i] += b * (omega_s[i] - (cc[i] - ff[i]));
                mx += omega_s[i] * E[i][0] as f64;
                my += omega_s[i] * E[i][1] as f64;
            }
            let (fx, fy) = (-b * mx, -b * my);
            *part = [b, fx, fy, g.offset[0] * fy - g.offset[1] * fx];
        }
        out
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

    /// The AVX2 build of the overlay gives the bits of the generic one.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_overlay_is_bitwise_the_generic_one() {
        if !Isa::Avx2.available() {
            eprintln!("skipped: this CPU has no AVX2 and FMA, so the overlay has no AVX2 build to compare");
            return;
        }
        let layout = Layout::new(40, 30);
        let discs = [
            SolidDisc { center: [14.3, 12.6], radius: 6.2, velocity: [0.01, -0.02], angular_velocity: 1e-3 },
            SolidDisc { center: [22.1, 17.9], radius: 5.1, velocity: [-0.003, 0.004], angular_velocity: -2e-3 },
        ];
        let map = SolidMap::build(&discs, &layout, [false, false], None);
        let src: Vec<f64> = (0..layout.len()).map(|k| 0.11 + 0.01 * (k as f64 * 0.618).sin()).collect();
        let collided: Vec<f64> = (0..layout.len()).map(|k| 0.11 + 0.01 * (k as f64 * 0.377).cos()).collect();
        let ops: [CollisionOperator<f64>; 2] =
            [CollisionOperator::Bgk(crate::fluid::Bgk::new(0.53)), CollisionOperator::Kbc(crate::fluid::Kbc::new(0.7))];
        for (op, force) in ops.iter().zip([None, Some((1e-5, -3e-5))]) {
            for collision in [SolidCollision::Sc1, SolidCollision::Sc2, SolidCollision::Sc3] {
                let params = PsmParams { solid_collision: collision, ..PsmParams::default() };
                let node = || NodeCollision {
                    tau: relaxation_time(op),
                    params,
                    offsets: std::array::from_fn(|i| -(E[i][0] as isize + E[i][1] as isize * layout.sx() as isize)),
                };
                let nodes = map.groups().len() - 1;
                let run = |avx2: bool| {
                    let mut dst = collided.clone();
                    let mut parts = vec![[0.0; 4]; map.cells().len()];
                    let dst_planes = Planes { ptr: dst.as_mut_ptr(), plane: layout.plane() };
                    let job = Runs {
                        node: node(),
                        groups: map.groups(),
                        cells: map.cells(),
                        discs: &discs,
                        src: &src,
                        dst: dst_planes,
                        layout: &layout,
                        force,
                    };
                    if avx2 {
                        // SAFETY: the features were detected above.
                        unsafe { job.run_avx2(0..nodes, &mut parts) }
                    } else {
                        job.run_generic(0..nodes, &mut parts)
                    }
                    (dst, parts)
                };
                let ((a, pa), (b, pb)) = (run(false), run(true));
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(bits(&a) == bits(&b), "{} {collision:?}: populations differ", op.name());
                assert!(
                    bits(pa.as_flattened()) == bits(pb.as_flattened()),
                    "{} {collision:?}: loads differ",
                    op.name()
                );
                assert!(pa.iter().any(|p| p[0] > 0.0), "the map covers no cell");
            }
        }
    }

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
}
