"""Renderer and Frame: arrays and files equal to the CLI's, poses in place, errors."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import undersea
from conftest import REPO

SMALL = ["render.width=40", "render.height=24", "render.still_frames=2"]


def small_scene(*extra):
    return undersea.Scene.load(REPO / "scenes" / "default.toml", set=SMALL + list(extra))


def sets_args(sets):
    out = []
    for s in sets:
        out += ["--set", s]
    return out


def test_every_aov_has_its_dtype_and_shape(renderer):
    s = small_scene()
    f = renderer.render(s, aov=list(undersea.AOVS))
    h, w = 24, 40
    assert (f.height, f.width) == (h, w)
    assert f.xyz.shape == (h, w, 3) and f.xyz.dtype == np.float32
    assert f.srgb.shape == (h, w, 3) and f.srgb.dtype == np.uint8
    assert sorted(f.aov) == sorted(undersea.AOVS)
    for name in ("depth", "range", "segmentation"):
        assert f.aov[name].shape == (h, w) and f.aov[name].dtype == np.float32, name
    for name in ("normal", "transmission", "backscatter", "clean"):
        assert f.aov[name].shape == (h, w, 3) and f.aov[name].dtype == np.float32, name
    # What a person would check: the reef is hit (depth > 0 where range > 0), the
    # normals are unit, transmission is within 0..1, the image is positive.
    hit = f.aov["range"] > 0
    assert hit.mean() > 0.5
    assert (f.aov["depth"][hit] > 0).all() and (f.aov["depth"] <= f.aov["range"] + 1e-4).all()
    assert np.allclose(np.linalg.norm(f.aov["normal"][hit], axis=-1), 1.0, atol=1e-3)
    assert (f.aov["transmission"] >= 0).all() and (f.aov["transmission"] <= 1.0 + 1e-6).all()
    assert (f.xyz >= 0).all() and f.xyz[..., 1].mean() > 0
    assert {c["name"] for c in f.camera["channels"]} == set(undersea.AOVS)
    assert f.camera["width"] == w and f.camera["scene"]["render"]["width"] == w


def test_frame_equals_the_cli_render_bit_for_bit(renderer, cli, tmp_path):
    sets = SMALL + ["water.optics.chl_mg_m3=0.8", "sun.zenith_deg=35"]
    cli("render", "--scene", REPO / "scenes" / "default.toml", *sets_args(sets), "--out", tmp_path / "cli.png", "--xyz", tmp_path / "cli.npy", "--aov", "depth,segmentation,transmission", "--aov-dir", tmp_path / "cli-aov")
    f = renderer.render(small_scene("water.optics.chl_mg_m3=0.8", "sun.zenith_deg=35"), aov=["depth", "segmentation", "transmission"])
    ref = np.load(tmp_path / "cli.npy")
    assert ref.dtype == np.float32 and ref.shape == f.xyz.shape
    assert np.array_equal(f.xyz, ref), f"max difference {np.abs(f.xyz - ref).max()}"
    for name in ("depth", "segmentation", "transmission"):
        assert np.array_equal(f.aov[name], np.load(tmp_path / "cli-aov" / f"{name}.npy")), name
    assert f.camera == json.loads((tmp_path / "cli-aov" / "camera.json").read_text())
    # save() writes the CLI's files, byte for byte.
    f.save(tmp_path / "py", "img")
    assert (tmp_path / "py" / "img.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert (tmp_path / "py" / "img.npy").read_bytes() == (tmp_path / "cli.npy").read_bytes()
    for name in ("depth.npy", "segmentation.npy", "transmission.npy", "camera.json"):
        assert (tmp_path / "py" / "img-aov" / name).read_bytes() == (tmp_path / "cli-aov" / name).read_bytes(), name


def test_save_as_exr_writes_the_cli_exr_files_byte_for_byte(renderer, cli, tmp_path):
    sets = SMALL + ["water.optics.chl_mg_m3=0.8"]
    cli("render", "--scene", REPO / "scenes" / "default.toml", *sets_args(sets), "--out", tmp_path / "cli.png", "--xyz", tmp_path / "cli.exr", "--aov", "depth,normal", "--aov-dir", tmp_path / "cli-aov", "--aov-format", "exr")
    f = renderer.render(small_scene("water.optics.chl_mg_m3=0.8"), aov=["depth", "normal"])
    f.save(tmp_path / "py", "img", format="exr")
    assert (tmp_path / "py" / "img.exr").read_bytes() == (tmp_path / "cli.exr").read_bytes()
    assert not (tmp_path / "py" / "img.npy").exists()
    for name in ("depth.exr", "normal.exr", "camera.json"):
        assert (tmp_path / "py" / "img-aov" / name).read_bytes() == (tmp_path / "cli-aov" / name).read_bytes(), name
    assert [c["file"] for c in json.loads((tmp_path / "py" / "img-aov" / "camera.json").read_text())["channels"]] == ["depth.exr", "normal.exr"]
    with pytest.raises(ValueError, match="format"):
        f.save(tmp_path / "bad", "img", format="tif")
    assert not (tmp_path / "bad").exists()


def test_a_heightmap_scene_loaded_from_another_folder_renders_as_the_cli(renderer, cli, tmp_path, monkeypatch):
    # scenes/bathymetry.toml names its grid relative to itself; loaded from
    # elsewhere, the path is made absolute and the floor is the CLI's, bit for bit.
    monkeypatch.chdir(tmp_path)
    scene = undersea.Scene.load(REPO / "scenes" / "bathymetry.toml", set=SMALL)
    assert scene["terrain.heightmap"] == str((REPO / "scenes" / "bathymetry" / "reef_channel.npy").resolve())
    f = renderer.render(scene, aov=["depth"])
    cli("render", "--scene", REPO / "scenes" / "bathymetry.toml", *sets_args(SMALL), "--out", tmp_path / "cli.png", "--aov", "depth", "--aov-dir", tmp_path / "aov")
    want = np.load(tmp_path / "aov" / "depth.npy")
    assert np.array_equal(f.aov["depth"], want)
    assert (want > 0).mean() > 0.5, "the camera sees the grid's floor"
    # A grid that cannot be read is a ValueError naming the key and the file, not a crash.
    scene.set("terrain.heightmap", str(tmp_path / "missing.npy"))
    with pytest.raises(ValueError, match=r"terrain\.heightmap.*missing\.npy"):
        renderer.render(scene)


def test_the_wreck_scene_renders_its_objects_with_instance_ground_truth_as_the_cli(renderer, cli, tmp_path, monkeypatch):
    # scenes/wreck.toml names its objects and its seabed relative to itself;
    # loaded from elsewhere they resolve, and the instance channel and the
    # per-object boxes are the CLI's.
    monkeypatch.chdir(tmp_path)
    scene = undersea.Scene.load(REPO / "scenes" / "wreck.toml", set=SMALL)
    f = renderer.render(scene, aov=["instance", "semantic"])
    cli("render", "--scene", REPO / "scenes" / "wreck.toml", *sets_args(SMALL), "--out", tmp_path / "cli.png", "--aov", "instance,semantic", "--aov-dir", tmp_path / "aov")
    assert f.aov["instance"].dtype == np.uint32
    assert np.array_equal(f.aov["instance"], np.load(tmp_path / "aov" / "instance.npy"))
    labels = [o["label"] for o in f.camera["objects"]]
    assert labels == ["wreck", "crate"]
    wreck = f.camera["objects"][0]
    assert wreck["pixels"] == int((f.aov["instance"] == 1).sum()) > 0, "the wreck is in view"
    x0, y0, x1, y1 = wreck["bbox_px"]
    ys, xs = np.nonzero(f.aov["instance"] == 1)
    assert (x0, y0, x1, y1) == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
    assert set(np.unique(f.aov["semantic"])) <= {0.0, 1.0, 2.0}


def test_a_new_pose_renders_in_place_as_a_fresh_session_would(renderer):
    s = small_scene()
    renderer.render(s)
    built = renderer.last_rebuild()
    pose = {"position_m": [2.0, -6.0, -1.0], "yaw_deg": 40.0, "pitch_deg": -25.0}
    moved = renderer.render(s, camera=pose, aov=["depth"])
    assert renderer.last_rebuild() == built, "a camera change must not rebuild the scene's resources"
    fresh = undersea.Renderer().render(s.with_values({f"camera.{k}": v for k, v in pose.items()}), aov=["depth"])
    assert np.array_equal(moved.xyz, fresh.xyz)
    assert np.array_equal(moved.aov["depth"], fresh.aov["depth"])
    assert moved.camera["position_m"] == [2.0, -6.0, -1.0]
    assert not np.array_equal(moved.xyz, renderer.render(s).xyz)
    # A bad pose is refused by the scene's validation, naming the key.
    with pytest.raises(ValueError, match="pitch_deg"):
        renderer.render(s, camera={"pitch_deg": 300.0})
    with pytest.raises(ValueError, match="aov: unknown channel 'colour'"):
        renderer.render(s, aov=["colour"])


def test_video_frames_reuse_the_history_like_undersea_video(renderer, cli, tmp_path):
    """still=False is the CLI video's frame: the same images as `undersea video --frames-dir`."""
    sets = SMALL + ["render.auto_exposure=false"]
    cli("video", "--scene", REPO / "scenes" / "default.toml", *sets_args(sets), "--seconds", "0.1", "--fps", "30", "--frames-dir", tmp_path / "frames")
    s = small_scene("render.auto_exposure=false")
    r = undersea.Renderer()
    for i in range(3):
        f = r.render(s, time_s=i / 30.0, still=False)
        f.save(tmp_path / "py", f"frame_{i:05}")
        assert (tmp_path / "py" / f"frame_{i:05}.png").read_bytes() == (tmp_path / "frames" / f"frame_{i:05}.png").read_bytes(), i


