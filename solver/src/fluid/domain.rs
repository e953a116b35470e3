//! `Fluid`: the populations of one domain, its operator, body force and boundary links, and the
//! step that ties them together.

use super::band_rows::{BandRows, Pulled, Source};
use super::boundary::{build_links, Link, Sides};
use super::collision::CollisionOperator;
use super::layout::Layout;
use super::link_plan::LinkPlan;
use super::link_rows::RowCopies;
use super::pages;
use super::stream_collide::{stream_collide_banded, KernelConfig};
use crate::lattice::{equilibrium, moments, CS2, Q, W};
use crate::real::Real;

/// Why a fluid step refused to go on.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// The step at whose end the bad value was seen (1-based count of steps taken).
    pub step: u64,
    /// Node (x, y), lattice indices.
    pub node: [usize; 2],
    /// What went wrong: "density is NaN", "density ≤ 0", "speed ≥ c_s", ...
    pub quantity: String,
    /// The offending value.
    pub value: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the fluid diverged at step {} at node ({}, {}): {} (value {:e})",
            self.step, self.node[0], self.node[1], self.quantity, self.value
        )
    }
}

impl std::error::Error for Divergence {}

/// An overlay run by each task of the kernel on the rows of the destination it has just
/// written: (its state, what those rows pulled from the source, those rows, the layout, the
/// operator).
pub type BandOverlay<'h, S, T> =
    &'h (dyn Fn(&S, Pulled<'_, T>, BandRows<'_, T>, &Layout, &CollisionOperator<T>) + Sync);

/// A D2Q9 fluid on an `nx × ny` lattice (lattice units throughout).
pub struct Fluid<T: Real> {
    layout: Layout,
    /// Post-collision populations f*(t): what the next step streams from.
    src: Vec<T>,
    dst: Vec<T>,
    operator: CollisionOperator<T>,
    force: Option<[T; 2]>,
    links: LinkPlan<T>,
    /// The links by reader row when they are plain copies: the kernel's tasks fill them.
    row_links: Option<RowCopies>,
    solid: Option<Vec<bool>>,
    solid_nodes: Vec<usize>,
    inflow_scale: T,
    steps: u64,
    /// Zero-centred storage: both buffers hold f_i − w_i (see [`Fluid::zero_centre`]).
    centred: bool,
}

impl<T: Real> Fluid<T> {
    /// A fluid at rest with density 1. `solid` marks obstacle nodes (`solid[y * nx + x]`);
    /// `force` is a uniform body force density (lattice units) or `None` (no forcing term).
    pub fn new(
        nx: usize,
        ny: usize,
        operator: CollisionOperator<T>,
        sides: &Sides,
        solid: Option<Vec<bool>>,
        force: Option<[f64; 2]>,
    ) -> Self {
        let layout = Layout::new(nx, ny);
        let links = LinkPlan::new(build_links(&layout, sides, solid.as_deref()));
        let row_links = links.by_rows(&layout);
        let solid_nodes = solid
            .as_ref()
            .map(|m| {
                (0..nx * ny).filter(|&k| m[k]).map(|k| layout.node((k % nx) as isize, (k / nx) as isize)).collect()
            })
            .unwrap_or_default();
        let mut solid_nodes: Vec<usize> = solid_nodes;
        solid_nodes.shrink_to_fit();
        let mut fluid = Self {
            layout,
            src: pages::zeroed(layout.len()),
            dst: pages::zeroed(layout.len()),
            operator,
            force: force.map(|f| [T::from_f64(f[0]), T::from_f64(f[1])]),
            links,
            row_links,
            solid,
            solid_nodes,
            inflow_scale: T::ONE,
            steps: 0,
            centred: false,
        };
        fluid.initialise(|_, _| (1.0, 0.0, 0.0));
        fluid
    }

