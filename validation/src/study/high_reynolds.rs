//! The third stability test: the thin double shear layer of [`super::shear_layer`] (κ = 80,
//! δ = 0.05) at Re = U L/ν = 10⁴ over t ∈ [0, 1] L/U, the parameters of Brown & Minion (1995)
//! and Minion & Brown (1997), whose under-resolved runs of this flow grow spurious vortices in
//! the braids between the rolled-up layers. Run on N × N (256² by default) and compared with a
//! finer reference run of the same operator at the same u and Re (acoustic scaling, so
//! τ − ½ = 3uN/Re grows with the reference's N and the reference is the better resolved).
//!
//! - The Re = 10⁴ run is free of spurious vortices when it is stable (no divergence, kinetic
//!   energy never above its start, sampled [`SAMPLES`] times) and its enstrophy history, each
//!   normalised by its own initial value, stays within [`ENSTROPHY_BOUND`] of the reference's
//!   at every sample. The kinetic-energy difference and the reference's energy budget
//!   (E(0) − E(T) against 2ν∫Ω dt) are reported beside it.
//! - The smallest stable τ − ½ per operator per u on N × N over the same time (higher Re at
//!   that u): bisection in log(τ − ½) between [`super::stability::TAU_MINUS_HALF_MIN`] and the
//!   Re = 10⁴ value (or 1 when that is unstable).

use super::shear_layer::{self, Outcome};
use super::stability::{count_updates, operator, MinimumTau, TAU_MINUS_HALF_MIN};
use rayon::prelude::*;
use serde::Serialize;
use solver::fluid::Fluid;

/// The test's name in the study's tables.
pub const TEST: &str = "shear-layer-re1e4";

/// Reynolds number U L/ν (Minion & Brown 1997).
pub const REYNOLDS: f64 = 1e4;

/// Run length in convective times L/U (Minion & Brown 1997 stop at t = 1).
pub const END_TIME: f64 = 1.0;

/// History samples over the run (and stability checks of the kinetic energy).
pub const SAMPLES: usize = 50;

/// Largest relative difference of the normalised enstrophy history Ω(t)/Ω(0) from the
/// reference's at any sample. A resolved second-order run misses by about the profile's
/// truncation error (κ/N)²/12, 0.8 % on 256² (the layer is N/κ = 3.2 cells thick), and its
/// measurement error at t = 0 cancels in the normalisation; a spurious vortex or a braid the
/// lattice cannot hold changes the enstrophy by more than several times that.
pub const ENSTROPHY_BOUND: f64 = 0.05;

/// Kinetic-energy and enstrophy histories, non-dimensional: E = ⟨½ρ|u|²⟩/U², Ω = ⟨½ω²⟩ L²/U²
/// (averages over the lattice, ω by central differences), at times t (L/U).
#[derive(Clone, Debug, Default, Serialize)]
pub struct History {
    pub time: Vec<f64>,
    pub energy: Vec<f64>,
    pub enstrophy: Vec<f64>,
}

impl History {
    /// The value of `series` at time `t`, linearly interpolated (clamped at the ends).
    fn at(&self, series: &[f64], t: f64) -> f64 {
        let k = self.time.partition_point(|&s| s < t);
        if k == 0 {
            return series[0];
        }
        if k >= self.time.len() {
            return series[series.len() - 1];
        }
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        series[k - 1] + w * (series[k] - series[k - 1])
    }
}

/// One run at Re = 10⁴ against its reference.
#[derive(Clone, Debug, Serialize)]
pub struct HighReCase {
    pub operator: &'static str,
    pub u: f64,
    pub n: usize,
    /// τ − ½ = 3uN/Re on N × N.
    pub tau_minus_half: f64,
    pub outcome: Outcome,
    pub history: History,
    pub reference_n: usize,
    pub reference_tau_minus_half: f64,
    pub reference_outcome: Outcome,
    pub reference_history: History,
    /// max_t |Ω(t)/Ω(0) − Ω_ref(t)/Ω_ref(0)| ÷ (Ω_ref(t)/Ω_ref(0)) (NaN when either diverged).
    pub max_enstrophy_difference: f64,
    /// max_t |E(t) − E_ref(t)| ÷ E_ref(t).
    pub max_energy_difference: f64,
    /// The reference's (E(0) − E(T)) ÷ (2ν∫₀ᵀΩ dt): 1 for an incompressible flow losing energy
    /// only to the shear viscosity; above 1, numerical or acoustic losses.
    pub reference_energy_budget: f64,
    pub no_spurious_vortex: bool,
}

/// The test's settings at one fidelity.
#[derive(Clone, Debug, Serialize)]
pub struct HighReGrid {
    pub n: usize,
    pub reference_n: usize,
    pub us: Vec<f64>,
    pub operators: Vec<&'static str>,
    pub bisections: usize,
}

/// τ − ½ at Re = 10⁴ with peak velocity `u` on `n` cells per side.
pub fn tau_minus_half(u: f64, n: usize) -> f64 {
    3.0 * u * n as f64 / REYNOLDS
}

