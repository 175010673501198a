//! The headless command line: `run`, `check` and `bench`.
//!
//! Exit status: 0 on success, 2 for bad input (the message goes to stderr and nothing is
//! written), 1 for a failure during the run.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::analysis::alg1;
use crate::output;
use crate::project::{self, Project};
use crate::runner::{self, Analysis, Progress, RunError, RunResults};

pub const USAGE: &str = "\
Suspension Workbench: passive and semi-active quarter-car suspension evaluation

usage:
  suspension-workbench                      open the workbench on the default project
  suspension-workbench PROJECT.ron          open the workbench on a project file
  suspension-workbench run PROJECT.ron --out DIR [--only alg1,alg2,bump,noise,tradeoff]
                                            run a project headless and write CSV files to DIR
  suspension-workbench check PROJECT.ron    validate a project and print what `run` would do
  suspension-workbench bench [--quick]      measure the engine's hot paths
  suspension-workbench help                 this text

exit status: 0 success, 2 bad input (nothing written), 1 failure during the run";

const EXIT_OK: i32 = 0;
const EXIT_FAILURE: i32 = 1;
const EXIT_BAD_INPUT: i32 = 2;

/// Run the command line with `args` (program name excluded); returns the exit status.
pub fn run(args: &[String]) -> i32 {
    let Some(cmd) = args.first() else {
        println!("{USAGE}");
        return EXIT_OK;
    };
    let rest = &args[1..];
    match cmd.as_str() {
        "run" => cmd_run(rest),
        "check" => cmd_check(rest),
        "bench" => crate::bench::cmd_bench(rest),
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            EXIT_OK
        }
        "--version" | "-V" => {
            println!("suspension-workbench {}", env!("CARGO_PKG_VERSION"));
            EXIT_OK
        }
        other => bad_input(&format!("unknown command '{other}'\n\n{USAGE}")),
    }
}

fn bad_input(message: &str) -> i32 {
    eprintln!("error: {message}");
    EXIT_BAD_INPUT
}

struct RunArgs {
    project: PathBuf,
    out: PathBuf,
    only: Vec<Analysis>,
}

fn parse_run_args(args: &[String]) -> Result<RunArgs, String> {
    let mut project = None;
    let mut out = None;
    let mut only = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" | "-o" => {
                out = Some(PathBuf::from(it.next().ok_or("--out needs a directory")?));
            }
            "--only" => {
                let list = it.next().ok_or("--only needs a list, e.g. alg1,bump")?;
                let mut v = Vec::new();
                for id in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let a = Analysis::from_id(id).ok_or_else(|| {
                        format!(
                            "--only: unknown analysis '{id}' (allowed: alg1, alg2, bump, noise, tradeoff)"
                        )
                    })?;
                    if !v.contains(&a) {
                        v.push(a);
                    }
                }
                if v.is_empty() {
                    return Err("--only: the list is empty".into());
                }
                only = Some(v);
            }
            s if s.starts_with('-') => return Err(format!("unknown option '{s}'")),
            s => {
                if project.replace(PathBuf::from(s)).is_some() {
                    return Err("give one project file".into());
                }
            }
        }
    }
    Ok(RunArgs {
        project: project.ok_or("missing PROJECT.ron")?,
        out: out.ok_or("missing --out DIR")?,
        only: only.unwrap_or_else(|| Analysis::ALL.to_vec()),
    })
}

/// Load and validate, with the message a user needs on failure.
fn load_valid(path: &Path) -> Result<Project, String> {
    project::load_and_validate_file(path).map_err(|e| e.to_string())
}

fn cmd_run(args: &[String]) -> i32 {
    let a = match parse_run_args(args) {
        Ok(a) => a,
        Err(e) => return bad_input(&format!("{e}\n\n{USAGE}")),
    };
    let project = match load_valid(&a.project) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    if a.out.exists() && !a.out.is_dir() {
        return bad_input(&format!(
            "--out {}: exists and is not a directory",
            a.out.display()
        ));
    }
    let cancel = AtomicBool::new(false);
    let started = Instant::now();
    let report = |p: &Progress| {
        if p.done == p.total {
            eprintln!(
                "{:>8}: {} jobs done ({:.2} s since start)",
                p.analysis.id(),
                p.total,
                started.elapsed().as_secs_f64()
            );
        }
    };
    let results = match runner::run_project(&project, &a.only, &report, &cancel) {
        Ok(r) => r,
        Err(RunError::Invalid(issues)) => {
            let list: Vec<String> = issues.iter().map(|i| format!("  {i}")).collect();
            return bad_input(&format!("{}:\n{}", a.project.display(), list.join("\n")));
        }
        Err(e) => {
            eprintln!("error: {}: {e}", a.project.display());
            return EXIT_FAILURE;
        }
    };
    let files = render_files(&project, &a.project, &a.only, &results, started);
    match write_files(&a.out, &files) {
        Ok(()) => {
            eprintln!(
                "wrote {} files to {} in {:.2} s",
                files.len(),
                a.out.display(),
                started.elapsed().as_secs_f64()
            );
            EXIT_OK
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_FAILURE
        }
    }
}

