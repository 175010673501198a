//! Algorithm 1: the nonlinear frequency response, one sine frequency at a time
//! (methods.md §5).
//!
//! Each frequency is simulated from rest; a settling time of whole periods is discarded and
//! exactly `P` periods are recorded. Nothing is stored: the variance and the DFT bin at the
//! excitation frequency are accumulated on the fly.
//!
//! The integration step is shrunk (never enlarged) to the nearest value that divides the
//! period into a whole number of steps, so the recorded window is exactly `P` periods and the
//! excitation falls exactly on a DFT bin.
//!
//! A passive damper on a linear plant is linear time-invariant, and so is the sine (the
//! output of an undamped oscillator): that pair is stepped exactly with one matrix
//! exponential of the augmented six-state system, 64 steps per period, and the settling
//! periods are jumped over by repeated squaring. This is exact, not an approximation, and
//! is what makes the 50-point trade-off sweep cheap.

use crate::project::study::log_grid;
use std::f64::consts::TAU;
use std::sync::atomic::AtomicBool;

use nalgebra::{SMatrix, SVector};

use super::sweep::{Steady, Window, count_steps, settle_periods, steps_per_period, steps_taken};
use super::{FR_OUTPUTS, FrPoint};
use crate::model::LinearModel;
use crate::project::{Settings, SineSweep};
use crate::road::SineRoad;
use crate::sim::{DamperModel, Model, SimError, Simulator};

/// Steps per period of the exact LTI stepping.
pub const EXACT_STEPS_PER_PERIOD: u64 = 64;

/// The log-spaced frequency grid, Hz.
pub fn sine_grid(s: &SineSweep) -> Vec<f64> {
    log_grid(s.f_min_hz, s.f_max_hz, s.points)
}

/// Integration steps Algorithm 1 takes at `f_hz` (a cost estimate for scheduling and the
/// budget; an MR damper's steps count their sub-steps, `Model::work_per_step`). Under the
/// steady-state rule, the periods [`steady_periods`] expects.
pub fn cost_steps(model: &Model, settings: &Settings, f_hz: f64) -> u64 {
    let s = &settings.sine_sweep;
    let periods =
        steady_periods(model, s, f_hz).unwrap_or(settle_periods(s, f_hz) + s.periods as u64);
    if model.is_lti() {
        // The recorded steps of the six-state map (about one Algorithm 1 step each) and the
        // matrix exponential and squarings (measured: about 360 more).
        s.periods as u64 * EXACT_STEPS_PER_PERIOD + 360
    } else {
        let n = steps_per_period(settings.dt_s, f_hz);
        let steps = periods * n;
        let h = 1.0 / (f_hz * n as f64);
        match model.work_per_step(h) {
            1.0 => steps,
            w => (steps as f64 * w).round() as u64,
        }
    }
}

/// Periods (settling and recorded) the steady-state rule is expected to take at `f_hz`:
/// the transient of the slowest mode of the linear model (`σ` the mean of its decay rates
/// at `c_min` and at `c_max`; of a half car, of its eight states) decays by the tolerance
/// in `ln(1/tol)/σ` seconds, then two
/// periods show it steady and one is recorded; never more than the fixed rule's. `None`
/// when the rule is off or not expected to end early: an MR damper (its hysteresis states
/// settle slowly) or a sampled controller (its samples need not repeat period to period).
pub fn steady_periods(model: &Model, s: &SineSweep, f_hz: f64) -> Option<u64> {
    if s.steady_tolerance <= 0.0 || model.mr().is_some() {
        return None;
    }
    // A half car's rear damper on the same terms as its front one.
    if let Some(h) = &model.half
        && h.dampers.iter().any(|d| {
            d.mr().is_some()
                || matches!(
                    d,
                    crate::halfcar::model::CornerDamper::SemiActive {
                        controller_period_s: Some(_),
                        ..
                    }
                )
        })
    {
        return None;
    }
    let (c_lo, c_hi) = match &model.damper {
        DamperModel::Passive { c } => (*c, *c),
        DamperModel::SemiActive {
            controller_period_s: Some(_),
            ..
        } => return None,
        DamperModel::SemiActive { c_min, c_max, .. } => (*c_min, *c_max),
    };
    // A law spends its time at both ends: the mean of the two slowest decay rates.
    let sigma = *model
        .slowest_decay
        .get_or_init(|| 0.5 * (slowest_decay(model, c_lo) + slowest_decay(model, c_hi)));
    let fixed = settle_periods(s, f_hz) + s.periods as u64;
    if !(sigma.is_finite() && sigma > 0.0) {
        return Some(fixed);
    }
    let settle =
        (STEADY_DECAY_FRACTION * (1.0 / s.steady_tolerance).ln() / sigma * f_hz).ceil() + 2.0;
    let record = 1.0_f64.min(s.periods as f64) + 1.0;
    Some(((settle + record) as u64).min(fixed))
}

