"""A chlorophyll sweep: how the water's colour and clarity change from the open
ocean to a bloom. Renders a level view per concentration with one Renderer and
plots K_d(490) and the image's mean chromaticity against chlorophyll.

    python python/examples/chl_sweep.py --out chl_sweep.png    (needs matplotlib)
"""

import argparse

import numpy as np

import undersea

CHL_MG_M3 = [0.03, 0.1, 0.3, 1.0, 3.0, 10.0]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="chl_sweep.png")
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=90)
    a = p.parse_args()
    base = undersea.Scene.default()
    base.update({"render.width": a.width, "render.height": a.height, "camera.pitch_deg": 0.0})
    renderer = undersea.Renderer()
    rows = []
    images = []
    for chl in CHL_MG_M3:
        scene = base.with_values({"water.optics.chl_mg_m3": chl})
        kd490 = float(np.interp(490.0, *(lambda o: (o["wavelength_nm"], o["kd"]))(undersea.optics(scene, depth_m=5.0))))
        frame = renderer.render(scene)
        X, Y, Z = (frame.xyz[..., k].mean() for k in range(3))
        x, y = X / (X + Y + Z), Y / (X + Y + Z)
        rows.append((chl, kd490, x, y, Y))
        images.append(frame.srgb)
        print(f"chl {chl:6.2f} mg/m^3: Kd(490) {kd490:.4f} 1/m, mean chromaticity x {x:.3f} y {y:.3f}, Y {Y:.4f} W/(m^2 sr)")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    r = np.array(rows)
    fig = plt.figure(figsize=(10, 5))
    ax = fig.add_subplot(2, 2, 1)
    ax.loglog(r[:, 0], r[:, 1], "o-")
    ax.set_xlabel("chlorophyll [mg/m³]")
    ax.set_ylabel("K_d(490) [1/m]")
    ax = fig.add_subplot(2, 2, 3)
    ax.semilogx(r[:, 0], r[:, 2], "o-", label="x")
    ax.semilogx(r[:, 0], r[:, 3], "s-", label="y")
    ax.set_xlabel("chlorophyll [mg/m³]")
    ax.set_ylabel("mean chromaticity")
    ax.legend()
    ax = fig.add_subplot(1, 2, 2)
    ax.imshow(np.concatenate(images, axis=0))
    ax.set_yticks([(i + 0.5) * a.height for i in range(len(CHL_MG_M3))], [f"{c} mg/m³" for c in CHL_MG_M3])
    ax.set_xticks([])
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(f"plot -> {a.out}")


if __name__ == "__main__":
    main()
