//! Time simulation of a half car: classical RK4 on the eight states, each corner's damper
//! decided by its own law from its own corner's signals (decentralised control), the rear
//! road the front's delayed by the wheelbase over the speed.

use std::sync::atomic::{AtomicBool, Ordering};

use super::{FRONT, HalfPlant, REAR};
use crate::control::{Law, Measurement};
use crate::model::Plant;
use crate::project::{BumpTest, Damper, Project, Variant};
use crate::road::bump_height;
use crate::sim::SimError;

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
    },
}

impl CornerDamper {
    /// `damper` on the quarter car `corner` (its law's parameters resolved there).
    /// Refuses what a half car does not have yet: an MR damper, the LQ law.
    fn resolve(damper: &Damper, corner: &Plant, which: &str) -> Result<CornerDamper, String> {
        Ok(match damper {
            Damper::Passive { c } => CornerDamper::Passive { c: *c },
            Damper::SemiActive { mr: Some(_), .. } => {
                return Err(format!(
                    "the {which} damper is an MR damper, which a half car does not take yet"
                ));
            }
            Damper::SemiActive {
                law: crate::project::ControlLaw::Lq { .. },
                ..
            } => {
                return Err(format!(
                    "the {which} damper's law is LQ, which a half car does not take yet"
                ));
            }
            Damper::SemiActive {
                c_min,
                c_max,
                actuator_hz,
                controller_rate_hz,
                law,
                mr: None,
            } => CornerDamper::SemiActive {
                c_min: *c_min,
                c_max: *c_max,
                law: Law::resolve(law, corner, *c_min, *c_max)?,
                actuator_rate: actuator_hz.map(|f| std::f64::consts::TAU * f),
                controller_period_s: controller_rate_hz.map(|f| 1.0 / f),
            },
        })
    }

