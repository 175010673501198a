//! Time tests (chapter §4.3): the bump and the broad-band random road. The random-road
//! run also yields Algorithm 2 (Welch) and the energies of the time indexes `Jc`, `Jrh`.

use crate::model::Plant;
use std::sync::atomic::AtomicBool;

use super::weighting::{ComfortFigures, ComfortMeter, Weighting, WeightingFilter};
use super::welch::StreamingWelch;
use super::{Alg2Curve, Signal};
use crate::project::{ComfortWeighting, Settings};
use crate::road::{BroadbandRoad, bump_height};
use crate::sim::{Model, Sample, SimError, Simulator, Stepper};

/// Highest rate of the recorded (plotted and exported) time series, Hz.
pub(crate) const OUTPUT_RATE_HZ: f64 = 1000.0;

/// Signals with peak and RMS figures in a `TimeSummary`, in its array order.
pub const SUMMARY_SIGNALS: [Signal; 5] = [
    Signal::Z,
    Signal::Zdd,
    Signal::Zdeft,
    Signal::Zdef,
    Signal::Force,
];

/// A time response decimated to at most `OUTPUT_RATE_HZ`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeSeries {
    pub t_s: Vec<f64>,
    /// One vector per `Signal::ALL` entry.
    pub signals: [Vec<f64>; 9],
    /// A half car's pitch acceleration `θ̈`, rad/s², at the same times (empty for a
    /// quarter car).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pitch: Vec<f64>,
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
pub(crate) const MAX_KEPT_SAMPLES: u64 = 100_000;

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
    /// Keep the pitch acceleration too (a half car).
    pitch: bool,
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
            pitch: false,
        })
    }

    /// Also keep a half car's pitch acceleration.
    fn with_pitch(mut self, on: bool) -> Self {
        self.pitch = on;
        self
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
            if self.pitch {
                self.series.pitch.push(p.rotation);
            }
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// ISO 2631-1 figures of the weighted chassis acceleration over the window (the
    /// chassis stands in for the seat).
    pub comfort: ComfortFigures,
    /// RMS of the dynamic tire load `Fn − Fstatic` over the window, relative to the static
    /// load `(M+m)·g`.
    pub tire_load_rms_ratio: f64,
    /// Time of the window with the tire load at or below `settings.ride.low_load_fraction`
    /// of the static load, s (at 0: the time off the road).
    pub low_load_s: f64,
    /// A half car's pitch acceleration over the window; `None` for a quarter car.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<PitchFigures>,
}

/// A half car's pitch acceleration over a time test's window.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PitchFigures {
    /// RMS of `θ̈`, rad/s².
    pub rms_rad_s2: f64,
    /// RMS of the ISO 2631-1 We-weighted `θ̈` (the rotational weighting), rad/s².
    pub a_w_rad_s2: f64,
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

    /// Fraction of the window with the tire load below the low-load threshold.
    pub fn low_load_fraction(&self) -> f64 {
        if self.window_s > 0.0 {
            self.low_load_s / self.window_s
        } else {
            0.0
        }
    }

    /// Every figure of the summary (for the finite-number check of written results).
    pub fn figures(&self) -> impl Iterator<Item = f64> + '_ {
        let c = &self.comfort;
        self.peak.iter().chain(&self.rms).copied().chain([
            self.min_fn_n,
            self.lift_off_s,
            self.end_stop_s,
            self.zdef_min_m,
            self.zdef_max_m,
            c.a_w,
            c.crest,
            c.mtvv,
            c.vdv,
            self.tire_load_rms_ratio,
            self.low_load_s,
        ])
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
    static_load: f64,
    low_load_below: f64,
    load_sumsq: f64,
    low_load: u64,
    /// The comfort figures (only for the accumulator of the evaluated window).
    meter: Option<ComfortMeter>,
    /// A half car's pitch: its We filter and the sums of `θ̈²` and `(We·θ̈)²` (only with
    /// the comfort figures).
    pitch: Option<(WeightingFilter, f64, f64)>,
}

/// The ISO 2631-1 weighting the settings ask for.
pub(crate) fn weighting_of(settings: &Settings) -> Weighting {
    match settings.ride.weighting {
        ComfortWeighting::Wk => Weighting::Wk,
        ComfortWeighting::Wd => Weighting::Wd,
    }
}

