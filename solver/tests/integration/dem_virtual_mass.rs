//! The virtual mass of a light disc (Schwarz, Kempe & Fröhlich 2015) against the instability it
//! cures: a load that carries the lagged inertia of the fluid inside the disc,
//! −ρ_f V (U^n − U^{n−1})/Δt, as a PSM disc's does, plus a linear drag −c U^n. Without the
//! virtual mass the velocity's deviation is multiplied by −ρ_f/ρ_s every step; with it the disc
//! reaches the terminal speed (ρ_s − ρ_f) V g / c, which does not depend on its inertia.

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, ExternalLoad, Vector};

/// Runs 1000 coupled steps of Δt and returns the vertical velocities.
fn run(ratio: f64, virtual_mass: bool) -> Vec<f64> {
    let (rho_f, r, g, dt) = (1000.0, 0.01, 9.8, 1e-3);
    let mut disc = Disc::new(Vector::zeros(), r, ratio * rho_f).unwrap();
    if virtual_mass {
        disc = disc.with_virtual_mass(1.0, rho_f).unwrap();
    }
    let m_f = rho_f * disc.volume();
    // Drag relaxing U over 20 steps of the fluid-displaced mass.
    let c = m_f / (20.0 * dt);
    let params = DemParams::new(ContactParams::new(1e5, 0.0, 0.0, 0.0, 0.0).unwrap())
        .with_gravity(Vector::new(0.0, -g))
        .with_fluid_density(rho_f);
    let mut dem = DemSystem::new(vec![disc], vec![], params).unwrap();
    let (mut previous, mut out) = (0.0, Vec::new());
    for _ in 0..1000 {
        let u = dem.discs()[0].velocity.y;
        let load = ExternalLoad::new(Vector::new(0.0, -m_f * (u - previous) / dt - c * u), 0.0);
        previous = u;
        // The DEM reports a disc that is no longer finite as diverged.
        if dem.advance(dt, 4, &[load]).is_err() {
            out.push(f64::NAN);
            break;
        }
        out.push(dem.discs()[0].velocity.y);
    }
    out
}

#[test]
fn a_light_disc_with_a_lagged_fluid_inertia_diverges_without_the_virtual_mass() {
    let v = run(0.5, false);
    // |−ρ_f/ρ_s| = 2 per step: no longer finite long before 1000 steps.
    assert!(v.len() < 1000 && v.last().is_some_and(|u| u.is_nan()), "{} steps, last {:?}", v.len(), v.last());
}

#[test]
fn with_the_virtual_mass_light_and_heavy_discs_reach_the_same_terminal_speed() {
    let (rho_f, r, g, dt) = (1000.0, 0.01, 9.8, 1e-3);
    let v = std::f64::consts::PI * r * r;
    let c = rho_f * v / (20.0 * dt);
    let expected = 0.5 * rho_f * v * g / c;
    let light = *run(0.5, true).last().unwrap();
    let heavy = *run(1.5, false).last().unwrap();
    // Rises at +expected, settles at −expected (the transient decays as e^{−t/(50 Δt)} at most: below 1e-8 after 1000 steps).
    assert!((light - expected).abs() < 1e-6 * expected, "{light} vs {expected}");
    assert!((heavy + expected).abs() < 1e-6 * expected, "{heavy} vs {expected}");
}
