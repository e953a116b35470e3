//! The decaying Taylor–Green vortex on a doubly periodic N × N lattice (an exact solution of the Navier–Stokes equations):
//! u = −U₀ cos kx sin ky e^{−2νk²t}, v = U₀ sin kx cos ky e^{−2νk²t},
//! p = p₀ − (ρU₀²/4)(cos 2kx + cos 2ky) e^{−4νk²t}, k = 2π/N.
//! Diffusive scaling (τ fixed, U₀ ∝ 1/N, steps ∝ N²) makes the velocity error second order.
//! Each run is a scene started from the `taylor_green` initial field (the equilibrium plus the
//! Chapman–Enskog non-equilibrium part, so the start adds no first-order error), saved under
//! `scenes/` in the case's directory.
//!
//! TRT and MRT run with Λ = 1/4 here (no walls, so the wall-exact 3/16 buys nothing). With
//! Λ = 3/16 their error is 2–10× smaller than BGK's but not yet in its asymptotic range at
//! N = 256 (observed orders 1.85–1.88): those runs are recorded as a series, not checked.

use super::support::{fit_order, relative_l2, save_scene, simulation};
use super::{Case, CaseError, Fidelity, RunContext, Throughput};
use crate::results::{CaseResult, Check, Series};
use solver::fluid::Fluid;
use solver::lattice::CS2;
use solver::scene::Scene;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

pub struct TaylorGreen;

const TAU: f64 = 0.8;
/// U₀ at N = 16; halved with each doubling of N (diffusive scaling). Ma = 0.017 at N = 16:
/// small enough that the O(Ma²) acoustic part of the error stays below the truncation error.
const U0_AT_16: f64 = 0.01;
/// Magic parameter of TRT and MRT in this case.
const MAGIC: f64 = 0.25;

/// The scene collision of the operator called `name` ("bgk", "trt", "mrt", or "trt-3/16").
pub fn collision(name: &str) -> serde_json::Value {
    match name {
        "bgk" => serde_json::json!({"operator": "bgk"}),
        "trt" => serde_json::json!({"operator": "trt", "magic": MAGIC}),
        "trt-3/16" => serde_json::json!({"operator": "trt", "magic": 3.0 / 16.0}),
        _ => serde_json::json!({"operator": "mrt", "s_e": 1.64, "s_eps": 1.54, "magic": MAGIC}),
    }
}

/// The scene of one run in lattice units (Δx = Δt = 1 m, s; ρ = 1 kg/m³): `n` × `n` nodes,
/// periodic, starting from the vortex of amplitude `u0`, for `steps` steps.
pub fn scene(op_name: &str, n: usize, tau: f64, u0: f64, steps: u64) -> Scene {
    let text = serde_json::json!({
        "name": format!("taylor-green-{}-n{n}", op_name.replace('/', "_")),
        "lattice": { "nodes": [n, n], "dx": 1.0, "dt": 1.0 },
        "duration": steps as f64,
        "fluid": { "density": 1.0, "tau": tau },
        "collision": collision(op_name),
        "initial_field": { "type": "taylor_green", "amplitude": u0 },
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "periodic" }, "north": { "type": "periodic" }
        },
        "output": { "every": (steps / 20).max(1) as f64, "vtk": false }
    });
    Scene::from_json(&text.to_string()).expect("the Taylor–Green scene is well formed")
}

/// The outcome of one resolution.
pub struct TgRun {
    pub n: usize,
    pub error: f64,
    pub decay_rate: f64,
    pub expected_rate: f64,
    pub steps: u64,
    pub seconds: f64,
    pub times: Vec<f64>,
    pub amplitudes: Vec<f64>,
}

/// Runs the vortex at N nodes per side for one e-folding time of the velocity amplitude; the
/// scene is saved under `case_dir/scenes/` when a directory is given.
pub fn run_tg(
    case_dir: Option<&std::path::Path>,
    op_name: &str,
    n: usize,
    tau: f64,
    u0: f64,
) -> Result<TgRun, CaseError> {
    let nu = CS2 * (tau - 0.5);
    let k = 2.0 * PI / n as f64;
    let exact = |x: f64, y: f64, t: f64| {
        let d = (-2.0 * nu * k * k * t).exp();
        let u = -u0 * (k * x).cos() * (k * y).sin() * d;
        let v = u0 * (k * x).sin() * (k * y).cos() * d;
        let p = -(u0 * u0 / 4.0) * ((2.0 * k * x).cos() + (2.0 * k * y).cos()) * d * d;
        (u, v, p)
    };
    let expected_rate = 2.0 * nu * k * k;
    let steps = (1.0 / expected_rate).round() as u64;
    let scene = scene(op_name, n, tau, u0, steps);
    if let Some(dir) = case_dir {
        save_scene(dir, &scene)?;
    }
    let mut sim = simulation(&scene)?;
    let samples = 20u64;
    let mut times = Vec::new();
    let mut amplitudes = Vec::new();
    let mode = |i: usize, j: usize| {
        let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
        (-(k * x).cos() * (k * y).sin(), (k * x).sin() * (k * y).cos())
    };
    let norm: f64 = (0..n * n)
        .map(|c| {
            let (a, b) = mode(c % n, c / n);
            a * a + b * b
        })
        .sum();
    let amplitude = |fl: &Fluid<f64>| {
        let mut s = 0.0;
        for j in 0..n {
            for i in 0..n {
                let u = fl.velocity(i, j);
                let (a, b) = mode(i, j);
                s += u[0] * a + u[1] * b;
            }
        }
        s / norm
    };
    let mut seconds = 0.0;
    for s in 0..=samples {
        let target = steps * s / samples;
        let t0 = Instant::now();
        while sim.fluid.steps() < target {
            sim.step().map_err(super::settling::sim_error)?;
        }
        seconds += t0.elapsed().as_secs_f64();
        times.push(sim.fluid.steps() as f64);
        amplitudes.push(amplitude(&sim.fluid));
    }
    // Decay rate: least-squares slope of ln A(t) after the first tenth (initial transients).
    let pts: Vec<(f64, f64)> = times.iter().zip(&amplitudes).skip(2).map(|(t, a)| (*t, a.ln())).collect();
    let m = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / m;
    let ml = pts.iter().map(|p| p.1).sum::<f64>() / m;
    let slope =
        pts.iter().map(|p| (p.0 - mt) * (p.1 - ml)).sum::<f64>() / pts.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let t_end = sim.fluid.steps() as f64;
    let mut num = Vec::new();
    let mut ex = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let u = sim.fluid.velocity(i, j);
            let (ue, ve, _) = exact(i as f64 + 0.5, j as f64 + 0.5, t_end);
            num.extend([u[0], u[1]]);
            ex.extend([ue, ve]);
        }
    }
    Ok(TgRun { n, error: relative_l2(&num, &ex), decay_rate: -slope, expected_rate, steps, seconds, times, amplitudes })
}

