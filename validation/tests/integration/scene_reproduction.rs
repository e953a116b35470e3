//! A case's saved scene run by `lbdem run` repeats the case's run bitwise: for a particle run
//! (the DKT pair, PSM, shortened to 30 ms) every disc position and velocity the case recorded
//! equals `series.csv`'s value to the last bit; for an analytical run (the force-driven
//! Poiseuille channel, BGK, H = 8, the first width of the quick order study) and a cylinder run
//! (the 2D-1 channel at 10 cells per diameter, quadratic interpolated bounce-back with the
//! steady-state filter, shortened to 0.5 s) the final state `lbdem run` writes (`state.bin`:
//! ρ, u and f − f^eq of every node in f64) equals the case's, and so does the velocity profile
//! the Poiseuille case records and its error. For a moving-window run (the quick
//! `settling-channel4` run, ν = 5e-4 m²/s, at 8 cells per diameter for 0.2 s) the disc's
//! heights above the initial bottom wall, `y − window_travel_m`, equal the case's as well, and
//! the example scene `scenes/settling-channel4.json` is that case's run at default fidelity.

use std::path::Path;
use std::process::Command;
use validation::cases::cylinder_setup::{self, Operator, Precision, RunSpec, Stop, Treatment, ST_2D1};
use validation::cases::dkt::{dkt_scene, pair_centres, run_scene_pair, OFFSET, SEPARATION};
use validation::cases::poiseuille::{force_driven, TAU_BGK, U_MAX};
use validation::cases::settling::{channel4_setup, run_settling, CHANNEL4_RUNS};
use validation::cases::support::{file_stem, relative_l2, save_scene, save_scene_as};

