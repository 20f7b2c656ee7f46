//! The shared corpus of real CAM output (`../shared/corpus/` beside the repository):
//! every file parses, or fails with a located error for a feature we do not support. Ignored
//! by default (a clone has no corpus); run with `--ignored corpus::`, it fails without one.

use nanofeed::program::{ParseOptions, parse_program};
use std::path::PathBuf;

/// Messages that name a deliberately unsupported feature, or a code LinuxCNC rejects too
/// (`tests/gcode_corpus.rs` checks that against rs274).
const UNSUPPORTED: &[&str] = &["is not supported", "are not supported", "unknown M code"];

use crate::util::corpus_dir;

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_parses_or_names_the_unsupported_feature() {
    let dir = corpus_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    files.sort();
    let mut parsed = 0;
    for path in &files {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        match parse_program(&name, &text, &ParseOptions::default()) {
            Ok(p) => {
                parsed += 1;
                let tp = &p.toolpath;
                assert!(tp.length() > 0.0, "{name}: empty path");
                assert!(p.blocks > 0, "{name}");
                eprintln!(
                    "{name}: {} blocks, {} segments, {:.1} um, {} rest points, {} warnings",
                    p.blocks,
                    tp.segments.len(),
                    tp.length(),
                    tp.rest_points.len(),
                    p.warnings.len()
                );
            }
            Err(d) => {
                assert!(
                    UNSUPPORTED.iter().any(|m| d.message.contains(m)),
                    "{name}: failed for a reason other than an unsupported feature:\n{d}"
                );
                assert!(d.location.line >= 1);
            }
        }
    }
    // The corpus is chosen to be readable: most of it must parse.
    assert!(
        parsed * 2 > files.len(),
        "only {parsed} of {} parsed",
        files.len()
    );
}

/// `pygcode_star_trek.tap` (LinuxCNC laser: `S12000 M3`, then `M62 P1` / `M63 P1` before every
/// cut and travel) planned as `nanofeed plan FILE --fit --extra-axes ignore --columns
/// u,tool,power,dout1`: `dout1` and `tool` change in the first sample at or past each
/// programmed switch (within one servo period of it), never elsewhere; the power is S/s_max
/// clipped to 1 while cutting and 0 on every travel move; no rest point is added.
#[test]
#[ignore = "needs ../shared/corpus"]
fn star_trek_laser_switches_on_the_move_at_its_programmed_positions() {
    use nanofeed::path::{MotionKind, OutputChange, RestKind};
    use nanofeed::pipeline::{JobOptions, Scaling, program_toolpath};
    use nanofeed::program::ExtraAxes;
    use nanofeed::stage::Stage;
    let path = corpus_dir().join("pygcode_star_trek.tap");
    let text = std::fs::read_to_string(&path).unwrap();
    let stage = Stage::builtin_default();
    let options = JobOptions {
        parse: ParseOptions {
            stage_unit: stage.units,
            extra_axes: ExtraAxes::Ignore,
            ..ParseOptions::default()
        },
        scaling: Scaling::Fit(None),
        ..JobOptions::default()
    };
    let (tp, _) = program_toolpath("star_trek", &text, &stage, &options).unwrap();
    let switches: Vec<(f64, bool)> = tp
        .outputs
        .iter()
        .filter_map(|e| match e.change {
            OutputChange::Digital { index: 1, on } => Some((e.u, on)),
            _ => None,
        })
        .collect();
    assert!(switches.len() > 20, "{switches:?}");
    assert!(
        !tp.rest_points
            .iter()
            .any(|r| matches!(r.kind, RestKind::Tool { .. })),
        "switches on the move add no rest"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("star.csv");
    let run = crate::util::nanofeed(&[
        "plan",
        crate::util::s(&path),
        "--fit",
        "--extra-axes",
        "ignore",
        "--columns",
        "u,tool,power,dout1",
        "--quiet",
        "-o",
        crate::util::s(&out),
    ]);
    assert!(run.status.success(), "{}", crate::util::stderr(&run));
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,z,u,tool,power,dout1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let (u, tool, power, dout) = (4, 5, 6, 7);
    let signals = tp.output_signals();
    let mut changes = 0;
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[dout], r[tool], "the tool follows output 1 (row {k})");
        assert_eq!(r[dout], signals.digital_at(1, r[u]), "row {k}");
        if k > 0 && r[dout] != rows[k - 1][dout] {
            changes += 1;
            // A switch lies in (u_{k-1}, u_k]: this is the first sample past it.
            let (a, b) = (rows[k - 1][u], r[u]);
            assert!(
                switches
                    .iter()
                    .any(|&(us, on)| a < us && us <= b && r[dout] == f64::from(u8::from(on))),
                "row {k}: output 1 changes between u = {a} and {b} without a switch there"
            );
        }
        let seg = &tp.segments[tp.locate(r[u])];
        if seg.meta.kind == MotionKind::Rapid {
            assert_eq!(r[power], 0.0, "row {k}: a travel move carries power");
        } else {
            assert_eq!(
                r[power], r[tool],
                "row {k}: S12000 over s_max 1000 is full power"
            );
        }
    }
    // Consecutive switches at one u (zero-length moves) show as one change or none.
    assert!(
        changes > 20 && changes <= switches.len(),
        "{changes} changes"
    );
}
