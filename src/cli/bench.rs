//! Benchmarks of the hot paths, run by `suspension-workbench bench` and `cargo bench`.
//! Wall-clock figures on the current machine; run them on an otherwise idle machine.

use crate::cli::console::say;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{Project, examples};
use suspension_engine::road::SineRoad;
use suspension_engine::runner::{self};
use suspension_engine::sim::{Model, Simulator};

/// RK4 steps per second of `model` driven by a 2 Hz sine: the best of three runs (the
/// figure least disturbed by the rest of the machine).
pub fn rk4_steps_per_second(model: &Model, dt: f64, steps: u64) -> f64 {
    (0..3)
        .map(|_| rk4_run(model, dt, steps))
        .fold(0.0, f64::max)
}

fn rk4_run(model: &Model, dt: f64, steps: u64) -> f64 {
    let n = (1.0 / (2.0 * dt)).round() as u64;
    let mut sim = Simulator::new(model, dt);
    let mut road = SineRoad::new(0.01, n);
    let t = Instant::now();
    for _ in 0..steps {
        let (a, b, c) = road.advance();
        sim.step(a, b, c);
    }
    black_box(sim.sample(0.0));
    steps as f64 / t.elapsed().as_secs_f64()
}

/// Peak resident memory of this process, MB (Linux), if known.
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn model_named(p: &Project, name: &str) -> Option<Model> {
    p.variant(name).and_then(|v| Model::new(p, v).ok())
}

fn whole_run(p: &Project) -> Result<f64, String> {
    let cancel = AtomicBool::new(false);
    let t = Instant::now();
    runner::run_project(p, &Analysis::ALL, &|_| {}, &cancel).map_err(|e| e.to_string())?;
    Ok(t.elapsed().as_secs_f64())
}

/// The ride paths: generating an ISO 8608 record, the ISO 2631-1 weighting filter and
/// comfort meter, and a whole broad-band test (simulation, Welch, weighting, summaries).
fn ride_benches(project: &Project, quick: bool, cancel: &AtomicBool) {
    use suspension_engine::analysis::weighting::{ComfortMeter, Weighting, WeightingFilter};
    let s = &project.settings;
    let duration = if quick { 6.0 } else { 60.0 };
    let road = suspension_engine::project::IsoRoad::default();
    let t = Instant::now();
    match suspension_engine::analysis::iso_road(&road, duration, s.dt_s) {
        Ok(r) => {
            say!(
                "iso8608 {:<19} {:>8.2} ms ({} samples)",
                format!("{}, {duration} s", road.label()),
                t.elapsed().as_secs_f64() * 1e3,
                r.steps()
            );
            let mut settings = s.clone();
            settings.iso_tests = vec![suspension_engine::project::IsoTest {
                duration_s: duration,
                skip_s: duration / 6.0,
                ..Default::default()
            }];
            for name in ["passive-cnom", "skyhook"] {
                if let Some(m) = model_named(project, name) {
                    let t = Instant::now();
                    let rec = suspension_engine::analysis::Recording {
                        keep: false,
                        sink: None,
                    };
                    match suspension_engine::analysis::iso_test(&m, &r, &settings, 0, rec, cancel) {
                        Ok(_) => {
                            let e = t.elapsed().as_secs_f64();
                            say!(
                                "iso test {name:<18} {e:>8.3} s ({:.1} ns/step)",
                                1e9 * e / r.steps() as f64
                            );
                        }
                        Err(e) => say!("iso test {name} failed: {e}"),
                    }
                }
            }
        }
        Err(e) => say!("iso8608 road failed: {e}"),
    }
    let n = if quick { 200_000 } else { 5_000_000 };
    let mut filter = WeightingFilter::new(Weighting::Wk, s.dt_s);
    let mut meter = ComfortMeter::new(s.dt_s);
    let t = Instant::now();
    for k in 0..n {
        meter.push(filter.process((k as f64 * 1e-3).sin()));
    }
    black_box(meter.finish());
    let e = t.elapsed().as_secs_f64();
    say!(
        "wk filter + comfort meter   {:>8.2} M samples/s ({:.1} ns/sample)",
        n as f64 / e / 1e6,
        1e9 * e / n as f64
    );
}

