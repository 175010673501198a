//! Every table: its columns (name, unit, meaning) beside its renderer.

use std::io::Write;

use super::csv::{Column, Csv, NumberRows, col, render};
use crate::analysis::{
    FR_OUTPUTS, NoiseOutcome, PSD_SIGNALS, SampleSink, Signal, TimeTest, timetest::SUMMARY_SIGNALS,
};
use crate::control::Law;
use crate::pipeline::RoadTest;
use crate::pipeline::RunResults;
use crate::project::{Damper, Project};
use crate::sim::{DamperModel, Model, Sample};

/// The columns of `variants.csv`.
pub(crate) fn variants_columns() -> Vec<Column> {
    let ns = "N·s/m";
    vec![
        col("variant", "text", "name of the variant"),
        col(
            "controller",
            "text",
            "damper law: passive, skyhook, skyhook-la, groundhook, hybrid, add, sh-add, pdd or lq",
        ),
        col("m_body_kg", "kg", "sprung mass M of the variant's vehicle"),
        col("m_wheel_kg", "kg", "unsprung mass m"),
        col("k_spring_n_per_m", "N/m", "suspension spring stiffness k"),
        col("k_tire_n_per_m", "N/m", "tire stiffness kt"),
        col(
            "c_min_ns_per_m",
            ns,
            "softest damping coefficient of a semi-active damper (empty: passive)",
        ),
        col(
            "c_max_ns_per_m",
            ns,
            "stiffest damping coefficient of a semi-active damper (empty: passive)",
        ),
        col(
            "c_passive_ns_per_m",
            ns,
            "damping coefficient of a passive damper (empty: semi-active)",
        ),
        col("vehicle", "text", "name of the vehicle"),
        col(
            "reference",
            "bool",
            "whether the variant is the reference of the normalised indexes",
        ),
        col(
            "alpha",
            "1",
            "skyhook-la blend α (1 pure skyhook, 0 passive-like; empty for the other laws)",
        ),
        col(
            "c_sky_ns_per_m",
            ns,
            "skyhook-la gain c_sky as resolved (empty for the other laws)",
        ),
        col(
            "beta",
            "1",
            "hybrid weight β of skyhook against groundhook (empty for the other laws)",
        ),
        col(
            "f_cross_hz",
            "Hz",
            "sh-add switching frequency α/2π as resolved (empty for the other laws)",
        ),
        col(
            "actuator_hz",
            "Hz",
            "bandwidth of the first-order actuator lag (empty: ideal)",
        ),
        col(
            "controller_rate_hz",
            "Hz",
            "sample rate of the controller (empty: every integration step)",
        ),
        col(
            "stroke_min_m",
            "m",
            "lower end of the free stroke (compression, negative)",
        ),
        col(
            "stroke_max_m",
            "m",
            "upper end of the free stroke (extension, positive)",
        ),
        col(
            "end_stop_n_per_m",
            "N/m",
            "end-stop stiffness outside the free stroke (empty: none)",
        ),
        col(
            "tire_lift_off",
            "bool",
            "whether the tire can leave the road",
        ),
        col(
            "lq_q_a",
            "1",
            "LQ weight of the chassis acceleration z̈², as given in the project (empty for the other laws)",
        ),
        col(
            "lq_q_d",
            "1",
            "LQ weight of the suspension deflection zdef², as given in the project",
        ),
        col(
            "lq_q_t",
            "1",
            "LQ weight of the tire deflection zdeft², as given in the project",
        ),
        col(
            "lq_r",
            "1",
            "LQ weight of the damper force u², as given in the project",
        ),
        col(
            "lq_k1_n_per_m",
            "N/m",
            "LQ gain on the suspension deflection, resolved for the vehicle",
        ),
        col("lq_k2_ns_per_m", ns, "LQ gain on the chassis velocity"),
        col("lq_k3_n_per_m", "N/m", "LQ gain on the tire deflection"),
        col("lq_k4_ns_per_m", ns, "LQ gain on the wheel velocity"),
        col(
            "mr_model",
            "text",
            "MR damper model: bouc-wen or tanh (empty: ideal damper)",
        ),
        col(
            "mr_v_max_v",
            "V",
            "command voltage of the MR damper at c_max (empty: ideal damper)",
        ),
    ]
}

/// `variants.csv`: the configuration of every variant.
pub(crate) fn variants_csv(project: &Project, models: &[Model]) -> Result<String, String> {
    render(|c| {
        c.columns(&variants_columns())?;
        for (v, m) in project.variants.iter().zip(models) {
            let veh = project.vehicle(&v.vehicle);
            let f = |g: fn(&crate::project::Vehicle) -> f64| veh.map(g);
            let (c_min, c_max, c_passive) = match v.damper {
                Damper::Passive { c } => (None, None, Some(c)),
                Damper::SemiActive { c_min, c_max, .. } => (Some(c_min), Some(c_max), None),
            };
            let (mut alpha, mut c_sky, mut beta, mut f_cross) = (None, None, None, None);
            let (mut act, mut rate) = (None, None);
            if let DamperModel::SemiActive { law, .. } = &m.damper {
                match *law {
                    Law::SkyhookLa { alpha: a, c_sky: s } => {
                        alpha = Some(a);
                        c_sky = Some(s);
                    }
                    Law::Hybrid { beta: b } => beta = Some(b),
                    Law::ShAdd { alpha: a } => f_cross = Some(a / std::f64::consts::TAU),
                    _ => {}
                }
            }
            if let Damper::SemiActive {
                actuator_hz,
                controller_rate_hz,
                ..
            } = v.damper
            {
                act = actuator_hz;
                rate = controller_rate_hz;
            }
            c.text(&v.name)?;
            c.text(v.damper.controller_id())?;
            for x in [
                f(|x| x.m_body_kg),
                f(|x| x.m_wheel_kg),
                f(|x| x.k_spring_n_per_m),
                f(|x| x.k_tire_n_per_m),
                c_min,
                c_max,
                c_passive,
            ] {
                c.num(x)?;
            }
            c.text(&v.vehicle)?;
            c.text(bool_text(v.name == project.settings.reference))?;
            for x in [
                alpha,
                c_sky,
                beta,
                f_cross,
                act,
                rate,
                f(|x| x.stroke_min_m),
                f(|x| x.stroke_max_m),
                veh.and_then(|x| x.end_stop_n_per_m),
            ] {
                c.num(x)?;
            }
            c.text(bool_text(veh.is_some_and(|x| x.tire_lift_off)))?;
            // The LQ law: its weights and the gain resolved for the variant's vehicle.
            let weights = match &v.damper {
                Damper::SemiActive { law, .. } => law.lq_weights(),
                Damper::Passive { .. } => None,
            };
            let gain = match &m.damper {
                DamperModel::SemiActive {
                    law: Law::Lq { k }, ..
                } => Some(*k),
                _ => None,
            };
            for x in [
                weights.map(|w| w.q_a),
                weights.map(|w| w.q_d),
                weights.map(|w| w.q_t),
                weights.map(|w| w.r),
            ] {
                c.num(x)?;
            }
            for i in 0..4 {
                c.num(gain.map(|k| k[i]))?;
            }
            // An MR damper: its model and voltage range (empty for the ideal damper).
            let mr = v.damper.mr();
            c.text(mr.map_or("", |d| d.model.id()))?;
            c.num(mr.map(|d| d.v_max))?;
            c.row_end()?;
        }
        Ok(())
    })
}

