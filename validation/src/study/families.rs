//! The runs the accuracy study sweeps, one function per case: each takes one configuration
//! (resolution, collision operator, wall treatment, precision, Mach scaling) and returns its
//! error against the case's reference with the wall time, memory and MLUPS it cost.
//!
//! - [`taylor_green`]: the decaying vortex of `cases::taylor_green`, generic over the precision
//!   (the case itself is f64-only), at a fixed Reynolds number, so that the Mach number and the
//!   resolution can be chosen independently: u = U₀, ν = U₀N/Re.
//! - [`cylinder`]: Schäfer–Turek 2D-1 through `cases::cylinder_setup::run`; error in C_D.
//! - [`settling_disc`]: the single settling disc (PSM, or momentum exchange for the wall
//!   "me-linear") against its FEM terminal velocity.

use crate::cases::cylinder_2d1::{CD_REF, STEADY_TOL};
use crate::cases::cylinder_setup::{self, Benchmark, Operator, Precision, RunSpec, Snapshot, Stop, Treatment, ST_2D1};
use crate::cases::support::relative_l2;
use serde::Serialize;
use solver::fluid::{Bgk, CollisionOperator, Fluid, Kbc, Mrt, Sides, Trt};
use solver::lattice::{CS2, E, Q};
use solver::scene::InitialField;
use solver::Real;
use std::f64::consts::PI;
use std::time::Instant;

pub use super::settling_disc::{settling_disc, settling_disc_for, SETTLING_DURATION, SETTLING_VISCOSITY};

/// TRT magic parameter and MRT rates of the accuracy study (what the cases pin; scenes that
/// leave Λ out get [`solver::fluid::default_magic`] instead).
pub const MAGIC: f64 = 3.0 / 16.0;
pub const MRT_S_E: f64 = 1.64;
pub const MRT_S_EPS: f64 = 1.54;

/// The collision operators of the study.
pub const OPERATORS: [&str; 3] = ["bgk", "trt", "mrt"];

/// The Taylor–Green family's operators: the study's and the entropic KBC.
pub const TG_OPERATORS: [&str; 4] = ["bgk", "trt", "mrt", "kbc"];

/// The operator `name` ("bgk", "trt", "mrt") at relaxation time `tau`, Λ = 3/16 ([`MAGIC`]).
/// Stability maps only: "trt-1/4" is TRT with the stability choice Λ = 1/4; "trt-odd-1" is TRT
/// with the odd relaxation time fixed at τ⁻ = 1 (Λ = (τ − ½)/2) instead of a fixed Λ, which
/// sends τ⁻ to infinity as τ → ½; "mrt-ll" is MRT with Lallemand & Luo's (2000) fixed rates
/// s_e = 1.64, s_ε = 1.54, s_q = 1.9 instead of s_q from Λ.
pub fn operator<T: Real>(name: &str, tau: f64) -> CollisionOperator<T> {
    match name {
        "bgk" => CollisionOperator::Bgk(Bgk::new(tau)),
        "trt" => CollisionOperator::Trt(Trt::new(tau, MAGIC)),
        "trt-1/4" => CollisionOperator::Trt(Trt::new(tau, 0.25)),
        "trt-odd-1" => CollisionOperator::Trt(Trt::new(tau, 0.5 * (tau - 0.5))),
        "mrt-ll" => CollisionOperator::Mrt(Mrt::new(tau, MRT_S_E, MRT_S_EPS, 1.9)),
        "kbc" => CollisionOperator::Kbc(Kbc::new(tau)),
        _ => CollisionOperator::Mrt(Mrt::new(tau, MRT_S_E, MRT_S_EPS, Mrt::<f64>::s_q_from_magic(tau, MAGIC))),
    }
}

/// How the lattice velocity changes with the resolution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum MachScaling {
    /// Acoustic scaling: the lattice velocity (and Ma) is the same at every resolution, Δt ∝ Δx.
    Acoustic { u: f64 },
    /// Diffusive scaling: u = u_ref · n_ref / N, Δt ∝ Δx² (Ma → 0 with the resolution).
    Diffusive { u_ref: f64, n_ref: usize },
}

impl MachScaling {
    /// The lattice velocity at resolution `n`.
    pub fn velocity(&self, n: usize) -> f64 {
        match *self {
            MachScaling::Acoustic { u } => u,
            MachScaling::Diffusive { u_ref, n_ref } => u_ref * n_ref as f64 / n as f64,
        }
    }

