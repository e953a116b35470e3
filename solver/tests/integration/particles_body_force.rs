//! One buoyancy rule for `gravity` and `body_force`: `gravity` g acts on the discs
//! as (ρ_s − ρ_f) V g with the fluid's hydrostatic gradient implied; `body_force` a drives the
//! fluid (Guo forcing) and stands for a pressure gradient −∇p₀ = ρ_f a, which each disc feels
//! as ρ_f a Σ B ≈ ρ_f V a (its PSM share of the body force). Checked by physics:
//! - gravity written also as a body force (the hydrostatic gradient then simulated) settles a
//!   disc at the same terminal velocity as gravity alone: buoyancy is counted once;
//! - a body force alone in a closed box moves no disc (the gradient it builds balances it);
//! - a neutrally buoyant disc on the centreline of a body-force-driven periodic channel is
//!   carried at the Poiseuille centreline velocity less its finite-size (Faxén) correction.
//!
//! Without the share (measured by zeroing it): the double-counting ratio is −0.83 (the disc
//! rises), the disc under a body force alone rises at 1.83 |U_settle|, and the channel disc
//! lags at 0.945 u_max against Faxén's 0.980; with it: 1.001, 5.6e-4 and 0.979.

use serde_json::{json, Value};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

const DX: f64 = 1.0e-3; // m
const DT: f64 = 1.0e-3; // s
const NU_LATTICE: f64 = 0.1; // τ = 0.8

/// The lattice acceleration of `a` m/s².
fn lattice(a: f64) -> f64 {
    a * DT * DT / DX
}

fn simulation(v: &Value) -> Simulation<f64> {
    let checked = Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap();
    Simulation::from_scene(&checked).unwrap()
}

/// A closed 40 × 120-cell box, one disc (r = 5 mm, ρ_s = 1500 kg/m³) at (20, 90) mm.
fn box_scene(gravity: f64, body_force: Option<f64>) -> Value {
    let mut v = json!({
        "lattice": { "nodes": [40, 120], "dx": DX, "dt": DT },
        "duration": 3.0,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "precision": "f64",
        "boundaries": { "west": {"type": "wall"}, "east": {"type": "wall"}, "south": {"type": "wall"}, "north": {"type": "wall"} },
        "particles": [ { "center": [0.02, 0.09], "radius": 5.0e-3, "density": 1500.0 } ],
        "dem": { "dt": 2.5e-4, "normal_stiffness": 1.0e3 },
        "coupling": { "weighting": "tau_dependent", "solid_collision": "sc1" },
        "gravity": [0.0, gravity],
        "velocity_scale": 1e-3,
        "output": { "every": 0.1, "vtk": false }
    });
    if let Some(a) = body_force {
        v["body_force"] = json!([0.0, a]);
    }
    v
}

/// Runs the box; with a body force the fluid starts in its hydrostatic state
/// ρ ∝ exp(3 a y) (lattice), so no acoustic sloshing shakes the disc. Returns the disc's
/// vertical velocity (m/s) at 2.5 s and 3 s and its height (m) at 3 s, and the sim.
fn settle(gravity: f64, body_force: Option<f64>) -> (f64, f64, f64, Simulation<f64>) {
    let mut sim = simulation(&box_scene(gravity, body_force));
    if let Some(a) = body_force {
        let al = lattice(a);
        let ny = sim.fluid.layout().ny() as f64;
        sim.fluid.initialise(|_, y| ((3.0 * al * (y as f64 + 0.5 - 0.5 * ny)).exp(), 0.0, 0.0));
    }
    let mut earlier = 0.0;
    for n in 1..=3000 {
        sim.step().unwrap();
        if n == 2500 {
            earlier = sim.particles.as_ref().unwrap().dem().discs()[0].velocity.y;
        }
    }
    let d = sim.particles.as_ref().unwrap().dem().discs()[0].clone();
    (earlier, d.velocity.y, d.position.y, sim)
}

const G: f64 = -0.02; // m/s²: lattice 2e-5, a 0.7 % hydrostatic density change over the box

