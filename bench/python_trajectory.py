"""Python's trajectory cost beside `undersea video` in the same run (issue: the
Python package, speed bar <= 1.2x).

Both render 20 frames of the default scene at 320x180 with one session (the
passes, tables and history kept): `undersea video --seconds 20/30 --fps 30
--frames-dir` (a new process: device, set-up, 20 frames, a PNG each) and, in
this process, `Renderer()` then 20 `render(still=False)` calls along a path of
20 poses with the frame's sRGB taken (the same work per frame as the video's
PNG minus the file). Reported: wall times of both and the Python side's first
call (its set-up), alternating the order over `--repeats` runs.

    python bench/python_trajectory.py [--cli target/release/undersea] [--repeats 3]
"""

import argparse
import pathlib
import shutil
import subprocess
import tempfile
import time

import undersea

FRAMES, W, H = 20, 320, 180


def run_video(cli, tmp):
    out = pathlib.Path(tmp) / "frames"
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    subprocess.run([cli, "video", "--width", str(W), "--height", str(H), "--seconds", str(FRAMES / 30), "--fps", "30", "--frames-dir", str(out)], check=True, capture_output=True)
    return time.perf_counter() - t


def run_python():
    t = time.perf_counter()
    scene = undersea.Scene.default()
    scene.update({"render.width": W, "render.height": H})
    r = undersea.Renderer()
    first = None
    for i in range(FRAMES):
        pose = {"position_m": [0.2 * i, -10.0, 0.1 * i], "yaw_deg": 2.0 * i, "pitch_deg": 25.0}
        f = r.render(scene, camera=pose, time_s=i / 30, still=False)
        f.srgb  # noqa: B018 (the image a user reads)
        if first is None:
            first = time.perf_counter() - t
    return time.perf_counter() - t, first


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cli", default="target/release/undersea")
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for k in range(a.repeats):
            if k % 2 == 0:
                v = run_video(a.cli, tmp)
                py, first = run_python()
            else:
                py, first = run_python()
                v = run_video(a.cli, tmp)
            rows.append((v, py, first))
            print(f"run {k + 1}: video {v:.2f} s, python {py:.2f} s (first call {first:.2f} s), ratio {py / v:.2f}", flush=True)
        v = sorted(r[0] for r in rows)[len(rows) // 2]
        py = sorted(r[1] for r in rows)[len(rows) // 2]
        first = sorted(r[2] for r in rows)[len(rows) // 2]
        print(f"median: video {v:.2f} s, python {py:.2f} s (first call {first:.2f} s, the other 19 {py - first:.2f} s), ratio {py / v:.2f}")


if __name__ == "__main__":
    main()
