//! Runs: the engine's jobs scheduled on a worker pool, their outputs collected in the
//! engine's result store, and the store assembled by the engine when outputs arrive.
//!
//! The pool has one thread per core, each below the window's scheduling priority (Linux,
//! nice 10): the window's thread and its renderer's (a software rasteriser's too) win
//! every core they need for a frame, and the run has every core the rest of the time.
//! With frames paced during runs (`frame_stats.rs`) a frame costs about what it costs with
//! the machine idle, so a click or a keystroke shows within one or two frames. Jobs wait
//! in one queue; the jobs of the newest run go to its front, so the variant just edited
//! runs first even while an older run's long time tests are queued. The optimal bound's
//! optimisations (seconds to minutes each) have a queue and a pool of their own, at the
//! lowest priority (nice 19): they use the cores the window's runs leave idle and never
//! hold up an edit's results.
//! Work is grouped by the result it contributes to;
//! each group (a batch) has its own cancel flag, which the engine checks inside its loops.
//! A new run keeps the batches it still wants and cancels the rest; messages of a cancelled
//! batch are dropped.

use std::collections::{HashMap, HashSet, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use suspension_engine::analysis::bound::GroupProgress;
use suspension_engine::pipeline::{
    self, Job, JobError, JobOutput, Plan, Request, ResultKey, ResultStore, Roads, RunResults,
};
use suspension_engine::project::Project;
use suspension_engine::sim::SimError;

use crate::frame_stats::Pace;

/// Results of one kind kept in the cache beyond those in use.
const RESULTS_KEPT: usize = 40;

/// Worker threads of the window's pool: one per core.
pub fn worker_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2)
}

/// The nice value of the window's workers: below the window (0), above the bound's (19).
const WORKER_NICE: i32 = 10;
/// The nice value of the bound's workers: the lowest priority.
const BOUND_NICE: i32 = 19;

/// Lower the calling thread's scheduling priority to `nice`.
#[cfg(target_os = "linux")]
fn below_window(nice: i32) {
    // SAFETY: `gettid` has no preconditions; `setpriority` on our own thread id only
    // changes this thread's nice value and reports failure through its return value,
    // which is ignored (the worker then simply keeps the normal priority).
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::id_t;
        libc::setpriority(libc::PRIO_PROCESS, tid, nice);
    }
}

#[cfg(not(target_os = "linux"))]
fn below_window(_nice: i32) {}

/// The pool of the long background jobs: one thread per core (at most
/// `MAX_CONCURRENT_BOUNDS`, each holding its optimisation's memory), all at the lowest
/// priority.
fn long_pool() -> &'static rayon::ThreadPool {
    static POOL: OnceLock<rayon::ThreadPool> = OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(
                worker_threads().min(suspension_engine::project::limits::MAX_CONCURRENT_BOUNDS),
            )
            .thread_name(|i| format!("bound-worker-{i}"))
            .start_handler(|_| below_window(BOUND_NICE))
            .build()
            .unwrap_or_else(|_| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .expect("a worker thread")
            })
    })
}

/// Whether a job runs on the long jobs' pool.
fn is_long(job: &Job) -> bool {
    matches!(job.work, pipeline::Work::BoundPoint { .. })
}

/// The process-wide worker pool (its threads are created once).
fn pool() -> &'static rayon::ThreadPool {
    static POOL: OnceLock<rayon::ThreadPool> = OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(worker_threads())
            .thread_name(|i| format!("sim-worker-{i}"))
            .start_handler(|_| below_window(WORKER_NICE))
            .build()
            .unwrap_or_else(|_| {
                // Building a pool only fails when threads cannot be spawned at all.
                rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .expect("a worker thread")
            })
    })
}

enum Outcome {
    Done(JobOutput),
    Failed(JobError),
}

struct Envelope {
    key: ResultKey,
    batch: u64,
    slot: usize,
    outcome: Option<Outcome>,
    cost: f64,
    /// The integration steps a bound's group took.
    steps: Option<f64>,
    label: Arc<str>,
}

