//! The figure as plain data: its kinds, the view choices applied to it, the print style,
//! and the panels, axes, series, bars, heat maps, tables and legend a figure is made of.

use std::collections::BTreeSet;

use suspension_engine::pipeline::{RoadTest, RunResults};
use suspension_engine::project::Project;

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("{0}")]
    Style(String),
    #[error("drawing the figure: {0}")]
    Draw(String),
    #[error("reading the figure's SVG: {0}")]
    Svg(String),
    #[error("converting the figure to PDF: {0}")]
    Pdf(String),
    #[error("rasterising the figure: {0}")]
    Png(String),
}

/// A plot of the workbench, as the engine names it (one per tab, some with a choice).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FigureKind {
    /// Chassis displacement and acceleration gains (Algorithm 1, optionally Algorithm 2 and
    /// the analytic response).
    ComfortFr,
    /// Tire deflection gain (and the suspension deflection when the view asks).
    RoadHoldingFr,
    /// Time responses to the bump.
    TimeBump,
    /// Time responses to a broad-band road: the random road or an ISO 8608 test.
    TimeRoad(RoadTest),
    /// Response spectra of a broad-band test.
    Spectra(RoadTest),
    /// The normalised indexes as bars, the reference's 1 marked.
    Indexes,
    /// The frequency-index trade-off plane: the passive curve, the variants, the families.
    Tradeoff,
    /// The time-index plane of the optimal bound: the frontier, the bounds, the variants.
    TimePlane,
    /// The optimal bound's damping c(t) with the road and the deflection's velocity, and
    /// the table of every weight's optimisation.
    Bound,
    /// The chapter's checks as a table.
    Checks,
    /// The linear model's modes as a table.
    Modes,
    /// Parameter study `k`: index curves (one parameter) or a heat map (two).
    Study(usize),
    /// Force–velocity and force–displacement loops of the MR dampers.
    Loops,
}

impl FigureKind {
    /// The figures a project's results can draw, in the window's tab order.
    pub fn all(p: &Project, r: &RunResults) -> Vec<FigureKind> {
        let mut v = vec![
            FigureKind::ComfortFr,
            FigureKind::RoadHoldingFr,
            FigureKind::TimeBump,
        ];
        v.extend(RoadTest::all(p).map(FigureKind::TimeRoad));
        v.extend(RoadTest::all(p).map(FigureKind::Spectra));
        v.push(FigureKind::Indexes);
        v.push(FigureKind::Tradeoff);
        if r.bound.is_some() {
            v.push(FigureKind::TimePlane);
            v.push(FigureKind::Bound);
        }
        v.push(FigureKind::Checks);
        v.push(FigureKind::Modes);
        v.extend((0..r.studies.len()).map(FigureKind::Study));
        if p.variants.iter().any(|v| v.damper.mr().is_some()) {
            v.push(FigureKind::Loops);
        }
        v
    }

    /// A file-name stem: `comfort-fr`, `time-iso-1`, `study-2`…
    pub fn slug(self) -> String {
        match self {
            FigureKind::ComfortFr => "comfort-fr".into(),
            FigureKind::RoadHoldingFr => "roadholding-fr".into(),
            FigureKind::TimeBump => "time-bump".into(),
            FigureKind::TimeRoad(RoadTest::Noise) => "time-noise".into(),
            FigureKind::TimeRoad(RoadTest::Iso(j)) => format!("time-iso-{}", j + 1),
            FigureKind::Spectra(RoadTest::Noise) => "spectra-noise".into(),
            FigureKind::Spectra(RoadTest::Iso(j)) => format!("spectra-iso-{}", j + 1),
            FigureKind::Indexes => "indexes".into(),
            FigureKind::Tradeoff => "tradeoff".into(),
            FigureKind::TimePlane => "time-plane".into(),
            FigureKind::Bound => "optimal-bound".into(),
            FigureKind::Checks => "checks".into(),
            FigureKind::Modes => "modes".into(),
            FigureKind::Study(k) => format!("study-{}", k + 1),
            FigureKind::Loops => "damper-loops".into(),
        }
    }
}

