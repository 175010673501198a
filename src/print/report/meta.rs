//! What a report says about its run (the program, the time, the analyses, the style) and
//! the stable ids of its sections and figures.

use std::time::SystemTime;

use crate::figure::{FigureError, FigureKind, PrintStyle};
use suspension_engine::pipeline::Analysis;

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
