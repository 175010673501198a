//! The half car in the window: a quarter car made into a half car from its editor (one
//! undoable edit), the half car's rows and the rear damper's, the driving speed typed key by
//! key moving the wheelbase notches of Algorithm 1.

use egui_kittest::kittest::Queryable;
use suspension_engine::project::VehicleKind;
use suspension_window::commands::{Command, Selection};

use crate::harness::{coarse_harness, open_tab, run_all_and_wait, select, type_into};
use suspension_print::figure::views::View;

#[test]
fn a_quarter_car_becomes_a_half_car_in_its_editor_and_runs() {
    let mut h = coarse_harness(false);
    select(&mut h, Selection::Vehicle(0));
    h.get_by_label("Half").click();
    h.step();
    h.step();
    let v = h.state().project().vehicles[0].clone();
    let half = v.half().expect("a half car");
    // Made from the quarter car: its axle at the rear too, the corners uncoupled.
    assert_eq!(half.rear, v.front_axle());
    assert!((half.pitch_inertia_kg_m2 - v.m_body_kg * half.a_m * half.b_m).abs() < 1e-9);
    assert!(h.query_by_label("Pitch inertia I").is_some());
    assert!(h.query_by_label("Rear unsprung mass").is_some());
    let issues = suspension_engine::validate(h.state().project());
    assert!(issues.is_empty(), "{issues:?}");
    // One undo step back to the quarter car.
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().vehicles[0].kind, VehicleKind::Quarter);
    h.state_mut().push(Command::Redo);
    h.step();
    assert!(h.state().project().vehicles[0].half().is_some());

    // A variant on it edits a front and a rear damper.
    select(&mut h, Selection::Variant(0));
    assert!(h.query_by_label("Front damper").is_some());
    h.get_by_label("its own (off: as the front)").click();
    h.step();
    h.step();
    assert!(h.state().project().variants[0].rear_damper.is_some());

    // The run takes the half car; typing another speed changes its Algorithm 1.
    run_all_and_wait(&mut h);
    let before = h.state().results().variants[0].alg1.clone().expect("alg1");
    select(&mut h, Selection::Settings);
    type_into(&mut h, "Driving speed", "35");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(h.state().project().settings.speed_m_s, 35.0);
    run_all_and_wait(&mut h);
    let after = h.state().results().variants[0].alg1.clone().expect("alg1");
    assert_eq!(before.len(), after.len());
    let moved = before
        .iter()
        .zip(&after)
        .any(|(a, b)| (a.variance_gain[1] / b.variance_gain[1] - 1.0).abs() > 1e-3);
    assert!(moved, "the speed did not change the half car's response");

    // The plots show the rear corner without an edit or a run: both corners are in the
    // results.
    open_tab(&mut h, View::ComfortFr);
    let (project, jobs) = (h.state().project().clone(), h.state().jobs_started().len());
    h.get_by_label("rear corner").click();
    h.step();
    h.step();
    assert_eq!(
        h.state_mut().view_options_mut().corner,
        Some(suspension_engine::project::Corner::Rear)
    );
    assert_eq!(h.state().project(), &project, "a view choice, not an edit");
    assert_eq!(h.state().jobs_started().len(), jobs, "nothing re-ran");
    assert!(h.query_by_label("Body over the rear axle").is_some());
    assert!(h.query_by_label("Pitch acceleration").is_some());
}
