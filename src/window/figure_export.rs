//! "Export figure…": the current tab as a print figure drawn by the engine's figure module
//! from the results (not from the screen), in SVG, PDF or PNG at a chosen resolution, with
//! the tab's zoom, hidden variants and toggles carried over; "Copy figure" puts the same
//! figure on the clipboard as PNG. Building, drawing and converting run on worker threads.

use std::sync::mpsc::{Receiver, channel};

use egui::{RichText, Ui};

use super::views;
use suspension_engine::pipeline::RunResults;
use suspension_engine::project::Project;
use suspension_print::figure::views::View;
use suspension_print::figure::{self, FigureKind, FigureView, PrintStyle, Scale, Zoom};

use suspension_print::figure::Format as FigureFormat;

/// How the dialog names a format.
fn format_label(f: FigureFormat) -> &'static str {
    match f {
        FigureFormat::Svg => "SVG (vector)",
        FigureFormat::Pdf => "PDF (vector)",
        FigureFormat::Png => "PNG (raster)",
    }
}

/// The figure export's choices (kept with the preferences).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FigureSettings {
    pub format: FigureFormat,
    pub style: PrintStyle,
    /// PNG resolution, dots per inch.
    pub dpi: f64,
    /// Carry the plots' current zoom over (else each panel fits its data).
    pub zoom: bool,
}

impl Default for FigureSettings {
    fn default() -> Self {
        FigureSettings {
            format: FigureFormat::Pdf,
            style: PrintStyle::PAGE,
            dpi: 300.0,
            zoom: true,
        }
    }
}

/// The figure of `tab` as the window shows it, if the tab has one.
pub fn kind_of(tab: View, p: &Project, r: &RunResults, opts: &FigureView) -> Option<FigureKind> {
    tab.figure(p, r, opts)
}

/// What the window shows, as the figure module's view: toggles, hidden variants, the damper
/// loops' variant and, with `zoom`, each plot's visible range (read from its plot memory,
/// in data units).
pub fn view_of(
    ctx: &egui::Context,
    kind: FigureKind,
    p: &Project,
    r: &RunResults,
    opts: &FigureView,
    zoom: bool,
) -> FigureView {
    let zoom = if zoom {
        // The painter's plot of each panel, on the panel's axis scales.
        let fig = suspension_print::figure::build(kind, p, r, opts);
        fig.panels
            .iter()
            .enumerate()
            .map(|(i, panel)| {
                let m = egui_plot::PlotMemory::load(ctx, views::paint::panel_plot_id(kind, i))?;
                let b = m.bounds();
                let un = |v: f64, s: Scale| if s == Scale::Log10 { 10f64.powf(v) } else { v };
                let (xs, ys) = (panel.x.scale, panel.y.scale);
                let z = Zoom {
                    x: [un(b.min()[0], xs), un(b.max()[0], xs)],
                    y: [un(b.min()[1], ys), un(b.max()[1], ys)],
                };
                let ok =
                    z.x[0].is_finite() && z.x[1] > z.x[0] && z.y[0].is_finite() && z.y[1] > z.y[0];
                ok.then_some(z)
            })
            .collect()
    } else {
        Vec::new()
    };
    FigureView {
        zoom,
        ..opts.clone()
    }
}

/// Everything a worker needs to make one figure.
pub struct FigureJob {
    pub kind: FigureKind,
    pub project: Project,
    pub results: std::sync::Arc<RunResults>,
    pub view: FigureView,
    pub settings: FigureSettings,
}

impl FigureJob {
    /// The figure's SVG text.
    pub fn svg(&self) -> Result<String, String> {
        let f = figure::build(self.kind, &self.project, &self.results, &self.view);
        figure::render_svg(&f, &self.settings.style).map_err(|e| e.to_string())
    }

    /// The figure in its format's bytes.
    pub fn bytes(&self) -> Result<Vec<u8>, String> {
        figure::encode(self.svg()?, self.settings.format, self.settings.dpi)
            .map_err(|e| e.to_string())
    }

    /// The figure as an image for the clipboard, at the settings' resolution.
    pub fn image(&self) -> Result<egui::ColorImage, String> {
        let svg = self.svg()?;
        let (w, h, rgba) =
            figure::svg_to_pixels(&svg, self.settings.dpi).map_err(|e| e.to_string())?;
        Ok(egui::ColorImage::from_rgba_unmultiplied(
            [w as usize, h as usize],
            &rgba,
        ))
    }
}

/// The figure dialog and the clipboard copies in flight.
#[derive(Default)]
pub struct FigureDialog {
    pub open: bool,
    clip: Option<Receiver<Result<egui::ColorImage, String>>>,
}

/// What the dialog asks the app to do.
pub enum DialogAction {
    Save,
    Copy,
}

impl FigureDialog {
    pub fn copying(&self) -> bool {
        self.clip.is_some()
    }

    /// Copy the figure of `job` to the clipboard: drawn on a worker thread, handed to the
    /// window's clipboard when ready ([`FigureDialog::poll`]).
    pub fn copy(&mut self, job: FigureJob, ctx: &egui::Context) {
        let (tx, rx) = channel();
        let ctx = ctx.clone();
        std::thread::spawn(move || {
            let _ = tx.send(job.image());
            ctx.request_repaint();
        });
        self.clip = Some(rx);
    }

