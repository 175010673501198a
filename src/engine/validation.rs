//! Validation of a project before any run: every problem at once, each naming its field.
//!
//! Loading a file never validates (the GUI opens invalid-but-parseable projects so that the
//! user can fix them); every run validates first. [`validate`] never stops at the first
//! problem: it returns all of them, each with the path of the offending field
//! (`vehicles[0].m_body_kg`, `variants[3].damper.c_min`, `settings.sine_sweep.points`) and a
//! sentence giving the allowed range and the value found.
//!
//! Every numeric test is written so that NaN fails it (`!(x > 0.0)` rather than `x <= 0.0`).
//! Limits that depend on the time step are only checked once `settings.dt_s` itself is valid
//! (positive and fine enough for the fastest mode), so that a bad `dt_s` gives one message
//! instead of a cascade.

use crate::project::fields::{Owner, RoadAt};
use crate::project::study;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

use crate::project::document::{
    BoundTest, BumpTest, ControlLaw, Damper, FORMAT_VERSION, IsoRoad, IsoTest, MrDamper, MrModel,
    NoiseTest, OptimalBound, Project, RoadClass, Settings, SineSweep, TradeoffSweep, Variant,
    Vehicle,
};
use crate::project::fields::{Field, FieldPath, Range, num};

use crate::project::ValidationIssue;
use crate::project::limits::*;

/// Read, parse and validate a project file: every validation problem is listed in
/// [`ProjectError::Invalid`](crate::project::ProjectError::Invalid).
pub fn load_and_validate_file(path: &Path) -> Result<Project, crate::project::ProjectError> {
    let project = crate::project::load_file(path)?;
    check(project, &path.display().to_string())
}

/// Parse and validate a project text (see [`load_and_validate_file`]).
pub fn load_and_validate_str(
    text: &str,
    origin: &str,
) -> Result<Project, crate::project::ProjectError> {
    let project = crate::project::load_str(text, origin)?;
    check(project, origin)
}

/// [`load_and_validate_str`] of a project whose relative paths start from `base` (a
/// project read back from a shard file, which names the folder its run started from).
pub fn load_and_validate_str_at(
    text: &str,
    origin: &str,
    base: crate::project::BaseDir,
) -> Result<Project, crate::project::ProjectError> {
    let mut project = crate::project::load_str(text, origin)?;
    project.settings.base_dir = base;
    check(project, origin)
}

fn check(project: Project, origin: &str) -> Result<Project, crate::project::ProjectError> {
    let issues = validate(&project);
    if issues.is_empty() {
        Ok(project)
    } else {
        Err(crate::project::ProjectError::Invalid {
            origin: origin.to_string(),
            issues,
        })
    }
}

/// All problems of `project`; empty when it can be run.
pub fn validate(project: &Project) -> Vec<ValidationIssue> {
    let mut c = Checker::default();

    if project.version != FORMAT_VERSION {
        c.push(
            "version",
            format!(
                "must be {FORMAT_VERSION} (the format this program writes), got {}",
                project.version
            ),
        );
    }

    check_text(&mut c, "name", &project.name, MAX_NAME_CHARS * 2);
    check_text(
        &mut c,
        "description",
        &project.description,
        MAX_DESCRIPTION_CHARS,
    );

    // Vehicles.
    if project.vehicles.is_empty() {
        c.push("vehicles", "a project needs at least one vehicle, got none");
    }
    if project.vehicles.len() > MAX_VEHICLES {
        c.push(
            "vehicles",
            format!(
                "a project may have at most {MAX_VEHICLES} vehicles, got {}",
                project.vehicles.len()
            ),
        );
    }
    let mut vehicle_index: HashMap<&str, usize> = HashMap::new();
    for (i, v) in project.vehicles.iter().enumerate() {
        let p = format!("vehicles[{i}]");
        check_vehicle(&mut c, i, v);
        check_text(
            &mut c,
            &format!("{p}.description"),
            &v.description,
            MAX_DESCRIPTION_CHARS,
        );
        if !check_name(&mut c, &format!("{p}.name"), &v.name, "a vehicle") {
            // Reported; a bad name takes no part in the uniqueness check.
        } else if let Some(first) = vehicle_index.get(v.name.as_str()) {
            c.push(
                format!("{p}.name"),
                format!(
                    "vehicle names must be unique: \"{}\" is already the name of vehicles[{first}]",
                    v.name
                ),
            );
        } else {
            vehicle_index.insert(v.name.as_str(), i);
        }
    }

    // The time step first: the variant checks that depend on it need it valid.
    let mut used_vehicles: Vec<usize> = project
        .variants
        .iter()
        .filter_map(|var| vehicle_index.get(var.vehicle.as_str()).copied())
        .collect();
    used_vehicles.sort_unstable();
    used_vehicles.dedup();
    let used: Vec<(usize, &Vehicle)> = used_vehicles
        .iter()
        .filter_map(|&i| project.vehicles.get(i).map(|v| (i, v)))
        .collect();
    let dt_check = check_dt(&project.settings, &used);
    let dt = dt_check.as_ref().ok().copied();

    // Variants.
    if project.variants.is_empty() {
        c.push("variants", "a project needs at least one variant, got none");
    }
    if project.variants.len() > MAX_VARIANTS {
        c.push(
            "variants",
            format!(
                "a project may have at most {MAX_VARIANTS} variants, got {}",
                project.variants.len()
            ),
        );
    }
    let mut variant_index: HashMap<&str, usize> = HashMap::new();
    for (i, var) in project.variants.iter().enumerate() {
        let p = format!("variants[{i}]");
        if !check_name(&mut c, &format!("{p}.name"), &var.name, "a variant") {
            // Reported; a bad name takes no part in the uniqueness check.
        } else if let Some(first) = variant_index.get(var.name.as_str()) {
            c.push(
                format!("{p}.name"),
                format!(
                    "variant names must be unique: \"{}\" is already the name of variants[{first}]",
                    var.name
                ),
            );
        } else {
            variant_index.insert(var.name.as_str(), i);
        }
        let vehicle = match vehicle_index.get(var.vehicle.as_str()) {
            Some(&vi) => project.vehicles.get(vi),
            None => {
                c.push(
                    format!("{p}.vehicle"),
                    format!(
                        "must name one of the project's vehicles ({}), got \"{}\"",
                        name_list(project.vehicles.iter().map(|v| v.name.as_str())),
                        shown(&var.vehicle)
                    ),
                );
                None
            }
        };
        check_variant(&mut c, i, var, vehicle, dt);
    }

    // Settings.
    let s = &project.settings;
    if s.reference.is_empty() {
        c.push(
            "settings.reference",
            format!(
                "must name the reference variant ({}), got an empty name",
                name_list(project.variants.iter().map(|v| v.name.as_str()))
            ),
        );
    } else if !variant_index.contains_key(s.reference.as_str()) {
        c.push(
            "settings.reference",
            format!(
                "must name one of the project's variants ({}), got \"{}\"",
                name_list(project.variants.iter().map(|v| v.name.as_str())),
                shown(&s.reference)
            ),
        );
    }
    check_settings(&mut c, s, &used, dt_check);
    check_delays(&mut c, project, &used);
    if let Some(b) = &s.optimal_bound {
        check_optimal_bound(&mut c, project, b, dt);
    }
    check_studies(&mut c, project);

    c.issues
}

