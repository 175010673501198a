//! The project panel: vehicles and variants, and the editor of the selected item.
//! Nothing here mutates the project: every change is pushed as a `Command`.

use egui::{Color32, RichText, Ui};

use super::commands::{Command, Edit, Selection};
use super::widgets::{Spec, int_row, issue_rows, leftover_issues, name_field, num_row, opt_row};
use crate::project::{ControlLaw, Damper, Estimator, Integrand, Preset, Project, ValidationIssue};

pub fn color32(c: [u8; 3]) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

fn has_issue(issues: &[ValidationIssue], prefix: &str) -> bool {
    issues.iter().any(|i| {
        i.path == prefix
            || i.path.starts_with(&format!("{prefix}."))
            || i.path.starts_with(&format!("{prefix}["))
    })
}

/// The list of vehicles and variants.
pub fn project_tree(
    ui: &mut Ui,
    p: &Project,
    sel: Selection,
    issues: &[ValidationIssue],
    status_of: &dyn Fn(usize) -> (bool, bool),
    out: &mut Vec<Command>,
) {
    let title = if p.name.is_empty() {
        "(unnamed project)"
    } else {
        p.name.as_str()
    };
    if ui
        .selectable_label(
            sel == Selection::Project,
            RichText::new(format!("Project: {title}")).strong(),
        )
        .on_hover_text("Project name and description")
        .clicked()
    {
        out.push(Command::Select(Selection::Project));
    }
    let settings_label = if has_issue(issues, "settings") {
        RichText::new("Analysis settings (!)").color(super::widgets::error_color(ui))
    } else {
        RichText::new("Analysis settings")
    };
    if ui
        .selectable_label(sel == Selection::Settings, settings_label)
        .on_hover_text(
            "Grids, amplitude, periods, durations, seed, time step, integrand, estimator",
        )
        .clicked()
    {
        out.push(Command::Select(Selection::Settings));
    }

    ui.add_space(6.0);
    ui.horizontal(|ui| {
        ui.label(RichText::new("Vehicles").strong());
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.menu_button("Add", |ui| {
                for preset in Preset::ALL {
                    if ui.button(preset.label()).clicked() {
                        out.push(Command::Edit(Edit::AddVehicle(preset)));
                        ui.close();
                    }
                }
            })
            .response
            .on_hover_text("Add a vehicle from a preset");
        });
    });
    for (i, v) in p.vehicles.iter().enumerate() {
        let mut text = RichText::new(&v.name);
        if has_issue(issues, &format!("vehicles[{i}]")) {
            text = text.color(super::widgets::error_color(ui));
        }
        let r = ui.selectable_label(sel == Selection::Vehicle(i), text);
        if r.clicked() {
            out.push(Command::Select(Selection::Vehicle(i)));
        }
        r.context_menu(|ui| {
            item_actions(
                ui,
                out,
                Edit::DuplicateVehicle(i),
                Edit::DeleteVehicle(i),
                Edit::MoveVehicle(i, -1),
                Edit::MoveVehicle(i, 1),
            );
        });
    }
    if let Selection::Vehicle(i) = sel {
        ui.horizontal(|ui| {
            row_buttons(
                ui,
                out,
                Edit::DuplicateVehicle(i),
                Edit::DeleteVehicle(i),
                Edit::MoveVehicle(i, -1),
                Edit::MoveVehicle(i, 1),
                i > 0,
                i + 1 < p.vehicles.len(),
            );
        });
    }

    ui.add_space(6.0);
    ui.horizontal(|ui| {
        ui.label(RichText::new("Variants").strong());
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if ui
                .button("Add")
                .on_hover_text("Add a semi-active skyhook variant")
                .clicked()
            {
                out.push(Command::Edit(Edit::AddVariant));
            }
        });
    });
    for (i, v) in p.variants.iter().enumerate() {
        ui.horizontal(|ui| {
            let mut vis = v.visible;
            if ui
                .checkbox(&mut vis, "")
                .on_hover_text("Show in plots")
                .changed()
            {
                out.push(Command::Edit(Edit::SetVariantVisible(i, vis)));
            }
            let mut c = v.color;
            if ui
                .color_edit_button_srgb(&mut c)
                .on_hover_text("Plot colour")
                .changed()
            {
                out.push(Command::Edit(Edit::SetVariantColor(i, c)));
            }
            let mut text = RichText::new(&v.name);
            if has_issue(issues, &format!("variants[{i}]")) {
                text = text.color(super::widgets::error_color(ui));
            }
            let r = ui.selectable_label(sel == Selection::Variant(i), text);
            if r.clicked() {
                out.push(Command::Select(Selection::Variant(i)));
            }
            r.context_menu(|ui| {
                if ui.button("Use as reference").clicked() {
                    out.push(Command::Edit(Edit::SetReference(v.name.clone())));
                    ui.close();
                }
                item_actions(
                    ui,
                    out,
                    Edit::DuplicateVariant(i),
                    Edit::DeleteVariant(i),
                    Edit::MoveVariant(i, -1),
                    Edit::MoveVariant(i, 1),
                );
            });
            if v.name == p.settings.reference {
                ui.label(RichText::new("reference").small().italics())
                    .on_hover_text("Every normalised index is relative to this variant");
            }
            let (fresh, stale) = status_of(i);
            if stale {
                ui.label(
                    RichText::new("stale")
                        .small()
                        .color(Color32::from_rgb(200, 140, 0)),
                )
                .on_hover_text("Inputs changed since the shown results were computed");
            } else if !fresh {
                ui.label(RichText::new("not run").small().weak());
            }
        });
    }
    if let Selection::Variant(i) = sel
        && let Some(v) = p.variants.get(i)
    {
        ui.horizontal(|ui| {
            row_buttons(
                ui,
                out,
                Edit::DuplicateVariant(i),
                Edit::DeleteVariant(i),
                Edit::MoveVariant(i, -1),
                Edit::MoveVariant(i, 1),
                i > 0,
                i + 1 < p.variants.len(),
            );
            if ui
                .add_enabled(
                    v.name != p.settings.reference,
                    egui::Button::new("Reference"),
                )
                .on_hover_text("Make this variant the reference of every normalised index")
                .clicked()
            {
                out.push(Command::Edit(Edit::SetReference(v.name.clone())));
            }
        });
    }
}

