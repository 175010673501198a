//! MR dampers (methods.md §12): the loop test against the published table, the loops' shape,
//! the command mapping and the voltage lag, the sub-stepping's independence of its own
//! size and of the project's time step, and the validation of MR variants.

use suspension_engine::mr::{self, MrResolved};
use suspension_engine::project::{MrDamper, MrModel, TanhParams};

/// methods.md §12, Bouc-Wen loop test at 2.5 Hz, 1.5 cm: (v, peak force N, ∮F dx J/cycle).
const BOUC_WEN_TABLE: [(f64, f64, f64); 4] = [
    (0.0, 549.6, 26.8),
    (0.75, 911.3, 47.8),
    (1.5, 1267.7, 68.5),
    (2.25, 1618.9, 88.7),
];

/// methods.md §12, tanh model: peak forces (N) at the same test.
const TANH_TABLE: [(f64, f64); 4] = [(0.0, 539.0), (0.75, 898.0), (1.5, 1258.0), (2.25, 1617.0)];

const F_HZ: f64 = 2.5;
const X_M: f64 = 0.015;

fn bouc_wen_loop(v: f64) -> mr::Loop {
    mr::loop_cycle(&MrDamper::bouc_wen(), F_HZ, X_M, v)
}

#[test]
fn the_bouc_wen_loop_reproduces_the_published_peak_forces_and_energies_within_1_percent() {
    for (v, peak, energy) in BOUC_WEN_TABLE {
        let lp = bouc_wen_loop(v);
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(
            rel(lp.peak_force, peak) < 0.01,
            "{v} V: peak |F| {} N, table {peak} N",
            lp.peak_force
        );
        assert!(
            rel(lp.energy_j, energy) < 0.01,
            "{v} V: ∮F dx {} J, table {energy} J",
            lp.energy_j
        );
        // The table's peak is the rebound (positive) peak: it agrees to its last digit.
        assert!(
            (lp.f_max - peak).abs() < 0.1,
            "{v} V: largest F {} N, table {peak} N",
            lp.f_max
        );
        assert!(
            (lp.energy_j - energy).abs() < 0.05,
            "{v} V: {} J",
            lp.energy_j
        );
    }
}

#[test]
fn the_bouc_wen_loop_is_antisymmetric_within_0_2_percent() {
    for (v, _, _) in BOUC_WEN_TABLE {
        let lp = bouc_wen_loop(v);
        let n = lp.force.len();
        assert_eq!(n % 2, 0);
        // Half a period later the motion is mirrored: x(t + T/2) = −x(t), ẋ likewise.
        for i in 0..n / 2 {
            let j = i + n / 2;
            assert!((lp.x[i] + lp.x[j]).abs() < 1e-12 && (lp.x_dot[i] + lp.x_dot[j]).abs() < 1e-9);
            let gap = (lp.force[i] + lp.force[j]).abs();
            assert!(
                gap <= 0.002 * lp.peak_force,
                "{v} V, sample {i}: F = {} N, mirrored {} N",
                lp.force[i],
                lp.force[j]
            );
        }
    }
}

#[test]
fn the_force_at_rest_has_the_sign_of_the_preceding_velocity() {
    for (v, _, _) in BOUC_WEN_TABLE {
        let lp = bouc_wen_loop(v);
        let n = lp.force.len();
        let mut reversals = 0;
        for i in 1..n {
            let (before, after) = (lp.x_dot[i - 1], lp.x_dot[i]);
            if before.signum() != after.signum() {
                reversals += 1;
                // Where the velocity changes sign the force still pushes the way the
                // damper was moving: hysteresis.
                let f = if after.abs() < before.abs() {
                    lp.force[i]
                } else {
                    lp.force[i - 1]
                };
                assert_eq!(
                    f.signum(),
                    before.signum(),
                    "{v} V at x = {} m: F = {f} N after ẋ = {before} m/s",
                    lp.x[i]
                );
                assert!(f.abs() > 0.02 * lp.peak_force, "{v} V: {f} N");
            }
        }
        assert_eq!(reversals, 2, "{v} V");
    }
}

