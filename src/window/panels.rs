//! The project panel: vehicles and variants, and the editor of the selected item.
//! Nothing here mutates the project: every change is pushed as a `Command`.

use egui::{Color32, RichText, Ui};

use super::commands::{Command, Edit, Selection};
use super::widgets::{group_rows, issue_rows, leftover_issues, name_field, num_row, opt_row};
use suspension_engine::project::fields::{Field, FieldPath, Group, Owner, RoadAt, num};
use suspension_engine::project::{
    ComfortPoint, ComfortWeighting, ControlLaw, Corner, Damper, Estimator, HalfCar, Integrand,
    IsoRoad, IsoTest, LqWeights, MrDamper, MrModel, Preset, Project, RoadClass, ValidationIssue,
    Vehicle, VehicleKind,
};

/// The ISO 8608 convention the road fields use, said wherever a level is shown.
pub const ISO8608_CONVENTION: &str = "ISO 8608 level Gd(n0) at n0 = 0.1 cycles/m: one-sided \
    displacement PSD in m³ (m² per cycle/m), Gd(n) = Gd(n0)·(n/n0)^(−w) — not the angular \
    table (Ω0 = 1 rad/m), whose values are 2π smaller";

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
    let studies_label = format!("Parameter studies ({})", p.studies.len());
    let studies_label = if has_issue(issues, "studies") {
        RichText::new(format!("{studies_label} (!)")).color(super::widgets::error_color(ui))
    } else {
        RichText::new(studies_label)
    };
    if ui
        .selectable_label(sel == Selection::Studies, studies_label)
        .on_hover_text(
            "Sweep a parameter of a variant or its vehicle (or two, for a map); each value \
             is a variant of its own",
        )
        .clicked()
    {
        out.push(Command::Select(Selection::Studies));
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
            if let Some(c) = super::widgets::color_button(ui, i, v.color) {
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
        Selection::Studies => super::study_panel::studies_editor(ui, p, issues, out),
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
            ch |= group_rows(ui, p, issues, Owner::Vehicle(i), Group::Vehicle);
            ch |= opt_row(
                ui,
                issues,
                FieldPath::vehicle(i, Field::EndStop),
                1e6,
                &mut v.end_stop_n_per_m,
            );
            ui.label("Tire lift-off")
                .on_hover_text("Unilateral contact: the tire cannot pull the wheel down");
            ch |= ui
                .checkbox(&mut v.tire_lift_off, "unilateral contact")
                .changed();
            ui.end_row();
            let l = ui.label("Kind").on_hover_text(
                "Quarter car: one corner. Half car: one side of a car in heave and pitch on a \
                 front and a rear axle, the rear wheel on the front's road (a+b)/v later; the \
                 fields above are then its sprung mass and front axle",
            );
            ui.horizontal(|ui| {
                let half = v.half().is_some();
                if ui
                    .selectable_label(!half, "Quarter")
                    .labelled_by(l.id)
                    .clicked()
                    && half
                {
                    v.kind = VehicleKind::Quarter;
                    ch = true;
                }
                if ui.selectable_label(half, "Half").clicked() && !half {
                    v.kind = VehicleKind::Half(half_car_from(&v));
                    ch = true;
                }
            });
            ui.end_row();
            if let VehicleKind::Half(h) = &mut v.kind {
                ch |= group_rows(ui, p, issues, Owner::Vehicle(i), Group::HalfCar);
                ui.label("Comfort at")
                    .on_hover_text("Where the comfort figures and indexes read the acceleration");
                ui.horizontal(|ui| {
                    for (point, text) in
                        [(ComfortPoint::Seat, "seat"), (ComfortPoint::Heave, "heave")]
                    {
                        if ui.selectable_label(h.comfort_at == point, text).clicked()
                            && h.comfort_at != point
                        {
                            h.comfort_at = point;
                            ch = true;
                        }
                    }
                });
                ui.end_row();
                ui.label("Reported corner").on_hover_text(
                    "The corner whose road holding, checks and tables a run reports as the \
                     quarter car's (both are always simulated: the plots can show either, \
                     and the indexes table has each axle's road holding)",
                );
                ui.horizontal(|ui| {
                    for corner in [Corner::Front, Corner::Rear] {
                        if ui
                            .selectable_label(h.corner == corner, corner.label())
                            .clicked()
                            && h.corner != corner
                        {
                            h.corner = corner;
                            ch = true;
                        }
                    }
                });
                ui.end_row();
                ch |= group_rows(ui, p, issues, Owner::Vehicle(i), Group::RearAxle);
                ch |= opt_row(
                    ui,
                    issues,
                    FieldPath::vehicle(i, Field::RearEndStop),
                    1e6,
                    &mut h.rear.end_stop_n_per_m,
                );
                ui.label("Rear tire lift-off")
                    .on_hover_text("Unilateral contact of the rear tire");
                ch |= ui
                    .checkbox(&mut h.rear.tire_lift_off, "unilateral contact")
                    .changed();
                ui.end_row();
            }
            if ch {
                super::widgets::commit(ui, Edit::SetVehicle(i, Box::new(v)), out);
            }
        });
    if let Some(half) = suspension_engine::halfcar::HalfPlant::new(v0) {
        side_view(ui, &half);
        half_modes_text(ui, &half);
    }
    let body = if v0.half().is_some() { f64::NAN } else { 1.0 }
        * (v0.k_spring_n_per_m * v0.k_tire_n_per_m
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

/// A half car made from a quarter car: its axle front and rear, a 2.5 m wheelbase with the
/// centre of gravity in the middle, the pitch inertia `M·a·b` (the corners uncoupled) and the
/// seat at the centre of gravity.
fn half_car_from(v: &Vehicle) -> HalfCar {
    let (a, b) = (1.25, 1.25);
    HalfCar {
        pitch_inertia_kg_m2: v.m_body_kg * a * b,
        a_m: a,
        b_m: b,
        seat_x_m: 0.0,
        rear: v.front_axle(),
        comfort_at: ComfortPoint::Seat,
        corner: Corner::Front,
    }
}

/// The half car from the side, drawn to its dimensions: the body between the axles, the
/// centre of gravity, the wheels at a and −b, the seat (x forward to the right).
fn side_view(ui: &mut Ui, h: &suspension_engine::halfcar::HalfPlant) {
    // Within what the panel shows (a grid above may have made the content wider).
    let width = (ui.clip_rect().right() - ui.cursor().left() - 8.0)
        .min(ui.available_width())
        .clamp(160.0, 420.0);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 90.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let fg = ui.visuals().text_color();
    let weak = ui.visuals().weak_text_color();
    let l = (h.a + h.b).max(1e-3);
    // 15 % margins either side of the wheelbase.
    let scale = (rect.width() as f64 * 0.7 / l) as f32;
    let x_of = |s: f64| rect.left() + rect.width() * 0.15 + ((s + h.b) as f32) * scale;
    let ground = rect.bottom() - 6.0;
    let r_wheel = 12.0_f32.min(0.18 * scale.max(1.0) * 1.0).max(6.0);
    let axle_y = ground - r_wheel;
    let body_y = axle_y - 30.0;
    let stroke = egui::Stroke::new(1.5, fg);
    painter.line_segment(
        [
            egui::pos2(rect.left(), ground),
            egui::pos2(rect.right(), ground),
        ],
        egui::Stroke::new(1.0, weak),
    );
    let body = egui::Rect::from_min_max(
        egui::pos2(x_of(-h.b) - 10.0, body_y - 10.0),
        egui::pos2(x_of(h.a) + 10.0, body_y + 10.0),
    );
    painter.rect_stroke(body, 3.0, stroke, egui::StrokeKind::Middle);
    for (s, name) in [(h.a, "a"), (-h.b, "b")] {
        let x = x_of(s);
        painter.circle_stroke(egui::pos2(x, axle_y), r_wheel, stroke);
        // The suspension: a line from the body to the axle.
        painter.line_segment(
            [egui::pos2(x, body_y + 10.0), egui::pos2(x, axle_y)],
            stroke,
        );
        let text = format!(
            "{name} = {} m",
            suspension_engine::project::fields::num(s.abs())
        );
        let anchor = if s > 0.0 {
            egui::Align2::RIGHT_BOTTOM
        } else {
            egui::Align2::LEFT_BOTTOM
        };
        let tx = if s > 0.0 {
            x - r_wheel - 4.0
        } else {
            x + r_wheel + 4.0
        };
        painter.text(
            egui::pos2(tx, ground - 2.0),
            anchor,
            text,
            egui::FontId::proportional(11.0),
            weak,
        );
    }
    // The centre of gravity (a circle with a cross) and the seat (a filled triangle).
    let cg = egui::pos2(x_of(0.0), body_y);
    painter.circle_stroke(cg, 5.0, stroke);
    painter.line_segment(
        [cg - egui::vec2(5.0, 0.0), cg + egui::vec2(5.0, 0.0)],
        stroke,
    );
    painter.line_segment(
        [cg - egui::vec2(0.0, 5.0), cg + egui::vec2(0.0, 5.0)],
        stroke,
    );
    let seat = egui::pos2(x_of(h.seat_x), body_y - 12.0);
    let seat_colour = egui::Color32::from_rgb(220, 120, 30);
    painter.add(egui::Shape::convex_polygon(
        vec![
            seat,
            seat + egui::vec2(-6.0, -10.0),
            seat + egui::vec2(6.0, -10.0),
        ],
        seat_colour,
        egui::Stroke::NONE,
    ));
    painter.text(
        seat + egui::vec2(8.0, -10.0),
        egui::Align2::LEFT_TOP,
        "seat",
        egui::FontId::proportional(11.0),
        seat_colour,
    );
    painter.text(
        egui::pos2(rect.right() - 2.0, rect.top()),
        egui::Align2::RIGHT_TOP,
        "front →",
        egui::FontId::proportional(11.0),
        weak,
    );
}

/// The half car's modes at no damping, in one line each.
fn half_modes_text(ui: &mut Ui, h: &suspension_engine::halfcar::HalfPlant) {
    // The modes (an 8×8 eigenproblem) are computed when the car changes, not every frame.
    let key = [h.m_body, h.inertia, h.a, h.b]
        .into_iter()
        .chain(h.corners.iter().flat_map(|c| [c.m_wheel, c.k, c.kt]))
        .fold(egui::Id::unique("half-car modes"), |id, v| {
            id.with(v.to_bits())
        });
    let text = match ui.ctx().data(|d| d.get_temp::<std::sync::Arc<str>>(key)) {
        Some(t) => t,
        None => {
            let t: std::sync::Arc<str> = half_modes_line(h).into();
            ui.ctx().data_mut(|d| d.insert_temp(key, t.clone()));
            t
        }
    };
    if !text.is_empty() {
        ui.label(RichText::new(&*text).weak()).on_hover_text(
            "From the eigenvalues of the linear half car without damping; the node is \
             where the body does not move, ahead of the centre of gravity (+)",
        );
    }
}

/// "Undamped modes: heave 1.23 Hz (node +3.40 m), …." (empty when there are none).
fn half_modes_line(h: &suspension_engine::halfcar::HalfPlant) -> String {
    use suspension_engine::halfcar::{FRONT, HalfModeKind};
    let ms = suspension_engine::halfcar::modes(h, [0.0, 0.0]);
    let text: Vec<String> = ms
        .iter()
        .map(|m| {
            let what = match m.kind {
                HalfModeKind::Heave => "heave",
                HalfModeKind::Pitch => "pitch",
                HalfModeKind::WheelHop(FRONT) => "front hop",
                HalfModeKind::WheelHop(_) => "rear hop",
            };
            match m.node_x_m {
                Some(x) => format!("{what} {:.2} Hz (node {:+.2} m)", m.f_n_hz, x),
                None => format!("{what} {:.1} Hz", m.f_n_hz),
            }
        })
        .collect();
    if text.is_empty() {
        String::new()
    } else {
        format!("Undamped modes: {}.", text.join(", "))
    }
}

fn vehicle_paths(pre: &str) -> Vec<String> {
    std::iter::once("name")
        .chain(
            Field::of_group(Group::Vehicle)
                .chain(Field::of_group(Group::HalfCar))
                .chain(Field::of_group(Group::RearAxle))
                .map(Field::suffix),
        )
        .map(|f| format!("{pre}.{f}"))
        .collect()
}

/// The clipped-optimal LQ law in one line.
pub const LQ_DEFINITION: &str = "Clipped-optimal LQ: u* = -K·[zdef, z', zdeft, zt'] minimises \
    ∫(q_a·z''² + q_d·zdef² + q_t·zdeft² + r·u²)dt; c = clamp(u*/zdef') when positive, else c_min";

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
        ControlLaw::Lq { .. } => LQ_DEFINITION,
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
    // The rows that show their own messages: the name, the vehicle, the Riccati solver's
    // message (the gain row) and every field of the damper, its law and an MR damper.
    let mut paths: Vec<String> = ["name", "vehicle", "damper.law"]
        .iter()
        .map(|f| format!("{pre}.{f}"))
        .collect();
    paths.extend(
        Field::ALL
            .into_iter()
            .filter(|f| matches!(f.group(), Group::Damper | Group::Law | Group::Mr))
            .map(|f| FieldPath::variant(i, f).to_string()),
    );
    paths.push(pre.clone());
    egui::Grid::new("variant-grid")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let l = ui
                .label("Name")
                .on_hover_text("Unique name; plots, legends and CSV columns use it");
            if let Some(name) =
                name_field(ui, egui::Id::unique(("variant-name", i)), &v0.name, l.id)
            {
                out.push(Command::Edit(Edit::RenameVariant(i, name)));
            }
            ui.end_row();
            issue_rows(ui, issues, &format!("{pre}.name"));

            let l = ui
                .label("Vehicle")
                .on_hover_text("Quarter-car parameters this variant uses");
            egui::ComboBox::from_id_salt("variant-vehicle")
                .selected_text(&v0.vehicle)
                .show_ui(ui, |ui| {
                    for veh in &p.vehicles {
                        if ui
                            .selectable_label(veh.name == v0.vehicle, &veh.name)
                            .clicked()
                        {
                            out.push(Command::Edit(Edit::SetVariantVehicle(i, veh.name.clone())));
                        }
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            issue_rows(ui, issues, &format!("{pre}.vehicle"));

            let half = p.vehicle(&v0.vehicle).and_then(|v| v.half()).is_some();
            let front_label = if half { "Front damper" } else { "Damper" };
            damper_rows(
                ui,
                p,
                issues,
                Owner::Variant(i),
                front_label,
                &v0.damper,
                &|d| Edit::SetDamper(i, d),
                out,
            );
            if half {
                ui.label("Rear damper").on_hover_text(
                    "The rear axle's damper; its law reads the rear corner's own signals",
                );
                let mut own = v0.rear_damper.is_some();
                if ui
                    .checkbox(&mut own, "its own (off: as the front)")
                    .changed()
                {
                    let d = own.then(|| v0.damper.clone());
                    out.push(Command::Edit(Edit::SetRearDamper(i, d)));
                }
                ui.end_row();
                issue_rows(ui, issues, &format!("{pre}.rear_damper"));
                if let Some(rear) = &v0.rear_damper {
                    damper_rows(
                        ui,
                        p,
                        issues,
                        Owner::RearDamper(i),
                        "Rear",
                        rear,
                        &|d| Edit::SetRearDamper(i, Some(d)),
                        out,
                    );
                }
            }
        });
    leftover_issues(ui, issues, &pre, &paths);
}

/// The rows of one damper at `owner` (a variant's damper, or a half car's rear damper):
/// passive or semi-active, its coefficients, lag and rate, law and parameters; `set` makes
/// the edit that stores a changed damper.
#[allow(clippy::too_many_arguments)]
fn damper_rows(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    owner: Owner,
    label: &str,
    damper: &Damper,
    set: &dyn Fn(Damper) -> Edit,
    out: &mut Vec<Command>,
) {
    ui.label(label).on_hover_text(
        "Passive: constant coefficient. Semi-active: c(t) in [c_min, c_max] set by a control law",
    );
    let is_passive = matches!(damper, Damper::Passive { .. });
    ui.horizontal(|ui| {
        if ui.selectable_label(is_passive, "Passive").clicked() && !is_passive {
            let c = damper
                .bounds()
                .map(|(a, b)| (a * b).sqrt())
                .unwrap_or(1500.0);
            out.push(Command::Edit(set(Damper::Passive { c })));
        }
        if ui.selectable_label(!is_passive, "Semi-active").clicked() && is_passive {
            out.push(Command::Edit(set(Damper::SemiActive {
                c_min: 900.0,
                c_max: 4300.0,
                actuator_hz: None,
                controller_rate_hz: None,
                law: ControlLaw::Skyhook,
                mr: None,
            })));
        }
    });
    ui.end_row();

    let mut d = damper.clone();
    let mut ch = false;
    // c, or c_min and c_max: the damper's coefficients from the field table.
    ch |= group_rows(ui, p, issues, owner, Group::Damper);
    match &mut d {
        Damper::Passive { .. } => {}
        Damper::SemiActive {
            c_max,
            actuator_hz,
            controller_rate_hz,
            law,
            mr,
            ..
        } => {
            ch |= mr_model_row(ui, mr, actuator_hz);
            if mr.is_none() {
                // An MR damper has its own voltage lag instead.
                ch |= opt_row(
                    ui,
                    issues,
                    FieldPath::of(owner, Field::ActuatorHz),
                    20.0,
                    actuator_hz,
                );
            }
            ch |= opt_row(
                ui,
                issues,
                FieldPath::of(owner, Field::ControllerRateHz),
                1000.0,
                controller_rate_hz,
            );
            let l = ui.label("Control law").on_hover_text(law_tooltip(law));
            egui::ComboBox::from_id_salt(("variant-law", owner))
                .selected_text(law.label())
                .width(200.0)
                .show_ui(ui, |ui| {
                    for l in ControlLaw::ALL {
                        let selected = l.id() == law.id();
                        if ui
                            .selectable_label(selected, l.label())
                            .on_hover_text(law_tooltip(&l))
                            .clicked()
                            && !selected
                        {
                            *law = l;
                            ch = true;
                        }
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            if let ControlLaw::Lq { q_a, q_d, q_t, r } = law {
                let shown = LqWeights {
                    q_a: *q_a,
                    q_d: *q_d,
                    q_t: *q_t,
                    r: *r,
                };
                let current = shown.preset_name().unwrap_or("custom");
                let l = ui
                    .label("LQ preset")
                    .on_hover_text("Set the four LQ weights at once");
                egui::ComboBox::from_id_salt(("variant-lq-preset", owner))
                    .selected_text(current)
                    .show_ui(ui, |ui| {
                        for (name, w) in LqWeights::PRESETS {
                            let selected = name == current;
                            let tip = format!(
                                "q_a = {}, q_d = {}, q_t = {}, r = {}",
                                num(w.q_a),
                                num(w.q_d),
                                num(w.q_t),
                                num(w.r)
                            );
                            if ui
                                .selectable_label(selected, name)
                                .on_hover_text(tip)
                                .clicked()
                                && !selected
                            {
                                (*q_a, *q_d, *q_t, *r) = (w.q_a, w.q_d, w.q_t, w.r);
                                ch = true;
                            }
                        }
                    })
                    .response
                    .labelled_by(l.id);
                ui.end_row();
            }
            // The law's parameters (α, β, the LQ weights) from the field table.
            ch |= group_rows(ui, p, issues, owner, Group::Law);
            match law {
                ControlLaw::SkyhookLa { c_sky, .. } => {
                    ch |= opt_row(ui, issues, FieldPath::of(owner, Field::CSky), *c_max, c_sky);
                }
                ControlLaw::ShAdd { f_cross_hz } => {
                    ch |= opt_row(
                        ui,
                        issues,
                        FieldPath::of(owner, Field::FCrossHz),
                        2.1,
                        f_cross_hz,
                    );
                }
                ControlLaw::Lq { .. } => {
                    if let Owner::Variant(i) = owner
                        && let Some(v0) = p.variants.get(i)
                    {
                        lq_gain_row(ui, p, v0);
                    }
                }
                _ => {}
            }
            if let Some(m) = mr
                && let Owner::Variant(i) = owner
            {
                ch |= mr_rows(ui, p, issues, i, m);
            }
        }
    }
    if ch {
        super::widgets::commit(ui, set(d), out);
    }
}

/// What the damper of a semi-active variant is: the ideal `c(t)·żdef` or an MR damper.
const MR_MODEL_HELP: &str = "Ideal: F = c(t)·zdef', c(t) as the law commands. MR: the law's \
    c_ref in [c_min, c_max] becomes the voltage v = v_max·clamp((c_ref − c_min)/(c_max − c_min), \
    0, 1) of a magnetorheological damper (two-state laws: 0 or v_max; for continuous laws the \
    mapping is an approximation), whose force is the model's";

/// The damper model selector of a semi-active damper (ideal, MR Bouc-Wen, MR tanh); true
/// when it changed. Choosing an MR damper turns the actuator lag off (the MR model has its
/// own voltage lag).
fn mr_model_row(ui: &mut Ui, mr: &mut Option<MrDamper>, actuator_hz: &mut Option<f64>) -> bool {
    let label = |m: &Option<MrDamper>| match m.as_ref().map(|d| &d.model) {
        None => "Ideal",
        Some(MrModel::BoucWen(_)) => "MR Bouc-Wen",
        Some(MrModel::Tanh(_)) => "MR tanh",
    };
    let current = label(mr);
    let mut chosen = None;
    let l = ui.label("Damper model").on_hover_text(MR_MODEL_HELP);
    egui::ComboBox::from_id_salt("variant-mr-model")
        .selected_text(current)
        .show_ui(ui, |ui| {
            let v_max = mr.as_ref().map_or(MrDamper::PUBLISHED_V_MAX, |d| d.v_max);
            let options = [
                (None, "Ideal damper c(t)·zdef'"),
                (
                    Some(MrDamper {
                        v_max,
                        ..MrDamper::bouc_wen()
                    }),
                    "Modified Bouc-Wen (Spencer et al. 1997), published parameters",
                ),
                (
                    Some(MrDamper {
                        v_max,
                        ..MrDamper::tanh()
                    }),
                    "Hyperbolic tangent fit of it (cheaper)",
                ),
            ];
            for (option, tip) in options {
                let name = label(&option);
                if ui
                    .selectable_label(name == current, name)
                    .on_hover_text(tip)
                    .clicked()
                    && name != current
                {
                    chosen = Some(option);
                }
            }
        })
        .response
        .labelled_by(l.id);
    ui.end_row();
    match chosen {
        Some(m) => {
            if m.is_some() {
                *actuator_hz = None;
            }
            *mr = m;
            true
        }
        None => false,
    }
}

/// The MR damper's fields: `v_max`, the model's parameters, and a button that restores the
/// published values; true when one changed.
fn mr_rows(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    i: usize,
    m: &mut MrDamper,
) -> bool {
    // The fields of the other model read as absent and are skipped.
    let mut ch = group_rows(ui, p, issues, Owner::Variant(i), Group::Mr);
    let published = match m.model {
        MrModel::BoucWen(_) => MrDamper::bouc_wen(),
        MrModel::Tanh(_) => MrDamper::tanh(),
    };
    ui.label("");
    let b = ui
        .add_enabled(*m != published, egui::Button::new("Published values"))
        .on_hover_text(
            "Restore the model's published parameters and v_max = 2.25 V (Help › Methods §12)",
        );
    if b.clicked() {
        *m = published;
        ch = true;
    }
    ui.end_row();
    ch
}

/// The LQ gains solved so far (the gain's text, or the solver's message), by a hash of the
/// vehicle and the weights; `None` while a solve runs.
#[derive(Clone, Default)]
struct LqGains(std::sync::Arc<std::sync::Mutex<std::collections::HashMap<u64, GainState>>>);

/// A solved gain's text or the solver's message; `None` while the solve runs.
type GainState = Option<Result<String, String>>;

/// The LQ gain of `w` on `veh`: solved once on a thread of its own (never on the UI thread),
/// then kept; `None` until the solve is done (the window repaints then).
fn lq_gain_cached(
    ctx: &egui::Context,
    veh: &suspension_engine::project::Vehicle,
    w: suspension_engine::project::LqWeights,
) -> Option<Result<String, String>> {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!("{veh:?}|{w:?}").hash(&mut h);
    let key = h.finish();
    let gains: LqGains =
        ctx.data_mut(|d| d.get_temp_mut_or_default::<LqGains>(egui::Id::NULL).clone());
    let mut map = gains.0.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(state) = map.get(&key) {
        return state.clone();
    }
    map.insert(key, None);
    drop(map);
    let (veh, ctx) = (veh.clone(), ctx.clone());
    std::thread::spawn(move || {
        let gain = suspension_engine::lq::lq_gain(&suspension_engine::model::Plant::new(&veh), &w)
            .map(|k| suspension_engine::lq::gain_text(&k));
        gains
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, Some(gain));
        ctx.request_repaint();
    });
    None
}

/// The LQ gain of the variant's committed weights on its vehicle, solved by the engine off
/// the UI thread and kept ([`lq_gain_cached`]), or the solver's message.
fn lq_gain_row(ui: &mut Ui, p: &Project, v: &suspension_engine::project::Variant) {
    ui.label("LQ gain K").on_hover_text(LQ_DEFINITION);
    let weights = match &v.damper {
        Damper::SemiActive { law, .. } => law.lq_weights(),
        Damper::Passive { .. } => None,
    };
    let gain = match (weights, p.vehicle(&v.vehicle)) {
        (Some(w), Some(veh)) => lq_gain_cached(ui.ctx(), veh, w),
        (Some(_), None) => Some(Err(format!(
            "vehicle '{}' is not in the project",
            v.vehicle
        ))),
        (None, _) => Some(Err("not an LQ law".into())),
    };
    let Some(gain) = gain else {
        ui.label(RichText::new("computing…").weak());
        ui.end_row();
        return;
    };
    match gain {
        Ok(k) => {
            ui.label(k).on_hover_text(
                "u* = -(K1·zdef + K2·z' + K3·zdeft + K4·zt'), for this variant's vehicle",
            );
        }
        Err(e) => {
            ui.add(
                egui::Label::new(
                    RichText::new(format!("no gain: {e}"))
                        .color(super::widgets::error_color(ui))
                        .small(),
                )
                .wrap(),
            );
        }
    }
    ui.end_row();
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
                "What the frequency indexes integrate (Help › Methods §6); printed beside every index",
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
            ch |= group_rows(ui, p, issues, Owner::Settings, Group::General);
        });
    ui.add_space(4.0);
    egui::CollapsingHeader::new("Sine sweep (Algorithm 1)")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-sine")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    ch |= group_rows(ui, p, issues, Owner::Settings, Group::SineSweep);
                });
        });
    egui::CollapsingHeader::new("Random road (Algorithm 2, Jc, Jrh)")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-noise")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    ch |= group_rows(ui, p, issues, Owner::Settings, Group::Noise);
                    let q = &mut s.noise;
                    let l = ui.label("Road source").on_hover_text(
                        "What the random-road test drives: the chapter's shaped white noise, or \
                         an ISO 8608 profile at speed (then the road RMS, the shaping corner and \
                         the noise seed are unused)",
                    );
                    ui.horizontal(|ui| {
                        let iso = q.iso_road.is_some();
                        if ui
                            .selectable_label(!iso, "shaped noise (chapter)")
                            .labelled_by(l.id)
                            .clicked()
                            && iso
                        {
                            q.iso_road = None;
                            ch = true;
                        }
                        if ui
                            .selectable_label(iso, "ISO 8608 profile")
                            .on_hover_text(ISO8608_CONVENTION)
                            .clicked()
                            && !iso
                        {
                            q.iso_road = Some(IsoRoad::default());
                            ch = true;
                        }
                    });
                    ui.end_row();
                    match &mut q.iso_road {
                        None => ch |= group_rows(ui, p, issues, Owner::Settings, Group::NoiseShape),
                        Some(road) => {
                            ch |= road_rows(ui, p, issues, RoadAt::Noise, road);
                            // The shaped noise's fields are hidden; a problem of theirs is not.
                            for f in Field::of_group(Group::NoiseShape) {
                                issue_rows(ui, issues, &FieldPath::settings(f).to_string());
                            }
                            issue_rows(ui, issues, "settings.noise.iso_road");
                        }
                    }
                });
        });
    egui::CollapsingHeader::new("ISO 8608 road tests")
        .default_open(true)
        .show(ui, |ui| {
            ch |= iso_tests_editor(ui, p, issues, &mut s.iso_tests, out);
        });
    egui::CollapsingHeader::new("Bump")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-bump")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    ch |= group_rows(ui, p, issues, Owner::Settings, Group::Bump);
                });
        });
    egui::CollapsingHeader::new("Ride (ISO 2631-1)")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("settings-ride")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    let q = &mut s.ride;
                    let l = ui.label("Weighting").on_hover_text(
                        "ISO 2631-1 frequency weighting of the chassis acceleration for a_w, \
                         crest factor, MTVV, VDV and the W·z̈ spectrum (the chassis stands in for \
                         the seat)",
                    );
                    egui::ComboBox::from_id_salt("settings-weighting")
                        .selected_text(q.weighting.label())
                        .show_ui(ui, |ui| {
                            for w in ComfortWeighting::ALL {
                                ch |= ui
                                    .selectable_value(&mut q.weighting, w, w.label())
                                    .changed();
                            }
                        })
                        .response
                        .labelled_by(l.id);
                    ui.end_row();
                    ui.label("Comfort indexes").on_hover_text(
                        "What J̃c and Jc integrate: off (default), the unweighted z̈ — the \
                         chapter's numbers; on, the weighted acceleration W·z̈",
                    );
                    ch |= ui
                        .checkbox(&mut q.weighted_comfort_index, "comfort indexes on W·z̈")
                        .changed();
                    ui.end_row();
                    ch |= num_row(
                        ui,
                        issues,
                        FieldPath::settings(Field::LowLoadFraction),
                        &mut q.low_load_fraction,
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
                    ch |= group_rows(ui, p, issues, Owner::Settings, Group::Tradeoff);
                });
        });
    egui::CollapsingHeader::new("Optimal bound (non-causal limit)")
        .default_open(true)
        .show(ui, |ui| {
            ch |= super::bound_panel::bound_settings(ui, p, issues, &mut s);
        });
    if ch {
        super::widgets::commit(ui, Edit::SetSettings(Box::new(s)), out);
    }
    // Messages shown at their field or row above; anything else is listed under the editor.
    let known: Vec<String> = issues
        .iter()
        .filter(|i| i.path.starts_with("settings."))
        .filter(|i| {
            let iso = i.path.contains("iso_");
            i.field.is_some()
                || (!iso && i.path.matches('.').count() <= 2)
                || (iso && iso_row_path(&i.path))
        })
        .map(|i| i.path.clone())
        .collect();
    leftover_issues(ui, issues, "settings", &known);
}

