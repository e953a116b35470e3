//! `lbdem study accuracy`: what accuracy costs. Sweeps each case over resolution × collision
//! operator × wall treatment × precision × Mach scaling, records error, wall time, memory and
//! MLUPS per point, fits e = a·Δxᵖ + b·Ma² per family, and answers "what is the cheapest run that
//! reaches 10 %, 1 %, 0.1 %?" with the Pareto front of error against wall time.
//!
//! Families (operator, wall, precision) pool every resolution and Mach scaling, so the fit sees
//! Δx and Ma vary independently: acoustic scaling holds Ma fixed while Δx falls (its error
//! floors at b·Ma²), diffusive scaling lowers Ma with Δx. Wall times are measured on a shared
//! 2-core machine while other jobs run: read them as ±20 %.

use super::error_model::{self, ErrorModel, ModelPoint};
use super::families::{self, Config, MachScaling, Measurement, TG_REYNOLDS};
use super::pareto;
use crate::cases::cylinder_setup::Snapshot;
use crate::cases::Fidelity;
use serde::Serialize;

pub use super::accuracy_report::{markdown, write};
pub use matrix::{cylinder_matrix, settling_matrix, taylor_green_matrix};

mod matrix;

/// The error targets of the answer table.
pub const TARGETS: [f64; 3] = [0.1, 0.01, 0.001];

/// An f32 point whose error exceeds its f64 twin's by this factor has hit the f32 floor (and a
/// 16-bit point of the storage-precision probe is no longer accurate enough).
pub const FLOOR_FACTOR: f64 = 2.0;

/// The target of f32's zero-centred storage: its error within 10 % of f64's (both carry the
/// same lattice error; the 10 % is the f32 round-off left) for lattice velocities down to
/// [`F32_RATIO_DOWN_TO`], reported per resolution of the floor probe.
pub const F32_RATIO_TARGET: f64 = 1.1;

/// See [`F32_RATIO_TARGET`].
pub const F32_RATIO_DOWN_TO: f64 = 1e-3;

/// One measured configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub case: String,
    pub config: Config,
    pub label: String,
    pub family: String,
    /// What the error measures.
    pub error_measure: String,
    /// `None` when the run failed; `status` says why.
    pub measurement: Option<Measurement>,
    pub status: String,
}

impl Point {
    pub(super) fn error(&self) -> f64 {
        self.measurement.as_ref().map(|m| m.error).unwrap_or(f64::NAN)
    }
    pub(super) fn seconds(&self) -> f64 {
        self.measurement.as_ref().map(|m| m.wall_seconds).unwrap_or(f64::NAN)
    }
}

/// A fitted family.
#[derive(Clone, Debug, Serialize)]
pub struct FamilyFit {
    pub case: String,
    pub family: String,
    /// `None` when the family has too few usable points.
    pub model: Option<ErrorModel>,
    /// f32 points left out of the fit because they sit on the f32 floor.
    pub excluded_floor_points: usize,
}

/// The answer for one case and target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetAnswer {
    pub case: String,
    pub target: f64,
    /// The cheapest configuration reaching the target, if any.
    pub cheapest: Option<String>,
    pub error: f64,
    pub wall_seconds: f64,
    /// Wall time of the most accurate configuration ÷ that of the cheapest one reaching the target.
    pub speedup_over_most_accurate: f64,
    pub most_accurate: Option<String>,
    pub most_accurate_error: f64,
    pub most_accurate_seconds: f64,
}

/// f32 against f64 for one (case, operator, wall, scaling) over the resolutions.
#[derive(Clone, Debug, Serialize)]
pub struct PrecisionComparison {
    pub case: String,
    pub family: String,
    pub n: Vec<usize>,
    pub error_f32: Vec<f64>,
    pub error_f64: Vec<f64>,
    /// The smallest f32 error reached.
    pub f32_floor: f64,
    /// The first resolution at which f32 is more than [`FLOOR_FACTOR`] × worse than f64.
    pub departs_at: Option<usize>,
}

