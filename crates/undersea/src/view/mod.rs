//! `undersea view`: the interactive viewer — a winit 0.30 window with egui 0.37
//! on the renderer's own wgpu device. The scene renders through one
//! [`RenderSession`] (camera and time change in place, temporal accumulation
//! carries over), tone mapped on the GPU ([`DisplayPass`]) into a texture that
//! egui shows in its central panel beside the settings and the profiler.
//!
//! Controls: W A S D move, Space / C up / down, Shift faster, right mouse
//! button held: look; F12 screenshot (PNG + the scene file beside it); P
//! pauses the waves. `--frames N [--screenshot out.png]` renders N frames in
//! the real window, saves the window (scene + GUI) and exits.

use undersea_world::viewer::{camera, internal_size, preview_scene, PREVIEW_BUDGET_MS};
pub mod plots;
pub mod profiler;
pub mod settings;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use undersea_render::passes::display::DisplayPass;
use undersea_render::renderer::RenderSession;
use undersea_render::GpuContext;
use undersea_scene::Scene;
use winit::application::ApplicationHandler;
use winit::event::{DeviceEvent, DeviceId, ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::cli::CliError;
use crate::render_cmd::{gpu_error, SceneArgs};

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The scene; --width/--height are the window's size [pixels] (default 1280×720).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Internal resolution relative to the image area (0.1–1; overrides render.viewer_scale).
    #[arg(long)]
    pub render_scale: Option<f64>,
    /// Render this many frames in the window, then exit (for automation and tests).
    #[arg(long)]
    pub frames: Option<u32>,
    /// With --frames: save the window (scene and GUI) as this PNG before exiting, the scene file beside it.
    #[arg(long, value_name = "FILE.png")]
    pub screenshot: Option<PathBuf>,
    /// Start with the waves paused (P toggles).
    #[arg(long)]
    pub paused: bool,
}

pub fn run(args: &ViewArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(n) = args.frames {
        if !(1..=1_000_000).contains(&n) {
            return Err(CliError::Usage(format!("--frames: {n} is outside the allowed range 1 to 1000000")));
        }
    }
    if let Some(p) = &args.screenshot {
        if args.frames.is_none() {
            return Err(CliError::Usage("--screenshot: needs --frames N (in a running viewer press F12)".into()));
        }
        if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
            return Err(CliError::Usage(format!("--screenshot: '{}' must end in .png", p.display())));
        }
    }
    let mut scene = args.scene.load()?;
    if let Some(s) = args.render_scale {
        scene.render.viewer_scale = s;
        scene.validate().map_err(|e| CliError::Usage(format!("--render-scale: {}", e.to_string().trim_start_matches("render.viewer_scale: "))))?;
    }
    let window_size = (args.scene.width.unwrap_or(1280), args.scene.height.unwrap_or(720));
    let event_loop = EventLoop::new().map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot open a window (no display? under CI use xvfb-run): {e}")))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App { scene, window_size, frames: args.frames, screenshot: args.screenshot.clone(), start_paused: args.paused, running: None, result: Ok(()), frames_done: 0, log: Vec::new() };
    event_loop.run_app(&mut app).map_err(|e| CliError::Runtime(anyhow::anyhow!("the window's event loop failed: {e}")))?;
    for line in &app.log {
        writeln!(out, "{line}").context("write")?;
    }
    app.result
}

struct App {
    scene: Scene,
    window_size: (u32, u32),
    frames: Option<u32>,
    screenshot: Option<PathBuf>,
    start_paused: bool,
    running: Option<Running>,
    result: Result<(), CliError>,
    frames_done: u32,
    log: Vec<String>,
}

/// The window and everything on its device.
struct Running {
    window: Arc<Window>,
    ctx: Arc<GpuContext>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    /// The scene at full quality, and the cheap preview shown while the view changes on a slow device.
    full: Option<View>,
    preview: Option<View>,
    /// The texture the central panel shows (the last one rendered).
    shown: Option<(egui::TextureId, u32, u32)>,
    /// The scene of the previous frame (whether the view is changing) and the last full frame's render time.
    last_scene: Option<Scene>,
    last_full_ms: f64,
    keys: camera::MoveKeys,
    looking: bool,
    profiler: profiler::Profiler,
    settings_error: Option<String>,
    status: String,
    scene_path: String,
    paused: bool,
    start: Instant,
    last_frame: Instant,
    minimised: bool,
    screenshot_requested: bool,
    /// Frames rendered since the scene last changed: at `render.temporal_frames`
    /// the image has converged and the viewer stops re-rendering it (the GUI stays live).
    still: u32,
    /// When the display last metered (auto exposure adapts over the time since),
    /// and until when it keeps metering a converged image (5 τ: the exposure settles).
    metered_at: Option<Instant>,
    adapt_until: Instant,
}

