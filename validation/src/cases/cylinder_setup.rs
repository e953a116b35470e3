//! The Schäfer–Turek channel with a cylinder (Schäfer & Turek 1996, `reference-data/published/schaefer_turek_1996.json`), shared by
//! `cylinder-2d1` and `cylinder-2d2`: geometry, lattice scaling, the three wall treatments, the
//! run loop and the measurements (forces, pressure probes, recirculation length, profiles).
//!
//! Geometry exactly as the benchmark: channel [0, 2.2] × [0, 0.41] m, cylinder of diameter 0.1
//! centred at (0.2, 0.2) (0.15 below it, 0.16 above). With N cells per diameter, Δx = 0.1/N, the
//! lattice is 22N × 4.1N nodes (N a multiple of 10), the halfway walls sit at y = 0 and y = 4.1N,
//! the inlet at x = 0 and the outlet at x = 22N; node (x, y) is centred at (x + ½, y + ½), the
//! cylinder at (2N, 2N) with radius N/2.
//!
//! Inflow: the parabolic profile 4U y (H − y)/H² by bounce-back of a moving boundary, multiplied
//! by the ramp sin²(π t / 2T_r) for t < T_r (smooth start, no acoustic ringing from a jump).
//! Outflow: anti-bounce-back at ρ = 1 (p = 0), velocity extrapolated to the boundary.
//!
//! Scaling: diffusive, U_lattice = U_ref · N_ref / N (never above U_ref), so τ is the same at
//! every resolution and the Mach-number error falls as N⁻², faster than the wall error.
//!
//! Wall treatments: staircase halfway bounce-back on the nodes whose centres lie inside the
//! disc; interpolated bounce-back (BFL, linear or quadratic) with the exact wall distance on
//! the same links, both with momentum-exchange forces; the partially saturated method with the
//! exact area fraction of the disc in each cell and zero solid velocity, force by the PSM sum.

use serde::Serialize;
use solver::coupling::{FixedDiscs, PsmParams};
use solver::fluid::curved::{bouzidi_links, cut_links, Interpolation};
use solver::fluid::momentum_exchange::SurfaceLinks;
use solver::fluid::obstacle::solid_mask;
use solver::fluid::probe;
use solver::fluid::{
    default_magic, Bgk, CollisionOperator, Divergence, Fluid, Kbc, Mrt, Shape, SideCondition, Sides, Trt,
    VelocityProfile, MRT_ODD_RATIO, TRT_ODD_RATIO,
};
use solver::lattice::{equilibrium, CS2, Q};
use solver::Real;
use std::f64::consts::PI;
use std::time::Instant;

/// Channel length (m).
pub const LENGTH: f64 = 2.2;
/// Channel height (m).
pub const HEIGHT: f64 = 0.41;
/// Cylinder diameter (m).
pub const DIAMETER: f64 = 0.1;
/// Cylinder centre (m).
pub const CENTRE: [f64; 2] = [0.2, 0.2];
/// Kinematic viscosity (m²/s); ρ = 1.
pub const VISCOSITY: f64 = 1e-3;
/// The pressure probes of Δp = p(front) − p(back) (m).
pub const FRONT: [f64; 2] = [0.15, 0.2];
pub const BACK: [f64; 2] = [0.25, 0.2];
/// TRT magic parameter: 3/16 puts halfway walls exactly halfway for Poiseuille flow.
pub const MAGIC: f64 = 3.0 / 16.0;

mod sfd;
mod signals;
mod snapshot;
pub use sfd::*;
pub use signals::*;
pub use snapshot::*;

/// One of the benchmark's flow cases.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Benchmark {
    pub name: &'static str,
    /// Peak inflow velocity U (m/s).
    pub u_max: f64,
    /// Peak lattice velocity at `n_ref` cells per diameter.
    pub u_lattice_ref: f64,
    pub n_ref: usize,
    /// Duration of the sin² inflow ramp (s).
    pub ramp: f64,
}

impl Benchmark {
    /// Mean inflow velocity Ū = 2U/3 (m/s).
    pub fn u_mean(&self) -> f64 {
        2.0 * self.u_max / 3.0
    }

