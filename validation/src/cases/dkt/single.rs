//! One DKT disc alone in the channel: its terminal velocity against the FEM.

use super::*;

/// The scene of [`run_single`]: one disc on the centreline for `duration` s.
pub fn single_scene(duration: f64) -> Scene {
    dkt_scene(&[[0.5 * WIDTH, LOWER_Y]], duration, 1)
}

/// One disc alone in the same channel, released on the centreline, as a settling trajectory.
pub fn run_single(duration: f64, progress: &(dyn Fn(f64, &str) + Sync)) -> Result<Trajectory, CaseError> {
    let scene = single_scene(duration);
    let checked = scene.check(&Default::default()).map_err(|e| CaseError::Other(e.to_string()))?;
    let mut sim = Simulation::<f64>::from_scene(&checked).map_err(sim_error)?;
    let total = checked.derived().steps;
    let mut traj =
        Trajectory { nodes: checked.scene().lattice.nodes[0] * checked.scene().lattice.nodes[1], ..Default::default() };
    let start = Instant::now();
    for n in 0..=total {
        if n > 0 {
            sim.step().map_err(sim_error)?;
            if n % (total / 20).max(1) == 0 {
                progress(n as f64 / total as f64, "single disc");
            }
        }
        if n % 50 == 0 {
            let p = sim.particles.as_ref().expect("one disc");
            let d = &p.dem().discs()[0];
            traj.t.push(sim.time());
            traj.x.push(d.position.x);
            traj.y.push(d.position.y);
            traj.vx.push(d.velocity.x);
            traj.vy.push(d.velocity.y);
            traj.fx.push(p.hydrodynamic_loads()[0].force.x);
            traj.fy.push(p.hydrodynamic_loads()[0].force.y);
        }
    }
    traj.settling_len = traj.t.len();
    traj.steps = total;
    traj.seconds = start.elapsed().as_secs_f64();
    Ok(traj)
}