#[test]
fn every_cycle_dissipates_energy_though_not_every_instant() {
    for (v, _, _) in BOUC_WEN_TABLE {
        let lp = bouc_wen_loop(v);
        assert_eq!(lp.cycle_energy_j.len(), 5, "2 s at 2.5 Hz");
        for (k, e) in lp.cycle_energy_j.iter().enumerate() {
            assert!(*e > 0.0, "{v} V, cycle {k}: {e} J");
        }
        // F·ẋ < 0 somewhere: the damper gives energy back just after each reversal.
        let negative = (0..lp.force.len())
            .filter(|&i| lp.force[i] * lp.x_dot[i] < 0.0)
            .count();
        assert!(negative > 0, "{v} V");
    }
}

#[test]
fn the_bouc_wen_loop_does_not_depend_on_the_sub_step() {
    for (v, _, _) in BOUC_WEN_TABLE {
        let a = mr::loop_cycle_with_step(&MrDamper::bouc_wen(), F_HZ, X_M, v, 2e-5);
        let b = mr::loop_cycle_with_step(&MrDamper::bouc_wen(), F_HZ, X_M, v, 1e-5);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(a.peak_force, b.peak_force) < 1e-4,
            "{v} V: {} {}",
            a.peak_force,
            b.peak_force
        );
        assert!(
            rel(a.energy_j, b.energy_j) < 1e-4,
            "{v} V: {} {}",
            a.energy_j,
            b.energy_j
        );
    }
}

#[test]
fn the_tanh_model_gives_its_tabulated_peak_forces_within_1_n() {
    for (v, peak) in TANH_TABLE {
        let lp = mr::loop_cycle(&MrDamper::tanh(), F_HZ, X_M, v);
        assert!(
            (lp.peak_force - peak).abs() <= 1.0,
            "{v} V: {} N, table {peak} N",
            lp.peak_force
        );
        assert!(lp.energy_j > 0.0);
    }
}

#[test]
fn a_linear_damper_loop_is_its_ellipse() {
    let lp = mr::linear_loop(1500.0, F_HZ, X_M);
    let w = std::f64::consts::TAU * F_HZ;
    assert!((lp.peak_force - 1500.0 * w * X_M).abs() < 1e-9);
    // The trapezoid rule over the samples agrees with π·c·ω·X².
    let n = lp.x.len();
    let e: f64 = (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            0.5 * (lp.force[i] + lp.force[j]) * (lp.x[j] - lp.x[i])
        })
        .sum();
    assert!(
        (e - lp.energy_j).abs() < 1e-4 * lp.energy_j,
        "{e} {}",
        lp.energy_j
    );
}

#[test]
fn the_voltage_lag_reaches_1_minus_1_over_e_of_a_step_at_one_time_constant() {
    for damper in [MrDamper::bouc_wen(), MrDamper::tanh()] {
        let m = MrResolved::prescribed(&damper);
        let eta = damper.model.eta();
        let (h, v) = (1e-5, 2.25);
        let steps = (1.0 / (eta * h)).round() as usize;
        let mut s = [0.0; 3];
        for _ in 0..steps {
            // At rest: only the voltage moves.
            let (_, l1) = m.force_and_rates(0.0, 0.0, &s, v);
            let mid = [s[0], s[1], s[2] + 0.5 * h * l1[2]];
            let (_, l2) = m.force_and_rates(0.0, 0.0, &mid, v);
            let mid = [s[0], s[1], s[2] + 0.5 * h * l2[2]];
            let (_, l3) = m.force_and_rates(0.0, 0.0, &mid, v);
            let end = [s[0], s[1], s[2] + h * l3[2]];
            let (_, l4) = m.force_and_rates(0.0, 0.0, &end, v);
            s[2] += h / 6.0 * (l1[2] + 2.0 * l2[2] + 2.0 * l3[2] + l4[2]);
        }
        let t = steps as f64 * h;
        let expected = v * (1.0 - (-eta * t).exp());
        assert!((t - 1.0 / eta).abs() < h);
        assert!(
            (s[2] - expected).abs() < 1e-9,
            "{}: {} V, {expected} V",
            damper.model.label(),
            s[2]
        );
        assert!(
            (s[2] / v - (1.0 - (-1.0f64).exp())).abs() < 2e-3,
            "{}",
            s[2] / v
        );
    }
}

