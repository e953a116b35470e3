//! `DIR/README.md`: the human-readable report over every case on disk, with its checks, its
//! provenance and its charts, plus sections contributed by other commands.

use super::write::{is_hidden, merged_cases, write_atomic};
use crate::provenance::Build;
use crate::results::{CaseResult, Check, Comparator};
use std::fs;
use std::io;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// The directory (inside the report directory) whose `*.md` files are appended to the README.
pub const SECTIONS_DIR: &str = "sections";

/// `YYYY-MM-DD HH:MM:SS UTC` (proleptic Gregorian calendar; times before 1970 clamp to 1970).
pub fn utc_timestamp(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// Days since 1970-01-01 to (year, month, day) — Howard Hinnant's `civil_from_days`.
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// A number for a table: 4 significant digits, plain between 10⁻³ and 10⁵, otherwise
/// scientific (`1.235e-7`); `NaN`, `inf`, `-inf` as such.
pub fn format_value(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        // Rounding can carry into a fifth digit (99995 → "99995" is fine; 9.9996 → "10.000").
        if s.trim_start_matches('-').replace('.', "").trim_start_matches('0').len() > 4 && s.contains('.') {
            let digits = digits.saturating_sub(1);
            return format!("{v:.digits$}");
        }
        s
    } else {
        format!("{v:.3e}")
    }
}

/// Wall time: `0.123 s`, `12.3 s`, `4 min 05 s`, `1 h 02 min`.
pub fn format_seconds(s: f64) -> String {
    if !s.is_finite() || s < 0.0 {
        return "—".into();
    }
    if s < 1.0 {
        format!("{s:.3} s")
    } else if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        let t = s.round() as u64;
        format!("{} min {:02} s", t / 60, t % 60)
    } else {
        let t = (s / 60.0).round() as u64;
        format!("{} h {:02} min", t / 60, t % 60)
    }
}

/// [`format_value`] without trailing zeros (`0.01`, `1e-10`): for limits, which are round numbers.
fn format_short(v: f64) -> String {
    let s = format_value(v);
    let (m, e) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), format!("e{e}")),
        None => (s.clone(), String::new()),
    };
    let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.').to_string() } else { m };
    format!("{m}{e}")
}

fn format_opt(v: Option<f64>) -> String {
    v.map(format_value).unwrap_or_else(|| "—".into())
}

/// The acceptance criterion in words: `≤ 1e-3`, `≥ 0.9`, `|rel err| ≤ 0.01`, `∈ [1, 2]`.
/// (Not escaped for tables; see [`escape_cell`].)
pub fn format_criterion(check: &Check) -> String {
    let limit = format_short(check.limit);
    match check.comparator {
        Comparator::AtMost => format!("≤ {limit}"),
        Comparator::AtLeast => format!("≥ {limit}"),
        Comparator::AbsRelErr => {
            let got = check
                .reference
                .filter(|r| *r != 0.0)
                .map(|r| format!(" (got {})", format_short(((check.value - r) / r).abs())))
                .unwrap_or_default();
            format!("|rel err| ≤ {limit}{got}")
        }
        Comparator::InInterval => {
            format!("∈ [{}, {limit}]", check.reference.map(format_short).unwrap_or_else(|| "—".into()))
        }
    }
}

/// Makes text safe inside a Markdown table cell.
pub(crate) fn escape_cell(s: &str) -> String {
    s.replace('\\', "\\\\").replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// A GitHub-style heading anchor.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// Percent-encodes what would break a relative Markdown link.
fn link_path(p: &str) -> String {
    let mut out = String::with_capacity(p.len());
    for c in p.chars() {
        match c {
            ' ' => out.push_str("%20"),
            '(' => out.push_str("%28"),
            ')' => out.push_str("%29"),
            '<' => out.push_str("%3C"),
            '>' => out.push_str("%3E"),
            '#' => out.push_str("%23"),
            c => out.push(c),
        }
    }
    out
}

pub(crate) fn pass_fail(p: bool) -> &'static str {
    if p {
        "✅ pass"
    } else {
        "❌ FAIL"
    }
}

