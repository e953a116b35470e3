//! Light discs: the explicit PSM–DEM coupling diverges for a disc lighter than the fluid, the
//! virtual mass (Schwarz, Kempe & Fröhlich 2015) carries it, and checked by physics: steady
//! terminal motion depends on |ρ_s − ρ_f| only, so a disc rising at ρ_s/ρ_f = 0.5 reaches the
//! |U_t| of one settling at 1.5 in the same gravity. At 4 cells per radius (`lbdem study
//! light-discs --quick`'s scene), about a second of runs.

use solver::scene::SolidCollision;
use validation::cases::Fidelity;
use validation::study::light_discs::{mirror, run_one, Setup};

#[test]
fn a_disc_rising_at_half_the_fluid_density_reaches_the_terminal_speed_of_its_mirror() {
    let setup = Setup::new(Fidelity::Quick);
    for sc in [SolidCollision::Sc1, SolidCollision::Sc2] {
        let m = mirror(&setup, sc).expect("both scenes are accepted");
        assert!(m.rising.virtual_mass && !m.settling.virtual_mass, "only the light disc gets the virtual mass");
        assert!(m.rising.stable && m.settling.stable, "{m:?}");
        // 1 %: the terminal speeds are the same physical quantity; the runs differ only in the
        // disc's inertia, which steady motion does not see.
        assert!(m.difference.abs() < 0.01, "{}: |U_t(0.5)|/|U_t(1.5)| − 1 = {:.4}", m.solid_collision, m.difference);
        // And both are the Faxén speed the gravity was set for, within the settling study's bound
        // for this resolution (SC2 is 17 % off at 4 cells per radius, SC1 7 %).
        let bound = if sc == SolidCollision::Sc1 { 0.10 } else { 0.20 };
        assert!(m.rising.error < bound, "{m:?}");
    }
}

#[test]
fn without_the_virtual_mass_a_light_disc_diverges_and_a_heavy_one_is_unchanged() {
    let setup = Setup::new(Fidelity::Quick);
    let g = setup.gravity(0.5);
    let bare = run_one(&setup, 0.5, g, SolidCollision::Sc1, false).unwrap();
    assert!(!bare.stable && bare.status.contains("diverged"), "{bare:?}");
    // A heavy disc never gets the virtual mass: the paper's scheme, stable.
    let heavy = run_one(&setup, 1.1, setup.gravity(1.1), SolidCollision::Sc1, true).unwrap();
    assert!(!heavy.virtual_mass && heavy.stable, "{heavy:?}");
}
