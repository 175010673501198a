//! Project files: the examples load, validate and round-trip; broken inputs give errors that
//! name the field; saving is atomic.

use std::path::Path;

use suspension_engine::project::{
    self, ControlLaw, Damper, FORMAT_VERSION, Preset, Project, ProjectError, book_study,
    default_project, examples, load_file, load_str, save_file, to_ron_string,
};
use suspension_engine::validation::{load_and_validate_file, validate};

fn book() -> Project {
    book_study(Preset::MotorcycleFront)
}

#[test]
fn every_example_loads_validates_and_round_trips_through_a_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in examples::ALL {
        let p = load_str(text, name).unwrap_or_else(|e| panic!("{e}"));
        let issues = validate(&p);
        assert!(issues.is_empty(), "{name}: {issues:?}");

        // Through the real file on disk, shipped copy.
        let shipped = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .join("projects")
            .join(name);
        assert_eq!(load_file(&shipped).unwrap_or_else(|e| panic!("{e}")), p);
        assert!(load_and_validate_file(&shipped).is_ok());

        // Save → load is the identity, and so is to_ron_string → load_str.
        let path = dir.path().join(name);
        save_file(&p, &path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            load_file(&path).unwrap_or_else(|e| panic!("{e}")),
            p,
            "{name}"
        );
        assert_eq!(
            load_str(&to_ron_string(&p), name).unwrap_or_else(|e| panic!("{e}")),
            p
        );
        // Saving is deterministic: the saved text is exactly to_ron_string.
        assert_eq!(
            std::fs::read_to_string(&path).unwrap_or_default(),
            to_ron_string(&p)
        );
    }
}

#[test]
fn book_study_in_code_equals_the_shipped_files() {
    let parse = |t: &str| load_str(t, "example").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        book_study(Preset::MotorcycleFront),
        parse(examples::BOOK_MOTORCYCLE)
    );
    assert_eq!(book_study(Preset::Car), parse(examples::CAR));
    assert_eq!(examples::nonlinear_study(), parse(examples::NONLINEAR));
    assert_eq!(default_project(), parse(examples::BOOK_MOTORCYCLE));
    for preset in Preset::ALL {
        assert!(validate(&book_study(preset)).is_empty());
    }
}

#[test]
fn book_study_has_the_chapter_variants() {
    let p = default_project();
    let names: Vec<&str> = p.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "passive-cmin",
            "passive-cnom",
            "passive-cmax",
            "skyhook",
            "skyhook-la",
            "groundhook",
            "hybrid",
            "add",
            "sh-add",
            "pdd"
        ]
    );
    assert_eq!(p.settings.reference, "passive-cnom");
    assert_eq!(p.vehicles, vec![Preset::MotorcycleFront.vehicle()]);
    assert_eq!(p.settings, project::Settings::default());
    let passive: Vec<f64> = p
        .variants
        .iter()
        .filter_map(|v| match v.damper {
            Damper::Passive { c } => Some(c),
            _ => None,
        })
        .collect();
    assert_eq!(passive, [900.0, 1500.0, 4300.0]);
    for v in &p.variants {
        if let Some(b) = v.damper.bounds() {
            assert_eq!(b, (900.0, 4300.0), "{}", v.name);
        }
    }
    let mut colours: Vec<[u8; 3]> = p.variants.iter().map(|v| v.color).collect();
    colours.sort_unstable();
    colours.dedup();
    assert_eq!(colours.len(), p.variants.len(), "colours must be distinct");

    let nl = load_str(examples::NONLINEAR, "nonlinear.ron").unwrap_or_else(|e| panic!("{e}"));
    let v = &nl.vehicles[0];
    assert_eq!((v.stroke_min_m, v.stroke_max_m), (-0.04, 0.04));
    assert_eq!(v.end_stop_n_per_m, Some(200_000.0));
    assert!(v.tire_lift_off);
    assert_eq!(nl.settings.bump.height_m, 0.08);
    for var in &nl.variants {
        if let Damper::SemiActive { actuator_hz, .. } = var.damper {
            assert_eq!(actuator_hz, Some(15.0), "{}", var.name);
        }
    }
}

/// The RON text of the default project with `from` replaced by `to` (exactly once).
fn edited(from: &str, to: &str) -> String {
    let text = to_ron_string(&book());
    assert_eq!(
        text.matches(from).count(),
        1,
        "pattern {from:?} must be unique"
    );
    text.replacen(from, to, 1)
}

