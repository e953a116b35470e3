//! Schäfer & Turek (1996) test case 2D-1: steady flow around a cylinder at Re = 20
//! (Schäfer & Turek 1996, `reference-data/published/schaefer_turek_1996.json`; set-up in [`super::cylinder_setup`]).
//!
//! Reproduces the benchmark's table for 2D-1: C_D, C_L, Δp = p(0.15, 0.2) − p(0.25, 0.2) and the
//! recirculation length L_a, at 10, 20 (quick), 40 (default) and 80 (full, [`CHECKED`] only)
//! cells per diameter, for the three wall treatments (staircase bounce-back, interpolated
//! bounce-back — BFL linear and quadratic —, partially saturated cells), with TRT; BGK, MRT and
//! f32 runs of BFL-linear
//! show what the operator and the precision cost. Each run goes on until the relative spread
//! of C_D over its last 10 % falls below 1e-6 (steady state).

use super::cylinder_setup::{
    run, thin, Benchmark, Operator, Precision, Profile, RunOutput, RunSpec, Stop, Treatment, DIAMETER, HEIGHT, ST_2D1,
};
use super::support::{fit_order, relative_l2, save_scene, save_state};
use super::{Case, CaseError, Fidelity, RunContext, Throughput};
use crate::fem::{load_schaefer_turek, reference_dir, Coordinate, SCHAEFER_TUREK_FILE};
use crate::report::LineChart;
use crate::results::{CaseResult, Check, Series};
use std::collections::BTreeMap;

mod charts;
mod fem_lines;
use charts::{draw_charts, profile_series, ErrorLine};
use fem_lines::default_lines;
pub use fem_lines::{fem_profiles, FemLine};

pub struct Cylinder2d1;

/// Published reference values (FeatFlow benchmark pages, DFG benchmark 2D-1).
pub const CD_REF: f64 = 5.57953523384;
pub const CL_REF: f64 = 0.010618948146;
pub const DP_REF: f64 = 0.11752016697;
/// Accepted intervals of Schäfer & Turek (1996), table of lower and upper bounds, 2D-1.
pub const CD_INTERVAL: [f64; 2] = [5.57, 5.59];
pub const CL_INTERVAL: [f64; 2] = [0.0104, 0.0110];
pub const DP_INTERVAL: [f64; 2] = [0.1172, 0.1176];
pub const LA_INTERVAL: [f64; 2] = [0.0842, 0.0852];
const SOURCE: &str = "Schäfer & Turek (1996), DFG benchmark 2D-1 (FeatFlow reference values and accepted intervals)";

/// Steady-state tolerance on the relative spread of C_D over the last 10 % of a run.
pub const STEADY_TOL: f64 = 1e-6;
/// Longest physical time of a run (s) started from rest: the coarsest runs need about 20–30 s.
pub const MAX_TIME: f64 = 40.0;
/// Longest physical time of a run (s) started from the converged run at N/2, which needs
/// 4–16 s (measured up to N = 40).
pub const MAX_TIME_SEQUENCED: f64 = 20.0;
/// The FEM lines of `reference-data/fem/schaefer_turek_2d1.py`.
pub const FEM_LINES: [&str; 5] = ["x=0.15", "x=0.25", "x=0.3", "x=0.5", "x=1.0"];

/// The interpolated bounce-back that the full run takes to N = 80 (one steady N = 80 run costs
/// about half an hour here): the quadratic variant, the more accurate at every coarser N.
pub const CHECKED: Treatment = Treatment::BflQuadratic;

/// The runs of a fidelity, in order (coarse before fine, f64 before f32). Every treatment runs
/// with TRT at the coarser resolutions; the finest resolution of a fidelity runs only the
/// interpolated bounce-back that the benchmark checks use (staircase and PSM add little there
/// and cost as much), and N = 80 only [`CHECKED`]; BGK, MRT and f32 run BFL-linear up to 20
/// cells.
pub fn matrix(fidelity: Fidelity) -> (Vec<usize>, Vec<RunSpec>) {
    let (ns, all_up_to, variants_up_to): (Vec<usize>, usize, usize) = match fidelity {
        Fidelity::Quick => (vec![10, 20], 20, 0),
        Fidelity::Default => (vec![10, 20, 40], 20, 20),
        Fidelity::Full => (vec![10, 20, 40, 80], 40, 20),
    };
    let mut specs = Vec::new();
    for &n in &ns {
        for t in Treatment::ALL {
            if n <= all_up_to || (t.interpolated() && (n < 80 || t == CHECKED)) {
                specs.push(RunSpec::new(n, t, Operator::Trt, Precision::F64));
            }
        }
        if n <= variants_up_to {
            for op in [Operator::Bgk, Operator::Mrt] {
                specs.push(RunSpec::new(n, Treatment::BflLinear, op, Precision::F64));
            }
            specs.push(RunSpec::new(n, Treatment::BflLinear, Operator::Trt, Precision::F32));
        }
    }
    (ns, specs)
}

