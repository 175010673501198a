//! The headless command line: `run` (also one shard of a run: `run --shard K/N`), `merge`
//! (the shards into the files of a whole run, see [`crate::shard`]), `report` (a run written
//! as one HTML file, see [`crate::report`]), `check` and `bench` (arguments parsed by `clap`).
//!
//! Exit status: 0 on success, 2 for bad input (the message goes to stderr and nothing is
//! written), 1 for a failure during the run.
//!
//! Output to a closed pipe (`run … 2>&1 | head -1`) is dropped: the run goes on and its files
//! are still written.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use crate::analysis::alg1;
use crate::outdir::{OutDir, PartFiles};
use crate::output;
use crate::pipeline::{self, ResultKind, WorkEstimate};
use crate::project::limits::{MAX_BUDGET_OUTPUT_MB, MAX_BUDGET_STEPS};
use crate::project::{self, Project, WorkBudget};
use crate::runner::{self, Analysis, Progress, RunError, RunResults};

pub(crate) const EXIT_OK: i32 = 0;
pub(crate) const EXIT_FAILURE: i32 = 1;
pub(crate) const EXIT_BAD_INPUT: i32 = 2;

use crate::console::{say, tell};

#[derive(Parser, Debug)]
#[command(
    name = "suspension-workbench",
    version,
    about = "Passive and semi-active quarter-car suspension evaluation",
    long_about = "Passive and semi-active quarter-car suspension evaluation.\n\n\
        Without a command it opens the workbench window (on the default project, or on \
        PROJECT.ron when that is the only argument).",
    after_help = "exit status: 0 success, 2 bad input (nothing written), 1 failure during the run"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a project headless and write its CSV files (and run.json, last) to DIR.
    Run(RunArgs),
    /// Assemble the folders of `run --shard 1/N` … `N/N` into the files one run writes.
    Merge(MergeArgs),
    /// Run a project as `run` does and write one self-contained HTML report of it (figures,
    /// tables, settings) to FILE.
    Report(ReportArgs),
    /// Validate a project and print what `run` would do, with its work estimate.
    Check(CheckArgs),
    /// Run a project headless and write every figure of it (SVG, PDF or PNG) to DIR.
    Figures(FiguresArgs),
    /// Measure the engine's hot paths.
    Bench {
        /// Smaller problem sizes (a few seconds).
        #[arg(long)]
        quick: bool,
        /// Only the integrator figures (RK4 steps per second of every stepping path).
        #[arg(long)]
        rk4: bool,
        /// Only the optimal bound's figures (passes, one bound, the frontier of 11 weights).
        #[arg(long)]
        bound: bool,
        /// Only the parameter study's figures (50 points of a semi-active law).
        #[arg(long)]
        study: bool,
        /// Only the MR dampers' figures (RK4 steps and Algorithm 1 against the ideal damper).
        #[arg(long)]
        mr: bool,
        /// Only the print figures' timings (build and SVG, PDF, PNG of every figure).
        #[arg(long)]
        figures: bool,
    },
}

#[derive(Args, Debug)]
struct Selection {
    /// Analyses to run (comma-separated): alg1, alg2, bump, noise, tradeoff, iso, bound,
    /// study. Default: all (the bound and the studies when the project has them).
    #[arg(long, value_delimiter = ',', value_parser = parse_analysis)]
    only: Vec<Analysis>,
    /// Raise (or lower) the work budget: most integration steps of the whole run.
    #[arg(long, value_name = "STEPS", value_parser = parse_steps)]
    max_steps: Option<f64>,
    /// Raise (or lower) the output budget: most megabytes of CSV the run writes.
    #[arg(long, value_name = "MB", value_parser = parse_mb)]
    max_output_mb: Option<f64>,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// The project file (RON).
    project: PathBuf,
    /// Output folder; created if missing, replaced as a whole when the run completes (it
    /// must be empty or hold only a previous run's files).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    #[command(flatten)]
    selection: Selection,
    /// Compute only part K of N disjoint parts of the run's jobs (1 <= K <= N <= 10000) and
    /// write them to DIR for `merge`.
    #[arg(long, value_name = "K/N", value_parser = crate::shard::parse_shard)]
    shard: Option<crate::shard::Shard>,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// The folders of `run --shard K/N`, one for every K of 1..=N (any order).
    #[arg(required = true, value_name = "DIR")]
    shards: Vec<PathBuf>,
    /// Output folder, as for `run`.
    #[arg(short, long, value_name = "OUT")]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct ReportArgs {
    /// The project file (RON).
    project: PathBuf,
    /// The report's HTML file, written whole or not at all; its folder must exist.
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
    #[command(flatten)]
    selection: Selection,
}

