//! Running a whole project: every analysis over every variant, in parallel where the work
//! is independent (frequencies, variants, sweep points), deterministic whatever the number
//! of threads (each job is sequential inside; results are put back in grid order).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::indexes::ratio;
use crate::analysis::{
    self, Check, FrPoint, Indexes, NoiseOutcome, SimError, TimeTest, TradeoffPoint, alg1,
};
use crate::project::{Project, ValidationIssue, validate};
use crate::sim::Model;

/// The analyses a run can include.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Analysis {
    /// Algorithm 1: sine sweep.
    Alg1,
    /// Algorithm 2: Welch on the random road.
    Alg2,
    /// Bump time test.
    Bump,
    /// Random-road time test (and the time indexes).
    Noise,
    /// Passive trade-off sweep.
    Tradeoff,
}

impl Analysis {
    pub const ALL: [Analysis; 5] = [
        Analysis::Alg1,
        Analysis::Alg2,
        Analysis::Bump,
        Analysis::Noise,
        Analysis::Tradeoff,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Analysis::Alg1 => "alg1",
            Analysis::Alg2 => "alg2",
            Analysis::Bump => "bump",
            Analysis::Noise => "noise",
            Analysis::Tradeoff => "tradeoff",
        }
    }

    pub fn from_id(id: &str) -> Option<Analysis> {
        Analysis::ALL.into_iter().find(|a| a.id() == id)
    }

    pub fn label(self) -> &'static str {
        match self {
            Analysis::Alg1 => "Algorithm 1 (sine sweep)",
            Analysis::Alg2 => "Algorithm 2 (white noise, Welch)",
            Analysis::Bump => "bump test",
            Analysis::Noise => "random-road test",
            Analysis::Tradeoff => "passive trade-off sweep",
        }
    }
}

/// Progress of a running analysis.
#[derive(Clone, Debug)]
pub struct Progress {
    pub analysis: Analysis,
    /// The variant (or sweep point) whose job just finished.
    pub item: String,
    pub done: usize,
    pub total: usize,
}

/// Everything computed for one variant.
#[derive(Clone, Debug, Default)]
pub struct VariantResults {
    pub alg1: Option<Vec<FrPoint>>,
    pub noise: Option<NoiseOutcome>,
    pub bump: Option<TimeTest>,
    pub indexes: Indexes,
    pub checks: Vec<Check>,
}

/// Results of a project run, variants in project order.
#[derive(Clone, Debug, Default)]
pub struct RunResults {
    pub variants: Vec<VariantResults>,
    pub tradeoff: Option<Vec<TradeoffPoint>>,
    /// Wall time of each analysis run, s.
    pub timings: Vec<(Analysis, f64)>,
    /// Index of the reference variant.
    pub reference: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the project is not valid:\n{}", .0.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<ValidationIssue>),
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// Validate and resolve every variant.
pub fn models(project: &Project) -> Result<Vec<Model>, RunError> {
    let issues = validate(project);
    if !issues.is_empty() {
        return Err(RunError::Invalid(issues));
    }
    project
        .variants
        .iter()
        .enumerate()
        .map(|(i, v)| {
            Model::new(project, v).map_err(|message| {
                RunError::Invalid(vec![ValidationIssue {
                    path: format!("variants[{i}].vehicle"),
                    message,
                }])
            })
        })
        .collect()
}

fn reference_index(project: &Project) -> Result<usize, RunError> {
    project
        .variants
        .iter()
        .position(|v| v.name == project.settings.reference)
        .ok_or_else(|| {
            RunError::Invalid(vec![ValidationIssue {
                path: "settings.reference".into(),
                message: format!(
                    "'{}' is not the name of a variant",
                    project.settings.reference
                ),
            }])
        })
}

// Parallel jobs are collected whole and their errors read in job order, so the error a
// failed run reports does not depend on the thread count.

/// Reports jobs finished of one analysis.
struct Counter<'a> {
    analysis: Analysis,
    done: AtomicUsize,
    total: usize,
    report: &'a (dyn Fn(&Progress) + Sync),
}

impl Counter<'_> {
    fn tick(&self, item: &str) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.report)(&Progress {
            analysis: self.analysis,
            item: item.to_string(),
            done,
            total: self.total,
        });
    }
}

