//! The equilibrium and the Guo source of one node by opposite pair (i, ī), as even and odd
//! parts (X_i ± X_ī)/2: BGK and TRT relax populations pair by pair from them, and KBC builds its
//! equilibrium from them.
//!
//! The terms a pair shares are computed once (e_ī·u = −e_i·u), the weights are folded into
//! per-node products, and the source's constant parts (e_i·F, the weights, its rate factor)
//! are multiplied once per step. The rates themselves stay out: relaxing the non-equilibrium
//! f − f^eq, a small difference, rounds less than (1 − ω) f + ω f^eq, whose two terms nearly
//! cancel for ω near 2 (in zero-centred f32 that form lost the storage's accuracy target on a
//! Taylor–Green vortex at u = 1e-4, and BGK's mass drift doubled); and the source is added, not
//! divided by a rate that may be 0 (TRT's ω⁻ for a huge Λ). Rust never contracts these
//! products into FMAs, so every kernel instance rounds alike.

use super::lanes::{self, Lanes};
use crate::lattice::W;
use crate::real::Real;

/// The equilibrium's parts in the stored form (zero-centred: f_i − w_i): uncentred,
/// even (w_iρ)(1 − 1.5u² + 4.5(e_i·u)²) and odd (3w_iρ) e_i·u (3w_i e_i·(ρu) in f32, see
/// [`odd_from_momentum`]); centred, even w_iδρ + (w_iρ)(4.5(e_i·u)² − 1.5u²) and odd
/// 3w_i e_i·(ρu). They round otherwise than
/// [`crate::lattice::equilibrium`] (to a few ulps). Centred, no term of order 1 is added to the
/// small ones, and the first-order term takes the momentum itself, not u: ρ = 1 + δρ rounded
/// to f32 carries ε ≈ 6e-8 into every u, a bias the collision fed back step after step.
pub(super) struct EquilibriumParts<T, V, const CENTRED: bool> {
    ux: V,
    uy: V,
    ux2: V,
    uy2: V,
    /// 1 − 1.5u² uncentred, 1.5u² centred.
    base: V,
    /// w_iρ for the rest, axis and diagonal weights.
    wr: [V; 3],
    /// Uncentred: 3w_iρ (axis, diagonal; the first is unused; unused in f32); centred: w_iδρ
    /// (rest, axis, diagonal).
    aux: [V; 3],
    /// Centred or f32: the momentum ρu.
    j: [V; 2],
    /// Centred or f32: the odd parts' factors 3w_i times the scale (axis, diagonal;
    /// [`odd_factors`]).
    odd: [T; 2],
    _t: std::marker::PhantomData<T>,
}

impl<T: Real, V: Lanes<T>, const CENTRED: bool> EquilibriumParts<T, V, CENTRED> {
    /// From [ρ, ρ − 1], the momentum ρu and u (ρ − 1 is read only when `CENTRED`, ρu only then
    /// or in f32), every part times `scale`, a power of two (exact: TRT takes twice the parts,
    /// so that its halves (f_i ± f_ī)/2 need no product).
    #[inline(always)]
    pub(super) fn new([rho, drho]: [V; 2], j: [V; 2], [ux, uy]: [V; 2], scale: f64) -> Self {
        debug_assert!(scale > 0.0 && scale.to_bits() & ((1 << 52) - 1) == 0, "scale {scale} is not a power of two");
        let c = |x: f64| V::splat(T::from_f64(x));
        let w = |i: usize| c(scale * W[i]);
        let (ux2, uy2) = (ux * ux, uy * uy);
        let usq = c(1.5) * (ux2 + uy2);
        let wr = [w(0) * rho, w(1) * rho, w(5) * rho];
        let (base, aux) = if CENTRED {
            (usq, [w(0) * drho, w(1) * drho, w(5) * drho])
        } else {
            (c(1.0) - usq, [rho, c(3.0 * scale * W[1]) * rho, c(3.0 * scale * W[5]) * rho])
        };
        Self { ux, uy, ux2, uy2, base, wr, aux, j, odd: odd_factors(scale), _t: std::marker::PhantomData }
    }

    /// f_0^eq (e_0·u = 0), in the stored form.
    #[inline(always)]
    pub(super) fn rest(&self) -> V {
        if CENTRED {
            self.aux[0] - self.wr[0] * self.base
        } else {
            self.wr[0] * self.base
        }
    }

    /// (even, odd) of `lanes::PAIRS[k]`.
    #[inline(always)]
    pub(super) fn parts(&self, k: usize) -> (V, V) {
        let c = |x: f64| V::splat(T::from_f64(x));
        let (eu2, w) = match k {
            0 => (self.ux2, 1),
            1 => (self.uy2, 1),
            2 => {
                let s = self.ux + self.uy;
                (s * s, 2)
            }
            _ => {
                let d = self.uy - self.ux;
                (d * d, 2)
            }
        };
        let q = c(4.5) * eu2;
        let even = if CENTRED { self.aux[w] + self.wr[w] * (q - self.base) } else { self.wr[w] * (self.base + q) };
        if CENTRED || odd_from_momentum::<T>() {
            let ej = match k {
                0 => self.j[0],
                1 => self.j[1],
                2 => self.j[0] + self.j[1],
                _ => self.j[1] - self.j[0],
            };
            (even, V::splat(self.odd[w - 1]) * ej)
        } else {
            let eu = match k {
                0 => self.ux,
                1 => self.uy,
                2 => self.ux + self.uy,
                _ => self.uy - self.ux,
            };
            (even, self.aux[w] * eu)
        }
    }
}

