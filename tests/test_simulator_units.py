"""The paper's one-movement simulator (``simulate.simulate``): its movement-family units,
each checked alone over a frozen context, and a checked-in golden output of the whole.

Units (``simulate.families``): every family's ``end`` / ``path`` / ``aim`` is run alone on
shots of its own movements (subjects from ant to building) and must move only its own
channel, in the sense its name says: a pan turns left from a fixed point with a fixed lens,
a truck slides along the camera's own X without turning, an arc keeps its distance, a
dolly-zoom holds the subject's size while the distance changes, and so on.

Golden:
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
from lenscraft.simulate import InstructionBatch, compile_codes, simulate
from lenscraft.simulate.context import shot_context
from lenscraft.simulate.families import FAMILIES, FAMILY_OF, End, View
from lenscraft.simulate.framing import box_corners_yaw, occupancy_and_half, project
from lenscraft.subject import CLASS_NAMES, SubjectBatch, sample_subjects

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


# --- the units, one family at a time ---------------------------------------------------------

MT = V.MOVEMENT_INDEX
N_UNIT = 48


def _film_unit(movement, *, moving=False, framing="center", seed=0, n=N_UNIT):
    """Run the family of ``movement`` alone on up to ``n`` compiled shots of it: returns the
    context, the rows' end, positions (n, T, 3), rotation (n, T, 3, 3) and focal (n, T)."""
    rng = np.random.default_rng(seed)
    codes = {k: np.full(n, -1) for k in V.FIELD_KEYS}
    codes["movement.type"] = np.full(n, MT[movement])
    codes["initial.camera_angle"] = rng.integers(0, 3, n)  # low, eye, high
    if movement not in ("follow", "track"):  # these pick their own view (behind, beside)
        codes["initial.subject_view"] = rng.integers(0, len(V.SUBJECT_VIEWS), n)
    codes["initial.shot_size"] = rng.integers(2, 6, n)
    codes["initial.subject_framing"] = np.full(n, V.SUBJECT_FRAMINGS.index(framing))
    compiled = compile_codes(codes, np.full(n, moving), None)
    keep = np.flatnonzero(compiled.valid)
    assert len(keep) >= n // 2, (movement, compiled.reason)
    ins = compiled.instruction.subset(keep)
    cls = rng.integers(0, len(CLASS_NAMES), len(keep))  # ant ... building
    sub = sample_subjects(cls, np.full(len(keep), 1 if moving else 0), 30, 30.0, rng)
    fam = FAMILY_OF[movement]
    ctx = shot_context(ins, sub, 30, 30.0, np.full(len(keep), fam.solves_final))
    rows = np.arange(len(keep))
    end = fam.end(ctx, rows)
    p = np.broadcast_to(3 * ctx.times**2 - 2 * ctx.times**3, (len(rows), ctx.n_frames))  # smooth start and stop
    pos = fam.path(ctx, end, rows, p)
    rot, focal = fam.aim(ctx, end, rows, pos, View.between(ctx, end, p))
    return ctx, end, pos, rot, focal


def _forward(rot):
    return -rot[..., :, 2]  # the camera looks down its -Z


def _still(a, rel=1e-9):
    """a (n, T, ...) the same every frame."""
    scale = np.abs(a).max() + 1e-300
    return np.abs(a - a[:, :1]).max() <= rel * scale


