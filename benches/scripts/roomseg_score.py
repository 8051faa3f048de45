"""Independent check of `stam::segment::score`: scores the label images written by
`cargo run --release --example roomseg -- DATA --out OUT --json OUT/scores.json` with NumPy,
SciPy and Pillow, and compares with the Rust figures.

    python benches/scripts/roomseg_score.py ../shared/data/roomseg OUT

Ground truth: 8-connected regions of grey > 250 in <map>_gt_segmentation.png, regions of
100 px or less dropped, in the prediction too. Recall = mean over rooms of the best overlap
over the room; precision = mean over segments of the best overlap over the segment.
"""
import json
import sys
from pathlib import Path

import numpy as np
from PIL import Image
from scipy import ndimage


def grey(path):
    img = Image.open(path)
    a = np.asarray(img.convert("RGBA" if "A" in img.mode or img.mode == "P" else "RGB"), dtype=np.float64)
    return a[..., :3].mean(axis=2)


def score(pred, gt, min_px=100):
    ids, counts = np.unique(pred[pred > 0], return_counts=True)
    keep = ids[counts > min_px]
    pred = np.where(np.isin(pred, keep), pred, 0)
    pairs = (pred.astype(np.int64) << 32) | gt.astype(np.int64)
    mask = (pred > 0) & (gt > 0)
    u, o = np.unique(pairs[mask], return_counts=True)
    p_of, g_of = u >> 32, u & 0xFFFFFFFF
    g_ids, g_sizes = np.unique(gt[gt > 0], return_counts=True)
    p_ids, p_sizes = np.unique(pred[pred > 0], return_counts=True)
    rec = np.mean([o[g_of == g].max(initial=0) / n for g, n in zip(g_ids, g_sizes)])
    prec = np.mean([o[p_of == p].max(initial=0) / n for p, n in zip(p_ids, p_sizes)])
    return rec, prec


def main():
    data, out = Path(sys.argv[1]), Path(sys.argv[2])
    rust = {(r["map"], r["furniture"]): r for r in json.loads((out / "scores.json").read_text())}
    worst = 0.0
    for (m, furn), r in sorted(rust.items()):
        g = grey(data / f"{m}_gt_segmentation.png") > 250
        lab, n = ndimage.label(g, structure=np.ones((3, 3)))
        sizes = ndimage.sum(np.ones_like(lab), lab, index=np.arange(1, n + 1))
        lab = np.where(np.isin(lab, np.arange(1, n + 1)[sizes > 100]), lab, 0)
        pred = np.asarray(Image.open(out / f"{m}{'_furnitures' if furn else ''}_labels.png")).astype(np.int64)
        rec, prec = score(pred, lab)
        ceiling = ""
        if furn:
            # The best recall a labelling of the free cells can reach: each room's free fraction.
            free = grey(data / f"{m}_furnitures.png") >= 250
            fr = [((lab == k) & free).sum() / (lab == k).sum() for k in np.unique(lab[lab > 0])]
            ceiling = f"  recall ceiling {np.mean(fr):.4f}"
        d = max(abs(rec - r["recall"]), abs(prec - r["precision"]))
        worst = max(worst, d)
        print(f"{m:18} {'furn' if furn else '    '} python {rec:.4f} {prec:.4f}  rust {r['recall']:.4f} {r['precision']:.4f}{ceiling}")
    print(f"largest difference {worst:.2e}")


if __name__ == "__main__":
    main()
