//! The disc in a channel four diameters wide at Re ≈ 0.6 … 145 (after Feng, Hu & Joseph 1994).

use super::*;

/// The channel four diameters wide: Feng, Hu & Joseph's sequence of modes.
pub struct SettlingChannel4;

/// One run of the W/D = 4 study: viscosity (m²/s, a key of the FEM sweep), relaxation time
/// (sets Δt), and simulated time (s).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Channel4Run {
    pub nu: f64,
    pub tau: f64,
    pub duration: f64,
    pub velocity_scale: f64,
    /// The mode expected, fixed before the run from Feng, Hu & Joseph's sequence (monotone,
    /// then damped overshoot, then sustained oscillation as Re rises).
    pub expected: Mode,
    /// Whether the FEM sweep holds a steady terminal velocity for this ν.
    pub fem: bool,
}

/// The viscosities of the W/D = 4 study, lowest Re first (terminal Re ≈ 0.6, 2.4, 12, 52, 145).
/// All but the last are keys of the FEM sweep; the last (below the sweep) is the one that must
/// keep oscillating, for which no steady reference applies. τ sets Δt = (τ − ½) Δx²/(3ν); it is
/// larger where Re is low, so that the slow runs take fewer steps, and the lattice Mach number
/// stays ≤ 0.085.
pub const CHANNEL4_RUNS: [Channel4Run; 5] = [
    Channel4Run { nu: 1e-3, tau: 1.0, duration: 7.0, velocity_scale: 0.06, expected: Mode::Monotone, fem: true },
    Channel4Run {
        nu: 5e-4,
        tau: 0.8,
        duration: 4.0,
        velocity_scale: 0.12,
        expected: Mode::DampedOscillation,
        fem: true,
    },
    Channel4Run {
        nu: 1.83e-4,
        tau: 0.6,
        duration: 4.0,
        velocity_scale: 0.2,
        expected: Mode::DampedOscillation,
        fem: true,
    },
    Channel4Run {
        nu: 6.33e-5,
        tau: 0.54,
        duration: 4.0,
        velocity_scale: 0.3,
        expected: Mode::DampedOscillation,
        fem: true,
    },
    Channel4Run {
        nu: 2.5e-5,
        tau: 0.52,
        duration: 5.0,
        velocity_scale: 0.32,
        expected: Mode::SustainedOscillation,
        fem: false,
    },
];

/// The set-up of one W/D = 4 run at `cells_per_d` lattice spacings per diameter.
pub fn channel4_setup(run: &Channel4Run, cells_per_d: usize, duration: f64) -> SettlingSetup {
    let dx = DIAMETER / cells_per_d as f64;
    let dt = (run.tau - 0.5) / 3.0 * dx * dx / run.nu;
    let width = 4.0 * DIAMETER;
    let height = 24.0 * DIAMETER;
    let station = 8.0 * DIAMETER;
    SettlingSetup {
        label: format!("ν = {:e}", run.nu),
        nodes: [4 * cells_per_d, 24 * cells_per_d],
        dx,
        dt,
        tau: run.tau,
        rho_s: 2000.0,
        diameter: DIAMETER,
        x0: 0.25 * width,
        y0: station,
        dem_dt: dt / 4.0,
        duration,
        window: Some(MovingWindow { station }),
        sample_every: 0.01,
        velocity_scale: run.velocity_scale,
        collision: CollisionSpec::Bgk,
        coupling: CouplingSpec::default(),
    }
    .with_height(height)
}

impl SettlingSetup {
    fn with_height(mut self, height: f64) -> Self {
        self.nodes[1] = (height / self.dx).round() as usize;
        self
    }
}

