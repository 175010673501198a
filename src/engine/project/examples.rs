//! Example projects shipped with the program, and the "book study" built in code.
//!
//! The `.ron` texts live in `projects/` at the root of the repository and are embedded here,
//! so that the program can offer them without any file on disk. Tests check that each one
//! loads, validates and round-trips, and that [`book_study`] builds exactly the study of
//! `book-motorcycle.ron` and `car.ron`.

use super::document::{
    ControlLaw, Damper, FORMAT_VERSION, Preset, Project, Settings, Variant, Vehicle,
};
use super::io::load_str;

/// The chapter's study on the motorcycle preset: three passive dampers and every
/// semi-active law.
pub const BOOK_MOTORCYCLE: &str = include_str!("../../../projects/book-motorcycle.ron");
/// The same study on the car preset.
pub const CAR: &str = include_str!("../../../projects/car.ron");
/// The motorcycle with end-stops, tire lift-off, an actuator lag and a larger bump.
pub const NONLINEAR: &str = include_str!("../../../projects/nonlinear.ron");

/// The car on ISO 8608 class A, B and C roads at 20 m/s: passive, skyhook and ADD.
pub const ISO_ROADS: &str = include_str!("../../../projects/iso-roads.ron");

/// The chapter's laws and the clipped-optimal LQ law against the clairvoyant optimal bound
/// and its frontier on the motorcycle's random road.
pub const OPTIMAL_BOUND: &str = include_str!("../../../projects/optimal-bound.ron");

/// The book study's laws with parameter studies: skyhook-LA α, c_max, the hybrid β, the
/// wheel mass under ADD, a map of α × c_max and the passive c.
pub const TUNING: &str = include_str!("../../../projects/tuning.ron");
/// The car with the ideal skyhook against skyhook and groundhook driving the published MR
/// damper (modified Bouc-Wen model and its tanh fit).
pub const MR_DAMPER: &str = include_str!("../../../projects/mr-damper.ron");

/// One side of a published mid-size car as a half car (heave, pitch, the wheelbase delay,
/// the seat): passive, skyhook, groundhook and ADD per axle.
pub const HALF_CAR: &str = include_str!("../../../projects/half-car.ron");

/// Every embedded example as `(file name, text)`.
pub const ALL: [(&str, &str); 8] = [
    ("book-motorcycle.ron", BOOK_MOTORCYCLE),
    ("car.ron", CAR),
    ("nonlinear.ron", NONLINEAR),
    ("iso-roads.ron", ISO_ROADS),
    ("optimal-bound.ron", OPTIMAL_BOUND),
    ("tuning.ron", TUNING),
    ("mr-damper.ron", MR_DAMPER),
    ("half-car.ron", HALF_CAR),
];

/// Ten distinct plot colours (the "tab10" palette), sRGB.
pub const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],  // blue
    [255, 127, 14],  // orange
    [44, 160, 44],   // green
    [214, 39, 40],   // red
    [148, 103, 189], // purple
    [140, 86, 75],   // brown
    [227, 119, 194], // pink
    [127, 127, 127], // grey
    [188, 189, 34],  // olive
    [23, 190, 207],  // cyan
];

/// Colour number `i` of [`PALETTE`], cycling.
pub fn palette_color(i: usize) -> [u8; 3] {
    PALETTE[i % PALETTE.len()]
}

/// Nominal passive damping of the chapter, N·s/m.
pub const C_NOM: f64 = 1500.0;
/// Soft damping of the chapter (`c_min` of the semi-active dampers), N·s/m.
pub const C_MIN: f64 = 900.0;
/// Stiff damping of the chapter (`c_max` of the semi-active dampers), N·s/m.
pub const C_MAX: f64 = 4300.0;

/// The project opened at start-up: the embedded `book-motorcycle.ron`.
///
/// The text is a constant checked by the tests (it parses and validates); should it ever
/// fail to parse, the same study is built in code instead.
pub fn default_project() -> Project {
    load_str(BOOK_MOTORCYCLE, "book-motorcycle.ron")
        .unwrap_or_else(|_| book_study(Preset::MotorcycleFront))
}

