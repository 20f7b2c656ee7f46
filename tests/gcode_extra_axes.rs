//! `--extra-axes error|ignore|tool`: program axes the stage lacks. Library behaviour on exact
//! cases (projection, the tool switch split at its closed-form crossing, rest points), the
//! stage-file key, and the CLI end to end on the plotter example: every tool switch happens at
//! rest and the setpoint file passes `nanofeed check`.

use nanofeed::path::RestKind;
use nanofeed::program::{ExtraAxes, ParseOptions, parse_program};
use nanofeed::stage::Stage;
use nanofeed::units::LengthUnit;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

fn xy_stage(mode: ExtraAxes) -> ParseOptions {
    ParseOptions {
        stage_unit: LengthUnit::Mm,
        stage_axes: [true, true, false],
        extra_axes: mode,
        // The geometry as programmed (no G64 blending of the corners).
        exact: true,
        ..ParseOptions::default()
    }
}

#[test]
fn error_mode_names_the_block_and_the_options() {
    let src = "G21 F60\nG0 Z0\nG1 X1\nG0 Z5\n";
    let d = parse_program("p.ngc", src, &xy_stage(ExtraAxes::Error)).unwrap_err();
    assert_eq!((d.location.line, d.location.col), (4, 4), "{d}");
    assert!(d.message.contains("no z axis"), "{d}");
    assert!(d.message.contains("--extra-axes ignore"), "{d}");
}

#[test]
fn ignore_mode_projects_and_z_alone_takes_no_path() {
    let src = "G21 F60\nG0 Z5\nG1 X1 Z-1\nG0 Z5\nG3 X1 Y2 I0 J1 Z3\nG0 A30\n";
    let p = parse_program("p.ngc", src, &xy_stage(ExtraAxes::Ignore)).unwrap();
    let tp = &p.toolpath;
    for s in &tp.segments {
        for k in 0..=8 {
            let p = s.curve.position(s.curve.len * k as f64 / 8.0);
            assert_eq!(p.z, 0.0, "z of line {} at {k}/8", s.meta.line);
        }
    }
    // Only the X line and the half circle remain, at their projected lengths.
    let lines: Vec<usize> = tp.segments.iter().map(|s| s.meta.line).collect();
    assert_eq!(lines.first(), Some(&3));
    assert!(lines.iter().all(|&l| l == 3 || l == 5), "{lines:?}");
    let length: f64 = tp.segments.iter().map(|s| s.curve.arc_length()).sum();
    assert!(
        (length - (1.0 + std::f64::consts::PI)).abs() < 1e-6,
        "{length}"
    );
    assert!(
        tp.rest_points
            .iter()
            .all(|r| !matches!(r.kind, RestKind::Tool { .. }))
    );
}

#[test]
fn tool_mode_switches_at_rest_points_and_splits_crossing_lines() {
    // Pen up, rapid over, a ramp from Z1 down to Z-1 along X (crossing Z0 at X = 2.5), a cut,
    // pen up.
    let src = "G21 F60\nG0 Z1\nG0 X0 Y1\nG1 X5 Z-1\nG1 Y3\nG0 Z2\nG0 X0\n";
    let p = parse_program("p.ngc", src, &xy_stage(ExtraAxes::Tool)).unwrap();
    let tp = &p.toolpath;
    let switches: Vec<(f64, bool)> = tp
        .rest_points
        .iter()
        .filter_map(|r| match r.kind {
            RestKind::Tool { on } => Some((r.u, on)),
            _ => None,
        })
        .collect();
    // Start: Z0 is at the tool height (on); Z1 switches off; the ramp's crossing switches on;
    // Z2 switches off.
    assert_eq!(
        switches.iter().map(|s| s.1).collect::<Vec<_>>(),
        [true, false, true, false]
    );
    let crossing = tp.position(switches[2].0);
    assert!(
        (crossing - nalgebra::Vector3::new(2.5, 1.0, 0.0)).norm() < 1e-12,
        "{crossing}"
    );
    // The state along the path: off on the way over, on from the crossing through the cut.
    let u_over = 0.5;
    assert_eq!(tp.tool_on(u_over), Some(false));
    assert_eq!(tp.tool_on(switches[2].0 + 0.1), Some(true));
    assert_eq!(tp.tool_on(switches[3].0 - 0.1), Some(true));
    assert_eq!(tp.tool_on(tp.length()), Some(false));
    // A `--tool-z` above the pen's up height keeps it on throughout.
    let high = ParseOptions {
        tool_z: 10.0,
        ..xy_stage(ExtraAxes::Tool)
    };
    let p = parse_program("p.ngc", src, &high).unwrap();
    assert_eq!(p.toolpath.tool_on(p.toolpath.length() / 2.0), Some(true));
}

