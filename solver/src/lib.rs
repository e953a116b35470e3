//! lbdem's physics: a D2Q9 lattice-Boltzmann fluid, rigid discs moved by the discrete element
//! method, and the Noble–Torczynski partially saturated coupling between them.
//!
//! Inside the kernels everything is in lattice units (Δx = Δt = 1); [`units`] converts. The
//! DEM works in SI units per unit depth (see [`particles`]).

pub mod checkpoint;
pub mod coupling;
pub mod fluid;
pub mod grid_sequencing;
pub mod initial_field;
pub mod lattice;
mod memory;
pub mod particles;
pub mod real;
pub mod scene;
pub mod simulation;
pub mod steady;
pub mod time_profile;
pub mod units;

pub use real::Real;
