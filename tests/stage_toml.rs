//! Stage files: the shipped files parse, the default file equals the built-in stage, and bad
//! files fail with the key named and located.

use nanofeed::stage::Stage;

fn read(name: &str) -> String {
    std::fs::read_to_string(format!("{}/programs/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn default_file_equals_builtin() {
    let parsed = Stage::from_toml("stage-default.toml", &read("stage-default.toml")).unwrap();
    assert_eq!(parsed, Stage::builtin_default());
}

#[test]
fn shipped_stage_files_parse_with_expected_orders() {
    let table = [
        ("stage-default.toml", 5, true),
        ("stage-va.toml", 2, false),
        ("stage-jerk.toml", 3, false),
        ("stage-full.toml", 5, true),
    ];
    for (name, order, piezo) in table {
        let s = Stage::from_toml(name, &read(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.highest_limited_order(), order, "{name}");
        assert_eq!(s.axes[0].as_ref().unwrap().piezo.is_some(), piezo, "{name}");
        assert!(s.axes[2].is_none(), "{name}");
        assert_eq!(s.period_s(), 1.0 / 20_000.0);
    }
}

const GOOD: &str = r#"units = "um"
sample_rate_hz = 20000
[axes.x]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
"#;

/// Replaces `from` in GOOD by `to` and returns the error text and key.
fn broken(from: &str, to: &str) -> (String, Option<String>) {
    let text = GOOD.replace(from, to);
    assert_ne!(text, GOOD, "pattern {from} not found");
    let err = Stage::from_toml("bad.toml", &text).expect_err(&text);
    (err.to_string(), err.key)
}

#[test]
fn good_minimal_file_parses_integers_as_floats() {
    let s = Stage::from_toml("good.toml", GOOD).unwrap();
    assert_eq!(s.sample_rate_hz, 20000.0);
    assert_eq!(s.axes[0].as_ref().unwrap().velocity, 3000.0);
    assert!(s.axes[1].is_none());
    assert_eq!(s.highest_limited_order(), 2);
}

#[test]
fn bad_values_name_and_locate_the_key() {
    // (replace, with, key, text expected in the message, line:col of the value)
    let table = [
        (
            "velocity = 3000.0",
            "velocity = -3",
            "axes.x.velocity",
            "axes.x.velocity must be positive, got -3",
            "5:12",
        ),
        (
            "acceleration = 2.0e5",
            "acceleration = 0.0",
            "axes.x.acceleration",
            "must be positive, got 0",
            "6:16",
        ),
        (
            "acceleration = 2.0e5",
            "acceleration = nan",
            "axes.x.acceleration",
            "must be positive, got NaN",
            "6:16",
        ),
        (
            "travel = [0.0, 100.0]",
            "travel = [100.0, 0.0]",
            "axes.x.travel",
            "axes.x.travel must be [min, max] with finite min < max, got [100, 0]",
            "4:10",
        ),
        (
            "sample_rate_hz = 20000",
            "sample_rate_hz = 0",
            "sample_rate_hz",
            "sample_rate_hz must be positive",
            "2:18",
        ),
        (
            "units = \"um\"",
            "units = \"in\"",
            "units",
            "units must be one of",
            "1:9",
        ),
        (
            "acceleration = 2.0e5",
            "acceleration = 2.0e5\njerk = -1.0",
            "axes.x.jerk",
            "axes.x.jerk must be positive, got -1",
            "7:8",
        ),
        (
            "sample_rate_hz = 20000",
            "sample_rate_hz = 20000\ng28_position = [1.0, 2.0]",
            "g28_position",
            "g28_position must be [x, y, z], got 2 numbers",
            "3:16",
        ),
        (
            "sample_rate_hz = 20000",
            "sample_rate_hz = 20000\ng30_position = [150.0, 0.0, 0.0]",
            "g30_position",
            "x = 150 is not a finite position inside the travel (travel of x: [0, 100])",
            "3:16",
        ),
        (
            "sample_rate_hz = 20000",
            "sample_rate_hz = 20000\ng30_position = [50.0, nan, 0.0]",
            "g30_position",
            "y = NaN is not a finite position",
            "3:16",
        ),
    ];
    for (from, to, key, msg, at) in table {
        let (text, got_key) = broken(from, to);
        assert_eq!(got_key.as_deref(), Some(key), "{text}");
        assert!(text.contains(msg), "{text}");
        assert!(
            text.starts_with(&format!("bad.toml:{at}: error: ")),
            "{text}"
        );
        assert!(text.contains('^'), "caret expected: {text}");
    }
}

#[test]
fn unknown_and_missing_keys_are_located_errors() {
    let (text, _) = broken("velocity = 3000.0", "velocty = 3000.0");
    assert!(text.contains("unknown field `velocty`"), "{text}");
    assert!(text.starts_with("bad.toml:5:1: error: "), "{text}");

    let (text, _) = broken("units = \"um\"", "units = \"um\"\nfeeed = 3.0");
    assert!(text.contains("unknown field `feeed`"), "{text}");

    let (text, _) = broken("velocity = 3000.0\n", "");
    assert!(text.contains("missing field `velocity`"), "{text}");

    let (text, _) = broken("[axes.x]", "[axes.w]");
    assert!(text.contains("unknown field `w`"), "{text}");
}

#[test]
fn a_stage_needs_an_axis() {
    let err =
        Stage::from_toml("bad.toml", "units = \"um\"\nsample_rate_hz = 1\n[axes]\n").unwrap_err();
    assert_eq!(err.key.as_deref(), Some("axes"));
}

const PIEZO: &str = r#"
[axes.x.piezo]
moving_mass_kg = 0.15
flexure_stiffness_n_per_m = 1.0e6
blocked_force_n = 1000.0
free_stroke_um = 120.0
"#;

#[test]
fn piezo_parameters_are_checked() {
    let good = format!("{GOOD}{PIEZO}");
    let s = Stage::from_toml("p.toml", &good).unwrap();
    let p = s.axes[0].as_ref().unwrap().piezo.clone().unwrap();
    assert_eq!(p.damping_n_s_per_m, 0.0);
    assert_eq!(p.preload_n, 0.0);
    assert_eq!(p.retracted_at, 0.0);
    let table = [
        (
            "moving_mass_kg = 0.15",
            "moving_mass_kg = -1",
            "axes.x.piezo.moving_mass_kg",
        ),
        (
            "free_stroke_um = 120.0",
            "free_stroke_um = 0",
            "axes.x.piezo.free_stroke_um",
        ),
        (
            "free_stroke_um = 120.0",
            "free_stroke_um = 120.0\ndamping_n_s_per_m = -2",
            "axes.x.piezo.damping_n_s_per_m",
        ),
        (
            "free_stroke_um = 120.0",
            "free_stroke_um = 120.0\nretracted_at = 5.0",
            "axes.x.piezo.retracted_at",
        ),
        // 100 µm of travel needs F_b(1 − 100/105) ≥ 1e6·100e-6: 47.6 N < 100 N.
        (
            "free_stroke_um = 120.0",
            "free_stroke_um = 105.0",
            "axes.x.piezo",
        ),
    ];
    for (from, to, key) in table {
        let text = good.replace(from, to);
        let err = Stage::from_toml("p.toml", &text).expect_err(&text);
        assert_eq!(err.key.as_deref(), Some(key), "{err}");
        assert!(err.to_string().contains(key), "{err}");
    }
}

#[test]
fn syntax_errors_are_located() {
    let err = Stage::from_toml("s.toml", "units = \"um\"\nsample_rate_hz = = 3\n").unwrap_err();
    let text = err.to_string();
    assert!(text.starts_with("s.toml:2:"), "{text}");
    assert!(err.key.is_none());
}

#[test]
fn error_rendering_shows_line_and_caret() {
    let (text, _) = broken("velocity = 3000.0", "velocity = -3");
    assert!(text.contains("velocity = -3"), "{text}");
    assert!(text.contains("^^"), "{text}");
}

#[test]
fn stage_errors_convert_to_plain_diagnostics() {
    let err = Stage::from_toml(
        "bad.toml",
        &GOOD.replace("velocity = 3000.0", "velocity = -3"),
    )
    .unwrap_err();
    let text = err.to_string();
    let d: nanofeed::diag::Diagnostic = err.into();
    assert_eq!(d.location.line, 5);
    assert_eq!(d.render(nanofeed::diag::Severity::Error), text);
}

/// G28 and G30 go to the stage file's positions (machine coordinates, stage units) until
/// G28.1 / G30.1 store new ones; without the keys they go to the origin.
#[test]
fn g28_and_g30_go_to_the_stage_files_positions() {
    use nanofeed::pipeline::{JobOptions, program_toolpath};
    let text = GOOD.replace(
        "sample_rate_hz = 20000",
        "sample_rate_hz = 20000\ng28_position = [20.0, 0.0, 0.0]\ng30_position = [70.0, 0.0, 0.0]",
    );
    let stage = Stage::from_toml("homes.toml", &text).unwrap();
    assert_eq!(stage.homes.g28, [20.0, 0.0, 0.0]);
    // mm program on a µm stage: X0.05 is 50 µm.
    let ends = |stage: &Stage, src: &str| -> Vec<f64> {
        let (path, _) = program_toolpath("h.ngc", src, stage, &JobOptions::default()).unwrap();
        path.segments.iter().map(|s| s.curve.end().x).collect()
    };
    let src = "G21 G0 X0.05\nG28\nG0 X0.09\nG30\nG28 X0.04\nG0 X0.01\nG28.1\nG0 X0.06\nG28\nM2\n";
    let got = ends(&stage, src);
    let want = [50.0, 20.0, 90.0, 70.0, 40.0, 20.0, 10.0, 60.0, 10.0];
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
    }
    let origin = Stage::from_toml("good.toml", GOOD).unwrap();
    assert_eq!(ends(&origin, "G21 G0 X0.05\nG28\nM2\n"), [50.0, 0.0]);
}
