//! The normalised indexes: grouped bars (one bar chart per variant, offset around each
//! index) and the table, both from the engine's assembly.

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, empty_hint, integrand_note, styled};
use egui::{Color32, RichText, Ui};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

use suspension_print::figure::INDEX_NAMES;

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
    ui.add_space(6.0);
    egui::ScrollArea::horizontal()
        .id_salt("index-table")
        .show(ui, |ui| {
            egui::Grid::new("index-table-grid")
                .striped(true)
                .num_columns(5)
                .show(ui, |ui| {
                    ui.label(RichText::new("variant").strong());
                    for n in INDEX_NAMES {
                        ui.label(RichText::new(n).strong());
                    }
                    ui.end_row();
                    for (name, color, vals, _) in &rows {
                        ui.label(RichText::new(name).color(*color));
                        for v in vals {
                            match v {
                                Some(v) => {
                                    let c = if *v < 1.0 - 1e-9 {
                                        Color32::from_rgb(40, 160, 60)
                                    } else {
                                        ui.visuals().text_color()
                                    };
                                    ui.label(RichText::new(format!("{v:.3}")).color(c).monospace())
                                }
                                None => ui.label(RichText::new("-").weak()),
                            };
                        }
                        ui.end_row();
                    }
                });
        });
    if let Some(plane) = &cx.results.bound {
        bound_table(ui, cx, opts, plane);
    }
    to
}

/// The variants and the named optimal bounds on the bound's road and window.
fn bound_table(
    ui: &mut Ui,
    cx: &ViewCtx,
    opts: &FigureView,
    plane: &suspension_engine::pipeline::TimePlane,
) {
    ui.add_space(10.0);
    ui.label(
        RichText::new(format!(
            "On the optimal bound's road: {}, window {:.1}–{:.1} s{}",
            plane.test,
            plane.window_s.0,
            plane.window_s.1,
            if plane.stale { " (stale)" } else { "" }
        ))
        .strong(),
    );
    ui.label(
        RichText::new(
            "The optimal bounds are non-causal (the whole road known in advance): limits for \
             every semi-active damper with their bounds, not controllers.",
        )
        .weak(),
    );
    let good = |ui: &Ui, v: f64| {
        if v < 1.0 - 1e-9 {
            Color32::from_rgb(40, 160, 60)
        } else {
            ui.visuals().text_color()
        }
    };
    egui::Grid::new("bound-table-grid")
        .striped(true)
        .num_columns(3)
        .show(ui, |ui| {
            for h in ["", "Jc (time)", "Jrh (time)"] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            let row = |ui: &mut Ui, name: RichText, jc: f64, jrh: f64| {
                ui.label(name);
                for v in [jc, jrh] {
                    let c = good(ui, v);
                    ui.label(RichText::new(format!("{v:.3}")).color(c).monospace());
                }
                ui.end_row();
            };
            for i in cx.drawn(opts) {
                let v = &cx.project.variants[i];
                if let Some(q) = plane.variants.get(i).copied().flatten() {
                    let (name, color) =
                        styled(&v.name, v.color, plane.stale || plane.stale_variants[i]);
                    row(
                        ui,
                        RichText::new(name).color(color),
                        q.j_comfort,
                        q.j_roadholding,
                    );
                }
            }
            for (w, name) in suspension_engine::analysis::bound::NAMED {
                match plane.named(w) {
                    Some(b) => row(
                        ui,
                        RichText::new(name).italics(),
                        b.j_comfort,
                        b.j_roadholding,
                    ),
                    None => {
                        ui.label(RichText::new(name).italics());
                        ui.label(RichText::new("not computed yet").weak());
                        ui.end_row();
                    }
                }
            }
        });
}
