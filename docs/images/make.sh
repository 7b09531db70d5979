#!/bin/bash
# Regenerates every picture in docs/images/ and the two demo videos in docs/
# with the current binary.
#
#   bash docs/images/make.sh [UNDERSEA_BINARY [STEP ...]]
#
# Run from the repository root. UNDERSEA_BINARY defaults to
# ./target/release/undersea; without STEPs every step runs (list: `steps` below).
# Needs ffmpeg (composites, the videos), xvfb-run (the viewer) and python3 with
# numpy (the ground-truth previews). On the 2-core llvmpipe VM the whole run
# takes about two hours, most of it the two videos.
set -euo pipefail

B=${1:-./target/release/undersea}
shift || true
[ -x "$B" ] || { echo "make.sh: $B is not an executable (build with cargo build --release)" >&2; exit 2; }
[ -d docs/images ] || { echo "make.sh: run from the repository root" >&2; exit 2; }
export XDG_RUNTIME_DIR=/tmp
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
I=docs/images

ff() { ffmpeg -loglevel error -y "$@"; }
# PNG re-encoded losslessly with the 'sub' row filter (the renderer's own PNGs of
# photographs are 25–30% larger).
shrink() { ff -i "$1" -pred sub -compression_level 9 "$T/shrink.png" && mv "$T/shrink.png" "$1"; }
log() { echo "== $* ($(date +%T))"; }

# --- plots (no tone mapping) -------------------------------------------------
plots() {
  log plots
  "$B" optics --preset deep-chlorophyll-maximum --depth-m 30 --wavelengths-nm 400:700:2 --plot $I/optics_deep_chlorophyll_maximum.png >/dev/null
  "$B" optics --chl-mg-m3 0.2 --depth-m 10 --wavelengths-nm 400:700:2 --plot $I/optics_uniform_0.2.png >/dev/null
  "$B" optics --light-field --sun-zenith-deg 30 --floor-depth-m 60 --depths-m 0,5,10,20 --plot $I/light_field_default.png >/dev/null
  "$B" ocean --resolution 256 --patch-m 250 --wind-mps 10 --fetch-km 100 --choppiness 1 --time-s 3 --seed 7 --stats --preview $I/ocean_jonswap_10mps.png
  "$B" ocean --resolution 256 --patch-m 80 --wind-mps 18 --fetch-km 300 --choppiness 3.5 --wind-dir-deg 30 --time-s 3 --seed 7 --gpu --stats --preview $I/ocean_foam_18mps.png
}

# --- README's first picture and the scene gallery (docs/rendering.md) ---------
render_default() {
  log render_default
  "$B" render --out $I/render_default.png
  shrink $I/render_default.png
}

scenes() {
  for s in default snell_window above_water green_coastal shallow_noon god_rays; do
    log scene_$s
    "$B" render --scene scenes/$s.toml --width 640 --height 360 --out $I/scene_$s.png
  done
}

# --- docs/display.md: aces-fitted, agx, pbr-neutral; default scene over snell_window
tonemaps() {
  # 432x243 panels: at 480x270 the six noisy panels take 680 KB even as 'sub' PNG.
  for t in aces-fitted agx pbr-neutral; do
    log tonemaps $t
    "$B" render --width 432 --height 243 --set render.tonemap=$t --out "$T/cmp_$t.png"
    "$B" render --scene scenes/snell_window.toml --width 432 --height 243 --set render.tonemap=$t --out "$T/cmpw_$t.png"
  done
  ff -i "$T/cmp_aces-fitted.png" -i "$T/cmp_agx.png" -i "$T/cmp_pbr-neutral.png" \
     -i "$T/cmpw_aces-fitted.png" -i "$T/cmpw_agx.png" -i "$T/cmpw_pbr-neutral.png" \
     -filter_complex "[0][1][2]hstack=3[top];[3][4][5]hstack=3[bot];[top][bot]vstack" -pred sub $I/tonemaps.png
}

