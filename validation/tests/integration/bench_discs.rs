//! The disc-count sweep of `lbdem bench` (quick: one round of three steps per count): every
//! count is timed, a coupled step costs more than the fluid alone on the same lattice, and the
//! JSON, chart and section are written.

use validation::bench::discs::{measure, write, DISC_COUNTS};

#[test]
fn the_disc_count_sweep_times_every_count_and_writes_its_chart() {
    let out = std::env::temp_dir().join(format!("lbdem-disc-cost-{}", std::process::id()));
    let rows = measure(true, &|_| {}).expect("the sweep runs");
    assert_eq!(rows.iter().map(|r| r.discs).collect::<Vec<_>>(), DISC_COUNTS);
    for r in &rows {
        assert!(r.seconds_per_step > 0.0 && r.fluid_seconds_per_step > 0.0, "{r:?}");
    }
    // 2000 discs: the coupling (PSM overlay and 10 DEM sub-steps) is measurable above the fluid.
    let last = rows.last().unwrap();
    assert!(last.seconds_per_step > last.fluid_seconds_per_step, "{last:?}");
    let provenance = validation::provenance::Recorder::start_named("quick").finish();
    write(&rows, &provenance, &out).expect("written");
    for f in ["bench/disc_cost.json", "bench/disc_cost.png", "sections/performance-discs.md"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let _ = std::fs::remove_dir_all(&out);
}
