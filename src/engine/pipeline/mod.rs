//! The run pipeline, shared by the command line and the window.
//!
//! A run is planned as small jobs (one Algorithm 1 frequency of one variant, one time test,
//! one passive damping of the trade-off sweep). Each job is a pure function of its inputs,
//! carries the cache key of the result it contributes to and its work estimate in
//! integration steps. Job outputs are collected in a [`ResultStore`];
//! [`assemble`](fn@assemble) turns the store into everything derived — indexes against the
//! reference, checks, the trade-off curve with its landmarks — and `output` renders that as
//! CSV. The command line runs the
//! jobs of a plan on rayon and assembles once; the window schedules the same jobs on its
//! worker pool and assembles whenever outputs arrive. Neither computes an index, a ratio or
//! a landmark of its own.
//!
//! One file per role, each using only the ones before it: [`kinds`] (analyses and result
//! kinds), [`keys`] (result keys: the hash of exactly the inputs of a result), [`roads`]
//! (the generated roads a run shares), [`jobs`] (what a job computes and outputs),
//! [`store`] (outputs collected by key), [`plan`](mod@plan) (the jobs a request needs),
//! [`budget`] (the work estimate), [`results`] and [`assemble`](mod@assemble) (everything
//! derived). The optimal bound and the parameter studies have their part in each role.

pub mod assemble;
pub mod budget;
pub mod jobs;
pub mod keys;
pub mod kinds;
pub mod plan;
pub mod results;
pub mod roads;
pub mod store;

pub use assemble::assemble;
pub use budget::{WorkEstimate, budget_of, check_budget, estimate, estimate_request};
pub use jobs::{Job, JobError, JobOutput, Output, PlanePoint, Work};
pub use keys::{
    Resolved, ResultKey, bound_key, bound_variant, fnv1a, key_of, plane_key, reference_index,
    resolve as resolve_bound, tradeoff_key, variant_hash, variant_key, weight_slot,
};
pub use kinds::{Analysis, PER_VARIANT, ResultKind, RoadOf, variant_kinds};
pub use plan::{Plan, Request, coarse_to_fine, plan};
pub use results::{
    AxleIndexes, Landmark, RoadTest, RunResults, StudyPointResult, StudyResults, TimePlane,
    TradeoffCurve, VariantResults,
};
pub use roads::Roads;
pub use store::{BoundSet, Curve, PlaneSet, ResultStore, Sweep};

#[cfg(test)]
mod tests {
    use super::*;

    use std::sync::Arc;

    use crate::analysis::{FrPoint, NoiseOutcome, TimeTest};

    use crate::project::{Damper, Project};

    use crate::project::examples::default_project;

    fn fake_point(f_hz: f64, g: f64) -> FrPoint {
        FrPoint {
            f_hz,
            variance_gain: [g; 4],
            first_harmonic: [g; 4],
            phase_rad: [0.0; 4],
        }
    }

    /// Fill the Algorithm 1 curve of variant `i` with made-up points (`n` of them).
    fn fill(store: &mut ResultStore, p: &Project, i: usize, n: usize, g: f64) -> ResultKey {
        let request = Request {
            variants: vec![i],
            analyses: vec![Analysis::Alg1],
            tradeoff: false,
        };
        let jobs = plan(p, &request, store).jobs;
        let key = jobs[0].key;
        for j in jobs.iter().take(n) {
            let Work::Alg1Point { slot, f_hz, .. } = j.work else {
                panic!("Algorithm 1 job expected")
            };
            store.insert(JobOutput {
                key,
                variant: j.variant.clone(),
                output: Output::Alg1Point {
                    slot,
                    point: fake_point(f_hz, g),
                    half: None,
                },
            });
        }
        key
    }

    #[test]
    fn a_cancelled_curve_gives_way_to_the_last_complete_one() {
        let mut p = default_project();
        p.settings.sine_sweep.points = 12;
        let mut store = ResultStore::default();
        fill(&mut store, &p, 3, 12, 2.0);
        let old = assemble(&p, &store);
        assert!(old.variants[3].alg1_complete);
        // An edit, and its run gets as far as the coarse pass and some more.
        if let Damper::SemiActive { c_max, .. } = &mut p.variants[3].damper {
            *c_max += 100.0;
        }
        let key = fill(&mut store, &p, 3, 5, 3.0);
        let running = assemble(&p, &store);
        let r = &running.variants[3];
        assert!(
            !r.alg1_stale && !r.alg1_complete,
            "the new curve is drawn while it runs"
        );
        assert_eq!(r.alg1.as_ref().map(Vec::len), Some(5));
        // Cancelled: the old complete curve is drawn again, marked stale.
        store.abandon(key);
        let after = assemble(&p, &store);
        let r = &after.variants[3];
        assert!(r.alg1_stale);
        assert_eq!(r.alg1.as_ref().map(Vec::len), Some(12));
        assert!(r.alg1.iter().flatten().all(|q| q.variance_gain[0] == 2.0));
    }

