#!/usr/bin/env python3
"""Times pyastar2d (C++ A*, via numpy) on the same 100 MovingAI problems per 512x512 map that
`cargo bench --bench planner` solves, for docs/benchmarks.md. Run by hand; the crate and its
tests never need Python.

    pip install pyastar2d numpy
    python3 benches/scripts/pyastar2d_baseline.py [../shared/data/movingai] [--repeat N] [--maps A,B]

With --repeat N each problem is solved N times in a row and its fastest time kept, as
`stam movingai --repeat N` does (on a shared machine the minimum is the least disturbed figure).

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
    args = sys.argv[1:]
    repeat = 1
    if "--repeat" in args:
        k = args.index("--repeat")
        repeat = int(args[k + 1])
        if repeat < 1:
            sys.exit("--repeat must be at least 1")
        del args[k : k + 2]
    maps = MAPS
    if "--maps" in args:
        k = args.index("--maps")
        maps = args[k + 1].split(",")
        del args[k : k + 2]
    data = Path(args[0] if args else "../shared/data/movingai")
    print(f"pyastar2d {getattr(pyastar2d, '__version__', '?')}, numpy {np.__version__}, repeat {repeat}")
    print(f"{'map':<16} {'total ms':>9} {'median us':>10} {'summed ms':>10} {'optimal':>8}")
    for name in maps:
        grid = read_map(data / f"{name}.map")
        problems = read_scen(data / f"{name}.map.scen")
        times, matched = [], 0
        t_all = time.perf_counter()
        for sx, sy, gx, gy, opt in problems:
            best = math.inf
            for _ in range(repeat):
                t = time.perf_counter()
                path = pyastar2d.astar_path(grid, (sy, sx), (gy, gx), allow_diagonal=True)
                best = min(best, time.perf_counter() - t)
            times.append(best)
            if path is not None and abs(octile_length(path) - opt) <= 1e-4:
                matched += 1
        total = (time.perf_counter() - t_all) * 1e3
        median = statistics.median(times) * 1e6
        print(f"{name:<16} {total:9.1f} {median:10.1f} {sum(times) * 1e3:10.1f} {matched:5d}/{len(problems)}")


if __name__ == "__main__":
    main()
