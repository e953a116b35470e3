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
use solver::grid_sequencing::SavedState;
use solver::lattice::CS2;
use solver::scene::{CollisionSpec, Scene, WallTreatment};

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

mod measure;
mod scene;
mod signals;
pub use measure::*;
pub use scene::*;
pub use signals::*;
pub use solver::steady::tail_spread;

/// The final state of a run, for starting a finer one (grid sequencing).
pub type Snapshot = SavedState;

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

    /// The scene's wall treatment.
    pub fn wall(self) -> WallTreatment {
        match self {
            Treatment::Staircase => WallTreatment::Staircase,
            Treatment::BflLinear => WallTreatment::InterpolatedLinear,
            Treatment::BflQuadratic => WallTreatment::InterpolatedQuadratic,
            Treatment::Psm => WallTreatment::Psm,
        }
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

    /// The scene's collision section; MRT with Lallemand & Luo's (2000) stable rates for the
    /// non-hydrodynamic moments.
    pub fn collision(self) -> CollisionSpec {
        match self {
            Operator::Bgk => CollisionSpec::Bgk,
            Operator::Trt => CollisionSpec::Trt { magic: Some(MAGIC) },
            Operator::Mrt => CollisionSpec::Mrt { s_e: 1.64, s_eps: 1.54, s_q: None, magic: Some(MAGIC) },
            Operator::Kbc => CollisionSpec::Kbc,
            // The rates a scene gets when it pins none (the stability study's default rows).
            Operator::TrtDefault => CollisionSpec::Trt { magic: None },
            Operator::MrtDefault => CollisionSpec::Mrt { s_e: 1.64, s_eps: 1.54, s_q: None, magic: None },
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

    /// "bfl-linear-trt-f64-n20": the name of the run's scene and result folder.
    pub fn name(&self) -> String {
        format!("{}-{}-{}-n{}", self.treatment.name(), self.operator.name(), self.precision.name(), self.n)
    }
}

/// When a run stops.
#[derive(Clone, Copy, Debug, Serialize)]
pub enum Stop {
    /// When the relative spread (max − min)/|mean| of C_D over the last 10 % of the run falls
    /// below `tol`, not before `min_time` and at the latest at `max_time` (s).
    /// With `damping`, selective frequency damping (the scene's `steady`) speeds up the approach.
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
    /// The exact scene the run executed.
    pub scene: Scene,
}
