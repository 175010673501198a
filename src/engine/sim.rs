//! Fixed-step RK4 integration of the quarter car with a sampled semi-active controller
//! (methods.md §2, §3, §9).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::{Law, Measurement};
use crate::model::Plant;
use crate::mr::{self, MrResolved, MrStates};
use crate::project::{Damper, Project, Variant, Vehicle};

/// How often (in steps) the inner loops look at the cancel flag and the state's finiteness.
pub(crate) const CHECK_EVERY: u64 = 4096;

/// State components (m, m/s) smaller than this are set to zero at each check.
pub(crate) const FLUSH_BELOW: f64 = 1e-200;

/// Why a simulation stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(
        "simulation of variant '{variant}' diverged{during}: non-finite state found at \
         t = {t_s:.4} s; reduce dt_s or check the parameters"
    )]
    Diverged {
        variant: String,
        t_s: f64,
        /// Which analysis, e.g. " during Algorithm 1 at 2.000 Hz" (empty when unknown).
        during: String,
    },
    /// A result came out infinite or NaN although the state stayed finite (an overflow).
    #[error("variant '{variant}' gave a non-finite {what}{during}; check the parameters")]
    NotFinite {
        variant: String,
        /// What and where, e.g. "chassis acceleration z̈ at t = 1.2000 s".
        what: String,
        during: String,
    },
    /// Writing a result failed (disk full, closed output, memory).
    #[error("{0}")]
    Output(String),
    #[error("cancelled")]
    Cancelled,
    /// A bug: a job panicked (the message is the panic's).
    #[error("internal error: {0}")]
    Internal(String),
}

impl SimError {
    /// Name the analysis a divergence happened in.
    pub fn during(self, what: &str) -> SimError {
        match self {
            SimError::Diverged { variant, t_s, .. } => SimError::Diverged {
                variant,
                t_s,
                during: format!(" during {what}"),
            },
            SimError::NotFinite {
                variant, what: w, ..
            } => SimError::NotFinite {
                variant,
                what: w,
                during: format!(" during {what}"),
            },
            other => other,
        }
    }
}

/// The measured cost of a half car's step in quarter-car steps (benchmarks.md, "The half
/// car"), for the work estimates and the progress.
pub(crate) const HALF_CAR_STEP_COST: f64 = 4.0;

/// The measured cost of a whole RK4 step of a quarter car (end-stops, lift-off or a
/// lagging coefficient) in tabulated steps (benchmarks.md, "The work estimate").
pub(crate) const RK4_STEP_COST: f64 = 3.5;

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
        /// An MR damper driven through the command mapping (then `actuator_rate` is
        /// `None`: the model has its own voltage lag); `None`: the ideal damper.
        mr: Option<Box<MrResolved>>,
    },
}

/// A variant resolved against its project: the plant and the damper with every default
/// filled in. This is what the analyses simulate.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// The plant; of a half car, its front corner's quarter car.
    pub plant: Plant,
    /// The damper; of a half car, the front one.
    pub damper: DamperModel,
    /// The half car, when the variant's vehicle is one (halfcar.md): its simulations then
    /// run on it, and `plant` and `damper` describe its front corner.
    pub half: Option<Box<crate::halfcar::model::HalfModel>>,
    /// The work estimate's decay rate of the slowest mode (`analysis::alg1::steady_periods`),
    /// found once per model: every frequency of a sweep asks for it.
    pub(crate) slowest_decay: std::sync::OnceLock<f64>,
}

impl Model {
    /// The law's parameters as resolved here (`c_sky`, the automatic cross-over, the PDD
    /// and LQ gains) next to how `variant` gives them; `None` for a passive damper or a law
    /// without parameters.
    pub fn law_text(&self, variant: &Variant) -> Option<String> {
        match (&variant.damper, &self.damper) {
            (Damper::SemiActive { law: doc, .. }, DamperModel::SemiActive { law, .. }) => {
                crate::control::parameters_text(doc, law)
            }
            _ => None,
        }
    }

    /// Resolve `variant` of `project`. Fails when the variant names a missing vehicle or its
    /// LQ law has no Riccati solution for the vehicle.
    pub fn new(project: &Project, variant: &Variant) -> Result<Model, String> {
        let vehicle = project.vehicle(&variant.vehicle).ok_or_else(|| {
            format!(
                "variant '{}' uses vehicle '{}', which is not in the project",
                variant.name, variant.vehicle
            )
        })?;
        Model::on_vehicle(variant, vehicle)
    }

