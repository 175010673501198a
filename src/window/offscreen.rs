//! Off-screen rendering for PNG export at a higher pixel density than the screen.
//!
//! A viewport screenshot can only have the window's own pixels. For report-quality pictures
//! the same UI code is run once more in a separate egui context at `pixels_per_point`
//! times the density, tessellated and drawn with egui_wgpu into a texture on the window's
//! own wgpu device, and read back. Plot views (zoom, hidden legend entries) are carried over
//! by copying the plots' memories.
//!
//! Only building the UI passes needs the application, so only that runs on the UI thread
//! ([`prepare`], a few milliseconds); tessellation at the export density, the GPU pass,
//! the read-back and the PNG encoding run on a worker ([`Prepared::finish`]), so the window
//! keeps drawing while a picture is made.

use std::sync::mpsc::channel;
use std::time::Duration;

use eframe::egui_wgpu::{self, RenderState, ScreenDescriptor};
use egui::{Pos2, Rect, Ui, Vec2, ViewportId};

/// Passes run before the one that is drawn: fonts load and plots size their axes and
/// legends in the first passes.
const WARM_UP_PASSES: usize = 3;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The UI passes of an export, ready to be tessellated and drawn off the UI thread.
pub struct Prepared {
    ctx: egui::Context,
    textures: Vec<egui::TexturesDelta>,
    shapes: Vec<egui::epaint::ClippedShape>,
    size: Vec2,
    bg: egui::Color32,
}

/// Run `draw` in an off-screen context of `size` points at `ppp` pixels per point (limited
/// to what the device can hold). `like` gives the style, fonts and memory (panels,
/// scroll, plot views) to reproduce.
pub fn prepare(
    rs: &RenderState,
    like: &egui::Context,
    size: Vec2,
    ppp: f32,
    draw: &mut dyn FnMut(&mut Ui),
) -> Result<Prepared, String> {
    if !(size.x >= 1.0 && size.y >= 1.0 && ppp > 0.0) {
        return Err("nothing to render".into());
    }
    // Stay inside what the device can hold: the texture's side and the read-back buffer
    // (rows padded to 256 bytes). A very large window exports at a lower density instead
    // of failing on the GPU.
    let limits = rs.device.limits();
    let max_side = limits.max_texture_dimension_2d as f32;
    let max_bytes = limits.max_buffer_size as f32;
    let ppp = ppp
        .min(max_side / size.x)
        .min(max_side / size.y)
        .min(0.98 * (max_bytes / (4.0 * (size.x + 64.0) * size.y)).sqrt());
    let ctx = egui::Context::default();
    // The window's whole memory: panel widths, scroll offsets, plot views and hidden
    // entries, so that a window export is what is on screen. Focus is dropped (no cursor
    // in a picture). Fonts and style are set after it (the memory holds pending font
    // changes).
    let mut memory = like.memory(|m| m.clone());
    memory.stop_text_input();
    ctx.memory_mut(|m| *m = memory);
    super::fonts::install_fonts(&ctx);
    ctx.set_theme(like.theme());
    ctx.set_style_of(like.theme(), (*like.style_of(like.theme())).clone());
    ctx.all_styles_mut(|s| s.animation_time = 0.0);
    let mut input = egui::RawInput {
        screen_rect: Some(Rect::from_min_size(Pos2::ZERO, size)),
        ..Default::default()
    };
    if let Some(v) = input.viewports.get_mut(&ViewportId::ROOT) {
        v.native_pixels_per_point = Some(ppp);
    }
    let mut textures = Vec::new();
    let mut shapes = Vec::new();
    for _ in 0..=WARM_UP_PASSES {
        let out = ctx.run_ui(input.clone(), |ui| draw(ui));
        textures.push(out.textures_delta);
        shapes = out.shapes;
    }
    Ok(Prepared {
        ctx,
        textures,
        shapes,
        size,
        bg: like.style_of(like.theme()).visuals.panel_fill,
    })
}

impl Prepared {
    /// The density the export is drawn at (after the device limits).
    pub fn pixels_per_point(&self) -> f32 {
        self.ctx.pixels_per_point()
    }

