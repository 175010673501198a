//! Editing the project: variants added, deleted, renamed and moved with undo; values that
//! mean what was typed (committed on Enter or when the focus leaves, refused at the field
//! with the validator's message); the LQ law's editor.

use std::time::Duration;

use egui_kittest::kittest::Queryable;
use suspension_engine::project::{self, Damper, Project};
use suspension_window::Startup;
use suspension_window::commands::{Command, Edit};

use crate::harness::{
    c_max_of, click_in_view, coarse_harness, coarse_project, harness_with, select, select_variant,
    step_until_shown, type_into,
};

#[test]
fn add_and_delete_variants_with_undo() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    let n = h.state().project().variants.len();
    // The "Add" beside "Variants" (the other one is the vehicle menu).
    let adds = h.get_all_by_label("Add").count();
    assert_eq!(adds, 2);
    h.get_all_by_label("Add")
        .last()
        .expect("add button")
        .click();
    h.step();
    h.step();
    assert_eq!(h.state().project().variants.len(), n + 1);
    let added = h.state().project().variants[n].name.clone();
    assert!(
        h.state()
            .project()
            .variants
            .iter()
            .filter(|v| v.name == added)
            .count()
            == 1
    );
    let issues = suspension_engine::validation::validate(h.state().project());
    assert!(issues.is_empty(), "{issues:?}");

    // Delete the selected (new) variant with the button under the list.
    h.get_by_label("Delete").click();
    h.step();
    h.step();
    assert_eq!(h.state().project().variants.len(), n);
    assert!(h.state().project().variant(&added).is_none());

    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().variants.len(), n + 1);
    h.state_mut().push(Command::Redo);
    h.step();
    assert_eq!(h.state().project().variants.len(), n);
    h.state_mut().push(Command::Edit(Edit::DuplicateVariant(0)));
    h.step();
    assert_eq!(h.state().project().variants.len(), n + 1);
    assert_eq!(
        h.state().project().variants[1].damper,
        h.state().project().variants[0].damper
    );
}

#[test]
fn invalid_values_show_where_the_field_is() {
    let mut p = coarse_project();
    let i = p
        .variants
        .iter()
        .position(|v| matches!(v.damper, Damper::SemiActive { .. }))
        .expect("semi-active");
    if let Damper::SemiActive { c_min, .. } = &mut p.variants[i].damper {
        *c_min = -5.0;
    }
    let issues = suspension_engine::validation::validate(&p);
    let issue = issues
        .iter()
        .find(|x| x.path == format!("variants[{i}].damper.c_min"))
        .expect("validator flags c_min");
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().push(Command::Select(
        suspension_window::commands::Selection::Variant(i),
    ));
    h.step();
    h.step();
    assert!(
        h.query_by_label(&issue.message).is_some(),
        "message under the field: {}",
        issue.message
    );
}

#[test]
fn deleting_the_reference_moves_it_and_undo_restores_it() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    let reference = h.state().project().settings.reference.clone();
    let i = h
        .state()
        .project()
        .variants
        .iter()
        .position(|v| v.name == reference)
        .expect("reference variant");
    h.state_mut().push(Command::Edit(Edit::DeleteVariant(i)));
    h.step();
    let p = h.state().project();
    assert!(p.variant(&reference).is_none());
    let now = p.settings.reference.clone();
    assert!(
        p.variant(&now)
            .is_some_and(|v| matches!(v.damper, project::Damper::Passive { .. })),
        "reference moved to '{now}'"
    );
    let issues = suspension_engine::validation::validate(p);
    assert!(issues.is_empty(), "{issues:?}");
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().settings.reference, reference);
    assert!(h.state().project().variant(&reference).is_some());
}