impl Case for TaylorGreen {
    fn name(&self) -> &'static str {
        "taylor-green"
    }

    fn description(&self) -> &'static str {
        "decaying Taylor–Green vortex, diffusive scaling: second order and the viscous decay rate"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let mut tp = Throughput::new();
        let sizes: Vec<usize> = match fidelity {
            Fidelity::Quick => vec![16, 32, 64, 128],
            Fidelity::Default => vec![16, 32, 64, 128, 256],
            Fidelity::Full => vec![16, 32, 64, 128, 256, 512],
        };
        let mut checks = Vec::new();
        let mut series = BTreeMap::new();
        let mut runs = Vec::new();
        for op in ["bgk", "trt", "mrt"] {
            let mut hs = Vec::new();
            let mut es = Vec::new();
            let mut s_err = Series::new("N (nodes per side)", "relative L2 velocity error");
            let mut last = None;
            for &n in &sizes {
                (ctx.progress)(0.0, &format!("{op} N={n}"));
                let u0 = U0_AT_16 * 16.0 / n as f64;
                let r = run_tg(Some(&ctx.case_dir), op, n, TAU, u0)?;
                tp.add(n * n, r.steps, r.seconds);
                runs.push(serde_json::json!({"operator": op, "N": n, "u0": u0, "steps": r.steps, "error": r.error, "decay_rate": r.decay_rate, "expected_rate": r.expected_rate, "seconds": r.seconds}));
                hs.push(1.0 / n as f64);
                es.push(r.error);
                s_err.push(n as f64, r.error);
                last = Some(r);
            }
            let (p, _) = fit_order(&hs, &es);
            checks.push(Check::in_interval(
                format!("{op}: velocity error order over N ∈ {sizes:?}"),
                p,
                1.9,
                2.1,
                "LBM is second order in space under diffusive scaling (Δt ∝ Δx²)",
            ));
            if let Some(r) = last {
                checks.push(Check::rel_err(
                    format!("{op}: amplitude decay rate at N={}", r.n),
                    r.decay_rate,
                    r.expected_rate,
                    0.005,
                    "analytic decay e^{−2νk²t} with ν = c_s²(τ − ½); 0.5 % from the issue",
                ));
                let mut s_amp = Series::new("time (lattice steps)", "velocity amplitude / U₀");
                for (t, a) in r.times.iter().zip(&r.amplitudes) {
                    s_amp.push(*t, a / (U0_AT_16 * 16.0 / r.n as f64));
                }
                series.insert(format!("{op}_amplitude_N{}", r.n), s_amp);
            }
            series.insert(format!("{op}_error_vs_N"), s_err);
        }
        // For information: TRT with the wall-exact Λ = 3/16, up to N = 128.
        let mut s_316 = Series::new("N (nodes per side)", "relative L2 velocity error");
        for &n in sizes.iter().filter(|&&n| n <= 128) {
            let r = run_tg(Some(&ctx.case_dir), "trt-3/16", n, TAU, U0_AT_16 * 16.0 / n as f64)?;
            tp.add(n * n, r.steps, r.seconds);
            runs.push(serde_json::json!({"operator": "trt (Λ=3/16, not checked)", "N": n, "steps": r.steps, "error": r.error, "decay_rate": r.decay_rate, "expected_rate": r.expected_rate}));
            s_316.push(n as f64, r.error);
        }
        series.insert("trt_magic_3_16_error_vs_N".into(), s_316);
        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({"fidelity": fidelity.name(), "tau": TAU, "u0_at_N16": U0_AT_16, "magic": MAGIC, "mrt": {"s_e": 1.64, "s_eps": 1.54, "s_q": "from magic"}, "scaling": "diffusive", "duration": "one e-folding time 1/(2νk²)", "precision": "f64", "runs": runs}),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}