    /// Resolve `variant` on `vehicle` (whatever vehicle its name says). Fails when its LQ
    /// law has no Riccati solution for the vehicle.
    pub(crate) fn on_vehicle(variant: &Variant, vehicle: &Vehicle) -> Result<Model, String> {
        let half = match crate::halfcar::HalfPlant::new(vehicle) {
            Some(plant) => Some(Box::new(crate::halfcar::model::HalfModel::on_plant(
                variant, plant,
            )?)),
            None => None,
        };
        let plant = match &half {
            Some(h) => h.plant.corners[h.plant.corner].clone(),
            None => Plant::new(vehicle),
        };
        // A half car's reported corner's damper (the rear one when it reports the rear).
        let reported;
        let variant = match &half {
            Some(h) if h.plant.corner == crate::halfcar::REAR => {
                let mut v = variant.clone();
                if let Some(rear) = &v.rear_damper {
                    v.damper = rear.clone();
                }
                reported = v;
                &reported
            }
            _ => variant,
        };
        let damper = match &variant.damper {
            Damper::Passive { c } => DamperModel::Passive { c: *c },
            Damper::SemiActive {
                mr: Some(_),
                actuator_hz: Some(_),
                ..
            } => {
                return Err(format!(
                    "variant '{}': an MR damper has its own voltage lag (η); its actuator_hz \
                     must be None",
                    variant.name
                ));
            }
            Damper::SemiActive {
                c_min,
                c_max,
                actuator_hz,
                controller_rate_hz,
                law,
                mr,
            } => DamperModel::SemiActive {
                c_min: *c_min,
                c_max: *c_max,
                law: Law::resolve(law, &plant, *c_min, *c_max).map_err(|e| {
                    format!(
                        "variant '{}': {} on vehicle '{}': {e}",
                        variant.name,
                        law.label(),
                        variant.vehicle
                    )
                })?,
                actuator_rate: actuator_hz.map(|f| std::f64::consts::TAU * f),
                controller_period_s: controller_rate_hz.map(|f| 1.0 / f),
                mr: mr.as_ref().map(|d| Box::new(MrResolved::new(d, &plant))),
            },
        };
        Ok(Model {
            name: variant.name.clone(),
            plant,
            damper,
            half,
            slowest_decay: Default::default(),
        })
    }

    /// A passive model of `plant` with damping `c`.
    pub fn passive(name: &str, plant: Plant, c: f64) -> Model {
        Model {
            name: name.to_string(),
            plant,
            damper: DamperModel::Passive { c },
            half: None,
            slowest_decay: Default::default(),
        }
    }

    /// A passive model of `vehicle` with damping `c`; a half car gets `c` in front and
    /// `rear_ratio·c` at the rear (the passive sweep scales both dampers together).
    pub fn passive_on(name: &str, vehicle: &Vehicle, c: f64, rear_ratio: f64) -> Model {
        match crate::halfcar::HalfPlant::new(vehicle) {
            Some(plant) => Model {
                name: name.to_string(),
                plant: plant.corners[crate::halfcar::FRONT].clone(),
                damper: DamperModel::Passive { c },
                half: Some(Box::new(crate::halfcar::model::HalfModel::passive(
                    name,
                    plant,
                    [c, rear_ratio * c],
                ))),
                slowest_decay: Default::default(),
            },
            None => Model::passive(name, Plant::new(vehicle), c),
        }
    }

    /// Passive damper on a linear plant: linear time-invariant.
    pub fn is_lti(&self) -> bool {
        self.half.is_none()
            && matches!(self.damper, DamperModel::Passive { .. })
            && self.plant.is_linear()
    }

    /// The MR damper, if the variant has one.
    pub fn mr(&self) -> Option<&MrResolved> {
        match &self.damper {
            DamperModel::SemiActive { mr, .. } => mr.as_deref(),
            DamperModel::Passive { .. } => None,
        }
    }

    /// The work of one integration step of length `dt`, in the steps the work estimates
    /// count (a generic RK4 step of the plant): 1, or for an MR damper its sub-steps at
    /// their measured cost (see [`mr::SUBSTEP_COST`]).
    pub(crate) fn work_per_step(&self, dt: f64) -> f64 {
        if let Some(h) = &self.half {
            // Both corners sub-stepped together, as often as the stiffer MR damper needs;
            // each MR damper's force at a quarter car's sub-step cost.
            let mrs: Vec<_> = h.dampers.iter().filter_map(|d| d.mr()).collect();
            let n = mrs.iter().map(|m| m.base_substeps(dt)).max().unwrap_or(1) as f64;
            return n * (HALF_CAR_STEP_COST + mrs.len() as f64 * mr::SUBSTEP_COST);
        }
        match self.mr() {
            Some(m) => m.base_substeps(dt) as f64 * mr::SUBSTEP_COST,
            None if self.half.is_some() => HALF_CAR_STEP_COST,
            None if self.steps_by_rk4() => RK4_STEP_COST,
            None => 1.0,
        }
    }

    /// Whether every step is a whole RK4 step (end-stops or lift-off, or a lagging
    /// coefficient), not a tabulated or polynomial map.
    fn steps_by_rk4(&self) -> bool {
        !self.plant.is_linear()
            || matches!(
                self.damper,
                DamperModel::SemiActive {
                    actuator_rate: Some(_),
                    ..
                }
            )
    }
}

fn step_table(model: &Model, dt: f64) -> Vec<LinearStep> {
    if !model.plant.is_linear() {
        return Vec::new();
    }
    let values = match &model.damper {
        DamperModel::Passive { c } => vec![*c],
        DamperModel::SemiActive {
            actuator_rate: Some(_),
            ..
        }
        | DamperModel::SemiActive { mr: Some(_), .. } => Vec::new(),
        // A continuous law spends much of its time saturated at `c_min` or `c_max` (the
        // clamp returns them exactly): those two get their tabulated step too, the rest is
        // the polynomial step.
        DamperModel::SemiActive {
            c_min, c_max, law, ..
        } => law
            .discrete_values(*c_min, *c_max)
            .unwrap_or_else(|| vec![*c_min, *c_max]),
    };
    values
        .into_iter()
        .map(|c| LinearStep::new(&model.plant, dt, c))
        .collect()
}

