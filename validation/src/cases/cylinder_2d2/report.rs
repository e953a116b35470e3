//! What 2D-2 writes beside its checks: the context section, the FEM summary, the charts.

use super::*;

/// The report section: every run with its lattice Mach number against FeatFlow, the 1996
/// intervals as context, and the offline FEM (informational).
pub(super) fn write_context_section(
    ctx: &RunContext,
    fidelity: Fidelity,
    outs: &[(RunOutput, Shedding)],
    ff: &Featflow2d2Level,
    fem: &SchaeferTurek2d2Fem,
    tag: &str,
    sh: &Shedding,
) {
    let Some(dir) = ctx.case_dir.parent() else { return };
    let pct = |v: f64, r: f64| format!("{:+.2} %", 100.0 * (v - r) / r.abs());
    let mut b = format!(
        "Fidelity {}. Every run against FeatFlow level 6 (C_D,max {}, C_D,min {}, C_L,max {}, C_L,min {}, St {}).\n\n\
         | run | Ma | C_D,max | C_D,min | C_L,max | C_L,min | C_L mean | St | periods |\n|---|---|---|---|---|---|---|---|---|\n",
        fidelity.name(),
        ff.cd_max,
        ff.cd_min,
        ff.cl_max,
        ff.cl_min,
        ff.st
    );
    for (o, s) in outs {
        b.push_str(&format!(
            "| {} | {:.3} | {:.4} ({}) | {:.4} ({}) | {:.4} ({}) | {:.4} ({}) | {:.4} | {:.4} ({}) | {} |\n",
            RunSpec::new(o.record.scale.n, o.record.treatment, o.record.operator, o.record.precision).label(),
            o.record.scale.mach,
            s.cd_max,
            pct(s.cd_max, ff.cd_max),
            s.cd_min,
            pct(s.cd_min, ff.cd_min),
            s.cl_max,
            pct(s.cl_max, ff.cl_max),
            s.cl_min,
            pct(s.cl_min, ff.cl_min),
            s.cl_mean,
            s.strouhal,
            pct(s.strouhal, ff.st),
            s.periods
        ));
    }
    b.push_str(&format!(
        "\nThe 1996 intervals (Schäfer & Turek 1996), published context for {tag}: C_D,max {:.4} {} [3.22, 3.24]; \
         C_L,max {:.4} {} [0.99, 1.01]; St {:.4} {} [0.295, 0.305]. They are the spread of the 1996 participants, \
         not a converged value: FeatFlow's level-6 C_L,max 0.98658 lies below the C_L,max interval, so the checks use \
         FeatFlow. FeatFlow publishes no mean lift; ours is in the table.\n\n",
        sh.cd_max,
        inside(sh.cd_max, CD_MAX_INTERVAL),
        sh.cl_max,
        inside(sh.cl_max, CL_MAX_INTERVAL),
        sh.strouhal,
        inside(sh.strouhal, ST_INTERVAL),
    ));
    let r = &fem.results;
    b.push_str(&format!(
        "Offline FEM (`reference-data/fem/{SCHAEFER_TUREK_2D2_FILE}`, Taylor–Hood P2/P1, two meshes), informational: \
         its finest run gives C_D,max {:.4}, C_L,max {:.4}, C_L,min {:.4}, St {:.4}; with only two mesh levels its \
         C_L,max still changes by {:.3} under refinement, so it is not a criterion.\n",
        r.cd_max,
        r.cl_max,
        r.cl_min,
        r.st,
        fem.uncertainty(|s| s.cl_max).unwrap_or(f64::NAN),
    ));
    let _ = write_section(dir, "cylinder-2d2", "Cylinder 2D-2: every run against FeatFlow level 6", &b);
}

fn inside(v: f64, i: [f64; 2]) -> &'static str {
    if i[0] <= v && v <= i[1] {
        "inside"
    } else {
        "outside"
    }
}

/// The FEM values and their uncertainties, for the result file.
pub(super) fn fem_summary(f: &SchaeferTurek2d2Fem) -> serde_json::Value {
    serde_json::json!({
        "file": format!("reference-data/fem/{SCHAEFER_TUREK_2D2_FILE}"),
        "generated": f.generated,
        "C_D_max": f.results.cd_max,
        "C_L_max": f.results.cl_max,
        "C_L_min": f.results.cl_min,
        "C_L_mean": f.results.cl_mean,
        "St": f.results.st,
        "uncertainty": {
            "C_D_max": f.uncertainty(|s| s.cd_max),
            "C_L_max": f.uncertainty(|s| s.cl_max),
            "C_L_min": f.uncertainty(|s| s.cl_min),
            "St": f.uncertainty(|s| s.st),
        },
        "runs": f.runs.iter().map(|r| serde_json::json!({
            "run": r.run, "dofs": r.mesh.total_dofs, "dt": r.dt,
            "C_D_max": r.shedding.cd_max, "C_L_max": r.shedding.cl_max, "C_L_min": r.shedding.cl_min,
            "St": r.shedding.st, "run_time_s": r.run_time_s,
        })).collect::<Vec<_>>(),
    })
}

pub(super) fn draw_charts(ctx: &RunContext, series: &BTreeMap<String, Series>, ff: &Featflow2d2Level) {
    let dir = &ctx.case_dir;
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    for (key, title, band) in
        [("cd", "2D-2: drag coefficient", CD_MAX_INTERVAL), ("cl", "2D-2: lift coefficient", CL_MAX_INTERVAL)]
    {
        if let Some(s) = series.get(key) {
            let chart = LineChart::new(title, "t (s)", s.y_label.clone())
                .line(format!("{} TRT, finest N", CHECKED.name()), &s.x, &s.y)
                .band(band[0], band[1], "1996 interval of the maximum");
            let _ = chart.render_png(&dir.join(format!("{key}_time.png")));
        }
    }
    for (key, label, reference, band) in [
        ("cd_max", "C_D,max", ff.cd_max, CD_MAX_INTERVAL),
        ("cl_max", "C_L,max", ff.cl_max, CL_MAX_INTERVAL),
        ("strouhal", "Strouhal number St", ff.st, ST_INTERVAL),
    ] {
        let mut chart = LineChart::new(format!("2D-2: {label} against resolution"), "cells per diameter N", label)
            .hline(reference, "FeatFlow level 6")
            .band(band[0], band[1], "1996 interval");
        for t in Treatment::ALL {
            if let Some(s) = series.get(&format!("{key}_{}", t.name())) {
                chart = chart.lines_points(format!("{} TRT f64", t.name()), &s.x, &s.y);
            }
        }
        let _ = chart.render_png(&dir.join(format!("{key}_vs_n.png")));
    }
}
