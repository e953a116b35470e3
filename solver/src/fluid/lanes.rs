//! Lane-parallel arithmetic for the bulk kernel: [`Pack`] holds one population of `W`
//! neighbouring nodes and every operation is lane by lane, so the collision written once over
//! [`Lanes`] runs on one node (`T` itself) or on a vector register of nodes (`Pack<T, W>`),
//! which LLVM compiles to one vector instruction per operation.
//!
//! The moments and the Guo source here are the textbook formulas of [`crate::lattice`] and
//! [`super::forcing`] with the same roundings (the tests check the source bitwise; the moments
//! group their sums and agree to round-off), but without the products by the zero components
//! of e_i and with the terms an opposite pair shares computed once. The equilibrium the
//! operators relax to is built from even and odd parts in [`super::even_odd`].

use crate::lattice::{Q, W};
use crate::real::Real;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `$body` once per population, with `$i` bound to the literals 0, 1, …, 8 in turn. A loop
/// over the populations (or over [`PAIRS`]) indexes the arrays of registers with a loop
/// variable until LLVM unrolls it, too late to keep the arrays out of memory: TRT's block
/// zeroed, stored and reloaded its nine populations and its equilibrium on the stack every
/// block (68 instructions per f64 update under valgrind, 56 with the loops written out; the
/// same arithmetic in the same order, so bitwise the same populations).
macro_rules! each_population {
    ($i:ident => $body:expr) => {{
        {
            let $i: usize = 0;
            $body;
        }
        {
            let $i: usize = 1;
            $body;
        }
        {
            let $i: usize = 2;
            $body;
        }
        {
            let $i: usize = 3;
            $body;
        }
        {
            let $i: usize = 4;
            $body;
        }
        {
            let $i: usize = 5;
            $body;
        }
        {
            let $i: usize = 6;
            $body;
        }
        {
            let $i: usize = 7;
            $body;
        }
        {
            let $i: usize = 8;
            $body;
        }
    }};
}
pub(crate) use each_population;

/// `$body` once per opposite pair `PAIRS[$k] = ($i, $j)`, with literal indices (see
/// [`each_population`]).
macro_rules! each_pair {
    (($k:ident, $i:ident, $j:ident) => $body:expr) => {{
        {
            let ($k, $i, $j): (usize, usize, usize) = (0, 1, 3);
            $body;
        }
        {
            let ($k, $i, $j): (usize, usize, usize) = (1, 2, 4);
            $body;
        }
        {
            let ($k, $i, $j): (usize, usize, usize) = (2, 5, 7);
            $body;
        }
        {
            let ($k, $i, $j): (usize, usize, usize) = (3, 6, 8);
            $body;
        }
    }};
}
pub(crate) use each_pair;

/// A number type the collision can run on: one node (`T`) or `W` nodes ([`Pack`]).
pub trait Lanes<T>:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Every lane set to `v`.
    fn splat(v: T) -> Self;
}

impl<T: Real> Lanes<T> for T {
    #[inline(always)]
    fn splat(v: T) -> Self {
        v
    }
}

/// One population of `W` consecutive nodes (lattice units). Cache-line aligned (narrower packs
/// are padded to 64 bytes): where LLVM keeps a block's populations in memory, as the AVX-512
/// instances do, they then never straddle two lines.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Pack<T, const W: usize>(pub [T; W]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<T: Real, const W: usize> $tr for Pack<T, W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for k in 0..W {
                    r[k] = self.0[k] $op o.0[k];
                }
                Pack(r)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<T: Real, const W: usize> Neg for Pack<T, W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pack(self.0.map(|x| -x))
    }
}

impl<T: Real, const W: usize> Lanes<T> for Pack<T, W> {
    #[inline(always)]
    fn splat(v: T) -> Self {
        Pack([v; W])
    }
}

/// Density and momentum Σf_i, Σf_i e_i ([`crate::lattice::moments`] to round-off).
#[inline(always)]
pub fn moments<T, V: Lanes<T>>(f: &[V; Q]) -> (V, V, V) {
    moments_stored::<T, V, false>(f)
}

/// [`moments`] of the stored form (sums grouped to share terms, so they round otherwise than
/// [`crate::lattice::moments`]); `CENTRED` (f_i − w_i stored) sums opposite pairs first:
/// their centred values carry ±3 w_i e_i·u and nearly cancel, so each pair sum is exact in
/// floating point (Sterbenz 1974) and Σ(f_i − w_i) = ρ − 1, of order u², keeps its relative
/// precision instead of the round-off of O(u) partial sums.
#[inline(always)]
pub fn moments_stored<T, V: Lanes<T>, const CENTRED: bool>(f: &[V; Q]) -> (V, V, V) {
    if CENTRED {
        let rho = f[0] + (((f[1] + f[3]) + (f[2] + f[4])) + ((f[5] + f[7]) + (f[6] + f[8])));
        let (d57, d68) = (f[5] - f[7], f[6] - f[8]);
        (rho, (f[1] - f[3]) + (d57 - d68), (f[2] - f[4]) + (d57 + d68))
    } else {
        // East, west, north and south columns shared by the three sums: 14 additions, not 18.
        let (east, west) = (f[1] + f[5] + f[8], f[3] + f[6] + f[7]);
        let (north, south) = (f[2] + f[5] + f[6], f[4] + f[7] + f[8]);
        (((f[0] + f[2]) + f[4]) + (east + west), east - west, north - south)
    }
}

