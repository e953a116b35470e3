//! Zero-centred storage (populations kept as f_i − w_i): f32 keeps f64's accuracy at low Mach,
//! the state and its outputs are those of plain storage, and the kernel stays reproducible.

use solver::fluid::{Bgk, CollisionOperator, Fluid, Kbc, Mrt, SideCondition, Sides, Trt};
use solver::initial_field::InitialField;
use solver::lattice::{CS2, W};
use solver::real::Real;
use std::f64::consts::PI;

/// The accuracy study's f32 floor probe at a small size: Taylor–Green, ν = 0.016, one viscous
/// time 1/(2νk²); the relative L2 velocity error against the decaying vortex.
fn taylor_green_error<T: Real>(op: &str, n: usize, u0: f64, centred: bool) -> f64 {
    let nu = 0.016;
    let tau = nu / CS2 + 0.5;
    let op = match op {
        "bgk" => CollisionOperator::Bgk(Bgk::new(tau)),
        "mrt" => CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, 3.0 / 16.0))),
        _ => CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
    };
    let mut fluid = Fluid::<T>::new(n, n, op, &Sides::periodic(), None, None);
    if centred {
        fluid.zero_centre().unwrap();
    }
    let field = InitialField::TaylorGreen { amplitude: u0 };
    fluid.initialise_populations(|i, j| field.populations(i, j, n, n, tau, u0));
    let k = 2.0 * PI / n as f64;
    let steps = (1.0 / (2.0 * nu * k * k)).round() as u64;
    for _ in 0..steps {
        fluid.step().unwrap();
    }
    vortex_error(n, u0, nu, steps, |i, j| fluid.velocity(i, j))
}

/// The relative L2 error of the velocity `u(i, j)` of an `n × n` vortex of amplitude `u0`
/// against its exact decay after `steps` steps at viscosity `nu` (lattice units).
fn vortex_error(n: usize, u0: f64, nu: f64, steps: u64, u: impl Fn(usize, usize) -> [f64; 2]) -> f64 {
    let k = 2.0 * PI / n as f64;
    let d = (-2.0 * nu * k * k * steps as f64).exp();
    let (mut num, mut den) = (0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            let u = u(i, j);
            let e = [-u0 * (k * x).cos() * (k * y).sin() * d, u0 * (k * x).sin() * (k * y).cos() * d];
            num += (u[0] - e[0]).powi(2) + (u[1] - e[1]).powi(2);
            den += e[0] * e[0] + e[1] * e[1];
        }
    }
    (num / den).sqrt()
}

/// At u = 1e-4 on 32² plain f32 is 1.4× (MRT), 2.8× (TRT) and far more (BGK) less accurate
/// than f64 (its populations near w_i keep ~7 significant digits of a deviation of order
/// 1e-4); zero-centred f32 must come within 10 % of f64, the accuracy target of the storage.
#[test]
fn zero_centred_f32_is_as_accurate_as_f64_at_low_mach() {
    for op in ["bgk", "trt", "mrt"] {
        let e64 = taylor_green_error::<f64>(op, 32, 1e-4, false);
        let plain = taylor_green_error::<f32>(op, 32, 1e-4, false);
        let centred = taylor_green_error::<f32>(op, 32, 1e-4, true);
        assert!(plain > 1.25 * e64, "{op}: the probe must resolve the f32 floor: plain f32 {plain:e}, f64 {e64:e}");
        assert!(centred <= 1.1 * e64, "{op}: zero-centred f32 {centred:e} against f64 {e64:e} (plain f32 {plain:e})");
    }
}

fn channel(op: CollisionOperator<f64>, centred: bool) -> Fluid<f64> {
    let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
    let mut fluid = Fluid::<f64>::new(40, 24, op, &sides, None, Some([2e-6, -1e-6]));
    fluid.initialise(|x, y| (1.0 + 1e-4 * (x as f64 * 0.3).sin(), 0.02 * (y as f64 * 0.2).sin(), 0.0));
    if centred {
        fluid.zero_centre().unwrap();
    }
    fluid
}

