//! Time simulation of a half car (halfcar.md): classical RK4 on the eight states (or its
//! affine map at fixed coefficients), each corner's damper decided by its own law from its
//! own corner's signals (decentralised control), the rear road the front's delayed by the
//! wheelbase over the speed; and its Algorithm 1 and RMS values.

use std::f64::consts::TAU;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Complex;

use crate::analysis::sweep::{Steady, Window, count_steps, settle_periods, steps_per_period};
use crate::control::Measurement;
use crate::halfcar::HalfOutput;
use crate::halfcar::model::{CornerDamper, HalfModel};
use crate::project::{BumpTest, SineSweep};
use crate::road::bump_height;
use crate::sim::SimError;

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

/// The clipped coefficient of one corner's LQ force `u* = −row·x`: `u*/żdef` clamped to
/// `[c_min, c_max]` when positive, `c_min` otherwise or when `|żdef|` is below
/// [`crate::lq::LQ_MIN_DEFLECTION_RATE`] (a semi-active damper cannot push).
#[inline(always)]
fn lq_coefficient(row: &[f64; 8], x: &[f64; 8], zdef_dot: f64, c_min: f64, c_max: f64) -> f64 {
    if zdef_dot.is_nan() || zdef_dot.abs() < crate::lq::LQ_MIN_DEFLECTION_RATE {
        return c_min;
    }
    let u: f64 = -row.iter().zip(x).map(|(k, v)| k * v).sum::<f64>();
    let c = u / zdef_dot;
    if c > 0.0 {
        c.max(c_min).min(c_max)
    } else {
        c_min
    }
}

/// The RK4 step of the linear half car at fixed coefficients as the affine map it is:
/// `x' = P·x + Q·[zr_f0, zr_fm, zr_f1, zr_r0, zr_rm, zr_r1]`, its columns built by applying
/// the RK4 step itself to unit vectors (the same integrator, 14 columns of multiply-adds
/// instead of four right-hand sides).
struct StepMap {
    c: [f64; 2],
    cols: [[f64; 8]; 14],
    /// The body's acceleration at each corner (what ADD's accelerometer reads), the
    /// comfort acceleration and the pitch acceleration, each a linear function of
    /// `[x; zr_f, zr_r]` at these coefficients.
    acc: [[f64; 10]; 4],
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
    /// The MR dampers' states `[y, z, u]` and command voltages per corner (unused at a
    /// corner without one), their motion-independent sub-step counts, and the sub-steps
    /// taken so far.
    mr_states: [crate::mr::MrStates; 2],
    volts: [f64; 2],
    mr_base: [u32; 2],
    has_mr: bool,
    mr_substeps: u64,
    /// Each corner's law commands a finite set of coefficients.
    discrete: [bool; 2],
}

/// Every how many steps `check` looks for cancellation and divergence.
const CHECK_EVERY: u64 = 4096;

