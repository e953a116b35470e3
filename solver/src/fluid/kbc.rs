//! The entropic multi-relaxation operator of Karlin, Bösch & Chikatamarla (2014), "KBC", in
//! its D2Q9 N1 form: the non-equilibrium part Δ = f − f^eq is split into a shear part Δs (the
//! deviatoric stress: N = Π_xx − Π_yy and Π_xy) and a higher-order part Δh (the trace T of the
//! stress, the third moments Q_xxy, Q_xyy and the fourth moment A); with β = 1/(2τ),
//!
//! f' = f − β (2 Δs + γ Δh),   γ = 1/β − (2 − 1/β) ⟨Δs|Δh⟩ / ⟨Δh|Δh⟩,
//!
//! where ⟨X|Y⟩ = Σ X_i Y_i / f_i^eq is the entropic scalar product: γ is, to first order in the
//! non-equilibrium, the choice that makes the post-collision state have the largest H-function
//! entropy (Karlin et al. 2014, Eq. 12). Shear relaxes at 1/τ (the viscosity is BGK's), the
//! rest at βγ, chosen per node. γ = 2 is BGK.
//!
//! Why N1 (Bösch, Chikatamarla & Karlin 2015 name the variants N1–N4 by what the shear part
//! holds): it leaves the most moments (four) to the stabiliser, whereas N4 puts T and Q into
//! the shear part and leaves A alone. The price is that the bulk viscosity follows γ,
//! c_s² (1/(βγ) − ½), which only damps sound, harmless for the weakly compressible flows here.
//!
//! Guo forcing enters as in the other operators: with the source S_i and u shifted by F/(2ρ),
//! BGK's f + ω(f^eq − f) + (1 − ω/2) S equals f − ω Δ + S with Δ = f − f^eq + S/2; KBC
//! splits that Δ (whose mass and momentum vanish) and keeps the + S.
//!
//! γ is kept in [0, 2/β], so the higher-order part is never amplified by a collision:
//! Δh' = (1 − βγ) Δh with |1 − βγ| ≤ 1, the condition every relaxation rate βγ ∈ [0, 2] of a
//! multi-relaxation operator meets for linear stability (Lallemand & Luo 2000). The formula
//! leaves that range where Δh is small against Δs (measured on the Taylor–Green vortex, 128²,
//! τ = 0.548: γ ∈ [−1.5, 6.6] on 0.1 % of the nodes, where |Δh|/|Δs| ≈ 2e-4 to 6e-4), a
//! ratio of products 1e13 times above their round-off, so not noise, but a first-order
//! estimate whose Δh' (bounded by (2β − 1)|Δs|) grows past Δh itself there.
//!
//! Written once over [`Lanes`] like BGK, TRT and MRT: the bulk kernel runs it on a vector
//! register of nodes, with the entropic products weighted by opposite-pair products of the
//! equilibrium instead of nine divisions.
//! Every per-population step is written out with [`lanes::each_population`]: as loops over i,
//! the AVX-512 instances vectorised them across i, with gathers and scatters of the nine
//! registers through the stack, at a third of the AVX2 instance's speed.

use super::collision::{density, velocity_momentum, Collide};
use super::even_odd::EquilibriumParts;
use super::lanes::{self, each_pair, Lanes, Pack};
use crate::lattice::Q;
use crate::real::Real;

/// 1/w_i, exact in binary.
const INV_W: [f64; Q] = [2.25, 9.0, 9.0, 9.0, 9.0, 36.0, 36.0, 36.0, 36.0];

/// Lane-wise selection, which [`Lanes`] does not have: the stabiliser's fallback and bounds.
pub trait Choose<T>: Lanes<T> {
    /// `yes` in the lanes where `a > b`, `no` in the others (a NaN lane takes `no`).
    fn choose_gt(a: Self, b: Self, yes: Self, no: Self) -> Self;
}

impl<T: Real> Choose<T> for T {
    #[inline(always)]
    fn choose_gt(a: T, b: T, yes: T, no: T) -> T {
        if a > b {
            yes
        } else {
            no
        }
    }
}

impl<T: Real, const N: usize> Choose<T> for Pack<T, N> {
    #[inline(always)]
    fn choose_gt(a: Self, b: Self, yes: Self, no: Self) -> Self {
        Pack(std::array::from_fn(|k| if a.0[k] > b.0[k] { yes.0[k] } else { no.0[k] }))
    }
}

/// The entropic KBC operator (N1 decomposition), shear rate 1/τ.
#[derive(Clone, Copy, Debug)]
pub struct Kbc<T> {
    /// Shear rate ω = 1/τ = 2β.
    pub omega: T,
    /// 1/β = 2τ.
    two_tau: T,
    /// ⟨Δh|Δh⟩ / ρ below which Δh is round-off and γ = 2 (BGK) is used: (16 ε)², ε the unit
    /// round-off of `T` (the populations are O(ρ w_i), so their round-off is O(ε ρ w_i)).
    floor: T,
}