/// One velocity of the storage-precision probe: the same vortex stored in f64, f32 and 16 bits.
#[derive(Clone, Debug, Serialize)]
pub struct FloorPoint {
    pub n: usize,
    pub u: f64,
    pub mach: f64,
    pub steps: u64,
    pub error_f32: f64,
    pub error_f64: f64,
    /// The same vortex with 16-bit storage collided in f32 (`solver::fluid::half_storage`).
    pub error_f16: f64,
}

/// The f32 floor probe: Taylor–Green with TRT at a fixed resolution and viscosity
/// (ν = [`FLOOR_PROBE_VISCOSITY`], τ = 0.548, the diffusive family's), the lattice velocity
/// lowered decade by decade, which is what diffusive scaling does as N grows, in f64, f32 and
/// 16-bit storage. The f64 error falls to its Δx² level and stays. f32 is stored zero-centred
/// (f_i − w_i, as scenes store it), so its round-off (ε ≈ 6e-8) is relative to the deviation
/// from rest, not to w_i; binary16's (ε ≈ 4.9e-4) turns the error up as the velocity falls.
pub const FLOOR_PROBE_VISCOSITY: f64 = 0.016;

/// See [`FLOOR_PROBE_VISCOSITY`].
pub fn floor_probe(fidelity: Fidelity, progress: &dyn Fn(&str)) -> Vec<FloorPoint> {
    let (ns, us): (Vec<usize>, Vec<f64>) = match fidelity {
        Fidelity::Quick => (vec![16], vec![0.1, 0.01, 0.001]),
        Fidelity::Default => (vec![32, 128], vec![0.1, 0.03, 0.01, 0.003, 0.001, 3e-4, 1e-4, 3e-5, 1e-5]),
        Fidelity::Full => (vec![32, 128, 256], vec![0.1, 0.03, 0.01, 0.003, 0.001, 3e-4, 1e-4, 3e-5, 1e-5]),
    };
    let mut out = Vec::new();
    for &n in &ns {
        for &u in &us {
            let cfg = |precision| Config {
                n,
                operator: "trt",
                wall: "periodic",
                precision,
                scaling: MachScaling::Acoustic { u },
            };
            let a = families::taylor_green_at(&cfg("f32"), Some(FLOOR_PROBE_VISCOSITY));
            let b = families::taylor_green_at(&cfg("f64"), Some(FLOOR_PROBE_VISCOSITY));
            let h = families::taylor_green_f16(&cfg("f16"), FLOOR_PROBE_VISCOSITY);
            let e = |r: &Result<Measurement, String>| r.as_ref().map(|m| m.error).unwrap_or(f64::NAN);
            let p = FloorPoint {
                n,
                u,
                mach: u / solver::lattice::CS2.sqrt(),
                steps: b.as_ref().map(|m| m.steps).unwrap_or(0),
                error_f32: e(&a),
                error_f64: e(&b),
                error_f16: h.unwrap_or(f64::NAN),
            };
            progress(&format!(
                "f32 floor N={n} u={u}: f32 {:.3e}, f64 {:.3e}, f16 {:.3e}",
                p.error_f32, p.error_f64, p.error_f16
            ));
            out.push(p);
        }
    }
    out
}

/// Everything the study writes to `accuracy.json`.
#[derive(Clone, Debug, Serialize)]
pub struct AccuracyStudy {
    pub fidelity: &'static str,
    /// Set by the command once the sweep has finished.
    pub provenance: Option<crate::provenance::Provenance>,
    pub points: Vec<Point>,
    pub fits: Vec<FamilyFit>,
    /// Indices into `points` of each case's Pareto front (error against wall time).
    pub pareto: Vec<(String, Vec<usize>)>,
    pub targets: Vec<TargetAnswer>,
    pub precision: Vec<PrecisionComparison>,
    pub floor_probe: Vec<FloorPoint>,
    /// The settling-disc points with their signed errors, and each family's observed order.
    pub settling: Vec<super::settling_disc::SettlingPoint>,
    pub settling_orders: Vec<super::settling_disc::OrderFit>,
    /// Cases (or parts of them) the study could not run, and why.
    pub not_available: Vec<(String, String)>,
    pub notes: Vec<String>,
}

