//! Throwaway lab: kernel variants compared in the same run. Not part of the product.
//! usage: kernel_lab SIZE THREADS REPS [variants...]
#![allow(clippy::all)]
use rayon::prelude::*;
use solver::fluid::boundary::{apply_links, build_links};
use solver::fluid::stream_collide::{stream_collide_with, Isa as PIsa, KernelConfig, Stores};
use solver::fluid::{Bgk, Collide, CollisionOperator, Layout, Sides};
use solver::lattice::{equilibrium, CS2, E, Q};
use solver::Real;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

#[derive(Clone, Copy)]
struct P<T>(*mut T);
unsafe impl<T> Send for P<T> {}
unsafe impl<T> Sync for P<T> {}

fn offsets(l: &Layout) -> [isize; Q] {
    let mut o = [0isize; Q];
    for i in 0..Q {
        o[i] = (i * l.plane()) as isize - (E[i][0] as isize + E[i][1] as isize * l.sx() as isize);
    }
    o
}

fn chunk(l: &Layout) -> usize {
    (16_384 / l.nx().max(1)).clamp(1, 64)
}

// ---------------- v0: baseline (copy of the current kernel)
fn v0<T: Real, C: Collide<T>>(src: &[T], dst: &mut [T], l: &Layout, op: &C) -> Option<usize> {
    let off = offsets(l);
    let bad = AtomicUsize::new(usize::MAX);
    let d = P(dst.as_mut_ptr());
    let s = P(src.as_ptr() as *mut T);
    let c = chunk(l);
    (0..l.ny().div_ceil(c)).into_par_iter().for_each(|t| {
        let (d, s) = (d, s);
        for y in t * c..((t + 1) * c).min(l.ny()) {
            if unsafe { row0::<T, C>(s.0, d.0, l, y, &off, op) } {
                bad.fetch_min(y, Ordering::Relaxed);
            }
        }
    });
    let r = bad.load(Ordering::Relaxed);
    (r != usize::MAX).then_some(r)
}

#[inline(always)]
unsafe fn row0<T: Real, C: Collide<T>>(
    src: *const T,
    dst: *mut T,
    l: &Layout,
    y: usize,
    off: &[isize; Q],
    op: &C,
) -> bool {
    let start = l.node(0, y as isize);
    let cs2 = T::from_f64(CS2);
    let mut ok = true;
    for n in start..start + l.nx() {
        let mut f = [T::ZERO; Q];
        for i in 0..Q {
            f[i] = *src.offset(n as isize + off[i]);
        }
        let (rho, ux, uy) = op.collide::<false>(&mut f, T::ZERO, T::ZERO);
        ok &= (rho > T::ZERO) & (ux * ux + uy * uy < cs2);
        for i in 0..Q {
            *dst.add(i * l.plane() + n) = f[i];
        }
    }
    !ok
}

// ---------------- blocked variants
#[derive(Clone, Copy, PartialEq)]
enum Isa {
    Base,
    Avx2,
    Avx512,
}

fn vb<T: Real, C: Collide<T>, const LN: usize, const NT: bool>(
    src: &[T],
    dst: &mut [T],
    l: &Layout,
    op: &C,
    isa: Isa,
    rows: usize,
) -> Option<usize> {
    let off = offsets(l);
    let bad = AtomicUsize::new(usize::MAX);
    let d = P(dst.as_mut_ptr());
    let s = P(src.as_ptr() as *mut T);
    let c = rows;
    (0..l.ny().div_ceil(c)).into_par_iter().for_each(|t| {
        let (d, s) = (d, s);
        let y0 = t * c;
        let y1 = ((t + 1) * c).min(l.ny());
        let b = unsafe {
            match isa {
                Isa::Base => band::<T, C, LN, NT>(s.0, d.0, l, y0, y1, &off, op),
                Isa::Avx2 => band_avx2::<T, C, LN, NT>(s.0, d.0, l, y0, y1, &off, op),
                Isa::Avx512 => band_avx512::<T, C, LN, NT>(s.0, d.0, l, y0, y1, &off, op),
            }
        };
        if let Some(y) = b {
            bad.fetch_min(y, Ordering::Relaxed);
        }
    });
    let r = bad.load(Ordering::Relaxed);
    (r != usize::MAX).then_some(r)
}