/// One LQ gain (the Riccati solve with its refinement) on the motorcycle, averaged over
/// the three presets.
fn lq_bench() {
    let plant = suspension_engine::model::Plant::new(
        &suspension_engine::project::Preset::MotorcycleFront.vehicle(),
    );
    let presets = suspension_engine::project::LqWeights::PRESETS;
    let n = 200;
    let t = Instant::now();
    for _ in 0..n {
        for (_, w) in &presets {
            black_box(suspension_engine::lq::lq_gain(&plant, w).ok());
        }
    }
    let e = t.elapsed().as_secs_f64() / (n * presets.len()) as f64;
    say!("lq gain (Riccati solve)     {:>8.1} µs", e * 1e6);
}

/// The optimal bound on the book's random road: one forward and one backward pass, one
/// bound (balanced weight, from c_nom) with its iterations, and the frontier of eleven
/// weights with its plane as a run does it (on every thread).
pub fn bound_benches(project: &Project, quick: bool, cancel: &AtomicBool) {
    use std::sync::atomic::AtomicU64;
    use suspension_engine::analysis::bound::{self, BoundRoad, Options, Problem, Window};
    let mut p = project.clone();
    if quick {
        // A 20 s road: skip less and coarsen Welch so the project stays valid.
        p.settings.noise.duration_s = 20.0;
        p.settings.noise.skip_s = 5.0;
        p.settings.noise.welch_resolution_hz = 0.5;
    }
    let s = &p.settings;
    let road = match suspension_engine::analysis::noise_road(s) {
        Ok(r) => BoundRoad::broadband(&r),
        Err(e) => {
            say!("bound road failed: {e}");
            return;
        }
    };
    let (Some(window), Some(reference)) = (
        Window::broadband(road.steps(), s.dt_s, s.noise.skip_s),
        model_named(&p, &s.reference),
    ) else {
        say!("bound: no window or reference");
        return;
    };
    let Some(vehicle) = p.vehicles.first() else {
        return;
    };
    let plant = suspension_engine::model::Plant::new(vehicle);
    let (c_min, c_max) = (examples::C_MIN, examples::C_MAX);
    let setup = bound::Setup {
        plant: plant.clone(),
        c_min,
        c_max,
        reference,
        window,
        options: Options::of(
            &suspension_engine::project::OptimalBound::default(),
            &plant,
            s.dt_s,
            c_max,
        ),
    };
    let Ok(sums) = bound::reference_sums(&setup, &road, cancel) else {
        return;
    };
    let problem = Problem {
        plant: &plant,
        road: &road,
        window,
        c_min,
        c_max,
        a: 0.5 / sums.zdd,
        b: 0.5 / sums.zdeft,
    };
    // Passes at an inner coefficient (the RK4 stages) and at the bounds (the tabulated
    // steps), each the second of two (the first touches the memory).
    let mut traj = Vec::new();
    let n = window.last as f64;
    for (what, c) in [
        ("inner c", vec![examples::C_NOM; road.steps()]),
        (
            "c at the bounds",
            (0..road.steps())
                .map(|k| if (k / 50) % 2 == 0 { c_min } else { c_max })
                .collect(),
        ),
    ] {
        let mut g = vec![0.0; c.len()];
        let (mut fwd, mut back) = (0.0, 0.0);
        for _ in 0..2 {
            let t = Instant::now();
            black_box(problem.evaluate(&c, Some(&mut traj)));
            fwd = t.elapsed().as_secs_f64();
            let t = Instant::now();
            problem.gradient(&c, &traj, &mut g);
            back = t.elapsed().as_secs_f64();
        }
        say!(
            "bound passes, {what:<15} forward {:.1} ns/step, adjoint {:.1} ns/step",
            1e9 * fwd / n,
            1e9 * back / n
        );
    }
    let one_grid = Options {
        coarsening: 1,
        refine_iterations: 0,
        ..setup.options
    };
    for (what, options) in [("one grid", one_grid), ("coarse to fine", setup.options)] {
        let t = Instant::now();
        match bound::solve_coarse_to_fine(
            &problem,
            &vec![examples::C_NOM; road.steps()],
            options,
            cancel,
            &AtomicU64::new(0),
        ) {
            Ok(sol) => say!(
                "bound balanced, {what:<14} {:>7.2} s ({:.0} s road; cost {:.6}, {} \
                 iterations, {} evaluations, {:.0} % of the window at c_min or c_max)",
                t.elapsed().as_secs_f64(),
                s.noise.duration_s,
                sol.cost,
                sol.iterations,
                sol.evaluations,
                100.0 * sol.at_bounds
            ),
            Err(e) => say!("bound failed: {e}"),
        }
    }
    p.settings.optimal_bound = Some(suspension_engine::project::OptimalBound {
        frontier_points: 11,
        ..Default::default()
    });
    let t = Instant::now();
    match runner::run_project(&p, &[Analysis::Bound], &|_| {}, cancel) {
        Ok(r) => {
            let it: Vec<usize> = r
                .bound
                .iter()
                .flat_map(|b| &b.bound)
                .map(|b| b.iterations)
                .collect();
            say!(
                "bound frontier, 11 weights  {:>8.2} s ({} threads; iterations {}–{})",
                t.elapsed().as_secs_f64(),
                rayon::current_num_threads(),
                it.iter().min().unwrap_or(&0),
                it.iter().max().unwrap_or(&0)
            );
        }
        Err(e) => say!("bound frontier failed: {e}"),
    }
}

