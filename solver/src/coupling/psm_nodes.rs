//! The PSM collision of the covered nodes, the inner loop of [`super::psm`]'s overlay.
//!
//! A node covered by one disc whose row neighbours are covered by one disc too (the interior
//! of every disc and most of its rim) is collided in a [`Pack`] of `W` consecutive nodes, lane
//! by lane the same operations as the node-by-node rule, so both give the same bits; nodes
//! shared by several discs, and the ends of rows, go one by one. Everything is in lattice units.

use super::options::SolidCollision;
use super::psm::{weighting, PsmParams, SolidDisc};
use super::solid_map::CoveredCell;
use crate::fluid::band_rows::Pulled;
use crate::fluid::collision::velocity_momentum;
use crate::fluid::lanes::{self, moments_stored, Lanes, Pack};
#[cfg(target_arch = "x86_64")]
use crate::fluid::stream_collide::Isa;
use crate::fluid::BandRows;
use crate::lattice::{OPP, Q, W as WEIGHTS};
use crate::real::Real;

/// The equilibrium f_i^eq(ρ, u) with the roundings of [`crate::lattice::equilibrium`]:
/// w_i ρ (((1 + 3 e·u) + 4.5 (e·u)²) − 1.5 u²) for finite u, one opposite pair at a time. The
/// products by the zero and unit components of e_i change nothing but a zero's sign (which
/// 1 + 3 e·u absorbs), and e_ī·u = −e_i·u exactly, so both members share 3 e·u and 4.5 (e·u)².
#[inline(always)]
fn equilibrium<V: Lanes<f64>>(rho: V, ux: V, uy: V) -> [V; Q] {
    let c = V::splat;
    let usq = c(1.5) * (ux * ux + uy * uy);
    let (axis, diagonal) = (c(WEIGHTS[1]) * rho, c(WEIGHTS[5]) * rho);
    let mut feq = [c(WEIGHTS[0]) * rho * (c(1.0) - usq); Q];
    lanes::each_pair!((k, i, j) => {
        let (eu, wr) = match k {
            0 => (ux, axis),
            1 => (uy, axis),
            2 => (ux + uy, diagonal),
            _ => (uy - ux, diagonal),
        };
        let (s, t) = (c(3.0) * eu, c(4.5) * eu * eu);
        feq[i] = wr * (c(1.0) + s + t - usq);
        feq[j] = wr * (c(1.0) - s + t - usq);
    });
    feq
}

/// Density and velocity of pulled populations, as the bulk kernel computes them.
#[inline(always)]
fn macroscopic<T: Real, V: Lanes<T>>(f: &[V; Q], force: Option<(T, T)>) -> (V, V, V) {
    let (rho, jx, jy) = moments_stored::<T, V, false>(f);
    let ([ux, uy], _) = match force {
        None => velocity_momentum::<T, V, false>(rho, jx, jy, T::ZERO, T::ZERO),
        Some((fx, fy)) => velocity_momentum::<T, V, true>(rho, jx, jy, fx, fy),
    };
    (rho, ux, uy)
}

/// The solid collision Ω^s from the pulled populations `ff`, the fluid equilibrium `feq`, the
/// solid one `feq_s` and the kernel's collision `cc` (see [`super::psm`]).
#[inline(always)]
fn solid_collision<V: Lanes<f64>>(
    kind: SolidCollision,
    ff: &[V; Q],
    feq: &[V; Q],
    feq_s: &[V; Q],
    cc: &[V; Q],
) -> [V; Q] {
    let mut o = *ff;
    match kind {
        SolidCollision::Sc1 => lanes::each_population!(i => o[i] = (ff[OPP[i]] - feq[OPP[i]]) - (ff[i] - feq_s[i])),
        SolidCollision::Sc2 => lanes::each_population!(i => o[i] = feq_s[i] - ff[i] + (cc[i] - feq[i])),
        SolidCollision::Sc3 => {
            lanes::each_population!(i => o[i] = (ff[OPP[i]] - feq_s[OPP[i]]) - (ff[i] - feq_s[i]))
        }
    }
    o
}

