//! The workbench driven through egui_kittest: the same `WorkbenchApp` the binary runs,
//! without a display. Runs use a coarse copy of the book study so that they take seconds.
//!
//! Image snapshots need a wgpu adapter (on Debian the software Vulkan driver from
//! `mesa-vulkan-drivers`); without one they print why and pass.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_workbench::app::commands::{Command, Edit, Tab};
use suspension_workbench::app::engine::Analysis;
use suspension_workbench::app::{Startup, WorkbenchApp};
use suspension_workbench::project::{self, Damper, Project};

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
    let issues = project::validate(&p);
    assert!(issues.is_empty(), "coarse project invalid: {issues:?}");
    p
}

fn write_project(dir: &Path, name: &str, p: &Project) -> PathBuf {
    let path = dir.join(name);
    project::save_file(p, &path).expect("write test project");
    path
}

fn harness_with(startup: Startup) -> Harness<'static, WorkbenchApp> {
    let mut h = Harness::builder()
        .with_size(SIZE)
        .build_eframe(move |cc| WorkbenchApp::new(cc, startup));
    h.state_mut().prefs_mut().show_frame_time = false;
    h.step();
    h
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
    for tab in Tab::ALL {
        open_tab(&mut h, tab);
        let out = h.state().tab_output().clone();
        assert!(!out.items.is_empty(), "{tab:?} drew nothing");
        assert!(out.stale.is_empty(), "{tab:?}: stale {:?}", out.stale);
        match tab {
            Tab::Checks => {}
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
    let p = h.state().project().clone();
    let r = suspension_workbench::app::results::reference_index(&p).expect("reference");
    let ix = suspension_workbench::app::results::indexes(h.state().results(), &p, r);
    for v in ix.values() {
        assert!((v.expect("index computed") - 1.0).abs() < 1e-12);
    }
}

#[test]
fn editing_one_variant_reruns_only_that_variant() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let before = h.state().results().computed_log.len();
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
    } = h.state().project().variants[i].damper.clone()
    else {
        panic!("skyhook is semi-active")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        i,
        Damper::SemiActive {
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
    let shown = h
        .state()
        .results()
        .shown(h.state().project(), i, Analysis::Alg1)
        .expect("old result shown");
    assert!(shown.stale);

    run_all_and_wait(&mut h);
    let log = &h.state().results().computed_log[before..];
    assert!(!log.is_empty());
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
    let n = h.state().results().computed_log.len();
    run_all_and_wait(&mut h);
    assert_eq!(h.state().results().computed_log.len(), n);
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
    let names: std::collections::BTreeSet<&str> = h
        .state()
        .results()
        .computed_log
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    let expected: std::collections::BTreeSet<&str> =
        ["skyhook", p.settings.reference.as_str()].into();
    assert_eq!(names, expected);
    let ix = suspension_workbench::app::results::indexes(h.state().results(), &p, i);
    assert!(ix.values().iter().all(|v| v.is_some()), "{ix:?}");
    assert!(!ix.stale);
}

#[test]
fn auto_run_re_runs_what_an_edit_changed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    h.state_mut().set_auto_run(true);
    let before = h.state().results().computed_log.len();
    let Damper::Passive { c } = h.state().project().variants[0].damper else {
        panic!("first variant is passive")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        0,
        Damper::Passive { c: c * 1.1 },
    )));
    // It starts after a short pause, then re-runs that variant only.
    step_until(&mut h, Duration::from_secs(5), |a| {
        a.is_running() || a.results().computed_log.len() > before
    });
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    let name = h.state().project().variants[0].name.clone();
    let log = &h.state().results().computed_log[before..];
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
    let issues = project::validate(h.state().project());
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
    let issues = project::validate(&p);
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
        suspension_workbench::app::commands::Selection::Variant(i),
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
    // No dialog service here: the in-app path field asks for the file.
    assert!(h.query_by_label("Open project").is_some());
    assert!(h.state().is_dirty(), "nothing replaced yet");
    let field = h.get_by_label("No file dialog service is available; type the path:");
    field.focus();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label("No file dialog service is available; type the path:")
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

#[test]
fn every_tab_exports_its_data_as_csv() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    let n = p.variants.len();
    let opts = suspension_workbench::app::plots::ViewOptions::default();
    for tab in Tab::ALL {
        let csv = suspension_workbench::app::plots::tab_csv(tab, &p, h.state().results(), &opts);
        let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        assert!(lines.len() > n, "{tab:?}: {} lines", lines.len());
        let cols = csv_fields(lines[0]);
        for l in &lines[1..] {
            assert_eq!(csv_fields(l), cols, "{tab:?}: {l}");
        }
        if tab != Tab::Tradeoff {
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

#[test]
fn snapshots_of_comfort_indexes_and_tradeoff() {
    let Some(renderer) = wgpu_renderer() else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book-motorcycle.ron", &coarse_project());
    let startup = Startup {
        path: Some(path),
        fresh_prefs: true,
        ..Default::default()
    };
    let mut h = Harness::builder()
        .with_size(SIZE)
        .renderer(renderer)
        .build_eframe(move |cc| WorkbenchApp::new(cc, startup));
    h.state_mut().prefs_mut().show_frame_time = false;
    h.step();
    run_all_and_wait(&mut h);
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
    let issues = project::validate(p);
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
        suspension_workbench::runner::cache_key(p, i, suspension_workbench::runner::Analysis::Noise)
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
