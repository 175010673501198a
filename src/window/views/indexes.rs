//! The normalised indexes: grouped bars (one bar chart per variant, offset around each
//! index) and the table, both from the engine's assembly.

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, empty_hint, integrand_note, styled};
use egui::{Color32, RichText, Ui};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

pub fn indexes_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let rows: Vec<(String, Color32, [Option<f64>; 4], bool)> = cx
        .drawn(opts)
        .map(|i| {
            let v = &cx.project.variants[i];
            let r = &cx.results.variants[i];
            let ix = r.indexes;
            let (name, color) = styled(&v.name, v.color, r.indexes_stale);
            (
                name,
                color,
                [
                    ix.jt_comfort,
                    ix.jt_roadholding,
                    ix.j_comfort,
                    ix.j_roadholding,
                ],
                r.indexes_stale,
            )
        })
        .collect();
    let stale: Vec<String> = cx
        .drawn(opts)
        .filter(|i| cx.results.variants[*i].indexes_stale)
        .map(|i| cx.project.variants[i].name.clone())
        .collect();
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Relative to \"{}\" (below 1 is better); {}; estimator {:?}.",
                cx.project.settings.reference,
                integrand_note(cx.project),
                cx.project.settings.estimator
            ))
            .weak(),
        )
        .wrap(),
    );
    if rows
        .iter()
        .all(|(_, _, v, _)| v.iter().all(|x| x.is_none()))
    {
        empty_hint(
            ui,
            "indexes (they need Algorithm 1 and the random-road test of the reference too)",
        );
        return TabOutput::default();
    }
    let mut to = figure_tab(ui, cx, opts, View::Indexes, false, "indexes");
    to.stale = stale;
    to
}
