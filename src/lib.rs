//! Suspension Workbench engine: quarter-car simulation and the frequency- and time-domain
//! evaluation methodology for passive and semi-active suspensions.
//!
//! The engine never depends on a GUI toolkit; the desktop application (`app`) and the
//! command line only call it.

pub mod analysis;
#[cfg(feature = "gui")]
pub mod app;
pub mod bench;
pub mod cli;
mod console;
pub mod control;
pub mod figure;
pub mod fsutil;
pub mod iso8608;
pub mod lq;
pub mod model;
pub mod mr;
pub mod outdir;
pub mod output;
pub mod pipeline;
pub mod project;
pub mod report;
pub mod road;
pub mod runner;
pub mod shard;
pub mod sim;
