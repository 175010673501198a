//! Fixed-step RK4 integration of the quarter car with a sampled semi-active controller
//! (methods.md §2, §3, §9).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::{Law, Measurement};
use crate::model::Plant;
use crate::project::{Damper, Project, Variant};

/// How often (in steps) the inner loops look at the cancel flag and the state's finiteness.
pub const CHECK_EVERY: u64 = 4096;

/// Why a simulation stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(
        "simulation of variant '{variant}' diverged at t = {t_s:.4} s (non-finite state); \
         reduce dt_s or check the parameters"
    )]
    Diverged { variant: String, t_s: f64 },
    #[error("cancelled")]
    Cancelled,
}

/// Damper of a resolved model.
#[derive(Clone, Debug, PartialEq)]
pub enum DamperModel {
    Passive {
        c: f64,
    },
    SemiActive {
        c_min: f64,
        c_max: f64,
        law: Law,
        /// `2π·f_act`, 1/s; `None` for the ideal damper.
        actuator_rate: Option<f64>,
        /// Controller sample period, s; `None`: every integration step.
        controller_period_s: Option<f64>,
    },
}

/// A variant resolved against its project: the plant and the damper with every default
/// filled in. This is what the analyses simulate.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub plant: Plant,
    pub damper: DamperModel,
}

impl Model {
    /// Resolve `variant` of `project`. Fails only when the variant names a missing vehicle.
    pub fn new(project: &Project, variant: &Variant) -> Result<Model, String> {
        let vehicle = project.vehicle(&variant.vehicle).ok_or_else(|| {
            format!(
                "variant '{}' uses vehicle '{}', which is not in the project",
                variant.name, variant.vehicle
            )
        })?;
        let plant = Plant::new(vehicle);
        let damper = match &variant.damper {
            Damper::Passive { c } => DamperModel::Passive { c: *c },
            Damper::SemiActive {
                c_min,
                c_max,
                actuator_hz,
                controller_rate_hz,
                law,
            } => DamperModel::SemiActive {
                c_min: *c_min,
                c_max: *c_max,
                law: Law::resolve(law, &plant, *c_min, *c_max),
                actuator_rate: actuator_hz.map(|f| std::f64::consts::TAU * f),
                controller_period_s: controller_rate_hz.map(|f| 1.0 / f),
            },
        };
        Ok(Model {
            name: variant.name.clone(),
            plant,
            damper,
        })
    }

    /// A passive model of `plant` with damping `c`.
    pub fn passive(name: &str, plant: Plant, c: f64) -> Model {
        Model {
            name: name.to_string(),
            plant,
            damper: DamperModel::Passive { c },
        }
    }

    /// Passive damper on a linear plant: linear time-invariant.
    pub fn is_lti(&self) -> bool {
        matches!(self.damper, DamperModel::Passive { .. }) && self.plant.is_linear()
    }
}

/// Everything observable at one instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    pub t: f64,
    pub zr: f64,
    pub z: f64,
    pub z_dot: f64,
    pub z_ddot: f64,
    pub zt: f64,
    pub zt_dot: f64,
    /// Damper force `Fd = c·żdef`, N.
    pub force: f64,
    /// Damping coefficient applied, N·s/m.
    pub c: f64,
    /// Tire normal load, N.
    pub normal_load: f64,
}

impl Sample {
    pub fn zdef(&self) -> f64 {
        self.z - self.zt
    }
    pub fn zdeft(&self) -> f64 {
        self.zt - self.zr
    }
    pub fn zdef_dot(&self) -> f64 {
        self.z_dot - self.zt_dot
    }
}

/// The integrator state of one simulation run from rest.
pub struct Simulator<'a> {
    model: &'a Model,
    dt: f64,
    x: [f64; 4],
    /// Coefficient applied now (the actuator state when the damper has dynamics).
    c: f64,
    c_ref: f64,
    ctrl_every: u64,
    /// Steps until the next controller sample.
    ctrl_countdown: u64,
    step: u64,
}

