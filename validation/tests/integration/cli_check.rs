//! `lbdem check SCENE`, the dry run: it prints the numbers a run would have (τ, Ma, Re, steps,
//! memory, wall time from the committed bench) and writes nothing; a bad scene exits 2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn lbdem(cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lbdem"));
    c.current_dir(cwd).env("RAYON_NUM_THREADS", "2");
    c
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn the_cylinder_scene_states_the_benchmark_reynolds_number_and_a_wall_time() {
    let o = lbdem(&repo()).args(["check", "scenes/channel-with-cylinder.json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    // Schäfer & Turek (1996) 2D-1: Re = Ū D / ν = 0.2 · 0.1 / 1e-3 = 20 (Ū = ⅔ of the 0.3 m/s peak).
    assert!(out.contains("Re = 20.0000"), "{out}");
    // cylinder-2d1's N = 10 run: τ = 0.55, at most 40 s of Δt = 1/600 s (it stops when steady).
    assert!(out.contains("τ = 0.550000") && out.contains("24000 fluid steps"), "{out}");
    // The committed default bench has TRT f64 at 2 threads, so an estimate must be made from it.
    assert!(out.contains("MLUPS (lbdem bench at "), "{out}");
}

#[test]
fn check_writes_nothing_and_says_when_no_speed_was_measured() {
    let dir = std::env::temp_dir().join(format!("lbdem-check-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(repo().join("scenes/settling-paper.json"), dir.join("s.json")).unwrap();
    let before = listing(&dir);
    let o = lbdem(&dir).args(["check", "s.json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("1 disc, 8 DEM sub-steps per step"), "{out}");
    assert!(out.contains("wall time  not estimated"), "{out}");
    assert_eq!(listing(&dir), before, "a dry run must not write");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_refused_scene_exits_2_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("lbdem-check-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo().join("scenes/couette.json")).unwrap()).unwrap();
    v["lattice"]["dx"] = serde_json::json!(-1.0);
    std::fs::write(dir.join("bad.json"), v.to_string()).unwrap();
    let o = lbdem(&dir).args(["check", "bad.json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("lattice.dx"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty());
    assert_eq!(listing(&dir), vec!["bad.json".to_string()]);
    let _ = std::fs::remove_dir_all(dir);
}
