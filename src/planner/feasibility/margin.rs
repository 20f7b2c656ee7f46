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
/// search keeps this (measured: every `programs/` file on `stage-va` verifies without a repair
/// at it, 15 of 16 plans 1–2·10⁻⁴ faster, the Lissajous at 1k knots 2.5·10⁻⁴ from the optimum
/// instead of 4.3·10⁻⁴). A piezo envelope has a static part that time does not scale, and at
/// this margin a one-shot repair can stop 1e-4 short (a v/a stage with piezos failed a line
/// that plans at 2·10⁻⁴). See [`search_margin`].
pub(crate) const SEARCH_MARGIN_VA: f64 = 2e-5;

/// With only such limits the margin is also at most this many times the search's tolerance
/// (a plan asked to converge to 10⁻⁶ should not stop 2·10⁻⁵ below its limits; the default
/// tolerance, 10⁻⁴, keeps [`SEARCH_MARGIN_VA`])…
pub(crate) const MARGIN_PER_TOLERANCE_VA: f64 = 5.0;
/// …but never less than this: the dense check finds the profile a few 10⁻⁵ over between the
/// search samples below it, and level starts no longer repair locally (measured on the
/// Lissajous at 10k knots: margin 5·10⁻⁶, 1.4·10⁻⁵ from the optimum, no repair; 5·10⁻⁷,
/// uniform slow-downs and 2.1–3.2·10⁻⁵).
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
