//! Periodic sides in the DEM: a disc crossing the seam comes back at x mod L with
//! its momentum, discs touch across the seam through their nearest image, the contact search
//! finds exactly the pairs an all-pairs nearest-image test finds, and a coupled disc crossing
//! the seam of a periodic channel moves exactly as one that does not cross (the PSM map wraps).

use solver::particles::neighbours::brute_force_periodic;
use solver::particles::{ContactParams, DemParams, DemSystem, Disc, Periodicity, SweepAndPrune, Vector};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;

const L: f64 = 0.1; // m, the issue's domain

fn contact() -> ContactParams {
    ContactParams::new(1e4, 0.0, 0.0, 0.0, 0.0).unwrap()
}

#[test]
fn a_disc_crossing_the_seam_reappears_at_x_mod_l_with_its_momentum() {
    // x = 0.09 m at 0.1 m/s for 0.176 s: 0.1076 m unwrapped (where the issue found it), 0.0076 wrapped.
    let disc =
        Disc::new(Vector::new(0.09, 0.05), 0.004, 2500.0).unwrap().with_velocity(Vector::new(0.1, 0.02)).unwrap();
    let period = Periodicity::new(Some((0.0, L)), Some((0.0, L))).unwrap();
    let mut system = DemSystem::new(vec![disc], vec![], DemParams::new(contact())).unwrap().with_periodicity(period);
    let before = system.momentum();
    system.advance(0.176, 1760, &[]).unwrap();
    let d = &system.discs()[0];
    println!(
        "after the crossing: x = {:.6} m, y = {:.6} m, Δp = {:e}",
        d.position.x,
        d.position.y,
        (system.momentum() - before).norm()
    );
    assert!((0.0..L).contains(&d.position.x) && (0.0..L).contains(&d.position.y));
    assert!((d.position.x - 0.0076).abs() < 1e-12, "x = {}", d.position.x);
    assert!((d.position.y - 0.05352).abs() < 1e-12, "y = {}", d.position.y);
    assert_eq!(system.momentum(), before, "wrapping must not change the momentum");
}

/// Two overlapping discs of radius 1 mm (centres 1.53 mm apart), placed either across the
/// seam (at the two ends of the period) or in the middle; their velocities after 2 ms.
fn push_apart(across: bool) -> (Vector, Vector) {
    let (xa, xb) = if across { (0.0006, L - 0.0009) } else { (0.0506, 0.0491) };
    let a = Disc::new(Vector::new(xa, 0.02), 0.001, 2500.0).unwrap();
    let b = Disc::new(Vector::new(xb, 0.0203), 0.001, 2500.0).unwrap();
    let period = Periodicity::new(Some((0.0, L)), None).unwrap();
    let mut system = DemSystem::new(vec![a, b], vec![], DemParams::new(contact())).unwrap().with_periodicity(period);
    let dt = system.critical_time_step() / 50.0;
    system.advance(2e-3, (2e-3 / dt).ceil() as usize, &[]).unwrap();
    (system.discs()[0].velocity, system.discs()[1].velocity)
}

#[test]
fn discs_touching_across_the_seam_repel_as_in_the_middle() {
    let (va, vb) = push_apart(true);
    let (wa, wb) = push_apart(false);
    println!("across the seam: v_a = {va:?}, v_b = {vb:?}; in the middle: {wa:?}, {wb:?}");
    assert!(va.x > 0.0 && vb.x < 0.0, "they must push apart: {va:?} {vb:?}");
    assert!((va + vb).norm() < 1e-12 * va.norm(), "equal and opposite");
    assert!((va - wa).norm() < 1e-9 * wa.norm() && (vb - wb).norm() < 1e-9 * wb.norm());
}