#[test]
fn two_state_laws_command_exactly_zero_or_v_max_and_continuous_laws_the_clamp() {
    let (lo, hi, v) = (900.0, 4300.0, 2.25);
    assert_eq!(mr::voltage(lo, lo, hi, v), 0.0);
    assert_eq!(mr::voltage(hi, lo, hi, v), v);
    for c in [950.0, 1500.0, 2600.0, 4000.0] {
        let expected = v * (c - lo) / (hi - lo);
        assert!(
            (mr::voltage(c, lo, hi, v) - expected).abs() <= 1e-15 * v,
            "{c}"
        );
    }
    assert_eq!(mr::voltage(0.0, lo, hi, v), 0.0);
    assert_eq!(mr::voltage(1e6, lo, hi, v), v);
}

/// The parameters and model of a damper round-trip through the project file.
#[test]
fn an_mr_damper_is_written_and_read_back_in_ron() {
    let text = "Some((model: BoucWen(()), v_max: 2.25))";
    let d: Option<MrDamper> = ron::from_str(text).expect("parse");
    assert_eq!(d, Some(MrDamper::bouc_wen()));
    let d: MrDamper = ron::from_str("(model: Tanh((beta_xdot: 40.0)))").expect("parse");
    assert_eq!(
        d.model,
        MrModel::Tanh(TanhParams {
            beta_xdot: 40.0,
            ..TanhParams::default()
        })
    );
    assert_eq!(d.v_max, 2.25);
    let written = ron::ser::to_string_pretty(
        &MrDamper::bouc_wen(),
        suspension_engine::project::io::pretty_config(),
    )
    .expect("write");
    assert_eq!(
        ron::from_str::<MrDamper>(&written).expect("read"),
        MrDamper::bouc_wen()
    );
}

// --- The quarter car with an MR damper --------------------------------------------------

use std::sync::atomic::AtomicBool;

use suspension_engine::analysis::alg1_point;
use suspension_engine::project::fields::{Field, FieldPath};
use suspension_engine::project::{
    self, ControlLaw, Damper, OptimalBound, Preset, Project, Variant,
};
use suspension_engine::road::bump_height;
use suspension_engine::sim::{DamperModel, Model, Simulator};
use suspension_engine::validation::validate;

/// The car with the passive reference, an ideal skyhook and skyhook on both MR models, the
/// controller at 1 kHz (so its sampling does not change with the time step).
fn mr_project() -> Project {
    let mut p = project::book_study(Preset::Car);
    p.settings.reference = "passive-cnom".into();
    p.variants
        .retain(|v| v.name == "passive-cnom" || v.name == "skyhook");
    let semi = |name: &str, mr: Option<MrDamper>, law: ControlLaw| Variant {
        name: name.into(),
        vehicle: "car".into(),
        color: [10, 20, 30],
        visible: true,
        damper: Damper::SemiActive {
            c_min: 2400.0,
            c_max: 8000.0,
            actuator_hz: None,
            controller_rate_hz: Some(1000.0),
            law,
            mr,
        },
        rear_damper: None,
    };
    p.variants.push(semi(
        "skyhook-bw",
        Some(MrDamper::bouc_wen()),
        ControlLaw::Skyhook,
    ));
    p.variants.push(semi(
        "skyhook-tanh",
        Some(MrDamper::tanh()),
        ControlLaw::Skyhook,
    ));
    p.variants.push(semi(
        "sh-la-bw",
        Some(MrDamper::bouc_wen()),
        ControlLaw::SkyhookLa {
            alpha: 0.5,
            c_sky: None,
        },
    ));
    p
}

fn model_of(p: &Project, name: &str) -> Model {
    Model::new(p, p.variant(name).expect("variant")).unwrap_or_else(|e| panic!("{e}"))
}

