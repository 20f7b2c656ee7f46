//! Cutter radius compensation (G40–G42.1), tool length offsets (G43, G49) and G10 L1/L10/L11
//! with a tool table: differential tests against `rs274 -g -t TABLE` (ignored: they need
//! LinuxCNC, see `gcode_linuxcnc`), and the programs LinuxCNC refuses, which must be refused
//! here with a located error (without rs274: the message and the place).
//!
//! rs274 reads its tool table in inches (its machine unit); ours is read with
//! `LengthUnit::Inch`, so both sides use the same tools.

use crate::gcode_linuxcnc::{compare_options, compare_with, for_linuxcnc, rs274, run_with_table};
use nanofeed::program::tool_table::ToolTable;
use nanofeed::program::{ParseOptions, parse_program};
use nanofeed::units::LengthUnit;
use std::sync::Arc;

/// Tool 1: 2.54 mm (radius 1.27 mm), tool 2: 5.08 mm with a 0.5 in length offset, tool 3:
/// 0.5 mm in diameter (0.5 / 25.4 in), tool 4: a negative diameter (G41 becomes G42).
pub(crate) const TABLE: &str = "T1 P1 D0.1 ;a 2.54 mm cutter
T2 P2 D0.2 Z+0.5 X0.01
T3 P3 D0.019685039370078740
T4 P4 D-0.1
T5 P5
";

pub(crate) fn options() -> ParseOptions {
    ParseOptions {
        tool_table: Some(Arc::new(
            ToolTable::parse("tools.tbl", TABLE, LengthUnit::Inch).unwrap(),
        )),
        ..compare_options()
    }
}

/// Compensated programs: lines, arcs, inside and outside corners, entries and exits, both
/// sides, inline diameters, length offsets and table writes.
const PROGRAMS: &[(&str, &str)] = &[
    (
        "square_left.ngc",
        "G21 F100\nG0 X-5 Y-5\nG41 D1\nG1 X0 Y0\nX10\nY10\nX0\nY0\nG40 G1 X-5 Y-5\n",
    ),
    (
        "square_right.ngc",
        "G21 F100\nG0 X-5 Y-5\nG42 D1\nG1 X0 Y0\nX10\nY10\nX0\nY0\nG40 G0 X-5 Y-5\n",
    ),
    (
        "arcs.ngc",
        "G21 F100\nG0 X-10 Y0\nG42 D1\nG1 X0 Y0\nG1 X10 Y0\nG3 X20 Y0 R5\nG2 X30 Y0 R5\nG1 X30 Y-10\nG40\nG0 X40 Y-20\n",
    ),
    (
        "arc_entry.ngc",
        "G21 F100\nG41 D1\nG2 X10 Y0 R5\nG1 X10 Y10\nX0 Y10\nG40 G1 X-5 Y12\n",
    ),
    (
        "outside_arcs.ngc",
        "G21 F100\nG0 X0 Y-8\nG41 D3\nG1 X0 Y-4\nG3 X4 Y0 I0 J4\nG3 X0 Y4 I-4 J0\nG1 X-4 Y4\nG1 X-4 Y-4 \nG1 X0 Y-4\nG40 G1 X0 Y-8\n",
    ),
    (
        "inside_arc_arc.ngc",
        "G21 F100\nG0 X-20 Y0\nG42 D3\nG1 X-10 Y0\nG2 X0 Y0 R5\nG2 X10 Y0 R5\nG1 X20 Y0\nG40 G1 X25 Y5\n",
    ),
    (
        "inline_diameter.ngc",
        "G21 F100\nG0 X-3 Y-3\nG41.1 D0.8\nG1 X0 Y0\nX6 Y1\nX4 Y5\nX-1 Y3\nX0 Y0\nG40 G1 X-3 Y-3\nG42.1 D1.2 G1 X-6 Y0\nG3 X6 Y0 R6\nG40 G1 X9 Y0\n",
    ),
    (
        "negative_diameter.ngc",
        "G21 F100\nG0 X-5 Y-5\nG41 D4\nG1 X0 Y0\nX10\nY10\nG40 G1 X15 Y15\n",
    ),
    (
        "z_moves.ngc",
        "G21 F100\nG0 X-5 Y-5 Z2\nG42 D1\nG1 X0 Y0\nZ-1\nG4 P0.5\nX10\nZ1\nZ-1\nY10\nG40 G0 Z5\nX-5\n",
    ),
    (
        "incremental.ngc",
        "G21 G91 F100\nG0 X-5 Y-5\nG41 D1\nG1 X5 Y5\nX10\nY10\nG3 X-10 Y0 R5\nG40 G1 X-5 Y-5\nG90\n",
    ),
    (
        "shallow_corners.ngc",
        "G21 F100\nG0 X-5 Y0\nG41 D1\nG1 X0 Y0\nX10 Y0.2\nX20 Y0\nX30 Y-0.5\nX40 Y3\nG40 G1 X45 Y0\n",
    ),
    (
        "radius_zero.ngc",
        "G21 F100\nG41 D5\nG1 X5 Y0\nX5 Y5\nG40\nG41\nG1 X0 Y5\nG40 G1 X0 Y0\n",
    ),
    (
        "length_offset.ngc",
        "G21 F100\nG1 X1 Z1\nG43 H2\nG1 X2\nG1 Z0\nG43.1 Z0.3\nG1 X3 Z1\nG49\nG1 X4 Z0\n",
    ),
    (
        "g10_tools.ngc",
        "G21 F100\nG10 L1 P5 R0.5 Z1\nG0 X-5 Y-5\nG41 D5\nG1 X0 Y0\nX10\nY10\nG40 G1 X15 Y15\nG43 H5\nG1 Z2\nG10 L10 P5 Z0\nG43 H5\nG1 X16 Z1\nG10 L11 P5 Z0.5\nG43 H5\nG1 X17 Z0\n",
    ),
];

