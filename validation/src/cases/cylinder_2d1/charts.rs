//! The 2D-1 charts: C_D and C_L against time, the C_D error against resolution, the profiles
//! against the FEM.

use super::*;

/// The C_D error of one treatment against N, and its fitted order.
pub(super) struct ErrorLine {
    pub treatment: Treatment,
    pub points: Vec<(f64, f64)>,
    pub order: f64,
}

pub(super) fn profile_series(p: &Profile) -> Series {
    let mut s = Series::new("y (m)", "u (m/s)");
    for (y, u) in p.y.iter().zip(&p.u) {
        s.push(*y, *u);
    }
    s
}

/// C_D and C_L against time, the C_D error against resolution and the profiles against the
/// FEM, as PNGs in the case directory. A chart that fails to render is skipped (the result
/// files carry the same data).
pub(super) fn draw_charts(ctx: &RunContext, series: &BTreeMap<String, Series>, errors: &[ErrorLine]) {
    let dir = &ctx.case_dir;
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    // Every CHECKED TRT run, each from its own start (the coarsest from rest, the others from
    // the run at N/2), on a range around the accepted interval.
    for (key, y_label, band, span) in
        [("cd", "C_D", CD_INTERVAL, [5.4, 5.8]), ("cl", "C_L", CL_INTERVAL, [0.008, 0.013])]
    {
        let title = format!("2D-1: {y_label} against time, {} TRT", CHECKED.name());
        let mut chart = LineChart::new(title, "t (s) since the run's start", y_label)
            .band(band[0], band[1], "accepted interval")
            .y_range(span[0], span[1]);
        let mut any = false;
        let prefix = format!("{key}_{}_", CHECKED.name());
        for (name, s) in series.iter().filter(|(k, _)| k.starts_with(&format!("{prefix}N"))) {
            chart = chart.line(name.trim_start_matches(&prefix).to_string(), &s.x, &s.y);
            any = true;
        }
        if any {
            let _ = chart.render_png(&dir.join(format!("{key}_time.png")));
        }
    }
    let mut chart =
        LineChart::new("2D-1: C_D error against resolution", "cells per diameter N", "|C_D − C_D,ref| / C_D,ref")
            .log_log();
    for line in errors {
        let x: Vec<f64> = line.points.iter().map(|p| p.0).collect();
        let y: Vec<f64> = line.points.iter().map(|p| p.1).collect();
        chart = chart.lines_points(format!("{} (slope {:.2})", line.treatment.name(), -line.order), &x, &y);
    }
    let _ = chart.render_png(&dir.join("cd_error.png"));
    let mut chart = LineChart::new("2D-1: u(y) on the FEM lines", "y (m)", "u (m/s)");
    for name in FEM_LINES {
        if let Some(s) = series.get(&format!("u_profile_{name}")) {
            chart = chart.line(format!("LBM {name}"), &s.x, &s.y);
        }
        if let Some(s) = series.get(&format!("u_fem_{name}")) {
            chart = chart.points(format!("FEM {name}"), &s.x, &s.y);
        }
    }
    let _ = chart.render_png(&dir.join("u_profiles.png"));
}
