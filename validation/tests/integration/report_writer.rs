//! The report writer: result files round-trip, summaries merge, charts render with the embedded
//! font, the README lists every case on disk, and atomic writes leave no temporary files.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};
use validation::report::{
    default_case_chart, load_cases, read_case, read_summary, write_atomic, write_case, write_readme, write_section,
    write_summary, HeatCell, HeatMap, Line, LineChart, LineStyle,
};
use validation::results::{CaseResult, Check, Series};

/// A fresh, empty directory under the system temp dir, removed on drop unless the environment
/// sets `LBDEM_KEEP_TEST_OUTPUT` (to look at the charts).
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let nanos = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos();
        let dir = std::env::temp_dir().join(format!("lbdem-report-{tag}-{}-{nanos}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var_os("LBDEM_KEEP_TEST_OUTPUT").is_some() {
            eprintln!("kept {}", self.0.display());
            return;
        }
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn sample(case: &str) -> CaseResult {
    let mut decay = Series::new("t [s]", "kinetic energy [J]");
    for i in 0..50 {
        let t = 0.01 * f64::from(i);
        decay.push(t, (-3.0 * t).exp());
    }
    let mut series = BTreeMap::new();
    series.insert("energy".to_string(), decay);
    let mut r = CaseResult {
        case: case.to_string(),
        passed: false,
        wall_seconds: 1.25,
        mlups: 42.5,
        provenance: None,
        error: None,
        config: serde_json::json!({"nx": 64, "tau": 0.8, "collision": "trt"}),
        checks: vec![
            Check::rel_err("decay rate", 2.997, 3.0, 1e-2, "analytical, Taylor–Green"),
            Check::at_most("mass drift", 1e-13, 1e-10, "conservation"),
        ],
        series,
    };
    r.finalize();
    r
}

fn assert_close(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs()), "{x} vs {y}");
    }
}

fn is_png(path: &Path) -> bool {
    let bytes = fs::read(path).unwrap();
    bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 5_000
}

fn visible_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn case_result_round_trips() {
    let tmp = TempDir::new("roundtrip");
    let r = sample("taylor_green");
    assert!(r.passed);
    let path = write_case(tmp.path(), &r).unwrap();
    assert_eq!(path, tmp.path().join("taylor_green").join("result.json"));
    let back = read_case(&path).unwrap();
    assert_eq!(back.case, r.case);
    assert_eq!(back.passed, r.passed);
    assert_eq!(back.checks.len(), 2);
    assert_eq!(back.checks[0].name, "decay rate");
    assert_eq!(back.checks[0].reference, Some(3.0));
    assert_eq!(back.checks[1].reference, None);
    // serde_json without its `float_roundtrip` feature may parse a float one ulp off
    // (0.41000000000000003 comes back as 0.41), so compare to within a few ulps.
    assert_close(&back.series["energy"].x, &r.series["energy"].x);
    assert_close(&back.series["energy"].y, &r.series["energy"].y);
    assert_eq!(back.checks[0].value, r.checks[0].value);
    assert_eq!(back.checks[1].limit, r.checks[1].limit);
    assert_eq!(back.config, r.config);
    assert_eq!(back.wall_seconds, r.wall_seconds);
    assert_eq!(back.mlups, r.mlups);

    // The file follows the documented contract.
    let raw: serde_json::Value = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(raw["checks"][0]["comparator"], "abs_rel_err<=");
    assert_eq!(raw["checks"][1]["reference"], serde_json::Value::Null);
    assert_eq!(raw["series"]["energy"]["x_label"], "t [s]");

    assert_eq!(load_cases(tmp.path()).unwrap().len(), 1);
    // A bad case name is refused rather than escaping the directory.
    assert!(write_case(tmp.path(), &sample("../evil")).is_err());
}

