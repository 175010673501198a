//! Everything the user can do, as values. Panels push commands while drawing; the app
//! applies them in one place per frame, which is also where undo/redo and the dirty flag
//! live.

use std::path::PathBuf;
use suspension_print::figure::views::{VIEWS, View};

use egui::{Key, KeyboardShortcut, Modifiers};

use suspension_engine::project::fields::{FieldPath, Owner};
use suspension_engine::project::{ControlLaw, Damper, Preset, Project, Settings, Variant, Vehicle};

/// What the editor shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    Project,
    Settings,
    Vehicle(usize),
    Variant(usize),
    Studies,
}

/// A change of the project document (undoable).
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    AddVariant,
    DuplicateVariant(usize),
    DeleteVariant(usize),
    MoveVariant(usize, isize),
    RenameVariant(usize, String),
    SetVariantVehicle(usize, String),
    SetVariantColor(usize, [u8; 3]),
    SetVariantVisible(usize, bool),
    SetDamper(usize, Damper),
    /// A half-car variant's rear damper; `None`: the same as the front.
    SetRearDamper(usize, Option<Damper>),
    SetReference(String),
    AddVehicle(Preset),
    DuplicateVehicle(usize),
    DeleteVehicle(usize),
    MoveVehicle(usize, isize),
    RenameVehicle(usize, String),
    /// All parameters but the name.
    SetVehicle(usize, Box<Vehicle>),
    SetSettings(Box<Settings>),
    /// The whole list of parameter studies; `true` for a drag's continuous change (merged
    /// into one undo step with the drag's other frames).
    SetStudies(Vec<suspension_engine::project::Study>, bool),
    SetProjectInfo {
        name: String,
        description: String,
    },
    /// One numeric field set to `value` (SI); `typed` for a value typed and committed (a
    /// value the validation refuses at the field is not applied), false for a drag.
    SetField {
        path: FieldPath,
        value: f64,
        typed: bool,
    },
}

/// Colours given to new variants, in order (matplotlib's tab10, readable on both themes).
pub const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

fn unique_name(base: &str, taken: impl Fn(&str) -> bool) -> String {
    if !taken(base) {
        return base.to_string();
    }
    (2..)
        .map(|i| format!("{base}-{i}"))
        .find(|n| !taken(n))
        .unwrap_or_else(|| base.to_string())
}

/// A colour no variant of `p` has: the palette first, then hues spread by the golden angle
/// (so that every new variant differs from all others, beyond the first ten).
pub fn next_color(p: &Project) -> [u8; 3] {
    let taken = |c: &[u8; 3]| p.variants.iter().any(|v| v.color == *c);
    if let Some(c) = PALETTE.iter().find(|c| !taken(c)) {
        return *c;
    }
    (0..4096u32)
        .map(|k| {
            let hue = (k as f32 * 137.508).rem_euclid(360.0);
            let light = [0.55, 0.42, 0.68][(k / 7 % 3) as usize];
            hsl(hue, 0.65, light)
        })
        .find(|c| !taken(c))
        .unwrap_or([128, 128, 128])
}

fn hsl(h: f32, s: f32, l: f32) -> [u8; 3] {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let x = c * (1.0 - ((h / 60.0).rem_euclid(2.0) - 1.0).abs());
    let m = l - c / 2.0;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |v: f32| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    [q(r), q(g), q(b)]
}

impl Edit {
    /// The variant an edit changes the inputs of, if one.
    pub fn variant(&self) -> Option<usize> {
        match self {
            Edit::SetVariantVehicle(i, _) | Edit::SetDamper(i, _) | Edit::SetRearDamper(i, _) => {
                Some(*i)
            }
            Edit::SetField { path, .. } => match path.owner {
                Owner::Variant(i) | Owner::RearDamper(i) => Some(i),
                _ => None,
            },
            _ => None,
        }
    }

