//! Every Markdown link and image in `README.md` and `docs/**/*.md` points inside the
//! repository: a relative path to a file or directory that exists, never escaping the
//! repository root, never absolute, never a URL (nothing links outside); and an `#anchor` into
//! a Markdown file names one of its headings, slugged as GitHub does.
//!
//! Links are `[text](target)`, `![alt](target)`, reference definitions `[label]: target` and
//! autolinks `<scheme:…>`; fenced code blocks and inline code spans are not read (their
//! brackets are code, not links).

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// The Markdown files whose links are checked: `README.md` and every `.md` under `docs/`.
fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md")];
    let mut dirs = vec![PathBuf::from("docs")];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(root.join(&dir)) else {
            continue;
        };
        for e in entries.flatten() {
            let rel = dir.join(e.file_name());
            if e.path().is_dir() {
                dirs.push(rel);
            } else if rel.extension().is_some_and(|x| x == "md") {
                files.push(rel);
            }
        }
    }
    files.sort();
    files
}

/// `text` without fenced code blocks and inline code spans (each replaced by blanks, so that
/// line numbers stay), as `(line number, line)`.
fn prose_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fence: Option<&str> = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        let marker = ["```", "~~~"].into_iter().find(|m| t.starts_with(m));
        match (fence, marker) {
            (None, Some(m)) => fence = Some(m),
            (Some(f), Some(m)) if f == m => fence = None,
            (None, None) => out.push((i + 1, without_code_spans(line))),
            _ => {}
        }
    }
    out
}

