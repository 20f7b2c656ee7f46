//! The API table in `docs/api.md` is the crate's public surface, item for item.
//!
//! The surface is read from the sources: the public modules are `lib.rs`'s `pub mod`s and,
//! recursively, theirs; a module's public items are its unindented `pub` declarations (fn,
//! struct, enum, trait, const, static, type) and the names its `pub use` lines re-export.
//! `pub(crate)` and everything in a private module are left out (the `unreachable_pub` lint
//! keeps `pub` out of private modules). On a mismatch the test prints the table as it should be.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Module path (`emit::bin`, "(crate root)" for the root) → its public item names.
type Surface = BTreeMap<String, BTreeSet<String>>;

const BEGIN: &str = "<!-- api-table: checked by tests/api_table.rs -->";
const END: &str = "<!-- /api-table -->";

/// The file of module `path` (`["emit", "bin"]`) under `src`.
fn module_file(src: &Path, path: &[String]) -> PathBuf {
    if path.is_empty() {
        return src.join("lib.rs");
    }
    let dir = path.iter().fold(src.to_path_buf(), |d, p| d.join(p));
    let flat = dir.with_extension("rs");
    if flat.exists() {
        flat
    } else {
        dir.join("mod.rs")
    }
}

/// The names a `use` tree brings in (`a::{B, c::D as E}` → B, E).
fn use_names(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let mut names = Vec::new();
        let (mut depth, mut start) = (0, 0);
        for (i, ch) in inner.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    names.extend(use_names(&inner[start..i]));
                    start = i + 1;
                }
                _ => {}
            }
        }
        names.extend(use_names(&inner[start..]));
        return names;
    }
    if tree.is_empty() {
        return Vec::new();
    }
    let name = match tree.split_once(" as ") {
        Some((_, alias)) => alias.trim(),
        None => tree.rsplit("::").next().unwrap_or(tree),
    };
    vec![name.to_string()]
}

/// One module's public items and public submodules, from its source.
fn items_of(source: &str) -> (BTreeSet<String>, Vec<String>) {
    let mut items = BTreeSet::new();
    let mut submodules = Vec::new();
    let mut lines = source.lines();
    while let Some(line) = lines.next() {
        let Some(rest) = line.strip_prefix("pub ") else {
            continue;
        };
        if let Some(tree) = rest.strip_prefix("use ") {
            let mut tree = tree.to_string();
            while !tree.contains(';') {
                let Some(next) = lines.next() else { break };
                tree.push_str(next);
            }
            items.extend(use_names(tree.trim_end().trim_end_matches(';')));
            continue;
        }
        let mut words = rest.split(|c: char| !(c.is_alphanumeric() || c == '_'));
        let kind = words.next().unwrap_or("");
        let name = words.find(|w| !w.is_empty()).unwrap_or("").to_string();
        match kind {
            "mod" => submodules.push(name),
            "fn" | "struct" | "enum" | "trait" | "const" | "static" | "type" => {
                items.insert(name);
            }
            _ => {}
        }
    }
    (items, submodules)
}

/// The crate's public surface, read from `src/`.
fn surface() -> Surface {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Surface::new();
    let mut todo: Vec<Vec<String>> = vec![Vec::new()];
    while let Some(path) = todo.pop() {
        let source = fs::read_to_string(module_file(&src, &path)).unwrap();
        let (items, submodules) = items_of(&source);
        let key = if path.is_empty() {
            "(crate root)".to_string()
        } else {
            path.join("::")
        };
        out.insert(key, items);
        for m in submodules {
            let mut child = path.clone();
            child.push(m);
            todo.push(child);
        }
    }
    out
}

/// The table in `docs/api.md`: module → the backticked names of its row.
fn documented(text: &str) -> Surface {
    let from = text
        .find(BEGIN)
        .expect("docs/api.md: the table's begin marker")
        + BEGIN.len();
    let to = text.find(END).expect("docs/api.md: the table's end marker");
    let mut out = Surface::new();
    for row in text[from..to].lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() < 2 || cells[0] == "module" || cells[0].starts_with("---") {
            continue;
        }
        let module = cells[0].trim_matches('`').to_string();
        let names = cells[1]
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        out.insert(module, names);
    }
    out
}

/// The table as it should read.
fn table_of(surface: &Surface) -> String {
    let mut s = String::from("| module | public items |\n|---|---|\n");
    for (module, items) in surface {
        let names: Vec<String> = items.iter().map(|n| format!("`{n}`")).collect();
        let module = if module.starts_with('(') {
            module.clone()
        } else {
            format!("`{module}`")
        };
        s.push_str(&format!("| {module} | {} |\n", names.join(", ")));
    }
    s
}

#[test]
fn the_api_table_is_the_public_surface() {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/api.md");
    let text = fs::read_to_string(&doc).unwrap();
    let actual = surface();
    assert!(actual.contains_key("planner") && actual["(crate root)"].contains("plan_program"));
    assert!(
        documented(&text) == actual,
        "docs/api.md's table differs from the public surface; it should read:\n\n{}",
        table_of(&actual)
    );
}

/// The reader sees what it should: re-exports (nested, renamed, over several lines), items,
/// submodules; not `pub(crate)`, indented (impl) items or `pub` fields.
#[test]
fn the_surface_reader_reads_items_and_re_exports() {
    let source = "pub mod a;\nmod b;\npub(crate) fn hidden() {}\npub fn shown() {}\n\
                  pub const LIMIT: f64 = 1.0;\npub use b::{\n    Thing,\n    c::{Other as Renamed},\n};\n\
                  impl X {\n    pub fn method() {}\n}\npub struct S {\n    pub field: u8,\n}\n";
    let (items, submodules) = items_of(source);
    let want: BTreeSet<String> = ["shown", "LIMIT", "Thing", "Renamed", "S"]
        .map(String::from)
        .into();
    assert_eq!(items, want);
    assert_eq!(submodules, ["a"]);
    let text =
        format!("{BEGIN}\n| module | public items |\n|---|---|\n| `a` | `x`, `Y` |\n{END}\n");
    let table = documented(&text);
    assert_eq!(table["a"], ["x", "Y"].map(String::from).into());
}
