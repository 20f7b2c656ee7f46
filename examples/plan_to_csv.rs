//! Plan a program on the built-in stage and write its setpoints as CSV: the whole library job
//! in a few lines. `cargo run --example plan_to_csv -- programs/circle_g2.ngc circle.csv`
use nanofeed::emit::{self, Column, Format};
use nanofeed::pipeline::{JobOptions, plan_program};
use nanofeed::stage::Stage;
use std::sync::atomic::AtomicBool;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (program, output) = match &args[..] {
        [_, p, o] => (p, o),
        _ => return Err("usage: plan_to_csv PROGRAM OUTPUT.csv".into()),
    };
    let source = std::fs::read_to_string(program)?;
    let stage = Stage::builtin_default();
    let plan = plan_program(program, &source, &stage, &JobOptions::default())?;
    let mut file = std::io::BufWriter::new(std::fs::File::create(output)?);
    let mut sink = emit::sink(Format::Csv, &mut file);
    let never = AtomicBool::new(false);
    let columns = Column::with_extras(&[]);
    emit::emit(&plan, &columns, &mut *sink, &never, &mut |_, _| {})?;
    println!(
        "{:.6} s, {} samples",
        plan.duration_s(),
        plan.trajectory().sample_count(plan.period_s())
    );
    Ok(())
}
