//! Project documents: types, RON files, format migration and the issue type of validation
//! (the validation itself, which needs the physics, is `crate::validation`).

pub mod document;
pub mod examples;
pub mod fields;
pub mod io;
pub mod issue;
pub mod limits;
pub mod preserve;
pub mod study;

pub use document::*;
pub use examples::{book_study, default_project};
pub use io::{
    LaidOut, ProjectError, laid_out_text, load_file, load_file_with_text, load_str, migrate,
    probe_version, save_file, save_file_laid_out, to_ron_string, try_to_ron_string,
};
pub use issue::ValidationIssue;
pub use study::{Study, StudyAxis, StudyValues};