    pub fn label(&self) -> String {
        match self {
            Edit::AddVariant => "add variant".into(),
            Edit::DuplicateVariant(_) => "duplicate variant".into(),
            Edit::DeleteVariant(_) => "delete variant".into(),
            Edit::MoveVariant(..) => "move variant".into(),
            Edit::RenameVariant(..) => "rename variant".into(),
            Edit::SetVariantVehicle(..) => "change variant vehicle".into(),
            Edit::SetVariantColor(..) => "change colour".into(),
            Edit::SetVariantVisible(..) => "show/hide variant".into(),
            Edit::SetDamper(..) => "edit damper".into(),
            Edit::SetRearDamper(..) => "edit rear damper".into(),
            Edit::SetReference(_) => "change reference".into(),
            Edit::AddVehicle(_) => "add vehicle".into(),
            Edit::DuplicateVehicle(_) => "duplicate vehicle".into(),
            Edit::DeleteVehicle(_) => "delete vehicle".into(),
            Edit::MoveVehicle(..) => "move vehicle".into(),
            Edit::RenameVehicle(..) => "rename vehicle".into(),
            Edit::SetVehicle(..) => "edit vehicle".into(),
            Edit::SetSettings(_) => "edit analysis settings".into(),
            Edit::SetStudies(..) => "edit parameter studies".into(),
            Edit::SetProjectInfo { .. } => "edit project description".into(),
            Edit::SetField { path, .. } => format!("edit {path}"),
        }
    }

    /// Consecutive edits with the same key (one drag of one field group) form one undo step.
    pub fn merge_key(&self) -> Option<String> {
        match self {
            Edit::RenameVariant(i, _) => Some(format!("rename-variant-{i}")),
            Edit::SetVariantColor(i, _) => Some(format!("color-{i}")),
            Edit::SetDamper(i, _) => Some(format!("damper-{i}")),
            Edit::SetRearDamper(i, _) => Some(format!("rear-damper-{i}")),
            Edit::RenameVehicle(i, _) => Some(format!("rename-vehicle-{i}")),
            Edit::SetVehicle(i, _) => Some(format!("vehicle-{i}")),
            Edit::SetSettings(_) => Some("settings".into()),
            Edit::SetStudies(_, true) => Some("studies-drag".into()),
            Edit::SetProjectInfo { .. } => Some("info".into()),
            Edit::SetField { path, .. } => Some(format!("field-{path}")),
            _ => None,
        }
    }

