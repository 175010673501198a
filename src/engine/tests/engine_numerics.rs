//! Numerical checks of the engine against independent references: closed-form transfer
//! functions of the quarter car, hand cases, symmetries and invariants of the control laws.

use std::f64::consts::TAU;
use std::sync::atomic::AtomicBool;

use nalgebra::Complex;
use suspension_engine::analysis::{
    self, FR_OUTPUTS, FR_Z, FR_ZDD, FR_ZDEFT, FrPoint, Recording, Signal, alg1_point, noise_road,
};
use suspension_engine::model::{LinearModel, Plant, acceleration_crossover_hz};
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{
    ControlLaw, Damper, Estimator, Preset, Project, Settings, Variant, examples,
};
use suspension_engine::road::{NoiseRoad, SineRoad, bump_height};
use suspension_engine::runner::{self};
use suspension_engine::sim::{Model, Simulator};

fn no_cancel() -> AtomicBool {
    AtomicBool::new(false)
}

fn db(x: f64) -> f64 {
    10.0 * x.log10()
}

/// A project with one vehicle and the given dampers.
fn project_with(preset: Preset, dampers: &[(&str, Damper)]) -> Project {
    let vehicle = preset.vehicle();
    let settings = Settings {
        reference: dampers[0].0.to_string(),
        ..Settings::default()
    };
    Project {
        version: suspension_engine::project::FORMAT_VERSION,
        name: "test".into(),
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
        settings,
        studies: Vec::new(),
    }
}

fn semi(c_min: f64, c_max: f64, law: ControlLaw) -> Damper {
    Damper::SemiActive {
        mr: None,
        c_min,
        c_max,
        actuator_hz: None,
        controller_rate_hz: None,
        law,
    }
}

/// Closed-form quarter-car transfer functions, written independently of the state-space
/// code: `z/zr = kt(cs+k)/Δ`, `zt/zr = kt(Ms²+cs+k)/Δ`,
/// `Δ = (Ms²+cs+k)(ms²+cs+k+kt) - (cs+k)²`.
fn closed_form(plant: &Plant, c: f64, f_hz: f64) -> [Complex<f64>; 4] {
    let s = Complex::new(0.0, TAU * f_hz);
    let (mb, mw, k, kt) = (plant.m_body, plant.m_wheel, plant.k, plant.kt);
    let cs_k = s * c + k;
    let body = s * s * mb + cs_k;
    let delta = body * (s * s * mw + cs_k + kt) - cs_k * cs_k;
    let z = cs_k * kt / delta;
    let zt = body * kt / delta;
    [z, s * s * z, zt - 1.0, z - zt]
}

#[test]
fn state_space_matches_closed_form_transfer_functions() {
    for preset in Preset::ALL {
        let plant = Plant::new(&preset.vehicle());
        for c in [100.0, 900.0, 1500.0, 4300.0, 10_000.0] {
            let lin = LinearModel::new(&plant, c);
            for f in suspension_engine::project::study::log_grid(0.05, 100.0, 60) {
                let a = lin.frequency_response(f);
                let b = closed_form(&plant, c, f);
                for o in 0..4 {
                    let rel = (a[o] - b[o]).norm() / b[o].norm();
                    assert!(
                        rel < 1e-9,
                        "{preset:?} c={c} f={f} output {o}: rel err {rel}"
                    );
                }
            }
        }
    }
}

#[test]
fn linear_model_limits_and_modes() {
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let lin = LinearModel::new(&plant, 1500.0);
    let g = lin.variance_gain(1e-3);
    assert!(
        (g[FR_Z] - 1.0).abs() < 1e-4,
        "static chassis gain {}",
        g[FR_Z]
    );
    assert!(
        g[FR_ZDEFT] < 1e-6,
        "static tire deflection gain {}",
        g[FR_ZDEFT]
    );
    // Body mode and wheel-hop mode of the undamped approximation.
    let body = plant.body_mode_hz();
    let hop = plant.wheel_hop_hz();
    assert!((1.4..1.7).contains(&body), "body mode {body}");
    assert!((13.0..15.0).contains(&hop), "wheel hop {hop}");
    // A lightly damped model peaks near them.
    let light = LinearModel::new(&plant, 100.0);
    let grid = suspension_engine::project::study::log_grid(0.5, 40.0, 4000);
    let peak = |out: usize, lo: f64, hi: f64| {
        grid.iter()
            .copied()
            .filter(|f| (lo..hi).contains(f))
            .max_by(|a, b| light.variance_gain(*a)[out].total_cmp(&light.variance_gain(*b)[out]))
            .unwrap_or(0.0)
    };
    assert!((peak(FR_Z, 0.5, 5.0) - body).abs() / body < 0.03);
    assert!((peak(FR_ZDEFT, 5.0, 40.0) - hop).abs() / hop < 0.03);
}

