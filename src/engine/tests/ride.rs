//! The ride analyses against independent values: ISO 8608 roads driven by the quarter car
//! (the closed-form transfer function integrated against the class's PSD, written here from
//! the equations of motion), the ISO 2631-1 weighting (written here from the standard's
//! filter sections), tire-load relations, the first-harmonic phase and the linear analytics.

use std::f64::consts::{PI, TAU};
use std::sync::atomic::AtomicBool;

use nalgebra::Complex;
use suspension_engine::analysis::{
    self, FR_OUTPUTS, NoiseOutcome, PSD_SIGNALS, Recording, Signal, alg1_point,
};
use suspension_engine::model::Plant;
use suspension_engine::pipeline::Analysis;
use suspension_engine::pipeline::{self, ResultStore};
use suspension_engine::project::{
    ControlLaw, Damper, IsoRoad, IsoTest, Preset, Project, RoadClass, Settings, Variant,
};
use suspension_engine::runner::{self};
use suspension_engine::sim::Model;

const N0: f64 = 0.1;
const N1: f64 = 0.011;
const N2: f64 = 2.83;

fn no_cancel() -> AtomicBool {
    AtomicBool::new(false)
}

/// `[z, z̈, zdeft, zdef] / zr` of the linear quarter car, from the equations of motion
/// `M z̈ = −k(z − zt) − c(ż − żt)`, `m z̈t = k(z − zt) + c(ż − żt) − kt(zt − zr)`.
fn transfer(p: &Plant, c: f64, f: f64) -> [Complex<f64>; 4] {
    let s = Complex::new(0.0, TAU * f);
    let a = s * s * p.m_body + s * c + p.k;
    let b = s * c + p.k;
    let cw = s * s * p.m_wheel + s * c + p.k + p.kt;
    let d = a * cw - b * b;
    let zt = a * p.kt / d;
    let z = b * p.kt / d;
    [z, s * s * z, zt - 1.0, z - zt]
}

/// `|Wk(j2πf)|` from the sections of ISO 2631-1 annex A.
fn wk(f: f64) -> f64 {
    let p = Complex::new(0.0, TAU * f);
    let w = |hz: f64| TAU * hz;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    let hh = p * p / (p * p + p * w1 * 2f64.sqrt() + w1 * w1);
    let hl = w2 * w2 / (p * p + p * w2 * 2f64.sqrt() + w2 * w2);
    let ht = (p / w3 + 1.0) / (p / (q4 * w4) + p * p / (w4 * w4) + 1.0);
    let hs = (p / (q5 * w5) + p * p / (w5 * w5) + 1.0) / (p / (q6 * w6) + p * p / (w6 * w6) + 1.0)
        * (w5 / w6).powi(2);
    (hh * hl * ht * hs).norm()
}

/// `∫ g(f)·Gd(n0)·n0²·v/f² df` over the temporal band of the road (log-spaced trapezoid).
fn against_road(gd: f64, v: f64, g: impl Fn(f64) -> f64) -> f64 {
    let (f1, f2) = (N1 * v, N2 * v);
    let n = 40_000;
    let r = (f2 / f1).ln() / n as f64;
    let at = |i: usize| {
        let f = f1 * (r * i as f64).exp();
        (f, g(f) * gd * N0 * N0 * v / (f * f))
    };
    (0..n)
        .map(|i| {
            let ((fa, ya), (fb, yb)) = (at(i), at(i + 1));
            0.5 * (ya + yb) * (fb - fa)
        })
        .sum()
}

fn car() -> (Project, Plant) {
    let vehicle = Preset::Car.vehicle();
    let plant = Plant::new(&vehicle);
    let variant = |name: &str, damper: Damper| Variant {
        name: name.into(),
        vehicle: vehicle.name.clone(),
        color: [0, 0, 0],
        visible: true,
        damper,
        rear_damper: None,
    };
    let project = Project {
        version: suspension_engine::project::FORMAT_VERSION,
        name: "ride".into(),
        description: String::new(),
        vehicles: vec![vehicle.clone()],
        variants: vec![
            variant("passive", Damper::Passive { c: 1500.0 }),
            variant("soft", Damper::Passive { c: 900.0 }),
            variant(
                "skyhook",
                Damper::SemiActive {
                    mr: None,
                    c_min: 900.0,
                    c_max: 4300.0,
                    actuator_hz: None,
                    controller_rate_hz: None,
                    law: ControlLaw::Skyhook,
                },
            ),
        ],
        settings: Settings {
            reference: "passive".into(),
            dt_s: 1e-3,
            ..Settings::default()
        },
        studies: Vec::new(),
    };
    (project, plant)
}

