//! Momentum-exchange coupling for moving discs: interpolated bounce-back on each disc's surface
//! with a moving-wall term, and the Galilean-invariant momentum-exchange force and torque.
//!
//! A node is solid when its centre lies in a disc (|x − X| ≤ R). A *boundary link* joins a
//! solid node s to a fluid receiver r = s + e_i; the wall cuts it at the fraction q of its
//! length from r (exact, [`entry_fraction`]). Before each fluid step the population r will pull
//! from s is written into the source buffer (the pull scheme's form of the
//! Bouzidi–Firdaouss–Lallemand rules of [`crate::fluid::curved`]):
//!
//!   f_i(s) = Σ_k w_k f*_k + C · 2 w_i ρ(r) (e_i·u_w)/c_s²,
//!
//! with the same interpolation weights as for fixed walls, u_w = U + ω × (x_w − X) at the wall
//! point x_w = r − q e_i, and C the weight on the populations of direction ī (1 for q < ½,
//! 1/(2q) linear or 1/(q(2q + 1)) quadratic for q ≥ ½), which makes a wall moving with a
//! uniform stream leave it in equilibrium (Bouzidi, Firdaouss & Lallemand 2001; Lallemand &
//! Luo 2003). Stencil nodes that are not fluid (another disc, an obstacle, outside a wall)
//! lower the order — quadratic to linear to halfway — and are counted.
//!
//! The force on the disc per link is the Galilean-invariant momentum exchange of Wen, Zhang,
//! Tu, Wang & Fang (2014, J. Comput. Phys. 266, their Eq. 14):
//!
//!   F = (e_ī − u_w) f*_ī(r) − (e_i − u_w) f_i(s),
//!
//! chosen over Caiazzo & Junk's (2008) correction because it is local to the link: it needs no
//! bookkeeping of the momentum that nodes carry in and out of the disc as they are covered and
//! uncovered, and it removes the drag's dependence on the frame in which the disc moves. The
//! torque is Σ (x_w − X) × F.
//!
//! Nodes a disc uncovers are refilled before the step ([`super::refill`]); nodes inside a disc
//! are reset to f^eq(1, u_s) after it, so fields stay meaningful and no garbage builds up there.
//!
//! Known failure modes, and what is done about them:
//! - *Covering and uncovering* change the link set from one step to the next and make the force
//!   jitter. Measured (`solver/tests/integration/coupling_momentum_exchange.rs`, D = 16 cells, U = 0.02):
//!   the moving disc's drag departs from the fixed one's in the equivalent stream by 0.28 % rms
//!   (linear) and 0.23 % (quadratic) of the mean drag, against 0.88 % for PSM.
//! - *Gaps below one cell* (disc–disc or disc–wall): a stencil node that is not fluid lowers the
//!   rule's order (counted in [`MovingBounceBack::link_counts`]); when no fluid node is left
//!   between two surfaces there is no link there and the lattice carries no film force — the
//!   DEM contact takes over at contact, and the optional `coupling.lubrication` correction
//!   ([`crate::particles::lubrication`]) adds the unresolved squeeze-film force below its cut-off.
//! - *TRT at τ → ½*: with Λ = 3/16 the odd relaxation time τ⁻ = ½ + Λ/(τ − ½) is large (9.9 at
//!   τ = 0.52) and the disc's lateral dynamics go wrong: in `settling-channel4` at ν = 2.5e-5
//!   (Re ≈ 145, 20 cells per D) the disc drifts 0.88 D off the centreline and stays there,
//!   while PSM with the same TRT, momentum exchange with BGK, and momentum exchange with TRT at
//!   τ⁻ = 1 (Λ = 0.01) all oscillate about the centreline (offsets within ±1.6 mm = 0.13 D after
//!   the first second).
//! - *Density ratio near 1*: the explicit coupling is stable at ρ_s/ρ_f = 1.01 (and 0.5) in the
//!   free-disc test; the scene still refuses moving discs lighter than the fluid, as for PSM.
//!
//! Everything is lattice units per unit depth. The work is serial over the few boundary links
//! (a few hundred per disc), in a fixed order (discs, their nodes in scan order, directions),
//! so the result does not depend on the number of threads; buffers are kept between steps.