/// The visible PNG files of `dir/<case>/`, by name.
fn case_images(dir: &Path, case: &str) -> Vec<String> {
    let Ok(entries) = fs::read_dir(dir.join(case)) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().map(|t| t.is_file()).unwrap_or(false))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !is_hidden(n) && n.to_ascii_lowercase().ends_with(".png"))
        .collect();
    names.sort();
    names
}

/// The `dir/sections/*.md` files, in name order, as (file stem, contents).
fn section_files(dir: &Path) -> io::Result<Vec<(String, String)>> {
    let entries = match fs::read_dir(dir.join(SECTIONS_DIR)) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_hidden(&name) || !name.ends_with(".md") || !entry.file_type()?.is_file() {
            continue;
        }
        let body = fs::read_to_string(entry.path())?;
        files.push((name.trim_end_matches(".md").to_string(), body));
    }
    files.sort();
    Ok(files)
}

/// Writes `dir/sections/<name>.md` atomically: `## title` and `body`. The next
/// [`write_readme`] appends it (sections are kept until overwritten or deleted), so a command
/// such as `lbdem bench` can add to the report without re-running the cases. `name` must be a
/// plain file stem (no path separators).
pub fn write_section(dir: &Path, name: &str, title: &str, body: &str) -> io::Result<()> {
    if name.is_empty() || name.starts_with('.') || name.contains(['/', '\\', '\0']) {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("bad section name {name:?}")));
    }
    let text = format!("## {title}\n\n{}\n", body.trim_end());
    write_atomic(&dir.join(SECTIONS_DIR).join(format!("{name}.md")), text.as_bytes())
}

/// `commit abc1234567 (full) · 2 threads, avx2 · load 0.1 → 1.9`, or why it is unknown.
fn provenance_line(r: &CaseResult) -> String {
    match &r.provenance {
        Some(p) => format!(
            "commit `{}` ({}) · {} threads, {} · load {:.1} → {:.1}",
            p.build.short(),
            p.fidelity,
            p.machine.threads,
            p.machine.isa,
            p.machine.load[0],
            p.machine.load[1]
        ),
        None => "no provenance recorded (written by an older lbdem)".into(),
    }
}

/// The index of `s` in `list`, pushed first if absent.
fn position_or_push<'s>(list: &mut Vec<&'s str>, s: &'s str) -> usize {
    match list.iter().position(|x| *x == s) {
        Some(i) => i,
        None => {
            list.push(s);
            list.len() - 1
        }
    }
}

/// The label of the `i`-th reason for a tolerance: a, b, …, z, then r27, r28, …
fn reason_label(i: usize) -> String {
    match u8::try_from(i).ok().filter(|&i| i < 26) {
        Some(i) => char::from(b'a' + i).to_string(),
        None => format!("r{}", i + 1),
    }
}