#[test]
fn charts_render_with_log_axes() {
    let tmp = TempDir::new("chart");
    let dx: Vec<f64> = (0..6).map(|k| 0.2 / 2f64.powi(k)).collect();
    let err: Vec<f64> = dx.iter().map(|h| 0.3 * h * h).collect();
    let first: Vec<f64> = dx.iter().map(|h| 0.05 * h).collect();
    let path = tmp.path().join("convergence.png");
    LineChart::new("Convergence", "Δx", "L2 error")
        .log_log()
        .points("TRT", &dx, &err)
        .line("first order", &dx, &first)
        .push(
            Line::new("with a gap", &[0.01, 0.02, f64::NAN, 0.1], &[1e-5, -1.0, 1e-4, 1e-3], LineStyle::LinesAndPoints)
                .dashed(),
        )
        .hline(1e-3, "tolerance")
        .vline(0.05, "default Δx")
        .band(1e-5, 1e-4, "acceptance")
        .render_png(&path)
        .unwrap();
    assert!(is_png(&path));

    let lin = tmp.path().join("sub").join("linear.png");
    LineChart::new("Linear", "t", "u").lines_points("u", &[0.0, 1.0, 2.0], &[0.1, 0.3, 0.2]).render_png(&lin).unwrap();
    assert!(is_png(&lin));
    assert_eq!(visible_files(tmp.path()), vec!["convergence.png", "sub"]);

    let svg = tmp.path().join("convergence.svg");
    LineChart::new("SVG", "x", "y").line("y", &[1.0, 10.0, 100.0], &[1.0, 2.0, 3.0]).log_x().render_svg(&svg).unwrap();
    assert!(fs::read_to_string(&svg).unwrap().contains("<svg"));

    let chart = default_case_chart(&sample("c")).expect("a series gives a chart");
    assert_eq!(chart.lines.len(), 1);
    assert_eq!(chart.x_label, "t [s]");
    let dflt = tmp.path().join("default.png");
    chart.render_png(&dflt).unwrap();
    assert!(is_png(&dflt));
}

#[test]
fn heat_map_renders() {
    let tmp = TempDir::new("heat");
    let tau = [0.501, 0.51, 0.6, 1.0, 2.0];
    let ma = [0.01, 0.05, 0.1, 0.2];
    let mut map = HeatMap::new("Stability", "τ", "Ma", &tau, &ma).log_x().log_values().value_label("error");
    for (j, &m) in ma.iter().enumerate() {
        for (i, &t) in tau.iter().enumerate() {
            let cell = if m > 0.15 && t < 0.6 {
                HeatCell::Category("diverged".into())
            } else if i == 4 && j == 0 {
                HeatCell::Empty
            } else {
                HeatCell::Value(m * m / (t - 0.5))
            };
            map.set(i, j, cell);
        }
    }
    let path = tmp.path().join("stability.png");
    map.category_color("diverged", (214, 39, 40)).render_png(&path).unwrap();
    assert!(is_png(&path));
}

#[test]
fn summary_merges_with_earlier_runs() {
    let tmp = TempDir::new("summary");
    let a = sample("alpha");
    write_case(tmp.path(), &a).unwrap();
    let s = write_summary(tmp.path(), std::slice::from_ref(&a), None).unwrap();
    assert_eq!(s.cases.len(), 1);

    // A later run of only "beta", which fails.
    let mut b = sample("beta");
    b.checks.push(Check::at_least("speed", 1.0, 2.0, "target"));
    b.finalize();
    assert!(!b.passed);
    write_case(tmp.path(), &b).unwrap();
    let s = write_summary(tmp.path(), std::slice::from_ref(&b), None).unwrap();
    let names: Vec<&str> = s.cases.iter().map(|c| c.case.as_str()).collect();
    assert_eq!(names, ["alpha", "beta"]);
    assert!(!s.passed);

    let on_disk = read_summary(tmp.path()).unwrap().unwrap();
    assert_eq!(on_disk.cases.len(), 2);
    assert!(on_disk.cases[0].passed && !on_disk.cases[1].passed);

    // A case only in the old summary (its directory gone) keeps its entry too.
    fs::remove_dir_all(tmp.path().join("alpha")).unwrap();
    let s = write_summary(tmp.path(), &[], None).unwrap();
    assert_eq!(s.cases.len(), 2);
}

