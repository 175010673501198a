//! The clairvoyant optimal bound (ride.md §4): the damping sequence `c(t) ∈ [c_min, c_max]`
//! that minimises `w·Jc + (1 − w)·Jrh` on a time test's road known in advance. It is not a
//! controller (it sees the whole road, future included) but the limit of what any
//! semi-active damper with the same bounds could do on that road, so every causal law can
//! be placed against it.
//!
//! The trajectory is discretised exactly as the simulator steps it: the classical RK4 step
//! of the linear quarter car with `c_k` held over step `k` and the road at the start, middle
//! and end of the step. Sample `j ≥ 1` (after step `j − 1`) reads `z̈_j` with the coefficient
//! of the step that led to it, as the time tests record it, so for a constant `c` or a
//! causal law's sequence the cost is the one the time tests' energies give. The cost is
//!
//! `L = Σ_{j∈W} (a·z̈_j² + b·zdeft_j²)`, `a = w / S_c`, `b = (1 − w) / S_r`,
//!
//! with `S_c`, `S_r` the reference variant's sums over the same window `W` (so `L` is the
//! weighted sum of the time indexes on `W`). Its gradient comes from the discrete adjoint of
//! the RK4 step (one backward pass through the stored trajectory), and the box-constrained
//! problem is solved by the spectral projected gradient method (Barzilai–Borwein steps,
//! non-monotone Armijo backtracking; Birgin, Martínez & Raydan 2000).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::model::Plant;
use crate::project::BumpTest;
use crate::road::{BroadbandRoad, bump_height};
use crate::sim::{Model, SimError, Simulator, rk4};

/// Seconds left out of the cost at each end of a broad-band record: the start is the
/// transient from rest, and near the end the clairvoyant sequence would exploit that
/// nothing after the record counts.
pub const END_MARGIN_S: f64 = 2.0;

/// Iterations the non-monotone line search looks back over.
const MEMORY: usize = 10;
/// Iterations the stopping rule looks back over: longer than the line search's memory, since
/// a non-monotone search may go that long without a new best cost.
const STALL: usize = 30;
/// Sufficient-decrease constant of the Armijo condition.
const ARMIJO: f64 = 1e-4;

/// A road as the stepping loop reads it: `zr_k` at `t = k·h` for `k = 0..=N` and the value
/// half a step later for every step.
#[derive(Clone, Debug)]
pub struct BoundRoad {
    pub h: f64,
    pub zr: Vec<f64>,
    pub mid: Vec<f64>,
}

impl BoundRoad {
    /// A broad-band record (the middle of a step is the mean of its ends, as in the
    /// random-road and ISO tests).
    pub fn broadband(road: &BroadbandRoad) -> BoundRoad {
        let zr: Vec<f64> = road.samples().take(road.steps() + 1).collect();
        let mid = zr.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        BoundRoad {
            h: road.dt(),
            zr,
            mid,
        }
    }

    /// The bump test's road over its duration.
    pub fn bump(b: &BumpTest, dt: f64) -> BoundRoad {
        let steps = (b.duration_s / dt).round() as usize;
        BoundRoad {
            h: dt,
            zr: (0..=steps).map(|k| bump_height(b, k as f64 * dt)).collect(),
            mid: (0..steps)
                .map(|k| bump_height(b, k as f64 * dt + 0.5 * dt))
                .collect(),
        }
    }

    /// Integration steps `N`.
    pub fn steps(&self) -> usize {
        self.mid.len()
    }
}

/// The samples the cost counts, `first..=last` (`1 ≤ first ≤ last ≤ N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    pub first: usize,
    pub last: usize,
}

impl Window {
    /// A broad-band test's window: after the test's own skipped transient and at least
    /// [`END_MARGIN_S`], up to [`END_MARGIN_S`] before the end. `None` when nothing is left.
    pub fn broadband(steps: usize, h: f64, skip_s: f64) -> Option<Window> {
        let margin = (END_MARGIN_S / h).round() as usize;
        let skip = ((skip_s / h).round() as usize).max(margin);
        let w = Window {
            first: skip + 1,
            last: steps.checked_sub(margin)?,
        };
        (w.first <= w.last).then_some(w)
    }

