//! The editor of the project's parameter studies: which variant, which parameter(s), which
//! values, the weighting of the best point. Every change is one undoable edit of the whole
//! list; typed numbers commit on Enter or when the field loses focus.

use egui::{DragValue, RichText, Ui};

use super::commands::{Command, Edit};
use super::widgets::{error_color, issue_rows, leftover_issues, name_field};
use suspension_engine::project::study::{MAX_AXIS_POINTS, Parameter};
use suspension_engine::project::{Project, Study, StudyAxis, StudyValues, ValidationIssue};

/// A number field that commits a typed value on Enter or focus loss (never per keystroke),
/// shown in the parameter's editor unit (`scale`). True when the SI `value` changed.
fn number(ui: &mut Ui, value: &mut f64, scale: f64, unit: &str, label: egui::Id) -> bool {
    let mut shown = *value * scale;
    let before = shown;
    let speed = (shown.abs() * 0.004).max(1e-3);
    let mut dv = DragValue::new(&mut shown)
        .update_while_editing(false)
        .speed(speed)
        .max_decimals(6)
        .min_decimals(0);
    if !unit.is_empty() {
        dv = dv.suffix(format!(" {unit}"));
    }
    ui.add(dv).labelled_by(label);
    if shown.is_finite() && shown != before {
        *value = shown / scale;
        return true;
    }
    false
}

/// The list of values as text ("10, 15, 20" in the editor's unit), committed when editing
/// ends. A text that does not parse is kept in the field with the message.
fn list_field(ui: &mut Ui, id: egui::Id, values: &mut Vec<f64>, scale: f64) -> bool {
    // Shortest round-trip form: leaving the field without a change changes nothing.
    let current: String = values
        .iter()
        .map(|v| format!("{}", v * scale))
        .collect::<Vec<_>>()
        .join(", ");
    let buf_id = id.with("buffer");
    let err_id = id.with("error");
    let mut buf: String = ui
        .data(|d| d.get_temp::<String>(buf_id))
        .unwrap_or_else(|| current.clone());
    let r = ui.add(
        egui::TextEdit::singleline(&mut buf)
            .id(id)
            .desired_width(200.0)
            .hint_text("e.g. 10, 15, 20"),
    );
    if r.has_focus() {
        ui.data_mut(|d| d.insert_temp(buf_id, buf));
        return false;
    }
    if !r.lost_focus() {
        if let Some(e) = ui.data(|d| d.get_temp::<String>(err_id)) {
            ui.label(RichText::new(e).color(error_color(ui)).small());
        } else {
            ui.data_mut(|d| d.remove::<String>(buf_id));
        }
        return false;
    }
    let parsed: Result<Vec<f64>, String> = buf
        .split([',', ';', ' '])
        .filter(|t| !t.trim().is_empty())
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(|x| x / scale)
                .ok_or_else(|| format!("not a number: '{}'", t.trim()))
        })
        .collect();
    match parsed {
        Ok(v) if v != *values => {
            ui.data_mut(|d| {
                d.remove::<String>(buf_id);
                d.remove::<String>(err_id);
            });
            *values = v;
            true
        }
        Ok(_) => {
            ui.data_mut(|d| {
                d.remove::<String>(buf_id);
                d.remove::<String>(err_id);
            });
            false
        }
        Err(e) => {
            // The text stays in the field, with the message, until it is corrected.
            ui.data_mut(|d| {
                d.insert_temp(err_id, format!("not applied: {e}"));
                d.insert_temp(buf_id, buf);
            });
            false
        }
    }
}

fn kind_label(v: &StudyValues) -> &'static str {
    match v {
        StudyValues::List(_) => "list",
        StudyValues::Linear { .. } => "linear range",
        StudyValues::Log { .. } => "log range",
    }
}

/// The values of `axis` switched to another kind, keeping its span.
fn switch_kind(v: &StudyValues, kind: usize) -> StudyValues {
    let list = v.values();
    let (from, to) = (
        list.first().copied().unwrap_or(1.0),
        list.last().copied().unwrap_or(2.0),
    );
    let points = list.len().max(2);
    match kind {
        0 => StudyValues::List(list),
        1 => StudyValues::Linear { from, to, points },
        _ => StudyValues::Log {
            from: if from > 0.0 { from } else { 1.0 },
            to: if to > 0.0 { to } else { 10.0 },
            points,
        },
    }
}