fn bool_text(b: bool) -> &'static str {
    if b { "true" } else { "false" }
}

/// The frequency-response gains of the four outputs, power ratios `|H|²` over the road
/// `zr` (`z̈`'s in 1/s⁴, the others dimensionless): `(column, unit, output)`.
const FR_GAIN_COLUMNS: [(&str, &str, &str); 4] = [
    ("z", "1", "chassis displacement z"),
    ("zdd_per_s4", "1/s⁴", "chassis acceleration z̈"),
    ("zdeft", "1", "tire deflection zdeft"),
    ("zdef", "1", "suspension deflection zdef"),
];

/// The columns of `fr_alg1.csv`.
pub(crate) fn fr_alg1_columns() -> Vec<Column> {
    let mut v = vec![
        col("variant", "text", "name of the variant"),
        col("f_hz", "Hz", "frequency of the sine road of Algorithm 1"),
    ];
    v.extend(gain_columns(&FR_GAIN_COLUMNS, "the road's"));
    v
}

/// Algorithm 1's columns of `outputs` (name, unit, what): the variance gains, the
/// first-harmonic gains, then their phases against `road`.
fn gain_columns(outputs: &[(&'static str, &'static str, &'static str)], road: &str) -> Vec<Column> {
    let mut v = Vec::new();
    for (name, unit, what) in outputs {
        v.push(col(
            name,
            unit,
            &format!("variance gain var({what})/var(zr) (not dB)"),
        ));
    }
    for (name, unit, what) in outputs {
        let name = match name.split_once('_') {
            Some((y, u)) => format!("{y}_h1_{u}"),
            None => format!("{name}_h1"),
        };
        v.push(col(
            &name,
            unit,
            &format!("first-harmonic gain |{what}|²/|zr|² (not dB)"),
        ));
    }
    for (name, _, what) in outputs {
        let y = name.split('_').next().unwrap_or(name);
        v.push(col(
            &format!("{y}_phase_deg"),
            "deg",
            &format!("phase of the first harmonic of {what} against {road}, in (−180, 180]"),
        ));
    }
    v
}

/// `fr_alg1.csv`: variance gains, then first-harmonic gains (ratios, not dB), then the
/// phase of the first-harmonic estimate (degrees in (−180, 180]).
pub fn fr_alg1_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&fr_alg1_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            for p in r.alg1.iter().flatten() {
                c.text(&v.name)?;
                c.num(Some(p.f_hz))?;
                for g in p.variance_gain.iter().chain(&p.first_harmonic) {
                    c.num(Some(*g))?;
                }
                for ph in p.phase_rad {
                    c.num(Some(ph.to_degrees()))?;
                }
                c.row_end()?;
            }
        }
        Ok(())
    })
}

/// The outputs of `half_fr_alg1.csv`: the other corner's, then the pitch acceleration.
const HALF_FR_COLUMNS: [(&str, &str, &str); 4] = [
    ("body", "1", "the body over the other corner's axle"),
    ("zdeft", "1", "the other corner's tire deflection"),
    ("zdef", "1", "the other corner's suspension deflection"),
    (
        "pitch_per_m2_s4",
        "1/(m²·s⁴)",
        "the pitch acceleration θ̈ (rad/s²)",
    ),
];

/// The columns of `half_fr_alg1.csv`.
pub(crate) fn half_fr_alg1_columns() -> Vec<Column> {
    let mut v = vec![
        col("variant", "text", "name of the variant (on a half car)"),
        col(
            "other_corner",
            "text",
            "front or rear: the corner the run does not report (fr_alg1.csv has the other)",
        ),
        col(
            "f_hz",
            "Hz",
            "frequency of the sine road of Algorithm 1 (the front road)",
        ),
    ];
    v.extend(gain_columns(&HALF_FR_COLUMNS, "the front road's"));
    v
}

/// `half_fr_alg1.csv`: a half car's other corner and pitch acceleration at every point of
/// Algorithm 1, from the same simulations as `fr_alg1.csv`.
pub(crate) fn half_fr_alg1_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&half_fr_alg1_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            let Some(h) = project.vehicle(&v.vehicle).and_then(|x| x.half()) else {
                continue;
            };
            let other = match h.corner {
                crate::project::Corner::Front => "rear",
                crate::project::Corner::Rear => "front",
            };
            for x in r.alg1_half.iter().flatten() {
                let o = &x.other;
                c.text(&v.name)?;
                c.text(other)?;
                c.num(Some(o.f_hz))?;
                for g in [
                    o.variance_gain[0],
                    o.variance_gain[2],
                    o.variance_gain[3],
                    x.pitch[0],
                    o.first_harmonic[0],
                    o.first_harmonic[2],
                    o.first_harmonic[3],
                    x.pitch[1],
                ] {
                    c.num(Some(g))?;
                }
                for ph in [o.phase_rad[0], o.phase_rad[2], o.phase_rad[3], x.pitch[2]] {
                    c.num(Some(ph.to_degrees()))?;
                }
                c.row_end()?;
            }
        }
        Ok(())
    })
}

