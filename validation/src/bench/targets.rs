//! The issue's targets, evaluated on one benchmark run: bandwidth fractions, operator and
//! precision ratios, cache-resident against memory-bound sizes, lbmpy side by side, the scene
//! overheads and the coupled scenes.

use super::{BenchReport, Target, OPERATORS};

fn target(name: String, value: f64, limit: f64, note: String) -> Target {
    Target { passed: value.is_finite() && value >= limit, name, value, limit, comparator: ">=".into(), note }
}

/// A target that holds when `value` is at most `limit`.
fn target_at_most(name: String, value: f64, limit: f64, note: String) -> Target {
    Target { passed: value.is_finite() && value <= limit, name, value, limit, comparator: "<=".into(), note }
}

/// lbmpy's best within this fraction of the ceiling: lbdem must then reach
/// [`NEAR_CEILING_TARGET`] of the ceiling instead of [`LBMPY_RATIO_TARGET`] × lbmpy.
const LBMPY_NEAR_CEILING: f64 = 0.8;
const NEAR_CEILING_TARGET: f64 = 0.95;
const LBMPY_RATIO_TARGET: f64 = 1.2;

/// lbdem's BGK against lbmpy's best at `memory_n`² on all threads, per precision: ≥ 1.2×
/// lbmpy, or ≥ 0.95 of the ceiling when lbmpy's best is itself within 20 % of it. Without
/// the comparison the target is listed as not run, and does not hold.
fn lbmpy_targets(r: &BenchReport, memory_n: usize) -> Vec<Target> {
    let all = r.machine.threads;
    let mut out = Vec::new();
    for p in ["f64", "f32"] {
        let name = format!("{p} BGK, {all} threads, {memory_n}²: against lbmpy's best");
        let row = r
            .comparison
            .iter()
            .find(|x| x.precision == p && x.threads == all && x.n == memory_n && x.lbmpy_mlups.is_finite());
        out.push(match row {
            Some(x) if x.lbmpy_fraction_of_ceiling >= LBMPY_NEAR_CEILING => target(
                format!("{name}, lbdem's fraction of the ceiling (lbmpy is within 20 % of it)"),
                x.lbdem_fraction_of_ceiling,
                NEAR_CEILING_TARGET,
                format!(
                    "lbmpy {} at {:.1} MLUPS = {:.2} of the ceiling; lbdem {:.1} MLUPS, lbdem / lbmpy {:.2}",
                    x.lbmpy_variant.as_deref().unwrap_or("?"),
                    x.lbmpy_mlups,
                    x.lbmpy_fraction_of_ceiling,
                    x.lbdem_mlups,
                    x.ratio
                ),
            ),
            Some(x) => target(
                format!("{name}, lbdem / lbmpy MLUPS"),
                x.ratio,
                LBMPY_RATIO_TARGET,
                format!(
                    "lbmpy {} at {:.1} MLUPS = {:.2} of the ceiling; lbdem {:.1} MLUPS = {:.2}",
                    x.lbmpy_variant.as_deref().unwrap_or("?"),
                    x.lbmpy_mlups,
                    x.lbmpy_fraction_of_ceiling,
                    x.lbdem_mlups,
                    x.lbdem_fraction_of_ceiling
                ),
            ),
            None => Target {
                name: format!("{name}, lbdem / lbmpy MLUPS"),
                value: f64::NAN,
                limit: LBMPY_RATIO_TARGET,
                comparator: ">=".into(),
                passed: false,
                note: format!("comparison {}", r.competitor_note),
            },
        });
    }
    out
}

