//! Collision operators: BGK, TRT (two relaxation times) and MRT (Lallemand & Luo 2000), each
//! with Guo forcing compiled in or out by a const parameter.
//!
//! Each is written once over [`Lanes`]: on one node (`T`) for [`Collide::collide`] and on a
//! vector register of nodes ([`Pack`]) for [`Collide::collide_block`], the bulk kernel's call.
//! Both evaluate the same roundings, so every kernel path gives bitwise the same populations.

pub use super::bgk::Bgk;
use super::even_odd::{EquilibriumParts, SourceParts};
use super::kbc::Kbc;
use super::lanes::{self, each_pair, Lanes, Pack};
use crate::lattice::Q;
use crate::real::Real;

/// One node's collision, applied to post-streaming populations in place.
pub trait Collide<T: Real>: Sync + Send {
    /// Relaxes `f` towards equilibrium (with the body force `(fx, fy)` when `FORCED`) and
    /// returns the node's (ρ, u_x, u_y), u including the Guo half-force shift (lattice units).
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T);

    /// [`Collide::collide`] on populations in the stored form: as they are, or zero-centred
    /// (f_i − w_i) when `CENTRED`. This default adds the weights back, collides and takes them
    /// off again (KBC's path, which keeps its own arithmetic); BGK, TRT and MRT compute the
    /// moments and the equilibrium in the centred form itself.
    #[inline(always)]
    fn collide_stored<const FORCED: bool, const CENTRED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        if !CENTRED {
            return self.collide::<FORCED>(f, fx, fy);
        }
        let w = crate::lattice::W.map(T::from_f64);
        let mut g: [T; Q] = std::array::from_fn(|i| f[i] + w[i]);
        let r = self.collide::<FORCED>(&mut g, fx, fy);
        for i in 0..Q {
            f[i] = g[i] - w[i];
        }
        r
    }

    /// [`Collide::collide_stored`] on `W` nodes at once (`f[i].0[k]`: population i of node k);
    /// returns their ρ and |u|² (lattice units) for the divergence test. This default goes
    /// node by node; BGK, TRT and MRT run lane-parallel (one vector operation per step).
    #[inline(always)]
    fn collide_block<const W: usize, const FORCED: bool, const CENTRED: bool>(
        &self,
        f: &mut [Pack<T, W>; Q],
        fx: T,
        fy: T,
    ) -> (Pack<T, W>, Pack<T, W>) {
        let (mut rho, mut u2) = (Pack([T::ZERO; W]), Pack([T::ZERO; W]));
        for k in 0..W {
            let mut g = [T::ZERO; Q];
            for i in 0..Q {
                g[i] = f[i].0[k];
            }
            let (r, ux, uy) = self.collide_stored::<FORCED, CENTRED>(&mut g, fx, fy);
            for i in 0..Q {
                f[i].0[k] = g[i];
            }
            rho.0[k] = r;
            u2.0[k] = ux * ux + uy * uy;
        }
        (rho, u2)
    }
}

/// Implements [`Collide`] through the operator's lane-generic `relax`.
macro_rules! collide_by_relax {
    ($op:ident) => {
        impl<T: Real> Collide<T> for $op<T> {
            #[inline(always)]
            fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
                self.relax::<T, FORCED, false>(f, fx, fy)
            }

            #[inline(always)]
            fn collide_stored<const FORCED: bool, const CENTRED: bool>(
                &self,
                f: &mut [T; Q],
                fx: T,
                fy: T,
            ) -> (T, T, T) {
                self.relax::<T, FORCED, CENTRED>(f, fx, fy)
            }

            #[inline(always)]
            fn collide_block<const W: usize, const FORCED: bool, const CENTRED: bool>(
                &self,
                f: &mut [Pack<T, W>; Q],
                fx: T,
                fy: T,
            ) -> (Pack<T, W>, Pack<T, W>) {
                let (rho, ux, uy) = self.relax::<Pack<T, W>, FORCED, CENTRED>(f, fx, fy);
                (rho, ux * ux + uy * uy)
            }
        }
    };
}

