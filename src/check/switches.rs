//! `check --program`: every switch of the `tool` and `dout<n>` columns happens where the
//! program puts it, within one servo period.
//!
//! The program's switches are its output events (the planned toolpath's `outputs`: M3/M4/M5,
//! M62–M65, mapped M codes), or the tool rest points of the Z rule where it has no tool
//! events; per column only the events that change the state count (the output is off before
//! the first one; of two events at one u the later wins).
//!
//! Each sample's path parameter u_k is that of its nearest point on the planned toolpath (the
//! path `plan` sampled) at or after u_{k−1}: the stage never moves backwards along the path,
//! and a path that crosses itself (a travel back over a cut) must not send u ahead. The
//! nearest point is searched in a window after u_{k−1} of a few times the sample's
//! displacement |x_k − x_{k−1}| (extended while the best point lies at its end), on a grid of
//! `WINDOW_GRID` points and refined by bisection on (P(u) − x_k)·P′(u) = 0. The stage passes an event at
//! u_e between the samples k − 1 and k with u_{k−1} < u_e ≤ u_k, at t_e = t_{k−1} + (t_k − t_{k−1})·(u_e − u_{k−1})/(u_k − u_{k−1}). The file's
//! column must change in the first sample at or past that point: 0 ≤ t_change − t_e ≤ T
//! (with [`SWITCH_PERIOD_REL_TOL`] of slack). The n-th change of a column in the file is
//! paired with the n-th switch of the program; a switch without a change in the file, or a
//! change without a switch, is an error naming the program line.

use crate::path::{OutputChange, RestKind, Toolpath};
use nalgebra::Vector3;
use serde::Serialize;

/// Slack on "0 ≤ t_change − t_event ≤ T", relative to T: rounding of the time stamps and of
/// the nearest-point parameter.
pub const SWITCH_PERIOD_REL_TOL: f64 = 1e-6;
/// A sample whose parameter is within this fraction of the path length below an event's u has
/// reached it (a rest point's samples sit at the event's position up to rounding).
const REACH_REL: f64 = 1e-9;
/// Grid points of the nearest-point window.
const WINDOW_GRID: usize = 16;
/// The window spans this many times the sample's displacement (u is only close to arc
/// length).
const WINDOW_SPAN: f64 = 4.0;
/// Bisection steps refining the best grid cell (rounding is reached in ~60).
const BISECTION_STEPS: usize = 80;
/// Problems listed in a report at most (the count is always given).
const MAX_LISTED: usize = 20;

/// One switch the program makes on a column.
#[derive(Debug, Clone, Copy)]
struct Expected {
    u: f64,
    on: bool,
    line: usize,
    /// When the stage passes it (s), once reached.
    t_s: Option<f64>,
    /// The first sample at it (u_k ≥ u_e − r).
    first: Option<u64>,
    /// The first sample past it (u_k > u_e + r): the last a change may be in.
    last: Option<u64>,
}

/// One change of a column in the file.
#[derive(Debug, Clone)]
struct Change {
    sample: u64,
    t_s: f64,
    on: bool,
    at: String,
    /// Source line of the planned piece nearest to the sample.
    program_line: usize,
}

#[derive(Debug)]
struct Channel {
    name: String,
    /// Index into the file's output columns.
    column: usize,
    expected: Vec<Expected>,
    /// The first event not yet reached, and not yet passed.
    next: usize,
    next_past: usize,
    value: f64,
    changes: Vec<Change>,
}

/// A switch that is not where the program puts it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwitchProblem {
    /// The column (`tool`, `dout<n>`).
    pub column: String,
    /// 1-based program line of the switch (or nearest the extra change).
    pub program_line: usize,
    /// What is wrong, with the sample and the times.
    pub message: String,
}

/// The result of the switch check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwitchReport {
    /// The columns checked (present in the file).
    pub columns: Vec<String>,
    /// Switches found where the program puts them.
    pub matched: usize,
    /// Of those, switches at a rest at their position (the stage stands there).
    pub at_rest: usize,
    /// Largest t_change − t_event over the matched switches on the move, in periods (≤ 1).
    pub largest_lag_periods: f64,
    /// Number of problems.
    pub problem_count: usize,
    /// The first problems (at most 20).
    pub problems: Vec<SwitchProblem>,
    /// No problems.
    pub ok: bool,
}

/// Streams the samples against the program's switches.
pub(crate) struct SwitchCheck<'a> {
    toolpath: &'a Toolpath,
    /// Previous sample's position.
    last_x: Option<Vector3<f64>>,
    period_s: f64,
    reach: f64,
    channels: Vec<Channel>,
    sample: u64,
    prev: Option<(f64, f64)>,
}

