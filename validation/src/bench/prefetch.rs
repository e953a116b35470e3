//! The kernel's software prefetch measured: each operator at the memory-bound size with the
//! default prefetch distance and with none, the two probes of a configuration sampled in turn
//! (bare kernel, f64, no body force).

use super::probe::{median, round_robin, BareKernelProbe, Probe};
use super::{instructions, BenchError, OPERATORS};
use rayon::ThreadPool;
use serde::Serialize;
use solver::fluid::stream_collide::{KernelConfig, PREFETCH_LINES};
use solver::fluid::Layout;

/// One operator on one pool, with and without the prefetch.
#[derive(Clone, Debug, Serialize)]
pub struct PrefetchRow {
    pub operator: String,
    pub precision: String,
    pub threads: usize,
    pub n: usize,
    /// Prefetch distance of the default kernel (cache lines of one population).
    pub prefetch_lines: usize,
    /// Medians (MLUPS).
    pub mlups_with: f64,
    pub mlups_without: f64,
    /// with / without, from the medians.
    pub speedup: f64,
    pub samples: usize,
}

/// Times every operator at `n × n` on each pool with and without the prefetch (`rounds` rounds
/// of samples of about `target` s after one warm-up round).
pub fn measure(
    n: usize,
    pools: &[(usize, &ThreadPool)],
    rounds: usize,
    target: f64,
) -> Result<Vec<PrefetchRow>, BenchError> {
    let auto = KernelConfig::auto::<f64>(&Layout::new(n, n));
    let without = KernelConfig { prefetch_lines: 0, ..auto };
    let mut probes = Vec::new();
    let mut labels = Vec::new();
    for op in OPERATORS {
        for &(threads, pool) in pools {
            for config in [auto, without] {
                let p = BareKernelProbe::<f64>::new(n, 0.8, false, pool, target);
                probes.push(p.with(instructions::operator::<f64>(op), config));
            }
            labels.push((op, threads));
        }
    }
    let mut dyn_probes: Vec<&mut dyn Probe> = probes.iter_mut().map(|p| p as &mut dyn Probe).collect();
    let samples = round_robin(&mut dyn_probes, 1, rounds)?;
    Ok(labels
        .iter()
        .zip(samples.chunks(2))
        .map(|(&(op, threads), pair)| {
            let (with, none) = (median(&pair[0].values), median(&pair[1].values));
            PrefetchRow {
                operator: op.into(),
                precision: "f64".into(),
                threads,
                n,
                prefetch_lines: PREFETCH_LINES,
                mlups_with: with,
                mlups_without: none,
                speedup: with / none,
                samples: pair[0].values.len(),
            }
        })
        .collect())
}
