//! The workbench driven through egui_kittest: the same `WorkbenchApp` the binary runs,
//! without a display. Runs use a coarse copy of the book study so that they take seconds.
//!
//! Image snapshots need a wgpu adapter (on Debian the software Vulkan driver from
//! `mesa-vulkan-drivers`); without one they print why and pass.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{self, Damper, Project};
use suspension_window::commands::{Command, Edit, Tab};
use suspension_window::{Startup, WorkbenchApp};

const SIZE: [f32; 2] = [1400.0, 860.0];

/// The book study with grids and durations cut down to keep each run short.
fn coarse_project() -> Project {
    let mut p = project::examples::default_project();
    let s = &mut p.settings;
    s.sine_sweep.points = 12;
    s.sine_sweep.f_min_hz = 0.5;
    s.sine_sweep.f_max_hz = 30.0;
    s.sine_sweep.periods = 3;
    s.sine_sweep.settle_min_periods = 2;
    s.sine_sweep.settle_min_s = 0.5;
    s.noise.duration_s = 5.0;
    s.noise.skip_s = 1.0;
    s.noise.welch_resolution_hz = 0.5;
    s.bump.duration_s = 1.0;
    s.tradeoff.points = 8;
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "coarse project invalid: {issues:?}");
    p
}

fn write_project(dir: &Path, name: &str, p: &Project) -> PathBuf {
    let path = dir.join(name);
    project::save_file(p, &path).expect("write test project");
    path
}

fn harness_with(startup: Startup) -> Harness<'static, WorkbenchApp> {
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
fn started_since(h: &Harness<'_, WorkbenchApp>, from: usize) -> Vec<(String, Analysis)> {
    h.state().jobs_started()[from..]
        .iter()
        .map(|(v, a)| (v.clone().unwrap_or_else(|| "passive sweep".into()), *a))
        .collect()
}

fn harness_on(path: &Path) -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        path: Some(path.to_path_buf()),
        fresh_prefs: true,
        ..Default::default()
    })
}

/// Step frames until `done` holds, at most `timeout` (never `Harness::run` while jobs run).
fn step_until(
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

fn run_all_and_wait(h: &mut Harness<'_, WorkbenchApp>) {
    h.get_by_label("Run all").click();
    h.step();
    h.step();
    step_until(h, Duration::from_secs(240), |a| !a.is_running());
    h.step();
}

fn open_tab(h: &mut Harness<'_, WorkbenchApp>, tab: Tab) {
    h.get_by_label(tab.label()).click();
    h.step();
    h.step();
    assert_eq!(h.state().tab(), tab);
}

#[test]
fn opens_runs_and_every_tab_shows_its_plot() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book-motorcycle.ron", &coarse_project());
    let mut h = harness_on(&path);
    assert_eq!(h.state().path(), Some(path.as_path()));
    assert!(h.state().error_message().is_none());
    assert!(
        h.state().title().starts_with("book-motorcycle.ron - "),
        "{}",
        h.state().title()
    );
    run_all_and_wait(&mut h);
    assert!(
        h.state().status().starts_with("Run finished"),
        "{}",
        h.state().status()
    );

    let names: Vec<String> = h
        .state()
        .project()
        .variants
        .iter()
        .map(|v| v.name.clone())
        .collect();
    // The Studies tab has its own test (this project has no study).
    for tab in Tab::ALL.into_iter().filter(|t| *t != Tab::Studies) {
        open_tab(&mut h, tab);
        let out = h.state().tab_output().clone();
        assert!(!out.items.is_empty(), "{tab:?} drew nothing");
        assert!(out.stale.is_empty(), "{tab:?}: stale {:?}", out.stale);
        match tab {
            Tab::Checks | Tab::Modes => {}
            // The loops of the selected variant's damper (passive-cmin here): its
            // curves, not the variants.
            Tab::Loops => {
                assert!(out.rect.is_some(), "{tab:?} has no plot rect");
                assert_eq!(
                    out.items,
                    ["c = 900 N·s/m — peak 212.1 N, ∮F dx 9.993 J"],
                    "{tab:?}"
                );
            }
            Tab::Tradeoff => {
                assert!(out.items.iter().any(|i| i == "passive sweep"));
                for n in &names {
                    assert!(out.items.contains(n), "{tab:?} lacks {n}");
                }
            }
            _ => {
                assert!(out.rect.is_some(), "{tab:?} has no plot rect");
                for n in &names {
                    assert!(
                        out.items.iter().any(|i| i.starts_with(n.as_str())),
                        "{tab:?} lacks {n}"
                    );
                }
            }
        }
    }
    // The indexes of the reference are exactly 1.
    let r = h.state().results().reference.expect("reference");
    let ix = h.state().results().variants[r].indexes;
    for v in [
        ix.jt_comfort,
        ix.jt_roadholding,
        ix.j_comfort,
        ix.j_roadholding,
    ] {
        assert!((v.expect("index computed") - 1.0).abs() < 1e-12);
    }
}

#[test]
fn editing_one_variant_reruns_only_that_variant() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let before = h.state().jobs_started().len();
    let i = h
        .state()
        .project()
        .variants
        .iter()
        .position(|v| v.name == "skyhook")
        .expect("skyhook variant");
    let Damper::SemiActive {
        c_min,
        c_max,
        actuator_hz,
        controller_rate_hz,
        law,
        ..
    } = h.state().project().variants[i].damper.clone()
    else {
        panic!("skyhook is semi-active")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        i,
        Damper::SemiActive {
            mr: None,
            c_min: c_min * 1.2,
            c_max,
            actuator_hz,
            controller_rate_hz,
            law,
        },
    )));
    h.step();
    assert!(h.state().is_dirty());
    assert!(h.state().title().contains('*'));
    // Until it re-runs, its plots show the old result marked stale.
    open_tab(&mut h, Tab::ComfortFr);
    assert_eq!(h.state().tab_output().stale, vec!["skyhook".to_string()]);
    open_tab(&mut h, Tab::Indexes);
    assert_eq!(h.state().tab_output().stale, vec!["skyhook".to_string()]);
    open_tab(&mut h, Tab::ComfortFr);
    let shown = &h.state().results().variants[i];
    assert!(
        shown.alg1.is_some() && shown.alg1_stale,
        "old result shown, stale"
    );

    run_all_and_wait(&mut h);
    let log = started_since(&h, before);
    assert!(!log.is_empty());
    // Only the edited variant's jobs: not the others', not the passive sweep.
    assert!(
        log.iter().all(|(name, _)| name == "skyhook"),
        "re-ran {log:?}"
    );
    open_tab(&mut h, Tab::ComfortFr);
    assert!(h.state().tab_output().stale.is_empty());

    // Undo brings the old inputs back, whose results are still cached: nothing to run.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    h.step();
    assert!(!h.state().is_dirty(), "undo restores the saved project");
    let n = h.state().jobs_started().len();
    run_all_and_wait(&mut h);
    assert_eq!(h.state().jobs_started().len(), n);
    assert_eq!(h.state().status(), "Every result is up to date.");
}

