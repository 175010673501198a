//! Parameter fields. Every numeric field takes its label, tooltip, unit, display scale and
//! drag range from the project's field table (`project::fields`), the one the validation
//! checks against; its messages are the validation's issues for its typed path, shown on
//! the field's own row so that a message never moves a field.

use egui::{Color32, DragValue, RichText, Ui};

use super::commands::{Command, Edit};
use suspension_engine::project::fields::{Field, FieldPath, FieldSpec, Group, Owner};
use suspension_engine::project::{Project, ValidationIssue};

/// A typed value the validation refused: it stays in its field, marked, with the message
/// beside it, and the project keeps its value (nothing runs on it).
#[derive(Clone, Debug)]
struct Refused {
    /// The value as typed, in the field's units.
    shown: f64,
    /// The project's value (SI) when it was refused; another change of it (undo, a load)
    /// drops the refused value.
    doc_si: f64,
    message: String,
}

fn refused_id(f: FieldPath) -> egui::Id {
    egui::Id::unique(("refused-value", f))
}

/// Drop the refused values of `fields` (their owner moved: a list item above was removed,
/// so the same path now belongs to another item).
pub fn forget_refused(ui: &Ui, fields: impl IntoIterator<Item = FieldPath>) {
    ui.data_mut(|d| {
        for f in fields {
            d.remove::<Refused>(refused_id(f));
        }
    });
}

fn refused(ui: &Ui, f: FieldPath, doc_si: f64) -> Option<Refused> {
    let id = refused_id(f);
    let r: Refused = ui.data(|d| d.get_temp(id))?;
    if r.doc_si.to_bits() != doc_si.to_bits() {
        ui.data_mut(|d| d.remove::<Refused>(id));
        return None;
    }
    Some(r)
}

/// The last field changed in this frame: path, value shown (field units), project value (SI).
#[derive(Clone, Debug)]
struct FieldChange {
    field: FieldPath,
    shown: f64,
    dragged: bool,
}

fn change_id() -> egui::Id {
    egui::Id::unique("field-change")
}

fn note_change(ui: &Ui, field: FieldPath, shown: f64, dragged: bool) {
    let c = FieldChange {
        field,
        shown,
        dragged,
    };
    ui.data_mut(|d| d.insert_temp(change_id(), c));
}

/// Commit the change of this frame: the numeric field that changed is one
/// `Edit::SetField` (a typed value, which the session validates and may refuse at the field,
/// or a drag, which always commits since it stays inside the field's range); a change of
/// anything else is `edit`, the edited group as a whole.
pub fn commit(ui: &Ui, edit: Edit, out: &mut Vec<Command>) {
    let change: Option<FieldChange> = ui.data_mut(|d| {
        let c = d.get_temp(change_id());
        d.remove::<FieldChange>(change_id());
        c
    });
    match change {
        Some(c) => {
            ui.data_mut(|d| d.remove::<Refused>(refused_id(c.field)));
            let scale = c.field.field.spec().scale;
            out.push(Command::Edit(Edit::SetField {
                path: c.field,
                value: c.shown / scale,
                typed: !c.dragged,
            }));
        }
        None => out.push(Command::Edit(edit)),
    }
}

/// Keep the refused typed value `si` of field `f` in its field with `message` (the
/// project's value stays `doc_si`).
pub fn refuse(ctx: &egui::Context, f: FieldPath, si: f64, doc_si: f64, message: String) {
    let r = Refused {
        shown: si * f.field.spec().scale,
        doc_si,
        message,
    };
    ctx.data_mut(|d| d.insert_temp(refused_id(f), r));
}

pub fn error_color(ui: &Ui) -> Color32 {
    if ui.visuals().dark_mode {
        Color32::from_rgb(255, 110, 100)
    } else {
        Color32::from_rgb(190, 20, 20)
    }
}

/// Issues of the field `f`.
fn issues_of(issues: &[ValidationIssue], f: FieldPath) -> impl Iterator<Item = &ValidationIssue> {
    issues.iter().filter(move |i| i.field == Some(f))
}

