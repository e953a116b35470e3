//! Lab: the bare kernel at one size with several prefetch distances and task sizes, alternated
//! round by round on a pool of RAYON_NUM_THREADS threads. usage: pf_lab N ROUNDS f32|f64 OP
//! LINES[:ROWS],... (ROWS 0 or absent: the automatic rows per task)
use solver::fluid::stream_collide::KernelConfig;
use solver::fluid::Layout;
use validation::bench::instructions::operator;
use validation::bench::probe::{median, round_robin, BareKernelProbe, Probe};
fn run<T: solver::real::Real>(n: usize, rounds: usize, op: &'static str, ds: &[(usize, usize)]) {
    let pool = rayon::ThreadPoolBuilder::new().build().expect("a pool");
    let auto = KernelConfig::auto::<T>(&Layout::new(n, n));
    let mut probes: Vec<BareKernelProbe<T>> = ds
        .iter()
        .map(|&(d, r)| {
            BareKernelProbe::<T>::new(n, 0.8, false, &pool, 0.3).with(
                operator::<T>(op),
                KernelConfig { prefetch_lines: d, rows_per_task: if r == 0 { auto.rows_per_task } else { r }, ..auto },
            )
        })
        .collect();
    let mut refs: Vec<&mut dyn Probe> = probes.iter_mut().map(|p| p as &mut dyn Probe).collect();
    let v = round_robin(&mut refs, 1, rounds).expect("runs");
    for (d, s) in ds.iter().zip(&v) {
        let best = s.values.iter().copied().fold(0.0, f64::max);
        println!("{op} pf:rpt {d:?}: median {:.1} best {:.1} MLUPS", median(&s.values), best);
    }
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let rounds: usize = a[2].parse().unwrap();
    let f32 = a[3] == "f32";
    let op: &'static str = Box::leak(a[4].clone().into_boxed_str());
    let ds: Vec<(usize, usize)> = a[5]
        .split(',')
        .map(|x| {
            let mut p = x.split(':');
            (p.next().unwrap().parse().unwrap(), p.next().map_or(0, |r| r.parse().unwrap()))
        })
        .collect();
    if f32 {
        run::<f32>(n, rounds, op, &ds)
    } else {
        run::<f64>(n, rounds, op, &ds)
    }
}
