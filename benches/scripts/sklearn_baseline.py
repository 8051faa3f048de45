#!/usr/bin/env python3
"""Times scikit-learn GaussianMixture and a vectorised numpy grid evaluation on the same data
as `cargo bench --bench learn`, for docs/benchmarks.md. Run by hand; the crate never needs
Python.

    pip install scikit-learn numpy
    python3 benches/scripts/sklearn_baseline.py [../shared/reference] [following.csv]

The optional second argument is a following data set of the same shape, made by
`stam simulate worlds/apartment.ron --steps 10000 --seed 1 --out following.csv` (its six raw
columns are fitted, as `cargo bench --bench learn` fits `fit-following-…`).
"""
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from sklearn.mixture import GaussianMixture

ref = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/reference")
X = np.loadtxt(ref / "mix6d_n10000.csv", delimiter=",", skiprows=1)


def fit_all(n_init, tol=1e-3):
    bics = []
    for k in range(1, 9):
        g = GaussianMixture(k, covariance_type="full", init_params="kmeans", reg_covar=1e-6, tol=tol,
                            max_iter=100, n_init=n_init, random_state=0).fit(X)
        bics.append(g.bic(X))
    return bics


def timed(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


t, bics = timed(lambda: fit_all(5), 3)
print(f"sklearn fit k=1..8 n_init=5 tol=1e-3: median {t * 1e3:.0f} ms, best k {int(np.argmin(bics)) + 1}, BIC {min(bics):.1f}")
g4 = GaussianMixture(4, covariance_type="full", n_init=5, random_state=0).fit(X)
t, _ = timed(lambda: g4.score_samples(X), 20)
print(f"sklearn score_samples k=4 n=10000: median {t * 1e3:.2f} ms")

if len(sys.argv) > 2:
    F = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1)[:, 1:7]

    def fit_following():
        best = None
        for k in range(1, 9):
            g = GaussianMixture(k, covariance_type="full", init_params="kmeans", reg_covar=1e-6, tol=1e-3,
                                max_iter=100, n_init=5, random_state=0).fit(F)
            b = g.bic(F)
            if best is None or b < best[0]:
                best = (b, k, g.score(F))
        return best

    t, (bic, k, ll) = timed(fit_following, 3)
    print(f"sklearn following {F.shape[0]}x{F.shape[1]} fit k=1..8 n_init=5 tol=1e-3: median {t * 1e3:.0f} ms, "
          f"best k {k}, BIC {bic:.1f}, mean log-likelihood {ll:.4f}")

grid = json.loads((ref / "gmr_grid_k8.json").read_text())
c = grid["conditional"]
w, mu, cov = np.array(c["priors"]), np.array(c["means"]), np.array(c["covariances"])
xs = (np.arange(1000) + 0.5) * 0.01
XX, YY = np.meshgrid(xs, xs)
P = np.stack([XX.ravel(), YY.ravel()], axis=1)


def numpy_grid():
    # The quadratic form written out for 2-D: no einsum, one exp per cell and component.
    x, y = P[:, 0], P[:, 1]
    dens = np.zeros(len(P))
    for k in range(len(w)):
        (sxx, sxy), (_, syy) = cov[k]
        det = sxx * syy - sxy * sxy
        a, b, c2 = syy / det, -sxy / det, sxx / det
        dx, dy = x - mu[k][0], y - mu[k][1]
        dens += (w[k] / (2 * np.pi * np.sqrt(det))) * np.exp(-0.5 * (a * dx * dx + 2 * b * dx * dy + c2 * dy * dy))
    return dens


t, dens = timed(numpy_grid, 10)
print(f"numpy grid 1000x1000 k=8: median {t * 1e3:.1f} ms, checksum {dens.sum():.8f} (reference {grid['checksum']:.8f})")
