//! Running a whole project: every analysis over every variant, in parallel where the work
//! is independent (frequencies, variants, sweep points), deterministic whatever the number
//! of threads (each job is sequential inside; results are put back in grid order).

use crate::pipeline::Analysis;
use crate::pipeline::RunResults;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::analysis::{self, FrPoint, Recording, SampleSink, alg1};
use crate::pipeline::{self, Job, JobError, JobOutput, Request, ResultStore, Roads, Work};
use crate::project::{Project, ValidationIssue};
use crate::sim::Model;
use crate::sim::SimError;
use crate::validation::validate;

/// Progress of a running analysis.
#[derive(Clone, Debug)]
pub struct Progress {
    pub analysis: Analysis,
    /// The variant (or sweep point) whose job just finished.
    pub item: String,
    pub done: usize,
    pub total: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the project is not valid:\n{}", .0.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<ValidationIssue>),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Job(#[from] JobError),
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
                RunError::Invalid(vec![ValidationIssue::new(
                    format!("variants[{i}].vehicle"),
                    message,
                )])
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
            RunError::Invalid(vec![ValidationIssue::new(
                "settings.reference",
                format!(
                    "'{}' is not the name of a variant",
                    project.settings.reference
                ),
            )])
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
    // One task per job (`with_max_len(1)`): rayon otherwise hands each thread a contiguous
    // run of the list and the longest jobs, first in it, would share one thread.
    let points = jobs
        .par_iter()
        .with_max_len(1)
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

/// Run `analyses` on every variant of `project` (validated first): the engine's plan, its
/// jobs on rayon one analysis after the other (longest first, for load balance), then the
/// assembly. Errors are read in job order, so the error a failed run reports does not
/// depend on the thread count.
pub fn run_project(
    project: &Project,
    analyses: &[Analysis],
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<RunResults, RunError> {
    run_project_to(project, analyses, None, report, cancel)
}

/// Makes the sink a time-test job streams its samples to (the command line's CSV part
/// files); `None`: the samples are not wanted; `Err` stops the run.
pub(crate) type SinkFor<'a> =
    &'a (dyn Fn(&Job) -> Result<Option<Box<dyn SampleSink + Send>>, String> + Sync);

/// [`run_project`] with the time series streamed to `sink_for` when given (and then not
/// kept in memory). Refuses a project whose work estimate exceeds its budget.
pub fn run_project_to(
    project: &Project,
    analyses: &[Analysis],
    sink_for: Option<SinkFor>,
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<RunResults, RunError> {
    let (mut store, part) = run_jobs(project, analyses, &|_| true, sink_for, report, cancel)?;
    for o in part.outputs {
        store.insert(o);
    }
    let mut results = pipeline::assemble(project, &store);
    results.timings = part.timings;
    Ok(results)
}

/// What a run of some of a plan's jobs produced.
#[derive(Debug, Default)]
pub struct PartRun {
    /// The outputs of the jobs run, in the order they started.
    pub outputs: Vec<JobOutput>,
    /// When each analysis's last job finished, s since the start (they run together).
    pub timings: Vec<(Analysis, f64)>,
}

/// Plan `project` as [`run_project_to`] does and run only the jobs `select` keeps (a shard
/// of the run, see `shard`): their outputs, not assembled.
pub fn run_part_to(
    project: &Project,
    analyses: &[Analysis],
    select: &(dyn Fn(&Job) -> bool + Sync),
    sink_for: Option<SinkFor>,
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<PartRun, RunError> {
    run_jobs(project, analyses, select, sink_for, report, cancel).map(|(_, part)| part)
}

/// Validate, check the budget, plan into a fresh store and run the selected jobs of the
/// plan: the store as planned (nothing inserted) and the outputs.
fn run_jobs(
    project: &Project,
    analyses: &[Analysis],
    select: &(dyn Fn(&Job) -> bool + Sync),
    sink_for: Option<SinkFor>,
    report: &(dyn Fn(&Progress) + Sync),
    cancel: &AtomicBool,
) -> Result<(ResultStore, PartRun), RunError> {
    models(project)?;
    reference_index(project)?;
    let estimate = pipeline::estimate(project, analyses);
    pipeline::check_budget(&estimate, &pipeline::budget_of(project), false)
        .map_err(|m| RunError::Invalid(vec![ValidationIssue::new("settings.budget", m)]))?;
    let mut store = ResultStore::default();
    let plan = pipeline::plan(project, &Request::all(project, analyses), &mut store);
    if let Some(p) = plan.problems.first() {
        return Err(RunError::Invalid(vec![ValidationIssue::new(
            "variants",
            p.clone(),
        )]));
    }
    let roads = Roads::default();
    // One pool for every job, the longest first, so that no analysis waits for the tail
    // of another. A time test that streams its rows to a file costs about twice its steps.
    let weight = |j: &Job| match (&j.work, sink_for.is_some()) {
        (Work::Noise { .. } | Work::Bump { .. } | Work::Iso { .. }, true) => 2.0 * j.cost_steps,
        _ => j.cost_steps,
    };
    let mut jobs: Vec<&Job> = plan.jobs.iter().filter(|j| select(j)).collect();
    jobs.sort_by(|a, b| weight(b).total_cmp(&weight(a)));
    let groups: Vec<Analysis> = Analysis::ALL
        .into_iter()
        .filter(|g| jobs.iter().any(|j| j.group == *g))
        .collect();
    let started = Instant::now();
    let counters: Vec<(Counter, std::sync::Mutex<f64>)> = groups
        .iter()
        .map(|&g| {
            let counter = Counter {
                analysis: g,
                done: AtomicUsize::new(0),
                total: jobs.iter().filter(|j| j.group == g).count(),
                report,
            };
            (counter, std::sync::Mutex::new(0.0))
        })
        .collect();
    // The threads take the jobs one by one in the list's order (the longest first), so the
    // longest jobs are spread over every thread and a time series is complete, and joined,
    // while the short jobs still run (a split of the list would give one thread the
    // longest jobs one after another).
    let mut outputs = jobs
        .iter()
        .enumerate()
        .par_bridge()
        .map(|(i, j)| {
            let o = match (sink_for, &j.work) {
                (Some(make), Work::Noise { .. } | Work::Bump { .. } | Work::Iso { .. }) => {
                    match make(j) {
                        Ok(mut sink) => {
                            let rec = Recording {
                                keep: false,
                                sink: sink.as_deref_mut().map(|s| s as &mut dyn SampleSink),
                            };
                            j.run_recording(&roads, rec, cancel)
                        }
                        Err(message) => Err(JobError {
                            what: j.label(),
                            error: SimError::Output(message),
                        }),
                    }
                }
                _ => j.run(&roads, cancel),
            };
            if let Some((c, finished)) = counters.iter().find(|(c, _)| c.analysis == j.group) {
                c.tick(j.variant.as_deref().unwrap_or("passive sweep"));
                let t = started.elapsed().as_secs_f64();
                let mut f = finished.lock().unwrap_or_else(|e| e.into_inner());
                *f = f.max(t);
            }
            (i, o)
        })
        .collect::<Vec<_>>();
    // A cancelled bound group returns the weights it finished: a run cancelled while only
    // such jobs were left is cancelled all the same.
    if cancel.load(Ordering::Relaxed) {
        return Err(RunError::Sim(SimError::Cancelled));
    }
    outputs.sort_unstable_by_key(|o| o.0);
    let outputs = outputs
        .into_iter()
        .map(|o| o.1)
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| match e.error {
            SimError::Cancelled => RunError::Sim(SimError::Cancelled),
            _ => RunError::Job(e),
        })?;
    // When each analysis's last job finished, s since the start (they run together).
    let timings = counters
        .iter()
        .map(|(c, f)| (c.analysis, *f.lock().unwrap_or_else(|e| e.into_inner())))
        .collect();
    Ok((store, PartRun { outputs, timings }))
}
