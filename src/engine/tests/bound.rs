//! The clairvoyant optimal bound (methods.md §13) against references built here: central
//! differences of the cost, constant dampings and the project's causal laws driven through
//! the time tests' integrator and summed by this file, and a second starting point.

use std::sync::atomic::{AtomicBool, AtomicU64};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use suspension_engine::analysis::bound::{self, BoundRoad, Options, Problem, Window};
use suspension_engine::model::Plant;
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{
    self, BoundTest, Damper, NoiseTest, OptimalBound, Preset, Project,
};
use suspension_engine::road::{BroadbandRoad, NoiseRoad};
use suspension_engine::runner::{self};
use suspension_engine::sim::{Model, Simulator};
use suspension_engine::validation::validate;

fn no() -> AtomicBool {
    AtomicBool::new(false)
}

fn shaped(duration_s: f64, dt: f64) -> (NoiseTest, BroadbandRoad) {
    let n = NoiseTest {
        duration_s,
        ..NoiseTest::default()
    };
    let road = BroadbandRoad::Shaped(NoiseRoad::generate(&n, dt));
    (n, road)
}

/// `(Σ z̈², Σ zdeft²)` over samples `first..=last` of `model` driven by `road` through the
/// simulator, summed here (the road's middle value is the mean of a step's ends, as the
/// random-road test steps it).
fn sums(model: &Model, road: &BroadbandRoad, first: usize, last: usize) -> (f64, f64) {
    let zr: Vec<f64> = road.samples().collect();
    let mut sim = Simulator::new(model, road.dt());
    let (mut a, mut b) = (0.0, 0.0);
    for k in 0..last {
        sim.step(zr[k], 0.5 * (zr[k] + zr[k + 1]), zr[k + 1]);
        let p = sim.sample(zr[k + 1]);
        if k + 1 >= first {
            a += p.z_ddot * p.z_ddot;
            b += p.zdeft() * p.zdeft();
        }
    }
    (a, b)
}

/// The bound problem on the book's range [900, 4300] N·s/m with cost weights `a`, `b`.
fn on_book_range<'a>(
    plant: &'a Plant,
    road: &'a BoundRoad,
    window: Window,
    a: f64,
    b: f64,
) -> Problem<'a> {
    Problem {
        plant,
        road,
        window,
        c_min: 900.0,
        c_max: 4300.0,
        a,
        b,
    }
}

/// The book study with a shorter random road and a coarser step (so the bound takes a
/// second per weight), asking for the three named bounds.
fn small_study() -> Project {
    let mut p = project::book_study(Preset::MotorcycleFront);
    let s = &mut p.settings;
    s.dt_s = 5e-4;
    s.noise.duration_s = 16.0;
    s.noise.skip_s = 2.0;
    s.noise.welch_resolution_hz = 0.5;
    s.tradeoff.points = 12;
    s.optimal_bound = Some(OptimalBound {
        frontier_points: 0,
        tolerance: 1e-6,
        ..OptimalBound::default()
    });
    p
}

#[test]
fn the_bound_discretisation_is_the_time_tests_integrator() {
    // A constant sequence through the bound's own RK4 gives the sums the simulator gives.
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let dt = 2.5e-4;
    let (_, road) = shaped(8.0, dt);
    let r = BoundRoad::broadband(&road);
    let w = Window::broadband(r.steps(), dt, 2.0).expect("a window");
    for c in [900.0, 2000.0, 4300.0] {
        let p = on_book_range(&plant, &r, w, 1.0, 1.0);
        let (_, s) = p.evaluate(&vec![c; r.steps()], None);
        let model = Model::passive("c", plant.clone(), c);
        let (zdd, zdeft) = sums(&model, &road, w.first, w.last);
        assert!(
            (s.zdd / zdd - 1.0).abs() < 1e-9,
            "c = {c}: {} vs {zdd}",
            s.zdd
        );
        assert!(
            (s.zdeft / zdeft - 1.0).abs() < 1e-9,
            "c = {c}: {} vs {zdeft}",
            s.zdeft
        );
    }
}

