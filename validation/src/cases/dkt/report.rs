//! The DKT case's report section and charts.

use super::*;
use crate::bench::coupling_cost::PartCost;

/// What the sensitivity table says about the nearly aligned start (empty without that row).
pub(super) fn aligned_note(table: &[Sensitivity]) -> String {
    match table.iter().find(|r| r.cells_per_diameter == 12 && (r.offset_mm - ALIGNED_OFFSET * 1e3).abs() < 1e-9) {
        Some(r) => format!(
            " A nearly aligned start ({:.1} mm offset) {} (first-cycle minimum gap {:.3} mm; sensitivity table).",
            r.offset_mm,
            if r.contact { "touches" } else { "does not touch" },
            r.min_gap_mm
        ),
        None => String::new(),
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn write_section(
    ctx: &RunContext,
    fidelity: Fidelity,
    cycle: &Cycle,
    pair: &PairRun,
    single: f64,
    fem: &Result<crate::cases::settling::FemTerminal, String>,
    table: &[Sensitivity],
    costs: &[PartCost],
    mlups: f64,
    exchange: (&Cycle, &PairRun),
) {
    let Some(out) = ctx.case_dir.parent() else { return };
    let nu = viscosity();
    let mut b = format!(
        "Fidelity {}. Table 3 of the paper; assumed start: lower disc on the centreline at y = {:.3} m, upper disc {:.0} mm above and {:.1} mm to the right. Both are calibrated, the separation on the paper's 0.61 s and the offset on its 4.77 mm, so those two rows test that the calibration holds; the exchanges, contact and drag rows are predictions.{}\n\n",
        fidelity.name(),
        LOWER_Y,
        SEPARATION * 1e3,
        OFFSET * 1e3,
        aligned_note(table)
    );
    b.push_str("| quantity | LBM–DEM | paper |\n|---|---|---|\n");
    b.push_str(&format!("| first-cycle minimum gap (mm) | {:.3} | 4.77 |\n", cycle.min_gap * 1e3));
    b.push_str(&format!("| its time (s) | {:.3} | 0.61 |\n", cycle.min_gap_time));
    b.push_str(&format!(
        "| smallest gap over the run (mm) | {:.3} (fluid steps in contact: {}) | > 0, no contact |\n",
        pair.min_gap * 1e3,
        pair.contact_steps
    ));
    b.push_str(&format!(
        "| exchanges of the leading disc | {} (first at {}) | 2 in 5 s |\n",
        cycle.exchanges,
        cycle.first_exchange.map(|t| format!("{t:.3} s")).unwrap_or_else(|| "–".into())
    ));
    b.push_str(&format!(
        "| mean upward drag while drafting, lower / upper (N/m) | {:.4} / {:.4} | lower larger |\n",
        cycle.drafting_drag_lower, cycle.drafting_drag_upper
    ));
    b.push_str(&format!(
        "| second-cycle minimum gap (mm) and its time (s) | {:.2} at {:.3} | no contact |\n",
        cycle.second_min_gap * 1e3,
        cycle.second_min_gap_time
    ));
    b.push_str(&format!(
        "| Re, max disc speed over the first cycle | {:.2} | 1.87 (see below) |\n",
        cycle.reynolds_first_cycle
    ));
    let (mc, mp) = exchange;
    if mp.steps > 0 {
        b.push_str(&format!(
        "| momentum exchange + TRT: first-cycle minimum gap (mm) at (s); smallest gap over the run (mm), contact steps; exchanges; cost per step vs PSM | {:.3} at {:.3}; {:.3}, {}; {}; {:.2} ms vs {:.2} ms | 4.77 at 0.61; no contact; 2 in 5 s |\n",
        mc.min_gap * 1e3,
        mc.min_gap_time,
        mp.min_gap * 1e3,
        mp.contact_steps,
        mc.exchanges,
        1e3 * mp.seconds / mp.steps.max(1) as f64,
        1e3 * pair.seconds / pair.steps.max(1) as f64
    ));
    }
    match fem {
        Ok(f) => b.push_str(&format!(
            "| one disc alone: U_t (m/s), Re_t | {:.4}, {:.2} (FEM {:.4}, {:.2}; {:+.2} %) | – |\n",
            single,
            single * DIAMETER / nu,
            f.velocity,
            f.reynolds,
            100.0 * (single - f.velocity) / f.velocity
        )),
        Err(e) => b.push_str(&format!(
            "| one disc alone: U_t (m/s), Re_t | {:.4}, {:.2} (FEM: {e}) | – |\n",
            single,
            single * DIAMETER / nu
        )),
    }
    if let Ok(f) = fem {
        b.push_str(&format!(
            "\nWhy the first-cycle Re is not the paper's 1.87: one disc alone with Table 3's parameters settles at Re_t \
             {:.2} (LBM) and {:.2} (offline FEM), and the pair falls faster than one disc while drafting. A first-cycle \
             Re of 1.87 would mean a velocity scale of {:.3} m/s, which Table 3's fluid and discs do not give: the paper's \
             velocity scale is not what its Table 3 implies. The checks use Table 3's parameters, and the velocity scale \
             is checked through the single disc's U_t against the FEM.\n",
            single * DIAMETER / nu,
            f.reynolds,
            PAPER_REYNOLDS * nu / DIAMETER
        ));
    }
    if !table.is_empty() {
        b.push_str("\nSensitivity of the first kiss to the assumed start (1.2 s runs; 0.8 s at 24 cells per D):\n\n| cells per D | separation (mm) | upper offset (mm) | first-cycle min gap (mm) | its time (s) | contact |\n|---|---|---|---|---|---|\n");
        for r in table {
            b.push_str(&format!(
                "| {} | {:.0} | {:.1} | {:.3} | {:.3} | {} |\n",
                r.cells_per_diameter,
                r.separation_mm,
                r.offset_mm,
                r.min_gap_mm,
                r.min_gap_time_s,
                if r.contact { "yes" } else { "no" }
            ));
        }
    }
    if !costs.is_empty() {
        b.push_str(&format!("\nThe 5 s pair run: {} steps of {} nodes at {:.1} MLUPS (coupling included).\n\nCost of the coupling per fluid step (best of three blocks):\n\n| domain | discs | covered cells | bare step (µs) | solid map (µs) | PSM overlay, in the step (µs) | DEM, 20 sub-steps (µs) | map + overlay per covered cell (ns) | extra / bare |\n|---|---|---|---|---|---|---|---|---|\n", pair.steps, pair.nodes, mlups));
        for c in costs {
            b.push_str(&format!(
                "| {} nodes | {} | {} | {:.0} | {:.1} | {:.1} | {:.1} | {:.0} | {:.3} |\n",
                c.nodes,
                c.discs,
                c.covered_cells,
                c.bare_us,
                c.map_us,
                c.overlay_us,
                c.dem_us,
                c.ns_per_covered_cell,
                c.overhead_fraction
            ));
        }
    }
    let _ = crate::report::write_section(
        out,
        "dkt-paper",
        "Drafting, kissing, tumbling: the implemented paper's Table 3",
        &b,
    );
}

pub(super) fn draw_charts(ctx: &RunContext, series: &BTreeMap<String, Series>, cycle: &Cycle) {
    let dir = &ctx.case_dir;
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let pair = |key: &str, title: &str, file: &str| {
        let (Some(a), Some(b)) = (series.get(&format!("{key}_lower")), series.get(&format!("{key}_upper"))) else {
            return;
        };
        let chart = LineChart::new(format!("dkt-paper: {title}"), a.x_label.clone(), a.y_label.clone())
            .line("initially lower (white)", &a.x, &a.y)
            .line("initially upper (grey)", &b.x, &b.y);
        let _ = chart.render_png(&dir.join(file));
    };
    pair("y_mm", "heights of the two discs", "positions_y.png");
    pair("x_mm", "lateral positions", "positions_x.png");
    pair("vy_m_s", "vertical velocities", "velocities.png");
    pair("force_y_N_m", "vertical hydrodynamic forces", "forces.png");
    if let Some(g) = series.get("gap_mm") {
        let mut chart = LineChart::new("dkt-paper: gap between the discs", g.x_label.clone(), g.y_label.clone())
            .line("LBM–DEM", &g.x, &g.y)
            .hline(PAPER_MIN_GAP * 1e3, "paper: minimum 4.77 mm")
            .vline(PAPER_MIN_GAP_TIME, "paper: t = 0.61 s");
        if cycle.min_gap_time.is_finite() {
            chart = chart.vline(cycle.min_gap_time, "first-cycle minimum here");
        }
        let _ = chart.render_png(&dir.join("gap.png"));
    }
}
