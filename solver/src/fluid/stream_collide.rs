//! The fused pull stream–collide kernel: every interior node gathers f_i from x − e_i in the
//! source buffer, collides, and writes the destination buffer. Boundaries are not handled here:
//! their rules fill the source buffer's halo and solid nodes before the kernel runs, or (plain
//! copies, [`super::band_rows::Source`]) each task fills those its rows pull before computing them.
//!
//! What makes it fast (each point measured against the previous node-by-node kernel):
//! - Nodes go in blocks of one vector register per population (8 f64 or 16 f32 with AVX-512,
//!   4 or 8 with AVX2, 4 f32 with SSE2): the nine pulled populations of a block are copied into
//!   local [`Pack`]s and BGK, TRT and MRT run on them with one vector operation per arithmetic
//!   step ([`super::lanes`]); other operators go lane by lane on the same locals. Locals cannot
//!   alias the buffers, so LLVM keeps them in registers. A block writes its populations itself
//!   (returning an array cost a `memcpy` per block), and a row's last block overlaps the previous
//!   one instead of leaving a scalar remainder. Blocks of two registers per population spill
//!   (AVX2 f64 with 8 lanes ran at 2/3 the speed of 4). The baseline f64 instance stays node by
//!   node, where LLVM's own packing was the fastest.
//! - The kernel is compiled for AVX-512, AVX2 + FMA and the baseline instruction set, chosen
//!   once at run time ([`Isa::detect`]). Rust never contracts `a * b + c` into an FMA, and
//!   vector division is exact, so every instance gives bitwise the same populations.
//! - Domains larger than the caches are written with non-temporal stores ([`Stores`]): the
//!   destination lines are not read before being overwritten (no write-allocate traffic), which
//!   takes a step from 216 to 144 bytes per node in f64. Blocks are gathered into whole cache
//!   lines before they are streamed ([`BLOCK_BYTES`]).
//! - Each block prefetches the source lines it will pull [`PREFETCH_LINES`] lines ahead: the
//!   hardware prefetchers alone kept an operator with more arithmetic per node than BGK from
//!   overlapping it with memory traffic.
//! - Rows are split across rayon tasks of about 16 k nodes (an overlay may run in each task on
//!   its rows); nothing is allocated and no index is bounds-checked inside a step.
//! - Each band realigns its stack frame to 64 bytes (`Kernel::band_generic`): LLVM aligns vector
//!   spill slots beyond 16 bytes only in a frame it realigns anyway, so a spill could straddle a
//!   cache line depending on the caller's stack depth (up to 5× slower from some call sites).

use super::band_rows::{AfterBand, BandRows, Pulled, Source};
use super::collision::Collide;
use super::lanes::{each_population, Pack};
use super::layout::Layout;
use crate::lattice::{CS2, E, Q};
use crate::real::Real;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Bytes of one population written at once by non-temporal stores: a whole cache line
/// (streaming half lines of the nine planes in turn made the step 3× slower than ordinary
/// stores).
pub const BLOCK_BYTES: usize = 64;

/// Nodes per streamed cache line for precision `T` (8 in f64, 16 in f32).
pub const fn lanes<T>() -> usize {
    BLOCK_BYTES / std::mem::size_of::<T>()
}

/// A raw pointer shared by the row tasks, which write disjoint rows of the destination.
#[derive(Clone, Copy)]
struct SharedPtr<T>(*mut T);
unsafe impl<T> Send for SharedPtr<T> {}
unsafe impl<T> Sync for SharedPtr<T> {}

/// A band of rows for one operator type: `band(kernel, op, forced, centred, isa, nt, rows)` runs
/// `Kernel::band` (same contract) with the instance for the forcing and storage form; one
/// function per operator and precision in `entry` spreads the instances over codegen units.
type Band<T, C> = unsafe fn(&Kernel<T>, &C, bool, bool, Isa, bool, std::ops::Range<usize>) -> Option<usize>;

