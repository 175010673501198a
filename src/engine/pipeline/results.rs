//! The assembled results of a run, per variant and for the whole project.

use crate::analysis::linear::LinearAnalytics;
use crate::analysis::{Check, FrPoint, Indexes, NoiseOutcome, TimeTest, TradeoffPoint};
use crate::pipeline::jobs::PlanePoint;
use crate::project::Project;
use std::sync::Arc;

use super::kinds::Analysis;
use crate::analysis::bound::BoundPoint;
use crate::project::study::Parameter;

/// Everything assembled for one variant.
#[derive(Clone, Debug, Default)]
pub struct VariantResults {
    /// Algorithm 1 points computed so far, in frequency order.
    pub alg1: Option<Vec<FrPoint>>,
    /// A half car's other corner and pitch at the same points as `alg1`.
    pub alg1_half: Option<Vec<crate::analysis::HalfFr>>,
    pub alg1_stale: bool,
    /// Every point of the current inputs' curve is in.
    pub alg1_complete: bool,
    pub noise: Option<Arc<NoiseOutcome>>,
    pub noise_stale: bool,
    pub bump: Option<Arc<TimeTest>>,
    pub bump_stale: bool,
    /// The damper loop test (`settings.loops`).
    pub loops: Option<Arc<crate::mr::DamperLoops>>,
    pub loops_stale: bool,
    /// One entry per ISO 8608 test of the project: the outcome and whether it is stale.
    pub iso: Vec<Option<(Arc<NoiseOutcome>, bool)>>,
    /// Per ISO test, `Jc` and `Jrh` against the reference on the same road.
    pub iso_indexes: Vec<(Option<f64>, Option<f64>)>,
    /// The linear model's modes and, for a passive damper, its analytic response.
    pub linear: Option<Arc<LinearAnalytics>>,
    /// Normalised indexes against the reference (from complete results only).
    pub indexes: Indexes,
    /// A half car's road-holding indexes per axle and for both together.
    pub half_roadholding: Option<AxleIndexes>,
    /// Some result the indexes use is stale (its own or the reference's).
    pub indexes_stale: bool,
    /// The chapter's checks, from the current inputs' results only.
    pub checks: Vec<Check>,
    /// Failures of this variant's jobs.
    pub errors: Vec<String>,
}

impl VariantResults {
    /// Every per-variant result of the current inputs is complete.
    pub fn is_fresh(&self) -> bool {
        self.alg1_complete
            && self.noise.is_some()
            && !self.noise_stale
            && self.bump.is_some()
            && !self.bump_stale
            && self.iso.iter().all(|r| matches!(r, Some((_, false))))
    }

    /// Some result shown comes from inputs that have changed since.
    pub fn is_stale(&self) -> bool {
        self.alg1_stale
            || self.noise_stale
            || self.bump_stale
            || self.loops_stale
            || self.iso.iter().any(|r| matches!(r, Some((_, true))))
    }
}

/// A half car's road-holding indexes of the front axle, the rear axle and both together
/// (the sum of the two tire deflections' energies), each against the reference's same
/// axle (a quarter-car reference's one corner stands for both).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxleIndexes {
    /// `J̃rh` from Algorithm 1: front, rear, both.
    pub frequency: [Option<f64>; 3],
    /// `Jrh` from the random-road test: front, rear, both.
    pub time: [Option<f64>; 3],
}

/// A broad-band test of a project: the random road or ISO 8608 test `settings.iso_tests[j]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadTest {
    Noise,
    Iso(usize),
}

impl RoadTest {
    /// The random road, then every ISO test.
    pub fn all(p: &Project) -> impl Iterator<Item = RoadTest> {
        std::iter::once(RoadTest::Noise).chain((0..p.settings.iso_tests.len()).map(RoadTest::Iso))
    }

    /// "random road" or the ISO test's name.
    pub fn name(self, p: &Project) -> String {
        match self {
            RoadTest::Noise => "random road".into(),
            RoadTest::Iso(j) => p
                .settings
                .iso_tests
                .get(j)
                .map_or_else(|| format!("ISO test {}", j + 1), |t| t.name.clone()),
        }
    }

    /// The test's name in the CSV files: `noise` or `iso:<name>`.
    pub fn csv_name(self, p: &Project) -> String {
        match self {
            RoadTest::Noise => "noise".into(),
            RoadTest::Iso(_) => format!("iso:{}", self.name(p)),
        }
    }

    /// What the test drives: "shaped noise" or "ISO 8608 class C at 20 m/s".
    pub fn road_label(self, p: &Project) -> String {
        if let RoadTest::Iso(j) = self
            && let Some(t) = p.settings.iso_tests.get(j).filter(|t| t.profile.is_some())
        {
            return format!("measured {}", t.road_label());
        }
        let iso = match self {
            RoadTest::Noise => p.settings.noise.iso_road.as_ref(),
            RoadTest::Iso(j) => p.settings.iso_tests.get(j).map(|t| &t.road),
        };
        match iso {
            Some(road) => format!("ISO 8608 {}", road.label()),
            None => "shaped noise".into(),
        }
    }

