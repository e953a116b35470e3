//! `lbdem study stability`: where each collision operator stops being stable, measured.
//!
//! - "Stable" means no divergence (the fluid's detector) and, on the shear layer, kinetic
//!   energy never above its initial value ([`shear_layer::ENERGY_GROWTH_LIMIT`]), sampled
//!   [`shear_layer::ENERGY_SAMPLES_PER_TIME`] times per convective time over at least 20
//!   convective times: a final-value check would let dissipation buy stability.
//! - A stability map per operator over τ − ½ ∈ [1e-5, 1] (log-spaced) × lattice velocity
//!   u ≤ 0.3 on the doubly periodic double shear layer ([`super::shear_layer`]) and on the
//!   Schäfer–Turek cylinder channel at the Reynolds number those two give
//!   (Re = Ū D/ν = 2uN/(τ − ½) at N cells per diameter; there stable = no divergence and finite
//!   forces, the inflow feeds energy).
//! - The smallest stable τ − ½ of each operator at each u, by bisection in log(τ − ½) inside
//!   the map's bracket (last stable, first unstable value walking down from τ − ½ = 1).
//! - The check that every operator's stable region contains BGK's, on the map's cells and
//!   at BGK's bisected limit at every u.
//! - Particles at the extremes ([`super::particles`]).

use super::families::{self, MRT_S_E, MRT_S_EPS};
use super::high_reynolds::{self, HighReCase, HighReGrid};
use super::particles::{self, ParticleCase};
use super::shear_layer::{self, Outcome};
use crate::cases::cylinder_setup::{
    self, Benchmark, Operator, Precision, RunSpec, Stop, Treatment, DIAMETER, ST_2D1, VISCOSITY,
};
use crate::cases::Fidelity;
use crate::report::format_value;
use rayon::prelude::*;
use serde::Serialize;
use solver::fluid::CollisionOperator;
use solver::scene::CollisionSpec;
use solver::simulation::collision_operator;
use solver::simulation::SimulationError;
use std::sync::atomic::{AtomicU64, Ordering};

/// The operators of the shear-layer maps: the scene operators (BGK, TRT and MRT with the rates
/// a scene gets when it pins none, KBC), TRT and MRT with Λ = 3/16 fixed (what the cases pin
/// and the defaults were before the cap), and MRT with Lallemand & Luo's fixed rates.
pub const SHEAR_LAYER_OPERATORS: [&str; 7] = ["bgk", "trt", "mrt", "kbc", "trt-3/16", "mrt-3/16", "mrt-ll"];

/// The operators of the Re = 10⁴ double shear layer (the scene operators).
pub const HIGH_RE_OPERATORS: [&str; 4] = ["bgk", "trt", "mrt", "kbc"];

/// Lattice-node updates the study's fluid runs have made (for its measured MLUPS).
static UPDATES: AtomicU64 = AtomicU64::new(0);

/// Counts `cells × steps` node updates of one run.
pub fn count_updates(cells: usize, steps: u64) {
    UPDATES.fetch_add(cells as u64 * steps, Ordering::Relaxed);
}

/// What a sweep costs: its upper bound (every run to its end) and, once run, what it made.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Budget {
    /// Node updates if no run stopped early, per part of the study.
    pub shear_layer_maps: f64,
    pub shear_layer_bisections: f64,
    pub cylinder_maps: f64,
    pub cylinder_bisections: f64,
    pub high_reynolds: f64,
    pub upper_bound: f64,
    /// Updates actually made by the fluid runs (unstable runs stop early), and their wall time
    /// (s) including the particle cases.
    pub made: f64,
    pub wall_seconds: f64,
}

/// The cylinder channel's nodes at `n` cells per diameter (2.2 m × 0.41 m, D = 0.1 m) and its
/// steps per convective time D/Ū at peak inflow `u` (Ū = 2u/3).
fn cylinder_cost(n: usize, u: f64) -> (f64, f64) {
    let nf = n as f64;
    (22.0 * nf * (4.1 * nf).round(), 1.5 * nf / u)
}

