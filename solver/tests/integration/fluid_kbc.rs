//! The entropic KBC operator (Karlin, Bösch & Chikatamarla 2014): conservation per collision,
//! its reduction to BGK, its entropic stabiliser where it is known in closed form, second-order
//! convergence on the Taylor–Green vortex, and thread-count independence.

use solver::fluid::{Bgk, Collide, CollisionOperator, Fluid, Kbc, Sides};
use solver::lattice::{equilibrium, moments, CS2, E, Q, W};
use solver::Real;
use std::f64::consts::PI;

/// A state far from equilibrium: every moment of the non-equilibrium part is non-zero.
fn strongly_perturbed() -> [f64; Q] {
    let mut f = equilibrium(1.03, 0.08, -0.05);
    let p = [0.004, -0.006, 0.005, 0.002, -0.003, 0.0012, -0.0009, 0.0016, -0.0004];
    for i in 0..Q {
        f[i] += p[i];
    }
    f
}

fn max_diff(a: &[f64; Q], b: &[f64; Q]) -> f64 {
    (0..Q).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn a_collision_conserves_mass_and_momentum_and_adds_the_force() {
    // Round-off of sums of nine O(0.1) values: a few ulps of 1.
    for tau in [0.500_01, 0.51, 0.8, 1.7] {
        let op = Kbc::<f64>::new(tau);
        let f0 = strongly_perturbed();
        let (r0, jx0, jy0) = moments(&f0);
        let mut f = f0;
        op.collide::<false>(&mut f, 0.0, 0.0);
        let (r1, jx1, jy1) = moments(&f);
        let dev = [(r1 - r0).abs(), (jx1 - jx0).abs(), (jy1 - jy0).abs()];
        assert!(dev.iter().all(|d| *d < 1e-15), "τ = {tau}: {dev:?}");
        let (fx, fy) = (3e-4, -2e-4);
        let mut g = f0;
        op.collide::<true>(&mut g, fx, fy);
        let (r2, jx2, jy2) = moments(&g);
        let dev = [(r2 - r0).abs(), (jx2 - jx0 - fx).abs(), (jy2 - jy0 - fy).abs()];
        assert!(dev.iter().all(|d| *d < 1e-15), "forced, τ = {tau}: {dev:?}");
    }
    // f32: the same to a few f32 ulps.
    let op = Kbc::<f32>::new(0.52);
    let f0: [f32; Q] = strongly_perturbed().map(|v| v as f32);
    let (r0, jx0, jy0) = moments(&f0);
    let mut f = f0;
    op.collide::<true>(&mut f, 1e-4, 2e-4);
    let (r1, jx1, jy1) = moments(&f);
    assert!((r1 - r0).abs() < 1e-6 && (jx1 - jx0 - 1e-4).abs() < 1e-6 && (jy1 - jy0 - 2e-4).abs() < 1e-6);
}

/// Equilibrium at (ρ, u) plus a pure deviatoric-stress perturbation (N = Π_xx − Π_yy and
/// Π_xy only), built from the D2Q9 moment inversion: the higher-order part Δh is zero.
fn equilibrium_plus_shear(rho: f64, ux: f64, uy: f64, n: f64, pxy: f64) -> [f64; Q] {
    let mut f = equilibrium(rho, ux, uy);
    let s = [0.0, n / 4.0, -n / 4.0, n / 4.0, -n / 4.0, pxy / 4.0, -pxy / 4.0, pxy / 4.0, -pxy / 4.0];
    for i in 0..Q {
        f[i] += s[i];
    }
    f
}

#[test]
fn at_equilibrium_plus_a_small_shear_it_is_bgk() {
    // Δh vanishes (to round-off, below the operator's floor), so γ falls back to 2 and the
    // update is BGK's: equal to 2e-16 (round-off of the O(0.5) populations), small or large.
    for tau in [0.5001, 0.6, 1.3] {
        for (n, pxy) in [(1e-6, -2e-6), (1e-3, 4e-4), (2e-2, -1e-2)] {
            let f0 = equilibrium_plus_shear(1.01, 0.07, -0.04, n, pxy);
            let (mut a, mut b) = (f0, f0);
            assert_eq!(Kbc::<f64>::new(tau).stabiliser(&a, 0.0, 0.0, false), 2.0, "τ = {tau}");
            Kbc::<f64>::new(tau).collide::<false>(&mut a, 0.0, 0.0);
            Bgk::<f64>::new(tau).collide::<false>(&mut b, 0.0, 0.0);
            assert!(max_diff(&a, &b) < 2e-16, "τ = {tau}, shear {n}: {}", max_diff(&a, &b));
        }
    }
}

#[test]
fn at_rest_the_stabiliser_is_two_tau_and_at_tau_one_kbc_is_bgk() {
    // At u = 0 the shear and higher-order parts are orthogonal in the entropic scalar
    // product (f^eq = ρ w_i), so γ = 1/β = 2τ exactly, whatever the perturbation; at τ = 1
    // that is γ = 2, BGK. Tolerances: round-off of the ratio of two O(1e-5) sums.
    let mut f0 = equilibrium::<f64>(0.98, 0.0, 0.0);
    // A perturbation with zero mass and momentum but every other moment.
    let p = [0.004, -0.001, 0.002, -0.001, 0.002, -0.0005, -0.0015, -0.0005, -0.0015];
    for i in 0..Q {
        f0[i] += p[i];
    }
    let (_, jx, jy) = moments(&f0);
    assert!(jx.abs() < 1e-16 && jy.abs() < 1e-16);
    for tau in [0.5001, 0.55, 0.8, 1.0, 2.0] {
        let g = Kbc::<f64>::new(tau).stabiliser(&f0, 0.0, 0.0, false);
        assert!((g - 2.0 * tau).abs() < 1e-12, "τ = {tau}: γ = {g}");
    }
    let (mut a, mut b) = (f0, f0);
    Kbc::<f64>::new(1.0).collide::<false>(&mut a, 0.0, 0.0);
    Bgk::<f64>::new(1.0).collide::<false>(&mut b, 0.0, 0.0);
    assert!(max_diff(&a, &b) < 1e-16, "{}", max_diff(&a, &b));
    // Away from rest γ departs from 2τ, and the update from BGK's: the test can fail.
    // (At τ = 1 the formula gives γ = 2 for any state.)
    let moving = strongly_perturbed();
    let g = Kbc::<f64>::new(0.6).stabiliser(&moving, 0.0, 0.0, false);
    assert!((g - 1.2).abs() > 1e-3, "γ = {g}");
}

/// γ from Karlin et al.'s formula without bounds, ⟨X|Y⟩ = Σ X_i Y_i / f_i^eq (unforced).
fn unbounded_gamma(f: &[f64; Q], tau: f64) -> f64 {
    let (rho, jx, jy) = moments(f);
    let feq = equilibrium(rho, jx / rho, jy / rho);
    let d: [f64; Q] = std::array::from_fn(|i| f[i] - feq[i]);
    let (n4, p4) = ((d[1] + d[3] - d[2] - d[4]) / 4.0, (d[5] - d[6] + d[7] - d[8]) / 4.0);
    let ds = [0.0, n4, -n4, n4, -n4, p4, -p4, p4, -p4];
    let (mut sh, mut hh) = (0.0, 0.0);
    for i in 0..Q {
        sh += ds[i] * (d[i] - ds[i]) / feq[i];
        hh += (d[i] - ds[i]).powi(2) / feq[i];
    }
    2.0 * tau - (2.0 - 2.0 * tau) * sh / hh
}

#[test]
fn the_stabiliser_is_the_entropic_formula_on_a_state_far_from_equilibrium() {
    // The operator weights its products by pair products of f^eq_i / w_i; the reference
    // divides by f^eq_i. At ρ = 1.03 and at the same state scaled to ρ = 1.34 (γ is invariant
    // under f → c f), at several τ where the formula stays inside [0, 4τ].
    for scale in [1.0, 1.3] {
        let f = strongly_perturbed().map(|x| scale * x);
        for tau in [0.51, 0.6, 0.9] {
            let reference = unbounded_gamma(&f, tau);
            assert!((0.0..=4.0 * tau).contains(&reference), "τ = {tau}: reference γ = {reference}");
            let g = Kbc::<f64>::new(tau).stabiliser(&f, 0.0, 0.0, false);
            assert!(
                (g - reference).abs() < 1e-10 * reference.abs(),
                "ρ scale {scale}, τ = {tau}: γ = {g}, reference {reference}"
            );
        }
    }
}

#[test]
fn zero_centred_storage_collides_as_the_plain_populations_do() {
    // The same state stored as f_i and as f_i − w_i: the collided populations agree to
    // round-off of the O(1) weights (the two forms round differently), forced and free.
    let kbc = Kbc::<f64>::new(0.52);
    let f = strongly_perturbed();
    for (fx, fy, forced) in [(0.0, 0.0, false), (2e-4, -1e-4, true)] {
        let (mut plain, mut centred) = (f, std::array::from_fn(|i| f[i] - W[i]));
        if forced {
            kbc.collide_stored::<true, false>(&mut plain, fx, fy);
            kbc.collide_stored::<true, true>(&mut centred, fx, fy);
        } else {
            kbc.collide_stored::<false, false>(&mut plain, fx, fy);
            kbc.collide_stored::<false, true>(&mut centred, fx, fy);
        }
        let back: [f64; Q] = std::array::from_fn(|i| centred[i] + W[i]);
        assert!(max_diff(&plain, &back) < 1e-15, "forced {forced}: {:e}", max_diff(&plain, &back));
    }
}

#[test]
fn the_stabiliser_stays_in_zero_to_two_over_beta_where_the_formula_leaves_it() {
    // Equilibrium plus a shear and a higher-order part (the fourth moment A: +a on f_0, −a/2 on
    // the axes, +a/4 on the diagonals, no mass, momentum or stress) 1e4 times smaller: the
    // ratio ⟨Δs|Δh⟩/⟨Δh|Δh⟩ puts the formula's γ far outside [0, 2/β] = [0, 4τ], with either
    // sign of a; the operator uses the nearer bound, so βγ ∈ [0, 2].
    let tau = 0.55;
    let mut seen = [false; 2];
    for a in [2e-7, -2e-7] {
        let mut f = equilibrium_plus_shear(1.0, 0.06, 0.03, 2e-3, -1e-3);
        let h = [a, -a / 2.0, -a / 2.0, -a / 2.0, -a / 2.0, a / 4.0, a / 4.0, a / 4.0, a / 4.0];
        for i in 0..Q {
            f[i] += h[i];
        }
        let free = unbounded_gamma(&f, tau);
        assert!(!(0.0..=4.0 * tau).contains(&free), "a = {a}: the formula gives γ = {free}");
        let g = Kbc::<f64>::new(tau).stabiliser(&f, 0.0, 0.0, false);
        let bound = if free < 0.0 { 0.0 } else { 4.0 * tau };
        assert_eq!(g, bound, "a = {a}: formula {free}");
        seen[(free < 0.0) as usize] = true;
    }
    assert!(seen[0] && seen[1], "both bounds reached: {seen:?}");
}

/// The decaying Taylor–Green vortex (diffusive scaling, one e-folding time) with KBC at
/// relaxation time τ and amplitude u0 on n × n, initialised with the Chapman–Enskog
/// non-equilibrium. Returns the relative L2 velocity error and the range of γ over the final
/// step's nodes.
fn taylor_green(n: usize, tau: f64, u0: f64) -> (f64, f64, f64) {
    let nu = CS2 * (tau - 0.5);
    let k = 2.0 * PI / n as f64;
    let exact = |x: f64, y: f64, t: f64| {
        let d = (-2.0 * nu * k * k * t).exp();
        let p = -(u0 * u0 / 4.0) * ((2.0 * k * x).cos() + (2.0 * k * y).cos()) * d * d;
        (-u0 * (k * x).cos() * (k * y).sin() * d, u0 * (k * x).sin() * (k * y).cos() * d, p)
    };
    let op = Kbc::<f64>::new(tau);
    let mut fluid = Fluid::<f64>::new(n, n, CollisionOperator::Kbc(op), &Sides::periodic(), None, None);
    fluid.initialise_populations(|i, j| {
        let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
        let (u, v, p) = exact(x, y, 0.0);
        let rho = 1.0 + p / CS2;
        let (cx, sx, cy, sy) = ((k * x).cos(), (k * x).sin(), (k * y).cos(), (k * y).sin());
        let grad = [[u0 * k * sx * sy, u0 * k * cx * cy], [-u0 * k * cx * cy, -u0 * k * sx * sy]];
        let feq = equilibrium(rho, u, v);
        let mut f = [0.0; Q];
        for q in 0..Q {
            let e = [E[q][0] as f64, E[q][1] as f64];
            let qd: f64 = (0..2).flat_map(|a| (0..2).map(move |b| (a, b))).map(|(a, b)| e[a] * e[b] * grad[a][b]).sum();
            // Stored populations are post-collision: f^eq + (1 − 1/τ) f^neq.
            f[q] = feq[q] + (1.0 - 1.0 / tau) * (-tau * W[q] * rho / CS2 * qd);
        }
        f
    });
    let steps = (1.0 / (2.0 * nu * k * k)).round() as u64;
    for _ in 0..steps {
        fluid.step().expect("Taylor–Green diverged");
    }
    let (mut num, mut den) = (0.0, 0.0);
    let (mut gmin, mut gmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let t = fluid.steps() as f64;
    for j in 0..n {
        for i in 0..n {
            let u = fluid.velocity(i, j);
            let (ue, ve, _) = exact(i as f64 + 0.5, j as f64 + 0.5, t);
            num += (u[0] - ue).powi(2) + (u[1] - ve).powi(2);
            den += ue * ue + ve * ve;
            // The populations the next collision at (i, j) sees: pulled from (i, j) − e_q.
            let mut f = [0.0; Q];
            for (q, fq) in f.iter_mut().enumerate() {
                let x = (i as i32 - E[q][0]).rem_euclid(n as i32) as usize;
                let y = (j as i32 - E[q][1]).rem_euclid(n as i32) as usize;
                *fq = fluid.node_populations(x, y)[q];
            }
            let g = op.stabiliser(&f, 0.0, 0.0, false);
            gmin = gmin.min(g);
            gmax = gmax.max(g);
        }
    }
    ((num / den).sqrt(), gmin, gmax)
}

#[test]
fn taylor_green_converges_at_second_order() {
    // Diffusive scaling from U₀ = 0.08 at N = 8 (Ma = 0.14) to N = 128; τ = 0.8. N = 8 is
    // under-resolved (8 nodes per wavelength) and the stabiliser is active at every level: γ
    // stays near 2τ = 1.6 (measured 1.56–1.63 at N = 8, 1.45–1.69 at N = 128), never near BGK's 2.
    let tau = 0.8;
    let mut pts = Vec::new();
    for n in [8usize, 16, 32, 64, 128] {
        let (e, gmin, gmax) = taylor_green(n, tau, 0.08 * 8.0 / n as f64);
        assert!(gmax < 1.8 && gmin > 1.3, "N = {n}: γ ∈ [{gmin}, {gmax}]");
        pts.push(((n as f64).ln(), e.ln()));
    }
    // Least-squares slope of ln e against ln N over all five levels (pairwise, the measured
    // orders are 2.15, 1.98, 1.96, 2.15: the fit, not each pair, is what is asserted).
    let m = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / m, pts.iter().map(|p| p.1).sum::<f64>() / m);
    let order =
        -pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((1.9..=2.1).contains(&order), "observed order {order}");
}

#[test]
fn taylor_green_at_the_accuracy_studys_diffusive_scaling_converges_at_second_order() {
    // The accuracy study's KBC family: U₀ = 0.1 at N = 16, U₀ ∝ 1/N, Re = U₀N/ν = 100, so
    // τ = 0.548 at every level and Ma = 0.35 at N = 8. γ ∈ [1.28, 1.48] at N = 8, then spreads
    // over [0.01, 2.19] (median 1.7, the bound 2/β = 2.19 on 12 % of the nodes). Measured orders between
    // successive levels 1.83, 1.86, 1.99, 2.00 (BGK's: 2.06, 1.91, 1.92, 2.04), the
    // least-squares order over N = 8…128 1.92: that fit is the issue's target, 1.9–2.1.
    let mut pts = Vec::new();
    for n in [8usize, 16, 32, 64, 128] {
        let (e, gmin, gmax) = taylor_green(n, 0.548, 0.1 * 16.0 / n as f64);
        // The stabiliser acts at every level, N = 8 included (measured γ_min 1.28 there).
        assert!(gmin < 1.5, "N = {n}: γ ∈ [{gmin}, {gmax}]");
        pts.push(((n as f64).ln(), e.ln()));
    }
    let m = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / m, pts.iter().map(|p| p.1).sum::<f64>() / m);
    let order =
        -pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((1.9..=2.1).contains(&order), "observed order {order}");
}