/// How a run stops: at steady state within the time budget (f64), or after the time its f64
/// twin took (f32).
fn stop_for(spec: &RunSpec, f64_time: Option<f64>, sequenced: bool) -> Stop {
    let max_time = if sequenced { MAX_TIME_SEQUENCED } else { MAX_TIME };
    match (spec.precision, f64_time) {
        // f32 cannot reach a 1e-6 spread; it runs as long as its f64 twin took.
        (Precision::F32, Some(t)) => Stop::Time { time: t, damping: true },
        _ => Stop::Steady { tol: STEADY_TOL, min_time: ST_2D1.ramp + 2.0, max_time, damping: true },
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Runs every configuration of `specs` with progress over the whole matrix.
fn run_all(
    bench: &Benchmark,
    specs: &[RunSpec],
    lines: &[(f64, Vec<f64>)],
    ctx: &RunContext,
    tp: &mut Throughput,
    diverged: &mut Vec<serde_json::Value>,
) -> Result<Vec<RunOutput>, CaseError> {
    let cost = |s: &RunSpec| (s.n as f64).powi(4);
    let total: f64 = specs.iter().map(cost).sum();
    let mut done = 0.0;
    let mut outs: Vec<RunOutput> = Vec::new();
    for spec in specs {
        let twin = outs
            .iter()
            .find(|o| {
                o.record.scale.n == spec.n
                    && o.record.treatment == spec.treatment
                    && o.record.operator == spec.operator
                    && o.record.precision == Precision::F64
            })
            .map(|o| o.record.physical_time);
        let label = spec.label();
        let before = done;
        let progress = |f: f64| (ctx.progress)((before + f * cost(spec)) / total, &label);
        progress(0.0);
        // Grid sequencing: start from the converged run at half the resolution, if there is one.
        let coarse = outs
            .iter()
            .find(|o| {
                2 * o.record.scale.n == spec.n
                    && o.record.treatment == spec.treatment
                    && o.record.operator == spec.operator
                    && o.record.precision == spec.precision
            })
            .and_then(|o| o.snapshot.as_ref().map(|s| (o, s)));
        // The finer run's scene names the coarser run's folder, which holds its final state.
        if let Some((o, s)) = coarse {
            save_state(&ctx.case_dir, &o.scene.name, s)?;
        }
        let coarse = coarse.map(|(_, s)| s);
        done += cost(spec);
        match run(bench, *spec, stop_for(spec, twin, coarse.is_some()), lines, coarse, &progress) {
            Ok(out) => {
                tp.add(out.record.scale.nodes(), out.record.steps, out.step_seconds);
                save_scene(&ctx.case_dir, &out.scene)?;
                outs.push(out);
            }
            // A diverged variant is a result; a missing checked run fails its checks below.
            Err(e) => diverged.push(serde_json::json!({"run": spec, "diverged": e.to_string()})),
        }
    }
    Ok(outs)
}

impl Case for Cylinder2d1 {
    fn name(&self) -> &'static str {
        "cylinder-2d1"
    }

    fn description(&self) -> &'static str {
        "Schäfer–Turek 2D-1 (Re = 20, steady): C_D, C_L, Δp, L_a for staircase, BFL and PSM walls"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let mut tp = Throughput::new();
        let fem = fem_profiles();
        let lines: Vec<(f64, Vec<f64>)> = match &fem {
            Ok(p) => p.iter().map(|l| (l.x, l.y.clone())).collect(),
            Err(_) => default_lines(),
        };
        let (ns, specs) = matrix(fidelity);
        // The finest resolution a TRT f64 run of treatment `t` has in this fidelity.
        let finest_of = |t: Treatment| {
            specs
                .iter()
                .filter(|s| s.treatment == t && s.operator == Operator::Trt && s.precision == Precision::F64)
                .map(|s| s.n)
                .max()
                .unwrap_or(10)
        };
        let mut diverged = Vec::new();
        let outs = run_all(&ST_2D1, &specs, &lines, ctx, &mut tp, &mut diverged)?;
        let find = |n: usize, t: Treatment, op: Operator, p: Precision| {
            outs.iter().find(|o| {
                o.record.scale.n == n && o.record.treatment == t && o.record.operator == op && o.record.precision == p
            })
        };

        let mut checks = Vec::new();
        let mut series = BTreeMap::new();

        // Convergence is each run's stop rule (recorded per run in the configuration); one check
        // that no f64 run reached its time limit first.
        let unconverged: Vec<String> = outs
            .iter()
            .filter(|o| {
                o.record.precision == Precision::F64
                    && (o.record.cd_spread_last_tenth.is_nan() || o.record.cd_spread_last_tenth > STEADY_TOL)
            })
            .map(|o| format!("{} {} N={}", o.record.treatment.name(), o.record.operator.name(), o.record.scale.n))
            .collect();
        checks.push(Check::at_most(
            format!(
                "f64 runs that reached their time limit before C_D was steady to {STEADY_TOL:e} (of {}){}",
                outs.iter().filter(|o| o.record.precision == Precision::F64).count(),
                if unconverged.is_empty() { String::new() } else { format!(": {}", unconverged.join(", ")) }
            ),
            unconverged.len() as f64,
            0.0,
            "the benchmark values are those of the steady state",
        ));

        // The benchmark values with interpolated bounce-back and TRT at the finest resolution
        // each variant ran at.
        for t in [Treatment::BflLinear, Treatment::BflQuadratic] {
            let finest = finest_of(t);
            let Some(o) = find(finest, t, Operator::Trt, Precision::F64) else {
                return Err(CaseError::Diverged(format!("{} TRT N={finest} did not finish: {diverged:?}", t.name())));
            };
            let r = &o.record;
            let tag = format!("{} TRT N={finest}", t.name());
            if fidelity == Fidelity::Full {
                checks.push(Check::in_interval(format!("C_D, {tag}"), r.cd, CD_INTERVAL[0], CD_INTERVAL[1], SOURCE));
                checks.push(Check::in_interval(
                    format!("Δp (Pa), {tag}"),
                    r.dp,
                    DP_INTERVAL[0],
                    DP_INTERVAL[1],
                    SOURCE,
                ));
                checks.push(Check::in_interval(format!("C_L, {tag}"), r.cl, CL_INTERVAL[0], CL_INTERVAL[1], SOURCE));
            } else {
                checks.push(Check::rel_err(
                    format!("C_D, {tag}"),
                    r.cd,
                    CD_REF,
                    0.01,
                    "the quick and default runs check C_D within 1 % of the FeatFlow reference (reference-data/published/featflow_dfg_2d1_reference.json)",
                ));
            }
        }

        // Convergence of the C_D error with resolution, per treatment (TRT, f64).
        let mut orders = serde_json::Map::new();
        let mut error_lines = Vec::new();
        for t in Treatment::ALL {
            let pts: Vec<(f64, f64)> = ns
                .iter()
                .filter_map(|&n| {
                    find(n, t, Operator::Trt, Precision::F64).map(|o| (n as f64, rel(o.record.cd, CD_REF)))
                })
                .collect();
            let h: Vec<f64> = pts.iter().map(|p| 1.0 / p.0).collect();
            let e: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let (order, _) = fit_order(&h, &e);
            orders.insert(t.name().into(), serde_json::json!(order));
            let mut s = Series::new("cells per diameter N", "relative error of C_D");
            for p in &pts {
                s.push(p.0, p.1);
            }
            series.insert(format!("cd_error_{}", t.name()), s);
            let levels: Vec<usize> = pts.iter().map(|p| p.0 as usize).collect();
            error_lines.push(ErrorLine { treatment: t, points: pts, order });
            if t.interpolated() && levels.len() >= 3 {
                checks.push(Check::at_least(
                    format!("observed order of the C_D error, {} TRT, N ∈ {levels:?}", t.name()),
                    order,
                    1.7,
                    "interpolated bounce-back is second order (Bouzidi, Firdaouss & Lallemand 2001); 1.7 leaves room for the q-pattern scatter",
                ));
            }
        }

        // Velocity profiles against the FEM at the finest resolution (CHECKED, TRT).
        let reference_run = find(finest_of(CHECKED), CHECKED, Operator::Trt, Precision::F64);
        if let Some(o) = reference_run {
            for (k, p) in o.profiles.iter().enumerate() {
                let name = FEM_LINES.get(k).copied().unwrap_or("x=?");
                series.insert(format!("u_profile_{name}"), profile_series(p));
            }
        }
        if let Ok(fem) = &fem {
            for (k, line) in fem.iter().enumerate() {
                let mut s = Series::new("y (m)", "u (m/s)");
                for (yy, uu) in line.y.iter().zip(&line.u) {
                    s.push(*yy, *uu);
                }
                series.insert(format!("u_fem_{}", FEM_LINES[k]), s);
            }
        }
        if fidelity != Fidelity::Quick {
            match (&fem, reference_run) {
                (Ok(fem), Some(o)) => {
                    for (k, line) in fem.iter().enumerate() {
                        let (x, u) = (line.x, &line.u);
                        let lb = &o.profiles[k].u;
                        checks.push(Check::at_most(
                            format!(
                                "relative L2 difference of u(y) from the FEM on x = {x}, {} TRT N={}",
                                CHECKED.name(),
                                finest_of(CHECKED)
                            ),
                            relative_l2(lb, u),
                            0.01,
                            "offline Taylor–Hood P2/P1 reference (reference-data/fem/schaefer_turek_2d1.py); held to 1 %",
                        ));
                    }
                }
                (Err(msg), _) => checks.push(Check::at_most(
                    "relative L2 difference of u(y) from the FEM profiles",
                    f64::NAN,
                    0.01,
                    msg.clone(),
                )),
                _ => {}
            }
        }

        // Force histories: the reference run as `cd`/`cl`, every CHECKED TRT run for the chart.
        if let Some(o) = reference_run {
            let (t, cd) = thin(&o.t, &o.cd, 2000);
            let (_, cl) = thin(&o.t, &o.cl, 2000);
            series.insert("cd".into(), Series { x: t.clone(), y: cd, x_label: "t (s)".into(), y_label: "C_D".into() });
            series.insert("cl".into(), Series { x: t, y: cl, x_label: "t (s)".into(), y_label: "C_L".into() });
        }
        for &n in &ns {
            if let Some(o) = find(n, CHECKED, Operator::Trt, Precision::F64) {
                let (t, cd) = thin(&o.t, &o.cd, 1000);
                let (_, cl) = thin(&o.t, &o.cl, 1000);
                let label =
                    |y: &str| Series { x: t.clone(), y: Vec::new(), x_label: "t (s)".into(), y_label: y.into() };
                series.insert(format!("cd_{}_N{n}", CHECKED.name()), Series { y: cd, ..label("C_D") });
                series.insert(format!("cl_{}_N{n}", CHECKED.name()), Series { y: cl, ..label("C_L") });
            }
        }

        let runs: Vec<serde_json::Value> = outs
            .iter()
            .map(|o| {
                let r = &o.record;
                let mut v = serde_json::to_value(r).unwrap_or_default();
                v["cd_rel_error"] = serde_json::json!(rel(r.cd, CD_REF));
                v["cl_rel_error"] = serde_json::json!(rel(r.cl, CL_REF));
                v["dp_rel_error"] = serde_json::json!(rel(r.dp, DP_REF));
                v["la_in_interval"] = serde_json::json!(r.la.map(|la| (LA_INTERVAL[0]..=LA_INTERVAL[1]).contains(&la)));
                v
            })
            .collect();
        draw_charts(ctx, &series, &error_lines);

        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({
                "fidelity": fidelity.name(),
                "benchmark": ST_2D1,
                "reynolds": ST_2D1.reynolds(),
                "scaling": "diffusive: U_lattice = 0.05·10/N, τ = 0.55 at every N",
                "checked_treatment": CHECKED.name(),
                "inflow": "parabolic, bounce-back of a moving boundary, ramped by sin²(πt/2T_r), T_r = 2 s, for runs from rest",
                "start": "the coarsest run from rest; each finer run from the converged state of the run at N/2 (grid sequencing)",
                "steady_state_acceleration": "selective frequency damping of the populations (Åkervik et al. 2006): χΔ = 1, cut-off at a third of the acoustic quarter-wave frequency; zero at the steady state",
                "outflow": "pressure side at ρ = 1: non-equilibrium extrapolation (Guo, Zheng & Shi 2002) on the halo column",
                "trt_magic": super::cylinder_setup::MAGIC,
                "psm": "Noble–Torczynski B(ε, τ), solid collision SC1, exact disc area per cell, u_s = 0",
                "probes": "bilinear in fluid nodes; near walls a least-squares quadratic through fluid nodes within 3 cells",
                "reference": {"C_D": CD_REF, "C_L": CL_REF, "delta_p": DP_REF, "intervals": {
                    "C_D": CD_INTERVAL, "C_L": CL_INTERVAL, "delta_p": DP_INTERVAL, "L_a": LA_INTERVAL}, "source": SOURCE},
                "fem": fem.as_ref().map(|_| format!("reference-data/fem/{SCHAEFER_TUREK_FILE}")).unwrap_or_else(|e| e.clone()),
                "cd_error_orders": orders,
                "runs": runs,
                "diverged": diverged,
            }),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}
