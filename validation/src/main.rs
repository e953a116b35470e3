//! `lbdem`: run the canonical cases, user scenes and benchmarks.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use validation::cases::Fidelity;
use validation::commands::{self, Outcome};

#[derive(Parser)]
#[command(name = "lbdem", version, about = "Coupled lattice-Boltzmann / DEM solver and its verification harness")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the canonical cases.
    List,
    /// Run cases against their references and write results, charts and a report.
    Validate {
        /// Cases to run (default: all).
        cases: Vec<String>,
        /// Short variants (what `cargo test` runs).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// Published resolutions and durations.
        #[arg(long)]
        full: bool,
        /// Output directory (default: reports/<fidelity>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// An earlier report directory: list every check value that moved against it.
        #[arg(long, value_name = "DIR")]
        compare_to: Option<PathBuf>,
    },
    /// Rewrite a report directory's summary and README (and the front page) from the results on disk.
    Report {
        /// Report directory (default: reports/default).
        dir: Option<PathBuf>,
    },
    /// Check a scene file and print what running it would take (τ, Ma, Re, steps, memory,
    /// estimated wall time, warnings); nothing is run or written.
    Check { scene: PathBuf },
    /// Run a scene file.
    Run {
        /// The scene file (with --resume: optional, the run directory's scene.json by default).
        #[arg(required_unless_present = "resume")]
        scene: Option<PathBuf>,
        /// Output directory (default: runs/<scene name>).
        #[arg(long, conflicts_with = "resume")]
        out: Option<PathBuf>,
        /// Continue the run in RUN_DIR from its checkpoint (written every output.checkpoint_every).
        #[arg(long, value_name = "RUN_DIR")]
        resume: Option<PathBuf>,
    },
    /// Measure memory bandwidth and the fluid step's MLUPS; write performance.json, a chart and a report section.
    Bench {
        /// Short smoke variant (smaller memory-bound size, fewer rounds).
        #[arg(long)]
        quick: bool,
        /// Also time a competitor in the same run, beside lbdem's BGK step (lbmpy: needs the venv
        /// of `bash benches/competitors/lbmpy/setup.sh`; without it the report says it was not run).
        #[arg(long, value_enum, value_name = "COMPETITOR")]
        compare: Option<validation::bench::competitor::Competitor>,
        /// Report directory (default: reports/<fidelity>); the files go to its bench/.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Sweep the cases: speed against accuracy, or stability at the extremes.
    Study {
        #[arg(value_enum)]
        which: validation::study::Which,
        /// A handful of points (what `cargo test` runs).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The full sweep.
        #[arg(long)]
        full: bool,
        /// Report directory (default: reports/<fidelity>); the files go to its study/.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            // Help and version are not errors; everything else is bad input.
            return match e.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => ExitCode::SUCCESS,
                _ => ExitCode::from(Outcome::BadInput.code()),
            };
        }
    };
    let outcome = match cli.command {
        // The bench times its own pools, each entered from this thread.
        command @ Command::Bench { .. } => dispatch(command),
        command => on_pool_worker(move || dispatch(command)),
    };
    ExitCode::from(outcome.code())
}

/// Runs `command` on a worker of rayon's global pool. The solver forks and joins a few times
/// per fluid step: from a thread outside the pool each join would put the caller to sleep on a
/// lock and wake it again, which costs more than a small domain's whole step.
fn on_pool_worker<R: Send>(command: impl FnOnce() -> R + Send) -> R {
    // The stack the command had on the main thread. An error means the pool already exists.
    let _ = rayon::ThreadPoolBuilder::new().stack_size(8 << 20).build_global();
    rayon::scope(move |_| command())
}

fn dispatch(command: Command) -> Outcome {
    match command {
        Command::List => commands::list(),
        Command::Validate { cases, quick, full, out, compare_to } => {
            let fidelity = if quick {
                Fidelity::Quick
            } else if full {
                Fidelity::Full
            } else {
                Fidelity::Default
            };
            commands::validate::validate(&cases, fidelity, out.as_deref(), compare_to.as_deref())
        }
        Command::Report { dir } => commands::validate::report_only(
            &dir.unwrap_or_else(|| commands::validate::default_output(Fidelity::Default)),
        ),
        Command::Check { scene } => commands::check::check(&scene),
        Command::Run { scene, out, resume: Some(dir) } => {
            debug_assert!(out.is_none());
            commands::run::resume(scene.as_deref(), &dir)
        }
        Command::Run { scene: Some(scene), out, resume: None } => commands::run::run(&scene, out.as_deref()),
        // clap requires a scene without --resume.
        Command::Run { scene: None, resume: None, .. } => commands::Outcome::BadInput,
        Command::Bench { quick, compare, out } => {
            let fidelity = if quick { Fidelity::Quick } else { Fidelity::Default };
            validation::bench::command(
                quick,
                compare,
                &out.unwrap_or_else(|| commands::validate::default_output(fidelity)),
            )
        }
        Command::Study { which, quick, full, out } => {
            let fidelity = if quick {
                Fidelity::Quick
            } else if full {
                Fidelity::Full
            } else {
                Fidelity::Default
            };
            validation::study::command(
                which,
                fidelity,
                &out.unwrap_or_else(|| commands::validate::default_output(fidelity)),
            )
        }
    }
}
