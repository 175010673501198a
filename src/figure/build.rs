//! From assembled results to [`Figure`]s.

use super::{Figure, FigureKind, FigureView};
use crate::pipeline::RunResults;
use crate::project::Project;

/// The figure `kind` of `r` (results of `p`) with the view `view`.
pub fn build(kind: FigureKind, p: &Project, _r: &RunResults, _view: &FigureView) -> Figure {
    Figure {
        kind,
        title: kind.slug(),
        caption: format!("project '{}'", p.name),
        panels: Vec::new(),
        table: None,
        legend: Vec::new(),
    }
}