    /// "acoustic u=0.1", "diffusive u=0.1@16".
    pub fn label(&self) -> String {
        match *self {
            MachScaling::Acoustic { u } => format!("acoustic u={u}"),
            MachScaling::Diffusive { u_ref, n_ref } => format!("diffusive u={u_ref}@N{n_ref}"),
        }
    }

    pub fn kind(&self) -> &'static str {
        match self {
            MachScaling::Acoustic { .. } => "acoustic",
            MachScaling::Diffusive { .. } => "diffusive",
        }
    }
}

/// One configuration of a case.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Config {
    /// Resolution: nodes per period (Taylor–Green) or cells per diameter (cylinder, disc).
    pub n: usize,
    pub operator: &'static str,
    /// "periodic" (no wall), "staircase", "bfl-linear", "psm", "me-linear" (moving-disc momentum
    /// exchange).
    pub wall: &'static str,
    /// "f32" or "f64".
    pub precision: &'static str,
    pub scaling: MachScaling,
}

impl Config {
    /// "trt periodic f64 acoustic u=0.1 N=32".
    pub fn label(&self) -> String {
        format!("{} {} {} {} N={}", self.operator, self.wall, self.precision, self.scaling.label(), self.n)
    }

    /// The family a point belongs to in the error-model fit and the chart: operator, wall and
    /// precision (all resolutions and Mach scalings pooled).
    pub fn family(&self) -> String {
        format!("{} {} {}", self.operator, self.wall, self.precision)
    }
}

/// What one run measured.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    /// Relative error against the case's reference.
    pub error: f64,
    /// Lattice spacing in units of the case's length (1/N).
    pub dx: f64,
    pub u_lattice: f64,
    /// u / c_s.
    pub mach: f64,
    pub tau: f64,
    pub nodes: usize,
    pub steps: u64,
    /// Wall time of the whole run (set-up, stepping, measuring), s.
    pub wall_seconds: f64,
    /// Seconds spent stepping only.
    pub step_seconds: f64,
    /// Bytes of the two population buffers.
    pub memory_bytes: f64,
    /// Million lattice-node updates per second of stepping.
    pub mlups: f64,
    /// Repetitions the timing is the fastest of.
    pub timed_runs: usize,
    /// KBC only: the range [min, max] of its stabiliser γ over the nodes after the last step
    /// (γ = 2 is BGK; 2τ where shear and higher-order parts are uncorrelated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stabiliser: Option<[f64; 2]>,
}

/// Bytes of the two population buffers of an `nx × ny` lattice in precision `T`.
pub fn population_bytes<T>(nx: usize, ny: usize) -> f64 {
    (2 * solver::fluid::Layout::new(nx, ny).len() * std::mem::size_of::<T>()) as f64
}

// ---------------------------------------------------------------------------------------------
// Taylor–Green

/// Reynolds number U₀N/ν of the Taylor–Green family (N the period in nodes).
pub const TG_REYNOLDS: f64 = 100.0;

/// The Taylor–Green vortex at `cfg.n` nodes per period, lattice velocity from the scaling,
/// ν = U₀N/Re, run for one e-folding time of the velocity amplitude; error: relative L2 norm
/// of the velocity against the exact solution (as `cases::taylor_green`).
///
/// Runs shorter than [`MIN_TIMING_SECONDS`] are repeated (up to 20 times) and the fastest
/// repetition is kept, so that milliseconds are not timer noise.
pub fn taylor_green(cfg: &Config) -> Result<Measurement, String> {
    taylor_green_at(cfg, None)
}

/// [`taylor_green`] at lattice viscosity `nu` instead of ν = U₀N/Re (`None`).
pub fn taylor_green_at(cfg: &Config, nu: Option<f64>) -> Result<Measurement, String> {
    let mut best: Option<Measurement> = None;
    let (mut spent, mut runs) = (0.0, 0);
    while runs == 0 || (spent < MIN_TIMING_SECONDS && runs < 20) {
        let m = match cfg.precision {
            "f32" => taylor_green_typed::<f32>(cfg, nu)?,
            _ => taylor_green_typed::<f64>(cfg, nu)?,
        };
        spent += m.wall_seconds;
        runs += 1;
        if best.as_ref().is_none_or(|b| m.wall_seconds < b.wall_seconds) {
            best = Some(m);
        }
    }
    let mut m = best.ok_or("no run")?;
    m.timed_runs = runs;
    Ok(m)
}

