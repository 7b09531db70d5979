"""A lawn-mower survey over the reef: a downward-looking camera along parallel
tracks, every pose rendered with one Renderer (no rebuild between poses), with
depth and segmentation, written into a folder as the CLI writes them.

    python python/examples/survey.py --out survey/ --width 320 --height 180

writes survey/pose-0000.png, pose-0000.npy, pose-0000-aov/{depth,segmentation}.npy
and camera.json per pose, and survey/trajectory.json (the poses).
"""

import argparse
import json
import pathlib
import time

import undersea


def lawn_mower(tracks, poses_per_track, length_m, spacing_m, depth_m):
    """Poses along `tracks` parallel lines (x), alternating direction, spaced in z."""
    poses = []
    for t in range(tracks):
        xs = [-length_m / 2 + length_m * k / max(1, poses_per_track - 1) for k in range(poses_per_track)]
        if t % 2:
            xs.reverse()
        heading = 90.0 if t % 2 == 0 else 270.0  # yaw 90 deg looks along +x (the camera's convention)
        for x in xs:
            poses.append({"position_m": [x, -depth_m, (t - (tracks - 1) / 2) * spacing_m], "yaw_deg": heading, "pitch_deg": -70.0})
    return poses


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="survey")
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=180)
    p.add_argument("--tracks", type=int, default=3)
    p.add_argument("--poses-per-track", type=int, default=4)
    p.add_argument("--depth-m", type=float, default=6.0)
    p.add_argument("--still", action="store_true", help="a converged still per pose (slower) instead of the running view's next frame")
    a = p.parse_args()
    scene = undersea.Scene.default()
    scene.update({"render.width": a.width, "render.height": a.height})
    renderer = undersea.Renderer()
    out = pathlib.Path(a.out)
    poses = lawn_mower(a.tracks, a.poses_per_track, 12.0, 4.0, a.depth_m)
    t0 = time.time()
    for i, pose in enumerate(poses):
        frame = renderer.render(scene, camera=pose, aov=["depth", "segmentation"], still=a.still, time_s=i * 0.5)
        frame.save(out, f"pose-{i:04}")
    (out / "trajectory.json").write_text(json.dumps(poses, indent=1))
    print(f"{len(poses)} poses in {time.time() - t0:.1f} s on {renderer.adapter} -> {out}")


if __name__ == "__main__":
    main()