/// The parameter studies: names, base variants, axes and values, and every point as the
/// variant it is (each point is validated like a variant of its own, so a study never
/// runs a value a separate variant could not have).
fn check_studies(c: &mut Checker, project: &Project) {
    use crate::project::StudyValues;
    use crate::project::study::{MAX_AXIS_POINTS, MAX_STUDIES, MAX_TOTAL_STUDY_POINTS, Parameter};
    if project.studies.len() > MAX_STUDIES {
        c.push(
            "studies",
            format!(
                "a project may have at most {MAX_STUDIES} studies, got {}",
                project.studies.len()
            ),
        );
        return;
    }
    let mut names: HashMap<&str, usize> = HashMap::new();
    let mut total = 0usize;
    for (k, study) in project.studies.iter().enumerate() {
        let p = format!("studies[{k}]");
        if check_name(c, &format!("{p}.name"), &study.name, "a study") {
            if let Some(first) = names.get(study.name.as_str()) {
                c.push(
                    format!("{p}.name"),
                    format!(
                        "study names must be unique: \"{}\" is already the name of \
                         studies[{first}]",
                        study.name
                    ),
                );
            } else {
                names.insert(study.name.as_str(), k);
            }
        }
        if let Some(message) = out_of_range(
            study.comfort_weight,
            Range::closed(0.0, 1.0),
            "",
            " (the best point minimises w·J̃c + (1 − w)·J̃rh)",
        ) {
            c.push(format!("{p}.comfort_weight"), message);
        }
        let Some(base) = project.variant(&study.variant) else {
            c.push(
                format!("{p}.variant"),
                format!(
                    "must name one of the project's variants ({}), got \"{}\"",
                    name_list(project.variants.iter().map(|v| v.name.as_str())),
                    shown(&study.variant)
                ),
            );
            continue;
        };
        if study.axes.is_empty() || study.axes.len() > 2 {
            c.push(
                format!("{p}.axes"),
                format!(
                    "a study has one axis (curves) or two (a map), got {}",
                    study.axes.len()
                ),
            );
            continue;
        }
        let mut ok = true;
        let mut seen: Vec<Parameter> = Vec::new();
        for (a, axis) in study.axes.iter().enumerate() {
            let pa = format!("{p}.axes[{a}]");
            let allowed = || {
                let list: Vec<String> = Parameter::all_for(base, project.vehicle(&base.vehicle))
                    .iter()
                    .map(|x| x.path())
                    .collect();
                list.join(", ")
            };
            match Parameter::parse(&axis.parameter) {
                Some(param)
                    if Parameter::all_for(base, project.vehicle(&base.vehicle))
                        .contains(&param) =>
                {
                    if seen.contains(&param) {
                        c.push(
                            format!("{pa}.parameter"),
                            "the two axes must sweep different parameters",
                        );
                        ok = false;
                    }
                    seen.push(param);
                }
                _ => {
                    c.push(
                        format!("{pa}.parameter"),
                        format!(
                            "must be a parameter of the variant '{}' or its vehicle ({}), \
                             got \"{}\"",
                            base.name,
                            allowed(),
                            shown(&axis.parameter)
                        ),
                    );
                    ok = false;
                }
            }
            let pv = format!("{pa}.values");
            let count_ok = |n: usize| (1..=MAX_AXIS_POINTS).contains(&n);
            match &axis.values {
                StudyValues::List(v) => {
                    if !count_ok(v.len()) {
                        c.push(
                            pv.clone(),
                            format!(
                                "a list needs 1 to {MAX_AXIS_POINTS} values, got {}",
                                v.len()
                            ),
                        );
                        ok = false;
                    } else if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                        c.push(pv.clone(), format!("every value must be finite, got {bad}"));
                        ok = false;
                    }
                }
                StudyValues::Linear { from, to, points }
                | StudyValues::Log { from, to, points } => {
                    if !count_ok(*points) {
                        c.push(
                            format!("{pv}.points"),
                            format!("must be in [1, {MAX_AXIS_POINTS}], got {points}"),
                        );
                        ok = false;
                    }
                    let log = axis.values.is_log();
                    for (name, x) in [("from", *from), ("to", *to)] {
                        if !x.is_finite() || (log && x <= 0.0) {
                            c.push(
                                format!("{pv}.{name}"),
                                format!(
                                    "must be a finite number{}, got {x}",
                                    if log { " above 0 (a log range)" } else { "" }
                                ),
                            );
                            ok = false;
                        }
                    }
                }
            }
        }
        if !ok {
            continue;
        }
        let n = study.len();
        if n > study::MAX_STUDY_POINTS {
            c.push(
                format!("{p}.axes"),
                format!(
                    "a study has at most {} points (the product of its axes' lengths), got {n}",
                    study::MAX_STUDY_POINTS
                ),
            );
            continue;
        }
        total += n;
        if total > MAX_TOTAL_STUDY_POINTS {
            // Every study past the limit is refused (none of them runs unchecked).
            c.push(
                format!("{p}.axes"),
                format!(
                    "all studies together have at most {MAX_TOTAL_STUDY_POINTS} points, \
                     got {total} up to this one"
                ),
            );
            continue;
        }
        let points = match study.points(project) {
            Ok(points) => points,
            Err(e) => {
                c.push(format!("{p}.axes"), e);
                continue;
            }
        };
        // Each point as a project of its own: its variant on its vehicle with the
        // project's settings. The first point that fails is reported, at the axis whose
        // parameter the message is about.
        let params = study.parameters();
        for point in &points {
            let mut variant = point.variant.clone();
            variant.name = base.name.clone();
            let probe = Project {
                version: FORMAT_VERSION,
                name: String::new(),
                description: String::new(),
                vehicles: vec![point.vehicle.clone()],
                variants: vec![variant],
                settings: Settings {
                    reference: base.name.clone(),
                    optimal_bound: None,
                    speed_m_s: point.speed_m_s.unwrap_or(project.settings.speed_m_s),
                    ..project.settings.clone()
                },
                studies: Vec::new(),
            };
            // The point's own problems, and any the project itself does not have (a time
            // step too coarse for the point's vehicle is reported at `settings.dt_s`).
            let issue = validate(&probe).into_iter().find(|i| {
                i.path.starts_with("variants[0]")
                    || i.path.starts_with("vehicles[0]")
                    || !c
                        .issues
                        .iter()
                        .any(|x| x.path == i.path && x.message == i.message)
            });
            if let Some(issue) = issue {
                let axis = params
                    .iter()
                    .position(|q| {
                        q.is_some_and(|q| issue.field.is_some_and(|f| f.field == q.field))
                    })
                    .unwrap_or(0);
                let at: Vec<String> = params
                    .iter()
                    .zip(&point.values)
                    .map(|(q, v)| {
                        format!("{} = {}", q.map_or(String::new(), |q| q.path()), num(*v))
                    })
                    .collect();
                let what = issue
                    .path
                    .split_once("].")
                    .map_or(issue.path.as_str(), |(_, rest)| rest);
                c.push(
                    format!("{p}.axes[{axis}].values"),
                    format!("at {}: {what}: {}", at.join(", "), issue.message),
                );
                break;
            }
        }
    }
}