/// The file format of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Format {
    Svg,
    Pdf,
    Png,
}

impl Format {
    pub const ALL: [Format; 3] = [Format::Svg, Format::Pdf, Format::Png];

    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Pdf => "pdf",
            Format::Png => "png",
        }
    }

    /// The format of a file extension (`svg`, `pdf`, `png`).
    pub fn from_extension(ext: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.extension() == ext)
    }
}

/// A PNG resolution in [`DPI`], or the message naming the range.
pub fn check_dpi(dpi: f64) -> Result<(), FigureError> {
    if dpi.is_finite() && (DPI.0..=DPI.1).contains(&dpi) {
        Ok(())
    } else {
        Err(FigureError::Style(format!(
            "PNG dpi = {dpi} is outside [{}, {}]",
            DPI.0, DPI.1
        )))
    }
}

/// A visible range of one panel, in data units (frequency in Hz even on a log axis).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Zoom {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

/// The view choices of a figure: the window's view options (kept in its preferences but for
/// the hidden variants, the zoom and the loops' variant) and what the figure carries over
/// from them. The defaults are the window's.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FigureView {
    /// Frequency gains in dB (`10·log10 F`) or linear (`sqrt F`).
    pub db: bool,
    /// Overlay Algorithm 2 on the frequency responses.
    pub alg2: bool,
    /// Overlay the passive variants' analytic response.
    pub analytic: bool,
    /// A phase panel under each gain panel.
    pub phase: bool,
    /// The road-holding figure also shows the suspension deflection.
    pub show_zdef: bool,
    /// Signals of the time figures, by `analysis::timetest::Signal::ALL` index.
    pub time_signals: [bool; 9],
    /// Road of the broad-band time view: 0 the random road, `j + 1` the ISO test `j`.
    pub time_road: usize,
    /// Test of the spectra view (as `time_road`).
    pub spectra_test: usize,
    /// The trade-off view shows the time indexes on the optimal bound's road (with the
    /// bound and its frontier) instead of the chapter's frequency indexes.
    pub time_plane: bool,
    /// The study the studies view shows (index into the project's studies).
    pub study: usize,
    /// Signal of the spectra figure, by `PSD_SIGNALS` index.
    pub spectra_signal: usize,
    /// Draw the road's PSD on the spectra figure.
    pub spectra_road: bool,
    /// Draw the one-parameter studies as families on the trade-off plane.
    pub families: bool,
    /// Index mapped by a two-parameter study (0 J̃c, 1 J̃rh, 2 score, 3 Jc, 4 Jrh).
    pub study_index: usize,
    /// The corner of every half car the frequency-response, time and spectra figures
    /// show; `None`: each car's reported corner.
    pub corner: Option<suspension_engine::project::Corner>,
    /// The time figures add a half car's pitch acceleration.
    pub time_pitch: bool,
    /// The named bounds the optimal-bound figure draws, in `analysis::bound::NAMED` order
    /// (comfort, balanced, road holding).
    pub bound_named: [bool; 3],
    /// Variants left out of every figure (a legend click: not kept between sessions).
    #[serde(skip)]
    pub hidden: BTreeSet<String>,
    /// Per panel (in the figure's order), the range shown; `None` fits the data.
    #[serde(skip)]
    pub zoom: Vec<Option<Zoom>>,
    /// The variant whose damper loops are drawn; `None`: the first MR damper shown (the
    /// window's follows the project panel's selection).
    #[serde(skip)]
    pub loops_variant: Option<String>,
}