pub(super) use collide_by_relax;

/// (ρ, ρ − 1) from the zeroth moment of the stored populations: Σf_i = ρ as stored, or
/// Σ(f_i − w_i) = ρ − 1 when `CENTRED` (the second value is read only then).
#[inline(always)]
pub(super) fn density<T: Real, V: Lanes<T>, const CENTRED: bool>(m0: V) -> (V, V) {
    if CENTRED {
        (V::splat(T::ONE) + m0, m0)
    } else {
        (m0, m0)
    }
}

/// u and the momentum ρu = Σf_i e_i (+ F/2 when forced) it is divided from.
#[inline(always)]
pub(crate) fn velocity_momentum<T: Real, V: Lanes<T>, const FORCED: bool>(
    rho: V,
    jx: V,
    jy: V,
    fx: T,
    fy: T,
) -> ([V; 2], [V; 2]) {
    let inv = V::splat(T::ONE) / rho;
    let (jx, jy) = if FORCED {
        let h = T::from_f64(0.5);
        (jx + V::splat(h * fx), jy + V::splat(h * fy))
    } else {
        (jx, jy)
    };
    ([jx * inv, jy * inv], [jx, jy])
}

/// Λ of a scene that pins none: 3/16 (walls halfway for Poiseuille flow).
pub const DEFAULT_MAGIC: f64 = 3.0 / 16.0;

/// With no Λ given, the odd relaxation time (TRT's τ⁻, MRT's τ_q = 1/s_q) keeps τ⁻ − ½ at most
/// `ratio` times τ − ½: a fixed Λ sends τ⁻ to infinity (the odd rates to 0) as τ → ½, which
/// made TRT and MRT less stable than BGK there. Measured with `lbdem study stability` (64² shear
/// layer, cylinder at 10 cells per D, at BGK's limits): TRT with ω⁻ = 1 or 1.5 fixed lost to BGK
/// at u ≥ 0.05, ω⁻ above ω⁺ diverged at u = 0.3, ratio 4 passed the shear layer but not the
/// cylinder at u = 0.1 and 0.2, so TRT's ratio is 1 (ω⁻ = ω⁺, BGK's rates, below τ = 0.933);
/// MRT (with s_e, s_ε damping the even ghosts) contained BGK on both maps with ratio 4.
pub const TRT_ODD_RATIO: f64 = 1.0;
/// MRT's ratio, see [`TRT_ODD_RATIO`].
pub const MRT_ODD_RATIO: f64 = 4.0;

/// The magic parameter used at relaxation time `tau` when a scene gives none:
/// Λ = min(3/16, ratio (τ − ½)²), i.e. τ⁻ − ½ = min(Λ/(τ − ½), ratio (τ − ½)); 3/16 for
/// τ − ½ ≥ √(3/(16 ratio)) (0.433 for TRT's ratio 1, 0.2165 for MRT's 4).
pub fn default_magic(tau: f64, ratio: f64) -> f64 {
    let t = tau - 0.5;
    DEFAULT_MAGIC.min(ratio * t * t)
}

/// Two relaxation times: ω⁺ = 1/τ⁺ sets the viscosity, ω⁻ follows from the magic parameter
/// Λ = (τ⁺ − ½)(τ⁻ − ½). Λ = 3/16 puts halfway bounce-back walls exactly halfway for
/// Poiseuille flow; Λ = 1/4 is the usual stability choice.
#[derive(Clone, Copy, Debug)]
pub struct Trt<T> {
    pub omega_plus: T,
    pub omega_minus: T,
}

impl<T: Real> Trt<T> {
    pub fn new(tau: f64, magic: f64) -> Self {
        let tau_minus = 0.5 + magic / (tau - 0.5);
        Self { omega_plus: T::from_f64(1.0 / tau), omega_minus: T::from_f64(1.0 / tau_minus) }
    }