/// Runs operator `op` at τ − ½ = `t` on `n × n` with peak velocity `u` to [`END_TIME`],
/// recording the histories; stops at divergence or kinetic-energy growth.
pub fn run(op: &str, n: usize, t: f64, u: f64) -> (Outcome, History) {
    let (o, h) = run_uncounted(op, n, t, u);
    count_updates(n * n, o.step.unwrap_or(o.steps));
    (o, h)
}

fn run_uncounted(op: &str, n: usize, t: f64, u: f64) -> (Outcome, History) {
    let mut fluid = shear_layer::new_fluid(operator(op, shear_layer::tau(t)), n, u);
    let steps_per_time = n as f64 / u;
    let steps = (END_TIME * steps_per_time).round() as u64;
    let mut h = History::default();
    let record = |fluid: &Fluid<f64>, k: u64, h: &mut History| {
        let (e, w) = energy_and_enstrophy(fluid, u);
        h.time.push(k as f64 / steps_per_time);
        h.energy.push(e);
        h.enstrophy.push(w);
    };
    record(&fluid, 0, &mut h);
    let e0 = h.energy[0];
    let mut next = 1;
    let outcome = |status, step, detail: String, h: &History| Outcome {
        status,
        step,
        steps,
        energy_ratio: h.energy.last().map_or(f64::NAN, |e| e / e0),
        max_energy_ratio: h.energy.iter().fold(f64::NAN, |m, e| m.max(e / e0)),
        detail,
    };
    for k in 1..=steps {
        if let Err(d) = fluid.step() {
            let o = Outcome { energy_ratio: f64::NAN, ..outcome("diverged", Some(d.step), d.to_string(), &h) };
            return (o, h);
        }
        if k == (next as f64 * steps as f64 / SAMPLES as f64).round() as u64 {
            next += 1;
            record(&fluid, k, &mut h);
            let r = h.energy[h.energy.len() - 1] / e0;
            if !(r.is_finite() && r <= shear_layer::ENERGY_GROWTH_LIMIT) {
                let detail = format!("kinetic energy {r:.6}× its initial value at step {k}");
                return (outcome("energy grew", Some(k), detail, &h), h);
            }
        }
    }
    (outcome("stable", None, String::new(), &h), h)
}

/// (E, Ω) of the fluid, non-dimensional as in [`History`].
fn energy_and_enstrophy(fluid: &Fluid<f64>, u0: f64) -> (f64, f64) {
    let l = fluid.layout();
    let (nx, ny) = (l.nx(), l.ny());
    let mut vel = vec![[0.0; 2]; nx * ny];
    for y in 0..ny {
        for x in 0..nx {
            vel[y * nx + x] = fluid.velocity(x, y);
        }
    }
    let mut w2 = 0.0;
    for y in 0..ny {
        for x in 0..nx {
            let (xp, xm) = ((x + 1) % nx, (x + nx - 1) % nx);
            let (yp, ym) = ((y + 1) % ny, (y + ny - 1) % ny);
            let dvdx = 0.5 * (vel[y * nx + xp][1] - vel[y * nx + xm][1]);
            let dudy = 0.5 * (vel[yp * nx + x][0] - vel[ym * nx + x][0]);
            w2 += (dvdx - dudy).powi(2);
        }
    }
    let cells = (nx * ny) as f64;
    let e = shear_layer::kinetic_energy(fluid) / (cells * u0 * u0);
    // ω L/U = ω_lattice N/u₀ (one lattice spacing is L/N).
    let omega = 0.5 * w2 / cells * (nx as f64 / u0).powi(2);
    (e, omega)
}

/// The largest relative difference between the two histories' `pick` series, normalised by
/// each one's initial value when `normalise`, at the run's sample times.
fn max_difference(run: &History, reference: &History, normalise: bool, pick: fn(&History) -> &Vec<f64>) -> f64 {
    let (a, b) = (pick(run), pick(reference));
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let (a0, b0) = if normalise { (a[0], b[0]) } else { (1.0, 1.0) };
    let mut worst: f64 = 0.0;
    for (k, &t) in run.time.iter().enumerate() {
        let r = reference.at(b, t) / b0;
        worst = worst.max(((a[k] / a0) - r).abs() / r.abs());
    }
    worst
}

/// (E(0) − E(T)) ÷ (2ν∫Ω dt) of a history at Re = 10⁴ (trapezoidal rule).
fn energy_budget(h: &History) -> f64 {
    let n = h.time.len();
    if n < 2 {
        return f64::NAN;
    }
    let integral: f64 = (1..n).map(|k| 0.5 * (h.enstrophy[k] + h.enstrophy[k - 1]) * (h.time[k] - h.time[k - 1])).sum();
    (h.energy[0] - h.energy[n - 1]) / (2.0 / REYNOLDS * integral)
}