/// What a run is doing, for the progress bar.
#[derive(Clone, Debug)]
pub struct RunProgress {
    pub started: Instant,
    /// Work of the run in integration steps (the jobs' own estimates).
    pub total_cost: f64,
    pub done_cost: f64,
    pub tasks_total: usize,
    pub tasks_done: usize,
    /// Analysis and variant of the last finished job, e.g. "Algorithm 1 · skyhook".
    pub current: String,
    /// The jobs running now, as the workers report them.
    pub running: Arc<Running>,
    /// The optimal bound's groups, which count their own steps: what they have done
    /// counts before they finish. A finished group's counter reads [`FINISHED`] (its whole
    /// estimate is then in `done_cost`).
    pub partial: Vec<BoundGroup>,
    /// The bound's groups finished in this run: the steps they took, and their estimates
    /// (in `done_cost`).
    pub bound_done_steps: f64,
    pub bound_done_cost: f64,
}

/// An optimal bound's group in a run's progress.
#[derive(Clone, Debug)]
pub struct BoundGroup {
    /// The result it fills, its step counter and its estimate in steps.
    key: ResultKey,
    progress: Arc<GroupProgress>,
    cost: f64,
    /// Its counter when this run's progress started (a group carried over from an
    /// earlier run has steps that this run's rate must not count).
    at_start: f64,
}

/// The jobs running now: their ids, what each is computing and when it started.
#[derive(Debug, Default)]
pub struct Running {
    jobs: Mutex<Vec<(u64, Job, Instant)>>,
    next: AtomicU64,
}

impl Running {
    fn start(&self, job: &Job) -> u64 {
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut j) = self.jobs.lock() {
            j.push((id, job.clone(), Instant::now()));
        }
        id
    }

    fn end(&self, id: u64) {
        if let Ok(mut j) = self.jobs.lock() {
            j.retain(|(i, ..)| *i != id);
        }
    }

    /// How many jobs are running.
    fn count(&self) -> usize {
        self.jobs.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// What is being computed now: the newest job of the window's pool and the bound's
    /// group, e.g. "Algorithm 1 · skyhook · Optimal bound · w = 0.40 (2 of 5 in its group)".
    pub fn label(&self) -> Option<String> {
        let jobs = self.jobs.lock().ok()?;
        let newest = |long: bool| {
            jobs.iter()
                .filter(|(_, j, _)| is_long(j) == long)
                .max_by_key(|(_, _, t)| *t)
                .map(|(_, j, _)| j.live_label())
        };
        let parts: Vec<String> = [newest(false), newest(true)]
            .into_iter()
            .flatten()
            .collect();
        (!parts.is_empty()).then(|| parts.join(" · "))
    }
}

/// A live group as read for one frame: its steps now and the group.
struct Live<'a> {
    done: f64,
    group: &'a BoundGroup,
}

/// The live groups' sums for one frame: steps done, the revised work (a group past its
/// estimate is taken to need a quarter more than it has done) and the estimates.
struct LiveSums {
    done: f64,
    work: f64,
    cost: f64,
}

/// A group's step counter once it has reported.
pub const FINISHED: u64 = u64::MAX;

/// Seconds a run goes before its time left is estimated from the rates measured.
const RATE_AFTER_S: f64 = 1.5;

