//! The desktop workbench (egui/eframe). Everything egui lives in this module; the engine
//! is only called, through `engine`, from background jobs.
//!
//! Data flows one way: project document -> jobs -> results -> plots. Panels push
//! `Command`s while drawing and `WorkbenchApp::apply_queue` applies them once per frame;
//! that is where undo/redo and the dirty flag live.

pub mod commands;
pub mod defaults;
pub mod export;
pub mod files;
pub mod offscreen;
pub mod panels;
pub mod runs;
pub mod views;
pub mod widgets;

/// The engine's run pipeline, as the window uses it.
pub mod engine {
    pub use crate::analysis::*;
    pub use crate::pipeline::*;
}

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui::{Button, Color32, RichText, Ui, ViewportCommand};

use commands::{Action, Command, Edit, Selection, Tab, action_of, actions};
use engine::Analysis;
use files::{Dialogs, Purpose};
use runs::Runs;
use views::{TabOutput, ViewCtx, ViewOptions};

use crate::project::{self, Project, ValidationIssue};

/// Preferences kept by eframe between sessions (never the project itself).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Prefs {
    pub recent: Vec<PathBuf>,
    pub dark: bool,
    pub auto_run: bool,
    pub tab: Tab,
    pub view: ViewOptions,
    /// Frame build time in the status bar.
    pub show_frame_time: bool,
}

impl Default for Prefs {
    fn default() -> Self {
        Prefs {
            recent: Vec::new(),
            dark: true,
            auto_run: true,
            tab: Tab::ComfortFr,
            view: ViewOptions::default(),
            show_frame_time: true,
        }
    }
}

const MAX_RECENT: usize = 10;

/// How the app starts.
#[derive(Clone, Debug, Default)]
pub struct Startup {
    /// Open this file (errors are shown, the default project stays).
    pub path: Option<PathBuf>,
    /// Start on this project instead of the default one.
    pub project: Option<Project>,
    /// Ignore stored preferences (tests).
    pub fresh_prefs: bool,
    /// Ask for paths with the in-app field instead of the system file dialog.
    pub in_app_file_prompt: bool,
    /// Override the stored auto-run preference (tests start with it off).
    pub auto_run: Option<bool>,
}

struct UndoEntry {
    project: Project,
    label: String,
    merge: Option<String>,
    at: Instant,
}

/// An action waiting for the answer to "save changes first?".
#[derive(Clone, Debug, PartialEq)]
enum AfterConfirm {
    New,
    Open,
    OpenPath(PathBuf),
    Quit,
}

pub struct WorkbenchApp {
    project: Project,
    /// The project as last loaded or saved; dirty = different from it.
    saved: Project,
    path: Option<PathBuf>,
    undo: Vec<UndoEntry>,
    redo: Vec<UndoEntry>,
    selection: Selection,
    runs: Runs,
    /// The variant changed last (it runs first).
    last_edited: Option<usize>,
    issues: Vec<ValidationIssue>,
    prefs: Prefs,
    queue: Vec<Command>,
    status: String,
    error: Option<(String, String)>,
    confirm: Option<AfterConfirm>,
    /// Continue with this once the pending Save As succeeds.
    after_save: Option<AfterConfirm>,
    /// The project when an Open dialog was requested.
    open_asked_with: Option<Project>,
    dialogs: Dialogs,
    exporter: export::Exporter,
    allow_close: bool,
    egui_ctx: egui::Context,
    title: String,
    actions: Vec<Action>,
    tab_output: TabOutput,
    run_started: Option<Instant>,
    /// When auto-run starts the next run (a short pause after the last drag step).
    auto_run_at: Option<Instant>,
    /// A PNG export waiting for the end of the frame.
    pending_png: Option<(PathBuf, Purpose)>,
    /// Outer rect of the central panel last frame.
    central_rect: egui::Rect,
    /// Whole-frame time of the last frame (build, tessellation, paint), ms; the UI build
    /// alone where the integration does not report it.
    pub frame_ms: f32,
    /// Largest whole-frame time of the last 60 frames, ms.
    pub frame_max_ms: f32,
    /// Field path of the last damper coefficient changed (cross-field messages go there).
    changed_field: Option<String>,
    /// Drawing an off-screen export: commands are not applied meanwhile.
    offscreen: bool,
    /// The help page open, if any.
    help: Option<HelpPage>,
    frame_history: std::collections::VecDeque<f32>,
}

/// Pause after the last step of a drag before auto-run starts (a typed value, a click or a
/// menu choice starts it at once).
const AUTO_RUN_DRAG_PAUSE: Duration = Duration::from_millis(120);

/// Exports are drawn at this multiple of the screen's pixel density.
pub const EXPORT_DENSITY: f32 = 2.0;

