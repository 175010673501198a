//! From assembled results to [`Figure`]s: the same data the window's tabs draw (their
//! series, their labels and units), with the view's hidden variants, zoom and toggles.

use super::model::{
    Axis, Bar, Cell, Dash, Figure, FigureKind, FigureView, HeatMap, LegendEntry, Marker, Note,
    Panel, RefLine, Series, Table,
};
use suspension_engine::analysis::{self, Signal};
use suspension_engine::pipeline::{RoadTest, RunResults};
use suspension_engine::project::fields::num;
use suspension_engine::project::{Integrand, Project};

/// The four outputs of a frequency response, in `analysis::FR_OUTPUTS` order: title,
/// ratio, axis label in dB and linear.
pub const FR_OUTPUTS: [(&str, &str, &str, &str); 4] = [
    (
        "Chassis displacement",
        "z/zr",
        "|z/zr|² [dB]",
        "|z/zr| [m/m]",
    ),
    (
        "Chassis acceleration",
        "z̈/zr",
        "|z̈/zr|² [dB re 1 s⁻⁴]",
        "|z̈/zr| [(m/s²)/m]",
    ),
    (
        "Tire deflection",
        "zdeft/zr",
        "|zdeft/zr|² [dB]",
        "|zdeft/zr| [m/m]",
    ),
    (
        "Suspension deflection",
        "zdef/zr",
        "|zdef/zr|² [dB]",
        "|zdef/zr| [m/m]",
    ),
];

/// Names of the normalised indexes, in the order of the index figure's categories.
pub const INDEX_NAMES: [&str; 4] = ["J̃c (freq.)", "J̃rh (freq.)", "Jc (time)", "Jrh (time)"];

/// Grey of the style keys of the legend and of the road.
const GREY: [u8; 3] = [110, 110, 110];
const BLACK: [u8; 3] = [0, 0, 0];

/// Marker radius of curves, pt.
const MARKER_PT: f64 = 2.0;

/// Markers per curve: enough to tell variants apart in grey, few enough not to clutter.
const MARKERS_PER_CURVE: usize = 8;

/// Gain as plotted: dB of the variance gain, or the magnitude `sqrt F`.
pub fn gain_y(f: f64, db: bool) -> Option<f64> {
    if !(f.is_finite() && f > 0.0) {
        return None;
    }
    Some(if db { 10.0 * f.log10() } else { f.sqrt() })
}

/// Variants drawn: shown in plots and not hidden by the view.
fn drawn(p: &Project, view: &FigureView) -> Vec<usize> {
    p.variants
        .iter()
        .enumerate()
        .filter(|(_, v)| v.visible && !view.hidden.contains(&v.name))
        .map(|(i, _)| i)
        .collect()
}

fn every(n: usize) -> usize {
    (n / MARKERS_PER_CURVE).max(1)
}

/// A variant's line: its colour and marker, `dash` and width as given.
fn variant_series(
    p: &Project,
    i: usize,
    name: String,
    points: Vec<[f64; 2]>,
    dash: Dash,
    width_pt: f64,
) -> Series {
    let v = &p.variants[i];
    Series {
        name,
        variant: Some(i),
        colour: v.color,
        dash,
        width_pt,
        marker: Some(Marker::of_variant(i)),
        marker_pt: MARKER_PT,
        marker_every: every(points.len()),
        points,
        stale: false,
        point_labels: Vec::new(),
    }
}

/// [`variant_series`] of a result that is stale when `stale`.
fn stale_if(mut s: Series, stale: bool) -> Series {
    s.stale = stale;
    s
}

fn variant_entry(p: &Project, i: usize, dash: Dash) -> LegendEntry {
    let v = &p.variants[i];
    LegendEntry {
        variant: Some(i),
        name: v.name.clone(),
        colour: v.color,
        dash,
        marker: Some(Marker::of_variant(i)),
    }
}

/// A line or set of markers that belongs to no variant (the road, the passive sweep, a
/// family, an index of a study), every point marked when it has a marker `(shape, radius)`.
fn key_series(
    name: impl Into<String>,
    colour: [u8; 3],
    dash: Dash,
    width_pt: f64,
    marker: Option<(Marker, f64)>,
    points: Vec<[f64; 2]>,
) -> Series {
    Series {
        name: name.into(),
        variant: None,
        colour,
        dash,
        width_pt,
        marker: marker.map(|m| m.0),
        marker_pt: marker.map_or(MARKER_PT, |m| m.1),
        marker_every: 1,
        points,
        stale: false,
        point_labels: Vec::new(),
    }
}

fn key_entry(name: &str, dash: Dash, colour: [u8; 3], marker: Option<Marker>) -> LegendEntry {
    LegendEntry {
        variant: None,
        name: name.to_string(),
        colour,
        dash,
        marker,
    }
}

/// The conventions a normalised index depends on, as a caption says them.
fn conventions(p: &Project) -> String {
    conventions_showing(p, None)
}

/// [`conventions`] of a figure showing the half cars' corner `corner` (`None`: each car's
/// reported one).
fn conventions_showing(p: &Project, corner: Option<suspension_engine::project::Corner>) -> String {
    let integrand = match p.settings.integrand {
        Integrand::GainSquared => "F = |H|²",
        Integrand::VarianceGainSquared => "F²",
    };
    format!(
        "estimator {:?}, frequency indexes integrate {integrand}, comfort on {}, reference '{}'{}",
        p.settings.estimator,
        analysis::comfort_integrand(&p.settings),
        p.settings.reference,
        half_car_note(p, corner)
    )
}

/// What a half car's curves are, when the project has one: its front corner (the body over
/// the front axle, its tire and suspension), the comfort acceleration where it is read,
/// the rear wheel on the same road the wheelbase over the speed later.
fn half_car_note(p: &Project, corner: Option<suspension_engine::project::Corner>) -> String {
    use suspension_engine::project::ComfortPoint;
    let halves: Vec<String> = p
        .vehicles
        .iter()
        .filter(|v| p.variants.iter().any(|x| x.vehicle == v.name))
        .filter_map(|v| {
            let h = v.half()?;
            Some(format!(
                "'{}' (its {} corner, comfort at the {}, the rear wheel {} s behind at {} m/s)",
                v.name,
                corner.unwrap_or(h.corner).label(),
                match h.comfort_at {
                    ComfortPoint::Seat => "seat",
                    ComfortPoint::Heave => "centre of gravity",
                },
                num((h.a_m + h.b_m) / p.settings.speed_m_s),
                num(p.settings.speed_m_s)
            ))
        })
        .collect();
    if halves.is_empty() {
        return String::new();
    }
    format!(
        "; half car {}: the corner's body, wheel, tire and suspension",
        halves.join(", ")
    )
}

/// Whether variant `i` is drawn with its half car's other corner: the view shows the
/// corner its run does not report.
fn swapped(p: &Project, view: &FigureView, i: usize) -> bool {
    match (
        view.corner,
        p.vehicle(&p.variants[i].vehicle).and_then(|v| v.half()),
    ) {
        (Some(c), Some(h)) => c != h.corner,
        _ => false,
    }
}

/// The Algorithm 1 points variant `i` is drawn with: of the corner the view shows, by the
/// corner each result says it is of (a stale curve may report the other corner).
fn fr_points(
    view: &FigureView,
    res: &suspension_engine::pipeline::VariantResults,
) -> Option<Vec<analysis::FrPoint>> {
    match (view.corner, &res.alg1_half) {
        (Some(c), Some(h)) if h.first().is_some_and(|x| x.corner == c.index()) => {
            Some(h.iter().map(|x| x.other).collect())
        }
        _ => res.alg1.clone(),
    }
}

/// A time test of the corner the view shows (by the corner it says it is of).
fn corner_test<'a>(view: &FigureView, t: &'a analysis::TimeTest) -> Option<&'a analysis::TimeTest> {
    match (view.corner, t.corner) {
        (Some(c), Some(x)) if c.index() != x => t.other.as_deref(),
        _ => Some(t),
    }
}

/// The broad-band outcome of the corner the view shows (by the corner it says it is of).
fn corner_outcome<'a>(
    view: &FigureView,
    o: &'a analysis::timetest::NoiseOutcome,
) -> Option<&'a analysis::timetest::NoiseOutcome> {
    match (view.corner, o.test.corner) {
        (Some(c), Some(x)) if c.index() != x => o.other.as_deref(),
        _ => Some(o),
    }
}

/// Whether every drawn variant is on a half car (the panels then name its outputs).
fn all_half(p: &Project, shown: &[usize]) -> bool {
    !shown.is_empty()
        && shown.iter().all(|&i| {
            p.vehicle(&p.variants[i].vehicle)
                .is_some_and(|v| v.half().is_some())
        })
}

