//! Things the benchmark times, and the round-robin that times them: every probe takes one
//! sample per round, so a change of machine load during the run touches all of them alike and
//! ratios between probes (TRT against BGK, f32 against f64, kernel against bandwidth) stay fair.

use super::bandwidth::{StreamArrays, StreamOp};
use super::BenchError;
use rayon::ThreadPool;
use solver::fluid::stream_collide::{stream_collide_with, KernelConfig};
use solver::fluid::{Bgk, CollisionOperator, Fluid, Layout, Sides};
use solver::lattice::{equilibrium, Q};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;
use solver::Real;
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

/// One timed thing. `sample` runs it once and returns its figure of merit (MLUPS or GB/s).
pub trait Probe {
    fn sample(&mut self) -> Result<f64, BenchError>;
    /// Threads it runs on.
    fn threads(&self) -> usize;
}

/// The samples of one probe: figures of merit, and the share of its threads' wall time that
/// the process actually got on a CPU (below 1 when other jobs took the cores).
#[derive(Clone, Debug, Default)]
pub struct Samples {
    pub values: Vec<f64>,
    pub cpu_share: Vec<f64>,
}

/// CPU time of the whole process so far (seconds), where the OS tells.
pub fn process_cpu_seconds() -> Option<f64> {
    #[cfg(all(target_os = "linux", target_pointer_width = "64"))]
    {
        #[repr(C)]
        struct Timespec {
            sec: i64,
            nsec: i64,
        }
        extern "C" {
            fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
        }
        const CLOCK_PROCESS_CPUTIME_ID: i32 = 2;
        let mut t = Timespec { sec: 0, nsec: 0 };
        // SAFETY: clock_gettime writes one timespec (two 64-bit fields on 64-bit Linux).
        let rc = unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut t) };
        (rc == 0).then_some(t.sec as f64 + t.nsec as f64 * 1e-9)
    }
    #[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
    None
}

/// Samples every probe `warmup` times (discarded), then `rounds` times in turn.
pub fn round_robin(probes: &mut [&mut dyn Probe], warmup: usize, rounds: usize) -> Result<Vec<Samples>, BenchError> {
    for _ in 0..warmup {
        for p in probes.iter_mut() {
            p.sample()?;
        }
    }
    let mut out = vec![Samples::default(); probes.len()];
    for round in 0..rounds {
        // Forward and backward in turn, so that a probe's place in the round averages out.
        let order: Vec<usize> =
            if round % 2 == 0 { (0..probes.len()).collect() } else { (0..probes.len()).rev().collect() };
        for k in order {
            let (p, o) = (&mut probes[k], &mut out[k]);
            let (c0, t0) = (process_cpu_seconds(), Instant::now());
            o.values.push(p.sample()?);
            let wall = t0.elapsed().as_secs_f64();
            if let (Some(c0), Some(c1)) = (c0, process_cpu_seconds()) {
                o.cpu_share.push((c1 - c0) / (wall * p.threads() as f64));
            }
        }
    }
    Ok(out)
}

/// Median of a sample (NaN for an empty one).
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(|a, b| a.total_cmp(b));
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

/// Steps per sample so that one sample lasts about `target` seconds.
pub(super) fn steps_for(seconds_per_step: f64, target: f64) -> usize {
    ((target / seconds_per_step.max(1e-9)).ceil() as usize).clamp(1, 10_000)
}

/// A periodic fluid with a gentle shear wave, stepped with `Fluid::step` on a given pool.
/// Probes of the same configuration on different pools share one fluid (memory).
pub struct FluidProbe<'p, T: Real> {
    fluid: Rc<RefCell<Fluid<T>>>,
    pool: &'p ThreadPool,
    steps: usize,
    target: f64,
}

/// The benchmark fluid: `n × n`, periodic, with a shear wave.
pub fn shear_wave_fluid<T: Real>(n: usize, op: CollisionOperator<T>, force: Option<[f64; 2]>) -> Rc<RefCell<Fluid<T>>> {
    let mut fluid = Fluid::new(n, n, op, &Sides::periodic(), None, force);
    let k = 2.0 * std::f64::consts::PI / n as f64;
    fluid.initialise(|x, y| (1.0, 0.02 * (k * y as f64).sin(), 0.01 * (k * x as f64).cos()));
    Rc::new(RefCell::new(fluid))
}