#[derive(Args, Debug)]
struct FiguresArgs {
    /// The project file (RON).
    project: PathBuf,
    /// Output folder (created if missing); each figure is written as `<figure>.<format>`,
    /// replacing a file of that name.
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Formats (comma-separated): svg, pdf, png.
    #[arg(long, value_delimiter = ',', default_value = "svg", value_parser = ["svg", "pdf", "png"])]
    format: Vec<String>,
    /// Size preset: `column` (85 mm, 8 pt) or `page` (170 mm, 9 pt).
    #[arg(long, default_value = "page", value_parser = ["column", "page"])]
    size: String,
    /// Width of each figure, mm (overrides the preset's).
    #[arg(long, value_name = "MM")]
    width_mm: Option<f64>,
    /// Height of each figure, mm (default: from its number of panels).
    #[arg(long, value_name = "MM")]
    height_mm: Option<f64>,
    /// Axis and legend text size, pt (overrides the preset's).
    #[arg(long, value_name = "PT")]
    font_pt: Option<f64>,
    /// Resolution of PNG figures, dots per inch.
    #[arg(long, default_value_t = 300.0)]
    dpi: f64,
    #[command(flatten)]
    selection: Selection,
}

#[derive(Args, Debug)]
struct CheckArgs {
    /// The project file (RON).
    project: PathBuf,
    #[command(flatten)]
    selection: Selection,
}

fn parse_analysis(id: &str) -> Result<Analysis, String> {
    if id.trim().is_empty() {
        return Err("an empty name in the list (e.g. --only alg1,bump)".into());
    }
    Analysis::from_id(id.trim()).ok_or_else(|| {
        let allowed: Vec<&str> = Analysis::ALL.iter().map(|a| a.id()).collect();
        format!("unknown analysis '{id}' (allowed: {})", allowed.join(", "))
    })
}

fn parse_in(text: &str, max: f64) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= max => Ok(v),
        _ => Err(format!("must be a number in (0, {max:e}], got '{text}'")),
    }
}

fn parse_steps(text: &str) -> Result<f64, String> {
    parse_in(text, MAX_BUDGET_STEPS)
}

fn parse_mb(text: &str) -> Result<f64, String> {
    parse_in(text, MAX_BUDGET_OUTPUT_MB)
}

impl Selection {
    fn analyses(&self) -> Vec<Analysis> {
        let mut v = Vec::new();
        for a in &self.only {
            if !v.contains(a) {
                v.push(*a);
            }
        }
        if v.is_empty() {
            Analysis::ALL.to_vec()
        } else {
            v
        }
    }

    /// The budget of the run: the flags over the project's own over the default.
    fn budget(&self, project: &Project) -> WorkBudget {
        let mut b = pipeline::budget_of(project);
        if let Some(s) = self.max_steps {
            b.max_steps = s;
        }
        if let Some(mb) = self.max_output_mb {
            b.max_output_mb = mb;
        }
        b
    }
}

/// Run the command line with `args` (program name excluded); returns the exit status.
pub fn run(args: &[String]) -> i32 {
    let argv = std::iter::once(OsString::from("suspension-workbench"))
        .chain(args.iter().map(OsString::from));
    let cli = match Cli::try_parse_from(argv) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                EXIT_BAD_INPUT
            } else {
                EXIT_OK
            };
        }
    };
    match cli.command {
        Command::Run(a) => cmd_run(&a),
        Command::Merge(a) => crate::shard::cmd_merge(&a.shards, &a.out),
        Command::Report(a) => cmd_report(&a),
        Command::Check(a) => cmd_check(&a),
        Command::Figures(a) => cmd_figures(&a),
        Command::Bench {
            quick,
            rk4,
            bound,
            study,
            mr,
            figures,
        } => crate::bench::cmd_bench(
            quick,
            crate::bench::Only {
                rk4,
                bound,
                study,
                mr,
                figures,
            },
        ),
    }
}

pub(crate) fn bad_input(message: &str) -> i32 {
    tell!("error: {message}");
    EXIT_BAD_INPUT
}