fn budget(g: &Grid) -> Budget {
    let n3 = |n: usize| (n * n) as f64 * n as f64;
    let ntau = g.taus.len() as f64;
    let shear_run: f64 = g.us.iter().map(|u| n3(g.shear_n) * g.shear_times / u).sum();
    let ops = SHEAR_LAYER_OPERATORS.len() as f64;
    let cyl_run: f64 = if g.cylinder {
        g.us.iter()
            .map(|&u| {
                let (cells, steps) = cylinder_cost(g.cylinder_n, u);
                cells * steps * g.cylinder_times
            })
            .sum()
    } else {
        0.0
    };
    let cops = CYLINDER_OPERATORS.len() as f64;
    let h = &g.high_re;
    let high: f64 =
        h.us.iter()
            .map(|u| (n3(h.n) * (h.bisections as f64 + 3.0) + n3(h.reference_n)) * high_reynolds::END_TIME / u)
            .sum::<f64>()
            * h.operators.len() as f64;
    let mut b = Budget {
        shear_layer_maps: ops * ntau * shear_run,
        // Bisections plus one containment run at BGK's limit per operator and u.
        shear_layer_bisections: ops * (g.bisections as f64 + 1.0) * shear_run,
        cylinder_maps: cops * ntau * cyl_run,
        cylinder_bisections: cops * (g.bisections as f64 + 1.0) * cyl_run,
        high_reynolds: high,
        ..Budget::default()
    };
    b.upper_bound = b.shear_layer_maps + b.shear_layer_bisections + b.cylinder_maps + b.cylinder_bisections + high;
    b
}

/// The operators of the cylinder maps ("trt" and "mrt": the scene defaults).
pub const CYLINDER_OPERATORS: [&str; 4] = ["bgk", "trt", "mrt", "kbc"];

/// The shear-layer operator `name` at relaxation time τ: "trt" and "mrt" through the scene's own
/// construction with no rate given ([`solver::fluid::default_magic`]); "trt-3/16" and
/// "mrt-3/16" Λ = 3/16 fixed; the rest as in [`super::families::operator`].
pub fn operator(name: &str, tau: f64) -> CollisionOperator<f64> {
    let spec = match name {
        "trt" => CollisionSpec::Trt { magic: None },
        "mrt" => CollisionSpec::Mrt { s_e: MRT_S_E, s_eps: MRT_S_EPS, s_q: None, magic: None },
        "trt-3/16" => return families::operator("trt", tau),
        "mrt-3/16" => return families::operator("mrt", tau),
        other => return families::operator(other, tau),
    };
    collision_operator(&spec, tau)
}

/// The smallest τ − ½ searched.
pub const TAU_MINUS_HALF_MIN: f64 = 1e-5;

/// The velocities at which the target is judged on the shear layer: KBC's limit at
/// least this many times below BGK's at every u up to 0.1.
pub const TARGET_FACTOR: f64 = 10.0;
pub const TARGET_MAX_U: f64 = 0.1;

/// One map: which test, its grid and a cell per (τ − ½, u).
#[derive(Clone, Debug, Serialize)]
pub struct StabilityMap {
    pub test: &'static str,
    pub operator: &'static str,
    pub tau_minus_half: Vec<f64>,
    pub u: Vec<f64>,
    /// `cells[j][i]` for u[j], τ − ½ = tau_minus_half[i].
    pub cells: Vec<Vec<Outcome>>,
}

impl StabilityMap {
    fn stable(&self, i: usize, j: usize) -> bool {
        self.cells[j][i].stable()
    }
}

/// The smallest stable τ − ½ of an operator at one velocity.
#[derive(Clone, Debug, Serialize)]
pub struct MinimumTau {
    pub test: &'static str,
    pub operator: &'static str,
    pub u: f64,
    /// Smallest τ − ½ of the grid from which every larger grid value is stable (`None`: not
    /// even the largest is).
    pub grid_tau_minus_half: Option<f64>,
    /// After bisection in log(τ − ½) against the next smaller, unstable grid value; equal to
    /// [`TAU_MINUS_HALF_MIN`] when even that is stable (`at_floor`).
    pub refined_tau_minus_half: Option<f64>,
    /// The largest τ − ½ found unstable below it (the bracket's other end).
    pub unstable_tau_minus_half: Option<f64>,
    /// Stable at the smallest τ − ½ searched: the limit is at or below it.
    pub at_floor: bool,
    /// Whether a grid value below the threshold is stable again (a non-monotone region).
    pub stable_below: bool,
}

impl MinimumTau {
    /// The study's progress line for this result: test, operator, u and the refined limit.
    pub fn progress_line(&self) -> String {
        format!(
            "smallest stable τ − ½ {} {} u={}: {}{}",
            self.test,
            self.operator,
            self.u,
            self.refined_tau_minus_half.map(format_value).unwrap_or_else(|| "none".into()),
            if self.at_floor { " (the floor)" } else { "" }
        )
    }
}

