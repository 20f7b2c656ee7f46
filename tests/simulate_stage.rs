//! The stage keys `simulate` reads: `[axes.*.control]` and the second-mode keys of
//! `[axes.*.piezo]`, parsed into the stage and, when bad, located errors naming the key.

use nanofeed::stage::{ControlKind, Stage};

const GOOD: &str = r#"units = "um"
sample_rate_hz = 20000
[axes.x]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
[axes.x.piezo]
moving_mass_kg = 0.15
flexure_stiffness_n_per_m = 1.0e6
blocked_force_n = 1000.0
free_stroke_um = 120.0
second_mode_hz = 2500.0
second_mode_gain = 0.05
[axes.x.control]
kind = "pi_notch"
bandwidth_hz = 80.0
feedforward = true
feedforward_gain = 0.9
noise_rms = 0.0005
noise_seed = 3
"#;

#[test]
fn control_and_second_mode_keys_parse() {
    let s = Stage::from_toml("good.toml", GOOD).unwrap();
    let axis = s.axes[0].as_ref().unwrap();
    let c = axis.control.as_ref().unwrap();
    assert_eq!(c.kind, ControlKind::PiNotch);
    assert_eq!(c.bandwidth_hz, Some(80.0));
    assert!(c.feedforward);
    assert_eq!(c.feedforward_gain, 0.9);
    assert_eq!(c.noise_rms, 0.0005);
    assert_eq!(c.noise_seed, 3);
    assert_eq!(c.kp_n_per_m, None);
    let m = axis.piezo.as_ref().unwrap().second_mode.unwrap();
    assert_eq!(
        (m.frequency_hz, m.gain, m.damping_ratio),
        (2500.0, 0.05, 0.01)
    );
}

#[test]
fn shipped_servo_stage_has_a_controller_on_every_axis() {
    let path = format!("{}/programs/stage-servo.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Stage::from_toml("stage-servo.toml", &std::fs::read_to_string(path).unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    for (_, axis) in s.present_axes() {
        assert!(axis.control.as_ref().unwrap().feedforward);
        assert!(axis.piezo.as_ref().unwrap().second_mode.is_some());
    }
    // Same limits as the built-in stage: only the servo model differs.
    let builtin = Stage::builtin_default();
    for k in 0..2 {
        let (a, b) = (
            s.axes[k].as_ref().unwrap(),
            builtin.axes[k].as_ref().unwrap(),
        );
        assert_eq!(
            (a.velocity, a.acceleration, a.jerk, a.jounce, a.crackle),
            (b.velocity, b.acceleration, b.jerk, b.jounce, b.crackle)
        );
    }
}

