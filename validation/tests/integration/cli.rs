//! The `lbdem` command's contract: exit status 2 and nothing written on bad input, a clean run
//! of a user scene writes its VTK, CSV and JSON files.

use std::path::PathBuf;
use std::process::Command;

fn lbdem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lbdem"))
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lbdem-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scene_with(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/couette.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f(&mut v);
    v.to_string()
}

#[test]
fn a_bad_scene_exits_2_naming_the_field_and_writes_nothing() {
    let dir = temp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("bad.json");
    std::fs::write(&scene, scene_with(|v| v["fluid"] = serde_json::json!({"density": 1000.0, "tau": 0.4}))).unwrap();
    let out = dir.join("out");
    let o = lbdem().arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("fluid.tau") && err.contains("> 0.5"), "{err}");
    assert!(!out.exists(), "nothing may be written for a bad scene");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn malformed_json_exits_2_with_line_and_column() {
    let dir = temp("malformed");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("m.json");
    std::fs::write(&scene, "{\n  \"lattice\": { \"nodes\": [4, 4],\n }").unwrap();
    let o = lbdem().arg("run").arg(&scene).arg("--out").arg(dir.join("out")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 3"), "{err}");
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_flags_and_unknown_cases_exit_2() {
    let o = lbdem().args(["validate", "--fast"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let dir = temp("unknown-case");
    let o = lbdem().args(["validate", "no-such-case", "--out"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("poiseuille"));
}

#[test]
fn list_names_the_analytical_cases() {
    let o = lbdem().arg("list").output().unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for c in ["poiseuille", "couette", "taylor-green"] {
        assert!(s.contains(c), "{s}");
    }
}

#[test]
fn running_the_example_couette_scene_writes_vtk_csv_and_json() {
    let dir = temp("run");
    let scene = dir.join("c.json");
    std::fs::create_dir_all(&dir).unwrap();
    // A short version of the example: 0.5 s.
    std::fs::write(&scene, scene_with(|v| v["duration"] = serde_json::json!(0.5))).unwrap();
    let out = dir.join("out");
    let o = lbdem().arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Binary (raw appended) by default: the XML header is text.
    let vti = String::from_utf8_lossy(&std::fs::read(out.join("fields.vti")).unwrap()).to_string();
    assert!(vti.contains("<ImageData") && vti.contains("Name=\"velocity\"") && vti.contains("encoding=\"raw\""));
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(csv.starts_with("time_s,"));
    assert!(csv.lines().count() >= 2);
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["steps_run"], 250);
    // No temporary files are left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.contains(".tmp"), "{n}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn running_a_particle_scene_records_each_disc_in_the_csv() {
    let dir = temp("disc");
    std::fs::create_dir_all(&dir).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/settling-paper.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    // 0.1 s: 2778 steps of 30 × 650 nodes.
    v["duration"] = serde_json::json!(0.1);
    v["output"]["every"] = serde_json::json!(0.01);
    let scene = dir.join("s.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let out = dir.join("out");
    let o = lbdem().arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no {name}: {header:?}"));
    let (y, vy, fy) = (col("disc0_y_m"), col("disc0_vy_m_s"), col("disc0_fy_hydro_n"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    // Released at rest at y = 0.378 m; after 0.1 s it sinks, and the fluid pushes back up.
    assert_eq!(first[y], 0.378);
    assert!(last[y] < first[y] && last[vy] < 0.0 && last[fy] > 0.0, "{last:?}");
    // By 0.1 s the disc barely accelerates (m dv/dt ≈ 0.2 % of its weight), so the recorded
    // hydrodynamic force must carry its buoyant weight (ρ_s − ρ_f)πr²g = 1.108 N/m: 2 %.
    let weight = 1000.0 * std::f64::consts::PI * 0.006f64.powi(2) * 9.8;
    assert!((last[fy] - weight).abs() < 0.02 * weight, "F_y = {} N/m, weight {weight}", last[fy]);
    // Free fall under buoyancy-reduced gravity would reach g(1 − ρ_f/ρ_s)t = 0.49 m/s.
    assert!(last[vy] > -0.1 * 0.49, "{}", last[vy]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_passing_case_exits_0_with_provenance_and_the_quick_output_stays_out_of_reports() {
    let dir = temp("couette-quick").join("quick");
    let o = lbdem().args(["validate", "couette", "--quick", "--out"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("couette/result.json")).unwrap()).unwrap();
    let p = &r["provenance"];
    assert_eq!(p["fidelity"], "quick");
    assert!(p["commit"].as_str().is_some_and(|c| !c.is_empty()), "{p}");
    assert!(p["dirty"].is_boolean() && p["rustc"].as_str().is_some_and(|s| s.starts_with("rustc")), "{p}");
    assert!(p["machine"]["threads"].as_u64().is_some_and(|t| t >= 1), "{p}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["cases"][0]["fidelity"], "quick");
    assert!(s["provenance"]["commit"].is_string());
    // Comparing a report with itself: nothing moved.
    let again = lbdem()
        .args(["validate", "couette", "--quick", "--out"])
        .arg(&dir)
        .arg("--compare-to")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(0));
    assert!(
        String::from_utf8_lossy(&again.stdout).contains("no check value moved"),
        "{}",
        String::from_utf8_lossy(&again.stdout)
    );
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn report_and_compare_to_without_results_exit_2() {
    let dir = temp("empty");
    std::fs::create_dir_all(&dir).unwrap();
    let o = lbdem().arg("report").arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = lbdem()
        .args(["validate", "couette", "--quick", "--out"])
        .arg(dir.join("out"))
        .arg("--compare-to")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--compare-to"));
    assert!(!dir.join("out").exists(), "nothing is written when the input is bad");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn an_output_directory_that_cannot_be_created_exits_2() {
    let dir = temp("blocked");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let o = lbdem().args(["validate", "couette", "--quick", "--out"]).arg(file.join("sub")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("output directory"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_panic_inside_a_run_exits_1_and_writes_run_json_with_the_error() {
    let dir = temp("panic");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("c.json");
    std::fs::write(&scene, scene_with(|v| v["duration"] = serde_json::json!(0.5))).unwrap();
    let out = dir.join("out");
    // The hidden fault hook panics inside a rayon task at the first sample after the start.
    let o = lbdem()
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .env("LBDEM_TEST_FAULT", "panic-in-step")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("internal error") && err.contains("injected fault"), "{err}");
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["status"], "error");
    let message = run["message"].as_str().unwrap();
    assert!(message.contains("injected fault") && message.contains("run.rs:"), "{message}");
    let _ = std::fs::remove_dir_all(dir);
}
