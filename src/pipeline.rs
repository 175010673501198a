//! The run pipeline, shared by the command line and the window.
//!
//! A run is planned as small jobs (one Algorithm 1 frequency of one variant, one time test,
//! one passive damping of the trade-off sweep). Each job is a pure function of its inputs,
//! carries the cache key of the result it contributes to and its work estimate in
//! integration steps. Job outputs are collected in a [`ResultStore`]; [`assemble`] turns
//! the store into everything derived — indexes against the reference, checks, the trade-off
//! curve with its landmarks — and `output` renders that as CSV. The command line runs the
//! jobs of a plan on rayon and assembles once; the window schedules the same jobs on its
//! worker pool and assembles whenever outputs arrive. Neither computes an index, a ratio or
//! a landmark of its own.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

mod bound;
mod study;

pub use bound::{
    BoundSet, PlanePoint, PlaneSet, TimePlane, bound_key, bound_variant, plane_key,
    resolve as resolve_bound,
};
pub use study::{StudyPointResult, StudyResults};

use crate::analysis::bound::{BoundPoint, BoundRoad, Sums, Window};
use crate::analysis::indexes::ratio;
use crate::analysis::linear::LinearAnalytics;
use crate::analysis::{
    self, BroadbandRoad, Check, FrPoint, Indexes, NoiseOutcome, Recording, SimError, TimeTest,
    TradeoffPoint,
};
use crate::model::Plant;
use crate::project::{Damper, Project, Settings, Variant, Vehicle};
use crate::sim::Model;

/// The analyses a run can include.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Analysis {
    /// Algorithm 1: sine sweep.
    Alg1,
    /// Algorithm 2: Welch on the random road.
    Alg2,
    /// Bump time test.
    Bump,
    /// Random-road time test (and the time indexes).
    Noise,
    /// Passive trade-off sweep.
    Tradeoff,
    /// The ISO 8608 road tests.
    Iso,
    /// The clairvoyant optimal bound and the time-index plane (when the project asks for
    /// it: `settings.optimal_bound`).
    Bound,
    /// The parameter studies (`Project::studies`).
    Study,
}

impl Analysis {
    pub const ALL: [Analysis; 8] = [
        Analysis::Alg1,
        Analysis::Alg2,
        Analysis::Bump,
        Analysis::Noise,
        Analysis::Tradeoff,
        Analysis::Iso,
        Analysis::Bound,
        Analysis::Study,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Analysis::Alg1 => "alg1",
            Analysis::Alg2 => "alg2",
            Analysis::Bump => "bump",
            Analysis::Noise => "noise",
            Analysis::Tradeoff => "tradeoff",
            Analysis::Iso => "iso",
            Analysis::Bound => "bound",
            Analysis::Study => "study",
        }
    }

    pub fn from_id(id: &str) -> Option<Analysis> {
        Analysis::ALL.into_iter().find(|a| a.id() == id)
    }

    pub fn label(self) -> &'static str {
        match self {
            Analysis::Alg1 => "Algorithm 1 (sine sweep)",
            Analysis::Alg2 => "Algorithm 2 (white noise, Welch)",
            Analysis::Bump => "bump test",
            Analysis::Noise => "random-road test",
            Analysis::Tradeoff => "passive trade-off sweep",
            Analysis::Iso => "ISO 8608 road tests",
            Analysis::Bound => "optimal bound and time-index plane",
            Analysis::Study => "parameter studies",
        }
    }
}

/// The kinds of stored result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ResultKind {
    /// One variant's Algorithm 1 curve.
    Alg1,
    /// One variant's random-road test (with Algorithm 2 and the time-index energies).
    Noise,
    /// One variant's bump test.
    Bump,
    /// The passive sweep of one vehicle.
    Tradeoff,
    /// One variant's ISO 8608 test `settings.iso_tests[i]`.
    Iso(usize),
    /// The time-index plane of the optimal bound's road: passive sweep and every variant.
    Plane,
    /// The optimal bound, one point per weight.
    Bound,
}

/// The per-variant results, in the order the window shows their status.
pub const PER_VARIANT: [ResultKind; 3] = [ResultKind::Alg1, ResultKind::Noise, ResultKind::Bump];

/// Every per-variant result kind of `project`: [`PER_VARIANT`], then one per ISO test.
pub fn variant_kinds(project: &Project) -> impl Iterator<Item = ResultKind> + '_ {
    PER_VARIANT
        .into_iter()
        .chain((0..project.settings.iso_tests.len()).map(ResultKind::Iso))
}

/// The key of one stored result: its kind and the hash of exactly its inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ResultKey {
    pub kind: ResultKind,
    pub hash: u64,
}

/// A stable 64-bit FNV-1a hash (the same on every run and build, unlike `DefaultHasher`
/// across Rust versions).
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn anonymous(v: &Vehicle) -> Vehicle {
    let mut v = v.clone();
    v.name.clear();
    v.description.clear();
    v
}

/// Key of the result of `kind` for variant `variant_index`: its vehicle (name excluded),
/// damper and the settings the analysis reads. Renaming a variant or changing another
/// variant leaves it unchanged. `None` when the variant or its vehicle does not exist.
pub fn variant_key(project: &Project, variant_index: usize, kind: ResultKind) -> Option<ResultKey> {
    let variant = project.variants.get(variant_index)?;
    let vehicle = project.vehicle(&variant.vehicle)?;
    match kind {
        ResultKind::Tradeoff => tradeoff_key(project),
        ResultKind::Plane => plane_key(project),
        ResultKind::Bound => bound_key(project),
        _ => key_of(&project.settings, variant, vehicle, kind),
    }
}

/// Key of the per-variant result of `kind` for `variant` on `vehicle` (which need not be
/// in a project: a study point's are not). `None` for a kind that is not per variant.
pub fn key_of(
    s: &Settings,
    variant: &Variant,
    vehicle: &Vehicle,
    kind: ResultKind,
) -> Option<ResultKey> {
    let vehicle = anonymous(vehicle);
    // The time tests' summaries read the comfort weighting and the low-load threshold.
    let ride = (s.ride.weighting, s.ride.low_load_fraction);
    let settings_part = match kind {
        ResultKind::Alg1 => serde_json::to_string(&(s.dt_s, &s.sine_sweep)),
        ResultKind::Noise => serde_json::to_string(&(s.dt_s, noise_inputs(s), ride)),
        ResultKind::Bump => serde_json::to_string(&(s.dt_s, &s.bump, ride)),
        ResultKind::Tradeoff | ResultKind::Plane | ResultKind::Bound => return None,
        ResultKind::Iso(j) => {
            // The test's name is a label: renaming it keeps the result.
            let t = s.iso_tests.get(j)?;
            let welch = (s.noise.welch_resolution_hz, s.noise.f_max_hz);
            serde_json::to_string(&(s.dt_s, &t.road, t.duration_s, t.skip_s, welch, ride))
        }
    };
    // An ISO test's result is keyed by what it is, not by its place in the list: adding,
    // removing or moving tests keeps the others' results.
    let tag = match kind {
        ResultKind::Iso(_) => "Iso".to_string(),
        k => format!("{k:?}"),
    };
    let text = format!(
        "{tag}|{}|{}|{}",
        serde_json::to_string(&vehicle).unwrap_or_default(),
        serde_json::to_string(&variant.damper).unwrap_or_default(),
        settings_part.unwrap_or_default()
    );
    Some(ResultKey {
        kind,
        hash: fnv1a(text.as_bytes()),
    })
}

/// What the random-road test reads of `settings.noise`: with an ISO 8608 road, not the
/// shaped noise's level, corner and seed.
fn noise_inputs(s: &Settings) -> serde_json::Value {
    let n = &s.noise;
    let text = match &n.iso_road {
        None => serde_json::to_value(n),
        Some(road) => serde_json::to_value((
            n.duration_s,
            n.skip_s,
            n.welch_resolution_hz,
            n.f_max_hz,
            road,
        )),
    };
    text.unwrap_or_default()
}

/// The variant whose vehicle the trade-off sweep runs on: the reference (or the first
/// variant when the reference does not exist).
fn tradeoff_variant(project: &Project) -> Option<usize> {
    reference_index(project).or((!project.variants.is_empty()).then_some(0))
}

/// Key of the passive sweep: the swept vehicle (name excluded), the time step, the sine
/// grid and the sweep. The sweep stores Algorithm 1 points, not energies, so estimator,
/// integrand, bands and the reference damper (which only normalise it) leave it unchanged.
pub fn tradeoff_key(project: &Project) -> Option<ResultKey> {
    let s = &project.settings;
    let v = project.variants.get(tradeoff_variant(project)?)?;
    let vehicle = anonymous(project.vehicle(&v.vehicle)?);
    let text = format!(
        "Tradeoff|{}|{}",
        serde_json::to_string(&vehicle).unwrap_or_default(),
        serde_json::to_string(&(s.dt_s, &s.sine_sweep, &s.tradeoff)).unwrap_or_default()
    );
    Some(ResultKey {
        kind: ResultKind::Tradeoff,
        hash: fnv1a(text.as_bytes()),
    })
}

/// Index of the reference variant, if the reference names one.
pub fn reference_index(project: &Project) -> Option<usize> {
    project
        .variants
        .iter()
        .position(|v| v.name == project.settings.reference)
}