/// The columns of `half_summary.csv`.
pub(crate) fn half_summary_columns() -> Vec<Column> {
    use crate::analysis::timetest::SUMMARY_SIGNALS;
    let mut v = vec![
        col("variant", "text", "name of the variant (on a half car)"),
        col("test", "text", "bump, noise or iso:<name>"),
        col(
            "corner",
            "text",
            "front or rear (both from the same simulation; the comfort acceleration is the reported point's)",
        ),
        col(
            "reported",
            "bool",
            "whether this is the corner the run reports (summary.csv has it)",
        ),
    ];
    for s in SUMMARY_SIGNALS {
        let (name, unit) = signal_column(s);
        v.push(col(
            &format!("peak_{name}"),
            unit,
            &format!("largest |{}| over the evaluated window", s.label()),
        ));
        v.push(col(
            &format!("rms_{name}"),
            unit,
            &format!("RMS of {} over the evaluated window", s.label()),
        ));
    }
    v.extend([
        col(
            "min_fn_n",
            "N",
            "smallest tire normal load over the whole run",
        ),
        col(
            "tire_load_rms_ratio",
            "1",
            "RMS of the dynamic tire load over the window, over the static load",
        ),
        col(
            "a_w_m_per_s2",
            "m/s²",
            "ISO 2631-1 weighted RMS of the comfort acceleration over the window",
        ),
        col(
            "pitch_rms_rad_per_s2",
            "rad/s²",
            "RMS of the pitch acceleration θ̈ over the window",
        ),
        col(
            "pitch_we_rms_rad_per_s2",
            "rad/s²",
            "RMS of the ISO 2631-1 We-weighted (rotational) pitch acceleration over the window",
        ),
    ]);
    v
}

/// `half_summary.csv`: every half-car variant's time tests, both corners side by side.
pub(crate) fn half_summary_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    use crate::analysis::timetest::SUMMARY_SIGNALS;
    use crate::pipeline::RoadTest;
    render(|c| {
        c.columns(&half_summary_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            let Some(h) = project.vehicle(&v.vehicle).and_then(|x| x.half()) else {
                continue;
            };
            // Each test with its other corner's (a broad-band test keeps it in its outcome).
            let mut tests: Vec<(String, &TimeTest, Option<&TimeTest>)> = Vec::new();
            if let Some(b) = &r.bump {
                tests.push(("bump".into(), b, b.other.as_deref()));
            }
            for t in RoadTest::all(project) {
                if let Some((o, _)) = t.outcome(r) {
                    let other = o.other.as_deref().map(|x| &x.test);
                    tests.push((t.csv_name(project), &o.test, other));
                }
            }
            for (name, t, other) in tests {
                let corners = [
                    (h.corner, true, Some(t)),
                    (
                        match h.corner {
                            crate::project::Corner::Front => crate::project::Corner::Rear,
                            crate::project::Corner::Rear => crate::project::Corner::Front,
                        },
                        false,
                        other,
                    ),
                ];
                for (corner, reported, test) in corners {
                    let Some(test) = test else {
                        continue;
                    };
                    let s = &test.summary;
                    c.text(&v.name)?;
                    c.text(&name)?;
                    c.text(corner.label())?;
                    c.text(if reported { "true" } else { "false" })?;
                    for k in 0..SUMMARY_SIGNALS.len() {
                        c.num(Some(s.peak[k]))?;
                        c.num(Some(s.rms[k]))?;
                    }
                    c.num(Some(s.min_fn_n))?;
                    c.num(Some(s.tire_load_rms_ratio))?;
                    c.num(Some(s.comfort.a_w))?;
                    c.num(s.pitch.map(|p| p.rms_rad_s2))?;
                    c.num(s.pitch.map(|p| p.a_w_rad_s2))?;
                    c.row_end()?;
                }
            }
        }
        Ok(())
    })
}

/// The columns of `half_indexes.csv`.
pub(crate) fn half_indexes_columns() -> Vec<Column> {
    let mut v = vec![col(
        "variant",
        "text",
        "name of the variant (on a half car)",
    )];
    for (index, what) in [
        ("jt_roadholding", "J̃rh (Algorithm 1)"),
        ("j_roadholding", "Jrh (random road)"),
    ] {
        for (axle, how) in [
            ("front", "of the front tire"),
            ("rear", "of the rear tire"),
            ("both", "of both tires' energies summed"),
        ] {
            v.push(col(
                &format!("{index}_{axle}"),
                "1",
                &format!(
                    "{what} {how} over the reference's same (a quarter-car reference's one tire for each axle)"
                ),
            ));
        }
    }
    v.push(col(
        "reference",
        "text",
        "the reference variant of the normalisation",
    ));
    v
}

/// `half_indexes.csv`: every half-car variant's road holding per axle and combined.
pub(crate) fn half_indexes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&half_indexes_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            let Some(x) = r.half_roadholding else {
                continue;
            };
            c.text(&v.name)?;
            for y in x.frequency.into_iter().chain(x.time) {
                c.num(y)?;
            }
            c.text(&project.settings.reference)?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// The columns of `fr_alg2.csv`.
pub(crate) fn fr_alg2_columns() -> Vec<Column> {
    let mut v = vec![
        col("variant", "text", "name of the variant"),
        col("f_hz", "Hz", "frequency of the Welch bin (random road)"),
    ];
    for (name, unit, what) in FR_GAIN_COLUMNS {
        v.push(col(
            name,
            unit,
            &format!("Welch gain G({what})/G(zr) on the random road (not dB)"),
        ));
    }
    v
}

/// `fr_alg2.csv`: Welch variance gains.
pub fn fr_alg2_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&fr_alg2_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            if let Some(n) = &r.noise {
                for (k, f) in n.alg2.f_hz.iter().enumerate() {
                    c.text(&v.name)?;
                    c.num(Some(*f))?;
                    for o in 0..FR_OUTPUTS.len() {
                        c.num(n.alg2.gain[o].get(k).copied())?;
                    }
                    c.row_end()?;
                }
            }
        }
        Ok(())
    })
}

/// The columns of `indexes.csv`.
pub fn indexes_columns() -> Vec<Column> {
    vec![
        col("variant", "text", "name of the variant"),
        col(
            "jt_comfort",
            "1",
            "J̃c: comfort frequency index (Algorithm 1) over the reference's",
        ),
        col(
            "jt_roadholding",
            "1",
            "J̃rh: road-holding frequency index (Algorithm 1) over the reference's",
        ),
        col(
            "j_comfort",
            "1",
            "Jc: comfort index of the random road over the reference's",
        ),
        col(
            "j_roadholding",
            "1",
            "Jrh: road-holding index of the random road over the reference's",
        ),
        col(
            "reference",
            "text",
            "the reference variant of the normalisation",
        ),
        col(
            "estimator",
            "text",
            "gain estimator of the frequency indexes (settings.estimator)",
        ),
        col(
            "integrand",
            "text",
            "what the frequency indexes integrate (settings.integrand)",
        ),
        col(
            "comfort_integrand",
            "text",
            "signal of the comfort indexes: z̈, or the weighted Wk·z̈/Wd·z̈",
        ),
    ]
}

