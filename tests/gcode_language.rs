//! The LinuxCNC language on exact cases: each program ends with a move to a point whose
//! coordinates are computed values, so the toolpath's end point is the answer (worked out by
//! hand in the comments). Error cases check message and location.

use nanofeed::program::{ParseOptions, parse_program};
use nanofeed::units::LengthUnit;

fn options() -> ParseOptions {
    ParseOptions {
        stage_unit: LengthUnit::Mm,
        exact: true,
        ..ParseOptions::default()
    }
}

/// The end point (mm) of `src` (F and units added).
fn end(src: &str) -> [f64; 3] {
    let p = parse_program("t.ngc", &format!("G21 F100\n{src}"), &options())
        .unwrap_or_else(|d| panic!("{d}"));
    let e = p.toolpath.segments.last().expect("a move").curve.end();
    [e.x, e.y, e.z]
}

/// [`options`] with another loop cap.
fn capped(cap: u64) -> ParseOptions {
    ParseOptions {
        max_loop_iterations: cap,
        ..options()
    }
}

fn error(src: &str) -> (usize, usize, String) {
    let d = parse_program("t.ngc", src, &options()).expect_err(src);
    (d.location.line, d.location.col, d.message)
}

#[test]
fn settings_on_a_line_apply_after_its_values() {
    // Old #1 = 0, so #2 = 1 and X reads the old #1.
    assert_eq!(
        end("#1=5 #2=[#1+1] G1 X[#1+1] Y#2\nG1 Z#1"),
        [1.0, 0.0, 5.0]
    );
    assert_eq!(end("#1=3\n#2=[#1+1] G1 X#2 Y#1\n"), [0.0, 3.0, 0.0]);
}

#[test]
fn locals_belong_to_their_call_level() {
    // #1 is restored after the call; a named local of the caller is invisible inside.
    let src = "#1=7\n#<mine>=1\no<f> sub\nG1 X#1 Y[EXISTS[#<mine>]]\no<f> endsub\no<f> call [2]\nG1 Z#1\n";
    assert_eq!(end(src), [2.0, 0.0, 7.0]);
    let src = "#<mine>=1\no<f> sub\nG1 X#<mine>\no<f> endsub\no<f> call\nM2\n";
    let (line, col, msg) = error(src);
    assert_eq!((line, col), (3, 5), "{msg}");
    assert!(msg.contains("#<mine> is not defined"), "{msg}");
}

