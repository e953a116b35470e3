//! The partially saturated method with many discs, on the paths a bed of discs takes: the
//! solid map updated disc by disc (only the discs that moved), nodes shared by several discs,
//! the overlay run in parallel blocks. The updated map is the one built from scratch, the
//! fluid's momentum change is exactly the discs' impulse, and nothing depends on the number of
//! threads.

use solver::coupling::{PartiallySaturatedCells, PsmParams, SolidDisc, SolidMap};
use solver::fluid::{CollisionOperator, Fluid, Sides, Trt};
use solver::lattice::moments;

use crate::support::Rng;

const NX: usize = 160;
const NY: usize = 120;

/// Periodic on all sides (so momentum is exchanged with the discs only), in a random state
/// around ρ = 1, u ≈ 0.03.
fn random_fluid(seed: u64) -> Fluid<f64> {
    crate::support::random_fluid(NX, NY, CollisionOperator::Trt(Trt::new(0.8, 3.0 / 16.0)), &Sides::periodic(), seed)
}

/// 80 discs of radius 4 or 6 on a jittered lattice of pitch 13 (neighbours closer than a cell
/// or overlapping share cells), a column straddling the periodic side; every fourth at rest.
fn bed(seed: u64) -> Vec<SolidDisc> {
    let mut rng = Rng(seed);
    (0..80)
        .map(|k| {
            let (i, j) = (k % 12, k / 12);
            let r = if (k * 7) % 3 == 0 { 6.0 } else { 4.0 };
            let moving = k % 4 != 0;
            SolidDisc {
                center: [
                    (i as f64 * 13.0 + 3.0 * rng.uniform()).rem_euclid(NX as f64),
                    12.0 + 13.0 * j as f64 + 2.0 * rng.uniform(),
                ],
                radius: r,
                velocity: if moving {
                    [0.02 * (rng.uniform() - 0.5), -0.01 - 0.01 * rng.uniform()]
                } else {
                    [0.0, 0.0]
                },
                angular_velocity: if moving { 2e-3 * (rng.uniform() - 0.5) } else { 0.0 },
            }
        })
        .collect()
}

fn fluid_momentum(fluid: &Fluid<f64>) -> [f64; 2] {
    let mut j = [0.0; 2];
    for y in 0..NY {
        for x in 0..NX {
            let (_, jx, jy) = moments(&fluid.node_populations(x, y));
            j[0] += jx;
            j[1] += jy;
        }
    }
    j
}

/// 12 coupled steps, the map updated each step after the moving discs advanced.
fn run(threads: usize) -> (Vec<f64>, Vec<solver::coupling::HydrodynamicLoad>, [f64; 2], usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut fluid = random_fluid(17);
        let mut discs = bed(5);
        let mut psm = PartiallySaturatedCells::new(PsmParams::default(), [true, true]);
        let j0 = fluid_momentum(&fluid);
        let mut impulse = [0.0; 2];
        let mut shared = 0;
        for _ in 0..12 {
            psm.update_map(&discs, fluid.layout());
            let fresh = SolidMap::build(&discs, fluid.layout(), [true, true], None);
            assert_eq!(psm.map().cells(), fresh.cells(), "the updated map is the map built from scratch");
            shared = shared.max(psm.map().cells().windows(2).filter(|w| w[0].node == w[1].node).count());
            fluid.step_with(|s, d, l, o| psm.collide(&discs, s, d, l, o, None)).unwrap();
            for h in psm.loads() {
                impulse[0] += h.force[0];
                impulse[1] += h.force[1];
            }
            for d in discs.iter_mut() {
                d.center[0] = (d.center[0] + d.velocity[0]).rem_euclid(NX as f64);
                d.center[1] = (d.center[1] + d.velocity[1]).rem_euclid(NY as f64);
            }
        }
        let j = fluid_momentum(&fluid);
        let balance = [j[0] + impulse[0] - j0[0], j[1] + impulse[1] - j0[1]];
        (fluid.populations().to_vec(), psm.loads().to_vec(), balance, shared)
    })
}

#[test]
fn many_discs_give_identical_results_on_one_and_two_threads() {
    let (a, la, balance, shared) = run(1);
    let (b, lb, _, _) = run(2);
    assert!(shared > 0, "no node is shared by two discs: the grouped path is not exercised");
    assert_eq!(la.len(), 80);
    // What the fluid gains is what the discs lose (B Σ Ω^s e_i per cell): exact but for
    // round-off in sums of ~2·10⁴ node momenta of order 10⁻², ≲ 10⁻¹³.
    let err = balance[0].abs().max(balance[1].abs());
    assert!(err < 1e-10, "momentum error {err:e}");
    assert!(a == b, "populations differ between 1 and 2 threads");
    assert!(la == lb, "loads differ between 1 and 2 threads");
}