/// Per column name, the program's state-changing switches (u, on, line).
fn program_switches(toolpath: &Toolpath, name: &str) -> Vec<Expected> {
    let mut raw: Vec<(f64, bool, usize)> = toolpath
        .outputs
        .iter()
        .filter_map(|e| match e.change {
            OutputChange::Tool { on } if name == "tool" => Some((e.u, on, e.line)),
            OutputChange::Digital { index, on } if name == format!("dout{index}") => {
                Some((e.u, on, e.line))
            }
            _ => None,
        })
        .collect();
    if raw.is_empty() && name == "tool" {
        raw = toolpath
            .rest_points
            .iter()
            .filter_map(|r| match r.kind {
                RestKind::Tool { on } => Some((r.u, on, r.line)),
                _ => None,
            })
            .collect();
    }
    let mut out: Vec<Expected> = Vec::new();
    let mut state = false;
    for (i, &(u, on, line)) in raw.iter().enumerate() {
        // Of events at one u the last in program order wins.
        if raw.get(i + 1).is_some_and(|next| next.0 == u) {
            continue;
        }
        if on != state {
            out.push(Expected {
                u,
                on,
                line,
                t_s: None,
                first: None,
                last: None,
            });
            state = on;
        }
    }
    out
}

/// A change in sample `sample`, `lag` after the stage passes the event, is where the program
/// puts it: within one period after the event, or (a rest at the event: the stage stands at
/// its position) in a sample at the event's position, from the first that reaches it to the
/// first past it.
fn placed(e: &Expected, sample: u64, lag: f64, period: f64, slack: f64) -> bool {
    let timely = (-slack..=period + slack).contains(&lag);
    let at_position =
        e.first.is_some_and(|first| first <= sample) && e.last.is_none_or(|last| sample <= last);
    timely || at_position
}

fn is_switch_column(name: &str) -> bool {
    name == "tool"
        || name
            .strip_prefix("dout")
            .is_some_and(|n| n.parse::<u8>().is_ok())
}

impl<'a> SwitchCheck<'a> {
    /// A check of the file's `columns` (its output columns, in the order of the values given
    /// to [`SwitchCheck::add`]) against `planned`'s switches.
    pub(crate) fn new(planned: &'a Toolpath, columns: &[String], period_s: f64) -> Self {
        let channels = columns
            .iter()
            .enumerate()
            .filter(|(_, n)| is_switch_column(n))
            .map(|(column, name)| Channel {
                name: name.clone(),
                column,
                expected: program_switches(planned, name),
                next: 0,
                next_past: 0,
                value: 0.0,
                changes: Vec::new(),
            })
            .collect();
        SwitchCheck {
            toolpath: planned,
            last_x: None,
            period_s,
            reach: REACH_REL * planned.length().max(1.0),
            channels,
            sample: 0,
            prev: None,
        }
    }

    /// Adds a sample: time, position, the values of the output columns, where it is
    /// (`FILE:LINE` or `FILE: frame K`).
    pub(crate) fn add(&mut self, t: f64, x: [f64; 3], outputs: &[f64], at: impl Fn() -> String) {
        if self.channels.is_empty() {
            return;
        }
        let p = Vector3::from(x);
        let (u_prev, t_prev) = self.prev.unwrap_or((f64::NEG_INFINITY, t));
        let step = self.last_x.map_or(0.0, |q| (p - q).norm());
        let u = self.nearest_after(u_prev.max(0.0), step, p);
        self.last_x = Some(p);
        let program_line = self
            .toolpath
            .segments
            .get(self.toolpath.locate(u))
            .map_or(0, |seg| seg.meta.line);
        for ch in &mut self.channels {
            while let Some(e) = ch.expected.get_mut(ch.next) {
                if e.u > u + self.reach {
                    break;
                }
                let t_e = if u > u_prev && u_prev.is_finite() {
                    let share = ((e.u - u_prev) / (u - u_prev)).clamp(0.0, 1.0);
                    t_prev + share * (t - t_prev)
                } else {
                    t
                };
                e.t_s = Some(t_e);
                e.first = Some(self.sample);
                ch.next += 1;
            }
            while let Some(e) = ch.expected.get_mut(ch.next_past) {
                if e.u + self.reach >= u || ch.next_past >= ch.next {
                    break;
                }
                e.last = Some(self.sample);
                ch.next_past += 1;
            }
            let v = outputs[ch.column];
            if v != ch.value {
                ch.changes.push(Change {
                    sample: self.sample,
                    t_s: t,
                    on: v != 0.0,
                    at: at(),
                    program_line,
                });
                ch.value = v;
            }
        }
        self.prev = Some((u, t));
        self.sample += 1;
    }

    /// The u in [from, …) of the point of the path nearest to p, searched in windows of
    /// [`WINDOW_SPAN`]·`step` after `from` (see the module doc).
    fn nearest_after(&self, from: f64, step: f64, p: Vector3<f64>) -> f64 {
        let path = self.toolpath;
        let end = path.length();
        let dist = |u: f64| (path.position(u) - p).norm_squared();
        let span = (WINDOW_SPAN * step).max(self.reach);
        let mut lo = from;
        loop {
            let hi = (lo + span).min(end);
            let h = (hi - lo) / WINDOW_GRID as f64;
            let (best, _) = (0..=WINDOW_GRID)
                .map(|i| (i, dist(lo + h * i as f64)))
                .fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
            if best == WINDOW_GRID && hi < end {
                lo = hi - h;
                continue;
            }
            let a = lo + h * best.saturating_sub(1) as f64;
            let b = (lo + h * (best + 1) as f64).min(hi);
            return nearest_in(path, p, a, b);
        }
    }

