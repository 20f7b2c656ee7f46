//! Differential test against LinuxCNC's own interpreter, `rs274 -g FILE` (Debian package
//! linuxcnc-uspace). Ignored by default (a clone's machine may not have it); run with
//! `--ignored linuxcnc::`, each test fails when rs274 is not installed.
//!
//! rs274 prints canonical machining calls (STRAIGHT_FEED, ARC_FEED with centre and turn count,
//! NURBS_FEED for G5/G5.1 without its end point) in program coordinates and units to 4
//! decimals, and SET_G5X_OFFSET / SET_G92_OFFSET when the offsets change; we add those to get
//! machine coordinates (our toolpath's). It runs with a tool table of zero-length tools, so
//! tool changes work and G43 does not shift Z (we have no tool table). For each move we
//! compare the end point and the length (for arcs computed from rs274's centre and rotation,
//! so direction, turns and plane orientation are checked) with our toolpath built in
//! millimetres, move by move (an arc's cubic pieces count as one move). Zero-length moves,
//! which we drop, are skipped. Our bad-input files that LinuxCNC supports must also be errors
//! for LinuxCNC.

use nanofeed::path::MotionKind;
use nanofeed::program::{ParseOptions, parse_program};
use nanofeed::units::LengthUnit;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// rs274 prints 4 decimals: half a unit of the last digit, in program units.
const PRINT_ROUNDING: f64 = 0.5e-4;
/// Moves shorter than this (mm) print as zero-length in an inch program; skipped on both sides.
const ZERO_MOVE_MM: f64 = 4.0 * PRINT_ROUNDING * 25.4;

/// `rs274` on PATH; panics with what to install when it is not there (the tests that call this
/// are `#[ignore]`d and run explicitly, where an absent interpreter must fail, not pass).
pub(crate) fn rs274() -> PathBuf {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join("rs274"))
        .find(|p| p.is_file())
        .expect("this test needs LinuxCNC's rs274 on PATH (Debian package linuxcnc-uspace)")
}

/// rs274 runs one at a time: concurrent runs were seen to fail spuriously.
static RS274: Mutex<()> = Mutex::new(());

/// Longest rs274 run before it counts as hanging (an endless loop in a bad file).
const RS274_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

/// Runs rs274 on `src` in a scratch directory; Ok(stdout) or Err(stderr, exit code).
pub(crate) fn run(rs274: &Path, src: &str) -> Result<String, String> {
    let table: String = (0..=99).map(|t| format!("T{t} P{t} Z0 D0\n")).collect();
    run_with_table(rs274, src, &table)
}

/// [`run`] with the tool table `table` (rs274 reads its lengths in inches).
pub(crate) fn run_with_table(rs274: &Path, src: &str, table: &str) -> Result<String, String> {
    let _one = RS274.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("program.ngc");
    std::fs::write(&file, src).unwrap();
    let tools = dir.path().join("tools.tbl");
    std::fs::write(&tools, table).unwrap();
    let mut child = Command::new(rs274)
        .arg("-t")
        .arg(&tools)
        .arg("-g")
        .arg(&file)
        .current_dir(dir.path())
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Drain both pipes while waiting: a full pipe would stall rs274.
    let drain = |mut pipe: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = pipe.read_to_end(&mut buf);
            buf
        })
    };
    let stdout = drain(Box::new(child.stdout.take().unwrap()));
    let stderr = drain(Box::new(child.stderr.take().unwrap()));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > RS274_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("rs274 ran longer than {RS274_TIMEOUT:?}"));
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let (out, err) = (stdout.join().unwrap(), stderr.join().unwrap());
    if status.success() {
        Ok(String::from_utf8_lossy(&out).into_owned())
    } else {
        Err(format!(
            "{} (exit {:?})",
            String::from_utf8_lossy(&err).replace('\n', " | "),
            status.code()
        ))
    }
}

#[derive(Debug, Clone, Copy)]
enum Event {
    Line([f64; 3], f64),
    /// End (x, y, z), plane axes, centre (first, second), rotation, scale.
    Arc([f64; 3], [usize; 3], [f64; 2], i64, f64),
    /// G5 / G5.1: end point not printed.
    Spline,
    /// PROGRAM_STOP (M0, M1, G88).
    Stop,
}

fn args(call: &str) -> Vec<&str> {
    call.split_once('(')
        .and_then(|(_, r)| r.rsplit_once(')'))
        .map(|(a, _)| a.split(", ").collect())
        .unwrap_or_default()
}