#[test]
fn gravity_also_written_as_a_body_force_counts_buoyancy_once() {
    let (u1, u_gravity, _, _) = settle(G, None);
    let (v1, u_both, _, _) = settle(G, Some(G));
    let ratio = u_both / u_gravity;
    println!(
        "terminal velocity: gravity only {u_gravity:.6e} m/s (at 2.5 s {u1:.6e}), gravity + body force = gravity {u_both:.6e} m/s (at 2.5 s {v1:.6e}); ratio {ratio:.5}"
    );
    assert!(u_gravity < 0.0, "the disc settles");
    assert!(((u_gravity - u1) / u_gravity).abs() < 0.005, "terminal: steady within 0.5 %");
    assert!(((u_both - v1) / u_both).abs() < 0.005, "terminal: steady within 0.5 %");
    // Counted twice (the old rule) it would rise: (ρ_s − 2ρ_f) V g < 0 for ρ_s = 1.5 ρ_f.
    assert!((ratio - 1.0).abs() < 0.01, "ratio {ratio}");
}

#[test]
fn a_body_force_alone_moves_no_disc_in_a_closed_box() {
    let (u_gravity, ..) = settle(G, None);
    let (_, u, y, sim) = settle(0.0, Some(G));
    let p = sim.particles.as_ref().unwrap();
    let raw = p.psm().loads()[0].force[1];
    let share = p.psm().solid_shares()[0] * lattice(G);
    println!(
        "body force only: disc velocity {u:.3e} m/s ({:.2e} of the settling one), moved {:.3e} m; PSM load {raw:.4e} against its share {share:.4e} (lattice), ratio {:.5}",
        (u / u_gravity).abs(),
        y - 0.09,
        -raw / share
    );
    // The PSM sees the hydrostatic gradient as buoyancy −ρ_f a Σ B; the disc's share ρ_f a Σ B
    // cancels it. Without the share the disc would rise at about twice |U_settle|.
    assert!((-raw / share - 1.0).abs() < 0.01, "PSM buoyancy {raw} vs share {share}");
    assert!((u / u_gravity).abs() < 0.01, "u = {u} m/s");
    assert!((y - 0.09).abs() < 1e-4, "moved {} m", y - 0.09);
}

#[test]
fn a_neutrally_buoyant_disc_is_carried_by_a_body_force_driven_channel() {
    // Periodic 80 × 40-cell channel, walls south and north, a along x: Poiseuille with
    // u_max = a H² / (8 ν) = 0.03 (lattice) once developed (≈ 5 H²/(π² ν) = 8000 steps).
    let (h, r) = (40.0, 4.0);
    let u_max_lattice = 0.03;
    let a_lattice = 8.0 * NU_LATTICE * u_max_lattice / (h * h);
    let a = a_lattice * DX / (DT * DT);
    let v = json!({
        "lattice": { "nodes": [80, 40], "dx": DX, "dt": DT },
        "duration": 12.0,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "precision": "f64",
        "body_force": [a, 0.0],
        "boundaries": { "west": {"type": "periodic"}, "east": {"type": "periodic"}, "south": {"type": "wall"}, "north": {"type": "wall"} },
        "particles": [ { "center": [0.02, 0.02], "radius": r * DX, "density": 1000.0 } ],
        "dem": { "dt": 2.5e-4, "normal_stiffness": 1.0e3 },
        "coupling": { "weighting": "tau_dependent", "solid_collision": "sc1" },
        "gravity": [0.0, 0.0],
        "output": { "every": 0.1, "vtk": false }
    });
    let mut sim = simulation(&v);
    let steps = sim.derived.steps;
    let mut earlier = 0.0;
    while sim.fluid.steps() < steps {
        sim.step().unwrap();
        if sim.fluid.steps() == steps - 1000 {
            earlier = sim.particles.as_ref().unwrap().dem().discs()[0].velocity.x;
        }
    }
    let d = sim.particles.as_ref().unwrap().dem().discs()[0].clone();
    let u_max = u_max_lattice * DX / DT;
    let k = 2.0 * r / h;
    let faxen = 1.0 - k * k / 2.0; // U / u_max for a free disc: u + (r²/4) ∇²u at the centre
    let ratio = d.velocity.x / u_max;
    println!(
        "disc velocity {:.6e} m/s = {ratio:.4} u_max (Faxén {faxen:.4}); 1000 steps before {:.6e}; y − H/2 = {:.2e} m",
        d.velocity.x,
        earlier,
        d.position.y - 0.02
    );
    assert!(((d.velocity.x - earlier) / d.velocity.x).abs() < 0.005, "steady within 0.5 %");
    assert!((d.position.y - 0.02).abs() < 0.05 * DX, "stays on the centreline");
    assert!((ratio - faxen).abs() < 0.01, "U/u_max = {ratio}, Faxén {faxen}");
}