/// Runs shorter than this are repeated for their timing.
pub const MIN_TIMING_SECONDS: f64 = 0.3;

fn taylor_green_typed<T: Real>(cfg: &Config, nu: Option<f64>) -> Result<Measurement, String> {
    let start = Instant::now();
    let n = cfg.n;
    let u0 = cfg.scaling.velocity(n);
    let nu = nu.unwrap_or(u0 * n as f64 / TG_REYNOLDS);
    let tau = nu / CS2 + 0.5;
    let mut fluid = Fluid::<T>::new(n, n, operator::<T>(cfg.operator, tau), &Sides::periodic(), None, None);
    // The storage `lbdem run` gives a scene of this fluid (`CheckedScene::zero_centred_storage`):
    // zero-centred in f32.
    if T::NAME == "f32" {
        fluid.zero_centre()?;
    }
    initialise_taylor_green(&mut fluid, n, u0, tau);
    let k = 2.0 * PI / n as f64;
    let steps = (1.0 / (2.0 * nu * k * k)).round() as u64;
    let t0 = Instant::now();
    for _ in 0..steps {
        fluid.step().map_err(|e| e.to_string())?;
    }
    let step_seconds = t0.elapsed().as_secs_f64();
    Ok(Measurement {
        error: vortex_error(n, u0, nu, steps, |i, j| fluid.velocity(i, j)),
        dx: 1.0 / n as f64,
        u_lattice: u0,
        mach: u0 / CS2.sqrt(),
        tau,
        nodes: n * n,
        steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        step_seconds,
        memory_bytes: population_bytes::<T>(n, n),
        mlups: (n * n) as f64 * steps as f64 / step_seconds.max(1e-9) / 1e6,
        timed_runs: 1,
        stabiliser: kbc_stabiliser_range(&fluid),
    })
}

/// The relative L2 error of the velocity `u(i, j)` (lattice units) of an `n × n` vortex of
/// amplitude `u0` against the exact decay after `steps` steps at viscosity `nu`.
fn vortex_error(n: usize, u0: f64, nu: f64, steps: u64, u: impl Fn(usize, usize) -> [f64; 2]) -> f64 {
    let k = 2.0 * PI / n as f64;
    let d = (-2.0 * nu * k * k * steps as f64).exp();
    let mut num = Vec::with_capacity(2 * n * n);
    let mut ex = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            num.extend(u(i, j));
            ex.extend([-u0 * (k * x).cos() * (k * y).sin() * d, u0 * (k * x).sin() * (k * y).cos() * d]);
        }
    }
    relative_l2(&num, &ex)
}

/// The Taylor–Green run of `cfg` (its precision aside) with populations stored in 16 bits and
/// collided in f32 ([`solver::fluid::half_storage`]): its error against the exact decay.
pub fn taylor_green_f16(cfg: &Config, nu: f64) -> Result<f64, String> {
    let n = cfg.n;
    let u0 = cfg.scaling.velocity(n);
    let tau = nu / CS2 + 0.5;
    let k = 2.0 * PI / n as f64;
    let steps = (1.0 / (2.0 * nu * k * k)).round() as u64;
    let field = InitialField::TaylorGreen { amplitude: u0 };
    let op = operator::<f32>(cfg.operator, tau);
    let init = |i: usize, j: usize| field.populations(i, j, n, n, tau, u0);
    let state = crate::bench::half::half_run(n, n, op, init, steps as usize)
        .map_err(|(step, y)| format!("the 16-bit run diverged in row {y} at step {step}"))?;
    Ok(vortex_error(n, u0, nu, steps, |i, j| state.velocity(i, j)))
}

/// The range of KBC's stabiliser γ over the nodes, on the populations each node's next collision
/// sees (pulled across the periodic sides); `None` for the other operators.
fn kbc_stabiliser_range<T: Real>(fluid: &Fluid<T>) -> Option<[f64; 2]> {
    let CollisionOperator::Kbc(op) = fluid.operator() else { return None };
    let (nx, ny) = (fluid.layout().nx() as i32, fluid.layout().ny() as i32);
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for j in 0..ny {
        for i in 0..nx {
            let mut f = [T::ZERO; Q];
            for (q, fq) in f.iter_mut().enumerate() {
                let (x, y) = ((i - E[q][0]).rem_euclid(nx), (j - E[q][1]).rem_euclid(ny));
                *fq = fluid.node_populations(x as usize, y as usize)[q];
            }
            let g = op.stabiliser(&f, T::ZERO, T::ZERO, false).to_f64();
            range = [range[0].min(g), range[1].max(g)];
        }
    }
    Some(range)
}