impl SummaryAcc {
    /// An accumulator of the figures of a window; `comfort` adds the ISO 2631-1 figures.
    fn new(plant: &Plant, half: bool, settings: &Settings, comfort: bool) -> SummaryAcc {
        let static_load = plant.static_load;
        SummaryAcc {
            static_load,
            low_load_below: settings.ride.low_load_fraction * static_load,
            load_sumsq: 0.0,
            low_load: 0,
            meter: comfort.then(|| ComfortMeter::new(settings.dt_s)),
            pitch: (comfort && half)
                .then(|| (WeightingFilter::new(Weighting::We, settings.dt_s), 0.0, 0.0)),
            peak: [0.0; 5],
            sumsq: [0.0; 5],
            n: 0,
            min_fn: f64::INFINITY,
            lift_off: 0,
            end_stop: 0,
            zdef_min: f64::INFINITY,
            zdef_max: f64::NEG_INFINITY,
            stroke: (plant.stroke_min, plant.stroke_max),
        }
    }

    /// The sample after a step and the weighted chassis acceleration at it.
    #[inline(always)]
    fn push(&mut self, p: &Sample, weighted_zdd: f64) {
        if let Some(m) = &mut self.meter {
            m.push(weighted_zdd);
        }
        if let Some((we, sq, wsq)) = &mut self.pitch {
            let w = we.process(p.rotation);
            *sq += p.rotation * p.rotation;
            *wsq += w * w;
        }
        let load = p.normal_load - self.static_load;
        self.load_sumsq += load * load;
        // At or below: with a threshold of 0 this is the lift-off time (the load of a tire
        // that may leave the road stops at 0).
        if p.normal_load <= self.low_load_below {
            self.low_load += 1;
        }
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
            comfort: self.meter.as_ref().map_or(
                ComfortFigures {
                    a_w: 0.0,
                    crest: 0.0,
                    mtvv: 0.0,
                    vdv: 0.0,
                    duration_s: 0.0,
                },
                ComfortMeter::finish,
            ),
            tire_load_rms_ratio: (self.load_sumsq / n).sqrt() / self.static_load,
            low_load_s: self.low_load as f64 * dt,
            pitch: self.pitch.as_ref().map(|(_, sq, wsq)| PitchFigures {
                rms_rad_s2: (sq / n).sqrt(),
                a_w_rad_s2: (wsq / n).sqrt(),
            }),
        }
    }
}

/// A time test's recorded series and summary.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeTest {
    pub series: TimeSeries,
    pub summary: TimeSummary,
    /// A half car's other corner, from the same simulation, as if it were reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other: Option<Box<TimeTest>>,
    /// Of a half car, which corner the series and summary are of (`halfcar::FRONT` or
    /// `REAR`): the result says it, since a shown result may be of inputs that reported
    /// the other corner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner: Option<usize>,
}

/// A broad-band road test (the random road or an ISO 8608 profile): time test,
/// Algorithm 2, the response spectra and the time-index energies.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NoiseOutcome {
    pub test: TimeTest,
    pub alg2: Alg2Curve,
    pub psd: ResponsePsd,
    /// `∫ z̈² dt` over the window after the skipped transient.
    pub energy_zdd: f64,
    /// `∫ (W·z̈)² dt` over the same window (the ISO 2631-1 weighted acceleration).
    pub energy_wzdd: f64,
    /// `∫ zdeft² dt` over the same window.
    pub energy_zdeft: f64,
    /// A half car's other corner, from the same simulation, as if it were reported (its
    /// own time test, Algorithm 2 to the road under its wheel, spectra and energies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other: Option<Box<NoiseOutcome>>,
}

/// The responses whose spectra a broad-band test reports, in the order of
/// [`ResponsePsd::psd`]: `(csv name, label, unit of the signal)`.
pub const PSD_SIGNALS: [(&str, &str, &str); 4] = [
    ("zdd", "chassis acceleration z̈", "m/s²"),
    ("wzdd", "weighted acceleration W·z̈", "m/s²"),
    ("zdeft", "tire deflection zdeft", "m"),
    ("zdef", "suspension deflection zdef", "m"),
];

