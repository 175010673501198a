//! The session: the project document, its file, the undo history, the dirty state, the
//! validation of the document and the selection. Edits reach it only as `Edit` values
//! applied by the app's command loop.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::commands::{Edit, Selection};
use suspension_engine::project::fields::{FieldPath, Owner, RoadAt};
use suspension_engine::project::{Project, ValidationIssue};

/// Consecutive edits of one field group within this time form one undo step (a drag).
const MERGE_WINDOW: Duration = Duration::from_millis(1500);

struct UndoEntry {
    project: Project,
    label: String,
    merge: Option<String>,
    at: Instant,
}

pub struct Session {
    pub project: Project,
    /// The project as last loaded or saved; dirty = different from it.
    saved: Project,
    pub path: Option<PathBuf>,
    undo: Vec<UndoEntry>,
    redo: Vec<UndoEntry>,
    /// The validation of `project`, kept current.
    pub issues: Vec<ValidationIssue>,
    pub selection: Selection,
    /// The last numeric field changed (a cross-field rule's message goes there).
    changed_field: Option<FieldPath>,
    /// The variant whose inputs changed last (it runs first).
    pub last_edited: Option<usize>,
    /// The file's text as loaded or last saved: a save keeps its layout and comments.
    pub layout: Option<std::sync::Arc<str>>,
}

/// What an edit did.
pub enum Applied {
    /// The document changed.
    Changed,
    /// Nothing to change (the selection may have moved).
    Unchanged,
    /// Refused, with the reason.
    Refused(String),
    /// A typed value the validation refuses at its field: not applied, the message for the
    /// field (naming it, the rule and the values).
    RefusedAt(FieldPath, String),
}

impl Session {
    pub fn new(project: Project) -> Session {
        let selection = if project.variants.is_empty() {
            Selection::Project
        } else {
            Selection::Variant(0)
        };
        Session {
            saved: project.clone(),
            issues: suspension_engine::validation::validate(&project),
            project,
            path: None,
            undo: Vec::new(),
            redo: Vec::new(),
            selection,
            changed_field: None,
            last_edited: None,
            layout: None,
        }
    }

    /// Replace the document (a new or opened project): no history, not dirty.
    pub fn replace(&mut self, project: Project, path: Option<PathBuf>) {
        *self = Session::new(project);
        self.path = path;
    }

    pub fn is_dirty(&self) -> bool {
        self.project != self.saved
    }

    /// The document was written to `path` as `text`.
    pub fn saved_as(&mut self, path: &Path, text: &str) {
        self.saved = self.project.clone();
        self.path = Some(path.to_path_buf());
        self.layout = Some(text.into());
    }

    /// The file name, or the project's name for a document that has no file yet.
    pub fn file_label(&self) -> String {
        self.path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_else(|| {
                if self.project.name.trim().is_empty() {
                    "Untitled".into()
                } else {
                    self.project.name.clone()
                }
            })
    }

