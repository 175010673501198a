//! The harness shared by the window's tests: the projects they open (the engine's coarse
//! book study made shorter, and its ISO, bound, study and MR variants), a workbench in a
//! kittest harness, and the steps the tests repeat (run and wait, open a tab, select, type
//! key by key, scroll into view and click).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{self, Damper, Project, examples};
use suspension_print::figure::views::View;
use suspension_window::commands::Command;
use suspension_window::{Startup, WorkbenchApp};

pub const SIZE: [f32; 2] = [1400.0, 860.0];

/// The shared coarse book study ([`examples::coarse_book_study`]) with shorter sine tests
/// (from 0.5 Hz, 3 recorded periods, settling at least 2 periods and 0.5 s), a 5 s random
/// road (1 s skipped) and 8 trade-off points, to keep each run in the window short.
pub fn coarse_project() -> Project {
    let mut p = examples::coarse_book_study();
    let s = &mut p.settings;
    s.sine_sweep.f_min_hz = 0.5;
    s.sine_sweep.periods = 3;
    s.sine_sweep.settle_min_periods = 2;
    s.sine_sweep.settle_min_s = 0.5;
    s.noise.duration_s = 5.0;
    s.noise.skip_s = 1.0;
    s.tradeoff.points = 8;
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "coarse project invalid: {issues:?}");
    p
}

pub fn write_project(dir: &Path, name: &str, p: &Project) -> PathBuf {
    let path = dir.join(name);
    project::save_file(p, &path).expect("write test project");
    path
}

pub fn harness_with(startup: Startup) -> Harness<'static, WorkbenchApp> {
    // Runs start from the tests, except where a test turns auto-run on.
    let startup = Startup {
        auto_run: startup.auto_run.or(Some(false)),
        ..startup
    };
    let mut h = Harness::builder()
        .with_size(SIZE)
        .build_eframe(move |cc| WorkbenchApp::new(cc, startup));
    h.state_mut().prefs_mut().show_frame_time = false;
    h.step();
    h
}

/// Names of the variants whose jobs started since `from` ("passive sweep" for the sweep).
pub fn started_since(h: &Harness<'_, WorkbenchApp>, from: usize) -> Vec<(String, Analysis)> {
    h.state().jobs_started()[from..]
        .iter()
        .map(|(v, a)| (v.clone().unwrap_or_else(|| "passive sweep".into()), *a))
        .collect()
}

pub fn harness_on(path: &Path) -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        path: Some(path.to_path_buf()),
        fresh_prefs: true,
        ..Default::default()
    })
}

/// Step frames until `done` holds, at most `timeout` (never `Harness::run` while jobs run).
pub fn step_until(
    h: &mut Harness<'_, WorkbenchApp>,
    timeout: Duration,
    done: impl Fn(&WorkbenchApp) -> bool,
) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?}: {}",
            h.state().status()
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Step frames until a label containing `text` is shown, at most `timeout` (for what the
/// window computes off its UI thread, such as the LQ gain).
pub fn step_until_shown(h: &mut Harness<'_, WorkbenchApp>, text: &str, timeout: Duration) {
    let start = Instant::now();
    while h.query_by_label_contains(text).is_none() {
        assert!(
            start.elapsed() < timeout,
            "'{text}' not shown after {timeout:?}"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
}

pub fn run_all_and_wait(h: &mut Harness<'_, WorkbenchApp>) {
    h.get_by_label("Run all").click();
    h.step();
    h.step();
    step_until(h, Duration::from_secs(240), |a| !a.is_running());
    h.step();
}

pub fn open_tab(h: &mut Harness<'_, WorkbenchApp>, tab: View) {
    h.get_by_label(tab.label()).click();
    h.step();
    h.step();
    assert_eq!(h.state().tab(), tab);
}

fn semi_active_index(p: &Project, name: &str) -> usize {
    p.variants
        .iter()
        .position(|v| v.name == name)
        .expect("variant in the project")
}

/// The coarse book study in a fresh harness, auto-run as asked.
pub fn coarse_harness(auto_run: bool) -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        auto_run: Some(auto_run),
        ..Default::default()
    })
}

/// Select `s` in the project panel and draw its editor.
pub fn select(h: &mut Harness<'_, WorkbenchApp>, s: suspension_window::commands::Selection) {
    h.state_mut().push(Command::Select(s));
    h.step();
    h.step();
}

