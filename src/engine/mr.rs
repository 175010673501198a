//! Magnetorheological (MR) dampers (methods.md §12): the modified Bouc-Wen model of Spencer,
//! Dyke, Sain and Carlson (1997) with its voltage lag, and the smooth hyperbolic-tangent
//! model fitted to it; the mapping from a semi-active law's coefficient to a command
//! voltage; the sub-stepped RK4 of the damper's states coupled with the quarter car; and
//! the displacement-driven force loops (force against velocity and displacement) that MR
//! papers plot first.
//!
//! In the quarter car the damper displacement is `x = zdef = z − zt` and `ẋ = żdef`; the
//! force `F` enters where `c·żdef` enters for the ideal damper. The accumulator preload is
//! left out (`F = c1·ẏ + k1·x`): it only shifts the static equilibrium. The states start
//! from rest (`y = z = 0`, `u = 0`).
//!
//! **Why sub-steps.** The Bouc-Wen `z` equation is stiff: near saturation its rate is
//! `n·A/z_sat·|ẋ − ẏ|` (about 2·10⁴ s⁻¹ at 0.2 m/s for the published damper), so RK4 at the
//! project's step (1e-4 s) is badly off or unstable. Every integration step is therefore
//! split into `n` equal RK4 sub-steps of the whole coupled system (plant and damper), the
//! road interpolated inside the step by the parabola through its values at the start,
//! middle and end. A sub-step is at most `MR_BOUC_WEN_MAX_SUBSTEP_S` (Bouc-Wen), short
//! against the damper's state-independent rates on the vehicle's masses
//! (`MR_RATE_TIMES_SUBSTEP`, `MR_OMEGA_TIMES_SUBSTEP`), and, for Bouc-Wen, short
//! enough that the relative velocity at the start of the step moves the damper by at most
//! `MR_YIELD_FRACTION_PER_SUBSTEP` of its yield displacement; at most
//! `MAX_MR_SUBSTEPS` per step (the validation refuses a `dt_s` for which that does not
//! resolve the yield at `MR_DESIGN_VELOCITY_M_S`). The tanh model is not stiff by itself,
//! but its slope at `ẋ = 0`, `c_va + c_vb·u + (f_ya + f_yb·u)·β` (4·10⁴ N·s/m at 2.25 V),
//! against a 20 kg wheel is a decay rate of 2·10³ s⁻¹: the rate rule gives it sub-steps
//! where the step is too long for that.

use crate::model::Plant;
use crate::project::limits::{
    MAX_MR_SUBSTEPS, MR_BOUC_WEN_MAX_SUBSTEP_S, MR_DESIGN_VELOCITY_M_S, MR_OMEGA_TIMES_SUBSTEP,
    MR_RATE_TIMES_SUBSTEP, MR_YIELD_FRACTION_PER_SUBSTEP,
};
use crate::project::{BoucWenParams, Damper, MrDamper, MrModel, TanhParams};

/// The cost of one MR sub-step (the coupled plant and damper through RK4) in the steps the
/// work estimates count (a tabulated step of an ideal damper, about 10 ns): `bench --mr`
/// measures 120–130 ns for a Bouc-Wen sub-step and 150–210 ns for a tanh one (the four
/// stages are one chain of divisions and exponentials), see the README.
pub const SUBSTEP_COST: f64 = 12.0;

/// The damper's states: `[y, z, u]` for Bouc-Wen (internal displacement, m; evolutionary
/// variable, m; filtered voltage, V), `[0, 0, u]` for tanh.
pub(crate) type MrStates = [f64; 3];

/// The command voltage for a law's coefficient `c_ref`:
/// `v = v_max·clamp((c_ref − c_min)/(c_max − c_min), 0, 1)`. A two-state law's `c_min` and
/// `c_max` give exactly 0 and `v_max`; for a continuous law the mapping is an approximation
/// (an MR damper's force is not proportional to `żdef`). `c_max > c_min` (validated).
#[inline(always)]
pub fn voltage(c_ref: f64, c_min: f64, c_max: f64, v_max: f64) -> f64 {
    if c_max.partial_cmp(&c_min) != Some(std::cmp::Ordering::Greater) {
        // No range to map (refused by the validation): nothing is commanded.
        return 0.0;
    }
    v_max * ((c_ref - c_min) / (c_max - c_min)).clamp(0.0, 1.0)
}