/// Peak |F|, peak |z̈| and RMS z̈ of the bump test (settings.bump) at step `dt`, sampled at
/// the common 1 ms grid.
fn bump_figures(m: &Model, p: &Project, dt: f64) -> [f64; 3] {
    let b = &p.settings.bump;
    let mut sim = Simulator::new(m, dt);
    let steps = (b.duration_s / dt).round() as u64;
    let every = (1e-4 / dt).round() as u64;
    let (mut peak_f, mut peak_a, mut sum_a2, mut n) = (0.0f64, 0.0f64, 0.0, 0.0);
    let cancel = AtomicBool::new(false);
    for k in 0..steps {
        let t = k as f64 * dt;
        let (z0, zm, z1) = (
            bump_height(b, t),
            bump_height(b, t + 0.5 * dt),
            bump_height(b, t + dt),
        );
        sim.step(z0, zm, z1);
        sim.check(&cancel).unwrap_or_else(|e| panic!("{e}"));
        if (k + 1) % every == 0 {
            let s = sim.sample(z1);
            peak_f = peak_f.max(s.force.abs());
            peak_a = peak_a.max(s.z_ddot.abs());
            sum_a2 += s.z_ddot * s.z_ddot;
            n += 1.0;
        }
    }
    [peak_f, peak_a, (sum_a2 / n).sqrt()]
}

/// The stated tolerance of the time-step independence (README): results of an MR variant
/// change by less than this (relative) when `settings.dt_s` halves from 1e-4 s, the
/// controller at a fixed rate.
const DT_HALVING_TOLERANCE: f64 = 1e-4;

#[test]
fn an_mr_variant_s_results_change_by_less_than_the_tolerance_when_dt_halves() {
    let p = mr_project();
    for name in ["skyhook-bw", "skyhook-tanh", "sh-la-bw"] {
        let m = model_of(&p, name);
        let a = bump_figures(&m, &p, 1e-4);
        let b = bump_figures(&m, &p, 5e-5);
        for k in 0..3 {
            let rel = (a[k] - b[k]).abs() / b[k];
            eprintln!("{name} bump figure {k}: {} / {} ({rel:.2e})", a[k], b[k]);
            assert!(
                rel < DT_HALVING_TOLERANCE,
                "{name} figure {k}: {} at 1e-4 s, {} at 5e-5 s",
                a[k],
                b[k]
            );
        }
        // Algorithm 1 at a few frequencies (its step is shrunk to divide the period).
        let cancel = AtomicBool::new(false);
        let mut fine = p.settings.clone();
        fine.dt_s = 5e-5;
        for f in [1.0, 2.5, 8.0] {
            let g = alg1_point(&m, &p.settings, f, &cancel).unwrap_or_else(|e| panic!("{e}"));
            let h = alg1_point(&m, &fine, f, &cancel).unwrap_or_else(|e| panic!("{e}"));
            for o in 0..4 {
                let rel = (g.variance_gain[o] - h.variance_gain[o]).abs() / h.variance_gain[o];
                eprintln!("{name} Algorithm 1 at {f} Hz, output {o}: {rel:.2e}");
                assert!(
                    rel < DT_HALVING_TOLERANCE,
                    "{name} at {f} Hz, output {o}: {rel}"
                );
            }
        }
    }
}

#[test]
fn halving_the_sub_step_changes_the_quarter_car_s_results_in_the_fourth_digit_at_most() {
    let p = mr_project();
    for name in ["skyhook-bw", "skyhook-tanh"] {
        let m = model_of(&p, name);
        let mut half = m.clone();
        // Sub-steps of half the length the model takes at 1e-4 s: twice as many.
        if let DamperModel::SemiActive { mr: Some(r), .. } = &mut half.damper {
            r.h_fixed = 0.5e-4 / f64::from(r.base_substeps(1e-4));
            r.yield_fraction *= 0.5;
        }
        let (n, n_half) = (
            m.mr().map(|r| r.base_substeps(1e-4)),
            half.mr().map(|r| r.base_substeps(1e-4)),
        );
        assert_eq!(n_half, n.map(|n| 2 * n), "{name}");
        let a = bump_figures(&m, &p, 1e-4);
        let b = bump_figures(&half, &p, 1e-4);
        for k in 0..3 {
            let rel = (a[k] - b[k]).abs() / b[k];
            eprintln!("{name} sub-step halved, figure {k}: {rel:.2e}");
            assert!(rel < 1e-4, "{name} figure {k}: {} against {}", a[k], b[k]);
        }
    }
}