/// The optimal bound: its test, its variant (semi-active, on a linear vehicle), its window
/// and size, the optimisation settings.
fn check_optimal_bound(c: &mut Checker, project: &Project, b: &OptimalBound, dt: Option<f64>) {
    let s = &project.settings;
    let p = "settings.optimal_bound";
    let frontier = FieldPath::settings(Field::BoundFrontierPoints);
    if c.int(frontier, b.frontier_points as u64) && b.frontier_points == 1 {
        c.at(
            frontier,
            "must be 0 (only the comfort, balanced and road-holding bounds) or at least 2 \
             (weights evenly spaced over [0, 1], both ends included), got 1",
        );
    }
    c.int(
        FieldPath::settings(Field::BoundMaxIterations),
        b.max_iterations as u64,
    );
    c.num(FieldPath::settings(Field::BoundTolerance), b.tolerance);
    let coarsening = FieldPath::settings(Field::BoundCoarsening);
    let coarsening_ok = c.int(coarsening, b.coarsening as u64);
    c.int(
        FieldPath::settings(Field::BoundFineIterations),
        b.fine_iterations as u64,
    );
    // The bound assumes the ideal damper `F = c·żdef`: not an MR variant.
    let semi_active = || {
        name_list(
            project
                .variants
                .iter()
                .filter(|v| v.damper.ideal_bounds().is_some())
                .map(|v| v.name.as_str()),
        )
    };
    let variant = if b.variant.is_empty() {
        let v = project
            .variants
            .iter()
            .find(|v| v.damper.ideal_bounds().is_some());
        if v.is_none() {
            c.push(
                format!("{p}.variant"),
                "the bound takes its vehicle and [c_min, c_max] from an ideal semi-active \
                 variant (not an MR damper), and the project has none",
            );
        }
        v
    } else {
        match project.variant(&b.variant) {
            Some(v) if v.damper.ideal_bounds().is_some() => Some(v),
            Some(v) if v.damper.mr().is_some() => {
                c.push(
                    format!("{p}.variant"),
                    format!(
                        "must name an ideal semi-active variant ({}), or be empty for the \
                         first one; \"{}\" has an MR damper, and the bound assumes the ideal \
                         damper F = c·żdef",
                        semi_active(),
                        shown(&b.variant)
                    ),
                );
                None
            }
            Some(_) => {
                c.push(
                    format!("{p}.variant"),
                    format!(
                        "must name a semi-active variant ({}), or be empty for the first one; \
                         \"{}\" is passive",
                        semi_active(),
                        shown(&b.variant)
                    ),
                );
                None
            }
            None => {
                c.push(
                    format!("{p}.variant"),
                    format!(
                        "must name a semi-active variant ({}), or be empty for the first one; \
                         got \"{}\"",
                        semi_active(),
                        shown(&b.variant)
                    ),
                );
                None
            }
        }
    };
    if let Some(v) = project.variants.iter().find(|v| {
        project
            .vehicle(&v.vehicle)
            .is_some_and(|x| x.half().is_some())
    }) {
        c.push(
            p.to_string(),
            format!(
                "the optimal bound and its time-index plane are computed on quarter cars, but \
                 variant '{}' is on the half car '{}'; remove the bound (None) or the half-car \
                 variants",
                shown(&v.name),
                shown(&v.vehicle)
            ),
        );
    }
    if let Some(v) = variant
        && let Some(vehicle) = project.vehicle(&v.vehicle)
        && (vehicle.end_stop_n_per_m.is_some() || vehicle.tire_lift_off)
    {
        c.push(
            format!("{p}.variant"),
            format!(
                "the bound is computed on the linear quarter car, but vehicle '{}' of variant \
                 '{}' has {}; choose a variant on a linear vehicle",
                shown(&vehicle.name),
                shown(&v.name),
                if vehicle.tire_lift_off {
                    "tire lift-off"
                } else {
                    "end-stops"
                }
            ),
        );
    }
    let (duration, skip) = match &b.test {
        BoundTest::RandomRoad => (s.noise.duration_s, Some(s.noise.skip_s)),
        BoundTest::Bump => (s.bump.duration_s, None),
        BoundTest::Iso(name) => match s.iso_tests.iter().find(|t| &t.name == name) {
            Some(t) => (t.duration_s, Some(t.skip_s)),
            None => {
                c.push(
                    format!("{p}.test"),
                    format!(
                        "Iso(name) must name one of the ISO 8608 tests ({}), got \"{}\"",
                        name_list(s.iso_tests.iter().map(|t| t.name.as_str())),
                        shown(name)
                    ),
                );
                return;
            }
        },
    };
    let Some(dt) = dt else {
        return;
    };
    if !(duration.is_finite() && duration > 0.0) {
        return;
    }
    let steps = (duration / dt).round();
    if steps > MAX_BOUND_STEPS {
        c.push(
            format!("{p}.test"),
            format!(
                "the bound optimises one coefficient per step and keeps about 11 numbers per \
                 step: its test may last at most {MAX_BOUND_STEPS:.0} steps ({:.1} s at this \
                 dt), this one has {steps:.0}; shorten the test or use a larger dt_s",
                MAX_BOUND_STEPS * dt
            ),
        );
    }
    if coarsening_ok
        && b.coarsening > 1
        && let Some(v) = variant
        && let Some((_, c_max)) = v.damper.ideal_bounds()
        && let Some(vehicle) = project.vehicle(&v.vehicle)
        && vehicle.half().is_none()
    {
        use crate::analysis::bound::{MIN_STEPS_PER_WHEEL_HOP, auto_coarsening, most_coarsening};
        let plant = crate::model::Plant::new(vehicle);
        let most = most_coarsening(&plant, dt, c_max, MIN_STEPS_PER_WHEEL_HOP);
        if b.coarsening > most {
            c.at(
                coarsening,
                format!(
                    "must leave at least {MIN_STEPS_PER_WHEEL_HOP} coarse steps per wheel-hop \
                     period and resolve c_max = {} N·s/m as dt_s must: vehicle \"{}\" has its \
                     wheel hop at {} Hz, so at dt_s = {dt:?} s the coarsening may be at most \
                     {most} (0: automatic, {} here), got {}",
                    num(c_max),
                    shown(&vehicle.name),
                    num(plant.wheel_hop_hz()),
                    auto_coarsening(&plant, dt, c_max),
                    b.coarsening
                ),
            );
        }
    }
    if let Some(skip) = skip {
        let start = skip.max(BOUND_END_MARGIN_S);
        let end = duration - BOUND_END_MARGIN_S;
        if end - start < MIN_BOUND_WINDOW_S {
            c.push(
                format!("{p}.test"),
                format!(
                    "the bound's cost leaves out the skipped transient (at least {m} s) and the \
                     last {m} s of the record, so the test must last at least \
                     {:.1} s for a window of {MIN_BOUND_WINDOW_S} s; it lasts {duration} s",
                    start + BOUND_END_MARGIN_S + MIN_BOUND_WINDOW_S,
                    m = BOUND_END_MARGIN_S
                ),
            );
        }
    }
}

/// `settings.dt_s` when it is a usable step: positive, and small enough for the fastest mode
/// of every vehicle in use (`used`); otherwise the issue to report.
fn check_dt(s: &Settings, used: &[(usize, &Vehicle)]) -> Result<f64, ValidationIssue> {
    let mut c = Checker::default();
    let at = FieldPath::settings(Field::DtS);
    if !c.num(at, s.dt_s) {
        return Err(c.issues.remove(0));
    }
    let dt = s.dt_s;
    let limit = used
        .iter()
        .filter(|(_, v)| vehicle_ok(v))
        .map(|&(i, v)| (i, v, max_dt_for_vehicle(v)))
        .min_by(|a, b| a.2.total_cmp(&b.2));
    match limit {
        Some((i, v, max_dt)) if dt > max_dt => Err(ValidationIssue::at(
            at,
            format!(
                "is too large for the fastest mode: vehicle \"{}\" (vehicles[{i}]) has its \
                 wheel mode at {} Hz, so dt_s must be <= {} s ({} steps per period), got {:?}",
                v.name,
                num(fastest_mode_hz(v)),
                num(max_dt),
                num(STEPS_PER_FAST_PERIOD),
                dt
            ),
        )),
        _ => Ok(dt),
    }
}

fn check_vehicle(c: &mut Checker, i: usize, v: &Vehicle) {
    let at = |f| FieldPath::vehicle(i, f);
    c.num(at(Field::MBody), v.m_body_kg);
    c.num(at(Field::MWheel), v.m_wheel_kg);
    c.num(at(Field::KSpring), v.k_spring_n_per_m);
    c.num(at(Field::KTire), v.k_tire_n_per_m);
    c.num(at(Field::StrokeMin), v.stroke_min_m);
    c.num(at(Field::StrokeMax), v.stroke_max_m);
    if let Some(k_es) = v.end_stop_n_per_m {
        c.num(at(Field::EndStop), k_es);
    }
    if let Some(h) = v.half() {
        c.num(at(Field::PitchInertia), h.pitch_inertia_kg_m2);
        let a_ok = c.num(at(Field::AxleA), h.a_m);
        let b_ok = c.num(at(Field::AxleB), h.b_m);
        if c.num(at(Field::SeatX), h.seat_x_m)
            && a_ok
            && b_ok
            && !(-h.b_m..=h.a_m).contains(&h.seat_x_m)
        {
            c.at(
                at(Field::SeatX),
                format!(
                    "must lie within the wheelbase, from −b = {} m to a = {} m, got {:?}",
                    num(-h.b_m),
                    num(h.a_m),
                    h.seat_x_m
                ),
            );
        }
        let r = &h.rear;
        c.num(at(Field::RearMWheel), r.m_wheel_kg);
        c.num(at(Field::RearKSpring), r.k_spring_n_per_m);
        c.num(at(Field::RearKTire), r.k_tire_n_per_m);
        c.num(at(Field::RearStrokeMin), r.stroke_min_m);
        c.num(at(Field::RearStrokeMax), r.stroke_max_m);
        if let Some(k_es) = r.end_stop_n_per_m {
            c.num(at(Field::RearEndStop), k_es);
        }
    }
}

/// Most integration steps a half car's rear wheel may lag behind the front (the front
/// road's history it keeps: two values a step).
pub(crate) const MAX_DELAY_STEPS: f64 = 1e7;

/// The wheelbase delay of every half car a variant uses, at every speed a road is driven
/// at, in integration steps: bounded, so the rear road's history stays small.
fn check_delays(c: &mut Checker, project: &Project, used: &[(usize, &Vehicle)]) {
    let s = &project.settings;
    if !(s.dt_s.is_finite() && s.dt_s > 0.0) {
        return;
    }
    let Some(l) = used
        .iter()
        .filter_map(|(_, v)| v.half())
        .map(|h| h.a_m + h.b_m)
        .filter(|l| l.is_finite())
        .reduce(f64::max)
    else {
        return;
    };
    let mut speeds = vec![("settings.speed_m_s".to_string(), s.speed_m_s)];
    if let Some(r) = &s.noise.iso_road {
        speeds.push(("settings.noise.iso_road.speed_m_s".into(), r.speed_m_s));
    }
    for (j, t) in s.iso_tests.iter().enumerate() {
        speeds.push((
            format!("settings.iso_tests[{j}].road.speed_m_s"),
            t.road.speed_m_s,
        ));
    }
    for (path, v) in speeds {
        if v.is_finite() && v > 0.0 && l / (v * s.dt_s) > MAX_DELAY_STEPS {
            c.push(
                path,
                format!(
                    "is too slow for the half car's wheelbase of {} m at dt_s = {}: the rear \
                     wheel would lag {} steps behind the front (at most {}); drive at least \
                     {} m/s",
                    num(l),
                    num(s.dt_s),
                    num((l / (v * s.dt_s)).round()),
                    num(MAX_DELAY_STEPS),
                    num(l / (MAX_DELAY_STEPS * s.dt_s))
                ),
            );
        }
    }
}