impl<T: Real> Kbc<T> {
    /// The operator at relaxation time τ (lattice units, τ > ½).
    pub fn new(tau: f64) -> Self {
        let eps = if std::mem::size_of::<T>() == 4 { f32::EPSILON as f64 } else { f64::EPSILON };
        Self {
            omega: T::from_f64(1.0 / tau),
            two_tau: T::from_f64(2.0 * tau),
            floor: T::from_f64((16.0 * eps).powi(2)),
        }
    }

    /// The stabiliser γ this operator would use on populations `f` with body force `(fx, fy)`
    /// (lattice units); for diagnostics, the kernel computes it inline.
    pub fn stabiliser(&self, f: &[T; Q], fx: T, fy: T, forced: bool) -> T {
        let mut g = *f;
        if forced {
            self.relax::<T, true, false>(&mut g, fx, fy).3
        } else {
            self.relax::<T, false, false>(&mut g, fx, fy).3
        }
    }

    /// The collision on populations in the stored form (zero-centred when `CENTRED`),
    /// returning (ρ, u_x, u_y, γ).
    #[inline(always)]
    fn relax<V: Choose<T>, const FORCED: bool, const CENTRED: bool>(
        &self,
        f: &mut [V; Q],
        fx: T,
        fy: T,
    ) -> (V, V, V, V) {
        let c = |x: f64| V::splat(T::from_f64(x));
        let h = T::from_f64(0.5);
        let (m0, jx, jy) = lanes::moments_stored::<T, V, CENTRED>(f);
        let (rho, drho) = density::<T, V, CENTRED>(m0);
        let ([ux, uy], [jx, jy]) = velocity_momentum::<T, V, FORCED>(rho, jx, jy, fx, fy);
        // The equilibrium from its even and odd parts, as BGK and TRT build it: formed per
        // population, the even part rounds differently for i and ī and biases the momentum
        // at every step (in f32, a 1 % velocity error over 5e4 steps).
        let eq = EquilibriumParts::<T, V, CENTRED>::new([rho, drho], [jx, jy], [ux, uy], 1.0);
        let mut feq = [eq.rest(); Q];
        each_pair!((k, i, j) => {
            let (even, odd) = eq.parts(k);
            (feq[i], feq[j]) = (even + odd, even - odd);
        });
        let s = if FORCED { lanes::guo_source::<T, V>(ux, uy, fx, fy) } else { [rho; Q] };
        let mut d = [rho; Q];
        lanes::each_population!(i => d[i] = if FORCED { f[i] - feq[i] + V::splat(h) * s[i] } else { f[i] - feq[i] });
        // Shear part: N/4 on ±x, −N/4 on ±y, ±Π_xy/4 on the diagonals (Karlin et al. 2014).
        let n4 = c(0.25) * ((d[1] + d[3]) - (d[2] + d[4]));
        let p4 = c(0.25) * ((d[5] + d[7]) - (d[6] + d[8]));
        let ds = [c(0.0), n4, -n4, n4, -n4, p4, -p4, p4, -p4];
        // ds[0] = +0, so dh[0] = d[0] − 0 = d[0] bit for bit.
        let mut dh = d;
        lanes::each_population!(i => dh[i] = d[i] - ds[i]);
        // ⟨X|Y⟩ = Σ X_i Y_i / (w_i g_i) with g_i = f^eq_i / w_i (from the equilibrium above,
        // + 1 when it is stored zero-centred). Only the ratio of two products enters γ, so both
        // are multiplied by Π g_j: the weights become Π_{j≠i} g_j / w_i, from the pair products
        // g_i g_ī (one division for γ instead of nine).
        let mut g = feq;
        lanes::each_population!(i => g[i] = if CENTRED { c(INV_W[i]) * feq[i] + c(1.0) } else { c(INV_W[i]) * feq[i] });
        let [g0, g1, g2, g3, g4, g5, g6, g7, g8] = g;
        let (q13, q24, q57, q68) = (g1 * g3, g2 * g4, g5 * g7, g6 * g8);
        let (qa, qd) = (q13 * q24, q57 * q68);
        let all = qa * qd;
        // Π over the other pairs times g_0 / w_i.
        let (qdga, qagd) = (qd * (g0 * c(INV_W[1])), qa * (g0 * c(INV_W[5])));
        let (m13, m24, m57, m68) = (q24 * qdga, q13 * qdga, q68 * qagd, q57 * qagd);
        let wt = [all * c(INV_W[0]), g3 * m13, g4 * m24, g1 * m13, g2 * m24, g7 * m57, g8 * m68, g5 * m57, g6 * m68];
        let mut t = wt;
        lanes::each_population!(i => t[i] = wt[i] * dh[i]);
        let mut hh = t[0] * dh[0];
        lanes::each_population!(i => if i > 0 { hh = hh + t[i] * dh[i] });
        let sh = n4 * ((t[1] + t[3]) - (t[2] + t[4])) + p4 * ((t[5] + t[7]) - (t[6] + t[8]));
        // Π g_j = g_0 · all; ⟨Δh|Δh⟩ > floor · ρ  ⟺  hh > floor · ρ Π g_j.
        let threshold = V::splat(self.floor) * rho * (g0 * all);
        let denom = V::choose_gt(hh, threshold, hh, c(1.0));
        let two_tau = V::splat(self.two_tau);
        let entropic = two_tau - V::splat(T::from_f64(2.0) - self.two_tau) * (sh / denom);
        let gamma = V::choose_gt(hh, threshold, entropic, c(2.0));
        // βγ ∈ [0, 2]: γ ∈ [0, 2/β] (see the module documentation).
        let hi = V::splat(T::from_f64(2.0) * self.two_tau);
        let gamma = V::choose_gt(gamma, hi, hi, gamma);
        let gamma = V::choose_gt(c(0.0), gamma, c(0.0), gamma);
        // f − ω Δs − (ω/2) γ Δh = f − ωh Δ − (ω − ωh) Δs with ωh = ωγ/2.
        let w = V::splat(self.omega);
        let wh = V::splat(h * self.omega) * gamma;
        let (a, b) = ((w - wh) * n4, (w - wh) * p4);
        let shear = [c(0.0), a, -a, a, -a, b, -b, b, -b];
        // shear[0] = +0: f[0] − ωh d[0] − 0 is f[0] − ωh d[0] bit for bit.
        lanes::each_population!(i => f[i] = f[i] - wh * d[i] - shear[i]);
        if FORCED {
            lanes::each_population!(i => f[i] = f[i] + s[i]);
        }
        (rho, ux, uy, gamma)
    }
}

