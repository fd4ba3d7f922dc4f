"""The local service (``lenscraft serve``, DESIGN.md §7) and the studio page it serves.

>>> from lenscraft.service import create_app
>>> sorted(r.path for r in create_app().routes if r.path in ("/health", "/shoot"))
['/health', '/shoot']
"""

from lenscraft.service.app import MAX_BODY_BYTES, MAX_FRAMES, build_app, create_app

__all__ = ["MAX_BODY_BYTES", "MAX_FRAMES", "build_app", "create_app"]