impl Case for SettlingChannel4 {
    fn name(&self) -> &'static str {
        "settling-channel4"
    }

    fn description(&self) -> &'static str {
        "a disc settling in a channel 4 D wide at Re ≈ 0.6 … 145: Feng, Hu & Joseph's modes, U_t vs FEM"
    }

    fn run(&self, fidelity: Fidelity, ctx: &RunContext) -> Result<CaseResult, CaseError> {
        let mut tp = Throughput::new();
        let d = DIAMETER;
        let width = 4.0 * d;
        let cells = 20;
        let runs_idx: Vec<usize> = match fidelity {
            // Quick: Re ≈ 2.4 for 2 s: it crosses to the centreline, overshoots and nearly settles.
            Fidelity::Quick => vec![1],
            _ => (0..CHANNEL4_RUNS.len()).collect(),
        };
        let mut checks = Vec::new();
        let mut series = BTreeMap::new();
        let mut runs = Vec::new();
        let mut modes = Vec::new();
        let mut fem_lines = Vec::new();
        let mut rows = Vec::new();
        let setups: Vec<SettlingSetup> = runs_idx
            .iter()
            .map(|&k| {
                let run = CHANNEL4_RUNS[k];
                channel4_setup(&run, cells, if fidelity == Fidelity::Quick { 2.0 } else { run.duration })
            })
            .collect();
        // Beside PSM + BGK: momentum exchange + TRT (Λ = 3/16) on the same runs.
        // Not in the quick variant (`cargo test` time): `settling-paper --quick` tests the coupling.
        let me_setups: Vec<SettlingSetup> = if fidelity == Fidelity::Quick {
            Vec::new()
        } else {
            setups.iter().map(|s| s.clone().with_momentum_exchange()).collect()
        };
        let mut all = setups.clone();
        all.extend(me_setups.iter().cloned());
        for s in &all {
            super::super::support::save_scene_as(&ctx.case_dir, &format!("settling-channel4 {}", s.label), &s.scene())?;
        }
        let mut trajs = run_all(&all, &|f, m| (ctx.progress)(f, m), &mut tp)?;
        let me_trajs = trajs.split_off(setups.len());
        for (i, &k) in runs_idx.iter().enumerate() {
            let run = CHANNEL4_RUNS[k];
            let setup = &setups[i];
            let traj = &trajs[i];
            let terminal = terminal_velocity(traj, 0.3);
            let n = traj.settling_len;
            let stats = classify(&traj.t[..n], &traj.x[..n], 0.5 * width, d);
            let fem = if run.fem {
                let f = fem_terminal("wd4_channel", run.nu).map_err(CaseError::Reference)?;
                fem_lines.push((format!("ν = {:e}", run.nu), f.velocity));
                Ok(f)
            } else {
                Err("no steady reference: this run is expected to oscillate".to_string())
            };
            let re = terminal.velocity * d / setup.viscosity();
            push_series(&mut series, traj, &format!("nu_{:e}", run.nu), setup.viscosity(), d);
            if run.fem && fidelity != Fidelity::Quick {
                checks.push(fem_check(
                    format!("ν = {:e}: terminal velocity (m/s) against FEM", run.nu),
                    terminal.velocity,
                    &fem,
                    0.05,
                    "5 % of the offline FEM (reference-data/fem/settling_terminal.json), every run with a steady reference",
                ));
            }
            if fidelity != Fidelity::Quick {
                checks.push(Check::at_least(
                    // The name holds what is expected only, so the check list is the same whatever
                    // the run does; the mode found and the Re are in the section's table.
                    format!("ν = {:e} settles in the expected mode, {} (1 = yes)", run.nu, run.expected.name()),
                    if stats.mode == run.expected { 1.0 } else { 0.0 },
                    1.0,
                    "Feng, Hu & Joseph (1994, JFM 261): with rising Re the disc reaches the centreline monotonically, then with a damped overshoot, then oscillates about it",
                ));
            }
            if run.expected == Mode::SustainedOscillation && fidelity != Fidelity::Quick {
                checks.push(Check::at_least(
                    format!("ν = {:e}: amplitude in the last third / D", run.nu),
                    stats.amplitude_last_third / d,
                    SUSTAINED_AMPLITUDE,
                    "a sustained oscillation about the centreline (Feng, Hu & Joseph 1994)",
                ));
                checks.push(Check::at_least(
                    format!("ν = {:e}: amplitude of the last sixth over the sixth before (non-decaying)", run.nu),
                    stats.amplitude_ratio_last_third,
                    SUSTAINED_RATIO,
                    "sustained, not decaying: a damped mode here loses ≥ 11 % of its amplitude over that span",
                ));
            }
            modes.push((run.nu, re, stats));
            rows.push(Row {
                label: format!("ν = {:e}", run.nu),
                nu: setup.viscosity(),
                terminal,
                fem: fem.clone(),
                stats,
                landed: None,
                refill: traj.refill.map(|st| (st, traj.nodes)),
            });
            runs.push(serde_json::json!({
                "nu": run.nu, "setup": setup, "steps": traj.steps, "seconds": traj.seconds,
                "terminal": terminal, "terminal_reynolds": re, "mode": stats.mode.name(), "mode_stats": stats,
                "fem": fem.as_ref().map(|f| serde_json::to_value(f).unwrap_or_default()).unwrap_or_else(|e| serde_json::json!(e)),
            }));
        }
        for (i, &k) in runs_idx.iter().enumerate().take(me_setups.len()) {
            let run = CHANNEL4_RUNS[k];
            let (setup, traj) = (&me_setups[i], &me_trajs[i]);
            let terminal = terminal_velocity(traj, 0.3);
            let n = traj.settling_len;
            let stats = classify(&traj.t[..n], &traj.x[..n], 0.5 * width, d);
            let fem = if run.fem {
                Ok(fem_terminal("wd4_channel", run.nu).map_err(CaseError::Reference)?)
            } else {
                Err("no steady reference: this run is expected to oscillate".to_string())
            };
            let re = terminal.velocity * d / setup.viscosity();
            push_series(&mut series, traj, &format!("nu_{:e}_me_trt", run.nu), setup.viscosity(), d);
            if fidelity == Fidelity::Quick {
                checks.push(Check::at_most(
                    "quick, ME + TRT: |mean lateral offset over the last 0.2 s| / D",
                    stats.final_offset.abs() / d,
                    0.05,
                    "released 1 D off the centreline; at Re ≈ 2.4 it reaches the centreline within 1 s",
                ));
            } else {
                if run.fem {
                    checks.push(fem_check(
                        format!("ν = {:e}, ME + TRT: terminal velocity (m/s) against FEM", run.nu),
                        terminal.velocity,
                        &fem,
                        0.01,
                        "1 % of the offline FEM: the target of the second-order coupling, every run with a steady reference",
                    ));
                }
                checks.push(Check::at_least(
                    format!("ν = {:e}, ME + TRT, settles in the expected mode, {} (1 = yes)", run.nu, run.expected.name()),
                    if stats.mode == run.expected { 1.0 } else { 0.0 },
                    1.0,
                    "Feng, Hu & Joseph (1994, JFM 261): monotone, then damped overshoot, then sustained oscillation as Re rises",
                ));
            }
            rows.push(Row {
                label: format!("ν = {:e}, ME + TRT", run.nu),
                nu: setup.viscosity(),
                terminal,
                fem: fem.clone(),
                stats,
                landed: None,
                refill: traj.refill.map(|st| (st, traj.nodes)),
            });
            runs.push(serde_json::json!({
                "nu": run.nu, "coupling": "ME + TRT", "setup": setup, "steps": traj.steps, "seconds": traj.seconds,
                "seconds_per_step": traj.seconds / traj.steps.max(1) as f64,
                "psm_seconds_per_step": trajs[i].seconds / trajs[i].steps.max(1) as f64,
                "terminal": terminal, "terminal_reynolds": re, "mode": stats.mode.name(), "mode_stats": stats,
                "fem": fem.as_ref().map(|f| serde_json::to_value(f).unwrap_or_default()).unwrap_or_else(|e| serde_json::json!(e)),
            }));
        }
        if fidelity == Fidelity::Quick {
            if let Some((_, _, s)) = modes.first() {
                checks.push(Check::at_most(
                    "quick: |mean lateral offset over the last 0.2 s| / D",
                    s.final_offset.abs() / d,
                    0.05,
                    "released 1 D off the centreline; at Re ≈ 2.4 it reaches the centreline within 1 s and its overshoot (0.08 D) decays by 2 s",
                ));
            }
        }
        let checks = checks.into_iter().map(finite_check).collect();
        draw_charts(ctx, &series, "settling-channel4", 0.5 * width * 1e3, &fem_lines);
        write_rows_section(
            ctx,
            self.name(),
            "Settling disc, a channel 4 D wide (after Feng, Hu & Joseph 1994)",
            &format!("Fidelity {}. W = 48 mm, D = 12 mm (20 cells), ρ_s/ρ_f = 2, released 1 D off the centreline; a closed 4 D × 24 D box that moves with the disc. FEM: the steady symmetric solution (no reference for the last, oscillating run). Feng, Hu & Joseph (1994): monotone → damped overshoot → sustained oscillation as Re rises. Rows marked ME + TRT: the same runs by momentum exchange (linear BFL, Wen et al. 2014's force) and TRT Λ = 3/16.", fidelity.name()),
            &rows,
        );
        let mut result = CaseResult {
            case: self.name().into(),
            passed: false,
            wall_seconds: tp.wall_seconds(),
            mlups: tp.mlups(),
            provenance: None,
            error: None,
            config: serde_json::json!({
                "fidelity": fidelity.name(),
                "source": "Feng, Hu & Joseph (1994); FEM: reference-data/fem/settling_terminal.py (group wd4_channel)",
                "channel": "W = 48 mm = 4 D, D = 12 mm, ρ_s/ρ_f = 2, g = 9.8 m/s²; released from rest 1 D off the centreline (x0 = W/4)",
                "lattice": format!("{cells} cells per diameter, Δt from τ per run; closed box 4 D × 24 D moving with the disc (station 8 D above its bottom)"),
                "collision": "bgk", "coupling": "PSM, B = ε(τ−½)/((1−ε)+(τ−½)), SC1",
                "terminal_window": "mean −v_y over the last 30 % of the run",
                "mode_rule": "as settling-paper (module documentation of cases/settling.rs)",
                "runs": runs,
            }),
            checks,
            series,
        };
        result.finalize();
        Ok(result)
    }
}