    /// Apply to `p`. Returns what to select afterwards, or why the edit is refused.
    pub fn apply(self, p: &mut Project) -> Result<Option<Selection>, String> {
        let nv = p.variants.len();
        let nh = p.vehicles.len();
        let bad = |what: &str| Err(format!("no {what} at that position"));
        match self {
            Edit::AddVariant => {
                let vehicle = match p.vehicles.first() {
                    Some(v) => v.name.clone(),
                    None => return Err("add a vehicle first".into()),
                };
                let name = unique_name("skyhook", |n| p.variant(n).is_some());
                let color = next_color(p);
                p.variants.push(Variant {
                    name,
                    vehicle,
                    color,
                    visible: true,
                    damper: Damper::SemiActive {
                        c_min: 900.0,
                        c_max: 4300.0,
                        actuator_hz: None,
                        controller_rate_hz: None,
                        law: ControlLaw::Skyhook,
                        mr: None,
                    },
                    rear_damper: None,
                });
                Ok(Some(Selection::Variant(p.variants.len() - 1)))
            }
            Edit::DuplicateVariant(i) => {
                let Some(v) = p.variants.get(i) else {
                    return bad("variant");
                };
                let mut copy = v.clone();
                copy.name = unique_name(&format!("{}-copy", v.name), |n| p.variant(n).is_some());
                copy.color = next_color(p);
                p.variants.insert(i + 1, copy);
                Ok(Some(Selection::Variant(i + 1)))
            }
            Edit::DeleteVariant(i) => {
                if i >= nv {
                    return bad("variant");
                }
                let removed = p.variants.remove(i);
                // The reference moves to a remaining variant (a passive one when there is
                // one) in the same undo step, so the project stays runnable.
                if removed.name == p.settings.reference
                    && let Some(v) = p
                        .variants
                        .iter()
                        .find(|v| {
                            matches!(v.damper, suspension_engine::project::Damper::Passive { .. })
                        })
                        .or_else(|| p.variants.first())
                {
                    p.settings.reference = v.name.clone();
                }
                // An optimal bound on the removed variant's range takes the first
                // semi-active variant's.
                if let Some(b) = p.settings.optimal_bound.as_mut()
                    && b.variant == removed.name
                {
                    b.variant.clear();
                }
                // Its studies go with it (undo brings both back).
                p.studies.retain(|s| s.variant != removed.name);
                let sel = if p.variants.is_empty() {
                    Selection::Project
                } else {
                    Selection::Variant(i.min(p.variants.len() - 1))
                };
                Ok(Some(sel))
            }
            Edit::MoveVariant(i, d) => {
                let j = i as isize + d;
                if i >= nv || j < 0 || j as usize >= nv {
                    return Ok(None);
                }
                p.variants.swap(i, j as usize);
                Ok(Some(Selection::Variant(j as usize)))
            }
            Edit::RenameVariant(i, name) => {
                let Some(old) = p.variants.get(i).map(|v| v.name.clone()) else {
                    return bad("variant");
                };
                if name != old && p.variant(&name).is_some() {
                    return Err(format!("another variant is already called \"{name}\""));
                }
                if p.settings.reference == old {
                    p.settings.reference = name.clone();
                }
                if let Some(b) = p.settings.optimal_bound.as_mut()
                    && b.variant == old
                {
                    b.variant = name.clone();
                }
                for s in p.studies.iter_mut().filter(|s| s.variant == old) {
                    s.variant = name.clone();
                }
                p.variants[i].name = name;
                Ok(None)
            }
            Edit::SetVariantVehicle(i, name) => {
                let Some(v) = p.variants.get_mut(i) else {
                    return bad("variant");
                };
                v.vehicle = name;
                Ok(None)
            }
            Edit::SetVariantColor(i, c) => {
                let Some(v) = p.variants.get_mut(i) else {
                    return bad("variant");
                };
                v.color = c;
                Ok(None)
            }
            Edit::SetVariantVisible(i, b) => {
                let Some(v) = p.variants.get_mut(i) else {
                    return bad("variant");
                };
                v.visible = b;
                Ok(None)
            }
            Edit::SetDamper(i, d) => {
                let Some(v) = p.variants.get_mut(i) else {
                    return bad("variant");
                };
                v.damper = d;
                Ok(None)
            }
            Edit::SetRearDamper(i, d) => {
                let Some(v) = p.variants.get_mut(i) else {
                    return bad("variant");
                };
                v.rear_damper = d;
                Ok(None)
            }
            Edit::SetReference(name) => {
                p.settings.reference = name;
                Ok(None)
            }
            Edit::AddVehicle(preset) => {
                let mut v = preset.vehicle();
                v.name = unique_name(&v.name, |n| p.vehicle(n).is_some());
                p.vehicles.push(v);
                Ok(Some(Selection::Vehicle(p.vehicles.len() - 1)))
            }
            Edit::DuplicateVehicle(i) => {
                let Some(v) = p.vehicles.get(i) else {
                    return bad("vehicle");
                };
                let mut copy = v.clone();
                copy.name = unique_name(&format!("{}-copy", v.name), |n| p.vehicle(n).is_some());
                p.vehicles.insert(i + 1, copy);
                Ok(Some(Selection::Vehicle(i + 1)))
            }
            Edit::DeleteVehicle(i) => {
                let Some(v) = p.vehicles.get(i) else {
                    return bad("vehicle");
                };
                let users: Vec<&str> = p
                    .variants
                    .iter()
                    .filter(|x| x.vehicle == v.name)
                    .map(|x| x.name.as_str())
                    .collect();
                if !users.is_empty() {
                    return Err(format!(
                        "vehicle \"{}\" is used by {}; change or delete those variants first",
                        v.name,
                        users.join(", ")
                    ));
                }
                p.vehicles.remove(i);
                let sel = if p.vehicles.is_empty() {
                    Selection::Project
                } else {
                    Selection::Vehicle(i.min(p.vehicles.len() - 1))
                };
                Ok(Some(sel))
            }
            Edit::MoveVehicle(i, d) => {
                let j = i as isize + d;
                if i >= nh || j < 0 || j as usize >= nh {
                    return Ok(None);
                }
                p.vehicles.swap(i, j as usize);
                Ok(Some(Selection::Vehicle(j as usize)))
            }
            Edit::RenameVehicle(i, name) => {
                let Some(old) = p.vehicles.get(i).map(|v| v.name.clone()) else {
                    return bad("vehicle");
                };
                if name != old && p.vehicle(&name).is_some() {
                    return Err(format!("another vehicle is already called \"{name}\""));
                }
                for v in &mut p.variants {
                    if v.vehicle == old {
                        v.vehicle = name.clone();
                    }
                }
                p.vehicles[i].name = name;
                Ok(None)
            }
            Edit::SetVehicle(i, v) => {
                let Some(slot) = p.vehicles.get_mut(i) else {
                    return bad("vehicle");
                };
                let name = std::mem::take(&mut slot.name);
                *slot = *v;
                slot.name = name;
                Ok(None)
            }
            Edit::SetSettings(s) => {
                let mut s = *s;
                follow_bound_test(&p.settings, &mut s);
                p.settings = s;
                Ok(None)
            }
            Edit::SetStudies(studies, _) => {
                p.studies = studies;
                Ok(None)
            }
            Edit::SetProjectInfo { name, description } => {
                p.name = name;
                p.description = description;
                Ok(None)
            }
            Edit::SetField { path, value, .. } => {
                if path.set(p, value) {
                    Ok(None)
                } else {
                    Err(format!("{path}: no such field in the project"))
                }
            }
        }
    }
}

