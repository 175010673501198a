//! The project document: what a `.ron` project file holds.
//!
//! Everything is in SI units (m, s, kg, N/m, N·s/m, Hz). The document holds inputs only;
//! no result is ever stored in it.

use serde::{Deserialize, Serialize};

/// Format version written by this program. Older versions load through `project::migrate`.
pub const FORMAT_VERSION: u32 = 7;

/// Standard gravity used for the tire normal load, m/s².
pub(crate) const GRAVITY: f64 = 9.81;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Project {
    /// File format version.
    pub version: u32,
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub vehicles: Vec<Vehicle>,
    pub variants: Vec<Variant>,
    #[serde(default)]
    pub settings: Settings,
    /// Parameter studies of the project's variants.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub studies: Vec<super::Study>,
}

/// Quarter-car parameters (methods.md §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Sprung (chassis) mass `M`, kg.
    pub m_body_kg: f64,
    /// Unsprung (wheel) mass `m`, kg.
    pub m_wheel_kg: f64,
    /// Suspension spring stiffness `k`, N/m.
    pub k_spring_n_per_m: f64,
    /// Vertical tire stiffness `kt`, N/m.
    pub k_tire_n_per_m: f64,
    /// Lower limit of the free stroke `zdef_min` (negative: compression), m.
    pub stroke_min_m: f64,
    /// Upper limit of the free stroke `zdef_max` (positive: extension), m.
    pub stroke_max_m: f64,
    /// End-stop stiffness `k_es` added outside the free stroke, N/m. `None`: no end-stop,
    /// the spring stays linear (the free stroke is then only used by the stroke check).
    #[serde(default)]
    pub end_stop_n_per_m: Option<f64>,
    /// Unilateral tire contact: the tire cannot pull the wheel towards the road.
    #[serde(default)]
    pub tire_lift_off: bool,
    /// What kind of vehicle this is: a quarter car (the fields above are all of it) or a
    /// half car (the fields above are its sprung mass and its front axle).
    #[serde(default, skip_serializing_if = "VehicleKind::is_quarter")]
    pub kind: VehicleKind,
}

/// The kinds of vehicle model.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum VehicleKind {
    /// One corner: the sprung mass above one wheel.
    #[default]
    Quarter,
    /// One side of a car: heave and pitch of the body on a front and a rear axle.
    Half(HalfCar),
}

impl VehicleKind {
    pub fn is_quarter(&self) -> bool {
        matches!(self, VehicleKind::Quarter)
    }
}

/// The half car's body and rear axle (halfcar.md). Axes follow ISO 8855: x forward, z up,
/// pitch θ about y (to the left), positive nose down, so a body point `s` ahead of the
/// centre of gravity moves by `z − s·θ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfCar {
    /// Pitch moment of inertia of the side's sprung mass about its centre of gravity, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// Distance from the centre of gravity forward to the front axle `a`, m.
    pub a_m: f64,
    /// Distance from the centre of gravity back to the rear axle `b`, m.
    pub b_m: f64,
    /// Position of the seat (the comfort point) ahead of the centre of gravity, m
    /// (negative: behind it); within the wheelbase.
    #[serde(default)]
    pub seat_x_m: f64,
    /// The rear axle (the vehicle's own axle fields are the front one).
    pub rear: Axle,
    /// Where the comfort figures and indexes measure the acceleration.
    #[serde(default)]
    pub comfort_at: ComfortPoint,
    /// Which corner a run reports (its body, wheel, tire, suspension and damper; the
    /// comfort acceleration is `comfort_at`'s either way).
    #[serde(default)]
    pub corner: Corner,
}

/// A half car's corner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Corner {
    #[default]
    Front,
    Rear,
}

impl Corner {
    /// The corner's index (`halfcar::FRONT` or `halfcar::REAR`).
    pub fn index(self) -> usize {
        match self {
            Corner::Front => 0,
            Corner::Rear => 1,
        }
    }

    /// "front" or "rear".
    pub fn label(self) -> &'static str {
        match self {
            Corner::Front => "front",
            Corner::Rear => "rear",
        }
    }
}

/// Where a half car's comfort acceleration is measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ComfortPoint {
    /// The seat: `z̈ − seat_x·θ̈`.
    #[default]
    Seat,
    /// The heave of the centre of gravity `z̈`.
    Heave,
}

/// One axle of a half car: the unsprung mass, the suspension and the tire of one corner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axle {
    /// Unsprung (wheel) mass, kg.
    pub m_wheel_kg: f64,
    /// Suspension spring stiffness, N/m.
    pub k_spring_n_per_m: f64,
    /// Vertical tire stiffness, N/m.
    pub k_tire_n_per_m: f64,
    /// Lower limit of the free stroke (negative: compression), m.
    pub stroke_min_m: f64,
    /// Upper limit of the free stroke (positive: extension), m.
    pub stroke_max_m: f64,
    /// End-stop stiffness outside the free stroke, N/m; `None`: no end-stop.
    #[serde(default)]
    pub end_stop_n_per_m: Option<f64>,
    /// Unilateral tire contact.
    #[serde(default)]
    pub tire_lift_off: bool,
}