#[test]
fn recursion_returns_values() {
    // 5! = 120 by recursion, within LinuxCNC's 10 levels.
    let src = "o<fact> sub
o1 if [#1 LE 1]
  o<fact> return [1]
o1 endif
o<fact> call [#1 - 1]
o<fact> return [#1 * #<_value>]
o<fact> endsub
o<fact> call [5]
G1 X#<_value> Y#<_value_returned>
";
    assert_eq!(end(src), [120.0, 1.0, 0.0]);
}

#[test]
fn loops_break_continue_and_count() {
    // Sum of the odd numbers below 10 (continue skips the even ones), stopping at 7 (break).
    let src = "#1=0 #2=0
o1 do
  #1=[#1+1]
  o2 if [#1 MOD 2 EQ 0]
    o1 continue
  o2 endif
  o3 if [#1 GT 7]
    o1 break
  o3 endif
  #2=[#2+#1]
o1 while [#1 LT 10]
G1 X#2 Y#1
";
    // 1 + 3 + 5 + 7 = 16; the loop broke at #1 = 9.
    assert_eq!(end(src), [16.0, 9.0, 0.0]);
    // repeat [0] runs nothing; nested repeats multiply.
    let src = "#1=0\no1 repeat [0]\n#1=99\no1 endrepeat\no2 repeat [3]\no3 repeat [4]\n#1=[#1+1]\no3 endrepeat\no2 endrepeat\nG1 X#1\n";
    assert_eq!(end(src), [12.0, 0.0, 0.0]);
}

/// An iteration is one run of the body, for every loop kind: a loop whose body runs 5 times
/// passes a cap of 5 and fails one of 4, whether it is a `repeat`, a `while` or a `do`.
/// (On main a `repeat [N]` counted N − 1: `repeat [10000001]` ran under a cap of 10⁷.)
#[test]
fn the_iteration_cap_is_exact_and_the_same_for_every_loop_kind() {
    let body = "G91 G1 X1 F1\n#1=[#1+1]\n";
    let loops = [
        format!("#1=0\no1 repeat [5]\n{body}o1 endrepeat\n"),
        format!("#1=0\no1 while [#1 LT 5]\n{body}o1 endwhile\n"),
        format!("#1=0\no1 do\n{body}o1 while [#1 LT 5]\n"),
    ];
    let unrolled = format!("#1=0\n{}", body.repeat(5));
    let want = parse_program("t.ngc", &unrolled, &capped(0))
        .unwrap()
        .toolpath
        .length();
    for src in &loops {
        let p = parse_program("t.ngc", src, &capped(5)).unwrap_or_else(|d| panic!("{src}{d}"));
        assert_eq!(p.toolpath.length(), want, "{src}");
        let d = parse_program("t.ngc", src, &capped(4)).unwrap_err();
        assert_eq!((d.location.line, d.location.col), (2, 1), "{src}{d}");
        assert!(
            d.message.contains("loop ran more than 4 iterations"),
            "{src}{d}"
        );
    }
}

/// Loops one after the other count against the cap together, and the message says so (on
/// main it blamed nested loops that multiply).
#[test]
fn the_total_cap_says_what_ran() {
    let src = "o1 repeat [7]\no1 endrepeat\no2 repeat [3]\no2 endrepeat\n";
    assert!(parse_program("t.ngc", src, &capped(10)).is_ok());
    let d = parse_program("t.ngc", src, &capped(9)).unwrap_err();
    assert_eq!(d.location.line, 3, "{d}");
    assert!(
        d.message.contains(
            "ran more than 9 iterations in all (the cap bounds all loops together): 3 in this \
             run of this loop, 0 in loops around it, 7 in loops that ran before"
        ),
        "{d}"
    );
    assert!(!d.message.contains("multiply"), "{d}");
}

#[test]
fn expressions_follow_linuxcnc() {
    assert_eq!(
        end("G1 X[2**3**2] Y[-7 MOD 3] Z[1 + 2 * 3 - 4 / 2]"),
        [64.0, 2.0, 5.0]
    );
    assert_eq!(
        end("G1 X[ATAN[1]/[-1]] Y[ROUND[-2.5]] Z[2 EQ 2.00001]"),
        [135.0, -3.0, 1.0]
    );
    assert_eq!(end("G1 X--1 Y-[2] Z+#<_y>"), [1.0, -2.0, 0.0]);
}

#[test]
fn offsets_compose() {
    // G55 offset 10, X8 is machine 18; G92 X-1 makes that program X-1 (shift 18 − 10 + 1 = 9):
    // program X2 is machine 2 + 10 + 9.
    let src = "G10 L2 P2 X10\nG55 G0 X8\nG92 X-1\nG1 X2\n";
    assert_eq!(end(src), [21.0, 0.0, 0.0]);
    // #5221… read back in the current unit: 25.4 mm is 1 in, #5220 = 1 (G54), so program X2 in,
    // machine 50.8 mm + the 25.4 mm offset.
    let src = "G10 L2 P1 X25.4\nG20\nG1 X[#5221 + #5220]\n";
    assert!((end(src)[0] - 76.2).abs() < 1e-12, "{:?}", end(src));
}

/// A canned-cycle block's holes × pecks count against the loop cap (a tiny Q or a huge L
/// would generate moves without bound): at the cap it runs, one more is a located error.
#[test]
fn canned_cycle_pecks_and_repeats_count_against_the_loop_cap() {
    // Depth 2 from R1 to Z-1 in pecks of 0.5: 4 pecks per hole, 3 holes.
    let pecks = "G21 F100 M3\nG0 Z5\nG91 G83 X1 Z-2 R-4 Q0.5 L3\n";
    let p = parse_program("t.ngc", pecks, &capped(12)).unwrap_or_else(|d| panic!("{d}"));
    let e = p.toolpath.segments.last().unwrap().curve.end();
    assert!(
        (e.x - 3.0).abs() < 1e-12 && (e.z - 1.0).abs() < 1e-12,
        "{e:?}"
    );
    let d = parse_program("t.ngc", pecks, &capped(11)).unwrap_err();
    assert_eq!((d.location.line, d.location.col), (3, 20), "{d}");
    assert!(
        d.message
            .contains("3 × 4 pecks, more than the loop cap of 11"),
        "{d}"
    );
    let repeats = "G21 F100\nG0 Z5\nG91 G81 X1 Z-1 R-1 L1e3\n".replace("1e3", "1000000000");
    let d = parse_program("t.ngc", &repeats, &options()).unwrap_err();
    assert_eq!((d.location.line, d.location.col), (3, 20), "{d}");
    assert!(d.message.contains("1000000000 repeats"), "{d}");
}

/// Found by the `gcode` fuzz target (a timeout): 20,000 G83 pecks, each a rest, made the
/// toolpath builder's per-joint rest lookup quadratic. It must plan its exact-stop holes as
/// a straight sequence of moves.
#[test]
fn many_pecks_build_a_toolpath() {
    let src = "G21 F6000 M3\nG0 Z10\nG83 X1 Z0 R10 Q0.0005\nG80\nM2\n";
    let p = parse_program("t.ngc", src, &ParseOptions::default()).unwrap_or_else(|d| panic!("{d}"));
    // Traverse to the hole, 20,000 pecks of feed + retract + return (the last without), the
    // final feed and the retract.
    assert!(
        p.toolpath.segments.len() > 3 * 19_999,
        "{}",
        p.toolpath.segments.len()
    );
}

/// LinuxCNC runs canned cycles in exact-path mode whatever the mode in force: in G64 a
/// series of G85 holes is lines only (no blend piece, every corner a rest), while the G1
/// corner after the cycle is blended again. (Found by the `gcode` fuzz target: blending the
/// 25,000 corners of `G85 L6311` took 14 s.)
#[test]
fn canned_cycles_are_not_blended() {
    use nanofeed::path::{BLEND_DEGREE, RestKind};
    // (The approach is G61: the joint into a cycle follows the mode of the move before it.)
    let src = "G21 F100 M3\nG61 G0 Z5\nG64 P0.001 G91 G85 X1 Y1 Z-1 R-2 L40\nG90 G80\n\
               G1 X50 Y0\nG1 X50 Y10\nM2\n";
    let p = parse_program("t.ngc", src, &ParseOptions::default()).unwrap_or_else(|d| panic!("{d}"));
    let segs = &p.toolpath.segments;
    let blends = |r: std::ops::Range<usize>| {
        segs[r]
            .iter()
            .filter(|s| s.curve.degree() == Some(BLEND_DEGREE))
            .count()
    };
    let cycle_end = segs.iter().rposition(|s| s.meta.line == 3).unwrap() + 1;
    assert_eq!(blends(0..cycle_end), 0);
    let corners = p
        .toolpath
        .rest_points
        .iter()
        .filter(|r| r.line == 3 && matches!(r.kind, RestKind::Corner { .. }));
    // Per hole (G99: the clear level is R): over at R, in, out: three corners.
    assert!(corners.count() >= 3 * 40 - 1);
    assert_eq!(blends(cycle_end..segs.len()), 1, "the G1 corner is blended");
}

/// Nested loops are bounded together: each of these runs 20 times, 420 in all, within a cap
/// of 25 per loop but not of 25 in all; with a cap of 420 it runs. (Found by the `gcode` fuzz
/// target: a mutated corpus program with two nested `do` loops ran for minutes.)
#[test]
fn nested_loops_count_against_one_cap() {
    let src = "#1=0\no1 while [#1 LT 20]\n#2=0\no2 while [#2 LT 20]\nG91 G1 X1 F1\n#2=[#2+1]\n\
               o2 endwhile\n#1=[#1+1]\no1 endwhile\n";
    let p = parse_program("t.ngc", src, &capped(420)).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(p.toolpath.segments.len(), 400);
    let d = parse_program("t.ngc", src, &capped(25)).unwrap_err();
    assert!(
        d.message.contains("ran more than 25 iterations in all"),
        "{d}"
    );
    assert_eq!(d.location.line, 4, "{d}");
}