fn runtime(message: String) -> CliError {
    CliError::Runtime(anyhow::anyhow!(message))
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: CliError) {
        self.result = Err(e);
        event_loop.exit();
    }

    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<Running, CliError> {
        let attrs = Window::default_attributes().with_title("Undersea").with_inner_size(winit::dpi::PhysicalSize::new(self.window_size.0, self.window_size.1));
        let window = Arc::new(event_loop.create_window(attrs).map_err(|e| runtime(format!("cannot create the window: {e}")))?);
        let (ctx, surface) = pollster::block_on(GpuContext::with_surface(window.clone())).map_err(gpu_error)?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&ctx.adapter);
        // egui draws in gamma space: prefer a non-sRGB 8-bit format.
        let format = caps.formats.iter().copied().find(|f| matches!(f, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm)).or_else(|| caps.formats.first().copied()).ok_or_else(|| runtime("the window surface offers no format this device can render to".into()))?;
        let mut config = surface.get_default_config(&ctx.adapter, size.width.max(1), size.height.max(1)).ok_or_else(|| runtime("the window surface is not supported by this adapter".into()))?;
        config.format = format;
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&ctx.device, &config);
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(egui_ctx.clone(), egui::ViewportId::ROOT, &window, Some(window.scale_factor() as f32), None, Some(ctx.device.limits().max_texture_dimension_2d as usize));
        let egui_renderer = egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        let now = Instant::now();
        Ok(Running {
            window,
            ctx,
            surface,
            config,
            egui_ctx,
            egui_state,
            egui_renderer,
            full: None,
            preview: None,
            shown: None,
            last_scene: None,
            last_full_ms: 0.0,
            keys: Default::default(),
            looking: false,
            profiler: Default::default(),
            settings_error: None,
            status: "W A S D / Space / C move (Shift faster), right mouse button: look, F12: screenshot, P: pause the waves".into(),
            scene_path: "scene.toml".into(),
            paused: self.start_paused,
            start: now,
            last_frame: now,
            minimised: size.width == 0 || size.height == 0,
            screenshot_requested: false,
            still: 0,
            metered_at: None,
            adapt_until: now,
        })
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn device_event(&mut self, _: &ActiveEventLoop, _: DeviceId, event: DeviceEvent) {
        if let (Some(r), DeviceEvent::MouseMotion { delta }) = (&mut self.running, event) {
            if r.looking {
                camera::look(&mut self.scene.camera, delta.0, delta.1);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(r) = &mut self.running else { return };
        let consumed = r.egui_state.on_window_event(&r.window, &event).consumed;
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                r.minimised = size.width == 0 || size.height == 0;
                if !r.minimised {
                    r.config.width = size.width;
                    r.config.height = size.height;
                    r.surface.configure(&r.ctx.device, &r.config);
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Right, .. } => r.looking = state == ElementState::Pressed,
            WindowEvent::KeyboardInput { event, .. } if !consumed || !r.egui_ctx.egui_wants_keyboard_input() => {
                let down = event.state == ElementState::Pressed;
                if let PhysicalKey::Code(code) = event.physical_key {
                    let k = &mut r.keys;
                    match code {
                        KeyCode::KeyW => k.forward = down,
                        KeyCode::KeyS => k.back = down,
                        KeyCode::KeyA => k.left = down,
                        KeyCode::KeyD => k.right = down,
                        KeyCode::Space => k.up = down,
                        KeyCode::KeyC => k.down = down,
                        KeyCode::ShiftLeft | KeyCode::ShiftRight => k.fast = down,
                        KeyCode::F12 if down => r.screenshot_requested = true,
                        KeyCode::KeyP if down && !event.repeat => r.paused = !r.paused,
                        _ => {}
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(r) = &self.running {
            r.window.request_redraw();
        }
    }
}

impl App {
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<(), CliError> {
        let Some(r) = &mut self.running else { return Ok(()) };
        let now = Instant::now();
        let dt = now.duration_since(r.last_frame).as_secs_f64().min(0.25);
        r.last_frame = now;
        if r.minimised {
            // Nothing to draw into; keep the event loop (and the scene) alive.
            std::thread::sleep(std::time::Duration::from_millis(30));
            return Ok(());
        }
        camera::fly(&mut self.scene.camera, &r.keys, dt);
        if !r.paused {
            self.scene.render.time_s += dt;
        }

        // The GUI first: it decides the image area and may change the scene.
        let t_gui = Instant::now();
        let input = r.egui_state.take_egui_input(&r.window);
        let mut edited: Option<Scene> = None;
        let mut area = (0.0f32, 0.0f32);
        let image = r.shown;
        let timestamps = r.ctx.timestamps;
        let scene = &self.scene;
        let light_field_table = r.full.as_ref().map(|v| v.session.light_field().clone());
        let light_field_status = r.full.as_ref().map(|v| {
            let t = v.session.light_field();
            if v.session.solving() {
                "light field: solving in the background (the previous one is shown)".to_string()
            } else if t.solve_s > 0.0 {
                format!("light field: solved in {:.2} s ({} bands × {} depths)", t.solve_s, t.band_count, t.depth_count)
            } else {
                format!("light field: from the cache ({} bands × {} depths)", t.band_count, t.depth_count)
            }
        });
        let rebuild: Vec<String> = r.full.as_ref().map(|v| v.session.last_rebuild().iter().map(|i| format!("{}: {}", i.item, if i.reused { "kept".to_string() } else { format!("{:.1} ms", i.ms) })).collect()).unwrap_or_default();
        let (profiler, settings_error, status, scene_path, paused) = (&r.profiler, &mut r.settings_error, &mut r.status, &mut r.scene_path, &mut r.paused);
        let mut load: Option<PathBuf> = None;
        let mut save: Option<PathBuf> = None;
        let mut full = r.egui_ctx.run_ui(input, |ui| {
            egui::Panel::left("settings").resizable(true).default_size(270.0).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    ui.heading("Scene");
                    ui.horizontal(|ui| {
                        ui.add(egui::TextEdit::singleline(scene_path).desired_width(140.0));
                        if ui.button("Load").clicked() {
                            load = Some(PathBuf::from(scene_path.as_str()));
                        }
                        if ui.button("Save").clicked() {
                            save = Some(PathBuf::from(scene_path.as_str()));
                        }
                    });
                    ui.horizontal(|ui| {
                        if ui.button("Reset to default").clicked() {
                            edited = Some(Scene::default());
                        }
                        ui.checkbox(paused, "pause waves");
                    });
                    if let Some(e) = settings_error.as_ref() {
                        ui.colored_label(egui::Color32::from_rgb(255, 110, 110), e);
                    }
                    if let Some(s) = settings::edit(ui, scene, settings_error) {
                        edited = Some(s);
                    }
                    ui.separator();
                    egui::CollapsingHeader::new("water column").default_open(true).show(ui, |ui| plots::water_column(ui, scene));
                    if let Some(t) = &light_field_table {
                        egui::CollapsingHeader::new("light field").default_open(true).show(ui, |ui| plots::light_field_column(ui, t));
                    }
                });
            });
            egui::Panel::right("profiler").resizable(true).default_size(210.0).show(ui, |ui| {
                ui.heading("Profiler");
                profiler.ui(ui, timestamps);
                if let Some(l) = &light_field_status {
                    ui.separator();
                    ui.label(l);
                }
                if !rebuild.is_empty() {
                    ui.separator();
                    egui::CollapsingHeader::new("last scene change").default_open(false).show(ui, |ui| {
                        for line in &rebuild {
                            ui.label(line);
                        }
                    });
                }
            });
            egui::Panel::bottom("status").show(ui, |ui| {
                ui.label(status.as_str());
            });
            egui::CentralPanel::no_frame().show(ui, |ui| {
                let avail = ui.available_size();
                area = (avail.x * ui.pixels_per_point(), avail.y * ui.pixels_per_point());
                if let Some((id, _, _)) = image {
                    ui.add(egui::Image::new(egui::load::SizedTexture::new(id, avail)));
                }
            });
        });
        // Texture changes are applied at once, before anything can fail (egui requires every delta handled,
        // even on a frame that is then skipped); frees after presenting.
        let mut textures = std::mem::take(&mut full.textures_delta);
        for (id, deltas) in &textures.set {
            for delta in deltas {
                r.egui_renderer.update_texture(&r.ctx.device, &r.ctx.queue, *id, delta);
            }
        }
        let to_free = std::mem::take(&mut textures.free);
        textures.clear();
        if let Some(p) = load {
            match undersea_scene::load_scene(Some(&p), &[]) {
                Ok(s) => {
                    edited = Some(s);
                    r.status = format!("loaded {}", p.display());
                }
                Err(e) => r.status = format!("cannot load {}: {e}", p.display()),
            }
        }
        if let Some(p) = save {
            r.status = match crate::output::write_atomically(&p, |w| Ok(w.write_all(self.scene.to_toml().as_bytes())?)) {
                Ok(()) => format!("saved {}", p.display()),
                Err(e) => format!("cannot save {}: {e}", p.display()),
            };
        }
        if let Some(s) = edited {
            // Keep the live camera and time unless the edit changed them.
            self.scene = s;
        }

        // The scene at the image area's internal resolution.
        let (w, h) = internal_size(area, self.scene.render.viewer_scale);
        self.scene.render.width = w;
        self.scene.render.height = h;
        let gui_ms = t_gui.elapsed().as_secs_f64() * 1e3;
        let t_update = Instant::now();
        let moving = r.last_scene.as_ref() != Some(&self.scene);
        r.last_scene = Some(self.scene.clone());
        // On a device too slow for the full frame, a changing view shows the preview.
        let use_preview = self.scene.render.viewer_preview && moving && r.last_full_ms > PREVIEW_BUDGET_MS;
        let (view_slot, target_scene) = if use_preview { (&mut r.preview, preview_scene(&self.scene)) } else { (&mut r.full, self.scene.clone()) };
        let unchanged = view_slot.as_ref().is_some_and(|v| v.session.scene() == &target_scene);
        let rebuilt = View::ensure(view_slot, &r.ctx, &mut r.egui_renderer, &target_scene)?;
        let view = view_slot.as_mut().expect("ensured above");
        let update_ms = t_update.elapsed().as_secs_f64() * 1e3;
        let t_render = Instant::now();
        if !use_preview && (!unchanged || rebuilt) {
            r.still = 0;
        }
        let converged = !use_preview && r.still >= self.scene.render.temporal_frames.max(1);
        let passes = if converged {
            Vec::new()
        } else {
            if !use_preview {
                r.still += 1;
            }
            view.session.advance().map_err(gpu_error)?
        };
        let render_ms = t_render.elapsed().as_secs_f64() * 1e3;
        if !use_preview && !converged {
            r.last_full_ms = render_ms;
        }
        let t_present = Instant::now();
        // The display runs for every new image, and with auto exposure until it has settled.
        let now = Instant::now();
        let show = !converged || (self.scene.render.auto_exposure && now < r.adapt_until);
        if show {
            // A new view's display pass has nothing to adapt from and meters at once by itself.
            let dt = r.metered_at.map(|t| now.duration_since(t).as_secs_f64());
            view.display.prepare(&r.ctx, &self.scene.render, dt);
            r.metered_at = Some(now);
        }
        if !converged {
            r.adapt_until = now + std::time::Duration::from_secs_f64(5.0 * self.scene.render.exposure_adaptation_s);
        }
        r.shown = Some((view.id, view.display.output().width(), view.display.output().height()));
        let (display, session) = (&view.display, &view.session);

        // Tone map, then the GUI into the window.
        let ppp = full.pixels_per_point;
        let jobs = r.egui_ctx.tessellate(full.shapes, ppp);
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: [r.config.width, r.config.height], pixels_per_point: ppp };
        let frame = match r.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            skipped => {
                for id in &to_free {
                    r.egui_renderer.free_texture(id);
                }
                match skipped {
                    wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(()),
                    wgpu::CurrentSurfaceTexture::Outdated => {
                        r.surface.configure(&r.ctx.device, &r.config);
                        return Ok(());
                    }
                    other => return Err(runtime(format!("the window surface was lost ({other:?}); stopping"))),
                }
            }
        };
        let target = frame.texture.create_view(&Default::default());
        let want_shot = r.screenshot_requested || (self.frames.is_some_and(|n| self.frames_done + 1 >= n) && self.screenshot.is_some());
        let shot = want_shot.then(|| offscreen(&r.ctx, r.config.format, r.config.width, r.config.height));
        let mut enc = r.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer") });
        if show {
            display.encode(&r.ctx, &mut enc, session.output(), None);
        }
        let mut cmds = r.egui_renderer.update_buffers(&r.ctx.device, &r.ctx.queue, &mut enc, &jobs, &screen);
        let targets: Vec<&wgpu::TextureView> = std::iter::once(&target).chain(shot.as_ref().map(|s| &s.1)).collect();
        for view in targets {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.02, g: 0.05, b: 0.08, a: 1.0 }), store: wgpu::StoreOp::Store } })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            r.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        cmds.push(enc.finish());
        r.ctx.queue.submit(cmds);
        r.window.pre_present_notify();
        r.ctx.queue.present(frame);
        for id in &to_free {
            r.egui_renderer.free_texture(id);
        }
        r.egui_state.handle_platform_output(&r.window, full.platform_output);
        let present_ms = t_present.elapsed().as_secs_f64() * 1e3;
        let cpu = [("gui", gui_ms), ("scene update", update_ms), ("render (record + submit)", render_ms), ("display + egui + present", present_ms)];
        r.profiler.record(r.start.elapsed().as_secs_f64(), &cpu, &passes);

        if let Some((texture, _)) = shot {
            let path = if r.screenshot_requested { PathBuf::from(format!("undersea_{}.png", chrono_stamp(r.start.elapsed().as_secs_f64()))) } else { self.screenshot.clone().expect("checked") };
            r.screenshot_requested = false;
            let bgra = matches!(r.config.format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
            save_screenshot(&r.ctx, &texture, bgra, &path, &self.scene)?;
            r.status = format!("saved {} and {}", path.display(), path.with_extension("toml").display());
            self.log.push(r.status.clone());
        }
        self.frames_done += 1;
        if self.frames.is_some_and(|n| self.frames_done >= n) {
            self.log.push(format!("{} frames in the window at {}×{} internal resolution on {}: {:.2} fps over the last {:.0} s (window opened {:.1} s ago)", self.frames_done, w, h, r.ctx.describe(), r.profiler.fps(), profiler::HISTORY_S, r.start.elapsed().as_secs_f64()));
            self.log.push(format!("last frame: {}{}{}", r.profiler.summary(), if converged { " (converged: the image was not re-rendered)" } else { "" }, if use_preview { " (preview while the view changes)" } else { "" }));
            event_loop.exit();
        }
        Ok(())
    }
}

