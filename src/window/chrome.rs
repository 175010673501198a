//! The window's chrome: menu bar, toolbar with the run progress, status bar with the
//! whole-frame time, the modal prompts and the Help pages.

use std::time::Duration;

use egui::{Button, RichText, Ui, ViewportCommand};

use super::commands::{Command, action_of};
use super::files::Purpose;
use super::help::{self, HelpPage};
use super::{WorkbenchApp, runs, widgets};
use suspension_engine::project::Project;
use suspension_print::figure::views::View;

impl WorkbenchApp {
    pub(super) fn action_button(&mut self, ui: &mut Ui, c: Command, enabled: bool) {
        let Some(i) = action_of(&self.actions, &c) else {
            return;
        };
        let a = &self.actions[i];
        let mut b = Button::new(a.label);
        if let Some(sc) = &a.shortcut {
            b = b.shortcut_text(ui.ctx().format_shortcut(sc));
        }
        if ui.add_enabled(enabled, b).clicked() {
            self.queue.push(c);
            ui.close();
        }
    }

    pub(super) fn menu_bar(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                self.action_button(ui, Command::New, true);
                self.action_button(ui, Command::Open, true);
                ui.menu_button("Open recent", |ui| {
                    if self.prefs.recent.is_empty() {
                        ui.label(RichText::new("(none)").weak());
                    }
                    for p in self.prefs.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            self.queue.push(Command::OpenPath(p));
                            ui.close();
                        }
                    }
                });
                ui.separator();
                self.action_button(ui, Command::Save, true);
                self.action_button(ui, Command::SaveAs, true);
                ui.separator();
                self.action_button(ui, Command::ExportWindowPng, true);
                self.action_button(ui, Command::ExportPlotPng, self.tab_output.rect.is_some());
                self.action_button(ui, Command::ExportCsv, true);
                self.action_button(ui, Command::ExportFigure, true);
                self.action_button(ui, Command::CopyFigure, true);
                self.action_button(ui, Command::ExportReport, true);
                ui.separator();
                self.action_button(ui, Command::Quit, true);
            });
            ui.menu_button("Edit", |ui| {
                let undo = self.session.can_undo();
                let redo = self.session.can_redo();
                self.action_button(ui, Command::Undo, undo);
                self.action_button(ui, Command::Redo, redo);
                if let Some(label) = self.session.last_change() {
                    ui.label(RichText::new(format!("last change: {label}")).weak());
                }
            });
            ui.menu_button("Run", |ui| {
                let running = self.runs.is_running();
                self.action_button(ui, Command::RunAll, true);
                let sel = self.session.selected_variant().is_some();
                self.action_button(ui, Command::RunSelected, sel);
                self.action_button(ui, Command::Cancel, running);
                ui.separator();
                ui.checkbox(&mut self.prefs.auto_run, "Auto-run on edit");
            });
            ui.menu_button("View", |ui| {
                for t in View::ALL {
                    let mut b = Button::selectable(self.prefs.tab == t, t.label());
                    let shortcut = action_of(&self.actions, &Command::SetTab(t))
                        .and_then(|i| self.actions[i].shortcut);
                    if let Some(sc) = shortcut {
                        b = b.shortcut_text(ui.ctx().format_shortcut(&sc));
                    }
                    if ui.add(b).clicked() {
                        self.queue.push(Command::SetTab(t));
                        ui.close();
                    }
                }
                ui.separator();
                ui.checkbox(&mut self.prefs.view.db, "Gains in dB");
                ui.checkbox(&mut self.prefs.view.alg2, "Algorithm 2 overlay");
                self.action_button(ui, Command::ToggleTheme, true);
            });
            ui.menu_button("Help", |ui| {
                if ui
                    .button("Documents...")
                    .on_hover_text("Methods, conventions, project files, command line… (F1)")
                    .clicked()
                {
                    self.shell.help = Some(HelpPage::Doc(0));
                    ui.close();
                }
                if ui.button("Conventions...").clicked() {
                    self.shell.help = Some(HelpPage::Conventions);
                    ui.close();
                }
                if ui.button("About...").clicked() {
                    self.shell.help = Some(HelpPage::About);
                    ui.close();
                }
                ui.separator();
                ui.label("Suspension Workbench: quarter-car comfort and road-holding evaluation.");
                ui.label("Plots: drag to pan, scroll to zoom, double-click to reset,");
                ui.label("click a legend entry to hide or show a variant.");
                ui.separator();
                egui::Grid::new("help-shortcuts")
                    .num_columns(2)
                    .show(ui, |ui| {
                        for a in &self.actions {
                            if let Some(sc) = &a.shortcut {
                                ui.label(a.label);
                                ui.label(RichText::new(ui.ctx().format_shortcut(sc)).weak());
                                ui.end_row();
                            }
                        }
                    });
            });
        });
    }

    pub(super) fn toolbar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let running = self.runs.is_running();
            if ui
                .button("Run all")
                .on_hover_text("Run every analysis that is not up to date (F5)")
                .clicked()
            {
                self.queue.push(Command::RunAll);
            }
            let sel = self.session.selected_variant();
            if ui
                .add_enabled(sel.is_some(), Button::new("Run selected"))
                .on_hover_text("Run the selected variant only (Shift+F5)")
                .clicked()
            {
                self.queue.push(Command::RunSelected);
            }
            if ui
                .add_enabled(running, Button::new("Cancel"))
                .on_hover_text("Stop the run (Esc)")
                .clicked()
            {
                self.queue.push(Command::Cancel);
            }
            ui.checkbox(&mut self.prefs.auto_run, "Auto-run on edit")
                .on_hover_text("Re-run what changed after every edit");
            ui.separator();
            if let Some(p) = &self.runs.progress {
                let (fraction, time_left) = p.reading();
                let left = time_left.map_or_else(
                    || ", estimating the time left".to_string(),
                    |d| format!(", about {} left", fmt_duration(d)),
                );
                let now = p.running.label().unwrap_or_else(|| p.current.clone());
                let text = format!(
                    "{now} - {:.0} % ({}/{} tasks){left}",
                    fraction * 100.0,
                    p.tasks_done,
                    p.tasks_total
                );
                ui.add(
                    egui::ProgressBar::new(fraction)
                        .text(text)
                        .desired_width(ui.available_width() - 10.0),
                );
                // At the pace the renderer sustains (frame_stats.rs), not faster.
                ui.ctx()
                    .request_repaint_after(self.frame_stats.pace.interval());
            } else {
                let n = self.session.project.variants.len();
                let fresh = self
                    .runs
                    .results()
                    .variants
                    .iter()
                    .filter(|v| v.is_fresh())
                    .count();
                ui.label(format!("{fresh}/{n} variants up to date"));
            }
        });
    }

    pub(super) fn status_bar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let err = widgets::error_color(ui);
            let status_width = (ui.available_width() - 260.0).max(120.0);
            ui.allocate_ui_with_layout(
                egui::vec2(status_width, ui.spacing().interact_size.y),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.add(egui::Label::new(&self.shell.status).truncate())
                        .on_hover_text(&self.shell.status);
                },
            );
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if self.prefs.show_frame_time {
                    let f = &self.frame_stats;
                    let text = if f.measured() {
                        format!("frame {:.0} ms (max {:.0})", f.typical_ms, f.max_ms)
                    } else {
                        format!("build {:.1} ms", f.build_ms)
                    };
                    ui.label(RichText::new(text).weak()).on_hover_text(format!(
                        "The whole frame as you wait for it, measured from one frame's start \
                         to the next's when the next follows at once: building the interface \
                         ({:.1} ms in the last frame), tessellating, rasterising and \
                         presenting it. Typical is the median of the last 15 such frames, max \
                         the largest of the last 60. During runs the window redraws itself \
                         at most every {} ms (four frames), so a click waits for at most one \
                         frame before its own.",
                        f.build_ms,
                        f.pace.interval().as_millis()
                    ));
                }
                if !self.session.issues.is_empty() {
                    ui.label(
                        RichText::new(format!(
                            "{} problem(s) in the project",
                            self.session.issues.len()
                        ))
                        .color(err),
                    )
                    .on_hover_text(
                        self.session
                            .issues
                            .iter()
                            .map(|i| i.to_string())
                            .collect::<Vec<_>>()
                            .join("\n"),
                    );
                }
            });
        });
    }

    /// Every per-variant result of variant `i`'s current inputs is complete.
    pub(super) fn modals(&mut self, ctx: &egui::Context) {
        if self.exports.figure_dialog.open {
            let what = match self.figure_kind() {
                Some(k) => format!("{} tab: figure '{}'", self.prefs.tab.label(), k.slug()),
                None => format!("{} tab", self.prefs.tab.label()),
            };
            let mut settings = self.prefs.figure.clone();
            let action = self.exports.figure_dialog.show(ctx, &mut settings, &what);
            self.prefs.figure = settings;
            match action {
                Some(super::figure_export::DialogAction::Save) => {
                    self.ask_path(
                        super::files::Purpose::ExportFigure(self.prefs.figure.format),
                        ctx,
                    );
                }
                Some(super::figure_export::DialogAction::Copy) => {
                    self.queue.push(Command::CopyFigure);
                }
                None => {}
            }
        }
        if let Some(r) = self.exports.figure_dialog.poll(ctx) {
            match r {
                Ok([w, h]) => {
                    self.shell.status =
                        format!("Copied the figure to the clipboard ({w} × {h} pixels).")
                }
                Err(e) => self.shell.error = Some(("Could not copy the figure".into(), e)),
            }
        }
        if let Some((path, why, n)) = self.shell.layout_warning.clone() {
            let mut answer = None;
            egui::Modal::new(egui::Id::unique("layout-warning")).show(ctx, |ui| {
                ui.set_width(460.0);
                ui.heading("The file's comments cannot be kept");
                ui.label(format!(
                    "{} cannot be laid out as it was ({why}). Saving writes it afresh, \
                     without its {n} comment(s). Keep notes in the project's and the \
                     variants' description fields to carry them in the file itself.",
                    path.display()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Save without the comments").clicked() {
                        answer = Some(true);
                    }
                    if ui.button("Cancel").clicked()
                        || ui.input(|i| i.key_pressed(egui::Key::Escape))
                    {
                        answer = Some(false);
                    }
                });
            });
            match answer {
                Some(true) => {
                    self.shell.layout_warning = None;
                    self.session.layout = None;
                    self.save_then_continue(&path);
                }
                Some(false) => {
                    self.shell.layout_warning = None;
                    self.shell.after_save = None;
                    self.shell.status = format!("Not saved: {} is unchanged.", path.display());
                }
                None => {}
            }
        }
        if let Some(a) = self.shell.confirm.clone() {
            let mut answer = None;
            egui::Modal::new(egui::Id::unique("confirm-unsaved")).show(ctx, |ui| {
                ui.set_width(420.0);
                ui.heading("Unsaved changes");
                ui.label(format!(
                    "Save the changes to {} first?",
                    self.session.file_label()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        answer = Some(0);
                    }
                    if ui.button("Discard").clicked() {
                        answer = Some(1);
                    }
                    if ui.button("Cancel").clicked()
                        || ui.input(|i| i.key_pressed(egui::Key::Escape))
                    {
                        answer = Some(2);
                    }
                });
            });
            match answer {
                Some(0) => {
                    self.shell.confirm = None;
                    match self.session.path.clone() {
                        Some(p) => {
                            self.shell.after_save = Some(a);
                            self.save_then_continue(&p);
                        }
                        None => {
                            self.shell.after_save = Some(a);
                            self.ask_path(Purpose::SaveAs, ctx);
                        }
                    }
                }
                Some(1) => {
                    // Discard: go on without saving. The changes stay (and the project
                    // stays dirty) until another project replaces it.
                    self.shell.confirm = None;
                    self.continue_after_confirm(a);
                }
                Some(_) => self.shell.confirm = None,
                None => {}
            }
        }
        if let Some((title, msg)) = self.shell.error.clone() {
            let mut close = false;
            egui::Modal::new(egui::Id::unique("error")).show(ctx, |ui| {
                ui.set_max_width(560.0);
                ui.heading(RichText::new(title).color(widgets::error_color(ui)));
                egui::ScrollArea::vertical()
                    .max_height(300.0)
                    .show(ui, |ui| {
                        ui.label(RichText::new(msg).monospace());
                    });
                if ui.button("OK").clicked()
                    || ui.input(|i| {
                        i.key_pressed(egui::Key::Enter) || i.key_pressed(egui::Key::Escape)
                    })
                {
                    close = true;
                }
            });
            if close {
                self.shell.error = None;
            }
        }
        if let Some((purpose, path)) = self.shell.dialogs.prompt_ui(ctx) {
            self.on_path_chosen(purpose, path);
        }
        if let Some(page) = self.shell.help {
            let mut open = true;
            let docs = matches!(page, HelpPage::Doc(_));
            let mut next = page;
            egui::Window::new(page.title())
                .open(&mut open)
                .collapsible(false)
                .resizable(true)
                .default_width(if docs { 820.0 } else { 560.0 })
                .default_height(if docs { 560.0 } else { 300.0 })
                .show(ctx, |ui| match page {
                    HelpPage::Doc(mut i) => {
                        help::docs_ui(ui, &mut i, &mut self.shell.help_docs);
                        next = HelpPage::Doc(i);
                    }
                    _ => help_page(ui, page, &self.session.project),
                });
            self.shell.help = open.then_some(next);
        }
    }

    pub(super) fn update_title(&mut self, ctx: &egui::Context) {
        let t = format!(
            "{}{} - Suspension Workbench",
            self.session.file_label(),
            if self.is_dirty() { " *" } else { "" }
        );
        if t != self.shell.title {
            ctx.send_viewport_cmd(ViewportCommand::Title(t.clone()));
            self.shell.title = t;
        }
    }
}

