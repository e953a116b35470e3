//! The DEM's system-wide parameters and the external load a step holds constant.

use super::contact::ContactParams;
use super::error::{finite, non_negative, DemError};
use super::lubrication::Lubrication;
use super::Vector;

/// Hydrodynamic (or any external) load on one disc, held constant over a step and over the
/// sub-steps of [`DemSystem::advance`](super::DemSystem::advance).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalLoad {
    /// Force (N; N/m per unit depth).
    pub force: Vector,
    /// Torque about the disc's centre (N·m; N·m/m per unit depth), counter-clockwise positive.
    pub torque: f64,
}

impl ExternalLoad {
    /// No load.
    pub const ZERO: ExternalLoad = ExternalLoad { force: Vector::new(0.0, 0.0), torque: 0.0 };

    /// A load of `force` (N) and `torque` (N·m).
    pub fn new(force: Vector, torque: f64) -> Self {
        ExternalLoad { force, torque }
    }
}

/// System-wide DEM parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemParams {
    /// Gravitational acceleration g (m/s²). Discs feel the buoyancy-reduced weight
    /// (ρ_s − ρ_f) V g.
    pub gravity: Vector,
    /// Density of the surrounding fluid ρ_f (kg/m³), 0 for a dry system.
    pub fluid_density: f64,
    /// Global (translational) damping coefficient c (N·s/m): each disc feels −c v, the seed
    /// paper's Eq. 12 term. 0 by default.
    pub global_damping: f64,
    /// Global rotational damping coefficient c_r (N·m·s): each disc feels the torque −c_r ω.
    /// 0 by default.
    pub rotational_damping: f64,
    /// Contact law between two discs.
    pub disc_contact: ContactParams,
    /// Contact law between a disc and a wall.
    pub wall_contact: ContactParams,
    /// Squeeze-film correction for disc–disc and disc–wall gaps below its cut-off; none by
    /// default.
    pub lubrication: Option<Lubrication>,
}

impl DemParams {
    /// Parameters with `contact` for disc–disc and disc–wall contacts, no gravity, a dry
    /// system and no global damping.
    pub fn new(contact: ContactParams) -> Self {
        DemParams {
            gravity: Vector::zeros(),
            fluid_density: 0.0,
            global_damping: 0.0,
            rotational_damping: 0.0,
            disc_contact: contact,
            wall_contact: contact,
            lubrication: None,
        }
    }

    /// The same with gravity `gravity` (m/s²).
    pub fn with_gravity(mut self, gravity: Vector) -> Self {
        self.gravity = gravity;
        self
    }

    /// The same with fluid density `fluid_density` (kg/m³).
    pub fn with_fluid_density(mut self, fluid_density: f64) -> Self {
        self.fluid_density = fluid_density;
        self
    }

    /// The same with global damping `translational` (N·s/m) and `rotational` (N·m·s).
    pub fn with_global_damping(mut self, translational: f64, rotational: f64) -> Self {
        self.global_damping = translational;
        self.rotational_damping = rotational;
        self
    }

    /// The same with a separate disc–wall contact law.
    pub fn with_wall_contact(mut self, wall_contact: ContactParams) -> Self {
        self.wall_contact = wall_contact;
        self
    }

    /// The same with the lubrication correction `lubrication` (none: switched off).
    pub fn with_lubrication(mut self, lubrication: Option<Lubrication>) -> Self {
        self.lubrication = lubrication;
        self
    }

    /// Checks every value is finite and in range.
    pub fn validate(&self) -> Result<(), DemError> {
        finite("gravity.x", self.gravity.x)?;
        finite("gravity.y", self.gravity.y)?;
        non_negative("fluid_density", self.fluid_density)?;
        non_negative("global_damping", self.global_damping)?;
        non_negative("rotational_damping", self.rotational_damping)?;
        self.disc_contact.validate()?;
        self.wall_contact.validate()?;
        if let Some(l) = self.lubrication {
            Lubrication::new(l.viscosity, l.cutoff, l.min_gap)?;
        }
        Ok(())
    }
}
