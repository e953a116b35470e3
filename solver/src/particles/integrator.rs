//! Velocity Verlet (kick–drift–kick) for discs.
//!
//! One step of size Δt with force F(x, v) and held external load F_ext:
//! 1. kick:  v^{n+½} = v^n + (Δt/2) (F^n + F_ext)/m
//! 2. drift: x^{n+1} = x^n + Δt v^{n+½}
//! 3. F^{n+1} = F(x^{n+1}, v^{n+½}) — velocity-dependent forces (contact dashpots, global
//!    damping) use the *half-step* velocity, so the scheme is second order for positions and
//!    conservative forces, first order in the dissipative terms.
//! 4. kick:  v^{n+1} = v^{n+½} + (Δt/2) (F^{n+1} + F_ext)/m
//!
//! The same for the angle and angular velocity with torque / moment of inertia. Fixed and
//! removed discs are never moved.

use super::{Disc, Vector};

/// Half a velocity update: v += (Δt/2) F/(m + m_v), ω += (Δt/2) T/(I + I_v), with the disc's
/// virtual mass m_v and inertia I_v (0 unless set, see [`Disc::with_virtual_mass`]).
pub(crate) fn kick(disc: &mut Disc, force: Vector, torque: f64, half_dt: f64) {
    if !disc.is_moving() {
        return;
    }
    disc.velocity += force * (half_dt / (disc.mass() + disc.virtual_mass()));
    disc.angular_velocity += torque * (half_dt / (disc.moment_of_inertia() + disc.virtual_inertia()));
}

/// A position update with the current (half-step) velocity: x += Δt v, θ += Δt ω.
pub(crate) fn drift(disc: &mut Disc, dt: f64) {
    if !disc.is_moving() {
        return;
    }
    disc.position += disc.velocity * dt;
    disc.angle += disc.angular_velocity * dt;
}
