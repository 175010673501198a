//! CSV and JSON renderings of results (SI units, a header row, one row per sample).
//!
//! CSV is written by the `csv` crate (fields quoted when they hold a separator, a quote or
//! a line break); numbers by `ryu`, the shortest representation that reads back to the same
//! value, with an exponent for very small or large magnitudes (`1e-300`, not 300 digits). The
//! same results always give the same bytes.

use std::io::Write;

use crate::analysis::{
    FR_OUTPUTS, NoiseOutcome, PSD_SIGNALS, SampleSink, Signal, TimeTest, timetest::SUMMARY_SIGNALS,
};
use crate::control::Law;
use crate::pipeline::RoadTest;
use crate::project::{Damper, Project};
use crate::runner::RunResults;
use crate::sim::{DamperModel, Model, Sample};

/// A CSV writer with number formatting: cells are added one by one, `end` closes a row.
pub struct Csv<W: Write> {
    w: csv::Writer<W>,
    num: ryu::Buffer,
}

impl<W: Write> Csv<W> {
    pub fn new(w: W) -> Csv<W> {
        Csv::with_quoting(w, csv::QuoteStyle::Necessary)
    }

    /// Rows of numbers only: no field can need quotes, so none is looked for.
    pub fn numbers_only(w: W) -> Csv<W> {
        Csv::with_quoting(w, csv::QuoteStyle::Never)
    }

    fn with_quoting(w: W, quote: csv::QuoteStyle) -> Csv<W> {
        Csv {
            w: csv::WriterBuilder::new()
                .flexible(true)
                .has_headers(false)
                .quote_style(quote)
                .from_writer(w),
            num: ryu::Buffer::new(),
        }
    }

    pub fn text(&mut self, s: &str) -> csv::Result<()> {
        self.w.write_field(s)
    }

    /// A number; empty for `None` (not computed). A non-finite value is an error: every
    /// number written is a number.
    pub fn num(&mut self, v: Option<f64>) -> csv::Result<()> {
        match v {
            Some(x) if x.is_finite() => {
                let text = self.num.format_finite(x);
                self.w.write_field(text)
            }
            Some(x) => Err(csv::Error::from(std::io::Error::other(format!(
                "a non-finite value ({x}) cannot be written"
            )))),
            None => self.w.write_field(""),
        }
    }

    pub fn row_end(&mut self) -> csv::Result<()> {
        self.w.write_record(None::<&[u8]>)
    }

    /// A whole row of text cells.
    pub fn header(&mut self, cells: &[&str]) -> csv::Result<()> {
        self.w.write_record(cells)
    }

    /// Flush and give the underlying writer back.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.w.into_inner().map_err(|e| e.into_error())
    }
}

/// Render a table into a string; an error (a non-finite number) is the message.
fn render(f: impl FnOnce(&mut Csv<&mut Vec<u8>>) -> csv::Result<()>) -> Result<String, String> {
    let mut bytes = Vec::new();
    {
        let mut c = Csv::new(&mut bytes);
        f(&mut c).map_err(|e| e.to_string())?;
        c.into_inner().map_err(|e| e.to_string())?;
    }
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// A text cell as the CSV files write it (quoted when it holds a separator, a quote or a
/// line break).
pub fn text(s: &str) -> String {
    let mut r = render(|c| {
        c.text(s)?;
        c.row_end()
    })
    .unwrap_or_default();
    r.pop();
    r
}

/// `variants.csv`: the configuration of every variant.
pub fn variants_csv(project: &Project, models: &[Model]) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "variant",
            "controller",
            "m_body_kg",
            "m_wheel_kg",
            "k_spring_n_per_m",
            "k_tire_n_per_m",
            "c_min",
            "c_max",
            "c_passive",
            "vehicle",
            "reference",
            "alpha",
            "c_sky",
            "beta",
            "f_cross_hz",
            "actuator_hz",
            "controller_rate_hz",
            "stroke_min_m",
            "stroke_max_m",
            "end_stop_n_per_m",
            "tire_lift_off",
            "lq_q_a",
            "lq_q_d",
            "lq_q_t",
            "lq_r",
            "lq_k1_n_per_m",
            "lq_k2_ns_per_m",
            "lq_k3_n_per_m",
            "lq_k4_ns_per_m",
            "mr_model",
            "mr_v_max_v",
        ])?;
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