impl RunProgress {
    /// The bound's groups still running, read once: the steps each has done and its
    /// estimate (one reading per frame, so that a group finishing meanwhile cannot count
    /// in one figure and not in the other).
    fn live_groups(&self) -> Vec<Live<'_>> {
        self.partial
            .iter()
            .filter_map(|g| match g.progress.steps.load(Ordering::Relaxed) {
                FINISHED => None,
                n => Some(Live {
                    done: n as f64,
                    group: g,
                }),
            })
            .collect()
    }

    /// The share of the work done, never 1 while anything runs (an estimate that proved
    /// short is revised upwards, not held at its end), and the time left from the rates
    /// measured so far (`None` in the first seconds), from one reading of the counters.
    pub fn reading(&self) -> (f32, Option<Duration>) {
        let live = self.live_groups();
        let sums = live.iter().fold(
            LiveSums {
                done: 0.0,
                work: 0.0,
                cost: 0.0,
            },
            |s, g| LiveSums {
                done: s.done + g.done,
                work: s.work + g.group.cost.max(1.25 * g.done),
                cost: s.cost + g.group.cost,
            },
        );
        (self.fraction_of(&sums), self.time_left_of(&live, &sums))
    }

    fn fraction_of(&self, sums: &LiveSums) -> f32 {
        let total = self.total_cost - sums.cost + sums.work;
        if total <= 0.0 {
            return 0.0;
        }
        ((self.done_cost + sums.done) / total).clamp(0.0, 0.99) as f32
    }

    /// The window's pool and the bound's run side by side, each at the rate it has shown:
    /// the answer is the later of the two, and never less than the longest running group
    /// needs at the rate of one thread.
    fn time_left_of(&self, live: &[Live], sums: &LiveSums) -> Option<Duration> {
        let elapsed = self.started.elapsed().as_secs_f64();
        if elapsed < RATE_AFTER_S {
            return None;
        }
        let bound_total: f64 = self.partial.iter().map(|g| g.cost).sum();
        // The window's pool: its estimated work against its measured rate.
        let short_total = self.total_cost - bound_total;
        let short_done = (self.done_cost - self.bound_done_cost).max(0.0);
        let short_left = if short_total - short_done > 1.0 {
            (short_done > 0.0).then(|| (short_total - short_done) * elapsed / short_done)?
        } else {
            0.0
        };
        // The bound's pool: steps done per second across its threads.
        let bound_left = if sums.cost > 0.0 {
            // Only the steps taken since this progress started.
            let since: f64 = live.iter().map(|g| g.done - g.group.at_start).sum();
            let rate = (self.bound_done_steps + since) / elapsed;
            if rate <= 0.0 {
                return None;
            }
            let left = (sums.work - sums.done).max(0.0) / rate;
            let threads = live.iter().filter(|g| g.done > 0.0).count().max(1) as f64;
            let longest = live
                .iter()
                .map(|g| g.group.cost.max(1.25 * g.done) - g.done)
                .fold(0.0, f64::max);
            left.max(longest * threads / rate)
        } else {
            0.0
        };
        Some(Duration::from_secs_f64(short_left.max(bound_left)))
    }
}

struct Batch {
    id: u64,
    cancel: Arc<AtomicBool>,
    outstanding: usize,
    cost_left: f64,
    /// Jobs of the batch not finished yet, and of its coarse Algorithm 1 pass, counted down
    /// by the workers: the job that completes either asks for its redraw sooner.
    left: Arc<AtomicUsize>,
    coarse_left: Arc<AtomicUsize>,
    /// Slots of the result its queued or running jobs fill.
    slots: HashSet<usize>,
}

/// The slot of the result a job fills (0 for a time test).
fn slot_of(job: &Job) -> usize {
    match job.work {
        pipeline::Work::Alg1Point { slot, .. }
        | pipeline::Work::TradeoffPoint { slot, .. }
        | pipeline::Work::PlanePoint { slot, .. }
        | pipeline::Work::BoundPoint { slot, .. } => slot,
        pipeline::Work::Noise { .. }
        | pipeline::Work::Bump { .. }
        | pipeline::Work::Iso { .. }
        | pipeline::Work::Loops { .. } => 0,
    }
}

struct Queued {
    job: Job,
    batch: u64,
    cancel: Arc<AtomicBool>,
    left: Arc<AtomicUsize>,
    /// `Some` for a job of the coarse Algorithm 1 pass.
    coarse_left: Option<Arc<AtomicUsize>>,
}