/// Every error message of loading + validating `text`, as one string.
fn all_errors(text: &str) -> String {
    match load_str(text, "broken.ron") {
        Err(e) => e.to_string(),
        Ok(p) => validate(&p)
            .iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join("\n"),
    }
}

#[test]
fn broken_inputs_give_errors_that_name_the_field() {
    let full = to_ron_string(&book());
    let truncated = full[..full.len() / 2].to_string();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "truncated file",
            truncated,
            vec!["broken.ron:", "variants["],
        ),
        (
            "string where a number goes",
            edited("m_body_kg: 100.0", "m_body_kg: \"heavy\""),
            vec!["broken.ron:", "vehicles[0].m_body_kg"],
        ),
        (
            "unknown field",
            edited("tire_lift_off: false,", "tire_lift_off: false, colour: 3,"),
            vec!["broken.ron:", "colour"],
        ),
        (
            "negative mass",
            edited("m_wheel_kg: 20.0", "m_wheel_kg: -20.0"),
            vec![
                "vehicles[0].m_wheel_kg",
                "[0.001, 1000000] kg",
                "got -20 kg",
            ],
        ),
        (
            "c_min > c_max",
            edited(
                "c_max: 4300.0,\n                actuator_hz: None,\n                controller_rate_hz: None,\n                law: Skyhook,",
                "c_max: 800.0,\n                actuator_hz: None,\n                controller_rate_hz: None,\n                law: Skyhook,",
            ),
            vec!["variants[3].damper.c_min", "c_max"],
        ),
        (
            "NaN",
            edited("k_tire_n_per_m: 150000.0", "k_tire_n_per_m: NaN"),
            vec!["vehicles[0].k_tire_n_per_m", "NaN"],
        ),
        (
            "alpha NaN",
            edited("alpha: 0.5", "alpha: NaN"),
            vec!["variants[4].damper.law.alpha", "[0, 1]"],
        ),
        (
            "infinite damping",
            edited("c: 1500.0", "c: inf"),
            vec!["variants[1].damper.c", "finite"],
        ),
        (
            "empty variant list",
            to_ron_string(&Project {
                variants: vec![],
                ..book()
            }),
            vec!["variants:", "at least one variant", "settings.reference"],
        ),
        (
            "unknown reference",
            edited(
                "reference: \"passive-cnom\"",
                "reference: \"passive-c-nom\"",
            ),
            vec!["settings.reference", "passive-c-nom"],
        ),
        (
            "unknown vehicle",
            edited(
                "name: \"pdd\",\n            vehicle: \"motorcycle\"",
                "name: \"pdd\",\n            vehicle: \"moped\"",
            ),
            vec!["variants[9].vehicle", "moped"],
        ),
        (
            "duplicate variant names",
            edited("name: \"hybrid\"", "name: \"skyhook\""),
            vec!["variants[6].name", "unique", "variants[3]"],
        ),
        (
            "absurd grid size",
            edited("points: 100,", "points: 100000000,"),
            vec!["settings.sine_sweep.points", "[2, 2000]", "100000000"],
        ),
        (
            "dt too large",
            edited("dt_s: 0.0001", "dt_s: 0.01"),
            vec!["settings.dt_s", "motorcycle", "Hz"],
        ),
        (
            "version 99",
            edited("version: 7,", "version: 99,"),
            vec!["broken.ron", "newer version", "99"],
        ),
        (
            "version 0",
            edited("version: 7,", "version: 0,"),
            vec!["broken.ron", "version 0 is not supported"],
        ),
        (
            "missing field",
            edited("            m_body_kg: 100.0,\n", ""),
            vec!["broken.ron:", "m_body_kg"],
        ),
        ("empty file", String::new(), vec!["broken.ron:"]),
        (
            "not RON at all",
            "{\"version\": 1}".to_string(),
            vec!["broken.ron:"],
        ),
    ];
    for (what, text, needles) in cases {
        let errors = all_errors(&text);
        assert!(!errors.is_empty(), "{what}: no error");
        for needle in needles {
            assert!(
                errors.contains(needle),
                "{what}: expected {needle:?} in:\n{errors}"
            );
        }
    }
}