    /// This benchmark with a ramp of `periods` acoustic quarter-wave periods of the channel at
    /// `n` cells per diameter, and at least `shortest` seconds: a start that does not ring costs
    /// less physical time on finer lattices, whose acoustic period shrinks as 1/N.
    pub fn with_ramp_periods(&self, n: usize, periods: f64, shortest: f64) -> Self {
        let s = Scale::new(self, n);
        Self { ramp: shortest.max(periods * s.acoustic_period()), ..*self }
    }

    /// Reynolds number Ū D / ν.
    pub fn reynolds(&self) -> f64 {
        self.u_mean() * DIAMETER / VISCOSITY
    }
}

/// Test case 2D-1: U = 0.3 m/s, Re = 20, steady.
pub const ST_2D1: Benchmark = Benchmark { name: "2D-1", u_max: 0.3, u_lattice_ref: 0.05, n_ref: 10, ramp: 2.0 };
/// Test case 2D-2: U = 1.5 m/s, Re = 100, periodic vortex shedding.
/// (`cylinder-2d2` sets the ramp per resolution, see [`Benchmark::with_ramp_periods`].)
pub const ST_2D2: Benchmark = Benchmark { name: "2D-2", u_max: 1.5, u_lattice_ref: 0.05, n_ref: 20, ramp: 4.0 };

/// Lattice scales of one resolution.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Scale {
    /// Cells per diameter.
    pub n: usize,
    pub nx: usize,
    pub ny: usize,
    /// Lattice spacing (m) and time step (s).
    pub dx: f64,
    pub dt: f64,
    /// Peak and mean inflow velocity (lattice units).
    pub u_max: f64,
    pub u_mean: f64,
    /// Lattice viscosity and relaxation time.
    pub nu: f64,
    pub tau: f64,
    /// Mach number of the peak inflow, U/c_s.
    pub mach: f64,
    /// Cylinder centre and radius (lattice units).
    pub centre: [f64; 2],
    pub radius: f64,
}

impl Scale {
    pub fn new(bench: &Benchmark, n: usize) -> Self {
        assert!(n >= 10 && n.is_multiple_of(10), "cells per diameter must be a multiple of 10 (4.1 N nodes across)");
        let dx = DIAMETER / n as f64;
        let u_max = bench.u_lattice_ref * (bench.n_ref as f64 / n as f64).min(1.0);
        let u_mean = 2.0 * u_max / 3.0;
        let nu = u_mean * n as f64 / bench.reynolds();
        Self {
            n,
            nx: 22 * n,
            ny: 41 * n / 10,
            dx,
            dt: dx * u_max / bench.u_max,
            u_max,
            u_mean,
            nu,
            tau: nu / CS2 + 0.5,
            mach: u_max / CS2.sqrt(),
            centre: [CENTRE[0] / dx, CENTRE[1] / dx],
            radius: 0.5 * n as f64,
        }
    }

    /// Period of the channel's acoustic quarter-wave mode between the velocity inlet and the
    /// pressure outlet, 4 n_x / c_s steps, in seconds.
    pub fn acoustic_period(&self) -> f64 {
        4.0 * self.nx as f64 / CS2.sqrt() * self.dt
    }

    /// A physical point (m) in lattice coordinates.
    pub fn lattice_point(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] / self.dx, p[1] / self.dx]
    }

    /// Physical velocity (m/s) per lattice velocity.
    pub fn velocity_factor(&self) -> f64 {
        self.dx / self.dt
    }

    /// Drag or lift coefficient 2F/(ρŪ²D) of a lattice force (ρ = 1).
    pub fn coefficient(&self, force: f64) -> f64 {
        2.0 * force / (self.u_mean * self.u_mean * self.n as f64)
    }

    pub fn nodes(&self) -> usize {
        self.nx * self.ny
    }

    pub fn shape(&self) -> Shape {
        Shape::Circle { center: self.centre, radius: self.radius }
    }
}

