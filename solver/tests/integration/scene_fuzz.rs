//! Bad input at the text level, tried wholesale: arbitrary JSON and damaged text of the example
//! scenes go through `Scene::from_json` and `Scene::check`; every outcome must be `Ok` or a
//! clean `SceneError` (non-empty message), never a panic. (Typed scenes with arbitrary values
//! in every field are fuzzed by proptest in `scene_proptest.rs`.) Scenes that pass and are small are
//! also assembled and stepped a few times: building a simulation from a checked scene must not
//! panic either (a divergence or an unsupported option is an error value). Scenes asking for
//! more than 1000 DEM sub-steps per fluid step are not stepped: scene validation accepts any
//! whole number of sub-steps, and 10⁹ of them is a hang, not a panic.
//!
//! A small deterministic generator (xorshift64*) keeps the cases bounded and reproducible; a
//! failure prints the case's seed and text.

use serde_json::{json, Map, Value};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Cases per generator (two generators).
const CASES: u64 = 5000;

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

const PARTICLES: &str = r#"{
  "name": "disc-in-a-box",
  "lattice": { "nodes": [24, 24], "dx": 1.0e-4, "dt": 1.0e-3 },
  "duration": 0.005,
  "fluid": { "density": 1000.0, "tau": 1.0 },
  "collision": { "operator": "mrt", "s_e": 1.64, "s_eps": 1.54, "magic": 0.1875 },
  "precision": "f32",
  "boundaries": { "west": { "type": "wall" }, "east": { "type": "wall" },
                  "south": { "type": "wall" }, "north": { "type": "wall" } },
  "obstacles": [ { "shape": "rectangle", "min": [0.0, 0.0], "max": [0.0005, 0.0005] } ],
  "particles": [ { "center": [0.0012, 0.0012], "radius": 0.0004, "density": 2000.0,
                   "velocity": [0.0, -0.001], "angular_velocity": 0.5 } ],
  "dem": { "dt": 5.0e-4, "normal_stiffness": 10.0, "normal_damping": 0.01, "friction": 0.3 },
  "coupling": { "weighting": "fraction", "solid_collision": "sc2" },
  "gravity": [0.0, -9.81],
  "velocity_scale": 0.01,
  "output": { "every": 0.001, "probes": [[0.001, 0.001]], "vtk": false }
}"#;

fn bases() -> Vec<Value> {
    [
        include_str!("../../../scenes/cavity.json"),
        include_str!("../../../scenes/channel-with-cylinder.json"),
        include_str!("../../../scenes/couette.json"),
        PARTICLES,
    ]
    .iter()
    .map(|t| serde_json::from_str(t).expect("example scenes are JSON"))
    .collect()
}

/// Field names a scene knows (and a few it does not), so random objects hit real keys.
const KEYS: &[&str] = &[
    "name",
    "lattice",
    "nodes",
    "dx",
    "dt",
    "duration",
    "fluid",
    "density",
    "viscosity",
    "tau",
    "collision",
    "operator",
    "magic",
    "s_e",
    "s_eps",
    "s_q",
    "precision",
    "body_force",
    "initial_velocity",
    "boundaries",
    "west",
    "east",
    "south",
    "north",
    "type",
    "velocity",
    "peak",
    "ramp",
    "obstacles",
    "shape",
    "center",
    "radius",
    "treatment",
    "min",
    "max",
    "particles",
    "angular_velocity",
    "fixed",
    "dem",
    "normal_stiffness",
    "tangential_stiffness",
    "normal_damping",
    "tangential_damping",
    "friction",
    "thickness",
    "global_damping",
    "coupling",
    "weighting",
    "solid_collision",
    "gravity",
    "velocity_scale",
    "length_scale",
    "output",
    "every",
    "probes",
    "vtk",
    "unknown",
    "",
];

/// Strings that look like numbers, enum tags or trouble.
const STRINGS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "1e999",
    "-0",
    "0x10",
    "",
    " ",
    "bgk",
    "trt",
    "mrt",
    "f32",
    "f64",
    "f16",
    "wall",
    "periodic",
    "moving_wall",
    "velocity",
    "pressure",
    "circle",
    "rectangle",
    "staircase",
    "interpolated_linear",
    "interpolated_quadratic",
    "psm",
    "sc1",
    "sc2",
    "sc3",
    "fraction",
    "tau_dependent",
    "\u{0}",
    "é ü ✓ 🦀",
    "\"quoted\"",
    "a\nb",
];