/// A time panel's title for signal `s`, in a half car's words (its front corner, the
/// comfort acceleration) when every drawn variant is one.
fn time_title(p: &Project, view: &FigureView, shown: &[usize], s: Signal) -> String {
    if !all_half(p, shown) {
        return s.label().to_string();
    }
    let corner = drawn_corner(p, view, shown).map_or("the reported", |c| c.label());
    match s {
        Signal::Zr => format!("road height zr under the {corner} wheel"),
        Signal::Z => format!("body over the {corner} axle z"),
        Signal::Zdd => format!("{} z̈", fr_title(p, view, shown, 1).to_lowercase()),
        Signal::Zt => format!("{corner} wheel zt"),
        Signal::Zdeft => format!("{corner} tire deflection zdeft"),
        Signal::Zdef => format!("{corner} suspension deflection zdef"),
        Signal::Force => format!("{corner} damper force Fd"),
        Signal::C => format!("{corner} damping coefficient c"),
        Signal::Fn => format!("{corner} tire normal load Fn"),
    }
}

/// The corner every drawn half car reports, when they agree.
fn drawn_corner(
    p: &Project,
    view: &FigureView,
    shown: &[usize],
) -> Option<suspension_engine::project::Corner> {
    if view.corner.is_some() {
        return view.corner;
    }
    let mut corners = shown.iter().filter_map(|&i| {
        p.vehicle(&p.variants[i].vehicle)
            .and_then(|v| v.half())
            .map(|h| h.corner)
    });
    let first = corners.next()?;
    corners.all(|c| c == first).then_some(first)
}

/// A frequency response panel's title for output `o`, in a half car's words when every
/// drawn variant is one.
fn fr_title(p: &Project, view: &FigureView, shown: &[usize], o: usize) -> &'static str {
    use suspension_engine::project::Corner;
    if !all_half(p, shown) {
        return FR_OUTPUTS[o].0;
    }
    let rear = drawn_corner(p, view, shown) == Some(Corner::Rear);
    let seat = shown.iter().all(|&i| {
        p.vehicle(&p.variants[i].vehicle)
            .and_then(|v| v.half())
            .is_some_and(|h| h.comfort_at == suspension_engine::project::ComfortPoint::Seat)
    });
    match (o, rear) {
        (0, false) => "Body over the front axle",
        (0, true) => "Body over the rear axle",
        (1, _) if seat => "Seat acceleration",
        (1, _) => "Heave acceleration",
        (2, false) => "Front tire deflection",
        (2, true) => "Rear tire deflection",
        (_, false) => "Front suspension deflection",
        (_, true) => "Rear suspension deflection",
    }
}

fn project_label(p: &Project) -> String {
    format!("Project '{}'", p.name)
}

/// The figure `kind` of `r` (results of `p`) with the view `view`.
pub fn build(kind: FigureKind, p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let mut f = match kind {
        FigureKind::ComfortFr => fr(p, r, view, &[0, 1], "Comfort: frequency response"),
        FigureKind::RoadHoldingFr => {
            let outs: &[usize] = if view.show_zdef { &[2, 3] } else { &[2] };
            fr(p, r, view, outs, "Road holding: frequency response")
        }
        FigureKind::TimeBump => time(p, r, view, None),
        FigureKind::TimeRoad(t) => time(p, r, view, Some(t)),
        FigureKind::Spectra(t) => spectra(p, r, view, t),
        FigureKind::Indexes => indexes(p, r, view),
        FigureKind::Tradeoff => tradeoff(p, r, view),
        FigureKind::TimePlane => time_plane(p, r, view),
        FigureKind::Bound => bound_damping(p, r, view),
        FigureKind::Checks => checks(p, r),
        FigureKind::Modes => modes(p, r),
        FigureKind::Study(k) => study(p, r, view, k),
        FigureKind::Loops => loops(p, r, view),
    };
    f.kind = kind;
    for (panel, zoom) in f.panels.iter_mut().zip(&view.zoom) {
        if let Some(z) = zoom {
            panel.x.range = Some(z.x);
            panel.y.range = Some(z.y);
        }
    }
    f
}

fn figure(title: impl Into<String>, caption: String) -> Figure {
    Figure {
        kind: FigureKind::Checks,
        title: title.into(),
        caption,
        panels: Vec::new(),
        tables: Vec::new(),
        legend: Vec::new(),
    }
}

/// Phase in degrees, unwrapped along the frequency.
fn unwrapped_deg(phase: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for d in phase {
        let d = match out.last() {
            Some(prev) => d + 360.0 * ((prev - d) / 360.0).round(),
            None => d,
        };
        out.push(d);
    }
    out
}

fn fr(p: &Project, r: &RunResults, view: &FigureView, outs: &[usize], title: &str) -> Figure {
    let est = p.settings.estimator;
    let mut f = figure(
        title,
        format!(
            "{}. Algorithm 1 (sine sweep): solid with markers{}{}; {}.",
            project_label(p),
            if view.alg2 {
                "; Algorithm 2 (white noise): dashed"
            } else {
                ""
            },
            if view.analytic {
                "; analytic response of the linear passive model: dotted"
            } else {
                ""
            },
            conventions_showing(p, view.corner)
        ),
    );
    let shown = drawn(p, view);
    let (mut any_alg2, mut any_analytic) = (false, false);
    for &o in outs {
        let (_, ratio, db_label, lin_label) = FR_OUTPUTS[o];
        let name = fr_title(p, view, &shown, o);
        let mut gain = Panel::new(
            name,
            Axis::log("frequency [Hz]"),
            Axis::linear(if view.db { db_label } else { lin_label }),
        );
        let mut phase = Panel::new(
            format!("Phase of {ratio}"),
            Axis::log("frequency [Hz]"),
            Axis::linear(format!("phase of {ratio} [°]")),
        );
        phase.weight = 0.6;
        for &i in &shown {
            let v = &p.variants[i];
            let res = &r.variants[i];
            let swap = swapped(p, view, i);
            if let Some(points) = &fr_points(view, res) {
                let pts: Vec<[f64; 2]> = points
                    .iter()
                    .filter(|q| q.f_hz > 0.0)
                    .filter_map(|q| gain_y(q.gain(est, o), view.db).map(|y| [q.f_hz, y]))
                    .collect();
                if !pts.is_empty() {
                    let s = variant_series(p, i, v.name.clone(), pts, Dash::Solid, 1.1);
                    gain.series.push(stale_if(s, res.alg1_stale));
                }
                let kept: Vec<_> = points
                    .iter()
                    .filter(|q| q.f_hz > 0.0 && q.phase_rad[o].is_finite())
                    .collect();
                let deg = unwrapped_deg(kept.iter().map(|q| q.phase_rad[o].to_degrees()));
                let pts: Vec<[f64; 2]> = kept.iter().zip(deg).map(|(q, d)| [q.f_hz, d]).collect();
                if !pts.is_empty() {
                    let name = format!("{} phase", v.name);
                    let s = variant_series(p, i, name, pts, Dash::Solid, 1.1);
                    phase.series.push(stale_if(s, res.alg1_stale));
                }
            }
            // A variant's overlay curve (no markers) of gains `g` over `f_hz`.
            let overlay = |f_hz: &[f64], g: &[f64], what: &str, dash: Dash, width: f64| {
                let pts: Vec<[f64; 2]> = f_hz
                    .iter()
                    .zip(g)
                    .filter(|(f, _)| **f > 0.0)
                    .filter_map(|(f, g)| gain_y(*g, view.db).map(|y| [*f, y]))
                    .collect();
                (!pts.is_empty()).then(|| Series {
                    marker: None,
                    ..variant_series(p, i, format!("{} ({what})", v.name), pts, dash, width)
                })
            };
            let analytic = res.linear.as_ref().and_then(|l| match swap {
                false => l.response.as_ref(),
                true => l.half_response.as_ref().map(|h| &h[0]),
            });
            if view.analytic
                && let Some(a) = analytic
            {
                if let Some(s) = overlay(&a.f_hz, &a.gain[o], "analytic", Dash::Dotted, 0.9) {
                    any_analytic = true;
                    gain.series.push(s);
                }
                let kept: Vec<(f64, f64)> = a
                    .f_hz
                    .iter()
                    .zip(&a.phase_rad[o])
                    .filter(|(f, x)| **f > 0.0 && x.is_finite())
                    .map(|(f, x)| (*f, x.to_degrees()))
                    .collect();
                let deg = unwrapped_deg(kept.iter().map(|k| k.1));
                let pts: Vec<[f64; 2]> = kept.iter().zip(deg).map(|(k, d)| [k.0, d]).collect();
                if !pts.is_empty() {
                    let mut s = variant_series(
                        p,
                        i,
                        format!("{} phase (analytic)", v.name),
                        pts,
                        Dash::Dotted,
                        0.9,
                    );
                    s.marker = None;
                    phase.series.push(s);
                }
            }
            if view.alg2
                && let Some(n) = res.noise.as_deref().and_then(|n| corner_outcome(view, n))
            {
                let c = &n.alg2;
                if let Some(s) = overlay(&c.f_hz, &c.gain[o], "Algorithm 2", Dash::Dashed, 0.8) {
                    any_alg2 = true;
                    gain.series.push(stale_if(s, res.noise_stale));
                }
            }
        }
        f.panels.push(gain);
        if view.phase {
            f.panels.push(phase);
        }
    }
    // A half car's pitch acceleration, under the comfort panels.
    if outs.contains(&1) {
        pitch_fr_panels(&mut f, p, r, view, &shown, &mut any_analytic);
    }
    f.legend = shown
        .iter()
        .map(|&i| variant_entry(p, i, Dash::Solid))
        .collect();
    if any_alg2 {
        f.legend.push(key_entry(
            "Algorithm 2 (white noise)",
            Dash::Dashed,
            GREY,
            None,
        ));
    }
    if any_analytic {
        f.legend.push(key_entry(
            "analytic (linear passive)",
            Dash::Dotted,
            GREY,
            None,
        ));
    }
    f
}