/// How the cylinder's wall is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Treatment {
    /// Halfway bounce-back on the staircase of nodes whose centres lie inside the disc.
    #[serde(rename = "staircase")]
    Staircase,
    /// Bouzidi–Firdaouss–Lallemand interpolated bounce-back, linear.
    #[serde(rename = "bfl-linear")]
    BflLinear,
    /// Bouzidi–Firdaouss–Lallemand interpolated bounce-back, quadratic.
    #[serde(rename = "bfl-quadratic")]
    BflQuadratic,
    /// Noble–Torczynski partially saturated cells with the exact solid fraction.
    #[serde(rename = "psm")]
    Psm,
}

impl Treatment {
    pub const ALL: [Treatment; 4] =
        [Treatment::Staircase, Treatment::BflLinear, Treatment::BflQuadratic, Treatment::Psm];

    pub fn name(self) -> &'static str {
        match self {
            Treatment::Staircase => "staircase",
            Treatment::BflLinear => "bfl-linear",
            Treatment::BflQuadratic => "bfl-quadratic",
            Treatment::Psm => "psm",
        }
    }

    /// Whether this is interpolated bounce-back (the treatment the benchmark checks use).
    pub fn interpolated(self) -> bool {
        matches!(self, Treatment::BflLinear | Treatment::BflQuadratic)
    }
}

/// Collision operator of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Operator {
    Bgk,
    Trt,
    Mrt,
    /// Entropic KBC (Karlin, Bösch & Chikatamarla 2014); no free parameter.
    Kbc,
    /// TRT and MRT with the rates a scene gets when it pins none ([`solver::fluid::default_magic`]);
    /// the stability study's maps only, the cases pin Λ = 3/16.
    TrtDefault,
    MrtDefault,
}

impl Operator {
    pub fn name(self) -> &'static str {
        match self {
            Operator::Bgk => "bgk",
            Operator::Trt => "trt",
            Operator::Mrt => "mrt",
            Operator::Kbc => "kbc",
            Operator::TrtDefault => "trt-default",
            Operator::MrtDefault => "mrt-default",
        }
    }

    fn build<T: Real>(self, tau: f64) -> CollisionOperator<T> {
        match self {
            Operator::Bgk => CollisionOperator::Bgk(Bgk::new(tau)),
            Operator::Trt => CollisionOperator::Trt(Trt::new(tau, MAGIC)),
            // Lallemand & Luo's (2000) stable rates for the non-hydrodynamic moments.
            Operator::Mrt => CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, MAGIC))),
            Operator::Kbc => CollisionOperator::Kbc(Kbc::new(tau)),
            Operator::TrtDefault => CollisionOperator::Trt(Trt::new(tau, default_magic(tau, TRT_ODD_RATIO))),
            Operator::MrtDefault => CollisionOperator::Mrt(Mrt::new(
                tau,
                1.64,
                1.54,
                Mrt::<f64>::s_q_from_magic(tau, default_magic(tau, MRT_ODD_RATIO)),
            )),
        }
    }
}

/// Floating-point type of the populations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// One run of the matrix.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RunSpec {
    pub n: usize,
    pub treatment: Treatment,
    pub operator: Operator,
    pub precision: Precision,
}

impl RunSpec {
    pub fn new(n: usize, treatment: Treatment, operator: Operator, precision: Precision) -> Self {
        Self { n, treatment, operator, precision }
    }

    /// "bfl-linear trt f64 N=20".
    pub fn label(&self) -> String {
        format!("{} {} {} N={}", self.treatment.name(), self.operator.name(), self.precision.name(), self.n)
    }
}

/// When a run stops.
#[derive(Clone, Copy, Debug, Serialize)]
pub enum Stop {
    /// When the relative spread (max − min)/|mean| of C_D over the last 10 % of the run falls
    /// below `tol`, not before `min_time` and at the latest at `max_time` (s).
    /// With `damping`, selective frequency damping ([`Sfd`]) speeds up the approach.
    Steady { tol: f64, min_time: f64, max_time: f64, damping: bool },
    /// After a fixed physical time (s), with or without selective frequency damping.
    Time { time: f64, damping: bool },
}