/// The polynomial step, for a continuous law on a linear plant with an ideal damper.
fn poly_step(model: &Model, dt: f64) -> Option<PolyStep> {
    match &model.damper {
        DamperModel::SemiActive {
            c_min,
            c_max,
            law,
            actuator_rate: None,
            mr: None,
            ..
        } if model.plant.is_linear() && law.discrete_values(*c_min, *c_max).is_none() => {
            Some(PolyStep::new(&model.plant, dt))
        }
        _ => None,
    }
}

/// What the time tests step: a simulator driven by one road (a quarter car's, or a half
/// car's front road with its rear road delayed), observed as a quarter car's [`Sample`].
pub trait Stepper {
    /// Advance one step; the road is `zr0` now, `zr_mid` half a step later, `zr1` at the
    /// end of the step.
    fn step(&mut self, zr0: f64, zr_mid: f64, zr1: f64);
    /// Everything observable now, for road height `zr` (the `zr1` of the last step).
    fn sample(&self, zr: f64) -> Sample;
    /// [`sample`](Self::sample) and, of a half car, its other corner's (as if it were
    /// reported).
    #[inline(always)]
    fn samples(&self, zr: f64) -> (Sample, Option<Sample>) {
        (self.sample(zr), None)
    }
    /// A half car's other corner as a quarter car (its static load and stroke).
    fn other_plant(&self) -> Option<&Plant> {
        None
    }
    /// Periodic housekeeping: cancellation, divergence.
    fn check(&mut self, cancel: &AtomicBool) -> Result<(), SimError>;
    /// Cancellation and divergence, now.
    fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError>;
}

impl Stepper for Simulator<'_> {
    #[inline(always)]
    fn step(&mut self, zr0: f64, zr_mid: f64, zr1: f64) {
        Simulator::step(self, zr0, zr_mid, zr1)
    }
    #[inline(always)]
    fn sample(&self, zr: f64) -> Sample {
        Simulator::sample(self, zr)
    }
    #[inline(always)]
    fn check(&mut self, cancel: &AtomicBool) -> Result<(), SimError> {
        Simulator::check(self, cancel)
    }
    #[inline(always)]
    fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        Simulator::check_now(self, cancel)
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
    /// Damper force `Fd = c·żdef` (an MR damper: the model's force), N.
    pub force: f64,
    /// Damping coefficient applied, N·s/m (an MR damper: the law's commanded `c_ref`,
    /// which the command mapping turns into the voltage).
    pub c: f64,
    /// Tire normal load, N.
    pub normal_load: f64,
    /// A half car's pitch acceleration `θ̈`, rad/s² (0 for a quarter car).
    pub rotation: f64,
}

impl Sample {
    /// The recorded signals, in `Signal::ALL` order.
    #[inline(always)]
    pub fn values(&self) -> [f64; 9] {
        [
            self.zr,
            self.z,
            self.z_ddot,
            self.zt,
            self.zdeft(),
            self.zdef(),
            self.force,
            self.c,
            self.normal_load,
        ]
    }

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

/// `[ż, z̈, żt, z̈t]` for state `x = [z, ż, zt, żt]`.
#[inline(always)]
fn derivative(plant: &Plant, x: &[f64; 4], zr: f64, c: f64) -> [f64; 4] {
    let (a_body, a_wheel) = plant.accelerations(x, zr, c);
    [x[1], a_body, x[3], a_wheel]
}

#[inline(always)]
fn axpy(x: &[f64; 4], k: &[f64; 4], s: f64) -> [f64; 4] {
    [
        x[0] + s * k[0],
        x[1] + s * k[1],
        x[2] + s * k[2],
        x[3] + s * k[3],
    ]
}

/// One classical RK4 step of the plant with a constant coefficient `c`.
#[inline(always)]
pub fn rk4(
    plant: &Plant,
    h: f64,
    x: &[f64; 4],
    zr0: f64,
    zr_mid: f64,
    zr1: f64,
    c: f64,
) -> [f64; 4] {
    let k1 = derivative(plant, x, zr0, c);
    let k2 = derivative(plant, &axpy(x, &k1, 0.5 * h), zr_mid, c);
    let k3 = derivative(plant, &axpy(x, &k2, 0.5 * h), zr_mid, c);
    let k4 = derivative(plant, &axpy(x, &k3, h), zr1, c);
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// RK4 of the plant with the coefficient as a fifth state, `ċ = 2π·f_act·(c_ref - c)`:
/// `damper` is `(c, c_ref, 2π·f_act)`, `road` the road at the start, middle and end of the
/// step. Returns the state and the coefficient at the end of the step. Called out of line
/// (`step_with_dynamics`), so the stepping loops keep their state in registers.
#[inline(always)]
fn rk4_with_actuator(
    plant: &Plant,
    h: f64,
    x: &[f64; 4],
    damper: (f64, f64, f64),
    road: (f64, f64, f64),
) -> ([f64; 4], f64) {
    let (c0, cr, rate) = damper;
    let (zr0, zr_mid, zr1) = road;
    let d1 = rate * (cr - c0);
    let k1 = derivative(plant, x, zr0, c0);
    let c2 = c0 + 0.5 * h * d1;
    let d2 = rate * (cr - c2);
    let k2 = derivative(plant, &axpy(x, &k1, 0.5 * h), zr_mid, c2);
    let c3 = c0 + 0.5 * h * d2;
    let d3 = rate * (cr - c3);
    let k3 = derivative(plant, &axpy(x, &k2, 0.5 * h), zr_mid, c3);
    let c4 = c0 + h * d3;
    let d4 = rate * (cr - c4);
    let k4 = derivative(plant, &axpy(x, &k3, h), zr1, c4);
    (
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])),
        c0 + h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4),
    )
}