/// The chapter's study on a preset vehicle, as "New project" creates it: passive dampers at
/// `c_min`, `c_nom` (the reference) and `c_max`, then every semi-active law on
/// `[c_min, c_max]`, with the default settings of the methods reference.
pub fn book_study(preset: Preset) -> Project {
    let vehicle = preset.vehicle();
    let (name, description) = match preset {
        Preset::MotorcycleFront => (
            "Book study: motorcycle front",
            "The comparison of the methodology chapter on the motorcycle front corner \
             (approximate parameters): passive dampers at c_min, c_nom and c_max, and every \
             semi-active control law on [c_min, c_max]. Reference: passive c_nom.",
        ),
        Preset::Car => (
            "Book study: car",
            "The comparison of the methodology chapter on the Renault Mégane Coupé quarter \
             car: passive dampers at c_min, c_nom and c_max, and every semi-active control law \
             on [c_min, c_max]. Reference: passive c_nom.",
        ),
    };
    let variants = book_variants(&vehicle.name, None);
    Project {
        version: FORMAT_VERSION,
        name: name.into(),
        description: description.into(),
        vehicles: vec![vehicle],
        variants,
        settings: Settings::default(),
        studies: Vec::new(),
    }
}

/// The book study with coarse grids and short tests: the shared fixture of the test suites
/// (engine, print, command line and window), which run it in seconds instead of minutes.
///
/// It is [`book_study`] on the motorcycle preset with, against the defaults of the methods
/// reference:
///
/// | setting                          | coarse | default |
/// |----------------------------------|--------|---------|
/// | `sine_sweep.points`              | 12     | 100     |
/// | `sine_sweep.settle_min_s`        | 1 s    | 5 s     |
/// | `sine_sweep.steady_tolerance`    | 0      | 1e-6    |
/// | `noise.duration_s`               | 12 s   | 60 s    |
/// | `noise.skip_s`                   | 2 s    | 10 s    |
/// | `noise.welch_resolution_hz`      | 0.5 Hz | 0.1 Hz  |
/// | `bump.duration_s`                | 1 s    | 2 s     |
/// | `tradeoff.points`                | 4      | 50      |
///
/// Every other field is the book study's. It is exactly the project of the version-1 file
/// `tests/data/v1/coarse-book.ron` (whose tables the version-1 program wrote are kept in
/// `tests/data/v1/coarse-book.expected`). A test that needs other grids changes them on its
/// copy, where the difference shows:
///
/// ```
/// use suspension_engine::project::{examples::coarse_book_study, load_file};
///
/// let p = coarse_book_study();
/// let v1 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/v1/coarse-book.ron");
/// assert_eq!(load_file(std::path::Path::new(v1)).unwrap(), p);
/// assert!(suspension_engine::validation::validate(&p).is_empty());
///
/// let mut finer = coarse_book_study();
/// finer.settings.sine_sweep.points = 40;
/// ```
pub fn coarse_book_study() -> Project {
    let mut p = book_study(Preset::MotorcycleFront);
    let s = &mut p.settings;
    s.sine_sweep.points = 12;
    s.sine_sweep.settle_min_s = 1.0;
    // The fixed settling rule of the version-1 program whose tables the file keeps.
    s.sine_sweep.steady_tolerance = 0.0;
    s.noise.duration_s = 12.0;
    s.noise.skip_s = 2.0;
    s.noise.welch_resolution_hz = 0.5;
    s.bump.duration_s = 1.0;
    s.tradeoff.points = 4;
    p
}