fn push_case(out: &mut String, dir: &Path, r: &CaseResult, section: Option<&str>) {
    out.push_str(&format!("## {}\n\n", r.case));
    out.push_str(&format!(
        "**{}** · wall time {} · {} MLUPS · {} · [result.json]({}/result.json) (configuration, series, provenance)\n\n",
        if r.error.is_some() {
            "ERROR"
        } else if r.passed {
            "PASS"
        } else {
            "FAIL"
        },
        format_seconds(r.wall_seconds),
        format_value(r.mlups),
        provenance_line(r),
        link_path(&r.case),
    ));
    if let Some(e) = &r.error {
        out.push_str(&format!("The case stopped before its checks: {}\n\n", escape_cell(e)));
    } else if r.checks.is_empty() {
        out.push_str("No checks (a case without checks does not pass).\n\n");
    } else {
        // Sources repeat across a case's checks: each citation is printed once below the table,
        // and each reason for a tolerance (what follows the citation's first "; ") once after them.
        let (mut citations, mut reasons): (Vec<&str>, Vec<&str>) = (Vec::new(), Vec::new());
        out.push_str("| Check | Value | Reference | Criterion | Result | Source |\n");
        out.push_str("|---|---:|---:|---|---|---|\n");
        for c in &r.checks {
            let (citation, reason) = match c.source.split_once("; ") {
                Some((a, b)) => (a, Some(b)),
                None => (c.source.as_str(), None),
            };
            let mut tag = format!("[{}]", position_or_push(&mut citations, citation) + 1);
            if let Some(reason) = reason {
                tag.push_str(&format!(" ({})", reason_label(position_or_push(&mut reasons, reason))));
            }
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} | {tag} |\n",
                escape_cell(&c.name),
                format_value(c.value),
                match c.comparator {
                    Comparator::InInterval => format!("[{}, {}]", format_opt(c.reference), format_value(c.limit)),
                    _ => format_opt(c.reference),
                },
                escape_cell(&format_criterion(c)),
                pass_fail(c.passed),
            ));
        }
        out.push('\n');
        for (i, citation) in citations.iter().enumerate() {
            out.push_str(&format!("[{}] {}  \n", i + 1, citation.replace(['\n', '\r'], " ")));
        }
        for (i, reason) in reasons.iter().enumerate() {
            out.push_str(&format!("({}) {}  \n", reason_label(i), reason.replace(['\n', '\r'], " ")));
        }
        out.push('\n');
    }
    if !r.series.is_empty() {
        let points: usize = r.series.values().map(|s| s.x.len().min(s.y.len())).sum();
        out.push_str(&format!("{} series ({points} points) in result.json.\n\n", r.series.len()));
    }
    if let Some(body) = section {
        out.push_str(&format!("{}\n\n", demote_headings(body.trim())));
    }
    for img in case_images(dir, &r.case) {
        let stem = img.rsplit_once('.').map(|(s, _)| s).unwrap_or(&img).to_string();
        out.push_str(&format!("![{}]({}/{})\n\n", stem, link_path(&r.case), link_path(&img)));
    }
}

/// Sections longer than this are written as their own page beside the README, which keeps
/// their heading, first paragraph and a link (the README stays readable at a glance).
const INLINE_SECTION_BYTES: usize = 4096;

/// `body` for the README: itself when short, otherwise its heading and first paragraph with a
/// link to `dir/<stem>.md`, written atomically with the whole body.
fn linked_if_long(dir: &Path, stem: &str, body: &str) -> io::Result<String> {
    if body.len() <= INLINE_SECTION_BYTES {
        return Ok(format!("{body}\n\n"));
    }
    let page = format!("{stem}.md");
    write_atomic(&dir.join(&page), format!("{body}\n").as_bytes())?;
    let mut paragraphs = body.split("\n\n").filter(|p| !p.trim().is_empty());
    let heading = paragraphs.next().unwrap_or_default();
    let first = paragraphs.next().unwrap_or_default();
    Ok(format!("{heading}\n\n{first}\n\nThe whole section: [{page}]({}).\n\n", link_path(&page)))
}