impl<'a> HalfSimulator<'a> {
    pub fn new(model: &'a HalfModel, dt: f64) -> HalfSimulator<'a> {
        let c = [model.dampers[0].initial(), model.dampers[1].initial()];
        let finite = model.dampers.iter().all(|d| match d {
            CornerDamper::Passive { .. } => true,
            CornerDamper::SemiActive {
                actuator_rate, mr, ..
            } => actuator_rate.is_none() && mr.is_none(),
        });
        let mr_base = pair(|i| {
            model.dampers[i]
                .mr()
                .map_or(0, |m: &crate::mr::MrResolved| m.base_substeps(dt))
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
            mr_states: [[0.0; 3]; 2],
            volts: [0.0; 2],
            mr_base,
            has_mr: model.dampers.iter().any(|d| d.mr().is_some()),
            mr_substeps: 0,
            discrete: pair(|i| match &model.dampers[i] {
                CornerDamper::Passive { .. } => true,
                CornerDamper::SemiActive {
                    c_min, c_max, law, ..
                } => law.discrete_values(*c_min, *c_max).is_some(),
            }),
        }
    }

    /// The map of the coefficients applied now, built on first use.
    #[inline(always)]
    fn map_index(&mut self) -> Option<usize> {
        if let Some(i) = self.current
            && self.maps[i].c == self.c
        {
            return Some(i);
        }
        self.find_map()
    }

    /// Whether a step at the coefficients `c` is tabulated: every pair of a law with a
    /// finite set of values; of a continuous law, only where both corners are saturated at
    /// `c_min` or `c_max` (the clamp returns them exactly), the rest stepped by RK4.
    #[inline(always)]
    fn tabulated(&self, c: [f64; 2]) -> bool {
        (0..2).all(|i| match &self.model.dampers[i] {
            CornerDamper::Passive { .. } => true,
            CornerDamper::SemiActive { c_min, c_max, .. } => {
                self.discrete[i] || c[i] == *c_min || c[i] == *c_max
            }
        })
    }

    /// [`map_index`](Self::map_index) when the coefficients changed: find or build it.
    #[inline(never)]
    fn find_map(&mut self) -> Option<usize> {
        let i = match self.maps.iter().position(|m| m.c == self.c) {
            Some(i) => i,
            None if self.maps.len() < MAX_MAPS && self.tabulated(self.c) => {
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
                // The accelerations are linear in the state and the roads here: their
                // coefficients from the right-hand side itself, at unit inputs.
                let p = &self.model.plant;
                let comfort_arm = comfort_arm(self.model);
                // (Heave weight, pitch weight) of each: the body at arm s is z̈ − s·θ̈.
                let acc = [
                    (1.0, -p.arm(0)),
                    (1.0, -p.arm(1)),
                    (1.0, -comfort_arm),
                    (0.0, 1.0),
                ]
                .map(|(wz, wt)| {
                    std::array::from_fn(|k| {
                        let (x, zr) = if k < 8 {
                            (unit(k), [0.0; 2])
                        } else {
                            let mut zr = [0.0; 2];
                            zr[k - 8] = 1.0;
                            ([0.0; 8], zr)
                        };
                        let d = self.derivative(&x, zr, c);
                        wz * d[4] + wt * d[5]
                    })
                });
                self.maps.push(StepMap { c, cols, acc });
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
        let rate = pair(|i| match self.model.dampers[i] {
            CornerDamper::SemiActive {
                actuator_rate: Some(r),
                ..
            } => r,
            _ => 0.0,
        });
        let cr = self.c_ref;
        let dc = |c: [f64; 2]| pair(|i| rate[i] * (cr[i] - c[i]));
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
            pair(|i| c0[i] + h / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i])),
        )
    }

    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn state(&self) -> [f64; 8] {
        self.x
    }

    /// Everything the motion from now on depends on: the eight states, both coefficients
    /// where they are memory (as the quarter car's `Simulator::motion_state` says), and both
    /// corners' MR damper states (0 where a corner has none).
    #[inline(always)]
    pub fn motion_state(&self) -> [f64; 16] {
        let mut m = [0.0; 16];
        m[..8].copy_from_slice(&self.x);
        for i in 0..2 {
            if let CornerDamper::SemiActive {
                law,
                actuator_rate,
                controller_period_s,
                ..
            } = &self.model.dampers[i]
                && law.coefficient_is_memory(actuator_rate.is_some(), controller_period_s.is_some())
            {
                m[8 + i] = self.c[i];
            }
        }
        m[10..13].copy_from_slice(&self.mr_states[0]);
        m[13..16].copy_from_slice(&self.mr_states[1]);
        m
    }

    /// The body's acceleration at corner `i` (heave and pitch at its arm) and the
    /// derivative, for the roads `zr` and the coefficients `c`.
    #[inline(always)]
    fn derivative(&self, x: &[f64; 8], zr: [f64; 2], c: [f64; 2]) -> [f64; 8] {
        let p = &self.model.plant;
        p.derivative(x, zr, self.forces(x, c))
    }

    /// Each corner's damper force: `c·żdef`, or an MR damper's force in its states now.
    #[inline(always)]
    fn forces(&self, x: &[f64; 8], c: [f64; 2]) -> [f64; 2] {
        let p = &self.model.plant;
        pair(|i| {
            let (zdef, zdef_dot) = p.deflection(x, i);
            let mr = if self.has_mr {
                self.model.dampers[i].mr()
            } else {
                None
            };
            match mr {
                Some(m) => m.force(zdef, zdef_dot, &self.mr_states[i]),
                None => c[i] * zdef_dot,
            }
        })
    }

    /// One integration step with MR dampers: the plant, the dampers' states and any
    /// lagging coefficient sub-stepped together by RK4, each road the parabola through its
    /// start, middle and end values, the command voltages held; as many sub-steps as the
    /// stiffer damper needs for its motion now.
    #[inline(never)]
    fn mr_step(&mut self, front: [f64; 3], rear: [f64; 3]) {
        let p = &self.model.plant;
        let mut n = 1u32;
        for i in 0..2 {
            if let Some(m) = self.model.dampers[i].mr() {
                let (zdef, zdef_dot) = p.deflection(&self.x, i);
                let v = m.velocity_scale(zdef, zdef_dot, &self.mr_states[i]);
                n = n.max(m.substeps(self.dt, self.mr_base[i], v));
            }
        }
        self.mr_substeps += n as u64;
        // zr(τ) = r0 + b·τ + c·τ² over the step, τ ∈ [0, 1].
        let quad = |r: [f64; 3]| {
            let b = 4.0 * r[1] - 3.0 * r[0] - r[2];
            let c = 2.0 * (r[0] + r[2]) - 4.0 * r[1];
            move |tau: f64| r[0] + tau * (b + c * tau)
        };
        let (qf, qr) = (quad(front), quad(rear));
        let h = self.dt / n as f64;
        let inv = 1.0 / n as f64;
        let mut start = [front[0], rear[0]];
        for k in 0..n {
            let (mid, end) = if n == 1 {
                ([front[1], rear[1]], [front[2], rear[2]])
            } else if k + 1 == n {
                let t = (k as f64 + 0.5) * inv;
                ([qf(t), qr(t)], [front[2], rear[2]])
            } else {
                let (t, t1) = ((k as f64 + 0.5) * inv, (k + 1) as f64 * inv);
                ([qf(t), qr(t)], [qf(t1), qr(t1)])
            };
            self.mr_rk4(h, start, mid, end);
            start = end;
        }
    }

    /// One RK4 sub-step of length `h` with MR dampers, the roads at its start, middle and
    /// end.
    #[inline(always)]
    fn mr_rk4(&mut self, h: f64, zr0: [f64; 2], zr_mid: [f64; 2], zr1: [f64; 2]) {
        type Mr = crate::mr::MrStates;
        let p = &self.model.plant;
        let dampers = &self.model.dampers;
        let rate = pair(|i| match dampers[i] {
            CornerDamper::SemiActive {
                actuator_rate: Some(r),
                ..
            } => r,
            _ => 0.0,
        });
        let (volts, c_ref) = (self.volts, self.c_ref);
        let rhs = |x: &[f64; 8], s: &[Mr; 2], c: [f64; 2], zr: [f64; 2]| {
            let mut ds = [[0.0; 3]; 2];
            let fd = pair(|i| {
                let (zdef, zdef_dot) = p.deflection(x, i);
                match dampers[i].mr() {
                    Some(m) => {
                        let (f, d) = m.force_and_rates(zdef, zdef_dot, &s[i], volts[i]);
                        ds[i] = d;
                        f
                    }
                    None => c[i] * zdef_dot,
                }
            });
            let dc = pair(|i| rate[i] * (c_ref[i] - c[i]));
            (p.derivative(x, zr, fd), ds, dc)
        };
        let ax = |x: &[f64; 8], k: &[f64; 8], w: f64| -> [f64; 8] {
            std::array::from_fn(|j| x[j] + w * k[j])
        };
        let as_ = |s: &[Mr; 2], k: &[Mr; 2], w: f64| -> [Mr; 2] {
            pair(|i| std::array::from_fn(|j| s[i][j] + w * k[i][j]))
        };
        let ac = |c: [f64; 2], d: [f64; 2], w: f64| [c[0] + w * d[0], c[1] + w * d[1]];
        let (x, s, c) = (self.x, self.mr_states, self.c);
        let (k1, l1, d1) = rhs(&x, &s, c, zr0);
        let (k2, l2, d2) = rhs(
            &ax(&x, &k1, 0.5 * h),
            &as_(&s, &l1, 0.5 * h),
            ac(c, d1, 0.5 * h),
            zr_mid,
        );
        let (k3, l3, d3) = rhs(
            &ax(&x, &k2, 0.5 * h),
            &as_(&s, &l2, 0.5 * h),
            ac(c, d2, 0.5 * h),
            zr_mid,
        );
        let (k4, l4, d4) = rhs(&ax(&x, &k3, h), &as_(&s, &l3, h), ac(c, d3, h), zr1);
        let w = h / 6.0;
        self.x = std::array::from_fn(|j| x[j] + w * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        self.mr_states = pair(|i| {
            std::array::from_fn(|j| {
                s[i][j] + w * (l1[i][j] + 2.0 * l2[i][j] + 2.0 * l3[i][j] + l4[i][j])
            })
        });
        self.c = pair(|i| c[i] + w * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i]));
    }