    /// The whole record after the start (the bump test's response is its transient).
    pub fn whole(steps: usize) -> Option<Window> {
        (steps >= 1).then_some(Window {
            first: 1,
            last: steps,
        })
    }

    #[inline(always)]
    fn contains(&self, j: usize) -> bool {
        j >= self.first && j <= self.last
    }

    /// `(start, end)` of the window, s.
    pub fn span_s(&self, h: f64) -> (f64, f64) {
        (self.first as f64 * h, self.last as f64 * h)
    }

    pub fn len(&self) -> usize {
        self.last + 1 - self.first
    }

    pub fn is_empty(&self) -> bool {
        self.last < self.first
    }
}

/// `(Σ z̈_j², Σ zdeft_j²)` over `window` of `model` driven by `road` through the simulator
/// (the same stepping as the time tests).
pub fn energies(
    model: &Model,
    road: &BoundRoad,
    window: Window,
    cancel: &AtomicBool,
) -> Result<(f64, f64), SimError> {
    let mut sim = Simulator::new(model, road.h);
    let (mut ec, mut er) = (Sum::default(), Sum::default());
    for k in 0..road.steps().min(window.last) {
        sim.step(road.zr[k], road.mid[k], road.zr[k + 1]);
        if window.contains(k + 1) {
            let p = sim.sample(road.zr[k + 1]);
            ec.add(p.z_ddot * p.z_ddot);
            er.add(p.zdeft() * p.zdeft());
        }
        sim.check(cancel)?;
    }
    sim.check_now(cancel)?;
    Ok((ec.value(), er.value()))
}

/// Neumaier's compensated sum: the cost differences the gradient check and the line search
/// compare are many orders of magnitude below the cost.
#[derive(Clone, Copy, Debug, Default)]
struct Sum {
    s: f64,
    comp: f64,
}

impl Sum {
    #[inline(always)]
    fn add(&mut self, v: f64) {
        let t = self.s + v;
        if self.s.abs() >= v.abs() {
            self.comp += (self.s - t) + v;
        } else {
            self.comp += (v - t) + self.s;
        }
        self.s = t;
    }

    fn value(&self) -> f64 {
        self.s + self.comp
    }
}

/// One bound problem: plant, road, window, bounds and the cost's two weights.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    pub plant: &'a Plant,
    pub road: &'a BoundRoad,
    pub window: Window,
    pub c_min: f64,
    pub c_max: f64,
    /// `a = w / S_c` on `Σ z̈²`.
    pub a: f64,
    /// `b = (1 − w) / S_r` on `Σ zdeft²`.
    pub b: f64,
}

/// The sums over the window of a damping sequence.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums {
    /// `Σ z̈_j²`.
    pub zdd: f64,
    /// `Σ zdeft_j²`.
    pub zdeft: f64,
}

