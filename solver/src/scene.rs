//! Scene files: a complete, serde-described run, and the one place where bad input is
//! rejected. Every error names the field and the allowed range; nothing is run or written
//! before a scene has been checked.
//!
//! Coordinates are SI metres with the origin at the lower-left corner of the domain, which
//! spans [0, nx Δx] × [0, ny Δx]; the walls of the domain sides sit on its edges (halfway
//! bounce-back), node (i, j) has its centre at ((i + ½) Δx, (j + ½) Δx).

pub use crate::coupling::options::{BounceBackInterpolation, CouplingMethod, CouplingSpec, SolidCollision, Weighting};
pub use crate::grid_sequencing::InitialState;
pub use crate::initial_field::InitialField;
use crate::lattice::CS2;
pub use crate::steady::SteadySpec;
pub use crate::time_profile::TimeProfile;
use crate::units::{tau_from_viscosity, viscosity_from_tau, UnitSystem};
use serde::{Deserialize, Serialize};

mod check;
mod defaults;
mod json;
mod memory;
mod moving_window;
mod particles;
mod storage;
use check::{check, finite2, non_negative, positive};
pub use json::MAX_SCENE_BYTES;
pub use memory::Memory;
pub use moving_window::MovingWindowSpec;

/// Lattice Mach number above which a scene is refused.
pub const MACH_LIMIT: f64 = 0.3;
/// Lattice Mach number above which a scene is run with a warning.
pub const MACH_WARNING: f64 = 0.1;

/// Largest grid Reynolds number u/ν = 3u/(τ − ½) (lattice units) at which each operator stayed
/// stable in `lbdem study stability` at default fidelity (stable: no divergence and, on the
/// shear layer, kinetic energy never above its start over 20 convective times; the limit in
/// τ − ½ bisected): the smallest over the double shear layer (64², κ = 80) and the cylinder
/// channel (10 cells per diameter) at u = 0.05 and 0.1. The maps' stable boundary runs along
/// τ − ½ ∝ u, i.e. a fixed u/ν; a scene above it is run with a warning.
/// - BGK: 78, the cylinder at u = 0.05 (τ − ½ = 1.91e-3; shear layer 150 and 181).
/// - TRT and MRT with the rates a scene gets when it pins none ([`crate::fluid::default_magic`]):
///   TRT has BGK's rates below τ = 0.933, so BGK's limits; MRT, like KBC, below.
/// - KBC and MRT with the default rates stayed stable at the smallest τ − ½ searched, 1e-5, on
///   both tests at u = 0.05 and 0.1: their entry 3 · 0.05 / 1e-5 is a lower bound.
/// - TRT and MRT with Λ, or MRT with s_q, given: the Λ = 3/16 maps (the cases' value), the
///   cylinder, TRT at u = 0.05 (τ − ½ = 1.33e-2), MRT at u = 0.1 (3.16e-2); other values are
///   not mapped.
pub const STABLE_GRID_REYNOLDS: [(&str, f64); 6] = [
    ("bgk", 78.0),
    ("trt", 78.0),
    ("mrt", 15_000.0),
    ("kbc", 15_000.0),
    ("trt with Λ given", 11.0),
    ("mrt with Λ or s_q given", 9.5),
];

/// Below this many cells per radius a settling disc's terminal velocity was more than 10 % off
/// Faxén's in the stability study (12.5 % at 3 cells, 28 % at 2; 7 % at 4).
pub const ACCURATE_RADIUS_CELLS: f64 = 4.0;
/// The smallest disc radius (lattice spacings) the momentum-exchange coupling accepts.
pub const ME_MIN_RADIUS_CELLS: f64 = 2.0;

/// Most DEM sub-steps per fluid step. Beyond this the DEM, not the fluid, sets the cost of a
/// step (10⁴ sub-steps of one disc take longer than a 256² fluid step), and a value far above
/// it is almost always a Δt_DEM typed in the wrong unit; a run with 10⁹ would not finish.
pub const MAX_DEM_SUBSTEPS: usize = 10_000;