/// Load, validate and check the budget of a project, with the message a user needs on
/// failure. The project comes back with the effective budget in its settings.
fn load_for_run(
    path: &Path,
    selection: &Selection,
    with_output: bool,
) -> Result<(Project, WorkEstimate), String> {
    let mut project = project::load_and_validate_file(path).map_err(|e| e.to_string())?;
    let budget = selection.budget(&project);
    project.settings.budget = Some(budget);
    let estimate = pipeline::estimate(&project, &selection.analyses());
    pipeline::check_budget(&estimate, &budget, with_output)
        .map_err(|m| format!("{}: {m}", path.display()))?;
    Ok((project, estimate))
}

fn cmd_run(a: &RunArgs) -> i32 {
    let analyses = a.selection.analyses();
    let (project, estimate) = match load_for_run(&a.project, &a.selection, true) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    let out = match OutDir::prepare(&a.out) {
        Ok(o) => o,
        Err(e) => return bad_input(&e),
    };
    if let Some(shard) = a.shard {
        return crate::shard::run_shard(&project, &a.project, &analyses, shard, out, &a.out);
    }
    let cancel = AtomicBool::new(false);
    let started = Instant::now();
    let series = series_files(&project, &analyses);
    let iso_kinds: Vec<ResultKind> = series
        .iter()
        .map(|s| s.0)
        .filter(|k| matches!(k, ResultKind::Iso(_)))
        .collect();
    let kinds: Vec<ResultKind> = series.iter().map(|s| s.0).collect();
    let parts = PartFiles::new(out.staging(), &project, &kinds);
    // A time-series file is joined from its parts as soon as its last job is done, while
    // the other jobs still compute.
    let sink_for = |job: &pipeline::Job| parts.sink_for(job);
    let (run, joined) = std::thread::scope(|scope| {
        let (done_tx, done_rx) = std::sync::mpsc::channel::<ResultKind>();
        let joiner = scope.spawn(|| {
            let mut joined = Vec::new();
            for kind in done_rx {
                if let Some((_, name)) = series.iter().find(|s| s.0 == kind) {
                    joined.push((kind, parts.join(kind, &out.staging().join(name))));
                }
            }
            joined
        });
        let report = move |p: &Progress| {
            if p.done == p.total {
                report_done(p, started);
                match p.analysis {
                    Analysis::Bump => drop(done_tx.send(ResultKind::Bump)),
                    Analysis::Noise => drop(done_tx.send(ResultKind::Noise)),
                    Analysis::Iso => {
                        for k in &iso_kinds {
                            let _ = done_tx.send(*k);
                        }
                    }
                    _ => {}
                }
            }
        };
        let run = runner::run_project_to(&project, &analyses, Some(&sink_for), &report, &cancel);
        // Dropping the sender (with the closure) ends the joiner.
        drop(report);
        (run, joiner.join().unwrap_or_default())
    });
    let results = match run {
        Ok(r) => r,
        Err(e) => return run_failed(&a.project.display().to_string(), e),
    };
    if let Err(code) = check_finite(&project, &results, &a.project.display().to_string()) {
        return code;
    }
    // A time series whose group never reported (no job of it ran) is joined now.
    let join = |kind: ResultKind, dest: &Path| match joined.iter().find(|j| j.0 == kind) {
        Some((_, r)) => r.clone(),
        None => parts.join(kind, dest),
    };
    let mut timings = timings_json(started, &results.timings);
    timings.insert(
        "project_file".into(),
        a.project.display().to_string().into(),
    );
    let run = Finished {
        project: &project,
        analyses: &analyses,
        results: &results,
        estimate: &estimate,
        series: &series,
    };
    finish(out, &run, &join, timings, &a.out, started)
}

