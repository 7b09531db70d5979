"""Typed stubs of the native module (python/src/lib.rs)."""

from __future__ import annotations

import os
from typing import Any, Literal, Mapping, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

Value = bool | int | float | str | Sequence["Value"] | Mapping[str, "Value"]

class Scene:
    """A scene: the one settings tree of scene files, the CLI's --set and the viewer."""

    def __init__(self) -> None: ...
    @staticmethod
    def default() -> Scene: ...
    @staticmethod
    def load(path: str | os.PathLike[str], set: Sequence[str] | None = None) -> Scene: ...
    @staticmethod
    def from_toml(text: str) -> Scene: ...
    def set(self, key: str, value: Value) -> None:
        """Set a dotted key (the CLI's --set rule), validated; ValueError names the key and range."""
    def update(self, values: Mapping[str, Value]) -> None: ...
    def with_values(self, values: Mapping[str, Value]) -> Scene: ...
    def __getitem__(self, key: str) -> Any: ...
    def __setitem__(self, key: str, value: Value) -> None: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def copy(self) -> Scene: ...
    def __eq__(self, other: object) -> bool: ...

class Frame:
    """One rendered image and its ground truth (arrays as the CLI's files)."""

    xyz: npt.NDArray[np.float32]
    """Linear CIE XYZ [H, W, 3], W/(m^2 sr): the CLI's --xyz .npy."""
    srgb: npt.NDArray[np.uint8]
    """[H, W, 3] through the scene's exposure and display transform: the CLI's PNG."""
    aov: dict[str, npt.NDArray[np.float32]]
    """The channels asked for: [H, W] (depth, range, segmentation) or [H, W, 3]."""
    camera: dict[str, Any]
    """camera.json: intrinsics, extrinsics, channels, segmentation ids, the scene."""
    pass_ms: dict[str, float]
    width: int
    height: int
    scene: Scene
    def save(self, folder: str | os.PathLike[str], stem: str, format: Literal["npy", "exr"] = "npy") -> None:
        """Write <stem>.png, <stem>.npy (or .exr) and <stem>-aov/ (channels as .npy or .exr, camera.json) into folder."""

class Renderer:
    """The GPU renderer: one device and one render session kept across calls."""

    def __init__(self) -> None:
        """Open the GPU (headless); RuntimeError if the machine has none."""
    @property
    def adapter(self) -> str: ...
    def render(
        self,
        scene: Scene,
        aov: Sequence[str] | None = None,
        camera: Mapping[str, Value] | None = None,
        time_s: float | None = None,
        still: bool = True,
    ) -> Frame:
        """Render scene; camera keys and time_s for this call only; still=False: the next video frame."""
    def last_rebuild(self) -> list[tuple[str, float, bool]]: ...
    def reset_history(self) -> None: ...

def reference(
    scene: Scene,
    spp: int,
    seed: int = 1,
    max_events: int | None = None,
    photons: int | None = None,
    camera: Mapping[str, Value] | None = None,
    time_s: float | None = None,
) -> Frame:
    """The spectral path tracer (CPU) of the same world: `undersea reference`."""

def batch(sweep: str | os.PathLike[str], out: str | os.PathLike[str], shard: tuple[int, int] | None = None) -> str:
    """A sweep file into a dataset folder (`undersea batch`); resumes; returns the summary line."""

def optics(scene: Scene | None = None, depth_m: float = 0.0, wavelengths_nm: Sequence[float] | None = None) -> dict[str, npt.NDArray[np.float64]]:
    """IOPs at depth_m per wavelength: wavelength_nm, a, b, bb, c, kd, a_water, a_phytoplankton, a_cdom [1/m]."""

def ocean(scene: Scene | None = None, time_s: float = 0.0) -> list[dict[str, Any]]:
    """The FFT ocean fields per cascade: patch_m and [N, N] height_m, disp_x_m, disp_z_m, jacobian, [N, N, 3] normal."""

def default_scene_toml() -> str:
    """The default scene with every key commented."""