/// Most ParaView snapshots a scene may ask for (`output.vtk_every`): each is a file of
/// 32 bytes per node, and beyond it a run is mostly writing.
pub const MAX_SNAPSHOTS: u64 = 10_000;

/// Most fluid steps a scene may ask for: 10⁹ steps of a 64² lattice at 50 MLUPS take a day,
/// and a count beyond it is almost always a duration or Δt in the wrong unit.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// A scene that could not be accepted: which field, and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// Dotted path of the offending field, e.g. `fluid.tau` (empty for malformed JSON).
    pub field: String,
    pub message: String,
}

impl SceneError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "scene field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// Grid and steps.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Interior nodes [nx, ny].
    pub nodes: [usize; 2],
    /// Lattice spacing Δx (m).
    pub dx: f64,
    /// Fluid time step Δt (s).
    pub dt: f64,
}

/// The fluid: density, and either the viscosity or the relaxation time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Density ρ_f (kg/m³).
    pub density: f64,
    /// Kinematic viscosity ν (m²/s); give this or `tau`.
    #[serde(default)]
    pub viscosity: Option<f64>,
    /// Relaxation time τ (lattice); give this or `viscosity`.
    #[serde(default)]
    pub tau: Option<f64>,
}

fn default_s_e() -> f64 {
    1.64
}
fn default_s_eps() -> f64 {
    1.54
}

/// The collision operator and its free parameters.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(tag = "operator", rename_all = "lowercase", deny_unknown_fields)]
pub enum CollisionSpec {
    #[default]
    Bgk,
    Trt {
        /// Magic parameter Λ (3/16 exact walls for Poiseuille, 1/4 stability); when absent,
        /// [`crate::fluid::default_magic`]: 3/16 with τ⁻ − ½ capped at τ − ½ (BGK's rates below
        /// τ = 0.933).
        #[serde(default)]
        magic: Option<f64>,
    },
    Mrt {
        /// Energy rate s_e, in (0, 2).
        #[serde(default = "default_s_e")]
        s_e: f64,
        /// Energy-square rate s_ε, in (0, 2).
        #[serde(default = "default_s_eps")]
        s_eps: f64,
        /// Energy-flux rate s_q, in (0, 2); from `magic` when absent.
        #[serde(default)]
        s_q: Option<f64>,
        /// Λ for s_q as in TRT; when absent too, [`crate::fluid::default_magic`]: 3/16 with
        /// τ_q − ½ capped at 4 (τ − ½).
        #[serde(default)]
        magic: Option<f64>,
    },
    /// Entropic KBC (Karlin, Bösch & Chikatamarla 2014): no free parameter, the stabiliser is
    /// chosen per node.
    Kbc,
}

/// Floating-point precision of the populations.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    F32,
    #[default]
    F64,
}

/// One side of the domain.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum BoundarySpec {
    Periodic,
    Wall,
    /// A wall sliding with `velocity` (m/s).
    MovingWall {
        velocity: [f64; 2],
    },
    /// A velocity inlet: `velocity` (m/s) uniform, or `peak` (m/s) of a parabolic normal profile.
    Velocity {
        #[serde(default)]
        velocity: Option<[f64; 2]>,
        #[serde(default)]
        peak: Option<f64>,
        /// Seconds over which the inflow ramps up smoothly from zero (0: no ramp).
        #[serde(default)]
        ramp: f64,
        /// The inflow's amplitude in time (`ramp`, `sin` or `table`); instead of `ramp`.
        #[serde(default)]
        profile: Option<TimeProfile>,
    },
    /// A pressure outlet at density `density` (kg/m³).
    Pressure {
        density: f64,
    },
    /// An outflow whose mean density along the side is `density` (kg/m³) while the pressure
    /// varies along it (zero normal gradient of its deviation; close to FEM's do-nothing).
    Outflow {
        density: f64,
    },
}

/// The four sides.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundariesSpec {
    pub west: BoundarySpec,
    pub east: BoundarySpec,
    pub south: BoundarySpec,
    pub north: BoundarySpec,
}

