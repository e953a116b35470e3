//! A STREAM-like measurement of memory bandwidth: copy `b = a` and triad `b = a + 3 c` over
//! arrays far larger than the caches, with ordinary stores (each destination line is read
//! before it is written: write-allocate) and with non-temporal stores (it is not).
//!
//! Bytes are counted as STREAM counts them: 16 per element for copy and 24 for triad, without
//! the write-allocate read. The lattice-Boltzmann byte model (144 B per f64 update) counts the
//! same way, so the ratio of the two is the fraction of the ceiling.

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// One of the four STREAM-like operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StreamOp {
    Copy,
    CopyNonTemporal,
    Triad,
    TriadNonTemporal,
}

impl StreamOp {
    pub const ALL: [StreamOp; 4] =
        [StreamOp::Copy, StreamOp::CopyNonTemporal, StreamOp::Triad, StreamOp::TriadNonTemporal];

    /// Key in `performance.json` ("copy", "copy_nt", "triad", "triad_nt").
    pub fn key(self) -> &'static str {
        match self {
            StreamOp::Copy => "copy",
            StreamOp::CopyNonTemporal => "copy_nt",
            StreamOp::Triad => "triad",
            StreamOp::TriadNonTemporal => "triad_nt",
        }
    }

    /// Bytes moved per element, STREAM's convention (no write-allocate read).
    pub fn bytes_per_element(self) -> f64 {
        match self {
            StreamOp::Copy | StreamOp::CopyNonTemporal => 16.0,
            StreamOp::Triad | StreamOp::TriadNonTemporal => 24.0,
        }
    }

    fn non_temporal(self) -> bool {
        matches!(self, StreamOp::CopyNonTemporal | StreamOp::TriadNonTemporal)
    }

    fn triad(self) -> bool {
        matches!(self, StreamOp::Triad | StreamOp::TriadNonTemporal)
    }
}

/// The three arrays of the measurement.
pub struct StreamArrays {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl StreamArrays {
    /// Three arrays of `bytes` each, touched once so that page faults are not timed.
    pub fn new(bytes: usize) -> Self {
        let n = (bytes / 8).max(1024);
        // The same pages as the kernel's buffers, so that the ceiling is the one they can reach.
        let filled = |v: f64| {
            let mut a = solver::fluid::pages::zeroed::<f64>(n);
            a.fill(v);
            a
        };
        Self { a: filled(1.0), b: filled(2.0), c: filled(0.5) }
    }

    /// Bytes of one array.
    pub fn bytes(&self) -> usize {
        self.a.len() * 8
    }

    /// Runs `op` once on the current rayon pool and returns the bandwidth (GB/s, 10⁹ B/s).
    pub fn measure(&mut self, op: StreamOp) -> f64 {
        let n = self.a.len();
        // Enough chunks for every thread, each a multiple of a cache line.
        let chunk = (n / (rayon::current_num_threads() * 4)).max(64) / 8 * 8;
        let t = Instant::now();
        let (a, c) = (&self.a, &self.c);
        if op.triad() {
            self.b
                .par_chunks_mut(chunk)
                .zip(a.par_chunks(chunk))
                .zip(c.par_chunks(chunk))
                .for_each(|((b, a), c)| triad(b, a, c, op.non_temporal()));
        } else {
            self.b.par_chunks_mut(chunk).zip(a.par_chunks(chunk)).for_each(|(b, a)| copy(b, a, op.non_temporal()));
        }
        let secs = t.elapsed().as_secs_f64();
        std::hint::black_box(&mut self.b);
        op.bytes_per_element() * n as f64 / secs / 1e9
    }
}

/// `b = a`, written with explicit vector loads and stores so that it cannot become a `memcpy`
/// call (which picks its own store kind), in the widest registers the CPU has: the kernel
/// streams whole cache lines with AVX-512, and 16-byte streaming stores were measured slower.
fn copy(b: &mut [f64], a: &[f64], nt: bool) {
    let n = b.len().min(a.len());
    let (b, a) = (&mut b[..n], &a[..n]);
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: each instance runs only where its features were detected.
        if is_x86_feature_detected!("avx512f") {
            return unsafe { wide::copy_avx512(b, a, nt) };
        }
        if is_x86_feature_detected!("avx") {
            return unsafe { wide::copy_avx(b, a, nt) };
        }
        unsafe { wide::copy_sse2(b, a, nt) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = nt;
        for (x, y) in b.iter_mut().zip(a) {
            *x = std::hint::black_box(*y);
        }
    }
}

/// `b = a + 3 c`, like [`copy`].
fn triad(b: &mut [f64], a: &[f64], c: &[f64], nt: bool) {
    let n = b.len().min(a.len()).min(c.len());
    let (b, a, c) = (&mut b[..n], &a[..n], &c[..n]);
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: each instance runs only where its features were detected.
        if is_x86_feature_detected!("avx512f") {
            return unsafe { wide::triad_avx512(b, a, c, nt) };
        }
        if is_x86_feature_detected!("avx") {
            return unsafe { wide::triad_avx(b, a, c, nt) };
        }
        unsafe { wide::triad_sse2(b, a, c, nt) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = nt;
        for ((x, y), z) in b.iter_mut().zip(a).zip(c) {
            *x = *y + 3.0 * *z;
        }
    }
}

/// The x86-64 instances: a scalar prologue to the register alignment, whole registers, a
/// scalar tail, and a fence after streaming stores.
#[cfg(target_arch = "x86_64")]
mod wide {
    use std::arch::x86_64::*;

