//! The accuracy study's files: `study/accuracy.json`, its charts and its report page.

use super::accuracy::*;
use super::error_model::P_RANGE;
use super::StudyError;
use crate::report::{self, format_seconds, format_value, Legend, Line, LineChart, LineStyle};
use std::path::Path;

/// Family colours (matplotlib's tab20, dark then light; they repeat beyond 20 families), none
/// black: black is the Pareto front's.
const COLORS: [(u8, u8, u8); 20] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
    (247, 182, 210),
    (199, 199, 199),
    (219, 219, 141),
    (158, 218, 229),
];

/// Writes `accuracy.json`, one chart per case and the README section into `out`.
pub fn write(study: &AccuracyStudy, out: &Path) -> Result<(), StudyError> {
    let dir = out.join(super::STUDY_DIR);
    report::write_json(&dir.join("accuracy.json"), study)?;
    let mut charts = Vec::new();
    for (case, front) in &study.pareto {
        let mut chart = LineChart::new(
            format!("{case}: error against wall time (Pareto front in black)"),
            "wall time per run (s)",
            "relative error",
        )
        .log_log()
        .legend(Legend::Auto)
        .size(1000, 680);
        let mut fams: Vec<&str> = Vec::new();
        for p in study.points.iter().filter(|p| &p.case == case) {
            if !fams.contains(&p.family.as_str()) {
                fams.push(&p.family);
            }
        }
        for (k, fam) in fams.iter().enumerate() {
            let (x, y): (Vec<f64>, Vec<f64>) = study
                .points
                .iter()
                .filter(|p| &p.case == case && p.family == *fam)
                .map(|p| (p.seconds(), p.error()))
                .unzip();
            chart = chart.push(Line::new(*fam, &x, &y, LineStyle::Points).color(COLORS[k % COLORS.len()]));
        }
        let (fx, fy): (Vec<f64>, Vec<f64>) =
            front.iter().map(|&i| (study.points[i].seconds(), study.points[i].error())).unzip();
        chart = chart.push(Line::new("Pareto front", &fx, &fy, LineStyle::LinesAndPoints).color((0, 0, 0)));
        for t in TARGETS {
            chart = chart.hline(t, "");
        }
        let file = format!("accuracy_{case}.png");
        chart.render_png(&dir.join(&file))?;
        charts.push((format!("{case}: error against wall time"), file));
    }
    if !study.floor_probe.is_empty() {
        let mut chart = LineChart::new(
            "Storage precision: Taylor–Green, TRT, the lattice velocity lowered at fixed N",
            "lattice Mach number u/c_s",
            "relative L2 velocity error",
        )
        .log_log();
        let mut ns: Vec<usize> = study.floor_probe.iter().map(|p| p.n).collect();
        ns.dedup();
        for n in ns {
            let points: Vec<_> = study.floor_probe.iter().filter(|p| p.n == n).collect();
            let x: Vec<f64> = points.iter().map(|p| p.mach).collect();
            for (name, error) in [
                ("f64", (|p: &FloorPoint| p.error_f64) as fn(&FloorPoint) -> f64),
                ("f32", |p| p.error_f32),
                ("f16", |p| p.error_f16),
            ] {
                let y: Vec<f64> = points.iter().map(|p| error(p)).collect();
                chart = chart.lines_points(format!("{name}, N = {n}"), &x, &y);
            }
        }
        chart.render_png(&dir.join("accuracy_f32_floor.png"))?;
        charts.push((
            "f64, f32 and 16-bit storage as the lattice velocity falls".into(),
            "accuracy_f32_floor.png".into(),
        ));
    }
    super::write_study_page(out, "accuracy", "Study: speed against accuracy", &markdown(study, &charts))?;
    Ok(())
}

/// Wall time for the tables: milliseconds and below in scientific notation.
fn seconds(s: f64) -> String {
    if s.is_finite() && s < 0.01 {
        format!("{} s", format_value(s))
    } else {
        format_seconds(s)
    }
}

fn short(label: &Option<String>) -> String {
    label.clone().unwrap_or_else(|| "not reached".into())
}

