//! The quick variants of `lbdem study accuracy` and `lbdem study stability`: a handful
//! of points each, run to the end and written (JSON, charts, README section), with the
//! physics each must show.

use std::path::PathBuf;
use validation::cases::Fidelity;
use validation::study::error_model::{self, ModelPoint};
use validation::study::{accuracy, stability, STUDY_DIR};

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("lbdem-study-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn quick_accuracy_study_runs_fits_and_writes_its_report() {
    let study = accuracy::run(Fidelity::Quick, &|_| {});
    assert!(study.points.len() >= 16, "{} points", study.points.len());
    for p in &study.points {
        let m = p.measurement.as_ref().unwrap_or_else(|| panic!("{}: {}", p.label, p.status));
        assert!(m.error.is_finite() && m.error > 0.0 && m.wall_seconds > 0.0 && m.memory_bytes > 0.0 && m.mlups > 0.0);
    }
    // Diffusive scaling converges: the error falls with every refinement, f64 and f32 alike.
    for precision in ["f64", "f32"] {
        let e: Vec<f64> = study
            .points
            .iter()
            .filter(|p| {
                p.case == "taylor-green" && p.config.precision == precision && p.config.scaling.kind() == "diffusive"
            })
            .map(|p| p.measurement.as_ref().map(|m| m.error).unwrap_or(f64::NAN))
            .collect();
        assert!(e.len() >= 4 && e.windows(2).all(|w| w[1] < w[0]), "{precision}: {e:?}");
    }
    // Every family has a fitted model with a sensible order.
    assert!(!study.fits.is_empty());
    for f in &study.fits {
        let m = f.model.unwrap_or_else(|| panic!("{} has no model", f.family));
        assert!(m.p > 0.5 && m.p < 4.0 && m.residual < 0.5, "{}: {m:?}", f.family);
    }
    // One answer per (case with points, target), and 10 % reachable on every such case.
    let mut cases: Vec<&str> = study.points.iter().map(|p| p.case.as_str()).collect();
    cases.sort();
    cases.dedup();
    assert_eq!(study.targets.len(), cases.len() * accuracy::TARGETS.len(), "{cases:?}");
    // The quick settling disc (N ≤ 16 cells per diameter, short runs) does not reach 10 %; its
    // convergence is checked below instead, and the default study answers the 10 % question.
    for case in cases.iter().filter(|c| **c != "settling-disc") {
        let ten = study.targets.iter().find(|t| t.case == *case && t.target == accuracy::TARGETS[0]);
        let errors: Vec<(String, f64)> = study
            .points
            .iter()
            .filter(|p| p.case == *case)
            .map(|p| (p.label.clone(), p.measurement.as_ref().map(|m| m.error).unwrap_or(f64::NAN)))
            .collect();
        assert!(ten.and_then(|t| t.cheapest.as_ref()).is_some(), "{case}: 10 % must be reachable: {errors:?}");
    }
    assert!(!study.pareto.is_empty() && !study.pareto[0].1.is_empty());
    assert!(!study.floor_probe.is_empty());
    assert!(study.not_available.iter().any(|(case, _)| case == "cylinder-2d1"));
    // The settling disc converges towards its FEM terminal velocity under diffusive scaling.
    let disc: Vec<f64> = study
        .points
        .iter()
        .filter(|p| p.case == "settling-disc" && p.config.scaling.kind() == "diffusive")
        .map(|p| p.measurement.as_ref().map(|m| m.error).unwrap_or(f64::NAN))
        .collect();
    assert!(disc.len() == 3 && disc.windows(2).all(|w| w[1] < w[0]) && disc[2] < 0.5 * disc[0], "{disc:?}");

    let out = temp("accuracy");
    accuracy::write(&study, &out).expect("writes");
    for f in ["accuracy.json", "accuracy_taylor-green.png", "accuracy_f32_floor.png"] {
        assert!(out.join(STUDY_DIR).join(f).is_file(), "{f} missing");
    }
    // The full text is its own page; the README section is its first paragraph and a link.
    let page = std::fs::read_to_string(out.join(STUDY_DIR).join("accuracy.md")).expect("page");
    assert!(page.contains("cheapest configuration") && page.contains("a·Δxᵖ + b·Ma²"));
    // Every settling point keeps its signed error, and each family gets an order row.
    let settling = study.points.iter().filter(|p| p.case == "settling-disc").count();
    assert_eq!(study.settling.len(), settling);
    assert!(!study.settling_orders.is_empty() && page.contains("observed order"));
    let section = std::fs::read_to_string(out.join("sections/study-accuracy.md")).expect("section");
    assert!(section.contains("(study/accuracy.md)"), "{section}");
    let _ = std::fs::remove_dir_all(&out);
}

