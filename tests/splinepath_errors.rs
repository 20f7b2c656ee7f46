//! Every spline-path error is located (line:col of the offending text) and says what is wrong.

use nanofeed::diag::{Location, Severity};
use nanofeed::program::ParseOptions;
use nanofeed::program::splinepath::parse;

/// (source, line, col, part of the message)
const CASES: &[(&str, usize, usize, &str)] = &[
    ("1 2\n3 x4\n", 2, 3, "bad number `x4`"),
    ("1 2\n3 4.5.6\n", 2, 3, "bad number `4.5.6`"),
    ("1e999 2\n3 4\n", 1, 1, "number out of range `1e999`"),
    ("1e13 0\n1 1\n", 1, 1, "coordinate `1e13` out of range"),
    (
        "1 2\n3 4 5\n",
        2,
        5,
        "wrong column count: this row has 3, the first point has 2",
    ),
    (
        "1 2 0\n3 4\n",
        2,
        4,
        "wrong column count: this row has 2, the first point has 3",
    ),
    (
        "x,y\n1,2,3\n",
        2,
        5,
        "wrong column count: this row has 3, the header has 2",
    ),
    (
        "x,y,z\n1,2\n",
        2,
        4,
        "wrong column count: this row has 2, the header has 3",
    ),
    ("1 2 3 4\n5 6\n", 1, 7, "a point has 2 or 3 coordinates"),
    ("7\n", 1, 1, "a point has 2 or 3 coordinates"),
    ("1 2\n", 1, 1, "needs at least 2 distinct points, found 1"),
    ("", 1, 1, "needs at least 2 distinct points, found 0"),
    (
        "# nothing\n\n",
        3,
        1,
        "needs at least 2 distinct points, found 0",
    ),
    (
        "1 2\n1 2\n",
        1,
        1,
        "needs at least 2 distinct points, found 1",
    ),
    (
        "@curve closed\n1 2\n3 4\n",
        3,
        1,
        "closed spline path needs at least 3 distinct points",
    ),
    ("@unit mm\n1 2\n3 4\n", 1, 2, "unknown directive `@unit`"),
    ("@units cm\n1 2\n3 4\n", 1, 8, "bad value `cm` for `@units`"),
    ("@units\n1 2\n3 4\n", 1, 1, "`@units` needs a value"),
    (
        "@units mm um\n1 2\n3 4\n",
        1,
        11,
        "`@units` takes one value",
    ),
    (
        "@curve round\n1 2\n3 4\n",
        1,
        8,
        "bad value `round` for `@curve`",
    ),
    (
        "@param arc\n1 2\n3 4\n",
        1,
        8,
        "bad value `arc` for `@param`",
    ),
    (
        "@ends round\n1 2\n3 4\n",
        1,
        7,
        "bad value `round` for `@ends`",
    ),
    (
        "@ends clamped\n1 2\n3 4\n",
        1,
        1,
        "`@ends` takes two tangent directions",
    ),
    (
        "@ends clamped 1 0 0 1 0\n1 2\n3 4\n",
        1,
        23,
        "takes two tangent directions of 2 or 3",
    ),
    (
        "@ends clamped 1 0 0 0\n1 2\n3 4\n",
        1,
        19,
        "tangent direction must not be zero",
    ),
    (
        "@ends clamped 1 0 x 1\n1 2\n3 4\n",
        1,
        19,
        "bad number `x` for `@ends`",
    ),
    ("@feed -1\n1 2\n3 4\n", 1, 7, "bad value `-1` for `@feed`"),
    (
        "@feed fast\n1 2\n3 4\n",
        1,
        7,
        "bad number `fast` for `@feed`",
    ),
    ("@scale 0\n1 2\n3 4\n", 1, 8, "bad value `0` for `@scale`"),
    ("@offset 1\n1 2\n3 4\n", 1, 1, "`@offset` takes an offset"),
    (
        "@offset 1 2 3 4\n1 2\n3 4\n",
        1,
        15,
        "`@offset` takes an offset",
    ),
    (
        "@units mm\n@units um\n1 2\n3 4\n",
        2,
        1,
        "directive `@units` given twice",
    ),
    (
        "@ends periodic\n1 2\n3 4\n5 6\n",
        1,
        1,
        "periodic end conditions need a closed curve",
    ),
    (
        "1 2\n@units mm\n3 4\n",
        2,
        1,
        "directives must come before the first point",
    ),
    (
        "1 2\nx,y\n3 4\n",
        2,
        1,
        "header row of column names must come before the first point",
    ),
    ("x,z\n1,2\n", 1, 1, "must name columns `x` and `y`"),
    ("x,y,X\n1,2,3\n", 1, 5, "column `X` named twice"),
    ("1,,2\n", 1, 2, "empty field"),
    ("1,2,\n3,4\n", 1, 4, "empty field"),
    ("\"x,y\n", 1, 1, "unterminated quoted field"),
    (
        "1 2\r3 4\n",
        1,
        4,
        "carriage return not followed by a line feed",
    ),
    ("1 2 \"z\"x\n", 1, 8, "unexpected `x`"),
    ("@ units mm\n", 1, 2, "expected a directive name after `@`"),
    ("x,y,label\n0,0,a\n1,b,c\n", 3, 3, "bad number `b`"),
];

