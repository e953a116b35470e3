//! 16-bit storage ([`solver::fluid::half_storage`]) timed: each operator's bare kernel on the
//! bench's periodic shear wave, its populations zero-centred in binary16 and collided in f32,
//! at both sizes and on each pool, interleaved with the bandwidth probes at the memory-bound
//! size so that its fraction of the 36-B ceiling comes from the same rounds.

use super::bandwidth::StreamArrays;
use super::probe::{steps_for, Probe};
use super::{instructions, timed_group, BenchError, Settings, StreamSamples, Timed, OPERATORS};
use rayon::ThreadPool;
use serde::Serialize;
use solver::fluid::half_storage::config;
use solver::fluid::half_storage::{self, stream_collide_f16};
use solver::fluid::stream_collide::{KernelConfig, Stores};
use solver::fluid::{CollisionOperator, Layout};
use solver::lattice::{equilibrium, Q};
use std::cell::RefCell;
use std::time::Instant;

/// The bare 16-bit kernel between two buffers on a periodic `n × n` shear wave.
pub struct HalfKernelProbe<'p> {
    layout: Layout,
    src: Vec<u16>,
    dst: Vec<u16>,
    op: CollisionOperator<f32>,
    config: KernelConfig,
    pool: &'p ThreadPool,
    steps: usize,
    target: f64,
}

impl<'p> HalfKernelProbe<'p> {
    /// Operator `op` on an `n × n` box, stepped on `pool` in samples of about `target` seconds.
    pub fn new(n: usize, op: CollisionOperator<f32>, pool: &'p ThreadPool, target: f64) -> Self {
        let layout = Layout::new(n, n);
        let mut src = solver::fluid::pages::zeroed_u16(layout.len());
        let k = 2.0 * std::f64::consts::PI / n as f64;
        for y in 0..n {
            for x in 0..n {
                let feq = equilibrium::<f64>(1.0, 0.02 * (k * y as f64).sin(), 0.01 * (k * x as f64).cos());
                let node = layout.node(x as isize, y as isize);
                for (i, f) in feq.iter().enumerate() {
                    src[layout.at(i, node)] = half_storage::store(i, *f);
                }
            }
        }
        let mut dst = solver::fluid::pages::zeroed_u16(layout.len());
        dst.copy_from_slice(&src);
        Self { layout, src, dst, op, config: config(&layout), pool, steps: 0, target }
    }

    /// The same through another instruction set's instance.
    pub fn with_isa(self, isa: solver::fluid::stream_collide::Isa) -> Self {
        Self { config: KernelConfig { isa, ..self.config }, ..self }
    }

    /// The same with another store kind.
    pub fn with_stores(self, stores: Stores) -> Self {
        Self { config: KernelConfig { stores, ..self.config }, ..self }
    }

    fn run(&mut self, steps: usize) -> Result<(), BenchError> {
        let (layout, op, config) = (&self.layout, &self.op, self.config);
        let (src, dst) = (&mut self.src, &mut self.dst);
        self.pool.install(|| {
            for step in 0..steps {
                if let Some(y) = stream_collide_f16(src, dst, layout, op, None, config) {
                    return Err(BenchError::Diverged(format!("f16 storage: row {y} at step {step}")));
                }
                std::mem::swap(src, dst);
            }
            Ok(())
        })
    }
}

impl Probe for HalfKernelProbe<'_> {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn sample(&mut self) -> Result<f64, BenchError> {
        if self.steps == 0 {
            let t = Instant::now();
            self.run(1)?;
            self.steps = steps_for(t.elapsed().as_secs_f64(), self.target);
        }
        let t = Instant::now();
        self.run(self.steps)?;
        Ok(self.layout.interior() as f64 * self.steps as f64 / t.elapsed().as_secs_f64() / 1e6)
    }
}

/// Every operator with 16-bit storage at `n × n` on each pool, interleaved with `streams` if
/// given (precision "f16" in the runs).
pub(super) fn operator_group(
    n: usize,
    role: &'static str,
    pools: &[(usize, &ThreadPool)],
    streams: Option<&RefCell<StreamArrays>>,
    s: &Settings,
    stream_samples: &mut StreamSamples,
) -> Result<Vec<Timed>, BenchError> {
    let mut kernels = Vec::new();
    let mut labels = Vec::new();
    for op in OPERATORS {
        for &(threads, pool) in pools {
            kernels.push(HalfKernelProbe::new(n, instructions::operator::<f32>(op), pool, s.target));
            labels.push((op, threads));
        }
    }
    let probes = kernels.iter_mut().map(|k| k as &mut dyn Probe).collect();
    timed_group(probes, &labels, "f16", n, role, pools, streams, s, stream_samples)
}

/// A periodic shear wave u_x = U sin(2πy/N) decayed for one viscous time 1/(ν k²), in one
/// storage precision: its amplitude against the f64 run's and against the exact decay.
#[derive(Clone, Debug, Serialize)]
pub struct StorageAccuracy {
    /// Initial amplitude U (lattice units).
    pub amplitude: f64,
    /// "f64", "f32" (both zero-centred, `Fluid::step`) or "f16" (this kernel).
    pub precision: String,
    /// Side of the periodic box (nodes).
    pub n: usize,
    /// Fluid steps of the decay: one viscous time 1/(ν k²), rounded.
    pub steps: usize,
    /// The measured amplitude after `steps`.
    pub measured: f64,
    /// |measured − f64's| / f64's: what the storage alone costs.
    pub error_vs_f64: f64,
    /// |measured − U e^(−ν k² t)| / (U e^(−ν k² t)): with the lattice's own error.
    pub error_vs_exact: f64,
}

