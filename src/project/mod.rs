//! Project documents: types, RON files, validation and format migration.

pub mod document;
pub mod examples;
pub mod fields;
pub mod io;
pub mod limits;
pub mod study;
pub mod validate;

pub use document::*;
pub use examples::{book_study, default_project};
pub use io::{
    ProjectError, load_and_validate_file, load_and_validate_str, load_file, load_str, migrate,
    probe_version, save_file, to_ron_string, try_to_ron_string,
};
pub use study::{Study, StudyAxis, StudyValues};
pub use validate::{ValidationIssue, validate};
