//! The linear quarter car's modes per variant (body and wheel hop: natural frequency and
//! damping ratio), at the passive coefficient or at c_min and c_max, from the engine.

use egui::{RichText, Ui};

use super::{TabOutput, ViewCtx, color32};

pub fn modes_tab(ui: &mut Ui, cx: &ViewCtx) -> TabOutput {
    let mut to = TabOutput::default();
    ui.add(
        egui::Label::new(
            RichText::new(
                "Modes of the linear quarter car at a constant damping (end-stops and tire \
                 lift-off left out), from the eigenvalues of its state matrix: a passive variant \
                 at its c, a semi-active one at c_min and at c_max (the bounds its law switches \
                 between; for an MR damper the equivalent linear damping its commands map onto, \
                 its own force being nonlinear). f_n is the undamped natural frequency |λ|/2π; ζ ≥ 1 is an \
                 overdamped (real) pair.",
            )
            .weak(),
        )
        .wrap(),
    );
    egui::ScrollArea::horizontal()
        .id_salt("modes-scroll")
        .show(ui, |ui| {
            egui::Grid::new("modes-grid")
                .striped(true)
                .num_columns(7)
                .min_col_width(40.0)
                .show(ui, |ui| {
                    for h in suspension_print::figure::MODES_HEADER {
                        ui.label(RichText::new(h).strong());
                    }
                    ui.end_row();
                    for (i, v) in cx.project.variants.iter().enumerate() {
                        let name = RichText::new(&v.name).color(color32(v.color));
                        let Some(lin) = cx.results.variants.get(i).and_then(|r| r.linear.clone())
                        else {
                            ui.label(name);
                            ui.label(RichText::new("-").weak());
                            ui.label(RichText::new("vehicle or damper invalid").weak());
                            ui.end_row();
                            continue;
                        };
                        for (k, (at, m)) in lin.modes.iter().enumerate() {
                            if k == 0 {
                                ui.label(name.clone());
                            } else {
                                ui.label("");
                            }
                            ui.label(*at);
                            let num = |ui: &mut Ui, x: f64, d: usize| {
                                if x.is_finite() {
                                    ui.label(RichText::new(format!("{x:.d$}")).monospace());
                                } else {
                                    ui.label(RichText::new("-").weak());
                                }
                            };
                            num(ui, m.c, 0);
                            num(ui, m.body.f_n_hz, 3);
                            num(ui, m.body.zeta, 3);
                            num(ui, m.wheel_hop.f_n_hz, 2);
                            num(ui, m.wheel_hop.zeta, 3);
                            ui.end_row();
                            to.items.push(format!("{} {at}", v.name));
                        }
                    }
                });
        });
    to
}