/// A file-name stem from a project name: lower case, words joined by '-'.
pub(super) fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let s = s
        .split('-')
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("-");
    if s.is_empty() { "project".into() } else { s }
}

fn help_page(ui: &mut Ui, page: HelpPage, p: &Project) {
    match page {
        HelpPage::About => {
            ui.heading(format!(
                "Suspension Workbench {}",
                env!("CARGO_PKG_VERSION")
            ));
            ui.label(env!("CARGO_PKG_DESCRIPTION"));
            ui.label(format!("License: {}", env!("CARGO_PKG_LICENSE")));
            ui.label(
                "Methodology: Savaresi, Poussot-Vassal, Spelta, Sename, Dugard, Semi-Active \
                 Suspension Control Design for Vehicles, chapter 4.",
            );
            ui.label(format!(
                "Simulations run on {} worker thread(s) below the window's priority.",
                runs::worker_threads()
            ));
        }
        HelpPage::Doc(_) => {}
        HelpPage::Conventions => {
            let s = &p.settings;
            ui.label(RichText::new("This project").strong());
            ui.label(format!("Reference variant: \"{}\".", s.reference));
            ui.label(format!(
                "Settings: {}.",
                suspension_engine::analysis::settings_summary(s)
            ));
            ui.separator();
            ui.label(RichText::new("Frequency responses").strong());
            ui.label(
                "Algorithm 1 (solid) drives each variant with a sine of amplitude A at every \
                 grid frequency and, after the transient, estimates the variance gain \
                 F = var(y)/var(zr) (counts every harmonic a switching law creates) or the \
                 first harmonic |Y|²/|U|² (the excitation frequency only). Algorithm 2 \
                 (dashed) is the Welch ratio of output and road spectra on the random road. \
                 Plots show 10·log10 F in dB, or sqrt F.",
            );
            ui.separator();
            ui.label(RichText::new("Indexes").strong());
            ui.label(
                "J̃c integrates the chassis acceleration response over the comfort band and \
                 J̃rh the tire deflection response over the road-holding band (the integrand \
                 is F = |H|² or F², as set); Jc and Jrh are the energies of z̈ and zdeft on the \
                 random road after the skipped transient. Every index is divided by the \
                 reference variant's: 1 is the reference, below 1 is better.",
            );
            ui.label(format!(
                "Bands: comfort up to {} Hz, road holding up to {} Hz.",
                s.comfort_band_hz, s.roadholding_band_hz
            ));
            ui.separator();
            ui.label(RichText::new("Trade-off").strong());
            ui.label(
                "A passive damper swept over the damping range gives the curve of the best \
                 passive compromises; the project's passive variants on the same vehicle are \
                 points of it (diamonds). A variant below and left of the curve beats every \
                 passive damper.",
            );
        }
    }
}

/// "12 s", "1:05 min".
fn fmt_duration(d: Duration) -> String {
    let s = d.as_secs();
    if s >= 60 {
        format!("{}:{:02} min", s / 60, s % 60)
    } else {
        format!("{} s", s.max(1))
    }
}
