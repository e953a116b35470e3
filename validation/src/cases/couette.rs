//! Plane Couette flow: a fixed wall at y = 0 and a wall sliding at U at y = H, periodic in x.
//! With halfway bounce-back and Ladd's moving-wall term the linear profile u = U y / H is
//! reproduced to round-off by BGK, TRT and MRT with bulk rates equal to the shear rate (the
//! wall error is ∝ ∂²u/∂y² = 0). MRT with Lallemand & Luo's bulk rates relaxes the u² part of
//! the equilibrium at other rates, which perturbs the density across the channel: an O(Ma²)
//! deviation whose order in U is pinned instead.
//!
//! Each run is a scene in lattice units run by `Simulation`, saved under `scenes/` in the
//! case's directory with the number of steps it took.

use super::support::{fit_order, profile_ux, relative_l2, run_scene_to_steady, save_scene, simulation};
use super::{Case, CaseError, Fidelity, RunContext, Throughput};
use crate::results::{CaseResult, Check, Series};
use solver::scene::Scene;
use std::collections::BTreeMap;
use std::path::Path;

pub struct Couette;

const U_WALL: f64 = 0.05;

struct Run {
    error: f64,
    steps: u64,
    change: f64,
    seconds: f64,
    profile: Vec<f64>,
}

/// The scene of one run, in lattice units (Δx = Δt = 1 m, s; ρ = 1 kg/m³): 2 × `h` nodes,
/// periodic in x, a wall at rest below and one sliding at `u_wall` above.
fn scene(name: &str, collision: serde_json::Value, tau: f64, h: usize, u_wall: f64, max_steps: u64) -> Scene {
    let text = serde_json::json!({
        "name": name,
        "lattice": { "nodes": [2, h], "dx": 1.0, "dt": 1.0 },
        "duration": max_steps as f64,
        "fluid": { "density": 1.0, "tau": tau },
        "collision": collision,
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "wall" }, "north": { "type": "moving_wall", "velocity": [u_wall, 0.0] }
        },
        "output": { "every": 500.0, "vtk": false }
    });
    Scene::from_json(&text.to_string()).expect("the Couette scene is well formed")
}

fn couette_run(
    case_dir: &Path,
    name: &str,
    collision: serde_json::Value,
    tau: f64,
    h: usize,
    u_wall: f64,
) -> Result<Run, CaseError> {
    let nu = (tau - 0.5) / 3.0;
    let decay = (h * h) as f64 / (std::f64::consts::PI.powi(2) * nu);
    let max_steps = (60.0 * decay) as u64 + 5000;
    let mut scene = scene(name, collision, tau, h, u_wall, max_steps);
    let mut sim = simulation(&scene)?;
    let (steps, change, seconds) = run_scene_to_steady(&mut sim, |s| profile_ux(&s.fluid, 0), 500, 1e-15, max_steps)?;
    // The saved scene runs exactly the steps this run took.
    scene.duration = steps as f64;
    save_scene(case_dir, &scene)?;
    let profile = profile_ux(&sim.fluid, 0);
    let exact: Vec<f64> = (0..h).map(|j| u_wall * (j as f64 + 0.5) / h as f64).collect();
    Ok(Run { error: relative_l2(&profile, &exact), steps, change, seconds, profile })
}

impl Case for Couette {
    fn name(&self) -> &'static str {
        "couette"
    }

    fn description(&self) -> &'static str {
        "plane Couette flow with a moving bounce-back wall: exact for every operator"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let mut tp = Throughput::new();
        let h = match fidelity {
            Fidelity::Quick => 16,
            _ => 32,
        };
        let mut checks = Vec::new();
        let mut series = BTreeMap::new();
        let mut runs = Vec::new();
        for tau in [0.6, 1.7] {
            let ops = [
                ("bgk", serde_json::json!({"operator": "bgk"})),
                ("trt", serde_json::json!({"operator": "trt", "magic": 0.25})),
                ("mrt-shear", serde_json::json!({"operator": "mrt", "s_e": 1.0 / tau, "s_eps": 1.0 / tau, "s_q": 1.9})),
            ];
            for (name, op) in ops {
                (ctx.progress)(0.0, &format!("{name} τ={tau}"));
                let r = couette_run(&ctx.case_dir, &format!("couette-{name}-tau{tau}-h{h}"), op, tau, h, U_WALL)?;
                tp.add(2 * h, r.steps, r.seconds);
                runs.push(serde_json::json!({"operator": name, "tau": tau, "H": h, "error": r.error, "steps": r.steps, "final_change": r.change}));
                checks.push(Check::at_most(
                    format!("{name} τ={tau} rel. L2 error of u(y)"),
                    r.error,
                    1e-10,
                    "linear profile: halfway bounce-back with the moving-wall term is exact (Ladd 1994)",
                ));
                if tau == 0.6 {
                    let mut s = Series::new("y / H", "u / U");
                    for (j, u) in r.profile.iter().enumerate() {
                        s.push((j as f64 + 0.5) / h as f64, u / U_WALL);
                    }
                    series.insert(format!("profile_{name}"), s);
                }
            }
            let mut us = Vec::new();
            let mut errs = Vec::new();
            for u in [U_WALL, U_WALL / 2.0, U_WALL / 4.0] {
                (ctx.progress)(0.5, &format!("mrt τ={tau} U={u}"));
                let mrt = serde_json::json!({"operator": "mrt", "s_e": 1.64, "s_eps": 1.54, "s_q": 1.9});
                let r = couette_run(&ctx.case_dir, &format!("couette-mrt-ll-tau{tau}-h{h}-u{u}"), mrt, tau, h, u)?;
                tp.add(2 * h, r.steps, r.seconds);
                runs.push(serde_json::json!({"operator": "mrt (s_e=1.64, s_eps=1.54, s_q=1.9)", "tau": tau, "H": h, "u_wall": u, "error": r.error, "steps": r.steps, "final_change": r.change}));
                us.push(u);
                errs.push(r.error);
            }
            let (p, _) = fit_order(&us, &errs);
            checks.push(Check::at_most(
                format!("mrt (L&L rates) τ={tau} rel. L2 error at U={U_WALL}"),
                errs[0],
                1e-4,
                "O(Ma²) deviation of MRT with s_e, s_ε ≠ 1/τ; bound 1e-4 ≈ Ma²/100 at Ma = 0.087",
            ));
            checks.push(Check::in_interval(
                format!("mrt (L&L rates) τ={tau} error order in U"),
                p,
                1.9,
                2.1,
                "a compressibility-type deviation scales as U²; a wall error would not fall with U (relative)",
            ));
        }
        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({"fidelity": fidelity.name(), "H": h, "u_wall_lattice": U_WALL, "precision": "f64", "trt_magic": 0.25, "mrt": {"s_e": 1.64, "s_eps": 1.54, "s_q": 1.9}, "runs": runs}),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}