/// Whether the ISO editors show the messages of `path` on a row of their own.
fn iso_row_path(path: &str) -> bool {
    if path == "settings.iso_tests" || path == "settings.noise.iso_road" {
        return true;
    }
    let Some(rest) = path.strip_prefix("settings.iso_tests[") else {
        return false;
    };
    let Some((index, tail)) = rest.split_once(']') else {
        return false;
    };
    index.parse::<usize>().is_ok() && ["", ".name", ".road"].contains(&tail)
}

/// "C: Gd(n0) = 256·10⁻⁶ m³" or "Custom".
fn class_text(c: RoadClass) -> String {
    match c.letter() {
        Some(l) => format!("{l}: Gd(n0) = {}·10⁻⁶ m³", c.level().0 * 1e6),
        None => "Custom".into(),
    }
}

/// Grid rows of the ISO 8608 road at `at`: class (or a custom level and waviness), speed,
/// band and seed. Returns whether the user changed it.
fn road_rows(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    at: RoadAt,
    road: &mut IsoRoad,
) -> bool {
    let mut ch = false;
    let l = ui.label("Road class").on_hover_text(ISO8608_CONVENTION);
    egui::ComboBox::from_id_salt(("road-class", at))
        .selected_text(class_text(road.class))
        .width(210.0)
        .show_ui(ui, |ui| {
            for c in RoadClass::CLASSES {
                if ui
                    .selectable_label(road.class == c, class_text(c))
                    .clicked()
                    && road.class != c
                {
                    road.class = c;
                    ch = true;
                }
            }
            let custom = road.class.letter().is_none();
            if ui
                .selectable_label(custom, "Custom")
                .on_hover_text("Any level Gd(n0) and waviness w")
                .clicked()
                && !custom
            {
                let (gd_n0_m3, waviness) = road.class.level();
                road.class = RoadClass::Custom { gd_n0_m3, waviness };
                ch = true;
            }
        })
        .response
        .on_hover_text(ISO8608_CONVENTION)
        .labelled_by(l.id);
    ui.end_row();
    // Gd(n0) and w of a custom class, the speed, the band and the seed: from the table.
    ch |= group_rows(ui, p, issues, Owner::Road(at), Group::Road);
    ch
}

