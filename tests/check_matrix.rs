//! The adversarial matrix of `nanofeed check`: files that exceed exactly one limit by 1 % (each
//! order 1…5 on each axis, travel, period jitter) fail naming that axis and quantity; the same
//! files against limits 1 % above their peaks pass; not starting or ending at rest fails on that
//! axis; malformed input (truncated, header only, NaN/inf, corrupted binary headers, truncated
//! frames) is an error (exit 2); a limit the samples cannot resolve at a high rate is reported
//! unverifiable, never passed.
//!
//! The peaks are computed here independently of the checker, from its documented definition:
//! Δⁿx_k/Tⁿ = Σᵢ (−1)ⁱ C(n, i) x_{k−i}/Tⁿ over the samples with the first held five periods
//! before and the last five after.

use nanofeed::check::{CheckError, CheckReport, Quantity, check_stream};
use nanofeed::emit::bin::header_bytes;
use nanofeed::stage::{AXIS_NAMES, Axis, Stage};
use nanofeed::units::LengthUnit;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");
const RATE_HZ: f64 = 20_000.0;
const PERIOD_S: f64 = 1.0 / RATE_HZ;
/// Held samples on each side, as the checker pads.
const PADDING: usize = 5;
/// The factor by which one limit is exceeded (or undercut).
const EXCESS: f64 = 1.01;
const HELD_AT: f64 = 50.0;

/// A rest-to-rest cosine move of one axis (x = 20 + 10(1 − cos(πt/D))/2, D = 20 ms); the other
/// axes held at 50.
fn samples(axis: usize) -> Vec<(f64, [f64; 3])> {
    let duration_s = 0.02;
    let n = (duration_s / PERIOD_S).round() as usize;
    (0..=n)
        .map(|k| {
            let t = k as f64 * PERIOD_S;
            let mut x = [HELD_AT; 3];
            x[axis] = 20.0 + 10.0 * (1.0 - (std::f64::consts::PI * t / duration_s).cos()) / 2.0;
            (t, x)
        })
        .collect()
}

/// Largest |Δⁿx/Tⁿ| of one axis for n = 1…5, independently of the checker.
fn peaks(rows: &[(f64, [f64; 3])], axis: usize) -> [f64; 5] {
    let first = rows[0].1[axis];
    let last = rows[rows.len() - 1].1[axis];
    let mut x = vec![first; PADDING];
    x.extend(rows.iter().map(|r| r.1[axis]));
    x.extend(std::iter::repeat_n(last, PADDING));
    let binomial = |n: usize, i: usize| -> f64 {
        (0..i).fold(1.0, |c, j| c * (n - j) as f64 / (j + 1) as f64)
    };
    let mut peak = [0.0f64; 5];
    for (n, p) in (1..=5).zip(peak.iter_mut()) {
        for k in PADDING..x.len() {
            let d: f64 = (0..=n)
                .map(|i| (if i % 2 == 0 { 1.0 } else { -1.0 }) * binomial(n, i) * x[k - i])
                .sum();
            *p = p.max(d.abs() / PERIOD_S.powi(n as i32));
        }
    }
    peak
}

/// A three-axis stage whose every limit is `factor` × the samples' peak of that order (each
/// axis its own peaks; a still axis gets the moving axis's limits).
fn stage_at(peaks: [f64; 5], factor: f64) -> Stage {
    let axis = Axis {
        travel: [0.0, 100.0],
        velocity: peaks[0] * factor,
        acceleration: peaks[1] * factor,
        jerk: Some(peaks[2] * factor),
        jounce: Some(peaks[3] * factor),
        crackle: Some(peaks[4] * factor),
        piezo: None,
        control: None,
    };
    Stage {
        units: LengthUnit::Um,
        sample_rate_hz: RATE_HZ,
        feed: None,
        axes: [Some(axis.clone()), Some(axis.clone()), Some(axis)],
        extra_axes: None,
        homes: Default::default(),
        tool: Default::default(),
        blend_tolerance: None,
    }
}

