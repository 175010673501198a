//! The study report: one self-contained HTML file (styles and figures inline, no scripts, no
//! external assets) of a project that has been run: the project, the program, the vehicles
//! and variants with units, the analysis settings and conventions, every print figure, the
//! index table (the rows of `indexes.csv`), the checks with their margins and the run times.
//!
//! [`html`] makes the text from a project and its results without running anything (the
//! window's export calls it with the results it holds; the command line's `report` runs the
//! project first, as `run` does); [`write_file`] puts it in place atomically.
//!
//! Every section is a `<section>` with a stable id ([`SECTION_IDS`]); every figure a
//! `<figure id="fig-<slug>">` ([`figure_id`]) with its title and caption as `<figcaption>`;
//! the index table is `<table id="index-table">`.

mod markup;
mod sections;

use std::path::Path;
use std::time::SystemTime;

pub use markup::{number, utc};

use crate::figure::{self, FigureError, FigureKind, PrintStyle};
use suspension_engine::pipeline::{Analysis, RunResults};
use suspension_engine::project::Project;

/// The ids of the report's sections, in document order.
pub const SECTION_IDS: [&str; 9] = [
    "project", "program", "vehicles", "variants", "settings", "figures", "indexes", "checks",
    "timings",
];

/// The id of the index table (the rows of `indexes.csv`).
pub const INDEX_TABLE_ID: &str = "index-table";

/// The id of the `<figure>` of a figure kind: `fig-` and its slug (`fig-comfort-fr`); the
/// prefix keeps the figures' ids apart from the sections' (`indexes`, `checks`).
pub fn figure_id(kind: FigureKind) -> String {
    format!("fig-{}", kind.slug())
}

/// What the report says about how it was made (beyond the project and its results).
#[derive(Clone, Debug, PartialEq)]
pub struct ReportMeta {
    /// When the report was made (shown in UTC); `None` leaves the date out.
    pub made_at: Option<SystemTime>,
    /// The analyses that were asked for (`run --only`); the report lists them.
    pub analyses: Vec<Analysis>,
    /// Wall time of the whole run (plan, jobs and assembly), s, when known.
    pub wall_time_s: Option<f64>,
    /// Size and type of the figures.
    pub style: PrintStyle,
}

impl Default for ReportMeta {
    /// Every analysis, no date, no wall time, figures of a full page width.
    fn default() -> Self {
        ReportMeta {
            made_at: None,
            analyses: Analysis::ALL.to_vec(),
            wall_time_s: None,
            style: PrintStyle::PAGE,
        }
    }
}

impl ReportMeta {
    /// A report made now, of a run of `analyses`.
    pub fn now(analyses: &[Analysis]) -> ReportMeta {
        ReportMeta {
            made_at: Some(SystemTime::now()),
            analyses: analyses.to_vec(),
            ..ReportMeta::default()
        }
    }
}

/// Why a report could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("a figure of the report: {0}")]
    Figure(#[from] FigureError),
    /// A table of the results could not be written (a number that is not finite).
    #[error("the {what} of the report: {message}")]
    Table { what: &'static str, message: String },
    /// The file's folder or name is not usable.
    #[error("{0}")]
    Path(String),
    #[error("writing {path}: {error}")]
    Write { path: String, error: std::io::Error },
}

/// The report of `project` (read from `source`, if it came from a file) and its `results`:
/// a complete HTML document. Draws every figure of [`FigureKind::all`] in `meta.style`;
/// runs nothing.
pub fn html(
    project: &Project,
    source: Option<&Path>,
    results: &RunResults,
    meta: &ReportMeta,
) -> Result<String, ReportError> {
    let figures = figure::render_all(project, results, &meta.style, false)?;
    sections::document(project, source, results, meta, &figures)
}

/// `Ok` when a report can be written to `path`: a file name in a folder that exists (the
/// folder is not created). The message names the path and what is wrong.
pub fn check_out_path(path: &Path) -> Result<(), ReportError> {
    let shown = path.display();
    let bad = |m: String| Err(ReportError::Path(m));
    if path.as_os_str().is_empty() {
        return bad("--out: the file name is empty".into());
    }
    if path.file_name().is_none() || path.as_os_str().to_string_lossy().ends_with('/') {
        return bad(format!(
            "{shown}: give the report a file name (e.g. report.html), not a folder"
        ));
    }
    if path.is_dir() {
        return bad(format!(
            "{shown}: is a folder; give the report a file name (e.g. {}/report.html)",
            shown
        ));
    }
    let dir = suspension_engine::fsutil::parent_dir(path);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => bad(format!("{shown}: {} is not a folder", dir.display())),
        Err(_) => bad(format!(
            "{shown}: the folder {} does not exist (create it first)",
            dir.display()
        )),
    }
}

/// Write `text` to `path` atomically (a temporary file in the same folder, renamed over
/// `path`): the previous file is untouched on failure.
pub fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    check_out_path(path)?;
    suspension_engine::fsutil::write_bytes_atomic(path, text.as_bytes()).map_err(|error| {
        ReportError::Write {
            path: path.display().to_string(),
            error,
        }
    })
}
