//! The Schäfer–Turek cylinder (Schäfer & Turek 1996): a quick 2D-1 run with interpolated
//! bounce-back, zero force in a fluid at rest for every wall treatment, the exact disc area over
//! the cells, and the PSM path with zero solid fraction reproducing the plain fluid step.

use solver::coupling::{CoveredCell, PartiallySaturatedCells, PsmParams, SolidDisc, SolidMap};
use solver::fluid::{CollisionOperator, Fluid, SideCondition, Sides, Trt, VelocityProfile};
use validation::cases::cylinder_2d1::CD_REF;
use validation::cases::cylinder_setup::{
    force_at_rest, run, Operator, Precision, RunSpec, Scale, Stop, Treatment, ST_2D1,
};

#[test]
fn quick_2d1_with_interpolated_bounce_back_converges_towards_the_reference_drag() {
    let stop = Stop::Steady { tol: 1e-6, min_time: 4.0, max_time: 60.0, damping: true };
    let coarse_spec = RunSpec::new(10, Treatment::BflLinear, Operator::Trt, Precision::F64);
    let coarse = run(&ST_2D1, coarse_spec, stop, &[], None, &|_| {}).expect("N=10 runs");
    let fine_spec = RunSpec::new(20, Treatment::BflLinear, Operator::Trt, Precision::F64);
    let fine = run(&ST_2D1, fine_spec, stop, &[], coarse.snapshot.as_ref(), &|_| {}).expect("N=20 runs");
    for o in [&coarse, &fine] {
        assert!(o.record.cd_spread_last_tenth < 1e-6, "not steady: {:?}", o.record);
    }
    let e10 = (coarse.record.cd - CD_REF).abs() / CD_REF;
    let e20 = (fine.record.cd - CD_REF).abs() / CD_REF;
    // Measured: 1.6 % at N = 10 and 0.47 % at N = 20; the quick run is held to 1 % of the
    // FeatFlow value (reference-data/published/featflow_dfg_2d1_reference.json).
    assert!(e20 < 0.01, "C_D = {} at N = 20 ({:.2} % off)", fine.record.cd, 100.0 * e20);
    let order = (e10 / e20).log2();
    assert!(order > 1.7, "order {order} from {e10} and {e20}");
}

#[test]
fn force_on_a_cylinder_in_a_fluid_at_rest_is_zero_to_round_off() {
    for t in Treatment::ALL {
        let f = force_at_rest(RunSpec::new(10, t, Operator::Trt, Precision::F64), 50).expect("runs");
        assert!(f[0].abs() < 1e-13 && f[1].abs() < 1e-13, "{}: F = {f:?}", t.name());
    }
}

#[test]
fn exact_disc_area_over_the_cells_sums_to_pi_r_squared() {
    let layout = solver::fluid::Layout::new(200, 200);
    for (centre, r) in [([100.0, 100.0], 5.0), ([83.3, 91.7], 20.0), ([100.13, 99.71], 40.0), ([60.5, 70.25], 12.345)] {
        let disc = SolidDisc::at_rest(centre, r);
        let map = SolidMap::build(&[disc], &layout, [false, false], None);
        let area = map.area(0);
        let exact = std::f64::consts::PI * r * r;
        assert!(((area - exact) / exact).abs() < 1e-12, "r = {r}: {area} vs {exact}");
    }
    // The cylinder of the benchmark at N = 40.
    let s = Scale::new(&ST_2D1, 40);
    let map = SolidMap::build(
        &[SolidDisc::at_rest(s.centre, s.radius)],
        &solver::fluid::Layout::new(s.nx, s.ny),
        [false, false],
        None,
    );
    let exact = std::f64::consts::PI * s.radius * s.radius;
    assert!(((map.area(0) - exact) / exact).abs() < 1e-12);
}

