//! Bad scenes are refused with a message naming the field and the allowed range.

use solver::scene::{Limits, Scene, SceneError};

const GOOD: &str = r#"{
  "name": "t",
  "lattice": { "nodes": [16, 8], "dx": 1.0e-3, "dt": 1.0e-3 },
  "duration": 0.1,
  "fluid": { "density": 1000.0, "tau": 0.8 },
  "collision": { "operator": "trt" },
  "boundaries": {
    "west": { "type": "periodic" }, "east": { "type": "periodic" },
    "south": { "type": "wall" }, "north": { "type": "moving_wall", "velocity": [0.01, 0.0] }
  },
  "output": { "every": 0.01 }
}"#;

fn with(path: &[&str], value: serde_json::Value) -> String {
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    let mut node = &mut v;
    for p in &path[..path.len() - 1] {
        node = node.get_mut(*p).unwrap();
    }
    node[path[path.len() - 1]] = value;
    v.to_string()
}

fn error_of(text: &str) -> SceneError {
    match Scene::from_json(text) {
        Err(e) => e,
        Ok(s) => s.check(&Limits::default()).expect_err("scene should be refused"),
    }
}

#[test]
fn the_good_scene_passes_with_its_derived_numbers() {
    let c = Scene::from_json(GOOD).unwrap().check(&Limits::default()).unwrap();
    assert!((c.derived().tau - 0.8).abs() < 1e-12);
    // u = 0.01 m/s with Δx/Δt = 1 m/s is 0.01 lattice: Ma = 0.01·√3.
    assert!((c.derived().mach - 0.01 * 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(c.derived().steps, 100);
    assert!(c.warnings().is_empty(), "{:?}", c.warnings());
}

#[test]
fn tau_at_or_below_one_half_is_refused() {
    for tau in [0.5, 0.3, -1.0] {
        let e = error_of(&with(&["fluid", "tau"], serde_json::json!(tau)));
        assert_eq!(e.field, "fluid.tau");
        assert!(e.message.contains("> 0.5"), "{e}");
    }
}

#[test]
fn zero_or_negative_sizes_are_refused() {
    let e = error_of(&with(&["lattice", "nodes"], serde_json::json!([0, 8])));
    assert_eq!(e.field, "lattice.nodes[0]");
    assert!(e.message.contains("[1, 1000000]"), "{e}");
    let e = error_of(&with(&["lattice", "dx"], serde_json::json!(-1e-3)));
    assert_eq!(e.field, "lattice.dx");
    assert!(e.message.contains("> 0"), "{e}");
    let e = error_of(&with(&["duration"], serde_json::json!(0.0)));
    assert_eq!(e.field, "duration");
}

#[test]
fn missing_dt_or_dx_is_named() {
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    v["lattice"].as_object_mut().unwrap().remove("dt");
    let e = error_of(&v.to_string());
    assert_eq!(e.field, "lattice");
    assert!(e.message.contains("missing field `dt`"), "{e}");
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    v["lattice"].as_object_mut().unwrap().remove("dx");
    let e = error_of(&v.to_string());
    assert!(e.message.contains("missing field `dx`"), "{e}");
}

#[test]
fn lattice_mach_above_the_limit_is_refused_and_above_the_warning_warns() {
    // Δx/Δt = 1 m/s: a 0.2 m/s lid is Ma = 0.346 > 0.3.
    let e = error_of(&with(&["boundaries", "north", "velocity"], serde_json::json!([0.2, 0.0])));
    assert_eq!(e.field, "boundaries.north");
    assert!(e.message.contains("Mach") && e.message.contains("0.3"), "{e}");
    let ok = Scene::from_json(&with(&["boundaries", "north", "velocity"], serde_json::json!([0.1, 0.0])))
        .unwrap()
        .check(&Limits::default())
        .unwrap();
    assert!(ok.warnings().iter().any(|w| w.contains("Mach")), "{:?}", ok.warnings());
}

#[test]
fn a_domain_that_does_not_fit_in_memory_is_refused() {
    let s = Scene::from_json(&with(&["lattice", "nodes"], serde_json::json!([100000, 100000]))).unwrap();
    let e = s.check(&Limits { memory_bytes: 8e9, ..Limits::default() }).unwrap_err();
    assert_eq!(e.field, "lattice.nodes");
    assert!(e.message.contains("GiB"), "{e}");
}

#[test]
fn unknown_operator_names_are_refused_with_the_allowed_ones() {
    let e = error_of(&with(&["collision"], serde_json::json!({"operator": "entropic"})));
    assert_eq!(e.field, "collision");
    assert!(e.message.contains("entropic") && e.message.contains("bgk") && e.message.contains("mrt"), "{e}");
}

#[test]
fn unknown_fields_are_refused() {
    let e = error_of(&with(&["viscosityy"], serde_json::json!(1.0)));
    assert_eq!(e.field, "viscosityy");
    let e = error_of(&with(&["fluid", "viscosityy"], serde_json::json!(1.0)));
    assert_eq!(e.field, "fluid");
    assert!(e.message.contains("unknown field `viscosityy`"), "{e}");
}

#[test]
fn malformed_json_reports_line_and_column() {
    let text = GOOD.replace("\"duration\": 0.1,", "\"duration\": 0.1");
    let e = error_of(&text);
    assert!(e.message.contains("line 5"), "{e}");
    assert!(e.message.contains("column"), "{e}");
}

#[test]
fn periodic_sides_must_pair() {
    let e = error_of(&with(&["boundaries", "east"], serde_json::json!({"type": "wall"})));
    assert_eq!(e.field, "boundaries.west");
}

#[test]
fn the_example_scenes_are_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&p).unwrap();
            let s = Scene::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            s.check(&Limits::default()).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert!(n >= 2);
}

