//! The partially saturated method on its own, before any settling scenario: the solid map
//! holds the disc's exact area, ε = 0 is the plain step, a disc at rest in fluid at rest feels
//! nothing, momentum handed to the fluid is exactly the force on the disc, and rotation is
//! resisted.

use solver::coupling::{
    CoveredCell, PartiallySaturatedCells, PsmParams, SolidCollision, SolidDisc, SolidMap, Weighting,
};
use solver::fluid::{Bgk, CollisionOperator, Fluid, Layout, Mrt, SideCondition, Sides, Trt};
use solver::lattice::{moments, E};
use std::f64::consts::PI;

use crate::support::{random_fluid, Rng};

fn all_params() -> Vec<PsmParams> {
    let mut v = Vec::new();
    for weighting in [Weighting::TauDependent, Weighting::Fraction] {
        for solid_collision in [SolidCollision::Sc1, SolidCollision::Sc2, SolidCollision::Sc3] {
            v.push(PsmParams { weighting, solid_collision });
        }
    }
    v
}

fn operators(tau: f64) -> Vec<CollisionOperator<f64>> {
    vec![
        CollisionOperator::Bgk(Bgk::new(tau)),
        CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
        CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, 3.0 / 16.0))),
    ]
}

#[test]
fn sum_of_fractions_is_the_disc_area_at_random_positions() {
    let layout = Layout::new(64, 48);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for periodic in [[false, false], [true, true]] {
        for _ in 0..200 {
            let r = 0.3 + 12.0 * rng.uniform();
            // Inside the domain, or (periodic) straddling its sides.
            let (cx, cy) = if periodic[0] {
                (64.0 * rng.uniform(), 48.0 * rng.uniform())
            } else {
                (r + (64.0 - 2.0 * r) * rng.uniform(), r + (48.0 - 2.0 * r) * rng.uniform())
            };
            let disc = SolidDisc::at_rest([cx, cy], r);
            let map = SolidMap::build(&[disc], &layout, periodic, None);
            let area = map.area(0);
            let exact = PI * r * r;
            assert!(((area - exact) / exact).abs() < 1e-12, "r = {r}, centre ({cx}, {cy}): Σε = {area}, πr² = {exact}");
            assert!(map.cells().iter().all(|c| c.fraction > 0.0 && c.fraction <= 1.0));
        }
    }
}

#[test]
fn zero_solid_fraction_is_the_plain_fluid_step() {
    // A map that covers every node with ε = 0 sends every node through the PSM path with
    // B = 0; the result must be the plain step (here: to the last bit, bound 1e-14).
    let (nx, ny) = (24, 17);
    let sides = Sides::channel(SideCondition::Wall, SideCondition::MovingWall { velocity: [0.02, 0.0] });
    for op in operators(0.62) {
        for params in all_params() {
            let mut plain = random_fluid(nx, ny, op, &sides, 7);
            let mut psm_fluid = random_fluid(nx, ny, op, &sides, 7);
            let layout = *plain.layout();
            let disc = SolidDisc { center: [12.0, 8.0], radius: 5.0, velocity: [0.01, -0.02], angular_velocity: 1e-3 };
            let mut cells = Vec::new();
            for y in 0..ny {
                for x in 0..nx {
                    cells.push(CoveredCell {
                        node: layout.node(x as isize, y as isize),
                        x,
                        y,
                        disc: 0,
                        fraction: 0.0,
                        offset: [x as f64 + 0.5 - 12.0, y as f64 + 0.5 - 8.0],
                    });
                }
            }
            let mut psm = PartiallySaturatedCells::new(params, [true, false]);
            psm.set_map(SolidMap::from_cells(cells));
            for _ in 0..5 {
                plain.step().unwrap();
                psm_fluid.step_with(|s, d, l, o| psm.collide(&[disc], s, d, l, o, None)).unwrap();
                assert_eq!(psm.loads()[0].force, [0.0, 0.0]);
            }
            let worst =
                plain.populations().iter().zip(psm_fluid.populations()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst <= 1e-14, "{} {params:?}: {worst:e}", op.name());
        }
    }
}