/// One-sided Welch power spectral densities (Hann, 50 % overlap) of the responses over the
/// evaluated window, on the bins above DC up to the reported highest frequency.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResponsePsd {
    pub f_hz: Vec<f64>,
    /// Per [`PSD_SIGNALS`] entry, unit² per Hz.
    pub psd: [Vec<f64>; 4],
    /// The road height's, m²/Hz.
    pub road: Vec<f64>,
}

impl ResponsePsd {
    /// Bin width, Hz.
    pub fn df(&self) -> f64 {
        self.f_hz.first().copied().unwrap_or(0.0)
    }

    /// RMS of signal `i` over the reported bins, `(Σ G·Δf)^½`.
    pub fn band_rms(&self, i: usize) -> f64 {
        (self.psd[i].iter().sum::<f64>() * self.df()).sqrt()
    }
}

/// Record every `decimation(dt)`-th sample.
pub(crate) fn decimation(dt: f64) -> u64 {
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
    match &model.half {
        Some(half) => bump_steps(
            super::half::HalfStepper::new(half, dt, settings.speed_m_s),
            model,
            settings,
            rec,
            cancel,
        ),
        None => bump_steps(Simulator::new(model, dt), model, settings, rec, cancel),
    }
}

fn bump_steps<S: Stepper>(
    mut sim: S,
    model: &Model,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<TimeTest, SimError> {
    let dt = settings.dt_s;
    let b = &settings.bump;
    let steps = (b.duration_s / dt).round() as u64;
    let keep = rec.keep;
    let reported = model.half.as_ref().map(|h| h.plant.corner);
    let mut main = BumpCorner::new(
        &model.name,
        &model.plant,
        reported,
        dt,
        steps,
        rec,
        settings,
    )?;
    let mut other = match sim.other_plant() {
        Some(plant) => Some(BumpCorner::new(
            &format!("{} (other corner)", model.name),
            plant,
            reported.map(|i| 1 - i),
            dt,
            steps,
            Recording { keep, sink: None },
            settings,
        )?),
        None => None,
    };
    let (p, q) = sim.samples(0.0);
    main.out.offer(&p)?;
    if let (Some(o), Some(q)) = (&mut other, q) {
        o.out.offer(&q)?;
    }
    for k in 0..steps {
        let t = k as f64 * dt;
        let z1 = bump_height(b, t + dt);
        sim.step(bump_height(b, t), bump_height(b, t + 0.5 * dt), z1);
        let (p, q) = sim.samples(z1);
        main.push(&p)?;
        if let (Some(o), Some(q)) = (&mut other, q) {
            o.push(&q)?;
        }
        sim.check(cancel)?;
    }
    sim.check_now(cancel)?;
    let mut test = main.finish(dt)?;
    test.other = other.map(|o| o.finish(dt)).transpose()?.map(Box::new);
    Ok(test)
}

/// What the bump test accumulates of one corner.
struct BumpCorner<'a> {
    out: Recorder<'a>,
    acc: SummaryAcc,
    weight: WeightingFilter,
    /// A half car's corner.
    corner: Option<usize>,
}

impl<'a> BumpCorner<'a> {
    fn new(
        name: &str,
        plant: &Plant,
        corner: Option<usize>,
        dt: f64,
        steps: u64,
        rec: Recording<'a>,
        settings: &Settings,
    ) -> Result<BumpCorner<'a>, SimError> {
        let half = corner.is_some();
        Ok(BumpCorner {
            out: Recorder::new(name, dt, steps, rec)?.with_pitch(half),
            acc: SummaryAcc::new(plant, half, settings, true),
            weight: WeightingFilter::new(weighting_of(settings), dt),
            corner,
        })
    }

    #[inline(always)]
    fn push(&mut self, p: &Sample) -> Result<(), SimError> {
        self.acc.push(p, self.weight.process(p.z_ddot));
        self.out.offer(p)
    }

    fn finish(self, dt: f64) -> Result<TimeTest, SimError> {
        Ok(TimeTest {
            series: self.out.finish()?,
            summary: self.acc.finish(dt),
            other: None,
            corner: self.corner,
        })
    }
}