#[test]
fn run_selected_runs_that_variant_and_the_reference() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    let p = h.state().project().clone();
    let i = p
        .variants
        .iter()
        .position(|v| v.name == "skyhook")
        .expect("skyhook");
    h.get_by_label("skyhook").click();
    h.step();
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::F5);
    h.step();
    h.step();
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    let names: std::collections::BTreeSet<String> =
        started_since(&h, 0).into_iter().map(|(n, _)| n).collect();
    let expected: std::collections::BTreeSet<String> =
        ["skyhook".to_string(), p.settings.reference.clone()].into();
    assert_eq!(names, expected);
    let r = &h.state().results().variants[i];
    let ix = r.indexes;
    assert!(
        [
            ix.jt_comfort,
            ix.jt_roadholding,
            ix.j_comfort,
            ix.j_roadholding
        ]
        .iter()
        .all(|v| v.is_some()),
        "{ix:?}"
    );
    assert!(!r.indexes_stale);
}

#[test]
fn auto_run_re_runs_what_an_edit_changed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    h.state_mut().set_auto_run(true);
    let before = h.state().jobs_started().len();
    let Damper::Passive { c } = h.state().project().variants[0].damper else {
        panic!("first variant is passive")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        0,
        Damper::Passive { c: c * 1.1 },
    )));
    // A committed edit starts the run in the same frame.
    h.step();
    assert!(h.state().is_running(), "{}", h.state().status());
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    let name = h.state().project().variants[0].name.clone();
    let log = started_since(&h, before);
    // Variant 0 is the reference and passive: its own jobs, and the sweep's only if a
    // passive input of the swept vehicle changed (it did not: the sweep is by damping).
    assert!(
        !log.is_empty() && log.iter().all(|(n, _)| n == &name),
        "{log:?}"
    );
}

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
fn cancel_stops_the_workers_quickly() {
    // The full-size study: far more work than the test waits for.
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        ..Default::default()
    });
    h.key_press(egui::Key::F5);
    h.step();
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() > 0);
    assert!(h.state().is_running());
    h.key_press(egui::Key::Escape);
    h.step();
    let t0 = Instant::now();
    assert!(!h.state().is_running());
    assert!(
        h.state().status().contains("cancelled"),
        "{}",
        h.state().status()
    );
    while h.state().active_workers() > 0 {
        assert!(
            t0.elapsed() < Duration::from_millis(500),
            "workers still busy after cancel"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    println!("workers stopped {:?} after cancel", t0.elapsed());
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

/// Fields of one CSV line (commas inside double quotes do not split).
fn csv_fields(line: &str) -> usize {
    let mut quoted = false;
    1 + line
        .chars()
        .filter(|c| {
            if *c == '"' {
                quoted = !quoted;
            }
            *c == ',' && !quoted
        })
        .count()
}

/// "Export plot data as CSV..." through the window: the tab's table goes to the suggested
/// file, and beside it its sidecar `<name>.csv.json` names the program's version, the project
/// and its file, the table, the settings and every column of the CSV; every number reads
/// back to the text written.
#[test]
fn the_window_exports_a_csv_file_with_its_sidecar() {
    use suspension_engine::output;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_with(Startup {
        path: Some(path.clone()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    open_tab(&mut h, Tab::Indexes);
    h.state_mut().push(Command::ExportCsv);
    h.run_steps(3);
    assert!(h.query_by_label("File name (or a full path):").is_some());
    h.get_by_label("OK").click();
    step_until(&mut h, Duration::from_secs(60), |a| {
        a.status().starts_with("Exported")
    });
    let csv_path = dir.path().join("p-indexes.csv");
    let csv = std::fs::read_to_string(&csv_path).expect("the CSV file");
    let p = h.state().project().clone();
    let want =
        suspension_window::views::tab_csv(Tab::Indexes, &p, h.state().results()).expect("csv");
    assert_eq!(csv, want);
    let sidecar = output::sidecar_path(&csv_path);
    assert_eq!(sidecar, dir.path().join("p-indexes.csv.json"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sidecar).expect("the sidecar"))
            .expect("the sidecar parses");
    assert_eq!(json["program"], "suspension-workbench");
    assert_eq!(json["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json["project_name"], p.name.as_str());
    assert_eq!(json["project_file"], path.display().to_string());
    assert_eq!(json["table"], "indexes.csv");
    assert_eq!(
        json["conventions"]["reference"],
        p.settings.reference.as_str()
    );
    assert_eq!(json["settings"]["reference"], p.settings.reference.as_str());
    let columns = json["columns"].as_array().expect("columns");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    assert_eq!(columns.len(), header.len());
    for (c, h) in columns.iter().zip(&header) {
        assert_eq!(c["name"], *h);
        assert!(c["unit"].as_str().is_some_and(|u| !u.is_empty()), "{h}");
        assert!(
            c["description"].as_str().is_some_and(|d| !d.is_empty()),
            "{h}"
        );
    }
    for line in csv.lines().skip(1) {
        for (field, c) in line.split(',').zip(columns) {
            if c["unit"] == "text" || field.is_empty() {
                continue;
            }
            let x: f64 = field.parse().unwrap_or_else(|e| panic!("{field}: {e}"));
            assert_eq!(output::format_num(x).as_deref(), Some(field));
        }
    }
    // Every tab's export has a sidecar describing exactly its CSV's columns.
    let opts = h.state_mut().view_options_mut().clone();
    for tab in Tab::ALL {
        let (csv, json) =
            suspension_window::views::tab_export(tab, &p, h.state().results(), &opts, None)
                .unwrap_or_else(|e| panic!("{tab:?}: {e}"));
        let json: serde_json::Value = serde_json::from_str(&json).expect("parses");
        let names: Vec<&str> = json["columns"]
            .as_array()
            .expect("columns")
            .iter()
            .map(|c| c["name"].as_str().expect("name"))
            .collect();
        let header = csv::ReaderBuilder::new()
            .from_reader(csv.as_bytes())
            .headers()
            .expect("header")
            .clone();
        assert_eq!(header.iter().collect::<Vec<_>>(), names, "{tab:?}");
        assert!(json["project_file"].is_null());
    }
}

#[test]
fn every_tab_exports_its_data_as_csv() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    let n = p.variants.len();
    // The studies' CSV has a row per study point (this project has none; its own test).
    for tab in Tab::ALL.into_iter().filter(|t| *t != Tab::Studies) {
        let csv = suspension_window::views::tab_csv(tab, &p, h.state().results()).expect("csv");
        let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        let rows = if tab == Tab::Tradeoff {
            p.settings.tradeoff.points
        } else {
            n
        };
        assert!(lines.len() > rows, "{tab:?}: {} lines", lines.len());
        let cols = csv_fields(lines[0]);
        for l in &lines[1..] {
            assert_eq!(csv_fields(l), cols, "{tab:?}: {l}");
        }
        if tab == Tab::Loops {
            // One variant's damper: the first semi-active one when none is chosen.
            assert!(
                lines[1].starts_with("skyhook,c_min = 900 N·s/m,,"),
                "{}",
                lines[1]
            );
        } else if tab != Tab::Tradeoff {
            for v in &p.variants {
                assert!(csv.contains(&v.name), "{tab:?} lacks {}", v.name);
            }
        }
    }
}

// ------------------------------------------------------------------------------------------
// Image snapshots (wgpu on the software Vulkan driver)

fn wgpu_renderer() -> Option<egui_kittest::wgpu::WgpuTestRenderer> {
    let r = std::panic::catch_unwind(egui_kittest::wgpu::WgpuTestRenderer::new);
    if r.is_err() {
        println!(
            "SKIPPED image snapshots: no wgpu adapter (install mesa-vulkan-drivers for lavapipe)"
        );
    }
    r.ok()
}

/// A harness with an image renderer of `size`, on the coarse book study run in full (with
/// the folder holding its file), or `None` where no wgpu adapter exists.
fn snapshot_harness(size: [f32; 2]) -> Option<(Harness<'static, WorkbenchApp>, tempfile::TempDir)> {
    snapshot_harness_on(size, &coarse_project())
}

/// [`snapshot_harness`] on the project `p`.
fn snapshot_harness_on(
    size: [f32; 2],
    p: &Project,
) -> Option<(Harness<'static, WorkbenchApp>, tempfile::TempDir)> {
    let renderer = wgpu_renderer()?;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book-motorcycle.ron", p);
    let startup = Startup {
        path: Some(path),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    };
    let mut h = Harness::builder()
        .with_size(size)
        .renderer(renderer)
        .build_eframe(move |cc| WorkbenchApp::new(cc, startup));
    h.state_mut().prefs_mut().show_frame_time = false;
    h.step();
    run_all_and_wait(&mut h);
    Some((h, dir))
}

#[test]
fn snapshots_of_comfort_indexes_and_tradeoff() {
    let Some((mut h, _dir)) = snapshot_harness(SIZE) else {
        return;
    };
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    for (tab, name) in [
        (Tab::ComfortFr, "comfort_fr"),
        (Tab::Indexes, "indexes"),
        (Tab::Tradeoff, "tradeoff"),
    ] {
        open_tab(&mut h, tab);
        h.state_mut().set_status("Run finished.");
        h.remove_cursor();
        h.step();
        h.step();
        h.snapshot_options(name, &opts);
    }
}

// ------------------------------------------------------------------------------------------
// Frame time

/// `cargo test --release --test gui -- --ignored --nocapture frame_time`
#[test]
#[ignore = "measurement, prints frame build times"]
fn frame_time_per_tab_with_ten_variants() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut p = coarse_project();
    p.settings.sine_sweep.points = 100;
    p.settings.noise.duration_s = 60.0;
    p.settings.noise.skip_s = 10.0;
    p.settings.noise.welch_resolution_hz = 0.1;
    p.settings.bump.duration_s = 2.0;
    p.settings.tradeoff.points = 50;
    assert_eq!(p.variants.len(), 10);
    let path = write_project(dir.path(), "ten.ron", &p);
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    h.state_mut().view_options_mut().alg2 = true;
    println!(
        "tab                 app ui (ms): mean   max   | harness step (ms): mean | tessellate (ms)"
    );
    for tab in Tab::ALL {
        open_tab(&mut h, tab);
        let (mut sum, mut max, mut step_sum, mut tess_sum) = (0.0f32, 0.0f32, 0.0f64, 0.0f64);
        let n = 60;
        for _ in 0..n {
            // Move the pointer over the plot so hover read-outs are part of the frame.
            h.hover_at(egui::pos2(900.0, 300.0));
            let t = Instant::now();
            h.step();
            step_sum += t.elapsed().as_secs_f64() * 1e3;
            let shapes = h.output().shapes.clone();
            let t = Instant::now();
            let _ = h.ctx.tessellate(shapes, h.ctx.pixels_per_point());
            tess_sum += t.elapsed().as_secs_f64() * 1e3;
            let f = h.state().frame_ms;
            sum += f;
            max = max.max(f);
        }
        println!(
            "{:<20}{:>18.2} {:>6.2} | {:>10.2} | {:>8.2}",
            tab.label(),
            sum / n as f32,
            max,
            step_sum / n as f64,
            tess_sum / n as f64
        );
    }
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
fn a_new_run_keeps_the_work_it_still_wants() {
    // Long random-road tests, so that they are still running when the second run starts.
    let mut p = coarse_project();
    p.settings.noise.duration_s = 400.0;
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().push(Command::RunAll);
    h.step();
    h.step();
    let project = h.state().project().clone();
    let noise_key = |p: &Project, i: usize| {
        suspension_engine::pipeline::variant_key(
            p,
            i,
            suspension_engine::pipeline::ResultKind::Noise,
        )
        .expect("key")
    };
    let kept = noise_key(&project, 0);
    assert!(
        h.state().in_flight(kept),
        "variant 0's random-road test is not running"
    );
    // Edit variant 1 only and run again: variant 0's test goes on, variant 1's old one stops.
    let edited = noise_key(&project, 1);
    let mut damper = project.variants[1].damper.clone();
    if let project::Damper::Passive { c } = &mut damper {
        *c += 100.0;
    }
    h.state_mut()
        .push(Command::Edit(Edit::SetDamper(1, damper)));
    h.step();
    h.state_mut().push(Command::RunAll);
    h.step();
    assert!(
        h.state().in_flight(kept),
        "the unchanged variant's work was cancelled"
    );
    assert!(
        !h.state().in_flight(edited),
        "the edited variant's old work still runs"
    );
    let now = noise_key(h.state().project(), 1);
    assert!(
        h.state().in_flight(now),
        "the edited variant's new work did not start"
    );
    h.state_mut().push(Command::Cancel);
    h.step();
    assert!(!h.state().in_flight(kept));
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() == 0);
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

// ------------------------------------------------------------------------------------------
// Edits that mean what the user typed; input visible in the next frame; small windows

fn semi_active_index(p: &Project, name: &str) -> usize {
    p.variants
        .iter()
        .position(|v| v.name == name)
        .expect("variant in the project")
}

/// The coarse book study in a fresh harness, auto-run as asked.
fn coarse_harness(auto_run: bool) -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        auto_run: Some(auto_run),
        ..Default::default()
    })
}

/// Select `s` in the project panel and draw its editor.
fn select(h: &mut Harness<'_, WorkbenchApp>, s: suspension_window::commands::Selection) {
    h.state_mut().push(Command::Select(s));
    h.step();
    h.step();
}

/// Select the variant called `name`; returns its index.
fn select_variant(h: &mut Harness<'_, WorkbenchApp>, name: &str) -> usize {
    let i = semi_active_index(h.state().project(), name);
    select(h, suspension_window::commands::Selection::Variant(i));
    i
}

fn c_max_of(p: &Project, i: usize) -> f64 {
    match p.variants[i].damper {
        Damper::SemiActive { c_max, .. } => c_max,
        Damper::Passive { .. } => panic!("semi-active variant expected"),
    }
}

/// Select the text of the field labelled `label` and type `text` one key per frame.
fn type_into(h: &mut Harness<'_, WorkbenchApp>, label: &str, text: &str) {
    h.get_by_label(label).focus();
    h.step();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.step();
    for ch in text.chars() {
        h.get_by_label(label).type_text(&ch.to_string());
        h.step();
    }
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
    assert!(
        h.query_all_by_label_contains("must not exceed c_max")
            .count()
            > 0,
        "the c_min <= c_max rule is not shown"
    );
}

#[test]
fn a_click_takes_effect_in_the_frame_it_happens() {
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    // A tab click draws the new tab in the same frame.
    h.get_by_label(Tab::Indexes.label()).click();
    h.step();
    assert_eq!(h.state().tab(), Tab::Indexes);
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

#[test]
fn cli_and_window_write_the_same_tables() {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = coarse_project();
    let path = write_project(dir.path(), "p.ron", &p);
    let out = dir.path().join("out");
    let args = [
        "run",
        path.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
        "--only",
        "alg1,noise,bump,tradeoff",
    ];
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspension-workbench"))
        .args(args)
        .status()
        .expect("run the program");
    assert!(status.success(), "{status}");
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let r = h.state().results();
    for (tab, file) in [
        (Tab::Indexes, "indexes.csv"),
        (Tab::ComfortFr, "fr_alg1.csv"),
        (Tab::Tradeoff, "tradeoff.csv"),
        (Tab::Checks, "summary.csv"),
    ] {
        let cli = std::fs::read_to_string(out.join(file)).expect("CLI file");
        let gui = suspension_window::views::tab_csv(tab, &p, r).expect("csv");
        assert_eq!(gui, cli, "{file}: the window and the command line disagree");
    }
}

fn small_snapshot(name: &str, tab: Tab) {
    let Some((mut h, _dir)) = snapshot_harness([1024.0, 700.0]) else {
        return;
    };
    open_tab(&mut h, tab);
    h.state_mut().set_status("Run finished.");
    h.remove_cursor();
    h.step();
    h.step();
    // Every control of the tab row is inside the window.
    for label in ["PNG", "CSV", "Checks"] {
        let r = h.get_by_label(label).rect();
        assert!(
            r.max.x <= 1024.0 && r.max.y <= 700.0,
            "{label} outside: {r:?}"
        );
    }
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    h.snapshot_options(name, &opts);
}

#[test]
fn snapshot_of_the_checks_tab_at_1024_by_700() {
    small_snapshot("checks_1024x700", Tab::Checks);
}

#[test]
fn snapshot_of_the_indexes_tab_at_1024_by_700() {
    small_snapshot("indexes_1024x700", Tab::Indexes);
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

#[test]
fn the_default_project_is_titled_by_its_name_and_ctrl_e_on_checks_says_there_is_no_plot() {
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.step();
    let name = h.state().project().name.clone();
    assert!(
        h.state().title().starts_with(&format!("{name} - ")),
        "{}",
        h.state().title()
    );
    open_tab(&mut h, Tab::Checks);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::E);
    h.step();
    h.step();
    let msg = h.state().error_message().unwrap_or_default().to_string();
    assert!(msg.contains("no plot to export"), "{msg}");
    assert!(
        h.query_by_label("Export plot as PNG").is_none(),
        "a path was asked for anyway"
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

#[test]
fn undoing_an_edit_stops_the_run_it_started() {
    let mut p = coarse_project();
    p.settings.noise.duration_s = 2000.0;
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    h.state_mut().set_auto_run(true);
    let Damper::Passive { c } = h.state().project().variants[0].damper else {
        panic!("first variant is passive")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        0,
        Damper::Passive { c: c * 1.1 },
    )));
    h.step();
    let key = |p: &Project| {
        suspension_engine::pipeline::variant_key(
            p,
            0,
            suspension_engine::pipeline::ResultKind::Noise,
        )
        .expect("key")
    };
    let edited = key(h.state().project());
    assert!(
        h.state().in_flight(edited),
        "the edit did not start its run"
    );
    // Undo: every result of the old inputs is cached, so nothing is left to run.
    h.state_mut().push(Command::Undo);
    h.step();
    assert!(!h.state().in_flight(edited), "the undone value still runs");
    assert!(!h.state().is_running());
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() == 0);
}

// ------------------------------------------------------------------------------------------
// Ride analyses: ISO 8608 roads, ISO 2631-1 comfort, spectra, modes, analytic response

/// The coarse book study with one short ISO 8608 test (class C at 20 m/s, 5 s).
fn coarse_iso_project() -> Project {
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
fn click_in_view(h: &mut Harness<'_, WorkbenchApp>, label: &str) {
    h.get_by_label(label).scroll_to_me();
    // The scroll is animated: let it settle before the click.
    for _ in 0..30 {
        h.step();
    }
    h.get_by_label(label).click();
    h.step();
    h.step();
}

fn iso_harness() -> Harness<'static, WorkbenchApp> {
    harness_with(Startup {
        project: Some(coarse_iso_project()),
        fresh_prefs: true,
        ..Default::default()
    })
}

#[test]
fn an_iso_test_added_in_the_editor_is_validated_and_runs_for_every_variant() {
    use suspension_engine::project::RoadClass;
    use suspension_window::commands::Selection;
    let mut h = coarse_harness(false);
    select(&mut h, Selection::Settings);
    assert!(h.state().project().settings.iso_tests.is_empty());
    click_in_view(&mut h, "Add ISO 8608 test");
    let tests = &h.state().project().settings.iso_tests;
    assert_eq!(tests.len(), 1, "no test added");
    assert_eq!(tests[0], project::IsoTest::default());
    // A second one gets a name of its own; removing it leaves the first.
    click_in_view(&mut h, "Add ISO 8608 test");
    let names: Vec<String> = h
        .state()
        .project()
        .settings
        .iso_tests
        .iter()
        .map(|t| t.name.clone())
        .collect();
    assert_eq!(names.len(), 2);
    assert_ne!(names[0], names[1], "two tests with one name");
    let remove = h
        .query_all_by_label("Remove")
        .last()
        .expect("a Remove button per test");
    remove.scroll_to_me();
    for _ in 0..30 {
        h.step();
    }
    h.query_all_by_label("Remove")
        .last()
        .expect("a Remove button per test")
        .click();
    h.step();
    h.step();
    let left: Vec<String> = h
        .state()
        .project()
        .settings
        .iso_tests
        .iter()
        .map(|t| t.name.clone())
        .collect();
    assert_eq!(left, [names[0].clone()], "the last test is the one removed");

    // The class combo: the convention is in the entries, D is chosen.
    click_in_view(&mut h, "Road class");
    h.get_by_label("D: Gd(n0) = 1024·10⁻⁶ m³").click();
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.class,
        RoadClass::D
    );
    assert!(h.state().is_dirty());

    // An invalid speed is refused at its field with the validator's message.
    type_into(&mut h, "Speed v", "0");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.speed_m_s,
        20.0
    );
    let mut bad = h.state().project().clone();
    bad.settings.iso_tests[0].road.speed_m_s = 0.0;
    let issue = suspension_engine::validation::validate(&bad)
        .into_iter()
        .find(|x| x.path == "settings.iso_tests[0].road.speed_m_s")
        .expect("the validator refuses a speed of 0");
    assert!(
        h.query_all_by_label_contains(&issue.message).count() > 0,
        "message not shown: {}",
        issue.message
    );
    // A valid one is applied.
    type_into(&mut h, "Speed v", "15");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.speed_m_s,
        15.0
    );

    // Short enough to run in a test, then run: every variant runs the ISO test.
    let mut s = h.state().project().settings.clone();
    s.iso_tests[0].duration_s = 5.0;
    s.iso_tests[0].skip_s = 1.0;
    h.state_mut()
        .push(Command::Edit(Edit::SetSettings(Box::new(s))));
    h.step();
    assert!(h.state().issues().is_empty(), "{:?}", h.state().issues());
    run_all_and_wait(&mut h);
    let n = h.state().project().variants.len();
    let iso_jobs = h
        .state()
        .jobs_started()
        .iter()
        .filter(|(_, a)| *a == Analysis::Iso)
        .count();
    assert_eq!(iso_jobs, n, "one ISO job per variant");
    for (i, r) in h.state().results().variants.iter().enumerate() {
        assert!(
            matches!(r.iso.first(), Some(Some((_, false)))),
            "variant {i} has no fresh ISO result"
        );
    }
    // The random-road tab shows the test's figures when it is chosen.
    open_tab(&mut h, Tab::TimeNoise);
    let name = h.state().project().settings.iso_tests[0].name.clone();
    h.get_by_label(&name).click();
    h.step();
    h.step();
    assert_eq!(h.state_mut().prefs_mut().view.time_road, 1);
    assert!(
        h.query_by_label_contains("ISO 8608 class D at 15 m/s")
            .is_some(),
        "the road of the test is not named"
    );
    assert!(
        h.query_by_label_contains("Jc [-]").is_some(),
        "no Jc column"
    );
    let r = h.state().results().reference.expect("reference");
    let (jc, jrh) = h.state().results().variants[r].iso_indexes[0];
    assert!((jc.expect("Jc of the reference") - 1.0).abs() < 1e-12);
    assert!((jrh.expect("Jrh of the reference") - 1.0).abs() < 1e-12);
}

