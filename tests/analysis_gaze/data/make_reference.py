#!/usr/bin/python3
"""Independent reference for the paper fixation detector (run once; outputs
are committed next to this script).

Writes reference_trace.tsv (a 60 Hz synthetic trace with fixations, drift,
saccades, (0,0) track loss and a dropped-sample gap) and
reference_fixations.tsv (the fixations the paper's rule gives, computed here
with numpy from first principles: view-ray angles by arccos of normalised
dot products, not the C++ atan2 form).

Rules implemented (docs/fixations.md): dt = median of positive timestamp
differences, then mean of differences within [0.5, 1.5] x median; velocity
of sample i from (i-1, i), first sample of a run from (i, i+1), isolated
sample 0; runs break at invalid samples and gaps > 1.5 dt; a saccade
sample (> 15 deg/s) or run break ends a fixation; a sample joins when within
15 px of the running centroid; keep n * dt >= 133 ms.

/usr/bin/python3 make_reference.py   (Debian python3-numpy 1.24; seed fixed)
"""
import numpy as np

W, H, WMM, HMM, D = 1280, 1024, 337.9, 270.3, 609.6
rng = np.random.default_rng(20081)

t, xs, ys = [], [], []
clock = 0.0
period = 1000.0 / 60.0
targets = [(640, 512), (420, 300), (430, 310), (900, 760), (200, 850), (1100, 150),
           (650, 500), (655, 505), (300, 300)]
for k, (cx, cy) in enumerate(targets):
    n = int(rng.integers(5, 30))
    drift = rng.normal(0, 0.8, size=2)
    for i in range(n):
        t.append(clock)
        xs.append(cx + drift[0] * i + rng.normal(0, 1.2))
        ys.append(cy + drift[1] * i + rng.normal(0, 1.2))
        clock += period
    # saccade: 2 samples in flight towards the next target
    if k + 1 < len(targets):
        nx, ny = targets[k + 1]
        for f in (0.33, 0.66):
            t.append(clock)
            xs.append(cx + f * (nx - cx))
            ys.append(cy + f * (ny - cy))
            clock += period
    if k == 3:  # track loss inside the next fixation region
        for _ in range(3):
            t.append(clock); xs.append(0.0); ys.append(0.0); clock += period
    if k == 5:  # a dropped-sample gap of 4 periods
        clock += 4 * period

t = np.array(t)
t_us = np.round(t * 1000).astype(np.int64)
x = np.array(xs); y = np.array(ys)
valid = ~((x == 0) & (y == 0))

with open("reference_trace.tsv", "w") as f:
    f.write("time_us\tx_px\ty_px\n")
    for a, b, c in zip(t_us, x, y):
        f.write(f"{a}\t{b:.4f}\t{c:.4f}\n")
# Re-read at the written precision so both sides see the same numbers.
x = np.array([float(f"{v:.4f}") for v in x]); y = np.array([float(f"{v:.4f}") for v in y])

d = np.diff(t_us)
d = d[d > 0]
med = np.sort(d)[(len(d) - 1) // 2]
band = d[(d >= 0.5 * med) & (d <= 1.5 * med)]
dt = band.mean()

def ray(i):
    return np.array([(x[i] - W / 2) * WMM / W, (y[i] - H / 2) * HMM / H, D])

def angle(a, b):
    ra, rb = ray(a), ray(b)
    c = np.dot(ra, rb) / np.linalg.norm(ra) / np.linalg.norm(rb)
    return np.degrees(np.arccos(min(1.0, c)))

n = len(t_us)
def cont(i):
    return i > 0 and valid[i - 1] and (t_us[i] - t_us[i - 1]) <= 1.5 * dt

vel = np.full(n, np.nan)
for i in range(n):
    if not valid[i]:
        continue
    if cont(i):
        vel[i] = angle(i - 1, i) / ((t_us[i] - t_us[i - 1]) * 1e-6)
    elif i + 1 < n and valid[i + 1] and cont(i + 1):
        vel[i] = angle(i, i + 1) / ((t_us[i + 1] - t_us[i]) * 1e-6)
    else:
        vel[i] = 0.0

fix = []
cur = []
def close():
    global cur
    if cur and len(cur) * dt >= 133e3 * (1 - 1e-9):
        fix.append(list(cur))
    cur = []
for i in range(n):
    if not valid[i] or vel[i] > 15.0:
        close(); continue
    if not cont(i):
        close()
    if cur:
        cxm = x[cur].mean(); cym = y[cur].mean()
        if (x[i] - cxm) ** 2 + (y[i] - cym) ** 2 <= 15.0 ** 2:
            cur.append(i); continue
        close()
    cur = [i]
close()

with open("reference_fixations.tsv", "w") as f:
    f.write(f"# dt_us={dt:.6f} samples={n}\n")
    f.write("first_sample\tsample_count\tonset_us\tduration_ms\tx_px\ty_px\n")
    for s in fix:
        f.write(f"{s[0]}\t{len(s)}\t{t_us[s[0]]}\t{len(s) * dt / 1000:.6f}\t"
                f"{x[s].mean():.6f}\t{y[s].mean():.6f}\n")
print(f"{n} samples, dt {dt:.3f} us, {len(fix)} fixations")
