//! The command line's arguments, parsed by clap.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use suspension_engine::pipeline::{self, Analysis};
use suspension_engine::project::limits::{MAX_BUDGET_OUTPUT_MB, MAX_BUDGET_STEPS};
use suspension_engine::project::{Project, WorkBudget};

#[derive(Parser, Debug)]
#[command(
    name = "suspension-workbench",
    version,
    about = "Passive and semi-active quarter-car suspension evaluation",
    long_about = "Passive and semi-active quarter-car suspension evaluation.\n\n\
        Without a command it opens the workbench window (on the default project, or on \
        PROJECT.ron when that is the only argument).",
    after_help = "exit status: 0 success, 2 bad input (nothing written), 1 failure during the run"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand, Debug)]
pub(crate) enum Command {
    /// Run a project headless and write its CSV files (and run.json, last) to DIR.
    Run(RunArgs),
    /// Assemble the folders of `run --shard 1/N` … `N/N` into the files one run writes.
    Merge(MergeArgs),
    /// Run a project as `run` does and write one self-contained HTML report of it (figures,
    /// tables, settings) to FILE.
    Report(ReportArgs),
    /// Validate a project and print what `run` would do, with its work estimate.
    Check(CheckArgs),
    /// Run a project headless and write every figure of it (SVG, PDF or PNG) to DIR.
    Figures(FiguresArgs),
    /// Measure the engine's hot paths.
    Bench {
        /// Smaller problem sizes (a few seconds).
        #[arg(long)]
        quick: bool,
        /// Only the integrator figures (RK4 steps per second of every stepping path).
        #[arg(long)]
        rk4: bool,
        /// Only the optimal bound's figures (passes, one bound, the frontier of 11 weights).
        #[arg(long)]
        bound: bool,
        /// Only the parameter study's figures (50 points of a semi-active law).
        #[arg(long)]
        study: bool,
        /// Only the MR dampers' figures (RK4 steps and Algorithm 1 against the ideal damper).
        #[arg(long)]
        mr: bool,
        /// Only the print figures' timings (build and SVG, PDF, PNG of every figure).
        #[arg(long)]
        figures: bool,
        /// Only the half car's figures (RK4 steps and Algorithm 1 against the quarter car).
        #[arg(long)]
        halfcar: bool,
    },
}

#[derive(Args, Debug)]
pub(crate) struct Selection {
    /// Analyses to run (comma-separated): alg1, alg2, bump, noise, tradeoff, iso, bound,
    /// study. Default: all (the bound and the studies when the project has them).
    #[arg(long, value_delimiter = ',', value_parser = parse_analysis)]
    pub(crate) only: Vec<Analysis>,
    /// Raise (or lower) the work budget: most integration steps of the whole run.
    #[arg(long, value_name = "STEPS", value_parser = parse_steps)]
    pub(crate) max_steps: Option<f64>,
    /// Raise (or lower) the output budget: most megabytes of CSV the run writes.
    #[arg(long, value_name = "MB", value_parser = parse_mb)]
    pub(crate) max_output_mb: Option<f64>,
}

#[derive(Args, Debug)]
pub(crate) struct RunArgs {
    /// The project file (RON).
    pub(crate) project: PathBuf,
    /// Output folder; created if missing, replaced as a whole when the run completes (it
    /// must be empty or hold only a previous run's files).
    #[arg(short, long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) selection: Selection,
    /// Compute only part K of N disjoint parts of the run's jobs (1 <= K <= N <= 10000) and
    /// write them to DIR for `merge`.
    #[arg(long, value_name = "K/N", value_parser = suspension_engine::shard::parse_shard)]
    pub(crate) shard: Option<suspension_engine::shard::Shard>,
}

#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The folders of `run --shard K/N`, one for every K of 1..=N (any order).
    #[arg(required = true, value_name = "DIR")]
    pub(crate) shards: Vec<PathBuf>,
    /// Output folder, as for `run`.
    #[arg(short, long, value_name = "OUT")]
    pub(crate) out: PathBuf,
}

#[derive(Args, Debug)]
pub(crate) struct ReportArgs {
    /// The project file (RON).
    pub(crate) project: PathBuf,
    /// The report's HTML file, written whole or not at all; its folder must exist.
    #[arg(short, long, value_name = "FILE")]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) selection: Selection,
}

#[derive(Args, Debug)]
pub(crate) struct FiguresArgs {
    /// The project file (RON).
    pub(crate) project: PathBuf,
    /// Output folder (created if missing); each figure is written as `<figure>.<format>`,
    /// replacing a file of that name.
    #[arg(short, long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Formats (comma-separated): svg, pdf, png.
    #[arg(long, value_delimiter = ',', default_value = "svg", value_parser = ["svg", "pdf", "png"])]
    pub(crate) format: Vec<String>,
    /// Size preset: `column` (85 mm, 8 pt) or `page` (170 mm, 9 pt).
    #[arg(long, default_value = "page", value_parser = ["column", "page"])]
    pub(crate) size: String,
    /// Width of each figure, mm (overrides the preset's).
    #[arg(long, value_name = "MM")]
    pub(crate) width_mm: Option<f64>,
    /// Height of each figure, mm (default: from its number of panels).
    #[arg(long, value_name = "MM")]
    pub(crate) height_mm: Option<f64>,
    /// Axis and legend text size, pt (overrides the preset's).
    #[arg(long, value_name = "PT")]
    pub(crate) font_pt: Option<f64>,
    /// Resolution of PNG figures, dots per inch.
    #[arg(long, default_value_t = 300.0)]
    pub(crate) dpi: f64,
    #[command(flatten)]
    pub(crate) selection: Selection,
}

#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    /// The project file (RON).
    pub(crate) project: PathBuf,
    #[command(flatten)]
    pub(crate) selection: Selection,
}

pub(crate) fn parse_analysis(id: &str) -> Result<Analysis, String> {
    if id.trim().is_empty() {
        return Err("an empty name in the list (e.g. --only alg1,bump)".into());
    }
    Analysis::from_id(id.trim()).ok_or_else(|| {
        let allowed: Vec<&str> = Analysis::ALL.iter().map(|a| a.id()).collect();
        format!("unknown analysis '{id}' (allowed: {})", allowed.join(", "))
    })
}

pub(crate) fn parse_in(text: &str, max: f64) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= max => Ok(v),
        _ => Err(format!("must be a number in (0, {max:e}], got '{text}'")),
    }
}

pub(crate) fn parse_steps(text: &str) -> Result<f64, String> {
    parse_in(text, MAX_BUDGET_STEPS)
}

pub(crate) fn parse_mb(text: &str) -> Result<f64, String> {
    parse_in(text, MAX_BUDGET_OUTPUT_MB)
}

impl Selection {
    pub(crate) fn analyses(&self) -> Vec<Analysis> {
        let mut v = Vec::new();
        for a in &self.only {
            if !v.contains(a) {
                v.push(*a);
            }
        }
        if v.is_empty() {
            Analysis::ALL.to_vec()
        } else {
            v
        }
    }

    /// The budget of the run: the flags over the project's own over the default.
    pub(crate) fn budget(&self, project: &Project) -> WorkBudget {
        let mut b = pipeline::budget_of(project);
        if let Some(s) = self.max_steps {
            b.max_steps = s;
        }
        if let Some(mb) = self.max_output_mb {
            b.max_output_mb = mb;
        }
        b
    }
}