#[test]
fn the_time_tabs_show_iso_2631_comfort_figures_and_reactions() {
    let mut h = iso_harness();
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    for tab in [Tab::TimeBump, Tab::TimeNoise] {
        open_tab(&mut h, tab);
        for text in [
            "stands in for the seat",
            "Wk-weighted",
            "a_w [m/s²]",
            "MTVV [m/s²]",
            "VDV [m/s¹·⁷⁵]",
            "crest",
            "tire load RMS / static [%]",
        ] {
            assert!(
                h.query_by_label_contains(text).is_some(),
                "{tab:?} lacks {text:?}"
            );
        }
        // Every variant's a_w and its reactions (all that apply) are on screen.
        for (i, v) in p.variants.iter().enumerate() {
            let r = &h.state().results().variants[i];
            let t = match tab {
                Tab::TimeBump => r.bump.clone().expect("bump result"),
                _ => std::sync::Arc::new(r.noise.as_ref().expect("noise result").test.clone()),
            };
            let c = t.summary.comfort;
            let reactions = suspension_engine::analysis::weighting::reactions(c.a_w).join("; ");
            assert!(!reactions.is_empty());
            assert!(
                h.query_all_by_label(&reactions).count() > 0,
                "{tab:?}: {}'s reactions {reactions:?} not shown",
                v.name
            );
            assert!(
                h.query_all_by_label(&format!("{:.3}", c.a_w)).count() > 0,
                "{tab:?}: {}'s a_w not shown",
                v.name
            );
        }
    }
}

