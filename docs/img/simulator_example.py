"""The storyboard and viewer of a real simulator shot (docs/img/preview_simulator.png,
docs/img/viewer_simulator.png), made from the simulator's own calls before `lenscraft shoot`
landed. Run from the repository root:

    python docs/img/simulator_example.py
"""

from lenscraft.language.schema import parse_shot
from lenscraft.preview import render_storyboard
from lenscraft.simulate import compile_shot, simulate
from lenscraft.subject import SubjectBatch
from lenscraft.subject.batch import track_from_spec
from lenscraft.viewer.browser import screenshot

shot = parse_shot({
    "initial": {"camera_angle": "low", "shot_size": "fullShot",
                "subject_view": "threeQuarterFrontLeft", "subject_framing": "right"},
    "movement": {"type": "arcLeft", "speed": "smoothStartStop"},
})
track = track_from_spec({"class": "human", "motion": "linear"}, 48, 24.0, seed=1)
camera = simulate(compile_shot(shot, moving=True), SubjectBatch.from_tracks([track]), 48, 24.0)
traj = camera.trajectory(0, 24.0, track, shot.to_dict())
traj.save("/tmp/simulator_example.json")
render_storyboard(traj, "docs/img/preview_simulator.png")
screenshot("/tmp/simulator_example.json", "docs/img/viewer_simulator.png", frame=24)
