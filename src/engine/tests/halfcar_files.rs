//! Half cars in project files: the format, its migration, the field table and validation.

use suspension_engine::project::fields::{Field, FieldPath, Owner};
use suspension_engine::project::{
    Axle, Damper, FORMAT_VERSION, HalfCar, Preset, ProjectError, VehicleKind, book_study, load_str,
    to_ron_string,
};
use suspension_engine::validate;

fn half_car_project() -> suspension_engine::Project {
    let mut p = book_study(Preset::MotorcycleFront);
    let v = &mut p.vehicles[0];
    v.kind = VehicleKind::Half(HalfCar {
        pitch_inertia_kg_m2: 430.9,
        a_m: 1.116,
        b_m: 1.232,
        seat_x_m: 0.3,
        rear: Axle {
            m_wheel_kg: 49.7,
            k_spring_n_per_m: 32_500.0,
            k_tire_n_per_m: 181_000.0,
            stroke_min_m: -0.08,
            stroke_max_m: 0.08,
            end_stop_n_per_m: None,
            tire_lift_off: false,
        },
        comfort_at: suspension_engine::project::ComfortPoint::Seat,
        corner: suspension_engine::project::Corner::Front,
    });
    p.variants[0].rear_damper = Some(Damper::Passive { c: 1600.0 });
    p
}

#[test]
fn a_quarter_car_file_writes_neither_kind_nor_rear_damper() {
    let text = to_ron_string(&book_study(Preset::MotorcycleFront));
    assert!(!text.contains("kind"), "a quarter car writes no kind");
    assert!(!text.contains("rear_damper"));
    let back = load_str(&text, "book").expect("loads");
    assert_eq!(back, book_study(Preset::MotorcycleFront));
}

#[test]
fn a_half_car_goes_through_a_file_unchanged() {
    let p = half_car_project();
    let text = to_ron_string(&p);
    assert!(text.contains("Half("), "{text}");
    let back = load_str(&text, "half").expect("loads");
    assert_eq!(back, p);
}