#[test]
fn the_spectra_tab_shows_each_variants_psd_with_its_band_rms_in_the_legend() {
    use suspension_window::views::spectra::rms_text;
    let mut h = iso_harness();
    run_all_and_wait(&mut h);
    open_tab(&mut h, Tab::Spectra);
    let p = h.state().project().clone();
    let check = |h: &Harness<'_, WorkbenchApp>, test: Option<usize>, sig: usize| {
        let out = h.state().tab_output().clone();
        assert!(out.rect.is_some(), "no plot rect");
        for (i, v) in p.variants.iter().enumerate() {
            let r = &h.state().results().variants[i];
            let o = match test {
                None => r.noise.clone().expect("noise"),
                Some(j) => r.iso[j].clone().expect("ISO result").0,
            };
            let entry = format!("{} — {}", v.name, rms_text(sig, o.psd.band_rms(sig)));
            assert!(
                out.items.contains(&entry),
                "items lack {entry}: {:?}",
                out.items
            );
            assert!(h.query_by_label(&entry).is_some(), "legend lacks {entry:?}");
        }
    };
    check(&h, None, 0);
    assert!(h.query_all_by_label_contains("m/s² RMS").count() > 0);
    // The ISO test, the tire deflection (in mm) and the road's PSD.
    h.get_by_label("class C, 20 m/s").click();
    h.step();
    h.get_by_label("zdeft").click();
    h.step();
    h.get_by_label("road PSD").click();
    h.step();
    h.step();
    check(&h, Some(0), 2);
    assert!(h.query_all_by_label_contains("mm RMS").count() > 0);
    assert!(
        h.state().tab_output().items.iter().any(|i| i == "road zr"),
        "no road PSD drawn"
    );
    // Its data exports as the command line's psd.csv.
    let csv =
        suspension_window::views::tab_csv(Tab::Spectra, &p, h.state().results()).expect("csv");
    assert!(
        csv.starts_with(
            "variant,test,f_hz,zdd_m2_per_s4_per_hz,wzdd_m2_per_s4_per_hz,zdeft_m2_per_hz,\
             zdef_m2_per_hz,zr_m2_per_hz"
        ),
        "{}",
        &csv[..80]
    );
    assert!(
        csv.contains("iso:class C, 20 m/s"),
        "no rows of the ISO test"
    );
}