/// `fr_alg1.csv`: variance gains, then first-harmonic gains (ratios, not dB), then the
/// phase of the first-harmonic estimate (degrees in (−180, 180]).
pub fn fr_alg1_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "variant",
            "f_hz",
            "z",
            "zdd",
            "zdeft",
            "zdef",
            "z_h1",
            "zdd_h1",
            "zdeft_h1",
            "zdef_h1",
            "z_phase_deg",
            "zdd_phase_deg",
            "zdeft_phase_deg",
            "zdef_phase_deg",
        ])?;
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

/// `fr_alg2.csv`: Welch variance gains.
pub fn fr_alg2_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&["variant", "f_hz", "z", "zdd", "zdeft", "zdef"])?;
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

/// `indexes.csv`: normalised indexes and the conventions they depend on.
pub fn indexes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let s = &project.settings;
    render(|c| {
        c.header(&[
            "variant",
            "jt_comfort",
            "jt_roadholding",
            "j_comfort",
            "j_roadholding",
            "reference",
            "estimator",
            "integrand",
            "comfort_integrand",
        ])?;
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

/// `tradeoff.csv`: the passive curve.
pub fn tradeoff_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&["c_passive", "jt_comfort", "jt_roadholding"])?;
        for p in results.tradeoff.iter().flat_map(|t| &t.points) {
            c.num(Some(p.c))?;
            c.num(Some(p.jt_comfort))?;
            c.num(Some(p.jt_roadholding))?;
            c.row_end()?;
        }
        Ok(())
    })
}

/// `frontier.csv`: the optimal bound of every weight on its test's road and window, weight
/// rising (the named bounds carry their name).
pub fn frontier_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "weight_comfort",
            "bound",
            "j_comfort",
            "j_roadholding",
            "cost",
            "iterations",
            "evaluations",
            "converged",
            "at_bounds_fraction",
            "test",
            "window_start_s",
            "window_end_s",
        ])?;
        let Some(plane) = &results.bound else {
            return Ok(());
        };
        for b in &plane.bound {
            c.num(Some(b.weight))?;
            c.text(crate::analysis::bound::name_of(b.weight).unwrap_or(""))?;
            c.num(Some(b.j_comfort))?;
            c.num(Some(b.j_roadholding))?;
            c.num(Some(b.cost))?;
            c.num(Some(b.iterations as f64))?;
            c.num(Some(b.evaluations as f64))?;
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

/// `study.csv`: every point of every parameter study, in the study's order (the last axis
/// fastest), with its indexes against the reference, its score `w·J̃c + (1 − w)·J̃rh` and
/// the best point of each study marked.
pub fn study_csv(results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "study",
            "variant",
            "point",
            "parameter_1",
            "unit_1",
            "value_1",
            "parameter_2",
            "unit_2",
            "value_2",
            "jt_comfort",
            "jt_roadholding",
            "j_comfort",
            "j_roadholding",
            "comfort_weight",
            "score",
            "best",
        ])?;
        for st in &results.studies {
            for (i, p) in st.points.iter().enumerate() {
                c.text(&st.name)?;
                c.text(&st.variant)?;
                c.text(&i.to_string())?;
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

/// `time_plane.csv`: the passive sweep, every variant and the optimal bound of every weight
/// on the bound's road and window, as `(Jc, Jrh)` against the reference (the plane the bound
/// is drawn on).
pub fn time_plane_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "kind",
            "name",
            "c_passive",
            "weight_comfort",
            "j_comfort",
            "j_roadholding",
        ])?;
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

/// Header of the time-series files.
pub fn time_header() -> Vec<&'static str> {
    let mut h = vec!["variant", "t_s"];
    h.extend(Signal::ALL.map(Signal::csv_name));
    h
}

/// The header row of the time-series files.
pub fn time_csv_header() -> String {
    render(|c| c.header(&time_header())).unwrap_or_default()
}

/// Writes the rows of one variant's time series as its samples are produced (no header);
/// without a variant name, the rows start at `t_s`.
pub struct TimeRows<W: Write> {
    csv: Csv<W>,
    variant: Option<String>,
}

