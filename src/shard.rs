//! A run split over machines: `run --shard K/N` computes only part K of N disjoint parts of
//! the run's job plan and writes their outputs to its folder; `merge` checks that a set of
//! such folders holds every part of one plan exactly once and writes from them the files
//! one run of the whole plan writes — the same bytes, `timings.json` (the wall times, the
//! machine) aside.
//!
//! The plan is a pure function of the project and the analyses, so every shard plans the
//! whole run and keeps its own part: the jobs sorted by work estimate (largest first, then
//! by result key and slot), each given to the part with the least work so far (the lowest
//! K on a tie) — stable, and the same on every machine and thread count.
//!
//! A shard's folder holds `shard.ron` (the format marker, the program version, the project
//! as it ran, the analyses, K and N, the plan's hash, every job output of the part, a
//! checksum of the outputs; written last), the part files of its time-series jobs (the rows
//! a run streams, [`PartFiles`]) and `timings.json`. The merge re-plans the project, checks
//! each shard holds exactly the outputs of its part, inserts them all into one
//! [`ResultStore`], assembles and writes through the same code as `run`.
//!
//! Nothing here knows what a job computes: any plan is partitioned and any job output is
//! stored, so analyses added to the plan need no change here.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::cli::{self, EXIT_OK, bad_input};
use crate::console::tell;
use crate::outdir::{OutDir, PartFiles};
use crate::pipeline::{
    self, Job, JobOutput, Output, Request, ResultKey, ResultKind, ResultStore, Work,
};
use crate::project::{self, Project};
use crate::runner::{self, Analysis, Progress};

/// Part `k` of `n` (both from 1: `1 <= k <= n`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

/// The most parts a run is split into.
pub const MAX_SHARDS: usize = 10_000;

/// The file of a shard's outputs in its folder.
pub const SHARD_FILE: &str = "shard.ron";

/// The first field of every shard file.
const FORMAT: &str = "suspension-workbench shard";
/// The layout of the shard file; a merge reads only its own.
const FORMAT_VERSION: u32 = 1;

/// `K/N` of `--shard`.
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let bad = || format!("expected K/N with 1 <= K <= N <= {MAX_SHARDS} (e.g. 2/8), got '{text}'");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let number = |t: &str| t.parse::<usize>().ok();
    match (number(k), number(n)) {
        (Some(k), Some(n)) if 1 <= k && k <= n && n <= MAX_SHARDS => Ok(Shard { k, n }),
        _ => Err(bad()),
    }
}

/// What identifies a job in a plan (and its output): the result it contributes to and its
/// slot in it (0 for a result of one job).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JobId {
    pub key: ResultKey,
    pub slot: usize,
}

pub fn job_id(job: &Job) -> JobId {
    let slot = match &job.work {
        Work::Alg1Point { slot, .. }
        | Work::TradeoffPoint { slot, .. }
        | Work::PlanePoint { slot, .. }
        | Work::BoundPoint { slot, .. } => *slot,
        Work::Noise { .. } | Work::Bump { .. } | Work::Iso { .. } => 0,
    };
    JobId { key: job.key, slot }
}

/// The [`JobId`] of the job that produced `o`; `None` when the output is not of the kind of
/// its result.
pub fn output_id(o: &JobOutput) -> Option<JobId> {
    use ResultKind as K;
    let slot = match (&o.output, o.key.kind) {
        (Output::Alg1Point { slot, .. }, K::Alg1)
        | (Output::TradeoffPoint { slot, .. }, K::Tradeoff)
        | (Output::PlanePoint { slot, .. }, K::Plane)
        | (Output::BoundPoint { slot, .. }, K::Bound) => *slot,
        (Output::Noise(_), K::Noise)
        | (Output::Bump(_), K::Bump)
        | (Output::Iso { .. }, K::Iso(_)) => 0,
        _ => return None,
    };
    Some(JobId { key: o.key, slot })
}

/// A hash of the whole plan: every job's identity, analysis, variant and work estimate, in
/// plan order.
pub fn plan_hash(jobs: &[Job]) -> u64 {
    let mut text = String::new();
    for j in jobs {
        let id = job_id(j);
        let _ = writeln!(
            text,
            "{:?}|{:016x}|{}|{}|{}|{:016x}",
            id.key.kind,
            id.key.hash,
            id.slot,
            j.group.id(),
            j.variant.as_deref().unwrap_or(""),
            j.cost_steps.to_bits()
        );
    }
    pipeline::fnv1a(text.as_bytes())
}