impl Problem<'_> {
    /// Decision variables: one coefficient per step, `N`.
    pub fn len(&self) -> usize {
        self.road.steps()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Steps the cost depends on (the coefficients after the window's last sample change
    /// nothing).
    fn active_steps(&self) -> usize {
        self.window.last.min(self.len())
    }

    /// `L` and the window's sums for sequence `c`; the states `x_0 … x_N` go into `traj`
    /// when given (for [`Problem::gradient`]).
    pub fn evaluate(&self, c: &[f64], mut traj: Option<&mut Vec<[f64; 4]>>) -> (f64, Sums) {
        let p = self.plant;
        let r = self.road;
        let n = self.active_steps();
        let mut x = [0.0; 4];
        if let Some(t) = traj.as_deref_mut() {
            t.clear();
            t.reserve(n + 1);
            t.push(x);
        }
        let (mut ec, mut er) = (Sum::default(), Sum::default());
        for k in 0..n {
            let ck = c[k];
            x = rk4(p, r.h, &x, r.zr[k], r.mid[k], r.zr[k + 1], ck);
            if let Some(t) = traj.as_deref_mut() {
                t.push(x);
            }
            let j = k + 1;
            if self.window.contains(j) {
                let zdd = p.accelerations(&x, r.zr[j], ck).0;
                let zdeft = x[2] - r.zr[j];
                ec.add(zdd * zdd);
                er.add(zdeft * zdeft);
            }
        }
        let sums = Sums {
            zdd: ec.value(),
            zdeft: er.value(),
        };
        (self.a * sums.zdd + self.b * sums.zdeft, sums)
    }

    /// `∂L/∂c_k` for every step, by the discrete adjoint of the RK4 step through `traj`
    /// (the states [`Problem::evaluate`] stored for the same `c`).
    pub fn gradient(&self, c: &[f64], traj: &[[f64; 4]], grad: &mut [f64]) {
        let p = self.plant;
        let r = self.road;
        let h = r.h;
        let n = self.active_steps().min(traj.len().saturating_sub(1));
        let (k_s, kt) = (p.k, p.kt);
        let (im, iw) = (1.0 / p.m_body, 1.0 / p.m_wheel);
        grad.iter_mut().for_each(|g| *g = 0.0);
        // f(y) = [y1, (−k·(y0−y2) − c·(y1−y3))/M, y3, (k·(y0−y2) + c·(y1−y3) − kt·(y2−zr))/m]
        let f = |y: &[f64; 4], zr: f64, c: f64| {
            let fs = k_s * (y[0] - y[2]);
            let fd = c * (y[1] - y[3]);
            let ft = -kt * (y[2] - zr);
            [y[1], (-fs - fd) * im, y[3], (fs + fd + ft) * iw]
        };
        // (∂f/∂y)ᵀ·v and v·∂f/∂c at y.
        let back = |y: &[f64; 4], v: &[f64; 4], c: f64| {
            let q = v[3] * iw - v[1] * im;
            let pk = k_s * q;
            let pc = c * q;
            (
                [pk, v[0] + pc, -pk - kt * iw * v[3], v[2] - pc],
                (y[1] - y[3]) * q,
            )
        };
        let axpy = |x: &[f64; 4], k: &[f64; 4], s: f64| -> [f64; 4] {
            std::array::from_fn(|i| x[i] + s * k[i])
        };
        let mut mu = [0.0; 4];
        for k in (0..n).rev() {
            let ck = c[k];
            let j = k + 1;
            let mut g = 0.0;
            if self.window.contains(j) {
                let x1 = &traj[j];
                let zdef_dot = x1[1] - x1[3];
                let zdd = (-k_s * (x1[0] - x1[2]) - ck * zdef_dot) * im;
                let ea = 2.0 * self.a * zdd;
                let ed = 2.0 * self.b * (x1[2] - r.zr[j]);
                mu[0] -= ea * k_s * im;
                mu[1] -= ea * ck * im;
                mu[2] += ea * k_s * im + ed;
                mu[3] += ea * ck * im;
                g -= ea * zdef_dot * im;
            }
            let x = &traj[k];
            let (z0, zm) = (r.zr[k], r.mid[k]);
            let k1 = f(x, z0, ck);
            let y2 = axpy(x, &k1, 0.5 * h);
            let k2 = f(&y2, zm, ck);
            let y3 = axpy(x, &k2, 0.5 * h);
            let k3 = f(&y3, zm, ck);
            let y4 = axpy(x, &k3, h);
            // x_{k+1} = x + h/6·(k1 + 2k2 + 2k3 + k4), k4 = f(y4), y4 = x + h·k3, …
            let mut xb = mu;
            let kb4: [f64; 4] = mu.map(|v| v * h / 6.0);
            let mut kb3: [f64; 4] = mu.map(|v| v * h / 3.0);
            let mut kb2 = kb3;
            let mut kb1 = kb4;
            let (yb4, g4) = back(&y4, &kb4, ck);
            for i in 0..4 {
                xb[i] += yb4[i];
                kb3[i] += h * yb4[i];
            }
            let (yb3, g3) = back(&y3, &kb3, ck);
            for i in 0..4 {
                xb[i] += yb3[i];
                kb2[i] += 0.5 * h * yb3[i];
            }
            let (yb2, g2) = back(&y2, &kb2, ck);
            for i in 0..4 {
                xb[i] += yb2[i];
                kb1[i] += 0.5 * h * yb2[i];
            }
            let (yb1, g1) = back(x, &kb1, ck);
            for i in 0..4 {
                xb[i] += yb1[i];
            }
            grad[k] = g + g1 + g2 + g3 + g4;
            mu = xb;
        }
    }
}

/// Stopping and effort settings of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub max_iterations: usize,
    /// Stop when the best cost fell by less than this fraction over the last thirty
    /// iterations.
    pub tolerance: f64,
}

