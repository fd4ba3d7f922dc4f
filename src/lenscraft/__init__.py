"""LensCraft: a virtual cinematographer.

Describe a shot (in words, as a shot description, as keyframes or as a source camera
path), name the subject, and get back a camera trajectory that films *that* subject.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("lenscraft")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0+local"

from lenscraft.api import shoot  # noqa: E402
from lenscraft.errors import InputError, LensCraftError  # noqa: E402
from lenscraft.language.schema import Movement, Setup, Shot, Spec  # noqa: E402
from lenscraft.trajectory import SubjectTrack, Trajectory  # noqa: E402

__all__ = [
    "InputError", "LensCraftError", "Setup", "Movement", "Shot", "Spec",
    "SubjectTrack", "Trajectory", "__version__", "shoot",
]
