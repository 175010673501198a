//! The desktop workbench (egui/eframe). Everything egui lives in this module; the engine
//! is only called, through `engine`, from background jobs.
//!
//! Data flows one way: project document -> jobs -> results -> plots. Panels push
//! `Command`s while drawing and `WorkbenchApp::apply_queue` applies them once per frame;
//! that is where undo/redo and the dirty flag live.

mod bound_panel;
mod chrome;
pub mod commands;
pub mod defaults;
pub mod export;
pub mod figure_export;
mod file_actions;
pub mod files;
pub mod fonts;
pub mod frame_stats;
pub mod help;
pub mod offscreen;
pub mod panels;
mod reducer;
pub mod runs;
pub mod session;
mod state;
mod study_panel;
pub mod views;
pub mod widgets;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use suspension_print::figure::FigureView;

use egui::{Color32, RichText, Ui, ViewportCommand};

use commands::{Action, Command, Selection, actions};
use files::Purpose;
use runs::Runs;
use session::Session;
use state::{AfterConfirm, Exports, Shell};
use suspension_engine::pipeline::Analysis;
use suspension_print::figure::views::View;
use views::shared::{TabOutput, ViewCtx};

use suspension_engine::project::{self, Project, ValidationIssue};

/// Preferences kept by eframe between sessions (never the project itself).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Prefs {
    pub recent: Vec<PathBuf>,
    pub dark: bool,
    pub auto_run: bool,
    pub tab: View,
    pub view: FigureView,
    /// The figure export's format, size and resolution.
    pub figure: figure_export::FigureSettings,
    /// Frame build time in the status bar.
    pub show_frame_time: bool,
    /// The folder last chosen in a file dialog, per purpose (`Purpose::folder_key`).
    pub last_dirs: std::collections::BTreeMap<String, PathBuf>,
}

