//! Sub-cycling: `advance(Δt, n, load)` is exactly n calls of `step(Δt/n, load)` (bitwise), with
//! a held external load, friction, walls and many contacts.

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, ExternalLoad, Vector, Wall};

fn packed_box() -> DemSystem {
    let mut discs = Vec::new();
    for k in 0..24 {
        let (i, j) = ((k % 6) as f64, (k / 6) as f64);
        let r = 1.0e-3 * (1.0 + 0.1 * ((k * 7 % 5) as f64));
        let disc = Disc::new(Vector::new(2.5e-3 * (i + 1.0), 2.4e-3 * (j + 1.0)), r, 2500.0)
            .unwrap()
            .with_velocity(Vector::new(0.05 * (k as f64).sin(), -0.05))
            .unwrap();
        discs.push(disc);
    }
    let walls = Wall::rectangle(Vector::zeros(), Vector::new(17.5e-3, 30e-3)).unwrap();
    let contact = ContactParams::from_restitution(1e5, 3e4, 0.5, 0.4, 4e-3).unwrap();
    let params = DemParams::new(contact)
        .with_gravity(Vector::new(0.0, -9.81))
        .with_fluid_density(1000.0)
        .with_global_damping(1e-3, 1e-9);
    DemSystem::new(discs, walls.to_vec(), params).unwrap()
}

#[test]
fn advance_equals_repeated_steps_bitwise() {
    let mut a = packed_box();
    let mut b = a.clone();
    let loads: Vec<ExternalLoad> =
        (0..24).map(|k| ExternalLoad::new(Vector::new(1e-3 * (k as f64).cos(), 2e-3), 1e-7 * k as f64)).collect();
    let (dt_outer, n) = (1e-4, 10usize);
    let mut contacts_seen = 0;
    for _ in 0..200 {
        let merged = a.advance(dt_outer, n, &loads).unwrap();
        let mut reference = solver::particles::StepStats::EMPTY;
        for _ in 0..n {
            reference = reference.merge(b.step(dt_outer / n as f64, &loads).unwrap());
        }
        assert_eq!(merged, reference);
        contacts_seen = contacts_seen.max(merged.max_contacts);
    }
    assert!(contacts_seen > 10, "the discs must collide ({contacts_seen})");
    for (x, y) in a.discs().iter().zip(b.discs()) {
        assert_eq!(x, y, "sub-cycled and stepped runs differ");
    }
    assert_eq!(a.step_count(), b.step_count());
    println!("2000 steps, up to {contacts_seen} contacts: bitwise identical");
}