def test_families_cover_every_movement_once_and_the_context_is_frozen():
    assert sorted(n for f in FAMILIES for n in f.names) == sorted(V.MOVEMENT_TYPES)
    ctx, end, pos, rot, focal = _film_unit("dollyIn", n=8)
    n = len(end.position)
    assert pos.shape == (n, 30, 3) and rot.shape == (n, 30, 3, 3) and focal.shape == (n, 30)
    assert isinstance(end, End) and end.ndc.shape == (n, 2)
    with pytest.raises(ValueError):
        ctx.p0[0, 0] = 1.0  # read-only: a unit cannot leak into another family's rows
    with pytest.raises(ValueError):
        ctx.center[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        ctx.final["shot_size"][0] = 0
    # ... while the caller's own arrays stay writable
    ins, sub = ctx.instruction, _load_block(np.load(GOLDEN), "b")[1]
    simulate(ins.subset(np.arange(4)), sub.subset(np.arange(4)), 9, 24.0)
    assert ins.codes["final.shot_size"].flags.writeable and sub.center.flags.writeable


def test_static_holds_position_orientation_and_lens():
    ctx, end, pos, rot, focal = _film_unit("static")
    assert np.array_equal(pos, np.broadcast_to(ctx.p0[:, None], pos.shape))
    np.testing.assert_allclose(rot, np.broadcast_to(ctx.r0[:, None], rot.shape), atol=1e-12)
    assert np.array_equal(focal, np.broadcast_to(ctx.f0_mm[:, None], focal.shape))


@pytest.mark.parametrize("movement, sense", [("panLeft", 1), ("panRight", -1)])
def test_pan_turns_about_the_vertical_from_a_fixed_point(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    assert _still(pos) and _still(focal)
    f0, f1 = _forward(rot[:, 0]), _forward(rot[:, -1])
    turn_y = np.cross(f0, f1)[:, 1]  # + = to the left seen from above
    assert np.all(sense * turn_y > 0)
    # the horizon stays level: the camera's X axis horizontal
    assert np.abs(rot[..., 1, 0]).max() < 1e-6


@pytest.mark.parametrize("movement, sense", [("tiltUp", 1), ("tiltDown", -1)])
def test_tilt_pitches_from_a_fixed_point(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    assert _still(pos) and _still(focal)
    assert np.all(sense * (_forward(rot[:, -1])[:, 1] - _forward(rot[:, 0])[:, 1]) > 0)


@pytest.mark.parametrize("movement, sense", [("dutchLeft", 1), ("dutchRight", -1)])
def test_dutch_rolls_about_the_view_axis(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    assert _still(pos) and _still(focal)
    # the up vector leans to the camera's (start) left for a dutch left
    lean = np.einsum("ni,ni->n", rot[:, -1, :, 1], rot[:, 0, :, 0])
    assert np.all(sense * lean < 0)
    # ... by the instruction's angle, while the framing stays (the view barely turns)
    np.testing.assert_allclose(np.abs(np.arcsin(lean)), np.radians(np.abs(ctx.instruction.dutch_angle_deg)), atol=0.05)
    assert np.all(np.einsum("ni,ni->n", _forward(rot[:, 0]), _forward(rot[:, -1])) > np.cos(np.radians(5)))


@pytest.mark.parametrize("movement, sense", [("zoomIn", 1), ("zoomOut", -1)])
def test_zoom_changes_only_the_lens(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    assert _still(pos)
    # centred: the view only follows the ROI centre (from the start's ROI to the end's)
    for k, roi in ((0, ctx.roi0_center), (-1, ctx.roi1_center)):
        to_roi = (roi - ctx.p0) / np.linalg.norm(roi - ctx.p0, axis=-1, keepdims=True)
        assert np.einsum("ni,ni->n", _forward(rot[:, k]), to_roi).min() > 1 - 1e-9
    ratio = focal[:, -1] / focal[:, 0]
    assert np.all(sense * np.log(ratio) >= -np.log(0.8) - 1e-9)  # DOLLY_MIN_CHANGE
    assert np.all(sense * np.diff(focal, axis=1) >= -1e-12)  # monotonic


@pytest.mark.parametrize("movement, sense", [("dollyIn", -1), ("dollyOut", 1)])
def test_dolly_moves_along_a_line_with_a_fixed_lens(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    assert _still(focal)
    d0 = np.linalg.norm(pos[:, 0] - ctx.roi0_center, axis=-1)
    d1 = np.linalg.norm(pos[:, -1] - ctx.roi1_center, axis=-1)
    assert np.all(sense * np.log(d1 / d0) >= -np.log(0.8) - 1e-6)
    # a straight line (static subject, linear interpolation)
    chord = pos[:, -1] - pos[:, 0]
    off_line = np.linalg.norm(np.cross(pos - pos[:, :1], chord[:, None]), axis=-1) / np.linalg.norm(chord, axis=-1)[:, None]
    assert off_line.max() <= 1e-9 * ctx.size.max()


@pytest.mark.parametrize("movement, axis, sense", [
    ("truckLeft", "x", -1), ("truckRight", "x", 1), ("pedestalUp", "y", 1), ("pedestalDown", "y", -1)])
def test_slide_moves_along_its_axis_without_turning(movement, axis, sense):
    framing = "left" if movement == "truckLeft" else "right" if movement == "truckRight" else "center"
    framing = {"pedestalUp": "bottom", "pedestalDown": "top"}.get(movement, framing)
    ctx, end, pos, rot, focal = _film_unit(movement, framing=framing)
    assert _still(focal) and _still(rot, 1e-12)  # orientation held (static subject)
    move = pos[:, -1] - pos[:, 0]
    along = ctx.r0[:, :, 0] if axis == "x" else np.broadcast_to([0.0, 1.0, 0.0], move.shape)
    dist = np.linalg.norm(move, axis=-1)
    assert np.all(dist > 0)
    assert np.all(sense * np.einsum("ni,ni->n", move, along) > 0.999 * dist)


@pytest.mark.parametrize("movement", ["arcLeft", "arcRight", "craneUp", "craneDown"])
def test_orbit_keeps_its_distance_to_the_roi(movement):
    ctx, end, pos, rot, focal = _film_unit(movement)
    dist = np.linalg.norm(pos - ctx.roi0_center[:, None], axis=-1)
    np.testing.assert_allclose(dist, dist[:, :1] * np.ones_like(dist), rtol=1e-9)
    step = pos[:, 1] - pos[:, 0]
    if movement.startswith("arc"):  # arcLeft: the camera goes to its own left
        sense = -1 if movement == "arcLeft" else 1
        assert np.all(sense * np.einsum("ni,ni->n", step, ctx.r0[:, :, 0]) > 0)
    else:
        sense = 1 if movement == "craneUp" else -1
        assert np.all(sense * (pos[:, -1, 1] - pos[:, 0, 1]) > 0)
    # the lens makes up the size, by at most half the angle travelled
    assert np.abs(np.log(focal[:, -1] / focal[:, 0])).max() <= 0.5 * np.pi + 1e-9


@pytest.mark.parametrize("movement", ["follow", "track"])
def test_ride_travels_with_the_subject_at_its_distance(movement):
    ctx, end, pos, rot, focal = _film_unit(movement, moving=True)
    rel = pos - ctx.center
    np.testing.assert_allclose(np.linalg.norm(rel, axis=-1), np.linalg.norm(rel[:, :1], axis=-1) * np.ones(rel.shape[:2]), rtol=1e-9)
    np.testing.assert_allclose(rel[..., 1], rel[:, :1, 1] * np.ones(rel.shape[:2]), atol=1e-12)
    travel = np.linalg.norm(pos[:, -1] - pos[:, 0], axis=-1)
    assert np.all(travel > 0.5 * np.linalg.norm(ctx.center[:, -1] - ctx.center[:, 0], axis=-1))


@pytest.mark.parametrize("movement, sense", [("dollyOutZoomIn", 1), ("dollyInZoomOut", -1)])
def test_dolly_zoom_holds_the_size_while_the_distance_changes(movement, sense):
    ctx, end, pos, rot, focal = _film_unit(movement)
    d = np.linalg.norm(pos - ctx.roi0_center[:, None], axis=-1)
    assert np.all(sense * np.log(d[:, -1] / d[:, 0]) > 0.1)
    assert np.all(sense * np.log(focal[:, -1] / focal[:, 0]) > 0.1)
    corners = box_corners_yaw(ctx.roi0_center, ctx.roi0_size, ctx.subject_rot0)
    occ = np.stack([occupancy_and_half(project(corners, pos[:, k], rot[:, k], focal[:, k])[0])[0]
                    for k in range(pos.shape[1])], 1)
    assert np.abs(np.log(occ / occ[:, :1])).max() < 0.05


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
