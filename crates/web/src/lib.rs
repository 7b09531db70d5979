//! # undersea-web
//!
//! Undersea in a web page: the same scene, optics, world and renderer crates
//! as the native program, on the browser's WebGPU. `web/build.sh` builds this
//! crate for `wasm32-unknown-unknown` and binds it with wasm-bindgen; the page
//! (`web/index.html`, `web/main.js`) owns the canvas, the settings panel and
//! the frame loop, and calls [`Viewer`].
//!
//! What a browser cannot do is not called here: scenes arrive as TOML text
//! (the page fetches them), the light field is solved on the page's thread
//! (no background thread), and nothing waits for the GPU (frames are left on
//! it, pixels come back through a promise). Natively the crate is empty.
#![cfg(target_arch = "wasm32")]

use std::sync::{Arc, Mutex};

use undersea_render::passes::display::DisplayPass;
use undersea_render::passes::present::{self, PresentPass};
use undersea_render::renderer::RenderSession;
use undersea_render::GpuContext;
use undersea_scene::Scene;
use undersea_world::fly_camera::{self, MoveKeys};
use wasm_bindgen::prelude::*;

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// The scene of a scene file's `text` (the default scene when it is empty)
/// with `sets` (`KEY=VALUE`, the CLI's `--set` rule) applied, validated with
/// the CLI's messages.
fn parse(text: &str, sets: &[String]) -> Result<Scene, JsError> {
    let base = if text.trim().is_empty() { Scene::default() } else { undersea_scene::scene::parse_scene_text(text, "scene file").map_err(js_err)? };
    let scene = base.with_sets(sets).map_err(js_err)?;
    refuse_files(&scene)?;
    Ok(scene)
}

/// A page cannot read the files that objects and heightmaps name: say so instead of failing later.
fn refuse_files(scene: &Scene) -> Result<(), JsError> {
    if !scene.objects.is_empty() {
        return Err(JsError::new("objects: the web page cannot read model files yet (use the native `undersea render` or `undersea view`)"));
    }
    if !scene.terrain.heightmap.trim().is_empty() {
        return Err(JsError::new("terrain.heightmap: the web page cannot read heightmap files yet (use the native `undersea render` or `undersea view`)"));
    }
    Ok(())
}

/// Checks a scene file's text and edits without drawing: the validated scene as TOML, or the validator's message.
#[wasm_bindgen]
pub fn check_scene(text: &str, sets: Vec<String>) -> Result<String, JsError> {
    Ok(parse(text, &sets)?.to_toml())
}

/// The renderer on a canvas: a running view (waves moving, temporal
/// accumulation, the FPS camera) or a still of `render.still_frames` frames
/// at the scene's time, the picture `undersea render` writes.
#[wasm_bindgen]
pub struct Viewer {
    ctx: Arc<GpuContext>,
    canvas: web_sys::HtmlCanvasElement,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    session: RenderSession,
    display: DisplayPass,
    present: PresentPass,
    /// The scene as set (its `render.time_s` is the start of the waves' clock).
    scene: Scene,
    still: bool,
    /// The waves' clock stands still (the camera still moves).
    paused: bool,
    /// Frames drawn since the last change (a still stops at `render.still_frames`).
    frames: u32,
    /// Seconds the waves have run in a running view.
    clock_s: f64,
    last_ms: Option<f64>,
    keys: MoveKeys,
    timings: Vec<(&'static str, f64)>,
    /// GPU errors the browser reported outside an error scope, and a lost device (shown in the page).
    gpu_errors: Arc<Mutex<Vec<String>>>,
}

/// Configures the canvas in its first 8-bit non-sRGB format (the display pass's values are sRGB-encoded already).
fn configure(ctx: &GpuContext, surface: &wgpu::Surface<'static>, width: u32, height: u32) -> Result<wgpu::SurfaceConfiguration, JsError> {
    let caps = surface.get_capabilities(&ctx.adapter);
    let format = caps.formats.iter().copied().find(|f| present::presentable(*f)).ok_or_else(|| JsError::new(&format!("the canvas offers {:?}; Bgra8Unorm or Rgba8Unorm is needed", caps.formats)))?;
    let config = wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        color_space: wgpu::SurfaceColorSpace::Auto,
        width,
        height,
        present_mode: wgpu::PresentMode::Fifo,
        desired_maximum_frame_latency: 2,
        alpha_mode: wgpu::CompositeAlphaMode::Opaque,
        view_formats: vec![],
    };
    surface.configure(&ctx.device, &config);
    Ok(config)
}