/// A work total ordered by `total_cmp`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Load(f64);

impl Eq for Load {}

impl PartialOrd for Load {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Load {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The part (0-based, below `n`) of every job of `jobs`, balanced by work estimate: the
/// largest job first (ties by result key and slot), each to the part with the least work so
/// far (the lowest on a tie). `n` is at least 1.
pub fn partition(jobs: &[Job], n: usize) -> Vec<usize> {
    let ids: Vec<JobId> = jobs.iter().map(job_id).collect();
    let cost = |i: usize| jobs[i].cost_steps.max(0.0);
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| {
        cost(b)
            .total_cmp(&cost(a))
            .then(ids[a].cmp(&ids[b]))
            .then(a.cmp(&b))
    });
    let mut parts: BinaryHeap<Reverse<(Load, usize)>> =
        (0..n.max(1)).map(|p| Reverse((Load(0.0), p))).collect();
    let mut part = vec![0; jobs.len()];
    for i in order {
        if let Some(Reverse((Load(load), p))) = parts.pop() {
            part[i] = p;
            parts.push(Reverse((Load(load + cost(i)), p)));
        }
    }
    part
}

/// The plan of a run as every shard and the merge make it.
struct Planned {
    store: ResultStore,
    jobs: Vec<Job>,
    hash: u64,
    /// The part (0-based) of each job.
    part: Vec<usize>,
}

fn plan_run(project: &Project, analyses: &[Analysis], n: usize) -> Result<Planned, String> {
    let mut store = ResultStore::default();
    let plan = pipeline::plan(project, &Request::all(project, analyses), &mut store);
    if let Some(p) = plan.problems.first() {
        return Err(p.clone());
    }
    let mut seen = HashSet::new();
    if let Some(j) = plan.jobs.iter().find(|j| !seen.insert(job_id(j))) {
        // The plan deduplicates its jobs; two alike could not be told apart in a shard.
        return Err(format!("the plan has two jobs of {}", j.label()));
    }
    Ok(Planned {
        hash: plan_hash(&plan.jobs),
        part: partition(&plan.jobs, n),
        store,
        jobs: plan.jobs,
    })
}

/// The shard file.
#[derive(Debug, Serialize, Deserialize)]
struct ShardFile {
    /// [`FORMAT`].
    format: String,
    /// [`FORMAT_VERSION`].
    format_version: u32,
    /// The version of the program that wrote it (a merge takes only its own).
    program_version: String,
    /// K and N.
    shard: usize,
    of: usize,
    /// The analyses run, by id, in the order given.
    analyses: Vec<String>,
    /// [`plan_hash`] (16 hex digits) and the number of jobs of the whole plan.
    plan_hash: String,
    plan_jobs: usize,
    /// The project as it ran (its budget in its settings), as RON text.
    project: String,
    /// The time-series part files of this part in the folder: name and length in bytes.
    parts: Vec<(String, u64)>,
    /// FNV-1a (16 hex digits) of the outputs as compact RON.
    outputs_fnv1a: String,
    /// Every job output of this part, by job.
    outputs: Vec<JobOutput>,
}

/// The fields read before the rest, so another format is told as such.
#[derive(Deserialize)]
struct ShardHeader {
    format: String,
    format_version: u32,
    program_version: String,
}

fn outputs_checksum(outputs: &[JobOutput]) -> Result<String, String> {
    ron::ser::to_string(outputs)
        .map(|text| format!("{:016x}", pipeline::fnv1a(text.as_bytes())))
        .map_err(|e| format!("cannot write the outputs: {e}"))
}

impl ShardFile {
    fn to_text(&self) -> Result<String, String> {
        // One line per field and per output.
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .depth_limit(2);
        ron::ser::to_string_pretty(self, config)
            .map(|t| t + "\n")
            .map_err(|e| format!("cannot write the shard file: {e}"))
    }

