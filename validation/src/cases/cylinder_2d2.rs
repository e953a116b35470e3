//! Schäfer & Turek (1996) test case 2D-2: periodic vortex shedding behind a cylinder at
//! Re = 100 (set-up in [`super::cylinder_setup`]).
//!
//! After a transient the lift oscillates periodically; over the last [`WINDOW`] seconds of the
//! run the case takes C_D,max and C_L,max (the largest values reached) and the Strouhal number
//! St = D f / Ū from the lift signal: f is the number of upward crossings of C_L through its
//! window mean, minus one, over the time between the first and the last of them (crossing
//! times by linear interpolation between steps).
//!
//! The criterion is FeatFlow's level-6 solution (Q2/P1disc, k = 1/1600 s;
//! `reference-data/published/featflow_dfg2d2.json`): C_D,max, C_D,min, C_L,max, C_L,min, the lift
//! amplitude and asymmetry, and St, with tolerances fixed before the runs (see [`Tolerances`]).
//! The 1996 intervals came from the spread of the 1996 participants; FeatFlow's converged
//! C_L,max (0.98658) lies below [0.99, 1.01], so they are reported as context, not checked. The
//! offline finite-element solution (`reference-data/fem/schaefer_turek_2d2.py`) has only two
//! mesh levels, which leave its C_L uncertain by 2.6 %: it is reported, not checked.

use super::cylinder_setup::{
    run, thin, upward_crossings, Operator, Precision, RunOutput, RunSpec, Stop, Treatment, DIAMETER, ST_2D2,
};
use super::{Case, CaseError, Fidelity, RunContext, Throughput};
use crate::fem::{load_schaefer_turek_2d2, reference_dir, SchaeferTurek2d2Fem, SCHAEFER_TUREK_2D2_FILE};
use crate::published::{featflow_2d2_level6, published_dir, Featflow2d2Level};
use crate::report::{write_section, LineChart};
use crate::results::{CaseResult, Check, Series};
use std::collections::BTreeMap;

mod report;
use report::{draw_charts, fem_summary, write_context_section};

pub struct Cylinder2d2;

/// Accepted intervals of Schäfer & Turek (1996), table of lower and upper bounds, 2D-2:
/// published context, not criteria.
pub const CD_MAX_INTERVAL: [f64; 2] = [3.22, 3.24];
pub const CL_MAX_INTERVAL: [f64; 2] = [0.99, 1.01];
pub const ST_INTERVAL: [f64; 2] = [0.295, 0.305];
const SOURCE_1996: &str = "Schäfer & Turek (1996), DFG benchmark 2D-2, accepted intervals";
const SOURCE: &str = "FeatFlow DFG 2D-2 level 6, Q2/P1disc, k = 1/1600 (reference-data/published/featflow_dfg2d2.json)";

/// Tolerances against FeatFlow level 6, fixed before the runs. Full (N = 60): 0.5 % on the
/// force extrema and amplitude and 0.3 % on St, above the reference's own ≤ 0.04 % change under
/// its last level and time-step refinements. Default (N = 40) and quick (N = 20): 2 % and 1 %. The
/// asymmetry C_L,max + C_L,min (−0.0347 at level 6) within ±0.01 absolute at every fidelity.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Tolerances {
    pub extrema: f64,
    pub strouhal: f64,
    pub asymmetry: f64,
}

impl Tolerances {
    pub fn of(fidelity: Fidelity) -> Self {
        match fidelity {
            Fidelity::Full => Self { extrema: 0.005, strouhal: 0.003, asymmetry: 0.01 },
            _ => Self { extrema: 0.02, strouhal: 0.01, asymmetry: 0.01 },
        }
    }
}

/// The periodic state counts as reached when the lift amplitude of the window's two halves
/// differs by less than this (FeatFlow's series is periodic to 1e-7).
pub const PERIODIC_DRIFT: f64 = 0.01;

/// Physical time simulated after the inflow ramp (s), and the measurement window at its end (s).
pub const AFTER_RAMP: f64 = 8.0;
/// The inflow ramp: 8 acoustic quarter-wave periods of the channel, at least 1 s (4 s at N = 20,
/// 2 s at N = 40, 1.33 s at N = 60).
pub const RAMP_PERIODS: f64 = 8.0;
pub const RAMP_SHORTEST: f64 = 1.0;
pub const WINDOW: f64 = 3.0;