/// The pitch acceleration's gain (and phase) panels of the half-car variants drawn, when
/// there are any: Algorithm 1 with markers, the analytic response dotted.
fn pitch_fr_panels(
    f: &mut Figure,
    p: &Project,
    r: &RunResults,
    view: &FigureView,
    shown: &[usize],
    any_analytic: &mut bool,
) {
    let est = p.settings.estimator;
    let halves: Vec<usize> = shown
        .iter()
        .copied()
        .filter(|&i| r.variants[i].alg1_half.is_some())
        .collect();
    if halves.is_empty() {
        return;
    }
    let mut gain = Panel::new(
        "Pitch acceleration",
        Axis::log("frequency [Hz]"),
        Axis::linear(if view.db {
            "|θ̈/zr|² [dB]"
        } else {
            "|θ̈/zr| [rad/s²/m]"
        }),
    );
    let mut phase = Panel::new(
        "Phase of θ̈/zr",
        Axis::log("frequency [Hz]"),
        Axis::linear("phase of θ̈/zr [°]"),
    );
    phase.weight = 0.6;
    for &i in &halves {
        let v = &p.variants[i];
        let res = &r.variants[i];
        let (Some(points), Some(extra)) = (&res.alg1, &res.alg1_half) else {
            continue;
        };
        let pts: Vec<[f64; 2]> = points
            .iter()
            .zip(extra)
            .filter(|(q, _)| q.f_hz > 0.0)
            .filter_map(|(q, x)| gain_y(x.pitch_gain(est), view.db).map(|y| [q.f_hz, y]))
            .collect();
        if !pts.is_empty() {
            let s = variant_series(p, i, v.name.clone(), pts, Dash::Solid, 1.1);
            gain.series.push(stale_if(s, res.alg1_stale));
        }
        let kept: Vec<(f64, f64)> = points
            .iter()
            .zip(extra)
            .filter(|(q, x)| q.f_hz > 0.0 && x.pitch[2].is_finite())
            .map(|(q, x)| (q.f_hz, x.pitch[2].to_degrees()))
            .collect();
        let deg = unwrapped_deg(kept.iter().map(|k| k.1));
        let pts: Vec<[f64; 2]> = kept.iter().zip(deg).map(|(k, d)| [k.0, d]).collect();
        if !pts.is_empty() {
            let s = variant_series(p, i, format!("{} phase", v.name), pts, Dash::Solid, 1.1);
            phase.series.push(stale_if(s, res.alg1_stale));
        }
        if view.analytic
            && let Some(h) = res.linear.as_ref().and_then(|l| l.half_response.as_ref())
        {
            let a = &h[1];
            let pts: Vec<[f64; 2]> = a
                .f_hz
                .iter()
                .zip(&a.gain[1])
                .filter(|(f, _)| **f > 0.0)
                .filter_map(|(f, g)| gain_y(*g, view.db).map(|y| [*f, y]))
                .collect();
            if !pts.is_empty() {
                *any_analytic = true;
                gain.series.push(Series {
                    marker: None,
                    ..variant_series(
                        p,
                        i,
                        format!("{} (analytic)", v.name),
                        pts,
                        Dash::Dotted,
                        0.9,
                    )
                });
            }
        }
    }
    f.panels.push(gain);
    if view.phase {
        f.panels.push(phase);
    }
}

/// Display scale of a time signal: metres are shown in mm (as in the window).
fn display_scale(s: Signal) -> (f64, &'static str) {
    match s.unit() {
        "m" => (1e3, "mm"),
        u => (1.0, u),
    }
}

fn time(p: &Project, r: &RunResults, view: &FigureView, road: Option<RoadTest>) -> Figure {
    let shown = drawn(p, view);
    let tests: Vec<(usize, &analysis::TimeTest, bool)> = shown
        .iter()
        .filter_map(|&i| {
            let res = &r.variants[i];
            let (t, stale) = match road {
                None => res.bump.as_deref().map(|t| (t, res.bump_stale)),
                Some(t) => t.outcome(res).map(|(n, stale)| (&n.test, stale)),
            }?;
            let t = match road {
                None => corner_test(view, t)?,
                Some(test) => {
                    let (n, _) = test.outcome(res)?;
                    &corner_outcome(view, n)?.test
                }
            };
            Some((i, t, stale))
        })
        .collect();
    let (what, skip, duration) = match road {
        None => ("the bump".to_string(), 0.0, p.settings.bump.duration_s),
        Some(t) => (
            format!("{} ({})", t.name(p), t.road_label(p)),
            p.settings.noise.skip_s,
            p.settings.noise.duration_s,
        ),
    };
    let mut f = figure(
        match road {
            None => "Time response to the bump".to_string(),
            Some(t) => format!("Time response: {}", t.name(p)),
        },
        format!(
            "{}. Responses to {what}{}; road profile zr in grey{}.",
            project_label(p),
            if skip > 0.0 {
                format!(
                    ", {} s around the end of the skipped {} s transient (dashed line) of the {} s record",
                    num(5.0_f64.min(duration)),
                    num(skip),
                    num(duration)
                )
            } else {
                String::new()
            },
            half_car_note(p, view.corner)
        ),
    );
    // The window opens a broad-band road on the 5 s around the end of the transient.
    let x_range = match road {
        None => [0.0, duration],
        Some(_) => [(skip - 1.0).max(0.0), (skip + 4.0).min(duration)],
    };
    for (s, on) in Signal::ALL.iter().zip(view.time_signals) {
        if !on {
            continue;
        }
        let (scale, unit) = display_scale(*s);
        let mut panel = Panel::new(
            time_title(p, view, &shown, *s),
            Axis::linear("time [s]"),
            Axis::linear(format!("{} [{unit}]", signal_symbol(*s))),
        );
        panel.x.range = Some(x_range);
        if skip > 0.0 {
            panel.lines.push(RefLine {
                name: "end of the skipped transient".into(),
                horizontal: false,
                value: skip,
            });
        }
        for (k, (i, t, stale)) in tests.iter().enumerate() {
            if *s == Signal::Zr && k > 0 {
                break;
            }
            // The whole record: the axis range frames the part shown (a window pans over
            // the rest; a print figure clips to it).
            let ys = t.series.get(*s);
            let pts: Vec<[f64; 2]> = t
                .series
                .t_s
                .iter()
                .zip(ys)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| [*x, y * scale])
                .collect();
            if *s == Signal::Zr {
                panel
                    .series
                    .push(key_series("road zr", GREY, Dash::Solid, 0.9, None, pts));
            } else {
                let name = p.variants[*i].name.clone();
                let series = variant_series(p, *i, name, pts, Dash::Solid, 0.8);
                panel.series.push(stale_if(series, *stale));
            }
        }
        f.panels.push(panel);
    }
    // A half car's pitch acceleration.
    if view.time_pitch && tests.iter().any(|(_, t, _)| !t.series.pitch.is_empty()) {
        let mut panel = Panel::new(
            "pitch acceleration θ̈",
            Axis::linear("time [s]"),
            Axis::linear("θ̈ [rad/s²]"),
        );
        panel.x.range = Some(x_range);
        if skip > 0.0 {
            panel.lines.push(RefLine {
                name: "end of the skipped transient".into(),
                horizontal: false,
                value: skip,
            });
        }
        for (i, t, stale) in &tests {
            let pts: Vec<[f64; 2]> = t
                .series
                .t_s
                .iter()
                .zip(&t.series.pitch)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| [*x, *y])
                .collect();
            if !pts.is_empty() {
                let name = p.variants[*i].name.clone();
                let series = variant_series(p, *i, name, pts, Dash::Solid, 0.8);
                panel.series.push(stale_if(series, *stale));
            }
        }
        f.panels.push(panel);
    }
    // Stacked signals share the time axis: shorter panels.
    if f.panels.len() > 2 {
        f.panels.iter_mut().for_each(|q| q.weight = 0.7);
    }
    f.legend = tests
        .iter()
        .map(|(i, _, _)| variant_entry(p, *i, Dash::Solid))
        .collect();
    if view.time_signals[0] && !tests.is_empty() {
        f.legend
            .push(key_entry("road profile zr", Dash::Solid, GREY, None));
    }
    f.tables = time_tables(p, r, road, &tests);
    f
}