# --- docs/caustics.md --------------------------------------------------------
caustics() {
  log caustics_off_shallow_noon
  "$B" render --scene scenes/shallow_noon.toml --width 640 --height 360 --set caustics.surface=false --set caustics.volume=false --out $I/caustics_off_shallow_noon.png
  log shallow_noon raw/filtered
  "$B" render --scene scenes/shallow_noon.toml --width 480 --height 270 --out $I/shallow_noon_raw.png
  "$B" render --scene scenes/shallow_noon.toml --width 480 --height 270 --set caustics.denoise_radius_px=1 --out $I/shallow_noon_filtered.png
}

god_rays() {
  log god_rays_off
  # Not referenced by the docs any more (caustics.md used it before the 12-step trio).
  "$B" render --scene scenes/god_rays.toml --width 640 --height 360 --set caustics.volume=false --out $I/god_rays_off.png
  log god_rays_march12 off/raw/accum16
  "$B" render --scene scenes/god_rays.toml --width 480 --height 270 --set render.march_steps=12 --set caustics.volume=false --out $I/god_rays_march12_off.png
  "$B" render --scene scenes/god_rays.toml --width 480 --height 270 --set render.march_steps=12 --out $I/god_rays_march12_raw.png
  "$B" render --scene scenes/god_rays.toml --width 480 --height 270 --set render.march_steps=12 --set render.still_frames=16 --out $I/god_rays_march12_accum16.png
}

# --- docs/rendering.md: forward-scatter blur, off | on, 2x crops of 480x270 ---
forward_blur() {
  log forward_blur
  # The floor (flat) 6 m below the camera, chl 0.4 mg/m^3, under the noon sun.
  local set=(--scene scenes/shallow_noon.toml --width 480 --height 270 --set terrain.kind=flat --set terrain.depth_m=9
             --set camera.pitch_deg=-45 --set water.optics.chl_mg_m3=0.4)
  "$B" render "${set[@]}" --out "$T/fb_off.png"
  "$B" render "${set[@]}" --set render.forward_scatter_blur=true --out "$T/fb_on.png"
  ff -i "$T/fb_off.png" -i "$T/fb_on.png" \
     -filter_complex "[0]crop=240:135,scale=480:270:flags=neighbor[a];[1]crop=240:135,scale=480:270:flags=neighbor[b];[a][b]hstack=2" $I/forward_blur.png
}

# --- README and docs/robotics.md: deep sea, housings, sensors -----------------
deep_sea() {
  log deep_sea
  "$B" render --scene scenes/deep_sea.toml --width 480 --height 270 --out "$T/deep_clear.png"
  "$B" render --scene scenes/deep_sea.toml --width 480 --height 270 --set water.optics.chl_mg_m3=2 --out "$T/deep_murky.png"
  ff -i "$T/deep_clear.png" -i "$T/deep_murky.png" -filter_complex hstack=2 $I/deep_sea.png
}

housings() {
  log housings
  "$B" render --width 320 --height 180 --out "$T/h_none.png"
  "$B" render --width 320 --height 180 --set camera.housing.port=flat --out "$T/h_flat.png"
  "$B" render --width 320 --height 180 --set camera.housing.port=dome --set 'camera.housing.dome_offset_m=[0.0,0.0,0.02]' --out "$T/h_dome.png"
  ff -i "$T/h_none.png" -i "$T/h_flat.png" -i "$T/h_dome.png" -filter_complex hstack=3 $I/housings.png
}

sensors() {
  log sensors
  "$B" render --width 320 --height 180 --out "$T/s_cie.png"
  "$B" render --width 320 --height 180 --set camera.sensor.response=canon-5d-mark-ii --out "$T/s_canon.png"
  "$B" render --width 320 --height 180 --set camera.sensor.response=point-grey-grasshopper2 --out "$T/s_pg.png"
  "$B" render --width 320 --height 180 --set camera.sensor.vignetting=1 --set camera.sensor.noise=true \
      --set camera.sensor.full_well_e=300 --set camera.sensor.read_noise_e=4 --out "$T/s_noise.png"
  ff -i "$T/s_cie.png" -i "$T/s_canon.png" -i "$T/s_pg.png" -i "$T/s_noise.png" \
     -filter_complex "[0][1]hstack=2[top];[2][3]hstack=2[bot];[top][bot]vstack" $I/sensors.png
}

