//! Result keys: the hash of exactly the inputs a result depends on.

use super::kinds::RoadOf;
use crate::project::{Project, Settings, Variant, Vehicle};
use serde::{Deserialize, Serialize};

use super::kinds::ResultKind;
use crate::analysis::bound::{self, Window};
use crate::project::BoundTest;
use crate::project::study::StudyPoint;

/// The key of one stored result: its kind and the hash of exactly its inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ResultKey {
    pub kind: ResultKind,
    pub hash: u64,
}

pub use crate::fsutil::fnv1a;

pub(crate) fn anonymous(v: &Vehicle) -> Vehicle {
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
    if kind == ResultKind::Loops {
        // The damper alone: its vehicle and the time step take no part.
        let text = format!(
            "Loops|{}|{}",
            serde_json::to_string(&variant.damper).unwrap_or_default(),
            serde_json::to_string(&s.loops).unwrap_or_default()
        );
        return Some(ResultKey {
            kind,
            hash: fnv1a(text.as_bytes()),
        });
    }
    let vehicle = anonymous(vehicle);
    // The time tests' summaries read the comfort weighting and the low-load threshold.
    let ride = (s.ride.weighting, s.ride.low_load_fraction);
    let settings_part = match kind {
        ResultKind::Alg1 => serde_json::to_string(&(s.dt_s, &s.sine_sweep)),
        ResultKind::Noise => serde_json::to_string(&(s.dt_s, noise_inputs(s), ride)),
        ResultKind::Bump => serde_json::to_string(&(s.dt_s, &s.bump, ride)),
        ResultKind::Tradeoff | ResultKind::Plane | ResultKind::Bound | ResultKind::Loops => {
            return None;
        }
        ResultKind::Iso(j) => {
            // The test's name is a label: renaming it keeps the result.
            let t = s.iso_tests.get(j)?;
            let welch = (s.noise.welch_resolution_hz, s.noise.f_max_hz);
            match &t.profile {
                None => {
                    serde_json::to_string(&(s.dt_s, &t.road, t.duration_s, t.skip_s, welch, ride))
                }
                Some(_) => serde_json::to_string(&(
                    s.dt_s,
                    super::roads::test_identity(t, s),
                    t.skip_s,
                    welch,
                    ride,
                )),
            }
        }
    };
    // An ISO test's result is keyed by what it is, not by its place in the list: adding,
    // removing or moving tests keeps the others' results.
    let tag = match kind {
        ResultKind::Iso(_) => "Iso".to_string(),
        k => format!("{k:?}"),
    };
    let mut text = format!(
        "{tag}|{}|{}|{}",
        serde_json::to_string(&vehicle).unwrap_or_default(),
        serde_json::to_string(&variant.damper).unwrap_or_default(),
        settings_part.unwrap_or_default()
    );
    if vehicle.half().is_some() {
        // A half car also reads its rear damper and, on the time-defined roads, the
        // project's speed (an ISO 8608 road is driven at its own, already in the key; a
        // quarter car's keys stay what they were).
        let own_speed = match kind {
            ResultKind::Iso(_) => true,
            ResultKind::Noise => s.noise.iso_road.is_some(),
            _ => false,
        };
        let speed = if own_speed {
            String::new()
        } else {
            s.speed_m_s.to_string()
        };
        text.push_str(&format!(
            "|half|{}|{speed}",
            serde_json::to_string(&variant.rear_damper).unwrap_or_default(),
        ));
    }
    Some(ResultKey {
        kind,
        hash: fnv1a(text.as_bytes()),
    })
}

/// What the random-road test reads of `settings.noise`: with an ISO 8608 road, not the
/// shaped noise's level, corner and seed.
pub(crate) fn noise_inputs(s: &Settings) -> serde_json::Value {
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
pub(crate) fn tradeoff_variant(project: &Project) -> Option<usize> {
    reference_index(project).or((!project.variants.is_empty()).then_some(0))
}

/// A half car's passive sweep scales both dampers together: the rear damping is this
/// ratio of the front's, the swept variant's own when both its dampers are passive, else 1.
pub(crate) fn tradeoff_rear_ratio(v: &Variant) -> f64 {
    match (&v.damper, v.rear_damper.as_ref().unwrap_or(&v.damper)) {
        (crate::project::Damper::Passive { c: f }, crate::project::Damper::Passive { c: r })
            if *f > 0.0 =>
        {
            r / f
        }
        _ => 1.0,
    }
}

/// Key of the passive sweep: the swept vehicle (name excluded), the time step, the sine
/// grid and the sweep. The sweep stores Algorithm 1 points, not energies, so estimator,
/// integrand, bands and the reference damper (which only normalise it) leave it unchanged.
pub fn tradeoff_key(project: &Project) -> Option<ResultKey> {
    let s = &project.settings;
    let v = project.variants.get(tradeoff_variant(project)?)?;
    let vehicle = anonymous(project.vehicle(&v.vehicle)?);
    let mut text = format!(
        "Tradeoff|{}|{}",
        serde_json::to_string(&vehicle).unwrap_or_default(),
        serde_json::to_string(&(s.dt_s, &s.sine_sweep, &s.tradeoff)).unwrap_or_default()
    );
    if vehicle.half().is_some() {
        text.push_str(&format!("|{}|{}", tradeoff_rear_ratio(v), s.speed_m_s));
    }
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
    /// The simulator's step, s.
    pub dt: f64,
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
        dt: s.dt_s,
    })
}