/// The opposite pairs (i, ī), axes first.
pub const PAIRS: [(usize, usize); 4] = [(1, 3), (2, 4), (5, 7), (6, 8)];

/// The Guo source S_i = w_i [3 (e_i·F − u·F) + 9 (e_i·u)(e_i·F)], bitwise as
/// [`super::forcing::guo_source`] for finite u.
#[inline(always)]
pub fn guo_source<T: Real, V: Lanes<T>>(ux: V, uy: V, fx: T, fy: T) -> [V; Q] {
    let g = GuoSource::<T, V>::new(ux, uy, fx, fy);
    let mut s = [g.rest(); Q];
    each_pair!((k, i, j) => (s[i], s[j]) = g.pair(k));
    s
}

/// The Guo source one opposite pair at a time; F is uniform, so e_i·F is computed once per
/// step.
#[derive(Clone, Copy)]
pub struct GuoSource<T, V> {
    ux: V,
    uy: V,
    uf: V,
    ef: [T; Q],
}

impl<T: Real, V: Lanes<T>> GuoSource<T, V> {
    #[inline(always)]
    pub fn new(ux: V, uy: V, fx: T, fy: T) -> Self {
        let e = crate::lattice::E;
        let ef = std::array::from_fn(|i| T::from_f64(e[i][0] as f64) * fx + T::from_f64(e[i][1] as f64) * fy);
        Self { ux, uy, uf: ux * V::splat(fx) + uy * V::splat(fy), ef }
    }

    /// S_0: 9 (e_0·u)(e_0·F) is a signed zero, which leaves the sum unchanged.
    #[inline(always)]
    pub fn rest(&self) -> V {
        let c = |x: f64| V::splat(T::from_f64(x));
        c(W[0]) * (c(3.0) * (V::splat(self.ef[0]) - self.uf))
    }

    /// (S_i, S_ī) of `PAIRS[k]`.
    #[inline(always)]
    pub fn pair(&self, k: usize) -> (V, V) {
        let c = |x: f64| V::splat(T::from_f64(x));
        let (i, j) = PAIRS[k];
        let eu = match k {
            0 => self.ux,
            1 => self.uy,
            2 => self.ux + self.uy,
            _ => self.uy - self.ux,
        };
        // (9 (−e·u))(−e·F) = (9 e·u)(e·F) exactly.
        let t = c(9.0) * eu * V::splat(self.ef[i]);
        let si = c(W[i]) * (c(3.0) * (V::splat(self.ef[i]) - self.uf) + t);
        let sj = c(W[j]) * (c(3.0) * (V::splat(self.ef[j]) - self.uf) + t);
        (si, sj)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::forcing;
    use crate::lattice;

    /// Velocities from rest to near the sound speed, with every sign combination.
    fn velocities() -> Vec<(f64, f64)> {
        let mut v = Vec::new();
        for k in 0..400 {
            let t = k as f64 * 0.7548776662;
            v.push((0.3 * (t * 2.1).sin() * (t * 0.37).cos(), 0.3 * (t * 1.7).cos() * (t * 0.23).sin()));
        }
        v.extend([(0.0, 0.0), (0.1, 0.0), (0.0, -0.1), (0.05, 0.05), (-0.05, 0.05)]);
        v
    }

    fn check<T: Real>() {
        let t = T::from_f64;
        for (ux, uy) in velocities() {
            let (ux, uy) = (t(ux), t(uy));
            for (fx, fy) in [(1e-5, -2e-5), (3e-4, 0.0), (0.0, -1e-6), (0.0, 0.0)] {
                let (fx, fy) = (t(fx), t(fy));
                let a = guo_source::<T, T>(ux, uy, fx, fy);
                let b = forcing::guo_source(ux, uy, fx, fy);
                // Equal values; a zero source may differ in its sign only.
                assert!(a.iter().zip(&b).all(|(x, y)| x.to_f64() == y.to_f64()), "{ux:?} {uy:?} {fx:?} {fy:?}");
            }
        }
    }

    #[test]
    fn the_guo_source_rounds_as_the_textbook_formula() {
        check::<f64>();
        check::<f32>();
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // lane k of every population
    fn a_pack_computes_what_its_lanes_compute() {
        let f: [[f64; 4]; Q] = std::array::from_fn(|i| std::array::from_fn(|k| 0.1 + 0.01 * (i * 4 + k) as f64));
        let packs: [Pack<f64, 4>; Q] = f.map(Pack);
        let (r, jx, jy) = moments::<f64, _>(&packs);
        let s = guo_source::<f64, _>(jx / r, jy / r, 1e-4, -2e-4);
        for k in 0..4 {
            let g: [f64; Q] = std::array::from_fn(|i| f[i][k]);
            let (rk, jxk, jyk) = moments::<f64, f64>(&g);
            assert_eq!((r.0[k], jx.0[k], jy.0[k]), (rk, jxk, jyk));
            let (tr, tx, ty) = lattice::moments(&g);
            assert!((rk - tr).abs() < 1e-15 && (jxk - tx).abs() < 1e-15 && (jyk - ty).abs() < 1e-15);
            let e = guo_source::<f64, f64>(jxk / rk, jyk / rk, 1e-4, -2e-4);
            assert!((0..Q).all(|i| s[i].0[k].to_bits() == e[i].to_bits()));
        }
    }
}