/// Show the messages of a non-numeric field (`path`) in the second column of a two-column
/// grid, under it.
pub fn issue_rows(ui: &mut Ui, issues: &[ValidationIssue], path: &str) {
    for issue in issues.iter().filter(|i| i.path == path) {
        ui.label("");
        ui.label(RichText::new(&issue.message).color(error_color(ui)).small());
        ui.end_row();
    }
}

fn tooltip(spec: &FieldSpec) -> String {
    format!("{}\nAllowed: {}", spec.meaning, spec.shown_range())
}

/// Whether the field `id` is being typed into, or was in the previous frame (the frame in
/// which a typed value is committed comes after focus is lost).
fn typing_into(ui: &Ui, id: egui::Id) -> bool {
    let focused = ui.memory(|m| m.has_focus(id));
    let flag = id.with("was-typing");
    let was = ui.data(|d| d.get_temp::<bool>(flag)).unwrap_or(false);
    if focused != was {
        ui.data_mut(|d| d.insert_temp(flag, focused));
    }
    focused || was
}

/// A drag field that commits a typed value on Enter or when it loses focus (never per
/// keystroke) and never clamps what was typed: an out-of-range value stays as typed, marked
/// by the validation. Dragging stays within the field's allowed range and commits
/// continuously.
fn drag(ui: &mut Ui, spec: &FieldSpec, shown: &mut f64, invalid: bool) -> egui::Response {
    let range = spec.range.scaled(spec.scale);
    // Drag by a fraction of the value itself, so that wide ranges stay fine to drag.
    let span = range.hi - range.lo;
    let speed = if spec.integer {
        0.2
    } else if shown.abs() > 1e-12 {
        shown.abs() * 0.004
    } else if span.is_finite() && span > 0.0 {
        span / 10_000.0
    } else {
        0.01
    };
    // While the field is edited as text (and in the frame it commits), no range applies:
    // the value typed is the value committed.
    let typing = typing_into(ui, ui.next_auto_id());
    let (lo, hi) = if typing {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (range.lo, range.hi)
    };
    let mut dv = DragValue::new(shown)
        .range(lo..=hi)
        .clamp_existing_to_range(false)
        .update_while_editing(false)
        .speed(speed)
        .max_decimals(if spec.integer {
            0
        } else {
            spec.decimals.max(6)
        })
        .min_decimals(0);
    if !spec.shown_unit.is_empty() {
        dv = dv.suffix(format!(" {}", spec.shown_unit));
    }
    let r = ui.add(dv);
    if invalid {
        outline_invalid(ui, &r);
    }
    r
}

/// The red outline of a field whose value the validation rejects.
fn outline_invalid(ui: &Ui, r: &egui::Response) {
    ui.painter().rect_stroke(
        r.rect.expand(1.0),
        2.0,
        egui::Stroke::new(1.5, error_color(ui)),
        egui::StrokeKind::Outside,
    );
}

/// The messages of `f` (its refused value's first), in full and wrapped, in the second
/// column of a grid row of their own under the field.
fn message_row(ui: &mut Ui, issues: &[ValidationIssue], f: FieldPath) {
    let refused = refused_of(ui, f);
    let text: Vec<String> = refused
        .into_iter()
        .chain(issues_of(issues, f).map(|i| i.message.clone()))
        .collect();
    if text.is_empty() {
        return;
    }
    ui.label("");
    // Wrapped at the visible edge of the panel (a grid column may be wider than it).
    let width = (ui.clip_rect().right() - ui.cursor().left() - 4.0).max(120.0);
    let label = egui::Label::new(
        RichText::new(text.join("\n"))
            .color(error_color(ui))
            .small(),
    )
    .wrap();
    ui.scope(|ui| {
        ui.set_max_width(width);
        ui.add(label);
    });
    ui.end_row();
}

/// The message of the refused value of `f`, if one is kept.
fn refused_of(ui: &Ui, f: FieldPath) -> Option<String> {
    ui.data(|d| d.get_temp::<Refused>(refused_id(f)))
        .map(|r| r.message)
}