/// The vehicle's parameters when they are all usable, for the checks derived from them.
fn vehicle_ok(v: &Vehicle) -> bool {
    let pos = |x: f64| x.is_finite() && x > 0.0;
    pos(v.m_body_kg)
        && pos(v.m_wheel_kg)
        && pos(v.k_spring_n_per_m)
        && pos(v.k_tire_n_per_m)
        && v.end_stop_n_per_m.is_none_or(pos)
}

/// Frequency of the fastest undamped mode of a vehicle, Hz: the larger eigenvalue of the
/// two-mass system with the suspension spring stiffened by the end-stop (if any) and the
/// tire. It is the wheel hop when the wheel is the lighter mass, and the chassis bouncing on
/// its spring when the chassis is.
pub fn fastest_mode_hz(v: &Vehicle) -> f64 {
    let ks = v.k_spring_n_per_m + v.end_stop_n_per_m.unwrap_or(0.0);
    let kt = v.k_tire_n_per_m;
    let (a, d) = (ks / v.m_body_kg, (ks + kt) / v.m_wheel_kg);
    // Eigenvalues of M⁻¹K: trace/2 ± sqrt((trace/2)² - det), det = ks·kt/(M·m).
    let half_trace = 0.5 * (a + d);
    let det = ks * kt / (v.m_body_kg * v.m_wheel_kg);
    let w2 = half_trace + (half_trace * half_trace - det).max(0.0).sqrt();
    w2.sqrt() / (2.0 * PI)
}

/// Largest time step accepted for a vehicle, s: `limits::STEPS_PER_FAST_PERIOD` steps per
/// period of its fastest mode.
pub fn max_dt_for_vehicle(v: &Vehicle) -> f64 {
    1.0 / (STEPS_PER_FAST_PERIOD * fastest_mode_hz(v))
}

/// Largest damping coefficient accepted on a vehicle at time step `dt`, N·s/m (see
/// `limits::MAX_DAMPING_RATE_TIMES_DT`).
pub fn max_damping_for(v: &Vehicle, dt: f64) -> f64 {
    MAX_DAMPING_RATE_TIMES_DT / ((1.0 / v.m_wheel_kg + 1.0 / v.m_body_kg) * dt)
}

/// Check a damping coefficient against what the time step resolves on `vehicle`.
fn check_damping_vs_dt(
    c: &mut Checker,
    at: FieldPath,
    value: f64,
    vehicle: Option<&Vehicle>,
    dt: Option<f64>,
) {
    let (Some(v), Some(dt)) = (vehicle, dt) else {
        return;
    };
    if !value.is_finite() || !vehicle_ok(v) {
        return;
    }
    let limit = max_damping_for(v, dt);
    if value > limit {
        c.at(
            at,
            format!(
                "is too stiff for the time step: with dt_s = {} and vehicle \"{}\" the damping \
                 must be <= {} N·s/m (c·(1/m_wheel + 1/m_body)·dt <= {}), got {:?}; reduce it \
                 or reduce settings.dt_s",
                num(dt),
                v.name,
                num(limit),
                num(MAX_DAMPING_RATE_TIMES_DT),
                value
            ),
        );
    }
}

fn check_variant(
    c: &mut Checker,
    i: usize,
    var: &Variant,
    vehicle: Option<&Vehicle>,
    dt: Option<f64>,
) {
    let half = vehicle.and_then(Vehicle::half).is_some();
    if var.rear_damper.is_some() && !half {
        c.push(
            format!("variants[{i}].rear_damper"),
            "a quarter car has one damper: rear_damper is only for a half car; use None"
                .to_string(),
        );
    }
    if half {
        let before = c.issues.len();
        // Each damper on its own corner's quarter car (the time step's limits and an MR
        // damper's sub-steps depend on that corner's masses).
        let plant = vehicle.and_then(crate::halfcar::HalfPlant::new);
        let corner = |k: usize| {
            plant.as_ref().map(|p| {
                let mut c = p.corner_vehicle(k);
                c.name = format!(
                    "{}, its {} corner",
                    vehicle.map_or("", |v| v.name.as_str()),
                    ["front", "rear"][k]
                );
                c
            })
        };
        for (damper, owner, k) in [
            (Some(&var.damper), Owner::Variant(i), crate::halfcar::FRONT),
            (
                var.rear_damper.as_ref(),
                Owner::RearDamper(i),
                crate::halfcar::REAR,
            ),
        ] {
            if let Some(d) = damper {
                let v = corner(k);
                check_damper(c, owner, var, d, v.as_ref().or(vehicle), dt);
            }
        }
        // The whole-state LQ law: both dampers or neither, and a Riccati solution.
        let lq = |d: &Damper| {
            matches!(
                d,
                Damper::SemiActive {
                    law: ControlLaw::Lq { .. },
                    ..
                }
            )
        };
        let rear = var.rear_damper.as_ref().unwrap_or(&var.damper);
        if (lq(&var.damper) || lq(rear))
            && let Some(plant) = vehicle.and_then(crate::halfcar::HalfPlant::new)
            && vehicle.is_some_and(vehicle_ok)
            && c.issues.len() == before
            && let Err(e) = crate::halfcar::model::HalfModel::on_plant(var, plant)
        {
            c.push(format!("variants[{i}].damper.law"), e);
        }
        return;
    }
    check_damper(c, Owner::Variant(i), var, &var.damper, vehicle, dt);
}

/// A damper's fields at `owner` (a variant's damper or a half car's rear damper).
fn check_damper(
    c: &mut Checker,
    owner: Owner,
    var: &Variant,
    damper: &Damper,
    vehicle: Option<&Vehicle>,
    dt: Option<f64>,
) {
    let at = |field| FieldPath { owner, field };
    let i = match owner {
        Owner::Variant(i) | Owner::RearDamper(i) => i,
        _ => 0,
    };
    match damper {
        Damper::Passive { c: coef } => {
            if c.num(at(Field::C), *coef) {
                check_damping_vs_dt(c, at(Field::C), *coef, vehicle, dt);
            }
        }
        Damper::SemiActive {
            c_min,
            c_max,
            actuator_hz,
            controller_rate_hz,
            law,
            mr,
        } => {
            let (min_at, max_at) = (at(Field::CMin), at(Field::CMax));
            let min_ok = c.num(min_at, *c_min);
            let max_ok = c.num(max_at, *c_max);
            if min_ok && max_ok && c_min > c_max {
                c.push_worded(
                    min_at,
                    max_at,
                    format!(
                        "c_min = {c_min} N·s/m must not exceed c_max = {c_max} N·s/m \
                         (0 <= c_min <= c_max)"
                    ),
                    format!(
                        "c_max = {c_max} N·s/m must not be below c_min = {c_min} N·s/m \
                         (0 <= c_min <= c_max)"
                    ),
                );
            }
            if max_ok {
                check_damping_vs_dt(c, max_at, *c_max, vehicle, dt);
            }
            if let Some(m) = mr {
                check_mr(c, owner, var, m, vehicle, dt);
                if min_ok && max_ok && c_min == c_max {
                    c.push_worded(
                        min_at,
                        max_at,
                        format!(
                            "c_min = {c_min} N·s/m must be below c_max = {c_max} N·s/m for an \
                             MR damper (the law's c_ref in [c_min, c_max] maps onto [0, v_max])"
                        ),
                        format!(
                            "c_max = {c_max} N·s/m must be above c_min = {c_min} N·s/m for an \
                             MR damper (the law's c_ref in [c_min, c_max] maps onto [0, v_max])"
                        ),
                    );
                }
            }
            if let (Some(f_act), Some(_)) = (*actuator_hz, mr) {
                c.at(
                    at(Field::ActuatorHz),
                    format!(
                        "must be None for an MR damper: the MR model has its own voltage lag \
                         (η, {}), got Some({f_act:?})",
                        Field::MrEta.suffix()
                    ),
                );
            } else if let Some(f_act) = *actuator_hz {
                let path = at(Field::ActuatorHz);
                match dt {
                    Some(dt) => {
                        let hi = MAX_ACTUATOR_RATE_TIMES_DT / (2.0 * PI * dt);
                        c.range_because(
                            path,
                            f_act,
                            Range::open_closed(0.0, hi),
                            "Hz",
                            &format!(
                                " when set (2π·actuator_hz·dt_s <= {} at dt_s = {}; use None for \
                                 an ideal damper)",
                                num(MAX_ACTUATOR_RATE_TIMES_DT),
                                num(dt)
                            ),
                        );
                    }
                    None => {
                        c.num(path, f_act);
                    }
                }
            }
            if let Some(rate) = *controller_rate_hz {
                let path = at(Field::ControllerRateHz);
                match dt {
                    Some(dt) => {
                        c.range_because(
                            path,
                            rate,
                            Range::open_closed(0.0, 1.0 / dt),
                            "Hz",
                            &format!(
                                " when set (at most one sample per integration step, dt_s = {}; \
                                 use None to run the controller at every step)",
                                num(dt)
                            ),
                        );
                    }
                    None => {
                        c.num(path, rate);
                    }
                }
            }
            match law {
                ControlLaw::SkyhookLa { alpha, c_sky } => {
                    c.num(at(Field::Alpha), *alpha);
                    if let Some(cs) = *c_sky {
                        c.num(at(Field::CSky), cs);
                    }
                }
                ControlLaw::Hybrid { beta } => {
                    c.num(at(Field::Beta), *beta);
                }
                ControlLaw::ShAdd { f_cross_hz } => {
                    if let Some(f) = *f_cross_hz {
                        c.num(at(Field::FCrossHz), f);
                    }
                }
                ControlLaw::Lq { q_a, q_d, q_t, r } => {
                    if vehicle.is_some_and(|v| v.half().is_some()) {
                        // A half car's LQ gain is its whole state's (checked by the caller).
                        for (f, v) in [
                            (Field::LqQa, *q_a),
                            (Field::LqQd, *q_d),
                            (Field::LqQt, *q_t),
                            (Field::LqR, *r),
                        ] {
                            c.num(at(f), v);
                        }
                    } else {
                        check_lq(c, i, var, vehicle, [*q_a, *q_d, *q_t, *r]);
                    }
                }
                ControlLaw::Skyhook
                | ControlLaw::Groundhook
                | ControlLaw::Add
                | ControlLaw::Pdd => {}
            }
        }
    }
}

