"""The storyboard and viewer of a three-beat sequence with a cut, filmed by `lenscraft shoot`
(docs/img/preview_sequence.png, docs/img/viewer_sequence.png). Run from the repository root:

    python docs/img/sequence_example.py
"""

import json
import subprocess
from pathlib import Path

from lenscraft.viewer.browser import screenshot

SPEC = {
    "subject": {"class": "human"}, "fps": 24,
    "initial": {"shot_size": "longShot", "camera_angle": "eye", "subject_view": "front"},
    "segments": [
        {"movement": {"type": ["truckRight", "dollyIn"], "pace": "slow", "amount": "small"}},
        {"movement": {"type": "static"}, "duration_s": 1.5},
        {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
         "movement": {"type": "craneUp", "amount": {"angle_deg": 30}}},
    ],
}
out = Path("/tmp/sequence_example")
out.mkdir(exist_ok=True)
(out / "spec.json").write_text(json.dumps(SPEC, indent=1))
subprocess.run(["lenscraft", "shoot", "--spec", str(out / "spec.json"), "--out", str(out)], check=True)
Path("docs/img/preview_sequence.png").write_bytes((out / "preview.png").read_bytes())
segments = json.loads((out / "trajectory.json").read_text())["segments"]
screenshot(out / "trajectory.json", "docs/img/viewer_sequence.png", frame=segments[1]["first"] + 12)
