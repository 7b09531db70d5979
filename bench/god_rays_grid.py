#!/usr/bin/env python3
"""God rays, real time (and optionally the light-traced reference): issue 15's views.

Clear water (chlorophyll 0.05 mg/m^3), wind 5 m/s, sun 30 degrees from the
zenith, no floor in view (40 m), the camera 6 m deep:
  up:   looking 45 degrees up toward the sun (the lower half of the image: below Snell's window)
  down: looking 30 degrees down, away from the sun (the whole image)
Signal: the luminance ratio  volume caustics on / off  (real time) or
waves / flat sea (reference, --reference), its standard deviation over the
region; with multiple scattering on and off (render.multiple_scattering /
reference --max-events 1).

Usage: python3 bench/god_rays_grid.py [--undersea BIN] [--width 160 --height 90]
       [--reference --photons N --spp S] [--out DIR] [--set KEY=VALUE ...]
"""
import argparse
import os
import subprocess

import numpy as np

VIEWS = {"up": (45.0, 0.0, "lower"), "down": (-30.0, 180.0, "all")}


def luminance(path):
    return np.load(path)[..., 1].astype(np.float64)


def region(img, which):
    return img[img.shape[0] // 2 :] if which == "lower" else img


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--undersea", default="target/release/undersea")
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--height", type=int, default=90)
    ap.add_argument("--reference", action="store_true")
    ap.add_argument("--photons", type=int, default=20_000_000)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--flat-spp", type=int, default=256)
    ap.add_argument("--out", default="/tmp/god_rays_grid")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--views", nargs="+", default=list(VIEWS), choices=list(VIEWS))
    ap.add_argument("--multiple-scattering", nargs="+", default=["true", "false"], choices=["true", "false"])
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    print("| view | multiple scattering | real-time std | reference std (noise) |")
    print("|---|---|---|---|")
    for name in a.views:
        pitch, yaw, which = VIEWS[name]
        for ms in a.multiple_scattering:
            base = [
                "terrain.kind=flat", "terrain.depth_m=40", "camera.position_m=[0,-6,0]", f"camera.pitch_deg={pitch}",
                f"camera.yaw_deg={yaw}", "camera.vfov_deg=60", "water.surface.wind_mps=5", "sun.zenith_deg=30",
                "sun.azimuth_deg=0", "water.optics.chl_mg_m3=0.05", f"render.width={a.width}", f"render.height={a.height}",
                f"render.multiple_scattering={ms}",
            ] + a.set
            sets = lambda extra: sum([["--set", s] for s in base + extra], [])
            tag = f"{a.out}/{name}_ms{ms}"

            def run(args):
                subprocess.run([a.undersea] + args, check=True, stdout=subprocess.DEVNULL)

            for on in ("true", "false"):
                run(["render"] + sets([f"caustics.volume={on}"]) + ["--out", f"{tag}_rt_{on}.png", "--xyz", f"{tag}_rt_{on}.npy"])
            q = region(luminance(f"{tag}_rt_true.npy") / luminance(f"{tag}_rt_false.npy"), which)
            ref = "—"
            if a.reference:
                events = [] if ms == "true" else ["--max-events", "1"]
                run(["reference"] + sets(["water.surface.wind_mps=0"]) + events + ["--spp", str(a.flat_spp), "--xyz", f"{tag}_flat.npy"])
                for k in (1, 2):
                    run(["reference"] + sets([]) + events + ["--spp", str(a.spp), "--photons", str(a.photons), "--seed", str(k), "--xyz", f"{tag}_ref{k}.npy"])
                flat = luminance(f"{tag}_flat.npy")
                r1, r2 = (region(luminance(f"{tag}_ref{k}.npy") / flat, which) for k in (1, 2))
                rm = 0.5 * (r1 + r2)
                noise = np.var(r1 - r2) / 4.0
                ref = f"{np.sqrt(max(np.var(rm) - noise, 0.0)) / rm.mean():.3f} ({np.sqrt(noise) / rm.mean():.3f})"
            print(f"| {name} | {ms} | {q.std() / q.mean():.3f} | {ref} |", flush=True)


if __name__ == "__main__":
    main()