/// Every output file of a run, rendered in memory first so that nothing is half-written.
pub fn render_files(
    project: &Project,
    project_path: &Path,
    analyses: &[Analysis],
    results: &RunResults,
    started: Instant,
) -> Vec<(&'static str, String)> {
    let want = |a: Analysis| analyses.contains(&a);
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
    if want(Analysis::Bump) {
        files.push((
            "bump.csv",
            output::time_csv(project, results, |r| r.bump.as_deref()),
        ));
    }
    if want(Analysis::Noise) {
        files.push((
            "noise.csv",
            output::time_csv(project, results, |r| r.noise.as_deref().map(|n| &n.test)),
        ));
    }
    if want(Analysis::Bump) || want(Analysis::Noise) || want(Analysis::Alg1) {
        files.push(("summary.csv", output::summary_csv(project, results)));
    }
    files.push((
        "run.json",
        run_json(project, project_path, analyses, results, started),
    ));
    files
}

fn run_json(
    project: &Project,
    project_path: &Path,
    analyses: &[Analysis],
    results: &RunResults,
    started: Instant,
) -> String {
    let timings: serde_json::Map<String, serde_json::Value> = results
        .timings
        .iter()
        .map(|(a, t)| (a.id().to_string(), serde_json::json!(t)))
        .collect();
    let grid = crate::analysis::sine_grid(&project.settings.sine_sweep);
    let value = serde_json::json!({
        "program": "suspension-workbench",
        "version": env!("CARGO_PKG_VERSION"),
        "project_file": project_path.display().to_string(),
        "project_name": project.name,
        "analyses": analyses.iter().map(|a| a.id()).collect::<Vec<_>>(),
        "variants": project.variants.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
        "reference": project.settings.reference,
        "settings": project.settings,
        "sine_grid_hz": grid,
        "steps_per_period_exact_lti": alg1::EXACT_STEPS_PER_PERIOD,
        "threads": rayon::current_num_threads(),
        "wall_time_s": timings,
        "total_wall_time_s": started.elapsed().as_secs_f64(),
    });
    serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
}

/// Write each file through a temporary name and a rename, so a reader never sees a
/// partial file.
fn write_files(dir: &Path, files: &[(&str, String)]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (name, body) in files {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::write(&tmp, body)
            .and_then(|_| std::fs::rename(&tmp, &path))
            .map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                format!("{}: {e}", path.display())
            })?;
    }
    Ok(())
}

fn cmd_check(args: &[String]) -> i32 {
    let [path] = args else {
        return bad_input(&format!("check takes one project file\n\n{USAGE}"));
    };
    let path = Path::new(path);
    let project = match load_valid(path) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    let models = match runner::models(&project) {
        Ok(m) => m,
        Err(e) => return bad_input(&e.to_string()),
    };
    let s = &project.settings;
    let grid = crate::analysis::sine_grid(&s.sine_sweep);
    println!("{}: valid", path.display());
    println!(
        "  project '{}': {} vehicle(s), {} variant(s), reference '{}'",
        project.name,
        project.vehicles.len(),
        project.variants.len(),
        s.reference
    );
    println!("  {}", crate::analysis::settings_summary(s));
    for m in &models {
        let steps: u64 = grid.iter().map(|&f| alg1::cost_steps(m, s, f)).sum();
        let path = if m.is_lti() {
            "exact LTI stepping"
        } else {
            "RK4"
        };
        println!(
            "  variant {:<14} {:<11} Algorithm 1: {} points, {} steps ({path})",
            m.name,
            project
                .variant(&m.name)
                .map(|v| v.damper.controller_id())
                .unwrap_or(""),
            grid.len(),
            steps
        );
    }
    println!(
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
    EXIT_OK
}