/// Select the variant called `name`; returns its index.
pub fn select_variant(h: &mut Harness<'_, WorkbenchApp>, name: &str) -> usize {
    let i = semi_active_index(h.state().project(), name);
    select(h, suspension_window::commands::Selection::Variant(i));
    i
}

pub fn c_max_of(p: &Project, i: usize) -> f64 {
    match p.variants[i].damper {
        Damper::SemiActive { c_max, .. } => c_max,
        Damper::Passive { .. } => panic!("semi-active variant expected"),
    }
}

/// Select the text of the field labelled `label` and type `text` one key per frame.
pub fn type_into(h: &mut Harness<'_, WorkbenchApp>, label: &str, text: &str) {
    h.get_by_label(label).focus();
    h.step();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.step();
    for ch in text.chars() {
        h.get_by_label(label).type_text(&ch.to_string());
        h.step();
    }
}

/// The coarse book study with one short ISO 8608 test (class C at 20 m/s, 5 s).
pub fn coarse_iso_project() -> Project {
    let mut p = coarse_project();
    p.settings.iso_tests.push(project::IsoTest {
        name: "class C, 20 m/s".into(),
        duration_s: 5.0,
        skip_s: 1.0,
        ..Default::default()
    });
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "coarse ISO project invalid: {issues:?}");
    p
}

/// Scroll the widget labelled `label` into view (the settings editor is longer than the
/// panel), then click it.
pub fn click_in_view(h: &mut Harness<'_, WorkbenchApp>, label: &str) {
    h.get_by_label(label).scroll_to_me();
    // The scroll is animated: let it settle before the click.
    for _ in 0..30 {
        h.step();
    }
    h.get_by_label(label).click();
    h.step();
    h.step();
}

pub fn iso_harness() -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        project: Some(coarse_iso_project()),
        fresh_prefs: true,
        ..Default::default()
    })
}

/// The coarse book study with the optimal bound (five weights) on its random road.
pub fn bound_project() -> Project {
    let mut p = coarse_project();
    p.settings.optimal_bound = Some(project::OptimalBound {
        frontier_points: 5,
        ..Default::default()
    });
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "bound project invalid: {issues:?}");
    p
}

/// The coarse book study with a one-parameter study of skyhook-LA's α and a map of α × c_max.
pub fn study_project() -> Project {
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let mut p = coarse_project();
    let axis = |parameter: &str, values: Vec<f64>| StudyAxis {
        parameter: parameter.into(),
        values: StudyValues::List(values),
    };
    p.studies = vec![
        Study {
            name: "alpha".into(),
            variant: "skyhook-la".into(),
            axes: vec![axis("damper.law.alpha", vec![0.0, 0.5, 1.0])],
            time_indexes: false,
            comfort_weight: 0.5,
        },
        Study {
            name: "alpha x c_max".into(),
            variant: "skyhook-la".into(),
            axes: vec![
                axis("damper.law.alpha", vec![0.0, 0.5, 1.0]),
                axis("damper.c_max", vec![3000.0, 6000.0]),
            ],
            time_indexes: false,
            comfort_weight: 0.5,
        },
    ];
    assert!(
        suspension_engine::validation::validate(&p).is_empty(),
        "{:?}",
        suspension_engine::validation::validate(&p)
    );
    p
}

/// The MR example (the car: passive, ideal skyhook, skyhook and groundhook on the Bouc-Wen
/// and tanh dampers) with the coarse grids and durations.
pub fn coarse_mr_project() -> Project {
    let mut p =
        project::load_str(project::examples::MR_DAMPER, "mr-damper.ron").expect("mr-damper.ron");
    let c = coarse_project().settings;
    p.settings.sine_sweep = c.sine_sweep.clone();
    p.settings.noise = c.noise.clone();
    p.settings.bump = c.bump.clone();
    p.settings.tradeoff = c.tradeoff.clone();
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "coarse MR project invalid: {issues:?}");
    p
}

/// Wait until the loops tab shows `n` curves, none of them stale.
pub fn wait_for_loops(h: &mut Harness<'_, WorkbenchApp>, n: usize) {
    step_until(h, Duration::from_secs(60), |a| {
        a.tab_output().items.len() == n && a.tab_output().stale.is_empty()
    });
}
