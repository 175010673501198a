//! Parameter studies in the pipeline: every point is planned as the variant it is (its
//! results keyed by its vehicle, damper and settings like any variant's, so a point and a
//! separate variant with the same values share them), and assembled into index-versus-
//! parameter tables normalised by the project's reference.

use super::*;
use crate::project::study::{Parameter, StudyPoint};

/// One point of a study, assembled.
#[derive(Clone, Debug, Default)]
pub struct StudyPointResult {
    /// The value of each axis (SI).
    pub values: Vec<f64>,
    /// Position along each axis.
    pub at: Vec<usize>,
    /// `J̃c`, `J̃rh` (and `Jc`, `Jrh` when the study runs the random road) against the
    /// project's reference.
    pub indexes: Indexes,
    /// Failures of the point's jobs.
    pub errors: Vec<String>,
}

/// A study's results, points in the study's order (the last axis fastest).
#[derive(Clone, Debug, Default)]
pub struct StudyResults {
    pub name: String,
    /// The base variant.
    pub variant: String,
    /// The swept parameters.
    pub parameters: Vec<Parameter>,
    /// The values of each axis.
    pub axes: Vec<Vec<f64>>,
    /// Whether each axis is log-spaced.
    pub log: Vec<bool>,
    pub points: Vec<StudyPointResult>,
    /// The point of lowest `w·J̃c + (1 − w)·J̃rh` among those computed.
    pub best: Option<usize>,
    pub comfort_weight: f64,
    pub time_indexes: bool,
    /// Points whose frequency indexes are in.
    pub done: usize,
    /// Why the study has no points (its variant is missing, …).
    pub problem: Option<String>,
}

impl StudyResults {
    /// `w·J̃c + (1 − w)·J̃rh` of point `i`.
    pub fn score(&self, i: usize) -> Option<f64> {
        let x = &self.points.get(i)?.indexes;
        let w = self.comfort_weight;
        Some(w * x.jt_comfort? + (1.0 - w) * x.jt_roadholding?)
    }

    pub fn complete(&self) -> bool {
        self.problem.is_none() && self.done == self.points.len()
    }
}

/// A study's points with the keys of their results, or why it has none.
pub(super) type Placed = Result<Vec<PlacedPoint>, String>;

/// One point as the assembly reads it.
#[derive(Debug)]
pub(super) struct PlacedPoint {
    values: Vec<f64>,
    at: Vec<usize>,
    alg1: Option<ResultKey>,
    noise: Option<ResultKey>,
}