#[test]
fn the_modes_tab_lists_body_and_wheel_hop_modes_of_every_variant() {
    let mut h = coarse_harness(false);
    // The modes come from the linear model: no run needed.
    h.step();
    open_tab(&mut h, Tab::Modes);
    for head in [
        "body f_n [Hz]",
        "body ζ [-]",
        "wheel-hop f_n [Hz]",
        "wheel-hop ζ [-]",
    ] {
        assert!(h.query_by_label(head).is_some(), "no column {head}");
    }
    let p = h.state().project().clone();
    let items = h.state().tab_output().items.clone();
    for (i, v) in p.variants.iter().enumerate() {
        let lin = h.state().results().variants[i]
            .linear
            .clone()
            .expect("linear analytics of every variant");
        let ats: Vec<&str> = lin.modes.iter().map(|m| m.0).collect();
        match v.damper {
            Damper::Passive { .. } => assert_eq!(ats, ["c"]),
            Damper::SemiActive { .. } => assert_eq!(ats, ["c_min", "c_max"]),
        }
        for (at, m) in &lin.modes {
            assert!(
                items.contains(&format!("{} {at}", v.name)),
                "{} {at}",
                v.name
            );
            assert!(
                h.query_all_by_label(&format!("{:.3}", m.body.f_n_hz))
                    .count()
                    > 0,
                "{}: body f_n not shown",
                v.name
            );
            assert!(
                h.query_all_by_label(&format!("{:.2}", m.wheel_hop.f_n_hz))
                    .count()
                    > 0,
                "{}: wheel-hop f_n not shown",
                v.name
            );
        }
    }
}