/// The amplitudes of the shear wave (lattice units): from a Mach number of 0.02 down to where
/// f − w falls below binary16's normal range.
pub const AMPLITUDES: [f64; 5] = [3e-2, 1e-2, 1e-3, 1e-4, 1e-5];

/// The shear-wave decay of [`StorageAccuracy`] at each amplitude in f64, f32 and f16 (BGK,
/// τ = 0.8, n × n, one thread).
pub fn storage_accuracy(n: usize, amplitudes: &[f64]) -> Result<Vec<StorageAccuracy>, BenchError> {
    use solver::fluid::{Bgk, Fluid, Sides};
    let tau = 0.8;
    let k = 2.0 * std::f64::consts::PI / n as f64;
    let nu = (tau - 0.5) / 3.0;
    let steps = (1.0 / (nu * k * k)).round() as usize;
    // The wave's amplitude by projection on sin(ky).
    let project = |ux: &dyn Fn(usize, usize) -> f64| {
        let mut s = 0.0;
        for y in 0..n {
            for x in 0..n {
                s += ux(x, y) * (k * y as f64).sin();
            }
        }
        2.0 * s / (n * n) as f64
    };
    fn fluid_run<T: solver::Real>(n: usize, tau: f64, u: f64, steps: usize) -> Result<Fluid<T>, BenchError> {
        let k = 2.0 * std::f64::consts::PI / n as f64;
        let mut f = Fluid::<T>::new(n, n, Bgk::new(tau).into(), &Sides::periodic(), None, None);
        f.initialise(|_, y| (1.0, u * (k * y as f64).sin(), 0.0));
        f.zero_centre().map_err(|e| BenchError::Diverged(e.to_string()))?;
        for _ in 0..steps {
            f.step().map_err(|e| BenchError::Diverged(e.to_string()))?;
        }
        Ok(f)
    }
    let mut rows = Vec::new();
    for &u in amplitudes {
        let exact = u * (-nu * k * k * steps as f64).exp();
        let f64_run = fluid_run::<f64>(n, tau, u, steps)?;
        let a64 = project(&|x, y| f64_run.velocity(x, y)[0]);
        let f32_run = fluid_run::<f32>(n, tau, u, steps)?;
        let a32 = project(&|x, y| f32_run.velocity(x, y)[0]);
        let a16 = project(&half_wave(n, tau, u, steps)?);
        for (p, a) in [("f64", a64), ("f32", a32), ("f16", a16)] {
            rows.push(StorageAccuracy {
                amplitude: u,
                precision: p.into(),
                n,
                steps,
                measured: a,
                error_vs_f64: (a - a64).abs() / a64.abs(),
                error_vs_exact: (a - exact).abs() / exact.abs(),
            });
        }
    }
    Ok(rows)
}

/// The wave stepped by the 16-bit kernel; u_x at (x, y) of the result.
fn half_wave(n: usize, tau: f64, u: f64, steps: usize) -> Result<impl Fn(usize, usize) -> f64, BenchError> {
    let k = 2.0 * std::f64::consts::PI / n as f64;
    let op = CollisionOperator::Bgk(solver::fluid::Bgk::new(tau));
    let wave = |_: usize, y: usize| equilibrium::<f64>(1.0, u * (k * y as f64).sin(), 0.0);
    let velocity = half_run(n, n, op, wave, steps)
        .map_err(|(step, y)| BenchError::Diverged(format!("f16 shear wave: row {y} at step {step}")))?;
    Ok(move |x: usize, y: usize| velocity.velocity(x, y)[0])
}

/// The state a [`half_run`] ended with: zero-centred binary16 populations.
pub struct HalfState {
    layout: Layout,
    populations: Vec<u16>,
}

impl HalfState {
    /// The velocity (lattice units) at node (x, y).
    pub fn velocity(&self, x: usize, y: usize) -> [f64; 2] {
        let (l, node) = (&self.layout, self.layout.node(x as isize, y as isize));
        let f: [f64; Q] = std::array::from_fn(|i| half_storage::load(i, self.populations[l.at(i, node)]));
        let (rho, jx, jy) = solver::lattice::moments(&f);
        [jx / rho, jy / rho]
    }
}

/// A fully periodic `nx × ny` fluid with populations `init(x, y)` (lattice units) stepped
/// `steps` times by the 16-bit kernel with `op`; its state, or the step and row where the
/// kernel found a node diverging.
pub fn half_run(
    nx: usize,
    ny: usize,
    op: CollisionOperator<f32>,
    init: impl Fn(usize, usize) -> [f64; Q],
    steps: usize,
) -> Result<HalfState, (usize, usize)> {
    let layout = Layout::new(nx, ny);
    let mut src = vec![0u16; layout.len()];
    for y in 0..ny {
        for x in 0..nx {
            let node = layout.node(x as isize, y as isize);
            for (i, f) in init(x, y).iter().enumerate() {
                src[layout.at(i, node)] = half_storage::store(i, *f);
            }
        }
    }
    let mut dst = src.clone();
    let config = config(&layout);
    for step in 0..steps {
        if let Some(y) = stream_collide_f16(&mut src, &mut dst, &layout, &op, None, config) {
            return Err((step, y));
        }
        std::mem::swap(&mut src, &mut dst);
    }
    Ok(HalfState { layout, populations: src })
}
