//! Computed results, cached by the hash of exactly their inputs (`engine::cache_key`).
//!
//! Nothing here lives in the project document. A variant whose inputs changed keeps showing
//! its last result, marked stale, until the new one arrives.

use std::collections::HashMap;
use std::sync::Arc;

use super::engine::{self, Analysis, FrPoint, Model, NoiseOutcome, Signal, TimeSeries, TimeTest};
use super::jobs::{JobMsg, Task};
use crate::project::{Damper, Project, Vehicle};

/// A time series thinned for plotting: min/max per bucket keeps the envelope of every signal.
#[derive(Clone, Debug, Default)]
pub struct PreparedTime {
    pub t_s: Vec<f64>,
    pub signals: [Vec<f64>; 9],
}

/// About two points per pixel column of a wide plot.
const MAX_PLOT_POINTS: usize = 4000;

impl PreparedTime {
    pub fn from_series(s: &TimeSeries) -> PreparedTime {
        let n = s.t_s.len();
        if n <= MAX_PLOT_POINTS {
            let mut signals: [Vec<f64>; 9] = Default::default();
            for (out, sig) in signals.iter_mut().zip(Signal::ALL) {
                *out = s.get(sig).to_vec();
            }
            return PreparedTime {
                t_s: s.t_s.clone(),
                signals,
            };
        }
        let buckets = MAX_PLOT_POINTS / 2;
        let per = n.div_ceil(buckets);
        let mut out = PreparedTime::default();
        for start in (0..n).step_by(per) {
            let end = (start + per).min(n);
            let t0 = s.t_s[start];
            let t1 = s.t_s[end - 1];
            out.t_s.push(t0);
            out.t_s.push(t1);
            for (o, sig) in out.signals.iter_mut().zip(Signal::ALL) {
                let y = &s.get(sig)[start.min(s.get(sig).len())..end.min(s.get(sig).len())];
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                let (mut ilo, mut ihi) = (0, 0);
                for (i, v) in y.iter().enumerate() {
                    if *v < lo {
                        lo = *v;
                        ilo = i;
                    }
                    if *v > hi {
                        hi = *v;
                        ihi = i;
                    }
                }
                if y.is_empty() {
                    o.push(f64::NAN);
                    o.push(f64::NAN);
                } else if ilo <= ihi {
                    o.push(lo);
                    o.push(hi);
                } else {
                    o.push(hi);
                    o.push(lo);
                }
            }
        }
        out
    }

    pub fn get(&self, s: Signal) -> &[f64] {
        &self.signals[s.index()]
    }
}

#[derive(Clone, Debug)]
pub struct Alg1Result {
    pub grid: Vec<f64>,
    pub points: Vec<Option<FrPoint>>,
}

impl Alg1Result {
    pub fn done(&self) -> usize {
        self.points.iter().filter(|p| p.is_some()).count()
    }

    pub fn complete(&self) -> bool {
        self.done() == self.grid.len()
    }

    /// The computed points, in frequency order.
    pub fn available(&self) -> Vec<FrPoint> {
        self.points.iter().flatten().cloned().collect()
    }
}

#[derive(Clone, Debug)]
pub struct NoiseResult {
    pub outcome: Arc<NoiseOutcome>,
    pub prepared: Arc<PreparedTime>,
}

#[derive(Clone, Debug)]
pub struct BumpResult {
    pub test: Arc<TimeTest>,
    pub prepared: Arc<PreparedTime>,
}

#[derive(Clone, Debug)]
pub struct TradeoffResult {
    pub vehicle: String,
    pub c: Vec<f64>,
    pub energies: Vec<Option<(f64, f64)>>,
    /// Indices into `c` of the marked dampings, with their names.
    pub marks: Vec<(String, usize)>,
}

impl TradeoffResult {
    pub fn complete(&self) -> bool {
        self.energies.iter().all(|e| e.is_some())
    }
}

/// Which result a plot shows for one variant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown {
    pub key: u64,
    /// The inputs changed since this result was computed.
    pub stale: bool,
}

#[derive(Clone, Default)]
pub struct Results {
    pub alg1: HashMap<u64, Alg1Result>,
    pub noise: HashMap<u64, NoiseResult>,
    pub bump: HashMap<u64, BumpResult>,
    pub tradeoff: HashMap<u64, TradeoffResult>,
    pub errors: HashMap<u64, String>,
    /// Last key that produced something, per variant name and analysis.
    last: HashMap<(String, Analysis), u64>,
    /// Trade-off key last shown.
    last_tradeoff: Option<u64>,
    /// Keys whose analyses were (re)computed, in arrival order, for tests and the status bar.
    pub computed_log: Vec<(String, Analysis)>,
    key_names: HashMap<u64, (String, Analysis)>,
}

