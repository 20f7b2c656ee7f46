//! `simulate` against closed forms: the exact ZOH plant against the continuous second-order
//! step and ramp responses, the steady ramp following error of PD and PID loops against the
//! final-value formulas, exact-model feedforward down to the noise floor, and the loop
//! analysis against a diverging simulation.

use nalgebra::Vector2;
use nanofeed::simulate::controller::Gains;
use nanofeed::simulate::feedforward::FeedforwardModel;
use nanofeed::simulate::loop_analysis::{OpenLoop, sum_of_modes};
use nanofeed::simulate::noise::Noise;
use nanofeed::simulate::plant::{Mode, Plant};
use nanofeed::simulate::servo::{AxisModel, AxisServo};
use nanofeed::simulate::tuning::tune;
use nanofeed::simulate::zoh::DiscreteMode;
use nanofeed::stage::Control;
use std::f64::consts::TAU;

/// The built-in stage's flexure: 0.15 kg, 1 N/µm, 15 N·s/m (411 Hz, ζ = 0.019).
const MASS_KG: f64 = 0.15;
const STIFFNESS: f64 = 1.0e6;
const DAMPING: f64 = 15.0;
const PERIOD_S: f64 = 5e-5;
/// Micrometres per metre (the tests' stage unit is µm).
const UM_PER_M: f64 = 1e6;

/// Continuous unit-force step response of m·ẍ + c·ẋ + k·x = 1 (underdamped), from rest.
fn step_response(t: f64) -> f64 {
    let wn = (STIFFNESS / MASS_KG).sqrt();
    let zeta = DAMPING / (2.0 * (STIFFNESS * MASS_KG).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * wn * t).exp();
    (1.0 - decay * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())) / STIFFNESS
}

/// Continuous response to the force ramp F = t (N/s), from rest: the integral of the step
/// response, x(t) = (t − 2ζ/ωₙ + e^{−ζωₙt}·(2ζ/ωₙ·cos ω_d t + (2ζ² − 1)/ω_d·sin ω_d t)) / k.
fn ramp_response(t: f64) -> f64 {
    let wn = (STIFFNESS / MASS_KG).sqrt();
    let zeta = DAMPING / (2.0 * (STIFFNESS * MASS_KG).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * wn * t).exp();
    let osc = 2.0 * zeta / wn * (wd * t).cos() + (2.0 * zeta * zeta - 1.0) / wd * (wd * t).sin();
    (t - 2.0 * zeta / wn + decay * osc) / STIFFNESS
}

fn flexure() -> Mode {
    Mode::mass_spring_damper(MASS_KG, STIFFNESS, DAMPING)
}

#[test]
fn zoh_plant_matches_the_continuous_step_response_at_every_sample() {
    let d = DiscreteMode::new(&flexure(), PERIOD_S);
    let force_n = 50.0;
    let mut s = Vector2::zeros();
    let scale = force_n / STIFFNESS;
    // 0.2 s: about 80 periods of the resonance, the ringing decays by e^{-ζωt} ≈ 1e-4.
    for n in 1..=4000 {
        s = d.step(s, force_n);
        let want = force_n * step_response(n as f64 * PERIOD_S);
        assert!(
            (s[0] - want).abs() <= 1e-9 * scale,
            "n = {n}: {} vs {want}",
            s[0]
        );
    }
}

/// A force ramp held at each period's midpoint value is the continuous ramp plus a zero-mean
/// sawtooth of amplitude r·T/2; the flexure passes that at most r·T/2·T²/(8m)·… — bounded
/// here by r·T³/m, a few 10⁻¹⁴ m against a response of micrometres.
#[test]
fn zoh_plant_matches_the_continuous_ramp_response() {
    let d = DiscreteMode::new(&flexure(), PERIOD_S);
    let rate_n_per_s = 2.0e3;
    let bound = rate_n_per_s * PERIOD_S.powi(3) / MASS_KG;
    let mut s = Vector2::zeros();
    let mut worst = 0.0_f64;
    for n in 0..4000 {
        let held = rate_n_per_s * (n as f64 + 0.5) * PERIOD_S;
        s = d.step(s, held);
        let want = rate_n_per_s * ramp_response((n + 1) as f64 * PERIOD_S);
        worst = worst.max((s[0] - want).abs());
    }
    assert!(worst <= bound, "worst {worst} m, bound {bound} m");
    // The response is not trivially small: 0.4 N at the end moves 0.4 µm.
    assert!(s[0] > 0.3e-6);
}

