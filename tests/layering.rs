//! The layer rules of `src/lib.rs` and `docs/architecture.md`, checked on
//! the source text: which module may name which, where `utoipa` and
//! `dyn Any` may appear, and how long a file may grow. A rule broken here
//! is a design change to make on purpose (and to write down), not by drift.

use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The code of a file without comment lines, and the lines before its
/// unit tests (`#[cfg(test)]` at the start of a line).
struct Source {
    path: String,
    code: Vec<String>,
    lines_before_tests: usize,
}

/// The lines before a file's unit tests (`#[cfg(test)]` at the start of a
/// line), or all of them.
fn before_tests(lines: &[&str]) -> usize {
    lines
        .iter()
        .position(|l| l.starts_with("#[cfg(test)]"))
        .unwrap_or(lines.len())
}

fn sources_of(module: &str) -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let dir = root.join(module);
    let mut files = rust_files(&dir);
    let single = root.join(format!("{module}.rs"));
    if single.exists() {
        files.push(single);
    }
    assert!(!files.is_empty(), "no sources for {module}");
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            let lines_before_tests = before_tests(&lines);
            let code = lines
                .iter()
                .map(|l| l.trim())
                .filter(|l| !l.starts_with("//"))
                .map(str::to_string)
                .collect();
            Source {
                path: path.strip_prefix(&root).unwrap().display().to_string(),
                code,
                lines_before_tests,
            }
        })
        .collect()
}

/// A code line with grouped crate imports spelled out
/// (`use crate::{api::x, map}` → `crate::api::x crate::map`), so that a
/// group hides no path from [`offending`].
fn expanded(line: &str) -> String {
    let mut out = line.to_string();
    if let Some((_, rest)) = line.split_once("crate::{") {
        for item in rest.split(['}', ',']) {
            let item = item.trim().trim_start_matches('{');
            if !item.is_empty() {
                out.push_str(&format!(" crate::{item}"));
            }
        }
    }
    out
}

/// Every line of `module`'s code that contains one of `needles`.
fn offending(module: &str, needles: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for src in sources_of(module) {
        for line in &src.code {
            let line = expanded(line);
            if let Some(n) = needles.iter().find(|n| line.contains(*n)) {
                out.push(format!("{}: {n}: {line}", src.path));
            }
        }
    }
    out
}

fn crate_paths(modules: &[&str]) -> Vec<String> {
    modules.iter().map(|m| format!("crate::{m}")).collect()
}

fn assert_none(found: Vec<String>, rule: &str) {
    assert!(found.is_empty(), "{rule}:\n{}", found.join("\n"));
}

const ABOVE_PLANNING: &[&str] = &[
    "api", "engine", "session", "http", "bench", "learned", "scenes", "sim", "datagen", "render",
    "bundle", "validate",
];

#[test]
fn planning_and_map_import_nothing_above_them() {
    let above = crate_paths(ABOVE_PLANNING);
    let above: Vec<&str> = above.iter().map(String::as_str).collect();
    assert_none(
        offending("planning", &above),
        "planning imports a layer above it",
    );
    let mut above_map = above.clone();
    above_map.push("crate::planning");
    assert_none(offending("map", &above_map), "map imports a layer above it");
}

#[test]
fn api_is_wire_types_only() {
    let banned = crate_paths(&["engine", "planning", "learned", "session", "http", "bench"]);
    let banned: Vec<&str> = banned.iter().map(String::as_str).collect();
    assert_none(offending("api", &banned), "api imports application code");
}

#[test]
fn sessions_work_on_domain_types() {
    assert_none(
        offending(
            "session",
            &["crate::api::response", "crate::http", "dyn Any", "utoipa"],
        ),
        "session reaches for wire responses, HTTP, Any or OpenAPI",
    );
}

#[test]
fn openapi_schemas_live_on_the_wire_types() {
    for module in ["map", "planning", "session"] {
        assert_none(
            offending(module, &["utoipa"]),
            "OpenAPI derives belong in api/",
        );
    }
}

#[test]
fn no_file_grows_past_700_lines_and_main_stays_thin() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut long = Vec::new();
    for path in rust_files(&root) {
        let text = std::fs::read_to_string(&path).unwrap();
        let before_tests = before_tests(&text.lines().collect::<Vec<_>>());
        if before_tests > 700 {
            long.push(format!("{}: {before_tests}", path.display()));
        }
    }
    assert_none(long, "files over 700 lines (tests aside)");
    let main = std::fs::read_to_string(root.join("main.rs")).unwrap();
    assert!(
        main.lines().count() < 250,
        "main.rs has {} lines",
        main.lines().count()
    );
    // The check itself sees what it claims to (a rule that can fail).
    assert!(sources_of("api").iter().any(|s| s.lines_before_tests > 0));
    assert!(!offending("engine", &["crate::api"]).is_empty());
    assert!(expanded("use crate::{api::problem, map};").contains("crate::api::problem"));
}
