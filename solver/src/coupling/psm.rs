//! The Noble–Torczynski partially saturated method (PSM) for discs.
//!
//! Per covered cell with solid fraction ε and solid velocity u_s = U + ω × (x − X):
//!
//!   f_i⁺ = f_i + (1 − B) Ω_i^f + B Ω_i^s,
//!
//! where Ω^f = c − f is the selected fluid operator's own collision (c = `collide_node(f)`, so
//! BGK gives −(f − f^eq(ρ, u))/τ and TRT/MRT their moment relaxation) and B is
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
//! Only the cells of each disc's bounding box are visited, in a fixed order (discs in order,
//! then cells sorted by node index), so the result does not depend on the number of threads.

pub use super::options::{SolidCollision, Weighting};
use super::solid_fraction::cell_fraction;
use crate::fluid::{CollisionOperator, Layout};
use crate::lattice::{equilibrium, E, OPP, Q};
use crate::real::Real;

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

/// The solid map: every cell with ε > 0, grouped by node (sorted by node index, then disc).
#[derive(Clone, Debug, Default)]
pub struct SolidMap {
    cells: Vec<CoveredCell>,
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

    /// Rebuilds the map in place (keeps the allocation).
    pub fn rebuild(&mut self, discs: &[SolidDisc], layout: &Layout, periodic: [bool; 2], excluded: Option<&[bool]>) {
        self.cells.clear();
        let (nx, ny) = (layout.nx() as i64, layout.ny() as i64);
        let mut boxes = Vec::with_capacity(discs.len());
        for (k, d) in discs.iter().enumerate() {
            let r = d.radius;
            if r.is_nan() || r <= 0.0 {
                continue;
            }
            let (x_lo, x_hi) = ((d.center[0] - r).floor() as i64, (d.center[0] + r).floor() as i64);
            let (y_lo, y_hi) = ((d.center[1] - r).floor() as i64, (d.center[1] + r).floor() as i64);
            boxes.push([x_lo, x_hi, y_lo, y_hi]);
            for j in y_lo..=y_hi {
                let y = if periodic[1] { j.rem_euclid(ny) } else { j };
                if y < 0 || y >= ny {
                    continue;
                }
                for i in x_lo..=x_hi {
                    let x = if periodic[0] { i.rem_euclid(nx) } else { i };
                    if x < 0 || x >= nx {
                        continue;
                    }
                    let (xu, yu) = (x as usize, y as usize);
                    if excluded.map(|m| m[yu * layout.nx() + xu]).unwrap_or(false) {
                        continue;
                    }
                    let eps = cell_fraction(d.center, r, i as f64, j as f64);
                    if eps > 0.0 {
                        self.cells.push(CoveredCell {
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
        if boxes_may_share_cells(&mut boxes, [nx, ny], periodic) {
            // Group the cells of a node shared by several discs; stable: equal nodes keep
            // disc order.
            self.cells.sort_by_key(|c| c.node);
        }
    }

    /// A map from explicit cells (tests, or maps built elsewhere); they are sorted by node.
    pub fn from_cells(mut cells: Vec<CoveredCell>) -> Self {
        cells.sort_by_key(|c| c.node);
        Self { cells }
    }

    /// The covered cells.
    pub fn cells(&self) -> &[CoveredCell] {
        &self.cells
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
}

impl PartiallySaturatedCells {
    /// An overlay with `params` on a domain periodic along `periodic` = [x, y].
    pub fn new(params: PsmParams, periodic: [bool; 2]) -> Self {
        Self { params, periodic, excluded: None, map: SolidMap::default(), loads: Vec::new(), shares: Vec::new() }
    }

    /// Leaves the nodes of `mask[y·nx + x]` (fixed obstacle nodes) out of every map.
    pub fn with_excluded(mut self, mask: Option<Vec<bool>>) -> Self {
        self.excluded = mask;
        self
    }

    /// Recomputes the solid map for the discs' current positions.
    pub fn update_map(&mut self, discs: &[SolidDisc], layout: &Layout) {
        let periodic = self.periodic;
        self.map.rebuild(discs, layout, periodic, self.excluded.as_deref());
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
            vec_bytes(&self.map.cells) + vec_bytes(&self.loads) + vec_bytes(&self.shares),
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
    /// did), collides them with the PSM rule and overwrites `dst`; accumulates the loads on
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
        let tau = relaxation_time(op);
        let sc = self.params.solid_collision;
        let mut offsets = [0isize; Q];
        for (i, o) in offsets.iter_mut().enumerate() {
            *o = -(E[i][0] as isize + E[i][1] as isize * layout.sx() as isize);
        }
        let cells = &self.map.cells;
        let mut start = 0;
        while start < cells.len() {
            let node = cells[start].node;
            let mut end = start + 1;
            while end < cells.len() && cells[end].node == node {
                end += 1;
            }
            let group = &cells[start..end];
            start = end;

            let mut f = [T::ZERO; Q];
            for i in 0..Q {
                f[i] = src[layout.at(i, (node as isize + offsets[i]) as usize)];
            }
            let mut c = f;
            let (rho, ux, uy) = op.collide_node(&mut c, force);
            let (rho, ux, uy) = (rho.to_f64(), ux.to_f64(), uy.to_f64());
            let ff: [f64; Q] = std::array::from_fn(|i| f[i].to_f64());
            let cc: [f64; Q] = std::array::from_fn(|i| c[i].to_f64());
            let feq = equilibrium::<f64>(rho, ux, uy);
            let sum: f64 = group.iter().map(|g| g.fraction).sum();
            let scale = if sum > 1.0 { 1.0 / sum } else { 1.0 };
            let b_total = weighting(self.params.weighting, (sum * scale).min(1.0), tau);
            let mut out = cc;
            for g in group {
                let b = if sum > 0.0 { b_total * g.fraction / sum } else { 0.0 };
                if b == 0.0 {
                    continue;
                }
                self.shares[g.disc] += b;
                let d = &discs[g.disc];
                let us = d.velocity_at_offset(g.offset);
                let feq_s = equilibrium::<f64>(rho, us[0], us[1]);
                let omega_s: [f64; Q] = match sc {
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
                let load = &mut self.loads[g.disc];
                load.force[0] += fx;
                load.force[1] += fy;
                load.torque += g.offset[0] * fy - g.offset[1] * fx;
            }
            for i in 0..Q {
                dst[layout.at(i, node)] = T::from_f64(out[i]);
            }
        }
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