impl Default for Prefs {
    fn default() -> Self {
        Prefs {
            recent: Vec::new(),
            dark: true,
            auto_run: true,
            tab: View::ComfortFr,
            view: FigureView::default(),
            figure: figure_export::FigureSettings::default(),
            show_frame_time: true,
            last_dirs: Default::default(),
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

pub struct WorkbenchApp {
    session: Session,
    runs: Runs,
    prefs: Prefs,
    queue: Vec<Command>,
    /// The figure the shown view painted last (rebuilt when the results or the view change).
    figures: std::cell::RefCell<views::shared::FigureCache>,
    /// Keep what the painter drew in the tab output ([`WorkbenchApp::record_painted`]).
    record_painted: bool,
    /// The status line, messages, prompts and dialogs.
    shell: Shell,
    /// The PNG, figure and report exports.
    exports: Exports,
    egui_ctx: egui::Context,
    actions: Vec<Action>,
    tab_output: TabOutput,
    run_started: Option<Instant>,
    /// When auto-run starts the next run (a short pause after the last drag step).
    auto_run_at: Option<Instant>,
    /// Outer rect of the central panel last frame.
    central_rect: egui::Rect,
    /// Whole-frame times for the status bar.
    frame_stats: frame_stats::FrameStats,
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
        let built_in = startup.project.is_none() && startup.path.is_none();
        let project = startup
            .project
            .unwrap_or_else(project::examples::default_project);
        let mut session = Session::new(project);
        if built_in {
            // The embedded file's text: a Save As keeps its comments.
            session.layout = Some(project::examples::BOOK_MOTORCYCLE.into());
        }
        let frame_stats = frame_stats::FrameStats::default();
        let mut app = WorkbenchApp {
            session,
            runs: Runs::new(cc.egui_ctx.clone(), frame_stats.pace.clone()),
            prefs,
            queue: Vec::new(),
            figures: Default::default(),
            record_painted: false,
            shell: Shell::new("Ready. Press F5 to run every analysis."),
            exports: Exports::default(),
            egui_ctx: cc.egui_ctx.clone(),
            actions: actions(),
            tab_output: TabOutput::default(),
            run_started: None,
            auto_run_at: None,
            central_rect: egui::Rect::NOTHING,
            frame_stats,
        };
        if startup.in_app_file_prompt {
            app.shell.dialogs.no_service = true;
        }
        fonts::install_fonts(&cc.egui_ctx);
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
        } else if built_in && app.prefs.auto_run {
            // The built-in project runs at start, as an opened one does.
            app.start_run(None);
        }
        app
    }

    // --- read access (tests, CLI helpers) -------------------------------------------

    pub fn project(&self) -> &Project {
        &self.session.project
    }
    pub fn path(&self) -> Option<&Path> {
        self.session.path.as_deref()
    }
    /// What the engine assembled from the results so far.
    pub fn results(&self) -> &suspension_engine::pipeline::RunResults {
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
        self.session.is_dirty()
    }
    pub fn error_message(&self) -> Option<&str> {
        self.shell.error.as_ref().map(|e| e.1.as_str())
    }
    /// The label of the step Undo would take back.
    pub fn last_change(&self) -> Option<&str> {
        self.session.last_change()
    }

    pub fn status(&self) -> &str {
        &self.shell.status
    }
    pub fn tab_output(&self) -> &TabOutput {
        &self.tab_output
    }
    pub fn tab(&self) -> View {
        self.prefs.tab
    }
    pub fn selection(&self) -> Selection {
        self.session.selection
    }
    pub fn issues(&self) -> &[ValidationIssue] {
        &self.session.issues
    }
    /// Keep a copy of every series the figure painter draws in the tab output (its
    /// `painted`), for a test to hold against the figure.
    pub fn record_painted(&mut self, on: bool) {
        self.record_painted = on;
    }

    pub fn view_options_mut(&mut self) -> &mut FigureView {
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
    pub fn in_flight(&self, key: suspension_engine::pipeline::ResultKey) -> bool {
        self.runs.in_flight(key)
    }
    pub fn prefs_mut(&mut self) -> &mut Prefs {
        &mut self.prefs
    }
    /// Replace the status line (tests use it to make snapshots independent of timings).
    pub fn set_status(&mut self, s: impl Into<String>) {
        self.shell.status = s.into();
    }

    /// Queue a command; it is applied in the next frame, before the central area is drawn.
    /// The figure the current tab would export, as handed to the worker (tests).
    pub fn figure_job_for_tests(&self) -> Option<figure_export::FigureJob> {
        self.figure_job()
    }

    pub fn push(&mut self, c: Command) {
        self.queue.push(c);
    }

    // --- running ---------------------------------------------------------------------

    /// Run what is missing for every variant (`None`) or one variant. The variant edited
    /// last runs first.
    fn start_run(&mut self, only: Option<usize>) {
        let n = self.session.project.variants.len();
        let candidates: Vec<usize> = match only {
            // The reference too (if it has not run yet): the indexes need it.
            Some(i) if i < n => {
                let mut v = vec![i];
                if let Some(r) = suspension_engine::pipeline::reference_index(&self.session.project)
                    && r != i
                {
                    v.push(r);
                }
                v
            }
            Some(_) => Vec::new(),
            None => {
                let mut v: Vec<usize> = (0..n).collect();
                if let Some(e) = self.session.last_edited.filter(|e| *e < n) {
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
                let bad = self.session.issues.iter().any(|x| x.variant() == Some(*i));
                if bad {
                    skipped.push(self.session.project.variants[*i].name.clone());
                }
                !bad
            })
            .collect();
        if let Some(first) = self
            .session
            .issues
            .iter()
            .find(|x| x.blocks_every_variant())
        {
            self.shell.status = format!("Fix the problems marked in red before running ({first}).");
            return;
        }
        let request = suspension_engine::pipeline::Request {
            variants: runnable,
            analyses: if only.is_none() {
                vec![
                    Analysis::Alg1,
                    Analysis::Bump,
                    Analysis::Noise,
                    Analysis::Iso,
                    Analysis::Bound,
                    Analysis::Study,
                    Analysis::Loops,
                ]
            } else {
                vec![
                    Analysis::Alg1,
                    Analysis::Bump,
                    Analysis::Noise,
                    Analysis::Iso,
                    Analysis::Loops,
                ]
            },
            tradeoff: only.is_none(),
        };
        // A study with a problem does not run (its rows say why); the others do.
        // (An issue about the list itself, such as too many studies, stops them all.)
        let bad_studies: Vec<usize> = if self.session.issues.iter().any(|x| x.path == "studies") {
            (0..self.session.project.studies.len()).collect()
        } else {
            self.session
                .issues
                .iter()
                .filter_map(|x| x.study())
                .collect()
        };
        let filtered;
        let project = if bad_studies.is_empty() {
            &self.session.project
        } else {
            let mut p = self.session.project.clone();
            let mut k = 0;
            p.studies.retain(|_| {
                k += 1;
                !bad_studies.contains(&(k - 1))
            });
            for st in &bad_studies {
                if let Some(s) = self.session.project.studies.get(*st) {
                    skipped.push(format!("study '{}'", s.name));
                }
            }
            filtered = p;
            &filtered
        };
        let work = suspension_engine::pipeline::estimate_request(project, &request);
        if let Err(m) = suspension_engine::pipeline::check_budget(
            &work,
            &suspension_engine::pipeline::budget_of(project),
            false,
        ) {
            self.shell.status = format!("Not run: {m}.");
            return;
        }
        let (started, problems) = self.runs.start(project, &request);
        if started == 0 && self.runs.is_running() {
            // Nothing new to compute: the run in progress goes on untouched.
            self.shell.status = "Nothing new to run; the current run continues.".into();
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
        self.shell.status = msg;
    }

    // --- commands --------------------------------------------------------------------

    fn poll_background(&mut self) {
        let poll = self.runs.poll(&self.session.project);
        if poll.finished {
            let secs = self
                .run_started
                .map(|t| t.elapsed().as_secs_f64())
                .unwrap_or(0.0);
            self.shell.status = match poll.failures.first() {
                None => format!("Run finished in {secs:.1} s."),
                Some(first) => format!(
                    "Run finished in {secs:.1} s with {} failure(s): {first}",
                    poll.failures.len()
                ),
            };
        }
        match self.shell.dialogs.poll() {
            Some(files::Answered::Chosen(purpose, path)) => self.on_path_chosen(purpose, path),
            // No dialog service: the in-app prompt, on the path suggested for the purpose.
            Some(files::Answered::NoService(purpose)) => {
                let suggested = self.suggested_path(purpose);
                let ctx = self.egui_ctx.clone();
                self.shell.dialogs.request(purpose, &suggested, &ctx);
            }
            None => {}
        }
        for r in self.exports.exporter.poll() {
            match r {
                Ok(p) => self.shell.status = format!("Exported {}.", p.display()),
                Err(e) => self.shell.error = Some(("Could not export".into(), e)),
            }
        }
    }

    fn modal_open(&self) -> bool {
        self.shell.confirm.is_some()
            || self.shell.error.is_some()
            || self.shell.dialogs.prompt.is_some()
            || self.exports.figure_dialog.open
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
                    self.shell.status =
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
        if ctx.input(|i| i.viewport().close_requested())
            && self.is_dirty()
            && !self.shell.allow_close
        {
            ctx.send_viewport_cmd(ViewportCommand::CancelClose);
            self.shell.confirm = Some(AfterConfirm::Quit);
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

    fn left_panel(&mut self, ui: &mut Ui) {
        let mut out = Vec::new();
        // Scrolls both ways: a wider editor never widens the panel, so the panel keeps the
        // width the user gave it whatever is selected.
        egui::ScrollArea::both()
            .id_salt("project-scroll")
            .auto_shrink([false, false])
            .show(ui, |ui| {
                let p = &self.session.project;
                let r = self.runs.results().clone();
                let status_of = |i: usize| {
                    r.variants
                        .get(i)
                        .map_or((false, false), |v| (v.is_fresh(), v.is_stale()))
                };
                let issues = self.session.shown_issues();
                panels::project_tree(ui, p, self.session.selection, &issues, &status_of, &mut out);
                if let Some(i) = self.session.selected_variant()
                    && let Some(e) = r.variants.get(i).and_then(|v| v.errors.first())
                {
                    ui.label(RichText::new(e).color(widgets::error_color(ui)));
                }
                ui.separator();
                panels::editor(ui, p, self.session.selection, &issues, &mut out);
                // Room under the last row for the panel's horizontal scroll bar.
                ui.add_space(16.0);
            });
        self.queue.extend(out);
    }

    fn central(&mut self, ui: &mut Ui) {
        // Wraps in a narrow window instead of pushing the export buttons out of sight.
        ui.horizontal_wrapped(|ui| {
            for t in View::ALL {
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
            if ui
                .button("Figure…")
                .on_hover_text(
                    "Export this tab as a print figure: SVG, PDF or PNG drawn from the results \
                     (Ctrl+P)",
                )
                .clicked()
            {
                self.queue.push(Command::ExportFigure);
            }
        });
        ui.separator();
        // A tab click shows its tab in this frame.
        let ctx = ui.ctx().clone();
        self.apply_now(&ctx);
        self.runs.refresh(&self.session.project);
        // The tab scrolls when the window is too small for it; plots keep a readable size.
        let size = ui.available_size();
        let results = self.runs.results().clone();
        let cx = ViewCtx {
            project: &self.session.project,
            results: &results,
            issues: &self.session.issues,
            figures: &self.figures,
            record: self.record_painted,
            selected_variant: self.session.selected_variant(),
            size,
        };
        let mut out = TabOutput::default();
        egui::ScrollArea::both()
            .id_salt(("central-scroll", self.prefs.tab.slug()))
            .auto_shrink([false, false])
            .show(ui, |ui| {
                out = views::tab(ui, self.prefs.tab, &cx, &mut self.prefs.view);
            });
        self.queue.append(&mut out.commands);
        self.tab_output = out;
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
        self.runs.refresh(&self.session.project);
        self.central_rect = egui::CentralPanel::default()
            .show(ui, |ui| self.central(ui))
            .response
            .rect;
    }

    /// The window title as last set.
    pub fn title(&self) -> &str {
        &self.shell.title
    }
}

impl eframe::App for WorkbenchApp {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        let ctx = ui.ctx().clone();
        // The whole frame as the user waits for it: from the previous frame's start when
        // that frame asked for this one at once (frame_stats.rs).
        if ctx.current_pass_index() == 0 {
            self.frame_stats
                .frame_starts(t0, ctx.requested_repaint_last_pass());
        }
        // A diagnostic for measuring the window: one line per frame on stderr.
        if std::env::var_os("SW_FRAME_LOG").is_some() {
            static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
            let start = START.get_or_init(Instant::now);
            eprintln!(
                "frame {:.3} s, last whole frame {:.1} ms, build {:.1} ms, eframe cpu {:?} ms, \
                 pace {} ms, running {}",
                start.elapsed().as_secs_f64(),
                self.frame_stats.last_ms,
                self.frame_stats.build_ms,
                frame.info().cpu_usage.map(|s| s * 1e3),
                self.frame_stats.pace.interval().as_millis(),
                self.runs.is_running()
            );
        }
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
        self.runs.refresh(&self.session.project);
        self.draw(ui);
        self.modals(&ctx);
        // Commands from the modals (and anything drawn after the central area) are applied
        // now and shown in the next frame, which is requested at once: a click never waits
        // for the next mouse move.
        if self.apply_now(&ctx) {
            ctx.request_repaint();
        }
        if let Some((path, purpose)) = self.exports.pending_png.take() {
            match frame.wgpu_render_state().cloned() {
                Some(rs) => self.export_offscreen(&ctx, &rs, path, purpose),
                // No wgpu device (another renderer): the window's own pixels.
                None => {
                    let crop = if purpose == Purpose::ExportPlotPng {
                        self.tab_output.rect
                    } else {
                        None
                    };
                    self.exports.exporter.request(path, crop);
                }
            }
        }
        self.exports.exporter.tick(&ctx);
        self.update_title(&ctx);
        self.frame_stats.built(t0.elapsed().as_secs_f32() * 1e3);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.prefs);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        let c: Color32 = visuals.panel_fill;
        egui::Rgba::from(c).to_array()
    }
}

/// On a software renderer (a CPU adapter: llvmpipe, lavapipe, WARP) shapes are drawn
/// without their anti-aliasing feather, which draws every line with fewer triangles and cuts
/// a frame by a tenth to a quarter (plots the most); text keeps its smoothing. A GPU draws
/// the feather for nothing and keeps it.
fn economise_software_rendering(cc: &eframe::CreationContext<'_>) {
    let software = cc
        .wgpu_render_state
        .as_ref()
        .is_some_and(|rs| rs.adapter.get_info().device_type == wgpu::DeviceType::Cpu);
    // Set both ways: egui keeps its options with the window's state, so a session on a GPU
    // after one on a software renderer gets its feather back.
    cc.egui_ctx
        .tessellation_options_mut(|o| o.feathering = !software);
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
            economise_software_rendering(cc);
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
