//! The `lbdem` subcommands. Each returns an [`ExitCode`]-ready outcome; only these print.

pub mod check;
pub mod panic_guard;
pub mod run;
pub mod snapshots;
pub mod validate;

/// `lbdem list`: every case, what it checks, and its wall time at default and full fidelity as
/// measured by the results committed under `reports/<fidelity>/` (when present), with totals.
pub fn list() -> Outcome {
    let measured = |fidelity: crate::cases::Fidelity| {
        crate::report::load_cases(&validate::default_output(fidelity)).unwrap_or_default()
    };
    let (default, full) = (measured(crate::cases::Fidelity::Default), measured(crate::cases::Fidelity::Full));
    let seconds =
        |set: &[crate::results::CaseResult], name: &str| set.iter().find(|r| r.case == name).map(|r| r.wall_seconds);
    let show = |s: Option<f64>| s.map(crate::report::format_seconds).unwrap_or_else(|| "not measured".into());
    let mut totals = [0.0, 0.0];
    println!("{:<20} {:>14} {:>14}  checks", "case", "default", "full");
    for c in crate::cases::all() {
        let (d, f) = (seconds(&default, c.name()), seconds(&full, c.name()));
        totals[0] += d.unwrap_or(0.0);
        totals[1] += f.unwrap_or(0.0);
        println!("{:<20} {:>14} {:>14}  {}", c.name(), show(d), show(f), c.description());
    }
    println!(
        "{:<20} {:>14} {:>14}  (wall times of the committed reports; cases not measured are not counted)",
        "total",
        crate::report::format_seconds(totals[0]),
        crate::report::format_seconds(totals[1])
    );
    Outcome::Success
}

/// Exit status of a command: 0 success, 1 a check failed or a run diverged, 2 bad input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Success,
    Failed,
    BadInput,
}

impl Outcome {
    pub fn code(self) -> u8 {
        match self {
            Outcome::Success => 0,
            Outcome::Failed => 1,
            Outcome::BadInput => 2,
        }
    }
}

/// Memory available to a run, from /proc/meminfo (MemAvailable), or 16 GiB if unknown.
pub fn available_memory() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map(|kb| kb * 1024.0)
        .unwrap_or(16.0 * (1u64 << 30) as f64)
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    let bar = indicatif::ProgressBar::new(len);
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}
