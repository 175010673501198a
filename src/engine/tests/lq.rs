//! The clipped-optimal LQ law (methods.md §13): the Riccati solver against the equation itself
//! and the tabulated gains, the clipping, the law in the engine, validation and the
//! project file.

use std::sync::atomic::AtomicBool;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use suspension_engine::analysis::{self, Recording, alg1_point, noise_road};
use suspension_engine::control::{Law, Measurement};
use suspension_engine::lq::{LQ_MIN_DEFLECTION_RATE, LqProblem, Mat4, lq_gain, lyapunov};
use suspension_engine::model::Plant;
use suspension_engine::project::{
    self, ControlLaw, Damper, LqWeights, Preset, Project, Settings, Variant,
};
use suspension_engine::sim::{DamperModel, Model};
use suspension_engine::validation::validate;

fn no_cancel() -> AtomicBool {
    AtomicBool::new(false)
}

fn motorcycle() -> Plant {
    Plant::new(&Preset::MotorcycleFront.vehicle())
}

/// The gains of methods.md §13 on the motorcycle preset.
const TABLE: [(&str, LqWeights, [f64; 4]); 3] = [
    (
        "comfort",
        LqWeights::COMFORT,
        [0.0, -1374.9, -8224.5, 113.64],
    ),
    (
        "balanced",
        LqWeights::BALANCED,
        [0.0, -1566.3, 34006.0, 1043.3],
    ),
    (
        "road holding",
        LqWeights::ROAD_HOLDING,
        [0.0, -2205.4, 2.1479e5, 2570.8],
    ),
];

/// The Riccati residual written out term by term, independently of the solver's own
/// residual function: `‖AᵀP + PA − (PB+N)R⁻¹(BᵀP+Nᵀ) + Q‖ / Σ‖terms‖`.
fn relative_residual(pr: &LqProblem, p: &Mat4) -> f64 {
    let at_p = pr.a.transpose() * p;
    let p_a = p * pr.a;
    let pbn = p * pr.b + pr.n;
    let quad = pbn * pbn.transpose() * (1.0 / pr.r);
    let res = at_p + p_a - quad + pr.q;
    res.norm() / (at_p.norm() + p_a.norm() + quad.norm() + pr.q.norm())
}

#[test]
fn the_riccati_solution_satisfies_the_equation_to_1e_9_relative() {
    let car = Plant::new(&Preset::Car.vehicle());
    let cases = [
        ("motorcycle comfort", motorcycle(), LqWeights::COMFORT),
        ("motorcycle balanced", motorcycle(), LqWeights::BALANCED),
        (
            "motorcycle road holding",
            motorcycle(),
            LqWeights::ROAD_HOLDING,
        ),
        ("car balanced", car.clone(), LqWeights::BALANCED),
        (
            "car with a force weight",
            car,
            LqWeights {
                q_a: 2.0,
                q_d: 5e4,
                q_t: 3e6,
                r: 1e-6,
            },
        ),
        (
            "motorcycle without the acceleration",
            motorcycle(),
            LqWeights {
                q_a: 0.0,
                q_d: 1e4,
                q_t: 1e5,
                r: 1e-4,
            },
        ),
    ];
    for (name, plant, w) in cases {
        let pr = LqProblem::quarter_car(&plant, &w);
        let s = pr.solve().unwrap_or_else(|e| panic!("{name}: {e}"));
        let rel = relative_residual(&pr, &s.p);
        assert!(rel <= 1e-9, "{name}: relative residual {rel:e}");
        assert!(
            (s.p - s.p.transpose()).norm() <= 1e-12 * s.p.norm(),
            "{name}: P not symmetric"
        );
        // The stabilizing solution of a problem with Q̂ ≥ 0 is positive semi-definite.
        let eig = s.p.symmetric_eigenvalues();
        let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(min >= -1e-9 * s.p.norm(), "{name}: P eigenvalues {eig:?}");
    }
}

#[test]
fn the_preset_gains_on_the_motorcycle_match_the_table_to_1e_4() {
    let plant = motorcycle();
    for (name, w, expected) in TABLE {
        let k = lq_gain(&plant, &w).unwrap_or_else(|e| panic!("{name}: {e}"));
        let norm = k.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(k[0].abs() <= 1e-9 * norm, "{name}: K1 = {} not ≈ 0", k[0]);
        for j in 1..4 {
            let rel = (k[j] / expected[j] - 1.0).abs();
            assert!(
                rel <= 1e-4,
                "{name}: K{} = {} against {} ({rel:e})",
                j + 1,
                k[j],
                expected[j]
            );
        }
    }
}

