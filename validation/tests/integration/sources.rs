//! Sources stay inside the repository: no code, document or data file refers to a tracker
//! number or to notes kept outside the repository, and every published reference in
//! `reference-data/published/` carries its citation and is listed in `reference-data/README.md`.

use std::fs;
use std::path::{Path, PathBuf};

/// Folders not searched: build output, version control, generated reports and runs, Python
/// environments.
const SKIPPED_DIRS: [&str; 7] = ["target", ".git", "reports", "runs", ".venv", "__pycache__", "node_modules"];

/// File kinds searched.
const EXTENSIONS: [&str; 7] = ["rs", "md", "py", "sh", "toml", "json", "txt"];

/// Literal phrases that must not appear (compared case-insensitively); split with `concat!` so
/// that this file does not contain them itself.
const FORBIDDEN: [&str; 5] = [
    concat!("design", ".md"),
    concat!("references", ".md"),
    concat!("style", ".md"),
    concat!("../", "shared"),
    concat!("seed ", "paper"),
];

fn repository_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// This file, which has to spell the phrases out.
fn this_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("integration").join("sources.rs")
}

fn collect_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let Ok(kind) = entry.file_type() else { continue };
        if kind.is_dir() {
            if !SKIPPED_DIRS.contains(&name.as_str()) {
                collect_files(&path, out);
            }
        } else if kind.is_file() {
            let searched = path.extension().and_then(|e| e.to_str()).is_some_and(|e| EXTENSIONS.contains(&e));
            if searched {
                out.push(path);
            }
        }
    }
}

/// Whether `line` (already lower-case) holds `issue`, optionally `s`, then optional whitespace,
/// an optional `#` and a digit: the hand-written form of `issues?\s*#?\d`.
fn names_tracker_number(line: &str) -> bool {
    let bytes = line.as_bytes();
    let mut from = 0;
    while let Some(pos) = line[from..].find("issue") {
        let mut i = from + pos + "issue".len();
        if bytes.get(i) == Some(&b's') {
            i += 1;
        }
        while bytes.get(i).is_some_and(|b| b.is_ascii_whitespace()) {
            i += 1;
        }
        if bytes.get(i) == Some(&b'#') {
            i += 1;
        }
        if bytes.get(i).is_some_and(|b| b.is_ascii_digit()) {
            return true;
        }
        from += pos + 1;
    }
    false
}

/// What in `line` is forbidden, if anything.
fn offence(line: &str) -> Option<&'static str> {
    let lower = line.to_lowercase();
    if names_tracker_number(&lower) {
        return Some("a tracker issue number");
    }
    FORBIDDEN.iter().copied().find(|phrase| lower.contains(phrase))
}

#[test]
fn the_matcher_finds_what_it_should() {
    let bad_numbers = [
        concat!("see iss", "ue 5"),
        concat!("Iss", "ue #12 asks"),
        concat!("iss", "ues 3 and 4"),
        concat!("ISS", "UE\t7"),
        concat!("(iss", "ue#6)"),
    ];
    for bad in bad_numbers {
        assert!(offence(bad).is_some(), "{bad:?} should be found");
    }
    let bad_paths = [
        concat!("as in DESIGN", ".md"),
        concat!("references", ".md"),
        concat!("Style", ".md"),
        concat!("../sh", "ared/paper"),
        concat!("the Seed ", "Paper"),
    ];
    for bad in bad_paths {
        assert!(offence(bad).is_some(), "{bad:?} should be found");
    }
    for fine in ["no issue here", "issues remain", "tissue", "an issue: #x", "the implemented paper"] {
        assert_eq!(offence(fine), None, "{fine:?} should pass");
    }
}

#[test]
fn no_file_refers_to_tracker_numbers_or_outside_notes() {
    let root = repository_root();
    let mut files = Vec::new();
    collect_files(&root, &mut files);
    assert!(!files.is_empty(), "no files found under {}", root.display());
    let me = fs::canonicalize(this_file()).ok();
    let mut found = Vec::new();
    for path in &files {
        if fs::canonicalize(path).ok() == me {
            continue;
        }
        let Ok(bytes) = fs::read(path) else { continue };
        // Binary files (NUL bytes or not UTF-8) are skipped.
        if bytes.contains(&0) {
            continue;
        }
        let Ok(text) = String::from_utf8(bytes) else { continue };
        let shown = path.strip_prefix(&root).unwrap_or(path);
        for (number, line) in text.lines().enumerate() {
            if let Some(what) = offence(line) {
                found.push(format!("{}:{}: {what}: {}", shown.display(), number + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "{} line(s) refer to a tracker number or to notes outside the repository; cite the source \
         (author and year, or a file under reference-data/) instead:\n{}",
        found.len(),
        found.join("\n")
    );
}

fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn non_empty(value: Option<&serde_json::Value>) -> bool {
    match value {
        Some(serde_json::Value::String(s)) => !s.trim().is_empty(),
        Some(serde_json::Value::Number(_)) => true,
        _ => false,
    }
}

#[test]
fn published_references_carry_their_citation_and_are_listed() {
    let data = repository_root().join("reference-data");
    let published = data.join("published");
    let readme = fs::read_to_string(data.join("README.md")).expect("reference-data/README.md is missing");
    let mut problems = Vec::new();

    let json_files: Vec<String> = file_names(&published).into_iter().filter(|n| n.ends_with(".json")).collect();
    assert!(!json_files.is_empty(), "reference-data/published/ holds no JSON file");
    for name in &json_files {
        let text = fs::read_to_string(published.join(name)).expect("readable");
        let value: serde_json::Value = match serde_json::from_str(&text) {
            Ok(v) => v,
            Err(e) => {
                problems.push(format!("published/{name}: not valid JSON: {e}"));
                continue;
            }
        };
        let source = value.get("source");
        for field in ["authors", "year", "title"] {
            if !non_empty(source.and_then(|s| s.get(field))) {
                problems.push(format!("published/{name}: source.{field} missing or empty"));
            }
        }
        if !non_empty(value.get("transcribed")) || !value["transcribed"].is_string() {
            problems.push(format!("published/{name}: \"transcribed\" missing or empty"));
        }
    }

    let mut listed = file_names(&published);
    listed.extend(file_names(&data.join("fem")));
    for name in listed {
        if !readme.contains(&name) {
            problems.push(format!("reference-data/README.md does not mention {name}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
