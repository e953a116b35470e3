//! Bad parameters are typed errors, never panics.

use solver::particles::{
    damping_ratio_from_restitution, ContactParams, DemError, DemParams, DemSystem, Disc, ExternalLoad, Vector, Wall,
};

fn bad_parameter(result: Result<impl std::fmt::Debug, DemError>, expected: &str) {
    match result {
        Err(e @ DemError::InvalidParameter { name, .. }) => {
            assert_eq!(name, expected);
            assert!(e.to_string().contains(expected));
        }
        other => panic!("expected an error for `{expected}`, got {other:?}"),
    }
}

fn contact() -> ContactParams {
    ContactParams::new(1e5, 1e4, 0.1, 0.1, 0.3).unwrap()
}

#[test]
fn disc_and_wall_constructors_reject_bad_values() {
    let o = Vector::zeros();
    bad_parameter(Disc::new(o, 0.0, 1000.0), "radius");
    bad_parameter(Disc::new(o, -1.0, 1000.0), "radius");
    bad_parameter(Disc::new(o, f64::NAN, 1000.0), "radius");
    bad_parameter(Disc::new(o, 1.0, 0.0), "density");
    bad_parameter(Disc::new(o, 1.0, f64::INFINITY), "density");
    bad_parameter(Disc::new(Vector::new(f64::NAN, 0.0), 1.0, 1.0), "position.x");
    bad_parameter(Disc::new(o, 1.0, 1.0).unwrap().with_thickness(0.0), "thickness");
    bad_parameter(Disc::new(o, 1.0, 1.0).unwrap().with_velocity(Vector::new(0.0, f64::NAN)), "velocity.y");
    bad_parameter(Wall::new(o, Vector::zeros()), "wall.normal");
    assert!(Wall::channel(1.0, 1.0).is_err());
    assert!(Wall::rectangle(o, Vector::new(-1.0, 1.0)).is_err());
}

#[test]
fn contact_parameters_reject_bad_values() {
    bad_parameter(ContactParams::new(-1.0, 0.0, 0.0, 0.0, 0.0), "normal_stiffness");
    bad_parameter(ContactParams::new(1.0, -1.0, 0.0, 0.0, 0.0), "tangential_stiffness");
    bad_parameter(ContactParams::new(1.0, 0.0, -1.0, 0.0, 0.0), "normal_damping");
    bad_parameter(ContactParams::new(1.0, 0.0, 0.0, f64::NAN, 0.0), "tangential_damping");
    bad_parameter(ContactParams::new(1.0, 0.0, 0.0, 0.0, -0.1), "friction");
    bad_parameter(ContactParams::from_restitution(1.0, 1.0, 0.0, 0.1, 1.0), "restitution");
    bad_parameter(ContactParams::from_restitution(1.0, 1.0, 1.5, 0.1, 1.0), "restitution");
    bad_parameter(ContactParams::from_restitution(1.0, 1.0, 0.5, 0.1, 0.0), "effective_mass");
    bad_parameter(damping_ratio_from_restitution(-0.5), "restitution");
    assert_eq!(damping_ratio_from_restitution(1.0), Ok(0.0));
}

#[test]
fn system_rejects_bad_parameters_and_inputs() {
    let params = DemParams::new(contact());
    bad_parameter(DemSystem::new(vec![], vec![], params.with_fluid_density(-1.0)), "fluid_density");
    bad_parameter(DemSystem::new(vec![], vec![], params.with_global_damping(-1.0, 0.0)), "global_damping");
    bad_parameter(DemSystem::new(vec![], vec![], params.with_gravity(Vector::new(0.0, f64::NAN))), "gravity.y");
    let disc = Disc::new(Vector::zeros(), 1e-3, 1000.0).unwrap();
    let mut system = DemSystem::new(vec![disc], vec![], params).unwrap();
    assert_eq!(system.advance(1e-3, 0, &[]), Err(DemError::ZeroSubsteps));
    bad_parameter(system.step(0.0, &[]), "dt");
    bad_parameter(system.step(f64::NAN, &[]), "dt");
    bad_parameter(system.advance(-1.0, 3, &[]), "dt_total");
    assert_eq!(system.step(1e-6, &[ExternalLoad::ZERO; 2]), Err(DemError::LoadCount { expected: 1, found: 2 }));
    let mut bad = params;
    bad.wall_contact.friction = -1.0;
    bad_parameter(system.set_params(bad), "friction");
}

#[test]
fn divergence_is_reported_not_a_panic() {
    // A stiff disc squeezed in a channel narrower than itself, stepped far above the
    // stability limit: the half-plane walls always push back, the oscillation grows to ∞.
    let a = Disc::new(Vector::new(0.0, 0.7e-3), 1e-3, 1000.0).unwrap();
    let contact = ContactParams::new(1e9, 0.0, 0.0, 0.0, 0.0).unwrap();
    let walls = Wall::channel(0.0, 1.5e-3).unwrap().to_vec();
    let mut system = DemSystem::new(vec![a], walls, DemParams::new(contact)).unwrap();
    let dt = 100.0 * system.critical_time_step();
    let outcome = (0..100_000).find_map(|_| system.step(dt, &[]).err());
    match outcome {
        Some(e @ DemError::Diverged { .. }) => println!("{e}"),
        other => panic!("expected divergence, got {other:?}"),
    }
    // A non-finite external load is caught the same way.
    let c = Disc::new(Vector::zeros(), 1e-3, 1000.0).unwrap();
    let mut single = DemSystem::new(vec![c], vec![], DemParams::new(contact)).unwrap();
    let load = ExternalLoad::new(Vector::new(f64::NAN, 0.0), 0.0);
    assert!(matches!(single.step(1e-6, &[load]), Err(DemError::Diverged { disc: 0, .. })));
}