/// The points of `st` and their keys, from the store's cache when nothing they depend on
/// changed.
fn placed(project: &Project, st: &crate::project::Study, store: &ResultStore) -> Arc<Placed> {
    let s = &project.settings;
    let base = project.variant(&st.variant);
    let vehicle = base.and_then(|v| project.vehicle(&v.vehicle));
    let text = serde_json::to_string(&(st, base, vehicle, s)).unwrap_or_default();
    let hash = fnv1a(text.as_bytes());
    let mut cache = store.study_points.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = cache.get(&hash) {
        return p.clone();
    }
    let placed: Placed = st.points(project).map(|points| {
        points
            .into_iter()
            .map(|p| PlacedPoint {
                alg1: key_of(s, &p.variant, &p.vehicle, ResultKind::Alg1),
                noise: st
                    .time_indexes
                    .then(|| key_of(s, &p.variant, &p.vehicle, ResultKind::Noise))
                    .flatten(),
                values: p.values,
                at: p.at,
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

/// The kinds of result a study's points need.
fn point_kinds(study: &crate::project::Study) -> Vec<ResultKind> {
    let mut k = vec![ResultKind::Alg1];
    if study.time_indexes {
        k.push(ResultKind::Noise);
    }
    k
}

/// The points of every study that resolves, with the study's index.
fn all_points(project: &Project) -> Vec<(usize, Vec<StudyPoint>)> {
    project
        .studies
        .iter()
        .enumerate()
        .filter_map(|(k, st)| st.points(project).ok().map(|p| (k, p)))
        .collect()
}

/// Plan every study point (and the reference's results the indexes are normalised by,
/// when the request includes the reference: a caller leaves out variants that may not run,
/// and the studies then stay without indexes).
pub(super) fn plan_studies(
    project: &Project,
    request: &Request,
    s: &Arc<Settings>,
    store: &mut ResultStore,
    seen: &mut HashSet<(ResultKey, usize)>,
    out: &mut Plan,
) {
    let points = all_points(project);
    if points.is_empty() {
        return;
    }
    if let Some(ri) = reference_index(project).filter(|ri| request.variants.contains(ri)) {
        let mut groups = vec![(ResultKind::Alg1, Analysis::Study)];
        if points.iter().any(|(k, _)| project.studies[*k].time_indexes) {
            groups.push((ResultKind::Noise, Analysis::Study));
        }
        plan_variant(project, ri, &groups, s, store, seen, out);
    }
    for (k, pts) in &points {
        let groups: Vec<(ResultKind, Analysis)> = point_kinds(&project.studies[*k])
            .into_iter()
            .map(|kind| (kind, Analysis::Study))
            .collect();
        for p in pts {
            plan_variant_on(&p.variant, &p.vehicle, &groups, s, store, seen, out);
        }
    }
}

/// The integration steps of every study point (the reference's own results are counted
/// with the variants).
pub(super) fn estimate_studies(project: &Project) -> f64 {
    let s = &project.settings;
    let grid = analysis::sine_grid(&s.sine_sweep);
    let time_steps = (s.noise.duration_s / s.dt_s).round().max(0.0);
    let mut steps = 0.0;
    for (k, pts) in all_points(project) {
        let time = project.studies[k].time_indexes;
        for p in &pts {
            if let Ok(m) = Model::on_vehicle(&p.variant, &p.vehicle) {
                steps += grid
                    .iter()
                    .map(|&f| analysis::alg1::cost_steps(&m, s, f) as f64)
                    .sum::<f64>();
            }
            if time {
                steps += time_steps;
            }
        }
    }
    steps
}

/// The results of every study of `project`. `reference`: the reference's complete
/// Algorithm 1 and random-road energies.
pub(super) fn assemble_studies(
    project: &Project,
    store: &ResultStore,
    reference_freq: Option<(f64, f64)>,
    reference_time: Option<(f64, f64)>,
    time_energies: &dyn Fn(&NoiseOutcome) -> (f64, f64),
) -> Vec<StudyResults> {
    let s = &project.settings;
    project
        .studies
        .iter()
        .map(|st| {
            let mut r = StudyResults {
                name: st.name.clone(),
                variant: st.variant.clone(),
                parameters: st.parameters().into_iter().flatten().collect(),
                axes: st.axes.iter().map(|a| a.values.values()).collect(),
                log: st.axes.iter().map(|a| a.values.is_log()).collect(),
                comfort_weight: st.comfort_weight,
                time_indexes: st.time_indexes,
                ..StudyResults::default()
            };
            let placed = placed(project, st, store);
            let points = match placed.as_ref() {
                Ok(p) => p,
                Err(e) => {
                    r.problem = Some(e.clone());
                    return r;
                }
            };
            for p in points {
                let mut pr = StudyPointResult {
                    values: p.values.clone(),
                    at: p.at.clone(),
                    ..StudyPointResult::default()
                };
                let key = |kind| match kind {
                    ResultKind::Alg1 => p.alg1,
                    _ => p.noise,
                };
                if let Some(k) = key(ResultKind::Alg1)
                    && let Some(c) = store.alg1.get(&k.hash)
                    && c.complete()
                {
                    let (ec, erh) = analysis::frequency_energies(&c.available(), s);
                    pr.indexes.jt_comfort = ratio(Some(ec), reference_freq.map(|e| e.0));
                    pr.indexes.jt_roadholding = ratio(Some(erh), reference_freq.map(|e| e.1));
                }
                if st.time_indexes
                    && let Some(k) = key(ResultKind::Noise)
                    && let Some(o) = store.noise.get(&k.hash)
                {
                    let (ec, erh) = time_energies(o);
                    pr.indexes.j_comfort = ratio(Some(ec), reference_time.map(|e| e.0));
                    pr.indexes.j_roadholding = ratio(Some(erh), reference_time.map(|e| e.1));
                }
                for kind in point_kinds(st) {
                    if let Some(k) = key(kind)
                        && let Some(e) = store.errors.get(&k)
                    {
                        pr.errors.push(e.clone());
                    }
                }
                r.points.push(pr);
            }
            r.done = r
                .points
                .iter()
                .filter(|p| p.indexes.jt_comfort.is_some() && p.indexes.jt_roadholding.is_some())
                .count();
            r.best = (0..r.points.len())
                .filter_map(|i| r.score(i).map(|x| (i, x)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i);
            r
        })
        .collect()
}

/// Every result key the studies of `project` use (kept by the store's pruning).
pub(super) fn study_keys(project: &Project) -> Vec<u64> {
    let s = &project.settings;
    let mut out = Vec::new();
    for (k, pts) in all_points(project) {
        for p in &pts {
            for kind in point_kinds(&project.studies[k]) {
                out.extend(key_of(s, &p.variant, &p.vehicle, kind).map(|k| k.hash));
            }
        }
    }
    out
}