#[test]
fn parse_errors_carry_line_and_column() {
    let text = edited("m_body_kg: 100.0", "m_body_kg: \"heavy\"");
    let line = text
        .lines()
        .position(|l| l.contains("\"heavy\""))
        .map(|i| i + 1)
        .unwrap_or(0);
    match load_str(&text, "bike.ron") {
        Err(ProjectError::Parse { origin, message }) => {
            assert_eq!(origin, "bike.ron");
            assert!(
                message.starts_with(&format!("{line}:")),
                "line {line} in {message}"
            );
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    // A newer version is refused whatever the rest of the file holds.
    let next = FORMAT_VERSION + 1;
    let newer = format!("(version: {next}, some_new_field: [1, 2, 3], vehicles: Future(x: 1))");
    match load_str(&newer, "new.ron") {
        Err(e @ ProjectError::NewerVersion { found, .. }) => {
            assert_eq!(found, next);
            assert!(e.to_string().contains("newer version"), "{e}");
        }
        other => panic!("expected NewerVersion, got {other:?}"),
    }
}

#[test]
fn validation_reports_every_problem_at_once() {
    let mut p = book();
    p.vehicles[0].m_body_kg = 0.0;
    p.vehicles[0].stroke_min_m = 0.01;
    p.vehicles[0].end_stop_n_per_m = Some(-1.0);
    if let Damper::SemiActive {
        c_min,
        actuator_hz,
        controller_rate_hz,
        law,
        ..
    } = &mut p.variants[5].damper
    {
        *c_min = -1.0;
        *actuator_hz = Some(1000.0); // 2π·1000·1e-4 = 0.63 > 0.25
        *controller_rate_hz = Some(20_000.0); // above 1/dt
        *law = ControlLaw::Hybrid { beta: 1.5 };
    }
    p.settings.sine_sweep.f_min_hz = 40.0; // above f_max
    p.settings.sine_sweep.amplitude_m = 0.0;
    p.settings.noise.skip_s = 60.0;
    p.settings.noise.welch_resolution_hz = f64::NAN;
    p.settings.bump.height_m = 0.0;
    p.settings.bump.start_s = 1.95; // bump ends after the test
    p.settings.tradeoff.c_low = 20_000.0;
    p.settings.tradeoff.points = 1;
    p.settings.comfort_band_hz = 40.0;
    let issues = validate(&p);
    let paths: Vec<&str> = issues.iter().map(|i| i.path.as_str()).collect();
    for expected in [
        "vehicles[0].m_body_kg",
        "vehicles[0].stroke_min_m",
        "vehicles[0].end_stop_n_per_m",
        "variants[5].damper.c_min",
        "variants[5].damper.actuator_hz",
        "variants[5].damper.controller_rate_hz",
        "variants[5].damper.law.beta",
        "settings.sine_sweep.f_min_hz",
        "settings.sine_sweep.amplitude_m",
        "settings.noise.skip_s",
        "settings.noise.welch_resolution_hz",
        "settings.bump.height_m",
        "settings.bump.duration_s",
        "settings.tradeoff.c_low",
        "settings.tradeoff.points",
    ] {
        assert!(
            paths.contains(&expected),
            "{expected} missing from {paths:?}"
        );
    }
    for issue in &issues {
        assert!(
            issue.message.contains("got"),
            "message should state the value: {issue}"
        );
    }
}

#[test]
fn time_step_dependent_limits() {
    // The end-stop raises the wheel mode: sqrt(360000/20)/2π = 21.4 Hz → dt <= 0.94 ms.
    let mut p = load_str(examples::NONLINEAR, "n").unwrap_or_else(|e| panic!("{e}"));
    p.settings.dt_s = 0.0009;
    assert!(validate(&p).is_empty(), "{:?}", validate(&p));
    p.settings.dt_s = 0.001;
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "settings.dt_s" && i.message.contains("\"motorcycle\"")),
        "{issues:?}"
    );
    // The 15 Hz actuator lag is fine at 1e-4 s but not beyond 2π·f·dt = 0.25.
    p.settings.dt_s = 0.0009;
    if let Damper::SemiActive { actuator_hz, .. } = &mut p.variants[3].damper {
        *actuator_hz = Some(50.0); // 2π·50·0.0009 = 0.28
    }
    assert!(
        validate(&p)
            .iter()
            .any(|i| i.path == "variants[3].damper.actuator_hz")
    );

    // Damping too stiff for the step: c·(1/m + 1/M)·dt must stay <= 1, i.e. c <= 166 667
    // N·s/m on the motorcycle at 1e-4 s.
    let mut p = book();
    p.variants[2].damper = Damper::Passive { c: 1.6e5 };
    assert!(validate(&p).is_empty());
    p.variants[2].damper = Damper::Passive { c: 1.7e5 };
    assert!(
        validate(&p)
            .iter()
            .any(|i| i.path == "variants[2].damper.c" && i.message.contains("dt_s")),
    );

    // A grid that is valid point by point but far too long in total.
    let mut p = book();
    p.settings.sine_sweep.f_min_hz = 0.01;
    p.settings.sine_sweep.points = 2000;
    p.settings.sine_sweep.periods = 1000;
    assert!(
        validate(&p)
            .iter()
            .any(|i| i.path == "settings.sine_sweep" && i.message.contains("s of simulation")),
    );
}

