// Experiment driver: the momentum-exchange runs of the particle cases on their own, printed
// beside the FEM. Arg: "paper-trt" | "paper-bgk" | "channel4" | "dkt" | "paper-psm-fine".
use solver::scene::{BounceBackInterpolation, CollisionSpec, CouplingSpec};
use validation::cases::dkt::{analyse, dkt_scene_with, pair_centres, run_scene_pair, OFFSET, SEPARATION};
use validation::cases::settling::*;
use validation::cases::Throughput;

fn report(label: &str, group: &str, nu: f64, traj: &Trajectory, width: f64) {
    let t = terminal_velocity(traj, 0.3);
    let n = traj.settling_len;
    let s = classify(&traj.t[..n], &traj.x[..n], 0.5 * width, DIAMETER);
    let fem = fem_terminal(group, nu).map(|f| f.velocity).unwrap_or(f64::NAN);
    println!(
        "{label}: U_t {:.5} m/s (window {:.2}–{:.2} s, drift {:.2e}), FEM {fem:.5}, error {:+.2} %, mode {}, final offset/D {:.4}, {} steps in {:.0} s ({:.2} ms/step), landed {:?}",
        t.velocity, t.window[0], t.window[1], t.drift, 100.0 * (t.velocity / fem - 1.0), s.mode.name(), s.final_offset / DIAMETER,
        traj.steps, traj.seconds, 1e3 * traj.seconds / traj.steps.max(1) as f64, traj.landed
    );
}

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    let mut tp = Throughput::new();
    let me_bgk = || CouplingSpec::momentum_exchange(BounceBackInterpolation::Linear);
    match what.as_str() {
        "paper-trt" | "paper-bgk" => {
            let setups: Vec<SettlingSetup> = PAPER_TAUS
                .iter()
                .map(|&tau| {
                    let s = paper_setup(tau, 1, 18.0);
                    if what == "paper-trt" {
                        s.with_momentum_exchange()
                    } else {
                        s.with_coupling(me_bgk(), CollisionSpec::Bgk)
                    }
                })
                .collect();
            let trajs = run_all(&setups, &|_, _| {}, &mut tp).unwrap();
            for (k, (s, t)) in setups.iter().zip(&trajs).enumerate() {
                report(&s.label, "paper_single_disc", PAPER_NUS[k], t, 0.018);
            }
        }
        "channel4" => {
            let setups: Vec<SettlingSetup> =
                CHANNEL4_RUNS.iter().map(|r| channel4_setup(r, 20, r.duration).with_momentum_exchange()).collect();
            let trajs = run_all(&setups, &|_, _| {}, &mut tp).unwrap();
            for (r, (s, t)) in CHANNEL4_RUNS.iter().zip(setups.iter().zip(&trajs)) {
                report(&format!("{} (expected {})", s.label, r.expected.name()), "wd4_channel", r.nu, t, 0.048);
            }
        }
        "dkt" => {
            let scene = dkt_scene_with(
                &pair_centres(SEPARATION, OFFSET),
                5.0,
                1,
                CouplingSpec::momentum_exchange(BounceBackInterpolation::Linear),
                CollisionSpec::Trt { magic: Some(3.0 / 16.0) },
            );
            let r = run_scene_pair(scene, &|_, _| {}).unwrap();
            let c = analyse(&r);
            println!(
                "DKT ME + TRT: first-cycle min gap {:.3} mm at {:.3} s, exchanges {} (first {:?}), second-cycle min gap {:.3} mm at {:.3} s, overall min {:.3} mm at {:.3} s, contact steps {}, drafting drag lower/upper {:.4}/{:.4} N/m, {} steps in {:.0} s ({:.2} ms/step)",
                c.min_gap * 1e3, c.min_gap_time, c.exchanges, c.first_exchange, c.second_min_gap * 1e3, c.second_min_gap_time,
                r.min_gap * 1e3, r.min_gap_time, r.contact_steps, c.drafting_drag_lower, c.drafting_drag_upper, r.steps, r.seconds,
                1e3 * r.seconds / r.steps.max(1) as f64
            );
        }
        "study" => {
            use validation::study::families::{settling_disc_for, Config, MachScaling};
            let args: Vec<String> = std::env::args().skip(2).collect();
            let duration: f64 = args.first().map(|a| a.parse().unwrap()).unwrap_or(2.0);
            let scaling = if args.get(1).map(|s| s == "diffusive").unwrap_or(false) {
                MachScaling::Diffusive { u_ref: 0.02, n_ref: 8 }
            } else {
                MachScaling::Acoustic { u: 0.01 }
            };
            let walls: Vec<&'static str> = if args.get(2).map(|s| s == "me").unwrap_or(false) {
                vec!["me-linear"]
            } else {
                vec!["psm", "me-linear"]
            };
            for wall in walls {
                for n in [8, 12, 16, 24, 32, 48] {
                    let cfg = Config { n, operator: "trt", wall, precision: "f64", scaling };
                    match settling_disc_for(&cfg, duration) {
                        Ok(m) => println!(
                            "{wall} N={n}: error {:.4} %, τ {:.4}, {} steps, {:.1} s",
                            100.0 * m.error,
                            m.tau,
                            m.steps,
                            m.wall_seconds
                        ),
                        Err(e) => println!("{wall} N={n}: {e}"),
                    }
                }
            }
        }
        other => eprintln!("unknown: {other}"),
    }
}