#[test]
fn a_variant_is_renamed_when_editing_ends_not_on_every_key() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    // The first variant is selected at start; its editor has the only "Name" field.
    let old = h.state().project().variants[0].name.clone();
    h.get_by_label("Name").focus();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    // Typing the name of another variant is fine while editing: nothing is renamed yet.
    let other = h.state().project().variants[1].name.clone();
    h.get_by_label("Name").type_text(&other);
    h.run_steps(2);
    assert_eq!(h.state().project().variants[0].name, old);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label("Name").type_text("soft-900");
    h.run_steps(2);
    assert_eq!(
        h.state().project().variants[0].name,
        old,
        "renamed while typing"
    );
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    assert_eq!(h.state().project().variants[0].name, "soft-900");
    // One undo step for the whole rename.
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().variants[0].name, old);
}

#[test]
fn typing_5000_key_by_key_into_c_max_gives_5000_and_runs_only_after_the_commit() {
    let mut h = coarse_harness(true);
    let i = select_variant(&mut h, "skyhook");
    let before = c_max_of(h.state().project(), i);
    assert_ne!(before, 5000.0);
    type_into(&mut h, "c_max", "5000");
    // Nothing applied, nothing run while typing ("5" alone would be below c_min).
    assert_eq!(
        c_max_of(h.state().project(), i),
        before,
        "applied per keystroke"
    );
    assert!(
        h.state().jobs_started().is_empty(),
        "a run started before the commit"
    );
    assert!(!h.state().is_dirty());
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(c_max_of(h.state().project(), i), 5000.0);
    // The committed edit runs at once: the edited variant's jobs, first.
    let started = h.state().jobs_started();
    assert!(!started.is_empty(), "no run after the commit");
    assert_eq!(started[0].0.as_deref(), Some("skyhook"));
    h.state_mut().push(Command::Cancel);
    h.step();
    // One undo step, named by the field and its old and new values with the unit.
    assert_eq!(
        h.state().last_change(),
        Some(format!("\"skyhook\": c_max {before} → 5000 N·s/m").as_str())
    );
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(c_max_of(h.state().project(), i), before);
    assert_eq!(h.state().last_change(), None);
    h.state_mut().push(Command::Cancel);
    h.step();
}

#[test]
fn a_negative_body_mass_is_refused_with_its_message_at_the_field() {
    let mut h = coarse_harness(true);
    select(&mut h, suspension_window::commands::Selection::Vehicle(0));
    let before = h.state().project().vehicles[0].m_body_kg;
    type_into(&mut h, "Sprung mass M", "-5");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    // Not clamped, not applied, not run: the project keeps its mass...
    assert_eq!(h.state().project().vehicles[0].m_body_kg, before);
    assert!(!h.state().is_dirty());
    assert!(h.state().jobs_started().is_empty());
    // ...and the validator's message for that field stands beside it.
    let mut p = h.state().project().clone();
    p.vehicles[0].m_body_kg = -5.0;
    let issue = suspension_engine::validation::validate(&p)
        .into_iter()
        .find(|x| x.path == "vehicles[0].m_body_kg")
        .expect("the validator refuses a negative mass");
    let shown = h.query_all_by_label_contains(&issue.message).count();
    assert!(shown > 0, "message not shown: {}", issue.message);
    // A valid value typed next is applied.
    type_into(&mut h, "Sprung mass M", "120");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(h.state().project().vehicles[0].m_body_kg, 120.0);
    h.state_mut().push(Command::Cancel);
    h.step();
}

#[test]
fn a_cross_field_rule_is_reported_at_the_field_changed() {
    let mut h = coarse_harness(false);
    let i = select_variant(&mut h, "skyhook");
    let before = c_max_of(h.state().project(), i);
    type_into(&mut h, "c_max", "5");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        c_max_of(h.state().project(), i),
        before,
        "c_max below c_min applied"
    );
    // The message at the field typed names it, the rule and both values with units.
    let at_c_max = "c_max = 5 N·s/m must not be below c_min = 900 N·s/m (0 <= c_min <= c_max)";
    assert!(
        h.query_all_by_label_contains(at_c_max).count() > 0,
        "the c_min <= c_max rule is not shown at c_max as typed"
    );
    assert!(
        h.query_all_by_label_contains("must not exceed c_max")
            .count()
            == 0,
        "the rule is worded at c_min although c_max was typed"
    );
}