/// The periodic-state quantities of one run.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Shedding {
    pub cd_max: f64,
    pub cd_min: f64,
    pub cd_mean: f64,
    pub cl_max: f64,
    pub cl_min: f64,
    pub cl_mean: f64,
    pub strouhal: f64,
    /// Upward crossings of C_L used for the frequency.
    pub periods: usize,
    /// Relative difference of the C_L amplitude between the two halves of the window: how
    /// periodic the signal is.
    pub amplitude_drift: f64,
}

/// Shedding statistics of a force history over `[t_end − window, t_end]`.
pub fn shedding(t: &[f64], cd: &[f64], cl: &[f64], window: f64) -> Shedding {
    let t_end = *t.last().unwrap_or(&0.0);
    let t0 = t_end - window;
    let idx: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= t0).collect();
    let max = |v: &[f64], ks: &[usize]| ks.iter().map(|&k| v[k]).fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64], ks: &[usize]| ks.iter().map(|&k| v[k]).fold(f64::INFINITY, f64::min);
    let mean = |v: &[f64], ks: &[usize]| ks.iter().map(|&k| v[k]).sum::<f64>() / ks.len().max(1) as f64;
    let cl_mean = mean(cl, &idx);
    let ups = upward_crossings(t, cl, cl_mean, t0);
    let strouhal = if ups.len() >= 2 {
        let f = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
        DIAMETER * f / ST_2D2.u_mean()
    } else {
        f64::NAN
    };
    let half = idx.len() / 2;
    let amp = |ks: &[usize]| max(cl, ks) - min(cl, ks);
    let (a1, a2) = (amp(&idx[..half]), amp(&idx[half..]));
    Shedding {
        cd_max: max(cd, &idx),
        cd_min: min(cd, &idx),
        cd_mean: mean(cd, &idx),
        cl_max: max(cl, &idx),
        cl_min: min(cl, &idx),
        cl_mean,
        strouhal,
        periods: ups.len().saturating_sub(1),
        amplitude_drift: ((a2 - a1) / a2).abs(),
    }
}

/// The interpolated bounce-back whose finest run the checks use: the quadratic variant, the
/// more accurate of the two at every resolution of `cylinder-2d1`'s convergence study (C_D
/// error 1.2 / 0.26 / 0.05 % at N = 10 / 20 / 40 against 1.6 / 0.47 / 0.11 % for linear).
/// The finest resolution runs only this variant.
pub const CHECKED: Treatment = Treatment::BflQuadratic;

/// The runs of a fidelity: every treatment with TRT at N = 20 (and 40 in the full run), the
/// checked variant at the finest N (quick 20, default 40, full 60), and BGK, MRT and f32 runs
/// of BFL-linear at N = 20.
pub fn matrix(fidelity: Fidelity) -> (Vec<usize>, Vec<RunSpec>) {
    let f64trt = |n, t| RunSpec::new(n, t, Operator::Trt, Precision::F64);
    let variants = |v: &mut Vec<RunSpec>| {
        v.push(RunSpec::new(20, Treatment::BflLinear, Operator::Bgk, Precision::F64));
        v.push(RunSpec::new(20, Treatment::BflLinear, Operator::Mrt, Precision::F64));
        v.push(RunSpec::new(20, Treatment::BflLinear, Operator::Trt, Precision::F32));
    };
    match fidelity {
        Fidelity::Quick => (vec![20], vec![f64trt(20, CHECKED)]),
        // N = 20 resolves St and the lift but not the drag extrema (C_D,max +4.7 %), so the
        // default checks the checked variant at N = 40.
        Fidelity::Default => {
            let mut v: Vec<RunSpec> = Treatment::ALL.iter().map(|&t| f64trt(20, t)).collect();
            variants(&mut v);
            v.push(f64trt(40, CHECKED));
            (vec![20, 40], v)
        }
        Fidelity::Full => {
            let mut v: Vec<RunSpec> = Treatment::ALL.iter().map(|&t| f64trt(20, t)).collect();
            variants(&mut v);
            v.extend(Treatment::ALL.iter().map(|&t| f64trt(40, t)));
            // N = 60 (15 min here); one N = 80 run (8 s after the ramp) would take about 2.5 h.
            v.push(f64trt(60, CHECKED));
            (vec![20, 40, 60], v)
        }
    }
}