/// Does the stable region of `operator` contain BGK's?
#[derive(Clone, Debug, Serialize)]
pub struct Containment {
    pub test: &'static str,
    pub operator: &'static str,
    pub bgk_stable_cells: usize,
    pub operator_stable_cells: usize,
    /// Cells (τ − ½, u) stable with BGK but not with this operator.
    pub violations: Vec<(f64, f64)>,
    /// (u, BGK's bisected limit) at which this operator was not stable.
    pub limit_violations: Vec<(f64, f64)>,
    pub contains: bool,
}

/// The shear-layer target: KBC's limit against BGK's at one u.
#[derive(Clone, Debug, Serialize)]
pub struct TargetRow {
    pub u: f64,
    pub bgk: Option<f64>,
    pub kbc: Option<f64>,
    /// BGK's limit ÷ KBC's (a lower bound when KBC is stable at the floor).
    pub factor: Option<f64>,
    pub factor_is_lower_bound: bool,
    pub met: bool,
}

/// Everything the study writes to `stability.json`.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityStudy {
    pub fidelity: &'static str,
    /// Set by the command once the sweep has finished.
    pub provenance: Option<crate::provenance::Provenance>,
    pub shear_layer_n: usize,
    pub shear_layer_convective_times: f64,
    pub cylinder_n: usize,
    pub cylinder_convective_times: f64,
    pub bisections: usize,
    pub maps: Vec<StabilityMap>,
    pub minimum_tau: Vec<MinimumTau>,
    pub containment: Vec<Containment>,
    pub target: Vec<TargetRow>,
    /// The Re = 10⁴ double shear layer against its reference ([`high_reynolds`]).
    pub high_reynolds: Vec<HighReCase>,
    pub high_reynolds_grid: HighReGrid,
    /// What the fidelity's sweep costs: lattice-node updates if every run went to its end.
    pub budget: Budget,
    pub particles: Vec<ParticleCase>,
    pub notes: Vec<String>,
}

struct Grid {
    shear_n: usize,
    shear_times: f64,
    cylinder_n: usize,
    cylinder_times: f64,
    taus: Vec<f64>,
    us: Vec<f64>,
    cylinder: bool,
    bisections: usize,
    high_re: HighReGrid,
}

fn log_space(lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    let decades = (hi / lo).log10();
    let n = (decades * per_decade as f64).round() as usize;
    (0..=n).map(|k| lo * 10f64.powf(decades * k as f64 / n as f64)).collect()
}

fn grid(fidelity: Fidelity) -> Grid {
    match fidelity {
        Fidelity::Quick => Grid {
            shear_n: 32,
            shear_times: 20.0,
            cylinder_n: 10,
            cylinder_times: 20.0,
            taus: vec![1e-5, 1e-3, 1e-1, 1.0],
            us: vec![0.05, 0.1, 0.3],
            cylinder: false,
            bisections: 2,
            high_re: HighReGrid {
                n: 64,
                reference_n: 128,
                us: vec![0.1],
                operators: HIGH_RE_OPERATORS.to_vec(),
                bisections: 2,
            },
        },
        Fidelity::Default => Grid {
            shear_n: 64,
            shear_times: 20.0,
            cylinder_n: 10,
            cylinder_times: 20.0,
            taus: log_space(TAU_MINUS_HALF_MIN, 1.0, 1),
            us: vec![0.01, 0.02, 0.05, 0.1, 0.2, 0.3],
            cylinder: true,
            bisections: 5,
            // A 512² reference at u = 0.1 only: the 1024² ones are the full study's.
            high_re: HighReGrid {
                n: 256,
                reference_n: 512,
                us: vec![0.1],
                operators: HIGH_RE_OPERATORS.to_vec(),
                bisections: 4,
            },
        },
        // One τ − ½ per decade (the bisection does the precision) and no u = 0.01 (the default
        // maps it at 64²; at 128² its stable cells cost 4e9 updates each): about 4e11 updates.
        Fidelity::Full => Grid {
            shear_n: 128,
            shear_times: 20.0,
            cylinder_n: 20,
            cylinder_times: 20.0,
            taus: log_space(TAU_MINUS_HALF_MIN, 1.0, 1),
            us: vec![0.02, 0.05, 0.1, 0.2, 0.3],
            cylinder: true,
            bisections: 5,
            high_re: HighReGrid {
                n: 256,
                reference_n: 1024,
                us: vec![0.05, 0.1, 0.2],
                operators: HIGH_RE_OPERATORS.to_vec(),
                bisections: 5,
            },
        },
    }
}