/// `|z|^n`, with the exponents the models use written out (`powf` costs more than the rest
/// of the right-hand side).
#[inline(always)]
fn pow_n(az: f64, n: f64) -> f64 {
    if n == 2.0 {
        az * az
    } else if n == 1.0 {
        az
    } else {
        az.powf(n)
    }
}

impl BoucWenParams {
    /// The force and the state derivatives at displacement `x`, rate `xd`, states `s` and
    /// command voltage `v`.
    #[inline(always)]
    pub fn force_and_rates(&self, x: f64, xd: f64, s: &MrStates, v: f64) -> (f64, MrStates) {
        let [y, z, u] = *s;
        let alpha = self.alpha_a + self.alpha_b * u;
        let c0 = self.c0a + self.c0b * u;
        let c1 = self.c1a + self.c1b * u;
        let yd = (alpha * z + c0 * xd + self.k0 * (x - y)) / (c0 + c1);
        let r = xd - yd;
        let zn = pow_n(z.abs(), self.n);
        // −γ·|r|·z·|z|^(n−1) = −γ·|r|·sgn(z)·|z|^n.
        let zd = -self.gamma * r.abs() * z.signum() * zn - self.beta * r * zn + self.a * r;
        (c1 * yd + self.k1 * x, [yd, zd, -self.eta * (u - v)])
    }

    /// `ẋ − ẏ`, the relative velocity the `z` equation sees.
    #[inline(always)]
    fn relative_velocity(&self, x: f64, xd: f64, s: &MrStates) -> f64 {
        let [y, z, u] = *s;
        let alpha = self.alpha_a + self.alpha_b * u;
        let c0 = self.c0a + self.c0b * u;
        let c1 = self.c1a + self.c1b * u;
        xd - (alpha * z + c0 * xd + self.k0 * (x - y)) / (c0 + c1)
    }

    /// `|z|` at saturation, `(A/(γ + β))^(1/n)`, m.
    pub(crate) fn z_saturation(&self) -> f64 {
        (self.a / (self.gamma + self.beta)).powf(1.0 / self.n)
    }

    /// The `z` equation's rate per unit relative velocity at saturation, `n·A/z_sat`, 1/m:
    /// the inverse of the displacement over which the damper yields.
    pub(crate) fn yield_rate_per_m(&self) -> f64 {
        self.n * self.a / self.z_saturation()
    }
}

/// `tanh(x)` from one `exp` (the library's `tanh` costs several times more, and the inner
/// loop calls it four times per sub-step). Absolute error a few units of 1e-16.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    let e = (-2.0 * x.abs()).exp();
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

impl TanhParams {
    /// The force and the state derivatives (only `u` has one) at displacement `x`, rate
    /// `xd`, states `s` and command voltage `v`.
    #[inline(always)]
    pub fn force_and_rates(&self, x: f64, xd: f64, s: &MrStates, v: f64) -> (f64, MrStates) {
        let u = s[2];
        let f = (self.c_va + self.c_vb * u) * xd
            + (self.f_ya + self.f_yb * u) * tanh(self.beta_xdot * xd + self.delta_x * x);
        (f, [0.0, 0.0, -self.eta * (u - v)])
    }
}

/// An MR damper resolved for one vehicle: the model, its voltage range and the sub-step
/// rules on that vehicle's masses.
#[derive(Clone, Debug, PartialEq)]
pub struct MrResolved {
    pub model: MrModel,
    /// Largest command voltage, V.
    pub v_max: f64,
    /// Longest sub-step whatever the motion, s.
    pub h_fixed: f64,
    /// Bouc-Wen: `n·A/z_sat`, 1/m (see `BoucWenParams::yield_rate_per_m`); 0 for tanh.
    pub yield_rate_per_m: f64,
    /// Largest `|ẋ − ẏ|·h` as a fraction of the yield displacement (the tests halve it with
    /// `h_fixed` to check the sub-step's size does not matter).
    pub yield_fraction: f64,
}

