//! Project files: save and reopen, a broken file, a dropped file, the unsaved-changes
//! prompts and the in-app file browser.

use std::path::{Path, PathBuf};

use egui_kittest::kittest::Queryable;
use suspension_engine::project;
use suspension_window::Startup;
use suspension_window::commands::{Command, Edit};

use crate::harness::{coarse_project, harness_on, harness_with, write_project};

#[test]
fn save_and_reopen_gives_the_same_project() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut p = coarse_project();
    p.name = "round trip".into();
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().push(Command::Edit(Edit::MoveVariant(2, 1)));
    h.state_mut()
        .push(Command::Edit(Edit::SetVariantColor(0, [1, 2, 3])));
    h.step();
    assert!(h.state().is_dirty());
    let path = dir.path().join("saved.ron");
    h.state_mut().push(Command::SaveTo(path.clone()));
    h.step();
    assert!(
        h.state().error_message().is_none(),
        "{:?}",
        h.state().error_message()
    );
    assert!(!h.state().is_dirty());
    assert!(h.state().title().starts_with("saved.ron - "));
    let saved = h.state().project().clone();

    let h2 = harness_on(&path);
    assert_eq!(h2.state().project(), &saved);
    assert_eq!(project::load_file(&path).expect("reload"), saved);
}

#[test]
fn a_broken_file_shows_an_error_and_keeps_the_project() {
    let dir = tempfile::tempdir().expect("temp dir");
    let broken = dir.path().join("broken.ron");
    std::fs::write(&broken, "(version: 1, vehicles: [ oops").expect("write");
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    let before = h.state().project().clone();
    h.state_mut().push(Command::OpenPath(broken.clone()));
    h.step();
    h.step();
    let msg = h
        .state()
        .error_message()
        .expect("an error is shown")
        .to_string();
    assert!(msg.contains("broken.ron"), "{msg}");
    assert_eq!(h.state().project(), &before);
    assert!(h.state().path().is_none());
    // The message is on screen, and OK closes it.
    // (a few frames: the modal fades in)
    h.run_steps(5);
    assert!(h.query_by_label("Could not open the project").is_some());
    h.get_by_label("OK").click();
    h.step();
    assert!(h.state().error_message().is_none());
}

/// A file dropped on the window, as the windowing integration hands it over.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropping_a_project_file_opens_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut other = coarse_project();
    other.name = "dropped".into();
    let path = write_project(dir.path(), "dropped.ron", &other);
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(path.clone())));
    h.step();
    h.step();
    assert_eq!(h.state().path(), Some(path.as_path()));
    assert_eq!(h.state().project().name, "dropped");
}

#[test]
fn opening_with_unsaved_changes_asks_then_prompts_for_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut other = coarse_project();
    other.name = "other".into();
    let path = write_project(dir.path(), "other.ron", &other);
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.state_mut()
        .push(Command::Edit(Edit::SetVariantVisible(0, false)));
    h.step();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(5);
    assert!(h.query_by_label("Unsaved changes").is_some());
    h.get_by_label("Discard").click();
    h.run_steps(5);
    // No dialog service here: the in-app file browser asks for the file (a full path can be
    // typed into its name field).
    assert!(h.query_by_label("Open project").is_some());
    assert!(h.state().is_dirty(), "nothing replaced yet");
    h.get_by_label("File name (or a full path):").focus();
    h.run_steps(1);
    h.get_by_label("File name (or a full path):")
        .type_text(&path.display().to_string());
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(3);
    assert_eq!(h.state().project().name, "other");
    assert!(!h.state().is_dirty());
}

#[test]
fn closing_with_unsaved_changes_asks_first() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut()
        .push(Command::Edit(Edit::SetVariantVisible(0, false)));
    h.step();
    assert!(h.state().is_dirty());
    h.state_mut().push(Command::Quit);
    h.run_steps(5);
    assert!(h.query_by_label("Unsaved changes").is_some());
    // Cancel keeps everything as it was.
    h.get_all_by_label("Cancel")
        .last()
        .expect("modal cancel")
        .click();
    h.run_steps(3);
    assert!(h.query_by_label("Unsaved changes").is_none());
    assert!(h.state().is_dirty());
    assert!(!h.state().project().variants[0].visible);
}

