//! Deeply nested and very long expressions: every shape of issue #34 item 3 (which aborted
//! with a stack overflow) is either read (flat chains of any length) or refused with a located
//! error at the level past the cap (nesting), in `parse` and in `plan`, never a crash.

use nanofeed::program::{ParseOptions, parse_program};
use std::process::Command;

/// Past the cap: 10⁵ levels (10⁴ for brackets, as the issue has them).
const DEEP: usize = 100_000;
/// The deepest nesting read (the library's `MAX_NESTING`).
const CAP: usize = 256;

/// `#1=` + the shape nested `n` levels, as (name, line, characters a level opens with).
fn shapes(n: usize) -> Vec<(&'static str, String, usize)> {
    vec![
        (
            "brackets",
            format!("#1={}1{}", "[".repeat(n), "]".repeat(n)),
            1,
        ),
        (
            "SIN",
            format!("#1={}1{}", "SIN[".repeat(n), "]".repeat(n)),
            4,
        ),
        (
            "ATAN",
            format!("#1={}1{}", "ATAN[".repeat(n), "]/[1]".repeat(n)),
            5,
        ),
        ("unary minus", format!("#1=[{}1]", "-".repeat(n - 1)), 1),
        ("#", format!("#1=[{}1]", "#".repeat(n - 1)), 1),
        ("unclosed", format!("#1={}", "[".repeat(n)), 1),
    ]
}

/// `#1=[1 op 1 op … 1]` with `terms` terms.
fn chain(op: &str, terms: usize) -> String {
    format!("#1=[{}]", vec!["1"; terms].join(op))
}

fn parse(src: &str) -> Result<f64, nanofeed::diag::Diagnostic> {
    parse_program("deep.ngc", src, &ParseOptions::default()).map(|p| p.toolpath.length())
}

#[test]
fn nesting_past_the_cap_is_a_located_error() {
    for (name, line, width) in shapes(DEEP) {
        let src = format!("G21\n{line}\nG1 X#1 F60\nM2\n");
        let d = parse(&src).expect_err(name);
        assert!(
            d.message.contains("nested too deeply (256 levels at most)"),
            "{name}: {}",
            d.message
        );
        assert_eq!(d.location.line, 2, "{name}");
        // The caret is at the first level past the cap.
        assert_eq!(d.location.col, 4 + width * (CAP + 1), "{name}");
    }
}

#[test]
fn nesting_up_to_the_cap_is_read_in_a_test_thread() {
    // A test thread has 2 MiB of stack: the cap must fit it with room to spare.
    for (name, line, _) in shapes(CAP) {
        let src = format!("G21 G90\n{line}\nG1 X[#1 * 0 + 1] F60\nM2\n");
        match name {
            "unclosed" => assert!(parse(&src).is_err()),
            // ##…#1 reads parameter #0: out of range, and located.
            "#" => assert!(parse(&src).unwrap_err().message.contains("out of range")),
            _ => assert_eq!(
                parse(&src).unwrap_or_else(|d| panic!("{name}: {d:?}")),
                1000.0
            ),
        }
    }
    let over = format!("#1={}1{}", "[".repeat(CAP + 1), "]".repeat(CAP + 1));
    assert!(parse(&over).is_err());
}

#[test]
fn long_flat_chains_are_read_and_evaluated() {
    // 30,000 terms: the value is exact, so the chain is evaluated whole and in order.
    let cases = [
        (chain("+", 30_000), 30_000.0_f64),
        (chain("-", 30_000), 1.0 - 29_999.0),
        (chain("**", 100_000), 1.0),
        (chain("*", 100_000), 1.0),
        // Chains of several levels: 2 + 2*2*…*2 (10 factors) − 1.
        (format!("#1=[2 + {} - 1]", ["2"; 10].join("*")), 1025.0),
    ];
    for (line, want_mm) in cases {
        let src = format!("G21 G90\n{line}\nG1 X[#1 / 1000] F60\nM2\n");
        let len_um = parse(&src).unwrap_or_else(|d| panic!("{}: {d:?}", &line[..20]));
        assert_eq!(len_um, want_mm.abs(), "{}", &line[..20]);
    }
}

#[test]
fn parse_and_plan_refuse_deep_nesting_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("nanofeed-deep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("nest.ngc", shapes(10_000)[0].1.clone(), 2),
        ("sum.ngc", chain("+", 30_000), 0),
    ];
    for (file, line, want) in cases {
        let path = dir.join(file);
        std::fs::write(
            &path,
            format!("G21 G90 F600\n{line}\nG1 X[#1 / 1000000]\nM2\n"),
        )
        .unwrap();
        for sub in [vec!["parse"], vec!["plan", "-o", "-"]] {
            let out = Command::new(env!("CARGO_BIN_EXE_nanofeed"))
                .args(&sub)
                .arg(&path)
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(want), "{file} {sub:?}: {out:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