#[test]
fn the_analytic_and_phase_toggles_add_their_curves_to_the_frequency_responses() {
    let mut h = coarse_harness(false);
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    for tab in [Tab::ComfortFr, Tab::RoadHoldingFr] {
        open_tab(&mut h, tab);
        let before = h.state().tab_output().clone();
        assert!(!before.items.iter().any(|i| i.contains("(analytic)")));
        assert!(!before.items.iter().any(|i| i.ends_with(" phase")));
        h.get_by_label("analytic |H|").click();
        h.step();
        h.step();
        let items = h.state().tab_output().items.clone();
        for v in &p.variants {
            let analytic = items.contains(&format!("{} (analytic)", v.name));
            let passive = matches!(v.damper, Damper::Passive { .. });
            assert_eq!(analytic, passive, "{tab:?}: analytic curve of {}", v.name);
        }
        h.get_by_label("phase").click();
        h.step();
        h.step();
        let out = h.state().tab_output().clone();
        for v in &p.variants {
            assert!(
                out.items.contains(&format!("{} phase", v.name)),
                "{tab:?}: no phase of {}",
                v.name
            );
        }
        // Off again for the next tab (the options are shared).
        h.get_by_label("analytic |H|").click();
        h.step();
        h.get_by_label("phase").click();
        h.step();
        h.step();
    }
}

#[test]
fn snapshot_of_the_spectra_tab_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &coarse_iso_project()) else {
        return;
    };
    open_tab(&mut h, Tab::Spectra);
    h.get_by_label("class C, 20 m/s").click();
    h.step();
    h.get_by_label("road PSD").click();
    h.step();
    h.state_mut().set_status("Run finished.");
    h.remove_cursor();
    h.step();
    h.step();
    for label in ["PNG", "CSV", "Modes", "road PSD"] {
        let r = h.get_by_label(label).rect();
        assert!(
            r.max.x <= 1024.0 && r.max.y <= 700.0,
            "{label} outside: {r:?}"
        );
    }
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    h.snapshot_options("spectra_1024x700", &opts);
}

#[test]
fn a_refused_value_does_not_move_to_the_next_iso_test_when_one_is_removed() {
    use suspension_window::commands::Selection;
    let mut h = iso_harness();
    select(&mut h, Selection::Settings);
    // Two new tests with the same values: a refused value must stay with its own.
    click_in_view(&mut h, "Add ISO 8608 test");
    click_in_view(&mut h, "Add ISO 8608 test");
    assert_eq!(h.state().project().settings.iso_tests.len(), 3);
    // The random road's "Duration T" comes first, then one per ISO test.
    let first_test = h
        .query_all_by_label("Duration T")
        .nth(2)
        .expect("the first ISO test's duration");
    first_test.scroll_to_me();
    for _ in 0..30 {
        h.step();
    }
    h.query_all_by_label("Duration T")
        .nth(2)
        .expect("duration")
        .focus();
    h.step();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.step();
    h.query_all_by_label("Duration T")
        .nth(2)
        .expect("duration")
        .type_text("0");
    h.step();
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    let before = h.state().project().settings.iso_tests.clone();
    assert_eq!(before[1].duration_s, 60.0, "a zero duration was applied");
    assert_eq!(before[1].duration_s, before[2].duration_s);
    assert!(
        h.query_by_label_contains("not applied").is_some(),
        "the refused value is not shown"
    );
    // Remove the second test: the third takes its place, with its own value, no message.
    h.query_all_by_label("Remove")
        .nth(1)
        .expect("a Remove button")
        .click();
    h.step();
    h.step();
    let after = &h.state().project().settings.iso_tests;
    assert_eq!(after.len(), 2);
    assert_eq!(after[1], before[2]);
    assert!(
        h.query_by_label_contains("not applied").is_none(),
        "the removed test's refused value moved to the next"
    );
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
    // The gain the engine resolves for the variant's vehicle (the motorcycle).
    let gain = "K1 = 0 N/m, K2 = -1566.3 N·s/m, K3 = 34006 N/m, K4 = 1043.3 N·s/m";
    assert!(
        h.query_by_label_contains(gain).is_some(),
        "balanced gain not shown"
    );
    // The preset selector sets the four weights in one edit (past the window in which
    // consecutive edits of one damper merge into one undo step).
    std::thread::sleep(Duration::from_millis(1600));
    click_in_view(&mut h, "LQ preset");
    h.get_by_label("comfort").click();
    h.step();
    h.step();
    assert_eq!(law_of(h.state().project(), i), LqWeights::COMFORT.law());
    assert!(
        h.query_by_label_contains("K2 = -1374.9 N·s/m, K3 = -8224.5 N/m, K4 = 113.64 N·s/m")
            .is_some(),
        "comfort gain not shown"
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

// ------------------------------------------------------------------------------------------
// The optimal bound on the trade-off tab

/// The coarse book study with the optimal bound (five weights) on its random road.
fn bound_project() -> Project {
    let mut p = coarse_project();
    p.settings.optimal_bound = Some(project::OptimalBound {
        frontier_points: 5,
        ..Default::default()
    });
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "bound project invalid: {issues:?}");
    p
}

#[test]
fn the_trade_off_tab_shows_the_optimal_bound_and_its_frontier_on_the_time_plane() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "bound.ron", &bound_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let plane = h
        .state()
        .results()
        .bound
        .clone()
        .expect("the bound's plane");
    assert!(plane.complete, "the bound is not complete");
    assert_eq!(plane.bound.len(), 5);
    open_tab(&mut h, Tab::Tradeoff);
    // The chapter's plane first; the time plane on a click.
    assert!(
        h.state()
            .tab_output()
            .items
            .iter()
            .all(|i| !i.contains("optimal bound"))
    );
    h.get_by_label("time Jc, Jrh with the optimal bound")
        .click();
    h.step();
    h.step();
    let items = h.state().tab_output().items.clone();
    for want in [
        "passive sweep",
        "optimal bound frontier (non-causal)",
        "optimal bound (comfort)",
        "optimal bound (balanced)",
        "optimal bound (road holding)",
    ] {
        assert!(items.iter().any(|i| i == want), "no {want} in {items:?}");
    }
    for v in &h.state().project().variants {
        assert!(items.contains(&v.name), "no {} on the time plane", v.name);
    }
    assert!(h.query_by_label_contains("It is non-causal").is_some());
    // The index tab lists the named bounds on the bound's road.
    open_tab(&mut h, Tab::Indexes);
    for name in [
        "optimal bound (comfort)",
        "optimal bound (balanced)",
        "optimal bound (road holding)",
    ] {
        assert!(h.query_by_label(name).is_some(), "no {name} row");
    }
    assert!(h.query_by_label_contains("non-causal").is_some());
    // The CSV of the time plane holds every bound.
    h.state_mut().view_options_mut().time_plane = true;
    let opts = h.state_mut().view_options_mut().clone();
    let csv = suspension_window::views::tab_csv_for(
        Tab::Tradeoff,
        h.state().project(),
        h.state().results(),
        &opts,
    )
    .expect("csv");
    assert_eq!(csv.lines().filter(|l| l.starts_with("bound,")).count(), 5);
}

