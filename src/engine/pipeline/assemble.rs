//! Assembly: the store turned into everything derived (indexes against the reference, checks, the trade-off curve with its landmarks).

use crate::analysis::indexes::ratio;
use crate::analysis::{self, Indexes, NoiseOutcome, TradeoffPoint};
use crate::pipeline::jobs::PlanePoint;
use crate::pipeline::keys::bound_key;
use crate::pipeline::keys::plane_key;
use crate::pipeline::keys::point_kinds;
use crate::pipeline::keys::resolve;
use crate::pipeline::keys::variant_hash;
use crate::pipeline::results::StudyPointResult;
use crate::pipeline::results::StudyResults;
use crate::pipeline::results::TimePlane;
use crate::pipeline::store::placed;
use crate::project::{Damper, Project};

use super::keys::{reference_index, tradeoff_key, tradeoff_variant, variant_key};
use super::kinds::{ResultKind, variant_kinds};
use super::results::{Landmark, RunResults, TradeoffCurve, VariantResults};
use super::store::ResultStore;
use crate::analysis::bound::{self, Sums};

/// `[front, rear]` of a half car's reported corner's value and its other corner's, the
/// reported corner being `reported` (`halfcar::FRONT` or `REAR`).
fn by_axle(reported_value: f64, other_value: f64, reported: usize) -> [f64; 2] {
    if reported == crate::halfcar::REAR {
        [other_value, reported_value]
    } else {
        [reported_value, other_value]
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
    // The tire deflection's Algorithm 1 energy per axle (front, rear) and whether the
    // variant is a half car: a quarter car's one corner stands for both axles.
    let mut axles: Vec<Option<([f64; 2], bool, bool)>> = vec![None; n];
    // The same of the random-road test.
    let mut time_axles: Vec<Option<([f64; 2], bool, bool)>> = vec![None; n];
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
            r.alg1_half = c.available_half().filter(|h| !h.is_empty());
            r.alg1_stale = stale;
            r.alg1_complete = !stale && c.complete();
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Noise)
            && let Some(o) = store.noise.get(&key.hash)
        {
            r.noise = Some(o.clone());
            r.noise_stale = stale;
            time[i] = Some((time_energies(o), stale));
            let e = o.energy_zdeft;
            // By the corner the result is of (a stale one may report the other).
            time_axles[i] = match (&o.other, o.test.corner) {
                (Some(other), Some(reported)) => {
                    Some((by_axle(e, other.energy_zdeft, reported), stale, true))
                }
                (None, None) => Some(([e, e], stale, false)),
                _ => None,
            };
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Bump)
            && let Some(t) = store.bump.get(&key.hash)
        {
            r.bump = Some(t.clone());
            r.bump_stale = stale;
        }
        if let Some((key, stale)) = store.shown_key(project, i, ResultKind::Loops)
            && let Some(l) = store.loops.get(&key.hash)
        {
            r.loops = Some(l.clone());
            r.loops_stale = stale;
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
            let points = c.available();
            let e = analysis::frequency_energies(&points, s);
            freq[i] = Some((e, stale));
            // By the corner the curve is of (a stale one may report the other).
            let half = project
                .vehicle(&v.vehicle)
                .is_some_and(|x| x.half().is_some());
            axles[i] = match (c.available_half().filter(|x| !x.is_empty()), half) {
                (Some(extra), true) => {
                    let other: Vec<_> = extra.iter().map(|x| x.other).collect();
                    let e_other = analysis::frequency_energies(&other, s).1;
                    let reported = 1 - extra[0].corner.min(1);
                    Some((by_axle(e.1, e_other, reported), stale, true))
                }
                (None, false) => Some(([e.1, e.1], stale, false)),
                _ => None,
            };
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
            // A half car's road holding per axle and both axles together, each against
            // the reference's same axle (a quarter-car reference's one corner for both).
            let mut per_axle = |a: &[Option<([f64; 2], bool, bool)>]| match (a[i], a[ri]) {
                (Some((e, sa, true)), Some((b, sb, _))) => {
                    stale |= sa || sb;
                    Some([
                        ratio(Some(e[0]), Some(b[0])),
                        ratio(Some(e[1]), Some(b[1])),
                        ratio(Some(e[0] + e[1]), Some(b[0] + b[1])),
                    ])
                }
                _ => None,
            };
            let (frequency, time) = (per_axle(&axles), per_axle(&time_axles));
            if frequency.is_some() || time.is_some() {
                r.half_roadholding = Some(super::results::AxleIndexes {
                    frequency: frequency.unwrap_or_default(),
                    time: time.unwrap_or_default(),
                });
            }
            r.indexes_stale = stale;
        }
        out.tradeoff = assemble_tradeoff(project, store, ri, &freq);
    }
    if let Some(key) = tradeoff_key(project)
        && let Some(e) = store.errors.get(&key)
    {
        out.tradeoff_errors.push(e.clone());
    }
    out.bound = assemble_bound(project, store);
    let current = |e: &[Energies]| reference.and_then(|ri| e[ri]).filter(|x| !x.1).map(|x| x.0);
    out.studies = assemble_studies(
        project,
        store,
        current(&freq),
        current(&time),
        &time_energies,
    );
    out
}

