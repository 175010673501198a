//! Time responses to the bump, the random road and the ISO 8608 roads: the chosen signals
//! stacked on one time axis, thinned to the plot's pixel columns for the range in view, the
//! peak/RMS table and the ISO 2631-1 comfort and tire-load table of every variant.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, road_test_selector, styled};
use suspension_engine::analysis::timetest::SUMMARY_SIGNALS;
use suspension_engine::analysis::weighting::reactions;
use suspension_engine::analysis::{Signal, TimeTest};
use suspension_engine::pipeline::RoadTest;
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// Which time test a tab shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Test {
    Bump,
    /// The random road or an ISO 8608 test.
    Road(RoadTest),
}

/// Display scale of a signal: metres are shown in mm.
pub fn display_scale(s: Signal) -> (f64, &'static str) {
    match s.unit() {
        "m" => (1e3, "mm"),
        u => (1.0, u),
    }
}

/// Symbol of a signal for axis titles.
pub fn symbol(s: Signal) -> &'static str {
    suspension_print::figure::signal_symbol(s)
}

/// The test result of variant `i` and whether it is stale.
fn test_of<'a>(cx: &ViewCtx<'a>, i: usize, which: Test) -> Option<(&'a TimeTest, bool)> {
    let r = cx.results.variants.get(i)?;
    match which {
        Test::Bump => r.bump.as_deref().map(|t| (t, r.bump_stale)),
        Test::Road(road) => road.outcome(r).map(|(n, st)| (&n.test, st)),
    }
}

/// The random-road tab: a road selector (the random road, each ISO test), then that test.
pub fn road_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let road = road_test_selector(ui, cx.project, &mut opts.time_road);
    time_tab(ui, cx, opts, Test::Road(road))
}

pub fn time_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView, which: Test) -> TabOutput {
    ui.horizontal_wrapped(|ui| {
        ui.label("Signals:");
        for (k, s) in Signal::ALL.iter().enumerate() {
            ui.toggle_value(&mut opts.time_signals[k], s.label())
                .on_hover_text(format!("unit: {}", s.unit()));
        }
    });
    let s = &cx.project.settings;
    let (skip, duration) = match which {
        Test::Bump => (0.0, s.bump.duration_s),
        Test::Road(road) => road.window(cx.project),
    };
    if let Test::Road(road) = which {
        ui.label(
            RichText::new(format!(
                "{}: {}.",
                road.name(cx.project),
                super::shared::road_label(road, cx.project)
            ))
            .strong(),
        );
        ui.label(
            RichText::new(format!(
                "Opens on the 5 s around the end of the skipped transient (dashed line at {skip} s); drag or \
                 scroll to see the rest of the {duration} s record, double-click to come back."
            ))
            .weak(),
        );
    }
    if !opts.time_signals.iter().any(|on| *on) {
        ui.label("Choose at least one signal.");
        return TabOutput::default();
    }
    let view = match which {
        Test::Bump => View::TimeBump,
        Test::Road(_) => View::TimeRoad,
    };
    let to = figure_tab(ui, cx, opts, view, false, "time response");
    ui.add_space(6.0);
    summary_table(ui, cx, opts, which);
    ui.add_space(6.0);
    comfort_table(ui, cx, opts, which);
    to
}