impl MrResolved {
    /// `damper` on a vehicle whose masses are `plant`'s.
    pub fn new(damper: &MrDamper, plant: &Plant) -> MrResolved {
        let inv_mass = 1.0 / plant.m_wheel + 1.0 / plant.m_body;
        Self::with_inverse_mass(damper, inv_mass)
    }

    /// `damper` moved by a prescribed displacement (no masses): the loop test.
    pub fn prescribed(damper: &MrDamper) -> MrResolved {
        Self::with_inverse_mass(damper, 0.0)
    }

    fn with_inverse_mass(damper: &MrDamper, inv_mass: f64) -> MrResolved {
        let v = damper.v_max;
        let (cap, c_peak, k_peak, internal_rate, yield_rate) = match &damper.model {
            MrModel::BoucWen(p) => {
                let alpha = p.alpha_a + p.alpha_b * v;
                let c_least = p.c0a + p.c1a;
                (
                    MR_BOUC_WEN_MAX_SUBSTEP_S,
                    // Before yield the Bouc-Wen element is a stiff spring and the damper
                    // is the `c1` dashpot.
                    p.c1a + p.c1b * v,
                    // `k1` directly, and the Bouc-Wen element's own stiffness `α·A`.
                    (p.k0 + p.k1).max(alpha * p.a),
                    (p.k0 + alpha * p.a) / c_least,
                    p.yield_rate_per_m(),
                )
            }
            MrModel::Tanh(p) => {
                let f_y = p.f_ya + p.f_yb * v;
                (
                    f64::INFINITY,
                    p.c_va + p.c_vb * v + f_y * p.beta_xdot,
                    f_y * p.delta_x.abs(),
                    0.0,
                    0.0,
                )
            }
        };
        let rate = (c_peak * inv_mass)
            .max(damper.model.eta())
            .max(internal_rate);
        let omega = (k_peak * inv_mass).sqrt();
        let h = cap
            .min(MR_RATE_TIMES_SUBSTEP / rate)
            .min(MR_OMEGA_TIMES_SUBSTEP / omega);
        MrResolved {
            model: damper.model.clone(),
            v_max: v,
            h_fixed: h,
            yield_rate_per_m: yield_rate,
            yield_fraction: MR_YIELD_FRACTION_PER_SUBSTEP,
        }
    }

    /// Sub-steps per integration step `dt` whatever the motion.
    pub fn base_substeps(&self, dt: f64) -> u32 {
        let n = (dt / self.h_fixed - 1e-9).ceil();
        if n.is_finite() {
            n.clamp(1.0, MAX_MR_SUBSTEPS as f64) as u32
        } else {
            MAX_MR_SUBSTEPS
        }
    }

    /// Sub-steps for a step `dt` starting at relative velocity `velocity` (m/s), given the
    /// motion-independent count `base`.
    #[inline(always)]
    pub(crate) fn substeps(&self, dt: f64, base: u32, velocity: f64) -> u32 {
        let by_yield = (dt * self.yield_rate_per_m * velocity / self.yield_fraction).ceil();
        // NaN (a diverged state) takes the base count; the divergence check reports it.
        if by_yield > base as f64 {
            by_yield.min(MAX_MR_SUBSTEPS as f64) as u32
        } else {
            base
        }
    }

    /// The largest integration step the damper allows: at most [`MAX_MR_SUBSTEPS`]
    /// sub-steps, each within `h_fixed` and resolving the yield at
    /// [`MR_DESIGN_VELOCITY_M_S`], s.
    pub(crate) fn max_dt(&self) -> f64 {
        let by_yield = if self.yield_rate_per_m > 0.0 {
            self.yield_fraction / (self.yield_rate_per_m * MR_DESIGN_VELOCITY_M_S)
        } else {
            f64::INFINITY
        };
        MAX_MR_SUBSTEPS as f64 * self.h_fixed.min(by_yield)
    }