/// One line per KBC Taylor–Green scaling: the stabiliser's range at each level, so that the
/// under-resolved levels' order is read knowing whether the entropic limiter acted there
/// (γ = 2 would be BGK; near 2τ the higher moments relax at the shear rate's τ-mirror).
fn kbc_stabiliser_notes(points: &[Point]) -> Vec<String> {
    let mut out = Vec::new();
    let mut scalings: Vec<(&str, String)> = Vec::new();
    for p in points.iter().filter(|p| p.case == "taylor-green" && p.config.operator == "kbc") {
        let key = (p.config.precision, p.config.scaling.label());
        if !scalings.contains(&(key.0, key.1.clone())) {
            scalings.push((key.0, key.1));
        }
    }
    for (precision, scaling) in scalings {
        let levels: Vec<String> = points
            .iter()
            .filter(|p| {
                p.case == "taylor-green"
                    && p.config.operator == "kbc"
                    && p.config.precision == precision
                    && p.config.scaling.label() == scaling
            })
            .filter_map(|p| {
                let m = p.measurement.as_ref()?;
                let [lo, hi] = m.stabiliser?;
                Some(format!("N = {} (τ = {:.4}): γ ∈ [{lo:.3}, {hi:.3}]", p.config.n, m.tau))
            })
            .collect();
        if !levels.is_empty() {
            out.push(format!(
                "KBC stabiliser on the Taylor–Green levels ({precision}, {scaling}; nodes after the last step): {}",
                levels.join("; ")
            ));
        }
        let errors: Vec<(usize, f64)> = points
            .iter()
            .filter(|p| {
                p.case == "taylor-green"
                    && p.config.operator == "kbc"
                    && p.config.precision == precision
                    && p.config.scaling.label() == scaling
            })
            .filter_map(|p| Some((p.config.n, p.measurement.as_ref()?.error)))
            .collect();
        if let Some(o) = observed_orders(&errors) {
            out.push(format!(
                "KBC observed order on Taylor–Green ({precision}, {scaling}): {} between successive levels, {:.2} by least squares over N = {}…{}",
                o.pairwise.iter().map(|p| format!("{p:.2}")).collect::<Vec<_>>().join(", "),
                o.fit,
                errors[0].0,
                errors[errors.len() - 1].0
            ));
        }
    }
    out
}

/// Observed orders of a convergence series: between successive levels and the least-squares
/// slope of ln e against ln N over all of them.
#[derive(Clone, Debug, PartialEq)]
pub struct ObservedOrders {
    pub pairwise: Vec<f64>,
    pub fit: f64,
}

/// [`ObservedOrders`] of (N, error) pairs in increasing N; `None` below two finite levels.
pub fn observed_orders(levels: &[(usize, f64)]) -> Option<ObservedOrders> {
    let pts: Vec<(f64, f64)> =
        levels.iter().filter(|(_, e)| e.is_finite() && *e > 0.0).map(|(n, e)| ((*n as f64).ln(), e.ln())).collect();
    if pts.len() < 2 {
        return None;
    }
    let pairwise = pts.windows(2).map(|w| -(w[1].1 - w[0].1) / (w[1].0 - w[0].0)).collect();
    let m = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / m, pts.iter().map(|p| p.1).sum::<f64>() / m);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some(ObservedOrders { pairwise, fit: -sxy / sxx })
}

fn push_point(points: &mut Vec<Point>, case: &str, measure: &str, cfg: Config, r: Result<Measurement, String>) {
    let (measurement, status) = match r {
        Ok(m) => (Some(m), "ok".to_string()),
        Err(e) => (None, e),
    };
    points.push(Point {
        case: case.to_string(),
        label: cfg.label(),
        family: cfg.family(),
        config: cfg,
        error_measure: measure.to_string(),
        measurement,
        status,
    });
}

