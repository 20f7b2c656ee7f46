//! One coarse-to-fine level: scans until the traverse time stops improving.
//!
//! Single-knot scans (the paper's step 2–3) run while each gains more than the tolerance
//! (relative time; looser on the coarser levels), alternating direction. When one stalls, one pass of window moves follows
//! (beyond the paper: a smooth bump over 5 or 13 knots lifts knots that a neighbour pins under
//! jerk and higher limits); if that pass gains more than the tolerance the single scans resume,
//! otherwise the level is done. Window trials check 2–3× the samples of a single-knot trial and
//! a window pass makes ~1.5× the trials of a scan, so they run only where single-knot raising
//! has stalled, not after every scan. Both kinds skip a search that failed before with every
//! control it reads unchanged since (`State::known_stuck`): an exact shortcut.

use crate::planner::search::knot_moves::{self, ScanParams};
use crate::planner::search::scan_order::WINDOW_HALF_WIDTHS;
use crate::planner::search::state::State;
use crate::planner::section_types::{ScanRec, SectionConfig};

/// A coarser level stops at this many times the tolerance: the next level starts from its
/// profile and converges anyway (history: docs/planner.md, design log).
const COARSE_TOLERANCE_FACTOR: f64 = 10.0;
/// Scans of a level whose time stays infinite before it gives up.
const MAX_INFINITE_SCANS: usize = 3;

/// What a level's scans did.
pub(crate) struct LevelScans {
    pub(crate) trials: usize,
    pub(crate) scans: Vec<ScanRec>,
}

/// Scans `st` until stalled (see the module doc); `scan_no` numbers scans across levels, so
/// the direction keeps alternating from one level to the next. Levels before the `finest`
/// stop at [`COARSE_TOLERANCE_FACTOR`] times the tolerance. With a `region`, only the
/// searches centred on controls i with `region[i]` run.
pub(crate) fn converge(
    st: &mut State,
    cfg: &SectionConfig,
    g_scale: f64,
    scan_no: &mut usize,
    (finest, region): (bool, Option<&[bool]>),
) -> LevelScans {
    let mut out = LevelScans {
        trials: 0,
        scans: Vec::new(),
    };
    let mut infinite_scans = 0;
    let mut windows_next = false;
    for _ in 0..cfg.max_scans.max(1) {
        // A long section (thousands of knots: seconds a scan) stops within a scan of a signal.
        if cfg
            .cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            break;
        }
        let p = ScanParams {
            retract: cfg.retract,
            g_scale,
            forward: scan_no.is_multiple_of(2),
            region,
        };
        *scan_no += 1;
        let before = st.time();
        let windows = windows_next;
        out.trials += if windows {
            window_pass(st, &p)
        } else {
            knot_moves::scan(st, &p)
        };
        let t = st.time();
        out.scans.push(ScanRec {
            spans: st.kv.spans(),
            duration_s: t,
            knot_ud: if cfg.record_scans {
                st.knot_ud()
            } else {
                Vec::new()
            },
        });
        // A level whose time stays infinite (some knot cannot leave 0) stops after a few
        // scans instead of running to `max_scans`: the next level or the caller decides.
        infinite_scans = if t.is_finite() { 0 } else { infinite_scans + 1 };
        if infinite_scans >= MAX_INFINITE_SCANS {
            break;
        }
        let tol = if finest {
            cfg.tolerance
        } else {
            COARSE_TOLERANCE_FACTOR * cfg.tolerance
        };
        let stalled = before.is_finite() && before - t <= tol * before;
        windows_next = stalled && !windows && cfg.window_moves;
        if stalled && !windows_next {
            break;
        }
    }
    out
}

/// One pass of window moves of every width. Returns the trials made.
fn window_pass(st: &mut State, p: &ScanParams) -> usize {
    let mut trials = 0;
    for (k, half) in WINDOW_HALF_WIDTHS.into_iter().enumerate() {
        if st.controls() > 2 * half + 2 {
            trials += knot_moves::window_scan(st, p, (k + 1, half), half.div_ceil(2));
        }
    }
    trials
}
