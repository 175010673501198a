//! The work estimate of a run (integration steps and output bytes) and its budget.

use crate::analysis;
use crate::pipeline::keys::all_points;
use crate::pipeline::keys::resolve;
use crate::project::Project;
use crate::sim::Model;
use serde::Serialize;

use super::keys::{reference_index, tradeoff_variant};
use super::kinds::Analysis;
use super::plan::Request;
use crate::analysis::bound::{self};

/// What a run would do, from the project alone: integration steps per analysis and the
/// bytes of the CSV files the command line writes. Computed before anything runs, so a
/// project above its budget is refused with the figures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WorkEstimate {
    pub alg1_steps: f64,
    pub tradeoff_steps: f64,
    /// Random-road test (also Algorithm 2), with the road's two generation passes.
    pub noise_steps: f64,
    pub bump_steps: f64,
    /// The ISO 8608 road tests.
    pub iso_steps: f64,
    /// The optimal bound at its typical iteration count, and its time-index plane.
    pub bound_steps: f64,
    /// The parameter studies' points.
    pub study_steps: f64,
    /// The damper loop tests.
    pub loops_steps: f64,
    /// An upper estimate of the CSV output, bytes.
    pub output_bytes: f64,
    /// Writing the time series' rows to CSV files, in Algorithm 1 steps (not in
    /// [`WorkEstimate::steps`]: only a run that writes files does it).
    pub write_steps: f64,
}

impl WorkEstimate {
    pub fn steps(&self) -> f64 {
        self.alg1_steps
            + self.tradeoff_steps
            + self.noise_steps
            + self.bump_steps
            + self.iso_steps
            + self.bound_steps
            + self.study_steps
            + self.loops_steps
    }

    /// "2.3e8 integration steps (Algorithm 1 2.0e8, …), about 120 MB of CSV".
    pub fn describe(&self) -> String {
        format!(
            "{:.2e} integration steps, each kind weighted by its cost against an Algorithm 1 \
             step (Algorithm 1 {:.2e}, trade-off {:.2e}, random road {:.2e}, bump {:.2e}, ISO \
             roads {:.2e}, optimal bound {:.2e}, studies {:.2e}, damper loops {:.2e}), at most \
             {:.0} MB of CSV output",
            self.steps(),
            self.alg1_steps,
            self.tradeoff_steps,
            self.noise_steps,
            self.bump_steps,
            self.iso_steps,
            self.bound_steps,
            self.study_steps,
            self.loops_steps,
            self.output_bytes / 1e6
        )
    }
}

/// Characters a CSV number takes at most (`-1.2345678901234567e-300` and a separator).
pub(crate) const CSV_NUMBER_BYTES: f64 = 25.0;

/// What a time test (the random road, the bump, an ISO road, a study point's time
/// indexes) adds to each of its steps — the ISO 2631-1 weighting, the streaming Welch
/// estimates, the summaries — in Algorithm 1 steps (benchmarks.md, "The work estimate").
pub const TIME_TEST_STEP_EXTRA: f64 = 7.0;

/// What one row of a time series written to a CSV file costs, in Algorithm 1 steps
/// (formatting ten numbers and the writes; benchmarks.md, "The work estimate").
pub const TIME_ROW_WRITTEN_COST: f64 = 65.0;

/// What one step of the optimal bound's passes costs, in Algorithm 1 steps (benchmarks.md,
/// "The work estimate").
pub const BOUND_STEP_COST: f64 = 1.0;

/// An Algorithm 1 step on the 2-core development machine, ns (what `check` turns an
/// estimate into a time with; benchmarks.md, "The work estimate").
pub const NS_PER_STEP: f64 = 6.0;

impl WorkEstimate {
    /// About how long the run takes on `threads` threads at the development machine's
    /// speed (the work divided evenly), s.
    pub fn seconds(&self, threads: usize, with_output: bool) -> f64 {
        let work = self.steps() + if with_output { self.write_steps } else { 0.0 };
        work * NS_PER_STEP * 1e-9 / threads.max(1) as f64
    }
}

/// The work of running `analyses` on every variant of `project` (variants whose model cannot
/// be built count nothing; the validation reports them).
pub fn estimate(project: &Project, analyses: &[Analysis]) -> WorkEstimate {
    estimate_request(project, &Request::all(project, analyses))
}

