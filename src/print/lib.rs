//! Print figures and the study report of a Suspension Workbench run.
//!
//! [`figure`] turns the engine's assembled results into plain figure data and draws it with
//! plotters as SVG (PDF and PNG converted from it); [`report`] writes one self-contained HTML
//! file of a run. Neither depends on the window.

pub mod figure;
pub mod report;