    /// Read `dir`'s shard file: its format and version checked, its outputs against their
    /// checksum. Errors name the file.
    fn read(dir: &Path) -> Result<ShardFile, String> {
        let path = dir.join(SHARD_FILE);
        let shown = path.display();
        if !dir.is_dir() {
            return Err(format!(
                "{}: is not a folder (give the folders `run --shard K/N` wrote)",
                dir.display()
            ));
        }
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(format!(
                    "{}: holds no {SHARD_FILE}: not the folder of a complete `run --shard K/N`",
                    dir.display()
                ));
            }
            Err(e) => return Err(format!("{shown}: {e}")),
        };
        let text = String::from_utf8(bytes).map_err(|e| {
            format!(
                "{shown}: not a shard file (not UTF-8 text: invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )
        })?;
        let header: ShardHeader = ron::from_str(&text)
            .map_err(|e| format!("{shown}: not a shard file, or damaged ({e})"))?;
        if header.format != FORMAT {
            return Err(format!(
                "{shown}: not a shard file (its format is '{}')",
                header.format
            ));
        }
        if header.format_version != FORMAT_VERSION {
            return Err(format!(
                "{shown}: shard file format {} (written by suspension-workbench {}); this \
                 program reads format {FORMAT_VERSION}",
                header.format_version, header.program_version
            ));
        }
        let version = env!("CARGO_PKG_VERSION");
        if header.program_version != version {
            return Err(format!(
                "{shown}: written by suspension-workbench {}, this is {version}; every shard \
                 of a run and its merge must be the same version",
                header.program_version
            ));
        }
        let file: ShardFile =
            ron::from_str(&text).map_err(|e| format!("{shown}: damaged ({e})"))?;
        if outputs_checksum(&file.outputs)? != file.outputs_fnv1a {
            return Err(format!(
                "{shown}: damaged (its outputs do not match their checksum)"
            ));
        }
        if !(1..=file.of).contains(&file.shard) || file.of > MAX_SHARDS {
            return Err(format!(
                "{shown}: damaged (shard {} of {})",
                file.shard, file.of
            ));
        }
        Ok(file)
    }
}

/// The part of `project`'s run `run --shard` asked for, into `out` (prepared); the exit
/// status.
pub(crate) fn run_shard(
    project: &Project,
    project_path: &Path,
    analyses: &[Analysis],
    shard: Shard,
    out: OutDir,
    shown: &Path,
) -> i32 {
    let started = Instant::now();
    let origin = project_path.display().to_string();
    let planned = match plan_run(project, analyses, shard.n) {
        Ok(p) => p,
        Err(e) => return bad_input(&format!("{origin}: {e}")),
    };
    let mine: HashSet<JobId> = planned
        .jobs
        .iter()
        .zip(&planned.part)
        .filter(|(_, p)| **p + 1 == shard.k)
        .map(|(j, _)| job_id(j))
        .collect();
    let series = cli::series_files(project, analyses);
    let kinds: Vec<ResultKind> = series.iter().map(|s| s.0).collect();
    let parts = PartFiles::new(out.staging(), project, &kinds);
    let sink_for = |job: &Job| parts.sink_for(job);
    let report = |p: &Progress| {
        if p.done == p.total {
            cli::report_done(p, started);
        }
    };
    let cancel = AtomicBool::new(false);
    let select = |j: &Job| mine.contains(&job_id(j));
    let ran = match runner::run_part_to(
        project,
        analyses,
        &select,
        Some(&sink_for),
        &report,
        &cancel,
    ) {
        Ok(r) => r,
        Err(e) => return cli::run_failed(&origin, e),
    };
    // Whether every number is finite is checked on the whole assembly: by the merge.
    let written = (|| {
        let mut outputs = ran.outputs;
        outputs.sort_by_key(output_id);
        let mut part_files = Vec::new();
        for j in planned
            .jobs
            .iter()
            .filter(|j| select(j) && parts.has_part(j.key))
        {
            let name = PartFiles::part_name(j.key);
            let path = out.staging().join(&name);
            let len = std::fs::metadata(&path)
                .map_err(|e| format!("{}: {e}", path.display()))?
                .len();
            part_files.push((name, len));
        }
        part_files.sort();
        let text = project::try_to_ron_string(project)
            .map_err(|e| format!("{origin}: cannot write the project: {e}"))?;
        let file = ShardFile {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            shard: shard.k,
            of: shard.n,
            analyses: analyses.iter().map(|a| a.id().to_string()).collect(),
            plan_hash: format!("{:016x}", planned.hash),
            plan_jobs: planned.jobs.len(),
            project: text,
            parts: part_files,
            outputs_fnv1a: outputs_checksum(&outputs)?,
            outputs,
        };
        let mut timings = cli::timings_json(started, &ran.timings);
        timings.insert("project_file".into(), origin.clone().into());
        timings.insert("shard".into(), format!("{}/{}", shard.k, shard.n).into());
        timings.insert("jobs".into(), mine.len().into());
        let timings = serde_json::to_string_pretty(&timings).unwrap_or_default() + "\n";
        out.write("timings.json", timings.as_bytes())?;
        out.write(SHARD_FILE, file.to_text()?.as_bytes())?;
        out.commit()
    })();
    match written {
        Ok(()) => {
            tell!(
                "wrote shard {} of {} ({} of the plan's {} jobs) to {} in {:.2} s",
                shard.k,
                shard.n,
                mine.len(),
                planned.jobs.len(),
                shown.display(),
                started.elapsed().as_secs_f64()
            );
            EXIT_OK
        }
        Err(e) => {
            tell!("error: {e}");
            cli::EXIT_FAILURE
        }
    }
}