fn csv(rows: &[(f64, [f64; 3])]) -> String {
    let mut s = String::from("t,x,y,z\n");
    for (t, x) in rows {
        s.push_str(&format!("{t},{},{},{}\n", x[0], x[1], x[2]));
    }
    s
}

fn check(text: &str, stage: &Stage) -> Result<CheckReport, CheckError> {
    check_stream("matrix.csv", Box::new(text.as_bytes()), stage, None)
}

fn failing(report: &CheckReport) -> Vec<(String, Quantity)> {
    report
        .rows
        .iter()
        .filter(|r| !r.holds())
        .map(|r| (r.axis.clone(), r.quantity))
        .collect()
}

fn set_limit(stage: &mut Stage, order: usize, value: f64) {
    for a in stage.axes.iter_mut().flatten() {
        match order {
            1 => a.velocity = value,
            2 => a.acceleration = value,
            3 => a.jerk = Some(value),
            4 => a.jounce = Some(value),
            _ => a.crackle = Some(value),
        }
    }
}

#[test]
fn one_order_exceeded_by_one_percent_fails_on_that_axis_and_order_only() {
    for (axis, name) in AXIS_NAMES.iter().enumerate() {
        let rows = samples(axis);
        let p = peaks(&rows, axis);
        let text = csv(&rows);
        for order in 1..=5 {
            let mut stage = stage_at(p, 2.0);
            set_limit(&mut stage, order, p[order - 1] / EXCESS);
            let report = check(&text, &stage).unwrap();
            assert_eq!(
                failing(&report),
                [(name.to_string(), Quantity::DERIVATIVES[order - 1])],
                "axis {axis} order {order}"
            );
        }
    }
}

#[test]
fn limits_one_percent_above_every_peak_pass() {
    for axis in 0..3 {
        let rows = samples(axis);
        let report = check(&csv(&rows), &stage_at(peaks(&rows, axis), EXCESS)).unwrap();
        assert!(report.ok, "{}", report.table("um"));
    }
}

#[test]
fn travel_exceeded_by_one_percent_of_the_span() {
    let rows = samples(0);
    let p = peaks(&rows, 0);
    // The move spans x ∈ [20, 30]: travel [0, 30/1.01] is left by 1 % of its span.
    for (hi, fails) in [(30.0 / EXCESS, true), (30.0 / (2.0 - EXCESS), false)] {
        let mut stage = stage_at(p, 2.0);
        stage.axes[0].as_mut().unwrap().travel = [0.0, hi];
        let report = check(&csv(&rows), &stage).unwrap();
        let want = if fails {
            vec![("x".to_string(), Quantity::TravelMax)]
        } else {
            vec![]
        };
        assert_eq!(failing(&report), want, "travel max {hi}");
    }
    // And the lower end: x_min = 20, (hi − 20)/(hi − lo) = 1.01.
    let mut stage = stage_at(p, 2.0);
    let hi = 100.0;
    let lo = hi - (hi - 20.0) / EXCESS;
    stage.axes[0].as_mut().unwrap().travel = [lo, hi];
    let report = check(&csv(&rows), &stage).unwrap();
    assert_eq!(failing(&report), [("x".to_string(), Quantity::TravelMin)]);
}

#[test]
fn period_jitter_of_one_percent_above_the_tolerance_fails() {
    let rows = samples(1);
    let stage = stage_at(peaks(&rows, 1), 2.0);
    let tolerance = nanofeed::check::PERIOD_REL_TOL * PERIOD_S;
    for (shift, fails) in [
        (EXCESS * tolerance, true),
        ((2.0 - EXCESS) * tolerance, false),
    ] {
        let mut jittered = rows.clone();
        jittered[100].0 += shift;
        let report = check(&csv(&jittered), &stage).unwrap();
        let want = if fails {
            vec![("time".to_string(), Quantity::Period)]
        } else {
            vec![]
        };
        assert_eq!(failing(&report), want, "shift {shift:e}");
    }
}