pub(crate) fn assemble_tradeoff(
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

/// The plane and the bound as far as they are computed (the current inputs' or, failing
/// that, the last shown, marked stale).
pub(super) fn assemble_bound(project: &Project, store: &ResultStore) -> Option<TimePlane> {
    let r = resolve(project)?;
    let (plane_key, bound_key) = (plane_key(project)?, bound_key(project)?);
    let pick = |current: u64, last: Option<u64>, done: &dyn Fn(u64) -> bool| {
        if done(current) {
            Some((current, false))
        } else {
            last.filter(|h| done(*h)).map(|h| (h, true))
        }
    };
    let plane = pick(plane_key.hash, store.last_plane, &|h| {
        store.plane.get(&h).is_some_and(|p| p.done() > 0)
    });
    let bound = pick(bound_key.hash, store.last_bound, &|h| {
        store.bound.get(&h).is_some_and(|b| b.done(store) > 0)
    });
    let n = project.variants.len();
    let mut out = TimePlane {
        test: r.label.clone(),
        window_s: r.window.span_s(project.settings.dt_s),
        bound_variant: project.variants[r.variant].name.clone(),
        vehicle: project.variants[r.variant].vehicle.clone(),
        c_min: r.c_min,
        c_max: r.c_max,
        variants: vec![None; n],
        stale_variants: vec![false; n],
        weights: bound::weights(r.settings.frontier_points).len(),
        ..TimePlane::default()
    };
    let mut stale = false;
    let mut complete = true;
    match plane.and_then(|(h, st)| Some((store.plane.get(&h)?, st))) {
        Some((set, st)) => {
            stale |= st;
            complete &= !st && set.complete();
            // The reference's sums normalise every point. A variant whose new point is not
            // in yet shows its last one, stale.
            let current = |i: usize| set.variants.get(&variant_hash(project, i)).copied();
            complete &= (0..n).all(|i| current(i).is_some());
            let sums_of = |i: usize| {
                current(i).map(|s| (s, false)).or_else(|| {
                    let last = store.last_plane_points.get(&project.variants[i].name)?;
                    set.variants.get(last).map(|s| (*s, true))
                })
            };
            let reference = sums_of(r.reference).map(|(s, st)| {
                stale |= st;
                s
            });
            let point = |c: f64, s: Option<Sums>| {
                let (s, re) = (s?, reference?);
                Some(PlanePoint {
                    c,
                    j_comfort: ratio(Some(s.zdd), Some(re.zdd))?,
                    j_roadholding: ratio(Some(s.zdeft), Some(re.zdeft))?,
                })
            };
            out.passive = set
                .c
                .iter()
                .zip(&set.passive)
                .filter_map(|(c, s)| point(*c, *s))
                .collect();
            out.passive.sort_by(|a, b| a.c.total_cmp(&b.c));
            for (i, slot) in out.variants.iter_mut().enumerate() {
                let c = match project.variants[i].damper {
                    Damper::Passive { c } => c,
                    Damper::SemiActive { .. } => f64::NAN,
                };
                let s = sums_of(i);
                out.stale_variants[i] = s.is_some_and(|(_, st)| st);
                *slot = point(c, s.map(|(s, _)| s));
            }
        }
        None => complete = false,
    }
    match bound.and_then(|(h, st)| Some((store.bound.get(&h)?, st))) {
        Some((set, st)) => {
            stale |= st;
            out.weights = set.weights.len();
            out.bound = set.points(store);
            complete &= !st && out.bound.len() == set.weights.len();
        }
        None => complete = false,
    }
    out.stale = stale;
    out.complete = complete;
    for key in [plane_key, bound_key] {
        if let Some(e) = store.errors.get(&key) {
            out.errors.push(e.clone());
        }
    }
    Some(out)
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
