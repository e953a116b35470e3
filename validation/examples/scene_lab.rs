//! Lab: one coupled scene of the bench against the bare kernel, on a pool of RAYON_NUM_THREADS
//! threads as `lbdem bench` runs it. usage: scene_lab settling-paper|dkt-paper|SCENE.json ROUNDS
use validation::bench::probe::{round_robin, BareKernelProbe, Probe, SceneProbe};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name = a.get(1).map(String::as_str).unwrap_or("settling-paper");
    let rounds: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(5);
    // A path to a scene file (e.g. one a case wrote into its report) or a bench scene's name.
    let spec = if name.ends_with(".json") {
        let text = std::fs::read_to_string(name).expect("a readable scene file");
        solver::scene::Scene::from_json(&text).expect("a valid scene")
    } else {
        validation::bench::coupled::scene(name)
    };
    let [nx, ny] = spec.lattice.nodes;
    let pool = rayon::ThreadPoolBuilder::new().build().expect("a pool");
    let mut bare = BareKernelProbe::<f64>::rectangle(nx, ny, spec.fluid.tau.unwrap_or(0.6), false, &pool, 0.3);
    let mut coupled = SceneProbe::<f64>::from_scene(&spec, &pool, 0.3).expect("assembles");
    let only = a.get(3).map(String::as_str).unwrap_or("both");
    let mut probes: Vec<&mut dyn Probe> = match only {
        "bare" => vec![&mut bare],
        "scene" => vec![&mut coupled],
        _ => vec![&mut bare, &mut coupled],
    };
    let mut v = round_robin(&mut probes, 1, rounds).expect("runs");
    if v.len() == 1 {
        v.push(v[0].clone());
    }
    let best: Vec<f64> = v.iter().map(|x| x.values.iter().copied().fold(0.0, f64::max)).collect();
    let us = |m: f64| (nx * ny) as f64 / m;
    println!(
        "{name} {nx}x{ny}: bare {:.1} MLUPS ({:.1} µs), scene {:.1} MLUPS ({:.1} µs), ratio {:.3}",
        best[0],
        us(best[0]),
        best[1],
        us(best[1]),
        best[1] / best[0]
    );
}