    /// MR sub-steps taken so far (0 without an MR damper).
    pub fn mr_substeps(&self) -> u64 {
        self.mr_substeps
    }

    /// The sampled controllers: each corner's law decides from its own corner.
    #[inline(always)]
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
                lq_row,
                ref mr,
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
                match self
                    .current
                    .map(|k| &self.maps[k])
                    .filter(|m| m.c == self.c)
                {
                    // A linear plant at a tabulated coefficient pair: one dot product.
                    Some(m) => linear_acc(&m.acc[i], x, zr),
                    None => {
                        let d = *acc.get_or_insert_with(|| self.derivative(x, zr, self.c));
                        d[4] - s * d[5]
                    }
                }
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
            let c_ref = match &lq_row {
                // The whole-state LQ force of this corner, clipped to what the damper can.
                Some(row) => {
                    let xs = crate::halfcar::lq::lq_state(p, x, zr);
                    lq_coefficient(row, &xs, zdef_dot, c_min, c_max)
                }
                None => law.decide(&m, c_min, c_max),
            };
            self.c_ref[i] = c_ref;
            if actuator_rate.is_none() {
                self.c[i] = c_ref;
            }
            if let Some(m) = mr {
                // The law's coefficient commands the voltage (held over the step).
                self.volts[i] = crate::mr::voltage(c_ref, c_min, c_max, m.v_max);
            }
        }
    }

    /// Advance one step; `front` and `rear` are each road's height at the start, middle
    /// and end of the step.
    #[inline(always)]
    pub fn step(&mut self, front: [f64; 3], rear: [f64; 3]) {
        self.control([front[0], rear[0]]);
        if self.has_mr {
            self.mr_step(front, rear);
            self.step += 1;
            return;
        }
        let mapped = if self.mapped { self.map_index() } else { None };
        match mapped {
            Some(i) => {
                let m = &self.maps[i].cols;
                let u = [front[0], front[1], front[2], rear[0], rear[1], rear[2]];
                // The road terms and the state terms summed apart (neither waits for the
                // other), each column a whole 8-wide update.
                let mut y = [0.0; 8];
                let mut r = [0.0; 8];
                for (col, &v) in m[..8].iter().zip(&self.x) {
                    for j in 0..8 {
                        y[j] += col[j] * v;
                    }
                }
                for (col, &v) in m[8..].iter().zip(&u) {
                    for j in 0..8 {
                        r[j] += col[j] * v;
                    }
                }
                self.x = std::array::from_fn(|j| y[j] + r[j]);
            }
            None => {
                (self.x, self.c) = self.rk4(&self.x, self.c, front, rear);
            }
        }
        self.step += 1;
    }

    /// The comfort acceleration now (the seat's or the heave's) and the pitch
    /// acceleration, for the roads `zr`: two dot products on a tabulated step.
    #[inline(always)]
    pub fn comfort_and_pitch_acc(&self, zr: [f64; 2]) -> (f64, f64) {
        match self
            .current
            .map(|k| &self.maps[k])
            .filter(|m| m.c == self.c)
        {
            Some(m) => (
                linear_acc(&m.acc[2], &self.x, zr),
                linear_acc(&m.acc[3], &self.x, zr),
            ),
            None => {
                let d = self.derivative(&self.x, zr, self.c);
                (d[4] - comfort_arm(self.model) * d[5], d[5])
            }
        }
    }

    /// Everything observable now, for the roads `zr` under the two wheels.
    #[inline(always)]
    pub fn sample(&self, zr: [f64; 2]) -> HalfSample {
        let p = &self.model.plant;
        let x = &self.x;
        let d = self.derivative(x, zr, self.c);
        let zdef = pair(|i| p.deflection(x, i).0);
        let zdeft = pair(|i| x[2 + i] - zr[i]);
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
            load: pair(|i| p.corners[i].normal_load(zdeft[i])),
            force: self.forces(x, self.c),
            c: self.c,
        }
    }

    /// Cancellation and divergence, every few thousand steps.
    pub fn check(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if !self.step.is_multiple_of(CHECK_EVERY) {
            return Ok(());
        }
        self.check_now(cancel)
    }

    /// Cancellation and divergence, now.
    pub fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if cancel.load(Ordering::Relaxed) {
            return Err(SimError::Cancelled);
        }
        if !self
            .x
            .iter()
            .chain(&self.c)
            .chain(self.mr_states.iter().flatten())
            .all(|v| v.is_finite())
        {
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

/// The value of `out` in a sample (tire load as its change from the static load).
pub fn value(s: &HalfSample, model: &HalfModel, out: HalfOutput) -> f64 {
    match out {
        HalfOutput::Heave => s.z,
        HalfOutput::Body(i) => s.z - model.plant.arm(i) * s.theta,
        HalfOutput::HeaveAcc => s.z_ddot,
        HalfOutput::PitchAcc => s.theta_ddot,
        HalfOutput::SeatAcc => s.seat_ddot,
        HalfOutput::Deflection(i) => s.zdef[i],
        HalfOutput::TireDeflection(i) => s.zdeft[i],
        HalfOutput::TireLoad(i) => s.load[i] - model.plant.corners[i].static_load,
    }
}

/// Algorithm 1 of a half car at one frequency: the gain `|Y|/|Zr,f|` and phase of every
/// output of [`HalfOutput::ALL`] from the excitation-frequency bin of exactly `P` periods
/// after the settling ones, the step shrunk to divide the period.
///
/// The front road is `A·sin(ωt)` from rest, the rear the same `τ = (a+b)/v` later (flat
/// before), both read off one rotating phasor `e^(jωt)` re-anchored on its exact phase every
/// few hundred steps; the same phasor gives the DFT kernel. Nothing is sampled while the
/// response settles.
pub fn alg1_point(
    model: &HalfModel,
    sweep: &SineSweep,
    dt: f64,
    speed_m_s: f64,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<Vec<Complex<f64>>, SimError> {
    const N: usize = HalfOutput::ALL.len();
    let win = sine_drive::<N>(model, sweep, dt, speed_m_s, f_hz, cancel, |sim, zr| {
        let s = sim.sample(zr);
        HalfOutput::ALL.map(|o| value(&s, model, o))
    })?;
    let (bins, road) = win.bins();
    Ok(bins.into_iter().map(|b| b / road).collect())
}

/// Algorithm 1's drive at `f_hz`: the front road `A·sin(ωt)` from rest, the rear the same
/// `τ = (a+b)/v` later (flat before), both read off one rotating phasor `e^(jωt)`
/// re-anchored on its exact phase every 256 steps; the step shrunk to divide the period.
/// `outputs` reads the simulator after each step of the `P` recorded periods (with the
/// front and rear road at the step's end) into the window returned. With the steady-state
/// rule (`steady_tolerance > 0`) the settling ends, and the recording repeats its last
/// period, once the response is steady ([`Steady`]), as in the quarter car's.
#[inline(always)]
fn sine_drive<const N: usize>(
    model: &HalfModel,
    sweep: &SineSweep,
    dt: f64,
    speed_m_s: f64,
    f_hz: f64,
    cancel: &AtomicBool,
    outputs: impl FnMut(&HalfSimulator, [f64; 2]) -> [f64; N],
) -> Result<Window<N>, SimError> {
    if sweep.steady_tolerance > 0.0 {
        sine_drive_loop::<N, true>(model, sweep, dt, speed_m_s, f_hz, cancel, outputs)
    } else {
        sine_drive_loop::<N, false>(model, sweep, dt, speed_m_s, f_hz, cancel, outputs)
    }
}

/// [`sine_drive`]'s loop, one for each rule (the fixed rule's without a test of the other's).
#[inline(always)]
fn sine_drive_loop<const N: usize, const STEADY: bool>(
    model: &HalfModel,
    sweep: &SineSweep,
    dt: f64,
    speed_m_s: f64,
    f_hz: f64,
    cancel: &AtomicBool,
    mut outputs: impl FnMut(&HalfSimulator, [f64; 2]) -> [f64; N],
) -> Result<Window<N>, SimError> {
    let n = steps_per_period(dt, f_hz);
    let h = 1.0 / (f_hz * n as f64);
    let mut settle = settle_periods(sweep, f_hz) * n;
    let periods = sweep.periods as u64;
    let mut total = settle + periods * n;
    let amp = sweep.amplitude_m;
    let w = TAU * f_hz;
    let tau = model.plant.delay_s(speed_m_s);
    let behind = Complex::from_polar(1.0, -w * tau);
    let half = Complex::from_polar(1.0, 0.5 * w * h);
    let anchor = |k: u64| Complex::from_polar(1.0, TAU * (k % n) as f64 / n as f64);
    let heights = |p: Complex<f64>, t: f64| {
        let front = if t > 0.0 { amp * p.im } else { 0.0 };
        let rear = if t > tau { amp * (p * behind).im } else { 0.0 };
        (front, rear)
    };
    let mut sim = HalfSimulator::new(model, h);
    let mut steady = Steady::new(sweep.steady_tolerance, sim.motion_state());
    // Steps left in the period (the steady-state rule's period ends).
    let mut left = n;
    let mut win = Window::<N>::new();
    let mut recorded = Window::<N>::new();
    let mut p = Complex::new(1.0, 0.0);
    let mut k = 0;
    while k < total {
        let t = k as f64 * h;
        let pm = p * half;
        let p1 = if (k + 1).is_multiple_of(256) {
            anchor(k + 1)
        } else {
            pm * half
        };
        let (f0, r0) = heights(p, t);
        let (fm, rm) = heights(pm, t + 0.5 * h);
        let (f1, r1) = heights(p1, t + h);
        sim.step([f0, fm, f1], [r0, rm, r1]);
        sim.check(cancel)
            .map_err(|e| e.during(&format!("Algorithm 1 at {f_hz:.3} Hz")))?;
        if k + 1 > settle {
            let y = outputs(&sim, [f1, r1]);
            win.push(f1, y, p1.im, p1.re);
        }
        p = p1;
        k += 1;
        if STEADY {
            steady.observe(&sim.motion_state());
            left -= 1;
            if left == 0 {
                left = n;
                // Never steady before the rear wheel has met the road for a whole period
                // (before that the motion state cannot tell the rear input is coming).
                let is_steady =
                    steady.period_end(sim.motion_state()) && k as f64 * h > tau + n as f64 * h;
                if k <= settle {
                    if is_steady {
                        // Settled: the recording starts now.
                        settle = k;
                        total = settle + periods * n;
                    }
                } else {
                    recorded.add_times(&win, 1.0);
                    if is_steady {
                        let done = (k - settle) / n;
                        recorded.add_times(&win, (periods - done) as f64);
                        break;
                    }
                    win = Window::new();
                }
            }
        }
    }
    sim.check_now(cancel)?;
    count_steps(k);
    Ok(if STEADY { recorded } else { win })
}

/// RMS of every output of [`HalfOutput::ALL`] over the samples with `t ≥ skip_s`, of a
/// drive over `track`.
pub fn rms(
    model: &HalfModel,
    track: &Track,
    speed_m_s: f64,
    dt: f64,
    steps: u64,
    skip_s: f64,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, SimError> {
    let outs = HalfOutput::ALL;
    let mut sum = vec![0.0; outs.len()];
    let mut sumsq = vec![0.0; outs.len()];
    let mut n = 0.0;
    drive(model, track, speed_m_s, dt, steps, cancel, |s| {
        if s.t >= skip_s {
            n += 1.0;
            for (j, &o) in outs.iter().enumerate() {
                let v = value(s, model, o);
                sum[j] += v;
                sumsq[j] += v * v;
            }
        }
    })?;
    Ok((0..outs.len())
        .map(|j| (sumsq[j] / n - (sum[j] / n).powi(2)).max(0.0).sqrt())
        .collect())
}

/// `[f(0), f(1)]`: a value per corner (always inlined, unlike an array's `map`).
#[inline(always)]
fn pair<T>(mut f: impl FnMut(usize) -> T) -> [T; 2] {
    [f(0), f(1)]
}

/// An acceleration linear in the state and the roads, `row·[x; zr_f, zr_r]`.
#[inline(always)]
fn linear_acc(row: &[f64; 10], x: &[f64; 8], zr: [f64; 2]) -> f64 {
    let mut a = row[8] * zr[0] + row[9] * zr[1];
    for k in 0..8 {
        a += row[k] * x[k];
    }
    a
}

/// Where the comfort acceleration is read, ahead of the centre of gravity: the seat's
/// position, or 0 for the heave.
#[inline(always)]
fn comfort_arm(model: &HalfModel) -> f64 {
    match model.plant.comfort_at {
        crate::project::ComfortPoint::Seat => model.plant.seat_x,
        crate::project::ComfortPoint::Heave => 0.0,
    }
}

/// The acceleration the comfort figures read: the seat's or the heave's.
#[inline(always)]
fn comfort_acc(model: &HalfModel, s: &HalfSample) -> f64 {
    match model.plant.comfort_at {
        crate::project::ComfortPoint::Seat => s.seat_ddot,
        crate::project::ComfortPoint::Heave => s.z_ddot,
    }
}

/// A half car seen as the quarter car of its front corner, for the time tests and
/// Algorithm 1 of a run: `z` and `ż` are the body's at the front axle, `zt` the front
/// wheel, the force, coefficient and tire load the front corner's, and `z̈` the comfort
/// acceleration (at the seat, or the heave's). The rear road is the front's `τ = (a+b)/v`
/// earlier, interpolated linearly in the front road's history at half steps (flat before
/// the road reaches the rear wheel).
pub struct HalfStepper<'a> {
    sim: HalfSimulator<'a>,
    model: &'a HalfModel,
    h: f64,
    tau: f64,
    /// Front road heights at `t = (first + j)·h/2`.
    history: std::collections::VecDeque<f64>,
    first: u64,
    /// The rear road at the end of the last step.
    rear: f64,
}

impl<'a> HalfStepper<'a> {
    pub fn new(model: &'a HalfModel, h: f64, speed_m_s: f64) -> HalfStepper<'a> {
        HalfStepper {
            sim: HalfSimulator::new(model, h),
            model,
            h,
            tau: model.plant.delay_s(speed_m_s),
            history: std::collections::VecDeque::new(),
            first: 0,
            rear: 0.0,
        }
    }

    /// The front road at time `t` from the history (0 before it starts).
    #[inline]
    fn front_at(&self, t: f64) -> f64 {
        let p = t / (0.5 * self.h) - self.first as f64;
        if p < 0.0 || self.history.is_empty() {
            return 0.0;
        }
        let k = p.floor() as usize;
        let frac = p - k as f64;
        let n = self.history.len();
        if k + 1 >= n {
            return self.history[n - 1];
        }
        self.history[k] + frac * (self.history[k + 1] - self.history[k])
    }
}

impl HalfStepper<'_> {
    /// Corner `i` of the half car's sample `s` as a quarter car's: the body over its axle,
    /// the comfort acceleration, its wheel, damper and tire.
    #[inline(always)]
    fn corner_sample(&self, s: &HalfSample, i: usize) -> crate::sim::Sample {
        let x = self.sim.state();
        let arm = self.model.plant.arm(i);
        crate::sim::Sample {
            t: s.t,
            zr: s.zr[i],
            z: x[0] - arm * x[1],
            z_dot: x[4] - arm * x[5],
            z_ddot: comfort_acc(self.model, s),
            zt: x[2 + i],
            zt_dot: x[6 + i],
            force: s.force[i],
            c: s.c[i],
            normal_load: s.load[i],
            rotation: s.theta_ddot,
        }
    }
}

impl crate::sim::Stepper for HalfStepper<'_> {
    #[inline]
    fn step(&mut self, zr0: f64, zr_mid: f64, zr1: f64) {
        let t = self.sim.time();
        if self.history.is_empty() {
            self.history.push_back(zr0);
        }
        self.history.push_back(zr_mid);
        self.history.push_back(zr1);
        let rear = [t, t + 0.5 * self.h, t + self.h].map(|s| self.front_at(s - self.tau));
        self.sim.step([zr0, zr_mid, zr1], rear);
        self.rear = rear[2];
        // Keep what the rear wheel still has to read.
        let oldest = ((self.sim.time() - self.tau) / (0.5 * self.h)).floor() - 2.0;
        while oldest > self.first as f64 && self.history.len() > 2 {
            self.history.pop_front();
            self.first += 1;
        }
    }

    #[inline]
    fn sample(&self, zr: f64) -> crate::sim::Sample {
        let s = self.sim.sample([zr, self.rear]);
        self.corner_sample(&s, self.model.plant.corner)
    }

    #[inline]
    fn samples(&self, zr: f64) -> (crate::sim::Sample, Option<crate::sim::Sample>) {
        let s = self.sim.sample([zr, self.rear]);
        let i = self.model.plant.corner;
        (
            self.corner_sample(&s, i),
            Some(self.corner_sample(&s, 1 - i)),
        )
    }

    fn other_plant(&self) -> Option<&crate::model::Plant> {
        self.model.plant.corners.get(1 - self.model.plant.corner)
    }

    fn check(&mut self, cancel: &AtomicBool) -> Result<(), SimError> {
        self.sim.check(cancel)
    }

    fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        self.sim.check_now(cancel)
    }
}

