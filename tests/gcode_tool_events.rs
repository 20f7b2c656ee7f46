//! Tool events from M codes (`[tool]`, `interp::tool_events`): where each switch lands on the
//! path (exact positions on straight lines), rests only when asked, power levels, the
//! plotter's M300, mapped codes from a stage file, and the located errors of bad I/O words.
//! End to end: the laser example's `tool`, `power` and `dout1` columns switch in the first
//! sample past the programmed position, M4 power is proportional to the planned speed and a
//! travel move never carries power.

use nanofeed::path::{OutputChange, RestKind, Toolpath};
use nanofeed::program::{ParseOptions, SwitchMode, parse_program};
use nanofeed::stage::Stage;

fn parse_with(text: &str, opts: &ParseOptions) -> Toolpath {
    let opts = ParseOptions {
        program_in_stage_units: true,
        exact: true,
        ..opts.clone()
    };
    match parse_program("t.ngc", text, &opts) {
        Ok(p) => p.toolpath,
        Err(d) => panic!("{d}"),
    }
}

fn parse(text: &str) -> Toolpath {
    parse_with(text, &ParseOptions::default())
}

fn error(text: &str) -> nanofeed::diag::Diagnostic {
    parse_program("t.ngc", text, &ParseOptions::default()).unwrap_err()
}

/// (u, on) of the tool events.
fn tool_events(tp: &Toolpath) -> Vec<(f64, bool)> {
    tp.outputs
        .iter()
        .filter_map(|e| match e.change {
            OutputChange::Tool { on } => Some((e.u, on)),
            _ => None,
        })
        .collect()
}

const COLLINEAR: &str = "G1 X10 F600\nM62 P1\nG1 X20\nM63 P1 G1 X30\nG1 X40\n";

#[test]
fn digital_outputs_switch_on_the_move_where_the_next_move_starts() {
    let tp = parse(COLLINEAR);
    assert_eq!(tool_events(&tp), [(10.0, true), (20.0, false)]);
    let digital: Vec<_> = tp
        .outputs
        .iter()
        .filter(|e| matches!(e.change, OutputChange::Digital { index: 1, .. }))
        .map(|e| (e.u, e.line))
        .collect();
    assert_eq!(digital, [(10.0, 2), (20.0, 4)]);
    // One straight line: no rest between start and end.
    assert_eq!(tp.rest_points.len(), 2, "{:?}", tp.rest_points);
    let s = tp.output_signals();
    let table = [
        (9.999, 0.0),
        (10.0, 1.0),
        (19.999, 1.0),
        (20.0, 0.0),
        (40.0, 0.0),
    ];
    for (u, d) in table {
        assert_eq!(s.digital_at(1, u), d, "u = {u}");
    }
}

#[test]
fn switch_rest_stops_at_every_switch() {
    let mut opts = ParseOptions::default();
    opts.tool.switch = SwitchMode::Rest;
    let tp = parse_with(COLLINEAR, &opts);
    let rests: Vec<_> = tp
        .rest_points
        .iter()
        .filter(|r| matches!(r.kind, RestKind::Tool { .. }))
        .map(|r| (r.u, r.kind))
        .collect();
    assert_eq!(
        rests,
        [
            (10.0, RestKind::Tool { on: true }),
            (20.0, RestKind::Tool { on: false })
        ]
    );
    assert_eq!(tool_events(&tp), [(10.0, true), (20.0, false)]);
}

#[test]
fn spindle_codes_set_power_and_m4_is_dynamic() {
    let tp = parse("M3 S500\nG1 X10 F600\nS250\nG1 X20\nM4 S800\nG1 X30\nM5\nG1 X40\n");
    let power: Vec<_> = tp
        .outputs
        .iter()
        .filter_map(|e| match e.change {
            OutputChange::Power { level, dynamic } => Some((e.u, level, dynamic)),
            _ => None,
        })
        .collect();
    assert_eq!(
        power,
        [
            (0.0, 0.5, false),
            (10.0, 0.25, false),
            (20.0, 0.8, true),
            (30.0, 0.0, false)
        ]
    );
    assert_eq!(tool_events(&tp), [(0.0, true), (30.0, false)]);
}

