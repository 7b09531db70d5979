//! `undersea._undersea`: the Python module (PyO3, abi3). Everything here
//! forwards to the crates the CLI uses — the scene tree and its `--set` rule,
//! the GPU render session, the ground-truth channels, the optics, the ocean,
//! the reference path tracer and the batch runner — so that a Python call and
//! the same CLI command give the same numbers (python/tests check it bit for
//! bit). The package around it is python/undersea/ (docs/python.md).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use undersea::aov::Aov;
use undersea::cli::CliError;
use undersea_render::renderer::{RenderOutput, RenderSession};
use undersea_render::{GpuContext, GpuError};
use undersea_scene::Scene as SceneTree;

// ---------------------------------------------------------------- errors

/// A CLI error as Python sees it: the CLI's usage errors (exit 2: a bad key,
/// value, file) are `ValueError` with the CLI's message, the rest `RuntimeError`.
fn cli_err(e: CliError) -> PyErr {
    let msg = e.to_string().replace('\n', " ");
    match e {
        CliError::Usage(_) => PyValueError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// A GPU error: no adapter or device is a `RuntimeError` that says how to get
/// one; a setting the device cannot do is a `ValueError` naming the setting.
fn gpu_err(e: GpuError) -> PyErr {
    match e {
        GpuError::Unsupported { field, message } => PyValueError::new_err(format!("{field}: {message}")),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

fn scene_err(e: undersea_scene::SceneError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

// ---------------------------------------------------------------- TOML <-> Python

/// A Python value as a TOML value (the `--set` VALUE): bool, int, float, str,
/// and lists, tuples and dicts of them.
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        return Ok(toml::Value::Array(v.try_iter()?.map(|x| to_toml(&x?)).collect::<PyResult<_>>()?));
    }
    // numpy scalars and arrays, and anything else with .tolist() or float().
    if let Ok(list) = v.call_method0("tolist") {
        if !list.is(v) {
            return to_toml(&list);
        }
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(PyTypeError::new_err(format!("cannot use a {} as a scene value (bool, int, float, str, or lists and dicts of them)", v.get_type().name()?)))
}

fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => PyList::new(py, a.iter().map(|x| to_py(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_any(),
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The CLI's `KEY=VALUE` for a Python value.
fn assignment(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(format!("{key}={}", to_toml(value)?))
}

// ---------------------------------------------------------------- Scene

/// A scene: the one settings tree of the scene files, the CLI's `--set`, the
/// viewer's panel and this package (every key: `undersea scene --print-default`).
///
/// >>> s = Scene.default()
/// >>> s.set("water.optics.chl_mg_m3", 0.5)   # validated: ValueError names the key and range
/// >>> s["sun.zenith_deg"]
/// 35.0
#[pyclass(module = "undersea", from_py_object)]
#[derive(Clone)]
struct Scene {
    tree: SceneTree,
}

#[pymethods]
impl Scene {
    /// The built-in default scene (what `undersea render` renders without --scene).
    #[new]
    fn new() -> Self {
        Self { tree: SceneTree::default() }
    }

    /// The built-in default scene.
    #[staticmethod]
    fn default() -> Self {
        Self::new()
    }

    /// A scene file (TOML; absent keys keep their defaults), then each of `set`
    /// ("KEY=VALUE" strings, the CLI's --set) in order; validated.
    #[staticmethod]
    #[pyo3(signature = (path, set = None))]
    fn load(path: PathBuf, set: Option<Vec<String>>) -> PyResult<Self> {
        let tree = undersea_scene::load_scene(Some(&path), &set.unwrap_or_default()).map_err(scene_err)?;
        Ok(Self { tree })
    }

    /// A scene from TOML text (as a scene file); validated.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let tree: SceneTree = toml::from_str(text).map_err(|e| PyValueError::new_err(format!("scene TOML: {}", e.to_string().replace('\n', " "))))?;
        let tree = tree.with_sets(&[]).map_err(scene_err)?;
        Ok(Self { tree })
    }

    /// Sets one key (a dotted path, as the CLI's --set KEY=VALUE) and validates
    /// the scene; on a bad key or value the scene is unchanged and ValueError
    /// says what is allowed.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.tree = self.tree.with_sets(&[assignment(key, value)?]).map_err(scene_err)?;
        Ok(())
    }

    /// Sets several keys at once ({key: value}), validated together.
    fn update(&mut self, values: &Bound<'_, PyDict>) -> PyResult<()> {
        let sets = values.iter().map(|(k, v)| assignment(&k.extract::<String>()?, &v)).collect::<PyResult<Vec<_>>>()?;
        self.tree = self.tree.with_sets(&sets).map_err(scene_err)?;
        Ok(())
    }

    /// A copy with `values` set ({key: value}); this scene is unchanged.
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut s = self.clone();
        s.update(values)?;
        Ok(s)
    }

    /// The value at a dotted key (a number, string, bool, list, or a dict for a section).
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let root = toml::Value::try_from(&self.tree).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let mut v = &root;
        for part in key.split('.') {
            v = match v {
                toml::Value::Table(t) => t.get(part),
                toml::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get(i)),
                _ => None,
            }
            .ok_or_else(|| {
                let known = match v {
                    toml::Value::Table(t) => t.keys().cloned().collect::<Vec<_>>().join(", "),
                    toml::Value::Array(a) => format!("indices 0 to {}", a.len().saturating_sub(1)),
                    _ => "nothing: it is a value".into(),
                };
                PyKeyError::new_err(format!("{key}: no key '{part}' here (there is {known})"))
            })?;
        }
        to_py(py, v)
    }

    fn __setitem__(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set(key, value)
    }

    /// The whole scene as TOML (every key; a scene file).
    fn to_toml(&self) -> String {
        self.tree.to_toml()
    }

    /// The whole scene as nested dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &toml::Value::try_from(&self.tree).map_err(|e| PyRuntimeError::new_err(e.to_string()))?)
    }

    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.tree == other.tree
    }

    fn __repr__(&self) -> String {
        let t = &self.tree;
        format!(
            "Scene({}x{}, camera at {:?} m yaw {} deg pitch {} deg, sun zenith {} deg, water {})",
            t.render.width,
            t.render.height,
            t.camera.position_m,
            t.camera.yaw_deg,
            t.camera.pitch_deg,
            t.sun.zenith_deg,
            match (&t.water.optics.preset, t.water.optics.chl_mg_m3) {
                (Some(p), _) => format!("preset {p}"),
                (None, Some(c)) => format!("chlorophyll {c} mg/m^3"),
                (None, None) => "default".into(),
            }
        )
    }

    /// Pickling: the scene's TOML.
    fn __getstate__(&self) -> String {
        self.to_toml()
    }

    fn __setstate__(&mut self, state: &str) -> PyResult<()> {
        self.tree = Self::from_toml(state)?.tree;
        Ok(())
    }
}

