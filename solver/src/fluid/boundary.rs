//! Boundary rules as *links*: for every population that a fluid node will pull from a node that
//! is not fluid (the halo ring or a solid obstacle node), a rule says what the source buffer
//! must hold there before the step. Each (source node, direction) pair has exactly one
//! receiving fluid node, so filling the source buffer is the same as applying the rule at the
//! receiver. All rules are halfway: walls sit midway between the receiver and the source node.

use super::layout::Layout;
use crate::lattice::{E, OPP, Q, W};
use crate::real::Real;

/// What happens at one side of the rectangular domain (lattice units).
#[derive(Clone, Debug, PartialEq)]
pub enum SideCondition {
    /// Populations leaving through this side enter through the opposite one.
    Periodic,
    /// Halfway bounce-back, no slip.
    Wall,
    /// Halfway bounce-back of a wall moving with this velocity (Ladd's momentum term).
    MovingWall { velocity: [f64; 2] },
    /// Velocity inlet as bounce-back of a moving boundary with the given profile; the whole
    /// profile is multiplied by the simulation's inflow ramp.
    Velocity { profile: VelocityProfile },
    /// Pressure (density) boundary by non-equilibrium extrapolation (Guo, Zheng & Shi 2002),
    /// imposed on the halo nodes, i.e. half a cell outside the domain edge.
    Pressure { density: f64 },
    /// Outflow: non-equilibrium extrapolation as for `Pressure`, but the density at each halo
    /// node is its inward neighbour's shifted by one constant per step, chosen so that the mean
    /// density along the side is `density`. The pressure may vary along the side (zero normal
    /// gradient of its deviation) while its mean is held; that is the incompressible
    /// "do-nothing" condition's own constraint (p = ν ∂u_n/∂n integrates to zero over an outlet
    /// by continuity), and unlike a fixed pressure it does not flatten a wake leaving the domain.
    /// A plain zero-gradient copy would let the mass drift (measured: +6.7 % in 12 s of 2D-2).
    Outflow { density: f64 },
}

/// The velocity imposed on a velocity side (lattice units).
#[derive(Clone, Debug, PartialEq)]
pub enum VelocityProfile {
    /// The same velocity vector everywhere on the side.
    Uniform([f64; 2]),
    /// Normal inflow 4 U s (L − s) / L² with s the distance along the side (Schäfer–Turek).
    Parabolic { peak: f64 },
}

/// The four sides: west (x = 0), east (x = nx), south (y = 0), north (y = ny).
#[derive(Clone, Debug, PartialEq)]
pub struct Sides {
    pub west: SideCondition,
    pub east: SideCondition,
    pub south: SideCondition,
    pub north: SideCondition,
}

impl Sides {
    /// Periodic everywhere.
    pub fn periodic() -> Self {
        Self {
            west: SideCondition::Periodic,
            east: SideCondition::Periodic,
            south: SideCondition::Periodic,
            north: SideCondition::Periodic,
        }
    }

    /// Periodic in x, the given conditions at south and north.
    pub fn channel(south: SideCondition, north: SideCondition) -> Self {
        Self { west: SideCondition::Periodic, east: SideCondition::Periodic, south, north }
    }

    fn periodic_x(&self) -> bool {
        self.west == SideCondition::Periodic
    }

    fn periodic_y(&self) -> bool {
        self.south == SideCondition::Periodic
    }
}

/// How the value of one link is computed; indices are absolute positions in the buffer.
#[derive(Clone, Copy, Debug)]
pub enum LinkRule<T> {
    /// Periodic image: copy `from` (same direction, wrapped node).
    Copy { from: usize },
    /// f_i(source) = f*_ī(receiver).
    BounceBack { from: usize },
    /// f_i(source) = f*_ī(receiver) + ρ(receiver) · term, term = 6 w_i e_i·u_w.
    MovingWall { from: usize, receiver: usize, term: T },
    /// As `MovingWall` with the term multiplied by the inflow ramp.
    Inflow { from: usize, receiver: usize, term: T },
    /// Non-equilibrium extrapolation at a halo node h: f*_i(h) = f_i^eq(ρ_w, u_b) + f*_i(n₁) −
    /// f_i^eq(ρ(n₁), u(n₁)), with n₁ = h + n, n₂ = h + 2n along the inward normal n and
    /// u_b = 2 u(n₁) − u(n₂). The non-equilibrium part carries the shear stress across.
    Pressure { node: usize, next: usize, dir: u8, density: T },
    /// As `Pressure` with ρ_w = ρ(n₁) − ⟨ρ(n₁) − density⟩, the mean over the distinct n₁ of
    /// the `Outflow` links of the same side (0–3: south, north, west, east; see
    /// [`SideCondition::Outflow`]).
    Outflow { node: usize, next: usize, dir: u8, side: u8, density: T },
    /// A weighted sum of up to three source values, f_i = Σ_k weight_k f[from_k] (interpolated
    /// bounce-back on curved walls, `curved.rs`); unused terms have weight 0.
    Interpolated { from: [usize; 3], weight: [T; 3] },
}