/// `indexes.csv`: normalised indexes and the conventions they depend on.
pub fn indexes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let s = &project.settings;
    render(|c| {
        c.columns(&indexes_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            let i = &r.indexes;
            c.text(&v.name)?;
            for x in [i.jt_comfort, i.jt_roadholding, i.j_comfort, i.j_roadholding] {
                c.num(x)?;
            }
            c.text(&s.reference)?;
            c.text(&format!("{:?}", s.estimator))?;
            c.text(&format!("{:?}", s.integrand))?;
            c.text(crate::analysis::comfort_integrand(s))?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// The columns of `tradeoff.csv`.
pub(crate) fn tradeoff_columns() -> Vec<Column> {
    vec![
        col(
            "c_passive_ns_per_m",
            "N·s/m",
            "damping coefficient of the passive point",
        ),
        col(
            "jt_comfort",
            "1",
            "J̃c of the passive point over the reference's",
        ),
        col(
            "jt_roadholding",
            "1",
            "J̃rh of the passive point over the reference's",
        ),
    ]
}

/// `tradeoff.csv`: the passive curve.
pub fn tradeoff_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&tradeoff_columns())?;
        for p in results.tradeoff.iter().flat_map(|t| &t.points) {
            c.num(Some(p.c))?;
            c.num(Some(p.jt_comfort))?;
            c.num(Some(p.jt_roadholding))?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// The columns of `frontier.csv`.
pub(crate) fn frontier_columns() -> Vec<Column> {
    vec![
        col(
            "weight_comfort",
            "1",
            "comfort weight w of the bound's cost, rising",
        ),
        col(
            "bound",
            "text",
            "name of a named bound (w = 1, 0.5, 0), else empty",
        ),
        col(
            "j_comfort",
            "1",
            "Jc of the bound on its road and window over the reference's",
        ),
        col(
            "j_roadholding",
            "1",
            "Jrh of the bound over the reference's",
        ),
        col("cost", "1", "w·Jc + (1 − w)·Jrh"),
        col("iterations", "count", "iterations of the optimisation"),
        col("evaluations", "count", "simulations the optimisation ran"),
        col(
            "converged",
            "bool",
            "false when the iteration limit stopped it",
        ),
        col(
            "at_bounds_fraction",
            "1",
            "share of the window's steps with c at c_min or c_max",
        ),
        col("test", "text", "the time test (road) of the bound"),
        col("window_start_s", "s", "start of the evaluated window"),
        col("window_end_s", "s", "end of the evaluated window"),
    ]
}

/// `frontier.csv`: the optimal bound of every weight on its test's road and window, weight
/// rising (the named bounds carry their name).
pub(crate) fn frontier_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&frontier_columns())?;
        let Some(plane) = &results.bound else {
            return Ok(());
        };
        for b in &plane.bound {
            c.num(Some(b.weight))?;
            c.text(crate::analysis::bound::name_of(b.weight).unwrap_or(""))?;
            c.num(Some(b.j_comfort))?;
            c.num(Some(b.j_roadholding))?;
            c.num(Some(b.cost))?;
            c.int(b.iterations as u64)?;
            c.int(b.evaluations as u64)?;
            c.text(bool_text(b.converged))?;
            c.num(Some(b.at_bounds))?;
            c.text(&plane.test)?;
            c.num(Some(plane.window_s.0))?;
            c.num(Some(plane.window_s.1))?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// The columns of `study.csv`.
pub(crate) fn study_columns() -> Vec<Column> {
    let mut v = vec![
        col("study", "text", "name of the study"),
        col("variant", "text", "the variant the study varies"),
        col(
            "point",
            "count",
            "index of the point in the study's order (the last axis fastest)",
        ),
    ];
    for a in ["1", "2"] {
        v.push(col(
            &format!("parameter_{a}"),
            "text",
            &format!("path of the parameter of axis {a} (empty: no such axis)"),
        ));
        v.push(col(
            &format!("unit_{a}"),
            "text",
            &format!("SI unit of value_{a} (empty: dimensionless)"),
        ));
        v.push(col(
            &format!("value_{a}"),
            if a == "1" { "unit_1" } else { "unit_2" },
            &format!("value of the parameter of axis {a}, in unit_{a}"),
        ));
    }
    v.extend([
        col("jt_comfort", "1", "J̃c of the point over the reference's"),
        col(
            "jt_roadholding",
            "1",
            "J̃rh of the point over the reference's",
        ),
        col(
            "j_comfort",
            "1",
            "Jc on the random road over the reference's (empty unless the study runs it)",
        ),
        col(
            "j_roadholding",
            "1",
            "Jrh on the random road over the reference's (empty unless the study runs it)",
        ),
        col("comfort_weight", "1", "weight w of the study's score"),
        col("score", "1", "w·J̃c + (1 − w)·J̃rh"),
        col("best", "bool", "true on each study's lowest score"),
    ]);
    v
}

/// `study.csv`: every point of every parameter study, in the study's order (the last axis
/// fastest), with its indexes against the reference, its score `w·J̃c + (1 − w)·J̃rh` and
/// the best point of each study marked.
pub(crate) fn study_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&study_columns())?;
        for st in &results.studies {
            for (i, p) in st.points.iter().enumerate() {
                c.text(&st.name)?;
                c.text(&st.variant)?;
                c.int(i as u64)?;
                for a in 0..2 {
                    match (st.parameters.get(a), p.values.get(a)) {
                        (Some(param), Some(v)) => {
                            c.text(&param.path())?;
                            c.text(param.field.spec().unit)?;
                            c.num(Some(*v))?;
                        }
                        _ => {
                            c.text("")?;
                            c.text("")?;
                            c.num(None)?;
                        }
                    }
                }
                c.num(p.indexes.jt_comfort)?;
                c.num(p.indexes.jt_roadholding)?;
                c.num(p.indexes.j_comfort)?;
                c.num(p.indexes.j_roadholding)?;
                c.num(Some(st.comfort_weight))?;
                c.num(st.score(i))?;
                c.text(bool_text(st.best == Some(i)))?;
                c.row_end()?;
            }
        }
        Ok(())
    })
}