#[test]
#[ignore = "needs rs274 (LinuxCNC)"]
fn compensated_paths_match_linuxcnc() {
    let rs274 = rs274();
    let opts = options();
    let mut bad = Vec::new();
    let mut compared = 0;
    for (name, src) in PROGRAMS {
        match run_with_table(&rs274, &for_linuxcnc(src), TABLE) {
            Ok(canon) => bad.extend(compare_with(name, src, &canon, &opts, &mut compared)),
            Err(e) => bad.push(format!("{name}: rs274 failed: {e}")),
        }
    }
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
    // Not vacuous: the programs have about 90 moves.
    assert!(compared >= 80, "only {compared} moves compared");
}

/// Programs LinuxCNC refuses: (program, message, line, column).
const REFUSED: &[(&str, &str, usize, usize)] = &[
    (
        "G21 F100\nG41 D1\nG1 X10\nG1 Y10\nG1 X9.5\nG1 Y0\n",
        "Straight feed in concave corner cannot be reached by the tool without gouging",
        6,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X1\n",
        "Length of cutter compensation entry move is not greater than the tool radius",
        3,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG2 X1 Y0 R0.5\n",
        "Radius of cutter compensation entry arc is not greater than the tool radius",
        3,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG3 X12 Y0 R1\n",
        "Tool radius not less than arc radius with comp",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D7\nG1 X10\n",
        "Requested tool 7 not found in the tool table",
        2,
        5,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG42 D1\n",
        "Cannot turn cutter radius comp on when on",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG40\nG2 X20 R5\n",
        "must be straight, not an arc",
        5,
        1,
    ),
    (
        "G21 F100\nG41 D1.5\nG1 X10\n",
        "G41 requires D word to be a whole number",
        2,
        5,
    ),
    ("G21 F100\nG41.1\nG1 X10\n", "G41.1 with no D word", 2, 1),
    (
        "G21 F100\nG41 D1\nG1 X10\nG81 X12 Z-1 R1\n",
        "Cannot use canned cycles with cutter compensation on",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG28\n",
        "Cannot use g28 or g30 with cutter radius comp",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG53 G1 X20\n",
        "Cannot use g53 with cutter radius comp",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG5 X20 I1 J1 P1 Q1\n",
        "Cannot convert spline with cutter radius compensation",
        4,
        1,
    ),
    (
        "G21 F100\nG41 D1\nG1 X10\nG19\n",
        "Cannot change planes with cutter radius compensation on",
        4,
        1,
    ),
    (
        "G21 F100\nG43 H9\nG1 X10\n",
        "Requested tool 9 not found in the tool table",
        2,
        5,
    ),
    (
        "G21 F100\nG0 X-20 Y0\nG42 D3\nG1 X-10 Y0\nG2 X0 Y0 R5\nG2 X0.2 Y0 R0.1\n",
        "Tool radius not less than arc radius with comp",
        6,
        1,
    ),
];