#[test]
fn a_value_typed_before_clicking_up_stays_with_its_variant() {
    let mut h = coarse_harness(false);
    let i = select_variant(&mut h, "skyhook");
    let neighbour = h.state().project().variants[i - 1].clone();
    type_into(&mut h, "c_max", "4444");
    // No Enter: the click on Up takes the focus away, which commits the value.
    h.get_by_label("Up").click();
    h.step();
    h.step();
    let p = h.state().project();
    assert_eq!(
        p.variants[i - 1].name,
        "skyhook",
        "the variant did not move up"
    );
    assert_eq!(c_max_of(p, i - 1), 4444.0, "the typed value went elsewhere");
    assert_eq!(p.variants[i], neighbour, "the neighbour was changed");
}

#[test]
fn a_whole_number_field_refuses_a_negative_value_as_typed() {
    let mut h = coarse_harness(false);
    select(&mut h, suspension_window::commands::Selection::Settings);
    let before = h.state().project().settings.sine_sweep.settle_min_periods;
    type_into(&mut h, "Settling periods", "-3");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.sine_sweep.settle_min_periods,
        before,
        "a negative count was saturated and applied"
    );
    assert!(h.query_all_by_label_contains("whole number").count() > 0);
}

fn law_of(p: &Project, i: usize) -> project::ControlLaw {
    match &p.variants[i].damper {
        Damper::SemiActive { law, .. } => law.clone(),
        Damper::Passive { .. } => panic!("semi-active variant expected"),
    }
}

#[test]
fn the_lq_editor_shows_the_weights_the_presets_and_the_resolved_gain() {
    use suspension_engine::project::LqWeights;
    let mut h = coarse_harness(false);
    let i = select_variant(&mut h, "skyhook");
    // Choose the law in the variant editor: a new LQ law has the balanced weights.
    click_in_view(&mut h, "Control law");
    h.get_by_label("LQ (clipped optimal)").click();
    h.step();
    h.step();
    assert_eq!(law_of(h.state().project(), i), LqWeights::BALANCED.law());
    for label in ["q_a", "q_d", "q_t", "r", "LQ preset", "LQ gain K"] {
        assert!(
            h.query_by_label(label).is_some(),
            "no '{label}' in the LQ editor"
        );
    }
    // The gain the engine resolves for the variant's vehicle (the motorcycle), solved off
    // the UI thread.
    let gain = "K1 = 0 N/m, K2 = -1566.3 N·s/m, K3 = 34006 N/m, K4 = 1043.3 N·s/m";
    step_until_shown(&mut h, gain, Duration::from_secs(5));
    // The preset selector sets the four weights in one edit (past the window in which
    // consecutive edits of one damper merge into one undo step).
    std::thread::sleep(Duration::from_millis(1600));
    click_in_view(&mut h, "LQ preset");
    h.get_by_label("comfort").click();
    h.step();
    h.step();
    assert_eq!(law_of(h.state().project(), i), LqWeights::COMFORT.law());
    step_until_shown(
        &mut h,
        "K2 = -1374.9 N·s/m, K3 = -8224.5 N/m, K4 = 113.64 N·s/m",
        Duration::from_secs(5),
    );
    h.state_mut().push(Command::Undo);
    h.step();
    h.step();
    assert_eq!(
        law_of(h.state().project(), i),
        LqWeights::BALANCED.law(),
        "undo did not restore the weights before the preset"
    );
    // q_d = 0 is refused as typed, with the validator's message at the field.
    type_into(&mut h, "q_d", "0");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(law_of(h.state().project(), i), LqWeights::BALANCED.law());
    assert!(
        h.query_all_by_label_contains("degenerate without a zdef weight")
            .count()
            > 0,
        "the q_d message is not shown"
    );
}