impl Default for FigureView {
    fn default() -> Self {
        let mut time_signals = [false; 9];
        time_signals[0] = true; // zr
        time_signals[2] = true; // z̈
        time_signals[4] = true; // zdeft
        FigureView {
            db: true,
            alg2: false,
            analytic: false,
            phase: false,
            show_zdef: false,
            time_signals,
            time_road: 0,
            spectra_test: 0,
            time_plane: false,
            study: 0,
            spectra_signal: 0,
            spectra_road: false,
            families: true,
            study_index: 2,
            corner: None,
            time_pitch: true,
            bound_named: [false, true, false],
            hidden: BTreeSet::new(),
            zoom: Vec::new(),
            loops_variant: None,
        }
    }
}

/// Size and type of a printed figure.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrintStyle {
    /// Width of the whole figure, mm.
    pub width_mm: f64,
    /// Height of the whole figure, mm; `None` sizes it from the number of panels.
    pub height_mm: Option<f64>,
    /// Size of the axis and legend text, pt (titles are 1.2 times larger).
    pub font_pt: f64,
}

/// Limits of a [`PrintStyle`] and of a PNG's resolution.
pub const WIDTH_MM: (f64, f64) = (40.0, 600.0);
pub const HEIGHT_MM: (f64, f64) = (30.0, 800.0);
pub const FONT_PT: (f64, f64) = (4.0, 24.0);
pub const DPI: (f64, f64) = (30.0, 1200.0);
/// Most pixels of a rasterised figure (about 12 000 × 12 000 / 3): bounds the memory.
pub const MAX_PNG_PIXELS: f64 = 50.0e6;

impl PrintStyle {
    /// A single column of a two-column journal page (85 mm, 8 pt).
    pub const COLUMN: PrintStyle = PrintStyle {
        width_mm: 85.0,
        height_mm: None,
        font_pt: 8.0,
    };
    /// The text width of a full page (170 mm, 9 pt).
    pub const PAGE: PrintStyle = PrintStyle {
        width_mm: 170.0,
        height_mm: None,
        font_pt: 9.0,
    };

    /// Each field in its range, or a message naming the field and the range.
    pub fn validate(&self) -> Result<(), FigureError> {
        let check = |what: &str, v: f64, (lo, hi): (f64, f64)| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(FigureError::Style(format!(
                    "{what} = {v} is outside [{lo}, {hi}]"
                )))
            }
        };
        check("figure width_mm", self.width_mm, WIDTH_MM)?;
        if let Some(h) = self.height_mm {
            check("figure height_mm", h, HEIGHT_MM)?;
        }
        check("figure font_pt", self.font_pt, FONT_PT)
    }
}

impl Default for PrintStyle {
    fn default() -> Self {
        PrintStyle::PAGE
    }
}

/// How a series is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
    /// Markers only.
    None,
}

/// Marker shapes, one per variant (in project order) so variants differ in grey scale; the
/// filled star is kept for best points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Cross,
    Plus,
    Pentagon,
    TriangleLeft,
    TriangleRight,
    Star,
}

impl Marker {
    /// The markers of variants, in order.
    pub const ALL: [Marker; 10] = [
        Marker::Circle,
        Marker::Square,
        Marker::TriangleUp,
        Marker::Diamond,
        Marker::TriangleDown,
        Marker::Cross,
        Marker::Plus,
        Marker::Pentagon,
        Marker::TriangleLeft,
        Marker::TriangleRight,
    ];

    /// The marker of variant `i`.
    pub fn of_variant(i: usize) -> Marker {
        Marker::ALL[i % Marker::ALL.len()]
    }
}

/// One line (or set of markers) of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend's name ("skyhook", "skyhook (Algorithm 2)", "passive sweep").
    pub name: String,
    /// The variant drawn, if the series belongs to one.
    pub variant: Option<usize>,
    pub colour: [u8; 3],
    pub dash: Dash,
    pub width_pt: f64,
    pub marker: Option<Marker>,
    /// Marker radius, pt.
    pub marker_pt: f64,
    /// Draw the marker on every `marker_every`-th point (1: every point).
    pub marker_every: usize,
    /// Points in data units.
    pub points: Vec<[f64; 2]>,
    /// The result drawn comes from inputs that have changed since (the window fades it).
    pub stale: bool,
    /// What each point is, when the points are of a swept quantity ("passive c = 1500
    /// N·s/m"): the window's hover names the nearest; empty for most series.
    pub point_labels: Vec<String>,
}

