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
    let mut rows = Vec::new();
    // One pair of probes at a time: two pairs of n² f64 buffers, not one per configuration.
    for op in OPERATORS {
        for &(threads, pool) in pools {
            let probe = |config| {
                BareKernelProbe::<f64>::new(n, 0.8, false, pool, target).with(instructions::operator::<f64>(op), config)
            };
            let (mut with, mut none) = (probe(auto), probe(without));
            let pair = round_robin(&mut [&mut with as &mut dyn Probe, &mut none], 1, rounds)?;
            let (m_with, m_none) = (median(&pair[0].values), median(&pair[1].values));
            rows.push(PrefetchRow {
                operator: op.into(),
                precision: "f64".into(),
                threads,
                n,
                prefetch_lines: PREFETCH_LINES,
                mlups_with: m_with,
                mlups_without: m_none,
                speedup: m_with / m_none,
                samples: pair[0].values.len(),
            });
        }
    }
    Ok(rows)
}