/// The shards of one run, read and checked against each other.
struct Shards {
    /// Folder and file, by K.
    shards: Vec<(PathBuf, ShardFile)>,
    project: Project,
    analyses: Vec<Analysis>,
}

/// Read every shard of `dirs`: one plan (same version, project, analyses, N and plan),
/// every K once.
fn read_shards(dirs: &[PathBuf]) -> Result<Shards, String> {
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
    let project = project::load_and_validate_str(&text, &origin).map_err(|e| e.to_string())?;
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
    let series = cli::series_files(&project, &analyses);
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
    if let Err(code) = cli::check_finite(&project, &results, &origin) {
        return code;
    }
    let estimate = pipeline::estimate(&project, &analyses);
    let mut timings = cli::timings_json(started, &[]);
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
    let run = cli::Finished {
        project: &project,
        analyses: &analyses,
        results: &results,
        estimate: &estimate,
        series: &series,
    };
    let join = |kind: ResultKind, dest: &Path| parts.join(kind, dest);
    cli::finish(out, &run, &join, timings, out_path, started)
}

/// That shard `file` of `dir` holds exactly the outputs of its part of `planned`, and the
/// part files of its time-series jobs at the lengths it wrote them.
fn check_part(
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
    let listed: Vec<&String> = file.parts.iter().map(|(name, _)| name).collect();
    if listed != expected.iter().collect::<Vec<_>>() {
        return Err(format!(
            "{shown}: {what} is damaged (its list of time-series parts is not its part's)"
        ));
    }
    for (name, len) in &file.parts {
        let path = dir.join(name);
        match std::fs::metadata(&path) {
            Ok(m) if m.len() == *len => {}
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{FrPoint, NoiseOutcome};
    use std::sync::Arc;

    #[test]
    fn shard_specs_parse_within_their_limits() {
        assert_eq!(parse_shard("1/1"), Ok(Shard { k: 1, n: 1 }));
        assert_eq!(parse_shard("3/8"), Ok(Shard { k: 3, n: 8 }));
        assert_eq!(
            parse_shard("10000/10000"),
            Ok(Shard {
                k: 10_000,
                n: 10_000
            })
        );
        for bad in [
            "0/3", "4/3", "1/10001", "3", "a/b", "1/", "/2", "-1/2", " 1/2", "1/2/3",
        ] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn job_outputs_round_trip_exactly_through_the_shard_format() {
        let awkward = [
            0.1,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -1.234_567_890_123_456_7e-300,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        let point = |x: f64| FrPoint {
            f_hz: x,
            variance_gain: [x; 4],
            first_harmonic: [x, 1.0, 2.0, 3.0],
            phase_rad: [-x; 4],
        };
        let key = |kind, hash| ResultKey { kind, hash };
        let mut outputs: Vec<JobOutput> = awkward
            .iter()
            .enumerate()
            .map(|(slot, &x)| JobOutput {
                key: key(ResultKind::Alg1, u64::MAX - slot as u64),
                variant: Some("a \"quoted\" name, with\nnewline".into()),
                output: Output::Alg1Point {
                    slot,
                    point: point(x),
                },
            })
            .collect();
        outputs.push(JobOutput {
            key: key(ResultKind::Tradeoff, 7),
            variant: None,
            output: Output::TradeoffPoint {
                slot: 2,
                points: awkward.iter().map(|&x| point(x)).collect::<Vec<_>>().into(),
            },
        });
        let summary = crate::analysis::TimeSummary {
            peak: [f64::INFINITY; 5],
            rms: [0.1; 5],
            window_s: 1.0,
            min_fn_n: f64::NEG_INFINITY,
            lift_off_s: 0.0,
            end_stop_s: 0.0,
            zdef_min_m: -0.0,
            zdef_max_m: 1e300,
            run_s: 1.0,
            comfort: crate::analysis::weighting::ComfortMeter::new(1e-3).finish(),
            tire_load_rms_ratio: 0.2,
            low_load_s: 0.0,
        };
        let mut o = NoiseOutcome {
            test: crate::analysis::TimeTest {
                series: Default::default(),
                summary,
            },
            alg2: Default::default(),
            psd: Default::default(),
            energy_zdd: f64::NAN,
            energy_wzdd: 1.0 / 7.0,
            energy_zdeft: 5e-324,
        };
        o.alg2.f_hz = awkward.to_vec();
        o.psd.road = awkward.to_vec();
        o.test.series.t_s = awkward.to_vec();
        outputs.push(JobOutput {
            key: key(ResultKind::Iso(3), 9),
            variant: Some("v".into()),
            output: Output::Iso {
                test: "class C".into(),
                outcome: Arc::new(o),
            },
        });
        let file = ShardFile {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            shard: 1,
            of: 1,
            analyses: vec!["alg1".into()],
            plan_hash: "0".into(),
            plan_jobs: 0,
            project: "(\n    name: \"x\",\n)\n".into(),
            parts: vec![],
            outputs_fnv1a: outputs_checksum(&outputs).unwrap_or_default(),
            outputs,
        };
        let text = file.to_text().unwrap_or_default();
        let back: ShardFile = ron::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        // Bit for bit (NaN included): the debug form of f64 is exact, so compare it, and
        // the checksum re-computed from what was read.
        assert_eq!(format!("{:?}", back.outputs), format!("{:?}", file.outputs));
        assert_eq!(
            outputs_checksum(&back.outputs),
            Ok(file.outputs_fnv1a.clone())
        );
        let bits = |v: &[JobOutput]| -> Vec<u64> {
            v.iter()
                .filter_map(|o| match &o.output {
                    Output::Alg1Point { point, .. } => Some(point.f_hz.to_bits()),
                    _ => None,
                })
                .collect()
        };
        let expected: Vec<u64> = awkward.iter().map(|x| x.to_bits()).collect();
        // NaN's payload is not kept, its sign is.
        let canonical = |b: &[u64]| -> Vec<u64> {
            b.iter()
                .map(|&b| {
                    let x = f64::from_bits(b);
                    if x.is_nan() {
                        (if x.is_sign_negative() {
                            -f64::NAN
                        } else {
                            f64::NAN
                        })
                        .to_bits()
                    } else {
                        b
                    }
                })
                .collect()
        };
        assert_eq!(canonical(&bits(&back.outputs)), canonical(&expected));
        assert_eq!(back.project, file.project);
    }

    #[test]
    fn parts_are_disjoint_balanced_and_cover_the_plan() {
        let p = crate::project::examples::default_project();
        let analyses = [Analysis::Alg1, Analysis::Bump, Analysis::Tradeoff];
        let planned = plan_run(&p, &analyses, 3).unwrap_or_else(|e| panic!("{e}"));
        let jobs = &planned.jobs;
        assert!(jobs.len() > 30);
        let load = |k: usize| -> f64 {
            jobs.iter()
                .zip(&planned.part)
                .filter(|(_, p)| **p == k)
                .map(|(j, _)| j.cost_steps)
                .sum()
        };
        let loads: Vec<f64> = (0..3).map(load).collect();
        let largest = jobs.iter().map(|j| j.cost_steps).fold(0.0, f64::max);
        let (lo, hi) = (
            loads.iter().copied().fold(f64::INFINITY, f64::min),
            loads.iter().copied().fold(0.0, f64::max),
        );
        assert!(hi - lo <= largest, "{loads:?}, largest job {largest}");
        // Every job in exactly one part, the same parts on every planning.
        assert!(planned.part.iter().all(|&k| k < 3));
        let again = plan_run(&p, &analyses, 3).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(again.part, planned.part);
        assert_eq!(again.hash, planned.hash);
        // More parts than jobs: some are empty, none gets two jobs.
        let many = partition(jobs, jobs.len() + 5);
        let distinct: HashSet<usize> = many.iter().copied().collect();
        assert_eq!(distinct.len(), jobs.len());
    }
}
