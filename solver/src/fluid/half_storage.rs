//! Populations stored in 16 bits and collided in f32: the idea of Lehmann et al. (2022, "FP16S":
//! IEEE binary16 storage with every operation in f32). A node update moves 9 × 2 bytes in and
//! out, 36 B against f32's 72 B, so a memory-bound step can run up to twice as fast.
//!
//! binary16 has an 11-bit significand (relative round-off 2⁻¹¹ ≈ 4.9e-4), far too coarse for
//! f_i ≈ w_i itself: the populations are stored zero-centred, f_i − w_i (the "DDF shifting" of
//! Lehmann et al. 2022, the `CENTRED` form of [`super::collision::Collide::collide_stored`]),
//! whose magnitude is that of the flow's deviation from rest, so the round-off is relative to
//! the deviation, not to the weights. Values below binary16's normal range (6.1e-5) lose
//! significant bits: the bench's storage table measures where that costs accuracy.
//!
//! Each block of W nodes is converted on load and on store with the F16C / AVX-512 conversion
//! instructions (16 or 8 lanes at a time, round to nearest even, the rounding of
//! [`encode`]), and collided by the operators' own lane-parallel `collide_block` in f32, so a
//! step is bitwise "decode, f32 step, encode" on every instruction set (the tests check it).
//!
//! Scope: fully periodic domains (the bench's shear wave, the accuracy study's vortex). Each
//! rayon task fills the halo entries its own rows pull (each has one reader, its sources are
//! interior entries of the previous step), inside the step's one fork–join. Scenes do not offer
//! this storage: walls, inflow, discs and observers read populations in f32 or f64.

use super::collision::{Collide, CollisionOperator};
use super::lanes::{each_population, Pack};
use super::layout::Layout;
use super::stream_collide::{Isa, KernelConfig, Stores};
use crate::lattice::{CS2, E, Q, W as WEIGHTS};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Nodes per cache line of one population.
const LINE: usize = 32;

/// The binary16 bits nearest to `v` (ties to even; overflow to ±∞).
pub fn encode(v: f32) -> u16 {
    half::f16::from_f32(v).to_bits()
}

/// The value of binary16 bits `b`, exactly.
pub fn decode(b: u16) -> f32 {
    half::f16::from_bits(b).to_f32()
}

/// The stored form of population `i` with value `f` (lattice units): f − w_i in binary16.
pub fn store(i: usize, f: f64) -> u16 {
    encode((f - WEIGHTS[i]) as f32)
}

/// Population `i`'s value from its stored form `b` (lattice units).
pub fn load(i: usize, b: u16) -> f64 {
    decode(b) as f64 + WEIGHTS[i]
}

/// Whether the kernel's `isa` instance can run here: AVX2 needs F16C besides AVX2 and FMA.
pub fn available(isa: Isa) -> bool {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 | Isa::Avx512 => isa.available() && is_x86_feature_detected!("f16c"),
        _ => isa.available(),
    }
}

/// The automatic kernel choices for 16-bit buffers in `layout`: [`KernelConfig::auto`]'s rule
/// with 2-byte populations (the vector instances stream).
pub fn config(layout: &Layout) -> KernelConfig {
    let isa = Isa::detect();
    KernelConfig::auto_sized(layout, isa, 2, cfg!(target_arch = "x86_64") && isa != Isa::Baseline)
}

