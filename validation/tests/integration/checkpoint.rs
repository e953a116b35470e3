//! Checkpoint/restart of `lbdem run`: a run resumed from the checkpoint written halfway
//! continues bitwise as the uninterrupted run (series.csv, run.json, final fields), for discs
//! with active tangential springs under a time-dependent body force (PSM and momentum
//! exchange), for an f32 channel with a time-dependent inlet and for a cylinder under the
//! steady-state filter, for a disc followed by a moving window (its travel is in the
//! checkpoint), and for a run started from a saved state that is gone when it resumes;
//! a truncated, corrupt,
//! foreign-version or other-scene checkpoint is refused with exit status 2 naming the problem.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lbdem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lbdem"))
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lbdem-checkpoint-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A spinning disc just above the floor of a closed box (friction 0.3) with a second one just
/// above it, slightly off its axis: within the first half the lower lands and the upper lands
/// on it, so floor and disc–disc springs are active at the checkpoint; a sinusoidal body force
/// drives the fluid. 200 steps of 10 DEM sub-steps, a checkpoint at step 100.
fn discs_scene(method: &str) -> serde_json::Value {
    serde_json::json!({
        "name": format!("checkpoint-discs-{method}"),
        "lattice": { "nodes": [40, 24], "dx": 1.0e-3, "dt": 1.0e-4 },
        "duration": 0.02,
        "fluid": { "density": 1000.0, "tau": 0.65 },
        "collision": { "operator": "trt" },
        "body_force": [2.0, 0.0],
        "body_force_profile": { "type": "sin", "amplitude": 1.0, "period": 0.025, "phase": 0.3 },
        "boundaries": {
            "west": { "type": "wall" }, "east": { "type": "wall" },
            "south": { "type": "wall" }, "north": { "type": "wall" }
        },
        "particles": [
            { "center": [0.018, 0.00402], "radius": 4.0e-3, "density": 2500.0, "velocity": [0.01, -0.01], "angular_velocity": 10.0 },
            { "center": [0.0185, 0.01204], "radius": 4.0e-3, "density": 2500.0, "velocity": [0.0, -0.01] }
        ],
        "dem": {
            "dt": 1.0e-5, "normal_stiffness": 2.5e6, "tangential_stiffness": 1.0e6,
            "normal_damping": 1.0, "friction": 0.3
        },
        "coupling": { "method": method },
        "gravity": [0.0, -9.8],
        "velocity_scale": 0.06,
        "length_scale": 0.008,
        "output": { "every": 0.001, "vtk": true, "checkpoint_every": 0.01 }
    })
}

/// An f32 channel whose inlet follows a sine in time: 300 steps, checkpoints every 100.
fn channel_scene() -> serde_json::Value {
    serde_json::json!({
        "name": "checkpoint-channel-f32",
        "lattice": { "nodes": [30, 16], "dx": 1.0e-3, "dt": 1.0e-4 },
        "duration": 0.03,
        "precision": "f32",
        "fluid": { "density": 1000.0, "tau": 0.7 },
        "collision": { "operator": "bgk" },
        "boundaries": {
            "west": { "type": "velocity", "peak": 0.04,
                      "profile": { "type": "sin", "amplitude": 0.5, "period": 0.02, "mean": 0.5 } },
            "east": { "type": "outflow", "density": 1000.0 },
            "south": { "type": "wall" }, "north": { "type": "wall" }
        },
        "output": { "every": 0.001, "probes": [[0.015, 0.008]], "checkpoint_every": 0.01 }
    })
}

/// A steel disc (8000 kg/m³) thrown down at 0.2 m/s, half a spacing below the station of a
/// closed box that follows it (`moving_window`): it sinks at ≈ 0.15 m/s, so the box moves a row
/// about every 65 steps, before the checkpoint at step 100 of 200 and after it; PSM or momentum
/// exchange (whose record of the last step's disc nodes moves with the box).
fn window_scene(method: &str) -> serde_json::Value {
    serde_json::json!({
        "name": format!("checkpoint-window-{method}"),
        "lattice": { "nodes": [24, 40], "dx": 1.0e-3, "dt": 1.0e-4 },
        "duration": 0.02,
        "fluid": { "density": 1000.0, "tau": 0.65 },
        "collision": { "operator": "trt" },
        "boundaries": {
            "west": { "type": "wall" }, "east": { "type": "wall" },
            "south": { "type": "wall" }, "north": { "type": "wall" }
        },
        "particles": [ { "center": [0.0121, 0.0145], "radius": 4.0e-3, "density": 8000.0, "velocity": [0.0, -0.2] } ],
        "dem": { "dt": 1.0e-5, "normal_stiffness": 2.5e6 },
        "coupling": { "method": method },
        "gravity": [0.0, -9.8],
        "velocity_scale": 0.2,
        "length_scale": 0.008,
        "moving_window": { "particle": 0, "station": 0.015 },
        "output": { "every": 0.001, "vtk": true, "checkpoint_every": 0.01 }
    })
}