/// The columns of `time_plane.csv`.
pub(crate) fn time_plane_columns() -> Vec<Column> {
    vec![
        col("kind", "text", "passive (the sweep), variant or bound"),
        col(
            "name",
            "text",
            "the variant's or named bound's name (empty for the sweep)",
        ),
        col(
            "c_passive_ns_per_m",
            "N·s/m",
            "damping coefficient of a passive point or variant",
        ),
        col("weight_comfort", "1", "comfort weight w of a bound"),
        col(
            "j_comfort",
            "1",
            "Jc on the bound's road and window over the reference's",
        ),
        col(
            "j_roadholding",
            "1",
            "Jrh on the bound's road and window over the reference's",
        ),
    ]
}

/// `time_plane.csv`: the passive sweep, every variant and the optimal bound of every weight
/// on the bound's road and window, as `(Jc, Jrh)` against the reference (the plane the bound
/// is drawn on).
pub(crate) fn time_plane_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&time_plane_columns())?;
        let Some(plane) = &results.bound else {
            return Ok(());
        };
        for p in &plane.passive {
            c.text("passive")?;
            c.text("")?;
            c.num(Some(p.c))?;
            c.num(None)?;
            c.num(Some(p.j_comfort))?;
            c.num(Some(p.j_roadholding))?;
            c.row_end()?;
        }
        for (v, p) in project.variants.iter().zip(&plane.variants) {
            c.text("variant")?;
            c.text(&v.name)?;
            c.num(p.map(|p| p.c).filter(|c| c.is_finite()))?;
            c.num(None)?;
            c.num(p.map(|p| p.j_comfort))?;
            c.num(p.map(|p| p.j_roadholding))?;
            c.row_end()?;
        }
        for b in &plane.bound {
            c.text("bound")?;
            c.text(crate::analysis::bound::name_of(b.weight).unwrap_or(""))?;
            c.num(None)?;
            c.num(Some(b.weight))?;
            c.num(Some(b.j_comfort))?;
            c.num(Some(b.j_roadholding))?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// The column of a signal in the CSV files, with its unit: `(name, unit)`.
pub(crate) fn signal_column(s: Signal) -> (&'static str, &'static str) {
    match s {
        Signal::Zr => ("zr_m", "m"),
        Signal::Z => ("z_m", "m"),
        Signal::Zdd => ("zdd_m_per_s2", "m/s²"),
        Signal::Zt => ("zt_m", "m"),
        Signal::Zdeft => ("zdeft_m", "m"),
        Signal::Zdef => ("zdef_m", "m"),
        Signal::Force => ("force_n", "N"),
        Signal::C => ("c_ns_per_m", "N·s/m"),
        Signal::Fn => ("fn_n", "N"),
    }
}

/// The columns of the time-series files (`bump.csv`, `noise.csv`, `iso_<i>.csv`).
pub(crate) fn time_columns() -> Vec<Column> {
    let mut v = vec![
        col("variant", "text", "name of the variant"),
        col("t_s", "s", "time since the start of the test"),
    ];
    for s in Signal::ALL {
        let (name, unit) = signal_column(s);
        v.push(col(name, unit, s.label()));
    }
    v
}

/// The header row of the time-series files.
pub fn time_csv_header() -> String {
    render(|c| c.columns(&time_columns())).unwrap_or_default()
}

/// Writes the rows of one variant's time series as its samples are produced (no header),
/// each row starting with the variant's name.
pub struct TimeRows<W: Write> {
    rows: NumberRows<W>,
}

impl<W: Write> TimeRows<W> {
    pub fn new(w: W, variant: &str) -> TimeRows<W> {
        TimeRows {
            rows: NumberRows::with_prefix(w, variant_cell(variant).into_bytes()),
        }
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> std::io::Result<()> {
        self.rows
            .row(std::iter::once(t).chain(values.iter().copied()))
    }

    pub fn into_inner(self) -> W {
        self.rows.into_inner()
    }
}

/// The first cell of a row of variant `name`'s time series with its comma, as the CSV
/// writer puts it in a row (quoted when the name needs it).
pub fn variant_cell(name: &str) -> String {
    let row = render(|c| {
        c.text(name)?;
        c.text("")?;
        c.row_end()
    })
    .unwrap_or_default();
    row.trim_end_matches('\n').to_string()
}

impl<W: Write> SampleSink for TimeRows<W> {
    fn push(&mut self, p: &Sample) -> Result<(), String> {
        self.row(p.t, &p.values()).map_err(|e| e.to_string())
    }
}

/// `bump.csv` or `noise.csv` from the series kept in memory (thinned for long records; the
/// command line writes the full-rate file as the samples are produced).
pub(crate) fn time_csv(
    project: &Project,
    results: &RunResults,
    pick: impl Fn(&crate::pipeline::VariantResults) -> Option<&TimeTest>,
) -> Result<String, String> {
    let mut out = time_csv_header().into_bytes();
    for (v, r) in project.variants.iter().zip(&results.variants) {
        if let Some(t) = pick(r) {
            let mut rows = TimeRows::new(&mut out, &v.name);
            for (k, &time) in t.series.t_s.iter().enumerate() {
                let values =
                    Signal::ALL.map(|s| t.series.get(s).get(k).copied().unwrap_or(f64::NAN));
                rows.row(time, &values).map_err(|e| e.to_string())?;
            }
            rows.into_inner();
        }
    }
    String::from_utf8(out).map_err(|e| e.to_string())
}

/// The columns of `summary.csv`.
pub(crate) fn summary_columns() -> Vec<Column> {
    let mut v = vec![col("variant", "text", "name of the variant")];
    for (test, what) in [("bump", "bump test"), ("noise", "random-road test")] {
        for s in SUMMARY_SIGNALS {
            let (name, unit) = signal_column(s);
            let window = "over the evaluated window";
            v.push(col(
                &format!("{test}_peak_{name}"),
                unit,
                &format!("{what}: largest |{}| {window}", s.label()),
            ));
            v.push(col(
                &format!("{test}_rms_{name}"),
                unit,
                &format!("{what}: RMS of {} {window}", s.label()),
            ));
        }
        for (f, unit, d) in [
            (
                "min_fn_n",
                "N",
                "smallest tire normal load over the whole run",
            ),
            (
                "lift_off_s",
                "s",
                "time with the tire off the road (Fn <= 0)",
            ),
            (
                "end_stop_s",
                "s",
                "time outside the free stroke (on an end-stop)",
            ),
            ("zdef_min_m", "m", "smallest suspension deflection"),
            ("zdef_max_m", "m", "largest suspension deflection"),
            (
                "lift_off_fraction",
                "1",
                "share of the run with the tire off the road",
            ),
            ("window_s", "s", "length of the evaluated window"),
            ("run_s", "s", "length of the run"),
        ] {
            v.push(col(&format!("{test}_{f}"), unit, &format!("{what}: {d}")));
        }
    }
    for (c, unit, d) in [
        (
            "comfort",
            "1",
            "largest |z/zr| between 1 and 5 Hz (Algorithm 1)",
        ),
        (
            "road_holding",
            "N",
            "smallest tire normal load in the time tests",
        ),
        (
            "stroke",
            "1",
            "largest fraction of the free stroke used in the time tests",
        ),
    ] {
        let u = if unit == "N" { "_n" } else { "" };
        let what = c.replace('_', "-");
        v.push(col(
            &format!("check_{c}_value{u}"),
            unit,
            &format!("{what} check: {d} (empty: not applicable)"),
        ));
        v.push(col(
            &format!("check_{c}_limit{u}"),
            unit,
            &format!("{what} check: its limit"),
        ));
        v.push(col(
            &format!("check_{c}_pass"),
            "text",
            &format!("{what} check: true, false or n/a"),
        ));
    }
    for (test, what) in [("bump", "bump test"), ("noise", "random-road test")] {
        v.push(col(
            &format!("{test}_tire_load_rms_ratio"),
            "1",
            &format!("{what}: RMS of the dynamic tire load over the static load"),
        ));
        v.push(col(
            &format!("{test}_low_load_fraction"),
            "1",
            &format!(
                "{what}: share of the window with the tire load at or below the low-load threshold"
            ),
        ));
    }
    v
}

/// `summary.csv`: one row per variant with the summary figures of both time tests and the
/// three checks.
pub fn summary_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&summary_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            c.text(&v.name)?;
            for test in [r.bump.as_deref(), r.noise.as_deref().map(|n| &n.test)] {
                let s = test.map(|t| &t.summary);
                for i in 0..SUMMARY_SIGNALS.len() {
                    c.num(s.map(|s| s.peak[i]))?;
                    c.num(s.map(|s| s.rms[i]))?;
                }
                for x in [
                    s.map(|s| s.min_fn_n),
                    s.map(|s| s.lift_off_s),
                    s.map(|s| s.end_stop_s),
                    s.map(|s| s.zdef_min_m),
                    s.map(|s| s.zdef_max_m),
                    s.map(|s| s.lift_off_fraction()),
                    s.map(|s| s.window_s),
                    s.map(|s| s.run_s),
                ] {
                    c.num(x)?;
                }
            }
            for name in ["comfort", "road-holding", "stroke"] {
                match r.checks.iter().find(|k| k.name == name) {
                    Some(k) if k.applicable => {
                        c.num(Some(k.value))?;
                        c.num(Some(k.limit))?;
                        c.text(bool_text(k.pass))?;
                    }
                    Some(k) => {
                        c.text("")?;
                        c.num(Some(k.limit))?;
                        c.text("n/a")?;
                    }
                    None => {
                        for _ in 0..3 {
                            c.text("")?;
                        }
                    }
                }
            }
            for test in [r.bump.as_deref(), r.noise.as_deref().map(|n| &n.test)] {
                let s = test.map(|t| &t.summary);
                c.num(s.map(|s| s.tire_load_rms_ratio))?;
                c.num(s.map(|s| s.low_load_fraction()))?;
            }
            c.row_end()?;
        }
        Ok(())
    })
}