#[test]
fn the_in_app_file_browser_lists_the_project_folder_and_opens_a_click() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut other = coarse_project();
    other.name = "other".into();
    write_project(dir.path(), "other.ron", &other);
    let first = write_project(dir.path(), "first.ron", &coarse_project());
    std::fs::create_dir(dir.path().join("sub")).expect("sub folder");
    let mut h = harness_with(Startup {
        path: Some(first),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(3);
    assert!(h.query_by_label("sub/").is_some(), "folders are listed");
    h.get_by_label("other.ron").click();
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(3);
    assert_eq!(h.state().project().name, "other");
}

/// Every comment of a RON text, as written.
fn comments(text: &str) -> Vec<String> {
    project::preserve::comments(text)
}

#[test]
fn saving_an_opened_example_keeps_its_comments() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = project::examples::OPTIMAL_BOUND;
    let path = dir.path().join("optimal-bound.ron");
    std::fs::write(&path, text).expect("written");
    let mut h = harness_on(&path);
    h.state_mut()
        .push(Command::Edit(Edit::SetVariantColor(0, [1, 2, 3])));
    h.state_mut()
        .push(Command::Edit(Edit::RenameVariant(1, "renamed".into())));
    h.step();
    h.state_mut().push(Command::Save);
    h.step();
    assert!(h.state().error_message().is_none());
    assert!(!h.state().is_dirty());
    let saved = std::fs::read_to_string(&path).expect("read back");
    let kept = comments(&saved);
    for c in comments(text) {
        assert!(kept.contains(&c), "lost {c:?}");
    }
    assert_eq!(
        &project::load_file(&path).expect("reloads"),
        h.state().project()
    );
    // Saved again after another edit, still every comment.
    h.state_mut()
        .push(Command::Edit(Edit::SetVariantVisible(0, false)));
    h.step();
    h.state_mut().push(Command::Save);
    h.step();
    let again = std::fs::read_to_string(&path).expect("read back");
    assert_eq!(comments(&again), kept);
}

#[test]
fn the_built_in_project_runs_at_start_and_its_save_as_keeps_the_comments() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        auto_run: Some(true),
        ..Default::default()
    });
    assert!(h.state().is_running(), "the built-in project did not run");
    h.state_mut().push(Command::Cancel);
    h.step();
    let path = dir.path().join("mine.ron");
    h.state_mut().push(Command::SaveTo(path.clone()));
    h.step();
    let saved = std::fs::read_to_string(&path).expect("saved");
    let kept = comments(&saved);
    for c in comments(project::examples::BOOK_MOTORCYCLE) {
        assert!(kept.contains(&c), "lost {c:?}");
    }
}

#[test]
fn dialogs_start_in_the_projects_folder_and_remember_the_last_folder_per_purpose() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The built-in project (run from the repository): the Open prompt lists `projects/`.
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(3);
    assert!(
        h.query_by_label("optimal-bound.ron").is_some(),
        "the Open prompt does not list projects/"
    );
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    // An opened project: its folder; an export folder chosen once is kept for that kind.
    let first = write_project(dir.path(), "first.ron", &coarse_project());
    let exports = dir.path().join("exports");
    std::fs::create_dir(&exports).expect("folder");
    std::fs::write(exports.join("old.csv"), "x\n").expect("file");
    let mut h = harness_with(Startup {
        path: Some(first),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.state_mut().push(Command::ExportCsv);
    h.run_steps(3);
    assert!(
        h.query_by_label("exports/").is_some(),
        "not in the project's folder"
    );
    h.get_by_label("exports/").click();
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(5);
    assert!(
        h.state().error_message().is_none(),
        "{:?}",
        h.state().error_message()
    );
    // The next CSV export opens in `exports/`; a project dialog still in the project's.
    h.state_mut().push(Command::ExportCsv);
    h.run_steps(3);
    assert!(
        h.query_by_label("old.csv").is_some(),
        "the CSV folder was forgotten"
    );
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    h.state_mut().push(Command::SaveAs);
    h.run_steps(3);
    assert!(h.query_by_label("first.ron").is_some());
}
