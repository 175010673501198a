//! The clairvoyant optimal bound (methods.md §13): the damping sequence `c(t) ∈ [c_min, c_max]`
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
use crate::sim::{Model, SimError, Simulator};

use crate::project::limits::BOUND_END_MARGIN_S as END_MARGIN_S;

/// Iterations the non-monotone line search looks back over.
const MEMORY: usize = 10;
/// Iterations the stopping rule looks back over: longer than the line search's memory, since
/// a non-monotone search may go that long without a new best cost.
const STALL: usize = 30;
/// Samples summed plainly before the block's sum is added compensated.
const BLOCK: usize = 256;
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

    /// The same road read by a step `m` times longer: `zr` every `m` samples and each
    /// coarse step's middle from the fine road's own values at that time (a sample when
    /// `m` is even, a step's middle when it is odd), so both grids drive the plant over
    /// one road. `⌊N/m⌋` steps.
    pub fn coarse(&self, m: usize) -> BoundRoad {
        let m = m.max(1);
        let n = self.steps() / m;
        BoundRoad {
            h: self.h * m as f64,
            zr: (0..=n).map(|k| self.zr[k * m]).collect(),
            mid: (0..n)
                .map(|k| {
                    if m.is_multiple_of(2) {
                        self.zr[k * m + m / 2]
                    } else {
                        self.mid[k * m + m / 2]
                    }
                })
                .collect(),
        }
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
    /// `END_MARGIN_S`, up to `END_MARGIN_S` before the end. `None` when nothing is left.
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

    /// The samples of a grid `m` times coarser (its sample `j` is this grid's `j·m`) that
    /// cover this window: from the first at or after its start to the first at or after
    /// its end (so the coarse coefficient held over the window's last steps is optimised
    /// too), at most `steps`; `None` when no coarse sample falls inside the window.
    pub fn coarse(&self, m: usize, steps: usize) -> Option<Window> {
        let m = m.max(1);
        let w = Window {
            first: self.first.div_ceil(m).max(1),
            last: self.last.div_ceil(m).min(steps),
        };
        (w.first <= w.last && w.first * m <= self.last).then_some(w)
    }

    /// `(start, end)` of the window, s.
    pub fn span_s(&self, h: f64) -> (f64, f64) {
        (self.first as f64 * h, self.last as f64 * h)
    }

    /// Whether road `road` covers the window.
    pub fn fits(&self, road: &BoundRoad) -> Result<(), SimError> {
        if road.steps() < self.last {
            return Err(SimError::Internal(format!(
                "the road has {} steps, the window ends at {}",
                road.steps(),
                self.last
            )));
        }
        Ok(())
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
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sums {
    /// `Σ z̈_j²`.
    pub zdd: f64,
    /// `Σ zdeft_j²`.
    pub zdeft: f64,
}

impl Problem<'_> {
    /// Decision variables: one coefficient per step, `N`.
    pub fn steps(&self) -> usize {
        self.road.steps()
    }

    /// Steps the cost depends on (the coefficients after the window's last sample change
    /// nothing).
    fn active_steps(&self) -> usize {
        self.window.last.min(self.steps())
    }

    /// `L` and the window's sums for sequence `c`; the states `x_0 … x_N` go into `traj`
    /// when given (for [`Problem::gradient`]).
    pub fn evaluate(&self, c: &[f64], traj: Option<&mut Vec<[f64; 4]>>) -> (f64, Sums) {
        match traj {
            Some(t) => self.forward::<true>(c, t),
            None => self.forward::<false>(c, &mut Vec::new()),
        }
    }

    fn lin(&self) -> Lin {
        Lin::new(self.plant, self.road.h)
    }

    /// The forward pass, the states kept when `KEEP`, the window's squares summed in blocks
    /// whose sums are added compensated. A step at `c_min` or `c_max` (most of them, near
    /// the optimum) is the tabulated affine map of the same RK4 step.
    fn forward<const KEEP: bool>(&self, c: &[f64], traj: &mut Vec<[f64; 4]>) -> (f64, Sums) {
        let r = self.road;
        let lin = self.lin();
        let tables = [
            StepTable::new(&lin, self.c_min),
            StepTable::new(&lin, self.c_max),
        ];
        let n = self.active_steps().min(c.len());
        if KEEP {
            traj.clear();
            traj.resize(n + 1, [0.0; 4]);
        }
        let mut x = [0.0; 4];
        let (mut ec, mut er) = (Sum::default(), Sum::default());
        let (mut bc, mut br) = (0.0, 0.0);
        let first = self.window.first;
        for k in 0..n {
            let ck = c[k];
            let z = [r.zr[k], r.mid[k], r.zr[k + 1]];
            x = match tables.iter().find(|t| t.c == ck) {
                Some(t) => t.apply(&x, &z),
                None => lin.step(&x, &z, ck),
            };
            if KEEP {
                traj[k + 1] = x;
            }
            // Samples before the window are not counted; after it nothing is stepped.
            if k + 1 >= first {
                let zdd = lin.zdd(&x, ck);
                let zdeft = x[2] - z[2];
                bc += zdd * zdd;
                br += zdeft * zdeft;
                if (k + 1).is_multiple_of(BLOCK) {
                    ec.add(bc);
                    er.add(br);
                    (bc, br) = (0.0, 0.0);
                }
            }
        }
        ec.add(bc);
        er.add(br);
        let sums = Sums {
            zdd: ec.value(),
            zdeft: er.value(),
        };
        (self.a * sums.zdd + self.b * sums.zdeft, sums)
    }

    /// `∂L/∂c_k` for every step, by the discrete adjoint of the RK4 step through `traj`
    /// (the states [`Problem::evaluate`] stored for the same `c`).
    pub fn gradient(&self, c: &[f64], traj: &[[f64; 4]], grad: &mut [f64]) {
        let r = self.road;
        let lin = self.lin();
        let tables = [
            StepTable::new(&lin, self.c_min),
            StepTable::new(&lin, self.c_max),
        ];
        let n = self.active_steps().min(traj.len().saturating_sub(1));
        let (k_s, im) = (lin.k, lin.im);
        grad.iter_mut().for_each(|g| *g = 0.0);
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
            let z = [r.zr[k], r.mid[k], r.zr[k + 1]];
            let (xb, gs) = match tables.iter().find(|t| t.c == ck) {
                Some(t) => t.back(&traj[k], &z, &mu),
                None => lin.back(&traj[k], &z, ck, &mu),
            };
            grad[k] = g + gs;
            mu = xb;
        }
    }
}

