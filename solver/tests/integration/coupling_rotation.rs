//! The torque path of both couplings, end to end (scene → simulation → DEM): a free disc on the
//! centreline of plane Couette flow spins at ω = −γ̇/2 (a torque-free cylinder turns with the
//! local vorticity of a linear shear at vanishing Reynolds number, Jeffery 1922; Zettner &
//! Yoda 2001, Exp. Fluids 30, measured ω → γ̇/2 as Re → 0 and weak confinement).

use solver::scene::{
    BounceBackInterpolation, BoundariesSpec, BoundarySpec, CollisionSpec, CouplingSpec, DemSpec, FluidSpec,
    LatticeSpec, OutputSpec, ParticleSpec, Scene,
};
use solver::simulation::Simulation;

/// Couette channel `n` × `n` nodes, walls at ±U_w, disc of 20 cells per diameter at the centre.
const D_CELLS: f64 = 20.0;
const DX: f64 = 1.0e-3;
const DT: f64 = 0.1;
/// Lattice wall speed.
const UW: f64 = 0.01;

fn couette_scene(n: usize, coupling: CouplingSpec, collision: CollisionSpec) -> Scene {
    let u = UW * DX / DT;
    let l = n as f64 * DX;
    let lattice = LatticeSpec { nodes: [n, n], dx: DX, dt: DT };
    let fluid = FluidSpec { density: 1000.0, viscosity: None, tau: Some(0.8) };
    let boundaries = BoundariesSpec {
        west: BoundarySpec::Periodic,
        east: BoundarySpec::Periodic,
        south: BoundarySpec::MovingWall { velocity: [-u, 0.0] },
        north: BoundarySpec::MovingWall { velocity: [u, 0.0] },
    };
    Scene {
        collision,
        particles: vec![ParticleSpec::at_rest([0.5 * l, 0.5 * l], 0.5 * D_CELLS * DX, 1000.0)],
        dem: Some(DemSpec::new(DT, 1.0)),
        coupling,
        velocity_scale: Some(u),
        length_scale: Some(D_CELLS * DX),
        ..Scene::new(
            "couette disc",
            lattice,
            1000.0 * DT,
            fluid,
            boundaries,
            OutputSpec { vtk: false, ..OutputSpec::every(DT) },
        )
    }
}

/// The disc's mean ω over the last quarter of `steps`, over γ̇/2 (sign included: −1 expected).
fn spin_ratio(n: usize, coupling: CouplingSpec, collision: CollisionSpec, steps: usize) -> f64 {
    let checked = couette_scene(n, coupling, collision).check(&Default::default()).expect("valid scene");
    let mut sim = Simulation::<f64>::from_scene(&checked).expect("assembles");
    // The linear profile of the halfway moving walls: u(y) = −U_w + 2 U_w (y + ½)/n.
    sim.fluid.initialise(|_, y| (1.0, -UW + 2.0 * UW * (y as f64 + 0.5) / n as f64, 0.0));
    let shear = 2.0 * UW / n as f64 / DT; // γ̇ (1/s)
    let mut sum = 0.0;
    let mut count = 0;
    for k in 0..steps {
        sim.step().expect("runs");
        if k >= steps * 3 / 4 {
            sum += sim.particles.as_ref().unwrap().dem().discs()[0].angular_velocity;
            count += 1;
        }
    }
    sum / count as f64 / (0.5 * shear)
}

/// 20 cells per D in a channel 6 D wide (D/H = 1/6), Re_p = γ̇R²/ν ≈ 0.17, from rest for
/// 4000 steps (≈ 27 viscous times R²/ν; measured: −0.9890 at 2000 steps and −0.9933 at 4000
/// for PSM, and at 10 D wide −0.9963 at 4000, so confinement and the slow far field take a
/// few tenths of a percent). Tolerance: 1 %, the target for both couplings.
#[test]
fn a_free_disc_in_couette_flow_spins_at_half_the_shear_rate_with_both_couplings() {
    let trt = CollisionSpec::Trt { magic: Some(3.0 / 16.0) };
    for (name, c) in [
        ("psm", CouplingSpec::default()),
        ("momentum exchange, linear", CouplingSpec::momentum_exchange(BounceBackInterpolation::Linear)),
        ("momentum exchange, quadratic", CouplingSpec::momentum_exchange(BounceBackInterpolation::Quadratic)),
    ] {
        let r = spin_ratio(120, c, trt.clone(), 4000);
        eprintln!("{name}: ω/(γ̇/2) = {r:.5}");
        assert!((r + 1.0).abs() < 0.01, "{name}: ω/(γ̇/2) = {r:.5}, expected −1 within 1 %");
    }
}

/// The coupling options the momentum exchange does not take are refused with the field named.
#[test]
fn the_checker_refuses_mixed_coupling_options() {
    let trt = CollisionSpec::Trt { magic: Some(3.0 / 16.0) };
    let psm = CouplingSpec { interpolation: Some(BounceBackInterpolation::Quadratic), ..Default::default() };
    let e = couette_scene(120, psm, trt.clone()).check(&Default::default()).unwrap_err();
    assert_eq!(e.field, "coupling.interpolation");
    let mut me = CouplingSpec::momentum_exchange(BounceBackInterpolation::Linear);
    me.solid_collision = solver::scene::SolidCollision::Sc3;
    let e = couette_scene(120, me, trt.clone()).check(&Default::default()).unwrap_err();
    assert_eq!(e.field, "coupling.method");
    let mut small = couette_scene(120, CouplingSpec::momentum_exchange(BounceBackInterpolation::Linear), trt);
    small.particles[0].radius = 1.5 * DX;
    let e = small.check(&Default::default()).unwrap_err();
    assert_eq!(e.field, "particles[0].radius");
}