impl Vehicle {
    /// The half car's body and rear axle, when this is a half car.
    pub fn half(&self) -> Option<&HalfCar> {
        match &self.kind {
            VehicleKind::Half(h) => Some(h),
            VehicleKind::Quarter => None,
        }
    }

    /// The vehicle's front axle (a quarter car's only one) as an [`Axle`].
    pub fn front_axle(&self) -> Axle {
        Axle {
            m_wheel_kg: self.m_wheel_kg,
            k_spring_n_per_m: self.k_spring_n_per_m,
            k_tire_n_per_m: self.k_tire_n_per_m,
            stroke_min_m: self.stroke_min_m,
            stroke_max_m: self.stroke_max_m,
            end_stop_n_per_m: self.end_stop_n_per_m,
            tire_lift_off: self.tire_lift_off,
        }
    }
}

/// One configuration under study: a vehicle, a damper and its control law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    pub name: String,
    /// Name of one of the project's vehicles.
    pub vehicle: String,
    /// Plot colour, sRGB.
    #[serde(default = "default_color")]
    pub color: [u8; 3],
    /// Shown in plots (a display preference kept with the variant).
    #[serde(default = "default_true")]
    pub visible: bool,
    pub damper: Damper,
    /// A half car's rear damper (`damper` is then the front one); `None`: the same damper
    /// as the front. Not used by a quarter car.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_damper: Option<Damper>,
}

fn default_color() -> [u8; 3] {
    [31, 119, 180]
}

fn default_true() -> bool {
    true
}

/// Damper model and, for a semi-active damper, its control law (methods.md §2–3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Damper {
    /// Linear passive damper `Fd = c·żdef`.
    Passive {
        /// Damping coefficient, N·s/m.
        c: f64,
    },
    /// Ideal semi-active damper `Fd = c(t)·żdef`, `c(t) ∈ [c_min, c_max]`.
    SemiActive {
        /// Lowest coefficient, N·s/m.
        c_min: f64,
        /// Highest coefficient, N·s/m.
        c_max: f64,
        /// Bandwidth of a first-order lag on the coefficient, Hz. `None`: ideal, instantaneous.
        #[serde(default)]
        actuator_hz: Option<f64>,
        /// Controller sample rate, Hz. `None`: once per integration step.
        #[serde(default)]
        controller_rate_hz: Option<f64>,
        law: ControlLaw,
        /// A magnetorheological damper instead of the ideal one (methods.md §12): the law's
        /// `c_ref ∈ [c_min, c_max]` becomes a command voltage and the force is the MR
        /// model's. `None`: the ideal damper `c(t)·żdef`. Format version 4.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mr: Option<MrDamper>,
    },
}

/// A magnetorheological damper (methods.md §12), driven by a semi-active law through the
/// command mapping `v = v_max·clamp((c_ref − c_min)/(c_max − c_min), 0, 1)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MrDamper {
    pub model: MrModel,
    /// Largest command voltage, V (2.25 V for the published damper).
    #[serde(default = "default_v_max")]
    pub v_max: f64,
}

fn default_v_max() -> f64 {
    MrDamper::PUBLISHED_V_MAX
}

impl MrDamper {
    /// The command voltage range of the published damper, V.
    pub const PUBLISHED_V_MAX: f64 = 2.25;

    /// The published Bouc-Wen damper.
    pub fn bouc_wen() -> MrDamper {
        MrDamper {
            model: MrModel::BoucWen(BoucWenParams::default()),
            v_max: Self::PUBLISHED_V_MAX,
        }
    }

    /// The published damper's hyperbolic-tangent fit.
    pub fn tanh() -> MrDamper {
        MrDamper {
            model: MrModel::Tanh(TanhParams::default()),
            v_max: Self::PUBLISHED_V_MAX,
        }
    }
}

/// The force model of an MR damper. `x` is the damper displacement (`zdef`), `ẋ` its rate,
/// `u` the filtered voltage `u̇ = −η·(u − v)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MrModel {
    /// Spencer, Dyke, Sain & Carlson (1997): the modified Bouc-Wen model.
    BoucWen(BoucWenParams),
    /// The smooth hyperbolic-tangent model fitted to the Bouc-Wen one (cheaper, not stiff).
    Tanh(TanhParams),
}

impl MrModel {
    /// "Bouc-Wen" or "tanh".
    pub fn label(&self) -> &'static str {
        match self {
            MrModel::BoucWen(_) => "Bouc-Wen",
            MrModel::Tanh(_) => "tanh",
        }
    }

    /// `bouc-wen` or `tanh` (CSV files).
    pub fn id(&self) -> &'static str {
        match self {
            MrModel::BoucWen(_) => "bouc-wen",
            MrModel::Tanh(_) => "tanh",
        }
    }

    /// The voltage lag `η`, 1/s.
    pub fn eta(&self) -> f64 {
        match self {
            MrModel::BoucWen(p) => p.eta,
            MrModel::Tanh(p) => p.eta,
        }
    }
}