// ---------------------------------------------------------------------------------------
// Work estimate and budget

/// What a run would do, from the project alone: integration steps per analysis and the
/// bytes of the CSV files the command line writes. Computed before anything runs, so a
/// project above its budget is refused with the figures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WorkEstimate {
    pub alg1_steps: f64,
    pub tradeoff_steps: f64,
    /// Random-road test (also Algorithm 2), with the road's two generation passes.
    pub noise_steps: f64,
    pub bump_steps: f64,
    /// The ISO 8608 road tests.
    pub iso_steps: f64,
    /// The optimal bound at its iteration limit, and its time-index plane.
    pub bound_steps: f64,
    /// The parameter studies' points.
    pub study_steps: f64,
    /// An upper estimate of the CSV output, bytes.
    pub output_bytes: f64,
}

impl WorkEstimate {
    pub fn steps(&self) -> f64 {
        self.alg1_steps
            + self.tradeoff_steps
            + self.noise_steps
            + self.bump_steps
            + self.iso_steps
            + self.bound_steps
            + self.study_steps
    }

    /// "2.3e8 integration steps (Algorithm 1 2.0e8, …), about 120 MB of CSV".
    pub fn describe(&self) -> String {
        format!(
            "{:.2e} integration steps (Algorithm 1 {:.2e}, trade-off {:.2e}, random road \
             {:.2e}, bump {:.2e}, ISO roads {:.2e}, optimal bound {:.2e}, studies {:.2e}), at \
             most {:.0} MB of CSV output",
            self.steps(),
            self.alg1_steps,
            self.tradeoff_steps,
            self.noise_steps,
            self.bump_steps,
            self.iso_steps,
            self.bound_steps,
            self.study_steps,
            self.output_bytes / 1e6
        )
    }
}

/// Characters a CSV number takes at most (`-1.2345678901234567e-300` and a separator).
const CSV_NUMBER_BYTES: f64 = 25.0;

/// The work of running `analyses` on every variant of `project` (variants whose model cannot
/// be built count nothing; the validation reports them).
pub fn estimate(project: &Project, analyses: &[Analysis]) -> WorkEstimate {
    estimate_request(project, &Request::all(project, analyses))
}

/// The work of `request` from scratch (results already stored are not subtracted).
pub fn estimate_request(project: &Project, request: &Request) -> WorkEstimate {
    let analyses = &request.analyses;
    let s = &project.settings;
    let want = |a: Analysis| analyses.contains(&a);
    let grid = analysis::sine_grid(&s.sine_sweep);
    let mut e = WorkEstimate::default();
    let row = |name: &str, numbers: f64| name.len() as f64 + 1.0 + numbers * CSV_NUMBER_BYTES;
    let dt = s.dt_s;
    let time_steps = |duration: f64| (duration / dt).round().max(0.0);
    let out_rows = |duration: f64| {
        (time_steps(duration) / analysis::timetest::decimation(dt) as f64).floor() + 1.0
    };
    let welch_len = (1.0 / (s.noise.welch_resolution_hz * dt)).round().max(8.0);
    let welch_bins = (s.noise.f_max_hz * welch_len * dt).floor();
    let alg1_steps = |m: &Model| -> f64 {
        grid.iter()
            .map(|&f| analysis::alg1::cost_steps(m, s, f) as f64)
            .sum()
    };
    for v in request
        .variants
        .iter()
        .filter_map(|&i| project.variants.get(i))
    {
        let Ok(m) = Model::new(project, v) else {
            continue;
        };
        if want(Analysis::Alg1) {
            e.alg1_steps += alg1_steps(&m);
            e.output_bytes += grid.len() as f64 * row(&v.name, 9.0);
        }
        // An MR damper's steps count their sub-steps.
        let per_step = m.work_per_step(dt);
        if want(Analysis::Noise) || want(Analysis::Alg2) {
            e.noise_steps += time_steps(s.noise.duration_s) * per_step;
        }
        if want(Analysis::Alg2) {
            e.output_bytes += welch_bins * row(&v.name, 5.0);
        }
        if want(Analysis::Noise) {
            e.output_bytes += out_rows(s.noise.duration_s) * row(&v.name, 10.0);
            e.output_bytes += welch_bins * row(&v.name, 6.0); // psd.csv
        }
        if want(Analysis::Iso) {
            for t in &s.iso_tests {
                e.iso_steps += time_steps(t.duration_s) * per_step;
                e.output_bytes += out_rows(t.duration_s) * row(&v.name, 10.0);
                e.output_bytes += welch_bins * row(&v.name, 6.0) + row(&v.name, 20.0);
            }
        }
        if want(Analysis::Bump) {
            e.bump_steps += time_steps(s.bump.duration_s) * per_step;
            e.output_bytes += out_rows(s.bump.duration_s) * row(&v.name, 10.0);
        }
        e.output_bytes += row(&v.name, 40.0); // variants, indexes, summary rows
    }
    if e.noise_steps > 0.0 && s.noise.iso_road.is_none() {
        // The shaped road is generated once to find its scale.
        e.noise_steps += time_steps(s.noise.duration_s);
    }
    // The sweep is normalised by the reference's Algorithm 1, run for it when Algorithm 1
    // itself is not.
    if request.tradeoff
        && !want(Analysis::Alg1)
        && let Some(v) = reference_index(project).and_then(|i| project.variants.get(i))
        && let Ok(m) = Model::new(project, v)
    {
        e.tradeoff_steps += alg1_steps(&m);
    }
    if request.tradeoff
        && let Some(v) = tradeoff_variant(project).and_then(|i| project.variants.get(i))
        && let Some(vehicle) = project.vehicle(&v.vehicle)
    {
        let m = Model::passive("trade-off", Plant::new(vehicle), s.tradeoff.c_low);
        e.tradeoff_steps += s.tradeoff.points as f64 * alg1_steps(&m);
        e.output_bytes += s.tradeoff.points as f64 * row("", 3.0);
    }
    if want(Analysis::Bound) && s.optimal_bound.is_some() {
        e.bound_steps += bound::estimate_bound(project);
        let rows = (s.tradeoff.points + project.variants.len() + 202) as f64;
        e.output_bytes += rows * row("", 10.0);
    }
    if want(Analysis::Study) && !project.studies.is_empty() {
        e.study_steps += study::estimate_studies(project);
        let points: usize = project.studies.iter().map(|st| st.len()).sum();
        e.output_bytes += points as f64 * row(&"x".repeat(MAX_STUDY_ROW_NAME), 10.0);
    }
    e
}

/// Characters of the names in a `study.csv` row, for the output estimate.
const MAX_STUDY_ROW_NAME: usize = 200;

/// The budget that applies to `project`: its own `settings.budget`, else the default.
pub fn budget_of(project: &Project) -> crate::project::WorkBudget {
    project.settings.budget.unwrap_or_default()
}