/// The cylinder channel (Schäfer–Turek geometry, staircase walls, sin² inflow ramp over two
/// convective times D/Ū) with operator `op` at τ − ½ = `t` and peak inflow `u` at `n` cells
/// per diameter, for `times` convective times.
pub fn cylinder_cell(op: &str, n: usize, t: f64, u: f64, times: f64) -> Outcome {
    let reynolds = 2.0 * u * n as f64 / t;
    let u_max = 1.5 * reynolds * VISCOSITY / DIAMETER;
    let t_conv = DIAMETER / (2.0 * u_max / 3.0);
    let _ = &ST_2D1;
    let bench = Benchmark { name: "stability", u_max, u_lattice_ref: u, n_ref: n, ramp: 2.0 * t_conv };
    let operator = match op {
        "bgk" => Operator::Bgk,
        "trt" => Operator::TrtDefault,
        "mrt" => Operator::MrtDefault,
        "kbc" => Operator::Kbc,
        "mrt-3/16" => Operator::Mrt,
        _ => Operator::Trt,
    };
    let spec = RunSpec::new(n, Treatment::Staircase, operator, Precision::F64);
    let s = cylinder_setup::Scale::new(&bench, n);
    let steps = (times * t_conv / s.dt).ceil() as u64;
    match cylinder_setup::run(&bench, spec, Stop::Time { time: times * t_conv, damping: false }, &[], None, &|_| {}) {
        Ok(out) => {
            let finite = out.record.cd.is_finite() && out.record.cl.is_finite();
            Outcome {
                status: if finite { "stable" } else { "energy grew" },
                step: if finite { None } else { Some(steps) },
                steps,
                energy_ratio: f64::NAN,
                max_energy_ratio: f64::NAN,
                detail: if finite { String::new() } else { "non-finite force".into() },
            }
        }
        Err(e) => Outcome {
            status: if matches!(e, SimulationError::Diverged(_)) { "diverged" } else { "refused" },
            step: match &e {
                SimulationError::Diverged(d) => Some(d.step),
                _ => None,
            },
            steps,
            energy_ratio: f64::NAN,
            max_energy_ratio: f64::NAN,
            detail: e.to_string(),
        },
    }
}

fn run_cell(test: &str, op: &str, g: &Grid, t: f64, u: f64) -> Outcome {
    let (outcome, cells) = match test {
        "shear-layer" => {
            let tau = shear_layer::tau(t);
            (shear_layer::run_operator(operator(op, tau), g.shear_n, u, g.shear_times), g.shear_n * g.shear_n)
        }
        _ => (cylinder_cell(op, g.cylinder_n, t, u, g.cylinder_times), cylinder_cost(g.cylinder_n, u).0 as usize),
    };
    count_updates(cells, outcome.step.unwrap_or(outcome.steps));
    outcome
}

/// The smallest stable τ − ½ of map `m` at its velocity index `j`: the grid's bracket, then
/// `g.bisections` bisections in log(τ − ½).
fn minimum_tau(m: &StabilityMap, j: usize, g: &Grid) -> MinimumTau {
    let n = m.tau_minus_half.len();
    let mut k = n;
    while k > 0 && m.stable(k - 1, j) {
        k -= 1;
    }
    let grid_t = (k < n).then(|| m.tau_minus_half[k]);
    let stable_below = (0..k.saturating_sub(1)).any(|i| m.stable(i, j));
    let (mut refined, mut unstable) = (grid_t, None);
    if let Some(hi) = grid_t {
        if k > 0 {
            let (mut lo, mut hi) = (m.tau_minus_half[k - 1], hi);
            for _ in 0..g.bisections {
                let mid = (lo * hi).sqrt();
                if run_cell(m.test, m.operator, g, mid, m.u[j]).stable() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            refined = Some(hi);
            unstable = Some(lo);
        }
    }
    MinimumTau {
        test: m.test,
        operator: m.operator,
        u: m.u[j],
        grid_tau_minus_half: grid_t,
        refined_tau_minus_half: refined,
        unstable_tau_minus_half: unstable,
        at_floor: grid_t.is_some() && k == 0,
        stable_below,
    }
}

/// The operators mapped on `test`.
fn operators_of(test: &str) -> Vec<&'static str> {
    if test == "shear-layer" {
        SHEAR_LAYER_OPERATORS.to_vec()
    } else {
        CYLINDER_OPERATORS.to_vec()
    }
}

