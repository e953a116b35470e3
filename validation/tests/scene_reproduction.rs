//! A case's saved scene run by `lbdem run` repeats the case's run: the DKT pair (two discs
//! drafting, PSM), shortened to 30 ms, saved as the case saves it, run once by the case's own
//! function and once by the command line; every disc position and velocity the case recorded
//! equals `series.csv`'s value at every printed digit (10 significant digits).

use std::process::Command;
use validation::cases::dkt::{dkt_scene, pair_centres, run_scene_pair, OFFSET, SEPARATION};
use validation::cases::support::{file_stem, save_scene_as};

#[test]
fn lbdem_run_of_a_saved_dkt_scene_repeats_the_case_run() {
    let dir = std::env::temp_dir().join(format!("lbdem-reproduction-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = dkt_scene(&pair_centres(SEPARATION, OFFSET), 0.03, 1);
    save_scene_as(&dir, "dkt-pair", &scene).unwrap();
    let saved = dir.join("scenes").join(format!("{}.json", file_stem("dkt-pair")));
    let case = run_scene_pair(scene.clone(), &|_, _| {}).unwrap();
    let out = dir.join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_lbdem")).arg("run").arg(&saved).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut compared = 0;
    for line in csv.lines().skip(1) {
        let row: Vec<&str> = line.split(',').collect();
        let t: f64 = row[0].parse().unwrap();
        // The case records every 1 ms, the scene's output every 5 ms: the rows at shared times.
        let Some(j) = case.t.iter().position(|&s| (s - t).abs() < 1e-9) else { continue };
        for k in 0..2 {
            for (name, value) in [
                ("x_m", case.pos[k][j][0]),
                ("y_m", case.pos[k][j][1]),
                ("vx_m_s", case.vel[k][j][0]),
                ("vy_m_s", case.vel[k][j][1]),
            ] {
                let c = col(&format!("disc{k}_{name}"));
                assert_eq!(row[c], format!("{value:.9e}"), "disc {k} {name} at t = {t} s");
                compared += 1;
            }
        }
    }
    assert!(compared >= 24, "only {compared} values compared");
    let _ = std::fs::remove_dir_all(dir);
}