    macro_rules! instance {
        ($copy:ident, $triad:ident, $feature:literal, $lanes:literal, $load:ident, $store:ident, $stream:ident,
         $add:ident, $mul:ident, $set1:ident) => {
            #[target_feature(enable = $feature)]
            pub unsafe fn $copy(b: &mut [f64], a: &[f64], nt: bool) {
                let n = b.len();
                let (pb, pa) = (b.as_mut_ptr(), a.as_ptr());
                let mut i = 0;
                while i < n && !(pb.add(i) as usize).is_multiple_of($lanes * 8) {
                    *pb.add(i) = *pa.add(i);
                    i += 1;
                }
                while i + $lanes <= n {
                    let v = $load(pa.add(i));
                    if nt {
                        $stream(pb.add(i), v);
                    } else {
                        $store(pb.add(i), v);
                    }
                    i += $lanes;
                }
                while i < n {
                    *pb.add(i) = *pa.add(i);
                    i += 1;
                }
                if nt {
                    _mm_sfence();
                }
            }

            #[target_feature(enable = $feature)]
            pub unsafe fn $triad(b: &mut [f64], a: &[f64], c: &[f64], nt: bool) {
                let n = b.len();
                let (pb, pa, pc) = (b.as_mut_ptr(), a.as_ptr(), c.as_ptr());
                let three = $set1(3.0);
                let mut i = 0;
                while i < n && !(pb.add(i) as usize).is_multiple_of($lanes * 8) {
                    *pb.add(i) = *pa.add(i) + 3.0 * *pc.add(i);
                    i += 1;
                }
                while i + $lanes <= n {
                    let v = $add($load(pa.add(i)), $mul(three, $load(pc.add(i))));
                    if nt {
                        $stream(pb.add(i), v);
                    } else {
                        $store(pb.add(i), v);
                    }
                    i += $lanes;
                }
                while i < n {
                    *pb.add(i) = *pa.add(i) + 3.0 * *pc.add(i);
                    i += 1;
                }
                if nt {
                    _mm_sfence();
                }
            }
        };
    }

    instance!(
        copy_sse2,
        triad_sse2,
        "sse2",
        2,
        _mm_loadu_pd,
        _mm_store_pd,
        _mm_stream_pd,
        _mm_add_pd,
        _mm_mul_pd,
        _mm_set1_pd
    );
    instance!(
        copy_avx,
        triad_avx,
        "avx",
        4,
        _mm256_loadu_pd,
        _mm256_store_pd,
        _mm256_stream_pd,
        _mm256_add_pd,
        _mm256_mul_pd,
        _mm256_set1_pd
    );
    instance!(
        copy_avx512,
        triad_avx512,
        "avx512f",
        8,
        _mm512_loadu_pd,
        _mm512_store_pd,
        _mm512_stream_pd,
        _mm512_add_pd,
        _mm512_mul_pd,
        _mm512_set1_pd
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copy_and_triad_compute_what_they_say_for_every_store_kind() {
        let mut s = StreamArrays::new(8 * 5000 + 24);
        for op in StreamOp::ALL {
            let gbs = s.measure(op);
            assert!(gbs.is_finite() && gbs > 0.0);
            let expect = if op.triad() { 1.0 + 3.0 * 0.5 } else { 1.0 };
            assert!(s.b.iter().all(|&x| x == expect), "{op:?}");
            s.b.iter_mut().for_each(|x| *x = 2.0);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn every_instruction_set_instance_computes_the_same() {
        let a: Vec<f64> = (0..1001).map(|i| i as f64).collect();
        let c: Vec<f64> = (0..1001).map(|i| 0.5 * i as f64).collect();
        for nt in [false, true] {
            for offset in 0..3 {
                let mut b = vec![0.0; 1001];
                // SAFETY: SSE2 is part of x86-64; the wider ones are checked first.
                unsafe { wide::triad_sse2(&mut b[offset..], &a[offset..], &c[offset..], nt) };
                assert!(b[offset..].iter().enumerate().all(|(i, x)| *x == 2.5 * (i + offset) as f64));
                if is_x86_feature_detected!("avx") {
                    let mut b = vec![0.0; 1001];
                    unsafe { wide::copy_avx(&mut b[offset..], &a[offset..], nt) };
                    assert_eq!(&b[offset..], &a[offset..]);
                }
                let mut b = vec![0.0; 1001];
                unsafe { wide::copy_sse2(&mut b[offset..], &a[offset..], nt) };
                assert_eq!(&b[offset..], &a[offset..]);
            }
        }
    }
}