#[test]
fn disc_at_rest_in_fluid_at_rest_feels_no_force() {
    let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
    for op in operators(0.55) {
        for params in all_params() {
            let mut fluid = Fluid::<f64>::new(40, 30, op, &sides, None, None);
            let disc = SolidDisc::at_rest([17.3, 14.6], 6.2);
            let mut psm = PartiallySaturatedCells::new(params, [true, false]);
            psm.update_map(&[disc], fluid.layout());
            for _ in 0..50 {
                fluid.step_with(|s, d, l, o| psm.collide(&[disc], s, d, l, o, None)).unwrap();
                let h = psm.loads()[0];
                assert!(
                    h.force[0].abs() < 1e-14 && h.force[1].abs() < 1e-14 && h.torque.abs() < 1e-13,
                    "{params:?}: {h:?}"
                );
            }
            for y in 0..30 {
                for x in 0..40 {
                    let u = fluid.velocity(x, y);
                    assert!(u[0].abs() < 1e-14 && u[1].abs() < 1e-14, "{u:?}");
                }
            }
        }
    }
}

fn total_momentum(fluid: &Fluid<f64>) -> [f64; 2] {
    let l = *fluid.layout();
    let mut j = [0.0; 2];
    for y in 0..l.ny() {
        for x in 0..l.nx() {
            let (_, jx, jy) = moments(&fluid.node_populations(x, y));
            j[0] += jx;
            j[1] += jy;
        }
    }
    j
}

#[test]
fn disc_dragged_through_a_periodic_box_conserves_total_momentum() {
    // The disc moves at a prescribed constant velocity (its momentum never changes), crossing
    // the periodic sides; the fluid's momentum must change by exactly minus the force summed
    // over the steps: Σ_nodes j(t) + Σ_steps F = Σ_nodes j(0).
    let (nx, ny) = (48, 40);
    for op in operators(0.7) {
        for params in all_params() {
            let mut fluid = Fluid::<f64>::new(nx, ny, op, &Sides::periodic(), None, None);
            let mut disc =
                SolidDisc { center: [40.0, 33.0], radius: 7.3, velocity: [0.03, 0.017], angular_velocity: 2e-3 };
            let mut psm = PartiallySaturatedCells::new(params, [true, true]);
            let j0 = total_momentum(&fluid);
            let mut impulse = [0.0; 2];
            for _ in 0..300 {
                psm.update_map(&[disc], fluid.layout());
                fluid.step_with(|s, d, l, o| psm.collide(&[disc], s, d, l, o, None)).unwrap();
                let h = psm.loads()[0];
                impulse[0] += h.force[0];
                impulse[1] += h.force[1];
                disc.center[0] += disc.velocity[0];
                disc.center[1] += disc.velocity[1];
            }
            let j = total_momentum(&fluid);
            let err = ((j[0] + impulse[0] - j0[0]).abs()).max((j[1] + impulse[1] - j0[1]).abs());
            assert!(impulse[0] < -1.0, "{params:?}: the fluid was not dragged along ({impulse:?})");
            assert!(err < 1e-10 * impulse[0].abs().max(1.0), "{} {params:?}: momentum error {err:e}", op.name());
        }
    }
}

