"""The web page in a real browser (headless Chromium on SwiftShader's WebGPU),
against the native renderer (lavapipe). Run by web/test.sh after web/build.sh.

Bars, written before the first measurement (issue 17):
  1. the default scene (160 x 90, a still): the canvas as the page shows it
     (a screenshot) equals `undersea render` of the same scene: mean absolute
     sRGB difference <= 2/255, and no 16 x 16 block off by more than the
     native image's own temporal noise (block mean |still of 2 frames - still
     of 1 frame|, at least 2/255);
  2. settings edited in the page's panel (chlorophyll 2 mg/m^3, then the sun
     at 60 deg) give the native picture of the same settings within bar 1's
     mean, and each edit changes the picture by at least 5x that tolerance;
     and the panel's plotted absorption a(440 nm) at least doubles with the chlorophyll;
  3. an invalid value (sun.zenith_deg = 200) is refused with the validator's
     message (the CLI's, word for word) shown in the page, the picture kept;
  4. a browser without WebGPU (navigator.gpu absent; WebGPU switched off) shows
     the explanation, not a blank page.
Also: the invalid edit leaves the picture as it was; the page's shared URL
draws the same picture in a new page; a scene file by URL (?scene=) equals
`undersea render --scene` within bar 1's mean, and so does one that reads
files (scenes/wreck.toml: a glTF model on a .npy heightmap, fetched by the page).
Printed, not asserted: .wasm size, time to the first frame, the time of a
640 x 360 still in the browser and natively.
"""

import base64
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from webdriver import Browser, StaticServer, read_png_rgba  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DIST = os.path.join(ROOT, "web", "dist")
NATIVE = os.environ.get("UNDERSEA_BIN", os.path.join(ROOT, "target", "debug", "undersea"))
# SwiftShader's WebGPU, and a compositor that can show a WebGPU canvas in headless mode
# (without the Vulkan + ANGLE SwiftShader pair the canvas's swap chain fails and the device is lost).
WEBGPU = ["--enable-unsafe-webgpu", "--enable-unsafe-swiftshader", "--use-webgpu-adapter=swiftshader", "--enable-features=Vulkan", "--use-vulkan=swiftshader", "--use-angle=swiftshader"]
SIZE = ["render.width=160", "render.height=90"]
TOLERANCE = 2.0  # mean |difference| [1/255]
BLOCK = 16

failures = []


BROWSER = None  # the session open now (its console is printed on a failure)


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
        if BROWSER is not None:
            try:
                print("  browser console:\n    " + "\n    ".join(BROWSER.console()[-20:]), flush=True)
            except Exception as e:  # the console is a diagnosis, not a check
                print(f"  (no browser console: {e})", flush=True)


def native(sets, tmp, name, scene=None):
    out = os.path.join(tmp, name + ".png")
    args = [NATIVE, "render", "--out", out] + (["--scene", scene] if scene else [])
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"undersea render {sets}: {r.stderr}")
    return read_png_rgba(open(out, "rb").read())


def mad(a, b):
    d = [abs(a[i] - b[i]) for i in range(len(a)) if i % 4 != 3]
    return sum(d) / len(d)


def block_mads(w, h, a, b):
    out = []
    for by in range(0, h, BLOCK):
        for bx in range(0, w, BLOCK):
            s = n = 0
            for y in range(by, min(by + BLOCK, h)):
                for x in range(bx, min(bx + BLOCK, w)):
                    i = 4 * (y * w + x)
                    s += abs(a[i] - b[i]) + abs(a[i + 1] - b[i + 1]) + abs(a[i + 2] - b[i + 2])
                    n += 3
            out.append(s / n)
    return out