#[test]
fn the_simulator_commands_the_mapped_voltage_and_reports_the_mr_force() {
    let p = mr_project();
    let b = &p.settings.bump;
    for (name, two_state) in [
        ("skyhook-bw", true),
        ("skyhook-tanh", true),
        ("sh-la-bw", false),
    ] {
        let m = model_of(&p, name);
        let mut sim = Simulator::new(&m, 1e-4);
        let (mut at_zero, mut at_max, mut between) = (0, 0, 0);
        for k in 0..20_000u64 {
            let t = k as f64 * 1e-4;
            let z1 = bump_height(b, t + 1e-4);
            sim.step(bump_height(b, t), bump_height(b, t + 0.5e-4), z1);
            let v = sim.mr_voltage().expect("an MR damper");
            let s = sim.sample(z1);
            // The law's coefficient is reported, the voltage is its mapping.
            assert_eq!(v, mr::voltage(s.c, 2400.0, 8000.0, 2.25), "{name}");
            assert!((2400.0..=8000.0).contains(&s.c), "{name}: c = {}", s.c);
            if v == 0.0 {
                at_zero += 1;
            } else if v == 2.25 {
                at_max += 1;
            } else {
                between += 1;
            }
            // The force is the model's, not c·żdef.
            let states = sim.mr_states().expect("states");
            let md = m.mr().expect("mr");
            assert_eq!(s.force, md.force(s.zdef(), s.zdef_dot(), &states));
        }
        assert!(
            at_zero > 0 && at_max > 0,
            "{name}: {at_zero} at 0 V, {at_max} at v_max"
        );
        assert_eq!(between == 0, two_state, "{name}: {between} steps between");
        // The velocity-driven refinement added sub-steps during the bump.
        let base = u64::from(m.mr().expect("mr").base_substeps(1e-4)) * 20_000;
        assert!(sim.mr_substeps() >= base, "{name}");
    }
}

/// The sub-steps per step of the Bouc-Wen skyhook on the car at 1e-4 s: the base 5 where
/// the damper moves slowly, more where the relative velocity needs them (`bench --mr`'s
/// cost per step is at the base count).
#[test]
fn the_velocity_refinement_adds_sub_steps_only_where_the_damper_moves_fast() {
    use suspension_engine::road::SineRoad;
    let p = project::load_str(project::examples::MR_DAMPER, "mr-damper.ron").expect("example");
    let m = model_of(&p, "skyhook-mr-bw");
    let dt: f64 = 1e-4;
    let mut per_step = Vec::new();
    for f in [1.0f64, 5.0, 12.0, 30.0] {
        let n = (1.0 / (f * dt)).round() as u64;
        let mut sim = Simulator::new(&m, dt);
        let mut road = SineRoad::new(0.01, n);
        let steps = 20_000;
        let mut before = 0;
        for k in 0..steps {
            if k == steps / 2 {
                before = sim.mr_substeps();
            }
            let (a, b, c) = road.advance();
            sim.step(a, b, c);
        }
        per_step.push((sim.mr_substeps() - before) as f64 / (steps / 2) as f64);
    }
    let b = &p.settings.bump;
    let mut sim = Simulator::new(&m, dt);
    for k in 0..(b.duration_s / dt).round() as u64 {
        let t = k as f64 * dt;
        sim.step(
            bump_height(b, t),
            bump_height(b, t + 0.5 * dt),
            bump_height(b, t + dt),
        );
    }
    per_step.push(sim.mr_substeps() as f64 / sim.steps() as f64);
    eprintln!("sub-steps per step, 1 cm sines at 1, 5, 12, 30 Hz and the bump: {per_step:?}");
    assert_eq!(per_step[0], 5.0, "at 1 Hz the damper moves slowly");
    assert!(
        per_step[1] > 5.0 && per_step[2] > per_step[1],
        "{per_step:?}"
    );
    assert!(
        per_step.iter().all(|n| *n >= 5.0 && *n < 10.0),
        "{per_step:?}"
    );
}