use super::psm::{HydrodynamicLoad, SolidDisc};
use super::refill::{RefillStats, Refiller};
use crate::fluid::curved::{entry_fraction, Interpolation};
use crate::fluid::{Layout, Shape};
use crate::lattice::{equilibrium, E, OPP, Q};
use crate::real::Real;

/// No disc owns the node.
pub(crate) const NONE: u32 = u32::MAX;

/// A node whose centre lies in a disc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SolidNode {
    pub x: u32,
    pub y: u32,
    pub disc: u32,
    /// Node centre minus disc centre (lattice units), unwrapped across periodic sides.
    pub offset: [f64; 2],
}

/// The node ownership of one time level: a grid of disc indices (or [`NONE`]) and the list of
/// its solid nodes (which is what clearing it costs).
#[derive(Clone, Debug, Default)]
pub(crate) struct NodeMap {
    pub owner: Vec<u32>,
    pub nodes: Vec<SolidNode>,
}

impl NodeMap {
    fn clear(&mut self, nx: usize) {
        for n in &self.nodes {
            self.owner[n.y as usize * nx + n.x as usize] = NONE;
        }
        self.nodes.clear();
    }
}

/// The grid and which nodes count as fluid: interior, not a fixed obstacle, not in a disc.
#[derive(Clone, Copy)]
pub(crate) struct Grid<'a> {
    pub nx: usize,
    pub ny: usize,
    pub periodic: [bool; 2],
    pub excluded: Option<&'a [bool]>,
}

impl Grid<'_> {
    /// The interior node (x, y) after periodic wrapping, or `None` outside a wall.
    #[inline]
    pub fn wrap(&self, x: i64, y: i64) -> Option<(usize, usize)> {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let x = if self.periodic[0] { x.rem_euclid(nx) } else { x };
        let y = if self.periodic[1] { y.rem_euclid(ny) } else { y };
        (x >= 0 && y >= 0 && x < nx && y < ny).then_some((x as usize, y as usize))
    }

    #[inline]
    pub fn is_obstacle(&self, x: usize, y: usize) -> bool {
        self.excluded.map(|m| m[y * self.nx + x]).unwrap_or(false)
    }

    /// The fluid node at (x, y) (wrapped) under `owner`, if it is one.
    #[inline]
    pub fn fluid(&self, owner: &[u32], x: i64, y: i64) -> Option<(usize, usize)> {
        self.wrap(x, y).filter(|&(x, y)| owner[y * self.nx + x] == NONE && !self.is_obstacle(x, y))
    }
}

/// The momentum-exchange coupling of moving discs: node maps of this step and the last,
/// loads, and counters.
#[derive(Clone, Debug)]
pub struct MovingBounceBack {
    interpolation: Interpolation,
    periodic: [bool; 2],
    excluded: Option<Vec<bool>>,
    current: NodeMap,
    previous: NodeMap,
    loads: Vec<HydrodynamicLoad>,
    links: usize,
    fallbacks: usize,
    refiller: Refiller,
    started: bool,
}

impl MovingBounceBack {
    /// A coupling with BFL `interpolation` on a domain periodic along `periodic` = [x, y].
    pub fn new(interpolation: Interpolation, periodic: [bool; 2]) -> Self {
        Self {
            interpolation,
            periodic,
            excluded: None,
            current: NodeMap::default(),
            previous: NodeMap::default(),
            loads: Vec::new(),
            links: 0,
            fallbacks: 0,
            refiller: Refiller::default(),
            started: false,
        }
    }

    /// Leaves the nodes of `mask[y·nx + x]` (fixed obstacle nodes) out: they are never disc
    /// nodes and never fluid stencil nodes.
    pub fn with_excluded(mut self, mask: Option<Vec<bool>>) -> Self {
        self.excluded = mask;
        self
    }

    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Force and torque on each disc in the last step (lattice units, per unit depth).
    pub fn loads(&self) -> &[HydrodynamicLoad] {
        &self.loads
    }

