//! `lbdem bench --compare lbmpy` without Python: reading `run.py`'s JSON and building the
//! side-by-side rows. (The venv itself is never needed by `cargo test`.)

use validation::bench::competitor::{comparison_rows, lbmpy_dir, parse_lbmpy, CompetitorReport};
use validation::bench::{Ceiling, Run};

/// What `run.py` prints, trimmed: two variants of one configuration, one of another, a failed
/// compile, and fields this side does not read.
const RUN_PY: &str = r#"{
 "runs": [
  {"n": 1024, "precision": "f64", "threads": 1, "variant": "scalar", "instruction_set": null,
   "mlups_median": 50.0, "mlups_min": 48.0, "mlups_max": 51.0, "rounds": [48.0, 50.0, 51.0],
   "cpu_share": 0.99, "mass_error": 0.0},
  {"n": 1024, "precision": "f64", "threads": 1, "variant": "vectorized-nt", "instruction_set": "avx",
   "mlups_median": 80.0, "mlups_min": 70.0, "mlups_max": 90.0, "rounds": [70.0, 80.0, 90.0],
   "cpu_share": 0.97, "mass_error": 0.0},
  {"n": 256, "precision": "f32", "threads": 2, "variant": "vectorized", "instruction_set": "avx",
   "mlups_median": 300.0, "rounds": [300.0], "cpu_share": 0.5}
 ],
 "best": {
  "1024/f64/1t": {"n": 1024, "precision": "f64", "threads": 1, "variant": "vectorized-nt",
                  "mlups_median": 80.0, "rounds": [70.0, 80.0, 90.0]}
 },
 "errors": [{"stage": "compile", "precision": "f32", "threads": 1, "variant": "vectorized-split",
             "error": "CompilationError: something\ntraceback"}],
 "lbmpy_version": "1.3.7",
 "pystencils_version": "1.3.7",
 "cpu": "AMD EPYC",
 "python": "3.11.7",
 "instruction_set": "avx",
 "settings": {"tau": 0.8, "streaming_pattern": "pull"}
}"#;

fn lbdem_run(precision: &str, threads: usize, n: usize, mlups: f64, cpu_share: f64) -> Run {
    Run {
        operator: "bgk".into(),
        precision: precision.into(),
        threads,
        nx: n,
        ny: n,
        mlups,
        mlups_min: mlups,
        mlups_max: mlups,
        samples: 3,
        cpu_share,
        bytes_per_update: if precision == "f32" { 72.0 } else { 144.0 },
        fraction_of_ceiling: f64::NAN,
        role: "memory-bound".into(),
        isa: "avx2".into(),
        stores: "streaming".into(),
        prefetch_lines: 8,
    }
}

fn ceiling(threads: usize, gbs: f64) -> Ceiling {
    Ceiling {
        threads,
        bandwidth_gbs: gbs,
        basis: "copy_nt".into(),
        mlups_f64: gbs * 1e3 / 144.0,
        mlups_f32: gbs * 1e3 / 72.0,
    }
}

fn parsed() -> CompetitorReport {
    parse_lbmpy(RUN_PY).expect("run.py's JSON parses")
}

#[test]
fn parses_run_py_output() {
    let c = parsed();
    assert_eq!(c.name, "lbmpy");
    assert_eq!(c.lbmpy_version.as_deref(), Some("1.3.7"));
    assert_eq!(c.pystencils_version.as_deref(), Some("1.3.7"));
    assert_eq!(c.instruction_set.as_deref(), Some("avx"));
    assert_eq!(c.runs.len(), 3);
    assert_eq!(c.runs[1].rounds, vec![70.0, 80.0, 90.0]);
    assert_eq!(c.runs[2].mlups_min, None);
    assert_eq!(c.best["1024/f64/1t"].variant, "vectorized-nt");
    assert_eq!(c.variants(), vec!["scalar", "vectorized-nt", "vectorized"]);
    assert_eq!(c.error_lines(), vec!["compile (f32, 1, vectorized-split): CompilationError: something"]);
    // The fastest variant by median, whatever the order.
    assert_eq!(c.best_run(1024, "f64", 1).map(|r| r.variant.as_str()), Some("vectorized-nt"));
    assert!(c.best_run(1024, "f32", 1).is_none());
}