#[wasm_bindgen]
impl Viewer {
    /// A viewer of the scene file `text` (empty: the default scene) with `sets`
    /// on `canvas`, sized to `render.width` × `render.height`, or with
    /// `fill_width` > 0 to the canvas area `fill_width` × `fill_height` [device
    /// pixels] times `render.viewer_scale` (as the native viewer sizes its
    /// image); `still`: draw a still and stop, as `undersea render` does.
    pub async fn create(canvas: web_sys::HtmlCanvasElement, text: String, sets: Vec<String>, still: bool, fill_width: u32, fill_height: u32) -> Result<Viewer, JsError> {
        let mut scene = parse(&text, &sets)?;
        if fill_width > 0 && fill_height > 0 {
            let s = |v: u32| ((v as f64 * scene.render.viewer_scale).round() as u32).clamp(8, 8192);
            scene = scene.with_sets(&[format!("render.width={}", s(fill_width)), format!("render.height={}", s(fill_height))]).map_err(js_err)?;
        }
        let (w, h) = (scene.render.width, scene.render.height);
        canvas.set_width(w);
        canvas.set_height(h);
        let (ctx, surface) = GpuContext::with_surface(wgpu::SurfaceTarget::Canvas(canvas.clone())).await.map_err(js_err)?;
        let gpu_errors = Arc::new(Mutex::new(Vec::new()));
        let errors = gpu_errors.clone();
        ctx.device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| errors.lock().unwrap_or_else(|p| p.into_inner()).push(format!("GPU error: {e}"))));
        let errors = gpu_errors.clone();
        ctx.device.set_device_lost_callback(move |reason, message| errors.lock().unwrap_or_else(|p| p.into_inner()).push(format!("the GPU device was lost ({reason:?}): {message}")));
        let config = configure(&ctx, &surface, w, h)?;
        let session = RenderSession::new(ctx.clone(), &scene).map_err(js_err)?;
        let display = DisplayPass::new(&ctx, w, h).map_err(js_err)?;
        let present = PresentPass::new(&ctx, config.format).map_err(js_err)?;
        Ok(Viewer { ctx, canvas, surface, config, session, display, present, scene, still, paused: false, frames: 0, clock_s: 0.0, last_ms: None, keys: MoveKeys::default(), timings: Vec::new(), gpu_errors })
    }

    /// The adapter the page got (name and backend).
    pub fn adapter(&self) -> String {
        self.ctx.describe()
    }

    /// Draws one frame at the page's clock `now_ms` (requestAnimationFrame's time);
    /// false when there was nothing to draw (a finished still).
    pub fn frame(&mut self, now_ms: f64) -> Result<bool, JsError> {
        if let Some(e) = self.gpu_errors.lock().unwrap_or_else(|p| p.into_inner()).first() {
            return Err(JsError::new(e));
        }
        let dt_s = self.last_ms.map(|l| ((now_ms - l) / 1000.0).clamp(0.0, 0.25));
        self.last_ms = Some(now_ms);
        if self.still {
            if self.done() {
                return Ok(false);
            }
            if self.frames == 0 {
                self.session.set_scene(&self.scene).map_err(js_err)?;
            }
            self.timings = self.session.advance_still(self.frames).map_err(js_err)?;
        } else {
            let dt = dt_s.unwrap_or(0.0);
            fly_camera::fly(&mut self.scene.camera, &self.keys, dt);
            if !self.paused {
                self.clock_s += dt;
            }
            let mut shown = self.scene.clone();
            shown.render.time_s = self.scene.render.time_s + self.clock_s;
            self.session.set_scene(&shown).map_err(js_err)?;
            self.timings = self.session.advance().map_err(js_err)?;
        }
        self.display.prepare(&self.ctx, &self.scene.render, if self.still { None } else { dt_s });
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.ctx.device, &self.config);
                return Ok(false);
            }
            other => return Err(JsError::new(&format!("the canvas gave no texture to draw into ({other:?})"))),
        };
        let ctx = self.ctx.clone();
        let (display, present, session) = (&self.display, &self.present, &self.session);
        let target = frame.texture.create_view(&Default::default());
        ctx.checked("display", || {
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("page") });
            display.encode(&ctx, &mut enc, session.output(), None);
            present.encode(&ctx, &mut enc, display.output(), &target);
            ctx.queue.submit([enc.finish()]);
        })
        .map_err(js_err)?;
        self.ctx.queue.present(frame);
        self.frames += 1;
        Ok(true)
    }

    /// Frames drawn since the last change of scene or camera.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Whether a still is finished (always false in a running view).
    pub fn done(&self) -> bool {
        self.still && self.frames >= self.scene.render.still_frames
    }

    /// The newest per-pass GPU times as "name ms" lines (empty where the browser grants no timestamp queries).
    pub fn timings(&self) -> String {
        self.timings.iter().map(|(n, ms)| format!("{n} {ms:.2}\n")).collect()
    }

    /// The scene in use, as a scene file (TOML, every key).
    pub fn scene_toml(&self) -> String {
        self.scene.to_toml()
    }

    /// Applies `KEY=VALUE` edits to the scene (the CLI's `--set` rule and validation);
    /// on an error the scene stays as it was and the error is the validator's message.
    pub fn apply(&mut self, sets: Vec<String>) -> Result<(), JsError> {
        let next = self.scene.with_sets(&sets).map_err(js_err)?;
        refuse_files(&next)?;
        self.replace(next)
    }

    /// Replaces the scene by the scene file `text` (a file the user loaded).
    pub fn load(&mut self, text: String) -> Result<(), JsError> {
        let next = parse(&text, &[])?;
        self.replace(next)
    }

    fn replace(&mut self, next: Scene) -> Result<(), JsError> {
        let (w, h) = (next.render.width, next.render.height);
        if (w, h) != (self.config.width, self.config.height) {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            self.config = configure(&self.ctx, &self.surface, w, h)?;
            self.display = DisplayPass::new(&self.ctx, w, h).map_err(js_err)?;
        }
        self.session.set_scene(&next).map_err(js_err)?;
        self.scene = next;
        self.restart();
        Ok(())
    }

    fn restart(&mut self) {
        self.frames = 0;
        self.clock_s = 0.0;
        self.session.reset_history();
    }

    /// A key went down or up (`KeyboardEvent.code`): W A S D move, Space and C rise and sink, Shift is faster.
    /// Returns whether the key is one of the camera's.
    pub fn key(&mut self, code: &str, down: bool) -> bool {
        let k = &mut self.keys;
        let slot = match code {
            "KeyW" | "ArrowUp" => &mut k.forward,
            "KeyS" | "ArrowDown" => &mut k.back,
            "KeyA" | "ArrowLeft" => &mut k.left,
            "KeyD" | "ArrowRight" => &mut k.right,
            "Space" => &mut k.up,
            "KeyC" => &mut k.down,
            "ShiftLeft" | "ShiftRight" => &mut k.fast,
            _ => return false,
        };
        *slot = down;
        if self.still && down {
            // A still restarts from its new camera (the move itself happens in a running view only).
            self.still = false;
        }
        true
    }

    /// Stops or restarts the waves' clock.
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    /// Mouse look by (dx, dy) pixels (right and down positive).
    pub fn look(&mut self, dx: f64, dy: f64) {
        fly_camera::look(&mut self.scene.camera, dx, dy);
        if self.still {
            self.frames = 0;
        }
    }

    /// The picture on the canvas as RGBA rows (a promise of a `Uint8Array`, width × height × 4).
    pub fn pixels(&self) -> Result<js_sys::Promise, JsError> {
        let read = undersea_render::readback::read_rgba8_texture_async(&self.ctx, self.display.output()).map_err(js_err)?;
        Ok(wasm_bindgen_futures::future_to_promise(async move {
            let bytes = read.await.map_err(|e| JsValue::from_str(&e.to_string()))?;
            Ok(js_sys::Uint8Array::from(bytes.as_slice()).into())
        }))
    }

    /// The canvas's size in pixels.
    pub fn width(&self) -> u32 {
        self.config.width
    }

    pub fn height(&self) -> u32 {
        self.config.height
    }
}
