//! Parameter fields: a label with a tooltip, a drag field with its unit and range, and the
//! validation message for that field path right under it.

use std::ops::RangeInclusive;

use egui::{Color32, DragValue, RichText, Ui};

use crate::project::ValidationIssue;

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
    let mut dv = DragValue::new(shown)
        .range(spec.range.clone())
        .clamp_existing_to_range(false)
        .speed(speed)
        .max_decimals(spec.decimals)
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

/// The red outline of a field whose value the validation rejects.
fn outline_invalid(ui: &Ui, r: &egui::Response) {
    ui.painter().rect_stroke(
        r.rect.expand(1.0),
        2.0,
        egui::Stroke::new(1.5, error_color(ui)),
        egui::StrokeKind::Outside,
    );
}

/// A grid row for a SI `f64`; returns true when the user changed it.
pub fn num_row(
    ui: &mut Ui,
    issues: &[ValidationIssue],
    path: &str,
    spec: Spec,
    value: &mut f64,
) -> bool {
    let tip = range_text(&spec);
    let l = ui.label(spec.label).on_hover_text(&tip);
    let mut shown = *value * spec.scale;
    let invalid = issues_at(issues, path).next().is_some();
    let r = drag(ui, &spec, &mut shown, invalid)
        .on_hover_text(&tip)
        .labelled_by(l.id);
    ui.end_row();
    issue_rows(ui, issues, path);
    if r.changed() && shown.is_finite() {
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
    if let Some(v) = value {
        let mut shown = *v * spec.scale;
        let invalid = issues_at(issues, path).next().is_some();
        let r = drag(ui, &spec, &mut shown, invalid).on_hover_text(&tip);
        if r.changed() && shown.is_finite() {
            *v = shown / spec.scale;
            changed = true;
        }
    } else {
        ui.label(RichText::new("off").weak());
    }
    ui.end_row();
    issue_rows(ui, issues, path);
    changed
}

/// A grid row for an integer.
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
    let mut dv = DragValue::new(value)
        .range(range)
        .clamp_existing_to_range(false)
        .speed(0.2);
    if !unit.is_empty() {
        dv = dv.suffix(format!(" {unit}"));
    }
    let invalid = issues_at(issues, path).next().is_some();
    let r = ui.add(dv).on_hover_text(&tip).labelled_by(l.id);
    if invalid {
        outline_invalid(ui, &r);
    }
    ui.end_row();
    issue_rows(ui, issues, path);
    r.changed()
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