// ---------------------------------------------------------------- arrays

fn array_f32<'py>(py: Python<'py>, data: Vec<f32>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any())
}

fn array_u32<'py>(py: Python<'py>, data: Vec<u32>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any())
}

fn array_u8<'py>(py: Python<'py>, data: Vec<u8>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any())
}

fn array_f64<'py>(py: Python<'py>, data: Vec<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, data).into_any()
}

fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

// ---------------------------------------------------------------- Frame

/// One rendered image and its ground truth.
///
/// - `xyz`: linear CIE XYZ, float32 [H, W, 3], W/(m²·sr) (×683 = cd/m²): the
///   array the CLI writes with `--xyz FILE.npy`;
/// - `srgb`: uint8 [H, W, 3] through the scene's exposure and display
///   transform: the CLI's PNG;
/// - `aov`: {name: array} of the channels asked for (float32; [H, W] for
///   depth, range, segmentation, [H, W, 3] for normal, transmission,
///   backscatter, clean): the CLI's `--aov-dir` files `<name>.npy`;
/// - `camera`: the content of `camera.json` (intrinsics, extrinsics, the
///   channels, segmentation ids, the full scene) as a dict;
/// - `pass_ms`: GPU time per render pass [ms] (empty without timestamp queries).
#[pyclass(module = "undersea", frozen)]
struct Frame {
    #[pyo3(get)]
    xyz: Py<PyAny>,
    #[pyo3(get)]
    srgb: Py<PyAny>,
    #[pyo3(get)]
    aov: Py<PyAny>,
    #[pyo3(get)]
    camera: Py<PyAny>,
    #[pyo3(get)]
    pass_ms: Py<PyAny>,
    #[pyo3(get)]
    width: u32,
    #[pyo3(get)]
    height: u32,
    /// The scene it was rendered from (camera at its pose).
    #[pyo3(get)]
    scene: Py<Scene>,
    /// What to write with `save`: the image and the channels.
    output: RenderOutput,
    channels: Vec<undersea::aov::Channel>,
    /// The objects as the image sees them (camera.json's `objects`).
    objects: Vec<undersea::aov::ObjectDoc>,
    camera_json: String,
}