fn number(r: &mut Rng) -> Value {
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        0.5000001,
        0.3,
        2.0,
        1e-300,
        -1e-300,
        5e-324,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        1e6,
        1e7,
        1e12,
        4294967296.0,
        9.007_199_254_740_993e15,
        -7.0,
        1e-4,
        3.0 / 16.0,
    ];
    match r.below(5) {
        0 => json!(*r.pick(&specials)),
        1 => json!(r.next() as i64),
        2 => json!(r.next()),
        3 => json!((r.below(2001) as i64) - 1000),
        _ => {
            let m = (r.next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = r.below(40) as i32 - 20;
            json!(if r.chance(0.5) { m } else { -m } * 10f64.powi(e))
        }
    }
}

fn arbitrary(r: &mut Rng, depth: usize) -> Value {
    let leaf = depth == 0 || r.chance(0.4);
    match if leaf { r.below(4) } else { 4 + r.below(2) } {
        0 => Value::Null,
        1 => json!(r.chance(0.5)),
        2 => number(r),
        3 => json!(*r.pick(STRINGS)),
        4 => Value::Array((0..r.below(4)).map(|_| arbitrary(r, depth - 1)).collect()),
        _ => {
            let mut m = Map::new();
            for _ in 0..r.below(5) {
                m.insert(r.pick(KEYS).to_string(), arbitrary(r, depth - 1));
            }
            Value::Object(m)
        }
    }
}

/// Text-level damage: truncation, a swapped byte, a number no f64 holds.
fn damage(r: &mut Rng, text: &str) -> String {
    let mut t = text.to_string();
    match r.below(4) {
        0 => {
            let mut cut = r.below(t.len().max(1));
            while !t.is_char_boundary(cut) {
                cut -= 1;
            }
            t.truncate(cut);
        }
        1 => {
            let pos = r.below(t.len().max(1));
            if t.is_char_boundary(pos) {
                let c = *r.pick(&['{', '}', '[', ']', ',', ':', '"', '-', 'e', '9', ' ', '\\']);
                t.insert(pos, c);
            }
        }
        2 => t = t.replacen(|c: char| c.is_ascii_digit(), "1e999", 1),
        _ => t = t.replacen(|c: char| c.is_ascii_digit(), "-", 1),
    }
    t
}

/// Parses, checks and (when small) assembles and steps one scene text; panics are caught
/// and reported with the seed.
fn exercise(seed: u64, text: &str, stats: &mut [usize; 3]) {
    let outcome = catch_unwind(AssertUnwindSafe(|| match Scene::from_json(text) {
        Err(e) => {
            assert!(!e.message.is_empty(), "empty parse error message");
            0
        }
        Ok(scene) => match scene.check(&Limits { memory_bytes: 64.0 * (1 << 20) as f64, ..Limits::default() }) {
            Err(e) => {
                assert!(!e.message.is_empty(), "empty check error for field {}", e.field);
                assert!(!e.to_string().is_empty());
                1
            }
            Ok(checked) => {
                let [nx, ny] = checked.scene().lattice.nodes;
                if nx * ny <= 4096 && checked.derived().dem_substeps <= 1000 {
                    if let Ok(mut sim) = Simulation::<f64>::from_scene(&checked) {
                        for _ in 0..3 {
                            if sim.step().is_err() {
                                break;
                            }
                        }
                    }
                }
                2
            }
        },
    }));
    match outcome {
        Ok(k) => stats[k] += 1,
        Err(_) => panic!("seed {seed}: the scene parser/validator panicked on:\n{text}"),
    }
}

#[test]
fn arbitrary_json_is_refused_cleanly() {
    let mut stats = [0; 3];
    for seed in 0..CASES {
        let mut r = Rng::new(seed);
        let text = arbitrary(&mut r, 4).to_string();
        exercise(seed, &text, &mut stats);
    }
    assert_eq!(stats.iter().sum::<usize>() as u64, CASES);
}

#[test]
fn damaged_scene_text_is_refused_cleanly() {
    let texts: Vec<String> = bases().iter().map(|v| serde_json::to_string_pretty(v).expect("serialises")).collect();
    let mut stats = [0; 3];
    for seed in 0..CASES {
        let mut r = Rng::new(2_000_000 + seed);
        let mut t = r.pick(&texts).clone();
        for _ in 0..1 + r.below(2) {
            t = damage(&mut r, &t);
        }
        exercise(seed, &t, &mut stats);
    }
    assert!(stats[0] > 0);
}

#[test]
fn every_example_scene_is_accepted() {
    for v in bases() {
        let s = Scene::from_json(&v.to_string()).expect("parses");
        s.check(&Limits::default()).expect("passes the checks");
    }
}
