//! The Noble–Torczynski partially saturated method (PSM): how discs and the lattice-Boltzmann
//! fluid act on each other.
//!
//! - [`solid_fraction`]: the exact area of a disc inside a square cell (closed form), the
//!   solid fraction ε of each covered cell.
//! - [`solid_map`]: the covered cells of all discs, updated per disc (only the discs that
//!   moved) and grouped by node.
//! - [`psm`]: the overlay that re-collides covered cells with
//!   f⁺ = f + (1 − B) Ω^f + B Ω^s (weightings B = ε(τ−½)/((1−ε)+(τ−½)) or B = ε; solid
//!   collisions SC1 — Eq. 9 of the implemented paper, see reference-data/README.md —, SC2, SC3) and sums the hydrodynamic force
//!   F = −Σ B Σ_i Ω_i^s e_i and torque T = Σ (x − X) × F_cell on each disc.
//!
//! - [`moving_bounce_back`] and [`refill`]: the alternative, second-order coupling —
//!   interpolated bounce-back on the moving disc surfaces, the Galilean-invariant
//!   momentum-exchange force (Wen et al. 2014) and refilling of uncovered nodes.
//!
//! Everything here is in lattice units (Δx = Δt = 1, ρ_f = 1) per unit depth; the simulation
//! converts to SI with [`UnitSystem::force_to_si`](crate::units::UnitSystem::force_to_si) and
//! [`torque_to_si`](crate::units::UnitSystem::torque_to_si), times the DEM thickness t.
//!
//! # Moving discs
//! [`PartiallySaturatedCells`] holds the options and the solid map. Each fluid step:
//! ```text
//! psm.update_map(&discs, fluid.layout());                      // (4) of the previous cycle
//! fluid.step_with(|s, d, l, op| psm.collide(&discs, s, d, l, op, force))?;  // (1) + (2)
//! let loads = psm.loads();                                     // then (3): DEM sub-steps
//! ```
//! Only the cells of each disc's bounding box are visited; a scene without particles never
//! builds any of this.
//!
//! # Fixed obstacles
//! [`FixedDiscs`] is the entry point for obstacles treated by PSM (e.g. a cylinder in a
//! channel): discs with zero velocity that never move, whose map is built once and whose
//! force and torque are reported after every step:
//! ```text
//! let mut cylinder = FixedDiscs::new(&[(center, radius)], PsmParams::default(), fluid.layout(), [false, false]);
//! fluid.step_with(|s, d, l, op| cylinder.collide(s, d, l, op, force))?;
//! let drag = cylinder.loads()[0].force[0];                     // lattice units per unit depth
//! ```
//! Pass `force = fluid.force().map(|f| (T::from_f64(f[0]), T::from_f64(f[1])))` when the fluid
//! has a body force (Guo forcing is then applied in the covered cells' fluid part too), `None`
//! otherwise.

pub mod discs;
pub mod moving_bounce_back;
pub mod options;
pub mod psm;
mod psm_nodes;
pub mod refill;
pub mod solid_fraction;
pub mod solid_map;

pub use discs::{CoupledDiscs, CouplingError};
pub use moving_bounce_back::MovingBounceBack;
pub use psm::{
    relaxation_time, weighting, CoveredCell, FixedDiscs, HydrodynamicLoad, PartiallySaturatedCells, PsmParams,
    SolidCollision, SolidDisc, SolidMap, Weighting,
};
pub use refill::RefillStats;
pub use solid_fraction::{cell_fraction, disc_rectangle_area};
