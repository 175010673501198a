//! Performance indexes (chapter Definitions 4.1 and 4.2, methods.md §6) and the passive
//! trade-off sweep (methods.md §7).

use std::sync::atomic::AtomicBool;

use super::alg1::{alg1_point, log_grid, sine_grid};
use super::{FR_ZDD, FR_ZDEFT, FrPoint};
use crate::model::Plant;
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

/// `∫_0^band |X|² df` by the trapezoid rule over the grid points inside `[0, band]`.
fn band_energy(points: &[FrPoint], output: usize, band_hz: f64, s: &Settings) -> f64 {
    let value = |p: &FrPoint| {
        let g = p.gain(s.estimator, output);
        match s.integrand {
            Integrand::GainSquared => g,
            Integrand::VarianceGainSquared => g * g,
        }
    };
    let inside: Vec<&FrPoint> = points.iter().filter(|p| p.f_hz <= band_hz).collect();
    inside
        .windows(2)
        .map(|w| 0.5 * (value(w[0]) + value(w[1])) * (w[1].f_hz - w[0].f_hz))
        .sum()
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
    let model = Model::passive(&format!("passive c = {c:.0}"), Plant::new(vehicle), c);
    let points = sine_grid(&settings.sine_sweep)
        .into_iter()
        .map(|f| alg1_point(&model, settings, f, cancel))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(frequency_energies(&points, settings))
}

/// `a / b`, `None` when either is missing or not finite, or the reference energy is not
/// positive.
pub fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > 0.0 => Some(a / b),
        _ => None,
    }
}
