//! File dialogs that never block the UI: rfd runs on its own thread and sends the path back.
//! Where no dialog service exists (a bare X session without the xdg portal, rfd errors or
//! returns at once) the app falls back to its own file browser: folders and matching files
//! of the suggested folder, a name field, up and into folders. (The kept egui file-dialog
//! crates follow an older egui than this program's.)

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// What a chosen path is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    Open,
    SaveAs,
    ExportWindowPng,
    ExportPlotPng,
    ExportCsv,
    ExportFigure(suspension_print::figure::Format),
    ExportReport,
    /// A measured road profile (CSV or OpenCRG) for ISO test `i`.
    ImportProfile(usize),
}

impl Purpose {
    pub fn title(self) -> &'static str {
        match self {
            Purpose::Open => "Open project",
            Purpose::SaveAs => "Save project as",
            Purpose::ExportWindowPng => "Export window as PNG",
            Purpose::ExportPlotPng => "Export plot as PNG",
            Purpose::ExportCsv => "Export plot data as CSV",
            Purpose::ExportFigure(_) => "Export figure",
            Purpose::ExportReport => "Export report as HTML",
            Purpose::ImportProfile(_) => "Import a road profile (CSV or OpenCRG)",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            Purpose::Open | Purpose::SaveAs => "ron",
            Purpose::ExportWindowPng | Purpose::ExportPlotPng => "png",
            Purpose::ExportCsv => "csv",
            Purpose::ExportFigure(f) => f.extension(),
            Purpose::ExportReport => "html",
            Purpose::ImportProfile(_) => "csv",
        }
    }

    /// The extensions a file for this purpose may have: its own, and for a road profile
    /// both CSV and OpenCRG (the first is what a typed name without one gets).
    pub fn extensions(self) -> Vec<&'static str> {
        match self {
            Purpose::ImportProfile(_) => vec!["csv", "crg"],
            p => vec![p.extension()],
        }
    }

    /// Whether the in-app prompt lists a file of extension `ext`.
    pub fn lists(self, ext: &str) -> bool {
        self.extensions()
            .iter()
            .any(|e| ext.eq_ignore_ascii_case(e))
    }

    /// The extensions [`Purpose::lists`] accepts, for the prompt's text.
    fn listed_text(self) -> String {
        let dotted: Vec<String> = self.extensions().iter().map(|e| format!(".{e}")).collect();
        dotted.join(" or ")
    }

    /// The purposes that share a remembered folder: the project's files, each kind of
    /// export, road profiles.
    pub fn folder_key(self) -> &'static str {
        match self {
            Purpose::Open | Purpose::SaveAs => "project",
            Purpose::ExportWindowPng | Purpose::ExportPlotPng => "png",
            Purpose::ExportCsv => "csv",
            Purpose::ExportFigure(_) => "figure",
            Purpose::ExportReport => "report",
            Purpose::ImportProfile(_) => "profile",
        }
    }

    fn saves(self) -> bool {
        !matches!(self, Purpose::Open | Purpose::ImportProfile(_))
    }
}

/// The in-app replacement of a file dialog.
#[derive(Clone, Debug)]
pub struct PathPrompt {
    pub purpose: Purpose,
    /// The path typed or picked (a file name alone is taken inside `dir`).
    pub text: String,
    /// The folder listed.
    pub dir: PathBuf,
    /// Folders and matching files of `dir`: (name, is a folder), folders first.
    entries: Vec<(String, bool)>,
    listed: Option<PathBuf>,
}

