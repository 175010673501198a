//! Writing exported PNGs. Pictures drawn off-screen (`offscreen`) are encoded here on a worker
//! thread; without a wgpu device the viewport screenshot is used instead (the window's own
//! pixels, cropped to the plot for a single-plot export).

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, channel};

use egui::{ColorImage, Rect};

struct Pending {
    path: PathBuf,
    crop: Option<Rect>,
    /// Frames to wait so that closed dialogs and menus are gone from the picture.
    wait: u8,
}

pub struct Exporter {
    tx: Sender<Result<PathBuf, String>>,
    rx: Receiver<Result<PathBuf, String>>,
    pending: Option<Pending>,
    /// A screenshot was requested and its callback has not run yet.
    pub in_flight: bool,
}

impl Default for Exporter {
    fn default() -> Self {
        let (tx, rx) = channel();
        Exporter {
            tx,
            rx,
            pending: None,
            in_flight: false,
        }
    }
}

impl Exporter {
    pub fn busy(&self) -> bool {
        self.pending.is_some() || self.in_flight
    }

    /// Export the next clean frame to `path`, cropped to `crop` (points) if given.
    pub fn request(&mut self, path: PathBuf, crop: Option<Rect>) {
        self.pending = Some(Pending {
            path,
            crop,
            wait: 2,
        });
    }

    /// Call once per frame.
    pub fn tick(&mut self, ctx: &egui::Context) {
        let Some(p) = &mut self.pending else {
            return;
        };
        if p.wait > 0 {
            p.wait -= 1;
            ctx.request_repaint();
            return;
        }
        let Some(p) = self.pending.take() else {
            return;
        };
        self.in_flight = true;
        let tx = self.tx.clone();
        let ctx2 = ctx.clone();
        let ppp = ctx.pixels_per_point();
        ctx.request_screenshot(move |image| {
            std::thread::spawn(move || {
                let r = encode(&image, p.crop, ppp, &p.path).map(|_| p.path.clone());
                let _ = tx.send(r);
                ctx2.request_repaint();
            });
        });
        ctx.request_repaint();
    }

    /// Run `work` on a worker thread; its outcome comes from `poll`.
    fn spawn(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce() -> Result<PathBuf, String> + Send + 'static,
    ) {
        self.in_flight = true;
        let tx = self.tx.clone();
        let ctx = ctx.clone();
        std::thread::spawn(move || {
            let _ = tx.send(work());
            ctx.request_repaint();
        });
    }

    /// Tessellate, draw and read back an off-screen export, crop it to `crop` (points) and
    /// write it as PNG, all on a worker thread; the outcome comes from `poll`.
    pub fn save_rendered_async(
        &mut self,
        prepared: super::offscreen::Prepared,
        rs: eframe::egui_wgpu::RenderState,
        crop: Option<egui::Rect>,
        path: PathBuf,
        ctx: &egui::Context,
    ) {
        self.spawn(ctx, move || {
            let ppp = prepared.pixels_per_point();
            let img = prepared.finish(&rs)?;
            let img = match crop {
                Some(rect) => super::offscreen::crop(&img, rect, ppp),
                None => img,
            };
            write_png(&img, &path).map(|_| path)
        });
    }

    /// Build a text file with `build` and write it atomically to `path`, both on a worker
    /// thread; the outcome comes from `poll`.
    pub fn save_text_async(
        &mut self,
        build: impl FnOnce() -> Result<String, String> + Send + 'static,
        path: PathBuf,
        ctx: &egui::Context,
    ) {
        self.save_bytes_async(move || build().map(String::into_bytes), path, ctx);
    }

    /// Make a file's bytes with `build` and write them atomically to `path`, both on a
    /// worker thread; the outcome comes from `poll`.
    pub fn save_bytes_async(
        &mut self,
        build: impl FnOnce() -> Result<Vec<u8>, String> + Send + 'static,
        path: PathBuf,
        ctx: &egui::Context,
    ) {
        self.spawn(ctx, move || {
            let bytes = build().map_err(|e| format!("{}: {e}", path.display()))?;
            write_atomically(&path, &bytes).map(|_| path)
        });
    }

    /// Build a CSV file and its sidecar with `build` and write both atomically, the CSV to
    /// `path` and then the sidecar beside it (`output::sidecar_path`), on a worker thread;
    /// the outcome (the CSV's path) comes from `poll`.
    pub fn save_csv_async(
        &mut self,
        build: impl FnOnce() -> Result<(String, String), String> + Send + 'static,
        path: PathBuf,
        ctx: &egui::Context,
    ) {
        self.spawn(ctx, move || {
            let (csv, sidecar) = build().map_err(|e| format!("{}: {e}", path.display()))?;
            write_atomically(&path, csv.as_bytes())?;
            write_atomically(
                &suspension_engine::output::sidecar_path(&path),
                sidecar.as_bytes(),
            )?;
            Ok(path)
        });
    }

    pub fn poll(&mut self) -> Vec<Result<PathBuf, String>> {
        let out: Vec<_> = self.rx.try_iter().collect();
        if !out.is_empty() {
            self.in_flight = false;
        }
        out
    }
}

/// Crop `image` to `crop` (in points, `ppp` pixels per point) and write it as PNG.
pub fn encode(
    image: &ColorImage,
    crop: Option<Rect>,
    ppp: f32,
    path: &std::path::Path,
) -> Result<(), String> {
    let [w, h] = image.size;
    let (x0, y0, x1, y1) = match crop {
        Some(r) => (
            ((r.min.x * ppp).floor().max(0.0) as usize).min(w),
            ((r.min.y * ppp).floor().max(0.0) as usize).min(h),
            ((r.max.x * ppp).ceil().max(0.0) as usize).min(w),
            ((r.max.y * ppp).ceil().max(0.0) as usize).min(h),
        ),
        None => (0, 0, w, h),
    };
    if x1 <= x0 || y1 <= y0 {
        return Err("nothing to export: the plot is not visible".into());
    }
    let mut buf = image::RgbaImage::new((x1 - x0) as u32, (y1 - y0) as u32);
    for y in y0..y1 {
        for x in x0..x1 {
            let c = image.pixels[y * w + x];
            buf.put_pixel(
                (x - x0) as u32,
                (y - y0) as u32,
                image::Rgba(c.to_srgba_unmultiplied()),
            );
        }
    }
    write_png(&buf, path)
}

/// Encode `img` as PNG into `path` atomically (temporary file beside it, then rename), so
/// a failed export never leaves half a file over an existing one.
pub fn write_png(img: &image::RgbaImage, path: &std::path::Path) -> Result<(), String> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    write_atomically(path, &bytes)
}

/// Write `bytes` to `path` atomically (`fsutil::write_atomic`).
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<(), String> {
    suspension_engine::fsutil::write_bytes_atomic(path, bytes)
        .map_err(|e| format!("{}: {e}", path.display()))
}