/// How a fixed obstacle's wall is represented on the lattice.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WallTreatment {
    /// Nodes whose centres lie inside are solid; halfway bounce-back.
    #[default]
    Staircase,
    /// Bouzidi–Firdaouss–Lallemand interpolated bounce-back, linear.
    InterpolatedLinear,
    /// Bouzidi–Firdaouss–Lallemand interpolated bounce-back, quadratic.
    InterpolatedQuadratic,
    /// Partially saturated cells with the exact solid fraction.
    Psm,
}

/// A fixed obstacle (SI metres).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    Circle {
        center: [f64; 2],
        radius: f64,
        #[serde(default)]
        treatment: WallTreatment,
    },
    Rectangle {
        min: [f64; 2],
        max: [f64; 2],
    },
}

/// A rigid disc (SI).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Centre (m).
    pub center: [f64; 2],
    /// Radius (m).
    pub radius: f64,
    /// Density ρ_s (kg/m³).
    pub density: f64,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 2],
    /// Initial angular velocity (rad/s, counter-clockwise).
    #[serde(default)]
    pub angular_velocity: f64,
    /// A fixed disc never moves (an obstacle that still feels forces).
    #[serde(default)]
    pub fixed: bool,
}

fn default_thickness() -> f64 {
    1.0
}

/// DEM parameters (SI). Stiffness in N/m and damping in N·s/m apply to discs of out-of-plane
/// `thickness` (m); the default 1 m makes them per unit depth, like the 2D fluid forces.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// DEM time step (s); the fluid step must be an integer multiple of it (within 1e-6).
    pub dt: f64,
    pub normal_stiffness: f64,
    #[serde(default)]
    pub tangential_stiffness: f64,
    #[serde(default)]
    pub normal_damping: f64,
    #[serde(default)]
    pub tangential_damping: f64,
    #[serde(default)]
    pub friction: f64,
    #[serde(default = "default_thickness")]
    pub thickness: f64,
    /// The paper's Eq. 12 global damping c (N·s/m per thickness), 0 by default.
    #[serde(default)]
    pub global_damping: f64,
}

/// What `lbdem run` records.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Sampling interval of the time series (s).
    pub every: f64,
    /// Points (m) where density and velocity are recorded.
    #[serde(default)]
    pub probes: Vec<[f64; 2]>,
    /// Write the final fields as a VTK image-data file.
    #[serde(default = "default_true")]
    pub vtk: bool,
    /// Interval (s) of the ParaView time series (fluid `.vti` and discs `.vtp` snapshots in a
    /// `.pvd` collection); none when absent.
    #[serde(default)]
    pub vtk_every: Option<f64>,
    /// Encoding of the VTK files.
    #[serde(default)]
    pub vtk_format: VtkFormat,
    /// Write the final state (`state.bin`, 97 bytes per node) for a later scene's
    /// `initial_state`.
    #[serde(default)]
    pub state: bool,
    /// Interval (s of simulated time, rounded to a whole number of fluid steps, at least one)
    /// between checkpoints `lbdem run` writes (one file, replaced each time), from which
    /// `lbdem run --resume` continues; none when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every: Option<f64>,
}

/// How VTK files are written.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VtkFormat {
    /// Raw appended binary (ParaView's XML format with a UInt64 byte count per array).
    #[default]
    Binary,
    /// Text, for reading by eye.
    Ascii,
}

fn default_true() -> bool {
    true
}