/// The tables of a time test: peak and RMS of each summary signal, the ISO 2631-1 comfort
/// figures of the weighted chassis acceleration with the comfort reactions, and the tire
/// load (with the time indexes against the reference on a broad-band road); one row per
/// variant drawn, four significant digits.
fn time_tables(
    p: &Project,
    r: &RunResults,
    road: Option<RoadTest>,
    tests: &[(usize, &analysis::TimeTest, bool)],
) -> Vec<Table> {
    use super::ticks::four_digits as d4;
    use analysis::timetest::SUMMARY_SIGNALS;
    if tests.is_empty() {
        return Vec::new();
    }
    let name = |i: usize| p.variants[i].name.clone();
    let mut peaks = Table {
        title: "Peak / RMS over the evaluated window".into(),
        header: vec!["variant".into()],
        ..Table::default()
    };
    for s in SUMMARY_SIGNALS {
        let (_, unit) = display_scale(s);
        peaks
            .header
            .push(format!("{} peak [{unit}]", signal_symbol(s)));
        peaks
            .header
            .push(format!("{} RMS [{unit}]", signal_symbol(s)));
    }
    peaks
        .header
        .extend(["min Fn [N]".into(), "airborne [%]".into()]);
    let w = p.settings.ride.weighting.id();
    let mut comfort = Table {
        title: format!("Ride: ISO 2631-1 comfort ({w})"),
        header: [
            "variant",
            "a_w [m/s²]",
            "crest",
            "MTVV [m/s²]",
            "VDV [m/s¹·⁷⁵]",
            "reaction (ISO 2631-1 annex C)",
        ]
        .map(String::from)
        .to_vec(),
        ..Table::default()
    };
    let threshold = num(100.0 * p.settings.ride.low_load_fraction);
    let mut tire = Table {
        title: "Tire load".into(),
        header: vec![
            "variant".into(),
            "tire load RMS / static [%]".into(),
            format!("load ≤ {threshold} % [% of time]"),
        ],
        ..Table::default()
    };
    if road.is_some() {
        tire.header.extend(["Jc [-]".into(), "Jrh [-]".into()]);
    }
    // A half car's pitch, with the ISO 2631-1 rotational weighting.
    let mut pitch = Table {
        title: "Half car: pitch acceleration (ISO 2631-1 We, rotational)".into(),
        header: ["variant", "θ̈ RMS [rad/s²]", "We·θ̈ RMS [rad/s²]"]
            .map(String::from)
            .to_vec(),
        ..Table::default()
    };
    for (i, t, _) in tests {
        let s = &t.summary;
        let mut row = vec![name(*i)];
        for (k, sig) in SUMMARY_SIGNALS.iter().enumerate() {
            let (scale, _) = display_scale(*sig);
            row.push(d4(s.peak[k] * scale));
            row.push(d4(s.rms[k] * scale));
        }
        row.push(d4(s.min_fn_n));
        row.push(d4(100.0 * s.lift_off_fraction()));
        peaks.rows.push(row);
        let c = &s.comfort;
        comfort.rows.push(vec![
            name(*i),
            d4(c.a_w),
            d4(c.crest),
            d4(c.mtvv),
            d4(c.vdv),
            analysis::weighting::reactions(c.a_w).join("; "),
        ]);
        let mut row = vec![
            name(*i),
            d4(100.0 * s.tire_load_rms_ratio),
            d4(100.0 * s.low_load_fraction()),
        ];
        if let Some(road) = road {
            let (jc, jrh) = road.time_indexes(&r.variants[*i]);
            row.extend([jc, jrh].map(|j| j.map_or("-".to_string(), d4)));
        }
        tire.rows.push(row);
        if let Some(pf) = &s.pitch {
            pitch
                .rows
                .push(vec![name(*i), d4(pf.rms_rad_s2), d4(pf.a_w_rad_s2)]);
        }
    }
    let mut out = vec![peaks, comfort, tire];
    if !pitch.rows.is_empty() {
        out.push(pitch);
    }
    out
}

/// Symbol of a signal for axis titles (as the window writes it).
pub fn signal_symbol(s: Signal) -> &'static str {
    match s {
        Signal::Zr => "zr",
        Signal::Z => "z",
        Signal::Zdd => "z̈",
        Signal::Zt => "zt",
        Signal::Zdeft => "zdeft",
        Signal::Zdef => "zdef",
        Signal::Force => "Fd",
        Signal::C => "c",
        Signal::Fn => "Fn",
    }
}

/// "0.842 m/s² RMS" or "3.51 mm RMS": the band RMS of `PSD_SIGNALS` entry `k` (deflections
/// in mm).
pub fn rms_text(k: usize, rms: f64) -> String {
    use analysis::timetest::PSD_SIGNALS;
    let (scale, unit) = match PSD_SIGNALS[k.min(PSD_SIGNALS.len() - 1)].2 {
        "m" => (1e3, "mm"),
        u => (1.0, u),
    };
    format!("{:.3} {unit} RMS", rms * scale)
}

fn spectra(p: &Project, r: &RunResults, view: &FigureView, test: RoadTest) -> Figure {
    use analysis::timetest::PSD_SIGNALS;
    let sig = view.spectra_signal.min(PSD_SIGNALS.len() - 1);
    let (_, label, unit) = PSD_SIGNALS[sig];
    let psd_unit = format!("{unit}²/Hz");
    let shown = drawn(p, view);
    let half_label;
    let label = if all_half(p, &shown) {
        // A half car's spectra are of its comfort acceleration and its reported corner.
        half_label = match sig {
            0 => fr_title(p, view, &shown, 1).to_lowercase() + " z̈",
            1 => format!(
                "weighted {} W·z̈",
                fr_title(p, view, &shown, 1).to_lowercase()
            ),
            2 => fr_title(p, view, &shown, 2).to_lowercase() + " zdeft",
            _ => fr_title(p, view, &shown, 3).to_lowercase() + " zdef",
        };
        half_label.as_str()
    } else {
        label
    };
    let outcomes: Vec<(usize, &analysis::timetest::NoiseOutcome, bool)> = shown
        .iter()
        .filter_map(|&i| {
            let (o, stale) = test.outcome(&r.variants[i])?;
            Some((i, corner_outcome(view, o)?, stale))
        })
        .collect();
    let n = &p.settings.noise;
    let mut f = figure(
        format!("Response spectra: {}", test.name(p)),
        format!(
            "{}. One-sided Welch PSD of the {label} (Hann, 50 % overlap, {} Hz resolution) over the {} s after the {} s transient of {}{}.",
            project_label(p),
            num(n.welch_resolution_hz),
            num(n.duration_s - n.skip_s),
            num(n.skip_s),
            test.road_label(p),
            if view.spectra_road {
                "; the road's height PSD [m²/Hz] dashed grey"
            } else {
                ""
            }
        ) + &match test {
            suspension_engine::pipeline::RoadTest::Iso(j) => {
                suspension_engine::output::road_class_fit(p, r, j)
                    .map(|(fit, _)| {
                        format!(
                            " The road is fitted ISO 8608 class {} (Gd(n0) = {}·10⁻⁶ m³, w = {}).",
                            fit.class,
                            num((fit.gd_n0_m3 * 1e7).round() / 10.0),
                            num((fit.waviness * 100.0).round() / 100.0)
                        )
                    })
                    .unwrap_or_default()
            }
            _ => String::new(),
        },
    );
    let mut panel = Panel::new(
        label,
        Axis::log("frequency [Hz]"),
        Axis::log(format!("PSD [{psd_unit}]")),
    );
    if view.spectra_road
        && let Some((_, o, _)) = outcomes.first()
    {
        panel.series.push(key_series(
            "road zr [m²/Hz]",
            GREY,
            Dash::Dashed,
            0.8,
            None,
            o.psd
                .f_hz
                .iter()
                .zip(&o.psd.road)
                .map(|(f, y)| [*f, *y])
                .collect(),
        ));
    }
    for (i, o, stale) in &outcomes {
        let pts: Vec<[f64; 2]> = o
            .psd
            .f_hz
            .iter()
            .zip(&o.psd.psd[sig])
            .map(|(f, y)| [*f, *y])
            .collect();
        let name = p.variants[*i].name.clone();
        let series = variant_series(p, *i, name, pts, Dash::Solid, 0.9);
        panel.series.push(stale_if(series, *stale));
    }
    f.panels.push(panel);
    // Each variant's band RMS beside its name.
    f.legend = outcomes
        .iter()
        .map(|(i, o, _)| LegendEntry {
            name: format!(
                "{} — {}",
                p.variants[*i].name,
                rms_text(sig, o.psd.band_rms(sig))
            ),
            ..variant_entry(p, *i, Dash::Solid)
        })
        .collect();
    if view.spectra_road && !outcomes.is_empty() {
        f.legend
            .push(key_entry("road height PSD", Dash::Dashed, GREY, None));
    }
    f
}