    /// The velocity that sets the sub-steps: the larger of `|ẋ|` and `|ẋ − ẏ|`.
    #[inline(always)]
    pub(crate) fn velocity_scale(&self, x: f64, xd: f64, s: &MrStates) -> f64 {
        match &self.model {
            MrModel::BoucWen(p) => xd.abs().max(p.relative_velocity(x, xd, s).abs()),
            MrModel::Tanh(_) => xd.abs(),
        }
    }

    #[inline(always)]
    pub fn force_and_rates(&self, x: f64, xd: f64, s: &MrStates, v: f64) -> (f64, MrStates) {
        match &self.model {
            MrModel::BoucWen(p) => p.force_and_rates(x, xd, s, v),
            MrModel::Tanh(p) => p.force_and_rates(x, xd, s, v),
        }
    }

    /// The force now (it does not depend on the command, only on the filtered voltage).
    #[inline(always)]
    pub fn force(&self, x: f64, xd: f64, s: &MrStates) -> f64 {
        self.force_and_rates(x, xd, s, 0.0).0
    }
}

/// `[ż, z̈, żt, z̈t]` and the damper's state rates for plant state `x = [z, ż, zt, żt]`.
#[inline(always)]
fn coupled(
    plant: &Plant,
    mr: &MrResolved,
    x: &[f64; 4],
    s: &MrStates,
    zr: f64,
    v: f64,
) -> ([f64; 4], MrStates) {
    let (f, ds) = mr.force_and_rates(x[0] - x[2], x[1] - x[3], s, v);
    let (a_body, a_wheel) = plant.accelerations_with_force(x, zr, f);
    ([x[1], a_body, x[3], a_wheel], ds)
}

#[inline(always)]
fn axpy4(x: &[f64; 4], k: &[f64; 4], h: f64) -> [f64; 4] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

#[inline(always)]
fn axpy3(x: &MrStates, k: &MrStates, h: f64) -> MrStates {
    std::array::from_fn(|i| x[i] + h * k[i])
}

/// One classical RK4 sub-step of length `h` of the quarter car with the MR damper, the
/// road `(start, middle, end)` of the sub-step, command voltage `v` held.
#[inline(always)]
pub(crate) fn rk4_substep(
    plant: &Plant,
    mr: &MrResolved,
    h: f64,
    x: &[f64; 4],
    s: &MrStates,
    road: (f64, f64, f64),
    v: f64,
) -> ([f64; 4], MrStates) {
    let (zr0, zr_mid, zr1) = road;
    let (k1, l1) = coupled(plant, mr, x, s, zr0, v);
    let (k2, l2) = coupled(
        plant,
        mr,
        &axpy4(x, &k1, 0.5 * h),
        &axpy3(s, &l1, 0.5 * h),
        zr_mid,
        v,
    );
    let (k3, l3) = coupled(
        plant,
        mr,
        &axpy4(x, &k2, 0.5 * h),
        &axpy3(s, &l2, 0.5 * h),
        zr_mid,
        v,
    );
    let (k4, l4) = coupled(plant, mr, &axpy4(x, &k3, h), &axpy3(s, &l3, h), zr1, v);
    let w = h / 6.0;
    (
        std::array::from_fn(|i| x[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])),
        std::array::from_fn(|i| s[i] + w * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i])),
    )
}

