//! Stand-in for `crate::analysis` / `crate::runner` until the engine lands on `main`.
//!
//! Same names and signatures as the planned engine API so that `app::engine` can switch to
//! the real functions by changing one `use`. The numbers come from the linear passive
//! model only (a semi-active damper is approximated by `sqrt(c_min·c_max)`), which is enough
//! to exercise the GUI; nothing here is meant to be right for a switching controller.

use std::hash::{Hash, Hasher};
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Complex;

use crate::project::{Damper, Estimator, Integrand, Project, Settings, SineSweep, Variant, Vehicle};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    Zr,
    Z,
    Zdd,
    Zt,
    Zdeft,
    Zdef,
    Force,
    C,
    Fn,
}

impl Signal {
    pub const ALL: [Signal; 9] = [
        Signal::Zr,
        Signal::Z,
        Signal::Zdd,
        Signal::Zt,
        Signal::Zdeft,
        Signal::Zdef,
        Signal::Force,
        Signal::C,
        Signal::Fn,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Signal::Zr => "road height zr",
            Signal::Z => "chassis displacement z",
            Signal::Zdd => "chassis acceleration z''",
            Signal::Zt => "wheel displacement zt",
            Signal::Zdeft => "tire deflection zdeft",
            Signal::Zdef => "suspension deflection zdef",
            Signal::Force => "damper force Fd",
            Signal::C => "damping coefficient c",
            Signal::Fn => "tire normal load Fn",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Signal::Zr | Signal::Z | Signal::Zt | Signal::Zdeft | Signal::Zdef => "m",
            Signal::Zdd => "m/s²",
            Signal::Force | Signal::Fn => "N",
            Signal::C => "N·s/m",
        }
    }

    pub fn csv_name(self) -> &'static str {
        match self {
            Signal::Zr => "zr_m",
            Signal::Z => "z_m",
            Signal::Zdd => "zdd_m_s2",
            Signal::Zt => "zt_m",
            Signal::Zdeft => "zdeft_m",
            Signal::Zdef => "zdef_m",
            Signal::Force => "force_n",
            Signal::C => "c_ns_m",
            Signal::Fn => "fn_n",
        }
    }

    fn index(self) -> usize {
        Signal::ALL.iter().position(|s| *s == self).unwrap_or(0)
    }
}

pub const FR_OUTPUTS: [Signal; 4] = [Signal::Z, Signal::Zdd, Signal::Zdeft, Signal::Zdef];

#[derive(Clone, Debug, PartialEq)]
pub struct FrPoint {
    pub f_hz: f64,
    pub variance_gain: [f64; 4],
    pub first_harmonic: [f64; 4],
}