/// The field itself, with its refused value and messages, in a horizontal layout; the
/// SI `value` changes when the user changed the field.
fn field(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    f: FieldPath,
    value: &mut f64,
    label: egui::Id,
) -> bool {
    let spec = f.field.spec();
    let tip = tooltip(&spec);
    let refused = refused(ui, f, *value);
    let mut shown = refused.as_ref().map_or(*value * spec.scale, |r| r.shown);
    let before = shown;
    let invalid = refused.is_some() || issues_of(issues, f).next().is_some();
    let r = drag(ui, &spec, &mut shown, invalid)
        .on_hover_text(&tip)
        .labelled_by(label);
    if shown.is_finite() && shown != before {
        note_change(ui, f, shown, r.dragged());
        *value = shown / spec.scale;
        return true;
    }
    false
}

/// The numeric field `f` (SI `value`) with its label, inline (a view's control, outside
/// a grid); a refused value's message follows it. True when the user changed it (the
/// caller then commits the edit with [`commit`]).
pub fn inline_field(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    f: FieldPath,
    value: &mut f64,
) -> bool {
    let spec = f.field.spec();
    let l = ui.label(spec.label).on_hover_text(tooltip(&spec));
    let changed = field(ui, issues, f, value, l.id);
    if let Some(m) = refused_of(ui, f) {
        ui.label(RichText::new(m).color(error_color(ui)).small());
    } else if let Some(i) = issues_of(issues, f).next() {
        ui.label(
            RichText::new(i.message_at(f))
                .color(error_color(ui))
                .small(),
        );
    }
    changed
}

/// A grid row for the numeric field `f` (SI `value`); returns true when the user changed it
/// (the caller then commits the edit with [`commit`]).
pub fn num_row(ui: &mut Ui, issues: &[ValidationIssue], f: FieldPath, value: &mut f64) -> bool {
    let spec = f.field.spec();
    let l = ui.label(spec.label).on_hover_text(tooltip(&spec));
    let changed = ui.horizontal(|ui| field(ui, issues, f, value, l.id)).inner;
    ui.end_row();
    message_row(ui, issues, f);
    changed
}

/// A grid row for an optional field: a checkbox that turns it on (at `default_si`), then the
/// field.
pub fn opt_row(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    f: FieldPath,
    default_si: f64,
    value: &mut Option<f64>,
) -> bool {
    let spec = f.field.spec();
    let mut on = value.is_some();
    let mut changed = false;
    let l = ui
        .checkbox(&mut on, spec.label)
        .on_hover_text(tooltip(&spec));
    if l.changed() {
        *value = on.then_some(value.unwrap_or(default_si));
        changed = true;
    }
    ui.horizontal(|ui| match value {
        Some(v) => changed |= field(ui, issues, f, v, l.id),
        None => {
            ui.label(RichText::new("off").weak());
        }
    });
    ui.end_row();
    message_row(ui, issues, f);
    changed
}

/// A grid row for a whole-number field.
pub fn int_row<T: egui::emath::Numeric>(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    f: FieldPath,
    value: &mut T,
) -> bool {
    let before = value.to_f64();
    let mut x = before;
    if !num_row(ui, issues, f, &mut x) {
        return false;
    }
    // A value the type cannot hold is refused as typed, never saturated.
    let (lo, hi) = (T::MIN.to_f64(), T::MAX.to_f64());
    if x.fract() != 0.0 || x < lo || x > hi {
        ui.data_mut(|d| d.remove::<FieldChange>(change_id()));
        let r = Refused {
            shown: x,
            doc_si: before,
            message: format!("not applied: must be a whole number from {lo} to {hi}"),
        };
        ui.data_mut(|d| d.insert_temp(refused_id(f), r));
        return false;
    }
    *value = T::from_f64(x);
    true
}

/// One grid row per field of `group` that `owner` has in `p` (in table order; the optional
/// fields, which have their own switch, left out), each read from `p`; true when one
/// changed (the caller commits with [`commit`], which sends it as that field's edit).
pub fn group_rows(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    owner: Owner,
    group: Group,
) -> bool {
    let mut changed = false;
    for field in Field::of_group(group).filter(|f| !f.optional()) {
        let path = FieldPath { owner, field };
        let Some(mut value) = path.get(p) else {
            continue;
        };
        changed |= if field.spec().integer {
            let mut whole = value as u64;
            int_row(ui, issues, path, &mut whole)
        } else {
            num_row(ui, issues, path, &mut value)
        };
    }
    changed
}