fn stability_energy_limit() -> f64 {
    validation::study::shear_layer::ENERGY_GROWTH_LIMIT
}

#[test]
fn quick_stability_study_maps_every_operator_and_finds_no_unwarned_failure() {
    let study = stability::run(Fidelity::Quick, &|_| {});
    assert_eq!(study.maps.len(), stability::SHEAR_LAYER_OPERATORS.len());
    for m in &study.maps {
        assert_eq!(m.cells.len(), m.u.len());
        // The largest τ of the map is stable at every velocity of the quick grid.
        let last = m.tau_minus_half.len() - 1;
        assert!(m.cells.iter().all(|row| row[last].stable()), "{}: {:?}", m.operator, m.cells);
        for row in &m.cells {
            for c in row {
                assert!(matches!(c.status, "stable" | "diverged" | "energy grew"));
                // Unstable runs record the step at which they diverged or their energy grew.
                assert_eq!(c.stable(), c.step.is_none());
                assert!(
                    m.test != "shear-layer" || !c.stable() || c.max_energy_ratio <= stability_energy_limit(),
                    "{c:?}"
                );
            }
        }
    }
    let high = &study.high_reynolds_grid;
    assert_eq!(
        study.minimum_tau.len(),
        study.maps.iter().map(|m| m.u.len()).sum::<usize>() + high.operators.len() * high.us.len()
    );
    // The Re = 10⁴ double shear layer: every reference run is stable and loses kinetic energy.
    assert_eq!(study.high_reynolds.len(), high.operators.len() * high.us.len());
    for c in &study.high_reynolds {
        let e = &c.reference_history.energy;
        assert!(c.reference_outcome.stable() && e[e.len() - 1] < e[0], "{}: {:?}", c.operator, c.reference_outcome);
    }
    let case = |op: &str| study.high_reynolds.iter().find(|c| c.operator == op && c.u == 0.1).expect("case");
    // The default TRT rates are BGK's below τ = 0.933 (Λ = (τ − ½)²): the same flow.
    let (bgk, trt, kbc) = (case("bgk"), case("trt"), case("kbc"));
    for (a, b) in bgk.history.enstrophy.iter().zip(&trt.history.enstrophy) {
        assert!((a - b).abs() <= 1e-9 * a.abs(), "BGK {a} against TRT {b}");
    }
    // Under-resolved (the layer is N/κ = 0.8 cells thick on 64²), BGK's enstrophy grows, the
    // spurious-vortex signature, and KBC's entropic stabiliser keeps closer to the reference
    // (Karlin, Bösch & Chikatamarla 2014).
    assert!(bgk.history.enstrophy.iter().any(|w| *w > bgk.history.enstrophy[0]), "{:?}", bgk.history.enstrophy);
    assert!(kbc.max_enstrophy_difference < bgk.max_enstrophy_difference, "KBC {kbc:?} against BGK {bgk:?}");
    // BGK's bisected limit lies inside its bracket, and every containment row says why.
    for r in study.minimum_tau.iter().filter(|r| r.operator == "bgk") {
        let (Some(t), Some(lo)) = (r.refined_tau_minus_half, r.unstable_tau_minus_half) else { continue };
        assert!(lo < t, "{r:?}");
    }
    for c in &study.containment {
        assert_eq!(c.contains, c.violations.is_empty() && c.limit_violations.is_empty(), "{c:?}");
    }
    assert!(!study.particles.is_empty());
    for p in &study.particles {
        assert_ne!(p.verdict, "UNWARNED FAILURE", "{}: {} ({})", p.group, p.label, p.status);
    }
    // Above the critical DEM step scene validation warns and says why.
    let unstable = study.particles.iter().find(|p| p.group == "DEM step" && p.parameter > 1.0).expect("case");
    assert!(unstable.warnings.iter().any(|w| w.contains("critical step")), "{:?}", unstable.warnings);

    let out = temp("stability");
    stability::write(&study, &out).expect("writes");
    assert!(out.join(STUDY_DIR).join("stability.json").is_file());
    assert!(out.join(STUDY_DIR).join("stability_shear-layer_bgk.png").is_file());
    assert!(out.join("sections/study-stability.md").is_file());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn error_model_fit_recovers_order_and_mach_coefficient() {
    let pts: Vec<ModelPoint> = [8.0, 16.0, 32.0, 64.0]
        .iter()
        .flat_map(|&n: &f64| {
            [0.03, 0.1, 0.2].map(|ma| ModelPoint { dx: 1.0 / n, mach: ma, error: 0.5 / (n * n) + 0.04 * ma * ma })
        })
        .collect();
    let m = error_model::fit(&pts).expect("fits");
    assert!((m.p - 2.0).abs() < 1e-6 && (m.a - 0.5).abs() < 1e-6 && (m.b - 0.04).abs() < 1e-8, "{m:?}");
}