impl<'p, T: Real> FluidProbe<'p, T> {
    pub fn new(fluid: Rc<RefCell<Fluid<T>>>, pool: &'p ThreadPool, target: f64) -> Self {
        Self { fluid, pool, steps: 0, target }
    }

    fn advance(&mut self, steps: usize) -> Result<(), BenchError> {
        let mut guard = self.fluid.borrow_mut();
        let fluid: &mut Fluid<T> = &mut guard;
        self.pool.install(|| (0..steps).try_for_each(|_| fluid.step())).map_err(|e| BenchError::Diverged(e.to_string()))
    }
}

impl<T: Real> Probe for FluidProbe<'_, T> {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn sample(&mut self) -> Result<f64, BenchError> {
        if self.steps == 0 {
            let t = Instant::now();
            self.advance(1)?;
            self.steps = steps_for(t.elapsed().as_secs_f64(), self.target);
        }
        let t = Instant::now();
        self.advance(self.steps)?;
        let nodes = self.fluid.borrow().layout().interior() as f64;
        Ok(nodes * self.steps as f64 / t.elapsed().as_secs_f64() / 1e6)
    }
}

/// The body force (lattice units) of the forced probes.
pub const BODY_FORCE: [f64; 2] = [1e-6, 0.0];

/// The bare kernel: `stream_collide` between two buffers, BGK with or without the forcing
/// term, no boundary pass, no swap bookkeeping. What a scene without particles must match.
pub struct BareKernelProbe<'p, T: Real> {
    layout: Layout,
    src: Vec<T>,
    dst: Vec<T>,
    op: CollisionOperator<T>,
    config: KernelConfig,
    forced: bool,
    pool: &'p ThreadPool,
    steps: usize,
    target: f64,
}

impl<'p, T: Real> BareKernelProbe<'p, T> {
    pub fn new(n: usize, tau: f64, forced: bool, pool: &'p ThreadPool, target: f64) -> Self {
        Self::rectangle(n, n, tau, forced, pool, target)
    }

    /// The same on `nx × ny` interior nodes (the size of a scene it is compared with).
    pub fn rectangle(nx: usize, ny: usize, tau: f64, forced: bool, pool: &'p ThreadPool, target: f64) -> Self {
        let layout = Layout::new(nx, ny);
        let mut src = solver::fluid::pages::zeroed::<T>(layout.len());
        let (kx, ky) = (2.0 * std::f64::consts::PI / nx as f64, 2.0 * std::f64::consts::PI / ny as f64);
        for y in -1..=ny as isize {
            for x in -1..=nx as isize {
                let feq = equilibrium::<f64>(1.0, 0.02 * (ky * y as f64).sin(), 0.01 * (kx * x as f64).cos());
                let node = layout.node(x, y);
                for (i, f) in feq.iter().enumerate().take(Q) {
                    src[layout.at(i, node)] = T::from_f64(*f);
                }
            }
        }
        let dst = solver::fluid::pages::copied(&src);
        let config = KernelConfig::auto::<T>(&layout);
        Self { layout, src, dst, op: Bgk::new(tau).into(), config, forced, pool, steps: 0, target }
    }

    /// The same with another operator and kernel choices.
    pub fn with(self, op: CollisionOperator<T>, config: KernelConfig) -> Self {
        Self { op, config, ..self }
    }

    fn run(&mut self, steps: usize) {
        let (layout, op, forced, config) = (&self.layout, &self.op, self.forced, self.config);
        let (src, dst) = (&mut self.src, &mut self.dst);
        let force = forced.then(|| [T::from_f64(BODY_FORCE[0]), T::from_f64(BODY_FORCE[1])]);
        self.pool.install(|| {
            for _ in 0..steps {
                let bad = stream_collide_with(src, dst, layout, op, force, config);
                std::hint::black_box(bad);
                std::mem::swap(src, dst);
            }
        });
    }
}

impl<T: Real> Probe for BareKernelProbe<'_, T> {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn sample(&mut self) -> Result<f64, BenchError> {
        if self.steps == 0 {
            let t = Instant::now();
            self.run(1);
            self.steps = steps_for(t.elapsed().as_secs_f64(), self.target);
        }
        let t = Instant::now();
        self.run(self.steps);
        Ok(self.layout.interior() as f64 * self.steps as f64 / t.elapsed().as_secs_f64() / 1e6)
    }
}

