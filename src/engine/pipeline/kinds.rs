//! The analyses a run can include and the kinds of results it stores.

use crate::project::Project;
use serde::{Deserialize, Serialize};

/// The analyses a run can include.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Analysis {
    /// Algorithm 1: sine sweep.
    Alg1,
    /// Algorithm 2: Welch on the random road.
    Alg2,
    /// Bump time test.
    Bump,
    /// Random-road time test (and the time indexes).
    Noise,
    /// Passive trade-off sweep.
    Tradeoff,
    /// The ISO 8608 road tests.
    Iso,
    /// The clairvoyant optimal bound and the time-index plane (when the project asks for
    /// it: `settings.optimal_bound`).
    Bound,
    /// The parameter studies (`Project::studies`).
    Study,
    /// The damper loop test of every variant (`settings.loops`).
    Loops,
}

impl Analysis {
    pub const ALL: [Analysis; 9] = [
        Analysis::Alg1,
        Analysis::Alg2,
        Analysis::Bump,
        Analysis::Noise,
        Analysis::Tradeoff,
        Analysis::Iso,
        Analysis::Bound,
        Analysis::Study,
        Analysis::Loops,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Analysis::Alg1 => "alg1",
            Analysis::Alg2 => "alg2",
            Analysis::Bump => "bump",
            Analysis::Noise => "noise",
            Analysis::Tradeoff => "tradeoff",
            Analysis::Iso => "iso",
            Analysis::Bound => "bound",
            Analysis::Study => "study",
            Analysis::Loops => "loops",
        }
    }

    pub fn from_id(id: &str) -> Option<Analysis> {
        Analysis::ALL.into_iter().find(|a| a.id() == id)
    }

    pub fn label(self) -> &'static str {
        match self {
            Analysis::Alg1 => "Algorithm 1 (sine sweep)",
            Analysis::Alg2 => "Algorithm 2 (white noise, Welch)",
            Analysis::Bump => "bump test",
            Analysis::Noise => "random-road test",
            Analysis::Tradeoff => "passive trade-off sweep",
            Analysis::Iso => "ISO 8608 road tests",
            Analysis::Bound => "optimal bound and time-index plane",
            Analysis::Study => "parameter studies",
            Analysis::Loops => "damper loops",
        }
    }
}

/// The kinds of stored result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ResultKind {
    /// One variant's Algorithm 1 curve.
    Alg1,
    /// One variant's random-road test (with Algorithm 2 and the time-index energies).
    Noise,
    /// One variant's bump test.
    Bump,
    /// The passive sweep of one vehicle.
    Tradeoff,
    /// One variant's ISO 8608 test `settings.iso_tests[i]`.
    Iso(usize),
    /// The time-index plane of the optimal bound's road: passive sweep and every variant.
    Plane,
    /// The optimal bound, one point per weight.
    Bound,
    /// One variant's damper loops.
    Loops,
}

/// The per-variant results, in the order the window shows their status.
pub const PER_VARIANT: [ResultKind; 3] = [ResultKind::Alg1, ResultKind::Noise, ResultKind::Bump];

/// Every per-variant result kind of `project`: [`PER_VARIANT`], then one per ISO test.
pub fn variant_kinds(project: &Project) -> impl Iterator<Item = ResultKind> + '_ {
    PER_VARIANT
        .into_iter()
        .chain((0..project.settings.iso_tests.len()).map(ResultKind::Iso))
}

/// Where a road comes from: the random-road test, ISO test `i` or the bump test.
#[derive(Clone, Copy, Debug)]
pub enum RoadOf {
    Noise,
    Iso(usize),
    Bump,
}
