//! The three specification checks of the chapter (§4.1, methods.md §8).

use super::timetest::TimeSummary;
use super::{FR_Z, FrPoint};
use crate::project::{Settings, Vehicle};

/// Largest road amplitude for which the comfort check applies, m.
pub(crate) const COMFORT_CHECK_MAX_AMPLITUDE_M: f64 = 0.03;
/// Limit of the chassis displacement gain between 1 and 5 Hz.
pub(crate) const COMFORT_GAIN_LIMIT: f64 = 1.8;

/// Outcome of one check.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// `comfort`, `road-holding` or `stroke`.
    pub name: &'static str,
    /// What was measured (see `description`).
    pub value: f64,
    pub limit: f64,
    pub pass: bool,
    /// False when the results do not allow the check (`value` is NaN, `pass` false and
    /// `description` says why).
    pub applicable: bool,
    /// What `value` and `limit` are.
    pub description: String,
    /// Unit of `value` and `limit` (empty for ratios).
    pub unit: &'static str,
    /// How far the check passes (positive) or fails (negative), as a fraction: of the limit
    /// for the comfort gain, of the static tire load for the normal load (`1 − kt·max|zdeft| /
    /// static load`, negative when the wheel leaves the road), of the free stroke
    /// for the stroke. NaN when not applicable. Tells variants apart when all fail.
    pub margin: f64,
}

/// The checks that the available results allow:
/// - comfort: max `sqrt(F_z)` over 1–5 Hz (Algorithm 1, `A <= 3 cm`) below 1.8;
/// - road holding: the tire keeps contact in the time tests (`min Fn > 0`);
/// - stroke: `zdef` stays inside the free stroke in the time tests (the value is the
///   largest fraction of the available stroke used, limit 1).
pub fn checks(
    vehicle: &Vehicle,
    settings: &Settings,
    alg1: Option<&[FrPoint]>,
    time_tests: &[&TimeSummary],
) -> Vec<Check> {
    let mut out = Vec::new();
    if let Some(points) = alg1 {
        let description = "largest chassis displacement gain |z/zr| on the Algorithm 1 grid \
                           points between 1 and 5 Hz";
        let not_applicable = |why: &str| Check {
            name: "comfort",
            value: f64::NAN,
            limit: COMFORT_GAIN_LIMIT,
            pass: false,
            applicable: false,
            description: format!("not applicable: {why}"),
            unit: "",
            margin: f64::NAN,
        };
        let gains: Vec<f64> = points
            .iter()
            .filter(|p| (1.0..=5.0).contains(&p.f_hz))
            .map(|p| p.gain(settings.estimator, FR_Z).sqrt())
            .collect();
        let amplitude = settings.sine_sweep.amplitude_m;
        out.push(if amplitude > COMFORT_CHECK_MAX_AMPLITUDE_M {
            not_applicable(&format!(
                "the sine amplitude {amplitude} m exceeds the 0.03 m the specification is for"
            ))
        } else if gains.is_empty() {
            not_applicable("no Algorithm 1 grid point lies between 1 and 5 Hz")
        } else if gains.iter().any(|g| !g.is_finite()) {
            not_applicable("a gain between 1 and 5 Hz is not finite")
        } else {
            let peak = gains.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            Check {
                name: "comfort",
                value: peak,
                limit: COMFORT_GAIN_LIMIT,
                pass: peak < COMFORT_GAIN_LIMIT,
                applicable: true,
                description: description.into(),
                unit: "",
                margin: (COMFORT_GAIN_LIMIT - peak) / COMFORT_GAIN_LIMIT,
            }
        });
    }
    if !time_tests.is_empty() {
        // With lift-off the load stops at zero, which cannot tell a wheel that just leaves
        // the road from one that flies: the margin is the load the tire spring would carry
        // at the largest tire deflection, relative to the static load.
        // A half car's checks are its front corner's.
        let static_load = crate::halfcar::HalfPlant::new(vehicle).map_or_else(
            || crate::model::Plant::new(vehicle).static_load,
            |h| h.corners[h.corner].static_load,
        );
        let load_margin = time_tests
            .iter()
            .filter_map(|s| s.peak_of(crate::analysis::Signal::Zdeft))
            .map(|zdeft| 1.0 - vehicle.k_tire_n_per_m * zdeft / static_load)
            .fold(f64::INFINITY, f64::min);
        let min_fn = time_tests
            .iter()
            .map(|s| s.min_fn_n)
            .fold(f64::INFINITY, f64::min);
        out.push(Check {
            name: "road-holding",
            value: min_fn,
            limit: 0.0,
            pass: min_fn > 0.0,
            applicable: true,
            description: "smallest tire normal load in the time tests, N (must stay above 0)"
                .into(),
            unit: "N",
            margin: load_margin,
        });
        let used = time_tests
            .iter()
            .map(|s| (s.zdef_max_m / vehicle.stroke_max_m).max(s.zdef_min_m / vehicle.stroke_min_m))
            .fold(f64::NEG_INFINITY, f64::max);
        out.push(Check {
            name: "stroke",
            value: used,
            limit: 1.0,
            pass: used <= 1.0,
            applicable: true,
            description: "largest fraction of the free stroke used in the time tests".into(),
            unit: "",
            margin: 1.0 - used,
        });
    }
    out
}
