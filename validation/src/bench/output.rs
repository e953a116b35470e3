//! The benchmark's files: `performance.json`, the chart and the README section.

use super::{BenchError, BenchReport};
use crate::report::{write_json, write_readme, write_section, Line, LineChart, LineStyle};
use std::path::Path;

fn fmt(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

/// Where the benchmark writes, inside the report directory.
pub const BENCH_DIR: &str = "bench";

/// Writes `bench/performance.json`, `bench/performance.png` and `sections/performance.md` into `out`.
pub fn write(r: &BenchReport, cache_n: usize, memory_n: usize, out: &Path) -> Result<(), BenchError> {
    write_json(&out.join(BENCH_DIR).join("performance.json"), r)?;
    chart(r).render_png(&out.join(BENCH_DIR).join("performance.png"))?;
    write_section(out, "performance", "Performance", &section(r, cache_n, memory_n))?;
    // Re-render the README from the cases already on disk, so the section shows at once.
    write_readme(out, &[], &[])?;
    Ok(())
}

fn chart(r: &BenchReport) -> LineChart {
    let mut chart =
        LineChart::new("D2Q9 fluid step (BGK, periodic box)", "domain side n (n × n nodes)", "MLUPS").log_x();
    for p in ["f64", "f32", "f16"] {
        let mut threads: Vec<usize> = r.runs.iter().map(|x| x.threads).collect();
        threads.sort_unstable();
        threads.dedup();
        for t in threads {
            let mut pts: Vec<(f64, f64)> = r
                .runs
                .iter()
                .filter(|x| x.operator == "bgk" && x.precision == p && x.threads == t)
                .map(|x| (x.nx as f64, x.mlups))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            chart = chart.lines_points(format!("{p}, {t} thread{}", if t == 1 { "" } else { "s" }), &x, &y);
        }
    }
    // The competitor's fastest variant at each size it ran, dashed beside lbdem's lines.
    if let Some(comp) = &r.competitor {
        for p in ["f64", "f32"] {
            let mut threads: Vec<usize> = comp.runs.iter().map(|x| x.threads).collect();
            threads.sort_unstable();
            threads.dedup();
            for t in threads {
                let mut sizes: Vec<usize> =
                    comp.runs.iter().filter(|x| x.precision == p && x.threads == t).map(|x| x.n).collect();
                sizes.sort_unstable();
                sizes.dedup();
                let pts: Vec<(f64, f64)> =
                    sizes.iter().filter_map(|&n| comp.best_run(n, p, t).map(|b| (n as f64, b.mlups_median))).collect();
                if pts.is_empty() {
                    continue;
                }
                let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
                let label = format!("{} best, {p}, {t} thread{}", comp.name, if t == 1 { "" } else { "s" });
                chart = chart.push(Line::new(label, &x, &y, LineStyle::LinesAndPoints).dashed());
            }
        }
    }
    for c in &r.ceilings {
        let s = if c.threads == 1 { "" } else { "s" };
        chart = chart
            .hline(c.mlups_f64, format!("f64 ceiling, {} thread{s} ({:.1} GB/s ÷ 144 B)", c.threads, c.bandwidth_gbs))
            .hline(c.mlups_f32, format!("f32 ceiling, {} thread{s} ({:.1} GB/s ÷ 72 B)", c.threads, c.bandwidth_gbs))
            .hline(
                c.bandwidth_gbs * 1e3 / super::bytes_per_update("f16"),
                format!("f16 ceiling, {} thread{s} ({:.1} GB/s ÷ 36 B)", c.threads, c.bandwidth_gbs),
            );
    }
    chart
}

fn section(r: &BenchReport, cache_n: usize, memory_n: usize) -> String {
    let m = &r.machine;
    let load = |l: Option<[f64; 3]>| l.map(|l| format!("{:.2}", l[0])).unwrap_or_else(|| "?".into());
    let mut s = String::new();
    s.push_str(&format!(
        "`lbdem bench{}` at commit `{}` on {} ({} threads, kernel instance `{}`, L3 reported as {}, transparent huge pages `{}`), in {:.0} s. \
         One-minute load average {} before and {} after: the machine may be shared, so every number is \
         the median of interleaved rounds, and \"CPU share\" is the median fraction of the run's thread \
         time the process actually got on a CPU (1 on an idle machine). Raw numbers: [bench/performance.json](bench/performance.json).\n\n",
        if r.quick { " --quick" } else { "" },
        r.provenance.build.short(),
        m.cpu,
        m.threads,
        m.isa,
        m.l3_cache.as_deref().unwrap_or("unknown"),
        m.huge_pages.as_deref().unwrap_or("unknown"),
        r.wall_seconds,
        load(m.load_average_before),
        load(m.load_average_after),
    ));
    let contaminated = r.runs.iter().filter(|x| x.cpu_share < 0.9).count();
    if contaminated > 0 {
        s.push_str(&format!(
            "**Other jobs shared this machine during the run**: {contaminated} of {} timed configurations \
             got less than 90 % of their threads' time on a CPU, so their MLUPS (and ratios involving \
             them) understate the code; the min–max columns show the spread.\n\n",
            r.runs.len()
        ));
    }
    s.push_str("![MLUPS against domain size, with the bandwidth ceilings](bench/performance.png)\n\n");
    s.push_str(&format!(
        "**Memory bandwidth** (GB/s, STREAM-like over 3 × {} MiB arrays, bytes counted without the \
         write-allocate read; `nt` = non-temporal stores). The ceiling of a thread count is the best of \
         the four, divided by 144 B (f64), 72 B (f32) or 36 B (f16 storage) per update.\n\n",
        r.bandwidth_array_bytes >> 20
    ));
    s.push_str(
        "| threads | copy | copy nt | triad | triad nt | ceiling basis | f64 ceiling (MLUPS) | f32 ceiling (MLUPS) | CPU share |\n",
    );
    s.push_str("|---:|---:|---:|---:|---:|---|---:|---:|---:|\n");
    for c in &r.ceilings {
        let bw = |k: &str| fmt(r.bandwidth_gbs.get(&format!("{k}_{}t", c.threads)).copied().unwrap_or(f64::NAN), 1);
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            c.threads,
            bw("copy"),
            bw("copy_nt"),
            bw("triad"),
            bw("triad_nt"),
            c.basis,
            fmt(c.mlups_f64, 1),
            fmt(c.mlups_f32, 1),
            fmt(r.bandwidth_cpu_share.get(&format!("{}_{}t", c.basis, c.threads)).copied().unwrap_or(f64::NAN), 2)
        ));
    }
    s.push_str(&format!(
        "\n**Fluid step** (`Fluid::step`, periodic box, τ = 0.8; {cache_n}² is cache-resident, {memory_n}² \
         memory-bound; the f16 rows are the bare kernel with 16-bit storage, populations f − w in \
         binary16 collided in f32, 36 B per update, periodic halo filled by each task):\n\n"
    ));
    s.push_str(
        "| operator | precision | threads | size | MLUPS | min–max | fraction of ceiling | CPU share | stores |\n",
    );
    s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---|\n");
    let mut runs: Vec<_> = r.runs.iter().filter(|x| x.role != "sweep").collect();
    runs.sort_by(|a, b| {
        (a.nx, &a.precision, a.threads, &a.operator).cmp(&(b.nx, &b.precision, b.threads, &b.operator))
    });
    for x in runs {
        s.push_str(&format!(
            "| {} | {} | {} | {}² | {} | {}–{} | {} | {} | {} |\n",
            x.operator,
            x.precision,
            x.threads,
            x.nx,
            fmt(x.mlups, 1),
            fmt(x.mlups_min, 0),
            fmt(x.mlups_max, 0),
            fmt(x.fraction_of_ceiling, 2),
            fmt(x.cpu_share, 2),
            x.stores
        ));
    }
    s.push_str(&competitor_section(r));
    s.push_str(&format!(
        "\n**Instructions per update** (one thread, {cache_n}², counted by valgrind; {}):\n\n",
        r.cycle_counter
    ));
    s.push_str(
        "| operator | precision | instructions / update | instructions / cycle | kernel instance | note |\n\
         |---|---|---:|---:|---|---|\n",
    );
    for i in &r.instructions {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            i.operator,
            i.precision,
            i.instructions_per_update.map(|v| fmt(v, 1)).unwrap_or_else(|| "—".into()),
            i.instructions_per_cycle.map(|v| fmt(v, 2)).unwrap_or_else(|| "—".into()),
            i.isa.as_deref().unwrap_or("—"),
            i.note.as_deref().unwrap_or("")
        ));
    }
    s.push_str(
        "\n**Model only what a scene requires**: a run assembled from a scene without particles \
         against the bare kernel (`stream_collide` between two buffers, no boundary pass), both \
         without and with a body force (BGK, median MLUPS). The scene must cost what its kernel costs; \
         the body force only its term in the kernel. Ratios are of the fastest samples (interference \
         only slows a sample down); the ratios of the medians are in `performance.json`.\n\n",
    );
    s.push_str(
        "| precision | size | threads | bare kernel | scene | bare kernel + forcing term | scene + body force | \
         scene / bare | forced scene / forced bare | forced / unforced kernel | CPU share |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for o in &r.overheads {
        s.push_str(&format!(
            "| {} | {}² | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            o.precision,
            o.nx,
            o.threads,
            fmt(o.bare_kernel_mlups, 1),
            fmt(o.scene_mlups, 1),
            fmt(o.bare_kernel_forced_mlups, 1),
            fmt(o.scene_with_body_force_mlups, 1),
            fmt(o.scene_vs_bare, 3),
            fmt(o.forced_scene_vs_forced_bare, 3),
            fmt(o.forcing_term_cost, 3),
            fmt(o.cpu_share, 2)
        ));
    }
    s.push_str(&storage_section(r));
    s.push_str(&prefetch_section(r));
    s.push_str(&coupled_section(r));
    s.push_str("\n**Targets**:\n\n| target | value | criterion | result | note |\n|---|---:|---|---|---|\n");
    for t in &r.targets {
        s.push_str(&format!(
            "| {} | {} | {} {} | {} | {} |\n",
            t.name,
            fmt(t.value, 3),
            t.comparator,
            t.limit,
            if t.passed { "pass" } else { "**FAIL**" },
            t.note
        ));
    }
    s
}

