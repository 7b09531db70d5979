// Undersea's web page: the canvas, the settings panel and the frame loop.
// The renderer is the Rust crate undersea-web (pkg/, made by build.sh); this
// file only reads the URL, forwards input and shows what the renderer says.
// window.undersea is the page's state for people and tests:
//   { ready, frames, done, finishedFrames, finished, error, firstFrameMs, firstShownMs, adapter, viewer }
// (frames and done count what the page has submitted; finishedFrames and finished what the GPU has
// done: a software adapter runs tens of seconds behind. firstFrameMs: the first frame submitted,
// firstShownMs: the first finished, both on performance.now()'s clock from navigation start).

const state = (window.undersea = { ready: false, frames: 0, done: false, finishedFrames: 0, finished: false, error: null, firstFrameMs: null, firstShownMs: null, adapter: null, viewer: null });
const $ = (id) => document.getElementById(id);
const canvas = $('view');

function showMessage(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = false;
  $('panel').hidden = true;
}

function showError(e) {
  const text = e instanceof Error ? e.message : String(e);
  $('error').textContent = text;
  return text;
}

const NO_WEBGPU = `This page needs WebGPU, and this browser does not offer it.

Undersea renders with compute shaders on the GPU through WebGPU. It runs in:
  • Chrome and Edge 113 or newer (Windows, macOS, ChromeOS, Android; on Linux start Chrome with --enable-unsafe-webgpu, and --enable-features=Vulkan where needed)
  • Safari 26 or newer (macOS, iOS, iPadOS)
  • Firefox 141 or newer on Windows (elsewhere: dom.webgpu.enabled in about:config, Nightly)

Without a GPU at all, Chromium can use its software device: --enable-unsafe-webgpu --enable-unsafe-swiftshader --use-webgpu-adapter=swiftshader.
The native program (undersea render / undersea view) needs none of this.`;

// The water-column plots (the data and its units come from the renderer: viewer.plots()).
function drawPlots(viewer) {
  const box = $('plots');
  box.textContent = '';
  let plots;
  try {
    plots = JSON.parse(viewer.plots());
  } catch (e) {
    box.textContent = e instanceof Error ? e.message : String(e);
    return;
  }
  for (const p of plots) {
    const title = document.createElement('div');
    title.textContent = p.title;
    const c = document.createElement('canvas');
    [c.width, c.height] = [300, 120];
    c.className = 'plot';
    const g = c.getContext('2d');
    const pts = p.series.flatMap((s) => s.points).filter(([x, y]) => x !== null && y !== null);
    g.strokeStyle = '#888';
    g.strokeRect(0.5, 0.5, c.width - 1, c.height - 1);
    if (pts.length) {
      const xs = pts.map((q) => q[0]), ys = pts.map((q) => q[1]);
      const [x0, x1] = [Math.min(...xs), Math.max(...xs)];
      let [y0, y1] = [Math.min(0, ...ys), Math.max(...ys)];
      if (!(y1 > y0)) [y0, y1] = [0, Math.max(y0, 1e-9)];
      y1 += 0.05 * (y1 - y0); // headroom: a flat line stays off the frame
      const sx = (x) => ((x - x0) / Math.max(x1 - x0, 1e-12)) * c.width;
      const sy = (y) => (1 - (y - y0) / (y1 - y0)) * c.height;
      for (const s of p.series) {
        g.strokeStyle = `rgb(${s.rgb.join(',')})`;
        g.lineWidth = 1.5;
        g.beginPath();
        s.points.forEach(([x, y], i) => (i ? g.lineTo(sx(x), sy(y)) : g.moveTo(sx(x), sy(y))));
        g.stroke();
      }
      g.fillStyle = '#aaa';
      g.font = '10px monospace';
      g.fillText(x0.toFixed(0), 2, c.height - 3);
      const right = `${x1.toFixed(0)} ${p.x_label}`;
      g.fillText(right, c.width - 2 - g.measureText(right).width, c.height - 3);
      g.fillText(y1.toPrecision(3), 2, 11);
    }
    const legend = document.createElement('div');
    legend.className = 'legend';
    for (const s of p.series) {
      const span = document.createElement('span');
      span.textContent = s.name;
      span.style.color = `rgb(${s.rgb.join(',')})`;
      legend.append(span);
    }
    box.append(title, c, legend);
  }
}

