//! What every Algorithm 1 shares, the quarter car's and the half car's: the settling
//! periods and the step that divides a period (methods.md §5), and the window that
//! accumulates the variance and the excitation-bin DFT of the road and four outputs.

use super::FrPoint;
use crate::project::SineSweep;
use std::f64::consts::TAU;

/// Whole settling periods at `f_hz`: at least `settle_min_periods` and at least
/// `settle_min_s` seconds.
pub(crate) fn settle_periods(s: &SineSweep, f_hz: f64) -> u64 {
    let by_time = (s.settle_min_s * f_hz - 1e-9).ceil().max(0.0) as u64;
    by_time.max(s.settle_min_periods as u64)
}

/// Integration steps per period at `f_hz` for a nominal step `dt`.
pub(crate) fn steps_per_period(dt: f64, f_hz: f64) -> u64 {
    ((1.0 / (f_hz * dt)) - 1e-9).ceil().max(1.0) as u64
}

/// Running variance and excitation-bin DFT of the road and `N` outputs (four for a
/// quarter car's `[z, z̈, zdeft, zdef]`).
///
/// Plain sums are enough here: every signal oscillates about the static equilibrium, so
/// `Σy²/n - mean²` loses no significant digits. The road and the outputs are kept apart so
/// that the outputs update as one `N`-wide vector.
pub(crate) struct Window<const N: usize = 4> {
    n: f64,
    /// Sum, sum of squares, cosine and sine sums of the road.
    road: [f64; 4],
    sum: [f64; N],
    sumsq: [f64; N],
    re: [f64; N],
    im: [f64; N],
}

impl<const N: usize> Window<N> {
    pub(crate) fn new() -> Window<N> {
        Window {
            n: 0.0,
            road: [0.0; 4],
            sum: [0.0; N],
            sumsq: [0.0; N],
            re: [0.0; N],
            im: [0.0; N],
        }
    }

    /// Road height `zr`, outputs `y`; `(s, c)` the sine and cosine of the excitation
    /// phase.
    #[inline(always)]
    pub(crate) fn push(&mut self, zr: f64, y: [f64; N], s: f64, c: f64) {
        self.n += 1.0;
        self.road[0] += zr;
        self.road[1] += zr * zr;
        self.road[2] += zr * c;
        self.road[3] -= zr * s;
        for (i, yi) in y.into_iter().enumerate() {
            self.sum[i] += yi;
            self.sumsq[i] += yi * yi;
            self.re[i] += yi * c;
            self.im[i] -= yi * s;
        }
    }

    /// Per output: the variance gain, the first-harmonic gain and its phase.
    pub(crate) fn gains(&self) -> ([f64; N], [f64; N], [f64; N]) {
        let var = |sum: f64, sumsq: f64| {
            let mean = sum / self.n;
            sumsq / self.n - mean * mean
        };
        let road_var = var(self.road[0], self.road[1]);
        let road_power = self.road[2] * self.road[2] + self.road[3] * self.road[3];
        let mut variance_gain = [0.0; N];
        let mut first_harmonic = [0.0; N];
        let mut phase_rad = [0.0; N];
        let road_phase = self.road[3].atan2(self.road[2]);
        for o in 0..N {
            variance_gain[o] = var(self.sum[o], self.sumsq[o]) / road_var;
            first_harmonic[o] = (self.re[o] * self.re[o] + self.im[o] * self.im[o]) / road_power;
            phase_rad[o] = wrap_phase(self.im[o].atan2(self.re[o]) - road_phase);
        }
        (variance_gain, first_harmonic, phase_rad)
    }
}

impl Window<4> {
    pub(crate) fn point(&self, f_hz: f64) -> FrPoint {
        let (variance_gain, first_harmonic, phase_rad) = self.gains();
        FrPoint {
            f_hz,
            variance_gain,
            first_harmonic,
            phase_rad,
        }
    }
}

/// A phase difference brought into (−π, π].
pub(crate) fn wrap_phase(p: f64) -> f64 {
    let w = p - TAU * (p / TAU).round();
    if w <= -std::f64::consts::PI {
        w + TAU
    } else {
        w
    }
}