/// One integration step `dt` split into `n` RK4 sub-steps, the road the parabola through
/// `zr0`, `zr_mid` and `zr1` (its values at the start, middle and end of the step).
#[inline(never)]
pub fn step(
    plant: &Plant,
    mr: &MrResolved,
    dt: f64,
    n: u32,
    state: ([f64; 4], MrStates),
    road: (f64, f64, f64),
    v: f64,
) -> ([f64; 4], MrStates) {
    let (mut x, mut s) = state;
    let (zr0, zr_mid, zr1) = road;
    if n == 1 {
        return rk4_substep(plant, mr, dt, &x, &s, road, v);
    }
    // zr(τ) = zr0 + b·τ + c·τ², τ ∈ [0, 1] over the step.
    let b = 4.0 * zr_mid - 3.0 * zr0 - zr1;
    let c = 2.0 * (zr0 + zr1) - 4.0 * zr_mid;
    let at = |tau: f64| zr0 + tau * (b + c * tau);
    let h = dt / n as f64;
    let inv = 1.0 / n as f64;
    let mut start = zr0;
    for k in 0..n {
        let end = if k + 1 == n {
            zr1
        } else {
            at((k + 1) as f64 * inv)
        };
        let mid = at((k as f64 + 0.5) * inv);
        (x, s) = rk4_substep(plant, mr, h, &x, &s, (start, mid, end), v);
        start = end;
    }
    (x, s)
}

// ---------------------------------------------------------------------------------------
// Force loops

/// Duration of the loop test, s: its last whole cycle is reported.
pub const LOOP_DURATION_S: f64 = 2.0;
/// Samples of a loop's reported cycle.
pub const LOOP_POINTS: usize = 720;
/// At least this many integration steps per output sample of a loop.
const LOOP_MIN_STEPS_PER_POINT: usize = 16;
/// At most this many integration steps per loop.
const LOOP_MAX_STEPS: usize = 8_000_000;

/// One cycle of a damper driven by `x = X·sin(2πft)`.
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Loop {
    /// Command voltage, V (the filtered voltage starts there too); NaN for a linear damper.
    pub v: f64,
    /// The last cycle, [`LOOP_POINTS`] samples from its start (x = 0, rising): displacement
    /// (m), velocity (m/s) and force (N).
    pub x: Vec<f64>,
    pub x_dot: Vec<f64>,
    pub force: Vec<f64>,
    /// Largest `|F|` over the last cycle (every integration step), N.
    pub peak_force: f64,
    /// Largest and smallest `F` over the last cycle, N.
    pub f_max: f64,
    pub f_min: f64,
    /// `∮F dx` over the last cycle (trapezoid rule over every integration step), J.
    pub energy_j: f64,
    /// `∮F dx` of every cycle from the start, J.
    pub cycle_energy_j: Vec<f64>,
}

/// Whole cycles of the loop test at `f_hz`: [`LOOP_DURATION_S`] rounded up, at least two
/// (the first starts from rest).
pub fn loop_cycles(f_hz: f64) -> usize {
    ((LOOP_DURATION_S * f_hz - 1e-9).ceil() as usize).max(2)
}

/// The loop test of an MR damper at command voltage `v` (methods.md §12): `x = X·sin(2πft)`
/// from rest (`y = z = 0`) with `u(0) = v`, integrated by RK4 for [`loop_cycles`] cycles
/// (2 s at 2.5 Hz) with the sub-step the model needs at the peak velocity; the last cycle
/// is reported. The force is `c1·ẏ + k1·x` (Bouc-Wen), i.e. the paper's `F + k1·x0`.
pub fn loop_cycle(damper: &MrDamper, f_hz: f64, amplitude_m: f64, v: f64) -> Loop {
    loop_cycle_with_step(
        damper,
        f_hz,
        amplitude_m,
        v,
        loop_step(damper, f_hz, amplitude_m),
    )
}

/// The largest integration step of the loop test: the model's fixed sub-step, and short
/// enough to resolve the yield at the test's peak velocity.
fn loop_step(damper: &MrDamper, f_hz: f64, amplitude_m: f64) -> f64 {
    let mr = MrResolved::prescribed(damper);
    let peak_velocity = std::f64::consts::TAU * f_hz * amplitude_m;
    let by_yield = if mr.yield_rate_per_m > 0.0 {
        mr.yield_fraction / (mr.yield_rate_per_m * peak_velocity)
    } else {
        f64::INFINITY
    };
    mr.h_fixed.min(by_yield)
}

