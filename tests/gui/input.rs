//! Input: a click takes effect in the frame it happens, and random clicks, drags and keys
//! never break the workbench (undoing every step gives the project back).

use std::time::Duration;

use egui_kittest::kittest::Queryable;
use suspension_print::figure::views::View;
use suspension_window::Startup;
use suspension_window::commands::{Command, Edit};

use crate::harness::{SIZE, coarse_project, harness_with, step_until, write_project};

#[test]
fn a_click_takes_effect_in_the_frame_it_happens() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    // A tab click draws the new tab in the same frame.
    h.get_by_label(View::Indexes.label()).click();
    h.step();
    assert_eq!(h.state().tab(), View::Indexes);
    assert!(
        h.query_by_label_contains("below 1 is better").is_some(),
        "the Indexes tab was not drawn in the frame of the click"
    );
    // Undo from the menu: the edit is gone in the frame of the click.
    let n = h.state().project().variants.len();
    h.state_mut().push(Command::Edit(Edit::AddVariant));
    h.step();
    assert_eq!(h.state().project().variants.len(), n + 1);
    h.get_by_label("Edit").click();
    h.step();
    h.step();
    h.get_by_label_contains("Undo").click();
    h.step();
    assert_eq!(
        h.state().project().variants.len(),
        n,
        "undo waited for more input"
    );
    // Confirming Discard in the unsaved-changes prompt acts at once and asks for the
    // frame that shows it.
    h.state_mut().push(Command::Edit(Edit::AddVariant));
    h.step();
    h.state_mut().push(Command::New);
    h.step();
    h.step();
    h.get_by_label("Discard").click();
    h.step();
    assert!(
        !h.state().is_dirty(),
        "the new project replaced the edited one"
    );
    assert!(
        h.ctx.has_requested_repaint(),
        "no repaint requested after the click"
    );
}

/// Random use: clicks anywhere, drags, typed digits and editing keys, one event a frame,
/// from a fixed seed. Nothing may panic, and undoing every step gives the project back.
#[test]
fn random_clicks_keys_and_typing_never_break_the_workbench() {
    use rand::{RngExt, SeedableRng};
    let dir = tempfile::tempdir().expect("temp dir");
    // Opened from a file in a scratch folder, so any save or export lands there.
    let path = write_project(dir.path(), "fuzz.ron", &coarse_project());
    let mut h = harness_with(Startup {
        path: Some(path),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    let start = h.state().project().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let keys = [
        egui::Key::Enter,
        egui::Key::Escape,
        egui::Key::Tab,
        egui::Key::Backspace,
        egui::Key::ArrowUp,
        egui::Key::ArrowDown,
        egui::Key::Z,
        egui::Key::F5,
    ];
    for _ in 0..1500 {
        let pos = egui::pos2(
            rng.random_range(0.0..SIZE[0]),
            rng.random_range(0.0..SIZE[1]),
        );
        match rng.random_range(0..10) {
            0..=3 => {
                h.hover_at(pos);
                h.event(egui::Event::PointerButton {
                    pos,
                    button: egui::PointerButton::Primary,
                    pressed: true,
                    modifiers: egui::Modifiers::NONE,
                });
                h.step();
                h.event(egui::Event::PointerButton {
                    pos,
                    button: egui::PointerButton::Primary,
                    pressed: false,
                    modifiers: egui::Modifiers::NONE,
                });
            }
            4..=5 => {
                let digits = ["5", "-", "0", ".", "e", "1000", "-5", "abc"];
                let t = digits[rng.random_range(0..digits.len())];
                h.event(egui::Event::Text(t.to_string()));
            }
            6..=7 => {
                let k = keys[rng.random_range(0..keys.len())];
                let m = if k == egui::Key::Z {
                    egui::Modifiers::COMMAND
                } else {
                    egui::Modifiers::NONE
                };
                h.key_press_modifiers(m, k);
            }
            _ => h.hover_at(pos),
        }
        h.step();
    }
    h.state_mut().push(Command::Cancel);
    h.step();
    // Close whatever prompt is open, then undo everything.
    for _ in 0..3 {
        h.key_press(egui::Key::Escape);
        h.step();
    }
    for _ in 0..2000 {
        h.state_mut().push(Command::Undo);
        h.step();
    }
    assert_eq!(
        h.state().project(),
        &start,
        "undoing every step does not give the project back"
    );
    step_until(&mut h, Duration::from_secs(60), |a| a.active_workers() == 0);
}