/// A session with its display pass and the egui texture that shows it.
struct View {
    session: RenderSession,
    display: DisplayPass,
    id: egui::TextureId,
}

impl View {
    /// Makes `slot` render `scene`: in place when the size is the same, else anew. Returns whether it was rebuilt.
    fn ensure(slot: &mut Option<View>, ctx: &Arc<GpuContext>, egui: &mut egui_wgpu::Renderer, scene: &Scene) -> Result<bool, CliError> {
        let (w, h) = (scene.render.width, scene.render.height);
        if let Some(v) = slot {
            if v.session.scene().render.width == w && v.session.scene().render.height == h {
                let before = v.session.history_frames();
                v.session.set_scene(scene).map_err(gpu_error)?;
                // A structural change rebuilds the session inside set_scene.
                return Ok(v.session.history_frames() < before);
            }
        }
        if let Some(old) = slot.take() {
            egui.free_texture(&old.id);
        }
        let mut session = RenderSession::new(ctx.clone(), scene).map_err(gpu_error)?;
        // Light-field solves of later edits run in the background; the image keeps the previous table meanwhile.
        session.set_background_solves(true);
        let display = DisplayPass::new(ctx, w, h).map_err(gpu_error)?;
        let view = display.output().create_view(&Default::default());
        let id = egui.register_native_texture(&ctx.device, &view, wgpu::FilterMode::Linear);
        *slot = Some(View { session, display, id });
        Ok(true)
    }
}

