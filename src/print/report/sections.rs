//! The report's sections, each written into the document string.

use std::fmt::Write as _;
use std::path::Path;

use super::markup::{Cell, Table, number, number_or, utc};
use super::meta::{INDEX_TABLE_ID, ReportError, ReportMeta, figure_id};
use crate::figure::RenderedFigure;
use crate::figure::escape;
use suspension_engine::pipeline::RunResults;
use suspension_engine::project::fields::{Field, FieldPath, num};
use suspension_engine::project::{Damper, Project, Settings};
use suspension_engine::sim::Model;

/// The style sheet: black on white, print page breaks before the figures, figures no wider
/// than the page.
const STYLE: &str = r#"
:root { color-scheme: light; }
html { background: #fff; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; font-size: 10.5pt;
  line-height: 1.4; color: #000; background: #fff; max-width: 180mm; margin: 1.5em auto;
  padding: 0 1em; }
h1 { font-size: 1.7em; margin: 0.2em 0; }
h2 { font-size: 1.3em; border-bottom: 1px solid #000; margin-top: 1.6em; padding-bottom: 0.1em; }
h3 { font-size: 1.05em; margin: 1.1em 0 0.3em; }
p.lead { font-size: 1.05em; white-space: pre-line; }
code { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.92em; }
dl.meta { display: grid; grid-template-columns: max-content auto; gap: 0.15em 1em; }
dl.meta dt { font-weight: bold; }
dl.meta dd { margin: 0; }
div.table { overflow-x: auto; margin: 0.4em 0 0.8em; }
table { border-collapse: collapse; font-size: 0.9em; }
caption { caption-side: top; text-align: left; font-size: 0.95em; padding: 0.2em 0; }
th, td { border: 1px solid #777; padding: 0.15em 0.45em; text-align: left; vertical-align: top; }
thead th { background: #e6e6e6; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.wrap { min-width: 12em; }
table#index-table { font-size: 0.82em; }
td.grid { font-size: 0.85em; }
p.vehicle { margin: 0.3em 0; }
tr.reference td { font-weight: bold; background: #f0f0f0; }
tr.reference td:first-child::after { content: " \2014 reference"; font-weight: normal;
  font-style: italic; }
td.below-one { background: #c8ecc8; font-weight: bold; text-decoration: underline; }
td.fail { font-weight: bold; background: #f6d0d0; }
tr.reference td.fail { background: #f6d0d0; }
tr.reference td.below-one { background: #c8ecc8; }
table#index-table td { white-space: nowrap; }
td.pass { background: #fff; }
tr.total td { font-weight: bold; border-top: 2px solid #000; }
span.key { display: inline-block; padding: 0 0.4em; border: 1px solid #777; }
figure { margin: 1.2em 0; break-inside: avoid; page-break-inside: avoid; }
figure svg { display: block; max-width: 100%; height: auto; margin: 0 auto; }
figcaption { font-size: 0.9em; margin-top: 0.4em; }
figcaption .fig-title { font-weight: bold; }
p.note { font-size: 0.9em; color: #333; }
footer { margin-top: 2em; font-size: 0.85em; border-top: 1px solid #777; padding-top: 0.3em; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 9.5pt; }
  * { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  figure { break-before: page; page-break-before: always; }
  h2 { break-after: avoid; page-break-after: avoid; }
  tr { break-inside: avoid; page-break-inside: avoid; }
  div.table { overflow: visible; }
  table, table#index-table { font-size: 7.5pt; }
}
@page { size: A4; margin: 15mm; }
"#;

/// The whole document.
pub(super) fn document(
    project: &Project,
    source: Option<&Path>,
    results: &RunResults,
    meta: &ReportMeta,
    figures: &[RenderedFigure],
) -> Result<String, ReportError> {
    let svg_bytes: usize = figures.iter().map(|f| f.svg.len()).sum();
    let mut out = String::with_capacity(64 * 1024 + svg_bytes);
    let title = if project.name.trim().is_empty() {
        "Suspension Workbench report".to_string()
    } else {
        format!("{} — Suspension Workbench report", project.name)
    };
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta name=\"generator\" content=\"suspension-workbench {}\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        env!("CARGO_PKG_VERSION"),
        escape(&title)
    );
    project_section(&mut out, project, source);
    program_section(&mut out, project, meta);
    vehicles_section(&mut out, project);
    variants_section(&mut out, project);
    settings_section(&mut out, project, results);
    figures_section(&mut out, figures);
    indexes_section(&mut out, project, results)?;
    checks_section(&mut out, project, results);
    timings_section(&mut out, results, meta);
    errors_section(&mut out, project, results);
    let _ = write!(
        out,
        "<footer>Made by suspension-workbench {}. Every number is in SI units unless its \
         column says otherwise.</footer>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    Ok(out)
}

fn open(out: &mut String, id: &str, heading: &str) {
    let _ = writeln!(out, "<section id=\"{id}\">\n<h2>{}</h2>", escape(heading));
}

fn close(out: &mut String) {
    out.push_str("</section>\n");
}

fn project_section(out: &mut String, p: &Project, source: Option<&Path>) {
    let _ = writeln!(out, "<section id=\"project\">");
    let name = if p.name.trim().is_empty() {
        "(unnamed project)"
    } else {
        &p.name
    };
    let _ = writeln!(out, "<h1>{}</h1>", escape(name));
    if !p.description.trim().is_empty() {
        let _ = writeln!(out, "<p class=\"lead\">{}</p>", escape(&p.description));
    }
    out.push_str("<dl class=\"meta\">");
    match source {
        Some(path) => {
            let _ = write!(
                out,
                "<dt>Project file</dt><dd><code>{}</code></dd>",
                escape(&path.display().to_string())
            );
        }
        None => out.push_str("<dt>Project file</dt><dd>not saved to a file</dd>"),
    }
    let _ = write!(
        out,
        "<dt>Contents</dt><dd>{} vehicle(s), {} variant(s), {} ISO 8608 test(s), {} parameter \
         stud{}; reference variant <strong>{}</strong></dd>",
        p.vehicles.len(),
        p.variants.len(),
        p.settings.iso_tests.len(),
        p.studies.len(),
        if p.studies.len() == 1 { "y" } else { "ies" },
        escape(&p.settings.reference)
    );
    out.push_str("</dl>\n");
    close(out);
}

/// Whether the project has what analysis `a` runs on.
fn applies(a: suspension_engine::pipeline::Analysis, p: &Project) -> bool {
    use suspension_engine::pipeline::Analysis as A;
    match a {
        A::Bound => p.settings.optimal_bound.is_some(),
        A::Study => !p.studies.is_empty(),
        A::Iso => !p.settings.iso_tests.is_empty(),
        _ => true,
    }
}

/// The name the window gives an index column of `indexes.csv`.
fn index_heading(column: &str) -> Option<&'static str> {
    let names = crate::figure::INDEX_NAMES;
    match column {
        "jt_comfort" => Some(names[0]),
        "jt_roadholding" => Some(names[1]),
        "j_comfort" => Some(names[2]),
        "j_roadholding" => Some(names[3]),
        _ => None,
    }
}

fn program_section(out: &mut String, p: &Project, meta: &ReportMeta) {
    open(out, "program", "Program");
    out.push_str("<dl class=\"meta\">");
    let _ = write!(
        out,
        "<dt>Program</dt><dd>Suspension Workbench (<code>suspension-workbench</code>) version \
         <span id=\"version\">{}</span></dd>",
        escape(env!("CARGO_PKG_VERSION"))
    );
    if let Some(t) = meta.made_at {
        let _ = write!(
            out,
            "<dt>Made</dt><dd><time id=\"made-at\">{}</time></dd>",
            escape(&utc(t))
        );
    }
    // Only the analyses the project has: no optimal bound, studies or ISO tests listed
    // for a project without them.
    let asked: Vec<&str> = meta
        .analyses
        .iter()
        .filter(|a| applies(**a, p))
        .map(|a| a.label())
        .collect();
    let _ = write!(
        out,
        "<dt>Analyses</dt><dd>{}</dd>",
        escape(&asked.join(", "))
    );
    let _ = write!(
        out,
        "<dt>Figures</dt><dd>{} mm wide, {} pt text</dd>",
        number(meta.style.width_mm),
        number(meta.style.font_pt)
    );
    out.push_str("</dl>\n");
    close(out);
}

/// "Sprung mass M (kg)": a field's label and SI unit from the field table.
fn head(f: Field) -> Cell {
    let s = f.spec();
    let text = if s.unit.is_empty() {
        s.label.to_string()
    } else {
        format!("{} ({})", s.label, s.unit)
    };
    Cell::new(text).title(s.meaning)
}

fn vehicles_section(out: &mut String, p: &Project) {
    open(out, "vehicles", "Vehicles");
    let fields = [
        Field::MBody,
        Field::MWheel,
        Field::KSpring,
        Field::KTire,
        Field::StrokeMin,
        Field::StrokeMax,
        Field::EndStop,
    ];
    let mut header = vec![Cell::new("Vehicle")];
    header.extend(fields.iter().map(|f| head(*f)));
    header.push(Cell::new("Tire lift-off"));
    let mut t = Table::new(header).id("vehicle-table");
    for (i, v) in p.vehicles.iter().enumerate() {
        let mut cells = vec![Cell::new(v.name.as_str())];
        for f in fields {
            let value = FieldPath::vehicle(i, f).get(p);
            cells.push(Cell::num(number_or(
                value,
                if f == Field::EndStop { "none" } else { "" },
            )));
        }
        cells.push(Cell::new(if v.tire_lift_off {
            "allowed"
        } else {
            "no (bilateral contact)"
        }));
        t.push(cells);
    }
    t.write(out);
    for v in p
        .vehicles
        .iter()
        .filter(|v| !v.description.trim().is_empty())
    {
        let _ = writeln!(
            out,
            "<p class=\"vehicle\"><strong>{}</strong>: {}</p>",
            escape(&v.name),
            escape(&v.description)
        );
    }
    close(out);
}

/// The law's parameters as the engine resolved them (`c_sky`, the automatic cross-over,
/// the PDD and LQ gains), or as the project gives them.
fn law_parameters(p: &Project, i: usize) -> String {
    let v = &p.variants[i];
    if !matches!(v.damper, Damper::SemiActive { .. }) {
        return String::new();
    }
    if let Some(text) = Model::new(p, v).ok().and_then(|m| m.law_text(v)) {
        return text;
    }
    let params: Vec<String> = [
        Field::Alpha,
        Field::CSky,
        Field::Beta,
        Field::FCrossHz,
        Field::LqQa,
        Field::LqQd,
        Field::LqQt,
        Field::LqR,
    ]
    .into_iter()
    .filter_map(|f| {
        let x = FieldPath::variant(i, f).get(p)?;
        let s = f.spec();
        Some(format!(
            "{} = {}{}{}",
            s.label,
            number(x),
            sep(s.unit),
            s.unit
        ))
    })
    .collect();
    params.join(", ")
}

fn sep(unit: &str) -> &'static str {
    if unit.is_empty() { "" } else { " " }
}

fn variants_section(out: &mut String, p: &Project) {
    open(out, "variants", "Variants");
    let fields = [
        Field::C,
        Field::CMin,
        Field::CMax,
        Field::ActuatorHz,
        Field::ControllerRateHz,
    ];
    let mut header = vec![
        Cell::new("Variant"),
        Cell::new("Vehicle"),
        Cell::new("Damper"),
        Cell::new("Law"),
    ];
    header.extend(fields.iter().map(|f| head(*f)));
    header.push(Cell::new("Law parameters"));
    let mut t = Table::new(header).id("variant-table");
    let mut mr = Table::new(vec![
        Cell::new("Variant"),
        Cell::new("Model"),
        head(Field::MrVMax),
        Cell::new("Parameters"),
    ])
    .id("mr-table");
    for (i, v) in p.variants.iter().enumerate() {
        let (damper, law) = match &v.damper {
            Damper::Passive { .. } => ("passive".to_string(), Cell::new("—")),
            Damper::SemiActive { law, mr, .. } => (
                match mr {
                    Some(m) => format!("semi-active, MR ({})", m.model.label()),
                    None => "semi-active".to_string(),
                },
                Cell::new(law.id()).title(law.label()),
            ),
        };
        let mut cells = vec![
            Cell::new(v.name.as_str()),
            Cell::new(v.vehicle.as_str()),
            Cell::new(damper),
            law,
        ];
        let semi = matches!(v.damper, Damper::SemiActive { .. });
        for f in fields {
            let none = match f {
                Field::ActuatorHz if semi => "ideal",
                Field::ControllerRateHz if semi => "every step",
                _ => "—",
            };
            cells.push(Cell::num(number_or(FieldPath::variant(i, f).get(p), none)));
        }
        let params = law_parameters(p, i);
        cells.push(
            Cell::new(if params.is_empty() {
                "—".to_string()
            } else {
                params
            })
            .class("wrap"),
        );
        let row = t.push(cells);
        if v.name == p.settings.reference {
            row.class.push("reference");
        }
        if let Some(m) = v.damper.mr() {
            let params = suspension_engine::mr::parameter_list(m);
            mr.push(vec![
                Cell::new(v.name.as_str()),
                Cell::new(m.model.label()),
                Cell::num(number(m.v_max)),
                Cell::new(params.to_string()).class("wrap"),
            ]);
        }
    }
    t.write(out);
    if !mr.rows.is_empty() {
        out.push_str("<h3>MR dampers</h3>\n");
        mr.write(out);
        out.push_str(
            "<p class=\"note\">The law's coefficient c_ref in [c_min, c_max] becomes the \
             command voltage v = v_max·clamp((c_ref − c_min)/(c_max − c_min), 0, 1); the force \
             is the MR model's.</p>\n",
        );
    }
    close(out);
}

/// A settings table: setting, value, unit, project field.
struct SettingRows {
    table: Table,
}

impl SettingRows {
    fn new(id: &str) -> SettingRows {
        SettingRows {
            table: Table::new(vec![
                Cell::new("Setting"),
                Cell::new("Value"),
                Cell::new("Unit"),
                Cell::new("Project field"),
            ])
            .id(id),
        }
    }

    fn text(&mut self, label: &str, value: impl Into<String>, unit: &str, path: &str) {
        let value: String = value.into();
        let cell = if value.len() > 120 {
            Cell::new(value).class("grid")
        } else {
            Cell::new(value)
        };
        self.table.push(vec![
            Cell::new(label),
            cell,
            Cell::new(unit),
            Cell::new(path).class("path"),
        ]);
    }

    /// A field of the table in `src/project/fields.rs`: its label and unit, at `prefix`.
    fn field(&mut self, prefix: &str, f: Field, value: f64) {
        let s = f.spec();
        self.table.push(vec![
            Cell::new(s.label).title(s.meaning),
            Cell::num(number(value)),
            Cell::new(s.unit),
            Cell::new(format!("{prefix}{}", f.suffix())).class("path"),
        ]);
    }

    fn write(self, out: &mut String, heading: &str) {
        let _ = writeln!(out, "<h3>{}</h3>", escape(heading));
        self.table.write(out);
    }
}

fn settings_section(out: &mut String, p: &Project, results: &RunResults) {
    let s: &Settings = &p.settings;
    open(out, "settings", "Analysis settings and conventions");
    let _ = writeln!(
        out,
        "<p>{}.</p>",
        escape(&suspension_engine::analysis::settings_summary(s))
    );

    let mut c = SettingRows::new("settings-conventions");
    c.text(
        "Reference variant",
        s.reference.as_str(),
        "",
        "settings.reference",
    );
    c.text(
        "Estimator (Algorithm 1)",
        match s.estimator {
            suspension_engine::project::Estimator::VarianceGain => {
                "VarianceGain: var(y)/var(zr) over the recorded window"
            }
            suspension_engine::project::Estimator::FirstHarmonic => {
                "FirstHarmonic: |Y(f)|²/|U(f)|² at the excitation bin"
            }
        },
        "",
        "settings.estimator",
    );
    c.text(
        "Integrand of the frequency indexes",
        match s.integrand {
            suspension_engine::project::Integrand::GainSquared => "GainSquared: |X|² = F, ∫|H|² df",
            suspension_engine::project::Integrand::VarianceGainSquared => {
                "VarianceGainSquared: |X|² = F², ∫|H|⁴ df"
            }
        },
        "",
        "settings.integrand",
    );
    c.text(
        "Comfort integrand",
        format!(
            "{}{}",
            suspension_engine::analysis::comfort_integrand(s),
            if s.ride.weighted_comfort_index {
                " (ISO 2631-1 weighted chassis acceleration)"
            } else {
                " (unweighted chassis acceleration)"
            }
        ),
        "",
        "settings.ride.weighted_comfort_index",
    );
    c.text(
        "ISO 2631-1 weighting of the comfort figures",
        s.ride.weighting.label(),
        "",
        "settings.ride.weighting",
    );
    c.field(
        "settings.",
        Field::LowLoadFraction,
        s.ride.low_load_fraction,
    );
    c.field("settings.", Field::DtS, s.dt_s);
    c.field("settings.", Field::ComfortBandHz, s.comfort_band_hz);
    c.field("settings.", Field::RoadholdingBandHz, s.roadholding_band_hz);
    c.write(out, "Conventions");

    let w = &s.sine_sweep;
    let mut a = SettingRows::new("settings-sweep");
    a.field("settings.", Field::SweepFMinHz, w.f_min_hz);
    a.field("settings.", Field::SweepFMaxHz, w.f_max_hz);
    a.field("settings.", Field::SweepPoints, w.points as f64);
    a.field("settings.", Field::SweepAmplitude, w.amplitude_m);
    a.field("settings.", Field::SweepPeriods, f64::from(w.periods));
    a.field(
        "settings.",
        Field::SettleMinPeriods,
        f64::from(w.settle_min_periods),
    );
    a.field("settings.", Field::SettleMinS, w.settle_min_s);
    a.field("settings.", Field::SteadyTolerance, w.steady_tolerance);
    let grid: Vec<String> = suspension_engine::analysis::sine_grid(w)
        .into_iter()
        .map(num)
        .collect();
    a.text(
        "Frequency grid (log-spaced)",
        grid.join(", "),
        "Hz",
        "settings.sine_sweep",
    );
    a.write(out, "Algorithm 1: sine sweep");

    let n = &s.noise;
    let mut r = SettingRows::new("settings-noise");
    r.field("settings.", Field::NoiseDuration, n.duration_s);
    r.field("settings.", Field::NoiseSkip, n.skip_s);
    match &n.iso_road {
        None => {
            r.text("Road", "shaped white noise", "", "settings.noise.iso_road");
            r.field("settings.", Field::NoiseRms, n.rms_m);
            r.field("settings.", Field::NoiseCornerHz, n.corner_hz);
            r.field("settings.", Field::NoiseSeed, n.seed as f64);
        }
        Some(road) => iso_road_rows(&mut r, road, "settings.noise.iso_road."),
    }
    r.field("settings.", Field::WelchResolutionHz, n.welch_resolution_hz);
    r.field("settings.", Field::NoiseFMaxHz, n.f_max_hz);
    r.write(out, "Random road: Algorithm 2 and the time indexes Jc, Jrh");

    let b = &s.bump;
    let mut t = SettingRows::new("settings-bump");
    t.field("settings.", Field::BumpHeight, b.height_m);
    t.field("settings.", Field::BumpStart, b.start_s);
    t.field("settings.", Field::BumpLength, b.length_s);
    t.field("settings.", Field::BumpDuration, b.duration_s);
    t.write(out, "Bump test");

    let mut o = SettingRows::new("settings-tradeoff");
    o.field("settings.", Field::TradeoffCLow, s.tradeoff.c_low);
    o.field("settings.", Field::TradeoffCHigh, s.tradeoff.c_high);
    o.field("settings.", Field::TradeoffPoints, s.tradeoff.points as f64);
    o.write(out, "Passive trade-off sweep");

    if !s.iso_tests.is_empty() {
        for (j, test) in s.iso_tests.iter().enumerate() {
            let prefix = format!("settings.iso_tests[{j}].");
            let mut i = SettingRows::new(&format!("settings-iso-{}", j + 1));
            i.text("Name", test.name.as_str(), "", &format!("{prefix}name"));
            i.field(&prefix, Field::IsoDuration, test.duration_s);
            i.field(&prefix, Field::IsoSkip, test.skip_s);
            match &test.profile {
                None => iso_road_rows(&mut i, &test.road, &format!("{prefix}road.")),
                Some(prof) => {
                    let at = format!("{prefix}profile.");
                    i.text(
                        "Road",
                        format!("measured profile {}", prof.file),
                        "",
                        &format!("{at}file"),
                    );
                    i.field(
                        &format!("{prefix}road."),
                        Field::RoadSpeed,
                        test.road.speed_m_s,
                    );
                    i.field(&prefix, Field::ProfileStart, prof.start_m);
                    i.field(&prefix, Field::ProfileV, prof.v_m);
                    i.text(
                        "Detrended",
                        if prof.detrend { "yes" } else { "no" },
                        "",
                        &format!("{at}detrend"),
                    );
                    i.text(
                        "High-pass",
                        prof.high_pass_m
                            .map_or("none".to_string(), |l| format!("{} m", number(l))),
                        "",
                        &format!("{at}high_pass_m"),
                    );
                    if let Ok(r) = suspension_engine::profile::load(prof, &s.base_dir) {
                        i.text(
                            "Read",
                            format!(
                                "{}, {} m, {} points, {} filled, FNV-1a {:016x}",
                                r.what,
                                number(r.length_m()),
                                r.x.len(),
                                r.filled,
                                r.hash
                            ),
                            "",
                            &format!("{at}file"),
                        );
                    }
                }
            }
            if let Some((fit, rms)) = suspension_engine::output::road_class_fit(p, results, j) {
                i.text(
                    "Fitted class (roads.csv)",
                    format!(
                        "{}: Gd(n0) = {:.1}·10⁻⁶ m³, w = {:.2}, RMS {:.2} mm",
                        fit.class,
                        fit.gd_n0_m3 * 1e6,
                        fit.waviness,
                        rms * 1e3
                    ),
                    "",
                    &format!("{prefix}road"),
                );
            }
            let kind = if test.profile.is_some() {
                "Measured road test"
            } else {
                "ISO 8608 test"
            };
            i.write(out, &format!("{kind} {}: {}", j + 1, test.name));
        }
    } else {
        out.push_str("<h3>ISO 8608 tests</h3>\n<p>None.</p>\n");
    }

    match suspension_engine::pipeline::resolve_bound(p) {
        Some(rb) => {
            let (t0, t1) = rb.window.span_s(s.dt_s);
            let mut ob = SettingRows::new("settings-bound");
            ob.text("Road", rb.label.as_str(), "", "settings.optimal_bound.test");
            ob.text(
                "Vehicle and range of",
                format!(
                    "{} ([{}, {}] N·s/m)",
                    p.variants[rb.variant].name,
                    number(rb.c_min),
                    number(rb.c_max)
                ),
                "",
                "settings.optimal_bound.variant",
            );
            ob.text("Window", format!("{}–{}", number(t0), number(t1)), "s", "");
            ob.field(
                "settings.",
                Field::BoundFrontierPoints,
                rb.settings.frontier_points as f64,
            );
            ob.field(
                "settings.",
                Field::BoundMaxIterations,
                rb.settings.max_iterations as f64,
            );
            ob.field("settings.", Field::BoundTolerance, rb.settings.tolerance);
            ob.text(
                "Coarsening",
                format!(
                    "{} ({})",
                    rb.options().coarsening,
                    if rb.settings.coarsening == 0 {
                        "automatic"
                    } else {
                        "set"
                    }
                ),
                "",
                "settings.optimal_bound.coarsening",
            );
            ob.field(
                "settings.",
                Field::BoundFineIterations,
                rb.settings.fine_iterations as f64,
            );
            ob.write(out, "Optimal bound (non-causal: a limit, not a controller)");
        }
        None => out.push_str("<h3>Optimal bound</h3>\n<p>Not asked for.</p>\n"),
    }

    if !p.studies.is_empty() {
        let mut st = Table::new(vec![
            Cell::new("Study"),
            Cell::new("Variant"),
            Cell::new("Points"),
            Cell::new("Axes"),
            Cell::new("Indexes"),
            Cell::new("Comfort weight w"),
        ])
        .id("settings-studies");
        for study in &p.studies {
            let axes: Vec<String> = study
                .axes
                .iter()
                .map(|ax| {
                    let v = ax.values.values();
                    let unit = suspension_engine::project::study::Parameter::parse(&ax.parameter)
                        .map_or("", |q| q.field.spec().unit);
                    let range = match (v.first(), v.last()) {
                        (Some(a), Some(b)) if v.len() > 1 => format!("{}…{}", num(*a), num(*b)),
                        (Some(a), _) => num(*a),
                        _ => String::new(),
                    };
                    format!(
                        "{} over {} value(s) {range}{}{unit}",
                        ax.parameter,
                        v.len(),
                        sep(unit)
                    )
                })
                .collect();
            st.push(vec![
                Cell::new(study.name.as_str()),
                Cell::new(study.variant.as_str()),
                Cell::num(study.len().to_string()),
                Cell::new(axes.join(" × ")).class("wrap"),
                Cell::new(if study.time_indexes {
                    "J̃c, J̃rh, Jc, Jrh"
                } else {
                    "J̃c, J̃rh"
                }),
                Cell::num(number(study.comfort_weight)),
            ]);
        }
        out.push_str("<h3>Parameter studies</h3>\n");
        st.write(out);
    }

    let budget = s.budget.unwrap_or_default();
    let mut bu = SettingRows::new("settings-budget");
    bu.text(
        "Most integration steps",
        format!("{:.3e}", budget.max_steps),
        "",
        "settings.budget.max_steps",
    );
    bu.text(
        "Most CSV output",
        number(budget.max_output_mb),
        "MB",
        "settings.budget.max_output_mb",
    );
    bu.write(out, "Work budget of the run");
    close(out);
}

fn iso_road_rows(r: &mut SettingRows, road: &suspension_engine::project::IsoRoad, prefix: &str) {
    let (gd, w) = road.class.level();
    r.text(
        "Road",
        format!("ISO 8608 {}", road.label()),
        "",
        &format!("{prefix}class"),
    );
    r.text(
        "Gd(n0), n0 = 0.1 cycles/m (one-sided)",
        number(gd),
        "m³",
        &format!("{prefix}class"),
    );
    r.text("Waviness w", number(w), "", &format!("{prefix}class"));
    for (f, x) in [
        (Field::RoadSpeed, road.speed_m_s),
        (Field::RoadNMin, road.n_min_cycles_per_m),
        (Field::RoadNMax, road.n_max_cycles_per_m),
        (Field::RoadSeed, road.seed as f64),
    ] {
        r.field(prefix, f, x);
    }
    r.text(
        "Temporal band",
        format!(
            "{}–{}",
            num(road.n_min_cycles_per_m * road.speed_m_s),
            num(road.n_max_cycles_per_m * road.speed_m_s)
        ),
        "Hz",
        "",
    );
}

/// An SVG document as an element for inline use: anything before `<svg` (an XML
/// declaration, a doctype) dropped, and a `viewBox` added when the drawing has none so that
/// it scales with the page.
fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    let svg = svg[start..].trim_end();
    let tag_end = svg.find('>').unwrap_or(0);
    let tag = &svg[..tag_end];
    if tag.contains("viewBox") {
        return svg.to_string();
    }
    let attr = |name: &str| -> Option<f64> {
        let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        let rest = &tag[at..];
        let end = rest.find('"')?;
        rest[..end].trim_end_matches("px").parse().ok()
    };
    match (attr("width"), attr("height")) {
        (Some(w), Some(h)) => format!(
            "<svg viewBox=\"0 0 {} {}\"{}",
            number(w),
            number(h),
            &svg["<svg".len()..]
        ),
        _ => svg.to_string(),
    }
}

fn figures_section(out: &mut String, figures: &[RenderedFigure]) {
    open(out, "figures", "Figures");
    if figures.is_empty() {
        out.push_str("<p>No figures.</p>\n");
    }
    for (k, f) in figures.iter().enumerate() {
        let _ = write!(
            out,
            "<figure id=\"{}\">\n{}\n<figcaption><span class=\"fig-title\">Figure {}. {}</span>\
             {}{}</figcaption>\n</figure>\n",
            escape(&figure_id(f.kind)),
            inline_svg(&f.svg),
            k + 1,
            escape(&f.title),
            if f.caption.is_empty() { "" } else { " " },
            escape(&f.caption)
        );
    }
    close(out);
}

/// The normalised indexes' columns of `indexes.csv` (`jt_…` from Algorithm 1, `j_…` from
/// the random road): the ones whose values below 1 are better than the reference.
fn normalised(column: &str) -> bool {
    column.starts_with("jt_") || column.starts_with("j_")
}

fn indexes_section(out: &mut String, p: &Project, results: &RunResults) -> Result<(), ReportError> {
    open(out, "indexes", "Normalised indexes");
    // The rows of indexes.csv itself, read back: the table cannot differ from the file.
    let text = suspension_engine::output::indexes_csv(p, results).map_err(|message| {
        ReportError::Table {
            what: "index table",
            message,
        }
    })?;
    let table_err = |e: csv::Error| ReportError::Table {
        what: "index table",
        message: e.to_string(),
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(table_err)?
        .iter()
        .map(str::to_string)
        .collect();
    let variant_col = header.iter().position(|h| h == "variant").unwrap_or(0);
    // Each header's tooltip is its column's description, as run.json has it.
    let described = suspension_engine::output::indexes_columns();
    let mut t = Table::new(
        header
            .iter()
            .map(|h| {
                // Headed as the window names the indexes; the CSV name and meaning on hover.
                let c = Cell::new(index_heading(h).unwrap_or(h.as_str()));
                match described.iter().find(|d| &d.name == h) {
                    Some(d) if d.name != "variant" => {
                        c.title(format!("{}: {}", d.name, d.description))
                    }
                    _ => c,
                }
            })
            .collect(),
    )
    .id(INDEX_TABLE_ID);
    let mut below = 0;
    for record in reader.records() {
        let record = record.map_err(table_err)?;
        let cells: Vec<Cell> = record
            .iter()
            .enumerate()
            .map(|(c, text)| {
                let column = header.get(c).map_or("", String::as_str);
                let value: Option<f64> = text.parse().ok();
                let cell = match value {
                    Some(x) => Cell::num(crate::figure::ticks::four_digits(x)).title(text),
                    None => Cell::new(text),
                };
                match value {
                    Some(x) if normalised(column) && x < 1.0 => {
                        below += 1;
                        // (The title keeps the whole value; the note under the table says
                        // what the highlight means.)
                        cell.class("below-one")
                    }
                    _ => cell,
                }
            })
            .collect();
        let reference = record.get(variant_col) == Some(p.settings.reference.as_str());
        let row = t.push(cells);
        if reference {
            row.class.push("reference");
        }
    }
    t.write(out);
    let _ = writeln!(
        out,
        "<p class=\"note\">The rows of <code>indexes.csv</code>. jt_comfort = J̃c and \
         jt_roadholding = J̃rh (Algorithm 1, frequency domain, to {} and {} Hz); j_comfort = Jc \
         and j_roadholding = Jrh (random-road test, time domain); every index is relative to \
         the reference variant <strong>{}</strong> (its row in bold, its indexes 1). \
         <span class=\"key below\" style=\"background:#c8ecc8;font-weight:bold;\
         text-decoration:underline\">Highlighted</span>: below 1, better than the reference \
         ({below} value{}). An empty cell: not computed.</p>",
        number(p.settings.comfort_band_hz),
        number(p.settings.roadholding_band_hz),
        escape(&p.settings.reference),
        if below == 1 { "" } else { "s" }
    );
    close(out);
    Ok(())
}

fn checks_section(out: &mut String, p: &Project, results: &RunResults) {
    open(out, "checks", "Checks");
    let mut t = Table::new(vec![
        Cell::new("Variant"),
        Cell::new("Check"),
        Cell::new("Value"),
        Cell::new("Limit"),
        Cell::new("Unit"),
        Cell::new("Result"),
        Cell::new("Margin").title(
            "How far the check passes (positive) or fails (negative), as a fraction of its scale",
        ),
        Cell::new("What is measured"),
    ])
    .id("check-table");
    let (mut passed, mut failed) = (0, 0);
    for (v, r) in p.variants.iter().zip(&results.variants) {
        for k in &r.checks {
            let (value, result, class) = if k.applicable {
                if k.pass {
                    passed += 1;
                } else {
                    failed += 1;
                }
                (
                    Cell::num(num(k.value)).title(number(k.value)),
                    if k.pass { "pass" } else { "FAIL" },
                    if k.pass { "pass" } else { "fail" },
                )
            } else {
                (Cell::num(""), "n/a", "na")
            };
            let margin = if k.margin.is_finite() {
                format!("{:+.1} %", 100.0 * k.margin)
            } else {
                String::new()
            };
            let row = t.push(vec![
                Cell::new(v.name.as_str()),
                Cell::new(k.name),
                value,
                Cell::num(num(k.limit)).title(number(k.limit)),
                Cell::new(k.unit),
                Cell::new(result).class(class),
                Cell::num(margin).class(if k.margin < 0.0 { "fail" } else { "pass" }),
                Cell::new(k.description.as_str()).class("wrap"),
            ]);
            if v.name == p.settings.reference {
                row.class.push("reference");
            }
        }
    }
    if t.rows.is_empty() {
        out.push_str("<p>No checks: the results they need were not computed.</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p>{passed} passed, {failed} failed. Comfort: the largest chassis displacement gain \
             over 1–5 Hz (Algorithm 1); road holding: the tire keeps contact in the time tests; \
             stroke: the suspension stays inside its free stroke. The margin is how far a check \
             passes (positive) or fails (negative). Values and limits to 4 significant \
             digits (the full value in the cell's tooltip and in <code>summary.csv</code>).</p>"
        );
        t.write(out);
    }
    close(out);
}

fn timings_section(out: &mut String, results: &RunResults, meta: &ReportMeta) {
    open(out, "timings", "Run times");
    if results.timings.is_empty() {
        // Results the window computed over its edits: no one run to time.
        out.push_str(
            "<p>Not recorded: these results were computed in the window, edit by edit, not \
             by one run (the command line's <code>report</code> times its run).</p>\n",
        );
        close(out);
        return;
    }
    let mut t = Table::new(vec![
        Cell::new("Analysis"),
        Cell::new("Id"),
        Cell::new("Last job finished (s since the start)"),
    ])
    .id("timing-table");
    for (a, s) in &results.timings {
        t.push(vec![
            Cell::new(a.label()),
            Cell::new(a.id()),
            Cell::num(format!("{s:.3}")),
        ]);
    }
    let jobs = results.timings.iter().map(|x| x.1).fold(0.0_f64, f64::max);
    let total = t.push(vec![
        Cell::new("All jobs"),
        Cell::new(""),
        Cell::num(format!("{jobs:.3}")),
    ]);
    total.class.push("total");
    if let Some(w) = meta.wall_time_s {
        let whole = t.push(vec![
            Cell::new("Whole run (planning, jobs, assembly)"),
            Cell::new(""),
            Cell::num(format!("{w:.3}")),
        ]);
        whole.class.push("total");
    }
    let _ = writeln!(
        out,
        "<p>The analyses run together on {} thread(s), the longest jobs first: each time is \
         when the analysis's last job finished.</p>",
        rayon::current_num_threads()
    );
    t.write(out);
    close(out);
}

fn errors_section(out: &mut String, p: &Project, results: &RunResults) {
    let mut lines: Vec<String> = results.tradeoff_errors.clone();
    for (v, r) in p.variants.iter().zip(&results.variants) {
        lines.extend(r.errors.iter().map(|e| format!("{}: {e}", v.name)));
    }
    if lines.is_empty() {
        return;
    }
    open(out, "errors", "Failures during the run");
    out.push_str("<ul>\n");
    for l in lines {
        let _ = writeln!(out, "<li>{}</li>", escape(&l));
    }
    out.push_str("</ul>\n");
    close(out);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_gets_a_view_box_and_loses_its_prologue() {
        let s = inline_svg(
            "<?xml version=\"1.0\"?>\n<svg width=\"640\" height=\"480\" xmlns=\"http://www.w3.org/2000/svg\"></svg>\n",
        );
        assert!(
            s.starts_with("<svg viewBox=\"0 0 640 480\" width=\"640\""),
            "{s}"
        );
        let kept = "<svg viewBox=\"0 0 1 1\"></svg>";
        assert_eq!(inline_svg(kept), kept);
    }
}
