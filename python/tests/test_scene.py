"""Scene: the settings tree, the --set rule and its validation, against the CLI."""

import pickle

import pytest

import undersea
from conftest import REPO


def test_default_round_trips_through_toml_and_equals_the_cli_scene(cli):
    s = undersea.Scene.default()
    assert undersea.Scene.from_toml(s.to_toml()) == s
    assert s.to_toml() == cli("scene").stdout
    assert pickle.loads(pickle.dumps(s)) == s


def test_a_scene_file_with_sets_equals_the_cli_scene(cli):
    path = REPO / "scenes" / "god_rays.toml"
    sets = ["sun.zenith_deg=40", "camera.position_m=[1.0, -3.0, 2.0]", "terrain.albedo=white"]
    s = undersea.Scene.load(path, set=sets)
    args = ["scene", "--scene", path]
    for a in sets:
        args += ["--set", a]
    assert s.to_toml() == cli(*args).stdout


def test_set_takes_python_values_with_the_cli_rule():
    s = undersea.Scene.default()
    s.set("water.optics.chl_mg_m3", 0.5)
    s["sun.zenith_deg"] = 20
    s.set("camera.position_m", (1.5, -6.0, 0.25))
    s.set("terrain.albedo", "white")
    s.set("render.auto_exposure", False)
    assert s["water.optics.chl_mg_m3"] == 0.5
    assert s["sun.zenith_deg"] == 20.0
    assert s["camera.position_m"] == [1.5, -6.0, 0.25]
    assert s["terrain.albedo"] == "white"
    assert s["render.auto_exposure"] is False
    assert isinstance(s["water"], dict) and "optics" in s["water"]
    # The same as the CLI's strings.
    t = undersea.Scene.default()
    t.update({"water.optics.chl_mg_m3": 0.5, "sun.zenith_deg": 20.0, "camera.position_m": [1.5, -6.0, 0.25], "terrain.albedo": "white", "render.auto_exposure": False})
    assert s == t
    u = undersea.Scene.load(REPO / "scenes" / "default.toml", set=["water.optics.chl_mg_m3=0.5", "sun.zenith_deg=20", "camera.position_m=[1.5,-6.0,0.25]", "terrain.albedo=white", "render.auto_exposure=false"])
    assert u == s


@pytest.mark.parametrize(
    "key,value,cli_value",
    [
        ("water.optics.chl_mg_m3", -1.0, "-1.0"),
        ("sun.zenith_deg", 120.0, "120.0"),
        ("render.width", 0, "0"),
        ("sun.zenit_deg", 10.0, "10.0"),
        ("render.width", "wide", '"wide"'),
        ("camera.position_m", [0.0, 1.0], "[0.0, 1.0]"),
    ],
)
def test_bad_keys_and_values_raise_value_error_with_the_cli_message(cli, key, value, cli_value):
    s = undersea.Scene.default()
    before = s.to_toml()
    with pytest.raises(ValueError) as e:
        s.set(key, value)
    assert s.to_toml() == before, "a refused value must leave the scene unchanged"
    r = cli("scene", "--set", f"{key}={cli_value}", check=False)
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {e.value}"
    assert key.split(".")[-1] in str(e.value)


def test_unknown_keys_on_reading_raise_key_error():
    s = undersea.Scene.default()
    with pytest.raises(KeyError, match="zenit"):
        s["sun.zenit_deg"]
    with pytest.raises(KeyError):
        s["camera.position_m.7"]


def test_the_commented_default_is_the_cli_one(cli):
    assert undersea.default_scene_toml() == cli("scene", "--print-default").stdout


def test_optics_arrays_obey_the_sums_and_grow_with_chlorophyll():
    clear = undersea.Scene.default()
    clear.set("water.optics.chl_mg_m3", 0.05)
    green = clear.with_values({"water.optics.chl_mg_m3": 5.0})
    a, b = undersea.optics(clear, depth_m=5.0), undersea.optics(green, depth_m=5.0)
    n = len(a["wavelength_nm"])
    assert n == 31 and a["wavelength_nm"][0] == 400.0 and a["wavelength_nm"][-1] == 700.0
    for k in ("a", "b", "bb", "c", "kd", "a_water", "a_phytoplankton", "a_cdom"):
        assert a[k].shape == (n,) and a[k].dtype.name == "float64"
    assert abs(a["a"] - (a["a_water"] + a["a_phytoplankton"] + a["a_cdom"])).max() < 1e-12
    assert abs(a["c"] - (a["a"] + a["b"])).max() < 1e-12
    assert (a["kd"] > a["a"]).all(), "K_d exceeds a (the light is not collimated)"
    assert (b["a_phytoplankton"] > a["a_phytoplankton"]).all()
    assert (a["a_water"] == b["a_water"]).all()
    # Pure water absorbs red far more than blue (Pope & Fry 1997: 0.0204/m at 440 nm, 0.41/m at 650 nm).
    i440, i650 = list(a["wavelength_nm"]).index(440.0), list(a["wavelength_nm"]).index(650.0)
    assert 0.005 < a["a_water"][i440] < 0.03 and 0.3 < a["a_water"][i650] < 0.5
    with pytest.raises(ValueError, match="depth_m"):
        undersea.optics(clear, depth_m=-1.0)


def test_ocean_fields_are_arrays_of_a_zero_mean_surface():
    s = undersea.Scene.default()
    s.set("water.surface.wind_mps", 6.0)
    cascades = undersea.ocean(s, time_s=1.0)
    assert len(cascades) >= 1
    import numpy as np

    for c in cascades:
        n = c["height_m"].shape[0]
        assert c["height_m"].shape == (n, n) and c["height_m"].dtype == np.float32
        assert c["normal"].shape == (n, n, 3)
        assert abs(float(c["height_m"].mean())) < 1e-3 * max(1.0, c["patch_m"])
        assert np.allclose(np.linalg.norm(c["normal"], axis=2), 1.0, atol=1e-4)
        assert (c["normal"][..., 1] > 0).all()
    flat = s.with_values({"water.surface.wind_mps": 0.0})
    assert undersea.ocean(flat) == []