    /// f_i ← f_i − ω⁺ (p_i − p_i^eq) − ω⁻ (m_i − m_i^eq) + the source's parts, p and m the
    /// even and odd parts (f_i ± f_ī)/2, pair by pair.
    #[inline(always)]
    fn relax<V: Lanes<T>, const FORCED: bool, const CENTRED: bool>(&self, f: &mut [V; Q], fx: T, fy: T) -> (V, V, V) {
        let (m0, jx, jy) = lanes::moments_stored::<T, V, CENTRED>(f);
        let (rho, drho) = density::<T, V, CENTRED>(m0);
        let ([ux, uy], mom) = velocity_momentum::<T, V, FORCED>(rho, jx, jy, fx, fy);
        // Twice the parts against the sums f_i ± f_ī, relaxed at half the rates: bitwise the
        // halves relaxed at the rates (powers of two scale exactly, for normal values), one
        // product fewer for each.
        let eq = EquilibriumParts::<T, V, CENTRED>::new([rho, drho], mom, [ux, uy], 2.0);
        let h = T::from_f64(0.5);
        let c = [T::ONE - h * self.omega_plus, T::ONE - h * self.omega_minus];
        let src = FORCED.then(|| SourceParts::<T, V>::new(c, ux, uy, fx, fy));
        let (hp, hm) = (V::splat(h * self.omega_plus), V::splat(h * self.omega_minus));
        f[0] = f[0] + hp * (eq.rest() - (f[0] + f[0]));
        if let Some(s) = &src {
            f[0] = f[0] + s.rest();
        }
        each_pair!((k, i, j) => {
            let (even, odd) = eq.parts(k);
            let mut de = hp * (even - (f[i] + f[j]));
            // odd + (f_ī − f_i), not odd − (f_i − f_ī) (the same number): sharing the centred
            // moments' f_i − f_ī let LLVM's SLP vectoriser blend lanes of different packs.
            let mut dm = hm * (odd + (f[j] - f[i]));
            if let Some(s) = &src {
                let (se, so) = s.parts(k);
                de = de + se;
                dm = dm + so;
            }
            f[i] = f[i] + (de + dm);
            f[j] = f[j] + (de - dm);
        });
        (rho, ux, uy)
    }
}

collide_by_relax!(Trt);

/// Multiple relaxation times in Lallemand & Luo's (2000) moment basis
/// (ρ, e, ε, j_x, q_x, j_y, q_y, p_xx, p_xy). The shear rates are 1/τ; `s_q` follows from the
/// magic parameter as in TRT unless given; `s_e` and `s_eps` set bulk viscosity and stability.
#[derive(Clone, Copy, Debug)]
pub struct Mrt<T> {
    pub s_nu: T,
    pub s_e: T,
    pub s_eps: T,
    pub s_q: T,
}

impl<T: Real> Mrt<T> {
    /// Rates from τ, s_e, s_ε and s_q.
    pub fn new(tau: f64, s_e: f64, s_eps: f64, s_q: f64) -> Self {
        Self { s_nu: T::from_f64(1.0 / tau), s_e: T::from_f64(s_e), s_eps: T::from_f64(s_eps), s_q: T::from_f64(s_q) }
    }

    /// The energy-flux rate s_q that gives the magic parameter Λ with shear rate 1/τ.
    pub fn s_q_from_magic(tau: f64, magic: f64) -> f64 {
        1.0 / (0.5 + magic / (tau - 0.5))
    }
}