/// Runs the sweep of `fidelity`; `progress` gets one line per finished point.
pub fn run(fidelity: Fidelity, progress: &dyn Fn(&str)) -> AccuracyStudy {
    let mut points = Vec::new();
    let mut not_available = Vec::new();

    let tg = taylor_green_matrix(fidelity);
    for (k, cfg) in tg.iter().enumerate() {
        let r = families::taylor_green(cfg);
        report_progress(progress, "taylor-green", k, tg.len(), cfg, &r);
        push_point(&mut points, "taylor-green", "relative L2 velocity error at one e-folding time", *cfg, r);
    }

    let cyl = cylinder_matrix(fidelity);
    // f64 before f32 (the f32 twin runs as long as its f64 twin took to become steady).
    let mut order: Vec<&Config> = cyl.iter().filter(|c| c.precision == "f64").collect();
    order.extend(cyl.iter().filter(|c| c.precision == "f32"));
    let mut steady_time: Vec<(Config, f64)> = Vec::new();
    let mut snapshots: Vec<(Config, Snapshot)> = Vec::new();
    for (k, cfg) in order.into_iter().enumerate() {
        let twin = steady_time
            .iter()
            .find(|(c, _)| c.n == cfg.n && c.operator == cfg.operator && c.wall == cfg.wall && c.scaling == cfg.scaling)
            .map(|(_, t)| *t);
        // Grid sequencing from the previous resolution of the same configuration, as
        // `cylinder-2d1` does; its cost is the run's own (the coarse run is another point).
        let coarse = snapshots
            .iter()
            .filter(|(c, _)| {
                c.n < cfg.n
                    && c.operator == cfg.operator
                    && c.wall == cfg.wall
                    && c.precision == cfg.precision
                    && c.scaling == cfg.scaling
            })
            .max_by_key(|(c, _)| c.n)
            .map(|(_, s)| s);
        let r = families::cylinder(cfg, twin, coarse);
        let r = match r {
            Ok(run) => {
                if cfg.precision == "f64" {
                    steady_time.push((*cfg, run.physical_time));
                }
                if let Some(s) = run.snapshot {
                    snapshots.retain(|(c, _)| {
                        !(c.operator == cfg.operator
                            && c.wall == cfg.wall
                            && c.precision == cfg.precision
                            && c.scaling == cfg.scaling)
                    });
                    snapshots.push((*cfg, s));
                }
                Ok(run.measurement)
            }
            Err(e) => Err(e),
        };
        report_progress(progress, "cylinder-2d1", k, cyl.len(), cfg, &r);
        push_point(&mut points, "cylinder-2d1", "|C_D − C_D,ref| / C_D,ref (Schäfer–Turek 2D-1)", *cfg, r);
    }
    if fidelity == Fidelity::Quick {
        not_available.push(("cylinder-2d1".into(), "not in the quick variant (minutes per resolution)".into()));
    }

    let settling_points = run_settling(fidelity, progress, &mut points, &mut not_available);
    let mut study = analyse(fidelity, points, not_available);
    study.settling_orders = super::settling_disc::orders(&settling_points);
    study.settling = settling_points;
    study.floor_probe = floor_probe(fidelity, progress);
    study
}

/// The settling-disc part of the sweep on its own (analysed as the whole study is).
pub fn run_settling_only(fidelity: Fidelity, progress: &dyn Fn(&str)) -> AccuracyStudy {
    let (mut points, mut not_available) = (Vec::new(), Vec::new());
    let settling_points = run_settling(fidelity, progress, &mut points, &mut not_available);
    let mut study = analyse(fidelity, points, not_available);
    study.settling_orders = super::settling_disc::orders(&settling_points);
    study.settling = settling_points;
    study
}

fn run_settling(
    fidelity: Fidelity,
    progress: &dyn Fn(&str),
    points: &mut Vec<Point>,
    not_available: &mut Vec<(String, String)>,
) -> Vec<super::settling_disc::SettlingPoint> {
    let settling = settling_matrix(fidelity);
    let mut settling_points = Vec::new();
    for (k, cfg) in settling.iter().enumerate() {
        let run = super::settling_disc::settling_disc_run(cfg, families::SETTLING_DURATION);
        if let Ok(r) = &run {
            settling_points.push(super::settling_disc::SettlingPoint::new(cfg, r));
        }
        let r = run.map(|r| r.measurement);
        if let Err(e) = &r {
            if e.starts_with("reference missing") || e.starts_with("reference unreadable") {
                not_available.push(("settling-disc".into(), e.clone()));
                break;
            }
        }
        report_progress(progress, "settling-disc", k, settling.len(), cfg, &r);
        push_point(
            points,
            "settling-disc",
            "|U_t − U_t,FEM| / U_t,FEM (FEM group paper_single_disc, ν = 1.83e-4 m²/s)",
            *cfg,
            r,
        );
    }

    settling_points
}