fn has(r: &Results, key: u64, a: Analysis) -> bool {
    match a {
        Analysis::Alg1 => r.alg1.get(&key).is_some_and(|x| x.done() > 0),
        Analysis::Noise | Analysis::Alg2 => r.noise.contains_key(&key),
        Analysis::Bump => r.bump.contains_key(&key),
        Analysis::Tradeoff => r.tradeoff.contains_key(&key),
    }
}

pub const PER_VARIANT: [Analysis; 3] = [Analysis::Alg1, Analysis::Noise, Analysis::Bump];

impl Results {
    /// Forget which results stood for which variant name (a new or opened project must not
    /// show another project's curves as its stale ones). Results stay cached by input.
    pub fn forget_names(&mut self) {
        self.last.clear();
        self.last_tradeoff = None;
        self.key_names.clear();
    }

    pub fn shown(&self, project: &Project, index: usize, a: Analysis) -> Option<Shown> {
        let v = project.variants.get(index)?;
        let key = engine::cache_key(project, index, a);
        if has(self, key, a) {
            return Some(Shown { key, stale: false });
        }
        let old = *self.last.get(&(v.name.clone(), a))?;
        has(self, old, a).then_some(Shown {
            key: old,
            stale: true,
        })
    }

    /// True when the variant's current inputs have a complete result for `a`.
    pub fn is_fresh(&self, project: &Project, index: usize, a: Analysis) -> bool {
        let key = engine::cache_key(project, index, a);
        match a {
            Analysis::Alg1 => self.alg1.get(&key).is_some_and(|r| r.complete()),
            _ => has(self, key, a),
        }
    }

    pub fn fr_points(&self, project: &Project, index: usize) -> Option<(Vec<FrPoint>, Shown)> {
        let s = self.shown(project, index, Analysis::Alg1)?;
        Some((self.alg1.get(&s.key)?.available(), s))
    }

    /// Complete Algorithm 1 points of the variant's current inputs.
    pub fn fr_complete(&self, project: &Project, index: usize) -> Option<Vec<FrPoint>> {
        let key = engine::cache_key(project, index, Analysis::Alg1);
        let r = self.alg1.get(&key)?;
        r.complete().then(|| r.available())
    }

    /// Complete Algorithm 1 points for the indexes: the current inputs', or else the last
    /// complete result (then stale).
    pub fn fr_any(&self, project: &Project, index: usize) -> Option<(Vec<FrPoint>, bool)> {
        if let Some(p) = self.fr_complete(project, index) {
            return Some((p, false));
        }
        let s = self.shown(project, index, Analysis::Alg1)?;
        let r = self.alg1.get(&s.key)?;
        r.complete().then(|| (r.available(), true))
    }

    /// The random-road result for the indexes, and whether it is stale.
    pub fn noise_any(&self, project: &Project, index: usize) -> Option<(&NoiseResult, bool)> {
        let s = self.shown(project, index, Analysis::Noise)?;
        Some((self.noise.get(&s.key)?, s.stale))
    }

    pub fn noise_fresh(&self, project: &Project, index: usize) -> Option<&NoiseResult> {
        self.noise
            .get(&engine::cache_key(project, index, Analysis::Noise))
    }

    pub fn bump_fresh(&self, project: &Project, index: usize) -> Option<&BumpResult> {
        self.bump
            .get(&engine::cache_key(project, index, Analysis::Bump))
    }

    pub fn error_of(&self, project: &Project, index: usize) -> Option<&String> {
        PER_VARIANT
            .iter()
            .find_map(|a| self.errors.get(&engine::cache_key(project, index, *a)))
    }

    /// Bound the memory held by old results: once a kind holds more than `keep` results,
    /// drop those that neither the current inputs nor a stale plot use. (Results of recent
    /// edits stay otherwise, so undo finds them in the cache.)
    pub fn prune(&mut self, project: &Project, keep: usize) {
        let mut used: std::collections::HashSet<u64> = self.last.values().copied().collect();
        for i in 0..project.variants.len() {
            for a in PER_VARIANT {
                used.insert(engine::cache_key(project, i, a));
            }
        }
        if self.noise.len() > keep {
            self.noise.retain(|k, _| used.contains(k));
        }
        if self.bump.len() > keep {
            self.bump.retain(|k, _| used.contains(k));
        }
        if self.alg1.len() > keep {
            self.alg1.retain(|k, _| used.contains(k));
        }
        if self.tradeoff.len() > keep {
            let current = tradeoff_inputs(project).map(|t| t.0);
            let last = self.last_tradeoff;
            self.tradeoff
                .retain(|k, _| Some(*k) == current || Some(*k) == last);
        }
    }