/// Algorithm 1 of a half-car variant as a run reports it: the gains of the front corner's
/// quarter-car outputs `[z, z̈, zdeft, zdef]` (the body at the front axle, the comfort
/// acceleration, the front tire and suspension deflections) to the front road, the rear
/// wheel on the same sine `(a+b)/v` later.
pub fn alg1_fr_point(
    model: &HalfModel,
    settings: &crate::project::Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<super::FrPoint, SimError> {
    alg1_fr_points(model, settings, f_hz, cancel).map(|p| p.0)
}

/// [`alg1_fr_point`] with the other corner's outputs and the pitch acceleration's gain
/// from the same simulation.
pub fn alg1_fr_points(
    model: &HalfModel,
    settings: &crate::project::Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<(super::FrPoint, super::HalfFr), SimError> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { alg1_fr_point_avx2(model, settings, f_hz, cancel) };
    }
    alg1_fr_point_body(model, settings, f_hz, cancel)
}

/// The same loop compiled for AVX2 (the 8-wide updates of the step map in 256-bit
/// vectors); Rust does not contract `a * b + c`, so the results are the baseline's bit for
/// bit.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn alg1_fr_point_avx2(
    model: &HalfModel,
    settings: &crate::project::Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<(super::FrPoint, super::HalfFr), SimError> {
    alg1_fr_point_body(model, settings, f_hz, cancel)
}

