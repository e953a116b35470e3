//! Discs leaving through an open side: a disc carried out of a channel by a
//! velocity inflow / outflow pair is removed from the DEM and the PSM map on the DEM step its
//! centre crosses the side, recorded once with a plausible exit time, and the run goes on
//! without NaN; while every disc is inside the removal does nothing (bitwise the same run as
//! with the outlets switched off).

use serde_json::{json, Value};
use solver::particles::{DemSystem, Side};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

const L: f64 = 0.12; // m, channel length
const U: f64 = 0.05; // m/s, mean inflow velocity
const RAMP: f64 = 2.0; // s, inflow ramp (sin² over RAMP)
const X0: f64 = 0.07; // m, start of disc 0 on the centreline

/// A 120 × 40-cell channel (Δx = 1 mm, H = 40 mm, Re = U H/ν = 20): a uniform velocity
/// inflow at the west ramped over 2 s, an outflow at the east, walls south and north. Disc 0
/// (r = 4 mm, ρ_s/ρ_f = 1.01) on the centreline at x = 70 mm leaves at about 1.8 s; disc 1
/// starts near the floor at x = 15 mm and is still inside at 2.5 s.
fn channel(edit: impl FnOnce(&mut Value)) -> Simulation<f64> {
    let mut v = json!({
        "name": "outlet-channel",
        "lattice": { "nodes": [120, 40], "dx": 1.0e-3, "dt": 1.0e-3 },
        "duration": 2.5,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "collision": { "operator": "bgk" },
        "precision": "f64",
        "boundaries": {
            "west": { "type": "velocity", "velocity": [U, 0.0], "ramp": RAMP },
            "east": { "type": "outflow", "density": 1000.0 },
            "south": { "type": "wall" },
            "north": { "type": "wall" }
        },
        "particles": [
            { "center": [X0, 0.02], "radius": 4.0e-3, "density": 1010.0 },
            { "center": [0.015, 0.007], "radius": 4.0e-3, "density": 1010.0 }
        ],
        "dem": { "dt": 2.5e-4, "normal_stiffness": 1.0e3, "tangential_stiffness": 5.0e2, "normal_damping": 0.1, "friction": 0.3 },
        "coupling": { "weighting": "tau_dependent", "solid_collision": "sc1" },
        "gravity": [0.0, 0.0],
        "output": { "every": 0.05, "vtk": false }
    });
    edit(&mut v);
    let checked = Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap();
    Simulation::from_scene(&checked).unwrap()
}

fn dem(sim: &Simulation<f64>) -> &DemSystem {
    sim.particles.as_ref().unwrap().dem()
}

