//! One run of the channel: its scene executed by `solver::Simulation`, and what the cases
//! read from it — the force coefficients after every step, and at the end Δp, L_a, the
//! density next to the wall and the velocity profiles.

use super::*;
use solver::fluid::probe;
use solver::scene::Limits;
use solver::simulation::{Simulation, SimulationError};
use solver::Real;
use std::time::Instant;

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
) -> Result<RunOutput, SimulationError> {
    // The coarser run is the same configuration at the resolution the snapshot has.
    let from = initial.map(|i| RunSpec { n: (DIAMETER / i.dx).round() as usize, ..spec });
    let scene = super::scene(bench, &spec, stop, from.as_ref().map(run_dir));
    match spec.precision {
        Precision::F32 => run_typed::<f32>(bench, spec, scene, lines, initial, progress),
        Precision::F64 => run_typed::<f64>(bench, spec, scene, lines, initial, progress),
    }
}

fn simulation<T: Real>(scene: &Scene, initial: Option<&Snapshot>) -> Result<Simulation<T>, SimulationError> {
    let checked = scene.check(&Limits::default()).map_err(|e| SimulationError::Unsupported {
        field: e.field.clone(),
        message: format!("scene `{}` refused: {}", scene.name, e.message),
    })?;
    Simulation::from_scene_with_state(&checked, initial)
}

/// The force on the cylinder of a fluid at rest after `steps` steps (lattice units): zero to
/// round-off for every treatment (a test).
pub fn force_at_rest(spec: RunSpec, steps: u64) -> Result<[f64; 2], SimulationError> {
    let mut scene = super::scene(&ST_2D1, &spec, Stop::Time { time: 1.0, damping: false }, None);
    scene.boundaries.west =
        solver::scene::BoundarySpec::Velocity { velocity: None, peak: Some(0.0), ramp: 0.0, profile: None };
    let mut sim = simulation::<f64>(&scene, None)?;
    for _ in 0..steps {
        sim.step()?;
    }
    Ok(sim.obstacle_loads()[0].force)
}

fn run_typed<T: Real>(
    bench: &Benchmark,
    spec: RunSpec,
    scene: Scene,
    lines: &[(f64, Vec<f64>)],
    initial: Option<&Snapshot>,
    progress: &dyn Fn(f64),
) -> Result<RunOutput, SimulationError> {
    let s = Scale::new(bench, spec.n);
    let mut sim = simulation::<T>(&scene, initial)?;
    let max_steps = sim.derived.steps;
    let progress_every = (max_steps / 200).max(1);
    let (mut t, mut cd, mut cl) = (Vec::new(), Vec::new(), Vec::new());
    let start = Instant::now();
    let mut steps = 0u64;
    while steps < max_steps {
        sim.step()?;
        steps = sim.fluid.steps();
        // The benchmark's own normalisation 2F/(ρŪ²D) of the simulation's force on the
        // cylinder (the scene's scales give the same to round-off).
        let f = sim.obstacle_loads()[0].force;
        t.push(sim.time());
        cd.push(s.coefficient(f[0]));
        cl.push(s.coefficient(f[1]));
        if steps.is_multiple_of(progress_every) {
            progress(steps as f64 / max_steps as f64);
        }
        if sim.steady_reached() {
            break;
        }
    }
    let step_seconds = start.elapsed().as_secs_f64();
    let is_fluid = |x: usize, y: usize| !sim.inside_obstacle(x, y);
    let pressure = |p: [f64; 2]| probe::pressure(&sim.fluid, s.lattice_point(p), is_fluid).unwrap_or(f64::NAN);
    let vf = s.velocity_factor();
    let dp = (pressure(FRONT) - pressure(BACK)) * vf * vf;
    let la = recirculation_length(&sim, &s);
    let info = &sim.obstacle_info()[0];
    let ring = &info.neighbours;
    let rho_wall = ring.iter().map(|c| sim.fluid.density(c[0], c[1])).sum::<f64>() / ring.len().max(1) as f64;
    let profiles = lines
        .iter()
        .map(|(x, ys)| {
            let u = ys
                .iter()
                .map(|&y| {
                    probe::velocity(&sim.fluid, s.lattice_point([*x, y]), is_fluid)
                        .map(|u| u[0] * vf)
                        .unwrap_or(f64::NAN)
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
        wall_elements: info.wall_elements,
        fallbacks: info.fallbacks,
        initialised_from: initial.map(|i| (DIAMETER / i.dx).round() as usize),
        rho_wall,
    };
    let snapshot = Some(sim.saved_state());
    Ok(RunOutput {
        record,
        t,
        cd,
        cl,
        profiles,
        node_updates: s.nodes() as f64 * steps as f64,
        step_seconds,
        snapshot,
        scene,
    })
}

/// Distance (m) from the rear point (0.25, 0.2) to where u(x, 0.2) turns from negative to
/// positive, by linear interpolation between node columns (probes on the line y = 0.2).
fn recirculation_length<T: Real>(sim: &Simulation<T>, s: &Scale) -> Option<f64> {
    let is_fluid = |x: usize, y: usize| !sim.inside_obstacle(x, y);
    let y = CENTRE[1] / s.dx;
    let rear = (CENTRE[0] + 0.5 * DIAMETER) / s.dx;
    let mut prev: Option<(f64, f64)> = None;
    for col in (rear.floor() as usize)..s.nx {
        let x = col as f64 + 0.5;
        if x <= rear {
            continue;
        }
        let u = probe::velocity(&sim.fluid, [x, y], is_fluid)?[0];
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
