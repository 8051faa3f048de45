#!/usr/bin/env python3
"""scikit-learn's mean log-likelihood at k = 8 on a following data set, for random_state
0..N-1, to set beside `stam learn fit --seed s` (docs/benchmarks.md, "The log-likelihood
condition"). Run by hand; the crate never needs Python.

    stam simulate worlds/apartment.ron --steps 10000 --seed 1 --out following.csv
    python3 benches/scripts/sklearn_seeds.py following.csv [N=8]
"""
import sys

import numpy as np
from sklearn.mixture import GaussianMixture

F = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)[:, 1:7]
for rs in range(int(sys.argv[2]) if len(sys.argv) > 2 else 8):
    g = GaussianMixture(8, covariance_type="full", init_params="kmeans", reg_covar=1e-6, tol=1e-3,
                        max_iter=100, n_init=5, random_state=rs).fit(F)
    print(f"random_state {rs}: mean log-likelihood {g.score(F):.5f}, converged {g.converged_}, {g.n_iter_} iterations")