/// The modified Bouc-Wen model (SI units; defaults: the published values, methods.md §12):
/// `F = c1·ẏ + k1·x` (the accumulator preload `x0` left out: it only shifts the static
/// equilibrium), `ẏ = (α·z + c0·ẋ + k0·(x − y))/(c0 + c1)`,
/// `ż = −γ·|ẋ − ẏ|·z·|z|^(n−1) − β·(ẋ − ẏ)·|z|^n + A·(ẋ − ẏ)`,
/// `α = αa + αb·u`, `c0 = c0a + c0b·u`, `c1 = c1a + c1b·u`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoucWenParams {
    /// Viscous damping at large velocity, at 0 V, N·s/m.
    pub c0a: f64,
    /// Its growth with `u`, N·s/(m·V).
    pub c0b: f64,
    /// Stiffness at large velocity, N/m.
    pub k0: f64,
    /// Viscous damping at low velocity (the roll-off), at 0 V, N·s/m.
    pub c1a: f64,
    /// Its growth with `u`, N·s/(m·V).
    pub c1b: f64,
    /// Accumulator stiffness, N/m.
    pub k1: f64,
    /// Evolutionary coefficient `αa`, N/m.
    pub alpha_a: f64,
    /// Its growth with `u`, `αb`, N/(m·V).
    pub alpha_b: f64,
    /// Hysteresis shape `γ`, m⁻ⁿ.
    pub gamma: f64,
    /// Hysteresis shape `β`, m⁻ⁿ.
    pub beta: f64,
    /// Hysteresis scale `A` (dimensionless).
    pub a: f64,
    /// Hysteresis exponent `n`.
    pub n: f64,
    /// Voltage lag `η`, 1/s.
    pub eta: f64,
}

impl Default for BoucWenParams {
    fn default() -> Self {
        BoucWenParams {
            c0a: 2100.0,
            c0b: 350.0,
            k0: 4690.0,
            c1a: 28_300.0,
            c1b: 295.0,
            k1: 500.0,
            alpha_a: 14_000.0,
            alpha_b: 69_500.0,
            gamma: 3.63e6,
            beta: 3.63e6,
            a: 301.0,
            n: 2.0,
            eta: 190.0,
        }
    }
}

/// The hyperbolic-tangent model (SI units; defaults: the fit of methods.md §12):
/// `F = (c_va + c_vb·u)·ẋ + (f_ya + f_yb·u)·tanh(beta_xdot·ẋ + delta_x·x)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TanhParams {
    /// Viscous damping at 0 V, N·s/m.
    pub c_va: f64,
    /// Its growth with `u`, N·s/(m·V).
    pub c_vb: f64,
    /// Yield force at 0 V, N.
    pub f_ya: f64,
    /// Its growth with `u`, N/V.
    pub f_yb: f64,
    /// Velocity gain `β` inside the tanh, s/m.
    pub beta_xdot: f64,
    /// Displacement gain `δ` inside the tanh, 1/m.
    pub delta_x: f64,
    /// Voltage lag `η`, 1/s.
    pub eta: f64,
}

impl Default for TanhParams {
    fn default() -> Self {
        TanhParams {
            c_va: 1785.0,
            c_vb: 337.2,
            f_ya: 118.5,
            f_yb: 399.6,
            beta_xdot: 37.68,
            delta_x: 8.09,
            eta: 190.0,
        }
    }
}

/// Semi-active control laws of methods.md §3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ControlLaw {
    /// Two-state skyhook: `c_max` if `ż·żdef > 0`, else `c_min`.
    Skyhook,
    /// Skyhook linear approximation.
    SkyhookLa {
        /// Blend between skyhook (1) and passive-like (0) behaviour, in [0, 1].
        alpha: f64,
        /// Skyhook gain, N·s/m; `None` means `c_max`.
        #[serde(default)]
        c_sky: Option<f64>,
    },
    /// Two-state groundhook: `c_max` if `-żt·żdef > 0`, else `c_min`.
    Groundhook,
    /// `β·c_SH + (1-β)·c_GH`.
    Hybrid {
        /// Weight of skyhook, in [0, 1].
        beta: f64,
    },
    /// Acceleration driven damper: `c_max` if `z̈·żdef > 0`, else `c_min`.
    Add,
    /// Mixed skyhook / ADD, switching at `α = 2π·f_cross`.
    ShAdd {
        /// Cross-over frequency, Hz; `None`: where the linear `c_min` and `c_max` chassis
        /// acceleration responses cross (first crossing above 0.5 Hz).
        #[serde(default)]
        f_cross_hz: Option<f64>,
    },
    /// Power driven damper: `clamp(-k·zdef/żdef)`.
    Pdd,
    /// Clipped-optimal LQ (methods.md §13): the force `u* = −K·x` of the LQ problem with cost
    /// `∫(q_a·z̈² + q_d·zdef² + q_t·zdeft² + r·u²)dt`, applied as `c = u*/żdef` clamped to
    /// `[c_min, c_max]` when positive, else `c_min`.
    Lq {
        /// Weight of the chassis acceleration `z̈²` (SI units throughout the cost).
        q_a: f64,
        /// Weight of the suspension deflection `zdef²` (> 0: without it the problem is
        /// degenerate).
        q_d: f64,
        /// Weight of the tire deflection `zdeft²`.
        q_t: f64,
        /// Weight of the damper force `u²`.
        r: f64,
    },
}

