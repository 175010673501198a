//! Background simulation jobs.
//!
//! Every analysis runs on the rayon pool, never on the UI thread. A run is a set of small
//! tasks (one Algorithm 1 frequency, one time test, one trade-off damping); each sends its
//! result through a channel as soon as it is computed, so a frequency response fills in
//! while it runs. Work is grouped by the cache key of the result it contributes to; each
//! group (a batch) has its own cancel flag, which the engine checks inside its loops. A new
//! run keeps the batches it still wants (an edit of one variant does not restart the
//! others' long time tests) and cancels the rest; messages of a cancelled batch are dropped.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use super::engine::{self, FrPoint, Model, NoiseOutcome, NoiseRoad, SimError, TimeTest};
use super::results::PreparedTime;
use crate::project::{Settings, Vehicle};

/// One result of a worker.
pub enum JobMsg {
    Alg1Point {
        key: u64,
        index: usize,
        point: FrPoint,
    },
    Noise {
        key: u64,
        outcome: Arc<NoiseOutcome>,
        prepared: Arc<PreparedTime>,
    },
    Bump {
        key: u64,
        test: Arc<TimeTest>,
        prepared: Arc<PreparedTime>,
    },
    TradeoffPoint {
        key: u64,
        index: usize,
        energies: (f64, f64),
    },
    Failed {
        key: u64,
        what: String,
        error: String,
    },
}

struct Envelope {
    key: u64,
    /// Batch the sending task belonged to (a key cancelled and planned again gets a new one).
    batch: u64,
    msg: Option<JobMsg>,
    /// Work done by the task that sent this, in the units of `RunProgress::total_cost`.
    cost: f64,
    label: Arc<str>,
}

/// What a run is doing, for the progress bar.
#[derive(Clone, Debug)]
pub struct RunProgress {
    pub started: Instant,
    pub total_cost: f64,
    pub done_cost: f64,
    pub tasks_total: usize,
    pub tasks_done: usize,
    /// Analysis and variant of the last finished task, e.g. "Algorithm 1 · skyhook".
    pub current: String,
}

impl RunProgress {
    pub fn fraction(&self) -> f32 {
        if self.total_cost <= 0.0 {
            return 1.0;
        }
        (self.done_cost / self.total_cost).clamp(0.0, 1.0) as f32
    }

    /// Estimated time left, from the rate so far.
    pub fn time_left(&self) -> Option<Duration> {
        let f = self.fraction() as f64;
        if f.is_nan() || f <= 0.02 {
            return None;
        }
        let elapsed = self.started.elapsed().as_secs_f64();
        Some(Duration::from_secs_f64(elapsed * (1.0 - f) / f))
    }
}

/// A planned task, before it is spawned.
pub enum Task {
    Alg1 {
        key: u64,
        variant: String,
        model: Arc<Model>,
        index: usize,
        f_hz: f64,
    },
    Noise {
        key: u64,
        variant: String,
        model: Arc<Model>,
    },
    Bump {
        key: u64,
        variant: String,
        model: Arc<Model>,
    },
    Tradeoff {
        key: u64,
        vehicle: Arc<Vehicle>,
        index: usize,
        c: f64,
    },
}

impl Task {
    /// Cache key of the result this task contributes to.
    pub fn key(&self) -> u64 {
        match self {
            Task::Alg1 { key, .. }
            | Task::Noise { key, .. }
            | Task::Bump { key, .. }
            | Task::Tradeoff { key, .. } => *key,
        }
    }

    /// Integration steps, the engine's own measure of the work.
    fn cost(&self, s: &Settings) -> f64 {
        let dt = s.dt_s.max(1e-9);
        match self {
            Task::Alg1 { model, f_hz, .. } => engine::alg1::cost_steps(model, s, *f_hz) as f64,
            Task::Noise { .. } => s.noise.duration_s / dt,
            Task::Bump { .. } => s.bump.duration_s / dt,
            Task::Tradeoff { vehicle, c, .. } => {
                let model = Model::passive("trade-off", crate::model::Plant::new(vehicle), *c);
                engine::sine_grid(&s.sine_sweep)
                    .iter()
                    .map(|f| engine::alg1::cost_steps(&model, s, *f) as f64)
                    .sum()
            }
        }
    }