#[test]
fn the_adjoint_gradient_matches_central_differences() {
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let dt = 1e-3;
    let (_, road) = shaped(6.0, dt);
    let r = BoundRoad::broadband(&road);
    // A short window: each coefficient moves the cost by more, so the central difference
    // stands further above the cost's rounding.
    let w = Window {
        first: 1000,
        last: 2500,
    };
    let model = Model::passive("ref", plant.clone(), 1500.0);
    let (sc, sr) = sums(&model, &road, w.first, w.last);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Inner coefficients and, one step in three, a bound (the tabulated steps' derivative).
    let c: Vec<f64> = (0..r.steps())
        .map(|k| match k % 6 {
            0 => 900.0,
            3 => 4300.0,
            _ => rng.random_range(900.0..4300.0),
        })
        .collect();
    for weight in [1.0, 0.5, 0.0] {
        let p = on_book_range(&plant, &r, w, weight / sc, (1.0 - weight) / sr);
        let mut traj = Vec::new();
        p.evaluate(&c, Some(&mut traj));
        let mut g = vec![0.0; c.len()];
        p.gradient(&c, &traj, &mut g);
        let g_max = g.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(g_max > 0.0);
        // Steps through the window, both ends and just outside it.
        let mut checked = 0;
        let at_bounds = (0..c.len()).step_by(3).skip(340).take(60);
        let mut checked_at_bounds = 0;
        for k in (0..c.len())
            .step_by(97)
            .chain(at_bounds)
            .chain([w.first - 1, w.last - 1, w.last])
        {
            let mut cp = c.clone();
            cp[k] += 1.0;
            let mut cm = c.clone();
            cm[k] -= 1.0;
            let fd = (p.evaluate(&cp, None).0 - p.evaluate(&cm, None).0) / 2.0;
            if k >= w.last {
                // After the window's last sample nothing depends on c_k.
                assert_eq!(g[k], 0.0, "k = {k}");
                assert_eq!(fd, 0.0, "k = {k}");
                continue;
            }
            if g[k].abs() < 1e-2 * g_max {
                continue;
            }
            let rel = (g[k] - fd).abs() / g[k].abs();
            assert!(
                rel < 1e-6,
                "w = {weight}, k = {k}: adjoint {} vs {fd} ({rel:e})",
                g[k]
            );
            checked += 1;
            if c[k] == 900.0 || c[k] == 4300.0 {
                checked_at_bounds += 1;
            }
        }
        assert!(checked > 20, "only {checked} components checked");
        assert!(
            checked_at_bounds > 10,
            "only {checked_at_bounds} at the bounds"
        );
    }
}

#[test]
fn two_starting_points_reach_the_same_cost() {
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let dt = 2.5e-4;
    let (_, road) = shaped(20.0, dt);
    let r = BoundRoad::broadband(&road);
    let w = Window::broadband(r.steps(), dt, 2.0).expect("a window");
    let model = Model::passive("ref", plant.clone(), 1500.0);
    let (sc, sr) = sums(&model, &road, w.first, w.last);
    let options = Options::single(3000, 1e-6);
    for weight in [1.0, 0.5, 0.0] {
        let p = on_book_range(&plant, &r, w, weight / sc, (1.0 - weight) / sr);
        let solve = |c0: f64| {
            bound::solve(&p, &vec![c0; r.steps()], options, &no(), &AtomicU64::new(0))
                .expect("solved")
        };
        let (a, b) = (solve(900.0), solve(1500.0));
        assert!(a.converged && b.converged, "w = {weight}");
        let diff = (a.cost - b.cost).abs() / a.cost.min(b.cost);
        assert!(
            diff < 1e-3,
            "w = {weight}: from c_min {} ({} it.), from c_nom {} ({} it.)",
            a.cost,
            a.iterations,
            b.cost,
            b.iterations
        );
        // Every coefficient stays in the bounds; most sit on them (bang-bang arcs).
        for s in [&a, &b] {
            assert!(s.c.iter().all(|&v| (900.0..=4300.0).contains(&v)));
            assert!(
                s.at_bounds > 0.5,
                "w = {weight}: {} at the bounds",
                s.at_bounds
            );
        }
    }
}

#[test]
fn the_bound_is_below_every_constant_damping_and_every_causal_law() {
    // On the simulator's grid (automatic at this dt) and optimised on a grid twice as
    // coarse, then held.
    for coarsening in [0, 2] {
        let mut p = small_study();
        if let Some(b) = p.settings.optimal_bound.as_mut() {
            b.coarsening = coarsening;
        }
        below_every_constant_damping_and_causal_law(&p);
    }
}

fn below_every_constant_damping_and_causal_law(p: &Project) {
    let p = p.clone();
    assert!(validate(&p).is_empty(), "{:?}", validate(&p));
    let results = runner::run_project(&p, &[Analysis::Bound], &|_| {}, &no()).expect("run");
    let plane = results.bound.expect("the bound's plane");
    assert!(plane.complete, "incomplete");
    assert_eq!(plane.bound.len(), 3);
    let s = &p.settings;
    let dt = s.dt_s;
    let road = BroadbandRoad::Shaped(NoiseRoad::generate(&s.noise, dt));
    // The window: after max(skip, 2 s), up to 2 s before the end, as the settings say.
    let (first, last) = (
        (s.noise.skip_s.max(2.0) / dt).round() as usize + 1,
        road.steps() - (2.0 / dt).round() as usize,
    );
    assert_eq!(
        plane.window_s,
        (first as f64 * dt, last as f64 * dt),
        "window"
    );
    let plant = Plant::new(&p.vehicles[0]);
    let reference = Model::new(&p, p.reference_variant().expect("reference")).expect("model");
    let (sc, sr) = sums(&reference, &road, first, last);
    let cost = |w: f64, (a, b): (f64, f64)| w * a / sc + (1.0 - w) * b / sr;
    let mut others: Vec<(String, (f64, f64))> = (0..=8)
        .map(|i| {
            let c = 900.0 + 3400.0 * i as f64 / 8.0;
            let m = Model::passive("c", plant.clone(), c);
            (format!("constant c = {c}"), sums(&m, &road, first, last))
        })
        .collect();
    for (i, v) in p.variants.iter().enumerate() {
        let Damper::SemiActive { c_min, c_max, .. } = v.damper else {
            continue;
        };
        assert!(c_min >= 900.0 && c_max <= 4300.0);
        let m = Model::new(&p, v).expect("model");
        let e = sums(&m, &road, first, last);
        // The plane places the variant by the same sums.
        let q = plane.variants[i].expect("placed");
        assert!(
            (q.j_comfort - e.0 / sc).abs() < 1e-9 * q.j_comfort,
            "{}",
            v.name
        );
        assert!(
            (q.j_roadholding - e.1 / sr).abs() < 1e-9 * q.j_roadholding,
            "{}",
            v.name
        );
        others.push((v.name.clone(), e));
    }
    for b in &plane.bound {
        let w = b.weight;
        assert!((b.cost - (w * b.j_comfort + (1.0 - w) * b.j_roadholding)).abs() < 1e-12);
        for (name, e) in &others {
            assert!(
                b.cost < cost(w, *e),
                "w = {w}: bound {} is not below {name} ({})",
                b.cost,
                cost(w, *e)
            );
        }
    }
    // The named bounds are the extremes of each index among the bounds.
    let of = |w: f64| plane.named(w).expect("named bound");
    let (comfort, balanced, holding) = (of(1.0), of(0.5), of(0.0));
    assert!(comfort.j_comfort <= balanced.j_comfort * 1.001);
    assert!(comfort.j_comfort <= holding.j_comfort * 1.001);
    assert!(holding.j_roadholding <= balanced.j_roadholding * 1.001);
    assert!(holding.j_roadholding <= comfort.j_roadholding * 1.001);
}

#[test]
fn the_bound_on_the_bump_and_on_an_iso_road_is_below_the_passive_reference() {
    for test in ["bump", "iso"] {
        let mut p = small_study();
        let s = &mut p.settings;
        s.bump.duration_s = 3.0;
        if test == "iso" {
            s.iso_tests.push(project::IsoTest {
                name: "class B".into(),
                duration_s: 16.0,
                skip_s: 2.0,
                ..project::IsoTest::default()
            });
        }
        if let Some(b) = s.optimal_bound.as_mut() {
            b.test = if test == "iso" {
                BoundTest::Iso("class B".into())
            } else {
                BoundTest::Bump
            };
        }
        assert!(validate(&p).is_empty(), "{test}: {:?}", validate(&p));
        let results = runner::run_project(&p, &[Analysis::Bound], &|_| {}, &no()).expect("run");
        let plane = results.bound.expect("plane");
        let reference = p
            .variants
            .iter()
            .position(|v| v.name == p.settings.reference);
        let r = plane.variants[reference.expect("ref")].expect("placed");
        assert_eq!((r.j_comfort, r.j_roadholding), (1.0, 1.0), "{test}");
        for b in &plane.bound {
            assert!(b.cost < 1.0, "{test}: w = {} cost {}", b.weight, b.cost);
        }
    }
}

#[test]
fn bound_settings_that_cannot_work_are_refused_with_the_field() {
    let base = small_study();
    fn bound(p: &mut Project) -> &mut OptimalBound {
        p.settings.optimal_bound.as_mut().expect("bound")
    }
    let refused = |edit: &dyn Fn(&mut Project), field: &str, says: &str| {
        let mut p = base.clone();
        edit(&mut p);
        let issues = validate(&p);
        assert!(
            issues
                .iter()
                .any(|i| i.path == field && i.message.contains(says)),
            "{field}: {issues:?}"
        );
    };
    refused(
        &|p| bound(p).test = BoundTest::Iso("nowhere".into()),
        "settings.optimal_bound.test",
        "ISO 8608 tests",
    );
    refused(
        &|p| bound(p).variant = "passive-cnom".into(),
        "settings.optimal_bound.variant",
        "passive",
    );
    refused(
        &|p| {
            p.vehicles[0].end_stop_n_per_m = Some(1e6);
        },
        "settings.optimal_bound.variant",
        "linear quarter car",
    );
    refused(
        &|p| p.settings.noise.duration_s = 4.5,
        "settings.optimal_bound.test",
        "must last at least",
    );
    refused(
        &|p| {
            p.settings.dt_s = 1e-4;
            p.settings.noise.duration_s = 300.0;
        },
        "settings.optimal_bound.test",
        "at most",
    );
    refused(
        &|p| bound(p).max_iterations = 0,
        "settings.optimal_bound.max_iterations",
        "integer in",
    );
    refused(
        &|p| bound(p).tolerance = 0.5,
        "settings.optimal_bound.tolerance",
        "",
    );
    refused(
        &|p| bound(p).frontier_points = 1,
        "settings.optimal_bound.frontier_points",
        "at least 2",
    );
    // dt_s = 5e-4 and a 14.2 Hz wheel hop: 140 steps per period at m = 1, 20 at m = 7.
    refused(
        &|p| bound(p).coarsening = 8,
        "settings.optimal_bound.coarsening",
        "may be at most 7",
    );
    refused(
        &|p| bound(p).coarsening = 65,
        "settings.optimal_bound.coarsening",
        "integer in",
    );
    // A stiff c_max the coarse step could not resolve (20 000 N·s/m: m·dt·c·(1/m_w + 1/m_b)
    // is 1.2 at m = 2).
    refused(
        &|p| {
            bound(p).coarsening = 2;
            for v in &mut p.variants {
                if let Damper::SemiActive { c_max, .. } = &mut v.damper {
                    *c_max = 20_000.0;
                }
            }
        },
        "settings.optimal_bound.coarsening",
        "resolve c_max = 20000",
    );
    let mut p = base.clone();
    bound(&mut p).coarsening = 7;
    assert!(validate(&p).is_empty(), "{:?}", validate(&p));
}

/// A project on a short random road at the simulator's step of the book (`dt = 1e-4`),
/// with five frontier weights, `fine_iterations` after the coarse solve.
fn short_road_frontier(fine_iterations: usize) -> Project {
    let mut p = project::book_study(Preset::MotorcycleFront);
    let s = &mut p.settings;
    s.dt_s = 1e-4;
    s.noise.duration_s = 9.0;
    s.noise.skip_s = 2.0;
    s.noise.welch_resolution_hz = 0.5;
    s.tradeoff.points = 6;
    s.optimal_bound = Some(OptimalBound {
        frontier_points: 5,
        fine_iterations,
        ..OptimalBound::default()
    });
    p
}

#[test]
fn coarse_to_fine_bounds_are_within_half_a_percent_of_the_converged_fine_solve() {
    // The reference: each weight solved on the simulator's own grid to a tight tolerance,
    // from c_nom, by the single-grid solver; the reference sums summed here.
    let base = short_road_frontier(0);
    let s = &base.settings;
    let dt = s.dt_s;
    let road = BroadbandRoad::Shaped(NoiseRoad::generate(&s.noise, dt));
    let r = BoundRoad::broadband(&road);
    let w = Window::broadband(r.steps(), dt, s.noise.skip_s).expect("a window");
    let plant = Plant::new(&base.vehicles[0]);
    let reference = Model::new(&base, base.reference_variant().expect("reference")).expect("m");
    let (sc, sr) = sums(&reference, &road, w.first, w.last);
    let converged = |weight: f64| {
        let p = on_book_range(&plant, &r, w, weight / sc, (1.0 - weight) / sr);
        let sol = bound::solve(
            &p,
            &vec![1500.0; r.steps()],
            Options::single(20_000, 1e-7),
            &no(),
            &AtomicU64::new(0),
        )
        .expect("solved");
        assert!(sol.converged, "w = {weight}");
        sol.cost
    };
    let weights = bound::weights(5);
    let optimum: Vec<f64> = weights.iter().map(|&w| converged(w)).collect();
    for (fine, limit) in [(0, 5e-3), (30, 1e-3)] {
        let p = short_road_frontier(fine);
        assert!(validate(&p).is_empty(), "{:?}", validate(&p));
        let results = runner::run_project(&p, &[Analysis::Bound], &|_| {}, &no()).expect("run");
        let plane = results.bound.expect("the bound's plane");
        assert_eq!(plane.bound.len(), weights.len());
        for (b, (&weight, &opt)) in plane.bound.iter().zip(weights.iter().zip(&optimum)) {
            assert_eq!(b.weight, weight);
            let excess = b.cost / opt - 1.0;
            // A held sequence is a damping history: not below the optimum (beyond the
            // reference solve's own tolerance), and close above it.
            assert!(
                excess > -1e-4 && excess < limit,
                "fine iterations {fine}, w = {weight}: {} against the converged {opt} \
                 ({excess:+.2e})",
                b.cost
            );
        }
        if fine == 0 {
            // The work estimate of the bound and its plane against the passes the solves
            // made: per weight the reference's run, the held sequence's fine pass, and on
            // the coarse grid every evaluation (the held one aside) and two per gradient.
            let n = r.steps() as f64;
            let m = bound::auto_coarsening(&plant, dt, 4300.0) as f64;
            let plane_points = (p.settings.tradeoff.points + p.variants.len()) as f64;
            let solves: f64 = plane
                .bound
                .iter()
                .map(|b| {
                    let passes = (b.evaluations - 1) as f64 + 2.0 * (b.iterations + 1) as f64;
                    2.0 * n + n / m * passes
                })
                .sum();
            let taken = n * plane_points + solves;
            let estimated =
                suspension_engine::pipeline::estimate(&p, &[Analysis::Bound]).bound_steps;
            let ratio = estimated / taken;
            assert!(
                (0.5..=2.0).contains(&ratio),
                "the bound's estimate is {ratio} times its steps ({estimated} against {taken})"
            );
        }
    }
}

#[test]
fn the_coarse_road_is_the_fine_road_read_at_the_coarse_times() {
    let b = project::BumpTest::default();
    let dt = 1e-4;
    let fine = BoundRoad::bump(&b, dt);
    for m in [1, 2, 5, 8] {
        let coarse = fine.coarse(m);
        let h = m as f64 * dt;
        assert!((coarse.h - h).abs() < 1e-15);
        assert_eq!(coarse.steps(), fine.steps() / m);
        for k in 0..coarse.steps() {
            let t = k as f64 * h;
            let at = |t: f64| suspension_engine::road::bump_height(&b, t);
            assert!((coarse.zr[k] - at(t)).abs() < 1e-12, "m = {m}, k = {k}");
            assert!(
                (coarse.mid[k] - at(t + 0.5 * h)).abs() < 1e-12,
                "m = {m}, k = {k}"
            );
        }
    }
    let w = Window { first: 7, last: 95 };
    assert_eq!(w.coarse(5, 100), Some(Window { first: 2, last: 19 }));
    // A window ending between coarse samples is covered to the next one, within the road.
    let ragged = Window { first: 7, last: 96 };
    assert_eq!(ragged.coarse(5, 100), Some(Window { first: 2, last: 20 }));
    assert_eq!(ragged.coarse(5, 19), Some(Window { first: 2, last: 19 }));
    assert_eq!(w.coarse(1, 1000), Some(w));
    assert_eq!(w.coarse(200, 1000), None);
}

#[test]
fn the_frontier_groups_cover_every_weight_once_each_from_its_nearest_named_bound() {
    for points in [0, 2, 5, 11, 101] {
        let weights = bound::weights(points);
        let groups = bound::groups(&weights, true);
        let single = bound::groups(&weights, false);
        assert!(single.iter().all(|(a, g)| g == &vec![*a]), "{single:?}");
        assert!(
            single
                .iter()
                .take(3)
                .all(|(a, _)| bound::name_of(*a).is_some())
        );
        assert_eq!(single.first().map(|g| g.0), Some(0.5));
        assert_eq!(single.len(), weights.len());
        let mut seen: Vec<f64> = groups.iter().flat_map(|(_, g)| g.clone()).collect();
        seen.sort_by(f64::total_cmp);
        assert_eq!(seen, weights, "{points}");
        for (a, g) in &groups {
            // The anchor is a named bound, the first of its group, and the nearest named
            // bound of every member (ties to 0.5), members nearest first.
            assert!(bound::name_of(*a).is_some(), "{a}");
            assert_eq!(g[0], *a);
            for &w in g {
                for (n, _) in bound::NAMED {
                    let closer = (w - n).abs() < (w - a).abs();
                    let tie_away = (w - n).abs() == (w - a).abs() && *a != 0.5 && n == 0.5;
                    assert!(!closer && !tie_away, "w = {w}: anchor {a}, named {n}");
                }
            }
            let d: Vec<f64> = g.iter().map(|w| (w - a).abs()).collect();
            assert!(d.windows(2).all(|p| p[1] >= p[0]), "{g:?}");
        }
    }
    let eleven = bound::weights(11);
    let anchors: Vec<f64> = bound::groups(&eleven, true).iter().map(|g| g.0).collect();
    assert_eq!(anchors, [0.5, 0.0, 1.0]);
    assert_eq!(bound::anchor_of(0.25), 0.5);
    assert_eq!(bound::anchor_of(0.2), 0.0);
    assert_eq!(bound::anchor_of(0.8), 1.0);
}

#[test]
fn a_stuck_warm_start_is_suspected() {
    let point = |weight: f64, jc: f64, jrh: f64| bound::BoundPoint {
        weight,
        j_comfort: jc,
        j_roadholding: jrh,
        cost: weight * jc + (1.0 - weight) * jrh,
        iterations: 1,
        evaluations: 1,
        converged: true,
        at_bounds: 1.0,
        c: Default::default(),
        c_every: 1,
        trace: None,
    };
    let before = [point(0.5, 0.66, 0.74), point(0.6, 0.63, 0.77)];
    // Towards comfort Jc falls and Jrh rises, the cost below both known sequences': fine.
    assert!(!bound::suspect(&before, &point(0.7, 0.61, 0.80)));
    // Jc rose on the way to comfort.
    assert!(bound::suspect(&before, &point(0.7, 0.64, 0.70)));
    // Above what the sequence of w = 0.5 gives at w = 0.7 (0.7·0.66 + 0.3·0.74 = 0.684).
    assert!(bound::suspect(&before, &point(0.7, 0.62, 0.86)));
    // Towards road holding Jrh must not rise.
    let down = [point(0.5, 0.66, 0.74)];
    assert!(!bound::suspect(&down, &point(0.4, 0.70, 0.71)));
    assert!(bound::suspect(&down, &point(0.4, 0.65, 0.75)));
    // The first of a chain has nothing to compare with.
    assert!(!bound::suspect(&[], &point(0.4, 0.9, 0.9)));
}

#[test]
fn a_cancelled_bound_stops() {
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let (_, road) = shaped(8.0, 5e-4);
    let r = BoundRoad::broadband(&road);
    let p = on_book_range(
        &plant,
        &r,
        Window::broadband(r.steps(), 5e-4, 2.0).expect("window"),
        1.0,
        1.0,
    );
    let cancel = AtomicBool::new(true);
    let out = bound::solve(
        &p,
        &vec![1500.0; r.steps()],
        Options::single(100, 1e-9),
        &cancel,
        &AtomicU64::new(0),
    );
    assert!(matches!(
        out,
        Err(suspension_engine::sim::SimError::Cancelled)
    ));
}

/// The weights of the bound's jobs in `plan`, per job, and whether each starts from a kept
/// anchor.
fn bound_jobs(plan: &suspension_engine::pipeline::Plan) -> Vec<(Vec<f64>, bool)> {
    plan.jobs
        .iter()
        .filter_map(|j| match &j.work {
            suspension_engine::pipeline::Work::BoundPoint { chain, anchor, .. } => {
                Some((chain.iter().map(|c| c.1).collect(), anchor.is_some()))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn finished_weights_are_kept_across_a_cancel_a_new_weight_count_and_a_law_edit() {
    use suspension_engine::pipeline::{self, Output, Request, ResultStore, Roads, Work};
    let mut p = small_study();
    let b = p.settings.optimal_bound.as_mut().expect("a bound");
    b.tolerance = OptimalBound::default().tolerance;
    b.frontier_points = 11;
    b.coarsening = 4;
    let request = |p: &Project| Request::all(p, &[Analysis::Bound]);
    let roads = Roads::default();
    let job_of = |plan: &pipeline::Plan, first: f64| {
        plan.jobs
            .iter()
            .find(|j| matches!(&j.work, Work::BoundPoint { chain, .. } if chain[0].1 == first))
            .cloned()
            .expect("the group's job")
    };
    let points_of = |o: &pipeline::JobOutput| match &o.output {
        Output::BoundPoint { points, .. } => points.iter().map(|(_, p)| (**p).clone()).collect(),
        _ => Vec::new(),
    };

    // The balanced bound alone (a frontier of the three named bounds, in a store of its
    // own), and the integration steps it takes.
    let mut alone = p.clone();
    alone
        .settings
        .optimal_bound
        .as_mut()
        .expect("a bound")
        .frontier_points = 0;
    let mut own = ResultStore::default();
    let plan = pipeline::plan(&alone, &request(&alone), &mut own);
    assert_eq!(
        bound_jobs(&plan),
        [(vec![0.5], false), (vec![0.0], false), (vec![1.0], false)]
    );
    let job = job_of(&plan, 0.5);
    let balanced = points_of(&job.run(&roads, &no()).expect("solved"));
    let Work::BoundPoint { progress, .. } = &job.work else {
        unreachable!()
    };
    let one_weight = progress.steps.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!(balanced.len(), 1);

    // The 11-weight frontier: three groups, each led by its named bound.
    let mut store = ResultStore::default();
    let plan = pipeline::plan(&p, &request(&p), &mut store);
    let groups = bound_jobs(&plan);
    assert_eq!(
        groups,
        [
            (vec![0.5, 0.4, 0.6, 0.7, 0.3], false),
            (vec![0.0, 0.1, 0.2], false),
            (vec![1.0, 0.9, 0.8], false)
        ]
    );
    // Cancelled while its second weight is being solved, the middle group hands back the
    // weight it finished: the balanced bound, bit for bit the one solved alone.
    let job = job_of(&plan, 0.5);
    let cancel = AtomicBool::new(false);
    let Work::BoundPoint { progress, .. } = &job.work else {
        unreachable!()
    };
    let out = std::thread::scope(|scope| {
        let run = scope.spawn(|| job.run(&roads, &cancel));
        while progress.steps.load(std::sync::atomic::Ordering::Relaxed) <= one_weight
            && !run.is_finished()
        {
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        run.join().expect("no panic")
    })
    .expect("the finished weight, not an error");
    assert_eq!(points_of(&out), balanced);
    store.insert(out);
    // Planned again, the group goes on from the kept balanced bound.
    let plan = pipeline::plan(&p, &request(&p), &mut store);
    assert_eq!(bound_jobs(&plan)[0], (vec![0.4, 0.6, 0.7, 0.3], true));
    // The road-holding group runs to its end.
    let out = job_of(&plan, 0.0).run(&roads, &no()).expect("solved");
    assert_eq!(points_of(&out).len(), 3);
    store.insert(out);

    // Three weights instead of eleven: only the comfort bound is left to compute.
    p.settings
        .optimal_bound
        .as_mut()
        .expect("a bound")
        .frontier_points = 3;
    let plan = pipeline::plan(&p, &request(&p), &mut store);
    assert_eq!(bound_jobs(&plan), [(vec![1.0], false)]);
    let partial = pipeline::assemble(&p, &store).bound.expect("the plane");
    let weights: Vec<f64> = partial.bound.iter().map(|b| b.weight).collect();
    assert_eq!(weights, [0.0, 0.5], "both finished weights are shown");
    // Editing a causal law re-runs its point on the plane, and no weight of the bound.
    let i = p
        .variants
        .iter()
        .position(|v| {
            matches!(
                &v.damper,
                Damper::SemiActive {
                    law: project::ControlLaw::SkyhookLa { .. },
                    ..
                }
            )
        })
        .expect("a skyhook-la variant");
    if let Damper::SemiActive {
        law: project::ControlLaw::SkyhookLa { alpha, .. },
        ..
    } = &mut p.variants[i].damper
    {
        *alpha = 0.25;
    }
    let plan = pipeline::plan(&p, &request(&p), &mut store);
    assert_eq!(bound_jobs(&plan), [(vec![1.0], false)]);

    // A weight warm-started from the kept anchor is the weight its group gives in a run
    // from nothing, bit for bit (a weight's bound is a function of the weight alone).
    p.settings
        .optimal_bound
        .as_mut()
        .expect("a bound")
        .frontier_points = 11;
    let mut fresh = ResultStore::default();
    let plan = pipeline::plan(&p, &request(&p), &mut fresh);
    let whole = points_of(&job_of(&plan, 0.5).run(&roads, &no()).expect("solved"));
    let after = points_of(
        &job_of(&pipeline::plan(&p, &request(&p), &mut store), 0.4)
            .run(&roads, &no())
            .expect("solved"),
    );
    assert_eq!(after[..], whole[1..]);
}

#[test]
fn a_bound_trace_is_the_simulators_response_to_the_same_damping() {
    // A constant sequence traced by the bound's own pass against the time tests'
    // simulator driven by the same road: the same żdef at the sampled steps, the samples
    // inside the window, held runs' starts.
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let (_, road) = shaped(8.0, 5e-4);
    let r = BoundRoad::broadband(&road);
    let window = Window::broadband(r.steps(), 5e-4, 2.0).expect("window");
    let p = on_book_range(&plant, &r, window, 1.0, 1.0);
    let c = vec![1500.0; r.steps()];
    let every = 4;
    let trace = p.trace(&c, every);
    let model = Model::passive("c", plant.clone(), 1500.0);
    let zr: Vec<f64> = road.samples().collect();
    let mut sim = Simulator::new(&model, road.dt());
    let mut at = std::collections::HashMap::new();
    at.insert(0usize, 0.0);
    for k in 0..r.steps() {
        sim.step(zr[k], 0.5 * (zr[k] + zr[k + 1]), zr[k + 1]);
        let s = sim.sample(zr[k + 1]);
        at.insert(k + 1, s.z_dot - s.zt_dot);
    }
    assert!(trace.t_s.len() > 100);
    for (i, &t) in trace.t_s.iter().enumerate() {
        let k = (t / 5e-4).round() as usize;
        assert!(
            k >= window.first && k <= window.last && k.is_multiple_of(every),
            "k = {k}"
        );
        assert_eq!(trace.c[i], 1500.0);
        assert_eq!(trace.zr_m[i], zr[k]);
        let want = at[&k];
        assert!(
            (trace.zdef_dot_m_s[i] - want).abs() <= 1e-9 * want.abs().max(1e-3),
            "k = {k}: {} against {want}",
            trace.zdef_dot_m_s[i]
        );
    }
}