/// Integration steps per reported sample of a loop at `f_hz` with steps of at most `h_max`.
fn steps_per_point(f_hz: f64, h_max: f64) -> usize {
    let cycles = loop_cycles(f_hz);
    // At most LOOP_MAX_STEPS in all (a fraction of a second): only a damper far stiffer
    // than any the validation accepts at the project's step would need more.
    let most = (LOOP_MAX_STEPS / (cycles * LOOP_POINTS)).max(LOOP_MIN_STEPS_PER_POINT);
    ((1.0 / (f_hz * h_max * LOOP_POINTS as f64) - 1e-9).ceil() as usize)
        .clamp(LOOP_MIN_STEPS_PER_POINT, most)
}

/// The work of [`damper_loops`] in integration steps (each MR step counted at
/// [`SUBSTEP_COST`]): what the run's progress and budget count for it.
pub(crate) fn loops_cost_steps(damper: &Damper, f_hz: f64, amplitude_m: f64) -> f64 {
    match damper {
        Damper::SemiActive { mr: Some(mr), .. } => {
            let per_point = steps_per_point(f_hz, loop_step(mr, f_hz, amplitude_m));
            let steps = loop_cycles(f_hz) * LOOP_POINTS * per_point;
            loop_voltages(mr.v_max).len() as f64 * steps as f64 * SUBSTEP_COST
        }
        _ => 2.0 * LOOP_POINTS as f64,
    }
}

/// [`loop_cycle`] with integration steps of at most `h_max` (s).
pub fn loop_cycle_with_step(
    damper: &MrDamper,
    f_hz: f64,
    amplitude_m: f64,
    v: f64,
    h_max: f64,
) -> Loop {
    let mr = MrResolved::prescribed(damper);
    let period = 1.0 / f_hz;
    let cycles = loop_cycles(f_hz);
    let per_point = steps_per_point(f_hz, h_max);
    let n = per_point * LOOP_POINTS;
    let h = period / n as f64;
    let w = std::f64::consts::TAU * f_hz;
    let motion = |k: f64| {
        let (sn, cs) = (w * h * k).sin_cos();
        (amplitude_m * sn, amplitude_m * w * cs)
    };
    let mut s: MrStates = [0.0, 0.0, v];
    let mut out = Loop {
        v,
        f_max: f64::NEG_INFINITY,
        f_min: f64::INFINITY,
        ..Loop::default()
    };
    let (x0, xd0) = motion(0.0);
    let mut prev = (x0, mr.force(x0, xd0, &s));
    let mut energy = 0.0;
    for cycle in 0..cycles {
        let last = cycle + 1 == cycles;
        for j in 0..n {
            let k = (cycle * n + j) as f64;
            if last && j % per_point == 0 {
                let (x, xd) = motion(k);
                out.x.push(x);
                out.x_dot.push(xd);
                out.force.push(prev.1);
            }
            // RK4 on the damper's states with the motion exact at the stage times.
            let (xa, xda) = motion(k);
            let (xm, xdm) = motion(k + 0.5);
            let (xb, xdb) = motion(k + 1.0);
            let (_, l1) = mr.force_and_rates(xa, xda, &s, v);
            let (_, l2) = mr.force_and_rates(xm, xdm, &axpy3(&s, &l1, 0.5 * h), v);
            let (_, l3) = mr.force_and_rates(xm, xdm, &axpy3(&s, &l2, 0.5 * h), v);
            let (_, l4) = mr.force_and_rates(xb, xdb, &axpy3(&s, &l3, h), v);
            s = std::array::from_fn(|i| {
                s[i] + h / 6.0 * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i])
            });
            let f = mr.force(xb, xdb, &s);
            energy += 0.5 * (f + prev.1) * (xb - prev.0);
            if last {
                out.f_max = out.f_max.max(f);
                out.f_min = out.f_min.min(f);
            }
            prev = (xb, f);
        }
        out.cycle_energy_j.push(energy);
        energy = 0.0;
    }
    out.peak_force = out.f_max.abs().max(out.f_min.abs());
    out.energy_j = out.cycle_energy_j.last().copied().unwrap_or(0.0);
    out
}

