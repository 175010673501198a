//! Parameter fields: a label with a tooltip, a drag field with its unit and range, and the
//! validation message for that field path right under it.

use std::ops::RangeInclusive;

use egui::{Color32, DragValue, RichText, Ui};

use super::commands::{Command, Edit};
use crate::project::{Project, ValidationIssue, validate};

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

fn refused_id(path: &str) -> egui::Id {
    egui::Id::unique(("refused-value", path))
}

fn refused(ui: &Ui, path: &str, doc_si: f64) -> Option<Refused> {
    let id = refused_id(path);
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
    path: String,
    shown: f64,
    doc_si: f64,
    dragged: bool,
}

fn note_change(ui: &Ui, path: &str, shown: f64, doc_si: f64, dragged: bool) {
    let c = FieldChange {
        path: path.to_string(),
        shown,
        doc_si,
        dragged,
    };
    ui.data_mut(|d| d.insert_temp(egui::Id::unique("field-change"), c));
}

/// Commit `edit` made by the field that changed in this frame: a typed value that the
/// validation rejects at that field (or at a rule that involves it, such as
/// `c_min <= c_max`) is refused and stays in the field with the message; anything else is
/// pushed as a command. Drags always commit (they stay inside the field's range).
pub fn commit(ui: &Ui, p: &Project, edit: Edit, out: &mut Vec<Command>) {
    let id = egui::Id::unique("field-change");
    let change: Option<FieldChange> = ui.data_mut(|d| {
        let c = d.get_temp(id);
        d.remove::<FieldChange>(id);
        c
    });
    if let Some(c) = &change
        && !c.dragged
    {
        let mut candidate = p.clone();
        if edit.clone().apply(&mut candidate).is_ok() {
            let here: Vec<String> = validate(&candidate)
                .into_iter()
                .filter(|i| i.concerns(&c.path))
                .map(|i| i.message)
                .collect();
            if !here.is_empty() {
                let r = Refused {
                    shown: c.shown,
                    doc_si: c.doc_si,
                    message: format!("not applied: {}", here.join("; ")),
                };
                ui.data_mut(|d| d.insert_temp(refused_id(&c.path), r));
                return;
            }
        }
        ui.data_mut(|d| d.remove::<Refused>(refused_id(&c.path)));
    }
    out.push(Command::Edit(edit));
}

pub fn error_color(ui: &Ui) -> Color32 {
    if ui.visuals().dark_mode {
        Color32::from_rgb(255, 110, 100)
    } else {
        Color32::from_rgb(190, 20, 20)
    }
}

/// Issues whose path is exactly `path`.
pub fn issues_at<'a>(
    issues: &'a [ValidationIssue],
    path: &'a str,
) -> impl Iterator<Item = &'a ValidationIssue> {
    issues.iter().filter(move |i| i.path == path)
}

/// Show messages of `path` in the second column of a two-column grid.
pub fn issue_rows(ui: &mut Ui, issues: &[ValidationIssue], path: &str) {
    for issue in issues_at(issues, path) {
        ui.label("");
        ui.label(RichText::new(&issue.message).color(error_color(ui)).small());
        ui.end_row();
    }
}

/// How a SI value is shown: `shown = si * scale`, in `unit`, limited to `range` (shown units).
pub struct Spec<'a> {
    pub label: &'a str,
    pub tooltip: &'a str,
    pub unit: &'a str,
    pub scale: f64,
    pub range: RangeInclusive<f64>,
    pub decimals: usize,
}

impl<'a> Spec<'a> {
    pub fn new(
        label: &'a str,
        unit: &'a str,
        range: RangeInclusive<f64>,
        tooltip: &'a str,
    ) -> Self {
        Spec {
            label,
            tooltip,
            unit,
            scale: 1.0,
            range,
            decimals: 3,
        }
    }

    pub fn scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    pub fn decimals(mut self, d: usize) -> Self {
        self.decimals = d;
        self
    }
}

fn range_text(spec: &Spec) -> String {
    format!(
        "{}\nRange: {} to {} {}",
        spec.tooltip,
        trim(*spec.range.start()),
        trim(*spec.range.end()),
        spec.unit
    )
}

