//! Lab: the 16-bit-storage kernel against the f32 bare kernel, alternated round by round on a
//! pool of RAYON_NUM_THREADS threads. usage: half_lab N ROUNDS [op]
use validation::bench::half::HalfKernelProbe;
use validation::bench::instructions::operator;
use validation::bench::probe::{median, round_robin, BareKernelProbe, Probe};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|v| v.parse().ok()).unwrap_or(2048);
    let rounds: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(5);
    let op = a.get(3).map(String::as_str).unwrap_or("bgk");
    let pool = rayon::ThreadPoolBuilder::new().build().expect("a pool");
    let mut half = HalfKernelProbe::new(n, operator::<f32>(op), &pool, 0.3);
    if std::env::var("STORES").as_deref() == Ok("cached") {
        half = half.with_stores(solver::fluid::stream_collide::Stores::Cached);
    }
    if std::env::var("ISA").as_deref() == Ok("avx2") {
        half = half.with_isa(solver::fluid::stream_collide::Isa::Avx2);
    }
    let layout = solver::fluid::Layout::new(n, n);
    let config = solver::fluid::stream_collide::KernelConfig::auto::<f32>(&layout);
    let mut single = BareKernelProbe::<f32>::new(n, 0.8, false, &pool, 0.3).with(operator::<f32>(op), config);
    let v = round_robin(&mut [&mut half as &mut dyn Probe, &mut single], 1, rounds).expect("runs");
    for (name, s) in ["f16", "f32"].iter().zip(&v) {
        let best = s.values.iter().copied().fold(0.0, f64::max);
        println!("{op} {name}: median {:.1} best {:.1} MLUPS", median(&s.values), best);
    }
}
