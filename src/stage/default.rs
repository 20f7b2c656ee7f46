//! The built-in stage: a 100 µm × 100 µm flexure-guided XY nanopositioner driven by one
//! preloaded piezo stack per axis, z absent. Identical to `programs/stage-default.toml`
//! (a test checks it).
//!
//! Where the numbers come from:
//! - Travel 0…100 µm per axis, servo 20 kHz: a typical closed-loop 100 µm XY flexure stage
//!   (PI P-733 / nPoint NPXY100 class) with a 20 kHz digital controller.
//! - v = 3000 µm/s, a = 2·10⁵ µm/s², j = 5·10⁷ µm/s³, s = 2·10¹¹ µm/s⁴, c = 10¹⁵ µm/s⁵: the
//!   limits of the project's issue; the paper's airfoil (chord ≈ 100 µm, ≈ 0.2 s) runs in the
//!   same regime, its jerk limit is 10⁶ µm/s³. Ramp times a/j = 4 ms, j/s = 0.25 ms,
//!   s/c = 0.2 ms are all several servo periods (50 µs).
//! - Moving mass 0.15 kg and flexure stiffness 1.0 N/µm: a 500 Hz-class first resonance,
//!   √(k/m)/2π = 411 Hz, as quoted for such stages unloaded to lightly loaded.
//! - Damping 15 N·s/m: modal damping ratio ζ = c / (2√(km)) ≈ 0.02, typical of metal flexures.
//! - Stack: blocked force 1000 N, free stroke 120 µm (a 10 × 10 mm² multilayer stack of about
//!   100 mm length, from stack datasheets: ≈ 10 N/µm stiffness), flexure preload 20 N.
//!   Holding 100 µm needs k·δ + F_p = 120 N of the 167 N the stack pushes there; the
//!   envelope leaves hundreds of m/s² of margin at these accelerations, so it binds only for
//!   accelerations of tens of m/s² near the end of the stroke.

use super::piezo::Piezo;
use super::{Axis, Stage};
use crate::units::LengthUnit;

impl Stage {
    /// The built-in default stage (see the module docs for the numbers' sources).
    pub fn builtin_default() -> Stage {
        let axis = Axis {
            travel: [0.0, 100.0],
            velocity: 3000.0,
            acceleration: 2.0e5,
            jerk: Some(5.0e7),
            jounce: Some(2.0e11),
            crackle: Some(1.0e15),
            piezo: Some(Piezo {
                moving_mass_kg: 0.15,
                flexure_stiffness_n_per_m: 1.0e6,
                damping_n_s_per_m: 15.0,
                blocked_force_n: 1000.0,
                free_stroke_um: 120.0,
                preload_n: 20.0,
                retracted_at: 0.0,
                second_mode: None,
            }),
            control: None,
        };
        Stage {
            units: LengthUnit::Um,
            sample_rate_hz: 20_000.0,
            feed: None,
            blend_tolerance: None,
            axes: [Some(axis.clone()), Some(axis), None],
            extra_axes: None,
            homes: super::Homes::default(),
            tool: Default::default(),
        }
    }
}
