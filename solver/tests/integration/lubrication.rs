//! The lubrication correction, end to end (scene → simulation → DEM sub-steps): a disc pushed
//! towards the floor of a closed box by a constant force approaches it at the speed the 2D film
//! law allows, v = F / (λ μ), λ = 4π / (α − tanh α), cosh α = 1 + h/a (Jeffrey & Onishi 1981, the
//! exact Stokes resistance of a cylinder moving normal to a plane wall; λ → 3√2π (a/h)^{3/2} as
//! h → 0), once the gap is below one lattice spacing, where the lattice alone lets it fall too
//! fast.

use solver::coupling::options::LubricationSpec;
use solver::scene::{
    BoundariesSpec, CollisionSpec, CouplingSpec, DemSpec, FluidSpec, LatticeSpec, OutputSpec, ParticleSpec, Scene,
};
use solver::simulation::Simulation;
use std::f64::consts::PI;

const DX: f64 = 1e-3;
const DT: f64 = 1e-3;
const TAU: f64 = 1.0;
const RHO_F: f64 = 1000.0;
const RHO_S: f64 = 2000.0;
const G: f64 = 0.1;
const N: usize = 64;

fn mu() -> f64 {
    RHO_F * (TAU - 0.5) / 3.0 * DX * DX / DT
}

fn scene(radius_cells: f64, start_gap_cells: f64, coupling: CouplingSpec) -> Scene {
    let a = radius_cells * DX;
    let m = RHO_S * PI * a * a;
    let k = 1e3 * m / (DT * DT);
    let lattice = LatticeSpec { nodes: [N, N], dx: DX, dt: DT };
    let fluid = FluidSpec { density: RHO_F, viscosity: None, tau: Some(TAU) };
    let output = OutputSpec { vtk: false, ..OutputSpec::every(DT) };
    Scene {
        collision: CollisionSpec::Trt { magic: Some(3.0 / 16.0) },
        particles: vec![ParticleSpec::at_rest([0.5 * N as f64 * DX, a + start_gap_cells * DX], a, RHO_S)],
        dem: Some(DemSpec { normal_damping: 2.0 * (k * m).sqrt(), ..DemSpec::new(DT / 10.0, k) }),
        coupling,
        gravity: [0.0, -G],
        velocity_scale: Some(0.01 * DX / DT),
        ..Scene::new("lubrication", lattice, 30.0, fluid, BoundariesSpec::walls(), output)
    }
}

/// Jeffrey & Onishi's (1981) resistance λ = F/(μ v) of a cylinder of radius `a` at gap `h`.
fn resistance(a: f64, h: f64) -> f64 {
    let alpha = (1.0 + h / a).acosh();
    4.0 * PI / (alpha - alpha.tanh())
}

/// The approach speed (m/s) when the gap first falls below each of `gaps` (cells), over the
/// film law's speed there.
fn approach(coupling: CouplingSpec, radius_cells: f64, gaps: &[f64]) -> Vec<f64> {
    let checked = scene(radius_cells, 4.0, coupling).check(&Default::default()).expect("valid scene");
    let mut sim = Simulation::<f64>::from_scene(&checked).expect("assembles");
    let a = radius_cells * DX;
    let force = (RHO_S - RHO_F) * PI * a * a * G;
    let mut out = vec![f64::NAN; gaps.len()];
    for _ in 0..30_000 {
        sim.step().expect("runs");
        let d = &sim.particles.as_ref().unwrap().dem().discs()[0];
        let h = d.position.y - a;
        for (k, &g) in gaps.iter().enumerate() {
            if out[k].is_nan() && h < g * DX {
                out[k] = -d.velocity.y / (force / (resistance(a, h) * mu()));
            }
        }
        if out.iter().all(|v| !v.is_nan()) {
            break;
        }
    }
    out
}

/// PSM (the many-disc case's coupling), a = 6 cells, released 4 cells above the floor. Measured:
/// v/v_law = 0.97, 0.95, 0.98 at h = 0.5, 0.25, 0.1 Δx with the correction, 2.3, 4.8, 15 without;
/// at h = 2 and 1 Δx (the lattice alone, the correction is zero there) 1.20 and 1.50. The bound,
/// 10 %, allows for what the law leaves out here: the box's other walls (26 cells away) and PSM's
/// effective radius, a fraction of a cell off the nominal one.
#[test]
fn corrected_film_drains_at_the_lubrication_law_speed() {
    let gaps = [0.5, 0.25, 0.1];
    let plain = approach(CouplingSpec::default(), 6.0, &gaps);
    let lubricated = CouplingSpec { lubrication: Some(LubricationSpec::default()), ..Default::default() };
    let corrected = approach(lubricated, 6.0, &gaps);
    eprintln!("v / v_law at h/Δx = {gaps:?}: without the correction {plain:.3?}, with {corrected:.3?}");
    for (k, &h) in gaps.iter().enumerate() {
        assert!((corrected[k] - 1.0).abs() < 0.10, "h = {h} Δx: v/v_law = {:.3} with the correction", corrected[k]);
        assert!(plain[k] > 2.0, "h = {h} Δx: v/v_law = {:.3} without the correction (the lattice alone)", plain[k]);
    }
}

#[test]
fn lubrication_out_of_range_is_refused_naming_the_field() {
    for (spec, field) in [
        (LubricationSpec { cutoff: 0.0, min_gap: 0.01 }, "coupling.lubrication.cutoff"),
        (LubricationSpec { cutoff: 5.0, min_gap: 0.01 }, "coupling.lubrication.cutoff"),
        (LubricationSpec { cutoff: 1.0, min_gap: 1.0 }, "coupling.lubrication.min_gap"),
        (LubricationSpec { cutoff: 1.0, min_gap: f64::NAN }, "coupling.lubrication.min_gap"),
    ] {
        let s = scene(6.0, 4.0, CouplingSpec { lubrication: Some(spec), ..Default::default() });
        let e = s.check(&Default::default()).expect_err("refused").to_string();
        assert!(e.contains(field), "{spec:?}: {e}");
    }
}