/// Whether the uncentred odd parts are [`odd_factors`] times e_i·(ρu), as the centred ones
/// (f32), rather than (3w_iρ) e_i·u (f64, whose bits every check value rests on). In f32 the
/// latter fed momentum back as the centred form's old factors did: over 200 000 nodes at
/// u = 0.1 the mean relative momentum change per collision was 7.3e-8 (BGK), 4.7e-8 (KBC) and
/// 9.4e-9 (TRT); from the momentum, at most 2e-9 at u = 0.01, 0.02 and 0.1.
#[inline(always)]
const fn odd_from_momentum<T>() -> bool {
    std::mem::size_of::<T>() < 8
}

/// The odd parts' factors 3w_i (centred, or in f32) for the axis and diagonal pairs, times
/// `scale` (a power of two). The equilibrium's momentum is (2·axis + 4·diagonal)·ρu: f32's
/// nearest 1/3 and 1/12 are both 3e-8 too large, so every collision fed 3e-8·ω of extra
/// momentum back, the same way at every node and step, and a BGK Taylor–Green vortex
/// (τ = 0.548, 128²) gained 7e-4 of its amplitude in 13 000 steps. In f32 the diagonal factor
/// is (scale − 2·axis)/4, exact, so the two sum to the scale. (Dividing ρu by 3 instead,
/// rounded to nearest, leaves no bias at all, but made the 16-bit kernel 40 % slower.) f64's
/// factors sum 2e-17 short (1e-12 after 10⁴ steps): f64 keeps 3w_5 and its bits.
#[inline(always)]
fn odd_factors<T: Real>(scale: f64) -> [T; 2] {
    let axis = T::from_f64(3.0 * scale * W[1]);
    if std::mem::size_of::<T>() < 8 {
        [axis, (T::from_f64(scale) - T::from_f64(2.0) * axis) * T::from_f64(0.25)]
    } else {
        [axis, T::from_f64(3.0 * scale * W[5])]
    }
}

/// The Guo source S_i = w_i [3 (e_i·F − u·F) + 9 (e_i·u)(e_i·F)] by pair, its even part
/// times `scale[0]` and its odd part times `scale[1]`: F is uniform, so S_i = G_i + A_i and
/// S_ī = G_i − A_i with the odd part A_i = 3w_i e_i·F a constant of the step and the even part
/// G_i = 9w_i (e_i·F)(e_i·u) − 3w_i u·F (e_ī·F = −e_i·F).
pub(super) struct SourceParts<T, V> {
    ux: V,
    uy: V,
    /// 3 w_i u·F times the even scale, for the rest, axis and diagonal weights.
    uf: [V; 3],
    /// Per pair: A_i times the odd scale and 9w_i e_i·F times the even scale.
    a: [T; 4],
    b: [T; 4],
}

impl<T: Real, V: Lanes<T>> SourceParts<T, V> {
    /// The parts for body force (fx, fy) (lattice units) at velocity u, scaled by
    /// [even, odd] (an operator's 1 − ω/2 for the rate of each part).
    #[inline(always)]
    pub(super) fn new([even, odd]: [T; 2], ux: V, uy: V, fx: T, fy: T) -> Self {
        let uf = ux * V::splat(fx) + uy * V::splat(fy);
        let w3 = |i: usize| V::splat(even * T::from_f64(3.0 * W[i]));
        let ef = [fx, fy, fx + fy, fy - fx];
        let wk = |k: usize| W[lanes::PAIRS[k].0];
        Self {
            ux,
            uy,
            uf: [w3(0) * uf, w3(1) * uf, w3(5) * uf],
            a: std::array::from_fn(|k| odd * T::from_f64(3.0 * wk(k)) * ef[k]),
            b: std::array::from_fn(|k| even * T::from_f64(9.0 * wk(k)) * ef[k]),
        }
    }

    /// The rest population's source (even).
    #[inline(always)]
    pub(super) fn rest(&self) -> V {
        -self.uf[0]
    }

    /// (even, odd) of `lanes::PAIRS[k]`.
    #[inline(always)]
    pub(super) fn parts(&self, k: usize) -> (V, V) {
        let (eu, w) = match k {
            0 => (self.ux, 1),
            1 => (self.uy, 1),
            2 => (self.ux + self.uy, 2),
            _ => (self.uy - self.ux, 2),
        };
        (V::splat(self.b[k]) * eu - self.uf[w], V::splat(self.a[k]))
    }
}