    /// Apply one worker message.
    pub fn apply(&mut self, msg: JobMsg) {
        let note = |r: &mut Results, key: u64| {
            if let Some((name, a)) = r.key_names.get(&key).cloned() {
                r.last.insert((name.clone(), a), key);
                r.computed_log.push((name, a));
            }
        };
        match msg {
            JobMsg::Alg1Point { key, index, point } => {
                if let Some(r) = self.alg1.get_mut(&key)
                    && let Some(slot) = r.points.get_mut(index)
                {
                    *slot = Some(point);
                }
                if self.alg1.get(&key).is_some_and(|r| r.done() == 1) {
                    note(self, key);
                }
            }
            JobMsg::Noise {
                key,
                outcome,
                prepared,
            } => {
                self.noise.insert(key, NoiseResult { outcome, prepared });
                note(self, key);
            }
            JobMsg::Bump {
                key,
                test,
                prepared,
            } => {
                self.bump.insert(key, BumpResult { test, prepared });
                note(self, key);
            }
            JobMsg::TradeoffPoint {
                key,
                index,
                energies,
            } => {
                if let Some(r) = self.tradeoff.get_mut(&key)
                    && let Some(slot) = r.energies.get_mut(index)
                {
                    *slot = Some(energies);
                    self.last_tradeoff = Some(key);
                }
            }
            JobMsg::Failed { key, what, error } => {
                self.errors.insert(key, format!("{what}: {error}"));
            }
        }
    }

    /// Tasks for whatever is missing of `variants` (indices into the project), skipping
    /// variants that cannot be modelled (their message is returned instead).
    pub fn plan(
        &mut self,
        project: &Project,
        variants: &[usize],
        tradeoff: bool,
    ) -> (Vec<Task>, Vec<String>) {
        let mut tasks = Vec::new();
        let mut problems = Vec::new();
        for &i in variants {
            let Some(v) = project.variants.get(i) else {
                continue;
            };
            let model = match Model::new(project, v) {
                Ok(m) => Arc::new(m),
                Err(e) => {
                    problems.push(e);
                    continue;
                }
            };
            for a in PER_VARIANT {
                let key = engine::cache_key(project, i, a);
                self.key_names.insert(key, (v.name.clone(), a));
                self.errors.remove(&key);
                match a {
                    Analysis::Alg1 => {
                        let grid = engine::sine_grid(&project.settings.sine_sweep);
                        let r = self.alg1.entry(key).or_insert_with(|| Alg1Result {
                            points: vec![None; grid.len()],
                            grid,
                        });
                        for (index, (f, p)) in r.grid.iter().zip(&r.points).enumerate() {
                            if p.is_none() {
                                tasks.push(Task::Alg1 {
                                    key,
                                    variant: v.name.clone(),
                                    model: model.clone(),
                                    index,
                                    f_hz: *f,
                                });
                            }
                        }
                    }
                    Analysis::Noise => {
                        if !self.noise.contains_key(&key) {
                            tasks.push(Task::Noise {
                                key,
                                variant: v.name.clone(),
                                model: model.clone(),
                            });
                        }
                    }
                    Analysis::Bump => {
                        if !self.bump.contains_key(&key) {
                            tasks.push(Task::Bump {
                                key,
                                variant: v.name.clone(),
                                model: model.clone(),
                            });
                        }
                    }
                    // Algorithm 2 comes with the random-road test; the trade-off is below.
                    Analysis::Alg2 | Analysis::Tradeoff => {}
                }
            }
        }
        if tradeoff && let Some((key, vehicle, c, marks)) = tradeoff_inputs(project) {
            let r = self.tradeoff.entry(key).or_insert_with(|| TradeoffResult {
                vehicle: vehicle.name.clone(),
                energies: vec![None; c.len()],
                c,
                marks,
            });
            let vehicle = Arc::new(vehicle);
            for (index, (c, e)) in r.c.iter().zip(&r.energies).enumerate() {
                if e.is_none() {
                    tasks.push(Task::Tradeoff {
                        key,
                        vehicle: vehicle.clone(),
                        index,
                        c: *c,
                    });
                }
            }
        }
        (tasks, problems)
    }

    /// The trade-off result to show and whether it is stale.
    pub fn tradeoff_shown(&self, project: &Project) -> Option<(&TradeoffResult, bool)> {
        let key = tradeoff_inputs(project).map(|t| t.0);
        if let Some(k) = key
            && let Some(r) = self.tradeoff.get(&k)
            && r.energies.iter().any(|e| e.is_some())
        {
            return Some((r, false));
        }
        let r = self.tradeoff.get(&self.last_tradeoff?)?;
        Some((r, true))
    }

    pub fn tradeoff_fresh(&self, project: &Project) -> bool {
        tradeoff_inputs(project)
            .and_then(|t| self.tradeoff.get(&t.0))
            .is_some_and(|r| r.complete())
    }
}