#[test]
fn atomic_save_replaces_the_whole_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("study.ron");
    // A longer file first, so that a non-truncating write would leave a tail behind.
    let long = "// old\n".repeat(10_000);
    std::fs::write(&path, &long).expect("write");
    let p = book();
    save_file(&p, &path).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(&path).expect("read back");
    assert_eq!(text, to_ron_string(&p));
    assert!(!text.contains("// old"));
    // Nothing but the target in the directory: the temporary file was renamed away.
    let entries: Vec<_> = std::fs::read_dir(dir.path())
        .expect("list")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("study.ron")]);
}

#[test]
fn saving_into_a_missing_directory_fails_and_leaves_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = dir.path().join("no-such-dir");
    let path = missing.join("study.ron");
    let err = save_file(&book(), &path).err();
    match err {
        Some(ProjectError::Io { path: p, .. }) => assert_eq!(p, path),
        other => panic!("expected an IO error, got {other:?}"),
    }
    assert!(!missing.exists());
    assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 0);
}

#[test]
fn failed_save_leaves_the_original_untouched() {
    // Saving over a directory fails at the rename; the directory and its content survive
    // and no temporary file is left behind.
    let dir = tempfile::tempdir().expect("temp dir");
    let target = dir.path().join("study.ron");
    std::fs::create_dir(&target).expect("mkdir");
    std::fs::write(target.join("keep.txt"), "keep").expect("write");
    assert!(save_file(&book(), &target).is_err());
    assert_eq!(
        std::fs::read_to_string(target.join("keep.txt")).unwrap_or_default(),
        "keep"
    );
    assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
}