#[test]
fn motorcycle_preset_has_the_chapter_landmarks() {
    // Stiff damping best below ~2 Hz, soft best between ~2 and 10 Hz (comfort), stiff best
    // for road holding above ~11 Hz.
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let soft = LinearModel::new(&plant, 900.0);
    let stiff = LinearModel::new(&plant, 4300.0);
    for f in [0.3, 0.8, 1.2, 1.6] {
        assert!(
            stiff.variance_gain(f)[FR_Z] < soft.variance_gain(f)[FR_Z],
            "f={f}"
        );
    }
    for f in [2.6, 4.0, 6.0, 9.0] {
        assert!(
            soft.variance_gain(f)[FR_Z] < stiff.variance_gain(f)[FR_Z],
            "f={f}"
        );
    }
    for f in [12.0, 15.0, 20.0, 30.0] {
        assert!(
            stiff.variance_gain(f)[FR_ZDEFT] < soft.variance_gain(f)[FR_ZDEFT],
            "f={f}"
        );
    }
    let cross = acceleration_crossover_hz(&plant, 900.0, 4300.0, 0.5).unwrap_or(0.0);
    assert!((1.9..2.3).contains(&cross), "SH-ADD cross-over {cross} Hz");
}

/// A coarse but full-range sweep for tests.
fn test_sweep(settings: &mut Settings, points: usize) {
    settings.sine_sweep.points = points;
}

fn sweep(model: &Model, settings: &Settings) -> Vec<FrPoint> {
    analysis::sine_grid(&settings.sine_sweep)
        .into_iter()
        .map(|f| alg1_point(model, settings, f, &no_cancel()).expect("simulation"))
        .collect()
}

fn assert_matches_analytic(points: &[FrPoint], lin: &LinearModel, tol_db: f64, what: &str) {
    for p in points {
        let exact = lin.variance_gain(p.f_hz);
        for o in [FR_Z, FR_ZDD, FR_ZDEFT] {
            for (name, g) in [
                ("variance", p.variance_gain[o]),
                ("h1", p.first_harmonic[o]),
            ] {
                let err = (db(g) - db(exact[o])).abs();
                assert!(
                    err < tol_db,
                    "{what}: {name} gain of {:?} at {:.3} Hz off by {err:.4} dB",
                    FR_OUTPUTS[o],
                    p.f_hz
                );
            }
        }
    }
}

#[test]
fn algorithm1_passive_variants_equal_the_analytic_response() {
    // Every passive variant of both example studies, on the full default grid.
    for project in [
        examples::default_project(),
        examples::book_study(Preset::Car),
    ] {
        for v in &project.variants {
            let Damper::Passive { c } = v.damper else {
                continue;
            };
            let model = Model::new(&project, v).expect("model");
            let points = sweep(&model, &project.settings);
            assert_eq!(points.len(), project.settings.sine_sweep.points);
            let lin = LinearModel::new(&model.plant, c);
            assert_matches_analytic(&points, &lin, 0.02, &v.name);
        }
    }
}

#[test]
fn algorithm1_integrated_path_equals_the_analytic_response() {
    // A semi-active damper with c_min = c_max is linear but goes through the RK4 path with
    // the sampled controller: it must reproduce |H|² as well.
    for law in [ControlLaw::Skyhook, ControlLaw::Pdd] {
        let mut p = project_with(
            Preset::MotorcycleFront,
            &[("lin", semi(1500.0, 1500.0, law.clone()))],
        );
        test_sweep(&mut p.settings, 14);
        p.settings.sine_sweep.f_min_hz = 0.3;
        let model = Model::new(&p, &p.variants[0]).expect("model");
        let points = sweep(&model, &p.settings);
        let lin = LinearModel::new(&model.plant, 1500.0);
        assert_matches_analytic(&points, &lin, 0.02, law.id());
    }
}

#[test]
fn estimators_differ_for_a_switching_law_but_not_for_a_linear_one() {
    let p = project_with(
        Preset::MotorcycleFront,
        &[("sky", semi(900.0, 4300.0, ControlLaw::Skyhook))],
    );
    let model = Model::new(&p, &p.variants[0]).expect("model");
    // Above the body mode the two-state switching creates harmonics: the variance gain
    // (all harmonics) exceeds the first-harmonic gain.
    let pt = alg1_point(&model, &p.settings, 5.0, &no_cancel()).expect("sim");
    assert!(pt.variance_gain[FR_ZDD] > 1.05 * pt.first_harmonic[FR_ZDD]);
    // The variance includes the fundamental, so it is never below the first harmonic.
    for o in 0..4 {
        assert!(pt.variance_gain[o] >= pt.first_harmonic[o] * (1.0 - 1e-9));
    }
}