/// Adds one disc's share B (Ω^s − Ω^f) to `out` and returns Σ_i Ω_i^s e_i.
#[inline(always)]
fn add_share<V: Lanes<f64>>(out: &mut [V; Q], b: V, omega_s: &[V; Q], cc: &[V; Q], ff: &[V; Q]) -> (V, V) {
    lanes::each_population!(i => out[i] = out[i] + b * (omega_s[i] - (cc[i] - ff[i])));
    // Σ Ω_i e_i in population order from +0 without the zero terms, which leave a sum's bits
    // alone once it starts from +0 (x + ±0 = x, and +0 + ±0 = +0).
    let (o, zero) = (omega_s, V::splat(0.0));
    let mx = zero + o[1] - o[3] + o[5] - o[6] - o[7] + o[8];
    let my = zero + o[2] - o[4] + o[5] + o[6] - o[7] - o[8];
    (mx, my)
}

#[inline(always)]
fn widen<T: Real, const W: usize>(v: Pack<T, W>) -> Pack<f64, W> {
    let mut w = [0.0; W];
    for (w, x) in w.iter_mut().zip(v.0) {
        *w = x.to_f64();
    }
    Pack(w)
}

/// One overlay pass: the node collision and what it reads and writes.
pub(super) struct Runs<'a, T> {
    pub(super) node: NodeCollision,
    pub(super) groups: &'a [usize],
    pub(super) cells: &'a [CoveredCell],
    pub(super) discs: &'a [SolidDisc],
    /// What the rows pulled from the source.
    pub(super) src: &'a Pulled<'a, T>,
    /// The rows of the destination being rewritten: the kernel's collision in, the PSM
    /// collision out.
    pub(super) dst: &'a BandRows<'a, T>,
    pub(super) force: Option<(T, T)>,
}

impl<T: Real> Runs<'_, T> {
    /// Collides the nodes of runs `range` (whose cells' load parts are `parts`), through the
    /// widest build of the same code the CPU has: the arithmetic is the same (Rust never fuses
    /// a product and a sum), in wider registers.
    pub(super) fn run(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        #[cfg(target_arch = "x86_64")]
        {
            if Isa::Avx512.available() {
                // SAFETY: the CPU has the features the function is compiled for.
                return unsafe { self.run_avx512(range, parts) };
            }
            if Isa::Avx2.available() {
                // SAFETY: as above.
                return unsafe { self.run_avx2(range, parts) };
            }
        }
        self.run_generic::<true>(range, parts)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn run_avx2(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        self.run_generic::<true>(range, parts)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) unsafe fn run_avx512(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        self.run_generic::<true>(range, parts)
    }

    /// The pass, with packs of nodes where `PACKED` (node by node otherwise: the reference the
    /// tests compare the packs with).
    #[inline(always)]
    pub(super) fn run_generic<const PACKED: bool>(&self, range: std::ops::Range<usize>, parts: &mut [[f64; 4]]) {
        // A map that covers no node has no group bounds at all.
        if range.is_empty() {
            return;
        }
        let base = self.groups[range.start];
        let mut k = range.start;
        while k < range.end {
            if PACKED && self.pack::<8>(k, range.end, base, parts) {
                k += 8;
            } else if PACKED && self.pack::<4>(k, range.end, base, parts) {
                k += 4;
            } else if PACKED && self.pack::<2>(k, range.end, base, parts) {
                k += 2;
            } else if PACKED && self.pack::<1>(k, range.end, base, parts) {
                k += 1;
            } else {
                self.single(k, base, parts);
                k += 1;
            }
        }
    }

    /// Collides the node of run `k` alone.
    #[inline(always)]
    fn single(&self, k: usize, base: usize, parts: &mut [[f64; 4]]) {
        let (a, b) = (self.groups[k], self.groups[k + 1]);
        let node = self.cells[a].node;
        let fluid: [T; Q] = std::array::from_fn(|i| self.dst.read::<1>(i, node)[0]);
        let p = &mut parts[a - base..b - base];
        let out = self.node.collide(&self.cells[a..b], self.discs, self.src, fluid, self.force, p);
        for (i, v) in out.into_iter().enumerate() {
            self.dst.write::<1>(i, node, [T::from_f64(v)]);
        }
    }

    /// Collides runs `k .. k + W` as one pack if each has one cell and their nodes follow one
    /// another, and every B is non-zero; false (nothing done) otherwise.
    #[inline(always)]
    fn pack<const W: usize>(&self, k: usize, end: usize, base: usize, parts: &mut [[f64; 4]]) -> bool {
        if k + W > end || self.groups[k + W] - self.groups[k] != W {
            return false;
        }
        let a = self.groups[k];
        let cells: &[CoveredCell; W] = self.cells[a..a + W].try_into().expect("W cells");
        let node = cells[0].node;
        if (1..W).any(|j| cells[j].node != node + j) {
            return false;
        }
        let mut b = [0.0; W];
        for (b, g) in b.iter_mut().zip(cells) {
            *b = self.node.share(std::slice::from_ref(g), 0);
        }
        if b.contains(&0.0) {
            return false;
        }
        let mut fluid = [Pack([T::ZERO; W]); Q];
        lanes::each_population!(i => fluid[i] = Pack(self.dst.read::<W>(i, node)));
        let out = self.node.collide_pack(cells, Pack(b), self.discs, self.src, fluid, self.force, {
            &mut parts[a - base..a - base + W]
        });
        for (i, v) in out.into_iter().enumerate() {
            self.dst.write::<W>(i, node, v.0.map(T::from_f64));
        }
        true
    }
}