/// The ten variants of the book study on `vehicle`; `actuator_hz` goes on every
/// semi-active damper.
fn book_variants(vehicle: &str, actuator_hz: Option<f64>) -> Vec<Variant> {
    let semi = |law: ControlLaw| Damper::SemiActive {
        c_min: C_MIN,
        c_max: C_MAX,
        actuator_hz,
        controller_rate_hz: None,
        law,
        mr: None,
    };
    let list: [(&str, Damper, usize); 10] = [
        ("passive-cmin", Damper::Passive { c: C_MIN }, 9),
        ("passive-cnom", Damper::Passive { c: C_NOM }, 7),
        ("passive-cmax", Damper::Passive { c: C_MAX }, 5),
        ("skyhook", semi(ControlLaw::Skyhook), 0),
        (
            "skyhook-la",
            semi(ControlLaw::SkyhookLa {
                alpha: 0.5,
                c_sky: None,
            }),
            4,
        ),
        ("groundhook", semi(ControlLaw::Groundhook), 2),
        ("hybrid", semi(ControlLaw::Hybrid { beta: 0.5 }), 8),
        ("add", semi(ControlLaw::Add), 3),
        ("sh-add", semi(ControlLaw::ShAdd { f_cross_hz: None }), 1),
        ("pdd", semi(ControlLaw::Pdd), 6),
    ];
    list.into_iter()
        .map(|(name, damper, colour)| Variant {
            name: name.into(),
            vehicle: vehicle.into(),
            color: palette_color(colour),
            visible: true,
            damper,
            rear_damper: None,
        })
        .collect()
}

/// The study of `nonlinear.ron`: the motorcycle with end-stops (stroke ±4 cm, 200 kN/m),
/// tire lift-off, a 15 Hz actuator lag on the semi-active dampers and an 8 cm bump.
pub fn nonlinear_study() -> Project {
    let vehicle = Vehicle {
        description: "Motorcycle front corner (approximate values) with end-stops outside a \
                      ±4 cm free stroke and a tire that can leave the road."
            .into(),
        stroke_min_m: -0.04,
        stroke_max_m: 0.04,
        end_stop_n_per_m: Some(200_000.0),
        tire_lift_off: true,
        ..Preset::MotorcycleFront.vehicle()
    };
    let keep = [
        "passive-cmin",
        "passive-cnom",
        "passive-cmax",
        "skyhook",
        "add",
        "sh-add",
        "pdd",
    ];
    let variants = book_variants(&vehicle.name, Some(15.0))
        .into_iter()
        .filter(|v| keep.contains(&v.name.as_str()))
        .collect();
    let mut settings = Settings::default();
    settings.bump.height_m = 0.08;
    Project {
        version: FORMAT_VERSION,
        name: "Nonlinear motorcycle: end-stops, lift-off, actuator lag".into(),
        description: "Where amplitude matters: the motorcycle with end-stops and tire lift-off, \
                      semi-active dampers behind a 15 Hz first-order lag, and an 8 cm bump."
            .into(),
        vehicles: vec![vehicle],
        variants,
        settings,
        studies: Vec::new(),
    }
}

/// One side of the published mid-size car (Mathematical Problems in Engineering 2023,
/// article 6941084, Table 1) as a half car: half its sprung mass and pitch inertia, its axle
/// distances, unsprung masses, springs and tires; the seat 0.3 m ahead of the centre of
/// gravity. Its dampers are 1400 (front) and 1600 N·s/m (rear).
pub fn mid_size_car_side() -> Vehicle {
    Vehicle {
        name: "mid-size car".into(),
        description: "One side of the mid-size car of MPE 2023, article 6941084, Table 1.".into(),
        m_body_kg: 1150.0 / 2.0,
        m_wheel_kg: 30.2,
        k_spring_n_per_m: 30_000.0,
        k_tire_n_per_m: 181_000.0,
        stroke_min_m: -0.08,
        stroke_max_m: 0.08,
        end_stop_n_per_m: None,
        tire_lift_off: false,
        kind: super::VehicleKind::Half(super::HalfCar {
            pitch_inertia_kg_m2: 861.8 / 2.0,
            a_m: 1.116,
            b_m: 1.232,
            seat_x_m: 0.3,
            rear: super::Axle {
                m_wheel_kg: 49.7,
                k_spring_n_per_m: 32_500.0,
                k_tire_n_per_m: 181_000.0,
                stroke_min_m: -0.08,
                stroke_max_m: 0.08,
                end_stop_n_per_m: None,
                tire_lift_off: false,
            },
            comfort_at: super::ComfortPoint::Seat,
            corner: super::Corner::Front,
        }),
    }
}
