//! Property: for any generated program that plans, every programmed block that moves appears
//! in the report's `blocks` — nothing is dropped silently (issue #34: a non-finite value used
//! to drop every later move with exit 0). Programs mix straight moves (some of zero length),
//! full circles, lines that do not move and moves to `EXP[n]` (an overflow at n = 1000, which
//! must be an error: on main it planned with exit 0 and this test found the lines missing); the
//! plan runs end to end through the CLI.

use proptest::prelude::*;
use std::collections::BTreeSet;
use std::process::Command;

#[derive(Debug, Clone)]
enum Step {
    /// G0 / G1 to (x, y) in µm (multiples of 1 µm in 0..=40: repeats give zero-length moves).
    Line { rapid: bool, x: u32, y: u32 },
    /// A full circle of radius r µm from the current point (G2 or G3).
    Circle { cw: bool, r: u32 },
    /// A line that does not move: a comment, a feed, a dwell of 0.
    Still(&'static str),
    /// G1 X[EXP[n] / 1000]: a move to e^n µm, or an overflow (n = 1000) that must stop the
    /// plan with an error, not drop this and every later move.
    Exp(u32),
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        4 => (any::<bool>(), 0u32..=40, 0u32..=40).prop_map(|(rapid, x, y)| Step::Line { rapid, x, y }),
        1 => (any::<bool>(), 1u32..=10).prop_map(|(cw, r)| Step::Circle { cw, r }),
        1 => prop_oneof![Just("(a comment)"), Just("F300"), Just("G4 P0")].prop_map(Step::Still),
        1 => prop_oneof![Just(1u32), Just(3), Just(1000)].prop_map(Step::Exp),
    ]
}

/// The program text and the lines (1-based) whose block moves.
fn program(steps: &[Step]) -> (String, BTreeSet<usize>) {
    let mut text = String::from("G21 G90 F600\n");
    let mut moving = BTreeSet::new();
    let mut at = (0, 0);
    for (i, s) in steps.iter().enumerate() {
        let line = i + 2;
        match *s {
            Step::Line { rapid, x, y } => {
                let g = if rapid { 0 } else { 1 };
                text += &format!(
                    "G{g} X{:.3} Y{:.3}\n",
                    f64::from(x) / 1e3,
                    f64::from(y) / 1e3
                );
                if (x, y) != at {
                    moving.insert(line);
                }
                at = (x, y);
            }
            Step::Circle { cw, r } => {
                let g = if cw { 2 } else { 3 };
                text += &format!("G{g} I{:.3} J0\n", f64::from(r) / 1e3);
                moving.insert(line);
            }
            Step::Still(t) => text += &format!("{t}\n"),
            Step::Exp(n) => {
                text += &format!("G1 X[EXP[{n}] / 1000]\n");
                // Off the µm grid: x stands as u32::MAX - n.
                let x = u32::MAX - n;
                if x != at.0 {
                    moving.insert(line);
                }
                at.0 = x;
            }
        }
    }
    text += "M2\n";
    (text, moving)
}

proptest! {
    #![proptest_config(crate::util::proptest_config(24))]

    #[test]
    fn every_moving_block_is_in_the_report(steps in prop::collection::vec(step(), 1..12)) {
        let (text, moving) = program(&steps);
        let dir = std::env::temp_dir().join(format!("nanofeed-blocks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (src, report) = (dir.join("p.ngc"), dir.join("p.json"));
        std::fs::write(&src, &text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_nanofeed"))
            .arg("plan")
            .arg(&src)
            .args(["-q", "-o", "-", "--report"])
            .arg(&report)
            .output()
            .unwrap();
        prop_assume!(out.status.code() == Some(0) && !moving.is_empty());
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let reported: BTreeSet<usize> = json["blocks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["line"].as_u64().unwrap() as usize)
            .collect();
        let missing: Vec<_> = moving.difference(&reported).collect();
        prop_assert!(missing.is_empty(), "lines {missing:?} missing from {reported:?}\n{text}");
        let invented: Vec<_> = reported.difference(&moving).collect();
        prop_assert!(invented.is_empty(), "lines {invented:?} do not move\n{text}");
    }
}