/// What the overlay's collision of one node needs besides its cells.
pub(super) struct NodeCollision {
    pub(super) tau: f64,
    pub(super) params: PsmParams,
    /// B of a node wholly inside one disc (ε = 1), the share of most covered nodes.
    whole: f64,
}

impl NodeCollision {
    /// The collision for operator `op`.
    pub(super) fn new<T: Real>(op: &crate::fluid::CollisionOperator<T>, params: PsmParams) -> Self {
        let tau = super::psm::relaxation_time(op);
        Self { tau, params, whole: weighting(params.weighting, 1.0, tau) }
    }

    /// B of cell `k` of the node's `group` (one cell per disc covering it): B of the summed
    /// fraction (scaled down to 1 if it exceeds it), shared in proportion to each ε_k.
    #[inline(always)]
    fn share(&self, group: &[CoveredCell], k: usize) -> f64 {
        // One disc with ε = 1: the sum is 1, the scale 1 and b_total · 1 / 1 = b_total, bitwise.
        if let [g] = group {
            if g.fraction == 1.0 {
                return self.whole;
            }
        }
        let sum: f64 = group.iter().map(|g| g.fraction).sum();
        let scale = if sum > 1.0 { 1.0 / sum } else { 1.0 };
        let b_total = weighting(self.params.weighting, (sum * scale).min(1.0), self.tau);
        if sum > 0.0 {
            b_total * group[k].fraction / sum
        } else {
            0.0
        }
    }

    /// Population `i` pulled into the `W` nodes from `node` on.
    #[inline(always)]
    fn pull<T: Real, const W: usize>(&self, src: &Pulled<'_, T>, i: usize, node: usize) -> Pack<T, W> {
        Pack(src.pull::<W>(i, node))
    }