/// Rows of one axis; true when it changed.
fn axis_rows(
    ui: &mut Ui,
    p: &Project,
    study: &Study,
    k: usize,
    a: usize,
    axis: &mut StudyAxis,
    issues: &[ValidationIssue],
) -> bool {
    let mut ch = false;
    let path = format!("studies[{k}].axes[{a}]");
    let base = p.variant(&study.variant);
    let params = base
        .map(|v| Parameter::all_for(v, p.vehicle(&v.vehicle)))
        .unwrap_or_default();
    let current = Parameter::parse(&axis.parameter);
    let (scale, unit) = current.map_or((1.0, ""), |q| {
        let s = q.field.spec();
        (s.scale, s.shown_unit)
    });
    let l = ui.label(format!("Parameter {}", a + 1));
    let shown = current.map_or(axis.parameter.clone(), |q| {
        format!("{} ({})", q.label(), q.path())
    });
    egui::ComboBox::from_id_salt(("study-param", k, a))
        .selected_text(shown)
        .width(220.0)
        .show_ui(ui, |ui| {
            for q in &params {
                let text = format!("{} ({})", q.label(), q.path());
                if ui
                    .selectable_label(current == Some(*q), text)
                    .on_hover_text(q.field.spec().meaning)
                    .clicked()
                    && current != Some(*q)
                {
                    axis.parameter = q.path();
                    if let Some(v) = base {
                        axis.values = q.starting_values(p, v);
                    }
                    ch = true;
                }
            }
        })
        .response
        .labelled_by(l.id);
    ui.end_row();
    issue_rows(ui, issues, &format!("{path}.parameter"));
    let l = ui.label("Values");
    ui.horizontal(|ui| {
        let mut kind = match axis.values {
            StudyValues::List(_) => 0,
            StudyValues::Linear { .. } => 1,
            StudyValues::Log { .. } => 2,
        };
        let before = kind;
        egui::ComboBox::from_id_salt(("study-kind", k, a))
            .selected_text(kind_label(&axis.values))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut kind, 0, "list");
                ui.selectable_value(&mut kind, 1, "linear range");
                ui.selectable_value(&mut kind, 2, "log range");
            })
            .response
            .labelled_by(l.id);
        if kind != before {
            axis.values = switch_kind(&axis.values, kind);
            ch = true;
        }
    });
    ui.end_row();
    match &mut axis.values {
        StudyValues::List(v) => {
            let l = ui.label(if unit.is_empty() {
                "List".to_string()
            } else {
                format!("List [{unit}]")
            });
            ch |= list_field(ui, egui::Id::unique(("study-list", k, a)), v, scale);
            let _ = l;
            ui.end_row();
        }
        StudyValues::Linear { from, to, points } | StudyValues::Log { from, to, points } => {
            let l = ui.label("From");
            ch |= number(ui, from, scale, unit, l.id);
            ui.end_row();
            issue_rows(ui, issues, &format!("{path}.values.from"));
            let l = ui.label("To");
            ch |= number(ui, to, scale, unit, l.id);
            ui.end_row();
            issue_rows(ui, issues, &format!("{path}.values.to"));
            let l = ui.label("Points");
            // No range here: a typed count is kept as typed and the validation marks it.
            let r = ui
                .add(
                    DragValue::new(points)
                        .update_while_editing(false)
                        .clamp_existing_to_range(false),
                )
                .on_hover_text(format!("1 to {MAX_AXIS_POINTS} values"))
                .labelled_by(l.id);
            ch |= r.changed();
            ui.end_row();
            issue_rows(ui, issues, &format!("{path}.values.points"));
        }
    }
    issue_rows(ui, issues, &format!("{path}.values"));
    ch
}

/// A new study of `p`: the first semi-active variant's family, else the first variant's
/// first parameter over a small range.
fn new_study(p: &Project) -> Option<Study> {
    let taken = |n: &str| p.studies.iter().any(|s| s.name == n);
    let mut s = p.variants.iter().find_map(Study::family_of).or_else(|| {
        let v = p.variants.first()?;
        let q = *Parameter::all_for(v, p.vehicle(&v.vehicle)).first()?;
        Some(Study {
            name: format!("{} study", v.name),
            variant: v.name.clone(),
            axes: vec![StudyAxis {
                parameter: q.path(),
                values: StudyValues::Log {
                    from: 500.0,
                    to: 5000.0,
                    points: 9,
                },
            }],
            time_indexes: false,
            comfort_weight: 0.5,
        })
    })?;
    let base = s.name.clone();
    let mut n = 2;
    while taken(&s.name) {
        s.name = format!("{base} {n}");
        n += 1;
    }
    Some(s)
}

