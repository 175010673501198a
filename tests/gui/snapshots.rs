//! Image snapshots of the tabs, compared with the PNG files of `tests/snapshots/` (egui_kittest
//! resolves `tests/snapshots` against the package root, where `cargo test` runs). They
//! need a wgpu adapter (on Debian the software Vulkan driver from `mesa-vulkan-drivers`);
//! without one they print why and pass.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_engine::project::Project;
use suspension_print::figure::views::View;
use suspension_window::{Startup, WorkbenchApp};

use crate::harness::{
    SIZE, bound_project, coarse_iso_project, coarse_mr_project, coarse_project, open_tab,
    run_all_and_wait, select_variant, study_project, wait_for_loops, write_project,
};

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
        (View::ComfortFr, "comfort_fr"),
        (View::Indexes, "indexes"),
        (View::Tradeoff, "tradeoff"),
    ] {
        open_tab(&mut h, tab);
        h.state_mut().set_status("Run finished.");
        h.remove_cursor();
        h.step();
        h.step();
        h.snapshot_options(name, &opts);
    }
}

fn small_snapshot(name: &str, tab: View) {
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
    small_snapshot("checks_1024x700", View::Checks);
}

#[test]
fn snapshot_of_the_indexes_tab_at_1024_by_700() {
    small_snapshot("indexes_1024x700", View::Indexes);
}

#[test]
fn snapshot_of_the_spectra_tab_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &coarse_iso_project()) else {
        return;
    };
    open_tab(&mut h, View::Spectra);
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
fn snapshot_of_the_time_plane_with_the_frontier_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &bound_project()) else {
        return;
    };
    open_tab(&mut h, View::Tradeoff);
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

#[test]
fn snapshot_of_a_study_map_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &study_project()) else {
        return;
    };
    open_tab(&mut h, View::Studies);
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

#[test]
fn snapshot_of_the_damper_loops_tab_at_1024_by_700() {
    let Some((mut h, _dir)) = snapshot_harness_on([1024.0, 700.0], &coarse_mr_project()) else {
        return;
    };
    select_variant(&mut h, "skyhook-mr-bw");
    open_tab(&mut h, View::Loops);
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
