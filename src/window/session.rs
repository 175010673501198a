//! The session: the project document, its file, the undo history, the dirty state, the
//! validation of the document and the selection. Edits reach it only as `Edit` values
//! applied by the app's command loop.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::commands::{Edit, Selection};
use suspension_engine::project::fields::{Field, FieldPath};
use suspension_engine::project::{Damper, Project, ValidationIssue};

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
    /// The last damper coefficient changed (cross-field messages go there).
    changed_field: Option<FieldPath>,
    /// The variant whose inputs changed last (it runs first).
    pub last_edited: Option<usize>,
}

/// What an edit did.
pub enum Applied {
    /// The document changed.
    Changed,
    /// Nothing to change (the selection may have moved).
    Unchanged,
    /// Refused, with the reason.
    Refused(String),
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

    /// The document was written to `path`.
    pub fn saved_as(&mut self, path: &Path) {
        self.saved = self.project.clone();
        self.path = Some(path.to_path_buf());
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
    /// field group).
    pub fn apply_edit(&mut self, e: Edit) -> Applied {
        let before = self.project.clone();
        let edited = e.variant();
        if let Edit::SetDamper(i, d) = &e {
            self.changed_field =
                changed_damper_field(*i, before.variants.get(*i).map(|v| &v.damper), d);
        }
        let merge = e.merge_key();
        let label = e.label();
        match e.apply(&mut self.project) {
            Err(msg) => {
                self.project = before;
                Applied::Refused(msg)
            }
            Ok(sel) => {
                if let Some(s) = sel {
                    self.selection = s;
                }
                if self.project == before {
                    return Applied::Unchanged;
                }
                let now = Instant::now();
                let merged = match self.undo.last_mut() {
                    Some(u)
                        if merge.is_some() && u.merge == merge && u.at.elapsed() < MERGE_WINDOW =>
                    {
                        u.at = now;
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
                self.revalidate();
                Applied::Changed
            }
        }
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
                    && let Some(at) = i.field.replace(changed)
                {
                    i.path = changed.to_string();
                    i.related = vec![at];
                }
            }
        }
        out
    }
}

/// The path of the damper coefficient an edit of variant `i` changed (`c_min` or `c_max`).
fn changed_damper_field(i: usize, before: Option<&Damper>, after: &Damper) -> Option<FieldPath> {
    use Damper::SemiActive;
    match (before?, after) {
        (
            SemiActive {
                c_min: a, c_max: b, ..
            },
            SemiActive {
                c_min: c, c_max: d, ..
            },
        ) => {
            if b != d {
                Some(FieldPath::variant(i, Field::CMax))
            } else if a != c {
                Some(FieldPath::variant(i, Field::CMin))
            } else {
                None
            }
        }
        _ => None,
    }
}
