//! What `performance.json` holds: the runs, ceilings, overheads, targets and the machine.

use super::*;

/// One timed configuration of the fluid step.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    pub operator: String,
    pub precision: String,
    pub threads: usize,
    pub nx: usize,
    pub ny: usize,
    /// Median over the rounds.
    pub mlups: f64,
    pub mlups_min: f64,
    pub mlups_max: f64,
    pub samples: usize,
    /// Median share of the run's thread time the process got on a CPU (1 on an idle machine;
    /// lower when other jobs took the cores, which lowers the MLUPS too).
    pub cpu_share: f64,
    pub bytes_per_update: f64,
    /// `mlups / (ceiling bandwidth at this thread count / bytes_per_update)`.
    pub fraction_of_ceiling: f64,
    /// "cache-resident", "memory-bound" or "sweep".
    pub role: String,
    /// Kernel instance and store kind `Fluid::step` chose.
    pub isa: String,
    pub stores: String,
    /// Its software prefetch distance (cache lines of one population ahead).
    pub prefetch_lines: usize,
}

/// The bandwidth a thread count's ceiling is computed from.
#[derive(Clone, Debug, Serialize)]
pub struct Ceiling {
    pub threads: usize,
    pub bandwidth_gbs: f64,
    /// Which measurement it is ("copy", "copy_nt", "triad", "triad_nt").
    pub basis: String,
    pub mlups_f64: f64,
    pub mlups_f32: f64,
}

/// "Model only what a scene requires", measured: the bare kernel (`stream_collide` between two
/// buffers) against a run assembled from a scene without particles, both without and with a
/// body force (BGK). The scene must cost what its kernel costs; the body force, only its term.
///
/// The MLUPS are medians; the ratios are of the fastest samples, because on a shared machine
/// interference only ever slows a sample down (samples of one probe spread by 2–4× here), so
/// the fastest one is the best estimate of what the code itself costs. The median ratios are
/// kept alongside.
#[derive(Clone, Debug, Serialize)]
pub struct Overhead {
    pub precision: String,
    pub nx: usize,
    pub ny: usize,
    pub threads: usize,
    pub samples: usize,
    pub bare_kernel_mlups: f64,
    pub scene_mlups: f64,
    pub bare_kernel_forced_mlups: f64,
    pub scene_with_body_force_mlups: f64,
    /// scene / bare kernel, without body force (fastest samples).
    pub scene_vs_bare: f64,
    /// scene / bare kernel, both with the body force (fastest samples).
    pub forced_scene_vs_forced_bare: f64,
    /// The price of the forcing term: bare kernel with it / without it (fastest samples).
    pub forcing_term_cost: f64,
    /// The same three ratios from the medians.
    pub median_ratios: [f64; 3],
    pub cpu_share: f64,
}

/// One of the targets, evaluated on this run's numbers.
#[derive(Clone, Debug, Serialize)]
pub struct Target {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub comparator: String,
    pub passed: bool,
    pub note: String,
}

/// The machine the numbers belong to.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub threads: usize,
    /// Kernel instance the step uses on this CPU.
    pub isa: String,
    /// Last-level cache as the OS reports it (virtual machines may report the host's).
    pub l3_cache: Option<String>,
    /// Linux's transparent huge page mode ("always", "madvise", "never"); population buffers
    /// ask for huge pages, which "madvise" and "always" grant.
    pub huge_pages: Option<String>,
    pub load_average_before: Option<[f64; 3]>,
    pub load_average_after: Option<[f64; 3]>,
}

/// Everything `performance.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub quick: bool,
    pub provenance: crate::provenance::Provenance,
    pub machine: Machine,
    /// Median STREAM-like bandwidths (GB/s), keyed `<op>_<threads>t`.
    pub bandwidth_gbs: BTreeMap<String, f64>,
    /// Median share of the measurement's thread time spent on a CPU, same keys.
    pub bandwidth_cpu_share: BTreeMap<String, f64>,
    /// Bytes of each STREAM array.
    pub bandwidth_array_bytes: usize,
    pub ceilings: Vec<Ceiling>,
    pub runs: Vec<Run>,
    pub instructions: Vec<InstructionCount>,
    pub overheads: Vec<Overhead>,
    /// Each operator at the memory-bound size with and without the kernel's software prefetch.
    pub prefetch: Vec<prefetch::PrefetchRow>,
    /// The coupled scenes against the bare kernel at their size, per pool.
    pub coupled: Vec<coupled::CoupledScene>,
    /// A shear wave's decay in f64, f32 and 16-bit storage at several amplitudes.
    pub storage_accuracy: Vec<super::half::StorageAccuracy>,
    /// [`coupled::COST_DISCS`] discs in the DKT domain, part by part, on all threads.
    pub disc_cost: Option<coupling_cost::PartCost>,
    /// Whether instructions per cycle could be counted, and how (or why not).
    pub cycle_counter: String,
    pub targets: Vec<Target>,
    /// The competitor's own report (`--compare lbmpy`), when it ran.
    pub competitor: Option<CompetitorReport>,
    /// Whether the comparison ran, and if not why and how to run it.
    pub competitor_note: String,
    /// lbdem's BGK step against the competitor's fastest variant, per size, precision and threads.
    pub comparison: Vec<ComparisonRow>,
    pub wall_seconds: f64,
}

impl BenchReport {
    /// The run of a configuration, if measured.
    pub fn run(&self, operator: &str, precision: &str, threads: usize, n: usize) -> Option<&Run> {
        self.runs
            .iter()
            .find(|r| r.operator == operator && r.precision == precision && r.threads == threads && r.nx == n)
    }

    /// Whether every target holds.
    pub fn passed(&self) -> bool {
        self.targets.iter().all(|t| t.passed)
    }
}

/// The one-minute, five-minute and fifteen-minute load averages, where Linux tells.
pub(super) fn load_average() -> Option<[f64; 3]> {
    let s = std::fs::read_to_string("/proc/loadavg").ok()?;
    let v: Vec<f64> = s.split_whitespace().take(3).filter_map(|x| x.parse().ok()).collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// The bracketed choice of `/sys/kernel/mm/transparent_hugepage/enabled`, e.g. "madvise".
fn huge_page_mode() -> Option<String> {
    let s = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled").ok()?;
    let (_, rest) = s.split_once('[')?;
    rest.split_once(']').map(|(mode, _)| mode.to_string())
}

/// The machine the bench runs on (load averages filled by the caller).
pub(super) fn machine(threads: usize) -> Machine {
    let cpu = crate::provenance::cpu_model();
    let l3_cache =
        std::fs::read_to_string("/sys/devices/system/cpu/cpu0/cache/index3/size").ok().map(|s| s.trim().to_string());
    Machine {
        cpu,
        threads,
        isa: solver::fluid::stream_collide::Isa::detect().name().to_string(),
        l3_cache,
        huge_pages: huge_page_mode(),
        load_average_before: None,
        load_average_after: None,
    }
}
