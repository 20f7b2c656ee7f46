//! No import cycle between the files of `src/planner/`, of `src/path/` and of
//! `src/program/gcode/`.
//!
//! Reads every file's `use` declarations and the `crate::…`, `super::…` and `self::…` paths in
//! its code (comments and the trailing `#[cfg(test)] mod tests` left out: test-only imports do
//! not shape the program), resolves each to the file of the longest module prefix it names (a
//! name re-exported by a `mod.rs` to the file it comes from), and fails on a cycle in that
//! file-level graph, naming its files.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// A file's module path (`crate::planner::search::state`) → the module paths it refers to.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The module path of a file under `src/`: `src/a/b.rs` → `crate::a::b`, `src/a/mod.rs` →
/// `crate::a`.
fn module_of(rel: &Path) -> String {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    std::iter::once("crate".to_string())
        .chain(parts)
        .collect::<Vec<_>>()
        .join("::")
}

/// The code without comments and without a trailing `#[cfg(test)] mod tests { … }`.
fn code_of(source: &str) -> String {
    let mut lines: Vec<&str> = Vec::new();
    let mut iter = source.lines().peekable();
    while let Some(line) = iter.next() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]")
            && iter
                .peek()
                .is_some_and(|next| next.trim_start().starts_with("mod tests"))
        {
            break;
        }
        lines.push(line.split("//").next().unwrap_or(""));
    }
    lines.join("\n")
}

/// Expands a use tree (`a::{b, c::{self, d}}`) into its paths (`a::b`, `a::c`, `a::c::d`).
fn expand_use_tree(prefix: &str, tree: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if tree.is_empty() {
        return;
    }
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap_or(tree).trim();
        let path = path.trim_end_matches("::*");
        let joined = match (prefix.is_empty(), path) {
            (_, "self") => prefix.to_string(),
            (true, _) => path.to_string(),
            (false, _) => format!("{prefix}::{path}"),
        };
        out.push(joined);
        return;
    };
    let head = tree[..open].trim().trim_end_matches("::");
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let new_prefix = match (prefix.is_empty(), head.is_empty()) {
        (true, _) => head.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) => format!("{prefix}::{head}"),
    };
    let mut depth = 0;
    let mut start = 0;
    for (i, ch) in inner.char_indices() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                expand_use_tree(&new_prefix, &inner[start..i], out);
                start = i + 1;
            }
            _ => {}
        }
    }
    expand_use_tree(&new_prefix, &inner[start..], out);
}

/// The paths a file's code names: its `use` trees and the `crate::`/`super::`/`self::` paths
/// elsewhere in it.
fn paths_in(code: &str) -> (Vec<String>, Vec<String>) {
    let mut uses = Vec::new();
    let mut rest = String::new();
    let mut remaining = code;
    while let Some(at) = find_use(remaining) {
        rest.push_str(&remaining[..at]);
        let after = &remaining[at..];
        let keyword_end = after.find("use ").map_or(0, |k| k + 4);
        let end = after.find(';').unwrap_or(after.len());
        expand_use_tree("", &after[keyword_end..end], &mut uses);
        remaining = &after[(end + 1).min(after.len())..];
    }
    rest.push_str(remaining);
    let mut inline = Vec::new();
    let bytes = rest.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(k) = rest[from..].find(start) {
            let at = from + k;
            from = at + start.len();
            if at > 0
                && (bytes[at - 1].is_ascii_alphanumeric()
                    || bytes[at - 1] == b'_'
                    || bytes[at - 1] == b':')
            {
                continue;
            }
            let end = rest[at..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
                .map_or(rest.len(), |e| at + e);
            inline.push(rest[at..end].trim_end_matches(':').to_string());
        }
    }
    (uses, inline)
}