// --- Validation ---------------------------------------------------------------------------

fn index_of(p: &Project, name: &str) -> usize {
    p.variants
        .iter()
        .position(|v| v.name == name)
        .expect("variant")
}

#[test]
fn the_mr_project_is_valid() {
    let p = mr_project();
    assert_eq!(validate(&p), vec![]);
}

#[test]
fn every_mr_field_outside_its_range_is_refused_at_that_field() {
    let base = mr_project();
    let mut checked = 0;
    for name in ["skyhook-bw", "skyhook-tanh"] {
        let i = index_of(&base, name);
        for f in Field::ALL.into_iter().filter(|f| f.is_mr()) {
            let fp = FieldPath::variant(i, f);
            let r = f.spec().range;
            let mut outside = vec![f64::NAN, f64::INFINITY];
            if r.lo.is_finite() {
                outside.push(if r.lo_closed {
                    r.lo - 1.0 - r.lo.abs() * 0.01
                } else {
                    r.lo
                });
            }
            if r.hi.is_finite() {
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
                let issues = validate(&p);
                assert!(
                    issues.iter().any(|i| i.field == Some(fp)),
                    "{fp} = {v} outside {} not refused there: {issues:?}",
                    r.describe(f.spec().unit)
                );
                assert!(issues.iter().any(|i| i.path == fp.to_string()), "{fp}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn an_actuator_lag_on_an_mr_damper_is_refused_at_the_field() {
    let mut p = mr_project();
    let i = index_of(&p, "skyhook-bw");
    if let Damper::SemiActive { actuator_hz, .. } = &mut p.variants[i].damper {
        *actuator_hz = Some(15.0);
    }
    let issues = validate(&p);
    let path = format!("variants[{i}].damper.actuator_hz");
    let issue = issues
        .iter()
        .find(|x| x.path == path)
        .unwrap_or_else(|| panic!("{issues:?}"));
    assert!(
        issue.message.contains("None") && issue.message.contains("η"),
        "{}",
        issue.message
    );
    assert_eq!(issue.field, Some(FieldPath::variant(i, Field::ActuatorHz)));
    assert!(Model::new(&p, &p.variants[i]).is_err());
}

#[test]
fn a_time_step_too_large_for_an_mr_damper_is_refused_naming_the_field_and_the_variant() {
    let mut p = mr_project();
    // 3e-4 s: fine for the car, too long for 256 Bouc-Wen sub-steps at 5 m/s.
    p.settings.dt_s = 3e-4;
    let issues = validate(&p);
    let dt: Vec<_> = issues
        .iter()
        .filter(|i| i.path == "settings.dt_s")
        .collect();
    assert_eq!(dt.len(), 2, "{issues:?}");
    for name in ["skyhook-bw", "sh-la-bw"] {
        assert!(
            dt.iter()
                .any(|i| i.message.contains(name) && i.message.contains("Bouc-Wen")),
            "{dt:?}"
        );
    }
    assert!(
        dt[0].message.contains("(0, 0.0002738] s"),
        "{}",
        dt[0].message
    );
    // The tanh damper allows it, so does the same project without the Bouc-Wen variants.
    p.variants.retain(|v| !v.name.ends_with("-bw"));
    assert_eq!(validate(&p), vec![]);
    // A huge hysteresis rate needs a smaller step even at 1e-4 s.
    let mut p = mr_project();
    let i = index_of(&p, "skyhook-bw");
    assert!(FieldPath::variant(i, Field::MrGamma).set(&mut p, 1e13));
    let issues = validate(&p);
    let issue = issues
        .iter()
        .find(|x| x.path == "settings.dt_s")
        .unwrap_or_else(|| panic!("{issues:?}"));
    assert!(
        issue.concerns(FieldPath::variant(i, Field::MrGamma)),
        "{issue:?}"
    );
}

#[test]
fn an_mr_variant_as_the_optimal_bound_s_variant_is_refused() {
    let mut p = mr_project();
    p.settings.optimal_bound = Some(OptimalBound {
        variant: "skyhook-bw".into(),
        frontier_points: 0,
        ..OptimalBound::default()
    });
    let issues = validate(&p);
    let issue = issues
        .iter()
        .find(|i| i.path == "settings.optimal_bound.variant")
        .unwrap_or_else(|| panic!("{issues:?}"));
    assert!(
        issue.message.contains("MR") && issue.message.contains("skyhook-bw"),
        "{}",
        issue.message
    );
    // Left empty it takes the first ideal semi-active variant, even after an MR one.
    p.variants.swap(1, 2);
    assert!(p.variants[1].damper.mr().is_some());
    p.settings.optimal_bound = Some(OptimalBound {
        frontier_points: 0,
        ..OptimalBound::default()
    });
    assert_eq!(validate(&p), vec![]);
    assert_eq!(
        suspension_engine::pipeline::bound_variant(&p),
        Some(index_of(&p, "skyhook"))
    );
    // With only MR semi-active variants there is nothing to take the range from.
    p.variants.retain(|v| v.name != "skyhook");
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "settings.optimal_bound.variant"),
        "{issues:?}"
    );
}

#[test]
fn c_min_equal_to_c_max_is_refused_for_an_mr_damper() {
    let mut p = mr_project();
    let i = index_of(&p, "skyhook-tanh");
    assert!(FieldPath::variant(i, Field::CMin).set(&mut p, 8000.0));
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|x| x.path == format!("variants[{i}].damper.c_min") && x.message.contains("MR")),
        "{issues:?}"
    );
}

