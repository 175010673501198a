//! Planning: which jobs a request needs, given what the store already holds.

use crate::analysis;
use crate::model::Plant;
use crate::pipeline::keys::all_points;
use crate::pipeline::keys::plane_key;
use crate::pipeline::keys::point_kinds;
use crate::pipeline::keys::resolve;
use crate::pipeline::keys::variant_hash;
use crate::pipeline::keys::{bound_key_and_base, weight_slot};
use crate::pipeline::store::BoundSet;
use crate::pipeline::store::PlaneSet;
use crate::project::{Project, Settings, Variant, Vehicle};
use crate::sim::Model;
use std::collections::HashSet;
use std::sync::Arc;

use super::jobs::{Job, Work};
use super::keys::{ResultKey, key_of, reference_index, tradeoff_key, tradeoff_variant};
use super::kinds::{Analysis, ResultKind};
use super::store::{Curve, ResultStore, Sweep};
use crate::analysis::bound::{self};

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
        if want(Analysis::Loops) {
            groups.push((ResultKind::Loops, Analysis::Loops));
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
        let rear_ratio = super::keys::tradeoff_rear_ratio(&project.variants[vi]);
        let model_cost = |c: f64| {
            let m = Model::passive_on("trade-off", &vehicle, c, rear_ratio);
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
                        rear_ratio,
                        slot,
                    },
                    settings: s.clone(),
                });
            }
        }
    }
    if want(Analysis::Study) {
        plan_studies(project, request, &s, store, &mut seen, &mut out);
    }
    // The bound last: its optimisations take tens of seconds each.
    if want(Analysis::Bound) {
        plan_bound(project, &request.variants, &s, store, &mut out);
    }
    out
}

/// The jobs of variant `i` for `groups` (result kind, analysis planned for). The model is
/// built only when a job needs it.
pub(crate) fn plan_variant(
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
pub(crate) fn plan_variant_on(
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
                        Work::Iso {
                            model,
                            test,
                            profile_hash: s
                                .iso_tests
                                .get(test)
                                .and_then(|t| t.profile.as_ref())
                                .and_then(|p| crate::profile::content_hash(p, &s.base_dir).ok()),
                        },
                    ),
                    _ => (s.noise.duration_s, Work::Noise { model }),
                };
                out.jobs
                    .push(job(work, duration / s.dt_s.max(1e-12) * per_step));
            }
            ResultKind::Loops => {
                if store.is_complete(key) || !seen.insert((key, 0)) {
                    continue;
                }
                let cost =
                    crate::mr::loops_cost_steps(&v.damper, s.loops.f_hz, s.loops.amplitude_m);
                let damper = Arc::new(v.damper.clone());
                out.jobs.push(job(Work::Loops { damper }, cost));
            }
            ResultKind::Tradeoff | ResultKind::Plane | ResultKind::Bound => {}
        }
    }
}

/// The jobs of the plane and of the bound that `store` lacks.
///
/// Only the variants of `variants` are simulated on the plane (the others are left out of
/// this run, as everywhere: the caller leaves out variants that may not run); the bound
/// needs its variant and the reference among them.
pub(super) fn plan_bound(
    project: &Project,
    variants: &[usize],
    s: &Arc<Settings>,
    store: &mut ResultStore,
    out: &mut Plan,
) {
    let (Some(r), Some(plane)) = (resolve(project), plane_key(project)) else {
        return;
    };
    let (bkey, base) = bound_key_and_base(project, &r);
    // A re-planned result reports only this run's failures.
    store.errors.remove(&plane);
    store.errors.remove(&bkey);
    let job = |key: ResultKey, cost_steps: f64, work: Work| Job {
        key,
        variant: None,
        group: Analysis::Bound,
        cost_steps,
        work,
        settings: s.clone(),
    };
    let steps = r.steps as f64;
    out.needed.insert(plane);
    let set = store
        .plane
        .entry(plane.hash)
        .or_insert_with(|| PlaneSet::new(analysis::tradeoff_grid(s)));
    let n_passive = set.c.len();
    let plane_job = |model: Model, slot: usize, variant: Option<u64>| {
        job(
            plane,
            steps * model.work_per_step(s.dt_s),
            Work::PlanePoint {
                model: Arc::new(model),
                road: r.road,
                window: r.window,
                slot,
                variant,
            },
        )
    };
    for slot in 0..n_passive {
        if set.passive[slot].is_none() {
            let c = set.c[slot];
            let model = Model::passive(&format!("passive c = {c:.0}"), Plant::new(r.vehicle), c);
            out.jobs.push(plane_job(model, slot, None));
        }
    }
    // Variants with the same vehicle and damper share one point.
    let mut planned = HashSet::new();
    for &i in variants {
        let h = variant_hash(project, i);
        if set.variants.contains_key(&h) || !planned.insert(h) {
            continue;
        }
        let v = &project.variants[i];
        match Model::new(project, v) {
            Ok(m) => out.jobs.push(Job {
                // Named, so the store remembers the variant's last point (shown stale
                // while a new one is computed).
                variant: Some(v.name.as_str().into()),
                ..plane_job(m, n_passive + i, Some(h))
            }),
            Err(e) => out.problems.push(format!("{}: {e}", v.name)),
        }
    }
    if !(variants.contains(&r.variant) && variants.contains(&r.reference)) {
        return;
    }
    out.needed.insert(bkey);
    let reference = match Model::new(project, &project.variants[r.reference]) {
        Ok(m) => m,
        Err(e) => {
            out.problems.push(format!("optimal bound: {e}"));
            return;
        }
    };
    let options = r.options();
    let setup = Arc::new(bound::Setup {
        plant: Plant::new(r.vehicle),
        c_min: r.c_min,
        c_max: r.c_max,
        reference,
        window: r.window,
        options,
    });
    let weights = bound::weights(r.settings.frontier_points);
    store.bound.insert(
        bkey.hash,
        BoundSet {
            weights: weights.clone(),
            base,
        },
    );
    let kept = store.bound_points.get(&base);
    let known = |w: f64| kept.and_then(|k| k.get(&w.to_bits())).cloned();
    // Each group's weights start from its anchor (solved first in the group's job when it
    // is not kept); a weight kept is never solved again.
    for (a, members) in bound::groups(&weights, options.warm_starts()) {
        let anchor = known(a);
        let todo: Vec<f64> = members
            .iter()
            .copied()
            .filter(|&w| known(w).is_none())
            .collect();
        if todo.is_empty() {
            continue;
        }
        let chain: Vec<(usize, f64)> = todo.iter().map(|&w| (weight_slot(w), w)).collect();
        out.jobs.push(job(
            bkey,
            chain.len() as f64 * bound::expected_steps(r.steps, &options),
            Work::BoundPoint {
                setup: setup.clone(),
                road: r.road,
                slot: chain[0].0,
                chain,
                base,
                anchor,
                progress: Arc::new(bound::GroupProgress::default()),
            },
        ));
    }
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
            let s = p.settings(s);
            plan_variant_on(&p.variant, &p.vehicle, &groups, &s, store, seen, out);
        }
    }
}
