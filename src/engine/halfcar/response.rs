//! Half-car responses: Algorithm 1 (a sine on the front road, the rear wheel on the same
//! road `(a+b)/v` later) and the RMS of every output over a window of a time test.

use std::f64::consts::TAU;
use std::sync::atomic::AtomicBool;

use nalgebra::Complex;

use super::HalfOutput;
use super::sim::{HalfModel, HalfSample, HalfSimulator, Track, drive};
use crate::analysis::alg1::{settle_periods, steps_per_period};
use crate::project::SineSweep;
use crate::sim::SimError;

/// The value of `out` in a sample (tire load as its change from the static load).
pub fn value(s: &HalfSample, model: &HalfModel, out: HalfOutput) -> f64 {
    match out {
        HalfOutput::Heave => s.z,
        HalfOutput::HeaveAcc => s.z_ddot,
        HalfOutput::PitchAcc => s.theta_ddot,
        HalfOutput::SeatAcc => s.seat_ddot,
        HalfOutput::Deflection(i) => s.zdef[i],
        HalfOutput::TireDeflection(i) => s.zdeft[i],
        HalfOutput::TireLoad(i) => s.load[i] - model.plant.corners[i].static_load,
    }
}

/// Algorithm 1 of a half car at one frequency: the gain `|Y|/|Zr,f|` and phase of every
/// output of [`HalfOutput::ALL`] from the excitation-frequency bin of exactly `P` periods
/// after the settling ones, the step shrunk to divide the period.
///
/// The front road is `A·sin(ωt)` from rest, the rear the same `τ = (a+b)/v` later (flat
/// before), both read off one rotating phasor `e^(jωt)` re-anchored on its exact phase every
/// few hundred steps; the same phasor gives the DFT kernel. Nothing is sampled while the
/// response settles.
pub fn alg1_point(
    model: &HalfModel,
    sweep: &SineSweep,
    dt: f64,
    speed_m_s: f64,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<Vec<Complex<f64>>, SimError> {
    let n = steps_per_period(dt, f_hz);
    let h = 1.0 / (f_hz * n as f64);
    let settle = settle_periods(sweep, f_hz) * n;
    let total = settle + sweep.periods as u64 * n;
    let amp = sweep.amplitude_m;
    let w = TAU * f_hz;
    let tau = model.plant.delay_s(speed_m_s);
    let behind = Complex::from_polar(1.0, -w * tau);
    let half = Complex::from_polar(1.0, 0.5 * w * h);
    // e^(jωt) at a step's start; its value at step k is re-anchored on the exact phase.
    let anchor = |k: u64| Complex::from_polar(1.0, TAU * (k % n) as f64 / n as f64);
    let heights = |p: Complex<f64>, t: f64| {
        let front = if t > 0.0 { amp * p.im } else { 0.0 };
        let rear = if t > tau { amp * (p * behind).im } else { 0.0 };
        (front, rear)
    };
    let outs = HalfOutput::ALL;
    let mut bins = vec![Complex::new(0.0, 0.0); outs.len()];
    let mut road = Complex::new(0.0, 0.0);
    let mut sim = HalfSimulator::new(model, h);
    let mut p = Complex::new(1.0, 0.0);
    for k in 0..total {
        let t = k as f64 * h;
        let pm = p * half;
        let p1 = if (k + 1).is_multiple_of(256) {
            anchor(k + 1)
        } else {
            pm * half
        };
        let (f0, r0) = heights(p, t);
        let (fm, rm) = heights(pm, t + 0.5 * h);
        let (f1, r1) = heights(p1, t + h);
        sim.step([f0, fm, f1], [r0, rm, r1]);
        sim.check(cancel)
            .map_err(|e| e.during(&format!("Algorithm 1 at {f_hz:.3} Hz")))?;
        if k + 1 > settle {
            let s = sim.sample([f1, r1]);
            let e = p1.conj();
            road += e * f1;
            for (b, &o) in bins.iter_mut().zip(&outs) {
                *b += e * value(&s, model, o);
            }
        }
        p = p1;
    }
    Ok(bins.into_iter().map(|b| b / road).collect())
}

/// RMS of every output of [`HalfOutput::ALL`] over the samples with `t ≥ skip_s`, of a
/// drive over `track`.
pub fn rms(
    model: &HalfModel,
    track: &Track,
    speed_m_s: f64,
    dt: f64,
    steps: u64,
    skip_s: f64,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, SimError> {
    let outs = HalfOutput::ALL;
    let mut sum = vec![0.0; outs.len()];
    let mut sumsq = vec![0.0; outs.len()];
    let mut n = 0.0;
    drive(model, track, speed_m_s, dt, steps, cancel, |s| {
        if s.t >= skip_s {
            n += 1.0;
            for (j, &o) in outs.iter().enumerate() {
                let v = value(s, model, o);
                sum[j] += v;
                sumsq[j] += v * v;
            }
        }
    })?;
    Ok((0..outs.len())
        .map(|j| (sumsq[j] / n - (sum[j] / n).powi(2)).max(0.0).sqrt())
        .collect())
}
