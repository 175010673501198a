use std::time::Instant;
use suspension_workbench::project::examples;
use suspension_workbench::road::SineRoad;
use suspension_workbench::sim::{Model, Simulator};
fn main() {
    let p = examples::default_project();
    for name in ["skyhook", "sh-add", "pdd"] {
        let m = Model::new(&p, p.variant(name).unwrap()).unwrap();
        let n = 3_000_000u64;
        let t = Instant::now();
        let mut acc = 0.0;
        for (spp,) in [(1000u64,), (737,)] {
            let mut s = Simulator::new(&m, 1e-4);
            let mut r = SineRoad::new(0.01, spp);
            for _ in 0..n {
                let (a, b, c) = r.advance();
                s.step(a, b, c);
                let q = s.sample(c);
                acc += q.z_ddot * q.z_ddot;
            }
        }
        let seq = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut s1 = Simulator::new(&m, 1e-4);
        let mut r1 = SineRoad::new(0.01, 1000);
        let mut s2 = Simulator::new(&m, 1e-4);
        let mut r2 = SineRoad::new(0.01, 737);
        let mut acc2 = 0.0;
        for _ in 0..n {
            let (a, b, c) = r1.advance();
            s1.step(a, b, c);
            let q = s1.sample(c);
            acc2 += q.z_ddot * q.z_ddot;
            let (a, b, c) = r2.advance();
            s2.step(a, b, c);
            let q = s2.sample(c);
            acc2 += q.z_ddot * q.z_ddot;
        }
        let lock = t.elapsed().as_secs_f64();
        println!(
            "{name}: sequential {:.1} ns/step, lockstep {:.1} ns/step ({acc:.3e} {acc2:.3e})",
            seq * 1e9 / (2 * n) as f64,
            lock * 1e9 / (2 * n) as f64
        );
    }
}
