"""Peers of `cargo bench --bench rooms`, on one core: scipy's exact EDT
(`ndimage.distance_transform_edt`) and the distance-transform watershed recipe of
scikit-image (markers at the EDT's local maxima, `segmentation.watershed` on -EDT), on the same
maps read the same way (grey >= 250 is free).

    OMP_NUM_THREADS=1 python benches/scripts/roomseg_peers.py ../shared/data/roomseg

Prints the median of 7 runs per map, in milliseconds.
"""
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image
from scipy import ndimage
from skimage.feature import peak_local_max
from skimage.segmentation import watershed


def free_mask(path):
    img = Image.open(path)
    a = np.asarray(img.convert("RGBA" if "A" in img.mode or img.mode == "P" else "RGB"), dtype=np.float64)
    return a[..., :3].mean(axis=2) >= 250


def median_ms(f, n=7):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


def main():
    d = Path(sys.argv[1])
    for name in ["office_g", "office_a_furnitures", "lab_ipa"]:
        free = free_mask(d / f"{name}.png")
        edt_ms = median_ms(lambda: ndimage.distance_transform_edt(free))

        def recipe():
            dist = ndimage.distance_transform_edt(free)
            peaks = peak_local_max(dist, min_distance=10, labels=free)
            markers = np.zeros(free.shape, dtype=np.int32)
            markers[tuple(peaks.T)] = np.arange(1, len(peaks) + 1)
            return watershed(-dist, markers, mask=free)

        ws_ms = median_ms(recipe, n=3)
        print(f"{name:22} {free.shape[1]}x{free.shape[0]}  scipy EDT {edt_ms:8.1f} ms   EDT + skimage watershed {ws_ms:8.1f} ms")


if __name__ == "__main__":
    main()
