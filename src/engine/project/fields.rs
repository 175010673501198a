//! The numeric fields of a project: their typed paths and their specifications (label,
//! meaning, unit, display scale, allowed range). The validation checks every field against
//! its range here and the editor takes its labels, tooltips, units and drag ranges from the
//! same table, so the two never disagree. Limits that depend on other fields (the time step,
//! `c_min <= c_max`) are checked by the validation beyond these ranges.

use std::fmt;

use super::limits::*;

/// The editor groups of the fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Group {
    Vehicle,
    /// A half car's body: pitch inertia, axle distances, seat.
    HalfCar,
    /// A half car's rear axle.
    RearAxle,
    Damper,
    Law,
    Mr,
    General,
    SineSweep,
    Noise,
    /// The shaped white noise of the random-road test (unused with an ISO 8608 road).
    NoiseShape,
    Bump,
    Tradeoff,
    Ride,
    Bound,
    /// The damper loop test.
    Loops,
    IsoTest,
    Road,
}

/// Who a field belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Owner {
    Vehicle(usize),
    Variant(usize),
    /// A half-car variant's rear damper, `variants[i].rear_damper` (its fields are the
    /// variant's damper fields).
    RearDamper(usize),
    Settings,
    /// `settings.iso_tests[i]`.
    IsoTest(usize),
    /// An ISO 8608 road: `settings.noise.iso_road` or `settings.iso_tests[i].road`.
    Road(RoadAt),
}

/// Where an ISO 8608 road of the project is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadAt {
    /// `settings.noise.iso_road`: the random-road test's profile.
    Noise,
    /// `settings.iso_tests[i].road`.
    IsoTest(usize),
}

/// The unit of damping coefficients.
const NS: &str = "N·s/m";

/// The field table: every numeric field once, with its owner, editor group, path after the
/// owner and specification. The `Field` enum, [`Field::ALL`], [`Field::suffix`],
/// [`Field::group`] and [`Field::spec`] are generated from it (the document's place of each
/// field is the place table of [`FieldPath::get`] and [`FieldPath::set`]).
macro_rules! field_table {
    ($($name:ident: $owner:ident, $group:ident, $suffix:literal, $spec:expr;)*) => {
        /// A numeric field of a vehicle, a variant's damper or the analysis settings.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Field {
            $($name,)*
        }

        impl Field {
            /// Every field, in table order.
            pub const ALL: [Field; [$(stringify!($name)),*].len()] = [$(Field::$name),*];

            /// The path after the owner (`m_body_kg`, `damper.c_min`, `sine_sweep.points`).
            pub fn suffix(self) -> &'static str {
                match self {
                    $(Field::$name => $suffix,)*
                }
            }

            /// The kind of owner the field belongs to.
            fn owner_kind(self) -> Kind {
                match self {
                    $(Field::$name => Kind::$owner,)*
                }
            }

            /// The editor group the field is shown in.
            pub fn group(self) -> Group {
                match self {
                    $(Field::$name => Group::$group,)*
                }
            }

            /// The field's specification.
            pub fn spec(self) -> FieldSpec {
                match self {
                    $(Field::$name => $spec,)*
                }
            }
        }
    };
}