impl Case for Cylinder2d2 {
    fn name(&self) -> &'static str {
        "cylinder-2d2"
    }

    fn description(&self) -> &'static str {
        "Schäfer–Turek 2D-2 (Re = 100, periodic): C_D and C_L extrema, lift asymmetry and St against FeatFlow level 6"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let featflow = featflow_2d2_level6(&published_dir()).map_err(CaseError::Reference)?;
        let fem = load_schaefer_turek_2d2(&reference_dir()).map_err(|e| CaseError::Reference(e.to_string()))?;
        let mut tp = Throughput::new();
        let (ns, specs) = matrix(fidelity);
        let finest = *ns.last().unwrap_or(&20);
        let cost = |s: &RunSpec| (s.n as f64).powi(4);
        let total: f64 = specs.iter().map(cost).sum();
        let mut done = 0.0;
        let mut outs: Vec<(RunOutput, Shedding)> = Vec::new();
        let mut diverged = Vec::new();
        for spec in &specs {
            let label = spec.label();
            let before = done;
            let progress = |f: f64| (ctx.progress)((before + f * cost(spec)) / total, &label);
            done += cost(spec);
            let bench = ST_2D2.with_ramp_periods(spec.n, RAMP_PERIODS, RAMP_SHORTEST);
            let duration = bench.ramp + AFTER_RAMP;
            match run(&bench, *spec, Stop::Time { time: duration, damping: false }, &[], None, &progress) {
                Ok(out) => {
                    tp.add(out.record.scale.nodes(), out.record.steps, out.step_seconds);
                    super::support::save_scene(&ctx.case_dir, &out.scene)?;
                    let sh = shedding(&out.t, &out.cd, &out.cl, WINDOW);
                    outs.push((out, sh));
                }
                // A variant that diverges is a result too; the checked run's absence is an error.
                Err(e) => diverged.push(serde_json::json!({"run": spec, "diverged": e.to_string()})),
            }
        }
        let checked = |o: &RunOutput| {
            o.record.scale.n == finest
                && o.record.treatment == CHECKED
                && o.record.operator == Operator::Trt
                && o.record.precision == Precision::F64
        };
        let Some((o, sh)) = outs.iter().find(|(o, _)| checked(o)) else {
            return Err(CaseError::Diverged(format!(
                "the checked run ({} TRT f64, N = {finest}) did not finish: {diverged:?}",
                CHECKED.name()
            )));
        };
        let tag = format!("{} TRT N={finest}", CHECKED.name());
        let tol = Tolerances::of(fidelity);
        let checks = featflow_checks(sh, &featflow, tol, &tag);
        let mut series = BTreeMap::new();
        let (t, cd) = thin(&o.t, &o.cd, 4000);
        let (_, cl) = thin(&o.t, &o.cl, 4000);
        series.insert("cd".into(), Series { x: t.clone(), y: cd, x_label: "t (s)".into(), y_label: "C_D".into() });
        series.insert("cl".into(), Series { x: t, y: cl, x_label: "t (s)".into(), y_label: "C_L".into() });
        for (o, sh) in
            outs.iter().filter(|(o, _)| o.record.precision == Precision::F64 && o.record.operator == Operator::Trt)
        {
            let r = &o.record;
            for (key, label, v) in
                [("strouhal", "St", sh.strouhal), ("cd_max", "C_D,max", sh.cd_max), ("cl_max", "C_L,max", sh.cl_max)]
            {
                series
                    .entry(format!("{key}_{}", r.treatment.name()))
                    .or_insert_with(|| Series::new("cells per diameter N", label))
                    .push(r.scale.n as f64, v);
            }
        }
        let runs: Vec<serde_json::Value> = outs
            .iter()
            .map(|(o, sh)| {
                let mut v = serde_json::to_value(&o.record).unwrap_or_default();
                v["shedding"] = serde_json::to_value(sh).unwrap_or_default();
                // Errors against FeatFlow level 6, for accuracy-against-cost plots.
                let rel = |x: f64, r: f64| ((x - r) / r).abs();
                v["cd_max_rel_error"] = serde_json::json!(rel(sh.cd_max, featflow.cd_max));
                v["cl_max_rel_error"] = serde_json::json!(rel(sh.cl_max, featflow.cl_max));
                v["st_rel_error"] = serde_json::json!(rel(sh.strouhal, featflow.st));
                v
            })
            .collect();
        draw_charts(ctx, &series, &featflow);
        write_context_section(ctx, fidelity, &outs, &featflow, &fem, &tag, sh);

        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({
                "fidelity": fidelity.name(),
                "benchmark": ST_2D2,
                "reynolds": ST_2D2.reynolds(),
                "scaling": "diffusive: U_lattice = 0.05·20/N, τ = 0.52 at every N (the lattice Mach number of each run is scale.mach in runs)",
                "inflow": "parabolic, bounce-back of a moving boundary, ramped by sin²(πt/2T_r), T_r = max(1 s, 8 acoustic quarter-wave periods of the channel)",
                "outflow": "pressure side at ρ = 1: non-equilibrium extrapolation (Guo, Zheng & Shi 2002) on the halo column",
                "trt_magic": super::cylinder_setup::MAGIC,
                "duration_s": "ramp + 8 s",
                "window_s": WINDOW,
                "checked_treatment": CHECKED.name(),
                "strouhal_method": "upward crossings of C_L through its window mean; f = (crossings − 1)/(last − first)",
                "tolerances": tol,
                "featflow_level_6": featflow,
                "intervals_1996": intervals_1996(sh),
                "runs": runs,
                "diverged": diverged,
                "fem_informational": fem_summary(&fem),
            }),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}