/// The coupled scenes against the bare kernel at their size (per pool), and the cost of the
/// discs in the DKT domain over its bare step. A scene that was not measured fails.
fn coupling_targets(r: &BenchReport) -> Vec<Target> {
    use super::coupled::{COST_DISCS, COST_LIMIT, SCENES};
    let mut out = Vec::new();
    let mut threads = vec![1];
    if r.machine.threads > 1 {
        threads.push(r.machine.threads);
    }
    for (scene, limit) in SCENES {
        for &t in &threads {
            let row = r.coupled.iter().find(|c| c.scene == scene && c.threads == t);
            out.push(target(
                format!("{scene}, {t} thread(s): coupled scene / bare kernel MLUPS at its size"),
                row.map(|c| c.scene_vs_bare).unwrap_or(f64::NAN),
                limit,
                row.map(|c| {
                    format!(
                        "{} × {} fluid nodes, {} disc(s), {} DEM sub-steps; fastest samples; medians {:.1} against {:.1} MLUPS",
                        c.nx, c.ny, c.discs, c.dem_substeps, c.scene_mlups, c.bare_kernel_mlups
                    )
                })
                .unwrap_or_else(|| "not measured".into()),
            ));
        }
    }
    let cost = r.disc_cost.as_ref();
    out.push(target_at_most(
        format!("{COST_DISCS} discs in the DKT domain, {} threads: coupling cost / bare step", r.machine.threads),
        cost.map(|c| c.overhead_fraction).unwrap_or(f64::NAN),
        COST_LIMIT,
        cost.map(|c| {
            format!(
                "per step: bare {:.0} µs, solid map {:.0} µs, PSM overlay {:.0} µs, DEM {:.0} µs ({} covered cells)",
                c.bare_us, c.map_us, c.overlay_us, c.dem_us, c.covered_cells
            )
        })
        .unwrap_or_else(|| "not measured".into()),
    ));
    out
}

