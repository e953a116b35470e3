//! Discs touch the scene's fixed obstacles and sliding walls with the walls' contact law:
//! a disc dropped on a cylinder or a block comes to rest on it with the overlap of
//! its weight, m g / k_n, far below 1 % of its radius; a disc on a moving floor is dragged
//! until it rolls without slipping at a third of the floor's speed.

use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Obstacle, Vector, Wall};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

const RADIUS: f64 = 4e-3; // m
const DENSITY: f64 = 2500.0; // kg/m³
const KN: f64 = 1e5; // N/m per unit depth
const G: f64 = 9.81; // m/s²

/// A dry disc at `start` falling onto `obstacle`, run for `seconds`; returns the system.
fn drop_on(obstacle: Obstacle, start: Vector, seconds: f64) -> DemSystem {
    let disc = Disc::new(start, RADIUS, DENSITY).unwrap();
    let contact = ContactParams::from_restitution(KN, 0.5 * KN, 0.3, 0.5, disc.mass()).unwrap();
    let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -G));
    let mut system = DemSystem::new(vec![disc], vec![], params).unwrap().with_obstacles(vec![obstacle]);
    let dt = system.critical_time_step() / 50.0;
    assert!(dt.is_finite(), "obstacles count for the critical step");
    system.advance(seconds, (seconds / dt).ceil() as usize, &[]).unwrap();
    system
}

/// The overlap of a disc resting on a flat or curved support, m g / k_n (m).
fn weight_overlap() -> f64 {
    DENSITY * std::f64::consts::PI * RADIUS * RADIUS * G / KN
}

#[test]
fn a_disc_dropped_on_a_cylinder_rests_on_it() {
    // The issue's case: a 4 mm disc onto a 5 mm cylinder, contact at 9 mm.
    let cylinder = Obstacle::circle(Vector::new(0.0, 0.0), 5e-3).unwrap();
    let system = drop_on(cylinder, Vector::new(0.0, 10e-3), 0.5);
    let d = &system.discs()[0];
    let distance = d.position.norm();
    let overlap = 9e-3 - distance;
    println!(
        "cylinder: centre distance {:.6} mm, overlap/r = {:.3e} (m g/k_n/r = {:.3e}), |v| = {:.2e} m/s",
        distance * 1e3,
        overlap / RADIUS,
        weight_overlap() / RADIUS,
        d.velocity.norm()
    );
    assert!(overlap > 0.0 && overlap / RADIUS < 0.01, "overlap/r = {}", overlap / RADIUS);
    assert!((overlap - weight_overlap()).abs() < 0.01 * weight_overlap(), "overlap {overlap} vs m g/k_n");
    assert!(d.velocity.norm() < 1e-6, "still moving at {} m/s", d.velocity.norm());
    assert!(d.position.x.abs() < 1e-12, "dropped on the apex, it stays there");
    let c = &system.contacts()[0];
    assert_eq!(c.a, solver::particles::Body::Obstacle(0));
    assert!((c.normal - Vector::new(0.0, 1.0)).norm() < 1e-9);
}

#[test]
fn a_disc_dropped_on_a_block_rests_on_its_top_face() {
    let block = Obstacle::rectangle(Vector::new(-0.01, -0.005), Vector::new(0.01, 0.0)).unwrap();
    let system = drop_on(block, Vector::new(0.003, 6e-3), 0.5);
    let d = &system.discs()[0];
    let overlap = RADIUS - d.position.y;
    println!(
        "block: centre height {:.6} mm, overlap/r = {:.3e}, x = {:.6} mm, |v| = {:.2e} m/s",
        d.position.y * 1e3,
        overlap / RADIUS,
        d.position.x * 1e3,
        d.velocity.norm()
    );
    assert!(overlap > 0.0 && overlap / RADIUS < 0.01, "overlap/r = {}", overlap / RADIUS);
    assert!((overlap - weight_overlap()).abs() < 0.01 * weight_overlap());
    assert!(d.velocity.norm() < 1e-6);
    assert!((d.position.x - 0.003).abs() < 1e-12);
}

#[test]
fn a_disc_beside_a_block_corner_is_pushed_away_from_the_corner() {
    // Centre beyond the top-right corner (1, 1) mm of the block, 0.5 mm from it along the
    // diagonal, radius 4 mm: the normal is the diagonal, not a face normal.
    let block = Obstacle::rectangle(Vector::new(-0.01, -0.01), Vector::new(1e-3, 1e-3)).unwrap();
    let start = Vector::new(1e-3, 1e-3) + 3.9e-3 * Vector::new(1.0, 1.0).normalize();
    let disc = Disc::new(start, RADIUS, DENSITY).unwrap();
    let contact = ContactParams::new(KN, 0.0, 0.0, 0.0, 0.0).unwrap();
    let mut system = DemSystem::new(vec![disc], vec![], DemParams::new(contact)).unwrap().with_obstacles(vec![block]);
    system.step(1e-5, &[]).unwrap();
    let v = system.discs()[0].velocity;
    assert!(v.x > 0.0 && (v.x - v.y).abs() < 1e-12 * v.norm(), "velocity {v:?} is not along the diagonal");
}

