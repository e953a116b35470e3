//! Property-based fuzz over the whole scene structure: proptest builds typed scenes in which
//! every field of every section is drawn (mostly from its valid range, now and then a hostile
//! value: 0, negative, NaN, ±∞, 1e308, a size of 10⁶ nodes). Each scene must be refused by
//! `check` with a named field, or be assembled by `Simulation::from_scene` (whatever it would
//! refuse, `check` must refuse first) and run 5 steps without a panic (a reported divergence is
//! an outcome, not a failure). The same scene through JSON text must parse back to itself or be
//! refused cleanly. The test prints a histogram of the refused fields and asserts that at
//! least 30 % of the scenes were valid, so that the runs, not only the refusals, are fuzzed.
//! A failure is shrunk by proptest to a small scene and printed.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use solver::scene::*;
use solver::simulation::AnySimulation;
use std::cell::RefCell;
use std::collections::BTreeMap;

/// Generated scenes; a release build runs them in about 5 s.
const CASES: u32 = 20_000;

/// A hostile number: what a typo, an overflow or a missing value gives.
fn hostile() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1e308, 5e-324])
}

/// A value in `lo..hi`, hostile one time in fifty.
fn real(lo: f64, hi: f64) -> BoxedStrategy<f64> {
    prop_oneof![49 => lo..hi, 1 => hostile()].boxed()
}

fn pair(lo: f64, hi: f64) -> BoxedStrategy<[f64; 2]> {
    (real(lo, hi), real(lo, hi)).prop_map(|(a, b)| [a, b]).boxed()
}

fn nodes() -> BoxedStrategy<usize> {
    prop_oneof![60 => 12usize..40, 1 => prop::sample::select(vec![0usize, 1, 1_000_000, 2_000_000])].boxed()
}

/// Lattice values are drawn in lattice units and scaled to SI by Δx and Δt in `scene()`.
fn collision() -> BoxedStrategy<CollisionSpec> {
    prop_oneof![
        3 => Just(CollisionSpec::Bgk),
        2 => prop::option::of(real(0.01, 1.0)).prop_map(|magic| CollisionSpec::Trt { magic }),
        2 => (real(0.2, 1.9), real(0.2, 1.9), prop::option::of(real(0.2, 1.9)), prop::option::of(real(0.01, 1.0)))
            .prop_map(|(s_e, s_eps, s_q, magic)| CollisionSpec::Mrt { s_e, s_eps, s_q, magic }),
    ]
    .boxed()
}

/// A side, velocities in lattice units (scaled later by Δx/Δt).
fn open_or_wall() -> BoxedStrategy<BoundarySpec> {
    prop_oneof![
        12 => Just(BoundarySpec::Wall),
        4 => pair(-0.05, 0.05).prop_map(|velocity| BoundarySpec::MovingWall { velocity }),
        2 => (prop::option::weighted(0.9, pair(-0.05, 0.05)), prop::option::weighted(0.9, real(-0.05, 0.05)), real(0.0, 2.0), any::<bool>())
            .prop_map(|(velocity, peak, ramp, uniform)| {
                // Exactly one of the two most of the time; both or neither now and then.
                let (velocity, peak) = match (velocity, peak) {
                    (Some(v), Some(p)) => if uniform { (Some(v), None) } else { (None, Some(p)) },
                    other => other,
                };
                BoundarySpec::Velocity { velocity, peak, ramp, profile: None }
            }),
        2 => real(0.99, 1.01).prop_map(|density| BoundarySpec::Pressure { density }),
        2 => real(0.99, 1.01).prop_map(|density| BoundarySpec::Outflow { density }),
        // A lone periodic side: refused (periodic sides come in pairs).
        1 => Just(BoundarySpec::Periodic),
    ]
    .boxed()
}

fn sides() -> BoxedStrategy<[BoundarySpec; 2]> {
    prop_oneof![
        1 => Just([BoundarySpec::Periodic, BoundarySpec::Periodic]),
        2 => (open_or_wall(), open_or_wall()).prop_map(|(a, b)| [a, b]),
    ]
    .boxed()
}

