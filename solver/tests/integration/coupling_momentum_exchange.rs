//! The momentum-exchange coupling of moving discs on its own: Galilean invariance of the drag
//! (Wen et al. 2014's test, with the covering noise of both couplings printed), the mass that
//! refilling moves, and the bitwise independence of the thread count.

use solver::coupling::{MovingBounceBack, PartiallySaturatedCells, PsmParams, SolidDisc};
use solver::fluid::curved::Interpolation;
use solver::fluid::{CollisionOperator, Fluid, Sides, Trt};

/// Lattice set-up shared by the Galilean pair: a periodic box 10 D × 6 D, D = 16 cells,
/// U = 0.02, τ = 0.8 (ν = 0.1, Re = U D/ν = 3.2), TRT with Λ = 3/16.
const NX: usize = 160;
const NY: usize = 96;
const R: f64 = 8.0;
const U: f64 = 0.02;
const TAU: f64 = 0.8;

fn op() -> CollisionOperator<f64> {
    CollisionOperator::Trt(Trt::new(TAU, 3.0 / 16.0))
}

/// Runs `steps` with a disc whose centre at step n is `x0 + n·v` (velocity `v`) in a fluid
/// initialised at uniform `u0`; returns the x force per step and the coupling.
fn drag_history(
    scheme: Interpolation,
    x0: [f64; 2],
    v: [f64; 2],
    u0: [f64; 2],
    steps: usize,
) -> (Vec<f64>, MovingBounceBack, Fluid<f64>) {
    let mut fluid = Fluid::<f64>::new(NX, NY, op(), &Sides::periodic(), None, None);
    fluid.initialise(|_, _| (1.0, u0[0], u0[1]));
    let mut me = MovingBounceBack::new(scheme, [true, true]);
    let mut fx = Vec::with_capacity(steps);
    for n in 0..steps {
        let disc = [SolidDisc {
            center: [x0[0] + n as f64 * v[0], x0[1] + n as f64 * v[1]],
            radius: R,
            velocity: v,
            angular_velocity: 0.0,
        }];
        let (src, layout) = fluid.populations_mut();
        let layout = *layout;
        me.prepare(&disc, src, &layout);
        fluid.step_with(|_, dst, layout, _| me.reset_interior(&disc, dst, layout)).unwrap();
        fx.push(me.loads()[0].force[0]);
    }
    (fx, me, fluid)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The same pair with PSM (B(ε, τ), SC1), for the size of its covering noise.
fn psm_drag_history(x0: [f64; 2], v: [f64; 2], u0: [f64; 2], steps: usize) -> Vec<f64> {
    let mut fluid = Fluid::<f64>::new(NX, NY, op(), &Sides::periodic(), None, None);
    fluid.initialise(|_, _| (1.0, u0[0], u0[1]));
    let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [true, true]);
    let mut fx = Vec::with_capacity(steps);
    for n in 0..steps {
        let disc = [SolidDisc {
            center: [x0[0] + n as f64 * v[0], x0[1] + n as f64 * v[1]],
            radius: R,
            velocity: v,
            angular_velocity: 0.0,
        }];
        psm.update_map(&disc, fluid.layout());
        fluid.step_with(|s, d, l, op| psm.collide(&disc, s, d, l, op, None)).unwrap();
        fx.push(psm.loads()[0].force[0]);
    }
    fx
}

/// Root-mean-square of the difference between the moving and the fixed disc's drag (what
/// covering and uncovering nodes add; the acoustic waves of the impulsive start are common to
/// both), over the magnitude of the fixed disc's mean drag.
fn covering_noise(moving: &[f64], fixed: &[f64]) -> f64 {
    let rms = (moving.iter().zip(fixed).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / moving.len() as f64).sqrt();
    rms / mean(fixed).abs()
}

/// Wen et al. (2014)'s test: a disc moving at U through fluid at rest and a fixed disc in a
/// stream −U (the same flow seen from the disc) feel the same drag at every instant. The
/// tolerance is the target the coupling was built for, 0.5 %; a frame-dependent force
/// (the plain momentum exchange, −e_i (f*_ī + f_i) per link) differs by the u_w (f*_ī − f_i)
/// term, which does not average out.
#[test]
fn a_moving_disc_and_a_fixed_disc_in_the_equivalent_stream_feel_the_same_drag() {
    for scheme in [Interpolation::Linear, Interpolation::Quadratic] {
        let steps = 1600;
        let (moving, _, _) = drag_history(scheme, [40.3, 48.2], [U, 0.0], [0.0, 0.0], steps);
        let (fixed, _, _) = drag_history(scheme, [40.3, 48.2], [0.0, 0.0], [-U, 0.0], steps);
        for (a, b) in [(200, 400), (400, 800), (800, 1600)] {
            let (m, f) = (mean(&moving[a..b]), mean(&fixed[a..b]));
            let rel = m / f - 1.0;
            eprintln!("{scheme:?}, steps {a}..{b}: moving {m:.6e}, fixed {f:.6e}, difference {:.4} %", 100.0 * rel);
            assert!(rel.abs() < 5e-3, "{scheme:?}, steps {a}..{b}: drag differs by {:.3} %", 100.0 * rel);
        }
        eprintln!(
            "{scheme:?}: covering noise of the drag (rms of moving − fixed over |mean|), steps 800..1600: {:.2e}",
            covering_noise(&moving[800..], &fixed[800..])
        );
    }
    let moving = psm_drag_history([40.3, 48.2], [U, 0.0], [0.0, 0.0], 1600);
    let fixed = psm_drag_history([40.3, 48.2], [0.0, 0.0], [-U, 0.0], 1600);
    eprintln!(
        "PSM: mean drag 800..1600 moving {:.6e}, fixed {:.6e}; covering noise {:.2e}",
        mean(&moving[800..]),
        mean(&fixed[800..]),
        covering_noise(&moving[800..], &fixed[800..])
    );
}