fn events(canon: &str) -> Vec<Event> {
    let mut scale = 1.0;
    let mut axes = [0, 1, 2];
    let mut g5x = [0.0; 3];
    let mut g92 = [0.0; 3];
    // The tool length offset (mm).
    let mut tool = [0.0; 3];
    let mut out = Vec::new();
    for line in canon.lines() {
        // `  211 N885   CALL(...)`: counter, block number (or `N.....`), call.
        let Some((_, rest)) = line.trim_start().split_once(' ') else {
            continue;
        };
        let Some((_, call)) = rest.trim_start().split_once(' ') else {
            continue;
        };
        let call = call.trim_start();
        let nums: Vec<f64> = args(call).iter().filter_map(|a| a.parse().ok()).collect();
        let offset = |k: usize| g5x[k] + g92[k] + tool[k];
        if call.starts_with("SET_G5X_OFFSET") {
            g5x = [nums[1] * scale, nums[2] * scale, nums[3] * scale];
        } else if call.starts_with("SET_G92_OFFSET") {
            g92 = [nums[0] * scale, nums[1] * scale, nums[2] * scale];
        } else if call.starts_with("USE_TOOL_LENGTH_OFFSET") {
            // `(x y z, a b c, u v w)` in program units.
            let xyz: Vec<f64> = args(call)
                .first()
                .map(|g| {
                    g.split_whitespace()
                        .filter_map(|v| v.parse().ok())
                        .collect()
                })
                .unwrap_or_default();
            if let [x, y, z, ..] = xyz[..] {
                tool = [x * scale, y * scale, z * scale];
            }
        } else if call.starts_with("USE_LENGTH_UNITS") {
            scale = if call.contains("INCHES") { 25.4 } else { 1.0 };
        } else if call.starts_with("SELECT_PLANE") {
            axes = if call.contains("XZ") {
                [2, 0, 1]
            } else if call.contains("YZ") {
                [1, 2, 0]
            } else {
                [0, 1, 2]
            };
        } else if call.starts_with("STRAIGHT_") {
            out.push(Event::Line(
                std::array::from_fn(|k| nums[k] * scale + offset(k)),
                scale,
            ));
        } else if call.starts_with("ARC_FEED") {
            let mut end = [0.0; 3];
            end[axes[0]] = nums[0] * scale + offset(axes[0]);
            end[axes[1]] = nums[1] * scale + offset(axes[1]);
            end[axes[2]] = nums[5] * scale + offset(axes[2]);
            let center = [
                nums[2] * scale + offset(axes[0]),
                nums[3] * scale + offset(axes[1]),
            ];
            out.push(Event::Arc(end, axes, center, nums[4] as i64, scale));
        } else if call.starts_with("NURBS_FEED") {
            out.push(Event::Spline);
        } else if call.starts_with("PROGRAM_STOP") {
            out.push(Event::Stop);
        }
    }
    out
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// LinuxCNC's sweep rule (rotation > 0 CCW, equal angles a full turn).
fn sweep(t1: f64, t2: f64, turn: i64) -> f64 {
    if turn > 0 {
        let t2 = if t2 <= t1 { t2 + TAU } else { t2 };
        t2 - t1 + TAU * (turn - 1) as f64
    } else {
        let t2 = if t2 >= t1 { t2 - TAU } else { t2 };
        t2 - t1 - TAU * (-turn - 1) as f64
    }
}

/// The options our side of the comparison reads with: millimetres, the geometry as programmed.
pub(crate) fn compare_options() -> ParseOptions {
    ParseOptions {
        stage_unit: LengthUnit::Mm,
        arc_tolerance: 1e-7,
        exact: true, // the geometry as programmed (no G64 blending)
        ..ParseOptions::default()
    }
}

/// Our moves: (end, length) per block, in order.
fn ours(name: &str, src: &str, opts: &ParseOptions) -> Vec<([f64; 3], f64)> {
    let p = parse_program(name, src, opts).unwrap_or_else(|d| panic!("{d}"));
    let mut out: Vec<(usize, [f64; 3], f64)> = Vec::new();
    let mut previous_arc = false;
    for s in &p.toolpath.segments {
        let e = s.curve.end();
        // An arc's cubic pieces are one canonical move; lines (canned cycles, G28) are one each.
        // (An exact arc is one piece: a corner arc and the compensated arc after it are two.)
        let arc = s.meta.kind == MotionKind::Arc
            && !matches!(s.curve.shape, nanofeed::path::Shape::Arc(_));
        let continues = arc && previous_arc;
        previous_arc = arc;
        match out.last_mut() {
            Some((line, end, len)) if continues && *line == s.meta.line => {
                *end = [e.x, e.y, e.z];
                *len += s.curve.arc_length();
            }
            _ => out.push((s.meta.line, [e.x, e.y, e.z], s.curve.arc_length())),
        }
    }
    out.into_iter().map(|(_, e, l)| (e, l)).collect()
}

/// Compares block by block; returns the mismatches. Moves shorter than the print rounding
/// are skipped on both sides (we drop exact zero-length ones; rs274 prints rounded ones).
fn compare(name: &str, src: &str, canon: &str, compared: &mut usize) -> Vec<String> {
    compare_with(name, src, canon, &compare_options(), compared)
}

/// [`compare`] reading our side with `opts`.
pub(crate) fn compare_with(
    name: &str,
    src: &str,
    canon: &str,
    opts: &ParseOptions,
    compared: &mut usize,
) -> Vec<String> {
    let mine: Vec<_> = ours(name, src, opts)
        .into_iter()
        .filter(|(_, len)| *len > ZERO_MOVE_MM)
        .collect();
    let mut bad = Vec::new();
    let mut lc_pos = [0.0; 3];
    let mut k = 0;
    let mut their_count = 0;
    let mut after_stop = false;
    for ev in events(canon) {
        let (lc_end, lc_len, scale, sw) = match ev {
            Event::Stop => {
                after_stop = true;
                continue;
            }
            Event::Line(end, scale) => {
                let len = dist(lc_pos, end);
                lc_pos = end;
                if len <= ZERO_MOVE_MM {
                    continue;
                }
                (Some(end), Some(len), scale, 0.0)
            }
            Event::Arc(end, [a, b, n], c, turn, scale) => {
                let (s1, s2) = (lc_pos[a] - c[0], lc_pos[b] - c[1]);
                let (e1, e2) = (end[a] - c[0], end[b] - c[1]);
                let r = (s1.hypot(s2) + e1.hypot(e2)) / 2.0;
                let sw = sweep(s2.atan2(s1), e2.atan2(e1), turn);
                let len = (r * sw).hypot(end[n] - lc_pos[n]);
                lc_pos = end;
                (Some(end), Some(len), scale, sw.abs())
            }
            Event::Spline => (None, None, 1.0, 0.0),
        };
        their_count += 1;
        // G88 leaves the retract to the operator at its program stop; we traverse it to the
        // level rs274 continues from, a move rs274 does not print.
        let retract = std::mem::take(&mut after_stop)
            && lc_end.is_some_and(|e| {
                let near = |m: Option<&([f64; 3], f64)>| m.is_some_and(|m| dist(m.0, e) < 1e-3);
                !near(mine.get(k)) && near(mine.get(k + 1))
            });
        let mut lc_len = lc_len;
        if retract {
            // rs274's move starts where the retract ends (a line, as G88 is followed by the
            // next hole's traverse or the program's next move).
            if let (Event::Line(e, _), Some(l)) = (ev, lc_len.as_mut()) {
                *l = dist(mine[k].0, e);
            }
            k += 1;
            their_count += 1;
        }
        let Some(&(end, len)) = mine.get(k) else {
            continue;
        };
        k += 1;
        *compared += 1;
        let round = PRINT_ROUNDING * scale;
        match lc_end {
            Some(e) if dist(end, e) > 4.0 * round => {
                bad.push(format!("{name} move {k}: end {end:?} vs rs274 {e:?}"));
            }
            Some(_) => {}
            // rs274 does not print a spline's end: continue from ours.
            None => lc_pos = end,
        }
        // A rounded centre moves an arc's length by about (1 + sweep)·rounding.
        if let Some(l) = lc_len
            && (len - l).abs() > 1e-6 * l + 8.0 * round * (1.0 + sw)
        {
            bad.push(format!("{name} move {k}: length {len} vs rs274 {l}"));
        }
    }
    if mine.len() != their_count {
        bad.push(format!(
            "{name}: {} moves here, {their_count} in rs274",
            mine.len()
        ));
    }
    bad
}

/// LinuxCNC insists on `%` or M2 at the end and rejects control characters; the programs
/// are otherwise given as they are.
pub(crate) fn for_linuxcnc(src: &str) -> String {
    let clean: String = src
        .chars()
        .filter(|c| !c.is_control() || "\n\r\t".contains(*c))
        .collect();
    format!("{clean}\nM2\n")
}

const PROGRAMS: &[(&str, &str)] = &[
    (
        "r_form.ngc",
        "G21 F100\nG0 X10\nG3 X0 Y10 R10\nG3 X10 Y0 R-10\nG2 X0 Y-10 R-10\n",
    ),
    (
        "turns.ngc",
        "G21 F100\nG0 X5\nG2 I-5 P3 Z2\nG3 X5 Y0 I-5 J0 Z0\n",
    ),
    (
        "planes.ngc",
        "G21 F100\nG18 G0 Z10\nG3 X10 Z0 I0 K-10\nG2 X0 Z10 R10 Y3\nG19 G3 Y13 Z10 J5 K-5\nG17 G2 X0 Y3 I-5 J-5\n",
    ),
    (
        "incremental.ngc",
        "G21 G91 F100\nG1 X1 Y2\nG2 X2 Y0 I1 J0\nG90.1 G90 G3 X4 Y2 I3.5 J2\nG91.1 G91 G1 Z-1\n",
    ),
    (
        "inch.ngc",
        "G20 F10\nG1 X0.1 Y0.2\nG3 X0.3 Y0.2 I0.1 J0\nG21 G1 X1 Y1\n",
    ),
    (
        "splines.ngc",
        "G21 F100\nG5 X10 Y0 I3 J4 P-3 Q4\nG5 X20 Y0 P-3 Q-4\nG5.1 X30 Y0 I5 J5\nG1 X31 Y1\n",
    ),
    (
        "modal.ngc",
        "G21 F100\nG1 X1\nY1\nG0 X0\nG2 X0 Y-1 I0 J-1\nX0 Y-3 J-1\n",
    ),
    (
        "blanks.ngc",
        "G21 F100\nG0X +0. 12 34Y 7\ng1 x1.5\n/G1 X3\n",
    ),
    ("parameters.ngc", PARAMETERS),
    ("owords.ngc", OWORDS),
    ("offsets.ngc", OFFSETS),
    ("canned.ngc", CANNED),
    ("canned_more.ngc", CANNED_MORE),
    ("canned_planes.ngc", CANNED_PLANES),
    ("canned_levels.ngc", CANNED_LEVELS),
    ("inch_offsets.ngc", INCH_OFFSETS),
];

/// Every operator and function, numbered / named / global parameters, same-line settings.
const PARAMETERS: &str = "#1=2
#<r>=[#1*3]
#<_g>=[2**3**2 MOD 7]
G21 F100
G1 X[#1+#<r>] Y[ATAN[1]/[1]]
G1 X[SQRT[16]*COS[60]] Y[FIX[-2.5]+FUP[2.5]+ROUND[2.5]]
G1 X[ABS[-3]+EXP[0]+LN[1]] Y[ASIN[1]/ACOS[0]+SIN[30]+TAN[45]]
G1 X[1 LT 2 AND 3 GT 2] Y[#<_g> + [4 XOR 0] + [0 OR 0] + [1 EQ 1.00001] + [2 NE 2]]
G1 X[EXISTS[#<r>]*5+EXISTS[#<nope>]] Y[-#1 - -3 + 1 GE 1 + 2 LE 2]
#3=1 #4=[#3+1] G1 X[#3+7] Y[#4+7]
G1 X#3 Y#4
##3=9 G1 X[-7 MOD 3] Y[7.5 MOD -2]
G1 X#2 Y[#[1+1]/2]
G1 X[#<_x> + 1] Y[#5420 + #<_y>]
";

/// Subroutines (arguments, return values, called before their definition), loops, branches.
const OWORDS: &str = "G21 F100
o<sq> sub
  G1 X[#1] Y[#2]
  G1 X[#1 + #3] Y[#2]
  o<sq> return [#1 * 2]
o<sq> endsub
#1 = 0
o10 while [#1 LT 5]
  #1 = [#1 + 1]
  o11 if [#1 EQ 2]
    o10 continue
  o11 elseif [#1 EQ 4]
    G1 X40 Y40
  o11 else
    G1 X[#1] Y[#1 * 2]
  o11 endif
o10 endwhile
o20 repeat [3]
  G91 G1 X1
  G90
o20 endrepeat
#2 = 0
o30 do
  #2 = [#2 + 1]
  G1 Y[#2 * 3]
  o40 if [#2 GE 3]
    o30 break
  o40 endif
o30 while [1]
o<sq> call [5] [6] [7]
G1 X#<_value> Y#1
o<later> call [2]
G1 X1 Y1
M2
o<later> sub
  G1 X[#1 * 10] Y[#1]
  o<deeper> call [#1 + 1]
o<later> endsub
o<deeper> sub
  G1 X[#1] Y[#1 * 7]
o<deeper> endsub
";

/// G92 family, G54–G59.3 with G10 L2/L20, G53, G28/G30 with and without axis words.
const OFFSETS: &str = "G21 F100
G0 X1 Y1 Z1
G92 X0 Y0
G1 X2 Y2
G92.2
G1 X2 Y3
G92.3
G1 X3 Y3
G92.1
G1 X3 Y4
G10 L2 P2 X10 Y20 Z1
G55 G1 X1 Y1
G10 L20 P0 X0 Y0
G1 X1 Y2
G91 G1 X1 Y1
G90
G54 G1 X1 Y1
G53 G0 X5 Y5
G28.1
G0 X7 Y8 Z3
G28
G0 X2 Y2
G30.1
G0 X9 Y9
G28 X4 Y4
G30 Z0
G92 X1 Y2 Z3
G1 X4
G59.3 G1 X1 Y1
";

/// G98 / G99, G81 G82 G83 G73 G85 G89 G86, sticky Z R, repeats L in G91.
const CANNED: &str = "G21 F100 G17 G90 M3 S1000
G0 Z5
G98 G81 X1 Y1 Z-1 R2
X2 Y2
G99 G82 X3 Y3 Z-2 R1 P0.5
G83 X4 Y4 Z-3 R1 Q1
G73 X5 Y5 Z-2.5 R1 Q0.7
G85 X6 Y6 Z-1 R1
G89 X7 Y7 Z-1 R1 P0.2
G98 G86 X8 Y8 Z-1 R1.5 P0
G80
G0 Z-0.5
G81 X9 Y9 Z-2 R0
G0 Z5
G91 G81 X1 Y0 Z-1 R-2 L3
G90 G80
G0 X0 Y0
";

/// G84, G87 (G90 and G91), G88 (its manual retract), rs274's default retract mode (G99),
/// G98 after G99 in one series, a cycle under a work offset.
const CANNED_MORE: &str = "G21 F100 M3 S1000
G0 Z5
G84 X1 Y1 Z-1 R2
G98 G84 X2 Y2 Z-1 R2 P0.2
G99 X3
G98 X4
G80
G87 X2 Y2 Z-1 R2 I0.5 J0.25 K0
G0 Z5
G91 G87 X1 Y1 Z-1 R-2 I0.5 J0.25 K0.5 L2
G90 G80
G0 Z5
G99 G88 X3 Y3 Z-1 R2 P0.3
X4 Y5
G98 G88 X5 Y5 Z-1 R2 P0.3
G80
G10 L2 P2 X10 Y10 Z1
G55 G98 G82 X1 Y1 Z-1 R2 P0.1
G54 G80
G0 X0 Y0
";

/// Canned cycles in G18 (drilling along Y at Z X) and G19 (along X at Y Z), incremental
/// repeats, G87's I J K in both planes.
const CANNED_PLANES: &str = "G21 F100 M3 S1000
G18 G0 Y5
G98 G81 X1 Z1 Y-1 R2
G83 X2 Z2 Y-2 R1 Q0.7
G91 G81 X1 Z0.5 Y-1 R-2 L3
G90 G87 X3 Z3 Y-1 R2 I0.5 J0 K0.25
G80
G19 G0 X5
G99 G82 Y2 Z2 X-1 R3 P0.1
G73 Y3 Z1 X-2 R1 Q0.6
G87 Y4 Z4 X-1 R2 I0.5 J0.3 K0.2
G80
G17 G0 X0 Y0 Z5
";

/// The levels of a series: R above the initial level mid-series, G98 / G99 switches, a
/// mode change from below R, a new series from below R, G91 relative to the initial level.
const CANNED_LEVELS: &str = "G21 F100 M3 S1000
G0 Z3
G98 G81 X1 Y1 Z-1 R1
X2 R4
X3 R1
G99 X4 R0.5
G98 X5 R6
X6 R1
G99 G82 X7 Z-1 R2 P0.1
G81 X8 Z-1 R1
G91 X1 Z-1 R-1 L2
G90 G80
G0 Z0.5
G81 X5 Z-1 R2
G80
";

/// Offsets survive a change of units.
const INCH_OFFSETS: &str = "G21 F100
G10 L2 P1 X10 Y5
G1 X1 Y1
G20
G1 X0.1 Y0.1
G92 X0
G1 X0.2
G21
G1 X3 Y3
";

/// The inline programs and the grammar's examples: their canonical moves agree with rs274's.
#[test]
#[ignore = "needs rs274 (LinuxCNC)"]
fn toolpaths_match_linuxcnc() {
    let mut inputs: Vec<(String, String)> = PROGRAMS
        .iter()
        .map(|(n, s)| (n.to_string(), s.to_string()))
        .collect();
    // The grammar's examples (between `---- example: NAME ----` and `---- end ----`).
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let grammar = std::fs::read_to_string(root.join("grammars/gcode.ebnf")).unwrap();
    let mut current: Option<(String, String)> = None;
    for line in grammar.lines() {
        if let Some(n) = line.trim().strip_prefix("---- example:") {
            current = Some((
                format!("gcode.ebnf#{}", n.trim_end_matches('-').trim()),
                String::new(),
            ));
        } else if line.trim() == "---- end ----" {
            inputs.extend(current.take());
        } else if let Some((_, body)) = current.as_mut() {
            body.push_str(line);
            body.push('\n');
        }
    }
    // Not vacuous: the test programs alone have 30 moves.
    let compared = moves_agree_with_linuxcnc(inputs, false);
    assert!(compared >= 30, "only {compared} moves compared");
}

/// Every corpus program rs274 accepts: its canonical moves agree with ours (those LinuxCNC
/// rejects are `gcode_corpus::what_we_reject_linuxcnc_rejects`' business).
#[test]
#[ignore = "needs ../shared/corpus and rs274 (LinuxCNC)"]
fn corpus_toolpaths_match_linuxcnc() {
    let mut inputs = Vec::new();
    for e in std::fs::read_dir(crate::util::corpus_dir())
        .unwrap()
        .flatten()
    {
        let p = e.path();
        if p.extension().is_some_and(|x| x != "md") {
            let text = String::from_utf8_lossy(&std::fs::read(&p).unwrap()).into_owned();
            inputs.push((p.display().to_string(), text));
        }
    }
    // Not vacuous: the corpus has about 1700 moves rs274 accepts.
    let compared = moves_agree_with_linuxcnc(inputs, true);
    assert!(compared >= 1000, "only {compared} moves compared");
}

/// Runs rs274 on each `(name, source)` and compares its canonical moves with our toolpath;
/// panics listing every disagreement, else returns the number of moves compared. With
/// `skip_rejected` (corpus programs), a program rs274 rejects is not compared.
fn moves_agree_with_linuxcnc(mut inputs: Vec<(String, String)>, skip_rejected: bool) -> usize {
    let rs274 = rs274();
    inputs.sort();
    let mut bad = Vec::new();
    let mut compared = 0;
    for (name, src) in &inputs {
        match run(&rs274, &for_linuxcnc(src)) {
            Ok(canon) => bad.extend(compare(name, src, &canon, &mut compared)),
            Err(e) if skip_rejected => eprintln!("{name}: not compared, rs274: {e}"),
            Err(e) => bad.push(format!("{name}: rs274 failed: {e}")),
        }
    }
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
    eprintln!("{compared} moves agree with rs274");
    compared
}

#[test]
#[ignore = "needs rs274 (LinuxCNC)"]
fn our_errors_are_linuxcnc_errors() {
    let rs274 = rs274();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut bad = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let text = std::fs::read_to_string(e.path()).unwrap();
        let ours = parse_program("b.ngc", &text, &ParseOptions::default()).expect_err("bad file");
        // Features LinuxCNC has and we reject deliberately, and one check of LinuxCNC's
        // documentation that its interpreter (2.9) does not make.
        // And values that overflow only once converted to the stage's µm (LinuxCNC computes
        // in mm or inches, where 10**306 is still finite).
        if ours.message.contains("not supported")
            || ours.message.contains("first G5 of a series")
            || ours.message.contains("in stage units")
        {
            continue;
        }
        // Give LinuxCNC a feed so that its "zero feed" rule does not hide the real check.
        let src = for_linuxcnc(&text).replacen('\n', "\nF1\n", 1);
        if let Ok(canon) = run(&rs274, &src) {
            let _ = canon;
            bad.push(format!(
                "{}: LinuxCNC accepts it; we say {}",
                e.path().display(),
                ours.message
            ));
        }
    }
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
}
