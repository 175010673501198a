//! `figures` and `report`: a project run in memory, then its print figures or its HTML
//! report written.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use suspension_engine::pipeline::{Analysis, RunResults};
use suspension_engine::project::Project;
use suspension_engine::runner::{self, Progress};

use crate::cli::args::*;
use crate::cli::console::{say, tell};
use crate::cli::finish::*;
use crate::cli::load::{EXIT_FAILURE, EXIT_OK, bad_input, load_for_run};

pub(crate) fn cmd_figures(a: &FiguresArgs) -> i32 {
    use suspension_print::figure::{self, PrintStyle};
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
                suspension_engine::fsutil::write_bytes_atomic(&path, &b)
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

/// Run a validated project in memory (no files), with a progress line per analysis on
/// stderr, and check its results are finite: the results and when the run started, or the
/// exit status of the failure (reported).
pub(crate) fn run_in_memory(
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

/// `report`: load, validate and budget the project as `run` does (the output budget aside:
/// no CSV is written), check `--out` before the run, run with the same progress lines, then
/// write the HTML report atomically.
pub(crate) fn cmd_report(a: &ReportArgs) -> i32 {
    let analyses = a.selection.analyses();
    let origin = a.project.display().to_string();
    let (project, _) = match load_for_run(&a.project, &a.selection, false) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = suspension_print::report::check_out_path(&a.out) {
        return bad_input(&e.to_string());
    }
    let (results, started) = match run_in_memory(&project, &analyses, &origin) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let mut meta = suspension_print::report::ReportMeta::now(&analyses);
    meta.wall_time_s = Some(started.elapsed().as_secs_f64());
    let written = suspension_print::report::html(&project, Some(&a.project), &results, &meta)
        .and_then(|text| suspension_print::report::write_file(&a.out, &text).map(|()| text.len()));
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