impl Frame {
    fn build(py: Python<'_>, scene: &SceneTree, out: RenderOutput, channels: Vec<undersea::aov::Channel>, objects: Vec<undersea::aov::ObjectDoc>) -> PyResult<Frame> {
        let (w, h) = (out.width as usize, out.height as usize);
        let camera_json = undersea::aov::camera_json(scene, &objects, &channels, undersea::aov::AovFormat::Npy).map_err(cli_err)?;
        let display = undersea_world::tonemap::Display::for_image(&scene.render, &out.xyz);
        let srgb: Vec<u8> = undersea_world::tonemap::xyz_to_srgb8(&out.xyz, &display).into_iter().flatten().collect();
        let aov = PyDict::new(py);
        for c in &channels {
            if c.integer {
                aov.set_item(c.aov.name(), array_u32(py, c.data.iter().map(|&v| v as u32).collect(), &c.shape)?)?;
            } else {
                aov.set_item(c.aov.name(), array_f32(py, c.data.clone(), &c.shape)?)?;
            }
        }
        let pass_ms = PyDict::new(py);
        for (name, ms) in &out.pass_ms {
            pass_ms.set_item(*name, *ms)?;
        }
        Ok(Frame {
            xyz: array_f32(py, out.xyz.iter().flatten().copied().collect(), &[h, w, 3])?.unbind(),
            srgb: array_u8(py, srgb, &[h, w, 3])?.unbind(),
            aov: aov.into_any().unbind(),
            camera: json_to_py(py, &camera_json)?.unbind(),
            pass_ms: pass_ms.into_any().unbind(),
            width: out.width,
            height: out.height,
            scene: Py::new(py, Scene { tree: scene.clone() })?,
            channels,
            objects,
            camera_json,
            output: out,
        })
    }
}