/// ISO test on `class` at `v` for the passive car with `c`, `duration` s after `skip` s.
fn iso_run(class: RoadClass, v: f64, c: f64, duration: f64, skip: f64) -> (NoiseOutcome, Plant) {
    let (mut project, plant) = car();
    let s = &mut project.settings;
    s.noise.welch_resolution_hz = 0.1;
    s.noise.f_max_hz = 200.0;
    s.iso_tests = vec![IsoTest {
        name: "t".into(),
        road: IsoRoad {
            class,
            speed_m_s: v,
            ..IsoRoad::default()
        },
        duration_s: duration,
        skip_s: skip,
        profile: None,
    }];
    let issues = suspension_engine::validation::validate(&project);
    assert!(issues.is_empty(), "{issues:?}");
    let s = &project.settings;
    let t = &s.iso_tests[0];
    let road = analysis::iso_road(&t.road, t.duration_s, s.dt_s).expect("road");
    let model = Model::passive("passive", plant.clone(), c);
    let rec = Recording {
        keep: false,
        sink: None,
    };
    let out = analysis::iso_test(&model, &road, s, 0, rec, &no_cancel()).expect("iso test");
    (out, plant)
}

#[test]
fn passive_car_on_class_b_matches_the_transfer_function_against_the_road_psd() {
    let gd = RoadClass::B.level().0;
    for v in [10.0, 20.0, 30.0] {
        let (o, plant) = iso_run(RoadClass::B, v, 1500.0, 200.0, 10.0);
        let s = &o.test.summary;
        let h = |f: f64| transfer(&plant, 1500.0, f);
        let want_zdd = against_road(gd, v, |f| h(f)[1].norm_sqr()).sqrt();
        let want_zdeft = against_road(gd, v, |f| h(f)[2].norm_sqr()).sqrt();
        let want_aw = against_road(gd, v, |f| (wk(f) * h(f)[1].norm()).powi(2)).sqrt();
        let got_zdd = s.rms_of(Signal::Zdd).expect("rms z̈");
        let got_zdeft = s.rms_of(Signal::Zdeft).expect("rms zdeft");
        for (what, got, want) in [
            ("RMS z̈", got_zdd, want_zdd),
            ("RMS zdeft", got_zdeft, want_zdeft),
            ("a_w", s.comfort.a_w, want_aw),
        ] {
            assert!(
                (got / want - 1.0).abs() < 0.03,
                "{v} m/s: {what} {got:.5} against the analytic {want:.5}"
            );
        }
        // The spectra integrate to the same RMS (they reach 200 Hz, beyond the road's band).
        for (i, rms) in [(0, got_zdd), (2, got_zdeft), (1, s.comfort.a_w)] {
            let band = o.psd.band_rms(i);
            assert!(
                (band / rms - 1.0).abs() < 0.02,
                "{v} m/s: band RMS of {} {band} against the time RMS {rms}",
                PSD_SIGNALS[i].1
            );
        }
    }
}

#[test]
fn each_class_step_doubles_every_response() {
    let (a, _) = iso_run(RoadClass::A, 20.0, 1500.0, 60.0, 5.0);
    let (b, _) = iso_run(RoadClass::B, 20.0, 1500.0, 60.0, 5.0);
    let (sa, sb) = (&a.test.summary, &b.test.summary);
    let pairs = [
        ("RMS z̈", sa.rms_of(Signal::Zdd), sb.rms_of(Signal::Zdd)),
        (
            "RMS zdeft",
            sa.rms_of(Signal::Zdeft),
            sb.rms_of(Signal::Zdeft),
        ),
        ("RMS zdef", sa.rms_of(Signal::Zdef), sb.rms_of(Signal::Zdef)),
        ("a_w", Some(sa.comfort.a_w), Some(sb.comfort.a_w)),
        ("VDV", Some(sa.comfort.vdv), Some(sb.comfort.vdv)),
        ("MTVV", Some(sa.comfort.mtvv), Some(sb.comfort.mtvv)),
    ];
    for (what, x, y) in pairs {
        let r = y.expect(what) / x.expect(what);
        assert!((r - 2.0).abs() < 1e-9, "{what}: class B / class A = {r}");
    }
    assert!((sb.comfort.crest / sa.comfort.crest - 1.0).abs() < 1e-9);
}