#[test]
fn spinning_disc_is_braked_and_pushes_no_net_force() {
    let (nx, ny) = (40, 40);
    for params in all_params() {
        let mut fluid =
            Fluid::<f64>::new(nx, ny, CollisionOperator::Bgk(Bgk::new(0.8)), &Sides::periodic(), None, None);
        let disc = SolidDisc { center: [20.0, 20.0], radius: 8.0, velocity: [0.0, 0.0], angular_velocity: 2e-3 };
        let mut psm = PartiallySaturatedCells::new(params, [true, true]);
        psm.update_map(&[disc], fluid.layout());
        let mut torque = Vec::new();
        for _ in 0..100 {
            fluid.step_with(|s, d, l, o| psm.collide(&[disc], s, d, l, o, None)).unwrap();
            torque.push(psm.loads()[0].torque);
        }
        // SC3 over-relaxes the covered cells and alternates step by step: judge the mean over
        // an even number of steps.
        let mean: f64 = torque[80..].iter().sum::<f64>() / 20.0;
        assert!(mean < 0.0, "{params:?}: mean torque {mean}");
        let h = psm.loads()[0];
        // Symmetric about the centre: no net force beyond round-off.
        assert!(h.force[0].abs() < 1e-12 && h.force[1].abs() < 1e-12, "{params:?}: {h:?}");
    }
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let sides = Sides::channel(SideCondition::Wall, SideCondition::Wall);
            let mut fluid = random_fluid(64, 256, CollisionOperator::Bgk(Bgk::new(0.6)), &sides, 11);
            let discs = [
                SolidDisc { center: [20.0, 100.0], radius: 6.0, velocity: [0.01, -0.02], angular_velocity: 1e-3 },
                SolidDisc { center: [31.0, 100.5], radius: 6.0, velocity: [-0.01, 0.0], angular_velocity: 0.0 },
            ];
            let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [true, false]);
            psm.update_map(&discs, fluid.layout());
            for _ in 0..20 {
                fluid.step_with(|s, d, l, o| psm.collide(&discs, s, d, l, o, None)).unwrap();
            }
            (fluid.populations().to_vec(), psm.loads().to_vec())
        })
    };
    let (a, la) = run(1);
    let (b, lb) = run(2);
    assert!(a == b && la == lb);
    let _ = E;
}

#[test]
fn two_discs_sharing_cells_conserve_momentum_and_keep_fractions_at_most_one() {
    // Gap of 0.4 lattice spacings, then overlapping by 0.6: the cells between them are covered
    // by both, their fractions are summed (scaled to at most 1) and B is shared.
    let (nx, ny) = (48, 40);
    for gap in [0.4, -0.6] {
        let mut fluid =
            Fluid::<f64>::new(nx, ny, CollisionOperator::Bgk(Bgk::new(0.7)), &Sides::periodic(), None, None);
        let r = 6.0;
        let mut discs = [
            SolidDisc { center: [17.3, 20.2], radius: r, velocity: [0.02, 0.01], angular_velocity: 1e-3 },
            SolidDisc {
                center: [17.3 + 2.0 * r + gap, 20.2],
                radius: r,
                velocity: [-0.01, 0.0],
                angular_velocity: -2e-3,
            },
        ];
        let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [true, true]);
        let j0 = total_momentum(&fluid);
        let mut impulse = [0.0; 2];
        for _ in 0..100 {
            psm.update_map(&discs, fluid.layout());
            let shared = psm.map().cells().windows(2).filter(|w| w[0].node == w[1].node).count();
            assert!(shared > 0, "gap {gap}: the discs share no cell");
            fluid.step_with(|s, d, l, o| psm.collide(&discs, s, d, l, o, None)).unwrap();
            for h in psm.loads() {
                impulse[0] += h.force[0];
                impulse[1] += h.force[1];
            }
            for d in discs.iter_mut() {
                d.center[0] += d.velocity[0];
                d.center[1] += d.velocity[1];
            }
        }
        let j = total_momentum(&fluid);
        let err = ((j[0] + impulse[0] - j0[0]).abs()).max((j[1] + impulse[1] - j0[1]).abs());
        assert!(err < 1e-11, "gap {gap}: momentum error {err:e}");
        for y in 0..ny {
            for x in 0..nx {
                assert!(psm.map().fraction_at(x, y) <= 1.0);
            }
        }
    }
}