#[inline(always)]
fn alg1_fr_point_body(
    model: &HalfModel,
    settings: &crate::project::Settings,
    f_hz: f64,
    cancel: &AtomicBool,
) -> Result<(super::FrPoint, super::HalfFr), SimError> {
    let i = model.plant.corner;
    let corner = 1 - i;
    let o = 1 - i;
    let arm = model.plant.arm(i);
    let other_arm = model.plant.arm(o);
    // The reported corner's outputs, then the other corner's with the pitch acceleration
    // in the comfort slot: one 8-wide window.
    let win = sine_drive::<8>(
        model,
        &settings.sine_sweep,
        settings.dt_s,
        settings.speed_m_s,
        f_hz,
        cancel,
        #[inline(always)]
        |sim, zr| {
            let x = sim.state();
            let (comfort, pitch) = sim.comfort_and_pitch_acc(zr);
            [
                x[0] - arm * x[1],
                comfort,
                x[2 + i] - zr[i],
                x[0] - arm * x[1] - x[2 + i],
                x[0] - other_arm * x[1],
                pitch,
                x[2 + o] - zr[o],
                x[0] - other_arm * x[1] - x[2 + o],
            ]
        },
    )?;
    let (vg, fh, ph) = win.gains();
    let part = |k: usize| super::FrPoint {
        f_hz,
        variance_gain: std::array::from_fn(|j| vg[k + j]),
        first_harmonic: std::array::from_fn(|j| fh[k + j]),
        phase_rad: std::array::from_fn(|j| ph[k + j]),
    };
    let point = part(0);
    let m = part(4);
    let mut other = m;
    // The comfort acceleration is the reported point's, whichever corner.
    other.variance_gain[1] = point.variance_gain[1];
    other.first_harmonic[1] = point.first_harmonic[1];
    other.phase_rad[1] = point.phase_rad[1];
    let pitch = [m.variance_gain[1], m.first_harmonic[1], m.phase_rad[1]];
    Ok((
        point,
        super::HalfFr {
            other,
            pitch,
            corner,
        },
    ))
}