/// The broad-band random-road test on `road` (which must have been generated with
/// `settings`): summary and energies over the window after `skip_s`, Algorithm 2 and the
/// spectra on the same window.
pub fn noise_test(
    model: &Model,
    road: &BroadbandRoad,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    // An ISO 8608 profile is driven at its own speed, the shaped noise at the project's.
    let speed = settings
        .noise
        .iso_road
        .as_ref()
        .map_or(settings.speed_m_s, |r| r.speed_m_s);
    broadband_run(
        model,
        road,
        speed,
        settings.noise.skip_s,
        settings,
        rec,
        cancel,
    )
    .map_err(|e| e.during("the random-road test"))
}

/// ISO 8608 test `index` of `settings` on its road `road`.
pub fn iso_test(
    model: &Model,
    road: &BroadbandRoad,
    settings: &Settings,
    index: usize,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    let test = settings
        .iso_tests
        .get(index)
        .ok_or_else(|| SimError::Internal(format!("ISO test {index} is not in the project")))?;
    broadband_run(
        model,
        road,
        test.road.speed_m_s,
        test.skip_s,
        settings,
        rec,
        cancel,
    )
    .map_err(|e| e.during(&format!("the ISO 8608 test '{}'", test.name)))
}

/// `speed_m_s`: the speed the road is driven at (a half car's rear wheel follows the front
/// `(a+b)/v` later).
#[allow(clippy::too_many_arguments)]
fn broadband_run(
    model: &Model,
    road: &BroadbandRoad,
    speed_m_s: f64,
    skip_s: f64,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    let dt = road.dt();
    match &model.half {
        // An ISO 8608 road is driven at its own speed, the shaped noise at the project's.
        Some(half) => broadband_steps(
            super::half::HalfStepper::new(half, dt, speed_m_s),
            model,
            road,
            skip_s,
            settings,
            rec,
            cancel,
        ),
        None => broadband_steps(
            Simulator::new(model, dt),
            model,
            road,
            skip_s,
            settings,
            rec,
            cancel,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn broadband_steps<S: Stepper>(
    mut sim: S,
    model: &Model,
    road: &BroadbandRoad,
    skip_s: f64,
    settings: &Settings,
    rec: Recording,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    let dt = road.dt();
    let steps = road.steps() as u64;
    let skip = ((skip_s / dt).round() as u64).min(steps);
    let keep = rec.keep;
    let reported = model.half.as_ref().map(|h| h.plant.corner);
    let mut main = BroadbandCorner::new(
        &model.name,
        &model.plant,
        reported,
        steps,
        rec,
        settings,
        dt,
    )?;
    let mut other = match sim.other_plant() {
        Some(plant) => Some(BroadbandCorner::new(
            &format!("{} (other corner)", model.name),
            plant,
            reported.map(|i| 1 - i),
            steps,
            Recording { keep, sink: None },
            settings,
            dt,
        )?),
        None => None,
    };
    let mut r = road.samples();
    let mut z0 = r.next().unwrap_or(0.0);
    let (p, q) = sim.samples(z0);
    main.out.offer(&p)?;
    if let (Some(o), Some(q)) = (&mut other, q) {
        o.out.offer(&q)?;
    }
    for k in 0..steps as usize {
        let z1 = r.next().unwrap_or(z0);
        sim.step(z0, 0.5 * (z0 + z1), z1);
        let (p, q) = sim.samples(z1);
        let in_window = (k as u64) >= skip;
        main.push(&p, in_window)?;
        if let (Some(o), Some(q)) = (&mut other, q) {
            o.push(&q, in_window)?;
        }
        sim.check(cancel)?;
        z0 = z1;
    }
    sim.check_now(cancel)?;
    let mut outcome = main.finish(dt)?;
    outcome.other = other.map(|o| o.finish(dt)).transpose()?.map(Box::new);
    Ok(outcome)
}

/// What a broad-band test accumulates of one corner.
struct BroadbandCorner<'a> {
    /// `[zr, z, z̈, zt]`; the spectra of `zdeft = zt − zr` and `zdef = z − zt` follow
    /// from theirs.
    welch: StreamingWelch<4>,
    out: Recorder<'a>,
    window: SummaryAcc,
    whole: SummaryAcc,
    weight: WeightingFilter,
    /// `Σ z̈²`, `Σ (W·z̈)²`, `Σ zdeft²` over the window.
    sums: [f64; 3],
    /// A half car's corner.
    corner: Option<usize>,
}

impl<'a> BroadbandCorner<'a> {
    fn new(
        name: &str,
        plant: &Plant,
        corner: Option<usize>,
        steps: u64,
        rec: Recording<'a>,
        settings: &Settings,
        dt: f64,
    ) -> Result<BroadbandCorner<'a>, SimError> {
        let half = corner.is_some();
        let (len, bins) = welch_size(dt, settings);
        Ok(BroadbandCorner {
            welch: StreamingWelch::<4>::with_differences(len, bins, &[(3, 0), (1, 3)]),
            out: Recorder::new(name, dt, steps, rec)?.with_pitch(half),
            window: SummaryAcc::new(plant, half, settings, true),
            whole: SummaryAcc::new(plant, half, settings, false),
            weight: WeightingFilter::new(weighting_of(settings), dt),
            sums: [0.0; 3],
            corner,
        })
    }

    #[inline(always)]
    fn push(&mut self, p: &Sample, in_window: bool) -> Result<(), SimError> {
        let wzdd = self.weight.process(p.z_ddot);
        self.whole.push(p, wzdd);
        if in_window {
            self.window.push(p, wzdd);
            self.sums[0] += p.z_ddot * p.z_ddot;
            self.sums[1] += wzdd * wzdd;
            self.sums[2] += p.zdeft() * p.zdeft();
            // The road under this wheel (a half car's rear road is the front's delayed:
            // the same spectrum).
            self.welch.push([p.zr, p.z, p.z_ddot, p.zt]);
        }
        self.out.offer(p)
    }

    fn finish(self, dt: f64) -> Result<NoiseOutcome, SimError> {
        let (alg2, psd) = welch_outputs(self.welch, dt, &self.weight);
        Ok(NoiseOutcome {
            test: TimeTest {
                series: self.out.finish()?,
                summary: self
                    .window
                    .finish(dt)
                    .with_safety_of(&self.whole.finish(dt)),
                other: None,
                corner: self.corner,
            },
            alg2,
            psd,
            energy_zdd: self.sums[0] * dt,
            energy_wzdd: self.sums[1] * dt,
            energy_zdeft: self.sums[2] * dt,
            other: None,
        })
    }
}

/// Welch segment length and number of bins up to `f_max_hz`.
fn welch_size(dt: f64, settings: &Settings) -> (usize, usize) {
    let n = &settings.noise;
    let len = ((1.0 / (n.welch_resolution_hz * dt)).round() as usize).max(8);
    let df = 1.0 / (len as f64 * dt);
    (len, ((n.f_max_hz / df) + 1e-9).floor() as usize + 1)
}

/// Algorithm 2 (ratio to the road on every bin but DC) and the response spectra from the
/// Welch powers of `[zr, z, z̈, zt]` and of `zdeft`, `zdef`. The weighting is linear and
/// time-invariant, so the weighted acceleration's spectrum is `|W(f)|²` times the
/// acceleration's (`W` the time filter's own response: the spectrum integrates to the
/// `a_w` of the time signal).
fn welch_outputs(
    welch: StreamingWelch<4>,
    dt: f64,
    weight: &WeightingFilter,
) -> (Alg2Curve, ResponsePsd) {
    let df = 1.0 / (welch.segment_len() as f64 * dt);
    let density = welch.density_scale(dt);
    let ([road, z, zdd, _], diffs) = welch.finish_with_differences();
    let wzdd: Vec<f64> = zdd
        .iter()
        .enumerate()
        .map(|(k, p)| p * weight.response(k as f64 * df).norm_sqr())
        .collect();
    let outputs = [&z, &zdd, &diffs[0], &diffs[1]];
    let mut alg2 = Alg2Curve::default();
    let mut psd = ResponsePsd::default();
    for (k, &r) in road.iter().enumerate().skip(1) {
        let f = k as f64 * df;
        psd.f_hz.push(f);
        psd.road.push(r * density);
        for (g, power) in psd.psd.iter_mut().zip([&zdd, &wzdd, &diffs[0], &diffs[1]]) {
            g.push(power[k] * density);
        }
        if r <= 0.0 {
            continue;
        }
        alg2.f_hz.push(f);
        for (gain, power) in alg2.gain.iter_mut().zip(outputs) {
            gain.push(power[k] / r);
        }
    }
    (alg2, psd)
}
