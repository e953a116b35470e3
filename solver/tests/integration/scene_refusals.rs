//! What a coupled run does not model is refused by `check` with the field and the reason,
//! never run half-modelled.

use serde_json::{json, Value};
use solver::scene::{Limits, Scene, SceneError, MAX_STEPS};

/// The paper's settling scene (a closed channel, one disc) with `edit` applied.
fn settling_with(edit: impl FnOnce(&mut Value)) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/settling-paper.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v);
    v.to_string()
}

fn error_of(text: &str) -> SceneError {
    match Scene::from_json(text) {
        Err(e) => e,
        Ok(s) => s.check(&Limits::default()).expect_err("scene should be refused"),
    }
}

fn accepted(text: &str) {
    Scene::from_json(text).unwrap().check(&Limits::default()).unwrap();
}

#[test]
fn zero_or_negative_normal_stiffness_is_refused_with_the_reason() {
    for k in [0.0, -1.0, -2.5e6] {
        let e = error_of(&settling_with(|v| v["dem"]["normal_stiffness"] = json!(k)));
        assert_eq!(e.field, "dem.normal_stiffness", "{e}");
        assert!(e.message.contains("> 0") && e.message.contains("sinks into the floor"), "{e}");
    }
}

#[test]
fn discs_lighter_than_half_the_fluid_are_refused_unless_fixed() {
    let e = error_of(&settling_with(|v| v["particles"][0]["density"] = json!(499.0)));
    assert_eq!(e.field, "particles[0].density");
    assert!(e.message.contains("ρ_s/ρ_f ≥ 0.5") && e.message.contains("diverged below ρ_s/ρ_f = 0.913"), "{e}");
    accepted(&settling_with(|v| {
        v["particles"][0]["density"] = json!(100.0);
        v["particles"][0]["fixed"] = json!(true);
    }));
    // Light discs down to half the fluid's density run with the virtual mass (light_discs.rs).
    accepted(&settling_with(|v| v["particles"][0]["density"] = json!(500.0)));
    accepted(&settling_with(|v| v["particles"][0]["density"] = json!(1000.0)));
}

#[test]
fn a_body_force_with_particles_is_modelled_and_accepted() {
    // The buoyancy rule (particles_body_force.rs): discs feel ρ_f a Σ B of a body force a.
    accepted(&settling_with(|v| v["body_force"] = json!([0.0, -9.8])));
    accepted(&settling_with(|v| v["body_force"] = json!([0.0, 0.0])));
}

#[test]
fn open_sides_with_particles_are_outlets_and_accepted() {
    // Discs leaving through them are removed and recorded (particles_outlet.rs).
    let sides = [
        ("north", json!({"type": "pressure", "density": 1000.0})),
        ("south", json!({"type": "velocity", "velocity": [0.0, 0.01]})),
        ("east", json!({"type": "outflow", "density": 1000.0})),
    ];
    for (side, spec) in sides {
        accepted(&settling_with(|v| v["boundaries"][side] = spec.clone()));
    }
}

#[test]
fn a_disc_overlapping_an_obstacle_is_refused_and_touching_is_accepted() {
    // Disc r = 6 mm at (7.2, 378) mm; a block whose top is 1 mm above the disc's bottom.
    let e = error_of(&settling_with(|v| {
        v["obstacles"] = json!([{"shape": "rectangle", "min": [0.0, 0.3], "max": [0.018, 0.373]}]);
    }));
    assert_eq!(e.field, "particles[0].center");
    assert!(e.message.contains("obstacles[0]"), "{e}");
    accepted(&settling_with(|v| {
        v["obstacles"] = json!([{"shape": "rectangle", "min": [0.0, 0.3], "max": [0.018, 0.372]}]);
    }));
    let e = error_of(&settling_with(|v| {
        v["obstacles"] = json!([{"shape": "circle", "center": [0.0072, 0.36], "radius": 0.013}]);
    }));
    assert_eq!(e.field, "particles[0].center");
}