fn trim(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A drag field that commits a typed value on Enter or when it loses focus (never per
/// keystroke) and never clamps what was typed: an out-of-range value stays as typed, marked
/// by the validation. Dragging stays within `range` and commits continuously.
fn drag(ui: &mut Ui, spec: &Spec, shown: &mut f64, invalid: bool) -> egui::Response {
    // Drag by a fraction of the value itself, so that wide ranges stay fine to drag.
    let span = spec.range.end() - spec.range.start();
    let speed = if shown.abs() > 1e-12 {
        shown.abs() * 0.004
    } else if span.is_finite() && span > 0.0 {
        span / 10_000.0
    } else {
        0.01
    };
    // While the field is edited as text (and in the frame it commits), no range applies:
    // the value typed is the value committed.
    let typing = typing_into(ui, ui.next_auto_id());
    let range = if typing {
        f64::NEG_INFINITY..=f64::INFINITY
    } else {
        spec.range.clone()
    };
    let mut dv = DragValue::new(shown)
        .range(range)
        .clamp_existing_to_range(false)
        .update_while_editing(false)
        .speed(speed)
        .max_decimals(spec.decimals.max(6))
        .min_decimals(0);
    if !spec.unit.is_empty() {
        dv = dv.suffix(format!(" {}", spec.unit));
    }
    let r = ui.add(dv);
    if invalid {
        outline_invalid(ui, &r);
    }
    r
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

/// The red outline of a field whose value the validation rejects.
fn outline_invalid(ui: &Ui, r: &egui::Response) {
    ui.painter().rect_stroke(
        r.rect.expand(1.0),
        2.0,
        egui::Stroke::new(1.5, error_color(ui)),
        egui::StrokeKind::Outside,
    );
}

/// The messages of `path`, on one line beside the field (elided, full text on hover), so
/// that a message appearing never moves a field.
fn message_beside(ui: &mut Ui, issues: &[ValidationIssue], path: &str, refused: Option<&str>) {
    let text: Vec<&str> = refused
        .into_iter()
        .chain(issues_at(issues, path).map(|i| i.message.as_str()))
        .collect();
    if text.is_empty() {
        return;
    }
    let full = text.join("\n");
    ui.add(egui::Label::new(RichText::new(&full).color(error_color(ui)).small()).truncate())
        .on_hover_text(full);
}

/// A grid row for a SI `f64`; returns true when the user changed it (then the caller
/// commits the edit with [`commit`]).
pub fn num_row(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    path: &str,
    spec: Spec,
    value: &mut f64,
) -> bool {
    let tip = range_text(&spec);
    let l = ui.label(spec.label).on_hover_text(&tip);
    let refused = refused(ui, path, *value);
    let mut shown = refused.as_ref().map_or(*value * spec.scale, |r| r.shown);
    let before = shown;
    let invalid = refused.is_some() || issues_at(issues, path).next().is_some();
    let r = ui
        .horizontal(|ui| {
            let r = drag(ui, &spec, &mut shown, invalid)
                .on_hover_text(&tip)
                .labelled_by(l.id);
            message_beside(
                ui,
                issues,
                path,
                refused.as_ref().map(|r| r.message.as_str()),
            );
            r
        })
        .inner;
    ui.end_row();
    if shown.is_finite() && shown != before {
        note_change(ui, path, shown, *value, r.dragged());
        *value = shown / spec.scale;
        return true;
    }
    false
}

/// A grid row for an optional value: a checkbox that turns it on, then the field.
pub fn opt_row(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    path: &str,
    spec: Spec,
    default_si: f64,
    value: &mut Option<f64>,
) -> bool {
    let tip = range_text(&spec);
    let mut on = value.is_some();
    let mut changed = false;
    if ui
        .checkbox(&mut on, spec.label)
        .on_hover_text(&tip)
        .changed()
    {
        *value = on.then_some(value.unwrap_or(default_si));
        changed = true;
    }
    ui.horizontal(|ui| {
        let mut message = None;
        if let Some(v) = value {
            let refused = refused(ui, path, *v);
            let mut shown = refused.as_ref().map_or(*v * spec.scale, |r| r.shown);
            let before = shown;
            let invalid = refused.is_some() || issues_at(issues, path).next().is_some();
            let r = drag(ui, &spec, &mut shown, invalid).on_hover_text(&tip);
            if shown.is_finite() && shown != before {
                note_change(ui, path, shown, *v, r.dragged());
                *v = shown / spec.scale;
                changed = true;
            }
            message = refused.map(|r| r.message);
        } else {
            ui.label(RichText::new("off").weak());
        }
        message_beside(ui, issues, path, message.as_deref());
    });
    ui.end_row();
    changed
}

/// A grid row for an integer (committed like `num_row`, never clamped).
#[allow(clippy::too_many_arguments)]
pub fn int_row<T: egui::emath::Numeric>(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    path: &str,
    label: &str,
    unit: &str,
    tooltip: &str,
    range: RangeInclusive<T>,
    value: &mut T,
) -> bool {
    let tip = format!(
        "{tooltip}\nRange: {} to {} {unit}",
        range.start().to_f64(),
        range.end().to_f64()
    );
    let l = ui.label(label).on_hover_text(&tip);
    let before = value.to_f64();
    let invalid = issues_at(issues, path).next().is_some();
    ui.horizontal(|ui| {
        let typing = typing_into(ui, ui.next_auto_id());
        let (lo, hi) = if typing {
            (T::MIN, T::MAX)
        } else {
            (*range.start(), *range.end())
        };
        let mut dv = DragValue::new(value)
            .range(lo..=hi)
            .clamp_existing_to_range(false)
            .update_while_editing(false)
            .speed(0.2);
        if !unit.is_empty() {
            dv = dv.suffix(format!(" {unit}"));
        }
        let r = ui.add(dv).on_hover_text(&tip).labelled_by(l.id);
        if invalid {
            outline_invalid(ui, &r);
        }
        if value.to_f64() != before {
            note_change(ui, path, value.to_f64(), before, r.dragged());
        }
        message_beside(ui, issues, path, None);
    });
    ui.end_row();
    value.to_f64() != before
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