/// ISO 2631-1 comfort figures of the weighted chassis acceleration, the comfort reactions,
/// the tire-load figures and (on a road) the time indexes against the reference.
fn comfort_table(ui: &mut Ui, cx: &ViewCtx, opts: &FigureView, which: Test) {
    let s = &cx.project.settings;
    let w = s.ride.weighting.id();
    let threshold = suspension_engine::project::fields::num(100.0 * s.ride.low_load_fraction);
    ui.label(RichText::new(format!("Ride: ISO 2631-1 comfort ({w}) and tire load")).strong());
    ui.add(
        egui::Label::new(
            RichText::new(format!(
 "The {w}-weighted chassis acceleration over the evaluated window: in the quarter car the chassis acceleration stands in for the seat. Reactions from ISO 2631-1 annex C (the ranges overlap: every one that applies is shown). Tire load: RMS of the dynamic load over the static load (M+m)·g, and the time at or below {threshold} % of the static load{}.",
                if s.ride.low_load_fraction == 0.0 {
                    " (lift-off)"
                } else {
                    ""
                }
            ))
            .weak(),
        )
        .wrap(),
    );
    let road = match which {
        Test::Road(r) => Some(r),
        Test::Bump => None,
    };
    // Two tables, each inside a 1024 px window: comfort, then tire load and the indexes.
    let rows: Vec<usize> = cx
        .drawn(opts)
        .filter(|&i| test_of(cx, i, which).is_some())
        .collect();
    let cell = |ui: &mut Ui, text: String| {
        ui.label(RichText::new(text).monospace());
    };
    let name_cell = |ui: &mut Ui, i: usize| {
        let v = &cx.project.variants[i];
        let stale = test_of(cx, i, which).is_some_and(|(_, s)| s);
        let (label, color) = styled(&v.name, v.color, stale);
        ui.label(RichText::new(label).color(color));
    };
    egui::ScrollArea::horizontal()
        .id_salt(("time-comfort", which))
        .show(ui, |ui| {
            egui::Grid::new(("time-comfort-grid", which))
                .striped(true)
                .show(ui, |ui| {
                    for h in [
                        "variant",
                        "a_w [m/s²]",
                        "crest",
                        "MTVV [m/s²]",
                        "VDV [m/s¹·⁷⁵]",
                        "reaction (ISO 2631-1 annex C)",
                    ] {
                        ui.label(RichText::new(h).strong());
                    }
                    ui.end_row();
                    for &i in &rows {
                        let Some((t, _)) = test_of(cx, i, which) else {
                            continue;
                        };
                        name_cell(ui, i);
                        let c = &t.summary.comfort;
                        cell(ui, format!("{:.3}", c.a_w));
                        let crest = ui.label(RichText::new(format!("{:.2}", c.crest)).monospace());
                        if c.crest > 9.0 {
                            crest.on_hover_text(
 "Above 9: the basic (RMS) method of ISO 2631-1 understates the shocks; see MTVV and VDV",
                            );
                        }
                        cell(ui, format!("{:.3}", c.mtvv));
                        cell(ui, format!("{:.3}", c.vdv));
                        ui.label(reactions(c.a_w).join("; "));
                        ui.end_row();
                    }
                });
        });
    ui.add_space(4.0);
    egui::ScrollArea::horizontal()
        .id_salt(("time-tire", which))
        .show(ui, |ui| {
            egui::Grid::new(("time-tire-grid", which))
                .striped(true)
                .show(ui, |ui| {
                    let mut head = vec![
                        "variant".to_string(),
                        "tire load RMS / static [%]".into(),
                        format!("load ≤ {threshold} % [% of time]"),
                    ];
                    if road.is_some() {
                        head.push("Jc [-]".into());
                        head.push("Jrh [-]".into());
                    }
                    for h in &head {
                        ui.label(RichText::new(h).strong());
                    }
                    ui.end_row();
                    for &i in &rows {
                        let Some((t, _)) = test_of(cx, i, which) else {
                            continue;
                        };
                        name_cell(ui, i);
                        cell(ui, format!("{:.2}", 100.0 * t.summary.tire_load_rms_ratio));
                        cell(ui, format!("{:.1}", 100.0 * t.summary.low_load_fraction()));
                        if let Some(road) = road {
                            let (jc, jrh) = road.time_indexes(&cx.results.variants[i]);
                            for j in [jc, jrh] {
                                match j {
                                    Some(j) => cell(ui, format!("{j:.3}")),
                                    None => {
                                        ui.label(RichText::new("-").weak())
                                            .on_hover_text("Needs the reference on the same road");
                                    }
                                }
                            }
                        }
                        ui.end_row();
                    }
                });
        });
    if road.is_some() {
        ui.label(
            RichText::new(format!(
                "Jc and Jrh: against \"{}\" on the same road (below 1 is better); comfort on {}.",
                s.reference,
                suspension_engine::analysis::comfort_integrand(s)
            ))
            .weak(),
        );
    }
}

/// Peak and RMS of each summary signal per variant (over the evaluated window).
fn summary_table(ui: &mut Ui, cx: &ViewCtx, opts: &FigureView, which: Test) {
    ui.label(RichText::new("Peak / RMS over the evaluated window").strong());
    egui::ScrollArea::horizontal()
        .id_salt(("time-summary", which))
        .show(ui, |ui| {
            egui::Grid::new(("time-summary-grid", which))
                .striped(true)
                .show(ui, |ui| {
                    ui.label(RichText::new("variant").strong());
                    for s in SUMMARY_SIGNALS {
                        let (_, unit) = display_scale(s);
                        ui.label(RichText::new(format!("{} peak [{unit}]", symbol(s))).strong());
                        ui.label(RichText::new(format!("{} RMS [{unit}]", symbol(s))).strong());
                    }
                    ui.label(RichText::new("min Fn [N]").strong());
                    ui.label(RichText::new("airborne [%]").strong());
                    ui.end_row();
                    for i in cx.drawn(opts) {
                        let Some((t, stale)) = test_of(cx, i, which) else {
                            continue;
                        };
                        let v = &cx.project.variants[i];
                        let (label, color) = styled(&v.name, v.color, stale);
                        ui.label(RichText::new(label).color(color));
                        for (k, s) in SUMMARY_SIGNALS.iter().enumerate() {
                            let (scale, _) = display_scale(*s);
                            for x in [t.summary.peak[k], t.summary.rms[k]] {
                                ui.label(RichText::new(format!("{:.3}", x * scale)).monospace());
                            }
                        }
                        ui.label(RichText::new(format!("{:.1}", t.summary.min_fn_n)).monospace());
                        ui.label(
                            RichText::new(format!("{:.1}", 100.0 * t.summary.lift_off_fraction()))
                                .monospace(),
                        );
                        ui.end_row();
                    }
                });
        });
}
