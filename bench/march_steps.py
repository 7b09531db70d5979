#!/usr/bin/env python3
"""The view-ray march's quadrature error: images at a few steps against a
256-step image of the same scene, over a grid of views and waters written
down before the first run (2026-12-24):

    views  pitch -90 (down), -45, 0 (level), +30, +45, at the default yaw (toward the sun)
    waters chlorophyll 0.05, 0.5, 5 mg/m^3
    scene  the default scene (reef, 5 m/s sea, sun 30 deg), 160x90, one frame

For each binary and step count: the mean luminance ratio, the worst third of
the rows and the rms of the per-pixel relative difference, against the
truth binary at 256 steps.

    python3 bench/march_steps.py --truth OLD_BIN --case NEW_BIN:8 --case OLD_BIN:24
"""
import argparse, json, os, subprocess, sys, tempfile
import numpy as np

VIEWS = {"down": ["camera.pitch_deg=-90"], "45down": ["camera.pitch_deg=-45"], "level": ["camera.pitch_deg=0"],
         "30up": ["camera.pitch_deg=30"], "45up_sun": ["camera.pitch_deg=45"]}
WATERS = [0.05, 0.5, 5.0]


def render(binary, sets, steps, out):
    args = [binary, "render", "--width", "160", "--height", "90", "--out", out + ".png", "--xyz", out + ".npy",
            "--set", f"render.march_steps={steps}"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    return np.load(out + ".npy")[..., 1].astype(np.float64)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--truth", required=True, help="binary for the 256-step truth")
    ap.add_argument("--case", action="append", required=True, help="BINARY:STEPS")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    rows = []
    for view, vs in VIEWS.items():
        for chl in WATERS:
            sets = vs + [f"water.optics.chl_mg_m3={chl}"]
            truth = render(a.truth, sets, 256, os.path.join(tmp, "truth"))
            row = {"view": view, "chl": chl}
            for c in a.case:
                b, st = c.rsplit(":", 1)
                y = render(b, sets, int(st), os.path.join(tmp, "case"))
                thirds = [y[i * 30:(i + 1) * 30].mean() / truth[i * 30:(i + 1) * 30].mean() for i in range(3)]
                rel = (y - truth) / np.maximum(truth, 1e-12)
                row[c] = {"mean": y.mean() / truth.mean(), "worst_third": max(thirds, key=lambda t: abs(t - 1)),
                          "rms": float(np.sqrt((rel ** 2).mean()))}
            rows.append(row)
            print(view, chl, " ".join(f"{c.split('/')[-1]}: mean {row[c]['mean']:.4f} third {row[c]['worst_third']:.4f} rms {row[c]['rms']:.4f}" for c in a.case), flush=True)
    print(json.dumps(rows))


if __name__ == "__main__":
    sys.exit(main())