/// MR dampers against the ideal one (projects/mr-damper.ron, the car): RK4 steps of the
/// ideal skyhook and of skyhook driving the Bouc-Wen and the tanh damper (with the MR
/// sub-steps per step and the cost of one), then one whole Algorithm 1 curve of each.
pub fn mr_benches(quick: bool, cancel: &AtomicBool) {
    let project = match suspension_engine::project::load_str(examples::MR_DAMPER, "mr-damper.ron") {
        Ok(p) => p,
        Err(e) => {
            say!("mr bench: {e}");
            return;
        }
    };
    let mut p = project.clone();
    if quick {
        p.settings.sine_sweep.points = 20;
    }
    let dt = p.settings.dt_s;
    let steps = if quick { 100_000 } else { 2_000_000 };
    let names = ["skyhook", "skyhook-mr-bw", "skyhook-mr-tanh"];
    let mut ideal_ns = f64::NAN;
    for name in names {
        let Some(m) = model_named(&p, name) else {
            say!("mr bench: {name} missing from mr-damper.ron");
            continue;
        };
        let r = rk4_steps_per_second(&m, dt, steps);
        let ns = 1e9 / r;
        if m.mr().is_none() {
            ideal_ns = ns;
            say!(
                "rk4 {name:<16} {:>8.2} M steps/s ({ns:.1} ns/step)",
                r / 1e6
            );
        } else {
            let mut sim = Simulator::new(&m, dt);
            let n = (1.0 / (2.0 * dt)).round() as u64;
            let mut road = SineRoad::new(0.01, n);
            for _ in 0..steps.min(20_000) {
                let (a, b, c) = road.advance();
                sim.step(a, b, c);
            }
            let per_step = sim.mr_substeps() as f64 / sim.steps() as f64;
            say!(
                "rk4 {name:<16} {:>8.2} M steps/s ({ns:.1} ns/step, {per_step:.2} sub-steps of \
                 {:.1} ns, {:.1}x the ideal step)",
                r / 1e6,
                ns / per_step,
                ns / ideal_ns
            );
        }
    }
    let mut ideal_s = f64::NAN;
    for name in names {
        let Some(m) = model_named(&p, name) else {
            continue;
        };
        let t = Instant::now();
        match runner::run_alg1(&p, &[&m], &|_| {}, cancel) {
            Ok(_) => {
                let e = t.elapsed().as_secs_f64();
                if m.mr().is_none() {
                    ideal_s = e;
                }
                say!(
                    "alg1 {:<27} {e:>8.3} s ({:.1}x the ideal damper's)",
                    format!("{name}, {} points", p.settings.sine_sweep.points),
                    e / ideal_s
                );
            }
            Err(e) => say!("alg1 {name} failed: {e}"),
        }
    }
}

/// `f` on a pool of one thread (the sequential figure beside the parallel one).
fn on_one_thread<T: Send>(f: impl FnOnce() -> Result<T, String> + Send) -> Result<T, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| e.to_string())
        .and_then(|pool| pool.install(f))
}