/// Positions are fractions of the domain, sizes in cells.
fn obstacle() -> BoxedStrategy<ObstacleSpec> {
    let treatment = prop_oneof![
        20 => Just(WallTreatment::Staircase),
        1 => Just(WallTreatment::Psm),
        1 => Just(WallTreatment::InterpolatedLinear),
    ];
    prop_oneof![
        (pair(0.1, 0.9), real(1.0, 3.0), treatment).prop_map(|(center, radius, treatment)| ObstacleSpec::Circle {
            center,
            radius,
            treatment
        }),
        (pair(0.0, 0.8), pair(1.0, 4.0)).prop_map(|(min, size)| ObstacleSpec::Rectangle { min, max: size }),
    ]
    .boxed()
}

fn particle() -> BoxedStrategy<ParticleSpec> {
    (pair(0.2, 0.8), real(1.5, 3.0), real(1.05, 3.0), pair(-0.02, 0.02), real(-0.01, 0.01), prop::bool::weighted(0.1))
        .prop_map(|(center, radius, density, velocity, angular_velocity, fixed)| ParticleSpec {
            center,
            radius,
            density,
            velocity,
            angular_velocity,
            fixed,
        })
        .boxed()
}

/// DEM time step as a divisor of Δt (a hostile one does not divide it), stiffnesses and
/// dampings relative to a disc's mass per step².
fn dem() -> BoxedStrategy<DemSpec> {
    let substeps = prop_oneof![30 => (1u32..12).prop_map(f64::from), 1 => Just(2.5), 1 => Just(1e6)];
    (substeps, real(0.05, 1.0), real(0.0, 1.0), real(0.0, 0.5), real(0.0, 0.5), real(0.0, 1.0), real(0.5, 2.0))
        .prop_map(|(n, kn, kt, cn, ct, mu, thickness)| DemSpec {
            dt: 1.0 / n,
            normal_stiffness: kn,
            tangential_stiffness: kt,
            normal_damping: cn,
            tangential_damping: ct,
            friction: mu,
            thickness,
            global_damping: 0.0,
        })
        .boxed()
}

type Lattice = (usize, usize, f64, f64, f64);
type Fluid = (f64, f64, u8);
type Output = (Option<f64>, Option<f64>, f64, Vec<[f64; 2]>, bool, Option<f64>, bool);