/// The four weights of the clipped-optimal LQ law (`ControlLaw::Lq`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqWeights {
    pub q_a: f64,
    pub q_d: f64,
    pub q_t: f64,
    pub r: f64,
}

impl LqWeights {
    /// Comfort: no tire-deflection weight.
    pub const COMFORT: LqWeights = LqWeights {
        q_a: 1.0,
        q_d: 1e4,
        q_t: 0.0,
        r: 0.0,
    };
    /// Balanced (the weights a new LQ variant gets).
    pub const BALANCED: LqWeights = LqWeights {
        q_a: 1.0,
        q_d: 1e4,
        q_t: 1e6,
        r: 0.0,
    };
    /// Road holding: a heavy tire-deflection weight.
    pub const ROAD_HOLDING: LqWeights = LqWeights {
        q_a: 1.0,
        q_d: 1e4,
        q_t: 1e7,
        r: 0.0,
    };
    /// The named presets, in the order the editor lists them.
    pub const PRESETS: [(&'static str, LqWeights); 3] = [
        ("comfort", LqWeights::COMFORT),
        ("balanced", LqWeights::BALANCED),
        ("road holding", LqWeights::ROAD_HOLDING),
    ];

    /// The LQ control law with these weights.
    pub const fn law(self) -> ControlLaw {
        ControlLaw::Lq {
            q_a: self.q_a,
            q_d: self.q_d,
            q_t: self.q_t,
            r: self.r,
        }
    }

    /// The name of the preset these weights are, if any.
    pub fn preset_name(&self) -> Option<&'static str> {
        LqWeights::PRESETS
            .iter()
            .find(|(_, w)| w == self)
            .map(|(n, _)| *n)
    }
}

/// Which Algorithm 1 estimator feeds the plots and the frequency indexes (methods.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Estimator {
    /// `var(y)/var(zr)` over the recorded window: counts every harmonic.
    #[default]
    VarianceGain,
    /// `|Y(f)|²/|U(f)|²` at the excitation bin.
    FirstHarmonic,
}

/// What is integrated in the frequency indexes (methods.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Integrand {
    /// `|X|² = F`: the H2-like energy `∫|H|² df` (default).
    #[default]
    GainSquared,
    /// `|X|² = F²`: the chapter's literal reading, `∫|H|⁴ df`.
    VarianceGainSquared,
}

/// Analysis settings. Every field has the default of methods.md.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Name of the variant every normalised index is relative to.
    pub reference: String,
    pub estimator: Estimator,
    pub integrand: Integrand,
    /// Integration time step, s.
    pub dt_s: f64,
    /// Upper frequency of the comfort index `J̃c`, Hz.
    pub comfort_band_hz: f64,
    /// Upper frequency of the road-holding index `J̃rh`, Hz.
    pub roadholding_band_hz: f64,
    pub sine_sweep: SineSweep,
    pub noise: NoiseTest,
    pub bump: BumpTest,
    pub tradeoff: TradeoffSweep,
    /// Ride figures beyond the chapter: ISO 2631-1 weighting, tire load.
    pub ride: RideSettings,
    /// Time tests on ISO 8608 road profiles, each run for every variant.
    pub iso_tests: Vec<IsoTest>,
    /// The clairvoyant optimal bound and its frontier on a time test's road; `None`: not
    /// computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_bound: Option<OptimalBound>,
    /// Largest work a run may take; `None`: the default budget. Raise it knowingly for a
    /// long study (the command line's `--max-steps` and `--max-output-mb` override it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<WorkBudget>,
    /// The damper loop test: every variant's damper driven alone by a sine displacement.
    pub loops: LoopTest,
    /// Driving speed `v` on the time-defined roads (sine, bump, shaped noise), m/s: a half
    /// car's rear wheel meets the front wheel's road `(a+b)/v` later. An ISO 8608 test
    /// uses its own speed.
    pub speed_m_s: f64,
    /// Where the measured road profiles' relative paths start (not written to the file).
    #[serde(skip)]
    pub base_dir: BaseDir,
}

/// The damper loop test: the damper alone driven by `x = X·sin(2πft)`, its force against
/// the velocity and the displacement (methods.md §12).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoopTest {
    /// Frequency `f` of the imposed displacement, Hz.
    pub f_hz: f64,
    /// Amplitude `X` of the imposed displacement, m.
    pub amplitude_m: f64,
}

impl Default for LoopTest {
    /// The loop test of the MR papers: 2.5 Hz, 1.5 cm.
    fn default() -> Self {
        LoopTest {
            f_hz: 2.5,
            amplitude_m: 0.015,
        }
    }
}

/// The most work a run may do: integration steps and bytes of CSV output.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorkBudget {
    /// RK4 (or exact) integration steps over every job of the run.
    pub max_steps: f64,
    /// Megabytes (10^6 bytes) of CSV files the command line writes.
    pub max_output_mb: f64,
}