/// The Re = 10⁴ case of operator `op` at `u`.
pub fn case(op: &'static str, u: f64, g: &HighReGrid) -> HighReCase {
    let t = tau_minus_half(u, g.n);
    let t_ref = tau_minus_half(u, g.reference_n);
    let (outcome, history) = run(op, g.n, t, u);
    let (reference_outcome, reference_history) = run(op, g.reference_n, t_ref, u);
    let both = outcome.stable() && reference_outcome.stable();
    let (dw, de) = if both {
        (
            max_difference(&history, &reference_history, true, |h| &h.enstrophy),
            max_difference(&history, &reference_history, false, |h| &h.energy),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    HighReCase {
        operator: op,
        u,
        n: g.n,
        tau_minus_half: t,
        no_spurious_vortex: both && dw <= ENSTROPHY_BOUND,
        outcome,
        history,
        reference_n: g.reference_n,
        reference_tau_minus_half: t_ref,
        reference_energy_budget: if reference_outcome.stable() { energy_budget(&reference_history) } else { f64::NAN },
        reference_outcome,
        reference_history,
        max_enstrophy_difference: dw,
        max_energy_difference: de,
    }
}

/// The smallest τ − ½ at which `op` stays stable on N × N at `u` over [`END_TIME`]; `at_re` is
/// the Re = 10⁴ run's outcome (the bracket's upper end when stable).
pub fn minimum_tau(op: &'static str, u: f64, at_re: &Outcome, g: &HighReGrid) -> MinimumTau {
    let stable = |t: f64| run(op, g.n, t, u).0.stable();
    let t_re = tau_minus_half(u, g.n);
    let hi = if at_re.stable() {
        Some(t_re)
    } else if stable(1.0) {
        Some(1.0)
    } else {
        None
    };
    let mut row = MinimumTau {
        test: TEST,
        operator: op,
        u,
        grid_tau_minus_half: hi,
        refined_tau_minus_half: hi,
        unstable_tau_minus_half: None,
        at_floor: false,
        stable_below: false,
    };
    let Some(mut hi) = hi else { return row };
    if stable(TAU_MINUS_HALF_MIN) {
        row.refined_tau_minus_half = Some(TAU_MINUS_HALF_MIN);
        row.at_floor = true;
        return row;
    }
    let mut lo = TAU_MINUS_HALF_MIN;
    for _ in 0..g.bisections {
        let mid = (lo * hi).sqrt();
        if stable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    row.refined_tau_minus_half = Some(hi);
    row.unstable_tau_minus_half = Some(lo);
    row
}

/// The test's cases and its smallest stable τ − ½ rows; `progress` gets a line per case.
pub fn run_all(g: &HighReGrid, progress: &(dyn Fn(&str) + Sync)) -> (Vec<HighReCase>, Vec<MinimumTau>) {
    // Side by side, as the stability maps: each run gives the same bits on any thread.
    let jobs: Vec<(&'static str, f64)> =
        g.operators.iter().flat_map(|&op| g.us.iter().map(move |&u| (op, u))).collect();
    jobs.par_iter()
        .map(|&(op, u)| {
            let c = case(op, u, g);
            progress(&format!(
                "{TEST} {op} u={u} ({n}² against {r}²): {} / reference {}, enstrophy differs by {:.3e}, energy by {:.3e}: {}",
                c.outcome.status,
                c.reference_outcome.status,
                c.max_enstrophy_difference,
                c.max_energy_difference,
                if c.no_spurious_vortex { "no spurious vortex" } else { "DIFFERS" },
                n = g.n,
                r = g.reference_n
            ));
            let row = minimum_tau(op, u, &c.outcome, g);
            (c, row)
        })
        .unzip()
}

/// The README table of the test.
pub fn markdown(cases: &[HighReCase]) -> String {
    let Some(first) = cases.first() else { return String::new() };
    let mut s = format!(
        "\n### Double shear layer at Re = 10⁴ ({n}² against a {r}² reference, t ≤ {END_TIME} L/U)\n\n\
         κ = {}, δ = {} (Brown & Minion 1995; Minion & Brown 1997), τ − ½ = 3uN/Re. Free of spurious vortices = \
         stable, and the enstrophy history Ω(t)/Ω(0) within {} % of the reference's at each of {SAMPLES} samples. \
         Energy budget: the reference's (E(0) − E(T)) ÷ (2ν∫Ω dt).\n\n\
         | Operator | u | τ − ½ | Run | Reference | Enstrophy difference | Energy difference | Reference energy budget | No spurious vortex |\n\
         |---|---:|---:|---|---|---:|---:|---:|---|\n",
        shear_layer::KAPPA,
        shear_layer::DELTA,
        100.0 * ENSTROPHY_BOUND,
        n = first.n,
        r = first.reference_n
    );
    let f = |x: f64| if x.is_finite() { format!("{x:.2e}") } else { "—".into() };
    for c in cases {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            c.operator,
            c.u,
            crate::report::format_value(c.tau_minus_half),
            c.outcome.status,
            c.reference_outcome.status,
            f(c.max_enstrophy_difference),
            f(c.max_energy_difference),
            if c.reference_energy_budget.is_finite() {
                format!("{:.3}", c.reference_energy_budget)
            } else {
                "—".into()
            },
            if c.no_spurious_vortex { "yes" } else { "**no**" }
        ));
    }
    s
}