/// The fixed list of checks of the finest run against FeatFlow level 6.
fn featflow_checks(sh: &Shedding, ff: &Featflow2d2Level, tol: Tolerances, tag: &str) -> Vec<Check> {
    let ext = |name: &str, v: f64, r: f64| {
        Check::rel_err(
            format!("{name} against FeatFlow level 6, {tag}"),
            v,
            r,
            tol.extrema,
            format!("{SOURCE}; {} % fixed before the run", 100.0 * tol.extrema),
        )
    };
    let asym = ff.cl_max + ff.cl_min;
    vec![
        ext("C_D,max", sh.cd_max, ff.cd_max),
        ext("C_D,min", sh.cd_min, ff.cd_min),
        ext("C_L,max", sh.cl_max, ff.cl_max),
        ext("C_L,min", sh.cl_min, ff.cl_min),
        ext("C_L amplitude C_L,max − C_L,min", sh.cl_max - sh.cl_min, ff.cl_max - ff.cl_min),
        Check::in_interval(
            format!("C_L asymmetry C_L,max + C_L,min, {tag}"),
            sh.cl_max + sh.cl_min,
            asym - tol.asymmetry,
            asym + tol.asymmetry,
            format!("{SOURCE}: {asym:.4} ± {} absolute", tol.asymmetry),
        ),
        Check::rel_err(
            format!("St (lift zero crossings) against FeatFlow level 6, {tag}"),
            sh.strouhal,
            ff.st,
            tol.strouhal,
            format!("{SOURCE}; {} % fixed before the run", 100.0 * tol.strouhal),
        ),
        Check::at_least(
            format!("shedding periods in the {WINDOW} s window, {tag}"),
            sh.periods as f64,
            5.0,
            "extrema and St are taken over several periods of the periodic state",
        ),
        Check::at_most(
            format!("lift amplitude drift between the window's halves, {tag}"),
            sh.amplitude_drift,
            PERIODIC_DRIFT,
            "FeatFlow's values are those of the periodic state, whose series repeats to 1e-7",
        ),
    ]
}

/// Where the finest run falls against each 1996 interval (context: see the module doc).
fn intervals_1996(sh: &Shedding) -> serde_json::Value {
    let row = |value: f64, i: [f64; 2]| serde_json::json!({"interval": i, "value": value, "inside": i[0] <= value && value <= i[1]});
    serde_json::json!({
        "source": SOURCE_1996,
        "C_D_max": row(sh.cd_max, CD_MAX_INTERVAL),
        "C_L_max": row(sh.cl_max, CL_MAX_INTERVAL),
        "St": row(sh.strouhal, ST_INTERVAL),
        "why_not_the_criterion": "the intervals are the 1996 participants' spread; FeatFlow's level-6 C_L,max 0.98658 lies below [0.99, 1.01], as does the offline FEM's falling sequence",
    })
}