fn item_actions(ui: &mut Ui, out: &mut Vec<Command>, dup: Edit, del: Edit, up: Edit, down: Edit) {
    for (label, e) in [
        ("Duplicate", dup),
        ("Delete", del),
        ("Move up", up),
        ("Move down", down),
    ] {
        if ui.button(label).clicked() {
            out.push(Command::Edit(e));
            ui.close();
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn row_buttons(
    ui: &mut Ui,
    out: &mut Vec<Command>,
    dup: Edit,
    del: Edit,
    up: Edit,
    down: Edit,
    can_up: bool,
    can_down: bool,
) {
    if ui.button("Duplicate").clicked() {
        out.push(Command::Edit(dup));
    }
    if ui.button("Delete").clicked() {
        out.push(Command::Edit(del));
    }
    if ui
        .add_enabled(can_up, egui::Button::new("Up"))
        .on_hover_text("Move up")
        .clicked()
    {
        out.push(Command::Edit(up));
    }
    if ui
        .add_enabled(can_down, egui::Button::new("Down"))
        .on_hover_text("Move down")
        .clicked()
    {
        out.push(Command::Edit(down));
    }
}

/// Editor of the selected item.
pub fn editor(
    ui: &mut Ui,
    p: &Project,
    sel: Selection,
    issues: &[ValidationIssue],
    out: &mut Vec<Command>,
) {
    match sel {
        Selection::Project => project_editor(ui, p, out),
        Selection::Settings => settings_editor(ui, p, issues, out),
        Selection::Vehicle(i) => vehicle_editor(ui, p, i, issues, out),
        Selection::Variant(i) => variant_editor(ui, p, i, issues, out),
    }
}

fn project_editor(ui: &mut Ui, p: &Project, out: &mut Vec<Command>) {
    ui.heading("Project");
    let mut name = p.name.clone();
    let mut description = p.description.clone();
    let l = ui.label("Name");
    let a = ui
        .text_edit_singleline(&mut name)
        .labelled_by(l.id)
        .changed();
    let l = ui.label("Description");
    let b = ui
        .text_edit_multiline(&mut description)
        .labelled_by(l.id)
        .changed();
    if a || b {
        out.push(Command::Edit(Edit::SetProjectInfo { name, description }));
    }
    ui.add_space(8.0);
    ui.label(format!(
        "{} vehicle(s), {} variant(s).",
        p.vehicles.len(),
        p.variants.len()
    ));
}

fn vehicle_editor(
    ui: &mut Ui,
    p: &Project,
    i: usize,
    issues: &[ValidationIssue],
    out: &mut Vec<Command>,
) {
    let Some(v0) = p.vehicles.get(i) else {
        return;
    };
    let pre = format!("vehicles[{i}]");
    ui.heading(format!("Vehicle: {}", v0.name));
    let name = v0.name.clone();
    egui::Grid::new("vehicle-grid")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let l = ui
                .label("Name")
                .on_hover_text("Variants refer to the vehicle by this name");
            if let Some(name) = name_field(ui, egui::Id::unique(("vehicle-name", i)), &name, l.id) {
                out.push(Command::Edit(Edit::RenameVehicle(i, name)));
            }
            ui.end_row();
            issue_rows(ui, issues, &format!("{pre}.name"));
            let mut v = v0.clone();
            let mut ch = false;
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.m_body_kg"),
                Spec::new(
                    "Sprung mass M",
                    "kg",
                    0.1..=100_000.0,
                    "Chassis mass carried by this corner",
                )
                .decimals(1),
                &mut v.m_body_kg,
            );
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.m_wheel_kg"),
                Spec::new(
                    "Unsprung mass m",
                    "kg",
                    0.01..=10_000.0,
                    "Wheel, brake and moving part of the suspension",
                )
                .decimals(2),
                &mut v.m_wheel_kg,
            );
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.k_spring_n_per_m"),
                Spec::new(
                    "Spring stiffness k",
                    "kN/m",
                    0.01..=100_000.0,
                    "Suspension spring rate at the wheel",
                )
                .scale(1e-3)
                .decimals(2),
                &mut v.k_spring_n_per_m,
            );
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.k_tire_n_per_m"),
                Spec::new(
                    "Tire stiffness kt",
                    "kN/m",
                    0.1..=1_000_000.0,
                    "Vertical tire stiffness",
                )
                .scale(1e-3)
                .decimals(1),
                &mut v.k_tire_n_per_m,
            );
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.stroke_min_m"),
                Spec::new(
                    "Stroke limit (compression)",
                    "mm",
                    -1000.0..=0.0,
                    "Lower end of the free stroke zdef_min (negative)",
                )
                .scale(1e3)
                .decimals(1),
                &mut v.stroke_min_m,
            );
            ch |= num_row(
                ui,
                issues,
                &format!("{pre}.stroke_max_m"),
                Spec::new(
                    "Stroke limit (extension)",
                    "mm",
                    0.0..=1000.0,
                    "Upper end of the free stroke zdef_max",
                )
                .scale(1e3)
                .decimals(1),
                &mut v.stroke_max_m,
            );
            ch |= opt_row(
                ui,
                issues,
                &format!("{pre}.end_stop_n_per_m"),
                Spec::new(
                    "End-stops",
                    "kN/m",
                    0.1..=10_000_000.0,
                    "Stiffness added outside the free stroke; off: linear spring",
                )
                .scale(1e-3)
                .decimals(1),
                1e6,
                &mut v.end_stop_n_per_m,
            );
            ui.label("Tire lift-off")
                .on_hover_text("Unilateral contact: the tire cannot pull the wheel down");
            ch |= ui
                .checkbox(&mut v.tire_lift_off, "unilateral contact")
                .changed();
            ui.end_row();
            if ch {
                super::widgets::commit(ui, p, Edit::SetVehicle(i, Box::new(v)), out);
            }
        });
    let body = (v0.k_spring_n_per_m * v0.k_tire_n_per_m
        / ((v0.k_spring_n_per_m + v0.k_tire_n_per_m) * v0.m_body_kg))
        .sqrt()
        / (2.0 * std::f64::consts::PI);
    let hop = ((v0.k_spring_n_per_m + v0.k_tire_n_per_m) / v0.m_wheel_kg).sqrt()
        / (2.0 * std::f64::consts::PI);
    if body.is_finite() && hop.is_finite() {
        ui.label(
            RichText::new(format!(
                "Body mode about {body:.2} Hz, wheel hop about {hop:.1} Hz."
            ))
            .weak(),
        );
    }
    ui.horizontal(|ui| {
        ui.label("Load preset:");
        for preset in Preset::ALL {
            if ui.button(preset.label()).clicked() {
                out.push(Command::Edit(Edit::SetVehicle(
                    i,
                    Box::new(preset.vehicle()),
                )));
            }
        }
    });
    leftover_issues(ui, issues, &pre, &vehicle_paths(&pre));
}

