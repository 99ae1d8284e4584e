//! One viewer frame, window or not: the panel and the viewport run on egui's input, then each
//! side's technique renders the current view through the same [`Renderer`] as `render`, and
//! everything is painted into the canvas (which a window copies to its surface and a
//! screenshot reads back). The truth worker runs beside it.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context as _, Result};
use egui::Rect;
use penumbra_render::technique::WithAo;
use penumbra_render::{FrameLayouts, FrameRequest, Gpu, Renderer, SceneGpu, Technique, View};
use serde_json::json;

use crate::paint::{CANVAS_FORMAT, LayerPass, Target};
use crate::panel::{PanelInfo, Timings, TruthView, panel};
use crate::state::{Layer, Overlay, Side, ViewerState};
use crate::truth::{Scored, TruthKey, TruthWorker};
use crate::viewport::{ViewportInfo, snapped, viewport};

pub(crate) type OverlaySig = (Overlay, [Option<(u64, usize)>; 2], (usize, usize));

/// The side panel's width in points (fixed: the viewport is the rest of the window).
pub const PANEL_WIDTH: f32 = 330.0;

struct SideGpu {
    technique: Box<dyn Technique>,
    /// The side's revision it was built at (a new technique is a new revision).
    revision: u64,
    /// The technique it is (with an AO technique: rebuilt on every change).
    name: &'static str,
    with_ao: bool,
}

/// Brings a side's GPU technique to the side's revision: its new parameters given in place
/// where the technique can take them (a slider's bias is a uniform write), else built again.
fn refresh(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    slot: &mut Option<SideGpu>,
    side: &Side,
) -> Result<()> {
    if let Some(s) = slot.as_mut()
        && s.name == side.technique.name
        && !s.with_ao
        && side.ao.is_none()
    {
        side.technique
            .apply(gpu, layouts, &mut s.technique, &side.params)
            .with_context(|| format!("updating {}", s.name))?;
        s.revision = side.revision;
        return Ok(());
    }
    *slot = Some(SideGpu {
        technique: build(gpu, layouts, side)?,
        revision: side.revision,
        name: side.technique.name,
        with_ao: side.ao.is_some(),
    });
    Ok(())
}

fn build(gpu: &Gpu, layouts: &FrameLayouts, side: &Side) -> Result<Box<dyn Technique>> {
    let name = side.technique.name;
    let mut t = side
        .technique
        .build(gpu, layouts, &side.params)
        .with_context(|| format!("building {name}"))?;
    if let Some((ao, p)) = &side.ao {
        t = Box::new(WithAo {
            shadow: t,
            ao: ao
                .build(gpu, layouts, p)
                .with_context(|| format!("building {}", ao.name))?,
        });
    }
    Ok(t)
}

/// A picture shown in the viewport: a texture of the viewer's own, registered with egui.
struct Picture {
    target: Target,
    id: egui::TextureId,
}

/// The viewer, window or not: its state, the egui context its panel and viewport run in, each
/// side's renderer and technique on the GPU, the canvas they are painted into, and the truth's
/// worker. [`Viewer::frame`] runs one frame; a window copies [`Viewer::canvas`] to its surface.
pub struct Viewer {
    /// The device the frame renders on (the truth opens a second one where it can).
    pub gpu: Arc<Gpu>,
    /// What is shown: the panel and the viewport edit it, a test may set it directly.
    pub state: ViewerState,
    /// The egui context the panel and the viewport run in.
    pub(crate) ctx: egui::Context,
    /// The frame times and stage times the panel shows.
    pub(crate) timings: Timings,
    pub(crate) scene_gpu: SceneGpu,
    pub(crate) lights_seen: u64,
    /// The objects revision last given to the scene, and the offsets it had.
    pub(crate) objects_seen: (u64, Vec<glam::Vec3>),
    sides: [Option<SideGpu>; 2],
    pictures: [Picture; 2],
    canvas: Target,
    egui: egui_wgpu::Renderer,
    layer_pass: LayerPass,
    pub(crate) truth: Option<TruthWorker>,
    /// The key asked for last frame (a worker starts once the view holds still a frame).
    pub(crate) last_key: Option<(TruthKey, std::time::Instant)>,
    /// The second device the truth renders on (opened on first use).
    pub(crate) truth_device: Option<Arc<Gpu>>,
    pub(crate) scored: [Option<Scored>; 2],
    /// What each side has asked the worker for: revision, taxonomy, light.
    pub(crate) pending: [Option<(u64, bool, usize)>; 2],
    pub(crate) truth_error: Option<String>,
    /// The overlay textures (heat map, taxonomy truth, taxonomy technique) of side A and B.
    pub(crate) overlays: Vec<egui::TextureHandle>,
    pub(crate) overlay_ids: [Option<egui::TextureId>; 2],
    /// What the overlay textures show: the overlay, each side's (revision, light), the size.
    pub(crate) overlay_sig: Option<OverlaySig>,
    /// The 3D view's rectangle in the canvas, in pixels: x, y, width, height.
    pub viewport_px: [u32; 4],
    /// Frames run so far.
    pub(crate) frames: u64,
    /// Each side's renderer (its targets are made on its first frame).
    renderers: [Renderer; 2],
    /// Per side, the revision whose technique failed to build or draw.
    failed: [Option<u64>; 2],
}