/// `Err` naming the estimate and the limit when `e` exceeds `budget` (the output only when
/// `with_output`: the window writes no CSV unless asked).
pub fn check_budget(
    e: &WorkEstimate,
    budget: &crate::project::WorkBudget,
    with_output: bool,
) -> Result<(), String> {
    if e.steps() > budget.max_steps {
        return Err(format!(
            "the run would take {:.2e} integration steps ({}), above the budget of {:.2e}; \
             shorten the tests, coarsen the grid or dt_s, or raise the budget knowingly \
             (settings.budget.max_steps, or --max-steps on the command line)",
            e.steps(),
            e.describe(),
            budget.max_steps
        ));
    }
    if with_output && e.output_bytes > budget.max_output_mb * 1e6 {
        return Err(format!(
            "the run would write up to {:.0} MB of CSV ({}), above the budget of {:.0} MB; \
             shorten the time tests, run fewer analyses (--only) or raise the budget \
             knowingly (settings.budget.max_output_mb, or --max-output-mb)",
            e.output_bytes / 1e6,
            e.describe(),
            budget.max_output_mb
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Jobs

/// What one job computes.
#[derive(Clone, Debug)]
pub enum Work {
    /// One frequency of Algorithm 1 (slot `slot` of the variant's grid).
    Alg1Point {
        model: Arc<Model>,
        f_hz: f64,
        slot: usize,
    },
    /// The random-road test of a variant.
    Noise { model: Arc<Model> },
    /// The bump test of a variant.
    Bump { model: Arc<Model> },
    /// ISO 8608 test `test` of a variant.
    Iso { model: Arc<Model>, test: usize },
    /// One passive damping of the trade-off sweep: Algorithm 1 over the grid.
    TradeoffPoint {
        vehicle: Arc<Vehicle>,
        c: f64,
        slot: usize,
    },
    /// A point of the time-index plane: a passive damping or a variant on the bound's road
    /// and window.
    PlanePoint {
        model: Arc<Model>,
        road: RoadOf,
        window: Window,
        /// The passive damping's slot, or `passive dampings + variant index`.
        slot: usize,
        /// A variant's [`bound::variant_hash`].
        variant: Option<u64>,
    },
    /// The optimal bound of one weight; `progress` counts its integration steps so far.
    BoundPoint {
        setup: Arc<analysis::bound::Setup>,
        road: RoadOf,
        weight: f64,
        slot: usize,
        progress: Arc<std::sync::atomic::AtomicU64>,
    },
}

/// One unit of work: a pure function of its inputs.
#[derive(Clone, Debug)]
pub struct Job {
    /// The result this job contributes to.
    pub key: ResultKey,
    /// The variant the result belongs to (none for the trade-off sweep).
    pub variant: Option<Arc<str>>,
    /// The analysis the job was planned for (progress lines and timings).
    pub group: Analysis,
    /// Work estimate in integration steps.
    pub cost_steps: f64,
    pub work: Work,
    pub settings: Arc<Settings>,
}

/// What a job produced (serialisable: a shard of a run stores its outputs, see `shard`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Output {
    Alg1Point {
        slot: usize,
        point: FrPoint,
    },
    Noise(Arc<NoiseOutcome>),
    Bump(Arc<TimeTest>),
    TradeoffPoint {
        slot: usize,
        points: Arc<[FrPoint]>,
    },
    /// An ISO test's outcome, with the test's name.
    Iso {
        test: Arc<str>,
        outcome: Arc<NoiseOutcome>,
    },
    PlanePoint {
        slot: usize,
        variant: Option<u64>,
        sums: Sums,
    },
    BoundPoint {
        slot: usize,
        point: Arc<BoundPoint>,
    },
}

/// A job's output with the job's identity.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct JobOutput {
    pub key: ResultKey,
    pub variant: Option<Arc<str>>,
    pub output: Output,
}

/// A generated road, or why it could not be generated.
type RoadCell = Arc<std::sync::OnceLock<Result<Arc<BroadbandRoad>, String>>>;

/// Roads shared by the jobs of a run (every variant drives the same road): the
/// random-road test's and one per ISO 8608 test, and the optimal bound's road as its
/// stepping loop reads it.
#[derive(Default)]
pub struct Roads {
    broadband: Mutex<HashMap<u64, RoadCell>>,
    bound: Mutex<HashMap<u64, BoundRoadCell>>,
}

/// A bound's road, or why it could not be made.
type BoundRoadCell = Arc<std::sync::OnceLock<Result<Arc<BoundRoad>, String>>>;

/// Where a road comes from: the random-road test, ISO test `i` or the bump test.
#[derive(Clone, Copy, Debug)]
pub enum RoadOf {
    Noise,
    Iso(usize),
    Bump,
}

fn road_key(settings: &Settings, of: RoadOf) -> u64 {
    let text = match of {
        RoadOf::Noise => match &settings.noise.iso_road {
            None => serde_json::to_string(&(settings.dt_s, &settings.noise)),
            Some(road) => serde_json::to_string(&(settings.dt_s, settings.noise.duration_s, road)),
        },
        RoadOf::Iso(i) => serde_json::to_string(&(
            settings.dt_s,
            settings.iso_tests.get(i).map(|t| (&t.road, t.duration_s)),
        )),
        RoadOf::Bump => serde_json::to_string(&("bump", settings.dt_s, &settings.bump)),
    };
    fnv1a(text.unwrap_or_default().as_bytes())
}

/// The cell of `key` in `map`, made on first use. The lock is held only to find the cell;
/// its value is made outside it, once, by the first job that needs it (jobs of other
/// settings do not wait). A poisoned lock only means another job panicked; the map is
/// still a valid cache.
fn cell_of<T: Default + Clone>(map: &Mutex<HashMap<u64, T>>, key: u64) -> T {
    map.lock()
        .unwrap_or_else(|e| e.into_inner())
        .entry(key)
        .or_default()
        .clone()
}

impl Roads {
    fn get(&self, settings: &Settings, of: RoadOf) -> Result<Arc<BroadbandRoad>, String> {
        cell_of(&self.broadband, road_key(settings, of))
            .get_or_init(|| {
                let road = match of {
                    RoadOf::Noise => analysis::noise_road(settings),
                    RoadOf::Iso(i) => match settings.iso_tests.get(i) {
                        Some(t) => analysis::iso_road(&t.road, t.duration_s, settings.dt_s),
                        None => Err(format!("ISO test {i} is not in the project")),
                    },
                    RoadOf::Bump => Err("the bump is not a broad-band road".into()),
                };
                road.map(Arc::new)
            })
            .clone()
    }

    /// The road of `of` as the optimal bound's stepping loop reads it.
    fn bound_road(&self, settings: &Settings, of: RoadOf) -> Result<Arc<BoundRoad>, String> {
        cell_of(&self.bound, road_key(settings, of))
            .get_or_init(|| match of {
                RoadOf::Bump => Ok(Arc::new(BoundRoad::bump(&settings.bump, settings.dt_s))),
                _ => self
                    .get(settings, of)
                    .map(|r| Arc::new(BoundRoad::broadband(&r))),
            })
            .clone()
    }

    /// Keep only the roads of `settings`.
    pub fn keep_only(&self, settings: &Settings) {
        let keys: HashSet<u64> = [RoadOf::Noise, RoadOf::Bump]
            .into_iter()
            .chain((0..settings.iso_tests.len()).map(RoadOf::Iso))
            .map(|of| road_key(settings, of))
            .collect();
        self.broadband
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|k, _| keys.contains(k));
        self.bound
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|k, _| keys.contains(k));
    }
}

impl Job {
    /// "Algorithm 1 · skyhook", for progress read-outs.
    pub fn label(&self) -> String {
        let who = self.variant.as_deref().unwrap_or("passive sweep");
        match &self.work {
            Work::Alg1Point { .. } => format!("Algorithm 1 · {who}"),
            Work::Noise { .. } => format!("Random road · {who}"),
            Work::Bump { .. } => format!("Bump · {who}"),
            Work::TradeoffPoint { c, .. } => format!("Trade-off · c = {c:.0} N·s/m"),
            Work::Iso { test, .. } => format!("ISO {} · {who}", self.iso_name(*test)),
            Work::PlanePoint { model, .. } => format!("Time-index plane · {}", model.name),
            Work::BoundPoint { weight, .. } => format!("Optimal bound · w = {weight:.2}"),
        }
    }

    fn iso_name(&self, test: usize) -> &str {
        self.settings
            .iso_tests
            .get(test)
            .map_or("test", |t| t.name.as_str())
    }

    /// What failed, for error messages.
    fn what(&self) -> String {
        let who = self.variant.as_deref().unwrap_or("passive sweep");
        match &self.work {
            Work::Alg1Point { f_hz, .. } => format!("{who}: Algorithm 1 at {f_hz:.3} Hz"),
            Work::Noise { .. } => format!("{who}: random road"),
            Work::Bump { .. } => format!("{who}: bump"),
            Work::TradeoffPoint { c, .. } => format!("trade-off at c = {c:.0} N·s/m"),
            Work::Iso { test, .. } => format!("{who}: ISO test '{}'", self.iso_name(*test)),
            Work::PlanePoint { model, .. } => {
                format!("{}: on the optimal bound's road", model.name)
            }
            Work::BoundPoint { weight, .. } => format!("optimal bound, weight {weight}"),
        }
    }

    /// Run the job, keeping time series in memory (thinned for long records). Errors name
    /// the variant and the analysis.
    pub fn run(&self, roads: &Roads, cancel: &AtomicBool) -> Result<JobOutput, JobError> {
        // A study point needs its energies only: its time series are not kept (thousands
        // of points would hold gigabytes).
        let rec = Recording {
            keep: self.group != Analysis::Study,
            sink: None,
        };
        self.run_recording(roads, rec, cancel)
    }

    /// Run the job; a time test's samples go where `rec` says.
    pub fn run_recording(
        &self,
        roads: &Roads,
        rec: Recording,
        cancel: &AtomicBool,
    ) -> Result<JobOutput, JobError> {
        let s = &self.settings;
        let output = match &self.work {
            Work::Alg1Point { model, f_hz, slot } => analysis::alg1_point(model, s, *f_hz, cancel)
                .map(|point| Output::Alg1Point { slot: *slot, point }),
            Work::Noise { model } => roads
                .get(s, RoadOf::Noise)
                .map_err(SimError::Output)
                .and_then(|road| analysis::noise_test(model, &road, s, rec, cancel))
                .map(|o| Output::Noise(Arc::new(o))),
            Work::Iso { model, test } => roads
                .get(s, RoadOf::Iso(*test))
                .map_err(SimError::Output)
                .and_then(|road| analysis::iso_test(model, &road, s, *test, rec, cancel))
                .map(|o| Output::Iso {
                    test: self.iso_name(*test).into(),
                    outcome: Arc::new(o),
                }),
            Work::Bump { model } => {
                analysis::bump_test(model, s, rec, cancel).map(|t| Output::Bump(Arc::new(t)))
            }
            Work::TradeoffPoint { vehicle, c, slot } => {
                let model = Model::passive(&format!("passive c = {c:.0}"), Plant::new(vehicle), *c);
                analysis::sine_grid(&s.sine_sweep)
                    .into_iter()
                    .map(|f| analysis::alg1_point(&model, s, f, cancel))
                    .collect::<Result<Vec<_>, _>>()
                    .map(|points| Output::TradeoffPoint {
                        slot: *slot,
                        points: points.into(),
                    })
            }
            Work::PlanePoint {
                model,
                road,
                window,
                slot,
                variant,
            } => roads
                .bound_road(s, *road)
                .map_err(SimError::Output)
                .and_then(|r| bound::run_plane_point(model, &r, *window, cancel))
                .map(|sums| Output::PlanePoint {
                    slot: *slot,
                    variant: *variant,
                    sums,
                }),
            Work::BoundPoint {
                setup,
                road,
                weight,
                slot,
                progress,
            } => roads
                .bound_road(s, *road)
                .map_err(SimError::Output)
                .and_then(|r| bound::run_bound_point(setup, &r, *weight, cancel, progress))
                .map(|p| Output::BoundPoint {
                    slot: *slot,
                    point: Arc::new(p),
                }),
        };
        output
            .map(|output| JobOutput {
                key: self.key,
                // A study point's result is found by its key, never by a name (so no stale
                // view holds on to it).
                variant: (self.group != Analysis::Study)
                    .then(|| self.variant.clone())
                    .flatten(),
                output,
            })
            .map_err(|error| JobError {
                what: self.what(),
                error,
            })
    }
}

