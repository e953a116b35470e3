//! The cost of a coupled step against the number of discs: the `sedimentation-bed` scene (its
//! discs, DEM and PSM) with 50, 200, 500 and 2000 discs on the initial lattice of pitch 16 mm in
//! a box 16 mm × ⌈√n⌉ wide, so that the lattice grows with the discs (380–460 nodes per disc),
//! timed over the first fluid steps (the discs falling, no contacts yet) on the global thread
//! pool. The same lattice without discs gives the fluid's share; the rest is the coupling (PSM
//! map and overlay, hydrodynamic loads, 10 DEM sub-steps with the neighbour search).
//!
//! Writes `DIR/bench/disc_cost.json`, `DIR/bench/disc_cost.png` and the section
//! `performance-discs` of `DIR/README.md`.

use super::BenchError;
use crate::cases::sedimentation_bed::BedSetup;
use crate::report::{self, LineChart};
use serde::Serialize;
use solver::scene::Limits;
use solver::simulation::Simulation;
use std::path::Path;
use std::time::Instant;

/// The disc counts of the sweep.
pub const DISC_COUNTS: [usize; 4] = [50, 200, 500, 2000];

/// One disc count.
#[derive(Clone, Debug, Serialize)]
pub struct DiscCost {
    pub discs: usize,
    pub nodes: [usize; 2],
    pub steps: usize,
    /// Wall time per coupled fluid step (s), median of the rounds.
    pub seconds_per_step: f64,
    /// The same lattice without discs (s per step).
    pub fluid_seconds_per_step: f64,
    /// (coupled − fluid) per disc and step (s).
    pub coupling_seconds_per_disc: f64,
    pub threads: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

/// Median seconds per step of `rounds` rounds of `steps` steps after one warm-up step.
fn time_steps(sim: &mut Simulation<f64>, steps: usize, rounds: usize) -> Result<f64, BenchError> {
    sim.step().map_err(|e| BenchError::Diverged(e.to_string()))?;
    let mut samples = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..steps {
            sim.step().map_err(|e| BenchError::Diverged(e.to_string()))?;
        }
        samples.push(t.elapsed().as_secs_f64() / steps as f64);
    }
    Ok(median(samples))
}

/// Measures every disc count (`quick`: fewer steps and rounds).
pub fn measure(quick: bool, progress: &dyn Fn(&str)) -> Result<Vec<DiscCost>, BenchError> {
    let (steps, rounds) = if quick { (3, 1) } else { (10, 3) };
    let mut rows = Vec::new();
    for &n in &DISC_COUNTS {
        let columns = (n as f64).sqrt().ceil() as usize;
        let setup = BedSetup::with_discs(n, 16 * columns, 1.0);
        let scene = setup.scene();
        let limits = Limits { memory_bytes: f64::INFINITY, ..Limits::default() };
        let checked = scene.check(&limits).map_err(|e| BenchError::Scene(e.to_string()))?;
        let mut sim = Simulation::<f64>::from_scene(&checked).map_err(|e| BenchError::Scene(e.to_string()))?;
        progress(&format!("disc cost: {n} discs on {} × {} nodes", setup.nodes[0], setup.nodes[1]));
        let coupled = time_steps(&mut sim, steps, rounds)?;
        let mut bare_scene = scene.clone();
        bare_scene.particles.clear();
        bare_scene.dem = None;
        let checked = bare_scene.check(&limits).map_err(|e| BenchError::Scene(e.to_string()))?;
        let mut bare = Simulation::<f64>::from_scene(&checked).map_err(|e| BenchError::Scene(e.to_string()))?;
        let fluid = time_steps(&mut bare, steps, rounds)?;
        rows.push(DiscCost {
            discs: n,
            nodes: setup.nodes,
            steps,
            seconds_per_step: coupled,
            fluid_seconds_per_step: fluid,
            coupling_seconds_per_disc: (coupled - fluid) / n as f64,
            threads: rayon::current_num_threads(),
        });
    }
    Ok(rows)
}

/// Writes the JSON, the chart and the report section.
pub fn write(rows: &[DiscCost], provenance: &crate::provenance::Provenance, out: &Path) -> Result<(), BenchError> {
    let dir = out.join(super::output::BENCH_DIR);
    report::write_json(&dir.join("disc_cost.json"), &serde_json::json!({ "provenance": provenance, "rows": rows }))?;
    let x: Vec<f64> = rows.iter().map(|r| r.discs as f64).collect();
    let ms = |f: fn(&DiscCost) -> f64| rows.iter().map(|r| 1e3 * f(r)).collect::<Vec<f64>>();
    LineChart::new(
        "Cost of a coupled step against the disc count (sedimentation-bed scene)",
        "discs",
        "ms per fluid step",
    )
    .log_log()
    .lines_points("coupled step", &x, &ms(|r| r.seconds_per_step))
    .lines_points("fluid alone, same lattice", &x, &ms(|r| r.fluid_seconds_per_step))
    .lines_points("coupling (difference)", &x, &ms(|r| r.seconds_per_step - r.fluid_seconds_per_step))
    .render_png(&dir.join("disc_cost.png"))?;
    let mut body = String::from(
        "The `sedimentation-bed` scene with n discs on its initial lattice (box 16 mm × ⌈√n⌉ wide, 380–460 nodes per disc, f64, TRT, PSM SC1, 10 DEM sub-steps per fluid step), timed over its first fluid steps (median of rounds); the same lattice without discs gives the fluid's share.\n\n| discs | nodes | ms per step | fluid alone (ms) | coupling per disc and step (µs) |\n|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        body.push_str(&format!(
            "| {} | {} × {} | {:.3} | {:.3} | {:.2} |\n",
            r.discs,
            r.nodes[0],
            r.nodes[1],
            1e3 * r.seconds_per_step,
            1e3 * r.fluid_seconds_per_step,
            1e6 * r.coupling_seconds_per_disc
        ));
    }
    body.push_str(&format!("\n![disc cost]({}/disc_cost.png)\n", super::output::BENCH_DIR));
    report::write_section(out, "performance-discs", "Cost per step against the disc count", &body)?;
    Ok(())
}