#[test]
fn bad_control_values_name_and_locate_the_key() {
    // (replace, with, key, text in the message, line:col)
    let table = [
        (
            "kind = \"pi_notch\"",
            "kind = \"lqr\"",
            "axes.x.control.kind",
            "must be \"pid\" or \"pi_notch\", got \"lqr\"",
            "15:8",
        ),
        (
            "bandwidth_hz = 80.0",
            "bandwidth_hz = -80.0",
            "axes.x.control.bandwidth_hz",
            "axes.x.control.bandwidth_hz must be ≥ 0.1 and < 10000, below the Nyquist \
             frequency, got -80",
            "16:16",
        ),
        (
            "feedforward_gain = 0.9",
            "feedforward_gain = -1.0",
            "axes.x.control.feedforward_gain",
            "must be ≥ 0 and < 10, got -1",
            "18:20",
        ),
        (
            "noise_seed = 3",
            "noise_seed = -3",
            "axes.x.control.noise_seed",
            "noise_seed must be ≥ 0, got -3",
            "20:14",
        ),
        (
            "bandwidth_hz = 80.0",
            "kp_n_per_m = nan",
            "axes.x.control.kp_n_per_m",
            "must be ≥ 0 and < 1e12, got NaN",
            "16:14",
        ),
        // Every control value has a physical range (issue #34: 1e-300 Hz hung `simulate`).
        (
            "bandwidth_hz = 80.0",
            "bandwidth_hz = 1e-300",
            "axes.x.control.bandwidth_hz",
            "axes.x.control.bandwidth_hz must be ≥ 0.1 and < 10000, below the Nyquist \
             frequency, got 1e-300",
            "16:16",
        ),
        (
            "bandwidth_hz = 80.0",
            "bandwidth_hz = 1e-310",
            "axes.x.control.bandwidth_hz",
            "got 1e-310",
            "16:16",
        ),
        (
            "bandwidth_hz = 80.0",
            "bandwidth_hz = 10000.0",
            "axes.x.control.bandwidth_hz",
            "< 10000, below the Nyquist frequency, got 10000",
            "16:16",
        ),
        (
            "bandwidth_hz = 80.0",
            "derivative_filter_hz = 0.01",
            "axes.x.control.derivative_filter_hz",
            "must be ≥ 0.1 and < 10000",
            "16:24",
        ),
        (
            "bandwidth_hz = 80.0",
            "notch_hz = 1e300",
            "axes.x.control.notch_hz",
            "got 1e300",
            "16:12",
        ),
        (
            "bandwidth_hz = 80.0",
            "notch_damping_ratio = 1e-9",
            "axes.x.control.notch_damping_ratio",
            "must be ≥ 1e-4 and ≤ 10, got 1e-9",
            "16:23",
        ),
        (
            "bandwidth_hz = 80.0",
            "kp_n_per_m = 1e300",
            "axes.x.control.kp_n_per_m",
            "must be ≥ 0 and < 1e12, got 1e300",
            "16:14",
        ),
        (
            "bandwidth_hz = 80.0",
            "ki_n_per_m_s = 1e19",
            "axes.x.control.ki_n_per_m_s",
            "< 1e18",
            "16:16",
        ),
        (
            "bandwidth_hz = 80.0",
            "kd_n_s_per_m = 1e9",
            "axes.x.control.kd_n_s_per_m",
            "< 1e8",
            "16:16",
        ),
        (
            "feedforward_gain = 0.9",
            "feedforward_gain = 1e6",
            "axes.x.control.feedforward_gain",
            "< 10, got 1e6",
            "18:20",
        ),
        (
            "noise_rms = 0.0005",
            "noise_rms = 1000.0",
            "axes.x.control.noise_rms",
            "< 100, got 1000",
            "19:13",
        ),
        // A notch key on a PID would be ignored: refused, located.
        (
            "kind = \"pi_notch\"\nbandwidth_hz = 80.0",
            "kind = \"pid\"\nnotch_hz = 411.0",
            "axes.x.control.notch_hz",
            "applies to kind = \"pi_notch\" only",
            "16:12",
        ),
        (
            "kind = \"pi_notch\"\nbandwidth_hz = 80.0",
            "notch_damping_ratio = 0.5",
            "axes.x.control.notch_damping_ratio",
            "this axis's controller is \"pid\" (the default)",
            "15:23",
        ),
        (
            "second_mode_gain = 0.05",
            "second_mode_gain = 0.0",
            "axes.x.piezo.second_mode_gain",
            "must be finite and non-zero, got 0",
            "13:20",
        ),
        (
            "second_mode_hz = 2500.0\n",
            "",
            "axes.x.piezo.second_mode_gain",
            "axes.x.piezo.second_mode_gain needs axes.x.piezo.second_mode_hz",
            "12:20",
        ),
        (
            "second_mode_gain = 0.05\n",
            "",
            "axes.x.piezo.second_mode_hz",
            "needs axes.x.piezo.second_mode_gain",
            "12:18",
        ),
    ];
    for (from, to, key, msg, at) in table {
        let text = GOOD.replace(from, to);
        assert_ne!(text, GOOD, "pattern {from} not found");
        let err = Stage::from_toml("bad.toml", &text).expect_err(&text);
        let rendered = err.to_string();
        assert_eq!(err.key.as_deref(), Some(key), "{rendered}");
        assert!(rendered.contains(msg), "{rendered}");
        assert!(
            rendered.starts_with(&format!("bad.toml:{at}: error: ")),
            "{rendered}"
        );
    }
}

#[test]
fn unknown_control_key_is_an_error() {
    let text = GOOD.replace("noise_seed = 3", "noise_sed = 3");
    let err = Stage::from_toml("bad.toml", &text).unwrap_err().to_string();
    assert!(err.contains("noise_sed"), "{err}");
    assert!(err.starts_with("bad.toml:20:"), "{err}");
}