impl Default for WorkBudget {
    fn default() -> Self {
        WorkBudget {
            max_steps: super::limits::DEFAULT_MAX_STEPS,
            max_output_mb: super::limits::DEFAULT_MAX_OUTPUT_MB,
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            reference: "passive-cnom".into(),
            estimator: Estimator::default(),
            integrand: Integrand::default(),
            dt_s: 1e-4,
            comfort_band_hz: 20.0,
            roadholding_band_hz: 30.0,
            sine_sweep: SineSweep::default(),
            noise: NoiseTest::default(),
            bump: BumpTest::default(),
            tradeoff: TradeoffSweep::default(),
            ride: RideSettings::default(),
            iso_tests: Vec::new(),
            optimal_bound: None,
            budget: None,
            loops: LoopTest::default(),
            speed_m_s: 20.0,
            base_dir: BaseDir::default(),
        }
    }
}

/// Algorithm 1: one sine per grid frequency.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SineSweep {
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    /// Number of log-spaced grid points.
    pub points: usize,
    /// Road amplitude `A`, m.
    pub amplitude_m: f64,
    /// Recorded periods `P`.
    pub periods: u32,
    /// The settling time is at least this many periods…
    pub settle_min_periods: u32,
    /// …and at least this long, s (rounded up to whole periods).
    pub settle_min_s: f64,
    /// The steady-state rule: end the settling, and the recording, once the state at
    /// successive period starts agrees within this (relative to each state's amplitude;
    /// what is left of the transient). 0: the fixed rule (settle as above, record every
    /// period).
    pub steady_tolerance: f64,
}

impl Default for SineSweep {
    fn default() -> Self {
        SineSweep {
            f_min_hz: 0.1,
            f_max_hz: 30.0,
            points: 100,
            amplitude_m: 0.01,
            periods: 10,
            settle_min_periods: 5,
            settle_min_s: 5.0,
            steady_tolerance: super::limits::SWEEP_DEFAULT_STEADY_TOLERANCE,
        }
    }
}

/// The broad-band random road: Algorithm 2 and the time indexes `Jc`, `Jrh`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseTest {
    pub duration_s: f64,
    /// Transient discarded before any estimate, s.
    pub skip_s: f64,
    /// RMS road height after scaling, m.
    pub rms_m: f64,
    /// Corner of the leaky integrator shaping the white noise, Hz.
    pub corner_hz: f64,
    pub seed: u64,
    /// Welch frequency resolution, Hz.
    pub welch_resolution_hz: f64,
    /// Highest frequency reported by Algorithm 2, Hz.
    pub f_max_hz: f64,
    /// `None`: the chapter's shaped white noise (`rms_m`, `corner_hz`, `seed`). Set: an
    /// ISO 8608 profile at speed instead (`rms_m` and `corner_hz` are then unused; the
    /// road's own seed is used).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iso_road: Option<IsoRoad>,
}

impl Default for NoiseTest {
    fn default() -> Self {
        NoiseTest {
            duration_s: 60.0,
            skip_s: 10.0,
            rms_m: 0.003,
            corner_hz: 0.1,
            seed: 1,
            welch_resolution_hz: 0.1,
            f_max_hz: 30.0,
            iso_road: None,
        }
    }
}

/// ISO 8608 road class: the class's geometric-mean `Gd(n0)` (n0 = 0.1 cycles/m, one-sided
/// displacement PSD in m³), or a custom level and waviness.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
    Custom {
        /// `Gd(n0)` at n0 = 0.1 cycles/m, m³ (m² per cycle/m), one-sided.
        gd_n0_m3: f64,
        /// Waviness `w` of `Gd(n) = Gd(n0)·(n/n0)^(−w)` (2 for the ISO classes).
        waviness: f64,
    },
}

impl RoadClass {
    pub const CLASSES: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// `'A'`…`'H'`, or `None` for a custom level.
    pub fn letter(self) -> Option<char> {
        let i = RoadClass::CLASSES.iter().position(|c| *c == self)?;
        Some((b'A' + i as u8) as char)
    }

    /// `Gd(n0)` (m³) and waviness of the class.
    pub fn level(self) -> (f64, f64) {
        match self {
            RoadClass::Custom { gd_n0_m3, waviness } => (gd_n0_m3, waviness),
            class => {
                let i = RoadClass::CLASSES
                    .iter()
                    .position(|c| *c == class)
                    .unwrap_or(0);
                (16e-6 * 4f64.powi(i as i32), 2.0)
            }
        }
    }

    /// "class C" or "custom".
    pub fn label(self) -> String {
        match self.letter() {
            Some(l) => format!("class {l}"),
            None => "custom".into(),
        }
    }
}

/// An ISO 8608 road profile driven at constant speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IsoRoad {
    pub class: RoadClass,
    /// Vehicle speed `v`, m/s (temporal frequency `f = v·n`).
    pub speed_m_s: f64,
    /// Lowest spatial frequency `n1` of the profile, cycles/m.
    pub n_min_cycles_per_m: f64,
    /// Highest spatial frequency `n2`, cycles/m.
    pub n_max_cycles_per_m: f64,
    /// Seed of the random phases: same seed, same road for every variant.
    pub seed: u64,
}