#[test]
fn periodic_sides_bound_the_radius_and_obstacles_must_not_cross_the_seam() {
    let periodic = |v: &mut Value| {
        v["boundaries"]["west"] = json!({"type": "periodic"});
        v["boundaries"]["east"] = json!({"type": "periodic"});
    };
    // 18 mm period: r = 6 mm ≥ 4.5 mm.
    let e = error_of(&settling_with(periodic));
    assert_eq!(e.field, "particles[0].radius");
    assert!(e.message.contains("quarter of the period"), "{e}");
    let small = |v: &mut Value| {
        periodic(v);
        v["particles"][0]["radius"] = json!(0.004);
    };
    accepted(&settling_with(small));
    let e = error_of(&settling_with(|v| {
        small(v);
        v["obstacles"] = json!([{"shape": "circle", "center": [0.017, 0.1], "radius": 0.002}]);
    }));
    assert_eq!(e.field, "obstacles[0]");
    assert!(e.message.contains("does not wrap"), "{e}");
    // Discs overlapping across the seam are refused like any overlap.
    let e = error_of(&settling_with(|v| {
        small(v);
        v["particles"] = json!([
            {"center": [0.001, 0.2], "radius": 0.002, "density": 2000.0},
            {"center": [0.0165, 0.2], "radius": 0.002, "density": 2000.0}
        ]);
    }));
    assert_eq!(e.field, "particles[1].center");
    assert!(e.message.contains("particles[0]"), "{e}");
}

#[test]
fn a_step_count_beyond_the_limit_is_refused_with_the_number() {
    let e = error_of(&settling_with(|v| v["duration"] = json!(1e300)));
    assert_eq!(e.field, "duration");
    assert!(e.message.contains(&format!("{MAX_STEPS:e}")), "{e}");
    assert!(e.message.contains("fluid steps"), "{e}");
}

#[test]
fn an_estimated_wall_time_beyond_the_limit_is_refused_and_above_an_hour_warned() {
    // 1e9 steps (the step limit) of 30 × 650 nodes: 1.95e13 node updates, 975000 s at the
    // assumed 2e7 per second, plus 8e9 disc updates at 1e7 per second (800 s): 271.1 h,
    // beyond the default week (168 h).
    let e = error_of(&settling_with(|v| v["duration"] = json!(36000.0)));
    assert_eq!(e.field, "duration");
    assert!(e.message.contains("1000000000 fluid steps") && e.message.contains("271.1 h"), "{e}");
    assert!(e.message.contains("168.0 h allowed"), "{e}");
    // 5e6 steps: 4875 s estimated, accepted with a warning giving the estimate.
    let c = Scene::from_json(&settling_with(|v| v["duration"] = json!(180.0))).unwrap();
    let c = c.check(&Limits::default()).unwrap();
    assert!((c.derived().wall_seconds_estimate - 4875.0 - 4.0).abs() < 1e-6, "{}", c.derived().wall_seconds_estimate);
    assert!(c.warnings().iter().any(|w| w.contains("estimated wall time 1.4 h")), "{:?}", c.warnings());
}

#[test]
fn circle_treatments_the_scene_runner_cannot_assemble_are_refused_by_check() {
    // Interpolated and PSM obstacles run in a fluid-only scene, not beside moving discs.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/channel-with-cylinder.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["obstacles"][0]["treatment"] = json!("psm");
    Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).expect("a PSM obstacle alone is assembled");
    let mut s: Value = serde_json::from_str(&settling_with(|_| {})).unwrap();
    s["obstacles"] =
        json!([{ "shape": "circle", "center": [0.001, 0.001], "radius": 0.0005, "treatment": "interpolated_linear" }]);
    let e = error_of(&s.to_string());
    assert_eq!(e.field, "obstacles[0].treatment");
    assert!(e.message.contains("staircase"), "{e}");
}

#[test]
fn bad_steady_and_initial_state_values_are_refused_naming_the_field() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/channel-with-cylinder.json");
    let base: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = base.clone();
        v["steady"] = json!({ "tol": 1e-6 });
        f(&mut v);
        v.to_string()
    };
    for (edit, field) in [
        (&(|v: &mut Value| v["steady"]["tol"] = json!(-1.0)) as &dyn Fn(&mut Value), "steady.tol"),
        (&|v: &mut Value| v["steady"]["fraction"] = json!(0.0), "steady.fraction"),
        (&|v: &mut Value| v["steady"]["fraction"] = json!(1.5), "steady.fraction"),
        (&|v: &mut Value| v["steady"]["filter_width"] = json!(0.0), "steady.filter_width"),
        (&|v: &mut Value| v["steady"]["gain"] = json!(-2.0), "steady.gain"),
        (&|v: &mut Value| v["steady"]["apply_every"] = json!(0), "steady.apply_every"),
        (&|v: &mut Value| v["steady"]["min_time"] = json!(1e9), "steady.min_time"),
        (&|v: &mut Value| v["steady"]["check_every"] = json!(0.0), "steady.check_every"),
        (&|v: &mut Value| v["obstacles"] = json!([]), "steady.tol"),
        (&|v: &mut Value| v["initial_state"] = json!({ "from_run": " " }), "initial_state.from_run"),
        (
            &|v: &mut Value| {
                v["initial_state"] = json!({ "from_run": "runs/coarse" });
                v["initial_velocity"] = json!([0.1, 0.0]);
            },
            "initial_state",
        ),
        (&|v: &mut Value| v["initial_field"] = json!({ "type": "poiseuille" }), "initial_field"),
    ] {
        let e = error_of(&with(edit));
        assert_eq!(e.field, field, "{e}");
    }
    let ok = with(&|v: &mut Value| v["steady"]["damping"] = json!(false));
    Scene::from_json(&ok).unwrap().check(&Limits::default()).expect("a stop rule without damping is a scene");
}