/// The kernel for one operator type: the buffers and choices checked, rows split over rayon
/// tasks, each filling the links its rows pull (if `src` asks), run by `band`, then `after`
/// on its rows. Populations are zero-centred (f_i − w_i)
/// when `centred` ([`Collide::collide_stored`]); `force` is the uniform body force (lattice
/// units), `None` leaves the forcing term out.
///
/// # Panics
/// If a buffer is shorter than `layout.len()` or `config.isa` is not available on this CPU.
#[allow(clippy::too_many_arguments)]
fn stream_collide_typed<T: Real, C: Collide<T>>(
    src: Source<'_, T>,
    dst: &mut [T],
    layout: &Layout,
    op: &C,
    force: Option<[T; 2]>,
    centred: bool,
    config: KernelConfig,
    band: Band<T, C>,
    after: Option<AfterBand<'_, T>>,
) -> Option<usize> {
    assert!(src.len() >= layout.len() && dst.len() >= layout.len(), "buffers shorter than the layout");
    assert!(src.fits(layout), "links planned for another layout");
    assert!(config.isa.available(), "the {} kernel needs a CPU feature this machine lacks", config.isa.name());
    let mut offsets = [0isize; Q];
    for (i, o) in offsets.iter_mut().enumerate() {
        *o = (i * layout.plane()) as isize - (E[i][0] as isize + E[i][1] as isize * layout.sx() as isize);
    }
    // Non-temporal blocks need every plane to start at the same offset within a cache line.
    let nt = config.stores == Stores::NonTemporal
        && streams::<T>(config.isa)
        && (layout.plane() * std::mem::size_of::<T>()).is_multiple_of(BLOCK_BYTES)
        && matches!(std::mem::size_of::<T>(), 4 | 8);
    let [fx, fy] = force.unwrap_or([T::ZERO; 2]);
    let kernel = Kernel {
        src: SharedPtr(src.ptr()),
        dst: SharedPtr(dst.as_mut_ptr()),
        layout: *layout,
        offsets,
        ahead: config.prefetch_lines * lanes::<T>(),
        fx,
        fy,
    };
    let bad_row = AtomicUsize::new(usize::MAX);
    let chunk = config.rows_per_task.max(1);
    let tasks = layout.ny().div_ceil(chunk);
    (0..tasks).into_par_iter().for_each(|t| {
        let rows = t * chunk..((t + 1) * chunk).min(layout.ny());
        // SAFETY: the buffers hold the layout (asserted), this task alone pulls these rows from
        // src and writes them in dst (see `Kernel::band`: the ISA was checked and `nt` decided
        // above, and `band` is one of `entry`'s functions).
        unsafe { src.fill_rows(rows.clone()) };
        // SAFETY: as above.
        if let Some(y) = unsafe { band(&kernel, op, force.is_some(), centred, config.isa, nt, rows.clone()) } {
            bad_row.fetch_min(y, Ordering::Relaxed);
        }
        if let Some(after) = after {
            // SAFETY: as above.
            let (pulled, rows) = unsafe {
                (Pulled::from_raw(kernel.src.0, layout, rows.clone()), BandRows::from_raw(kernel.dst.0, layout, rows))
            };
            after(pulled, rows);
        }
    });
    let r = bad_row.load(Ordering::Relaxed);
    (r != usize::MAX).then_some(r)
}

/// Everything a band of rows needs, copied into each task.
#[derive(Clone, Copy)]
struct Kernel<T> {
    src: SharedPtr<T>,
    dst: SharedPtr<T>,
    layout: Layout,
    /// Buffer offset of population i pulled into node n: `n + offsets[i]`.
    offsets: [isize; Q],
    /// Nodes ahead of a block whose source lines it prefetches (0: none).
    ahead: usize,
    fx: T,
    fy: T,
}

/// Where a block's nine populations go.
#[derive(Clone, Copy)]
enum Sink<T> {
    /// Population i to `ptr + i·stride`, ordinary stores.
    Store(*mut T, usize),
    /// The block completes line i: streamed to `ptr + i·plane` after the L − W values at
    /// `head + i·L`.
    Stream(*mut T, usize, *const T),
}

// The ISA codes of the const parameter below.
const BASE: u8 = 0;
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
const AVX2: u8 = 1;
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
const AVX512: u8 = 2;