/// The loop of a linear damper `F = c·ẋ` (an ellipse against `x`, a line against `ẋ`).
pub fn linear_loop(c: f64, f_hz: f64, amplitude_m: f64) -> Loop {
    let w = std::f64::consts::TAU * f_hz;
    let mut out = Loop {
        v: f64::NAN,
        ..Loop::default()
    };
    for j in 0..LOOP_POINTS {
        let (sn, cs) = (std::f64::consts::TAU * j as f64 / LOOP_POINTS as f64).sin_cos();
        out.x.push(amplitude_m * sn);
        out.x_dot.push(amplitude_m * w * cs);
        out.force.push(c * amplitude_m * w * cs);
    }
    out.peak_force = c.abs() * amplitude_m * w;
    out.f_max = out.peak_force;
    out.f_min = -out.peak_force;
    // ∮c·ẋ dx = c·ω·X²·π.
    out.energy_j = std::f64::consts::PI * c * w * amplitude_m * amplitude_m;
    out.cycle_energy_j = vec![out.energy_j; loop_cycles(f_hz)];
    out
}

/// One curve of a damper's loops: its label and its loop.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoopCurve {
    /// "0 V", "1.5 V", "c_min = 900 N·s/m", "c = 1500 N·s/m".
    pub label: String,
    pub lp: Loop,
}

/// A damper's loops at one frequency and amplitude.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DamperLoops {
    pub f_hz: f64,
    pub amplitude_m: f64,
    /// What the damper is: "MR Bouc-Wen, v_max = 2.25 V", "ideal semi-active", "passive".
    pub kind: String,
    pub curves: Vec<LoopCurve>,
}

/// The voltages the loop view shows for `v_max`: 0, a third, two thirds and all of it.
pub(crate) fn loop_voltages(v_max: f64) -> [f64; 4] {
    [0.0, v_max / 3.0, 2.0 * v_max / 3.0, v_max]
}

/// The loops of `damper` at `f_hz` and `amplitude_m`: an MR damper at the four
/// `loop_voltages`, an ideal semi-active damper at `c_min` and `c_max`, a passive one at
/// its `c`.
pub fn damper_loops(damper: &Damper, f_hz: f64, amplitude_m: f64) -> DamperLoops {
    let num = crate::project::fields::num;
    let (kind, curves) = match damper {
        Damper::Passive { c } => (
            "passive".to_string(),
            vec![LoopCurve {
                label: format!("c = {} N·s/m", num(*c)),
                lp: linear_loop(*c, f_hz, amplitude_m),
            }],
        ),
        Damper::SemiActive { mr: Some(mr), .. } => (
            format!("MR {}, v_max = {} V", mr.model.label(), num(mr.v_max)),
            loop_voltages(mr.v_max)
                .into_iter()
                .map(|v| LoopCurve {
                    label: format!("{} V", num(v)),
                    lp: loop_cycle(mr, f_hz, amplitude_m, v),
                })
                .collect(),
        ),
        Damper::SemiActive { c_min, c_max, .. } => (
            "ideal semi-active".to_string(),
            [("c_min", *c_min), ("c_max", *c_max)]
                .into_iter()
                .map(|(name, c)| LoopCurve {
                    label: format!("{name} = {} N·s/m", num(c)),
                    lp: linear_loop(c, f_hz, amplitude_m),
                })
                .collect(),
        ),
    };
    DamperLoops {
        f_hz,
        amplitude_m,
        kind,
        curves,
    }
}

/// The parameters of an MR damper as `check` prints them.
pub fn parameters_text(mr: &MrDamper) -> String {
    format!(
        "MR damper, {} model, v_max = {} V: {}",
        mr.model.label(),
        crate::project::fields::num(mr.v_max),
        parameter_list(mr)
    )
}

