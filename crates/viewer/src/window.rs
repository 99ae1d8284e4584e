//! The window: winit's event loop, egui-winit turning its events into egui input, the viewer's
//! canvas copied onto the window's surface each frame, `F12` screenshots, and `--frames N
//! --screenshot FILE` (render N frames, save the last, exit).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, anyhow, bail};
use penumbra_render::Gpu;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::paint::Blit;
use crate::state::ViewerState;
use crate::viewer::Viewer;
use crate::viewer_truth::TRUTH_TIMEOUT;

/// How [`run`] opens the window and when it ends (`penumbra view`'s options).
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The window's inner width in pixels.
    pub width: u32,
    /// The window's inner height in pixels.
    pub height: u32,
    /// Render this many frames, then save the last one (`screenshot`) and exit.
    pub frames: Option<u32>,
    /// Where `frames`' last frame is saved (a PNG, and `FILE.png.json` beside it).
    pub screenshot: Option<PathBuf>,
    /// With `frames`: wait for the truth (the overlay) before the last frame.
    pub wait_for_truth: bool,
}

/// The one-line reason there is no display to open a window on, if there is none.
pub fn missing_display() -> Option<String> {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    if set("DISPLAY") || set("WAYLAND_DISPLAY") {
        return None;
    }
    Some(
        "penumbra view needs a display, and DISPLAY and WAYLAND_DISPLAY are both unset: run it \
         in a desktop session, or under a virtual X server (apt-get install xvfb; \
         xvfb-run -a penumbra view ...)"
            .into(),
    )
}

/// Opens the window and runs the viewer until it is closed (or `--frames` are done).
pub fn run(state: ViewerState, opts: ViewOptions) -> Result<()> {
    if let Some(why) = missing_display() {
        bail!(why);
    }
    // winit panics on some display failures instead of returning them: one line either way
    // (the panic's own message silenced while it is caught).
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let event_loop = std::panic::catch_unwind(EventLoop::new);
    std::panic::set_hook(hook);
    let event_loop = event_loop
        .map_err(|_| anyhow!("cannot connect to the display (DISPLAY/WAYLAND_DISPLAY)"))?
        .map_err(|e| anyhow!("cannot connect to the display: {e}"))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        opts,
        state: Some(state),
        running: None,
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    viewer: Viewer,
    egui: egui_winit::State,
    blit: Blit,
    shots: u32,
}

struct App {
    opts: ViewOptions,
    state: Option<ViewerState>,
    running: Option<Running>,
    error: Option<anyhow::Error>,
}

impl App {
    fn start(&mut self, el: &ActiveEventLoop) -> Result<Running> {
        let state = self
            .state
            .take()
            .ok_or_else(|| anyhow!("the viewer started twice"))?;
        let attrs = Window::default_attributes()
            .with_title(format!("penumbra view: {}", state.scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.opts.width,
                self.opts.height,
            ));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| anyhow!("cannot open a window: {e}"))?,
        );
        let gpu = Arc::new(Gpu::with_display(Box::new(el.owned_display_handle()))?);
        let surface = gpu
            .instance
            .create_surface(window.clone())
            .map_err(|e| anyhow!("cannot make a surface for the window: {e}"))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| {
                anyhow!(
                    "adapter {} ({}) cannot present to this window",
                    gpu.summary.name,
                    gpu.summary.backend
                )
            })?;
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(f) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *f;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let blit = Blit::new(&gpu, config.format);
        let viewer = Viewer::new(gpu.clone(), state)?;
        let egui = egui_winit::State::new(
            viewer.ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.max_texture_size() as usize),
        );
        Ok(Running {
            window,
            surface,
            config,
            viewer,
            egui,
            blit,
            shots: 0,
        })
    }

    fn fail(&mut self, el: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        el.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.running.is_none() && self.state.is_some() {
            match self.start(el) {
                Ok(r) => self.running = Some(r),
                Err(e) => self.fail(el, e),
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = &mut self.running else { return };
        let response = r.egui.on_window_event(&r.window, &event);
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                r.config.width = size.width;
                r.config.height = size.height;
                r.surface.configure(&r.viewer.gpu.device, &r.config);
            }
            WindowEvent::RedrawRequested => match redraw(r, &self.opts) {
                Ok(Step::Go) => {}
                Ok(Step::Done) => el.exit(),
                Err(e) => self.fail(el, e),
            },
            _ => {}
        }
        if response.repaint
            && let Some(r) = &self.running
        {
            r.window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, _el: &ActiveEventLoop) {
        if let Some(r) = &self.running {
            r.window.request_redraw();
        }
    }
}

enum Step {
    Go,
    Done,
}

fn redraw(r: &mut Running, opts: &ViewOptions) -> Result<Step> {
    let size = r.window.inner_size();
    if size.width == 0 || size.height == 0 {
        return Ok(Step::Go);
    }
    // The canvas follows the window's size; the surface must too (a resize may not have
    // been reported yet).
    if (r.config.width, r.config.height) != (size.width, size.height) {
        r.config.width = size.width;
        r.config.height = size.height;
        r.surface.configure(&r.viewer.gpu.device, &r.config);
    }
    let last = opts.frames.is_some_and(|n| r.viewer.frames + 1 >= n as u64);
    let truth = opts.wait_for_truth && r.viewer.state.compare;
    if last && truth && r.viewer.frames == 0 {
        // The view's size is known after a first frame: draw one, the last comes next.
        let input = r.egui.take_egui_input(&r.window);
        let ppp = egui_winit::pixels_per_point(&r.viewer.ctx, &r.window);
        r.viewer.frame(input, (size.width, size.height), ppp)?;
    }
    if last && truth {
        r.viewer.start_truth();
        r.viewer
            .wait_for_truth(TRUTH_TIMEOUT)
            .map_err(|e| anyhow!(e))?;
    }
    let input = r.egui.take_egui_input(&r.window);
    let ppp = egui_winit::pixels_per_point(&r.viewer.ctx, &r.window);
    let platform = r.viewer.frame(input, (size.width, size.height), ppp)?;
    r.egui.handle_platform_output(&r.window, platform);
    present(r)?;
    if r.viewer.state.screenshot_requested {
        r.viewer.state.screenshot_requested = false;
        // The next number with no file yet: earlier sessions' screenshots are kept.
        let path = loop {
            r.shots += 1;
            let p = PathBuf::from(format!("penumbra-view-{:03}.png", r.shots));
            if !p.exists() {
                break p;
            }
        };
        r.viewer.screenshot(&path)?;
        r.viewer.state.status = format!("saved {}", path.display());
    }
    if last {
        if let Some(path) = &opts.screenshot {
            r.viewer.screenshot(path)?;
        }
        return Ok(Step::Done);
    }
    Ok(Step::Go)
}

fn present(r: &mut Running) -> Result<()> {
    let frame = match r.surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
        wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
            r.surface.configure(&r.viewer.gpu.device, &r.config);
            return Ok(());
        }
        // Skipped: the next frame tries again.
        _ => return Ok(()),
    };
    let view = frame.texture.create_view(&Default::default());
    let gpu = &r.viewer.gpu;
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    r.blit.record(gpu, &mut enc, r.viewer.canvas(), &view);
    gpu.queue.submit([enc.finish()]);
    r.window.pre_present_notify();
    gpu.queue.present(frame);
    Ok(())
}
