//! `lbdem check SCENE.json`: the dry run. Checks a scene exactly as `lbdem run` does and prints
//! what the run would be — τ, Mach and Reynolds numbers, steps, memory, the wall time estimated
//! from the MLUPS `lbdem bench` measured, and the warnings — with nothing run and nothing written.

use super::Outcome;
use solver::scene::{CheckedScene, CollisionSpec, Limits, Precision, Scene};
use std::path::Path;

/// Reads, parses and checks a scene file; a refusal is printed (naming the file and the field)
/// and returned as [`Outcome::BadInput`].
pub fn load_checked(scene_path: &Path) -> Result<CheckedScene, Outcome> {
    let refuse = |e: &dyn std::fmt::Display| {
        eprintln!("error: {}: {e}", scene_path.display());
        Outcome::BadInput
    };
    let text = std::fs::read_to_string(scene_path).map_err(|e| refuse(&format!("cannot read the scene file: {e}")))?;
    let scene = Scene::from_json(&text).map_err(|e| refuse(&e))?;
    let limits = Limits { memory_bytes: 0.8 * super::available_memory(), ..Limits::default() };
    scene.check(&limits).map_err(|e| refuse(&e))
}

/// One row of a bench run as `performance.json` records it (the fields `lbdem check` needs).
#[derive(Clone, Debug, serde::Deserialize)]
pub struct Run {
    pub operator: String,
    pub precision: String,
    pub threads: usize,
    pub nx: usize,
    pub ny: usize,
    /// Median MLUPS over the rounds.
    pub mlups: f64,
}

/// The bench measurement a scene's speed is estimated from: same operator, precision and thread
/// count, the domain size nearest the scene's (on a log scale).
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedBasis {
    pub mlups: f64,
    pub nodes: usize,
    pub operator: String,
    pub precision: String,
    pub threads: usize,
    /// Commit of the bench run the figure comes from.
    pub commit: Option<String>,
}

/// The lowercase operator name the bench records for a scene's collision.
pub fn operator_name(c: &CollisionSpec) -> &'static str {
    match c {
        CollisionSpec::Bgk => "bgk",
        CollisionSpec::Trt { .. } => "trt",
        CollisionSpec::Mrt { .. } => "mrt",
        CollisionSpec::Kbc => "kbc",
    }
}

/// Picks the bench run nearest a scene of `nodes` lattice nodes.
pub fn speed_basis(
    runs: &[Run],
    operator: &str,
    precision: &str,
    threads: usize,
    nodes: usize,
    commit: Option<String>,
) -> Option<SpeedBasis> {
    let distance = |r: &Run| ((r.nx * r.ny) as f64 / nodes.max(1) as f64).ln().abs();
    runs.iter()
        .filter(|r| r.operator == operator && r.precision == precision && r.threads == threads && r.mlups > 0.0)
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .map(|r| SpeedBasis {
            mlups: r.mlups,
            nodes: r.nx * r.ny,
            operator: r.operator.clone(),
            precision: r.precision.clone(),
            threads: r.threads,
            commit,
        })
}

/// The committed bench results `lbdem check` reads (the default report's).
fn bench_runs() -> Option<(Vec<Run>, Option<String>)> {
    let path = super::validate::default_output(crate::cases::Fidelity::Default).join("bench/performance.json");
    let value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let runs: Vec<Run> = serde_json::from_value(value.get("runs")?.clone()).ok()?;
    let commit = value.pointer("/provenance/commit").and_then(|c| c.as_str()).map(|c| c.chars().take(7).collect());
    Some((runs, commit))
}

