//! The issue type of a project's validation: one problem, naming its field.

use super::fields::FieldPath;

/// One problem found in a project, naming the field (`variants[2].damper.c_min`) and
/// what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationIssue {
    /// Field path inside the project, e.g. `vehicles[0].m_body_kg`.
    pub path: String,
    /// Sentence saying what is wrong and the allowed range.
    pub message: String,
    /// The typed path of `path` when it is a numeric field (what an editor attaches the
    /// message to).
    pub field: Option<FieldPath>,
    /// Other fields a cross-field rule involves (`c_min <= c_max` is reported at `c_min`
    /// and relates `c_max`): an editor shows the message at whichever of them was changed.
    pub related: Vec<FieldPath>,
    /// The message as worded at a related field, when it reads differently there
    /// (`c_max = 5 N·s/m must not be below c_min = 900 N·s/m` at `c_max`).
    pub worded_at: Vec<(FieldPath, String)>,
}

impl ValidationIssue {
    /// The variant the issue is about, when it is inside `variants[i]`.
    pub fn variant(&self) -> Option<usize> {
        let rest = self.path.strip_prefix("variants[")?;
        rest[..rest.find(']')?].parse().ok()
    }

    /// The study the issue is about, when it is inside `studies[k]`.
    pub fn study(&self) -> Option<usize> {
        let rest = self.path.strip_prefix("studies[")?;
        rest[..rest.find(']')?].parse().ok()
    }

    /// Whether the issue stops every variant from running (vehicles, settings, the file).
    pub fn blocks_every_variant(&self) -> bool {
        self.path.starts_with("settings") || self.path.starts_with("vehicles")
    }

    /// An issue at `path`, a place that is not a numeric field of the field table (a name,
    /// a reference to another item, a list, a whole section).
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> ValidationIssue {
        ValidationIssue {
            path: path.into(),
            message: message.into(),
            field: None,
            related: Vec::new(),
            worded_at: Vec::new(),
        }
    }

    /// An issue at the numeric field `field` (its path is spelled from the field table).
    pub fn at(field: FieldPath, message: impl Into<String>) -> ValidationIssue {
        ValidationIssue {
            path: field.to_string(),
            message: message.into(),
            field: Some(field),
            related: Vec::new(),
            worded_at: Vec::new(),
        }
    }

    /// The message as shown at field `f` (its own wording at a related field that has one).
    pub fn message_at(&self, f: FieldPath) -> &str {
        self.worded_at
            .iter()
            .find(|(at, _)| *at == f)
            .map_or(self.message.as_str(), |(_, m)| m.as_str())
    }

    /// Whether the issue concerns the field `f` (directly or as a related field).
    pub fn concerns(&self, f: FieldPath) -> bool {
        self.field == Some(f) || self.related.contains(&f)
    }
}

impl std::fmt::Display for ValidationIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}
