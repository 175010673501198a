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
    // Without the half car a version-4 file loads as it always did.
    let old = to_ron_string(&book_study(Preset::MotorcycleFront)).replacen(
        &format!("version: {FORMAT_VERSION}"),
        "version: 4",
        1,
    );
    assert_eq!(
        load_str(&old, "v4").expect("migrates"),
        book_study(Preset::MotorcycleFront)
    );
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
fn a_run_refuses_a_half_car_variant_and_a_quarter_car_s_rear_damper() {
    let p = half_car_project();
    let at_vehicle = issues_at(&p, "variants[0].vehicle");
    assert!(
        at_vehicle.iter().any(|m| m.contains("half car")),
        "{at_vehicle:?}"
    );
    let mut q = book_study(Preset::MotorcycleFront);
    q.variants[2].rear_damper = Some(Damper::Passive { c: 1000.0 });
    let rear = issues_at(&q, "variants[2].rear_damper");
    assert!(rear.iter().any(|m| m.contains("one damper")), "{rear:?}");
    // And the engine never builds a quarter-car model of a half car.
    let err = suspension_engine::sim::Model::new(&p, &p.variants[0]).expect_err("refused");
    assert!(err.contains("half car"), "{err}");
}
