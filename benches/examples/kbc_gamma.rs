//! Lab: KBC's stabiliser γ on the Taylor–Green vortex (diffusive scaling u = 0.1 at N = 16,
//! Re = 100, τ = 0.548, one e-folding time): the error, γ's distribution over the nodes after
//! the last step, and the entropic products behind it. Not part of the product.
//! usage: kbc_gamma f32|f64 N [N ...]; kbc_gamma probe f32|f64 kbc|bgk N STEPS (one thread, at
//! rest, τ = 0.8: the instruction probe of `lbdem bench`, for valgrind)
#![allow(clippy::all)]
use solver::fluid::{Bgk, CollisionOperator, Fluid, Kbc, Sides};
use solver::initial_field::InitialField;
use solver::lattice::{equilibrium, moments, CS2, E, Q, W};
use solver::Real;
use std::f64::consts::PI;

fn pct(v: &mut Vec<f64>, p: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let k = ((v.len() - 1) as f64 * p).round() as usize;
    v[k]
}

fn run<T: Real>(n: usize) {
    let u0 = 0.1 * 16.0 / n as f64;
    let nu = u0 * n as f64 / 100.0;
    let tau = nu / CS2 + 0.5;
    let op = Kbc::<T>::new(tau);
    let mut fluid = Fluid::<T>::new(n, n, CollisionOperator::Kbc(op), &Sides::periodic(), None, None);
    let field = InitialField::TaylorGreen { amplitude: u0 };
    fluid.initialise_populations(|i, j| field.populations(i, j, n, n, tau, u0));
    let k = 2.0 * PI / n as f64;
    let steps = (1.0 / (2.0 * nu * k * k)).round() as u64;
    for _ in 0..steps {
        fluid.step().unwrap();
    }
    let d = (-2.0 * nu * k * k * steps as f64).exp();
    let (mut num, mut den) = (0.0, 0.0);
    let beta = 1.0 / (2.0 * tau);
    let eps = if std::mem::size_of::<T>() == 4 { f32::EPSILON as f64 } else { f64::EPSILON };
    let floor = (16.0 * eps).powi(2);
    let (mut gam, mut hr, mut ratio, mut cosv) = (vec![], vec![], vec![], vec![]);
    let (mut out, mut below) = (0usize, 0usize);
    let mut out_ratio = vec![];
    let mut worst = (0.0f64, 0usize, 0usize, 0.0f64, 0.0f64, 0.0f64);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            let u = fluid.velocity(i, j);
            let ue = [-u0 * (k * x).cos() * (k * y).sin() * d, u0 * (k * x).sin() * (k * y).cos() * d];
            num += (u[0] - ue[0]).powi(2) + (u[1] - ue[1]).powi(2);
            den += ue[0] * ue[0] + ue[1] * ue[1];
            let mut f = [T::ZERO; Q];
            for (q, fq) in f.iter_mut().enumerate() {
                let xs = (i as i32 - E[q][0]).rem_euclid(n as i32) as usize;
                let ys = (j as i32 - E[q][1]).rem_euclid(n as i32) as usize;
                *fq = fluid.node_populations(xs, ys)[q];
            }
            let g = op.stabiliser(&f, T::ZERO, T::ZERO, false).to_f64();
            // The same products in f64 from the T populations.
            let f64s: [f64; Q] = f.map(|v| v.to_f64());
            let (rho, jx, jy) = moments(&f64s);
            let feq = equilibrium(rho, jx / rho, jy / rho);
            let dd: [f64; Q] = std::array::from_fn(|q| f64s[q] - feq[q]);
            let n4 = 0.25 * (dd[1] + dd[3] - dd[2] - dd[4]);
            let p4 = 0.25 * (dd[5] - dd[6] + dd[7] - dd[8]);
            let ds = [0.0, n4, -n4, n4, -n4, p4, -p4, p4, -p4];
            let (mut ss, mut sh, mut hh) = (0.0, 0.0, 0.0);
            for q in 0..Q {
                let h = dd[q] - ds[q];
                ss += ds[q] * ds[q] / feq[q];
                sh += ds[q] * h / feq[q];
                hh += h * h / feq[q];
            }
            let _ = W;
            gam.push(g);
            hr.push(hh / rho / floor);
            ratio.push((hh / ss).sqrt());
            cosv.push(sh / (ss * hh).sqrt());
            if hh <= floor * rho {
                below += 1;
            }
            if !(0.0..=2.0 / beta).contains(&g) {
                out += 1;
                out_ratio.push((hh / ss).sqrt());
            }
            let dev = (g - 2.0 * tau).abs();
            if dev > worst.0 {
                worst = (dev, i, j, g, (hh / ss).sqrt(), hh / rho / floor);
            }
        }
    }
    let err = (num / den).sqrt();
    let m = gam.len();
    println!(
        "{} N={n} tau={tau:.4} u0={u0:.4} steps={steps} error={err:.4e}  2/beta={:.3}",
        if std::mem::size_of::<T>() == 4 { "f32" } else { "f64" },
        2.0 / beta
    );
    let ps = [0.0, 0.001, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 0.999, 1.0];
    let line = |name: &str, v: &mut Vec<f64>| {
        let s: Vec<String> = ps.iter().map(|&p| format!("{:.3e}", pct(v, p))).collect();
        println!("  {name:>10} p0,.1%,1%,5%,25%,50%,75%,95%,99%,99.9%,100%: {}", s.join(" "));
    };
    line("gamma", &mut gam);
    line("hh/(fl rho)", &mut hr);
    line("|h|/|s|", &mut ratio);
    line("cos(s,h)", &mut cosv);
    println!(
        "  nodes {m}: below floor {below}, gamma outside [0, 2/beta] {out} ({:.2}%){}",
        100.0 * out as f64 / m as f64,
        if out_ratio.is_empty() {
            String::new()
        } else {
            format!(", their median |h|/|s| {:.3e}", pct(&mut out_ratio, 0.5))
        }
    );
    println!(
        "  largest |gamma - 2 tau|: {:.3} at ({}, {}): gamma {:.3}, |h|/|s| {:.3e}, hh/(floor rho) {:.3e}",
        worst.0, worst.1, worst.2, worst.3, worst.4, worst.5
    );
}

fn probe<T: Real>(op: &str, n: usize, steps: usize) {
    let op = if op == "bgk" { CollisionOperator::Bgk(Bgk::new(0.8)) } else { CollisionOperator::Kbc(Kbc::new(0.8)) };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut fluid = Fluid::<T>::new(n, n, op, &Sides::periodic(), None, None);
    pool.install(|| (0..steps).for_each(|_| fluid.step().unwrap()));
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a[1] == "probe" {
        let (n, steps) = (a[4].parse().unwrap(), a[5].parse().unwrap());
        return if a[2] == "f32" { probe::<f32>(&a[3], n, steps) } else { probe::<f64>(&a[3], n, steps) };
    }
    for s in &a[2..] {
        let n: usize = s.parse().unwrap();
        if a[1] == "f32" {
            run::<f32>(n)
        } else {
            run::<f64>(n)
        }
    }
}
