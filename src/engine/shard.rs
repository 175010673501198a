//! The plan of a run split over machines: part K of N disjoint parts of a run's jobs.
//!
//! The plan is a pure function of the project and the analyses, so every shard plans the
//! whole run and keeps its own part: the jobs sorted by work estimate (largest first, then
//! by result key and slot), each given to the part with the least work so far (the lowest
//! K on a tie) — stable, and the same on every machine and thread count.
//!
//! Nothing here knows what a job computes: any plan is partitioned, so analyses added to
//! the plan need no change here. Writing a part and merging the parts are the command
//! line's (`run --shard K/N`, `merge`).

use crate::pipeline::keys::fnv1a;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::fmt::Write as _;

use crate::pipeline::Analysis;
use crate::pipeline::{
    self, Job, JobOutput, Output, Request, ResultKey, ResultKind, ResultStore, Work,
};
use crate::project::Project;

/// Part `k` of `n` (both from 1: `1 <= k <= n`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

/// The most parts a run is split into.
pub const MAX_SHARDS: usize = 10_000;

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
        Work::Noise { .. } | Work::Bump { .. } | Work::Iso { .. } | Work::Loops { .. } => 0,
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
        | (Output::Loops(_), K::Loops)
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
    fnv1a(text.as_bytes())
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
pub struct Planned {
    pub store: ResultStore,
    pub jobs: Vec<Job>,
    /// [`plan_hash`] of the jobs.
    pub hash: u64,
    /// The part (0-based) of each job.
    pub part: Vec<usize>,
}

/// Plan the whole run of `analyses` of `project` and split it into `n` parts.
pub fn plan_run(project: &Project, analyses: &[Analysis], n: usize) -> Result<Planned, String> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