/// One filled population: buffer index `to` (direction `dir`) and its rule.
#[derive(Clone, Copy, Debug)]
pub struct Link<T> {
    pub to: usize,
    pub dir: u8,
    pub rule: LinkRule<T>,
}

/// Which side owns a halo link, after periodic wrapping.
fn owning_side<'a>(sides: &'a Sides, layout: &Layout, x: isize, y: isize) -> Option<&'a SideCondition> {
    let (nx, ny) = (layout.nx() as isize, layout.ny() as isize);
    // South and north own the corners: a wall beside an inlet or outlet keeps its no-slip.
    if y < 0 {
        Some(&sides.south)
    } else if y >= ny {
        Some(&sides.north)
    } else if x < 0 {
        Some(&sides.west)
    } else if x >= nx {
        Some(&sides.east)
    } else {
        None
    }
}

/// Inward unit normal of the side that owns halo node (x, y) (south/north own the corners).
fn inward_normal(x: isize, y: isize, layout: &Layout) -> [isize; 2] {
    if y < 0 {
        [0, 1]
    } else if y >= layout.ny() as isize {
        [0, -1]
    } else if x < 0 {
        [1, 0]
    } else {
        [-1, 0]
    }
}

fn wrap(v: isize, n: isize, periodic: bool) -> isize {
    if periodic {
        v.rem_euclid(n)
    } else {
        v
    }
}

/// Builds the links of the domain sides and of solid interior nodes (`solid[y * nx + x]`).
pub fn build_links<T: Real>(layout: &Layout, sides: &Sides, solid: Option<&[bool]>) -> Vec<Link<T>> {
    let (nx, ny) = (layout.nx() as isize, layout.ny() as isize);
    let is_fluid = |x: isize, y: isize| -> bool {
        layout.contains(x, y) && solid.map(|s| !s[(y * nx + x) as usize]).unwrap_or(true)
    };
    let mut links = Vec::new();
    // Solid obstacle nodes first (plain staircase bounce-back): periodic halo copies may read them.
    if let Some(mask) = solid {
        for y in 0..ny {
            for x in 0..nx {
                if !mask[(y * nx + x) as usize] {
                    continue;
                }
                for i in 1..Q {
                    // Receivers across a periodic side are wrapped, so that the halo copy
                    // of this node carries its bounce-back value.
                    let rx = wrap(x + E[i][0] as isize, nx, sides.periodic_x());
                    let ry = wrap(y + E[i][1] as isize, ny, sides.periodic_y());
                    if is_fluid(rx, ry) {
                        let to = layout.at(i, layout.node(x, y));
                        let from = layout.at(OPP[i], layout.node(rx, ry));
                        links.push(Link { to, dir: i as u8, rule: LinkRule::BounceBack { from } });
                    }
                }
            }
        }
    }
    // Halo ring, in a fixed order (south row, north row, west column, east column).
    let mut ring = Vec::new();
    for x in -1..=nx {
        ring.push((x, -1));
        ring.push((x, ny));
    }
    for y in 0..ny {
        ring.push((-1, y));
        ring.push((nx, y));
    }
    for (hx, hy) in ring {
        for i in 1..Q {
            let (rx, ry) = (hx + E[i][0] as isize, hy + E[i][1] as isize);
            if !is_fluid(rx, ry) {
                continue;
            }
            let (wx, wy) = (wrap(hx, nx, sides.periodic_x()), wrap(hy, ny, sides.periodic_y()));
            let to = layout.at(i, layout.node(hx, hy));
            let receiver = layout.node(rx, ry);
            let from = layout.at(OPP[i], receiver);
            if layout.contains(wx, wy) {
                links.push(Link { to, dir: i as u8, rule: LinkRule::Copy { from: layout.at(i, layout.node(wx, wy)) } });
                continue;
            }
            let Some(side) = owning_side(sides, layout, wx, wy) else { continue };
            let e = [E[i][0] as f64, E[i][1] as f64];
            let rule = match side {
                SideCondition::Periodic | SideCondition::Wall => LinkRule::BounceBack { from },
                SideCondition::MovingWall { velocity } => LinkRule::MovingWall {
                    from,
                    receiver,
                    term: T::from_f64(6.0 * W[i] * (e[0] * velocity[0] + e[1] * velocity[1])),
                },
                SideCondition::Velocity { profile } => {
                    let u = profile_velocity(profile, layout, hx, hy, rx, ry);
                    LinkRule::Inflow { from, receiver, term: T::from_f64(6.0 * W[i] * (e[0] * u[0] + e[1] * u[1])) }
                }
                SideCondition::Pressure { density } | SideCondition::Outflow { density } => {
                    // n₁ and n₂ from the wrapped node, so a periodic neighbour side is followed.
                    let n = inward_normal(wx, wy, layout);
                    let (ax, ay) = (wx + n[0], wy + n[1]);
                    let (bx, by) = (ax + n[0], ay + n[1]);
                    if !is_fluid(ax, ay) {
                        // A corner next to a non-periodic side, or an obstacle on the edge: no
                        // fluid node to extrapolate from, so the link is a wall (and stays out
                        // of an outflow side's mean).
                        links.push(Link { to, dir: i as u8, rule: LinkRule::BounceBack { from } });
                        continue;
                    }
                    let node = layout.node(ax, ay);
                    let next = if is_fluid(bx, by) { layout.node(bx, by) } else { node };
                    let (dir, density) = (i as u8, T::from_f64(*density));
                    if matches!(side, SideCondition::Outflow { .. }) {
                        let side = match n {
                            [0, 1] => 0,
                            [0, -1] => 1,
                            [1, 0] => 2,
                            _ => 3,
                        };
                        LinkRule::Outflow { node, next, dir, side, density }
                    } else {
                        LinkRule::Pressure { node, next, dir, density }
                    }
                }
            };
            links.push(Link { to, dir: i as u8, rule });
        }
    }
    links
}

