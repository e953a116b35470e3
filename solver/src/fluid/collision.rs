//! Collision operators: BGK, TRT (two relaxation times) and MRT (Lallemand & Luo 2000), each
//! with Guo forcing compiled in or out by a const parameter.

use super::forcing::guo_source;
use crate::lattice::{equilibrium, moments, Q};
use crate::real::Real;

/// One node's collision, applied to post-streaming populations in place.
pub trait Collide<T: Real>: Sync + Send {
    /// Relaxes `f` towards equilibrium (with the body force `(fx, fy)` when `FORCED`) and
    /// returns the node's (ρ, u_x, u_y), u including the Guo half-force shift (lattice units).
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T);
}

#[inline(always)]
fn velocity<T: Real, const FORCED: bool>(rho: T, jx: T, jy: T, fx: T, fy: T) -> (T, T) {
    let inv = T::ONE / rho;
    if FORCED {
        let h = T::from_f64(0.5);
        ((jx + h * fx) * inv, (jy + h * fy) * inv)
    } else {
        (jx * inv, jy * inv)
    }
}

/// Single relaxation time, ω = 1/τ.
#[derive(Clone, Copy, Debug)]
pub struct Bgk<T> {
    pub omega: T,
}

impl<T: Real> Bgk<T> {
    pub fn new(tau: f64) -> Self {
        Self { omega: T::from_f64(1.0 / tau) }
    }
}

impl<T: Real> Collide<T> for Bgk<T> {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, jx, jy) = moments(f);
        let (ux, uy) = velocity::<T, FORCED>(rho, jx, jy, fx, fy);
        let feq = equilibrium(rho, ux, uy);
        let w = self.omega;
        if FORCED {
            let s = guo_source(ux, uy, fx, fy);
            let c = T::ONE - T::from_f64(0.5) * w;
            for i in 0..Q {
                f[i] = f[i] + w * (feq[i] - f[i]) + c * s[i];
            }
        } else {
            for i in 0..Q {
                f[i] = f[i] + w * (feq[i] - f[i]);
            }
        }
        (rho, ux, uy)
    }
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

/// The opposite pairs (i, ī) with i in 1..=4 ∪ 5..=8 taken once.
const PAIRS: [(usize, usize); 4] = [(1, 3), (2, 4), (5, 7), (6, 8)];

impl<T: Real> Collide<T> for Trt<T> {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, jx, jy) = moments(f);
        let (ux, uy) = velocity::<T, FORCED>(rho, jx, jy, fx, fy);
        let feq = equilibrium(rho, ux, uy);
        let h = T::from_f64(0.5);
        let (wp, wm) = (self.omega_plus, self.omega_minus);
        let s = if FORCED { guo_source(ux, uy, fx, fy) } else { [T::ZERO; Q] };
        let (cp, cm) = (T::ONE - h * wp, T::ONE - h * wm);
        f[0] = f[0] + wp * (feq[0] - f[0]) + if FORCED { cp * s[0] } else { T::ZERO };
        for (i, j) in PAIRS {
            let p = h * (f[i] + f[j] - feq[i] - feq[j]);
            let m = h * (f[i] - f[j] - feq[i] + feq[j]);
            let mut di = -wp * p - wm * m;
            let mut dj = -wp * p + wm * m;
            if FORCED {
                let sp = h * (s[i] + s[j]);
                let sm = h * (s[i] - s[j]);
                di += cp * sp + cm * sm;
                dj += cp * sp - cm * sm;
            }
            f[i] += di;
            f[j] += dj;
        }
        (rho, ux, uy)
    }
}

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

impl<T: Real> Collide<T> for Mrt<T> {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [T; Q], fx: T, fy: T) -> (T, T, T) {
        let (rho, jx, jy) = moments(f);
        let (ux, uy) = velocity::<T, FORCED>(rho, jx, jy, fx, fy);
        let c2 = T::from_f64(2.0);
        let c3 = T::from_f64(3.0);
        let c4 = T::from_f64(4.0);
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
        let e_eq = rho * (c3 * u2 - c2);
        let eps_eq = rho * (T::ONE - c3 * u2);
        let qx_eq = -rho * ux;
        let qy_eq = -rho * uy;
        let pxx_eq = rho * (ux * ux - uy * uy);
        let pxy_eq = rho * ux * uy;

        let mut de = -self.s_e * (e - e_eq);
        let mut deps = -self.s_eps * (eps - eps_eq);
        let mut dqx = -self.s_q * (qx - qx_eq);
        let mut dqy = -self.s_q * (qy - qy_eq);
        let mut dpxx = -self.s_nu * (pxx - pxx_eq);
        let mut dpxy = -self.s_nu * (pxy - pxy_eq);
        let (mut djx, mut djy) = (T::ZERO, T::ZERO);
        if FORCED {
            // Moments of the Guo source, each relaxed by (1 − s_k/2); the momentum gains F.
            let uf = ux * fx + uy * fy;
            let c6 = T::from_f64(6.0);
            de += (T::ONE - h * self.s_e) * c6 * uf;
            deps -= (T::ONE - h * self.s_eps) * c6 * uf;
            dqx -= (T::ONE - h * self.s_q) * fx;
            dqy -= (T::ONE - h * self.s_q) * fy;
            dpxx += (T::ONE - h * self.s_nu) * c2 * (ux * fx - uy * fy);
            dpxy += (T::ONE - h * self.s_nu) * (ux * fy + uy * fx);
            djx = fx;
            djy = fy;
        }
        // Back to populations with M⁻¹ = Mᵀ D⁻¹, D = diag(9, 36, 36, 6, 12, 6, 12, 4, 4).
        let a = de / T::from_f64(36.0);
        let b = deps / T::from_f64(36.0);
        let cx = djx / T::from_f64(6.0);
        let cy = djy / T::from_f64(6.0);
        let dx = dqx / T::from_f64(12.0);
        let dy = dqy / T::from_f64(12.0);
        let p = dpxx / c4;
        let q = dpxy / c4;
        let axis = -a - c2 * b;
        let diag = c2 * a + b;
        f[0] += c4 * (b - a);
        f[1] += axis + cx - c2 * dx + p;
        f[2] += axis + cy - c2 * dy - p;
        f[3] += axis - cx + c2 * dx + p;
        f[4] += axis - cy + c2 * dy - p;
        f[5] += diag + cx + dx + cy + dy + q;
        f[6] += diag - cx - dx + cy + dy - q;
        f[7] += diag - cx - dx - cy - dy + q;
        f[8] += diag + cx + dx - cy - dy - q;
        (rho, ux, uy)
    }
}

/// The operator a scene selects, dispatched once per step (never per node).
#[derive(Clone, Copy, Debug)]
pub enum CollisionOperator<T> {
    Bgk(Bgk<T>),
    Trt(Trt<T>),
    Mrt(Mrt<T>),
    /// The entropic operator of Karlin, Bösch & Chikatamarla (2014), see [`super::kbc`].
    Kbc(super::kbc::Kbc<T>),
}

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
mod tests {
    use super::*;
    use crate::lattice::{moments, E};

    fn sample() -> [f64; Q] {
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
}