/// The optimised sequence and how the search went.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub c: Vec<f64>,
    pub cost: f64,
    pub sums: Sums,
    pub iterations: usize,
    /// Cost evaluations (each one forward pass; each iteration adds one backward pass).
    pub evaluations: usize,
    /// The stopping rule was met (not the iteration limit).
    pub converged: bool,
    /// Fraction of the window's steps with the coefficient at `c_min` or `c_max`.
    pub at_bounds: f64,
}

/// Minimise the problem's cost from `start` (clamped to the bounds). `progress` counts
/// the integration steps done (forward and backward passes), for a progress bar.
pub fn solve(
    problem: &Problem,
    start: &[f64],
    options: Options,
    cancel: &AtomicBool,
    progress: &AtomicU64,
) -> Result<Solution, SimError> {
    let n = problem.len();
    if start.len() != n {
        return Err(SimError::Internal(format!(
            "the start has {} coefficients for {n} steps",
            start.len()
        )));
    }
    let (lo, hi) = (problem.c_min, problem.c_max);
    let active = problem.active_steps() as u64;
    let cancelled = || cancel.load(Ordering::Relaxed);
    let mut c: Vec<f64> = start.iter().map(|v| v.clamp(lo, hi)).collect();
    let mut traj = Vec::new();
    let (mut f, mut sums) = problem.evaluate(&c, Some(&mut traj));
    let mut g = vec![0.0; n];
    problem.gradient(&c, &traj, &mut g);
    progress.fetch_add(3 * active, Ordering::Relaxed);
    let mut evaluations = 1;
    // Costs of the last iterations (the line search's reference) and the best cost after
    // each iteration (the stopping rule's).
    let mut history = std::collections::VecDeque::from([f]);
    let mut best_history = std::collections::VecDeque::from([f]);
    let (mut best, mut best_c, mut best_sums) = (f, c.clone(), sums);
    // First step: the component with the largest gradient may cross the whole range.
    let g_max = g.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (alpha_min, alpha_max) = (1e-30, 1e30);
    let mut alpha = if g_max > 0.0 {
        ((hi - lo) / g_max).clamp(alpha_min, alpha_max)
    } else {
        1.0
    };
    let mut d = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iterations {
        if cancelled() {
            return Err(SimError::Cancelled);
        }
        let mut gtd = 0.0;
        for k in 0..n {
            d[k] = (c[k] - alpha * g[k]).clamp(lo, hi) - c[k];
            gtd += g[k] * d[k];
        }
        if gtd >= 0.0 || !f.is_finite() {
            // Stationary on the box: no descent direction left.
            converged = true;
            break;
        }
        let f_ref = history.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut lambda = 1.0;
        let (f_t, sums_t) = loop {
            for k in 0..n {
                trial[k] = (c[k] + lambda * d[k]).clamp(lo, hi);
            }
            let (f_t, sums_t) = problem.evaluate(&trial, Some(&mut traj));
            evaluations += 1;
            progress.fetch_add(active, Ordering::Relaxed);
            if f_t <= f_ref + ARMIJO * lambda * gtd {
                break (f_t, sums_t);
            }
            if cancelled() {
                return Err(SimError::Cancelled);
            }
            // Minimiser of the quadratic through f, its slope and f_t, kept in
            // [0.1, 0.5]·λ.
            let q = -0.5 * lambda * lambda * gtd / (f_t - f - lambda * gtd);
            lambda = if q.is_finite() {
                q.clamp(0.1 * lambda, 0.5 * lambda)
            } else {
                0.5 * lambda
            };
            if lambda < 1e-12 {
                break (f64::NAN, sums_t);
            }
        };
        if !f_t.is_finite() {
            // The line search found no decrease: as stationary as rounding allows.
            converged = true;
            break;
        }
        problem.gradient(&trial, &traj, &mut g_new);
        progress.fetch_add(2 * active, Ordering::Relaxed);
        let (mut sts, mut sty) = (0.0, 0.0);
        for k in 0..n {
            let s = trial[k] - c[k];
            sts += s * s;
            sty += s * (g_new[k] - g[k]);
        }
        alpha = if sty > 0.0 {
            (sts / sty).clamp(alpha_min, alpha_max)
        } else {
            alpha_max
        };
        std::mem::swap(&mut c, &mut trial);
        std::mem::swap(&mut g, &mut g_new);
        f = f_t;
        sums = sums_t;
        iterations += 1;
        history.push_back(f);
        if history.len() > MEMORY {
            history.pop_front();
        }
        if f < best {
            best = f;
            best_c.copy_from_slice(&c);
            best_sums = sums;
        }
        best_history.push_back(best);
        if best_history.len() > STALL + 1 {
            best_history.pop_front();
        }
        if best_history.len() == STALL + 1 && best_history[0] - best <= options.tolerance * best {
            converged = true;
            break;
        }
    }
    let (f, sums, c) = (best, best_sums, best_c);
    let w = problem.window;
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let steps = (w.first - 1..w.last.min(n)).len().max(1);
    let at = c[(w.first - 1).min(n)..w.last.min(n)]
        .iter()
        .filter(|&&v| (v - lo) <= 1e-6 * span || (hi - v) <= 1e-6 * span)
        .count();
    Ok(Solution {
        cost: f,
        sums,
        iterations,
        evaluations,
        converged,
        at_bounds: at as f64 / steps as f64,
        c,
    })
}

