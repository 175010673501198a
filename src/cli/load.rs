//! The start of every command and its exit status: a project loaded, validated and
//! budgeted for a run, and the message of bad input.

use std::path::Path;

use suspension_engine::pipeline::{self, WorkEstimate};
use suspension_engine::project::Project;

use crate::cli::args::Selection;
use crate::cli::console::tell;

/// Success.
pub(crate) const EXIT_OK: i32 = 0;
/// A failure during the run.
pub(crate) const EXIT_FAILURE: i32 = 1;
/// Bad input: nothing was written.
pub(crate) const EXIT_BAD_INPUT: i32 = 2;

pub(crate) fn bad_input(message: &str) -> i32 {
    tell!("error: {message}");
    EXIT_BAD_INPUT
}

/// Load, validate and check the budget of a project, with the message a user needs on
/// failure. The project comes back with the effective budget in its settings.
pub(crate) fn load_for_run(
    path: &Path,
    selection: &Selection,
    with_output: bool,
) -> Result<(Project, WorkEstimate), String> {
    let mut project =
        suspension_engine::validation::load_and_validate_file(path).map_err(|e| e.to_string())?;
    let budget = selection.budget(&project);
    project.settings.budget = Some(budget);
    let estimate = pipeline::estimate(&project, &selection.analyses());
    pipeline::check_budget(&estimate, &budget, with_output)
        .map_err(|m| format!("{}: {m}", path.display()))?;
    Ok((project, estimate))
}