impl FrPoint {
    pub fn gain(&self, estimator: Estimator, i: usize) -> f64 {
        match estimator {
            Estimator::VarianceGain => self.variance_gain[i],
            Estimator::FirstHarmonic => self.first_harmonic[i],
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Alg2Curve {
    pub f_hz: Vec<f64>,
    pub gain: [Vec<f64>; 4],
}

#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    pub t_s: Vec<f64>,
    pub signals: [Vec<f64>; 9],
}

impl TimeSeries {
    pub fn get(&self, s: Signal) -> &[f64] {
        &self.signals[s.index()]
    }
}

#[derive(Clone, Debug, Default)]
pub struct TimeSummary {
    pub min_fn_n: f64,
    pub liftoff_fraction: f64,
    pub zdef_min_m: f64,
    pub zdef_max_m: f64,
}

#[derive(Clone, Debug, Default)]
pub struct TimeTest {
    pub series: TimeSeries,
    pub summary: TimeSummary,
}

#[derive(Clone, Debug, Default)]
pub struct NoiseOutcome {
    pub test: TimeTest,
    pub alg2: Alg2Curve,
    pub energy_zdd: f64,
    pub energy_zdeft: f64,
}

#[derive(Clone, Debug)]
pub struct NoiseRoad {
    pub dt_s: f64,
    pub zr: Vec<f64>,
}

#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub pass: bool,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("the simulation diverged at t = {t_s} s")]
    Diverged { t_s: f64 },
    #[error("cancelled")]
    Cancelled,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Analysis {
    SineSweep,
    Noise,
    Bump,
}

#[derive(Clone, Debug)]
pub struct Model {
    m_body: f64,
    m_wheel: f64,
    k: f64,
    kt: f64,
    c: f64,
}

impl Model {
    pub fn new(project: &Project, variant: &Variant) -> Result<Model, String> {
        let v = project
            .vehicle(&variant.vehicle)
            .ok_or_else(|| format!("variant {}: no vehicle named {}", variant.name, variant.vehicle))?;
        let c = match variant.damper {
            Damper::Passive { c } => c,
            Damper::SemiActive { c_min, c_max, .. } => (c_min * c_max).sqrt(),
        };
        Ok(Model::passive(v, c))
    }

    fn passive(v: &Vehicle, c: f64) -> Model {
        Model {
            m_body: v.m_body_kg,
            m_wheel: v.m_wheel_kg,
            k: v.k_spring_n_per_m,
            kt: v.k_tire_n_per_m,
            c,
        }
    }

    /// `[z, z̈, zdeft, zdef] / zr` at `f_hz`.
    fn transfer(&self, f_hz: f64) -> [Complex<f64>; 4] {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let s = Complex::new(0.0, w);
        let a11 = s * s * self.m_body + s * self.c + self.k;
        let a12 = -(s * self.c + self.k);
        let a22 = s * s * self.m_wheel + s * self.c + self.k + self.kt;
        let det = a11 * a22 - a12 * a12;
        let z = -a12 * self.kt / det;
        let zt = a11 * self.kt / det;
        [z, -z * w * w, zt - 1.0, z - zt]
    }

    fn gains(&self, f_hz: f64) -> [f64; 4] {
        self.transfer(f_hz).map(|h| h.norm_sqr())
    }

    fn simulate(
        &self,
        zr: &dyn Fn(f64) -> f64,
        duration_s: f64,
        dt_s: f64,
        cancel: &AtomicBool,
    ) -> Result<TimeTest, SimError> {
        let dt = dt_s.max(2e-4);
        let steps = (duration_s / dt).ceil() as usize;
        let every = (steps / 20_000).max(1);
        let mut x = [0.0f64; 4];
        let mut ts = TimeSeries::default();
        let g = crate::project::GRAVITY;
        let deriv = |x: &[f64; 4], r: f64| {
            let zdef = x[0] - x[2];
            let vdef = x[1] - x[3];
            let fs = self.k * zdef + self.c * vdef;
            let ft = -self.kt * (x[2] - r);
            [x[1], -fs / self.m_body, x[3], (fs + ft) / self.m_wheel]
        };
        let mut summary = TimeSummary {
            min_fn_n: f64::INFINITY,
            ..Default::default()
        };
        let mut lifted = 0usize;
        for i in 0..=steps {
            if i % 2000 == 0 && cancel.load(Ordering::Relaxed) {
                return Err(SimError::Cancelled);
            }
            let t = i as f64 * dt;
            let r = zr(t);
            let d = deriv(&x, r);
            let fd = self.c * (x[1] - x[3]);
            let fnl = (self.m_body + self.m_wheel) * g - self.kt * (x[2] - r);
            summary.min_fn_n = summary.min_fn_n.min(fnl);
            summary.zdef_min_m = summary.zdef_min_m.min(x[0] - x[2]);
            summary.zdef_max_m = summary.zdef_max_m.max(x[0] - x[2]);
            if fnl <= 0.0 {
                lifted += 1;
            }
            if i % every == 0 {
                ts.t_s.push(t);
                let vals = [r, x[0], d[1], x[2], x[2] - r, x[0] - x[2], fd, self.c, fnl];
                for (s, v) in ts.signals.iter_mut().zip(vals) {
                    s.push(v);
                }
            }
            let add = |a: &[f64; 4], b: &[f64; 4], h: f64| -> [f64; 4] {
                [a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2], a[3] + h * b[3]]
            };
            let rm = zr(t + dt / 2.0);
            let k1 = d;
            let k2 = deriv(&add(&x, &k1, dt / 2.0), rm);
            let k3 = deriv(&add(&x, &k2, dt / 2.0), rm);
            let k4 = deriv(&add(&x, &k3, dt), zr(t + dt));
            for j in 0..4 {
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            if !x.iter().all(|v| v.is_finite()) {
                return Err(SimError::Diverged { t_s: t });
            }
        }
        summary.liftoff_fraction = lifted as f64 / (steps + 1) as f64;
        Ok(TimeTest { series: ts, summary })
    }
}

pub fn sine_grid(s: &SineSweep) -> Vec<f64> {
    log_grid(s.f_min_hz, s.f_max_hz, s.points)
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n < 2 || lo <= 0.0 || hi <= lo {
        return vec![lo.max(1e-3)];
    }
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Pretend work: the real Algorithm 1 simulates several seconds per point.
fn pretend_work(ms: u64, cancel: &AtomicBool) -> Result<(), SimError> {
    for _ in 0..ms {
        if cancel.load(Ordering::Relaxed) {
            return Err(SimError::Cancelled);
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    Ok(())
}

pub fn alg1_point(
    model: &Model,
    settings: &Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<FrPoint, SimError> {
    let _ = settings;
    pretend_work(8, cancel)?;
    let g = model.gains(f_hz);
    Ok(FrPoint {
        f_hz,
        variance_gain: g,
        first_harmonic: g,
    })
}

pub fn noise_road(settings: &Settings) -> NoiseRoad {
    let n = &settings.noise;
    let dt = settings.dt_s.max(2e-4);
    let steps = (n.duration_s / dt).ceil() as usize + 2;
    let mut state = n.seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let a = (-2.0 * std::f64::consts::PI * n.corner_hz * dt).exp();
    let mut y = 0.0;
    let mut zr: Vec<f64> = (0..steps)
        .map(|_| {
            let g = (-2.0 * uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * uniform()).cos();
            y = a * y + g * dt;
            y
        })
        .collect();
    let mean = zr.iter().sum::<f64>() / zr.len() as f64;
    let rms = (zr.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / zr.len() as f64).sqrt();
    if rms > 0.0 {
        for v in &mut zr {
            *v = (*v - mean) / rms * n.rms_m;
        }
    }
    NoiseRoad { dt_s: dt, zr }
}

pub fn noise_test(
    model: &Model,
    road: &NoiseRoad,
    settings: &Settings,
    cancel: &AtomicBool,
) -> Result<NoiseOutcome, SimError> {
    let dt = road.dt_s;
    let zr = |t: f64| {
        let i = ((t / dt) as usize).min(road.zr.len().saturating_sub(1));
        road.zr.get(i).copied().unwrap_or(0.0)
    };
    let test = model.simulate(&zr, settings.noise.duration_s, settings.dt_s, cancel)?;
    let f_hz: Vec<f64> = {
        let df = settings.noise.welch_resolution_hz.max(0.01);
        let n = (settings.noise.f_max_hz / df) as usize;
        (1..=n).map(|i| i as f64 * df).collect()
    };
    let mut gain: [Vec<f64>; 4] = Default::default();
    for f in &f_hz {
        for (g, v) in gain.iter_mut().zip(model.gains(*f)) {
            g.push(v * (1.0 + 0.1 * (f * 7.3).sin()));
        }
    }
    let energy = |s: Signal| {
        let t = &test.series.t_s;
        let y = test.series.get(s);
        let step = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
        t.iter()
            .zip(y)
            .filter(|(t, _)| **t >= settings.noise.skip_s)
            .map(|(_, y)| y * y * step)
            .sum::<f64>()
    };
    Ok(NoiseOutcome {
        energy_zdd: energy(Signal::Zdd),
        energy_zdeft: energy(Signal::Zdeft),
        alg2: Alg2Curve { f_hz, gain },
        test,
    })
}

pub fn bump_test(model: &Model, settings: &Settings, cancel: &AtomicBool) -> Result<TimeTest, SimError> {
    let b = settings.bump.clone();
    let zr = move |t: f64| {
        if t >= b.start_s && t <= b.start_s + b.length_s {
            b.height_m / 2.0 * (1.0 - (2.0 * std::f64::consts::PI * (t - b.start_s) / b.length_s).cos())
        } else {
            0.0
        }
    };
    model.simulate(&zr, settings.bump.duration_s, settings.dt_s, cancel)
}

pub fn frequency_energies(points: &[FrPoint], settings: &Settings) -> (f64, f64) {
    let integrate = |i: usize, band: f64| {
        let mut e = 0.0;
        for w in points.windows(2) {
            if w[1].f_hz > band {
                break;
            }
            let g = |p: &FrPoint| {
                let v = p.gain(settings.estimator, i);
                match settings.integrand {
                    Integrand::GainSquared => v,
                    Integrand::VarianceGainSquared => v * v,
                }
            };
            e += 0.5 * (g(&w[0]) + g(&w[1])) * (w[1].f_hz - w[0].f_hz);
        }
        e
    };
    (
        integrate(1, settings.comfort_band_hz),
        integrate(2, settings.roadholding_band_hz),
    )
}

pub fn tradeoff_grid(settings: &Settings) -> Vec<f64> {
    let t = &settings.tradeoff;
    log_grid(t.c_low, t.c_high, t.points)
}

pub fn tradeoff_point(
    vehicle: &Vehicle,
    c: f64,
    settings: &Settings,
    cancel: &AtomicBool,
) -> Result<(f64, f64), SimError> {
    pretend_work(3, cancel)?;
    let model = Model::passive(vehicle, c);
    let pts: Vec<FrPoint> = sine_grid(&settings.sine_sweep)
        .into_iter()
        .map(|f| {
            let g = model.gains(f);
            FrPoint {
                f_hz: f,
                variance_gain: g,
                first_harmonic: g,
            }
        })
        .collect();
    Ok(frequency_energies(&pts, settings))
}

pub fn checks(
    vehicle: &Vehicle,
    fr: &[FrPoint],
    bump: Option<&TimeTest>,
    noise: Option<&TimeTest>,
    settings: &Settings,
) -> Vec<Check> {
    let mut out = Vec::new();
    let peak = fr
        .iter()
        .filter(|p| (1.0..=5.0).contains(&p.f_hz))
        .map(|p| p.gain(settings.estimator, 0).sqrt())
        .fold(0.0, f64::max);
    out.push(Check {
        name: "comfort: max |z/zr| in 1-5 Hz".into(),
        value: peak,
        limit: 1.8,
        pass: peak < 1.8,
    });
    for (label, t) in [("bump", bump), ("random road", noise)] {
        if let Some(t) = t {
            out.push(Check {
                name: format!("road holding ({label}): min Fn [N]"),
                value: t.summary.min_fn_n,
                limit: 0.0,
                pass: t.summary.min_fn_n > 0.0,
            });
            let worst = if t.summary.zdef_max_m > vehicle.stroke_max_m {
                t.summary.zdef_max_m
            } else {
                t.summary.zdef_min_m
            };
            out.push(Check {
                name: format!("stroke ({label}): zdef [m]"),
                value: worst,
                limit: if worst > 0.0 { vehicle.stroke_max_m } else { vehicle.stroke_min_m },
                pass: t.summary.zdef_max_m <= vehicle.stroke_max_m
                    && t.summary.zdef_min_m >= vehicle.stroke_min_m,
            });
        }
    }
    out
}

/// Hash of exactly the inputs of one analysis of one variant.
pub fn cache_key(project: &Project, variant_index: usize, analysis: Analysis) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let Some(variant) = project.variants.get(variant_index) else {
        return 0;
    };
    let vehicle = project.vehicle(&variant.vehicle);
    let s = &project.settings;
    let text = match analysis {
        Analysis::SineSweep => ron::to_string(&(vehicle, &variant.damper, &s.sine_sweep, s.dt_s)),
        Analysis::Noise => ron::to_string(&(vehicle, &variant.damper, &s.noise, s.dt_s)),
        Analysis::Bump => ron::to_string(&(vehicle, &variant.damper, &s.bump, s.dt_s)),
    }
    .unwrap_or_default();
    analysis.hash(&mut h);
    text.hash(&mut h);
    h.finish()
}