/// An optimal bound on an ISO test follows the test when it is renamed, and goes back to the
/// random road when it is removed (`before`: the settings being replaced).
fn follow_bound_test(
    before: &suspension_engine::project::Settings,
    s: &mut suspension_engine::project::Settings,
) {
    let Some(b) = s.optimal_bound.as_mut() else {
        return;
    };
    let suspension_engine::project::BoundTest::Iso(name) = &b.test else {
        return;
    };
    if s.iso_tests.iter().any(|t| &t.name == name) {
        return;
    }
    let old = before.iso_tests.iter().position(|t| &t.name == name);
    b.test = match old {
        Some(j) if s.iso_tests.len() == before.iso_tests.len() => {
            suspension_engine::project::BoundTest::Iso(s.iso_tests[j].name.clone())
        }
        _ => suspension_engine::project::BoundTest::RandomRoad,
    };
}

/// Every user action.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Edit(Edit),
    Undo,
    Redo,
    Select(Selection),
    SetTab(View),
    New,
    Open,
    OpenPath(PathBuf),
    Save,
    SaveAs,
    SaveTo(PathBuf),
    RunAll,
    RunSelected,
    Cancel,
    ExportWindowPng,
    ExportPlotPng,
    ExportCsv,
    ExportFigure,
    CopyFigure,
    ExportReport,
    /// Ask for a measured road profile file for ISO test `i`.
    ImportProfile(usize),
    ToggleTheme,
    /// Open the Help on the documents.
    ShowHelp,
    Quit,
}