impl<T: Real> Collide<T> for Kbc<T> {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, ux, uy, _) = self.relax::<T, FORCED, false>(f, fx, fy);
        (rho, ux, uy)
    }

    #[inline(always)]
    fn collide_stored<const FORCED: bool, const CENTRED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, ux, uy, _) = self.relax::<T, FORCED, CENTRED>(f, fx, fy);
        (rho, ux, uy)
    }

    #[inline(always)]
    fn collide_block<const N: usize, const FORCED: bool, const CENTRED: bool>(
        &self,
        f: &mut [Pack<T, N>; Q],
        fx: T,
        fy: T,
    ) -> (Pack<T, N>, Pack<T, N>) {
        let (rho, ux, uy, _) = self.relax::<Pack<T, N>, FORCED, CENTRED>(f, fx, fy);
        (rho, ux * ux + uy * uy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::bgk::Bgk;
    use crate::fluid::collision::tests::sample;

    /// With the stabiliser at γ = 2 (a floor no ⟨Δh|Δh⟩ exceeds), KBC is BGK bit for bit, in
    /// both precisions, node by node (stored plain or zero-centred) and in blocks: its
    /// equilibrium is BGK's, built from the same even and odd parts.
    fn reduces_to_bgk<T: Real>() {
        let tau = 0.53;
        let kbc = Kbc::<T> { floor: T::from_f64(f64::INFINITY), ..Kbc::new(tau) };
        let bgk = Bgk::<T>::new(tau);
        let f: [T; Q] = sample().map(T::from_f64);
        let (mut a, mut b) = (f, f);
        assert_eq!(kbc.collide::<false>(&mut a, T::ZERO, T::ZERO), bgk.collide::<false>(&mut b, T::ZERO, T::ZERO));
        assert_eq!(a, b);
        let w = crate::lattice::W.map(T::from_f64);
        let centred: [T; Q] = std::array::from_fn(|i| f[i] - w[i]);
        let (mut a, mut b) = (centred, centred);
        kbc.collide_stored::<false, true>(&mut a, T::ZERO, T::ZERO);
        bgk.collide_stored::<false, true>(&mut b, T::ZERO, T::ZERO);
        assert_eq!(a, b);
        let mut pa: [Pack<T, 4>; Q] = std::array::from_fn(|i| Pack([f[i]; 4]));
        let mut pb = pa;
        kbc.collide_block::<4, false, false>(&mut pa, T::ZERO, T::ZERO);
        bgk.collide_block::<4, false, false>(&mut pb, T::ZERO, T::ZERO);
        assert_eq!(pa, pb);
        // And the stabiliser is active on this sample with the ordinary floor.
        let g = Kbc::<T>::new(tau).stabiliser(&f, T::ZERO, T::ZERO, false);
        assert!((g.to_f64() - 2.0).abs() > 1e-3, "γ = {}", g.to_f64());
    }

    #[test]
    fn kbc_at_gamma_two_is_bgk() {
        reduces_to_bgk::<f64>();
        reduces_to_bgk::<f32>();
    }
}
