//! # undersea-web
//!
//! Undersea in a web page: the same scene, optics, world and renderer crates
//! as the native program, on the browser's WebGPU. `web/build.sh` builds this
//! crate for `wasm32-unknown-unknown` and binds it with wasm-bindgen; the page
//! (`web/index.html`, `web/main.js`) owns the canvas, the settings panel and
//! the frame loop, and calls [`Viewer`].
//!
//! What a browser cannot do is not called here: scenes arrive as TOML text
//! and the files they read (models, heightmaps) as bytes (the page fetches
//! them and registers them with [`add_file`]; the native loaders read them
//! through `undersea_world::files`), the light field is solved on the page's thread
//! (no background thread: a running view solves a changed scene one band per
//! frame and draws with the previous table meanwhile, a still solves before its
//! first frame), and nothing waits for the GPU (frames are left on it, pixels
//! come back through a promise). Natively the crate is empty.
#![cfg(target_arch = "wasm32")]

use std::sync::{Arc, Mutex};

use undersea_render::passes::display::DisplayPass;
use undersea_render::passes::present::{self, PresentPass};
use undersea_render::renderer::RenderSession;
use undersea_render::GpuContext;
use undersea_scene::Scene;
use undersea_world::viewer::camera::{self as fly_camera, MoveKeys};
use undersea_world::viewer::{internal_size, plots, preview_scene, PREVIEW_BUDGET_MS};
use wasm_bindgen::prelude::*;

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// The scene of a scene file's `text` (the default scene when it is empty),
/// its relative file paths resolved against `folder` (the scene file's folder
/// on the server, as the native program resolves them against the file's
/// folder), with `sets` (`KEY=VALUE`, the CLI's `--set` rule) applied,
/// validated with the CLI's messages. The files it names must have been
/// registered ([`add_file`]): the page fetches them first ([`scene_files`]).
fn parse(text: &str, folder: &str, sets: &[String]) -> Result<Scene, JsError> {
    scene_file(text, folder)?.with_sets(sets).map_err(js_err)
}

/// The scene file `text` (empty: the default scene), its relative paths resolved against `folder`; not validated.
fn scene_file(text: &str, folder: &str) -> Result<Scene, JsError> {
    let mut scene = if text.trim().is_empty() { Scene::default() } else { undersea_scene::scene::parse_scene_text(text, "scene file").map_err(js_err)? };
    scene.resolve_paths(std::path::Path::new(folder));
    Ok(scene)
}

/// The files a scene reads (its heightmap and its objects' model files), as paths.
fn named_files(scene: &Scene) -> Vec<String> {
    let mut files: Vec<String> = scene.objects.iter().map(|o| o.file.clone()).collect();
    if scene.terrain.kind == undersea_scene::scene::TerrainKind::Heightmap && !scene.terrain.heightmap.trim().is_empty() {
        files.push(scene.terrain.heightmap.clone());
    }
    files
}

/// The files that the scene file `text` (relative paths against `folder`) with
/// `sets` reads directly: the page fetches each, registers it with
/// [`add_file`] and asks [`file_references`] what it names in turn.
#[wasm_bindgen]
pub fn scene_files(text: &str, folder: &str, sets: Vec<String>) -> Result<Vec<String>, JsError> {
    Ok(named_files(&parse(text, folder, &sets)?))
}

/// Registers `bytes` as the file at `path` (a path [`scene_files`] or
/// [`file_references`] gave): the loaders read it instead of a file system.
#[wasm_bindgen]
pub fn add_file(path: &str, bytes: Vec<u8>) {
    undersea_world::files::register(std::path::Path::new(path), bytes);
}

/// Whether a file is registered at `path`.
#[wasm_bindgen]
pub fn has_file(path: &str) -> bool {
    undersea_world::files::is_registered(std::path::Path::new(path))
}

