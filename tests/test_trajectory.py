import json

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.trajectory import SubjectTrack, Trajectory


def _traj(rng, t=12, subject=True):
    pos = rng.normal(size=(t, 3)) + [0, 1.5, 4]
    rot = look_at_quat(pos, np.zeros(3))
    subj = SubjectTrack(rng.normal(size=(t, 3)), rng.uniform(0.2, 2.0, (t, 3)), rng.normal(size=t),
                        "dog", rng.normal(size=3) * 0.1, rng.uniform(0.1, 0.4, 3)) if subject else None
    return Trajectory(pos, rot, rng.uniform(18, 120, t), 24.0, sensor_mm=[23.5, 15.6], subject=subj,
                      shot={"movement": {"type": "static"}}, engine="model",
                      extra={"note": {"take": 3}})


def test_file_round_trip(tmp_path, rng):
    for subject in (True, False):
        tr = _traj(rng, subject=subject)
        tr.save(tmp_path / "t.json")
        back = Trajectory.load(tmp_path / "t.json")
        np.testing.assert_allclose(back.position, tr.position)
        np.testing.assert_allclose(back.rotation, tr.rotation)
        np.testing.assert_allclose(back.focal_length_mm, tr.focal_length_mm)
        np.testing.assert_allclose(back.sensor_mm, tr.sensor_mm)
        assert back.fps == 24.0 and back.shot == tr.shot and back.engine == tr.engine
        assert back.extra == tr.extra
        assert (back.subject is None) == (not subject)
        if subject:
            for name in ("center", "size", "yaw", "attention_center", "attention_size"):
                np.testing.assert_allclose(getattr(back.subject, name), getattr(tr.subject, name),
                                           err_msg=name)
            assert back.subject.class_name == tr.subject.class_name
        d = json.loads((tmp_path / "t.json").read_text())
        assert d["format"] == "lenscraft.trajectory" and d["version"] == 1


def test_bad_files_name_the_problem(tmp_path, rng):
    d = _traj(rng).to_dict()
    d["camera"]["rotation"][3] = [0, 0, 0, 2.0]
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    with pytest.raises(InputError, match=r"rotation\[3\]"):
        Trajectory.load(p)
    d = _traj(rng).to_dict()
    d["camera"]["focal_length_mm"] = d["camera"]["focal_length_mm"][:-1]
    p.write_text(json.dumps(d))
    with pytest.raises(InputError, match="focal"):
        Trajectory.load(p)
    p.write_text('{"format": "other"}')
    with pytest.raises(InputError, match="lenscraft import"):
        Trajectory.load(p)


def test_resample_keeps_ends_and_duration(rng):
    tr = _traj(rng, t=30)
    r = tr.resample(n_frames=59)
    assert r.n_frames == 59 and r.duration == pytest.approx(tr.duration)
    np.testing.assert_allclose(r.position[[0, -1]], tr.position[[0, -1]])
    back = r.resample(n_frames=30)
    np.testing.assert_allclose(back.position, tr.position, atol=1e-9)
    assert tr.resample(fps=48).n_frames == 59
