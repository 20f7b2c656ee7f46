//! `check --program` places every switch of the `tool` and `dout<n>` columns: the planned
//! file passes (on the move and at rests), and a file whose column is shifted by a few rows,
//! lacks a switch or has an extra one fails (exit 1) with the program line named.

use crate::util::{nanofeed, s, stderr};
use std::path::Path;

const STAGE: &str = "programs/laser/stage-laser.toml";

/// Output 1 switched on and off in the middle of a straight cut: with `switch = "move"` the
/// stage does not stop, so the column changes in the sample that passes each position.
const ON_THE_MOVE: &str = "G90 G64\nG0 X10 Y10\nG1 X20 Y10 F1200\nM62 P1\nG1 X40 Y10\n\
                           M63 P1\nG1 X60 Y10\nM2\n";

fn plan(dir: &Path, program: &Path, columns: &str) -> String {
    let out = dir.join("plan.csv");
    let run = nanofeed(&[
        "plan",
        s(program),
        "--stage",
        STAGE,
        "--program-in-stage-units",
        "--columns",
        columns,
        "--quiet",
        "-o",
        s(&out),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    std::fs::read_to_string(out).unwrap()
}

/// `check --program` of `csv` (written to `dir`): exit code and stdout + stderr.
fn check(dir: &Path, program: &Path, csv: &str) -> (Option<i32>, String) {
    let file = dir.join("check.csv");
    std::fs::write(&file, csv).unwrap();
    let out = nanofeed(&[
        "check",
        s(&file),
        "--stage",
        STAGE,
        "--program",
        s(program),
        "--program-in-stage-units",
    ]);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    (out.status.code(), text)
}

/// `csv` with column `name` replaced by `f(row index, old column)`.
fn edit_column(csv: &str, name: &str, f: impl Fn(usize, &[String]) -> String) -> String {
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let col = header.split(',').position(|c| c == name).unwrap();
    let column: Vec<String> = lines
        .clone()
        .map(|l| l.split(',').nth(col).unwrap().to_string())
        .collect();
    let mut out = format!("{header}\n");
    for (k, l) in lines.enumerate() {
        let mut fields: Vec<String> = l.split(',').map(String::from).collect();
        fields[col] = f(k, &column);
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

fn on_the_move(dir: &Path) -> std::path::PathBuf {
    let program = dir.join("move.ngc");
    std::fs::write(&program, ON_THE_MOVE).unwrap();
    program
}

#[test]
fn planned_switches_on_the_move_pass_and_lag_at_most_one_period() {
    let dir = tempfile::tempdir().unwrap();
    let program = on_the_move(dir.path());
    let csv = plan(dir.path(), &program, "u,dout1");
    // Independently: each change is in the first row at or past the switch's u, which lies
    // strictly inside the cut (x = 20 and x = 40 on y = 10, u measured from the start).
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let changes: Vec<usize> = (1..rows.len())
        .filter(|&k| rows[k][5] != rows[k - 1][5])
        .collect();
    assert_eq!(changes.len(), 2, "{changes:?}");
    for &k in &changes {
        let (x_before, x_at) = (rows[k - 1][1], rows[k][1]);
        assert!(x_before < x_at, "moving at the switch (row {k})");
    }
    let (code, text) = check(dir.path(), &program, &csv);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("switches (dout1): 2 where programmed (0 at a rest"),
        "{text}"
    );
}

#[test]
fn the_laser_example_passes_with_its_rests() {
    let dir = tempfile::tempdir().unwrap();
    let program = Path::new("programs/laser/laser_m4.ngc");
    let csv = plan(dir.path(), program, "tool,power,dout1");
    let (code, text) = check(dir.path(), program, &csv);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("switches (tool, dout1): 8 where programmed"),
        "{text}"
    );
}

#[test]
fn a_column_shifted_by_three_rows_fails_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let program = on_the_move(dir.path());
    let csv = plan(dir.path(), &program, "dout1");
    let late = edit_column(&csv, "dout1", |k, col| {
        k.checked_sub(3).map_or("0".into(), |j| col[j].clone())
    });
    let (code, text) = check(dir.path(), &program, &late);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("line 4: `dout1` switches on at sample")
            && text.contains("periods after the stage passes the programmed position")
            && text.contains("line 6: `dout1` switches off")
            && text.contains("SWITCHES MISPLACED"),
        "{text}"
    );
    let early = edit_column(&csv, "dout1", |k, col| {
        col.get(k + 3).unwrap_or(&col[k]).clone()
    });
    let (code, text) = check(dir.path(), &program, &early);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("line 4: `dout1` switches on") && text.contains("periods before"),
        "{text}"
    );
}

#[test]
fn a_missing_or_extra_switch_fails_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let program = on_the_move(dir.path());
    let csv = plan(dir.path(), &program, "dout1");
    let never = edit_column(&csv, "dout1", |_, _| "0".into());
    let (code, text) = check(dir.path(), &program, &never);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("line 4: the switch of `dout1` on is missing in the file")
            && text.contains("line 6: the switch of `dout1` off is missing"),
        "{text}"
    );
    // A pulse on the last cut (line 7), after both switches.
    let rows = csv.lines().count() - 1;
    let pulse = edit_column(&csv, "dout1", |k, col| {
        if k == rows - 100 {
            "1".into()
        } else {
            col[k].clone()
        }
    });
    let (code, text) = check(dir.path(), &program, &pulse);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("line 7: `dout1` switches on at sample")
            && text.contains("where the program has no switch")
            && text.contains("line 7: `dout1` switches off"),
        "{text}"
    );
}