impl<'a> Simulator<'a> {
    /// Start from static equilibrium at rest with time step `dt`.
    pub fn new(model: &'a Model, dt: f64) -> Simulator<'a> {
        let (c, ctrl_every) = match model.damper {
            DamperModel::Passive { c } => (c, 1),
            DamperModel::SemiActive {
                c_min,
                controller_period_s,
                ..
            } => (
                c_min,
                controller_period_s
                    .map(|p| ((p / dt).round() as u64).max(1))
                    .unwrap_or(1),
            ),
        };
        Simulator {
            model,
            dt,
            x: [0.0; 4],
            c,
            c_ref: c,
            ctrl_every,
            ctrl_countdown: 0,
            step: 0,
        }
    }

    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Advance one step; the road is `zr0` now, `zr_mid` half a step later and `zr1` at the
    /// end of the step.
    #[inline(always)]
    pub fn step(&mut self, zr0: f64, zr_mid: f64, zr1: f64) {
        let plant = &self.model.plant;
        let h = self.dt;
        let mut actuator = None;
        if let DamperModel::SemiActive {
            c_min,
            c_max,
            law,
            actuator_rate,
            ..
        } = self.model.damper
        {
            if self.ctrl_countdown == 0 {
                self.ctrl_countdown = self.ctrl_every;
                let (z_ddot, _) = plant.accelerations(&self.x, zr0, self.c);
                let m = Measurement {
                    z_dot: self.x[1],
                    zt_dot: self.x[3],
                    zdef: self.x[0] - self.x[2],
                    zdef_dot: self.x[1] - self.x[3],
                    z_ddot,
                };
                self.c_ref = law.decide(&m, c_min, c_max);
                if actuator_rate.is_none() {
                    self.c = self.c_ref;
                }
            }
            self.ctrl_countdown -= 1;
            actuator = actuator_rate;
        }
        let x = self.x;
        let f = |x: &[f64; 4], zr: f64, c: f64| {
            let (a_body, a_wheel) = plant.accelerations(x, zr, c);
            [x[1], a_body, x[3], a_wheel]
        };
        let add = |x: &[f64; 4], k: &[f64; 4], s: f64| {
            [
                x[0] + s * k[0],
                x[1] + s * k[1],
                x[2] + s * k[2],
                x[3] + s * k[3],
            ]
        };
        match actuator {
            None => {
                let c = self.c;
                let k1 = f(&x, zr0, c);
                let k2 = f(&add(&x, &k1, 0.5 * h), zr_mid, c);
                let k3 = f(&add(&x, &k2, 0.5 * h), zr_mid, c);
                let k4 = f(&add(&x, &k3, h), zr1, c);
                for i in 0..4 {
                    self.x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            Some(rate) => {
                // The coefficient is a fifth state: ċ = 2π·f_act·(c_ref - c).
                let (c0, cr) = (self.c, self.c_ref);
                let d1 = rate * (cr - c0);
                let k1 = f(&x, zr0, c0);
                let c2 = c0 + 0.5 * h * d1;
                let d2 = rate * (cr - c2);
                let k2 = f(&add(&x, &k1, 0.5 * h), zr_mid, c2);
                let c3 = c0 + 0.5 * h * d2;
                let d3 = rate * (cr - c3);
                let k3 = f(&add(&x, &k2, 0.5 * h), zr_mid, c3);
                let c4 = c0 + h * d3;
                let d4 = rate * (cr - c4);
                let k4 = f(&add(&x, &k3, h), zr1, c4);
                for i in 0..4 {
                    self.x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
                self.c = c0 + h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
            }
        }
        self.step += 1;
    }

    /// Everything observable now, for road height `zr` (the `zr1` of the last step).
    #[inline(always)]
    pub fn sample(&self, zr: f64) -> Sample {
        let plant = &self.model.plant;
        let (z_ddot, _) = plant.accelerations(&self.x, zr, self.c);
        Sample {
            t: self.time(),
            zr,
            z: self.x[0],
            z_dot: self.x[1],
            z_ddot,
            zt: self.x[2],
            zt_dot: self.x[3],
            force: self.c * (self.x[1] - self.x[3]),
            c: self.c,
            normal_load: plant.normal_load(self.x[2] - zr),
        }
    }

    /// Periodic housekeeping for long loops: cancellation and divergence.
    #[inline(always)]
    pub fn check(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if self.step % CHECK_EVERY == 0 {
            self.check_now(cancel)?;
        }
        Ok(())
    }

    /// Cancellation and divergence, now.
    pub fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if cancel.load(Ordering::Relaxed) {
            return Err(SimError::Cancelled);
        }
        if !(self.x.iter().all(|v| v.is_finite()) && self.c.is_finite()) {
            return Err(SimError::Diverged {
                variant: self.model.name.clone(),
                t_s: self.time(),
            });
        }
        Ok(())
    }
}
