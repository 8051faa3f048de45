#!/usr/bin/env python3
"""Times pyastar2d (C++ A*, via numpy) on the same 100 MovingAI problems per 512x512 map that
`cargo bench --bench planner` solves, for docs/benchmarks.md. Run by hand; the crate and its
tests never need Python.

    pip install pyastar2d numpy
    python3 benches/scripts/pyastar2d_baseline.py [../shared/data/movingai]

pyastar2d scores a diagonal move like an orthogonal one (weight of the cell entered) and cuts
corners, so its paths are not MovingAI-optimal: the script reports how many of its path lengths,
measured as octile lengths, match the stored optimum, next to the times.
"""
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pyastar2d

MAPS = ["8room_000", "maze512-1-0", "random512-10-0", "Berlin_0_512"]
SAMPLE = 100


def read_map(path):
    lines = path.read_text().replace("\r\n", "\n").split("\n")
    h = int(lines[1].split()[1])
    w = int(lines[2].split()[1])
    rows = lines[4 : 4 + h]
    grid = np.full((h, w), np.inf, dtype=np.float32)
    for y, row in enumerate(rows):
        for x, ch in enumerate(row[:w]):
            if ch in ".GS":
                grid[y, x] = 1.0
    return grid


def read_scen(path):
    problems = []
    for line in path.read_text().splitlines()[1:]:
        f = line.split("\t")
        if len(f) == 9:
            problems.append((int(f[4]), int(f[5]), int(f[6]), int(f[7]), float(f[8])))
    step = max(len(problems) // SAMPLE, 1)
    return problems[::step][:SAMPLE]


def octile_length(path):
    total = 0.0
    for (y0, x0), (y1, x1) in zip(path[:-1], path[1:]):
        total += math.sqrt(2.0) if (y0 != y1 and x0 != x1) else 1.0
    return total


def main():
    data = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/movingai")
    print(f"pyastar2d {getattr(pyastar2d, '__version__', '?')}, numpy {np.__version__}")
    print(f"{'map':<16} {'total ms':>9} {'median us':>10} {'optimal':>8}")
    for name in MAPS:
        grid = read_map(data / f"{name}.map")
        problems = read_scen(data / f"{name}.map.scen")
        times, matched = [], 0
        t_all = time.perf_counter()
        for sx, sy, gx, gy, opt in problems:
            t = time.perf_counter()
            path = pyastar2d.astar_path(grid, (sy, sx), (gy, gx), allow_diagonal=True)
            times.append(time.perf_counter() - t)
            if path is not None and abs(octile_length(path) - opt) <= 1e-4:
                matched += 1
        total = (time.perf_counter() - t_all) * 1e3
        print(f"{name:<16} {total:9.1f} {statistics.median(times) * 1e6:10.1f} {matched:5d}/{len(problems)}")


if __name__ == "__main__":
    main()
