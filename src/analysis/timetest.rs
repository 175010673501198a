//! Time tests (chapter §4.3): the bump and the broad-band random road. The random-road
//! run also yields Algorithm 2 (Welch) and the energies of the time indexes `Jc`, `Jrh`.

use std::sync::atomic::AtomicBool;

use super::welch::StreamingWelch;
use super::{Alg2Curve, Signal};
use crate::project::Settings;
use crate::road::{NoiseRoad, bump_height};
use crate::sim::{Model, Sample, SimError, Simulator};

/// Highest rate of the recorded (plotted and exported) time series, Hz.
pub const OUTPUT_RATE_HZ: f64 = 1000.0;

/// Signals with peak and RMS figures in a `TimeSummary`, in its array order.
pub const SUMMARY_SIGNALS: [Signal; 5] = [
    Signal::Z,
    Signal::Zdd,
    Signal::Zdeft,
    Signal::Zdef,
    Signal::Force,
];

/// A time response decimated to at most `OUTPUT_RATE_HZ`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSeries {
    pub t_s: Vec<f64>,
    /// One vector per `Signal::ALL` entry.
    pub signals: [Vec<f64>; 9],
}

impl TimeSeries {
    pub fn get(&self, s: Signal) -> &[f64] {
        &self.signals[s.index()]
    }

    fn push_values(&mut self, t: f64, values: [f64; 9]) {
        self.t_s.push(t);
        for (v, s) in values.into_iter().zip(self.signals.iter_mut()) {
            s.push(v);
        }
    }
}

/// Receives the output-rate samples of a time test as they are produced (a CSV writer, for
/// example), so a long record need not be kept in memory.
pub trait SampleSink {
    fn push(&mut self, p: &Sample) -> Result<(), String>;
    /// The run is over: flush what is buffered.
    fn finish(&mut self) -> Result<(), String> {
        Ok(())
    }
}

/// The most output-rate samples a test keeps in memory (for plots); a longer record is kept
/// at a proportionally lower rate, so memory does not grow with the duration.
pub const MAX_KEPT_SAMPLES: u64 = 100_000;

/// Where a test's output-rate samples go: into the returned series (thinned to
/// `MAX_KEPT_SAMPLES`) when `keep`, and to `sink` when given.
pub struct Recording<'a> {
    pub keep: bool,
    pub sink: Option<&'a mut dyn SampleSink>,
}

impl Default for Recording<'_> {
    fn default() -> Self {
        Recording {
            keep: true,
            sink: None,
        }
    }
}

/// Routes the samples of one run: every `dec`-th step is an output sample; every
/// `keep_every`-th output sample is kept.
struct Recorder<'a> {
    variant: String,
    dec: u64,
    /// Steps before the next output sample.
    until_output: u64,
    keep_every: u64,
    outputs: u64,
    series: TimeSeries,
    sink: Option<&'a mut dyn SampleSink>,
}

impl<'a> Recorder<'a> {
    fn new(
        variant: &str,
        dt: f64,
        steps: u64,
        rec: Recording<'a>,
    ) -> Result<Recorder<'a>, SimError> {
        let dec = decimation(dt);
        let outputs = steps / dec + 1;
        let keep_every = if rec.keep {
            outputs.div_ceil(MAX_KEPT_SAMPLES).max(1)
        } else {
            0
        };
        let mut series = TimeSeries::default();
        if let Some(kept) = outputs.checked_div(keep_every) {
            let n = (kept + 1) as usize;
            let fail = |_| {
                SimError::Output(format!(
                    "cannot reserve memory for {n} samples of variant '{variant}'"
                ))
            };
            series.t_s.try_reserve_exact(n).map_err(fail)?;
            for v in &mut series.signals {
                v.try_reserve_exact(n).map_err(fail)?;
            }
        }
        Ok(Recorder {
            variant: variant.to_string(),
            dec,
            until_output: 0,
            keep_every,
            outputs: 0,
            series,
            sink: rec.sink,
        })
    }

    /// Offer the sample after each step, and first the initial state (every `dec`-th one
    /// is an output sample; a countdown, not a division per step).
    #[inline(always)]
    fn offer(&mut self, p: &Sample) -> Result<(), SimError> {
        if self.until_output > 0 {
            self.until_output -= 1;
            return Ok(());
        }
        self.until_output = self.dec - 1;
        let values = p.values();
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NotFinite {
                variant: self.variant.clone(),
                what: format!("{} at t = {:.4} s", Signal::ALL[i].label(), p.t),
                during: String::new(),
            });
        }
        if let Some(sink) = self.sink.as_deref_mut() {
            sink.push(p).map_err(SimError::Output)?;
        }
        if self.keep_every > 0 && self.outputs.is_multiple_of(self.keep_every) {
            self.series.push_values(p.t, values);
        }
        self.outputs += 1;
        Ok(())
    }

    /// The kept series, once the sink has flushed.
    fn finish(mut self) -> Result<TimeSeries, SimError> {
        if let Some(sink) = self.sink.as_deref_mut() {
            sink.finish().map_err(SimError::Output)?;
        }
        Ok(self.series)
    }
}

