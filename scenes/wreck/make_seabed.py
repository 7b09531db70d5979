#!/usr/bin/env python3
"""Writes seabed.npy: the floor of scenes/wreck.toml.

Made by the project (no survey data; CC0 like the rest of scenes/): a sand
plain sloping from 24 m to 19 m depth over 64 m along +x, long sand waves of
0.3 m, ripples of 0.9 m wavelength, and the scour a wreck digs: a trough
0.8 m deep along the hull's line (the hull lies at the origin, its keel along
the direction 20 deg from +z toward +x) with the sand heaped 0.4 m on its lee
side. 129 x 129 samples at 0.5 m (rows along z, columns along x), float32
elevations in metres, negative below the sea surface. Run it again to
rebuild the file bit for bit.
"""
import pathlib

import numpy as np

n, side_m = 129, 64.0
c = np.linspace(-side_m / 2, side_m / 2, n)
x, z = np.meshgrid(c, c)  # x along columns, z along rows
y = -21.5 + 2.5 * (x / (side_m / 2))
y += 0.3 * np.sin(2 * np.pi * (0.8 * x + 0.6 * z) / 11.0)
y += 0.05 * np.sin(2 * np.pi * (0.6 * x - 0.8 * z) / 0.9)
a = np.radians(20.0)
along = x * np.sin(a) + z * np.cos(a)
across = x * np.cos(a) - z * np.sin(a)
hull = np.exp(-((along / 9.0) ** 6))
y -= 0.8 * hull * np.exp(-((across / 3.5) ** 2))
y += 0.4 * hull * np.exp(-(((across - 5.0) / 2.5) ** 2))
np.save(pathlib.Path(__file__).resolve().parent / "seabed.npy", y.astype(np.float32))
