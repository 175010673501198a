//! How the window reports long work, measured in a process of its own (a test of time:
//! the worker pools are the process's, so no other test may share them while it runs).

use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable;

use crate::harness::{bound_project, harness_on, step_until, write_project};

#[test]
fn the_time_left_of_a_bound_run_is_within_twice_the_real_one_after_a_fifth_of_it() {
    let _alone = crate::alone();
    let dir = tempfile::tempdir().expect("temp dir");
    let mut p = bound_project();
    // A road long enough for a run of several seconds.
    p.settings.noise.duration_s = 60.0;
    if let Some(b) = p.settings.optimal_bound.as_mut() {
        b.frontier_points = 21;
        b.tolerance = 2e-5;
    }
    let path = write_project(dir.path(), "eta.ron", &p);
    let mut h = harness_on(&path);
    h.get_by_label("Run all").click();
    h.step();
    let start = Instant::now();
    // (time since the start, the time left the window shows, its share done, its label)
    let mut seen: Vec<(f64, Option<f64>, f32, String)> = Vec::new();
    while h.state().is_running() {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the run did not end"
        );
        if let Some(p) = h.state().progress() {
            let (fraction, time_left) = p.reading();
            seen.push((
                start.elapsed().as_secs_f64(),
                time_left.map(|d| d.as_secs_f64()),
                fraction,
                p.running.label().unwrap_or_default(),
            ));
        }
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    let total = start.elapsed().as_secs_f64();
    assert!(total > 2.0, "the run took {total:.1} s: too short to judge");
    // Never at 100 % while running, and the label names what is being computed.
    assert!(seen.iter().all(|s| s.2 < 1.0));
    assert!(
        seen.iter().any(|s| s.3.contains("Optimal bound · w = ")),
        "{:?}",
        seen.iter()
            .map(|s| &s.3)
            .collect::<std::collections::BTreeSet<_>>()
    );
    for share in [0.2, 0.5] {
        let (t, left, _, _) = seen
            .iter()
            .find(|s| s.0 >= share * total)
            .cloned()
            .expect("a sample");
        let real = total - t;
        let left = left.expect("an estimate by then");
        assert!(
            (0.5..=2.0).contains(&(left / real)),
            "at {t:.1} s of {total:.1} s the window said {left:.1} s left, the real {real:.1} s"
        );
    }
}

#[test]
fn a_cancelled_frontier_keeps_its_finished_weights_and_fewer_weights_rerun_only_the_new_ones() {
    use suspension_window::commands::{Command, Edit};
    let _alone = crate::alone();
    let dir = tempfile::tempdir().expect("temp dir");
    let mut p = bound_project();
    p.settings.noise.duration_s = 60.0;
    if let Some(b) = p.settings.optimal_bound.as_mut() {
        b.frontier_points = 11;
        b.tolerance = 2e-5;
    }
    let path = write_project(dir.path(), "cancel.ron", &p);
    let mut h = harness_on(&path);
    h.get_by_label("Run all").click();
    h.step();
    let done = |a: &suspension_window::WorkbenchApp| {
        a.results().bound.as_ref().map_or(0, |b| b.bound.len())
    };
    step_until(&mut h, Duration::from_secs(120), |a| done(a) >= 1);
    assert!(h.state().is_running());
    h.get_by_label("Cancel").click();
    h.step();
    // The groups running hand back the weights they finished.
    step_until(&mut h, Duration::from_secs(10), |a| {
        !a.is_running() && a.active_workers() == 0
    });
    for _ in 0..5 {
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    let kept: Vec<f64> = h
        .state()
        .results()
        .bound
        .as_ref()
        .map(|b| b.bound.iter().map(|p| p.weight).collect())
        .unwrap_or_default();
    assert!(kept.len() >= 2, "only {kept:?} kept");
    assert!(kept.len() < 11, "the frontier finished before the cancel");
    // Three weights: only the named ones not yet computed run.
    let mut s = h.state().project().settings.clone();
    if let Some(b) = s.optimal_bound.as_mut() {
        b.frontier_points = 3;
    }
    let before = h.state().jobs_started().len();
    h.state_mut()
        .push(Command::Edit(Edit::SetSettings(Box::new(s))));
    h.step();
    h.get_by_label("Run all").click();
    h.step();
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    h.step();
    let bound_jobs = h.state().jobs_started()[before..]
        .iter()
        .filter(|(_, a)| *a == suspension_engine::pipeline::Analysis::Bound)
        .count();
    let plane = h.state().results().bound.clone().expect("the plane");
    assert!(plane.complete);
    let named_missing = [0.0, 0.5, 1.0].iter().filter(|w| !kept.contains(w)).count();
    // Each missing named weight is its own group's anchor: one job each.
    assert_eq!(bound_jobs, named_missing, "kept {kept:?}");
}
