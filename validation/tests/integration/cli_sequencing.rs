//! `lbdem run` with `output.state` and `initial_state`: a run's final state starts a finer
//! run of the same domain (grid sequencing), and the obstacle's loads are in `series.csv`.

use serde_json::{json, Value};
use std::path::Path;
use std::process::Command;

fn run(scene: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lbdem")).arg("run").arg(scene).arg("--out").arg(out).output().unwrap()
}

fn channel() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/channel-with-cylinder.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("steady");
    v["boundaries"]["west"]["ramp"] = json!(0.0);
    v["output"] = json!({ "every": 0.01, "vtk": false, "state": true });
    v
}

/// The last row's value in column `name` of a `series.csv`, and the first row's.
fn first_and_last(csv: &str, name: &str) -> (f64, f64) {
    let mut lines = csv.lines();
    let k = lines.next().unwrap().split(',').position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<f64> = lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect();
    (rows[0], *rows.last().unwrap())
}

#[test]
fn a_finer_run_starts_from_a_coarser_runs_state_at_the_same_physical_velocity() {
    let dir = std::env::temp_dir().join(format!("lbdem-sequencing-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut coarse = channel();
    coarse["duration"] = json!(0.05);
    std::fs::write(dir.join("coarse.json"), coarse.to_string()).unwrap();
    let o = run(&dir.join("coarse.json"), &dir.join("coarse"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("coarse/state.bin").exists());
    let csv = std::fs::read_to_string(dir.join("coarse/series.csv")).unwrap();
    let (_, cd) = first_and_last(&csv, "obstacle0_cd");
    let (_, fx) = first_and_last(&csv, "obstacle0_fx_n_m");
    // Impulsive start: the inlet pushes fluid against the cylinder, a positive drag.
    assert!(cd > 0.0 && fx > 0.0, "C_D = {cd}, F_x = {fx}");
    let (_, u_coarse) = first_and_last(&csv, "max_speed_m_s");

    // Twice as fine, diffusive scaling (Δt / 4, same τ): the lattice velocities halve.
    let mut fine = channel();
    fine["lattice"] = json!({ "nodes": [440, 82], "dx": 0.005, "dt": 0.0016666666666666668 / 4.0 });
    fine["duration"] = json!(0.005);
    fine["initial_state"] = json!({ "from_run": "coarse" });
    std::fs::write(dir.join("fine.json"), fine.to_string()).unwrap();
    let o = run(&dir.join("fine.json"), &dir.join("fine"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("fine/series.csv")).unwrap();
    let (u_fine, _) = first_and_last(&csv, "max_speed_m_s");
    // The largest speed over the nodes of the interpolated field: the same flow sampled at
    // other points, within 10 % (a velocity left unrescaled would be off by 2×).
    assert!((u_fine / u_coarse - 1.0).abs() < 0.1, "fine starts at {u_fine} m/s, coarse ended at {u_coarse} m/s");

    // A run directory without a state is refused before anything runs, naming the field.
    fine["initial_state"] = json!({ "from_run": "nowhere" });
    std::fs::write(dir.join("missing.json"), fine.to_string()).unwrap();
    let o = run(&dir.join("missing.json"), &dir.join("missing"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("initial_state.from_run"));
    assert!(!dir.join("missing").exists());
    let _ = std::fs::remove_dir_all(dir);
}