    pub fn selected_variant(&self) -> Option<usize> {
        match self.selection {
            Selection::Variant(i) => Some(i),
            _ => None,
        }
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Label of the step Undo would take back.
    pub fn last_change(&self) -> Option<&str> {
        self.undo.last().map(|u| u.label.as_str())
    }

    /// Apply `e` as one undo step (merged with the previous one for a drag of the same
    /// field group). The edited document is validated once, here: a typed field value the
    /// validation refuses at that field is not applied ([`Applied::RefusedAt`]).
    pub fn apply_edit(&mut self, e: Edit) -> Applied {
        let mut edited_project = self.project.clone();
        let edited = e.variant();
        let field = match &e {
            Edit::SetField { path, typed, .. } => Some((*path, *typed)),
            _ => None,
        };
        let merge = e.merge_key();
        let label = match &e {
            Edit::SetField { path, value, .. } => field_label(&self.project, *path, *value),
            _ => e.label(),
        };
        let sel = match e.apply(&mut edited_project) {
            Err(msg) => return Applied::Refused(msg),
            Ok(sel) => sel,
        };
        if let Some(s) = sel {
            self.selection = s;
        }
        if edited_project == self.project {
            return Applied::Unchanged;
        }
        let issues = suspension_engine::validation::validate(&edited_project);
        if let Some((path, true)) = field {
            let here: Vec<String> = issues
                .iter()
                .filter(|i| i.concerns(path))
                .map(|i| refusal_text(path, i.message_at(path)))
                .collect();
            if !here.is_empty() {
                return Applied::RefusedAt(path, here.join("; "));
            }
        }
        if let Some((path, _)) = field {
            self.changed_field = Some(path);
        }
        let before = std::mem::replace(&mut self.project, edited_project);
        let now = Instant::now();
        let merged = match self.undo.last_mut() {
            Some(u) if merge.is_some() && u.merge == merge && u.at.elapsed() < MERGE_WINDOW => {
                u.at = now;
                // A drag's step names where it started and where it ends.
                if let Some((path, _)) = field
                    && let (Some(old), Some(new)) = (path.get(&u.project), path.get(&self.project))
                {
                    u.label = value_change_label(&u.project, path, old, new);
                }
                true
            }
            _ => false,
        };
        if !merged {
            self.undo.push(UndoEntry {
                project: before,
                label,
                merge,
                at: now,
            });
        }
        self.redo.clear();
        if edited.is_some() {
            self.last_edited = edited;
        }
        self.issues = issues;
        self.fix_selection();
        Applied::Changed
    }

    /// Take back (or redo) one step; returns its label.
    pub fn undo_redo(&mut self, undo: bool) -> Option<String> {
        let (from, to) = if undo {
            (&mut self.undo, &mut self.redo)
        } else {
            (&mut self.redo, &mut self.undo)
        };
        let entry = from.pop()?;
        let current = std::mem::replace(&mut self.project, entry.project);
        to.push(UndoEntry {
            project: current,
            label: entry.label.clone(),
            merge: None,
            at: Instant::now(),
        });
        // The next edit starts a step of its own instead of merging into the entry now on
        // top of the undo stack.
        if let Some(top) = self.undo.last_mut() {
            top.merge = None;
        }
        self.revalidate();
        Some(entry.label)
    }

    fn revalidate(&mut self) {
        self.issues = suspension_engine::validation::validate(&self.project);
        self.fix_selection();
    }

    /// A selection past the end of its list moves to the last item.
    fn fix_selection(&mut self) {
        self.selection = match self.selection {
            Selection::Variant(i) if i >= self.project.variants.len() => {
                if self.project.variants.is_empty() {
                    Selection::Project
                } else {
                    Selection::Variant(self.project.variants.len() - 1)
                }
            }
            Selection::Vehicle(i) if i >= self.project.vehicles.len() => Selection::Project,
            s => s,
        };
    }

    /// The issues as the editor shows them: a cross-field rule at the field just changed.
    pub fn shown_issues(&self) -> Vec<ValidationIssue> {
        let mut out = self.issues.clone();
        if let Some(changed) = self.changed_field {
            for i in &mut out {
                if i.related.contains(&changed)
                    && let Some(at) = i.field
                {
                    i.message = i.message_at(changed).to_string();
                    i.field = Some(changed);
                    i.path = changed.to_string();
                    i.related = vec![at];
                    i.worded_at.clear();
                }
            }
        }
        out
    }
}

/// The name of a field's owner as a user reads it: the variant's or vehicle's name, the
/// settings, the ISO test.
fn owner_label(p: &Project, path: FieldPath) -> String {
    match path.owner {
        Owner::Vehicle(i) => p.vehicles.get(i).map_or_else(
            || format!("vehicle {i}"),
            |v| format!("vehicle \"{}\"", v.name),
        ),
        Owner::Variant(i) => p
            .variants
            .get(i)
            .map_or_else(|| format!("variant {i}"), |v| format!("\"{}\"", v.name)),
        Owner::RearDamper(i) => p.variants.get(i).map_or_else(
            || format!("variant {i} (rear)"),
            |v| format!("\"{}\" (rear damper)", v.name),
        ),
        Owner::Settings => "settings".into(),
        Owner::IsoTest(i) | Owner::Road(RoadAt::IsoTest(i)) => format!("ISO test {}", i + 1),
        Owner::Road(RoadAt::Noise) => "random road".into(),
    }
}

/// A value in the field's editor units, without the unit: `4300`, `10`.
fn shown_number(path: FieldPath, si: f64) -> f64 {
    let spec = path.field.spec();
    let x = si * spec.scale;
    if spec.integer { x.round() } else { x }
}

/// " N·s/m", or nothing for a field without a unit.
fn unit_suffix(path: FieldPath) -> String {
    let unit = path.field.spec().shown_unit;
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// "\"skyhook\": c_max 4300 → 5000 N·s/m".
fn value_change_label(p: &Project, path: FieldPath, old: f64, new: f64) -> String {
    format!(
        "{}: {} {} → {}{}",
        owner_label(p, path),
        path.field.spec().label,
        shown_number(path, old),
        shown_number(path, new),
        unit_suffix(path)
    )
}

/// The undo label of setting `path` to `value` in `p`.
fn field_label(p: &Project, path: FieldPath, value: f64) -> String {
    match path.get(p) {
        Some(old) => value_change_label(p, path, old, value),
        None => format!(
            "{}: {} set to {}{}",
            owner_label(p, path),
            path.field.spec().label,
            shown_number(path, value),
            unit_suffix(path)
        ),
    }
}

/// The message of a refused typed value: the field's name first, then the rule.
fn refusal_text(path: FieldPath, message: &str) -> String {
    let name = path.field.suffix().rsplit('.').next().unwrap_or("");
    if message.starts_with(name) {
        message.to_string()
    } else {
        format!("{name}: {message}")
    }
}