/// The issue's targets, evaluated on the report's medians (the notes add the ratio of the
/// fastest samples, which interference from other jobs touches least).
pub fn targets(r: &BenchReport, cache_n: usize, memory_n: usize) -> Vec<Target> {
    let all = r.machine.threads;
    let mlups = |op: &str, p: &str, t: usize, n: usize| r.run(op, p, t, n).map(|x| x.mlups).unwrap_or(f64::NAN);
    let frac =
        |op: &str, p: &str, t: usize, n: usize| r.run(op, p, t, n).map(|x| x.fraction_of_ceiling).unwrap_or(f64::NAN);
    let best = |op: &str, p: &str, t: usize, n: usize| r.run(op, p, t, n).map(|x| x.mlups_max).unwrap_or(f64::NAN);
    let ceiling = |t: usize| r.ceilings.iter().find(|c| c.threads == t);
    let mut out = Vec::new();

    for p in ["f64", "f32"] {
        let basis = ceiling(all)
            .map(|c| {
                let (bytes, m) = if p == "f32" { (72, c.mlups_f32) } else { (144, c.mlups_f64) };
                format!("ceiling {:.1} GB/s ({}, {all} threads) ÷ {bytes} B = {m:.1} MLUPS", c.bandwidth_gbs, c.basis)
            })
            .unwrap_or_default();
        out.push(target(
            format!("{p} BGK, {all} threads, {memory_n}²: fraction of the ceiling"),
            frac("bgk", p, all, memory_n),
            0.85,
            basis,
        ));
    }
    let f16_vs_f32 =
        |m: &dyn Fn(&str, &str, usize, usize) -> f64| m("bgk", "f16", all, memory_n) / m("bgk", "f32", all, memory_n);
    out.push(target(
        format!("f16 BGK, {all} threads, {memory_n}²: fraction of its 36-B ceiling"),
        frac("bgk", "f16", all, memory_n),
        0.7,
        format!(
            "populations in binary16, collided in f32 (bare kernel); against the f32 run: {:.2}× (fastest samples {:.2}×)",
            f16_vs_f32(&mlups),
            f16_vs_f32(&best)
        ),
    ));
    out.extend(lbmpy_targets(r, memory_n));
    for op in OPERATORS {
        out.push(target(
            format!("{op}, {all} threads, {memory_n}²: f32 / f64 MLUPS"),
            mlups(op, "f32", all, memory_n) / mlups(op, "f64", all, memory_n),
            1.7,
            format!(
                "half the bytes per update; fastest samples {:.2}",
                best(op, "f32", all, memory_n) / best(op, "f64", all, memory_n)
            ),
        ));
    }
    for p in ["f64", "f32"] {
        // KBC: at most 1.3× BGK's cost per update.
        for (op, limit) in [("trt", 0.9), ("mrt", 0.8), ("kbc", 1.0 / 1.3)] {
            out.push(target(
                format!("{p}, {all} threads, {memory_n}²: {op} / bgk MLUPS"),
                mlups(op, p, all, memory_n) / mlups("bgk", p, all, memory_n),
                limit,
                format!("fastest samples {:.2}", best(op, p, all, memory_n) / best("bgk", p, all, memory_n)),
            ));
        }
    }
    if all > 1 {
        let scaling = match (ceiling(1), ceiling(all)) {
            (Some(a), Some(b)) => b.bandwidth_gbs / a.bandwidth_gbs,
            _ => f64::NAN,
        };
        for p in ["f64", "f32"] {
            if scaling >= 1.6 {
                out.push(target(
                    format!("{p} BGK, {memory_n}²: {all} threads / 1 thread MLUPS"),
                    mlups("bgk", p, all, memory_n) / mlups("bgk", p, 1, memory_n),
                    1.6,
                    format!(
                        "the bandwidth itself scales ×{scaling:.2}; fastest samples {:.2}",
                        best("bgk", p, all, memory_n) / best("bgk", p, 1, memory_n)
                    ),
                ));
            } else {
                out.push(target(
                    format!(
                        "{p} BGK, {memory_n}²: fraction of the {all}-thread ceiling / fraction of the 1-thread ceiling"
                    ),
                    frac("bgk", p, all, memory_n) / frac("bgk", p, 1, memory_n),
                    0.95,
                    format!(
                        "the bandwidth scales only ×{scaling:.2} from 1 to {all} threads, so the criterion is the same \
                         fraction of the {all}-thread ceiling (within 5 %); MLUPS ratio {:.2}",
                        mlups("bgk", p, all, memory_n) / mlups("bgk", p, 1, memory_n)
                    ),
                ));
            }
        }
    }
    let mut threads = vec![1];
    if all > 1 {
        threads.push(all);
    }
    for p in ["f64", "f32"] {
        for &t in &threads {
            let worst = OPERATORS
                .iter()
                .map(|op| mlups(op, p, t, cache_n) / mlups(op, p, t, memory_n))
                .fold(f64::INFINITY, |a, b| if b.is_nan() { f64::NAN } else { a.min(b) });
            out.push(target(
                format!("{p}, {t} thread(s): {cache_n}² MLUPS / {memory_n}² MLUPS (worst operator)"),
                worst,
                1.0,
                "the cache-resident size must not be slower".into(),
            ));
        }
    }
    for o in &r.overheads {
        let what = format!("{} BGK {}², {} thread(s)", o.precision, o.nx, o.threads);
        out.push(target(
            format!("{what}: scene without particles or body force / bare kernel"),
            o.scene_vs_bare,
            0.97,
            format!("fastest samples; medians {:.1} against {:.1} MLUPS", o.scene_mlups, o.bare_kernel_mlups),
        ));
        out.push(target(
            format!("{what}: scene with body force / bare kernel with the forcing term"),
            o.forced_scene_vs_forced_bare,
            0.97,
            format!(
                "fastest samples; medians {:.1} against {:.1} MLUPS; the term itself costs {:.0} % of the unforced kernel",
                o.scene_with_body_force_mlups,
                o.bare_kernel_forced_mlups,
                100.0 * (1.0 - o.forcing_term_cost)
            ),
        ));
    }
    out.extend(coupling_targets(r));
    out
}

/// A report with round numbers for the tests of the targets and of the written section.
#[cfg(test)]
pub mod fixture {
    use crate::bench::coupled::CoupledScene;
    use crate::bench::coupling_cost::PartCost;
    use crate::bench::{BenchReport, Ceiling, Machine, Overhead, Run};
    use std::collections::BTreeMap;

    pub fn run(op: &str, p: &str, threads: usize, n: usize, mlups: f64, ceiling_gbs: f64) -> Run {
        let bytes = crate::bench::bytes_per_update(p);
        Run {
            operator: op.into(),
            precision: p.into(),
            threads,
            nx: n,
            ny: n,
            mlups,
            mlups_min: mlups,
            mlups_max: mlups,
            samples: 1,
            cpu_share: 1.0,
            bytes_per_update: bytes,
            fraction_of_ceiling: mlups / (ceiling_gbs * 1e3 / bytes),
            role: String::new(),
            isa: "avx2".into(),
            stores: "cached".into(),
            prefetch_lines: 8,
        }
    }