fn indexes(p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let shown = drawn(p, view);
    let mut f = figure(
        "Normalised indexes",
        format!(
            "{}. Each index relative to the reference '{}' (below 1 is better): J̃c, J̃rh from Algorithm 1, Jc, Jrh from the random-road test; {}.",
            project_label(p),
            p.settings.reference,
            conventions(p)
        ),
    );
    let mut x = Axis::linear("index");
    x.categories = strings(&INDEX_NAMES);
    let mut panel = Panel::new("", x, Axis::linear("index / reference [-]"));
    let slots = shown.len().max(1);
    for (slot, &i) in shown.iter().enumerate() {
        let ix = r.variants[i].indexes;
        for (k, v) in [
            ix.jt_comfort,
            ix.jt_roadholding,
            ix.j_comfort,
            ix.j_roadholding,
        ]
        .into_iter()
        .enumerate()
        {
            if let Some(v) = v {
                panel.bars.push(Bar {
                    category: k,
                    slot,
                    slots,
                    value: v,
                    colour: p.variants[i].color,
                    marker: Some(Marker::of_variant(i)),
                    variant: Some(i),
                    name: format!("{}: {}", p.variants[i].name, INDEX_NAMES[k]),
                    stale: r.variants[i].indexes_stale,
                });
            }
        }
    }
    panel.lines.push(RefLine {
        name: "reference = 1".into(),
        horizontal: true,
        value: 1.0,
    });
    // The window always shows 0 and 1.2.
    panel.series.push(key_series(
        String::new(),
        BLACK,
        Dash::None,
        0.0,
        None,
        vec![[0.0, 0.0], [0.0, 1.2]],
    ));
    f.panels.push(panel);
    f.legend = shown
        .iter()
        .map(|&i| {
            let mut e = variant_entry(p, i, Dash::None);
            e.marker = Some(Marker::of_variant(i));
            e
        })
        .collect();
    f.legend
        .push(key_entry("reference = 1", Dash::Dashed, BLACK, None));
    f.tables = index_tables(p, r, &shown);
    f
}

/// The indexes as a table (four significant digits), and with an optimal bound the
/// variants' and the named bounds' `Jc, Jrh` on the bound's road and window.
/// A row of indexes after the variant's name, four significant digits (`-` when missing),
/// each below 1 marked better.
fn index_row(t: &mut Table, name: &str, values: &[Option<f64>]) {
    let row = t.rows.len();
    t.better.extend(
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_some_and(|v| v < 1.0))
            .map(|(c, _)| (row, c + 1)),
    );
    t.rows.push(
        std::iter::once(name.to_string())
            .chain(
                values
                    .iter()
                    .map(|x| x.map_or("-".to_string(), super::ticks::four_digits)),
            )
            .collect(),
    );
}

fn index_tables(p: &Project, r: &RunResults, shown: &[usize]) -> Vec<Table> {
    use super::ticks::four_digits as d4;
    let mut t = Table {
        title: format!(
            "Indexes against '{}' (below 1 is better)",
            p.settings.reference
        ),
        header: std::iter::once("variant".to_string())
            .chain(INDEX_NAMES.iter().map(|s| s.to_string()))
            .collect(),
        ..Table::default()
    };
    for &i in shown {
        let ix = r.variants[i].indexes;
        let values = [
            ix.jt_comfort,
            ix.jt_roadholding,
            ix.j_comfort,
            ix.j_roadholding,
        ];
        index_row(&mut t, &p.variants[i].name, &values);
    }
    let mut out = vec![t];
    // A half car's road holding of each axle and of both together.
    let halves: Vec<(usize, suspension_engine::pipeline::AxleIndexes)> = shown
        .iter()
        .filter_map(|&i| r.variants[i].half_roadholding.map(|x| (i, x)))
        .collect();
    if !halves.is_empty() {
        let mut h = Table {
            title: format!(
                "Road holding per axle against '{}' (both: the two tires summed)",
                p.settings.reference
            ),
            header: [
                "variant",
                "J̃rh front",
                "J̃rh rear",
                "J̃rh both",
                "Jrh front",
                "Jrh rear",
                "Jrh both",
            ]
            .map(String::from)
            .to_vec(),
            ..Table::default()
        };
        for (i, x) in halves {
            let values: Vec<Option<f64>> = x.frequency.into_iter().chain(x.time).collect();
            index_row(&mut h, &p.variants[i].name, &values);
        }
        out.push(h);
    }
    if let Some(plane) = &r.bound {
        let mut b = Table {
            title: format!(
                "On the optimal bound's road: {}, window {}–{} s (the bounds are non-causal: limits, not controllers)",
                plane.test,
                num(plane.window_s.0),
                num(plane.window_s.1)
            ),
            header: ["", "Jc (time)", "Jrh (time)"].map(String::from).to_vec(),
            ..Table::default()
        };
        for &i in shown {
            if let Some(q) = plane.variants.get(i).copied().flatten() {
                b.rows.push(vec![
                    p.variants[i].name.clone(),
                    d4(q.j_comfort),
                    d4(q.j_roadholding),
                ]);
            }
        }
        for (w, name) in analysis::bound::NAMED {
            b.rows.push(match plane.named(w) {
                Some(q) => vec![name.to_string(), d4(q.j_comfort), d4(q.j_roadholding)],
                None => vec![name.to_string(), "not computed yet".into(), String::new()],
            });
        }
        out.push(b);
    }
    out
}

/// Each one-parameter study of a drawn variant as its family on the plane: name, colour,
/// points in parameter order, best point.
type Family = (String, [u8; 3], Vec<[f64; 2]>, Option<[f64; 2]>);

fn families(p: &Project, r: &RunResults, shown: &[usize]) -> Vec<Family> {
    r.studies
        .iter()
        .filter(|st| st.axes.len() == 1)
        .filter_map(|st| {
            let vi = p.variants.iter().position(|v| v.name == st.variant)?;
            if !shown.contains(&vi) {
                return None;
            }
            let at = |i: usize| {
                let x = &st.points.get(i)?.indexes;
                Some([x.jt_comfort?, x.jt_roadholding?])
            };
            let pts: Vec<[f64; 2]> = (0..st.points.len()).filter_map(at).collect();
            (!pts.is_empty()).then(|| {
                (
                    format!("study: {}", st.name),
                    p.variants[vi].color,
                    pts,
                    st.best.and_then(at),
                )
            })
        })
        .collect()
}

/// The passive sweep on a plane (black, small dots) and its legend entry.
/// The passive sweep `(point, c)` on a plane: the points within [`near`] of `others`, each
/// labelled with its damping.
fn passive_sweep(
    panel: &mut Panel,
    legend: &mut Vec<LegendEntry>,
    sweep: Vec<([f64; 2], f64)>,
    others: &[[f64; 2]],
) {
    let (name, marker) = ("passive sweep", Marker::Circle);
    let (x_max, y_max) = near_limits(others);
    let kept: Vec<([f64; 2], f64)> = sweep
        .into_iter()
        .filter(|(q, _)| q[0] <= x_max && q[1] <= y_max)
        .collect();
    if kept.is_empty() {
        return;
    }
    let mut s = key_series(
        name,
        BLACK,
        Dash::Solid,
        0.9,
        Some((marker, 1.2)),
        kept.iter().map(|k| k.0).collect(),
    );
    s.point_labels = kept
        .iter()
        .map(|(_, c)| format!("passive c = {} N·s/m", num(c.round())))
        .collect();
    panel.series.push(s);
    legend.push(key_entry(name, Dash::Solid, BLACK, Some(marker)));
}

/// The colour of the passive landmarks' diamonds.
const LANDMARK_GREY: [u8; 3] = [150, 150, 150];

/// Marker radius of a variant's point on a plane, pt.
const POINT_PT: f64 = 3.2;

fn plane_point(p: &Project, i: usize, x: f64, y: f64) -> Series {
    let mut s = variant_series(
        p,
        i,
        p.variants[i].name.clone(),
        vec![[x, y]],
        Dash::None,
        0.0,
    );
    s.marker_every = 1;
    s.marker_pt = POINT_PT;
    s
}

/// The part of a passive sweep worth drawing beside `points`: within 1.5 times their
/// extent (and the reference's 1) on both axes, so the variants are not squeezed into a
/// corner by a sweep that reaches far out.
fn near(sweep: Vec<[f64; 2]>, points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let (x_max, y_max) = near_limits(points);
    sweep
        .into_iter()
        .filter(|q| q[0] <= x_max && q[1] <= y_max)
        .collect()
}

/// The largest x and y [`near`] keeps beside `points`.
fn near_limits(points: &[[f64; 2]]) -> (f64, f64) {
    let (x_max, y_max) = points
        .iter()
        .fold((1.0_f64, 1.0_f64), |(x, y), q| (x.max(q[0]), y.max(q[1])));
    (1.5 * x_max, 1.5 * y_max)
}