#[test]
fn refused_programs_are_located_errors() {
    let opts = options();
    for &(src, message, line, col) in REFUSED {
        let e = parse_program("bad.ngc", src, &opts).expect_err(src);
        assert!(e.message.contains(message), "{src:?}: {}", e.message);
        assert_eq!(
            (e.location.line, e.location.col),
            (line, col),
            "{src:?}: {}",
            e.message
        );
        let shown = e.render(nanofeed::diag::Severity::Error);
        assert!(
            shown.contains(&format!("bad.ngc:{line}:{col}")) && shown.contains('^'),
            "{shown}"
        );
    }
}

#[test]
#[ignore = "needs rs274 (LinuxCNC)"]
fn refused_programs_are_refused_by_linuxcnc() {
    let rs274 = rs274();
    let mut bad = Vec::new();
    for &(src, message, _, _) in REFUSED {
        match run_with_table(&rs274, &for_linuxcnc(src), TABLE) {
            Ok(_) => bad.push(format!("{src:?}: LinuxCNC accepts it")),
            Err(e) if !e.contains(message) => {
                bad.push(format!("{src:?}: LinuxCNC says {e}, we say {message}"))
            }
            Err(_) => {}
        }
    }
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
}

/// The cutter of `lcnc_cam_nisley.ngc` (its `#1110`: 3.10 mm in tool slot 1), in inches.
const NISLEY_TABLE: &str = "T1 P1 D0.12204724409448819 ;3.10 mm\n";

/// The corpus cam (`G42 D1` around a shaft and a cam, G2/G3 in G90 and G91, Z passes)
/// planned with compensation moves as rs274 -t moves it, move by move.
#[test]
#[ignore = "needs ../shared/corpus and rs274 (LinuxCNC)"]
fn nisley_cam_matches_linuxcnc() {
    let rs274 = rs274();
    let path = crate::util::corpus_dir().join("lcnc_cam_nisley.ngc");
    let src = std::fs::read_to_string(&path).unwrap();
    let table = ToolTable::parse("nisley.tbl", NISLEY_TABLE, LengthUnit::Inch).unwrap();
    let opts = ParseOptions {
        tool_table: Some(Arc::new(table)),
        ..compare_options()
    };
    let canon = run_with_table(&rs274, &for_linuxcnc(&src), NISLEY_TABLE).unwrap();
    let mut compared = 0;
    let bad = compare_with("lcnc_cam_nisley.ngc", &src, &canon, &opts, &mut compared);
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
    // Not vacuous: the cam has over 100 compensated moves.
    assert!(compared >= 100, "only {compared} moves compared");
    // And the compensation is in effect: with a zero diameter the path differs.
    let zero = ToolTable::parse("zero.tbl", "T1 P1 D0\n", LengthUnit::Inch).unwrap();
    let opts = ParseOptions {
        tool_table: Some(Arc::new(zero)),
        ..compare_options()
    };
    let plain = compare_with("lcnc_cam_nisley.ngc", &src, &canon, &opts, &mut 0);
    assert!(
        !plain.is_empty(),
        "the uncompensated path matched the compensated one"
    );
}