/// The fraction of `ln(1/tol)/σ` the steady-state rule's transients take to decay, measured
/// (on the book studies' semi-active variants the rule stopped at 0.6–0.85 of it).
const STEADY_DECAY_FRACTION: f64 = 0.75;

/// The slowest decay rate `min −Re λ` of the linear model at damping `c` (of a half car,
/// both dampers at `c`), 1/s.
fn slowest_decay(model: &Model, c: f64) -> f64 {
    let slowest = |re: &mut dyn Iterator<Item = f64>| re.map(|r| -r).fold(f64::INFINITY, f64::min);
    match &model.half {
        Some(h) => slowest(
            &mut h
                .plant
                .linear([c, c])
                .a
                .complex_eigenvalues()
                .iter()
                .map(|l| l.re),
        ),
        None => slowest(
            &mut LinearModel::new(&model.plant, c)
                .a
                .complex_eigenvalues()
                .iter()
                .map(|l| l.re),
        ),
    }
}

/// [`alg1_point`] and the integration steps it took (what [`cost_steps`] estimates; the
/// exact stepping of a passive linear variant counts none).
pub fn alg1_point_counted(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<(FrPoint, u64), SimError> {
    let before = steps_taken();
    let p = alg1_point(model, settings, f_hz, cancel)?;
    Ok((p, steps_taken() - before))
}

/// Algorithm 1 at one frequency.
pub fn alg1_point(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    let point = match (&model.half, &model.damper) {
        (Some(half), _) => super::half::alg1_fr_point(half, settings, f_hz, cancel),
        (None, DamperModel::Passive { c }) if model.is_lti() => {
            Ok(exact_point(model, *c, settings, f_hz))
        }
        _ => integrated_point(model, settings, f_hz, cancel),
    };
    point
        .and_then(|p| finite_point(model, p))
        .map_err(|e| e.during(&format!("Algorithm 1 at {f_hz:.3} Hz")))
}

/// Algorithm 1 at `f_hz` with, of a half car, its other corner and its pitch
/// ([`HalfFr`](super::HalfFr)).
pub fn alg1_half_point(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<(FrPoint, Option<super::HalfFr>), SimError> {
    let Some(half) = &model.half else {
        return alg1_point(model, settings, f_hz, cancel).map(|p| (p, None));
    };
    let during = |e: SimError| e.during(&format!("Algorithm 1 at {f_hz:.3} Hz"));
    let (point, extra) =
        super::half::alg1_fr_points(half, settings, f_hz, cancel).map_err(during)?;
    let point = finite_point(model, point).map_err(during)?;
    let other = finite_point(model, extra.other).map_err(|e| {
        e.during(&format!(
            "Algorithm 1 at {f_hz:.3} Hz, of the {} corner",
            ["front", "rear"][extra.corner.min(1)]
        ))
    })?;
    if !extra.pitch[..2].iter().all(|g| g.is_finite()) {
        return Err(during(SimError::NotFinite {
            variant: model.name.clone(),
            what: "gain of the pitch acceleration".into(),
            during: String::new(),
        }));
    }
    Ok((point, Some(super::HalfFr { other, ..extra })))
}

/// Every gain of a point must be a finite number (a zero road variance, an overflow).
fn finite_point(model: &Model, p: FrPoint) -> Result<FrPoint, SimError> {
    let gains = p.variance_gain.iter().chain(&p.first_harmonic);
    if let Some(i) = gains.clone().position(|g| !g.is_finite()) {
        let estimator = if i < 4 { "variance" } else { "first-harmonic" };
        return Err(SimError::NotFinite {
            variant: model.name.clone(),
            what: format!("{estimator} gain of {}", FR_OUTPUTS[i % 4].label()),
            during: String::new(),
        });
    }
    Ok(p)
}

fn integrated_point(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { integrated_point_avx2(model, settings, f_hz, cancel) };
    }
    integrated_point_body(model, settings, f_hz, cancel)
}

/// The same loop compiled for AVX2, so the 4-row updates of the step use 256-bit vectors.
/// Rust never contracts `a * b + c` into a fused multiply-add, so the results are
/// bit-identical to the baseline build's.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn integrated_point_avx2(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    integrated_point_body(model, settings, f_hz, cancel)
}

