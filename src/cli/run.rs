//! `run`: a project headless into an output folder (or one shard of it).

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use suspension_engine::pipeline::{self, Analysis, ResultKind};
use suspension_engine::runner::{self, Progress};

use crate::cli::args::*;
use crate::cli::finish::*;
use crate::cli::load::{bad_input, load_for_run};
use crate::cli::outdir::{OutDir, PartFiles};

pub(crate) fn cmd_run(a: &RunArgs) -> i32 {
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
        return crate::cli::shard::run_shard(&project, &a.project, &analyses, shard, out, &a.out);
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