/// One step of a fully periodic domain from `src` into `dst`, both holding zero-centred
/// binary16 populations ([`store`]) in `layout`, with operator `op` and uniform body force
/// `force` (lattice units). The halo of `src` is filled from its interior first. Returns the
/// first row holding a node whose density is not positive or finite or whose speed reaches the
/// lattice sound speed. `config.stores` asks for non-temporal stores (used where the planes
/// are whole cache lines apart).
///
/// # Panics
/// If a buffer is shorter than `layout.len()` or the `config.isa` instance cannot run here.
pub fn stream_collide_f16(
    src: &mut [u16],
    dst: &mut [u16],
    layout: &Layout,
    op: &CollisionOperator<f32>,
    force: Option<[f32; 2]>,
    config: KernelConfig,
) -> Option<usize> {
    assert!(src.len() >= layout.len() && dst.len() >= layout.len(), "buffers shorter than the layout");
    assert!(available(config.isa), "the {} f16 kernel needs a CPU feature this machine lacks", config.isa.name());
    if layout.is_empty() {
        return None;
    }
    let mut offsets = [0isize; Q];
    for (i, o) in offsets.iter_mut().enumerate() {
        *o = (i * layout.plane()) as isize - (E[i][0] as isize + E[i][1] as isize * layout.sx() as isize);
    }
    let nt = cfg!(target_arch = "x86_64")
        && config.isa != Isa::Baseline
        && config.stores == Stores::NonTemporal
        && (layout.plane() * 2).is_multiple_of(64);
    let [fx, fy] = force.unwrap_or([0.0; 2]);
    let k = Half {
        src: Shared(src.as_mut_ptr()),
        dst: Shared(dst.as_mut_ptr()),
        layout: *layout,
        offsets,
        ahead: config.prefetch_lines * LINE,
        fx,
        fy,
    };
    let chunk = config.rows_per_task.max(1);
    macro_rules! run {
        ($o:expr) => {
            if force.is_some() {
                k.steps::<_, true>($o, config.isa, nt, chunk)
            } else {
                k.steps::<_, false>($o, config.isa, nt, chunk)
            }
        };
    }
    match op {
        CollisionOperator::Bgk(o) => run!(o),
        CollisionOperator::Trt(o) => run!(o),
        CollisionOperator::Mrt(o) => run!(o),
        CollisionOperator::Kbc(o) => run!(o),
    }
}

/// A raw pointer shared by the row tasks (disjoint rows of `dst`, disjoint halo entries of
/// `src`).
#[derive(Clone, Copy)]
struct Shared(*mut u16);
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

/// Everything a band of rows needs.
#[derive(Clone, Copy)]
struct Half {
    src: Shared,
    dst: Shared,
    layout: Layout,
    /// Buffer offset of population i pulled into node n: `n + offsets[i]`.
    offsets: [isize; Q],
    /// Nodes ahead of a line whose source lines it prefetches (0: none).
    ahead: usize,
    fx: f32,
    fy: f32,
}

const BASE: u8 = 0;
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
const AVX2: u8 = 1;
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
const AVX512: u8 = 2;

/// A cache-line aligned local whose only job is to make LLVM realign a kernel's frame.
#[repr(C, align(64))]
struct FrameAnchor(u8);

/// The nine populations of a line, waiting to be streamed; cache-line aligned.
#[repr(C, align(64))]
struct LineBuffer([[u16; LINE]; Q]);

impl Half {
    /// Rows in tasks of `chunk`, each filling its halo entries and then computing its rows.
    fn steps<C: Collide<f32>, const FORCED: bool>(&self, op: &C, isa: Isa, nt: bool, chunk: usize) -> Option<usize> {
        let ny = self.layout.ny();
        let bad = AtomicUsize::new(usize::MAX);
        (0..ny.div_ceil(chunk)).into_par_iter().for_each(|t| {
            let rows = t * chunk..((t + 1) * chunk).min(ny);
            // SAFETY: the buffers hold the layout (asserted by the caller), this task alone
            // writes the halo entries its rows pull and these rows of dst, and `isa` can run.
            unsafe {
                self.fill_halo(rows.clone());
                if let Some(y) = self.band::<C, FORCED>(op, isa, nt, rows) {
                    bad.fetch_min(y, Ordering::Relaxed);
                }
            }
        });
        let r = bad.load(Ordering::Relaxed);
        (r != usize::MAX).then_some(r)
    }

