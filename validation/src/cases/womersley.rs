//! Pulsatile channel flow (Womersley 1955): a periodic channel between two walls at rest,
//! driven by a body force g(t) = g₀ cos ωt, against the exact solution
//! u(y, t) = Re{ û(y) e^{iωt} }, û(y) = g₀/(iω) · [1 − cosh(k(y − h/2)) / cosh(k h/2)],
//! k = (1 + i) √(ω / 2ν). The Womersley number α = (h/2) √(ω/ν) sets the Stokes layer's share of
//! the channel: at α ≈ 2 the profile is nearly a Poiseuille parabola in phase with the force, at
//! α ≈ 8 a plug lagging it by almost 90° behind boundary layers h/(α√2) thick.
//!
//! Every run is a scene (the `sin` body-force profile) run by `Simulation`, the path `lbdem run`
//! takes. Diffusive scaling (τ fixed, Δt ∝ Δx²), so the observed order is the scheme's order in
//! space and time together.

use super::{Case, CaseError, Fidelity, RunContext, Throughput};
use crate::results::{CaseResult, Check, Series};
use solver::scene::{Limits, Scene};
use solver::simulation::{Observer, Simulation};
use solver::Real;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

pub struct Womersley;

/// Channel width (m), viscosity (m²/s) and density (kg/m³): water in a 1 mm gap, h²/ν = 1 s.
const H: f64 = 1.0e-3;
const NU: f64 = 1.0e-6;
/// Relaxation time, fixed over the resolutions (diffusive scaling); TRT with Λ = 3/16, which
/// places the halfway walls exactly for the steady parabola (Ginzburg & d'Humières 2003).
const TAU: f64 = 0.8;
const MAGIC: f64 = 3.0 / 16.0;
/// Velocity amplitude scale (m/s): g₀ = U₀ ω keeps the plug amplitude near U₀.
const U0: f64 = 1.0e-3;
/// The start-up transient decays as exp(−π²νt/h²): after 1.6 h²/ν it is below 2e-7 of itself.
const TRANSIENT: f64 = 1.6;

/// The exact complex amplitude û(y) (m/s) for forcing amplitude `g0` (m/s²) at `omega` (rad/s).
pub fn exact_amplitude(y: f64, g0: f64, omega: f64) -> (f64, f64) {
    let s = (omega / (2.0 * NU)).sqrt();
    // cosh((1+i)s z) = cosh(sz)cos(sz) + i sinh(sz)sin(sz).
    let ch = |z: f64| ((s * z).cosh() * (s * z).cos(), (s * z).sinh() * (s * z).sin());
    let (nr, ni) = ch(y - 0.5 * H);
    let (dr, di) = ch(0.5 * H);
    let d2 = dr * dr + di * di;
    let (qr, qi) = ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2);
    // g₀/(iω) · (1 − q) = (g₀/ω) · (−i)(1 − q).
    let (br, bi) = (1.0 - qr, -qi);
    (g0 / omega * bi, -g0 / omega * br)
}

/// The scene of one run: `n` nodes across the channel.
pub fn scene(alpha: f64, n: usize) -> Scene {
    let omega = (2.0 * alpha / H).powi(2) * NU;
    let period = 2.0 * PI / omega;
    let dx = H / n as f64;
    let dt = (TAU - 0.5) / 3.0 * dx * dx / NU;
    let text = serde_json::json!({
        "name": format!("womersley-alpha{alpha}-n{n}"),
        "lattice": { "nodes": [4, n], "dx": dx, "dt": dt },
        "duration": TRANSIENT + period,
        "fluid": { "density": 1000.0, "viscosity": NU },
        "collision": { "operator": "trt", "magic": MAGIC },
        "body_force": [U0 * omega, 0.0],
        "body_force_profile": { "type": "sin", "amplitude": 1.0, "period": period, "phase": 0.5 * PI },
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "wall" }, "north": { "type": "wall" }
        },
        "velocity_scale": U0,
        "length_scale": H,
        "output": { "every": dt, "vtk": false }
    });
    Scene::from_json(&text.to_string()).expect("the Womersley scene is well formed")
}

/// Least-squares fit of u_j(t) = a_j + b_j cos ωt + c_j sin ωt over the last period, per row.
struct PeriodFit {
    omega: f64,
    from: f64,
    /// Normal equations per row: Σ φφᵀ (shared) and Σ φ u_j.
    ata: [[f64; 3]; 3],
    atu: Vec<[f64; 3]>,
}