/// Seconds since start as a file-name stamp.
fn chrono_stamp(t: f64) -> String {
    format!("{:010.3}", t).replace('.', "_")
}

/// A texture like the window's, readable: the screenshot target.
fn offscreen(ctx: &GpuContext, format: wgpu::TextureFormat, w: u32, h: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let t = undersea_render::passes::layout::image_2d(&ctx, "screenshot", w, h, format, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC);
    let v = t.create_view(&Default::default());
    (t, v)
}

/// Writes the window image as PNG and the scene as TOML beside it, each whole or not at all.
fn save_screenshot(ctx: &GpuContext, texture: &wgpu::Texture, bgra: bool, path: &Path, scene: &Scene) -> Result<(), CliError> {
    let texels = undersea_render::readback::read_rgba8_texture(ctx, texture).map_err(gpu_error)?;
    let (w, h) = (texture.width(), texture.height());
    let mut img = image::RgbImage::new(w, h);
    for (i, p) in texels.iter().enumerate() {
        let rgb = if bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] };
        img.put_pixel(i as u32 % w, i as u32 / w, image::Rgb(rgb));
    }
    crate::output::write_png(path, &img)?;
    crate::output::write_atomically(&path.with_extension("toml"), |out| Ok(out.write_all(scene.to_toml().as_bytes())?))?;
    Ok(())
}