impl WorkbenchApp {
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup) -> WorkbenchApp {
        let prefs: Prefs = if startup.fresh_prefs {
            Prefs::default()
        } else {
            cc.storage
                .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
                .unwrap_or_default()
        };
        let mut prefs = prefs;
        if let Some(a) = startup.auto_run {
            prefs.auto_run = a;
        }
        let project = startup
            .project
            .unwrap_or_else(project::examples::default_project);
        let mut app = WorkbenchApp {
            saved: project.clone(),
            issues: project::validate(&project),
            project,
            path: None,
            undo: Vec::new(),
            redo: Vec::new(),
            selection: Selection::Project,
            runs: Runs::new(cc.egui_ctx.clone()),
            last_edited: None,
            prefs,
            queue: Vec::new(),
            status: "Ready. Press F5 to run every analysis.".into(),
            error: None,
            confirm: None,
            after_save: None,
            open_asked_with: None,
            dialogs: Dialogs::new(),
            exporter: export::Exporter::default(),
            allow_close: false,
            egui_ctx: cc.egui_ctx.clone(),
            title: String::new(),
            actions: actions(),
            tab_output: TabOutput::default(),
            run_started: None,
            auto_run_at: None,
            pending_png: None,
            central_rect: egui::Rect::NOTHING,
            frame_ms: 0.0,
            frame_max_ms: 0.0,
            frame_history: Default::default(),
            changed_field: None,
            offscreen: false,
            help: None,
        };
        if !app.project.variants.is_empty() {
            app.selection = Selection::Variant(0);
        }
        if startup.in_app_file_prompt {
            app.dialogs.no_service = true;
        }
        install_fonts(&cc.egui_ctx);
        // A blinking cursor repaints the whole window twice a second for as long as a field
        // has focus, which costs a software renderer a large part of a core: it stays lit.
        cc.egui_ctx
            .all_styles_mut(|s| s.visuals.text_cursor.blink = false);
        cc.egui_ctx.set_theme(if app.prefs.dark {
            egui::Theme::Dark
        } else {
            egui::Theme::Light
        });
        if let Some(p) = startup.path {
            app.open_now(&p);
        }
        app
    }

    // --- read access (tests, CLI helpers) -------------------------------------------

    pub fn project(&self) -> &Project {
        &self.project
    }
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
    /// What the engine assembled from the results so far.
    pub fn results(&self) -> &crate::pipeline::RunResults {
        self.runs.results()
    }
    pub fn runs(&self) -> &Runs {
        &self.runs
    }
    /// Every job started so far, as (variant, analysis); the trade-off sweep's have none.
    pub fn jobs_started(&self) -> &[(Option<String>, Analysis)] {
        &self.runs.started_log
    }
    pub fn is_running(&self) -> bool {
        self.runs.is_running()
    }
    pub fn is_dirty(&self) -> bool {
        self.project != self.saved
    }
    pub fn error_message(&self) -> Option<&str> {
        self.error.as_ref().map(|e| e.1.as_str())
    }
    pub fn status(&self) -> &str {
        &self.status
    }
    pub fn tab_output(&self) -> &TabOutput {
        &self.tab_output
    }
    pub fn tab(&self) -> Tab {
        self.prefs.tab
    }
    pub fn selection(&self) -> Selection {
        self.selection
    }
    pub fn issues(&self) -> &[ValidationIssue] {
        &self.issues
    }
    pub fn view_options_mut(&mut self) -> &mut ViewOptions {
        &mut self.prefs.view
    }
    pub fn set_auto_run(&mut self, on: bool) {
        self.prefs.auto_run = on;
    }
    pub fn progress(&self) -> Option<&runs::RunProgress> {
        self.runs.progress.as_ref()
    }
    pub fn active_workers(&self) -> usize {
        self.runs.active_workers()
    }
    /// Whether work for the result `key` is queued or running.
    pub fn in_flight(&self, key: engine::ResultKey) -> bool {
        self.runs.in_flight(key)
    }
    pub fn prefs_mut(&mut self) -> &mut Prefs {
        &mut self.prefs
    }
    /// Replace the status line (tests use it to make snapshots independent of timings).
    pub fn set_status(&mut self, s: impl Into<String>) {
        self.status = s.into();
    }

    /// Queue a command; it is applied at the end of the next frame.
    pub fn push(&mut self, c: Command) {
        self.queue.push(c);
    }

    // --- files -----------------------------------------------------------------------

    fn file_label(&self) -> String {
        self.path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_else(|| {
                if self.project.name.trim().is_empty() {
                    "Untitled".into()
                } else {
                    self.project.name.clone()
                }
            })
    }

    fn suggested_path(&self, purpose: Purpose) -> PathBuf {
        // The project's folder; for the embedded project, the folder of the file opened
        // last, else the home folder (not the program's working directory).
        let dir = self
            .path
            .as_ref()
            .or(self.prefs.recent.first())
            .and_then(|p| p.parent().map(Path::to_path_buf))
            .filter(|d| d.is_dir())
            .or_else(|| std::env::var_os("HOME").map(PathBuf::from))
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_default();
        let stem = self
            .path
            .as_ref()
            .and_then(|p| p.file_stem())
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| slug(&self.project.name));
        let name = match purpose {
            Purpose::Open => String::new(),
            Purpose::SaveAs => format!("{stem}.ron"),
            Purpose::ExportWindowPng => format!("{stem}-window.png"),
            Purpose::ExportPlotPng => format!("{stem}-{}.png", self.prefs.tab.slug()),
            Purpose::ExportCsv => format!("{stem}-{}.csv", self.prefs.tab.slug()),
        };
        dir.join(name)
    }

    fn remember_recent(&mut self, p: &Path) {
        let p = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        self.prefs.recent.retain(|x| x != &p);
        self.prefs.recent.insert(0, p);
        self.prefs.recent.truncate(MAX_RECENT);
    }

    /// Load `path`, replacing the project; on failure show why and keep the project.
    fn open_now(&mut self, path: &Path) {
        match project::load_file(path) {
            Ok(p) => {
                self.runs.reset_names();
                self.issues = project::validate(&p);
                self.saved = p.clone();
                self.project = p;
                self.path = Some(path.to_path_buf());
                self.undo.clear();
                self.redo.clear();
                self.selection = if self.project.variants.is_empty() {
                    Selection::Project
                } else {
                    Selection::Variant(0)
                };
                self.remember_recent(path);
                self.status = if self.issues.is_empty() {
                    format!("Opened {}.", path.display())
                } else {
                    format!(
                        "Opened {}: {} problem(s) to fix before running.",
                        path.display(),
                        self.issues.len()
                    )
                };
                if self.prefs.auto_run {
                    self.start_run(None);
                }
            }
            Err(e) => {
                self.error = Some(("Could not open the project".into(), e.to_string()));
                self.status = format!(
                    "Could not open {}; the current project is unchanged.",
                    path.display()
                );
            }
        }
    }

    fn save_to(&mut self, path: &Path) -> bool {
        match project::save_file(&self.project, path) {
            Ok(()) => {
                self.saved = self.project.clone();
                self.path = Some(path.to_path_buf());
                self.remember_recent(path);
                self.status = format!("Saved {}.", path.display());
                true
            }
            Err(e) => {
                self.error = Some(("Could not save the project".into(), e.to_string()));
                false
            }
        }
    }

    /// The current tab's data as CSV, formatted and written on a worker thread (a long
    /// random-road series is millions of numbers). The time series are shared, not copied.
    fn export_csv(&mut self, path: &Path) {
        let (tab, project, results) = (
            self.prefs.tab,
            self.project.clone(),
            self.runs.results().clone(),
        );
        self.status = format!("Exporting {}...", path.display());
        let ctx = self.egui_ctx.clone();
        self.exporter.save_text_async(
            move || views::tab_csv(tab, &project, &results),
            path.to_path_buf(),
            &ctx,
        );
    }

    fn on_path_chosen(&mut self, purpose: Purpose, path: PathBuf) {
        match purpose {
            Purpose::Open => match self.open_asked_with.take() {
                Some(before) if before != self.project => {
                    self.guarded(AfterConfirm::OpenPath(path))
                }
                _ => self.open_now(&path),
            },
            Purpose::SaveAs => {
                if self.save_to(&path)
                    && let Some(next) = self.after_save.take()
                {
                    self.continue_after_confirm(next);
                }
            }
            Purpose::ExportWindowPng => self.pending_png = Some((path, purpose)),
            Purpose::ExportPlotPng => {
                if self.tab_output.rect.is_none() {
                    self.error = Some((
                        "Nothing to export".into(),
                        "This tab has no plot to export.".into(),
                    ));
                } else {
                    self.pending_png = Some((path, purpose));
                }
            }
            Purpose::ExportCsv => self.export_csv(&path),
        }
    }

    fn ask_path(&mut self, purpose: Purpose, ctx: &egui::Context) {
        let suggested = self.suggested_path(purpose);
        if purpose == Purpose::Open {
            // The window stays editable while the dialog is open: remember the project as
            // it was, so edits made meanwhile are not dropped without asking.
            self.open_asked_with = Some(self.project.clone());
        }
        self.dialogs.request(purpose, &suggested, ctx);
    }

    fn continue_after_confirm(&mut self, a: AfterConfirm) {
        match a {
            AfterConfirm::New => self.replace_project(defaults::new_project()),
            AfterConfirm::Open => {
                let ctx = self.egui_ctx.clone();
                self.ask_path(Purpose::Open, &ctx);
            }
            AfterConfirm::OpenPath(p) => self.open_now(&p),
            AfterConfirm::Quit => {
                self.allow_close = true;
                self.queue.push(Command::Quit);
            }
        }
    }

    fn replace_project(&mut self, p: Project) {
        self.runs.reset_names();
        self.issues = project::validate(&p);
        self.saved = p.clone();
        self.project = p;
        self.path = None;
        self.undo.clear();
        self.redo.clear();
        self.selection = Selection::Project;
        self.status = "New project.".into();
    }

    /// Ask "save changes?" first when the project is dirty.
    fn guarded(&mut self, a: AfterConfirm) {
        if self.is_dirty() && !self.allow_close {
            self.confirm = Some(a);
        } else {
            self.continue_after_confirm(a);
        }
    }

    // --- running ---------------------------------------------------------------------

    /// Run what is missing for every variant (`None`) or one variant. The variant edited
    /// last runs first.
    fn start_run(&mut self, only: Option<usize>) {
        let n = self.project.variants.len();
        let candidates: Vec<usize> = match only {
            // The reference too (if it has not run yet): the indexes need it.
            Some(i) if i < n => {
                let mut v = vec![i];
                if let Some(r) = engine::reference_index(&self.project)
                    && r != i
                {
                    v.push(r);
                }
                v
            }
            Some(_) => Vec::new(),
            None => {
                let mut v: Vec<usize> = (0..n).collect();
                if let Some(e) = self.last_edited.filter(|e| *e < n) {
                    v.retain(|i| *i != e);
                    v.insert(0, e);
                }
                v
            }
        };
        let mut skipped = Vec::new();
        let runnable: Vec<usize> = candidates
            .into_iter()
            .filter(|i| {
                let bad = self.issues.iter().any(|x| x.variant() == Some(*i));
                if bad {
                    skipped.push(self.project.variants[*i].name.clone());
                }
                !bad
            })
            .collect();
        if let Some(first) = self.issues.iter().find(|x| x.blocks_every_variant()) {
            self.status = format!("Fix the problems marked in red before running ({first}).");
            return;
        }
        let request = engine::Request {
            variants: runnable,
            analyses: vec![Analysis::Alg1, Analysis::Bump, Analysis::Noise],
            tradeoff: only.is_none(),
        };
        let (started, problems) = self.runs.start(&self.project, &request);
        if started == 0 && self.runs.is_running() {
            // Nothing new to compute: the run in progress goes on untouched.
            self.status = "Nothing new to run; the current run continues.".into();
            return;
        }
        self.run_started = Some(Instant::now());
        let mut msg = if started == 0 {
            "Every result is up to date.".to_string()
        } else {
            format!("Running {started} simulation job(s)...")
        };
        if !skipped.is_empty() {
            msg.push_str(&format!(" Skipped (invalid): {}.", skipped.join(", ")));
        }
        if !problems.is_empty() {
            msg.push_str(&format!(" {}", problems.join("; ")));
        }
        self.status = msg;
    }

    fn selected_variant(&self) -> Option<usize> {
        match self.selection {
            Selection::Variant(i) => Some(i),
            _ => None,
        }
    }

    // --- commands --------------------------------------------------------------------

    fn apply_edit(&mut self, e: Edit) {
        let before = self.project.clone();
        let edited = e.variant();
        if let Edit::SetDamper(i, d) = &e {
            self.changed_field = changed_damper_field(*i, before.variants.get(*i).map(|v| &v.damper), d);
        }
        let merge = e.merge_key();
        let label = e.label();
        match e.apply(&mut self.project) {
            Err(msg) => {
                self.project = before;
                self.status = msg;
            }
            Ok(sel) => {
                if let Some(s) = sel {
                    self.selection = s;
                }
                if self.project == before {
                    return;
                }
                let now = Instant::now();
                let merged = match self.undo.last_mut() {
                    Some(u)
                        if merge.is_some()
                            && u.merge == merge
                            && u.at.elapsed() < Duration::from_millis(1500) =>
                    {
                        u.at = now;
                        true
                    }
                    _ => false,
                };
                if !merged {
                    self.undo.push(UndoEntry {
                        project: before,
                        label,
                        merge,
                        at: now,
                    });
                }
                self.redo.clear();
                if edited.is_some() {
                    self.last_edited = edited;
                }
                self.after_change();
            }
        }
    }

    fn after_change(&mut self) {
        self.issues = project::validate(&self.project);
        self.clamp_selection();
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

    /// The issues as the editor shows them: a cross-field rule at the field just changed.
    fn shown_issues(&self) -> Vec<ValidationIssue> {
        let mut out = self.issues.clone();
        if let Some(changed) = &self.changed_field {
            for i in &mut out {
                if i.related.iter().any(|r| r == changed) {
                    let at = std::mem::replace(&mut i.path, changed.clone());
                    i.related = vec![at];
                }
            }
        }
        out
    }

    fn clamp_selection(&mut self) {
        self.selection = match self.selection {
            Selection::Variant(i) if i >= self.project.variants.len() => {
                if self.project.variants.is_empty() {
                    Selection::Project
                } else {
                    Selection::Variant(self.project.variants.len() - 1)
                }
            }
            Selection::Vehicle(i) if i >= self.project.vehicles.len() => Selection::Project,
            s => s,
        };
    }

    fn undo_redo(&mut self, undo: bool) {
        let (from, to) = if undo {
            (&mut self.undo, &mut self.redo)
        } else {
            (&mut self.redo, &mut self.undo)
        };
        let Some(entry) = from.pop() else {
            return;
        };
        let current = std::mem::replace(&mut self.project, entry.project);
        to.push(UndoEntry {
            project: current,
            label: entry.label.clone(),
            merge: None,
            at: Instant::now(),
        });
        // The next edit starts a step of its own instead of merging into the entry now on
        // top of the undo stack.
        if let Some(top) = self.undo.last_mut() {
            top.merge = None;
        }
        self.status = format!("{} {}.", if undo { "Undid" } else { "Redid" }, entry.label);
        self.after_change();
    }

    /// Apply the queued commands now (not while an off-screen export draws). Returns
    /// whether anything was applied.
    fn apply_now(&mut self, ctx: &egui::Context) -> bool {
        if self.offscreen || self.queue.is_empty() {
            return false;
        }
        self.apply_queue(ctx);
        true
    }

    fn apply_queue(&mut self, ctx: &egui::Context) {
        let queue = std::mem::take(&mut self.queue);
        for c in queue {
            match c {
                Command::Edit(e) => self.apply_edit(e),
                Command::Undo => self.undo_redo(true),
                Command::Redo => self.undo_redo(false),
                Command::Select(s) => self.selection = s,
                Command::SetTab(t) => self.prefs.tab = t,
                Command::New => self.guarded(AfterConfirm::New),
                Command::Open => self.guarded(AfterConfirm::Open),
                Command::OpenPath(p) => self.guarded(AfterConfirm::OpenPath(p)),
                Command::Save => match self.path.clone() {
                    Some(p) => {
                        self.save_to(&p);
                    }
                    None => {
                        // A plain save never carries on with an action a cancelled
                        // "save changes?" left behind.
                        self.after_save = None;
                        self.ask_path(Purpose::SaveAs, ctx)
                    }
                },
                Command::SaveAs => {
                    self.after_save = None;
                    self.ask_path(Purpose::SaveAs, ctx)
                }
                Command::SaveTo(p) => {
                    self.save_to(&p);
                }
                Command::RunAll => self.start_run(None),
                Command::RunSelected => match self.selected_variant() {
                    Some(i) => self.start_run(Some(i)),
                    None => self.status = "Select a variant to run it alone.".into(),
                },
                Command::Cancel => {
                    if self.runs.is_running() {
                        self.runs.cancel();
                        self.status = "Run cancelled; finished results are kept.".into();
                    }
                }
                Command::ExportWindowPng => self.ask_path(Purpose::ExportWindowPng, ctx),
                Command::ExportPlotPng => {
                    // Said before a path is asked for, not after.
                    if self.tab_output.rect.is_none() {
                        self.error = Some((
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
                Command::ToggleTheme => {
                    self.prefs.dark = !self.prefs.dark;
                    ctx.set_theme(if self.prefs.dark {
                        egui::Theme::Dark
                    } else {
                        egui::Theme::Light
                    });
                }
                Command::Quit => {
                    if self.is_dirty() && !self.allow_close {
                        self.confirm = Some(AfterConfirm::Quit);
                    } else {
                        self.allow_close = true;
                        ctx.send_viewport_cmd(ViewportCommand::Close);
                    }
                }
            }
        }
    }

    // --- background results ---------------------------------------------------------

    fn poll_background(&mut self) {
        let poll = self.runs.poll(&self.project);
        if poll.finished {
            let secs = self
                .run_started
                .map(|t| t.elapsed().as_secs_f64())
                .unwrap_or(0.0);
            self.status = match poll.failures.first() {
                None => format!("Run finished in {secs:.1} s."),
                Some(first) => format!(
                    "Run finished in {secs:.1} s with {} failure(s): {first}",
                    poll.failures.len()
                ),
            };
        }
        let all = [
            Purpose::Open,
            Purpose::SaveAs,
            Purpose::ExportWindowPng,
            Purpose::ExportPlotPng,
            Purpose::ExportCsv,
        ];
        let paths: Vec<(Purpose, PathBuf)> =
            all.iter().map(|p| (*p, self.suggested_path(*p))).collect();
        let suggested = |p: Purpose| {
            paths
                .iter()
                .find(|(q, _)| *q == p)
                .map(|(_, path)| path.clone())
                .unwrap_or_default()
        };
        if let Some((purpose, path)) = self.dialogs.poll(&suggested) {
            self.on_path_chosen(purpose, path);
        }
        for r in self.exporter.poll() {
            match r {
                Ok(p) => self.status = format!("Exported {}.", p.display()),
                Err(e) => self.error = Some(("Could not export".into(), e)),
            }
        }
    }

    fn modal_open(&self) -> bool {
        self.confirm.is_some() || self.error.is_some() || self.dialogs.prompt.is_some()
    }

    fn handle_input(&mut self, ctx: &egui::Context) {
        // Files dropped on the window.
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if !dropped.is_empty() {
            match dropped
                .iter()
                .find(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ron")))
            {
                Some(p) => self.queue.push(Command::OpenPath(p.clone())),
                None => {
                    self.status =
                        "Only .ron project files can be opened by dropping them here.".into()
                }
            }
        }
        // While files hover over the window, say what dropping will do.
        let hovering = ctx.input(|i| !i.raw.hovered_files.is_empty());
        if hovering {
            let painter = ctx.layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("drop-overlay"),
            ));
            let rect = ctx.content_rect();
            painter.rect_filled(rect, 0.0, Color32::from_black_alpha(160));
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a .ron project file to open it",
                egui::FontId::proportional(24.0),
                Color32::WHITE,
            );
        }
        // Closing the window with unsaved changes asks first.
        if ctx.input(|i| i.viewport().close_requested()) && self.is_dirty() && !self.allow_close {
            ctx.send_viewport_cmd(ViewportCommand::CancelClose);
            self.confirm = Some(AfterConfirm::Quit);
        }
        if self.modal_open() {
            return;
        }
        let typing = ctx.egui_wants_keyboard_input();
        // Shortcuts with more modifiers first: Shift+F5 must not be taken as F5.
        let mut order: Vec<&Action> = self
            .actions
            .iter()
            .filter(|a| a.shortcut.is_some())
            .collect();
        order.sort_by_key(|a| {
            let m = a.shortcut.map(|s| s.modifiers).unwrap_or_default();
            std::cmp::Reverse(u8::from(m.shift) + u8::from(m.ctrl || m.command) + u8::from(m.alt))
        });
        for a in order {
            let Some(sc) = a.shortcut else { continue };
            let skip = match a.command {
                Command::Undo | Command::Redo => typing,
                Command::Cancel => !self.runs.is_running(),
                _ => false,
            };
            if skip {
                continue;
            }
            if ctx.input_mut(|i| i.consume_shortcut(&sc)) {
                self.queue.push(a.command.clone());
            }
        }
    }

    // --- drawing ---------------------------------------------------------------------

    fn action_button(&mut self, ui: &mut Ui, c: Command, enabled: bool) {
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

    fn menu_bar(&mut self, ui: &mut Ui) {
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
                ui.separator();
                self.action_button(ui, Command::Quit, true);
            });
            ui.menu_button("Edit", |ui| {
                let undo = !self.undo.is_empty();
                let redo = !self.redo.is_empty();
                self.action_button(ui, Command::Undo, undo);
                self.action_button(ui, Command::Redo, redo);
                if let Some(u) = self.undo.last() {
                    ui.label(RichText::new(format!("last change: {}", u.label)).weak());
                }
            });
            ui.menu_button("Run", |ui| {
                let running = self.runs.is_running();
                self.action_button(ui, Command::RunAll, true);
                let sel = self.selected_variant().is_some();
                self.action_button(ui, Command::RunSelected, sel);
                self.action_button(ui, Command::Cancel, running);
                ui.separator();
                ui.checkbox(&mut self.prefs.auto_run, "Auto-run on edit");
            });
            ui.menu_button("View", |ui| {
                for t in Tab::ALL {
                    if ui
                        .selectable_label(self.prefs.tab == t, t.label())
                        .clicked()
                    {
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
                if ui.button("Conventions...").clicked() {
                    self.help = Some(HelpPage::Conventions);
                    ui.close();
                }
                if ui.button("About...").clicked() {
                    self.help = Some(HelpPage::About);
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

    fn toolbar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let running = self.runs.is_running();
            if ui
                .button("Run all")
                .on_hover_text("Run every analysis that is not up to date (F5)")
                .clicked()
            {
                self.queue.push(Command::RunAll);
            }
            let sel = self.selected_variant();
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
                let left = p
                    .time_left()
                    .map(|d| format!(", about {} left", fmt_duration(d)))
                    .unwrap_or_default();
                let text = format!(
                    "{} - {:.0} % ({}/{} tasks){left}",
                    p.current,
                    p.fraction() * 100.0,
                    p.tasks_done,
                    p.tasks_total
                );
                ui.add(
                    egui::ProgressBar::new(p.fraction())
                        .text(text)
                        .desired_width(ui.available_width() - 10.0),
                );
                ui.ctx().request_repaint_after(Duration::from_millis(200));
            } else {
                let n = self.project.variants.len();
                let fresh = (0..n).filter(|i| self.is_fresh(*i)).count();
                ui.label(format!("{fresh}/{n} variants up to date"));
            }
        });
    }

    fn status_bar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let err = widgets::error_color(ui);
            let status_width = (ui.available_width() - 260.0).max(120.0);
            ui.allocate_ui_with_layout(
                egui::vec2(status_width, ui.spacing().interact_size.y),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.add(egui::Label::new(&self.status).truncate())
                        .on_hover_text(&self.status);
                },
            );
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if self.prefs.show_frame_time {
                    ui.label(
                        RichText::new(format!(
                            "frame {:.1} ms (max {:.0})",
                            self.frame_ms, self.frame_max_ms
                        ))
                        .weak(),
                    )
                    .on_hover_text(
                        "Whole last frame: building the interface, tessellation and painting \
                         (max over the last 60 frames)",
                    );
                }
                if !self.issues.is_empty() {
                    ui.label(
                        RichText::new(format!("{} problem(s) in the project", self.issues.len()))
                            .color(err),
                    )
                    .on_hover_text(
                        self.issues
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
    fn is_fresh(&self, i: usize) -> bool {
        engine::PER_VARIANT.iter().all(|k| {
            engine::variant_key(&self.project, i, *k).is_some_and(|k| self.runs.store().is_complete(k))
        })
    }

    fn left_panel(&mut self, ui: &mut Ui) {
        let mut out = Vec::new();
        // Scrolls both ways: a wider editor never widens the panel, so the panel keeps the
        // width the user gave it whatever is selected.
        egui::ScrollArea::both()
            .id_salt("project-scroll")
            .auto_shrink([false, false])
            .show(ui, |ui| {
                let p = &self.project;
                let r = self.runs.results().clone();
                let status_of = |i: usize| {
                    let stale = r
                        .variants
                        .get(i)
                        .is_some_and(|v| v.alg1_stale || v.noise_stale || v.bump_stale);
                    (self.is_fresh(i), stale)
                };
                let issues = self.shown_issues();
                panels::project_tree(ui, p, self.selection, &issues, &status_of, &mut out);
                if let Some(i) = self.selected_variant()
                    && let Some(e) = r.variants.get(i).and_then(|v| v.errors.first())
                {
                    ui.label(RichText::new(e).color(widgets::error_color(ui)));
                }
                ui.separator();
                panels::editor(ui, p, self.selection, &issues, &mut out);
            });
        self.queue.extend(out);
    }

    fn central(&mut self, ui: &mut Ui) {
        // Wraps in a narrow window instead of pushing the export buttons out of sight.
        ui.horizontal_wrapped(|ui| {
            for t in Tab::ALL {
                if ui
                    .selectable_label(self.prefs.tab == t, t.label())
                    .clicked()
                {
                    self.queue.push(Command::SetTab(t));
                }
            }
            ui.separator();
            if ui
                .button("PNG")
                .on_hover_text("Export this plot as PNG (Ctrl+E)")
                .clicked()
            {
                self.queue.push(Command::ExportPlotPng);
            }
            if ui
                .button("CSV")
                .on_hover_text("Export the data of this tab as CSV")
                .clicked()
            {
                self.queue.push(Command::ExportCsv);
            }
        });
        ui.separator();
        // A tab click shows its tab in this frame.
        let ctx = ui.ctx().clone();
        self.apply_now(&ctx);
        self.runs.refresh(&self.project);
        // The tab scrolls when the window is too small for it; plots keep a readable size.
        let size = ui.available_size();
        let results = self.runs.results().clone();
        let cx = ViewCtx {
            project: &self.project,
            results: &results,
            size,
        };
        let mut out = TabOutput::default();
        egui::ScrollArea::both()
            .id_salt(("central-scroll", self.prefs.tab.slug()))
            .auto_shrink([false, false])
            .show(ui, |ui| {
                out = views::tab(ui, self.prefs.tab, &cx, &mut self.prefs.view);
            });
        self.tab_output = out;
    }

    fn modals(&mut self, ctx: &egui::Context) {
        if let Some(a) = self.confirm.clone() {
            let mut answer = None;
            egui::Modal::new(egui::Id::unique("confirm-unsaved")).show(ctx, |ui| {
                ui.set_width(420.0);
                ui.heading("Unsaved changes");
                ui.label(format!("Save the changes to {} first?", self.file_label()));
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
                    self.confirm = None;
                    match self.path.clone() {
                        Some(p) => {
                            if self.save_to(&p) {
                                self.continue_after_confirm(a);
                            }
                        }
                        None => {
                            self.after_save = Some(a);
                            self.ask_path(Purpose::SaveAs, ctx);
                        }
                    }
                }
                Some(1) => {
                    // Discard: go on without saving. The changes stay (and the project
                    // stays dirty) until another project replaces it.
                    self.confirm = None;
                    self.continue_after_confirm(a);
                }
                Some(_) => self.confirm = None,
                None => {}
            }
        }
        if let Some((title, msg)) = self.error.clone() {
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
                self.error = None;
            }
        }
        if let Some((purpose, path)) = self.dialogs.prompt_ui(ctx) {
            self.on_path_chosen(purpose, path);
        }
        if let Some(page) = self.help {
            let mut open = true;
            egui::Window::new(page.title())
                .open(&mut open)
                .collapsible(false)
                .resizable(true)
                .default_width(560.0)
                .show(ctx, |ui| help_page(ui, page, &self.project));
            if !open {
                self.help = None;
            }
        }
    }

    fn update_title(&mut self, ctx: &egui::Context) {
        let t = format!(
            "{}{} - Suspension Workbench",
            self.file_label(),
            if self.is_dirty() { " *" } else { "" }
        );
        if t != self.title {
            ctx.send_viewport_cmd(ViewportCommand::Title(t.clone()));
            self.title = t;
        }
    }

    /// Every panel of the window.
    fn draw(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        egui::Panel::top("menu-bar").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status-bar").show(ui, |ui| self.status_bar(ui));
        let max_side = (ctx.content_rect().width() * 0.45).max(280.0);
        egui::Panel::left("project-panel")
            .resizable(true)
            .default_size(360.0)
            .size_range(260.0..=max_side.min(640.0))
            .show(ui, |ui| self.left_panel(ui));
        // Menus, toolbar and editor commands take effect before the central area is drawn,
        // so their result is on screen in this frame.
        self.apply_now(&ctx);
        self.runs.refresh(&self.project);
        self.central_rect = egui::CentralPanel::default()
            .show(ui, |ui| self.central(ui))
            .response
            .rect;
    }

    /// Draw the window (or the current tab, cropped to its plots) again off-screen at
    /// `EXPORT_DENSITY` times the screen density; the PNG is encoded on a worker thread.
    fn export_offscreen(
        &mut self,
        ctx: &egui::Context,
        rs: &eframe::egui_wgpu::RenderState,
        path: PathBuf,
        purpose: Purpose,
    ) {
        let ppp = ctx.pixels_per_point() * EXPORT_DENSITY;
        self.offscreen = true;
        let saved_queue = std::mem::take(&mut self.queue);
        let saved_output = self.tab_output.clone();
        let plot_ids = saved_output.plot_ids.clone();
        let (prepared, crop) = if purpose == Purpose::ExportPlotPng {
            let size = self.central_rect.size();
            let p = offscreen::prepare(rs, ctx, size, ppp, &plot_ids, &mut |ui| {
                egui::CentralPanel::default().show(ui, |ui| self.central(ui));
            });
            let crop = self.tab_output.rect.map(|r| r.expand2(egui::vec2(6.0, 2.0)));
            (p, crop)
        } else {
            let size = ctx.content_rect().size();
            (
                offscreen::prepare(rs, ctx, size, ppp, &plot_ids, &mut |ui| self.draw(ui)),
                None,
            )
        };
        self.queue = saved_queue;
        self.tab_output = saved_output;
        self.offscreen = false;
        match prepared {
            Ok(p) if purpose != Purpose::ExportPlotPng || crop.is_some() => {
                self.status = format!("Exporting {}...", path.display());
                self.exporter
                    .save_rendered_async(p, rs.clone(), crop, path, ctx);
            }
            Ok(_) => {
                self.error = Some(("Could not export".into(), "the plot was not drawn".into()));
            }
            Err(e) => self.error = Some(("Could not export".into(), e)),
        }
    }

    /// The window title as last set.
    pub fn title(&self) -> &str {
        &self.title
    }
}

/// A file-name stem from a project name: lower case, words joined by '-'.
fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
        .collect();
    let s = s.split('-').filter(|w| !w.is_empty()).collect::<Vec<_>>().join("-");
    if s.is_empty() { "project".into() } else { s }
}

/// The pages of the Help menu.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HelpPage {
    About,
    Conventions,
}

impl HelpPage {
    fn title(self) -> &'static str {
        match self {
            HelpPage::About => "About Suspension Workbench",
            HelpPage::Conventions => "Conventions of the indexes and plots",
        }
    }
}

