//! The optimal bound and the plane of the time indexes it is placed on (ride.md §4), in the
//! pipeline: what the project asks for, the result keys, the jobs and the assembly.
//!
//! The plane is its own result: the passive sweep and every variant driven by the bound's
//! road and summed over the bound's window (so every point, the bound's included, is on the
//! same road and window, normalised by the same reference). It takes one simulation per
//! point; the bound takes one optimisation per weight, keyed only by what it depends on
//! (editing a causal law re-places that law, not the bound).

use std::sync::atomic::AtomicU64;

use super::*;
use crate::analysis::bound::{self, BoundPoint, Sums, Window};
use crate::project::BoundTest;

/// The bound's settings resolved against the project.
pub struct Resolved<'a> {
    pub settings: &'a crate::project::OptimalBound,
    /// The variant whose vehicle and range the bound has.
    pub variant: usize,
    pub vehicle: &'a Vehicle,
    pub c_min: f64,
    pub c_max: f64,
    pub reference: usize,
    pub road: RoadOf,
    /// Integration steps of the test's record.
    pub steps: usize,
    pub window: Window,
    /// "random road", "bump", "ISO 8608 'class C'".
    pub label: String,
}

/// The variant whose vehicle and `[c_min, c_max]` the bound has: the named one, else the
/// first ideal semi-active variant (not an MR damper: the bound assumes `F = c·żdef`).
pub fn bound_variant(project: &Project) -> Option<usize> {
    let b = project.settings.optimal_bound.as_ref()?;
    if b.variant.is_empty() {
        project
            .variants
            .iter()
            .position(|v| v.damper.ideal_bounds().is_some())
    } else {
        project.variants.iter().position(|v| v.name == b.variant)
    }
}

/// `None` when the project asks for no bound or its settings do not resolve (the
/// validation says why).
pub fn resolve(project: &Project) -> Option<Resolved<'_>> {
    let s = &project.settings;
    let settings = s.optimal_bound.as_ref()?;
    let variant = bound_variant(project)?;
    let v = &project.variants[variant];
    let (c_min, c_max) = v.damper.ideal_bounds()?;
    let vehicle = project.vehicle(&v.vehicle)?;
    let reference = reference_index(project)?;
    let (road, duration, skip, label) = match &settings.test {
        BoundTest::RandomRoad => (
            RoadOf::Noise,
            s.noise.duration_s,
            Some(s.noise.skip_s),
            "random road".to_string(),
        ),
        BoundTest::Bump => (RoadOf::Bump, s.bump.duration_s, None, "bump".to_string()),
        BoundTest::Iso(name) => {
            let j = s.iso_tests.iter().position(|t| &t.name == name)?;
            let t = &s.iso_tests[j];
            (
                RoadOf::Iso(j),
                t.duration_s,
                Some(t.skip_s),
                format!("ISO 8608 '{name}'"),
            )
        }
    };
    let steps = (duration / s.dt_s).round() as usize;
    let window = match skip {
        Some(skip) => Window::broadband(steps, s.dt_s, skip)?,
        None => Window::whole(steps)?,
    };
    Some(Resolved {
        settings,
        variant,
        vehicle,
        c_min,
        c_max,
        reference,
        road,
        steps,
        window,
        label,
    })
}

impl Resolved<'_> {
    /// The optimisation's stopping settings.
    pub fn options(&self) -> bound::Options {
        bound::Options {
            max_iterations: self.settings.max_iterations,
            tolerance: self.settings.tolerance,
        }
    }
}

/// What both keys share: what generates the road (not the test's spectral settings), the
/// step and the window.
fn road_part(project: &Project, r: &Resolved) -> String {
    let s = &project.settings;
    let n = &s.noise;
    let road = match r.road {
        RoadOf::Noise => match &n.iso_road {
            None => serde_json::to_string(&(n.duration_s, n.rms_m, n.corner_hz, n.seed)),
            Some(road) => serde_json::to_string(&(n.duration_s, road)),
        },
        RoadOf::Iso(j) => {
            serde_json::to_string(&s.iso_tests.get(j).map(|t| (&t.road, t.duration_s)))
        }
        RoadOf::Bump => serde_json::to_string(&s.bump),
    };
    format!(
        "{:?}|{}|{}|{}|{}",
        r.road,
        s.dt_s,
        road.unwrap_or_default(),
        r.window.first,
        r.window.last
    )
}

/// The (vehicle, damper) of variant `i`, names excluded.
fn variant_part(project: &Project, i: usize) -> String {
    let v = &project.variants[i];
    serde_json::to_string(&(project.vehicle(&v.vehicle).map(anonymous), &v.damper))
        .unwrap_or_default()
}

/// The hash a variant's point of the plane is kept under: its vehicle and damper (a point
/// is a pure function of them on a given plane, so renaming, moving or adding variants keeps
/// it, and editing one variant re-places only that one).
pub fn variant_hash(project: &Project, i: usize) -> u64 {
    fnv1a(variant_part(project, i).as_bytes())
}

/// Key of the time-index plane: road, window and the passive sweep's vehicle and grid (the
/// variants' points are kept in it by [`variant_hash`]).
pub fn plane_key(project: &Project) -> Option<ResultKey> {
    let r = resolve(project)?;
    let text = format!(
        "Plane|{}|{}|{}",
        road_part(project, &r),
        serde_json::to_string(&anonymous(r.vehicle)).unwrap_or_default(),
        serde_json::to_string(&project.settings.tradeoff).unwrap_or_default(),
    );
    Some(ResultKey {
        kind: ResultKind::Plane,
        hash: fnv1a(text.as_bytes()),
    })
}