/// A first (or last) step of δ = 10·a·T² with the acceleration limit at δ/(1.01·T²): the stage
/// is not at rest there. The step is also an acceleration of δ/T², so both rows of that axis
/// fail, and nothing else.
#[test]
fn not_at_rest_at_the_start_or_the_end_fails_on_that_axis() {
    for (axis, name) in AXIS_NAMES.iter().enumerate() {
        for at_end in [false, true] {
            let base = samples(axis);
            let p = peaks(&base, axis);
            let delta = 10.0 * p[1] * PERIOD_S * PERIOD_S;
            let mut rows = base.clone();
            if at_end {
                let (t, mut x) = rows[rows.len() - 1];
                x[axis] += delta;
                rows.push((t + PERIOD_S, x));
            } else {
                for r in rows.iter_mut() {
                    r.0 += PERIOD_S;
                }
                let mut x = rows[0].1;
                x[axis] -= delta;
                rows.insert(0, (0.0, x));
            }
            let q = peaks(&rows, axis);
            let mut stage = stage_at(q, 2.0);
            set_limit(&mut stage, 2, delta / (PERIOD_S * PERIOD_S) / EXCESS);
            let report = check(&csv(&rows), &stage).unwrap();
            let rest = if at_end {
                Quantity::EndAtRest
            } else {
                Quantity::StartAtRest
            };
            let name = name.to_string();
            let want = if at_end {
                vec![(name.clone(), Quantity::Acceleration), (name, rest)]
            } else {
                vec![(name.clone(), rest), (name, Quantity::Acceleration)]
            };
            let mut got = failing(&report);
            got.sort_by_key(|(_, q)| q.name());
            let mut want = want;
            want.sort_by_key(|(_, q)| q.name());
            assert_eq!(got, want, "axis {axis} at_end {at_end}");
        }
    }
}

