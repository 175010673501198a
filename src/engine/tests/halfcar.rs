//! The half car against an analytic computation written here, independently of the engine:
//! the equations of motion in second-order form `M·q̈ + C·q̇ + K·q = F(zr_f, zr_r)` with
//! `q = [z, θ, zw_f, zw_r]`, each suspension element assembled from its own geometry
//! vector, solved per frequency as `(K − ω²M + jωC)·Q = F` with the rear road
//! `e^(−jω(a+b)/v)` times the front's.

use std::f64::consts::TAU;
use std::sync::atomic::AtomicBool;

use nalgebra::{Complex, DMatrix, DVector};
use suspension_engine::analysis;
use suspension_engine::analysis::half::Track;
use suspension_engine::analysis::half::{alg1_point, rms};
use suspension_engine::halfcar::model::HalfModel;
use suspension_engine::halfcar::{FRONT, HalfModeKind, HalfOutput, HalfPlant, REAR, modes};
use suspension_engine::model::{LinearModel, Plant};
use suspension_engine::project::{IsoRoad, RoadClass, SineSweep, Vehicle, VehicleKind};
use suspension_engine::road::BroadbandRoad;

type C64 = Complex<f64>;

fn no_cancel() -> AtomicBool {
    AtomicBool::new(false)
}

/// The published mid-size car (MPE 2023, article 6941084, Table 1) as one side.
fn published() -> (Vehicle, [f64; 2]) {
    (
        suspension_engine::project::examples::mid_size_car_side(),
        [1400.0, 1600.0],
    )
}

/// The second-order matrices of the half car written from its parameters.
struct Reference {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    kt: [f64; 2],
    /// Geometry vectors `g_i` with `zdef_i = g_i·q`.
    g: [DVector<f64>; 2],
    seat_x: f64,
}

fn reference(v: &Vehicle, c: [f64; 2]) -> Reference {
    let h = v.half().expect("a half car");
    let axles = [v.front_axle(), h.rear.clone()];
    let arms = [h.a_m, -h.b_m];
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![
        v.m_body_kg,
        h.pitch_inertia_kg_m2,
        axles[0].m_wheel_kg,
        axles[1].m_wheel_kg,
    ]));
    let mut k = DMatrix::zeros(4, 4);
    let mut cm = DMatrix::zeros(4, 4);
    let mut g = [DVector::zeros(4), DVector::zeros(4)];
    for i in 0..2 {
        // The body point over axle i moves by z − s_i·θ; the spring between it and the
        // wheel stores k/2·(g·q)².
        let mut gi = DVector::zeros(4);
        gi[0] = 1.0;
        gi[1] = -arms[i];
        gi[2 + i] = -1.0;
        k += &gi * gi.transpose() * axles[i].k_spring_n_per_m;
        cm += &gi * gi.transpose() * c[i];
        k[(2 + i, 2 + i)] += axles[i].k_tire_n_per_m;
        g[i] = gi;
    }
    Reference {
        m,
        k,
        c: cm,
        kt: [axles[0].k_tire_n_per_m, axles[1].k_tire_n_per_m],
        g,
        seat_x: h.seat_x_m,
    }
}

impl Reference {
    /// Every output of `HalfOutput::ALL` at `f_hz` for a unit front road, the rear `tau`
    /// later.
    fn response(&self, f_hz: f64, tau: f64) -> Vec<C64> {
        let w = TAU * f_hz;
        let z = [C64::new(1.0, 0.0), C64::from_polar(1.0, -w * tau)];
        let dyn_m: DMatrix<C64> = DMatrix::from_fn(4, 4, |r, c| {
            C64::new(self.k[(r, c)] - w * w * self.m[(r, c)], w * self.c[(r, c)])
        });
        let mut f = DVector::<C64>::zeros(4);
        f[2] = z[0] * self.kt[0];
        f[3] = z[1] * self.kt[1];
        let q = dyn_m.lu().solve(&f).expect("regular");
        let acc = |v: C64| v * (-w * w);
        let zdef = |i: usize| (0..4).map(|j| q[j] * self.g[i][j]).sum::<C64>();
        HalfOutput::ALL
            .iter()
            .map(|o| match *o {
                HalfOutput::Heave => q[0],
                HalfOutput::Body(i) => q[0] + q[1] * self.g[i][1],
                HalfOutput::HeaveAcc => acc(q[0]),
                HalfOutput::PitchAcc => acc(q[1]),
                HalfOutput::SeatAcc => acc(q[0] - q[1] * self.seat_x),
                HalfOutput::Deflection(i) => zdef(i),
                HalfOutput::TireDeflection(i) => q[2 + i] - z[i],
                HalfOutput::TireLoad(i) => (q[2 + i] - z[i]) * (-self.kt[i]),
            })
            .collect()
    }