/// Algorithm 1 of `models` over the project grid: one job per (variant, frequency), the
/// longest first.
pub fn run_alg1(
    project: &Project,
    models: &[&Model],
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<Vec<Vec<FrPoint>>, SimError> {
    let s = &project.settings;
    let grid = analysis::sine_grid(&s.sine_sweep);
    let mut jobs: Vec<(usize, usize)> = (0..models.len())
        .flat_map(|v| (0..grid.len()).map(move |f| (v, f)))
        .collect();
    jobs.sort_by_key(|&(v, f)| std::cmp::Reverse(alg1::cost_steps(models[v], s, grid[f])));
    let counter = Counter {
        analysis: Analysis::Alg1,
        done: AtomicUsize::new(0),
        total: jobs.len(),
        report,
    };
    let points = jobs
        .par_iter()
        .map(|&(v, f)| {
            let p = analysis::alg1_point(models[v], s, grid[f], cancel);
            counter.tick(&models[v].name);
            p.map(|p| (v, f, p))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = vec![Vec::with_capacity(grid.len()); models.len()];
    let mut sorted = points;
    sorted.sort_by_key(|&(v, f, _)| (v, f));
    for (v, _, p) in sorted {
        out[v].push(p);
    }
    Ok(out)
}

/// Run `analyses` on every variant of `project` (validated first).
pub fn run_project(
    project: &Project,
    analyses: &[Analysis],
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<RunResults, RunError> {
    let models = models(project)?;
    let reference = reference_index(project)?;
    let s = &project.settings;
    let want = |a: Analysis| analyses.contains(&a);
    let mut results = RunResults {
        variants: vec![VariantResults::default(); models.len()],
        reference,
        ..RunResults::default()
    };

    if want(Analysis::Alg1) {
        let t = Instant::now();
        let all: Vec<&Model> = models.iter().collect();
        for (r, curve) in results
            .variants
            .iter_mut()
            .zip(run_alg1(project, &all, report, cancel)?)
        {
            r.alg1 = Some(curve);
        }
        results
            .timings
            .push((Analysis::Alg1, t.elapsed().as_secs_f64()));
    }

    if want(Analysis::Tradeoff) {
        let t = Instant::now();
        // The curve is normalised by the reference variant's own Algorithm 1 energies.
        let ref_points = match &results.variants[reference].alg1 {
            Some(p) => p.clone(),
            None => run_alg1(project, &[&models[reference]], &|_| {}, cancel)?.remove(0),
        };
        let (ref_c, ref_rh) = analysis::frequency_energies(&ref_points, s);
        let vehicle = project
            .vehicle(&project.variants[reference].vehicle)
            .ok_or_else(|| RunError::Invalid(Vec::new()))?;
        let grid = analysis::tradeoff_grid(s);
        let counter = Counter {
            analysis: Analysis::Tradeoff,
            done: AtomicUsize::new(0),
            total: grid.len(),
            report,
        };
        let curve = grid
            .par_iter()
            .map(|&c| {
                let e = analysis::tradeoff_point(vehicle, c, s, cancel);
                counter.tick(&format!("c = {c:.0} N·s/m"));
                e.map(|(ec, erh)| TradeoffPoint {
                    c,
                    jt_comfort: ec / ref_c,
                    jt_roadholding: erh / ref_rh,
                })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        results.tradeoff = Some(curve);
        results
            .timings
            .push((Analysis::Tradeoff, t.elapsed().as_secs_f64()));
    }

    if want(Analysis::Noise) || want(Analysis::Alg2) {
        let t = Instant::now();
        let road = analysis::noise_road(s);
        let counter = Counter {
            analysis: Analysis::Noise,
            done: AtomicUsize::new(0),
            total: models.len(),
            report,
        };
        let outcomes = models
            .par_iter()
            .map(|m| {
                let o = analysis::noise_test(m, &road, s, cancel);
                counter.tick(&m.name);
                o
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        for (r, o) in results.variants.iter_mut().zip(outcomes) {
            r.noise = Some(o);
        }
        results
            .timings
            .push((Analysis::Noise, t.elapsed().as_secs_f64()));
    }

    if want(Analysis::Bump) {
        let t = Instant::now();
        let counter = Counter {
            analysis: Analysis::Bump,
            done: AtomicUsize::new(0),
            total: models.len(),
            report,
        };
        let tests = models
            .par_iter()
            .map(|m| {
                let o = analysis::bump_test(m, s, cancel);
                counter.tick(&m.name);
                o
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        for (r, o) in results.variants.iter_mut().zip(tests) {
            r.bump = Some(o);
        }
        results
            .timings
            .push((Analysis::Bump, t.elapsed().as_secs_f64()));
    }

    fill_indexes_and_checks(project, &mut results);
    Ok(results)
}

/// Indexes against the reference and the specification checks, from what was computed.
pub fn fill_indexes_and_checks(project: &Project, results: &mut RunResults) {
    let s = &project.settings;
    let energies = |r: &VariantResults| {
        let f = r.alg1.as_ref().map(|p| analysis::frequency_energies(p, s));
        let t = r.noise.as_ref().map(|n| (n.energy_zdd, n.energy_zdeft));
        (f, t)
    };
    let (ref_f, ref_t) = energies(&results.variants[results.reference]);
    for (i, r) in results.variants.iter_mut().enumerate() {
        let (f, t) = energies(r);
        r.indexes = Indexes {
            jt_comfort: ratio(f.map(|e| e.0), ref_f.map(|e| e.0)),
            jt_roadholding: ratio(f.map(|e| e.1), ref_f.map(|e| e.1)),
            j_comfort: ratio(t.map(|e| e.0), ref_t.map(|e| e.0)),
            j_roadholding: ratio(t.map(|e| e.1), ref_t.map(|e| e.1)),
        };
        let summaries: Vec<_> = [
            r.bump.as_ref().map(|b| &b.summary),
            r.noise.as_ref().map(|n| &n.test.summary),
        ]
        .into_iter()
        .flatten()
        .collect();
        r.checks = match project.vehicle(&project.variants[i].vehicle) {
            Some(v) => analysis::checks(v, s, r.alg1.as_deref(), &summaries),
            None => Vec::new(),
        };
    }
}

/// A stable 64-bit FNV-1a hash (the same on every run and build, unlike `DefaultHasher`
/// across Rust versions).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Hash of exactly the inputs that produce `analysis` of variant `variant_index`: its
/// vehicle (name excluded), damper and the settings the analysis reads. Renaming a variant
/// or changing another variant leaves the key unchanged. For `Tradeoff` the key is the
/// reference variant's.
pub fn cache_key(project: &Project, variant_index: usize, analysis: Analysis) -> u64 {
    let s = &project.settings;
    let index = match analysis {
        Analysis::Tradeoff => project
            .variants
            .iter()
            .position(|v| v.name == s.reference)
            .unwrap_or(variant_index),
        _ => variant_index,
    };
    let Some(variant) = project.variants.get(index) else {
        return 0;
    };
    let vehicle = project.vehicle(&variant.vehicle).map(|v| {
        let mut v = v.clone();
        v.name.clear();
        v.description.clear();
        v
    });
    let settings_part = match analysis {
        Analysis::Alg1 => serde_json::to_string(&(s.dt_s, &s.sine_sweep)),
        Analysis::Alg2 | Analysis::Noise => serde_json::to_string(&(s.dt_s, &s.noise)),
        Analysis::Bump => serde_json::to_string(&(s.dt_s, &s.bump)),
        Analysis::Tradeoff => serde_json::to_string(&(
            s.dt_s,
            &s.sine_sweep,
            &s.tradeoff,
            s.estimator,
            s.integrand,
            s.comfort_band_hz,
            s.roadholding_band_hz,
        )),
    };
    // For the trade-off this is the reference's damper: it normalises the curve.
    let damper = serde_json::to_string(&variant.damper).unwrap_or_default();
    let text = format!(
        "{}|{}|{}|{}",
        analysis.id(),
        serde_json::to_string(&vehicle).unwrap_or_default(),
        damper,
        settings_part.unwrap_or_default()
    );
    fnv1a(text.as_bytes())
}
