//! Operator-level checks of the fluid step, before any scenario: streaming is a permutation,
//! a fluid at rest stays at rest, walls conserve mass, and threads do not change results.

use solver::fluid::{Bgk, CollisionOperator, Fluid, Mrt, SideCondition, Sides, Trt, VelocityProfile};
use solver::lattice::{E, Q};

fn operators(tau: f64) -> Vec<CollisionOperator<f64>> {
    vec![
        CollisionOperator::Bgk(Bgk::new(tau)),
        CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
        CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<f64>::s_q_from_magic(tau, 3.0 / 16.0))),
    ]
}

#[test]
fn streaming_moves_each_population_one_link_on_a_periodic_lattice() {
    // Mark one population on one node and check it arrives at x + e_i; ω → 0 (τ huge) makes
    // the collision leave populations unchanged, so only streaming acts.
    let (nx, ny) = (7, 5);
    for i in 1..Q {
        let mut fluid =
            Fluid::<f64>::new(nx, ny, CollisionOperator::Bgk(Bgk::new(1e30)), &Sides::periodic(), None, None);
        fluid.initialise_populations(|x, y| {
            let mut f = [0.1; Q];
            if (x, y) == (0, 0) {
                f[i] = 0.11;
            }
            f
        });
        fluid.step().unwrap();
        let tx = (E[i][0]).rem_euclid(nx as i32) as usize;
        let ty = (E[i][1]).rem_euclid(ny as i32) as usize;
        for y in 0..ny {
            for x in 0..nx {
                let f = fluid.node_populations(x, y);
                let expect = if (x, y) == (tx, ty) { 0.11 } else { 0.1 };
                assert!((f[i] - expect).abs() < 1e-12, "dir {i} node ({x},{y}): {}", f[i]);
            }
        }
    }
}

#[test]
fn fluid_at_rest_stays_at_rest_with_every_operator_and_boundary() {
    for east in [SideCondition::Pressure { density: 1.0 }, SideCondition::Outflow { density: 1.0 }] {
        fluid_at_rest_stays_at_rest(east);
    }
}

fn fluid_at_rest_stays_at_rest(east: SideCondition) {
    let sides = Sides {
        west: SideCondition::Wall,
        east,
        south: SideCondition::Wall,
        north: SideCondition::MovingWall { velocity: [0.0, 0.0] },
    };
    // Round-off walks: |ρ − 1| reaches about 1e-15 within ten steps and u follows it, without a
    // trend (|u| between 1e-15 and 2e-15 at steps 200 and 2000 measured); 1e-14 leaves a factor
    // of five for the walk and catches a current that grows with the steps.
    for op in operators(0.7) {
        let mut fluid = Fluid::<f64>::new(12, 9, op, &sides, None, None);
        for _ in 0..2000 {
            fluid.step().unwrap();
        }
        for y in 0..9 {
            for x in 0..12 {
                let u = fluid.velocity(x, y);
                assert!(u[0].abs() < 1e-14 && u[1].abs() < 1e-14, "{}: u = {:?}", op.name(), u);
                assert!((fluid.density(x, y) - 1.0).abs() < 1e-14);
            }
        }
    }
}

#[test]
fn closed_box_with_a_moving_lid_conserves_mass() {
    let sides = Sides {
        west: SideCondition::Wall,
        east: SideCondition::Wall,
        south: SideCondition::Wall,
        north: SideCondition::MovingWall { velocity: [0.05, 0.0] },
    };
    for op in operators(0.6) {
        let mut fluid = Fluid::<f64>::new(24, 24, op, &sides, None, None);
        let m0 = fluid.total_mass();
        for _ in 0..2000 {
            fluid.step().unwrap();
        }
        let rel = (fluid.total_mass() - m0).abs() / m0;
        assert!(rel < 1e-12, "{}: relative mass change {rel:e}", op.name());
    }
}

