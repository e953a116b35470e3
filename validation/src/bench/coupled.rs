//! The coupled scenes against the bare kernel at their own size: the implemented paper's
//! settling scene (652 × 32 nodes with its walls, 30 × 650 fluid nodes, one disc, PSM, 8 DEM
//! sub-steps per fluid step) and its drafting–kissing–tumbling scene (100 × 1000 fluid nodes,
//! two discs, 20 DEM sub-steps), each stepped by `Simulation::step` as `lbdem run` steps it,
//! against `stream_collide` alone on the same number of interior nodes (BGK on both sides, as
//! the two scenes use), interleaved round by round on each pool. And the cost of 100 discs in
//! the DKT domain on top of its bare step, part by part ([`super::coupling_cost`]).

use super::coupling_cost::{coupling_cost, PartCost};
use super::probe::{median, round_robin, BareKernelProbe, Probe, SceneProbe};
use super::BenchError;
use crate::cases::dkt::{dkt_scene, pair_centres, OFFSET, SEPARATION};
use crate::cases::settling::{paper_setup, PAPER_TAUS};
use rayon::ThreadPool;
use serde::Serialize;
use solver::scene::Scene;

/// The scenes timed, with the lower bound on scene MLUPS / bare kernel MLUPS.
pub const SCENES: [(&str, f64); 2] = [("settling-paper", 0.7), ("dkt-paper", 0.8)];

/// Discs of the coupling-cost row and the bound on their cost over the bare step.
pub const COST_DISCS: usize = 100;
pub const COST_LIMIT: f64 = 1.0;

/// One coupled scene against the bare kernel on one pool.
#[derive(Clone, Debug, Serialize)]
pub struct CoupledScene {
    pub scene: String,
    /// Interior (fluid) nodes.
    pub nx: usize,
    pub ny: usize,
    pub discs: usize,
    pub dem_substeps: usize,
    pub threads: usize,
    pub samples: usize,
    /// Medians (MLUPS over the interior nodes).
    pub bare_kernel_mlups: f64,
    pub scene_mlups: f64,
    /// scene / bare kernel of the fastest samples (interference only slows a sample down).
    pub scene_vs_bare: f64,
    /// The same from the medians.
    pub median_ratio: f64,
    pub cpu_share: f64,
    /// The lower bound on `scene_vs_bare`.
    pub limit: f64,
}

/// The scene `name` of [`SCENES`], long enough never to end inside the bench.
pub fn scene(name: &str) -> Scene {
    if name == "settling-paper" {
        paper_setup(PAPER_TAUS[0], 1, 1.0e3).scene()
    } else {
        dkt_scene(&pair_centres(SEPARATION, OFFSET), 1.0e3, 1)
    }
}

/// Times every scene of [`SCENES`] against the bare kernel on each pool (`rounds` rounds of
/// samples of about `target` s after one warm-up round).
pub fn measure(
    pools: &[(usize, &ThreadPool)],
    rounds: usize,
    target: f64,
    progress: &dyn Fn(&str),
) -> Result<Vec<CoupledScene>, BenchError> {
    let mut out = Vec::new();
    for (name, limit) in SCENES {
        let spec = scene(name);
        let [nx, ny] = spec.lattice.nodes;
        let tau = spec.fluid.tau.ok_or_else(|| BenchError::Scene(format!("{name}: the scene gives no τ")))?;
        let dem_substeps = spec.dem.as_ref().map(|d| (spec.lattice.dt / d.dt).round() as usize).unwrap_or(0);
        for &(threads, pool) in pools {
            progress(&format!(
                "coupled scene {name} ({nx} × {ny} fluid nodes) against the bare kernel, {threads} thread(s)"
            ));
            let mut bare = BareKernelProbe::<f64>::rectangle(nx, ny, tau, false, pool, target);
            let mut coupled = SceneProbe::<f64>::from_scene(&spec, pool, target)?;
            if coupled.simulation().particles.is_none() {
                return Err(BenchError::Scene(format!("{name}: assembled without its discs")));
            }
            let mut probes: Vec<&mut dyn Probe> = vec![&mut bare, &mut coupled];
            let v = round_robin(&mut probes, 1, rounds)?;
            let m: Vec<f64> = v.iter().map(|x| median(&x.values)).collect();
            let b: Vec<f64> = v.iter().map(|x| x.values.iter().copied().fold(0.0, f64::max)).collect();
            let share: Vec<f64> = v.iter().flat_map(|x| x.cpu_share.iter().copied()).collect();
            out.push(CoupledScene {
                scene: name.into(),
                nx,
                ny,
                discs: spec.particles.len(),
                dem_substeps,
                threads,
                samples: v[0].values.len(),
                bare_kernel_mlups: m[0],
                scene_mlups: m[1],
                scene_vs_bare: b[1] / b[0],
                median_ratio: m[1] / m[0],
                cpu_share: median(&share),
                limit,
            });
        }
    }
    Ok(out)
}

/// [`COST_DISCS`] discs in the DKT domain (100 × 1000 nodes), part by part, on `pool`.
pub fn disc_cost(pool: &ThreadPool, steps: usize) -> Result<PartCost, BenchError> {
    pool.install(|| coupling_cost(100, 1000, COST_DISCS, steps))
}
