//! Named analytical initial fields a scene can start from, beyond a uniform velocity.

use crate::lattice::{equilibrium, CS2, E, Q, W};
use crate::scene::SceneError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// An initial fluid state (SI amplitudes; positions from the lower-left corner).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum InitialField {
    /// The Taylor–Green vortex of one wavelength per domain side, an exact decaying solution
    /// of the Navier–Stokes equations on a doubly periodic domain (Taylor & Green 1937):
    /// u = −U cos(k_x x) sin(k_y y), v = U (k_x/k_y) sin(k_x x) cos(k_y y),
    /// p = −(ρU²/4)(cos 2k_x x + (k_x/k_y)² cos 2k_y y), k = 2π/L. `amplitude` is U (m/s).
    /// The populations are the equilibrium plus the Chapman–Enskog non-equilibrium part of
    /// this field, so the start adds no first-order error.
    TaylorGreen { amplitude: f64 },
    /// The developed plane Poiseuille profile of the scene's body force g between walls on the
    /// south and north sides, u(y) = g_x y (H − y) / (2ν), at equilibrium with ρ = ρ_f: a
    /// channel that starts at its analytical state, so only the wall layer has to develop.
    Poiseuille,
}

impl InitialField {
    /// Refuses values that cannot be evaluated, and a field on sides that are not periodic.
    pub fn check(&self, all_periodic: bool) -> Result<(), SceneError> {
        match self {
            InitialField::TaylorGreen { amplitude } => {
                if !amplitude.is_finite() {
                    return Err(SceneError::new(
                        "initial_field.amplitude",
                        format!("must be finite (got {amplitude})"),
                    ));
                }
                if !all_periodic {
                    return Err(SceneError::new(
                        "initial_field",
                        "the Taylor–Green vortex needs all four sides periodic (it is periodic in x and y)",
                    ));
                }
                Ok(())
            }
            InitialField::Poiseuille => Ok(()),
        }
    }

    /// The largest speed of the field (m/s), for the Mach number.
    pub fn max_speed(&self, nodes: [usize; 2]) -> f64 {
        match self {
            InitialField::TaylorGreen { amplitude } => {
                amplitude.abs() * (1.0f64).max(nodes[1] as f64 / nodes[0] as f64)
            }
            // Set by the scene checker from the body force and the viscosity.
            InitialField::Poiseuille => 0.0,
        }
    }

    /// The post-collision populations of node (i, j) of an `nx` × `ny` lattice at relaxation
    /// time `tau`, with the amplitude `u0` already in lattice units (the Taylor–Green vortex;
    /// the Poiseuille profile depends on the body force and is set by the simulation).
    pub fn populations(&self, i: usize, j: usize, nx: usize, ny: usize, tau: f64, u0: f64) -> [f64; Q] {
        match self {
            InitialField::Poiseuille => equilibrium(1.0, 0.0, 0.0),
            InitialField::TaylorGreen { .. } => {
                let (kx, ky) = (2.0 * PI / nx as f64, 2.0 * PI / ny as f64);
                let r = kx / ky;
                let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
                let (cx, sx, cy, sy) = ((kx * x).cos(), (kx * x).sin(), (ky * y).cos(), (ky * y).sin());
                let u = -u0 * cx * sy;
                let v = u0 * r * sx * cy;
                let p = -(u0 * u0 / 4.0) * ((2.0 * kx * x).cos() + r * r * (2.0 * ky * y).cos());
                let rho = 1.0 + p / CS2;
                // ∂_a u_b of the field.
                let grad = [[u0 * kx * sx * sy, u0 * r * kx * cx * cy], [-u0 * ky * cx * cy, -u0 * r * ky * sx * sy]];
                let feq = equilibrium(rho, u, v);
                let mut f = [0.0; Q];
                for q in 0..Q {
                    let e = [E[q][0] as f64, E[q][1] as f64];
                    let mut qd = 0.0;
                    for a in 0..2 {
                        for b in 0..2 {
                            qd += e[a] * e[b] * grad[a][b];
                        }
                    }
                    // Stored populations are post-collision: f* = f^eq + (1 − 1/τ) f^neq.
                    let fneq = -tau * W[q] * rho / CS2 * qd;
                    f[q] = feq[q] + (1.0 - 1.0 / tau) * fneq;
                }
                f
            }
        }
    }
}