/// The time tests of a variant's results with their names in the CSV files: `bump`,
/// `noise`, then `iso:<name>` per ISO 8608 test, with the road they ran on, the outcome
/// when the test is broad-band and its `(Jc, Jrh)`.
#[allow(clippy::type_complexity)]
fn time_tests<'a>(
    project: &'a Project,
    r: &'a crate::pipeline::VariantResults,
) -> Vec<(
    String,
    String,
    &'a TimeTest,
    Option<&'a NoiseOutcome>,
    (Option<f64>, Option<f64>),
)> {
    let bump = r
        .bump
        .as_deref()
        .map(|b| ("bump".into(), "bump".into(), b, None, (None, None)));
    let roads = RoadTest::all(project).filter_map(|t| {
        let (o, _) = t.outcome(r)?;
        Some((
            t.csv_name(project),
            t.road_label(project),
            &o.test,
            Some(o),
            t.time_indexes(r),
        ))
    });
    bump.into_iter().chain(roads).collect()
}

/// The columns of `comfort.csv`.
pub(crate) fn comfort_columns() -> Vec<Column> {
    let a = "m/s²";
    vec![
        col("variant", "text", "name of the variant"),
        col("test", "text", "the time test: bump, noise or iso:<name>"),
        col("road", "text", "the road the test ran on"),
        col(
            "weighting",
            "text",
            "ISO 2631-1 frequency weighting of the chassis acceleration",
        ),
        col("window_s", "s", "length of the evaluated window"),
        col(
            "a_w_m_per_s2",
            a,
            "RMS of the weighted chassis acceleration (the seat's stand-in)",
        ),
        col("crest_factor", "1", "max|a_w(t)| over a_w"),
        col(
            "mtvv_m_per_s2",
            a,
            "maximum transient vibration value (running RMS, 1 s)",
        ),
        col(
            "vdv_m_per_s1_75",
            "m/s^1.75",
            "vibration dose value (∫a_w⁴ dt)^¼",
        ),
        col(
            "comfort_reactions",
            "text",
            "every ISO 2631-1 annex C label that applies to a_w, ;-separated",
        ),
        col(
            "rms_zdd_m_per_s2",
            a,
            "RMS of the unweighted chassis acceleration z̈",
        ),
        col(
            "tire_load_rms_ratio",
            "1",
            "RMS of the dynamic tire load over the static load",
        ),
        col(
            "low_load_fraction",
            "1",
            "share of the window with the tire load at or below low_load_threshold × static",
        ),
        col(
            "low_load_threshold",
            "1",
            "the low-load threshold, a fraction of the static load",
        ),
        col(
            "j_comfort",
            "1",
            "Jc on the same road over the reference's (empty for the bump)",
        ),
        col(
            "j_roadholding",
            "1",
            "Jrh on the same road over the reference's (empty for the bump)",
        ),
    ]
}