/// What `lbdem check` prints for a checked scene, one fact per line.
pub fn describe(checked: &CheckedScene, basis: Option<&SpeedBasis>) -> String {
    let (s, d) = (&checked.scene(), &checked.derived());
    let [nx, ny] = s.lattice.nodes;
    let nodes = nx * ny;
    let discs = s.particles.len();
    let mut lines = vec![
        format!("scene      {}", if s.name.is_empty() { "(unnamed)" } else { &s.name }),
        format!("lattice    {nx} × {ny} nodes, Δx = {:e} m, Δt = {:e} s", s.lattice.dx, s.lattice.dt),
        format!(
            "fluid      τ = {:.6}, ν = {:.4e} m²/s ({:.4e} lattice), operator {}, {}",
            d.tau,
            d.viscosity,
            d.viscosity_lattice,
            operator_name(&s.collision),
            precision_name(s.precision),
        ),
        format!(
            "storage    {}",
            if checked.zero_centred_storage() {
                "zero-centred, f_i − w_i (f32's round-off relative to the flow, not to w_i)"
            } else {
                "plain f_i"
            }
        ),
        format!(
            "scales     U = {:.4e} m/s ({:.4e} lattice), Ma = {:.4}, Re = {:.4}",
            d.velocity_scale, d.velocity_lattice, d.mach, d.reynolds
        ),
        format!(
            "steps      {} fluid steps for {} s{}",
            d.steps,
            s.duration,
            match discs {
                0 => String::new(),
                1 => format!(", 1 disc, {} DEM sub-steps per step", d.dem_substeps),
                n => format!(", {n} discs, {} DEM sub-steps per step", d.dem_substeps),
            }
        ),
        format!("memory     {} estimated", bytes(d.memory_bytes)),
    ];
    lines.push(match basis {
        Some(b) => {
            let seconds = nodes as f64 * d.steps as f64 / (b.mlups * 1e6);
            format!(
                "wall time  ≈ {} at {:.0} MLUPS (lbdem bench{}: {} {}, {} thread{}, {} nodes){}",
                crate::report::format_seconds(seconds),
                b.mlups,
                b.commit.as_deref().map(|c| format!(" at {c}")).unwrap_or_default(),
                b.operator,
                b.precision,
                b.threads,
                if b.threads == 1 { "" } else { "s" },
                b.nodes,
                if discs > 0 { "; the fluid kernel only: coupling and DEM add to it" } else { "" }
            )
        }
        None => "wall time  not estimated: no measured MLUPS for this operator, precision and thread count \
                 (run `lbdem bench`)"
            .to_string(),
    });
    if checked.warnings().is_empty() {
        lines.push("warnings   none".into());
    }
    for w in checked.warnings() {
        lines.push(format!("warning    {w}"));
    }
    lines.join("\n")
}

fn bytes(b: f64) -> String {
    match b {
        b if b >= (1u64 << 30) as f64 => format!("{:.2} GiB", b / (1u64 << 30) as f64),
        b if b >= (1u64 << 20) as f64 => format!("{:.1} MiB", b / (1u64 << 20) as f64),
        b => format!("{:.1} KiB", b / 1024.0),
    }
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// `lbdem check SCENE`: exit 0 when the scene would run, 2 when it is refused.
pub fn check(scene_path: &Path) -> Outcome {
    let checked = match load_checked(scene_path) {
        Ok(c) => c,
        Err(o) => return o,
    };
    let s = &checked.scene();
    let basis = bench_runs().and_then(|(runs, commit)| {
        speed_basis(
            &runs,
            operator_name(&s.collision),
            precision_name(s.precision),
            rayon::current_num_threads(),
            s.lattice.nodes[0] * s.lattice.nodes[1],
            commit,
        )
    });
    println!("{}", describe(&checked, basis.as_ref()));
    Outcome::Success
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(operator: &str, threads: usize, n: usize, mlups: f64) -> Run {
        Run { operator: operator.into(), precision: "f64".into(), threads, nx: n, ny: n, mlups }
    }

    #[test]
    fn the_nearest_size_of_the_same_operator_and_thread_count_is_used() {
        let runs = [
            run("bgk", 2, 256, 200.0),
            run("bgk", 2, 2048, 180.0),
            run("trt", 2, 256, 150.0),
            run("bgk", 1, 256, 90.0),
        ];
        // 652 × 32 nodes is 0.32 × 256²: nearer 256² than 2048² on a log scale.
        assert_eq!(speed_basis(&runs, "bgk", "f64", 2, 652 * 32, None).unwrap().mlups, 200.0);
        assert_eq!(speed_basis(&runs, "bgk", "f64", 2, 1500 * 1500, None).unwrap().mlups, 180.0);
        assert_eq!(speed_basis(&runs, "trt", "f64", 2, 10, None).unwrap().mlups, 150.0);
        assert!(speed_basis(&runs, "mrt", "f64", 2, 10, None).is_none());
        assert!(speed_basis(&runs, "bgk", "f32", 2, 10, None).is_none());
    }
}