fn lbdem_run(scene: &Path, out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_lbdem")).arg("run").arg(scene).arg("--out").arg(out).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lbdem-reproduction-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn lbdem_run_of_a_saved_dkt_scene_repeats_the_case_run_bitwise() {
    let dir = temp("dkt");
    let scene = dkt_scene(&pair_centres(SEPARATION, OFFSET), 0.03, 1);
    save_scene_as(&dir, "dkt-pair", &scene).unwrap();
    let saved = dir.join("scenes").join(format!("{}.json", file_stem("dkt-pair")));
    let case = run_scene_pair(scene.clone(), &|_, _| {}).unwrap();
    let out = dir.join("run");
    lbdem_run(&saved, &out);
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut compared = 0;
    for line in csv.lines().skip(1) {
        let row: Vec<&str> = line.split(',').collect();
        let t: f64 = row[0].parse().unwrap();
        // The case records every 1 ms, the scene's output every 5 ms: the rows at the same
        // simulated time (both read the simulation's clock, so the times are equal bitwise).
        let Some(j) = case.t.iter().position(|&s| s.to_bits() == t.to_bits()) else { continue };
        for k in 0..2 {
            for (name, value) in [
                ("x_m", case.pos[k][j][0]),
                ("y_m", case.pos[k][j][1]),
                ("vx_m_s", case.vel[k][j][0]),
                ("vy_m_s", case.vel[k][j][1]),
            ] {
                let printed: f64 = row[col(&format!("disc{k}_{name}"))].parse().unwrap();
                assert_eq!(
                    printed.to_bits(),
                    value.to_bits(),
                    "disc {k} {name} at t = {t} s: {printed:e} vs {value:e}"
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 24, "only {compared} values compared");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn lbdem_run_of_a_saved_poiseuille_scene_ends_in_the_case_state_bitwise() {
    let dir = temp("poiseuille");
    let h = 8;
    let case = force_driven(&dir, "bgk", TAU_BGK, h, U_MAX, 1e-12).unwrap();
    let saved = dir.join("scenes").join(format!("force-bgk-tau{TAU_BGK}-h{h}-u{U_MAX}.json"));
    let out = dir.join("run");
    lbdem_run(&saved, &out);
    let state =
        solver::grid_sequencing::SavedState::from_bytes(&std::fs::read(out.join("state.bin")).unwrap()).unwrap();
    assert_eq!(state.nodes, [2, h]);
    // u_x(y) at column 0, as the case reads it.
    let profile: Vec<f64> = (0..h).map(|y| state.fields[y * 2][1]).collect();
    for (y, (a, b)) in profile.iter().zip(&case.profile).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "u_x at row {y}: {a:e} vs {b:e}");
    }
    let error = relative_l2(&profile, &case.exact);
    assert_eq!(error.to_bits(), case.error.to_bits(), "{error:e} vs {:e}", case.error);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn lbdem_run_of_a_saved_cylinder_scene_ends_in_the_case_state_bitwise() {
    let dir = temp("cylinder");
    let spec = RunSpec::new(10, Treatment::BflQuadratic, Operator::Trt, Precision::F64);
    let stop = Stop::Time { time: 0.5, damping: true };
    let case = cylinder_setup::run(&ST_2D1, spec, stop, &[], None, &|_| {}).unwrap();
    save_scene(&dir, &case.scene).unwrap();
    assert!(case.scene.steady.is_some() && case.scene.output.state);
    let out = dir.join("run");
    lbdem_run(&dir.join("scenes").join(format!("{}.json", case.scene.name)), &out);
    let written = std::fs::read(out.join("state.bin")).unwrap();
    let recorded = case.snapshot.as_ref().unwrap().to_bytes();
    assert_eq!(written.len(), recorded.len());
    assert!(written == recorded, "the final state of `lbdem run` differs from the case's");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn lbdem_run_of_a_saved_moving_window_scene_repeats_the_case_trajectory_bitwise() {
    let dir = temp("window");
    let setup = channel4_setup(&CHANNEL4_RUNS[1], 8, 0.2);
    let scene = setup.scene();
    assert!(scene.moving_window.is_some());
    save_scene_as(&dir, &setup.label, &scene).unwrap();
    let case = run_settling(&setup, &|_, _| {}).unwrap();
    let out = dir.join("run");
    lbdem_run(&dir.join("scenes").join(format!("{}.json", file_stem(&setup.label))), &out);
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (mut compared, mut travel) = (0, 0.0);
    for line in csv.lines().skip(1) {
        let row: Vec<&str> = line.split(',').collect();
        let value = |name: &str| -> f64 { row[col(name)].parse().unwrap() };
        let t = value("time_s");
        let Some(j) = case.t.iter().position(|&s| s.to_bits() == t.to_bits()) else { continue };
        travel = value("window_travel_m");
        for (name, printed, recorded) in [
            ("x", value("disc0_x_m"), case.x[j]),
            ("y - travel", value("disc0_y_m") - travel, case.y[j]),
            ("vx", value("disc0_vx_m_s"), case.vx[j]),
            ("vy", value("disc0_vy_m_s"), case.vy[j]),
        ] {
            assert_eq!(printed.to_bits(), recorded.to_bits(), "{name} at t = {t} s: {printed:e} vs {recorded:e}");
            compared += 1;
        }
    }
    assert!(compared >= 4 * 20, "only {compared} values compared");
    // The window moved: the comparison covers shifted states, not only a fixed box.
    assert!(travel >= 3.0 * setup.dx, "the window travelled only {travel:e} m");
    let _ = std::fs::remove_dir_all(dir);
}

/// `scenes/settling-channel4.json`, the example scene with a moving window, is the
/// `settling-channel4` case's ν = 5e-4 m²/s run at default fidelity: the same scene but for its
/// name and the decimal Δx, Δt and DEM Δt it prints, which the case computes as D/20,
/// (τ − ½)Δx²/(3ν) and Δt/4 (equal within a few f64 roundings, 1e-14 relative).
#[test]
fn the_example_moving_window_scene_is_the_channel4_case_run() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/settling-channel4.json");
    let example = solver::scene::Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    let run = CHANNEL4_RUNS[1];
    assert_eq!(run.nu, 5e-4);
    let mut case = channel4_setup(&run, 20, run.duration).scene();
    let close = |name: &str, a: f64, b: f64| assert!(((a - b) / b).abs() < 1e-14, "{name}: {a:e} vs {b:e}");
    close("lattice.dx", example.lattice.dx, case.lattice.dx);
    close("lattice.dt", example.lattice.dt, case.lattice.dt);
    let dem_dt = example.dem.as_ref().unwrap().dt;
    close("dem.dt", dem_dt, case.dem.as_ref().unwrap().dt);
    case.name = example.name.clone();
    case.lattice.dx = example.lattice.dx;
    case.lattice.dt = example.lattice.dt;
    case.dem.as_mut().unwrap().dt = dem_dt;
    assert_eq!(example, case);
}
