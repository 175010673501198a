//! The Suspension Workbench engine: quarter-car models, semi-active control laws, the
//! simulator and the frequency- and time-domain evaluation of passive and semi-active
//! suspensions, the project document, the run pipeline and the output tables.
//!
//! The engine depends on no GUI toolkit, plotting library or argument parser; the print
//! figures (`suspension-print`), the window (`suspension-window`) and the command line only
//! call it. The methods are described in `assets/docs/methods.md`, the project file in
//! `assets/docs/project-format.md`.

pub mod analysis;
pub mod control;
pub mod fsutil;
pub mod iso8608;
pub mod lq;
pub mod model;
pub mod mr;
pub mod output;
pub mod pipeline;
pub mod project;
pub mod road;
pub mod runner;
pub mod shard;
pub mod sim;
pub mod validation;