/// Grid rows of ISO test `i`'s measured profile: the speed, the file (typed or browsed),
/// the track, the detrending and the high-pass, and what was read of the file. Returns
/// whether the user changed it.
fn profile_rows(
    ui: &mut Ui,
    project: &Project,
    issues: &[ValidationIssue],
    i: usize,
    prof: &mut suspension_engine::project::RoadProfile,
    road: &mut IsoRoad,
    out: &mut Vec<Command>,
) -> bool {
    use suspension_engine::project::ProfileTrack;
    let p = format!("settings.iso_tests[{i}].profile");
    let mut ch = num_row(
        ui,
        issues,
        FieldPath {
            owner: Owner::Road(RoadAt::IsoTest(i)),
            field: Field::RoadSpeed,
        },
        &mut road.speed_m_s,
    );
    let l = ui.label("Profile file").on_hover_text(
        "A CSV table (x_m,z_m, or x_m,z_left_m,z_right_m) or an OpenCRG file (.crg), \
         relative to the project file's folder; Enter applies",
    );
    ui.horizontal(|ui| {
        // The button first: the name field takes the rest of the row.
        if ui
            .button("Browse…")
            .on_hover_text("Choose the profile file")
            .clicked()
        {
            out.push(Command::ImportProfile(i));
        }
        if let Some(f) = name_field(ui, egui::Id::unique(("profile-file", i)), &prof.file, l.id) {
            prof.file = f;
            ch = true;
        }
    });
    ui.end_row();
    issue_rows(ui, issues, &format!("{p}.file"));
    let l = ui
        .label("Track")
        .on_hover_text("Which elevation of a CSV table with two (z_left_m, z_right_m)");
    egui::ComboBox::from_id_salt(("profile-track", i))
        .selected_text(format!("{:?}", prof.track))
        .show_ui(ui, |ui| {
            for t in [ProfileTrack::Left, ProfileTrack::Right] {
                ch |= ui
                    .selectable_value(&mut prof.track, t, format!("{t:?}"))
                    .changed();
            }
        })
        .response
        .labelled_by(l.id);
    ui.end_row();
    issue_rows(ui, issues, &format!("{p}.track"));
    ui.label("Detrend")
        .on_hover_text("Remove the least-squares line of the driven section (grade and offset)");
    ch |= ui.checkbox(&mut prof.detrend, "remove the grade").changed();
    ui.end_row();
    ch |= opt_row(
        ui,
        issues,
        FieldPath {
            owner: Owner::IsoTest(i),
            field: Field::ProfileHighPass,
        },
        100.0,
        &mut prof.high_pass_m,
    );
    if !prof.file.trim().is_empty() {
        ui.label("Read");
        let text =
            match suspension_engine::profile::load_for_display(prof, &project.settings.base_dir) {
                Ok(r) => RichText::new(format!(
                    "{}, {:.1} m long, {} points{}",
                    r.what,
                    r.length_m(),
                    r.x.len(),
                    if r.filled > 0 {
                        format!(", {} missing value(s) filled", r.filled)
                    } else {
                        String::new()
                    }
                ))
                .weak(),
                Err(_) => RichText::new("not read (see the message above)").weak(),
            };
        ui.add(egui::Label::new(text.small()).wrap());
        ui.end_row();
    }
    ch
}