/// The exact vortex at t = 0 with its Chapman–Enskog non-equilibrium part (post-collision
/// populations): the scene's `taylor_green` initial field, as the `taylor-green` case starts it.
fn initialise_taylor_green<T: Real>(fluid: &mut Fluid<T>, n: usize, u0: f64, tau: f64) {
    let field = InitialField::TaylorGreen { amplitude: u0 };
    fluid.initialise_populations(|i, j| field.populations(i, j, n, n, tau, u0));
}

// ---------------------------------------------------------------------------------------------
// Cylinder

/// The wall treatments of the cylinder family.
pub const CYLINDER_WALLS: [&str; 4] = ["staircase", "bfl-linear", "bfl-quadratic", "psm"];

fn treatment(wall: &str) -> Treatment {
    match wall {
        "staircase" => Treatment::Staircase,
        "bfl-quadratic" => Treatment::BflQuadratic,
        "psm" => Treatment::Psm,
        _ => Treatment::BflLinear,
    }
}

fn cylinder_operator(name: &str) -> Operator {
    match name {
        "bgk" => Operator::Bgk,
        "mrt" => Operator::Mrt,
        "kbc" => Operator::Kbc,
        _ => Operator::Trt,
    }
}

/// The Schäfer–Turek 2D-1 benchmark with the lattice velocity of `scaling` at its `n`
/// (`cylinder_setup::Scale` takes u = u_ref · min(n_ref/N, 1)).
fn cylinder_benchmark(scaling: MachScaling) -> Benchmark {
    match scaling {
        MachScaling::Acoustic { u } => Benchmark { u_lattice_ref: u, n_ref: 1 << 20, ..ST_2D1 },
        MachScaling::Diffusive { u_ref, n_ref } => Benchmark { u_lattice_ref: u_ref, n_ref, ..ST_2D1 },
    }
}

/// A finished cylinder run: the measurement, the physical time it took to become steady (for
/// its f32 twin) and its final state (to start the next finer resolution from).
pub struct CylinderRun {
    pub measurement: Measurement,
    pub physical_time: f64,
    pub snapshot: Option<Snapshot>,
}

/// Schäfer–Turek 2D-1 at `cfg.n` cells per diameter until steady (f64: relative spread of C_D
/// over the last 10 % below 1e-6; f32: for `f32_time` s of physical time, as its f64 twin
/// took); error |C_D − C_D,ref|/C_D,ref. `initial` is a coarser run's final state (grid
/// sequencing, as `cylinder-2d1` does).
pub fn cylinder(cfg: &Config, f32_time: Option<f64>, initial: Option<&Snapshot>) -> Result<CylinderRun, String> {
    let start = Instant::now();
    let bench = cylinder_benchmark(cfg.scaling);
    let precision = if cfg.precision == "f32" { Precision::F32 } else { Precision::F64 };
    let spec = RunSpec::new(cfg.n, treatment(cfg.wall), cylinder_operator(cfg.operator), precision);
    let stop = match (precision, f32_time) {
        (Precision::F32, Some(t)) => Stop::Time { time: t, damping: true },
        _ => Stop::Steady { tol: STEADY_TOL, min_time: bench.ramp + 2.0, max_time: 60.0, damping: true },
    };
    let out = cylinder_setup::run(&bench, spec, stop, &[], initial, &|_| {}).map_err(|e| e.to_string())?;
    let r = &out.record;
    let s = r.scale;
    let bytes = match precision {
        Precision::F32 => population_bytes::<f32>(s.nx, s.ny),
        Precision::F64 => population_bytes::<f64>(s.nx, s.ny),
    };
    Ok(CylinderRun {
        measurement: Measurement {
            error: ((r.cd - CD_REF) / CD_REF).abs(),
            dx: 1.0 / cfg.n as f64,
            u_lattice: s.u_max,
            mach: s.mach,
            tau: s.tau,
            nodes: s.nodes(),
            steps: r.steps,
            wall_seconds: start.elapsed().as_secs_f64(),
            step_seconds: out.step_seconds,
            memory_bytes: bytes,
            mlups: r.mlups,
            timed_runs: 1,
            stabiliser: None,
        },
        physical_time: r.physical_time,
        snapshot: out.snapshot,
    })
}