/// A scene from parts drawn in lattice units and fractions of the domain.
#[allow(clippy::too_many_arguments)]
fn scene(
    (nx, ny, dx, speed, steps): Lattice,
    (density, tau, viscosity_mode): Fluid,
    collision: CollisionSpec,
    f32: bool,
    (body_force, initial_velocity, gravity): (Option<[f64; 2]>, [f64; 2], [f64; 2]),
    [west, east]: [BoundarySpec; 2],
    [south, north]: [BoundarySpec; 2],
    obstacles: Vec<ObstacleSpec>,
    particles: Vec<ParticleSpec>,
    dem: Option<DemSpec>,
    (weighting, solid_collision): (Weighting, SolidCollision),
    (velocity_scale, length_scale, every, probes, vtk, vtk_every, ascii): Output,
) -> Scene {
    // Δt = Δx / speed: a lattice velocity u is u · speed in m/s.
    let dt = dx / speed;
    let (lx, ly) = (nx as f64 * dx, ny as f64 * dx);
    let at = |p: [f64; 2]| [p[0] * lx, p[1] * ly];
    let u = |v: [f64; 2]| [v[0] * speed, v[1] * speed];
    let accel = |g: [f64; 2]| [g[0] * dx / (dt * dt), g[1] * dx / (dt * dt)];
    let side = |b: BoundarySpec| match b {
        BoundarySpec::MovingWall { velocity } => BoundarySpec::MovingWall { velocity: u(velocity) },
        // Ramps above 1.5 steps become a pulsating profile instead (mean ½, amplitude 1).
        BoundarySpec::Velocity { velocity, peak, ramp, .. } if ramp > 1.5 => BoundarySpec::Velocity {
            velocity: velocity.map(u),
            peak: peak.map(|p| p * speed),
            ramp: 0.0,
            profile: Some(TimeProfile::Sin { amplitude: 1.0, period: 20.0 * ramp * dt, phase: 0.0, mean: 0.5 }),
        },
        BoundarySpec::Velocity { velocity, peak, ramp, profile } => BoundarySpec::Velocity {
            velocity: velocity.map(u),
            peak: peak.map(|p| p * speed),
            ramp: ramp * dt,
            profile,
        },
        BoundarySpec::Pressure { density: d } => BoundarySpec::Pressure { density: d * density },
        BoundarySpec::Outflow { density: d } => BoundarySpec::Outflow { density: d * density },
        other => other,
    };
    let nu = (tau - 0.5) / 3.0 * dx * dx / dt;
    let (viscosity, tau) = match viscosity_mode {
        0..=9 => (None, Some(tau)),
        10..=17 => (Some(nu), None),
        18 => (Some(nu), Some(tau)),
        _ => (None, None),
    };
    let obstacles = obstacles
        .into_iter()
        .map(|o| match o {
            ObstacleSpec::Circle { center, radius, treatment } => {
                ObstacleSpec::Circle { center: at(center), radius: radius * dx, treatment }
            }
            ObstacleSpec::Rectangle { min, max } => {
                let min = at(min);
                ObstacleSpec::Rectangle { min, max: [min[0] + max[0] * dx, min[1] + max[1] * dx] }
            }
        })
        .collect();
    let particles: Vec<ParticleSpec> = particles
        .into_iter()
        .map(|p| ParticleSpec {
            center: at(p.center),
            radius: p.radius * dx,
            density: p.density * density,
            velocity: u(p.velocity),
            angular_velocity: p.angular_velocity / dt,
            fixed: p.fixed,
        })
        .collect();
    // Stiffness k in units of the lightest disc's m/Δt² (k Δt²/m ≲ 1 keeps the contact stable).
    let mass = particles
        .iter()
        .map(|p| p.density * std::f64::consts::PI * p.radius * p.radius)
        .fold(f64::INFINITY, f64::min)
        .min(1e300);
    let dem = dem.map(|d| DemSpec {
        dt: d.dt * dt,
        normal_stiffness: d.normal_stiffness * mass / (dt * dt) * d.thickness,
        tangential_stiffness: d.tangential_stiffness * mass / (dt * dt) * d.thickness,
        normal_damping: d.normal_damping * mass / dt * d.thickness,
        tangential_damping: d.tangential_damping * mass / dt * d.thickness,
        ..d
    });
    Scene {
        name: "fuzz".into(),
        lattice: LatticeSpec { nodes: [nx, ny], dx, dt },
        duration: steps * dt,
        fluid: FluidSpec { density, viscosity, tau },
        collision,
        precision: if f32 { Precision::F32 } else { Precision::F64 },
        body_force: body_force.map(accel),
        // With a velocity scale, a body force follows a linear ramp over the run.
        body_force_profile: (body_force.is_some() && velocity_scale.is_some())
            .then(|| TimeProfile::Table { points: vec![[0.0, 0.0], [steps * dt, 1.0]] }),
        initial_velocity: u(initial_velocity),
        initial_field: None,
        initial_state: None,
        steady: None,
        boundaries: BoundariesSpec { west: side(west), east: side(east), south: side(south), north: side(north) },
        obstacles,
        particles,
        dem,
        coupling: CouplingSpec { weighting, solid_collision, ..Default::default() },
        gravity: accel(gravity),
        velocity_scale: velocity_scale.map(|v| v * speed),
        length_scale: length_scale.map(|l| l * dx),
        moving_window: None,
        output: OutputSpec {
            every: every * dt,
            probes: probes.into_iter().map(at).collect(),
            vtk,
            vtk_every: vtk_every.map(|e| e * dt),
            vtk_format: if ascii { VtkFormat::Ascii } else { VtkFormat::Binary },
            state: false,
            checkpoint_every: None,
        },
    }
}

fn scenes() -> impl Strategy<Value = Scene> {
    let lattice = (nodes(), nodes(), real(1e-5, 1e-2), real(1.0, 100.0), real(1.0, 6.0));
    // Modes 0–17 give τ or ν; 18 both, 19 neither (refused).
    let fluid = (real(500.0, 2000.0), real(0.52, 2.0), 0u8..20);
    let forces = (prop::option::of(pair(-1e-5, 1e-5)), pair(-0.05, 0.05), pair(-1e-5, 1e-5));
    let coupling = (
        prop_oneof![Just(Weighting::TauDependent), Just(Weighting::Fraction)],
        prop_oneof![10 => Just(SolidCollision::Sc1), 10 => Just(SolidCollision::Sc2), 1 => Just(SolidCollision::Sc3)],
    );
    let output = (
        prop::option::of(real(0.001, 0.1)),
        prop::option::of(real(1.0, 40.0)),
        real(1.0, 3.0),
        prop::collection::vec(pair(0.0, 1.0), 0..3),
        any::<bool>(),
        prop::option::weighted(0.2, real(1.0, 3.0)),
        any::<bool>(),
    );
    let geometry = (
        prop::collection::vec(obstacle(), 0..2),
        prop::collection::vec(particle(), 0..3),
        prop::option::weighted(0.95, dem()),
    );
    (lattice, fluid, collision(), any::<bool>(), forces, sides(), sides(), geometry, coupling, output).prop_map(
        |(lattice, fluid, collision, f32, forces, we, sn, (obstacles, particles, dem), coupling, output)| {
            scene(lattice, fluid, collision, f32, forces, we, sn, obstacles, particles, dem, coupling, output)
        },
    )
}