#[test]
fn algorithm2_passive_variants_within_1_db_of_analytic() {
    let project = examples::default_project();
    let road = noise_road(&project.settings).expect("road");
    for v in &project.variants {
        let Damper::Passive { c } = v.damper else {
            continue;
        };
        let model = Model::new(&project, v).expect("model");
        let out = analysis::noise_test(
            &model,
            &road,
            &project.settings,
            Recording::default(),
            &no_cancel(),
        )
        .expect("simulation");
        let lin = LinearModel::new(&model.plant, c);
        let mut checked = 0;
        for (k, &f) in out.alg2.f_hz.iter().enumerate() {
            if !(0.5..=20.0).contains(&f) {
                continue;
            }
            let exact = lin.variance_gain(f);
            for o in [FR_Z, FR_ZDD, FR_ZDEFT] {
                let err = (db(out.alg2.gain[o][k]) - db(exact[o])).abs();
                assert!(
                    err < 1.0,
                    "{}: {:?} at {f:.2} Hz off by {err:.3} dB",
                    v.name,
                    FR_OUTPUTS[o]
                );
            }
            checked += 1;
        }
        assert!(checked > 150, "only {checked} Welch bins in 0.5–20 Hz");
    }
}

#[test]
fn book_study_indexes_and_orderings() {
    let mut project = examples::default_project();
    // Coarser than the book's grid, same band limits.
    project.settings.sine_sweep.points = 40;
    let r = runner::run_project(
        &project,
        &[Analysis::Alg1, Analysis::Noise],
        &|_| {},
        &no_cancel(),
    )
    .expect("run");
    let idx = |name: &str| {
        let i = project
            .variants
            .iter()
            .position(|v| v.name == name)
            .expect("variant");
        r.variants[i].indexes
    };
    let nom = idx("passive-cnom");
    assert_eq!(nom.jt_comfort, Some(1.0));
    assert_eq!(nom.jt_roadholding, Some(1.0));
    assert_eq!(nom.j_comfort, Some(1.0));
    assert_eq!(nom.j_roadholding, Some(1.0));
    let (soft, stiff) = (idx("passive-cmin"), idx("passive-cmax"));
    let v = |x: Option<f64>| x.expect("index");
    assert!(v(soft.jt_comfort) < 1.0 && 1.0 < v(stiff.jt_comfort));
    assert!(v(stiff.jt_roadholding) < 1.0 && 1.0 < v(soft.jt_roadholding));
    // Skyhook lowers the chassis gain at the body resonance.
    let body = Plant::new(&project.vehicles[0]).body_mode_hz();
    let at_body = |name: &str| {
        let i = project
            .variants
            .iter()
            .position(|v| v.name == name)
            .expect("variant");
        let m = Model::new(&project, &project.variants[i]).expect("model");
        alg1_point(&m, &project.settings, body, &no_cancel())
            .expect("sim")
            .variance_gain[FR_Z]
    };
    assert!(at_body("skyhook") < 0.8 * at_body("passive-cnom"));
}

#[test]
fn time_indexes_of_passive_variants_match_the_road_spectrum_expectation() {
    let mut project = examples::default_project();
    // A long record so that the estimate's own scatter is well inside the tolerance.
    project.settings.noise.duration_s = 400.0;
    let s = &project.settings;
    let road = noise_road(s).expect("road");
    let expected_energy = |c: f64, out: usize| {
        let lin = LinearModel::new(&Plant::new(&project.vehicles[0]), c);
        let grid = suspension_engine::project::study::log_grid(1e-3, 0.5 / s.dt_s, 20_000);
        grid.windows(2)
            .map(|w| {
                let f = 0.5 * (w[0] + w[1]);
                lin.variance_gain(f)[out]
                    * NoiseRoad::shape(s.noise.corner_hz, s.dt_s, f)
                    * (w[1] - w[0])
            })
            .sum::<f64>()
    };
    let measured = |c: f64| {
        let m = Model::passive("p", Plant::new(&project.vehicles[0]), c);
        let o =
            analysis::noise_test(&m, &road, s, Recording::default(), &no_cancel()).expect("sim");
        (o.energy_zdd, o.energy_zdeft)
    };
    let (ref_c, ref_rh) = measured(1500.0);
    for c in [900.0, 4300.0] {
        let (e_c, e_rh) = measured(c);
        let jc = e_c / ref_c;
        let jrh = e_rh / ref_rh;
        let jc_exp = expected_energy(c, FR_ZDD) / expected_energy(1500.0, FR_ZDD);
        let jrh_exp = expected_energy(c, FR_ZDEFT) / expected_energy(1500.0, FR_ZDEFT);
        assert!(
            (jc / jc_exp - 1.0).abs() < 0.05,
            "c={c}: Jc {jc} vs expected {jc_exp}"
        );
        assert!(
            (jrh / jrh_exp - 1.0).abs() < 0.05,
            "c={c}: Jrh {jrh} vs expected {jrh_exp}"
        );
    }
}

