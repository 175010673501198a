//! The views of the workbench, named once: the window's tabs, its menus, the file names it
//! suggests, the *Figure…* dialog and the CSV export all read this registry, so a view has
//! one label, one slug, one figure and one table wherever it appears.

use suspension_engine::output::SeriesOf;
use suspension_engine::pipeline::{RoadTest, RunResults};
use suspension_engine::project::Project;

use super::model::{FigureKind, FigureView};

/// A view: one tab of the window, one kind of figure (chosen further by the view's
/// selectors: the road, the study, the plane).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, Default,
)]
pub enum View {
    #[default]
    ComfortFr,
    RoadHoldingFr,
    TimeBump,
    /// The random road or an ISO 8608 test, as the view's road selector says.
    #[serde(alias = "TimeNoise")]
    TimeRoad,
    Spectra,
    Indexes,
    Tradeoff,
    Checks,
    Modes,
    Studies,
    Loops,
    /// The optimal bound's damping against time and every weight's optimisation.
    Bound,
}

/// A control a view offers besides its plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Toggle {
    /// Gains in dB or linear.
    Db,
    /// Algorithm 2 overlaid on the frequency responses.
    Alg2,
    /// The passive variants' analytic response overlaid.
    Analytic,
    /// A phase panel under each gain panel.
    Phase,
    /// The suspension deflection's response beside the tire's.
    Zdef,
    /// Which signals the time plots show.
    Signals,
    /// Which broad-band road: the random road or an ISO 8608 test.
    Road,
    /// Which signal the spectra show.
    SpectraSignal,
    /// The road's own PSD on the spectra.
    SpectraRoad,
    /// The time-index plane of the optimal bound instead of the frequency indexes.
    TimePlane,
    /// The one-parameter studies as families on the trade-off plane.
    Families,
    /// Which study, and which index a two-parameter study maps.
    Study,
    /// The loop test's frequency and amplitude (project settings).
    LoopTest,
    /// Which named optimal bounds are drawn.
    BoundNamed,
}

/// One entry of the registry.
pub struct ViewSpec {
    pub view: View,
    /// The tab's label ("Comfort FR").
    pub label: &'static str,
    /// A file-name and identifier friendly name ("comfort-fr").
    pub slug: &'static str,
    /// `Ctrl+digit` shows the view (the first nine views).
    pub digit: Option<u8>,
    /// The controls the view offers.
    pub toggles: &'static [Toggle],
}

use Toggle as T;

/// Every view, in tab order.
pub const VIEWS: [ViewSpec; 12] = [
    ViewSpec {
        view: View::ComfortFr,
        label: "Comfort FR",
        slug: "comfort-fr",
        digit: Some(1),
        toggles: &[T::Db, T::Alg2, T::Analytic, T::Phase],
    },
    ViewSpec {
        view: View::RoadHoldingFr,
        label: "Road-holding FR",
        slug: "roadholding-fr",
        digit: Some(2),
        toggles: &[T::Db, T::Alg2, T::Analytic, T::Phase, T::Zdef],
    },
    ViewSpec {
        view: View::TimeBump,
        label: "Time: bump",
        slug: "time-bump",
        digit: Some(3),
        toggles: &[T::Signals],
    },
    ViewSpec {
        view: View::TimeRoad,
        label: "Time: random road",
        slug: "time-road",
        digit: Some(4),
        toggles: &[T::Road, T::Signals],
    },
    ViewSpec {
        view: View::Spectra,
        label: "Spectra",
        slug: "spectra",
        digit: Some(5),
        toggles: &[T::Road, T::SpectraSignal, T::SpectraRoad],
    },
    ViewSpec {
        view: View::Indexes,
        label: "Indexes",
        slug: "indexes",
        digit: Some(6),
        toggles: &[],
    },
    ViewSpec {
        view: View::Tradeoff,
        label: "Trade-off",
        slug: "tradeoff",
        digit: Some(7),
        toggles: &[T::TimePlane, T::Families],
    },
    ViewSpec {
        view: View::Checks,
        label: "Checks",
        slug: "checks",
        digit: Some(8),
        toggles: &[],
    },
    ViewSpec {
        view: View::Modes,
        label: "Modes",
        slug: "modes",
        digit: Some(9),
        toggles: &[],
    },
    ViewSpec {
        view: View::Studies,
        label: "Studies",
        slug: "studies",
        digit: None,
        toggles: &[T::Study],
    },
    ViewSpec {
        view: View::Loops,
        label: "Damper loops",
        slug: "damper-loops",
        digit: None,
        toggles: &[T::LoopTest],
    },
    ViewSpec {
        view: View::Bound,
        label: "Optimal bound",
        slug: "optimal-bound",
        digit: None,
        toggles: &[T::BoundNamed],
    },
];

impl View {
    /// Whether the view draws a half car's reported corner and comfort point (so its tab
    /// offers to choose them).
    pub fn shows_half_car_outputs(self) -> bool {
        matches!(
            self,
            View::ComfortFr | View::RoadHoldingFr | View::TimeBump | View::TimeRoad | View::Spectra
        )
    }

    /// Every view, in tab order.
    pub const ALL: [View; 12] = {
        let mut all = [View::ComfortFr; 12];
        let mut i = 0;
        while i < VIEWS.len() {
            all[i] = VIEWS[i].view;
            i += 1;
        }
        all
    };

