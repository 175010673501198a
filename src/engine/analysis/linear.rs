//! What the linear quarter car says on its own, before any simulation: its modes (natural
//! frequency and damping ratio of the body and wheel-hop modes) and, for a passive damper,
//! the analytic frequency response `H(j2πf)` to overlay on Algorithm 1.

use super::modes::{Modes, modes};
use crate::model::{LinearModel, Plant};
use crate::project::study::log_grid;
use crate::project::{Damper, SineSweep, Vehicle};

/// Points of the analytic response curve over the sweep's range (log-spaced).
pub(crate) const ANALYTIC_POINTS: usize = 400;

/// The linear model's analytics of one variant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearAnalytics {
    /// Modes at the passive coefficient, or at `c_min` and at `c_max` of a semi-active
    /// damper: `(label, modes)`.
    pub modes: Vec<(&'static str, Modes)>,
    /// `H(j2πf)` of the passive linear model (end-stops and lift-off left out), on a
    /// log grid over the sweep's range; `None` for a semi-active damper.
    pub response: Option<AnalyticResponse>,
}

/// The analytic frequency response of the four outputs of `analysis::FR_OUTPUTS`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnalyticResponse {
    pub f_hz: Vec<f64>,
    /// `|H|²` (the exact variance gain), per output.
    pub gain: [Vec<f64>; 4],
    /// `arg H`, rad in (−π, π], per output.
    pub phase_rad: [Vec<f64>; 4],
}

/// The analytics of a variant with `damper` on `vehicle`; `sweep` gives the frequency range.
pub(crate) fn linear_analytics(
    vehicle: &Vehicle,
    damper: &Damper,
    sweep: &SineSweep,
) -> LinearAnalytics {
    let plant = Plant::new(vehicle);
    match *damper {
        Damper::Passive { c } => {
            let lin = LinearModel::new(&plant, c);
            let mut r = AnalyticResponse {
                f_hz: log_grid(sweep.f_min_hz, sweep.f_max_hz, ANALYTIC_POINTS),
                ..AnalyticResponse::default()
            };
            for &f in &r.f_hz {
                for (o, h) in lin.frequency_response(f).into_iter().enumerate() {
                    r.gain[o].push(h.norm_sqr());
                    r.phase_rad[o].push(h.arg());
                }
            }
            LinearAnalytics {
                modes: vec![("c", modes(&plant, c))],
                response: Some(r),
            }
        }
        Damper::SemiActive { c_min, c_max, .. } => LinearAnalytics {
            modes: vec![
                ("c_min", modes(&plant, c_min)),
                ("c_max", modes(&plant, c_max)),
            ],
            response: None,
        },
    }
}