/// Whether map `m` is stable wherever `bgk` (the same test) is: on the grid's cells, and at
/// BGK's bisected limit at each u, which may fall between grid values.
fn contains_bgk(bgk: &StabilityMap, m: &StabilityMap, minimum: &[MinimumTau], g: &Grid) -> Containment {
    let test = m.test;
    let mut violations = Vec::new();
    let (mut nb, mut no) = (0, 0);
    for j in 0..m.u.len() {
        for i in 0..m.tau_minus_half.len() {
            nb += bgk.stable(i, j) as usize;
            no += m.stable(i, j) as usize;
            if bgk.stable(i, j) && !m.stable(i, j) {
                violations.push((m.tau_minus_half[i], m.u[j]));
            }
        }
    }
    let mut limit_violations = Vec::new();
    for b in minimum.iter().filter(|r| r.test == test && r.operator == "bgk") {
        let Some(t) = b.refined_tau_minus_half else { continue };
        let own = minimum.iter().find(|r| r.test == test && r.operator == m.operator && r.u == b.u);
        // Below its own bisected limit the operator is known stable; otherwise run it.
        let known = own.and_then(|r| r.refined_tau_minus_half).is_some_and(|o| o <= t);
        if !known && !run_cell(test, m.operator, g, t, b.u).stable() {
            limit_violations.push((b.u, t));
        }
    }
    Containment {
        test,
        operator: m.operator,
        bgk_stable_cells: nb,
        operator_stable_cells: no,
        contains: violations.is_empty() && limit_violations.is_empty(),
        violations,
        limit_violations,
    }
}