#[pymethods]
impl Frame {
    /// Writes the frame as the CLI does: `<stem>.png` (sRGB), the linear XYZ
    /// image and, when there are channels, `<stem>-aov/` with a file per
    /// channel and camera.json. `format` is "npy" (`<stem>.npy`, `.npy`
    /// channels: the CLI's default) or "exr" (`<stem>.exr` and `.exr`
    /// channels: the CLI's `--xyz FILE.exr --aov-format exr`). Every file
    /// appears whole or not at all.
    #[pyo3(signature = (folder, stem, format = "npy"))]
    fn save(&self, py: Python<'_>, folder: PathBuf, stem: &str, format: &str) -> PyResult<()> {
        let format = undersea::aov::AovFormat::parse(format).map_err(|e| PyValueError::new_err(format!("format: {e}")))?;
        py.detach(|| -> Result<(), CliError> {
            std::fs::create_dir_all(&folder).map_err(|e| CliError::Usage(format!("folder: cannot create {}: {e}", folder.display())))?;
            let scene = &self.scene_tree();
            undersea::render_cmd::write_png(&folder.join(format!("{stem}.png")), &self.output, &scene.render)?;
            undersea::exr_io::write_xyz(&folder.join(format!("{stem}.{}", format.extension())), self.output.width, self.output.height, &self.output.xyz)?;
            if !self.channels.is_empty() {
                let dir = folder.join(format!("{stem}-aov"));
                std::fs::create_dir_all(&dir).map_err(|e| CliError::Usage(format!("folder: cannot create {}: {e}", dir.display())))?;
                for c in &self.channels {
                    undersea::output::write_atomically(&dir.join(undersea::aov::file_name(c.aov, format)), |wr| format.write_channel(wr, c))?;
                }
                let camera_json = match format {
                    undersea::aov::AovFormat::Npy => self.camera_json.clone(),
                    _ => undersea::aov::camera_json(scene, &self.objects, &self.channels, format)?,
                };
                undersea::output::write_atomically(&dir.join("camera.json"), |wr| Ok(wr.write_all(camera_json.as_bytes())?))?;
            }
            Ok(())
        })
        .map_err(cli_err)
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.channels.iter().map(|c| c.aov.name()).collect();
        format!("Frame({}x{}, aov=[{}])", self.width, self.height, names.join(", "))
    }
}

impl Frame {
    fn scene_tree(&self) -> SceneTree {
        Python::attach(|py| self.scene.borrow(py).tree.clone())
    }
}

// ---------------------------------------------------------------- Renderer

/// The GPU renderer: one device and one render session kept across calls (the
/// passes, the optics and light-field tables, the caustic maps, the temporal
/// history). A call whose scene differs from the last one only in the camera,
/// the wave time or the exposure renders in place, so a trajectory of many
/// poses builds nothing again; any other change rebuilds only what it touches.
///
/// Raises RuntimeError when the machine has no GPU adapter (on Debian/Ubuntu,
/// `apt-get install mesa-vulkan-drivers` gives a software one).
#[pyclass(module = "undersea")]
struct Renderer {
    ctx: Arc<GpuContext>,
    session: Mutex<Option<RenderSession>>,
}

/// The scene of a render call: `camera` ({key: value} of camera.*, or a Pose
/// dict with position_m, yaw_deg, pitch_deg) and `time_s` on top of `scene`;
/// a camera path in the scene puts the camera on it at the wave time (as the CLI).
fn call_scene(scene: &Scene, camera: Option<&Bound<'_, PyDict>>, time_s: Option<f64>) -> PyResult<SceneTree> {
    let mut sets = Vec::new();
    if let Some(t) = time_s {
        sets.push(format!("render.time_s={}", toml::Value::Float(t)));
    }
    if let Some(c) = camera {
        for (k, v) in c.iter() {
            let k: String = k.extract()?;
            sets.push(assignment(&format!("camera.{k}"), &v)?);
        }
    }
    let mut tree = scene.tree.with_sets(&sets).map_err(scene_err)?;
    tree.camera = tree.camera.at(tree.render.time_s);
    Ok(tree)
}

#[pymethods]
impl Renderer {
    /// Opens the GPU (headless). RuntimeError if there is none.
    #[new]
    fn new(py: Python<'_>) -> PyResult<Self> {
        let ctx = py.detach(|| pollster::block_on(GpuContext::new_headless())).map_err(gpu_err)?;
        Ok(Self { ctx, session: Mutex::new(None) })
    }

    /// The adapter: name, backend, device type.
    #[getter]
    fn adapter(&self) -> String {
        self.ctx.describe()
    }

