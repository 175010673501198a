//! The command reducer: every `Command` the panels, menus and shortcuts push is applied
//! here, once per frame, in one place — edits through the session (one undo step each, the
//! validation once), then what an edit or an undo starts (auto-run), files, runs, exports.

use std::time::Instant;

use egui::ViewportCommand;

use super::commands::{Command, Edit};
use super::files::Purpose;
use super::help::HelpPage;
use super::session::Applied;
use super::state::AfterConfirm;
use super::widgets;
use super::{AUTO_RUN_DRAG_PAUSE, WorkbenchApp};

impl WorkbenchApp {
    pub(super) fn apply_edit(&mut self, e: Edit) {
        let typed = match &e {
            Edit::SetField { path, value, .. } => Some((*path, *value)),
            _ => None,
        };
        match self.session.apply_edit(e) {
            Applied::Changed => self.after_change(),
            Applied::Unchanged => {}
            Applied::Refused(msg) => self.shell.status = msg,
            Applied::RefusedAt(path, msg) => {
                // The value stays in its field, marked, with the message at the field.
                let value = typed.map_or(f64::NAN, |t| t.1);
                let doc_si = path.get(&self.session.project).unwrap_or(f64::NAN);
                widgets::refuse(
                    &self.egui_ctx,
                    path,
                    value,
                    doc_si,
                    format!("not applied: {msg}"),
                );
            }
        }
    }

    pub(super) fn after_change(&mut self) {
        self.runs.invalidate();
        if self.prefs.auto_run {
            // A committed value runs at once; a drag edits every frame, so it waits for a
            // short pause in the movement.
            let dragging = self.egui_ctx.dragged_id().is_some();
            if dragging {
                self.auto_run_at = Some(Instant::now() + AUTO_RUN_DRAG_PAUSE);
            } else {
                self.auto_run_at = None;
                self.start_run(None);
            }
        }
    }

    pub(super) fn undo_redo(&mut self, undo: bool) {
        if let Some(label) = self.session.undo_redo(undo) {
            self.shell.status = format!("{} {label}.", if undo { "Undid" } else { "Redid" });
            self.after_change();
        }
    }

    /// Apply the queued commands now (not while an off-screen export draws). Returns
    /// whether anything was applied.
    pub(super) fn apply_now(&mut self, ctx: &egui::Context) -> bool {
        if self.exports.offscreen || self.queue.is_empty() {
            return false;
        }
        self.apply_queue(ctx);
        true
    }

    pub(super) fn apply_queue(&mut self, ctx: &egui::Context) {
        let mut queue = std::mem::take(&mut self.queue);
        // A field commits its typed value when it loses focus, which is in the frame of the
        // click that took the focus away: the value belongs to the item as it was, so it is
        // applied before whatever that click does (move or delete the item, run, undo).
        queue.sort_by_key(|c| !is_field_commit(c));
        for c in queue {
            match c {
                Command::Edit(e) => self.apply_edit(e),
                Command::Undo => self.undo_redo(true),
                Command::Redo => self.undo_redo(false),
                Command::Select(s) => self.session.selection = s,
                Command::SetTab(t) => self.prefs.tab = t,
                Command::New => self.guarded(AfterConfirm::New),
                Command::Open => self.guarded(AfterConfirm::Open),
                Command::OpenPath(p) => self.guarded(AfterConfirm::OpenPath(p)),
                Command::Save => match self.session.path.clone() {
                    Some(p) => {
                        self.save_to(&p);
                    }
                    None => {
                        // A plain save never carries on with an action a cancelled
                        // "save changes?" left behind.
                        self.shell.after_save = None;
                        self.ask_path(Purpose::SaveAs, ctx)
                    }
                },
                Command::SaveAs => {
                    self.shell.after_save = None;
                    self.ask_path(Purpose::SaveAs, ctx)
                }
                Command::SaveTo(p) => {
                    self.save_to(&p);
                }
                Command::RunAll => self.start_run(None),
                Command::RunSelected => match self.session.selected_variant() {
                    Some(i) => self.start_run(Some(i)),
                    None => self.shell.status = "Select a variant to run it alone.".into(),
                },
                Command::Cancel => {
                    if self.runs.is_running() {
                        self.runs.cancel();
                        self.shell.status = "Run cancelled; finished results are kept.".into();
                    }
                }
                Command::ImportProfile(i) => self.ask_path(Purpose::ImportProfile(i), ctx),
                Command::ExportWindowPng => self.ask_path(Purpose::ExportWindowPng, ctx),
                Command::ExportPlotPng => {
                    // Said before a path is asked for, not after.
                    if self.tab_output.rect.is_none() {
                        self.shell.error = Some((
                            "Nothing to export".into(),
                            format!(
                                "The {} tab has no plot to export; use Export window as PNG \
                                 (Ctrl+Shift+E) or the CSV export for its data.",
                                self.prefs.tab.label()
                            ),
                        ));
                    } else {
                        self.ask_path(Purpose::ExportPlotPng, ctx)
                    }
                }
                Command::ExportCsv => self.ask_path(Purpose::ExportCsv, ctx),
                Command::ExportFigure => match self.figure_kind() {
                    Some(_) => self.exports.figure_dialog.open = true,
                    None => self.no_figure(),
                },
                Command::ExportReport => self.ask_path(Purpose::ExportReport, ctx),
                Command::CopyFigure => match self.figure_job() {
                    Some(job) => {
                        self.shell.status = "Copying the figure...".into();
                        self.exports.figure_dialog.copy(job, ctx);
                    }
                    None => self.no_figure(),
                },
                Command::ShowHelp => {
                    if !matches!(self.shell.help, Some(HelpPage::Doc(_))) {
                        self.shell.help = Some(HelpPage::Doc(0));
                    }
                }
                Command::ToggleTheme => {
                    self.prefs.dark = !self.prefs.dark;
                    ctx.set_theme(if self.prefs.dark {
                        egui::Theme::Dark
                    } else {
                        egui::Theme::Light
                    });
                }
                Command::Quit => {
                    if self.is_dirty() && !self.shell.allow_close {
                        self.shell.confirm = Some(AfterConfirm::Quit);
                    } else {
                        self.shell.allow_close = true;
                        ctx.send_viewport_cmd(ViewportCommand::Close);
                    }
                }
            }
        }
    }

    // --- background results ---------------------------------------------------------
}

/// An edit a field makes when its value is committed.
pub(super) fn is_field_commit(c: &Command) -> bool {
    matches!(
        c,
        Command::Edit(
            Edit::SetDamper(..)
                | Edit::SetRearDamper(..)
                | Edit::SetField { .. }
                | Edit::SetVehicle(..)
                | Edit::SetSettings(_)
                | Edit::SetProjectInfo { .. }
                | Edit::RenameVariant(..)
                | Edit::RenameVehicle(..)
        )
    )
}
