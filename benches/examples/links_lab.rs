//! Lab: what the boundary fill of a periodic box costs per step, link by link and
//! planned, against the kernel step. usage: links_lab N ROUNDS [NY walls] (N × NY, walls on
//! every side, as the settling channels)
#![allow(clippy::all)]
use solver::fluid::boundary::{apply_links, build_links};
use solver::fluid::link_plan::LinkPlan;
use solver::fluid::stream_collide::stream_collide;
use solver::fluid::{Bgk, CollisionOperator, Layout, SideCondition, Sides};
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let rounds: usize = a[2].parse().unwrap();
    let walls = a.get(4).is_some_and(|w| w == "walls");
    let ny: usize = a.get(3).map_or(n, |v| v.parse().unwrap());
    let layout = Layout::new(n, ny);
    let sides = if walls { Sides::channel(SideCondition::Wall, SideCondition::Wall) } else { Sides::periodic() };
    let sides = if walls { Sides { west: SideCondition::Wall, east: SideCondition::Wall, ..sides } } else { sides };
    let links = build_links::<f64>(&layout, &sides, None);
    let plan = LinkPlan::new(links.clone());
    let mut f = vec![1.0f64; layout.len()];
    let mut g = f.clone();
    let op: CollisionOperator<f64> = Bgk::new(0.8).into();
    let reps = 2000;
    let (mut t_links, mut t_plan, mut t_step) = (vec![], vec![], vec![]);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| {
        for _ in 0..rounds {
            let t = Instant::now();
            for _ in 0..reps {
                apply_links(&mut f, &layout, &links, 1.0, (0.0, 0.0));
            }
            t_links.push(t.elapsed().as_secs_f64() / reps as f64 * 1e6);
            let t = Instant::now();
            for _ in 0..reps {
                plan.apply(&mut f, &layout, 1.0, (0.0, 0.0));
            }
            t_plan.push(t.elapsed().as_secs_f64() / reps as f64 * 1e6);
            let t = Instant::now();
            for _ in 0..reps / 10 {
                std::hint::black_box(stream_collide(&f, &mut g, &layout, &op, None));
            }
            t_step.push(t.elapsed().as_secs_f64() / (reps / 10) as f64 * 1e6);
        }
    });
    let med = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let (l, p, s) = (med(&mut t_links), med(&mut t_plan), med(&mut t_step));
    println!(
        "{n} × {ny}: {} links; link by link {l:.2} µs, planned {p:.2} µs, kernel step {s:.1} µs (1 thread): {:.1} % → {:.1} % of a step",
        links.len(),
        100.0 * l / s,
        100.0 * p / s
    );
}