/// The model parameters of an MR damper with their units: `c0a = … N·s/m, …`.
pub fn parameter_list(mr: &MrDamper) -> String {
    let num = crate::project::fields::num;
    match &mr.model {
        MrModel::BoucWen(p) => format!(
            "c0a = {} N·s/m, c0b = {} N·s/(m·V), k0 = {} N/m, c1a = {} N·s/m, c1b = {} \
             N·s/(m·V), k1 = {} N/m, αa = {} N/m, αb = {} N/(m·V), γ = {} m⁻ⁿ, β = {} m⁻ⁿ, \
             A = {}, n = {}, η = {} 1/s",
            num(p.c0a),
            num(p.c0b),
            num(p.k0),
            num(p.c1a),
            num(p.c1b),
            num(p.k1),
            num(p.alpha_a),
            num(p.alpha_b),
            num(p.gamma),
            num(p.beta),
            num(p.a),
            num(p.n),
            num(p.eta)
        ),
        MrModel::Tanh(p) => format!(
            "c_va = {} N·s/m, c_vb = {} N·s/(m·V), F_ya = {} N, F_yb = {} N/V, β = {} s/m, \
             δ = {} 1/m, η = {} 1/s",
            num(p.c_va),
            num(p.c_vb),
            num(p.f_ya),
            num(p.f_yb),
            num(p.beta_xdot),
            num(p.delta_x),
            num(p.eta)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mapping_gives_the_two_states_exactly_and_clamps_between() {
        let (lo, hi, v) = (900.0, 4300.0, 2.25);
        assert_eq!(voltage(lo, lo, hi, v), 0.0);
        assert_eq!(voltage(hi, lo, hi, v), v);
        assert_eq!(voltage(2600.0, lo, hi, v), 1.125);
        assert_eq!(voltage(100.0, lo, hi, v), 0.0);
        assert_eq!(voltage(9e9, lo, hi, v), v);
        assert_eq!(voltage(1000.0, 900.0, 900.0, v), 0.0);
    }

    #[test]
    fn tanh_from_exp_is_the_library_s_tanh() {
        for k in -4000..=4000 {
            let x = k as f64 * 0.005 + 1e-7;
            assert!((tanh(x) - x.tanh()).abs() < 4e-16, "{x}");
        }
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(1e3), 1.0);
        assert_eq!(tanh(-1e300), -1.0);
        // Near 0 the error stays absolute (the force is F_y·tanh: 1e-16 of F_y).
        assert!((tanh(1e-9) - 1e-9).abs() < 2e-16);
    }

    #[test]
    fn the_published_damper_sub_steps_at_2e_5_s_on_the_motorcycle() {
        let plant = Plant::new(&crate::project::Preset::MotorcycleFront.vehicle());
        let bw = MrResolved::new(&MrDamper::bouc_wen(), &plant);
        assert_eq!(bw.h_fixed, MR_BOUC_WEN_MAX_SUBSTEP_S);
        assert_eq!(bw.base_substeps(1e-4), 5);
        // Yield over about 21 µm of relative motion (n·A/z_sat ≈ 9.35e4 1/m).
        assert!(
            (bw.yield_rate_per_m - 9.349e4).abs() < 50.0,
            "{}",
            bw.yield_rate_per_m
        );
        assert_eq!(bw.substeps(1e-4, 5, 0.1), 5);
        assert_eq!(bw.substeps(1e-4, 5, 1.0), 19);
        assert_eq!(bw.substeps(1e-4, 5, 1e6), MAX_MR_SUBSTEPS);
        assert_eq!(bw.substeps(1e-4, 5, f64::NAN), 5);
        // The tanh model's slope at ẋ = 0 against the wheel: 40 888 N·s/m · 0.06 /kg.
        let th = MrResolved::new(&MrDamper::tanh(), &plant);
        assert!(
            (th.h_fixed - 0.25 / (40_888.0 * 0.06)).abs() < 1e-7,
            "{}",
            th.h_fixed
        );
        assert_eq!(th.base_substeps(1e-4), 1);
        assert_eq!(th.base_substeps(2e-4), 2);
    }
}
