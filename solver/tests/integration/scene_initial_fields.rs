//! Named initial fields in scenes: the Taylor–Green vortex starts with the exact velocity at
//! every node (its non-equilibrium part carries no momentum), and is refused where it cannot be
//! periodic or together with a uniform initial velocity.

use serde_json::{json, Value};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;
use std::f64::consts::PI;

fn vortex(nodes: [usize; 2]) -> Value {
    json!({
        "lattice": { "nodes": nodes, "dx": 1.0e-3, "dt": 1.0e-3 },
        "duration": 1.0,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "initial_field": { "type": "taylor_green", "amplitude": 0.01 },
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "periodic" }, "north": { "type": "periodic" }
        },
        "output": { "every": 0.1 }
    })
}

#[test]
fn the_taylor_green_field_starts_at_its_exact_velocity_on_a_rectangle() {
    let (nx, ny) = (24, 16);
    let checked = Scene::from_json(&vortex([nx, ny]).to_string()).unwrap().check(&Limits::default()).unwrap();
    // k_x/k_y = ny/nx < 1: |u| peaks at U = 0.01 lattice, |v| at U ny/nx.
    assert!((checked.derived().mach - 0.01 / (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    let sim = Simulation::<f64>::from_scene(&checked).unwrap();
    let (kx, ky) = (2.0 * PI / nx as f64, 2.0 * PI / ny as f64);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            let u = sim.fluid.velocity(i, j);
            let exact = [-0.01 * (kx * x).cos() * (ky * y).sin(), 0.01 * (kx / ky) * (kx * x).sin() * (ky * y).cos()];
            assert!((u[0] - exact[0]).abs() < 1e-15 && (u[1] - exact[1]).abs() < 1e-15, "{u:?} vs {exact:?}");
        }
    }
}

#[test]
fn a_vortex_without_periodic_sides_or_beside_a_uniform_velocity_is_refused() {
    let refused = |v: &Value| Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap_err().field;
    let mut v = vortex([16, 16]);
    v["boundaries"]["south"] = json!({"type": "wall"});
    v["boundaries"]["north"] = json!({"type": "wall"});
    assert_eq!(refused(&v), "initial_field");
    let mut v = vortex([16, 16]);
    v["initial_velocity"] = json!([0.001, 0.0]);
    assert_eq!(refused(&v), "initial_field");
    let mut v = vortex([16, 16]);
    v["initial_field"]["amplitude"] = json!(1e300);
    assert_eq!(refused(&v), "initial_field");
}