/// A user-level run assembled from a scene (periodic box in lattice units, BGK, uniform flow),
/// with or without a body force: "model only what a scene requires", measured.
pub struct SceneProbe<'p, T: Real> {
    sim: Simulation<T>,
    pool: &'p ThreadPool,
    steps: usize,
    target: f64,
}

impl<'p, T: Real> SceneProbe<'p, T> {
    pub fn new(n: usize, tau: f64, body_force: bool, pool: &'p ThreadPool, target: f64) -> Result<Self, BenchError> {
        let precision = if std::mem::size_of::<T>() == 4 { "f32" } else { "f64" };
        let force = if body_force {
            format!(r#""body_force": [{:e}, {:e}],"#, BODY_FORCE[0], BODY_FORCE[1])
        } else {
            String::new()
        };
        let json = format!(
            r#"{{
  "name": "bench-periodic-box",
  "lattice": {{ "nodes": [{n}, {n}], "dx": 1.0, "dt": 1.0 }},
  "duration": 1.0e9,
  "fluid": {{ "density": 1.0, "tau": {tau} }},
  "collision": {{ "operator": "bgk" }},
  "precision": "{precision}",
  {force}
  "initial_velocity": [0.02, 0.01],
  "boundaries": {{
    "west": {{ "type": "periodic" }}, "east": {{ "type": "periodic" }},
    "south": {{ "type": "periodic" }}, "north": {{ "type": "periodic" }}
  }},
  "output": {{ "every": 1.0e9, "vtk": false }}
}}"#
        );
        let scene = Scene::from_json(&json).map_err(|e| BenchError::Scene(e.to_string()))?;
        let probe = Self::from_scene(&scene, pool, target)?;
        if probe.sim.particles.is_some() || (probe.sim.fluid.force().is_some() != body_force) {
            return Err(BenchError::Scene("the bench scene was not assembled as asked".into()));
        }
        Ok(probe)
    }

    /// Any scene, checked without memory or wall-time limits, stepped by `Simulation::step`.
    pub fn from_scene(scene: &Scene, pool: &'p ThreadPool, target: f64) -> Result<Self, BenchError> {
        let checked = scene
            .check(&Limits { memory_bytes: f64::INFINITY, wall_seconds: f64::INFINITY })
            .map_err(|e| BenchError::Scene(e.to_string()))?;
        let sim = Simulation::<T>::from_scene(&checked).map_err(|e| BenchError::Scene(e.to_string()))?;
        Ok(Self { sim, pool, steps: 0, target })
    }

    /// The simulation it steps.
    pub fn simulation(&self) -> &Simulation<T> {
        &self.sim
    }
}

impl<T: Real> SceneProbe<'_, T> {
    fn advance(&mut self, steps: usize) -> Result<(), BenchError> {
        let sim = &mut self.sim;
        self.pool.install(|| (0..steps).try_for_each(|_| sim.step())).map_err(|e| BenchError::Diverged(e.to_string()))
    }
}

impl<T: Real> Probe for SceneProbe<'_, T> {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn sample(&mut self) -> Result<f64, BenchError> {
        if self.steps == 0 {
            let t = Instant::now();
            self.advance(1)?;
            self.steps = steps_for(t.elapsed().as_secs_f64(), self.target);
        }
        let t = Instant::now();
        self.advance(self.steps)?;
        Ok(self.sim.fluid.layout().interior() as f64 * self.steps as f64 / t.elapsed().as_secs_f64() / 1e6)
    }
}

/// One STREAM-like operation on shared arrays and a given pool.
pub struct StreamProbe<'a> {
    pub arrays: &'a RefCell<StreamArrays>,
    pub op: StreamOp,
    pub pool: &'a ThreadPool,
}

impl Probe for StreamProbe<'_> {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn sample(&mut self) -> Result<f64, BenchError> {
        let mut guard = self.arrays.borrow_mut();
        let arrays: &mut StreamArrays = &mut guard;
        let op = self.op;
        Ok(self.pool.install(|| arrays.measure(op)))
    }
}