impl Default for IsoRoad {
    fn default() -> Self {
        IsoRoad {
            class: RoadClass::C,
            speed_m_s: 20.0,
            n_min_cycles_per_m: 0.011,
            n_max_cycles_per_m: 2.83,
            seed: 1,
        }
    }
}

impl IsoRoad {
    /// "class C at 20 m/s".
    pub fn label(&self) -> String {
        format!(
            "{} at {} m/s",
            self.class.label(),
            super::fields::num(self.speed_m_s)
        )
    }
}

/// A time test on a road profile — an ISO 8608 road generated from its class, or a measured
/// profile read from a file — : the random-road figures, spectra and ISO 2631-1 comfort of
/// every variant on that road.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IsoTest {
    /// Label of the test (unique in the project).
    pub name: String,
    /// The generated road; of a measured profile only `speed_m_s`, the speed it is driven
    /// at, is read.
    pub road: IsoRoad,
    /// A measured profile driven instead of the generated road; `None`: the ISO 8608 road.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<RoadProfile>,
    /// Simulated time, s (the profile's record length).
    pub duration_s: f64,
    /// Transient discarded before any figure, s.
    pub skip_s: f64,
}

impl Default for IsoTest {
    fn default() -> Self {
        IsoTest {
            name: "class C, 20 m/s".into(),
            road: IsoRoad::default(),
            profile: None,
            duration_s: 60.0,
            skip_s: 10.0,
        }
    }
}

impl IsoTest {
    /// "class C at 20 m/s", or "profile roads/a9.csv at 25 m/s".
    pub fn road_label(&self) -> String {
        match &self.profile {
            None => self.road.label(),
            Some(p) => format!(
                "profile {} at {} m/s",
                p.file,
                super::fields::num(self.road.speed_m_s)
            ),
        }
    }
}

/// A measured road profile (methods.md §10.5): a distance/elevation table or an OpenCRG
/// file, driven at the test's `road.speed_m_s`, resampled to the time step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoadProfile {
    /// The file: a CSV table (`x_m,z_m`, or `x_m,z_left_m,z_right_m`) or an OpenCRG file
    /// (`.crg`), its path relative to the project file's folder (or absolute).
    pub file: String,
    /// A CSV table's track when it has two (`z_left_m`, `z_right_m`).
    pub track: ProfileTrack,
    /// An OpenCRG file's lateral position `v` of the long section driven, m (between two
    /// long sections, interpolated).
    pub v_m: f64,
    /// Where the wheel starts, m along the profile from its first sample.
    pub start_m: f64,
    /// Remove the least-squares line of the driven section (grade and offset).
    pub detrend: bool,
    /// Cut-off wavelength of a zero-phase first-order high-pass, m; `None`: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub high_pass_m: Option<f64>,
}

impl Default for RoadProfile {
    fn default() -> Self {
        RoadProfile {
            file: String::new(),
            track: ProfileTrack::Left,
            v_m: 0.0,
            start_m: 0.0,
            detrend: true,
            high_pass_m: None,
        }
    }
}

/// The track of a two-track CSV profile.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ProfileTrack {
    #[default]
    Left,
    Right,
}

/// The folder a project's relative paths (its measured road profiles) start from: the
/// project file's, or the working folder for a project not read from a file. Not part of
/// the document: two projects that differ only in it are equal.
#[derive(Clone, Debug, Default)]
pub struct BaseDir(pub Option<std::path::PathBuf>);

impl PartialEq for BaseDir {
    fn eq(&self, _: &BaseDir) -> bool {
        true
    }
}

impl Project {
    /// Move the project's relative paths (its measured profiles') to start from `dir`: a
    /// file inside `dir` is named relative to it, any other by its absolute path; then
    /// `dir` is the base. What a project saved into another folder does, so its profiles
    /// are still found.
    pub fn relocate(&mut self, dir: &std::path::Path) {
        let s = &mut self.settings;
        let dir_abs = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        for t in &mut s.iso_tests {
            if let Some(p) = &mut t.profile
                && !p.file.trim().is_empty()
            {
                let abs = s.base_dir.resolve(&p.file);
                let abs = abs.canonicalize().unwrap_or_else(|_| {
                    // A file not there (yet): absolute from the working folder.
                    std::env::current_dir().map_or(abs.clone(), |cwd| cwd.join(&abs))
                });
                p.file = abs
                    .strip_prefix(&dir_abs)
                    .map(|r| r.to_path_buf())
                    .unwrap_or(abs)
                    .display()
                    .to_string();
            }
        }
        s.base_dir = BaseDir(Some(dir.to_path_buf()));
    }
}

impl BaseDir {
    /// `file` resolved against this folder.
    pub fn resolve(&self, file: &str) -> std::path::PathBuf {
        let f = std::path::Path::new(file);
        match &self.0 {
            Some(dir) if f.is_relative() => dir.join(f),
            _ => f.to_path_buf(),
        }
    }
}