    /// Skipped transient and duration of the test, s.
    pub fn window(self, p: &Project) -> (f64, f64) {
        let s = &p.settings;
        match self {
            RoadTest::Noise => (s.noise.skip_s, s.noise.duration_s),
            RoadTest::Iso(j) => s
                .iso_tests
                .get(j)
                .map_or((0.0, 0.0), |t| (t.skip_s, t.duration_s)),
        }
    }

    /// The outcome of this test in `r`, and whether it is stale.
    pub fn outcome(self, r: &VariantResults) -> Option<(&NoiseOutcome, bool)> {
        match self {
            RoadTest::Noise => r.noise.as_deref().map(|n| (n, r.noise_stale)),
            RoadTest::Iso(j) => r
                .iso
                .get(j)
                .and_then(|x| x.as_ref())
                .map(|(o, st)| (o.as_ref(), *st)),
        }
    }

    /// `Jc` and `Jrh` of `r` on this test's road, against the reference on the same road.
    pub fn time_indexes(self, r: &VariantResults) -> (Option<f64>, Option<f64>) {
        match self {
            RoadTest::Noise => (r.indexes.j_comfort, r.indexes.j_roadholding),
            RoadTest::Iso(j) => r.iso_indexes.get(j).copied().unwrap_or((None, None)),
        }
    }
}

/// A point of the trade-off plane that comes from a project variant: a passive variant on
/// the swept vehicle lies on the curve itself.
#[derive(Clone, Debug, PartialEq)]
pub struct Landmark {
    /// The variant's name.
    pub name: String,
    pub point: TradeoffPoint,
}

/// The assembled passive trade-off curve.
#[derive(Clone, Debug, Default)]
pub struct TradeoffCurve {
    /// The swept vehicle's name.
    pub vehicle: String,
    /// The sweep points computed so far, damping rising.
    pub points: Vec<TradeoffPoint>,
    /// The project's passive variants on the swept vehicle: the curve passes through them.
    pub landmarks: Vec<Landmark>,
    pub stale: bool,
    pub complete: bool,
}

impl TradeoffCurve {
    /// Sweep and landmarks merged by damping (the line to draw).
    pub fn line(&self) -> Vec<TradeoffPoint> {
        let mut all: Vec<TradeoffPoint> = self
            .points
            .iter()
            .copied()
            .chain(self.landmarks.iter().map(|l| l.point))
            .collect();
        all.sort_by(|a, b| a.c.total_cmp(&b.c));
        all.dedup_by(|a, b| a.c == b.c);
        all
    }
}

/// Results of a project run, variants in project order.
#[derive(Clone, Debug, Default)]
pub struct RunResults {
    pub variants: Vec<VariantResults>,
    pub tradeoff: Option<TradeoffCurve>,
    /// Wall time of each analysis run, s.
    pub timings: Vec<(Analysis, f64)>,
    /// Index of the reference variant.
    pub reference: Option<usize>,
    /// The trade-off sweep's failures.
    pub tradeoff_errors: Vec<String>,
    /// The optimal bound on its time-index plane, when the project asks for it.
    pub bound: Option<TimePlane>,
    /// The parameter studies, in project order.
    pub studies: Vec<StudyResults>,
}