impl PeriodFit {
    /// Complex amplitudes û_j = b_j − i c_j (m/s), row by row.
    fn amplitudes(&self) -> Vec<(f64, f64)> {
        self.atu.iter().map(|r| solve3(self.ata, *r)).map(|[_, b, c]| (b, -c)).collect()
    }
}

impl<T: Real> Observer<T> for PeriodFit {
    fn observe(&mut self, sim: &Simulation<T>) {
        let t = sim.time();
        if t < self.from {
            return;
        }
        let phi = [1.0, (self.omega * t).cos(), (self.omega * t).sin()];
        for a in 0..3 {
            for b in 0..3 {
                self.ata[a][b] += phi[a] * phi[b];
            }
        }
        for (j, row) in self.atu.iter_mut().enumerate() {
            let u = sim.units.velocity_to_si(sim.fluid.velocity(0, j)[0]);
            for a in 0..3 {
                row[a] += phi[a] * u;
            }
        }
    }
}

/// Solves the 3 × 3 system by Cramer's rule (the normal matrix is well conditioned over a period).
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        *xk = det(mk) / d;
    }
    x
}

/// One row: y (m), the LBM's complex amplitude and the exact one (m/s, as (Re, Im)).
type ProfilePoint = (f64, (f64, f64), (f64, f64));

/// What one run measured against the exact amplitude.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunError {
    pub alpha: f64,
    pub n: usize,
    /// ‖û − û_exact‖₂ / ‖û_exact‖₂ over the rows (complex amplitudes).
    pub l2: f64,
    /// |û| / |û_exact| − 1 on the centreline.
    pub centre_amplitude: f64,
    /// arg(û / û_exact) on the centreline (rad; positive: the LBM leads).
    pub centre_phase: f64,
    /// The exact centreline phase against the force (rad; −π/2 is a pure inertial lag).
    pub exact_phase: f64,
    /// ω Δt: the phase error a one-step misalignment of the forcing in time would make.
    pub omega_dt: f64,
    pub steps: u64,
    pub seconds: f64,
    #[serde(skip)]
    profile: Vec<ProfilePoint>,
}