field_table! {
    MBody: Vehicle, Vehicle, "m_body_kg",
        spec("Sprung mass M", "kg", Range::closed(MASS_KG.0, MASS_KG.1), "Chassis mass carried by this corner").decimals(1);
    MWheel: Vehicle, Vehicle, "m_wheel_kg",
        spec("Unsprung mass m", "kg", Range::closed(MASS_KG.0, MASS_KG.1), "Wheel, brake and moving part of the suspension").decimals(2);
    KSpring: Vehicle, Vehicle, "k_spring_n_per_m",
        spec("Spring stiffness k", "N/m", Range::closed(STIFFNESS_N_PER_M.0, STIFFNESS_N_PER_M.1), "Suspension spring rate at the wheel").shown("kN/m", 1e-3).decimals(2);
    KTire: Vehicle, Vehicle, "k_tire_n_per_m",
        spec("Tire stiffness kt", "N/m", Range::closed(STIFFNESS_N_PER_M.0, STIFFNESS_N_PER_M.1), "Vertical tire stiffness").shown("kN/m", 1e-3).decimals(1);
    StrokeMin: Vehicle, Vehicle, "stroke_min_m",
        spec("Stroke limit (compression)", "m", Range::closed_open(-MAX_STROKE_M, 0.0), "Lower end of the free stroke zdef_min").shown("mm", 1e3).decimals(1).note(" (compression is negative: the free stroke must contain the static position 0)");
    StrokeMax: Vehicle, Vehicle, "stroke_max_m",
        spec("Stroke limit (extension)", "m", Range::open_closed(0.0, MAX_STROKE_M), "Upper end of the free stroke zdef_max").shown("mm", 1e3).decimals(1).note(" (extension is positive: the free stroke must contain the static position 0)");
    EndStop: Vehicle, Vehicle, "end_stop_n_per_m",
        spec("End-stops", "N/m", Range::open_closed(0.0, MAX_END_STOP_N_PER_M), "Stiffness added outside the free stroke; off: linear spring").shown("kN/m", 1e-3).decimals(1).note(" when set (use None for no end-stop)");
    PitchInertia: Vehicle, HalfCar, "kind.pitch_inertia_kg_m2",
        spec("Pitch inertia I", "kg·m²", Range::closed(PITCH_INERTIA_KG_M2.0, PITCH_INERTIA_KG_M2.1), "Pitch moment of inertia of the side's sprung mass about its centre of gravity").decimals(1);
    AxleA: Vehicle, HalfCar, "kind.a_m",
        spec("Front axle a", "m", Range::closed(AXLE_DISTANCE_M.0, AXLE_DISTANCE_M.1), "Distance from the centre of gravity forward to the front axle").decimals(3);
    AxleB: Vehicle, HalfCar, "kind.b_m",
        spec("Rear axle b", "m", Range::closed(AXLE_DISTANCE_M.0, AXLE_DISTANCE_M.1), "Distance from the centre of gravity back to the rear axle").decimals(3);
    SeatX: Vehicle, HalfCar, "kind.seat_x_m",
        spec("Seat position", "m", Range::closed(-AXLE_DISTANCE_M.1, AXLE_DISTANCE_M.1), "Seat (comfort point) ahead of the centre of gravity, negative behind it").decimals(3).note(" (and within the wheelbase: from −b to a)");
    RearMWheel: Vehicle, RearAxle, "kind.rear.m_wheel_kg",
        spec("Rear unsprung mass", "kg", Range::closed(MASS_KG.0, MASS_KG.1), "Rear wheel, brake and moving part of the suspension").decimals(2);
    RearKSpring: Vehicle, RearAxle, "kind.rear.k_spring_n_per_m",
        spec("Rear spring stiffness", "N/m", Range::closed(STIFFNESS_N_PER_M.0, STIFFNESS_N_PER_M.1), "Rear suspension spring rate at the wheel").shown("kN/m", 1e-3).decimals(2);
    RearKTire: Vehicle, RearAxle, "kind.rear.k_tire_n_per_m",
        spec("Rear tire stiffness", "N/m", Range::closed(STIFFNESS_N_PER_M.0, STIFFNESS_N_PER_M.1), "Vertical stiffness of the rear tire").shown("kN/m", 1e-3).decimals(1);
    RearStrokeMin: Vehicle, RearAxle, "kind.rear.stroke_min_m",
        spec("Rear stroke limit (compression)", "m", Range::closed_open(-MAX_STROKE_M, 0.0), "Lower end of the rear free stroke").shown("mm", 1e3).decimals(1).note(" (compression is negative: the free stroke must contain the static position 0)");
    RearStrokeMax: Vehicle, RearAxle, "kind.rear.stroke_max_m",
        spec("Rear stroke limit (extension)", "m", Range::open_closed(0.0, MAX_STROKE_M), "Upper end of the rear free stroke").shown("mm", 1e3).decimals(1).note(" (extension is positive: the free stroke must contain the static position 0)");
    RearEndStop: Vehicle, RearAxle, "kind.rear.end_stop_n_per_m",
        spec("Rear end-stops", "N/m", Range::open_closed(0.0, MAX_END_STOP_N_PER_M), "Stiffness added outside the rear free stroke; off: linear spring").shown("kN/m", 1e-3).decimals(1).note(" when set (use None for no end-stop)");
    C: Variant, Damper, "damper.c",
        spec("Damping c", NS, Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Linear damping coefficient").decimals(0);
    CMin: Variant, Damper, "damper.c_min",
        spec("c_min", NS, Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Softest coefficient the damper can reach").decimals(0);
    CMax: Variant, Damper, "damper.c_max",
        spec("c_max", NS, Range::open_closed(0.0, MAX_DAMPING_NS_PER_M), "Stiffest coefficient the damper can reach").decimals(0);
    ActuatorHz: Variant, Damper, "damper.actuator_hz",
        spec("Actuator lag", "Hz", Range::positive(), "Bandwidth of a first-order lag on the coefficient; off: ideal (at most 0.25/(2π·dt))").decimals(1);
    ControllerRateHz: Variant, Damper, "damper.controller_rate_hz",
        spec("Controller rate", "Hz", Range::positive(), "Sample rate of the controller; off: every integration step (at most 1/dt)").decimals(0);
    Alpha: Variant, Law, "damper.law.alpha",
        spec("α", "", Range::closed(0.0, 1.0), "Blend: 1 = pure skyhook, 0 = passive-like");
    CSky: Variant, Law, "damper.law.c_sky",
        spec("c_sky", NS, Range::open_closed(0.0, MAX_DAMPING_NS_PER_M), "Skyhook gain; off: c_max").decimals(0).note(" when set (use None for c_sky = c_max)");
    Beta: Variant, Law, "damper.law.beta",
        spec("β", "", Range::closed(0.0, 1.0), "Weight of skyhook (1) against groundhook (0)");
    FCrossHz: Variant, Law, "damper.law.f_cross_hz",
        spec("Cross-over", "Hz", Range::positive(), "Switching frequency α/2π; off: where the c_min and c_max acceleration responses cross").decimals(2).note(" when set (use None for the automatic cross-over)");
    LqQa: Variant, Law, "damper.law.q_a",
        spec("q_a", "", Range::closed(0.0, MAX_LQ_WEIGHT), "LQ weight of the chassis acceleration z''²").decimals(3);
    LqQd: Variant, Law, "damper.law.q_d",
        spec("q_d", "", Range::open_closed(0.0, MAX_LQ_WEIGHT), "LQ weight of the suspension deflection zdef²").decimals(1).note(" (the LQ problem is degenerate without a zdef weight)");
    LqQt: Variant, Law, "damper.law.q_t",
        spec("q_t", "", Range::closed(0.0, MAX_LQ_WEIGHT), "LQ weight of the tire deflection zdeft²").decimals(1);
    LqR: Variant, Law, "damper.law.r",
        spec("r", "", Range::closed(0.0, MAX_LQ_WEIGHT), "LQ weight of the damper force u²").decimals(9);
    MrVMax: Variant, Mr, "damper.mr.v_max",
        spec("v_max", "V", Range::open_closed(0.0, MR_MAX_VOLTAGE_V), "Command voltage at c_max: the law's c_ref in [c_min, c_max] maps onto [0, v_max]").decimals(3);
    MrC0a: Variant, Mr, "damper.mr.model.c0a",
        spec("c0a", NS, Range::open_closed(0.0, MAX_DAMPING_NS_PER_M), "Viscous damping above yield, at 0 V").decimals(0);
    MrC0b: Variant, Mr, "damper.mr.model.c0b",
        spec("c0b", "N·s/(m·V)", Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Growth of c0 with the filtered voltage u").decimals(1);
    MrK0: Variant, Mr, "damper.mr.model.k0",
        spec("k0", "N/m", Range::closed(0.0, STIFFNESS_N_PER_M.1), "Stiffness above yield").decimals(0);
    MrC1a: Variant, Mr, "damper.mr.model.c1a",
        spec("c1a", NS, Range::open_closed(0.0, MAX_DAMPING_NS_PER_M), "Viscous damping below yield (the roll-off at low velocity), at 0 V").decimals(0);
    MrC1b: Variant, Mr, "damper.mr.model.c1b",
        spec("c1b", "N·s/(m·V)", Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Growth of c1 with u").decimals(1);
    MrK1: Variant, Mr, "damper.mr.model.k1",
        spec("k1", "N/m", Range::closed(0.0, STIFFNESS_N_PER_M.1), "Accumulator stiffness (its preload x0 is left out: it only shifts the static equilibrium)").decimals(0);
    MrAlphaA: Variant, Mr, "damper.mr.model.alpha_a",
        spec("αa", "N/m", Range::closed(0.0, MAX_MR_ALPHA_N_PER_M), "Bouc-Wen coefficient α at 0 V").decimals(0);
    MrAlphaB: Variant, Mr, "damper.mr.model.alpha_b",
        spec("αb", "N/(m·V)", Range::closed(0.0, MAX_MR_ALPHA_N_PER_M), "Growth of α with u").decimals(0);
    MrGamma: Variant, Mr, "damper.mr.model.gamma",
        spec("γ", "m⁻ⁿ", Range::closed(0.0, MAX_MR_HYSTERESIS), "Hysteresis shape (with β: z saturates at (A/(γ+β))^(1/n))").decimals(0);
    MrBeta: Variant, Mr, "damper.mr.model.beta",
        spec("β", "m⁻ⁿ", Range::closed(0.0, MAX_MR_HYSTERESIS), "Hysteresis shape").decimals(0);
    MrA: Variant, Mr, "damper.mr.model.a",
        spec("A", "", Range::open_closed(0.0, MAX_MR_A), "Hysteresis scale").decimals(1);
    MrN: Variant, Mr, "damper.mr.model.n",
        spec("n", "", Range::closed(MR_EXPONENT.0, MR_EXPONENT.1), "Hysteresis exponent: the sharpness of the yield").decimals(2);
    MrCva: Variant, Mr, "damper.mr.model.c_va",
        spec("c_va", NS, Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Viscous damping at 0 V").decimals(0);
    MrCvb: Variant, Mr, "damper.mr.model.c_vb",
        spec("c_vb", "N·s/(m·V)", Range::closed(0.0, MAX_DAMPING_NS_PER_M), "Growth of the viscous damping with u").decimals(1);
    MrFya: Variant, Mr, "damper.mr.model.f_ya",
        spec("F_ya", "N", Range::closed(0.0, MAX_MR_YIELD_FORCE_N), "Yield force at 0 V").decimals(1);
    MrFyb: Variant, Mr, "damper.mr.model.f_yb",
        spec("F_yb", "N/V", Range::closed(0.0, MAX_MR_YIELD_FORCE_N), "Growth of the yield force with u").decimals(1);
    MrBetaXdot: Variant, Mr, "damper.mr.model.beta_xdot",
        spec("β", "s/m", Range::closed(0.0, MAX_MR_TANH_GAIN), "Velocity gain inside the tanh").decimals(2);
    MrDeltaX: Variant, Mr, "damper.mr.model.delta_x",
        spec("δ", "1/m", Range::closed(-MAX_MR_TANH_GAIN, MAX_MR_TANH_GAIN), "Displacement gain inside the tanh").decimals(2);
    MrEta: Variant, Mr, "damper.mr.model.eta",
        spec("η", "1/s", Range::open_closed(0.0, MAX_MR_ETA_PER_S), "Voltage lag: u' = −η·(u − v)").decimals(1);
    SpeedMS: Settings, General, "speed_m_s",
        spec("Driving speed", "m/s", Range::closed(SPEED_M_S.0, SPEED_M_S.1), "Driving speed on the sine, bump and shaped-noise roads: a half car's rear wheel follows the front (a+b)/v later").decimals(2);
    DtS: Settings, General, "dt_s",
        spec("Time step dt", "s", Range::closed(DT_S.0, DT_S.1), "Fixed RK4 step; must resolve wheel hop and controller switching").shown("ms", 1e3).decimals(4);
    ComfortBandHz: Settings, General, "comfort_band_hz",
        spec("Comfort band", "Hz", Range::positive(), "Upper frequency of J̃c (at most the sweep's highest frequency)").decimals(1);
    RoadholdingBandHz: Settings, General, "roadholding_band_hz",
        spec("Road-holding band", "Hz", Range::positive(), "Upper frequency of J̃rh (at most the sweep's highest frequency)").decimals(1);
    SweepFMinHz: Settings, SineSweep, "sine_sweep.f_min_hz",
        spec("Lowest frequency", "Hz", Range::positive(), "First point of the log grid");
    SweepFMaxHz: Settings, SineSweep, "sine_sweep.f_max_hz",
        spec("Highest frequency", "Hz", Range::positive(), "Last point of the log grid (at most a quarter of 1/dt)").decimals(2);
    SweepPoints: Settings, SineSweep, "sine_sweep.points",
        spec("Grid points", "", Range::closed(SWEEP_POINTS.0 as f64, SWEEP_POINTS.1 as f64), "Number of log-spaced frequencies").integer();
    SweepAmplitude: Settings, SineSweep, "sine_sweep.amplitude_m",
        spec("Amplitude A", "m", Range::closed(MIN_AMPLITUDE_M, SWEEP_MAX_AMPLITUDE_M), "Road sine amplitude (1 to 5 cm in the chapter)").shown("cm", 100.0).decimals(2);
    SweepPeriods: Settings, SineSweep, "sine_sweep.periods",
        spec("Recorded periods P", "", Range::closed(SWEEP_PERIODS.0 as f64, SWEEP_PERIODS.1 as f64), "Periods in the estimation window").integer();
    SettleMinPeriods: Settings, SineSweep, "sine_sweep.settle_min_periods",
        spec("Settling periods", "", Range::closed(0.0, SWEEP_MAX_SETTLE_PERIODS as f64), "The transient lasts at least this many periods...").integer();
    SettleMinS: Settings, SineSweep, "sine_sweep.settle_min_s",
        spec("Settling time", "s", Range::closed(0.0, SWEEP_MAX_SETTLE_S), "...and at least this long (rounded up to whole periods)").decimals(1);
    SteadyTolerance: Settings, SineSweep, "sine_sweep.steady_tolerance",
        spec("Steady tolerance", "", Range::closed(SWEEP_STEADY_TOLERANCE.0, SWEEP_STEADY_TOLERANCE.1), "End the settling, and repeat the last recorded period, once the state at successive period starts agrees within this (relative to each state's amplitude); 0: settle and record every period as above");
    NoiseDuration: Settings, Noise, "noise.duration_s",
        spec("Duration T", "s", Range::open_closed(0.0, NOISE_MAX_DURATION_S), "Simulated time of the broad-band test").decimals(1);
    NoiseSkip: Settings, Noise, "noise.skip_s",
        spec("Skipped transient", "s", Range::at_least(0.0), "Discarded before any estimate (less than the duration)").decimals(1);
    NoiseRms: Settings, NoiseShape, "noise.rms_m",
        spec("Road RMS", "m", Range::closed(MIN_AMPLITUDE_M, NOISE_MAX_RMS_M), "RMS road height after scaling").shown("mm", 1e3).decimals(2);
    NoiseCornerHz: Settings, NoiseShape, "noise.corner_hz",
        spec("Shaping corner", "Hz", Range::open_closed(0.0, NOISE_MAX_CORNER_HZ), "Corner of the leaky integrator shaping the white noise");
    NoiseSeed: Settings, NoiseShape, "noise.seed",
        spec("Seed", "", Range::closed(0.0, u64::MAX as f64), "Same seed, same road for every variant").integer();
    WelchResolutionHz: Settings, Noise, "noise.welch_resolution_hz",
        spec("Welch resolution", "Hz", Range::closed(NOISE_WELCH_RESOLUTION_HZ.0, NOISE_WELCH_RESOLUTION_HZ.1), "Frequency resolution of the spectral estimates");
    NoiseFMaxHz: Settings, Noise, "noise.f_max_hz",
        spec("Highest frequency", "Hz", Range::positive(), "Algorithm 2 is reported up to here (at most a quarter of 1/dt)").decimals(1);
    BumpHeight: Settings, Bump, "bump.height_m",
        spec("Height h", "m", Range::open_closed(-BUMP_MAX_ABS_HEIGHT_M, BUMP_MAX_ABS_HEIGHT_M), "Raised-cosine bump height (negative: a pothole; at least 1 µm either way)").shown("cm", 100.0).decimals(1);
    BumpStart: Settings, Bump, "bump.start_s",
        spec("Start t0", "s", Range::at_least(0.0), "Time the wheel reaches the bump");
    BumpLength: Settings, Bump, "bump.length_s",
        spec("Length T", "s", Range::positive(), "Time spent on the bump (at least 10 time steps)");
    BumpDuration: Settings, Bump, "bump.duration_s",
        spec("Duration", "s", Range::open_closed(0.0, BUMP_MAX_DURATION_S), "Simulated time (covers the whole bump)").decimals(2);
    TradeoffCLow: Settings, Tradeoff, "tradeoff.c_low",
        spec("Lowest damping", NS, Range::open_closed(0.0, TRADEOFF_MAX_C), "First passive damping of the sweep").decimals(0);
    TradeoffCHigh: Settings, Tradeoff, "tradeoff.c_high",
        spec("Highest damping", NS, Range::open_closed(0.0, TRADEOFF_MAX_C), "Last passive damping of the sweep").decimals(0);
    TradeoffPoints: Settings, Tradeoff, "tradeoff.points",
        spec("Points", "", Range::closed(TRADEOFF_POINTS.0 as f64, TRADEOFF_POINTS.1 as f64), "Log-spaced dampings").integer();
    LowLoadFraction: Settings, Ride, "ride.low_load_fraction",
        spec("Low tire load", "", Range::closed(0.0, 1.0), "Fraction of the static tire load at or below which the time tests count the time (0: the time off the road)").shown("%", 100.0).decimals(1);
    BoundFrontierPoints: Settings, Bound, "optimal_bound.frontier_points",
        spec("Frontier weights", "", Range::closed(BOUND_FRONTIER_POINTS.0 as f64, BOUND_FRONTIER_POINTS.1 as f64), "Weights w of w·Jc + (1−w)·Jrh evenly spaced over [0, 1], one optimisation each (0: only the comfort, balanced and road-holding bounds)").integer();
    BoundMaxIterations: Settings, Bound, "optimal_bound.max_iterations",
        spec("Iterations", "", Range::closed(BOUND_MAX_ITERATIONS.0 as f64, BOUND_MAX_ITERATIONS.1 as f64), "Most projected-gradient iterations per weight").integer();
    BoundTolerance: Settings, Bound, "optimal_bound.tolerance",
        spec("Tolerance", "", Range::closed(BOUND_TOLERANCE.0, BOUND_TOLERANCE.1), "Stop when the best cost fell by less than this fraction over the last thirty iterations");
    BoundCoarsening: Settings, Bound, "optimal_bound.coarsening",
        spec("Coarsening", "", Range::closed(BOUND_COARSENING.0 as f64, BOUND_COARSENING.1 as f64), "Simulator steps per step of the grid the damping sequence is optimised on; the sequence is then held and costed on the simulator's grid (0: automatic, 140 steps per wheel-hop period; 1: optimise on the simulator's grid)").integer();
    BoundFineIterations: Settings, Bound, "optimal_bound.fine_iterations",
        spec("Fine iterations", "", Range::closed(BOUND_FINE_ITERATIONS.0 as f64, BOUND_FINE_ITERATIONS.1 as f64), "Most iterations on the simulator's grid after the coarse optimisation (0: the held coarse sequence; the accurate setting)").integer();
    LoopFHz: Settings, Loops, "loops.f_hz",
        spec("Frequency f", "Hz", Range::closed(LOOP_F_HZ.0, LOOP_F_HZ.1), "Frequency of the imposed displacement x = X·sin(2πft)").decimals(2);
    LoopAmplitude: Settings, Loops, "loops.amplitude_m",
        spec("Amplitude X", "m", Range::closed(LOOP_AMPLITUDE_M.0, LOOP_AMPLITUDE_M.1), "Amplitude of the imposed displacement").shown("cm", 100.0).decimals(2);
    IsoDuration: IsoTest, IsoTest, "duration_s",
        spec("Duration T", "s", Range::open_closed(0.0, NOISE_MAX_DURATION_S), "Simulated time; also the profile's record length (resolution 1/T)").decimals(1);
    IsoSkip: IsoTest, IsoTest, "skip_s",
        spec("Skipped transient", "s", Range::at_least(0.0), "Discarded before any figure (less than the duration)").decimals(1);
    ProfileStart: IsoTest, IsoTest, "profile.start_m",
        spec("Start", "m", Range::at_least(0.0), "Where the wheel starts along the measured profile, from its first sample").decimals(2);
    ProfileV: IsoTest, IsoTest, "profile.v_m",
        spec("Lateral v", "m", Range::closed(-1000.0, 1000.0), "An OpenCRG file's lateral position of the long section driven (interpolated between two)").decimals(3);
    ProfileHighPass: IsoTest, IsoTest, "profile.high_pass_m",
        spec("High-pass λ", "m", Range::open_closed(0.0, MAX_HIGH_PASS_M), "Cut-off wavelength of a zero-phase first-order high-pass of the measured profile").decimals(1);
    RoadGdN0: Road, Road, "class.gd_n0_m3",
        spec("Gd(n0)", "m³", Range::open_closed(0.0, ROAD_MAX_GD_N0_M3), "Displacement PSD at n0 = 0.1 cycles/m, one-sided, m² per cycle/m (not the angular table)").shown("10⁻⁶ m³", 1e6).decimals(2);
    RoadWaviness: Road, Road, "class.waviness",
        spec("Waviness w", "", Range::closed(ROAD_WAVINESS.0, ROAD_WAVINESS.1), "Exponent of Gd(n) = Gd(n0)·(n/n0)^(−w); 2 for the ISO classes");
    RoadSpeed: Road, Road, "speed_m_s",
        spec("Speed v", "m/s", Range::closed(ROAD_SPEED_M_S.0, ROAD_SPEED_M_S.1), "Vehicle speed: temporal frequency f = v·n").decimals(2);
    RoadNMin: Road, Road, "n_min_cycles_per_m",
        spec("Lowest n1", "cycles/m", Range::closed(ROAD_MIN_N_CYCLES_PER_M, ROAD_MAX_N_CYCLES_PER_M), "Lowest spatial frequency of the profile (0.011 cycles/m: 90 m waves)").decimals(4);
    RoadNMax: Road, Road, "n_max_cycles_per_m",
        spec("Highest n2", "cycles/m", Range::open_closed(0.0, ROAD_MAX_N_CYCLES_PER_M), "Highest spatial frequency (2.83 cycles/m: 0.35 m waves)").decimals(3);
    RoadSeed: Road, Road, "seed",
        spec("Seed", "", Range::closed(0.0, u64::MAX as f64), "Random phases: same seed, same road for every variant").integer();
}

/// The typed path of one field: `FieldPath::vehicle(0, Field::MBody)` is
/// `vehicles[0].m_body_kg`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FieldPath {
    pub owner: Owner,
    pub field: Field,
}

impl FieldPath {
    pub fn vehicle(i: usize, field: Field) -> FieldPath {
        FieldPath {
            owner: Owner::Vehicle(i),
            field,
        }
    }

    pub fn variant(i: usize, field: Field) -> FieldPath {
        FieldPath {
            owner: Owner::Variant(i),
            field,
        }
    }

    pub fn of(owner: Owner, field: Field) -> FieldPath {
        FieldPath { owner, field }
    }

    pub fn settings(field: Field) -> FieldPath {
        FieldPath {
            owner: Owner::Settings,
            field,
        }
    }

    /// The typed path of a path string (`None` for paths that are not a numeric field).
    pub fn parse(path: &str) -> Option<FieldPath> {
        let (owner, rest) = if let Some(r) = path.strip_prefix("settings.iso_tests[") {
            let (index, rest) = r.split_once("].")?;
            let i: usize = index.parse().ok()?;
            match rest.strip_prefix("road.") {
                Some(rest) => (Owner::Road(RoadAt::IsoTest(i)), rest),
                None => (Owner::IsoTest(i), rest),
            }
        } else if let Some(r) = path.strip_prefix("settings.noise.iso_road.") {
            (Owner::Road(RoadAt::Noise), r)
        } else if let Some(r) = path.strip_prefix("settings.") {
            (Owner::Settings, r)
        } else {
            let (kind, r) = path.split_once('[')?;
            let (index, rest) = r.split_once("].")?;
            let i: usize = index.parse().ok()?;
            match kind {
                "vehicles" => (Owner::Vehicle(i), rest),
                "variants" => match rest.strip_prefix("rear_") {
                    Some(rear) => (Owner::RearDamper(i), rear),
                    None => (Owner::Variant(i), rest),
                },
                _ => return None,
            }
        };
        Field::ALL
            .iter()
            .find(|f| f.owner_kind() == kind_of(owner) && f.suffix() == rest)
            .map(|&field| FieldPath { owner, field })
    }
}

/// A value a numeric field holds: read as `f64` (`None` for an unset option), written from
/// `f64` (a whole number rounded and kept at or above 0; an option set on).
trait Slot {
    fn read(&self) -> Option<f64>;
    fn write(&mut self, v: f64);
}

impl Slot for f64 {
    fn read(&self) -> Option<f64> {
        Some(*self)
    }
    fn write(&mut self, v: f64) {
        *self = v;
    }
}

impl Slot for Option<f64> {
    fn read(&self) -> Option<f64> {
        *self
    }
    fn write(&mut self, v: f64) {
        *self = Some(v);
    }
}

macro_rules! whole_slot {
    ($($t:ty),*) => {$(
        impl Slot for $t {
            fn read(&self) -> Option<f64> {
                Some(*self as f64)
            }
            fn write(&mut self, v: f64) {
                *self = v.round().max(0.0).min(<$t>::MAX as f64) as $t;
            }
        }
    )*};
}
whole_slot!(usize, u32, u64);

/// The place of every numeric field in the document, written once: [`FieldPath::slot`] and
/// [`FieldPath::slot_mut`] are both expanded from it (`$r` is `&` or `&mut`, and the same
/// patterns then borrow to read or to write), so reading and writing cannot disagree.
macro_rules! field_places {
    ($self:ident, $p:ident, $get:ident, $opt:ident, $($r:tt)+) => {{
        use super::{ControlLaw as L, Damper as D, MrModel, RoadClass};
        use Field::*;
        match $self.owner {
            Owner::Vehicle(i) => {
                let x = $($r)+ *$p.vehicles.$get(i)?;
                Some(match $self.field {
                    MBody => $($r)+ x.m_body_kg as $($r)+ dyn Slot,
                    MWheel => $($r)+ x.m_wheel_kg,
                    KSpring => $($r)+ x.k_spring_n_per_m,
                    KTire => $($r)+ x.k_tire_n_per_m,
                    StrokeMin => $($r)+ x.stroke_min_m,
                    StrokeMax => $($r)+ x.stroke_max_m,
                    EndStop => $($r)+ x.end_stop_n_per_m,
                    f => {
                        let super::VehicleKind::Half(h) = $($r)+ x.kind else {
                            return None;
                        };
                        match f {
                            PitchInertia => $($r)+ h.pitch_inertia_kg_m2,
                            AxleA => $($r)+ h.a_m,
                            AxleB => $($r)+ h.b_m,
                            SeatX => $($r)+ h.seat_x_m,
                            RearMWheel => $($r)+ h.rear.m_wheel_kg,
                            RearKSpring => $($r)+ h.rear.k_spring_n_per_m,
                            RearKTire => $($r)+ h.rear.k_tire_n_per_m,
                            RearStrokeMin => $($r)+ h.rear.stroke_min_m,
                            RearStrokeMax => $($r)+ h.rear.stroke_max_m,
                            RearEndStop => $($r)+ h.rear.end_stop_n_per_m,
                            _ => return None,
                        }
                    }
                })
            }
            Owner::Variant(_) | Owner::RearDamper(_) => {
                let damper = match $self.owner {
                    Owner::RearDamper(i) => $p.variants.$get(i)?.rear_damper.$opt()?,
                    Owner::Variant(i) => $($r)+ $p.variants.$get(i)?.damper,
                    _ => return None,
                };
                let slot: $($r)+ dyn Slot = match (damper, $self.field) {
                    (D::Passive { c }, C) => c,
                    (D::SemiActive { c_min, .. }, CMin) => c_min,
                    (D::SemiActive { c_max, .. }, CMax) => c_max,
                    (D::SemiActive { actuator_hz, .. }, ActuatorHz) => actuator_hz,
                    (D::SemiActive { controller_rate_hz, .. }, ControllerRateHz) => controller_rate_hz,
                    (D::SemiActive { law: L::SkyhookLa { alpha, .. }, .. }, Alpha) => alpha,
                    (D::SemiActive { law: L::SkyhookLa { c_sky, .. }, .. }, CSky) => c_sky,
                    (D::SemiActive { law: L::Hybrid { beta }, .. }, Beta) => beta,
                    (D::SemiActive { law: L::ShAdd { f_cross_hz }, .. }, FCrossHz) => f_cross_hz,
                    (D::SemiActive { law: L::Lq { q_a, .. }, .. }, LqQa) => q_a,
                    (D::SemiActive { law: L::Lq { q_d, .. }, .. }, LqQd) => q_d,
                    (D::SemiActive { law: L::Lq { q_t, .. }, .. }, LqQt) => q_t,
                    (D::SemiActive { law: L::Lq { r, .. }, .. }, LqR) => r,
                    (D::SemiActive { mr: Some(m), .. }, f) if f.is_mr() => match (f, $($r)+ m.model) {
                        (MrVMax, _) => $($r)+ m.v_max,
                        (MrEta, MrModel::BoucWen(q)) => $($r)+ q.eta,
                        (MrEta, MrModel::Tanh(q)) => $($r)+ q.eta,
                        (MrC0a, MrModel::BoucWen(q)) => $($r)+ q.c0a,
                        (MrC0b, MrModel::BoucWen(q)) => $($r)+ q.c0b,
                        (MrK0, MrModel::BoucWen(q)) => $($r)+ q.k0,
                        (MrC1a, MrModel::BoucWen(q)) => $($r)+ q.c1a,
                        (MrC1b, MrModel::BoucWen(q)) => $($r)+ q.c1b,
                        (MrK1, MrModel::BoucWen(q)) => $($r)+ q.k1,
                        (MrAlphaA, MrModel::BoucWen(q)) => $($r)+ q.alpha_a,
                        (MrAlphaB, MrModel::BoucWen(q)) => $($r)+ q.alpha_b,
                        (MrGamma, MrModel::BoucWen(q)) => $($r)+ q.gamma,
                        (MrBeta, MrModel::BoucWen(q)) => $($r)+ q.beta,
                        (MrA, MrModel::BoucWen(q)) => $($r)+ q.a,
                        (MrN, MrModel::BoucWen(q)) => $($r)+ q.n,
                        (MrCva, MrModel::Tanh(q)) => $($r)+ q.c_va,
                        (MrCvb, MrModel::Tanh(q)) => $($r)+ q.c_vb,
                        (MrFya, MrModel::Tanh(q)) => $($r)+ q.f_ya,
                        (MrFyb, MrModel::Tanh(q)) => $($r)+ q.f_yb,
                        (MrBetaXdot, MrModel::Tanh(q)) => $($r)+ q.beta_xdot,
                        (MrDeltaX, MrModel::Tanh(q)) => $($r)+ q.delta_x,
                        _ => return None,
                    },
                    _ => return None,
                };
                Some(slot)
            }
            Owner::Settings => {
                let s = $($r)+ $p.settings;
                Some(match $self.field {
                    DtS => $($r)+ s.dt_s as $($r)+ dyn Slot,
                    ComfortBandHz => $($r)+ s.comfort_band_hz,
                    RoadholdingBandHz => $($r)+ s.roadholding_band_hz,
                    SweepFMinHz => $($r)+ s.sine_sweep.f_min_hz,
                    SweepFMaxHz => $($r)+ s.sine_sweep.f_max_hz,
                    SweepPoints => $($r)+ s.sine_sweep.points,
                    SweepAmplitude => $($r)+ s.sine_sweep.amplitude_m,
                    SweepPeriods => $($r)+ s.sine_sweep.periods,
                    SettleMinPeriods => $($r)+ s.sine_sweep.settle_min_periods,
                    SettleMinS => $($r)+ s.sine_sweep.settle_min_s,
                    SteadyTolerance => $($r)+ s.sine_sweep.steady_tolerance,
                    NoiseDuration => $($r)+ s.noise.duration_s,
                    NoiseSkip => $($r)+ s.noise.skip_s,
                    NoiseRms => $($r)+ s.noise.rms_m,
                    NoiseCornerHz => $($r)+ s.noise.corner_hz,
                    NoiseSeed => $($r)+ s.noise.seed,
                    WelchResolutionHz => $($r)+ s.noise.welch_resolution_hz,
                    NoiseFMaxHz => $($r)+ s.noise.f_max_hz,
                    BumpHeight => $($r)+ s.bump.height_m,
                    BumpStart => $($r)+ s.bump.start_s,
                    BumpLength => $($r)+ s.bump.length_s,
                    BumpDuration => $($r)+ s.bump.duration_s,
                    TradeoffCLow => $($r)+ s.tradeoff.c_low,
                    TradeoffCHigh => $($r)+ s.tradeoff.c_high,
                    TradeoffPoints => $($r)+ s.tradeoff.points,
                    LowLoadFraction => $($r)+ s.ride.low_load_fraction,
                    BoundFrontierPoints => $($r)+ (*s.optimal_bound.$opt()?).frontier_points,
                    BoundMaxIterations => $($r)+ (*s.optimal_bound.$opt()?).max_iterations,
                    BoundTolerance => $($r)+ (*s.optimal_bound.$opt()?).tolerance,
                    BoundCoarsening => $($r)+ (*s.optimal_bound.$opt()?).coarsening,
                    BoundFineIterations => $($r)+ (*s.optimal_bound.$opt()?).fine_iterations,
                    LoopFHz => $($r)+ s.loops.f_hz,
                    LoopAmplitude => $($r)+ s.loops.amplitude_m,
                    SpeedMS => $($r)+ s.speed_m_s,
                    _ => return None,
                })
            }
            Owner::IsoTest(i) => {
                let t = $($r)+ *$p.settings.iso_tests.$get(i)?;
                Some(match $self.field {
                    IsoDuration => $($r)+ t.duration_s as $($r)+ dyn Slot,
                    IsoSkip => $($r)+ t.skip_s,
                    ProfileStart => $($r)+ t.profile.$opt()?.start_m,
                    ProfileV => $($r)+ t.profile.$opt()?.v_m,
                    ProfileHighPass => $($r)+ t.profile.$opt()?.high_pass_m,
                    _ => return None,
                })
            }
            Owner::Road(at) => {
                let r = match at {
                    RoadAt::Noise => $($r)+ *$p.settings.noise.iso_road.$opt()?,
                    RoadAt::IsoTest(i) => $($r)+ $p.settings.iso_tests.$get(i)?.road,
                };
                Some(match ($self.field, $($r)+ r.class) {
                    (RoadSpeed, _) => $($r)+ r.speed_m_s as $($r)+ dyn Slot,
                    (RoadNMin, _) => $($r)+ r.n_min_cycles_per_m,
                    (RoadNMax, _) => $($r)+ r.n_max_cycles_per_m,
                    (RoadSeed, _) => $($r)+ r.seed,
                    (RoadGdN0, RoadClass::Custom { gd_n0_m3, .. }) => gd_n0_m3,
                    (RoadWaviness, RoadClass::Custom { waviness, .. }) => waviness,
                    _ => return None,
                })
            }
        }
    }};
}

impl FieldPath {
    /// The field's value in `p`, to read; `None` when the owner does not exist or does not
    /// have the field.
    fn slot<'a>(&self, p: &'a super::Project) -> Option<&'a dyn Slot> {
        field_places!(self, p, get, as_ref, &)
    }

    /// The field's value in `p`, to write ([`slot`](Self::slot) for writing).
    fn slot_mut<'a>(&self, p: &'a mut super::Project) -> Option<&'a mut dyn Slot> {
        field_places!(self, p, get_mut, as_mut, &mut)
    }

    /// Set the field in `p` (SI units; whole-number fields take the rounded value). False
    /// when the owner does not exist or does not have the field (a passive damper has no
    /// `c_min`, an unset optional stays unset).
    pub fn set(&self, p: &mut super::Project, v: f64) -> bool {
        match self.slot_mut(p) {
            Some(slot) => {
                slot.write(v);
                true
            }
            None => false,
        }
    }

    /// The value of the field in `p` (SI; a whole number as a float); `None` when the owner
    /// does not exist, does not have the field or the field is an unset option.
    pub fn get(&self, p: &super::Project) -> Option<f64> {
        self.slot(p)?.read()
    }

    /// The owner kind's paths of every field, for tables and tests.
    pub fn all_of(owner: Owner) -> impl Iterator<Item = FieldPath> {
        Field::ALL
            .into_iter()
            .filter(move |f| f.owner_kind() == kind_of(owner))
            .map(move |field| FieldPath { owner, field })
    }
}