pub fn studies_editor(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    out: &mut Vec<Command>,
) {
    ui.heading("Parameter studies");
    ui.label(
        RichText::new(
            "Each value is a variant of its own (same results and cache as a separate variant \
             with that value), normalised by the reference. Shown in the Studies tab; one-\
             parameter studies also as families on the trade-off plane.",
        )
        .weak(),
    );
    let mut studies = p.studies.clone();
    let mut ch = false;
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Add study")
            .on_hover_text("A study of the first semi-active variant's tuning parameter")
            .clicked()
            && let Some(s) = new_study(p)
        {
            studies.push(s);
            ch = true;
        }
        if ui
            .button("Add a family for every law")
            .on_hover_text(
                "One study per semi-active variant that has none: the parameter that moves \
                 its law between comfort and road holding (α, β, a weight, or c_max)",
            )
            .clicked()
        {
            for v in &p.variants {
                if studies.iter().any(|s| s.variant == v.name) {
                    continue;
                }
                if let Some(s) = Study::family_of(v)
                    && !studies.iter().any(|x| x.name == s.name)
                {
                    studies.push(s);
                    ch = true;
                }
            }
        }
    });
    let mut remove = None;
    for k in 0..studies.len() {
        let st_before = studies[k].clone();
        let points = st_before.len();
        let header = format!("{} — {} point(s)", st_before.name, points);
        let header = if issues
            .iter()
            .any(|i| i.path.starts_with(&format!("studies[{k}]")))
        {
            RichText::new(format!("{header} (!)")).color(error_color(ui))
        } else {
            RichText::new(header)
        };
        egui::CollapsingHeader::new(header)
            .id_salt(("study", k))
            .default_open(k + 1 == studies.len())
            .show(ui, |ui| {
                let st = &mut studies[k];
                egui::Grid::new(("study-grid", k))
                    .num_columns(2)
                    .striped(true)
                    .show(ui, |ui| {
                        let l = ui.label("Name");
                        if let Some(n) =
                            name_field(ui, egui::Id::unique(("study-name", k)), &st.name, l.id)
                        {
                            st.name = n;
                            ch = true;
                        }
                        ui.end_row();
                        issue_rows(ui, issues, &format!("studies[{k}].name"));
                        let l = ui.label("Variant");
                        egui::ComboBox::from_id_salt(("study-variant", k))
                            .selected_text(&st.variant)
                            .show_ui(ui, |ui| {
                                for v in &p.variants {
                                    if ui.selectable_label(st.variant == v.name, &v.name).clicked()
                                        && st.variant != v.name
                                    {
                                        st.variant = v.name.clone();
                                        // Keep the parameters the new variant has.
                                        let allowed = Parameter::all_for(v, p.vehicle(&v.vehicle));
                                        for ax in &mut st.axes {
                                            if !Parameter::parse(&ax.parameter)
                                                .is_some_and(|q| allowed.contains(&q))
                                                && let Some(q) = allowed.first()
                                            {
                                                ax.parameter = q.path();
                                            }
                                        }
                                        ch = true;
                                    }
                                }
                            })
                            .response
                            .labelled_by(l.id);
                        ui.end_row();
                        issue_rows(ui, issues, &format!("studies[{k}].variant"));
                        let snapshot = st.clone();
                        for a in 0..st.axes.len() {
                            ch |= axis_rows(ui, p, &snapshot, k, a, &mut st.axes[a], issues);
                        }
                        issue_rows(ui, issues, &format!("studies[{k}].axes"));
                        let l = ui.label("Comfort weight w").on_hover_text(
                            "The best point minimises w·J̃c + (1 − w)·J̃rh (0: road holding only, \
                             1: comfort only)",
                        );
                        let r = ui
                            .add(
                                DragValue::new(&mut st.comfort_weight)
                                    .speed(0.01)
                                    .max_decimals(3)
                                    .update_while_editing(false),
                            )
                            .labelled_by(l.id);
                        ch |= r.changed();
                        ui.end_row();
                        issue_rows(ui, issues, &format!("studies[{k}].comfort_weight"));
                        let l = ui.label("Time indexes");
                        ch |= ui
                            .checkbox(&mut st.time_indexes, "also the random road (Jc, Jrh)")
                            .labelled_by(l.id)
                            .changed();
                        ui.end_row();
                    });
                ui.horizontal(|ui| {
                    if st.axes.len() == 1 {
                        if ui
                            .button("Add a second parameter (map)")
                            .on_hover_text("Sweep two parameters: the Studies tab maps an index")
                            .clicked()
                        {
                            let used = Parameter::parse(&st.axes[0].parameter);
                            let second = p
                                .variant(&st.variant)
                                .map(|v| Parameter::all_for(v, p.vehicle(&v.vehicle)))
                                .unwrap_or_default()
                                .into_iter()
                                .find(|q| Some(*q) != used);
                            if let Some(q) = second
                                && let Some(v) = p.variant(&st.variant)
                            {
                                st.axes.push(StudyAxis {
                                    parameter: q.path(),
                                    values: q.starting_values(p, v),
                                });
                                ch = true;
                            }
                        }
                    } else if ui.button("Remove the second parameter").clicked() {
                        st.axes.truncate(1);
                        ch = true;
                    }
                    if ui.button("Remove study").clicked() {
                        remove = Some(k);
                    }
                });
                let _ = st_before;
            });
    }
    if let Some(k) = remove {
        studies.remove(k);
        ch = true;
    }
    // Everything the rows above showed; the rest (a too-long list of studies…) below.
    let mut shown: Vec<String> = Vec::new();
    for (k, st) in p.studies.iter().enumerate() {
        let s = format!("studies[{k}]");
        shown.extend(["name", "variant", "axes", "comfort_weight"].map(|f| format!("{s}.{f}")));
        for a in 0..st.axes.len() {
            for f in [
                "parameter",
                "values",
                "values.from",
                "values.to",
                "values.points",
            ] {
                shown.push(format!("{s}.axes[{a}].{f}"));
            }
        }
    }
    leftover_issues(ui, issues, "studies", &shown);
    if ch && studies != p.studies {
        let dragging = ui.ctx().dragged_id().is_some();
        out.push(Command::Edit(Edit::SetStudies(studies, dragging)));
    }
}