#[test]
fn loading_does_not_validate_but_load_and_validate_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bad.ron");
    let mut p = book();
    p.vehicles[0].m_body_kg = -1.0;
    p.settings.reference = "nobody".into();
    save_file(&p, &path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(load_file(&path).unwrap_or_else(|e| panic!("{e}")), p);
    match load_and_validate_file(&path) {
        Err(ProjectError::Invalid { origin, issues }) => {
            assert!(origin.ends_with("bad.ron"));
            assert_eq!(issues.len(), 2, "{issues:?}");
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
    let missing = dir.path().join("missing.ron");
    let err = load_file(&missing)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.contains("missing.ron"), "{err}");
}

/// The field table is the validation's: for every numeric field of the book study, a value
/// outside the table's range is refused at exactly that field's typed path.
#[test]
fn every_field_outside_its_table_range_is_refused_at_that_field() {
    use suspension_engine::project::fields::{FieldPath, Owner};
    let base = project::examples::default_project();
    let mut owners = vec![Owner::Vehicle(0), Owner::Settings];
    owners.extend((0..base.variants.len()).map(Owner::Variant));
    let mut checked = 0;
    for owner in owners {
        for fp in FieldPath::all_of(owner) {
            let spec = fp.field.spec();
            let r = spec.range;
            let mut outside = vec![f64::NAN];
            if r.lo.is_finite() {
                outside.push(if r.lo_closed {
                    r.lo - 1.0 - r.lo.abs() * 0.01
                } else {
                    r.lo
                });
            }
            if r.hi.is_finite() && r.hi < 1e18 {
                outside.push(if r.hi_closed {
                    r.hi + 1.0 + r.hi.abs() * 0.01
                } else {
                    r.hi
                });
            }
            for v in outside {
                let mut p = base.clone();
                if !fp.set(&mut p, v) {
                    continue;
                }
                if spec.integer && v.is_nan() {
                    continue;
                }
                if spec.integer && v < 0.0 {
                    // Whole-number fields cannot hold a negative value at all.
                    continue;
                }
                let issues = suspension_engine::validation::validate(&p);
                assert!(
                    issues.iter().any(|i| i.field == Some(fp)),
                    "{fp} = {v} is outside {} but was not refused there: {issues:?}",
                    r.describe(spec.unit)
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 60, "only {checked} cases checked");
}

// --- format version 1 ---------------------------------------------------------------------

fn v1_dir() -> std::path::PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join("tests")
        .join("data")
        .join("v1")
}

/// Every project file of format version `v` kept under tests/data/v<v>.
fn data_files(v: u32) -> Vec<std::path::PathBuf> {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join("tests/data")
        .join(format!("v{v}"));
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "version-{v} files: {files:?}");
    files
}

/// Every version-1 file kept under tests/data/v1.
fn v1_files() -> Vec<std::path::PathBuf> {
    data_files(1)
}

#[test]
fn every_version_1_file_loads_saves_as_the_current_version_and_reloads_equal() {
    let dir = tempfile::tempdir().expect("temp dir");
    for path in v1_files() {
        let text = std::fs::read_to_string(&path).expect("read");
        assert!(
            text.contains("version: 1,"),
            "{}: not a version-1 file",
            path.display()
        );
        let p = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.version, FORMAT_VERSION);
        assert!(
            validate(&p).is_empty(),
            "{}: {:?}",
            path.display(),
            validate(&p)
        );
        // What version 1 could not say is at the defaults that reproduce it.
        let s = &p.settings;
        assert!(s.iso_tests.is_empty() && s.noise.iso_road.is_none());
        assert_eq!(s.ride, project::RideSettings::default());
        // The shipped example of the same name is the same project in the new version.
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let shipped = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .join("projects")
            .join(name);
        if shipped.exists() {
            let example = load_file(&shipped).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(as_older_versions_compute(example, &p), p, "{name}");
        }
        let saved = dir.path().join(name);
        save_file(&p, &saved).unwrap_or_else(|e| panic!("{e}"));
        let again = std::fs::read_to_string(&saved).expect("read");
        assert!(
            again.contains(&format!("version: {FORMAT_VERSION},")),
            "{again}"
        );
        assert_eq!(
            load_file(&saved).unwrap_or_else(|e| panic!("{e}")),
            p,
            "{name}"
        );
    }
}

#[test]
fn a_version_1_file_using_a_newer_field_is_refused_naming_it() {
    let text = std::fs::read_to_string(v1_dir().join("car.ron")).expect("read");
    let with_iso = text.replacen(
        "tradeoff: (",
        "iso_tests: [(name: \"a\", duration_s: 60.0)],\n        tradeoff: (",
        1,
    );
    let e = load_str(&with_iso, "old.ron").expect_err("a version-2 field in a version-1 file");
    let msg = e.to_string();
    assert!(
        msg.contains("old.ron") && msg.contains("settings.iso_tests") && msg.contains("version"),
        "{msg}"
    );
    // Written with its default value, a newer field is still not a version-1 field.
    let with_ride = text.replacen(
        "tradeoff: (",
        "ride: (weighting: Wk),\n        tradeoff: (",
        1,
    );
    let e = load_str(&with_ride, "old.ron").expect_err("ride in a version-1 file");
    assert!(e.to_string().contains("settings.ride"), "{e}");
}

/// The shipped example `example` as a file of an older format version computes it: with
/// Algorithm 1's fixed settling rule and the bound on the simulator's grid (what `migrated`,
/// the older file loaded, must say).
fn as_older_versions_compute(mut example: Project, migrated: &Project) -> Project {
    assert_eq!(migrated.settings.sine_sweep.steady_tolerance, 0.0);
    example.settings.sine_sweep.steady_tolerance = 0.0;
    if let (Some(a), Some(b)) = (
        example.settings.optimal_bound.as_mut(),
        &migrated.settings.optimal_bound,
    ) {
        // Before version 6 the bound was optimised on the simulator's grid to 1e-5; the
        // shipped example optimises coarse to fine to 1e-4.
        assert_eq!((b.coarsening, b.fine_iterations, b.tolerance), (1, 0, 1e-5));
        assert_eq!((a.coarsening, a.fine_iterations, a.tolerance), (0, 0, 1e-4));
        (a.coarsening, a.tolerance) = (b.coarsening, b.tolerance);
    }
    example
}

/// Every version-2 file kept under tests/data/v2 (the examples as version 2 wrote them).
fn v2_files() -> Vec<std::path::PathBuf> {
    data_files(2)
}

#[test]
fn every_version_2_file_loads_as_the_shipped_example_and_saves_as_the_current_version() {
    let dir = tempfile::tempdir().expect("temp dir");
    for path in v2_files() {
        let text = std::fs::read_to_string(&path).expect("read");
        assert!(text.contains("version: 2,"), "{}", path.display());
        let p = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.version, FORMAT_VERSION);
        assert!(
            validate(&p).is_empty(),
            "{}: {:?}",
            path.display(),
            validate(&p)
        );
        assert!(p.settings.optimal_bound.is_none());
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let shipped = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .join("projects")
            .join(name);
        let example = load_file(&shipped).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            as_older_versions_compute(example, &p),
            p,
            "{name}: the shipped example is the same project"
        );
        let saved = dir.path().join(name);
        save_file(&p, &saved).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            load_file(&saved).unwrap_or_else(|e| panic!("{e}")),
            p,
            "{name}"
        );
    }
}