fn tradeoff(p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let shown = drawn(p, view);
    let t = &p.settings.tradeoff;
    let mut f = figure(
        "Comfort / road-holding trade-off",
        format!(
            "{}. Passive damping swept from {} to {} N·s/m{} (black line, small dots), every variant as its marker{}; {}.",
            project_label(p),
            num(t.c_low),
            num(t.c_high),
            r.tradeoff
                .as_ref()
                .map_or(String::new(), |c| format!(" on '{}'", c.vehicle)),
            if view.families && r.studies.iter().any(|s| s.axes.len() == 1) {
                "; one-parameter studies as dashed families, the best point starred"
            } else {
                ""
            },
            conventions(p)
        ),
    );
    let mut panel = Panel::new(
        "",
        Axis::linear("comfort index J̃c [-]"),
        Axis::linear("road-holding index J̃rh [-]"),
    );
    let variant_pts: Vec<[f64; 2]> = shown
        .iter()
        .filter_map(|&i| {
            let ix = &r.variants[i].indexes;
            Some([ix.jt_comfort?, ix.jt_roadholding?])
        })
        .collect();
    if let Some(curve) = &r.tradeoff {
        let line: Vec<([f64; 2], f64)> = curve
            .line()
            .iter()
            .map(|q| ([q.jt_comfort, q.jt_roadholding], q.c))
            .collect();
        passive_sweep(&mut panel, &mut f.legend, line, &variant_pts);
        // The passive variants on the swept vehicle lie on the curve: a grey diamond behind
        // each one's own marker says so.
        let marks: Vec<[f64; 2]> = curve
            .landmarks
            .iter()
            .filter(|l| shown.iter().any(|&i| p.variants[i].name == l.name))
            .map(|l| [l.point.jt_comfort, l.point.jt_roadholding])
            .collect();
        if !marks.is_empty() {
            let name = "passive landmarks";
            let s = key_series(
                name,
                LANDMARK_GREY,
                Dash::None,
                0.0,
                Some((Marker::Diamond, 1.8 * POINT_PT)),
                marks,
            );
            panel.series.push(s);
            f.legend.push(key_entry(
                name,
                Dash::None,
                LANDMARK_GREY,
                Some(Marker::Diamond),
            ));
        }
    }
    if view.families {
        for (name, colour, pts, best) in families(p, r, &shown) {
            let pts = near(pts, &variant_pts);
            panel.series.push(key_series(
                name.clone(),
                colour,
                Dash::Dashed,
                0.8,
                None,
                pts,
            ));
            if let Some(b) = best {
                panel.series.push(key_series(
                    format!("{name} best"),
                    colour,
                    Dash::None,
                    0.0,
                    Some((Marker::Star, MARKER_PT)),
                    vec![b],
                ));
            }
            f.legend.push(key_entry(&name, Dash::Dashed, colour, None));
        }
    }
    for &i in &shown {
        let ix = &r.variants[i].indexes;
        if let (Some(x), Some(y)) = (ix.jt_comfort, ix.jt_roadholding) {
            let point = plane_point(p, i, x, y);
            panel
                .series
                .push(stale_if(point, r.variants[i].indexes_stale));
            panel.notes.push(Note {
                at: [x, y],
                text: p.variants[i].name.clone(),
                colour: p.variants[i].color,
            });
            f.legend.push(variant_entry(p, i, Dash::None));
        }
    }
    f.panels.push(panel);
    f
}

/// Seconds of the bound's window the damping figure shows from its start.
const BOUND_SHOWN_S: f64 = 2.0;

/// Colours of the named bounds (comfort, balanced, road holding), in `NAMED` order.
const NAMED_COLOURS: [[u8; 3]; 3] = [[31, 119, 180], BLACK, [214, 39, 40]];

/// Owned copies of a table's column names.
fn strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// The figure of a project run without an optimal bound.
fn no_bound(p: &Project, title: &str) -> Figure {
    figure(title, format!("{}: no optimal bound.", project_label(p)))
}

/// The optimal bound's damping c(t) between c_min and c_max, the road and the suspension
/// deflection's velocity of the named bounds `view.bound_named` picks, over the bound's
/// window; and every weight's optimisation as a table (iterations, convergence, share at
/// the bounds, cost), so a real limit can be told from an optimiser that stopped.
fn bound_damping(p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let Some(plane) = &r.bound else {
        return no_bound(p, "Optimal bound");
    };
    let mut f = figure(
        "Optimal bound: damping against time",
        format!(
            "{}. The non-causal optimal damping c(t) in [{}, {}] N·s/m (of '{}') on the {}, window {}–{} s, with the road known in advance: the road zr, the suspension deflection velocity żdef = ż − żt it acts on, and every weight's optimisation (w on Jc; iterations, whether the stopping rule was met, the share of the window at c_min or c_max, the cost w·Jc + (1 − w)·Jrh against the reference '{}').",
            project_label(p),
            num(plane.c_min),
            num(plane.c_max),
            plane.bound_variant,
            plane.test,
            num(plane.window_s.0),
            num(plane.window_s.1),
            p.settings.reference,
        ),
    );
    let mut damping = Panel::new(
        "",
        Axis::linear("time [s]"),
        Axis::linear("damping c [N·s/m]"),
    );
    let mut road = Panel::new("", Axis::linear("time [s]"), Axis::linear("road zr [mm]"));
    let mut rate = Panel::new(
        "",
        Axis::linear("time [s]"),
        Axis::linear("deflection velocity żdef [m/s]"),
    );
    road.weight = 0.6;
    rate.weight = 0.7;
    for (name, value) in [("c_min", plane.c_min), ("c_max", plane.c_max)] {
        damping.lines.push(RefLine {
            name: name.into(),
            horizontal: true,
            value,
        });
    }
    let mut road_drawn = false;
    for (k, (w, name)) in analysis::bound::NAMED.iter().enumerate() {
        if !view.bound_named[k] {
            continue;
        }
        let Some(trace) = plane.named(*w).and_then(|b| b.trace.clone()) else {
            continue;
        };
        let colour = NAMED_COLOURS[k];
        // c holds over each step: drawn as steps.
        let mut steps = Vec::with_capacity(2 * trace.c.len());
        for (i, (&t, &c)) in trace.t_s.iter().zip(&trace.c).enumerate() {
            steps.push([t, c]);
            if let Some(&next) = trace.t_s.get(i + 1) {
                steps.push([next, c]);
            }
        }
        damping
            .series
            .push(key_series(*name, colour, Dash::Solid, 0.8, None, steps));
        rate.series.push(key_series(
            *name,
            colour,
            Dash::Solid,
            0.8,
            None,
            trace
                .t_s
                .iter()
                .zip(&trace.zdef_dot_m_s)
                .map(|(&t, &v)| [t, v])
                .collect(),
        ));
        f.legend.push(key_entry(name, Dash::Solid, colour, None));
        if !road_drawn {
            road_drawn = true;
            road.series.push(key_series(
                "road zr",
                [110, 110, 110],
                Dash::Solid,
                0.8,
                None,
                trace
                    .t_s
                    .iter()
                    .zip(&trace.zr_m)
                    .map(|(&t, &z)| [t, 1e3 * z])
                    .collect(),
            ));
        }
    }
    // A damping that switches many times a second reads only over a few seconds: the
    // first two of the window are shown (the window's view zooms anywhere).
    let shown = [
        plane.window_s.0,
        (plane.window_s.0 + BOUND_SHOWN_S).min(plane.window_s.1),
    ];
    let margin = 0.05 * (plane.c_max - plane.c_min);
    damping.y.range = Some([plane.c_min - margin, plane.c_max + margin]);
    for panel in [&mut damping, &mut road, &mut rate] {
        panel.x.range = Some(shown);
    }
    f.caption.push_str(&format!(
        " Shown: {}–{} s of the window.",
        num(shown[0]),
        num(shown[1])
    ));
    f.panels = vec![damping, road, rate];
    let mut table = Table {
        title: format!(
            "Every weight's optimisation ({} of {} computed)",
            plane.bound.len(),
            plane.weights
        ),
        header: strings(&[
            "w",
            "bound",
            "Jc",
            "Jrh",
            "cost",
            "iterations",
            "converged",
            "at c_min or c_max",
        ]),
        ..Table::default()
    };
    for (row, b) in plane.bound.iter().enumerate() {
        if !b.converged {
            table.bold.push((row, 6));
        }
        table.rows.push(vec![
            format!("{:.2}", b.weight),
            analysis::bound::name_of(b.weight)
                .map(|n| {
                    n.trim_start_matches("optimal bound ")
                        .trim_matches(['(', ')'])
                        .to_string()
                })
                .unwrap_or_default(),
            cell(b.j_comfort, 4),
            cell(b.j_roadholding, 4),
            cell(b.cost, 4),
            b.iterations.to_string(),
            if b.converged {
                "yes"
            } else {
                "no: iteration limit"
            }
            .into(),
            format!("{:.1} %", 100.0 * b.at_bounds),
        ]);
    }
    f.tables.push(table);
    f
}