    fn label(&self) -> String {
        match self {
            Task::Alg1 { variant, .. } => format!("Algorithm 1 · {variant}"),
            Task::Noise { variant, .. } => format!("Random road · {variant}"),
            Task::Bump { variant, .. } => format!("Bump · {variant}"),
            Task::Tradeoff { vehicle, .. } => format!("Trade-off · {}", vehicle.name),
        }
    }
}

/// The tasks still outstanding for one cache key.
struct Batch {
    id: u64,
    cancel: Arc<AtomicBool>,
    outstanding: usize,
    cost_left: f64,
}

pub struct Jobs {
    tx: Sender<Envelope>,
    rx: Receiver<Envelope>,
    /// In-flight work by cache key.
    batches: HashMap<u64, Batch>,
    next_batch: u64,
    pub progress: Option<RunProgress>,
    ctx: egui::Context,
    /// Tasks executing on the pool right now (queued ones not counted).
    active: Arc<AtomicUsize>,
}

impl Jobs {
    pub fn new(ctx: egui::Context) -> Jobs {
        let (tx, rx) = channel();
        Jobs {
            tx,
            rx,
            batches: HashMap::new(),
            next_batch: 0,
            progress: None,
            ctx,
            active: Arc::new(AtomicUsize::new(0)),
        }
    }

    pub fn is_running(&self) -> bool {
        self.progress.is_some()
    }

    /// Whether work for the result with cache key `key` is queued or running.
    pub fn in_flight(&self, key: u64) -> bool {
        self.batches.contains_key(&key)
    }

    /// Worker tasks still executing (a cancelled run's tasks leave within one engine check).
    pub fn active_workers(&self) -> usize {
        self.active.load(Ordering::Relaxed)
    }

    /// Stop the current run: workers see the flag within one engine check, queued tasks
    /// return at once, and anything they still send is dropped.
    pub fn cancel(&mut self) {
        for b in self.batches.values() {
            b.cancel.store(true, Ordering::Relaxed);
        }
        self.batches.clear();
        self.progress = None;
    }

    /// Run `tasks`. Batches in flight whose key is planned again go on (their tasks are not
    /// spawned twice); every other batch is cancelled. An empty plan changes nothing.
    pub fn start(&mut self, tasks: Vec<Task>, settings: &Settings) {
        if tasks.is_empty() {
            return;
        }
        let wanted: HashSet<u64> = tasks.iter().map(Task::key).collect();
        self.batches.retain(|key, b| {
            let keep = wanted.contains(key);
            if !keep {
                b.cancel.store(true, Ordering::Relaxed);
            }
            keep
        });
        let settings = Arc::new(settings.clone());
        let tasks: Vec<Task> = tasks
            .into_iter()
            .filter(|t| !self.batches.contains_key(&t.key()))
            .collect();
        let kept_cost: f64 = self.batches.values().map(|b| b.cost_left).sum();
        let kept_tasks: usize = self.batches.values().map(|b| b.outstanding).sum();
        let new_cost: f64 = tasks.iter().map(|t| t.cost(&settings)).sum();
        self.progress = Some(RunProgress {
            started: Instant::now(),
            total_cost: kept_cost + new_cost,
            done_cost: 0.0,
            tasks_total: kept_tasks + tasks.len(),
            tasks_done: 0,
            current: "starting".into(),
        });
        let road: Arc<OnceLock<Arc<NoiseRoad>>> = Arc::new(OnceLock::new());
        // Long time tests first so that they overlap with the many short sine points.
        let mut tasks = tasks;
        tasks.sort_by_key(|t| match t {
            Task::Noise { .. } => 0,
            Task::Bump { .. } => 1,
            Task::Alg1 { .. } => 2,
            Task::Tradeoff { .. } => 3,
        });
        for task in tasks {
            let key = task.key();
            let cost = task.cost(&settings);
            let next_id = self.next_batch;
            let batch = self.batches.entry(key).or_insert_with(|| Batch {
                id: next_id,
                cancel: Arc::new(AtomicBool::new(false)),
                outstanding: 0,
                cost_left: 0.0,
            });
            if batch.id == next_id {
                self.next_batch += 1;
            }
            batch.outstanding += 1;
            batch.cost_left += cost;
            let (batch_id, cancel) = (batch.id, batch.cancel.clone());
            let tx = self.tx.clone();
            let ctx = self.ctx.clone();
            let settings = settings.clone();
            let road = road.clone();
            let label: Arc<str> = task.label().into();
            let active = self.active.clone();
            rayon::spawn(move || {
                if cancel.load(Ordering::Relaxed) {
                    return;
                }
                active.fetch_add(1, Ordering::Relaxed);
                let what = label.to_string();
                // A panic in a worker must neither abort the program (rayon's default for
                // `spawn`) nor leave the run waiting for a task that never reports.
                let msg = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_task(task, &settings, &road, &cancel)
                }))
                .unwrap_or_else(|panic| {
                    let why = panic
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown cause".into());
                    Ok(JobMsg::Failed {
                        key,
                        what,
                        error: format!("internal error: {why}"),
                    })
                });
                active.fetch_sub(1, Ordering::Relaxed);
                if matches!(msg, Err(SimError::Cancelled)) || cancel.load(Ordering::Relaxed) {
                    return;
                }
                let _ = tx.send(Envelope {
                    key,
                    batch: batch_id,
                    msg: msg.ok(),
                    cost,
                    label,
                });
                ctx.request_repaint();
            });
        }
    }

    /// Messages of the current run that arrived since the last call. Never blocks.
    pub fn poll(&mut self) -> Vec<JobMsg> {
        let mut out = Vec::new();
        while let Ok(env) = self.rx.try_recv() {
            let Some(b) = self.batches.get_mut(&env.key) else {
                continue;
            };
            if b.id != env.batch {
                continue;
            }
            b.outstanding = b.outstanding.saturating_sub(1);
            b.cost_left -= env.cost;
            if b.outstanding == 0 {
                self.batches.remove(&env.key);
            }
            if let Some(p) = &mut self.progress {
                p.done_cost += env.cost;
                p.tasks_done += 1;
                p.current = env.label.to_string();
            }
            if let Some(m) = env.msg {
                out.push(m);
            }
        }
        if self.batches.is_empty() {
            self.progress = None;
        }
        out
    }
}