/// A failed job: what it was computing and why it failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what}: {error}")]
pub struct JobError {
    pub what: String,
    pub error: SimError,
}

/// Which results a run should produce.
#[derive(Clone, Debug, Default)]
pub struct Request {
    /// Variants (indices into the project), in the order their jobs should run.
    pub variants: Vec<usize>,
    /// Analyses for those variants.
    pub analyses: Vec<Analysis>,
    /// Also the passive trade-off sweep.
    pub tradeoff: bool,
}

impl Request {
    /// Every variant, `analyses` (the trade-off when it is among them).
    pub fn all(project: &Project, analyses: &[Analysis]) -> Request {
        Request {
            variants: (0..project.variants.len()).collect(),
            analyses: analyses.to_vec(),
            tradeoff: analyses.contains(&Analysis::Tradeoff),
        }
    }
}

/// The jobs of a run, in the order they should start.
#[derive(Debug, Default)]
pub struct Plan {
    pub jobs: Vec<Job>,
    /// Every result the request covers, whether the store has it already or not.
    pub needed: HashSet<ResultKey>,
    /// Variants that could not be turned into a model, with the reason.
    pub problems: Vec<String>,
}

/// Algorithm 1 grid slots, coarse to fine: every fourth point first (the curve's shape
/// appears after a quarter of the work), then the rest.
pub fn coarse_to_fine(n: usize) -> impl Iterator<Item = usize> {
    (0..n).step_by(4).chain((0..n).filter(|i| i % 4 != 0))
}

/// Plan the jobs for whatever `request` needs and `store` lacks, registering the results
/// to be filled in `store`. The caller validates the project first; variants whose model
/// cannot be built are reported in `Plan::problems`.
pub fn plan(project: &Project, request: &Request, store: &mut ResultStore) -> Plan {
    let s = Arc::new(project.settings.clone());
    let mut out = Plan::default();
    let mut seen: HashSet<(ResultKey, usize)> = HashSet::new();
    let want = |a: Analysis| request.analyses.contains(&a);
    let reference = reference_index(project);
    let noise_group = if want(Analysis::Noise) {
        Analysis::Noise
    } else {
        Analysis::Alg2
    };
    for &i in &request.variants {
        let mut groups: Vec<(ResultKind, Analysis)> = Vec::new();
        if want(Analysis::Alg1) {
            groups.push((ResultKind::Alg1, Analysis::Alg1));
        } else if request.tradeoff && reference == Some(i) {
            // The sweep is normalised by the reference's Algorithm 1 (only when the
            // request includes the reference: a caller leaves out variants that may not
            // run).
            groups.push((ResultKind::Alg1, Analysis::Tradeoff));
        }
        if want(Analysis::Bump) {
            groups.push((ResultKind::Bump, Analysis::Bump));
        }
        if want(Analysis::Noise) || want(Analysis::Alg2) {
            groups.push((ResultKind::Noise, noise_group));
        }
        if want(Analysis::Iso) {
            for j in 0..project.settings.iso_tests.len() {
                groups.push((ResultKind::Iso(j), Analysis::Iso));
            }
        }
        plan_variant(project, i, &groups, &s, store, &mut seen, &mut out);
    }
    if request.tradeoff
        && let Some(key) = tradeoff_key(project)
        && let Some(vi) = tradeoff_variant(project)
        && let Some(vehicle) = project.vehicle(&project.variants[vi].vehicle)
    {
        out.needed.insert(key);
        let grid = analysis::tradeoff_grid(&project.settings);
        let sweep = store
            .tradeoff
            .entry(key.hash)
            .or_insert_with(|| Sweep::new(grid));
        let vehicle = Arc::new(vehicle.clone());
        let model_cost = |c: f64| {
            let m = Model::passive("trade-off", Plant::new(&vehicle), c);
            analysis::sine_grid(&s.sine_sweep)
                .iter()
                .map(|f| analysis::alg1::cost_steps(&m, &s, *f) as f64)
                .sum::<f64>()
        };
        for (slot, (c, p)) in sweep.c.iter().zip(&sweep.points).enumerate() {
            if p.is_none() {
                out.jobs.push(Job {
                    key,
                    variant: None,
                    group: Analysis::Tradeoff,
                    cost_steps: model_cost(*c),
                    work: Work::TradeoffPoint {
                        vehicle: vehicle.clone(),
                        c: *c,
                        slot,
                    },
                    settings: s.clone(),
                });
            }
        }
    }
    if want(Analysis::Study) {
        study::plan_studies(project, request, &s, store, &mut seen, &mut out);
    }
    // The bound last: its optimisations take tens of seconds each.
    if want(Analysis::Bound) {
        bound::plan_bound(project, &request.variants, &s, store, &mut out);
    }
    out
}

/// The jobs of variant `i` for `groups` (result kind, analysis planned for). The model is
/// built only when a job needs it.
fn plan_variant(
    project: &Project,
    i: usize,
    groups: &[(ResultKind, Analysis)],
    s: &Arc<Settings>,
    store: &mut ResultStore,
    seen: &mut HashSet<(ResultKey, usize)>,
    out: &mut Plan,
) {
    let Some(v) = project.variants.get(i) else {
        return;
    };
    let Some(vehicle) = project.vehicle(&v.vehicle) else {
        out.problems.push(format!(
            "{}: variant '{}' uses vehicle '{}', which is not in the project",
            v.name, v.name, v.vehicle
        ));
        return;
    };
    plan_variant_on(v, vehicle, groups, s, store, seen, out);
}

/// The jobs of variant `v` on `vehicle` for `groups`.
fn plan_variant_on(
    v: &Variant,
    vehicle: &Vehicle,
    groups: &[(ResultKind, Analysis)],
    s: &Arc<Settings>,
    store: &mut ResultStore,
    seen: &mut HashSet<(ResultKey, usize)>,
    out: &mut Plan,
) {
    let name: Arc<str> = v.name.as_str().into();
    let mut model: Option<Option<Arc<Model>>> = None;
    let mut model_of = |problems: &mut Vec<String>| {
        model
            .get_or_insert_with(|| match Model::on_vehicle(v, vehicle) {
                Ok(m) => Some(Arc::new(m)),
                Err(e) => {
                    problems.push(format!("{}: {e}", v.name));
                    None
                }
            })
            .clone()
    };
    for &(kind, group) in groups {
        let Some(key) = key_of(s, v, vehicle, kind) else {
            continue;
        };
        out.needed.insert(key);
        store.errors.remove(&key);
        let job = |work: Work, cost_steps: f64| Job {
            key,
            variant: Some(name.clone()),
            group,
            cost_steps,
            work,
            settings: s.clone(),
        };
        match kind {
            ResultKind::Alg1 => {
                let curve = store
                    .alg1
                    .entry(key.hash)
                    .or_insert_with(|| Curve::new(analysis::sine_grid(&s.sine_sweep)));
                curve.abandoned = false;
                for slot in coarse_to_fine(curve.grid.len()) {
                    if curve.points[slot].is_some() || !seen.insert((key, slot)) {
                        continue;
                    }
                    let Some(model) = model_of(&mut out.problems) else {
                        return;
                    };
                    let f_hz = curve.grid[slot];
                    let cost = analysis::alg1::cost_steps(&model, s, f_hz) as f64;
                    out.jobs
                        .push(job(Work::Alg1Point { model, f_hz, slot }, cost));
                }
            }
            ResultKind::Bump | ResultKind::Noise | ResultKind::Iso(_) => {
                if store.is_complete(key) || !seen.insert((key, 0)) {
                    continue;
                }
                let Some(model) = model_of(&mut out.problems) else {
                    return;
                };
                // An MR damper's steps count their sub-steps.
                let per_step = model.work_per_step(s.dt_s);
                let (duration, work) = match kind {
                    ResultKind::Bump => (s.bump.duration_s, Work::Bump { model }),
                    ResultKind::Iso(test) => (
                        s.iso_tests.get(test).map_or(0.0, |t| t.duration_s),
                        Work::Iso { model, test },
                    ),
                    _ => (s.noise.duration_s, Work::Noise { model }),
                };
                out.jobs
                    .push(job(work, duration / s.dt_s.max(1e-12) * per_step));
            }
            ResultKind::Tradeoff | ResultKind::Plane | ResultKind::Bound => {}
        }
    }
}

