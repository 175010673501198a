//! Limits of the validation that are not given by the methods reference itself; the field
//! table and the validation both read them.

/// The fastest mode must be sampled at least this many times per period.
pub(crate) const STEPS_PER_FAST_PERIOD: f64 = 50.0;
/// Largest `c·(1/m_wheel + 1/m_body)·dt` accepted for any damping coefficient: the
/// fastest real (overdamped) eigenvalue of the quarter car times the step. RK4 is stable
/// up to about 2.8; at 1 its one-step decay factor is within 2 % of the exact `e^-1`.
pub(crate) const MAX_DAMPING_RATE_TIMES_DT: f64 = 1.0;
/// The actuator lag must satisfy `2π·f_act·dt <= 0.25`.
pub(crate) const MAX_ACTUATOR_RATE_TIMES_DT: f64 = 0.25;
/// Largest total simulated time of Algorithm 1 for one variant, s.
pub(crate) const MAX_SWEEP_SIMULATED_S: f64 = 1e6;
/// Largest number of RK4 steps of Algorithm 1 for one variant.
pub(crate) const MAX_SWEEP_STEPS: f64 = 1e10;
/// Largest number of samples of one time test (noise or bump): 3600 s at 10 kHz.
pub(crate) const MAX_TIME_TEST_SAMPLES: f64 = 3.6e7;
/// A bump must last at least this many time steps to be resolved.
pub(crate) const MIN_BUMP_STEPS: f64 = 10.0;
pub const SWEEP_POINTS: (usize, usize) = (2, 2000);
pub(crate) const SWEEP_PERIODS: (u32, u32) = (1, 1000);
pub(crate) const SWEEP_MAX_SETTLE_PERIODS: u32 = 10_000;
pub(crate) const SWEEP_MAX_SETTLE_S: f64 = 600.0;
/// Range of `sine_sweep.steady_tolerance` and its default (methods.md §5: every variant of
/// every example project within 1e-4 dB of the fixed rule at 1e-6).
pub(crate) const SWEEP_STEADY_TOLERANCE: (f64, f64) = (0.0, 1e-3);
pub(crate) const SWEEP_DEFAULT_STEADY_TOLERANCE: f64 = 1e-6;
pub(crate) const SWEEP_MAX_AMPLITUDE_M: f64 = 0.2;
pub(crate) const NOISE_MAX_DURATION_S: f64 = 3600.0;
/// Largest cut-off wavelength of a measured profile's high-pass, m.
pub const MAX_HIGH_PASS_M: f64 = 10_000.0;
pub(crate) const NOISE_WELCH_RESOLUTION_HZ: (f64, f64) = (0.01, 10.0);
pub(crate) const NOISE_MAX_RMS_M: f64 = 0.5;
pub(crate) const NOISE_MAX_CORNER_HZ: f64 = 100.0;
pub(crate) const BUMP_MAX_ABS_HEIGHT_M: f64 = 0.5;
pub(crate) const BUMP_MAX_DURATION_S: f64 = 600.0;
pub(crate) const TRADEOFF_MAX_C: f64 = 1e6;
pub const TRADEOFF_POINTS: (usize, usize) = (2, 1000);
/// Physical ranges wide enough for any road vehicle corner (a bicycle to a mining truck),
/// narrow enough that no derived quantity (static load, modes, steps) can overflow.
pub(crate) const MASS_KG: (f64, f64) = (1e-3, 1e6);
pub(crate) const STIFFNESS_N_PER_M: (f64, f64) = (1.0, 1e10);
pub(crate) const MAX_STROKE_M: f64 = 10.0;
/// A half car's pitch inertia of one side, kg·m².
pub(crate) const PITCH_INERTIA_KG_M2: (f64, f64) = (1e-3, 1e7);
/// A half car's distance from the centre of gravity to an axle, m.
pub(crate) const AXLE_DISTANCE_M: (f64, f64) = (0.01, 20.0);
/// The driving speed on time-defined roads, m/s.
pub(crate) const SPEED_M_S: (f64, f64) = (0.1, 100.0);
pub(crate) const MAX_END_STOP_N_PER_M: f64 = 1e12;
pub(crate) const MAX_DAMPING_NS_PER_M: f64 = 1e7;
pub(crate) const DT_S: (f64, f64) = (1e-7, 0.1);
/// Largest weight of the LQ cost (each of `q_a`, `q_d`, `q_t`, `r`).
pub(crate) const MAX_LQ_WEIGHT: f64 = 1e12;
/// Smallest road amplitude (sine amplitude, road RMS, bump height): below a micrometre the
/// responses reach subnormal magnitudes (slow, and no longer meaningful).
pub(crate) const MIN_AMPLITUDE_M: f64 = 1e-6;
/// Longest Welch segment, samples (memory and FFT time grow with it).
pub(crate) const MAX_WELCH_SEGMENT: f64 = 1_048_576.0;
/// Names are labels: at most this many characters, no control characters.
pub(crate) const MAX_NAME_CHARS: usize = 64;
/// Longest description, characters.
pub(crate) const MAX_DESCRIPTION_CHARS: usize = 10_000;
pub(crate) const MAX_VEHICLES: usize = 100;
pub(crate) const MAX_VARIANTS: usize = 500;
/// Default work budget of a run, in weighted steps: about two and a half minutes on two
/// cores at the development machine's speed (`pipeline::budget::NS_PER_STEP`).
pub(crate) const DEFAULT_MAX_STEPS: f64 = 5e10;
/// Default budget of CSV output, MB.
pub(crate) const DEFAULT_MAX_OUTPUT_MB: f64 = 2000.0;
/// Largest budget a project may ask for.
pub const MAX_BUDGET_STEPS: f64 = 1e14;
pub const MAX_BUDGET_OUTPUT_MB: f64 = 1e7;
/// ISO 8608 roads: vehicle speed, m/s (walking pace to 360 km/h).
pub(crate) const ROAD_SPEED_M_S: (f64, f64) = (0.1, 100.0);
/// Lowest spatial frequency of a profile, cycles/m (10 km waves).
pub(crate) const ROAD_MIN_N_CYCLES_PER_M: f64 = 1e-4;
/// Highest spatial frequency of a profile, cycles/m (1 cm waves).
pub(crate) const ROAD_MAX_N_CYCLES_PER_M: f64 = 100.0;
/// Largest custom `Gd(n0)`, m³ (far above class H).
pub(crate) const ROAD_MAX_GD_N0_M3: f64 = 0.1;
pub(crate) const ROAD_WAVINESS: (f64, f64) = (0.5, 4.0);
/// Longest ISO 8608 record, samples: it is generated whole by one inverse FFT
/// (2²³ samples, 64 MiB; 838 s at dt = 0.1 ms).
pub(crate) const MAX_ISO_RECORD_SAMPLES: f64 = (1u64 << 23) as f64;
/// Shortest ISO 8608 record, samples.
pub(crate) const MIN_ISO_RECORD_SAMPLES: f64 = 16.0;
/// Most samples of the ISO 8608 records of one project together (they are kept while the
/// run lasts): 2²⁵, 256 MiB.
pub(crate) const MAX_ISO_TOTAL_SAMPLES: f64 = 33_554_432.0;
/// Most ISO 8608 tests in a project.
pub(crate) const MAX_ISO_TESTS: usize = 50;
/// The optimal bound: frontier weights, iterations per weight, stopping tolerance.
pub(crate) const BOUND_FRONTIER_POINTS: (usize, usize) = (0, 101);
pub(crate) const BOUND_MAX_ITERATIONS: (usize, usize) = (1, 10_000);
pub(crate) const BOUND_TOLERANCE: (f64, f64) = (1e-12, 0.1);
/// Range of `optimal_bound.coarsening` (0: automatic, from the wheel hop).
pub(crate) const BOUND_COARSENING: (usize, usize) = (0, 64);
/// Range of `optimal_bound.fine_iterations`.
pub(crate) const BOUND_FINE_ITERATIONS: (usize, usize) = (0, 10_000);
/// Longest record the optimal bound optimises over, steps: one optimisation keeps about 11
/// numbers per step (the trajectory, the sequence, its gradient, the line search's trial
/// and the best point), 92 MB here (105 s at dt = 0.1 ms); the window runs at most
/// `MAX_CONCURRENT_BOUNDS` at once.
pub(crate) const MAX_BOUND_STEPS: f64 = 1_048_576.0;
/// Most optimisations of the bound the window runs at once (memory, above).
pub const MAX_CONCURRENT_BOUNDS: usize = 4;
/// Seconds left out of the optimal bound's cost at each end of a broad-band record: the
/// start is the transient from rest, and near the end the clairvoyant sequence would exploit
/// that nothing after the record counts.
pub(crate) const BOUND_END_MARGIN_S: f64 = 2.0;
/// Shortest window the bound's cost may cover, s.
pub(crate) const MIN_BOUND_WINDOW_S: f64 = 1.0;
/// MR dampers (methods.md §12). The Bouc-Wen states are sub-stepped at most this long, s: the
/// `z` equation is stiff, and the loop test's figures at 2e-5 s and 1e-5 s agree to four
/// digits (RK4 at 1e-4 s is 23 % off in energy).
pub(crate) const MR_BOUC_WEN_MAX_SUBSTEP_S: f64 = 2e-5;
/// A sub-step times the damper's fastest state-independent decay rate (its damping against
/// the quarter car's masses, the voltage lag `η`, the Bouc-Wen internal rates): RK4's
/// one-step factor is then within 1e-5 of the exact `e^{-λh}`.
pub(crate) const MR_RATE_TIMES_SUBSTEP: f64 = 0.25;
/// A sub-step times the angular frequency of the damper's stiffness against the masses: 50
/// sub-steps per period, as the vehicle's fastest mode gets steps.
pub(crate) const MR_OMEGA_TIMES_SUBSTEP: f64 = std::f64::consts::TAU / 50.0;
/// The relative displacement `|ẋ − ẏ|·h` of one Bouc-Wen sub-step, as a fraction of the
/// yield displacement `z_sat/(n·A)` (the stiffness of the `z` equation grows with the
/// relative velocity): 0.5 is what 2e-5 s gives at the loop test's peak velocity.
pub(crate) const MR_YIELD_FRACTION_PER_SUBSTEP: f64 = 0.5;
/// Most sub-steps of an MR damper per integration step.
pub(crate) const MAX_MR_SUBSTEPS: u32 = 256;
/// The sub-stepping resolves the Bouc-Wen yield up to this relative velocity within
/// [`MAX_MR_SUBSTEPS`] sub-steps; the validation refuses a time step for which it does not.
pub(crate) const MR_DESIGN_VELOCITY_M_S: f64 = 5.0;
/// The damper loop test's frequency, Hz, and amplitude, m.
pub(crate) const LOOP_F_HZ: (f64, f64) = (0.1, 20.0);
pub(crate) const LOOP_AMPLITUDE_M: (f64, f64) = (1e-4, 0.1);
/// Largest MR command voltage `v_max`, V.
pub(crate) const MR_MAX_VOLTAGE_V: f64 = 10.0;
/// Ranges of the MR parameters: wide, but bounded so that no rate overflows.
pub(crate) const MAX_MR_ALPHA_N_PER_M: f64 = 1e10;
pub(crate) const MAX_MR_HYSTERESIS: f64 = 1e13;
pub(crate) const MAX_MR_A: f64 = 1e6;
pub(crate) const MR_EXPONENT: (f64, f64) = (1.0, 4.0);
pub(crate) const MAX_MR_ETA_PER_S: f64 = 1e5;
pub(crate) const MAX_MR_YIELD_FORCE_N: f64 = 1e7;
pub(crate) const MAX_MR_TANH_GAIN: f64 = 1e5;
/// Largest spacing between two samples of a measured profile, m: coarser data cannot
/// carry the wheel's input.
pub const MAX_PROFILE_SPACING_M: f64 = 1.0;
/// Smallest spacing between two samples of a measured profile, m.
pub const MIN_PROFILE_SPACING_M: f64 = 1e-6;