/// Runs the study of `fidelity`; `progress` gets a line per finished row or case.
pub fn run(fidelity: Fidelity, progress: &(dyn Fn(&str) + Sync)) -> StabilityStudy {
    let g = grid(fidelity);
    let start = std::time::Instant::now();
    let made_before = UPDATES.load(Ordering::Relaxed);
    let mut budget = budget(&g);
    progress(&format!(
        "stability ({}): at most {:.2e} node updates (maps {:.1e}, bisections {:.1e}, cylinder {:.1e} + {:.1e}, Re = 10⁴ shear layer {:.1e})",
        fidelity.name(),
        budget.upper_bound,
        budget.shear_layer_maps,
        budget.shear_layer_bisections,
        budget.cylinder_maps,
        budget.cylinder_bisections,
        budget.high_reynolds
    ));
    let mut tests: Vec<&'static str> = vec!["shear-layer"];
    if g.cylinder {
        tests.push("cylinder");
    }
    // Independent runs go side by side, one per worker: these grids are too small for the
    // kernel's row split to keep the cores busy, and a run gives the same bits whichever
    // thread runs it.
    let us = &g.us;
    let rows: Vec<(&'static str, &'static str, f64)> = tests
        .iter()
        .flat_map(|&test| operators_of(test).into_iter().flat_map(move |op| us.iter().map(move |&u| (test, op, u))))
        .collect();
    let jobs: Vec<(&'static str, &'static str, f64, f64)> =
        rows.iter().flat_map(|&(test, op, u)| g.taus.iter().map(move |&t| (test, op, u, t))).collect();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(test, op, u, t)| {
            let o = run_cell(test, op, &g, t, u);
            progress(&format!("stability {test} {op} u={u} τ − ½ = {}: {}", format_value(t), o.status));
            o
        })
        .collect();
    let mut maps: Vec<StabilityMap> = Vec::new();
    for (&(test, op, u), row) in rows.iter().zip(outcomes.chunks(g.taus.len().max(1))) {
        let stable = row.iter().filter(|c| c.stable()).count();
        progress(&format!("stability {test} {op} u={u}: {stable}/{} stable", row.len()));
        match maps.last_mut() {
            Some(m) if m.test == test && m.operator == op => m.cells.push(row.to_vec()),
            _ => maps.push(StabilityMap {
                test,
                operator: op,
                tau_minus_half: g.taus.clone(),
                u: g.us.clone(),
                cells: vec![row.to_vec()],
            }),
        }
    }

    let bracket: Vec<(usize, usize)> =
        maps.iter().enumerate().flat_map(|(k, m)| (0..m.u.len()).map(move |j| (k, j))).collect();
    let mut minimum: Vec<MinimumTau> = bracket
        .par_iter()
        .map(|&(k, j)| {
            let r = minimum_tau(&maps[k], j, &g);
            progress(&r.progress_line());
            r
        })
        .collect();

    let pairs: Vec<(&StabilityMap, &StabilityMap)> = tests
        .iter()
        .filter_map(|&test| maps.iter().find(|m| m.test == test && m.operator == "bgk"))
        .flat_map(|bgk| maps.iter().filter(move |m| m.test == bgk.test && m.operator != "bgk").map(move |m| (bgk, m)))
        .collect();
    let containment: Vec<Containment> = pairs.par_iter().map(|&(bgk, m)| contains_bgk(bgk, m, &minimum, &g)).collect();

    let limit =
        |op: &str, u: f64| minimum.iter().find(|r| r.test == "shear-layer" && r.operator == op && r.u == u).cloned();
    let mut target = Vec::new();
    for &u in g.us.iter().filter(|&&u| u <= TARGET_MAX_U + 1e-12) {
        let (Some(b), Some(k)) = (limit("bgk", u), limit("kbc", u)) else { continue };
        let (bt, kt) = (b.refined_tau_minus_half, k.refined_tau_minus_half);
        let factor = match (bt, kt) {
            (Some(b), Some(k)) => Some(b / k),
            _ => None,
        };
        target.push(TargetRow {
            u,
            bgk: bt,
            kbc: kt,
            factor,
            factor_is_lower_bound: k.at_floor,
            met: factor.is_some_and(|f| f >= TARGET_FACTOR),
        });
    }

    let (high_cases, high_rows) = high_reynolds::run_all(&g.high_re, progress);
    for r in &high_rows {
        progress(&r.progress_line());
    }
    minimum.extend(high_rows);

    let particles = particles::run(fidelity, progress);
    budget.made = (UPDATES.load(Ordering::Relaxed) - made_before) as f64;
    budget.wall_seconds = start.elapsed().as_secs_f64();

    let notes = vec![
        format!(
            "shear layer: {n} × {n} doubly periodic, κ = {}, δ = {}, {} convective times N/U, f64; stable = no divergence and kinetic energy never above {}× its start ({} samples per N/U)",
            shear_layer::KAPPA,
            shear_layer::DELTA,
            g.shear_times,
            shear_layer::ENERGY_GROWTH_LIMIT,
            shear_layer::ENERGY_SAMPLES_PER_TIME,
            n = g.shear_n
        ),
        format!(
            "cylinder: Schäfer–Turek channel at {} cells per diameter, staircase walls, peak inflow u, Re = Ū D/ν = 2uN/(τ − ½), sin² ramp over 2 D/Ū, run for {} D/Ū, f64; stable = no divergence and finite forces",
            g.cylinder_n, g.cylinder_times
        ),
        format!(
            "smallest stable τ − ½: bisection in log(τ − ½) ({} steps) inside the map's bracket, searched down to {}",
            g.bisections, TAU_MINUS_HALF_MIN
        ),
        "operators: BGK; TRT and MRT (Lallemand & Luo, s_e = 1.64, s_ε = 1.54, s_q from Λ) with the scene defaults, Λ = min(3/16, r (τ − ½)²), i.e. τ⁻ − ½ = min(3/16 ÷ (τ − ½), r (τ − ½)), r = 1 for TRT (BGK's rates below τ = 0.933), 4 for MRT; KBC (Karlin, Bösch & Chikatamarla 2014, N1); on the shear layer also TRT and MRT with Λ = 3/16 fixed (trt-3/16, mrt-3/16: what the cases pin, the defaults before the cap) and MRT with Lallemand & Luo's fixed rates s_e = 1.64, s_ε = 1.54, s_q = 1.9 (mrt-ll)".into(),
    ];
    StabilityStudy {
        provenance: None,
        fidelity: fidelity.name(),
        shear_layer_n: g.shear_n,
        shear_layer_convective_times: g.shear_times,
        cylinder_n: g.cylinder_n,
        cylinder_convective_times: g.cylinder_times,
        bisections: g.bisections,
        maps,
        minimum_tau: minimum,
        containment,
        target,
        high_reynolds: high_cases,
        high_reynolds_grid: g.high_re.clone(),
        budget,
        particles,
        notes,
    }
}

pub use super::stability_report::write;