    /// The coefficient a damper starts with (`c_min` for a semi-active one).
    fn initial(&self) -> f64 {
        match *self {
            CornerDamper::Passive { c } => c,
            CornerDamper::SemiActive { c_min, .. } => c_min,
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
        let rear = variant.rear_damper.as_ref().unwrap_or(&variant.damper);
        let front = CornerDamper::resolve(&variant.damper, &plant.corners[FRONT], "front")
            .map_err(|e| format!("variant '{}': {e}", variant.name))?;
        let rear = CornerDamper::resolve(rear, &plant.corners[REAR], "rear")
            .map_err(|e| format!("variant '{}': {e}", variant.name))?;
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

/// The road under the front wheel as a function of time; the rear wheel reads it `delay`
/// earlier.
#[derive(Clone, Debug)]
pub enum Track {
    /// `A·sin(2πft)` from `t = 0`, flat before.
    Sine { amplitude_m: f64, f_hz: f64 },
    /// The chapter's raised-cosine bump.
    Bump(BumpTest),
    /// Samples every `dt` from `t = 0`, linearly interpolated between them: flat before
    /// the first and after the last, or (`periodic`) the record repeated.
    Samples {
        dt: f64,
        heights: Vec<f64>,
        periodic: bool,
    },
}

impl Track {
    /// Height at time `t`, m.
    #[inline]
    pub fn height(&self, t: f64) -> f64 {
        match self {
            Track::Sine { amplitude_m, f_hz } => {
                if t <= 0.0 {
                    0.0
                } else {
                    amplitude_m * (std::f64::consts::TAU * f_hz * t).sin()
                }
            }
            Track::Bump(b) => bump_height(b, t),
            Track::Samples {
                dt,
                heights,
                periodic,
            } => {
                let n = heights.len();
                if n == 0 {
                    return 0.0;
                }
                let mut p = t / dt;
                if *periodic {
                    p = p.rem_euclid(n as f64);
                } else if p <= 0.0 {
                    return if p == 0.0 { heights[0] } else { 0.0 };
                } else if p >= (n - 1) as f64 {
                    return if p == (n - 1) as f64 {
                        heights[n - 1]
                    } else {
                        0.0
                    };
                }
                let k = (p.floor() as usize).min(n - 1);
                let frac = p - k as f64;
                let next = if k + 1 < n {
                    heights[k + 1]
                } else {
                    heights[0]
                };
                heights[k] + frac * (next - heights[k])
            }
        }
    }
}

/// Everything observable of a half car at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HalfSample {
    pub t: f64,
    /// Road under the front and the rear wheel, m.
    pub zr: [f64; 2],
    /// Heave `z`, m, and pitch `θ`, rad.
    pub z: f64,
    pub theta: f64,
    /// Heave and pitch accelerations, m/s² and rad/s².
    pub z_ddot: f64,
    pub theta_ddot: f64,
    /// Seat-point acceleration, m/s².
    pub seat_ddot: f64,
    /// Suspension and tire deflection per corner, m.
    pub zdef: [f64; 2],
    pub zdeft: [f64; 2],
    /// Tire normal load per corner, N (static load included; not below zero with lift-off).
    pub load: [f64; 2],
    /// Damper force per corner, N, and its coefficient, N·s/m.
    pub force: [f64; 2],
    pub c: [f64; 2],
}

/// The RK4 step of the linear half car at fixed coefficients as the affine map it is:
/// `x' = P·x + Q·[zr_f0, zr_fm, zr_f1, zr_r0, zr_rm, zr_r1]`, its columns built by applying
/// the RK4 step itself to unit vectors (the same integrator, 14 columns of multiply-adds
/// instead of four right-hand sides).
struct StepMap {
    c: [f64; 2],
    cols: [[f64; 8]; 14],
}

/// Most coefficient pairs a simulator keeps maps for (a two-state law per corner has 4,
/// the hybrid blend 16).
const MAX_MAPS: usize = 16;

/// A half car being simulated from static equilibrium at rest.
pub struct HalfSimulator<'a> {
    model: &'a HalfModel,
    dt: f64,
    x: [f64; 8],
    /// Coefficient applied now and commanded, per corner.
    c: [f64; 2],
    c_ref: [f64; 2],
    ctrl_samples: [u64; 2],
    step: u64,
    /// Whether the step is an affine map of the state (a linear plant, coefficients from a
    /// finite set, no actuator lag), and the maps built so far.
    mapped: bool,
    maps: Vec<StepMap>,
    current: Option<usize>,
}

/// Every how many steps `check` looks for cancellation and divergence.
const CHECK_EVERY: u64 = 4096;

impl<'a> HalfSimulator<'a> {
    pub fn new(model: &'a HalfModel, dt: f64) -> HalfSimulator<'a> {
        let c = [model.dampers[0].initial(), model.dampers[1].initial()];
        let finite = model.dampers.iter().all(|d| match d {
            CornerDamper::Passive { .. } => true,
            CornerDamper::SemiActive {
                c_min,
                c_max,
                law,
                actuator_rate,
                ..
            } => actuator_rate.is_none() && law.discrete_values(*c_min, *c_max).is_some(),
        });
        HalfSimulator {
            model,
            dt,
            x: [0.0; 8],
            c,
            c_ref: c,
            ctrl_samples: [0; 2],
            step: 0,
            mapped: finite && model.plant.is_linear(),
            maps: Vec::new(),
            current: None,
        }
    }

    /// The map of the coefficients applied now, built on first use.
    fn map_index(&mut self) -> Option<usize> {
        if let Some(i) = self.current
            && self.maps[i].c == self.c
        {
            return Some(i);
        }
        let i = match self.maps.iter().position(|m| m.c == self.c) {
            Some(i) => i,
            None if self.maps.len() < MAX_MAPS => {
                let c = self.c;
                let unit =
                    |k: usize| -> [f64; 8] { std::array::from_fn(|j| (j == k) as u8 as f64) };
                let road = |k: usize| -> ([f64; 3], [f64; 3]) {
                    let mut f = [0.0; 3];
                    let mut r = [0.0; 3];
                    if k < 3 {
                        f[k] = 1.0;
                    } else {
                        r[k - 3] = 1.0;
                    }
                    (f, r)
                };
                let cols = std::array::from_fn(|k| {
                    if k < 8 {
                        self.rk4(&unit(k), c, [0.0; 3], [0.0; 3]).0
                    } else {
                        let (f, r) = road(k - 8);
                        self.rk4(&[0.0; 8], c, f, r).0
                    }
                });
                self.maps.push(StepMap { c, cols });
                self.maps.len() - 1
            }
            None => return None,
        };
        self.current = Some(i);
        Some(i)
    }

    /// One RK4 step from `x` with the coefficients `c0` (moving towards `c_ref` at the
    /// actuators' rates): the state and the coefficients at its end.
    #[inline(always)]
    fn rk4(
        &self,
        x: &[f64; 8],
        c0: [f64; 2],
        front: [f64; 3],
        rear: [f64; 3],
    ) -> ([f64; 8], [f64; 2]) {
        let h = self.dt;
        let rate = [0, 1].map(|i| match self.model.dampers[i] {
            CornerDamper::SemiActive {
                actuator_rate: Some(r),
                ..
            } => r,
            _ => 0.0,
        });
        let cr = self.c_ref;
        let dc = |c: [f64; 2]| [0, 1].map(|i| rate[i] * (cr[i] - c[i]));
        let add = |x: &[f64; 8], k: &[f64; 8], s: f64| std::array::from_fn(|j| x[j] + s * k[j]);
        let addc = |c: [f64; 2], d: [f64; 2], s: f64| [c[0] + s * d[0], c[1] + s * d[1]];
        let road = |k: usize| [front[k], rear[k]];
        let d1 = dc(c0);
        let k1 = self.derivative(x, road(0), c0);
        let c2 = addc(c0, d1, 0.5 * h);
        let d2 = dc(c2);
        let k2 = self.derivative(&add(x, &k1, 0.5 * h), road(1), c2);
        let c3 = addc(c0, d2, 0.5 * h);
        let d3 = dc(c3);
        let k3 = self.derivative(&add(x, &k2, 0.5 * h), road(1), c3);
        let c4 = addc(c0, d3, h);
        let d4 = dc(c4);
        let k4 = self.derivative(&add(x, &k3, h), road(2), c4);
        (
            std::array::from_fn(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])),
            [0, 1].map(|i| c0[i] + h / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i])),
        )
    }

    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn state(&self) -> [f64; 8] {
        self.x
    }

    /// The body's acceleration at corner `i` (heave and pitch at its arm) and the
    /// derivative, for the roads `zr` and the coefficients `c`.
    fn derivative(&self, x: &[f64; 8], zr: [f64; 2], c: [f64; 2]) -> [f64; 8] {
        let p = &self.model.plant;
        let fd = [0, 1].map(|i| c[i] * p.deflection(x, i).1);
        p.derivative(x, zr, fd)
    }

    /// The sampled controllers: each corner's law decides from its own corner.
    fn control(&mut self, zr: [f64; 2]) {
        let p = &self.model.plant;
        let mut acc = None;
        for i in 0..2 {
            let CornerDamper::SemiActive {
                c_min,
                c_max,
                law,
                actuator_rate,
                controller_period_s,
            } = self.model.dampers[i]
            else {
                continue;
            };
            let due = match controller_period_s {
                None => true,
                Some(per) => {
                    self.step as f64 * self.dt >= self.ctrl_samples[i] as f64 * per - 0.5 * self.dt
                }
            };
            if !due {
                continue;
            }
            self.ctrl_samples[i] += 1;
            let x = &self.x;
            let s = p.arm(i);
            let (zdef, zdef_dot) = p.deflection(x, i);
            let z_ddot = if law.uses_acceleration() {
                let d = *acc.get_or_insert_with(|| self.derivative(x, zr, self.c));
                d[4] - s * d[5]
            } else {
                0.0
            };
            let m = Measurement {
                z_dot: x[4] - s * x[5],
                zt_dot: x[6 + i],
                zdef,
                zdef_dot,
                zdeft: x[2 + i] - zr[i],
                z_ddot,
            };
            let c_ref = law.decide(&m, c_min, c_max);
            self.c_ref[i] = c_ref;
            if actuator_rate.is_none() {
                self.c[i] = c_ref;
            }
        }
    }

    /// Advance one step; `front` and `rear` are each road's height at the start, middle
    /// and end of the step.
    #[inline]
    pub fn step(&mut self, front: [f64; 3], rear: [f64; 3]) {
        self.control([front[0], rear[0]]);
        let mapped = if self.mapped { self.map_index() } else { None };
        match mapped {
            Some(i) => {
                let m = &self.maps[i].cols;
                let u = [front[0], front[1], front[2], rear[0], rear[1], rear[2]];
                let mut y = [0.0; 8];
                for (k, col) in m.iter().enumerate() {
                    let v = if k < 8 { self.x[k] } else { u[k - 8] };
                    for j in 0..8 {
                        y[j] += col[j] * v;
                    }
                }
                self.x = y;
            }
            None => {
                (self.x, self.c) = self.rk4(&self.x, self.c, front, rear);
            }
        }
        self.step += 1;
    }

    /// Everything observable now, for the roads `zr` under the two wheels.
    pub fn sample(&self, zr: [f64; 2]) -> HalfSample {
        let p = &self.model.plant;
        let x = &self.x;
        let d = self.derivative(x, zr, self.c);
        let zdef = [0, 1].map(|i| p.deflection(x, i).0);
        let zdeft = [0, 1].map(|i| x[2 + i] - zr[i]);
        HalfSample {
            t: self.time(),
            zr,
            z: x[0],
            theta: x[1],
            z_ddot: d[4],
            theta_ddot: d[5],
            seat_ddot: d[4] - p.seat_x * d[5],
            zdef,
            zdeft,
            load: [0, 1].map(|i| p.corners[i].normal_load(zdeft[i])),
            force: [0, 1].map(|i| self.c[i] * p.deflection(x, i).1),
            c: self.c,
        }
    }

    /// Cancellation and divergence, every few thousand steps.
    pub fn check(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if !self.step.is_multiple_of(CHECK_EVERY) {
            return Ok(());
        }
        if cancel.load(Ordering::Relaxed) {
            return Err(SimError::Cancelled);
        }
        if !self.x.iter().chain(&self.c).all(|v| v.is_finite()) {
            return Err(SimError::Diverged {
                variant: self.model.name.clone(),
                t_s: self.time(),
                during: String::new(),
            });
        }
        Ok(())
    }
}

/// Drive `model` over `track` at `speed_m_s` (the rear wheel `(a+b)/v` behind) for `steps`
/// steps of `dt`, calling `each` with every sample from `t = 0` on (`steps + 1` of them).
pub fn drive(
    model: &HalfModel,
    track: &Track,
    speed_m_s: f64,
    dt: f64,
    steps: u64,
    cancel: &AtomicBool,
    mut each: impl FnMut(&HalfSample),
) -> Result<(), SimError> {
    let tau = model.plant.delay_s(speed_m_s);
    let mut sim = HalfSimulator::new(model, dt);
    let at = |t: f64| [track.height(t), track.height(t - tau)];
    each(&sim.sample(at(0.0)));
    for k in 0..steps {
        let t = k as f64 * dt;
        let (a, m, b) = (at(t), at(t + 0.5 * dt), at(t + dt));
        sim.step([a[0], m[0], b[0]], [a[1], m[1], b[1]]);
        sim.check(cancel)?;
        each(&sim.sample(b));
    }
    Ok(())
}
