#!/usr/bin/env python3
"""Float64 NumPy reference of FreMEn on the L-CAS door benchmark, timed.

The same protocol as `stam temporal fit` + `stam temporal eval` (docs/temporal.md): periods
T/k, k = 1..84, T = 7 days; p0 the training mean; X_k = sum (s - p0) exp(i w_k t);
p(t) = p0 + sum_j 2 A_j cos(w_j t - phi_j) clipped to [0.01, 0.99]; a 24-bin histogram of the
hour of day (UTC). Prints the mean MSE over test weeks 1-9 per model and the median fit time
(the spectrum of the 96 480 training observations), so that it can be set beside
`cargo bench --bench temporal` in the same session.

    python3 benches/scripts/fremen_door.py [DATA_DIR]

DATA_DIR defaults to ../shared/data/temporal/greg_door_2016_min beside the repository.
Needs numpy only; run it from a virtual environment outside the repository.
"""
import os
import sys
import time

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
default = os.path.join(here, "..", "..", "..", "shared", "data", "temporal", "greg_door_2016_min")
d = sys.argv[1] if len(sys.argv) > 1 else default
train = np.loadtxt(os.path.join(d, "training_data.txt"))
t, s = train[:, 0], train[:, 1]
T, K = 7 * 86400.0, 84
omega = 2 * np.pi / (T / np.arange(1, K + 1))


def fit():
    p0 = s.mean()
    x = ((s - p0)[None, :] * np.exp(1j * omega[:, None] * t[None, :])).sum(axis=1)
    return p0, np.abs(x) / len(s), np.angle(x)


times = []
for _ in range(7):
    t0 = time.perf_counter()
    p0, amp, phase = fit()
    times.append(time.perf_counter() - t0)
order = np.argsort(-amp)
hour = ((t % 86400) // 3600).astype(int)
hist = np.array([s[hour == b].mean() for b in range(24)])
mse = {m: [] for m in range(6)}
mse_hist = []
for w in range(1, 10):
    tt = np.loadtxt(os.path.join(d, f"test_times_{w}.txt"))
    ss = np.loadtxt(os.path.join(d, f"test_data_{w}.txt"))
    for m in range(6):
        p = np.full(len(tt), p0)
        for j in order[:m]:
            p += 2 * amp[j] * np.cos(omega[j] * tt - phase[j])
        mse[m].append(((np.clip(p, 0.01, 0.99) - ss) ** 2).mean())
    mse_hist.append(((hist[((tt % 86400) // 3600).astype(int)] - ss) ** 2).mean())
print("strongest periods (h):", ", ".join(f"{T / (k + 1) / 3600:.1f}" for k in order[:5]))
print(f"static mean      {np.mean(mse[0]):.5f}")
print(f"24-bin histogram {np.mean(mse_hist):.5f}")
for m in range(1, 6):
    print(f"FreMEn order {m}   {np.mean(mse[m]):.5f}")
print(f"fit of {len(s)} observations over {K} periods: median {np.median(times) * 1e3:.1f} ms "
      f"(numpy {np.__version__}, {len(times)} runs)")