/// Messages under `prefix` that no field showed (e.g. whole-object problems).
pub fn leftover_issues(ui: &mut Ui, issues: &[ValidationIssue], prefix: &str, shown: &[String]) {
    for i in issues.iter().filter(|i| {
        (i.path == prefix
            || i.path.starts_with(&format!("{prefix}."))
            || i.path.starts_with(&format!("{prefix}[")))
            && !shown.iter().any(|s| s == &i.path)
    }) {
        ui.label(
            RichText::new(format!("{}: {}", i.path, i.message))
                .color(error_color(ui))
                .small(),
        );
    }
}

/// A name field that commits when editing ends (focus lost or Enter) instead of on every
/// keystroke, so a name can be cleared and retyped and may clash with another name while it
/// is being typed. Returns the new name, trimmed, when it differs from `current`.
pub fn name_field(ui: &mut Ui, id: egui::Id, current: &str, label: egui::Id) -> Option<String> {
    let buf_id = id.with("buffer");
    let mut buf: String = ui
        .data(|d| d.get_temp::<String>(buf_id))
        .unwrap_or_else(|| current.to_string());
    let r = ui
        .add(egui::TextEdit::singleline(&mut buf).id(id))
        .labelled_by(label);
    if r.has_focus() {
        ui.data_mut(|d| d.insert_temp(buf_id, buf));
        return None;
    }
    ui.data_mut(|d| d.remove::<String>(buf_id));
    let name = buf.trim();
    (r.lost_focus() && !name.is_empty() && name != current).then(|| name.to_string())
}

/// A plot-colour swatch that opens a palette (the ten plot colours and their lighter and
/// darker shades) with R, G, B fields. egui's own colour picker needs an emoji glyph
/// (its copy button) that no shipped font has. Returns the colour chosen.
pub fn color_button(ui: &mut Ui, index: usize, color: [u8; 3]) -> Option<[u8; 3]> {
    let c = Color32::from_rgb(color[0], color[1], color[2]);
    let r = ui
        .add(
            egui::Button::new("")
                .fill(c)
                .min_size(egui::vec2(36.0, 16.0)),
        )
        .on_hover_text("Plot colour");
    let mut chosen = None;
    egui::Popup::from_toggle_button_response(&r)
        .id(egui::Id::unique(("colour-popup", index)))
        .close_behavior(egui::PopupCloseBehavior::CloseOnClickOutside)
        .show(|ui| {
            ui.label("Plot colour");
            egui::Grid::new(("palette", index))
                .spacing([4.0, 4.0])
                .show(ui, |ui| {
                    for shade in [-0.35f32, 0.0, 0.35] {
                        for base in super::commands::PALETTE {
                            let rgb = base.map(|x| {
                                let x = f32::from(x);
                                let y = if shade < 0.0 {
                                    x * (1.0 + shade)
                                } else {
                                    x + (255.0 - x) * shade
                                };
                                y.round().clamp(0.0, 255.0) as u8
                            });
                            let swatch = Color32::from_rgb(rgb[0], rgb[1], rgb[2]);
                            let b = egui::Button::new("")
                                .fill(swatch)
                                .min_size(egui::vec2(18.0, 18.0))
                                .selected(rgb == color);
                            if ui.add(b).clicked() {
                                chosen = Some(rgb);
                            }
                        }
                        ui.end_row();
                    }
                });
            ui.horizontal(|ui| {
                let mut rgb = color;
                let mut changed = false;
                for (k, name) in ["R", "G", "B"].iter().enumerate() {
                    changed |= ui
                        .add(
                            DragValue::new(&mut rgb[k])
                                .prefix(format!("{name} "))
                                .speed(0.5),
                        )
                        .changed();
                }
                if changed {
                    chosen = Some(rgb);
                }
            });
        });
    chosen.filter(|c| *c != color)
}
