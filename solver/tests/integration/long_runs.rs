//! Round-off over long runs: a periodic fluid at rest stays at rest for 10⁶ steps (f64, each
//! operator), a perturbed one decays without drifting mass beyond round-off, and mass is
//! conserved to 1e-12 relative in closed boxes with moving particles (PSM coupling with SC1
//! and SC2, DEM contacts with the walls and each other).
//!
//! Measured: BGK and TRT drift by about 1e-16 of the mass per step, always the same
//! way, as long as the density is not uniform (1e-11 after 1e5 steps of a ±1e-3 perturbation);
//! MRT keeps it below 1e-14. Over the 1500 steps of the particle boxes the drift is ≤ 1e-13.

use solver::fluid::{Bgk, CollisionOperator, Fluid, Mrt, Sides, Trt};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

fn operators(tau: f64) -> [CollisionOperator<f64>; 3] {
    [
        CollisionOperator::Bgk(Bgk::new(tau)),
        CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
        CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, 3.0 / 16.0))),
    ]
}

fn max_speed(f: &Fluid<f64>) -> f64 {
    let l = f.layout();
    let mut m: f64 = 0.0;
    for y in 0..l.ny() {
        for x in 0..l.nx() {
            let u = f.velocity(x, y);
            m = m.max(u[0].hypot(u[1]));
        }
    }
    m
}

#[test]
fn a_periodic_fluid_at_rest_stays_at_rest_for_a_million_steps() {
    for op in operators(0.51) {
        let mut fluid = Fluid::<f64>::new(8, 8, op, &Sides::periodic(), None, None);
        let m0 = fluid.total_mass();
        for _ in 0..1_000_000 {
            fluid.step().expect("a fluid at rest does not diverge");
        }
        let speed = max_speed(&fluid);
        let drift = ((fluid.total_mass() - m0) / m0).abs();
        assert!(speed <= 1e-15, "{}: |u| = {speed:e} after 1e6 steps", op.name());
        assert!(drift <= 1e-13, "{}: mass drift {drift:e}", op.name());
        for y in 0..8 {
            for x in 0..8 {
                assert!(
                    (fluid.density(x, y) - 1.0).abs() < 1e-13,
                    "{}: ρ({x},{y}) = {}",
                    op.name(),
                    fluid.density(x, y)
                );
            }
        }
    }
}

#[test]
fn a_perturbed_periodic_fluid_decays_and_keeps_its_mass() {
    for op in operators(0.55) {
        let mut fluid = Fluid::<f64>::new(16, 16, op, &Sides::periodic(), None, None);
        // A deterministic density perturbation of ±1e-3 at zero velocity.
        fluid.initialise(|x, y| (1.0 + 1e-3 * (((x * 7 + y * 13) % 11) as f64 / 5.0 - 1.0), 0.0, 0.0));
        let m0 = fluid.total_mass();
        let mut peak: f64 = 0.0;
        for k in 0..100_000 {
            fluid.step().expect("small perturbations do not diverge");
            if k % 1000 == 0 {
                peak = peak.max(max_speed(&fluid));
            }
        }
        let drift = ((fluid.total_mass() - m0) / m0).abs();
        // BGK and TRT lose about half an ulp of mass per step, systematically (their
        // equilibria sum to ρ only to round-off); MRT relaxes moments and keeps it to 1e-14.
        let bound = if op.name() == "mrt" { 1e-13 } else { 2e-16 * 100_000.0 };
        assert!(drift <= bound, "{}: mass drift {drift:e} over 1e5 steps", op.name());
        assert!(peak < 1e-3, "{}: speeds grew to {peak:e}", op.name());
        assert!(max_speed(&fluid) < 1e-9, "{}: not decayed, |u| = {:e}", op.name(), max_speed(&fluid));
    }
}

/// A closed box with two discs falling onto the bottom wall and each other.
fn box_with_discs(operator: &str, collision: &str, precision: &str) -> String {
    format!(
        r#"{{
  "lattice": {{ "nodes": [48, 48], "dx": 1.0e-4, "dt": 1.0e-3 }},
  "duration": 1.5,
  "fluid": {{ "density": 1000.0, "tau": 0.8 }},
  "collision": {{ "operator": "{operator}" }},
  "precision": "{precision}",
  "boundaries": {{ "west": {{ "type": "wall" }}, "east": {{ "type": "wall" }},
                  "south": {{ "type": "wall" }}, "north": {{ "type": "wall" }} }},
  "particles": [
    {{ "center": [0.0020, 0.0030], "radius": 0.0006, "density": 3000.0, "velocity": [0.0, -0.002] }},
    {{ "center": [0.0028, 0.0014], "radius": 0.0005, "density": 2000.0, "velocity": [-0.001, 0.0] }}
  ],
  "dem": {{ "dt": 1.0e-4, "normal_stiffness": 50.0, "normal_damping": 0.05, "tangential_stiffness": 20.0, "friction": 0.3 }},
  "coupling": {{ "solid_collision": "{collision}" }},
  "gravity": [0.0, -0.01],
  "velocity_scale": 0.005,
  "output": {{ "every": 0.1, "vtk": false }}
}}"#
    )
}

#[test]
fn mass_is_conserved_in_closed_boxes_with_particles() {
    for (op, sc) in [("bgk", "sc1"), ("trt", "sc2"), ("mrt", "sc1"), ("mrt", "sc2")] {
        let scene = Scene::from_json(&box_with_discs(op, sc, "f64")).expect("parses");
        let checked = scene.check(&Limits::default()).expect("valid");
        let mut sim = Simulation::<f64>::from_scene(&checked).expect("assembles");
        let m0 = sim.fluid.total_mass();
        let mut moved = 0.0f64;
        let start = sim.particles.as_ref().expect("particles").dem().discs()[0].position;
        while sim.fluid.steps() < checked.derived().steps {
            sim.step().expect("runs");
            let p = sim.particles.as_ref().expect("particles").dem().discs()[0].position;
            moved = moved.max((p - start).norm());
        }
        let drift = ((sim.fluid.total_mass() - m0) / m0).abs();
        assert!(moved > 1e-4, "{op}/{sc}: the disc should have moved a cell or more ({moved:e} m)");
        assert!(drift <= 1e-12, "{op}/{sc}: relative mass drift {drift:e} over {} steps", sim.fluid.steps());
    }
}