/// ISO 2631-1 frequency weighting applied to the chassis acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum ComfortWeighting {
    /// Vertical, seated/standing/recumbent (the default).
    #[default]
    Wk,
    /// Horizontal.
    Wd,
}

impl ComfortWeighting {
    pub const ALL: [ComfortWeighting; 2] = [ComfortWeighting::Wk, ComfortWeighting::Wd];

    /// "Wk" or "Wd" (files, short labels).
    pub fn id(self) -> &'static str {
        match self {
            ComfortWeighting::Wk => "Wk",
            ComfortWeighting::Wd => "Wd",
        }
    }

    /// "Wk (vertical)" or "Wd (horizontal)".
    pub fn label(self) -> &'static str {
        match self {
            ComfortWeighting::Wk => "Wk (vertical)",
            ComfortWeighting::Wd => "Wd (horizontal)",
        }
    }

    /// The weighted chassis acceleration's symbol, "Wk·z̈" or "Wd·z̈".
    pub fn weighted_zdd(self) -> &'static str {
        match self {
            ComfortWeighting::Wk => "Wk·z̈",
            ComfortWeighting::Wd => "Wd·z̈",
        }
    }
}

/// Ride figures beyond the chapter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RideSettings {
    /// Weighting of the comfort figures (`a_w`, crest factor, MTVV, VDV). The chassis
    /// acceleration stands in for the seat.
    pub weighting: ComfortWeighting,
    /// Compute the comfort indexes `J̃c` and `Jc` on the weighted acceleration `W·z̈`
    /// (off: the chapter's unweighted `z̈`).
    pub weighted_comfort_index: bool,
    /// Tire-load threshold, as a fraction of the static load: the time tests report the
    /// time the load spends below it (0: lift-off).
    pub low_load_fraction: f64,
}

impl Default for RideSettings {
    fn default() -> Self {
        RideSettings {
            weighting: ComfortWeighting::Wk,
            weighted_comfort_index: false,
            low_load_fraction: 0.0,
        }
    }
}

/// The time test whose road the optimal bound is computed on.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum BoundTest {
    /// The random-road test (`settings.noise`).
    #[default]
    RandomRoad,
    /// The bump test (`settings.bump`).
    Bump,
    /// The ISO 8608 test of this name (`settings.iso_tests`).
    Iso(String),
}

/// The clairvoyant optimal bound (methods.md §13): the damping sequence `c(t) ∈ [c_min, c_max]`
/// minimising `w·Jc + (1 − w)·Jrh` on a time test's road known in advance. Non-causal: a
/// limit for every semi-active law with the same bounds, not a controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimalBound {
    pub test: BoundTest,
    /// The semi-active variant whose vehicle and `[c_min, c_max]` the bound has; empty:
    /// the first semi-active variant.
    pub variant: String,
    /// Weights `w` of the frontier, evenly spaced over `[0, 1]` (the three named bounds,
    /// w = 1, 0.5 and 0, are always computed); 0: only those three.
    pub frontier_points: usize,
    /// Most iterations of the optimisation per weight.
    pub max_iterations: usize,
    /// Stop when the best cost fell by less than this fraction over the last thirty iterations.
    pub tolerance: f64,
    /// Simulator steps per step of the grid the damping sequence is optimised on; the
    /// sequence is then held on the simulator's grid and costed there (1: optimise on the
    /// simulator's grid itself; 0: automatic, fine enough for the wheel hop).
    pub coarsening: usize,
    /// Most iterations on the simulator's grid after the coarse optimisation (0: the held
    /// coarse sequence is the answer; the accurate setting adds some).
    pub fine_iterations: usize,
}

impl Default for OptimalBound {
    fn default() -> Self {
        OptimalBound {
            test: BoundTest::RandomRoad,
            variant: String::new(),
            frontier_points: 11,
            max_iterations: 1000,
            tolerance: 1e-4,
            coarsening: 0,
            fine_iterations: 0,
        }
    }
}

/// Raised-cosine bump.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BumpTest {
    pub height_m: f64,
    pub start_s: f64,
    pub length_s: f64,
    pub duration_s: f64,
}

impl Default for BumpTest {
    fn default() -> Self {
        BumpTest {
            height_m: 0.05,
            start_s: 0.5,
            length_s: 0.1,
            duration_s: 2.0,
        }
    }
}

/// The passive trade-off sweep (methods.md §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TradeoffSweep {
    pub c_low: f64,
    pub c_high: f64,
    pub points: usize,
}

impl Default for TradeoffSweep {
    fn default() -> Self {
        TradeoffSweep {
            c_low: 100.0,
            c_high: 10_000.0,
            points: 50,
        }
    }
}

/// Built-in vehicle presets (methods.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    MotorcycleFront,
    Car,
}

impl Preset {
    pub const ALL: [Preset; 2] = [Preset::MotorcycleFront, Preset::Car];