fn run_task(
    task: Task,
    settings: &Settings,
    road: &OnceLock<Arc<NoiseRoad>>,
    cancel: &AtomicBool,
) -> Result<JobMsg, SimError> {
    let failed = |key: u64, what: String, e: SimError| {
        if e == SimError::Cancelled {
            Err(e)
        } else {
            Ok(JobMsg::Failed {
                key,
                what,
                error: e.to_string(),
            })
        }
    };
    match task {
        Task::Alg1 {
            key,
            variant,
            model,
            index,
            f_hz,
        } => match engine::alg1_point(&model, settings, f_hz, cancel) {
            Ok(point) => Ok(JobMsg::Alg1Point { key, index, point }),
            Err(e) => failed(key, format!("{variant}: Algorithm 1 at {f_hz:.3} Hz"), e),
        },
        Task::Noise {
            key,
            variant,
            model,
        } => {
            let road = road.get_or_init(|| Arc::new(engine::noise_road(settings)));
            match engine::noise_test(&model, road, settings, cancel) {
                Ok(outcome) => {
                    let prepared = Arc::new(PreparedTime::from_series(&outcome.test.series));
                    Ok(JobMsg::Noise {
                        key,
                        outcome: Arc::new(outcome),
                        prepared,
                    })
                }
                Err(e) => failed(key, format!("{variant}: random road"), e),
            }
        }
        Task::Bump {
            key,
            variant,
            model,
        } => match engine::bump_test(&model, settings, cancel) {
            Ok(test) => {
                let prepared = Arc::new(PreparedTime::from_series(&test.series));
                Ok(JobMsg::Bump {
                    key,
                    test: Arc::new(test),
                    prepared,
                })
            }
            Err(e) => failed(key, format!("{variant}: bump"), e),
        },
        Task::Tradeoff {
            key,
            vehicle,
            index,
            c,
        } => match engine::tradeoff_point(&vehicle, c, settings, cancel) {
            Ok(energies) => Ok(JobMsg::TradeoffPoint {
                key,
                index,
                energies,
            }),
            Err(e) => failed(key, format!("trade-off at c = {c:.0} N·s/m"), e),
        },
    }
}