/// The linear quarter car's right-hand side and its RK4 step, `x = [z, ż, zt, żt]`:
/// `f(y) = [y1, (−k·(y0−y2) − c·(y1−y3))/M, y3, (k·(y0−y2) + c·(y1−y3) − kt·(y2−zr))/m]`.
#[derive(Clone, Copy, Debug)]
struct Lin {
    h: f64,
    k: f64,
    kt: f64,
    im: f64,
    iw: f64,
}

impl Lin {
    fn new(p: &Plant, h: f64) -> Lin {
        Lin {
            h,
            k: p.k,
            kt: p.kt,
            im: 1.0 / p.m_body,
            iw: 1.0 / p.m_wheel,
        }
    }

    #[inline(always)]
    fn f(&self, y: &[f64; 4], zr: f64, c: f64) -> [f64; 4] {
        let fs = self.k * (y[0] - y[2]);
        let fd = c * (y[1] - y[3]);
        let ft = -self.kt * (y[2] - zr);
        [y[1], (-fs - fd) * self.im, y[3], (fs + fd + ft) * self.iw]
    }

    /// `∂f/∂c` at `y` (the road term does not depend on `c`).
    #[inline(always)]
    fn f_c(&self, y: &[f64; 4]) -> [f64; 4] {
        let v = y[1] - y[3];
        [0.0, -v * self.im, 0.0, v * self.iw]
    }

    /// Chassis acceleration `z̈` at `y` with coefficient `c`.
    #[inline(always)]
    fn zdd(&self, y: &[f64; 4], c: f64) -> f64 {
        (-self.k * (y[0] - y[2]) - c * (y[1] - y[3])) * self.im
    }