impl<T: Real> Kernel<T> {
    /// Runs rows `rows` and returns the first one holding a bad node; `nt` writes whole lines
    /// with non-temporal stores (a branch per row: as a constant it doubled the instances).
    /// Inlinable, like everything below it, so that its code is generated in the caller's unit.
    ///
    /// # Safety
    /// `src` and `dst` hold `layout.len()` elements, `rows` lies within `0..layout.ny()`, no
    /// other task writes these rows of `dst`, the CPU supports `isa`, and `nt` only where
    /// [`streams`] holds and planes are whole cache lines (`stream_collide_typed` decides it).
    #[inline]
    unsafe fn band<C: Collide<T>, const FORCED: bool, const CENTRED: bool>(
        &self,
        isa: Isa,
        nt: bool,
        op: &C,
        rows: std::ops::Range<usize>,
    ) -> Option<usize> {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => self.band_avx512::<C, FORCED, CENTRED>(op, nt, rows),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => self.band_avx2::<C, FORCED, CENTRED>(op, nt, rows),
            _ => self.band_generic::<C, FORCED, CENTRED, BASE>(op, nt, rows),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    unsafe fn band_avx512<C: Collide<T>, const FORCED: bool, const CENTRED: bool>(
        &self,
        op: &C,
        nt: bool,
        rows: std::ops::Range<usize>,
    ) -> Option<usize> {
        self.band_generic::<C, FORCED, CENTRED, AVX512>(op, nt, rows)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn band_avx2<C: Collide<T>, const FORCED: bool, const CENTRED: bool>(
        &self,
        op: &C,
        nt: bool,
        rows: std::ops::Range<usize>,
    ) -> Option<usize> {
        self.band_generic::<C, FORCED, CENTRED, AVX2>(op, nt, rows)
    }

    #[inline(always)]
    unsafe fn band_generic<C: Collide<T>, const FORCED: bool, const CENTRED: bool, const ISA: u8>(
        &self,
        op: &C,
        nt: bool,
        rows: std::ops::Range<usize>,
    ) -> Option<usize> {
        // A 64-byte aligned local that escapes makes LLVM realign this frame, and with it the
        // slots it spills vector registers to (see the module docs).
        let anchor = FrameAnchor(0);
        std::hint::black_box(&anchor);
        // L: nodes per cache line of one population; W: nodes per vector register. The
        // conditions are constants, so an instance names only its own row shape.
        let mut first = None;
        for y in rows {
            let ok = if const { size_of::<T>() == 4 && ISA == AVX512 } {
                self.row::<C, FORCED, CENTRED, ISA, 16, 16>(op, nt, y)
            } else if const { size_of::<T>() == 4 && ISA == AVX2 } {
                self.row::<C, FORCED, CENTRED, ISA, 16, 8>(op, nt, y)
            } else if const { size_of::<T>() == 4 } {
                self.row::<C, FORCED, CENTRED, ISA, 16, 4>(op, nt, y)
            } else if const { ISA == AVX512 } {
                self.row::<C, FORCED, CENTRED, ISA, 8, 8>(op, nt, y)
            } else if const { ISA == AVX2 } {
                self.row::<C, FORCED, CENTRED, ISA, 8, 4>(op, nt, y)
            } else {
                // Never asked to stream: `streams` is false for this instance.
                debug_assert!(!nt);
                self.row_by_node::<C, FORCED, CENTRED>(op, y)
            };
            if !ok && first.is_none() {
                first = Some(y);
            }
        }
        #[cfg(target_arch = "x86_64")]
        if nt {
            // Non-temporal stores are weakly ordered: publish them before the task ends.
            std::arch::x86_64::_mm_sfence();
        }
        first
    }

    /// One interior row in blocks of W nodes (one vector register per population); false when
    /// a node in it is bad. A row of at least W nodes has no scalar remainder: its last block
    /// ends at the row's end and recomputes nodes the previous block wrote, with the same
    /// values (a pull step reads only the source buffer), so short rows such as the 30
    /// interior columns of a settling channel run at full width.
    ///
    /// With non-temporal stores, lines of L nodes start at a cache-line boundary of the
    /// destination and each population's line is streamed whole as soon as its last block is
    /// computed: the first blocks wait in `line`, the last is streamed from its registers
    /// (streaming half lines of nine planes in turn was 3× slower than ordinary stores).
    #[inline(always)]
    unsafe fn row<
        C: Collide<T>,
        const FORCED: bool,
        const CENTRED: bool,
        const ISA: u8,
        const L: usize,
        const W: usize,
    >(
        &self,
        op: &C,
        nt: bool,
        y: usize,
    ) -> bool {
        debug_assert!(L == lanes::<T>() && L.is_multiple_of(W));
        let start = self.layout.node(0, y as isize);
        let end = start + self.layout.nx();
        if end - start < W {
            let mut ok = true;
            for n in start..end {
                ok &= self.node::<C, FORCED, CENTRED>(op, n);
            }
            return ok;
        }
        // The divergence test, lane by lane over the row: no branch per node.
        let mut good = [true; W];
        let mut n = start;
        if nt {
            // All planes share the alignment of their start, so one prologue serves nine.
            let off = (self.dst.0.add(start) as usize % BLOCK_BYTES) / std::mem::size_of::<T>();
            let aligned = if off == 0 { start } else { (start + L - off).min(end) };
            self.cover::<C, FORCED, CENTRED, ISA, L, W>(op, start, aligned, start..end, &mut good);
            n = aligned;
            let lines_end = n + (end - n) / L * L;
            let plane = self.layout.plane();
            let mut line = LineBuffer([[T::ZERO; L]; Q]);
            let head = line.0.as_mut_ptr().cast::<T>();
            while n < lines_end {
                if self.ahead > 0 {
                    self.prefetch(n + self.ahead);
                }
                for r in 0..L / W - 1 {
                    // Into the line buffer: population i at head + i·L + r·W, (r + 1)·W ≤ L − W.
                    self.block::<C, FORCED, CENTRED, ISA, L, W>(
                        op,
                        n + r * W,
                        &mut good,
                        Sink::Store(head.add(r * W), L),
                    );
                }
                let to = self.dst.0.add(n);
                self.block::<C, FORCED, CENTRED, ISA, L, W>(op, n + L - W, &mut good, Sink::Stream(to, plane, head));
                n += L;
            }
        }
        self.cover::<C, FORCED, CENTRED, ISA, L, W>(op, n, end, start..end, &mut good);
        good.iter().fold(true, |a, &b| a & b)
    }

    /// Nodes lo .. hi of a row `row` (at least W nodes long) in blocks of W with ordinary
    /// stores, the last block shifted back to end at `hi` (or forward to start at the row's
    /// start) rather than leaving a remainder.
    #[inline(always)]
    unsafe fn cover<
        C: Collide<T>,
        const FORCED: bool,
        const CENTRED: bool,
        const ISA: u8,
        const L: usize,
        const W: usize,
    >(
        &self,
        op: &C,
        lo: usize,
        hi: usize,
        row: std::ops::Range<usize>,
        good: &mut [bool; W],
    ) {
        let plane = self.layout.plane();
        let mut n = lo;
        // Whole blocks first, so that only the last one is clamped (a clamp per block cost
        // six instructions).
        while n + W <= hi {
            // Once per cache line of nodes, as in the row loop (a block narrower than a line
            // would ask for each line twice or more).
            if self.ahead > 0 && (n - lo).is_multiple_of(L) {
                self.prefetch(n + self.ahead);
            }
            self.block::<C, FORCED, CENTRED, ISA, L, W>(op, n, good, Sink::Store(self.dst.0.add(n), plane));
            n += W;
        }
        if n < hi {
            let b = hi.saturating_sub(W).max(row.start).min(row.end - W);
            self.block::<C, FORCED, CENTRED, ISA, L, W>(op, b, good, Sink::Store(self.dst.0.add(b), plane));
        }
    }

    /// Nodes n .. n + W pulled, collided and written to `sink`; `good` lane k turns false when
    /// node n + k is bad. The populations never leave registers as an array (returning them
    /// made LLVM copy 288 bytes per block through `memcpy`).
    #[inline(always)]
    unsafe fn block<
        C: Collide<T>,
        const FORCED: bool,
        const CENTRED: bool,
        const ISA: u8,
        const L: usize,
        const W: usize,
    >(
        &self,
        op: &C,
        n: usize,
        good: &mut [bool; W],
        sink: Sink<T>,
    ) {
        let src = self.src.0 as *const T;
        // Written out population by population, with constant indices from the start (see
        // `lanes::each_population`).
        let ld = |i: usize| Pack(src.offset(n as isize + self.offsets[i]).cast::<[T; W]>().read_unaligned());
        let mut f = [ld(0), ld(1), ld(2), ld(3), ld(4), ld(5), ld(6), ld(7), ld(8)];
        let (rho, u2) = op.collide_block::<W, FORCED, CENTRED>(&mut f, self.fx, self.fy);
        let cs2 = T::from_f64(CS2);
        for (k, g) in good.iter_mut().enumerate() {
            // Written with `&` so the test adds no branch; NaN fails both comparisons.
            *g &= (rho.0[k] > T::ZERO) & (u2.0[k] < cs2);
        }
        match sink {
            Sink::Store(to, stride) => {
                each_population!(i => to.add(i * stride).cast::<[T; W]>().write_unaligned(f[i].0));
            }
            Sink::Stream(to, plane, head) => {
                for (i, fi) in f.iter().enumerate() {
                    stream_line::<T, ISA, L, W>(to.add(i * plane), head.add(i * L), &fi.0);
                }
            }
        }
    }

    /// One row node by node, with ordinary stores: the baseline f64 instance, where LLVM's own
    /// two-wide packing of this loop beat every explicit block width (1 and 2 ran at half
    /// speed, and gathering single nodes into streamed lines was slower than ordinary stores).
    #[inline(always)]
    unsafe fn row_by_node<C: Collide<T>, const FORCED: bool, const CENTRED: bool>(&self, op: &C, y: usize) -> bool {
        let start = self.layout.node(0, y as isize);
        let mut ok = true;
        for n in start..start + self.layout.nx() {
            ok &= self.node::<C, FORCED, CENTRED>(op, n);
        }
        ok
    }

    /// Asks for the source lines that node `n` pulls from to be brought into the cache.
    #[inline(always)]
    fn prefetch(&self, n: usize) {
        let src = self.src.0 as *const T;
        #[cfg(target_arch = "x86_64")]
        each_population!(i => {
            // Only an address: a prefetch never faults, and wrapping arithmetic is defined
            // where the distance runs past the buffer's end.
            let p = src.wrapping_offset(n as isize + self.offsets[i]);
            // SAFETY: SSE is part of x86-64, and a prefetch reads nothing architecturally.
            unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8) }
        });
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (src, n);
    }