#[test]
fn the_plotter_m300_is_understood_and_other_s_values_are_located_errors() {
    let tp = parse("M300 S30\nG1 X10 F600\nM300 S50.00\nG1 X20\nM300 S255\nM18\n");
    assert_eq!(tool_events(&tp), [(0.0, true), (10.0, false)]);
    let e = error("G1 X1 F600\nM300 S45\n");
    assert_eq!((e.location.line, e.location.col), (2, 1));
    assert!(
        e.message.contains("M300 S45 is not mapped"),
        "{}",
        e.message
    );
    let e = error("M301\n");
    assert!(e.message.contains("unknown M code M301"), "{}", e.message);
}

#[test]
fn a_stage_file_maps_other_dialects() {
    let text = std::fs::read_to_string("programs/laser/stage-laser.toml").unwrap();
    let mapped = format!("{text}\n[tool.map]\n\"M106\" = \"on\"\n\"M107\" = \"off\"\n");
    let stage = Stage::from_toml("s.toml", &mapped).unwrap();
    let opts = ParseOptions {
        tool: stage.tool,
        ..ParseOptions::default()
    };
    let tp = parse_with("M106\nG1 X10 F600\nM107\nG1 X20\n", &opts);
    assert_eq!(tool_events(&tp), [(0.0, true), (10.0, false)]);
    let table = [
        ("\"M3\" = \"on\"", "M3 already has a meaning"),
        ("\"M106\" = \"up\"", "\"on\", \"off\" or \"ignore\""),
        ("\"X106\" = \"on\"", "expected `M<number>`"),
    ];
    for (entry, message) in table {
        let bad = format!("{text}\n[tool.map]\n{entry}\n");
        let e = Stage::from_toml("s.toml", &bad).unwrap_err();
        assert!(e.to_string().contains(message), "{entry}: {e}");
    }
    let bad = text.replace("switch = \"move\"", "switch = \"stop\"");
    let e = Stage::from_toml("s.toml", &bad).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("tool.switch"));
}

#[test]
fn bad_output_words_are_located_errors() {
    let table = [
        ("M62\n", (1, 1), "M62 needs a `P` word"),
        ("M62 P1.5\n", (1, 5), "not a whole number"),
        ("M64 P64\n", (1, 5), "from 0 to 63"),
        ("M67 E1\n", (1, 1), "M67 needs a `Q` word"),
        ("M68 Q2\n", (1, 1), "M68 needs a `E` word"),
        ("G1 X1 F60 E2\n", (1, 11), "`E` word with nothing to use it"),
    ];
    for (text, at, message) in table {
        let e = error(text);
        assert_eq!((e.location.line, e.location.col), at, "{text}");
        assert!(e.message.contains(message), "{text}: {}", e.message);
    }
    let tp = parse("M67 E2 Q0.75\nG1 X10 F600\nM68 E2 Q0.25\nG1 X20\n");
    let s = tp.output_signals();
    assert_eq!((s.analog_at(2, 5.0), s.analog_at(2, 15.0)), (0.75, 0.25));
}

#[test]
fn a_switch_at_a_blended_corner_sits_at_the_blend_middle() {
    let opts = ParseOptions {
        program_in_stage_units: true,
        ..ParseOptions::default()
    };
    let text = "G64 P0.1\nG1 X10 F600\nM62 P0\nG1 Y10\n";
    let tp = parse_program("t.ngc", text, &opts).unwrap().toolpath;
    assert_eq!(tp.rest_points.len(), 2, "the corner is blended");
    let [(u, true)] = tool_events(&tp)[..] else {
        panic!("{:?}", tp.outputs)
    };
    let p = tp.position(u);
    let corner = nalgebra::Vector3::new(10.0, 0.0, 0.0);
    assert!((p - corner).norm() <= 0.1 + 1e-9, "switch at {p:?}");
    assert!(p.x < 10.0 && p.y > 0.0, "inside the blend: {p:?}");
}

/// Rows of a CSV file by column name.
fn csv_columns(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let names = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    (names, rows)
}