#[test]
fn the_bound_settings_editor_turns_the_bound_on_and_a_run_can_cancel_it() {
    use suspension_window::commands::Selection;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book.ron", &coarse_project());
    let mut h = harness_on(&path);
    select(&mut h, Selection::Settings);
    assert!(h.state().project().settings.optimal_bound.is_none());
    click_in_view(&mut h, "compute the optimal bound and its frontier");
    let b = h
        .state()
        .project()
        .settings
        .optimal_bound
        .clone()
        .expect("turned on");
    assert_eq!(b, project::OptimalBound::default());
    for label in ["Bounds of", "Frontier weights", "Iterations", "Tolerance"] {
        assert!(
            h.query_all_by_label(label).next().is_some(),
            "no {label} row"
        );
    }
    // Run all, and cancel while the bound's optimisations run: the run stops at once.
    h.get_by_label("Run all").click();
    h.step();
    step_until(&mut h, Duration::from_secs(120), |a| {
        a.results()
            .bound
            .as_ref()
            .is_some_and(|b| !b.passive.is_empty())
    });
    assert!(h.state().is_running());
    let t = Instant::now();
    h.get_by_label("Cancel").click();
    h.step();
    step_until(&mut h, Duration::from_secs(5), |a| !a.is_running());
    assert!(t.elapsed() < Duration::from_secs(5));
    assert!(
        h.state().status().contains("cancelled"),
        "{}",
        h.state().status()
    );
    let plane = h.state().results().bound.clone().expect("plane");
    assert!(!plane.complete);
}

#[test]
fn snapshot_of_the_time_plane_with_the_frontier_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &bound_project()) else {
        return;
    };
    open_tab(&mut h, Tab::Tradeoff);
    h.get_by_label("time Jc, Jrh with the optimal bound")
        .click();
    h.step();
    h.state_mut().set_status("Run finished.");
    h.remove_cursor();
    h.step();
    h.step();
    for label in ["PNG", "CSV", "Modes"] {
        let r = h.get_by_label(label).rect();
        assert!(
            r.max.x <= 1024.0 && r.max.y <= 700.0,
            "{label} outside: {r:?}"
        );
    }
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    h.snapshot_options("tradeoff_time_plane_1024x700", &opts);
}

/// The coarse book study with a one-parameter study of skyhook-LA's α and a map of α × c_max.
fn study_project() -> Project {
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

#[test]
fn the_studies_tab_draws_curves_a_map_and_families_and_the_editor_edits_them() {
    use suspension_window::commands::Selection;
    let mut h = harness_with(Startup {
        project: Some(study_project()),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    let studies = h.state().results().studies.clone();
    assert_eq!(studies.len(), 2);
    assert!(studies.iter().all(|s| s.complete()), "every point computed");
    open_tab(&mut h, Tab::Studies);
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i.starts_with("J̃c")),
        "{:?}",
        out.items
    );
    assert!(
        out.items.iter().any(|i| i == "best point"),
        "{:?}",
        out.items
    );
    assert!(h.query_by_label_contains("best for 0.5·J̃c").is_some());
    // The second study is a map.
    h.state_mut().view_options_mut().study = 1;
    h.step();
    h.step();
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i.starts_with("map: ")),
        "{:?}",
        out.items
    );
    assert!(h.query_by_label("Map of:").is_some());
    // The tab's CSV is study.csv: a row per point of both studies.
    let csv =
        suspension_window::views::tab_csv(Tab::Studies, h.state().project(), h.state().results())
            .expect("csv");
    assert_eq!(csv.lines().count(), 1 + 3 + 6);
    // The one-parameter study is a family on the trade-off plane.
    open_tab(&mut h, Tab::Tradeoff);
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i == "study: alpha"),
        "{:?}",
        out.items
    );
    assert!(!out.items.iter().any(|i| i == "study: alpha x c_max"));
    // The editor: a family for every law that has no study, undone in one step.
    select(&mut h, Selection::Studies);
    assert!(h.query_by_label("Parameter studies").is_some());
    click_in_view(&mut h, "Add a family for every law");
    let n = h.state().project().studies.len();
    let semi_active = h
        .state()
        .project()
        .variants
        .iter()
        .filter(|v| v.damper.bounds().is_some())
        .count();
    // skyhook-la already has studies; every other semi-active variant gets one.
    assert_eq!(n, 2 + semi_active - 1);
    assert!(suspension_engine::validation::validate(h.state().project()).is_empty());
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().studies.len(), 2);
    // Removing a study is one edit, and undo brings it back.
    let before = h.state().project().studies.clone();
    click_in_view(&mut h, "Remove study");
    assert_eq!(h.state().project().studies.len(), 1);
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().studies, before);
}

#[test]
fn typing_a_study_range_key_by_key_commits_once_and_reuses_the_points_already_computed() {
    use suspension_engine::project::StudyValues;
    use suspension_window::commands::Selection;
    let mut p = study_project();
    p.studies.truncate(1);
    p.studies[0].axes[0].values = StudyValues::Linear {
        from: 0.0,
        to: 1.0,
        points: 3,
    };
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    select(&mut h, Selection::Studies);
    let started = h.state().jobs_started().len();
    type_into(&mut h, "Points", "5");
    // Nothing committed while typing.
    let points = |h: &Harness<'_, WorkbenchApp>| match h.state().project().studies[0].axes[0].values
    {
        StudyValues::Linear { points, .. } => points,
        _ => 0,
    };
    assert_eq!(points(&h), 3);
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(points(&h), 5);
    run_all_and_wait(&mut h);
    // 0, 0.5 and 1 were computed: only 0.25 and 0.75 run (12 frequencies each).
    let new: Vec<(String, Analysis)> = started_since(&h, started);
    assert_eq!(new.len(), 2 * 12, "{new:?}");
    assert!(
        new.iter()
            .all(|(v, _)| v.contains("0.25") || v.contains("0.75")),
        "{new:?}"
    );
    assert_eq!(h.state().results().studies[0].done, 5);
}

#[test]
fn snapshot_of_a_study_map_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &study_project()) else {
        return;
    };
    open_tab(&mut h, Tab::Studies);
    h.state_mut().view_options_mut().study = 1;
    h.state_mut().set_status("Run finished.");
    h.remove_cursor();
    h.step();
    h.step();
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    h.snapshot_options("studies_map_1024x700", &opts);
}

