//! CSV and JSON renderings of results (SI units, a header row, one row per sample).
//!
//! Numbers are written with Rust's shortest round-trip formatting, so the same results
//! always give the same bytes.

use std::fmt::Write;

use rayon::prelude::*;

use crate::analysis::{FR_OUTPUTS, Signal, TimeTest, timetest::SUMMARY_SIGNALS};
use crate::control::Law;
use crate::project::{Damper, Project};
use crate::runner::RunResults;
use crate::sim::{DamperModel, Model};

/// A float cell; empty for `None` and for non-finite values.
fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}

/// A text cell, quoted when it holds a separator or a quote.
pub fn text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `variants.csv`: the configuration of every variant.
pub fn variants_csv(project: &Project, models: &[Model]) -> String {
    let mut out = String::from(
        "variant,controller,m_body_kg,m_wheel_kg,k_spring_n_per_m,k_tire_n_per_m,c_min,c_max,c_passive,\
         vehicle,reference,alpha,c_sky,beta,f_cross_hz,actuator_hz,controller_rate_hz,\
         stroke_min_m,stroke_max_m,end_stop_n_per_m,tire_lift_off\n",
    );
    for (v, m) in project.variants.iter().zip(models) {
        let veh = project.vehicle(&v.vehicle);
        let f = |g: fn(&crate::project::Vehicle) -> f64| num(veh.map(g));
        let (c_min, c_max, c_passive) = match v.damper {
            Damper::Passive { c } => (None, None, Some(c)),
            Damper::SemiActive { c_min, c_max, .. } => (Some(c_min), Some(c_max), None),
        };
        let (mut alpha, mut c_sky, mut beta, mut f_cross) = (None, None, None, None);
        let (mut act, mut rate) = (None, None);
        if let DamperModel::SemiActive { law, .. } = &m.damper {
            match *law {
                Law::SkyhookLa { alpha: a, c_sky: c } => {
                    alpha = Some(a);
                    c_sky = Some(c);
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
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            text(&v.name),
            v.damper.controller_id(),
            f(|x| x.m_body_kg),
            f(|x| x.m_wheel_kg),
            f(|x| x.k_spring_n_per_m),
            f(|x| x.k_tire_n_per_m),
            num(c_min),
            num(c_max),
            num(c_passive),
            text(&v.vehicle),
            v.name == project.settings.reference,
            num(alpha),
            num(c_sky),
            num(beta),
            num(f_cross),
            num(act),
            num(rate),
            f(|x| x.stroke_min_m),
            f(|x| x.stroke_max_m),
            num(veh.and_then(|x| x.end_stop_n_per_m)),
            veh.map(|x| x.tire_lift_off).unwrap_or(false),
        );
    }
    out
}

/// `fr_alg1.csv`: variance gains, then first-harmonic gains (ratios, not dB).
pub fn fr_alg1_csv(project: &Project, results: &RunResults) -> String {
    let mut out = String::from("variant,f_hz,z,zdd,zdeft,zdef,z_h1,zdd_h1,zdeft_h1,zdef_h1\n");
    for (v, r) in project.variants.iter().zip(&results.variants) {
        for p in r.alg1.iter().flatten() {
            let _ = write!(out, "{},{}", text(&v.name), p.f_hz);
            for g in p.variance_gain.iter().chain(&p.first_harmonic) {
                let _ = write!(out, ",{}", num(Some(*g)));
            }
            out.push('\n');
        }
    }
    out
}

/// `fr_alg2.csv`: Welch variance gains.
pub fn fr_alg2_csv(project: &Project, results: &RunResults) -> String {
    let mut out = String::from("variant,f_hz,z,zdd,zdeft,zdef\n");
    for (v, r) in project.variants.iter().zip(&results.variants) {
        if let Some(n) = &r.noise {
            for (k, f) in n.alg2.f_hz.iter().enumerate() {
                let _ = write!(out, "{},{}", text(&v.name), f);
                for o in 0..FR_OUTPUTS.len() {
                    let _ = write!(out, ",{}", num(n.alg2.gain[o].get(k).copied()));
                }
                out.push('\n');
            }
        }
    }
    out
}

/// `indexes.csv`: normalised indexes and the conventions they depend on.
pub fn indexes_csv(project: &Project, results: &RunResults) -> String {
    let s = &project.settings;
    let mut out = String::from(
        "variant,jt_comfort,jt_roadholding,j_comfort,j_roadholding,reference,estimator,integrand\n",
    );
    for (v, r) in project.variants.iter().zip(&results.variants) {
        let i = &r.indexes;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{:?},{:?}",
            text(&v.name),
            num(i.jt_comfort),
            num(i.jt_roadholding),
            num(i.j_comfort),
            num(i.j_roadholding),
            text(&s.reference),
            s.estimator,
            s.integrand
        );
    }
    out
}

/// `tradeoff.csv`: the passive curve.
pub fn tradeoff_csv(results: &RunResults) -> String {
    let mut out = String::from("c_passive,jt_comfort,jt_roadholding\n");
    for p in results.tradeoff.iter().flat_map(|t| &t.points) {
        let _ = writeln!(
            out,
            "{},{},{}",
            p.c,
            num(Some(p.jt_comfort)),
            num(Some(p.jt_roadholding))
        );
    }
    out
}

/// Header of the time-series files.
pub fn time_header() -> String {
    let mut h = String::from("variant,t_s");
    for s in Signal::ALL {
        h.push(',');
        h.push_str(s.csv_name());
    }
    h.push('\n');
    h
}

/// Rows of one variant's time series.
pub fn time_rows(out: &mut String, variant: &str, test: &TimeTest) {
    let name = text(variant);
    for (k, t) in test.series.t_s.iter().enumerate() {
        let _ = write!(out, "{name},{t}");
        for s in Signal::ALL {
            let _ = write!(out, ",{}", num(test.series.get(s).get(k).copied()));
        }
        out.push('\n');
    }
}

/// `bump.csv` or `noise.csv`.
pub fn time_csv(
    project: &Project,
    results: &RunResults,
    pick: impl Fn(&crate::runner::VariantResults) -> Option<&TimeTest> + Sync,
) -> String {
    // Rows of each variant are formatted in parallel (the random-road file is large), then
    // joined in project order.
    let parts: Vec<String> = project
        .variants
        .par_iter()
        .zip(results.variants.par_iter())
        .map(|(v, r)| {
            let mut part = String::new();
            if let Some(t) = pick(r) {
                time_rows(&mut part, &v.name, t);
            }
            part
        })
        .collect();
    let mut out = time_header();
    out.reserve(parts.iter().map(String::len).sum());
    for p in parts {
        out.push_str(&p);
    }
    out
}

/// `summary.csv`: one row per variant with the summary figures of both time tests and the
/// three checks.
pub fn summary_csv(project: &Project, results: &RunResults) -> String {
    let mut out = String::from("variant");
    for test in ["bump", "noise"] {
        for s in SUMMARY_SIGNALS {
            let _ = write!(out, ",{test}_peak_{0},{test}_rms_{0}", s.csv_name());
        }
        for f in [
            "min_fn_n",
            "lift_off_s",
            "end_stop_s",
            "zdef_min_m",
            "zdef_max_m",
            "lift_off_fraction",
            "window_s",
            "run_s",
        ] {
            let _ = write!(out, ",{test}_{f}");
        }
    }
    for c in ["comfort", "road_holding", "stroke"] {
        let _ = write!(out, ",check_{c}_value,check_{c}_limit,check_{c}_pass");
    }
    out.push('\n');
    for (v, r) in project.variants.iter().zip(&results.variants) {
        out.push_str(&text(&v.name));
        for test in [r.bump.as_deref(), r.noise.as_deref().map(|n| &n.test)] {
            let s = test.map(|t| &t.summary);
            for i in 0..SUMMARY_SIGNALS.len() {
                let _ = write!(
                    out,
                    ",{},{}",
                    num(s.map(|s| s.peak[i])),
                    num(s.map(|s| s.rms[i]))
                );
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
                let _ = write!(out, ",{}", num(x));
            }
        }
        for name in ["comfort", "road-holding", "stroke"] {
            match r.checks.iter().find(|c| c.name == name) {
                Some(c) if c.applicable => {
                    let _ = write!(out, ",{},{},{}", num(Some(c.value)), c.limit, c.pass);
                }
                Some(c) => {
                    let _ = write!(out, ",,{},n/a", c.limit);
                }
                None => out.push_str(",,,"),
            }
        }
        out.push('\n');
    }
    out
}