/// An MR damper: its parameters one by one, `γ + β > 0`, then the time step its sub-steps
/// allow on the variant's vehicle (reported at `settings.dt_s`, naming the variant).
fn check_mr(
    c: &mut Checker,
    owner: Owner,
    var: &Variant,
    m: &MrDamper,
    vehicle: Option<&Vehicle>,
    dt: Option<f64>,
) {
    let at = |field| FieldPath { owner, field };
    let mut ok = c.num(at(Field::MrVMax), m.v_max);
    let mut field = |c: &mut Checker, f: Field, v: f64| {
        ok &= c.num(at(f), v);
    };
    match &m.model {
        MrModel::BoucWen(b) => {
            for (f, v) in [
                (Field::MrC0a, b.c0a),
                (Field::MrC0b, b.c0b),
                (Field::MrK0, b.k0),
                (Field::MrC1a, b.c1a),
                (Field::MrC1b, b.c1b),
                (Field::MrK1, b.k1),
                (Field::MrAlphaA, b.alpha_a),
                (Field::MrAlphaB, b.alpha_b),
                (Field::MrGamma, b.gamma),
                (Field::MrBeta, b.beta),
                (Field::MrA, b.a),
                (Field::MrN, b.n),
                (Field::MrEta, b.eta),
            ] {
                field(c, f, v);
            }
            if ok && b.gamma + b.beta <= 0.0 {
                c.push_related(
                    at(Field::MrGamma),
                    at(Field::MrBeta),
                    "γ and β cannot both be 0: z saturates at (A/(γ + β))^(1/n), so γ + β \
                     must be > 0, got 0",
                );
                ok = false;
            }
        }
        MrModel::Tanh(t) => {
            for (f, v) in [
                (Field::MrCva, t.c_va),
                (Field::MrCvb, t.c_vb),
                (Field::MrFya, t.f_ya),
                (Field::MrFyb, t.f_yb),
                (Field::MrBetaXdot, t.beta_xdot),
                (Field::MrDeltaX, t.delta_x),
                (Field::MrEta, t.eta),
            ] {
                field(c, f, v);
            }
        }
    }
    let (Some(v), Some(dt)) = (vehicle.filter(|v| vehicle_ok(v)), dt) else {
        return;
    };
    if !ok {
        return;
    }
    let resolved = crate::mr::MrResolved::new(m, &crate::model::Plant::new(v));
    let max_dt = resolved.max_dt();
    // NaN-safe: a step is fine only when it compares at most the limit.
    if !matches!(
        dt.partial_cmp(&max_dt),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    ) {
        let mut issue = ValidationIssue::at(
            FieldPath::settings(Field::DtS),
            format!(
                "is too large for the MR damper ({}) of variant \"{}\" ({}) on vehicle \
                 \"{}\": its states are sub-stepped at most {MAX_MR_SUBSTEPS} times per step, \
                 each sub-step at most {} s and resolving the damper's yield up to {} m/s, so \
                 dt_s must be in (0, {}] s, got {dt:?}",
                m.model.label(),
                shown(&var.name),
                FieldPath {
                    owner,
                    field: Field::MrVMax
                }
                .to_string()
                .trim_end_matches(".mr.v_max"),
                shown(&v.name),
                num(resolved.h_fixed),
                num(MR_DESIGN_VELOCITY_M_S),
                num(max_dt),
            ),
        );
        // A parameter typed in the editor that makes the step too large is refused there.
        issue
            .related
            .extend(Field::ALL.into_iter().filter(|f| f.is_mr()).map(at));
        c.issues.push(issue);
    }
}

/// The LQ weights one by one, the input weight `R = q_a/M² + r > 0`, then the Riccati
/// equation itself on the variant's vehicle (reported at `…damper.law`).
fn check_lq(c: &mut Checker, i: usize, var: &Variant, vehicle: Option<&Vehicle>, w: [f64; 4]) {
    let at = |f| FieldPath::variant(i, f);
    let [q_a, q_d, q_t, r] = w;
    let a_ok = c.num(at(Field::LqQa), q_a);
    let d_ok = c.num(at(Field::LqQd), q_d);
    let t_ok = c.num(at(Field::LqQt), q_t);
    let r_ok = c.num(at(Field::LqR), r);
    let Some(v) = vehicle.filter(|v| vehicle_ok(v)) else {
        return;
    };
    if !(a_ok && d_ok && t_ok && r_ok) {
        return;
    }
    let input_weight = q_a / (v.m_body_kg * v.m_body_kg) + r;
    if input_weight.is_nan() || input_weight <= 0.0 {
        c.push_related(
            at(Field::LqR),
            at(Field::LqQa),
            format!(
                "the LQ input weight R = q_a/M² + r must be > 0 (q_a and r cannot both be \
                 0), got q_a = {q_a:?}, r = {r:?}"
            ),
        );
        return;
    }
    let weights = crate::project::LqWeights { q_a, q_d, q_t, r };
    if let Err(e) = crate::lq::lq_gain(&crate::model::Plant::new(v), &weights) {
        let mut issue = ValidationIssue::new(
            format!("variants[{i}].damper.law"),
            format!("variant \"{}\" on vehicle \"{}\": {e}", var.name, v.name),
        );
        // A weight typed in the editor that makes the equation unsolvable is refused there.
        issue.related.extend(
            [Field::LqQa, Field::LqQd, Field::LqQt, Field::LqR]
                .into_iter()
                .map(at),
        );
        c.issues.push(issue);
    }
}

fn check_settings(
    c: &mut Checker,
    s: &Settings,
    used: &[(usize, &Vehicle)],
    dt_check: Result<f64, ValidationIssue>,
) {
    let dt = match dt_check {
        Ok(dt) => Some(dt),
        Err(issue) => {
            c.issues.push(issue);
            None
        }
    };
    if let Some(b) = &s.budget {
        // The budget's limits are settings of the run, not fields of the editors' table.
        for (path, value, hi, unit) in [
            (
                "settings.budget.max_steps",
                b.max_steps,
                MAX_BUDGET_STEPS,
                "steps",
            ),
            (
                "settings.budget.max_output_mb",
                b.max_output_mb,
                MAX_BUDGET_OUTPUT_MB,
                "MB",
            ),
        ] {
            if let Some(message) = out_of_range(value, Range::open_closed(0.0, hi), unit, "") {
                c.push(path, message);
            }
        }
    }

    let sweep_f_max = check_sine_sweep(c, &s.sine_sweep, dt);
    let band = match sweep_f_max {
        Some(f_max) => Range::open_closed(0.0, f_max),
        None => Range::positive(),
    };
    let up_to = format!(" (up to {})", FieldPath::settings(Field::SweepFMaxHz));
    for (f, value) in [
        (Field::ComfortBandHz, s.comfort_band_hz),
        (Field::RoadholdingBandHz, s.roadholding_band_hz),
    ] {
        c.range_because(FieldPath::settings(f), value, band, "Hz", &up_to);
    }
    check_noise(c, &s.noise, dt);
    if let Some(road) = &s.noise.iso_road {
        check_iso_road(c, RoadAt::Noise, road, s.noise.duration_s, dt);
    }
    check_iso_tests(c, s, dt);
    c.num(
        FieldPath::settings(Field::LowLoadFraction),
        s.ride.low_load_fraction,
    );
    check_bump(c, &s.bump, dt);
    check_tradeoff(c, &s.tradeoff, used, dt);
    c.num(FieldPath::settings(Field::SpeedMS), s.speed_m_s);
    c.num(FieldPath::settings(Field::LoopFHz), s.loops.f_hz);
    c.num(
        FieldPath::settings(Field::LoopAmplitude),
        s.loops.amplitude_m,
    );
}