#[derive(PartialEq)]
enum Kind {
    Vehicle,
    Variant,
    Settings,
    IsoTest,
    Road,
}

fn kind_of(o: Owner) -> Kind {
    match o {
        Owner::Vehicle(_) => Kind::Vehicle,
        Owner::Variant(_) | Owner::RearDamper(_) => Kind::Variant,
        Owner::Settings => Kind::Settings,
        Owner::IsoTest(_) => Kind::IsoTest,
        Owner::Road(_) => Kind::Road,
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.owner {
            Owner::Vehicle(i) => write!(f, "vehicles[{i}].{}", self.field.suffix()),
            Owner::Variant(i) => write!(f, "variants[{i}].{}", self.field.suffix()),
            Owner::RearDamper(i) => write!(f, "variants[{i}].rear_{}", self.field.suffix()),
            Owner::Settings => write!(f, "settings.{}", self.field.suffix()),
            Owner::IsoTest(i) => write!(f, "settings.iso_tests[{i}].{}", self.field.suffix()),
            Owner::Road(RoadAt::Noise) => {
                write!(f, "settings.noise.iso_road.{}", self.field.suffix())
            }
            Owner::Road(RoadAt::IsoTest(i)) => {
                write!(f, "settings.iso_tests[{i}].road.{}", self.field.suffix())
            }
        }
    }
}

