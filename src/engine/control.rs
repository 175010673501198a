//! Semi-active control laws (methods.md §3), resolved to the numbers the inner loop needs.

use crate::lq::{clipped_coefficient, gain_text, lq_gain};
use crate::model::{Plant, acceleration_crossover_hz};
use crate::project::fields::num;
use crate::project::{ControlLaw, LqWeights};

/// Below this suspension velocity (m/s) the division-based laws (SH-LA, PDD) fall back to
/// `c_min`: the ratio is meaningless when `żdef` is at rounding level.
pub(crate) const MIN_DEFLECTION_RATE: f64 = 1e-9;

/// Lower search bound of the automatic SH-ADD cross-over frequency, Hz.
pub(crate) const SH_ADD_SEARCH_FROM_HZ: f64 = 0.5;

/// What a control law measures at a sample instant.
#[derive(Clone, Copy, Debug)]
pub struct Measurement {
    /// Chassis velocity `ż`.
    pub z_dot: f64,
    /// Wheel velocity `żt`.
    pub zt_dot: f64,
    /// Suspension deflection `zdef`.
    pub zdef: f64,
    /// Suspension deflection rate `żdef`.
    pub zdef_dot: f64,
    /// Tire deflection `zdeft = zt − zr`.
    pub zdeft: f64,
    /// Chassis acceleration `z̈` as an accelerometer reads it (with the coefficient applied
    /// until this instant).
    pub z_ddot: f64,
}

/// The parameters of a law as the command line's `check` lists them: the document's
/// (`doc`) and the resolved ones (`law`); `None` for a law without parameters.
pub fn parameters_text(doc: &ControlLaw, law: &Law) -> Option<String> {
    match (doc, law) {
        (ControlLaw::SkyhookLa { c_sky, .. }, Law::SkyhookLa { alpha, c_sky: cs }) => {
            Some(format!(
                "α = {}, c_sky = {} N·s/m{}",
                num(*alpha),
                num(*cs),
                if c_sky.is_none() { " (c_max)" } else { "" }
            ))
        }
        (ControlLaw::Hybrid { .. }, Law::Hybrid { beta }) => Some(format!("β = {}", num(*beta))),
        (ControlLaw::ShAdd { f_cross_hz }, Law::ShAdd { alpha }) => Some(format!(
            "f_cross = {} Hz{}",
            num(alpha / std::f64::consts::TAU),
            if f_cross_hz.is_none() {
                " (automatic)"
            } else {
                ""
            }
        )),
        (ControlLaw::Pdd, Law::Pdd { k }) => Some(format!("k = {} N/m", num(*k))),
        (ControlLaw::Lq { q_a, q_d, q_t, r }, Law::Lq { k }) => Some(format!(
            "q_a = {}, q_d = {}, q_t = {}, r = {}; {}",
            num(*q_a),
            num(*q_d),
            num(*q_t),
            num(*r),
            gain_text(k)
        )),
        _ => None,
    }
}

/// A control law with every parameter resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    Skyhook,
    SkyhookLa {
        alpha: f64,
        c_sky: f64,
    },
    Groundhook,
    Hybrid {
        beta: f64,
    },
    Add,
    /// `alpha = 2π·f_cross`, rad/s.
    ShAdd {
        alpha: f64,
    },
    /// `k`: suspension spring stiffness, N/m.
    Pdd {
        k: f64,
    },
    /// Clipped-optimal LQ: the gain `K` of `u* = −K·[zdef, ż, zdeft, żt]`
    /// (N/m, N·s/m, N/m, N·s/m).
    Lq {
        k: [f64; 4],
    },
}