/// The RK4 step of a linear plant with a fixed coefficient, as the affine map it is:
/// `x' = P·x + q0·zr0 + qm·zr_mid + q1·zr1`. Built by applying `rk4` itself to unit vectors,
/// so it is the same integrator, evaluated with 28 multiply-adds instead of four
/// right-hand sides.
#[derive(Clone, Debug)]
struct LinearStep {
    c: f64,
    /// Columns of `[P | q0 qm q1]`, stored by column so the update vectorises.
    cols: Map,
}

impl LinearStep {
    fn new(plant: &Plant, h: f64, c: f64) -> LinearStep {
        let unit = |i: usize| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 });
        let zero = [0.0; 4];
        LinearStep {
            c,
            cols: [
                rk4(plant, h, &unit(0), 0.0, 0.0, 0.0, c),
                rk4(plant, h, &unit(1), 0.0, 0.0, 0.0, c),
                rk4(plant, h, &unit(2), 0.0, 0.0, 0.0, c),
                rk4(plant, h, &unit(3), 0.0, 0.0, 0.0, c),
                rk4(plant, h, &zero, 1.0, 0.0, 0.0, c),
                rk4(plant, h, &zero, 0.0, 1.0, 0.0, c),
                rk4(plant, h, &zero, 0.0, 0.0, 1.0, c),
            ],
        }
    }

    #[inline(always)]
    fn apply(&self, x: &[f64; 4], z0: f64, zm: f64, z1: f64) -> [f64; 4] {
        apply_map(&self.cols, x, z0, zm, z1)
    }
}

/// A linear map of `[x; zr0; zr_mid; zr1]` onto a state, by column.
type Map = [[f64; 4]; 7];

/// `m·[x; z0; zm; z1]`, summed in a fixed order that keeps the chain from `x` short: the
/// road terms do not depend on the state and are summed beside it, the four state terms
/// are summed as a tree.
#[inline(always)]
fn apply_map(m: &Map, x: &[f64; 4], z0: f64, zm: f64, z1: f64) -> [f64; 4] {
    let s = state_terms(m, x);
    std::array::from_fn(|r| s[r] + (m[4][r] * z0 + m[5][r] * zm + m[6][r] * z1))
}

#[inline(always)]
fn add(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|r| a[r] + b[r])
}

#[inline(always)]
fn mul(a: &[f64; 4], s: f64) -> [f64; 4] {
    a.map(|v| v * s)
}

/// The state columns of `m` applied to `x`, summed as a tree.
#[inline(always)]
fn state_terms(m: &Map, x: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|r| (m[0][r] * x[0] + m[1][r] * x[1]) + (m[2][r] * x[2] + m[3][r] * x[3]))
}

/// The RK4 step of a linear plant with any constant coefficient `c`, as the polynomial in
/// `c` it is: `x' = Σ_{k=0..4} c^k·M_k·[x; zr0; zr_mid; zr1]`.
///
/// The right-hand side is `ẋ = (A0 + c·A1)·x + b·zr`, so each RK4 stage is a linear map of
/// `[x; zr0; zr_mid; zr1]` whose coefficients are polynomials in `c`, one degree higher
/// than the stage before. `M_k` are those coefficients of the final combination, computed
/// exactly by carrying the stages through symbolically (no fit); `A0`, `A1` and `b` are read
/// off the plant's own right-hand side. Used for the continuous laws (SH-LA, PDD), which
/// cannot be tabulated by value.
#[derive(Clone, Debug)]
struct PolyStep {
    m: [Map; 5],
}

/// A linear map whose coefficients are polynomials of degree ≤ 4 in `c`: `[degree][column]`.
type PolyMap = [Map; 5];

