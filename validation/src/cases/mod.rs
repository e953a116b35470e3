//! The canonical cases. Each file holds one case: its configuration (with units and source),
//! the run, the checks with their tolerances and justification, and the series it records.

pub mod couette;
pub mod cylinder_2d1;
pub mod cylinder_2d2;
pub mod cylinder_setup;
pub mod dkt;
pub mod poiseuille;
pub mod sedimentation_bed;
pub mod settling;
pub mod support;
pub mod taylor_green;
pub mod womersley;

use crate::results::CaseResult;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How long and how finely a case runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fidelity {
    /// Seconds: what `cargo test --release` runs.
    Quick,
    /// The default of `lbdem validate`: minutes for the whole suite.
    Default,
    /// `lbdem validate --full`: the published resolutions and durations.
    Full,
}

impl Fidelity {
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Quick => "quick",
            Fidelity::Default => "default",
            Fidelity::Full => "full",
        }
    }
}

/// Why a case could not produce a result (a failed check is not an error: it is a result).
#[derive(Debug)]
pub enum CaseError {
    /// The fluid or the particles diverged; the message names the step and the place.
    Diverged(String),
    Io(std::io::Error),
    /// A reference file is missing or malformed.
    Reference(String),
    Other(String),
}

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CaseError::Diverged(m) => write!(f, "diverged: {m}"),
            CaseError::Io(e) => write!(f, "i/o error: {e}"),
            CaseError::Reference(m) => write!(f, "reference data: {m}"),
            CaseError::Other(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for CaseError {}

impl From<std::io::Error> for CaseError {
    fn from(e: std::io::Error) -> Self {
        CaseError::Io(e)
    }
}

impl From<solver::fluid::Divergence> for CaseError {
    fn from(e: solver::fluid::Divergence) -> Self {
        CaseError::Diverged(e.to_string())
    }
}

/// What a running case may use: where to put its charts, and a progress callback.
pub struct RunContext<'a> {
    /// `DIR/<case>/`: charts go here; `result.json` is written by the caller.
    pub case_dir: PathBuf,
    /// Called with a fraction in [0, 1] and a short message; never prints by itself.
    pub progress: &'a (dyn Fn(f64, &str) + Sync),
}

impl RunContext<'_> {
    /// A context that renders into `dir` and reports no progress (tests).
    pub fn silent(dir: &Path) -> RunContext<'static> {
        RunContext { case_dir: dir.to_path_buf(), progress: &|_, _| {} }
    }
}

/// A canonical case.
pub trait Case: Sync {
    /// The name used on the command line and as the result directory.
    fn name(&self) -> &'static str;
    /// One line for `lbdem list`.
    fn description(&self) -> &'static str;
    /// Runs the case and returns its result (checks evaluated, `passed` set).
    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError>;
}

/// Counts node updates and wall time over a case's runs, for MLUPS.
#[derive(Debug)]
pub struct Throughput {
    start: Instant,
    node_updates: f64,
    busy_seconds: f64,
}

impl Default for Throughput {
    fn default() -> Self {
        Self::new()
    }
}

impl Throughput {
    pub fn new() -> Self {
        Self { start: Instant::now(), node_updates: 0.0, busy_seconds: 0.0 }
    }

    /// Records `nodes × steps` updates that took `seconds`.
    pub fn add(&mut self, nodes: usize, steps: u64, seconds: f64) {
        self.node_updates += nodes as f64 * steps as f64;
        self.busy_seconds += seconds;
    }

    /// Million lattice updates per second of fluid stepping.
    pub fn mlups(&self) -> f64 {
        if self.busy_seconds > 0.0 {
            self.node_updates / self.busy_seconds / 1e6
        } else {
            0.0
        }
    }

    /// Wall seconds since the case started.
    pub fn wall_seconds(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// Every case, in the order `lbdem list` shows them.
pub fn all() -> Vec<Box<dyn Case>> {
    vec![
        Box::new(poiseuille::Poiseuille),
        Box::new(couette::Couette),
        Box::new(taylor_green::TaylorGreen),
        Box::new(womersley::Womersley),
        Box::new(cylinder_2d1::Cylinder2d1),
        Box::new(cylinder_2d2::Cylinder2d2),
        Box::new(settling::SettlingPaper),
        Box::new(settling::SettlingChannel4),
        Box::new(dkt::DktPaper),
        Box::new(sedimentation_bed::SedimentationBed),
    ]
}

/// The case called `name`.
pub fn find(name: &str) -> Option<Box<dyn Case>> {
    all().into_iter().find(|c| c.name() == name)
}