/// The ISO 8608 tests: names, windows and roads.
fn check_iso_tests(c: &mut Checker, s: &Settings, dt: Option<f64>) {
    let tests = &s.iso_tests;
    if tests.len() > MAX_ISO_TESTS {
        c.push(
            "settings.iso_tests",
            format!(
                "a project may have at most {MAX_ISO_TESTS} ISO 8608 tests, got {}",
                tests.len()
            ),
        );
        return;
    }
    let mut names: HashMap<&str, usize> = HashMap::new();
    for (i, t) in tests.iter().enumerate() {
        let p = format!("settings.iso_tests[{i}]");
        if check_name(c, &format!("{p}.name"), &t.name, "an ISO 8608 test")
            && let Some(first) = names.insert(t.name.as_str(), i)
        {
            c.push(
                format!("{p}.name"),
                format!(
                    "ISO test names must be unique: \"{}\" is already the name of \
                     settings.iso_tests[{first}]",
                    shown(&t.name)
                ),
            );
        }
        check_iso_window(c, i, t, s.noise.welch_resolution_hz);
        check_iso_road(c, RoadAt::IsoTest(i), &t.road, t.duration_s, dt);
        if let Some(profile) = &t.profile {
            check_profile(c, i, t, profile, s);
        }
    }
    // The records are generated whole and kept while the run lasts: bound them together.
    if let Some(dt) = dt {
        let noise = s.noise.iso_road.as_ref().map(|_| s.noise.duration_s);
        let total: f64 = tests
            .iter()
            .map(|t| t.duration_s)
            .chain(noise)
            .filter(|d| d.is_finite() && *d > 0.0)
            .map(|d| (d / dt).round())
            .sum();
        if total > MAX_ISO_TOTAL_SAMPLES {
            c.push(
                "settings.iso_tests",
                format!(
                    "the ISO 8608 records take {} samples together at dt_s = {} (each test's \
                     duration / dt_s, and the random road's when it is an ISO profile); at \
                     most {} are allowed (memory): use fewer or shorter tests, or a larger dt_s",
                    num(total),
                    num(dt),
                    num(MAX_ISO_TOTAL_SAMPLES)
                ),
            );
        }
    }
}

/// A measured profile: its fields, then the file read (every refusal with its line) and
/// long enough for the drive.
fn check_profile(
    c: &mut Checker,
    i: usize,
    t: &IsoTest,
    p: &crate::project::RoadProfile,
    s: &Settings,
) {
    let at = format!("settings.iso_tests[{i}].profile");
    let mut ok = true;
    if p.file.trim().is_empty() {
        c.push(
            format!("{at}.file"),
            "is empty: give the profile's file (a CSV table x_m,z_m or an OpenCRG .crg file),              relative to the project file's folder",
        );
        return;
    }
    let at_field = |f| FieldPath {
        owner: Owner::IsoTest(i),
        field: f,
    };
    ok &= c.num(at_field(Field::ProfileStart), p.start_m);
    ok &= c.num(at_field(Field::ProfileV), p.v_m);
    if let Some(l) = p.high_pass_m {
        ok &= c.num(at_field(Field::ProfileHighPass), l);
    }
    let profile = match crate::profile::load(p, &s.base_dir) {
        Ok(profile) => profile,
        Err(e) => {
            c.push(format!("{at}.file"), e);
            return;
        }
    };
    if profile.tracks == 1 && p.track == crate::project::ProfileTrack::Right {
        c.push(
            format!("{at}.track"),
            format!("is Right, but {} has one track ({})", p.file, profile.what),
        );
    }
    let speed = t.road.speed_m_s;
    if !(ok && speed.is_finite() && speed > 0.0 && t.duration_s.is_finite() && t.duration_s > 0.0) {
        return;
    }
    let dt = s.dt_s;
    if !(dt.is_finite() && dt > 0.0) {
        return;
    }
    // The high-pass's cut-off v/λ below a quarter of the sample rate.
    if let Some(l) = p.high_pass_m
        && l < 4.0 * speed * dt
    {
        c.push(
            format!("{at}.high_pass_m"),
            format!(
                "puts the cut-off at {} Hz, above a quarter of the sample rate at dt_s = {}: \
                 at {} m/s the wavelength must be at least {} m",
                num(speed / l),
                num(dt),
                num(speed),
                num(4.0 * speed * dt)
            ),
        );
    }
    // The very numbers the run drives with.
    let steps = (t.duration_s / dt).round();
    if steps > MAX_ISO_RECORD_SAMPLES {
        return;
    }
    if crate::profile::drive_fits(&profile, p, speed, steps as usize, dt).is_err() {
        let needed = p.start_m + speed * steps * dt;
        c.push(
            format!("{at}.start_m"),
            format!(
                "the drive needs {} m of profile (start_m = {} m, then {} m/s for {} s) but {} \
                 is {} m long: shorten the test, drive slower or start earlier",
                num(needed),
                num(p.start_m),
                num(speed),
                num(t.duration_s),
                p.file,
                num(profile.length_m())
            ),
        );
    }
}

/// Duration and skipped transient of an ISO test; the window after the transient must hold
/// two Welch segments (the spectra use the random-road test's resolution).
fn check_iso_window(c: &mut Checker, i: usize, t: &IsoTest, resolution_hz: f64) {
    let at = |f| FieldPath {
        owner: Owner::IsoTest(i),
        field: f,
    };
    let (dur_ok, skip_ok) = check_duration_and_skip(
        c,
        (at(Field::IsoDuration), t.duration_s),
        (at(Field::IsoSkip), t.skip_s),
    );
    if dur_ok && skip_ok && resolution_hz.is_finite() && resolution_hz > 0.0 {
        let window = t.duration_s - t.skip_s;
        let needed = 2.0 / resolution_hz;
        if window < needed {
            c.at(
                at(Field::IsoDuration),
                format!(
                    "leaves a window of {} s after skip_s = {} s, but the spectra at \
                     settings.noise.welch_resolution_hz = {} Hz need at least {} s",
                    num(window),
                    num(t.skip_s),
                    num(resolution_hz),
                    num(needed)
                ),
            );
        }
    }
}

/// An ISO 8608 road recorded over `duration_s` (already checked by its test).
fn check_iso_road(c: &mut Checker, road: RoadAt, r: &IsoRoad, duration_s: f64, dt: Option<f64>) {
    let at = |f| FieldPath {
        owner: Owner::Road(road),
        field: f,
    };
    let p = match road {
        RoadAt::Noise => "settings.noise.iso_road".to_string(),
        RoadAt::IsoTest(i) => format!("settings.iso_tests[{i}].road"),
    };
    let speed_ok = c.num(at(Field::RoadSpeed), r.speed_m_s);
    let n1_ok = c.num(at(Field::RoadNMin), r.n_min_cycles_per_m);
    let n2_ok = c.num(at(Field::RoadNMax), r.n_max_cycles_per_m);
    if n1_ok && n2_ok && r.n_min_cycles_per_m >= r.n_max_cycles_per_m {
        c.at(
            at(Field::RoadNMin),
            format!(
                "must be below n_max_cycles_per_m = {:?} cycles/m (0 < n1 < n2), got {:?}",
                r.n_max_cycles_per_m, r.n_min_cycles_per_m
            ),
        );
        return;
    }
    if let RoadClass::Custom { gd_n0_m3, waviness } = r.class {
        c.num(at(Field::RoadGdN0), gd_n0_m3);
        c.num(at(Field::RoadWaviness), waviness);
    }
    let Some(dt) = dt else {
        return;
    };
    if !(speed_ok && n1_ok && n2_ok && duration_s.is_finite() && duration_s > 0.0) {
        return;
    }
    let samples = (duration_s / dt).round();
    if samples < MIN_ISO_RECORD_SAMPLES {
        c.push(
            p.as_str(),
            format!(
                "needs a record of at least {} samples, got {} ({} s at dt_s = {}): lengthen \
                 the test or use a smaller dt_s",
                num(MIN_ISO_RECORD_SAMPLES),
                num(samples),
                num(duration_s),
                num(dt)
            ),
        );
        return;
    }
    if samples > MAX_ISO_RECORD_SAMPLES {
        c.push(
            p.as_str(),
            format!(
                "needs a record of {} samples ({} s at dt_s = {}); an ISO 8608 profile is \
                 generated whole, at most {} samples: shorten the test to {} s or use a larger \
                 dt_s",
                num(samples),
                num(duration_s),
                num(dt),
                num(MAX_ISO_RECORD_SAMPLES),
                num(MAX_ISO_RECORD_SAMPLES * dt)
            ),
        );
        return;
    }
    let f2 = r.n_max_cycles_per_m * r.speed_m_s;
    let nyquist = 0.5 / dt;
    if f2 > 0.25 / dt {
        c.at(
            at(Field::RoadNMax),
            format!(
                "puts the top of the profile at n2·v = {} Hz, above a quarter of the sample \
                 rate ({} Hz at dt_s = {}): lower n2 or the speed, or use a smaller dt_s",
                num(f2),
                num(0.25 / dt),
                num(dt)
            ),
        );
    } else if f2 < 1.0 / duration_s || f2 >= nyquist {
        c.at(
            at(Field::RoadNMax),
            format!(
                "gives a band [{}, {}] Hz that holds no frequency of the record (resolution \
                 1/duration = {} Hz): lengthen the test or raise n2 or the speed",
                num(r.n_min_cycles_per_m * r.speed_m_s),
                num(f2),
                num(1.0 / duration_s)
            ),
        );
    }
}

