//! File actions of the workbench: open, save, the "save changes first?" guard, paths for
//! dialogs, and the CSV and PNG exports.

use std::path::{Path, PathBuf};
use suspension_print::figure::views::View;

use super::commands::{Command, Selection};
use super::files::Purpose;
use super::state::AfterConfirm;
use super::{
    EXPORT_DENSITY, MAX_RECENT, WorkbenchApp, chrome::slug, defaults, figure_export, offscreen,
    views,
};
use suspension_engine::project::{self, Project};

impl WorkbenchApp {
    pub(super) fn suggested_path(&self, purpose: Purpose) -> PathBuf {
        // The folder last chosen for this purpose; else the project's folder; for the
        // embedded project, `projects/` when the program runs from its repository (where
        // the embedded file lives), else the working folder.
        let project_dir = || {
            self.session
                .path
                .as_ref()
                .and_then(|p| p.parent().map(Path::to_path_buf))
                .filter(|d| d.is_dir())
                .or_else(embedded_project_dir)
                .or_else(|| std::env::current_dir().ok())
                .unwrap_or_default()
        };
        let dir = self
            .prefs
            .last_dirs
            .get(purpose.folder_key())
            .filter(|d| d.is_dir())
            .cloned()
            .unwrap_or_else(project_dir);
        let stem = self
            .session
            .path
            .as_ref()
            .and_then(|p| p.file_stem())
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| slug(&self.session.project.name));
        let name = match purpose {
            Purpose::Open => String::new(),
            // The test's profile file, when it has one.
            Purpose::ImportProfile(i) => self
                .session
                .project
                .settings
                .iso_tests
                .get(i)
                .and_then(|t| t.profile.as_ref())
                .and_then(|p| Path::new(&p.file).file_name())
                .map_or_else(|| "profile.csv".into(), |f| f.to_string_lossy().to_string()),
            Purpose::SaveAs => format!("{stem}.ron"),
            Purpose::ExportWindowPng => format!("{stem}-window.png"),
            Purpose::ExportPlotPng => format!("{stem}-{}.png", self.view_stem()),
            Purpose::ExportCsv => format!("{stem}-{}.csv", self.view_stem()),
            Purpose::ExportReport => format!("{stem}-report.html"),
            Purpose::ExportFigure(f) => {
                // Not the name of the tab's screenshot PNG, which it would replace.
                format!("{stem}-{}-figure.{}", self.view_stem(), f.extension())
            }
        };
        dir.join(name)
    }

    pub(super) fn remember_recent(&mut self, p: &Path) {
        let p = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        self.prefs.recent.retain(|x| x != &p);
        self.prefs.recent.insert(0, p);
        self.prefs.recent.truncate(MAX_RECENT);
    }

    /// Load `path`, replacing the project; on failure show why and keep the project.
    pub(super) fn open_now(&mut self, path: &Path) {
        match project::load_file_with_text(path) {
            Ok((p, text)) => {
                self.runs.reset_names();
                self.session.replace(p, Some(path.to_path_buf()));
                // The text as read: a save keeps its layout and comments.
                self.session.layout = Some(text.into());
                self.remember_recent(path);
                self.shell.status = if self.session.issues.is_empty() {
                    format!("Opened {}.", path.display())
                } else {
                    format!(
                        "Opened {}: {} problem(s) to fix before running.",
                        path.display(),
                        self.session.issues.len()
                    )
                };
                if self.prefs.auto_run {
                    self.start_run(None);
                }
            }
            Err(e) => {
                self.shell.error = Some(("Could not open the project".into(), e.to_string()));
                self.shell.status = format!(
                    "Could not open {}; the current project is unchanged.",
                    path.display()
                );
            }
        }
    }

    /// Save to `path`, then do what waited for the save (`shell.after_save`: a close, an
    /// open, a new project). A save that must first ask about the file's comments keeps it
    /// waiting for the answer; a failed one drops it.
    pub(super) fn save_then_continue(&mut self, path: &Path) {
        if self.save_to(path) {
            if let Some(next) = self.shell.after_save.take() {
                self.continue_after_confirm(next);
            }
        } else if self.shell.layout_warning.is_none() {
            self.shell.after_save = None;
        }
    }

    pub(super) fn save_to(&mut self, path: &Path) -> bool {
        // Profiles named relative to the project keep pointing at the same files.
        let dir = suspension_engine::fsutil::parent_dir(path);
        if self.session.project.settings.base_dir.0.as_deref() != Some(dir.as_path()) {
            self.session.project.relocate(&dir);
        }
        let laid_out =
            match project::laid_out_text(&self.session.project, self.session.layout.as_deref()) {
                Ok(t) => t,
                Err(e) => {
                    self.shell.error = Some(("Could not save the project".into(), e.to_string()));
                    return false;
                }
            };
        // A layout that cannot be kept: say so before the first save loses its comments.
        if let Some(why) = &laid_out.note {
            self.shell.layout_warning =
                Some((path.to_path_buf(), why.clone(), laid_out.dropped.len()));
            return false;
        }
        match suspension_engine::fsutil::write_bytes_atomic(path, laid_out.text.as_bytes()) {
            Ok(()) => {
                self.session.saved_as(path, &laid_out.text);
                self.remember_recent(path);
                self.shell.status = match laid_out.dropped.len() {
                    0 => format!("Saved {}.", path.display()),
                    n => format!(
                        "Saved {}; {n} comment(s) inside removed or replaced values left out.",
                        path.display()
                    ),
                };
                true
            }
            Err(e) => {
                self.shell.error = Some((
                    "Could not save the project".into(),
                    format!("{}: {e}", path.display()),
                ));
                false
            }
        }
    }

    /// The current tab's data as CSV with its sidecar `<name>.csv.json` (what it is, from
    /// which project and settings, every column's unit and meaning), formatted and written
    /// on a worker thread (a long random-road series is millions of numbers). The time
    /// series are shared, not copied.
    pub(super) fn export_csv(&mut self, path: &Path) {
        let (tab, project, results, opts, file) = (
            self.prefs.tab,
            self.session.project.clone(),
            self.runs.results().clone(),
            self.prefs.view.clone(),
            self.session.path.clone(),
        );
        self.shell.status = format!("Exporting {}...", path.display());
        let ctx = self.egui_ctx.clone();
        self.exports.exporter.save_csv_async(
            move || views::tab_export(tab, &project, &results, &opts, file.as_deref()),
            path.to_path_buf(),
            &ctx,
        );
    }

    /// The current tab's figure as the window shows it, ready for a worker; `None` when
    /// the tab has none (the Studies tab of a project without studies).
    pub(super) fn figure_job(&self) -> Option<figure_export::FigureJob> {
        let (p, r, opts) = (&self.session.project, self.runs.results(), &self.prefs.view);
        let kind = self.figure_kind()?;
        let mut opts = opts.clone();
        if self.prefs.tab == View::Loops && opts.loops_variant.is_none() {
            opts.loops_variant = self
                .session
                .selected_variant()
                .and_then(|i| p.variants.get(i))
                .map(|v| v.name.clone());
        }
        let view =
            figure_export::view_of(&self.egui_ctx, kind, p, r, &opts, self.prefs.figure.zoom);
        Some(figure_export::FigureJob {
            kind,
            project: p.clone(),
            results: r.clone(),
            view,
            settings: self.prefs.figure.clone(),
        })
    }

    /// The current tab's figure kind, without preparing the figure (the suggested file
    /// name and the dialog ask for it every frame).
    /// The stem of the files made of the shown view: its figure's slug, the command line's
    /// name for the same figure (`time-iso-1`).
    fn view_stem(&self) -> String {
        self.prefs
            .tab
            .file_stem(&self.session.project, self.runs.results(), &self.prefs.view)
    }

    pub(super) fn figure_kind(&self) -> Option<suspension_print::figure::FigureKind> {
        figure_export::kind_of(
            self.prefs.tab,
            &self.session.project,
            self.runs.results(),
            &self.prefs.view,
        )
    }

    pub(super) fn no_figure(&mut self) {
        self.shell.error = Some((
            "Nothing to export".into(),
            format!(
                "The {} tab has no figure to export.",
                self.prefs.tab.label()
            ),
        ));
    }

    /// The current tab's figure, drawn, converted and written on a worker thread.
    pub(super) fn export_figure(&mut self, path: &Path) {
        let Some(job) = self.figure_job() else {
            self.no_figure();
            return;
        };
        self.shell.status = format!("Exporting {}...", path.display());
        let ctx = self.egui_ctx.clone();
        self.exports
            .exporter
            .save_bytes_async(move || job.bytes(), path.to_path_buf(), &ctx);
    }

    /// The study report of the results shown (no re-run): the HTML made and written on a
    /// worker thread. Results still computing or stale are reported as they are; the
    /// status line says so.
    pub(super) fn export_report(&mut self, path: &Path) {
        let (project, results, source) = (
            self.session.project.clone(),
            self.runs.results().clone(),
            self.session.path.clone(),
        );
        let partial = self.runs.is_running()
            || results
                .variants
                .iter()
                .any(|v| v.is_stale() || !v.is_fresh());
        self.shell.status = format!(
            "Exporting {}{}...",
            path.display(),
            if partial {
                " (some results are not complete or stale: the report shows them as they are)"
            } else {
                ""
            }
        );
        let ctx = self.egui_ctx.clone();
        self.exports.exporter.save_text_async(
            move || {
                let meta = suspension_print::report::ReportMeta::now(
                    &suspension_engine::pipeline::Analysis::ALL,
                );
                suspension_print::report::html(&project, source.as_deref(), &results, &meta)
                    .map_err(|e| e.to_string())
            },
            path.to_path_buf(),
            &ctx,
        );
    }

    pub(super) fn on_path_chosen(&mut self, purpose: Purpose, path: PathBuf) {
        // The folder is where the next dialog of this kind starts.
        if let Some(dir) = path.parent().filter(|d| d.is_dir()) {
            let dir = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
            self.prefs
                .last_dirs
                .insert(purpose.folder_key().into(), dir);
        }
        match purpose {
            Purpose::Open => match self.shell.open_asked_with.take() {
                Some(before) if before != self.session.project => {
                    self.guarded(AfterConfirm::OpenPath(path))
                }
                _ => self.open_now(&path),
            },
            Purpose::SaveAs => self.save_then_continue(&path),
            Purpose::ExportWindowPng => self.exports.pending_png = Some((path, purpose)),
            Purpose::ExportPlotPng => {
                if self.tab_output.rect.is_none() {
                    self.shell.error = Some((
                        "Nothing to export".into(),
                        "This tab has no plot to export.".into(),
                    ));
                } else {
                    self.exports.pending_png = Some((path, purpose));
                }
            }
            Purpose::ExportCsv => self.export_csv(&path),
            Purpose::ExportFigure(_) => self.export_figure(&path),
            Purpose::ExportReport => self.export_report(&path),
            Purpose::ImportProfile(i) => self.import_profile(i, &path),
        }
    }

    /// Make `path` the measured profile of ISO test `i`, written relative to the project
    /// file's folder when it is inside it.
    fn import_profile(&mut self, i: usize, path: &Path) {
        let mut s = self.session.project.settings.clone();
        let Some(t) = s.iso_tests.get_mut(i) else {
            return;
        };
        let base = self
            .session
            .path
            .as_ref()
            .map(|p| suspension_engine::fsutil::parent_dir(p))
            .or_else(|| std::env::current_dir().ok());
        let abs = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        let shown = base
            .and_then(|b| b.canonicalize().ok())
            .and_then(|b| abs.strip_prefix(&b).ok().map(Path::to_path_buf))
            .unwrap_or(abs);
        let profile = t.profile.get_or_insert_with(Default::default);
        profile.file = shown.display().to_string();
        self.shell.status = format!("ISO test {}: profile {}", i + 1, profile.file);
        self.queue.push(super::commands::Command::Edit(
            super::commands::Edit::SetSettings(Box::new(s)),
        ));
    }

    pub(super) fn ask_path(&mut self, purpose: Purpose, ctx: &egui::Context) {
        let suggested = self.suggested_path(purpose);
        if purpose == Purpose::Open {
            // The window stays editable while the dialog is open: remember the project as
            // it was, so edits made meanwhile are not dropped without asking.
            self.shell.open_asked_with = Some(self.session.project.clone());
        }
        self.shell.dialogs.request(purpose, &suggested, ctx);
    }

    pub(super) fn continue_after_confirm(&mut self, a: AfterConfirm) {
        match a {
            AfterConfirm::New => self.replace_project(defaults::new_project()),
            AfterConfirm::Open => {
                let ctx = self.egui_ctx.clone();
                self.ask_path(Purpose::Open, &ctx);
            }
            AfterConfirm::OpenPath(p) => self.open_now(&p),
            AfterConfirm::Quit => {
                self.shell.allow_close = true;
                self.queue.push(Command::Quit);
            }
        }
    }

    pub(super) fn replace_project(&mut self, p: Project) {
        self.runs.reset_names();
        self.session.replace(p, None);
        self.session.selection = Selection::Project;
        self.shell.status = "New project.".into();
    }

    /// Ask "save changes?" first when the project is dirty.
    pub(super) fn guarded(&mut self, a: AfterConfirm) {
        if self.is_dirty() && !self.shell.allow_close {
            self.shell.confirm = Some(a);
        } else {
            self.continue_after_confirm(a);
        }
    }

    /// Draw the window (or the current tab, cropped to its plots) again off-screen at
    /// `EXPORT_DENSITY` times the screen density; tessellation, the GPU pass, the read-back
    /// and the PNG encoding run on a worker.
    pub(super) fn export_offscreen(
        &mut self,
        ctx: &egui::Context,
        rs: &eframe::egui_wgpu::RenderState,
        path: PathBuf,
        purpose: Purpose,
    ) {
        let ppp = ctx.pixels_per_point() * EXPORT_DENSITY;
        self.exports.offscreen = true;
        let saved_queue = std::mem::take(&mut self.queue);
        let saved_output = self.tab_output.clone();
        let (prepared, crop) = if purpose == Purpose::ExportPlotPng {
            let size = self.central_rect.size();
            let p = offscreen::prepare(rs, ctx, size, ppp, &mut |ui| {
                egui::CentralPanel::default().show(ui, |ui| self.central(ui));
            });
            let crop = self
                .tab_output
                .rect
                .map(|r| r.expand2(egui::vec2(6.0, 2.0)));
            (p, crop)
        } else {
            let size = ctx.content_rect().size();
            (
                offscreen::prepare(rs, ctx, size, ppp, &mut |ui| self.draw(ui)),
                None,
            )
        };
        self.queue = saved_queue;
        self.tab_output = saved_output;
        self.exports.offscreen = false;
        match prepared {
            Ok(p) if purpose != Purpose::ExportPlotPng || crop.is_some() => {
                self.shell.status = format!("Exporting {}...", path.display());
                self.exports
                    .exporter
                    .save_rendered_async(p, rs.clone(), crop, path, ctx);
            }
            Ok(_) => {
                self.shell.error =
                    Some(("Could not export".into(), "the plot was not drawn".into()));
            }
            Err(e) => self.shell.error = Some(("Could not export".into(), e)),
        }
    }
}

/// The folder of the embedded project's file when the program runs from its repository:
/// `projects/` of the working folder when it holds `book-motorcycle.ron`.
fn embedded_project_dir() -> Option<PathBuf> {
    let dir = std::env::current_dir().ok()?.join("projects");
    dir.join("book-motorcycle.ron")
        .is_file()
        .then(|| std::path::absolute(&dir).unwrap_or(dir))
}
