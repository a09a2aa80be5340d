//! The layout is the architecture (docs/ARCHITECTURE.md): the library's folders are layers, and no file uses a
//! module of a layer above its own; no files use each other in a circle; files and functions stay small. Read
//! from the `crate::` and `super::` paths of the source, outside doc comments and `#[cfg(test)]` modules.
#![cfg(not(target_arch = "wasm32"))]
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const SRC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
/// The edges, crates of their own above the core: only their sizes are checked here.
const EDGES: &[&str] = &[
    concat!(env!("CARGO_MANIFEST_DIR"), "/wasm/src"),
    concat!(env!("CARGO_MANIFEST_DIR"), "/cli/src"),
];

/// The layers, bottom (0) to top. A module may use its own layer's files and the layers below.
const LAYERS: &[(&str, u32)] = &[
    ("error", 0),
    ("math", 0),
    ("recording", 1),
    ("calibration", 2),
    ("estimator", 3),
    ("systems", 4),
    ("eval", 5),
    ("export", 6),
    ("live", 6),
];

/// Layers inside a folder, bottom (0) to top; folders not listed here are one layer.
const INNER: &[(&str, &[(&str, u32)])] = &[
    (
        "estimator",
        &[
            ("stance", 0),
            ("ins", 0),
            ("aiding", 1),
            ("trajectory", 2),
            ("settings", 2),
            ("tracker", 3),
            ("batch", 4),
        ],
    ),
    ("systems", &[("imu_us", 0), ("iup", 0), ("imu_stream", 0)]),
    (
        "eval",
        &[
            ("metrics", 0),
            ("simulator", 0),
            ("bench", 0),
            ("experiments", 1),
        ],
    ),
];

/// Lines of a source file outside its tests, and of a function, at most (docs/ARCHITECTURE.md).
const FILE_LIMIT: usize = 700;
const FUNCTION_LIMIT: usize = 120;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file: `estimator/ins/ekf.rs` is [estimator, ins, ekf], `estimator/mod.rs`
/// is [estimator].
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// The code of a file without its test modules (they sit at the end, after the first `#[cfg(test)]` at the
/// start of a line) and without comment lines.
fn code_lines(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for line in text.lines() {
        if line.starts_with("#[cfg(test)]") {
            break;
        }
        if !line.trim_start().starts_with("//") {
            out.push(line);
        }
    }
    out
}

/// The module paths a line refers to, from `crate::a::b` (and `crate::{a::b, c}`) and `super::a`.
fn references(line: &str, here: &[String], is_mod_rs: bool) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (prefix, base) in [
        ("crate::", Vec::new()),
        ("super::", {
            // `super` of a.rs in folder f is f's module; of f/mod.rs it is f's parent.
            let mut b = here.to_vec();
            if !is_mod_rs || !b.is_empty() {
                b.pop();
            }
            b
        }),
    ] {
        let mut rest = line;
        while let Some(i) = rest.find(prefix) {
            // Not the tail of another path (`footpath::crate::` never occurs; `xsuper::` neither).
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let groups: Vec<String> = if let Some(inner) = rest.strip_prefix('{') {
                let end = inner.find('}').unwrap_or(inner.len());
                inner[..end]
                    .split(',')
                    .map(|s| s.trim().to_string())
                    .collect()
            } else {
                vec![rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect()]
            };
            for g in groups {
                let mut path = base.clone();
                path.extend(
                    g.split("::")
                        .take_while(|s| !s.is_empty() && !s.starts_with('{'))
                        .map(String::from),
                );
                out.push(path);
            }
        }
    }
    out
}

/// The longest prefix of `path` that is a module with a file of its own.
fn resolve(path: &[String], modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| modules.contains(p))
}

fn rank(module: &[String]) -> (u32, u32) {
    let top = module.first().map_or("", |s| s.as_str());
    let outer = LAYERS
        .iter()
        .find(|(n, _)| *n == top)
        .unwrap_or_else(|| panic!("module `{top}` has no layer in tests/layers.rs"))
        .1;
    let inner = INNER
        .iter()
        .find(|(n, _)| *n == top)
        .and_then(|(_, inner)| {
            let second = module.get(1)?;
            inner.iter().find(|(n, _)| n == second).map(|(_, r)| *r)
        })
        .unwrap_or(0);
    (outer, inner)
}

struct Source {
    rel: String,
    module: Vec<String>,
    text: String,
}

fn sources() -> Vec<Source> {
    sources_under(SRC, SRC)
}

/// The files under `dir`, named relative to `base`.
fn sources_under(dir: &str, base: &str) -> Vec<Source> {
    let mut files = Vec::new();
    rust_files(Path::new(dir), &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(base)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            Source {
                module: module_of(&rel),
                text: std::fs::read_to_string(&p).unwrap(),
                rel,
            }
        })
        .collect()
}