impl Resolved<'_> {
    /// The optimisation's settings, the automatic coarsening resolved for the vehicle.
    pub fn options(&self) -> bound::Options {
        bound::Options::of(
            self.settings,
            &crate::model::Plant::new(self.vehicle),
            self.dt,
            self.c_max,
        )
    }
}

/// What both keys share: what generates the road (not the test's spectral settings), the
/// step and the window.
pub(crate) fn road_part(project: &Project, r: &Resolved) -> String {
    let s = &project.settings;
    let n = &s.noise;
    let road = match r.road {
        RoadOf::Noise => match &n.iso_road {
            None => serde_json::to_string(&(n.duration_s, n.rms_m, n.corner_hz, n.seed)),
            Some(road) => serde_json::to_string(&(n.duration_s, road)),
        },
        RoadOf::Iso(j) => match s.iso_tests.get(j) {
            Some(t) if t.profile.is_some() => {
                serde_json::to_string(&super::roads::test_identity(t, s))
            }
            t => serde_json::to_string(&t.map(|t| (&t.road, t.duration_s))),
        },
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
pub(crate) fn variant_part(project: &Project, i: usize) -> String {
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

/// What every weight of the bound reads: road, window, vehicle, range, the reference and
/// the optimisation settings (not the frontier's number of weights).
fn bound_base_text(project: &Project, r: &Resolved) -> String {
    let b = r.settings;
    format!(
        "Bound|{}|{}|{:?}|{}|{:?}",
        road_part(project, r),
        serde_json::to_string(&anonymous(r.vehicle)).unwrap_or_default(),
        (r.c_min, r.c_max),
        variant_part(project, r.reference),
        (
            b.max_iterations,
            b.tolerance,
            b.coarsening,
            b.fine_iterations
        )
    )
}

/// Key of the bound's frontier (its base and number of weights) and the base its points
/// are kept under: a weight's point is a pure function of the base and the weight
/// (`bound::anchor_of` makes the warm starts so), so every frontier on the same base
/// shares them.
pub(crate) fn bound_key_and_base(project: &Project, r: &Resolved) -> (ResultKey, u64) {
    let base = bound_base_text(project, r);
    let key = ResultKey {
        kind: ResultKind::Bound,
        hash: fnv1a(format!("{base}|{}", r.settings.frontier_points).as_bytes()),
    };
    (key, fnv1a(base.as_bytes()))
}

/// Key of the bound's frontier (`bound_key_and_base`).
pub fn bound_key(project: &Project) -> Option<ResultKey> {
    let r = resolve(project)?;
    Some(bound_key_and_base(project, &r).0)
}

/// The slot of weight `w` in the bound's result (a weight's own, the same in every frontier).
pub fn weight_slot(w: f64) -> usize {
    (w.clamp(0.0, 1.0) * 1e6).round() as usize
}

/// The kinds of result a study's points need.
pub(crate) fn point_kinds(study: &crate::project::Study) -> Vec<ResultKind> {
    let mut k = vec![ResultKind::Alg1];
    if study.time_indexes {
        k.push(ResultKind::Noise);
    }
    k
}

/// The points of every study that resolves, with the study's index.
pub(crate) fn all_points(project: &Project) -> Vec<(usize, Vec<StudyPoint>)> {
    project
        .studies
        .iter()
        .enumerate()
        .filter_map(|(k, st)| st.points(project).ok().map(|p| (k, p)))
        .collect()
}

/// Every result key the studies of `project` use (kept by the store's pruning).
pub(super) fn study_keys(project: &Project) -> Vec<u64> {
    let s = std::sync::Arc::new(project.settings.clone());
    let mut out = Vec::new();
    for (k, pts) in all_points(project) {
        for p in &pts {
            let s = p.settings(&s);
            for kind in point_kinds(&project.studies[k]) {
                out.extend(key_of(&s, &p.variant, &p.vehicle, kind).map(|k| k.hash));
            }
        }
    }
    out
}