/// The shear wave's decay per storage precision.
fn storage_section(r: &BenchReport) -> String {
    let Some(first) = r.storage_accuracy.first() else {
        return String::new();
    };
    let mut s = format!(
        "\n**Storage precision against accuracy**: a periodic shear wave u_x = U sin(2πy/n), n = {}, BGK \
         τ = 0.8, decayed for one viscous time ({} steps); f64 and f32 are `Fluid::step` with zero-centred \
         storage, f16 the 16-bit kernel. Error of the amplitude against the f64 run (the storage's own \
         cost) and against the exact decay U e^(−νk²t) (with the lattice's discretisation error, the \
         same in every precision):\n\n| U | precision | amplitude | error vs f64 | error vs exact |\n\
         |---:|---|---:|---:|---:|\n",
        first.n, first.steps
    );
    for a in &r.storage_accuracy {
        s.push_str(&format!(
            "| {:.0e} | {} | {:.6e} | {:.2e} | {:.2e} |\n",
            a.amplitude, a.precision, a.measured, a.error_vs_f64, a.error_vs_exact
        ));
    }
    s
}

/// Each operator with and without the kernel's software prefetch.
fn prefetch_section(r: &BenchReport) -> String {
    let Some(first) = r.prefetch.first() else { return String::new() };
    let mut s = format!(
        "\n**Software prefetch** (bare kernel, f64, {}², median MLUPS, the two sampled in turn): the kernel \
         asks for each block's nine source lines {} cache lines ahead; without it the hardware prefetchers \
         alone feed the loads.\n\n| operator | threads | with prefetch | without | with / without |\n|---|---:|---:|---:|---:|\n",
        first.n, first.prefetch_lines
    );
    for p in &r.prefetch {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            p.operator,
            p.threads,
            fmt(p.mlups_with, 1),
            fmt(p.mlups_without, 1),
            fmt(p.speedup, 2)
        ));
    }
    s
}