/// Time (s) at which a point starting at X0 and moving at c · U · s(t), s = sin²(π t / 2 T)
/// for t < T and 1 after (the inflow ramp), reaches x = L.
fn arrival(c: f64) -> f64 {
    let travelled = |t: f64| {
        let a = std::f64::consts::PI / (2.0 * RAMP);
        let ramped = t.min(RAMP);
        c * U * (ramped / 2.0 - (2.0 * a * ramped).sin() / (4.0 * a) + (t - RAMP).max(0.0))
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if X0 + travelled(mid) < L {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[test]
fn open_sides_are_outlets_for_the_dem() {
    let sim = channel(|v| {
        v["boundaries"]["north"] = json!({"type": "pressure", "density": 1000.0});
    });
    let sides: Vec<Side> = dem(&sim).outlets().iter().map(|o| o.side()).collect();
    assert_eq!(sides, [Side::West, Side::East, Side::North]);
}

#[test]
fn a_disc_carried_out_of_the_channel_is_removed_once_and_the_run_goes_on() {
    let mut sim = channel(|_| {});
    let total = sim.derived.steps;
    let mut removal_step = None;
    let mut frozen = None;
    while sim.fluid.steps() < total {
        sim.step().unwrap();
        let removals = dem(&sim).removals();
        let p = sim.particles.as_ref().unwrap();
        if let Some(step) = removal_step {
            if sim.fluid.steps() == step + 1 {
                // The fluid step after the one in which it left is mapped without it.
                assert_eq!(p.psm().map().area(0), 0.0, "the removed disc must leave the PSM map");
                assert!(p.psm().map().area(1) > 40.0, "disc 1 is still mapped");
            }
        } else if !removals.is_empty() {
            removal_step = Some(sim.fluid.steps());
            frozen = Some((p.dem().discs()[0].clone(), p.hydrodynamic_loads()[0]));
            assert!(p.psm().map().area(0) > 0.0, "it straddled the side during the step it left");
        }
    }
    let removals = dem(&sim).removals();
    assert_eq!(removals.len(), 1, "exactly one disc leaves by 2.5 s: {removals:?}");
    let r = removals[0];
    let (fast, slow) = (arrival(1.5), arrival(1.0));
    println!(
        "disc {} left through {} at t = {:.4} s (x = {:.6} m, v = ({:.5}, {:.2e}) m/s); a point at the peak 1.5 U would arrive at {fast:.3} s, at the mean U at {slow:.3} s",
        r.disc,
        r.side.name(),
        r.time,
        r.position.x,
        r.velocity.x,
        r.velocity.y
    );
    assert_eq!((r.disc, r.side), (0, Side::East));
    // Removed on the DEM step its centre crossed: beyond L by at most one step's travel.
    let dt_dem = 2.5e-4;
    assert!(r.position.x > L && r.position.x - L <= r.velocity.x * dt_dem * 1.01, "x = {}", r.position.x);
    assert!((r.position.y - 0.02).abs() < 1e-3, "stays near the centreline: y = {}", r.position.y);
    // Plausible: faster than the mean inflow, slower than the centreline peak 1.5 U.
    assert!(r.time > fast && r.time < slow, "t_exit = {} s outside [{fast}, {slow}] s", r.time);
    assert!(r.velocity.x > U && r.velocity.x < 1.5 * U, "exit speed {} m/s", r.velocity.x);
    let step = removal_step.unwrap();
    assert!((r.time - step as f64 * 1e-3).abs() <= 1e-3 + 1e-9, "recorded within the fluid step it happened in");
    // After the removal: the disc is frozen at its exit state, its load held, the map empty.
    let p = sim.particles.as_ref().unwrap();
    let (disc, load) = frozen.unwrap();
    assert_eq!(p.dem().discs()[0], disc);
    assert!(p.dem().discs()[0].is_removed());
    assert_eq!(p.hydrodynamic_loads()[0], load);
    assert_eq!(p.psm().map().area(0), 0.0);
    // Disc 1 is still inside and moving, and the fluid is finite.
    let d1 = &p.dem().discs()[1];
    assert!(!d1.is_removed() && d1.position.x < L && d1.velocity.x > 0.0, "disc 1: {d1:?}");
    let l = *sim.fluid.layout();
    for y in 0..l.ny() {
        for x in 0..l.nx() {
            let u = sim.fluid.velocity(x, y);
            assert!(sim.fluid.density(x, y).is_finite() && u[0].is_finite() && u[1].is_finite());
        }
    }
    let mass = sim.fluid.total_mass() / (l.nx() * l.ny()) as f64;
    println!("mean lattice density at the end {mass:.5}, disc 1 at x = {:.4} m", d1.position.x);
    assert!((mass - 1.0).abs() < 0.02, "mean density {mass}");
}

#[test]
fn the_removal_does_nothing_while_every_disc_is_inside() {
    let mut with = channel(|_| {});
    let mut without = channel(|_| {});
    without.particles.as_mut().unwrap().dem_mut().set_outlets(Vec::new());
    let l = *with.fluid.layout();
    let mut compared = 0;
    loop {
        with.step().unwrap();
        without.step().unwrap();
        if !dem(&with).removals().is_empty() {
            break;
        }
        assert_eq!(dem(&with).discs(), dem(&without).discs(), "step {}", with.fluid.steps());
        compared += 1;
        if compared % 100 == 0 {
            for y in 0..l.ny() {
                for x in 0..l.nx() {
                    assert_eq!(with.fluid.density(x, y).to_bits(), without.fluid.density(x, y).to_bits());
                    assert_eq!(with.fluid.velocity(x, y), without.fluid.velocity(x, y));
                }
            }
        }
    }
    // The step of the removal: the run without outlets keeps the disc moving out of the domain.
    let (a, b) = (&dem(&with).discs()[0], &dem(&without).discs()[0]);
    println!(
        "{compared} identical steps; then with outlets x = {:.6} m (removed), without x = {:.6} m",
        a.position.x, b.position.x
    );
    assert!(compared > 1000);
    assert!(a.is_removed() && !b.is_removed() && b.position.x > a.position.x);
    assert!(dem(&without).removals().is_empty());
}