/// Every file's uses of other files (re-exports by `pub use` and `mod` lines are the folder's facade, not uses).
fn edges(sources: &[Source]) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let file_of: BTreeMap<Vec<String>, String> = sources
        .iter()
        .map(|s| (s.module.clone(), s.rel.clone()))
        .collect();
    let mut out = BTreeMap::new();
    for s in sources {
        let is_mod_rs = s.rel.ends_with("mod.rs") || s.rel == "lib.rs";
        let mut used = BTreeSet::new();
        for line in code_lines(&s.text) {
            let t = line.trim_start();
            if t.starts_with("pub use") || t.starts_with("pub mod") || t.starts_with("mod ") {
                continue;
            }
            for path in references(line, &s.module, is_mod_rs) {
                if let Some(m) = resolve(&path, &modules) {
                    if m != s.module && !s.module.starts_with(&m) {
                        used.insert(file_of[&m].clone());
                    }
                }
            }
        }
        out.insert(s.rel.clone(), used);
    }
    out
}

#[test]
fn no_file_uses_a_layer_above_its_own() {
    let sources = sources();
    let module_of_file: BTreeMap<&str, &Vec<String>> = sources
        .iter()
        .map(|s| (s.rel.as_str(), &s.module))
        .collect();
    let mut wrong = Vec::new();
    for (file, used) in edges(&sources) {
        let here = module_of_file[file.as_str()];
        for u in used {
            let there = module_of_file[u.as_str()];
            let (a, b) = (rank(here), rank(there));
            let same_folder = here.first() == there.first();
            let up = if same_folder { b.1 > a.1 } else { b.0 > a.0 };
            if up {
                wrong.push(format!("{file} uses {u}, a layer above it"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn no_files_use_each_other_in_a_circle() {
    let graph = edges(&sources());
    // Depth-first search for a back edge.
    fn visit<'a>(
        n: &'a str,
        g: &'a BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<&'a str, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        state.insert(n, 1);
        stack.push(n);
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()) {
                Some(1) => {
                    let i = stack.iter().position(|s| *s == m).unwrap();
                    let mut c: Vec<String> = stack[i..].iter().map(|s| s.to_string()).collect();
                    c.push(m.clone());
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(n, 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if !state.contains_key(n.as_str()) {
            if let Some(c) = visit(n, &graph, &mut state, &mut Vec::new()) {
                panic!("files in a circle: {}", c.join(" -> "));
            }
        }
    }
}

/// Lines of each function outside tests, comments included: from its `fn` line to the closing brace at the same
/// indent.
fn longest_function(code: &[&str]) -> usize {
    let mut longest = 0;
    for (i, line) in code.iter().enumerate() {
        let t = line.trim_start();
        let indent = line.len() - t.len();
        let is_fn = [
            "fn ",
            "pub fn ",
            "pub(crate) fn ",
            "pub(super) fn ",
            "const fn ",
            "pub const fn ",
        ]
        .iter()
        .any(|p| t.starts_with(p));
        if !is_fn || t.ends_with(';') {
            continue;
        }
        let close = " ".repeat(indent) + "}";
        if let Some(n) = code[i..].iter().position(|l| *l == close) {
            longest = longest.max(n + 1);
        }
    }
    longest
}

#[test]
fn files_and_functions_stay_small() {
    let mut wrong = Vec::new();
    let crate_dir = env!("CARGO_MANIFEST_DIR");
    let mut all = sources();
    for dir in EDGES {
        all.extend(sources_under(dir, crate_dir));
    }
    for s in all {
        // Every line before the test modules, comments and blank lines too.
        let before_tests: Vec<&str> = s
            .text
            .lines()
            .take_while(|l| !l.starts_with("#[cfg(test)]"))
            .collect();
        let lines = before_tests.len();
        let file_max = FILE_LIMIT;
        if lines > file_max {
            wrong.push(format!(
                "{}: {lines} lines outside tests (at most {file_max})",
                s.rel
            ));
        }
        let fn_max = FUNCTION_LIMIT;
        let longest = longest_function(&before_tests);
        if longest > fn_max {
            wrong.push(format!(
                "{}: a function of {longest} lines (at most {fn_max})",
                s.rel
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_reader_finds_the_paths_it_checks() {
    let here = vec!["estimator".to_string(), "tracker".to_string()];
    let refs = references(
        "use crate::{error::setting, math::wrap_angle}; use super::ins::ekf::inject;",
        &here,
        false,
    );
    let flat: Vec<String> = refs.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        flat,
        [
            "error::setting",
            "math::wrap_angle",
            "estimator::ins::ekf::inject"
        ]
    );
    assert_eq!(module_of("estimator/ins/mod.rs"), ["estimator", "ins"]);
    assert_eq!(rank(&here), (3, 3));
}