/// The same scheme in another storage: f64 results agree to round-off. Bound: 1e-12 absolute
/// in u and ρ after 300 steps (plain storage rounds values near w_i, ~2e-16 absolute per
/// population and step: 300 × 9 × 2e-16 ≈ 5e-13).
#[test]
fn zero_centred_f64_gives_plain_f64_fields_to_round_off() {
    let tau = 0.7;
    for op in [
        CollisionOperator::Bgk(Bgk::new(tau)),
        CollisionOperator::Trt(Trt::new(tau, 0.25)),
        CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, 1.9)),
        CollisionOperator::Kbc(Kbc::new(tau)),
    ] {
        let (mut a, mut b) = (channel(op, false), channel(op, true));
        for _ in 0..300 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert!(b.is_zero_centred());
        let mut worst: f64 = 0.0;
        for y in 0..24 {
            for x in 0..40 {
                let (u, v) = (a.velocity(x, y), b.velocity(x, y));
                worst = worst.max((u[0] - v[0]).abs()).max((u[1] - v[1]).abs());
                worst = worst.max((a.density(x, y) - b.density(x, y)).abs());
            }
        }
        assert!(worst < 1e-12, "{}: largest difference {worst:e}", op.name());
    }
}

#[test]
fn zero_centred_steps_are_bitwise_the_same_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
            let op = CollisionOperator::Trt(Trt::new(0.55, 3.0 / 16.0));
            let mut fluid = Fluid::<f32>::new(64, 300, op, &sides, None, Some([1e-6, -2e-6]));
            fluid.zero_centre().unwrap();
            for _ in 0..50 {
                fluid.step().unwrap();
            }
            fluid.populations().iter().map(|v| v.to_bits()).collect::<Vec<u32>>()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_saved_state_restores_exactly_and_raw_access_switches_back_to_plain_storage() {
    let op = CollisionOperator::Trt(Trt::new(0.6, 3.0 / 16.0));
    let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
    let mut a = Fluid::<f32>::new(32, 16, op, &sides, None, Some([1e-6, 0.0]));
    a.zero_centre().unwrap();
    for _ in 0..20 {
        a.step().unwrap();
    }
    let saved = a.export_state();
    let mut b = Fluid::<f32>::new(32, 16, op, &sides, None, Some([1e-6, 0.0]));
    b.zero_centre().unwrap();
    b.import_state(&saved).unwrap();
    assert_eq!(a.populations(), b.populations());
    // Deviations far below f32's spacing at w_i (1e-12 ≈ 2⁻⁴⁰), collided in f32 so that their
    // low bits lie below f64's spacing at w_i: held as f_i in f64 they would lose them; the
    // state holds them as stored.
    let mut tiny = Fluid::<f32>::new(32, 16, op, &sides, None, None);
    tiny.zero_centre().unwrap();
    tiny.initialise_populations(|x, y| std::array::from_fn(|i| W[i] + 1e-12 * (1 + x + 7 * y + 3 * i) as f64));
    for _ in 0..3 {
        tiny.step().unwrap();
    }
    let mut back = Fluid::<f32>::new(32, 16, op, &sides, None, None);
    back.zero_centre().unwrap();
    back.import_state(&tiny.export_state()).unwrap();
    assert!(tiny.populations() == back.populations(), "tiny deviations did not come back bit for bit");
    // A plain state (a version-2 checkpoint) into centred storage: as centring the plain fluid.
    let mut plain = Fluid::<f32>::new(32, 16, op, &sides, None, Some([1e-6, 0.0]));
    plain.import_state(&saved).unwrap();
    let plain_state = plain.export_state();
    assert!(!plain_state.zero_centred);
    plain.zero_centre().unwrap();
    let mut centred = Fluid::<f32>::new(32, 16, op, &sides, None, Some([1e-6, 0.0]));
    centred.zero_centre().unwrap();
    centred.import_state(&plain_state).unwrap();
    assert!(plain.populations() == centred.populations(), "a plain state did not centre as zero_centre does");
    // A plain fluid restored from the centred one's state holds its f_i.
    let mut c = Fluid::<f32>::new(32, 16, op, &sides, None, Some([1e-6, 0.0]));
    c.import_state(&saved).unwrap();
    assert_eq!(c.node_populations(5, 7), a.node_populations(5, 7));
    let u = a.velocity(5, 7);
    let _ = a.populations_mut();
    assert!(!a.is_zero_centred());
    let v = a.velocity(5, 7);
    // Only the rounding of f_i = (f_i − w_i) + w_i to f32 differs: ε w_i / ρ ≈ 3e-8.
    assert!((u[0] - v[0]).abs() < 1e-7 && (u[1] - v[1]).abs() < 1e-7, "{u:?} {v:?}");
}

