//! BGK, the single-relaxation-time operator: f_i ← f_i + ω (f_i^eq − f_i) (+ (1 − ω/2) S_i
//! with Guo forcing), ω = 1/τ.
//!
//! Relaxed pair by pair from the equilibrium's and the source's even and odd parts
//! ([`EquilibriumParts`], [`SourceParts`]): four vector operations per population plus the
//! terms an opposite pair shares.

use super::collision::{collide_by_relax, density, velocity_momentum, Collide};
use super::even_odd::{EquilibriumParts, SourceParts};
use super::lanes::{self, each_pair, Lanes, Pack};
use crate::lattice::Q;
use crate::real::Real;

/// Single relaxation time, ω = 1/τ (lattice units).
#[derive(Clone, Copy, Debug)]
pub struct Bgk<T> {
    pub omega: T,
}

impl<T: Real> Bgk<T> {
    pub fn new(tau: f64) -> Self {
        Self { omega: T::from_f64(1.0 / tau) }
    }

    /// f_i ← f_i + ω (f_i^eq − f_i) + (1 − ω/2) S_i, pair by pair from the equilibrium's and
    /// the source's even and odd parts.
    #[inline(always)]
    fn relax<V: Lanes<T>, const FORCED: bool, const CENTRED: bool>(&self, f: &mut [V; Q], fx: T, fy: T) -> (V, V, V) {
        let (m0, jx, jy) = lanes::moments_stored::<T, V, CENTRED>(f);
        let (rho, drho) = density::<T, V, CENTRED>(m0);
        let ([ux, uy], mom) = velocity_momentum::<T, V, FORCED>(rho, jx, jy, fx, fy);
        let eq = EquilibriumParts::<T, V, CENTRED>::new([rho, drho], mom, [ux, uy], 1.0);
        let c = T::ONE - T::from_f64(0.5) * self.omega;
        let src = FORCED.then(|| SourceParts::<T, V>::new([c, c], ux, uy, fx, fy));
        let w = V::splat(self.omega);
        f[0] = f[0] + w * (eq.rest() - f[0]);
        if let Some(s) = &src {
            f[0] = f[0] + s.rest();
        }
        each_pair!((k, i, j) => {
            let (even, odd) = eq.parts(k);
            let mut di = w * ((even + odd) - f[i]);
            let mut dj = w * ((even - odd) - f[j]);
            if let Some(s) = &src {
                let (se, so) = s.parts(k);
                di = di + (se + so);
                dj = dj + (se - so);
            }
            f[i] = f[i] + di;
            f[j] = f[j] + dj;
        });
        (rho, ux, uy)
    }
}

collide_by_relax!(Bgk);
