//! Reading and writing project files.

use std::path::{Path, PathBuf};

use super::document::Project;
use super::validate::ValidationIssue;

#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{origin}: {} problem(s):\n{}", issues.len(), issues.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        origin: String,
        issues: Vec<ValidationIssue>,
    },
}

/// Parse a project from RON text; `origin` names the file in messages.
pub fn load_str(text: &str, origin: &str) -> Result<Project, ProjectError> {
    ron::from_str(text).map_err(|e| ProjectError::Parse {
        origin: origin.to_string(),
        message: e.to_string(),
    })
}

/// Read and parse a project file.
pub fn load_file(path: &Path) -> Result<Project, ProjectError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProjectError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load_str(&text, &path.display().to_string())
}

/// The RON text of a project.
pub fn to_ron_string(project: &Project) -> String {
    ron::ser::to_string_pretty(project, ron::ser::PrettyConfig::default()).unwrap_or_default()
}

/// Write a project file.
pub fn save_file(project: &Project, path: &Path) -> Result<(), ProjectError> {
    std::fs::write(path, to_ron_string(project)).map_err(|source| ProjectError::Io {
        path: path.to_path_buf(),
        source,
    })
}
