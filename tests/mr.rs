//! MR dampers (ride.md §3): the loop test against the published table, the loops' shape,
//! the command mapping and the voltage lag, the sub-stepping's independence of its own
//! size and of the project's time step, and the validation of MR variants.

use suspension_workbench::mr::{self, MrResolved};
use suspension_workbench::project::{MrDamper, MrModel, TanhParams};

/// ride.md §3, Bouc-Wen loop test at 2.5 Hz, 1.5 cm: (v, peak force N, ∮F dx J/cycle).
const BOUC_WEN_TABLE: [(f64, f64, f64); 4] = [
    (0.0, 549.6, 26.8),
    (0.75, 911.3, 47.8),
    (1.5, 1267.7, 68.5),
    (2.25, 1618.9, 88.7),
];

/// ride.md §3, tanh model: peak forces (N) at the same test.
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
        suspension_workbench::project::io::pretty_config(),
    )
    .expect("write");
    assert_eq!(
        ron::from_str::<MrDamper>(&written).expect("read"),
        MrDamper::bouc_wen()
    );
}