    /// The view's entry of the registry.
    pub fn spec(self) -> &'static ViewSpec {
        // The registry lists every view once, in declaration order (a test checks it).
        &VIEWS[self as usize]
    }

    pub fn label(self) -> &'static str {
        self.spec().label
    }

    pub fn slug(self) -> &'static str {
        self.spec().slug
    }

    /// Whether the view offers `t`.
    pub fn offers(self, t: Toggle) -> bool {
        self.spec().toggles.contains(&t)
    }

    /// The view shown by `Ctrl+digit`.
    pub fn of_digit(digit: u8) -> Option<View> {
        VIEWS
            .iter()
            .find(|s| s.digit == Some(digit))
            .map(|s| s.view)
    }

    /// The figure the view shows with `fv`'s selectors; `None` for the studies of a project
    /// without one.
    pub fn figure(self, p: &Project, r: &RunResults, fv: &FigureView) -> Option<FigureKind> {
        Some(match self {
            View::ComfortFr => FigureKind::ComfortFr,
            View::RoadHoldingFr => FigureKind::RoadHoldingFr,
            View::TimeBump => FigureKind::TimeBump,
            View::TimeRoad => FigureKind::TimeRoad(road_of_choice(p, fv.time_road)),
            View::Spectra => FigureKind::Spectra(road_of_choice(p, fv.spectra_test)),
            View::Indexes => FigureKind::Indexes,
            View::Tradeoff if fv.time_plane && r.bound.is_some() => FigureKind::TimePlane,
            View::Tradeoff => FigureKind::Tradeoff,
            View::Checks => FigureKind::Checks,
            View::Modes => FigureKind::Modes,
            View::Studies if r.studies.is_empty() => return None,
            View::Studies => FigureKind::Study(fv.study.min(r.studies.len() - 1)),
            View::Loops => FigureKind::Loops,
            View::Bound if r.bound.is_none() => return None,
            View::Bound => FigureKind::Bound,
        })
    }

    /// The time series a time view shows, if it is one.
    pub fn series(self, p: &Project, fv: &FigureView) -> Option<SeriesOf> {
        match (self, road_of_choice(p, fv.time_road)) {
            (View::TimeBump, _) => Some(SeriesOf::Bump),
            (View::TimeRoad, RoadTest::Noise) => Some(SeriesOf::Noise),
            (View::TimeRoad, RoadTest::Iso(j)) => Some(SeriesOf::Iso(j)),
            _ => None,
        }
    }

    /// The table the view's data is, by the name of the command line's file of the same
    /// table (`iso_<i>.csv` for an ISO test's series).
    pub fn table(self, p: &Project, r: &RunResults, fv: &FigureView) -> String {
        if let Some(s) = self.series(p, fv) {
            return s.file_name();
        }
        match self.figure(p, r, fv) {
            Some(FigureKind::TimePlane) => "time_plane.csv",
            _ => match self {
                // A half car's corner that the run does not report is in its own table.
                View::ComfortFr | View::RoadHoldingFr if shows_other_corner(p, fv) => {
                    "half_fr_alg1.csv"
                }
                View::ComfortFr | View::RoadHoldingFr => "fr_alg1.csv",
                View::Spectra => "psd.csv",
                View::Indexes => "indexes.csv",
                View::Tradeoff => "tradeoff.csv",
                View::Checks => "summary.csv",
                View::Modes => "modes.csv",
                View::Studies => "study.csv",
                View::Loops => "loops.csv",
                View::Bound => "frontier.csv",
                View::TimeBump | View::TimeRoad => unreachable!("a time view has its series"),
            },
        }
        .into()
    }

    /// The stem of a file made of the view: its figure's slug (the command line's name for
    /// the same figure, `time-iso-1`), else the view's.
    pub fn file_stem(self, p: &Project, r: &RunResults, fv: &FigureView) -> String {
        self.figure(p, r, fv)
            .map_or_else(|| self.slug().to_string(), FigureKind::slug)
    }
}

/// The broad-band road of a selector: 0 the random road, `j + 1` ISO test `j` (the random
/// road when the test is gone).
pub fn road_of_choice(p: &Project, k: usize) -> RoadTest {
    if k > 0 && k - 1 < p.settings.iso_tests.len() {
        RoadTest::Iso(k - 1)
    } else {
        RoadTest::Noise
    }
}

/// The selector that chooses `t` (see [`road_of_choice`]).
pub fn choice_of_road(t: RoadTest) -> usize {
    match t {
        RoadTest::Noise => 0,
        RoadTest::Iso(j) => j + 1,
    }
}

/// Whether the view shows every half car's other corner (the one its run does not report).
fn shows_other_corner(p: &Project, fv: &FigureView) -> bool {
    let mut halves = p.vehicles.iter().filter_map(|v| v.half()).peekable();
    halves.peek().is_some() && fv.corner.is_some_and(|c| halves.all(|h| h.corner != c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_registry_lists_every_view_once_in_order_with_distinct_names_and_digits() {
        for (i, s) in VIEWS.iter().enumerate() {
            assert_eq!(s.view as usize, i, "{:?}", s.view);
            assert_eq!(View::ALL[i], s.view);
            assert_eq!(s.view.spec().label, s.label);
        }
        let distinct = |f: &dyn Fn(&ViewSpec) -> String| {
            let mut v: Vec<String> = VIEWS.iter().map(f).collect();
            v.sort();
            v.dedup();
            v.len()
        };
        assert_eq!(distinct(&|s| s.label.to_string()), VIEWS.len());
        assert_eq!(distinct(&|s| s.slug.to_string()), VIEWS.len());
        let digits: Vec<u8> = VIEWS.iter().filter_map(|s| s.digit).collect();
        assert_eq!(digits, (1..=9).collect::<Vec<u8>>());
        for d in 1..=9 {
            assert_eq!(View::of_digit(d).map(|v| v as usize + 1), Some(d as usize));
        }
    }
}
