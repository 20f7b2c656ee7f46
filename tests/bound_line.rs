//! The 1-D straight-move answers against closed forms: the fastest FIR cascade under
//! velocity, acceleration and jerk is the double-S on every branch (cruise, no cruise,
//! jerk only); under all five limits it meets every limit and is never faster than the
//! double-S bound (which drops jounce and crackle).

use nanofeed::bound::cascade::{TimeLaw, fastest};
use nanofeed::bound::double_s_s;

const BUILT_IN: [f64; 5] = [3000.0, 2.0e5, 5.0e7, 2.0e11, 1.0e15];

#[test]
fn the_vaj_cascade_is_the_double_s() {
    let lim = &BUILT_IN[..3];
    // 1000 µm cruises; 31 µm reaches a but not v; 0.02 µm is jerk only (L < 2a³/j² = 0.128).
    for l in [1000.0, 100.0, 31.0, 1.0, 0.02] {
        let t: f64 = fastest(l, lim).iter().sum();
        let want = double_s_s(l, lim[0], lim[1], lim[2]);
        assert!(
            (t / want - 1.0).abs() < 1e-4,
            "L = {l}: cascade {t}, double-S {want}"
        );
    }
}

#[test]
fn the_five_limit_cascade_is_feasible_and_above_the_bound() {
    for l in [1000.0, 100.0, 31.0, 1.0, 0.02] {
        let d = fastest(l, &BUILT_IN);
        let law = TimeLaw::cascade(l, &d);
        let peaks = law.peaks();
        for k in 0..5 {
            assert!(
                peaks[k] <= BUILT_IN[k] * (1.0 + 1e-9),
                "L = {l}, order {}: {}",
                k + 1,
                peaks[k]
            );
        }
        let bound = double_s_s(l, BUILT_IN[0], BUILT_IN[1], BUILT_IN[2]);
        let gap = law.duration_s() / bound;
        eprintln!(
            "L = {l} µm: cascade {:.6e} s, double-S bound {bound:.6e} s, ratio {gap:.5}",
            law.duration_s()
        );
        assert!(gap >= 1.0, "L = {l}: cascade below the bound");
        assert!((law.length() / l - 1.0).abs() < 1e-12);
    }
}
