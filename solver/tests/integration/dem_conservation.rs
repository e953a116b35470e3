//! Conservation laws of the two-disc collision.
//!
//! - Linear and angular momentum (about the origin, spin included) are conserved to round-off
//!   by velocity Verlet when the contact forces are equal and opposite and act at one common
//!   point: oblique impact with friction, sliding and damping; ≤ 1e-12 relative to Σ|m v| and
//!   Σ(|m x × v| + |I ω|).
//! - Without damping and friction the kinetic energy after the collision equals the one
//!   before, up to the O(Δt²) error of the integrator: ≤ 1e-4 relative with Δt = t_c/200.

use solver::particles::{contact_duration, ContactParams, DemParams, DemSystem, Disc, Vector};

const DENSITY: f64 = 2500.0;

fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

fn oblique_pair(contact: ContactParams) -> DemSystem {
    let a = Disc::new(Vector::new(0.30, 0.20), 1.0e-3, DENSITY)
        .unwrap()
        .with_velocity(Vector::new(0.15, 0.02))
        .unwrap()
        .with_angular_velocity(40.0)
        .unwrap();
    let b = Disc::new(Vector::new(0.30 + 2.6e-3, 0.20 + 1.1e-3), 1.5e-3, 1.3 * DENSITY)
        .unwrap()
        .with_velocity(Vector::new(-0.10, -0.01))
        .unwrap()
        .with_angular_velocity(-25.0)
        .unwrap();
    DemSystem::new(vec![a, b], vec![], DemParams::new(contact)).unwrap()
}

#[test]
fn momentum_conserved_in_an_oblique_frictional_collision() {
    let m_eff = 3.0e-3;
    let contact = ContactParams::from_restitution(1e5, 4e4, 0.6, 0.3, m_eff).unwrap();
    let mut system = oblique_pair(contact);
    let tc = contact_duration(m_eff, contact.normal_stiffness, contact.normal_damping);
    let dt = tc / 100.0;

    let p0 = system.momentum();
    let l0 = system.angular_momentum(Vector::zeros());
    let p_scale: f64 = system.discs().iter().map(|d| d.mass() * d.velocity.norm()).sum();
    let l_scale: f64 = system
        .discs()
        .iter()
        .map(|d| (d.mass() * cross(d.position, d.velocity)).abs() + (d.moment_of_inertia() * d.angular_velocity).abs())
        .sum();
    let spin_before = system.discs()[0].angular_velocity;

    let (mut touched, mut slid) = (false, false);
    let (mut worst_p, mut worst_l) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let stats = system.step(dt, &[]).unwrap();
        touched |= stats.contacts > 0;
        slid |= system.contacts().iter().any(|c| c.force.sliding);
        worst_p = worst_p.max((system.momentum() - p0).norm() / p_scale);
        worst_l = worst_l.max((system.angular_momentum(Vector::zeros()) - l0).abs() / l_scale);
    }
    println!("max relative change: momentum {worst_p:.2e}, angular momentum {worst_l:.2e}");
    assert!(touched && slid, "the test must exercise a sliding contact");
    assert!((system.discs()[0].angular_velocity - spin_before).abs() > 1.0, "friction must change the spin");
    assert!(worst_p <= 1e-12, "momentum drift {worst_p}");
    assert!(worst_l <= 1e-12, "angular momentum drift {worst_l}");
}

/// Relative kinetic-energy change over a frictionless, undamped oblique collision with
/// Δt = t_c/`steps_per_contact`, and the largest relative error of kinetic + elastic energy
/// during it.
fn energy_error(steps_per_contact: f64) -> (f64, f64) {
    let contact = ContactParams::new(1e5, 0.0, 0.0, 0.0, 0.0).unwrap();
    let mut system = oblique_pair(contact);
    let m_eff = {
        let d = system.discs();
        d[0].mass() * d[1].mass() / (d[0].mass() + d[1].mass())
    };
    let dt = contact_duration(m_eff, 1e5, 0.0) / steps_per_contact;
    let e0 = system.kinetic_energy();
    let mut during = 0.0f64;
    let mut touched = false;
    for _ in 0..100_000 {
        let stats = system.step(dt, &[]).unwrap();
        if stats.contacts > 0 {
            touched = true;
            let total = system.kinetic_energy() + system.elastic_energy();
            during = during.max((total - e0).abs() / e0);
        } else if touched {
            break;
        }
    }
    assert!(touched);
    ((system.kinetic_energy() - e0).abs() / e0, during)
}

#[test]
fn energy_conserved_without_damping() {
    let mut previous: Option<(f64, f64)> = None;
    for n in [50.0, 100.0, 200.0, 400.0] {
        let (after, during) = energy_error(n);
        print!("dt = t_c/{n}: |ΔE_kin|/E after = {after:.2e}, max |ΔE|/E during = {during:.2e}");
        if let Some((a, d)) = previous {
            print!("  (observed order: after {:.2}, during {:.2})", (a / after).log2(), (d / during).log2());
        }
        println!();
        previous = Some((after, during));
        if n >= 200.0 {
            assert!(after <= 1e-4, "energy change {after} at t_c/{n}");
        }
    }
}