// ---------------------------------------------------------------------------------------
// The store

/// An Algorithm 1 curve being filled in.
#[derive(Clone, Debug)]
pub struct Curve {
    pub grid: Vec<f64>,
    pub points: Vec<Option<FrPoint>>,
    /// Its run was cancelled before it completed: not drawn (an older complete curve is,
    /// as stale) until it is planned again.
    pub abandoned: bool,
}

impl Curve {
    fn new(grid: Vec<f64>) -> Curve {
        Curve {
            points: vec![None; grid.len()],
            grid,
            abandoned: false,
        }
    }

    pub fn done(&self) -> usize {
        self.points.iter().filter(|p| p.is_some()).count()
    }

    pub fn complete(&self) -> bool {
        self.points.iter().all(Option::is_some)
    }

    /// Every point of the coarse pass is in (the curve can be drawn).
    pub fn coarse_done(&self) -> bool {
        self.points.iter().step_by(4).all(Option::is_some)
    }

    /// The computed points, in frequency order.
    pub fn available(&self) -> Vec<FrPoint> {
        self.points.iter().flatten().copied().collect()
    }
}

/// A passive sweep being filled in: Algorithm 1 points per damping.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub c: Vec<f64>,
    pub points: Vec<Option<Arc<[FrPoint]>>>,
}

impl Sweep {
    fn new(c: Vec<f64>) -> Sweep {
        Sweep {
            points: vec![None; c.len()],
            c,
        }
    }

    pub fn complete(&self) -> bool {
        self.points.iter().all(Option::is_some)
    }

    pub fn done(&self) -> usize {
        self.points.iter().filter(|p| p.is_some()).count()
    }
}

/// Job outputs by result key, and what was last shown for each variant name (so that a
/// variant whose inputs changed shows its previous result, marked stale, until the new one
/// arrives).
#[derive(Clone, Debug, Default)]
pub struct ResultStore {
    pub alg1: HashMap<u64, Curve>,
    pub noise: HashMap<u64, Arc<NoiseOutcome>>,
    pub bump: HashMap<u64, Arc<TimeTest>>,
    pub iso: HashMap<u64, Arc<NoiseOutcome>>,
    pub tradeoff: HashMap<u64, Sweep>,
    pub plane: HashMap<u64, PlaneSet>,
    pub bound: HashMap<u64, BoundSet>,
    pub errors: HashMap<ResultKey, String>,
    /// The linear model's modes and transfer functions per vehicle and damper (a pure
    /// function of them, computed on first use by the assembly).
    linear: Arc<Mutex<HashMap<u64, Arc<LinearAnalytics>>>>,
    /// Each study's points and their result keys, by a hash of everything they depend on
    /// (the assembly runs on every batch of results; expanding thousands of points each
    /// time would cost milliseconds).
    study_points: Arc<Mutex<HashMap<u64, Arc<study::Placed>>>>,
    /// Last result that could be shown, per variant name and kind.
    /// (The kind is [`shown_as`]'s: an ISO test's by its name.)
    last_shown: HashMap<(String, String), u64>,
    /// Last complete Algorithm 1 curve per variant name (for the indexes).
    last_complete: HashMap<String, u64>,
    /// Last sweep that could be shown.
    last_sweep: Option<u64>,
    /// Last time-index plane and bound that could be shown.
    last_plane: Option<u64>,
    last_bound: Option<u64>,
    /// Last point of each variant name on the time-index plane (its variant hash).
    last_plane_points: HashMap<String, u64>,
}

impl ResultStore {
    /// Put a job's output in its place.
    pub fn insert(&mut self, out: JobOutput) {
        let JobOutput {
            key,
            variant,
            output,
        } = out;
        let h = key.hash;
        match output {
            Output::Alg1Point { slot, point } => {
                let Some(c) = self.alg1.get_mut(&h) else {
                    return;
                };
                if let Some(p) = c.points.get_mut(slot) {
                    *p = Some(point);
                }
                let (coarse, complete) = (c.coarse_done(), c.complete());
                if let Some(name) = variant {
                    if coarse {
                        self.last_shown
                            .insert((name.to_string(), format!("{:?}", key.kind)), h);
                    }
                    if complete {
                        self.last_complete.insert(name.to_string(), h);
                    }
                }
            }
            Output::Noise(o) => {
                self.noise.insert(h, o);
                if let Some(name) = variant {
                    self.last_shown
                        .insert((name.to_string(), format!("{:?}", key.kind)), h);
                }
            }
            Output::Bump(t) => {
                self.bump.insert(h, t);
                if let Some(name) = variant {
                    self.last_shown
                        .insert((name.to_string(), format!("{:?}", key.kind)), h);
                }
            }
            Output::Iso { test, outcome } => {
                self.iso.insert(h, outcome);
                if let Some(name) = variant {
                    self.last_shown
                        .insert((name.to_string(), format!("iso:{test}")), h);
                }
            }
            Output::TradeoffPoint { slot, points } => {
                if let Some(sw) = self.tradeoff.get_mut(&h)
                    && let Some(p) = sw.points.get_mut(slot)
                {
                    *p = Some(points);
                    self.last_sweep = Some(h);
                }
            }
            Output::PlanePoint {
                slot,
                variant: point_of,
                sums,
            } => {
                if let Some(set) = self.plane.get_mut(&h) {
                    match point_of {
                        Some(v) => {
                            set.variants.insert(v, sums);
                            if let Some(name) = variant {
                                self.last_plane_points.insert(name.to_string(), v);
                            }
                        }
                        None => {
                            if let Some(p) = set.passive.get_mut(slot) {
                                *p = Some(sums);
                            }
                        }
                    }
                    self.last_plane = Some(h);
                }
            }
            Output::BoundPoint { slot, point } => {
                if let Some(set) = self.bound.get_mut(&h)
                    && let Some(p) = set.points.get_mut(slot)
                {
                    *p = Some(point);
                    self.last_bound = Some(h);
                }
            }
        }
    }

    /// The linear analytics of `variant` (computed once per vehicle, damper and range).
    fn linear_of(&self, project: &Project, variant: &Variant) -> Option<Arc<LinearAnalytics>> {
        let vehicle = project.vehicle(&variant.vehicle)?;
        let sweep = &project.settings.sine_sweep;
        let text = format!(
            "{}|{}|{:?}",
            serde_json::to_string(&anonymous(vehicle)).unwrap_or_default(),
            serde_json::to_string(&variant.damper).unwrap_or_default(),
            (sweep.f_min_hz, sweep.f_max_hz)
        );
        let key = fnv1a(text.as_bytes());
        let mut cache = self.linear.lock().unwrap_or_else(|e| e.into_inner());
        Some(
            cache
                .entry(key)
                .or_insert_with(|| {
                    Arc::new(analysis::linear::linear_analytics(
                        vehicle,
                        &variant.damper,
                        sweep,
                    ))
                })
                .clone(),
        )
    }

    /// Record a failed job.
    pub fn fail(&mut self, key: ResultKey, e: &JobError) {
        self.errors.insert(key, e.to_string());
    }

    /// The run filling `key` was cancelled: an incomplete Algorithm 1 curve is no longer
    /// drawn (the points stay, for when it is planned again).
    pub fn abandon(&mut self, key: ResultKey) {
        if key.kind == ResultKind::Alg1
            && let Some(c) = self.alg1.get_mut(&key.hash)
            && !c.complete()
        {
            c.abandoned = true;
        }
    }

    /// Forget which results stood for which variant name (a new or opened project must not
    /// show another project's results as its stale ones). Results stay cached by input.
    pub fn forget_names(&mut self) {
        self.last_shown.clear();
        self.last_complete.clear();
        self.last_sweep = None;
        self.last_plane = None;
        self.last_bound = None;
        self.last_plane_points.clear();
    }

    /// Whether the result `key` is there in full.
    pub fn is_complete(&self, key: ResultKey) -> bool {
        match key.kind {
            ResultKind::Alg1 => self.alg1.get(&key.hash).is_some_and(Curve::complete),
            ResultKind::Noise => self.noise.contains_key(&key.hash),
            ResultKind::Bump => self.bump.contains_key(&key.hash),
            ResultKind::Iso(_) => self.iso.contains_key(&key.hash),
            ResultKind::Tradeoff => self.tradeoff.get(&key.hash).is_some_and(Sweep::complete),
            ResultKind::Plane => self.plane.get(&key.hash).is_some_and(PlaneSet::complete),
            ResultKind::Bound => self.bound.get(&key.hash).is_some_and(BoundSet::complete),
        }
    }

    /// Whether the result `key` can be drawn (an Algorithm 1 curve after its coarse pass).
    fn showable(&self, key: ResultKey) -> bool {
        match key.kind {
            ResultKind::Alg1 => self
                .alg1
                .get(&key.hash)
                .is_some_and(|c| c.complete() || (c.coarse_done() && !c.abandoned)),
            ResultKind::Tradeoff => self.tradeoff.get(&key.hash).is_some_and(|s| s.done() > 0),
            _ => self.is_complete(key),
        }
    }