impl Viewer {
    /// A viewer showing `state` on `gpu`: the scene uploaded, the viewer's own passes built;
    /// the techniques are built, and the canvas sized, by the first [`Viewer::frame`].
    pub fn new(gpu: Arc<Gpu>, state: ViewerState) -> Result<Viewer> {
        let scene_gpu = SceneGpu::new(&gpu, &state.scene);
        let mut egui = egui_wgpu::Renderer::new(
            &gpu.device,
            CANVAS_FORMAT,
            // No dithering: the pictures keep the renderer's bytes.
            egui_wgpu::RendererOptions {
                dithering: false,
                ..Default::default()
            },
        );
        let pictures = ["view A", "view B"].map(|label| {
            let target = Target::picture(&gpu, label, (1, 1));
            let id =
                egui.register_native_texture(&gpu.device, &target.view, wgpu::FilterMode::Nearest);
            Picture { target, id }
        });
        let ctx = egui::Context::default();
        ctx.set_visuals(egui::Visuals::dark());
        // The 3D view is drawn 1:1 at the window's own scale: no egui zoom on Ctrl +/-.
        ctx.options_mut(|o| o.zoom_with_keyboard = false);
        Ok(Viewer {
            canvas: Target::canvas(&gpu, (1, 1)),
            layer_pass: LayerPass::new(&gpu),
            scene_gpu,
            lights_seen: state.lights_revision,
            objects_seen: (state.objects_revision, state.object_offsets.clone()),
            sides: [None, None],
            pictures,
            egui,
            truth: None,
            last_key: None,
            truth_device: None,
            scored: [None, None],
            pending: [None, None],
            truth_error: None,
            overlays: Vec::new(),
            overlay_ids: [None, None],
            overlay_sig: None,
            viewport_px: [0; 4],
            frames: 0,
            renderers: [Renderer::new(&gpu), Renderer::new(&gpu)],
            failed: [None, None],
            timings: Timings::default(),
            ctx,
            state,
            gpu,
        })
    }

