//! MR dampers: the editor switches a variant to the Bouc-Wen or tanh model and back, and
//! the damper loops tab shows the selected variant's loops.

use std::time::Duration;

use egui_kittest::kittest::Queryable;
use suspension_engine::project::{self, Project};
use suspension_print::figure::views::View;
use suspension_window::Startup;

use crate::harness::{
    click_in_view, coarse_harness, coarse_mr_project, harness_with, open_tab, run_all_and_wait,
    select_variant, step_until, type_into, wait_for_loops,
};

fn mr_of(p: &Project, i: usize) -> Option<project::MrDamper> {
    p.variants[i].damper.mr().cloned()
}

#[test]
fn the_mr_editor_switches_a_variant_to_an_mr_damper_and_restores_the_published_values() {
    use suspension_engine::project::{BoucWenParams, MrDamper, MrModel, TanhParams};
    let mut h = coarse_harness(false);
    let i = select_variant(&mut h, "skyhook");
    assert!(h.query_by_label("Actuator lag").is_some());
    click_in_view(&mut h, "Damper model");
    h.get_by_label("MR Bouc-Wen").click();
    h.step();
    h.step();
    assert_eq!(mr_of(h.state().project(), i), Some(MrDamper::bouc_wen()));
    for label in [
        "v_max",
        "c0a",
        "c0b",
        "k0",
        "c1a",
        "c1b",
        "k1",
        "αa",
        "αb",
        "γ",
        "β",
        "A",
        "n",
        "η",
        "Published values",
    ] {
        assert!(
            h.query_by_label(label).is_some(),
            "no '{label}' in the MR editor"
        );
    }
    // The MR model has its own voltage lag: no actuator lag field.
    assert!(h.query_by_label("Actuator lag").is_none());
    // A parameter typed in its field is applied on Enter.
    type_into(&mut h, "c0a", "3000");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    let edited = MrDamper {
        model: MrModel::BoucWen(BoucWenParams {
            c0a: 3000.0,
            ..BoucWenParams::default()
        }),
        v_max: 2.25,
    };
    assert_eq!(mr_of(h.state().project(), i), Some(edited));
    // A value outside the field's range is refused there with the validation's message.
    type_into(&mut h, "n", "7");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert!(h.query_all_by_label_contains("not applied").count() > 0);
    let Some(MrModel::BoucWen(b)) = mr_of(h.state().project(), i).map(|m| m.model) else {
        panic!("Bouc-Wen expected");
    };
    assert_eq!(b.n, 2.0);
    // The published values come back in one click.
    std::thread::sleep(Duration::from_millis(1600));
    click_in_view(&mut h, "Published values");
    assert_eq!(mr_of(h.state().project(), i), Some(MrDamper::bouc_wen()));
    // The tanh model and its fields, then the ideal damper again.
    click_in_view(&mut h, "Damper model");
    h.get_by_label("MR tanh").click();
    h.step();
    h.step();
    assert_eq!(
        mr_of(h.state().project(), i).map(|m| m.model),
        Some(MrModel::Tanh(TanhParams::default()))
    );
    for label in ["c_va", "c_vb", "F_ya", "F_yb", "δ", "η"] {
        assert!(
            h.query_by_label(label).is_some(),
            "no '{label}' in the tanh editor"
        );
    }
    click_in_view(&mut h, "Damper model");
    h.get_by_label("Ideal").click();
    h.step();
    h.step();
    assert_eq!(mr_of(h.state().project(), i), None);
    assert!(suspension_engine::validation::validate(h.state().project()).is_empty());
}

#[test]
fn the_damper_loops_tab_shows_the_selected_variant_s_loops_with_their_figures() {
    let mut h = harness_with(Startup {
        project: Some(coarse_mr_project()),
        fresh_prefs: true,
        auto_run: Some(true),
        ..Default::default()
    });
    select_variant(&mut h, "skyhook-mr-bw");
    open_tab(&mut h, View::Loops);
    run_all_and_wait(&mut h);
    wait_for_loops(&mut h, 4);
    // The Bouc-Wen loop test at 2.5 Hz, 1.5 cm (methods.md §12): peak |F| and ∮F dx per voltage.
    for text in [
        "0 V — peak 550.6 N, ∮F dx 26.77 J",
        "0.75 V — peak 912.3 N, ∮F dx 47.82 J",
        "1.5 V — peak 1269 N, ∮F dx 68.49 J",
        "2.25 V — peak 1620 N, ∮F dx 88.74 J",
    ] {
        assert!(h.query_by_label(text).is_some(), "no legend entry '{text}'");
    }
    let out = h.state().tab_output().clone();
    assert!(out.rect.is_some());
    // Another amplitude, typed into the tab's field key by key: the project's loop test
    // changes (one undo step) and the pipeline recomputes the loops for it.
    type_into(&mut h, "Amplitude X", "1");
    h.key_press(egui::Key::Enter);
    h.step();
    assert_eq!(h.state().project().settings.loops.amplitude_m, 0.01);
    wait_for_loops(&mut h, 4);
    let items = h.state().tab_output().items.clone();
    assert!(items[0].starts_with("0 V — peak "), "{items:?}");
    assert!(
        h.query_by_label("0 V — peak 550.6 N, ∮F dx 26.77 J")
            .is_none()
    );
    // The ideal skyhook: its c_min and c_max lines, at once.
    select_variant(&mut h, "skyhook");
    h.step();
    let items = h.state().tab_output().items.clone();
    assert_eq!(items.len(), 2, "{items:?}");
    assert!(
        items[0].starts_with("c_min = 2400 N·s/m — peak"),
        "{items:?}"
    );
    // The tab's CSV is the run's loops.csv: every variant's loops (passive one curve, ideal
    // two, MR four), every sample of each curve, once the run is over.
    step_until(&mut h, Duration::from_secs(60), |a| !a.is_running());
    let opts = h.state_mut().view_options_mut().clone();
    let p = h.state().project().clone();
    let csv = suspension_window::views::tab_csv_for(View::Loops, &p, h.state().results(), &opts)
        .expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 15 * suspension_engine::mr::LOOP_POINTS);
    assert!(lines[0].starts_with("variant,curve,voltage_v,f_hz,amplitude_m,peak_force_n"));
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("skyhook-mr-tanh,0 V,0,2.5,0.01,")),
        "no 0 V row of skyhook-mr-tanh at 1 cm"
    );
}