fn cmd_figures(a: &FiguresArgs) -> i32 {
    use crate::figure::{self, PrintStyle};
    let mut style = if a.size == "column" {
        PrintStyle::COLUMN
    } else {
        PrintStyle::PAGE
    };
    if let Some(w) = a.width_mm {
        style.width_mm = w;
    }
    style.height_mm = a.height_mm.or(style.height_mm);
    if let Some(f) = a.font_pt {
        style.font_pt = f;
    }
    if let Err(e) = style.validate() {
        return bad_input(&e.to_string());
    }
    let formats: Vec<figure::Format> = a
        .format
        .iter()
        .filter_map(|f| figure::Format::from_extension(f))
        .collect();
    if formats.contains(&figure::Format::Png)
        && let Err(e) = figure::check_dpi(a.dpi)
    {
        return bad_input(&format!("--dpi: {e}"));
    }
    let (project, _) = match load_for_run(&a.project, &a.selection, false) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        return bad_input(&format!("cannot create {}: {e}", a.out.display()));
    }
    let origin = a.project.display().to_string();
    let (results, started) = match run_in_memory(&project, &a.selection.analyses(), &origin) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let figures = match figure::render_all(&project, &results, &style, true) {
        Ok(f) => f,
        Err(e) => {
            tell!("error: {e}");
            return EXIT_FAILURE;
        }
    };
    let mut written = 0;
    for f in &figures {
        for &format in &formats {
            let bytes = figure::encode(f.svg.clone(), format, a.dpi);
            let path = a
                .out
                .join(format!("{}.{}", f.kind.slug(), format.extension()));
            let done = bytes.map_err(|e| e.to_string()).and_then(|b| {
                crate::fsutil::write_bytes_atomic(&path, &b)
                    .map_err(|e| format!("writing {}: {e}", path.display()))
            });
            if let Err(e) = done {
                tell!("error: {e}");
                return EXIT_FAILURE;
            }
            written += 1;
        }
    }
    say!(
        "wrote {written} figure files to {} in {:.2} s",
        a.out.display(),
        started.elapsed().as_secs_f64()
    );
    EXIT_OK
}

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

/// The time-series files a run of `analyses` writes: the result kind and the file name.
pub(crate) fn series_files(project: &Project, analyses: &[Analysis]) -> Vec<(ResultKind, String)> {
    let want = |x: Analysis| analyses.contains(&x);
    let mut series: Vec<(ResultKind, String)> = [
        (ResultKind::Bump, "bump.csv", want(Analysis::Bump)),
        (ResultKind::Noise, "noise.csv", want(Analysis::Noise)),
    ]
    .into_iter()
    .filter(|s| s.2)
    .map(|(k, n, _)| (k, n.to_string()))
    .collect();
    if want(Analysis::Iso) {
        series.extend(
            (0..project.settings.iso_tests.len())
                .map(|j| (ResultKind::Iso(j), format!("iso_{j}.csv"))),
        );
    }
    series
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
            crate::bench::peak_memory_mb().into(),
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
    let (project, results) = (run.project, run.results);
    let want = |x: Analysis| run.analyses.contains(&x);
    let models = runner::models(project).unwrap_or_default();
    let mut files = vec![("variants.csv", output::variants_csv(project, &models))];
    if want(Analysis::Alg1) {
        files.push(("fr_alg1.csv", output::fr_alg1_csv(project, results)));
    }
    if want(Analysis::Alg2) {
        files.push(("fr_alg2.csv", output::fr_alg2_csv(project, results)));
    }
    if want(Analysis::Alg1) || want(Analysis::Noise) {
        files.push(("indexes.csv", output::indexes_csv(project, results)));
    }
    if want(Analysis::Tradeoff) {
        files.push(("tradeoff.csv", output::tradeoff_csv(results)));
    }
    if want(Analysis::Bump) || want(Analysis::Noise) || want(Analysis::Alg1) {
        files.push(("summary.csv", output::summary_csv(project, results)));
    }
    if want(Analysis::Bump) || want(Analysis::Noise) || want(Analysis::Iso) {
        files.push(("comfort.csv", output::comfort_csv(project, results)));
    }
    if want(Analysis::Noise) || want(Analysis::Iso) {
        files.push(("psd.csv", output::psd_csv(project, results)));
    }
    files.push(("modes.csv", output::modes_csv(project, results)));
    if want(Analysis::Bound) && results.bound.is_some() {
        files.push(("frontier.csv", output::frontier_csv(results)));
        files.push(("time_plane.csv", output::time_plane_csv(project, results)));
    }
    if want(Analysis::Study) && !project.studies.is_empty() {
        files.push(("study.csv", output::study_csv(results)));
    }
    for (name, body) in &files {
        let body = body.as_ref().map_err(|e| format!("{name}: {e}"))?;
        out.write(name, body.as_bytes())?;
    }
    Ok(files.into_iter().map(|f| f.0).collect())
}

/// A stable hash of the project as it ran (its canonical RON text, the run's budget in
/// its settings), 16 hex digits.
pub(crate) fn project_hash(project_text: &str) -> String {
    format!("{:016x}", pipeline::fnv1a(project_text.as_bytes()))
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
    let grid = crate::analysis::sine_grid(&project.settings.sine_sweep);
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
        "peak_memory_mb": crate::bench::peak_memory_mb(),
    });
    match value {
        serde_json::Value::Object(m) => m,
        _ => serde_json::Map::new(),
    }
}