    /// The stage states `y2, y3, y4` and slopes `k1 … k4` of the step.
    #[inline(always)]
    fn stages(&self, x: &[f64; 4], z: &[f64; 3], c: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let h = self.h;
        let k1 = self.f(x, z[0], c);
        let y2 = std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]);
        let k2 = self.f(&y2, z[1], c);
        let y3 = std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]);
        let k3 = self.f(&y3, z[1], c);
        let y4 = std::array::from_fn(|i| x[i] + h * k3[i]);
        let k4 = self.f(&y4, z[2], c);
        ([*x, y2, y3, y4], [k1, k2, k3, k4])
    }

    /// One RK4 step from `x` with the road `z = [zr0, zr_mid, zr1]` and coefficient `c`.
    #[inline(always)]
    fn step(&self, x: &[f64; 4], z: &[f64; 3], c: f64) -> [f64; 4] {
        let (_, [k1, k2, k3, k4]) = self.stages(x, z, c);
        std::array::from_fn(|i| x[i] + self.h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// The step and its derivative with respect to `c` (forward mode through the stages).
    fn step_dc(&self, x: &[f64; 4], z: &[f64; 3], c: f64) -> ([f64; 4], [f64; 4]) {
        let h = self.h;
        let (y, k) = self.stages(x, z, c);
        // d(k_i)/dc = ∂f/∂c(y_i) + ∂f/∂y·d(y_i)/dc, with ∂f/∂y·v = f(v, 0, c).
        let dk1 = self.f_c(&y[0]);
        let dy2: [f64; 4] = std::array::from_fn(|i| 0.5 * h * dk1[i]);
        let dk2 = add(self.f_c(&y[1]), self.f(&dy2, 0.0, c));
        let dy3: [f64; 4] = std::array::from_fn(|i| 0.5 * h * dk2[i]);
        let dk3 = add(self.f_c(&y[2]), self.f(&dy3, 0.0, c));
        let dy4: [f64; 4] = std::array::from_fn(|i| h * dk3[i]);
        let dk4 = add(self.f_c(&y[3]), self.f(&dy4, 0.0, c));
        let x1 = std::array::from_fn(|i| {
            x[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i])
        });
        let dx1 =
            std::array::from_fn(|i| h / 6.0 * (dk1[i] + 2.0 * dk2[i] + 2.0 * dk3[i] + dk4[i]));
        (x1, dx1)
    }

    /// Back through one step: `(∂x_{k+1}/∂x_k)ᵀ·μ` and `μ·∂x_{k+1}/∂c_k`.
    fn back(&self, x: &[f64; 4], z: &[f64; 3], c: f64, mu: &[f64; 4]) -> ([f64; 4], f64) {
        let h = self.h;
        let (y, _) = self.stages(x, z, c);
        // (∂f/∂y)ᵀ·v and v·∂f/∂c at y.
        let back = |y: &[f64; 4], v: &[f64; 4]| {
            let q = v[3] * self.iw - v[1] * self.im;
            let pk = self.k * q;
            let pc = c * q;
            (
                [pk, v[0] + pc, -pk - self.kt * self.iw * v[3], v[2] - pc],
                (y[1] - y[3]) * q,
            )
        };
        // x_{k+1} = x + h/6·(k1 + 2k2 + 2k3 + k4), k_i = f(y_i), y4 = x + h·k3, …
        let mut xb = *mu;
        let kb4: [f64; 4] = mu.map(|v| v * h / 6.0);
        let mut kb3: [f64; 4] = mu.map(|v| v * h / 3.0);
        let mut kb2 = kb3;
        let mut kb1 = kb4;
        let (yb4, g4) = back(&y[3], &kb4);
        for i in 0..4 {
            xb[i] += yb4[i];
            kb3[i] += h * yb4[i];
        }
        let (yb3, g3) = back(&y[2], &kb3);
        for i in 0..4 {
            xb[i] += yb3[i];
            kb2[i] += 0.5 * h * yb3[i];
        }
        let (yb2, g2) = back(&y[1], &kb2);
        for i in 0..4 {
            xb[i] += yb2[i];
            kb1[i] += 0.5 * h * yb2[i];
        }
        let (yb1, g1) = back(&y[0], &kb1);
        for i in 0..4 {
            xb[i] += yb1[i];
        }
        (xb, g1 + g2 + g3 + g4)
    }
}