/// An interval of allowed values; either end may be open, closed or absent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub lo_closed: bool,
    pub hi: f64,
    pub hi_closed: bool,
}

impl Range {
    pub const fn positive() -> Range {
        Range {
            lo: 0.0,
            lo_closed: false,
            hi: f64::INFINITY,
            hi_closed: false,
        }
    }
    pub const fn negative() -> Range {
        Range {
            lo: f64::NEG_INFINITY,
            lo_closed: false,
            hi: 0.0,
            hi_closed: false,
        }
    }
    pub const fn at_least(lo: f64) -> Range {
        Range {
            lo,
            lo_closed: true,
            hi: f64::INFINITY,
            hi_closed: false,
        }
    }
    pub const fn closed(lo: f64, hi: f64) -> Range {
        Range {
            lo,
            lo_closed: true,
            hi,
            hi_closed: true,
        }
    }
    pub const fn open_closed(lo: f64, hi: f64) -> Range {
        Range {
            lo,
            lo_closed: false,
            hi,
            hi_closed: true,
        }
    }
    pub const fn closed_open(lo: f64, hi: f64) -> Range {
        Range {
            lo,
            lo_closed: true,
            hi,
            hi_closed: false,
        }
    }

    /// False for NaN and infinities.
    pub fn contains(&self, x: f64) -> bool {
        if !x.is_finite() {
            return false;
        }
        let above = if self.lo_closed {
            x >= self.lo
        } else {
            x > self.lo
        };
        let below = if self.hi_closed {
            x <= self.hi
        } else {
            x < self.hi
        };
        above && below
    }