impl Law {
    /// Resolve the document's law for a damper on `[c_min, c_max]` fitted to `plant`. Fails
    /// when the LQ law's Riccati equation has no usable solution for `plant`.
    pub fn resolve(law: &ControlLaw, plant: &Plant, c_min: f64, c_max: f64) -> Result<Law, String> {
        Ok(match *law {
            ControlLaw::Skyhook => Law::Skyhook,
            ControlLaw::SkyhookLa { alpha, c_sky } => Law::SkyhookLa {
                alpha,
                c_sky: c_sky.unwrap_or(c_max),
            },
            ControlLaw::Groundhook => Law::Groundhook,
            ControlLaw::Hybrid { beta } => Law::Hybrid { beta },
            ControlLaw::Add => Law::Add,
            ControlLaw::ShAdd { f_cross_hz } => {
                let f = f_cross_hz
                    .or_else(|| {
                        acceleration_crossover_hz(plant, c_min, c_max, SH_ADD_SEARCH_FROM_HZ)
                    })
                    // Without a crossing the responses never swap order: any switch point
                    // then behaves like pure skyhook at low and ADD at high frequencies.
                    .unwrap_or(plant.body_mode_hz() * 1.5);
                Law::ShAdd {
                    alpha: std::f64::consts::TAU * f,
                }
            }
            ControlLaw::Pdd => Law::Pdd { k: plant.k },
            ControlLaw::Lq { q_a, q_d, q_t, r } => Law::Lq {
                k: lq_gain(plant, &LqWeights { q_a, q_d, q_t, r })?,
            },
        })
    }

    /// Whether `decide` reads the chassis acceleration.
    pub(crate) fn uses_acceleration(&self) -> bool {
        matches!(self, Law::Add | Law::ShAdd { .. })
    }

    /// Whether the coefficient applied now shapes the motion to come beyond the state (what
    /// Algorithm 1's steady-state rule compares): when it `lags`, is held between controller
    /// samples (`sampled`), or moves the acceleration this law reads next. Otherwise the law
    /// makes it afresh from the state every step.
    pub(crate) fn coefficient_is_memory(&self, lags: bool, sampled: bool) -> bool {
        lags || sampled || self.uses_acceleration()
    }

    /// Every coefficient the law can command, when that set is finite (the two-state laws
    /// and their blend), so the integrator can precompute one step per value. The values
    /// are computed with the same expressions as `decide`, so they compare equal exactly.
    pub(crate) fn discrete_values(&self, c_min: f64, c_max: f64) -> Option<Vec<f64>> {
        match *self {
            Law::Skyhook | Law::Groundhook | Law::Add | Law::ShAdd { .. } => {
                Some(vec![c_min, c_max])
            }
            Law::Hybrid { beta } => {
                let mut v = Vec::new();
                for sh in [c_min, c_max] {
                    for gh in [c_min, c_max] {
                        let c = beta * sh + (1.0 - beta) * gh;
                        if !v.contains(&c) {
                            v.push(c);
                        }
                    }
                }
                Some(v)
            }
            Law::SkyhookLa { .. } | Law::Pdd { .. } | Law::Lq { .. } => None,
        }
    }

    /// Reference coefficient in `[c_min, c_max]`.
    #[inline(always)]
    pub fn decide(&self, m: &Measurement, c_min: f64, c_max: f64) -> f64 {
        let two_state = |on: bool| if on { c_max } else { c_min };
        let skyhook = || two_state(m.z_dot * m.zdef_dot > 0.0);
        let groundhook = || two_state(-m.zt_dot * m.zdef_dot > 0.0);
        let add = || two_state(m.z_ddot * m.zdef_dot > 0.0);
        let clamp = |c: f64| c.clamp(c_min, c_max);
        match *self {
            Law::Skyhook => skyhook(),
            Law::SkyhookLa { alpha, c_sky } => {
                if m.z_dot * m.zdef_dot > 0.0 && m.zdef_dot.abs() > MIN_DEFLECTION_RATE {
                    clamp(
                        (alpha * c_sky * m.z_dot + (1.0 - alpha) * c_sky * m.zdef_dot) / m.zdef_dot,
                    )
                } else {
                    c_min
                }
            }
            Law::Groundhook => groundhook(),
            Law::Hybrid { beta } => beta * skyhook() + (1.0 - beta) * groundhook(),
            Law::Add => add(),
            Law::ShAdd { alpha } => {
                if m.z_ddot * m.z_ddot - alpha * alpha * m.z_dot * m.z_dot <= 0.0 {
                    skyhook()
                } else {
                    add()
                }
            }
            Law::Pdd { k } => {
                if m.zdef_dot.abs() > MIN_DEFLECTION_RATE {
                    clamp(-k * m.zdef / m.zdef_dot)
                } else {
                    c_min
                }
            }
            Law::Lq { k } => clipped_coefficient(
                &k,
                &[m.zdef, m.z_dot, m.zdeft, m.zt_dot],
                m.zdef_dot,
                c_min,
                c_max,
            ),
        }
    }
}