/// A velocity profile u(y) along a vertical line x = const (m, m/s).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Profile {
    pub x: f64,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
}

/// What one run measured. Coefficients are dimensionless, times in s, Δp in Pa (ρ = 1).
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    pub treatment: Treatment,
    pub operator: Operator,
    pub precision: Precision,
    pub scale: Scale,
    pub steps: u64,
    pub physical_time: f64,
    pub wall_seconds: f64,
    pub mlups: f64,
    /// Final drag and lift coefficients.
    pub cd: f64,
    pub cl: f64,
    /// p(0.15, 0.2) − p(0.25, 0.2) at the end (Pa).
    pub dp: f64,
    /// Recirculation length behind the cylinder at the end (m), `None` if u(x, 0.2) never
    /// turns positive.
    pub la: Option<f64>,
    /// (max − min)/|mean| of C_D over the last 10 % of the run.
    pub cd_spread_last_tenth: f64,
    /// Cut links of the wall (staircase/BFL) or covered cells (PSM).
    pub wall_elements: usize,
    /// Links that fell back to a lower-order rule (BFL only).
    pub fallbacks: usize,
    /// Cells per diameter of the run this one started from (grid sequencing), if any.
    pub initialised_from: Option<usize>,
    /// Mean lattice density of the fluid nodes next to the cylinder at the end.
    pub rho_wall: f64,
}

/// A finished run: its record, the force history and the profiles asked for.
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub record: RunRecord,
    /// Time (s) of each recorded sample, with C_D and C_L.
    pub t: Vec<f64>,
    pub cd: Vec<f64>,
    pub cl: Vec<f64>,
    pub profiles: Vec<Profile>,
    /// Node updates performed and the seconds spent stepping (for MLUPS).
    pub node_updates: f64,
    pub step_seconds: f64,
    /// The final state, to start a finer run from.
    pub snapshot: Option<Snapshot>,
}

/// The relative spread (max − min)/|mean| of the last `fraction` of `v`.
pub fn tail_spread(v: &[f64], fraction: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let start = ((1.0 - fraction) * v.len() as f64).floor() as usize;
    let tail = &v[start.min(v.len() - 1)..];
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &x in tail {
        lo = lo.min(x);
        hi = hi.max(x);
        sum += x;
    }
    (hi - lo) / (sum / tail.len() as f64).abs()
}

/// The wall of one treatment, as the run loop sees it.
enum Wall {
    Links(SurfaceLinks),
    Psm(FixedDiscs),
}

