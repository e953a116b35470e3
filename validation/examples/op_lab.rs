//! Lab: the bench's operators alternated round by round on its periodic shear wave at one size,
//! on a pool of RAYON_NUM_THREADS threads. usage: op_lab N ROUNDS [f32] [bgk,trt,...]
use validation::bench::instructions::operator;
use validation::bench::probe::{median, round_robin, shear_wave_fluid, FluidProbe, Probe};
fn run<T: solver::real::Real>(n: usize, rounds: usize, ops: &[&'static str]) {
    let pool = rayon::ThreadPoolBuilder::new().build().expect("a pool");
    let mut probes: Vec<FluidProbe<T>> = ops
        .iter()
        .map(|op| FluidProbe::<T>::new(shear_wave_fluid::<T>(n, operator::<T>(op), None), &pool, 0.3))
        .collect();
    let mut refs: Vec<&mut dyn Probe> = probes.iter_mut().map(|p| p as &mut dyn Probe).collect();
    let v = round_robin(&mut refs, 1, rounds).expect("runs");
    for (name, s) in ops.iter().zip(&v) {
        let best = s.values.iter().copied().fold(0.0, f64::max);
        println!("{name}: median {:.1} best {:.1} MLUPS", median(&s.values), best);
    }
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|v| v.parse().ok()).unwrap_or(2048);
    let rounds: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(5);
    let all = ["bgk", "trt", "mrt", "kbc"];
    let ops: Vec<&'static str> = match a.get(4) {
        Some(list) => all.iter().copied().filter(|o| list.split(',').any(|x| x == *o)).collect(),
        None => all[..3].to_vec(),
    };
    if a.get(3).map(String::as_str) == Some("f32") {
        run::<f32>(n, rounds, &ops)
    } else {
        run::<f64>(n, rounds, &ops)
    }
}
