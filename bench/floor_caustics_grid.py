#!/usr/bin/env python3
"""Floor caustics, real time against the light-traced reference (issue 15's grid).

A camera 1 m above a flat floor looking straight down (vfov 60 degrees), wind
5 m/s, sun 30 degrees from the zenith, chlorophyll 0.05 mg/m^3,
floors at 2, 5, 10 and 20 m; the scene's sea (every cascade) in both renderers.

Per depth:
  reference ratio  r_k = L_waves(seed k) / L_flat   (k = 1, 2; 1024-spp flat sea)
  real-time ratio  q   = L(caustics.surface on) / L(off)
Reported: the coefficient of variation of each, the reference's with its Monte
Carlo noise removed (CV^2 - var(r_1 - r_2)/2), and the correlation of q with the
reference pattern corrected for the reference's noise:
  corr = cov(q, (r_1 + r_2)/2) / sqrt(var(q) cov(r_1, r_2)).

Usage: python3 bench/floor_caustics_grid.py [--undersea target/release/undersea]
       [--width 48] [--height 27] [--photons 4000000] [--spp 16] [--out DIR]
The per-depth numbers go to stdout as a Markdown table.
"""
import argparse
import os
import subprocess

import numpy as np

DEPTHS = [2.0, 5.0, 10.0, 20.0]


def luminance(path):
    return np.load(path)[..., 1].astype(np.float64)


def figure(q, ref, path, scale=6):
    """real time | reference | difference, each a ratio image, upscaled (nearest)."""
    from PIL import Image

    def grey(v):
        return np.clip(v * 255.0, 0, 255).astype(np.uint8)

    gap = np.full((q.shape[0], 2), 255, np.uint8)
    row = np.hstack([grey(q / 2.5), gap, grey(ref / 2.5), gap, grey(0.5 + 0.5 * (q - ref))])
    img = Image.fromarray(row).resize((row.shape[1] * scale, row.shape[0] * scale), Image.NEAREST)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    img.save(path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--undersea", default="target/release/undersea")
    ap.add_argument("--width", type=int, default=48)
    ap.add_argument("--height", type=int, default=27)
    ap.add_argument("--photons", type=int, default=4_000_000)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--flat-spp", type=int, default=1024)
    ap.add_argument("--out", default="/tmp/floor_caustics_grid")
    ap.add_argument("--set", action="append", default=[], help="extra scene overrides for both renderers")
    ap.add_argument("--depths", type=float, nargs="+", default=DEPTHS, help="floor depths [m]")
    ap.add_argument("--figures", help="folder for a figure per depth: real time | reference | difference (ratios, grey 0-2.5; difference ±1 about mid grey)")
    ap.add_argument("--reuse-reference", action="store_true", help="keep reference images already in --out (the real-time ones are always rendered)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    print("| floor depth | reference CV (noise) | real-time CV | RT / ref | correlation |")
    print("|---|---|---|---|---|")
    for depth in a.depths:
        base = [
            "terrain.kind=flat", f"terrain.depth_m={depth}", f"camera.position_m=[0,{-(depth - 1.0)},0]",
            "camera.pitch_deg=-90", "camera.vfov_deg=60", "water.surface.wind_mps=5", "sun.zenith_deg=30",
            "water.optics.chl_mg_m3=0.05", f"render.width={a.width}", f"render.height={a.height}",
        ] + a.set
        sets = lambda extra: sum([["--set", s] for s in base + extra], [])
        tag = f"{a.out}/d{depth:g}"

        def run(args):
            subprocess.run([a.undersea] + args, check=True, stdout=subprocess.DEVNULL)

        def reference(path, args):
            if not (a.reuse_reference and os.path.exists(path)):
                run(["reference"] + args + ["--xyz", path])

        reference(f"{tag}_flat.npy", sets(["water.surface.wind_mps=0"]) + ["--spp", str(a.flat_spp)])
        for k in (1, 2):
            reference(f"{tag}_ref{k}.npy", sets([]) + ["--spp", str(a.spp), "--photons", str(a.photons), "--seed", str(k)])
        for on in ("true", "false"):
            run(["render"] + sets([f"caustics.surface={on}"]) + ["--out", f"{tag}_rt_{on}.png", "--xyz", f"{tag}_rt_{on}.npy"])
        flat = luminance(f"{tag}_flat.npy")
        r1, r2 = luminance(f"{tag}_ref1.npy") / flat, luminance(f"{tag}_ref2.npy") / flat
        q = luminance(f"{tag}_rt_true.npy") / luminance(f"{tag}_rt_false.npy")
        rm = 0.5 * (r1 + r2)
        noise_var = np.var(r1 - r2) / 4.0  # of the mean of the two
        cv_ref2 = np.var(rm) - noise_var
        cv_ref = np.sqrt(max(cv_ref2, 0.0)) / rm.mean()
        cv_noise = np.sqrt(noise_var) / rm.mean()
        cv_rt = q.std() / q.mean()
        signal_cov = np.mean((r1 - r1.mean()) * (r2 - r2.mean()))
        corr = np.mean((q - q.mean()) * (rm - rm.mean())) / np.sqrt(q.var() * max(signal_cov, 1e-30))
        if a.figures:
            figure(q, rm, f"{a.figures}/floor_caustics_{depth:g}m.png")
        print(f"| {depth:g} m | {cv_ref:.3f} ({cv_noise:.3f}) | {cv_rt:.3f} | {cv_rt / max(cv_ref, 1e-9):.2f} | {corr:.2f} |", flush=True)


if __name__ == "__main__":
    main()
