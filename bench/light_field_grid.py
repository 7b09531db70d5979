#!/usr/bin/env python3
"""Real-time vs reference over a grid of water light-field cases (issue 14).

The grid is fixed here before any measurement: the cases the issue measured
(flat sea, camera 5 m deep, looking 90° in azimuth from the sun, Preetham sky,
Petzold particles, uniform chlorophyll), sun zenith 0, 30, 60°. For each case:
the mean CIE Y ratio real-time / reference over the image and over its top,
middle and bottom thirds of rows, and the ΔE2000 of the mean colours.

  python3 bench/light_field_grid.py BINARY OUT_DIR [--spp 256] [--size 96x54]
"""
import json, os, subprocess, sys
import numpy as np

def lab(xyz, white):
    f = lambda t: np.where(t > (6/29)**3, np.cbrt(t), t / (3 * (6/29)**2) + 4/29)
    x, y, z = (f(xyz[i] / white[i]) for i in range(3))
    return np.array([116 * y - 16, 500 * (x - y), 200 * (y - z)])

def de2000(l1, l2):
    L1, a1, b1 = l1; L2, a2, b2 = l2
    C1, C2 = np.hypot(a1, b1), np.hypot(a2, b2); Cb = (C1 + C2) / 2
    G = 0.5 * (1 - np.sqrt(Cb**7 / (Cb**7 + 25**7)))
    a1p, a2p = (1 + G) * a1, (1 + G) * a2
    C1p, C2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p, h2p = np.degrees(np.arctan2(b1, a1p)) % 360, np.degrees(np.arctan2(b2, a2p)) % 360
    dLp, dCp = L2 - L1, C2p - C1p
    dh = h2p - h1p
    if C1p * C2p == 0: dh = 0
    elif dh > 180: dh -= 360
    elif dh < -180: dh += 360
    dHp = 2 * np.sqrt(C1p * C2p) * np.sin(np.radians(dh / 2))
    Lbp, Cbp = (L1 + L2) / 2, (C1p + C2p) / 2
    hs = h1p + h2p
    if C1p * C2p == 0: hbp = hs
    elif abs(h1p - h2p) <= 180: hbp = hs / 2
    else: hbp = (hs + 360) / 2 if hs < 360 else (hs - 360) / 2
    T = 1 - 0.17 * np.cos(np.radians(hbp - 30)) + 0.24 * np.cos(np.radians(2 * hbp)) + 0.32 * np.cos(np.radians(3 * hbp + 6)) - 0.2 * np.cos(np.radians(4 * hbp - 63))
    SL = 1 + 0.015 * (Lbp - 50)**2 / np.sqrt(20 + (Lbp - 50)**2)
    SC, SH = 1 + 0.045 * Cbp, 1 + 0.015 * Cbp * T
    RT = -2 * np.sqrt(Cbp**7 / (Cbp**7 + 25**7)) * np.sin(np.radians(60 * np.exp(-((hbp - 275) / 25)**2)))
    return float(np.sqrt((dLp / SL)**2 + (dCp / SC)**2 + (dHp / SH)**2 + RT * (dCp / SC) * (dHp / SH)))

# floor depth (None: 40 m, as the "none"), chlorophyll, pitch
GRID = [(40.0, 0.5, p) for p in (-45, 0, 30)] + [(12.0, 0.1, p) for p in (-45, 0)] + [(12.0, 2.0, p) for p in (-45, 0)]
SUNS = (0, 30, 60)

def main():
    binary, out = sys.argv[1], sys.argv[2]
    spp = int(sys.argv[sys.argv.index('--spp') + 1]) if '--spp' in sys.argv else 256
    size = sys.argv[sys.argv.index('--size') + 1] if '--size' in sys.argv else '96x54'
    w, h = size.split('x')
    os.makedirs(out, exist_ok=True)
    # The default scene without its chlorophyll preset (uniform chlorophyll from water.optics.chl_mg_m3).
    base = os.path.join(out, "base.toml")
    text = subprocess.run([binary, "scene", "--print-default"], check=True, capture_output=True, text=True).stdout
    with open(base, "w") as f:
        f.write("\n".join(l for l in text.splitlines() if not l.startswith("preset")) + "\n")
    rows = []
    for floor, chl, pitch in GRID:
        for sun in SUNS:
            name = f"floor{floor:g}_chl{chl:g}_pitch{pitch}_sun{sun}"
            sets = ["water.surface.wind_mps=0", f"water.optics.chl_mg_m3={chl}", "terrain.kind=flat", f"terrain.depth_m={floor}",
                    "camera.position_m=[0.0,-5.0,0.0]", "camera.yaw_deg=90", f"camera.pitch_deg={pitch}", f"sun.zenith_deg={sun}", "sun.azimuth_deg=0",
                    "caustics.surface=false", "caustics.volume=false"]
            args = ["--scene", base] + sum((["--set", s] for s in sets), [])
            rt, rf = os.path.join(out, name + "_rt.npy"), os.path.join(out, name + "_ref.npy")
            subprocess.run([binary, "render", "--width", w, "--height", h, "--xyz", rt, "--out", os.path.join(out, name + "_rt.png")] + args, check=True, capture_output=True)
            if not os.path.exists(rf):
                subprocess.run([binary, "reference", "--width", w, "--height", h, "--spp", str(spp), "--xyz", rf, "--out", os.path.join(out, name + "_ref.png")] + args, check=True, capture_output=True)
            a, b = np.load(rt).astype(np.float64), np.load(rf).astype(np.float64)
            thirds = np.array_split(np.arange(a.shape[0]), 3)
            ratio = a[..., 1].mean() / b[..., 1].mean()
            parts = [a[t, :, 1].mean() / b[t, :, 1].mean() for t in thirds]
            white = b.reshape(-1, 3).mean(0) / max(b[..., 1].mean(), 1e-30) * 1.0
            white = np.array([0.95047, 1.0, 1.08883]) * b[..., 1].mean() / 0.18
            de = de2000(lab(a.reshape(-1, 3).mean(0), white), lab(b.reshape(-1, 3).mean(0), white))
            ok = abs(ratio - 1) <= 0.05 and all(abs(p - 1) <= 0.08 for p in parts) and de <= 1.5
            rows.append(dict(name=name, floor=floor, chl=chl, pitch=pitch, sun=sun, ratio=ratio, top=parts[0], middle=parts[1], bottom=parts[2], de=de, met=ok))
            print(json.dumps(rows[-1]), flush=True)
    with open(os.path.join(out, "grid.json"), "w") as f:
        json.dump(rows, f, indent=1)

if __name__ == "__main__":
    main()