#[test]
fn only_shift_invariant_boundaries_can_switch_to_zero_centred_storage() {
    let op = CollisionOperator::Bgk(Bgk::new(0.8));
    let inlet = Sides::channel(SideCondition::Wall, SideCondition::MovingWall { velocity: [0.01, 0.0] });
    let mut f = Fluid::<f32>::new(16, 16, op, &inlet, None, None);
    assert!(f.zero_centre().is_err());
    assert!(!f.is_zero_centred());
    let mut solid = vec![false; 256];
    solid[8 * 16 + 8] = true;
    let mut g = Fluid::<f32>::new(16, 16, op, &Sides::periodic(), Some(solid), None);
    assert!(g.zero_centre().is_err());
}

/// The floor probe's vortex (TRT, ν = 0.016, 32², u = 1e-4 lattice) as a scene: `precision`
/// and nothing else chosen by the user, stepped by `Simulation` as `lbdem run` steps it.
fn vortex_scene(precision: &str) -> serde_json::Value {
    let (n, u0, nu) = (32.0, 1e-4, 0.016);
    let k = 2.0 * PI / n;
    let steps = (1.0 / (2.0 * nu * k * k)).round();
    // Δx = Δt = 1 ms: lattice and SI velocities (m/s) coincide, ν = 0.016 mm²/ms.
    serde_json::json!({
        "lattice": { "nodes": [32, 32], "dx": 1.0e-3, "dt": 1.0e-3 },
        "duration": steps * 1.0e-3,
        "fluid": { "density": 1000.0, "tau": nu / CS2 + 0.5 },
        "collision": { "operator": "trt", "magic": 0.1875 },
        "precision": precision,
        "initial_field": { "type": "taylor_green", "amplitude": u0 },
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "periodic" }, "north": { "type": "periodic" }
        },
        "output": { "every": 0.1 }
    })
}

fn scene_vortex_error<T: Real>(precision: &str) -> (f64, bool) {
    use solver::scene::{Limits, Scene};
    use solver::simulation::Simulation;
    let checked = Scene::from_json(&vortex_scene(precision).to_string()).unwrap().check(&Limits::default()).unwrap();
    let mut sim = Simulation::<T>::from_scene(&checked).unwrap();
    let centred = sim.fluid.is_zero_centred();
    let (n, u0, nu) = (32, 1e-4, 0.016);
    let steps = checked.derived().steps;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    (vortex_error(n, u0, nu, steps, |i, j| sim.fluid.velocity(i, j)), centred)
}

/// An f32 scene whose fluid allows it runs zero-centred, so `lbdem run` gets the accuracy the
/// test above gives the bare fluid (plain f32 is 2.8× f64's error on this vortex); f64 scenes
/// keep plain storage and their bits.
#[test]
fn an_f32_scene_is_stored_zero_centred_and_as_accurate_as_f64() {
    let (e64, centred64) = scene_vortex_error::<f64>("f64");
    let (e32, centred32) = scene_vortex_error::<f32>("f32");
    assert!(!centred64 && centred32, "storage: f64 centred {centred64}, f32 centred {centred32}");
    assert!(e32 <= 1.1 * e64, "f32 scene {e32:e} against f64 {e64:e}");
}

/// A coupled f32 scene keeps plain storage: the couplings read the buffers as f_i.
#[test]
fn a_coupled_f32_scene_keeps_plain_storage() {
    use solver::scene::{Limits, Scene};
    use solver::simulation::Simulation;
    let v = serde_json::json!({
        "lattice": { "nodes": [40, 60], "dx": 1.0e-3, "dt": 1.0e-3 },
        "duration": 0.01,
        "fluid": { "density": 1000.0, "tau": 0.8 },
        "precision": "f32",
        "boundaries": { "west": {"type": "wall"}, "east": {"type": "wall"}, "south": {"type": "wall"}, "north": {"type": "wall"} },
        "particles": [ { "center": [0.02, 0.03], "radius": 5.0e-3, "density": 1500.0 } ],
        "dem": { "dt": 2.5e-4, "normal_stiffness": 1.0e3 },
        "gravity": [0.0, -0.02],
        "velocity_scale": 1e-3,
        "output": { "every": 0.1, "vtk": false }
    });
    let checked = Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap();
    assert!(!Simulation::<f32>::from_scene(&checked).unwrap().fluid.is_zero_centred());
}

/// A checkpointed f32 scene is stored zero-centred as the same scene without checkpoints (its
/// checkpoint holds the stored values, exact in f64; the resume itself is tested with
/// `lbdem run --resume`).
#[test]
fn a_checkpointed_f32_scene_is_zero_centred_too() {
    use solver::scene::{Limits, Scene};
    use solver::simulation::Simulation;
    let mut v = vortex_scene("f32");
    for every in [None, Some(0.1)] {
        v["output"]["checkpoint_every"] = every.map_or(serde_json::Value::Null, |e| serde_json::json!(e));
        let checked = Scene::from_json(&v.to_string()).unwrap().check(&Limits::default()).unwrap();
        assert!(checked.zero_centred_storage(), "checkpoint_every {every:?}");
        assert!(Simulation::<f32>::from_scene(&checked).unwrap().fluid.is_zero_centred());
    }
}

