//! The chapter's specification checks, with units and margins, from the engine.

use egui::{Color32, RichText, Ui};

use super::{TabOutput, ViewCtx, color32};

pub fn checks_tab(ui: &mut Ui, cx: &ViewCtx) -> TabOutput {
    let mut to = TabOutput::default();
    ui.add(
        egui::Label::new(
            RichText::new(
                "Specification checks of the chapter's section 4.1 (comfort peak from Algorithm 1, \
                 tire contact and stroke from the time tests). Margin: how far a check passes \
                 (positive) or fails (negative) — of the limit for the comfort gain, of the static \
                 tire load for the load (1 − kt·max|zdeft| / static load), of the free stroke.",
            )
            .weak(),
        )
        .wrap(),
    );
    let mut any = false;
    egui::ScrollArea::horizontal()
        .id_salt("checks-scroll")
        .show(ui, |ui| {
            egui::Grid::new("checks-grid")
                .striped(true)
                .num_columns(8)
                .min_col_width(40.0)
                .show(ui, |ui| {
                    for h in [
                        "variant",
                        "check",
                        "measured",
                        "limit",
                        "unit",
                        "margin",
                        "result",
                        "what is measured",
                    ] {
                        ui.label(RichText::new(h).strong());
                    }
                    ui.end_row();
                    for (i, v) in cx.project.variants.iter().enumerate() {
                        let list = &cx.results.variants[i].checks;
                        if list.is_empty() {
                            ui.label(RichText::new(&v.name).color(color32(v.color)));
                            ui.label(RichText::new("not run").weak());
                            for _ in 0..5 {
                                ui.label("");
                            }
                            ui.label(RichText::new("needs Algorithm 1 or the time tests").weak());
                            ui.end_row();
                            continue;
                        }
                        any = true;
                        for (k, c) in list.iter().enumerate() {
                            if k == 0 {
                                ui.label(RichText::new(&v.name).color(color32(v.color)));
                            } else {
                                ui.label("");
                            }
                            ui.label(c.name);
                            let num = |ui: &mut Ui, x: f64, text: String| {
                                if x.is_finite() {
                                    ui.label(RichText::new(text).monospace());
                                } else {
                                    ui.label(RichText::new("-").weak());
                                }
                            };
                            num(ui, c.value, format!("{:.4}", c.value));
                            ui.label(RichText::new(format!("{:.4}", c.limit)).monospace());
                            ui.label(c.unit);
                            num(ui, c.margin, format!("{:+.1} %", 100.0 * c.margin));
                            if !c.applicable {
                                ui.label(RichText::new("n/a").weak()).on_hover_text(
                                    "The results of this variant do not allow the check",
                                );
                            } else if c.pass {
                                ui.label(
                                    RichText::new("pass")
                                        .color(Color32::from_rgb(40, 160, 60))
                                        .strong(),
                                );
                            } else {
                                ui.label(
                                    RichText::new("FAIL")
                                        .color(Color32::from_rgb(220, 50, 40))
                                        .strong(),
                                );
                            }
                            ui.add(
                                egui::Label::new(RichText::new(&c.description).weak()).truncate(),
                            )
                            .on_hover_text(&c.description);
                            ui.end_row();
                            to.items.push(format!("{} {}", v.name, c.name));
                        }
                    }
                });
        });
    if !any {
        to.items.clear();
    }
    to
}