#[test]
fn the_road_spectrum_follows_the_class_psd() {
    let v = 20.0;
    let gd = RoadClass::C.level().0;
    let (o, _) = iso_run(RoadClass::C, v, 1500.0, 600.0, 0.001);
    let p = &o.psd;
    let theory = |f: f64| gd * N0 * N0 * v / (f * f);
    let mut mean = (0.0, 0);
    for (f, g) in p.f_hz.iter().zip(&p.road) {
        let r = g / theory(*f);
        if (0.5..=40.0).contains(f) {
            assert!((r - 1.0).abs() < 0.10, "{f} Hz: road PSD / theory = {r}");
        }
        if (1.0..=20.0).contains(f) {
            mean = (mean.0 + r, mean.1 + 1);
        }
    }
    let m = mean.0 / mean.1 as f64;
    assert!((m - 1.0).abs() < 0.02, "mean ratio over 1–20 Hz {m}");
}

#[test]
fn tire_load_figures_follow_from_the_tire_deflection() {
    let (o, plant) = iso_run(RoadClass::C, 20.0, 1500.0, 120.0, 10.0);
    let s = &o.test.summary;
    // A linear tire: the dynamic load is −kt·zdeft.
    let want = plant.kt * s.rms_of(Signal::Zdeft).expect("rms") / plant.static_load;
    assert!((s.tire_load_rms_ratio / want - 1.0).abs() < 1e-9);
    assert_eq!(s.low_load_s, 0.0, "no load below 0 on class C at 20 m/s");

    // Threshold at the static load: about half the time (a symmetric response).
    let (mut project, _) = car();
    project.settings.ride.low_load_fraction = 1.0;
    project.settings.iso_tests = vec![IsoTest {
        duration_s: 120.0,
        ..IsoTest::default()
    }];
    let s = &project.settings;
    let road = analysis::iso_road(&s.iso_tests[0].road, 120.0, s.dt_s).expect("road");
    let model = Model::passive("p", Plant::new(&project.vehicles[0]), 1500.0);
    let rec = Recording {
        keep: false,
        sink: None,
    };
    let o = analysis::iso_test(&model, &road, s, 0, rec, &no_cancel()).expect("run");
    let f = o.test.summary.low_load_fraction();
    assert!((f - 0.5).abs() < 0.05, "fraction below the static load {f}");
}

#[test]
fn first_harmonic_phase_is_the_argument_of_the_transfer_function() {
    let (project, plant) = car();
    let mut s = project.settings.clone();
    s.dt_s = 1e-4;
    let exact = Model::passive("p", plant.clone(), 1500.0);
    // The same constant damping through the integrated (RK4) path.
    let mut v = project.variants[2].clone();
    v.damper = Damper::SemiActive {
        mr: None,
        c_min: 1500.0,
        c_max: 1500.0,
        actuator_hz: None,
        controller_rate_hz: None,
        law: ControlLaw::Skyhook,
    };
    let integrated = Model::new(&project, &v).expect("model");
    for f in [0.3, 1.0, 1.46, 4.0, 12.6, 25.0] {
        let h = transfer(&plant, 1500.0, f);
        // The exact path is as close as the chapter's settling time allows (what is left
        // of the body mode's transient leaks into the bin of a weak response at 25 Hz).
        for (model, tol) in [(&exact, 1e-4), (&integrated, 1e-3)] {
            let p = alg1_point(model, &s, f, &no_cancel()).expect("point");
            for (o, out) in FR_OUTPUTS.iter().enumerate() {
                let d = (p.phase_rad[o] - h[o].arg() + PI).rem_euclid(TAU) - PI;
                assert!(
                    d.abs() < tol,
                    "{f} Hz, {}: phase {} against arg H {} ({})",
                    out.label(),
                    p.phase_rad[o],
                    h[o].arg(),
                    model.name
                );
            }
        }
    }
}

#[test]
fn weighted_comfort_index_integrates_the_weighted_gain() {
    let (mut project, plant) = car();
    let s = &mut project.settings;
    s.dt_s = 1e-4;
    s.sine_sweep.points = 60;
    s.comfort_band_hz = s.sine_sweep.f_max_hz;
    s.ride.weighted_comfort_index = true;
    let results =
        runner::run_project(&project, &[Analysis::Alg1], &|_| {}, &no_cancel()).expect("run");
    let grid = analysis::sine_grid(&project.settings.sine_sweep);
    let energy = |c: f64| {
        let y: Vec<f64> = grid
            .iter()
            .map(|&f| (wk(f) * transfer(&plant, c, f)[1].norm()).powi(2))
            .collect();
        grid.windows(2)
            .zip(y.windows(2))
            .map(|(f, y)| 0.5 * (y[0] + y[1]) * (f[1] - f[0]))
            .sum::<f64>()
    };
    let want = energy(900.0) / energy(1500.0);
    let got = results.variants[1].indexes.jt_comfort.expect("J̃c");
    assert!(
        (got / want - 1.0).abs() < 1e-5,
        "weighted J̃c {got} against {want}"
    );
    // Unweighted it differs (the weighting matters for this pair of dampers).
    project.settings.ride.weighted_comfort_index = false;
    let plain = runner::run_project(&project, &[Analysis::Alg1], &|_| {}, &no_cancel())
        .expect("run")
        .variants[1]
        .indexes
        .jt_comfort
        .expect("J̃c");
    assert!(
        (plain - got).abs() > 1e-3,
        "weighted {got} and plain {plain}"
    );
}

