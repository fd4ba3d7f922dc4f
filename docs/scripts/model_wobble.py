"""How much a model's frames wobble: on four 30-frame v1 shots (static, dolly in, pan left,
arc left around the default person), the mean change of the camera's turn rate per frame
(mrad) and of its velocity per frame (mm), for the simulator and each weights file given
(none: the shipped weights). 2026-12-17, docs/training.md "Short CPU runs".

    python docs/scripts/model_wobble.py [WEIGHTS ...]
"""
import os
import sys

import numpy as np
from scipy.spatial.transform import Rotation

import lenscraft

SHOTS = ("static", "dollyIn", "panLeft", "arcLeft")


def wobble(traj):
    turn = (Rotation.from_quat(traj.rotation[1:]) * Rotation.from_quat(traj.rotation[:-1]).inv()).as_rotvec()
    return (np.linalg.norm(np.diff(turn, axis=0), axis=1).mean() * 1e3,
            np.linalg.norm(np.diff(traj.position, 2, axis=0), axis=1).mean() * 1e3)


def row(name, film):
    cells = [wobble(film({"movement": {"type": m}, "frames": 30})) for m in SHOTS]
    print(f"| {name} | " + " | ".join(f"{a:.1f} / {b:.1f}" for a, b in cells) + " |")


print("| mrad / mm per frame | " + " | ".join(SHOTS) + " |")
print("|---" * (len(SHOTS) + 1) + "|")
row("simulator", lambda s: lenscraft.shoot(s))
for w in sys.argv[1:] or [None]:
    if w is not None:
        os.environ["LENSCRAFT_MODEL_WEIGHTS"] = w
    row(w or "shipped", lambda s: lenscraft.shoot(s, engine="model"))