#[target_feature(enable = "avx2,fma")]
unsafe fn band_avx2<T: Real, C: Collide<T>, const LN: usize, const NT: bool>(
    s: *const T,
    d: *mut T,
    l: &Layout,
    y0: usize,
    y1: usize,
    off: &[isize; Q],
    op: &C,
) -> Option<usize> {
    band::<T, C, LN, NT>(s, d, l, y0, y1, off, op)
}

#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
unsafe fn band_avx512<T: Real, C: Collide<T>, const LN: usize, const NT: bool>(
    s: *const T,
    d: *mut T,
    l: &Layout,
    y0: usize,
    y1: usize,
    off: &[isize; Q],
    op: &C,
) -> Option<usize> {
    band::<T, C, LN, NT>(s, d, l, y0, y1, off, op)
}

#[inline(always)]
unsafe fn band<T: Real, C: Collide<T>, const LN: usize, const NT: bool>(
    s: *const T,
    d: *mut T,
    l: &Layout,
    y0: usize,
    y1: usize,
    off: &[isize; Q],
    op: &C,
) -> Option<usize> {
    let mut first = None;
    for y in y0..y1 {
        if rowb::<T, C, LN, NT>(s, d, l, y, off, op) && first.is_none() {
            first = Some(y);
        }
    }
    if NT {
        std::arch::x86_64::_mm_sfence();
    }
    first
}

#[inline(always)]
unsafe fn node<T: Real, C: Collide<T>>(
    s: *const T,
    d: *mut T,
    plane: usize,
    n: usize,
    off: &[isize; Q],
    op: &C,
) -> bool {
    let mut f = [T::ZERO; Q];
    for i in 0..Q {
        f[i] = *s.offset(n as isize + off[i]);
    }
    let (rho, ux, uy) = op.collide::<false>(&mut f, T::ZERO, T::ZERO);
    for i in 0..Q {
        *d.add(i * plane + n) = f[i];
    }
    (rho > T::ZERO) & (ux * ux + uy * uy < T::from_f64(CS2))
}

#[inline(always)]
unsafe fn rowb<T: Real, C: Collide<T>, const LN: usize, const NT: bool>(
    s: *const T,
    d: *mut T,
    l: &Layout,
    y: usize,
    off: &[isize; Q],
    op: &C,
) -> bool {
    let start = l.node(0, y as isize);
    let end = start + l.nx();
    let plane = l.plane();
    let mut ok = true;
    let mut n = start;
    if NT {
        // scalar until d + n is 64-byte aligned
        while n < end && (d.add(n) as usize) % 64 != 0 {
            ok &= node(s, d, plane, n, off, op);
            n += 1;
        }
    }
    let cs2 = T::from_f64(CS2);
    while n + LN <= end {
        let mut f = [[T::ZERO; LN]; Q];
        for i in 0..Q {
            let p = s.offset(n as isize + off[i]);
            for k in 0..LN {
                f[i][k] = *p.add(k);
            }
        }
        let mut g = [[T::ZERO; LN]; Q];
        let mut okb = [true; LN];
        for k in 0..LN {
            let mut h = [T::ZERO; Q];
            for i in 0..Q {
                h[i] = f[i][k];
            }
            let (rho, ux, uy) = op.collide::<false>(&mut h, T::ZERO, T::ZERO);
            okb[k] = (rho > T::ZERO) & (ux * ux + uy * uy < cs2);
            for i in 0..Q {
                g[i][k] = h[i];
            }
        }
        for k in 0..LN {
            ok &= okb[k];
        }
        for i in 0..Q {
            let p = d.add(i * plane + n);
            if NT {
                use std::arch::x86_64::*;
                let bytes = LN * std::mem::size_of::<T>();
                let src = g[i].as_ptr() as *const __m256i;
                for c in 0..bytes / 32 {
                    _mm256_stream_si256((p as *mut __m256i).add(c), _mm256_loadu_si256(src.add(c)));
                }
            } else {
                for k in 0..LN {
                    *p.add(k) = g[i][k];
                }
            }
        }
        n += LN;
    }
    while n < end {
        ok &= node(s, d, plane, n, off, op);
        n += 1;
    }
    !ok
}