/// `∮F dx` of the loop test's last cycle by plain RK4 at step `h` (written here, beside
/// `mr::loop_cycle`, to see what the step does without sub-steps).
fn loop_energy_at(v: f64, h: f64) -> f64 {
    let m = MrResolved::prescribed(&MrDamper::bouc_wen());
    let w = std::f64::consts::TAU * F_HZ;
    let motion = |t: f64| (X_M * (w * t).sin(), X_M * w * (w * t).cos());
    let n = (0.4 / h).round() as usize;
    let mut s = [0.0, 0.0, v];
    let (mut e, mut prev) = (0.0, (0.0, 0.0));
    for k in 0..5 * n {
        let t = k as f64 * h;
        let stage = |t: f64, s: &[f64; 3]| {
            let (x, xd) = motion(t);
            m.force_and_rates(x, xd, s, v).1
        };
        let add = |a: &[f64; 3], b: &[f64; 3], c: f64| -> [f64; 3] {
            std::array::from_fn(|i| a[i] + c * b[i])
        };
        let l1 = stage(t, &s);
        let l2 = stage(t + 0.5 * h, &add(&s, &l1, 0.5 * h));
        let l3 = stage(t + 0.5 * h, &add(&s, &l2, 0.5 * h));
        let l4 = stage(t + h, &add(&s, &l3, h));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i]));
        let (x, xd) = motion(t + h);
        let f = m.force(x, xd, &s);
        if k >= 4 * n {
            e += 0.5 * (f + prev.1) * (x - prev.0);
        }
        prev = (x, f);
    }
    e
}

/// How the loop test depends on the step without sub-steps (README, "Sub-steps"): at
/// 1e-4 s plain RK4 still matches the sub-stepped loop, at 2e-4 s it is 10–25 % off.
#[test]
fn the_bouc_wen_loop_needs_steps_below_2e_4_s() {
    let mut worst = 0.0f64;
    for (v, _, _) in BOUC_WEN_TABLE {
        let reference = bouc_wen_loop(v).energy_j;
        let (a, b) = (loop_energy_at(v, 1e-4), loop_energy_at(v, 2e-4));
        eprintln!("{v} V: ∮F dx {reference} J sub-stepped, {a} J at 1e-4 s, {b} J at 2e-4 s");
        assert!(
            (a - reference).abs() < 1e-4 * reference,
            "{v} V: {a} against {reference}"
        );
        worst = worst.max((b / reference - 1.0).abs());
    }
    assert!(worst > 0.1, "{worst}");
}