    /// Renders `scene` and returns a Frame.
    ///
    /// - `aov`: ground-truth channels to return, any of "depth", "range",
    ///   "normal", "segmentation", "transmission", "backscatter", "clean";
    /// - `camera`: camera keys for this call, e.g. {"position_m": [0, -5, 0],
    ///   "yaw_deg": 90, "pitch_deg": -30}: a new pose without a rebuild;
    /// - `time_s`: the wave time [s] for this call (render.time_s);
    /// - `still`: True (default) renders a still, a new history of
    ///   render.still_frames frames — the same image as `undersea render`, bit
    ///   for bit; False renders the next frame of a running view (history
    ///   render.temporal_frames, reprojected from the previous call's frame) —
    ///   what `undersea video` renders per frame, the cheap way along a trajectory.
    ///
    /// The GIL is released while the GPU works.
    #[pyo3(signature = (scene, aov = None, camera = None, time_s = None, still = true))]
    fn render(&self, py: Python<'_>, scene: &Scene, aov: Option<Vec<String>>, camera: Option<&Bound<'_, PyDict>>, time_s: Option<f64>, still: bool) -> PyResult<Frame> {
        let tree = call_scene(scene, camera, time_s)?;
        let aovs = match aov {
            Some(list) if !list.is_empty() => Aov::parse_list(&list.join(",")).map_err(|e| PyValueError::new_err(e.to_string().replacen("--aov", "aov", 1)))?,
            _ => Vec::new(),
        };
        let (out, channels, objects) = py
            .detach(|| -> Result<_, PyErr> {
                let mut guard = self.session.lock().map_err(|_| PyRuntimeError::new_err("the renderer failed in an earlier call"))?;
                let session = match guard.as_mut() {
                    Some(s) => {
                        s.set_scene(&tree).map_err(gpu_err)?;
                        s
                    }
                    None => guard.insert(RenderSession::new(self.ctx.clone(), &tree).map_err(gpu_err)?),
                };
                let out = if still { session.render_still() } else { session.render() }.map_err(gpu_err)?;
                let (channels, objects) = if aovs.is_empty() {
                    (Vec::new(), Vec::new())
                } else {
                    let points = session.read_world_points().map_err(gpu_err)?;
                    let formation = session.read_image_formation().map_err(gpu_err)?;
                    let g = undersea::aov::geometry(&tree, session.world(), &points, &formation).map_err(cli_err)?;
                    (undersea::aov::channels(&tree, &g, &formation, &aovs), g.objects)
                };
                Ok((out, channels, objects))
            })?;
        Frame::build(py, &tree, out, channels, objects)
    }

    /// What the last scene change rebuilt and what it took over: [(item, ms, reused)].
    fn last_rebuild(&self) -> PyResult<Vec<(String, f64, bool)>> {
        let guard = self.session.lock().map_err(|_| PyRuntimeError::new_err("the renderer failed in an earlier call"))?;
        Ok(guard.as_ref().map(|s| s.last_rebuild().iter().map(|r| (r.item.to_string(), r.ms, r.reused)).collect()).unwrap_or_default())
    }

    /// Forgets the temporal history (the next `still=False` frame starts anew).
    fn reset_history(&self) -> PyResult<()> {
        let mut guard = self.session.lock().map_err(|_| PyRuntimeError::new_err("the renderer failed in an earlier call"))?;
        if let Some(s) = guard.as_mut() {
            s.reset_history();
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Renderer({})", self.ctx.describe())
    }
}

// ---------------------------------------------------------------- long calls

/// Runs `work` on a thread while this one waits with the GIL released, checking
/// for Ctrl-C every 50 ms; on Ctrl-C sets `stop` (for work that can stop early)
/// and raises KeyboardInterrupt.
fn interruptible<T: Send + 'static>(py: Python<'_>, stop: Arc<AtomicBool>, work: impl FnOnce() -> T + Send + 'static) -> PyResult<T> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut rx = Some(rx);
    loop {
        let waiting = rx.take().expect("the receiver is put back after each wait");
        let (got, back) = py.detach(move || (waiting.recv_timeout(Duration::from_millis(50)), waiting));
        rx = Some(back);
        match got {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::SeqCst);
                    return Err(e);
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return Err(PyRuntimeError::new_err("the worker thread failed")),
        }
    }
}