    /// Bound the memory held by old results: once a kind holds more than `keep` results,
    /// drop those that neither the project's current inputs nor a stale view use. (Results
    /// of recent edits stay otherwise, so undo finds them.)
    pub fn prune(&mut self, project: &Project, keep: usize) {
        let mut used: HashSet<u64> = self.last_shown.values().copied().collect();
        used.extend(self.last_complete.values().copied());
        used.extend(self.last_sweep);
        used.extend(self.last_plane);
        used.extend(self.last_bound);
        used.extend(plane_key(project).map(|k| k.hash));
        used.extend(bound_key(project).map(|k| k.hash));
        for i in 0..project.variants.len() {
            for k in variant_kinds(project) {
                used.extend(variant_key(project, i, k).map(|k| k.hash));
            }
        }
        used.extend(tradeoff_key(project).map(|k| k.hash));
        used.extend(study::study_keys(project));
        if self.noise.len() > keep {
            self.noise.retain(|k, _| used.contains(k));
        }
        if self.bump.len() > keep {
            self.bump.retain(|k, _| used.contains(k));
        }
        if self.iso.len() > keep {
            self.iso.retain(|k, _| used.contains(k));
        }
        let mut linear = self.linear.lock().unwrap_or_else(|e| e.into_inner());
        if linear.len() > 4 * keep.max(project.variants.len()) {
            linear.clear();
        }
        if self.alg1.len() > keep {
            self.alg1.retain(|k, _| used.contains(k));
        }
        if self.tradeoff.len() > keep {
            self.tradeoff.retain(|k, _| used.contains(k));
        }
        if self.plane.len() > keep {
            self.plane.retain(|k, _| used.contains(k));
        }
        for set in self.plane.values_mut() {
            set.prune(project);
        }
        // A bound is a minute of work: only the current and the last shown are kept.
        if self.bound.len() > 2 {
            self.bound.retain(|k, _| used.contains(k));
        }
    }

    /// The key to show for `kind` of variant `i`: the current inputs' result when it can be
    /// drawn, else the last one shown under the variant's name (stale).
    fn shown_key(
        &self,
        project: &Project,
        i: usize,
        kind: ResultKind,
    ) -> Option<(ResultKey, bool)> {
        let key = variant_key(project, i, kind)?;
        if self.showable(key) {
            return Some((key, false));
        }
        let name = &project.variants.get(i)?.name;
        let complete = (kind == ResultKind::Alg1)
            .then(|| self.last_complete.get(name))
            .flatten();
        for &h in self
            .last_shown
            .get(&(name.clone(), shown_as(project, kind)))
            .into_iter()
            .chain(complete)
        {
            let old = ResultKey { kind, hash: h };
            if self.showable(old) {
                return Some((old, true));
            }
        }
        // Nothing older: the new result as far as it got.
        (kind == ResultKind::Alg1
            && self
                .alg1
                .get(&key.hash)
                .is_some_and(|c| c.done() > 0 && !c.abandoned))
        .then_some((key, false))
    }
}