/// Plans the laser example and checks its output columns against the program's events.
#[test]
fn laser_example_switches_in_the_sample_past_each_programmed_position() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("laser.csv");
    let program = "programs/laser/laser_m4.ngc";
    let stage = "programs/laser/stage-laser.toml";
    let run = crate::util::nanofeed(&[
        "plan",
        program,
        "--stage",
        stage,
        "--program-in-stage-units",
        "--columns",
        "feed,u,line,tool,power,dout1",
        "--quiet",
        "-o",
        crate::util::s(&out),
    ]);
    assert!(run.status.success(), "{}", crate::util::stderr(&run));
    let (names, rows) = csv_columns(&std::fs::read_to_string(&out).unwrap());
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    let (feed, u, line, tool, power, dout) = (
        col("feed"),
        col("u"),
        col("line"),
        col("tool"),
        col("power"),
        col("dout1"),
    );
    // The program's events, read independently of the planner.
    let text = std::fs::read_to_string(program).unwrap();
    let stage_text = std::fs::read_to_string(stage).unwrap();
    let opts = ParseOptions {
        program_in_stage_units: true,
        tool: Stage::from_toml("s", &stage_text).unwrap().tool,
        ..ParseOptions::default()
    };
    let tp = parse_program(program, &text, &opts).unwrap().toolpath;
    let switches = tool_events(&tp);
    assert_eq!(switches.len(), 6, "{switches:?}");
    for &(u_switch, on) in &switches {
        // The first row at or past the switch has the new state, the row before the old.
        let k = rows.iter().position(|r| r[u] >= u_switch).unwrap();
        assert_eq!(rows[k][tool], f64::from(u8::from(on)), "u = {u_switch}");
        if k > 0 && rows[k - 1][u] < u_switch {
            assert_eq!(
                rows[k - 1][tool],
                f64::from(u8::from(!on)),
                "u = {u_switch}"
            );
        }
    }
    let f_cap = 1200.0 / 60.0;
    let mut ramp = 0;
    for r in &rows {
        assert!(r[tool] == 0.0 || r[tool] == 1.0);
        assert!((0.0..=1.0).contains(&r[power]));
        match r[line] as usize {
            // M4 S600: 0.6 · |v| / F, the speed planned for this very sample.
            6 | 7 if r[tool] == 1.0 => {
                let want = (0.6 * r[feed] / f_cap).min(1.0);
                assert!((r[power] - want).abs() < 1e-12, "{r:?}");
                ramp += usize::from(r[feed] > 0.0 && r[feed] < 0.9 * f_cap);
            }
            // M3 S1000: constant full power while on (the M5 after it sits in the blend
            // of the next corner, on this block's blend piece).
            11 => assert_eq!(r[power], r[tool], "{r:?}"),
            // Travel moves and M62 cutting: no power.
            _ => assert_eq!(r[power], 0.0, "{r:?}"),
        }
        if r[line] as usize == 15 {
            assert_eq!(r[dout], r[tool], "output 1 is the beam");
        }
    }
    assert!(ramp > 10, "the M4 cut has a ramp ({ramp} rows)");
}

/// `check` refuses malformed output columns with the file, line and column of the value.
#[test]
fn check_verifies_the_output_columns_are_well_formed() {
    let dir = tempfile::tempdir().unwrap();
    let rows =
        |third: &str| format!("t,x,y,z,tool,power,dout2\n0,0,0,0,0,0,0\n5e-5,0,0,0,{third}\n");
    let table = [
        ("1,0.5,1", None),
        ("0.5,0,0", Some(("`tool` must be 0 or 1, got 0.5", ":3:12"))),
        (
            "1,1.5,0",
            Some(("`power` must be a number in [0, 1], got 1.5", ":3:14")),
        ),
        ("1,1,2", Some(("`dout2` must be 0 or 1, got 2", ":3:16"))),
    ];
    for (k, (third, want)) in table.into_iter().enumerate() {
        let file = dir.path().join(format!("f{k}.csv"));
        std::fs::write(&file, rows(third)).unwrap();
        let out = crate::util::nanofeed(&["check", crate::util::s(&file)]);
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            crate::util::stderr(&out)
        );
        match want {
            None => assert!(out.status.success(), "{third}: {text}"),
            Some((message, at)) => {
                assert_eq!(out.status.code(), Some(2), "{third}: {text}");
                assert!(
                    text.contains(message) && text.contains(at),
                    "{third}: {text}"
                );
            }
        }
    }
}