/// Velocity of a velocity side at the point where the link (h → r) crosses it.
fn profile_velocity(
    profile: &VelocityProfile,
    layout: &Layout,
    hx: isize,
    hy: isize,
    rx: isize,
    ry: isize,
) -> [f64; 2] {
    match profile {
        VelocityProfile::Uniform(u) => *u,
        VelocityProfile::Parabolic { peak } => {
            // Node centres sit at (x + ½, y + ½); the crossing is midway between h and r.
            let sx = 0.5 * (hx + rx) as f64 + 0.5;
            let sy = 0.5 * (hy + ry) as f64 + 0.5;
            if hx < 0 || hx >= layout.nx() as isize {
                let l = layout.ny() as f64;
                let s = sy.clamp(0.0, l);
                let un = 4.0 * peak * s * (l - s) / (l * l);
                [if hx < 0 { un } else { -un }, 0.0]
            } else {
                let l = layout.nx() as f64;
                let s = sx.clamp(0.0, l);
                let un = 4.0 * peak * s * (l - s) / (l * l);
                [0.0, if hy < 0 { un } else { -un }]
            }
        }
    }
}

/// One component of the equilibrium, f_i^eq(ρ, u).
#[inline(always)]
fn equilibrium_i<T: Real>(i: usize, rho: T, ux: T, uy: T) -> T {
    let eu = T::from_f64(E[i][0] as f64) * ux + T::from_f64(E[i][1] as f64) * uy;
    let usq = ux * ux + uy * uy;
    T::from_f64(W[i]) * rho * (T::ONE + T::from_f64(3.0) * eu + T::from_f64(4.5) * eu * eu - T::from_f64(1.5) * usq)
}

#[inline(always)]
fn density_at<T: Real>(f: &[T], layout: &Layout, node: usize) -> T {
    let mut rho = T::ZERO;
    for i in 0..Q {
        rho += f[layout.at(i, node)];
    }
    rho
}

#[inline(always)]
fn velocity_at<T: Real>(f: &[T], layout: &Layout, node: usize, force: (T, T)) -> (T, T) {
    let mut g = [T::ZERO; Q];
    for (i, gi) in g.iter_mut().enumerate() {
        *gi = f[layout.at(i, node)];
    }
    let (rho, jx, jy) = crate::lattice::moments(&g);
    // Stored populations are post-collision: j* = j + F, so u = (j* − F/2)/ρ.
    let h = T::from_f64(0.5);
    ((jx - h * force.0) / rho, (jy - h * force.1) / rho)
}