#[test]
fn one_and_two_threads_give_bitwise_identical_fields() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let sides = Sides::channel(SideCondition::Wall, SideCondition::MovingWall { velocity: [0.04, 0.0] });
            let op = CollisionOperator::Mrt(Mrt::new(0.55, 1.64, 1.54, 1.9));
            let mut fluid = Fluid::<f64>::new(64, 300, op, &sides, None, Some([1e-6, -2e-6]));
            for _ in 0..50 {
                fluid.step().unwrap();
            }
            fluid.populations().to_vec()
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn divergence_is_reported_with_step_and_node_not_a_panic() {
    // A lid far above the sound speed at τ close to ½ blows up within a few steps.
    let sides = Sides::channel(SideCondition::Wall, SideCondition::MovingWall { velocity: [0.9, 0.0] });
    let mut fluid = Fluid::<f64>::new(16, 16, CollisionOperator::Bgk(Bgk::new(0.5001)), &sides, None, None);
    let mut err = None;
    for _ in 0..500 {
        if let Err(e) = fluid.step() {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("should diverge");
    assert!(e.step < 100, "detected late: {e}");
    assert!(e.node[1] < 16 && e.node[0] < 16);
    assert!(e.to_string().contains("step"));
}

/// A channel fed by a parabolic inflow of peak `u`, open at the east side by `east`; returns
/// the fluid after `steps` steps and the total mass 1000 steps earlier.
fn open_channel(u: f64, east: SideCondition, steps: usize) -> (Fluid<f64>, f64) {
    let sides = Sides {
        west: SideCondition::Velocity { profile: VelocityProfile::Parabolic { peak: u } },
        east,
        south: SideCondition::Wall,
        north: SideCondition::Wall,
    };
    let mut fluid = Fluid::<f64>::new(60, 12, CollisionOperator::Trt(Trt::new(0.8, 3.0 / 16.0)), &sides, None, None);
    let mut before = 0.0;
    for k in 0..steps {
        if k + 1000 == steps {
            before = fluid.total_mass();
        }
        fluid.step().unwrap();
    }
    (fluid, before)
}

/// Largest velocity difference between the outflow and pressure outlets, relative to the
/// largest velocity, in a developed channel flow of inflow peak `u`; and the outflow run's
/// relative mass change over its last 1000 steps.
fn outflow_against_pressure(u: f64) -> (f64, f64) {
    let (out, m_before) = open_channel(u, SideCondition::Outflow { density: 1.0 }, 8000);
    let (p, _) = open_channel(u, SideCondition::Pressure { density: 1.0 }, 8000);
    let drift = (out.total_mass() - m_before).abs() / m_before;
    let (mut diff, mut norm): (f64, f64) = (0.0, 0.0);
    for y in 0..12 {
        for x in 0..60 {
            let (a, b) = (out.velocity(x, y), p.velocity(x, y));
            diff = diff.max((a[0] - b[0]).abs().max((a[1] - b[1]).abs()));
            norm = norm.max(b[0].abs());
        }
    }
    (diff / norm, drift)
}

#[test]
fn outflow_holds_the_mean_density_and_matches_a_pressure_outlet_in_developed_flow() {
    let (d, drift) = outflow_against_pressure(0.04);
    println!("relative difference {d:e}; mass drift {drift:e}");
    // Steady: no mass drift (a zero-gradient copy with no density anchor drifts: +6.7 % in 12 s
    // of the 2D-2 cylinder).
    assert!(drift < 1e-12, "mass drift over the last 1000 steps: {drift:e}");
    // Both hold the same mean pressure; they differ only through the density profile across
    // the outlet, which developed channel flow keeps flat up to small lattice effects (measured:
    // 1.1e-6 of the peak velocity). A wrong shift would move the mean and show as a drift.
    assert!(d < 1e-5, "outflow and pressure outlets differ by {d:e}");
}

#[test]
fn outflow_beside_walls_and_across_periodic_sides_runs_and_holds_its_mean() {
    // Corners: an outflow on the north side between west and east walls (the corner links are
    // walls), and an east outflow with periodic south/north (its corner links follow the wrap).
    let cases = [
        Sides {
            west: SideCondition::Wall,
            east: SideCondition::Wall,
            south: SideCondition::Velocity { profile: VelocityProfile::Uniform([0.0, 0.02]) },
            north: SideCondition::Outflow { density: 1.0 },
        },
        Sides {
            west: SideCondition::Velocity { profile: VelocityProfile::Uniform([0.02, 0.0]) },
            east: SideCondition::Outflow { density: 1.0 },
            south: SideCondition::Periodic,
            north: SideCondition::Periodic,
        },
    ];
    for sides in cases {
        let mut fluid =
            Fluid::<f64>::new(16, 16, CollisionOperator::Trt(Trt::new(0.8, 3.0 / 16.0)), &sides, None, None);
        for _ in 0..4000 {
            fluid.step().expect("no divergence");
        }
        // The mean density next to the outflow side is held near its target: the halo mean is 1
        // exactly, and the first interior row or column differs from it by the O(u²) pressure
        // variation of a developed flow.
        let outlet = |k: usize| {
            if matches!(sides.north, SideCondition::Outflow { .. }) {
                fluid.density(k, 15)
            } else {
                fluid.density(15, k)
            }
        };
        let mean = (0..16).map(outlet).sum::<f64>() / 16.0;
        println!("{sides:?}: mean outlet density {mean}");
        assert!((mean - 1.0).abs() < 1e-3, "mean density next to the outflow: {mean}");
    }
}
