//! Instructions per lattice update, counted exactly by running a few steps of this very binary
//! under valgrind's cachegrind (`--cache-sim=no`) and differencing two step counts, so that
//! start-up and allocation cancel. Hardware counters would be cheaper but are often absent in
//! virtual machines; valgrind needs nothing but itself. Valgrind does not emulate AVX-512, so
//! the count is for the kernel the CPU reports under valgrind (AVX2 on an AVX-512 machine); the
//! instance used is recorded with the count.

use super::BenchError;
use serde::Serialize;
use solver::fluid::stream_collide::Isa;
use solver::fluid::{Bgk, CollisionOperator, Fluid, Kbc, Mrt, Sides, Trt};
use solver::Real;
use std::process::Command;

/// Environment variable through which the parent asks a child `lbdem bench` to run
/// `precision:operator:n:steps` and exit.
pub const PROBE_ENV: &str = "LBDEM_BENCH_INSTRUCTION_PROBE";

/// Steps of the two child runs whose difference is counted.
const STEPS: [usize; 2] = [2, 10];

/// One count.
#[derive(Clone, Debug, Serialize)]
pub struct InstructionCount {
    pub operator: String,
    pub precision: String,
    pub nx: usize,
    pub ny: usize,
    /// Instructions per node update of `Fluid::step` on one thread (None if not measured).
    pub instructions_per_update: Option<f64>,
    /// Instructions per cycle of the same steps on the CPU itself, from the hardware counters
    /// (`perf stat`), when they can be read (None otherwise: valgrind counts no cycles).
    pub instructions_per_cycle: Option<f64>,
    /// Kernel instance that ran under valgrind.
    pub isa: Option<String>,
    /// Why there is no count, if there is none.
    pub note: Option<String>,
}

/// The operators by name, with the relaxation rates the timed runs use.
pub fn operator<T: Real>(name: &str) -> CollisionOperator<T> {
    let tau = 0.8;
    match name {
        "trt" => CollisionOperator::Trt(Trt::new(tau, 3.0 / 16.0)),
        "mrt" => CollisionOperator::Mrt(Mrt::new(tau, 1.64, 1.54, Mrt::<T>::s_q_from_magic(tau, 3.0 / 16.0))),
        "kbc" => CollisionOperator::Kbc(Kbc::new(tau)),
        _ => CollisionOperator::Bgk(Bgk::new(tau)),
    }
}

/// In a child started by [`count`]: runs the requested steps, prints the kernel instance and
/// returns true. Returns false when no probe was requested.
pub fn run_child_if_requested() -> Result<bool, BenchError> {
    let Ok(spec) = std::env::var(PROBE_ENV) else {
        return Ok(false);
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || BenchError::Probe(format!("{PROBE_ENV}={spec:?}: expected precision:operator:n:steps"));
    if parts.len() != 4 {
        return Err(bad());
    }
    let n: usize = parts[2].parse().map_err(|_| bad())?;
    let steps: usize = parts[3].parse().map_err(|_| bad())?;
    match parts[0] {
        "f32" => child::<f32>(parts[1], n, steps)?,
        "f64" => child::<f64>(parts[1], n, steps)?,
        _ => return Err(bad()),
    }
    println!("isa={}", Isa::detect().name());
    Ok(true)
}

fn child<T: Real>(op: &str, n: usize, steps: usize) -> Result<(), BenchError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(|e| BenchError::Probe(e.to_string()))?;
    let mut fluid = Fluid::<T>::new(n, n, operator::<T>(op), &Sides::periodic(), None, None);
    pool.install(|| (0..steps).try_for_each(|_| fluid.step())).map_err(|e| BenchError::Diverged(e.to_string()))
}

/// Whether valgrind can be started.
pub fn valgrind_available() -> bool {
    Command::new("valgrind").arg("--version").output().map(|o| o.status.success()).unwrap_or(false)
}

/// Counts instructions per update of `precision`/`operator` at `n × n` (one thread), and
/// instructions per cycle when `cycles` (the hardware counters work, see [`cycle_counter`]).
pub fn count(precision: &str, operator: &str, n: usize, cycles: bool) -> InstructionCount {
    let mut result = InstructionCount {
        operator: operator.into(),
        precision: precision.into(),
        nx: n,
        ny: n,
        instructions_per_update: None,
        instructions_per_cycle: None,
        isa: None,
        note: None,
    };
    match count_inner(precision, operator, n) {
        Ok((ipu, isa)) => {
            result.instructions_per_update = Some(ipu);
            result.isa = Some(isa);
        }
        Err(e) => result.note = Some(e),
    }
    if cycles {
        match per_cycle(precision, operator, n) {
            Ok(ipc) => result.instructions_per_cycle = Some(ipc),
            Err(e) => result.note = Some(result.note.map(|n| format!("{n}; {e}")).unwrap_or(e)),
        }
    }
    result
}

/// This binary, as the children are started from.
fn executable() -> Result<std::path::PathBuf, String> {
    // /proc/<pid>/exe still opens this binary if a rebuild has replaced the file meanwhile.
    let proc_exe = std::path::PathBuf::from(format!("/proc/{}/exe", std::process::id()));
    if proc_exe.exists() {
        Ok(proc_exe)
    } else {
        std::env::current_exe().map_err(|e| format!("cannot find the running executable: {e}"))
    }
}