    /// The report.
    pub(crate) fn finish(self) -> SwitchReport {
        let period = self.period_s;
        let slack = SWITCH_PERIOD_REL_TOL * period;
        let mut problems = Vec::new();
        let mut matched = 0;
        let mut largest_lag: f64 = 0.0;
        let mut at_rest = 0;
        let state = |on: bool| if on { "on" } else { "off" };
        for ch in &self.channels {
            let n = ch.expected.len().max(ch.changes.len());
            for i in 0..n {
                let problem = |line: usize, message: String| SwitchProblem {
                    column: ch.name.clone(),
                    program_line: line,
                    message,
                };
                match (ch.expected.get(i), ch.changes.get(i)) {
                    (Some(e), Some(c)) => {
                        let Some(t_e) = e.t_s else {
                            problems.push(problem(
                                e.line,
                                format!(
                                    "line {}: `{}` switches {} at sample {} ({}) but the stage \
                                     never passes the programmed position",
                                    e.line,
                                    ch.name,
                                    state(c.on),
                                    c.sample,
                                    c.at
                                ),
                            ));
                            continue;
                        };
                        let lag = c.t_s - t_e;
                        if c.on != e.on {
                            problems.push(problem(
                                e.line,
                                format!(
                                    "line {}: `{}` switches {} at sample {} ({}), the program \
                                     switches it {}",
                                    e.line,
                                    ch.name,
                                    state(c.on),
                                    c.sample,
                                    c.at,
                                    state(e.on)
                                ),
                            ));
                        } else if !placed(e, c.sample, lag, period, slack) {
                            problems.push(problem(
                                e.line,
                                format!(
                                    "line {}: `{}` switches {} at sample {} ({}), t = {:.9} s: \
                                     {:.2} periods {} the stage passes the programmed \
                                     position (t = {:.9} s); expected in the first sample at \
                                     or past it",
                                    e.line,
                                    ch.name,
                                    state(c.on),
                                    c.sample,
                                    c.at,
                                    c.t_s,
                                    lag.abs() / period,
                                    if lag < 0.0 { "before" } else { "after" },
                                    t_e
                                ),
                            ));
                        } else {
                            matched += 1;
                            if lag <= period + slack {
                                largest_lag = largest_lag.max(lag / period);
                            } else {
                                at_rest += 1;
                            }
                        }
                    }
                    (Some(e), None) => problems.push(problem(
                        e.line,
                        format!(
                            "line {}: the switch of `{}` {} is missing in the file{}",
                            e.line,
                            ch.name,
                            state(e.on),
                            e.t_s.map_or(String::new(), |t| format!(
                                " (the stage passes its position at t = {t:.9} s)"
                            ))
                        ),
                    )),
                    (None, Some(c)) => problems.push(problem(
                        c.program_line,
                        format!(
                            "line {}: `{}` switches {} at sample {} ({}), t = {:.9} s, where \
                             the program has no switch",
                            c.program_line,
                            ch.name,
                            state(c.on),
                            c.sample,
                            c.at,
                            c.t_s
                        ),
                    )),
                    (None, None) => {}
                }
            }
        }
        let problem_count = problems.len();
        problems.truncate(MAX_LISTED);
        SwitchReport {
            columns: self.channels.iter().map(|c| c.name.clone()).collect(),
            matched,
            at_rest,
            largest_lag_periods: largest_lag,
            problem_count,
            problems,
            ok: problem_count == 0,
        }
    }
}

/// The root in [a, b] of g(u) = (P(u) − p)·P′(u) (the nearest point, the squared distance's
/// derivative over 2) by bisection, to rounding; an end where g does not change sign.
fn nearest_in(path: &Toolpath, p: Vector3<f64>, mut a: f64, mut b: f64) -> f64 {
    let g = |u: f64| {
        let d = path.sample_jet_in(path.locate(u), u, 2).d;
        (d[0] - p).dot(&d[1])
    };
    if g(a) >= 0.0 {
        return a;
    }
    if g(b) <= 0.0 {
        return b;
    }
    for _ in 0..BISECTION_STEPS {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if g(m) < 0.0 { a = m } else { b = m }
    }
    0.5 * (a + b)
}

impl SwitchReport {
    /// Appends the report's lines to the check's table.
    pub(crate) fn write_table(&self, s: &mut String) {
        use std::fmt::Write;
        if self.columns.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "switches ({}): {} where programmed ({} at a rest; on the move largest lag {:.3} \
             periods), {} misplaced: {}",
            self.columns.join(", "),
            self.matched,
            self.at_rest,
            self.largest_lag_periods,
            self.problem_count,
            if self.ok { "ok" } else { "FAILED" }
        );
        for p in &self.problems {
            let _ = writeln!(s, "  {}", p.message);
        }
        if self.problem_count > self.problems.len() {
            let _ = writeln!(
                s,
                "  … and {} more",
                self.problem_count - self.problems.len()
            );
        }
    }
}
