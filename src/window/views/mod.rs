//! The central tabs, one module each. Views draw what the engine assembled
//! (`pipeline::RunResults`); they compute no index, ratio or landmark of their own.

pub mod axes;
pub mod bound;
pub mod checks;
pub mod fr;
pub mod indexes;
pub mod loops;
pub mod modes;
pub mod paint;
pub mod shared;
pub mod spectra;
pub mod study;
pub mod time;
pub mod tradeoff;

use egui::Ui;
use suspension_engine::output;
use suspension_engine::pipeline::RunResults;
use suspension_engine::project::Project;
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

use shared::{TabOutput, ViewCtx, road_label};
use suspension_print::figure::views::road_of_choice;

/// Draw `tab`.
pub fn tab(ui: &mut Ui, tab: View, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    match tab {
        View::ComfortFr => fr::comfort_tab(ui, cx, opts),
        View::RoadHoldingFr => fr::roadholding_tab(ui, cx, opts),
        View::TimeBump => time::time_tab(ui, cx, opts, time::Test::Bump),
        View::TimeRoad => time::road_tab(ui, cx, opts),
        View::Spectra => spectra::spectra_tab(ui, cx, opts),
        View::Indexes => indexes::indexes_tab(ui, cx, opts),
        View::Tradeoff => tradeoff::tradeoff_tab(ui, cx, opts),
        View::Checks => checks::checks_tab(ui, cx),
        View::Modes => modes::modes_tab(ui, cx),
        View::Studies => study::studies_tab(ui, cx, opts),
        View::Loops => loops::loops_tab(ui, cx, opts),
        View::Bound => bound::bound_tab(ui, cx, opts),
    }
}

/// The data behind `tab` as CSV with the default view options (the random road in the
/// random-road tab): the same tables (and bytes) the command line writes.
pub fn tab_csv(tab: View, p: &Project, r: &RunResults) -> Result<String, String> {
    tab_csv_for(tab, p, r, &FigureView::default())
}

/// The data behind `tab` as shown with `opts`: the random-road tab exports the series of
/// the road it shows (`noise.csv`, or the ISO test's `iso_<i>.csv` rows).
pub fn tab_csv_for(
    tab: View,
    p: &Project,
    r: &RunResults,
    opts: &FigureView,
) -> Result<String, String> {
    let name = tab.table(p, r, opts);
    let file = output::file(&name).ok_or_else(|| format!("{name}: not a table"))?;
    match (file.render, tab.series(p, opts)) {
        (output::Render::Table(render), _) => render(p, r),
        (output::Render::Series(render), Some(of)) => render(p, r, of),
        _ => Err(format!("{name}: not a table")),
    }
}

/// The data behind `tab` as shown with `opts` ([`tab_csv_for`]) and its sidecar
/// (`output::sidecar_json`): the program, the project (`file`: its file, if any), the tab
/// and table, what the view chose, the settings and every column's unit and meaning.
pub fn tab_export(
    tab: View,
    p: &Project,
    r: &RunResults,
    opts: &FigureView,
    file: Option<&std::path::Path>,
) -> Result<(String, String), String> {
    let csv = tab_csv_for(tab, p, r, opts)?;
    let table = tab.table(p, r, opts);
    let view = match tab {
        View::TimeRoad => {
            let t = road_of_choice(p, opts.time_road);
            serde_json::json!({ "test": t.csv_name(p), "road": road_label(t, p) })
        }
        View::TimeBump => serde_json::json!({ "test": "bump" }),
        View::Loops => serde_json::json!({
            "variant": loops::shown_variant(p, opts).and_then(|i| p.variants.get(i)).map(|v| &v.name),
            "f_hz": p.settings.loops.f_hz,
            "amplitude_m": p.settings.loops.amplitude_m,
        }),
        _ => serde_json::json!({}),
    };
    let source = format!("the window's {} tab", tab.label());
    let json = output::sidecar_json(&output::Sidecar {
        project: p,
        project_file: file,
        source: &source,
        table: &table,
        view,
    })?;
    Ok((csv, json))
}