    /// Runs one frame on `input` for a canvas of `size` pixels at `ppp` pixels per point.
    /// Returns what egui wants of the platform (cursor, text to copy).
    pub fn frame(
        &mut self,
        mut input: egui::RawInput,
        size: (u32, u32),
        ppp: f32,
    ) -> Result<egui::PlatformOutput> {
        let start = Instant::now();
        input.screen_rect = Some(Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(size.0 as f32, size.1 as f32) / ppp,
        ));
        input
            .viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(ppp);
        self.poll_truth();
        let vp_size = (self.viewport_px[2].max(1), self.viewport_px[3].max(1));
        let bounds = self.scene_gpu.bounds_ws;
        let view = View::new(self.state.orbit.camera(), vp_size.0, vp_size.1);
        let vi = view.info(&bounds);
        let diag = (bounds.max - bounds.min).length();
        let vinfo = ViewportInfo {
            images: self.shown_images(),
            view_proj: vi.proj * vi.view,
            fly_speed: diag * crate::orbit::FLY_DIAGONALS_PER_S,
            bounds,
            labels: self.labels(),
            split: self.state.b.is_some() || self.taxonomy_shown(),
        };
        let truth = TruthView::of(
            &self.state,
            self.truth.as_ref(),
            &self.scored,
            [self.is_current(0), self.is_current(1)],
            self.truth_error.as_deref(),
        );
        let pinfo = PanelInfo {
            adapter: &self.gpu.summary.name,
            truth,
            timings: &self.timings,
        };
        let state = &mut self.state;
        let mut vp_rect = Rect::NOTHING;
        let out = self.ctx.run_ui(input, |ui| {
            egui::Panel::left("panel")
                .exact_size(PANEL_WIDTH)
                .resizable(false)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| panel(ui, state, &pinfo));
                });
            egui::CentralPanel::no_frame().show(ui, |ui| {
                let r = snapped(ui.max_rect(), ppp);
                vp_rect = r;
                viewport(ui, r, state, &vinfo);
            });
        });
        self.viewport_px = [
            (vp_rect.left() * ppp).round().max(0.0) as u32,
            (vp_rect.top() * ppp).round().max(0.0) as u32,
            (vp_rect.width() * ppp).round().max(1.0) as u32,
            (vp_rect.height() * ppp).round().max(1.0) as u32,
        ];
        self.sync_scene()?;
        self.sync_targets(size);
        self.render_sides()?;
        self.sync_truth();
        self.paint(out.textures_delta, out.shapes, out.pixels_per_point, size)?;
        self.timings.push(start.elapsed().as_secs_f32() * 1e3);
        self.frames += 1;
        Ok(out.platform_output)
    }

    fn sync_scene(&mut self) -> Result<()> {
        if self.lights_seen != self.state.lights_revision {
            self.scene_gpu
                .set_lights(&self.gpu, &self.state.scene.lights)?;
            self.lights_seen = self.state.lights_revision;
        }
        if self.objects_seen.0 != self.state.objects_revision {
            // Each object whose offset changed, moved to its loaded placement plus the offset
            // (techniques that cache across frames, the virtual shadow map, redraw only what
            // it touched).
            let offsets = self.state.object_offsets.clone();
            for (i, (now, was)) in offsets.iter().zip(&self.objects_seen.1).enumerate() {
                if now != was {
                    let t =
                        glam::Mat4::from_translation(*now) * self.state.scene.objects[i].transform;
                    self.scene_gpu.set_object_transform(&self.gpu, i, t)?;
                }
            }
            self.objects_seen = (self.state.objects_revision, offsets);
        }
        Ok(())
    }

    fn sync_targets(&mut self, size: (u32, u32)) {
        let vp = (self.viewport_px[2], self.viewport_px[3]);
        for p in &mut self.pictures {
            if p.target.size != vp {
                p.target = Target::picture(&self.gpu, "view", vp);
                self.egui.update_egui_texture_from_wgpu_texture(
                    &self.gpu.device,
                    &p.target.view,
                    wgpu::FilterMode::Nearest,
                    p.id,
                );
            }
        }
        if self.canvas.size != size {
            self.canvas = Target::canvas(&self.gpu, size);
        }
    }

    /// Renders each side (updating or rebuilding a technique whose parameters changed) and copies its lit
    /// image, or the chosen layer drawn grey, into its picture.
    fn render_sides(&mut self) -> Result<()> {
        let vp = (self.viewport_px[2], self.viewport_px[3]);
        let view = View::new(self.state.orbit.camera(), vp.0, vp.1);
        for k in 0..2 {
            let Some(side) = self.state.side(k) else {
                self.sides[k] = None;
                self.timings.stages[k].clear();
                continue;
            };
            // A technique that failed to build or draw at this revision is not retried (the
            // last one that worked stays on screen); a new revision tries again.
            if self.failed[k] == Some(side.revision) {
                continue;
            }
            let fresh = self.sides[k]
                .as_ref()
                .is_none_or(|s| s.revision != side.revision);
            if fresh
                && let Err(e) = refresh(
                    &self.gpu,
                    &self.renderers[k].layouts,
                    &mut self.sides[k],
                    side,
                )
            {
                self.failed[k] = Some(side.revision);
                self.state.status = format!("side {}: {e:#}", ["A", "B"][k]);
                continue;
            }
            let name = side.technique.name;
            let Some(s) = &mut self.sides[k] else {
                continue;
            };
            let renderer = &mut self.renderers[k];
            let frame = match renderer.render(
                &self.gpu,
                &self.scene_gpu,
                &view,
                s.technique.as_mut(),
                &FrameRequest::TIMED,
            ) {
                Ok(f) => f,
                Err(e) => {
                    self.failed[k] = Some(side.revision);
                    self.state.status = format!("side {}: {name} cannot draw: {e}", ["A", "B"][k]);
                    continue;
                }
            };
            self.timings.stages[k] = frame.stages;
            let Some((color, visibility)) = renderer.frame_textures() else {
                continue;
            };
            let mut enc = self.gpu.device.create_command_encoder(&Default::default());
            let lights = self.state.scene.lights.len() as u32;
            let pic = &self.pictures[k].target;
            match self.state.layer {
                Layer::Lit => pic.copy_from(&mut enc, color),
                Layer::Visibility(l) => {
                    let l = (l as u32).min(lights.saturating_sub(1));
                    self.layer_pass
                        .record(&self.gpu, &mut enc, visibility, l, pic);
                }
                Layer::Ambient => self
                    .layer_pass
                    .record(&self.gpu, &mut enc, visibility, lights, pic),
            }
            self.gpu.queue.submit([enc.finish()]);
        }
        Ok(())
    }

    fn paint(
        &mut self,
        textures: egui::TexturesDelta,
        shapes: Vec<egui::epaint::ClippedShape>,
        ppp: f32,
        size: (u32, u32),
    ) -> Result<()> {
        let gpu = &self.gpu;
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui
                    .update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        let jobs = self.ctx.tessellate(shapes, ppp);
        let sd = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point: ppp,
        };
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        let cmds = self
            .egui
            .update_buffers(&gpu.device, &gpu.queue, &mut enc, &jobs, &sd);
        {
            let pass = penumbra_render::pass::colour_pass(
                &mut enc,
                "egui",
                &self.canvas.view,
                Some(wgpu::Color::BLACK),
            );
            self.egui.render(&mut pass.forget_lifetime(), &jobs, &sd);
        }
        gpu.queue.submit(cmds.into_iter().chain([enc.finish()]));
        for id in &textures.free {
            self.egui.free_texture(id);
        }
        gpu.check("painting the viewer")?;
        Ok(())
    }

    /// The canvas: what the window shows.
    pub fn canvas(&self) -> &Target {
        &self.canvas
    }

    /// Writes the canvas as a PNG at `path` (through a temporary file) and, beside it,
    /// `path.json` with where the 3D view is in it and what it shows.
    pub fn screenshot(&self, path: &Path) -> Result<()> {
        let (w, h) = self.canvas.size;
        let rgba = self.canvas.read(&self.gpu)?;
        let meta = json!({
            "width": w,
            "height": h,
            "viewport": {
                "x": self.viewport_px[0], "y": self.viewport_px[1],
                "width": self.viewport_px[2], "height": self.viewport_px[3],
            },
            "panel_width_px": self.viewport_px[0],
            "scene": self.state.scene.name,
            "technique": self.state.a.technique.name,
            "params": penumbra_eval::output::params_json(&self.state.a.params),
            "camera": self.state.orbit.toml(),
        });
        penumbra_metrics::write_png_rgba8(path, w, h, &rgba)?;
        let json_path = path.with_extension("png.json");
        penumbra_eval::output::write_json(&json_path, &meta)?;
        Ok(())
    }

    fn shown_images(&self) -> [Option<egui::TextureId>; 2] {
        let mut ids = [Some(self.pictures[0].id), Some(self.pictures[1].id)];
        if self.state.compare && self.state.overlay != Overlay::None {
            for (k, o) in self.overlay_ids.iter().enumerate() {
                if o.is_some() {
                    ids[k] = *o;
                }
            }
        }
        ids
    }

    /// Whether the taxonomy's pictures are there to show.
    fn taxonomy_shown(&self) -> bool {
        self.state.compare
            && self.state.overlay == Overlay::Taxonomy
            && self.overlay_ids.iter().all(|o| o.is_some())
    }

    fn labels(&self) -> [Option<String>; 2] {
        if !self.taxonomy_shown() {
            return [None, None];
        }
        let light = self.state.light;
        [
            Some(format!("truth · light {light}")),
            Some(format!("{} · light {light}", self.state.a.technique.name)),
        ]
    }
}
