"""How far off is a model's initial shot size, per asked size, on the report's test shots?
2026-12-15, docs/training.md "Why L_size".

    python docs/scripts/shot_size_errors.py [WEIGHTS] [N]

Per asked size: the share read right; the median and quartiles of log(occupancy ratio) of
the asked size's ROI at frame 0 (0 = exactly that size; < 0 = too wide, the ROI too small on
screen); the share read wider / tighter. Then, for medium close-up and medium shot, the
"margin" at the simulator's camera: the log distance from the asked size's exact fit to the
nearest other size's (a small margin means a few percent of error reads as a neighbour).
"""
import sys

import numpy as np

from lenscraft.evaluate.adherence import read_shots
from lenscraft.language import vocabulary as V
from lenscraft.model.config import HIGH_FIELD_KEYS
from lenscraft.model.pipeline import load_model, sample
from lenscraft.train import report as R
from lenscraft.train.data import asked_codes, rows_from_simulator

weights = sys.argv[1] if len(sys.argv) > 1 else None
n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
rows = rows_from_simulator(n, R.TEST_SEED)
asked = asked_codes(rows)
out = sample(load_model(weights), asked, R._subject(rows))
a = asked[:, HIGH_FIELD_KEYS.index("initial.shot_size")]
readings = {"model": read_shots(R._shots(out, rows)), "simulator": read_shots(R._shots(R._camera(rows), rows))}
for name, rd in readings.items():
    occ, got = rd["occupancy_ratio"][:, 0], rd["shot_size"][:, 0]  # (B, K), (B,)
    m = a >= 0
    print(f"{name}: initial shot size read right {np.mean(got[m] == a[m]):.3f}")
    lr = np.log(occ[np.arange(n), np.maximum(a, 0)])
    for k, size in enumerate(V.SHOT_SIZES):
        mk = a == k
        if not mk.any():
            continue
        q25, q50, q75 = np.nanpercentile(lr[mk], [25, 50, 75])
        print(f"  {size:16s} n={mk.sum():3d} right={np.mean(got[mk] == k):.2f} log-ratio median {q50:+.3f} "
              f"[{q25:+.3f}, {q75:+.3f}]  wider {np.mean(got[mk] > k):.2f}  tighter {np.mean((got[mk] < k) & (got[mk] >= 0)):.2f}")
occ_m, got_m = readings["model"]["occupancy_ratio"][:, 0], readings["model"]["shot_size"][:, 0]
occ_s = readings["simulator"]["occupancy_ratio"][:, 0]
for size in ("mediumCloseUp", "mediumShot"):
    k = V.SHOT_SIZES.index(size)
    mk = a == k
    other = np.abs(np.log(occ_s[mk]))
    other[:, k] = np.inf
    margin = np.nanmin(other, 1)
    miss = got_m[mk] != k
    print(f"{size}: margin quartiles {np.round(np.nanpercentile(margin, [25, 50, 75]), 3)}; "
          f"median margin of the model's misses {np.nanmedian(margin[miss]):.3f}, of its hits {np.nanmedian(margin[~miss]):.3f}")