/// Runs one scene and compares its last period with the exact solution.
pub fn run_one(case_dir: &std::path::Path, alpha: f64, n: usize) -> Result<RunError, CaseError> {
    let scene = scene(alpha, n);
    super::support::save_scene(case_dir, &scene)?;
    let checked =
        scene.check(&Limits::default()).map_err(|e| CaseError::Other(format!("womersley scene refused: {e}")))?;
    let mut sim = Simulation::<f64>::from_scene(&checked).map_err(super::settling::sim_error)?;
    let omega = (2.0 * alpha / H).powi(2) * NU;
    let mut fit = PeriodFit {
        omega,
        from: TRANSIENT - 0.5 * checked.scene().lattice.dt,
        ata: [[0.0; 3]; 3],
        atu: vec![[0.0; 3]; n],
    };
    let start = Instant::now();
    {
        let mut observers: [&mut dyn Observer<f64>; 1] = [&mut fit];
        sim.run(&mut observers, 1, |_, _| {}).map_err(super::settling::sim_error)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let g0 = U0 * omega;
    let dx = H / n as f64;
    let profile: Vec<_> = fit
        .amplitudes()
        .into_iter()
        .enumerate()
        .map(|(j, u)| {
            let y = (j as f64 + 0.5) * dx;
            (y, u, exact_amplitude(y, g0, omega))
        })
        .collect();
    let num: f64 = profile.iter().map(|(_, u, e)| (u.0 - e.0).powi(2) + (u.1 - e.1).powi(2)).sum();
    let den: f64 = profile.iter().map(|(_, _, e)| e.0 * e.0 + e.1 * e.1).sum();
    // The centreline lies between the two middle rows for even n: average them.
    // compared with the exact values averaged the same way.
    let (a, b) = (profile[n / 2], profile[n / 2 - 1]);
    let u = ((a.1 .0 + b.1 .0) / 2.0, (a.1 .1 + b.1 .1) / 2.0);
    let e = ((a.2 .0 + b.2 .0) / 2.0, (a.2 .1 + b.2 .1) / 2.0);
    let (mu, me) = (u.0.hypot(u.1), e.0.hypot(e.1));
    Ok(RunError {
        alpha,
        n,
        l2: (num / den).sqrt(),
        centre_amplitude: mu / me - 1.0,
        centre_phase: (u.1 * e.0 - u.0 * e.1).atan2(u.0 * e.0 + u.1 * e.1),
        exact_phase: e.1.atan2(e.0),
        omega_dt: omega * checked.scene().lattice.dt,
        steps: sim.fluid.steps(),
        seconds,
        profile,
    })
}

/// The resolutions (nodes across the channel) at each fidelity: the coarsest resolves the
/// α = 8 Stokes layer h/(α√2) with at least two cells, so the three are in the asymptotic range.
pub fn resolutions(fidelity: Fidelity) -> [usize; 3] {
    match fidelity {
        Fidelity::Quick => [24, 48, 96],
        Fidelity::Default => [32, 64, 128],
        Fidelity::Full => [64, 128, 256],
    }
}

impl Case for Womersley {
    fn name(&self) -> &'static str {
        "womersley"
    }

    fn description(&self) -> &'static str {
        "pulsatile channel flow under a cosine body force at α = 2 and 8 against the exact Womersley profile"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let mut tp = Throughput::new();
        let ns = resolutions(fidelity);
        let mut checks = Vec::new();
        let mut series = BTreeMap::new();
        let mut runs = Vec::new();
        for (a, alpha) in ALPHAS.into_iter().enumerate() {
            let mut errs = Vec::new();
            for (k, &n) in ns.iter().enumerate() {
                (ctx.progress)(
                    (a * ns.len() + k) as f64 / (ALPHAS.len() * ns.len()) as f64,
                    &format!("α={alpha} N={n}"),
                );
                let r = run_one(&ctx.case_dir, alpha, n)?;
                tp.add(4 * n, r.steps, r.seconds);
                errs.push(r.clone());
            }
            let finest = errs.last().expect("three resolutions");
            let h: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
            let l2: Vec<f64> = errs.iter().map(|r| r.l2).collect();
            let (order, _) = super::support::fit_order(&h, &l2);
            let tag = format!("α={alpha}");
            checks.push(Check::at_most(
                format!("{tag} rel. L2 error of the complex amplitude û(y), N={}", finest.n),
                finest.l2,
                L2_LIMIT,
                L2_SOURCE,
            ));
            checks.push(Check::at_most(
                format!("{tag} |centreline amplitude error|, N={}", finest.n),
                finest.centre_amplitude.abs(),
                L2_LIMIT,
                L2_SOURCE,
            ));
            checks.push(Check::at_most(
                format!("{tag} |centreline phase error| (rad), N={}", finest.n),
                finest.centre_phase.abs(),
                0.1 * finest.omega_dt,
                format!(
                    "exact solution (Womersley 1955); 0.1 ω Δt = {:.3e} rad: a tenth of the lag a one-step \
                     misalignment of the forcing in time would make",
                    0.1 * finest.omega_dt
                ),
            ));
            checks.push(Check::in_interval(
                format!("{tag} observed order of the L2 error, N={}…{}", ns[0], finest.n),
                order,
                ORDER_LO,
                ORDER_HI,
                "halfway bounce-back with TRT and Guo forcing is second order in Δx under diffusive scaling",
            ));
            // One chart per α: both parts of the amplitude, LBM and exact.
            let axis = format!("û / U₀ at α = {alpha} (Re, Im)");
            let (mut re, mut im, mut ex_re, mut ex_im) = (
                Series::new("y / h", axis.clone()),
                Series::new("y / h", axis.clone()),
                Series::new("y / h", axis.clone()),
                Series::new("y / h", axis),
            );
            for (y, u, e) in &finest.profile {
                re.push(y / H, u.0 / U0);
                im.push(y / H, u.1 / U0);
                ex_re.push(y / H, e.0 / U0);
                ex_im.push(y / H, e.1 / U0);
            }
            let key = format!("alpha{alpha}");
            series.insert(format!("{key}_re_lbm"), re);
            series.insert(format!("{key}_im_lbm"), im);
            series.insert(format!("{key}_re_exact"), ex_re);
            series.insert(format!("{key}_im_exact"), ex_im);
            runs.push(serde_json::json!({"alpha": alpha, "order": order, "runs": errs}));
        }
        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({
                "fidelity": fidelity.name(), "h_m": H, "viscosity_m2_s": NU, "tau": TAU, "trt_magic": MAGIC,
                "u0_m_s": U0, "transient_s": TRANSIENT, "resolutions": ns, "precision": "f64",
                "forcing": "g(t) = U0 ω cos ωt (body_force_profile sin, phase π/2)", "results": runs,
            }),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}

/// The two Womersley numbers: a quasi-steady and an inertia-dominated channel.
pub const ALPHAS: [f64; 2] = [2.0, 8.0];
const L2_LIMIT: f64 = 1e-3;
const L2_SOURCE: &str = "exact solution (Womersley 1955); 0.1 % of the amplitude at ≥ 2 cells per Stokes layer";
const ORDER_LO: f64 = 1.8;
const ORDER_HI: f64 = 2.2;
