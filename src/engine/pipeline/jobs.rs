//! Jobs: one unit of work each, a pure function of its inputs, and what it outputs.

use crate::analysis::bound::{BoundPoint, Sums, Window};
use crate::analysis::{self, FrPoint, NoiseOutcome, Recording, TimeTest};
use crate::project::{Settings, Vehicle};
use crate::sim::Model;
use crate::sim::SimError;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::keys::ResultKey;
use super::kinds::Analysis;
use super::kinds::RoadOf;
use super::roads::Roads;
use crate::analysis::bound;

/// What one job computes.
#[derive(Clone, Debug)]
pub enum Work {
    /// One frequency of Algorithm 1 (slot `slot` of the variant's grid).
    Alg1Point {
        model: Arc<Model>,
        f_hz: f64,
        slot: usize,
    },
    /// The random-road test of a variant.
    Noise { model: Arc<Model> },
    /// The bump test of a variant.
    Bump { model: Arc<Model> },
    /// ISO 8608 test `test` of a variant; of a measured profile, the content hash of the
    /// file when the job was planned (the run refuses a file changed since).
    Iso {
        model: Arc<Model>,
        test: usize,
        profile_hash: Option<u64>,
    },
    /// One passive damping of the trade-off sweep: Algorithm 1 over the grid.
    TradeoffPoint {
        vehicle: Arc<Vehicle>,
        c: f64,
        /// A half car's rear damping over its front damping (both scaled together).
        rear_ratio: f64,
        slot: usize,
    },
    /// A point of the time-index plane: a passive damping or a variant on the bound's road
    /// and window.
    PlanePoint {
        model: Arc<Model>,
        road: RoadOf,
        window: Window,
        /// The passive damping's slot, or `passive dampings + variant index`.
        slot: usize,
        /// A variant's [`variant_hash`](super::keys::variant_hash).
        variant: Option<u64>,
    },
    /// The damper loop test of a variant's damper.
    Loops { damper: Arc<crate::project::Damper> },
    /// The optimal bounds of one warm-start group of weights (`(slot, weight)`, in the
    /// order solved; `slot` is the first's; see `bound::groups`): from `anchor`, the
    /// group's named weight solved before, or else from the first weight, which is then the
    /// anchor. `base` is the bound's base (`keys::bound_key_and_base`);
    /// `progress` counts the integration steps done so far.
    BoundPoint {
        setup: Arc<analysis::bound::Setup>,
        road: RoadOf,
        chain: Vec<(usize, f64)>,
        slot: usize,
        base: u64,
        anchor: Option<Arc<BoundPoint>>,
        progress: Arc<bound::GroupProgress>,
    },
}

/// One unit of work: a pure function of its inputs.
#[derive(Clone, Debug)]
pub struct Job {
    /// The result this job contributes to.
    pub key: ResultKey,
    /// The variant the result belongs to (none for the trade-off sweep).
    pub variant: Option<Arc<str>>,
    /// The analysis the job was planned for (progress lines and timings).
    pub group: Analysis,
    /// Work estimate in integration steps.
    pub cost_steps: f64,
    pub work: Work,
    pub settings: Arc<Settings>,
}

/// What a job produced (serialisable: a shard of a run stores its outputs, see `shard`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Output {
    Alg1Point {
        slot: usize,
        point: FrPoint,
        /// A half car's other corner and pitch at the same frequency.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        half: Option<Box<crate::analysis::HalfFr>>,
    },
    Noise(Arc<NoiseOutcome>),
    Bump(Arc<TimeTest>),
    TradeoffPoint {
        slot: usize,
        points: Arc<[FrPoint]>,
    },
    /// An ISO test's outcome, with the test's name.
    Iso {
        test: Arc<str>,
        outcome: Arc<NoiseOutcome>,
    },
    PlanePoint {
        slot: usize,
        variant: Option<u64>,
        sums: Sums,
    },
    /// A group's bounds: its first slot, the bound's base, and every point finished with
    /// its slot (all of the group's, or those done before a cancel).
    BoundPoint {
        slot: usize,
        base: u64,
        points: Vec<(usize, Arc<BoundPoint>)>,
    },
    Loops(Arc<crate::mr::DamperLoops>),
}

/// A job's output with the job's identity.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct JobOutput {
    pub key: ResultKey,
    pub variant: Option<Arc<str>>,
    pub output: Output,
}