/// The coupled scenes against the bare kernel, and the discs' cost in the DKT domain.
fn coupled_section(r: &BenchReport) -> String {
    let mut s = String::from(
        "\n**Coupled scenes** (f64, BGK, PSM): the paper's settling and drafting–kissing–tumbling scenes \
         stepped by `Simulation::step`, against the bare kernel on the same number of fluid nodes, \
         interleaved; ratios of the fastest samples.\n\n\
         | scene | fluid nodes | discs | DEM sub-steps | threads | bare kernel (MLUPS) | scene (MLUPS) | \
         scene / bare | median ratio | CPU share |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for c in &r.coupled {
        s.push_str(&format!(
            "| {} | {} × {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            c.scene,
            c.nx,
            c.ny,
            c.discs,
            c.dem_substeps,
            c.threads,
            fmt(c.bare_kernel_mlups, 1),
            fmt(c.scene_mlups, 1),
            fmt(c.scene_vs_bare, 3),
            fmt(c.median_ratio, 3),
            fmt(c.cpu_share, 2)
        ));
    }
    if let Some(c) = &r.disc_cost {
        s.push_str(&format!(
            "\n{} discs in the DKT domain ({} nodes, {} covered cells), µs per fluid step (best of three blocks): \
             bare step {:.0}, solid map {:.0}, PSM overlay (the step with it less the bare step) {:.0}, DEM (20 sub-steps) {:.0}; coupling / bare step {:.2}.\n",
            c.discs, c.nodes, c.covered_cells, c.bare_us, c.map_us, c.overlay_us, c.dem_us, c.overhead_fraction
        ));
    }
    s
}

