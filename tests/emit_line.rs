//! Emission of an analytic line (constant-acceleration profile, closed-form u(t)): sample
//! count, exact times, positions on the closed form, CSV and binary agree bit for bit, and the
//! independent check passes and measures the planned acceleration.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::check::check_stream;
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::pipeline::{self, VerifiedPlan};
use nanofeed::stage::Stage;
use nanofeed::trajectory::Section;
use nanofeed::trajectory::closed_form::Trapezoid;
use nanofeed::units::LengthUnit;
use std::sync::atomic::AtomicBool;

const P0: [f64; 3] = [10.0, 20.0, 0.0];
const P1: [f64; 3] = [90.0, 80.0, 0.0];

fn line() -> Toolpath {
    let meta = SegmentMeta {
        line: 2,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let (p0, p1) = (Vector3::from(P0), Vector3::from(P1));
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p0);
    b.push_line(p0, p1, meta);
    b.finish(2)
}

fn va_stage() -> Stage {
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    Stage::from_toml("stage-va.toml", &text).unwrap()
}

/// Half the stage's limits along the line (L = 100, direction (0.8, 0.6)).
fn profile(len: f64) -> Trapezoid {
    Trapezoid {
        u0: 0.0,
        u1: len,
        a: 1.0e5,
        v: 1500.0,
    }
}

/// The line with `sections` on it, through the servo-rate check of the v/a stage (20 kHz).
fn verified(sections: Vec<Section>) -> VerifiedPlan {
    pipeline::verify_sections(sections, line(), &va_stage()).unwrap()
}

fn emit_bytes(plan: &VerifiedPlan, format: Format, extra: &[Column]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut sink = emit::sink(format, &mut out);
        let cancel = AtomicBool::new(false);
        emit::emit(
            plan,
            &Column::with_extras(extra),
            &mut *sink,
            &cancel,
            &mut |_, _| {},
        )
        .unwrap();
    }
    out
}

fn parse_csv(bytes: &[u8]) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::str::from_utf8(bytes).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn analytic_line_sample_count_times_and_positions() {
    let tp = line();
    let len = tp.length();
    assert_relative_eq!(len, 100.0, max_relative = 1e-14);
    let p = profile(len);
    let plan = verified(vec![Section::Move(Box::new(p))]);
    assert!(plan.repairs().is_empty(), "{:?}", plan.repairs());
    let traj = plan.trajectory();
    // Rest to rest with a cruise: L/v + v/a.
    assert_relative_eq!(
        traj.duration_s(),
        len / p.v + p.v / p.a,
        max_relative = 1e-12
    );
    let period = plan.period_s();
    assert_eq!(period, 5e-5);
    let (header, rows) = parse_csv(&emit_bytes(&plan, Format::Csv, &[]));
    assert_eq!(header, ["t", "x", "y", "z"]);
    assert_eq!(rows.len() as f64, (traj.duration_s() / period).ceil() + 1.0);
    let dir = (Vector3::from(P1) - Vector3::from(P0)) / len;
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64 * period, "t of row {k}");
        let want = Vector3::from(P0) + dir * p.u_at(r[0]);
        for axis in 0..3 {
            assert!(
                (r[1 + axis] - want[axis]).abs() <= 1e-9,
                "row {k} axis {axis}: {} vs {}",
                r[1 + axis],
                want[axis]
            );
        }
    }
    assert_eq!(&rows[0][1..], &P0);
    assert_eq!(&rows.last().unwrap()[1..], &P1);
}

#[test]
fn binary_and_csv_agree_bit_for_bit() {
    let tp = line();
    let plan = verified(vec![Section::Move(Box::new(profile(tp.length())))]);
    let extra = [
        Column::Vx,
        Column::Ay,
        Column::Jx,
        Column::Feed,
        Column::U,
        Column::Line,
    ];
    let (header, rows) = parse_csv(&emit_bytes(&plan, Format::Csv, &extra));
    let bin = emit_bytes(&plan, Format::Bin, &extra);
    let mut reader = emit::bin::read(bin.as_slice()).unwrap();
    assert_eq!(reader.header.columns, header);
    assert_eq!(reader.header.count, rows.len() as u64);
    assert_eq!(reader.header.period_s, 5e-5);
    let mut frame = vec![0.0; header.len()];
    for (k, want) in rows.iter().enumerate() {
        assert!(reader.next_frame(&mut frame).unwrap(), "frame {k}");
        for (a, b) in frame.iter().zip(want) {
            assert_eq!(a.to_bits(), b.to_bits(), "frame {k}");
        }
    }
    assert!(!reader.next_frame(&mut frame).unwrap());
    // The line column names the block; feed = |v| ≤ v.
    assert!(rows.iter().all(|r| r[header.len() - 1] == 2.0));
    assert!(
        rows.iter()
            .all(|r| r[header.len() - 3] <= 1500.0 * (1.0 + 1e-12))
    );
}

#[test]
fn check_passes_and_measures_the_planned_acceleration() {
    let tp = line();
    let plan = verified(vec![Section::Move(Box::new(profile(tp.length())))]);
    let traj = plan.trajectory();
    let stage = va_stage();
    for format in [Format::Csv, Format::Bin] {
        let bytes = emit_bytes(&plan, format, &[]);
        let report = check_stream("line", Box::new(bytes.as_slice()), &stage, Some(&tp)).unwrap();
        assert!(report.ok, "{}", report.table("um"));
        assert_eq!(report.samples, traj.sample_count(stage.period_s()));
        let row = |axis: &str, q: &str| {
            report
                .rows
                .iter()
                .find(|r| r.axis == axis && r.quantity.name() == q)
                .unwrap()
                .peak
        };
        // a along the line is 1e5, x carries 0.8 of it, y 0.6; v = 1500 → 1200, 900.
        assert_relative_eq!(row("x", "acceleration"), 0.8e5, max_relative = 1e-6);
        assert_relative_eq!(row("y", "acceleration"), 0.6e5, max_relative = 1e-6);
        assert_relative_eq!(row("x", "velocity"), 1200.0, max_relative = 1e-3);
        assert_relative_eq!(row("path", "feed"), 1500.0, max_relative = 1e-3);
        assert!(report.max_path_deviation.unwrap() < 1e-9);
    }
}

#[test]
fn holds_are_held_samples_of_the_right_length() {
    let tp = line();
    let len = tp.length();
    let half = Trapezoid {
        u0: 0.0,
        u1: len / 2.0,
        a: 1.0e5,
        v: 1500.0,
    };
    let rest = Trapezoid {
        u0: len / 2.0,
        u1: len,
        a: 1.0e5,
        v: 1500.0,
    };
    let dwell_s = 0.01;
    let plan = verified(vec![
        Section::Move(Box::new(half)),
        Section::Hold {
            u: len / 2.0,
            duration_s: dwell_s,
        },
        Section::Move(Box::new(rest)),
    ]);
    let period = plan.period_s();
    let (_, rows) = parse_csv(&emit_bytes(&plan, Format::Csv, &[Column::U]));
    let held = rows.iter().filter(|r| r[4] == len / 2.0).count();
    // dwell / T samples inside the hold, plus possibly the samples landing on its ends.
    let inside = (dwell_s / period).round() as usize;
    assert!(
        (inside..=inside + 2).contains(&held),
        "{held} held samples, expected ≈ {inside}"
    );
}
