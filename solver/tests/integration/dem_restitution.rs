//! Normal impacts against the closed forms of the linear spring–dashpot.
//!
//! Without the no-tension clamp the contact is a damped harmonic oscillator that starts and
//! ends at δ = 0, so the restitution e = exp(−πζ/√(1−ζ²)) and the duration
//! t_c = π/(ω_n√(1−ζ²)) are exact. With the clamp the contact ends earlier, when
//! k_n δ + c_n dδ/dt = 0, and e is larger; for that case we compare with the exact clamped
//! solution (Schwager & Pöschel, Phys. Rev. E 75, 051304, 2007):
//! ω_d t* = π − atan(2ζ√(1−ζ²)/(1−2ζ²)), e = −δ̇(t*)/v₀. Both within 1 % with Δt = t_c/2000.

use solver::particles::{
    contact_duration, restitution_from_damping_ratio, ContactParams, DemParams, DemSystem, Disc, Vector, Wall,
};

const RADIUS: f64 = 1e-3; // m
const DENSITY: f64 = 2500.0; // kg/m³
const KN: f64 = 1e5; // N/m (per unit depth)
const E_TARGET: f64 = 0.7;

struct Measured {
    restitution: f64,
    duration: f64,
}

/// Exact clamped restitution and duration for damping ratio ζ and ω_n.
fn clamped_closed_form(zeta: f64, omega_n: f64) -> (f64, f64) {
    let s = (1.0 - zeta * zeta).sqrt();
    let omega_d = omega_n * s;
    let phase = std::f64::consts::PI - (2.0 * zeta * s / (1.0 - 2.0 * zeta * zeta)).atan();
    let t = phase / omega_d;
    let rate = (-zeta * omega_n * t).exp() * (phase.cos() - zeta / s * phase.sin());
    (-rate, t)
}

/// Runs `system` until the contact stopped pushing; the relative velocity is measured along x.
fn collide(system: &mut DemSystem, dt: f64, relative_x: impl Fn(&DemSystem) -> f64) -> Measured {
    let before = relative_x(system);
    let mut steps_in_contact = 0usize;
    let mut touched = false;
    for _ in 0..1_000_000 {
        system.step(dt, &[]).expect("step");
        // The contact lasts while it transmits a force: with the clamp the bodies separate with
        // a small residual overlap and no force.
        if system.contacts().iter().any(|c| c.force.normal != 0.0) {
            touched = true;
            steps_in_contact += 1;
        } else if touched {
            break;
        }
    }
    assert!(touched, "the bodies never touched");
    Measured { restitution: -relative_x(system) / before, duration: steps_in_contact as f64 * dt }
}

fn two_discs(no_tension: bool) -> (DemSystem, f64, f64) {
    let v0 = 0.1;
    let a = Disc::new(Vector::new(-RADIUS - 1e-5, 0.0), RADIUS, DENSITY)
        .unwrap()
        .with_velocity(Vector::new(v0, 0.0))
        .unwrap();
    let b = Disc::new(Vector::new(RADIUS + 1e-5, 0.0), RADIUS, DENSITY)
        .unwrap()
        .with_velocity(Vector::new(-v0, 0.0))
        .unwrap();
    let m_eff = a.mass() / 2.0;
    let contact = ContactParams::from_restitution(KN, 0.0, E_TARGET, 0.0, m_eff).unwrap().with_no_tension(no_tension);
    let system = DemSystem::new(vec![a, b], vec![], DemParams::new(contact)).unwrap();
    (system, m_eff, contact.normal_damping)
}

fn disc_on_wall(no_tension: bool) -> (DemSystem, f64, f64) {
    let disc = Disc::new(Vector::new(0.0, RADIUS + 1e-5), RADIUS, DENSITY)
        .unwrap()
        .with_velocity(Vector::new(0.0, -0.1))
        .unwrap();
    let m_eff = disc.mass();
    let contact = ContactParams::from_restitution(KN, 0.0, E_TARGET, 0.0, m_eff).unwrap().with_no_tension(no_tension);
    let floor = Wall::new(Vector::zeros(), Vector::new(0.0, 1.0)).unwrap();
    let system = DemSystem::new(vec![disc], vec![floor], DemParams::new(contact)).unwrap();
    (system, m_eff, contact.normal_damping)
}

fn check(label: &str, measured: Measured, expected_e: f64, expected_t: f64) {
    let e_err = (measured.restitution - expected_e).abs() / expected_e;
    let t_err = (measured.duration - expected_t).abs() / expected_t;
    println!(
        "{label}: e = {:.6} (expected {expected_e:.6}, rel. error {e_err:.2e}), \
         t_c = {:.4e} s (expected {expected_t:.4e} s, rel. error {t_err:.2e})",
        measured.restitution, measured.duration
    );
    assert!(e_err < 0.01, "{label}: restitution error {e_err}");
    assert!(t_err < 0.01, "{label}: duration error {t_err}");
}

fn run_case(label: &str, build: fn(bool) -> (DemSystem, f64, f64), rel: fn(&DemSystem) -> f64) {
    for no_tension in [false, true] {
        let (mut system, m_eff, cn) = build(no_tension);
        let zeta = cn / (2.0 * (m_eff * KN).sqrt());
        let omega_n = (KN / m_eff).sqrt();
        let tc = contact_duration(m_eff, KN, cn);
        let dt = tc / 2000.0;
        let measured = collide(&mut system, dt, rel);
        if no_tension {
            let (e, t) = clamped_closed_form(zeta, omega_n);
            // The clamp really matters at this damping: the classical formula is off by > 1 %.
            let classical = restitution_from_damping_ratio(zeta);
            assert!((e - classical) / classical > 0.01);
            check(&format!("{label}, clamped"), measured, e, t);
        } else {
            let e = restitution_from_damping_ratio(zeta);
            assert!((e - E_TARGET).abs() < 1e-12);
            check(&format!("{label}, unclamped"), measured, e, tc);
        }
    }
}

#[test]
fn head_on_collision_of_two_equal_discs() {
    run_case("two discs", two_discs, |s| s.discs()[1].velocity.x - s.discs()[0].velocity.x);
}

#[test]
fn disc_hitting_a_wall() {
    run_case("disc on wall", disc_on_wall, |s| s.discs()[0].velocity.y);
}