/// The work of `request` from scratch (results already stored are not subtracted).
pub fn estimate_request(project: &Project, request: &Request) -> WorkEstimate {
    let analyses = &request.analyses;
    let s = &project.settings;
    let want = |a: Analysis| analyses.contains(&a);
    let grid = analysis::sine_grid(&s.sine_sweep);
    let mut e = WorkEstimate::default();
    let row = |name: &str, numbers: f64| name.len() as f64 + 1.0 + numbers * CSV_NUMBER_BYTES;
    let dt = s.dt_s;
    let time_steps = |duration: f64| (duration / dt).round().max(0.0);
    let out_rows = |duration: f64| {
        (time_steps(duration) / analysis::timetest::decimation(dt) as f64).floor() + 1.0
    };
    let welch_len = (1.0 / (s.noise.welch_resolution_hz * dt)).round().max(8.0);
    let welch_bins = (s.noise.f_max_hz * welch_len * dt).floor();
    let alg1_steps = |m: &Model| -> f64 {
        grid.iter()
            .map(|&f| analysis::alg1::cost_steps(m, s, f) as f64)
            .sum()
    };
    for v in request
        .variants
        .iter()
        .filter_map(|&i| project.variants.get(i))
    {
        let Ok(m) = Model::new(project, v) else {
            continue;
        };
        if want(Analysis::Alg1) {
            e.alg1_steps += alg1_steps(&m);
            e.output_bytes += grid.len() as f64 * row(&v.name, 9.0);
        }
        // An MR damper's steps count their sub-steps.
        // A half car's time tests estimate both corners' spectra and summaries.
        let corners = if m.half.is_some() { 2.0 } else { 1.0 };
        let per_step = m.work_per_step(dt) + corners * TIME_TEST_STEP_EXTRA;
        if want(Analysis::Noise) || want(Analysis::Alg2) {
            e.noise_steps += time_steps(s.noise.duration_s) * per_step;
        }
        if want(Analysis::Alg2) {
            e.output_bytes += welch_bins * row(&v.name, 5.0);
        }
        if want(Analysis::Noise) {
            e.output_bytes += out_rows(s.noise.duration_s) * row(&v.name, 10.0);
            e.write_steps += out_rows(s.noise.duration_s) * TIME_ROW_WRITTEN_COST;
            e.output_bytes += welch_bins * row(&v.name, 6.0); // psd.csv
        }
        if want(Analysis::Iso) {
            for t in &s.iso_tests {
                e.iso_steps += time_steps(t.duration_s) * per_step;
                e.output_bytes += out_rows(t.duration_s) * row(&v.name, 10.0);
                e.write_steps += out_rows(t.duration_s) * TIME_ROW_WRITTEN_COST;
                e.output_bytes += welch_bins * row(&v.name, 6.0) + row(&v.name, 20.0);
            }
        }
        if want(Analysis::Bump) {
            e.bump_steps += time_steps(s.bump.duration_s) * per_step;
            e.output_bytes += out_rows(s.bump.duration_s) * row(&v.name, 10.0);
            e.write_steps += out_rows(s.bump.duration_s) * TIME_ROW_WRITTEN_COST;
        }
        if want(Analysis::Loops) {
            e.loops_steps +=
                crate::mr::loops_cost_steps(&v.damper, s.loops.f_hz, s.loops.amplitude_m);
            e.output_bytes += 4.0 * crate::mr::LOOP_POINTS as f64 * row(&v.name, 5.0);
        }
        e.output_bytes += row(&v.name, 40.0); // variants, indexes, summary rows
    }
    if e.noise_steps > 0.0 && s.noise.iso_road.is_none() {
        // The shaped road is generated once to find its scale.
        e.noise_steps += time_steps(s.noise.duration_s) * (1.0 + TIME_TEST_STEP_EXTRA);
    }
    // The sweep is normalised by the reference's Algorithm 1, run for it when Algorithm 1
    // itself is not.
    if request.tradeoff
        && !want(Analysis::Alg1)
        && let Some(v) = reference_index(project).and_then(|i| project.variants.get(i))
        && let Ok(m) = Model::new(project, v)
    {
        e.tradeoff_steps += alg1_steps(&m);
    }
    if request.tradeoff
        && let Some(v) = tradeoff_variant(project).and_then(|i| project.variants.get(i))
        && let Some(vehicle) = project.vehicle(&v.vehicle)
    {
        let m = Model::passive_on(
            "trade-off",
            vehicle,
            s.tradeoff.c_low,
            super::keys::tradeoff_rear_ratio(v),
        );
        e.tradeoff_steps += s.tradeoff.points as f64 * alg1_steps(&m);
        e.output_bytes += s.tradeoff.points as f64 * row("", 3.0);
    }
    if want(Analysis::Bound) && s.optimal_bound.is_some() {
        e.bound_steps += estimate_bound(project);
        let rows = (s.tradeoff.points + project.variants.len() + 202) as f64;
        e.output_bytes += rows * row("", 10.0);
    }
    if want(Analysis::Study) && !project.studies.is_empty() {
        e.study_steps += estimate_studies(project);
        let points: usize = project.studies.iter().map(|st| st.len()).sum();
        e.output_bytes += points as f64 * row(&"x".repeat(MAX_STUDY_ROW_NAME), 10.0);
    }
    e
}

