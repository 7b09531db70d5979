"""Undersea: a real-time, physically based renderer of underwater scenes.

The package drives the same crates as the ``undersea`` command line:

- :class:`Scene` — the one settings tree (scene files, ``--set``, the viewer's
  panel): ``Scene.default()``, ``Scene.load(path)``, ``scene.set(key, value)``,
  ``scene[key]``, ``scene.to_toml()``;
- :class:`Renderer` — the GPU render session kept across calls;
  ``renderer.render(scene, aov=[...], camera={...})`` returns a :class:`Frame`
  whose ``xyz``, ``srgb`` and ``aov`` are numpy arrays;
- :func:`optics`, :func:`ocean` — the water's optical properties and the FFT
  ocean fields as arrays; :func:`reference` — the spectral path tracer;
  :func:`batch` — a sweep into a dataset folder, sharded for a cluster.

See docs/python.md for a worked example and how the arrays map to the CLI's files.
"""

from ._undersea import (  # noqa: F401
    Frame,
    Renderer,
    Scene,
    __version__,
    batch,
    default_scene_toml,
    ocean,
    optics,
    reference,
)

#: The ground-truth channels a render can return (``Renderer.render(aov=...)``).
AOVS = ("depth", "range", "normal", "segmentation", "transmission", "backscatter", "clean")

__all__ = [
    "AOVS",
    "Frame",
    "Renderer",
    "Scene",
    "__version__",
    "batch",
    "default_scene_toml",
    "ocean",
    "optics",
    "reference",
]