fn vehicle_paths(pre: &str) -> Vec<String> {
    [
        "name",
        "m_body_kg",
        "m_wheel_kg",
        "k_spring_n_per_m",
        "k_tire_n_per_m",
        "stroke_min_m",
        "stroke_max_m",
        "end_stop_n_per_m",
    ]
    .iter()
    .map(|f| format!("{pre}.{f}"))
    .collect()
}

fn law_tooltip(law: &ControlLaw) -> &'static str {
    match law {
        ControlLaw::Skyhook => "c_max if z'·zdef' > 0, else c_min",
        ControlLaw::SkyhookLa { .. } => {
            "Continuous skyhook: (α·c_sky·z' + (1-α)·c_sky·zdef')/zdef', clamped"
        }
        ControlLaw::Groundhook => "c_max if -zt'·zdef' > 0, else c_min",
        ControlLaw::Hybrid { .. } => "β·c_SH + (1-β)·c_GH",
        ControlLaw::Add => "Acceleration driven damper: c_max if z''·zdef' > 0, else c_min",
        ControlLaw::ShAdd { .. } => "Skyhook below the cross-over frequency, ADD above it",
        ControlLaw::Pdd => "Power driven damper: clamp(-k·zdef/zdef')",
    }
}

fn variant_editor(
    ui: &mut Ui,
    p: &Project,
    i: usize,
    issues: &[ValidationIssue],
    out: &mut Vec<Command>,
) {
    let Some(v0) = p.variants.get(i) else {
        return;
    };
    let pre = format!("variants[{i}]");
    ui.heading(format!("Variant: {}", v0.name));
    let mut paths: Vec<String> = [
        "name",
        "vehicle",
        "damper.c",
        "damper.c_min",
        "damper.c_max",
        "damper.actuator_hz",
        "damper.controller_rate_hz",
        "damper.law.alpha",
        "damper.law.c_sky",
        "damper.law.beta",
        "damper.law.f_cross_hz",
    ]
    .iter()
    .map(|f| format!("{pre}.{f}"))
    .collect();
    paths.push(pre.clone());
    egui::Grid::new("variant-grid").num_columns(2).striped(true).show(ui, |ui| {
        let l = ui.label("Name").on_hover_text("Unique name; plots, legends and CSV columns use it");
        if let Some(name) = name_field(ui, egui::Id::unique(("variant-name", i)), &v0.name, l.id) {
            out.push(Command::Edit(Edit::RenameVariant(i, name)));
        }
        ui.end_row();
        issue_rows(ui, issues, &format!("{pre}.name"));

        let l = ui.label("Vehicle").on_hover_text("Quarter-car parameters this variant uses");
        egui::ComboBox::from_id_salt("variant-vehicle")
            .selected_text(&v0.vehicle)
            .show_ui(ui, |ui| {
                for veh in &p.vehicles {
                    if ui.selectable_label(veh.name == v0.vehicle, &veh.name).clicked() {
                        out.push(Command::Edit(Edit::SetVariantVehicle(i, veh.name.clone())));
                    }
                }
            })
            .response
            .labelled_by(l.id);
        ui.end_row();
        issue_rows(ui, issues, &format!("{pre}.vehicle"));

        ui.label("Damper").on_hover_text("Passive: constant coefficient. Semi-active: c(t) in [c_min, c_max] set by a control law");
        let is_passive = matches!(v0.damper, Damper::Passive { .. });
        ui.horizontal(|ui| {
            if ui.selectable_label(is_passive, "Passive").clicked() && !is_passive {
                let c = v0.damper.bounds().map(|(a, b)| (a * b).sqrt()).unwrap_or(1500.0);
                out.push(Command::Edit(Edit::SetDamper(i, Damper::Passive { c })));
            }
            if ui.selectable_label(!is_passive, "Semi-active").clicked() && is_passive {
                out.push(Command::Edit(Edit::SetDamper(i, Damper::SemiActive {
                    c_min: 900.0,
                    c_max: 4300.0,
                    actuator_hz: None,
                    controller_rate_hz: None,
                    law: ControlLaw::Skyhook,
                })));
            }
        });
        ui.end_row();

        let mut d = v0.damper.clone();
        let mut ch = false;
        match &mut d {
            Damper::Passive { c } => {
                ch |= num_row(ui, issues, &format!("{pre}.damper.c"),
                    Spec::new("Damping c", "N·s/m", 0.0..=1_000_000.0, "Linear damping coefficient").decimals(0), c);
            }
            Damper::SemiActive { c_min, c_max, actuator_hz, controller_rate_hz, law } => {
                ch |= num_row(ui, issues, &format!("{pre}.damper.c_min"),
                    Spec::new("c_min", "N·s/m", 0.0..=1_000_000.0, "Softest coefficient the damper can reach").decimals(0), c_min);
                ch |= num_row(ui, issues, &format!("{pre}.damper.c_max"),
                    Spec::new("c_max", "N·s/m", 0.0..=1_000_000.0, "Stiffest coefficient the damper can reach").decimals(0), c_max);
                ch |= opt_row(ui, issues, &format!("{pre}.damper.actuator_hz"),
                    Spec::new("Actuator lag", "Hz", 0.01..=100_000.0, "Bandwidth of a first-order lag on the coefficient; off: ideal").decimals(1),
                    20.0, actuator_hz);
                ch |= opt_row(ui, issues, &format!("{pre}.damper.controller_rate_hz"),
                    Spec::new("Controller rate", "Hz", 0.1..=1_000_000.0, "Sample rate of the controller; off: every integration step").decimals(0),
                    1000.0, controller_rate_hz);
                let l = ui.label("Control law").on_hover_text(law_tooltip(law));
                egui::ComboBox::from_id_salt("variant-law")
                    .selected_text(law.label())
                    .width(200.0)
                    .show_ui(ui, |ui| {
                        for l in ControlLaw::ALL {
                            let selected = l.id() == law.id();
                            if ui.selectable_label(selected, l.label()).on_hover_text(law_tooltip(&l)).clicked() && !selected {
                                *law = l;
                                ch = true;
                            }
                        }
                    })
                    .response
                    .labelled_by(l.id);
                ui.end_row();
                match law {
                    ControlLaw::SkyhookLa { alpha, c_sky } => {
                        ch |= num_row(ui, issues, &format!("{pre}.damper.law.alpha"),
                            Spec::new("α", "", 0.0..=1.0, "Blend: 1 = pure skyhook, 0 = passive-like"), alpha);
                        ch |= opt_row(ui, issues, &format!("{pre}.damper.law.c_sky"),
                            Spec::new("c_sky", "N·s/m", 0.0..=1_000_000.0, "Skyhook gain; off: c_max").decimals(0), *c_max, c_sky);
                    }
                    ControlLaw::Hybrid { beta } => {
                        ch |= num_row(ui, issues, &format!("{pre}.damper.law.beta"),
                            Spec::new("β", "", 0.0..=1.0, "Weight of skyhook (1) against groundhook (0)"), beta);
                    }
                    ControlLaw::ShAdd { f_cross_hz } => {
                        ch |= opt_row(ui, issues, &format!("{pre}.damper.law.f_cross_hz"),
                            Spec::new("Cross-over", "Hz", 0.1..=30.0, "Switching frequency α/2π; off: where the c_min and c_max acceleration responses cross").decimals(2),
                            2.1, f_cross_hz);
                    }
                    _ => {}
                }
            }
        }
        if ch {
            super::widgets::commit(ui, p, Edit::SetDamper(i, d), out);
        }
    });
    leftover_issues(ui, issues, &pre, &paths);
}

