//! A half-car variant resolved against its project: the plant and a damper per axle.

use super::{FRONT, HalfPlant, REAR};
use crate::control::Law;
use crate::model::Plant;
use crate::project::{Damper, Project, Variant};

/// One corner's damper, resolved.
#[derive(Clone, Debug, PartialEq)]
pub enum CornerDamper {
    Passive {
        c: f64,
    },
    SemiActive {
        c_min: f64,
        c_max: f64,
        law: Law,
        /// `2π·f_act`, 1/s; `None`: the ideal damper.
        actuator_rate: Option<f64>,
        /// Controller sample period, s; `None`: every step.
        controller_period_s: Option<f64>,
        /// The LQ law's gain row of this corner on the half car's whole state
        /// ([`super::lq::lq_state`]); `None` for the other laws.
        lq_row: Option<[f64; 8]>,
        /// An MR damper driven through the command mapping, resolved on this corner's
        /// masses (its own voltage lag; then `actuator_rate` is `None`).
        mr: Option<Box<crate::mr::MrResolved>>,
    },
}

impl CornerDamper {
    /// `damper` on the quarter car `corner` (its law's parameters resolved there; the LQ
    /// law's gain is the half car's, set by [`HalfModel::on_plant`]). An MR damper has its
    /// own voltage lag: it refuses an actuator lag.
    pub(crate) fn resolve(
        damper: &Damper,
        corner: &Plant,
        which: &str,
    ) -> Result<CornerDamper, String> {
        Ok(match damper {
            Damper::Passive { c } => CornerDamper::Passive { c: *c },
            Damper::SemiActive {
                mr: Some(_),
                actuator_hz: Some(_),
                ..
            } => {
                return Err(format!(
                    "the {which} damper is an MR damper, which has its own voltage lag (η); \
                     its actuator_hz must be None"
                ));
            }
            Damper::SemiActive {
                c_min,
                c_max,
                actuator_hz,
                controller_rate_hz,
                law,
                mr,
            } => CornerDamper::SemiActive {
                c_min: *c_min,
                c_max: *c_max,
                law: match law {
                    // Its gain is the half car's whole-state one.
                    crate::project::ControlLaw::Lq { .. } => Law::Lq { k: [0.0; 4] },
                    _ => Law::resolve(law, corner, *c_min, *c_max)?,
                },
                actuator_rate: actuator_hz.map(|f| std::f64::consts::TAU * f),
                controller_period_s: controller_rate_hz.map(|f| 1.0 / f),
                lq_row: None,
                mr: mr
                    .as_ref()
                    .map(|d| Box::new(crate::mr::MrResolved::new(d, corner))),
            },
        })
    }

    /// The coefficient a damper starts with (`c_min` for a semi-active one).
    pub fn initial(&self) -> f64 {
        match *self {
            CornerDamper::Passive { c } => c,
            CornerDamper::SemiActive { c_min, .. } => c_min,
        }
    }

    /// The MR damper, if this corner has one.
    pub fn mr(&self) -> Option<&crate::mr::MrResolved> {
        match self {
            CornerDamper::SemiActive { mr, .. } => mr.as_deref(),
            CornerDamper::Passive { .. } => None,
        }
    }
}

/// A half-car variant resolved against its project.
#[derive(Clone, Debug)]
pub struct HalfModel {
    pub name: String,
    pub plant: HalfPlant,
    /// Front and rear damper.
    pub dampers: [CornerDamper; 2],
}

impl HalfModel {
    /// Resolve `variant` of `project`; fails when its vehicle is missing or is not a half
    /// car, or a damper is one a half car does not take.
    pub fn new(project: &Project, variant: &Variant) -> Result<HalfModel, String> {
        let vehicle = project.vehicle(&variant.vehicle).ok_or_else(|| {
            format!(
                "variant '{}' uses vehicle '{}', which is not in the project",
                variant.name, variant.vehicle
            )
        })?;
        let plant = HalfPlant::new(vehicle).ok_or_else(|| {
            format!(
                "variant '{}': vehicle '{}' is a quarter car",
                variant.name, variant.vehicle
            )
        })?;
        HalfModel::on_plant(variant, plant)
    }

    /// Resolve `variant`'s dampers on the half car `plant`.
    pub fn on_plant(variant: &Variant, plant: HalfPlant) -> Result<HalfModel, String> {
        let rear_doc = variant.rear_damper.as_ref().unwrap_or(&variant.damper);
        let mut front = CornerDamper::resolve(&variant.damper, &plant.corners[FRONT], "front")
            .map_err(|e| format!("variant '{}': {e}", variant.name))?;
        let mut rear = CornerDamper::resolve(rear_doc, &plant.corners[REAR], "rear")
            .map_err(|e| format!("variant '{}': {e}", variant.name))?;
        // The LQ law is one controller of the whole half car: both dampers or neither.
        let weights = |d: &Damper| match d {
            Damper::SemiActive {
                law: crate::project::ControlLaw::Lq { q_a, q_d, q_t, r },
                ..
            } => Some(crate::project::LqWeights {
                q_a: *q_a,
                q_d: *q_d,
                q_t: *q_t,
                r: *r,
            }),
            _ => None,
        };
        match (weights(&variant.damper), weights(rear_doc)) {
            (None, None) => {}
            (Some(w), Some(_)) => {
                let k = super::lq::half_lq_gain(&plant, &w)
                    .map_err(|e| format!("variant '{}': LQ on the half car: {e}", variant.name))?;
                for (d, row) in [(&mut front, k[FRONT]), (&mut rear, k[REAR])] {
                    if let CornerDamper::SemiActive { lq_row, .. } = d {
                        *lq_row = Some(row);
                    }
                }
            }
            _ => {
                return Err(format!(
                    "variant '{}': the LQ law controls the whole half car: both dampers take \
                     it (the front's weights) or neither",
                    variant.name
                ));
            }
        }
        Ok(HalfModel {
            name: variant.name.clone(),
            plant,
            dampers: [front, rear],
        })
    }

    /// A passive half car with damping `c` per corner.
    pub fn passive(name: &str, plant: HalfPlant, c: [f64; 2]) -> HalfModel {
        HalfModel {
            name: name.to_string(),
            plant,
            dampers: c.map(|c| CornerDamper::Passive { c }),
        }
    }
}