#[test]
fn the_closed_loop_is_stable() {
    for plant in [motorcycle(), Plant::new(&Preset::Car.vehicle())] {
        for (name, w, _) in TABLE {
            let pr = LqProblem::quarter_car(&plant, &w);
            let s = pr.solve().expect("solution");
            let closed = pr.a - pr.b * s.k.transpose();
            for l in closed.complex_eigenvalues().iter() {
                assert!(l.re < 0.0, "{name}: closed-loop eigenvalue {l}");
            }
        }
    }
}

/// The LQ gain minimises the cost: any other stabilizing gain costs more from every
/// initial state (its Lyapunov cost matrix exceeds P).
#[test]
fn any_other_gain_costs_more() {
    let plant = motorcycle();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (name, w, _) in TABLE {
        let pr = LqProblem::quarter_car(&plant, &w);
        let s = pr.solve().expect("solution");
        let mut tried = 0;
        while tried < 50 {
            let dk = nalgebra::Vector4::from_fn(|j, _| {
                s.k[j] * 0.2 * (rng.random::<f64>() - 0.5) + (rng.random::<f64>() - 0.5)
            });
            let k = s.k + dk;
            let ak = pr.a - pr.b * k.transpose();
            if ak.complex_eigenvalues().iter().any(|l| l.re >= 0.0) {
                continue;
            }
            tried += 1;
            let qk = pr.q - pr.n * k.transpose() - k * pr.n.transpose() + k * k.transpose() * pr.r;
            let pk = lyapunov(&ak, &qk).expect("Lyapunov");
            let lyap = ak.transpose() * pk + pk * ak + qk;
            assert!(lyap.norm() <= 1e-9 * qk.norm(), "{name}: Lyapunov residual");
            let extra = (pk - s.p).symmetric_eigenvalues();
            let min = extra.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                min >= -1e-7 * s.p.norm(),
                "{name}: P_K − P has eigenvalue {min}"
            );
        }
    }
}

#[test]
fn the_clipped_coefficient_stays_in_the_bounds() {
    let (c_min, c_max) = (900.0, 4300.0);
    let plant = motorcycle();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut counts = [0usize; 4];
    for (_, w, _) in TABLE {
        let k = lq_gain(&plant, &w).expect("gain");
        let law = Law::Lq { k };
        for n in 0..20_000 {
            let mut sym = |scale: f64| scale * (2.0 * rng.random::<f64>() - 1.0);
            let (zdef, z_dot, zdeft, zt_dot) = (sym(0.05), sym(1.0), sym(0.01), sym(2.0));
            // Some measurements at rounding-level deflection rates.
            let zt_dot = if n % 10 == 0 {
                z_dot - sym(2e-6)
            } else {
                zt_dot
            };
            let m = Measurement {
                z_dot,
                zt_dot,
                zdef,
                zdef_dot: z_dot - zt_dot,
                zdeft,
                z_ddot: 0.0,
            };
            let c = law.decide(&m, c_min, c_max);
            assert!((c_min..=c_max).contains(&c), "c = {c} for {m:?}");
            let force = c * m.zdef_dot;
            let lo = c_min * m.zdef_dot;
            let hi = c_max * m.zdef_dot;
            assert!(
                force >= lo.min(hi) && force <= lo.max(hi),
                "force {force} for {m:?}"
            );
            let u = -(k[0] * zdef + k[1] * z_dot + k[2] * zdeft + k[3] * zt_dot);
            if m.zdef_dot.abs() < LQ_MIN_DEFLECTION_RATE {
                assert_eq!(c, c_min, "tiny żdef: {m:?}");
                counts[0] += 1;
            } else {
                let c_star = u / m.zdef_dot;
                if c_star <= 0.0 {
                    assert_eq!(c, c_min, "c* = {c_star} <= 0: {m:?}");
                    counts[1] += 1;
                } else if c_star < c_min || c_star > c_max {
                    assert_eq!(c, c_star.clamp(c_min, c_max), "c* = {c_star}");
                    counts[2] += 1;
                } else {
                    assert_eq!(c, c_star, "c* = {c_star} inside the bounds");
                    counts[3] += 1;
                }
            }
        }
    }
    // Every branch of the clipping was exercised.
    assert!(counts.iter().all(|&n| n > 100), "{counts:?}");
}

