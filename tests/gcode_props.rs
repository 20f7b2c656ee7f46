//! Property tests: no input makes the G-code parser panic — random bytes, random text built
//! from G-code's own alphabet, and random mutations of valid programs. Whatever it returns,
//! an error is located inside the source and a toolpath is finite.

use nanofeed::program::gcode;
use nanofeed::program::{ParseOptions, ParsedProgram};
use proptest::prelude::*;

const VALID: &[&str] = &[
    "%\nG21 G90 G17 F600\nG0 X1 Y1\nG1 X10 Y1\nG3 X10 Y11 I0 J5\nG2 X1 Y11 R-6\nG5 X5 Y5 I1 J1 P-1 Q1\nG5 X8 Y5 P-1 Q-1\nG5.1 X9 Y9 I1 J0\nG4 P0.1\nM0\nM2\n%\n",
    "N10 G20 G91 G64 P0.001\nN20 G1 X0.1 Y0.1 F10\nN30 G18 G2 Z0.1 K0.05\nN40 G19 G3 Y0.1 Z0.1 R0.1\nN50 G61.1 G17 G2 I0.1 P2 Z0.05\n",
    "G00G21G17G90G40G49G80\nG91.1\nT1M06\nS12000M03\nG94 M63P1 F1016.0\nX0.000Y0.000\nG1X28.244Y0.000M62P1\nG3X27.385Y6.606I-1605.937J-205.318\n",
];

fn options() -> impl Strategy<Value = ParseOptions> {
    (
        any::<bool>(),
        prop_oneof![Just(1e-4), Just(1e-2), Just(1.0)],
    )
        .prop_map(|(stage, tol)| ParseOptions {
            program_in_stage_units: stage,
            arc_tolerance: tol,
            ..ParseOptions::default()
        })
}

fn check(src: &str, opts: &ParseOptions) {
    match gcode::parse("p.ngc", src, opts) {
        Ok(ParsedProgram { toolpath, .. }) => {
            assert!(toolpath.length().is_finite());
            let (lo, hi) = toolpath.bounding_box();
            assert!(lo.iter().chain(hi.iter()).all(|v| v.is_finite()));
        }
        Err(d) => {
            let lines = src.split('\n').count();
            assert!(d.location.line >= 1 && d.location.line <= lines, "{d:?}");
            assert!(!d.message.is_empty());
            let _ = d.render(nanofeed::diag::Severity::Error);
        }
    }
}

proptest! {
    #![proptest_config(crate::util::proptest_config(400))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), opts in options()) {
        check(&String::from_utf8_lossy(&bytes), &opts);
    }

    #[test]
    fn random_gcode_alphabet_never_panics(
        src in "[GMXYZIJKRPQFNSTLE0-9 .+\\-()%;/#\\[\\]\n\r\t]{0,200}",
        opts in options(),
    ) {
        check(&src, &opts);
    }

    #[test]
    fn mutated_programs_never_panic(
        which in 0..VALID.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..4, "[ -~\n]"), 1..8),
        opts in options(),
    ) {
        let mut s: Vec<char> = VALID[which].chars().collect();
        for (at, op, text) in edits {
            let c = text.chars().next().unwrap_or(' ');
            let i = if s.is_empty() { 0 } else { at.index(s.len()) };
            match op {
                0 if !s.is_empty() => { s.remove(i); }
                1 => s.insert(i, c),
                2 if !s.is_empty() => s[i] = c,
                _ => { let d: Vec<char> = s.iter().rev().copied().collect(); if i % 7 == 0 { s = d; } }
            }
        }
        let src: String = s.into_iter().collect();
        check(&src, &opts);
    }

    #[test]
    fn number_fragments_parse_like_their_text(int in 0u32..100_000, frac in 0u32..10_000, neg in any::<bool>()) {
        // `X-12.34` with blanks sprinkled in reads the same as written without them.
        let text = format!("{}{int}.{frac:04}", if neg { "-" } else { "" });
        let spaced: String = text.chars().flat_map(|c| [c, ' ']).collect();
        let opts = ParseOptions { program_in_stage_units: true, ..ParseOptions::default() };
        let p = gcode::parse("n", &format!("G0 X{spaced}"), &opts).unwrap();
        let want: f64 = text.parse().unwrap();
        let x = p.toolpath.position(p.toolpath.length()).x;
        prop_assert!((x - want).abs() <= 1e-12 * want.abs().max(1.0), "{x} vs {want}");
    }
}

#[test]
fn valid_programs_parse() {
    for src in VALID {
        gcode::parse("v.ngc", src, &ParseOptions::default()).unwrap_or_else(|d| panic!("{d}"));
    }
}