/// A bar of a bar panel: category `category`, slot `slot` of `slots` side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    pub category: usize,
    pub slot: usize,
    pub slots: usize,
    pub value: f64,
    pub colour: [u8; 3],
    pub marker: Option<Marker>,
    pub variant: Option<usize>,
    /// What the bar is ("skyhook: J̃c (freq.)").
    pub name: String,
    /// The value comes from inputs that have changed since (the window fades it).
    pub stale: bool,
}

/// A cell of a heat map: a rectangle in data units with its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub value: f64,
}

/// A heat map: cells coloured by value on a scale diverging around `centre`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMap {
    pub cells: Vec<Cell>,
    pub centre: f64,
    pub range: [f64; 2],
    /// What the colour shows, with its unit.
    pub label: String,
}

/// A horizontal or vertical reference line.
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    pub name: String,
    pub horizontal: bool,
    pub value: f64,
}

/// A text placed at a data point (a best-point star's label, say).
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    pub at: [f64; 2],
    pub text: String,
    /// The colour of what the note labels (a variant's; black for the others).
    pub colour: [u8; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log10,
}

/// An axis: its label with the unit, its scale and the range shown (`None` fits the data).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    pub range: Option<[f64; 2]>,
    /// Category names of a bar panel's x axis.
    pub categories: Vec<String>,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Axis {
        Axis {
            label: label.into(),
            scale: Scale::Linear,
            range: None,
            categories: Vec::new(),
        }
    }
    pub fn log(label: impl Into<String>) -> Axis {
        Axis {
            scale: Scale::Log10,
            ..Axis::linear(label)
        }
    }
}

/// One plot of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub bars: Vec<Bar>,
    pub heat: Option<HeatMap>,
    pub lines: Vec<RefLine>,
    pub notes: Vec<Note>,
    /// Relative height among the figure's panels (a phase panel is 0.6).
    pub weight: f64,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Panel {
        Panel {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            bars: Vec::new(),
            heat: None,
            lines: Vec::new(),
            notes: Vec::new(),
            weight: 1.0,
        }
    }
}

/// A table of a figure (the checks, the modes): header, rows, and cells to emphasise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// What the table is ("Peak / RMS over the evaluated window"); empty for the only table
    /// of a table figure (the figure's title says it).
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// `(row, column)` of cells drawn bold (a failed check, say).
    pub bold: Vec<(usize, usize)>,
    /// `(row, column)` of cells that beat the reference (an index below 1), drawn green.
    pub better: Vec<(usize, usize)>,
}

/// A legend entry: what a series or bar looks like and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub name: String,
    /// The variant the entry stands for (a click on it in the window hides the variant).
    pub variant: Option<usize>,
    pub colour: [u8; 3],
    pub dash: Dash,
    pub marker: Option<Marker>,
}

/// A figure as data: what [`render_svg`](super::render_svg) draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub kind: FigureKind,
    pub title: String,
    /// One line under the figure: project, estimator, integrand, reference, line styles.
    pub caption: String,
    pub panels: Vec<Panel>,
    /// Tables under the panels (the time tests' peak and ride figures, the indexes), or the
    /// figure itself (the checks, the modes).
    pub tables: Vec<Table>,
    pub legend: Vec<LegendEntry>,
}

/// A figure drawn for a report: its name, title, caption and SVG text.
#[derive(Clone, Debug)]
pub struct RenderedFigure {
    pub kind: FigureKind,
    pub title: String,
    pub caption: String,
    pub svg: String,
}