/// `comfort.csv`: ISO 2631-1 figures of the weighted chassis acceleration (the chassis
/// stands in for the seat), tire-load figures and the time indexes, one row per variant
/// and time test.
pub(crate) fn comfort_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let s = &project.settings;
    let weighting = s.ride.weighting.id();
    render(|c| {
        c.columns(&comfort_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            for (test, road, t, _, (jc, jrh)) in time_tests(project, r) {
                let sm = &t.summary;
                c.text(&v.name)?;
                c.text(&test)?;
                c.text(&road)?;
                c.text(weighting)?;
                c.num(Some(sm.window_s))?;
                for x in [
                    sm.comfort.a_w,
                    sm.comfort.crest,
                    sm.comfort.mtvv,
                    sm.comfort.vdv,
                ] {
                    c.num(Some(x))?;
                }
                c.text(&crate::analysis::weighting::reactions(sm.comfort.a_w).join("; "))?;
                c.num(sm.rms_of(Signal::Zdd))?;
                c.num(Some(sm.tire_load_rms_ratio))?;
                c.num(Some(sm.low_load_fraction()))?;
                c.num(Some(s.ride.low_load_fraction))?;
                c.num(jc)?;
                c.num(jrh)?;
                c.row_end()?;
            }
        }
        Ok(())
    })
}

/// The PSD columns of the responses, in [`PSD_SIGNALS`] order: `(name, unit)`.
const PSD_COLUMNS: [(&str, &str); 4] = [
    ("zdd_m2_per_s4_per_hz", "(m/s²)²/Hz"),
    ("wzdd_m2_per_s4_per_hz", "(m/s²)²/Hz"),
    ("zdeft_m2_per_hz", "m²/Hz"),
    ("zdef_m2_per_hz", "m²/Hz"),
];

/// The columns of `psd.csv`.
pub(crate) fn psd_columns() -> Vec<Column> {
    let mut v = vec![
        col("variant", "text", "name of the variant"),
        col("test", "text", "the broad-band test: noise or iso:<name>"),
        col("f_hz", "Hz", "frequency of the Welch bin"),
    ];
    for ((name, unit), (_, label, _)) in PSD_COLUMNS.into_iter().zip(PSD_SIGNALS) {
        v.push(col(name, unit, &format!("one-sided PSD of the {label}")));
    }
    v.push(col(
        "zr_m2_per_hz",
        "m²/Hz",
        "one-sided PSD of the road height zr",
    ));
    v
}

/// `psd.csv`: one-sided Welch PSDs of the responses of every broad-band test (`noise`,
/// `iso:<name>`): z̈ and W·z̈ in (m/s²)²/Hz, zdeft, zdef and the road zr in m²/Hz.
pub(crate) fn psd_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&psd_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            for (test, _, _, o, _) in time_tests(project, r) {
                let Some(o) = o else {
                    continue;
                };
                let p = &o.psd;
                for (k, f) in p.f_hz.iter().enumerate() {
                    c.text(&v.name)?;
                    c.text(&test)?;
                    c.num(Some(*f))?;
                    for g in &p.psd {
                        c.num(g.get(k).copied())?;
                    }
                    c.num(p.road.get(k).copied())?;
                    c.row_end()?;
                }
            }
        }
        Ok(())
    })
}

/// The columns of `roads.csv`.
pub(crate) fn roads_columns() -> Vec<Column> {
    vec![
        col("test", "text", "the ISO test (its name)"),
        col(
            "road",
            "text",
            "its road: an ISO 8608 class or a measured profile, and the speed",
        ),
        col(
            "source",
            "text",
            "generated (ISO 8608) or the profile's file as the project names it",
        ),
        col(
            "read_as",
            "text",
            "what was read of a profile: the CSV track or the OpenCRG long section",
        ),
        col(
            "content_fnv1a",
            "text",
            "FNV-1a hash (16 hex digits) of the profile file's bytes",
        ),
        col("profile_length_m", "m", "length of the profile in the file"),
        col(
            "filled",
            "count",
            "missing values of the profile filled by interpolation",
        ),
        col("speed_m_per_s", "m/s", "speed the road is driven at"),
        col("driven_m", "m", "distance driven: speed × duration"),
        col(
            "rms_m",
            "m",
            "RMS height of the road over the spectra's band (0 to f_max)",
        ),
        col(
            "gd_n0_m3",
            "m³",
            "fitted displacement PSD Gd(n0) at n0 = 0.1 cycles/m",
        ),
        col(
            "waviness",
            "1",
            "fitted waviness w of Gd(n) = Gd(n0)·(n/n0)^(−w)",
        ),
        col(
            "iso_class",
            "text",
            "the ISO 8608 class Gd(n0) falls in (A–H)",
        ),
        col(
            "fit_n_from_cycles_per_m",
            "cycles/m",
            "lowest spatial frequency of the fit",
        ),
        col(
            "fit_n_to_cycles_per_m",
            "cycles/m",
            "highest spatial frequency of the fit",
        ),
    ]
}

/// The ISO 8608 class fitted to ISO test `j`'s road: from the road's spectrum of the first
/// variant that has the test (every variant drives the same road), over the standard's band
/// of 0.011–2.83 cycles/m as far as the spectra reach.
pub fn road_class_fit(
    project: &Project,
    results: &RunResults,
    j: usize,
) -> Option<(crate::profile::ClassFit, f64)> {
    let t = project.settings.iso_tests.get(j)?;
    let o = results
        .variants
        .iter()
        .find_map(|r| RoadTest::Iso(j).outcome(r))?
        .0;
    let p = &o.psd;
    let rms = (p.road.iter().sum::<f64>() * p.df()).sqrt();
    let fit = crate::profile::fit_class(&p.f_hz, &p.road, t.road.speed_m_s, 0.011, 2.83)?;
    Some((fit, rms))
}

/// `roads.csv`: every ISO test's road, its source and the ISO 8608 class fitted to its
/// spectrum.
pub(crate) fn roads_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let s = &project.settings;
    render(|c| {
        c.columns(&roads_columns())?;
        for (j, t) in s.iso_tests.iter().enumerate() {
            c.text(&t.name)?;
            c.text(&t.road_label())?;
            let profile = t
                .profile
                .as_ref()
                .and_then(|p| crate::profile::load(p, &s.base_dir).ok());
            match (&t.profile, &profile) {
                (Some(spec), Some(p)) => {
                    c.text(&spec.file)?;
                    c.text(&p.what)?;
                    c.text(&format!("{:016x}", p.hash))?;
                    c.num(Some(p.length_m()))?;
                    c.int(p.filled as u64)?;
                }
                (Some(spec), None) => {
                    c.text(&spec.file)?;
                    for _ in 0..4 {
                        c.text("")?;
                    }
                }
                (None, _) => {
                    c.text("generated")?;
                    for _ in 0..4 {
                        c.text("")?;
                    }
                }
            }
            c.num(Some(t.road.speed_m_s))?;
            c.num(Some(t.road.speed_m_s * t.duration_s))?;
            match road_class_fit(project, results, j) {
                Some((fit, rms)) => {
                    c.num(Some(rms))?;
                    c.num(Some(fit.gd_n0_m3))?;
                    c.num(Some(fit.waviness))?;
                    c.text(&fit.class.to_string())?;
                    c.num(Some(fit.n_from))?;
                    c.num(Some(fit.n_to))?;
                }
                None => {
                    for _ in 0..6 {
                        c.text("")?;
                    }
                }
            }
            c.row_end()?;
        }
        Ok(())
    })
}