/// Total simulated time of Algorithm 1 for one variant, s: for every grid frequency `f`, the
/// settling time (whole periods, at least `settle_min_periods` and at least `settle_min_s`)
/// plus the `periods` recorded periods. Only meaningful for a valid sweep.
pub(crate) fn sweep_simulated_s(s: &SineSweep) -> f64 {
    sweep_frequencies(s)
        .map(|f| {
            let settle = f64::from(s.settle_min_periods).max((s.settle_min_s * f).ceil());
            (settle + f64::from(s.periods)) / f
        })
        .sum()
}

/// The log-spaced grid of Algorithm 1: `points` frequencies from `f_min_hz` to `f_max_hz`
/// inclusive (a single point at `f_min_hz` when `points` is 1).
pub(crate) fn sweep_frequencies(s: &SineSweep) -> impl Iterator<Item = f64> + '_ {
    let n = s.points;
    let (lo, hi) = (s.f_min_hz.ln(), s.f_max_hz.ln());
    (0..n).map(move |i| {
        if i == 0 {
            s.f_min_hz
        } else if i + 1 == n {
            s.f_max_hz
        } else {
            (lo + (hi - lo) * i as f64 / (n - 1) as f64).exp()
        }
    })
}

/// Checks `settings.sine_sweep`; returns its `f_max_hz` when that bound is usable.
fn check_sine_sweep(c: &mut Checker, s: &SineSweep, dt: Option<f64>) -> Option<f64> {
    let p = "settings.sine_sweep";
    let at = FieldPath::settings;
    let min_ok = c.num(at(Field::SweepFMinHz), s.f_min_hz);
    let max_at = at(Field::SweepFMaxHz);
    let mut max_ok = match dt {
        Some(dt) => c.range_because(
            max_at,
            s.f_max_hz,
            Range::open_closed(0.0, 1.0 / (4.0 * dt)),
            "Hz",
            &format!(" (a quarter of the sample rate at dt_s = {})", num(dt)),
        ),
        None => c.num(max_at, s.f_max_hz),
    };
    if min_ok && max_ok && s.f_min_hz >= s.f_max_hz {
        c.at(
            at(Field::SweepFMinHz),
            format!(
                "must be below f_max_hz = {:?} Hz (0 < f_min_hz < f_max_hz), got {:?}",
                s.f_max_hz, s.f_min_hz
            ),
        );
        max_ok = false;
    }
    let points_ok = c.int(at(Field::SweepPoints), s.points as u64);
    c.num(at(Field::SweepAmplitude), s.amplitude_m);
    let periods_ok = c.int(at(Field::SweepPeriods), u64::from(s.periods));
    let settle_p_ok = c.int(at(Field::SettleMinPeriods), u64::from(s.settle_min_periods));
    let settle_s_ok = c.num(at(Field::SettleMinS), s.settle_min_s);
    c.num(at(Field::SteadyTolerance), s.steady_tolerance);
    if min_ok && max_ok && points_ok && periods_ok && settle_p_ok && settle_s_ok {
        let total = sweep_simulated_s(s);
        if total > MAX_SWEEP_SIMULATED_S {
            c.push(
                p,
                format!(
                    "asks for {} s of simulation per variant (points, periods and settling time \
                     over {}..{} Hz); at most {} s is allowed: use fewer points or periods, a \
                     shorter settling time or a higher f_min_hz",
                    num(total),
                    num(s.f_min_hz),
                    num(s.f_max_hz),
                    num(MAX_SWEEP_SIMULATED_S)
                ),
            );
        } else if let Some(dt) = dt
            && total / dt > MAX_SWEEP_STEPS
        {
            c.push(
                p,
                format!(
                    "asks for {} integration steps per variant ({} s at dt_s = {}); at most {} \
                     are allowed: use fewer points or periods, or a larger dt_s",
                    num(total / dt),
                    num(total),
                    num(dt),
                    num(MAX_SWEEP_STEPS)
                ),
            );
        }
    }
    max_ok.then_some(s.f_max_hz)
}

/// A test's duration in its field's range and its skipped transient below it: whether
/// each is usable.
fn check_duration_and_skip(
    c: &mut Checker,
    (dur_at, duration): (FieldPath, f64),
    (skip_at, skip): (FieldPath, f64),
) -> (bool, bool) {
    let dur_ok = c.num(dur_at, duration);
    let skip_ok = if dur_ok {
        c.range_because(
            skip_at,
            skip,
            Range::closed_open(0.0, duration),
            "s",
            " (less than duration_s)",
        )
    } else {
        c.num(skip_at, skip)
    };
    (dur_ok, skip_ok)
}

fn check_noise(c: &mut Checker, n: &NoiseTest, dt: Option<f64>) {
    let at = FieldPath::settings;
    let (dur_ok, skip_ok) = check_duration_and_skip(
        c,
        (at(Field::NoiseDuration), n.duration_s),
        (at(Field::NoiseSkip), n.skip_s),
    );
    let res_ok = c.num(at(Field::WelchResolutionHz), n.welch_resolution_hz);
    if dur_ok && skip_ok && res_ok {
        let window = n.duration_s - n.skip_s;
        let needed = 2.0 / n.welch_resolution_hz;
        if window < needed {
            c.at(
                at(Field::NoiseDuration),
                format!(
                    "leaves a window of {} s after skip_s = {} s, but Welch's method at \
                     welch_resolution_hz = {} Hz needs at least 2/resolution = {} s: make the \
                     test longer, skip less or coarsen the resolution",
                    num(window),
                    num(n.skip_s),
                    num(n.welch_resolution_hz),
                    num(needed)
                ),
            );
        }
    }
    if let Some(dt) = dt
        && res_ok
    {
        let segment = (1.0 / (n.welch_resolution_hz * dt)).round();
        if segment > MAX_WELCH_SEGMENT {
            c.at(
                at(Field::WelchResolutionHz),
                format!(
                    "gives a Welch segment of {} samples at dt_s = {}; at most {} are allowed \
                     (memory and FFT time grow with it): coarsen the resolution to at least {} \
                     Hz or use a larger dt_s",
                    num(segment),
                    num(dt),
                    num(MAX_WELCH_SEGMENT),
                    num(1.0 / (MAX_WELCH_SEGMENT * dt))
                ),
            );
        }
    }
    c.num(at(Field::NoiseRms), n.rms_m);
    c.num(at(Field::NoiseCornerHz), n.corner_hz);
    let fmax_at = at(Field::NoiseFMaxHz);
    match dt {
        Some(dt) => {
            c.range_because(
                fmax_at,
                n.f_max_hz,
                Range::open_closed(0.0, 1.0 / (4.0 * dt)),
                "Hz",
                &format!(" (a quarter of the sample rate at dt_s = {})", num(dt)),
            );
        }
        None => {
            c.num(fmax_at, n.f_max_hz);
        }
    }
    if let Some(dt) = dt
        && dur_ok
    {
        check_samples(c, at(Field::NoiseDuration), n.duration_s, dt);
    }
}

