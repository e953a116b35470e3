//! Time-dependent amplitudes in scenes: the body force and velocity sides follow `ramp`, `sin`
//! or `table` profiles, refused with the field named when inconsistent, and applied at the time
//! of each step's collision.

use serde_json::{json, Value};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

fn periodic_box(profile: Value) -> Value {
    json!({
        "lattice": { "nodes": [4, 4], "dx": 1.0e-3, "dt": 1.0e-3 },
        "duration": 0.2,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "body_force": [1.0e-3, 0.0],
        "body_force_profile": profile,
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "periodic" }, "north": { "type": "periodic" }
        },
        "velocity_scale": 1.0e-4,
        "output": { "every": 0.01 }
    })
}

fn refused(v: &Value) -> String {
    Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap_err().field
}

#[test]
fn a_linear_force_ramp_in_a_periodic_box_accelerates_the_fluid_by_its_exact_integral() {
    // Uniform force, no walls: u(t) = ∫₀ᵗ a(s) ds. The momentum after n steps is Σ F(t_k), k = 1…n,
    // and the velocity read from it subtracts F(t_n)/2: the trapezoidal rule, exact for a linear
    // a(t) = a₀ t / T with a(0) = 0 — so u(t_n) = a₀ t_n² / 2T to round-off, unless the force is
    // applied a step early or late (then off by a₀ t_n Δt / T).
    let (a0, ramp) = (1.0e-3, 0.1);
    let scene =
        Scene::from_json(&periodic_box(json!({"type": "table", "points": [[0.0, 0.0], [ramp, 1.0]]})).to_string())
            .unwrap();
    let checked = scene.check(&Limits::default()).unwrap();
    let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let t = sim.time();
    let exact = a0 * t * t / (2.0 * ramp);
    let u = sim.units.velocity_to_si(sim.fluid.velocity(1, 2)[0]);
    assert!(((u - exact) / exact).abs() < 1e-10, "u = {u:e}, exact {exact:e} at t = {t}");
    let one_step_off = a0 * t * sim.units.dt / ramp;
    assert!((u - exact).abs() < 1e-6 * one_step_off);
}

#[test]
fn inconsistent_profiles_are_refused_naming_the_field() {
    let mut v = periodic_box(json!({"type": "sin", "amplitude": 1.0, "period": 0.0}));
    assert_eq!(refused(&v), "body_force_profile.period");
    v["body_force"] = Value::Null;
    v["body_force_profile"] = json!({"type": "ramp", "duration": 1.0});
    assert_eq!(refused(&v), "body_force_profile");
    let mut c = periodic_box(Value::Null);
    c["boundaries"]["west"] = json!({"type": "velocity", "velocity": [1e-4, 0.0], "ramp": 1.0,
        "profile": {"type": "ramp", "duration": 1.0}});
    c["boundaries"]["east"] = json!({"type": "pressure", "density": 1000.0});
    assert_eq!(refused(&c), "boundaries.west.profile");
    c["boundaries"]["west"] = json!({"type": "velocity", "velocity": [1e-4, 0.0], "ramp": 1.0});
    c["boundaries"]["east"] = json!({"type": "velocity", "velocity": [1e-4, 0.0],
        "profile": {"type": "table", "points": [[0.0, 1.0]]}});
    assert_eq!(refused(&c), "boundaries.east");
    c["boundaries"]["east"] = json!({"type": "velocity", "velocity": [1e-4, 0.0],
        "profile": {"type": "table", "points": [[0.0, 1.0], [0.0, 2.0]]}});
    c["boundaries"]["west"] = json!({"type": "pressure", "density": 1000.0});
    assert_eq!(refused(&c), "boundaries.east.profile.points[1]");
}

#[test]
fn a_profiled_inflow_enters_the_mach_number_at_its_largest_factor() {
    let mut c = periodic_box(Value::Null);
    c["body_force"] = Value::Null;
    c["velocity_scale"] = Value::Null;
    c["boundaries"]["west"] = json!({"type": "velocity", "velocity": [0.02, 0.0],
        "profile": {"type": "sin", "amplitude": 2.0, "period": 0.05, "mean": 1.0}});
    c["boundaries"]["east"] = json!({"type": "pressure", "density": 1000.0});
    let checked = Scene::from_json(&c.to_string()).unwrap().check(&Limits::default()).unwrap();
    // 3 × 0.02 m/s at Δx/Δt = 1 m/s: lattice 0.06, Ma = 0.06 √3.
    assert!((checked.derived().mach - 0.06 * 3f64.sqrt()).abs() < 1e-12, "{}", checked.derived().mach);
}

#[test]
fn parameters_given_to_a_variant_without_any_are_refused_naming_them() {
    let parse = |v: &Value| Scene::from_json(&v.to_string()).map(|_| ()).unwrap_err().field;
    let mut v = periodic_box(Value::Null);
    v["collision"] = json!({"operator": "bgk", "magic": 0.25});
    assert_eq!(parse(&v), "collision.magic");
    v["collision"] = json!({"operator": "kbc", "s_q": 1.9});
    assert_eq!(parse(&v), "collision.s_q");
    v["collision"] = json!({"operator": "bgk"});
    v["boundaries"]["south"] = json!({"type": "wall", "velocity": [0.01, 0.0]});
    assert_eq!(parse(&v), "boundaries.south.velocity");
}