    /// Tessellate and draw on the window's wgpu device and read the pixels back (any
    /// thread).
    pub fn finish(self, rs: &RenderState) -> Result<image::RgbaImage, String> {
        let Prepared {
            ctx,
            textures,
            shapes,
            size,
            bg,
        } = self;
        let mut renderer =
            egui_wgpu::Renderer::new(&rs.device, FORMAT, egui_wgpu::RendererOptions::default());
        for delta in &textures {
            for (id, deltas) in &delta.set {
                for d in deltas {
                    renderer.update_texture(&rs.device, &rs.queue, *id, d);
                }
            }
            for id in &delta.free {
                renderer.free_texture(id);
            }
        }
        render_shapes(rs, &ctx, &mut renderer, shapes, size, bg)
    }
}

fn render_shapes(
    rs: &RenderState,
    ctx: &egui::Context,
    renderer: &mut egui_wgpu::Renderer,
    shapes: Vec<egui::epaint::ClippedShape>,
    size: Vec2,
    bg: egui::Color32,
) -> Result<image::RgbaImage, String> {
    let ppp = ctx.pixels_per_point();
    let px = [(size.x * ppp).round() as u32, (size.y * ppp).round() as u32];
    let screen = ScreenDescriptor {
        pixels_per_point: ppp,
        size_in_pixels: px,
    };
    let jobs = ctx.tessellate(shapes, ppp);
    let mut encoder = rs
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("export"),
        });
    let user = renderer.update_buffers(&rs.device, &rs.queue, &mut encoder, &jobs, &screen);
    let texture = rs.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("export target"),
        size: wgpu::Extent3d {
            width: px[0],
            height: px[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    {
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("export pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: f64::from(bg.r()) / 255.0,
                            g: f64::from(bg.g()) / 255.0,
                            b: f64::from(bg.b()) / 255.0,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                    depth_slice: None,
                })],
                ..Default::default()
            })
            .forget_lifetime();
        renderer.render(&mut pass, &jobs, &screen);
    }
    // Read the texture back through a buffer with rows padded to the copy alignment.
    let unpadded = px[0] as usize * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
    let padded = unpadded.div_ceil(align) * align;
    let buffer = rs.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("export readback"),
        size: (padded * px[1] as usize) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: None,
            },
        },
        wgpu::Extent3d {
            width: px[0],
            height: px[1],
            depth_or_array_layers: 1,
        },
    );
    let index = rs
        .queue
        .submit(user.into_iter().chain(std::iter::once(encoder.finish())));
    let slice = buffer.slice(..);
    let (tx, rx) = channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    rs.device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: Some(Duration::from_secs(20)),
        })
        .map_err(|e| format!("GPU: {e}"))?;
    rx.recv()
        .map_err(|e| format!("GPU read-back: {e}"))?
        .map_err(|e| format!("GPU read-back: {e}"))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| format!("GPU read-back: {e}"))?;
    let mut pixels = Vec::with_capacity(unpadded * px[1] as usize);
    for row in data.chunks_exact(padded) {
        pixels.extend_from_slice(&row[..unpadded]);
    }
    drop(data);
    buffer.unmap();
    image::RgbaImage::from_raw(px[0], px[1], pixels)
        .ok_or_else(|| "image size mismatch".to_string())
}

/// Crop `img` to `rect` (points at `ppp` pixels per point).
pub fn crop(img: &image::RgbaImage, rect: Rect, ppp: f32) -> image::RgbaImage {
    let (w, h) = (img.width(), img.height());
    let x0 = ((rect.min.x * ppp).floor().max(0.0) as u32).min(w);
    let y0 = ((rect.min.y * ppp).floor().max(0.0) as u32).min(h);
    let x1 = ((rect.max.x * ppp).ceil().max(0.0) as u32).min(w);
    let y1 = ((rect.max.y * ppp).ceil().max(0.0) as u32).min(h);
    image::imageops::crop_imm(
        img,
        x0,
        y0,
        x1.saturating_sub(x0).max(1),
        y1.saturating_sub(y0).max(1),
    )
    .to_image()
}