/// A section's headings one level down, so it nests under its case's `##` heading.
fn demote_headings(body: &str) -> String {
    body.lines()
        .map(|l| if l.starts_with('#') { format!("#{l}") } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The fidelity a report directory holds, from its name (`reports/<fidelity>`).
pub(crate) fn dir_fidelity(dir: &Path) -> Option<String> {
    let name = dir.file_name()?.to_string_lossy().into_owned();
    ["quick", "default", "full"].contains(&name.as_str()).then_some(name)
}

/// Writes `dir/README.md` atomically.
///
/// It covers `results` and every other case found in `dir/*/result.json` (so cases not re-run
/// this time stay in the report), sorted by name: an overall pass/fail line, a table of cases,
/// then per case its checks, series, configuration and every PNG in `dir/<case>/`. Then
/// `extra_sections` (title, Markdown body), then the files `dir/sections/*.md` in name order
/// (see [`write_section`]; a file not starting with a heading gets one from its name).
pub fn write_readme(dir: &Path, results: &[CaseResult], extra_sections: &[(String, String)]) -> io::Result<()> {
    let cases = merged_cases(dir, results)?;
    let mut out = String::new();
    let build = Build::current();
    out.push_str("# lbdem validation report\n\n");
    out.push_str(&format!(
        "Generated {} by lbdem {} at commit `{}`{}. A case marked 🔴 in the table comes from another commit or \
         fidelity than this report.\n\n",
        utc_timestamp(SystemTime::now()),
        build.version,
        build.short(),
        dir_fidelity(dir).map(|f| format!(", fidelity `{f}`")).unwrap_or_default(),
    ));

    let passed = cases.iter().filter(|c| c.passed).count();
    let checks: usize = cases.iter().map(|c| c.checks.len()).sum();
    let failed_checks: usize = cases.iter().map(|c| c.checks.iter().filter(|k| !k.passed).count()).sum();
    let all = !cases.is_empty() && passed == cases.len();
    out.push_str(&format!(
        "**Overall: {}** — {passed} of {} cases passed; {} of {checks} checks passed.\n\n",
        if all { "PASS" } else { "FAIL" },
        cases.len(),
        checks - failed_checks,
    ));
    let rerun: Vec<&str> = results.iter().map(|r| r.case.as_str()).collect();
    if cases.len() > results.len() {
        out.push_str(&format!(
            "Run this time: {}; the other cases are from earlier runs (see their `result.json`).\n\n",
            if rerun.is_empty() { "none".to_string() } else { rerun.join(", ") }
        ));
    }

    if !cases.is_empty() {
        out.push_str("| Case | Passed | Fidelity | Commit | Wall time | MLUPS |\n|---|---|---|---|---:|---:|\n");
        let fidelity = dir_fidelity(dir);
        for c in &cases {
            let (fid, commit) = c
                .provenance
                .as_ref()
                .map(|p| (p.fidelity.clone(), p.build.short()))
                .unwrap_or_else(|| ("unknown".into(), "unknown".into()));
            let stale = commit != build.short() || fidelity.as_ref().is_some_and(|f| *f != fid);
            out.push_str(&format!(
                "| [{}](#{}) | {} | {}{fid} | {}`{commit}` | {} | {} |\n",
                escape_cell(&c.case),
                anchor(&c.case),
                if c.error.is_some() { "⚠️ error" } else { pass_fail(c.passed) },
                if fidelity.as_ref().is_some_and(|f| *f != fid) { "🔴 " } else { "" },
                if stale { "🔴 " } else { "" },
                format_seconds(c.wall_seconds),
                format_value(c.mlups),
            ));
        }
        out.push('\n');
    } else {
        out.push_str("No cases have been run.\n\n");
    }

    // A section named after a case belongs under that case; the others follow the cases.
    let mut sections = section_files(dir)?;
    for c in &cases {
        let own = sections.iter().position(|(stem, _)| *stem == c.case).map(|i| sections.remove(i).1);
        push_case(&mut out, dir, c, own.as_deref());
    }

    for (title, body) in extra_sections {
        out.push_str(&format!("## {title}\n\n{}\n\n", body.trim_end()));
    }
    for (stem, body) in sections {
        let body = body.trim();
        let body = if body.starts_with('#') { body.to_string() } else { format!("## {stem}\n\n{body}") };
        out.push_str(&linked_if_long(dir, &stem, &body)?);
    }

    let text = format!("{}\n", out.trim_end());
    write_atomic(&dir.join("README.md"), text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps() {
        assert_eq!(utc_timestamp(UNIX_EPOCH), "1970-01-01 00:00:00 UTC");
        // 2024-02-29 12:34:56 UTC
        let t = UNIX_EPOCH + Duration::from_secs(1_709_210_096);
        assert_eq!(utc_timestamp(t), "2024-02-29 12:34:56 UTC");
    }

    #[test]
    fn values() {
        assert_eq!(format_value(0.012345), "0.01235");
        assert_eq!(format_value(123.456), "123.5");
        assert_eq!(format_value(1.5e-7), "1.500e-7");
        assert_eq!(format_value(9.99996), "10.00");
        assert_eq!(format_value(f64::NAN), "NaN");
        assert_eq!(format_seconds(125.0), "2 min 05 s");
        assert_eq!(format_short(0.01), "0.01");
        assert_eq!(format_short(1e-10), "1e-10");
        assert_eq!(format_short(2.5e-7), "2.5e-7");
    }
}