/// A free mass with viscous damping under a constant force: x = (F/c)·t − (F·m/c²)(1 − e^{−ct/m}).
#[test]
fn zoh_free_mass_ramps_at_force_over_damping() {
    let mode = Mode::mass_spring_damper(MASS_KG, 0.0, DAMPING);
    let d = DiscreteMode::new(&mode, PERIOD_S);
    let f = 3.0;
    let mut s = Vector2::zeros();
    for n in 1..=2000 {
        s = d.step(s, f);
        let t = n as f64 * PERIOD_S;
        let want = f / DAMPING * t
            - f * MASS_KG / DAMPING.powi(2) * (1.0 - (-DAMPING * t / MASS_KG).exp());
        assert!(
            (s[0] - want).abs() <= 1e-10 * want.abs().max(1e-9),
            "n = {n}"
        );
    }
}

/// An axis without force limits (envelope none) in µm.
fn axis(plant: Plant, stiffness: f64) -> AxisModel {
    AxisModel {
        plant,
        model: FeedforwardModel {
            mass_kg: MASS_KG,
            damping_n_s_per_m: DAMPING,
            stiffness_n_per_m: stiffness,
            preload_n: 0.0,
            gain: 1.0,
        },
        retracted_at: 0.0,
        metres_per_unit: 1.0 / UM_PER_M,
        envelope: None,
    }
}

/// Runs `reference(t)` (µm) and returns the following errors r_k − y_k (µm).
fn track(mut servo: AxisServo, reference: impl Fn(f64) -> f64, samples: usize) -> Vec<f64> {
    let r = |k: isize| reference(k.max(0) as f64 * PERIOD_S);
    (0..samples as isize)
        .map(|k| {
            let step = servo.step([r(k - 1), r(k), r(k + 1), r(k + 2)]);
            r(k) - step.position
        })
        .collect()
}

/// PID on the flexure (a type-1 loop: one integrator): on a ramp r = v·t the steady error is
/// e = v / K_v with K_v = lim s·C(s)P(s) = ki/k, whatever kp and kd.
#[test]
fn pid_steady_ramp_error_is_k_v_over_ki() {
    let plant = Plant {
        modes: vec![flexure()],
    };
    let tuned = tune(&plant, &Control::default_for_plant(), PERIOD_S);
    assert!(tuned.margins.stable);
    let v_um_s = 2000.0;
    let servo = AxisServo::new(
        axis(plant, STIFFNESS),
        tuned.gains,
        false,
        None,
        0.0,
        PERIOD_S,
    );
    let errors = track(servo, |t| v_um_s * t, 20_000);
    let want = STIFFNESS * v_um_s / tuned.gains.ki_n_per_m_s;
    let got = *errors.last().unwrap();
    assert!(
        (got - want).abs() <= 1e-6 * want,
        "steady error {got} µm, formula {want} µm"
    );
}

/// PD on a damped free mass (type 1 through the plant): e = v·c/kp.
#[test]
fn pd_steady_ramp_error_on_a_free_mass_is_c_v_over_kp() {
    let plant = Plant {
        modes: vec![Mode::mass_spring_damper(MASS_KG, 0.0, DAMPING)],
    };
    let w = TAU * 300.0;
    let gains = Gains {
        kp_n_per_m: MASS_KG * w * w,
        ki_n_per_m_s: 0.0,
        kd_n_s_per_m: 2.0 * 0.7 * MASS_KG * w,
        derivative_filter_hz: 5000.0,
        notch: None,
    };
    let v_um_s = 1500.0;
    let servo = AxisServo::new(axis(plant, 0.0), gains, false, None, 0.0, PERIOD_S);
    let errors = track(servo, |t| v_um_s * t, 10_000);
    let want = DAMPING * v_um_s / gains.kp_n_per_m;
    let got = *errors.last().unwrap();
    assert!(
        (got - want).abs() <= 1e-6 * want,
        "steady error {got} µm, formula {want} µm"
    );
}