fn report_progress(
    progress: &dyn Fn(&str),
    case: &str,
    k: usize,
    total: usize,
    cfg: &Config,
    r: &Result<Measurement, String>,
) {
    let msg = match r {
        Ok(m) => format!(
            "{case} [{}/{total}] {}: error {:.3e}, {:.2} s, {:.1} MLUPS",
            k + 1,
            cfg.label(),
            m.error,
            m.wall_seconds,
            m.mlups
        ),
        Err(e) => format!("{case} [{}/{total}] {}: {e}", k + 1, cfg.label()),
    };
    progress(&msg);
}

/// Fits, Pareto fronts, the answer table and the precision comparison of measured points.
pub fn analyse(fidelity: Fidelity, points: Vec<Point>, not_available: Vec<(String, String)>) -> AccuracyStudy {
    let mut cases: Vec<String> = points.iter().map(|p| p.case.clone()).collect();
    cases.dedup();

    // f32 against f64, per (case, operator, wall, scaling).
    let mut precision = Vec::new();
    let mut floor_points = std::collections::HashSet::new();
    for case in &cases {
        let mut keys: Vec<(&str, &str, MachScaling)> = Vec::new();
        for p in points.iter().filter(|p| &p.case == case && p.config.precision == "f32") {
            let key = (p.config.operator, p.config.wall, p.config.scaling);
            if !keys.contains(&key) {
                keys.push(key);
            }
        }
        for (op, wall, scaling) in keys {
            let mut cmp = PrecisionComparison {
                case: case.clone(),
                family: format!("{op} {wall} {}", scaling.label()),
                n: Vec::new(),
                error_f32: Vec::new(),
                error_f64: Vec::new(),
                f32_floor: f64::INFINITY,
                departs_at: None,
            };
            let mut ns: Vec<usize> = points
                .iter()
                .filter(|p| {
                    &p.case == case && p.config.operator == op && p.config.wall == wall && p.config.scaling == scaling
                })
                .map(|p| p.config.n)
                .collect();
            ns.sort_unstable();
            ns.dedup();
            for n in ns {
                let find = |prec: &str| {
                    points.iter().position(|p| {
                        &p.case == case
                            && p.config.operator == op
                            && p.config.wall == wall
                            && p.config.scaling == scaling
                            && p.config.n == n
                            && p.config.precision == prec
                    })
                };
                let (Some(i32), Some(i64)) = (find("f32"), find("f64")) else { continue };
                let (e32, e64) = (points[i32].error(), points[i64].error());
                cmp.n.push(n);
                cmp.error_f32.push(e32);
                cmp.error_f64.push(e64);
                if e32.is_finite() {
                    cmp.f32_floor = cmp.f32_floor.min(e32);
                }
                if e32 > FLOOR_FACTOR * e64 {
                    floor_points.insert(i32);
                    if cmp.departs_at.is_none() {
                        cmp.departs_at = Some(n);
                    }
                }
            }
            precision.push(cmp);
        }
    }

    // Error model per family.
    let mut fits = Vec::new();
    for case in &cases {
        let mut fams: Vec<String> = Vec::new();
        for p in points.iter().filter(|p| &p.case == case) {
            if !fams.contains(&p.family) {
                fams.push(p.family.clone());
            }
        }
        for fam in fams {
            let mut excluded = 0;
            let mut pts = Vec::new();
            for (i, p) in points.iter().enumerate().filter(|(_, p)| &p.case == case && p.family == fam) {
                let Some(m) = &p.measurement else { continue };
                if floor_points.contains(&i) {
                    excluded += 1;
                    continue;
                }
                pts.push(ModelPoint { dx: m.dx, mach: m.mach, error: m.error });
            }
            fits.push(FamilyFit {
                case: case.clone(),
                family: fam,
                model: error_model::fit(&pts),
                excluded_floor_points: excluded,
            });
        }
    }

    // Pareto fronts and the answer table.
    let mut fronts = Vec::new();
    let mut targets = Vec::new();
    for case in &cases {
        let idx: Vec<usize> = (0..points.len()).filter(|&i| &points[i].case == case).collect();
        let cost: Vec<f64> = idx.iter().map(|&i| points[i].seconds()).collect();
        let err: Vec<f64> = idx.iter().map(|&i| points[i].error()).collect();
        fronts.push((case.clone(), pareto::front(&cost, &err).into_iter().map(|k| idx[k]).collect()));
        let best = pareto::most_accurate(&err);
        for target in TARGETS {
            let cheapest = pareto::cheapest_reaching(&cost, &err, target);
            let (best_label, best_err, best_cost) = match best {
                Some(b) => (Some(points[idx[b]].label.clone()), err[b], cost[b]),
                None => (None, f64::NAN, f64::NAN),
            };
            targets.push(TargetAnswer {
                case: case.clone(),
                target,
                cheapest: cheapest.map(|c| points[idx[c]].label.clone()),
                error: cheapest.map(|c| err[c]).unwrap_or(f64::NAN),
                wall_seconds: cheapest.map(|c| cost[c]).unwrap_or(f64::NAN),
                speedup_over_most_accurate: cheapest.map(|c| best_cost / cost[c]).unwrap_or(f64::NAN),
                most_accurate: best_label,
                most_accurate_error: best_err,
                most_accurate_seconds: best_cost,
            });
        }
    }

    let mut notes = vec![
        format!(
            "taylor-green: doubly periodic vortex, Re = U₀N/ν = {TG_REYNOLDS}, one e-folding time of the velocity amplitude; Δx = 1/N with N the period in nodes"
        ),
        "cylinder-2d1: Schäfer–Turek 2D-1 (Re = 20) until steady (f64; f32 for the physical time its f64 twin took), grid-sequenced from the previous resolution of the same configuration; Δx = 1/N with N cells per diameter".into(),
        format!("settling-disc: D = 12 mm, ρ_s/ρ_f = 2 in a channel 1.5 D wide, ν = 1.83e-4 m²/s (Re_t = 1.09), released on the centreline, PSM (B(ε, τ), SC1) or (wall \"me-linear\") momentum exchange with linear BFL, a 10 D box moving with the disc, {} s; U_t = mean settling speed over the last 30 %; Δx = 1/N with N cells per diameter", families::SETTLING_DURATION),
        "Ma = u/c_s with u the lattice velocity scale (U₀ for the vortex, the peak inflow for the cylinder, the FEM terminal velocity for the disc)".into(),
        "wall times are from a shared 2-core machine with other jobs running: ±20 %".into(),
        "storage as `lbdem run` gives it: f32 Taylor–Green zero-centred (f_i − w_i; periodic, nothing reads f_i), f32 cylinder and settling disc plain f_i (their inlet, outlet, interpolated walls and couplings read f_i)".into(),
    ];
    notes.extend(kbc_stabiliser_notes(&points));
    AccuracyStudy {
        provenance: None,
        fidelity: fidelity.name(),
        points,
        fits,
        pareto: fronts,
        targets,
        precision,
        floor_probe: Vec::new(),
        settling: Vec::new(),
        settling_orders: Vec::new(),
        not_available,
        notes,
    }
}

#[cfg(test)]
mod tests {
    use super::observed_orders;

    #[test]
    fn observed_orders_of_a_power_law_and_of_a_floor() {
        let e2: Vec<(usize, f64)> = [8usize, 16, 32, 64].iter().map(|&n| (n, 3.0 / (n * n) as f64)).collect();
        let o = observed_orders(&e2).expect("four levels");
        assert!(o.pairwise.iter().all(|p| (p - 2.0).abs() < 1e-12) && (o.fit - 2.0).abs() < 1e-12, "{o:?}");
        // A floor from the third level on: the last pair's order is 0 and the fit lies between.
        let o = observed_orders(&[(8, 4e-2), (16, 1e-2), (32, 2.5e-3), (64, 2.5e-3)]).expect("levels");
        assert!((o.pairwise[0] - 2.0).abs() < 1e-12 && o.pairwise[2].abs() < 1e-12, "{o:?}");
        assert!(o.fit > 0.5 && o.fit < 2.0, "{o:?}");
        assert!(observed_orders(&[(8, 1e-2)]).is_none());
    }
}
