//! The project the workbench opens with when no file is given.
//!
//! Until the example projects of the project layer are on this branch, the book study on the
//! motorcycle preset is built here: the three passive dampings of the chapter and one
//! variant per semi-active control law.

use super::commands::PALETTE;
use crate::project::{ControlLaw, Damper, FORMAT_VERSION, Preset, Project, Settings, Variant};

pub fn default_project() -> Project {
    let vehicle = Preset::MotorcycleFront.vehicle();
    let semi = |law| Damper::SemiActive {
        c_min: 900.0,
        c_max: 4300.0,
        actuator_hz: None,
        controller_rate_hz: None,
        law,
    };
    let dampers: Vec<(&str, Damper)> = vec![
        ("passive-cnom", Damper::Passive { c: 1500.0 }),
        ("passive-cmin", Damper::Passive { c: 900.0 }),
        ("passive-cmax", Damper::Passive { c: 4300.0 }),
        ("skyhook", semi(ControlLaw::Skyhook)),
        ("skyhook-la", semi(ControlLaw::SkyhookLa { alpha: 0.5, c_sky: None })),
        ("groundhook", semi(ControlLaw::Groundhook)),
        ("hybrid", semi(ControlLaw::Hybrid { beta: 0.5 })),
        ("add", semi(ControlLaw::Add)),
        ("sh-add", semi(ControlLaw::ShAdd { f_cross_hz: None })),
        ("pdd", semi(ControlLaw::Pdd)),
    ];
    Project {
        version: FORMAT_VERSION,
        name: "Book study: motorcycle front".into(),
        description: "Passive dampings of the chapter (c_min, c_nom, c_max) and every semi-active control law on the motorcycle preset.".into(),
        variants: dampers
            .into_iter()
            .enumerate()
            .map(|(i, (name, damper))| Variant {
                name: name.into(),
                vehicle: vehicle.name.clone(),
                color: PALETTE[i % PALETTE.len()],
                visible: true,
                damper,
            })
            .collect(),
        vehicles: vec![vehicle],
        settings: Settings::default(),
    }
}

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
        }],
        vehicles: vec![vehicle],
        settings: Settings::default(),
    }
}