/// A 50-point study of skyhook-LA's α (Algorithm 1 of every point, the reference's once)
/// on all threads and on one. Returns the seconds on all threads.
pub fn study_bench(project: &Project, quick: bool) -> Option<f64> {
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let mut p = project.clone();
    if quick {
        p.settings.sine_sweep.points = 20;
    }
    p.studies = vec![Study {
        name: "alpha".into(),
        variant: "skyhook-la".into(),
        axes: vec![StudyAxis {
            parameter: "damper.law.alpha".into(),
            values: StudyValues::Linear {
                from: 0.0,
                to: 1.0,
                points: 50,
            },
        }],
        time_indexes: false,
        comfort_weight: 0.5,
    }];
    let run = |p: &Project| -> Result<f64, String> {
        let t = Instant::now();
        let r = runner::run_project(
            p,
            &[suspension_engine::pipeline::Analysis::Study],
            &|_| {},
            &AtomicBool::new(false),
        )
        .map_err(|e| e.to_string())?;
        let done = r.studies.first().map_or(0, |s| s.done);
        if done != 50 {
            return Err(format!("{done} of 50 points"));
        }
        Ok(t.elapsed().as_secs_f64())
    };
    match run(&p) {
        Ok(all) => {
            say!(
                "study: 50 points of skyhook-la α ({} frequencies) {all:>8.3} s ({} threads)",
                p.settings.sine_sweep.points,
                rayon::current_num_threads()
            );
            let one = on_one_thread(|| run(&p));
            if let Ok(one) = one {
                say!(
                    "study: the same on 1 thread                   {one:>8.3} s, speed-up {:.2}x",
                    one / all
                );
            }
            Some(all)
        }
        Err(e) => {
            say!("study bench failed: {e}");
            None
        }
    }
}

/// The assembly's share of a study-heavy project: `projects/tuning.ron` (132 points)
/// assembled from an empty store (the points, their keys and lookups), per call.
fn study_assembly_bench() {
    let p = match suspension_engine::project::load_str(examples::TUNING, "tuning.ron") {
        Ok(p) => p,
        Err(e) => {
            say!("study assembly bench: {e}");
            return;
        }
    };
    let store = suspension_engine::pipeline::ResultStore::default();
    let n: usize = p.studies.iter().map(|s| s.len()).sum();
    let reps = 20;
    let t = Instant::now();
    std::hint::black_box(suspension_engine::pipeline::assemble(&p, &store));
    let first = t.elapsed().as_secs_f64();
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(suspension_engine::pipeline::assemble(&p, &store));
    }
    say!(
        "study: assembly of tuning.ron ({n} points, empty store) {:>8.2} ms first, {:.2} ms after",
        first * 1e3,
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(suspension_engine::validation::validate(&p));
    }
    say!(
        "study: validation of tuning.ron (every point)        {:>8.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}

/// What `bench` measures besides everything: only the integrator (`--rk4`), the optimal
/// bound (`--bound`), the parameter study (`--study`) or the MR dampers (`--mr`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Only {
    pub rk4: bool,
    pub bound: bool,
    pub study: bool,
    pub mr: bool,
    pub figures: bool,
    pub halfcar: bool,
}

/// The print figures of the default project (run once, on its own settings, or coarser
/// with `quick`): per figure, building it from the results and drawing its SVG, and
/// converting that SVG to PDF and to PNG at 300 dpi, median of five.
fn figure_benches(project: &Project, quick: bool) -> Option<()> {
    use suspension_print::figure::{self, FigureKind, FigureView, PrintStyle};
    let mut p = project.clone();
    if quick {
        p.settings.sine_sweep.points = 20;
        p.settings.noise.duration_s = 10.0;
        p.settings.noise.skip_s = 2.0;
    }
    let started = Instant::now();
    let r = match runner::run_project(&p, &Analysis::ALL, &|_| {}, &AtomicBool::new(false)) {
        Ok(r) => r,
        Err(e) => {
            say!("figures: the run failed: {e}");
            return None;
        }
    };
    say!(
        "figures: the run of '{}' took {:.2} s",
        p.name,
        started.elapsed().as_secs_f64()
    );
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let time = |f: &mut dyn FnMut()| {
        median(
            (0..5)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        )
    };
    let (mut all_svg, mut all_pdf, mut all_png) = (0.0, 0.0, 0.0);
    for kind in FigureKind::all(&p, &r) {
        let mut svg = String::new();
        let t_svg = time(&mut || {
            let f = figure::build(kind, &p, &r, &FigureView::default());
            svg = figure::render_svg(&f, &PrintStyle::PAGE).unwrap_or_default();
        });
        let t_pdf = time(&mut || drop(figure::svg_to_pdf(&svg)));
        let t_png = time(&mut || drop(figure::svg_to_png(&svg, 300.0)));
        all_svg += t_svg;
        all_pdf += t_pdf;
        all_png += t_png;
        say!(
            "figure {:>16}: build + SVG {t_svg:7.2} ms ({:5} kB), PDF {t_pdf:7.2} ms, PNG 300 dpi {t_png:7.2} ms",
            kind.slug(),
            svg.len() / 1000
        );
    }
    say!("figures in all: SVG {all_svg:.1} ms, PDF {all_pdf:.1} ms, PNG {all_png:.1} ms");
    Some(())
}

