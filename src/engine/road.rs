//! Road inputs (methods.md §4): sine, raised-cosine bump, seeded broad-band noise.

use std::f64::consts::TAU;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::project::{BumpTest, NoiseTest};

/// `zr = A·sin(2πft)` sampled on a step that divides the period into `n` whole steps.
///
/// The sine is advanced by rotation and re-anchored on the exact phase `2π·(k mod n)/n`
/// every few hundred steps, so it costs two multiplications per evaluation and never
/// drifts.
pub struct SineRoad {
    amplitude: f64,
    n: u64,
    k: u64,
    /// sin, cos of the phase at step `k`.
    s: f64,
    c: f64,
    /// sin, cos of half a step.
    sh: f64,
    ch: f64,
}

const REANCHOR_EVERY: u64 = 256;

impl SineRoad {
    /// A sine of amplitude `amplitude` with `steps_per_period` steps per period, at phase 0.
    pub fn new(amplitude: f64, steps_per_period: u64) -> SineRoad {
        let half = std::f64::consts::PI / steps_per_period as f64;
        SineRoad {
            amplitude,
            n: steps_per_period,
            k: 0,
            s: 0.0,
            c: 1.0,
            sh: half.sin(),
            ch: half.cos(),
        }
    }

    fn rotate(&self, s: f64, c: f64) -> (f64, f64) {
        (s * self.ch + c * self.sh, c * self.ch - s * self.sh)
    }

    /// Road heights at the start, middle and end of the next step; then moves to its end.
    #[inline(always)]
    pub fn advance(&mut self) -> (f64, f64, f64) {
        let z0 = self.amplitude * self.s;
        let (sm, cm) = self.rotate(self.s, self.c);
        self.k += 1;
        if self.k.is_multiple_of(REANCHOR_EVERY) {
            let phase = TAU * (self.k % self.n) as f64 / self.n as f64;
            (self.s, self.c) = phase.sin_cos();
        } else {
            (self.s, self.c) = self.rotate(sm, cm);
        }
        (z0, self.amplitude * sm, self.amplitude * self.s)
    }

    /// `sin` and `cos` of the current phase (for the first-harmonic DFT bin).
    pub fn phase(&self) -> (f64, f64) {
        (self.s, self.c)
    }
}

/// Raised-cosine bump height at time `t`.
pub fn bump_height(b: &BumpTest, t: f64) -> f64 {
    if t >= b.start_s && t <= b.start_s + b.length_s {
        0.5 * b.height_m * (1.0 - (TAU * (t - b.start_s) / b.length_s).cos())
    } else {
        0.0
    }
}

/// A broad-band road sampled at the simulation rate: sample `k` is `zr(k·dt)`. Shared by
/// every variant of a project (same seed, same road).
///
/// Nothing is stored: the record is a seeded stream, generated once to find its scale and
/// then again by every test that drives it ([`NoiseRoad::samples`]), so its memory does not
/// grow with the duration.
#[derive(Clone, Debug)]
pub struct NoiseRoad {
    pub dt: f64,
    seed: u64,
    /// Pole of the leaky integrator, `exp(-2π·f_lc·dt)`.
    a: f64,
    steps: usize,
    /// Factor that makes the RMS of the whole record the one asked for.
    scale: f64,
}

/// The samples of a [`NoiseRoad`], from `zr(0) = 0`.
pub struct NoiseSamples {
    rng: ChaCha8Rng,
    a: f64,
    y: f64,
    scale: f64,
    left: usize,
    started: bool,
}

impl Iterator for NoiseSamples {
    type Item = f64;

    #[inline]
    fn next(&mut self) -> Option<f64> {
        if !self.started {
            self.started = true;
            return Some(0.0);
        }
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let w: f64 = StandardNormal.sample(&mut self.rng);
        self.y = self.a * self.y + w;
        Some(self.y * self.scale)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.left + usize::from(!self.started);
        (n, Some(n))
    }
}

impl NoiseRoad {
    /// Gaussian white noise through the leaky integrator `y[k+1] = a·y[k] + w[k]` with
    /// `a = exp(-2π·f_lc·dt)`, scaled so the RMS of the whole record is `rms_m`.
    pub fn generate(n: &NoiseTest, dt: f64) -> NoiseRoad {
        let steps = (n.duration_s / dt).round() as usize;
        let mut road = NoiseRoad {
            dt,
            seed: n.seed,
            a: (-TAU * n.corner_hz * dt).exp(),
            steps,
            scale: 1.0,
        };
        let ms = road.samples().map(|v| v * v).sum::<f64>() / (steps + 1) as f64;
        road.scale = if ms > 0.0 { n.rms_m / ms.sqrt() } else { 0.0 };
        road
    }