#[test]
fn an_older_file_with_a_half_car_is_refused_naming_the_version() {
    let text = to_ron_string(&half_car_project()).replacen(
        &format!("version: {FORMAT_VERSION}"),
        "version: 4",
        1,
    );
    match load_str(&text, "old.ron") {
        Err(ProjectError::Parse { origin, message }) => {
            assert_eq!(origin, "old.ron");
            assert!(
                message.contains("vehicles[0].kind") && message.contains("version 5"),
                "{message}"
            );
        }
        other => panic!("refused, got {other:?}"),
    }
    // Without the half car (and the version-6 steady-state rule) a version-4 file loads as
    // it always did: with the fixed settling rule.
    let old: String = to_ron_string(&book_study(Preset::MotorcycleFront))
        .replacen(&format!("version: {FORMAT_VERSION}"), "version: 4", 1)
        .lines()
        .filter(|l| !l.trim_start().starts_with("steady_tolerance:"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut expected = book_study(Preset::MotorcycleFront);
    expected.settings.sine_sweep.steady_tolerance = 0.0;
    assert_eq!(load_str(&old, "v4").expect("migrates"), expected);
}

#[test]
fn the_half_car_fields_are_in_the_field_table() {
    let mut p = half_car_project();
    for (field, want) in [
        (Field::PitchInertia, 430.9),
        (Field::AxleA, 1.116),
        (Field::AxleB, 1.232),
        (Field::SeatX, 0.3),
        (Field::RearMWheel, 49.7),
        (Field::RearKSpring, 32_500.0),
    ] {
        let at = FieldPath::vehicle(0, field);
        assert_eq!(at.get(&p), Some(want), "{at}");
        assert_eq!(FieldPath::parse(&at.to_string()), Some(at));
        assert!(at.set(&mut p, want * 1.5));
        assert_eq!(at.get(&p), Some(want * 1.5));
    }
    // A quarter car has none of them.
    let q = book_study(Preset::MotorcycleFront);
    assert_eq!(FieldPath::vehicle(0, Field::AxleA).get(&q), None);
    // The rear damper's fields are the damper fields under `rear_damper`.
    let rear = FieldPath {
        owner: Owner::RearDamper(0),
        field: Field::C,
    };
    assert_eq!(rear.to_string(), "variants[0].rear_damper.c");
    assert_eq!(FieldPath::parse("variants[0].rear_damper.c"), Some(rear));
    assert_eq!(rear.get(&p), Some(1600.0));
    assert_eq!(FieldPath::variant(0, Field::C).get(&p), Some(900.0));
    assert_eq!(rear.get(&q), None, "no rear damper, no field");
}

fn issues_at(p: &suspension_engine::Project, path: &str) -> Vec<String> {
    validate(p)
        .into_iter()
        .filter(|i| i.path == path)
        .map(|i| i.message)
        .collect()
}

#[test]
fn validation_names_each_half_car_field_and_its_range() {
    let mut p = half_car_project();
    if let VehicleKind::Half(h) = &mut p.vehicles[0].kind {
        h.pitch_inertia_kg_m2 = -1.0;
        h.seat_x_m = 2.0;
        h.rear.k_tire_n_per_m = f64::NAN;
    }
    let inertia = issues_at(&p, "vehicles[0].kind.pitch_inertia_kg_m2");
    assert!(inertia.iter().any(|m| m.contains("0.001")), "{inertia:?}");
    let seat = issues_at(&p, "vehicles[0].kind.seat_x_m");
    assert!(
        seat.iter()
            .any(|m| m.contains("wheelbase") && m.contains("1.116")),
        "{seat:?}"
    );
    assert!(!issues_at(&p, "vehicles[0].kind.rear.k_tire_n_per_m").is_empty());
    p.settings.speed_m_s = 0.0;
    assert!(!issues_at(&p, "settings.speed_m_s").is_empty());
}

#[test]
fn a_quarter_car_s_rear_damper_is_refused() {
    let mut q = book_study(Preset::MotorcycleFront);
    q.variants[2].rear_damper = Some(Damper::Passive { c: 1000.0 });
    let rear = issues_at(&q, "variants[2].rear_damper");
    assert!(rear.iter().any(|m| m.contains("one damper")), "{rear:?}");
}

/// The book study's variants on one side of the published mid-size car, coarse.
fn half_study() -> suspension_engine::Project {
    let mut p = book_study(Preset::MotorcycleFront);
    let mut v = suspension_engine::project::examples::mid_size_car_side();
    v.name = p.vehicles[0].name.clone();
    p.vehicles[0] = v;
    for var in &mut p.variants {
        if let Damper::Passive { c } = &mut var.damper {
            // The book's motorcycle dampings on a car's corner: scale them.
            *c *= 1.5;
        }
    }
    p.settings.sine_sweep.points = 16;
    p.settings.sine_sweep.f_min_hz = 0.5;
    p.settings.sine_sweep.f_max_hz = 20.0;
    p.settings.comfort_band_hz = 20.0;
    p.settings.roadholding_band_hz = 20.0;
    p.settings.noise.duration_s = 25.0;
    p.settings.noise.skip_s = 2.0;
    p.settings.tradeoff.points = 6;
    p
}

#[test]
fn a_half_car_project_validates_and_runs_through_the_pipeline() {
    use std::sync::atomic::AtomicBool;
    use suspension_engine::pipeline::Analysis;
    let p = half_study();
    let issues = validate(&p);
    assert!(issues.is_empty(), "{issues:?}");
    let analyses = [
        Analysis::Alg1,
        Analysis::Bump,
        Analysis::Noise,
        Analysis::Tradeoff,
    ];
    let r = suspension_engine::run_project(&p, &analyses, &|_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"));
    for (v, res) in p.variants.iter().zip(&r.variants) {
        assert!(res.errors.is_empty(), "{}: {:?}", v.name, res.errors);
        assert_eq!(res.alg1.as_ref().map(Vec::len), Some(16), "{}", v.name);
        assert!(res.bump.is_some() && res.noise.is_some(), "{}", v.name);
        assert!(res.indexes.jt_comfort.is_some(), "{}", v.name);
    }
    // A passive variant's Algorithm 1 through the pipeline is its analytic response (the
    // seat acceleration, the front tire) with the delay at the project's speed.
    let i = p
        .variants
        .iter()
        .position(|v| matches!(v.damper, Damper::Passive { .. }))
        .expect("a passive variant");
    let res = &r.variants[i];
    let lin = res
        .linear
        .as_ref()
        .and_then(|l| l.response.clone())
        .expect("analytic");
    let half = suspension_engine::halfcar::HalfPlant::new(&p.vehicles[0]).expect("half car");
    let Damper::Passive { c } = p.variants[i].damper else {
        unreachable!()
    };
    let direct = half.linear([c, c]);
    for pt in res.alg1.as_ref().expect("alg1") {
        let h = direct.response(
            pt.f_hz,
            half.delay_s(p.settings.speed_m_s),
            &[
                suspension_engine::halfcar::HalfOutput::SeatAcc,
                suspension_engine::halfcar::HalfOutput::TireDeflection(0),
            ],
        );
        for (o, hk) in [(1, h[0]), (2, h[1])] {
            let db = 10.0 * (pt.first_harmonic[o] / hk.norm_sqr()).log10();
            assert!(db.abs() < 0.02, "output {o} at {} Hz: {db} dB", pt.f_hz);
        }
    }
    // The run's other corner (the rear) and the pitch, from the same simulations, are
    // their analytic responses too.
    let extra = res
        .alg1_half
        .as_ref()
        .expect("a half car's other corner and pitch");
    assert_eq!(extra.len(), res.alg1.as_ref().map_or(0, Vec::len));
    for (pt, x) in res.alg1.as_ref().expect("alg1").iter().zip(extra) {
        use suspension_engine::halfcar::HalfOutput as O;
        let h = direct.response(
            pt.f_hz,
            half.delay_s(p.settings.speed_m_s),
            &[
                O::Body(1),
                O::SeatAcc,
                O::TireDeflection(1),
                O::Deflection(1),
                O::PitchAcc,
            ],
        );
        for (o, ho) in h.iter().take(4).enumerate() {
            let db = 10.0 * (x.other.first_harmonic[o] / ho.norm_sqr()).log10();
            assert!(
                db.abs() < 0.02,
                "rear output {o} at {} Hz: {db} dB",
                pt.f_hz
            );
        }
        let db = 10.0 * (x.pitch[1] / h[4].norm_sqr()).log10();
        assert!(db.abs() < 0.02, "pitch at {} Hz: {db} dB", pt.f_hz);
        let dphi = (x.pitch[2] - h[4].arg()).sin().abs();
        assert!(dphi < 5e-3, "pitch phase at {} Hz", pt.f_hz);
    }
    assert_eq!(lin.gain[1].len(), lin.f_hz.len());
    // Half-car modes with the body's node are in the analytics.
    let modes = &res.linear.as_ref().expect("linear").half_modes;
    assert_eq!(modes.first().map(|m| m.1.len()), Some(4));
    // The trade-off sweep runs on the half car.
    assert!(r.tradeoff.as_ref().is_some_and(|t| t.points.len() == 6));
}

#[test]
fn the_speed_moves_a_half_car_s_results_and_not_a_quarter_car_s() {
    use suspension_engine::pipeline::keys::variant_key;
    use suspension_engine::pipeline::kinds::ResultKind;
    let p = half_study();
    let mut faster = p.clone();
    faster.settings.speed_m_s = 30.0;
    assert_ne!(
        variant_key(&p, 0, ResultKind::Alg1),
        variant_key(&faster, 0, ResultKind::Alg1)
    );
    // An ISO 8608 road is driven at its own speed: the project's leaves its keys alone.
    let mut iso = p.clone();
    iso.settings.iso_tests = vec![suspension_engine::project::IsoTest {
        name: "B".into(),
        road: suspension_engine::project::IsoRoad::default(),
        duration_s: 20.0,
        skip_s: 2.0,
        profile: None,
    }];
    iso.settings.noise.iso_road = Some(suspension_engine::project::IsoRoad::default());
    let mut iso_faster = iso.clone();
    iso_faster.settings.speed_m_s = 30.0;
    for kind in [ResultKind::Iso(0), ResultKind::Noise] {
        assert_eq!(
            variant_key(&iso, 0, kind),
            variant_key(&iso_faster, 0, kind),
            "{kind:?}"
        );
    }
    assert_ne!(
        variant_key(&iso, 0, ResultKind::Bump),
        variant_key(&iso_faster, 0, ResultKind::Bump)
    );
    let q = book_study(Preset::MotorcycleFront);
    let mut qf = q.clone();
    qf.settings.speed_m_s = 30.0;
    assert_eq!(
        variant_key(&q, 0, ResultKind::Alg1),
        variant_key(&qf, 0, ResultKind::Alg1)
    );
}

#[test]
fn a_study_sweeps_a_half_car_s_geometry_and_its_rear_damper() {
    use std::sync::atomic::AtomicBool;
    use suspension_engine::pipeline::Analysis;
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let mut p = half_study();
    let passive = p
        .variants
        .iter()
        .position(|v| matches!(v.damper, Damper::Passive { .. }))
        .expect("a passive variant");
    let name = p.variants[passive].name.clone();
    p.settings.reference = name.clone();
    let Damper::Passive { c } = p.variants[passive].damper else {
        unreachable!()
    };
    p.studies = vec![
        Study {
            name: "rear".into(),
            variant: name.clone(),
            axes: vec![StudyAxis {
                parameter: "rear_damper.c".into(),
                values: StudyValues::List(vec![c, 2.0 * c]),
            }],
            time_indexes: false,
            comfort_weight: 0.5,
        },
        Study {
            name: "seat".into(),
            variant: name.clone(),
            axes: vec![StudyAxis {
                parameter: "vehicle.kind.seat_x_m".into(),
                values: StudyValues::List(vec![-1.0, 0.3, 1.0]),
            }],
            time_indexes: false,
            comfort_weight: 0.5,
        },
    ];
    // The variant's rear damper is "as the front" (None): a rear_damper study needs one.
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "studies[0].axes[0].parameter"),
        "{issues:?}"
    );
    p.variants[passive].rear_damper = Some(Damper::Passive { c });
    let issues = validate(&p);
    assert!(issues.is_empty(), "{issues:?}");
    let r = suspension_engine::run_project(
        &p,
        &[Analysis::Alg1, Analysis::Study],
        &|_| {},
        &AtomicBool::new(false),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rear = &r.studies[0];
    // The point at the variant's own rear damping is the variant: index 1 against itself.
    let own = rear.points[0].indexes.jt_comfort.expect("computed");
    assert!((own - 1.0).abs() < 1e-12, "{own}");
    let stiffer = rear.points[1].indexes.jt_comfort.expect("computed");
    assert!(
        (stiffer - 1.0).abs() > 1e-3,
        "a stiffer rear damper changed nothing"
    );
    // The seat moves the comfort acceleration: three different comfort indexes.
    let seat: Vec<f64> = r.studies[1]
        .points
        .iter()
        .map(|x| x.indexes.jt_comfort.expect("computed"))
        .collect();
    assert!(
        (seat[0] - seat[1]).abs() > 1e-3 && (seat[1] - seat[2]).abs() > 1e-3,
        "{seat:?}"
    );
    // The seat at 0.3 m is the variant's own: 1.
    assert!((seat[1] - 1.0).abs() < 1e-12, "{seat:?}");
    // A quarter car's variant has no half-car parameter to sweep.
    let mut q = book_study(Preset::MotorcycleFront);
    q.studies = vec![Study {
        name: "a".into(),
        variant: q.variants[0].name.clone(),
        axes: vec![StudyAxis {
            parameter: "vehicle.kind.a_m".into(),
            values: StudyValues::List(vec![1.0, 2.0]),
        }],
        time_indexes: false,
        comfort_weight: 0.5,
    }];
    assert!(!issues_at(&q, "studies[0].axes[0].parameter").is_empty());
}

#[test]
fn an_iso_test_reports_the_half_car_s_pitch_and_its_rotational_weighting() {
    // Class B at 20 m/s, 120 s: the pitch RMS of the run's summary is ∫|H_θ̈|²G df with the
    // delay, and its We-weighted RMS is ∫|We|²|H_θ̈|²G df (both within 3 %).
    use std::sync::atomic::AtomicBool;
    use suspension_engine::analysis::weighting::{Weighting, response};
    use suspension_engine::halfcar::{HalfOutput, HalfPlant};
    use suspension_engine::pipeline::Analysis;
    use suspension_engine::project::{IsoRoad, IsoTest, RoadClass};
    let mut p = half_study();
    let i = p
        .variants
        .iter()
        .position(|v| matches!(v.damper, Damper::Passive { .. }))
        .expect("a passive variant");
    p.variants[i].rear_damper = None;
    p.settings.reference = p.variants[i].name.clone();
    p.settings.iso_tests = vec![IsoTest {
        name: "class B".into(),
        road: IsoRoad {
            class: RoadClass::B,
            speed_m_s: 20.0,
            ..IsoRoad::default()
        },
        duration_s: 120.0,
        skip_s: 10.0,
        profile: None,
    }];
    let r = suspension_engine::run_project(&p, &[Analysis::Iso], &|_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"));
    let (outcome, _) = r.variants[i].iso[0].clone().expect("ran");
    let pitch = outcome.test.summary.pitch.expect("a half car's pitch");
    let Damper::Passive { c } = p.variants[i].damper else {
        unreachable!()
    };
    let plant = HalfPlant::new(&p.vehicles[0]).expect("half car");
    let lin = plant.linear([c, c]);
    let (gd0, w) = RoadClass::B.level();
    let g = |f: f64| gd0 * (f / 20.0 / 0.1).powf(-w) / 20.0;
    let (l1, l2) = ((0.011_f64 * 20.0).ln(), (2.83_f64 * 20.0).ln());
    let n = 20_000;
    let (mut var, mut wvar) = (0.0, 0.0);
    // The rear corner's (the run reports the front): tire and suspension deflection.
    let mut rear = [0.0; 2];
    for k in 0..=n {
        let f = (l1 + (l2 - l1) * k as f64 / n as f64).exp();
        let wt = if k == 0 || k == n { 0.5 } else { 1.0 } * (l2 - l1) / n as f64 * f * g(f);
        let hs = lin.response(
            f,
            plant.delay_s(20.0),
            &[
                HalfOutput::PitchAcc,
                HalfOutput::TireDeflection(1),
                HalfOutput::Deflection(1),
            ],
        );
        let h = hs[0].norm_sqr();
        var += wt * h;
        wvar += wt * h * response(Weighting::We, f).norm_sqr();
        rear[0] += wt * hs[1].norm_sqr();
        rear[1] += wt * hs[2].norm_sqr();
    }
    let other = outcome.other.as_ref().expect("the rear corner");
    let rms = |s| other.test.summary.rms_of(s).expect("an RMS");
    use suspension_engine::analysis::Signal;
    for (got, want, what) in [
        (pitch.rms_rad_s2, var.sqrt(), "pitch RMS"),
        (pitch.a_w_rad_s2, wvar.sqrt(), "We-weighted pitch RMS"),
        (
            rms(Signal::Zdeft),
            rear[0].sqrt(),
            "rear tire deflection RMS",
        ),
        (
            rms(Signal::Zdef),
            rear[1].sqrt(),
            "rear suspension deflection RMS",
        ),
        (
            other.test.summary.pitch.expect("pitch").rms_rad_s2,
            var.sqrt(),
            "pitch RMS seen from the rear",
        ),
    ] {
        assert!(
            (got / want - 1.0).abs() < 0.03,
            "{what}: {got} rad/s² against ∫ = {want}"
        );
    }
}

#[test]
fn a_study_sweeps_the_driving_speed_of_a_half_car() {
    use std::sync::atomic::AtomicBool;
    use suspension_engine::analysis::{FrPoint, frequency_energies, sine_grid};
    use suspension_engine::halfcar::{HalfOutput, HalfPlant};
    use suspension_engine::pipeline::Analysis;
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let mut p = half_study();
    let passive = p
        .variants
        .iter()
        .position(|v| matches!(v.damper, Damper::Passive { .. }))
        .expect("a passive variant");
    let name = p.variants[passive].name.clone();
    p.settings.reference = name.clone();
    let Damper::Passive { c } = p.variants[passive].damper else {
        unreachable!()
    };
    let speeds = [p.settings.speed_m_s, 8.0, 35.0];
    p.studies = vec![Study {
        name: "speed".into(),
        variant: name.clone(),
        axes: vec![StudyAxis {
            parameter: "settings.speed_m_s".into(),
            values: StudyValues::List(speeds.to_vec()),
        }],
        time_indexes: false,
        comfort_weight: 0.5,
    }];
    let issues = validate(&p);
    assert!(issues.is_empty(), "{issues:?}");
    let r = suspension_engine::run_project(
        &p,
        &[Analysis::Alg1, Analysis::Study],
        &|_| {},
        &AtomicBool::new(false),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // The analytic energies of the passive half car with the delay at speed v (seat
    // acceleration, front tire deflection), on the project's grid.
    let half = HalfPlant::new(&p.vehicles[0]).expect("half car");
    let lin = half.linear([c, c]);
    let energies = |v: f64| {
        let pts: Vec<FrPoint> = sine_grid(&p.settings.sine_sweep)
            .into_iter()
            .map(|f| {
                let h = lin.response(
                    f,
                    half.delay_s(v),
                    &[
                        HalfOutput::Body(0),
                        HalfOutput::SeatAcc,
                        HalfOutput::TireDeflection(0),
                        HalfOutput::Deflection(0),
                    ],
                );
                let g = [0, 1, 2, 3].map(|k| h[k].norm_sqr());
                FrPoint {
                    f_hz: f,
                    variance_gain: g,
                    first_harmonic: g,
                    phase_rad: [0.0; 4],
                }
            })
            .collect();
        frequency_energies(&pts, &p.settings)
    };
    let at_project = energies(speeds[0]);
    let study = &r.studies[0];
    for (k, &v) in speeds.iter().enumerate() {
        let e = energies(v);
        let ix = study.points[k].indexes;
        let jc = ix.jt_comfort.expect("computed");
        let jrh = ix.jt_roadholding.expect("computed");
        let (wc, wr) = (e.0 / at_project.0, e.1 / at_project.1);
        assert!(
            (jc / wc - 1.0).abs() < 2e-3,
            "{v} m/s: J̃c {jc} vs analytic {wc}"
        );
        assert!(
            (jrh / wr - 1.0).abs() < 2e-3,
            "{v} m/s: J̃rh {jrh} vs analytic {wr}"
        );
    }
    // The speed moves the comfort index (the wheelbase filter moves).
    let jc: Vec<f64> = study
        .points
        .iter()
        .map(|x| x.indexes.jt_comfort.unwrap_or(0.0))
        .collect();
    assert!(
        (jc[1] - jc[0]).abs() > 1e-2 && (jc[2] - jc[0]).abs() > 1e-2,
        "{jc:?}"
    );
    // A quarter car has no wheelbase: its variants cannot sweep the speed.
    let mut q = book_study(Preset::MotorcycleFront);
    q.studies = p.studies.clone();
    q.studies[0].variant = q.variants[0].name.clone();
    assert!(!issues_at(&q, "studies[0].axes[0].parameter").is_empty());
    // An out-of-range speed is refused at the axis's values.
    p.studies[0].axes[0].values = StudyValues::List(vec![-1.0]);
    assert!(!issues_at(&p, "studies[0].axes[0].values").is_empty());
}

#[test]
fn a_half_car_s_road_holding_per_axle_and_combined_are_its_analytic_energies() {
    use std::sync::atomic::AtomicBool;
    use suspension_engine::analysis::{FrPoint, frequency_energies, sine_grid};
    use suspension_engine::halfcar::{HalfOutput, HalfPlant};
    use suspension_engine::pipeline::Analysis;
    let mut p = half_study();
    let passive: Vec<(usize, f64)> = p
        .variants
        .iter()
        .enumerate()
        .filter_map(|(i, v)| match v.damper {
            Damper::Passive { c } => Some((i, c)),
            _ => None,
        })
        .collect();
    assert!(passive.len() >= 2, "two passive variants");
    let (ri, c_ref) = passive[0];
    p.settings.reference = p.variants[ri].name.clone();
    let r = suspension_engine::run_project(
        &p,
        &[Analysis::Alg1, Analysis::Noise],
        &|_| {},
        &AtomicBool::new(false),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // The random road's per axle: the front is the run's own Jrh, the rear the other
    // corner's energy against the reference's rear.
    let energies = |k: usize| {
        let o = r.variants[k].noise.as_ref().expect("noise");
        let other = o.other.as_ref().expect("the rear corner");
        (o.energy_zdeft, other.energy_zdeft)
    };
    for &(i, _) in &passive {
        let t = r.variants[i].half_roadholding.expect("per axle").time;
        let ((f, rr), (fr, rrr)) = (energies(i), energies(ri));
        let jrh = r.variants[i].indexes.j_roadholding.expect("Jrh");
        assert!((t[0].unwrap_or(0.0) / jrh - 1.0).abs() < 1e-12);
        assert!((t[1].unwrap_or(0.0) / (rr / rrr) - 1.0).abs() < 1e-12);
        assert!((t[2].unwrap_or(0.0) / ((f + rr) / (fr + rrr)) - 1.0).abs() < 1e-12);
    }
    // Each axle's tire deflection energy of the passive half car, from its analytic
    // response with the delay on the project's grid.
    let half = HalfPlant::new(&p.vehicles[0]).expect("half car");
    let energy = |c: f64, axle: usize| {
        let lin = half.linear([c, c]);
        let pts: Vec<FrPoint> = sine_grid(&p.settings.sine_sweep)
            .into_iter()
            .map(|f| {
                let h = lin.response(
                    f,
                    half.delay_s(p.settings.speed_m_s),
                    &[HalfOutput::TireDeflection(axle)],
                );
                let g = h[0].norm_sqr();
                FrPoint {
                    f_hz: f,
                    variance_gain: [0.0, 0.0, g, 0.0],
                    first_harmonic: [0.0, 0.0, g, 0.0],
                    phase_rad: [0.0; 4],
                }
            })
            .collect();
        frequency_energies(&pts, &p.settings).1
    };
    for &(i, c) in &passive {
        let got = r.variants[i].half_roadholding.expect("per axle").frequency;
        let (f, rr) = (energy(c, 0), energy(c, 1));
        let (fr, rrr) = (energy(c_ref, 0), energy(c_ref, 1));
        let want = [f / fr, rr / rrr, (f + rr) / (fr + rrr)];
        for k in 0..3 {
            let g = got[k].expect("computed");
            assert!(
                (g / want[k] - 1.0).abs() < 2e-3,
                "{}: axle {k}: {g} vs {}",
                p.variants[i].name,
                want[k]
            );
        }
        // The front axle's is the run's own road-holding index (the front is reported).
        let jrh = r.variants[i].indexes.jt_roadholding.expect("J̃rh");
        assert!((got[0].unwrap_or(0.0) / jrh - 1.0).abs() < 1e-12);
    }
    // The passive variants differ at the rear too.
    let (a, b) = (passive[0].0, passive[1].0);
    let ra = r.variants[a].half_roadholding.expect("a").frequency[1].unwrap_or(0.0);
    let rb = r.variants[b].half_roadholding.expect("b").frequency[1].unwrap_or(0.0);
    assert!((ra - rb).abs() > 1e-3, "{ra} {rb}");
}

#[test]
fn the_half_car_example_takes_an_mr_damper_on_each_axle() {
    use suspension_engine::project::{ControlLaw, MrDamper, examples};
    let mut p = load_str(examples::HALF_CAR, "half-car.ron").expect("half-car.ron");
    let mr = |m: MrDamper| Damper::SemiActive {
        c_min: 300.0,
        c_max: 3000.0,
        actuator_hz: None,
        controller_rate_hz: None,
        mr: Some(m),
        law: ControlLaw::Skyhook,
    };
    p.variants[1].damper = mr(MrDamper::bouc_wen());
    p.variants[1].rear_damper = Some(mr(MrDamper::tanh()));
    let issues = validate(&p);
    assert!(issues.is_empty(), "{issues:?}");
    // An actuator lag on an MR damper is refused at the rear damper's field.
    let Some(Damper::SemiActive { actuator_hz, .. }) = &mut p.variants[1].rear_damper else {
        unreachable!()
    };
    *actuator_hz = Some(20.0);
    assert!(
        validate(&p)
            .iter()
            .any(|i| i.path.starts_with("variants[1].rear_damper")),
        "{:?}",
        validate(&p)
    );
}
