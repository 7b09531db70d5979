"""Frame time of a running view in headless Chromium (SwiftShader WebGPU): opens the
built page (web/dist) with `set=` edits, waits for the first frames, then counts frames
for a while. Usage: python3 web/measure_view.py [SECONDS] [KEY=VALUE ...]
(default 120 s at 160 x 90). Prints the seconds per frame; asserts nothing."""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test import DIST, WEBGPU  # noqa: E402
from webdriver import Browser, StaticServer  # noqa: E402


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 120.0
    sets = sys.argv[2:] or ["render.width=160", "render.height=90"]
    srv = StaticServer(DIST)
    b = Browser(WEBGPU)
    try:
        b.open(srv.url + "/index.html?" + "&".join("set=" + s for s in sets))
        # The first three frames are submitted at once (in flight together): count from the fourth.
        b.wait("window.undersea && (window.undersea.error || window.undersea.frames >= 4)", 600, "four frames")
        f0, t0 = b.js("return window.undersea.frames"), time.time()
        time.sleep(seconds)
        f1, dt = b.js("return window.undersea.frames"), time.time() - t0
        print(f"{' '.join(sets)}: {f1 - f0} frames in {dt:.0f} s = {dt / max(f1 - f0, 1):.1f} s per frame ({b.js('return window.undersea.adapter')})")
    finally:
        b.close()
        srv.close()


if __name__ == "__main__":
    main()