/// Summary figures of a time test. Peak and RMS figures are over the evaluated window (the
/// random road's first `skip_s` is a transient); the road-holding and stroke figures are
/// over the whole run, since the tire must never leave the road.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSummary {
    /// Largest absolute value of each `SUMMARY_SIGNALS` entry.
    pub peak: [f64; 5],
    /// RMS of each `SUMMARY_SIGNALS` entry.
    pub rms: [f64; 5],
    /// Length of the window of `peak` and `rms`, s.
    pub window_s: f64,
    /// Smallest tire normal load, N.
    pub min_fn_n: f64,
    /// Time with `Fn <= 0`, s.
    pub lift_off_s: f64,
    /// Time outside the free stroke (on an end-stop), s.
    pub end_stop_s: f64,
    /// Extremes of the suspension deflection, m.
    pub zdef_min_m: f64,
    pub zdef_max_m: f64,
    /// Length of the run the road-holding and stroke figures cover, s.
    pub run_s: f64,
}

impl TimeSummary {
    /// These peak/RMS figures with the road-holding and stroke figures of `whole`.
    fn with_safety_of(self, whole: &TimeSummary) -> TimeSummary {
        TimeSummary {
            min_fn_n: whole.min_fn_n,
            lift_off_s: whole.lift_off_s,
            end_stop_s: whole.end_stop_s,
            zdef_min_m: whole.zdef_min_m,
            zdef_max_m: whole.zdef_max_m,
            run_s: whole.run_s,
            ..self
        }
    }

    /// Fraction of the run with the tire off the road.
    pub fn lift_off_fraction(&self) -> f64 {
        if self.run_s > 0.0 {
            self.lift_off_s / self.run_s
        } else {
            0.0
        }
    }

    pub fn peak_of(&self, s: Signal) -> Option<f64> {
        SUMMARY_SIGNALS
            .iter()
            .position(|&x| x == s)
            .map(|i| self.peak[i])
    }

    pub fn rms_of(&self, s: Signal) -> Option<f64> {
        SUMMARY_SIGNALS
            .iter()
            .position(|&x| x == s)
            .map(|i| self.rms[i])
    }
}

struct SummaryAcc {
    peak: [f64; 5],
    sumsq: [f64; 5],
    n: u64,
    min_fn: f64,
    lift_off: u64,
    end_stop: u64,
    zdef_min: f64,
    zdef_max: f64,
    stroke: (f64, f64),
}

impl SummaryAcc {
    fn new(model: &Model) -> SummaryAcc {
        SummaryAcc {
            peak: [0.0; 5],
            sumsq: [0.0; 5],
            n: 0,
            min_fn: f64::INFINITY,
            lift_off: 0,
            end_stop: 0,
            zdef_min: f64::INFINITY,
            zdef_max: f64::NEG_INFINITY,
            stroke: (model.plant.stroke_min, model.plant.stroke_max),
        }
    }

    #[inline(always)]
    fn push(&mut self, p: &Sample) {
        let zdef = p.zdef();
        let v = [p.z, p.z_ddot, p.zdeft(), zdef, p.force];
        for (i, vi) in v.into_iter().enumerate() {
            self.peak[i] = self.peak[i].max(vi.abs());
            self.sumsq[i] += vi * vi;
        }
        self.n += 1;
        self.min_fn = self.min_fn.min(p.normal_load);
        if p.normal_load <= 0.0 {
            self.lift_off += 1;
        }
        if zdef < self.stroke.0 || zdef > self.stroke.1 {
            self.end_stop += 1;
        }
        self.zdef_min = self.zdef_min.min(zdef);
        self.zdef_max = self.zdef_max.max(zdef);
    }

    fn finish(&self, dt: f64) -> TimeSummary {
        let n = self.n.max(1) as f64;
        TimeSummary {
            peak: self.peak,
            rms: self.sumsq.map(|s| (s / n).sqrt()),
            min_fn_n: self.min_fn,
            lift_off_s: self.lift_off as f64 * dt,
            end_stop_s: self.end_stop as f64 * dt,
            zdef_min_m: self.zdef_min,
            zdef_max_m: self.zdef_max,
            window_s: self.n as f64 * dt,
            run_s: self.n as f64 * dt,
        }
    }
}

/// A time test's recorded series and summary.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeTest {
    pub series: TimeSeries,
    pub summary: TimeSummary,
}

/// The random-road test: time test, Algorithm 2 and the time-index energies.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseOutcome {
    pub test: TimeTest,
    pub alg2: Alg2Curve,
    /// `∫ z̈² dt` over the window after the skipped transient.
    pub energy_zdd: f64,
    /// `∫ zdeft² dt` over the same window.
    pub energy_zdeft: f64,
}

