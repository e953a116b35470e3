//! Buoyancy-reduced weight (ρ_s − ρ_f) V g: a neutrally buoyant disc feels no gravity, and a
//! free disc falls with acceleration (1 − ρ_f/ρ_s) g — exact for velocity Verlet with a
//! constant force, so checked to 1e-12 relative.

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Vector};

fn falling(density: f64, fluid_density: f64) -> DemSystem {
    let disc = Disc::new(Vector::new(0.1, 0.2), 2e-3, density).unwrap();
    let contact = ContactParams::new(1e5, 0.0, 0.0, 0.0, 0.0).unwrap();
    let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -9.81)).with_fluid_density(fluid_density);
    DemSystem::new(vec![disc], vec![], params).unwrap()
}

#[test]
fn neutrally_buoyant_disc_does_not_move() {
    let mut system = falling(1000.0, 1000.0);
    system.advance(0.5, 5000, &[]).unwrap();
    let d = &system.discs()[0];
    assert_eq!(d.velocity, Vector::zeros());
    assert_eq!(d.position, Vector::new(0.1, 0.2));
}

#[test]
fn free_fall_acceleration_is_reduced_by_buoyancy() {
    for (rho_s, rho_f) in [(2500.0, 0.0), (2500.0, 1000.0), (1200.0, 1000.0), (800.0, 1000.0)] {
        let mut system = falling(rho_s, rho_f);
        let (t, steps) = (0.3, 3000);
        system.advance(t, steps, &[]).unwrap();
        let a = -(1.0 - rho_f / rho_s) * 9.81;
        let d = &system.discs()[0];
        let v_err = (d.velocity.y - a * t).abs() / (a * t).abs();
        let y_err = (d.position.y - 0.2 - 0.5 * a * t * t).abs() / (0.5 * a * t * t).abs();
        println!("rho_s/rho_f = {rho_s}/{rho_f}: v error {v_err:.1e}, y error {y_err:.1e}");
        assert!(v_err < 1e-12 && y_err < 1e-12);
        assert_eq!(d.velocity.x, 0.0);
    }
}