impl<W: Write> TimeRows<W> {
    pub fn new(w: W, variant: Option<&str>) -> TimeRows<W> {
        TimeRows {
            csv: match variant {
                Some(_) => Csv::new(w),
                None => Csv::numbers_only(w),
            },
            variant: variant.map(str::to_string),
        }
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> csv::Result<()> {
        if let Some(v) = &self.variant {
            self.csv.text(v)?;
        }
        self.csv.num(Some(t))?;
        for v in values {
            self.csv.num(Some(*v))?;
        }
        self.csv.row_end()
    }

    pub fn into_inner(self) -> std::io::Result<W> {
        self.csv.into_inner()
    }
}

impl<W: Write> SampleSink for TimeRows<W> {
    fn push(&mut self, p: &Sample) -> Result<(), String> {
        self.row(p.t, &p.values()).map_err(|e| e.to_string())
    }
}

/// `bump.csv` or `noise.csv` from the series kept in memory (thinned for long records; the
/// command line writes the full-rate file as the samples are produced).
pub fn time_csv(
    project: &Project,
    results: &RunResults,
    pick: impl Fn(&crate::runner::VariantResults) -> Option<&TimeTest>,
) -> Result<String, String> {
    let mut out = time_csv_header().into_bytes();
    for (v, r) in project.variants.iter().zip(&results.variants) {
        if let Some(t) = pick(r) {
            let mut rows = TimeRows::new(&mut out, Some(&v.name));
            for (k, &time) in t.series.t_s.iter().enumerate() {
                let values =
                    Signal::ALL.map(|s| t.series.get(s).get(k).copied().unwrap_or(f64::NAN));
                rows.row(time, &values).map_err(|e| e.to_string())?;
            }
            rows.into_inner().map_err(|e| e.to_string())?;
        }
    }
    String::from_utf8(out).map_err(|e| e.to_string())
}

/// `summary.csv`: one row per variant with the summary figures of both time tests and the
/// three checks.
pub fn summary_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let mut header = vec!["variant".to_string()];
    for test in ["bump", "noise"] {
        for s in SUMMARY_SIGNALS {
            header.push(format!("{test}_peak_{}", s.csv_name()));
            header.push(format!("{test}_rms_{}", s.csv_name()));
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
            header.push(format!("{test}_{f}"));
        }
    }
    for c in ["comfort", "road_holding", "stroke"] {
        for f in ["value", "limit", "pass"] {
            header.push(format!("check_{c}_{f}"));
        }
    }
    for test in ["bump", "noise"] {
        header.push(format!("{test}_tire_load_rms_ratio"));
        header.push(format!("{test}_low_load_fraction"));
    }
    render(|c| {
        c.header(&header.iter().map(String::as_str).collect::<Vec<_>>())?;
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
    r: &'a crate::runner::VariantResults,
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

/// `comfort.csv`: ISO 2631-1 figures of the weighted chassis acceleration (the chassis
/// stands in for the seat), tire-load figures and the time indexes, one row per variant
/// and time test.
pub fn comfort_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    let s = &project.settings;
    let weighting = s.ride.weighting.id();
    render(|c| {
        c.header(&[
            "variant",
            "test",
            "road",
            "weighting",
            "window_s",
            "a_w",
            "crest_factor",
            "mtvv",
            "vdv",
            "comfort_reactions",
            "rms_zdd",
            "tire_load_rms_ratio",
            "low_load_fraction",
            "low_load_threshold",
            "j_comfort",
            "j_roadholding",
        ])?;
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

/// `psd.csv`: one-sided Welch PSDs of the responses of every broad-band test (`noise`,
/// `iso:<name>`): z̈ and W·z̈ in (m/s²)²/Hz, zdeft, zdef and the road zr in m²/Hz.
pub fn psd_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        let mut header = vec!["variant", "test", "f_hz"];
        header.extend(PSD_SIGNALS.map(|p| p.0));
        header.push("zr");
        c.header(&header)?;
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

/// `modes.csv`: the linear model's body and wheel-hop modes of every variant, at its
/// coefficient `c` or at `c_min` and `c_max`.
pub fn modes_csv(project: &Project, results: &RunResults) -> Result<String, String> {
    render(|c| {
        c.header(&[
            "variant",
            "at",
            "c",
            "body_f_n_hz",
            "body_zeta",
            "wheel_hop_f_n_hz",
            "wheel_hop_zeta",
        ])?;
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