#[test]
fn every_error_is_located() {
    for &(src, line, col, message) in CASES {
        let err = match parse("t.txt", src, &ParseOptions::default()) {
            Ok(_) => panic!("{src:?} parsed"),
            Err(e) => e,
        };
        assert_eq!(
            err.location,
            Location { line, col },
            "{src:?}: {}",
            err.message
        );
        assert!(
            err.message.contains(message),
            "{src:?}: got {:?}",
            err.message
        );
        let text = err.render(Severity::Error);
        assert!(
            text.starts_with(&format!("t.txt:{line}:{col}: error: ")),
            "{text}"
        );
        assert!(text.contains('^'), "{text}");
    }
}

#[test]
fn duplicate_points_are_merged_with_a_located_warning() {
    let src = "1 2\n1 2\n3 4\n3 4\n5 7\n";
    let parsed = parse("d.txt", src, &ParseOptions::default()).unwrap();
    assert_eq!(parsed.blocks, 3);
    assert_eq!(parsed.toolpath.segments.len(), 2);
    let at: Vec<(usize, usize)> = parsed
        .warnings
        .iter()
        .map(|w| (w.location.line, w.location.col))
        .collect();
    assert_eq!(at, vec![(2, 1), (4, 1)]);
    assert!(
        parsed.warnings[0]
            .message
            .contains("repeats the previous one (line 1)")
    );
}

#[test]
fn closed_curve_may_repeat_its_first_point_silently() {
    let src = "@curve closed\n0 0\n10 0\n10 10\n0 0\n";
    let parsed = parse("c.txt", src, &ParseOptions::default()).unwrap();
    assert!(parsed.warnings.is_empty());
    assert_eq!(parsed.blocks, 3);
    assert_eq!(
        parsed.toolpath.segments.len(),
        3,
        "periodic: one piece per point"
    );
}

#[test]
fn clamped_ends_set_the_end_tangents() {
    let src = "@ends clamped 0 1 1 0\n0 0\n10 10\n20 10\n";
    let p = parse("c.txt", src, &ParseOptions::default()).unwrap();
    let segs = &p.toolpath.segments;
    let start = segs[0].curve.tangent(0.0);
    let last = segs.last().unwrap();
    let end = last.curve.tangent(last.curve.len);
    approx::assert_relative_eq!(
        start,
        nalgebra::Vector3::new(0.0, 1.0, 0.0),
        epsilon = 1e-12
    );
    approx::assert_relative_eq!(end, nalgebra::Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-12);
}

#[test]
fn nearly_coincident_points_are_merged_not_singular() {
    let src = "0 0\n50 50\n50 50.0000000000001\n100 0\n";
    let parsed = parse("n.txt", src, &ParseOptions::default()).unwrap();
    assert_eq!(parsed.blocks, 3);
    assert_eq!(parsed.warnings.len(), 1);
    assert_eq!(parsed.warnings[0].location.line, 3);
    assert!(parsed.toolpath.length().is_finite());
    assert_eq!(parsed.toolpath.segments.len(), 2);
}