def canvas_shot(b):
    """The canvas as the page shows it: a screenshot of the page, cropped to the canvas."""
    r = b.js("const r = document.getElementById('view').getBoundingClientRect(); return [r.left, r.top, r.width, r.height, devicePixelRatio];")
    x0, y0, w, h, dpr = (round(v) if i < 4 else v for i, v in enumerate(r))
    assert dpr == 1, f"devicePixelRatio {dpr}: the comparison needs 1"
    # The GPU done first (a read-back of the image resolves then): a screenshot waits for the
    # compositor, and chromedriver gives the page only 10 s for that. One retry on a slow machine.
    b.js_async("const done = arguments[arguments.length - 1]; window.undersea.viewer.pixels().then(() => done(1), (e) => done(String(e)));")
    time.sleep(0.5)
    try:
        shot = b.cmd("GET", "/screenshot")
    except RuntimeError as e:
        print(f"  (screenshot retried: {str(e)[:120]})", flush=True)
        time.sleep(5)
        shot = b.cmd("GET", "/screenshot")
    pw, ph, page = read_png_rgba(base64.b64decode(shot))
    rows = [page[4 * ((y0 + y) * pw + x0):4 * ((y0 + y) * pw + x0 + w)] for y in range(h)]
    return w, h, b"".join(rows)


def wait_still(b, what):
    b.wait("window.undersea && (window.undersea.error || (window.undersea.done && window.undersea.frames > 0))", 600, what)
    err = b.js("return window.undersea.error")
    if err:
        raise RuntimeError(f"{what}: the page reports {err}")
    time.sleep(0.5)  # the compositor shows the last frame


def compare(label, web, nat, noise_blocks=None):
    (w, h, a), (w2, h2, n) = web, nat
    check((w, h) == (w2, h2), f"{label}: size {w}x{h} equals the native {w2}x{h2}")
    m = mad(a, n)
    check(m <= TOLERANCE, f"{label}: mean |page - native| = {m:.3f}/255 <= {TOLERANCE}/255")
    if noise_blocks is not None:
        blocks = block_mads(w, h, a, n)
        worst = max(range(len(blocks)), key=lambda k: blocks[k] - max(noise_blocks[k], TOLERANCE))
        limit = max(noise_blocks[worst], TOLERANCE)
        check(all(blocks[k] <= max(noise_blocks[k], TOLERANCE) for k in range(len(blocks))), f"{label}: worst 16x16 block {blocks[worst]:.2f}/255 <= its temporal noise bar {limit:.2f}/255 ({len(blocks)} blocks)")
    return m