/// The columns of `modes.csv`.
pub(crate) fn modes_columns() -> Vec<Column> {
    vec![
        col("variant", "text", "name of the variant"),
        col(
            "at",
            "text",
            "the coefficient of the linear model: c (passive), c_min or c_max",
        ),
        col("c_ns_per_m", "N·s/m", "its damping coefficient"),
        col(
            "body_f_n_hz",
            "Hz",
            "undamped natural frequency of the body mode",
        ),
        col("body_zeta", "1", "damping ratio of the body mode"),
        col(
            "wheel_hop_f_n_hz",
            "Hz",
            "undamped natural frequency of the wheel-hop mode",
        ),
        col("wheel_hop_zeta", "1", "damping ratio of the wheel-hop mode"),
    ]
}

/// `modes.csv`: the linear model's body and wheel-hop modes of every variant, at its
/// coefficient `c` or at `c_min` and `c_max`.
pub(crate) fn modes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&modes_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            for (at, m) in r.linear.iter().flat_map(|l| &l.modes) {
                c.text(&v.name)?;
                c.text(at)?;
                for x in [
                    m.c,
                    m.body.f_n_hz,
                    m.body.zeta,
                    m.wheel_hop.f_n_hz,
                    m.wheel_hop.zeta,
                ] {
                    c.num(Some(x))?;
                }
                c.row_end()?;
            }
        }
        Ok(())
    })
}

/// The columns of `half_modes.csv`.
pub(crate) fn half_modes_columns() -> Vec<Column> {
    vec![
        col("variant", "text", "name of the variant (on a half car)"),
        col(
            "at",
            "text",
            "where the dampers are: c (passive) or c_min, c_max (semi-active, both axles)",
        ),
        col(
            "mode",
            "text",
            "heave, pitch (body modes: node outside or within the wheelbase), front_hop, rear_hop",
        ),
        col("f_n_hz", "Hz", "undamped natural frequency |λ|/2π"),
        col("zeta", "1", "damping ratio −Re λ/|λ|"),
        col(
            "node_x_m",
            "m",
            "where the body does not move, ahead of the centre of gravity (body modes; empty for a wheel hop or a pure heave)",
        ),
    ]
}

/// `half_modes.csv`: the four modes of every half-car variant's linear model, at its
/// dampers' `c` or at `c_min` and `c_max`.
pub(crate) fn half_modes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    use crate::halfcar::{FRONT, HalfModeKind};
    render(|c| {
        c.columns(&half_modes_columns())?;
        for (v, r) in project.variants.iter().zip(&results.variants) {
            for (at, ms) in r.linear.iter().flat_map(|l| &l.half_modes) {
                for m in ms {
                    c.text(&v.name)?;
                    c.text(at)?;
                    c.text(match m.kind {
                        HalfModeKind::Heave => "heave",
                        HalfModeKind::Pitch => "pitch",
                        HalfModeKind::WheelHop(FRONT) => "front_hop",
                        HalfModeKind::WheelHop(_) => "rear_hop",
                    })?;
                    c.num(Some(m.f_n_hz))?;
                    c.num(Some(m.zeta))?;
                    c.num(m.node_x_m)?;
                    c.row_end()?;
                }
            }
        }
        Ok(())
    })
}

/// The columns of the loops' CSV (`loops.csv`).
pub(crate) fn loops_columns() -> Vec<Column> {
    vec![
        col("variant", "text", "name of the variant whose damper it is"),
        col(
            "curve",
            "text",
            "the curve: the voltage of an MR damper, or the coefficient",
        ),
        col(
            "voltage_v",
            "V",
            "command voltage of the curve (empty for a linear damper)",
        ),
        col("f_hz", "Hz", "frequency of the imposed sine motion"),
        col("amplitude_m", "m", "amplitude of the imposed sine motion"),
        col(
            "peak_force_n",
            "N",
            "largest |force| over the reported cycle",
        ),
        col(
            "energy_j",
            "J",
            "energy the damper dissipates over the cycle (the loop's area)",
        ),
        col("x_m", "m", "imposed displacement"),
        col("x_dot_m_per_s", "m/s", "imposed velocity"),
        col("force_n", "N", "damper force"),
    ]
}

/// Every variant's damper loops as CSV: `variant,curve,voltage_v,f_hz,amplitude_m,
/// peak_force_n,energy_j,x_m,x_dot_m_per_s,force_n`, one row per sample of each curve's
/// reported cycle (`voltage_v` empty for a linear damper), variants in project order.
pub fn loops_csv(p: &Project, r: &RunResults) -> Result<String, String> {
    render(|c| {
        c.columns(&loops_columns())?;
        for (v, res) in p.variants.iter().zip(&r.variants) {
            if let Some(loops) = &res.loops {
                loop_rows(c, &v.name, loops)?;
            }
        }
        Ok(())
    })
}

fn loop_rows(
    c: &mut Csv<&mut Vec<u8>>,
    variant: &str,
    loops: &crate::mr::DamperLoops,
) -> csv::Result<()> {
    for curve in &loops.curves {
        let lp = &curve.lp;
        for i in 0..lp.x.len() {
            c.text(variant)?;
            c.text(&curve.label)?;
            c.num(lp.v.is_finite().then_some(lp.v))?;
            c.num(Some(loops.f_hz))?;
            c.num(Some(loops.amplitude_m))?;
            c.num(Some(lp.peak_force))?;
            c.num(Some(lp.energy_j))?;
            c.num(Some(lp.x[i]))?;
            c.num(Some(lp.x_dot[i]))?;
            c.num(Some(lp.force[i]))?;
            c.row_end()?;
        }
    }
    Ok(())
}