#[test]
fn a_disc_on_a_moving_floor_rolls_at_a_third_of_its_speed() {
    // Friction drags the contact point to the floor's speed U: m Δv = F Δt, I Δω = r F Δt with
    // I = m r²/2 give v = U/3, ω r = 2U/3 once v + ω r = U.
    let u = 0.1;
    let disc = Disc::new(Vector::new(0.0, RADIUS), RADIUS, DENSITY).unwrap();
    let contact = ContactParams::from_restitution(KN, 0.5 * KN, 0.3, 0.5, disc.mass()).unwrap();
    let floor = Wall::new(Vector::zeros(), Vector::new(0.0, 1.0)).unwrap().with_velocity(Vector::new(u, 0.3)).unwrap();
    assert_eq!(floor.velocity(), Vector::new(u, 0.0), "the normal part of a wall's velocity is dropped");
    let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -G));
    let mut system = DemSystem::new(vec![disc], vec![floor], params).unwrap();
    let dt = system.critical_time_step() / 50.0;
    system.advance(0.3, (0.3 / dt).ceil() as usize, &[]).unwrap();
    let d = &system.discs()[0];
    println!(
        "moving floor: v = {:.6} m/s (U/3 = {:.6}), ω r = {:.6} m/s",
        d.velocity.x,
        u / 3.0,
        d.angular_velocity * RADIUS
    );
    assert!((d.velocity.x - u / 3.0).abs() < 1e-3 * u, "v = {}", d.velocity.x);
    assert!((d.angular_velocity * RADIUS - 2.0 * u / 3.0).abs() < 1e-3 * u);
}

/// A water-like but viscous box (40 × 40 mm, Δx = 0.5 mm) with a 5 mm cylinder at its centre
/// and a 4 mm disc 1 mm above it; the north side slides at `lid` m/s.
fn cylinder_scene(lid: f64) -> String {
    format!(
        r#"{{
  "name": "disc-on-cylinder",
  "lattice": {{ "nodes": [80, 80], "dx": 5.0e-4, "dt": 2.5e-4 }},
  "duration": 0.4,
  "fluid": {{ "density": 1000.0, "viscosity": 1.0e-4 }},
  "collision": {{ "operator": "trt" }},
  "boundaries": {{ "west": {{ "type": "wall" }}, "east": {{ "type": "wall" }},
                   "south": {{ "type": "wall" }}, "north": {{ "type": "moving_wall", "velocity": [{lid}, 0.0] }} }},
  "obstacles": [ {{ "shape": "circle", "center": [0.02, 0.02], "radius": 0.005 }} ],
  "particles": [ {{ "center": [0.02, 0.030], "radius": 0.004, "density": 2500.0 }} ],
  "dem": {{ "dt": 2.5e-5, "normal_stiffness": 1.0e5, "normal_damping": 20.0, "tangential_stiffness": 5.0e4, "friction": 0.5 }},
  "gravity": [0.0, -9.81],
  "velocity_scale": 0.15,
  "output": {{ "every": 0.1, "vtk": false }}
}}"#
    )
}

#[test]
fn a_scene_disc_falling_onto_a_cylinder_in_a_fluid_rests_on_it() {
    let checked = Scene::from_json(&cylinder_scene(0.0)).unwrap().check(&Limits::default()).unwrap();
    let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
    assert_eq!(sim.particles.as_ref().unwrap().dem().obstacles().len(), 1);
    while sim.fluid.steps() < checked.derived().steps {
        sim.step().unwrap();
    }
    let d = &sim.particles.as_ref().unwrap().dem().discs()[0];
    let distance = (d.position - Vector::new(0.02, 0.02)).norm();
    let overlap = 9e-3 - distance;
    println!(
        "coupled: centre distance {:.5} mm (contact at 9 mm), overlap/r = {:.3e}, |v| = {:.2e} m/s",
        distance * 1e3,
        overlap / RADIUS,
        d.velocity.norm()
    );
    // Resting on the cylinder (overlap > 0), not held off it by the fluid: the overlap is the
    // buoyant weight's, (ρ_s − ρ_f)/ρ_s of the dry one.
    assert!(overlap > 0.0 && overlap / RADIUS < 0.01, "centre distance {distance} m");
    let buoyant = weight_overlap() * (DENSITY - 1000.0) / DENSITY;
    assert!((overlap - buoyant).abs() < 0.05 * buoyant, "overlap {overlap} vs (ρ_s − ρ_f) V g / k_n = {buoyant}");
    assert!(d.velocity.norm() < 1e-4, "still moving at {} m/s", d.velocity.norm());
}

#[test]
fn a_moving_wall_side_gives_a_sliding_dem_wall() {
    let checked = Scene::from_json(&cylinder_scene(0.01)).unwrap().check(&Limits::default()).unwrap();
    let sim = Simulation::<f64>::from_scene(&checked).unwrap();
    let dem = sim.particles.as_ref().unwrap().dem();
    let north = dem.walls().iter().find(|w| w.normal().y < -0.5).unwrap();
    assert!((north.velocity() - Vector::new(0.01, 0.0)).norm() < 1e-15, "{:?}", north.velocity());
    assert!(dem.walls().iter().filter(|w| w.normal().y > -0.5).all(|w| w.velocity() == Vector::zeros()));
}