/// `bench [--quick] [--rk4] [--bound] [--study] [--mr]`: prints one line per figure.
pub fn cmd_bench(quick: bool, only: Only) -> i32 {
    let (rk4_only, bound_only, study_only) = (only.rk4, only.bound, only.study);
    let project = examples::default_project();
    if only.figures {
        return if figure_benches(&project, quick).is_some() {
            0
        } else {
            1
        };
    }
    if only.mr {
        mr_benches(quick, &AtomicBool::new(false));
        return 0;
    }
    if only.halfcar {
        halfcar_benches(quick);
        return 0;
    }
    if study_only {
        study_assembly_bench();
        return if study_bench(&project, quick).is_some() {
            0
        } else {
            1
        };
    }
    if bound_only {
        lq_bench();
        bound_benches(&project, quick, &AtomicBool::new(false));
        return 0;
    }
    let dt = project.settings.dt_s;
    let steps = if quick { 200_000 } else { 5_000_000 };
    say!(
        "suspension-workbench bench on {} thread(s){}",
        rayon::current_num_threads(),
        if quick { " (quick)" } else { "" }
    );
    for name in [
        "passive-cnom",
        "skyhook",
        "hybrid",
        "sh-add",
        "skyhook-la",
        "pdd",
    ] {
        match model_named(&project, name) {
            Some(m) => {
                // The RK4 figure of a passive variant is the integrator itself; Algorithm 1
                // uses exact LTI stepping for it.
                let r = rk4_steps_per_second(&m, dt, steps);
                say!(
                    "rk4 {name:<14} {:>8.2} M steps/s ({:.1} ns/step)",
                    r / 1e6,
                    1e9 / r
                );
            }
            None => say!("rk4 {name:<14} (variant missing from the default project)"),
        }
    }
    if rk4_only {
        return 0;
    }
    let cancel = AtomicBool::new(false);
    for name in ["sh-add", "skyhook-la", "pdd"] {
        if let Some(m) = model_named(&project, name) {
            let t = Instant::now();
            match runner::run_alg1(&project, &[&m], &|_| {}, &cancel) {
                Ok(_) => say!(
                    "alg1 {:<22} {:>8.3} s",
                    format!("{name}, {} points", project.settings.sine_sweep.points),
                    t.elapsed().as_secs_f64()
                ),
                Err(e) => say!("alg1 {name} failed: {e}"),
            }
        }
    }
    ride_benches(&project, quick, &cancel);
    lq_bench();
    bound_benches(&project, quick, &cancel);
    study_assembly_bench();
    study_bench(&project, quick);
    mr_benches(quick, &cancel);
    halfcar_benches(quick);
    if let Some(m) = model_named(&project, "passive-cnom") {
        let t = Instant::now();
        if runner::run_alg1(&project, &[&m], &|_| {}, &cancel).is_ok() {
            say!(
                "alg1 passive-cnom (exact)   {:>8.3} ms",
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
    let mut p = project.clone();
    if quick {
        p.settings.sine_sweep.points = 20;
        p.settings.tradeoff.points = 10;
    }
    match whole_run(&p) {
        Ok(all) => {
            say!(
                "whole book-motorcycle run   {all:>8.3} s ({} threads)",
                rayon::current_num_threads()
            );
            let one = on_one_thread(|| whole_run(&p));
            if let Ok(one) = one {
                say!(
                    "whole book-motorcycle run   {one:>8.3} s (1 thread), speed-up {:.2}x",
                    one / all
                );
            }
        }
        Err(e) => say!("whole run failed: {e}"),
    }
    if let Some(mb) = peak_memory_mb() {
        say!("peak resident memory        {mb:>8.1} MB");
    }
    0
}

/// The half car of the published mid-size car against the quarter car of its front corner,
/// per law: RK4 steps per second (a 2 Hz sine), and Algorithm 1 over the default grid
/// (coarser with `quick`) on one thread, with the ratio of the two.
fn halfcar_benches(quick: bool) {
    use suspension_engine::analysis::half::HalfSimulator;
    use suspension_engine::halfcar::HalfPlant;
    use suspension_engine::halfcar::model::HalfModel;
    use suspension_engine::project::{ControlLaw, Damper, Settings, SineSweep, Variant};
    let vehicle = examples::mid_size_car_side();
    let Some(plant) = HalfPlant::new(&vehicle) else {
        return;
    };
    let front = plant.corner_vehicle(0);
    let dt = 1e-4;
    let steps = if quick { 200_000 } else { 2_000_000 };
    let sweep = SineSweep {
        points: if quick { 8 } else { 30 },
        ..SineSweep::default()
    };
    let mut settings = Settings {
        dt_s: dt,
        sine_sweep: sweep.clone(),
        ..Settings::default()
    };
    settings.reference = "x".into();
    let laws: [(&str, Option<ControlLaw>); 8] = [
        ("passive", None),
        ("skyhook", Some(ControlLaw::Skyhook)),
        ("groundhook", Some(ControlLaw::Groundhook)),
        ("add", Some(ControlLaw::Add)),
        ("sh-add", Some(ControlLaw::ShAdd { f_cross_hz: None })),
        ("pdd", Some(ControlLaw::Pdd)),
        (
            "sh-la",
            Some(ControlLaw::SkyhookLa {
                alpha: 0.5,
                c_sky: None,
            }),
        ),
        // The half-car example's weights (the half car's is one law of both dampers).
        (
            "lq",
            Some(ControlLaw::Lq {
                q_a: 1.0,
                q_d: 1e4,
                q_t: 1e6,
                r: 1e-7,
            }),
        ),
    ];
    let cancel = AtomicBool::new(false);
    for (name, law) in laws {
        let damper = match law {
            None => Damper::Passive { c: 1400.0 },
            Some(law) => Damper::SemiActive {
                c_min: 300.0,
                c_max: 4000.0,
                actuator_hz: None,
                controller_rate_hz: None,
                mr: None,
                law,
            },
        };
        let variant = |v: &suspension_engine::project::Vehicle| Variant {
            name: name.into(),
            vehicle: v.name.clone(),
            color: [0, 0, 0],
            visible: true,
            damper: damper.clone(),
            rear_damper: None,
        };
        let project = |v: &suspension_engine::project::Vehicle| Project {
            version: suspension_engine::project::FORMAT_VERSION,
            name: String::new(),
            description: String::new(),
            vehicles: vec![v.clone()],
            variants: vec![variant(v)],
            settings: settings.clone(),
            studies: Vec::new(),
        };
        let (hp, qp) = (project(&vehicle), project(&front));
        let (Ok(half), Ok(quarter)) = (
            HalfModel::new(&hp, &hp.variants[0]),
            Model::new(&qp, &qp.variants[0]),
        ) else {
            say!("halfcar {name}: the models do not resolve");
            continue;
        };
        let half_rate = (0..3)
            .map(|_| {
                let n = (1.0 / (2.0 * dt)).round() as u64;
                let mut sim = HalfSimulator::new(&half, dt);
                let mut road = SineRoad::new(0.01, n);
                let t = Instant::now();
                for _ in 0..steps {
                    let (a, b, c) = road.advance();
                    // The rear on the same sine (the stepping cost does not depend on it).
                    sim.step([a, b, c], [a, b, c]);
                }
                black_box(sim.state());
                steps as f64 / t.elapsed().as_secs_f64()
            })
            .fold(0.0, f64::max);
        let quarter_rate = rk4_steps_per_second(&quarter, dt, steps);
        say!(
            "halfcar rk4 {name:<11} {:>7.2} M steps/s half, {:>7.2} quarter ({:.2}x the time)",
            half_rate / 1e6,
            quarter_rate / 1e6,
            quarter_rate / half_rate
        );
        if name == "passive" {
            // A passive quarter car's Algorithm 1 is exact LTI stepping: not comparable.
            continue;
        }
        let grid = suspension_engine::analysis::alg1::sine_grid(&sweep);
        // Algorithm 1 as a run computes it (the half car's front-corner outputs).
        let Ok(half_run) = Model::new(&hp, &hp.variants[0]) else {
            continue;
        };
        // The best of three sweeps each, interleaved (the machine's drift hits both).
        let sweep_time = |m: &Model| {
            let t = Instant::now();
            for &f in &grid {
                black_box(
                    suspension_engine::analysis::alg1::alg1_point(m, &settings, f, &cancel).ok(),
                );
            }
            t.elapsed().as_secs_f64()
        };
        let (mut th, mut tq) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..3 {
            th = th.min(sweep_time(&half_run));
            tq = tq.min(sweep_time(&quarter));
        }
        say!(
            "halfcar alg1 {name:<10} {th:>7.3} s half, {tq:>7.3} s quarter ({:.2}x), {} points",
            th / tq,
            grid.len()
        );
    }
}
