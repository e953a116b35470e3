//! `body_force` with the momentum-exchange coupling is refused, naming the field. The body force
//! a stands for a pressure gradient −∇p₀ = ρ_f a, which the bounce-back surface resolves, and the
//! coupling adds the disc's share ρ_f π R² a back (coupling/discs.rs). Measured in this box
//! (r = 5 cells, TRT, the checks of `particles_body_force.rs`, which PSM passes within 1 %):
//! gravity also written as a body force settled at 0.966 of gravity alone's terminal velocity,
//! and a body force alone lifted the disc at 5.1 % of its settling speed (the share and the
//! resolved gradient differ by about 2.5 % of the disc's area), so the scene is refused until
//! the share is taken from the surface the exchange resolves.

use serde_json::{json, Value};
use solver::scene::{Limits, Scene};

const DX: f64 = 1.0e-3; // m
const DT: f64 = 1.0e-3; // s
/// m/s².
const G: f64 = -0.02;

/// A closed 40 × 120-cell box, one disc (r = 5 mm, ρ_s = 1500 kg/m³) at (20, 90) mm.
fn box_scene(gravity: f64, body_force: Option<f64>) -> Value {
    let mut v = json!({
        "lattice": { "nodes": [40, 120], "dx": DX, "dt": DT },
        "duration": 3.0,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "collision": { "operator": "trt", "magic": 0.1875 },
        "precision": "f64",
        "boundaries": { "west": {"type": "wall"}, "east": {"type": "wall"}, "south": {"type": "wall"}, "north": {"type": "wall"} },
        "particles": [ { "center": [0.02, 0.09], "radius": 5.0e-3, "density": 1500.0 } ],
        "dem": { "dt": 2.5e-4, "normal_stiffness": 1.0e3 },
        "coupling": { "method": "momentum_exchange" },
        "gravity": [0.0, gravity],
        "velocity_scale": 1e-3,
        "output": { "every": 0.1, "vtk": false }
    });
    if let Some(a) = body_force {
        v["body_force"] = json!([0.0, a]);
    }
    v
}

#[test]
fn momentum_exchange_with_a_body_force_is_refused_naming_the_field() {
    let e = Scene::from_json(&box_scene(G, Some(G)).to_string())
        .unwrap()
        .check(&Limits::default())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("body_force") && e.contains("momentum_exchange"), "{e}");
    // Gravity alone stays accepted.
    assert!(Scene::from_json(&box_scene(G, None).to_string()).unwrap().check(&Limits::default()).is_ok());
}