/// The weights `w` of `w·Jc + (1 − w)·Jrh` the bound is computed for: `points` evenly
/// spaced over `[0, 1]` and the three named bounds (1, 0.5, 0), ascending, without repeats.
pub fn weights(points: usize) -> Vec<f64> {
    let mut w: Vec<f64> = NAMED.iter().map(|(w, _)| *w).collect();
    if points >= 2 {
        w.extend((0..points).map(|i| i as f64 / (points - 1) as f64));
    }
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// The named bounds: the weight on `Jc` and the name.
pub const NAMED: [(f64, &str); 3] = [
    (1.0, "optimal bound (comfort)"),
    (0.5, "optimal bound (balanced)"),
    (0.0, "optimal bound (road holding)"),
];

/// The name of the bound of weight `w`, when it is one of [`NAMED`].
pub fn name_of(w: f64) -> Option<&'static str> {
    NAMED.iter().find(|(v, _)| *v == w).map(|(_, n)| *n)
}

/// The bound of one weight, normalised by the reference on the same road and window.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundPoint {
    pub weight: f64,
    /// `Jc`, `Jrh` of the optimal sequence on the window.
    pub j_comfort: f64,
    pub j_roadholding: f64,
    /// `w·Jc + (1 − w)·Jrh`.
    pub cost: f64,
    pub iterations: usize,
    pub evaluations: usize,
    pub converged: bool,
    pub at_bounds: f64,
    /// The optimal coefficient every [`SCHEDULE_EVERY_S`] over the window, N·s/m (a view of
    /// the sequence, not all of it).
    pub schedule: Vec<f32>,
}