# --- docs/robotics.md: ground-truth channels, previews with numpy ------------
cat > "$T/aov_preview.py" <<'EOF'
# Previews of the ground-truth channels, panels side by side with 4 white pixels between.
#   aov_preview.py geometry DIR OUT.rgb       segmentation | depth | normals
#   aov_preview.py formation DIR XYZ EV OUT.rgb   image | J | B | T
# Photometric channels go through the renderer's display (exposure, AgX,
# crates/world/src/tonemap.rs); T (per CIE X, Y, Z) is shown as R, G, B, sRGB-encoded.
import sys
import numpy as np

def srgb_encode(v):
    v = np.clip(v, 0.0, 1.0)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)

def xyz_from_srgb():
    col = lambda x, y: np.array([x / y, 1.0, (1 - x - y) / y])
    p = np.stack([col(0.64, 0.33), col(0.30, 0.60), col(0.15, 0.06)], axis=1)
    s = np.linalg.solve(p, col(0.3127, 0.3290))
    return p * s

INSET = np.array([[0.842479062253094, 0.0784335999999992, 0.0792237451477643],
                  [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
                  [0.0423756549057051, 0.0784336, 0.879142973793104]])
LO, HI = -12.47393, 4.026069
SIG = [-0.00232, 0.1191, 0.4298, -6.868, 31.96, -40.14, 15.5]

def agx8(xyz, ev):
    rgb = xyz @ np.linalg.inv(xyz_from_srgb()).T * (683.0 / (1.2 * 2.0 ** ev))
    v = np.maximum(rgb, 0.0) @ INSET.T
    x = (np.clip(np.log2(np.maximum(v, 1e-10)), LO, HI) - LO) / (HI - LO)
    y = np.zeros_like(x)
    for c in reversed(SIG):
        y = y * x + c
    out = np.clip(y @ np.linalg.inv(INSET).T, 0.0, 1.0) ** 2.2
    return to8(srgb_encode(out))

def to8(v):
    return np.clip(v * 255.0 + 0.5, 0, 255).astype(np.uint8)

def row(panels):
    h = panels[0].shape[0]
    gap = np.full((h, 4, 3), 255, np.uint8)
    out = [panels[0]]
    for p in panels[1:]:
        out += [gap, p]
    return np.concatenate(out, axis=1)

mode, d = sys.argv[1], sys.argv[2]
if mode == "geometry":
    seg = np.load(f"{d}/segmentation.npy").astype(int)
    colours = np.array([[20, 40, 90], [150, 200, 255], [240, 240, 240], [220, 190, 120], [120, 80, 60]], np.uint8)
    seg_rgb = colours[np.clip(seg, 0, 4)]
    depth = np.load(f"{d}/depth.npy")
    depth_rgb = np.repeat(to8(np.clip(depth / 40.0, 0, 1))[..., None], 3, axis=2)
    n = np.load(f"{d}/normal.npy")
    normal_rgb = np.where(np.abs(n).sum(axis=2, keepdims=True) > 0, to8((n + 1) / 2), 0).astype(np.uint8)
    img, out = row([seg_rgb, depth_rgb, normal_rgb]), sys.argv[3]
else:
    xyz, ev, out = np.load(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
    j = np.load(f"{d}/clean.npy")
    b = np.load(f"{d}/backscatter.npy")
    t = np.load(f"{d}/transmission.npy")
    img = row([agx8(xyz, ev), agx8(j, ev), agx8(b, ev), to8(srgb_encode(t))])
img.tofile(out)
print(f"{img.shape[1]}x{img.shape[0]}")
EOF

aov() {
  log aov_default
  "$B" render --width 320 --height 180 --set camera.pitch_deg=5 --out $I/aov_default_image.png \
      --aov segmentation,depth,normal --aov-dir "$T/aov_default"
  local size
  size=$(python3 "$T/aov_preview.py" geometry "$T/aov_default" "$T/aov_default.rgb")
  ff -f rawvideo -pix_fmt rgb24 -s "$size" -i "$T/aov_default.rgb" $I/aov_default.png
  log aov_formation
  "$B" render --width 320 --height 180 --set water.optics.chl_mg_m3=1 --set camera.pitch_deg=-10 --out "$T/formation.png" \
      --xyz "$T/formation.npy" --aov transmission,backscatter,clean --aov-dir "$T/aov_formation"
  size=$(python3 "$T/aov_preview.py" formation "$T/aov_formation" "$T/formation.npy" 12.5 "$T/aov_formation.rgb")
  ff -f rawvideo -pix_fmt rgb24 -s "$size" -i "$T/aov_formation.rgb" $I/aov_formation.png
}

# --- docs/robotics.md: the worked batch example, first nine items tiled 3x3 ---
batch() {
  log batch
  "$B" batch scenes/sweeps/chlorophyll_by_depth.toml --out "$T/dataset"
  ff -start_number 0 -i "$T/dataset/item-%06d.png" -vf "tile=3x3:padding=4:color=white" -frames:v 1 $I/batch_chlorophyll_by_depth.png
}

# --- README, docs/viewer.md: the viewer under Xvfb ------------------------------
viewer() {
  log viewer
  xvfb-run -a -s "-screen 0 1280x720x24" "$B" view --width 960 --height 540 --render-scale 0.5 --frames 30 --screenshot "$T/viewer.png"
  cp "$T/viewer.png" $I/viewer.png
}

# --- the two videos. `undersea video --out X.mp4` renders the frames into a folder and
# runs exactly the ffmpeg command below; rendering with --frames-dir and encoding here
# gives the same file and keeps the frames for the stills.
encode() { ff -framerate 15 -i "$1/frame_%05d.png" -c:v libx264 -pix_fmt yuv420p -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" "$2"; }

video_default() {
  log video_default
  # = undersea video --seconds 4 --fps 15 --width 480 --height 270 --out docs/demo_default_480x270.mp4
  "$B" video --seconds 4 --fps 15 --width 480 --height 270 --frames-dir "$T/default_frames"
  encode "$T/default_frames" docs/demo_default_480x270.mp4
  cp "$T/default_frames/frame_00000.png" $I/demo_first_frame.png
}

video_dive() {
  log video_dive
  # = undersea video --scene scenes/dive.toml --seconds 8 --fps 15 --width 480 --height 270 --out docs/demo_dive_480x270.mp4
  # (about 40 s a frame on the 2-core VM: over an hour)
  "$B" video --scene scenes/dive.toml --seconds 8 --fps 15 --width 480 --height 270 --frames-dir "$T/dive_frames"
  encode "$T/dive_frames" docs/demo_dive_480x270.mp4
}

dive_frames() {
  log dive_frames
  # Stills of the dive at 0, 3, 4 and 7 s (a still puts the pathed camera on its path
  # at render.time_s: the video's frame at that time, without its temporal history), 2 x 2.
  for t in 0 3 4 7; do
    "$B" render --scene scenes/dive.toml --width 480 --height 270 --time-s $t --out "$T/dive_$t.png" >/dev/null
  done
  ff -i "$T/dive_0.png" -i "$T/dive_3.png" -i "$T/dive_4.png" -i "$T/dive_7.png" \
     -filter_complex "[0][1]hstack=2[top];[2][3]hstack=2[bot];[top][bot]vstack" -pred sub $I/demo_dive_frames.png
}

steps=(plots render_default scenes tonemaps caustics god_rays forward_blur deep_sea housings sensors aov batch viewer dive_frames video_default video_dive)
[ $# -gt 0 ] && steps=("$@")
for s in "${steps[@]}"; do
  declare -F "$s" >/dev/null || { echo "make.sh: no step $s (steps: plots render_default scenes tonemaps caustics god_rays forward_blur deep_sea housings sensors aov batch viewer dive_frames video_default video_dive)" >&2; exit 2; }
done
for s in "${steps[@]}"; do "$s"; done
log done