/// A smooth move, 20 + 10·sin⁴(π·f·t) µm at f = 40 Hz (v, a, j all zero at the start, so the
/// feedforward starts without a step): with the exact model feedforward the error is at the
/// level of the midpoint rule's O(T²) residue (≈ k·ä·T²/24 / k, 10⁻⁴ nm here), orders of
/// magnitude below feedback alone; with sensor noise, the moving stage's error is the standing
/// stage's.
#[test]
fn exact_model_feedforward_drives_the_error_to_the_noise_floor() {
    let plant = Plant {
        modes: vec![flexure()],
    };
    let tuned = tune(&plant, &Control::default_for_plant(), PERIOD_S);
    let move_um = |t: f64| 20.0 + 10.0 * (std::f64::consts::PI * 40.0 * t).sin().powi(4);
    let hold_um = |_t: f64| 20.0;
    let n = 1500;
    let peak = |e: &[f64]| e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let rms = |e: &[f64]| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    let run = |ff: bool, noise: Option<Noise>, r: &dyn Fn(f64) -> f64| {
        let a = axis(plant.clone(), STIFFNESS);
        track(
            AxisServo::new(a, tuned.gains, ff, noise, r(0.0), PERIOD_S),
            r,
            n,
        )
    };
    let feedback = peak(&run(false, None, &move_um));
    let with_ff = peak(&run(true, None, &move_um));
    assert!(feedback > 1e-2, "feedback alone lags: {feedback} µm");
    // The midpoint rule's residue: the held force misses the period's mean by ≈ k·δ̈·T²/24.
    let h = 1e-5;
    let accel_max = (0..n)
        .map(|k| {
            let t = k as f64 * PERIOD_S;
            ((move_um(t + h) - 2.0 * move_um(t) + move_um(t - h)) / (h * h)).abs()
        })
        .fold(0.0, f64::max);
    let residue = accel_max * PERIOD_S * PERIOD_S / 24.0;
    assert!(with_ff < 1e-4 * feedback, "{with_ff} vs {feedback} µm");
    assert!(
        with_ff < 3.0 * residue,
        "{with_ff} µm vs residue {residue} µm"
    );
    let sigma_um = 1e-3;
    let noisy_move = rms(&run(true, Some(Noise::new(7, sigma_um)), &move_um));
    let noisy_hold = rms(&run(true, Some(Noise::new(7, sigma_um)), &hold_um));
    assert!(
        (noisy_move - noisy_hold).abs() <= 0.02 * noisy_hold,
        "moving {noisy_move} µm vs standing {noisy_hold} µm"
    );
    assert!(noisy_hold > 0.1 * sigma_um && noisy_hold < 2.0 * sigma_um);
}

/// The loop analysis says "unstable" exactly when the simulation diverges.
#[test]
fn loop_analysis_agrees_with_the_simulation_on_stability() {
    let plant = Plant {
        modes: vec![flexure()],
    };
    let tuned = tune(&plant, &Control::default_for_plant(), PERIOD_S);
    let m = &tuned.margins;
    assert!(m.stable && m.phase_margin_deg.unwrap() > 40.0, "{m:?}");
    let crossover = m.crossover_hz.unwrap();
    assert!((crossover / tuned.target_crossover_hz - 1.0).abs() < 1e-3);
    let gm = m.gain_margin_db.unwrap();
    for (factor, stable) in [
        (0.9 * 10f64.powf(gm / 20.0), true),
        (1.1 * 10f64.powf(gm / 20.0), false),
    ] {
        let g = Gains {
            kp_n_per_m: tuned.gains.kp_n_per_m * factor,
            ki_n_per_m_s: tuned.gains.ki_n_per_m_s * factor,
            kd_n_s_per_m: tuned.gains.kd_n_s_per_m * factor,
            ..tuned.gains
        };
        let servo = nanofeed::simulate::controller::Controller::new(g, PERIOD_S, 0.0);
        let modes: Vec<_> = plant
            .modes
            .iter()
            .map(|md| DiscreteMode::new(md, PERIOD_S).transfer_function())
            .collect();
        let margins =
            OpenLoop::new(servo.transfer_function(), sum_of_modes(&modes)).margins(PERIOD_S);
        assert_eq!(margins.stable, stable, "gain × {factor}: {margins:?}");
        let sim = AxisServo::new(
            axis(plant.clone(), STIFFNESS),
            g,
            false,
            None,
            0.0,
            PERIOD_S,
        );
        let e = track(sim, |t| if t > 0.0 { 1.0 } else { 0.0 }, 20_000);
        let tail = e[19_000..].iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        assert_eq!(tail < 1e-3, stable, "gain × {factor}: tail error {tail} µm");
    }
}