/// Spacing of [`BoundPoint::schedule`], s.
pub const SCHEDULE_EVERY_S: f64 = 1e-3;

/// What a bound job resolves from the project: the bound's plant and damper range, the
/// reference that normalises it, the road and the window.
#[derive(Clone, Debug)]
pub struct Setup {
    pub plant: Plant,
    pub c_min: f64,
    pub c_max: f64,
    pub reference: Model,
    pub window: Window,
    pub options: Options,
}

/// The reference's sums on the window, refused when either is zero (nothing to normalise
/// by).
pub fn reference_sums(
    setup: &Setup,
    road: &BoundRoad,
    cancel: &AtomicBool,
) -> Result<Sums, SimError> {
    let (zdd, zdeft) = energies(&setup.reference, road, setup.window, cancel)?;
    if !(zdd > 0.0 && zdeft > 0.0 && zdd.is_finite() && zdeft.is_finite()) {
        return Err(SimError::Output(format!(
            "the reference '{}' has no chassis acceleration or tire deflection on the bound's \
             window, so the indexes cannot be normalised",
            setup.reference.name
        )));
    }
    Ok(Sums { zdd, zdeft })
}

/// The bound of weight `w` on `road` (started from the reference's coefficient when it
/// is a passive damper inside the range, else from the middle of the range).
pub fn bound_point(
    setup: &Setup,
    road: &BoundRoad,
    w: f64,
    cancel: &AtomicBool,
    progress: &AtomicU64,
) -> Result<BoundPoint, SimError> {
    let s = reference_sums(setup, road, cancel)?;
    let problem = Problem {
        plant: &setup.plant,
        road,
        window: setup.window,
        c_min: setup.c_min,
        c_max: setup.c_max,
        a: w / s.zdd,
        b: (1.0 - w) / s.zdeft,
    };
    let start = match setup.reference.damper {
        crate::sim::DamperModel::Passive { c } => c.clamp(setup.c_min, setup.c_max),
        _ => 0.5 * (setup.c_min + setup.c_max),
    };
    let sol = solve(
        &problem,
        &vec![start; problem.len()],
        setup.options,
        cancel,
        progress,
    )?;
    let (jc, jrh) = (sol.sums.zdd / s.zdd, sol.sums.zdeft / s.zdeft);
    let every = ((SCHEDULE_EVERY_S / road.h).round() as usize).max(1);
    let w0 = setup.window.first - 1;
    let schedule = sol.c[w0.min(sol.c.len())..setup.window.last.min(sol.c.len())]
        .iter()
        .step_by(every)
        .map(|&v| v as f32)
        .collect();
    Ok(BoundPoint {
        weight: w,
        j_comfort: jc,
        j_roadholding: jrh,
        cost: w * jc + (1.0 - w) * jrh,
        iterations: sol.iterations,
        evaluations: sol.evaluations,
        converged: sol.converged,
        at_bounds: sol.at_bounds,
        schedule,
    })
}

/// Upper estimate of the integration steps of one bound: the reference's run, then per
/// iteration a forward and a backward pass (counted as three) and the line search's extra
/// evaluations (about one in four iterations needs one).
pub fn cost_steps(steps: usize, options: &Options) -> f64 {
    steps as f64 * (1.0 + 4.0 * (options.max_iterations as f64 + 1.0))
}

/// Iterations a bound typically takes to its tolerance (150–450 on the book's roads at
/// the default tolerance): what progress bars expect, where budgets take the limit.
pub const TYPICAL_ITERATIONS: usize = 300;

/// The integration steps [`cost_steps`] expects at the typical iteration count.
pub fn expected_steps(steps: usize, options: &Options) -> f64 {
    let typical = Options {
        max_iterations: options.max_iterations.min(TYPICAL_ITERATIONS),
        ..*options
    };
    cost_steps(steps, &typical)
}
