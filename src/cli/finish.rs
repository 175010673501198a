//! The end of a run shared by `run` and `merge`: progress lines, the finiteness check, the
//! tables and time series written through the output folder, `timings.json` and
//! `run.json` (last).

use std::path::Path;
use std::time::Instant;

use suspension_engine::analysis::alg1;
use suspension_engine::output;
use suspension_engine::pipeline::{Analysis, ResultKind, RunResults, WorkEstimate};
use suspension_engine::project::{self, Project};
use suspension_engine::runner::{Progress, RunError};

use crate::cli::console::tell;
use crate::cli::load::{EXIT_FAILURE, EXIT_OK, bad_input};
use crate::cli::outdir::OutDir;

/// "   alg1: 120 jobs done (0.76 s since start)" on stderr.
pub(crate) fn report_done(p: &Progress, started: Instant) {
    tell!(
        "{:>8}: {} jobs done ({:.2} s since start)",
        p.analysis.id(),
        p.total,
        started.elapsed().as_secs_f64()
    );
}

/// The message and exit status of a run that failed (`origin` names the project).
pub(crate) fn run_failed(origin: &str, e: RunError) -> i32 {
    match e {
        RunError::Invalid(issues) => {
            let list: Vec<String> = issues.iter().map(|i| format!("  {i}")).collect();
            bad_input(&format!("{origin}:\n{}", list.join("\n")))
        }
        e => {
            tell!("error: {origin}: {e}");
            EXIT_FAILURE
        }
    }
}

/// `Err(exit status)`, with the message, when a result to be written is not finite.
pub(crate) fn check_finite(
    project: &Project,
    results: &RunResults,
    origin: &str,
) -> Result<(), i32> {
    match results.first_non_finite(project) {
        Some(what) => {
            tell!("error: {origin}: {what} is not a finite number; nothing was written");
            Err(EXIT_FAILURE)
        }
        None => Ok(()),
    }
}

/// The time-series files a run of `analyses` writes (`output::FILES`): result kind and file
/// name, in project order.
pub(crate) fn series_files(project: &Project, analyses: &[Analysis]) -> Vec<(ResultKind, String)> {
    output::series_written(project, analyses)
        .into_iter()
        .map(|s| (s.kind(), s.file_name()))
        .collect()
}

/// A run's results, complete, to be written (by `run` or by `merge`).
pub(crate) struct Finished<'a> {
    pub project: &'a Project,
    pub analyses: &'a [Analysis],
    pub results: &'a RunResults,
    pub estimate: &'a WorkEstimate,
    /// The time-series files ([`series_files`]).
    pub series: &'a [(ResultKind, String)],
}

/// Write a complete run into `out` and put it in place: the time series (`join` writes one
/// into the path given), the tables, `timings.json` and `run.json` (last). Every byte but
/// `timings.json`'s depends on the results alone. Prints the closing line; the exit status.
pub(crate) fn finish(
    out: OutDir,
    run: &Finished,
    join: &dyn Fn(ResultKind, &Path) -> Result<(), String>,
    timings: serde_json::Map<String, serde_json::Value>,
    shown: &Path,
    started: Instant,
) -> i32 {
    let written = (|| {
        for (kind, name) in run.series {
            join(*kind, &out.staging().join(name))?;
        }
        let tables = write_outputs(&out, run)?;
        let n = tables.len();
        // The total with the writing of the tables.
        let mut timings = timings;
        timings.insert(
            "total_wall_time_s".into(),
            started.elapsed().as_secs_f64().into(),
        );
        timings.insert(
            "peak_memory_mb".into(),
            crate::cli::bench::peak_memory_mb().into(),
        );
        let timings = serde_json::to_string_pretty(&timings).unwrap_or_default() + "\n";
        out.write("timings.json", timings.as_bytes())?;
        let written = run.series.iter().map(|s| s.1.as_str()).chain(tables);
        let json = run_json(run.project, run.analyses, run.estimate, written);
        out.write("run.json", json.as_bytes())?;
        out.commit()?;
        Ok::<usize, String>(n + 2 + run.series.len())
    })();
    match written {
        Ok(n) => {
            tell!(
                "wrote {n} files to {} in {:.2} s",
                shown.display(),
                started.elapsed().as_secs_f64()
            );
            EXIT_OK
        }
        Err(e) => {
            tell!("error: {e}");
            EXIT_FAILURE
        }
    }
}

/// The tables into the staging folder. Returns their names.
fn write_outputs(out: &OutDir, run: &Finished) -> Result<Vec<&'static str>, String> {
    let files = output::tables_written(run.project, run.analyses, run.results);
    for (name, body) in &files {
        let body = body.as_ref().map_err(|e| format!("{name}: {e}"))?;
        out.write(name, body.as_bytes())?;
    }
    Ok(files.into_iter().map(|f| f.0).collect())
}

/// A stable hash of the project as it ran (its canonical RON text, the run's budget in
/// its settings), 16 hex digits.
pub(crate) fn project_hash(project_text: &str) -> String {
    format!(
        "{:016x}",
        suspension_engine::pipeline::keys::fnv1a(project_text.as_bytes())
    )
}

/// `run.json`: what ran, with what, and the columns of every CSV file `written` (unit and
/// meaning, `output::columns_of`); the same bytes for the same project and analyses on any
/// machine, whether run whole or merged from shards.
fn run_json<'a>(
    project: &Project,
    analyses: &[Analysis],
    estimate: &WorkEstimate,
    written: impl IntoIterator<Item = &'a str>,
) -> String {
    let grid = suspension_engine::analysis::sine_grid(&project.settings.sine_sweep);
    let value = serde_json::json!({
        "program": "suspension-workbench",
        "version": env!("CARGO_PKG_VERSION"),
        "complete": true,
        "project_name": project.name,
        "project_hash": project_hash(&project::to_ron_string(project)),
        // The bound runs only when the project asks for it.
        "analyses": analyses
            .iter()
            .filter(|a| **a != Analysis::Bound || project.settings.optimal_bound.is_some())
            .filter(|a| **a != Analysis::Study || !project.studies.is_empty())
            .map(|a| a.id())
            .collect::<Vec<_>>(),
        "variants": project.variants.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
        "reference": project.settings.reference,
        "settings": project.settings,
        "sine_grid_hz": grid,
        "steps_per_period_exact_lti": alg1::EXACT_STEPS_PER_PERIOD,
        "work_estimate": estimate,
        "numbers": output::NUMBERS_NOTE,
        "columns": output::columns_json(written),
    });
    serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
}

/// What `timings.json` holds of every run, merge or shard: the thread count, the wall time
/// of each analysis (when its last job finished, s since the start), the total wall time
/// and the peak memory.
pub(crate) fn timings_json(
    started: Instant,
    analyses: &[(Analysis, f64)],
) -> serde_json::Map<String, serde_json::Value> {
    let wall: serde_json::Map<String, serde_json::Value> = analyses
        .iter()
        .map(|(a, t)| (a.id().to_string(), serde_json::json!(t)))
        .collect();
    let value = serde_json::json!({
        "program": "suspension-workbench",
        "version": env!("CARGO_PKG_VERSION"),
        "threads": rayon::current_num_threads(),
        "wall_time_s": wall,
        "total_wall_time_s": started.elapsed().as_secs_f64(),
        "peak_memory_mb": crate::cli::bench::peak_memory_mb(),
    });
    match value {
        serde_json::Value::Object(m) => m,
        _ => serde_json::Map::new(),
    }
}