impl RunResults {
    /// The first result that is not a finite number, as "variant 'x': what" (every number
    /// the command line writes must be finite; Algorithm 1 points are checked as they are
    /// computed, time series as they are recorded).
    pub fn first_non_finite(&self, project: &Project) -> Option<String> {
        let summary_ok = |t: &TimeTest| t.summary.figures().all(f64::is_finite);
        let broadband = |n: &NoiseOutcome, what: &str| -> Option<String> {
            if !summary_ok(&n.test) {
                return Some(format!("the {what} summary"));
            }
            if ![n.energy_zdd, n.energy_wzdd, n.energy_zdeft]
                .iter()
                .all(|e| e.is_finite())
            {
                return Some(format!("the {what} energies"));
            }
            if n.alg2.gain.iter().flatten().any(|g| !g.is_finite()) {
                return Some(format!("an Algorithm 2 gain of the {what}"));
            }
            if n.psd.psd.iter().flatten().any(|g| !g.is_finite()) {
                return Some(format!("a spectrum of the {what}"));
            }
            if n.test.series.pitch.iter().any(|g| !g.is_finite()) {
                return Some(format!("the pitch acceleration of the {what}"));
            }
            None
        };
        // A half car's other corner too.
        let broadband = |n: &NoiseOutcome, what: &str| -> Option<String> {
            broadband(n, what).or_else(|| {
                let o = n.other.as_deref()?;
                broadband(o, &format!("{what} (other corner)"))
            })
        };
        for (v, r) in project.variants.iter().zip(&self.variants) {
            let who = &v.name;
            if let Some(n) = &r.noise
                && let Some(what) = broadband(n, "random-road test")
            {
                return Some(format!("variant '{who}': {what}"));
            }
            for (j, t) in r.iso.iter().enumerate() {
                let name = project
                    .settings
                    .iso_tests
                    .get(j)
                    .map_or("", |t| t.name.as_str());
                if let Some((n, _)) = t
                    && let Some(what) = broadband(n, &format!("ISO test '{name}'"))
                {
                    return Some(format!("variant '{who}': {what}"));
                }
            }
            if let Some(b) = &r.bump
                && (!summary_ok(b) || b.other.as_deref().is_some_and(|o| !summary_ok(o)))
            {
                return Some(format!("variant '{who}': the bump summary"));
            }
            if r.checks
                .iter()
                .any(|c| c.applicable && !c.value.is_finite())
            {
                return Some(format!("variant '{who}': a check value"));
            }
        }
        let bad_point = self
            .tradeoff
            .iter()
            .flat_map(|t| &t.points)
            .find(|p| !(p.jt_comfort.is_finite() && p.jt_roadholding.is_finite()));
        if let Some(p) = bad_point {
            return Some(format!("the trade-off point at c = {} N·s/m", p.c));
        }
        let plane = self.bound.as_ref()?;
        let finite = |p: &PlanePoint| p.j_comfort.is_finite() && p.j_roadholding.is_finite();
        if let Some(p) = plane.passive.iter().find(|p| !finite(p)) {
            return Some(format!("the time-index plane at c = {} N·s/m", p.c));
        }
        if let Some((v, _)) = project
            .variants
            .iter()
            .zip(&plane.variants)
            .find(|(_, p)| p.as_ref().is_some_and(|p| !finite(p)))
        {
            return Some(format!(
                "variant '{}': its point on the time-index plane",
                v.name
            ));
        }
        plane
            .bound
            .iter()
            .find(|b| !(b.j_comfort.is_finite() && b.j_roadholding.is_finite()))
            .map(|b| format!("the optimal bound of weight {}", b.weight))
    }
}

/// The assembled plane of the time indexes with the optimal bound.
#[derive(Clone, Debug, Default)]
pub struct TimePlane {
    /// The road: "random road", "bump", "ISO 8608 'class C'".
    pub test: String,
    /// The window every point is summed over, s.
    pub window_s: (f64, f64),
    /// The bound's variant (whose vehicle and range it has), its vehicle and range.
    pub bound_variant: String,
    pub vehicle: String,
    pub c_min: f64,
    pub c_max: f64,
    /// The passive sweep on the bound's vehicle, damping rising.
    pub passive: Vec<PlanePoint>,
    /// Every variant's point, project order (`None` until simulated).
    pub variants: Vec<Option<PlanePoint>>,
    /// Variants whose point is their last one while a new one is computed.
    pub stale_variants: Vec<bool>,
    /// The bound's points computed so far, weight rising.
    pub bound: Vec<Arc<BoundPoint>>,
    /// Weights the bound is computed for.
    pub weights: usize,
    pub stale: bool,
    pub complete: bool,
    pub errors: Vec<String>,
}

impl TimePlane {
    /// The named bound of weight `w`, if computed.
    pub fn named(&self, w: f64) -> Option<&BoundPoint> {
        self.bound.iter().find(|p| p.weight == w).map(|p| &**p)
    }
}

/// One point of a study, assembled.
#[derive(Clone, Debug, Default)]
pub struct StudyPointResult {
    /// The value of each axis (SI).
    pub values: Vec<f64>,
    /// Position along each axis.
    pub at: Vec<usize>,
    /// `J̃c`, `J̃rh` (and `Jc`, `Jrh` when the study runs the random road) against the
    /// project's reference.
    pub indexes: Indexes,
    /// Failures of the point's jobs.
    pub errors: Vec<String>,
}

/// A study's results, points in the study's order (the last axis fastest).
#[derive(Clone, Debug, Default)]
pub struct StudyResults {
    pub name: String,
    /// The base variant.
    pub variant: String,
    /// The swept parameters.
    pub parameters: Vec<Parameter>,
    /// The values of each axis.
    pub axes: Vec<Vec<f64>>,
    /// Whether each axis is log-spaced.
    pub log: Vec<bool>,
    pub points: Vec<StudyPointResult>,
    /// The point of lowest `w·J̃c + (1 − w)·J̃rh` among those computed.
    pub best: Option<usize>,
    pub comfort_weight: f64,
    pub time_indexes: bool,
    /// Points whose frequency indexes are in.
    pub done: usize,
    /// Why the study has no points (its variant is missing, …).
    pub problem: Option<String>,
}

impl StudyResults {
    /// `w·J̃c + (1 − w)·J̃rh` of point `i`.
    pub fn score(&self, i: usize) -> Option<f64> {
        let x = &self.points.get(i)?.indexes;
        let w = self.comfort_weight;
        Some(w * x.jt_comfort? + (1.0 - w) * x.jt_roadholding?)
    }

    pub fn complete(&self) -> bool {
        self.problem.is_none() && self.done == self.points.len()
    }
}
