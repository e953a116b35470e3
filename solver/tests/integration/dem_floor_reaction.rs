//! The floor's reaction the DEM records (`DemSystem::wall_reaction`): under a small pile at
//! rest it balances the buoyancy-reduced weight Σ (ρ_s − ρ_f) V g (static equilibrium), and a
//! wall nothing touches carries nothing.

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Vector, Wall};

#[test]
fn the_floor_carries_the_buoyancy_reduced_weight_of_a_pile_at_rest() {
    let (r, rho_s, rho_f, g) = (0.005, 2500.0, 1000.0, 9.81);
    // Two discs on the floor a little apart, a third on top of them.
    let discs = vec![
        Disc::new(Vector::new(0.0, r), r, rho_s).unwrap(),
        Disc::new(Vector::new(2.2 * r, r), r, rho_s).unwrap(),
        Disc::new(Vector::new(1.1 * r, r + 2.1 * r), r, rho_s).unwrap(),
    ];
    let m = discs[0].mass();
    let k = 1e6;
    // Critically damped pairs and a global damping so that the pile comes to rest.
    let contact = ContactParams::new(k, 0.0, 2.0 * (k * m).sqrt(), 0.0, 0.0).unwrap();
    let params = DemParams::new(contact)
        .with_gravity(Vector::new(0.0, -g))
        .with_fluid_density(rho_f)
        .with_global_damping(0.5 * (k * m).sqrt(), 0.0);
    let walls = vec![
        Wall::new(Vector::new(-4.0 * r, 0.0), Vector::new(1.0, 0.0)).unwrap(),
        Wall::new(Vector::zeros(), Vector::new(0.0, 1.0)).unwrap(),
    ];
    let mut dem = DemSystem::new(discs, walls, params).unwrap();
    let dt = dem.critical_time_step() / 20.0;
    for _ in 0..200 {
        dem.advance(2000.0 * dt, 2000, &[]).unwrap();
    }
    let floor = dem.wall_with_normal(Vector::new(0.0, 1.0)).unwrap();
    let weight: f64 = dem.discs().iter().map(|d| (d.density() - rho_f) * d.volume() * g).sum();
    let reaction = dem.wall_reaction(floor);
    assert!(dem.discs().iter().all(|d| d.velocity.norm() < 1e-9), "not at rest");
    // At rest the balance is exact to round-off.
    assert!((reaction.y - weight).abs() < 1e-9 * weight, "{} vs {weight}", reaction.y);
    assert!(reaction.x.abs() < 1e-9 * weight);
    // The side wall is not touched (the pile stands 4 radii from it).
    assert_eq!(dem.wall_reaction(0), Vector::zeros());
}
