//! The result store: job outputs collected by result key.

use super::keys::key_of;
use crate::analysis::linear::LinearAnalytics;
use crate::analysis::{self, FrPoint, NoiseOutcome, TimeTest};
use crate::pipeline::keys::bound_key;
use crate::pipeline::keys::plane_key;
use crate::pipeline::keys::study_keys;
use crate::pipeline::keys::variant_hash;
use crate::project::{Project, Variant};
use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};

use super::jobs::{JobError, JobOutput, Output};
use super::keys::{ResultKey, anonymous, fnv1a, tradeoff_key, variant_key};
use super::kinds::{ResultKind, variant_kinds};
use crate::analysis::bound::{BoundPoint, Sums};

/// An Algorithm 1 curve being filled in.
#[derive(Clone, Debug)]
pub struct Curve {
    pub grid: Vec<f64>,
    pub points: Vec<Option<FrPoint>>,
    /// A half car's other corner and pitch, by point.
    pub half: Vec<Option<analysis::HalfFr>>,
    /// Its run was cancelled before it completed: not drawn (an older complete curve is,
    /// as stale) until it is planned again.
    pub abandoned: bool,
}

impl Curve {
    pub(crate) fn new(grid: Vec<f64>) -> Curve {
        Curve {
            points: vec![None; grid.len()],
            half: vec![None; grid.len()],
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

    /// A half car's other corner and pitch at the computed points, in frequency order
    /// (`None` unless every computed point has them).
    pub fn available_half(&self) -> Option<Vec<analysis::HalfFr>> {
        self.points
            .iter()
            .zip(&self.half)
            .filter(|(p, _)| p.is_some())
            .map(|(_, h)| *h)
            .collect()
    }
}

/// A passive sweep being filled in: Algorithm 1 points per damping.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub c: Vec<f64>,
    pub points: Vec<Option<Arc<[FrPoint]>>>,
}

impl Sweep {
    pub(crate) fn new(c: Vec<f64>) -> Sweep {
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
    pub loops: HashMap<u64, Arc<crate::mr::DamperLoops>>,
    pub iso: HashMap<u64, Arc<NoiseOutcome>>,
    pub tradeoff: HashMap<u64, Sweep>,
    pub plane: HashMap<u64, PlaneSet>,
    /// The frontiers asked for, by bound key (weights and the base their points are kept
    /// under).
    pub bound: HashMap<u64, BoundSet>,
    /// The bound's points by base (`keys::bound_key_and_base`:
    /// everything a weight's optimisation reads but the weight) and weight (its bits):
    /// shared by every frontier on that base, so a changed number of weights or a cancelled
    /// run keeps every weight finished.
    pub bound_points: HashMap<u64, std::collections::BTreeMap<u64, Arc<BoundPoint>>>,
    pub errors: HashMap<ResultKey, String>,
    /// The linear model's modes and transfer functions per vehicle and damper (a pure
    /// function of them, computed on first use by the assembly).
    pub(crate) linear: Arc<Mutex<HashMap<u64, Arc<LinearAnalytics>>>>,
    /// Each study's points and their result keys, by a hash of everything they depend on
    /// (the assembly runs on every batch of results; expanding thousands of points each
    /// time would cost milliseconds).
    pub(crate) study_points: Arc<Mutex<HashMap<u64, Arc<Placed>>>>,
    /// Last result that could be shown, per variant name and kind.
    /// (The kind is [`shown_as`]'s: an ISO test's by its name.)
    pub(crate) last_shown: HashMap<(String, String), u64>,
    /// Last complete Algorithm 1 curve per variant name (for the indexes).
    pub(crate) last_complete: HashMap<String, u64>,
    /// Last sweep that could be shown.
    pub(crate) last_sweep: Option<u64>,
    /// Last time-index plane and bound that could be shown.
    pub(crate) last_plane: Option<u64>,
    pub(crate) last_bound: Option<u64>,
    /// Last point of each variant name on the time-index plane (its variant hash).
    pub(crate) last_plane_points: HashMap<String, u64>,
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
            Output::Alg1Point { slot, point, half } => {
                let Some(c) = self.alg1.get_mut(&h) else {
                    return;
                };
                if let Some(p) = c.points.get_mut(slot) {
                    *p = Some(point);
                }
                if let Some(x) = c.half.get_mut(slot) {
                    *x = half.map(|h| *h);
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
            Output::Loops(l) => {
                self.loops.insert(h, l);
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
            Output::BoundPoint { base, points, .. } => {
                let kept = self.bound_points.entry(base).or_default();
                for (_, point) in points {
                    kept.insert(point.weight.to_bits(), point);
                }
                if self.bound.contains_key(&h) {
                    self.last_bound = Some(h);
                }
            }
        }
    }

    /// The linear analytics of `variant` (computed once per vehicle, damper and range).
    pub(crate) fn linear_of(
        &self,
        project: &Project,
        variant: &Variant,
    ) -> Option<Arc<LinearAnalytics>> {
        let vehicle = project.vehicle(&variant.vehicle)?;
        let sweep = &project.settings.sine_sweep;
        let mut text = format!(
            "{}|{}|{:?}",
            serde_json::to_string(&anonymous(vehicle)).unwrap_or_default(),
            serde_json::to_string(&variant.damper).unwrap_or_default(),
            (sweep.f_min_hz, sweep.f_max_hz)
        );
        if vehicle.half().is_some() {
            text.push_str(&format!(
                "|{}|{}",
                serde_json::to_string(&variant.rear_damper).unwrap_or_default(),
                project.settings.speed_m_s
            ));
        }
        let key = fnv1a(text.as_bytes());
        let mut cache = self.linear.lock().unwrap_or_else(|e| e.into_inner());
        Some(
            cache
                .entry(key)
                .or_insert_with(|| {
                    Arc::new(analysis::linear::linear_analytics(
                        vehicle,
                        &variant.damper,
                        variant.rear_damper.as_ref(),
                        sweep,
                        project.settings.speed_m_s,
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
    pub(crate) fn is_complete(&self, key: ResultKey) -> bool {
        match key.kind {
            ResultKind::Alg1 => self.alg1.get(&key.hash).is_some_and(Curve::complete),
            ResultKind::Noise => self.noise.contains_key(&key.hash),
            ResultKind::Bump => self.bump.contains_key(&key.hash),
            ResultKind::Loops => self.loops.contains_key(&key.hash),
            ResultKind::Iso(_) => self.iso.contains_key(&key.hash),
            ResultKind::Tradeoff => self.tradeoff.get(&key.hash).is_some_and(Sweep::complete),
            ResultKind::Plane => self.plane.get(&key.hash).is_some_and(PlaneSet::complete),
            ResultKind::Bound => self
                .bound
                .get(&key.hash)
                .is_some_and(|set| set.done(self) == set.weights.len()),
        }
    }

    /// Whether the result `key` can be drawn (an Algorithm 1 curve after its coarse pass).
    pub(crate) fn showable(&self, key: ResultKey) -> bool {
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
            for k in variant_kinds(project).chain([ResultKind::Loops]) {
                used.extend(variant_key(project, i, k).map(|k| k.hash));
            }
        }
        used.extend(tradeoff_key(project).map(|k| k.hash));
        used.extend(study_keys(project));
        if self.noise.len() > keep {
            self.noise.retain(|k, _| used.contains(k));
        }
        if self.bump.len() > keep {
            self.bump.retain(|k, _| used.contains(k));
        }
        if self.loops.len() > keep {
            self.loops.retain(|k, _| used.contains(k));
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
        // A bound is a minute of work: only the current and the last shown are kept (their
        // points, and the frontiers of the same bases).
        if self.bound.len() > 2 {
            self.bound.retain(|k, _| used.contains(k));
        }
        let bases: HashSet<u64> = self
            .bound
            .iter()
            .filter(|(k, _)| used.contains(k))
            .map(|(_, set)| set.base)
            .collect();
        if self.bound_points.len() > 2 {
            self.bound_points.retain(|b, _| bases.contains(b));
        }
    }

    /// The key to show for `kind` of variant `i`: the current inputs' result when it can be
    /// drawn, else the last one shown under the variant's name (stale).
    pub(crate) fn shown_key(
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
pub(crate) fn shown_as(project: &Project, kind: ResultKind) -> String {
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

/// The plane's points being filled in: the passive sweep's by slot, the variants' by
/// [`variant_hash`].
#[derive(Clone, Debug)]
pub struct PlaneSet {
    pub c: Vec<f64>,
    pub passive: Vec<Option<Sums>>,
    pub variants: HashMap<u64, Sums>,
}

impl PlaneSet {
    pub(crate) fn new(c: Vec<f64>) -> PlaneSet {
        PlaneSet {
            passive: vec![None; c.len()],
            c,
            variants: HashMap::new(),
        }
    }

    /// The passive sweep is in (the variants' points depend on the project).
    pub fn complete(&self) -> bool {
        self.passive.iter().all(Option::is_some)
    }

    pub fn done(&self) -> usize {
        self.passive.iter().filter(|s| s.is_some()).count() + self.variants.len()
    }

    /// Forget the points of variants no longer in `project` once there are many.
    pub(super) fn prune(&mut self, project: &Project) {
        let n = project.variants.len();
        if self.variants.len() > 4 * n.max(16) {
            let keep: HashSet<u64> = (0..n).map(|i| variant_hash(project, i)).collect();
            self.variants.retain(|h, _| keep.contains(h));
        }
    }
}

/// A frontier asked for: its weights, ascending, and the base its points are kept under
/// in [`ResultStore::bound_points`].
#[derive(Clone, Debug)]
pub struct BoundSet {
    pub weights: Vec<f64>,
    pub base: u64,
}

impl BoundSet {
    /// The point of weight `w`, when computed.
    pub fn point(&self, store: &ResultStore, w: f64) -> Option<Arc<BoundPoint>> {
        store
            .bound_points
            .get(&self.base)?
            .get(&w.to_bits())
            .cloned()
    }

    /// The frontier's points computed so far, weight rising.
    pub fn points(&self, store: &ResultStore) -> Vec<Arc<BoundPoint>> {
        self.weights
            .iter()
            .filter_map(|&w| self.point(store, w))
            .collect()
    }

    /// How many of the frontier's weights are computed.
    pub fn done(&self, store: &ResultStore) -> usize {
        self.weights
            .iter()
            .filter(|&&w| self.point(store, w).is_some())
            .count()
    }
}

/// A study's points with the keys of their results, or why it has none.
pub(super) type Placed = Result<Vec<PlacedPoint>, String>;

/// One point as the assembly reads it.
#[derive(Debug)]
pub(crate) struct PlacedPoint {
    pub(crate) values: Vec<f64>,
    pub(crate) at: Vec<usize>,
    pub(crate) alg1: Option<ResultKey>,
    pub(crate) noise: Option<ResultKey>,
}

/// The points of `st` and their keys, from the store's cache when nothing they depend on
/// changed.
pub(crate) fn placed(
    project: &Project,
    st: &crate::project::Study,
    store: &ResultStore,
) -> Arc<Placed> {
    let s = &project.settings;
    let base = project.variant(&st.variant);
    let vehicle = base.and_then(|v| project.vehicle(&v.vehicle));
    let text = serde_json::to_string(&(st, base, vehicle, s)).unwrap_or_default();
    let hash = fnv1a(text.as_bytes());
    let mut cache = store.study_points.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = cache.get(&hash) {
        return p.clone();
    }
    let shared = Arc::new(s.clone());
    let placed: Placed = st.points(project).map(|points| {
        points
            .into_iter()
            .map(|p| {
                let s = p.settings(&shared);
                PlacedPoint {
                    alg1: key_of(&s, &p.variant, &p.vehicle, ResultKind::Alg1),
                    noise: st
                        .time_indexes
                        .then(|| key_of(&s, &p.variant, &p.vehicle, ResultKind::Noise))
                        .flatten(),
                    values: p.values,
                    at: p.at,
                }
            })
            .collect()
    });
    if cache.len() > 4 * project.studies.len() + 16 {
        cache.clear();
    }
    let placed = Arc::new(placed);
    cache.insert(hash, placed.clone());
    placed
}
