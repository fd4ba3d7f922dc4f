"""The HTML viewer: ``build_page(traj)`` makes one self-contained, offline page (three.js
inlined) with a world view, the camera's own view and a timeline; ``write_page`` writes it
atomically. See docs/viewer.md."""

from lenscraft.viewer.page import build_page, open_in_browser, payload, write_page

__all__ = ["build_page", "open_in_browser", "payload", "write_page"]
