//! Parameter studies: their points are variants like any other (same results, same cache
//! keys), a study of the passive damper's `c` is the passive trade-off curve, and bad
//! studies are refused at the field.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use suspension_engine::pipeline::{self, Analysis, Request, ResultKind, ResultStore};
use suspension_engine::project::examples::coarse_book_study;
use suspension_engine::project::study::Parameter;
use suspension_engine::project::{
    self, ControlLaw, Damper, Project, Study, StudyAxis, StudyValues, Variant,
};
use suspension_engine::runner;
use suspension_engine::validation::validate;

fn no() -> AtomicBool {
    AtomicBool::new(false)
}

fn study(name: &str, variant: &str, axes: Vec<(&str, StudyValues)>) -> Study {
    Study {
        name: name.into(),
        variant: variant.into(),
        axes: axes
            .into_iter()
            .map(|(p, values)| StudyAxis {
                parameter: p.into(),
                values,
            })
            .collect(),
        time_indexes: false,
        comfort_weight: 0.5,
    }
}

fn run(p: &Project, analyses: &[Analysis]) -> pipeline::RunResults {
    assert!(validate(p).is_empty(), "{:?}", validate(p));
    runner::run_project(p, analyses, &|_| {}, &no()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_study_of_the_passive_c_is_the_passive_trade_off_curve() {
    let mut p = coarse_book_study();
    let t = p.settings.tradeoff.clone();
    let reference = p.settings.reference.clone();
    p.studies = vec![study(
        "passive c",
        &reference,
        vec![(
            "damper.c",
            StudyValues::Log {
                from: t.c_low,
                to: t.c_high,
                points: t.points,
            },
        )],
    )];
    let r = run(&p, &[Analysis::Alg1, Analysis::Tradeoff, Analysis::Study]);
    let curve = r.tradeoff.expect("trade-off curve");
    let st = &r.studies[0];
    assert_eq!(st.points.len(), t.points);
    assert_eq!(curve.points.len(), t.points);
    for (sp, tp) in st.points.iter().zip(&curve.points) {
        assert_eq!(sp.values[0], tp.c, "the same damping values");
        // Exactly the same simulations, normalised by the same reference.
        assert_eq!(
            sp.indexes.jt_comfort,
            Some(tp.jt_comfort),
            "J̃c at c = {}",
            tp.c
        );
        assert_eq!(
            sp.indexes.jt_roadholding,
            Some(tp.jt_roadholding),
            "J̃rh at c = {}",
            tp.c
        );
    }
    assert_eq!(st.done, t.points);
    // The best point minimises the score, computed here from the indexes.
    let score = |i: usize| {
        let x = &st.points[i].indexes;
        0.5 * x.jt_comfort.unwrap_or(f64::NAN) + 0.5 * x.jt_roadholding.unwrap_or(f64::NAN)
    };
    let best = st.best.expect("a best point");
    for i in 0..st.points.len() {
        assert!(score(best) <= score(i), "best {best} vs {i}");
    }
}

fn sh_la(alpha: f64, c_max: f64, name: &str) -> Variant {
    Variant {
        name: name.into(),
        vehicle: "motorcycle".into(),
        color: [1, 2, 3],
        visible: true,
        damper: Damper::SemiActive {
            c_min: 900.0,
            c_max,
            actuator_hz: None,
            controller_rate_hz: None,
            mr: None,
            law: ControlLaw::SkyhookLa { alpha, c_sky: None },
        },
        rear_damper: None,
    }
}

#[test]
fn study_points_are_the_variants_with_the_same_values() {
    let mut p = coarse_book_study();
    let base = sh_la(0.5, 4300.0, "sh-la base");
    p.variants.push(base.clone());
    let alphas = [0.2, 0.7];
    let c_maxes = [3000.0, 6000.0];
    p.studies = vec![study(
        "alpha x c_max",
        &base.name,
        vec![
            ("damper.law.alpha", StudyValues::List(alphas.to_vec())),
            ("damper.c_max", StudyValues::List(c_maxes.to_vec())),
        ],
    )];
    // The same four values as separate variants.
    let mut separate = p.clone();
    separate.studies.clear();
    for (i, a) in alphas.iter().enumerate() {
        for (j, c) in c_maxes.iter().enumerate() {
            separate.variants.push(sh_la(*a, *c, &format!("v{i}{j}")));
        }
    }
    let points = p.studies[0].points(&p).expect("points");
    assert_eq!(points.len(), 4);
    let n = p.variants.len();
    for (k, point) in points.iter().enumerate() {
        // The last axis varies fastest.
        assert_eq!(point.at, vec![k / 2, k % 2]);
        assert_eq!(point.values, vec![alphas[k / 2], c_maxes[k % 2]]);
        for kind in [ResultKind::Alg1, ResultKind::Noise, ResultKind::Bump] {
            let vehicle = p.vehicle(&point.variant.vehicle).expect("vehicle");
            assert_eq!(
                pipeline::key_of(&p.settings, &point.variant, vehicle, kind),
                pipeline::variant_key(&separate, n + k, kind),
                "point {k}, {kind:?}: the cache key of the separate variant"
            );
        }
    }
    // Planned together, the study adds no job to the separate variants' own.
    let mut both = separate.clone();
    both.studies = p.studies.clone();
    let jobs = |proj: &Project, analyses: &[Analysis]| {
        pipeline::plan(
            proj,
            &Request::all(proj, analyses),
            &mut ResultStore::default(),
        )
        .jobs
        .len()
    };
    assert_eq!(
        jobs(&both, &[Analysis::Alg1, Analysis::Study]),
        jobs(&separate, &[Analysis::Alg1])
    );
    // And they give the same indexes.
    let r_sep = run(&separate, &[Analysis::Alg1]);
    let r_st = run(&p, &[Analysis::Study]);
    for (k, point) in r_st.studies[0].points.iter().enumerate() {
        let v = &r_sep.variants[n + k].indexes;
        assert!(point.indexes.jt_comfort.is_some());
        assert_eq!(point.indexes.jt_comfort, v.jt_comfort, "point {k}");
        assert_eq!(point.indexes.jt_roadholding, v.jt_roadholding, "point {k}");
    }
}

#[test]
fn a_vehicle_parameter_study_runs_each_point_on_its_own_vehicle() {
    let mut p = coarse_book_study();
    p.studies = vec![Study {
        time_indexes: true,
        ..study(
            "wheel mass",
            "add",
            vec![(
                "vehicle.m_wheel_kg",
                StudyValues::List(vec![15.0, 20.0, 30.0]),
            )],
        )
    }];
    let r = run(&p, &[Analysis::Alg1, Analysis::Noise, Analysis::Study]);
    let st = &r.studies[0];
    // 20 kg is the project's own wheel mass: that point is the variant itself.
    let add = p
        .variants
        .iter()
        .position(|v| v.name == "add")
        .expect("add");
    let own = &r.variants[add].indexes;
    assert!(own.jt_comfort.is_some() && own.j_comfort.is_some() && own.j_roadholding.is_some());
    assert_eq!(st.points[1].indexes.jt_comfort, own.jt_comfort);
    assert_eq!(st.points[1].indexes.j_comfort, own.j_comfort);
    assert_eq!(st.points[1].indexes.j_roadholding, own.j_roadholding);
    // A heavier wheel is a different vehicle: different road holding.
    assert_ne!(
        st.points[0].indexes.jt_roadholding,
        st.points[2].indexes.jt_roadholding
    );
    assert!(st.points.iter().all(|x| x.indexes.j_comfort.is_some()));
    // Each point ran on its own copy of the vehicle.
    let points = p.studies[0].points(&p).expect("points");
    for (point, m) in points.iter().zip([15.0, 20.0, 30.0]) {
        assert_eq!(point.vehicle.m_wheel_kg, m);
        assert_eq!(point.vehicle.m_body_kg, p.vehicles[0].m_body_kg);
    }
}

#[test]
fn a_range_shares_the_results_of_variants_typed_with_its_values() {
    let mut p = coarse_book_study();
    p.studies = vec![study(
        "alpha",
        "skyhook-la",
        vec![(
            "damper.law.alpha",
            StudyValues::Linear {
                from: 0.1,
                to: 0.5,
                points: 5,
            },
        )],
    )];
    let points = p.studies[0].points(&p).expect("points");
    let mut typed = p.clone();
    let mut v = p.variant("skyhook-la").expect("skyhook-la").clone();
    v.name = "typed".into();
    if let Damper::SemiActive { law, .. } = &mut v.damper {
        *law = ControlLaw::SkyhookLa {
            alpha: 0.3,
            c_sky: None,
        };
    }
    typed.variants.push(v);
    let vehicle = p.vehicle("motorcycle").expect("vehicle");
    // The third value is 0.3 as typed, not 0.1 + 2·0.1 = 0.30000000000000004.
    assert_eq!(points[2].values[0], 0.3);
    assert_eq!(
        pipeline::key_of(&p.settings, &points[2].variant, vehicle, ResultKind::Alg1),
        pipeline::variant_key(&typed, typed.variants.len() - 1, ResultKind::Alg1)
    );
}

#[test]
fn a_point_the_time_step_cannot_integrate_is_refused() {
    let mut p = coarse_book_study();
    // A stiff enough tire makes the wheel-hop mode too fast for dt = 1e-4 s.
    p.studies = vec![study(
        "tire",
        "skyhook",
        vec![(
            "vehicle.k_tire_n_per_m",
            StudyValues::List(vec![150_000.0, 1e10]),
        )],
    )];
    let issues = validate(&p);
    let hit = issues
        .iter()
        .find(|i| i.path == "studies[0].axes[0].values")
        .unwrap_or_else(|| panic!("{issues:?}"));
    assert!(
        hit.message.contains("vehicle.k_tire_n_per_m = 1e10") && hit.message.contains("dt_s"),
        "{}",
        hit.message
    );
}

#[test]
fn bad_studies_are_refused_at_the_field() {
    let base = coarse_book_study();
    let check = |s: Study, path: &str, words: &[&str]| {
        let mut p = base.clone();
        p.studies = vec![s];
        let issues = validate(&p);
        let hit = issues
            .iter()
            .find(|i| i.path == path)
            .unwrap_or_else(|| panic!("no issue at {path}: {issues:?}"));
        for w in words {
            assert!(
                hit.message.contains(w),
                "{path}: '{}' lacks '{w}'",
                hit.message
            );
        }
    };
    let lin = |a: f64, b: f64, n: usize| StudyValues::Linear {
        from: a,
        to: b,
        points: n,
    };
    check(
        study("s", "nobody", vec![("damper.c", lin(1.0, 2.0, 2))]),
        "studies[0].variant",
        &["nobody"],
    );
    check(
        study("s", "skyhook", vec![("damper.law.alpha", lin(0.0, 1.0, 3))]),
        "studies[0].axes[0].parameter",
        &["skyhook", "damper.c_max"],
    );
    check(
        study(
            "s",
            "skyhook-la",
            vec![("damper.law.alpha", lin(0.0, 1.5, 4))],
        ),
        "studies[0].axes[0].values",
        &["damper.law.alpha = 1.5", "alpha"],
    );
    check(
        study(
            "s",
            "skyhook",
            vec![(
                "damper.c_max",
                StudyValues::Log {
                    from: 0.0,
                    to: 10.0,
                    points: 3,
                },
            )],
        ),
        "studies[0].axes[0].values.from",
        &["above 0"],
    );
    check(
        study(
            "s",
            "skyhook",
            vec![("damper.c_max", lin(1000.0, 2000.0, 0))],
        ),
        "studies[0].axes[0].values.points",
        &["[1, 1000]"],
    );
    check(
        study(
            "s",
            "skyhook",
            vec![
                ("damper.c_max", lin(1000.0, 9000.0, 100)),
                ("vehicle.m_body_kg", lin(50.0, 150.0, 100)),
            ],
        ),
        "studies[0].axes",
        &["2500", "10000"],
    );
    check(
        study(
            "s",
            "skyhook",
            vec![
                ("damper.c_max", lin(1000.0, 9000.0, 3)),
                ("damper.c_max", lin(1000.0, 9000.0, 3)),
            ],
        ),
        "studies[0].axes[1].parameter",
        &["different"],
    );
    check(
        Study {
            comfort_weight: 2.0,
            ..study(
                "s",
                "skyhook",
                vec![("damper.c_max", lin(1000.0, 9000.0, 3))],
            )
        },
        "studies[0].comfort_weight",
        &["[0, 1]"],
    );
    // c_max below c_min at a point.
    check(
        study(
            "s",
            "skyhook",
            vec![("damper.c_max", StudyValues::List(vec![2000.0, 500.0]))],
        ),
        "studies[0].axes[0].values",
        &["damper.c_max = 500"],
    );
}

#[test]
fn every_law_gets_a_family_study_that_validates() {
    let mut p = coarse_book_study();
    for v in &p.variants.clone() {
        let family = Study::family_of(v);
        match v.damper {
            Damper::Passive { .. } => assert!(family.is_none()),
            Damper::SemiActive { .. } => {
                let s = family.expect("a semi-active law's family");
                assert!(Parameter::parse(&s.axes[0].parameter).is_some());
                p.studies.push(s);
            }
        }
    }
    assert!(p.studies.len() >= 5);
    assert!(validate(&p).is_empty(), "{:?}", validate(&p));
}

#[test]
fn the_shipped_tuning_example_validates_and_a_version_3_file_cannot_hold_studies() {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("projects/tuning.ron");
    let p = suspension_engine::validation::load_and_validate_file(&path)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(p.studies.len() >= 5);
    assert!(p.studies.iter().any(|s| s.axes.len() == 2));
    let text = std::fs::read_to_string(&path).expect("read");
    let old = text.replacen("version: 7,", "version: 3,", 1);
    let e = project::load_str(&old, "old.ron").expect_err("studies in a version-3 file");
    assert!(
        e.to_string().contains("studies") && e.to_string().contains("version 4"),
        "{e}"
    );
    // Saved and loaded again, the studies are the same.
    let again = project::load_str(&project::to_ron_string(&p), "again.ron")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.studies, p.studies);
}