impl<T: Real> Mrt<T> {
    #[inline(always)]
    fn relax<V: Lanes<T>, const FORCED: bool, const CENTRED: bool>(&self, f: &mut [V; Q], fx: T, fy: T) -> (V, V, V) {
        let (m0, jx, jy) = lanes::moments_stored::<T, V, CENTRED>(f);
        let (rho, drho) = density::<T, V, CENTRED>(m0);
        let ([ux, uy], [mx, my]) = velocity_momentum::<T, V, FORCED>(rho, jx, jy, fx, fy);
        let c = |x: f64| V::splat(T::from_f64(x));
        let (c2, c3, c4) = (c(2.0), c(3.0), c(4.0));
        let one = c(1.0);
        let h = T::from_f64(0.5);
        let sa = f[1] + f[2] + f[3] + f[4];
        let sd = f[5] + f[6] + f[7] + f[8];
        let e = -c4 * f[0] - sa + c2 * sd;
        let eps = c4 * f[0] - c2 * sa + sd;
        let qx = -c2 * f[1] + c2 * f[3] + f[5] - f[6] - f[7] + f[8];
        let qy = -c2 * f[2] + c2 * f[4] + f[5] + f[6] - f[7] - f[8];
        let pxx = f[1] - f[2] + f[3] - f[4];
        let pxy = f[5] - f[6] + f[7] - f[8];

        let u2 = ux * ux + uy * uy;
        // Centred, e and ε of the weights (−2 and 1) leave the moments: e − e_eq is
        // e_c − (3ρu² − 2δρ) and ε − ε_eq is ε_c − (δρ − 3ρu²).
        let (e_eq, eps_eq) = if CENTRED {
            (c3 * (rho * u2) - c2 * drho, drho - c3 * (rho * u2))
        } else {
            (rho * (c3 * u2 - c2), rho * (one - c3 * u2))
        };
        // Centred, q_eq = −ρu from the momentum itself (see `even_odd::EquilibriumParts`).
        let (qx_eq, qy_eq) = if CENTRED { (-mx, -my) } else { (-rho * ux, -rho * uy) };
        let pxx_eq = rho * (ux * ux - uy * uy);
        let pxy_eq = rho * ux * uy;

        // The moment changes −s_k (m_k − m_k^eq) (+ the source's (1 − s_k/2) S_k) come back to
        // populations through M⁻¹ = Mᵀ D⁻¹, D = diag(9, 36, 36, 6, 12, 6, 12, 4, 4): each rate
        // is divided by its D entry once per step, not each moment per node.
        let k = |s: T, d: f64| V::splat(-s / T::from_f64(d));
        let mut a = k(self.s_e, 36.0) * (e - e_eq);
        let mut b = k(self.s_eps, 36.0) * (eps - eps_eq);
        let mut dx = k(self.s_q, 12.0) * (qx - qx_eq);
        let mut dy = k(self.s_q, 12.0) * (qy - qy_eq);
        let mut p = k(self.s_nu, 4.0) * (pxx - pxx_eq);
        let mut q = k(self.s_nu, 4.0) * (pxy - pxy_eq);
        if FORCED {
            // Moments of the Guo source, each relaxed by (1 − s_k/2); the momentum gains F.
            let uf = ux * V::splat(fx) + uy * V::splat(fy);
            let g = |s: T, m: f64, d: f64| (T::ONE - h * s) * T::from_f64(m / d);
            a = a + V::splat(g(self.s_e, 6.0, 36.0)) * uf;
            b = b - V::splat(g(self.s_eps, 6.0, 36.0)) * uf;
            dx = dx - V::splat(g(self.s_q, 1.0, 12.0) * fx);
            dy = dy - V::splat(g(self.s_q, 1.0, 12.0) * fy);
            p = p + V::splat(g(self.s_nu, 2.0, 4.0)) * (ux * V::splat(fx) - uy * V::splat(fy));
            q = q + V::splat(g(self.s_nu, 1.0, 4.0)) * (ux * V::splat(fy) + uy * V::splat(fx));
        }
        let axis = -a - c2 * b;
        let diag = c2 * a + b;
        f[0] = f[0] + c4 * (b - a);
        if FORCED {
            let cx = V::splat(fx / T::from_f64(6.0));
            let cy = V::splat(fy / T::from_f64(6.0));
            f[1] = f[1] + (axis + cx - c2 * dx + p);
            f[2] = f[2] + (axis + cy - c2 * dy - p);
            f[3] = f[3] + (axis - cx + c2 * dx + p);
            f[4] = f[4] + (axis - cy + c2 * dy - p);
            f[5] = f[5] + (diag + cx + dx + cy + dy + q);
            f[6] = f[6] + (diag - cx - dx + cy + dy - q);
            f[7] = f[7] + (diag - cx - dx - cy - dy + q);
            f[8] = f[8] + (diag + cx + dx - cy - dy - q);
        } else {
            // Without a force the momentum terms are zeros, which leave each sum unchanged.
            f[1] = f[1] + (axis - c2 * dx + p);
            f[2] = f[2] + (axis - c2 * dy - p);
            f[3] = f[3] + (axis + c2 * dx + p);
            f[4] = f[4] + (axis + c2 * dy - p);
            f[5] = f[5] + (diag + dx + dy + q);
            f[6] = f[6] + (diag - dx + dy - q);
            f[7] = f[7] + (diag - dx - dy + q);
            f[8] = f[8] + (diag + dx - dy - q);
        }
        (rho, ux, uy)
    }
}

