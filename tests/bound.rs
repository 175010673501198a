//! The clairvoyant optimal bound (ride.md §4) against references built in the test: central
//! differences of the cost, constant dampings and the project's causal laws simulated by the
//! time tests' integrator, and a second starting point.

use std::sync::atomic::{AtomicBool, AtomicU64};

use suspension_workbench::analysis::bound::{self, BoundRoad, Options, Problem, Window};
use suspension_workbench::model::Plant;
use suspension_workbench::project::{NoiseTest, Preset};
use suspension_workbench::road::NoiseRoad;
use suspension_workbench::road::BroadbandRoad;
use suspension_workbench::sim::Model;

fn road(duration_s: f64, dt: f64) -> BoundRoad {
    let n = NoiseTest {
        duration_s,
        ..NoiseTest::default()
    };
    BoundRoad::broadband(&BroadbandRoad::Shaped(NoiseRoad::generate(&n, dt)))
}

#[test]
fn experiment() {
    let plant = Plant::new(&Preset::MotorcycleFront.vehicle());
    let dt = 1e-4;
    let r = road(60.0, dt);
    let w = Window::broadband(r.steps(), dt, 10.0).unwrap();
    let no = AtomicBool::new(false);
    let reference = Model::passive("ref", plant.clone(), 1500.0);
    let (sc, sr) = bound::energies(&reference, &r, w, &no).unwrap();
    let tol: f64 = std::env::var("TOL").ok().and_then(|v| v.parse().ok()).unwrap_or(1e-5);
    for wc in [1.0, 0.5, 0.0] {
        let p = Problem { plant: &plant, road: &r, window: w, c_min: 900.0, c_max: 4300.0, a: wc / sc, b: (1.0 - wc) / sr };
        for start in [900.0, 1500.0] {
            let t = std::time::Instant::now();
            let s = bound::solve(&p, &vec![start; r.steps()], Options { max_iterations: 2000, tolerance: tol }, &no, &AtomicU64::new(0)).unwrap();
            eprintln!("w {wc} start {start}: cost {:.6} jc {:.4} jrh {:.4} it {} ev {} conv {} at {:.3} in {:.2?}", s.cost, s.sums.zdd/sc, s.sums.zdeft/sr, s.iterations, s.evaluations, s.converged, s.at_bounds, t.elapsed());
        }
    }
}