    /// Boundary links of the last step, and how many of them used a lower-order rule.
    pub fn link_counts(&self) -> (usize, usize) {
        (self.links, self.fallbacks)
    }

    /// Nodes covered and uncovered so far and the fluid mass they took and gave.
    pub fn refill_stats(&self) -> RefillStats {
        self.refiller.stats
    }

    /// Number of nodes inside disc `k` in the last step.
    pub fn solid_nodes(&self, k: usize) -> usize {
        self.current.nodes.iter().filter(|n| n.disc as usize == k).count()
    }

    /// The fluid and the discs moved up one row together (a moving window): the last map
    /// follows, so that no node counts as uncovered by the shift.
    pub fn shift_up(&mut self, nx: usize, ny: usize) {
        let m = &mut self.current;
        if m.owner.len() != nx * ny {
            return;
        }
        m.clear_grid_only(nx);
        m.nodes.retain_mut(|n| {
            n.y += 1;
            (n.y as usize) < ny
        });
        for n in &m.nodes {
            m.owner[n.y as usize * nx + n.x as usize] = n.disc;
        }
    }

    /// The state the next step reads: this step's disc nodes, loads and counters.
    pub fn export_state(&self) -> crate::checkpoint::ExchangeState {
        use crate::checkpoint::{ExchangeState, SolidNodeState};
        ExchangeState {
            grid_len: self.current.owner.len() as u64,
            nodes: self
                .current
                .nodes
                .iter()
                .map(|n| SolidNodeState { x: n.x, y: n.y, disc: n.disc, offset: n.offset })
                .collect(),
            loads: self.loads.clone(),
            links: self.links as u64,
            fallbacks: self.fallbacks as u64,
            refill: self.refiller.stats,
            started: self.started,
        }
    }

    /// Restores an exported state on a coupling of the same scene (`discs` discs on an
    /// `nx`·`ny` grid). The previous step's map is not needed: the next step replaces it.
    pub fn import_state(
        &mut self,
        s: &crate::checkpoint::ExchangeState,
        discs: usize,
        [nx, ny]: [usize; 2],
    ) -> Result<(), crate::checkpoint::StateError> {
        let nodes = nx * ny;
        use crate::checkpoint::StateError;
        let bad = |message: String| StateError { part: "coupling.exchange".into(), message };
        if s.grid_len != 0 && s.grid_len != nodes as u64 {
            return Err(bad(format!("has a grid of {} nodes; this scene has {nodes}", s.grid_len)));
        }
        if s.loads.len() > discs {
            return Err(bad(format!("has {} loads for {discs} discs", s.loads.len())));
        }
        let len = s.grid_len as usize;
        let mut owner = vec![NONE; len];
        let mut list = Vec::with_capacity(s.nodes.len());
        for n in &s.nodes {
            let cell = n.y as usize * nx + n.x as usize;
            if n.x as usize >= nx || cell >= len || n.disc as usize >= discs {
                return Err(bad(format!("has a node ({}, {}) of disc {} outside the scene", n.x, n.y, n.disc)));
            }
            owner[cell] = n.disc;
            list.push(SolidNode { x: n.x, y: n.y, disc: n.disc, offset: n.offset });
        }
        self.current = NodeMap { owner, nodes: list };
        self.previous = NodeMap::default();
        self.loads = s.loads.clone();
        self.links = s.links as usize;
        self.fallbacks = s.fallbacks as usize;
        self.refiller.stats = s.refill;
        self.started = s.started;
        Ok(())
    }