/// Byte offset of the next `use` declaration (`use …;`, `pub use`, `pub(crate) use`).
fn find_use(code: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(k) = code[from..].find("use ") {
        let at = from + k;
        let line_start = code[..at].rfind('\n').map_or(0, |n| n + 1);
        let before = code[line_start..at].trim();
        if before.is_empty() || before == "pub" || before.starts_with("pub(") {
            return Some(line_start);
        }
        from = at + 4;
    }
    None
}

/// A path written in module `current` as an absolute one (`super::x` → the parent's `x`;
/// a bare first segment that names a child module declared in the file → that child).
fn absolute(current: &str, path: &str, children: &BTreeSet<String>) -> Option<String> {
    let mut base: Vec<&str> = current.split("::").collect();
    let mut segments = path.split("::").peekable();
    match segments.peek().copied() {
        Some("crate") => {
            base.clear();
        }
        Some("super") => {
            while segments.peek() == Some(&"super") {
                segments.next();
                base.pop();
            }
        }
        Some("self") => {
            segments.next();
        }
        Some(first) if children.contains(first) => {}
        _ => return None,
    }
    let mut out: Vec<&str> = base;
    out.extend(segments);
    Some(out.join("::"))
}

/// The graph's node a path refers to: the longest module prefix that is a node, through a
/// `mod.rs` re-export where the next segment is one.
fn resolve(
    path: &str,
    nodes: &BTreeSet<String>,
    reexports: &BTreeMap<String, String>,
) -> Option<String> {
    let segments: Vec<&str> = path.split("::").collect();
    for len in (1..=segments.len()).rev() {
        let prefix = segments[..len].join("::");
        if nodes.contains(&prefix) {
            if let Some(target) = segments
                .get(len)
                .and_then(|next| reexports.get(&format!("{prefix}::{next}")))
            {
                return resolve(target, nodes, &BTreeMap::new());
            }
            return Some(prefix);
        }
    }
    None
}

/// A file's `use` paths, its other paths, and the child modules it declares.
type Parsed = (Vec<String>, Vec<String>, BTreeSet<String>);

/// The file-level graph of `sources` (module path → source text).
fn graph_of(sources: &BTreeMap<String, String>) -> Graph {
    let nodes: BTreeSet<String> = sources.keys().cloned().collect();
    let parsed: BTreeMap<&String, Parsed> = sources
        .iter()
        .map(|(module, source)| {
            let code = code_of(source);
            let children = code
                .lines()
                .filter_map(|l| {
                    let l = l.trim();
                    let decl = l
                        .strip_prefix("pub(crate) ")
                        .or_else(|| l.strip_prefix("pub "))
                        .unwrap_or(l);
                    decl.strip_prefix("mod ")?
                        .strip_suffix(';')
                        .map(str::to_string)
                })
                .collect();
            let (uses, inline) = paths_in(&code);
            (module, (uses, inline, children))
        })
        .collect();
    // A `mod.rs`'s `pub use a::B;` makes `module::B` stand for `a::B`.
    let mut reexports = BTreeMap::new();
    for (module, source) in sources {
        for line in code_of(source)
            .lines()
            .filter(|l| l.trim_start().starts_with("pub"))
        {
            if !line.contains(" use ") && !line.trim_start().starts_with("pub use") {
                continue;
            }
            let mut paths = Vec::new();
            let tree = line
                .split("use ")
                .nth(1)
                .unwrap_or("")
                .trim_end_matches(';');
            expand_use_tree("", tree, &mut paths);
            let children = &parsed[module].2;
            for p in paths {
                if let Some(abs) = absolute(module, &p, children) {
                    let name = abs.rsplit("::").next().unwrap_or("").to_string();
                    reexports.insert(format!("{module}::{name}"), abs);
                }
            }
        }
    }
    let mut graph = Graph::new();
    for (module, (uses, inline, children)) in &parsed {
        let entry = graph.entry((*module).clone()).or_default();
        for p in uses.iter().chain(inline) {
            let Some(abs) = absolute(module, p, children) else {
                continue;
            };
            if let Some(target) = resolve(&abs, &nodes, &reexports)
                && &target != *module
            {
                entry.insert(target);
            }
        }
    }
    graph
}