/// Characters of the names in a `study.csv` row, for the output estimate.
pub(crate) const MAX_STUDY_ROW_NAME: usize = 200;

/// The budget that applies to `project`: its own `settings.budget`, else the default.
pub fn budget_of(project: &Project) -> crate::project::WorkBudget {
    project.settings.budget.unwrap_or_default()
}

/// `Err` naming the estimate and the limit when `e` exceeds `budget` (the output only when
/// `with_output`: the window writes no CSV unless asked).
pub fn check_budget(
    e: &WorkEstimate,
    budget: &crate::project::WorkBudget,
    with_output: bool,
) -> Result<(), String> {
    if e.steps() > budget.max_steps {
        return Err(format!(
            "the run would take {:.2e} integration steps ({}), above the budget of {:.2e}; \
             shorten the tests, coarsen the grid or dt_s, or raise the budget knowingly \
             (settings.budget.max_steps, or --max-steps on the command line)",
            e.steps(),
            e.describe(),
            budget.max_steps
        ));
    }
    if with_output && e.output_bytes > budget.max_output_mb * 1e6 {
        return Err(format!(
            "the run would write up to {:.0} MB of CSV ({}), above the budget of {:.0} MB; \
             shorten the time tests, run fewer analyses (--only) or raise the budget \
             knowingly (settings.budget.max_output_mb, or --max-output-mb)",
            e.output_bytes / 1e6,
            e.describe(),
            budget.max_output_mb
        ));
    }
    Ok(())
}

/// The integration steps of the plane and the bound (the bound at its typical iteration
/// count, each of its pass steps weighted by [`BOUND_STEP_COST`]).
pub(super) fn estimate_bound(project: &Project) -> f64 {
    let Some(r) = resolve(project) else {
        return 0.0;
    };
    let options = r.options();
    // An MR variant's steps count their sub-steps.
    let variant_steps: f64 = project
        .variants
        .iter()
        .map(|v| Model::new(project, v).map_or(1.0, |m| m.work_per_step(project.settings.dt_s)))
        .sum();
    let plane_points = project.settings.tradeoff.points as f64 + variant_steps;
    let weights = bound::weights(r.settings.frontier_points).len();
    // The plane's points are plain simulations summed; the bound at its typical iterations.
    r.steps as f64 * plane_points
        + weights as f64 * bound::expected_steps(r.steps, &options) * BOUND_STEP_COST
}

/// The integration steps of every study point (the reference's own results are counted
/// with the variants).
pub(super) fn estimate_studies(project: &Project) -> f64 {
    let s = &project.settings;
    let grid = analysis::sine_grid(&s.sine_sweep);
    let time_steps = (s.noise.duration_s / s.dt_s).round().max(0.0);
    let mut steps = 0.0;
    for (k, pts) in all_points(project) {
        let time = project.studies[k].time_indexes;
        for p in &pts {
            let Ok(m) = Model::on_vehicle(&p.variant, &p.vehicle) else {
                continue;
            };
            steps += grid
                .iter()
                .map(|&f| analysis::alg1::cost_steps(&m, s, f) as f64)
                .sum::<f64>();
            if time {
                let corners = if m.half.is_some() { 2.0 } else { 1.0 };
                steps += time_steps * (m.work_per_step(s.dt_s) + corners * TIME_TEST_STEP_EXTRA);
            }
        }
    }
    steps
}
