//! The Suspension Workbench engine: quarter-car models, semi-active control laws, the
//! simulator and the frequency- and time-domain evaluation of passive and semi-active
//! suspensions, the project document, the run pipeline and the output tables.
//!
//! The engine depends on no GUI toolkit, plotting library or argument parser; the print
//! figures (`suspension-print`), the window (`suspension-window`) and the command line only
//! call it. The methods are described in `assets/docs/methods.md`, the project file in
//! `assets/docs/project-format.md`, the layout in `assets/docs/architecture.md`.
//!
//! # Load and validate a project
//!
//! A project is a RON document ([`Project`]); loading ([`load_str`], [`load_file`]) never
//! validates, so that an editor can open a file it then fixes. [`validate`] lists every
//! problem at once, each naming its field and the allowed range:
//!
//! ```
//! use suspension_engine::{load_str, project, validate};
//!
//! let text = project::to_ron_string(&project::examples::default_project());
//! let mut p = load_str(&text, "book-motorcycle.ron").expect("parses");
//! assert!(validate(&p).is_empty());
//!
//! p.vehicles[0].m_body_kg = -5.0;
//! let issues = validate(&p);
//! assert_eq!(issues[0].path, "vehicles[0].m_body_kg");
//! assert!(issues[0].message.contains("got -5"));
//! ```
//!
//! # Run a request, with progress and cancel
//!
//! [`run_project`] plans the jobs of the chosen [`Analysis`] kinds, runs them on every core
//! and assembles the [`RunResults`]; the progress callback is called after every job, and
//! setting the flag stops the run at the next job:
//!
//! ```
//! use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
//! use suspension_engine::{Analysis, project, runner};
//!
//! let mut p = project::examples::default_project();
//! p.settings.sine_sweep.points = 8; // a coarse sweep keeps the example short
//! let jobs = AtomicUsize::new(0);
//! let cancel = AtomicBool::new(false);
//! let results = runner::run_project(
//!     &p,
//!     &[Analysis::Alg1],
//!     &|_progress| {
//!         jobs.fetch_add(1, Ordering::Relaxed);
//!     },
//!     &cancel,
//! )
//! .expect("runs");
//! assert!(jobs.load(Ordering::Relaxed) >= 8 * p.variants.len());
//!
//! // Every index is relative to the reference variant: the reference itself is 1.
//! let reference = results.reference.expect("a reference");
//! let jc = results.variants[reference].indexes.jt_comfort.expect("computed");
//! assert!((jc - 1.0).abs() < 1e-12);
//! ```
//!
//! # Read the tables a run writes
//!
//! [`FILES`] lists every file a run writes ([`OutputFile`]: its name, its columns with name,
//! unit and meaning, and its renderer); [`tables_written`] renders the tables of a run in
//! memory:
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use suspension_engine::pipeline::Analysis;
//! use suspension_engine::{output, project, runner};
//!
//! let mut p = project::examples::default_project();
//! p.settings.sine_sweep.points = 8;
//! let analyses = [Analysis::Alg1];
//! let r = runner::run_project(&p, &analyses, &|_| {}, &AtomicBool::new(false)).expect("runs");
//! let tables = output::tables_written(&p, &analyses, &r);
//! let (name, csv) = &tables[1];
//! assert_eq!(*name, "fr_alg1.csv");
//! let header = csv.as_ref().expect("rendered").lines().next().expect("a header");
//! let columns = output::columns_of(name).expect("described");
//! assert_eq!(header.split(',').count(), columns.len());
//! ```

// The face. A library user needs these four steps, named at the root:
// load and validate a project, run a request with progress and cancel, read the results,
// write or read the tables.
pub use output::{FILES, OutputFile, tables_written};
pub use pipeline::{Analysis, RunResults};
pub use project::{Project, ProjectError, ValidationIssue, load_file, load_str};
pub use runner::{Progress, RunError, run_project};
pub use validation::{load_and_validate_file, validate};

// The document: the project file, its fields and their ranges, and its validation.
pub mod project;
pub mod validation;

// Running: the jobs of a request, the run itself, its shards for a cluster, and the tables
// and files a run writes.
pub mod output;
pub mod pipeline;
pub mod runner;
pub mod shard;

// The physics, for a caller who wants one piece alone (a model's transfer functions, one
// simulation, a law's force, an LQ gain, an MR damper's loops) and for the figures drawn
// from the results.
pub mod analysis;
pub mod control;
pub mod halfcar;
pub mod lq;
pub mod model;
pub mod mr;
pub mod road;
pub mod sim;

// Files written atomically (what every save and export of the program goes through).
pub mod fsutil;

// Inside the engine: the ISO 8608 profile synthesis (a road of the project is generated
// through `road`).
mod iso8608;

// Measured road profiles: CSV tables and OpenCRG files, read and driven over.
pub mod crg;
pub mod profile;
