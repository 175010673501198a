//! The window's state by role, beside the session (the document) and the runs: the shell
//! (status line, messages, prompts, dialogs, Help) and the exports.

use std::path::PathBuf;

use suspension_engine::project::Project;

use super::export::Exporter;
use super::figure_export::FigureDialog;
use super::files::{Dialogs, Purpose};
use super::help::{DocsView, HelpPage};

/// An action waiting for the answer to "save changes first?".
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum AfterConfirm {
    New,
    Open,
    OpenPath(PathBuf),
    Quit,
}

/// What the window says and asks: the status line, the error shown, the prompts and
/// dialogs, the window title, Help.
pub(crate) struct Shell {
    pub(crate) status: String,
    pub(crate) error: Option<(String, String)>,
    pub(crate) confirm: Option<AfterConfirm>,
    /// Continue with this once the pending Save As succeeds.
    pub(crate) after_save: Option<AfterConfirm>,
    /// The project when an Open dialog was requested.
    pub(crate) open_asked_with: Option<Project>,
    pub(crate) dialogs: Dialogs,
    pub(crate) allow_close: bool,
    pub(crate) title: String,
    /// A save asked for whose file's layout cannot be kept: the path, why, and how many
    /// comments the plain text would lose (asked before anything is written).
    pub(crate) layout_warning: Option<(std::path::PathBuf, String, usize)>,
    /// The help page open, if any.
    pub(crate) help: Option<HelpPage>,
    /// The documents' search, kept while Help is closed and opened again.
    pub(crate) help_docs: DocsView,
}

impl Shell {
    pub(crate) fn new(status: &str) -> Shell {
        Shell {
            status: status.into(),
            error: None,
            confirm: None,
            after_save: None,
            open_asked_with: None,
            dialogs: Dialogs::new(),
            allow_close: false,
            title: String::new(),
            layout_warning: None,
            help: None,
            help_docs: DocsView::default(),
        }
    }
}

/// The exports: the PNG exporter, the figure dialog, a PNG waiting for the end of the
/// frame, and whether an off-screen export is being drawn (commands wait meanwhile).
#[derive(Default)]
pub(crate) struct Exports {
    pub(crate) exporter: Exporter,
    pub(crate) figure_dialog: FigureDialog,
    /// A PNG export waiting for the end of the frame.
    pub(crate) pending_png: Option<(PathBuf, Purpose)>,
    /// Drawing an off-screen export: commands are not applied meanwhile.
    pub(crate) offscreen: bool,
}