#[test]
fn a_version_2_file_using_a_version_3_field_or_law_is_refused_naming_it() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("tests/data/v2");
    let text = std::fs::read_to_string(dir.join("book-motorcycle.ron")).expect("read");
    let with_bound = text.replacen(
        "tradeoff: (",
        "optimal_bound: Some((frontier_points: 3)),\n        tradeoff: (",
        1,
    );
    let e = load_str(&with_bound, "old.ron").expect_err("a version-3 field in version 2");
    let msg = e.to_string();
    assert!(
        msg.contains("old.ron")
            && msg.contains("settings.optimal_bound")
            && msg.contains("version 3")
            && msg.contains("declares version 2"),
        "{msg}"
    );
    let with_lq = text.replacen(
        "law: Pdd",
        "law: Lq(q_a: 1.0, q_d: 1e4, q_t: 0.0, r: 0.0)",
        1,
    );
    assert_ne!(with_lq, text);
    let e = load_str(&with_lq, "old.ron").expect_err("the Lq law in version 2");
    assert!(
        e.to_string().contains("Lq") && e.to_string().contains("law"),
        "{e}"
    );
    // The same text declared as version 3 loads.
    let current = with_bound.replacen("version: 2,", "version: 3,", 1);
    assert!(load_str(&current, "new.ron").is_ok());
}

#[test]
fn a_version_3_file_using_an_mr_damper_is_refused_naming_it() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("tests/data/v3");
    let text = std::fs::read_to_string(dir.join("book-motorcycle.ron")).expect("read");
    let with_mr = text.replacen(
        "law: Skyhook,",
        "law: Skyhook,\n                mr: Some((model: BoucWen(()), v_max: 2.25)),",
        1,
    );
    assert_ne!(with_mr, text);
    let e = load_str(&with_mr, "old.ron").expect_err("an MR damper in version 3");
    let msg = e.to_string();
    assert!(
        msg.contains("old.ron")
            && msg.contains("variants[3].damper.mr")
            && msg.contains("version 4")
            && msg.contains("declares version 3"),
        "{msg}"
    );
    // Version 2 and 1 files are refused the same way.
    let v2 = with_mr.replacen("version: 3,", "version: 2,", 1);
    let msg = load_str(&v2, "old.ron").expect_err("version 2").to_string();
    assert!(
        msg.contains("variants[3].damper.mr") && msg.contains("version 4"),
        "{msg}"
    );
    // The same text declared as version 4 loads, with the published damper.
    let current = with_mr.replacen("version: 3,", "version: 4,", 1);
    let p = load_str(&current, "new.ron").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        p.variants[3].damper.mr(),
        Some(&suspension_engine::project::MrDamper::bouc_wen())
    );
}