    /// The periodic images of the halo entries rows `rows` pull: node (x, y) pulls f_i from
    /// (x − e_x, y − e_y), a halo entry only for the row's end nodes or below the first row
    /// and above the last.
    ///
    /// # Safety
    /// `src` holds the layout, `rows` lies within it, and no other thread touches these
    /// entries or writes the interior of `src` meanwhile.
    unsafe fn fill_halo(&self, rows: Range<usize>) {
        let l = &self.layout;
        let (nx, ny) = (l.nx() as isize, l.ny() as isize);
        let f = self.src.0;
        for y in rows {
            for (i, e) in E.iter().enumerate().skip(1) {
                let (ex, ey, p) = (e[0] as isize, e[1] as isize, i * l.plane());
                let ys = y as isize - ey;
                let yw = ys.rem_euclid(ny);
                if ex != 0 {
                    let xt = if ex > 0 { -1 } else { nx };
                    *f.add(p + l.node(xt, ys)) = *f.add(p + l.node(xt.rem_euclid(nx), yw));
                }
                if ys != yw {
                    for x in 0..nx {
                        let xt = x - ex;
                        *f.add(p + l.node(xt, ys)) = *f.add(p + l.node(xt.rem_euclid(nx), yw));
                    }
                }
            }
        }
    }

