//! Lab: runs `steps` bare kernel steps of one path, for instruction counting under valgrind
//! (difference two step counts). Not part of the product.
//! usage: [LAB_THREADS=t] [LAB_CENTRED=1] [LAB_PF=lines] [LAB_ISA=avx512|avx2|baseline] \
//!   ipu_lab f32|f64 bgk|trt|mrt|kbc forced|free cached|nt N STEPS
#![allow(clippy::all)]
use solver::fluid::stream_collide::{stream_collide_stored, Isa, KernelConfig, Stores};
use solver::fluid::{Bgk, CollisionOperator, Kbc, Layout, Mrt, Trt};
use solver::lattice::equilibrium;
use solver::Real;

fn run<T: Real, C: Into<CollisionOperator<T>>, const F: bool>(op: C, stores: Stores, n: usize, steps: usize) {
    let layout = Layout::new(n, n);
    let mut a = vec![T::ZERO; layout.len()];
    for y in -1..=n as isize {
        for x in -1..=n as isize {
            let feq =
                equilibrium::<f64>(1.0 + 0.001 * ((x + y) % 7) as f64, 0.01 * ((x % 5) as f64 - 2.0) / 2.0, 0.004);
            for (i, v) in feq.iter().enumerate() {
                a[layout.at(i, layout.node(x, y))] = T::from_f64(*v);
            }
        }
    }
    let op: CollisionOperator<T> = op.into();
    let mut b = a.clone();
    let mut cfg = KernelConfig::auto::<T>(&layout);
    cfg.stores = stores;
    if let Some(p) = std::env::var("LAB_PF").ok().and_then(|v| v.parse().ok()) {
        cfg.prefetch_lines = p;
    }
    cfg.isa = match std::env::var("LAB_ISA").as_deref() {
        Ok("avx512") => Isa::Avx512,
        Ok("avx2") => Isa::Avx2,
        Ok("baseline") => Isa::Baseline,
        Ok(other) => panic!("LAB_ISA={other}: avx512, avx2 or baseline"),
        Err(_) => Isa::detect(),
    };
    let (fx, fy) = (T::from_f64(1e-6), T::from_f64(-1e-6));
    let centred = std::env::var("LAB_CENTRED").is_ok_and(|v| v == "1");
    let t0 = std::time::Instant::now();
    for s in 0..steps {
        let (src, dst) = if s % 2 == 0 { (&a, &mut b) } else { (&b, &mut a) };
        let r = stream_collide_stored(src, dst, &layout, &op, F.then_some([fx, fy]), centred, cfg);
        assert!(r.is_none());
    }
    let mlups = (n * n * steps) as f64 / t0.elapsed().as_secs_f64() / 1e6;
    println!("isa={} stores={:?} mlups={mlups:.1}", cfg.isa.name(), cfg.stores);
}

fn go<T: Real>(op: &str, forced: bool, stores: Stores, n: usize, steps: usize) {
    let tau = 0.8;
    match (op, forced) {
        ("bgk", false) => run::<T, _, false>(Bgk::<T>::new(tau), stores, n, steps),
        ("bgk", true) => run::<T, _, true>(Bgk::<T>::new(tau), stores, n, steps),
        ("trt", false) => run::<T, _, false>(Trt::<T>::new(tau, 3.0 / 16.0), stores, n, steps),
        ("trt", true) => run::<T, _, true>(Trt::<T>::new(tau, 3.0 / 16.0), stores, n, steps),
        ("mrt", false) => run::<T, _, false>(Mrt::<T>::new(tau, 1.64, 1.54, 1.9), stores, n, steps),
        ("mrt", true) => run::<T, _, true>(Mrt::<T>::new(tau, 1.64, 1.54, 1.9), stores, n, steps),
        ("kbc", false) => run::<T, _, false>(Kbc::<T>::new(tau), stores, n, steps),
        ("kbc", true) => run::<T, _, true>(Kbc::<T>::new(tau), stores, n, steps),
        _ => panic!("operator"),
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let forced = a[3] == "forced";
    let stores = if a[4] == "nt" { Stores::NonTemporal } else { Stores::Cached };
    let n: usize = a[5].parse().unwrap();
    let steps: usize = a[6].parse().unwrap();
    let threads = std::env::var("LAB_THREADS").ok().and_then(|t| t.parse().ok()).unwrap_or(1);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();
    match a[1].as_str() {
        "f32" => go::<f32>(&a[2], forced, stores, n, steps),
        _ => go::<f64>(&a[2], forced, stores, n, steps),
    }
}