#[test]
fn the_periodic_sweep_finds_what_all_pairs_find() {
    // Random discs (a deterministic LCG) at a density where many pairs overlap, some across
    // each seam; x-periodic and doubly periodic.
    let mut state = 12345u64;
    let mut uniform = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for period in
        [Periodicity::new(Some((0.0, L)), None).unwrap(), Periodicity::new(Some((0.0, L)), Some((0.0, 0.05))).unwrap()]
    {
        for _ in 0..20 {
            let discs: Vec<Disc> = (0..150)
                .map(|_| {
                    Disc::new(Vector::new(L * uniform(), 0.05 * uniform()), 0.001 + 0.003 * uniform(), 2000.0).unwrap()
                })
                .collect();
            let mut found = Default::default();
            SweepAndPrune::new().search_periodic_into(&discs, &period, &mut found);
            let reference = brute_force_periodic(&discs, &period);
            assert_eq!(found.pairs, reference.pairs);
            assert!((found.min_gap - reference.min_gap).abs() < 1e-15, "{} vs {}", found.min_gap, reference.min_gap);
            assert!(!reference.pairs.is_empty());
        }
    }
}

/// A periodic channel 20 mm × 10 mm (Δx = 0.5 mm) with walls south and north, fluid and disc
/// moving at 0.05 m/s along x; the disc (r = 2 mm) starts at x = `x0`.
fn channel(x0: f64) -> String {
    format!(
        r#"{{
  "name": "periodic-channel",
  "lattice": {{ "nodes": [40, 20], "dx": 5.0e-4, "dt": 2.5e-4 }},
  "duration": 0.1,
  "fluid": {{ "density": 1000.0, "viscosity": 1.0e-4 }},
  "collision": {{ "operator": "trt" }},
  "initial_velocity": [0.05, 0.0],
  "boundaries": {{ "west": {{ "type": "periodic" }}, "east": {{ "type": "periodic" }},
                   "south": {{ "type": "wall" }}, "north": {{ "type": "wall" }} }},
  "particles": [ {{ "center": [{x0}, 0.005], "radius": 0.002, "density": 2000.0, "velocity": [0.05, 0.0] }} ],
  "dem": {{ "dt": 2.5e-5, "normal_stiffness": 1.0e4, "normal_damping": 1.0 }},
  "output": {{ "every": 0.01, "vtk": false }}
}}"#
    )
}

#[test]
fn a_coupled_disc_crossing_the_seam_moves_as_one_that_does_not() {
    let run = |x0: f64| {
        let checked = Scene::from_json(&channel(x0)).unwrap().check(&Limits::default()).unwrap();
        let mut sim = Simulation::<f64>::from_scene(&checked).unwrap();
        let mut min_area: f64 = f64::INFINITY;
        let mut history = Vec::new();
        while sim.fluid.steps() < checked.derived().steps {
            sim.step().unwrap();
            let p = sim.particles.as_ref().unwrap();
            min_area = min_area.min(p.psm().map().area(0));
            let d = &p.dem().discs()[0];
            history.push((d.position, d.velocity));
        }
        (history, min_area)
    };
    // 20 cells apart: the lattice is the same seen from either disc.
    let (crossing, area_crossing) = run(0.018);
    let (inside, _) = run(0.008);
    let (x_end, v_end) = *crossing.last().unwrap();
    assert!(crossing.iter().any(|(x, _)| x.x < 0.005), "the disc must cross the seam");
    assert!(crossing.iter().all(|(x, _)| (0.0..0.02).contains(&x.x)));
    let mut worst: f64 = 0.0;
    for ((xc, vc), (xi, vi)) in crossing.iter().zip(&inside) {
        let dx = (xc.x - xi.x - 0.01).rem_euclid(0.02);
        worst = worst.max(dx.min(0.02 - dx)).max((xc.y - xi.y).abs());
        assert!((vc - vi).norm() < 1e-9, "velocity {vc:?} vs {vi:?}");
    }
    // The disc's lattice area stays π r² (16π cells) while it straddles the seam.
    let exact = std::f64::consts::PI * 16.0;
    println!("coupled crossing: end x = {:.6} m, v = {v_end:?}, worst position difference {worst:e} m, min PSM area {area_crossing:.4} (π r² = {exact:.4})", x_end.x);
    assert!(worst < 1e-9, "positions differ by {worst} m");
    assert!((area_crossing - exact).abs() < 1e-6 * exact);
}
