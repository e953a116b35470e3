//! `lbdem bench`: this machine's memory bandwidth and the fluid step's MLUPS, in one run, as
//! ratios against the bandwidth ceiling.
//!
//! D2Q9 moves 9 reads and 9 writes per node update: 144 B in f64, 72 B in f32, 36 B in f16 (STREAM's
//! convention: the write-allocate read of ordinary stores is not counted, neither here nor in
//! the bandwidth). The ceiling at t threads is the best measured STREAM-like bandwidth at t
//! threads (copy or triad, ordinary or non-temporal stores, whichever is highest) divided by
//! those bytes. Every figure is a median over rounds taken after a warm-up round, and the
//! probes of a group take their samples in turn, so that load on a shared machine touches all
//! of them alike.
//!
//! With `--compare lbmpy`, lbmpy's generated D2Q9 SRT kernel is timed by
//! `benches/competitors/lbmpy/run.py` (its own venv) right after lbdem's kernels, on the same
//! sizes, precisions and thread counts, and set beside lbdem's BGK step against the same ceilings
//! (see [`competitor`]).
//!
//! Each operator is also timed at the memory-bound size without the kernel's software
//! prefetch, beside the default ([`prefetch`]).
//!
//! The coupled scenes (the paper's settling and DKT scenes) are timed against the bare kernel
//! at their own size, and 100 discs in the DKT domain part by part ([`coupled`]); the
//! instructions per update are counted under valgrind, and per cycle where `perf stat` reads
//! hardware counters ([`instructions`]). The targets are the ([`targets`]).
//!
//! Writes `DIR/performance.json`, `DIR/performance.png` (MLUPS against domain size with the
//! ceilings) and `DIR/sections/performance.md` (appended to `DIR/README.md`).

pub mod bandwidth;
pub mod competitor;
pub mod coupled;
pub mod coupling_cost;
pub mod discs;
pub mod half;
pub mod instructions;
mod output;
pub mod prefetch;
pub mod probe;
mod results;
pub mod targets;
pub use results::*;

use crate::report::ReportError;
use bandwidth::{StreamArrays, StreamOp};
use competitor::{ComparisonRow, Competitor, CompetitorReport};
use instructions::InstructionCount;
use probe::{
    median, round_robin, shear_wave_fluid, BareKernelProbe, FluidProbe, Probe, Samples, SceneProbe, StreamProbe,
};
use rayon::ThreadPool;
use serde::Serialize;
use solver::fluid::stream_collide::KernelConfig;
use solver::fluid::Layout;
use solver::Real;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::time::Instant;

/// What can stop a benchmark.
#[derive(Debug)]
pub enum BenchError {
    Io(std::io::Error),
    Report(ReportError),
    /// A timed run diverged (a kernel bug: the benchmark fields are gentle).
    Diverged(String),
    /// The benchmark scene was refused or assembled wrongly.
    Scene(String),
    /// A thread pool or an instruction-count child could not be set up.
    Probe(String),
}

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BenchError::Io(e) => write!(f, "benchmark I/O error: {e}"),
            BenchError::Report(e) => write!(f, "{e}"),
            BenchError::Diverged(m) => write!(f, "a benchmark run diverged: {m}"),
            BenchError::Scene(m) => write!(f, "benchmark scene: {m}"),
            BenchError::Probe(m) => write!(f, "benchmark set-up: {m}"),
        }
    }
}

impl std::error::Error for BenchError {}

impl From<std::io::Error> for BenchError {
    fn from(e: std::io::Error) -> Self {
        BenchError::Io(e)
    }
}

impl From<ReportError> for BenchError {
    fn from(e: ReportError) -> Self {
        BenchError::Report(e)
    }
}

/// Bytes per node update in the byte model (9 reads + 9 writes).
pub fn bytes_per_update(precision: &str) -> f64 {
    match precision {
        "f16" => 36.0,
        "f32" => 72.0,
        _ => 144.0,
    }
}