fn help_page(ui: &mut Ui, page: HelpPage, p: &Project) {
    match page {
        HelpPage::About => {
            ui.heading(format!("Suspension Workbench {}", env!("CARGO_PKG_VERSION")));
            ui.label(env!("CARGO_PKG_DESCRIPTION"));
            ui.label(format!("License: {}", env!("CARGO_PKG_LICENSE")));
            ui.label(
                "Methodology: Savaresi, Poussot-Vassal, Spelta, Sename, Dugard, Semi-Active \
                 Suspension Control Design for Vehicles, chapter 4.",
            );
            ui.label(format!(
                "Simulations run on {} worker thread(s) plus one at the lowest priority.",
                runs::worker_threads()
            ));
        }
        HelpPage::Conventions => {
            let s = &p.settings;
            ui.label(RichText::new("This project").strong());
            ui.label(format!("Reference variant: \"{}\".", s.reference));
            ui.label(format!("Settings: {}.", crate::analysis::settings_summary(s)));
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

/// The path of the damper coefficient an edit of variant `i` changed (`c_min` or `c_max`).
fn changed_damper_field(
    i: usize,
    before: Option<&crate::project::Damper>,
    after: &crate::project::Damper,
) -> Option<String> {
    use crate::project::Damper::SemiActive;
    match (before?, after) {
        (SemiActive { c_min: a, c_max: b, .. }, SemiActive { c_min: c, c_max: d, .. }) => {
            if b != d {
                Some(format!("variants[{i}].damper.c_max"))
            } else if a != c {
                Some(format!("variants[{i}].damper.c_min"))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// DejaVu Sans as a fallback font: the default fonts lack the combining marks of the
/// chapter's notation (z̈, J̃c).
pub fn install_fonts(ctx: &egui::Context) {
    static DEJAVU: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
    ctx.add_font(egui::epaint::text::FontInsert::new(
        "DejaVuSans",
        egui::FontData::from_static(DEJAVU),
        vec![
            egui::epaint::text::InsertFontFamily {
                family: egui::FontFamily::Proportional,
                priority: egui::epaint::text::FontPriority::Highest,
            },
            egui::epaint::text::InsertFontFamily {
                family: egui::FontFamily::Monospace,
                priority: egui::epaint::text::FontPriority::Lowest,
            },
        ],
    ));
}

fn fmt_duration(d: Duration) -> String {
    let s = d.as_secs();
    if s >= 60 {
        format!("{}:{:02} min", s / 60, s % 60)
    } else {
        format!("{} s", s.max(1))
    }
}

impl eframe::App for WorkbenchApp {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        let ctx = ui.ctx().clone();
        // The integration's figure for the previous frame covers build, tessellation and
        // painting; without one (tests), the build time of this frame stands in.
        let last_whole = frame.info().cpu_usage.map(|s| s * 1e3);
        self.poll_background();
        if let Some(t) = self.auto_run_at {
            if !self.prefs.auto_run {
                self.auto_run_at = None;
            } else if Instant::now() >= t {
                self.auto_run_at = None;
                self.start_run(None);
            } else {
                ctx.request_repaint_after(t - Instant::now());
            }
        }
        self.handle_input(&ctx);
        self.apply_now(&ctx);
        self.runs.refresh(&self.project);
        self.draw(ui);
        self.modals(&ctx);
        // Commands from the modals (and anything drawn after the central area) are applied
        // now and shown in the next frame, which is requested at once: a click never waits
        // for the next mouse move.
        if self.apply_now(&ctx) {
            ctx.request_repaint();
        }
        if let Some((path, purpose)) = self.pending_png.take() {
            match frame.wgpu_render_state().cloned() {
                Some(rs) => self.export_offscreen(&ctx, &rs, path, purpose),
                // No wgpu device (another renderer): the window's own pixels.
                None => {
                    let crop = if purpose == Purpose::ExportPlotPng {
                        self.tab_output.rect
                    } else {
                        None
                    };
                    self.exporter.request(path, crop);
                }
            }
        }
        self.exporter.tick(&ctx);
        self.update_title(&ctx);
        let ms = last_whole.unwrap_or_else(|| t0.elapsed().as_secs_f32() * 1e3);
        self.frame_ms = ms;
        self.frame_history.push_back(ms);
        if self.frame_history.len() > 60 {
            self.frame_history.pop_front();
        }
        self.frame_max_ms = self.frame_history.iter().copied().fold(0.0, f32::max);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.prefs);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        let c: Color32 = visuals.panel_fill;
        egui::Rgba::from(c).to_array()
    }
}

/// Start the GUI on `path` (or the default project) and block until the window closes.
pub fn run_native(path: Option<PathBuf>) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1500.0, 920.0])
            .with_min_inner_size([900.0, 600.0])
            .with_title("Suspension Workbench")
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "Suspension Workbench",
        options,
        Box::new(move |cc| {
            Ok(Box::new(WorkbenchApp::new(
                cc,
                Startup {
                    path,
                    ..Default::default()
                },
            )))
        }),
    )
}