impl PathPrompt {
    pub fn new(purpose: Purpose, suggested: &Path) -> PathPrompt {
        let folder = if suggested.is_dir() {
            Some(suggested)
        } else {
            suggested.parent()
        };
        let dir = folder
            .filter(|d| d.is_dir())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| std::env::current_dir().unwrap_or_default());
        let text = if purpose == Purpose::Open {
            String::new()
        } else {
            suggested
                .file_name()
                .map(|f| f.to_string_lossy().to_string())
                .unwrap_or_default()
        };
        PathPrompt {
            purpose,
            text,
            dir,
            entries: Vec::new(),
            listed: None,
        }
    }

    /// The path the prompt stands for: the text, inside `dir` unless it is absolute.
    pub fn path(&self) -> Option<PathBuf> {
        let t = self.text.trim();
        if t.is_empty() {
            return None;
        }
        let p = PathBuf::from(t);
        Some(if p.is_absolute() { p } else { self.dir.join(p) })
    }

    fn list(&mut self) {
        if self.listed.as_ref() == Some(&self.dir) {
            return;
        }
        let purpose = self.purpose;
        let mut entries: Vec<(String, bool)> = std::fs::read_dir(&self.dir)
            .map(|rd| {
                rd.flatten()
                    .filter_map(|e| {
                        let name = e.file_name().to_string_lossy().to_string();
                        if name.starts_with('.') {
                            return None;
                        }
                        let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
                        let matches = Path::new(&name)
                            .extension()
                            .is_some_and(|x| purpose.lists(&x.to_string_lossy()));
                        (is_dir || matches).then_some((name, is_dir))
                    })
                    .collect()
            })
            .unwrap_or_default();
        entries.sort_by(|a, b| {
            b.1.cmp(&a.1)
                .then_with(|| a.0.to_lowercase().cmp(&b.0.to_lowercase()))
        });
        self.entries = entries;
        self.listed = Some(self.dir.clone());
    }
}

struct Answer {
    purpose: Purpose,
    path: Option<PathBuf>,
    elapsed: Duration,
}

/// A native dialog's answer ([`Dialogs::poll`]).
pub enum Answered {
    Chosen(Purpose, PathBuf),
    NoService(Purpose),
}

pub struct Dialogs {
    tx: Sender<Answer>,
    rx: Receiver<Answer>,
    pending: Option<Purpose>,
    /// No native dialog service: use the in-app prompt from now on.
    pub no_service: bool,
    pub prompt: Option<PathPrompt>,
}

impl Dialogs {
    pub fn new() -> Dialogs {
        let (tx, rx) = channel();
        Dialogs {
            tx,
            rx,
            pending: None,
            no_service: std::env::var_os("SW_NO_DIALOGS").is_some(),
            prompt: None,
        }
    }

    pub fn busy(&self) -> bool {
        self.pending.is_some() || self.prompt.is_some()
    }

    /// Ask for a path; the answer comes from `poll`.
    pub fn request(&mut self, purpose: Purpose, suggested: &Path, ctx: &egui::Context) {
        if self.busy() {
            return;
        }
        if self.no_service {
            self.prompt = Some(PathPrompt::new(purpose, suggested));
            return;
        }
        self.pending = Some(purpose);
        let tx = self.tx.clone();
        let ctx = ctx.clone();
        let dir = suggested.parent().map(Path::to_path_buf);
        let file_name = suggested
            .file_name()
            .map(|f| f.to_string_lossy().to_string());
        std::thread::spawn(move || {
            let start = Instant::now();
            // A dialog backend that panics must still answer, or every later dialog would
            // wait for this one; an immediate empty answer switches to the in-app prompt.
            let path = std::panic::catch_unwind(move || native_dialog(purpose, dir, file_name))
                .unwrap_or(None);
            let _ = tx.send(Answer {
                purpose,
                path,
                elapsed: start.elapsed(),
            });
            ctx.request_repaint();
        });
    }

    /// What a native dialog answered, if it did. A dialog that returned nothing almost at
    /// once means there is no dialog service: [`Answered::NoService`] asks the caller to
    /// request the path again, which then opens the in-app prompt.
    pub fn poll(&mut self) -> Option<Answered> {
        let answer = self.rx.try_recv().ok()?;
        self.pending = None;
        match answer.path {
            Some(p) => Some(Answered::Chosen(
                answer.purpose,
                with_extension(p, answer.purpose),
            )),
            None if answer.elapsed < Duration::from_millis(400) => {
                self.no_service = true;
                Some(Answered::NoService(answer.purpose))
            }
            None => None,
        }
    }