pub struct Runs {
    tx: Sender<Envelope>,
    rx: Receiver<Envelope>,
    queue: Arc<Mutex<VecDeque<Queued>>>,
    /// The long jobs' queue (see [`long_pool`]).
    long_queue: Arc<Mutex<VecDeque<Queued>>>,
    batches: HashMap<ResultKey, Batch>,
    next_batch: u64,
    pub progress: Option<RunProgress>,
    ctx: egui::Context,
    roads: Arc<Roads>,
    /// Job outputs by result key.
    store: ResultStore,
    /// The engine's assembly of `store` for the current project.
    assembled: Arc<RunResults>,
    needs_assembly: bool,
    /// Variant names by current result key, rebuilt after the project changes.
    names: Option<HashMap<ResultKey, Arc<str>>>,
    /// Results the current (or last) run computes, to report its failures only.
    run_keys: HashSet<ResultKey>,
    /// The jobs running now (shared with the workers).
    running: Arc<Running>,
    /// Every job started, as (variant, analysis), for tests and benchmarks.
    pub started_log: Vec<(Option<String>, pipeline::Analysis)>,
    /// The redraw pace the renderer sustains (frame_stats.rs).
    pace: Arc<Pace>,
}

impl Runs {
    pub fn new(ctx: egui::Context, pace: Arc<Pace>) -> Runs {
        let (tx, rx) = channel();
        Runs {
            tx,
            rx,
            queue: Arc::new(Mutex::new(VecDeque::new())),
            long_queue: Arc::new(Mutex::new(VecDeque::new())),
            batches: HashMap::new(),
            next_batch: 0,
            progress: None,
            ctx,
            roads: Arc::new(Roads::default()),
            store: ResultStore::default(),
            assembled: Arc::new(RunResults::default()),
            needs_assembly: true,
            names: None,
            run_keys: HashSet::new(),
            running: Arc::new(Running::default()),
            started_log: Vec::new(),
            pace,
        }
    }

    pub fn is_running(&self) -> bool {
        self.progress.is_some()
    }

    /// Whether work for `key` is queued or running.
    pub fn in_flight(&self, key: ResultKey) -> bool {
        self.batches.contains_key(&key)
    }

    /// Worker jobs executing right now (a cancelled run's jobs leave within one check).
    pub fn active_workers(&self) -> usize {
        self.running.count()
    }

    /// What the engine assembled for the project as last refreshed.
    pub fn results(&self) -> &Arc<RunResults> {
        &self.assembled
    }

    /// The project changed: assemble again at the next refresh (stale flags change).
    pub fn invalidate(&mut self) {
        self.needs_assembly = true;
        self.names = None;
    }

    /// The variant name each current result key stands for (a job keeps the name it was
    /// planned with; a variant renamed meanwhile files its result under its new name).
    fn current_names(&mut self, project: &Project) -> &HashMap<ResultKey, Arc<str>> {
        self.names.get_or_insert_with(|| {
            let mut m = HashMap::new();
            for (i, v) in project.variants.iter().enumerate() {
                for k in pipeline::variant_kinds(project) {
                    if let Some(key) = pipeline::variant_key(project, i, k) {
                        m.insert(key, Arc::<str>::from(v.name.as_str()));
                    }
                }
            }
            m
        })
    }

    /// Assemble the store for `project` if anything changed since the last time.
    pub fn refresh(&mut self, project: &Project) {
        if self.needs_assembly {
            self.assembled = Arc::new(pipeline::assemble(project, &self.store));
            self.needs_assembly = false;
        }
    }

    /// A new or opened project: cancel, and forget which results stood for which name.
    pub fn reset_names(&mut self) {
        self.cancel();
        self.store.forget_names();
        self.invalidate();
    }

