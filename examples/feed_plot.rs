//! The feedrate |v| (µm/s) against time of a program planned on the built-in stage, with the
//! time-optimal velocity/acceleration plan's beside it, as an SVG (`nanofeed::plot`). The
//! README's picture: `cargo run --release --example feed_plot -- programs/naca2412.txt
//! docs/img/naca2412-feed.svg` (`scripts/figures.sh` runs it).
use nanofeed::emit::atomic::AtomicFile;
use nanofeed::pipeline::{JobOptions, VerifiedPlan, plan_program};
use nanofeed::planner::{PlannerKind, PlannerOptions};
use nanofeed::plot::{Chart, Scale, Series, Style};
use nanofeed::stage::Stage;
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (program, output) = match &args[..] {
        [_, p, o] => (p, o),
        _ => return Err("usage: feed_plot PROGRAM OUTPUT.svg".into()),
    };
    let source = std::fs::read_to_string(program)?;
    let stage = Stage::builtin_default();
    let planned = plan_program(program, &source, &stage, &JobOptions::default())?;
    let optimal_job = JobOptions {
        planner: PlannerOptions {
            kind: PlannerKind::Optimal,
            ..Default::default()
        },
        ..Default::default()
    };
    let optimal = plan_program(program, &source, &stage, &optimal_job)?;
    let name = std::path::Path::new(program)
        .file_name()
        .map_or(program.clone(), |n| n.to_string_lossy().into_owned());
    let chart = Chart {
        title: format!("{name} on the built-in stage: feedrate"),
        x_label: "time (s)".into(),
        y_label: format!(
            "feedrate |v| ({}/s)",
            stage.units.symbol().replace("um", "µm")
        ),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series: vec![
            feed_series(
                &format!(
                    "nanofeed (v, a, jerk, jounce, crackle), {:.4} s",
                    planned.duration_s()
                ),
                &planned,
            ),
            feed_series(
                &format!(
                    "time-optimal with v and a only, {:.4} s",
                    optimal.duration_s()
                ),
                &optimal,
            ),
        ],
    };
    let mut file = AtomicFile::create(std::path::Path::new(output))?;
    file.file().write_all(chart.to_svg().as_bytes())?;
    file.commit()?;
    println!(
        "{:.6} s (v/a optimum {:.6} s)",
        planned.duration_s(),
        optimal.duration_s()
    );
    Ok(())
}

/// |v| = |dP/du|·u̇ at every servo sample.
fn feed_series(name: &str, plan: &VerifiedPlan) -> Series {
    let toolpath = plan.toolpath();
    let points = plan
        .trajectory()
        .samples(plan.period_s())
        .map(|(t, u, motion)| (t, toolpath.sample(u).d[1].norm() * motion.ud()))
        .collect();
    Series {
        name: name.into(),
        style: Style::Line,
        points,
    }
}