/// The reference: the spectral path tracer of the same world on the CPU (the
/// CLI's `undersea reference`), as a Frame (no channels).
///
/// `spp`: samples per pixel (1 to 10^6); `seed`: same seed, same image;
/// `max_events`: most scattering or floor events per path (default unlimited);
/// `photons`: photons of the light tracer under waves (default 4 per pixel sample).
/// Ctrl-C returns at once; the tracer has no cancellation yet, so its threads run on in the background until the image would be done (the result is dropped).
#[pyfunction]
#[pyo3(signature = (scene, spp, seed = 1, max_events = None, photons = None, camera = None, time_s = None))]
fn reference(py: Python<'_>, scene: &Scene, spp: u32, seed: u64, max_events: Option<u32>, photons: Option<u64>, camera: Option<&Bound<'_, PyDict>>, time_s: Option<f64>) -> PyResult<Frame> {
    if !(1..=1_000_000).contains(&spp) {
        return Err(PyValueError::new_err(format!("spp: {spp} is outside the allowed range 1 to 1000000")));
    }
    let max = undersea_reference::tracer::MAX_BOUNCES;
    if let Some(n) = max_events {
        if !(1..=max).contains(&n) {
            return Err(PyValueError::new_err(format!("max_events: {n} is outside the allowed range 1 to {max}")));
        }
    }
    if let Some(n) = photons {
        if !(1..=100_000_000_000).contains(&n) {
            return Err(PyValueError::new_err(format!("photons: {n} is outside the allowed range 1 to 100000000000")));
        }
    }
    let tree = call_scene(scene, camera, time_s)?;
    let opts = undersea_reference::Options { spp, seed, max_events: max_events.unwrap_or(max), photons, light_trace_flat: false, light_trace_all: false };
    let t = tree.clone();
    let img = interruptible(py, Arc::new(AtomicBool::new(false)), move || undersea_reference::Reference::render_options(&t, &opts, &|_| {}, &|_| {}).map_err(|e| e.to_string()))?.map_err(PyValueError::new_err)?;
    let out = RenderOutput { width: img.width, height: img.height, xyz: img.xyz, pass_ms: Vec::new() };
    Frame::build(py, &tree, out, Vec::new(), Vec::new())
}

/// Renders a sweep file into a dataset folder (the CLI's `undersea batch`):
/// `shard=(i, n)` renders the items with index mod n = i − 1 into
/// manifest-i-of-n.jsonl. Finished items are skipped, so a rerun resumes.
/// Ctrl-C stops after the item being rendered (its files complete).
/// `coco="FILE.json"` then writes COCO instance annotations of the folder
/// (the CLI's `--coco`). Returns the summary lines the CLI prints.
#[pyfunction]
#[pyo3(signature = (sweep, out, shard = None, coco = None))]
fn batch(py: Python<'_>, sweep: PathBuf, out: PathBuf, shard: Option<(usize, usize)>, coco: Option<PathBuf>) -> PyResult<String> {
    let args = undersea::batch_cmd::BatchArgs { sweep, out, shard: shard.map(|(i, n)| format!("{i}/{n}")), coco };
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let result = interruptible(py, stop, move || {
        let mut text = Vec::new();
        undersea::batch_cmd::run_until(&args, &mut text, &|| flag.load(Ordering::SeqCst)).map(|()| String::from_utf8_lossy(&text).trim().to_string())
    })?;
    result.map_err(cli_err)
}

// ---------------------------------------------------------------- optics, ocean