    /// Stop the current run: workers see the flag within one engine check, queued jobs
    /// are skipped, and anything they still send is dropped.
    pub fn cancel(&mut self) {
        for (key, b) in &self.batches {
            b.cancel.store(true, Ordering::Relaxed);
            self.store.abandon(*key);
        }
        self.needs_assembly = true;
        self.batches.clear();
        self.progress = None;
        for queue in [&self.queue, &self.long_queue] {
            if let Ok(mut q) = queue.lock() {
                q.clear();
            }
        }
    }

    /// Plan `request` for `project` and start its jobs. Work in flight that the plan asks
    /// for again goes on (no job is started twice); a failed job is planned again. A request
    /// for the whole project (with the trade-off) cancels in-flight work it does not need —
    /// the results of inputs an edit or an undo left behind; a request for some variants
    /// only adds to what runs. Returns the number of jobs started and the plan's problems.
    pub fn start(&mut self, project: &Project, request: &Request) -> (usize, Vec<String>) {
        let Plan {
            jobs,
            needed,
            problems,
        } = pipeline::plan(project, request, &mut self.store);
        if request.tradeoff {
            let store = &mut self.store;
            self.batches.retain(|key, b| {
                let keep = needed.contains(key);
                if !keep {
                    b.cancel.store(true, Ordering::Relaxed);
                    store.abandon(*key);
                }
                keep
            });
            if self.batches.is_empty() {
                self.progress = None;
            }
            self.roads.keep_only(&project.settings);
        }
        let jobs: Vec<Job> = jobs
            .into_iter()
            .filter(|j| {
                self.batches
                    .get(&j.key)
                    .is_none_or(|b| !b.slots.contains(&slot_of(j)))
            })
            .collect();
        if jobs.is_empty() {
            return (0, problems);
        }
        let wanted: HashSet<ResultKey> = jobs
            .iter()
            .map(|j| j.key)
            .chain(self.batches.keys().copied())
            .collect();
        let kept_cost: f64 = self.batches.values().map(|b| b.cost_left).sum();
        let kept_tasks: usize = self.batches.values().map(|b| b.outstanding).sum();
        let new_cost: f64 = jobs.iter().map(|j| j.cost_steps).sum();
        self.run_keys = wanted;
        // Long jobs of the batches kept go on counting (from what they have done); those of
        // batches cancelled above leave the count (their work left `total_cost` with them).
        let old = self.progress.take();
        let partial: Vec<BoundGroup> = old
            .as_ref()
            .map(|p| p.partial.clone())
            .unwrap_or_default()
            .into_iter()
            .filter_map(|g| match g.progress.steps.load(Ordering::Relaxed) {
                FINISHED => None,
                _ if !self.batches.contains_key(&g.key) => None,
                n => Some(BoundGroup {
                    at_start: n as f64,
                    ..g
                }),
            })
            .collect();
        self.progress = Some(RunProgress {
            started: Instant::now(),
            total_cost: kept_cost + new_cost,
            done_cost: 0.0,
            tasks_total: kept_tasks + jobs.len(),
            tasks_done: 0,
            current: "waiting for a worker".into(),
            running: self.running.clone(),
            partial,
            bound_done_steps: 0.0,
            bound_done_cost: 0.0,
        });
        let n = jobs.len();
        let mut front = Vec::with_capacity(n);
        for job in jobs {
            let next_id = self.next_batch;
            let batch = self.batches.entry(job.key).or_insert_with(|| Batch {
                id: next_id,
                cancel: Arc::new(AtomicBool::new(false)),
                outstanding: 0,
                cost_left: 0.0,
                left: Arc::new(AtomicUsize::new(0)),
                coarse_left: Arc::new(AtomicUsize::new(0)),
                slots: HashSet::new(),
            });
            if batch.id == next_id {
                self.next_batch += 1;
            }
            batch.outstanding += 1;
            batch.cost_left += job.cost_steps;
            batch.slots.insert(slot_of(&job));
            batch.left.fetch_add(1, Ordering::Relaxed);
            let coarse =
                matches!(job.work, pipeline::Work::Alg1Point { slot, .. } if slot % 4 == 0);
            if coarse {
                batch.coarse_left.fetch_add(1, Ordering::Relaxed);
            }
            self.started_log
                .push((job.variant.as_deref().map(str::to_string), job.group));
            if let pipeline::Work::BoundPoint { progress, .. } = &job.work
                && let Some(p) = &mut self.progress
            {
                p.partial.push(BoundGroup {
                    key: job.key,
                    progress: progress.clone(),
                    cost: job.cost_steps,
                    at_start: 0.0,
                });
            }
            front.push(Queued {
                batch: batch.id,
                cancel: batch.cancel.clone(),
                left: batch.left.clone(),
                coarse_left: coarse.then(|| batch.coarse_left.clone()),
                job,
            });
        }
        // The newest run's jobs go first, in plan order (the edited variant's coarse
        // Algorithm 1 points lead).
        let (long, short): (Vec<Queued>, Vec<Queued>) =
            front.into_iter().partition(|q| is_long(&q.job));
        let long_n = long.len();
        for (queue, items) in [(&self.queue, short), (&self.long_queue, long)] {
            if let Ok(mut q) = queue.lock() {
                for item in items.into_iter().rev() {
                    q.push_front(item);
                }
            }
        }
        for i in 0..n {
            let (queue, on) = if i < n - long_n {
                (self.queue.clone(), pool())
            } else {
                (self.long_queue.clone(), long_pool())
            };
            let tx = self.tx.clone();
            let ctx = self.ctx.clone();
            let roads = self.roads.clone();
            let running = self.running.clone();
            let pace = self.pace.clone();
            on.spawn(move || {
                let Some(item) = queue.lock().ok().and_then(|mut q| q.pop_front()) else {
                    return;
                };
                let Queued {
                    job,
                    batch,
                    cancel,
                    left,
                    coarse_left,
                } = item;
                let label: Arc<str> = job.label().into();
                let cost = job.cost_steps;
                if cancel.load(Ordering::Relaxed) {
                    return;
                }
                let id = running.start(&job);
                // A panic in a worker must neither abort the program nor leave the run
                // waiting for a job that never reports.
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    job.run(&roads, &cancel)
                }))
                .unwrap_or_else(|panic| {
                    let why = panic
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown cause".into());
                    Err(JobError {
                        what: label.to_string(),
                        error: SimError::Internal(why),
                    })
                });
                running.end(id);
                let steps = match &job.work {
                    pipeline::Work::BoundPoint { progress, .. } => {
                        Some(progress.steps.swap(FINISHED, Ordering::Relaxed) as f64)
                    }
                    _ => None,
                };
                // A cancelled bound group hands back the weights it finished: each is kept
                // under its own key whatever became of the run.
                let kept = matches!(&result, Ok(o) if matches!(o.output, pipeline::Output::BoundPoint { .. }));
                let outcome = match result {
                    Ok(o) => Some(Outcome::Done(o)),
                    Err(e) if e.error == SimError::Cancelled => None,
                    Err(e) => Some(Outcome::Failed(e)),
                };
                if outcome.is_none() || (cancel.load(Ordering::Relaxed) && !kept) {
                    return;
                }
                let _ = tx.send(Envelope {
                    key: job.key,
                    batch,
                    slot: slot_of(&job),
                    outcome,
                    cost,
                    steps,
                    label,
                });
                // Results arrive by the hundred per second; drawing each one would keep the
                // renderer busy (a software renderer spends a good part of a second a
                // frame) and a click waiting behind it. The job that completes a result or
                // the coarse pass of a curve has it drawn half the pace after the last
                // frame, the others a whole pace after it (frame_stats.rs).
                let last = left.fetch_sub(1, Ordering::Relaxed) == 1;
                let coarse_done =
                    coarse_left.is_some_and(|c| c.fetch_sub(1, Ordering::Relaxed) == 1);
                let share = if last || coarse_done { 0.5 } else { 1.0 };
                ctx.request_repaint_after(pace.delay(share));
            });
        }
        (n, problems)
    }

    /// Apply the outputs that arrived since the last call (never blocks). Returns true
    /// when something arrived; the run's failures when it has just finished.
    pub fn poll(&mut self, project: &Project) -> Poll {
        let was_running = self.is_running();
        let mut arrived = false;
        while let Ok(env) = self.rx.try_recv() {
            let b = match self.batches.get_mut(&env.key) {
                Some(b) if b.id == env.batch => b,
                _ => {
                    // The bound's weights of a cancelled run are kept (by their own key).
                    if let Some(Outcome::Done(o)) = env.outcome
                        && matches!(o.output, pipeline::Output::BoundPoint { .. })
                    {
                        self.store.insert(o);
                        arrived = true;
                    }
                    continue;
                }
            };
            b.outstanding = b.outstanding.saturating_sub(1);
            b.cost_left -= env.cost;
            b.slots.remove(&env.slot);
            if b.outstanding == 0 {
                self.batches.remove(&env.key);
            }
            if let Some(p) = &mut self.progress {
                p.done_cost += env.cost;
                if let Some(steps) = env.steps {
                    p.bound_done_steps += steps;
                    p.bound_done_cost += env.cost;
                }
                p.tasks_done += 1;
                p.current = env.label.to_string();
            }
            match env.outcome {
                Some(Outcome::Done(mut o)) => {
                    if o.variant.is_some()
                        && let Some(name) = self.current_names(project).get(&o.key)
                    {
                        o.variant = Some(name.clone());
                    }
                    self.store.insert(o);
                }
                Some(Outcome::Failed(e)) => self.store.fail(env.key, &e),
                None => {}
            }
            arrived = true;
        }
        if arrived {
            self.needs_assembly = true;
        }
        if self.batches.is_empty() {
            self.progress = None;
        }
        let finished = was_running && !self.is_running();
        if finished {
            self.store.prune(project, RESULTS_KEPT);
        }
        let failures = if finished {
            self.store
                .errors
                .iter()
                .filter(|(k, _)| self.run_keys.contains(k))
                .map(|(_, e)| e.clone())
                .collect()
        } else {
            Vec::new()
        };
        Poll {
            arrived,
            finished,
            failures,
        }
    }
}