#[inline(always)]
fn integrated_point_body(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    let s = &settings.sine_sweep;
    let n = steps_per_period(settings.dt_s, f_hz);
    let h = 1.0 / (f_hz * n as f64);
    let mut sim = Simulator::new(model, h);
    let mut road = SineRoad::new(s.amplitude_m, n);
    if s.steady_tolerance > 0.0 {
        return steady_point(&mut sim, &mut road, s, n, f_hz, cancel);
    }
    for _ in 0..settle_periods(s, f_hz) * n {
        let (z0, zm, z1) = road.advance();
        sim.step(z0, zm, z1);
        sim.check(cancel)?;
    }
    let mut w = Window::new();
    for _ in 0..s.periods as u64 * n {
        let (z0, zm, z1) = road.advance();
        sim.step(z0, zm, z1);
        let p = sim.sample(z1);
        let (sn, cs) = road.phase();
        w.push(z1, [p.z, p.z_ddot, p.zdeft(), p.zdef()], sn, cs);
        sim.check(cancel)?;
    }
    sim.check_now(cancel)?;
    count_steps(sim.steps());
    Ok(w.point(f_hz))
}

/// Algorithm 1 with the steady-state rule (`steady_tolerance > 0`): the settling ends at
/// the first period start where the response is steady ([`Steady`]), never later than the
/// fixed rule's; the recording then goes period by period and, once a recorded period is
/// steady too, the periods still to record are that period again (their sums added), so
/// the window is still `P` periods.
#[inline(always)]
fn steady_point(
    sim: &mut Simulator,
    road: &mut SineRoad,
    s: &SineSweep,
    n: u64,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    let mut steady = Steady::new(s.steady_tolerance, sim.motion_state());
    for _ in 0..settle_periods(s, f_hz) {
        for _ in 0..n {
            let (z0, zm, z1) = road.advance();
            sim.step(z0, zm, z1);
            steady.observe(&sim.motion_state());
            sim.check(cancel)?;
        }
        if steady.period_end(sim.motion_state()) {
            break;
        }
    }
    let mut total = Window::new();
    for done in 1..=s.periods as u64 {
        let mut w = Window::new();
        for _ in 0..n {
            let (z0, zm, z1) = road.advance();
            sim.step(z0, zm, z1);
            let p = sim.sample(z1);
            let (sn, cs) = road.phase();
            w.push(z1, [p.z, p.z_ddot, p.zdeft(), p.zdef()], sn, cs);
            steady.observe(&sim.motion_state());
            sim.check(cancel)?;
        }
        total.add_times(&w, 1.0);
        if steady.period_end(sim.motion_state()) {
            total.add_times(&w, (s.periods as u64 - done) as f64);
            break;
        }
    }
    sim.check_now(cancel)?;
    count_steps(sim.steps());
    Ok(total.point(f_hz))
}

type Mat6 = SMatrix<f64, 6, 6>;

fn exact_point(model: &Model, c: f64, settings: &Settings, f_hz: f64) -> FrPoint {
    let s = &settings.sine_sweep;
    let lin = LinearModel::new(&model.plant, c);
    let w = TAU * f_hz;
    let amp = s.amplitude_m;
    // Augmented state [z, ż, zt, żt, sin ωt, cos ωt], zr = A·sin ωt.
    let mut a = Mat6::zeros();
    a.fixed_view_mut::<4, 4>(0, 0).copy_from(&lin.a);
    for i in 0..4 {
        a[(i, 4)] = lin.b[i] * amp;
    }
    a[(4, 5)] = w;
    a[(5, 4)] = -w;
    let h = 1.0 / (f_hz * EXACT_STEPS_PER_PERIOD as f64);
    let step = (a * h).exp();
    let mut period = step;
    let mut k = 1;
    while k < EXACT_STEPS_PER_PERIOD {
        period = period * period;
        k *= 2;
    }
    let mut x = SVector::<f64, 6>::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    x = matrix_power(period, settle_periods(s, f_hz)) * x;
    let mut win = Window::new();
    for _ in 0..s.periods as u64 * EXACT_STEPS_PER_PERIOD {
        x = step * x;
        let zr = amp * x[4];
        let xs = x.fixed_rows::<4>(0);
        let y = lin.c * xs + lin.d * zr;
        win.push(zr, [y[0], y[1], y[2], y[3]], x[4], x[5]);
    }
    win.point(f_hz)
}

fn matrix_power(mut m: Mat6, mut n: u64) -> Mat6 {
    let mut r = Mat6::identity();
    while n > 0 {
        if n & 1 == 1 {
            r *= m;
        }
        m = m * m;
        n >>= 1;
    }
    r
}