/// Sizes and repetitions.
struct Settings {
    cache_n: usize,
    memory_n: usize,
    sweep: Vec<usize>,
    warmup: usize,
    rounds: usize,
    /// Seconds per kernel sample.
    target: f64,
    stream_bytes: usize,
}

impl Settings {
    fn new(quick: bool) -> Self {
        if quick {
            Self {
                cache_n: 256,
                memory_n: 1024,
                sweep: vec![64, 256, 1024],
                warmup: 1,
                rounds: 3,
                target: 0.03,
                stream_bytes: 64 << 20,
            }
        } else {
            Self {
                cache_n: 256,
                memory_n: 2048,
                sweep: vec![64, 128, 256, 512, 1024, 2048],
                warmup: 1,
                rounds: 15,
                target: 0.1,
                stream_bytes: 256 << 20,
            }
        }
    }
}

const OPERATORS: [&str; 4] = ["bgk", "trt", "mrt", "kbc"];

fn pool(threads: usize) -> Result<ThreadPool, BenchError> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| BenchError::Probe(e.to_string()))
}

/// Raw samples of a group, before the ceilings are known.
struct Timed {
    operator: String,
    precision: String,
    threads: usize,
    n: usize,
    role: &'static str,
    samples: Samples,
}

/// Samples of the STREAM-like probes, keyed (op, threads).
type StreamSamples = BTreeMap<(&'static str, usize), Samples>;

/// Times the three operators at `n × n` on each pool, interleaved with `streams` if given.
fn operator_group<T: Real>(
    n: usize,
    role: &'static str,
    pools: &[(usize, &ThreadPool)],
    streams: Option<&RefCell<StreamArrays>>,
    s: &Settings,
    stream_samples: &mut StreamSamples,
) -> Result<Vec<Timed>, BenchError> {
    let mut fluids = Vec::new();
    let mut labels = Vec::new();
    for op in OPERATORS {
        let fluid = shear_wave_fluid::<T>(n, instructions::operator::<T>(op), None);
        for &(threads, pool) in pools {
            fluids.push(FluidProbe::<T>::new(fluid.clone(), pool, s.target));
            labels.push((op, threads));
        }
    }
    let probes = fluids.iter_mut().map(|f| f as &mut dyn Probe).collect();
    timed_group(probes, &labels, T::NAME, n, role, pools, streams, s, stream_samples)
}

/// Samples `probes` (labelled (operator, threads)) round by round, interleaved with `streams`
/// on each pool if given, whose samples go to `stream_samples`.
#[allow(clippy::too_many_arguments)]
fn timed_group(
    mut probes: Vec<&mut dyn Probe>,
    labels: &[(&'static str, usize)],
    precision: &str,
    n: usize,
    role: &'static str,
    pools: &[(usize, &ThreadPool)],
    streams: Option<&RefCell<StreamArrays>>,
    s: &Settings,
    stream_samples: &mut StreamSamples,
) -> Result<Vec<Timed>, BenchError> {
    let mut stream_probes = Vec::new();
    if let Some(arrays) = streams {
        for op in StreamOp::ALL {
            for &(threads, pool) in pools {
                stream_probes.push((op.key(), threads, StreamProbe { arrays, op, pool }));
            }
        }
    }
    let keys: Vec<(&'static str, usize)> = stream_probes.iter().map(|&(k, t, _)| (k, t)).collect();
    let mut all: Vec<&mut dyn Probe> = probes.iter_mut().map(|p| &mut **p as &mut dyn Probe).collect();
    all.extend(stream_probes.iter_mut().map(|(_, _, p)| p as &mut dyn Probe));
    let samples = round_robin(&mut all, s.warmup, s.rounds)?;
    let mut out = Vec::new();
    for (k, v) in samples.into_iter().enumerate() {
        if k < labels.len() {
            let (op, threads) = labels[k];
            out.push(Timed { operator: op.into(), precision: precision.into(), threads, n, role, samples: v });
        } else {
            let e = stream_samples.entry(keys[k - labels.len()]).or_default();
            e.values.extend(v.values);
            e.cpu_share.extend(v.cpu_share);
        }
    }
    Ok(out)
}

/// BGK at each sweep size not timed already, on each pool.
fn sweep_group<T: Real>(n: usize, pools: &[(usize, &ThreadPool)], s: &Settings) -> Result<Vec<Timed>, BenchError> {
    let fluid = shear_wave_fluid::<T>(n, instructions::operator::<T>("bgk"), None);
    let mut fluids: Vec<FluidProbe<T>> =
        pools.iter().map(|&(_, pool)| FluidProbe::<T>::new(fluid.clone(), pool, s.target)).collect();
    let mut probes: Vec<&mut dyn Probe> = fluids.iter_mut().map(|f| f as &mut dyn Probe).collect();
    let samples = round_robin(&mut probes, s.warmup, s.rounds)?;
    Ok(samples
        .into_iter()
        .zip(pools)
        .map(|(v, &(threads, _))| Timed {
            operator: "bgk".into(),
            precision: T::NAME.into(),
            threads,
            n,
            role: "sweep",
            samples: v,
        })
        .collect())
}

fn overhead_group<T: Real>(n: usize, threads: usize, pool: &ThreadPool, s: &Settings) -> Result<Overhead, BenchError> {
    let tau = 0.8;
    // Differences of a few per cent on a shared machine: many short samples.
    let target = 0.5 * s.target;
    let mut bare = BareKernelProbe::<T>::new(n, tau, false, pool, target);
    let mut scene = SceneProbe::<T>::new(n, tau, false, pool, target)?;
    let mut bare_forced = BareKernelProbe::<T>::new(n, tau, true, pool, target);
    let mut scene_forced = SceneProbe::<T>::new(n, tau, true, pool, target)?;
    let mut probes: Vec<&mut dyn Probe> = vec![&mut bare, &mut scene, &mut bare_forced, &mut scene_forced];
    let v = round_robin(&mut probes, s.warmup, 3 * s.rounds)?;
    let m: Vec<f64> = v.iter().map(|x| median(&x.values)).collect();
    let b: Vec<f64> = v.iter().map(|x| x.values.iter().copied().fold(0.0, f64::max)).collect();
    let share: Vec<f64> = v.iter().flat_map(|x| x.cpu_share.iter().copied()).collect();
    Ok(Overhead {
        precision: T::NAME.into(),
        nx: n,
        ny: n,
        threads,
        samples: v[0].values.len(),
        bare_kernel_mlups: m[0],
        scene_mlups: m[1],
        bare_kernel_forced_mlups: m[2],
        scene_with_body_force_mlups: m[3],
        scene_vs_bare: b[1] / b[0],
        forced_scene_vs_forced_bare: b[3] / b[2],
        forcing_term_cost: b[2] / b[0],
        median_ratios: [m[1] / m[0], m[3] / m[2], m[2] / m[0]],
        cpu_share: median(&share),
    })
}

fn progress(msg: &str, started: &Instant) {
    eprintln!("[{:6.1} s] {msg}", started.elapsed().as_secs_f64());
}

/// Runs the benchmark and writes `out/performance.json`, `out/performance.png` and
/// `out/sections/performance.md`. `quick` is a short smoke variant (smaller memory-bound size,
/// fewer rounds).
///
/// `compare` also times a competitor right after lbdem's own kernels (see [`competitor`]); when
/// it cannot run, the report says why instead.
///
/// When started by [`instructions::count`] as a valgrind child, runs the requested steps and
/// exits the process instead.
pub fn run_bench(quick: bool, compare: Option<Competitor>, out: &Path) -> Result<BenchReport, BenchError> {
    if instructions::run_child_if_requested()? {
        std::process::exit(0);
    }
    let started = Instant::now();
    let recorder = crate::provenance::Recorder::start_named(if quick { "quick" } else { "default" });
    let s = Settings::new(quick);
    let all = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let mut machine = results::machine(all);
    machine.load_average_before = results::load_average();
    let one_pool = pool(1)?;
    let all_pool = pool(all)?;
    let mut pools: Vec<(usize, &ThreadPool)> = vec![(1, &one_pool)];
    if all > 1 {
        pools.push((all, &all_pool));
    }
    progress(
        &format!("STREAM arrays: 3 × {} MiB; sizes {}² and {}²", s.stream_bytes >> 20, s.cache_n, s.memory_n),
        &started,
    );
    let arrays = RefCell::new(StreamArrays::new(s.stream_bytes));
    let mut stream_samples = StreamSamples::new();
    let mut timed = Vec::new();
    for precision in ["f64", "f32"] {
        for (n, role, streams) in [(s.cache_n, "cache-resident", None), (s.memory_n, "memory-bound", Some(&arrays))] {
            progress(
                &format!(
                    "{precision} {n}²: BGK, TRT, MRT on 1 and {all} threads{}",
                    if streams.is_some() { ", with bandwidth" } else { "" }
                ),
                &started,
            );
            let group = if precision == "f32" {
                operator_group::<f32>(n, role, &pools, streams, &s, &mut stream_samples)?
            } else {
                operator_group::<f64>(n, role, &pools, streams, &s, &mut stream_samples)?
            };
            timed.extend(group);
        }
    }
    for (n, role, streams) in [(s.cache_n, "cache-resident", None), (s.memory_n, "memory-bound", Some(&arrays))] {
        progress(&format!("f16 storage {n}²: BGK, TRT, MRT, KBC on 1 and {all} threads"), &started);
        timed.extend(half::operator_group(n, role, &pools, streams, &s, &mut stream_samples)?);
    }
    drop(arrays);
    for precision in ["f64", "f32"] {
        for &n in s.sweep.iter().filter(|&&n| n != s.cache_n && n != s.memory_n) {
            progress(&format!("sweep {precision} {n}²"), &started);
            let group = if precision == "f32" {
                sweep_group::<f32>(n, &pools, &s)?
            } else {
                sweep_group::<f64>(n, &pools, &s)?
            };
            timed.extend(group);
        }
    }
    let (competitor, competitor_note) = match compare {
        None => (
            None,
            format!(
                "not run: started without `--compare lbmpy` (set up once with `{}`, then `lbdem bench --compare lbmpy`)",
                competitor::LBMPY_SETUP
            ),
        ),
        Some(Competitor::Lbmpy) => {
            progress(
                &format!("lbmpy (run.py): {}² and {}², f64 and f32, 1 and {all} threads", s.cache_n, s.memory_n),
                &started,
            );
            let threads: Vec<usize> = pools.iter().map(|&(t, _)| t).collect();
            let request = competitor::LbmpyRequest {
                sizes: &[s.cache_n, s.memory_n],
                precisions: &["f64", "f32"],
                threads: &threads,
                warmup: s.warmup,
                rounds: s.rounds,
                target_seconds: s.target,
                timeout: std::time::Duration::from_secs(if quick { 900 } else { 3600 }),
            };
            match competitor::run_lbmpy(&request) {
                Ok(r) => {
                    let note = format!(
                        "ran: lbmpy {} / pystencils {}, {} timed variant runs, {} errors, in {:.0} s",
                        r.lbmpy_version.as_deref().unwrap_or("?"),
                        r.pystencils_version.as_deref().unwrap_or("?"),
                        r.runs.len(),
                        r.errors.len(),
                        r.wall_seconds
                    );
                    progress(&note, &started);
                    (Some(r), note)
                }
                Err(note) => {
                    progress(&format!("lbmpy comparison {note}"), &started);
                    (None, note)
                }
            }
        }
    };
    let mut overheads = Vec::new();
    for n in [s.cache_n, s.memory_n] {
        for &(threads, pool) in &pools {
            progress(&format!("bare kernel against scene steps, f64 {n}², {threads} thread(s)"), &started);
            overheads.push(overhead_group::<f64>(n, threads, pool, &s)?);
        }
    }
    progress(&format!("f64 {}²: each operator with and without the software prefetch", s.memory_n), &started);
    let prefetch = prefetch::measure(s.memory_n, &pools, s.rounds.min(9), s.target)?;
    progress("a shear wave's decay in f64, f32 and f16 storage", &started);
    let storage_accuracy = half::storage_accuracy(if quick { 32 } else { 64 }, &half::AMPLITUDES)?;
    let coupled = coupled::measure(&pools, s.rounds, 0.5 * s.target, &|m| progress(m, &started))?;
    progress(&format!("coupling cost of {} discs in the DKT domain, {all} thread(s)", coupled::COST_DISCS), &started);
    let part_cost = coupled::disc_cost(&all_pool, if quick { 20 } else { 100 })?;
    let disc_cost = discs::measure(quick, &|m| progress(m, &started))?;
    discs::write(&disc_cost, &recorder.finish(), out)?;
    let mut instructions = Vec::new();
    let cycles = instructions::cycle_counter();
    let cycle_counter = match &cycles {
        Ok(how) | Err(how) => how.clone(),
    };
    if instructions::valgrind_available() {
        let which: Vec<(&str, &str)> = if quick {
            vec![("f64", "bgk")]
        } else {
            ["f64", "f32"].iter().flat_map(|p| OPERATORS.iter().map(move |o| (*p, *o))).collect()
        };
        for (p, o) in which {
            progress(&format!("instructions per update under valgrind: {p} {o} {}²", s.cache_n), &started);
            instructions.push(instructions::count(p, o, s.cache_n, cycles.is_ok()));
        }
    } else {
        instructions.push(InstructionCount {
            operator: "bgk".into(),
            precision: "f64".into(),
            nx: s.cache_n,
            ny: s.cache_n,
            instructions_per_update: None,
            instructions_per_cycle: None,
            isa: None,
            note: Some("valgrind is not installed; instructions per update were not counted".into()),
        });
    }

    // Bandwidth medians and ceilings.
    let mut bandwidth_gbs = BTreeMap::new();
    let mut bandwidth_cpu_share = BTreeMap::new();
    let mut ceilings = Vec::new();
    for &(threads, _) in &pools {
        let mut best = ("", 0.0f64);
        for op in StreamOp::ALL {
            let samples = stream_samples.get(&(op.key(), threads));
            let m = median(samples.map(|s| s.values.as_slice()).unwrap_or(&[]));
            bandwidth_gbs.insert(format!("{}_{threads}t", op.key()), m);
            let share = median(samples.map(|s| s.cpu_share.as_slice()).unwrap_or(&[]));
            bandwidth_cpu_share.insert(format!("{}_{threads}t", op.key()), share);
            if m > best.1 {
                best = (op.key(), m);
            }
        }
        ceilings.push(Ceiling {
            threads,
            bandwidth_gbs: best.1,
            basis: best.0.to_string(),
            mlups_f64: best.1 * 1e3 / bytes_per_update("f64"),
            mlups_f32: best.1 * 1e3 / bytes_per_update("f32"),
        });
    }
    let runs = timed
        .into_iter()
        .map(|t| {
            let bytes = bytes_per_update(&t.precision);
            let ceiling = ceilings.iter().find(|c| c.threads == t.threads).map(|c| c.bandwidth_gbs * 1e3 / bytes);
            let mlups = median(&t.samples.values);
            let layout = Layout::new(t.n, t.n);
            let config = if t.precision == "f16" {
                solver::fluid::half_storage::config(&layout)
            } else if t.precision == "f32" {
                KernelConfig::auto::<f32>(&layout)
            } else {
                KernelConfig::auto::<f64>(&layout)
            };
            Run {
                operator: t.operator,
                precision: t.precision,
                threads: t.threads,
                nx: t.n,
                ny: t.n,
                mlups,
                mlups_min: t.samples.values.iter().copied().fold(f64::INFINITY, f64::min),
                mlups_max: t.samples.values.iter().copied().fold(0.0, f64::max),
                samples: t.samples.values.len(),
                cpu_share: median(&t.samples.cpu_share),
                bytes_per_update: bytes,
                fraction_of_ceiling: ceiling.map(|c| mlups / c).unwrap_or(f64::NAN),
                role: t.role.into(),
                isa: config.isa.name().into(),
                stores: config.stores.name().into(),
                prefetch_lines: config.prefetch_lines,
            }
        })
        .collect::<Vec<Run>>();
    let comparison = competitor
        .as_ref()
        .map(|c| {
            competitor::comparison_rows(
                &runs,
                &ceilings,
                c,
                &[(s.cache_n, "cache-resident"), (s.memory_n, "memory-bound")],
            )
        })
        .unwrap_or_default();
    machine.load_average_after = results::load_average();
    let mut report = BenchReport {
        quick,
        provenance: recorder.finish(),
        machine,
        bandwidth_gbs,
        bandwidth_cpu_share,
        bandwidth_array_bytes: s.stream_bytes,
        ceilings,
        runs,
        instructions,
        overheads,
        prefetch,
        storage_accuracy,
        coupled,
        disc_cost: Some(part_cost),
        cycle_counter,
        targets: Vec::new(),
        competitor,
        competitor_note,
        comparison,
        wall_seconds: 0.0,
    };
    report.targets = targets::targets(&report, s.cache_n, s.memory_n);
    report.wall_seconds = started.elapsed().as_secs_f64();
    progress("writing performance.json, performance.png and sections/performance.md", &started);
    output::write(&report, s.cache_n, s.memory_n, out)?;
    Ok(report)
}

/// `lbdem bench [--quick] [--compare lbmpy] [--out DIR]`: runs the benchmark, prints the targets and where the
/// files went. Missed targets are reported, not failed: they depend on the machine and its
/// load. Exit status 1 only when the benchmark itself could not run.
pub fn command(quick: bool, compare: Option<Competitor>, out: &Path) -> crate::commands::Outcome {
    use crate::commands::Outcome;
    match run_bench(quick, compare, out) {
        Ok(r) => {
            for t in &r.targets {
                let cmp = if t.comparator == "<=" { "≤" } else { "≥" };
                println!("{:4}  {}: {:.3} ({cmp} {})", if t.passed { "ok" } else { "MISS" }, t.name, t.value, t.limit);
            }
            if compare.is_some() {
                println!("lbmpy comparison {}", r.competitor_note);
                for c in &r.comparison {
                    println!(
                        "      {} {}² {} thread(s): lbdem {:.1} MLUPS, lbmpy {:.1} MLUPS ({}), lbdem / lbmpy {:.2}",
                        c.precision,
                        c.n,
                        c.threads,
                        c.lbdem_mlups,
                        c.lbmpy_mlups,
                        c.lbmpy_variant.as_deref().unwrap_or("—"),
                        c.ratio
                    );
                }
            }
            println!(
                "{} of {} targets hold; wrote {}, {} and the performance section of {}",
                r.targets.iter().filter(|t| t.passed).count(),
                r.targets.len(),
                out.join(output::BENCH_DIR).join("performance.json").display(),
                out.join(output::BENCH_DIR).join("performance.png").display(),
                out.join("README.md").display()
            );
            Outcome::Success
        }
        Err(e) => {
            eprintln!("lbdem bench: {e}");
            Outcome::Failed
        }
    }
}