    /// The new populations of the node of `group` (its cells, one per disc covering it) from
    /// `fluid`, the kernel's collision of the node, and each cell's (B, F_x, F_y, T) on its
    /// disc into `parts`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn collide<T: Real>(
        &self,
        group: &[CoveredCell],
        discs: &[SolidDisc],
        src: &Pulled<'_, T>,
        fluid: [T; Q],
        force: Option<(T, T)>,
        parts: &mut [[f64; 4]],
    ) -> [f64; Q] {
        let node = group[0].node;
        let f: [T; Q] = std::array::from_fn(|i| self.pull::<T, 1>(src, i, node).0[0]);
        let (rho, ux, uy) = macroscopic::<T, T>(&f, force);
        let (rho, ux, uy) = (rho.to_f64(), ux.to_f64(), uy.to_f64());
        let ff: [f64; Q] = std::array::from_fn(|i| f[i].to_f64());
        let cc: [f64; Q] = std::array::from_fn(|i| fluid[i].to_f64());
        let feq = equilibrium(rho, ux, uy);
        let mut out = cc;
        for (k, (g, part)) in group.iter().zip(parts.iter_mut()).enumerate() {
            let b = self.share(group, k);
            if b == 0.0 {
                *part = [0.0; 4];
                continue;
            }
            let us = discs[g.disc].velocity_at_offset(g.offset);
            let feq_s = equilibrium(rho, us[0], us[1]);
            let omega_s = solid_collision(self.params.solid_collision, &ff, &feq, &feq_s, &cc);
            let (mx, my) = add_share(&mut out, b, &omega_s, &cc, &ff);
            let (fx, fy) = (-b * mx, -b * my);
            *part = [b, fx, fy, g.offset[0] * fy - g.offset[1] * fx];
        }
        out
    }

    /// [`collide`](Self::collide) of `W` consecutive nodes with one cell each, whose shares B
    /// are `b`, lane by lane.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn collide_pack<T: Real, const W: usize>(
        &self,
        cells: &[CoveredCell; W],
        b: Pack<f64, W>,
        discs: &[SolidDisc],
        src: &Pulled<'_, T>,
        fluid: [Pack<T, W>; Q],
        force: Option<(T, T)>,
        parts: &mut [[f64; 4]],
    ) -> [Pack<f64, W>; Q] {
        let node = cells[0].node;
        let mut f = [Pack([T::ZERO; W]); Q];
        lanes::each_population!(i => f[i] = self.pull::<T, W>(src, i, node));
        let (rho, ux, uy) = macroscopic::<T, Pack<T, W>>(&f, force);
        let (rho, ux, uy) = (widen(rho), widen(ux), widen(uy));
        let (mut ff, mut cc) = ([Pack([0.0; W]); Q], [Pack([0.0; W]); Q]);
        lanes::each_population!(i => (ff[i], cc[i]) = (widen(f[i]), widen(fluid[i])));
        let feq = equilibrium(rho, ux, uy);
        let (mut usx, mut usy) = (Pack([0.0; W]), Pack([0.0; W]));
        for (j, g) in cells.iter().enumerate() {
            [usx.0[j], usy.0[j]] = discs[g.disc].velocity_at_offset(g.offset);
        }
        let feq_s = equilibrium(rho, usx, usy);
        let omega_s = solid_collision(self.params.solid_collision, &ff, &feq, &feq_s, &cc);
        let mut out = cc;
        let (mx, my) = add_share(&mut out, b, &omega_s, &cc, &ff);
        let (fx, fy) = (-b * mx, -b * my);
        for (j, (g, part)) in cells.iter().zip(parts.iter_mut()).enumerate() {
            *part = [b.0[j], fx.0[j], fy.0[j], g.offset[0] * fy.0[j] - g.offset[1] * fx.0[j]];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::solid_map::SolidMap;
    use crate::fluid::CollisionOperator;
    use crate::fluid::Layout;

    #[derive(Clone, Copy, Debug)]
    enum Path {
        NodeByNode,
        Packed,
        #[cfg(target_arch = "x86_64")]
        Avx2,
        #[cfg(target_arch = "x86_64")]
        Avx512,
    }

    /// The overlay of `discs` on a 40 × 30 lattice through `path`: the new populations and the
    /// load parts.
    fn overlay<T: Real>(
        path: Path,
        discs: &[SolidDisc],
        op: &CollisionOperator<T>,
        params: PsmParams,
        force: Option<(T, T)>,
    ) -> (Vec<T>, Vec<[f64; 4]>) {
        let layout = Layout::new(40, 30);
        let map = SolidMap::build(discs, &layout, [false, false], None);
        let src: Vec<T> = (0..layout.len()).map(|k| T::from_f64(0.11 + 0.01 * (k as f64 * 0.618).sin())).collect();
        let mut dst: Vec<T> = (0..layout.len()).map(|k| T::from_f64(0.11 + 0.01 * (k as f64 * 0.377).cos())).collect();
        let mut parts = vec![[0.0; 4]; map.cells().len()];
        let rows = BandRows::whole(&mut dst, &layout);
        let pulled = Pulled::whole(&src, &layout);
        let job = Runs {
            node: NodeCollision::new(op, params),
            groups: map.groups(),
            cells: map.cells(),
            discs,
            src: &pulled,
            dst: &rows,
            force,
        };
        let nodes = map.groups().len() - 1;
        match path {
            Path::NodeByNode => job.run_generic::<false>(0..nodes, &mut parts),
            Path::Packed => job.run_generic::<true>(0..nodes, &mut parts),
            // SAFETY: the caller detected the features.
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => unsafe { job.run_avx2(0..nodes, &mut parts) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Path::Avx512 => unsafe { job.run_avx512(0..nodes, &mut parts) },
        }
        assert!(parts.iter().any(|p| p[0] > 0.0), "the map covers no cell");
        (dst, parts)
    }

    fn paths() -> Vec<Path> {
        #[allow(unused_mut)]
        let mut p = vec![Path::Packed];
        #[cfg(target_arch = "x86_64")]
        {
            if Isa::Avx2.available() {
                p.push(Path::Avx2);
            }
            if Isa::Avx512.available() {
                p.push(Path::Avx512);
            }
        }
        p
    }

    /// Every pass (packs of nodes, each instruction-set build) gives the bits of the node-by-node
    /// rule, with one disc per node (the map in disc order) and with two discs sharing nodes
    /// (ordered by node), for each solid collision, with and without a body force, f64 and f32.
    fn every_path_is_bitwise_node_by_node<T: Real>() {
        let apart = [
            SolidDisc { center: [10.3, 12.6], radius: 6.2, velocity: [0.01, -0.02], angular_velocity: 1e-3 },
            SolidDisc { center: [29.1, 17.9], radius: 5.1, velocity: [-0.003, 0.004], angular_velocity: -2e-3 },
        ];
        let mut sharing = apart;
        sharing[0].center[0] = 14.3;
        sharing[1].center[0] = 22.1;
        let ops: [CollisionOperator<T>; 2] =
            [CollisionOperator::Bgk(crate::fluid::Bgk::new(0.53)), CollisionOperator::Kbc(crate::fluid::Kbc::new(0.7))];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for discs in [&apart, &sharing] {
            for (op, force) in ops.iter().zip([None, Some((T::from_f64(1e-5), T::from_f64(-3e-5)))]) {
                for collision in [SolidCollision::Sc1, SolidCollision::Sc2, SolidCollision::Sc3] {
                    let params = PsmParams { solid_collision: collision, ..PsmParams::default() };
                    let (a, pa) = overlay(Path::NodeByNode, discs, op, params, force);
                    let a: Vec<f64> = a.iter().map(|x| x.to_f64()).collect();
                    for path in paths() {
                        let (b, pb) = overlay(path, discs, op, params, force);
                        let b: Vec<f64> = b.iter().map(|x| x.to_f64()).collect();
                        let what = format!("{} {collision:?} {path:?}", op.name());
                        assert!(bits(&a) == bits(&b), "{what}: populations differ");
                        assert!(bits(pa.as_flattened()) == bits(pb.as_flattened()), "{what}: loads differ");
                    }
                }
            }
        }
    }

    /// The pairwise equilibrium and the momentum of Ω^s have the bits of the textbook sums, for
    /// velocities of every sign including signed zeros.
    #[test]
    fn the_overlay_equilibrium_and_momentum_round_as_the_textbook_sums() {
        let mut us = vec![(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (0.1, -0.0), (-0.0, 0.07)];
        for k in 0..2000 {
            let t = k as f64 * 0.618034;
            us.push((0.2 * (3.1 * t).sin(), 0.2 * (1.7 * t).cos() * (0.3 * t).sin()));
        }
        for (ux, uy) in us {
            let rho = 1.0 + 0.01 * (ux * 7.0).sin();
            let a = equilibrium::<f64>(rho, ux, uy);
            let b = crate::lattice::equilibrium::<f64>(rho, ux, uy);
            assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "{ux:?} {uy:?}");
            let omega: [f64; Q] = std::array::from_fn(|i| a[i] - b[OPP[i]] * 0.9 + 1e-3 * i as f64);
            let (zero, mut out) = ([0.0; Q], [0.0; Q]);
            let (mx, my) = add_share(&mut out, 0.5, &omega, &zero, &zero);
            let (sx, sy) = (0..Q).fold((0.0, 0.0), |(x, y), i| {
                (x + omega[i] * crate::lattice::E[i][0] as f64, y + omega[i] * crate::lattice::E[i][1] as f64)
            });
            assert!(mx.to_bits() == sx.to_bits() && my.to_bits() == sy.to_bits(), "{ux:?} {uy:?}");
        }
        // Every pattern of signed zeros: the textbook sums start from +0 and stay +0.
        for pattern in 0..1u32 << Q {
            let omega: [f64; Q] = std::array::from_fn(|i| if pattern >> i & 1 == 1 { -0.0 } else { 0.0 });
            let (zero, mut out) = ([0.0; Q], [0.0; Q]);
            let (mx, my) = add_share(&mut out, 0.5, &omega, &zero, &zero);
            assert!(mx.to_bits() == 0.0f64.to_bits() && my.to_bits() == 0.0f64.to_bits(), "{pattern:b}");
        }
    }

    #[test]
    fn every_path_is_bitwise_node_by_node_f64() {
        every_path_is_bitwise_node_by_node::<f64>();
    }

    #[test]
    fn every_path_is_bitwise_node_by_node_f32() {
        every_path_is_bitwise_node_by_node::<f32>();
    }
}
