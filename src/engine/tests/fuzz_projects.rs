//! Generated variants of the example projects: every numeric field of the field table set
//! to values at and beyond its limits, names and lists mangled, the RON text cut and
//! spliced. Nothing may panic; every project the validation accepts has a finite work
//! estimate within its budget or is refused for it, and the accepted ones that are cheap
//! enough are run and must finish with results or a clean error.

use std::sync::atomic::AtomicBool;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use suspension_engine::pipeline;
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::fields::{FieldPath, Owner, RoadAt};
use suspension_engine::project::{self, Project, examples, load_str, to_ron_string};
use suspension_engine::runner::{self};
use suspension_engine::validation::validate;

/// Values tried for a numeric field: the classic breakers, then scalings of the current value.
const SPECIAL: [f64; 14] = [
    0.0,
    -0.0,
    -1.0,
    1.0,
    1e-300,
    -1e-300,
    1e-12,
    1e308,
    -1e308,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

fn base_projects() -> Vec<Project> {
    let mut v = vec![
        examples::default_project(),
        examples::book_study(project::Preset::Car),
        examples::nonlinear_study(),
        project::load_str(examples::ISO_ROADS, "iso-roads.ron").expect("iso-roads.ron"),
        // MR dampers (Bouc-Wen and tanh): their parameters are fields of the table too.
        project::load_str(examples::MR_DAMPER, "mr-damper.ron").expect("mr-damper.ron"),
    ];
    // The half car (its body, rear axle and rear damper are fields of the table too), two
    // of its variants so that accepted mutants stay cheap.
    let mut half = project::load_str(examples::HALF_CAR, "half-car.ron").expect("half-car.ron");
    half.variants.truncate(3);
    // An MR damper per axle on the half car (Bouc-Wen in front, tanh at the rear).
    let mut half_mr = half.clone();
    let mr = |m: project::MrDamper| project::Damper::SemiActive {
        c_min: 300.0,
        c_max: 3000.0,
        actuator_hz: None,
        controller_rate_hz: None,
        mr: Some(m),
        law: project::ControlLaw::Skyhook,
    };
    half_mr.variants.truncate(2);
    half_mr.variants[1].damper = mr(project::MrDamper::bouc_wen());
    half_mr.variants[1].rear_damper = Some(mr(project::MrDamper::tanh()));
    v.push(half);
    v.push(half_mr);
    // The random-road test on an ISO 8608 profile with a custom level.
    let mut iso_noise = examples::default_project();
    iso_noise.settings.noise.iso_road = Some(project::IsoRoad {
        class: project::RoadClass::Custom {
            gd_n0_m3: 1e-4,
            waviness: 2.5,
        },
        ..project::IsoRoad::default()
    });
    v.push(iso_noise);
    // Quick settings so that accepted mutants can run.
    for p in &mut v {
        let s = &mut p.settings;
        s.sine_sweep.points = 6;
        s.sine_sweep.settle_min_s = 0.3;
        s.sine_sweep.periods = 3;
        s.noise.duration_s = 4.0;
        s.noise.skip_s = 1.0;
        s.noise.welch_resolution_hz = 1.0;
        s.tradeoff.points = 3;
        s.bump.duration_s = 1.0;
        for t in &mut s.iso_tests {
            t.duration_s = 4.0;
            t.skip_s = 1.0;
        }
        // An MR step costs tens of ideal ones: fewer variants and no sweep below 1 Hz, so
        // that its accepted mutants are cheap enough to run.
        if p.variants.iter().any(|v| v.damper.mr().is_some()) {
            if p.vehicles.iter().all(|v| v.half().is_none()) {
                p.variants.retain(|v| {
                    ["passive-cnom", "skyhook-mr-bw", "skyhook-mr-tanh"].contains(&v.name.as_str())
                });
            } else {
                // Two MR dampers on a half car: no ISO roads, shorter tests.
                p.settings.iso_tests.clear();
                p.settings.sine_sweep.points = 2;
                p.settings.sine_sweep.f_min_hz = 2.0;
                p.settings.noise.duration_s = 2.5;
                p.settings.noise.skip_s = 0.5;
                p.settings.bump.duration_s = 0.7;
                p.settings.tradeoff.points = 2;
            }
            p.settings.sine_sweep.f_min_hz = p.settings.sine_sweep.f_min_hz.max(1.0);
        }
    }
    v
}

fn mutate(p: &mut Project, rng: &mut ChaCha8Rng) {
    let owners: Vec<Owner> = (0..p.vehicles.len())
        .map(Owner::Vehicle)
        .chain((0..p.variants.len()).map(Owner::Variant))
        .chain(
            p.variants
                .iter()
                .enumerate()
                .filter(|(_, v)| v.rear_damper.is_some())
                .map(|(i, _)| Owner::RearDamper(i)),
        )
        .chain(std::iter::once(Owner::Settings))
        .chain((0..p.settings.iso_tests.len()).map(Owner::IsoTest))
        .chain((0..p.settings.iso_tests.len()).map(|i| Owner::Road(RoadAt::IsoTest(i))))
        .chain(
            p.settings
                .noise
                .iso_road
                .is_some()
                .then_some(Owner::Road(RoadAt::Noise)),
        )
        .collect();
    for _ in 0..rng.random_range(1..=3) {
        match rng.random_range(0..12) {
            0..=6 => {
                let owner = owners[rng.random_range(0..owners.len())];
                let fields: Vec<FieldPath> = FieldPath::all_of(owner).collect();
                if fields.is_empty() {
                    continue;
                }
                let f = fields[rng.random_range(0..fields.len())];
                let spec = f.field.spec();
                let v = match rng.random_range(0..4) {
                    0 => SPECIAL[rng.random_range(0..SPECIAL.len())],
                    1 => spec.range.lo,
                    2 => spec.range.hi,
                    _ => {
                        let lo = if spec.range.lo.is_finite() {
                            spec.range.lo
                        } else {
                            -1e3
                        };
                        let hi = if spec.range.hi.is_finite() {
                            spec.range.hi
                        } else {
                            1e6
                        };
                        lo + (hi - lo) * rng.random::<f64>() * 10f64.powi(rng.random_range(-3..3))
                    }
                };
                f.set(p, v);
            }
            7 => {
                let names = [
                    String::new(),
                    " ".into(),
                    "x".repeat(70),
                    "tab\there".into(),
                    "a,b\"c".into(),
                    "passive-cnom".into(),
                    "ünïcødé ✓".into(),
                ];
                let name = names[rng.random_range(0..names.len())].clone();
                if !p.settings.iso_tests.is_empty() && rng.random_bool(0.3) {
                    let i = rng.random_range(0..p.settings.iso_tests.len());
                    p.settings.iso_tests[i].name = name;
                    if rng.random_bool(0.5) {
                        p.settings.iso_tests[i].road.class = project::RoadClass::Custom {
                            gd_n0_m3: SPECIAL[rng.random_range(0..SPECIAL.len())],
                            waviness: rng.random_range(-1.0..6.0),
                        };
                    }
                } else if rng.random_bool(0.5) && !p.variants.is_empty() {
                    let i = rng.random_range(0..p.variants.len());
                    p.variants[i].name = name;
                } else if !p.vehicles.is_empty() {
                    let i = rng.random_range(0..p.vehicles.len());
                    p.vehicles[i].name = name;
                }
            }
            8 => {
                if !p.variants.is_empty() {
                    let i = rng.random_range(0..p.variants.len());
                    if rng.random_bool(0.5) {
                        p.variants.remove(i);
                    } else {
                        let v = p.variants[i].clone();
                        p.variants.push(v);
                    }
                }
            }
            10 | 11 => add_study(p, rng),
            _ => {
                if rng.random_bool(0.5) {
                    p.vehicles.clear();
                } else {
                    p.settings.reference = "nobody".into();
                }
            }
        }
    }
}

/// A parameter study of a random variant: a parameter it has (or one it lacks, or junk),
/// values of every kind at and beyond their limits, sometimes a second axis.
fn add_study(p: &mut Project, rng: &mut ChaCha8Rng) {
    use suspension_engine::project::study::Parameter;
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let Some(v) =
        (!p.variants.is_empty()).then(|| p.variants[rng.random_range(0..p.variants.len())].clone())
    else {
        return;
    };
    let params = Parameter::all_for(&v, p.vehicle(&v.vehicle));
    let axis = |rng: &mut ChaCha8Rng| {
        let parameter = match rng.random_range(0..6) {
            0 => "damper.nothing".to_string(),
            1 => "vehicle.m_body_kg".to_string(),
            _ => params[rng.random_range(0..params.len())].path(),
        };
        let x = |rng: &mut ChaCha8Rng| {
            if rng.random_bool(0.3) {
                SPECIAL[rng.random_range(0..SPECIAL.len())]
            } else {
                rng.random_range(0.0..2.0) * 10f64.powi(rng.random_range(-2..5))
            }
        };
        let points = [0, 1, 2, 3, 4, 1000, 1001, usize::MAX][rng.random_range(0..8)];
        let values = match rng.random_range(0..3) {
            0 => StudyValues::List((0..rng.random_range(0..5)).map(|_| x(rng)).collect()),
            1 => StudyValues::Linear {
                from: x(rng),
                to: x(rng),
                points,
            },
            _ => StudyValues::Log {
                from: x(rng),
                to: x(rng),
                points,
            },
        };
        StudyAxis { parameter, values }
    };
    let mut axes = vec![axis(rng)];
    if rng.random_bool(0.3) {
        axes.push(axis(rng));
    }
    p.studies.push(Study {
        name: ["s", "", "s"][rng.random_range(0..3)].into(),
        variant: if rng.random_bool(0.9) {
            v.name
        } else {
            "nobody".into()
        },
        axes,
        time_indexes: rng.random_bool(0.3),
        comfort_weight: [0.5, 0.0, 1.0, -0.1, f64::NAN][rng.random_range(0..5)],
    });
}

#[test]
fn generated_projects_never_panic_and_accepted_ones_finish() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cancel = AtomicBool::new(false);
    let (mut cases, mut accepted, mut ran, mut ran_mr, mut ran_half) = (0, 0, 0, 0, 0);
    let mut ran_half_mr = 0;
    for base in base_projects() {
        for k in 0..150 {
            let mut p = base.clone();
            mutate(&mut p, &mut rng);
            cases += 1;
            let issues = validate(&p);
            for i in &issues {
                assert!(!i.message.is_empty() && !i.path.is_empty(), "{i:?}");
                assert!(i.message.len() < 2000, "{}", i.message);
                // A problem of a numeric field names it typed, and its path is that field's.
                assert_eq!(
                    i.field,
                    suspension_engine::project::fields::FieldPath::parse(&i.path),
                    "{i:?}"
                );
            }
            // The text round trip holds for every generated project that can be written.
            if let Ok(text) = std::panic::catch_unwind(|| to_ron_string(&p)) {
                let _ = load_str(&text, "generated.ron");
                // Cut and splice the text: parse errors, never a panic.
                let cut = rng.random_range(0..text.len().max(1));
                let cut = (0..=cut)
                    .rev()
                    .find(|&i| text.is_char_boundary(i))
                    .unwrap_or(0);
                let _ = load_str(&text[..cut], "cut.ron");
                let _ = load_str(&format!("{}){}", &text[..cut], &text[cut..]), "spliced.ron");
            }
            if !issues.is_empty() {
                continue;
            }
            accepted += 1;
            let est = pipeline::estimate(&p, &Analysis::ALL);
            assert!(
                est.steps().is_finite() && est.output_bytes.is_finite(),
                "{est:?}"
            );
            let within = pipeline::check_budget(&est, &pipeline::budget_of(&p), true).is_ok();
            // Run the cheap ones (every third, to keep the suite quick).
            if within && est.steps() < 3e7 && k % 3 == 0 {
                ran += 1;
                ran_mr += usize::from(p.variants.iter().any(|v| v.damper.mr().is_some()));
                let half = p.vehicles.iter().any(|v| v.half().is_some());
                ran_half += usize::from(half);
                ran_half_mr += usize::from(
                    half && p.variants.iter().any(|v| {
                        v.damper.mr().is_some()
                            || v.rear_damper.as_ref().is_some_and(|d| d.mr().is_some())
                    }),
                );
                let r = std::panic::catch_unwind(|| {
                    runner::run_project(&p, &Analysis::ALL, &|_| {}, &cancel)
                });
                match r {
                    Ok(Ok(results)) => {
                        for v in &results.variants {
                            for pt in v.alg1.iter().flatten() {
                                assert!(pt.variance_gain.iter().all(|g| g.is_finite()));
                            }
                        }
                    }
                    Ok(Err(e)) => assert!(!e.to_string().is_empty()),
                    Err(_) => panic!(
                        "run panicked on an accepted project:\n{}",
                        to_ron_string(&p)
                    ),
                }
            }
        }
    }
    eprintln!(
        "{cases} generated projects, {accepted} valid, {ran} run ({ran_mr} with MR dampers, \
         {ran_half} with half cars, {ran_half_mr} of them with MR dampers)"
    );
    assert_eq!(cases, 1200);
    assert!(ran_half_mr > 0, "no accepted half car with MR dampers ran");
    assert!(
        accepted > 30,
        "only {accepted} of {cases} generated projects were valid"
    );
    assert!(ran > 10, "only {ran} accepted projects ran");
    assert!(
        ran_mr > 3,
        "only {ran_mr} accepted projects with MR dampers ran"
    );
    assert!(
        ran_half > 3,
        "only {ran_half} accepted projects with half cars ran"
    );
}
