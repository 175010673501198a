//! Help: F1 opens the product's documents in a Help window, on the methods reference; a
//! query typed key by key into its search keeps the matching sections and counts them per
//! document in the list, and clearing the query brings the whole document back.

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use suspension_window::WorkbenchApp;

use crate::harness::coarse_harness;

/// The search field's hint (the field has no label of its own).
const SEARCH_HINT: &str = "e.g. skyhook, dt_s, Wk";

/// Section headings of the methods reference: the first section mentions skyhook, the
/// second does not.
const WITH_SKYHOOK: &str = "1. Quarter-car model";
const WITHOUT_SKYHOOK: &str = "2. Damper models";

fn search_field_shown(h: &Harness<'_, WorkbenchApp>) -> bool {
    h.query_by(|n| n.placeholder() == Some(SEARCH_HINT))
        .is_some()
}

/// The text field that has the keyboard focus.
fn focused_text_field<'a>(h: &'a Harness<'_, WorkbenchApp>) -> egui_kittest::Node<'a> {
    h.get_by(|n| n.role() == Role::TextInput && n.is_focused())
}

/// The number in "Methods (n)" of the document list.
fn methods_count(h: &Harness<'_, WorkbenchApp>) -> usize {
    let entry = h.get_by_label_contains("Methods (");
    let label = entry
        .accesskit_node()
        .label()
        .expect("a labelled list entry");
    label
        .strip_prefix("Methods (")
        .and_then(|r| r.strip_suffix(')'))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("not a count: {label:?}"))
}

#[test]
fn f1_opens_the_methods_document_and_a_search_counts_its_matches_per_document() {
    let mut h = coarse_harness(false);
    assert!(!search_field_shown(&h), "Help is open at start");
    assert!(h.query_by_label(WITH_SKYHOOK).is_none());
    let helps = h.query_all_by_label("Help").count();

    h.key_press(egui::Key::F1);
    h.run_steps(3);
    // A window titled Help (beside the menu of that name), on the methods reference.
    assert_eq!(
        h.query_all_by_label("Help").count(),
        helps + 1,
        "no Help window"
    );
    assert!(search_field_shown(&h), "no search field");
    assert!(h.query_by_label("Methods").is_some(), "no Methods entry");
    for heading in [WITH_SKYHOOK, WITHOUT_SKYHOOK] {
        assert!(
            h.query_by_label(heading).is_some(),
            "the methods reference lacks {heading:?}"
        );
    }

    // The query, one key per frame, into the field found by its hint (while typing, the
    // focused text field).
    h.get_by(|n| n.placeholder() == Some(SEARCH_HINT)).focus();
    h.step();
    for ch in "skyhook".chars() {
        focused_text_field(&h).type_text(&ch.to_string());
        h.step();
    }
    h.step();
    assert_eq!(focused_text_field(&h).value().as_deref(), Some("skyhook"));
    // Every document's entry carries its count of matching sections.
    let n = methods_count(&h);
    assert!(n > 0, "no section of the methods reference holds skyhook");
    assert!(
        h.query_by_label("Methods").is_none(),
        "Methods without a count"
    );
    assert!(
        h.query_by_label_contains("Project files (").is_some(),
        "no count beside the other documents"
    );
    assert!(
        h.query_by_label(&format!("{n} section(s) of Methods hold \"skyhook\""))
            .is_some(),
        "the document does not say how many of its sections match"
    );
    // Only the matching sections are shown.
    assert!(h.query_by_label(WITH_SKYHOOK).is_some());
    assert!(
        h.query_by_label(WITHOUT_SKYHOOK).is_none(),
        "a section without the query is shown"
    );

    // Clearing the query gives the whole document and the plain list back.
    h.get_by_label("Clear").click();
    h.run_steps(2);
    // The field is empty again, showing its hint.
    let field = h.get_by(|n| n.placeholder() == Some(SEARCH_HINT));
    assert_eq!(field.value().as_deref().unwrap_or_default(), "");
    assert!(
        h.query_by_label("Methods").is_some(),
        "no plain Methods entry"
    );
    assert!(h.query_by_label_contains("Methods (").is_none());
    assert!(h.query_by_label_contains("section(s) of").is_none());
    for heading in [WITH_SKYHOOK, WITHOUT_SKYHOOK] {
        assert!(
            h.query_by_label(heading).is_some(),
            "{heading:?} not shown again"
        );
    }
}