/// The paper's settling scene with `edit` applied to its JSON.
fn settling_with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/settling-paper.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v);
    v.to_string()
}

#[test]
fn dem_sub_steps_beyond_the_cap_are_refused() {
    // Δt / Δt_DEM = 3.6e-5 / 3.6e-14 = 1e9 sub-steps: a run that would never end.
    let e = error_of(&settling_with(|v| v["dem"]["dt"] = serde_json::json!(3.6e-14)));
    assert_eq!(e.field, "dem.dt");
    assert!(e.message.contains(&format!("at most {}", solver::scene::MAX_DEM_SUBSTEPS)), "{e}");
    // The cap itself is accepted.
    let dt = 3.6e-5 / solver::scene::MAX_DEM_SUBSTEPS as f64;
    let ok = settling_with(|v| v["dem"]["dt"] = serde_json::json!(dt));
    let c = Scene::from_json(&ok).unwrap().check(&Limits::default()).unwrap();
    assert_eq!(c.derived().dem_substeps, solver::scene::MAX_DEM_SUBSTEPS);
}

#[test]
fn a_disc_that_does_not_fit_the_domain_is_refused() {
    // The channel is 30 × 0.6 mm = 18 mm wide: a 9 mm radius no longer fits.
    let e = error_of(&settling_with(|v| v["particles"][0]["radius"] = serde_json::json!(0.009)));
    assert_eq!(e.field, "particles[0].radius");
    assert!(e.message.contains("radius < 0.009 m"), "{e}");
    let e = error_of(&settling_with(|v| v["particles"][0]["radius"] = serde_json::json!(1.0)));
    assert_eq!(e.field, "particles[0].radius");
}

#[test]
fn a_disc_overlapping_a_wall_is_refused_but_touching_is_allowed() {
    let e = error_of(&settling_with(|v| v["particles"][0]["center"] = serde_json::json!([0.005, 0.378])));
    assert_eq!(e.field, "particles[0].center");
    assert!(e.message.contains("west wall"), "{e}");
    let touching = settling_with(|v| v["particles"][0]["center"] = serde_json::json!([0.006, 0.378]));
    Scene::from_json(&touching).unwrap().check(&Limits::default()).unwrap();
}

#[test]
fn overlapping_discs_are_refused_and_the_pair_named() {
    let disc = |x: f64, y: f64| serde_json::json!({"center": [x, y], "radius": 0.003, "density": 2000.0});
    let e = error_of(&settling_with(|v| {
        v["particles"] = serde_json::json!([disc(0.009, 0.1), disc(0.009, 0.2), disc(0.009, 0.205)]);
    }));
    assert_eq!(e.field, "particles[2].center");
    assert!(e.message.contains("particles[1]"), "{e}");
    // Touching discs are accepted.
    let ok = settling_with(|v| v["particles"] = serde_json::json!([disc(0.009, 0.1), disc(0.009, 0.106)]));
    Scene::from_json(&ok).unwrap().check(&Limits::default()).unwrap();
}

#[test]
fn sc3_is_refused_for_moving_discs_and_accepted_for_fixed_ones() {
    let e = error_of(&settling_with(|v| v["coupling"]["solid_collision"] = serde_json::json!("sc3")));
    assert_eq!(e.field, "coupling.solid_collision");
    assert!(e.message.contains("fixed discs only"), "{e}");
    let fixed = settling_with(|v| {
        v["coupling"]["solid_collision"] = serde_json::json!("sc3");
        v["particles"][0]["fixed"] = serde_json::json!(true);
    });
    Scene::from_json(&fixed).unwrap().check(&Limits::default()).unwrap();
}

/// The constructors for scenes built in code leave every optional part as a scene file that
/// omits it reads.
#[test]
fn scenes_built_in_code_default_as_a_file_without_the_optional_parts() {
    use solver::scene::{BoundariesSpec, DemSpec, FluidSpec, LatticeSpec, OutputSpec, ParticleSpec};
    let file = Scene::from_json(
        r#"{
          "name": "minimal",
          "lattice": { "nodes": [8, 6], "dx": 1.0e-3, "dt": 1.0e-4 },
          "duration": 0.1,
          "fluid": { "density": 1000.0, "tau": 0.8 },
          "boundaries": {
            "west": { "type": "wall" }, "east": { "type": "wall" },
            "south": { "type": "wall" }, "north": { "type": "wall" }
          },
          "particles": [ { "center": [0.004, 0.003], "radius": 1.0e-3, "density": 2000.0 } ],
          "dem": { "dt": 1.0e-5, "normal_stiffness": 1.0e6 },
          "output": { "every": 0.01 }
        }"#,
    )
    .unwrap();
    let lattice = LatticeSpec { nodes: [8, 6], dx: 1.0e-3, dt: 1.0e-4 };
    let fluid = FluidSpec { density: 1000.0, viscosity: None, tau: Some(0.8) };
    let code = Scene {
        particles: vec![ParticleSpec::at_rest([0.004, 0.003], 1.0e-3, 2000.0)],
        dem: Some(DemSpec::new(1.0e-5, 1.0e6)),
        ..Scene::new("minimal", lattice, 0.1, fluid, BoundariesSpec::walls(), OutputSpec::every(0.01))
    };
    assert_eq!(code, file);
}