// ---------------- STREAM-like bandwidth
fn stream(threads: usize, n: usize, reps: usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let a = vec![1.0f64; n];
        let mut b = vec![2.0f64; n];
        let c = vec![3.0f64; n];
        let ch = n / (threads * 8);
        let mut res = vec![];
        for kind in ["copy", "copy_nt", "triad", "triad_nt"] {
            let mut ts = vec![];
            for _ in 0..reps {
                let t = Instant::now();
                match kind {
                    "copy" => b.par_chunks_mut(ch).zip(a.par_chunks(ch)).for_each(|(x, y)| {
                        for (p, q) in x.iter_mut().zip(y) {
                            *p = *q;
                        }
                    }),
                    "triad" => {
                        b.par_chunks_mut(ch).zip(a.par_chunks(ch)).zip(c.par_chunks(ch)).for_each(|((x, y), z)| {
                            for ((p, q), r) in x.iter_mut().zip(y).zip(z) {
                                *p = *q + 3.0 * *r;
                            }
                        })
                    }
                    "copy_nt" => b.par_chunks_mut(ch).zip(a.par_chunks(ch)).for_each(|(x, y)| unsafe { copy_nt(x, y) }),
                    _ => b
                        .par_chunks_mut(ch)
                        .zip(a.par_chunks(ch))
                        .zip(c.par_chunks(ch))
                        .for_each(|((x, y), z)| unsafe { triad_nt(x, y, z) }),
                }
                std::hint::black_box(&mut b);
                ts.push(t.elapsed().as_secs_f64());
            }
            ts.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let bytes = if kind.starts_with("copy") { 16.0 } else { 24.0 } * n as f64;
            res.push(format!("{kind} {:.1} (best {:.1})", bytes / ts[ts.len() / 2] / 1e9, bytes / ts[0] / 1e9));
        }
        println!("stream {threads}T: {} GB/s (counted without write-allocate)", res.join(", "));
    });
}

#[target_feature(enable = "avx2")]
unsafe fn copy_nt(x: &mut [f64], y: &[f64]) {
    use std::arch::x86_64::*;
    let mut i = 0;
    while i < x.len() && (x.as_ptr().add(i) as usize) % 32 != 0 {
        x[i] = y[i];
        i += 1;
    }
    while i + 4 <= x.len() {
        _mm256_stream_pd(x.as_mut_ptr().add(i), _mm256_loadu_pd(y.as_ptr().add(i)));
        i += 4;
    }
    while i < x.len() {
        x[i] = y[i];
        i += 1;
    }
    _mm_sfence();
}
#[target_feature(enable = "avx2,fma")]
unsafe fn triad_nt(x: &mut [f64], y: &[f64], z: &[f64]) {
    use std::arch::x86_64::*;
    let mut i = 0;
    while i < x.len() && (x.as_ptr().add(i) as usize) % 32 != 0 {
        x[i] = y[i] + 3.0 * z[i];
        i += 1;
    }
    let s = _mm256_set1_pd(3.0);
    while i + 4 <= x.len() {
        let v = _mm256_add_pd(_mm256_loadu_pd(y.as_ptr().add(i)), _mm256_mul_pd(s, _mm256_loadu_pd(z.as_ptr().add(i))));
        _mm256_stream_pd(x.as_mut_ptr().add(i), v);
        i += 4;
    }
    while i < x.len() {
        x[i] = y[i] + 3.0 * z[i];
        i += 1;
    }
    _mm_sfence();
}