impl PolyStep {
    fn new(plant: &Plant, h: f64) -> PolyStep {
        let unit = |i: usize| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 });
        let a0: [[f64; 4]; 4] = std::array::from_fn(|j| derivative(plant, &unit(j), 0.0, 0.0));
        let a1: [[f64; 4]; 4] = std::array::from_fn(|j| {
            let d = derivative(plant, &unit(j), 0.0, 1.0);
            std::array::from_fn(|r| d[r] - a0[j][r])
        });
        let b = derivative(plant, &[0.0; 4], 1.0, 0.0);
        // The stage derivative `(A0 + c·A1)·y + b·zr` for a stage state `y`, with the road
        // sample in column `road` of the input.
        let rhs = |y: &PolyMap, road: usize| -> PolyMap {
            debug_assert!(y[4].iter().flatten().all(|&v| v == 0.0), "degree overflow");
            let mut k = [[[0.0; 4]; 7]; 5];
            for d in 0..5 {
                for j in 0..7 {
                    for r in 0..4 {
                        let mut acc = 0.0;
                        for i in 0..4 {
                            acc += a0[i][r] * y[d][j][i];
                            if d > 0 {
                                acc += a1[i][r] * y[d - 1][j][i];
                            }
                        }
                        k[d][j][r] = acc;
                    }
                }
            }
            for r in 0..4 {
                k[0][road][r] += b[r];
            }
            k
        };
        let combine = |terms: &[(f64, &PolyMap)]| -> PolyMap {
            let mut out = [[[0.0; 4]; 7]; 5];
            for d in 0..5 {
                for j in 0..7 {
                    for r in 0..4 {
                        out[d][j][r] = terms.iter().map(|(s, p)| s * p[d][j][r]).sum();
                    }
                }
            }
            out
        };
        // The step's input itself: `x` in the first four columns, degree 0.
        let mut x = [[[0.0; 4]; 7]; 5];
        for (i, col) in x[0].iter_mut().take(4).enumerate() {
            col[i] = 1.0;
        }
        let k1 = rhs(&x, 4);
        let k2 = rhs(&combine(&[(1.0, &x), (0.5 * h, &k1)]), 5);
        let k3 = rhs(&combine(&[(1.0, &x), (0.5 * h, &k2)]), 5);
        let k4 = rhs(&combine(&[(1.0, &x), (h, &k3)]), 6);
        let w = h / 6.0;
        let m = combine(&[
            (1.0, &x),
            (w, &k1),
            (2.0 * w, &k2),
            (2.0 * w, &k3),
            (w, &k4),
        ]);
        // A road sample enters one stage, and only the later stages can multiply it by `c`
        // again: `zr1` (stage 4) has degree 0, `zr_mid` (stages 2, 3) at most 2 and `zr0`
        // (stage 1) at most 3. `apply` skips these columns, which are exactly zero.
        for (d, md) in m.iter().enumerate() {
            let skipped = [(6, 1), (5, 3), (4, 4)];
            for (col, from) in skipped {
                assert!(d < from || md[col] == [0.0; 4], "c^{d}, column {col}");
            }
        }
        PolyStep { m }
    }

    /// The step with coefficient `c`: the five products `M_k·v` do not depend on `c` or on
    /// one another (the road columns that are zero by construction are skipped), then the
    /// polynomial in `c`.
    #[inline(always)]
    fn apply(&self, x: &[f64; 4], z0: f64, zm: f64, z1: f64, c: f64) -> [f64; 4] {
        let m = &self.m;
        let t0 = apply_map(&m[0], x, z0, zm, z1);
        let t1 = add(
            state_terms(&m[1], x),
            add(mul(&m[1][4], z0), mul(&m[1][5], zm)),
        );
        let t2 = add(
            state_terms(&m[2], x),
            add(mul(&m[2][4], z0), mul(&m[2][5], zm)),
        );
        let t3 = add(state_terms(&m[3], x), mul(&m[3][4], z0));
        let t4 = state_terms(&m[4], x);
        // `(t0 + c·t1 + c²·t2) + c³·(t3 + c·t4)`: the powers of `c` are formed beside the
        // products, which leaves three multiply-add levels after `c` instead of Horner's four
        // (`c` comes last: the controller decides it from the same state).
        let c2 = c * c;
        let c3 = c2 * c;
        let low = add(add(t0, mul(&t1, c)), mul(&t2, c2));
        add(low, mul(&add(t3, mul(&t4, c)), c3))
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
    /// Controller sample period, s; `None`: every step.
    ctrl_period: Option<f64>,
    /// Controller samples taken so far.
    ctrl_samples: u64,
    step: u64,
    /// Precomputed steps for the coefficients a law can command on a linear plant (empty
    /// when the plant is nonlinear, the damper has dynamics or the law is continuous).
    table: Vec<LinearStep>,
    /// Entry of `table` for the coefficient applied now.
    current: Option<usize>,
    /// The step for any coefficient, when the law is continuous on a linear plant without
    /// damper dynamics.
    poly: Option<Box<PolyStep>>,
    /// The MR damper's states and command, when the variant has one (boxed: nothing of it
    /// is carried through the other dampers' stepping loops).
    mr: Option<Box<MrRun>>,
}

/// What an MR damper carries from step to step.
#[derive(Clone, Copy, Debug)]
struct MrRun {
    states: MrStates,
    /// The force at the end of the last step (what `sample` reports and the accelerometer
    /// reads at the next controller sample).
    force: f64,
    /// Command voltage, V (held between controller samples).
    v: f64,
    /// Sub-steps per step whatever the motion.
    base: u32,
    /// Sub-steps taken so far.
    substeps: u64,
}

