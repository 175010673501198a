//! `merge`: the folders of `run --shard 1/N` … `N/N` checked to hold every part of one plan
//! exactly once, and written as the files one run of the whole plan writes — the same
//! bytes, `timings.json` (the wall times, the machine) aside. The merge re-plans the
//! project, checks each shard holds exactly the outputs of its part, inserts them all into
//! one result store, assembles and writes through the same code as `run`.

use crate::cli::shard::{SHARD_FILE, part_checksum};
use std::collections::BTreeMap;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::console::tell;
use crate::cli::finish;
use crate::cli::load::bad_input;
use crate::cli::outdir::{OutDir, PartFiles};
use crate::cli::shard::ShardFile;
use suspension_engine::pipeline::Analysis;
use suspension_engine::pipeline::{self, Job, ResultKind};
use suspension_engine::project::{self, Project};
use suspension_engine::shard::{Planned, job_id, output_id, plan_run};

/// The shards of one run, read and checked against each other.
pub(crate) struct Shards {
    /// Folder and file, by K.
    pub(crate) shards: Vec<(PathBuf, ShardFile)>,
    pub(crate) project: Project,
    pub(crate) analyses: Vec<Analysis>,
}

/// Read every shard of `dirs`: one plan (same version, project, analyses, N and plan),
/// every K once.
pub(crate) fn read_shards(dirs: &[PathBuf]) -> Result<Shards, String> {
    let mut by_k: BTreeMap<usize, (PathBuf, ShardFile)> = BTreeMap::new();
    let mut first: Option<(PathBuf, usize, String, Vec<String>, String)> = None;
    for dir in dirs {
        let file = ShardFile::read(dir)?;
        let shown = dir.display();
        match &first {
            None => {
                first = Some((
                    dir.clone(),
                    file.of,
                    file.project.clone(),
                    file.analyses.clone(),
                    file.plan_hash.clone(),
                ))
            }
            Some((d0, of, text, analyses, hash)) => {
                let d0 = d0.display();
                if file.project != *text {
                    return Err(format!("{shown}: from another project than {d0}"));
                }
                if file.analyses != *analyses {
                    return Err(format!(
                        "{shown}: from another plan than {d0} (analyses {} against {})",
                        file.analyses.join(","),
                        analyses.join(",")
                    ));
                }
                if file.of != *of {
                    return Err(format!(
                        "{shown}: shard {} of {}, but {d0} is one of {of}",
                        file.shard, file.of
                    ));
                }
                if file.plan_hash != *hash {
                    return Err(format!("{shown}: from another plan than {d0}"));
                }
            }
        }
        if let Some((other, _)) = by_k.get(&file.shard) {
            return Err(format!(
                "{shown}: shard {} of {} again (also {})",
                file.shard,
                file.of,
                other.display()
            ));
        }
        by_k.insert(file.shard, (dir.clone(), file));
    }
    let base = suspension_engine::project::BaseDir(
        by_k.values()
            .next()
            .and_then(|(_, f)| f.project_dir.as_ref())
            .map(PathBuf::from),
    );
    let Some((d0, n, text, analyses, _)) = first else {
        return Err("no shard folders given".into());
    };
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        let (s, are) = if missing.len() == 1 {
            ("", "is")
        } else {
            ("s", "are")
        };
        let list = if missing.len() > 20 {
            format!("{} … ({} in all)", missing[..20].join(", "), missing.len())
        } else {
            missing.join(", ")
        };
        return Err(format!("shard{s} {list} of {n} {are} missing"));
    }
    let origin = format!("{} (its project)", d0.join(SHARD_FILE).display());
    let project = suspension_engine::validation::load_and_validate_str_at(&text, &origin, base)
        .map_err(|e| e.to_string())?;
    if project::to_ron_string(&project) != text {
        return Err(format!(
            "{origin}: damaged (the project does not read back the same)"
        ));
    }
    let analyses = analyses
        .iter()
        .map(|id| {
            Analysis::from_id(id).ok_or_else(|| {
                format!(
                    "{}: damaged (analysis '{id}')",
                    d0.join(SHARD_FILE).display()
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Shards {
        shards: by_k.into_values().collect(),
        project,
        analyses,
    })
}

/// `merge DIR… --out OUT`: the exit status.
pub(crate) fn cmd_merge(dirs: &[PathBuf], out_path: &Path) -> i32 {
    let started = Instant::now();
    if let Ok(out) = std::fs::canonicalize(out_path)
        && let Some(d) = dirs
            .iter()
            .find(|d| std::fs::canonicalize(d).is_ok_and(|d| d == out))
    {
        return bad_input(&format!(
            "--out {}: is the shard folder {}; write the merge to another folder",
            out_path.display(),
            d.display()
        ));
    }
    let shards = match read_shards(dirs) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    let Shards {
        shards,
        project,
        analyses,
    } = shards;
    let n = shards.len();
    let first = shards.first().map(|s| s.0.join(SHARD_FILE));
    let origin = first
        .as_deref()
        .unwrap_or(Path::new(SHARD_FILE))
        .display()
        .to_string();
    let mut planned = match plan_run(&project, &analyses, n) {
        Ok(p) => p,
        Err(e) => return bad_input(&format!("{origin}: {e}")),
    };
    if shards
        .iter()
        .any(|(_, f)| f.plan_hash != format!("{:016x}", planned.hash))
    {
        return bad_input(&format!(
            "{origin}: the shards' plan is not this program's plan of their project"
        ));
    }
    let series = finish::series_files(&project, &analyses);
    let kinds: Vec<ResultKind> = series.iter().map(|s| s.0).collect();
    let out = match OutDir::prepare(out_path) {
        Ok(o) => o,
        Err(e) => return bad_input(&e),
    };
    let mut parts = PartFiles::new(out.staging(), &project, &kinds);
    let mut jobs = 0;
    for (dir, file) in &shards {
        if let Err(e) = check_part(dir, file, &planned, &parts) {
            return bad_input(&e);
        }
        for j in planned.jobs.iter().zip(&planned.part) {
            if *j.1 + 1 == file.shard && parts.has_part(j.0.key) {
                parts.read_from(j.0.key, dir);
            }
        }
        jobs += file.outputs.len();
    }
    for (_, file) in shards {
        for o in file.outputs {
            planned.store.insert(o);
        }
    }
    tell!(
        "   merge: {n} shards, {jobs} jobs ({:.2} s since start)",
        started.elapsed().as_secs_f64()
    );
    let results = pipeline::assemble(&project, &planned.store);
    if let Err(code) = finish::check_finite(&project, &results, &origin) {
        return code;
    }
    let estimate = pipeline::estimate(&project, &analyses);
    let mut timings = finish::timings_json(started, &[]);
    timings.remove("wall_time_s");
    let of_shards: Vec<serde_json::Value> = dirs
        .iter()
        .map(|d| {
            let t = std::fs::read_to_string(d.join("timings.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
            serde_json::json!({ "folder": d.display().to_string(), "timings": t })
        })
        .collect();
    timings.insert("shards".into(), of_shards.into());
    let run = finish::Finished {
        project: &project,
        analyses: &analyses,
        results: &results,
        estimate: &estimate,
        series: &series,
    };
    let join = |kind: ResultKind, dest: &Path| parts.join(kind, dest);
    finish::finish(out, &run, &join, timings, out_path, started)
}

/// That shard `file` of `dir` holds exactly the outputs of its part of `planned`, and the
/// part files of its time-series jobs as it wrote them (their lengths and checksums).
pub(crate) fn check_part(
    dir: &Path,
    file: &ShardFile,
    planned: &Planned,
    parts: &PartFiles,
) -> Result<(), String> {
    let shown = dir.display();
    let what = format!("shard {} of {}", file.shard, file.of);
    let mut held = HashSet::new();
    for o in &file.outputs {
        let Some(id) = output_id(o) else {
            return Err(format!(
                "{shown}: {what} is damaged (an output does not match its result)"
            ));
        };
        if !held.insert(id) {
            return Err(format!("{shown}: {what} holds an output twice"));
        }
    }
    let mine: Vec<&Job> = planned
        .jobs
        .iter()
        .zip(&planned.part)
        .filter(|(_, p)| **p + 1 == file.shard)
        .map(|(j, _)| j)
        .collect();
    let lacking: Vec<&&Job> = mine.iter().filter(|j| !held.contains(&job_id(j))).collect();
    if let Some(j) = lacking.first() {
        return Err(format!(
            "{shown}: {what} lacks {} of the {} outputs of its part (the first: {})",
            lacking.len(),
            mine.len(),
            j.label()
        ));
    }
    if held.len() != mine.len() {
        return Err(format!(
            "{shown}: {what} holds {} outputs that are not of its part",
            held.len() - mine.len()
        ));
    }
    let mut expected: Vec<String> = mine
        .iter()
        .filter(|j| parts.has_part(j.key))
        .map(|j| PartFiles::part_name(j.key))
        .collect();
    expected.sort();
    let listed: Vec<&String> = file.parts.iter().map(|(name, ..)| name).collect();
    if listed != expected.iter().collect::<Vec<_>>() {
        return Err(format!(
            "{shown}: {what} is damaged (its list of time-series parts is not its part's)"
        ));
    }
    for (name, len, checksum) in &file.parts {
        let path = dir.join(name);
        match std::fs::metadata(&path) {
            Ok(m) if m.len() == *len => {
                if part_checksum(&path)? != *checksum {
                    return Err(format!(
                        "{}: its bytes do not match their checksum in {SHARD_FILE}; the shard \
                         folder is damaged",
                        path.display()
                    ));
                }
            }
            Ok(m) => {
                return Err(format!(
                    "{}: {} bytes, {SHARD_FILE} says {len}; the shard folder is damaged",
                    path.display(),
                    m.len()
                ));
            }
            Err(e) => {
                return Err(format!(
                    "{}: the time-series part of {what} is missing ({e})",
                    path.display()
                ));
            }
        }
    }
    Ok(())
}