/// Runs one configuration. `lines` are the x positions (m) and y samples (m) of the velocity
/// profiles to record at the end; `progress` receives the fraction of the time budget done.
/// `initial`, when given, is the final state of a coarser run of the same configuration: the
/// run starts from it (grid sequencing) at full inflow instead of from rest with the ramp.
pub fn run(
    bench: &Benchmark,
    spec: RunSpec,
    stop: Stop,
    lines: &[(f64, Vec<f64>)],
    initial: Option<&Snapshot>,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, Divergence> {
    match spec.precision {
        Precision::F32 => run_typed::<f32>(bench, spec, stop, lines, initial, progress),
        Precision::F64 => run_typed::<f64>(bench, spec, stop, lines, initial, progress),
    }
}

/// The fluid and wall of a run, at rest.
fn build<T: Real>(bench: &Benchmark, spec: &RunSpec) -> (Fluid<T>, Wall, Vec<bool>, usize, usize) {
    let s = Scale::new(bench, spec.n);
    let op = spec.operator.build::<T>(s.tau);
    let sides = Sides {
        west: SideCondition::Velocity { profile: VelocityProfile::Parabolic { peak: s.u_max } },
        east: SideCondition::Pressure { density: 1.0 },
        south: SideCondition::Wall,
        north: SideCondition::Wall,
    };
    let shape = s.shape();
    let mask = solid_mask(s.nx, s.ny, std::slice::from_ref(&shape));
    match spec.treatment {
        Treatment::Staircase | Treatment::BflLinear | Treatment::BflQuadratic => {
            let cut = cut_links(s.nx, s.ny, &mask, std::slice::from_ref(&shape));
            let (fluid, fallbacks) = if spec.treatment == Treatment::Staircase {
                (Fluid::new(s.nx, s.ny, op, &sides, Some(mask.clone()), None), 0)
            } else {
                let scheme = if spec.treatment == Treatment::BflLinear {
                    Interpolation::Linear
                } else {
                    Interpolation::Quadratic
                };
                let layout = solver::fluid::Layout::new(s.nx, s.ny);
                let curved = bouzidi_links::<T>(&layout, &mask, &cut, scheme);
                let fallbacks = curved.fallbacks();
                (Fluid::with_links(s.nx, s.ny, op, &sides, Some(mask.clone()), None, curved.links), fallbacks)
            };
            let surface = SurfaceLinks::new(fluid.layout(), &cut);
            let count = surface.len();
            (fluid, Wall::Links(surface), mask, count, fallbacks)
        }
        Treatment::Psm => {
            let fluid = Fluid::new(s.nx, s.ny, op, &sides, None, None);
            // Noble–Torczynski weighting B(ε, τ) and the paper's solid collision SC1.
            let psm = FixedDiscs::new(&[(s.centre, s.radius)], PsmParams::default(), fluid.layout(), [false, false]);
            let count = psm.map().cells().len();
            (fluid, Wall::Psm(psm), mask, count, 0)
        }
    }
}

/// The force on the cylinder of a fluid at rest after `steps` steps (lattice units): zero to
/// round-off for every treatment (a test).
pub fn force_at_rest(spec: RunSpec, steps: u64) -> Result<[f64; 2], Divergence> {
    let (mut fluid, mut wall, _, _, _) = build::<f64>(&ST_2D1, &spec);
    fluid.set_inflow_scale(0.0);
    let mut f = [0.0; 2];
    for _ in 0..steps {
        f = step(&mut fluid, &mut wall, &mut None)?;
    }
    Ok(f)
}

fn step<T: Real>(fluid: &mut Fluid<T>, wall: &mut Wall, sfd: &mut Option<SfdState<T>>) -> Result<[f64; 2], Divergence> {
    match wall {
        Wall::Links(surface) => {
            match sfd {
                Some(d) => fluid.step_with(|_, dst, _, _| d.apply(dst))?,
                None => fluid.step()?,
            }
            Ok(surface.force(fluid.last_source()))
        }
        Wall::Psm(psm) => {
            fluid.step_with(|src, dst, layout, op| {
                psm.collide(src, dst, layout, op, None);
                if let Some(d) = sfd {
                    d.apply(dst);
                }
            })?;
            Ok(psm.loads()[0].force)
        }
    }
}

fn ramp(duration: f64, t: f64) -> f64 {
    if t >= duration {
        1.0
    } else {
        (0.5 * PI * t / duration).sin().powi(2)
    }
}

fn run_typed<T: Real>(
    bench: &Benchmark,
    spec: RunSpec,
    stop: Stop,
    lines: &[(f64, Vec<f64>)],
    initial: Option<&Snapshot>,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, Divergence> {
    let s = Scale::new(bench, spec.n);
    let (mut fluid, mut wall, mask, wall_elements, fallbacks) = build::<T>(bench, &spec);
    if let Some(snap) = initial {
        fluid.initialise_populations(|x, y| snap.populations_for(&s, x, y));
    }
    let ramped = initial.is_none();
    let ramp_time = bench.ramp;
    let max_time = match stop {
        Stop::Steady { max_time, .. } => max_time,
        Stop::Time { time, .. } => time,
    };
    let max_steps = (max_time / s.dt).ceil() as u64;
    let sfd_params = match stop {
        Stop::Steady { damping: true, .. } | Stop::Time { damping: true, .. } => Some(Sfd::for_channel(&s)),
        _ => None,
    };
    let mut sfd = sfd_params.map(|p| SfdState::new(p, fluid.populations()));
    let check_every = ((0.05 / s.dt).round() as u64).max(1);
    let progress_every = (max_steps / 200).max(1);
    let (mut t, mut cd, mut cl) = (Vec::new(), Vec::new(), Vec::new());
    let start = Instant::now();
    let mut steps = 0u64;
    while steps < max_steps {
        fluid.set_inflow_scale(if ramped { ramp(ramp_time, (steps + 1) as f64 * s.dt) } else { 1.0 });
        let f = step(&mut fluid, &mut wall, &mut sfd)?;
        steps += 1;
        t.push(steps as f64 * s.dt);
        cd.push(s.coefficient(f[0]));
        cl.push(s.coefficient(f[1]));
        if steps.is_multiple_of(progress_every) {
            progress(steps as f64 / max_steps as f64);
        }
        if let Stop::Steady { tol, min_time, .. } = stop {
            if steps.is_multiple_of(check_every) && steps as f64 * s.dt >= min_time && tail_spread(&cd, 0.1) < tol {
                break;
            }
        }
    }
    let step_seconds = start.elapsed().as_secs_f64();
    let is_fluid = |x: usize, y: usize| !mask[y * s.nx + x];
    let pressure = |p: [f64; 2]| probe::pressure(&fluid, s.lattice_point(p), is_fluid).unwrap_or(f64::NAN);
    let vf = s.velocity_factor();
    let dp = (pressure(FRONT) - pressure(BACK)) * vf * vf;
    let la = recirculation_length(&fluid, &s, &mask);
    let ring = cut_links(s.nx, s.ny, &mask, &[s.shape()]);
    let rho_wall =
        ring.iter().map(|c| fluid.density(c.receiver[0], c.receiver[1])).sum::<f64>() / ring.len().max(1) as f64;
    let profiles = lines
        .iter()
        .map(|(x, ys)| {
            let u = ys
                .iter()
                .map(|&y| {
                    probe::velocity(&fluid, s.lattice_point([*x, y]), is_fluid).map(|u| u[0] * vf).unwrap_or(f64::NAN)
                })
                .collect();
            Profile { x: *x, y: ys.clone(), u }
        })
        .collect();
    let record = RunRecord {
        treatment: spec.treatment,
        operator: spec.operator,
        precision: spec.precision,
        scale: s,
        steps,
        physical_time: steps as f64 * s.dt,
        wall_seconds: step_seconds,
        mlups: s.nodes() as f64 * steps as f64 / step_seconds.max(1e-9) / 1e6,
        cd: *cd.last().unwrap_or(&f64::NAN),
        cl: *cl.last().unwrap_or(&f64::NAN),
        dp,
        la,
        cd_spread_last_tenth: tail_spread(&cd, 0.1),
        wall_elements,
        fallbacks,
        initialised_from: initial.map(|i| i.scale.n),
        rho_wall,
    };
    let snapshot = Some(Snapshot::of(&fluid, s, mask));
    Ok(RunOutput { record, t, cd, cl, profiles, node_updates: s.nodes() as f64 * steps as f64, step_seconds, snapshot })
}

/// Distance (m) from the rear point (0.25, 0.2) to where u(x, 0.2) turns from negative to
/// positive, by linear interpolation between node columns (probes on the line y = 0.2).
fn recirculation_length<T: Real>(fluid: &Fluid<T>, s: &Scale, mask: &[bool]) -> Option<f64> {
    let is_fluid = |x: usize, y: usize| !mask[y * s.nx + x];
    let y = CENTRE[1] / s.dx;
    let rear = (CENTRE[0] + 0.5 * DIAMETER) / s.dx;
    let mut prev: Option<(f64, f64)> = None;
    for col in (rear.floor() as usize)..s.nx {
        let x = col as f64 + 0.5;
        if x <= rear {
            continue;
        }
        let u = probe::velocity(fluid, [x, y], is_fluid)?[0];
        match prev {
            None if u >= 0.0 => return None,
            Some((x0, u0)) if u0 < 0.0 && u >= 0.0 => {
                let xr = x0 + (x - x0) * (-u0) / (u - u0);
                return Some((xr - rear) * s.dx);
            }
            _ => {}
        }
        prev = Some((x, u));
    }
    None
}
