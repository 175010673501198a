//! Road inputs (methods.md §4): sine, raised-cosine bump, seeded broad-band noise.

use std::f64::consts::TAU;
use std::sync::Arc;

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

/// A broad-band road sampled at the simulation rate: `samples[k]` is `zr(k·dt)`.
/// Shared by every variant of a project (same seed, same road).
#[derive(Clone, Debug)]
pub struct NoiseRoad {
    pub dt: f64,
    pub samples: Arc<[f64]>,
}

impl NoiseRoad {
    /// Gaussian white noise through the leaky integrator `y[k+1] = a·y[k] + w[k]` with
    /// `a = exp(-2π·f_lc·dt)`, scaled so the RMS of the whole record is `rms_m`.
    pub fn generate(n: &NoiseTest, dt: f64) -> NoiseRoad {
        let steps = (n.duration_s / dt).round() as usize;
        let mut rng = ChaCha8Rng::seed_from_u64(n.seed);
        let a = (-TAU * n.corner_hz * dt).exp();
        let mut y = 0.0_f64;
        let mut samples = Vec::with_capacity(steps + 1);
        samples.push(0.0);
        for _ in 0..steps {
            let w: f64 = StandardNormal.sample(&mut rng);
            y = a * y + w;
            samples.push(y);
        }
        let ms = samples.iter().map(|v| v * v).sum::<f64>() / samples.len() as f64;
        let scale = if ms > 0.0 { n.rms_m / ms.sqrt() } else { 0.0 };
        for v in &mut samples {
            *v *= scale;
        }
        NoiseRoad {
            dt,
            samples: samples.into(),
        }
    }

    /// Number of integration steps the record covers.
    pub fn steps(&self) -> usize {
        self.samples.len().saturating_sub(1)
    }

    /// Power spectral density shape of the leaky integrator at `f_hz` (arbitrary scale):
    /// `1/|1 - a·e^{-j2πf·dt}|²`.
    pub fn shape(corner_hz: f64, dt: f64, f_hz: f64) -> f64 {
        let a = (-TAU * corner_hz * dt).exp();
        let w = TAU * f_hz * dt;
        1.0 / (1.0 - 2.0 * a * w.cos() + a * a)
    }
}