async function main() {
  if (!('gpu' in navigator)) {
    state.error = 'no-webgpu';
    showMessage(NO_WEBGPU);
    return;
  }
  const probe = await navigator.gpu.requestAdapter();
  if (!probe) {
    state.error = 'no-adapter';
    showMessage('This browser has WebGPU but gave the page no GPU adapter (blocked, or no usable GPU).\n\n' + NO_WEBGPU.split('\n\n').slice(1).join('\n\n'));
    return;
  }
  const wasm = await import('./pkg/undersea_web.js');
  await wasm.default();
  const params = new URLSearchParams(location.search);
  const sceneUrl = params.get('scene');
  const still = params.has('still');
  const sets = params.getAll('set');
  // The scene file a shared URL names (until the user replaces the scene).
  let sceneText = '';
  let baseUrl = sceneUrl;
  // The scene file's folder, as a path on its server, and the URL the files' paths resolve
  // against: a scene's relative paths (models, heightmaps) resolve against its folder, as
  // natively against the file's.
  let sceneFolder = '';
  let filesBase = location.href;
  if (sceneUrl) {
    const u = new URL(sceneUrl, location.href);
    const r = await fetch(u);
    if (!r.ok) throw new Error(`scene ${sceneUrl}: HTTP ${r.status} ${r.statusText}`);
    sceneText = await r.text();
    const path = decodeURIComponent(u.pathname);
    sceneFolder = path.slice(0, path.lastIndexOf('/')) || '/';
    filesBase = u.href;
  }
  // The files a scene reads (glTF/OBJ/STL models, their buffers and materials, heightmaps),
  // fetched and handed to the renderer before it builds the scene. A file that cannot be
  // fetched is left out: the renderer then says what it says natively of a missing file
  // (naming the scene's field; a missing MTL only whitens the faces), and the error shown
  // adds what the server answered.
  const fetchFiles = async (text, folder, edits, base) => {
    let queue;
    try {
      queue = wasm.scene_files(text, folder, edits);
    } catch {
      return []; // (An invalid scene: building it gives the validator's message.)
    }
    const seen = new Set();
    const failed = [];
    while (queue.length) {
      const path = queue.shift();
      if (seen.has(path)) continue;
      seen.add(path);
      if (!wasm.has_file(path)) {
        let r;
        try {
          r = await fetch(new URL(path, base));
        } catch (e) {
          failed.push(`${path}: ${e}`);
          continue;
        }
        if (!r.ok) {
          failed.push(`${path}: HTTP ${r.status} ${r.statusText}`);
          continue;
        }
        wasm.add_file(path, new Uint8Array(await r.arrayBuffer()));
      }
      try {
        queue.push(...wasm.file_references(path));
      } catch {
        // (An unreadable model: the renderer's loader says why, naming the field.)
      }
    }
    return failed;
  };
  // The error of a scene whose files did not all arrive, with what the server said.
  const withFailures = (e, failed) => (failed.length ? new Error(`${e.message ?? e}\n(not fetched: ${failed.join('; ')})`) : e);
  const failedAtStart = await fetchFiles(sceneText, sceneFolder, sets, filesBase);
  // The image fills the window at render.viewer_scale unless the URL sets its size.
  const sized = sets.some((s) => /^\s*render\.(width|height)\s*=/.test(s));
  const fill = sized ? [0, 0] : [Math.round(innerWidth * devicePixelRatio), Math.round(innerHeight * devicePixelRatio)];
  let viewer;
  try {
    viewer = await wasm.Viewer.create(canvas, sceneText, sceneFolder, sets, still, fill[0], fill[1]);
  } catch (e) {
    throw withFailures(e, failedAtStart);
  }
  state.viewer = viewer;
  if (params.has('paused')) viewer.set_paused(true);
  state.adapter = viewer.adapter();
  const place = () => {
    if (sized) {
      canvas.classList.remove('fill');
      canvas.style.width = `${viewer.width() / devicePixelRatio}px`;
      canvas.style.height = `${viewer.height() / devicePixelRatio}px`;
    } else {
      canvas.classList.add('fill');
    }
  };
  place();
  $('scene').value = viewer.scene_toml();
  drawPlots(viewer);
  state.ready = true;

  let stopped = false;
  const edit = (f) => {
    try {
      f();
      $('error').textContent = '';
      $('scene').value = viewer.scene_toml();
      drawPlots(viewer);
      state.done = false;
      state.finished = false;
      state.error = null;
      place();
      if (stopped) {
        stopped = false;
        requestAnimationFrame(tick);
      }
      return true;
    } catch (e) {
      showError(e);
      return false;
    }
  };
  // A scene's files first, then the edit (only the newest of overlapping edits is applied).
  let editsStarted = 0;
  const editWithFiles = async (text, folder, edits, base, f) => {
    const mine = ++editsStarted;
    const failed = await fetchFiles(text, folder, edits, base);
    if (mine !== editsStarted) return false;
    return edit(() => {
      try {
        f();
      } catch (e) {
        throw withFailures(e, failed);
      }
    });
  };
  $('apply').onclick = async () => {
    const edits = $('sets').value.split('\n').map((s) => s.trim()).filter((s) => s);
    await editWithFiles(viewer.scene_toml(), '', edits, location.href, () => viewer.apply(edits));
  };
  // A scene typed or loaded here names its files relative to the page.
  const loadText = async (text) => {
    if (await editWithFiles(text, '', [], location.href, () => viewer.load(text, ''))) [sceneText, sceneFolder, baseUrl, filesBase] = ['', '', null, location.href];
  };
  $('apply-scene').onclick = () => loadText($('scene').value);
  $('file').onchange = async () => {
    const f = $('file').files[0];
    if (f) await loadText(await f.text());
  };
  $('toggle').onclick = () => $('panel').classList.toggle('hidden');
  $('share').onclick = async () => {
    let edits;
    try {
      edits = viewer.share_sets(sceneText, sceneFolder);
    } catch (e) {
      showError(e);
      return;
    }
    const u = new URL(location.href);
    u.search = '';
    if (baseUrl) u.searchParams.set('scene', baseUrl);
    if (still) u.searchParams.set('still', '');
    for (const s of edits) u.searchParams.append('set', s);
    history.replaceState(null, '', u);
    state.shared = u.href;
    try { await navigator.clipboard.writeText(u.href); $('error').textContent = 'URL copied'; } catch { $('error').textContent = u.href; }
  };
  $('screenshot').onclick = async () => {
    const rgba = await viewer.pixels();
    const c = document.createElement('canvas');
    [c.width, c.height] = [viewer.width(), viewer.height()];
    c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba.buffer), c.width, c.height), 0, 0);
    const stamp = new Date().toISOString().replace(/[:.]/g, '-');
    const save = (blob, name) => { const a = document.createElement('a'); a.href = URL.createObjectURL(blob); a.download = name; a.click(); };
    c.toBlob((png) => save(png, `undersea-${stamp}.png`));
    save(new Blob([viewer.scene_toml()], { type: 'text/plain' }), `undersea-${stamp}.toml`);
  };
  // The FPS camera: drag to look, keys to move (not while typing in the panel).
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); canvas.focus(); });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointercancel', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    viewer.look(e.clientX - drag[0], e.clientY - drag[1]);
    drag = [e.clientX, e.clientY];
    state.done = false;
    state.finished = false;
  });
  const typing = () => ['TEXTAREA', 'INPUT'].includes(document.activeElement?.tagName);
  addEventListener('keydown', (e) => { if (!typing() && viewer.key(e.code, true)) e.preventDefault(); });
  addEventListener('keyup', (e) => { if (viewer.key(e.code, false)) e.preventDefault(); });
  addEventListener('blur', () => viewer.release_keys());
  for (const button of document.querySelectorAll('#touch button')) {
    const key = button.dataset.key;
    button.addEventListener('pointerdown', (e) => { e.preventDefault(); viewer.key(key, true); });
    for (const up of ['pointerup', 'pointercancel', 'pointerleave']) button.addEventListener(up, () => viewer.key(key, false));
  }
  // A window that fills the page follows its size (after the resizing stops).
  let resizing = null;
  addEventListener('resize', () => {
    if (sized) return;
    clearTimeout(resizing);
    resizing = setTimeout(() => edit(() => viewer.fill(Math.round(innerWidth * devicePixelRatio), Math.round(innerHeight * devicePixelRatio))), 300);
  });

  let lastStatus = 0;
  let frameTimes = [];
  const tick = (t) => {
    try {
      if (viewer.frame(t)) {
        frameTimes.push(t);
        if (state.firstFrameMs === null) state.firstFrameMs = performance.now();
      }
    } catch (e) {
      state.error = showError(e);
      stopped = true;
      return;
    }
    state.frames = viewer.frames();
    const wasSolving = state.solving;
    state.solving = viewer.solving();
    // The light-field plots follow the table the picture uses: redrawn when a new one is in.
    if (wasSolving && !state.solving) drawPlots(viewer);
    state.done = viewer.done();
    state.finishedFrames = viewer.finished_frames();
    state.finished = viewer.finished();
    if (state.firstShownMs === null && state.finishedFrames > 0) state.firstShownMs = performance.now();
    canvas.dataset.frames = String(state.frames);
    canvas.dataset.done = state.done ? '1' : '0';
    if (t - lastStatus > 500) {
      lastStatus = t;
      frameTimes = frameTimes.filter((x) => t - x < 2000);
      const fps = frameTimes.length > 1 ? (1000 * (frameTimes.length - 1)) / (frameTimes[frameTimes.length - 1] - frameTimes[0]) : 0;
      $('status').textContent = `${viewer.width()}×${viewer.height()} · ${fps.toFixed(1)} fps · ${state.frames} frames, ${state.finishedFrames} finished on the GPU${state.finished ? ' (still done)' : state.done ? ' (still submitted, the GPU is still working)' : ''}${viewer.previewing() ? ' (preview while moving)' : ''}${state.solving ? ' (solving the changed light field, a band per frame)' : ''}\n${state.adapter}`;
      $('timings').textContent = viewer.timings() || '(no GPU pass timings yet)';
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

main().catch((e) => {
  state.error = e instanceof Error ? e.message : String(e);
  showMessage('Undersea could not start:\n\n' + state.error);
});