/// One entry of the command table: menus and key handling both read it.
pub struct Action {
    pub command: Command,
    pub label: &'static str,
    pub shortcut: Option<KeyboardShortcut>,
}

const fn sc(m: Modifiers, k: Key) -> Option<KeyboardShortcut> {
    Some(KeyboardShortcut::new(m, k))
}

const CMD_SHIFT: Modifiers = Modifiers {
    alt: false,
    ctrl: false,
    shift: true,
    mac_cmd: false,
    command: true,
};

/// The command table.
pub fn actions() -> Vec<Action> {
    use Command as C;
    let a = |command, label, shortcut| Action {
        command,
        label,
        shortcut,
    };
    let mut table = vec![
        a(C::New, "New project", sc(Modifiers::COMMAND, Key::N)),
        a(C::Open, "Open...", sc(Modifiers::COMMAND, Key::O)),
        a(C::SaveAs, "Save As...", sc(CMD_SHIFT, Key::S)),
        a(C::Save, "Save", sc(Modifiers::COMMAND, Key::S)),
        a(C::Quit, "Quit", sc(Modifiers::COMMAND, Key::Q)),
        a(C::Redo, "Redo", sc(CMD_SHIFT, Key::Z)),
        a(C::Undo, "Undo", sc(Modifiers::COMMAND, Key::Z)),
        a(C::RunAll, "Run all", sc(Modifiers::NONE, Key::F5)),
        a(
            C::RunSelected,
            "Run selected",
            sc(Modifiers::SHIFT, Key::F5),
        ),
        a(C::Cancel, "Cancel run", sc(Modifiers::NONE, Key::Escape)),
        a(
            C::ExportWindowPng,
            "Export window as PNG...",
            sc(CMD_SHIFT, Key::E),
        ),
        a(
            C::ExportPlotPng,
            "Export plot as PNG...",
            sc(Modifiers::COMMAND, Key::E),
        ),
        a(C::ExportCsv, "Export plot data as CSV...", None),
        a(
            C::ExportFigure,
            "Export figure (SVG, PDF, PNG)...",
            sc(Modifiers::COMMAND, Key::P),
        ),
        a(C::CopyFigure, "Copy figure as PNG", sc(CMD_SHIFT, Key::C)),
        a(
            C::ExportReport,
            "Export report (HTML)...",
            sc(CMD_SHIFT, Key::R),
        ),
        a(C::ToggleTheme, "Toggle dark/light theme", None),
        a(C::ShowHelp, "Help: documents", sc(Modifiers::NONE, Key::F1)),
    ];
    // Ctrl+1 … Ctrl+9 show the views that have a digit in the registry.
    const DIGITS: [Key; 9] = [
        Key::Num1,
        Key::Num2,
        Key::Num3,
        Key::Num4,
        Key::Num5,
        Key::Num6,
        Key::Num7,
        Key::Num8,
        Key::Num9,
    ];
    for spec in &VIEWS {
        let key = spec
            .digit
            .and_then(|d| DIGITS.get(usize::from(d).checked_sub(1)?));
        table.push(a(
            C::SetTab(spec.view),
            spec.label,
            key.and_then(|k| sc(Modifiers::COMMAND, *k)),
        ));
    }
    table
}

/// The action entry of a command, for menus.
pub fn action_of(table: &[Action], c: &Command) -> Option<usize> {
    table.iter().position(|a| &a.command == c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_added_or_duplicated_variant_gets_a_colour_no_other_has() {
        let mut p = suspension_engine::project::examples::default_project();
        for k in 0..30 {
            let e = if k % 2 == 0 {
                Edit::AddVariant
            } else {
                Edit::DuplicateVariant(0)
            };
            e.apply(&mut p).expect("edit applies");
        }
        let mut colours: Vec<[u8; 3]> = p.variants.iter().map(|v| v.color).collect();
        let n = colours.len();
        colours.sort();
        colours.dedup();
        assert_eq!(colours.len(), n, "two variants share a colour");
    }
}