/// The README section.
pub fn markdown(study: &AccuracyStudy, charts: &[(String, String)]) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "`lbdem study accuracy` ({} fidelity): {} runs. Data: [`{dir}/accuracy.json`]({dir}/accuracy.json).\n\n",
        study.fidelity,
        study.points.len(),
        dir = super::STUDY_DIR
    ));
    for n in &study.notes {
        s.push_str(&format!("- {n}\n"));
    }
    for (case, why) in &study.not_available {
        s.push_str(&format!("- **{case}**: {why}\n"));
    }
    s.push_str("\n### The cheapest configuration that reaches each error\n\n");
    s.push_str(
        "| Case | Target | Cheapest configuration | Its error | Its wall time | Speed-up over the most accurate |\n",
    );
    s.push_str("|---|---:|---|---:|---:|---:|\n");
    for t in &study.targets {
        if t.cheapest.is_none() {
            s.push_str(&format!(
                "| {} | {} % | not reached (best {} by {}) | — | — | — |\n",
                t.case,
                format_value(100.0 * t.target),
                format_value(t.most_accurate_error),
                short(&t.most_accurate),
            ));
            continue;
        }
        s.push_str(&format!(
            "| {} | {} % | {} | {} | {} | {} |\n",
            t.case,
            format_value(100.0 * t.target),
            short(&t.cheapest),
            format_value(t.error),
            seconds(t.wall_seconds),
            if t.speedup_over_most_accurate.is_finite() {
                format!("{}×", format_value(t.speedup_over_most_accurate))
            } else {
                "—".into()
            },
        ));
    }
    s.push('\n');
    let mut seen = Vec::new();
    for t in &study.targets {
        if !seen.contains(&t.case) {
            seen.push(t.case.clone());
            s.push_str(&format!(
                "Most accurate {}: {} (error {}, {}).\n\n",
                t.case,
                short(&t.most_accurate),
                format_value(t.most_accurate_error),
                seconds(t.most_accurate_seconds)
            ));
        }
    }
    s.push_str(&super::settling_disc::markdown(&study.settling, &study.settling_orders));
    s.push_str("### Error model e = a·Δxᵖ + b·Ma² per family\n\n");
    s.push_str("Least squares on the relative residual with a, b ≥ 0 (faer column-pivoted QR for a, b; golden-section search for p over [0.25, 5]; p is — when the Δx term drops out, and marked \"(bound)\" when it ends on an edge of the search, where the points do not determine it). f32 points on the f32 floor are left out. A large residual marks a family whose spatial and compressibility errors have opposite signs and cancel at some N: the model adds magnitudes.\n\n");
    s.push_str("| Case | Family | p | a | b | RMS relative residual | Points |\n|---|---|---:|---:|---:|---:|---:|\n");
    for f in &study.fits {
        match &f.model {
            Some(m) => s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {}{} |\n",
                f.case,
                f.family,
                if m.p.is_nan() {
                    "—".to_string()
                } else if P_RANGE.iter().any(|e| (m.p - e).abs() < 1e-3) {
                    format!("{:.2} (bound)", m.p)
                } else {
                    format!("{:.2}", m.p)
                },
                format_value(m.a),
                format_value(m.b),
                format_value(m.residual),
                m.points,
                if f.excluded_floor_points > 0 {
                    format!(" (+{} on the floor)", f.excluded_floor_points)
                } else {
                    String::new()
                }
            )),
            None => s.push_str(&format!("| {} | {} | — | — | — | too few points | — |\n", f.case, f.family)),
        }
    }
    s.push_str("\n### f32 against f64\n\n");
    s.push_str(&format!(
        "An f32 run is on the floor when its error is more than {FLOOR_FACTOR}× that of the same configuration in f64.\n\n"
    ));
    s.push_str("| Case | Configuration | N | f32 error | f64 error | f32 floor | f32 departs at N |\n|---|---|---|---|---|---:|---:|\n");
    for c in &study.precision {
        let list = |v: &[f64]| v.iter().map(|e| format_value(*e)).collect::<Vec<_>>().join(", ");
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            c.case,
            c.family,
            c.n.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", "),
            list(&c.error_f32),
            list(&c.error_f64),
            format_value(c.f32_floor),
            c.departs_at.map(|n| n.to_string()).unwrap_or_else(|| "—".into())
        ));
    }
    s.push('\n');
    if !study.floor_probe.is_empty() {
        s.push_str(&floor_probe_section(&study.floor_probe));
    }
    for (case, file) in charts {
        s.push_str(&format!("![{case}]({}/{file})\n\n", super::STUDY_DIR));
    }
    s.push_str("<details><summary>Every point</summary>\n\n");
    s.push_str("| Case | Configuration | τ | Ma | Steps | Error | Wall time | Memory (MiB) | MLUPS | Status |\n");
    s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for p in &study.points {
        match &p.measurement {
            Some(m) => s.push_str(&format!(
                "| {} | {} | {:.4} | {:.3} | {} | {} | {} | {:.2} | {:.1} | {} |\n",
                p.case,
                p.label,
                m.tau,
                m.mach,
                m.steps,
                format_value(m.error),
                seconds(m.wall_seconds),
                m.memory_bytes / (1u64 << 20) as f64,
                m.mlups,
                p.status
            )),
            None => {
                s.push_str(&format!("| {} | {} | | | | | | | | {} |\n", p.case, p.label, p.status.replace('|', "/")))
            }
        }
    }
    s.push_str("\n</details>\n");
    s
}

