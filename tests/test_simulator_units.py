"""The paper's one-movement simulator (``simulate.simulate``): a checked-in golden output.

``tests/data/simulator_v1_golden.npz`` holds a few hundred shots — every movement type,
half around moving subjects from ant to building, a third with the instruction's options
pushed past what the compiler emits (any easing, subject-aware bulges, static location,
visibility, acceleration limits, dutch angles, dolly-zoom ratios) — as the simulator's
*inputs* (instruction and subject arrays) and its outputs at a few frames. The test
re-simulates the inputs, so it depends on nothing but ``simulate`` itself: an edit that
changes what v1 films fails here. Regenerate only on purpose, after such a change is
meant, with ``python tests/test_simulator_units.py --regenerate`` (and say why in the
commit).
"""

from __future__ import annotations

import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from lenscraft.language import vocabulary as V
from lenscraft.simulate import InstructionBatch, simulate
from lenscraft.subject import SubjectBatch

GOLDEN = Path(__file__).parent / "data" / "simulator_v1_golden.npz"
#: (name, shots, frames, fps, rng seed of the hand-held shake)
BLOCKS = (("a", 23 * 12, 30, 30.0, 1), ("b", 23 * 2, 9, 24.0, 2))
#: frames of block "a" whose poses are stored (start, the first step, the middle, the end)
KEPT_FRAMES = (0, 1, 12, 20, 28, 29)
_SUBJECT_FIELDS = ("center", "size", "yaw", "abox_offset", "abox_size", "class_index", "motion_index")
_INSTRUCTION_FIELDS = tuple(f.name for f in fields(InstructionBatch) if f.name not in ("codes", "extra"))


def _kept(name, n_frames):
    return list(KEPT_FRAMES) if name == "a" else list(range(n_frames))


def _load_block(data, name):
    """(InstructionBatch, SubjectBatch) of block ``name`` from the golden file."""
    ins = InstructionBatch(
        codes={k: data[f"{name}/codes/{k}"].astype(np.int64) for k in V.FIELD_KEYS},
        **{f: data[f"{name}/instruction/{f}"] for f in _INSTRUCTION_FIELDS})
    sub = SubjectBatch(**{f: data[f"{name}/subject/{f}"].astype(np.float64) if f in ("center", "yaw")
                          else data[f"{name}/subject/{f}"] for f in _SUBJECT_FIELDS})
    return ins, sub


def _film(ins, sub, n_frames, fps, seed, kept):
    cam = simulate(ins, sub, n_frames, fps, np.random.default_rng(seed))
    return {"position": cam.position[:, kept], "rotation": cam.rotation[:, kept],
            "focal_length_mm": cam.focal_length_mm[:, kept], "speed_filmed": cam.speed_filmed}


@pytest.fixture(scope="module")
def golden():
    return np.load(GOLDEN)


@pytest.mark.parametrize("block", BLOCKS, ids=lambda b: f"{b[0]}-{b[1]}shots-{b[2]}frames")
def test_v1_output_matches_the_golden_file(golden, block):
    name, _, n_frames, fps, seed = block
    ins, sub = _load_block(golden, name)
    got = _film(ins, sub, n_frames, fps, seed, _kept(name, n_frames))
    scale = sub.size.max(-1)[:, None, None]  # positions: relative to the subject's size
    pos, want = got["position"], golden[f"{name}/out/position"]
    assert np.all(np.abs(pos - want) <= 1e-7 * scale + 1e-9), np.abs(pos - want).max()
    # q and -q are one rotation
    q, want_q = got["rotation"], golden[f"{name}/out/rotation"]
    dq = np.minimum(np.abs(q - want_q).max(-1), np.abs(q + want_q).max(-1))
    assert dq.max() <= 1e-7, dq.max()
    np.testing.assert_allclose(got["focal_length_mm"], golden[f"{name}/out/focal_length_mm"], rtol=1e-7)
    np.testing.assert_array_equal(got["speed_filmed"], golden[f"{name}/out/speed_filmed"])


def test_golden_file_covers_every_movement_and_option(golden):
    ins, sub = _load_block(golden, "a")
    assert set(ins.movement_type.tolist()) == set(range(len(V.MOVEMENT_TYPES)))
    assert sub.moving.any() and not sub.moving.all()
    assert np.isfinite(ins.max_acceleration).any() and ins.static_location.any()
    assert (ins.easing == V.EASINGS.index("handHeld")).any()
    assert GOLDEN.stat().st_size < 200_000


def _regenerate() -> None:
    """Write the golden file from the sampler and the simulator as they are now."""
    from lenscraft.dataset.sampling import sample_shots
    from lenscraft.subject import sample_subjects

    out = {}
    for name, n, n_frames, fps, seed in BLOCKS:
        r = np.random.default_rng(2026 + seed)
        draw = sample_shots(n, r)
        ins = draw.compiled.instruction.subset(np.arange(n))
        # a third of the rows: the instruction's options beyond what the compiler emits
        wild = np.flatnonzero(r.random(n) < 1 / 3)
        m = len(wild)
        ins.easing[wild] = r.integers(0, len(V.EASINGS), m)
        ins.interpolation[wild] = r.integers(0, len(V.INTERPOLATIONS), m)
        ins.alpha[wild] = r.uniform(0.0, 1.0, m)
        ins.static_location[wild] = r.random(m) < 0.5
        ins.all_frames_visibility[wild] = r.random(m) < 0.5
        ins.max_acceleration[wild] = np.where(r.random(m) < 0.6, r.uniform(0.3, 10.0, m), np.inf)
        ins.dutch_angle_deg[wild] = r.uniform(-50.0, 50.0, m)
        ins.dolly_zoom_ratio[wild] = r.uniform(0.3, 2.5, m)
        sub = sample_subjects(draw.class_index, draw.motion_index, n_frames, fps, r)
        # the stored tracks are float32; the golden outputs are of exactly those tracks
        sub.center = sub.center.astype(np.float32).astype(np.float64)
        sub.yaw = sub.yaw.astype(np.float32).astype(np.float64)
        for k in V.FIELD_KEYS:
            out[f"{name}/codes/{k}"] = ins.codes[k].astype(np.int8)
        for f in _INSTRUCTION_FIELDS:
            out[f"{name}/instruction/{f}"] = getattr(ins, f)
        for f in _SUBJECT_FIELDS:
            v = getattr(sub, f)
            out[f"{name}/subject/{f}"] = v.astype(np.float32) if f in ("center", "yaw") else v
        for k, v in _film(ins, sub, n_frames, fps, seed, _kept(name, n_frames)).items():
            out[f"{name}/out/{k}"] = v
    GOLDEN.parent.mkdir(exist_ok=True)
    np.savez_compressed(GOLDEN, **out)
    print(f"{GOLDEN}: {GOLDEN.stat().st_size:,} bytes")


if __name__ == "__main__" and "--regenerate" in sys.argv:
    _regenerate()