fn settings_editor(ui: &mut Ui, p: &Project, issues: &[ValidationIssue], out: &mut Vec<Command>) {
    ui.heading("Analysis settings");
    let mut s = p.settings.clone();
    let mut ch = false;
    egui::Grid::new("settings-general")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let l = ui.label("Reference variant").on_hover_text(
                "Every normalised index (J̃c, J̃rh, Jc, Jrh) is relative to this variant",
            );
            egui::ComboBox::from_id_salt("settings-reference")
                .selected_text(&s.reference)
                .show_ui(ui, |ui| {
                    for v in &p.variants {
                        if ui
                            .selectable_label(v.name == s.reference, &v.name)
                            .clicked()
                        {
                            s.reference = v.name.clone();
                            ch = true;
                        }
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            issue_rows(ui, issues, "settings.reference");
            let l = ui.label("Estimator").on_hover_text(
                "Algorithm 1 estimate that feeds the plots and the frequency indexes",
            );
            egui::ComboBox::from_id_salt("settings-estimator")
                .selected_text(match s.estimator {
                    Estimator::VarianceGain => "variance gain var(y)/var(zr)",
                    Estimator::FirstHarmonic => "first harmonic |Y|²/|U|²",
                })
                .show_ui(ui, |ui| {
                    ch |= ui
                        .selectable_value(
                            &mut s.estimator,
                            Estimator::VarianceGain,
                            "variance gain var(y)/var(zr)",
                        )
                        .on_hover_text("Counts every harmonic a switching controller creates")
                        .changed();
                    ch |= ui
                        .selectable_value(
                            &mut s.estimator,
                            Estimator::FirstHarmonic,
                            "first harmonic |Y|²/|U|²",
                        )
                        .on_hover_text("Only the excitation frequency")
                        .changed();
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            let l = ui.label("Index integrand").on_hover_text(
                "What the frequency indexes integrate (methods §6); printed beside every index",
            );
            egui::ComboBox::from_id_salt("settings-integrand")
                .selected_text(match s.integrand {
                    Integrand::GainSquared => "F (gain squared)",
                    Integrand::VarianceGainSquared => "F² (variance gain squared)",
                })
                .show_ui(ui, |ui| {
                    ch |= ui
                        .selectable_value(
                            &mut s.integrand,
                            Integrand::GainSquared,
                            "F (gain squared)",
                        )
                        .changed();
                    ch |= ui
                        .selectable_value(
                            &mut s.integrand,
                            Integrand::VarianceGainSquared,
                            "F² (variance gain squared)",
                        )
                        .changed();
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            ch |= num_row(
                ui,
                issues,
                "settings.dt_s",
                Spec::new(
                    "Time step dt",
                    "ms",
                    0.001..=10.0,
                    "Fixed RK4 step; must resolve wheel hop and controller switching",
                )
                .scale(1e3)
                .decimals(4),
                &mut s.dt_s,
            );
            ch |= num_row(
                ui,
                issues,
                "settings.comfort_band_hz",
                Spec::new("Comfort band", "Hz", 0.1..=100.0, "Upper frequency of J̃c").decimals(1),
                &mut s.comfort_band_hz,
            );
            ch |= num_row(
                ui,
                issues,
                "settings.roadholding_band_hz",
                Spec::new(
                    "Road-holding band",
                    "Hz",
                    0.1..=100.0,
                    "Upper frequency of J̃rh",
                )
                .decimals(1),
                &mut s.roadholding_band_hz,
            );
        });
    ui.add_space(4.0);
    egui::CollapsingHeader::new("Sine sweep (Algorithm 1)")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-sine")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    let q = &mut s.sine_sweep;
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.sine_sweep.f_min_hz",
                        Spec::new(
                            "Lowest frequency",
                            "Hz",
                            0.01..=100.0,
                            "First point of the log grid",
                        ),
                        &mut q.f_min_hz,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.sine_sweep.f_max_hz",
                        Spec::new(
                            "Highest frequency",
                            "Hz",
                            0.1..=200.0,
                            "Last point of the log grid",
                        )
                        .decimals(2),
                        &mut q.f_max_hz,
                    );
                    ch |= int_row(
                        ui,
                        issues,
                        "settings.sine_sweep.points",
                        "Grid points",
                        "",
                        "Number of log-spaced frequencies",
                        2..=1000usize,
                        &mut q.points,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.sine_sweep.amplitude_m",
                        Spec::new(
                            "Amplitude A",
                            "cm",
                            0.1..=10.0,
                            "Road sine amplitude (1 to 5 cm in the chapter)",
                        )
                        .scale(100.0)
                        .decimals(2),
                        &mut q.amplitude_m,
                    );
                    ch |= int_row(
                        ui,
                        issues,
                        "settings.sine_sweep.periods",
                        "Recorded periods P",
                        "",
                        "Periods in the estimation window",
                        1..=1000u32,
                        &mut q.periods,
                    );
                    ch |= int_row(
                        ui,
                        issues,
                        "settings.sine_sweep.settle_min_periods",
                        "Settling periods",
                        "",
                        "The transient lasts at least this many periods...",
                        0..=1000u32,
                        &mut q.settle_min_periods,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.sine_sweep.settle_min_s",
                        Spec::new(
                            "Settling time",
                            "s",
                            0.0..=120.0,
                            "...and at least this long (rounded up to whole periods)",
                        )
                        .decimals(1),
                        &mut q.settle_min_s,
                    );
                });
        });
    egui::CollapsingHeader::new("Random road (Algorithm 2, Jc, Jrh)")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-noise")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    let q = &mut s.noise;
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.duration_s",
                        Spec::new(
                            "Duration T",
                            "s",
                            1.0..=3600.0,
                            "Simulated time of the broad-band test",
                        )
                        .decimals(1),
                        &mut q.duration_s,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.skip_s",
                        Spec::new(
                            "Skipped transient",
                            "s",
                            0.0..=3600.0,
                            "Discarded before any estimate",
                        )
                        .decimals(1),
                        &mut q.skip_s,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.rms_m",
                        Spec::new(
                            "Road RMS",
                            "mm",
                            0.01..=100.0,
                            "RMS road height after scaling",
                        )
                        .scale(1e3)
                        .decimals(2),
                        &mut q.rms_m,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.corner_hz",
                        Spec::new(
                            "Shaping corner",
                            "Hz",
                            0.001..=10.0,
                            "Corner of the leaky integrator shaping the white noise",
                        ),
                        &mut q.corner_hz,
                    );
                    ch |= int_row(
                        ui,
                        issues,
                        "settings.noise.seed",
                        "Seed",
                        "",
                        "Same seed, same road for every variant",
                        0..=u64::MAX,
                        &mut q.seed,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.welch_resolution_hz",
                        Spec::new(
                            "Welch resolution",
                            "Hz",
                            0.005..=5.0,
                            "Frequency resolution of the spectral estimates",
                        ),
                        &mut q.welch_resolution_hz,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.noise.f_max_hz",
                        Spec::new(
                            "Highest frequency",
                            "Hz",
                            0.1..=200.0,
                            "Algorithm 2 is reported up to here",
                        )
                        .decimals(1),
                        &mut q.f_max_hz,
                    );
                });
        });
    egui::CollapsingHeader::new("Bump")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-bump")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    let q = &mut s.bump;
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.bump.height_m",
                        Spec::new("Height h", "cm", 0.1..=50.0, "Raised-cosine bump height")
                            .scale(100.0)
                            .decimals(1),
                        &mut q.height_m,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.bump.start_s",
                        Spec::new(
                            "Start t0",
                            "s",
                            0.0..=60.0,
                            "Time the wheel reaches the bump",
                        ),
                        &mut q.start_s,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.bump.length_s",
                        Spec::new("Length T", "s", 0.001..=10.0, "Time spent on the bump"),
                        &mut q.length_s,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.bump.duration_s",
                        Spec::new("Duration", "s", 0.1..=600.0, "Simulated time").decimals(2),
                        &mut q.duration_s,
                    );
                });
        });
    egui::CollapsingHeader::new("Trade-off sweep")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-tradeoff")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    let q = &mut s.tradeoff;
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.tradeoff.c_low",
                        Spec::new(
                            "Lowest damping",
                            "N·s/m",
                            1.0..=100000.0,
                            "First passive damping of the sweep",
                        )
                        .decimals(0),
                        &mut q.c_low,
                    );
                    ch |= num_row(
                        ui,
                        issues,
                        "settings.tradeoff.c_high",
                        Spec::new(
                            "Highest damping",
                            "N·s/m",
                            1.0..=100000.0,
                            "Last passive damping of the sweep",
                        )
                        .decimals(0),
                        &mut q.c_high,
                    );
                    ch |= int_row(
                        ui,
                        issues,
                        "settings.tradeoff.points",
                        "Points",
                        "",
                        "Log-spaced dampings",
                        2..=1000usize,
                        &mut q.points,
                    );
                });
        });
    if ch {
        super::widgets::commit(ui, p, Edit::SetSettings(Box::new(s)), out);
    }
    let known: Vec<String> = issues
        .iter()
        .filter(|i| i.path.starts_with("settings."))
        .map(|i| i.path.clone())
        .filter(|path| !path.is_empty() && path.matches('.').count() <= 2)
        .collect();
    leftover_issues(ui, issues, "settings", &known);
}