impl<'a> Simulator<'a> {
    /// Start from static equilibrium at rest with time step `dt`.
    #[inline(always)]
    pub fn new(model: &'a Model, dt: f64) -> Simulator<'a> {
        let (c, ctrl_period) = match model.damper {
            DamperModel::Passive { c } => (c, None),
            DamperModel::SemiActive {
                c_min,
                controller_period_s,
                ..
            } => (c_min, controller_period_s),
        };
        Simulator {
            model,
            dt,
            x: [0.0; 4],
            c,
            c_ref: c,
            ctrl_period,
            ctrl_samples: 0,
            step: 0,
            table: Vec::new(),
            current: None,
            poly: poly_step(model, dt).map(Box::new),
            mr: model.mr().map(|m| {
                Box::new(MrRun {
                    states: [0.0; 3],
                    // At rest (x = ẋ = y = z = u = 0) both models give no force.
                    force: 0.0,
                    v: 0.0,
                    base: m.base_substeps(dt),
                    substeps: 0,
                })
            }),
        }
        .with_table(step_table(model, dt))
    }

    #[inline(always)]
    fn with_table(mut self, table: Vec<LinearStep>) -> Self {
        self.table = table;
        self.current = self.lookup(self.c);
        self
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
        let actuator = self.control(zr0);
        match actuator {
            None => {
                self.x = match self.current {
                    Some(i) => self.table[i].apply(&self.x, zr0, zr_mid, zr1),
                    None if let Some(p) = &self.poly => p.apply(&self.x, zr0, zr_mid, zr1, self.c),
                    None => rk4(
                        &self.model.plant,
                        self.dt,
                        &self.x,
                        zr0,
                        zr_mid,
                        zr1,
                        self.c,
                    ),
                };
            }
            Some(rate) => {
                let x = self.x;
                (self.x, self.c) = step_with_dynamics(
                    self.model,
                    self.dt,
                    &x,
                    (self.c, self.c_ref, rate),
                    (zr0, zr_mid, zr1),
                    self.mr.as_deref_mut(),
                );
            }
        }
        self.step += 1;
    }

    #[inline(always)]
    fn lookup(&self, c: f64) -> Option<usize> {
        self.table.iter().position(|e| e.c == c)
    }

    /// The sampled controller: at a sample instant, measure and decide `c_ref` (applied at
    /// once by an ideal damper). Returns the actuator rate when the damper has dynamics
    /// (0 for an MR damper, whose dynamics are its own: `step_with_dynamics`).
    #[inline(always)]
    fn control(&mut self, zr0: f64) -> Option<f64> {
        let DamperModel::SemiActive {
            c_min,
            c_max,
            law,
            actuator_rate,
            ref mr,
            ..
        } = self.model.damper
        else {
            return None;
        };
        if self.controller_due() {
            // The accelerometer is only read by the laws that use it.
            let z_ddot = if law.uses_acceleration() {
                let plant = &self.model.plant;
                match &self.mr {
                    Some(run) => plant.accelerations_with_force(&self.x, zr0, run.force).0,
                    None => plant.accelerations(&self.x, zr0, self.c).0,
                }
            } else {
                0.0
            };
            let c_ref = law.decide(&self.measurement(zr0, z_ddot), c_min, c_max);
            self.c_ref = c_ref;
            if actuator_rate.is_none() && mr.is_none() && c_ref != self.c {
                self.c = c_ref;
                self.current = self.lookup(c_ref);
            }
        }
        if mr.is_some() {
            Some(0.0)
        } else {
            actuator_rate
        }
    }

    /// Whether the controller samples at this step (and count the sample). Sample instants
    /// `n·period` fall on the nearest integration step, so the average controller rate is
    /// exactly the one asked for, whatever the step.
    #[inline(always)]
    fn controller_due(&mut self) -> bool {
        let due = match self.ctrl_period {
            None => true,
            Some(p) => self.step as f64 * self.dt >= self.ctrl_samples as f64 * p - 0.5 * self.dt,
        };
        if due {
            self.ctrl_samples += 1;
        }
        due
    }

    /// What the law measures now, with the chassis acceleration `z_ddot`.
    #[inline(always)]
    fn measurement(&self, zr0: f64, z_ddot: f64) -> Measurement {
        Measurement {
            z_dot: self.x[1],
            zt_dot: self.x[3],
            zdef: self.x[0] - self.x[2],
            zdef_dot: self.x[1] - self.x[3],
            zdeft: self.x[2] - zr0,
            z_ddot,
        }
    }

    /// Everything the motion from now on depends on: `[z, ż, zt, żt, c, MR y, z, u]`
    /// (without an MR damper its three are 0). The coefficient is memory only when it lags,
    /// is held between controller samples, or moves the acceleration the law reads next;
    /// otherwise the law makes it afresh from the state each step, and it is left at 0 (a
    /// switching law's coefficient at a period's start can flip on a state that has not).
    #[inline(always)]
    pub fn motion_state(&self) -> [f64; 8] {
        let [z, zd, zt, ztd] = self.x;
        let m = self.mr.as_ref().map_or([0.0; 3], |r| r.states);
        let c = if self.coefficient_is_memory() {
            self.c
        } else {
            0.0
        };
        [z, zd, zt, ztd, c, m[0], m[1], m[2]]
    }

    #[inline(always)]
    fn coefficient_is_memory(&self) -> bool {
        match &self.model.damper {
            DamperModel::Passive { .. } => false,
            DamperModel::SemiActive {
                law,
                actuator_rate,
                controller_period_s,
                ..
            } => law.coefficient_is_memory(actuator_rate.is_some(), controller_period_s.is_some()),
        }
    }

    /// The MR damper's states `[y, z, u]` (`[0, 0, u]` for tanh), if the variant has one.
    pub fn mr_states(&self) -> Option<MrStates> {
        self.mr.as_ref().map(|r| r.states)
    }

    /// The MR damper's command voltage now, V.
    pub fn mr_voltage(&self) -> Option<f64> {
        self.mr.as_ref().map(|r| r.v)
    }

    /// MR sub-steps taken so far (0 without an MR damper).
    pub fn mr_substeps(&self) -> u64 {
        self.mr.as_ref().map_or(0, |r| r.substeps)
    }

    /// Everything observable now, for road height `zr` (the `zr1` of the last step).
    #[inline(always)]
    pub fn sample(&self, zr: f64) -> Sample {
        let plant = &self.model.plant;
        let x = self.x;
        let force = match &self.mr {
            Some(run) => run.force,
            None => self.c * (x[1] - x[3]),
        };
        let (z_ddot, _) = plant.accelerations_with_force(&x, zr, force);
        Sample {
            t: self.time(),
            zr,
            z: x[0],
            z_dot: x[1],
            z_ddot,
            zt: x[2],
            zt_dot: x[3],
            force,
            c: self.c,
            normal_load: plant.normal_load(x[2] - zr),
            rotation: 0.0,
        }
    }

    /// Periodic housekeeping for long loops: cancellation, divergence, and state components
    /// below `FLUSH_BELOW` set to zero (a response decaying for minutes after a bump would
    /// otherwise reach subnormal numbers, which the processor handles about a hundred times
    /// slower; at that size they are zero for every purpose).
    #[inline(always)]
    pub fn check(&mut self, cancel: &AtomicBool) -> Result<(), SimError> {
        if self.step.is_multiple_of(CHECK_EVERY) {
            for v in &mut self.x {
                if v.abs() < FLUSH_BELOW {
                    *v = 0.0;
                }
            }
            if let Some(run) = &mut self.mr {
                for v in run.states.iter_mut().chain(std::iter::once(&mut run.force)) {
                    if v.abs() < FLUSH_BELOW {
                        *v = 0.0;
                    }
                }
            }
            self.check_now(cancel)?;
        }
        Ok(())
    }

    /// Cancellation and divergence, now.
    ///
    /// Inlined, with the error built out of line: nothing in a stepping loop takes the
    /// simulator's address, so its state can stay in registers.
    #[inline(always)]
    pub(crate) fn check_now(&self, cancel: &AtomicBool) -> Result<(), SimError> {
        if cancel.load(Ordering::Relaxed) {
            return Err(SimError::Cancelled);
        }
        let [z, z_dot, zt, zt_dot] = self.x;
        let finite = [z, z_dot, zt, zt_dot, self.c].map(f64::is_finite);
        let damper = self
            .mr
            .as_ref()
            .is_none_or(|r| r.states.iter().all(|v| v.is_finite()) && r.force.is_finite());
        if finite != [true; 5] || !damper {
            return Err(diverged(&self.model.name, self.time()));
        }
        Ok(())
    }
}

/// A step of a damper with dynamics, out of line and by value (the stepping loops keep
/// their state in registers): an actuator lag (`rk4_with_actuator`), or an MR damper
/// (`mr`): the law's `c_ref` (`damper.1`) becomes the command voltage, held over the step,
/// and the plant and the damper's states are sub-stepped together (`mr::step`); its
/// coefficient is then the commanded one.
#[inline(never)]
fn step_with_dynamics(
    model: &Model,
    h: f64,
    x: &[f64; 4],
    damper: (f64, f64, f64),
    road: (f64, f64, f64),
    mr: Option<&mut MrRun>,
) -> ([f64; 4], f64) {
    let (
        Some(run),
        DamperModel::SemiActive {
            c_min,
            c_max,
            mr: Some(m),
            ..
        },
    ) = (mr, &model.damper)
    else {
        return rk4_with_actuator(&model.plant, h, x, damper, road);
    };
    let c_ref = damper.1;
    run.v = mr::voltage(c_ref, *c_min, *c_max, m.v_max);
    let velocity = m.velocity_scale(x[0] - x[2], x[1] - x[3], &run.states);
    let n = m.substeps(h, run.base, velocity);
    run.substeps += u64::from(n);
    let (x, states) = mr::step(&model.plant, m, h, n, (*x, run.states), road, run.v);
    run.states = states;
    run.force = m.force(x[0] - x[2], x[1] - x[3], &states);
    (x, c_ref)
}

#[cold]
#[inline(never)]
fn diverged(variant: &str, t_s: f64) -> SimError {
    SimError::Diverged {
        variant: variant.to_string(),
        t_s,
        during: String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::project::Preset;

    #[test]
    fn controller_runs_at_the_requested_average_rate() {
        let mut p = crate::project::examples::default_project();
        for rate in [1500.0, 4000.0, 7000.0, 10_000.0] {
            if let Some(Damper::SemiActive {
                controller_rate_hz, ..
            }) = p
                .variants
                .iter_mut()
                .find(|v| v.name == "skyhook")
                .map(|v| &mut v.damper)
            {
                *controller_rate_hz = Some(rate);
            }
            let v = p.variant("skyhook").expect("variant");
            let m = Model::new(&p, v).expect("model");
            let mut sim = Simulator::new(&m, 1e-4);
            let steps = 100_000;
            for _ in 0..steps {
                sim.step(0.0, 0.0, 0.0);
            }
            let expected = rate * steps as f64 * 1e-4;
            assert!(
                (sim.ctrl_samples as f64 - expected).abs() <= 1.0,
                "{rate} Hz: {} samples in 10 s",
                sim.ctrl_samples
            );
        }
    }

    #[test]
    fn polynomial_step_is_the_rk4_step() {
        for preset in [Preset::MotorcycleFront, Preset::Car] {
            let plant = Plant::new(&preset.vehicle());
            let h = 1e-4;
            let p = PolyStep::new(&plant, h);
            let states = [
                [0.0; 4],
                [0.01, -0.3, 0.004, 1.2],
                [-0.02, 0.7, 0.011, -2.5],
            ];
            for c in [0.0, 1.0, 250.0, 900.0, 2600.0, 4300.0, 8000.0] {
                for x in &states {
                    for (z0, zm, z1) in [(0.0, 0.0, 0.0), (0.002, 0.0025, 0.003)] {
                        let a = p.apply(x, z0, zm, z1, c);
                        let b = rk4(&plant, h, x, z0, zm, z1, c);
                        let scale = b.iter().chain(x).fold(1e-3_f64, |m, v| m.max(v.abs()));
                        for i in 0..4 {
                            assert!(
                                (a[i] - b[i]).abs() <= 1e-12 * scale,
                                "{preset:?} c={c} x={x:?} i={i}: {} vs {}",
                                a[i],
                                b[i]
                            );
                        }
                    }
                }
            }
        }
    }

    /// The default project with a clipped-optimal LQ variant "lq" (balanced weights).
    fn with_lq_variant() -> Project {
        let mut p = crate::project::examples::default_project();
        let mut v = p.variant("pdd").expect("variant").clone();
        v.name = "lq".into();
        if let Damper::SemiActive { law, .. } = &mut v.damper {
            *law = crate::project::LqWeights::BALANCED.law();
        }
        p.variants.push(v);
        p
    }

    #[test]
    fn continuous_laws_use_the_polynomial_step() {
        let p = with_lq_variant();
        for (name, poly) in [
            ("pdd", true),
            ("skyhook-la", true),
            ("lq", true),
            ("skyhook", false),
        ] {
            let m = Model::new(&p, p.variant(name).expect("variant")).expect("model");
            let sim = Simulator::new(&m, 1e-4);
            assert_eq!(sim.poly.is_some(), poly, "{name}");
            // Saturated at either end, every law takes a tabulated step.
            let c: Vec<f64> = sim.table.iter().map(|t| t.c).collect();
            assert!(c.contains(&900.0) && c.contains(&4300.0), "{name}: {c:?}");
        }
    }

    /// A continuous law's run switches between the tabulated steps (saturated) and the
    /// polynomial step: the same integrator as the generic RK4 with the same decisions.
    #[test]
    fn a_continuous_law_run_equals_the_generic_rk4_run() {
        let p = with_lq_variant();
        for name in ["pdd", "skyhook-la", "lq"] {
            let m = Model::new(&p, p.variant(name).expect("variant")).expect("model");
            let mut fast = Simulator::new(&m, 1e-4);
            let mut plain = Simulator::new(&m, 1e-4);
            plain.table.clear();
            plain.current = None;
            plain.poly = None;
            let mut road = crate::road::SineRoad::new(0.01, 5000);
            let (mut saturated, mut between) = (0, 0);
            for _ in 0..20_000 {
                let (a, b, c) = road.advance();
                fast.step(a, b, c);
                plain.step(a, b, c);
                if fast.current.is_some() {
                    saturated += 1;
                } else {
                    between += 1;
                }
                for i in 0..4 {
                    let scale = 1e-3 + plain.x[i].abs();
                    assert!(
                        (fast.x[i] - plain.x[i]).abs() <= 1e-9 * scale,
                        "{name}: {:?} vs {:?}",
                        fast.x,
                        plain.x
                    );
                }
            }
            assert!(
                saturated > 0 && between > 0,
                "{name}: {saturated} / {between}"
            );
        }
    }

    #[test]
    fn tabulated_step_is_the_rk4_step() {
        let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
        let h = 1e-4;
        for c in [0.0, 900.0, 4300.0] {
            let t = LinearStep::new(&plant, h, c);
            let x = [0.01, -0.3, 0.004, 1.2];
            let (z0, zm, z1) = (0.002, 0.0025, 0.003);
            let a = t.apply(&x, z0, zm, z1);
            let b = rk4(&plant, h, &x, z0, zm, z1, c);
            for i in 0..4 {
                assert!(
                    (a[i] - b[i]).abs() <= 1e-14 * (1.0 + b[i].abs()),
                    "c={c} i={i}: {} vs {}",
                    a[i],
                    b[i]
                );
            }
        }
    }
}