/// `programs/kerf/outline.ngc` with `programs/kerf/tools.tbl` (millimetres) moves as rs274
/// moves it with the same table in inches. Both read it scaled by 1000 (every X Y I J and
/// the diameter): rs274 prints 0.1 µm, and moves shorter than a few print units are not
/// compared, which would leave out the 2 µm corner arcs of the programmed size.
#[test]
#[ignore = "needs rs274 (LinuxCNC)"]
fn kerf_example_matches_linuxcnc() {
    const SCALE: f64 = 1000.0;
    let rs274 = rs274();
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("programs/kerf");
    let text = std::fs::read_to_string(root.join("outline.ngc")).unwrap();
    let scaled = |word: &str| -> String {
        match word.split_at_checked(1) {
            Some((l, v)) if "XYIJ".contains(l) && !l.is_empty() => match v.parse::<f64>() {
                Ok(x) => format!("{l}{}", x * SCALE),
                Err(_) => word.to_string(),
            },
            _ => word.to_string(),
        }
    };
    let src: String = text
        .lines()
        .map(|l| {
            let code = l.split(';').next().unwrap_or("");
            code.split_whitespace()
                .map(scaled)
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    let table_text = std::fs::read_to_string(root.join("tools.tbl")).unwrap();
    let mut table = ToolTable::parse("tools.tbl", &table_text, LengthUnit::Mm).unwrap();
    for t in &mut table.tools {
        t.diameter *= SCALE;
    }
    let inches: String = table
        .tools
        .iter()
        .map(|t| format!("T{} P{} D{:.12}\n", t.number, t.pocket, t.diameter / 25.4))
        .collect();
    let opts = ParseOptions {
        tool_table: Some(Arc::new(table)),
        ..compare_options()
    };
    let canon = run_with_table(&rs274, &for_linuxcnc(&src), &inches).unwrap();
    let mut compared = 0;
    let bad = compare_with("outline.ngc", &src, &canon, &opts, &mut compared);
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
    // 13 programmed moves and the arcs of the outside corners.
    assert!(compared >= 15, "only {compared} moves compared");
}

/// `plan --tool-table`: the kerf example plans on the built-in stage, compensated (its
/// samples reach X = 82 µm, the outline's right edge at 80 µm plus the 2 µm kerf radius);
/// a bad table line is a located error with exit code 2 and no output file.
#[test]
fn plan_reads_the_tool_table() {
    let bin = env!("CARGO_BIN_EXE_nanofeed");
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("outline.csv");
    let run = |table: &std::path::Path, out: &std::path::Path| {
        std::process::Command::new(bin)
            .arg("plan")
            .arg(root.join("programs/kerf/outline.ngc"))
            .arg("--tool-table")
            .arg(table)
            .arg("-o")
            .arg(out)
            .output()
            .unwrap()
    };
    let ok = run(&root.join("programs/kerf/tools.tbl"), &out);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let max_x = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse::<f64>().ok())
        .fold(f64::MIN, f64::max);
    // Within the default blend tolerance (0.1 µm) of the compensated edge.
    assert!(
        (max_x - 82.0).abs() < 0.1 + 1e-9,
        "largest X {max_x} µm, not 82"
    );
    let bad = dir.path().join("bad.tbl");
    std::fs::write(&bad, "T1 P1 D0.004\nT2 P2 R0.1\n").unwrap();
    let bad_out = dir.path().join("bad.csv");
    let e = run(&bad, &bad_out);
    let stderr = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.tbl:2:7")
            && stderr.contains("unknown tool-table word `R`")
            && stderr.contains('^'),
        "{stderr}"
    );
    assert!(!bad_out.exists());
}