impl Job {
    /// What the job is computing at this moment: its [`Job::label`], and for a bound's
    /// group the weight being solved and how many of the group are done.
    pub fn live_label(&self) -> String {
        match &self.work {
            Work::BoundPoint {
                chain, progress, ..
            } => {
                let w = f64::from_bits(progress.weight.load(std::sync::atomic::Ordering::Relaxed));
                let done = progress.finished.load(std::sync::atomic::Ordering::Relaxed);
                let w = chain
                    .iter()
                    .map(|c| c.1)
                    .find(|&c| c == w)
                    .unwrap_or(chain[0].1);
                format!(
                    "Optimal bound · w = {w:.2} ({} of {} in its group)",
                    (done + 1).min(chain.len()),
                    chain.len()
                )
            }
            _ => self.label(),
        }
    }

    /// "Algorithm 1 · skyhook", for progress read-outs.
    pub fn label(&self) -> String {
        let who = self.variant.as_deref().unwrap_or("passive sweep");
        match &self.work {
            Work::Alg1Point { .. } => format!("Algorithm 1 · {who}"),
            Work::Noise { .. } => format!("Random road · {who}"),
            Work::Bump { .. } => format!("Bump · {who}"),
            Work::TradeoffPoint { c, .. } => format!("Trade-off · c = {c:.0} N·s/m"),
            Work::Iso { test, .. } => format!("ISO {} · {who}", self.iso_name(*test)),
            Work::PlanePoint { model, .. } => format!("Time-index plane · {}", model.name),
            Work::BoundPoint { chain, .. } => format!("Optimal bound · {}", weight_span(chain)),
            Work::Loops { .. } => format!("Damper loops · {who}"),
        }
    }

    pub(crate) fn iso_name(&self, test: usize) -> &str {
        self.settings
            .iso_tests
            .get(test)
            .map_or("test", |t| t.name.as_str())
    }

    /// What failed, for error messages.
    pub(crate) fn what(&self) -> String {
        let who = self.variant.as_deref().unwrap_or("passive sweep");
        match &self.work {
            Work::Alg1Point { f_hz, .. } => format!("{who}: Algorithm 1 at {f_hz:.3} Hz"),
            Work::Noise { .. } => format!("{who}: random road"),
            Work::Bump { .. } => format!("{who}: bump"),
            Work::TradeoffPoint { c, .. } => format!("trade-off at c = {c:.0} N·s/m"),
            Work::Iso { test, .. } => format!("{who}: ISO test '{}'", self.iso_name(*test)),
            Work::PlanePoint { model, .. } => {
                format!("{}: on the optimal bound's road", model.name)
            }
            Work::BoundPoint { chain, .. } => format!("optimal bound, {}", weight_span(chain)),
            Work::Loops { .. } => format!("{who}: damper loops"),
        }
    }

    /// Run the job, keeping time series in memory (thinned for long records). Errors name
    /// the variant and the analysis.
    pub fn run(&self, roads: &Roads, cancel: &AtomicBool) -> Result<JobOutput, JobError> {
        // A study point needs its energies only: its time series are not kept (thousands
        // of points would hold gigabytes).
        let rec = Recording {
            keep: self.group != Analysis::Study,
            sink: None,
        };
        self.run_recording(roads, rec, cancel)
    }