    /// As [`Fluid::new`], with `links` (interpolated curved walls, `curved.rs`) replacing the
    /// rules `new` builds for the same buffer positions; they are applied before the others.
    /// Each link must read only post-collision values of interior fluid nodes.
    pub fn with_links(
        nx: usize,
        ny: usize,
        operator: CollisionOperator<T>,
        sides: &Sides,
        solid: Option<Vec<bool>>,
        force: Option<[f64; 2]>,
        links: Vec<Link<T>>,
    ) -> Self {
        let mut fluid = Self::new(nx, ny, operator, sides, solid, force);
        let replaced: std::collections::HashSet<usize> = links.iter().map(|l| l.to).collect();
        let rest = fluid.links.links().iter().copied().filter(|l| !replaced.contains(&l.to));
        fluid.links = LinkPlan::new(links.into_iter().chain(rest).collect());
        fluid.row_links = fluid.links.by_rows(&fluid.layout);
        fluid
    }

    /// Switches to zero-centred storage: populations are kept as f_i − w_i (w_i the rest
    /// weights) and the kernel computes ρ − 1 = Σ(f_i − w_i) and the equilibrium in that form,
    /// as lbmpy's and FluidX3D's shifted populations do (Lehmann 2022, "DDF shifting"). The
    /// round-off of a stored population is then relative to its deviation from rest, O(u), not
    /// to w_i: f32 keeps the accuracy of f64 at low Mach. The state is unchanged (each value
    /// rounded once). Only fluids whose every boundary link is a copy or a bounce-back (shift-
    /// invariant, since w_i = w_ī) and with no solid nodes can switch; the others keep their
    /// storage and get the error naming why. Handing the raw buffers out
    /// ([`Fluid::populations_mut`], [`Fluid::step_with`]) switches back first, for the
    /// couplings that read them as f_i.
    pub fn zero_centre(&mut self) -> Result<(), &'static str> {
        use super::boundary::LinkRule;
        if self.centred {
            return Ok(());
        }
        if !self.solid_nodes.is_empty() {
            return Err("zero-centred storage needs a fluid without solid nodes");
        }
        if self.links.links().iter().any(|l| !matches!(l.rule, LinkRule::Copy { .. } | LinkRule::BounceBack { .. })) {
            return Err("zero-centred storage needs periodic and no-slip wall sides only");
        }
        self.shift_storage(-1.0);
        self.centred = true;
        Ok(())
    }

    /// Whether the populations are stored zero-centred ([`Fluid::zero_centre`]).
    pub fn is_zero_centred(&self) -> bool {
        self.centred
    }

    /// What a stored population differs from f_i by: w_i when zero-centred, 0 otherwise.
    pub fn storage_offset(&self) -> [f64; Q] {
        if self.centred {
            W
        } else {
            [0.0; Q]
        }
    }

    /// Adds `sign` · w_i to every value of plane i of both buffers.
    fn shift_storage(&mut self, sign: f64) {
        let plane = self.layout.plane();
        for buf in [&mut self.src, &mut self.dst] {
            for (i, chunk) in buf.chunks_mut(plane).enumerate().take(Q) {
                for v in chunk {
                    *v = T::from_f64(v.to_f64() + sign * W[i]);
                }
            }
        }
    }

    /// Back to plain storage (f_i) before the buffers are handed out.
    fn decentre(&mut self) {
        if self.centred {
            self.shift_storage(1.0);
            self.centred = false;
        }
    }

    /// Heap bytes of the populations, the solid mask, the solid-node list and the link plan.
    pub fn heap_bytes(&self) -> [usize; 4] {
        use crate::memory::vec_bytes;
        [
            vec_bytes(&self.src) + vec_bytes(&self.dst),
            self.solid.as_ref().map(vec_bytes).unwrap_or(0),
            vec_bytes(&self.solid_nodes),
            self.links.heap_bytes() + self.row_links.as_ref().map(RowCopies::heap_bytes).unwrap_or(0),
        ]
    }

    /// The buffer the last step streamed from: post-collision populations of the previous time
    /// level, with the halo and solid nodes filled by the boundary links (momentum exchange
    /// reads the bounced populations here). Meaningful only after a step. Stored form: f_i −
    /// [`Fluid::storage_offset`].
    pub fn last_source(&self) -> &[T] {
        &self.dst
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn operator(&self) -> &CollisionOperator<T> {
        &self.operator
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The body force (lattice units), if any.
    pub fn force(&self) -> Option<[f64; 2]> {
        self.force.map(|f| [f[0].to_f64(), f[1].to_f64()])
    }

    /// Whether node (x, y) is a solid obstacle node.
    pub fn is_solid(&self, x: usize, y: usize) -> bool {
        self.solid.as_ref().map(|m| m[y * self.layout.nx() + x]).unwrap_or(false)
    }

    /// Multiplies every velocity inlet (for smooth ramps), 1 by default.
    pub fn set_inflow_scale(&mut self, s: f64) {
        self.inflow_scale = T::from_f64(s);
    }

    /// Replaces the uniform body force density (lattice units) of a forced fluid, for forces
    /// that vary in time; a fluid built without a force keeps none (its kernel has no forcing
    /// term).
    pub fn set_force(&mut self, f: [f64; 2]) {
        if self.force.is_some() {
            self.force = Some([T::from_f64(f[0]), T::from_f64(f[1])]);
        }
    }

    /// The evolving state (both population buffers, force, inlet factor, step count), exactly.
    pub fn export_state(&self) -> crate::checkpoint::FluidState {
        crate::checkpoint::FluidState {
            steps: self.steps,
            precision_bytes: std::mem::size_of::<T>() as u8,
            zero_centred: self.centred,
            populations: self.src.iter().map(|v| v.to_f64()).collect(),
            last_source: self.dst.iter().map(|v| v.to_f64()).collect(),
            force: self.force(),
            inflow_scale: self.inflow_scale.to_f64(),
        }
    }

    /// Restores a state exported from a fluid of the same scene (size, precision, forcing).
    pub fn import_state(&mut self, s: &crate::checkpoint::FluidState) -> Result<(), crate::checkpoint::StateError> {
        use crate::checkpoint::{same_len, StateError};
        let bytes = std::mem::size_of::<T>();
        if s.precision_bytes as usize != bytes {
            return Err(StateError {
                part: "fluid.precision".into(),
                message: format!("is {} bytes per population; this run uses {bytes}", s.precision_bytes),
            });
        }
        same_len("fluid.populations", s.populations.len(), self.src.len())?;
        same_len("fluid.last_source", s.last_source.len(), self.dst.len())?;
        if s.force.is_some() != self.force.is_some() {
            return Err(StateError {
                part: "fluid.force".into(),
                message: "is present in only one of the checkpoint and the scene".into(),
            });
        }
        // This fluid's offset less the saved form's, per plane: +0 when both store alike, so
        // the values come back bit for bit (v − 0 keeps a −0); ±w_i (rounded once) otherwise.
        let (plane, ours) = (self.layout.plane(), self.storage_offset());
        let theirs = if s.zero_centred { W } else { [0.0; Q] };
        let shift: [f64; Q] = std::array::from_fn(|i| ours[i] - theirs[i]);
        let at = |k: usize| shift.get(k / plane).copied().unwrap_or(0.0);
        for (k, (d, v)) in self.src.iter_mut().zip(&s.populations).enumerate() {
            *d = T::from_f64(*v - at(k));
        }
        for (k, (d, v)) in self.dst.iter_mut().zip(&s.last_source).enumerate() {
            *d = T::from_f64(*v - at(k));
        }
        if let Some(f) = s.force {
            self.set_force(f);
        }
        self.inflow_scale = T::from_f64(s.inflow_scale);
        self.steps = s.steps;
        Ok(())
    }

    /// Sets every node to the equilibrium of `state(x, y) = (ρ, u_x, u_y)`.
    pub fn initialise(&mut self, state: impl Fn(usize, usize) -> (f64, f64, f64)) {
        self.initialise_populations(|x, y| {
            let (r, ux, uy) = state(x, y);
            equilibrium::<f64>(r, ux, uy)
        });
    }

    /// Sets every interior node's populations directly (f64, converted to `T` in the stored
    /// form, so zero-centred storage rounds f_i − w_i, not f_i).
    pub fn initialise_populations(&mut self, pops: impl Fn(usize, usize) -> [f64; Q]) {
        let l = self.layout;
        let off = self.storage_offset();
        for y in 0..l.ny() {
            for x in 0..l.nx() {
                let n = l.node(x as isize, y as isize);
                let f = if self.is_solid(x, y) { W } else { pops(x, y) };
                for (i, fi) in f.iter().enumerate() {
                    self.src[l.at(i, n)] = T::from_f64(*fi - off[i]);
                    self.dst[l.at(i, n)] = T::from_f64(*fi - off[i]);
                }
            }
        }
    }

    /// The post-collision populations of the current state (read only), in the stored form:
    /// f_i − [`Fluid::storage_offset`].
    pub fn populations(&self) -> &[T] {
        &self.src
    }

    /// The post-collision populations the next step streams from, writable, with the layout:
    /// for couplings that fill boundary links before a step (values a link rule fills here —
    /// halo and obstacle nodes — are overwritten by the step). Plain f_i: a zero-centred fluid
    /// switches back to plain storage first.
    pub fn populations_mut(&mut self) -> (&mut [T], &Layout) {
        self.decentre();
        (&mut self.src, &self.layout)
    }

    /// Populations f_i at node (x, y) (post-collision); zero-centred storage adds w_i back,
    /// rounded to `T`.
    pub fn node_populations(&self, x: usize, y: usize) -> [T; Q] {
        let n = self.layout.node(x as isize, y as isize);
        let off = self.storage_offset();
        let mut f = [T::ZERO; Q];
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = self.src[self.layout.at(i, n)];
            if self.centred {
                *fi = T::from_f64(fi.to_f64() + off[i]);
            }
        }
        f
    }

    /// (ρ, j_x, j_y) at node (x, y) in f64 from the stored values (zero-centred: ρ = 1 + Σ(f_i −
    /// w_i), without rounding f_i to `T` first); as `moments` of the populations otherwise.
    fn node_moments(&self, x: usize, y: usize) -> (f64, f64, f64) {
        if !self.centred {
            let (r, jx, jy) = moments(&self.node_populations(x, y));
            return (r.to_f64(), jx.to_f64(), jy.to_f64());
        }
        let n = self.layout.node(x as isize, y as isize);
        let g: [f64; Q] = std::array::from_fn(|i| self.src[self.layout.at(i, n)].to_f64());
        let (d, jx, jy) = moments(&g);
        (1.0 + d, jx, jy)
    }

    /// Density at node (x, y) (lattice units).
    pub fn density(&self, x: usize, y: usize) -> f64 {
        self.node_moments(x, y).0
    }

    /// Velocity at node (x, y) (lattice units), the physical one: u = (Σf*e − F/2)/ρ.
    pub fn velocity(&self, x: usize, y: usize) -> [f64; 2] {
        let (rho, mut jx, mut jy) = self.node_moments(x, y);
        if let Some(f) = self.force() {
            jx -= 0.5 * f[0];
            jy -= 0.5 * f[1];
        }
        [jx / rho, jy / rho]
    }

    /// Total mass Σ_nodes ρ over fluid nodes (lattice units), summed in a fixed order.
    pub fn total_mass(&self) -> f64 {
        let l = self.layout;
        let mut m = 0.0;
        for y in 0..l.ny() {
            for x in 0..l.nx() {
                if !self.is_solid(x, y) {
                    m += self.density(x, y);
                }
            }
        }
        m
    }

    /// One step. `overlay` runs after the bulk kernel with (source, destination, layout): the
    /// hook through which partially saturated cells re-collide the few nodes they cover. The
    /// overlay sees plain f_i: a zero-centred fluid switches back to plain storage first.
    pub fn step_with(
        &mut self,
        overlay: impl FnOnce(&[T], &mut [T], &Layout, &CollisionOperator<T>),
    ) -> Result<(), Divergence> {
        self.decentre();
        self.advance(None, false, overlay)
    }

    /// One step in which each rayon task of the kernel runs `per_band` (with `state`, what its
    /// rows pulled from the source, the rows of the destination it has just written, the
    /// layout and the operator) before the task ends: an overlay that rewrites the nodes of
    /// those rows, inside the step's single fork–join. `beside` prepares `state` (a solid map)
    /// before it, in a rayon join with the boundary links unless the kernel's tasks fill them
    /// (plain copies); `then` runs on the whole destination after the tasks. The overlay sees
    /// plain f_i, as [`step_with`](Self::step_with)'s does.
    pub fn step_banded<S: Send + Sync>(
        &mut self,
        state: &mut S,
        beside: impl FnOnce(&mut S) + Send,
        per_band: BandOverlay<'_, S, T>,
        then: impl FnOnce(&mut [T]),
    ) -> Result<(), Divergence> {
        self.decentre();
        // Links the kernel's tasks fill leave `beside` alone before the fork–join.
        let halo_filled = self.row_links.is_none();
        if halo_filled {
            rayon::join(|| beside(state), || self.fill_halo());
        } else {
            beside(state);
        }
        let state = &*state;
        let hook = |_: &(), src: Pulled<'_, T>, rows: BandRows<'_, T>, layout: &Layout, op: &CollisionOperator<T>| {
            per_band(state, src, rows, layout, op)
        };
        self.advance(Some(&hook), halo_filled, |_, dst, _, _| then(dst))
    }

    /// Fills every link before the kernel's fork–join from now on (the reference for tests of
    /// the fill inside the kernel's tasks).
    #[cfg(test)]
    pub(crate) fn fill_links_serially(&mut self) {
        self.row_links = None;
    }

    /// The boundary links into the source buffer's halo and solid nodes.
    fn fill_halo(&mut self) {
        let force = self.force.map(|f| (f[0], f[1])).unwrap_or((T::ZERO, T::ZERO));
        self.links.apply(&mut self.src, &self.layout, self.inflow_scale, force);
    }

    fn advance(
        &mut self,
        per_band: Option<BandOverlay<'_, (), T>>,
        halo_filled: bool,
        overlay: impl FnOnce(&[T], &mut [T], &Layout, &CollisionOperator<T>),
    ) -> Result<(), Divergence> {
        // Plain copies are filled by the kernel's tasks, each for the rows it computes.
        let by_rows = !halo_filled && self.row_links.is_some();
        if !halo_filled && !by_rows {
            self.fill_halo();
        }
        let config = KernelConfig::auto::<T>(&self.layout);
        let src = match (by_rows, self.row_links.as_ref()) {
            (true, Some(links)) => Source::filled_by_rows(&mut self.src, links),
            _ => Source::ready(&self.src),
        };
        let (layout, op) = (&self.layout, &self.operator);
        let bad = match per_band {
            None => T::stream_collide_op(src, &mut self.dst, layout, op, self.force, self.centred, config, None),
            Some(hook) => {
                let after = |pulled: Pulled<'_, T>, rows: BandRows<'_, T>| hook(&(), pulled, rows, layout, op);
                stream_collide_banded(src, &mut self.dst, layout, op, self.force, self.centred, config, &after)
            }
        };
        overlay(&self.src, &mut self.dst, &self.layout, &self.operator);
        // Solid nodes hold garbage after the kernel; rest them so outputs stay meaningful.
        let off = self.storage_offset();
        for &n in &self.solid_nodes {
            for (i, w) in W.iter().enumerate() {
                self.dst[self.layout.at(i, n)] = T::from_f64(*w - off[i]);
            }
        }
        std::mem::swap(&mut self.src, &mut self.dst);
        self.steps += 1;
        match bad {
            Some(row) => Err(self.diagnose(row)),
            None => Ok(()),
        }
    }

    /// One plain step.
    pub fn step(&mut self) -> Result<(), Divergence> {
        self.advance(None, false, |_, _, _, _| {})
    }

    /// Finds the first bad node of `row` (or of the whole domain, since the overlay may have
    /// changed nodes) and names what is wrong there.
    fn diagnose(&self, row: usize) -> Divergence {
        let l = self.layout;
        let rows = std::iter::once(row).chain(0..l.ny());
        for y in rows {
            for x in 0..l.nx() {
                if self.is_solid(x, y) {
                    continue;
                }
                let (rho, jx, jy) = self.node_moments(x, y);
                let problem = if !rho.is_finite() {
                    Some(("density is not finite", rho))
                } else if rho <= 0.0 {
                    Some(("density is not positive", rho))
                } else {
                    let speed = (jx * jx + jy * jy).sqrt() / rho;
                    if !speed.is_finite() || speed * speed >= CS2 {
                        Some(("speed reached the lattice sound speed c_s = 1/√3", speed))
                    } else {
                        None
                    }
                };
                if let Some((q, v)) = problem {
                    return Divergence { step: self.steps, node: [x, y], quantity: q.to_string(), value: v };
                }
            }
        }
        Divergence {
            step: self.steps,
            node: [0, row],
            quantity: "speed reached the lattice sound speed c_s = 1/√3".to_string(),
            value: f64::NAN,
        }
    }
}