    /// The eigenvalues of the equations of motion (the first-order companion form).
    fn eigenvalues(&self) -> Vec<C64> {
        let minv = self.m.clone().try_inverse().expect("masses");
        let mut a = DMatrix::zeros(8, 8);
        for i in 0..4 {
            a[(i, i + 4)] = 1.0;
        }
        a.view_mut((4, 0), (4, 4)).copy_from(&(-&minv * &self.k));
        a.view_mut((4, 4), (4, 4)).copy_from(&(-&minv * &self.c));
        a.complex_eigenvalues().iter().copied().collect()
    }
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

fn sweep() -> SineSweep {
    SineSweep {
        periods: 10,
        settle_min_periods: 5,
        settle_min_s: 6.0,
        ..SineSweep::default()
    }
}

#[test]
fn algorithm_1_of_a_passive_half_car_is_its_transfer_function_with_the_delay() {
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let model = HalfModel::passive("passive", plant.clone(), c);
    let r = reference(&v, c);
    let speed = 20.0;
    let tau = plant.delay_s(speed);
    let mut worst: f64 = 0.0;
    for k in 0..14 {
        let f = 0.5 * (40.0_f64).powf(k as f64 / 13.0);
        let got = alg1_point(&model, &sweep(), 1e-4, speed, f, &no_cancel()).expect("runs");
        let want = r.response(f, tau);
        for (j, o) in HalfOutput::ALL.iter().enumerate() {
            // Heave displacement: the Algorithm-1 gain of a displacement includes its
            // static-offset-free oscillation only; all outputs compare the same way.
            let (g, w) = (got[j].norm(), want[j].norm());
            // Skip the bottom of a notch, where a gain 60 dB below the output's
            // largest is rounding, not a response.
            let scale = (0..14)
                .map(|kk| r.response(0.5 * (40.0_f64).powf(kk as f64 / 13.0), tau)[j].norm())
                .fold(0.0, f64::max);
            if w < 1e-3 * scale {
                continue;
            }
            let e = (db(g) - db(w)).abs();
            worst = worst.max(e);
            assert!(
                e < 0.02,
                "{} at {f:.3} Hz: Algorithm 1 {:.5} dB, analytic {:.5} dB",
                o.id(),
                db(g),
                db(w)
            );
            let dphi = (got[j] / want[j]).arg().abs();
            assert!(
                dphi < 2e-3,
                "{} at {f:.3} Hz: phase off by {dphi} rad",
                o.id()
            );
        }
    }
    assert!(worst > 0.0, "something was compared");
    eprintln!("Algorithm 1 against the analytic response: worst {worst:.2e} dB");
}

#[test]
fn the_engine_s_linear_model_is_the_equations_of_motion() {
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let lin = plant.linear(c);
    let r = reference(&v, c);
    for speed in [5.0, 20.0, 1e12] {
        let tau = plant.delay_s(speed);
        for f in [0.3, 1.1, 1.7, 4.0, 9.5, 13.0, 25.0] {
            let got = lin.response(f, tau, &HalfOutput::ALL);
            let want = r.response(f, tau);
            for (j, o) in HalfOutput::ALL.iter().enumerate() {
                assert!(
                    (got[j] - want[j]).norm() <= 1e-9 * want[j].norm().max(1e-12),
                    "{} at {f} Hz, v = {speed}: {} against {}",
                    o.id(),
                    got[j],
                    want[j]
                );
            }
        }
    }
}

#[test]
fn the_modes_are_the_eigenvalues_of_the_equations_of_motion() {
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let ms = modes(&plant, c);
    assert_eq!(ms.len(), 4, "heave, pitch and two wheel hops: {ms:?}");
    let eig = reference(&v, c).eigenvalues();
    for m in &ms {
        let nearest = eig
            .iter()
            .map(|e| (e - m.lambda).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-8 * m.lambda.norm(),
            "{:?}: λ = {} is no eigenvalue of the equations of motion",
            m.kind,
            m.lambda
        );
        assert!((m.f_n_hz - m.lambda.norm() / TAU).abs() < 1e-12);
    }
    let kinds: Vec<HalfModeKind> = ms.iter().map(|m| m.kind).collect();
    assert_eq!(
        kinds,
        [
            HalfModeKind::Heave,
            HalfModeKind::Pitch,
            HalfModeKind::WheelHop(FRONT),
            HalfModeKind::WheelHop(REAR)
        ]
    );
    let h = v.half().unwrap();
    // The heave mode's node lies outside the wheelbase, the pitch mode's within it.
    let heave_node = ms[0].node_x_m.expect("a node");
    let pitch_node = ms[1].node_x_m.expect("a node");
    assert!(
        heave_node > h.a_m || heave_node < -h.b_m,
        "heave node {heave_node}"
    );
    assert!(
        pitch_node < h.a_m && pitch_node > -h.b_m,
        "pitch node {pitch_node}"
    );
    // Body modes about 1–2 Hz, wheel hops near √((k+kt)/m)/2π.
    assert!(ms[0].f_n_hz > 0.8 && ms[0].f_n_hz < 2.0, "{:?}", ms[0]);
    assert!(ms[1].f_n_hz > 0.8 && ms[1].f_n_hz < 2.5, "{:?}", ms[1]);
    let hop = |m: f64, k: f64, kt: f64| ((k + kt) / m).sqrt() / TAU;
    let hf = hop(30.2, 30_000.0, 181_000.0);
    let hr = hop(49.7, 32_500.0, 181_000.0);
    assert!(
        (ms[2].f_n_hz / hf - 1.0).abs() < 0.1,
        "{} vs {hf}",
        ms[2].f_n_hz
    );
    assert!(
        (ms[3].f_n_hz / hr - 1.0).abs() < 0.1,
        "{} vs {hr}",
        ms[3].f_n_hz
    );
}

#[test]
fn with_the_dynamic_index_one_each_corner_is_its_quarter_car() {
    // I = M·a·b: the front and rear corners do not couple; the seat over the front axle
    // feels exactly the front quarter car (body share M·b/(a+b)), whatever the delay.
    let (mut v, c) = published();
    let (m, a, b) = (v.m_body_kg, 1.116, 1.232);
    if let VehicleKind::Half(h) = &mut v.kind {
        h.pitch_inertia_kg_m2 = m * a * b;
        h.seat_x_m = a;
    }
    let plant = HalfPlant::new(&v).expect("half car");
    let lin = plant.linear(c);
    let mut q = v.clone();
    q.kind = VehicleKind::Quarter;
    q.m_body_kg = m * b / (a + b);
    let quarter = LinearModel::new(&Plant::new(&q), c[0]);
    for speed in [8.0, 30.0] {
        for f in [0.7, 1.3, 3.0, 8.0, 12.0, 20.0] {
            let h = lin.response(f, plant.delay_s(speed), &HalfOutput::ALL);
            // Quarter-car outputs: [z, z̈, zdeft, zdef].
            let qr = quarter.frequency_response(f);
            for (got, want, what) in [
                (h[5], qr[1], "seat acceleration"),
                (h[6], qr[3], "front deflection"),
                (h[8], qr[2], "front tire deflection"),
            ] {
                assert!(
                    (got - want).norm() < 1e-9 * want.norm(),
                    "{what} at {f} Hz: {got} against the quarter car's {want}"
                );
            }
        }
    }
    // And the simulated half car agrees (Algorithm 1, not the linear algebra).
    let model = HalfModel::passive("decoupled", plant, c);
    let got = alg1_point(&model, &sweep(), 1e-4, 15.0, 1.3, &no_cancel()).expect("runs");
    let want = quarter.frequency_response(1.3)[1].norm();
    assert!((db(got[5].norm()) - db(want)).abs() < 0.02);
}

#[test]
fn the_wheelbase_filter_notches_where_the_delay_says_and_vanish_at_infinite_speed() {
    // A symmetric car (equal axles, a = b, seat at the centre of gravity): the heave
    // cancels where the rear road is half a cycle behind (f = v/(2L)), the pitch where it
    // is a whole cycle behind (f = v/L); without a delay nothing pitches.
    let (mut v, c) = published();
    let front = v.front_axle();
    if let VehicleKind::Half(h) = &mut v.kind {
        h.a_m = 1.2;
        h.b_m = 1.2;
        h.seat_x_m = 0.0;
        h.rear = front;
    }
    let c = [c[0], c[0]];
    let plant = HalfPlant::new(&v).expect("half car");
    let model = HalfModel::passive("symmetric", plant.clone(), c);
    let lin = plant.linear(c);
    let l = plant.wheelbase();
    for speed in [8.0, 12.0] {
        let tau = plant.delay_s(speed);
        let f_heave = speed / (2.0 * l);
        let f_pitch = speed / l;
        let at = |f: f64, tau: f64| {
            alg1_point(&model, &sweep(), 1e-4, l / tau, f, &no_cancel()).expect("runs")
        };
        let no_delay = lin.response(f_heave, 0.0, &HalfOutput::ALL);
        let notch = at(f_heave, tau);
        assert!(
            notch[3].norm() < 1e-3 * no_delay[3].norm(),
            "heave at {f_heave} Hz, v = {speed}: {} against {} without the delay",
            notch[3].norm(),
            no_delay[3].norm()
        );
        let pitch_notch = at(f_pitch, tau);
        let pitch_peak = at(f_heave, tau);
        assert!(
            pitch_notch[4].norm() < 1e-3 * pitch_peak[4].norm(),
            "pitch at {f_pitch} Hz: {} against {} at {f_heave} Hz",
            pitch_notch[4].norm(),
            pitch_peak[4].norm()
        );
    }
    // v → ∞: the same road under both wheels at once, no pitch at any frequency.
    for f in [0.5, 1.5, 5.0, 12.0] {
        let h = alg1_point(&model, &sweep(), 1e-4, 1e12, f, &no_cancel()).expect("runs");
        assert!(
            h[4].norm() < 1e-6 * h[3].norm(),
            "pitch at {f} Hz with no delay: {}",
            h[4].norm()
        );
    }
}

#[test]
fn iso_class_b_rms_values_are_the_band_integrals_with_the_delay() {
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let model = HalfModel::passive("passive", plant.clone(), c);
    let lin = plant.linear(c);
    let dt = 5e-4;
    for speed in [10.0, 20.0, 30.0] {
        let road = IsoRoad {
            class: RoadClass::B,
            speed_m_s: speed,
            ..IsoRoad::default()
        };
        let BroadbandRoad::Iso(rec) = analysis::iso_road(&road, 600.0, dt).expect("road") else {
            panic!("an ISO record");
        };
        let (f1, f2) = rec.band_hz();
        let heights: Vec<f64> = rec.samples().take(rec.steps()).collect();
        let track = Track::Samples {
            dt,
            heights,
            periodic: true,
        };
        let steps = rec.steps() as u64;
        let got = rms(&model, &track, speed, dt, steps, 20.0, &no_cancel()).expect("runs");
        // ∫|H|²·G df over the record's band, G(f) = Gd(f/v)/v with Gd = Gd(n0)·(n/n0)^−w.
        let (gd0, w) = RoadClass::B.level();
        let g = |f: f64| gd0 * (f / speed / 0.1).powf(-w) / speed;
        let n = 40_000;
        let mut var = vec![0.0; HalfOutput::ALL.len()];
        let (l1, l2) = (f1.ln(), f2.ln());
        for k in 0..=n {
            let f = (l1 + (l2 - l1) * k as f64 / n as f64).exp();
            let weight = if k == 0 || k == n { 0.5 } else { 1.0 } * (l2 - l1) / n as f64 * f;
            let h = lin.response(f, plant.delay_s(speed), &HalfOutput::ALL);
            for (vj, hj) in var.iter_mut().zip(&h) {
                *vj += weight * hj.norm_sqr() * g(f);
            }
        }
        for (j, o) in HalfOutput::ALL.iter().enumerate() {
            let want = var[j].sqrt();
            let e = got[j] / want - 1.0;
            eprintln!("{} at {speed} m/s: {:+.3} %", o.id(), 100.0 * e);
            assert!(
                e.abs() < 0.03,
                "{} at {speed} m/s: RMS {:.5e} against ∫|H|²G df = {:.5e} ({:+.2} %)",
                o.id(),
                got[j],
                want,
                100.0 * e
            );
        }
    }
}

#[test]
fn a_semi_active_damper_pinned_at_one_coefficient_is_the_passive_one() {
    use suspension_engine::project::{ControlLaw, Damper, Project, Settings, Variant};
    let (v, c) = published();
    let semi = |c: f64| Damper::SemiActive {
        c_min: c,
        c_max: c,
        actuator_hz: None,
        controller_rate_hz: None,
        mr: None,
        law: ControlLaw::Skyhook,
    };
    let project = Project {
        version: suspension_engine::project::FORMAT_VERSION,
        name: String::new(),
        description: String::new(),
        vehicles: vec![v.clone()],
        variants: vec![Variant {
            name: "pinned".into(),
            vehicle: v.name.clone(),
            color: [0, 0, 0],
            visible: true,
            damper: semi(c[0]),
            rear_damper: Some(semi(c[1])),
        }],
        settings: Settings::default(),
        studies: Vec::new(),
    };
    let model = HalfModel::new(&project, &project.variants[0]).expect("resolves");
    let passive = HalfModel::passive("passive", model.plant.clone(), c);
    let bump = Track::Bump(suspension_engine::project::BumpTest::default());
    let a = rms(&model, &bump, 10.0, 1e-4, 20_000, 0.0, &no_cancel()).expect("runs");
    let b = rms(&passive, &bump, 10.0, 1e-4, 20_000, 0.0, &no_cancel()).expect("runs");
    assert_eq!(a, b, "the same coefficients, the same steps");
    // And a real skyhook does something different from the passive damper.
    let mut p2 = project.clone();
    p2.variants[0].damper = Damper::SemiActive {
        c_min: 300.0,
        c_max: 4000.0,
        actuator_hz: None,
        controller_rate_hz: None,
        mr: None,
        law: ControlLaw::Skyhook,
    };
    p2.variants[0].rear_damper = None;
    let sky = HalfModel::new(&p2, &p2.variants[0]).expect("resolves");
    let s = rms(&sky, &bump, 10.0, 1e-4, 20_000, 0.0, &no_cancel()).expect("runs");
    assert!(
        (s[1] / b[1] - 1.0).abs() > 0.02,
        "skyhook {} passive {}",
        s[1],
        b[1]
    );
}

#[test]
fn on_a_class_b_road_at_20_m_s_the_delay_triples_the_pitch_and_lowers_the_heave() {
    // The published car on class B at 20 m/s: the pitch acceleration with the wheelbase
    // delay against the same model with both wheels on the same road at once.
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let lin = plant.linear(c);
    let speed = 20.0;
    let (gd0, w) = RoadClass::B.level();
    let g = |f: f64| gd0 * (f / speed / 0.1).powf(-w) / speed;
    let var = |tau: f64| {
        let (l1, l2) = ((0.011 * speed).ln(), (2.83 * speed).ln());
        let n = 20_000;
        let mut v = [0.0; 2];
        for k in 0..=n {
            let f = (l1 + (l2 - l1) * k as f64 / n as f64).exp();
            let h = lin.response(f, tau, &[HalfOutput::HeaveAcc, HalfOutput::PitchAcc]);
            let wt = if k == 0 || k == n { 0.5 } else { 1.0 } * (l2 - l1) / n as f64 * f * g(f);
            v[0] += wt * h[0].norm_sqr();
            v[1] += wt * h[1].norm_sqr();
        }
        v.map(f64::sqrt)
    };
    let with = var(plant.delay_s(speed));
    let without = var(0.0);
    let (heave, pitch) = (with[0] / without[0], with[1] / without[1]);
    eprintln!("with the delay: heave ×{heave:.3}, pitch ×{pitch:.3}");
    assert!(pitch > 2.5 && pitch < 3.5, "pitch ×{pitch}");
    assert!(heave > 0.65 && heave < 0.85, "heave ×{heave}");
}

#[test]
fn a_decoupled_half_car_s_front_corner_under_each_law_is_the_quarter_car_under_it() {
    // With I = M·a·b and the seat over the front axle, the front corner of the half car is
    // its quarter car whatever the rear does: the decentralised law of the half car's
    // front damper (reading the body's motion at the front axle) must give that quarter
    // car's Algorithm 1 under the quarter car's own law. Skyhook is stepped by the
    // tabulated maps of both cars; PDD and SH-LA between their limits by the half car's
    // RK4 against the quarter car's polynomial step; LQ by the half car's whole-state
    // gain (its front row the quarter car's on these corners) against the quarter car's.
    use suspension_engine::project::{ControlLaw, Damper, Project, Settings, Variant};
    let (mut v, _) = published();
    let (m, a, b) = (v.m_body_kg, 1.116, 1.232);
    if let VehicleKind::Half(h) = &mut v.kind {
        h.pitch_inertia_kg_m2 = m * a * b;
        h.seat_x_m = a;
    }
    let mut q = v.clone();
    q.kind = VehicleKind::Quarter;
    q.m_body_kg = m * b / (a + b);
    q.name = "front corner".into();
    let laws = [
        ControlLaw::Skyhook,
        ControlLaw::Pdd,
        ControlLaw::SkyhookLa {
            alpha: 0.5,
            c_sky: None,
        },
        ControlLaw::Lq {
            q_a: 1.0,
            q_d: 1e4,
            q_t: 1e5,
            r: 1e-6,
        },
    ];
    for law in laws {
        let sky = Damper::SemiActive {
            c_min: 400.0,
            c_max: 3500.0,
            actuator_hz: None,
            controller_rate_hz: None,
            mr: None,
            law: law.clone(),
        };
        let variant = |name: &str, vehicle: &str| Variant {
            name: name.into(),
            vehicle: vehicle.into(),
            color: [0, 0, 0],
            visible: true,
            damper: sky.clone(),
            rear_damper: None,
        };
        let settings = Settings {
            sine_sweep: sweep(),
            speed_m_s: 15.0,
            ..Settings::default()
        };
        let project = Project {
            version: suspension_engine::project::FORMAT_VERSION,
            name: String::new(),
            description: String::new(),
            vehicles: vec![v.clone(), q.clone()],
            variants: vec![variant("half", &v.name), variant("quarter", &q.name)],
            settings,
            studies: Vec::new(),
        };
        let half =
            suspension_engine::sim::Model::new(&project, &project.variants[0]).expect("half");
        let quarter =
            suspension_engine::sim::Model::new(&project, &project.variants[1]).expect("quarter");
        assert!(half.half.is_some() && quarter.half.is_none());
        for f in [0.8, 1.5, 3.0, 9.0, 14.0] {
            let h =
                analysis::alg1::alg1_point(&half, &project.settings, f, &no_cancel()).expect("h");
            let qp = analysis::alg1::alg1_point(&quarter, &project.settings, f, &no_cancel())
                .expect("q");
            for o in 0..4 {
                let (x, y) = (h.variance_gain[o], qp.variance_gain[o]);
                assert!(
                    (x / y - 1.0).abs() < 1e-6,
                    "{law:?}, output {o} at {f} Hz: half car {x}, quarter car {y}"
                );
            }
        }
    }
}

#[test]
fn a_symmetric_decoupled_car_s_repeated_modes_are_pure_heave_and_pure_pitch() {
    // Equal axles, a = b and I = M·a·b: heave and pitch share one frequency, as do the two
    // wheel hops. The modes must still come out as one of each, the heave without a node
    // (or far away) and the pitch turning about the centre of gravity.
    let (mut v, _) = published();
    let front = v.front_axle();
    let m = v.m_body_kg;
    if let VehicleKind::Half(h) = &mut v.kind {
        h.a_m = 1.2;
        h.b_m = 1.2;
        h.pitch_inertia_kg_m2 = m * 1.2 * 1.2;
        h.rear = front;
    }
    let plant = HalfPlant::new(&v).expect("half car");
    for c in [[0.0, 0.0], [1500.0, 1500.0]] {
        let ms = modes(&plant, c);
        let kinds: Vec<HalfModeKind> = ms.iter().map(|m| m.kind).collect();
        assert_eq!(
            kinds,
            [
                HalfModeKind::Heave,
                HalfModeKind::Pitch,
                HalfModeKind::WheelHop(FRONT),
                HalfModeKind::WheelHop(REAR)
            ],
            "c = {c:?}: {ms:?}"
        );
        assert!((ms[0].f_n_hz / ms[1].f_n_hz - 1.0).abs() < 1e-6);
        assert!(
            ms[0].node_x_m.is_none_or(|x| x.abs() > 100.0),
            "{:?}",
            ms[0]
        );
        let pitch_node = ms[1].node_x_m.expect("a pitch node");
        assert!(pitch_node.abs() < 1e-3, "pitch node at {pitch_node} m");
    }
}

#[test]
fn the_rear_corner_reported_is_the_rear_quarter_car_on_the_delayed_road() {
    // I = M·a·b, the seat over the rear axle, the rear corner reported: Algorithm 1 as a
    // run computes it is the rear quarter car's gain (the delay only turns the phase).
    use suspension_engine::project::{Corner, Damper, Project, Settings, Variant};
    let (mut v, c) = published();
    let (m, a, b) = (v.m_body_kg, 1.116, 1.232);
    if let VehicleKind::Half(h) = &mut v.kind {
        h.pitch_inertia_kg_m2 = m * a * b;
        h.seat_x_m = -b;
        h.corner = Corner::Rear;
    }
    let rear = v.half().expect("half").rear.clone();
    let mut q = v.clone();
    q.kind = VehicleKind::Quarter;
    q.m_body_kg = m * a / (a + b);
    q.m_wheel_kg = rear.m_wheel_kg;
    q.k_spring_n_per_m = rear.k_spring_n_per_m;
    q.k_tire_n_per_m = rear.k_tire_n_per_m;
    let quarter = LinearModel::new(&Plant::new(&q), c[1]);
    let project = Project {
        version: suspension_engine::project::FORMAT_VERSION,
        name: String::new(),
        description: String::new(),
        vehicles: vec![v.clone()],
        variants: vec![Variant {
            name: "passive".into(),
            vehicle: v.name.clone(),
            color: [0, 0, 0],
            visible: true,
            damper: Damper::Passive { c: c[0] },
            rear_damper: Some(Damper::Passive { c: c[1] }),
        }],
        settings: Settings {
            sine_sweep: sweep(),
            speed_m_s: 12.0,
            ..Settings::default()
        },
        studies: Vec::new(),
    };
    let model = suspension_engine::sim::Model::new(&project, &project.variants[0]).expect("m");
    assert_eq!(
        model.plant.m_wheel, rear.m_wheel_kg,
        "the rear corner's plant"
    );
    for f in [0.9, 1.6, 4.0, 10.0] {
        let pt = analysis::alg1::alg1_point(&model, &project.settings, f, &no_cancel()).expect("a");
        let h = quarter.frequency_response(f);
        for (o, ho) in h.iter().enumerate() {
            let e = 10.0 * (pt.first_harmonic[o] / ho.norm_sqr()).log10();
            assert!(e.abs() < 0.02, "output {o} at {f} Hz: {e} dB");
        }
    }
}

#[test]
fn the_half_car_s_lq_gain_on_decoupled_corners_is_the_quarter_car_s() {
    // I = M·a·b and the comfort at the front axle: the cost separates into the front
    // quarter car's LQ problem and a rear one without an acceleration weight, so the front
    // row of the half car's whole-state gain is the front quarter car's gain (on its own
    // states, zero on the rear's).
    use suspension_engine::lq::lq_gain;
    use suspension_engine::project::LqWeights;
    let (mut v, _) = published();
    let (m, a, b) = (v.m_body_kg, 1.116, 1.232);
    if let VehicleKind::Half(h) = &mut v.kind {
        h.pitch_inertia_kg_m2 = m * a * b;
        h.seat_x_m = a;
    }
    let plant = HalfPlant::new(&v).expect("half car");
    let w = LqWeights {
        q_a: 1.0,
        q_d: 1e4,
        q_t: 1e5,
        r: 1e-6,
    };
    let k = suspension_engine::halfcar::lq::half_lq_gain(&plant, &w).expect("solves");
    let mut q = v.clone();
    q.kind = VehicleKind::Quarter;
    q.m_body_kg = m * b / (a + b);
    // The quarter car's state [zdef, ż, zdeft, żt]; the front corner's body velocity is
    // ż − a·θ̇, so its ż gain appears on ż and, times −a, on θ̇.
    let kq = lq_gain(&Plant::new(&q), &w).expect("quarter solves");
    let front = k[FRONT];
    let want = [kq[0], 0.0, kq[2], 0.0, kq[1], -a * kq[1], kq[3], 0.0];
    let scale = kq.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    for (j, (g, w)) in front.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() < 1e-6 * scale,
            "front gain {j}: half car {g}, quarter car {w}"
        );
    }
    // The published car (coupled): a solution that stabilises it, and a law that runs.
    let (v, _) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let k = suspension_engine::halfcar::lq::half_lq_gain(&plant, &w).expect("solves");
    assert!(k.iter().flatten().all(|x| x.is_finite()));
}