/// Run `model` on the random road and the bump, checking every sample with `check`.
fn for_every_sample(
    model: &Model,
    settings: &Settings,
    mut check: impl FnMut(&str, f64, f64, f64),
) {
    let road = noise_road(settings).expect("road");
    let mut sim = Simulator::new(model, road.dt());
    let samples: Vec<f64> = road.samples().take(200_001).collect();
    for k in 0..road.steps().min(200_000) {
        let (a, b) = (samples[k], samples[k + 1]);
        sim.step(a, 0.5 * (a + b), b);
        let p = sim.sample(b);
        check("noise", p.c, p.force, p.zdef_dot());
    }
    let dt = settings.dt_s;
    let mut sim = Simulator::new(model, dt);
    for k in 0..(settings.bump.duration_s / dt) as usize {
        let t = k as f64 * dt;
        let z1 = bump_height(&settings.bump, t + dt);
        sim.step(
            bump_height(&settings.bump, t),
            bump_height(&settings.bump, t + 0.5 * dt),
            z1,
        );
        let p = sim.sample(z1);
        check("bump", p.c, p.force, p.zdef_dot());
    }
}

#[test]
fn semi_active_laws_stay_in_bounds_and_never_inject_energy() {
    let (c_min, c_max) = (900.0, 4300.0);
    for actuator_hz in [None, Some(15.0)] {
        for law in ControlLaw::ALL {
            let mut p = project_with(
                Preset::MotorcycleFront,
                &[(
                    law.id(),
                    Damper::SemiActive {
                        mr: None,
                        c_min,
                        c_max,
                        actuator_hz,
                        controller_rate_hz: Some(1000.0),
                        law: law.clone(),
                    },
                )],
            );
            p.settings.noise.duration_s = 20.0;
            let model = Model::new(&p, &p.variants[0]).expect("model");
            let mut seen = (f64::INFINITY, f64::NEG_INFINITY);
            for_every_sample(&model, &p.settings, |test, c, force, zdef_dot| {
                assert!(
                    (c_min..=c_max).contains(&c),
                    "{} ({test}, actuator {actuator_hz:?}): c = {c}",
                    law.id()
                );
                assert!(
                    force * zdef_dot >= 0.0,
                    "{} ({test}): power {}",
                    law.id(),
                    force * zdef_dot
                );
                seen = (seen.0.min(c), seen.1.max(c));
            });
            // Each law really modulates the damping.
            assert!(
                seen.1 - seen.0 > 0.3 * (c_max - c_min),
                "{}: c range {seen:?}",
                law.id()
            );
        }
    }
}

#[test]
fn ideal_semi_active_laws_are_amplitude_independent() {
    let dampers: Vec<(&str, Damper)> = ControlLaw::ALL
        .iter()
        .map(|l| (l.id(), semi(900.0, 4300.0, l.clone())))
        .collect();
    let mut small = project_with(Preset::MotorcycleFront, &dampers);
    small.settings.sine_sweep.settle_min_s = 2.0;
    let mut large = small.clone();
    small.settings.sine_sweep.amplitude_m = 0.01;
    large.settings.sine_sweep.amplitude_m = 0.05;
    for (i, v) in small.variants.iter().enumerate() {
        let m = Model::new(&small, v).expect("model");
        for f in [0.8, 1.6, 4.0, 12.0] {
            let a = alg1_point(&m, &small.settings, f, &no_cancel()).expect("sim");
            let b = alg1_point(&m, &large.settings, f, &no_cancel()).expect("sim");
            for o in 0..4 {
                let rel = (a.variance_gain[o] / b.variance_gain[o] - 1.0).abs();
                assert!(
                    rel < 1e-6,
                    "{} at {f} Hz output {o}: {rel}",
                    small.variants[i].name
                );
            }
        }
    }
}

