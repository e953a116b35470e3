//! The coupled cycle assembled from a scene (fluid step with PSM → hydrodynamic load in SI →
//! DEM sub-steps → new solid map): the example scenes build, a neutrally buoyant disc at rest
//! stays at rest, and a disc coasting through a periodic box exchanges momentum with the fluid
//! without creating or losing any (which pins the lattice → SI conversion of the force).

use solver::lattice::moments;
use solver::scene::{BoundariesSpec, BoundarySpec, Limits, Scene};
use solver::simulation::Simulation;

fn scene_file(name: &str) -> Scene {
    let path = format!("{}/../scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scene::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_paper_scenes_build_with_their_particles() {
    for (name, discs, substeps) in [("settling-paper.json", 1, 8), ("dkt-paper.json", 2, 20)] {
        let checked = scene_file(name).check(&Limits::default()).unwrap();
        assert_eq!(checked.derived().dem_substeps, substeps, "{name}");
        let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
        let p = sim.particles.as_ref().expect("particles assembled");
        assert_eq!(p.dem().discs().len(), discs);
        assert_eq!(p.dem().walls().len(), 4, "{name}: one DEM wall per wall side");
        for _ in 0..3 {
            sim.step().unwrap();
        }
        // Released from rest under buoyancy-reduced gravity: already sinking.
        assert!(sim.particles.as_ref().unwrap().dem().discs().iter().all(|d| d.velocity.y < 0.0), "{name}");
    }
}

fn periodic_box(density: f64, velocity: [f64; 2], gravity: [f64; 2]) -> Scene {
    let mut s = scene_file("dkt-paper.json");
    s.lattice.nodes = [60, 60];
    s.duration = 0.02;
    s.particles.truncate(1);
    s.particles[0].center = [0.031, 0.0287];
    s.particles[0].density = density;
    s.particles[0].velocity = velocity;
    s.particles[0].angular_velocity = 3.0;
    s.gravity = gravity;
    let p = || BoundarySpec::Periodic;
    s.boundaries = BoundariesSpec { west: p(), east: p(), south: p(), north: p() };
    s
}

#[test]
fn neutrally_buoyant_disc_at_rest_stays_at_rest() {
    let mut s = periodic_box(1000.0, [0.0, 0.0], [0.0, -9.8]);
    s.particles[0].angular_velocity = 0.0;
    let mut sim = Simulation::<f64>::from_scene(&s.check(&Limits::default()).unwrap()).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let d = &sim.particles.as_ref().unwrap().dem().discs()[0];
    // Round-off only: the speed that 100 steps of 1e-17-level lattice forces can build.
    assert!(d.velocity.norm() < 1e-13 && d.angular_velocity.abs() < 1e-11, "{:?} {}", d.velocity, d.angular_velocity);
}

/// Total momentum per unit depth (kg/s) of the fluid (SI) and the disc.
fn total_momentum(sim: &Simulation<f64>) -> [f64; 2] {
    let l = *sim.fluid.layout();
    let u = sim.units;
    let scale = u.density * u.dx * u.dx * u.dx / u.dt;
    let mut j = [0.0; 2];
    for y in 0..l.ny() {
        for x in 0..l.nx() {
            let (_, jx, jy) = moments(&sim.fluid.node_populations(x, y));
            j[0] += jx * scale;
            j[1] += jy * scale;
        }
    }
    let p = sim.particles.as_ref().unwrap().dem().momentum();
    [j[0] + p.x, j[1] + p.y]
}

#[test]
fn coasting_disc_in_a_periodic_box_conserves_total_momentum() {
    let s = periodic_box(2500.0, [0.08, -0.05], [0.0, 0.0]);
    let mut sim = Simulation::<f64>::from_scene(&s.check(&Limits::default()).unwrap()).unwrap();
    let p0 = total_momentum(&sim);
    let disc0 = sim.particles.as_ref().unwrap().dem().momentum();
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let p1 = total_momentum(&sim);
    let disc1 = sim.particles.as_ref().unwrap().dem().momentum();
    // The disc slowed down: momentum went to the fluid ...
    assert!((disc0 - disc1).norm() > 0.05 * disc0.norm(), "{disc0:?} → {disc1:?}");
    // ... and none was lost on the way.
    let err = (p1[0] - p0[0]).abs().max((p1[1] - p0[1]).abs());
    assert!(err < 1e-12 * disc0.norm(), "total momentum {p0:?} → {p1:?}");
}

/// Why scene validation refuses SC3 for moving discs: the explicit coupling is unstable. In a
/// covered cell SC3 maps j − ρu_s to −(j − ρu_s), so d = u_s − u_fluid obeys
/// d' = −(1 + 2ρ_f/ρ_s) d. The run must stop with a divergence report (step, node), not a panic,
/// and SC1 (d' = −(ρ_f/ρ_s) d) must stay well behaved on the same scene.
#[test]
fn sc3_on_a_moving_disc_diverges_and_is_reported_while_sc1_settles() {
    use solver::coupling::{CoupledDiscs, PsmParams};
    use solver::scene::{SolidCollision, Weighting};
    let checked = scene_file("settling-paper.json").check(&Limits::default()).unwrap();
    // `check` refuses SC3 for a moving disc, so the coupling is swapped after assembly.
    let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
    let sc1 = sim.particles.take().unwrap();
    let psm = PsmParams { weighting: Weighting::TauDependent, solid_collision: SolidCollision::Sc3 };
    let substeps = checked.derived().dem_substeps;
    sim.particles = Some(CoupledDiscs::new(sc1.dem().clone(), psm, [false; 2], checked.units(), 1.0, substeps, None));
    let diverged = (0..200).find_map(|k| sim.step().err().map(|e| (k, e.to_string())));
    let (k, message) = diverged.expect("SC3 on a moving disc should diverge within 200 steps");
    // Growth 1 + 2ρ_f/ρ_s = 2 per step from |d| ~ 1e-5: about 15–40 steps to reach c_s.
    assert!((5..100).contains(&k), "diverged at step {k}: {message}");
    assert!(message.contains("step") && message.contains("node"), "{message}");
    let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let v = sim.particles.as_ref().unwrap().dem().discs()[0].velocity;
    assert!(v.y < 0.0 && v.norm() < 0.05, "SC1 disc velocity {v:?} m/s");
}
