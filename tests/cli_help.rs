//! `--help` of the subcommands with many options lists them under headings (as cargo and
//! ripgrep do), the common ones first under "Options", each option under its heading.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

fn help(command: &str) -> String {
    let out = Command::new(BIN)
        .args([command, "--help"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{command} --help: {:?}", out.status);
    String::from_utf8(out.stdout).unwrap()
}

/// Asserts that `text` has the `headings` in this order, each followed (before the next
/// heading) by the options listed with it.
fn assert_grouped(command: &str, headings: &[(&str, &[&str])]) {
    let text = help(command);
    let mut at = Vec::new();
    for (heading, _) in headings {
        let line = format!("\n{heading}:\n");
        let pos = text
            .find(&line)
            .unwrap_or_else(|| panic!("{command} --help has no heading {heading:?}:\n{text}"));
        at.push(pos);
    }
    assert!(
        at.windows(2).all(|w| w[0] < w[1]),
        "{command} --help: headings out of order {at:?}:\n{text}"
    );
    at.push(text.len());
    for (k, (heading, options)) in headings.iter().enumerate() {
        let section = &text[at[k]..at[k + 1]];
        for option in *options {
            assert!(
                section.contains(&format!("  {option}"))
                    || section.contains(&format!(", {option}")),
                "{command} --help: {option} is not under {heading:?}:\n{section}"
            );
        }
    }
}

#[test]
fn plan_help_groups_its_options() {
    assert_grouped(
        "plan",
        &[
            (
                "Options",
                &["--stage", "--output", "--format", "--report", "--quiet"],
            ),
            (
                "Input and scaling",
                &[
                    "--fit",
                    "--scale",
                    "--program-in-stage-units",
                    "--extra-axes",
                    "--tool-z",
                ],
            ),
            ("Toolpath", &["--exact", "--blend-tolerance"]),
            ("Output", &["--columns", "--max-samples"]),
            (
                "Planner tuning",
                &[
                    "--knots",
                    "--knot-spacing",
                    "--tolerance",
                    "--all-levels",
                    "--no-window-moves",
                    "--reference-intervals",
                    "--retract",
                    "--max-scans",
                    "--batch-sections",
                    "--planner",
                ],
            ),
            ("Recording", &["--rerun", "--rerun-points"]),
        ],
    );
}

#[test]
fn simulate_help_groups_its_options() {
    assert_grouped(
        "simulate",
        &[
            (
                "Options",
                &[
                    "--stage",
                    "--program",
                    "--report",
                    "--json",
                    "--quiet",
                    "--max-contour-error",
                ],
            ),
            (
                "Contour and settling",
                &["--near", "--near-radius", "--settle-time", "--settle-band"],
            ),
            ("Input and scaling", &["--fit", "--scale", "--extra-axes"]),
            ("Toolpath", &["--exact", "--blend-tolerance"]),
            ("Output", &["--trace"]),
            ("Recording", &["--rerun", "--rerun-points"]),
        ],
    );
}

#[test]
fn check_and_parse_help_group_the_program_options() {
    assert_grouped(
        "check",
        &[
            ("Options", &["--stage", "--program", "--json"]),
            (
                "Input and scaling",
                &["--fit", "--scale", "--extra-axes", "--tool-z"],
            ),
            ("Toolpath", &["--exact", "--blend-tolerance"]),
        ],
    );
    assert_grouped(
        "parse",
        &[
            (
                "Options",
                &["--json", "--stage-unit", "--program-in-stage-units"],
            ),
            (
                "Toolpath",
                &["--arc-tolerance", "--blend-tolerance", "--exact"],
            ),
        ],
    );
}