#[test]
fn end_stops_make_the_response_amplitude_dependent() {
    let mut p = project_with(
        Preset::MotorcycleFront,
        &[
            ("sky", semi(900.0, 4300.0, ControlLaw::Skyhook)),
            ("nom", Damper::Passive { c: 1500.0 }),
        ],
    );
    p.vehicles[0].stroke_min_m = -0.02;
    p.vehicles[0].stroke_max_m = 0.02;
    p.vehicles[0].end_stop_n_per_m = Some(200_000.0);
    p.settings.sine_sweep.settle_min_s = 2.0;
    let f = Plant::new(&p.vehicles[0]).body_mode_hz();
    for v in &p.variants {
        let m = Model::new(&p, v).expect("model");
        let mut gains = Vec::new();
        for a in [0.005, 0.05] {
            let mut s = p.settings.clone();
            s.sine_sweep.amplitude_m = a;
            gains.push(
                alg1_point(&m, &s, f, &no_cancel())
                    .expect("sim")
                    .variance_gain[FR_Z],
            );
        }
        // The small sine stays inside the free stroke; the large one hits the end-stops.
        assert!(
            (gains[0] / gains[1] - 1.0).abs() > 0.05,
            "{}: gains {gains:?}",
            v.name
        );
    }
}

#[test]
fn refining_the_time_step_changes_a_switching_response_little() {
    let p = project_with(
        Preset::MotorcycleFront,
        &[("add", semi(900.0, 4300.0, ControlLaw::Add))],
    );
    let m = Model::new(&p, &p.variants[0]).expect("model");
    let mut fine = p.settings.clone();
    fine.dt_s = 2.5e-5;
    for f in [1.5, 6.0, 14.0] {
        let a = alg1_point(&m, &p.settings, f, &no_cancel()).expect("sim");
        let b = alg1_point(&m, &fine, f, &no_cancel()).expect("sim");
        for o in [FR_Z, FR_ZDD, FR_ZDEFT] {
            let d = (db(a.variance_gain[o]) - db(b.variance_gain[o])).abs();
            assert!(d < 0.1, "f={f} output {o}: {d} dB between dt and dt/4");
        }
    }
}

#[test]
fn sine_road_stays_on_the_exact_sine() {
    let n = 33_334;
    let mut road = SineRoad::new(0.02, n);
    let mut worst: f64 = 0.0;
    for k in 1..=3 * n {
        let (_, mid, end) = road.advance();
        let t = k as f64 / n as f64;
        worst = worst.max((end - 0.02 * (TAU * t).sin()).abs());
        worst = worst.max((mid - 0.02 * (TAU * (t - 0.5 / n as f64)).sin()).abs());
    }
    assert!(worst < 1e-13, "sine drift {worst}");
}