/// The files the registered file at `path` names in turn (a .gltf's external
/// buffers, an .obj's MTL files), relative to its folder.
#[wasm_bindgen]
pub fn file_references(path: &str) -> Result<Vec<String>, JsError> {
    let refs = undersea_world::files::references(std::path::Path::new(path)).map_err(|e| JsError::new(&format!("{path}: {e}")))?;
    Ok(refs.iter().map(|p| p.display().to_string()).collect())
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
    /// The scene at full quality, and the cheap preview shown while the view moves on a slow device.
    full: View,
    preview: Option<View>,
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
    /// The page's clock until which a mouse look counts as moving [ms].
    looking_until_ms: f64,
    /// The time of the last full-quality running frame [ms] and the interval between the last two.
    last_full_at_ms: Option<f64>,
    full_frame_ms: f64,
    timings: Vec<(&'static str, f64)>,
    /// Whether `timings` hold a finished still's own timings.
    timings_final: bool,
    /// GPU errors the browser reported outside an error scope, and a lost device (shown in the page).
    gpu_errors: Arc<Mutex<Vec<String>>>,
    /// Which restart the frames belong to, and how many of its frames the GPU has finished
    /// (set by the queue's work-done callbacks: "drawn" means submitted, not shown).
    generation: u64,
    finished: Arc<Mutex<Finished>>,
}

/// Frames of one restart that the GPU has finished.
#[derive(Default)]
struct Finished {
    generation: u64,
    frames: u32,
}

/// Configures the canvas in its first 8-bit non-sRGB format (the display pass's values are sRGB-encoded already).
/// A session with its display pass (tone mapping into an 8-bit image of its size).
struct View {
    session: RenderSession,
    display: DisplayPass,
}

impl View {
    /// `still`: a changed scene is solved before its frame; else a band per frame, drawing
    /// with the previous light field meanwhile (as `undersea view` does on a thread).
    fn new(ctx: &Arc<GpuContext>, scene: &Scene, still: bool) -> Result<Self, JsError> {
        let mut session = RenderSession::new(ctx.clone(), scene).map_err(js_err)?;
        session.set_background_solves(!still);
        Ok(View { session, display: DisplayPass::new(ctx, scene.render.width, scene.render.height).map_err(js_err)? })
    }
}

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
    /// A viewer of the scene file `text` (empty: the default scene; relative
    /// paths against `folder`, its files registered) with `sets`
    /// on `canvas`, sized to `render.width` × `render.height`, or with
    /// `fill_width` > 0 to the canvas area `fill_width` × `fill_height` [device
    /// pixels] times `render.viewer_scale` (as the native viewer sizes its
    /// image); `still`: draw a still and stop, as `undersea render` does.
    pub async fn create(canvas: web_sys::HtmlCanvasElement, text: String, folder: String, sets: Vec<String>, still: bool, fill_width: u32, fill_height: u32) -> Result<Viewer, JsError> {
        let mut scene = parse(&text, &folder, &sets)?;
        if fill_width > 0 && fill_height > 0 {
            let (w, h) = internal_size((fill_width as f32, fill_height as f32), scene.render.viewer_scale);
            scene = scene.with_sets(&[format!("render.width={w}"), format!("render.height={h}")]).map_err(js_err)?;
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
        let full = View::new(&ctx, &scene, still)?;
        let present = PresentPass::new(&ctx, config.format).map_err(js_err)?;
        Ok(Viewer { ctx, canvas, surface, config, full, preview: None, present, scene, still, paused: false, frames: 0, clock_s: 0.0, last_ms: None, keys: MoveKeys::default(), looking_until_ms: 0.0, last_full_at_ms: None, full_frame_ms: 0.0, timings: Vec::new(), timings_final: false, gpu_errors, generation: 0, finished: Arc::new(Mutex::new(Finished::default())) })
    }

    /// The adapter the page got (name, backend) and whether GPU timestamps are on.
    pub fn adapter(&self) -> String {
        format!("{} · GPU timestamps {}", self.ctx.describe(), if self.ctx.timestamps { "on" } else { "not granted" })
    }

    /// Draws one frame at the page's clock `now_ms` (requestAnimationFrame's time);
    /// false when there was nothing to draw (a finished still).
    pub fn frame(&mut self, now_ms: f64) -> Result<bool, JsError> {
        if let Some(e) = self.gpu_errors.lock().unwrap_or_else(|p| p.into_inner()).first() {
            return Err(JsError::new(e));
        }
        let dt_s = self.last_ms.map(|l| ((now_ms - l) / 1000.0).clamp(0.0, 0.25));
        self.last_ms = Some(now_ms);
        if self.done() {
            if !self.timings_final {
                // The still's own timings, once the GPU has answered.
                self.timings = self.full.session.collect_timings().map_err(js_err)?;
                self.timings_final = !self.timings.is_empty();
            }
            return Ok(false);
        }
        // The canvas's texture first: a frame that cannot be shown is not advanced either.
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.ctx.device, &self.config);
                return Ok(false);
            }
            other => return Err(JsError::new(&format!("the canvas gave no texture to draw into ({other:?})"))),
        };
        let mut preview_shown = false;
        if self.still {
            if self.frames == 0 {
                self.full.session.set_scene(&self.scene).map_err(js_err)?;
            }
            self.timings = self.full.session.advance_still(self.frames).map_err(js_err)?;
        } else {
            let dt = dt_s.unwrap_or(0.0);
            fly_camera::fly(&mut self.scene.camera, &self.keys, dt);
            if !self.paused {
                self.clock_s += dt;
            }
            let shown = self.shown();
            // On a device too slow for the full frame, a moving view shows the preview (as `undersea view`).
            let moving = self.keys != MoveKeys::default() || now_ms < self.looking_until_ms;
            // (Not while the full view solves a band per frame: its frames are slow because of the
            // solve, and a new preview would solve its own table at once, the freeze the stepping avoids.)
            preview_shown = shown.render.viewer_preview && moving && self.full_frame_ms > PREVIEW_BUDGET_MS && !self.full.session.solving();
            let view = if preview_shown {
                let p = preview_scene(&shown);
                match &mut self.preview {
                    Some(v) => v.session.set_scene(&p).map_err(js_err)?,
                    None => self.preview = Some(View::new(&self.ctx, &p, false)?),
                }
                self.last_full_at_ms = None;
                self.preview.as_mut().expect("made above")
            } else {
                self.full.session.set_scene(&shown).map_err(js_err)?;
                if let Some(t) = self.last_full_at_ms {
                    self.full_frame_ms = now_ms - t;
                }
                self.last_full_at_ms = Some(now_ms);
                &mut self.full
            };
            self.timings = view.session.advance().map_err(js_err)?;
        }
        let view = if preview_shown { self.preview.as_mut().expect("made above") } else { &mut self.full };
        view.display.prepare(&self.ctx, &self.scene.render, if self.still { None } else { dt_s });
        let view: &View = view;
        let (ctx, present) = (&self.ctx, &self.present);
        let target = frame.texture.create_view(&Default::default());
        ctx.checked("display", || {
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("page") });
            view.display.encode(ctx, &mut enc, view.session.output(), None);
            present.encode(ctx, &mut enc, view.display.output(), &target);
            ctx.queue.submit([enc.finish()]);
        })
        .map_err(js_err)?;
        self.ctx.queue.present(frame);
        self.frames += 1;
        let (finished, generation, index) = (self.finished.clone(), self.generation, self.frames);
        self.ctx.queue.on_submitted_work_done(move || {
            let mut f = finished.lock().unwrap_or_else(|p| p.into_inner());
            if f.generation == generation {
                f.frames = f.frames.max(index);
            }
        });
        Ok(true)
    }

    /// Frames since the last change that the GPU has finished (at most [`Self::frames`]; a
    /// software adapter can be tens of seconds behind the page).
    pub fn finished_frames(&self) -> u32 {
        let f = self.finished.lock().unwrap_or_else(|p| p.into_inner());
        if f.generation == self.generation { f.frames } else { 0 }
    }

    /// Whether a still's GPU work is finished too (the queue's work-done callback of its last
    /// frame has run: its picture is on its way to the screen, its timings to the page).
    pub fn finished(&self) -> bool {
        self.done() && self.finished_frames() >= self.frames
    }

    /// Whether a changed scene's light field is being solved (a band per frame; the
    /// picture uses the previous one meanwhile).
    pub fn solving(&self) -> bool {
        self.full.session.solving()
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

    /// The scene as shown (camera and the waves' time included), as a scene file (TOML, every key).
    pub fn scene_toml(&self) -> String {
        self.shown().to_toml()
    }

    /// The `KEY=VALUE` list that turns the scene file `base_text` (empty: the default scene;
    /// relative paths against `folder`)
    /// into the scene as shown: what a shared URL carries.
    pub fn share_sets(&self, base_text: &str, folder: &str) -> Result<Vec<String>, JsError> {
        let base = scene_file(base_text, folder)?;
        undersea_scene::scene::sets_between(&base, &self.shown()).map_err(|e| JsError::new(&e))
    }

    fn shown(&self) -> Scene {
        let mut s = self.scene.clone();
        s.render.time_s += self.clock_s;
        s
    }

    /// Resizes the image to fill a canvas area of `width` × `height` device pixels
    /// (times `render.viewer_scale`, as at the start).
    pub fn fill(&mut self, width: u32, height: u32) -> Result<(), JsError> {
        let (w, h) = internal_size((width as f32, height as f32), self.scene.render.viewer_scale);
        if (w, h) == (self.config.width, self.config.height) {
            return Ok(());
        }
        self.apply(vec![format!("render.width={w}"), format!("render.height={h}")])
    }

    /// Releases every camera key (the page lost the focus).
    pub fn release_keys(&mut self) {
        self.keys = MoveKeys::default();
    }

    /// Applies `KEY=VALUE` edits to the scene (the CLI's `--set` rule and validation);
    /// on an error the scene stays as it was and the error is the validator's message.
    pub fn apply(&mut self, sets: Vec<String>) -> Result<(), JsError> {
        let next = self.scene.with_sets(&sets).map_err(js_err)?;
        self.replace(next)
    }

    /// Replaces the scene by the scene file `text` (a file the user loaded; relative paths
    /// against `folder`, its files registered).
    pub fn load(&mut self, text: String, folder: String) -> Result<(), JsError> {
        let next = parse(&text, &folder, &[])?;
        self.replace(next)
    }

    fn replace(&mut self, mut next: Scene) -> Result<(), JsError> {
        // The waves go on from where they were; errors of the previous scene are forgotten.
        next.render.time_s += if next.render.time_s == self.scene.render.time_s { self.clock_s } else { 0.0 };
        self.gpu_errors.lock().unwrap_or_else(|p| p.into_inner()).retain(|e| e.starts_with("the GPU device was lost"));
        let (w, h) = (next.render.width, next.render.height);
        if (w, h) != (self.config.width, self.config.height) {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            self.config = configure(&self.ctx, &self.surface, w, h)?;
            self.full.display = DisplayPass::new(&self.ctx, w, h).map_err(js_err)?;
        }
        self.full.session.set_scene(&next).map_err(js_err)?;
        self.preview = None;
        self.last_full_at_ms = None;
        self.scene = next;
        self.restart();
        Ok(())
    }

    fn restart(&mut self) {
        self.frames = 0;
        self.generation += 1;
        *self.finished.lock().unwrap_or_else(|p| p.into_inner()) = Finished { generation: self.generation, frames: 0 };
        self.timings_final = false;
        self.clock_s = 0.0;
        self.full.session.reset_history();
    }

    /// A key went down or up (`KeyboardEvent.code`): W A S D (or the arrows) move, Space and C
    /// rise and sink, Shift is faster; in a still nothing moves. Returns whether the key is one of the camera's.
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
        // A still does not fly (drag to look restarts it at the new view).
        if !self.still {
            *slot = down;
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
        self.looking_until_ms = self.last_ms.unwrap_or(0.0) + 250.0;
        if self.still {
            self.restart();
        }
    }

    /// The picture on the canvas as RGBA rows (a promise of a `Uint8Array`, width × height × 4).
    pub fn pixels(&self) -> Result<js_sys::Promise, JsError> {
        let read = undersea_render::readback::read_rgba8_texture_async(&self.ctx, self.full.display.output()).map_err(js_err)?;
        Ok(wasm_bindgen_futures::future_to_promise(async move {
            let bytes = read.await.map_err(|e| JsValue::from_str(&e.to_string()))?;
            Ok(js_sys::Uint8Array::from(bytes.as_slice()).into())
        }))
    }

    /// The water-column plots (the scene's optics and its solved light field) as a JSON
    /// array of `{title, x_label, series: [{name, rgb, points}]}`; an invalid optics model is an error.
    pub fn plots(&self) -> Result<String, JsError> {
        let mut all = plots::water_column(&self.scene).map_err(|e| JsError::new(&e))?;
        let t = self.full.session.light_field();
        all.extend(plots::light_field(&t.irradiance, t.band_count, t.depth_count, t.depth_step_m));
        Ok(format!("[{}]", all.iter().map(|p| p.to_json()).collect::<Vec<_>>().join(",")))
    }

    /// Whether the last frame was the preview (the view moving on a slow device).
    pub fn previewing(&self) -> bool {
        self.preview.is_some() && self.last_full_at_ms.is_none() && !self.still
    }

    /// The canvas's size in pixels.
    pub fn width(&self) -> u32 {
        self.config.width
    }

    pub fn height(&self) -> u32 {
        self.config.height
    }
}
