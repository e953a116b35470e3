//! The evolving state of a [`Simulation`](crate::simulation::Simulation) as plain data, for
//! checkpoint/restart: everything a later step or an output reads and the scene does not fix.
//! A run rebuilt from its scene and given this state continues bitwise as the run it was taken
//! from. The solver does no I/O: the file format lives in the validation crate.
//!
//! Left out on purpose are per-step scratch buffers that every step rebuilds before reading
//! (the PSM solid map and its raw loads, the contact search's sort order, whose result is
//! sorted, and the virtual-mass load buffer).

use crate::coupling::{HydrodynamicLoad, RefillStats};
use crate::particles::{Body, Contact, ExternalLoad, Removal, StepStats};

/// Why a state does not fit the simulation it is imported into.
#[derive(Clone, Debug, PartialEq)]
pub struct StateError {
    /// Which part of the state (e.g. `fluid.populations`).
    pub part: String,
    pub message: String,
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "checkpoint state `{}`: {}", self.part, self.message)
    }
}

impl std::error::Error for StateError {}

/// Fails with a [`StateError`] naming `part` unless `found == expected`.
pub(crate) fn same_len(part: &str, found: usize, expected: usize) -> Result<(), StateError> {
    if found == expected {
        Ok(())
    } else {
        Err(StateError { part: part.into(), message: format!("has {found} entries; this scene needs {expected}") })
    }
}

/// A whole run's state.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationState {
    pub fluid: FluidState,
    /// The discs and their coupling; `None` for a scene without particles.
    pub particles: Option<CouplingState>,
    /// Slot for the state of the selective-frequency-damping filter (the scene's `steady`):
    /// `None` while the run has no such filter.
    pub steady: Option<SteadyState>,
    /// The distance (m) the scene's `moving_window` has travelled down; `None` without one.
    pub window_travel: Option<f64>,
}

/// The fluid's state. Populations are stored as f64 whatever the run's precision (an f32
/// value converts to f64 and back exactly), in the run's stored form.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidState {
    /// Completed fluid steps.
    pub steps: u64,
    /// Bytes of one population in the run (4: f32, 8: f64).
    pub precision_bytes: u8,
    /// Whether the populations are held zero-centred, f_i − w_i, as the run stores them (an
    /// f32 value is exact in f64 that way, while f_i = (f_i − w_i) + w_i in f64 drops the low
    /// bits of a tiny f_i − w_i), or as f_i.
    pub zero_centred: bool,
    /// Post-collision populations, the buffer the next step streams from (whole buffer,
    /// halo included, in the solver's layout).
    pub populations: Vec<f64>,
    /// The buffer the last step streamed from (momentum exchange reads bounced populations
    /// there).
    pub last_source: Vec<f64>,
    /// The body force the last step used (lattice units), when the fluid is forced.
    pub force: Option<[f64; 2]>,
    /// The velocity inlets' amplitude factor of the last step.
    pub inflow_scale: f64,
}

/// The state of the selective-frequency-damping filter, filled in by that filter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SteadyState {
    /// Filtered fields (lattice units), in the filter's own order.
    pub fields: Vec<Vec<f64>>,
    /// Its counters (steps since the last stop-rule check, …).
    pub counters: Vec<u64>,
}

/// One disc's kinematic state (SI) and whether it has left the domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscState {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub angle: f64,
    pub angular_velocity: f64,
    pub removed: bool,
}

/// An active tangential spring: the accumulated tangential displacement (m) between body `a`
/// and disc `b`, carried to the next force evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub a: Body,
    pub b: usize,
    pub displacement: [f64; 2],
}

/// The DEM's state between two fluid steps.
#[derive(Clone, Debug, PartialEq)]
pub struct DemState {
    pub discs: Vec<DiscState>,
    /// Forces (N) and torques (N·m) of the last evaluation (velocity Verlet's first kick).
    pub forces: Vec<[f64; 2]>,
    pub torques: Vec<f64>,
    /// Whether `forces` belong to the current positions (false after a removal).
    pub forces_current: bool,
    /// Contact history, sorted by (a, b).
    pub springs: Vec<Spring>,
    /// The contacts of the last evaluation (energies, outputs).
    pub contacts: Vec<Contact>,
    pub removals: Vec<Removal>,
    /// DEM time (s) and completed DEM sub-steps.
    pub time: f64,
    pub steps: u64,
    pub last_stats: StepStats,
    /// Velocities and angular velocities at the start of the last fluid step's sub-steps (the
    /// virtual-mass lagged acceleration); empty before the first.
    pub advance_start: Vec<([f64; 2], f64)>,
}

/// A node inside a disc in the momentum-exchange map (lattice units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidNodeState {
    pub x: u32,
    pub y: u32,
    pub disc: u32,
    pub offset: [f64; 2],
}

/// The momentum-exchange coupling's state: the last step's disc nodes (refilling compares the
/// next map with it), loads and counters.
#[derive(Clone, Debug, PartialEq)]
pub struct ExchangeState {
    /// Length of the node-owner grid (0 before the first step, nx·ny after).
    pub grid_len: u64,
    pub nodes: Vec<SolidNodeState>,
    pub loads: Vec<HydrodynamicLoad>,
    pub links: u64,
    pub fallbacks: u64,
    pub refill: RefillStats,
    pub started: bool,
}

/// The discs' coupling to the fluid.
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingState {
    pub dem: DemState,
    /// Hydrodynamic loads (SI) of the last fluid step, one per disc.
    pub loads: Vec<ExternalLoad>,
    /// DEM bookkeeping of the last cycle.
    pub stats: StepStats,
    /// `Some` when the discs are coupled by momentum exchange.
    pub exchange: Option<ExchangeState>,
}
