//! Set-ups shared by several test modules (each uses what it needs from `crate::support`, so a
//! file that uses only part of it leaves the rest unused).
#![allow(dead_code)]

use solver::fluid::{CollisionOperator, Fluid, Sides};
use solver::lattice::{equilibrium, Q};

/// A small deterministic generator (xorshift64*, Vigna 2016), uniform in [0, 1), so the tests
/// need no crate.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A fluid of `nx × ny` nodes with operator `op` and `sides` in a random non-equilibrium state
/// around ρ = 1, u ≈ 0.03 (lattice units): equilibria of random ρ and u, each population then
/// scaled by a random factor within ±0.5 %.
pub fn random_fluid(nx: usize, ny: usize, op: CollisionOperator<f64>, sides: &Sides, seed: u64) -> Fluid<f64> {
    let mut fluid = Fluid::<f64>::new(nx, ny, op, sides, None, None);
    let mut rng = Rng(seed);
    let mut pops = vec![[0.0; Q]; nx * ny];
    for p in pops.iter_mut() {
        let (r, ux, uy) =
            (1.0 + 0.02 * (rng.uniform() - 0.5), 0.06 * (rng.uniform() - 0.5), 0.06 * (rng.uniform() - 0.5));
        let mut f = equilibrium::<f64>(r, ux, uy);
        for fi in f.iter_mut() {
            *fi *= 1.0 + 0.01 * (rng.uniform() - 0.5);
        }
        *p = f;
    }
    fluid.initialise_populations(|x, y| pops[y * nx + x]);
    fluid
}