    pub fn label(self) -> &'static str {
        match self {
            Preset::MotorcycleFront => "motorcycle front (approximate)",
            Preset::Car => "car (Renault Mégane Coupé)",
        }
    }

    pub fn vehicle(self) -> Vehicle {
        match self {
            Preset::MotorcycleFront => Vehicle {
                name: "motorcycle".into(),
                description: "Motorcycle front corner, approximate values chosen so that the \
                    landmarks of the reference study hold (stiff damping best below about 2 Hz, \
                    soft between about 2 and 10 Hz, stiff best for road holding above about \
                    11 Hz); not the book's own table."
                    .into(),
                m_body_kg: 100.0,
                m_wheel_kg: 20.0,
                k_spring_n_per_m: 10_000.0,
                k_tire_n_per_m: 150_000.0,
                stroke_min_m: -0.06,
                stroke_max_m: 0.06,
                end_stop_n_per_m: None,
                tire_lift_off: false,
                kind: VehicleKind::Quarter,
            },
            Preset::Car => Vehicle {
                name: "car".into(),
                description: "Renault Mégane Coupé quarter car (Poussot-Vassal, Sename et al.)."
                    .into(),
                m_body_kg: 315.0,
                m_wheel_kg: 37.5,
                k_spring_n_per_m: 29_500.0,
                k_tire_n_per_m: 210_000.0,
                stroke_min_m: -0.08,
                stroke_max_m: 0.08,
                end_stop_n_per_m: None,
                tire_lift_off: false,
                kind: VehicleKind::Quarter,
            },
        }
    }
}

impl Damper {
    /// Short controller identifier used in CSV files.
    pub fn controller_id(&self) -> &'static str {
        match self {
            Damper::Passive { .. } => "passive",
            Damper::SemiActive { law, .. } => law.id(),
        }
    }

    /// `(c_min, c_max)` of a semi-active damper.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match *self {
            Damper::Passive { .. } => None,
            Damper::SemiActive { c_min, c_max, .. } => Some((c_min, c_max)),
        }
    }

    /// The MR damper of a semi-active damper, if it has one.
    pub fn mr(&self) -> Option<&MrDamper> {
        match self {
            Damper::Passive { .. } => None,
            Damper::SemiActive { mr, .. } => mr.as_ref(),
        }
    }

    /// `(c_min, c_max)` of an ideal semi-active damper (not an MR one): what the optimal
    /// bound, which assumes `F = c·żdef`, can take its range from.
    pub fn ideal_bounds(&self) -> Option<(f64, f64)> {
        if self.mr().is_some() {
            None
        } else {
            self.bounds()
        }
    }
}

impl ControlLaw {
    /// Every law, with the default parameters a new variant gets (α = 0.5, β = 0.5,
    /// automatic SH-ADD cross-over, c_sky = c_max, the balanced LQ weights).
    pub const ALL: [ControlLaw; 8] = [
        ControlLaw::Skyhook,
        ControlLaw::SkyhookLa {
            alpha: 0.5,
            c_sky: None,
        },
        ControlLaw::Groundhook,
        ControlLaw::Hybrid { beta: 0.5 },
        ControlLaw::Add,
        ControlLaw::ShAdd { f_cross_hz: None },
        ControlLaw::Pdd,
        LqWeights::BALANCED.law(),
    ];

    pub const ALL_IDS: [&'static str; 8] = [
        "skyhook",
        "skyhook-la",
        "groundhook",
        "hybrid",
        "add",
        "sh-add",
        "pdd",
        "lq",
    ];

    pub fn id(&self) -> &'static str {
        match self {
            ControlLaw::Skyhook => "skyhook",
            ControlLaw::SkyhookLa { .. } => "skyhook-la",
            ControlLaw::Groundhook => "groundhook",
            ControlLaw::Hybrid { .. } => "hybrid",
            ControlLaw::Add => "add",
            ControlLaw::ShAdd { .. } => "sh-add",
            ControlLaw::Pdd => "pdd",
            ControlLaw::Lq { .. } => "lq",
        }
    }

    pub fn label(&self) -> &'static str {
        match self {
            ControlLaw::Skyhook => "Skyhook (two-state)",
            ControlLaw::SkyhookLa { .. } => "Skyhook, linear approximation",
            ControlLaw::Groundhook => "Groundhook",
            ControlLaw::Hybrid { .. } => "Hybrid skyhook-groundhook",
            ControlLaw::Add => "ADD (acceleration driven)",
            ControlLaw::ShAdd { .. } => "Mixed SH-ADD",
            ControlLaw::Pdd => "PDD (power driven)",
            ControlLaw::Lq { .. } => "LQ (clipped optimal)",
        }
    }

    /// The weights of an LQ law.
    pub fn lq_weights(&self) -> Option<LqWeights> {
        match *self {
            ControlLaw::Lq { q_a, q_d, q_t, r } => Some(LqWeights { q_a, q_d, q_t, r }),
            _ => None,
        }
    }
}

impl Project {
    pub fn vehicle(&self, name: &str) -> Option<&Vehicle> {
        self.vehicles.iter().find(|v| v.name == name)
    }

    pub fn variant(&self, name: &str) -> Option<&Variant> {
        self.variants.iter().find(|v| v.name == name)
    }

    pub fn reference_variant(&self) -> Option<&Variant> {
        self.variant(&self.settings.reference)
    }
}
