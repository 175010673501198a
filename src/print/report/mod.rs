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
mod meta;
mod sections;

use std::path::Path;

pub use markup::{number, utc};
pub use meta::{INDEX_TABLE_ID, ReportError, ReportMeta, SECTION_IDS, figure_id};

use crate::figure::{self};
use suspension_engine::pipeline::RunResults;
use suspension_engine::project::Project;

/// The report of `project` (read from `source`, if it came from a file) and its `results`:
/// a complete HTML document. Draws every figure of
/// [`FigureKind::all`](figure::FigureKind::all) in `meta.style`; runs nothing.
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