fn project_with(dampers: &[(&str, Damper)]) -> Project {
    let vehicle = Preset::MotorcycleFront.vehicle();
    Project {
        version: project::FORMAT_VERSION,
        name: "lq".into(),
        description: String::new(),
        variants: dampers
            .iter()
            .map(|(n, d)| Variant {
                name: n.to_string(),
                vehicle: vehicle.name.clone(),
                color: [0, 0, 0],
                visible: true,
                damper: d.clone(),
                rear_damper: None,
            })
            .collect(),
        vehicles: vec![vehicle],
        settings: Settings {
            reference: dampers[0].0.to_string(),
            ..Settings::default()
        },
        studies: Vec::new(),
    }
}

fn lq(w: LqWeights) -> Damper {
    Damper::SemiActive {
        mr: None,
        c_min: 900.0,
        c_max: 4300.0,
        actuator_hz: None,
        controller_rate_hz: None,
        law: w.law(),
    }
}

#[test]
fn an_lq_variant_runs_through_the_engine() {
    let p = project_with(&[
        ("passive", Damper::Passive { c: 1500.0 }),
        ("lq", lq(LqWeights::BALANCED)),
    ]);
    assert!(validate(&p).is_empty(), "{:?}", validate(&p));
    let m = Model::new(&p, &p.variants[1]).expect("model");
    let DamperModel::SemiActive { law, .. } = m.damper else {
        panic!("semi-active expected");
    };
    let expected = lq_gain(&m.plant, &LqWeights::BALANCED).expect("gain");
    assert_eq!(law, Law::Lq { k: expected });
    let mut s = p.settings.clone();
    s.sine_sweep.settle_min_s = 2.0;
    for f in [0.8, 2.0, 6.0, 15.0] {
        let pt = alg1_point(&m, &s, f, &no_cancel()).expect("sim");
        assert!(
            pt.variance_gain.iter().all(|g| g.is_finite() && *g > 0.0),
            "{f} Hz: {pt:?}"
        );
    }
    let bump =
        analysis::bump_test(&m, &p.settings, Recording::default(), &no_cancel()).expect("bump");
    assert!(
        bump.summary
            .rms
            .iter()
            .chain(&bump.summary.peak)
            .all(|v| v.is_finite()),
        "{:?}",
        bump.summary
    );
    assert!(bump.summary.peak.iter().any(|v| *v > 0.0));
}

/// Weighting the tire deflection trades comfort for road holding on the random road.
#[test]
fn comfort_weights_give_more_comfort_and_road_holding_weights_more_grip() {
    let mut p = project_with(&[
        ("comfort", lq(LqWeights::COMFORT)),
        ("road-holding", lq(LqWeights::ROAD_HOLDING)),
    ]);
    p.settings.noise.duration_s = 30.0;
    p.settings.noise.skip_s = 5.0;
    let road = noise_road(&p.settings).expect("road");
    let run = |i: usize| {
        let m = Model::new(&p, &p.variants[i]).expect("model");
        analysis::noise_test(&m, &road, &p.settings, Recording::default(), &no_cancel())
            .expect("sim")
    };
    let (comfort, grip) = (run(0), run(1));
    assert!(
        comfort.energy_zdd < grip.energy_zdd,
        "z̈ energy: comfort {} vs road holding {}",
        comfort.energy_zdd,
        grip.energy_zdd
    );
    assert!(
        grip.energy_zdeft < comfort.energy_zdeft,
        "zdeft energy: road holding {} vs comfort {}",
        grip.energy_zdeft,
        comfort.energy_zdeft
    );
}

#[test]
fn validation_refuses_q_d_zero_naming_the_field() {
    let p = project_with(&[(
        "lq",
        lq(LqWeights {
            q_d: 0.0,
            ..LqWeights::BALANCED
        }),
    )]);
    let issues = validate(&p);
    let issue = issues
        .iter()
        .find(|i| i.path == "variants[0].damper.law.q_d")
        .unwrap_or_else(|| panic!("no issue at q_d: {issues:?}"));
    assert!(issue.message.contains("degenerate"), "{}", issue.message);
    assert!(issue.field.is_some(), "q_d is a typed field");
    // The engine refuses it too, with a message instead of a panic.
    let err = Model::new(&p, &p.variants[0]).expect_err("q_d = 0 must fail");
    assert!(err.contains("'lq'") && err.contains("q_d"), "{err}");
}