/// A few steps of the shear layer, bitwise the same on one thread as on two.
#[test]
fn one_and_two_threads_give_bitwise_the_same_populations() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let n = 48;
            let op = CollisionOperator::Kbc(Kbc::<f64>::new(0.5001));
            let mut fluid = Fluid::<f64>::new(n, n, op, &Sides::periodic(), None, Some([1e-6, -2e-6]));
            fluid.initialise(|i, j| {
                let (x, y) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let ux = if y <= 0.5 { 0.1 * (80.0 * (y - 0.25)).tanh() } else { 0.1 * (80.0 * (0.75 - y)).tanh() };
                (1.0, ux, 0.005 * (2.0 * PI * (x + 0.25)).sin())
            });
            for _ in 0..60 {
                fluid.step().unwrap();
            }
            fluid.populations().iter().map(|v| v.to_f64().to_bits()).collect::<Vec<u64>>()
        })
    };
    assert!(run(1) == run(2), "one and two threads differ");
}

#[test]
fn a_scene_selects_kbc_by_name() {
    let spec: solver::scene::CollisionSpec = serde_json::from_str(r#"{"operator": "kbc"}"#).unwrap();
    assert_eq!(spec, solver::scene::CollisionSpec::Kbc);
    assert_eq!(solver::simulation::collision_operator::<f32>(&spec, 0.6).name(), "kbc");
}