    /// Run the job; a time test's samples go where `rec` says.
    pub(crate) fn run_recording(
        &self,
        roads: &Roads,
        rec: Recording,
        cancel: &AtomicBool,
    ) -> Result<JobOutput, JobError> {
        let s = &self.settings;
        let output = match &self.work {
            Work::Alg1Point { model, f_hz, slot } => {
                analysis::alg1_half_point(model, s, *f_hz, cancel).map(|(point, half)| {
                    Output::Alg1Point {
                        slot: *slot,
                        point,
                        half: half.map(Box::new),
                    }
                })
            }
            Work::Noise { model } => roads
                .get(s, RoadOf::Noise)
                .map_err(SimError::Output)
                .and_then(|road| analysis::noise_test(model, &road, s, rec, cancel))
                .map(|o| Output::Noise(Arc::new(o))),
            Work::Iso {
                model,
                test,
                profile_hash,
            } => roads
                .get(s, RoadOf::Iso(*test))
                .map_err(SimError::Output)
                .and_then(|road| match (&*road, profile_hash) {
                    (crate::road::BroadbandRoad::Measured { hash, .. }, Some(h)) if hash != h => {
                        Err(SimError::Output(format!(
                            "the profile file of ISO test '{}' changed after the run was planned; \
                             run again",
                            self.iso_name(*test)
                        )))
                    }
                    _ => Ok(road),
                })
                .and_then(|road| analysis::iso_test(model, &road, s, *test, rec, cancel))
                .map(|o| Output::Iso {
                    test: self.iso_name(*test).into(),
                    outcome: Arc::new(o),
                }),
            Work::Bump { model } => {
                analysis::bump_test(model, s, rec, cancel).map(|t| Output::Bump(Arc::new(t)))
            }
            Work::Loops { damper } => {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    Err(SimError::Cancelled)
                } else {
                    let l = crate::mr::damper_loops(damper, s.loops.f_hz, s.loops.amplitude_m);
                    Ok(Output::Loops(Arc::new(l)))
                }
            }
            Work::TradeoffPoint {
                vehicle,
                c,
                rear_ratio,
                slot,
            } => {
                let model =
                    Model::passive_on(&format!("passive c = {c:.0}"), vehicle, *c, *rear_ratio);
                analysis::sine_grid(&s.sine_sweep)
                    .into_iter()
                    .map(|f| analysis::alg1_point(&model, s, f, cancel))
                    .collect::<Result<Vec<_>, _>>()
                    .map(|points| Output::TradeoffPoint {
                        slot: *slot,
                        points: points.into(),
                    })
            }
            Work::PlanePoint {
                model,
                road,
                window,
                slot,
                variant,
            } => roads
                .bound_road(s, *road)
                .map_err(SimError::Output)
                .and_then(|r| run_plane_point(model, &r, *window, cancel))
                .map(|sums| Output::PlanePoint {
                    slot: *slot,
                    variant: *variant,
                    sums,
                }),
            Work::BoundPoint {
                setup,
                road,
                chain,
                slot,
                base,
                anchor,
                progress,
            } => roads
                .bound_road(s, *road)
                .map_err(SimError::Output)
                .and_then(|r| {
                    let weights: Vec<f64> = chain.iter().map(|(_, w)| *w).collect();
                    run_bound_group(setup, &r, anchor.as_deref(), &weights, cancel, progress)
                })
                .map(|points| Output::BoundPoint {
                    slot: *slot,
                    base: *base,
                    points: chain
                        .iter()
                        .zip(points)
                        .map(|((slot, _), p)| (*slot, Arc::new(p)))
                        .collect(),
                }),
        };
        output
            .map(|output| JobOutput {
                key: self.key,
                // A study point's result is found by its key, never by a name (so no stale
                // view holds on to it).
                variant: (self.group != Analysis::Study)
                    .then(|| self.variant.clone())
                    .flatten(),
                output,
            })
            .map_err(|error| JobError {
                what: self.what(),
                error,
            })
    }
}

/// A failed job: what it was computing and why it failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what}: {error}")]
pub struct JobError {
    pub what: String,
    pub error: SimError,
}

/// A point of the time-index plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanePoint {
    /// Passive damping, N·s/m (for the sweep's points).
    pub c: f64,
    pub j_comfort: f64,
    pub j_roadholding: f64,
}

/// Run a plane point: `(Σ z̈², Σ zdeft²)` of the model on the bound's road and window.
pub(super) fn run_plane_point(
    model: &Model,
    road: &analysis::bound::BoundRoad,
    window: Window,
    cancel: &AtomicBool,
) -> Result<Sums, SimError> {
    window.fits(road)?;
    let (zdd, zdeft) = bound::energies(model, road, window, cancel)?;
    Ok(Sums { zdd, zdeft })
}

/// Run one warm-start group of the bound's weights.
pub(super) fn run_bound_group(
    setup: &bound::Setup,
    road: &analysis::bound::BoundRoad,
    anchor: Option<&BoundPoint>,
    weights: &[f64],
    cancel: &AtomicBool,
    progress: &bound::GroupProgress,
) -> Result<Vec<BoundPoint>, SimError> {
    setup.window.fits(road)?;
    bound::bound_group(setup, road, anchor, weights, cancel, progress)
}

/// "w = 0.50 → 0.00" (or "w = 1.00" for a group of one), for labels.
fn weight_span(chain: &[(usize, f64)]) -> String {
    match (chain.first(), chain.last()) {
        (Some((_, a)), Some((_, b))) if chain.len() > 1 => format!("w = {a:.2} → {b:.2}"),
        (Some((_, a)), _) => format!("w = {a:.2}"),
        _ => "no weight".into(),
    }
}