fn bin_file(period_s: f64, count: u64, frames: &[[f64; 4]]) -> Vec<u8> {
    let mut b = header_bytes(&["t", "x", "y", "z"], period_s, count);
    for f in frames {
        for v in f {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    b
}

fn check_bytes(bytes: &[u8], stage: &Stage) -> Result<CheckReport, CheckError> {
    check_stream("matrix.bin", Box::new(bytes), stage, None)
}

fn still_frames(n: usize) -> Vec<[f64; 4]> {
    (0..n)
        .map(|k| [k as f64 * PERIOD_S, 50.0, 50.0, 50.0])
        .collect()
}

#[test]
fn malformed_input_is_an_error_not_a_verdict() {
    let rows = samples(0);
    let stage = stage_at(peaks(&rows, 0), 2.0);
    let text = csv(&rows);
    let cut = &text[..text.len() / 2 + 3];
    let csv_cases: Vec<(&str, String)> = vec![
        ("header only", "t,x,y,z\n".into()),
        ("empty", String::new()),
        ("truncated row", cut.rsplit_once(',').unwrap().0.to_string()),
        ("NaN", text.replacen(",50,", ",NaN,", 1)),
        ("inf", text.replacen(",50,", ",inf,", 1)),
        ("-inf time", text.replacen("\n0,", "\n-inf,", 1)),
        (
            "no header",
            text.lines().skip(1).collect::<Vec<_>>().join("\n"),
        ),
    ];
    for (what, input) in csv_cases {
        assert!(check(&input, &stage).is_err(), "{what} was checked");
    }
    let good = bin_file(PERIOD_S, 10, &still_frames(10));
    assert!(check_bytes(&good, &stage).unwrap().ok);
    let mut bin_cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated frame", good[..good.len() - 3].to_vec()),
        ("header only", bin_file(PERIOD_S, 0, &[])),
        ("truncated header", good[..20].to_vec()),
        ("count mismatch", bin_file(PERIOD_S, 11, &still_frames(10))),
    ];
    for period in [f64::NAN, 0.0, -PERIOD_S, f64::INFINITY] {
        bin_cases.push(("header period", bin_file(period, 10, &still_frames(10))));
    }
    for (k, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
        .into_iter()
        .enumerate()
    {
        for column in 0..4 {
            let mut frames = still_frames(10);
            frames[3 + k][column] = bad;
            bin_cases.push(("non-finite value", bin_file(PERIOD_S, 10, &frames)));
        }
    }
    let mut bad_version = good.clone();
    bad_version[8] = 7;
    bin_cases.push(("version", bad_version));
    let mut huge_names = good.clone();
    huge_names[32..36].copy_from_slice(&u32::MAX.to_le_bytes());
    bin_cases.push(("names length", huge_names));
    let mut no_t = good.clone();
    no_t[36] = b'q';
    bin_cases.push(("no t column", no_t));
    for (what, bytes) in bin_cases {
        let result = check_bytes(&bytes, &stage);
        assert!(result.is_err(), "{what}: {:?}", result.map(|r| r.ok));
    }
}

/// At 10 MHz the rounding allowance of the jerk difference, 8·ε·|x|/T³, is 8.9e7 µm/s³ for
/// |x| ≤ 50 µm: a file with a jerk of 1.5 × a 5e7 limit hides inside it, and is reported
/// unverifiable (exit 1 from the command, with the words in the table), not passed.
#[test]
fn a_limit_below_the_rounding_at_high_rates_is_unverifiable() {
    let rate = 1e7;
    let period = 1.0 / rate;
    let jerk_limit = 5e7;
    // x = 50 + A(τ − sin(2πτ)/2π), τ = t/D: at rest at both ends, |j| ≤ A(2π)²/D³ = 1.5·limit.
    let duration_s: f64 = 1e-4;
    let two_pi = 2.0 * std::f64::consts::PI;
    let amplitude = 1.5 * jerk_limit * duration_s.powi(3) / (two_pi * two_pi);
    let mut text = String::from("t,x,y,z\n");
    for k in 0..=1000 {
        let t = k as f64 * period;
        let tau = t / duration_s;
        let x = 50.0 + amplitude * (tau - (two_pi * tau).sin() / two_pi);
        text.push_str(&format!("{t},{x},50,50\n"));
    }
    let axis = Axis {
        travel: [0.0, 100.0],
        velocity: 1e6,
        acceleration: 1e12,
        jerk: Some(jerk_limit),
        jounce: None,
        crackle: None,
        piezo: None,
        control: None,
    };
    let stage = Stage {
        units: LengthUnit::Um,
        sample_rate_hz: rate,
        feed: None,
        axes: [Some(axis.clone()), Some(axis.clone()), Some(axis)],
        extra_axes: None,
        homes: Default::default(),
        tool: Default::default(),
        blend_tolerance: None,
    };
    let report = check(&text, &stage).unwrap();
    assert!(!report.ok, "{}", report.table("um"));
    let jerk = report
        .rows
        .iter()
        .find(|r| r.axis == "x" && r.quantity == Quantity::Jerk)
        .unwrap();
    assert!(jerk.ok && !jerk.verifiable, "{}", report.table("um"));
    assert!(report.table("um").contains("UNVERIFIABLE"));

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fast.csv");
    std::fs::write(&file, &text).unwrap();
    let stage_file = dir.path().join("fast.toml");
    std::fs::write(
        &stage_file,
        format!(
            "units = \"um\"\nsample_rate_hz = {rate:e}\n[axes.x]\ntravel = [0.0, 100.0]\n\
             velocity = 1e6\nacceleration = 1e12\njerk = {jerk_limit:e}\n"
        ),
    )
    .unwrap();
    let out = Command::new(BIN)
        .args([
            "check",
            file.to_str().unwrap(),
            "--stage",
            stage_file.to_str().unwrap(),
        ])
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("unverifiable at this rate"));
}

#[test]
fn cli_exit_codes_for_malformed_files() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Vec<u8>); 3] = [
        ("header.csv", b"t,x,y,z\n".to_vec()),
        ("nan_period.bin", bin_file(f64::NAN, 3, &still_frames(3))),
        ("nan_time.bin", {
            let mut f = still_frames(3);
            f[1][0] = f64::NAN;
            bin_file(PERIOD_S, 3, &f)
        }),
    ];
    for (name, bytes) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = Command::new(BIN)
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
    }
}