fn time_plane(p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let shown = drawn(p, view);
    let Some(plane) = &r.bound else {
        return no_bound(p, "Time-index plane");
    };
    let mut f = figure(
        "Time-index plane and the optimal bound",
        format!(
            "{}. Jc, Jrh on the {}, window {}–{} s, against the reference '{}'. Optimal bound: the best c(t) in [{}, {}] N·s/m for w·Jc + (1 − w)·Jrh with the road known in advance (non-causal), its frontier dashed; passive sweep in black.",
            project_label(p),
            plane.test,
            num(plane.window_s.0),
            num(plane.window_s.1),
            p.settings.reference,
            num(plane.c_min),
            num(plane.c_max),
        ),
    );
    let mut panel = Panel::new(
        "",
        Axis::linear("comfort index Jc (time) [-]"),
        Axis::linear("road-holding index Jrh (time) [-]"),
    );
    let frontier: Vec<[f64; 2]> = plane
        .bound
        .iter()
        .map(|b| [b.j_comfort, b.j_roadholding])
        .collect();
    let mut pts: Vec<[f64; 2]> = shown
        .iter()
        .filter_map(|&i| plane.variants.get(i).copied().flatten())
        .map(|q| [q.j_comfort, q.j_roadholding])
        .collect();
    pts.extend(frontier.iter().copied());
    let passive: Vec<([f64; 2], f64)> = plane
        .passive
        .iter()
        .map(|q| ([q.j_comfort, q.j_roadholding], q.c))
        .collect();
    passive_sweep(&mut panel, &mut f.legend, passive, &pts);
    if !frontier.is_empty() {
        panel.series.push(key_series(
            "optimal bound frontier (non-causal)",
            BLACK,
            Dash::Dashed,
            1.1,
            Some((Marker::Square, MARKER_PT)),
            frontier,
        ));
        f.legend.push(key_entry(
            "optimal bound frontier (non-causal)",
            Dash::Dashed,
            BLACK,
            Some(Marker::Square),
        ));
        for b in &plane.bound {
            if let Some(name) = analysis::bound::name_of(b.weight) {
                // The named bounds as points of their own (hover and legend name them).
                panel.series.push(key_series(
                    name,
                    BLACK,
                    Dash::None,
                    0.0,
                    Some((Marker::Star, POINT_PT)),
                    vec![[b.j_comfort, b.j_roadholding]],
                ));
                panel.notes.push(Note {
                    at: [b.j_comfort, b.j_roadholding],
                    text: name.to_string(),
                    colour: BLACK,
                });
            }
        }
    }
    for &i in &shown {
        if let Some(q) = plane.variants.get(i).copied().flatten() {
            panel
                .series
                .push(plane_point(p, i, q.j_comfort, q.j_roadholding));
            panel.notes.push(Note {
                at: [q.j_comfort, q.j_roadholding],
                text: p.variants[i].name.clone(),
                colour: p.variants[i].color,
            });
            f.legend.push(variant_entry(p, i, Dash::None));
        }
    }
    f.panels.push(panel);
    f
}

/// A number as the tables write it: `-` when not finite.
fn cell(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        "-".into()
    }
}