/// Record every `decimation(dt)`-th sample.
pub fn decimation(dt: f64) -> u64 {
    ((1.0 / (OUTPUT_RATE_HZ * dt)) - 1e-9).ceil().max(1.0) as u64
}

/// The bump test: the raised-cosine bump from rest, summary over the whole duration.
pub fn bump_test(
    model: &Model,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<TimeTest, SimError> {
    bump_run(model, settings, rec, cancel).map_err(|e| e.during("the bump test"))
}

fn bump_run(
    model: &Model,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<TimeTest, SimError> {
    let dt = settings.dt_s;
    let b = &settings.bump;
    let steps = (b.duration_s / dt).round() as u64;
    let mut sim = Simulator::new(model, dt);
    let mut out = Recorder::new(&model.name, dt, steps, rec)?;
    let mut acc = SummaryAcc::new(model);
    out.offer(&sim.sample(0.0))?;
    for k in 0..steps {
        let t = k as f64 * dt;
        let z1 = bump_height(b, t + dt);
        sim.step(bump_height(b, t), bump_height(b, t + 0.5 * dt), z1);
        let p = sim.sample(z1);
        acc.push(&p);
        out.offer(&p)?;
        sim.check(cancel)?;
    }
    sim.check_now(cancel)?;
    Ok(TimeTest {
        series: out.finish()?,
        summary: acc.finish(dt),
    })
}

/// The broad-band random-road test on `road` (which must have been generated with
/// `settings`): summary and energies over the window after `skip_s`, Algorithm 2 on the
/// same window.
pub fn noise_test(
    model: &Model,
    road: &NoiseRoad,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    noise_run(model, road, settings, rec, cancel).map_err(|e| e.during("the random-road test"))
}

fn noise_run(
    model: &Model,
    road: &NoiseRoad,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    let dt = road.dt;
    let n = &settings.noise;
    let steps = road.steps() as u64;
    let skip = ((n.skip_s / dt).round() as u64).min(steps);
    let (len, bins) = welch_size(dt, settings);
    // [zr, z, z̈, zt]; the spectra of zdeft = zt - zr and zdef = z - zt follow from theirs.
    let mut welch = StreamingWelch::<4>::with_differences(len, bins, &[(3, 0), (1, 3)]);
    let mut sim = Simulator::new(model, dt);
    let mut out = Recorder::new(&model.name, dt, steps, rec)?;
    let mut window = SummaryAcc::new(model);
    let mut whole = SummaryAcc::new(model);
    let (mut e_zdd, mut e_zdeft) = (0.0, 0.0);
    let mut r = road.samples();
    let mut z0 = r.next().unwrap_or(0.0);
    out.offer(&sim.sample(z0))?;
    for k in 0..steps as usize {
        let z1 = r.next().unwrap_or(z0);
        sim.step(z0, 0.5 * (z0 + z1), z1);
        let p = sim.sample(z1);
        whole.push(&p);
        if (k as u64) >= skip {
            window.push(&p);
            e_zdd += p.z_ddot * p.z_ddot;
            e_zdeft += p.zdeft() * p.zdeft();
            welch.push([z1, p.z, p.z_ddot, p.zt]);
        }
        out.offer(&p)?;
        sim.check(cancel)?;
        z0 = z1;
    }
    sim.check_now(cancel)?;
    let alg2 = welch_gains(welch, dt);
    Ok(NoiseOutcome {
        test: TimeTest {
            series: out.finish()?,
            summary: window.finish(dt).with_safety_of(&whole.finish(dt)),
        },
        alg2,
        energy_zdd: e_zdd * dt,
        energy_zdeft: e_zdeft * dt,
    })
}

/// Welch segment length and number of bins up to `f_max_hz`.
fn welch_size(dt: f64, settings: &Settings) -> (usize, usize) {
    let n = &settings.noise;
    let len = ((1.0 / (n.welch_resolution_hz * dt)).round() as usize).max(8);
    let df = 1.0 / (len as f64 * dt);
    (len, ((n.f_max_hz / df) + 1e-9).floor() as usize + 1)
}

/// Algorithm 2 from the spectra of `[zr, z, z̈, zt]` and of `zdeft`, `zdef`: ratio to the
/// road on every bin but DC.
fn welch_gains(welch: StreamingWelch<4>, dt: f64) -> Alg2Curve {
    let df = 1.0 / (welch.segment_len() as f64 * dt);
    let ([road, z, zdd, _], diffs) = welch.finish_with_differences();
    let outputs = [&z, &zdd, &diffs[0], &diffs[1]];
    let mut out = Alg2Curve::default();
    for (k, &r) in road.iter().enumerate().skip(1) {
        if r <= 0.0 {
            continue;
        }
        out.f_hz.push(k as f64 * df);
        for (gain, power) in out.gain.iter_mut().zip(outputs) {
            gain.push(power[k] / r);
        }
    }
    out
}