/// Non-equilibrium extrapolation into direction `i` from the first and second interior nodes:
/// f_i^eq(ρ_w, 2u(n₁) − u(n₂)) + f*_i(n₁) − f_i^eq(ρ(n₁), u(n₁)), with ρ_w = `wall_density(ρ(n₁))`.
#[inline(always)]
fn extrapolated<T: Real>(
    f: &[T],
    layout: &Layout,
    node: usize,
    next: usize,
    i: usize,
    force: (T, T),
    wall_density: impl Fn(T) -> T,
) -> T {
    let c2 = T::from_f64(2.0);
    let rho = density_at(f, layout, node);
    let (ux, uy) = velocity_at(f, layout, node, force);
    let (vx, vy) = velocity_at(f, layout, next, force);
    let (bx, by) = (c2 * ux - vx, c2 * uy - vy);
    equilibrium_i(i, wall_density(rho), bx, by) + f[layout.at(i, node)] - equilibrium_i(i, rho, ux, uy)
}

/// Fills the source buffer for every link. `inflow_scale` multiplies velocity inlets (ramps);
/// `force` is the body force, needed to recover velocities from post-collision populations.
pub fn apply_links<T: Real>(f: &mut [T], layout: &Layout, links: &[Link<T>], inflow_scale: T, force: (T, T)) {
    let shift = outflow_shift(f, layout, &OutflowNodes::new(links));
    apply_rules(f, layout, links, inflow_scale, force, shift);
}

/// The distinct first interior nodes of the `Outflow` links of each side, with the side's
/// target density.
#[derive(Clone, Debug, Default)]
pub struct OutflowNodes<T> {
    sides: Vec<(u8, T, Vec<usize>)>,
}

impl<T: Real> OutflowNodes<T> {
    /// Heap bytes of the node lists.
    pub fn heap_bytes(&self) -> usize {
        use crate::memory::vec_bytes;
        vec_bytes(&self.sides) + self.sides.iter().map(|s| vec_bytes(&s.2)).sum::<usize>()
    }

    pub fn new(links: &[Link<T>]) -> Self {
        let mut sides: Vec<(u8, T, Vec<usize>)> = Vec::new();
        for l in links {
            if let LinkRule::Outflow { node, side, density, .. } = l.rule {
                match sides.iter_mut().find(|s| s.0 == side) {
                    Some(s) => s.2.push(node),
                    None => sides.push((side, density, vec![node])),
                }
            }
        }
        for s in &mut sides {
            s.2.sort_unstable();
            s.2.dedup();
        }
        Self { sides }
    }
}

/// Per side (indexed as in [`LinkRule::Outflow`]), the mean of ρ − density over its outflow
/// nodes. Deviations, not densities, are averaged: a fluid at its target density gives exactly
/// zero, and f32 keeps its digits. Links write only halo and solid nodes, so the shift is the
/// same before and after the links are filled.
pub fn outflow_shift<T: Real>(f: &[T], layout: &Layout, nodes: &OutflowNodes<T>) -> [T; 4] {
    let mut shift = [T::ZERO; 4];
    for (side, density, list) in &nodes.sides {
        let sum = list.iter().fold(T::ZERO, |acc, &n| acc + (density_at(f, layout, n) - *density));
        shift[*side as usize] = sum / T::from_f64(list.len().max(1) as f64);
    }
    shift
}

/// [`apply_links`] with the outflow sides' density shifts given ([`outflow_shift`]).
pub(crate) fn apply_rules<T: Real>(
    f: &mut [T],
    layout: &Layout,
    links: &[Link<T>],
    inflow_scale: T,
    force: (T, T),
    outflow_shift: [T; 4],
) {
    for link in links {
        let v = match link.rule {
            LinkRule::Copy { from } | LinkRule::BounceBack { from } => f[from],
            LinkRule::MovingWall { from, receiver, term } => f[from] + density_at(f, layout, receiver) * term,
            LinkRule::Inflow { from, receiver, term } => {
                f[from] + density_at(f, layout, receiver) * term * inflow_scale
            }
            LinkRule::Interpolated { from, weight } => {
                weight[0] * f[from[0]] + weight[1] * f[from[1]] + weight[2] * f[from[2]]
            }
            LinkRule::Pressure { node, next, dir, density } => {
                extrapolated(f, layout, node, next, dir as usize, force, |_| density)
            }
            LinkRule::Outflow { node, next, dir, side, .. } => {
                extrapolated(f, layout, node, next, dir as usize, force, |rho| rho - outflow_shift[side as usize])
            }
        };
        f[link.to] = v;
    }
}