#[test]
fn a_decoupled_half_car_s_mr_dampers_are_each_corner_s_quarter_car_mr_damper() {
    // With I = M·a·b each corner is its quarter car, whatever the other corner's damper:
    // an MR damper (Bouc-Wen in front, tanh at the rear, each under skyhook) on each corner
    // of the half car must give, at each corner, what the quarter car's own MR simulator
    // gives on that corner's quarter car (the seat over that corner's axle).
    use suspension_engine::project::{
        ControlLaw, Corner, Damper, MrDamper, Project, Settings, Variant,
    };
    let (mut v, _) = published();
    let (m, a, b) = (v.m_body_kg, 1.116, 1.232);
    if let VehicleKind::Half(h) = &mut v.kind {
        h.pitch_inertia_kg_m2 = m * a * b;
    }
    let mr = |d: MrDamper| Damper::SemiActive {
        c_min: 300.0,
        c_max: 3000.0,
        actuator_hz: None,
        controller_rate_hz: None,
        mr: Some(d),
        law: ControlLaw::Skyhook,
    };
    let (front_mr, rear_mr) = (mr(MrDamper::bouc_wen()), mr(MrDamper::tanh()));
    let settings = Settings {
        sine_sweep: sweep(),
        speed_m_s: 15.0,
        reference: "quarter".into(),
        ..Settings::default()
    };
    for (corner, seat, share, damper) in [
        (Corner::Front, a, b / (a + b), &front_mr),
        (Corner::Rear, -b, a / (a + b), &rear_mr),
    ] {
        let mut hv = v.clone();
        if let VehicleKind::Half(h) = &mut hv.kind {
            h.seat_x_m = seat;
            h.corner = corner;
        }
        let axle = match corner {
            Corner::Front => hv.front_axle(),
            Corner::Rear => hv.half().expect("half").rear.clone(),
        };
        let mut q = hv.clone();
        q.kind = VehicleKind::Quarter;
        q.name = "corner".into();
        q.m_body_kg = m * share;
        q.m_wheel_kg = axle.m_wheel_kg;
        q.k_spring_n_per_m = axle.k_spring_n_per_m;
        q.k_tire_n_per_m = axle.k_tire_n_per_m;
        let project = Project {
            version: suspension_engine::project::FORMAT_VERSION,
            name: String::new(),
            description: String::new(),
            vehicles: vec![hv.clone(), q.clone()],
            variants: vec![
                Variant {
                    name: "half".into(),
                    vehicle: hv.name.clone(),
                    color: [0, 0, 0],
                    visible: true,
                    damper: front_mr.clone(),
                    rear_damper: Some(rear_mr.clone()),
                },
                Variant {
                    name: "quarter".into(),
                    vehicle: q.name.clone(),
                    color: [0, 0, 0],
                    visible: true,
                    damper: damper.clone(),
                    rear_damper: None,
                },
            ],
            settings: settings.clone(),
            studies: Vec::new(),
        };
        let issues = suspension_engine::validate(&project);
        assert!(issues.is_empty(), "{issues:?}");
        let half = suspension_engine::sim::Model::new(&project, &project.variants[0]).expect("h");
        let quarter =
            suspension_engine::sim::Model::new(&project, &project.variants[1]).expect("q");
        for f in [0.8, 1.5, 4.0, 11.0] {
            let h = analysis::alg1::alg1_point(&half, &settings, f, &no_cancel()).expect("h");
            let qp = analysis::alg1::alg1_point(&quarter, &settings, f, &no_cancel()).expect("q");
            for o in 0..4 {
                let e = 10.0 * (h.variance_gain[o] / qp.variance_gain[o]).log10();
                assert!(
                    e.abs() < 0.01,
                    "{corner:?} corner, output {o} at {f} Hz: {e} dB from the quarter car"
                );
            }
        }
    }
}