    /// Before a fluid step: maps the discs' nodes, refills the nodes they uncovered since the
    /// last step, writes every boundary link's population into `src` (the buffer the step
    /// streams from) and sums the loads. `discs` are the discs' current states.
    pub fn prepare<T: Real>(&mut self, discs: &[SolidDisc], src: &mut [T], layout: &Layout) {
        let (nx, ny) = (layout.nx(), layout.ny());
        for m in [&mut self.current, &mut self.previous] {
            if m.owner.len() != nx * ny {
                m.owner = vec![NONE; nx * ny];
                m.nodes.clear();
            }
        }
        std::mem::swap(&mut self.current, &mut self.previous);
        self.current.clear(nx);
        let grid = Grid { nx, ny, periodic: self.periodic, excluded: self.excluded.as_deref() };
        map_discs(&mut self.current, discs, &grid);
        if self.started {
            self.refiller.refill(&self.previous, &self.current, discs, &grid, src, layout);
        }
        self.started = true;
        self.loads.clear();
        self.loads.resize(discs.len(), HydrodynamicLoad::default());
        self.links = 0;
        self.fallbacks = 0;
        for s in &self.current.nodes {
            let d = &discs[s.disc as usize];
            let shape = Shape::Circle { center: [0.0, 0.0], radius: d.radius };
            let to_node = layout.node(s.x as isize, s.y as isize);
            for i in 1..Q {
                let e = [E[i][0] as i64, E[i][1] as i64];
                let Some(r) = grid.fluid(&self.current.owner, s.x as i64 + e[0], s.y as i64 + e[1]) else {
                    continue;
                };
                let a = [s.offset[0] + e[0] as f64, s.offset[1] + e[1] as f64];
                let q = entry_fraction(&shape, a, s.offset).unwrap_or(0.5);
                let wall = [a[0] - q * e[0] as f64, a[1] - q * e[1] as f64];
                let uw = d.velocity_at_offset(wall);
                let link = Bfl { grid: &grid, owner: &self.current.owner, layout, r, e, i, q };
                let (from, weight, c, fell) = link.rule(self.interpolation);
                self.fallbacks += fell as usize;
                let rn = layout.node(r.0 as isize, r.1 as isize);
                let rho: f64 = (0..Q).map(|j| src[layout.at(j, rn)].to_f64()).sum();
                let eu = e[0] as f64 * uw[0] + e[1] as f64 * uw[1];
                let w_i = crate::lattice::W[i];
                let mut out = c * 6.0 * w_i * rho * eu;
                for k in 0..3 {
                    if weight[k] != 0.0 {
                        out += weight[k] * src[from[k]].to_f64();
                    }
                }
                let incoming = src[layout.at(OPP[i], rn)].to_f64();
                src[layout.at(i, to_node)] = T::from_f64(out);
                // Wen et al. (2014): (e_ī − u_w) f*_ī − (e_i − u_w) f_i.
                let fx = -(e[0] as f64) * (incoming + out) - uw[0] * (incoming - out);
                let fy = -(e[1] as f64) * (incoming + out) - uw[1] * (incoming - out);
                let load = &mut self.loads[s.disc as usize];
                load.force[0] += fx;
                load.force[1] += fy;
                load.torque += wall[0] * fy - wall[1] * fx;
                self.links += 1;
            }
        }
    }

    /// After the fluid step's kernel (the overlay of `Fluid::step_with`): resets the nodes
    /// inside the discs to f^eq(1, u_s) in `dst`.
    pub fn reset_interior<T: Real>(&self, discs: &[SolidDisc], dst: &mut [T], layout: &Layout) {
        for s in &self.current.nodes {
            let u = discs[s.disc as usize].velocity_at_offset(s.offset);
            let feq = equilibrium::<f64>(1.0, u[0], u[1]);
            let n = layout.node(s.x as isize, s.y as isize);
            for (i, f) in feq.iter().enumerate() {
                dst[layout.at(i, n)] = T::from_f64(*f);
            }
        }
    }
}

impl NodeMap {
    fn clear_grid_only(&mut self, nx: usize) {
        for n in &self.nodes {
            self.owner[n.y as usize * nx + n.x as usize] = NONE;
        }
    }
}