fn run(scene: &Path, out: &Path) -> Output {
    lbdem().arg("run").arg(scene).arg("--out").arg(out).output().unwrap()
}

fn resume(dir: &Path, scene: Option<&Path>) -> Output {
    let mut c = lbdem();
    c.arg("run");
    if let Some(s) = scene {
        c.arg(s);
    }
    c.arg("--resume").arg(dir).output().unwrap()
}

/// run.json without what measures the process rather than the run: the wall-clock fields and
/// the buffers' measured capacities (a resumed process never grew its contact and PSM lists
/// through the first half; the estimate `derived.memory` is compared).
fn run_json(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    for k in ["wall_seconds", "mlups", "memory_measured"] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

/// Runs `scene` straight through in `dir/straight`, then resumes a copy of its halfway
/// checkpoint (and scene copy) in `dir/resumed`: every output must be identical.
fn straight_and_resumed(name: &str, scene: serde_json::Value, final_fields: bool) -> PathBuf {
    let dir = temp(name);
    straight_and_resumed_in(&dir, scene, final_fields, || ());
    dir
}

/// As [`straight_and_resumed`] in an existing `dir`, calling `before_resume` between the two.
fn straight_and_resumed_in(dir: &Path, scene: serde_json::Value, final_fields: bool, before_resume: impl FnOnce()) {
    let file = dir.join("scene.json");
    std::fs::write(&file, scene.to_string()).unwrap();
    let straight = dir.join("straight");
    let o = run(&file, &straight);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // A second process continues from what the first left halfway: the checkpoint of the
    // last multiple of checkpoint_every before the end, and the scene copy.
    let resumed = dir.join("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    for f in ["checkpoint.bin", "scene.json"] {
        std::fs::copy(straight.join(f), resumed.join(f)).unwrap();
    }
    before_resume();
    let o = resume(&resumed, None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("resuming at step"), "{err}");
    let a = std::fs::read_to_string(straight.join("series.csv")).unwrap();
    let b = std::fs::read_to_string(resumed.join("series.csv")).unwrap();
    assert!(a.lines().count() > 10, "{a}");
    assert_eq!(a, b, "series.csv of the resumed run differs");
    assert_eq!(run_json(&straight), run_json(&resumed));
    if final_fields {
        let (a, b) =
            (std::fs::read(straight.join("fields.vti")).unwrap(), std::fs::read(resumed.join("fields.vti")).unwrap());
        assert!(a == b, "the final fields (raw f64) of the resumed run differ");
    }
}

#[test]
fn discs_with_springs_resume_bitwise_with_psm() {
    let dir = straight_and_resumed("psm", discs_scene("psm"), true);
    // The checkpoint (t = 10 ms, the eleventh row) really held springs: the lower disc
    // overlaps the floor and the upper overlaps the lower (a check on the scene, not on the
    // restart).
    let csv = std::fs::read_to_string(dir.join("straight/series.csv")).unwrap();
    let row: Vec<f64> = csv.lines().nth(11).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((row[0] - 0.01).abs() < 1e-12, "{row:?}");
    let (x0, y0, x1, y1) = (row[3], row[4], row[10], row[11]);
    let radius = 4.0e-3;
    assert!(y0 < radius, "the lower disc should touch the floor at the checkpoint: y = {y0}");
    assert!(((x1 - x0).hypot(y1 - y0)) < 2.0 * radius, "the discs should touch at the checkpoint");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn discs_with_springs_resume_bitwise_with_momentum_exchange() {
    // Momentum exchange refuses a fluid body force, so this run has gravity alone.
    let mut scene = discs_scene("momentum_exchange");
    let map = scene.as_object_mut().unwrap();
    map.remove("body_force");
    map.remove("body_force_profile");
    let dir = straight_and_resumed("me", scene, true);
    let _ = std::fs::remove_dir_all(dir);
}

/// The window's travel at the checkpoint (t = 10 ms) and at the end, from the straight run's
/// series.
fn travel_at_checkpoint_and_end(dir: &Path) -> (f64, f64) {
    let csv = std::fs::read_to_string(dir.join("straight/series.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "window_travel_m").expect("a window_travel_m column");
    let travel = |line: &str| -> f64 { line.split(',').nth(col).unwrap().parse().unwrap() };
    let at = csv.lines().skip(1).find(|l| (l.split(',').next().unwrap().parse::<f64>().unwrap() - 0.01).abs() < 1e-12);
    (travel(at.expect("a row at the checkpoint")), travel(csv.lines().last().unwrap()))
}

#[test]
fn a_moving_window_resumes_bitwise_with_its_travel() {
    for method in ["psm", "momentum_exchange"] {
        let dir = straight_and_resumed(&format!("window-{method}"), window_scene(method), true);
        // The window moved before the checkpoint and after it (a check on the scene).
        let (at, end) = travel_at_checkpoint_and_end(&dir);
        assert!(at >= 1.0e-3 && end > at, "{method}: travel {at:e} m at the checkpoint, {end:e} m at the end");
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn an_f32_channel_with_an_inlet_profile_resumes_bitwise() {
    let dir = straight_and_resumed("f32", channel_scene(), true);
    let _ = std::fs::remove_dir_all(dir);
}

/// A decaying Taylor–Green vortex in f32 on a periodic square: stored zero-centred (f_i − w_i),
/// 200 steps, checkpoints every 100. At u ≈ 5e-7 (lattice) the rest populations' f_i − w_i are
/// ≈ 1e-13, whose low bits f_i in f64 would drop (the format before version 3).
fn vortex_scene() -> serde_json::Value {
    serde_json::json!({
        "name": "checkpoint-vortex-f32",
        "lattice": { "nodes": [24, 24], "dx": 1.0e-3, "dt": 1.0e-4 },
        "duration": 0.02,
        "precision": "f32",
        "fluid": { "density": 1000.0, "tau": 0.6 },
        "collision": { "operator": "trt" },
        "initial_field": { "type": "taylor_green", "amplitude": 5.0e-6 },
        "boundaries": {
            "west": { "type": "periodic" }, "east": { "type": "periodic" },
            "south": { "type": "periodic" }, "north": { "type": "periodic" }
        },
        "output": { "every": 0.001, "probes": [[0.006, 0.006]], "checkpoint_every": 0.01 }
    })
}

#[test]
fn a_zero_centred_f32_vortex_resumes_bitwise() {
    let dir = temp("vortex-f32");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scene.json");
    std::fs::write(&file, vortex_scene().to_string()).unwrap();
    let o = lbdem().arg("check").arg(&file).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.lines().any(|l| l.contains("storage") && l.contains("zero-centred")), "{text}");
    straight_and_resumed_in(&dir, vortex_scene(), true, || ());
    let _ = std::fs::remove_dir_all(dir);
}

/// A version-2 checkpoint (before the storage flag; it held f_i) still resumes, as plain
/// populations: the f32 channel's file with the flag taken out resumes to the same outputs.
#[test]
fn a_version_2_checkpoint_resumes_as_plain_populations() {
    let dir = temp("version-2");
    let mut v2_written = false;
    straight_and_resumed_in(&dir, channel_scene(), true, || {
        let path = dir.join("resumed").join("checkpoint.bin");
        let bytes = std::fs::read(&path).unwrap();
        // Header: magic (8), version (4), scene hash (8), body length (8); the body opens with
        // the fluid's steps (8) and precision (1), then (version 3) the flag.
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 3);
        assert_eq!(bytes[28 + 9], 0, "the f32 channel (an inlet) is stored plain");
        let len = u64::from_le_bytes(bytes[20..28].try_into().unwrap()) as usize;
        let mut body = bytes[28..28 + len].to_vec();
        body.remove(9);
        let mut old = bytes[..28].to_vec();
        old[8..12].copy_from_slice(&2u32.to_le_bytes());
        old[20..28].copy_from_slice(&(body.len() as u64).to_le_bytes());
        old.extend_from_slice(&body);
        old.extend_from_slice(&validation::checkpoint::fnv1a(&body).to_le_bytes());
        std::fs::write(&path, old).unwrap();
        v2_written = true;
    });
    assert!(v2_written);
    let _ = std::fs::remove_dir_all(dir);
}

/// A channel with an interpolated cylinder under selective frequency damping (applied every
/// 2 steps, so the checkpoint falls between applications) and a stop rule that cannot end
/// the run early (`min_time` = duration): the filtered populations, the drag history and the filter's counter must
/// survive the restart.
fn steady_cylinder_scene() -> serde_json::Value {
    serde_json::json!({
        "name": "checkpoint-steady-cylinder",
        "lattice": { "nodes": [44, 17], "dx": 1.0e-3, "dt": 1.0e-4 },
        "duration": 0.03,
        "fluid": { "density": 1000.0, "tau": 0.6 },
        "collision": { "operator": "trt" },
        "boundaries": {
            "west": { "type": "velocity", "peak": 0.05 },
            "east": { "type": "outflow", "density": 1000.0 },
            "south": { "type": "wall" }, "north": { "type": "wall" }
        },
        "obstacles": [ { "shape": "circle", "center": [0.01, 0.0085], "radius": 0.0025,
                         "treatment": "interpolated_quadratic" } ],
        "steady": { "apply_every": 2, "tol": 1.0e-30, "check_every": 0.001, "min_time": 0.03 },
        "velocity_scale": 0.033,
        "length_scale": 0.005,
        "output": { "every": 0.001, "checkpoint_every": 0.015 }
    })
}

#[test]
fn a_steady_filter_resumes_bitwise() {
    let dir = straight_and_resumed("steady", steady_cylinder_scene(), true);
    let _ = std::fs::remove_dir_all(dir);
}

/// A run that starts from another run's saved state (`initial_state.from_run`) resumes from
/// its checkpoint without that state: the checkpoint replaces the fluid, so the saved state is
/// not read again, and the resumed run matches the straight one bitwise although the run it
/// names is deleted before the resume.
#[test]
fn a_run_started_from_a_saved_state_resumes_without_it() {
    let dir = temp("from-run");
    let mut coarse = channel_scene();
    coarse["precision"] = serde_json::json!("f64");
    coarse["duration"] = serde_json::json!(0.01);
    coarse["output"] = serde_json::json!({ "every": 0.005, "state": true });
    std::fs::write(dir.join("coarse.json"), coarse.to_string()).unwrap();
    let o = run(&dir.join("coarse.json"), &dir.join("coarse"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut scene = channel_scene();
    scene["precision"] = serde_json::json!("f64");
    scene["initial_state"] = serde_json::json!({ "from_run": "coarse" });
    let coarse_dir = dir.join("coarse");
    straight_and_resumed_in(&dir, scene, true, || std::fs::remove_dir_all(&coarse_dir).unwrap());
    assert!(!dir.join("coarse").exists() && !dir.join("resumed/coarse").exists());
    let _ = std::fs::remove_dir_all(dir);
}

fn refused(dir: &Path, scene: Option<&Path>, needle: &str) {
    let o = resume(dir, scene);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn bad_checkpoints_are_refused_with_exit_2_naming_the_problem() {
    let dir = temp("refusals");
    let file = dir.join("scene.json");
    std::fs::write(&file, channel_scene().to_string()).unwrap();
    let good = dir.join("good");
    assert_eq!(run(&file, &good).status.code(), Some(0));
    let bytes = std::fs::read(good.join("checkpoint.bin")).unwrap();
    let case = |name: &str, bytes: &[u8]| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(good.join("scene.json"), d.join("scene.json")).unwrap();
        std::fs::write(d.join("checkpoint.bin"), bytes).unwrap();
        d
    };
    refused(&case("truncated", &bytes[..bytes.len() / 2]), None, "is truncated");
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    refused(&case("corrupt", &flipped), None, "is corrupt");
    let mut version = bytes.clone();
    version[8..12].copy_from_slice(&99u32.to_le_bytes());
    refused(&case("version", &version), None, "format version 99");
    // A checkpoint of the format before the moving window's travel (version 1).
    version[8..12].copy_from_slice(&1u32.to_le_bytes());
    refused(&case("version-1", &version), None, "format version 1; this lbdem reads versions 2 to 3");
    refused(&case("not-a-checkpoint", b"{\"hello\": 1}"), None, "is not an lbdem checkpoint");
    let mut other = channel_scene();
    other["fluid"]["tau"] = serde_json::json!(0.72);
    let other_file = dir.join("other.json");
    std::fs::write(&other_file, other.to_string()).unwrap();
    refused(&case("other-scene", &bytes), Some(&other_file), "another scene");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::copy(good.join("scene.json"), empty.join("scene.json")).unwrap();
    refused(&empty, None, "cannot read the checkpoint");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_non_positive_checkpoint_interval_is_refused() {
    let dir = temp("interval");
    let mut s = channel_scene();
    s["output"]["checkpoint_every"] = serde_json::json!(0.0);
    let file = dir.join("scene.json");
    std::fs::write(&file, s.to_string()).unwrap();
    let o = run(&file, &dir.join("out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("output.checkpoint_every"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
