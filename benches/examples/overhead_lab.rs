//! Throwaway: Fluid::step against the bare kernel, many interleaved samples.
use solver::fluid::stream_collide::stream_collide;
use solver::fluid::{Bgk, CollisionOperator, Fluid, Sides};
use std::time::Instant;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let rounds: usize = a[2].parse().unwrap();
    let steps: usize = a[3].parse().unwrap();
    let threads: usize = std::env::var("THREADS").ok().and_then(|t| t.parse().ok()).unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut fluid = Fluid::<f64>::new(n, n, CollisionOperator::Bgk(Bgk::new(0.8)), &Sides::periodic(), None, None);
    let layout = *fluid.layout();
    let mut src = fluid.populations().to_vec();
    let mut dst = src.clone();
    let op = CollisionOperator::Bgk(Bgk::<f64>::new(0.8));
    let (mut tf, mut tb) = (vec![], vec![]);
    pool.install(|| {
        for r in 0..rounds {
            for k in 0..2 {
                let which = (r + k) % 2;
                let t = Instant::now();
                for _ in 0..steps {
                    if which == 0 {
                        fluid.step().unwrap();
                    } else {
                        std::hint::black_box(stream_collide(&src, &mut dst, &layout, &op, None));
                        std::mem::swap(&mut src, &mut dst);
                    }
                }
                let m = (n * n * steps) as f64 / t.elapsed().as_secs_f64() / 1e6;
                if which == 0 {
                    tf.push(m)
                } else {
                    tb.push(m)
                }
            }
        }
    });
    let med = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    println!(
        "{n}² step {:.1} bare {:.1} ratio {:.3}",
        med(&mut tf),
        med(&mut tb),
        med(&mut tf.clone()) / med(&mut tb.clone())
    );
    println!("step: {:?}", tf.iter().map(|x| x.round()).collect::<Vec<_>>());
    println!("bare: {:?}", tb.iter().map(|x| x.round()).collect::<Vec<_>>());
}
