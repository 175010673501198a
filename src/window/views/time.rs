//! Time responses to the bump, the random road and the ISO 8608 roads: the chosen signals
//! stacked on one time axis, thinned to the plot's pixel columns for the range in view, the
//! peak/RMS table and the ISO 2631-1 comfort and tire-load table of every variant.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, road_test_selector};
use suspension_engine::analysis::Signal;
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
        if cx.project.vehicles.iter().any(|v| v.half().is_some()) {
            ui.toggle_value(&mut opts.time_pitch, "pitch acceleration θ̈")
                .on_hover_text("a half car's, unit: rad/s²");
        }
    });
    let s = &cx.project.settings;
    let (skip, duration) = match which {
        Test::Bump => (0.0, s.bump.duration_s),
        Test::Road(road) => road.window(cx.project),
    };
    if let Test::Road(road) = which {
        // The ISO 8608 class fitted to the road's spectrum (roads.csv's).
        let class = match road {
            suspension_engine::pipeline::RoadTest::Iso(j) => {
                suspension_engine::output::road_class_fit(cx.project, cx.results, j)
                    .map(|(f, rms)| {
                        format!(
                            "; fitted ISO 8608 class {} (Gd(n0) = {} m³, w = {:.2}), RMS {:.2} mm",
                            f.class,
                            suspension_print::figure::ticks::four_digits(f.gd_n0_m3),
                            f.waviness,
                            rms * 1e3
                        )
                    })
                    .unwrap_or_default()
            }
            _ => String::new(),
        };
        ui.label(
            RichText::new(format!(
                "{}: {}{class}.",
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
    ride_note(ui, cx, which);
    to
}

/// What the time figure's ride and tire-load tables measure (the tables themselves are the
/// figure's).
fn ride_note(ui: &mut Ui, cx: &ViewCtx, which: Test) {
    let s = &cx.project.settings;
    let w = s.ride.weighting.id();
    let threshold = suspension_engine::project::fields::num(100.0 * s.ride.low_load_fraction);
    let mut text = format!(
        "Ride: the {w}-weighted chassis acceleration over the evaluated window (in the quarter \
         car the chassis acceleration stands in for the seat); reactions from ISO 2631-1 annex \
         C (the ranges overlap: every one that applies is shown); a crest factor above 9 means \
         the RMS method understates the shocks (see MTVV and VDV). Tire load: RMS of the \
         dynamic load over the static load (M+m)·g, and the time at or below {threshold} % of \
         the static load{}.",
        if s.ride.low_load_fraction == 0.0 {
            " (lift-off)"
        } else {
            ""
        }
    );
    if let Test::Road(_) = which {
        text.push_str(&format!(
            " Jc and Jrh: against \"{}\" on the same road (below 1 is better); comfort on {}.",
            s.reference,
            suspension_engine::analysis::comfort_integrand(s)
        ));
    }
    ui.add(egui::Label::new(RichText::new(text).weak()).wrap());
}