/// The coarse version-1 study gives, cell for cell, the tables the version-1 program wrote
/// for it (kept in tests/data/v1/coarse-book.expected; the current program writes more
/// columns after those, names a column with a unit by its old name and the unit
/// (`zdd` → `zdd_per_s4`, `c_passive` → `c_passive_ns_per_m`) and writes a number in its
/// shortest form (`1` for `1.0`, `0` for `-0.0`): the same value).
#[test]
fn a_version_1_study_gives_the_results_of_the_version_1_program() {
    use suspension_engine::{output, runner};
    let p = load_file(&v1_dir().join("coarse-book.ron")).unwrap_or_else(|e| panic!("{e}"));
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let r = runner::run_project(
        &p,
        &suspension_engine::pipeline::Analysis::ALL,
        &|_| {},
        &cancel,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let tables = [
        ("fr_alg1.csv", output::fr_alg1_csv(&p, &r)),
        ("fr_alg2.csv", output::fr_alg2_csv(&p, &r)),
        ("indexes.csv", output::indexes_csv(&p, &r)),
        ("summary.csv", output::summary_csv(&p, &r)),
        ("tradeoff.csv", output::tradeoff_csv(&r)),
    ];
    let expected_dir = v1_dir().join("coarse-book.expected");
    for (name, table) in tables {
        let now = table.unwrap_or_else(|e| panic!("{name}: {e}"));
        let then = std::fs::read_to_string(expected_dir.join(name)).expect(name);
        let (now, then): (Vec<&str>, Vec<&str>) = (now.lines().collect(), then.lines().collect());
        assert_eq!(now.len(), then.len(), "{name}: rows");
        for (k, (a, b)) in now.iter().zip(&then).enumerate() {
            let old: Vec<&str> = b.split(',').collect();
            let new: Vec<&str> = a.split(',').take(old.len()).collect();
            assert_eq!(new.len(), old.len(), "{name} line {}", k + 1);
            for (n, o) in new.iter().zip(&old) {
                let same = if k == 0 {
                    n == o || n.strip_prefix(o).is_some_and(|unit| unit.starts_with('_'))
                } else {
                    n == o
                        || matches!(
                            (n.parse::<f64>(), o.parse::<f64>()),
                            (Ok(x), Ok(y)) if x == y
                        )
                };
                assert!(same, "{name} line {}: {n} for {o}\n{a}\n{b}", k + 1);
            }
        }
    }
}

#[test]
fn iso_road_inputs_are_refused_naming_the_field_and_range() {
    let base = load_str(examples::ISO_ROADS, "iso-roads.ron").unwrap_or_else(|e| panic!("{e}"));
    assert!(validate(&base).is_empty(), "{:?}", validate(&base));
    type Edit = fn(&mut Project);
    let cases: [(&str, Edit, &[&str]); 7] = [
        (
            "speed 0",
            |p| p.settings.iso_tests[0].road.speed_m_s = 0.0,
            &[
                "settings.iso_tests[0].road.speed_m_s",
                "[0.1, 100]",
                "got 0",
            ],
        ),
        (
            "negative n1",
            |p| p.settings.iso_tests[1].road.n_min_cycles_per_m = -0.01,
            &[
                "settings.iso_tests[1].road.n_min_cycles_per_m",
                "[0.0001, 100]",
            ],
        ),
        (
            "n1 above n2",
            |p| p.settings.iso_tests[2].road.n_min_cycles_per_m = 3.0,
            &[
                "settings.iso_tests[2].road.n_min_cycles_per_m",
                "0 < n1 < n2",
            ],
        ),
        (
            "custom level not finite",
            |p| {
                p.settings.iso_tests[0].road.class = project::RoadClass::Custom {
                    gd_n0_m3: f64::NAN,
                    waviness: 2.0,
                }
            },
            &["settings.iso_tests[0].road.class.gd_n0_m3", "(0, 0.1]"],
        ),
        (
            "record too long",
            |p| p.settings.iso_tests[0].duration_s = 3000.0,
            &["settings.iso_tests[0].road", "8388608", "samples"],
        ),
        (
            "duplicate name",
            |p| p.settings.iso_tests[1].name = p.settings.iso_tests[0].name.clone(),
            &["settings.iso_tests[1].name", "unique"],
        ),
        (
            "random road on a band beyond the sample rate",
            |p| {
                p.settings.noise.iso_road = Some(project::IsoRoad {
                    speed_m_s: 100.0,
                    n_max_cycles_per_m: 50.0,
                    ..project::IsoRoad::default()
                })
            },
            &[
                "settings.noise.iso_road.n_max_cycles_per_m",
                "quarter of the sample rate",
            ],
        ),
    ];
    for (what, edit, needles) in cases {
        let mut p = base.clone();
        edit(&mut p);
        let all: Vec<String> = validate(&p).iter().map(|i| i.to_string()).collect();
        let text = all.join("\n");
        for n in needles {
            assert!(text.contains(n), "{what}: {n:?} not in\n{text}");
        }
    }
}

#[test]
fn every_version_3_file_loads_as_the_shipped_example() {
    for path in data_files(3) {
        let text = std::fs::read_to_string(&path).expect("read");
        assert!(text.contains("version: 3,"), "{}", path.display());
        let p = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.version, FORMAT_VERSION);
        assert!(
            validate(&p).is_empty(),
            "{}: {:?}",
            path.display(),
            validate(&p)
        );
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let shipped = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .join("projects")
            .join(name);
        let example = load_file(&shipped).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            as_older_versions_compute(example, &p),
            p,
            "{name}: the shipped example is the same project"
        );
    }
}