fn cmd_check(a: &CheckArgs) -> i32 {
    let analyses = a.selection.analyses();
    let (project, estimate) = match load_for_run(&a.project, &a.selection, true) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    let models = match runner::models(&project) {
        Ok(m) => m,
        Err(e) => return bad_input(&e.to_string()),
    };
    let s = &project.settings;
    let grid = crate::analysis::sine_grid(&s.sine_sweep);
    say!("{}: valid", a.project.display());
    say!(
        "  project '{}': {} vehicle(s), {} variant(s), reference '{}'",
        project.name,
        project.vehicles.len(),
        project.variants.len(),
        s.reference
    );
    say!("  {}", crate::analysis::settings_summary(s));
    for m in &models {
        let steps: u64 = grid.iter().map(|&f| alg1::cost_steps(m, s, f)).sum();
        let path = match m.mr() {
            _ if m.is_lti() => "exact LTI stepping".to_string(),
            Some(r) => {
                let n = r.base_substeps(s.dt_s);
                format!(
                    "RK4 with the MR damper's states, at least {n} sub-step{} per step, each \
                     counted as {} steps",
                    if n == 1 { "" } else { "s" },
                    crate::mr::SUBSTEP_COST
                )
            }
            None => "RK4".to_string(),
        };
        say!(
            "  variant {:<14} {:<11} Algorithm 1: {} points, {} steps ({path})",
            m.name,
            project
                .variant(&m.name)
                .map(|v| v.damper.controller_id())
                .unwrap_or(""),
            grid.len(),
            steps
        );
        if let (Some(v), crate::sim::DamperModel::SemiActive { law, .. }) =
            (project.variant(&m.name), &m.damper)
            && let crate::project::Damper::SemiActive { law: doc, .. } = &v.damper
            && let Some(text) = crate::control::parameters_text(doc, law)
        {
            say!("    {} parameters: {text}", doc.id());
        }
        if let Some(mr) = project.variant(&m.name).and_then(|v| v.damper.mr()) {
            say!("    {}", crate::mr::parameters_text(mr));
        }
    }
    say!(
        "  run would do: Algorithm 1 ({} points {:.3}–{:.3} Hz, A = {} m, {} periods), \
         random road {} s (skip {} s, seed {}), bump {} m over {} s, trade-off {} points",
        grid.len(),
        s.sine_sweep.f_min_hz,
        s.sine_sweep.f_max_hz,
        s.sine_sweep.amplitude_m,
        s.sine_sweep.periods,
        s.noise.duration_s,
        s.noise.skip_s,
        s.noise.seed,
        s.bump.height_m,
        s.bump.duration_s,
        s.tradeoff.points
    );
    match &s.noise.iso_road {
        Some(r) => say!(
            "  random road: ISO 8608 {} (Gd(n0) = {:.4e} m³ at n0 = 0.1 cycles/m, one-sided; \
             w = {}; band {}–{} cycles/m, seed {})",
            r.label(),
            r.class.level().0,
            r.class.level().1,
            r.n_min_cycles_per_m,
            r.n_max_cycles_per_m,
            r.seed
        ),
        None => say!(
            "  random road: shaped white noise, {} m RMS, corner {} Hz",
            s.noise.rms_m,
            s.noise.corner_hz
        ),
    }
    for (j, t) in s.iso_tests.iter().enumerate() {
        let (gd, w) = t.road.class.level();
        let f = (
            t.road.n_min_cycles_per_m * t.road.speed_m_s,
            t.road.n_max_cycles_per_m * t.road.speed_m_s,
        );
        say!(
            "  ISO test {j} '{}': {} (Gd(n0) = {gd:.4e} m³, w = {w}), {}–{} cycles/m = \
             {:.3}–{:.2} Hz, {} s (skip {} s), seed {}, road σ = {:.2} mm",
            t.name,
            t.road.label(),
            t.road.n_min_cycles_per_m,
            t.road.n_max_cycles_per_m,
            f.0,
            f.1,
            t.duration_s,
            t.skip_s,
            t.road.seed,
            1e3 * crate::iso8608::band_variance(
                gd,
                w,
                t.road.n_min_cycles_per_m,
                t.road.n_max_cycles_per_m
            )
            .sqrt()
        );
    }
    say!(
        "  ride: comfort figures weighted {:?} (ISO 2631-1, chassis acceleration as the seat's), \
         low tire load below {} % of static",
        s.ride.weighting,
        100.0 * s.ride.low_load_fraction
    );
    if let Some(r) = crate::pipeline::resolve_bound(&project) {
        let (t0, t1) = r.window.span_s(s.dt_s);
        say!(
            "  optimal bound: on the {}, window {t0}–{t1} s, vehicle and range of '{}' \
             ([{}, {}] N·s/m), {} weights, at most {} iterations each (tolerance {:e}); \
             non-causal: a limit, not a controller",
            r.label,
            project.variants[r.variant].name,
            r.c_min,
            r.c_max,
            crate::analysis::bound::weights(r.settings.frontier_points).len(),
            r.settings.max_iterations,
            r.settings.tolerance
        );
    }
    for st in &project.studies {
        let axes: Vec<String> = st
            .axes
            .iter()
            .map(|ax| {
                let v = ax.values.values();
                let unit = project::study::Parameter::parse(&ax.parameter)
                    .map_or("", |p| p.field.spec().unit);
                format!(
                    "{} over {} value(s) {}{}{}",
                    ax.parameter,
                    v.len(),
                    v.first()
                        .map_or(String::new(), |x| project::fields::num(*x)),
                    v.last()
                        .filter(|_| v.len() > 1)
                        .map_or(String::new(), |x| format!("…{}", project::fields::num(*x))),
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    }
                )
            })
            .collect();
        say!(
            "  study '{}': variant '{}', {} point(s): {}; indexes {}; best by {}·J̃c + {}·J̃rh",
            st.name,
            st.variant,
            st.len(),
            axes.join(" × "),
            if st.time_indexes {
                "J̃c, J̃rh, Jc, Jrh"
            } else {
                "J̃c, J̃rh"
            },
            project::fields::num(st.comfort_weight),
            project::fields::num(1.0 - st.comfort_weight)
        );
    }
    let budget = s.budget.unwrap_or_default();
    say!(
        "  work estimate ({}): {}",
        analyses
            .iter()
            .map(|a| a.id())
            .collect::<Vec<_>>()
            .join(","),
        estimate.describe()
    );
    say!(
        "  budget: {:.2e} steps, {:.0} MB of output (settings.budget, --max-steps, --max-output-mb)",
        budget.max_steps,
        budget.max_output_mb
    );
    EXIT_OK
}