#[test]
fn readme_lists_cases_checks_images_and_sections() {
    let tmp = TempDir::new("readme");
    // An earlier run left "older" on disk.
    let older = sample("older");
    write_case(tmp.path(), &older).unwrap();

    let mut r = sample("taylor_green");
    // Two checks against one reference with different reasons for their tolerances.
    for (tol, why) in [(0.05, "5 % at the paper's resolution"), (0.02, "2 % at twice the resolution")] {
        r.checks.push(Check::rel_err("velocity", 1.0, 1.01, tol, format!("FEM (error bar 1e-5); {why}")));
    }
    write_case(tmp.path(), &r).unwrap();
    LineChart::new("energy", "t", "E")
        .line("E", &r.series["energy"].x, &r.series["energy"].y)
        .render_png(&tmp.path().join("taylor_green").join("energy.png"))
        .unwrap();
    write_section(tmp.path(), "20-bench", "Benchmark", "MLUPS table here").unwrap();
    write_section(tmp.path(), "10-study", "Study", "a study").unwrap();
    write_section(tmp.path(), "taylor_green", "Vortex details", "the case's own section").unwrap();
    let long = format!("First paragraph of a long section.\n\n{}", "a row of a long table\n".repeat(400));
    write_section(tmp.path(), "30-long", "Long", &long).unwrap();

    write_readme(tmp.path(), std::slice::from_ref(&r), &[("Notes".to_string(), "Extra body.".to_string())]).unwrap();
    let md = fs::read_to_string(tmp.path().join("README.md")).unwrap();
    assert!(md.contains("| [taylor_green](#taylor_green) | ✅ pass |"), "{md}");
    assert!(md.contains("| [older](#older) |"), "{md}");
    assert!(md.contains("## taylor_green"));
    assert!(md.contains("| decay rate |"));
    assert!(md.contains("| mass drift |"));
    assert!(md.contains("\\|rel err\\| ≤ 0.01"), "{md}");
    assert!(md.contains("| — |"), "missing reference shown as a dash: {md}");
    assert!(md.contains("![energy](taylor_green/energy.png)"));
    // The configuration stays in result.json, linked, not pasted into the README.
    assert!(!md.contains(r#""collision":"trt""#), "{md}");
    assert!(md.contains("(taylor_green/result.json)"), "{md}");
    assert!(md.contains("**Overall: PASS**"));
    assert!(md.contains("UTC"));
    let notes = md.find("## Notes").unwrap();
    let study = md.find("## Study").unwrap();
    let bench = md.find("## Benchmark").unwrap();
    assert!(notes < study && study < bench, "sections in order");
    // A case's own section sits under the case, one heading level down.
    let own = md.find("### Vortex details").expect("case section nested under its case");
    assert!(md.find("## taylor_green").unwrap() < own && own < notes, "{md}");
    // A long section keeps its heading and first paragraph; the rest is a page of its own.
    assert!(
        md.contains("## Long\n\nFirst paragraph of a long section.\n\nThe whole section: [30-long.md](30-long.md).")
    );
    assert!(!md.contains("a row of a long table"));
    let page = fs::read_to_string(tmp.path().join("30-long.md")).unwrap();
    assert_eq!(page.matches("a row of a long table").count(), 400);
    // Each source once, as a numbered note under its table.
    assert!(md.contains("| [1] |"), "{md}");
    assert!(md.contains("\n[1] "), "{md}");
    // A reference shared by checks is cited once; each check names its tolerance's reason.
    assert!(md.contains("| [3] (a) |") && md.contains("| [3] (b) |"), "{md}");
    assert_eq!(md.matches("[3] FEM (error bar 1e-5)  \n").count(), 1, "{md}");
    assert!(md.contains("(a) 5 % at the paper's resolution  \n(b) 2 % at twice the resolution"), "{md}");
    assert_eq!(
        visible_files(&tmp.path().join("sections")),
        vec!["10-study.md", "20-bench.md", "30-long.md", "taylor_green.md"]
    );
}

#[test]
fn write_atomic_leaves_no_temporary_files() {
    let tmp = TempDir::new("atomic");
    let path = tmp.path().join("nested").join("deeper").join("file.txt");
    for i in 0..5 {
        write_atomic(&path, format!("version {i}").as_bytes()).unwrap();
    }
    assert_eq!(fs::read_to_string(&path).unwrap(), "version 4");
    assert_eq!(visible_files(path.parent().unwrap()), vec!["file.txt"]);
}

#[test]
fn an_errored_case_does_not_pass_and_says_why() {
    let mut r = validation::results::CaseResult::errored("x", "quick", "diverged: NaN at step 3", 1.0);
    r.finalize();
    assert!(!r.passed);
    assert!(r.checks.is_empty());
    let e = validation::results::SummaryEntry::of(&r);
    assert_eq!(e.error.as_deref(), Some("diverged: NaN at step 3"));
}

#[test]
fn compare_lists_moved_added_and_removed_checks() {
    use validation::results::Check;
    let mut a = sample("c");
    a.checks = vec![Check::at_most("k1", 1.0, 2.0, "s"), Check::at_most("k2", 1.0, 2.0, "s")];
    let mut b = a.clone();
    b.checks = vec![Check::at_most("k1", 1.5, 2.0, "s"), Check::at_most("k3", 1.0, 2.0, "s")];
    let moved = validation::report::compare(&[a.clone()], &[b]);
    let names: Vec<&str> = moved.iter().map(|m| m.check.as_str()).collect();
    assert_eq!(names.len(), 3, "{moved:?}");
    assert!(names.contains(&"k1") && names.contains(&"k2") && names.contains(&"k3"));
    assert!(validation::report::compare(&[a.clone()], &[a]).is_empty());
}