#[test]
fn a_version_5_file_keeps_its_methods_and_may_not_use_version_6_fields() {
    let shipped =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("projects/optimal-bound.ron");
    let text = std::fs::read_to_string(shipped).expect("read");
    // The shipped file as version 5 wrote it: without the version-6 fields, and here
    // without a tolerance either.
    let v5: String = text
        .replacen("version: 7,", "version: 5,", 1)
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !(l.starts_with("coarsening:")
                || l.starts_with("fine_iterations:")
                || l.starts_with("tolerance:")
                || l.starts_with("steady_tolerance:"))
        })
        .collect::<Vec<_>>()
        .join("\n");
    let p = load_str(&v5, "old.ron").unwrap_or_else(|e| panic!("{e}"));
    let b = p.settings.optimal_bound.expect("the bound");
    assert_eq!((b.coarsening, b.fine_iterations, b.tolerance), (1, 0, 1e-5));
    assert_eq!(p.settings.sine_sweep.steady_tolerance, 0.0);
    assert_eq!(p.version, FORMAT_VERSION);
    let stated = v5.replacen(
        "frontier_points: 11,",
        "frontier_points: 11, tolerance: 1e-3,",
        1,
    );
    let p = load_str(&stated, "old.ron").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.settings.optimal_bound.map(|b| b.tolerance), Some(1e-3));
    for (section, field) in [
        ("optimal_bound", "coarsening: 4,"),
        ("optimal_bound", "fine_iterations: 30,"),
        ("sine_sweep", "steady_tolerance: 1e-6,"),
    ] {
        let at = if section == "sine_sweep" {
            "settle_min_s: 5.0,"
        } else {
            "frontier_points: 11,"
        };
        let newer = v5.replacen(at, &format!("{at} {field}"), 1);
        let e = load_str(&newer, "old.ron").expect_err("a version-6 field in version 5");
        let msg = e.to_string();
        let name = field.split(':').next().unwrap_or_default();
        assert!(
            msg.contains(&format!("settings.{section}.{name}"))
                && msg.contains("version 6")
                && msg.contains("declares version 5"),
            "{msg}"
        );
    }
}

/// Every comment of `text`, as written.
fn comments_of(text: &str) -> Vec<String> {
    suspension_engine::project::preserve::comments(text)
}

#[test]
fn the_comments_of_every_example_survive_edits_a_save_and_a_reload() {
    use suspension_engine::project::{Damper, laid_out_text, save_file_laid_out};
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in suspension_engine::project::examples::ALL {
        let original = load_str(text, name).expect("loads");
        let comments = comments_of(text);
        assert!(comments.len() > 5, "{name} has {} comments", comments.len());
        // Unchanged, the file is written back with every comment (and the fields it
        // leaves at their defaults written out).
        let same = laid_out_text(&original, Some(text)).expect("writes");
        assert!(same.dropped.is_empty(), "{name}: {:?}", same.dropped);
        assert_eq!(load_str(&same.text, name).expect("reloads"), original);
        let kept = comments_of(&same.text);
        assert!(comments.iter().all(|c| kept.contains(c)), "{name}");
        // Edited the way the window edits: a number, a name, a damper's value, a variant
        // added and one removed, a setting.
        let mut p = original.clone();
        p.name.push_str(" (edited)");
        p.settings.dt_s *= 0.5;
        if let Some(v) = p.vehicles.first_mut() {
            v.name.push('2');
            let old = v.name.trim_end_matches('2').to_string();
            for variant in &mut p.variants {
                if variant.vehicle == old {
                    variant.vehicle = v.name.clone();
                }
            }
        }
        if let Some(Damper::Passive { c }) = p.variants.first_mut().map(|v| &mut v.damper) {
            *c += 1.0;
        }
        let mut added = p.variants[0].clone();
        added.name = "added".into();
        p.variants.push(added);
        if p.variants.len() > 3 {
            let last_but = p.variants.len() - 2;
            if p.variants[last_but].name != p.settings.reference {
                p.variants.remove(last_but);
            }
        }
        let path = dir.path().join(name);
        let out = save_file_laid_out(&p, &path, Some(text)).expect("saved");
        assert_eq!(out.note, None, "{name}: {:?}", out.note);
        let written = std::fs::read_to_string(&path).expect("read back");
        assert_eq!(written, out.text);
        // It reads back as the edited project…
        let back = load_str(&written, name).expect("reloads");
        assert_eq!(back, p, "{name}");
        // …with every comment of the file, but those inside the removed variant.
        let kept = comments_of(&written);
        for c in &comments {
            assert!(
                kept.contains(c) || out.dropped.contains(c),
                "{name}: the comment {c:?} was lost"
            );
        }
        let removed = original.variants.len() + 1 - p.variants.len();
        if removed == 0 {
            assert!(out.dropped.is_empty(), "{name}: dropped {:?}", out.dropped);
        }
        // Saved again from what was written, nothing more is lost.
        let again = laid_out_text(&back, Some(&written)).expect("writes");
        assert_eq!(again.text, written, "{name}");
    }
}