#[test]
fn validation_checks_every_weight() {
    let bad = [
        (
            "q_a",
            LqWeights {
                q_a: -1.0,
                ..LqWeights::BALANCED
            },
        ),
        (
            "q_t",
            LqWeights {
                q_t: f64::NAN,
                ..LqWeights::BALANCED
            },
        ),
        (
            "r",
            LqWeights {
                r: -1e-3,
                ..LqWeights::BALANCED
            },
        ),
        (
            "q_d",
            LqWeights {
                q_d: 2e12,
                ..LqWeights::BALANCED
            },
        ),
        (
            "q_t",
            LqWeights {
                q_t: f64::INFINITY,
                ..LqWeights::BALANCED
            },
        ),
    ];
    for (field, w) in bad {
        let p = project_with(&[("lq", lq(w))]);
        let issues = validate(&p);
        assert!(
            issues
                .iter()
                .any(|i| i.path == format!("variants[0].damper.law.{field}")),
            "{w:?}: {issues:?}"
        );
        // The engine itself refuses what it cannot solve (a weight above the limit it
        // can: validation refuses it first).
        let solvable = [w.q_a, w.q_d, w.q_t, w.r]
            .iter()
            .all(|x| x.is_finite() && *x >= 0.0);
        assert_eq!(Model::new(&p, &p.variants[0]).is_ok(), solvable, "{w:?}");
    }
    // No input weight at all: R = q_a/M² + r = 0.
    let p = project_with(&[(
        "lq",
        lq(LqWeights {
            q_a: 0.0,
            r: 0.0,
            ..LqWeights::BALANCED
        }),
    )]);
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "variants[0].damper.law.r" && i.message.contains("R = q_a/M² + r")),
        "{issues:?}"
    );
}

#[test]
fn a_project_with_an_lq_variant_round_trips_through_ron() {
    let p = project_with(&[
        ("passive", Damper::Passive { c: 1500.0 }),
        ("lq-comfort", lq(LqWeights::COMFORT)),
        (
            "lq-custom",
            lq(LqWeights {
                q_a: 0.5,
                q_d: 2.5e4,
                q_t: 3e5,
                r: 1e-7,
            }),
        ),
    ]);
    let text = project::to_ron_string(&p);
    assert!(text.contains("Lq("), "{text}");
    let back = project::load_str(&text, "test").expect("load");
    assert_eq!(back, p);
    let dir = tempfile::tempdir().expect("dir");
    let path = dir.path().join("lq.ron");
    project::save_file(&p, &path).expect("save");
    assert_eq!(project::load_file(&path).expect("load"), p);
    // Written by hand, as the README shows it.
    let hand = text.replace(
        &text[text.find("Lq(").expect("Lq")..]
            [..text[text.find("Lq(").expect("Lq")..].find(')').expect(")") + 1],
        "Lq(q_a: 1.0, q_d: 1e4, q_t: 0.0, r: 0.0)",
    );
    let hand = project::load_str(&hand, "hand").expect("hand-written Lq");
    assert_eq!(hand.variants[1].damper, lq(LqWeights::COMFORT));
}

#[test]
fn the_lq_law_is_listed_with_the_balanced_weights() {
    let i = ControlLaw::ALL_IDS
        .iter()
        .position(|id| *id == "lq")
        .expect("lq id");
    assert_eq!(ControlLaw::ALL[i], LqWeights::BALANCED.law());
    assert_eq!(ControlLaw::ALL[i].id(), "lq");
    assert_eq!(ControlLaw::ALL[i].label(), "LQ (clipped optimal)");
    for (id, law) in ControlLaw::ALL_IDS.iter().zip(ControlLaw::ALL) {
        assert_eq!(*id, law.id());
    }
}

/// Without a deflection weight the deflection is an unobserved integrator of the problem
/// (with `r = 0` the optimal force cancels the spring): the solver says so instead of
/// returning a gain.
#[test]
fn an_undetectable_problem_is_an_error_not_a_gain() {
    for q_t in [0.0, 1e6] {
        let w = LqWeights {
            q_d: 0.0,
            q_t,
            ..LqWeights::COMFORT
        };
        let e = LqProblem::quarter_car(&motorcycle(), &w)
            .solve()
            .expect_err("no stabilizing solution");
        assert!(e.contains("no stabilizing solution"), "q_t = {q_t}: {e}");
    }
    let e = lq_gain(
        &motorcycle(),
        &LqWeights {
            q_d: 0.0,
            ..LqWeights::BALANCED
        },
    )
    .expect_err("q_d = 0 refused");
    assert!(e.contains("degenerate"), "{e}");
}