fn add(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// The RK4 step at one coefficient as the affine map it is, with its derivative in `c`:
/// `x' = P·x + Q·z`, `∂x'/∂c = P′·x + Q′·z` (`z = [zr0, zr_mid, zr1]`), built by stepping
/// unit vectors, so it is the same step evaluated with fewer and shorter dependency chains.
#[derive(Clone, Debug)]
struct StepTable {
    c: f64,
    /// Columns of `P`, then of `Q`.
    cols: [[f64; 4]; 7],
    /// Columns of `P′`, then of `Q′`.
    dcols: [[f64; 4]; 7],
}

impl StepTable {
    fn new(lin: &Lin, c: f64) -> StepTable {
        let mut cols = [[0.0; 4]; 7];
        let mut dcols = [[0.0; 4]; 7];
        for j in 0..7 {
            let mut x = [0.0; 4];
            let mut z = [0.0; 3];
            if j < 4 {
                x[j] = 1.0;
            } else {
                z[j - 4] = 1.0;
            }
            (cols[j], dcols[j]) = lin.step_dc(&x, &z, c);
        }
        StepTable { c, cols, dcols }
    }

    #[inline(always)]
    fn combine(cols: &[[f64; 4]; 7], x: &[f64; 4], z: &[f64; 3]) -> [f64; 4] {
        std::array::from_fn(|i| {
            (cols[0][i] * x[0] + cols[1][i] * x[1])
                + (cols[2][i] * x[2] + cols[3][i] * x[3])
                + (cols[4][i] * z[0] + cols[5][i] * z[1] + cols[6][i] * z[2])
        })
    }

    #[inline(always)]
    fn apply(&self, x: &[f64; 4], z: &[f64; 3]) -> [f64; 4] {
        Self::combine(&self.cols, x, z)
    }

    /// `(Pᵀ·μ, μ·(P′·x + Q′·z))`.
    #[inline(always)]
    fn back(&self, x: &[f64; 4], z: &[f64; 3], mu: &[f64; 4]) -> ([f64; 4], f64) {
        let dot =
            |a: &[f64; 4], b: &[f64; 4]| (a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3]);
        let xb = std::array::from_fn(|j| dot(&self.cols[j], mu));
        let dx = Self::combine(&self.dcols, x, z);
        (xb, dot(&dx, mu))
    }
}

/// Coarse steps per wheel-hop period the automatic coarsening keeps (methods.md §13.2:
/// at 140 a held coarse sequence costs within 0.2 % of the fine optimum on the book's
/// motorcycle; at 70 up to 0.7 %).
pub const STEPS_PER_WHEEL_HOP: f64 = 140.0;

/// `fine_iterations` of the accurate setting (methods.md §13.2).
pub const ACCURATE_FINE_ITERATIONS: usize = 30;

/// Fewest coarse steps per wheel-hop period an explicit coarsening may leave.
pub const MIN_STEPS_PER_WHEEL_HOP: f64 = 20.0;

/// The largest coarsening (at least 1) whose step `m·dt` divides the wheel-hop period of
/// `plant` into at least `steps_per_hop` steps and still resolves the damping up to `c_max`
/// as the validation asks of the simulator's own step
/// (`c_max·(1/m_w + 1/m_b)·m·dt ≤ crate::project::limits::MAX_DAMPING_RATE_TIMES_DT`).
pub fn most_coarsening(plant: &Plant, dt: f64, c_max: f64, steps_per_hop: f64) -> usize {
    let by_hop = 1.0 / (steps_per_hop * plant.wheel_hop_hz() * dt);
    let by_damping = crate::project::limits::MAX_DAMPING_RATE_TIMES_DT
        / (c_max * (1.0 / plant.m_wheel + 1.0 / plant.m_body) * dt);
    let m = by_hop.min(by_damping);
    if m.is_finite() && m >= 1.0 {
        m.floor().min(1e6) as usize
    } else {
        1
    }
}

/// The coarsening [`STEPS_PER_WHEEL_HOP`] allows for `plant` stepped by `dt` with dampings
/// up to `c_max` ([`most_coarsening`]), at most 64.
pub fn auto_coarsening(plant: &Plant, dt: f64, c_max: f64) -> usize {
    most_coarsening(plant, dt, c_max, STEPS_PER_WHEEL_HOP).clamp(1, 64)
}

/// Stopping and effort settings of [`solve`] and [`solve_coarse_to_fine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub max_iterations: usize,
    /// Stop when the best cost fell by less than this fraction over the last thirty
    /// iterations.
    pub tolerance: f64,
    /// Simulator steps per step of the grid the sequence is optimised on (1: the
    /// simulator's own grid).
    pub coarsening: usize,
    /// Most iterations on the simulator's grid after the coarse solve (0: none, the held
    /// coarse sequence is the answer).
    pub refine_iterations: usize,
}