#[test]
fn stage_file_key() {
    let text = std::fs::read_to_string("programs/plotter/stage-plotter.toml").unwrap();
    let stage = Stage::from_toml("stage-plotter.toml", &text).unwrap();
    assert_eq!(stage.extra_axes, Some(ExtraAxes::Tool));
    let bad = text.replace("extra_axes = \"tool\"", "extra_axes = \"drop\"");
    let e = Stage::from_toml("s.toml", &bad).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("extra_axes"));
    assert!(e.to_string().contains("\"drop\""), "{e}");
}

/// Plans the plotter example with the CLI, checks the file, and reads the `tool` column.
#[test]
fn plotter_example_plans_checks_and_switches_at_rest() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pen.csv");
    let program = "programs/plotter/pen_plot.ngc";
    let run = Command::new(BIN)
        .args([
            "plan",
            program,
            "--stage",
            "programs/plotter/stage-plotter.toml",
            "-o",
        ])
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let check = Command::new(BIN)
        .args(["check"])
        .arg(&out)
        .args([
            "--stage",
            "programs/plotter/stage-plotter.toml",
            "--program",
            program,
        ])
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,z,tool"));
    let rows: Vec<[f64; 5]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect();
    let mut switches = 0;
    for w in rows.windows(3) {
        assert!(w[1][4] == 0.0 || w[1][4] == 1.0);
        if w[1][4] != w[0][4] {
            switches += 1;
            // At rest: the rows around the switch are at the same point.
            let step = (w[1][1] - w[0][1]).hypot(w[1][2] - w[0][2]);
            assert!(
                step < 1e-6,
                "moving at a tool switch (t = {}): step {step} um",
                w[1][0]
            );
        }
    }
    // Three squares and a circle: four pen-down strokes, each on and off.
    assert_eq!(switches, 8, "tool switches");
    let down = rows.iter().filter(|r| r[4] == 1.0).count();
    assert!(
        down * 4 > rows.len(),
        "pen down on {down} of {} rows",
        rows.len()
    );
    // The same with the flag on the built-in stage.
    let run = Command::new(BIN)
        .args(["plan", program, "--extra-axes", "tool", "--quiet", "-o"])
        .arg(dir.path().join("b.csv"))
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let flagless = Command::new(BIN)
        .args(["plan", program, "--quiet", "-o"])
        .arg(dir.path().join("c.csv"))
        .output()
        .unwrap();
    assert_eq!(flagless.status.code(), Some(2));
    let err = String::from_utf8_lossy(&flagless.stderr);
    assert!(err.contains("--extra-axes"), "{err}");
}

#[test]
fn canned_cycle_holes_are_rest_points_on_an_xy_stage() {
    // Three collinear holes: without the Z strokes nothing else would stop the stage there.
    let src = "G21 F60\nG0 Z5\nG99 G81 X1 Y0 Z-1 R1\nX2\nX3\nG80\n";
    for mode in [ExtraAxes::Ignore, ExtraAxes::Tool] {
        let p = parse_program("p.ngc", src, &xy_stage(mode)).unwrap();
        let tp = &p.toolpath;
        for x in [1.0, 2.0, 3.0] {
            let stops = tp
                .rest_points
                .iter()
                .filter(|r| (tp.position(r.u) - nalgebra::Vector3::new(x, 0.0, 0.0)).norm() < 1e-12)
                .count();
            assert!(stops >= 1, "{mode:?}: no rest point at hole x = {x}");
        }
        assert!(
            tp.segments.iter().all(|s| (0..=8).all(|k| s
                .curve
                .position(s.curve.len * k as f64 / 8.0)
                .z
                == 0.0))
        );
    }
}