#[repr(C)]
struct Timespec {
    s: i64,
    ns: i64,
}
extern "C" {
    fn clock_gettime(c: i32, t: *mut Timespec) -> i32;
}
fn thread_cpu() -> f64 {
    let mut t = Timespec { s: 0, ns: 0 };
    unsafe { clock_gettime(3, &mut t) };
    t.s as f64 + t.ns as f64 * 1e-9
}

// ---------------- driver
fn run<T: Real>(nx: usize, threads: usize, reps: usize, variants: &[String], shift_bytes: usize) {
    match std::env::var("OP").as_deref() {
        Ok("trt") => {
            run_op::<T, _>(nx, threads, reps, variants, shift_bytes, solver::fluid::Trt::<T>::new(0.8, 3.0 / 16.0))
        }
        Ok("mrt") => {
            run_op::<T, _>(nx, threads, reps, variants, shift_bytes, solver::fluid::Mrt::<T>::new(0.8, 1.64, 1.54, 1.9))
        }
        _ => run_op::<T, _>(nx, threads, reps, variants, shift_bytes, Bgk::<T>::new(0.8)),
    }
}

fn run_op<T: Real, C: Collide<T> + Into<CollisionOperator<T>> + Copy>(
    nx: usize,
    threads: usize,
    reps: usize,
    variants: &[String],
    shift_bytes: usize,
    op: C,
) {
    let whole: CollisionOperator<T> = op.into();
    let mut l = Layout::new(nx, nx);
    if let Ok(m) = std::env::var("PLANE_MOD") {
        let m: usize = m.parse().unwrap();
        let nodes = l.sx() * (l.ny() + 2);
        let mut p = nodes.div_ceil(512) * 512 + m;
        if p - 512 >= nodes {
            p -= 512;
        }
        l = Layout::with_plane(nx, nx, p).expect("PLANE_MOD gives a plane shorter than the nodes");
    }
    eprintln!(
        "plane = {} elements, plane bytes mod 4096 = {}",
        l.plane(),
        (l.plane() * std::mem::size_of::<T>()) % 4096
    );
    let sides = Sides::periodic();
    let links = build_links::<T>(&l, &sides, None);
    let shift = shift_bytes / std::mem::size_of::<T>();
    let mut store = vec![T::ZERO; 2 * l.len() + 4096 + shift];
    // both buffers at the same 4 KiB phase, then dst moved by `shift`
    let base = store.as_ptr() as usize;
    let a0 = (4096 - base % 4096) % 4096 / std::mem::size_of::<T>();
    let len = l.len();
    let blen = (len * std::mem::size_of::<T>()).div_ceil(4096) * 4096 / std::mem::size_of::<T>();
    let (lo, hi) = store[a0..].split_at_mut(blen);
    let mut src: &mut [T] = &mut lo[..len];
    let mut dst: &mut [T] = &mut hi[shift..shift + len];
    for y in 0..nx {
        for x in 0..nx {
            let feq = equilibrium::<f64>(1.0 + 0.01 * ((x * 7 + y * 3) % 11) as f64 / 11.0, 0.02, -0.01);
            let n = l.node(x as isize, y as isize);
            for i in 0..Q {
                src[l.at(i, n)] = T::from_f64(feq[i]);
                dst[l.at(i, n)] = T::from_f64(feq[i]);
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let steps = ((1e7 / (nx * nx) as f64) as usize).clamp(1, 400);
    let mut out = vec![];
    pool.install(|| {
        let mut ts: Vec<Vec<f64>> = vec![vec![]; variants.len()];
        let mut cs: Vec<Vec<f64>> = vec![vec![]; variants.len()];
        for rep in 0..reps + 1 {
            for (vi, v) in variants.iter().enumerate() {
                let t = Instant::now();
                let c0 = thread_cpu();
                for _ in 0..steps {
                    apply_links(src, &l, &links, T::ONE, (T::ZERO, T::ZERO));
                    let b = match v.as_str() {
                        "v0" => v0(src, dst, &l, &op),
                        "base" => vb::<T, _, 8, false>(src, dst, &l, &op, Isa::Base, chunk(&l)),
                        "avx2" => vb::<T, _, 8, false>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx2_4" => vb::<T, _, 4, false>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx2_4nt" => vb::<T, _, 4, true>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx2_8nt" => vb::<T, _, 8, true>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx2_16" => vb::<T, _, 16, false>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx2_nt" => {
                            if std::mem::size_of::<T>() == 8 {
                                vb::<T, _, 8, true>(src, dst, &l, &op, Isa::Avx2, chunk(&l))
                            } else {
                                vb::<T, _, 16, true>(src, dst, &l, &op, Isa::Avx2, chunk(&l))
                            }
                        }
                        "avx2_nt16" => vb::<T, _, 16, true>(src, dst, &l, &op, Isa::Avx2, chunk(&l)),
                        "avx512" => vb::<T, _, 16, false>(src, dst, &l, &op, Isa::Avx512, chunk(&l)),
                        "avx512_8" => vb::<T, _, 8, false>(src, dst, &l, &op, Isa::Avx512, chunk(&l)),
                        "avx512_nt" => vb::<T, _, 16, true>(src, dst, &l, &op, Isa::Avx512, chunk(&l)),
                        "avx2_band" => vb::<T, _, 8, false>(src, dst, &l, &op, Isa::Avx2, l.ny().div_ceil(threads)),
                        "avx2_nt_band" => vb::<T, _, 8, true>(src, dst, &l, &op, Isa::Avx2, l.ny().div_ceil(threads)),
                        p if p.starts_with("p") => {
                            let parts: Vec<&str> = p.split(':').collect();
                            let mut cfg = KernelConfig::auto::<T>(&l);
                            if parts.len() > 1 {
                                cfg.isa = match parts[1] {
                                    "b" => PIsa::Baseline,
                                    "2" => PIsa::Avx2,
                                    _ => PIsa::Avx512,
                                };
                            }
                            if parts.len() > 2 {
                                cfg.stores = if parts[2] == "nt" { Stores::NonTemporal } else { Stores::Cached };
                            }
                            if parts.len() > 3 {
                                cfg.rows_per_task = parts[3].parse().unwrap();
                            }
                            stream_collide_with(src, dst, &l, &whole, None, cfg)
                        }
                        _ => panic!("variant {v}"),
                    };
                    std::hint::black_box(b);
                    std::mem::swap(&mut src, &mut dst);
                }
                if rep > 0 {
                    ts[vi].push(t.elapsed().as_secs_f64() / steps as f64);
                    cs[vi].push((thread_cpu() - c0) / steps as f64);
                }
            }
        }
        for (vi, v) in variants.iter().enumerate() {
            let ts = &mut ts[vi];
            ts.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let m = (nx * nx) as f64 / ts[ts.len() / 2] / 1e6;
            let best = (nx * nx) as f64 / ts[0] / 1e6;
            let c = &mut cs[vi];
            c.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let cm = (nx * nx) as f64 / c[c.len() / 2] / 1e6;
            out.push(format!("{v}={m:.0}({best:.0};cpu {cm:.0})"));
        }
    });
    // check equality of the last field between variants is done by tests; print a checksum
    let cs: f64 = src.iter().step_by(97).map(|v| v.to_f64()).sum();
    println!("{} {nx}² {threads}T shift={shift_bytes}: {}  [cs {cs:.6}]", T::NAME, out.join(" "));
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a[1] == "stream" {
        let mb: usize = a[2].parse().unwrap();
        let reps: usize = a[3].parse().unwrap();
        for t in [1, 2] {
            stream(t, mb * 1024 * 1024 / 8, reps);
        }
        return;
    }
    let prec = &a[1];
    let nx: usize = a[2].parse().unwrap();
    let threads: usize = a[3].parse().unwrap();
    let reps: usize = a[4].parse().unwrap();
    let shift: usize = a[5].parse().unwrap();
    let variants: Vec<String> = a[6..].to_vec();
    if prec == "f64" {
        run::<f64>(nx, threads, reps, &variants, shift);
    } else {
        run::<f32>(nx, threads, reps, &variants, shift);
    }
}