/// The trade-off sweep is drawn for the reference variant's vehicle. The grid gets the
/// dampings of the chapter's landmarks added (c_min, c_nom, c_max), taken from the
/// project's variants, so they can be marked exactly on the curve.
/// Key, vehicle, dampings and named landmarks of a project's trade-off sweep.
type TradeoffInputs = (u64, Vehicle, Vec<f64>, Vec<(String, usize)>);

fn tradeoff_inputs(project: &Project) -> Option<TradeoffInputs> {
    let reference = project.reference_variant().or(project.variants.first())?;
    let vehicle = project.vehicle(&reference.vehicle)?.clone();
    let mut c = engine::tradeoff_grid(&project.settings);
    let mut landmarks: Vec<(String, f64)> = Vec::new();
    if let Damper::Passive { c } = reference.damper {
        landmarks.push(("c_nom".into(), c));
    }
    if let Some((lo, hi)) = project.variants.iter().find_map(|v| v.damper.bounds()) {
        landmarks.push(("c_min".into(), lo));
        landmarks.push(("c_max".into(), hi));
    }
    let mut marks = Vec::new();
    for (name, value) in landmarks {
        if value.is_finite() && value > 0.0 {
            marks.push((name, c.len()));
            c.push(value);
        }
    }
    // Exactly the sweep's inputs: the engine's trade-off key (vehicle without its name, the
    // reference damper, time step, sine grid, sweep, estimator, integrand, bands) and the
    // dampings swept here, landmarks included. Renames and time-test settings leave it.
    let index = project
        .variants
        .iter()
        .position(|v| v.name == reference.name)
        .unwrap_or(0);
    let base = crate::runner::cache_key(project, index, Analysis::Tradeoff);
    let text = format!("{base}|{}", ron::to_string(&c).unwrap_or_default());
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut h);
    Some((h.finish(), vehicle, c, marks))
}

/// Performance indexes of one variant against the reference (methods.md §6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Indexes {
    pub jc_freq: Option<f64>,
    pub jrh_freq: Option<f64>,
    pub jc_time: Option<f64>,
    pub jrh_time: Option<f64>,
    /// Some input changed since a result used here was computed.
    pub stale: bool,
}

impl Indexes {
    pub fn values(&self) -> [Option<f64>; 4] {
        [self.jc_freq, self.jrh_freq, self.jc_time, self.jrh_time]
    }
}

pub const INDEX_NAMES: [&str; 4] = ["J̃c (freq.)", "J̃rh (freq.)", "Jc (time)", "Jrh (time)"];

pub fn reference_index(project: &Project) -> Option<usize> {
    project
        .variants
        .iter()
        .position(|v| v.name == project.settings.reference)
}

pub fn indexes(results: &Results, project: &Project, index: usize) -> Indexes {
    let mut out = Indexes::default();
    let Some(r) = reference_index(project) else {
        return out;
    };
    let s = &project.settings;
    if let (Some((p, a)), Some((pr, b))) =
        (results.fr_any(project, index), results.fr_any(project, r))
    {
        let (ec, erh) = engine::frequency_energies(&p, s);
        let (ecr, erhr) = engine::frequency_energies(&pr, s);
        out.jc_freq = ratio(ec, ecr);
        out.jrh_freq = ratio(erh, erhr);
        out.stale |= a || b;
    }
    if let (Some((n, a)), Some((nr, b))) = (
        results.noise_any(project, index),
        results.noise_any(project, r),
    ) {
        out.jc_time = ratio(n.outcome.energy_zdd, nr.outcome.energy_zdd);
        out.jrh_time = ratio(n.outcome.energy_zdeft, nr.outcome.energy_zdeft);
        out.stale |= a || b;
    }
    out
}

/// Reference energies of the frequency indexes, for normalising the trade-off curve.
pub fn reference_energies(results: &Results, project: &Project) -> Option<(f64, f64)> {
    let r = reference_index(project)?;
    let (p, _) = results.fr_any(project, r)?;
    Some(engine::frequency_energies(&p, &project.settings))
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b > 0.0 && a.is_finite() && b.is_finite()).then(|| a / b)
}

pub fn checks(results: &Results, project: &Project, index: usize) -> Option<Vec<engine::Check>> {
    let v = project.variants.get(index)?;
    let vehicle = project.vehicle(&v.vehicle)?;
    let fr = results.fr_complete(project, index);
    let bump = results.bump_fresh(project, index).map(|b| &b.test.summary);
    let noise = results
        .noise_fresh(project, index)
        .map(|n| &n.outcome.test.summary);
    let times: Vec<&engine::TimeSummary> = bump.into_iter().chain(noise).collect();
    if fr.is_none() && times.is_empty() {
        return None;
    }
    Some(engine::checks(
        vehicle,
        &project.settings,
        fr.as_deref(),
        &times,
    ))
}