/// The water's inherent optical properties at `depth_m` for the scene's
/// water.optics, per wavelength: a dict of float64 arrays `wavelength_nm`,
/// `a`, `b`, `bb`, `c`, `kd` (K_d for the scene's sun zenith), `a_water`,
/// `a_phytoplankton`, `a_cdom` [1/m] (the CLI's `undersea optics --json`).
#[pyfunction]
#[pyo3(signature = (scene = None, depth_m = 0.0, wavelengths_nm = None))]
fn optics<'py>(py: Python<'py>, scene: Option<&Scene>, depth_m: f64, wavelengths_nm: Option<Vec<f64>>) -> PyResult<Bound<'py, PyDict>> {
    let tree = scene.map(|s| s.tree.clone()).unwrap_or_default();
    let field = |e: undersea_optics::OpticsError| PyValueError::new_err(format!("water.optics.{e}"));
    let water = tree.water.optics.water().map_err(field)?;
    let depth_m = undersea_optics::limits::DEPTH_M.check("depth_m", depth_m).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let wl = match wavelengths_nm {
        Some(v) => v,
        None => undersea::wavelengths::parse("400:700:10").map_err(|e| PyValueError::new_err(e.to_string()))?,
    };
    let names = ["a", "b", "bb", "c", "kd", "a_water", "a_phytoplankton", "a_cdom"];
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(wl.len()); names.len()];
    for &l in &wl {
        let i = water.iops(l, depth_m).map_err(|e| PyValueError::new_err(format!("wavelengths_nm: {e}")))?;
        for (c, v) in cols.iter_mut().zip([i.a_per_m(), i.b_per_m(), i.bb_per_m(), i.c_per_m(), i.kd_per_m(tree.sun.zenith_deg), i.a_water_per_m, i.a_phytoplankton_per_m, i.a_cdom_per_m]) {
            c.push(v);
        }
    }
    let d = PyDict::new(py);
    d.set_item("wavelength_nm", array_f64(py, wl))?;
    for (n, c) in names.iter().zip(cols) {
        d.set_item(*n, array_f64(py, c))?;
    }
    Ok(d)
}

/// The ocean surface of the scene (water.surface) at wave time `time_s`, one
/// dict per cascade (largest first): `patch_m`, and float32 [N, N] arrays
/// `height_m`, `disp_x_m`, `disp_z_m` (the choppy displacement), `jacobian`,
/// and `normal` [N, N, 3]; row j, column i is the point (i, j)·patch_m/N.
/// An empty list for a flat sea (wind 0).
#[pyfunction]
#[pyo3(signature = (scene = None, time_s = 0.0))]
fn ocean<'py>(py: Python<'py>, scene: Option<&Scene>, time_s: f64) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let tree = scene.map(|s| s.tree.clone()).unwrap_or_default();
    if !time_s.is_finite() {
        return Err(PyValueError::new_err(format!("time_s: {time_s} is not a finite number of seconds")));
    }
    if tree.water.surface.wind_mps <= 0.0 {
        return Ok(Vec::new());
    }
    let state = py.detach(|| tree.water.surface.ocean().map(|o| o.update(time_s))).map_err(|e| PyValueError::new_err(e.to_string()))?;
    state
        .fields
        .into_iter()
        .map(|f| {
            let n = f.n;
            let d = PyDict::new(py);
            d.set_item("patch_m", f.patch_m)?;
            d.set_item("height_m", array_f32(py, f.height_m, &[n, n])?)?;
            d.set_item("disp_x_m", array_f32(py, f.disp_x_m, &[n, n])?)?;
            d.set_item("disp_z_m", array_f32(py, f.disp_z_m, &[n, n])?)?;
            d.set_item("jacobian", array_f32(py, f.jacobian, &[n, n])?)?;
            d.set_item("normal", array_f32(py, f.normal.into_iter().flatten().collect(), &[n, n, 3])?)?;
            Ok(d)
        })
        .collect()
}

/// The default scene, every key commented (`undersea scene --print-default`).
#[pyfunction]
fn default_scene_toml() -> String {
    undersea_scene::doc::commented_default()
}

#[pymodule]
fn _undersea(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_class::<Frame>()?;
    m.add_class::<Renderer>()?;
    m.add_function(wrap_pyfunction!(reference, m)?)?;
    m.add_function(wrap_pyfunction!(batch, m)?)?;
    m.add_function(wrap_pyfunction!(optics, m)?)?;
    m.add_function(wrap_pyfunction!(ocean, m)?)?;
    m.add_function(wrap_pyfunction!(default_scene_toml, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