/// A name for a new ISO test that no test of `tests` has.
fn unique_test_name(tests: &[IsoTest], base: &str) -> String {
    let taken = |n: &str| tests.iter().any(|t| t.name == n);
    if !taken(base) {
        return base.to_string();
    }
    (2..)
        .map(|k| format!("{base} ({k})"))
        .find(|n| !taken(n))
        .unwrap_or_else(|| base.to_string())
}

/// The list of ISO 8608 road tests: name, road, duration and skip of each, with add and
/// remove. Returns whether the user changed it.
fn iso_tests_editor(
    ui: &mut Ui,
    project: &Project,
    issues: &[ValidationIssue],
    tests: &mut Vec<IsoTest>,
    out: &mut Vec<Command>,
) -> bool {
    let mut ch = false;
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Every variant runs each test; spectra use the random road's Welch settings. \
                 {ISO8608_CONVENTION}."
            ))
            .weak()
            .small(),
        )
        .wrap(),
    );
    for issue in issues.iter().filter(|i| i.path == "settings.iso_tests") {
        ui.label(
            RichText::new(&issue.message)
                .color(super::widgets::error_color(ui))
                .small(),
        );
    }
    let mut remove = None;
    for (i, t) in tests.iter_mut().enumerate() {
        let p = format!("settings.iso_tests[{i}]");
        ui.separator();
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("Test {}: {}", i + 1, t.road_label())).strong());
            if ui
                .button("Remove")
                .on_hover_text("Remove this ISO 8608 test")
                .clicked()
            {
                remove = Some(i);
            }
        });
        egui::Grid::new(("settings-iso", i))
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                let l = ui
                    .label("Test name")
                    .on_hover_text("Unique label of the test; the tabs and CSV files use it");
                if let Some(name) = name_field(ui, egui::Id::unique(("iso-name", i)), &t.name, l.id)
                {
                    t.name = name;
                    ch = true;
                }
                ui.end_row();
                issue_rows(ui, issues, &format!("{p}.name"));
                let l = ui.label("Road").on_hover_text(
                    "An ISO 8608 road generated from its class, or a measured profile read \
                     from a CSV table (x_m,z_m) or an OpenCRG file",
                );
                let mut measured = t.profile.is_some();
                egui::ComboBox::from_id_salt(("road-source", i))
                    .selected_text(if measured {
                        "Measured profile"
                    } else {
                        "ISO 8608 (generated)"
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut measured, false, "ISO 8608 (generated)");
                        ui.selectable_value(&mut measured, true, "Measured profile");
                    })
                    .response
                    .labelled_by(l.id);
                ui.end_row();
                if measured != t.profile.is_some() {
                    t.profile = measured.then(Default::default);
                    ch = true;
                }
                match &mut t.profile {
                    None => {
                        ch |= road_rows(ui, project, issues, RoadAt::IsoTest(i), &mut t.road);
                    }
                    Some(prof) => {
                        ch |= profile_rows(ui, project, issues, i, prof, &mut t.road, out);
                    }
                }
                issue_rows(ui, issues, &format!("{p}.road"));
                ch |= group_rows(ui, project, issues, Owner::IsoTest(i), Group::IsoTest);
                issue_rows(ui, issues, &p);
            });
    }
    if let Some(i) = remove {
        // A value refused in a test below moves up with its test's place: forget them all.
        let moved = (i..tests.len()).flat_map(|j| {
            FieldPath::all_of(Owner::IsoTest(j))
                .chain(FieldPath::all_of(Owner::Road(RoadAt::IsoTest(j))))
        });
        super::widgets::forget_refused(ui, moved);
        tests.remove(i);
        ch = true;
    }
    ui.add_space(2.0);
    if ui
        .button("Add ISO 8608 test")
        .on_hover_text("A class C road at 20 m/s, 60 s with a 10 s transient")
        .clicked()
    {
        let base = IsoTest::default();
        let name = unique_test_name(tests, &base.name);
        tests.push(IsoTest { name, ..base });
        ch = true;
    }
    ch
}