/// `report`: load, validate and budget the project as `run` does (the output budget aside:
/// no CSV is written), check `--out` before the run, run with the same progress lines, then
/// write the HTML report atomically.
/// Run a validated project in memory (no files), with a progress line per analysis on
/// stderr, and check its results are finite: the results and when the run started, or the
/// exit status of the failure (reported).
fn run_in_memory(
    project: &Project,
    analyses: &[Analysis],
    origin: &str,
) -> Result<(RunResults, Instant), i32> {
    let cancel = AtomicBool::new(false);
    let started = Instant::now();
    let progress = |p: &Progress| {
        if p.done == p.total {
            report_done(p, started);
        }
    };
    let results = runner::run_project(project, analyses, &progress, &cancel)
        .map_err(|e| run_failed(origin, e))?;
    check_finite(project, &results, origin)?;
    Ok((results, started))
}

fn cmd_report(a: &ReportArgs) -> i32 {
    let analyses = a.selection.analyses();
    let origin = a.project.display().to_string();
    let (project, _) = match load_for_run(&a.project, &a.selection, false) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = crate::report::check_out_path(&a.out) {
        return bad_input(&e.to_string());
    }
    let (results, started) = match run_in_memory(&project, &analyses, &origin) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let mut meta = crate::report::ReportMeta::now(&analyses);
    meta.wall_time_s = Some(started.elapsed().as_secs_f64());
    let written = crate::report::html(&project, Some(&a.project), &results, &meta)
        .and_then(|text| crate::report::write_file(&a.out, &text).map(|()| text.len()));
    match written {
        Ok(bytes) => {
            tell!(
                "wrote {} ({:.0} kB) in {:.2} s",
                a.out.display(),
                bytes as f64 / 1e3,
                started.elapsed().as_secs_f64()
            );
            EXIT_OK
        }
        Err(e) => {
            tell!("error: {origin}: {e}");
            EXIT_FAILURE
        }
    }
}
