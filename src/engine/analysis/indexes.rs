//! Performance indexes (chapter Definitions 4.1 and 4.2, methods.md §6) and the passive
//! trade-off sweep (methods.md §7).

use std::sync::atomic::AtomicBool;

use super::alg1::{alg1_point, sine_grid};
use super::{FR_ZDD, FR_ZDEFT, FrPoint};
use crate::project::study::log_grid;
use crate::project::{Integrand, Settings, Vehicle};
use crate::sim::{Model, SimError};

/// Normalised indexes of one variant against the reference; below 1 is better.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Indexes {
    /// `J̃c` from Algorithm 1.
    pub jt_comfort: Option<f64>,
    /// `J̃rh` from Algorithm 1.
    pub jt_roadholding: Option<f64>,
    /// `Jc` from the random-road test.
    pub j_comfort: Option<f64>,
    /// `Jrh` from the random-road test.
    pub j_roadholding: Option<f64>,
}

/// One point of the passive trade-off curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TradeoffPoint {
    /// Passive damping, N·s/m.
    pub c: f64,
    pub jt_comfort: f64,
    pub jt_roadholding: f64,
}

/// `C(X, f1, f2) = ∫_{f1}^{f2} y(f) df` of samples `(f, y)` on an increasing grid, by the
/// trapezoid rule over the grid points strictly inside the band plus both band edges, with
/// `y` linearly interpolated between its neighbouring grid points there (methods.md §6).
/// Limits outside the grid are clipped to it; an empty or inverted band gives 0.
pub fn band_integral(f: &[f64], y: &[f64], f1: f64, f2: f64) -> f64 {
    let n = f.len().min(y.len());
    if n < 2 {
        return 0.0;
    }
    let (f, y) = (&f[..n], &y[..n]);
    let lo = f1.max(f[0]);
    let hi = f2.min(f[n - 1]);
    // Also catches a NaN limit.
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return 0.0;
    }
    // `y` at `x` inside the grid, from the segment `[f[i], f[i + 1]]` holding it.
    let at = |x: f64| {
        let i = f.partition_point(|&g| g <= x).clamp(1, n - 1) - 1;
        let span = f[i + 1] - f[i];
        if span > 0.0 {
            y[i] + (y[i + 1] - y[i]) * (x - f[i]) / span
        } else {
            y[i]
        }
    };
    let mut prev = (lo, at(lo));
    let mut sum = 0.0;
    for (&fi, &yi) in f.iter().zip(y) {
        if fi > lo && fi < hi {
            sum += 0.5 * (prev.1 + yi) * (fi - prev.0);
            prev = (fi, yi);
        }
    }
    sum + 0.5 * (prev.1 + at(hi)) * (hi - prev.0)
}

/// `C(X, 0, band)` of one output of an Algorithm 1 result with the project's estimator and
/// integrand; the chassis acceleration's gain is weighted by `|W(f)|²` when the settings
/// ask for weighted comfort indexes.
fn band_energy(points: &[FrPoint], output: usize, band_hz: f64, s: &Settings) -> f64 {
    let weighted = (output == FR_ZDD && s.ride.weighted_comfort_index)
        .then(|| super::timetest::weighting_of(s));
    let f: Vec<f64> = points.iter().map(|p| p.f_hz).collect();
    let y: Vec<f64> = points
        .iter()
        .map(|p| {
            let mut g = p.gain(s.estimator, output);
            if let Some(w) = weighted {
                g *= super::weighting::response(w, p.f_hz).norm_sqr();
            }
            match s.integrand {
                Integrand::GainSquared => g,
                Integrand::VarianceGainSquared => g * g,
            }
        })
        .collect();
    band_integral(&f, &y, 0.0, band_hz)
}

/// `(C(X_z̈, 0, comfort band), C(X_zdeft, 0, road-holding band))` of an Algorithm 1 result,
/// with the project's estimator and integrand. An index is the ratio of a variant's energy
/// to the reference's.
pub fn frequency_energies(points: &[FrPoint], settings: &Settings) -> (f64, f64) {
    (
        band_energy(points, FR_ZDD, settings.comfort_band_hz, settings),
        band_energy(points, FR_ZDEFT, settings.roadholding_band_hz, settings),
    )
}

/// The passive damping values of the trade-off sweep (log-spaced).
pub fn tradeoff_grid(settings: &Settings) -> Vec<f64> {
    let t = &settings.tradeoff;
    log_grid(t.c_low, t.c_high, t.points)
}

/// Frequency-index energies of a passive damper `c` on `vehicle` (Algorithm 1 over the
/// project's grid). Divide by the reference's energies to place it on the trade-off plane.
pub fn tradeoff_point(
    vehicle: &Vehicle,
    c: f64,
    settings: &Settings,
    cancel: &AtomicBool,
) -> Result<(f64, f64), SimError> {
    let model = Model::passive_on(&format!("passive c = {c:.0}"), vehicle, c, 1.0);
    let points = sine_grid(&settings.sine_sweep)
        .into_iter()
        .map(|f| alg1_point(&model, settings, f, cancel))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(frequency_energies(&points, settings))
}

/// `a / b`, `None` when either is missing or not finite, the reference energy is not
/// positive or the ratio overflows.
pub fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > 0.0 => {
            Some(a / b).filter(|r| r.is_finite())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::band_integral;

    /// The trapezoid with interpolated edges is exact for an integrand linear in `f`, so
    /// the hand value `∫ f df = (b² - a²)/2` over the clipped band must come out.
    #[test]
    fn band_integral_is_exact_for_a_linear_integrand_with_edges_between_grid_points() {
        let f: Vec<f64> = (0..100)
            .map(|i| 0.1 * (300.0f64).powf(i as f64 / 99.0))
            .collect();
        let y = f.clone();
        let exact = |a: f64, b: f64| 0.5 * (b * b - a * a);
        for (f1, f2, a, b) in [
            (0.0, 20.0, 0.1, 20.0), // lower limit clipped, upper between grid points
            (0.0, 30.0, 0.1, 30.0), // the whole grid
            (0.0, 45.0, 0.1, 30.0), // upper limit clipped to the grid's end
            (1.234, 5.678, 1.234, 5.678),
            (2.0, 2.05, 2.0, 2.05), // both edges inside one grid interval
        ] {
            let got = band_integral(&f, &y, f1, f2);
            let want = exact(a, b);
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "[{f1}, {f2}]: {got} vs {want}"
            );
        }
        assert_eq!(band_integral(&f, &y, 0.0, 0.05), 0.0, "band below the grid");
        assert_eq!(
            band_integral(&f, &y, 40.0, 50.0),
            0.0,
            "band above the grid"
        );
        assert_eq!(band_integral(&f, &y, 5.0, 5.0), 0.0, "empty band");
    }

    /// The old rule stopped at the last grid point inside the band: with a constant
    /// integrand the missing part is exactly the distance to the edge.
    #[test]
    fn band_integral_reaches_the_band_edge() {
        let f = [1.0, 2.0, 4.0, 8.0];
        let y = [3.0; 4];
        assert_eq!(band_integral(&f, &y, 0.0, 5.0), 3.0 * 4.0);
        assert_eq!(band_integral(&f, &y, 1.5, 5.0), 3.0 * 3.5);
    }
}