    /// Draw the in-app file browser; returns the accepted path.
    pub fn prompt_ui(&mut self, ctx: &egui::Context) -> Option<(Purpose, PathBuf)> {
        let prompt = self.prompt.as_mut()?;
        prompt.list();
        let mut accepted = None;
        let mut close = false;
        let mut go_to: Option<PathBuf> = None;
        egui::Modal::new(egui::Id::unique("path-prompt")).show(ctx, |ui| {
            ui.set_width(560.0);
            ui.heading(prompt.purpose.title());
            ui.horizontal(|ui| {
                if ui
                    .add_enabled(prompt.dir.parent().is_some(), egui::Button::new("Up"))
                    .on_hover_text("The parent folder")
                    .clicked()
                {
                    go_to = prompt.dir.parent().map(Path::to_path_buf);
                }
                ui.add(egui::Label::new(prompt.dir.display().to_string()).truncate());
            });
            egui::ScrollArea::vertical()
                .max_height(260.0)
                .auto_shrink([false, true])
                .show(ui, |ui| {
                    if prompt.entries.is_empty() {
                        ui.label(
                            egui::RichText::new(format!(
                                "(no folders or {} files here)",
                                prompt.purpose.listed_text()
                            ))
                            .weak(),
                        );
                    }
                    for (name, is_dir) in &prompt.entries {
                        let label = if *is_dir {
                            format!("{name}/")
                        } else {
                            name.clone()
                        };
                        let r = ui.selectable_label(!is_dir && prompt.text == *name, label);
                        if r.clicked() {
                            if *is_dir {
                                go_to = Some(prompt.dir.join(name));
                            } else {
                                prompt.text = name.clone();
                            }
                        }
                        if r.double_clicked() && !is_dir {
                            accepted = prompt.path();
                        }
                    }
                });
            let label = ui.label("File name (or a full path):");
            let r = ui
                .add(egui::TextEdit::singleline(&mut prompt.text).desired_width(540.0))
                .labelled_by(label.id);
            let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.memory(|m| m.focused().is_none()) {
                r.request_focus();
            }
            ui.horizontal(|ui| {
                if ui.button("OK").clicked() || enter {
                    accepted = prompt.path();
                    close = accepted.is_some();
                }
                if ui.button("Cancel").clicked() || ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                    close = true;
                }
            });
        });
        if let Some(d) = go_to {
            prompt.dir = d;
        }
        // A folder typed and accepted is entered, not returned.
        if let Some(p) = &accepted
            && p.is_dir()
        {
            prompt.dir = p.clone();
            prompt.text.clear();
            return None;
        }
        let purpose = prompt.purpose;
        if close || accepted.is_some() {
            self.prompt = None;
        }
        accepted.map(|p| (purpose, with_extension(p, purpose)))
    }
}

impl Default for Dialogs {
    fn default() -> Self {
        Self::new()
    }
}

fn with_extension(p: PathBuf, purpose: Purpose) -> PathBuf {
    if matches!(purpose, Purpose::Open | Purpose::ImportProfile(_))
        || p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(purpose.extension()))
    {
        p
    } else {
        // "project." gets "project.ron", not "project..ron".
        let s = p.to_string_lossy();
        let stem = s.trim_end_matches('.');
        PathBuf::from(format!("{stem}.{}", purpose.extension()))
    }
}

/// Show the system dialog (blocking this worker thread) and return the chosen path.
fn native_dialog(
    purpose: Purpose,
    dir: Option<PathBuf>,
    file_name: Option<String>,
) -> Option<PathBuf> {
    let mut d = rfd::FileDialog::new().set_title(purpose.title());
    let name = match purpose {
        Purpose::ImportProfile(_) => "Road profile (CSV, OpenCRG)".to_string(),
        p => p.extension().to_uppercase(),
    };
    d = d.add_filter(name, &purpose.extensions());
    if let Some(dir) = dir.filter(|d| d.is_dir()) {
        d = d.set_directory(dir);
    }
    if purpose.saves() {
        if let Some(f) = file_name {
            d = d.set_file_name(f);
        }
        d.save_file()
    } else {
        d.pick_file()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_extension_is_added_once() {
        let p = |s: &str| with_extension(PathBuf::from(s), Purpose::SaveAs);
        assert_eq!(p("a/project"), PathBuf::from("a/project.ron"));
        assert_eq!(p("a/project."), PathBuf::from("a/project.ron"));
        assert_eq!(p("a/project.RON"), PathBuf::from("a/project.RON"));
        assert_eq!(
            with_extension(PathBuf::from("plot"), Purpose::ExportPlotPng),
            PathBuf::from("plot.png")
        );
        // A profile chosen is taken as it is, CSV or OpenCRG, and both are listed.
        for f in ["roads/a9.crg", "roads/a9.csv", "roads/a9"] {
            assert_eq!(
                with_extension(PathBuf::from(f), Purpose::ImportProfile(0)),
                PathBuf::from(f)
            );
        }
        assert!(Purpose::ImportProfile(2).lists("csv") && Purpose::ImportProfile(2).lists("CRG"));
        assert!(!Purpose::ImportProfile(2).lists("ron"));
        assert!(Purpose::SaveAs.lists("ron") && !Purpose::SaveAs.lists("csv"));
    }
}
