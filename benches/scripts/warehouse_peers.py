#!/usr/bin/env python3
"""The peers of `cargo bench --bench live` on nav2's warehouse map, for docs/benchmarks.md:

- inflation: scipy's exact Euclidean distance transform of the free space, then costmap_2d's
  formula (lethal 254, inscribed 253, 252·exp(−k·(d − r)) out to the inflation radius), as
  `stam::costmap::costmap` computes it, with the TurtleBot3's inscribed radius;
- field of view: python-tcod's `compute_fov` (libtcod, C) with symmetric shadowcasting and
  with libtcod's basic ray casting, from the same point, radius 10 m.

The map is read as nav2's map_io reads it (trinary, unknown = obstacle, as stam's default).
Each figure is the median of --repeat runs. Run by hand; the crate never needs Python.

    python3 -m venv ~/peers && ~/peers/bin/pip install numpy scipy tcod
    ~/peers/bin/python benches/scripts/warehouse_peers.py [../shared/data] [--repeat 15]
"""
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
import tcod
from tcod import libtcodpy
from scipy import ndimage

args = [a for a in sys.argv[1:] if not a.startswith("--")]
repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 15
data = Path(args[0] if args else "../shared/data")


def read_pgm(path):
    raw = path.read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while raw[pos : pos + 1].isspace():
            pos += 1
        if raw[pos : pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while not raw[end : end + 1].isspace():
            end += 1
        fields.append(raw[pos:end])
        pos = end
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(raw[pos + 1 : pos + 1 + w * h], dtype=np.uint8).reshape(h, w)


img = read_pgm(data / "rosmaps" / "warehouse.pgm")
res, origin = 0.03, (-15.1, -25.0)
occ = 1.0 - img.astype(np.float32) / 255.0
free = occ <= 0.1  # free_thresh; everything else (occupied, unknown) is an obstacle
inscribed, inflation_radius, k = 0.105, 0.55, 10.0  # TurtleBot3 Burger, the world's robot


def inflate():
    d = ndimage.distance_transform_edt(free) * res
    cost = np.where(d <= inflation_radius, 252.0 * np.exp(-k * (d - inscribed)), 0.0)
    cost = np.where(d <= inscribed, 253.0, cost)
    return np.where(d <= 0.0, 254.0, cost) / 254.0


def median_ms(f):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


# The target of the bench world: alice at (0, 0); row 0 of the image is the top.
col = int((0.0 - origin[0]) / res)
row = img.shape[0] - 1 - int((0.0 - origin[1]) / res)
radius = int(10.0 / res)
transparent = free.copy()
print(f"scipy {scipy.__version__}, tcod {tcod.__version__}, numpy {np.__version__}; map {img.shape[1]}x{img.shape[0]}")
print(f"inflation (scipy EDT + costmap_2d formula): {median_ms(inflate):.2f} ms")
for name, algo in [("symmetric shadowcasting", libtcodpy.FOV_SYMMETRIC_SHADOWCAST), ("basic", libtcodpy.FOV_BASIC)]:
    f = lambda: tcod.map.compute_fov(transparent, (row, col), radius, light_walls=False, algorithm=algo)
    seen = int(f().sum())
    print(f"tcod compute_fov {name}, radius {radius} cells: {median_ms(f):.2f} ms ({seen} cells seen)")
