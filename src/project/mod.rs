//! Project documents: types, RON files, validation and format migration.

pub mod document;
pub mod io;
pub mod validate;

pub use document::*;
pub use io::{ProjectError, load_file, load_str, save_file, to_ron_string};
pub use validate::{ValidationIssue, validate};