// --- MR dampers ---------------------------------------------------------------------------

/// The MR example (the car: passive, ideal skyhook, skyhook and groundhook on the Bouc-Wen
/// and tanh dampers) with the coarse grids and durations.
fn coarse_mr_project() -> Project {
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

/// Wait until the loops tab shows `n` curves, none of them stale.
fn wait_for_loops(h: &mut Harness<'_, WorkbenchApp>, n: usize) {
    step_until(h, Duration::from_secs(60), |a| {
        a.tab_output().items.len() == n && a.tab_output().stale.is_empty()
    });
}

#[test]
fn the_damper_loops_tab_shows_the_selected_variant_s_loops_with_their_figures() {
    let mut h = harness_with(Startup {
        project: Some(coarse_mr_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    select_variant(&mut h, "skyhook-mr-bw");
    open_tab(&mut h, Tab::Loops);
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
    // Another amplitude: the loops are recomputed for it.
    h.state_mut().view_options_mut().loops_amplitude_m = 0.01;
    h.step();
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
    // The tab's CSV: the loops of the variant shown, every sample of each curve.
    select_variant(&mut h, "skyhook-mr-tanh");
    let opts = h.state_mut().view_options_mut().clone();
    let p = h.state().project().clone();
    let csv = suspension_window::views::tab_csv_for(Tab::Loops, &p, h.state().results(), &opts)
        .expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 4 * suspension_engine::mr::LOOP_POINTS);
    assert!(lines[0].starts_with("variant,curve,voltage_v,f_hz,amplitude_m,peak_force_n"));
    assert!(
        lines[1].starts_with("skyhook-mr-tanh,0 V,0,2.5,0.01,"),
        "{}",
        lines[1]
    );
}

#[test]
fn snapshot_of_the_damper_loops_tab_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &coarse_mr_project()) else {
        return;
    };
    select_variant(&mut h, "skyhook-mr-bw");
    open_tab(&mut h, Tab::Loops);
    wait_for_loops(&mut h, 4);
    h.state_mut().set_status("Run finished.");
    h.remove_cursor();
    h.step();
    h.step();
    for label in [
        "PNG",
        "CSV",
        "Damper loops",
        "0 V — peak 550.6 N, ∮F dx 26.77 J",
    ] {
        let r = h.get_by_label(label).rect();
        assert!(
            r.max.x <= 1024.0 && r.max.y <= 700.0,
            "{label} outside: {r:?}"
        );
    }
    let opts = egui_kittest::SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(400);
    h.snapshot_options("damper_loops_1024x700", &opts);
}

/// Type `path` into the in-app file prompt (over the suggested name), confirm, and wait
/// for the export to be written.
fn save_in_prompt(h: &mut Harness<'_, WorkbenchApp>, path: &Path) {
    h.get_by_label("File name (or a full path):").focus();
    h.run_steps(1);
    // The suggested name is selected first, so typing replaces it.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label("File name (or a full path):")
        .type_text(&path.display().to_string());
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(2);
    step_until(h, Duration::from_secs(60), |a| {
        a.status().starts_with("Exported") || a.error_message().is_some()
    });
    assert!(
        h.state().error_message().is_none(),
        "{:?}",
        h.state().error_message()
    );
}

/// Export the current tab's figure through the dialog and the in-app file prompt.
fn export_figure_to(h: &mut Harness<'_, WorkbenchApp>, path: &Path) {
    h.get_by_label("Figure…").click();
    h.run_steps(3);
    assert!(h.query_by_label("Export figure").is_some(), "no dialog");
    h.get_by_label("Save…").click();
    h.run_steps(3);
    save_in_prompt(h, path);
}

#[test]
fn a_figure_exports_from_the_results_with_the_hidden_variants_and_the_zoom() {
    use suspension_print::figure::Format as FigureFormat;
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    open_tab(&mut h, Tab::ComfortFr);
    // A legend click hides a variant; the figure leaves it out.
    let hidden = h.state().project().variants[3].name.clone();
    h.state_mut()
        .view_options_mut()
        .hidden
        .insert(hidden.clone());
    h.run_steps(2);
    h.state_mut().prefs_mut().figure.format = FigureFormat::Svg;
    let svg_path = dir.path().join("comfort.svg");
    export_figure_to(&mut h, &svg_path);
    let svg = std::fs::read_to_string(&svg_path).expect("svg written");
    let tree = suspension_print::figure::parse_svg(&svg).expect("valid SVG");
    assert!(tree.size().width() > 100.0);
    assert!(svg.contains("frequency [Hz]"));
    for v in &h.state().project().variants {
        let named = svg.contains(&format!(">\n{}\n</text>", v.name));
        assert_eq!(named, v.name != hidden, "legend entry of '{}'", v.name);
    }
    // PDF of the same tab: a PDF file.
    h.state_mut().prefs_mut().figure.format = FigureFormat::Pdf;
    let pdf_path = dir.path().join("comfort.pdf");
    export_figure_to(&mut h, &pdf_path);
    let pdf = std::fs::read(&pdf_path).expect("pdf written");
    assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
    // PNG at 150 dpi of a page-wide figure: 170 mm is 1004 pixels.
    h.state_mut().prefs_mut().figure.format = FigureFormat::Png;
    h.state_mut().prefs_mut().figure.dpi = 150.0;
    let png_path = dir.path().join("comfort.png");
    export_figure_to(&mut h, &png_path);
    let img = image::open(&png_path).expect("png written");
    assert!(
        (i64::from(img.width()) - 1004).abs() <= 1,
        "{} px",
        img.width()
    );
    // The job the window hands to the worker carries the plots' zoom: here each plot's
    // own fitted range, in Hz.
    let job = h.state().figure_job_for_tests().expect("a figure");
    let z = job.view.zoom.first().copied().flatten().expect("a zoom");
    assert!(z.x[0] > 0.1 && z.x[1] < 100.0, "{z:?}");
    // Copy to the clipboard: the image is handed over and the status says so.
    h.state_mut().push(Command::CopyFigure);
    h.run_steps(2);
    step_until(&mut h, Duration::from_secs(60), |a| {
        a.status().starts_with("Copied the figure")
    });
}

#[test]
fn the_report_exports_from_the_window_without_running_again() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    let jobs = h.state().jobs_started().len();
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::R,
    );
    h.run_steps(3);
    let path = dir.path().join("report.html");
    save_in_prompt(&mut h, &path);
    assert_eq!(h.state().jobs_started().len(), jobs, "the report ran jobs");
    let html = std::fs::read_to_string(&path).expect("report written");
    for id in suspension_print::report::SECTION_IDS {
        assert!(html.contains(&format!("id=\"{id}\"")), "no section {id}");
    }
    let figures =
        suspension_print::figure::FigureKind::all(h.state().project(), h.state().results());
    assert_eq!(html.matches("<svg").count(), figures.len());
}
