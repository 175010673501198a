//! The workbench driven through egui_kittest: the same `WorkbenchApp` the binary runs,
//! without a display. Runs use a coarse copy of the book study (the engine's
//! `examples::coarse_book_study`, made shorter in [`harness::coarse_project`]) so that they
//! take seconds.
//!
//! One test target (`gui`, needing the `gui` feature) in one module per behaviour; the
//! shared projects and steps are in [`harness`]. Image snapshots need a wgpu adapter (on
//! Debian the software Vulkan driver from `mesa-vulkan-drivers`); without one they print why
//! and pass. The frame times per tab are measured by `cargo bench --bench live_loop`.

mod harness;

mod bound;
mod editing;
mod exports;
mod files;
mod halfcar;
mod help;
mod input;
mod iso_roads;
mod mr;
mod painter;
mod running;
mod snapshots;
mod studies;
mod tabs;