impl Options {
    /// The settings of a project's bound on `plant` stepped by `dt`, dampings up to
    /// `c_max` (`coarsening: 0` resolved by [`auto_coarsening`]).
    pub fn of(b: &crate::project::OptimalBound, plant: &Plant, dt: f64, c_max: f64) -> Options {
        Options {
            max_iterations: b.max_iterations,
            tolerance: b.tolerance,
            coarsening: match b.coarsening {
                0 => auto_coarsening(plant, dt, c_max),
                m => m,
            },
            refine_iterations: b.fine_iterations,
        }
    }

    /// Whether a frontier's weights warm-start from their anchors ([`groups`]): when the
    /// sequence is optimised coarse to fine. On the simulator's own grid every weight starts
    /// cold, as before the coarse grid existed (the single-grid solve is the reference the
    /// coarse-to-fine answers are measured against).
    pub fn warm_starts(&self) -> bool {
        self.coarsening > 1
    }

    /// Plain [`solve`] settings on one grid.
    pub fn single(max_iterations: usize, tolerance: f64) -> Options {
        Options {
            max_iterations,
            tolerance,
            coarsening: 1,
            refine_iterations: 0,
        }
    }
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
    let n = problem.steps();
    check_start(start, n)?;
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
        if !f.is_finite() {
            break;
        }
        if gtd >= 0.0 {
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
    Ok(Solution {
        cost: f,
        sums,
        iterations,
        evaluations,
        converged,
        at_bounds: at_bounds(problem, &c),
        c,
    })
}

/// A start sequence must have one coefficient per step.
fn check_start(start: &[f64], n: usize) -> Result<(), SimError> {
    if start.len() != n {
        return Err(SimError::Internal(format!(
            "the start has {} coefficients for {n} steps",
            start.len()
        )));
    }
    Ok(())
}

/// Fraction of the window's steps of `c` at `c_min` or `c_max`.
fn at_bounds(problem: &Problem, c: &[f64]) -> f64 {
    let (lo, hi, w, n) = (problem.c_min, problem.c_max, problem.window, c.len());
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let steps = (w.first - 1..w.last.min(n)).len().max(1);
    let at = c[(w.first - 1).min(n)..w.last.min(n)]
        .iter()
        .filter(|&&v| (v - lo) <= 1e-6 * span || (hi - v) <= 1e-6 * span)
        .count();
    at as f64 / steps as f64
}

/// Minimise the problem's cost from the constant `start`, coarse to fine: the sequence
/// is optimised on a grid [`Options::coarsening`] times coarser (the road read there by
/// [`BoundRoad::coarse`], the cost's sums taken at the coarse samples and scaled to the
/// fine grid's), then held over each coarse step on the simulator's grid and costed there.
/// A held sequence is a damping history the damper could follow, so its fine cost is an
/// honest value of the bound, never below the fine optimum. With
/// [`Options::refine_iterations`] the fine problem goes on from it for at most that many
/// iterations. Iterations and evaluations count both grids'.
pub fn solve_coarse_to_fine(
    problem: &Problem,
    start: &[f64],
    options: Options,
    cancel: &AtomicBool,
    progress: &AtomicU64,
) -> Result<Solution, SimError> {
    let n = problem.steps();
    let m = options.coarsening.max(1);
    let coarse_road = (m > 1).then(|| problem.road.coarse(m));
    let coarse = coarse_road.as_ref().and_then(|road| {
        let window = problem.window.coarse(m, road.steps())?;
        Some(Problem {
            road,
            window,
            a: problem.a * m as f64,
            b: problem.b * m as f64,
            ..*problem
        })
    });
    let Some(coarse) = coarse else {
        let opts = Options {
            max_iterations: options.max_iterations + options.refine_iterations,
            ..options
        };
        return solve(problem, start, opts, cancel, progress);
    };
    check_start(start, n)?;
    // The start read on the coarse grid: each coarse step's first fine coefficient.
    let coarse_start: Vec<f64> = (0..coarse.steps()).map(|k| start[k * m]).collect();
    let sol = solve(&coarse, &coarse_start, options, cancel, progress)?;
    let last = sol
        .c
        .last()
        .copied()
        .unwrap_or(0.5 * (problem.c_min + problem.c_max));
    let held: Vec<f64> = (0..n)
        .map(|k| sol.c.get(k / m).copied().unwrap_or(last))
        .collect();
    if options.refine_iterations > 0 {
        let fine = solve(
            problem,
            &held,
            Options {
                max_iterations: options.refine_iterations,
                ..options
            },
            cancel,
            progress,
        )?;
        return Ok(Solution {
            iterations: sol.iterations + fine.iterations,
            evaluations: sol.evaluations + fine.evaluations,
            converged: sol.converged && fine.converged,
            ..fine
        });
    }
    let (cost, sums) = problem.evaluate(&held, None);
    progress.fetch_add(problem.active_steps() as u64, Ordering::Relaxed);
    Ok(Solution {
        cost,
        sums,
        iterations: sol.iterations,
        evaluations: sol.evaluations + 1,
        converged: sol.converged,
        at_bounds: at_bounds(problem, &held),
        c: held,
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// The optimal damping sequence, N·s/m, held over runs of `c_every` steps of the
    /// simulator's grid: `c_k = c[k / c_every]` over every step of the road (the window's
    /// and the margins'). See [`BoundPoint::sequence`].
    #[serde(default)]
    pub c: std::sync::Arc<[f64]>,
    #[serde(default)]
    pub c_every: usize,
    /// For a named bound ([`NAMED`]): its damping against time over the window with the
    /// road and the suspension deflection's velocity it acts on.
    #[serde(default)]
    pub trace: Option<std::sync::Arc<BoundTrace>>,
}

/// Most samples of a [`BoundTrace`]: longer windows are sampled every few steps.
pub const TRACE_SAMPLES: usize = 120_000;

/// A bound's damping sequence over its window, sampled where the sequence may change (its
/// held runs), with the road and the suspension deflection's velocity at those samples.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoundTrace {
    /// Time of each sample, s: the start of a step.
    pub t_s: Vec<f64>,
    /// The damping over the step starting there, N·s/m.
    pub c: Vec<f64>,
    /// Road height `zr`, m.
    pub zr_m: Vec<f64>,
    /// Suspension deflection velocity `żdef = ż − żt`, m/s (the state at the step's start).
    pub zdef_dot_m_s: Vec<f64>,
}

impl Problem<'_> {
    /// The trace of sequence `c` over the window: one forward pass, sampled every
    /// `every` steps (or more, to stay within [`TRACE_SAMPLES`]).
    pub fn trace(&self, c: &[f64], every: usize) -> BoundTrace {
        let mut traj = Vec::new();
        self.evaluate(c, Some(&mut traj));
        let (first, last) = (
            self.window.first,
            self.window.last.min(traj.len().saturating_sub(1)),
        );
        let span = last.saturating_sub(first) + 1;
        let stride = every.max(1) * span.div_ceil(TRACE_SAMPLES * every.max(1)).max(1);
        let mut out = BoundTrace::default();
        // Sample at the held runs' starts, so each sample's `c` holds until the next.
        let start = first.div_ceil(every.max(1)) * every.max(1);
        for k in (start..last.min(c.len())).step_by(stride) {
            let x = traj[k];
            out.t_s.push(k as f64 * self.road.h);
            out.c.push(c[k]);
            out.zr_m.push(self.road.zr[k]);
            out.zdef_dot_m_s.push(x[1] - x[3]);
        }
        out
    }
}

impl BoundPoint {
    /// The damping sequence on the simulator's grid, `steps` long (`None` when the point
    /// holds none of that length).
    pub fn sequence(&self, steps: usize) -> Option<Vec<f64>> {
        let every = self.c_every.max(1);
        (self.c.len() == steps.div_ceil(every) && steps > 0)
            .then(|| (0..steps).map(|k| self.c[k / every]).collect())
    }
}

/// `c` in runs of `every` equal values (the coarse grid's steps), or as it is when it
/// does not hold so.
fn held_runs(c: &[f64], every: usize) -> (std::sync::Arc<[f64]>, usize) {
    let every = every.max(1);
    let held = c
        .chunks(every)
        .all(|run| run.iter().all(|v| v.to_bits() == run[0].to_bits()));
    if every > 1 && held {
        (c.chunks(every).map(|run| run[0]).collect(), every)
    } else {
        (c.into(), 1)
    }
}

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

/// The named weight a frontier weight warm-starts from: the nearest of [`NAMED`] (ties
/// go to 0.5). A named weight is its own anchor and starts cold. A pure function of the
/// weight, so a weight's bound never depends on which other weights the frontier has, and
/// a weight computed once is kept whatever the frontier's size.
pub fn anchor_of(w: f64) -> f64 {
    let mut best = 0.5;
    for (a, _) in NAMED {
        if (w - a).abs() < (w - best).abs() {
            best = a;
        }
    }
    best
}

/// The frontier's weights (ascending, as [`weights`] gives them) grouped by their anchor
/// ([`anchor_of`]): per anchor (0.5 first, then 0 and 1) the anchor and its other weights,
/// nearest first. Without `warm` every weight is a group of its own, started cold (the
/// named ones first).
pub fn groups(weights: &[f64], warm: bool) -> Vec<(f64, Vec<f64>)> {
    if !warm {
        // The named bounds first (the balanced one leading), so they are drawn early.
        let mut single: Vec<(f64, Vec<f64>)> = weights.iter().map(|&w| (w, vec![w])).collect();
        single.sort_by_key(|(w, _)| match name_of(*w) {
            Some(_) if *w == 0.5 => 0,
            Some(_) => 1,
            None => 2,
        });
        return single;
    }
    let mut out: Vec<(f64, Vec<f64>)> = Vec::new();
    for a in [0.5, 0.0, 1.0] {
        let mut members: Vec<f64> = weights
            .iter()
            .copied()
            .filter(|&w| anchor_of(w) == a)
            .collect();
        members.sort_by(|x, y| (x - a).abs().total_cmp(&(y - a).abs()).then(x.total_cmp(y)));
        if !members.is_empty() {
            out.push((a, members));
        }
    }
    out
}

/// Relative slack of [`suspect`]'s comparisons: a held coarse sequence's fine cost is
/// that close to the coarse optimum's, not closer.
const GUARD_SLACK: f64 = 1e-3;

/// Whether a warm-started point looks stuck in a worse basin (the problem is not convex):
/// its cost above what a sequence solved before it (its anchor's) gives at its weight (each
/// solved point is a damping history, so `w·Jc + (1 − w)·Jrh` of it bounds the optimum),
/// or, moving towards comfort, a higher `Jc` than the point before (towards road holding,
/// a higher `Jrh`): the optimum's indexes move monotonically with the weight.
pub fn suspect(solved: &[BoundPoint], p: &BoundPoint) -> bool {
    let w = p.weight;
    let best_known = solved
        .iter()
        .map(|q| w * q.j_comfort + (1.0 - w) * q.j_roadholding)
        .fold(f64::INFINITY, f64::min);
    if p.cost > best_known * (1.0 + GUARD_SLACK) {
        return true;
    }
    solved.last().is_some_and(|q| {
        (w > q.weight && p.j_comfort > q.j_comfort * (1.0 + GUARD_SLACK))
            || (w < q.weight && p.j_roadholding > q.j_roadholding * (1.0 + GUARD_SLACK))
    })
}

/// What a running group of weights has done, for progress read-outs: the integration
/// steps of its solves, the weight being solved (its bits) and the weights finished.
#[derive(Debug, Default)]
pub struct GroupProgress {
    pub steps: AtomicU64,
    pub weight: AtomicU64,
    pub finished: std::sync::atomic::AtomicUsize,
}

/// The bounds of the weights `members` (one group of [`groups`]) on `road`, in order. The
/// group's anchor (its named weight, [`anchor_of`]) starts cold: from the reference's
/// coefficient when it is a passive damper inside the range, else from the middle of the
/// range. Every other weight starts from the anchor's sequence — `anchor` when it was
/// solved before, else the anchor's solution in this group, which must then be the first
/// member — and falls back to the cold start when [`suspect`] finds the warm answer stuck
/// (the lower of the two is kept). Each normalised by the reference on the same road and
/// window. Cancelled after some weights finished, the finished ones are returned (each is
/// complete, and a pure function of its weight).
pub(crate) fn bound_group(
    setup: &Setup,
    road: &BoundRoad,
    anchor: Option<&BoundPoint>,
    members: &[f64],
    cancel: &AtomicBool,
    group: &GroupProgress,
) -> Result<Vec<BoundPoint>, SimError> {
    let progress = &group.steps;
    let s = reference_sums(setup, road, cancel)?;
    let start = match setup.reference.damper {
        crate::sim::DamperModel::Passive { c } => c.clamp(setup.c_min, setup.c_max),
        _ => 0.5 * (setup.c_min + setup.c_max),
    };
    let n = road.steps();
    let point = |problem: &Problem, w: f64, sol: Solution| {
        let (jc, jrh) = (sol.sums.zdd / s.zdd, sol.sums.zdeft / s.zdeft);
        let (c, c_every) = held_runs(&sol.c, setup.options.coarsening);
        let trace = name_of(w).map(|_| std::sync::Arc::new(problem.trace(&sol.c, c_every)));
        BoundPoint {
            weight: w,
            j_comfort: jc,
            j_roadholding: jrh,
            cost: w * jc + (1.0 - w) * jrh,
            iterations: sol.iterations,
            evaluations: sol.evaluations,
            converged: sol.converged,
            at_bounds: sol.at_bounds,
            c,
            c_every,
            trace,
        }
    };
    let mut solved: Vec<BoundPoint> = Vec::with_capacity(members.len());
    let mut anchor: Option<BoundPoint> = anchor.cloned();
    for &w in members {
        group.weight.store(w.to_bits(), Ordering::Relaxed);
        // Its cost is w·Jc + (1 − w)·Jrh against the reference.
        let problem = Problem {
            plant: &setup.plant,
            road,
            window: setup.window,
            c_min: setup.c_min,
            c_max: setup.c_max,
            a: w / s.zdd,
            b: (1.0 - w) / s.zdeft,
        };
        let cold =
            || solve_coarse_to_fine(&problem, &vec![start; n], setup.options, cancel, progress);
        let warm = anchor
            .as_ref()
            .filter(|a| a.weight != w)
            .and_then(|a| Some((a, a.sequence(n)?)));
        let solution = match warm {
            None => cold().map(|sol| point(&problem, w, sol)),
            Some((a, c)) => solve_coarse_to_fine(&problem, &c, setup.options, cancel, progress)
                .map(|warm| point(&problem, w, warm))
                .and_then(|p| {
                    if !suspect(std::slice::from_ref(a), &p) {
                        return Ok(p);
                    }
                    let q = cold().map(|sol| point(&problem, w, sol))?;
                    let (iterations, evaluations) =
                        (p.iterations + q.iterations, p.evaluations + q.evaluations);
                    let best = if q.cost <= p.cost { q } else { p };
                    Ok(BoundPoint {
                        iterations,
                        evaluations,
                        ..best
                    })
                }),
        };
        match solution {
            Ok(p) => {
                if anchor.is_none() {
                    anchor = Some(p.clone());
                }
                solved.push(p);
                group.finished.fetch_add(1, Ordering::Relaxed);
            }
            Err(SimError::Cancelled) if !solved.is_empty() => return Ok(solved),
            Err(e) => return Err(e),
        }
    }
    Ok(solved)
}

/// Upper estimate of the integration steps of one bound: the reference's run, then per
/// iteration a forward and a backward pass (counted as three) and the line search's extra
/// evaluations (about one in four iterations needs one), on the coarse grid; the held
/// sequence's fine pass; and the fine iterations of the refinement.
pub fn cost_steps(steps: usize, options: &Options) -> f64 {
    let passes = |iterations: usize| 4.0 * (iterations as f64 + 1.0);
    let n = steps as f64;
    let m = options.coarsening.max(1) as f64;
    let refine = if options.refine_iterations > 0 {
        n * passes(options.refine_iterations)
    } else {
        n
    };
    n + n / m * passes(options.max_iterations) + refine
}

/// Iterations a bound typically takes to its tolerance (90–310 on the book's 60 s road at
/// the default tolerance, coarse to fine and warm-started; 250–720 on the simulator's grid
/// to 1e-5): what progress bars expect, where budgets take the limit.
pub(crate) const TYPICAL_ITERATIONS: usize = 200;

/// The integration steps [`cost_steps`] expects at the typical iteration count.
pub(crate) fn expected_steps(steps: usize, options: &Options) -> f64 {
    let typical = Options {
        max_iterations: options.max_iterations.min(TYPICAL_ITERATIONS),
        ..*options
    };
    cost_steps(steps, &typical)
}
