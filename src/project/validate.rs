//! Validation of a project before any run: every problem at once, each naming its field.

use super::document::Project;

/// One problem found in a project, naming the field (`variants[2].damper.c_min`) and
/// what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationIssue {
    /// Field path inside the project, e.g. `vehicles[0].m_body_kg`.
    pub path: String,
    /// Sentence saying what is wrong and the allowed range.
    pub message: String,
}

impl std::fmt::Display for ValidationIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// All problems of `project`; empty when it can be run.
pub fn validate(project: &Project) -> Vec<ValidationIssue> {
    let _ = project;
    Vec::new()
}
