//! Damper loops: the force of the selected variant's damper driven by `x = X·sin(2πft)`,
//! against velocity and against displacement, side by side — for an MR damper at 0, a
//! third, two thirds and all of `v_max`, for an ideal semi-active damper at `c_min` and
//! `c_max`, for a passive one at its `c`. The engine computes the loops (`mr::damper_loops`,
//! on a worker thread for an MR damper); this view keeps them by damper, frequency and
//! amplitude and draws them.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use egui::{Color32, RichText, Ui};
use egui_plot::{AxisHints, HoverPosition, Line, Plot, PlotPoints};

use super::axes::{nice_grid, nice_tick};
use super::{TabOutput, ViewCtx, ViewOptions, plot_height, plot_id};
use suspension_engine::mr::{self, DamperLoops, LOOP_DURATION_S};
use suspension_engine::project::fields::num;
use suspension_engine::project::{Damper, Project};

/// Frequency and amplitude ranges of the view's fields.
pub const F_RANGE_HZ: (f64, f64) = (0.1, 20.0);
pub const AMPLITUDE_RANGE_M: (f64, f64) = (1e-4, 0.1);

/// Loops kept at most (the view asks for one set at a time; a few back for undo).
const KEPT: usize = 32;

/// The loops asked for: the damper, frequency and amplitude.
#[derive(Clone, Debug)]
struct Request {
    key: u64,
    damper_key: u64,
    damper: Damper,
    f_hz: f64,
    amplitude_m: f64,
}

#[derive(Default)]
struct State {
    ready: HashMap<u64, Arc<DamperLoops>>,
    /// The last loops that came in for each damper (shown, marked, while new ones compute).
    last: HashMap<u64, Arc<DamperLoops>>,
    /// The newest request not computed yet (a drag replaces it frame by frame).
    wanted: Option<Request>,
    running: bool,
}

/// The loops computed so far and the one worker that computes the newest request.
#[derive(Clone, Default)]
pub struct LoopStore {
    state: Arc<Mutex<State>>,
}

/// What the store has for a request.
pub struct Lookup {
    pub loops: Option<Arc<DamperLoops>>,
    /// The loops are those of another frequency or amplitude (the new ones are computing).
    pub stale: bool,
}