    /// The record, `steps() + 1` samples.
    pub fn samples(&self) -> NoiseSamples {
        NoiseSamples {
            rng: ChaCha8Rng::seed_from_u64(self.seed),
            a: self.a,
            y: 0.0,
            scale: self.scale,
            left: self.steps,
            started: false,
        }
    }

    /// Number of integration steps the record covers.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Power spectral density shape of the leaky integrator at `f_hz` (arbitrary scale):
    /// `1/|1 - a·e^{-j2πf·dt}|²`.
    pub fn shape(corner_hz: f64, dt: f64, f_hz: f64) -> f64 {
        let a = (-TAU * corner_hz * dt).exp();
        let w = TAU * f_hz * dt;
        1.0 / (1.0 - 2.0 * a * w.cos() + a * a)
    }
}

/// The road of a broad-band test: the chapter's shaped noise or an ISO 8608 profile.
#[derive(Clone, Debug)]
pub enum BroadbandRoad {
    Shaped(NoiseRoad),
    Iso(crate::iso8608::IsoRoadRecord),
    /// A measured profile driven at a speed: `zr(k·dt)` for `k = 0 … steps`, and the
    /// content hash of the file it was read from.
    Measured {
        dt: f64,
        samples: Vec<f64>,
        hash: u64,
    },
}

/// The samples of a [`BroadbandRoad`], `steps() + 1` of them from `t = 0`.
// One iterator per test, on the stack: the shaped stream's generator state stays inline
// (the hot loop reads it every step).
#[allow(clippy::large_enum_variant)]
pub enum RoadSamples<'a> {
    Shaped(NoiseSamples),
    /// The periodic record, then its first sample again at `t = T`.
    Iso(Box<dyn Iterator<Item = f64> + 'a>),
}

impl Iterator for RoadSamples<'_> {
    type Item = f64;

    #[inline]
    fn next(&mut self) -> Option<f64> {
        match self {
            RoadSamples::Shaped(s) => s.next(),
            RoadSamples::Iso(s) => s.next(),
        }
    }
}

impl BroadbandRoad {
    /// Sample step, s.
    pub fn dt(&self) -> f64 {
        match self {
            BroadbandRoad::Shaped(r) => r.dt,
            BroadbandRoad::Iso(r) => r.dt,
            BroadbandRoad::Measured { dt, .. } => *dt,
        }
    }

    /// Integration steps the record covers.
    pub fn steps(&self) -> usize {
        match self {
            BroadbandRoad::Shaped(r) => r.steps(),
            BroadbandRoad::Iso(r) => r.steps(),
            BroadbandRoad::Measured { samples, .. } => samples.len().saturating_sub(1),
        }
    }

    pub fn samples(&self) -> RoadSamples<'_> {
        match self {
            BroadbandRoad::Shaped(r) => RoadSamples::Shaped(r.samples()),
            BroadbandRoad::Iso(r) => RoadSamples::Iso(Box::new(r.samples())),
            BroadbandRoad::Measured { samples, .. } => {
                RoadSamples::Iso(Box::new(samples.iter().copied()))
            }
        }
    }
}

/// The engine's description of an ISO 8608 road of the project.
pub(crate) fn iso_spec(road: &crate::project::IsoRoad) -> crate::iso8608::IsoSpec {
    let (gd_n0, waviness) = road.class.level();
    crate::iso8608::IsoSpec {
        gd_n0,
        waviness,
        speed_m_s: road.speed_m_s,
        n1: road.n_min_cycles_per_m,
        n2: road.n_max_cycles_per_m,
        seed: road.seed,
    }
}

/// The RMS height of an ISO 8608 road of the project over its band `[n1, n2]`, m: the
/// square root of the PSD's integral (what a generated record's RMS converges to).
pub fn iso_rms_m(road: &crate::project::IsoRoad) -> f64 {
    let (gd_n0, waviness) = road.class.level();
    crate::iso8608::band_variance(
        gd_n0,
        waviness,
        road.n_min_cycles_per_m,
        road.n_max_cycles_per_m,
    )
    .sqrt()
}