#[test]
fn what_the_simulation_could_not_assemble_is_refused_by_check_with_the_field() {
    // A domain size that overflows: the DEM walls would sit at infinity.
    let e = error_of(&settling_with(|v| v["lattice"]["dx"] = json!(1e306)));
    assert_eq!(e.field, "lattice.dx", "{e}");
    assert!(e.message.contains("inf"), "{e}");
    // Δt/Δx overflows: every lattice velocity would be ∞ · 0 = NaN.
    let e = error_of(&settling_with(|v| {
        v["lattice"]["dx"] = json!(1e-300);
        v["lattice"]["dt"] = json!(1e10);
    }));
    assert_eq!(e.field, "lattice.dt", "{e}");
    // A rectangle whose width overflows: the DEM obstacle needs a finite width.
    let e = error_of(&settling_with(|v| {
        v["obstacles"] = json!([{"shape": "rectangle", "min": [-1.7e308, 0.0], "max": [1.7e308, 0.01]}])
    }));
    assert_eq!(e.field, "obstacles[0].max", "{e}");
    assert!(e.message.contains("finite"), "{e}");
    // A disc whose mass overflows.
    let e = error_of(&settling_with(|v| v["particles"][0]["density"] = json!(1e308)));
    assert_eq!(e.field, "particles[0].density", "{e}");
    assert!(e.message.contains("mass"), "{e}");
}

#[test]
fn a_moving_window_is_accepted_in_a_closed_box_and_its_misuses_are_refused_by_field() {
    let window = |v: &mut Value| v["moving_window"] = json!({"particle": 0, "station": 0.096});
    accepted(&settling_with(window));
    // Absent, nothing changes in the saved form (the field is not written).
    let plain = Scene::from_json(&settling_with(|_| {})).unwrap();
    assert!(!serde_json::to_string(&plain).unwrap().contains("moving_window"));
    let refused = |edit: &dyn Fn(&mut Value), field: &str, words: &str| {
        let e = error_of(&settling_with(|v| {
            window(v);
            edit(v);
        }));
        assert_eq!(e.field, field, "{e}");
        assert!(e.message.contains(words), "{e}");
    };
    refused(&|v| v["moving_window"]["particle"] = json!(1), "moving_window.particle", "[0, 1)");
    refused(&|v| v["particles"][0]["fixed"] = json!(true), "moving_window.particle", "fixed");
    // The box is 650 × 0.6 mm = 0.39 m tall (0.38999… in f64).
    for station in [0.0, -0.01, 0.39, 1.0] {
        refused(&|v| v["moving_window"]["station"] = json!(station), "moving_window.station", "(0, 0.38");
    }
    refused(
        &|v| v["boundaries"]["south"] = json!({"type": "moving_wall", "velocity": [0.01, 0.0]}),
        "boundaries.south",
        "\"wall\"",
    );
    refused(
        &|v| v["boundaries"]["north"] = json!({"type": "pressure", "density": 1000.0}),
        "boundaries.north",
        "\"wall\"",
    );
    refused(
        &|v| v["obstacles"] = json!([{"shape": "rectangle", "min": [0.001, 0.01], "max": [0.003, 0.02]}]),
        "obstacles",
        "must be empty",
    );
    // A checkpoint carries the travel: the two combine.
    accepted(&settling_with(|v| {
        window(v);
        v["output"]["checkpoint_every"] = json!(0.1);
    }));
    let e = error_of(&settling_with(|v| v["moving_window"] = json!({"particle": 0, "station": 0.1, "speed": 1.0})));
    assert!(e.to_string().contains("speed"), "{e}");
}