fn key_of(damper: &Damper) -> u64 {
    let text = serde_json::to_string(damper).unwrap_or_default();
    // FNV-1a: a key, not a security boundary.
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl LoopStore {
    /// The loops of `damper` at `f_hz` and `amplitude_m`. A linear damper's are computed
    /// here (they are closed forms); an MR damper's on a worker thread, which repaints
    /// `ctx` when they are in.
    pub fn get(&self, ctx: &egui::Context, damper: &Damper, f_hz: f64, amplitude_m: f64) -> Lookup {
        let damper_key = key_of(damper);
        let key =
            damper_key ^ f_hz.to_bits().rotate_left(17) ^ amplitude_m.to_bits().rotate_left(41);
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(l) = s.ready.get(&key) {
            return Lookup {
                loops: Some(l.clone()),
                stale: false,
            };
        }
        if damper.mr().is_none() {
            let l = Arc::new(mr::damper_loops(damper, f_hz, amplitude_m));
            insert(&mut s, key, damper_key, l.clone());
            return Lookup {
                loops: Some(l),
                stale: false,
            };
        }
        s.wanted = Some(Request {
            key,
            damper_key,
            damper: damper.clone(),
            f_hz,
            amplitude_m,
        });
        if !s.running {
            s.running = true;
            let state = self.state.clone();
            let ctx = ctx.clone();
            std::thread::Builder::new()
                .name("damper-loops".into())
                .spawn(move || work(&state, &ctx))
                .map_err(|_| s.running = false)
                .ok();
        }
        Lookup {
            loops: s.last.get(&damper_key).cloned(),
            stale: true,
        }
    }
}

fn insert(s: &mut State, key: u64, damper_key: u64, l: Arc<DamperLoops>) {
    if s.ready.len() >= KEPT {
        s.ready.clear();
    }
    if s.last.len() >= KEPT {
        s.last.clear();
    }
    s.ready.insert(key, l.clone());
    s.last.insert(damper_key, l);
}

/// The worker: compute the newest request until there is none.
fn work(state: &Mutex<State>, ctx: &egui::Context) {
    loop {
        let req = {
            let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
            match s.wanted.take() {
                Some(r) => r,
                None => {
                    s.running = false;
                    return;
                }
            }
        };
        let l = Arc::new(mr::damper_loops(&req.damper, req.f_hz, req.amplitude_m));
        let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
        insert(&mut s, req.key, req.damper_key, l);
        drop(s);
        ctx.request_repaint();
    }
}

/// The variant the tab shows when none is selected: the first MR variant, else the first
/// semi-active one, else the first.
pub fn default_variant(p: &Project) -> Option<usize> {
    let first = |f: &dyn Fn(&Damper) -> bool| p.variants.iter().position(|v| f(&v.damper));
    first(&|d| d.mr().is_some())
        .or_else(|| first(&|d| d.bounds().is_some()))
        .or((!p.variants.is_empty()).then_some(0))
}

/// The variant whose loops the tab (and its CSV) shows: the one named in the options (the
/// tab's last), else the default.
pub fn shown_variant(p: &Project, opts: &ViewOptions) -> Option<usize> {
    opts.loops_variant
        .as_ref()
        .and_then(|n| p.variants.iter().position(|v| &v.name == n))
        .or_else(|| default_variant(p))
}

/// The loops tab's data as CSV (`output::loops_csv`), computed here: the export runs off the
/// UI thread.
pub fn loops_csv(p: &Project, opts: &ViewOptions) -> Result<String, String> {
    let v = shown_variant(p, opts)
        .and_then(|i| p.variants.get(i))
        .ok_or("the project has no variant")?;
    let (f, x) = (opts.loops_f_hz, opts.loops_amplitude_m);
    suspension_engine::output::loops_csv(&v.name, &mr::damper_loops(&v.damper, f, x))
}

/// Colours of the curves, from the softest to the stiffest.
const COLOURS: [Color32; 4] = [
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(214, 39, 40),
];

fn colour(k: usize, n: usize) -> Color32 {
    match n {
        1 => Color32::from_rgb(127, 127, 127),
        2 => COLOURS[if k == 0 { 0 } else { 3 }],
        _ => COLOURS[k.min(3)],
    }
}

/// "0.75 V — peak 911 N, ∮F dx 47.8 J".
fn legend_text(label: &str, lp: &mr::Loop) -> String {
    format!(
        "{label} — peak {} N, ∮F dx {} J",
        num(lp.peak_force),
        num(lp.energy_j)
    )
}

pub fn loops_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut ViewOptions) -> TabOutput {
    let p = cx.project;
    let mut to = TabOutput::default();
    // The variant selected in the project panel, else the tab's last one.
    if let Some(v) = cx.selected_variant.and_then(|i| p.variants.get(i)) {
        opts.loops_variant = Some(v.name.clone());
    }
    let Some(i) = shown_variant(p, opts) else {
        ui.label(RichText::new("No variant: add one in the project panel.").weak());
        return to;
    };
    let v = &p.variants[i];
    ui.horizontal_wrapped(|ui| {
        ui.label(
            RichText::new(&v.name)
                .strong()
                .color(super::color32(v.color)),
        )
        .on_hover_text("Select a variant in the project panel to see its damper");
        ui.separator();
        ui.label("Frequency f");
        ui.add(
            egui::DragValue::new(&mut opts.loops_f_hz)
                .range(F_RANGE_HZ.0..=F_RANGE_HZ.1)
                .speed(0.02)
                .max_decimals(2)
                .suffix(" Hz"),
        )
        .on_hover_text("Frequency of the imposed displacement x = X·sin(2πft)");
        ui.label("Amplitude X");
        let mut cm = opts.loops_amplitude_m * 100.0;
        if ui
            .add(
                egui::DragValue::new(&mut cm)
                    .range(AMPLITUDE_RANGE_M.0 * 100.0..=AMPLITUDE_RANGE_M.1 * 100.0)
                    .speed(0.01)
                    .max_decimals(2)
                    .suffix(" cm"),
            )
            .on_hover_text("Amplitude of the imposed displacement")
            .changed()
        {
            opts.loops_amplitude_m = cm / 100.0;
        }
        if ui
            .button("2.5 Hz, 1.5 cm")
            .on_hover_text("The loop test of the MR papers (Help › Methods §12)")
            .clicked()
        {
            opts.loops_f_hz = 2.5;
            opts.loops_amplitude_m = 0.015;
        }
    });
    let (f, x) = (opts.loops_f_hz, opts.loops_amplitude_m);
    let found = cx.loops.get(ui.ctx(), &v.damper, f, x);
    let Some(loops) = found.loops else {
        ui.label(RichText::new("Computing the loops…").weak());
        return to;
    };
    if found.stale {
        to.stale.push(v.name.clone());
        super::stale_banner(ui, &to.stale);
    }
    let how = match v.damper.mr() {
        Some(_) => format!(
            "{}: x = X·sin(2πft) from rest, the filtered voltage starting at the command \
             (u(0) = v); the last of {} cycles ({} s). The force leaves out the accumulator \
             preload (F + k1·x0 of the paper).",
            loops.kind,
            mr::loop_cycles(loops.f_hz),
            num(LOOP_DURATION_S.max(mr::loop_cycles(loops.f_hz) as f64 / loops.f_hz)),
        ),
        None => format!(
            "{}: F = c·ẋ, a line against velocity and an ellipse against displacement.",
            loops.kind
        ),
    };
    ui.add(egui::Label::new(RichText::new(how).weak()).wrap());
    if loops.curves.iter().any(|c| !c.lp.peak_force.is_finite()) {
        ui.label(
            RichText::new(
                "The loops could not be integrated: the damper's parameters give a non-finite \
                 force (the validation says which).",
            )
            .color(crate::widgets::error_color(ui)),
        );
        return to;
    }
    let n = loops.curves.len();
    let h = plot_height(cx.size.y - 110.0 - 20.0 * n as f32, 1, 30.0);
    let w = ((cx.size.x - 24.0) / 2.0).max(200.0);
    let r = ui.horizontal_top(|ui| {
        for (name, x_label, scale, against) in [
            ("loops-velocity", "velocity ẋ [m/s]", 1.0, 0),
            ("loops-displacement", "displacement x [mm]", 1e3, 1),
        ] {
            let unit = if against == 0 { "m/s" } else { "mm" };
            let section = ui.scope(|ui| {
                Plot::new(name)
                    .id(plot_id(name))
                    .width(w)
                    .height(h)
                    // Narrow plots: labels closer than egui_plot's 60 points by default.
                    .custom_x_axes(vec![
                        AxisHints::new_x()
                            .label(x_label)
                            .formatter(nice_tick)
                            .label_spacing(30.0..=45.0),
                    ])
                    .y_axis_label("force F [N]")
                    .x_grid_spacer(nice_grid)
                    .y_grid_spacer(nice_grid)
                    .y_axis_formatter(nice_tick)
                    .allow_double_click_reset(true)
                    .label_formatter(move |pos: &HoverPosition| {
                        let (name, q) = super::hovered(pos);
                        Some(format!("{name}{:.4} {unit}\n{:.1} N", q.x, q.y))
                    })
                    .show(ui, |pui| {
                        for (k, c) in loops.curves.iter().enumerate() {
                            let xs = if against == 0 { &c.lp.x_dot } else { &c.lp.x };
                            let mut pts: Vec<[f64; 2]> = xs
                                .iter()
                                .zip(&c.lp.force)
                                .map(|(a, f)| [a * scale, *f])
                                .collect();
                            // Close the loop.
                            if let Some(first) = pts.first().copied() {
                                pts.push(first);
                            }
                            pui.line(
                                Line::new(c.label.clone(), PlotPoints::from(pts))
                                    .color(colour(k, n))
                                    .width(1.6),
                            );
                        }
                    });
            });
            to.grow(section.response.rect);
        }
    });
    to.grow(r.response.rect);
    let legend = ui.vertical(|ui| {
        for (k, c) in loops.curves.iter().enumerate() {
            ui.horizontal(|ui| {
                let (rect, _) =
                    ui.allocate_exact_size(egui::vec2(16.0, 10.0), egui::Sense::hover());
                ui.painter().line_segment(
                    [rect.left_center(), rect.right_center()],
                    egui::Stroke::new(2.5, colour(k, n)),
                );
                ui.label(legend_text(&c.label, &c.lp));
            });
            to.items.push(legend_text(&c.label, &c.lp));
        }
    });
    to.grow(legend.response.rect);
    to
}