    #[test]
    fn iso_results_follow_their_test_not_its_place_in_the_list() {
        use crate::project::{IsoTest, RoadClass};
        let mut p = default_project();
        let test = |name: &str, class| IsoTest {
            name: name.into(),
            road: crate::project::IsoRoad {
                class,
                ..Default::default()
            },
            ..IsoTest::default()
        };
        p.settings.iso_tests = vec![test("a", RoadClass::A), test("d", RoadClass::D)];
        let mut store = ResultStore::default();
        let request = Request {
            variants: vec![0],
            analyses: vec![Analysis::Iso],
            tradeoff: false,
        };
        let jobs = plan(&p, &request, &mut store).jobs;
        assert_eq!(jobs.len(), 2);
        // Fake outcomes told apart by their energy.
        for (k, j) in jobs.iter().enumerate() {
            let mut o = (*fake_outcome()).clone();
            o.energy_zdd = k as f64 + 1.0;
            store.insert(JobOutput {
                key: j.key,
                variant: j.variant.clone(),
                output: Output::Iso {
                    test: p.settings.iso_tests[k].name.as_str().into(),
                    outcome: Arc::new(o),
                },
            });
        }
        // Remove the first test: the second keeps its result, as current, with no job.
        p.settings.iso_tests.remove(0);
        assert!(plan(&p, &request, &mut store).jobs.is_empty());
        let r = assemble(&p, &store);
        let (o, stale) = r.variants[0].iso[0].as_ref().expect("class D result");
        assert!(!stale);
        assert_eq!(o.energy_zdd, 2.0);
        // A changed road is not shown another test's result as its stale one.
        p.settings.iso_tests[0].road.speed_m_s = 30.0;
        let r = assemble(&p, &store);
        let (o, stale) = r.variants[0].iso[0].as_ref().expect("a stale view");
        assert!(*stale);
        assert_eq!(o.energy_zdd, 2.0, "the stale view is the same test's");
    }

    fn fake_outcome() -> Arc<NoiseOutcome> {
        let s = crate::analysis::TimeSummary {
            peak: [0.0; 5],
            rms: [0.0; 5],
            window_s: 1.0,
            min_fn_n: 1.0,
            lift_off_s: 0.0,
            end_stop_s: 0.0,
            zdef_min_m: 0.0,
            zdef_max_m: 0.0,
            run_s: 1.0,
            comfort: crate::analysis::weighting::ComfortMeter::new(1e-3).finish(),
            tire_load_rms_ratio: 0.0,
            low_load_s: 0.0,
            pitch: None,
        };
        Arc::new(NoiseOutcome {
            test: TimeTest {
                series: Default::default(),
                summary: s,
                other: None,
                corner: None,
            },
            alg2: Default::default(),
            psd: Default::default(),
            energy_zdd: 0.0,
            energy_wzdd: 0.0,
            energy_zdeft: 0.0,
            other: None,
        })
    }

    #[test]
    fn the_random_road_on_an_iso_profile_ignores_the_shaped_noise_settings() {
        let mut p = default_project();
        p.settings.noise.iso_road = Some(crate::project::IsoRoad::default());
        let key = |p: &Project| variant_key(p, 0, ResultKind::Noise);
        let before = key(&p);
        p.settings.noise.rms_m *= 2.0;
        p.settings.noise.corner_hz *= 2.0;
        p.settings.noise.seed += 1;
        assert_eq!(key(&p), before);
        p.settings.noise.skip_s += 1.0;
        assert_ne!(key(&p), before);
    }

    #[test]
    fn the_sweep_does_not_simulate_a_reference_left_out_of_the_request() {
        let p = default_project();
        let r = reference_index(&p).expect("reference");
        let mut store = ResultStore::default();
        let request = Request {
            variants: (0..p.variants.len()).filter(|i| *i != r).collect(),
            analyses: vec![Analysis::Alg1],
            tradeoff: true,
        };
        let plan = plan(&p, &request, &mut store);
        let reference = p.variants[r].name.as_str();
        assert!(
            plan.jobs
                .iter()
                .all(|j| j.variant.as_deref() != Some(reference))
        );
        assert!(plan.jobs.iter().any(|j| j.group == Analysis::Tradeoff));
    }

    #[test]
    fn plans_run_coarse_points_first_and_skip_what_the_store_has() {
        let mut p = default_project();
        p.settings.sine_sweep.points = 10;
        let mut store = ResultStore::default();
        let request = Request::all(&p, &[Analysis::Alg1]);
        let jobs = plan(&p, &request, &mut store).jobs;
        let slots: Vec<usize> = jobs
            .iter()
            .filter(|j| j.variant.as_deref() == Some(p.variants[0].name.as_str()))
            .map(|j| match j.work {
                Work::Alg1Point { slot, .. } => slot,
                _ => usize::MAX,
            })
            .collect();
        assert_eq!(slots, [0, 4, 8, 1, 2, 3, 5, 6, 7, 9]);
        fill(&mut store, &p, 0, 10, 1.0);
        let again = plan(&p, &request, &mut store).jobs;
        assert!(
            again
                .iter()
                .all(|j| j.variant.as_deref() != Some(p.variants[0].name.as_str()))
        );
        assert_eq!(again.len(), jobs.len() - 10);
    }
}