fn checks(p: &Project, r: &RunResults) -> Figure {
    let mut f = figure(
        "Specification checks",
        format!(
            "{}. Checks of the chapter's section 4.1 (comfort peak from Algorithm 1, tire contact and stroke from the time tests). Margin: how far a check passes (positive) or fails (negative). Failures in bold.",
            project_label(p)
        ),
    );
    let mut t = Table {
        header: strings(&[
            "variant",
            "check",
            "measured",
            "limit",
            "unit",
            "margin",
            "result",
            "what is measured",
        ]),
        ..Table::default()
    };
    for (i, v) in p.variants.iter().enumerate() {
        let list = &r.variants[i].checks;
        if list.is_empty() {
            t.rows.push(vec![
                v.name.clone(),
                "not run".into(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                "needs Algorithm 1 or the time tests".into(),
            ]);
            continue;
        }
        for (k, c) in list.iter().enumerate() {
            let result = if !c.applicable {
                "n/a"
            } else if c.pass {
                "pass"
            } else {
                "FAIL"
            };
            if c.applicable && !c.pass {
                let row = t.rows.len();
                t.bold.extend([(row, 5), (row, 6)]);
            }
            t.rows.push(vec![
                if k == 0 {
                    v.name.clone()
                } else {
                    String::new()
                },
                c.name.to_string(),
                cell(c.value, 4),
                cell(c.limit, 4),
                c.unit.to_string(),
                if c.margin.is_finite() {
                    format!("{:+.1} %", 100.0 * c.margin)
                } else {
                    "-".into()
                },
                result.to_string(),
                c.description.clone(),
            ]);
        }
    }
    f.tables.push(t);
    f
}

/// Columns of the modes table (the window's Modes tab has the same).
pub const MODES_HEADER: [&str; 7] = [
    "variant",
    "at",
    "c [N·s/m]",
    "body f_n [Hz]",
    "body ζ [-]",
    "wheel-hop f_n [Hz]",
    "wheel-hop ζ [-]",
];

fn modes(p: &Project, r: &RunResults) -> Figure {
    let any_half = p.vehicles.iter().any(|v| v.half().is_some());
    let mut f = figure(
        if any_half {
            "Modes of the linear models"
        } else {
            "Modes of the linear quarter car"
        },
        format!(
            "{}. Body and wheel-hop modes at a constant damping (a passive variant at its c, a semi-active one at c_min and c_max), from the eigenvalues of the state matrix; f_n = |λ|/2π.",
            project_label(p)
        ),
    );
    let mut t = Table {
        header: strings(&MODES_HEADER),
        ..Table::default()
    };
    for (i, v) in p.variants.iter().enumerate() {
        let Some(lin) = r.variants.get(i).and_then(|x| x.linear.clone()) else {
            continue;
        };
        for (k, (at, m)) in lin.modes.iter().enumerate() {
            t.rows.push(vec![
                if k == 0 {
                    v.name.clone()
                } else {
                    String::new()
                },
                at.to_string(),
                cell(m.c, 0),
                cell(m.body.f_n_hz, 3),
                cell(m.body.zeta, 3),
                cell(m.wheel_hop.f_n_hz, 2),
                cell(m.wheel_hop.zeta, 3),
            ]);
        }
    }
    f.tables.push(t);
    // A half car's four modes: heave and pitch with the node (where the body does not
    // move), both wheel hops.
    let mut h = Table {
        title:
            "Half cars: heave, pitch (node ahead of the centre of gravity, m) and both wheel hops"
                .into(),
        header: [
            "variant",
            "at",
            "heave f_n [Hz]",
            "ζ",
            "node [m]",
            "pitch f_n [Hz]",
            "ζ",
            "node [m]",
            "front hop [Hz]",
            "ζ",
            "rear hop [Hz]",
            "ζ",
        ]
        .map(String::from)
        .to_vec(),
        ..Table::default()
    };
    for (i, v) in p.variants.iter().enumerate() {
        let Some(lin) = r.variants.get(i).and_then(|x| x.linear.clone()) else {
            continue;
        };
        for (k, (at, ms)) in lin.half_modes.iter().enumerate() {
            use suspension_engine::halfcar::{FRONT, HalfModeKind, REAR};
            let find = |kind| ms.iter().find(|m| m.kind == kind);
            let mut row = vec![
                if k == 0 {
                    v.name.clone()
                } else {
                    String::new()
                },
                at.to_string(),
            ];
            for kind in [HalfModeKind::Heave, HalfModeKind::Pitch] {
                let m = find(kind);
                row.push(m.map_or("-".into(), |m| cell(m.f_n_hz, 3)));
                row.push(m.map_or("-".into(), |m| cell(m.zeta, 3)));
                row.push(
                    m.and_then(|m| m.node_x_m)
                        .map_or("none".into(), |x| cell(x, 2)),
                );
            }
            for kind in [HalfModeKind::WheelHop(FRONT), HalfModeKind::WheelHop(REAR)] {
                let m = find(kind);
                row.push(m.map_or("-".into(), |m| cell(m.f_n_hz, 2)));
                row.push(m.map_or("-".into(), |m| cell(m.zeta, 3)));
            }
            h.rows.push(row);
        }
    }
    if !h.rows.is_empty() {
        f.caption.push_str(
            " A half car's modes are also listed with the body's node; its row above is the heave mode and the front hop.",
        );
        f.tables.push(h);
    }
    f
}

/// Index `k` (0 J̃c, 1 J̃rh, 2 score, 3 Jc, 4 Jrh) of study point `i`.
pub fn study_value(
    st: &suspension_engine::pipeline::StudyResults,
    i: usize,
    k: usize,
) -> Option<f64> {
    let x = &st.points.get(i)?.indexes;
    match k {
        0 => x.jt_comfort,
        1 => x.jt_roadholding,
        2 => st.score(i),
        3 => x.j_comfort,
        _ => x.j_roadholding,
    }
}

/// The study indexes, as the Studies tab names them.
pub const STUDY_INDEX_NAMES: [&str; 5] = ["J̃c", "J̃rh", "score", "Jc", "Jrh"];
const STUDY_COLOURS: [[u8; 3]; 5] = [
    [31, 119, 180],
    [214, 39, 40],
    [0, 0, 0],
    [44, 160, 44],
    [148, 103, 189],
];

fn study(p: &Project, r: &RunResults, view: &FigureView, k: usize) -> Figure {
    let Some(st) = r.studies.get(k) else {
        return figure(
            "Parameter study",
            format!("{}: no study {}.", project_label(p), k + 1),
        );
    };
    let axis = |a: usize| {
        let Some(q) = st.parameters.get(a) else {
            return (Axis::linear("parameter"), 1.0);
        };
        let s = q.field.spec();
        let unit = if s.shown_unit.is_empty() {
            "-"
        } else {
            s.shown_unit
        };
        let label = format!("{} ({}) [{unit}]", s.label, q.path());
        let ax = if st.log.get(a).copied().unwrap_or(false) {
            Axis::log(label)
        } else {
            Axis::linear(label)
        };
        (ax, s.scale)
    };
    let score = format!(
        "score = {}·J̃c + {}·J̃rh",
        num(st.comfort_weight),
        num(1.0 - st.comfort_weight)
    );
    let mut f = figure(
        format!("Parameter study '{}' of '{}'", st.name, st.variant),
        format!(
            "{}. Indexes against the reference '{}' (1, dashed) at each point; {score}; the best point starred; {}.",
            project_label(p),
            p.settings.reference,
            conventions(p)
        ),
    );
    let (x, xs) = axis(0);
    if st.axes.len() == 1 {
        let mut panel = Panel::new("", x, Axis::linear("index against the reference [-]"));
        panel.lines.push(RefLine {
            name: "reference".into(),
            horizontal: true,
            value: 1.0,
        });
        let mut kinds = vec![0, 1, 2];
        if st.time_indexes {
            kinds.extend([3, 4]);
        }
        for (m, &ki) in kinds.iter().enumerate() {
            let pts: Vec<[f64; 2]> = (0..st.points.len())
                .filter_map(|i| {
                    let v = st.points[i].values.first()? * xs;
                    Some([v, study_value(st, i, ki)?])
                })
                .collect();
            let name = if ki == 2 {
                score.clone()
            } else {
                STUDY_INDEX_NAMES[ki].to_string()
            };
            let dash = if ki == 2 { Dash::Dashed } else { Dash::Solid };
            let marker = Marker::ALL[m % Marker::ALL.len()];
            panel.series.push(key_series(
                name.clone(),
                STUDY_COLOURS[ki],
                dash,
                1.0,
                Some((marker, MARKER_PT)),
                pts,
            ));
            f.legend
                .push(key_entry(&name, dash, STUDY_COLOURS[ki], Some(marker)));
        }
        if let Some(b) = st.best
            && let (Some(v), Some(y)) = (st.points[b].values.first(), study_value(st, b, 2))
        {
            panel.series.push(key_series(
                "best point",
                BLACK,
                Dash::None,
                0.0,
                Some((Marker::Star, MARKER_PT)),
                vec![[v * xs, y]],
            ));
            f.legend.push(key_entry(
                "best point",
                Dash::None,
                BLACK,
                Some(Marker::Star),
            ));
        }
        f.panels.push(panel);
        return f;
    }
    // Two parameters: a heat map of the chosen index, cells between the axis midpoints.
    let (y, ys) = axis(1);
    let ki = view.study_index.min(4);
    let edges = |vals: &[f64], scale: f64, log: bool| -> Vec<f64> {
        let v: Vec<f64> = vals.iter().map(|x| x * scale).collect();
        let mid = |a: f64, b: f64| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
        let mut e = Vec::with_capacity(v.len() + 1);
        match v.len() {
            0 => {}
            1 => {
                let d = if v[0] == 0.0 { 0.5 } else { 0.1 * v[0].abs() };
                e.extend([v[0] - d, v[0] + d]);
            }
            n => {
                let first = if log {
                    v[0] * v[0] / v[1]
                } else {
                    2.0 * v[0] - v[1]
                };
                let last = if log {
                    v[n - 1] * v[n - 1] / v[n - 2]
                } else {
                    2.0 * v[n - 1] - v[n - 2]
                };
                e.push(mid(first, v[0]));
                for w in v.windows(2) {
                    e.push(mid(w[0], w[1]));
                }
                e.push(mid(v[n - 1], last));
            }
        }
        e
    };
    let ex = edges(&st.axes[0], xs, st.log.first().copied().unwrap_or(false));
    let ey = edges(&st.axes[1], ys, st.log.get(1).copied().unwrap_or(false));
    let mut cells = Vec::new();
    let (mut lo, mut hi) = (1.0_f64, 1.0_f64);
    for (i, pt) in st.points.iter().enumerate() {
        let (Some(&a), Some(&b)) = (pt.at.first(), pt.at.get(1)) else {
            continue;
        };
        let Some(v) = study_value(st, i, ki) else {
            continue;
        };
        if a + 1 >= ex.len() || b + 1 >= ey.len() {
            continue;
        }
        lo = lo.min(v);
        hi = hi.max(v);
        cells.push(Cell {
            x: [ex[a], ex[a + 1]],
            y: [ey[b], ey[b + 1]],
            value: v,
        });
    }
    let mut panel = Panel::new(STUDY_INDEX_NAMES[ki], x, y);
    panel.heat = Some(HeatMap {
        cells,
        centre: 1.0,
        range: [lo, hi],
        label: if ki == 2 {
            "score".into()
        } else {
            STUDY_INDEX_NAMES[ki].to_string()
        },
    });
    if let Some(b) = st.best
        && let (Some(a), Some(c)) = (st.points[b].values.first(), st.points[b].values.get(1))
    {
        panel.series.push(key_series(
            "best point",
            BLACK,
            Dash::None,
            0.0,
            Some((Marker::Star, MARKER_PT)),
            vec![[a * xs, c * ys]],
        ));
        f.legend.push(key_entry(
            "best point (lowest score)",
            Dash::None,
            BLACK,
            Some(Marker::Star),
        ));
    }
    f.caption = format!(
        "{}. {} against the reference '{}' over the {} × {} grid (blue below 1, red above, white at 1); {score}; the best point starred; {}.",
        project_label(p),
        if ki == 2 {
            "The score"
        } else {
            STUDY_INDEX_NAMES[ki]
        },
        p.settings.reference,
        st.axes[0].len(),
        st.axes[1].len(),
        conventions(p)
    );
    f.panels.push(panel);
    f
}

/// Colours of the four loop curves (0 V to v_max), light to dark.
const LOOP_COLOURS: [[u8; 3]; 4] = [[90, 160, 220], [40, 110, 190], [200, 90, 30], [120, 30, 20]];

fn loops(p: &Project, r: &RunResults, view: &FigureView) -> Figure {
    let mr_variant = view
        .loops_variant
        .as_ref()
        .and_then(|n| p.variant(n))
        .or_else(|| {
            p.variants
                .iter()
                .find(|v| !view.hidden.contains(&v.name) && v.damper.mr().is_some())
        })
        .or_else(|| p.variants.first());
    let Some(v) = mr_variant else {
        return figure("Damper loops", format!("{}: no variant.", project_label(p)));
    };
    let res = p
        .variants
        .iter()
        .position(|w| w.name == v.name)
        .and_then(|i| r.variants.get(i));
    let loops_stale = res.is_some_and(|res| res.loops_stale);
    let Some(loops) = res.and_then(|res| res.loops.as_deref()) else {
        return figure(
            format!("Damper loops of '{}'", v.name),
            format!("{}: the damper loops have not been run.", project_label(p)),
        );
    };
    let (f_hz, x_m) = (loops.f_hz, loops.amplitude_m);
    let mut f = figure(
        format!("Damper loops of '{}'", v.name),
        format!(
            "{}. Damper of '{}' ({}) driven by x = X·sin(2πft), f = {} Hz, X = {} mm: the last cycle after the start-up, force against velocity and against displacement.",
            project_label(p),
            v.name,
            loops.kind,
            num(f_hz),
            num(x_m * 1e3)
        ),
    );
    let mut fv = Panel::new(
        "Force against velocity",
        Axis::linear("velocity ẋ [m/s]"),
        Axis::linear("force F [N]"),
    );
    let mut fx = Panel::new(
        "Force against displacement",
        Axis::linear("displacement x [mm]"),
        Axis::linear("force F [N]"),
    );
    for (k, c) in loops.curves.iter().enumerate() {
        let colour = LOOP_COLOURS[k % LOOP_COLOURS.len()];
        let marker = Marker::ALL[k % Marker::ALL.len()];
        let close = |xs: &[f64], scale: f64| -> Vec<[f64; 2]> {
            let mut pts: Vec<[f64; 2]> = xs
                .iter()
                .zip(&c.lp.force)
                .map(|(x, y)| [x * scale, *y])
                .collect();
            if let Some(first) = pts.first().copied() {
                pts.push(first);
            }
            pts
        };
        let pts_v = close(&c.lp.x_dot, 1.0);
        let pts_x = close(&c.lp.x, 1e3);
        // "0.75 V — peak 912.3 N, ∮F dx 47.82 J"
        let name = format!(
            "{} — peak {} N, ∮F dx {} J",
            c.label,
            num(c.lp.peak_force),
            num(c.lp.energy_j)
        );
        for (panel, pts) in [(&mut fv, pts_v), (&mut fx, pts_x)] {
            panel.series.push(Series {
                name: name.clone(),
                variant: None,
                colour,
                dash: Dash::Solid,
                width_pt: 1.0,
                marker: Some(marker),
                marker_pt: MARKER_PT,
                marker_every: every(pts.len()),
                points: pts,
                stale: loops_stale,
                point_labels: Vec::new(),
            });
        }
        f.legend
            .push(key_entry(&name, Dash::Solid, colour, Some(marker)));
    }
    f.panels.push(fv);
    f.panels.push(fx);
    f
}