    /// The same interval in units `k` times the SI ones (for display).
    pub fn scaled(&self, k: f64) -> Range {
        Range {
            lo: self.lo * k,
            hi: self.hi * k,
            ..*self
        }
    }

    /// "> 0 kg", "in (0, 0.2] m", ">= 0 s".
    pub fn describe(&self, unit: &str) -> String {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match (self.lo.is_finite(), self.hi.is_finite()) {
            (true, false) => {
                let op = if self.lo_closed { ">=" } else { ">" };
                format!("{op} {}{unit}", num(self.lo))
            }
            (false, true) => {
                let op = if self.hi_closed { "<=" } else { "<" };
                format!("{op} {}{unit}", num(self.hi))
            }
            (true, true) => format!(
                "in {}{}, {}{}{unit}",
                if self.lo_closed { '[' } else { '(' },
                num(self.lo),
                num(self.hi),
                if self.hi_closed { ']' } else { ')' },
            ),
            (false, false) => "finite".into(),
        }
    }
}

/// A readable number for limits: at most 4 significant digits.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x:?}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let exp = x.abs().log10().floor() as i32;
    if (-4..7).contains(&exp) {
        let decimals = (3 - exp).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        // "1.000e6" -> "1e6"
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// What a field is, how it is shown and what it may hold.
#[derive(Clone, Copy, Debug)]
pub struct FieldSpec {
    pub label: &'static str,
    /// One sentence for the tooltip.
    pub meaning: &'static str,
    /// SI unit of the stored value (messages and files).
    pub unit: &'static str,
    /// Unit the editor shows, `shown = si * scale`.
    pub shown_unit: &'static str,
    pub scale: f64,
    /// Decimals the editor shows at most.
    pub decimals: usize,
    /// Allowed values (SI). Limits that depend on other fields come on top.
    pub range: Range,
    /// Said after the range in a message, e.g. " (compression is negative ...)".
    pub note: &'static str,
    /// A whole number.
    pub integer: bool,
}

const fn spec(
    label: &'static str,
    unit: &'static str,
    range: Range,
    meaning: &'static str,
) -> FieldSpec {
    FieldSpec {
        label,
        meaning,
        unit,
        shown_unit: unit,
        scale: 1.0,
        decimals: 3,
        range,
        note: "",
        integer: false,
    }
}

impl FieldSpec {
    const fn shown(mut self, unit: &'static str, scale: f64) -> Self {
        self.shown_unit = unit;
        self.scale = scale;
        self
    }
    const fn decimals(mut self, d: usize) -> Self {
        self.decimals = d;
        self
    }
    const fn note(mut self, n: &'static str) -> Self {
        self.note = n;
        self
    }
    const fn integer(mut self) -> Self {
        self.integer = true;
        self.decimals = 0;
        self
    }

    /// The allowed range in the editor's units, as the tooltip says it.
    pub fn shown_range(&self) -> String {
        self.range.scaled(self.scale).describe(self.shown_unit)
    }
}

impl Field {
    /// Whether the field is a parameter of an MR damper.
    pub fn is_mr(self) -> bool {
        self.group() == Group::Mr
    }

    /// Whether the field is optional in the file (`None` turns it off).
    pub fn optional(self) -> bool {
        use Field::*;
        matches!(
            self,
            EndStop | ActuatorHz | ControllerRateHz | CSky | FCrossHz | ProfileHighPass
        )
    }

    /// The fields of `group`, in table order.
    pub fn of_group(group: Group) -> impl Iterator<Item = Field> {
        Field::ALL.into_iter().filter(move |f| f.group() == group)
    }
}

/// Every numeric field of a project as a Markdown table (path, what it is, unit, allowed
/// range): the field reference of `assets/docs/project-format.md` is this text, so the
/// document cannot drift from the table the editors and the validation use.
pub fn markdown_table() -> String {
    let mut out = String::from("| field | what | unit | allowed |\n|---|---|---|---|\n");
    for f in Field::ALL {
        let prefix = match f.owner_kind() {
            Kind::Vehicle => "vehicles[i].",
            Kind::Variant => "variants[i].",
            Kind::Settings => "settings.",
            Kind::IsoTest => "settings.iso_tests[i].",
            Kind::Road => "settings.iso_tests[i].road.",
        };
        let s = f.spec();
        let unit = if s.unit.is_empty() { "—" } else { s.unit };
        let mut allowed = s.range.describe(s.unit);
        if s.integer {
            allowed.push_str(", whole");
        }
        out.push_str(&format!(
            "| `{prefix}{}` | {}: {} | {unit} | {allowed}{} |\n",
            f.suffix(),
            s.label,
            s.meaning.trim_end_matches('.'),
            s.note.replace('|', "\\|"),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_path_reads_back_from_its_text() {
        for f in Field::ALL {
            let fp = match f.owner_kind() {
                Kind::Vehicle => FieldPath::vehicle(3, f),
                Kind::Variant => FieldPath::variant(12, f),
                Kind::Settings => FieldPath::settings(f),
                Kind::IsoTest => FieldPath {
                    owner: Owner::IsoTest(2),
                    field: f,
                },
                Kind::Road => FieldPath {
                    owner: Owner::Road(RoadAt::IsoTest(1)),
                    field: f,
                },
            };
            assert_eq!(FieldPath::parse(&fp.to_string()), Some(fp), "{fp}");
            let noise = FieldPath {
                owner: Owner::Road(RoadAt::Noise),
                field: f,
            };
            if f.owner_kind() == Kind::Road {
                assert_eq!(FieldPath::parse(&noise.to_string()), Some(noise), "{noise}");
            }
            assert_eq!(FieldPath::parse(&fp.to_string()), Some(fp), "{fp}");
        }
        assert_eq!(FieldPath::parse("variants[2].name"), None);
        assert_eq!(FieldPath::parse("settings.reference"), None);
        assert_eq!(FieldPath::parse("vehicles[x].m_body_kg"), None);
    }
}

#[cfg(test)]
mod get_set_tests {
    use super::*;

    /// Every field the book study has reads back what was set.
    #[test]
    fn get_reads_back_what_set_wrote_for_every_field() {
        let mut p = crate::project::examples::book_study(crate::project::Preset::MotorcycleFront);
        let mut ok = 0;
        for f in Field::ALL {
            for owner in [Owner::Vehicle(0), Owner::Variant(4), Owner::Settings] {
                let path = FieldPath { owner, field: f };
                let Some(before) = path.get(&p) else {
                    continue;
                };
                let v = if f.spec().integer {
                    before + 2.0
                } else {
                    before * 1.25 + 0.5
                };
                assert!(path.set(&mut p, v), "{path}");
                assert_eq!(path.get(&p), Some(v), "{path}");
                assert!(path.set(&mut p, before), "{path}");
                ok += 1;
            }
        }
        assert!(ok > 30, "{ok} fields read and written");
    }
}
