//! Projects the workbench creates (the start-up project is `project::examples::default_project`).

use super::commands::PALETTE;
use suspension_engine::project::{Damper, FORMAT_VERSION, Preset, Project, Settings, Variant};

/// An empty project for File > New: one vehicle and the reference passive damper.
pub fn new_project() -> Project {
    let vehicle = Preset::MotorcycleFront.vehicle();
    Project {
        version: FORMAT_VERSION,
        name: "Untitled".into(),
        description: String::new(),
        variants: vec![Variant {
            name: "passive-cnom".into(),
            vehicle: vehicle.name.clone(),
            color: PALETTE[0],
            visible: true,
            damper: Damper::Passive { c: 1500.0 },
            rear_damper: None,
        }],
        vehicles: vec![vehicle],
        settings: Settings::default(),
        studies: Vec::new(),
    }
}