#[test]
fn noise_road_is_seeded_scaled_and_shaped() {
    let s = Settings::default();
    let road = NoiseRoad::generate(&s.noise, s.dt_s);
    assert_eq!(road.steps(), 600_000);
    let b = NoiseRoad::generate(&s.noise, s.dt_s);
    let (a, b): (Vec<f64>, Vec<f64>) = (road.samples().collect(), b.samples().collect());
    assert_eq!(a, b);
    assert_eq!(a.len(), (s.noise.duration_s / s.dt_s).round() as usize + 1);
    let mut other = s.noise.clone();
    other.seed += 1;
    let c: Vec<f64> = NoiseRoad::generate(&other, s.dt_s).samples().collect();
    assert_ne!(a, c);
    let rms = (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
    assert!((rms - s.noise.rms_m).abs() < 1e-12);
    // The shape falls like 1/f² above the corner.
    let r = NoiseRoad::shape(0.1, 1e-4, 2.0) / NoiseRoad::shape(0.1, 1e-4, 20.0);
    assert!((r - 100.0).abs() < 1.0, "{r}");
}

#[test]
fn welch_ratio_of_a_scaled_signal_is_exact() {
    // Hand case: y = 3·u gives a variance gain of 9 on every bin, whatever u is.
    let road = NoiseRoad::generate(&Settings::default().noise, 1e-4);
    let u: Vec<f64> = road.samples().take(200_000).collect();
    let y: Vec<f64> = u.iter().map(|v| 3.0 * v).collect();
    let mut w = analysis::welch::Welch::new(10_000);
    let (pu, py) = w.power_pair(&u, &y, 300);
    for k in 1..300 {
        assert!(
            (py[k] / pu[k] - 9.0).abs() < 1e-9,
            "bin {k}: {}",
            py[k] / pu[k]
        );
    }
    // The streaming estimator cuts the same segments from the record as it goes.
    let z: Vec<f64> = u.iter().map(|v| v * v).collect();
    let mut s = analysis::welch::StreamingWelch::<3>::new(10_000, 300);
    for i in 0..u.len() {
        s.push([u[i], y[i], z[i]]);
    }
    let [su, sy, sz] = s.finish();
    let (pz, _) = w.power_pair(&z, &z, 300);
    for k in 0..300 {
        for (a, b) in [(su[k], pu[k]), (sy[k], py[k]), (sz[k], pz[k])] {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-300),
                "bin {k}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn estimator_choice_feeds_the_indexes() {
    let mut p = examples::default_project();
    p.settings.sine_sweep.points = 20;
    let m = Model::new(&p, p.variant("skyhook").expect("variant")).expect("model");
    let pts = sweep(&m, &p.settings);
    let (e_var, _) = analysis::frequency_energies(&pts, &p.settings);
    p.settings.estimator = Estimator::FirstHarmonic;
    let (e_h1, _) = analysis::frequency_energies(&pts, &p.settings);
    assert!(
        e_var > e_h1,
        "variance-gain energy {e_var} vs first-harmonic {e_h1}"
    );
    // The same integral from the first-harmonic gains by the independent edge rule.
    let f: Vec<f64> = pts.iter().map(|q| q.f_hz).collect();
    let y: Vec<f64> = pts.iter().map(|q| q.first_harmonic[FR_ZDD]).collect();
    let by_hand = trapezoid_with_edges(&f, &y, 0.0, p.settings.comfort_band_hz);
    assert!((e_h1 / by_hand - 1.0).abs() < 1e-12, "{e_h1} vs {by_hand}");
}

#[test]
fn bump_summary_matches_its_series() {
    let p = examples::default_project();
    let m = Model::new(&p, p.variant("passive-cmin").expect("variant")).expect("model");
    let t = analysis::bump_test(&m, &p.settings, Recording::default(), &no_cancel()).expect("sim");
    let series_peak = t
        .series
        .get(Signal::Z)
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let summary_peak = t.summary.peak_of(Signal::Z).expect("peak");
    // The series is decimated, the summary is not: close but never larger.
    assert!(series_peak <= summary_peak && series_peak > 0.98 * summary_peak);
    let zr_peak = t
        .series
        .get(Signal::Zr)
        .iter()
        .fold(0.0_f64, |a, v| a.max(*v));
    assert!((zr_peak - p.settings.bump.height_m).abs() < 1e-9);
    // Decimated to at most 1 kHz.
    assert!(t.series.t_s.windows(2).all(|w| w[1] - w[0] >= 1e-3 - 1e-12));
}

#[test]
fn fastest_mode_used_by_validation_is_the_fastest_eigenvalue() {
    use suspension_engine::validation::fastest_mode_hz;
    let mut light_body = Preset::MotorcycleFront.vehicle();
    light_body.m_body_kg = 0.5;
    let mut end_stop = Preset::Car.vehicle();
    end_stop.end_stop_n_per_m = Some(500_000.0);
    for v in [
        Preset::MotorcycleFront.vehicle(),
        Preset::Car.vehicle(),
        light_body,
        end_stop,
    ] {
        // The undamped linear model with the end-stop engaged, whose eigenvalues are ±jω.
        let mut stiff = v.clone();
        stiff.k_spring_n_per_m += v.end_stop_n_per_m.unwrap_or(0.0);
        let a = LinearModel::new(&Plant::new(&stiff), 0.0).a;
        let w_max = a
            .complex_eigenvalues()
            .iter()
            .map(|e| e.im.abs())
            .fold(0.0, f64::max);
        let f = fastest_mode_hz(&v);
        assert!(
            (f * TAU / w_max - 1.0).abs() < 1e-9,
            "{}: {f} Hz vs {} Hz",
            v.name,
            w_max / TAU
        );
    }
}

#[test]
fn an_unstable_step_ends_with_a_divergence_error_naming_the_variant() {
    // The runner validates first; the engine itself must still stop cleanly when handed a
    // step far beyond RK4's stability limit.
    let mut p = project_with(
        Preset::MotorcycleFront,
        &[("sky", semi(900.0, 4300.0, ControlLaw::Skyhook))],
    );
    p.settings.dt_s = 0.05;
    let m = Model::new(&p, &p.variants[0]).expect("model");
    match alg1_point(&m, &p.settings, 0.2, &no_cancel()) {
        Err(suspension_engine::sim::SimError::Diverged {
            variant,
            t_s,
            during,
        }) => {
            assert_eq!(variant, "sky");
            assert_eq!(during, " during Algorithm 1 at 0.200 Hz");
            assert!(t_s > 0.0 && t_s.is_finite());
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
    let cancel = AtomicBool::new(true);
    p.settings.dt_s = 1e-4;
    assert_eq!(
        alg1_point(&m, &p.settings, 0.2, &cancel),
        Err(suspension_engine::sim::SimError::Cancelled)
    );
}

/// `∫_{lo}^{hi} y df` written independently of the engine: the points of the grid strictly
/// inside the band, the two band edges with `y` interpolated on their grid interval, then
/// the plain trapezoid over that list.
fn trapezoid_with_edges(f: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    let (lo, hi) = (lo.max(f[0]), hi.min(f[f.len() - 1]));
    let interp = |x: f64| {
        let j = (1..f.len()).find(|&j| f[j] >= x).expect("inside the grid");
        y[j - 1] + (y[j] - y[j - 1]) * (x - f[j - 1]) / (f[j] - f[j - 1])
    };
    let mut pts = vec![(lo, interp(lo))];
    pts.extend(
        f.iter()
            .zip(y)
            .filter(|(fi, _)| **fi > lo && **fi < hi)
            .map(|(a, b)| (*a, *b)),
    );
    pts.push((hi, interp(hi)));
    pts.windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum()
}

#[test]
fn frequency_indexes_of_passive_variants_equal_the_analytic_band_integrals() {
    let project = examples::default_project();
    let s = &project.settings;
    let grid = analysis::sine_grid(&s.sine_sweep);
    // The comfort band edge falls between two grid points (the case the edge rule is for).
    assert!(!grid.iter().any(|&f| (f - s.comfort_band_hz).abs() < 1e-9));
    let r = runner::run_project(&project, &[Analysis::Alg1], &|_| {}, &no_cancel()).expect("run");
    let plant = Plant::new(&project.vehicles[0]);
    let energy = |c: f64, out: usize, band: f64| {
        let y: Vec<f64> = grid
            .iter()
            .map(|&f| closed_form(&plant, c, f)[out].norm_sqr())
            .collect();
        trapezoid_with_edges(&grid, &y, 0.0, band)
    };
    let Some(Damper::Passive { c: c_ref }) =
        project.variant(&s.reference).map(|v| v.damper.clone())
    else {
        panic!("passive reference");
    };
    let mut checked = 0;
    for (v, res) in project.variants.iter().zip(&r.variants) {
        let Damper::Passive { c } = v.damper else {
            continue;
        };
        let jc = energy(c, FR_ZDD, s.comfort_band_hz) / energy(c_ref, FR_ZDD, s.comfort_band_hz);
        let jrh = energy(c, FR_ZDEFT, s.roadholding_band_hz)
            / energy(c_ref, FR_ZDEFT, s.roadholding_band_hz);
        let got = res.indexes;
        for (name, g, want) in [("J̃c", got.jt_comfort, jc), ("J̃rh", got.jt_roadholding, jrh)] {
            let g = g.expect("index");
            assert!(
                (g - want).abs() <= 1e-6 * want,
                "{}: {name} {g} vs analytic {want}",
                v.name
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 3);
    // The part of the band beyond the last grid point below its edge is not negligible: the
    // old rule (stop at that grid point) would be off by more than the tolerance above.
    let last_inside = grid
        .iter()
        .copied()
        .filter(|&f| f <= s.comfort_band_hz)
        .fold(0.0, f64::max);
    let y: Vec<f64> = grid
        .iter()
        .map(|&f| closed_form(&plant, 900.0, f)[FR_ZDD].norm_sqr())
        .collect();
    let full = trapezoid_with_edges(&grid, &y, 0.0, s.comfort_band_hz);
    let short = trapezoid_with_edges(&grid, &y, 0.0, last_inside);
    assert!((full - short) / full > 1e-3, "{full} vs {short}");
}

/// The largest difference in dB between two sweeps' gains (both estimators, every output).
fn worst_db(a: &[FrPoint], b: &[FrPoint]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| {
            assert_eq!(p.f_hz, q.f_hz);
            (0..4).flat_map(move |o| {
                [
                    (db(p.variance_gain[o]) - db(q.variance_gain[o])).abs(),
                    (db(p.first_harmonic[o]) - db(q.first_harmonic[o])).abs(),
                ]
            })
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_steady_state_rule_gives_the_fixed_rules_answers() {
    // Every variant of both book studies (every law, both vehicles) on a 30-point grid:
    // Algorithm 1 with the steady-state rule within 0.01 dB of the fixed rule at every
    // frequency, and the frequency indexes within 1e-4 (relative).
    for base in [
        examples::default_project(),
        examples::book_study(Preset::Car),
    ] {
        let mut steady = base.clone();
        test_sweep(&mut steady.settings, 30);
        steady.settings.sine_sweep.steady_tolerance = 1e-6;
        let mut fixed = steady.clone();
        fixed.settings.sine_sweep.steady_tolerance = 0.0;
        let run = |p: &Project| {
            runner::run_project(p, &[Analysis::Alg1], &|_| {}, &no_cancel()).expect("run")
        };
        let (a, b) = (run(&steady), run(&fixed));
        for ((v, x), y) in base.variants.iter().zip(&a.variants).zip(&b.variants) {
            let (pa, pb) = (
                x.alg1.as_ref().expect("alg1"),
                y.alg1.as_ref().expect("alg1"),
            );
            let d = worst_db(pa, pb);
            assert!(d < 0.01, "{}: {d} dB", v.name);
            for (i, j) in [
                (x.indexes.jt_comfort, y.indexes.jt_comfort),
                (x.indexes.jt_roadholding, y.indexes.jt_roadholding),
            ] {
                let (i, j) = (i.expect("index"), j.expect("index"));
                assert!((i / j - 1.0).abs() < 1e-4, "{}: {i} against {j}", v.name);
            }
        }
    }
}

#[test]
fn the_steady_state_rule_equals_the_analytic_response_and_never_records_more() {
    // A linear semi-active damper (c_min = c_max) through the stepping loop: the steady
    // rule reproduces |H|² like the fixed rule.
    let mut p = project_with(
        Preset::MotorcycleFront,
        &[("lin", semi(1500.0, 1500.0, ControlLaw::Skyhook))],
    );
    test_sweep(&mut p.settings, 14);
    p.settings.sine_sweep.f_min_hz = 0.3;
    p.settings.sine_sweep.steady_tolerance = 1e-6;
    let model = Model::new(&p, &p.variants[0]).expect("model");
    let lin = LinearModel::new(&model.plant, 1500.0);
    assert_matches_analytic(&sweep(&model, &p.settings), &lin, 0.02, "steady rule");
    // A controller sampling at 7 Hz under a 3 Hz sine never repeats period to period
    // exactly (7/3 samples per period): the rule never ends the settling or the recording
    // early, so the answer is the fixed rule's (to the summation order).
    let mut q = project_with(
        Preset::MotorcycleFront,
        &[(
            "sampled",
            Damper::SemiActive {
                mr: None,
                c_min: 900.0,
                c_max: 4300.0,
                actuator_hz: None,
                controller_rate_hz: Some(7.0),
                law: ControlLaw::Skyhook,
            },
        )],
    );
    q.settings.sine_sweep.steady_tolerance = 1e-6;
    let model = Model::new(&q, &q.variants[0]).expect("model");
    let steady = alg1_point(&model, &q.settings, 3.0, &no_cancel()).expect("sim");
    q.settings.sine_sweep.steady_tolerance = 0.0;
    let fixed = alg1_point(&model, &q.settings, 3.0, &no_cancel()).expect("sim");
    for o in 0..4 {
        for (a, b) in [
            (steady.variance_gain[o], fixed.variance_gain[o]),
            (steady.first_harmonic[o], fixed.first_harmonic[o]),
        ] {
            assert!((a / b - 1.0).abs() < 1e-9, "output {o}: {a} against {b}");
        }
    }
}

#[test]
fn the_work_estimate_of_algorithm_1_is_within_twice_the_steps_taken() {
    // Every simulated variant of both book studies and of the half-car example. Under the
    // fixed rule the estimate is the count (a half car's step weighted by its cost, the
    // same for every step); under the steady-state rule it is an expectation from the
    // slowest mode, and must be within 2x of the steps taken (in the same weight).
    let half = suspension_engine::project::load_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../projects/half-car.ron"
    )))
    .expect("half-car.ron");
    for base in [
        examples::default_project(),
        examples::book_study(Preset::Car),
        half,
    ] {
        let run = |tolerance: f64, v: &Variant| {
            let mut p = base.clone();
            test_sweep(&mut p.settings, 20);
            p.settings.sine_sweep.steady_tolerance = tolerance;
            let m = Model::new(&p, v).expect("model");
            let (mut estimated, mut taken) = (0.0, 0.0);
            for f in analysis::sine_grid(&p.settings.sine_sweep) {
                estimated += analysis::alg1::cost_steps(&m, &p.settings, f) as f64;
                let (_, n) = analysis::alg1::alg1_point_counted(&m, &p.settings, f, &no_cancel())
                    .expect("point");
                taken += n as f64;
            }
            (estimated, taken, m.is_lti() && m.half.is_none())
        };
        for v in &base.variants {
            let (e0, t0, exact) = run(0.0, v);
            if exact {
                continue;
            }
            let weight = e0 / t0;
            assert!(
                (weight - weight.round()).abs() < 1e-9 && weight >= 1.0,
                "{}: fixed rule {e0} estimated against {t0} taken",
                v.name
            );
            let (e, t, _) = run(1e-6, v);
            let ratio = e / (t * weight);
            assert!(
                (0.5..=2.0).contains(&ratio),
                "{} {}: the steady rule's estimate is {ratio} times the steps taken",
                base.name,
                v.name
            );
        }
    }
}
