//! What the walls carry: the load the discs put on each wall through their contacts (e.g. the
//! floor's reaction under a sediment bed).

use super::{Body, DemSystem, Vector};

impl DemSystem {
    /// The force (N; N/m per unit depth) wall `k` exerts on the discs through their contacts
    /// at the last force evaluation: Σ (F_n n + F_t) over the contacts with that wall (normal
    /// and tangential parts). Under a bed at rest the floor's is its reaction, which balances
    /// the discs' buoyancy-reduced weight Σ (ρ_s − ρ_f) V g less what the side walls carry by
    /// friction. With the lubrication correction the films' forces on discs not yet touching
    /// the wall count too (their pressure is carried by the wall). Zero for a wall index without
    /// contacts or films (or out of range).
    pub fn wall_reaction(&self, k: usize) -> Vector {
        self.contacts()
            .iter()
            .filter(|c| c.a == Body::Wall(k))
            .map(|c| c.force.normal * c.normal + c.force.tangential)
            .sum::<Vector>()
            + self.wall_film_force(k)
    }

    /// The index of the wall whose inward normal is `normal` (within 1e-9), e.g. (0, 1) for the
    /// floor.
    pub fn wall_with_normal(&self, normal: Vector) -> Option<usize> {
        self.walls().iter().position(|w| (w.normal() - normal).norm() < 1e-9)
    }
}