/// The floor probe's table and what it shows: where f32 (zero-centred) and 16-bit storage
/// stay within [`F32_RATIO_TARGET`] and [`FLOOR_FACTOR`] of f64's error.
fn floor_probe_section(points: &[FloorPoint]) -> String {
    let mut s = String::from(
        "The storage-precision probe (Taylor–Green, TRT, fixed N, lower and lower lattice velocity; f32 stored \
         zero-centred, f_i − w_i, as `lbdem run` stores an f32 scene whose fluid allows it; f16: 16-bit storage \
         collided in f32, the bench's kernel):\n\n",
    );
    s.push_str("| N | u | Ma | Steps | f64 error | f32 error | f32 / f64 | f16 error | f16 / f64 |\n");
    s.push_str("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for p in points {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.2} | {} | {:.2} |\n",
            p.n,
            p.u,
            format_value(p.mach),
            p.steps,
            format_value(p.error_f64),
            format_value(p.error_f32),
            p.error_f32 / p.error_f64,
            format_value(p.error_f16),
            p.error_f16 / p.error_f64
        ));
    }
    s.push('\n');
    let mut ns: Vec<usize> = points.iter().map(|p| p.n).collect();
    ns.dedup();
    for n in ns {
        let at: Vec<&FloorPoint> = points.iter().filter(|p| p.n == n).collect();
        let ratios: Vec<f64> =
            at.iter().filter(|p| p.u >= F32_RATIO_DOWN_TO).map(|p| p.error_f32 / p.error_f64).collect();
        // A failed run (NaN) or no point at all is a miss, not skipped.
        let worst = if ratios.is_empty() || ratios.iter().any(|r| r.is_nan()) {
            f64::NAN
        } else {
            ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        };
        let verdict = if worst <= F32_RATIO_TARGET { "holds" } else { "**misses**" };
        // The lowest velocity from which on (downwards) 16-bit storage stays within the floor factor.
        let f16_ok = at.iter().take_while(|p| p.error_f16 <= FLOOR_FACTOR * p.error_f64).last();
        let f16 = match f16_ok {
            Some(p) if p.u == at.last().map(|q| q.u).unwrap_or(f64::NAN) => "at every velocity probed".to_string(),
            Some(p) => format!("down to u = {} (Ma {}), not below", p.u, format_value(p.mach)),
            None => "at no velocity probed".to_string(),
        };
        s.push_str(&format!(
            "- N = {n}: f32 / f64 ≤ {F32_RATIO_TARGET} for u ≥ {F32_RATIO_DOWN_TO}: {verdict} (worst {worst:.3}); \
             16-bit storage within {FLOOR_FACTOR}× f64's error {f16}.\n"
        ));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(u: f64, e64: f64, e32: f64, e16: f64) -> FloorPoint {
        FloorPoint { n: 32, u, mach: u * 3f64.sqrt(), steps: 811, error_f32: e32, error_f64: e64, error_f16: e16 }
    }

    /// The verdicts read every point down to the target's velocity: one failed run (NaN) is a
    /// miss, not skipped; f16 holds down to the last velocity before its first miss.
    #[test]
    fn the_probe_verdicts_count_a_failed_run_as_a_miss() {
        let good = [point(1e-2, 1e-3, 1.05e-3, 1.5e-3), point(1e-3, 1e-3, 1.0e-3, 3e-3), point(1e-4, 1e-3, 5e-3, 1.0)];
        let text = floor_probe_section(&good);
        assert!(text.contains("holds (worst 1.050)") && text.contains("down to u = 0.01"), "{text}");
        let mut failed = good;
        failed[1].error_f32 = f64::NAN;
        assert!(floor_probe_section(&failed).contains("**misses**"));
    }
}
