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
    /// A half car's modes (heave, pitch, both wheel hops, with the body's node), by the
    /// same labels as `modes`; empty for a quarter car.
    pub half_modes: Vec<(&'static str, Vec<crate::halfcar::HalfMode>)>,
    /// A passive half car's response of the corner a run does not report (the same four
    /// channels, the comfort acceleration the reported point's) and, in every channel's
    /// place, of the pitch acceleration `θ̈/zr`; `None` otherwise.
    pub half_response: Option<Box<[AnalyticResponse; 2]>>,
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

/// The coefficients of a damper its modes are reported at: `c`, or `c_min` and `c_max`.
fn damper_points(d: &Damper) -> Vec<(&'static str, f64)> {
    match *d {
        Damper::Passive { c } => vec![("c", c)],
        Damper::SemiActive { c_min, c_max, .. } => vec![("c_min", c_min), ("c_max", c_max)],
    }
}

/// A half car's analytics, on the front corner's channels as a run reports it (the body at
/// the front axle, the comfort acceleration, the front tire and suspension deflections; the
/// response to the front road with the rear `(a+b)/v` later): the modes at each damper's
/// `c` (or `c_min`, `c_max`, both axles together), the heave mode as the body's and the
/// front hop as the wheel's, and, with both dampers passive, `H(j2πf)`.
fn half_analytics(
    plant: &crate::halfcar::HalfPlant,
    front: &Damper,
    rear: &Damper,
    sweep: &SineSweep,
    speed_m_s: f64,
) -> LinearAnalytics {
    use crate::halfcar::{HalfModeKind, HalfOutput};
    let (f, r) = (damper_points(front), damper_points(rear));
    let mut out = LinearAnalytics::default();
    for (k, &(label, cf)) in f.iter().enumerate() {
        let cr = r.get(k).or(r.first()).map_or(cf, |p| p.1);
        let ms = crate::halfcar::modes(plant, [cf, cr]);
        let pick = |kind: HalfModeKind| {
            ms.iter().find(|m| m.kind == kind).map_or(
                super::modes::Mode {
                    f_n_hz: f64::NAN,
                    zeta: f64::NAN,
                },
                |m| super::modes::Mode {
                    f_n_hz: m.f_n_hz,
                    zeta: m.zeta,
                },
            )
        };
        out.modes.push((
            label,
            Modes {
                c: cf,
                body: pick(HalfModeKind::Heave),
                wheel_hop: pick(HalfModeKind::WheelHop(plant.corner)),
            },
        ));
        out.half_modes.push((label, ms));
    }
    if let (Damper::Passive { c: cf }, Damper::Passive { c: cr }) = (front, rear) {
        let lin = plant.linear([*cf, *cr]);
        let comfort = match plant.comfort_at {
            crate::project::ComfortPoint::Seat => HalfOutput::SeatAcc,
            crate::project::ComfortPoint::Heave => HalfOutput::HeaveAcc,
        };
        let tau = plant.delay_s(speed_m_s);
        let response = |outs: [HalfOutput; 4]| {
            let mut resp = AnalyticResponse {
                f_hz: log_grid(sweep.f_min_hz, sweep.f_max_hz, ANALYTIC_POINTS),
                ..AnalyticResponse::default()
            };
            for k in 0..resp.f_hz.len() {
                let f = resp.f_hz[k];
                for (o, h) in lin.response(f, tau, &outs).into_iter().enumerate() {
                    resp.gain[o].push(h.norm_sqr());
                    resp.phase_rad[o].push(h.arg());
                }
            }
            resp
        };
        let corner = |i: usize| {
            [
                HalfOutput::Body(i),
                comfort,
                HalfOutput::TireDeflection(i),
                HalfOutput::Deflection(i),
            ]
        };
        let i = plant.corner;
        out.response = Some(response(corner(i)));
        out.half_response = Some(Box::new([
            response(corner(1 - i)),
            response([HalfOutput::PitchAcc; 4]),
        ]));
    }
    out
}

/// The analytics of a variant with `damper` (and a half car's `rear` damper, `None`: the
/// same) on `vehicle`; `sweep` gives the frequency range, `speed_m_s` a half car's delay.
pub(crate) fn linear_analytics(
    vehicle: &Vehicle,
    damper: &Damper,
    rear: Option<&Damper>,
    sweep: &SineSweep,
    speed_m_s: f64,
) -> LinearAnalytics {
    if let Some(half) = crate::halfcar::HalfPlant::new(vehicle) {
        return half_analytics(&half, damper, rear.unwrap_or(damper), sweep, speed_m_s);
    }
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
                ..LinearAnalytics::default()
            }
        }
        Damper::SemiActive { c_min, c_max, .. } => LinearAnalytics {
            modes: vec![
                ("c_min", modes(&plant, c_min)),
                ("c_max", modes(&plant, c_max)),
            ],
            ..LinearAnalytics::default()
        },
    }
}