def main():
    if not os.path.exists(os.path.join(DIST, "index.html")):
        sys.exit("web/dist is missing: run web/build.sh first")
    tmp = tempfile.mkdtemp(prefix="undersea-web-")
    srv = StaticServer(DIST)
    raw = os.path.getsize(os.path.join(DIST, "pkg", "undersea_web_bg.wasm"))
    print(f"wasm: {raw / 1024:.0f} KiB raw", flush=True)
    try:
        global BROWSER
        b = BROWSER = Browser(WEBGPU)
        try:
            # 1. The default scene.
            t0 = time.time()
            b.open(srv.url + "/index.html?still&" + "&".join("set=" + s for s in SIZE))
            wait_still(b, "default scene")
            first = b.js("return window.undersea.firstFrameMs")
            print(f"adapter: {b.js('return window.undersea.adapter')}; first frame {first:.0f} ms after navigation start (wall {time.time() - t0:.1f} s)", flush=True)
            page = canvas_shot(b)
            # The GPU's own account: the still finished (canvas_shot waited for its pixels), and
            # with timestamp queries granted, the page shows every pass's time.
            b.wait("window.undersea.finished", 120, "the still finished on the GPU")
            shown = b.js("return window.undersea.firstShownMs")
            print(f"first frame finished on the GPU {shown:.0f} ms after navigation start", flush=True)
            if "timestamps on" in b.js("return window.undersea.adapter"):
                b.wait("window.undersea.viewer.timings().includes('water ')", 60, "the pass timings")
                lines = [l.rsplit(" ", 1) for l in b.js("return window.undersea.viewer.timings()").splitlines()]
                times = {n: float(ms) for n, ms in (l for l in lines if len(l) == 2) if ms.replace(".", "", 1).isdigit()}
                check({"ocean_fft", "water", "temporal"} <= set(times) and times.get("water", 0) > 0 and all(t >= 0 for t in times.values()), f"the page shows the GPU pass timings: {times}")
                b.wait("document.getElementById('timings').textContent.includes('water ')", 10, "the timings in the panel")
            nat = native(SIZE, tmp, "default")
            nat2 = native(SIZE + ["render.still_frames=2"], tmp, "default2")
            noise = block_mads(nat[0], nat[1], nat[2], nat2[2])
            print(f"native temporal noise (still of 2 frames vs 1): mean {mad(nat[2], nat2[2]):.2f}/255, worst block {max(noise):.2f}/255", flush=True)
            compare("default scene", page, nat, noise)

            # 2. Edits through the panel (and the water-column plots follow them).
            def a_440():
                plots = json.loads(b.js("return window.undersea.viewer.plots()"))
                spectra = next(p for p in plots if p["title"].startswith("surface a, b"))
                return next(y for x, y in spectra["series"][0]["points"] if x == 440)

            shown_plots = b.js("return document.querySelectorAll('#plots canvas').length")
            check(shown_plots == 4, f"the panel shows the 4 water-column plots ({shown_plots})")
            a_before = a_440()
            before = page
            for edit in ["water.optics.chl_mg_m3=2", "sun.zenith_deg=60"]:
                b.type_into("#sets", edit)
                b.click("#apply")
                wait_still(b, edit)
                check(b.js("return document.getElementById('error').textContent") == "", f"{edit}: no error shown")
                page = canvas_shot(b)
                sets = SIZE + (["water.optics.chl_mg_m3=2"] if edit.startswith("sun") else []) + [edit]
                m = compare(edit, page, native(sets, tmp, edit.split("=")[0]))
                change = mad(before[2], page[2])
                check(change >= 5 * TOLERANCE, f"{edit}: the picture changed by {change:.2f}/255 >= {5 * TOLERANCE}/255 (page vs native after it: {m:.3f})")
                if edit.startswith("water"):
                    a_after = a_440()
                    check(a_after > 2 * a_before, f"the plotted a(440 nm) follows the chlorophyll: {a_before:.4f} -> {a_after:.4f} 1/m")
                before = page

            # 3. An invalid value.
            bad = "sun.zenith_deg=200"
            r = subprocess.run([NATIVE, "render", "--set", bad, "--out", os.path.join(tmp, "bad.png")], capture_output=True, text=True)
            cli = r.stderr.strip().removeprefix("error: ")
            check(r.returncode == 2 and "sun.zenith_deg" in cli, f"the CLI refuses {bad} (exit {r.returncode}): {cli}")
            b.type_into("#sets", bad)
            b.click("#apply")
            time.sleep(0.5)
            shown = b.js("return document.getElementById('error').textContent")
            check(shown == cli, f"the page shows the validator's message: {shown!r}")
            check(b.js("return window.undersea.viewer.scene_toml().includes('zenith_deg = 60.0')"), "the page kept the scene (sun at 60 deg)")
            kept = canvas_shot(b)
            check(mad(kept[2], before[2]) == 0, f"the page kept the picture ({mad(kept[2], before[2]):.3f}/255 from it)")
            b.js("document.getElementById('sets').value = '';")

            # The shared URL gives the same picture in a new page.
            b.click("#share")
            shared = b.wait("window.undersea.shared", 10, "the shared URL")
            check("set=water.optics.chl_mg_m3" in shared and "set=sun.zenith_deg" in shared, f"the shared URL carries the edits: {shared[len(srv.url):]}")
            b.open(shared)
            wait_still(b, "the shared URL")
            again = canvas_shot(b)
            check(mad(again[2], before[2]) <= 0.01, f"the shared URL draws the same picture ({mad(again[2], before[2]):.3f}/255)")

            # A scene file by URL, against `undersea render --scene`.
            scene = "scenes/green_coastal.toml"
            b.open(srv.url + f"/index.html?still&scene={scene}&" + "&".join("set=" + s for s in SIZE))
            wait_still(b, scene)
            compare(f"?scene={scene}", canvas_shot(b), native(SIZE, tmp, "green", scene=os.path.join(ROOT, scene)))

            # A scene that reads files (a glTF wreck on a .npy heightmap, both relative to the
            # scene file): the page fetches them and draws what `undersea render --scene` does.
            scene = "scenes/wreck.toml"
            b.open(srv.url + f"/index.html?still&scene={scene}&" + "&".join("set=" + s for s in SIZE))
            wait_still(b, scene)
            compare(f"?scene={scene} (objects, heightmap)", canvas_shot(b), native(SIZE, tmp, "wreck", scene=os.path.join(ROOT, scene)))

            # A running view keeps drawing while a changed scene's light field is solved (a band
            # per frame, the previous table meanwhile): the page's longest pause between frames
            # during the solve is well under the solve's length (one blocking solve would be all of it).
            # (A small, cheap frame, so that the frames are not what makes the pauses: 8 bands, 9 steps.)
            cheap = ["render.width=32", "render.height=18", "caustics.surface=false", "caustics.volume=false", "water.optics.band_count=8"]
            b.open(srv.url + "/index.html?" + "&".join("set=" + s for s in cheap))
            b.wait("window.undersea && (window.undersea.error || window.undersea.frames > 3)", 600, "the running view")
            b.js("window.__ticks = []; const rec = () => { window.__ticks.push([performance.now(), window.undersea.viewer.solving()]); if (window.__ticks.length < 200000 && !window.undersea.error) requestAnimationFrame(rec); }; requestAnimationFrame(rec);")
            b.wait("window.__ticks.length > 1", 600, "the tick recorder")
            b.type_into("#sets", "water.optics.chl_mg_m3=3")
            b.click("#apply")
            # (Right after the edit: a solve that blocked in the handler would be over by now.)
            check(b.js("return window.undersea.viewer.solving()"), "the running view solves the edited scene beside its frames")
            b.wait("window.undersea.error || (window.__ticks.some(x => x[1]) && !window.__ticks[window.__ticks.length - 1][1])", 600, "the solve in the running view")
            check(b.js("return window.undersea.error") is None, f"no error during the solve: {b.js('return window.undersea.error')}")
            ticks = b.js("return window.__ticks")
            first = next(i for i, x in enumerate(ticks) if x[1])
            last = max(i for i, x in enumerate(ticks) if x[1]) + 1  # the first frame with the new table
            # From the last frame before the edit (the edit's own work, in its click handler, counts too).
            start = max(first - 1, 0)
            span = ticks[last][0] - ticks[start][0]
            gaps = [ticks[i + 1][0] - ticks[i][0] for i in range(start, last)]
            print(f"running view: the edit and its solve took {span:.0f} ms over {last - first} frames, pauses {[round(g) for g in gaps]} ms", flush=True)
            check(first >= 1 and last - first >= 4 and max(gaps) < 0.5 * span, f"the page drew {last - first} frames while it solved the light field ({span:.0f} ms from the last frame before the edit), longest pause {max(gaps):.0f} ms < half of it")
            b.js("document.getElementById('sets').value = '';")

            # Speed (printed): a 640 x 360 still, navigation to its pixels read back, vs the native
            # `undersea render` of it (process start to PNG), on this machine in this run.
            big = ["render.width=640", "render.height=360"]
            t = time.time()
            b.open(srv.url + "/index.html?still&" + "&".join("set=" + s for s in big))
            wait_still(b, "640x360 still")
            n = b.js_async("const done = arguments[arguments.length - 1]; window.undersea.viewer.pixels().then(a => done(a.length), e => done(String(e)));")
            browser_s = time.time() - t - 0.5  # less wait_still's pause for the compositor
            t = time.time()
            native(big, tmp, "big")
            print(f"640x360 still: browser {browser_s:.1f} s to its pixels ({n} bytes), native undersea render {time.time() - t:.1f} s", flush=True)
        finally:
            b.close()

        # 4. No WebGPU: a browser without it (navigator.gpu absent, as in a browser that has
        # none), and Chromium with WebGPU switched off (navigator.gpu there, no adapter).
        for label, args, script in [("navigator.gpu absent", [], "delete Navigator.prototype.gpu;"), ("WebGPU disabled", ["--disable-features=WebGPU"], None)]:
            b = BROWSER = Browser(args)
            try:
                if script:
                    b.before_each_page(script)
                b.open(srv.url + "/index.html")
                b.wait("window.undersea && window.undersea.error", 60, f"the page with {label}")
                err = b.js("return window.undersea.error")
                msg = b.js("const m = document.getElementById('message'); return m.hidden ? '' : m.textContent;")
                want = "no-webgpu" if script else "no-adapter"
                check(err == want and "WebGPU" in msg and "Chrome" in msg and "Safari" in msg, f"{label}: the page explains ({err}): {msg[:70]!r}…")
            finally:
                b.close()
    finally:
        srv.close()
    if failures:
        sys.exit(f"{len(failures)} web check(s) failed:\n  " + "\n  ".join(failures))
    print("web: all checks passed")


if __name__ == "__main__":
    main()