/// A complete run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: String,
    pub lattice: LatticeSpec,
    /// Simulated time (s).
    pub duration: f64,
    pub fluid: FluidSpec,
    #[serde(default)]
    pub collision: CollisionSpec,
    #[serde(default)]
    pub precision: Precision,
    /// Uniform body-force acceleration a on the fluid (m/s²); none when absent. It stands for a
    /// driving pressure gradient −∇p₀ = ρ_f a: discs feel ρ_f V a (their share of it), not a
    /// weight; gravity acting on the fluid as well is written as `body_force` = `gravity`.
    #[serde(default)]
    pub body_force: Option<[f64; 2]>,
    /// The body force's amplitude in time: `body_force` × factor(t) (`ramp`, `sin`, `table`).
    #[serde(default)]
    pub body_force_profile: Option<TimeProfile>,
    /// Initial fluid velocity (m/s).
    #[serde(default)]
    pub initial_velocity: [f64; 2],
    /// A named analytical initial field instead of the uniform `initial_velocity`.
    #[serde(default)]
    pub initial_field: Option<InitialField>,
    /// Start from the final state of an earlier run (grid sequencing onto this lattice).
    #[serde(default)]
    pub initial_state: Option<InitialState>,
    /// Selective frequency damping towards a steady state, and the rule that ends the run
    /// there.
    #[serde(default)]
    pub steady: Option<SteadySpec>,
    pub boundaries: BoundariesSpec,
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    #[serde(default)]
    pub dem: Option<DemSpec>,
    #[serde(default)]
    pub coupling: CouplingSpec,
    /// Gravity on the particles (m/s²), buoyancy-reduced: (ρ_s − ρ_f) V g (the fluid's
    /// hydrostatic gradient is implied, not simulated, unless `body_force` = `gravity`).
    #[serde(default)]
    pub gravity: [f64; 2],
    /// The characteristic velocity (m/s) of the Reynolds number (e.g. a settling velocity, or a
    /// channel's mean inflow); the Mach number is taken from the largest of it and the
    /// boundaries' speeds. Without it both come from the fastest boundary.
    #[serde(default)]
    pub velocity_scale: Option<f64>,
    /// A characteristic length (m) for the Reynolds number; the domain height by default.
    #[serde(default)]
    pub length_scale: Option<f64>,
    /// The box travels with a falling disc (absent: a fixed box).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving_window: Option<MovingWindowSpec>,
    pub output: OutputSpec,
}

/// What a user must see before a run, derived from a valid scene.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Derived {
    pub tau: f64,
    /// Kinematic viscosity (m²/s).
    pub viscosity: f64,
    /// Lattice viscosity.
    pub viscosity_lattice: f64,
    /// Characteristic velocity (m/s) and its lattice value.
    pub velocity_scale: f64,
    pub velocity_lattice: f64,
    pub mach: f64,
    pub reynolds: f64,
    /// Fluid steps to run.
    pub steps: u64,
    /// DEM sub-steps per fluid step (1 without particles).
    pub dem_substeps: usize,
    /// Bytes the run allocates (the total of `memory`).
    pub memory_bytes: f64,
    /// The same by buffer: populations, masks, obstacle nodes, links, PSM map, DEM.
    pub memory: Memory,
    /// Estimated wall time of the run (s), at [`ESTIMATE_NODE_UPDATES_PER_SECOND`] and
    /// [`ESTIMATE_DISC_UPDATES_PER_SECOND`].
    pub wall_seconds_estimate: f64,
}

/// A scene that passed every check, with its derived numbers and any warnings. Only
/// [`Scene::check`] makes one (the fields are private), so a simulation built from it never
/// meets a value the checker did not accept.
#[derive(Clone, Debug)]
pub struct CheckedScene {
    scene: Scene,
    derived: Derived,
    warnings: Vec<String>,
}

impl CheckedScene {
    /// The scene as checked.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The numbers derived from it.
    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    /// What the user should hear before the run.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    pub fn units(&self) -> UnitSystem {
        self.scene.units()
    }
}

/// Lattice-node updates per second assumed by the wall-time estimate: a tenth of the fluid
/// step's measured 200 MLUPS (BGK, f64, 2048², 2 threads, `lbdem bench`), because small
/// lattices, boundary links, PSM coupling and observers run well below the kernel's peak.
pub const ESTIMATE_NODE_UPDATES_PER_SECOND: f64 = 2e7;
/// Disc updates per second (one DEM sub-step of one disc, contacts included) assumed by the
/// wall-time estimate.
pub const ESTIMATE_DISC_UPDATES_PER_SECOND: f64 = 1e7;
/// Estimated wall time (s) above which a scene is run with a warning.
pub const WALL_TIME_WARNING: f64 = 3600.0;