#[test]
fn linear_analytics_are_the_transfer_function_and_modes_of_each_damper() {
    let (project, plant) = car();
    let results = pipeline::assemble(&project, &ResultStore::default());
    let passive = results.variants[0].linear.as_ref().expect("analytics");
    let r = passive.response.as_ref().expect("passive response");
    for (k, &f) in r.f_hz.iter().enumerate().step_by(37) {
        let h = transfer(&plant, 1500.0, f);
        for (o, h) in h.iter().enumerate() {
            let g = r.gain[o][k];
            assert!((g / h.norm_sqr() - 1.0).abs() < 1e-9, "{f} Hz output {o}");
            let d = (r.phase_rad[o][k] - h.arg() + PI).rem_euclid(TAU) - PI;
            assert!(d.abs() < 1e-9);
        }
    }
    assert_eq!(passive.modes.len(), 1);
    assert_eq!(passive.modes[0].1.c, 1500.0);
    let semi = results.variants[2].linear.as_ref().expect("analytics");
    assert!(
        semi.response.is_none(),
        "no single response for a semi-active damper"
    );
    let at: Vec<(&str, f64)> = semi.modes.iter().map(|(a, m)| (*a, m.c)).collect();
    assert_eq!(at, [("c_min", 900.0), ("c_max", 4300.0)]);
    // The modes are where the undamped system's determinant vanishes when c → 0, and the
    // body mode's damping grows with c.
    let soft = &semi.modes[0].1;
    let stiff = &semi.modes[1].1;
    assert!(stiff.body.zeta > soft.body.zeta);
    let kb = plant.k * plant.kt / (plant.k + plant.kt);
    let body_undamped = (kb / plant.m_body).sqrt() / TAU;
    assert!((soft.body.f_n_hz / body_undamped - 1.0).abs() < 0.05);
}

#[test]
fn algorithm_2_on_an_iso_profile_is_the_transfer_function() {
    let (mut project, plant) = car();
    project.variants.truncate(1);
    let s = &mut project.settings;
    s.noise.duration_s = 300.0;
    s.noise.skip_s = 10.0;
    s.noise.welch_resolution_hz = 0.2;
    s.noise.iso_road = Some(IsoRoad {
        class: RoadClass::C,
        ..IsoRoad::default()
    });
    assert!(suspension_engine::validation::validate(&project).is_empty());
    let r = runner::run_project(&project, &[Analysis::Alg2], &|_| {}, &no_cancel()).expect("run");
    let n = r.variants[0].noise.as_ref().expect("random road");
    let mut worst: f64 = 0.0;
    for (k, &f) in n.alg2.f_hz.iter().enumerate() {
        if !(0.5..=20.0).contains(&f) {
            continue;
        }
        let h = transfer(&plant, 1500.0, f);
        for (o, h) in h.iter().enumerate() {
            let db = 10.0 * (n.alg2.gain[o][k] / h.norm_sqr()).log10();
            worst = worst.max(db.abs());
        }
    }
    assert!(
        worst < 1.0,
        "Algorithm 2 on class C within {worst:.2} dB of |H|²"
    );
}

#[test]
fn at_a_zero_threshold_the_low_load_time_is_the_time_off_the_road() {
    // The nonlinear example: a tire that may leave the road and a bump that lifts it.
    let p = suspension_engine::project::load_str(
        suspension_engine::project::examples::NONLINEAR,
        "nonlinear.ron",
    )
    .expect("nonlinear.ron");
    assert_eq!(p.settings.ride.low_load_fraction, 0.0);
    let r = runner::run_project(&p, &[Analysis::Bump], &|_| {}, &no_cancel()).expect("run");
    let mut lifted = 0;
    for (v, res) in p.variants.iter().zip(&r.variants) {
        let s = &res.bump.as_ref().expect("bump").summary;
        // The bump's window is the whole run, as the lift-off time's.
        assert_eq!(s.low_load_s, s.lift_off_s, "{}", v.name);
        lifted += usize::from(s.lift_off_s > 0.0);
    }
    assert!(lifted > 0, "the bump lifts some tire off the road");
}
