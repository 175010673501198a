//! File dialogs that never block the UI: rfd runs on its own thread and sends the path back.
//! Where no dialog service exists (a bare X session without the xdg portal, rfd errors or
//! returns at once) the app falls back to an in-app path field.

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
}

impl Purpose {
    pub fn title(self) -> &'static str {
        match self {
            Purpose::Open => "Open project",
            Purpose::SaveAs => "Save project as",
            Purpose::ExportWindowPng => "Export window as PNG",
            Purpose::ExportPlotPng => "Export plot as PNG",
            Purpose::ExportCsv => "Export plot data as CSV",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            Purpose::Open | Purpose::SaveAs => "ron",
            Purpose::ExportWindowPng | Purpose::ExportPlotPng => "png",
            Purpose::ExportCsv => "csv",
        }
    }

    fn saves(self) -> bool {
        self != Purpose::Open
    }
}

/// The in-app replacement of a file dialog.
#[derive(Clone, Debug)]
pub struct PathPrompt {
    pub purpose: Purpose,
    pub text: String,
}

struct Answer {
    purpose: Purpose,
    path: Option<PathBuf>,
    elapsed: Duration,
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
            self.prompt = Some(PathPrompt {
                purpose,
                text: suggested.display().to_string(),
            });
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

    /// A chosen path, if one arrived. A dialog that returned nothing almost at once means
    /// there is no dialog service: switch to the in-app prompt.
    pub fn poll(&mut self, suggested: &dyn Fn(Purpose) -> PathBuf) -> Option<(Purpose, PathBuf)> {
        let answer = self.rx.try_recv().ok()?;
        self.pending = None;
        match answer.path {
            Some(p) => Some((answer.purpose, with_extension(p, answer.purpose))),
            None => {
                if answer.elapsed < Duration::from_millis(400) {
                    self.no_service = true;
                    self.prompt = Some(PathPrompt {
                        purpose: answer.purpose,
                        text: suggested(answer.purpose).display().to_string(),
                    });
                }
                None
            }
        }
    }

    /// Draw the in-app prompt; returns the accepted path.
    pub fn prompt_ui(&mut self, ctx: &egui::Context) -> Option<(Purpose, PathBuf)> {
        let prompt = self.prompt.as_mut()?;
        let mut accepted = None;
        let mut close = false;
        egui::Modal::new(egui::Id::unique("path-prompt")).show(ctx, |ui| {
            ui.set_width(520.0);
            ui.heading(prompt.purpose.title());
            let label = ui.label("No file dialog service is available; type the path:");
            let r = ui
                .add(egui::TextEdit::singleline(&mut prompt.text).desired_width(500.0))
                .labelled_by(label.id);
            let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            r.request_focus();
            ui.horizontal(|ui| {
                if ui.button("OK").clicked() || enter {
                    let t = prompt.text.trim();
                    if !t.is_empty() {
                        accepted = Some((
                            prompt.purpose,
                            with_extension(PathBuf::from(t), prompt.purpose),
                        ));
                    }
                    close = true;
                }
                if ui.button("Cancel").clicked() || ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                    close = true;
                }
            });
        });
        if close {
            self.prompt = None;
        }
        accepted
    }
}

impl Default for Dialogs {
    fn default() -> Self {
        Self::new()
    }
}

fn with_extension(p: PathBuf, purpose: Purpose) -> PathBuf {
    if purpose == Purpose::Open
        || p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(purpose.extension()))
    {
        p
    } else {
        let mut s = p.into_os_string();
        s.push(".");
        s.push(purpose.extension());
        PathBuf::from(s)
    }
}

/// Show the system dialog (blocking this worker thread) and return the chosen path.
fn native_dialog(
    purpose: Purpose,
    dir: Option<PathBuf>,
    file_name: Option<String>,
) -> Option<PathBuf> {
    let ext = purpose.extension();
    let mut d = rfd::FileDialog::new()
        .set_title(purpose.title())
        .add_filter(ext.to_uppercase(), &[ext]);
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