collide_by_relax!(Mrt);

/// The operator a scene selects, dispatched once per step (never per node).
#[derive(Clone, Copy, Debug)]
pub enum CollisionOperator<T> {
    Bgk(Bgk<T>),
    Trt(Trt<T>),
    Mrt(Mrt<T>),
    /// The entropic operator of Karlin, Bösch & Chikatamarla (2014), see [`super::kbc`].
    Kbc(Kbc<T>),
}

macro_rules! operator_from {
    ($($op:ident => $variant:ident),*) => {$(
        impl<T> From<$op<T>> for CollisionOperator<T> {
            fn from(op: $op<T>) -> Self {
                Self::$variant(op)
            }
        }
    )*};
}

operator_from!(Bgk => Bgk, Trt => Trt, Mrt => Mrt, Kbc => Kbc);

impl<T: Real> CollisionOperator<T> {
    /// Short name ("bgk", "trt", "mrt", "kbc").
    pub fn name(&self) -> &'static str {
        match self {
            Self::Bgk(_) => "bgk",
            Self::Trt(_) => "trt",
            Self::Mrt(_) => "mrt",
            Self::Kbc(_) => "kbc",
        }
    }

    /// The (ρ, u_x, u_y) that [`CollisionOperator::collide_node`] returns for `f`, without
    /// colliding (lattice units, u shifted by F/(2ρ)): every operator starts from the same
    /// moments, so the bits are the same (tested), and a pass over nodes the bulk kernel has
    /// already collided need not collide them again.
    #[inline]
    pub fn macroscopic_node(f: &[T; Q], force: Option<(T, T)>) -> (T, T, T) {
        let (rho, jx, jy) = lanes::moments_stored::<T, T, false>(f);
        let ([ux, uy], _) = match force {
            None => velocity_momentum::<T, T, false>(rho, jx, jy, T::ZERO, T::ZERO),
            Some((fx, fy)) => velocity_momentum::<T, T, true>(rho, jx, jy, fx, fy),
        };
        (rho, ux, uy)
    }

    /// One node's collision through the selected operator (for passes over a few nodes, such
    /// as the partially saturated cells; the bulk kernel is monomorphised instead).
    #[inline]
    pub fn collide_node(&self, f: &mut [T; Q], force: Option<(T, T)>) -> (T, T, T) {
        match (self, force) {
            (Self::Bgk(c), None) => c.collide::<false>(f, T::ZERO, T::ZERO),
            (Self::Bgk(c), Some((fx, fy))) => c.collide::<true>(f, fx, fy),
            (Self::Trt(c), None) => c.collide::<false>(f, T::ZERO, T::ZERO),
            (Self::Trt(c), Some((fx, fy))) => c.collide::<true>(f, fx, fy),
            (Self::Mrt(c), None) => c.collide::<false>(f, T::ZERO, T::ZERO),
            (Self::Mrt(c), Some((fx, fy))) => c.collide::<true>(f, fx, fy),
            (Self::Kbc(c), None) => c.collide::<false>(f, T::ZERO, T::ZERO),
            (Self::Kbc(c), Some((fx, fy))) => c.collide::<true>(f, fx, fy),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::lattice::{equilibrium, moments, E};

    /// A node off equilibrium with every kind of non-equilibrium moment.
    pub(in crate::fluid) fn sample() -> [f64; Q] {
        let mut f = equilibrium(1.02, 0.04, -0.03);
        let perturb = [0.001, -0.002, 0.0015, 0.0007, -0.0011, 0.0003, -0.0004, 0.0002, 0.0001];
        for i in 0..Q {
            f[i] += perturb[i];
        }
        f
    }

    fn max_diff(a: &[f64; Q], b: &[f64; Q]) -> f64 {
        (0..Q).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn trt_with_equal_rates_is_bgk() {
        let tau: f64 = 0.8;
        // Λ = (τ − ½)² makes τ⁻ = τ⁺.
        let trt = Trt::<f64>::new(tau, (tau - 0.5) * (tau - 0.5));
        let bgk = Bgk::<f64>::new(tau);
        for forced in [false, true] {
            let (mut a, mut b) = (sample(), sample());
            if forced {
                trt.collide::<true>(&mut a, 1e-4, -2e-4);
                bgk.collide::<true>(&mut b, 1e-4, -2e-4);
            } else {
                trt.collide::<false>(&mut a, 0.0, 0.0);
                bgk.collide::<false>(&mut b, 0.0, 0.0);
            }
            assert!(max_diff(&a, &b) < 1e-15, "forced={forced}: {}", max_diff(&a, &b));
        }
    }

    #[test]
    fn mrt_with_equal_rates_is_bgk() {
        let tau = 0.7;
        let w = 1.0 / tau;
        let mrt = Mrt::<f64>::new(tau, w, w, w);
        let bgk = Bgk::<f64>::new(tau);
        for forced in [false, true] {
            let (mut a, mut b) = (sample(), sample());
            if forced {
                mrt.collide::<true>(&mut a, 3e-4, 1e-4);
                bgk.collide::<true>(&mut b, 3e-4, 1e-4);
            } else {
                mrt.collide::<false>(&mut a, 0.0, 0.0);
                bgk.collide::<false>(&mut b, 0.0, 0.0);
            }
            assert!(max_diff(&a, &b) < 1e-15, "forced={forced}: {}", max_diff(&a, &b));
        }
    }

    #[test]
    fn every_operator_conserves_mass_and_adds_the_force_to_momentum() {
        let tau = 0.6;
        let ops = [
            CollisionOperator::Bgk(Bgk::<f64>::new(tau)),
            CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
            CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, 3.0 / 16.0))),
            CollisionOperator::Kbc(super::super::kbc::Kbc::new(tau)),
        ];
        for op in ops {
            let f0 = sample();
            let (r0, jx0, jy0) = moments(&f0);
            let mut f = f0;
            op.collide_node(&mut f, Some((2e-4, -1e-4)));
            let (r1, jx1, jy1) = moments(&f);
            assert!((r1 - r0).abs() < 1e-15, "{}", op.name());
            assert!((jx1 - jx0 - 2e-4).abs() < 1e-15, "{}", op.name());
            assert!((jy1 - jy0 + 1e-4).abs() < 1e-15, "{}", op.name());
            let mut g = f0;
            op.collide_node(&mut g, None);
            let (r2, jx2, jy2) = moments(&g);
            assert!((r2 - r0).abs() < 1e-15 && (jx2 - jx0).abs() < 1e-15 && (jy2 - jy0).abs() < 1e-15);
        }
    }

    /// BGK and TRT as textbook formulas over [`crate::lattice::equilibrium`] and
    /// [`crate::fluid::forcing::guo_source`] (the form the operators had before they were
    /// written over lanes).
    fn textbook<T: Real>(f: &mut [T; Q], wp: T, wm: Option<T>, force: Option<(T, T)>) {
        let (rho, jx, jy) = moments(f);
        let h = T::from_f64(0.5);
        let (fx, fy) = force.unwrap_or((T::ZERO, T::ZERO));
        let (ux, uy) = if force.is_some() { ((jx + h * fx) / rho, (jy + h * fy) / rho) } else { (jx / rho, jy / rho) };
        let feq = equilibrium(rho, ux, uy);
        let s = if force.is_some() { crate::fluid::forcing::guo_source(ux, uy, fx, fy) } else { [T::ZERO; Q] };
        let wm = wm.unwrap_or(wp);
        let (cp, cm) = (T::ONE - h * wp, T::ONE - h * wm);
        let g = *f;
        for i in 0..Q {
            let j = crate::lattice::OPP[i];
            let p = h * (g[i] + g[j] - feq[i] - feq[j]);
            let m = h * (g[i] - g[j] - feq[i] + feq[j]);
            f[i] = g[i] - wp * p - wm * m + cp * h * (s[i] + s[j]) + cm * h * (s[i] - s[j]);
        }
    }

    #[test]
    fn bgk_and_trt_match_the_textbook_formulas_to_round_off() {
        // The lane forms sum the moments in groups and build the equilibrium from shared even
        // and odd parts, so they round otherwise than the textbook: 4ε × 0.7 absolute is
        // allowed, four unit round-offs of the largest intermediate (ω f_i^eq ≤ 0.7).
        let tau = 0.7;
        let trt = Trt::<f64>::new(tau, 3.0 / 16.0);
        let bgk = Bgk::<f64>::new(tau);
        for k in 0..200 {
            let t = k as f64 * 0.618;
            let mut f0 = equilibrium(1.0 + 0.05 * t.sin(), 0.1 * (2.0 * t).cos(), 0.08 * (3.0 * t).sin());
            for (i, v) in f0.iter_mut().enumerate() {
                *v += 1e-3 * ((i as f64 + t) * 1.7).sin();
            }
            for force in [None, Some((2e-5, -1e-5))] {
                let (mut a, mut b) = (f0, f0);
                match force {
                    Some((fx, fy)) => bgk.collide::<true>(&mut a, fx, fy),
                    None => bgk.collide::<false>(&mut a, 0.0, 0.0),
                };
                // BGK in the textbook's order.
                let (rho, jx, jy) = moments(&b);
                let (fx, fy) = force.unwrap_or((0.0, 0.0));
                let (ux, uy) = if force.is_some() {
                    ((jx + 0.5 * fx) * (1.0 / rho), (jy + 0.5 * fy) * (1.0 / rho))
                } else {
                    (jx * (1.0 / rho), jy * (1.0 / rho))
                };
                let feq = equilibrium(rho, ux, uy);
                let s = crate::fluid::forcing::guo_source(ux, uy, fx, fy);
                let w = bgk.omega;
                for i in 0..Q {
                    b[i] = b[i] + w * (feq[i] - b[i]);
                    if force.is_some() {
                        b[i] += (1.0 - 0.5 * w) * s[i];
                    }
                }
                let tol = 4.0 * f64::EPSILON * 0.7;
                assert!(max_diff(&a, &b) < tol, "BGK {force:?}: {}", max_diff(&a, &b));
                let (mut c, mut d) = (f0, f0);
                match force {
                    Some((fx, fy)) => trt.collide::<true>(&mut c, fx, fy),
                    None => trt.collide::<false>(&mut c, 0.0, 0.0),
                };
                textbook(&mut d, trt.omega_plus, Some(trt.omega_minus), force);
                assert!(max_diff(&c, &d) < tol, "TRT {force:?}: {}", max_diff(&c, &d));
            }
        }
    }

    #[test]
    fn default_magic_is_three_sixteenths_until_the_odd_time_reaches_ratio_times_the_even() {
        // Above τ − ½ = √(3/(16 ratio)) the default is Λ = 3/16 exactly (the cases' value).
        for tau in [0.72, 0.9, 1.5] {
            assert_eq!(default_magic(tau, MRT_ODD_RATIO), DEFAULT_MAGIC);
        }
        assert_eq!(default_magic(1.5, TRT_ODD_RATIO), DEFAULT_MAGIC);
        // Below, τ⁻ − ½ = ratio (τ − ½): ω⁻ → 2 with ω⁺ instead of → 0 as with a fixed Λ.
        for ratio in [TRT_ODD_RATIO, MRT_ODD_RATIO] {
            for tau in [0.50001, 0.501, 0.6, 0.7] {
                let tau_minus = 0.5 + default_magic(tau, ratio) / (tau - 0.5);
                assert!((tau_minus - 0.5 - ratio * (tau - 0.5)).abs() < 1e-12, "τ = {tau}");
                assert!(1.0 / tau_minus > 1.0 / (0.5 + 3.0 / 16.0 / (tau - 0.5)));
            }
        }
    }

    #[test]
    fn equilibrium_is_a_fixed_point() {
        let tau = 0.9;
        let op = CollisionOperator::Mrt(Mrt::<f64>::new(tau, 1.64, 1.54, 1.9));
        let feq = equilibrium(0.98, -0.05, 0.02);
        let mut f = feq;
        op.collide_node(&mut f, None);
        assert!(max_diff(&f, &feq) < 1e-16);
        let _ = E;
    }

    #[test]
    fn the_macroscopic_values_are_the_ones_every_collision_returns() {
        let tau = 0.53;
        fn check<T: Real>(op: CollisionOperator<T>, f: [T; Q]) {
            for force in [None, Some((T::from_f64(2e-5), T::from_f64(-7e-5)))] {
                let mut c = f;
                let collided = op.collide_node(&mut c, force);
                let bits = |v: (T, T, T)| [v.0, v.1, v.2].map(|x| x.to_f64().to_bits());
                let name = op.name();
                assert_eq!(bits(collided), bits(CollisionOperator::macroscopic_node(&f, force)), "{name} {force:?}");
            }
        }
        for k in 0..50 {
            let s = (k as f64 * 0.37).sin();
            let mut f = equilibrium(1.0 + 0.05 * s, 0.08 * s, -0.05 * (k as f64).cos());
            for (i, v) in f.iter_mut().enumerate() {
                *v += 1e-3 * ((i * 7 + k) as f64).sin();
            }
            let g = f.map(|v| v as f32);
            check(CollisionOperator::Bgk(Bgk::<f64>::new(tau)), f);
            check(CollisionOperator::Trt(Trt::<f64>::new(tau, 3.0 / 16.0)), f);
            check(CollisionOperator::Mrt(Mrt::<f64>::new(tau, 1.64, 1.54, 1.9)), f);
            check(CollisionOperator::Kbc(super::super::kbc::Kbc::<f64>::new(tau)), f);
            check(CollisionOperator::Bgk(Bgk::<f32>::new(tau)), g);
            check(CollisionOperator::Trt(Trt::<f32>::new(tau, 3.0 / 16.0)), g);
            check(CollisionOperator::Mrt(Mrt::<f32>::new(tau, 1.64, 1.54, 1.9)), g);
            check(CollisionOperator::Kbc(super::super::kbc::Kbc::<f32>::new(tau)), g);
        }
    }
}