    /// One node (row ends and alignment prologues); false when it is bad.
    #[inline(always)]
    unsafe fn node<C: Collide<T>, const FORCED: bool, const CENTRED: bool>(&self, op: &C, n: usize) -> bool {
        let src = self.src.0 as *const T;
        let mut f = [T::ZERO; Q];
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = *src.offset(n as isize + self.offsets[i]);
        }
        let (rho, ux, uy) = op.collide_stored::<FORCED, CENTRED>(&mut f, self.fx, self.fy);
        let plane = self.layout.plane();
        for (i, fi) in f.iter().enumerate() {
            *self.dst.0.add(i * plane + n) = *fi;
        }
        (rho > T::ZERO) & (ux * ux + uy * uy < T::from_f64(CS2))
    }
}

/// A cache-line aligned local whose only job is to make LLVM realign a kernel's frame.
#[repr(C, align(64))]
struct FrameAnchor(u8);

/// The first blocks of a line of each population, waiting to be streamed with the last one.
/// Cache-line aligned, so that where it stays in memory no block stored into it and read back
/// straddles two lines.
#[repr(C, align(64))]
struct LineBuffer<T, const L: usize>([[T; L]; Q]);

/// Writes one cache line (`p` aligned to 64 bytes) with non-temporal stores: the first L − W
/// values from `head` (L values readable), the last W from `last`, one register (W values) at a time.
#[inline(always)]
#[allow(unused_variables)]
unsafe fn stream_line<T: Real, const ISA: u8, const L: usize, const W: usize>(
    p: *mut T,
    head: *const T,
    last: &[T; W],
) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        let bytes = W * std::mem::size_of::<T>();
        let regs = L / W;
        for r in 0..regs {
            let from = if r + 1 == regs { last.as_ptr() } else { head.add(r * W) } as *const u8;
            let to = p.add(r * W) as *mut u8;
            if ISA == AVX512 && bytes == 64 {
                _mm512_stream_si512(to as *mut __m512i, _mm512_loadu_si512(from as *const __m512i));
            } else if (ISA == AVX2 || ISA == AVX512) && bytes == 32 {
                _mm256_stream_si256(to as *mut __m256i, _mm256_loadu_si256(from as *const __m256i));
            } else {
                for c in 0..bytes / 16 {
                    _mm_stream_si128((to as *mut __m128i).add(c), _mm_loadu_si128((from as *const __m128i).add(c)));
                }
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in 0..L {
        *p.add(k) = if k + W >= L { last[k + W - L] } else { *head.add(k) };
    }
}

mod config;
mod entry;
#[cfg(test)]
mod tests;

use config::streams;
pub use config::{Isa, KernelConfig, Stores, NON_TEMPORAL_MIN_BYTES, PREFETCH_LINES};
pub use entry::{stream_collide, stream_collide_banded, stream_collide_stored, stream_collide_with, KernelPrecision};