/// Marks the nodes whose centres lie in each disc (the first disc keeps a node two overlapping
/// discs share), in disc order, each disc's box in scan order.
fn map_discs(map: &mut NodeMap, discs: &[SolidDisc], grid: &Grid) {
    for (k, d) in discs.iter().enumerate() {
        let r = d.radius;
        if r.is_nan() || r <= 0.0 {
            continue;
        }
        let (x_lo, x_hi) = ((d.center[0] - r - 0.5).floor() as i64, (d.center[0] + r - 0.5).ceil() as i64);
        let (y_lo, y_hi) = ((d.center[1] - r - 0.5).floor() as i64, (d.center[1] + r - 0.5).ceil() as i64);
        for j in y_lo..=y_hi {
            let oy = j as f64 + 0.5 - d.center[1];
            for i in x_lo..=x_hi {
                let ox = i as f64 + 0.5 - d.center[0];
                if ox * ox + oy * oy > r * r {
                    continue;
                }
                let Some((x, y)) = grid.wrap(i, j) else { continue };
                let cell = y * grid.nx + x;
                if grid.is_obstacle(x, y) || map.owner[cell] != NONE {
                    continue;
                }
                map.owner[cell] = k as u32;
                map.nodes.push(SolidNode { x: x as u32, y: y as u32, disc: k as u32, offset: [ox, oy] });
            }
        }
    }
}

/// One boundary link's stencil: receiver r, direction i (out of the wall), wall fraction q.
struct Bfl<'a> {
    grid: &'a Grid<'a>,
    owner: &'a [u32],
    layout: &'a Layout,
    r: (usize, usize),
    e: [i64; 2],
    i: usize,
    q: f64,
}

impl Bfl<'_> {
    /// Buffer position of population `dir` at the fluid node r + k e_i, if it is fluid.
    fn at(&self, dir: usize, k: i64) -> Option<usize> {
        let (x, y) = (self.r.0 as i64 + k * self.e[0], self.r.1 as i64 + k * self.e[1]);
        self.grid.fluid(self.owner, x, y).map(|(x, y)| self.layout.at(dir, self.layout.node(x as isize, y as isize)))
    }

    /// The BFL rule: source positions, weights, the moving-wall factor C and whether the rule
    /// fell back to a lower order.
    fn rule(&self, scheme: Interpolation) -> ([usize; 3], [f64; 3], f64, bool) {
        let (i, ib, q) = (self.i, OPP[self.i], self.q);
        let rn = self.layout.node(self.r.0 as isize, self.r.1 as isize);
        let bb = self.layout.at(ib, rn);
        let out = self.layout.at(i, rn);
        let linear = || -> ([usize; 3], [f64; 3], f64, bool) {
            if q >= 0.5 {
                ([bb, out, bb], [1.0 / (2.0 * q), (2.0 * q - 1.0) / (2.0 * q), 0.0], 1.0 / (2.0 * q), false)
            } else if let Some(n1) = self.at(ib, 1) {
                ([bb, n1, bb], [2.0 * q, 1.0 - 2.0 * q, 0.0], 1.0, false)
            } else {
                ([bb, bb, bb], [1.0, 0.0, 0.0], 1.0, true)
            }
        };
        match scheme {
            Interpolation::Linear => linear(),
            Interpolation::Quadratic if q < 0.5 => match (self.at(ib, 1), self.at(ib, 2)) {
                (Some(n1), Some(n2)) => {
                    ([bb, n1, n2], [q * (1.0 + 2.0 * q), 1.0 - 4.0 * q * q, -q * (1.0 - 2.0 * q)], 1.0, false)
                }
                _ => {
                    let (from, weight, c, _) = linear();
                    (from, weight, c, true)
                }
            },
            Interpolation::Quadratic => match self.at(i, 1) {
                Some(n1) => {
                    let w0 = 1.0 / (q * (2.0 * q + 1.0));
                    ([bb, out, n1], [w0, (2.0 * q - 1.0) / q, (1.0 - 2.0 * q) / (1.0 + 2.0 * q)], w0, false)
                }
                None => {
                    let (from, weight, c, _) = linear();
                    (from, weight, c, true)
                }
            },
        }
    }
}