/// A cycle of the graph (its nodes in order, the first repeated at the end), if any.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit(
        node: &str,
        graph: &Graph,
        marks: &mut BTreeMap<String, Mark>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match marks.get(node) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let from = stack.iter().position(|n| n == node).unwrap_or(0);
                let mut cycle = stack[from..].to_vec();
                cycle.push(node.to_string());
                return Some(cycle);
            }
            None => {}
        }
        marks.insert(node.to_string(), Mark::Open);
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, marks, stack) {
                return Some(cycle);
            }
        }
        stack.pop();
        marks.insert(node.to_string(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for node in graph.keys() {
        if let Some(cycle) = visit(node, graph, &mut marks, &mut Vec::new()) {
            return Some(cycle);
        }
    }
    None
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The sources of the files under `src/<dir>`, keyed by module path.
fn sources_under(dir: &str) -> BTreeMap<String, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src.join(dir), &mut files);
    files
        .into_iter()
        .map(|f| {
            (
                module_of(f.strip_prefix(&src).unwrap()),
                fs::read_to_string(&f).unwrap(),
            )
        })
        .collect()
}

fn assert_acyclic(dir: &str) {
    let sources = sources_under(dir);
    assert!(sources.len() > 3, "src/{dir}: no files found");
    let graph = graph_of(&sources);
    if let Some(cycle) = find_cycle(&graph) {
        panic!("import cycle in src/{dir}: {}", cycle.join(" → "));
    }
}

#[test]
fn planner_files_have_no_import_cycle() {
    assert_acyclic("planner");
}

#[test]
fn path_files_have_no_import_cycle() {
    assert_acyclic("path");
}

#[test]
fn gcode_files_have_no_import_cycle() {
    assert_acyclic("program/gcode");
}

/// The check itself: it finds the edges of `use` trees, `super::` and inline paths (not those
/// in comments or tests) and names a cycle through them.
#[test]
fn a_synthetic_cycle_is_found_and_named() {
    let sources: BTreeMap<String, String> = [
        ("crate::p", "mod a;\nmod b;\nmod c;\npub use a::Thing;\n"),
        (
            "crate::p::a",
            "use super::{b::{self, Other}, c};\npub struct Thing;\n",
        ),
        (
            "crate::p::b",
            "// use super::c;\nfn f() { crate::p::c::g(); }\n",
        ),
        (
            "crate::p::c",
            "fn g() {}\n#[cfg(test)]\nmod tests {\n    use super::super::a::Thing;\n}\n",
        ),
    ]
    .into_iter()
    .map(|(m, s)| (m.to_string(), s.to_string()))
    .collect();
    let graph = graph_of(&sources);
    let edges = |m: &str| graph[m].iter().cloned().collect::<Vec<_>>();
    assert_eq!(edges("crate::p"), ["crate::p::a"]);
    assert_eq!(edges("crate::p::a"), ["crate::p::b", "crate::p::c"]);
    assert_eq!(edges("crate::p::b"), ["crate::p::c"]);
    assert!(edges("crate::p::c").is_empty());
    assert_eq!(find_cycle(&graph), None);

    // c now uses a's Thing through the re-export in the parent: a → c → a.
    let mut cyclic = sources.clone();
    cyclic.insert(
        "crate::p::c".into(),
        "fn g() -> crate::p::Thing { todo!() }\n".into(),
    );
    let cycle = find_cycle(&graph_of(&cyclic)).expect("the cycle a → c → a");
    assert_eq!(cycle.first(), cycle.last());
    assert!(cycle.contains(&"crate::p::a".to_string()), "{cycle:?}");
    assert!(cycle.contains(&"crate::p::c".to_string()), "{cycle:?}");
}
