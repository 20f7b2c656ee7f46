//! Subcommands, one file each. `anyhow` lives here at the edge; the library's errors are typed.

mod check;
mod outputs;
mod parse;
mod plan;
mod plan_stream;
#[cfg(feature = "rerun")]
mod record;
mod simulate;
mod tune;

use clap::{Parser, Subcommand};

/// Post-processes CAM output (G-code or spline-path programs) into time-stamped setpoints for
/// piezo nanopositioning stages, planned as fast as the stage's velocity, acceleration, jerk,
/// jounce and crackle limits and its piezo force envelope allow.
#[derive(Debug, Parser)]
#[command(name = "nanofeed", version, about, long_about = None)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Parse a program and print its blocks, segments, length, bounds, rest points, warnings.
    Parse(parse::Args),
    /// Plan a program on a stage and write the setpoint file.
    Plan(plan::Args),
    /// Verify a setpoint file against a stage's limits, from the samples alone.
    Check(check::Args),
    /// Simulate the stage's servo loops tracking a setpoint file: following, contour and
    /// residual error, actuator force.
    Simulate(simulate::Args),
    /// Choose the stage's jerk, jounce and crackle limits for a contour-error budget, by
    /// planning and simulating the programs on the stage's own loop model.
    Tune(tune::Args),
}

/// How a successful run ended; the value is the process exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Outcome {
    Ok = 0,
    LimitsViolated = 1,
    Error = 2,
}

pub(crate) fn run(cli: Cli) -> anyhow::Result<Outcome> {
    match cli.command {
        Command::Parse(args) => parse::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Check(args) => check::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Tune(args) => tune::run(args),
    }
}

/// True when the error is a write to a closed pipe (`nanofeed … | head`).
pub(crate) fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Located diagnostics print as they are; anything else as `nanofeed: error: …`.
pub(crate) fn render_error(err: &anyhow::Error) -> String {
    if let Some(d) = err.downcast_ref::<nanofeed::diag::Diagnostic>() {
        return d.render(nanofeed::diag::Severity::Error);
    }
    let mut text = format!("nanofeed: error: {err}");
    for cause in err.chain().skip(1) {
        text.push_str(&format!("\n  caused by: {cause}"));
    }
    text
}