    /// Rows `rows` through the `isa` instance; the first row holding a bad node.
    ///
    /// # Safety
    /// As [`Half::fill_halo`] for `dst`, with `isa` runnable and the halo of these rows filled.
    unsafe fn band<C: Collide<f32>, const FORCED: bool>(
        &self,
        op: &C,
        isa: Isa,
        nt: bool,
        rows: Range<usize>,
    ) -> Option<usize> {
        #[cfg(not(target_arch = "x86_64"))]
        let _ = nt;
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => self.band_avx512::<C, FORCED>(op, nt, rows),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => self.band_avx2::<C, FORCED>(op, nt, rows),
            _ => self.band_generic::<C, FORCED, BASE, 1>(op, false, rows),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma,f16c")]
    unsafe fn band_avx512<C: Collide<f32>, const FORCED: bool>(
        &self,
        op: &C,
        nt: bool,
        rows: Range<usize>,
    ) -> Option<usize> {
        self.band_generic::<C, FORCED, AVX512, 16>(op, nt, rows)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,f16c")]
    unsafe fn band_avx2<C: Collide<f32>, const FORCED: bool>(
        &self,
        op: &C,
        nt: bool,
        rows: Range<usize>,
    ) -> Option<usize> {
        self.band_generic::<C, FORCED, AVX2, 8>(op, nt, rows)
    }

    #[inline(always)]
    unsafe fn band_generic<C: Collide<f32>, const FORCED: bool, const ISA: u8, const W: usize>(
        &self,
        op: &C,
        nt: bool,
        rows: Range<usize>,
    ) -> Option<usize> {
        // A 64-byte aligned local that escapes makes LLVM realign this frame, and with it the
        // slots it spills vector registers to (as in the f32 and f64 kernel).
        let anchor = FrameAnchor(0);
        std::hint::black_box(&anchor);
        let mut first = None;
        for y in rows {
            if !self.row::<C, FORCED, ISA, W>(op, nt, y) && first.is_none() {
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

    /// One interior row in blocks of W nodes, the last block shifted back to end at the row's
    /// end (it recomputes nodes with the same values: a pull step reads only `src`). With
    /// non-temporal stores, each whole line from the first line boundary on is streamed when
    /// its last block is computed, the first blocks' halves waiting in a line buffer and loaded
    /// back at the width they were stored with (a whole-line load of two half-line stores
    /// cannot be forwarded and waits for them to reach the cache).
    /// False when a node in the row is bad.
    #[inline(always)]
    unsafe fn row<C: Collide<f32>, const FORCED: bool, const ISA: u8, const W: usize>(
        &self,
        op: &C,
        nt: bool,
        y: usize,
    ) -> bool {
        let start = self.layout.node(0, y as isize);
        let end = start + self.layout.nx();
        if end - start < W {
            let mut ok = [true];
            for n in start..end {
                self.block::<C, FORCED, BASE, 1>(op, n, &mut ok, Sink::Store(self.dst.0.add(n), self.layout.plane()));
            }
            return ok[0];
        }
        let mut good = [true; W];
        let mut n = start;
        if nt {
            let off = (self.dst.0.add(start) as usize % 64) / 2;
            let aligned = if off == 0 { start } else { (start + LINE - off).min(end) };
            self.cover::<C, FORCED, ISA, W>(op, start, aligned, start..end, &mut good);
            n = aligned;
            let lines_end = n + (end - n) / LINE * LINE;
            let plane = self.layout.plane();
            let mut line = LineBuffer([[0; LINE]; Q]);
            let head = line.0.as_mut_ptr().cast::<u16>();
            while n < lines_end {
                self.prefetch(n + self.ahead);
                for r in 0..LINE / W - 1 {
                    let sink = Sink::Store(head.add(r * W), LINE);
                    self.block::<C, FORCED, ISA, W>(op, n + r * W, &mut good, sink);
                }
                let sink = Sink::Stream(self.dst.0.add(n), plane, head);
                self.block::<C, FORCED, ISA, W>(op, n + LINE - W, &mut good, sink);
                n += LINE;
            }
        }
        self.cover::<C, FORCED, ISA, W>(op, n, end, start..end, &mut good);
        good.iter().fold(true, |a, &b| a & b)
    }

    /// Nodes lo .. hi of the row `row` in blocks of W with ordinary stores, the last block
    /// clamped to end at `hi` (or to start at the row's start).
    #[inline(always)]
    unsafe fn cover<C: Collide<f32>, const FORCED: bool, const ISA: u8, const W: usize>(
        &self,
        op: &C,
        lo: usize,
        hi: usize,
        row: Range<usize>,
        good: &mut [bool; W],
    ) {
        let plane = self.layout.plane();
        let mut n = lo;
        while n + W <= hi {
            if (n - lo).is_multiple_of(LINE) {
                self.prefetch(n + self.ahead);
            }
            self.block::<C, FORCED, ISA, W>(op, n, good, Sink::Store(self.dst.0.add(n), plane));
            n += W;
        }
        if n < hi {
            let b = hi.saturating_sub(W).max(row.start).min(row.end - W);
            self.block::<C, FORCED, ISA, W>(op, b, good, Sink::Store(self.dst.0.add(b), plane));
        }
    }

    /// Nodes n .. n + W pulled, decoded, collided, encoded and written to `sink`; `good` lane k
    /// turns false when node n + k is bad.
    #[inline(always)]
    unsafe fn block<C: Collide<f32>, const FORCED: bool, const ISA: u8, const W: usize>(
        &self,
        op: &C,
        n: usize,
        good: &mut [bool; W],
        sink: Sink,
    ) {
        let src = self.src.0 as *const u16;
        let ld = |i: usize| load_pack::<ISA, W>(src.offset(n as isize + self.offsets[i]));
        let mut f = [ld(0), ld(1), ld(2), ld(3), ld(4), ld(5), ld(6), ld(7), ld(8)];
        let (rho, u2) = op.collide_block::<W, FORCED, true>(&mut f, self.fx, self.fy);
        let cs2 = CS2 as f32;
        for (k, g) in good.iter_mut().enumerate() {
            // Written with `&` so the test adds no branch; NaN fails both comparisons.
            *g &= (rho.0[k] > 0.0) & (u2.0[k] < cs2);
        }
        match sink {
            Sink::Store(to, stride) => each_population!(i => store_pack::<ISA, W>(to.add(i * stride), &f[i])),
            Sink::Stream(to, plane, head) => {
                each_population!(i => stream_line::<ISA, W>(to.add(i * plane), head.add(i * LINE), &f[i]))
            }
        }
    }

    /// Asks for the source lines that node `n` pulls from to be brought into the cache.
    #[inline(always)]
    fn prefetch(&self, n: usize) {
        if self.ahead == 0 {
            return;
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = n;
        #[cfg(target_arch = "x86_64")]
        each_population!(i => {
            // Only an address: a prefetch never faults, and wrapping arithmetic is defined.
            let p = (self.src.0 as *const u16).wrapping_offset(n as isize + self.offsets[i]);
            // SAFETY: SSE is part of x86-64, and a prefetch reads nothing architecturally.
            unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8) }
        });
    }
}

/// W stored populations from `p` as f32 lanes.
#[inline(always)]
unsafe fn load_pack<const ISA: u8, const W: usize>(p: *const u16) -> Pack<f32, W> {
    let mut out = Pack([0.0f32; W]);
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        if ISA == AVX512 && W == 16 {
            _mm512_storeu_ps(out.0.as_mut_ptr(), _mm512_cvtph_ps(_mm256_loadu_si256(p as *const __m256i)));
            return out;
        }
        if ISA == AVX2 && W == 8 {
            _mm256_storeu_ps(out.0.as_mut_ptr(), _mm256_cvtph_ps(_mm_loadu_si128(p as *const __m128i)));
            return out;
        }
    }
    for (k, o) in out.0.iter_mut().enumerate() {
        *o = decode(*p.add(k));
    }
    out
}

/// W f32 lanes rounded to binary16 (nearest, ties to even) and written from `p` on.
#[inline(always)]
unsafe fn store_pack<const ISA: u8, const W: usize>(p: *mut u16, v: &Pack<f32, W>) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        if ISA == AVX512 && W == 16 {
            let h = _mm512_cvtps_ph::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(_mm512_loadu_ps(v.0.as_ptr()));
            _mm256_storeu_si256(p as *mut __m256i, h);
            return;
        }
        if ISA == AVX2 && W == 8 {
            let h = _mm256_cvtps_ph::<_MM_FROUND_TO_NEAREST_INT>(_mm256_loadu_ps(v.0.as_ptr()));
            _mm_storeu_si128(p as *mut __m128i, h);
            return;
        }
    }
    for (k, x) in v.0.iter().enumerate() {
        *p.add(k) = encode(*x);
    }
}

/// One cache line (`p` 64-byte aligned) with non-temporal stores: its first LINE − W values
/// from `head` (stored there by [`store_pack`], W at a time), the last W encoded from `last`.
/// Each piece of `head` is loaded at the width it was stored with, so the loads are forwarded
/// from the stores (a whole-line load of narrower stores waits for them to reach the cache).
#[inline(always)]
unsafe fn stream_line<const ISA: u8, const W: usize>(p: *mut u16, head: *const u16, last: &Pack<f32, W>) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        if ISA == AVX512 && W == 16 {
            let h =
                _mm512_cvtps_ph::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(_mm512_loadu_ps(last.0.as_ptr()));
            let a = _mm256_load_si256(head as *const __m256i);
            _mm512_stream_si512(p as *mut __m512i, _mm512_inserti64x4::<1>(_mm512_castsi256_si512(a), h));
            return;
        }
        if ISA == AVX2 && W == 8 {
            let h = _mm256_cvtps_ph::<_MM_FROUND_TO_NEAREST_INT>(_mm256_loadu_ps(last.0.as_ptr()));
            let part = |k: usize| _mm_load_si128((head as *const __m128i).add(k));
            let pair = |a: __m128i, b: __m128i| _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(a), b);
            _mm256_stream_si256(p as *mut __m256i, pair(part(0), part(1)));
            _mm256_stream_si256((p as *mut __m256i).add(1), pair(part(2), h));
            return;
        }
    }
    // Not reached (only the vector instances stream); kept exact for any other width.
    std::ptr::copy_nonoverlapping(head, p, LINE - W);
    store_pack::<BASE, W>(p.add(LINE - W), last);
}

/// Where a block's nine populations go.
#[derive(Clone, Copy)]
enum Sink {
    /// Population i to `ptr + i·stride`, ordinary stores.
    Store(*mut u16, usize),
    /// The block completes line i: streamed to `ptr + i·plane` after the values at
    /// `head + i·LINE`.
    Stream(*mut u16, usize, *const u16),
}

#[cfg(test)]
mod tests;
