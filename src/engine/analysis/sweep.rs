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

    /// Add `k` times the sums of `other` (a window of whole periods).
    pub(crate) fn add_times(&mut self, other: &Window<N>, k: f64) {
        self.n += k * other.n;
        for i in 0..4 {
            self.road[i] += k * other.road[i];
        }
        for i in 0..N {
            self.sum[i] += k * other.sum[i];
            self.sumsq[i] += k * other.sumsq[i];
            self.re[i] += k * other.re[i];
            self.im[i] += k * other.im[i];
        }
    }

    /// The excitation-bin DFT sums `Σ y·e^(−jωt)` of every output and of the road.
    pub(crate) fn bins(&self) -> ([nalgebra::Complex<f64>; N], nalgebra::Complex<f64>) {
        let c = nalgebra::Complex::new;
        (
            std::array::from_fn(|i| c(self.re[i], self.im[i])),
            c(self.road[2], self.road[3]),
        )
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

/// Whether the response to a sine has become periodic: the state at successive period
/// starts compared, each component against its own amplitude over the period (methods.md
/// §5, the steady-state rule). With the period-to-period change `d_k` shrinking by
/// `ρ = d_k/d_(k−1) < 1`, what is left of the transient is about `d_k·ρ/(1 − ρ)`: the
/// response is steady when that is at most `tolerance`, or when `d_k` is at the level of
/// rounding (`tolerance·1e-3`).
pub(crate) struct Steady<const S: usize> {
    tolerance: f64,
    start: [f64; S],
    amp: [f64; S],
    last: Option<f64>,
}

impl<const S: usize> Steady<S> {
    pub(crate) fn new(tolerance: f64, x: [f64; S]) -> Steady<S> {
        Steady {
            tolerance,
            start: x,
            amp: x.map(f64::abs),
            last: None,
        }
    }

    /// Every step's state, for the amplitudes.
    #[inline(always)]
    pub(crate) fn observe(&mut self, x: &[f64; S]) {
        for (a, v) in self.amp.iter_mut().zip(x) {
            *a = a.max(v.abs());
        }
    }

    /// At the end of a period with state `x`: whether the response is steady. Starts the
    /// next period.
    pub(crate) fn period_end(&mut self, x: [f64; S]) -> bool {
        let mut d = 0.0_f64;
        for ((v, start), amp) in x.iter().zip(&self.start).zip(&self.amp) {
            let change = (v - start).abs();
            if change > 0.0 {
                d = d.max(if *amp > 0.0 {
                    change / amp
                } else {
                    f64::INFINITY
                });
            }
        }
        let steady = d <= self.tolerance * 1e-3
            || self.last.is_some_and(|last| {
                let rho = d / last;
                d <= self.tolerance && rho < 1.0 && d * rho / (1.0 - rho) <= self.tolerance
            });
        self.last = Some(d);
        self.start = x;
        self.amp = x.map(f64::abs);
        steady
    }
}

thread_local! {
    /// Integration steps Algorithm 1 has taken on this thread (one addition per point).
    static STEPS_TAKEN: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Count `steps` of an Algorithm 1 point on this thread.
pub(crate) fn count_steps(steps: u64) {
    STEPS_TAKEN.with(|c| c.set(c.get() + steps));
}

/// The Algorithm 1 steps counted on this thread so far.
pub(crate) fn steps_taken() -> u64 {
    STEPS_TAKEN.with(std::cell::Cell::get)
}