#[test]
fn unreadable_output_is_an_error_not_a_panic() {
    assert!(parse_lbmpy("").is_err());
    assert!(parse_lbmpy("Traceback (most recent call last):").is_err());
    // A minimal object (an import failure) reads, with no runs.
    let c = parse_lbmpy(r#"{"runs": [], "best": {}, "errors": [{"stage": "import", "error": "x"}]}"#).unwrap();
    assert!(c.runs.is_empty() && c.lbmpy_version.is_none());
}

#[test]
fn rows_put_both_sides_against_the_same_ceiling() {
    let c = parsed();
    let runs = vec![
        lbdem_run("f64", 1, 1024, 100.0, 1.0),
        lbdem_run("f64", 2, 1024, 150.0, 0.9),
        lbdem_run("f32", 2, 256, 450.0, 0.8),
        // Not BGK: never compared.
        Run { operator: "trt".into(), ..lbdem_run("f64", 1, 1024, 1.0, 1.0) },
    ];
    let ceilings = vec![ceiling(1, 14.4), ceiling(2, 28.8)];
    let rows = comparison_rows(&runs, &ceilings, &c, &[(256, "cache-resident"), (1024, "memory-bound")]);
    // 256² f32 2 threads; 1024² f64 1 and 2 threads. Nothing measured on either side is left out.
    assert_eq!(rows.len(), 3, "{rows:#?}");

    let f32_256 = &rows[0];
    assert_eq!((f32_256.n, f32_256.precision.as_str(), f32_256.threads), (256, "f32", 2));
    assert_eq!(f32_256.role, "cache-resident");
    assert!((f32_256.ceiling_mlups - 400.0).abs() < 1e-9);
    assert!((f32_256.ratio - 1.5).abs() < 1e-12);
    assert!((f32_256.lbmpy_fraction_of_ceiling - 0.75).abs() < 1e-12);
    assert_eq!(f32_256.lbmpy_cpu_share, 0.5);

    let one = &rows[1];
    assert_eq!((one.n, one.precision.as_str(), one.threads), (1024, "f64", 1));
    assert!((one.ceiling_mlups - 100.0).abs() < 1e-9);
    assert_eq!(one.lbmpy_variant.as_deref(), Some("vectorized-nt"));
    assert_eq!(one.lbmpy_mlups, 80.0);
    assert!((one.ratio - 1.25).abs() < 1e-12);
    assert!((one.lbdem_fraction_of_ceiling - 1.0).abs() < 1e-12);
    assert!((one.lbmpy_fraction_of_ceiling - 0.8).abs() < 1e-12);
    assert_eq!(one.lbmpy_cpu_share, 0.97);

    // lbmpy did not run f64 on 2 threads: its side is empty, lbdem's stays.
    let two = &rows[2];
    assert_eq!((two.n, two.threads), (1024, 2));
    assert!(two.lbmpy_variant.is_none() && two.lbmpy_mlups.is_nan() && two.ratio.is_nan());
    assert!((two.lbdem_fraction_of_ceiling - 0.75).abs() < 1e-12);

    // The rows serialise into performance.json (NaN as null).
    let json = serde_json::to_string(&rows).unwrap();
    assert!(json.contains("\"lbmpy_variant\":null") && json.contains("\"ratio\":null"), "{json}");
}

#[test]
fn run_py_is_found_from_the_crate() {
    let dir = lbmpy_dir();
    for f in ["run.py", "setup.sh", "requirements.txt"] {
        assert!(dir.join(f).is_file(), "{} is missing", dir.join(f).display());
    }
}