/// The centred f32 collision conserves momentum without a bias: over 200 000 nodes near rest
/// (u ≈ 1e-3 in random directions, non-equilibrium parts of 1e-6), the mean relative change
/// of the momentum along itself must vanish to within the round-off's random spread. Factors
/// 3w_i that round the same way at every node (f32's nearest 1/3 and 1/12, both 3e-8 too large)
/// gave a mean of ω · 3e-8 (5e-8 for BGK at τ = 0.548), which 13 000 steps of a Taylor–Green
/// vortex turned into 7e-4 of its amplitude; 5e-9 is a tenth of that.
#[test]
fn the_centred_f32_collision_adds_no_momentum_on_average() {
    for (name, mean) in mean_momentum_change::<true>(1e-3) {
        assert!(mean.abs() < 5e-9, "{name}: mean relative momentum change per collision {mean:e}");
    }
}

/// The same for plain f32 storage (every coupled, inflow or obstacle scene in f32), whose odd
/// equilibrium part was (3w_iρ) e_i·u with the same factors 3w_i: a mean of 7e-8 per BGK
/// collision at every speed. At u = 0.01, 0.02 and 0.1 the stored values' own rounding (≈ 3e-8 of
/// each f_i, random) spreads the mean over 200 000 nodes by about 1e-9 at 0.1 to 2e-9 at 0.01
/// (measured: at most 2.0e-9); at u = 0.05, where the axis populations straddle 0.125 and f32's
/// spacing doubles there, it was −1.4e-8 (a property of the storage, not of the operator).
#[test]
fn the_plain_f32_collision_adds_no_momentum_on_average() {
    for u in [0.01, 0.02, 0.1] {
        for (name, mean) in mean_momentum_change::<false>(u) {
            assert!(mean.abs() < 5e-9, "{name}, u = {u}: mean relative momentum change per collision {mean:e}");
        }
    }
}

/// Random nodes per operator of [`mean_momentum_change`].
const NODES: usize = 200_000;

/// The mean relative momentum change along the momentum, per collision, of BGK, TRT and KBC in
/// f32 (stored centred or plain) over `NODES` random nodes near equilibrium at speed `u`.
fn mean_momentum_change<const CENTRED: bool>(u: f64) -> Vec<(&'static str, f64)> {
    use solver::fluid::collision::Collide;
    use solver::lattice::{equilibrium, moments};
    let tau = 0.548;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    type Collision = Box<dyn Fn(&mut [f32; 9])>;
    let ops: [(&str, Collision); 3] = [
        ("bgk", Box::new(move |f| _ = Bgk::<f32>::new(tau).collide_stored::<false, CENTRED>(f, 0.0, 0.0))),
        ("trt", Box::new(move |f| _ = Trt::<f32>::new(tau, 3.0 / 16.0).collide_stored::<false, CENTRED>(f, 0.0, 0.0))),
        ("kbc", Box::new(move |f| _ = Kbc::<f32>::new(tau).collide_stored::<false, CENTRED>(f, 0.0, 0.0))),
    ];
    let shift = |i: usize| if CENTRED { W[i] } else { 0.0 };
    let mut out = Vec::new();
    for (name, collide) in &ops {
        let (mut sum, mut count) = (0.0, 0);
        for _ in 0..NODES {
            let angle = 2.0 * PI * uniform();
            let (ux, uy) = (u * angle.cos(), u * angle.sin());
            let feq = equilibrium::<f64>(1.0 + 1e-6 * (uniform() - 0.5), ux, uy);
            let mut f: [f32; 9] = std::array::from_fn(|i| (feq[i] + 1e-6 * (uniform() - 0.5) - shift(i)) as f32);
            let stored = |f: &[f32; 9]| -> [f64; 9] { std::array::from_fn(|i| f[i] as f64 + shift(i)) };
            let (_, jx0, jy0) = moments(&stored(&f));
            collide(&mut f);
            let (_, jx1, jy1) = moments(&stored(&f));
            sum += ((jx1 - jx0) * jx0 + (jy1 - jy0) * jy0) / (jx0 * jx0 + jy0 * jy0);
            count += 1;
        }
        out.push((*name, sum / count as f64));
    }
    out
}