// --- the damper loop test as pipeline work ---------------------------------------------

use suspension_engine::pipeline::{self, Analysis, Request, ResultKind, ResultStore};

#[test]
fn the_damper_loops_are_planned_once_per_variant_kept_and_replanned_only_when_their_test_changes() {
    let mut p = mr_project();
    let request = |p: &suspension_engine::Project| Request::all(p, &[Analysis::Loops]);
    let mut store = ResultStore::default();
    let plan = pipeline::plan(&p, &request(&p), &mut store);
    assert_eq!(plan.jobs.len(), p.variants.len());
    // An MR damper's cost counts its RK4 steps; a linear damper's loop is a closed form.
    let cost = |mr: bool| {
        let v = p
            .variants
            .iter()
            .find(|v| v.damper.mr().is_some() == mr)
            .expect("variant");
        plan.jobs
            .iter()
            .find(|j| j.variant.as_deref() == Some(v.name.as_str()))
            .map(|j| j.cost_steps)
            .expect("a job")
    };
    // At least 16 steps per reported sample, over every cycle, for four voltages.
    let least = 4.0 * (mr::loop_cycles(2.5) * mr::LOOP_POINTS * 16) as f64 * mr::SUBSTEP_COST;
    assert!(cost(true) >= least, "{} < {least}", cost(true));
    assert!(cost(false) < 1e4);
    let cancel = AtomicBool::new(false);
    for job in &plan.jobs {
        store.insert(job.run(&pipeline::Roads::default(), &cancel).expect("runs"));
    }
    // Kept: nothing to do again.
    assert!(pipeline::plan(&p, &request(&p), &mut store).jobs.is_empty());
    // The assembled loops are the engine's loop test of each variant's damper.
    let r = pipeline::assemble(&p, &store);
    for (v, res) in p.variants.iter().zip(&r.variants) {
        let want = mr::damper_loops(&v.damper, 2.5, 0.015);
        let got = res.loops.as_deref().expect("loops");
        assert_eq!(got.curves.len(), want.curves.len(), "{}", v.name);
        for (a, b) in got.curves.iter().zip(&want.curves) {
            // (A linear damper's voltage is NaN, so the curves are compared field by field.)
            assert_eq!(a.label, b.label, "{}", v.name);
            assert!(
                a.lp.force == b.lp.force && a.lp.x == b.lp.x,
                "{}: {}",
                v.name,
                a.label
            );
            assert_eq!(a.lp.energy_j, b.lp.energy_j, "{}: {}", v.name, a.label);
        }
        assert!(!res.loops_stale);
    }
    // Another vehicle leaves the loops (the damper alone is driven); another amplitude
    // replans every variant's, and until they run the old ones show, marked stale.
    p.vehicles[0].m_body_kg *= 1.1;
    assert!(pipeline::plan(&p, &request(&p), &mut store).jobs.is_empty());
    p.settings.loops.amplitude_m = 0.01;
    let again = pipeline::plan(&p, &request(&p), &mut store);
    assert_eq!(again.jobs.len(), p.variants.len());
    assert!(again.jobs.iter().all(|j| j.key.kind == ResultKind::Loops));
    let r = pipeline::assemble(&p, &store);
    assert!(
        r.variants
            .iter()
            .all(|v| v.loops_stale && v.loops.is_some())
    );
    // A cancelled job stops before it computes.
    let stop = AtomicBool::new(true);
    assert!(
        again.jobs[0]
            .run(&pipeline::Roads::default(), &stop)
            .is_err()
    );
}

#[test]
fn a_loop_test_out_of_range_is_refused_at_its_field() {
    let mut p = mr_project();
    p.settings.loops.f_hz = 50.0;
    let issues = validate(&p);
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert_eq!(issues[0].field, Some(FieldPath::settings(Field::LoopFHz)));
    assert_eq!(issues[0].path, "settings.loops.f_hz");
    assert!(
        issues[0].message.contains("got 50 Hz"),
        "{}",
        issues[0].message
    );
}