def test_reference_equals_the_cli_reference(cli, tmp_path):
    sets = ["render.width=12", "render.height=8", "water.surface.wind_mps=0"]
    cli("reference", "--scene", REPO / "scenes" / "default.toml", *sets_args(sets), "--spp", "2", "--seed", "5", "--xyz", tmp_path / "ref.npy")
    f = undersea.reference(undersea.Scene.load(REPO / "scenes" / "default.toml", set=sets), spp=2, seed=5)
    assert np.array_equal(f.xyz, np.load(tmp_path / "ref.npy"))
    with pytest.raises(ValueError, match="spp"):
        undersea.reference(undersea.Scene.default(), spp=0)


def test_batch_shards_equal_the_cli_batch(cli, tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'scene = "{REPO / "scenes" / "default.toml"}"\nset = ["render.width=16", "render.height=10", "render.still_frames=1"]\n[grid]\n"camera.position_m" = [[0.0, -4.0, 0.0], [1.0, -6.0, 0.0], [2.0, -8.0, 1.0]]\n')
    cli("batch", sweep, "--out", tmp_path / "cli")
    for i in (1, 2):
        line = undersea.batch(sweep, tmp_path / "py", shard=(i, 2))
        assert f"shard {i}/2" in line
    assert "all" in undersea.batch(sweep, tmp_path / "py", shard=(1, 2)), "a rerun resumes: nothing left to render"
    for k in range(3):
        name = f"item-{k:06}.npy"
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    with pytest.raises(ValueError, match="shard"):
        undersea.batch(sweep, tmp_path / "bad", shard=(3, 2))
    # The example dataset class reads both shards' manifests, in item order.
    sys.path.insert(0, str(REPO / "python" / "examples"))
    from dataset import UnderseaDataset

    ds = UnderseaDataset(tmp_path / "py")
    assert len(ds) == 3 and [ds[k]["id"] for k in range(3)] == [f"item-{k:06}" for k in range(3)]
    assert ds[1]["xyz"].shape == (10, 16, 3) and ds[1]["params"]["camera.position_m"] == [1.0, -6.0, 0.0]


