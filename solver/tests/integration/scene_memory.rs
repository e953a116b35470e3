//! The memory a scene's check announces (`Derived::memory`, what `lbdem run` prints and
//! refuses beyond the machine's memory) against what the assembled run holds after a few
//! steps (`Simulation::memory`, the buffers' capacities), part by part.

use serde_json::json;
use solver::scene::{Limits, Memory, Scene};
use solver::simulation::Simulation;

fn scene(name: &str) -> serde_json::Value {
    let path = format!("{}/../scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Forty discs in a periodic channel with a block on the floor: many PSM maps and contacts.
fn many_discs() -> serde_json::Value {
    let mut v = scene("settling-paper.json");
    v["lattice"]["nodes"] = json!([120, 260]);
    v["boundaries"]["west"] = json!({"type": "periodic"});
    v["boundaries"]["east"] = json!({"type": "periodic"});
    v["obstacles"] = json!([{"shape": "rectangle", "min": [0.02, 0.0], "max": [0.05, 0.01]}]);
    let discs: Vec<_> = (0..40)
        .map(|k| json!({"center": [0.006 + 0.0144 * (k % 5) as f64, 0.03 + 0.0144 * (k / 5) as f64], "radius": 0.005, "density": 2000.0}))
        .collect();
    v["particles"] = json!(discs);
    v
}

fn parts(m: &Memory) -> [(&'static str, f64); 6] {
    [
        ("populations", m.populations),
        ("masks", m.masks),
        ("solid_nodes", m.solid_nodes),
        ("links", m.links),
        ("psm", m.psm),
        ("dem", m.dem),
    ]
}

#[test]
fn the_estimate_counts_every_buffer_of_the_run() {
    let cases = [
        ("couette", scene("couette.json")),
        ("cavity", scene("cavity.json")),
        ("channel-with-cylinder", scene("channel-with-cylinder.json")),
        ("settling-paper", scene("settling-paper.json")),
        ("dkt-paper", scene("dkt-paper.json")),
        ("forty discs", many_discs()),
    ];
    for (name, v) in cases {
        let checked = Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap();
        let estimate = checked.derived().memory;
        let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
        for _ in 0..5 {
            sim.step().unwrap();
        }
        let measured = sim.memory();
        println!("{name}: estimate {:.0} B, measured {:.0} B", estimate.total(), measured.total());
        for ((part, e), (_, m)) in parts(&estimate).into_iter().zip(parts(&measured)) {
            println!("  {part:12} {e:12.0} {m:12.0}  {:.3}", if m > 0.0 { e / m } else { f64::NAN });
            // A buffer is announced exactly when the run allocates it.
            assert_eq!(e > 0.0, m > 0.0, "{name}: {part} estimated {e} B, measured {m} B");
            // Every part above 1 % of the run within 15 % (largest seen: the links of the
            // periodic forty-disc channel, 13.7 % high; the populations are exact). Smaller
            // parts (the DEM's few hundred bytes per disc) only count in the total.
            if m > 0.01 * measured.total() {
                assert!((e - m).abs() <= 0.15 * m, "{name}: {part} estimated {e} B, measured {m} B");
            }
        }
        assert_eq!(estimate.populations, measured.populations, "{name}");
        // The total within 5 % (largest seen: Couette's 4 × 32 lattice, 3.2 %, where the
        // side links are a third of the run).
        let total = (estimate.total(), measured.total());
        assert!((total.0 - total.1).abs() <= 0.05 * total.1, "{name}: {total:?}");
        assert_eq!(checked.derived().memory_bytes, estimate.total());
    }
}