fn check_samples(c: &mut Checker, at: FieldPath, duration: f64, dt: f64) {
    let samples = duration / dt;
    if samples > MAX_TIME_TEST_SAMPLES {
        c.at(
            at,
            format!(
                "gives {} time steps at dt_s = {}; a time test may have at most {}: shorten it \
                 or use a larger dt_s",
                num(samples),
                num(dt),
                num(MAX_TIME_TEST_SAMPLES)
            ),
        );
    }
}

fn check_bump(c: &mut Checker, b: &BumpTest, dt: Option<f64>) {
    let at = FieldPath::settings;
    let h_at = at(Field::BumpHeight);
    if c.num(h_at, b.height_m) && b.height_m.abs() < MIN_AMPLITUDE_M {
        c.at(
            h_at,
            format!(
                "must be at least {} m either way (negative for a pothole, positive for a \
                 bump), got {:?}",
                num(MIN_AMPLITUDE_M),
                b.height_m
            ),
        );
    }
    let len_at = at(Field::BumpLength);
    let len_ok = c.num(len_at, b.length_s);
    if let Some(dt) = dt
        && len_ok
        && b.length_s < MIN_BUMP_STEPS * dt
    {
        c.at(
            len_at,
            format!(
                "must last at least {} time steps ({} s at dt_s = {}) to be resolved, got {:?}",
                num(MIN_BUMP_STEPS),
                num(MIN_BUMP_STEPS * dt),
                num(dt),
                b.length_s
            ),
        );
    }
    let start_ok = c.num(at(Field::BumpStart), b.start_s);
    let dur_at = at(Field::BumpDuration);
    let dur_ok = c.num(dur_at, b.duration_s);
    if len_ok && start_ok && dur_ok && b.start_s + b.length_s > b.duration_s {
        c.at(
            dur_at,
            format!(
                "must cover the whole bump: start_s + length_s = {} s, got {:?}",
                num(b.start_s + b.length_s),
                b.duration_s
            ),
        );
    }
    if let Some(dt) = dt
        && dur_ok
    {
        check_samples(c, dur_at, b.duration_s, dt);
    }
}

fn check_tradeoff(c: &mut Checker, t: &TradeoffSweep, used: &[(usize, &Vehicle)], dt: Option<f64>) {
    let at = FieldPath::settings;
    let lo_ok = c.num(at(Field::TradeoffCLow), t.c_low);
    let hi_at = at(Field::TradeoffCHigh);
    let hi_ok = c.num(hi_at, t.c_high);
    if lo_ok && hi_ok && t.c_low >= t.c_high {
        c.at(
            at(Field::TradeoffCLow),
            format!(
                "must be below c_high = {:?} N·s/m (0 < c_low < c_high), got {:?}",
                t.c_high, t.c_low
            ),
        );
    }
    if hi_ok {
        // The sweep runs on the vehicles of the project; the stiffest case sets the limit.
        let tightest = used
            .iter()
            .filter(|(_, v)| vehicle_ok(v))
            .min_by(|a, b| {
                let da = dt.map_or(0.0, |dt| max_damping_for(a.1, dt));
                let db = dt.map_or(0.0, |dt| max_damping_for(b.1, dt));
                da.total_cmp(&db)
            })
            .map(|&(_, v)| v);
        check_damping_vs_dt(c, hi_at, t.c_high, tightest, dt);
    }
    c.int(at(Field::TradeoffPoints), t.points as u64);
}

/// At most the first ten names, quoted and shortened.
fn name_list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let all: Vec<&str> = names.collect();
    let mut list: Vec<String> = all
        .iter()
        .take(10)
        .map(|n| format!("\"{}\"", shown(n)))
        .collect();
    if all.len() > 10 {
        list.push(format!("and {} more", all.len() - 10));
    }
    if list.is_empty() {
        "there are none".into()
    } else {
        list.join(", ")
    }
}

/// A user's text as a message quotes it: at most `MAX_NAME_CHARS` characters.
fn shown(text: &str) -> String {
    if text.chars().count() <= MAX_NAME_CHARS {
        text.to_string()
    } else {
        let cut: String = text.chars().take(MAX_NAME_CHARS).collect();
        format!("{cut}…")
    }
}

/// A name is a label: non-empty, at most `MAX_NAME_CHARS` characters, no control
/// characters. True when it is fine.
fn check_name(c: &mut Checker, path: &str, name: &str, what: &str) -> bool {
    if name.trim().is_empty() {
        c.push(path, format!("{what} needs a non-empty name"));
        return false;
    }
    check_text(c, path, name, MAX_NAME_CHARS)
}

/// At most `max` characters and no control characters (line breaks allowed only beyond
/// names, in descriptions). True when it is fine.
fn check_text(c: &mut Checker, path: &str, text: &str, max: usize) -> bool {
    let n = text.chars().count();
    if n > max {
        c.push(
            path,
            format!(
                "must be at most {max} characters, got {n} (\"{}\")",
                shown(text)
            ),
        );
        return false;
    }
    let multiline = max > MAX_NAME_CHARS * 2;
    if let Some(bad) = text
        .chars()
        .find(|ch| ch.is_control() && !(multiline && matches!(ch, '\n' | '\r' | '\t')))
    {
        c.push(
            path,
            format!(
                "must not contain control characters, found U+{:04X} in \"{}\"",
                bad as u32,
                shown(&text.escape_debug().to_string())
            ),
        );
        return false;
    }
    true
}

#[derive(Default)]
struct Checker {
    issues: Vec<ValidationIssue>,
}

impl Checker {
    /// An issue at a place that is not a numeric field (a name, a reference, a section).
    fn push(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.issues.push(ValidationIssue::new(path, message));
    }

    /// An issue at the numeric field `at`.
    fn at(&mut self, at: FieldPath, message: impl Into<String>) {
        self.issues.push(ValidationIssue::at(at, message));
    }

    /// An issue at `at` that relates the field `related`, worded for each of the two.
    fn push_worded(&mut self, at: FieldPath, related: FieldPath, message: String, there: String) {
        let mut issue = ValidationIssue::at(at, message);
        issue.related.push(related);
        issue.worded_at.push((related, there));
        self.issues.push(issue);
    }

    /// An issue at `at` that relates the field `related`.
    fn push_related(&mut self, at: FieldPath, related: FieldPath, message: impl Into<String>) {
        let mut issue = ValidationIssue::at(at, message);
        issue.related.push(related);
        self.issues.push(issue);
    }

    /// Check `value` against the range of its field (the table the editor shows too).
    fn num(&mut self, at: FieldPath, value: f64) -> bool {
        let s = at.field.spec();
        self.range_because(at, value, s.range, s.unit, s.note)
    }

    /// Check a whole number against the range of its field.
    fn int(&mut self, at: FieldPath, value: u64) -> bool {
        let r = at.field.spec().range;
        if r.contains(value as f64) {
            return true;
        }
        self.at(
            at,
            format!(
                "must be an integer in [{}, {}], got {value}",
                r.lo as u64, r.hi as u64
            ),
        );
        false
    }

    /// Report `value` at field `at` unless it is a finite number inside `range`, with
    /// `extra` appended to the range in the message; true when it is fine.
    fn range_because(
        &mut self,
        at: FieldPath,
        value: f64,
        range: Range,
        unit: &str,
        extra: &str,
    ) -> bool {
        match out_of_range(value, range, unit, extra) {
            None => true,
            Some(message) => {
                self.at(at, message);
                false
            }
        }
    }
}

/// What is wrong with `value` when it is not a finite number inside `range` (`extra`
/// appended to the range).
fn out_of_range(value: f64, range: Range, unit: &str, extra: &str) -> Option<String> {
    if range.contains(value) {
        return None;
    }
    let what = if value.is_finite() {
        ""
    } else {
        "a finite number "
    };
    let unit = if unit.is_empty() || !value.is_finite() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Some(format!(
        "must be {what}{}{extra}, got {value}{unit}",
        range.describe(unit.trim())
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_readable() {
        assert_eq!(num(0.001_405_4), "0.001405");
        assert_eq!(num(2500.0), "2500");
        assert_eq!(num(1e6), "1000000");
        assert_eq!(num(1e10), "1e10");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(1e-5), "1e-5");
    }

    #[test]
    fn ranges_reject_nan_and_infinities() {
        for r in [
            Range::positive(),
            Range::at_least(0.0),
            Range::closed(0.0, 1.0),
            Range::negative(),
        ] {
            assert!(!r.contains(f64::NAN));
            assert!(!r.contains(f64::INFINITY));
            assert!(!r.contains(f64::NEG_INFINITY));
        }
        assert!(Range::open_closed(0.0, 1.0).contains(1.0));
        assert!(!Range::open_closed(0.0, 1.0).contains(0.0));
    }

    #[test]
    fn default_sweep_time_is_modest() {
        let t = sweep_simulated_s(&SineSweep::default());
        assert!(t > 100.0 && t < 1e4, "{t}");
    }
}