/// What one poll found.
pub struct Poll {
    pub arrived: bool,
    /// The run ended with this poll.
    pub finished: bool,
    /// Failures of the run that just ended.
    pub failures: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bound's group carried over from an earlier run counts only the steps it took
    /// since this run's progress started in the rate, and all of them in the share done:
    /// 10 s in, 0.1 M of its 1 M steps taken in this run, an estimate of 2 M steps.
    #[test]
    fn a_carried_bound_group_s_earlier_steps_are_not_taken_for_this_run_s_rate() {
        let started = Instant::now() - Duration::from_secs(10);
        let progress = Arc::new(GroupProgress::default());
        progress.steps.store(1_000_000, Ordering::Relaxed);
        let p = RunProgress {
            started,
            total_cost: 2e6,
            done_cost: 0.0,
            tasks_total: 1,
            tasks_done: 0,
            current: String::new(),
            running: Arc::new(Running::default()),
            partial: vec![BoundGroup {
                key: ResultKey {
                    kind: pipeline::ResultKind::Bound,
                    hash: 1,
                },
                progress,
                cost: 2e6,
                at_start: 900_000.0,
            }],
            bound_done_steps: 0.0,
            bound_done_cost: 0.0,
        };
        let (fraction, left) = p.reading();
        assert!((fraction - 0.5).abs() < 1e-6, "share done {fraction}");
        // 1e4 steps/s over the 1 M steps left: 100 s (10 s if the earlier steps counted).
        let left = left.expect("estimated after 10 s").as_secs_f64();
        assert!((left - 100.0).abs() < 1.0, "time left {left} s");
    }
}