#[test]
fn the_steady_state_rule_waits_for_the_rear_wheel() {
    // At 0.2 m/s the rear wheel meets the sine 11.7 s after the front; the front's transient
    // has died out well before that. The steady-state rule must still settle past the
    // rear's arrival (the fixed rule's 20 s do), so the answer is the response with the
    // delay.
    let (v, c) = published();
    let plant = HalfPlant::new(&v).expect("half car");
    let model = HalfModel::passive("passive", plant.clone(), c);
    let r = reference(&v, c);
    let speed = 0.2;
    let tau = plant.delay_s(speed);
    assert!(tau > 11.0);
    let slow = SineSweep {
        settle_min_s: 20.0,
        steady_tolerance: 1e-6,
        ..sweep()
    };
    for f in [2.0, 6.0] {
        let got = alg1_point(&model, &slow, 1e-4, speed, f, &no_cancel()).expect("runs");
        let want = r.response(f, tau);
        for (j, o) in HalfOutput::ALL.iter().enumerate() {
            let (g, w) = (got[j].norm(), want[j].norm());
            if w < 1e-6 {
                continue;
            }
            let e = (db(g) - db(w)).abs();
            assert!(
                e < 0.02,
                "{} at {f} Hz: {} dB against {} dB",
                o.id(),
                db(g),
                db(w)
            );
        }
    }
}