/// The hardware counters of `perf stat`: Ok(how they are read) when user-space cycles and
/// instructions both count on this machine, else Err(why not) — virtual machines often
/// expose no performance-monitoring unit.
pub fn cycle_counter() -> Result<String, String> {
    let out = Command::new("perf")
        .args(["stat", "-x,", "-e", "cycles:u,instructions:u", "--", "true"])
        .output()
        .map_err(|e| format!("instructions per cycle not counted: perf cannot be started ({e})"))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    match parse_perf(&stderr) {
        Some(_) => Ok("instructions per cycle from `perf stat -e cycles:u,instructions:u` (hardware counters), \
                       differenced over the same two step counts as the valgrind count"
            .into()),
        None => Err(format!(
            "instructions per cycle not counted: `perf stat -e cycles:u,instructions:u` reads no counters here ({})",
            stderr.lines().find(|l| l.contains("cycles")).unwrap_or("no cycles line").trim()
        )),
    }
}

/// (cycles, instructions) of `perf stat -x,` output, when both were counted.
fn parse_perf(stderr: &str) -> Option<(f64, f64)> {
    let (mut cycles, mut instructions) = (None, None);
    for l in stderr.lines() {
        let f: Vec<&str> = l.split(',').collect();
        if f.len() < 3 {
            continue;
        }
        let v = f[0].trim().parse::<f64>().ok();
        if f[2].starts_with("cycles") {
            cycles = v;
        } else if f[2].starts_with("instructions") {
            instructions = v;
        }
    }
    Some((cycles?, instructions?))
}

/// Instructions per cycle of the probe's steps on one thread, from the hardware counters.
fn per_cycle(precision: &str, operator: &str, n: usize) -> Result<f64, String> {
    let exe = executable()?;
    let mut totals = [(0.0, 0.0); 2];
    for (k, steps) in STEPS.iter().enumerate() {
        let out = Command::new("perf")
            .args(["stat", "-x,", "-e", "cycles:u,instructions:u", "--"])
            .arg(&exe)
            .arg("bench")
            .env(PROBE_ENV, format!("{precision}:{operator}:{n}:{steps}"))
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .map_err(|e| format!("cannot run perf: {e}"))?;
        totals[k] = parse_perf(&String::from_utf8_lossy(&out.stderr)).ok_or("perf counted no cycles")?;
    }
    Ok((totals[1].1 - totals[0].1) / (totals[1].0 - totals[0].0))
}

fn count_inner(precision: &str, operator: &str, n: usize) -> Result<(f64, String), String> {
    let exe = executable()?;
    let mut totals = [0.0; 2];
    let mut isa = String::new();
    for (k, steps) in STEPS.iter().enumerate() {
        let out = Command::new("valgrind")
            .args(["--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null"])
            .arg(&exe)
            .arg("bench")
            .env(PROBE_ENV, format!("{precision}:{operator}:{n}:{steps}"))
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .map_err(|e| format!("cannot run valgrind: {e}"))?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() {
            let tail: String = stderr.lines().rev().take(3).collect::<Vec<_>>().join(" | ");
            return Err(format!("valgrind run failed ({}): {tail}", out.status));
        }
        totals[k] = parse_refs(&stderr).ok_or("no \"I refs\" line in valgrind's output")?;
        isa = String::from_utf8_lossy(&out.stdout)
            .lines()
            .find_map(|l| l.strip_prefix("isa=").map(str::to_string))
            .unwrap_or_else(|| "unknown".into());
    }
    let updates = ((STEPS[1] - STEPS[0]) * n * n) as f64;
    Ok(((totals[1] - totals[0]) / updates, isa))
}

/// The `I   refs: 12,345` total of a cachegrind summary.
fn parse_refs(stderr: &str) -> Option<f64> {
    stderr.lines().find_map(|l| {
        let body = l.rsplit("==").next()?.trim_start();
        let rest = body.strip_prefix('I')?.trim_start().strip_prefix("refs:")?;
        rest.trim().replace(',', "").parse::<f64>().ok()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_total_of_a_cachegrind_summary() {
        let s = "==12== Cachegrind, a cache and branch-prediction profiler\n==12== \n==12== I   refs:      1,234,567\n";
        assert_eq!(parse_refs(s), Some(1_234_567.0));
        assert_eq!(parse_refs("==7== I refs: 42"), Some(42.0));
        assert_eq!(parse_refs("nothing"), None);
    }

    #[test]
    fn reads_cycles_and_instructions_of_perf_stat_and_refuses_unsupported_counters() {
        let ok = "1200000,,cycles:u,1000,100.00,,\n3000000,,instructions:u,1000,100.00,2.50,insn per cycle\n";
        assert_eq!(parse_perf(ok), Some((1.2e6, 3.0e6)));
        let vm = "<not supported>,,cycles:u,0,100.00,,\n<not supported>,,instructions:u,0,100.00,,\n";
        assert_eq!(parse_perf(vm), None);
    }
}