    /// A finished clipboard copy: `Ok` with the image's size once it is on the clipboard.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<Result<[usize; 2], String>> {
        let r = self.clip.as_ref()?.try_recv().ok()?;
        self.clip = None;
        Some(r.map(|img| {
            let size = img.size;
            ctx.copy_image(img);
            size
        }))
    }

    /// The dialog, when open: format, size, font, resolution, zoom; Save or Copy.
    pub fn show(
        &mut self,
        ctx: &egui::Context,
        settings: &mut FigureSettings,
        what: &str,
    ) -> Option<DialogAction> {
        if !self.open {
            return None;
        }
        let mut action = None;
        let mut open = true;
        egui::Window::new("Export figure")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
            .show(ctx, |ui| {
                action = self.contents(ui, settings, what);
            });
        if !open || action.is_some() {
            self.open = false;
        }
        action
    }

    fn contents(
        &mut self,
        ui: &mut Ui,
        s: &mut FigureSettings,
        what: &str,
    ) -> Option<DialogAction> {
        ui.label(RichText::new(what).strong());
        ui.label(
            RichText::new(
                "Drawn from the results in a print style (white, black text, markers and \
                 line styles that survive grey-scale printing), not from the screen.",
            )
            .weak(),
        );
        ui.add_space(4.0);
        egui::Grid::new("figure-export-grid")
            .num_columns(2)
            .spacing([12.0, 6.0])
            .show(ui, |ui| {
                ui.label("Format");
                ui.horizontal(|ui| {
                    for f in FigureFormat::ALL {
                        ui.radio_value(&mut s.format, f, format_label(f));
                    }
                });
                ui.end_row();
                ui.label("Size");
                ui.horizontal(|ui| {
                    if ui
                        .selectable_label(s.style == PrintStyle::COLUMN, "one column")
                        .on_hover_text("85 mm wide, 8 pt text")
                        .clicked()
                    {
                        s.style = PrintStyle::COLUMN;
                    }
                    if ui
                        .selectable_label(s.style == PrintStyle::PAGE, "page width")
                        .on_hover_text("170 mm wide, 9 pt text")
                        .clicked()
                    {
                        s.style = PrintStyle::PAGE;
                    }
                });
                ui.end_row();
                ui.label("Width");
                number(ui, &mut s.style.width_mm, figure::WIDTH_MM, " mm", 1.0);
                ui.end_row();
                ui.label("Height");
                ui.horizontal(|ui| {
                    let mut auto = s.style.height_mm.is_none();
                    if ui
                        .checkbox(&mut auto, "from the panels")
                        .on_hover_text("As tall as the figure's panels need")
                        .changed()
                    {
                        s.style.height_mm = if auto {
                            None
                        } else {
                            Some(
                                (0.7 * s.style.width_mm)
                                    .clamp(figure::HEIGHT_MM.0, figure::HEIGHT_MM.1),
                            )
                        };
                    }
                    if let Some(h) = &mut s.style.height_mm {
                        number(ui, h, figure::HEIGHT_MM, " mm", 1.0);
                    }
                });
                ui.end_row();
                ui.label("Text");
                number(ui, &mut s.style.font_pt, figure::FONT_PT, " pt", 0.1);
                ui.end_row();
                ui.add_enabled(
                    s.format == FigureFormat::Png,
                    egui::Label::new("Resolution"),
                );
                ui.add_enabled_ui(s.format == FigureFormat::Png, |ui| {
                    number(ui, &mut s.dpi, figure::DPI, " dpi", 5.0);
                });
                ui.end_row();
                ui.label("View");
                ui.checkbox(&mut s.zoom, "current zoom of the plots")
                    .on_hover_text(
                        "Each panel shows the range its plot shows now; off: each fits its data. \
                         Hidden variants and the tab's toggles are always carried over.",
                    );
                ui.end_row();
            });
        let valid = s.style.validate().err();
        if let Some(e) = &valid {
            ui.colored_label(super::widgets::error_color(ui), e.to_string());
        }
        ui.add_space(6.0);
        let mut action = None;
        ui.horizontal(|ui| {
            if ui
                .add_enabled(valid.is_none(), egui::Button::new("Save…"))
                .clicked()
            {
                action = Some(DialogAction::Save);
            }
            if ui
                .add_enabled(
                    valid.is_none() && !self.copying(),
                    egui::Button::new("Copy as PNG"),
                )
                .on_hover_text(
                    "Put the figure on the clipboard as an image at the resolution above",
                )
                .clicked()
            {
                action = Some(DialogAction::Copy);
            }
        });
        action
    }
}

/// A number field that commits what was typed on Enter or when it loses focus (never per
/// keystroke), within `range` when dragged.
fn number(ui: &mut Ui, v: &mut f64, range: (f64, f64), suffix: &str, speed: f64) {
    ui.add(
        egui::DragValue::new(v)
            .range(range.0..=range.1)
            .update_while_editing(false)
            .speed(speed)
            .max_decimals(1)
            .suffix(suffix),
    );
}
