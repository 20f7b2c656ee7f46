//! The checker catches what is wrong: a corrupted sample (a limit exceeded), a wrong period,
//! a path outside the travel, a start not at rest, malformed and truncated input (located).

use nanofeed::check::{CheckError, check_stream};
use nanofeed::emit::bin::header_bytes;
use nanofeed::stage::Stage;

fn va_stage() -> Stage {
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    Stage::from_toml("stage-va.toml", &text).unwrap()
}

/// A slow, smooth rest-to-rest move along x with a cosine profile: x(t) = x₀ + A(1 − cos(πt/D))/2.
fn smooth_csv(period: f64) -> String {
    let (x0, amp, d) = (20.0, 10.0, 0.05);
    let n = (d / period).round() as usize;
    let mut s = String::from("t,x,y,z\n");
    for k in 0..=n {
        let t = k as f64 * period;
        let x = x0 + amp * (1.0 - (std::f64::consts::PI * t / d).cos()) / 2.0;
        s.push_str(&format!("{t},{x},50,0\n"));
    }
    s
}

fn check(text: &str, stage: &Stage) -> Result<nanofeed::check::CheckReport, CheckError> {
    check_stream("test.csv", Box::new(text.as_bytes()), stage, None)
}

fn failing(report: &nanofeed::check::CheckReport) -> Vec<(String, String)> {
    report
        .rows
        .iter()
        .filter(|r| !r.ok)
        .map(|r| (r.axis.clone(), r.quantity.name().to_string()))
        .collect()
}

#[test]
fn smooth_move_passes_and_velocity_matches_closed_form() {
    let stage = va_stage();
    let report = check(&smooth_csv(stage.period_s()), &stage).unwrap();
    assert!(report.ok, "{}", report.table("um"));
    // Peak v = Aπ/(2D) = 314.159…; the backward difference is the mean over one period
    // centred T/2 off the peak: 1 − O((πT/D)²) ≈ 1 − 1.6e-6.
    let v = report
        .rows
        .iter()
        .find(|r| r.axis == "x" && r.quantity == nanofeed::check::Quantity::Velocity)
        .unwrap();
    assert!((v.peak / (10.0 * std::f64::consts::PI / 0.1) - 1.0).abs() < 1e-5);
}

#[test]
fn corrupted_sample_exceeds_the_acceleration_limit() {
    let stage = va_stage();
    let text = smooth_csv(stage.period_s());
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // 1 nm bump in one sample: Δ²x/T² = 1e-3 / 2.5e-9 = 4e5 > 2e5.
    let fields: Vec<String> = lines[400].split(',').map(str::to_string).collect();
    let x: f64 = fields[1].parse().unwrap();
    lines[400] = format!("{},{},{},{}", fields[0], x + 1e-3, fields[2], fields[3]);
    let report = check(&(lines.join("\n") + "\n"), &stage).unwrap();
    assert!(!report.ok);
    assert!(
        failing(&report).contains(&("x".into(), "acceleration".into())),
        "{:?}",
        failing(&report)
    );
}

#[test]
fn wrong_period_travel_and_rest_are_caught() {
    let stage = va_stage();
    // 10 kHz samples against a 20 kHz stage.
    let report = check(&smooth_csv(2.0 * stage.period_s()), &stage).unwrap();
    assert!(failing(&report).contains(&("time".into(), "period".into())));
    // Outside the travel and not starting at rest: a jump at the start.
    let text = "t,x,y,z\n0,0,50,0\n0.00005,0.01,50,0\n0.0001,0.02,50,0\n0.00015,-1,50,0\n";
    let f = failing(&check(text, &stage).unwrap());
    assert!(f.contains(&("x".into(), "start at rest".into())), "{f:?}");
    assert!(f.contains(&("x".into(), "travel min".into())), "{f:?}");
    // z is absent from the stage: it must not move.
    let text = "t,x,y,z\n0,50,50,0\n0.00005,50,50,1e-9\n";
    assert!(failing(&check(text, &stage).unwrap()).contains(&("z".into(), "still".into())));
}

#[test]
fn malformed_csv_is_a_located_error() {
    let stage = va_stage();
    let text = "t,x,y,z\n0,50,50,0\n0.00005,5O.1,50,0\n";
    match check(text, &stage) {
        Err(CheckError::Malformed(d)) => {
            assert_eq!((d.location.line, d.location.col), (3, 9));
            let shown = d.render(nanofeed::diag::Severity::Error);
            assert!(
                shown.starts_with("test.csv:3:9: error: `5O.1` is not a finite number"),
                "{shown}"
            );
        }
        other => panic!("expected a located error, got {other:?}"),
    }
    match check("t,x,y\n0,1,2\n", &stage) {
        Err(CheckError::Malformed(d)) => assert_eq!(d.location.line, 1),
        other => panic!("expected a header error, got {other:?}"),
    }
    match check("t,x,y,z\n0,1,2\n", &stage) {
        Err(CheckError::Malformed(d)) => assert_eq!(d.location.line, 2),
        other => panic!("expected a row-length error, got {other:?}"),
    }
    assert!(matches!(
        check("t,x,y,z\n", &stage),
        Err(CheckError::Empty(_))
    ));
}

#[test]
fn truncated_binary_is_an_error() {
    let stage = va_stage();
    let mut bytes = header_bytes(&["t", "x", "y", "z"], stage.period_s(), 0);
    for v in [0.0f64, 50.0, 50.0, 0.0, 5e-5, 50.0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let r = check_stream("t.bin", Box::new(bytes.as_slice()), &stage, None);
    assert!(matches!(r, Err(CheckError::Binary(..))), "{r:?}");
}
