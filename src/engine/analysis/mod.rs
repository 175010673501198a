//! The evaluation methodology: frequency responses (Algorithms 1 and 2), time tests,
//! performance indexes, the passive trade-off and the specification checks.

pub mod alg1;
pub mod bound;
pub mod checks;
pub mod half;
pub mod indexes;
pub mod linear;
pub mod modes;
pub(crate) mod sweep;
pub mod timetest;
pub mod weighting;
pub mod welch;

use crate::road::{BroadbandRoad, NoiseRoad};
pub use alg1::{alg1_half_point, alg1_point, sine_grid};
pub use checks::{Check, checks};
pub use indexes::{
    Indexes, TradeoffPoint, band_integral, frequency_energies, tradeoff_grid, tradeoff_point,
};
pub use timetest::{
    NoiseOutcome, PSD_SIGNALS, PitchFigures, Recording, ResponsePsd, SampleSink, TimeSeries,
    TimeSummary, TimeTest, bump_test, iso_test, noise_test,
};

use crate::project::{Estimator, Settings};

/// A recorded quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    Zr,
    Z,
    Zdd,
    Zt,
    Zdeft,
    Zdef,
    Force,
    C,
    Fn,
}

impl Signal {
    /// Every signal, in the column order of the time CSV files.
    pub const ALL: [Signal; 9] = [
        Signal::Zr,
        Signal::Z,
        Signal::Zdd,
        Signal::Zt,
        Signal::Zdeft,
        Signal::Zdef,
        Signal::Force,
        Signal::C,
        Signal::Fn,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn csv_name(self) -> &'static str {
        match self {
            Signal::Zr => "zr",
            Signal::Z => "z",
            Signal::Zdd => "zdd",
            Signal::Zt => "zt",
            Signal::Zdeft => "zdeft",
            Signal::Zdef => "zdef",
            Signal::Force => "force",
            Signal::C => "c",
            Signal::Fn => "fn",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Signal::Zr => "road height zr",
            Signal::Z => "chassis displacement z",
            Signal::Zdd => "chassis acceleration z̈",
            Signal::Zt => "wheel displacement zt",
            Signal::Zdeft => "tire deflection zdeft",
            Signal::Zdef => "suspension deflection zdef",
            Signal::Force => "damper force Fd",
            Signal::C => "damping coefficient c",
            Signal::Fn => "tire normal load Fn",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Signal::Zr | Signal::Z | Signal::Zt | Signal::Zdeft | Signal::Zdef => "m",
            Signal::Zdd => "m/s²",
            Signal::Force | Signal::Fn => "N",
            Signal::C => "N·s/m",
        }
    }
}

/// The outputs of the frequency responses, in the order of every `[f64; 4]` below.
pub const FR_OUTPUTS: [Signal; 4] = [Signal::Z, Signal::Zdd, Signal::Zdeft, Signal::Zdef];

/// Index of `Signal::Zdd` in `FR_OUTPUTS`.
pub const FR_ZDD: usize = 1;
/// Index of `Signal::Zdeft` in `FR_OUTPUTS`.
pub const FR_ZDEFT: usize = 2;
/// Index of `Signal::Z` in `FR_OUTPUTS`.
pub const FR_Z: usize = 0;

/// One frequency of Algorithm 1: variance gains `Gy/Gu` (squared magnitudes, not dB).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrPoint {
    pub f_hz: f64,
    /// `var(y)/var(zr)` over the recorded window.
    pub variance_gain: [f64; 4],
    /// `|Y|²/|U|²` at the excitation bin.
    pub first_harmonic: [f64; 4],
    /// Phase of the first-harmonic estimate `Y/U` at the excitation bin, rad in (−π, π].
    pub phase_rad: [f64; 4],
}

impl FrPoint {
    pub fn gain(&self, estimator: Estimator, output: usize) -> f64 {
        match estimator {
            Estimator::VarianceGain => self.variance_gain[output],
            Estimator::FirstHarmonic => self.first_harmonic[output],
        }
    }
}

/// A half car's further Algorithm 1 outputs at one frequency, to the front road: the corner
/// a run does not report and the pitch acceleration.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HalfFr {
    /// The other corner as a quarter car's outputs `[z, z̈, zdeft, zdef]`: the body over
    /// its axle, the comfort acceleration (the reported point's), its tire and its
    /// suspension deflection.
    pub other: FrPoint,
    /// The pitch acceleration `θ̈/zr`, (rad/s²)/m: variance gain, first-harmonic gain and
    /// phase (rad), as an [`FrPoint`]'s entries.
    pub pitch: [f64; 3],
    /// Which corner `other` is (`halfcar::FRONT` or `REAR`): the result says it, since a
    /// shown result may be of inputs that reported the other corner.
    #[serde(default)]
    pub corner: usize,
}

impl HalfFr {
    /// `θ̈/zr`'s gain with the estimator.
    pub fn pitch_gain(&self, estimator: Estimator) -> f64 {
        match estimator {
            Estimator::VarianceGain => self.pitch[0],
            Estimator::FirstHarmonic => self.pitch[1],
        }
    }
}

/// Algorithm 2: variance gains on the Welch bins.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Alg2Curve {
    pub f_hz: Vec<f64>,
    pub gain: [Vec<f64>; 4],
}

/// One line naming the conventions every normalised index depends on.
pub fn settings_summary(s: &Settings) -> String {
    format!(
        "estimator {:?}, integrand {:?}, comfort on {}, reference '{}'",
        s.estimator,
        s.integrand,
        comfort_integrand(s),
        s.reference
    )
}

/// What the comfort indexes integrate: `z̈`, or `Wk·z̈` when the settings weight them.
pub fn comfort_integrand(s: &Settings) -> &'static str {
    if s.ride.weighted_comfort_index {
        s.ride.weighting.weighted_zdd()
    } else {
        "z̈"
    }
}

/// The project's broad-band road (same seed, same road for every variant): the shaped
/// noise, or the ISO 8608 profile the random-road test names.
pub fn noise_road(settings: &Settings) -> Result<BroadbandRoad, String> {
    match &settings.noise.iso_road {
        None => Ok(BroadbandRoad::Shaped(NoiseRoad::generate(
            &settings.noise,
            settings.dt_s,
        ))),
        Some(road) => iso_road(road, settings.noise.duration_s, settings.dt_s),
    }
}

/// The road of ISO test `test`: its measured profile driven at its speed, or the ISO 8608
/// road generated over its duration, at step `dt`.
pub fn test_road(
    test: &crate::project::IsoTest,
    base: &crate::project::BaseDir,
    dt: f64,
) -> Result<BroadbandRoad, String> {
    match &test.profile {
        None => iso_road(&test.road, test.duration_s, dt),
        Some(spec) => {
            let p = crate::profile::load(spec, base)?;
            let steps = (test.duration_s / dt).round() as usize;
            crate::profile::drive(&p, spec, test.road.speed_m_s, steps, dt).map(|samples| {
                BroadbandRoad::Measured {
                    dt,
                    samples,
                    hash: p.hash,
                }
            })
        }
    }
}

/// An ISO 8608 road recorded over `duration_s` at step `dt`.
pub fn iso_road(
    road: &crate::project::IsoRoad,
    duration_s: f64,
    dt: f64,
) -> Result<BroadbandRoad, String> {
    crate::iso8608::generate(&crate::road::iso_spec(road), duration_s, dt).map(BroadbandRoad::Iso)
}