/// The side-by-side against the competitor, or why it was not run and how to run it.
fn competitor_section(r: &BenchReport) -> String {
    use super::competitor::LBMPY_SETUP;
    let mut s = String::from("\n**Against lbmpy** ");
    let Some(c) = r.competitor.as_ref().filter(|_| !r.comparison.is_empty()) else {
        s.push_str(&format!(
            "(lbmpy's generated D2Q9 SRT kernel, timed by `benches/competitors/lbmpy/run.py`): {}. \
             To run it: `{LBMPY_SETUP}` once (a Python 3.11 venv with lbmpy, pystencils and py-cpuinfo \
             from PyPI, and gcc with OpenMP), then `lbdem bench --compare lbmpy`.\n",
            r.competitor_note
        ));
        return s;
    };
    s.push_str(&format!(
        "(lbmpy {} / pystencils {}, Python {}, SIMD `{}`), timed by `benches/competitors/lbmpy/run.py` in \
         this invocation right after lbdem's kernels, in {:.0} s: its generated D2Q9 SRT (BGK) kernel, \
         compressible, τ = 0.8, pull streaming fused with the collision between two arrays (`fzyx`), \
         OpenMP at the same thread count; each timed step is pystencils' periodic ghost-layer exchange, \
         the kernel and the array swap, like lbdem's periodic `Fluid::step`. Per configuration the \
         fastest of its variants (scalar; vectorised with aligned or non-temporal stores, with and \
         without lbmpy's `split` loops) by median over the same rounds. Both sides are fractions of \
         the ceiling measured in this run (a memory-bandwidth ceiling: at the cache-resident size a \
         fraction above 1 is possible).\n\n",
        c.lbmpy_version.as_deref().unwrap_or("?"),
        c.pystencils_version.as_deref().unwrap_or("?"),
        c.python.as_deref().unwrap_or("?"),
        c.instruction_set.as_deref().unwrap_or("none"),
        c.wall_seconds,
    ));
    s.push_str(
        "| precision | threads | size | ceiling (MLUPS) | lbdem BGK (MLUPS) | lbmpy best (MLUPS) | lbmpy variant | \
         lbdem / lbmpy | lbdem fraction of ceiling | lbmpy fraction of ceiling | CPU share lbdem / lbmpy |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|\n");
    for x in &r.comparison {
        s.push_str(&format!(
            "| {} | {} | {}² | {} | {} | {} | {} | {} | {} | {} | {} / {} |\n",
            x.precision,
            x.threads,
            x.n,
            fmt(x.ceiling_mlups, 1),
            fmt(x.lbdem_mlups, 1),
            fmt(x.lbmpy_mlups, 1),
            x.lbmpy_variant.as_deref().unwrap_or("—"),
            fmt(x.ratio, 2),
            fmt(x.lbdem_fraction_of_ceiling, 2),
            fmt(x.lbmpy_fraction_of_ceiling, 2),
            fmt(x.lbdem_cpu_share, 2),
            fmt(x.lbmpy_cpu_share, 2),
        ));
    }
    let shared = r.comparison.iter().filter(|x| x.lbdem_cpu_share < 0.9 || x.lbmpy_cpu_share < 0.9).count();
    if shared > 0 {
        s.push_str(&format!(
            "\n**{shared} of {} rows were timed while other jobs held CPUs** (a CPU share below 0.9 on either \
             side): their MLUPS and ratios say more about the load than about the kernels. OpenMP's \
             per-step barriers in particular wait for a thread the OS has descheduled.\n",
            r.comparison.len()
        ));
    }
    let variants = c.variants();
    if !variants.is_empty() {
        s.push_str("\nlbmpy's variants (median MLUPS):\n\n| precision | threads | size |");
        for v in &variants {
            s.push_str(&format!(" {v} |"));
        }
        s.push_str("\n|---|---:|---:|");
        s.push_str(&"---:|".repeat(variants.len()));
        s.push('\n');
        for x in &r.comparison {
            s.push_str(&format!("| {} | {} | {}² |", x.precision, x.threads, x.n));
            for v in &variants {
                let m = c
                    .runs
                    .iter()
                    .find(|y| y.n == x.n && y.precision == x.precision && y.threads == x.threads && &y.variant == v)
                    .map(|y| y.mlups_median)
                    .unwrap_or(f64::NAN);
                s.push_str(&format!(" {} |", fmt(m, 1)));
            }
            s.push('\n');
        }
    }
    let errors = c.error_lines();
    if !errors.is_empty() {
        s.push_str("\nlbmpy variants that did not run:\n\n");
        for e in errors {
            s.push_str(&format!("- {}\n", e.replace('|', "\\|")));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::targets::fixture::report;
    use super::*;

    #[test]
    fn section_says_how_to_run_the_comparison_when_it_did_not_run() {
        let r = report(12.0, 22.0);
        let s = section(&r, 256, 2048);
        assert!(s.contains("**Against lbmpy**"), "{s}");
        assert!(s.contains("not run: started without `--compare lbmpy`"), "{s}");
        assert!(s.contains("bash benches/competitors/lbmpy/setup.sh"), "{s}");
    }

    #[test]
    fn section_names_the_commit_and_flags_a_modified_tree() {
        let mut r = report(12.0, 22.0);
        r.provenance.build.commit = "0123456789abcdef".into();
        r.provenance.build.dirty = false;
        let s = section(&r, 256, 2048);
        assert!(s.contains("at commit `0123456789` on"), "{s}");
        r.provenance.build.dirty = true;
        let s = section(&r, 256, 2048);
        assert!(s.contains("at commit `0123456789+dirty` on"), "{s}");
    }

    #[test]
    fn section_and_chart_show_the_side_by_side_rows() {
        let mut r = report(12.0, 22.0);
        let json = r#"{"lbmpy_version": "1.3.7", "pystencils_version": "1.3.7", "cpu": "test",
            "instruction_set": "avx", "runs": [
              {"n": 2048, "precision": "f64", "threads": 2, "variant": "scalar", "mlups_median": 40.0},
              {"n": 2048, "precision": "f64", "threads": 2, "variant": "vectorized-nt", "mlups_median": 100.0}
            ], "best": {}, "errors": [{"stage": "compile", "precision": "f32", "threads": 1,
              "variant": "vectorized", "error": "CompileError: a | b"}]}"#;
        let c = crate::bench::competitor::parse_lbmpy(json).unwrap();
        r.comparison = crate::bench::competitor::comparison_rows(&r.runs, &r.ceilings, &c, &[(2048, "memory-bound")]);
        r.competitor = Some(c);
        let s = section(&r, 256, 2048);
        // lbdem f64 2 threads 2048²: 0.9 of the 22 GB/s ceiling = 137.5 MLUPS.
        assert!(s.contains("| f64 | 2 | 2048² | 152.8 | 137.5 | 100.0 | vectorized-nt | 1.38 | 0.90 | 0.65 |"), "{s}");
        assert!(s.contains("| scalar | vectorized-nt |"), "{s}");
        assert!(s.contains("compile (f32, 1, vectorized): CompileError: a \\| b"), "{s}");
        assert!(chart(&r).lines.iter().any(|l| l.label == "lbmpy best, f64, 2 threads" && l.dashed));
    }
}