def run_python(code, cwd, env=None, **kw):
    # From another folder: python/undersea (the sources) must not shadow the installed package.
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, env={**os.environ, **(env or {})}, **kw)


def test_no_gpu_adapter_is_a_clear_runtime_error(tmp_path):
    # No Vulkan driver to load: wgpu finds no adapter.
    r = run_python("import undersea\ntry:\n    undersea.Renderer()\nexcept RuntimeError as e:\n    print('RuntimeError:', e)\n", tmp_path, env={"VK_ICD_FILENAMES": "/nonexistent.json", "VK_DRIVER_FILES": "/nonexistent.json", "WGPU_BACKEND": "vulkan"}, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "RuntimeError: no GPU adapter found" in r.stdout and "mesa-vulkan-drivers" in r.stdout, r.stdout


def test_ctrl_c_interrupts_a_long_reference_render(tmp_path):
    code = (
        "import undersea, time\n"
        "s = undersea.Scene.default()\n"
        "s.update({'render.width': 320, 'render.height': 180})\n"
        "print('start', flush=True)\n"
        "t = time.time()\n"
        "try:\n"
        "    undersea.reference(s, spp=100000)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', round(time.time() - t, 1), flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    assert p.stdout.readline().strip() == "start"
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    t0 = time.time()
    out, err = p.communicate(timeout=60)
    assert "interrupted after" in out, (out, err)
    assert time.time() - t0 < 10.0, "Ctrl-C must return within seconds"