    pub fn report(bw1: f64, bw2: f64) -> BenchReport {
        let mut runs = Vec::new();
        for (t, bw) in [(1, bw1), (2, bw2)] {
            for p in ["f64", "f32", "f16"] {
                let scale = 144.0 / crate::bench::bytes_per_update(p) * bw * 1e3 / 144.0;
                for (op, k) in [("bgk", 0.9), ("trt", 0.88), ("mrt", 0.85), ("kbc", 0.8)] {
                    runs.push(run(op, p, t, 256, 1.2 * k * scale, bw));
                    runs.push(run(op, p, t, 2048, k * scale, bw));
                }
            }
        }
        let ceiling = |threads, bw: f64| Ceiling {
            threads,
            bandwidth_gbs: bw,
            basis: "copy_nt".into(),
            mlups_f64: bw * 1e3 / 144.0,
            mlups_f32: bw * 1e3 / 72.0,
        };
        BenchReport {
            quick: false,
            provenance: crate::provenance::Recorder::start_named("default").finish(),
            machine: Machine {
                cpu: "test".into(),
                threads: 2,
                isa: "avx2".into(),
                l3_cache: None,
                huge_pages: None,
                load_average_before: None,
                load_average_after: None,
            },
            bandwidth_gbs: BTreeMap::new(),
            bandwidth_cpu_share: BTreeMap::new(),
            bandwidth_array_bytes: 0,
            ceilings: vec![ceiling(1, bw1), ceiling(2, bw2)],
            runs,
            instructions: Vec::new(),
            prefetch: Vec::new(),
            storage_accuracy: Vec::new(),
            coupled: ["settling-paper", "dkt-paper"]
                .iter()
                .flat_map(|&scene| {
                    [1, 2].map(|threads| CoupledScene {
                        scene: scene.into(),
                        nx: 30,
                        ny: 650,
                        discs: 1,
                        dem_substeps: 8,
                        threads,
                        samples: 1,
                        bare_kernel_mlups: 100.0,
                        scene_mlups: 85.0,
                        scene_vs_bare: 0.85,
                        median_ratio: 0.85,
                        cpu_share: 1.0,
                        limit: 0.7,
                    })
                })
                .collect(),
            disc_cost: Some(PartCost {
                discs: 100,
                nodes: 100_000,
                covered_cells: 12_000,
                bare_us: 400.0,
                map_us: 100.0,
                overlay_us: 150.0,
                dem_us: 50.0,
                ns_per_covered_cell: 20.0,
                overhead_fraction: 0.75,
            }),
            cycle_counter: "instructions per cycle not counted: test".into(),
            overheads: vec![Overhead {
                precision: "f64".into(),
                nx: 2048,
                ny: 2048,
                threads: 2,
                bare_kernel_mlups: 100.0,
                scene_mlups: 98.0,
                bare_kernel_forced_mlups: 90.0,
                scene_with_body_force_mlups: 88.0,
                samples: 1,
                scene_vs_bare: 0.98,
                forced_scene_vs_forced_bare: 88.0 / 90.0,
                forcing_term_cost: 0.9,
                median_ratios: [0.98, 88.0 / 90.0, 0.9],
                cpu_share: 1.0,
            }],
            targets: Vec::new(),
            competitor: None,
            competitor_note: "not run: started without `--compare lbmpy`".into(),
            comparison: Vec::new(),
            wall_seconds: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::report;
    use super::*;

    #[test]
    fn targets_follow_the_issue_and_switch_the_thread_criterion_with_bandwidth_scaling() {
        // Bandwidth that scales: the 2-thread target is the MLUPS ratio.
        let t = targets(&report(12.0, 22.0), 256, 2048);
        let get = |t: &[Target], s: &str| t.iter().find(|x| x.name.contains(s)).cloned().unwrap();
        let frac = get(&t, "fraction of the ceiling");
        assert!((frac.value - 0.9).abs() < 1e-12 && frac.passed);
        assert!(get(&t, "bgk, 2 threads, 2048²: f32 / f64").passed);
        let mrt = get(&t, "f64, 2 threads, 2048²: mrt / bgk");
        assert!((mrt.value - 0.85 / 0.9).abs() < 1e-12 && mrt.passed);
        let threads = get(&t, "f64 BGK, 2048²: 2 threads / 1 thread");
        assert!((threads.value - 22.0 / 12.0).abs() < 1e-12 && threads.passed);
        assert!(t
            .iter()
            .filter(|x| x.name.contains("(worst operator)"))
            .all(|x| x.passed && (x.value - 1.2).abs() < 1e-9));
        let mrt32 = get(&t, "f32, 2 threads, 2048²: mrt / bgk");
        assert_eq!(mrt32.limit, 0.8);
        assert!(get(&t, "f32 BGK, 2 threads, 2048²: fraction of the ceiling").passed);
        let f16 = get(&t, "f16 BGK, 2 threads, 2048²: fraction of its 36-B ceiling");
        assert!((f16.value - 0.9).abs() < 1e-12 && f16.passed && f16.limit == 0.7);
        // Without `--compare lbmpy` the competitor targets say so and do not hold.
        for p in ["f64", "f32"] {
            let l = get(&t, &format!("{p} BGK, 2 threads, 2048²: against lbmpy"));
            assert!(!l.passed && l.value.is_nan() && l.note.contains("not run"), "{l:?}");
        }
        assert!(get(&t, "dkt-paper, 2 thread(s): coupled scene / bare kernel").passed);
        let cost = get(&t, "100 discs in the DKT domain");
        assert!(cost.passed && cost.comparator == "<=" && (cost.value - 0.75).abs() < 1e-12);
        assert!(t.iter().filter(|x| !x.name.contains("against lbmpy")).all(|x| x.passed), "{t:#?}");
        // Bandwidth that does not scale: the same fraction of each ceiling.
        let t = targets(&report(16.0, 17.0), 256, 2048);
        let threads = get(&t, "f64 BGK, 2048²: fraction of the 2-thread ceiling");
        assert!((threads.value - 1.0).abs() < 1e-12 && threads.passed);
        // A missing run fails its target rather than passing it.
        let mut r = report(12.0, 22.0);
        r.runs.retain(|x| !(x.operator == "trt" && x.precision == "f32") && x.precision != "f16");
        r.coupled.retain(|c| c.scene != "settling-paper");
        r.disc_cost.as_mut().unwrap().overhead_fraction = 1.5;
        let t = targets(&r, 256, 2048);
        assert!(!get(&t, "trt, 2 threads, 2048²: f32 / f64").passed);
        assert!(!get(&t, "f16 BGK, 2 threads, 2048²").passed);
        let settling = get(&t, "settling-paper, 2 thread(s)");
        assert!(!settling.passed && settling.note == "not measured");
        assert!(!get(&t, "100 discs in the DKT domain").passed);
    }

    #[test]
    fn the_lbmpy_target_switches_to_the_ceiling_when_lbmpy_is_near_it() {
        let mut r = report(12.0, 22.0);
        // lbdem's f64 BGK at 2048², 2 threads: 0.9 of the 152.8 MLUPS ceiling = 137.5 MLUPS.
        for (lbmpy, criterion, value, passed) in
            [(100.0, "lbdem / lbmpy", 137.5 / 100.0, true), (130.0, "fraction of the ceiling", 0.9, false)]
        {
            let json = format!(
                r#"{{"runs": [{{"n": 2048, "precision": "f64", "threads": 2, "variant": "vectorized-nt",
                "mlups_median": {lbmpy}}}], "best": {{}}, "errors": []}}"#
            );
            let c = crate::bench::competitor::parse_lbmpy(&json).unwrap();
            r.comparison =
                crate::bench::competitor::comparison_rows(&r.runs, &r.ceilings, &c, &[(2048, "memory-bound")]);
            let t = targets(&r, 256, 2048);
            let l = t.iter().find(|x| x.name.starts_with("f64 BGK, 2 threads, 2048²: against lbmpy")).unwrap();
            assert!(l.name.contains(criterion), "{l:?}");
            assert!((l.value - value).abs() < 2e-3 && l.passed == passed, "{l:?}");
            // f32 did not run on the competitor's side: not a pass.
            let f32 = t.iter().find(|x| x.name.starts_with("f32 BGK, 2 threads, 2048²: against lbmpy")).unwrap();
            assert!(!f32.passed && f32.value.is_nan());
        }
    }
}