/// Weights and vehicles at and beyond their limits: validation and the engine answer with
/// messages, never a panic, and whatever validation accepts resolves to a finite gain whose
/// law keeps the coefficient in its bounds.
#[test]
fn random_weights_and_vehicles_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let special = [
        0.0,
        -0.0,
        -1.0,
        1e-300,
        1e-12,
        1.0,
        1e12,
        1.0000001e12,
        f64::NAN,
        f64::INFINITY,
    ];
    let (mut accepted, mut refused_by_solver) = (0, 0);
    for n in 0..3000 {
        let mut pick = |log_lo: f64, log_hi: f64| {
            if rng.random_bool(0.15) {
                special[rng.random_range(0..special.len())]
            } else {
                10f64.powf(log_lo + (log_hi - log_lo) * rng.random::<f64>())
            }
        };
        let w = LqWeights {
            q_a: pick(-6.0, 12.0),
            q_d: pick(-6.0, 12.0),
            q_t: pick(-6.0, 12.0),
            r: pick(-14.0, 2.0),
        };
        let mut p = project_with(&[("lq", lq(w))]);
        let v = &mut p.vehicles[0];
        if n % 2 == 1 {
            v.m_body_kg = pick(-3.0, 6.0);
            v.m_wheel_kg = pick(-3.0, 6.0);
            v.k_spring_n_per_m = pick(0.0, 10.0);
            v.k_tire_n_per_m = pick(0.0, 10.0);
        }
        let issues = validate(&p);
        let model = Model::new(&p, &p.variants[0]);
        if issues.iter().any(|i| i.path == "variants[0].damper.law") {
            refused_by_solver += 1;
        }
        if !issues.is_empty() {
            continue;
        }
        accepted += 1;
        let m = model.unwrap_or_else(|e| panic!("{w:?}: valid but {e}"));
        let DamperModel::SemiActive {
            law: Law::Lq { k }, ..
        } = m.damper
        else {
            panic!("LQ law expected");
        };
        assert!(k.iter().all(|v| v.is_finite()), "{w:?}: {k:?}");
        let law = Law::Lq { k };
        for _ in 0..20 {
            let mut sym = || 2.0 * rng.random::<f64>() - 1.0;
            let m = Measurement {
                z_dot: sym(),
                zt_dot: sym(),
                zdef: 0.05 * sym(),
                zdef_dot: sym(),
                zdeft: 0.01 * sym(),
                z_ddot: 0.0,
            };
            let c = law.decide(&m, 900.0, 4300.0);
            assert!((900.0..=4300.0).contains(&c), "{w:?}: c = {c}");
        }
    }
    assert!(accepted > 500, "only {accepted} accepted");
    eprintln!("{accepted} accepted, {refused_by_solver} refused by the Riccati solver");
}

/// A grid of weights from 1e-3 to 1e12 on both presets, with and without the acceleration
/// and force weights: every problem solves to the residual bound.
#[test]
fn weights_over_fifteen_decades_solve_on_both_presets() {
    let mut n = 0;
    for preset in [Preset::MotorcycleFront, Preset::Car] {
        let plant = Plant::new(&preset.vehicle());
        for q_a in [0.0, 1e-3, 1.0, 1e3, 1e6] {
            for q_d in [1e-3, 1.0, 1e2, 1e4, 1e6, 1e8, 1e10] {
                for q_t in [0.0, 1.0, 1e4, 1e6, 1e8, 1e10, 1e12] {
                    for r in [0.0, 1e-10, 1e-6, 1e-3, 1.0] {
                        if q_a == 0.0 && r == 0.0 {
                            continue;
                        }
                        let w = LqWeights { q_a, q_d, q_t, r };
                        let pr = LqProblem::quarter_car(&plant, &w);
                        let s = pr
                            .solve()
                            .unwrap_or_else(|e| panic!("{preset:?} {w:?}: {e}"));
                        let rel = relative_residual(&pr, &s.p);
                        assert!(rel <= 1e-9, "{preset:?} {w:?}: residual {rel:e}");
                        n += 1;
                    }
                }
            }
        }
    }
    assert_eq!(n, 2352);
}
