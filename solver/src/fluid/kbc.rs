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

use super::collision::Collide;
use super::forcing::guo_source;
use crate::lattice::{moments, E, Q, W};
use crate::real::Real;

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
            self.relax::<true>(&mut g, fx, fy).3
        } else {
            self.relax::<false>(&mut g, fx, fy).3
        }
    }

    /// The collision, returning (ρ, u_x, u_y, γ).
    #[inline(always)]
    fn relax<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T, T) {
        let (rho, jx, jy) = moments(f);
        let inv = T::ONE / rho;
        let h = T::from_f64(0.5);
        let (ux, uy) = if FORCED { ((jx + h * fx) * inv, (jy + h * fy) * inv) } else { (jx * inv, jy * inv) };
        // f^eq_i = w_i ρ g_i; the g_i also weight the entropic products below.
        let (c3, c45) = (T::from_f64(3.0), T::from_f64(4.5));
        let usq = T::from_f64(1.5) * (ux * ux + uy * uy);
        let mut g = [T::ZERO; Q];
        let mut feq = [T::ZERO; Q];
        for i in 0..Q {
            let eu = T::from_f64(E[i][0] as f64) * ux + T::from_f64(E[i][1] as f64) * uy;
            g[i] = T::ONE + c3 * eu + c45 * eu * eu - usq;
            feq[i] = T::from_f64(W[i]) * rho * g[i];
        }
        let s = if FORCED { guo_source(ux, uy, fx, fy) } else { [T::ZERO; Q] };
        let mut d = [T::ZERO; Q];
        for i in 0..Q {
            d[i] = if FORCED { f[i] - feq[i] + h * s[i] } else { f[i] - feq[i] };
        }
        // Shear part: N/4 on ±x, −N/4 on ±y, ±Π_xy/4 on the diagonals (Karlin et al. 2014).
        let q = T::from_f64(0.25);
        let n4 = q * (d[1] + d[3] - d[2] - d[4]);
        let p4 = q * (d[5] - d[6] + d[7] - d[8]);
        let ds = [T::ZERO, n4, -n4, n4, -n4, p4, -p4, p4, -p4];
        let mut dh = [T::ZERO; Q];
        for i in 0..Q {
            dh[i] = d[i] - ds[i];
        }
        // ⟨X|Y⟩ = Σ X_i Y_i / (w_i ρ g_i). Only the ratio of two products enters γ, so both are
        // multiplied by ρ Π g_j: the weights become c_i = Π_{j≠i} g_j (prefix × suffix
        // products) and one division remains instead of nine (divisions set the kernel's cost).
        let mut pre = [T::ONE; Q];
        for i in 1..Q {
            pre[i] = pre[i - 1] * g[i - 1];
        }
        let mut suf = T::ONE;
        let (mut sh, mut hh) = (T::ZERO, T::ZERO);
        for i in (0..Q).rev() {
            let c = pre[i] * suf * T::from_f64(1.0 / W[i]);
            suf *= g[i];
            sh += ds[i] * dh[i] * c;
            hh += dh[i] * dh[i] * c;
        }
        // suf is now Π g_j; ⟨Δh|Δh⟩ > floor · ρ  ⟺  hh > floor · ρ² Π g_j.
        // Branch-free: both lanes are computed and one is selected, so blocks stay vectorised.
        let active = hh > self.floor * rho * rho * suf;
        let denom = if active { hh } else { T::ONE };
        let entropic = self.two_tau - (T::from_f64(2.0) - self.two_tau) * (sh / denom);
        let gamma = if active { entropic } else { T::from_f64(2.0) };
        let w = self.omega;
        let wh = h * w * gamma;
        for i in 0..Q {
            f[i] = f[i] - w * ds[i] - wh * dh[i];
            if FORCED {
                f[i] += s[i];
            }
        }
        (rho, ux, uy, gamma)
    }
}

impl<T: Real> Collide<T> for Kbc<T> {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, ux, uy, _) = self.relax::<FORCED>(f, fx, fy);
        (rho, ux, uy)
    }
}
