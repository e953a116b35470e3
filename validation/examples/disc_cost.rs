//! The disc-count sweep of `lbdem bench` on its own: `cargo run --release --example disc_cost
//! -- OUT_DIR [--quick]` writes OUT_DIR/bench/disc_cost.json, its chart and report section.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("/tmp/lbdem-disc-cost"));
    let quick = args.iter().any(|a| a == "--quick");
    let recorder = validation::provenance::Recorder::start_named(if quick { "quick" } else { "default" });
    let rows = validation::bench::discs::measure(quick, &|m| eprintln!("{m}")).expect("the sweep runs");
    for r in &rows {
        eprintln!(
            "{:5} discs, {:?} nodes: {:.3} ms per step, fluid alone {:.3} ms, coupling {:.2} µs per disc",
            r.discs,
            r.nodes,
            1e3 * r.seconds_per_step,
            1e3 * r.fluid_seconds_per_step,
            1e6 * r.coupling_seconds_per_disc
        );
    }
    validation::bench::discs::write(&rows, &recorder.finish(), &out).expect("written");
}
