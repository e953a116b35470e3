//! What the coupling costs per fluid step, part by part (the fluid step, the solid map, the PSM
//! overlay, the DEM), for a given domain and number of discs of the drafting–kissing–tumbling
//! case (Table 3 of the implemented paper). It times the kernels one by one, so it assembles a
//! fluid, a PSM overlay and a DEM system itself, which only the bench and study modules may do:
//! the `dkt-paper` case calls it rather than building them.

use super::BenchError;
use crate::cases::dkt::{DIAMETER, DT, DX, RHO_S, TAU};
use crate::cases::settling::{G, RHO_F};
use serde::Serialize;
use std::time::Instant;

/// The cost of the coupling on a fluid step, per part, measured on this machine.
#[derive(Clone, Debug, Serialize)]
pub struct PartCost {
    pub discs: usize,
    pub nodes: usize,
    pub covered_cells: usize,
    /// Microseconds per fluid step: the bare fluid step, the solid-map update, the PSM
    /// overlay (run by the kernel's tasks on their rows: the step with it less the bare step
    /// of the same block), the DEM sub-steps (20 per fluid step).
    pub bare_us: f64,
    pub map_us: f64,
    pub overlay_us: f64,
    pub dem_us: f64,
    /// (map + overlay) per covered cell (ns).
    pub ns_per_covered_cell: f64,
    /// (map + overlay + DEM) / bare.
    pub overhead_fraction: f64,
}

/// Times `steps` fluid steps of an `nx × ny` channel bare and with `discs` discs of Table 3
/// (on a grid, moving down at 0.17 m/s, not touching): the best of three blocks each, every
/// block from the same start.
pub fn coupling_cost(nx: usize, ny: usize, discs: usize, steps: usize) -> Result<PartCost, BenchError> {
    use solver::coupling::{PartiallySaturatedCells, PsmParams, SolidDisc};
    use solver::fluid::{Bgk, CollisionOperator, Fluid, SideCondition, Sides};
    use solver::particles::{ContactParams, DemParams, DemSystem, Disc, ExternalLoad, Vector, Wall};
    let walls = Sides {
        west: SideCondition::Wall,
        east: SideCondition::Wall,
        south: SideCondition::Wall,
        north: SideCondition::Wall,
    };
    let mut fluid = Fluid::<f64>::new(nx, ny, CollisionOperator::Bgk(Bgk::new(TAU)), &walls, None, None);
    let r = 0.5 * DIAMETER / DX;
    let cols = (nx as f64 / 20.0).floor().max(1.0) as usize;
    let u = -0.17 * DT / DX;
    let solids: Vec<SolidDisc> = (0..discs)
        .map(|k| {
            let (i, j) = (k % cols, k / cols);
            let c = [10.0 + 20.0 * i as f64 + 0.3, ny as f64 - 40.0 - 40.0 * j as f64 + 0.7];
            SolidDisc { center: c, radius: r, velocity: [0.0, u], angular_velocity: 0.0 }
        })
        .collect();
    let contact = ContactParams::new(2.5e6, 1.0e6, 1.0, 0.0, 0.25).map_err(|e| BenchError::Scene(e.to_string()))?;
    let dem_discs: Vec<Disc> = solids
        .iter()
        .map(|s| Disc::new(Vector::new(s.center[0] * DX, s.center[1] * DX), 0.5 * DIAMETER, RHO_S))
        .collect::<Result<_, _>>()
        .map_err(|e| BenchError::Scene(e.to_string()))?;
    let dem_walls = Wall::rectangle(Vector::zeros(), Vector::new(nx as f64 * DX, ny as f64 * DX))
        .map_err(|e| BenchError::Scene(e.to_string()))?;
    let params = DemParams::new(contact).with_gravity(Vector::new(0.0, -G)).with_fluid_density(RHO_F);
    let mut dem =
        DemSystem::new(dem_discs, dem_walls.to_vec(), params).map_err(|e| BenchError::Scene(e.to_string()))?;
    let loads = vec![ExternalLoad::new(Vector::new(0.0, 1.6), 0.0); discs];
    let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [false, false]);
    let (mut bare, mut map, mut overlay, mut dem_t) = (f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let t0 = Instant::now();
        for _ in 0..steps {
            fluid.step().map_err(|e| BenchError::Diverged(e.to_string()))?;
        }
        bare = bare.min(t0.elapsed().as_secs_f64() / steps as f64);
        let (mut m, mut o) = (0.0, 0.0);
        // The discs move by u every step, as they would in a run: each map update recomputes
        // every disc's cells.
        let mut moving = solids.clone();
        for _ in 0..steps {
            for d in &mut moving {
                d.center[1] += u;
            }
            let t0 = Instant::now();
            psm.update_map(&moving, fluid.layout());
            let t1 = Instant::now();
            psm.step_fluid(&moving, &mut fluid).map_err(|e| BenchError::Diverged(e.to_string()))?;
            m += (t1 - t0).as_secs_f64();
            o += t1.elapsed().as_secs_f64();
        }
        map = map.min(m / steps as f64);
        overlay = overlay.min(o / steps as f64 - bare).max(0.0);
        if discs > 0 {
            let t0 = Instant::now();
            for _ in 0..steps {
                dem.advance(DT, 20, &loads).map_err(|e| BenchError::Diverged(e.to_string()))?;
            }
            dem_t = dem_t.min(t0.elapsed().as_secs_f64() / steps as f64);
        } else {
            dem_t = 0.0;
        }
    }
    let covered = psm.map().cells().len();
    Ok(PartCost {
        discs,
        nodes: nx * ny,
        covered_cells: covered,
        bare_us: bare * 1e6,
        map_us: map * 1e6,
        overlay_us: overlay * 1e6,
        dem_us: dem_t * 1e6,
        ns_per_covered_cell: (map + overlay) / covered.max(1) as f64 * 1e9,
        overhead_fraction: (map + overlay + dem_t) / bare,
    })
}
