//! Rigid discs moved by the discrete element method (DEM), in SI units.
//!
//! - [`Disc`] — state of a uniform rigid disc; mass m = ρ π r² t and I = m r²/2 for an
//!   out-of-plane thickness t. **Units convention:** forces are in N for a disc of thickness
//!   t; the default t = 1 m makes every extensive quantity per unit depth (kg/m, N/m, N·m/m,
//!   J/m), which is how a 2D lattice-Boltzmann fluid delivers its forces. Contact stiffnesses
//!   and damping coefficients are then per unit depth too.
//! - [`ContactParams`] — linear spring–dashpot normal law, tangential spring with Coulomb
//!   friction (Cundall–Strack), for disc–disc and disc–wall contacts (may differ).
//! - [`Wall`] — a half-plane (a point and an inward unit normal), fixed or sliding along
//!   its line; channels have 2, boxes 4.
//! - [`Obstacle`] — a fixed circle or rectangle, touched with the walls' contact law.
//! - [`Periodicity`] — periodic axes: discs wrap, contacts use the nearest image.
//! - [`Outlet`] — an open side: a disc whose centre crosses it is removed (index kept, never
//!   moved again, touching nothing) and recorded as a [`Removal`].
//! - [`Lubrication`] — the squeeze-film force of gaps below about one lattice spacing (off by
//!   default), applied in every DEM step beside the contacts.
//! - [`neighbours`] — the contact search (sort-and-sweep on x, skipped for ≤ 1 disc).
//! - [`integrator`] — velocity Verlet (kick–drift–kick); dissipative forces use the half-step
//!   velocity.
//! - [`DemSystem`] — discs, walls, parameters and the tangential contact history; one step,
//!   sub-cycling with a held external (hydrodynamic) load, and bookkeeping (contact count,
//!   minimum gap, maximum overlap, energies, momenta).
//!
//! Gravity acts as the buoyancy-reduced weight (ρ_s − ρ_f) V g, ρ_f = [`DemParams::fluid_density`];
//! an optional global damping −c v (and −c_r ω) is the Eq. 12 term of the implemented paper (see
//! reference-data/README.md).
//!
//! ```
//! use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Vector, Wall};
//! # fn main() -> Result<(), solver::particles::DemError> {
//! let disc = Disc::new(Vector::new(0.0, 0.01), 0.005, 2500.0)?;
//! let contact = ContactParams::from_restitution(1e5, 1e5, 0.8, 0.3, disc.mass())?;
//! let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -9.81));
//! let floor = Wall::new(Vector::zeros(), Vector::new(0.0, 1.0))?;
//! let mut system = DemSystem::new(vec![disc], vec![floor], params)?;
//! let dt = system.critical_time_step() / 20.0;
//! let stats = system.advance(1e-3, (1e-3 / dt).ceil() as usize, &[])?;
//! assert!(stats.min_gap > 0.0); // still falling, never touched
//! # Ok(()) }
//! ```

pub mod contact;
pub mod disc;
pub mod error;
pub mod integrator;
pub mod lubrication;
pub mod neighbours;
pub mod obstacle;
pub mod outlet;
pub mod params;
pub mod periodic;
mod reaction;
mod surface;
pub mod system;
pub mod virtual_mass;
pub mod wall;

/// A 2D vector of `f64` (m, m/s, N, … as the context says).
pub type Vector = nalgebra::Vector2<f64>;

pub use contact::{
    contact_duration, critical_time_step, damping_ratio_from_restitution, effective_mass,
    restitution_from_damping_ratio, ContactForce, ContactParams,
};
pub use disc::Disc;
pub use error::DemError;
pub use lubrication::Lubrication;
pub use neighbours::{Neighbours, SweepAndPrune};
pub use obstacle::Obstacle;
pub use outlet::{Outlet, Removal, Side};
pub use periodic::Periodicity;
pub use system::{Body, Contact, DemParams, DemSystem, ExternalLoad, StepStats};
pub use wall::Wall;
