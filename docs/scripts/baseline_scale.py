"""Baseline alignment and per-frame camera step by subject size, on 256 test shots of a
dataset (is their poor showing the metre representation or a bug?). 2026-12-14, docs/results.md.

    python docs/scripts/baseline_scale.py DATA_DIR
"""
import sys
import numpy as np
from lenscraft.evaluate.judge import dataset_pairs, load_judge
from lenscraft.evaluate.metrics import alignment_scores
from lenscraft.evaluate.baselines import load_baseline
from lenscraft.evaluate.report import _with_camera
judge = load_judge()
test = dataset_pairs(sys.argv[1], "test")
idx = np.random.default_rng(0).choice(len(test), 256, replace=False)
pairs = test.subset(np.sort(idx))
s = pairs.shots
size = s.subject_size.max(-1)
text = judge.embed_texts(pairs.captions)
ref = alignment_scores(judge.embed_shots(s), text)
for kind in ("et", "ccd"):
    m = load_baseline(kind)
    kw = {"steps": 100} if kind == "ccd" else {}
    try:
        pos, rot, foc = m.generate(s, pairs.captions, seed=0, **kw)
    except TypeError:
        pos, rot, foc = m.generate(s, pairs.captions, seed=0)
    shots = _with_camera(pairs, pos, rot, foc)
    al = alignment_scores(judge.embed_shots(shots), text)
    step = np.linalg.norm(np.diff(pos, axis=1), axis=-1).mean(1)
    ref_step = np.linalg.norm(np.diff(s.position, axis=1), axis=-1).mean(1)
    print(kind)
    for lo, hi in ((0, 0.3), (0.3, 1.0), (1.0, 3.0), (3.0, 1e9)):
        sel = (size >= lo) & (size < hi)
        if sel.any():
            print(f"  subject size {lo}-{hi} m: n={sel.sum():3d}  alignment {al[sel].mean():6.2f} (ref {ref[sel].mean():6.2f})"
                  f"  mean step {np.median(step[sel]):.3f} m (ref {np.median(ref_step[sel]):.3f} m)")