/// Key of the bound: road, window, vehicle, range, the reference and the optimisation
/// settings.
pub fn bound_key(project: &Project) -> Option<ResultKey> {
    let r = resolve(project)?;
    let b = r.settings;
    let text = format!(
        "Bound|{}|{}|{:?}|{}|{:?}",
        road_part(project, &r),
        serde_json::to_string(&anonymous(r.vehicle)).unwrap_or_default(),
        (r.c_min, r.c_max),
        variant_part(project, r.reference),
        (b.frontier_points, b.max_iterations, b.tolerance)
    );
    Some(ResultKey {
        kind: ResultKind::Bound,
        hash: fnv1a(text.as_bytes()),
    })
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
    fn new(c: Vec<f64>) -> PlaneSet {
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

/// The bound's points being filled in, one per weight.
#[derive(Clone, Debug)]
pub struct BoundSet {
    pub weights: Vec<f64>,
    pub points: Vec<Option<Arc<BoundPoint>>>,
}

impl BoundSet {
    pub fn complete(&self) -> bool {
        self.points.iter().all(Option::is_some)
    }

    pub fn done(&self) -> usize {
        self.points.iter().filter(|s| s.is_some()).count()
    }
}

/// The order the bound's weights start in: the named bounds (balanced first), then the
/// rest of the frontier.
fn start_order(weights: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..weights.len()).collect();
    let rank = |w: f64| match bound::name_of(w) {
        Some(_) if w == 0.5 => 0,
        Some(_) => 1,
        None => 2,
    };
    order.sort_by_key(|&i| rank(weights[i]));
    order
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
    let (Some(r), Some(plane), Some(bkey)) =
        (resolve(project), plane_key(project), bound_key(project))
    else {
        return;
    };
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
    let set = store.bound.entry(bkey.hash).or_insert_with(|| {
        let weights = bound::weights(r.settings.frontier_points);
        BoundSet {
            points: vec![None; weights.len()],
            weights,
        }
    });
    for slot in start_order(&set.weights) {
        if set.points[slot].is_some() {
            continue;
        }
        out.jobs.push(job(
            bkey,
            bound::expected_steps(r.steps, &options),
            Work::BoundPoint {
                setup: setup.clone(),
                road: r.road,
                weight: set.weights[slot],
                slot,
                progress: Arc::new(AtomicU64::new(0)),
            },
        ));
    }
}

/// The integration steps of the plane and the bound (the bound at its iteration limit).
pub(super) fn estimate_bound(project: &Project) -> f64 {
    let Some(r) = resolve(project) else {
        return 0.0;
    };
    let options = r.options();
    // An MR variant's steps count their sub-steps.
    let variant_steps: f64 = project
        .variants
        .iter()
        .map(|v| Model::new(project, v).map_or(1.0, |m| m.work_per_step(project.settings.dt_s)))
        .sum();
    let plane_points = project.settings.tradeoff.points as f64 + variant_steps;
    let weights = bound::weights(r.settings.frontier_points).len();
    r.steps as f64 * plane_points + weights as f64 * bound::cost_steps(r.steps, &options)
}

/// A point of the time-index plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanePoint {
    /// Passive damping, N·s/m (for the sweep's points).
    pub c: f64,
    pub j_comfort: f64,
    pub j_roadholding: f64,
}

/// The assembled plane of the time indexes with the optimal bound.
#[derive(Clone, Debug, Default)]
pub struct TimePlane {
    /// The road: "random road", "bump", "ISO 8608 'class C'".
    pub test: String,
    /// The window every point is summed over, s.
    pub window_s: (f64, f64),
    /// The bound's variant (whose vehicle and range it has), its vehicle and range.
    pub bound_variant: String,
    pub vehicle: String,
    pub c_min: f64,
    pub c_max: f64,
    /// The passive sweep on the bound's vehicle, damping rising.
    pub passive: Vec<PlanePoint>,
    /// Every variant's point, project order (`None` until simulated).
    pub variants: Vec<Option<PlanePoint>>,
    /// Variants whose point is their last one while a new one is computed.
    pub stale_variants: Vec<bool>,
    /// The bound's points computed so far, weight rising.
    pub bound: Vec<Arc<BoundPoint>>,
    /// Weights the bound is computed for.
    pub weights: usize,
    pub stale: bool,
    pub complete: bool,
    pub errors: Vec<String>,
}

impl TimePlane {
    /// The named bound of weight `w`, if computed.
    pub fn named(&self, w: f64) -> Option<&BoundPoint> {
        self.bound.iter().find(|p| p.weight == w).map(|p| &**p)
    }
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
        store.bound.get(&h).is_some_and(|b| b.done() > 0)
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
            complete &= !st && set.complete();
            out.weights = set.weights.len();
            out.bound = set.points.iter().flatten().cloned().collect();
            out.bound.sort_by(|a, b| a.weight.total_cmp(&b.weight));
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

/// Run a plane point: `(Σ z̈², Σ zdeft²)` of the model on the bound's road and window.
pub(super) fn run_plane_point(
    model: &Model,
    road: &analysis::bound::BoundRoad,
    window: Window,
    cancel: &AtomicBool,
) -> Result<Sums, SimError> {
    window.fits(road)?;
    let (zdd, zdeft) = bound::energies(model, road, window, cancel)?;
    Ok(Sums { zdd, zdeft })
}

/// Run one weight of the bound.
pub(super) fn run_bound_point(
    setup: &bound::Setup,
    road: &analysis::bound::BoundRoad,
    weight: f64,
    cancel: &AtomicBool,
    progress: &AtomicU64,
) -> Result<BoundPoint, SimError> {
    setup.window.fits(road)?;
    bound::bound_point(setup, road, weight, cancel, progress)
}
