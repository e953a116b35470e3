//! A rigid uniform disc: the DEM particle.

use super::error::{finite, positive, DemError};
use super::Vector;
use std::f64::consts::PI;

/// A rigid, uniform circular disc moving in the plane.
///
/// Units are SI. The disc is a cylinder of out-of-plane `thickness` t (m, default 1 m), so
/// m = ρ π r² t (kg) and I = m r²/2 (kg·m²). With the default t = 1 m every extensive quantity
/// is *per unit depth*: mass in kg/m, force in N/m, torque in N·m/m — the units in which a 2D
/// lattice-Boltzmann fluid delivers hydrodynamic loads. With another t, forces are in N for the
/// whole disc and contact stiffnesses ([`ContactParams`](super::ContactParams)) must be given
/// for that thickness too.
///
/// Angles and angular velocities are counter-clockwise positive (rad, rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct Disc {
    /// Centre position (m).
    pub position: Vector,
    /// Centre velocity (m/s).
    pub velocity: Vector,
    /// Orientation (rad, counter-clockwise).
    pub angle: f64,
    /// Angular velocity (rad/s, counter-clockwise).
    pub angular_velocity: f64,
    radius: f64,
    density: f64,
    thickness: f64,
    mass: f64,
    inertia: f64,
    fixed: bool,
    removed: bool,
    /// Virtual mass per volume C_V ρ_f (kg/m³).
    virtual_density: f64,
}

impl Disc {
    /// A disc at rest at `position` (m) with `radius` (m, > 0) and `density` (kg/m³, > 0), of
    /// unit thickness (quantities per unit depth).
    pub fn new(position: Vector, radius: f64, density: f64) -> Result<Self, DemError> {
        finite("position.x", position.x)?;
        finite("position.y", position.y)?;
        let radius = positive("radius", radius)?;
        let density = positive("density", density)?;
        let mut disc = Disc {
            position,
            velocity: Vector::zeros(),
            angle: 0.0,
            angular_velocity: 0.0,
            radius,
            density,
            thickness: 1.0,
            mass: 0.0,
            inertia: 0.0,
            fixed: false,
            removed: false,
            virtual_density: 0.0,
        };
        disc.update_mass();
        Ok(disc)
    }

    /// The same disc with out-of-plane thickness `thickness` (m, > 0); mass and inertia scale with it.
    pub fn with_thickness(mut self, thickness: f64) -> Result<Self, DemError> {
        self.thickness = positive("thickness", thickness)?;
        self.update_mass();
        Ok(self)
    }

    /// The same disc moving with `velocity` (m/s).
    pub fn with_velocity(mut self, velocity: Vector) -> Result<Self, DemError> {
        finite("velocity.x", velocity.x)?;
        finite("velocity.y", velocity.y)?;
        if !self.fixed {
            self.velocity = velocity;
        }
        Ok(self)
    }

    /// The same disc spinning at `angular_velocity` (rad/s, counter-clockwise).
    pub fn with_angular_velocity(mut self, angular_velocity: f64) -> Result<Self, DemError> {
        finite("angular_velocity", angular_velocity)?;
        if !self.fixed {
            self.angular_velocity = angular_velocity;
        }
        Ok(self)
    }

    /// The same disc, fixed in space: it never moves (its velocities are set to zero), it still
    /// pushes on the discs that touch it, and it behaves as infinitely heavy in contacts.
    pub fn fixed(mut self) -> Self {
        self.fixed = true;
        self.velocity = Vector::zeros();
        self.angular_velocity = 0.0;
        self
    }

    /// The same disc with a virtual mass `coefficient` × ρ_f V (kg) and virtual moment of
    /// inertia `coefficient` × ρ_f V r²/2 (kg·m²) for a fluid of density `fluid_density`
    /// (kg/m³): the stabilisation of an explicitly coupled light particle of Schwarz, Kempe &
    /// Fröhlich (2015, J. Comput. Phys. 281), (m + m_v) dU/dt = F + m_v a_lagged, see
    /// [`DemSystem::advance`](super::DemSystem::advance). 0 (the default) switches it off.
    pub fn with_virtual_mass(mut self, coefficient: f64, fluid_density: f64) -> Result<Self, DemError> {
        let c = super::error::non_negative("virtual_mass.coefficient", coefficient)?;
        let rho = super::error::non_negative("fluid_density", fluid_density)?;
        self.virtual_density = c * rho;
        Ok(self)
    }

    /// The virtual mass m_v = C_V ρ_f V (kg; 0 unless set by
    /// [`with_virtual_mass`](Self::with_virtual_mass)).
    pub fn virtual_mass(&self) -> f64 {
        self.virtual_density * self.volume()
    }

    /// The virtual moment of inertia I_v = m_v r²/2 (kg·m²).
    pub fn virtual_inertia(&self) -> f64 {
        0.5 * self.virtual_mass() * self.radius * self.radius
    }

    /// Removes the virtual mass (the bare explicit coupling; the light-disc study measures it).
    pub fn clear_virtual_mass(&mut self) {
        self.virtual_density = 0.0;
    }

    fn update_mass(&mut self) {
        self.mass = self.density * self.volume();
        self.inertia = 0.5 * self.mass * self.radius * self.radius;
    }

    /// Radius r (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Density ρ_s (kg/m³).
    pub fn density(&self) -> f64 {
        self.density
    }

    /// Out-of-plane thickness t (m).
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// Volume V = π r² t (m³; m²·(m of depth) per unit depth).
    pub fn volume(&self) -> f64 {
        PI * self.radius * self.radius * self.thickness
    }

    /// Mass m = ρ π r² t (kg; kg/m per unit depth).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Moment of inertia about the centre, I = m r²/2 (kg·m²).
    pub fn moment_of_inertia(&self) -> f64 {
        self.inertia
    }

    /// Whether the disc is fixed in space.
    pub fn is_fixed(&self) -> bool {
        self.fixed
    }

    /// Whether the disc has left the domain through an open side (see
    /// [`Outlet`](super::Outlet)): it is then never moved and touches nothing.
    pub fn is_removed(&self) -> bool {
        self.removed
    }

    /// Marks the disc as having left the domain.
    pub(crate) fn remove(&mut self) {
        self.removed = true;
    }

    /// Whether the DEM moves the disc: neither fixed nor removed.
    pub fn is_moving(&self) -> bool {
        !self.fixed && !self.removed
    }

    /// Translational plus rotational kinetic energy ½ m v² + ½ I ω² (J); 0 for a fixed or a
    /// removed disc.
    pub fn kinetic_energy(&self) -> f64 {
        if !self.is_moving() {
            return 0.0;
        }
        0.5 * self.mass * self.velocity.norm_squared()
            + 0.5 * self.inertia * self.angular_velocity * self.angular_velocity
    }

    /// Velocity (m/s) of the material point of the disc at `point` (m): v + ω × (p − x).
    pub fn velocity_at(&self, point: Vector) -> Vector {
        let r = point - self.position;
        self.velocity + self.angular_velocity * Vector::new(-r.y, r.x)
    }

    /// Whether position, velocity, angle and angular velocity are all finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.angle.is_finite()
            && self.angular_velocity.is_finite()
    }
}
