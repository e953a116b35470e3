//! The kernel's choices: instruction set, store kind, rows per task and prefetch distance.

use super::Layout;
use crate::real::Real;
use std::sync::atomic::{AtomicU8, Ordering};

/// Two buffers (source and destination) larger than this are written with non-temporal stores:
/// below it they likely stay in the last-level cache, where ordinary stores are faster.
pub const NON_TEMPORAL_MIN_BYTES: usize = 64 << 20;

/// Source lines are prefetched this many cache lines ahead of the block that reads them: with
/// the hardware prefetchers alone, TRT and KBC ran at about half of BGK's MLUPS on domains
/// larger than the caches (the bench's prefetch table measures it); 4 to 8 lines did equally
/// well, 1 too little.
pub const PREFETCH_LINES: usize = 8;

/// The instruction set a kernel instance is compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// Whatever the compilation target guarantees (SSE2 on x86-64).
    Baseline,
    /// AVX2 and FMA (x86-64).
    Avx2,
    /// AVX-512 F (x86-64).
    Avx512,
}

impl Isa {
    /// Short name ("baseline", "avx2", "avx512").
    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Whether the running CPU can execute this instance.
    pub fn available(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest instance the running CPU supports (detected once).
    pub fn detect() -> Isa {
        static CACHE: AtomicU8 = AtomicU8::new(0);
        match CACHE.load(Ordering::Relaxed) {
            1 => Isa::Baseline,
            2 => Isa::Avx2,
            3 => Isa::Avx512,
            _ => {
                let isa = [Isa::Avx512, Isa::Avx2].into_iter().find(|i| i.available()).unwrap_or(Isa::Baseline);
                let code = match isa {
                    Isa::Baseline => 1,
                    Isa::Avx2 => 2,
                    Isa::Avx512 => 3,
                };
                CACHE.store(code, Ordering::Relaxed);
                isa
            }
        }
    }
}

/// How a step writes the destination buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stores {
    /// Ordinary stores: each destination line is first read into the cache (write-allocate).
    Cached,
    /// Non-temporal (streaming) stores on x86-64: whole lines go to memory without being read.
    NonTemporal,
}

impl Stores {
    /// Short name ("cached", "non-temporal").
    pub fn name(self) -> &'static str {
        match self {
            Stores::Cached => "cached",
            Stores::NonTemporal => "non-temporal",
        }
    }
}

/// The choices a step is run with; [`KernelConfig::auto`] is what [`stream_collide`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct KernelConfig {
    pub isa: Isa,
    pub stores: Stores,
    /// Rows per rayon task.
    pub rows_per_task: usize,
    /// How far ahead of the block being computed its source lines are prefetched, in cache
    /// lines of one population (0: none).
    pub prefetch_lines: usize,
}

impl KernelConfig {
    /// The widest instruction set available, non-temporal stores when the two buffers exceed
    /// [`NON_TEMPORAL_MIN_BYTES`] (and the instance has them), and tasks of about 16 k nodes.
    pub fn auto<T: Real>(layout: &Layout) -> Self {
        let isa = Isa::detect();
        Self::auto_sized(layout, isa, std::mem::size_of::<T>(), streams::<T>(isa))
    }

    /// [`KernelConfig::auto`]'s rule for `isa` and populations of `element_bytes` bytes, whose
    /// instance writes with non-temporal stores when asked if `streams`.
    pub(crate) fn auto_sized(layout: &Layout, isa: Isa, element_bytes: usize, streams: bool) -> Self {
        let bytes = 2 * layout.len() * element_bytes;
        let stores = if streams && bytes > NON_TEMPORAL_MIN_BYTES { Stores::NonTemporal } else { Stores::Cached };
        Self { isa, stores, rows_per_task: (16_384 / layout.nx().max(1)).clamp(1, 64), prefetch_lines: PREFETCH_LINES }
    }
}

/// Whether the `isa` instance for precision `T` writes with non-temporal stores when asked:
/// x86-64 only, and not the baseline f64 instance (node by node, see `row_by_node`).
pub(super) fn streams<T>(isa: Isa) -> bool {
    cfg!(target_arch = "x86_64") && !(isa == Isa::Baseline && std::mem::size_of::<T>() == 8)
}
