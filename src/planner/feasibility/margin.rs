//! When a utilisation counts as feasible, and the margin the search keeps below the limits.
//!
//! Shared by the checker, the search state and the finishing step, so it depends on none of them.

/// A profile is feasible when every utilisation is at most this (1 = at the limit).
pub(crate) const FEASIBLE: f64 = 1.0;

/// A utilisation (or excess) that is over the limit, or not a number (counted as a violation).
pub(crate) fn violates(x: f64) -> bool {
    x.is_nan() || x > FEASIBLE
}
/// Margin kept by the search below the limits, so that the dense verification (which sees
/// points between the search samples) rarely finds the profile over a limit; it costs about
/// this fraction of the time. With jerk or higher limits the chain-rule terms of the highest
/// order vary fast between the samples (the dense check finds peaks a few 10⁻⁴ above them)…
pub(crate) const SEARCH_MARGIN: f64 = 2e-4;
/// …while velocity, feed and acceleration utilisations are smooth between samples and scale
/// exactly with time, so the repairs' factors (1 − 2·margin)/E land: with only such limits the
/// search keeps this. A piezo envelope has a static part that time does not scale, so it keeps
/// the wide margin. See [`search_margin`] (history: docs/planner.md, design log).
pub(crate) const SEARCH_MARGIN_VA: f64 = 2e-5;

/// With only such limits the margin is also at most this many times the search's tolerance
/// (a plan asked to converge to 10⁻⁶ should not stop 2·10⁻⁵ below its limits; the default
/// tolerance, 10⁻⁴, keeps [`SEARCH_MARGIN_VA`])…
pub(crate) const MARGIN_PER_TOLERANCE_VA: f64 = 5.0;
/// …but never less than this: below it the dense check finds the profile over between the
/// search samples and level starts no longer repair locally (history: docs/planner.md, design log).
pub(crate) const SEARCH_MARGIN_VA_MIN: f64 = 5e-6;

/// The search margin for limits whose highest order is `max_order`, `homogeneous` when every
/// one scales exactly with time (a line weight, [`crate::constraints::Constraint::line_weight`]:
/// velocity, feed, acceleration, …), for a search that stops at relative improvement
/// `tolerance`.
pub(crate) fn search_margin(max_order: usize, homogeneous: bool, tolerance: f64) -> f64 {
    if max_order <= 2 && homogeneous {
        (MARGIN_PER_TOLERANCE_VA * tolerance).clamp(SEARCH_MARGIN_VA_MIN, SEARCH_MARGIN_VA)
    } else {
        SEARCH_MARGIN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// v/a stages keep 5× the tolerance, between the floor and the usual margin; any limit of
    /// order ≥ 3, or one that time does not scale, keeps the wide margin whatever the tolerance.
    #[test]
    fn the_margin_follows_order_scaling_and_tolerance() {
        let cases = [
            (2, true, 1e-4, SEARCH_MARGIN_VA),
            (1, true, 1e-3, SEARCH_MARGIN_VA),
            (2, true, 2e-6, 1e-5),
            (2, true, 1e-6, SEARCH_MARGIN_VA_MIN),
            (2, true, 1e-9, SEARCH_MARGIN_VA_MIN),
            (2, false, 1e-6, SEARCH_MARGIN),
            (3, true, 1e-6, SEARCH_MARGIN),
            (5, true, 1e-4, SEARCH_MARGIN),
        ];
        for (order, homogeneous, tolerance, want) in cases {
            let got = search_margin(order, homogeneous, tolerance);
            assert!(
                (got - want).abs() <= 1e-18,
                "{order} {homogeneous} {tolerance}: {got}"
            );
        }
    }
}