/// `line` with every backtick code span blanked out.
fn without_code_spans(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut rest = line;
    while let Some(start) = rest.find('`') {
        let ticks = rest[start..].chars().take_while(|&c| c == '`').count();
        let fence = &rest[start..start + ticks];
        out.push_str(&rest[..start]);
        match rest[start + ticks..].find(fence) {
            Some(len) => {
                out.push_str(&" ".repeat(ticks * 2 + len));
                rest = &rest[start + ticks * 2 + len..];
            }
            None => {
                out.push_str(&rest[start..]);
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}

/// The link targets on one line of prose: inline links and images, a reference definition,
/// autolinks.
fn targets(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    let t = line.trim_start();
    if let Some(def) = t.strip_prefix('[').and_then(|r| r.split_once("]:")) {
        found.extend(def.1.split_whitespace().next().map(str::to_owned));
    }
    let mut rest = line;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let mut depth = 0;
        let end = after
            .char_indices()
            .find(|&(_, c)| match c {
                '(' => {
                    depth += 1;
                    false
                }
                ')' if depth == 0 => true,
                ')' => {
                    depth -= 1;
                    false
                }
                _ => false,
            })
            .map_or(after.len(), |(k, _)| k);
        let inner = after[..end].trim();
        // `[x](<a b.md> "title")` / `[x](a.md "title")`: the destination alone.
        let dest = match inner.strip_prefix('<') {
            Some(r) => r.split('>').next().unwrap_or(""),
            None => inner.split_whitespace().next().unwrap_or(""),
        };
        found.push(dest.to_owned());
        rest = &after[end..];
    }
    let mut rest = line;
    while let Some(at) = rest.find('<') {
        let after = &rest[at + 1..];
        let end = after.find('>').unwrap_or(after.len());
        let inner = &after[..end];
        if inner.contains("://") || inner.starts_with("mailto:") {
            found.push(inner.to_owned());
        }
        rest = &after[end..];
    }
    found
}

/// GitHub's anchor of a heading: the text lowercased, inline markup (`code`, `*`, links)
/// reduced to its text, every character that is not a letter, digit, space, `-` or `_`
/// dropped, spaces made `-`.
fn slug(heading: &str) -> String {
    // [text](target) → text
    let mut text = String::new();
    let mut rest = heading;
    while let Some(open) = rest.find('[') {
        match rest[open..].find("](").and_then(|m| {
            let close = rest[open + m..].find(')')?;
            Some((m, open + m + close))
        }) {
            Some((m, close)) => {
                text.push_str(&rest[..open]);
                text.push_str(&rest[open + 1..open + m]);
                rest = &rest[close + 1..];
            }
            None => {
                text.push_str(&rest[..=open]);
                rest = &rest[open + 1..];
            }
        }
    }
    text.push_str(rest);
    text.trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown text's headings (ATX `#` headings outside code blocks), with
/// GitHub's `-1`, `-2` … suffixes on repeated ones.
fn anchors(text: &str) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::new();
    let mut fence: Option<&str> = None;
    for line in text.lines() {
        let t = line.trim_start();
        if let Some(m) = ["```", "~~~"].into_iter().find(|m| t.starts_with(m)) {
            fence = match fence {
                None => Some(m),
                Some(f) if f == m => None,
                keep => keep,
            };
            continue;
        }
        if fence.is_some() {
            continue;
        }
        let hashes = t.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !t[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(t[hashes..].trim().trim_end_matches('#'));
        let n = seen.entry(base.clone()).or_insert(0);
        out.push(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

/// `path` with `.` and `..` resolved lexically; `None` when it climbs above its start.
fn normalise(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::Normal(n) => out.push(n),
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

/// What is wrong with the links of `text`, the Markdown file `file` (relative to the
/// repository `root`): one message per bad link, `file:line: target: why`.
fn link_problems(root: &Path, file: &Path, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let dir = file.parent().unwrap_or(Path::new(""));
    for (n, line) in prose_lines(text) {
        let mut bad = |target: &str, why: &str| {
            problems.push(format!("{}:{n}: {target}: {why}", file.display()));
        };
        for target in targets(&line) {
            let (path, anchor) = target.split_once('#').unwrap_or((&target, ""));
            if target.is_empty() {
                bad(&target, "empty link");
            } else if path.contains(':') {
                bad(&target, "a URL: nothing links outside the repository");
            } else if path.starts_with('/') {
                bad(&target, "an absolute path: links are relative to the file");
            } else {
                if path.is_empty() {
                    if !anchors(text).iter().any(|h| h == anchor) {
                        bad(&target, "no heading with this anchor");
                    }
                    continue;
                }
                match normalise(&dir.join(path)) {
                    None => bad(&target, "escapes the repository"),
                    Some(rel) if !root.join(&rel).exists() => bad(&target, "no such file"),
                    Some(rel) if !anchor.is_empty() => {
                        if rel.extension().is_some_and(|x| x == "md") {
                            let heads = anchors(&std::fs::read_to_string(root.join(&rel)).unwrap());
                            if !heads.iter().any(|h| h == anchor) {
                                bad(&target, "no heading with this anchor");
                            }
                        }
                    }
                    Some(_) => {}
                }
            }
        }
        if line.contains("http://") || line.contains("https://") {
            let url = line
                .split_whitespace()
                .find(|w| w.contains("://"))
                .unwrap_or("");
            if !targets(&line).iter().any(|t| url.contains(t.as_str())) {
                bad(url, "a bare URL: nothing links outside the repository");
            }
        }
    }
    problems
}

#[test]
fn every_link_in_the_docs_points_inside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = markdown_files(root);
    assert!(files.len() >= 2, "found only {files:?}");
    let mut problems = Vec::new();
    let mut links = 0;
    for file in &files {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        links += prose_lines(&text)
            .iter()
            .map(|(_, l)| targets(l).len())
            .sum::<usize>();
        problems.extend(link_problems(root, file, &text));
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
    // Not vacuous: the README alone links into docs/ a dozen times.
    assert!(links >= 20, "only {links} links found in {files:?}");
}

#[test]
fn the_link_check_finds_each_kind_of_bad_link() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fixture = "\
# A fixture

[fine](README.md), [fine too](README.md#nanofeed), [here](#a-fixture), ![img](programs)
[missing](docs/no-such-file.md) and [escape](../outside.md)
[absolute](/etc/passwd), [web](https://example.com/x), <https://example.com/auto>
[bad anchor](README.md#no-such-heading), [bad local anchor](#nowhere)
see http://example.com/bare
`[code](not-checked.md)`

```sh
[in a block](not-checked-either.md)
```

[ref]: also-missing.md
";
    let found = link_problems(root, Path::new("FIXTURE.md"), fixture);
    let expect = [
        "FIXTURE.md:4: docs/no-such-file.md: no such file",
        "FIXTURE.md:4: ../outside.md: escapes the repository",
        "FIXTURE.md:5: /etc/passwd: an absolute path",
        "FIXTURE.md:5: https://example.com/x: a URL",
        "FIXTURE.md:5: https://example.com/auto: a URL",
        "FIXTURE.md:6: README.md#no-such-heading: no heading",
        "FIXTURE.md:6: #nowhere: ",
        "FIXTURE.md:7: http://example.com/bare: a bare URL",
        "FIXTURE.md:14: also-missing.md: no such file",
    ];
    assert_eq!(found.len(), expect.len(), "\n{}", found.join("\n"));
    for (got, want) in found.iter().zip(expect) {
        assert!(got.starts_with(want), "{got}\n  expected {want}");
    }
}

#[test]
fn slugs_follow_github() {
    for (heading, anchor) in [
        ("The planner", "the-planner"),
        (
            "G-code (`.ngc`, `.nc`, `.gcode`, `.tap`)",
            "g-code-ngc-nc-gcode-tap",
        ),
        (
            "nanofeed against TOPP-RA (`cargo bench --bench toppra`)",
            "nanofeed-against-topp-ra-cargo-bench---bench-toppra",
        ),
        ("`nanofeed check`", "nanofeed-check"),
        (
            "Output files, signals, limits",
            "output-files-signals-limits",
        ),
        (
            "Axes the stage does not have (`--extra-axes`)",
            "axes-the-stage-does-not-have---extra-axes",
        ),
        ("Über [link](x.md) snake_case", "über-link-snake_case"),
    ] {
        assert_eq!(slug(heading), anchor, "{heading}");
    }
    assert_eq!(
        anchors("# A\n## A\n```\n# not\n```\n### A"),
        ["a", "a-1", "a-2"]
    );
}
