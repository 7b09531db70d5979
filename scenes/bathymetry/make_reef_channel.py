#!/usr/bin/env python3
"""Writes reef_channel.npy: the example bathymetry of scenes/bathymetry.toml.

Made by the project (no survey data; CC0 like the rest of scenes/): a shelf
sloping from 19 m to 11 m depth over 96 m along +z, a winding sand channel
2.5 m deep down its middle, a rocky ridge with boulders on its east bank,
dunes of 0.4 m and sand ripples of 1.2 m wavelength. 193 x 193 samples at
0.5 m (rows along z, columns along x), float32 elevations in metres, negative
below the sea surface. Run it again to rebuild the file bit for bit.
"""
import pathlib

import numpy as np

n, side_m = 193, 96.0
c = np.linspace(-side_m / 2, side_m / 2, n)
x, z = np.meshgrid(c, c)  # x along columns, z along rows
rng = np.random.default_rng(7)

y = -9.0 + 3.5 * (z / (side_m / 2))  # the shelf: -12.5 m at z = -48, -5.5 m at z = +48
centre = 9.0 * np.sin(z / 14.0) - 4.0
y -= 2.5 * np.exp(-(((x - centre) / 5.0) ** 2))  # the channel
ridge = 3.0 * np.exp(-(((x - centre - 17.0) / 6.0) ** 2)) * (0.6 + 0.4 * np.sin(z / 9.0 + 1.0))
y += ridge
for _ in range(40):  # boulders on the ridge
    bz = rng.uniform(-45, 45)
    bx = 9.0 * np.sin(bz / 14.0) - 4.0 + 17.0 + rng.normal(0, 4.0)
    r = rng.uniform(0.8, 2.2)
    d2 = ((x - bx) ** 2 + (z - bz) ** 2) / r**2
    y += 0.7 * r * np.clip(1.0 - d2, 0.0, None) ** 2
y += 0.4 * np.sin(0.21 * x + 0.35 * z) * np.sin(0.13 * z - 0.05 * x + 2.0)  # dunes
sand = np.exp(-(((x - centre) / 9.0) ** 2))
y += 0.06 * sand * np.sin(2 * np.pi * (0.9 * z + 0.45 * x) / 1.2)  # ripples in the channel
out = pathlib.Path(__file__).with_name("reef_channel.npy")
np.save(out, y.astype(np.float32))
print(f"{out}: {n} x {n}, {y.min():.2f} ... {y.max():.2f} m")