/// Field paths with the indices dropped (`particles[2].center` → `particles[].center`).
fn family(field: &str) -> String {
    let mut out = String::new();
    let mut skipping = false;
    for c in field.chars() {
        match c {
            '[' => {
                skipping = true;
                out.push('[');
            }
            ']' => {
                skipping = false;
                out.push(']');
            }
            _ if skipping => {}
            _ => out.push(c),
        }
    }
    out
}

const SECTIONS: &[&str] = &[
    "lattice",
    "duration",
    "fluid",
    "collision",
    "precision",
    "body_force",
    "initial_velocity",
    "boundaries",
    "obstacles",
    "particles",
    "dem",
    "coupling",
    "gravity",
    "velocity_scale",
    "length_scale",
    "output",
];

#[test]
fn generated_scenes_are_refused_with_a_named_field_or_run_five_steps() {
    let limits = Limits { memory_bytes: 64.0 * (1 << 20) as f64, ..Limits::default() };
    let refused: RefCell<BTreeMap<String, usize>> = RefCell::default();
    let valid = RefCell::new(0usize);
    let config = Config { cases: CASES, failure_persistence: None, max_shrink_iters: 2000, ..Config::default() };
    let start = std::time::Instant::now();
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let result = runner.run(&scenes(), |scene| {
        // Through JSON text: what parses writes the same text again (NaN and ±∞ are written
        // as null, which is "absent" for an optional field and refused for a required one).
        let text = serde_json::to_string(&scene).unwrap();
        match Scene::from_json(&text) {
            Ok(back) => prop_assert_eq!(serde_json::to_string(&back).unwrap(), text),
            Err(e) => prop_assert!(!e.message.is_empty()),
        }
        match scene.check(&limits) {
            Err(e) => {
                let section = e.field.split(['.', '[']).next().unwrap_or("");
                prop_assert!(SECTIONS.contains(&section), "refused without a known field: {e}");
                prop_assert!(!e.message.is_empty());
                *refused.borrow_mut().entry(family(&e.field)).or_default() += 1;
            }
            Ok(checked) => {
                let sim = AnySimulation::from_scene(&checked);
                prop_assert!(sim.is_ok(), "check accepted what from_scene refuses: {:?}", sim.err());
                let stepped = match sim.unwrap() {
                    AnySimulation::F32(mut s) => (0..5).try_for_each(|_| s.step()),
                    AnySimulation::F64(mut s) => (0..5).try_for_each(|_| s.step()),
                };
                // A divergence is reported as a value; a DEM or any other error would be a
                // scene that `check` should have refused.
                if let Err(e) = stepped {
                    prop_assert!(
                        matches!(e, solver::simulation::SimulationError::Diverged(_)),
                        "a checked scene failed with {e}"
                    );
                }
                *valid.borrow_mut() += 1;
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let refused = refused.into_inner();
    let valid = valid.into_inner();
    let total = valid + refused.values().sum::<usize>();
    println!(
        "{total} generated scenes in {:.1} s: {valid} valid ({:.1} %), refused by field:",
        start.elapsed().as_secs_f64(),
        100.0 * valid as f64 / total as f64
    );
    let mut rows: Vec<_> = refused.iter().collect();
    rows.sort_by(|a, b| b.1.cmp(a.1));
    for (field, n) in rows {
        println!("  {n:6}  {field}");
    }
    assert_eq!(total, CASES as usize);
    assert!(valid as f64 >= 0.3 * total as f64, "only {valid} of {total} scenes were valid");
}