/// Limits of the machine a scene must fit.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Memory the run may use (bytes).
    pub memory_bytes: f64,
    /// Longest estimated wall time (s) a scene may ask for (see
    /// [`ESTIMATE_NODE_UPDATES_PER_SECOND`]); a week by default.
    pub wall_seconds: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { memory_bytes: 16.0 * (1u64 << 30) as f64, wall_seconds: 7.0 * 86_400.0 }
    }
}

const TOP_LEVEL: &[&str] = &[
    "name",
    "lattice",
    "duration",
    "fluid",
    "collision",
    "precision",
    "body_force",
    "body_force_profile",
    "initial_velocity",
    "initial_field",
    "initial_state",
    "steady",
    "boundaries",
    "obstacles",
    "particles",
    "dem",
    "coupling",
    "gravity",
    "velocity_scale",
    "length_scale",
    "moving_window",
    "output",
];

impl Scene {
    /// Parses a scene. Malformed JSON is reported with line and column; a value of the wrong
    /// type or an unknown field with the section it is in; a key given twice with its path; a
    /// text over [`MAX_SCENE_BYTES`] is refused unread.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        json::refuse_oversized_or_duplicated(text)?;
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            SceneError::new("", format!("the scene is not valid JSON at line {} column {}: {e}", e.line(), e.column()))
        })?;
        let obj = value.as_object().ok_or_else(|| SceneError::new("", "the scene must be a JSON object"))?;
        for key in obj.keys() {
            if !TOP_LEVEL.contains(&key.as_str()) {
                return Err(SceneError::new(key.clone(), format!("unknown field; allowed: {}", TOP_LEVEL.join(", "))));
            }
        }
        json::refuse_parameters_of_plain_variants(obj)?;
        // Each section on its own, so a type error names the section it is in.
        for key in obj.keys() {
            let section = serde_json::json!({ key.clone(): obj[key].clone() });
            if let Err(e) = serde_json::from_value::<SectionProbe>(section) {
                return Err(SceneError::new(key.clone(), e.to_string()));
            }
        }
        serde_json::from_value(value).map_err(|e| {
            let msg = e.to_string();
            let field = msg.strip_prefix("missing field `").and_then(|r| r.split('`').next()).unwrap_or("").to_string();
            SceneError::new(field, msg)
        })
    }

    /// The unit system of the scene.
    pub fn units(&self) -> UnitSystem {
        UnitSystem::new(self.lattice.dx, self.lattice.dt, self.fluid.density)
    }

    /// Checks every value, returning the derived numbers and warnings, or the first error.
    pub fn check(&self, limits: &Limits) -> Result<CheckedScene, SceneError> {
        check(self, limits)
    }
}

/// Every section optional: used to type-check one section at a time.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct SectionProbe {
    name: Option<String>,
    lattice: Option<LatticeSpec>,
    duration: Option<f64>,
    fluid: Option<FluidSpec>,
    collision: Option<CollisionSpec>,
    precision: Option<Precision>,
    body_force: Option<[f64; 2]>,
    body_force_profile: Option<TimeProfile>,
    initial_velocity: Option<[f64; 2]>,
    initial_field: Option<InitialField>,
    initial_state: Option<InitialState>,
    steady: Option<SteadySpec>,
    boundaries: Option<BoundariesSpec>,
    obstacles: Option<Vec<ObstacleSpec>>,
    particles: Option<Vec<ParticleSpec>>,
    dem: Option<DemSpec>,
    coupling: Option<CouplingSpec>,
    gravity: Option<[f64; 2]>,
    velocity_scale: Option<f64>,
    length_scale: Option<f64>,
    moving_window: Option<MovingWindowSpec>,
    output: Option<OutputSpec>,
}
