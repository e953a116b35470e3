//! A uniform disc launched sliding without spin along a floor under gravity with Coulomb
//! friction μ: while it slides, friction μ m g decelerates it and spins it up, so the slip
//! velocity v − (−ω r) falls as v₀ − 3μg t and it rolls from t = v₀/(3μg) on, at 2v₀/3.
//! Checked within 1 % (the lever arm is r − δ/2, δ/r ≈ 1e-4, a 1e-4 effect).

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Vector, Wall};

#[test]
fn sliding_disc_starts_rolling_at_a_third_of_v0_over_mu_g() {
    let (radius, density, g, mu, v0) = (0.01, 2500.0, 9.81, 0.2, 1.0);
    let kn = 1e7; // N/m per unit depth
    let probe = Disc::new(Vector::zeros(), radius, density).unwrap();
    let m = probe.mass();
    let contact = ContactParams::from_restitution(kn, 2.0 / 7.0 * kn, 0.5, mu, m).unwrap();
    // Start at the static overlap m g / k_n, so the normal force is m g from the first step.
    let overlap = m * g / kn;
    let disc = Disc::new(Vector::new(0.0, radius - overlap), radius, density)
        .unwrap()
        .with_velocity(Vector::new(v0, 0.0))
        .unwrap();
    let floor = Wall::new(Vector::zeros(), Vector::new(0.0, 1.0)).unwrap();
    let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -g));
    let mut system = DemSystem::new(vec![disc], vec![floor], params).unwrap();

    let t_roll = v0 / (3.0 * mu * g);
    let dt = 2e-6;
    let slip = |s: &DemSystem| {
        let d = &s.discs()[0];
        d.velocity.x + d.angular_velocity * d.radius()
    };
    let mut previous = (0.0, slip(&system), v0);
    let mut onset = None;
    while system.time() < 2.0 * t_roll {
        system.step(dt, &[]).unwrap();
        let now = (system.time(), slip(&system), system.discs()[0].velocity.x);
        if onset.is_none() && now.1 <= 0.0 {
            // Linear interpolation of the zero crossing of the slip velocity.
            let f = previous.1 / (previous.1 - now.1);
            let t = previous.0 + f * (now.0 - previous.0);
            let v = previous.2 + f * (now.2 - previous.2);
            onset = Some((t, v));
        }
        previous = now;
    }
    let (t, v) = onset.expect("the disc never started rolling");
    let t_err = (t - t_roll).abs() / t_roll;
    let v_err = (v - 2.0 * v0 / 3.0).abs() / (2.0 * v0 / 3.0);
    let v_end = system.discs()[0].velocity.x;
    let end_err = (v_end - 2.0 * v0 / 3.0).abs() / (2.0 * v0 / 3.0);
    println!(
        "rolling onset t = {t:.6} s (theory {t_roll:.6} s, rel. error {t_err:.2e}), \
         speed {v:.6} m/s (rel. error {v_err:.2e}), speed at 2 t_roll {v_end:.6} (rel. error {end_err:.2e})"
    );
    assert!(t_err < 0.01, "onset time error {t_err}");
    assert!(v_err < 0.01, "onset speed error {v_err}");
    assert!(end_err < 0.01, "it keeps rolling at 2v0/3: error {end_err}");
}