// A kernel-level identity: it needs the bare fluid step and the PSM overlay side by side.
#[test]
#[allow(clippy::disallowed_methods)]
fn psm_with_zero_solid_fraction_everywhere_equals_the_plain_step() {
    let (nx, ny) = (48, 20);
    let sides = Sides {
        west: SideCondition::Velocity { profile: VelocityProfile::Parabolic { peak: 0.05 } },
        east: SideCondition::Pressure { density: 1.0 },
        south: SideCondition::Wall,
        north: SideCondition::Wall,
    };
    let op = CollisionOperator::Trt(Trt::<f64>::new(0.6, 3.0 / 16.0));
    let mut plain = Fluid::<f64>::new(nx, ny, op, &sides, None, None);
    let mut psm_fluid = Fluid::<f64>::new(nx, ny, op, &sides, None, None);
    let disc = SolidDisc::at_rest([12.0, 10.0], 4.0);
    let layout = *plain.layout();
    let cells: Vec<CoveredCell> = (0..ny)
        .flat_map(|y| (0..nx).map(move |x| (x, y)))
        .map(|(x, y)| CoveredCell {
            node: layout.node(x as isize, y as isize),
            x,
            y,
            disc: 0,
            fraction: 0.0,
            offset: [x as f64 + 0.5 - 12.0, y as f64 + 0.5 - 10.0],
        })
        .collect();
    let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [false, false]);
    psm.set_map(SolidMap::from_cells(cells));
    for _ in 0..100 {
        plain.step().expect("plain step");
        psm_fluid.step_with(|src, dst, l, op| psm.collide(&[disc], src, dst, l, op, None)).expect("psm step");
    }
    let mut worst = 0.0f64;
    for y in 0..ny {
        for x in 0..nx {
            let (a, b) = (plain.node_populations(x, y), psm_fluid.node_populations(x, y));
            for i in 0..9 {
                worst = worst.max((a[i] - b[i]).abs());
            }
        }
    }
    assert!(worst <= 1e-14, "largest difference {worst:e}");
    assert!(plain.velocity(24, 10)[0] > 0.01, "the inflow reached the middle");
    assert_eq!(psm.loads()[0].force, [0.0, 0.0]);
}

/// The quick 2D-2 case: N = 20, BFL-quadratic TRT against FeatFlow level 6. St, the lift
/// extrema, amplitude and asymmetry and the periodic state must pass (about 20 s). The drag
/// extrema are not asserted here: N = 20 does not resolve them to the 2 % the case asks (C_D,max
/// +4.7 %), so the quick case fails them and the default case checks them at N = 40.
#[test]
fn quick_2d2_sheds_at_the_featflow_strouhal_number() {
    use validation::cases::{self, Fidelity, RunContext};
    let case = cases::find("cylinder-2d2").expect("case is registered");
    let dir = std::env::temp_dir().join(format!("lbdem-test-cylinder-2d2-{}", std::process::id()));
    let result = case.run(Fidelity::Quick, &RunContext::silent(&dir)).expect("case runs");
    for c in &result.checks {
        println!("{:>6} {} = {:e} (limit {:e})", if c.passed { "ok" } else { "FAIL" }, c.name, c.value, c.limit);
    }
    assert_eq!(result.checks.len(), 9, "the fixed list of checks");
    let drag = |c: &&validation::results::Check| c.name.starts_with("C_D,");
    let failed: Vec<&String> = result.checks.iter().filter(|c| !drag(c) && !c.passed).map(|c| &c.name).collect();
    assert!(failed.is_empty(), "failed checks: {failed:?}");
    assert!(result.checks.iter().any(|c| c.name.starts_with("St (lift zero crossings) against FeatFlow") && c.passed));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_example_channel_scene_is_cylinder_2d1_at_ten_cells_per_diameter() {
    // `scenes/channel-with-cylinder.json` run as `lbdem run` runs it, against the case's run of
    // the same configuration (BFL quadratic, TRT, N = 10, from rest to steady).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/channel-with-cylinder.json");
    let scene = solver::scene::Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    let checked = scene.check(&solver::scene::Limits::default()).unwrap();
    let mut sim = solver::simulation::Simulation::<f64>::from_scene(&checked).unwrap();
    sim.run(&mut [], 1000, |_, _| {}).unwrap();
    let spec = RunSpec::new(10, Treatment::BflQuadratic, Operator::Trt, Precision::F64);
    let stop = Stop::Steady { tol: 1e-6, min_time: 4.0, max_time: 40.0, damping: true };
    let case = run(&ST_2D1, spec, stop, &[], None, &|_| {}).expect("N=10 runs");
    assert!(sim.steady_reached(), "the scene's stop rule ends the run");
    assert_eq!(sim.fluid.steps(), case.record.steps);
    // The same flow: the force is bit-identical; C_D differs only in how Ū is rounded.
    let f = sim.obstacle_loads()[0].force;
    assert_eq!(case.record.scale.coefficient(f[0]), case.record.cd);
    let cd = sim.obstacle_coefficient(0).unwrap()[0];
    assert!(((cd - case.record.cd) / case.record.cd).abs() < 1e-12, "{cd} vs {}", case.record.cd);
}