/// The name a result kind is remembered under for a variant's stale view: an ISO test's
/// by the test's name (so a stale view never shows another road's result after tests are
/// added, removed or moved), the others by their kind.
fn shown_as(project: &Project, kind: ResultKind) -> String {
    match kind {
        ResultKind::Iso(j) => format!(
            "iso:{}",
            project
                .settings
                .iso_tests
                .get(j)
                .map_or("", |t| t.name.as_str())
        ),
        k => format!("{k:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// Assembly

/// Everything assembled for one variant.
#[derive(Clone, Debug, Default)]
pub struct VariantResults {
    /// Algorithm 1 points computed so far, in frequency order.
    pub alg1: Option<Vec<FrPoint>>,
    pub alg1_stale: bool,
    /// Every point of the current inputs' curve is in.
    pub alg1_complete: bool,
    pub noise: Option<Arc<NoiseOutcome>>,
    pub noise_stale: bool,
    pub bump: Option<Arc<TimeTest>>,
    pub bump_stale: bool,
    /// One entry per ISO 8608 test of the project: the outcome and whether it is stale.
    pub iso: Vec<Option<(Arc<NoiseOutcome>, bool)>>,
    /// Per ISO test, `Jc` and `Jrh` against the reference on the same road.
    pub iso_indexes: Vec<(Option<f64>, Option<f64>)>,
    /// The linear model's modes and, for a passive damper, its analytic response.
    pub linear: Option<Arc<LinearAnalytics>>,
    /// Normalised indexes against the reference (from complete results only).
    pub indexes: Indexes,
    /// Some result the indexes use is stale (its own or the reference's).
    pub indexes_stale: bool,
    /// The chapter's checks, from the current inputs' results only.
    pub checks: Vec<Check>,
    /// Failures of this variant's jobs.
    pub errors: Vec<String>,
}

impl VariantResults {
    /// Every per-variant result of the current inputs is complete.
    pub fn is_fresh(&self) -> bool {
        self.alg1_complete
            && self.noise.is_some()
            && !self.noise_stale
            && self.bump.is_some()
            && !self.bump_stale
            && self.iso.iter().all(|r| matches!(r, Some((_, false))))
    }

    /// Some result shown comes from inputs that have changed since.
    pub fn is_stale(&self) -> bool {
        self.alg1_stale
            || self.noise_stale
            || self.bump_stale
            || self.iso.iter().any(|r| matches!(r, Some((_, true))))
    }
}

/// A broad-band test of a project: the random road or ISO 8608 test `settings.iso_tests[j]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadTest {
    Noise,
    Iso(usize),
}

impl RoadTest {
    /// The random road, then every ISO test.
    pub fn all(p: &Project) -> impl Iterator<Item = RoadTest> {
        std::iter::once(RoadTest::Noise).chain((0..p.settings.iso_tests.len()).map(RoadTest::Iso))
    }

    /// "random road" or the ISO test's name.
    pub fn name(self, p: &Project) -> String {
        match self {
            RoadTest::Noise => "random road".into(),
            RoadTest::Iso(j) => p
                .settings
                .iso_tests
                .get(j)
                .map_or_else(|| format!("ISO test {}", j + 1), |t| t.name.clone()),
        }
    }

    /// The test's name in the CSV files: `noise` or `iso:<name>`.
    pub fn csv_name(self, p: &Project) -> String {
        match self {
            RoadTest::Noise => "noise".into(),
            RoadTest::Iso(_) => format!("iso:{}", self.name(p)),
        }
    }

    /// What the test drives: "shaped noise" or "ISO 8608 class C at 20 m/s".
    pub fn road_label(self, p: &Project) -> String {
        let iso = match self {
            RoadTest::Noise => p.settings.noise.iso_road.as_ref(),
            RoadTest::Iso(j) => p.settings.iso_tests.get(j).map(|t| &t.road),
        };
        match iso {
            Some(road) => format!("ISO 8608 {}", road.label()),
            None => "shaped noise".into(),
        }
    }

    /// Skipped transient and duration of the test, s.
    pub fn window(self, p: &Project) -> (f64, f64) {
        let s = &p.settings;
        match self {
            RoadTest::Noise => (s.noise.skip_s, s.noise.duration_s),
            RoadTest::Iso(j) => s
                .iso_tests
                .get(j)
                .map_or((0.0, 0.0), |t| (t.skip_s, t.duration_s)),
        }
    }

    /// The outcome of this test in `r`, and whether it is stale.
    pub fn outcome(self, r: &VariantResults) -> Option<(&NoiseOutcome, bool)> {
        match self {
            RoadTest::Noise => r.noise.as_deref().map(|n| (n, r.noise_stale)),
            RoadTest::Iso(j) => r
                .iso
                .get(j)
                .and_then(|x| x.as_ref())
                .map(|(o, st)| (o.as_ref(), *st)),
        }
    }

    /// `Jc` and `Jrh` of `r` on this test's road, against the reference on the same road.
    pub fn time_indexes(self, r: &VariantResults) -> (Option<f64>, Option<f64>) {
        match self {
            RoadTest::Noise => (r.indexes.j_comfort, r.indexes.j_roadholding),
            RoadTest::Iso(j) => r.iso_indexes.get(j).copied().unwrap_or((None, None)),
        }
    }
}

/// A point of the trade-off plane that comes from a project variant: a passive variant on
/// the swept vehicle lies on the curve itself.
#[derive(Clone, Debug, PartialEq)]
pub struct Landmark {
    /// The variant's name.
    pub name: String,
    pub point: TradeoffPoint,
}

/// The assembled passive trade-off curve.
#[derive(Clone, Debug, Default)]
pub struct TradeoffCurve {
    /// The swept vehicle's name.
    pub vehicle: String,
    /// The sweep points computed so far, damping rising.
    pub points: Vec<TradeoffPoint>,
    /// The project's passive variants on the swept vehicle: the curve passes through them.
    pub landmarks: Vec<Landmark>,
    pub stale: bool,
    pub complete: bool,
}

impl TradeoffCurve {
    /// Sweep and landmarks merged by damping (the line to draw).
    pub fn line(&self) -> Vec<TradeoffPoint> {
        let mut all: Vec<TradeoffPoint> = self
            .points
            .iter()
            .copied()
            .chain(self.landmarks.iter().map(|l| l.point))
            .collect();
        all.sort_by(|a, b| a.c.total_cmp(&b.c));
        all.dedup_by(|a, b| a.c == b.c);
        all
    }
}

/// Results of a project run, variants in project order.
#[derive(Clone, Debug, Default)]
pub struct RunResults {
    pub variants: Vec<VariantResults>,
    pub tradeoff: Option<TradeoffCurve>,
    /// Wall time of each analysis run, s.
    pub timings: Vec<(Analysis, f64)>,
    /// Index of the reference variant.
    pub reference: Option<usize>,
    /// The trade-off sweep's failures.
    pub tradeoff_errors: Vec<String>,
    /// The optimal bound on its time-index plane, when the project asks for it.
    pub bound: Option<TimePlane>,
    /// The parameter studies, in project order.
    pub studies: Vec<StudyResults>,
}

impl RunResults {
    /// The first result that is not a finite number, as "variant 'x': what" (every number
    /// the command line writes must be finite; Algorithm 1 points are checked as they are
    /// computed, time series as they are recorded).
    pub fn first_non_finite(&self, project: &Project) -> Option<String> {
        let summary_ok = |t: &TimeTest| t.summary.figures().all(f64::is_finite);
        let broadband = |n: &NoiseOutcome, what: &str| -> Option<String> {
            if !summary_ok(&n.test) {
                return Some(format!("the {what} summary"));
            }
            if ![n.energy_zdd, n.energy_wzdd, n.energy_zdeft]
                .iter()
                .all(|e| e.is_finite())
            {
                return Some(format!("the {what} energies"));
            }
            if n.alg2.gain.iter().flatten().any(|g| !g.is_finite()) {
                return Some(format!("an Algorithm 2 gain of the {what}"));
            }
            if n.psd.psd.iter().flatten().any(|g| !g.is_finite()) {
                return Some(format!("a spectrum of the {what}"));
            }
            None
        };
        for (v, r) in project.variants.iter().zip(&self.variants) {
            let who = &v.name;
            if let Some(n) = &r.noise
                && let Some(what) = broadband(n, "random-road test")
            {
                return Some(format!("variant '{who}': {what}"));
            }
            for (j, t) in r.iso.iter().enumerate() {
                let name = project
                    .settings
                    .iso_tests
                    .get(j)
                    .map_or("", |t| t.name.as_str());
                if let Some((n, _)) = t
                    && let Some(what) = broadband(n, &format!("ISO test '{name}'"))
                {
                    return Some(format!("variant '{who}': {what}"));
                }
            }
            if let Some(b) = &r.bump
                && !summary_ok(b)
            {
                return Some(format!("variant '{who}': the bump summary"));
            }
            if r.checks
                .iter()
                .any(|c| c.applicable && !c.value.is_finite())
            {
                return Some(format!("variant '{who}': a check value"));
            }
        }
        let bad_point = self
            .tradeoff
            .iter()
            .flat_map(|t| &t.points)
            .find(|p| !(p.jt_comfort.is_finite() && p.jt_roadholding.is_finite()));
        if let Some(p) = bad_point {
            return Some(format!("the trade-off point at c = {} N·s/m", p.c));
        }
        let plane = self.bound.as_ref()?;
        let finite = |p: &PlanePoint| p.j_comfort.is_finite() && p.j_roadholding.is_finite();
        if let Some(p) = plane.passive.iter().find(|p| !finite(p)) {
            return Some(format!("the time-index plane at c = {} N·s/m", p.c));
        }
        if let Some((v, _)) = project
            .variants
            .iter()
            .zip(&plane.variants)
            .find(|(_, p)| p.as_ref().is_some_and(|p| !finite(p)))
        {
            return Some(format!(
                "variant '{}': its point on the time-index plane",
                v.name
            ));
        }
        plane
            .bound
            .iter()
            .find(|b| !(b.j_comfort.is_finite() && b.j_roadholding.is_finite()))
            .map(|b| format!("the optimal bound of weight {}", b.weight))
    }
}

/// Turn what `store` holds for `project` into everything derived. Indexes are computed
/// from complete Algorithm 1 curves and random-road tests only (the current inputs' or,
/// failing that, the last complete ones, then marked stale); checks from the current
/// inputs' results only.
pub fn assemble(project: &Project, store: &ResultStore) -> RunResults {
    let s = &project.settings;
    let reference = reference_index(project);
    let n = project.variants.len();
    let mut out = RunResults {
        variants: vec![VariantResults::default(); n],
        reference,
        ..RunResults::default()
    };
    // Complete inputs of the indexes: (Algorithm 1 energies, stale), (time energies, stale).
    type Energies = Option<((f64, f64), bool)>;
    let mut freq: Vec<Energies> = vec![None; n];
    let mut time: Vec<Energies> = vec![None; n];
    let iso_count = s.iso_tests.len();
    let mut iso_time: Vec<Vec<Energies>> = vec![vec![None; n]; iso_count];
    // The comfort energy of the time indexes: of z̈, or of the weighted W·z̈.
    let time_energies = |o: &NoiseOutcome| {
        let comfort = if s.ride.weighted_comfort_index {
            o.energy_wzdd
        } else {
            o.energy_zdd
        };
        (comfort, o.energy_zdeft)
    };
    for (i, v) in project.variants.iter().enumerate() {
        let r = &mut out.variants[i];
        r.linear = store.linear_of(project, v);
        r.iso = vec![None; iso_count];
        for (j, slot) in r.iso.iter_mut().enumerate() {
            if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Iso(j))
                && let Some(o) = store.iso.get(&key.hash)
            {
                *slot = Some((o.clone(), stale));
                iso_time[j][i] = Some((time_energies(o), stale));
            }
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Alg1)
            && let Some(c) = store.alg1.get(&key.hash)
        {
            r.alg1 = Some(c.available());
            r.alg1_stale = stale;
            r.alg1_complete = !stale && c.complete();
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Noise)
            && let Some(o) = store.noise.get(&key.hash)
        {
            r.noise = Some(o.clone());
            r.noise_stale = stale;
            time[i] = Some((time_energies(o), stale));
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Bump)
            && let Some(t) = store.bump.get(&key.hash)
        {
            r.bump = Some(t.clone());
            r.bump_stale = stale;
        }
        let current = variant_key(project, i, ResultKind::Alg1);
        let complete = current
            .filter(|k| store.is_complete(*k))
            .map(|k| (k.hash, false))
            .or_else(|| store.last_complete.get(&v.name).map(|h| (*h, true)));
        if let Some((h, stale)) = complete
            && let Some(c) = store.alg1.get(&h)
            && c.complete()
        {
            freq[i] = Some((analysis::frequency_energies(&c.available(), s), stale));
        }
        for k in variant_kinds(project) {
            if let Some(key) = variant_key(project, i, k)
                && let Some(e) = store.errors.get(&key)
            {
                r.errors.push(e.clone());
            }
        }
        // Checks read the current inputs' results only.
        if let Some(vehicle) = project.vehicle(&v.vehicle) {
            let fr = r.alg1_complete.then(|| r.alg1.clone()).flatten();
            let bump = r.bump.as_ref().filter(|_| !r.bump_stale);
            let noise = r.noise.as_ref().filter(|_| !r.noise_stale);
            let times: Vec<&analysis::TimeSummary> = bump
                .map(|b| &b.summary)
                .into_iter()
                .chain(noise.map(|n| &n.test.summary))
                .collect();
            if fr.is_some() || !times.is_empty() {
                r.checks = analysis::checks(vehicle, s, fr.as_deref(), &times);
            }
        }
    }
    if let Some(ri) = reference {
        for i in 0..n {
            let r = &mut out.variants[i];
            let mut stale = false;
            let mut pair = |e: &[Energies], pick: fn((f64, f64)) -> f64| match (e[i], e[ri]) {
                (Some((a, sa)), Some((b, sb))) => {
                    stale |= sa || sb;
                    ratio(Some(pick(a)), Some(pick(b)))
                }
                _ => None,
            };
            r.indexes = Indexes {
                jt_comfort: pair(&freq, |e| e.0),
                jt_roadholding: pair(&freq, |e| e.1),
                j_comfort: pair(&time, |e| e.0),
                j_roadholding: pair(&time, |e| e.1),
            };
            r.iso_indexes = iso_time
                .iter()
                .map(|e| (pair(e, |e| e.0), pair(e, |e| e.1)))
                .collect();
            r.indexes_stale = stale;
        }
        out.tradeoff = assemble_tradeoff(project, store, ri, &freq);
    }
    if let Some(key) = tradeoff_key(project)
        && let Some(e) = store.errors.get(&key)
    {
        out.tradeoff_errors.push(e.clone());
    }
    out.bound = bound::assemble_bound(project, store);
    let current = |e: &[Energies]| reference.and_then(|ri| e[ri]).filter(|x| !x.1).map(|x| x.0);
    out.studies = study::assemble_studies(
        project,
        store,
        current(&freq),
        current(&time),
        &time_energies,
    );
    out
}

fn assemble_tradeoff(
    project: &Project,
    store: &ResultStore,
    reference: usize,
    freq: &[Option<((f64, f64), bool)>],
) -> Option<TradeoffCurve> {
    let s = &project.settings;
    let ((ref_c, ref_rh), ref_stale) = freq[reference]?;
    let key = tradeoff_key(project)?;
    let (sweep, stale) = match store.tradeoff.get(&key.hash) {
        Some(sw) if sw.done() > 0 => (sw, false),
        _ => (store.tradeoff.get(&store.last_sweep?)?, true),
    };
    let normalise = |c: f64, (ec, erh): (f64, f64)| {
        Some(TradeoffPoint {
            c,
            jt_comfort: ratio(Some(ec), Some(ref_c))?,
            jt_roadholding: ratio(Some(erh), Some(ref_rh))?,
        })
    };
    let mut points: Vec<TradeoffPoint> = sweep
        .c
        .iter()
        .zip(&sweep.points)
        .filter_map(|(c, p)| normalise(*c, analysis::frequency_energies(p.as_ref()?, s)))
        .collect();
    points.sort_by(|a, b| a.c.total_cmp(&b.c));
    let swept_vehicle = &project.variants[tradeoff_variant(project)?].vehicle;
    let landmarks = project
        .variants
        .iter()
        .enumerate()
        .filter(|(_, v)| &v.vehicle == swept_vehicle)
        .filter_map(|(i, v)| match v.damper {
            Damper::Passive { c } => {
                let (e, _) = freq[i]?;
                Some(Landmark {
                    name: v.name.clone(),
                    point: normalise(c, e)?,
                })
            }
            Damper::SemiActive { .. } => None,
        })
        .collect();
    Some(TradeoffCurve {
        // The project's name for the vehicle (the sweep's key ignores names).
        vehicle: swept_vehicle.clone(),
        points,
        landmarks,
        stale: stale || ref_stale,
        complete: !stale && sweep.complete(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::project::examples::default_project;

    fn fake_point(f_hz: f64, g: f64) -> FrPoint {
        FrPoint {
            f_hz,
            variance_gain: [g; 4],
            first_harmonic: [g; 4],
            phase_rad: [0.0; 4],
        }
    }

    /// Fill the Algorithm 1 curve of variant `i` with made-up points (`n` of them).
    fn fill(store: &mut ResultStore, p: &Project, i: usize, n: usize, g: f64) -> ResultKey {
        let request = Request {
            variants: vec![i],
            analyses: vec![Analysis::Alg1],
            tradeoff: false,
        };
        let jobs = plan(p, &request, store).jobs;
        let key = jobs[0].key;
        for j in jobs.iter().take(n) {
            let Work::Alg1Point { slot, f_hz, .. } = j.work else {
                panic!("Algorithm 1 job expected")
            };
            store.insert(JobOutput {
                key,
                variant: j.variant.clone(),
                output: Output::Alg1Point {
                    slot,
                    point: fake_point(f_hz, g),
                },
            });
        }
        key
    }

    #[test]
    fn a_cancelled_curve_gives_way_to_the_last_complete_one() {
        let mut p = default_project();
        p.settings.sine_sweep.points = 12;
        let mut store = ResultStore::default();
        fill(&mut store, &p, 3, 12, 2.0);
        let old = assemble(&p, &store);
        assert!(old.variants[3].alg1_complete);
        // An edit, and its run gets as far as the coarse pass and some more.
        if let Damper::SemiActive { c_max, .. } = &mut p.variants[3].damper {
            *c_max += 100.0;
        }
        let key = fill(&mut store, &p, 3, 5, 3.0);
        let running = assemble(&p, &store);
        let r = &running.variants[3];
        assert!(
            !r.alg1_stale && !r.alg1_complete,
            "the new curve is drawn while it runs"
        );
        assert_eq!(r.alg1.as_ref().map(Vec::len), Some(5));
        // Cancelled: the old complete curve is drawn again, marked stale.
        store.abandon(key);
        let after = assemble(&p, &store);
        let r = &after.variants[3];
        assert!(r.alg1_stale);
        assert_eq!(r.alg1.as_ref().map(Vec::len), Some(12));
        assert!(r.alg1.iter().flatten().all(|q| q.variance_gain[0] == 2.0));
    }

    #[test]
    fn iso_results_follow_their_test_not_its_place_in_the_list() {
        use crate::project::{IsoTest, RoadClass};
        let mut p = default_project();
        let test = |name: &str, class| IsoTest {
            name: name.into(),
            road: crate::project::IsoRoad {
                class,
                ..Default::default()
            },
            ..IsoTest::default()
        };
        p.settings.iso_tests = vec![test("a", RoadClass::A), test("d", RoadClass::D)];
        let mut store = ResultStore::default();
        let request = Request {
            variants: vec![0],
            analyses: vec![Analysis::Iso],
            tradeoff: false,
        };
        let jobs = plan(&p, &request, &mut store).jobs;
        assert_eq!(jobs.len(), 2);
        // Fake outcomes told apart by their energy.
        for (k, j) in jobs.iter().enumerate() {
            let mut o = (*fake_outcome()).clone();
            o.energy_zdd = k as f64 + 1.0;
            store.insert(JobOutput {
                key: j.key,
                variant: j.variant.clone(),
                output: Output::Iso {
                    test: p.settings.iso_tests[k].name.as_str().into(),
                    outcome: Arc::new(o),
                },
            });
        }
        // Remove the first test: the second keeps its result, as current, with no job.
        p.settings.iso_tests.remove(0);
        assert!(plan(&p, &request, &mut store).jobs.is_empty());
        let r = assemble(&p, &store);
        let (o, stale) = r.variants[0].iso[0].as_ref().expect("class D result");
        assert!(!stale);
        assert_eq!(o.energy_zdd, 2.0);
        // A changed road is not shown another test's result as its stale one.
        p.settings.iso_tests[0].road.speed_m_s = 30.0;
        let r = assemble(&p, &store);
        let (o, stale) = r.variants[0].iso[0].as_ref().expect("a stale view");
        assert!(*stale);
        assert_eq!(o.energy_zdd, 2.0, "the stale view is the same test's");
    }

    fn fake_outcome() -> Arc<NoiseOutcome> {
        let s = crate::analysis::TimeSummary {
            peak: [0.0; 5],
            rms: [0.0; 5],
            window_s: 1.0,
            min_fn_n: 1.0,
            lift_off_s: 0.0,
            end_stop_s: 0.0,
            zdef_min_m: 0.0,
            zdef_max_m: 0.0,
            run_s: 1.0,
            comfort: crate::analysis::weighting::ComfortMeter::new(1e-3).finish(),
            tire_load_rms_ratio: 0.0,
            low_load_s: 0.0,
        };
        Arc::new(NoiseOutcome {
            test: TimeTest {
                series: Default::default(),
                summary: s,
            },
            alg2: Default::default(),
            psd: Default::default(),
            energy_zdd: 0.0,
            energy_wzdd: 0.0,
            energy_zdeft: 0.0,
        })
    }

    #[test]
    fn the_random_road_on_an_iso_profile_ignores_the_shaped_noise_settings() {
        let mut p = default_project();
        p.settings.noise.iso_road = Some(crate::project::IsoRoad::default());
        let key = |p: &Project| variant_key(p, 0, ResultKind::Noise);
        let before = key(&p);
        p.settings.noise.rms_m *= 2.0;
        p.settings.noise.corner_hz *= 2.0;
        p.settings.noise.seed += 1;
        assert_eq!(key(&p), before);
        p.settings.noise.skip_s += 1.0;
        assert_ne!(key(&p), before);
    }

    #[test]
    fn the_sweep_does_not_simulate_a_reference_left_out_of_the_request() {
        let p = default_project();
        let r = reference_index(&p).expect("reference");
        let mut store = ResultStore::default();
        let request = Request {
            variants: (0..p.variants.len()).filter(|i| *i != r).collect(),
            analyses: vec![Analysis::Alg1],
            tradeoff: true,
        };
        let plan = plan(&p, &request, &mut store);
        let reference = p.variants[r].name.as_str();
        assert!(
            plan.jobs
                .iter()
                .all(|j| j.variant.as_deref() != Some(reference))
        );
        assert!(plan.jobs.iter().any(|j| j.group == Analysis::Tradeoff));
    }

    #[test]
    fn plans_run_coarse_points_first_and_skip_what_the_store_has() {
        let mut p = default_project();
        p.settings.sine_sweep.points = 10;
        let mut store = ResultStore::default();
        let request = Request::all(&p, &[Analysis::Alg1]);
        let jobs = plan(&p, &request, &mut store).jobs;
        let slots: Vec<usize> = jobs
            .iter()
            .filter(|j| j.variant.as_deref() == Some(p.variants[0].name.as_str()))
            .map(|j| match j.work {
                Work::Alg1Point { slot, .. } => slot,
                _ => usize::MAX,
            })
            .collect();
        assert_eq!(slots, [0, 4, 8, 1, 2, 3, 5, 6, 7, 9]);
        fill(&mut store, &p, 0, 10, 1.0);
        let again = plan(&p, &request, &mut store).jobs;
        assert!(
            again
                .iter()
                .all(|j| j.variant.as_deref() != Some(p.variants[0].name.as_str()))
        );
        assert_eq!(again.len(), jobs.len() - 10);
    }
}