/// Refilling books every node once: over a run the nodes uncovered and covered differ by the
/// change of the disc's node count, and each refilled node gets a density within 1 % of the
/// fluid's (its neighbour's, which departs from 1 by the pressure scale 3 Δp ≈ 3 ρU² ~ 10⁻³).
/// The fluid mass change over the run and per node moved is reported.
#[test]
fn refilling_books_every_uncovered_node_once_and_gives_it_the_fluid_density() {
    let steps = 1000;
    let (_, me, fluid) = drag_history(Interpolation::Linear, [40.3, 48.2], [U, 0.013], [0.0, 0.0], steps);
    let st = me.refill_stats();
    let inside = me.solid_nodes(0) as f64;
    // Interior nodes hold ρ = 1 (reset each step), so the fluid mass is the rest.
    let start_inside = {
        let (_, me0, _) = drag_history(Interpolation::Linear, [40.3, 48.2], [U, 0.013], [0.0, 0.0], 1);
        me0.solid_nodes(0) as f64
    };
    let fluid_change = (fluid.total_mass() - inside) - ((NX * NY) as f64 - start_inside);
    eprintln!(
        "{st:?}; per uncovered node {:.6}, per covered node {:.6}; fluid mass change {fluid_change:.4} ({:.2e} per node moved; refilling's net {:.4})",
        st.uncovered_mass / st.uncovered as f64,
        st.covered_mass / st.covered as f64,
        fluid_change / st.uncovered as f64,
        st.net_mass()
    );
    assert!(st.uncovered > 300, "the disc moved 20 cells: {} nodes uncovered", st.uncovered);
    assert_eq!(st.covered as f64 - st.uncovered as f64, inside - start_inside);
    assert_eq!(st.fallbacks, 0, "every uncovered node has a fluid neighbour outside the disc");
    assert!((st.uncovered_mass / st.uncovered as f64 - 1.0).abs() < 0.01);
}

/// The coupling is serial and the kernel's rows are independent: 1 and 2 threads give the same
/// bits.
#[test]
fn one_and_two_threads_give_identical_forces() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| drag_history(Interpolation::Quadratic, [40.3, 48.2], [U, -0.007], [0.0, 0.0], 150).0)
    };
    let (a, b) = (run(1), run(2));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "forces differ between 1 and 2 threads");
}

/// A free disc given a velocity U₀ in fluid at rest, moved by the explicit coupling (U += F/m
/// per step, as the DEM's sub-steps do with the load held); returns U_x after each step.
fn free_disc_history(ratio: f64, steps: usize) -> Vec<f64> {
    let mut fluid = Fluid::<f64>::new(NX, NY, op(), &Sides::periodic(), None, None);
    let mut me = MovingBounceBack::new(Interpolation::Linear, [true, true]);
    let m = ratio * std::f64::consts::PI * R * R;
    let (mut x, mut u) = (40.3, U);
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let disc = [SolidDisc { center: [x, 48.2], radius: R, velocity: [u, 0.0], angular_velocity: 0.0 }];
        let (src, layout) = fluid.populations_mut();
        let layout = *layout;
        me.prepare(&disc, src, &layout);
        if fluid.step_with(|_, dst, layout, _| me.reset_interior(&disc, dst, layout)).is_err() {
            out.push(f64::NAN);
            break;
        }
        u += me.loads()[0].force[0] / m;
        x += u;
        out.push(u);
        if !u.is_finite() || u.abs() > 0.5 {
            break;
        }
    }
    out
}

/// Density ratio near 1: the explicit coupling hands the disc the reaction of the fluid it
/// accelerates one step late, which destabilises light discs (added mass ρ_f V of a cylinder;
/// the scene refuses moving discs with ρ_s/ρ_f < 1). At the smallest ratio the scene accepts,
/// 1.01, the disc must slow down smoothly: |U| decays and stays below U₀ (a growing
/// step-to-step alternation would show as |U| > U₀). The ratio 0.5 is printed for the record.
#[test]
fn a_free_disc_at_density_ratio_near_one_slows_down_without_instability() {
    for ratio in [0.5, 1.01, 2.0] {
        let u = free_disc_history(ratio, 600);
        let stable = u.len() == 600 && u.iter().all(|v| v.is_finite() && v.abs() <= U);
        eprintln!(
            "ρ_s/ρ_f = {ratio}: {} steps, U/U₀ after 100, 300, last: {:.4}, {:.4}, {:.4}; stable {stable}",
            u.len(),
            u.get(99).copied().unwrap_or(f64::NAN) / U,
            u.get(299).copied().unwrap_or(f64::NAN) / U,
            u.last().copied().unwrap_or(f64::NAN) / U
        );
        if ratio >= 1.0 {
            assert!(stable, "ρ_s/ρ_f = {ratio}: the free disc's velocity left [−U₀, U₀]");
            assert!(u[599] < u[99] && u[599] > 0.0, "ρ_s/ρ_f = {ratio}: it should slow down, not reverse");
        }
    }
}
