//! The live loop of the workbench, measured on the real `WorkbenchApp` driven by kittest:
//! from the commit of one edit of a semi-active variant of the book study to its first
//! (coarse) comfort curve and to the complete one, and the frame times (UI build plus
//! tessellation) meanwhile. Then the whole-frame time of every tab with the ten variants.
//!
//! `cargo bench --bench live_loop`

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use suspension_engine::project::{self, Damper};
use suspension_print::figure::views::View;
use suspension_window::commands::{Command, Edit, Selection};
use suspension_window::{Startup, WorkbenchApp};

/// One frame (UI build and tessellation), then the rest of a 60 Hz frame period idle, as
/// a window with vsync spends it.
fn frame(h: &mut Harness<'_, WorkbenchApp>) -> f64 {
    let t = Instant::now();
    h.step();
    let shapes = h.output().shapes.clone();
    let _ = h.ctx.tessellate(shapes, h.ctx.pixels_per_point());
    let spent = t.elapsed();
    if let Some(rest) = Duration::from_micros(16_667).checked_sub(spent) {
        std::thread::sleep(rest);
    }
    spent.as_secs_f64() * 1e3
}

fn wait_idle(h: &mut Harness<'_, WorkbenchApp>, limit: Duration) {
    let t = Instant::now();
    while h.state().is_running() && t.elapsed() < limit {
        h.step();
        std::thread::sleep(Duration::from_millis(2));
    }
    h.step();
}

fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2], v[v.len() - 1])
}

fn main() {
    let startup = Startup {
        project: Some(project::examples::default_project()),
        fresh_prefs: true,
        auto_run: Some(true),
        ..Default::default()
    };
    let mut h = Harness::builder()
        .with_size([1400.0, 860.0])
        .build_eframe(move |cc| WorkbenchApp::new(cc, startup));
    h.step();
    let t = Instant::now();
    h.state_mut().push(Command::RunAll);
    h.step();
    wait_idle(&mut h, Duration::from_secs(300));
    println!(
        "whole book study in the window: {:.2} s ({} worker(s) below the window's priority)",
        t.elapsed().as_secs_f64(),
        suspension_window::runs::worker_threads()
    );
    let i = h
        .state()
        .project()
        .variants
        .iter()
        .position(|v| v.name == "skyhook")
        .expect("skyhook");
    h.state_mut().push(Command::Select(Selection::Variant(i)));
    h.step();
    let (mut coarse, mut complete, mut frames) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..=8 {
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
        let edited = Damper::SemiActive {
            mr: None,
            c_min,
            c_max: c_max + 50.0 * k as f64,
            actuator_hz,
            controller_rate_hz,
            law,
        };
        // The commit: what Enter in the c_max field pushes.
        h.state_mut()
            .push(Command::Edit(Edit::SetDamper(i, edited)));
        let t0 = Instant::now();
        let mut t_coarse = None;
        loop {
            frames.push(frame(&mut h));
            let r = &h.state().results().variants[i];
            if t_coarse.is_none() && r.alg1.is_some() && !r.alg1_stale {
                t_coarse = Some(t0.elapsed().as_secs_f64() * 1e3);
            }
            if r.alg1_complete {
                break;
            }
            assert!(t0.elapsed() < Duration::from_secs(60), "no result");
        }
        complete.push(t0.elapsed().as_secs_f64() * 1e3);
        coarse.push(t_coarse.unwrap_or(f64::NAN));
        wait_idle(&mut h, Duration::from_secs(60));
    }
    let (a, b, c) = stats(&mut coarse);
    println!("commit -> first (coarse) comfort curve: median {b:.0} ms (min {a:.0}, max {c:.0})");
    let (a, b, c) = stats(&mut complete);
    println!("commit -> complete comfort curve:       median {b:.0} ms (min {a:.0}, max {c:.0})");
    let (a, b, c) = stats(&mut frames);
    println!(
        "frames during those runs (build + tessellate): median {b:.1} ms (min {a:.1}, max {c:.1}), {} frames",
        frames.len()
    );
    println!("tab                  frame (build + tessellate), ms: median   max");
    for tab in View::ALL {
        h.state_mut().push(Command::SetTab(tab));
        h.step();
        h.step();
        let mut v: Vec<f64> = (0..40)
            .map(|k| {
                h.hover_at(egui::pos2(700.0 + (k % 7) as f32 * 40.0, 300.0));
                frame(&mut h)
            })
            .collect();
        let (_, med, max) = stats(&mut v);
        println!("{:<20} {:>34.1} {:>5.1}", tab.label(), med, max);
    }
}
